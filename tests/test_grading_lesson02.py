"""The graders of lesson 02 are tested: correct independent code passes, each typical mistake
(written as a student would write it) loses points and gets its hint, stubs score zero."""

import pytest

from volvis_edu.grading.testing import (
    assert_caught,
    assert_passes,
    assert_solution_full_and_stub_zero,
    mistake_cases,
)
from volvis_edu.grading.testing import judge_source as _judge

# -- correct, written differently from the solutions -----------------------------------------------

CORRECT_POINTS = """
def plane_points(point, normal, up, size, resolution):
    n = np.array(normal, float) / math.sqrt(sum(c * c for c in normal))
    a = np.array(up, float)
    v = a - (a @ n) * n
    v /= math.sqrt(v @ v)
    u = np.array([v[1] * n[2] - v[2] * n[1], v[2] * n[0] - v[0] * n[2], v[0] * n[1] - v[1] * n[0]])
    out = np.zeros((resolution[0], resolution[1], 3))
    for i in range(resolution[0]):
        for j in range(resolution[1]):
            s = -size[0] / 2 + i * size[0] / (resolution[0] - 1)
            t = -size[1] / 2 + j * size[1] / (resolution[1] - 1)
            out[i, j] = np.array(point, float) + s * u + t * v
    return out
"""

CORRECT_SAMPLE = (
    CORRECT_POINTS
    + """
def sample_plane(data, origin, spacing, point, normal, up, size, resolution):
    data = np.asarray(data, float)
    pts = plane_points(point, normal, up, size, resolution)
    out = np.full(pts.shape[:2], np.nan)
    for a in range(pts.shape[0]):
        for b in range(pts.shape[1]):
            t = [(pts[a, b, d] - origin[d]) / spacing[d] for d in range(3)]
            if any(t[d] < 0 or t[d] > data.shape[d] - 1 for d in range(3)):
                continue
            i = [min(int(math.floor(t[d])), data.shape[d] - 2) for d in range(3)]
            w = [t[d] - i[d] for d in range(3)]
            c = data[i[0]:i[0] + 2, i[1]:i[1] + 2, i[2]:i[2] + 2]
            c = c[0] * (1 - w[0]) + c[1] * w[0]
            c = c[0] * (1 - w[1]) + c[1] * w[1]
            out[a, b] = c[0] * (1 - w[2]) + c[1] * w[2]
    return out
"""
)

CORRECT_PLACE = """
def place_contours(slice_lines, axis, origin, spacing):
    result = []
    for k, lines in enumerate(slice_lines):
        here = []
        for line in lines:
            line = np.asarray(line, float)
            cols = []
            m = 0
            for d in range(3):
                if d == axis:
                    cols.append(np.full(len(line), origin[d] + k * spacing[d]))
                else:
                    cols.append(origin[d] + line[:, m] * spacing[d])
                    m += 1
            here.append(np.stack(cols, axis=1))
        result.append(here)
    return result
"""


@pytest.mark.parametrize(
    ("exercise_id", "source"),
    [
        ("02.plane_points", CORRECT_POINTS),
        ("02.sample_plane", CORRECT_SAMPLE),
        ("02.place_contours", CORRECT_PLACE),
    ],
)
def test_a_correct_independent_implementation_passes_everything(exercise_id, source):
    assert_passes(exercise_id, source)


# -- typical mistakes -----------------------------------------------------------------------------

_FRAME = """
def plane_points(point, normal, up, size, resolution):
    n = np.asarray(normal, float)
    n = n / np.linalg.norm(n)
    up = np.asarray(up, float)
    v = up - np.dot(up, n) * n
    v = v / np.linalg.norm(v)
    u = np.cross(v, n)
"""
_GRID = """
    s = np.linspace(-size[0] / 2, size[0] / 2, resolution[0])
    t = np.linspace(-size[1] / 2, size[1] / 2, resolution[1])
    return np.asarray(point, float) + s[:, None, None] * u + t[None, :, None] * v
"""

WRONG_POINTS = {
    "normal not normalised": (
        (_FRAME + _GRID).replace("    n = n / np.linalg.norm(n)\n", ""),
        "make the normal a unit vector first",
    ),
    "up not perpendicular": (
        _FRAME.replace("v = up - np.dot(up, n) * n", "v = up") + _GRID,
        "not orthonormal",
    ),
    "u from up x n, v = up": (
        """
def plane_points(point, normal, up, size, resolution):
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    v = np.asarray(up, float) / np.linalg.norm(up)
    u = np.cross(v, n)
    u = u / np.linalg.norm(u)
"""
        + _GRID,
        "not orthonormal",
    ),
    "axes swapped": (
        _FRAME
        + _GRID.replace(
            "s[:, None, None] * u + t[None, :, None] * v", "s[:, None, None] * v + t[None, :, None] * u"
        ),
        "swapped",
    ),
    "left-handed": (_FRAME.replace("np.cross(v, n)", "np.cross(n, v)") + _GRID, "mirrored"),
    "corner at the point": (
        _FRAME
        + _GRID.replace("-size[0] / 2, size[0] / 2", "0, size[0]").replace(
            "-size[1] / 2, size[1] / 2", "0, size[1]"
        ),
        "centred on point",
    ),
    "step w / n": (
        _FRAME
        + """
    s = np.arange(resolution[0]) * size[0] / resolution[0] - size[0] / 2
    t = np.arange(resolution[1]) * size[1] / resolution[1] - size[1] / 2
    return np.asarray(point, float) + s[:, None, None] * u + t[None, :, None] * v
""",
        "w / (n - 1)",
    ),
}

