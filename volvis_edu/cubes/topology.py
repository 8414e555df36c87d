"""Per-cell topology: does a method connect a cell's surface the way the trilinear interpolant does?

Inside one cell the isosurface of the trilinear interpolant consists of a few sheets; each
intersected edge of the cell belongs to exactly one of them. The *topology* of a cell is this
grouping of its intersected edges into connected pieces.

- :func:`cell_pieces` gives the grouping a method's triangles make (the table's polygons, the
  asymptotic decider's choices for ``"decider"``).
- :func:`interpolant_pieces` gives the interpolant's own: the cell is resampled ``refine`` times
  finer (the samples of the trilinear function are exact, and on the finer grid the function is
  still trilinear in every sub-cell), marching cubes runs on that grid, and each coarse edge is
  assigned to the connected piece of the fine surface that crosses it. Only a sheet or tunnel
  thinner than a fine cell can be missed.
- :func:`mismatch_rate` counts, over random cells, how often the two differ (lesson 05).
"""

from __future__ import annotations

import numpy as np

from .._validate import as_choice, as_finite_scalar, as_positive_int
from ..mesh import connected_components
from .decider import joins_above
from .extract import METHODS, kernel_tables, marching_cubes
from .table import CENTRE, CORNERS, EDGES, FACE_GRID_CORNERS, cube_index, intersected_edges

__all__ = ["cell_pieces", "interpolant_pieces", "mismatch_rate"]


def _as_corners(corners) -> np.ndarray:
    c = np.asarray(corners, dtype=np.float64)
    if c.shape != (2, 2, 2):
        raise ValueError(
            f"corners must have shape (2, 2, 2) (corners[a, b, c] at x=a, y=b, z=c), got {c.shape}"
        )
    if not np.isfinite(c).all():
        raise ValueError("corners must be finite")
    return c


def _groups(pairs, items) -> frozenset:
    parent = {e: e for e in items}

    def find(e):
        while parent[e] != e:
            e = parent[e]
        return e

    for a, b in pairs:
        parent[find(a)] = find(b)
    groups: dict = {}
    for e in items:
        groups.setdefault(find(e), set()).add(e)
    return frozenset(frozenset(g) for g in groups.values())


def cell_pieces(corners, iso, method: str = "decider") -> frozenset:
    """The method's grouping of the cell's intersected edges into connected surface pieces.

    Examples
    --------
    >>> import numpy as np
    >>> c = np.full((2, 2, 2), -1.0); c[0, 0, 0] = c[1, 1, 0] = 1.0  # a face diagonal (case 3)
    >>> sorted(sorted(p) for p in cell_pieces(c, 0.0, "consistent"))  # kept apart: two pieces
    [[0, 3, 8], [1, 2, 11]]
    >>> c[0, 0, 0] = c[1, 1, 0] = 3.0  # saddle value 1 > 0: the decider joins them
    >>> sorted(sorted(p) for p in cell_pieces(c, 0.0, "decider"))
    [[0, 1, 2, 3, 8, 11]]
    """
    c = _as_corners(corners)
    iso = as_finite_scalar(iso, "iso")
    method = as_choice(method, METHODS, "method")
    config = cube_index(c, iso)
    n_amb, amb, sub_start, tri_start, tri_edges = kernel_tables(method)
    sub = int(sub_start[config])
    for m in range(int(n_amb[config])):
        f00, f10, f01, f11 = (float(c[tuple(CORNERS[n])]) for n in FACE_GRID_CORNERS[amb[config, m]])
        if joins_above(f00, f10, f01, f11, iso):
            sub += 1 << m
    pairs = []
    for t in tri_edges[tri_start[sub] : tri_start[sub + 1]]:
        pairs += [(int(t[0]), int(t[1])), (int(t[1]), int(t[2]))]
    items = intersected_edges(config) + ([CENTRE] if any(CENTRE in p for p in pairs) else [])
    return frozenset(g - {CENTRE} for g in _groups(pairs, items))


def interpolant_pieces(corners, iso, *, refine: int = 24) -> frozenset:
    """The trilinear interpolant's grouping of the cell's intersected edges (see the module docstring).

    Examples
    --------
    >>> import numpy as np
    >>> c = np.full((2, 2, 2), -1.0); c[0, 0, 0] = c[1, 1, 0] = 3.0
    >>> sorted(sorted(p) for p in interpolant_pieces(c, 0.0))
    [[0, 1, 2, 3, 8, 11]]
    """
    c = _as_corners(corners)
    iso = as_finite_scalar(iso, "iso")
    refine = as_positive_int(refine, "refine", minimum=2)
    edges = intersected_edges(cube_index(c, iso))
    if not edges:
        return frozenset()
    u = np.linspace(0.0, 1.0, refine + 1)
    a, b, w = np.meshgrid(u, u, u, indexing="ij")
    fine = sum(
        c[x, y, z] * (a if x else 1 - a) * (b if y else 1 - b) * (w if z else 1 - w)
        for x in (0, 1)
        for y in (0, 1)
        for z in (0, 1)
    )
    mesh = marching_cubes(fine, iso, spacing=1.0 / refine, normals=False)
    _, labels = connected_components(mesh.faces)
    vertex_label = np.full(mesh.n_vertices, -1)
    vertex_label[mesh.faces.ravel()] = np.repeat(labels, 3)
    tol = 1e-6
    piece_of = {}
    for e in edges:
        p, q = CORNERS[EDGES[e, 0]], CORNERS[EDGES[e, 1]]
        axis = int(np.flatnonzero(q - p)[0])
        others = [ax for ax in range(3) if ax != axis]
        off_line = sum(np.abs(mesh.vertices[:, ax].astype(np.float64) - p[ax]) for ax in others)
        # Linear along the edge: one crossing, the fine vertex ON the line (a sample exactly at the
        # iso-value has neighbours a hair off the line, on the edges that leave it sideways).
        found = int(np.argmin(off_line))
        assert off_line[found] < tol
        piece_of[e] = int(vertex_label[found])
    pieces: dict = {}
    for e, label in piece_of.items():
        pieces.setdefault(label, set()).add(e)
    return frozenset(frozenset(p) for p in pieces.values())


def mismatch_rate(method: str, n_cells: int = 1000, *, seed: int = 0, refine: int = 24) -> float:
    """Fraction of random cells (corner values uniform in [-1, 1], iso 0) whose topology by
    ``method`` differs from the trilinear interpolant's.

    Examples
    --------
    >>> mismatch_rate("consistent", 20, seed=1) > mismatch_rate("decider", 20, seed=1)
    True
    """
    method = as_choice(method, METHODS, "method")
    n_cells = as_positive_int(n_cells, "n_cells")
    rng = np.random.default_rng(seed)
    wrong = 0
    for _ in range(n_cells):
        c = rng.uniform(-1.0, 1.0, size=(2, 2, 2))
        wrong += cell_pieces(c, 0.0, method) != interpolant_pieces(c, 0.0, refine=refine)
    return wrong / n_cells
