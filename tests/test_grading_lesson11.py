"""The graders of lesson 11 are tested: a correct independent implementation passes, the stubs
score zero, and each typical mistake, written as a student would, loses points with its hint."""

import pytest

from volvis_edu.grading.testing import (
    assert_caught,
    assert_passes,
    assert_solution_full_and_stub_zero,
    mistake_cases,
)

CORRECT = {
    "11.slice_axis": """
def slice_axis(direction):
    best, axis = -1.0, 0
    for a in range(3):
        if abs(direction[a]) > best:
            best, axis = abs(direction[a]), a
    return axis
""",
    "11.slice_opacity": """
def slice_opacity(alpha, direction, axis, spacing, unit_distance):
    length = math.sqrt(sum(c * c for c in direction))
    cos = abs(direction[axis]) / length
    distance = spacing[axis] / cos
    return 1.0 - np.power(1.0 - np.asarray(alpha, dtype=float), distance / unit_distance)
""",
    "11.footprint_table": """
def footprint_table(size, radius):
    h = 2.0 * radius / (size - 1)
    table = np.zeros((size, size))
    edge = math.exp(-radius * radius / 2)
    for i in range(size):
        for j in range(size):
            x, y = -radius + i * h, -radius + j * h
            if x * x + y * y < radius * radius:
                table[i, j] = math.exp(-(x * x + y * y) / 2) - edge
    return table / (table.sum() * h * h)
""",
    "11.composite_slices": """
def composite_slices(slices):
    slices = np.asarray(slices, dtype=float)
    n, h, w, _ = slices.shape
    out = np.zeros((h, w, 4))
    for row in range(h):
        for col in range(w):
            colour, alpha = np.zeros(3), 0.0
            for k in reversed(range(n)):
                a = slices[k, row, col, 3]
                colour = a * slices[k, row, col, :3] + (1 - a) * colour
                alpha = a + (1 - a) * alpha
            out[row, col, :3], out[row, col, 3] = colour, alpha
    return out
""",
}

WRONG = {
    "11.slice_axis": {
        "no absolute value": (
            """
def slice_axis(direction):
    return int(np.argmax(direction))
""",
            "absolute values",
        ),
        "most perpendicular axis": (
            """
def slice_axis(direction):
    return int(np.argmin(np.abs(direction)))
""",
            "edge-on",
        ),
    },
    "11.slice_opacity": {
        "no oblique correction": (
            """
def slice_opacity(alpha, direction, axis, spacing, unit_distance):
    return 1 - (1 - np.asarray(alpha)) ** (spacing[axis] / unit_distance)
""",
            "not for the angle",
        ),
        "times cos": (
            """
def slice_opacity(alpha, direction, axis, spacing, unit_distance):
    d = np.asarray(direction, float) / np.linalg.norm(direction)
    return 1 - (1 - np.asarray(alpha)) ** (spacing[axis] * abs(d[axis]) / unit_distance)
""",
            "LONGER",
        ),
        "direction not normalised": (
            """
def slice_opacity(alpha, direction, axis, spacing, unit_distance):
    return 1 - (1 - np.asarray(alpha)) ** (spacing[axis] / abs(direction[axis]) / unit_distance)
""",
            "UNIT direction",
        ),
        "linear in the distance": (
            """
def slice_opacity(alpha, direction, axis, spacing, unit_distance):
    d = np.asarray(direction, float) / np.linalg.norm(direction)
    return np.minimum(np.asarray(alpha) * spacing[axis] / abs(d[axis]) / unit_distance, 1.0)
""",
            "transparencies multiply",
        ),
    },
    "11.footprint_table": {
        "not normalised": (
            """
def footprint_table(size, radius):
    x = np.linspace(-radius, radius, size)
    r2 = x[:, None] ** 2 + x[None, :] ** 2
    return np.where(r2 < radius**2, np.exp(-r2 / 2) - np.exp(-radius**2 / 2), 0.0)
""",
            "integrates to 1",
        ),
        "sum of entries is 1": (
            """
def footprint_table(size, radius):
    x = np.linspace(-radius, radius, size)
    r2 = x[:, None] ** 2 + x[None, :] ** 2
    t = np.where(r2 < radius**2, np.exp(-r2 / 2) - np.exp(-radius**2 / 2), 0.0)
    return t / t.sum()
""",
            "plain sum",
        ),
        "cut off with a step": (
            """
def footprint_table(size, radius):
    x = np.linspace(-radius, radius, size)
    h = x[1] - x[0]
    r2 = x[:, None] ** 2 + x[None, :] ** 2
    t = np.where(r2 < radius**2, np.exp(-r2 / 2), 0.0)
    return t / (t.sum() * h * h)
""",
            "without a step",
        ),
        "wrong width": (
            """
def footprint_table(size, radius):
    x = np.linspace(-radius, radius, size)
    h = x[1] - x[0]
    r2 = x[:, None] ** 2 + x[None, :] ** 2
    t = np.where(r2 < radius**2, np.exp(-r2) - np.exp(-radius**2), 0.0)
    return t / (t.sum() * h * h)
""",
            "standard deviation",
        ),
    },
    "11.composite_slices": {
        "slices in the wrong order": (
            """
def composite_slices(slices):
    s = np.asarray(slices, float)
    colour = np.zeros(s.shape[1:3] + (3,))
    alpha = np.zeros(s.shape[1:3] + (1,))
    for k in range(len(s)):
        a = s[k, ..., 3:]
        colour = a * s[k, ..., :3] + (1 - a) * colour
        alpha = a + (1 - a) * alpha
    return np.concatenate([colour, alpha], axis=-1)
""",
            "LAST slice",
        ),
        "colour not weighted": (
            """
def composite_slices(slices):
    s = np.asarray(slices, float)
    colour = np.zeros(s.shape[1:3] + (3,))
    alpha = np.zeros(s.shape[1:3] + (1,))
    for k in range(len(s) - 1, -1, -1):
        a = s[k, ..., 3:]
        colour = s[k, ..., :3] + (1 - a) * colour
        alpha = a + (1 - a) * alpha
    return np.concatenate([colour, alpha], axis=-1)
""",
            "alpha * colour",
        ),
        "opacities added": (
            """
def composite_slices(slices):
    s = np.asarray(slices, float)
    colour = np.zeros(s.shape[1:3] + (3,))
    alpha = np.zeros(s.shape[1:3] + (1,))
    for k in range(len(s) - 1, -1, -1):
        a = s[k, ..., 3:]
        colour = a * s[k, ..., :3] + (1 - a) * colour
        alpha = np.minimum(alpha + a, 1)
    return np.concatenate([colour, alpha], axis=-1)
""",
            "do not add up",
        ),
    },
}


@pytest.mark.parametrize("exercise_id", list(CORRECT))
def test_a_correct_independent_implementation_passes_everything(exercise_id):
    outcomes = assert_passes(exercise_id, CORRECT[exercise_id])
    assert any(o.case.hidden for o in outcomes)


@pytest.mark.parametrize(("exercise_id", "name", "source", "hint_words"), mistake_cases(WRONG))
def test_typical_mistakes_lose_points_with_the_matching_hint(exercise_id, name, source, hint_words):
    assert_caught(exercise_id, source, hint_words, name=name)


def test_the_solution_scores_full_marks_and_the_stub_zero():
    assert_solution_full_and_stub_zero("11", 8)
