"""The graders of lesson 01 are tested: correct independent code passes, each typical mistake
(written as a student would write it) loses points and gets its hint, stubs score zero."""

import pytest

from volvis_edu.grading.testing import (
    assert_caught,
    assert_passes,
    assert_solution_full_and_stub_zero,
    mistake_cases,
)
from volvis_edu.grading.testing import judge_source as _judge

# -- correct, written differently from the solutions (plain loops) ------------------------------

CORRECT_TABLE = """
def apply_colour_table(values, vmin, vmax, positions, colours):
    values = np.asarray(values, float)
    out = np.zeros(values.shape + (3,))
    for index in np.ndindex(values.shape):
        t = (values[index] - vmin) / (vmax - vmin)
        t = min(max(t, 0.0), 1.0)
        k = 0
        while k < len(positions) - 2 and t > positions[k + 1]:
            k += 1
        w = (t - positions[k]) / (positions[k + 1] - positions[k])
        out[index] = [(1 - w) * colours[k][c] + w * colours[k + 1][c] for c in range(3)]
    return out
"""

CORRECT_BANDED = (
    CORRECT_TABLE
    + """
def banded_colours(values, vmin, vmax, n_bands, positions, colours):
    values = np.asarray(values, float)
    width = (vmax - vmin) / n_bands
    band = np.floor((values - vmin) / width)
    band = np.clip(band, 0, n_bands - 1)
    return apply_colour_table(band / (n_bands - 1), 0, 1, positions, colours)
"""
)

CORRECT_HEIGHT = """
def height_field(heights, spacing, origin, scale):
    nx, ny = np.shape(heights)
    index = {}
    vertices = []
    # a different vertex order from the solution's (j slowest): the grader must accept it
    for j in range(ny):
        for i in range(nx):
            index[i, j] = len(vertices)
            vertices.append((origin[0] + i * spacing[0], origin[1] + j * spacing[1], scale * heights[i][j]))
    faces = []
    for i in range(nx - 1):
        for j in range(ny - 1):
            a, b, c, d = index[i, j], index[i + 1, j], index[i + 1, j + 1], index[i, j + 1]
            faces.append((b, c, a))  # the same triangle (a, b, c), started at another corner
            faces.append((a, c, d))
    return np.array(vertices), np.array(faces)
"""


@pytest.mark.parametrize(
    ("exercise_id", "source"),
    [
        ("01.apply_colour_table", CORRECT_TABLE),
        ("01.banded_colours", CORRECT_BANDED),
        ("01.height_field", CORRECT_HEIGHT),
    ],
)
def test_a_correct_independent_implementation_passes_everything(exercise_id, source):
    assert_passes(exercise_id, source)


# -- typical mistakes -----------------------------------------------------------------------------

_SEGMENT = """
    k = np.clip(np.searchsorted(positions, t, side="right") - 1, 0, len(positions) - 2)
    w = (t - positions[k]) / (positions[k + 1] - positions[k])
    return colours[k] * (1 - w)[..., None] + colours[k + 1] * w[..., None]
"""
_HEAD = """
def apply_colour_table(values, vmin, vmax, positions, colours):
    values, positions, colours = np.asarray(values, float), np.asarray(positions, float), np.asarray(colours, float)
"""

WRONG_TABLE = {
    "no clamping": (_HEAD + "    t = (values - vmin) / (vmax - vmin)\n" + _SEGMENT, "clamp t to [0, 1]"),
    "divided by vmax": (
        _HEAD + "    t = np.clip(values / vmax, 0, 1)\n" + _SEGMENT,
        "only right when vmin = 0",
    ),
    "data range": (
        _HEAD + "    t = (values - values.min()) / (values.max() - values.min())\n" + _SEGMENT,
        "data's own minimum and maximum",
    ),
    "nearest control point": (
        _HEAD
        + """
    t = np.clip((values - vmin) / (vmax - vmin), 0, 1)
    return colours[np.abs(t[..., None] - positions).argmin(axis=-1)]
""",
        "nearest control point",
    ),
    "weights swapped": (
        _HEAD
        + """
    t = np.clip((values - vmin) / (vmax - vmin), 0, 1)
    k = np.clip(np.searchsorted(positions, t, side="right") - 1, 0, len(positions) - 2)
    w = (t - positions[k]) / (positions[k + 1] - positions[k])
    return colours[k] * w[..., None] + colours[k + 1] * (1 - w)[..., None]
""",
        "weights are swapped",
    ),
    "equal spacing": (
        _HEAD
        + """
    t = np.clip((values - vmin) / (vmax - vmin), 0, 1) * (len(colours) - 1)
    k = np.minimum(np.floor(t).astype(int), len(colours) - 2)
    w = (t - k)[..., None]
    return colours[k] * (1 - w) + colours[k + 1] * w
""",
        "spaced the control points equally",
    ),
    "np.interp": (
        """
def apply_colour_table(values, vmin, vmax, positions, colours):
    t = np.clip((np.asarray(values, float) - vmin) / (vmax - vmin), 0, 1)
    return np.stack([np.interp(t, positions, np.asarray(colours)[:, c]) for c in range(3)], axis=-1)
""",
        "np.interp is switched off",
    ),
}

_TABLE_OK = (
    """
def apply_colour_table(values, vmin, vmax, positions, colours):
    values, positions, colours = np.asarray(values, float), np.asarray(positions, float), np.asarray(colours, float)
    t = np.clip((values - vmin) / (vmax - vmin), 0, 1)
"""
    + _SEGMENT
)