_POINTS_OK = _FRAME + _GRID
_SAMPLE = (
    _POINTS_OK
    + """
def sample_plane(data, origin, spacing, point, normal, up, size, resolution):
    data = np.asarray(data, float)
    t = (plane_points(point, normal, up, size, resolution) - np.asarray(origin)) / np.asarray(spacing)
    upper = np.array(data.shape) - 1
    inside = np.all((t >= 0) & (t <= upper), axis=-1)
    cell = np.clip(np.floor(t).astype(int), 0, upper - 1)
    w = t - cell
    i, j, k = cell[..., 0], cell[..., 1], cell[..., 2]
    value = 0.0
    for a in (0, 1):
        for b in (0, 1):
            for c in (0, 1):
                value = value + ((w[..., 0] if a else 1 - w[..., 0]) * (w[..., 1] if b else 1 - w[..., 1])
                                 * (w[..., 2] if c else 1 - w[..., 2]) * data[i + a, j + b, k + c])
    return np.where(inside, value, np.nan)
"""
)

WRONG_SAMPLE = {
    "world as index": (
        _SAMPLE.replace(
            "(plane_points(point, normal, up, size, resolution) - np.asarray(origin)) / np.asarray(spacing)",
            "plane_points(point, normal, up, size, resolution)",
        ),
        "turn them into index coordinates",
    ),
    "clamped outside": (
        _SAMPLE.replace("np.where(inside, value, np.nan)", "value").replace(
            "w = t - cell", "w = np.clip(t - cell, 0, 1)"
        ),
        "return NaN",
    ),
    "zero outside": (
        _SAMPLE.replace("np.where(inside, value, np.nan)", "np.where(inside, value, 0.0)"),
        "not 0",
    ),
    "nearest sample": (
        _POINTS_OK
        + """
def sample_plane(data, origin, spacing, point, normal, up, size, resolution):
    data = np.asarray(data, float)
    t = (plane_points(point, normal, up, size, resolution) - np.asarray(origin)) / np.asarray(spacing)
    upper = np.array(data.shape) - 1
    inside = np.all((t >= 0) & (t <= upper), axis=-1)
    idx = np.clip(np.rint(t).astype(int), 0, upper)
    return np.where(inside, data[idx[..., 0], idx[..., 1], idx[..., 2]], np.nan)
""",
        "nearest sample",
    ),
    "cell not clamped": (
        _SAMPLE.replace("np.clip(np.floor(t).astype(int), 0, upper - 1)", "np.floor(t).astype(int)"),
        "cell index out of range",
    ),
}

_PLACE = """
def place_contours(slice_lines, axis, origin, spacing):
    origin, spacing = np.asarray(origin, float), np.asarray(spacing, float)
    others = [d for d in range(3) if d != axis]
    out = []
    for k, lines in enumerate(slice_lines):
        placed = []
        for line in lines:
            line = np.asarray(line, float)
            xyz = np.empty((len(line), 3))
            xyz[:, axis] = origin[axis] + k * spacing[axis]
            xyz[:, others] = origin[others] + line * spacing[others]
            placed.append(xyz)
        out.append(placed)
    return out
"""

WRONG_PLACE = {
    "slice index, not world": (
        _PLACE.replace("xyz[:, axis] = origin[axis] + k * spacing[axis]", "xyz[:, axis] = k"),
        "k * spacing[axis]",
    ),
    "in-plane left as indices": (
        _PLACE.replace("origin[others] + line * spacing[others]", "line"),
        "in-plane coordinates are grid indices",
    ),
    "slice coordinate always z": (
        """
def place_contours(slice_lines, axis, origin, spacing):
    others = [d for d in range(3) if d != axis]
    return [[np.column_stack([origin[others[0]] + np.asarray(l)[:, 0] * spacing[others[0]],
                              origin[others[1]] + np.asarray(l)[:, 1] * spacing[others[1]],
                              np.full(len(l), origin[axis] + k * spacing[axis])]) for l in lines]
            for k, lines in enumerate(slice_lines)]
""",
        "not always last",
    ),
    "in-plane swapped": (
        _PLACE.replace("line * spacing[others]", "line[:, ::-1] * spacing[others]"),
        "swapped",
    ),
    "one flat list": (
        _PLACE.replace("        out.append(placed)", "        out.extend(placed)"),
        "keep the nesting",
    ),
}

CATALOGUE = {
    "02.plane_points": WRONG_POINTS,
    "02.sample_plane": WRONG_SAMPLE,
    "02.place_contours": WRONG_PLACE,
}


@pytest.mark.parametrize(("exercise_id", "name", "source", "hint_words"), mistake_cases(CATALOGUE))
def test_typical_mistakes_lose_points_with_the_matching_hint(exercise_id, name, source, hint_words):
    assert_caught(exercise_id, source, hint_words, name=name)


def test_a_nesting_error_says_where():
    source = _PLACE.replace("        out.append(placed)", "        out.append(placed[1:])")
    _, _, outcomes = _judge("02.place_contours", source, seed=None)
    failed = [o for o in outcomes if o.status == "fail"]
    assert failed and all("slice" in o.message and "entries" in o.message for o in failed)


# -- the whole lesson through the grader ----------------------------------------------------------


def test_the_solution_scores_full_marks_and_the_stub_zero():
    assert_solution_full_and_stub_zero("02", 10)
