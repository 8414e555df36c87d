"""Marching squares against scikit-image's find_contours and contourpy (matplotlib's engine).

Every contender gets the same float64 array and iso-value and returns the whole contour as
polylines: ours and find_contours a list of (k, 2) arrays; contourpy ``mpl2014`` its default
``SeparateCode`` lines (one array per line plus path codes, the only list form it offers) and
``serial`` ``Separate`` lines. contourpy's generator is built inside the timed call (building
it is part of contouring one field once). Issue 4's targets at 4096^2 (``--size full``): at
least 1.5x faster than find_contours, and no slower than 1.5x contourpy mpl2014.
"""

from __future__ import annotations

import numpy as np

import datasets_gen
from benchmarks.runner import case
from volvis_edu.squares import marching_squares

SIZE = {"tiny": 64, "small": 1024, "full": 4096}


def _contenders(data: np.ndarray, iso: float) -> dict:
    contenders = {"volvis_edu.marching_squares": lambda: marching_squares(data, iso)}
    try:
        from skimage.measure import find_contours

        contenders["skimage.measure.find_contours"] = lambda: find_contours(data, iso)
    except ImportError:
        contenders["skimage.measure.find_contours"] = None
    try:
        import contourpy

        contenders["contourpy mpl2014"] = lambda: contourpy.contour_generator(z=data, name="mpl2014").lines(
            iso
        )
        contenders["contourpy serial"] = lambda: contourpy.contour_generator(
            z=data, name="serial", line_type="Separate"
        ).lines(iso)
    except ImportError:
        contenders["contourpy"] = None
    return contenders


def _label(data: np.ndarray, iso: float, what: str) -> str:
    n = data.shape[0]
    return f"{what} {n}^2, {len(marching_squares(data, iso)):,} lines"


@case("squares_hills", "contour of a smooth field (Gaussian hills) at one level")
def squares_hills(size):
    data = datasets_gen.hills2d(size=SIZE[size], seed=0, n=12).data.astype(np.float64)
    return _label(data, 0.1, "hills"), _contenders(data, 0.1)


@case("squares_smooth_noise", "contour of smooth noise (sigma 4 samples) at 0")
def squares_smooth_noise(size):
    data = datasets_gen.smooth_noise(size=SIZE[size], seed=0, sigma=4.0, ndim=2).data.astype(np.float64)
    return _label(data, 0.0, "smooth noise"), _contenders(data, 0.0)


@case("squares_white_noise", "contour of white noise at 0: the busiest input, many ambiguous cells")
def squares_white_noise(size):
    data = datasets_gen.white_noise(size=SIZE[size], seed=0, ndim=2).data.astype(np.float64)
    return _label(data, 0.0, "white noise"), _contenders(data, 0.0)
