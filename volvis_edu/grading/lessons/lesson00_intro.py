"""Lesson 00, part A (the opening) — a CT window, and finding the cell of a point in a rectilinear grid."""

from __future__ import annotations

import numpy as np

from ..compare import close, exact
from ..exercise import Case, Exercise, Mistake, Rule, variant
from ..registry import register

# ---------------------------------------------------------------------------------------------
# 00.hounsfield_window — CT values seen through a window (level, width)
# ---------------------------------------------------------------------------------------------


def _window_reference(hu, level, width):
    from datasets_gen.modalities import hounsfield_window

    return hounsfield_window(hu, level, width)


def _window_cases():
    from datasets_gen import ct_slice

    tissues = np.array([-1000.0, -90.0, 8.0, 35.0, 75.0, 1000.0, 20.0])  # air .. bone, and 20 HU
    ends = np.array([-1350.0, -600.0, 150.0, -1351.0, 151.0, -975.0])  # lung window: [-1350, 150]
    odd = np.array([-150.0, -151.0, 250.0, 251.0, 50.0, 150.0])  # width 401: [-150.5, 250.5]
    # Some converters fill the outside of the scan with the smallest int16, -32768.
    padded = np.array([[-32768, -1000, 0], [400, 1300, 3071]], dtype=np.int16)
    return [
        Case("brain window (40, 80) on a row of tissues", (tissues, 40.0, 80.0)),
        Case("lung window (-600, 1500): its ends and centre", (ends, -600.0, 1500.0)),
        Case("an odd width, 401 HU around 50", (odd, 50.0, 401.0)),
        Case("int16 slice padded with -32768, bone window (400, 2000)", (padded, 400, 2000)),
        Case("a CT-like int16 slice, subdural window (75, 215)", (ct_slice(size=12, seed=5).data, 75, 215)),
    ]


def _window_hidden(rng):
    from datasets_gen import CT_WINDOWS, ct_slice

    cases = []
    for k, (name, (level, width)) in enumerate(sorted(CT_WINDOWS.items())):
        hu = ct_slice(size=int(rng.integers(6, 14)), seed=int(rng.integers(1 << 30))).data
        level, width = int(level + rng.integers(-20, 21)), int(width + rng.integers(-30, 31)) | 1
        cases.append(Case(f"{name} window on a slice {k}", (hu, level, width)))
    values = rng.uniform(-1100.0, 1500.0, size=9)
    level, width = float(rng.uniform(-200, 200)), float(rng.uniform(50, 700))
    values[:2] = level - width / 2, level + width / 2
    cases.append(Case("random float values with both ends", (values, level, width)))
    return cases


_WINDOW_CORRECT = """
def hounsfield_window(hu, level, width):
    hu = np.asarray(hu, dtype=np.float64)
    lower = level - width / 2
    grey = (hu - lower) / width
    return np.clip(grey, 0.0, 1.0)
"""

_WINDOW_WHERE = """
def hounsfield_window(hu, level, width):
    hu = np.asarray(hu, dtype=float)
    lo, hi = level - 0.5 * width, level + 0.5 * width
    inside = (hu - lo) / (hi - lo)
    return np.where(hu <= lo, 0.0, np.where(hu >= hi, 1.0, inside))
"""