WRONG_BANDED = {
    "n - 1 bands": (
        _TABLE_OK
        + """
def banded_colours(values, vmin, vmax, n_bands, positions, colours):
    t = np.clip((np.asarray(values, float) - vmin) / (vmax - vmin), 0, 1)
    band = np.floor(t * (n_bands - 1))
    return apply_colour_table(band / (n_bands - 1), 0, 1, positions, colours)
""",
        "off by one",
    ),
    "rounded": (
        _TABLE_OK
        + """
def banded_colours(values, vmin, vmax, n_bands, positions, colours):
    t = np.clip((np.asarray(values, float) - vmin) / (vmax - vmin), 0, 1)
    return apply_colour_table(np.round(t * (n_bands - 1)) / (n_bands - 1), 0, 1, positions, colours)
""",
        "half as wide",
    ),
    "band centres": (
        _TABLE_OK
        + """
def banded_colours(values, vmin, vmax, n_bands, positions, colours):
    t = np.clip((np.asarray(values, float) - vmin) / (vmax - vmin), 0, 1)
    band = np.minimum(np.floor(t * n_bands), n_bands - 1)
    return apply_colour_table((band + 0.5) / n_bands, 0, 1, positions, colours)
""",
        "band's centre",
    ),
    "continuous": (
        _TABLE_OK
        + """
def banded_colours(values, vmin, vmax, n_bands, positions, colours):
    return apply_colour_table(values, vmin, vmax, positions, colours)
""",
        "continuous colour map",
    ),
    "vmax one past the last band": (
        _TABLE_OK
        + """
def banded_colours(values, vmin, vmax, n_bands, positions, colours):
    palette = apply_colour_table(np.arange(n_bands) / (n_bands - 1), 0, 1, positions, colours)
    t = np.clip((np.asarray(values, float) - vmin) / (vmax - vmin), 0, 1)
    return palette[np.floor(t * n_bands).astype(int)]
""",
        "one past the last band",
    ),
}

_GRID = """
def height_field(heights, spacing, origin, scale):
    heights = np.asarray(heights, float)
    nx, ny = heights.shape
    X, Y = np.meshgrid(origin[0] + spacing[0] * np.arange(nx), origin[1] + spacing[1] * np.arange(ny), indexing="ij")
    vertices = np.column_stack([X.ravel(), Y.ravel(), scale * heights.ravel()])
"""
_CELLS = """
    faces = []
    for i in range(nx - 1):
        for j in range(ny - 1):
            a, b, c, d = i * ny + j, (i + 1) * ny + j, (i + 1) * ny + j + 1, i * ny + j + 1
            faces += [{first}, {second}]
    return vertices, np.array(faces)
"""


def _height(first="(a, b, c)", second="(a, c, d)", grid=_GRID):
    return grid + _CELLS.format(first=first, second=second)


WRONG_HEIGHT = {
    "inconsistent winding": (_height(second="(a, d, c)"), "half of your triangles are wound clockwise"),
    "all clockwise": (_height("(a, c, b)", "(a, d, c)"), "normals point down"),
    "other diagonal": (_height("(a, b, d)", "(b, c, d)"), "other diagonal"),
    "meshgrid xy": (_height(grid=_GRID.replace(', indexing="ij")', ")")), "indexing='xy'"),
    "x and y swapped": (
        _height(grid=_GRID.replace("X.ravel(), Y.ravel()", "Y.ravel(), X.ravel()")),
        "x and y are swapped",
    ),
    "index coordinates": (
        _height(grid=_GRID.replace("origin[0] + spacing[0] * ", "").replace("origin[1] + spacing[1] * ", "")),
        "index coordinates",
    ),
    "scale ignored": (
        _height(grid=_GRID.replace("scale * heights.ravel()", "heights.ravel()")),
        "scale * heights",
    ),
    "stride nx": (
        _height().replace(
            "i * ny + j, (i + 1) * ny + j, (i + 1) * ny + j + 1, i * ny + j + 1",
            "i * nx + j, (i + 1) * nx + j, (i + 1) * nx + j + 1, i * nx + j + 1",
        ),
        "i * ny + j",
    ),
    "a row of cells missing": (_height().replace("range(nx - 1)", "range(nx - 2)"), "gives the triangles"),
}

CATALOGUE = {
    "01.apply_colour_table": WRONG_TABLE,
    "01.banded_colours": WRONG_BANDED,
    "01.height_field": WRONG_HEIGHT,
}


@pytest.mark.parametrize(("exercise_id", "name", "source", "hint_words"), mistake_cases(CATALOGUE))
def test_typical_mistakes_lose_points_with_the_matching_hint(exercise_id, name, source, hint_words):
    assert_caught(exercise_id, source, hint_words, name=name)


def test_a_mesh_answer_of_the_wrong_form_is_told_what_to_return():
    _, _, outcomes = _judge(
        "01.height_field", "def height_field(h, s, o, k):\n    return np.zeros((4, 3))\n", seed=None
    )
    assert all(o.status == "fail" for o in outcomes)
    assert "(vertices, faces)" in outcomes[0].message


# -- the whole lesson through the grader ----------------------------------------------------------


def test_the_solution_scores_full_marks_and_the_stub_zero():
    assert_solution_full_and_stub_zero("01", 10)
