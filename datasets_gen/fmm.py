"""The 5 x 5 fast-marching worked example of the lecture (seed 002, "A Data Structures Homework").

The slide shows a 5 x 5 image with three surface pixels, labelled "row,col" with row 0 at the
BOTTOM of the picture, and three tables: the input (0 on the surface, infinity elsewhere), the
first propagation to the surface pixels' neighbours (the initial priority queue, with
"trial" values), and the final distance field. They are transcribed here.

Index convention: ``array[row, col]`` with the slide's own labels, so ``array[0]`` is the
slide's bottom row and ``array[4]`` its top row. ``plt.imshow(array, origin="lower")`` draws
the table as it appears on the slide. Surface pixels: (row, col) = (2, 3), (1, 0), (1, 1).

The slide's numbers are those of Dijkstra's algorithm on the 8-neighbour grid with step
costs 1 (edge neighbour) and 1.4 (diagonal neighbour, sqrt(2) rounded): e.g. (4, 1) gets
2.8 = 1.4 + 1.4 via (3, 2). They are not the exact Euclidean distances (pixel (4, 2) is
sqrt(5) = 2.24 from (2, 3), the slide says 2.4), nor what a first- or second-order fast
marching solver of the eikonal equation gives; the lesson compares all three.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["FMMExample", "fmm_example"]

_INF = np.inf

# Rows listed from row 0 (the slide's bottom row) up to row 4 (its top row).
_EXPECTED = (
    (1.0, 1.0, 1.4, 2.0, 2.4),
    (0.0, 0.0, 1.0, 1.0, 1.4),
    (1.0, 1.0, 1.0, 0.0, 1.0),
    (2.0, 2.0, 1.4, 1.0, 1.4),
    (3.0, 2.8, 2.4, 2.0, 2.4),
)
_INITIAL = (
    (1.0, 1.0, 1.4, _INF, _INF),
    (0.0, 0.0, 1.0, 1.0, 1.4),
    (1.0, 1.0, 1.0, 0.0, 1.0),
    (_INF, _INF, 1.4, 1.0, 1.4),
    (_INF, _INF, _INF, _INF, _INF),
)
_SURFACE = ((2, 3), (1, 0), (1, 1))


@dataclass
class FMMExample:
    """The worked example's grids, all of shape (5, 5), indexed ``[row, col]``, row 0 at the bottom.

    Attributes
    ----------
    mask : ndarray of bool
        True at the surface ("known", distance 0) pixels.
    expected : ndarray of float64
        The slide's final distance field.
    description : str
    initial : ndarray of float64
        The slide's second table: 0 on the surface, the tentative distance of every neighbour
        of a surface pixel (the initial priority queue), ``inf`` for the far pixels.
    exact : ndarray of float64
        The exact Euclidean distance from each pixel centre to the nearest surface pixel centre.
    """

    mask: np.ndarray
    expected: np.ndarray
    description: str
    initial: np.ndarray
    exact: np.ndarray

    @property
    def input_image(self) -> np.ndarray:
        """The slide's first table: 0 on the surface pixels, ``inf`` elsewhere."""
        return np.where(self.mask, 0.0, np.inf)


def fmm_example() -> FMMExample:
    """The lecture's 5 x 5 fast-marching example: input mask and the distances it should give.

    Used by the fast-marching lesson: students run their marching loop on ``mask`` and compare
    with ``expected`` (8-neighbour Dijkstra with costs 1 and 1.4, as on the slide), then see how
    ``exact`` and a true fast-marching solution differ. See the module docstring for the
    ``[row, col]`` convention (row 0 = the slide's bottom row).

    Returns
    -------
    FMMExample

    Examples
    --------
    >>> ex = fmm_example()
    >>> ex.mask.shape, int(ex.mask.sum()), bool(ex.mask[2, 3])
    ((5, 5), 3, True)
    >>> ex.expected[4].tolist()    # the slide's top row
    [3.0, 2.8, 2.4, 2.0, 2.4]
    >>> round(float(ex.exact[4, 2]), 3)
    2.236
    """
    mask = np.zeros((5, 5), dtype=bool)
    for r, c in _SURFACE:
        mask[r, c] = True
    rows, cols = np.indices((5, 5))
    exact = np.full((5, 5), np.inf)
    for r, c in _SURFACE:
        exact = np.minimum(exact, np.hypot(rows - r, cols - c))
    return FMMExample(
        mask=mask,
        expected=np.array(_EXPECTED, dtype=np.float64),
        description=(
            "seed 002's 5x5 fast-marching example: surface pixels (row, col) = (2,3), (1,0), (1,1); "
            "array[row, col], row 0 = the slide's bottom row"
        ),
        initial=np.array(_INITIAL, dtype=np.float64),
        exact=exact,
    )