register(
    Exercise(
        id="00.hounsfield_window",
        function="hounsfield_window",
        signature="hounsfield_window(hu, level, width) -> float array, same shape as hu",
        points=2,
        summary="grey values in [0, 1]: 0 at and below level - width/2, 1 at and above level + width/2, "
        "linear in between (the level maps to 0.5)",
        reference=_window_reference,
        public_cases=_window_cases,
        hidden_cases=_window_hidden,
        compare=close(rtol=1e-9, atol=1e-12),
        mistakes=[
            Mistake(
                "width taken as half-width",
                """
def hounsfield_window(hu, level, width):
    hu = np.asarray(hu, float)
    return np.clip((hu - (level - width)) / (2 * width), 0, 1)
""",
                "the window is width wide in all, from level - width/2 to level + width/2; you made it "
                "twice as wide (level - width to level + width)",
            ),
            Mistake(
                "no clipping",
                """
def hounsfield_window(hu, level, width):
    hu = np.asarray(hu, float)
    return (hu - (level - width / 2)) / width
""",
                "values outside the window must stay black or white: clip the result to [0, 1]",
            ),
            Mistake(
                "level mapped to 0",
                """
def hounsfield_window(hu, level, width):
    hu = np.asarray(hu, float)
    return np.clip((hu - level) / width, 0, 1)
""",
                "the level is the CENTRE of the window and maps to 0.5; you started the ramp at the level "
                "(add 0.5, or subtract level - width/2 instead)",
            ),
            Mistake(
                "level and width swapped",
                """
def hounsfield_window(hu, level, width):
    hu = np.asarray(hu, float)
    return np.clip((hu - (width - level / 2)) / level, 0, 1)
""",
                "level and width are swapped: the arguments come in the order (hu, level, width), even "
                "where a viewer writes 'W 80 L 40'",
            ),
            Mistake(
                "grey levels 0..255",
                """
def hounsfield_window(hu, level, width):
    hu = np.asarray(hu, float)
    grey = np.clip((hu - (level - width / 2)) / width, 0, 1)
    return np.round(grey * 255).astype(np.uint8)
""",
                "return grey values as floats in [0, 1], not as 0..255 bytes (the colour map of the "
                "display does that last step)",
            ),
            Mistake(
                "integer half-width",
                """
def hounsfield_window(hu, level, width):
    hu = np.asarray(hu, float)
    lower = level - width // 2
    return np.clip((hu - lower) / width, 0, 1)
""",
                "width // 2 rounds the half-width down: for an odd width such as 401 the window starts "
                "at level - 200.5, so use width / 2",
            ),
            Mistake(
                "int16 overflow",
                """
def hounsfield_window(hu, level, width):
    return np.clip((hu - level) / width + 0.5, 0.0, 1.0)
""",
                "hu - level is computed in int16 when hu is an int16 array and level an int, and "
                "-32768 - 400 does not fit: it wraps around to +32368 and turns white. Convert hu to "
                "float first (np.asarray(hu, dtype=float))",
            ),
            Mistake(
                "the DICOM formula",
                """
def hounsfield_window(hu, level, width):
    hu = np.asarray(hu, float)
    c, w = level - 0.5, width - 1.0
    grey = (hu - c) / w + 0.5
    return np.where(hu <= c - w / 2, 0.0, np.where(hu > c + w / 2, 1.0, grey))
""",
                "that is the DICOM standard's formula, with its half-step offsets (level - 0.5, "
                "width - 1); this lesson's window is exactly [level - width/2, level + width/2]",
            ),
        ],
        alternatives=[_WINDOW_CORRECT, _WINDOW_WHERE],
        rules=[
            Rule(
                "values at or beyond the ends are clipped: 0 below, 1 above",
                "brain window (40, 80) on a row of tissues",
                mistake="no clipping",
            ),
            Rule(
                "the window is [level - width/2, level + width/2]; the level maps to 0.5",
                "lung window (-600, 1500): its ends and centre",
                mistake="level mapped to 0",
            ),
            Rule(
                "the ends are inclusive: level - width/2 gives exactly 0, level + width/2 exactly 1",
                "lung window (-600, 1500): its ends and centre",
                mistake="the DICOM formula",
            ),
            Rule(
                "the half-width is width / 2, also for an odd width",
                "an odd width, 401 HU around 50",
                mistake="integer half-width",
            ),
            Rule(
                "grey values are floats in [0, 1], not bytes",
                "brain window (40, 80) on a row of tissues",
                mistake="grey levels 0..255",
            ),
            Rule(
                "int16 input is computed without overflow (in float)",
                "int16 slice padded with -32768, bone window (400, 2000)",
                mistake="int16 overflow",
            ),
        ],
        generic_hint="lower = level - width / 2; grey = (hu - lower) / width, clipped to [0, 1]; compute in "
        "float (np.asarray(hu, dtype=float)) and return an array of the shape of hu",
    )
)

# ---------------------------------------------------------------------------------------------
# 00.locate_cell — which cell of a rectilinear grid holds a point
# ---------------------------------------------------------------------------------------------


def _locate_reference(xs, ys, zs, points):
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    cells = np.empty((len(pts), 3), dtype=np.int64)
    inside = np.ones(len(pts), dtype=bool)
    for axis, coords in enumerate((xs, ys, zs)):
        c = np.asarray(coords, dtype=np.float64)
        p = pts[:, axis]
        # Cell i is [c[i], c[i+1]): a point on an inner face belongs to the cell above it, and
        # one on the last coordinate to the last cell, as in sample_trilinear.
        cells[:, axis] = np.minimum(np.searchsorted(c, p, side="right") - 1, len(c) - 2)
        inside &= (p >= c[0]) & (p <= c[-1])
    cells[~inside] = -1
    return cells


def _locate_cases():
    xs = np.array([0.0, 0.1, 0.3, 0.7, 1.5])
    ys = np.array([-2.0, -1.0, 0.5, 0.6, 3.0, 3.5])
    zs = np.array([0.0, 2.0, 2.5, 4.0])
    return [
        Case(
            "points inside cells of an uneven grid",
            (
                xs,
                ys,
                zs,
                np.array([[0.05, -1.5, 1.0], [0.5, 0.55, 2.2], [1.2, 3.2, 3.9], [0.2, 1.0, 0.1]]),
            ),
        ),
        Case(
            "points on inner faces belong to the cell above",
            (
                xs,
                ys,
                zs,
                np.array([[0.3, 0.55, 1.0], [0.05, 0.5, 2.0], [0.7, 3.0, 2.5], [0.1, -1.0, 3.0]]),
            ),
        ),
        Case(
            "points on the first and the last coordinate",
            (xs, ys, zs, np.array([[0.0, -2.0, 0.0], [1.5, 3.5, 4.0], [1.5, 0.0, 1.0], [0.6, 3.5, 0.0]])),
        ),
        Case(
            "points outside get (-1, -1, -1)",
            (
                xs,
                ys,
                zs,
                np.array(
                    [[-0.01, 0.0, 1.0], [0.5, 3.6, 1.0], [0.5, 0.0, 4.5], [0.5, 0.0, 1.0], [2.0, -3.0, -1.0]]
                ),
            ),
        ),
    ]


def _locate_hidden(rng):
    cases = []
    for k in range(5):
        axes = [
            np.cumsum(np.r_[rng.uniform(-3, 3), rng.uniform(0.05, 2.0, size=int(rng.integers(2, 9)))])
            for _ in range(3)
        ]
        m = 12
        pts = np.column_stack([rng.uniform(c[0] - 0.3, c[-1] + 0.3, size=m) for c in axes])
        for axis, c in enumerate(axes):
            on = rng.integers(0, m, size=4)
            pts[on, axis] = rng.choice(c, size=4)  # exactly on grid planes, the ends included
        cases.append(Case(f"random rectilinear grid {k}", (*axes, pts)))
    return cases


_LOCATE_CORRECT = """
def locate_cell(xs, ys, zs, points):
    points = np.asarray(points, float)
    out = np.zeros((len(points), 3), dtype=int)
    for n, p in enumerate(points):
        for axis, c in enumerate((xs, ys, zs)):
            if p[axis] < c[0] or p[axis] > c[-1]:
                out[n] = -1
                break
            i = 0
            while i < len(c) - 2 and p[axis] >= c[i + 1]:
                i += 1
            out[n, axis] = i
    return out
"""

# The same, vectorised over the points (per axis: one searchsorted): the base of the mistakes below.
_LOCATE_VECTORISED = """
def locate_cell(xs, ys, zs, points):
    points = np.asarray(points, float)
    out = np.zeros((len(points), 3), dtype=int)
    inside = np.ones(len(points), bool)
    for axis, c in enumerate((xs, ys, zs)):
        p = points[:, axis]
        out[:, axis] = np.clip(np.searchsorted(c, p, side='right') - 1, 0, len(c) - 2)
        inside &= (p >= c[0]) & (p <= c[-1])
    out[~inside] = -1
    return out
"""
_SEARCH = "        out[:, axis] = np.clip(np.searchsorted(c, p, side='right') - 1, 0, len(c) - 2)\n"

register(
    Exercise(
        id="00.locate_cell",
        function="locate_cell",
        signature="locate_cell(xs, ys, zs, points) -> int array (m, 3)",
        points=3,
        summary="for each of the m points, the index (i, j, k) of the cell of the rectilinear grid with "
        "coordinates xs, ys, zs that holds it; (-1, -1, -1) for a point outside",
        reference=_locate_reference,
        public_cases=_locate_cases,
        hidden_cases=_locate_hidden,
        compare=exact(),
        mistakes=[
            Mistake(
                "faces to the cell below",
                variant(_LOCATE_VECTORISED, ("np.searchsorted(c, p, side='right')", "np.searchsorted(c, p)")),
                "a point on an inner face c[i] belongs to the cell ABOVE it (cell i, whose lower face it "
                "is on): np.searchsorted(c, p, side='right') - 1, not the default side='left'",
            ),
            Mistake(
                "uniform spacing assumed",
                variant(
                    _LOCATE_VECTORISED,
                    (
                        _SEARCH,
                        "        i = np.floor((p - c[0]) / (c[1] - c[0])).astype(int)\n"
                        "        out[:, axis] = np.clip(i, 0, len(c) - 2)\n",
                    ),
                ),
                "floor((p - c[0]) / h) only works when all cells have the same width; a rectilinear grid's "
                "cells differ, so search the coordinate list (np.searchsorted)",
            ),
            Mistake(
                "last coordinate outside",
                """
def locate_cell(xs, ys, zs, points):
    points = np.asarray(points, float)
    out = np.zeros((len(points), 3), dtype=int)
    inside = np.ones(len(points), bool)
    for axis, c in enumerate((xs, ys, zs)):
        i = np.searchsorted(c, points[:, axis], side='right') - 1
        out[:, axis] = i
        inside &= (i >= 0) & (i <= len(c) - 2)
    out[~inside] = -1
    return out
""",
                "a point on the last coordinate is still inside the grid: it belongs to the last cell, "
                "n - 2 (searchsorted gives n - 1 there, so clamp it)",
            ),
            Mistake(
                "outside clamped",
                """
def locate_cell(xs, ys, zs, points):
    points = np.asarray(points, float)
    out = np.zeros((len(points), 3), dtype=int)
    for axis, c in enumerate((xs, ys, zs)):
        i = np.searchsorted(c, points[:, axis], side='right') - 1
        out[:, axis] = np.clip(i, 0, len(c) - 2)
    return out
""",
                "a point outside the grid is in no cell: return (-1, -1, -1) for it instead of the "
                "nearest cell",
            ),
            Mistake(
                "only the outside axis marked",
                """
def locate_cell(xs, ys, zs, points):
    points = np.asarray(points, float)
    out = np.zeros((len(points), 3), dtype=int)
    for axis, c in enumerate((xs, ys, zs)):
        p = points[:, axis]
        i = np.minimum(np.searchsorted(c, p, side='right') - 1, len(c) - 2)
        i[(p < c[0]) | (p > c[-1])] = -1
        out[:, axis] = i
    return out
""",
                "a point outside along one axis is outside the grid: set its whole row to (-1, -1, -1), "
                "not only that axis",
            ),
            Mistake(
                "nearest sample",
                variant(
                    _LOCATE_VECTORISED,
                    (
                        "        p = points[:, axis]\n",
                        "        c = np.asarray(c, float)\n        p = points[:, axis]\n",
                    ),
                    (_SEARCH, "        out[:, axis] = np.abs(c[None, :] - p[:, None]).argmin(axis=1)\n"),
                ),
                "that is the index of the nearest sample; the cell is the one whose lower corner is the "
                "last coordinate <= the point (cell i spans [c[i], c[i+1]])",
            ),
        ],
        alternatives=[_LOCATE_CORRECT, _LOCATE_VECTORISED],
        rules=[
            Rule(
                "cell i holds c[i] <= p < c[i+1]: search the coordinates, the spacing varies",
                "points inside cells of an uneven grid",
                mistake="uniform spacing assumed",
            ),
            Rule(
                "a point on an inner face belongs to the cell above it (side='right')",
                "points on inner faces belong to the cell above",
                mistake="faces to the cell below",
            ),
            Rule(
                "a point on the last coordinate belongs to the last cell, n - 2",
                "points on the first and the last coordinate",
                mistake="last coordinate outside",
            ),
            Rule(
                "a point outside along any axis gets (-1, -1, -1)",
                "points outside get (-1, -1, -1)",
                mistake="only the outside axis marked",
            ),
        ],
        generic_hint="per axis: i = np.searchsorted(c, p, side='right') - 1, at most len(c) - 2; then set "
        "the rows of points with p < c[0] or p > c[-1] on any axis to -1",
        error_hints=[
            ("index", "points is an (m, 3) array: points[:, 0] are the x coordinates of all points")
        ],
    )
)
