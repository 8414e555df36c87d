"""The graders of lesson 10 are tested: a correct independent implementation passes, the stubs
score zero, and each typical mistake, written as a student would, loses points with its hint."""

import pytest

from volvis_edu.grading.testing import (
    assert_caught,
    assert_passes,
    assert_solution_full_and_stub_zero,
    mistake_cases,
)

CORRECT = {
    "10.apply_transfer_function": """
def apply_transfer_function(values, opacity_points, color_points):
    values = np.asarray(values, dtype=float)
    out = np.zeros((len(values), 4))
    for n, v in enumerate(values):
        for column, (points, first) in enumerate([(color_points, 1), (color_points, 2), (color_points, 3),
                                                  (opacity_points, 1)]):
            xs = [p[0] for p in points]
            ys = [p[first] for p in points]
            if v <= xs[0]:
                out[n, column] = ys[0]
            elif v >= xs[-1]:
                out[n, column] = ys[-1]
            else:
                k = next(i for i in range(len(xs) - 1) if xs[i] <= v <= xs[i + 1])
                f = (v - xs[k]) / (xs[k + 1] - xs[k])
                out[n, column] = ys[k] + f * (ys[k + 1] - ys[k])
    return out
""",
    "10.shade_sample": """
def shade_sample(color, gradient, light, view, ambient, diffuse, specular, shininess):
    g = np.asarray(gradient, float)
    n = -g / math.sqrt(g @ g)
    l = np.asarray(light, float) / np.linalg.norm(light)
    v = np.asarray(view, float) / np.linalg.norm(view)
    h = (l + v) / np.linalg.norm(l + v)
    spec = specular * max(n @ h, 0.0) ** shininess
    return np.asarray(color, float) * (ambient + diffuse * max(n @ l, 0.0)) + spec
""",
    "10.gradient_opacity": """
def gradient_opacity(alphas, gradients, g_low, g_high):
    m = np.sqrt((np.asarray(gradients, float) ** 2).sum(axis=1))
    factor = np.minimum(np.maximum((m - g_low) / (g_high - g_low), 0.0), 1.0)
    return np.asarray(alphas, float) * factor
""",
}

WRONG = {
    "10.apply_transfer_function": {
        "nearest control point": (
            """
def apply_transfer_function(values, opacity_points, color_points):
    op, cp = np.asarray(opacity_points, float), np.asarray(color_points, float)
    out = []
    for v in values:
        a = op[np.argmin(np.abs(op[:, 0] - v)), 1]
        c = cp[np.argmin(np.abs(cp[:, 0] - v)), 1:]
        out.append([*c, a])
    return np.array(out)
""",
            "nearest control point",
        ),
        "colour premultiplied": (
            """
def apply_transfer_function(values, opacity_points, color_points):
    op, cp = np.asarray(opacity_points, float), np.asarray(color_points, float)
    a = np.interp(values, op[:, 0], op[:, 1])
    rgb = np.stack([np.interp(values, cp[:, 0], cp[:, c]) for c in (1, 2, 3)], axis=1)
    return np.column_stack([rgb * a[:, None], a])
""",
            "not multiplied by alpha",
        ),
        "no clamping at the ends": (
            """
def apply_transfer_function(values, opacity_points, color_points):
    def lerp(points, col, v):
        points = np.asarray(points, float)
        k = min(max(np.searchsorted(points[:, 0], v) - 1, 0), len(points) - 2)
        f = (v - points[k, 0]) / (points[k + 1, 0] - points[k, 0])
        return points[k, col] + f * (points[k + 1, col] - points[k, col])
    return np.array([[lerp(color_points, 1, v), lerp(color_points, 2, v), lerp(color_points, 3, v),
                      lerp(opacity_points, 1, v)] for v in values])
""",
            "keep the end values",
        ),
    },
    "10.shade_sample": {
        "normal pointing the wrong way": (
            """
def shade_sample(color, gradient, light, view, ambient, diffuse, specular, shininess):
    n = np.asarray(gradient, float) / np.linalg.norm(gradient)
    l = np.asarray(light, float) / np.linalg.norm(light)
    v = np.asarray(view, float) / np.linalg.norm(view)
    h = (l + v) / np.linalg.norm(l + v)
    return np.asarray(color) * (ambient + diffuse * max(n @ l, 0)) + specular * max(n @ h, 0) ** shininess
""",
            "normal points the wrong way",
        ),
        "gradient not normalised": (
            """
def shade_sample(color, gradient, light, view, ambient, diffuse, specular, shininess):
    n = -np.asarray(gradient, float)
    l = np.asarray(light, float) / np.linalg.norm(light)
    v = np.asarray(view, float) / np.linalg.norm(view)
    h = (l + v) / np.linalg.norm(l + v)
    return np.asarray(color) * (ambient + diffuse * max(n @ l, 0)) + specular * max(n @ h, 0) ** shininess
""",
            "normalise the normal",
        ),
        "Phong instead of Blinn-Phong": (
            """
def shade_sample(color, gradient, light, view, ambient, diffuse, specular, shininess):
    n = -np.asarray(gradient, float) / np.linalg.norm(gradient)
    l = np.asarray(light, float) / np.linalg.norm(light)
    v = np.asarray(view, float) / np.linalg.norm(view)
    r = 2 * (n @ l) * n - l
    return np.asarray(color) * (ambient + diffuse * max(n @ l, 0)) + specular * max(r @ v, 0) ** shininess
""",
            "half vector",
        ),
        "negative diffuse light": (
            """
def shade_sample(color, gradient, light, view, ambient, diffuse, specular, shininess):
    n = -np.asarray(gradient, float) / np.linalg.norm(gradient)
    l = np.asarray(light, float) / np.linalg.norm(light)
    v = np.asarray(view, float) / np.linalg.norm(view)
    h = (l + v) / np.linalg.norm(l + v)
    return np.asarray(color) * (ambient + diffuse * (n @ l)) + specular * max(n @ h, 0) ** shininess
""",
            "max(n . l, 0)",
        ),
    },
    "10.gradient_opacity": {
        "squared magnitude": (
            """
def gradient_opacity(alphas, gradients, g_low, g_high):
    m = (np.asarray(gradients) ** 2).sum(axis=1)
    return np.asarray(alphas) * np.clip((m - g_low) / (g_high - g_low), 0, 1)
""",
            "not its square",
        ),
        "no clamp": (
            """
def gradient_opacity(alphas, gradients, g_low, g_high):
    m = np.linalg.norm(gradients, axis=1)
    return np.asarray(alphas) * (m - g_low) / (g_high - g_low)
""",
            "clip",
        ),
        "factor instead of scaled opacity": (
            """
def gradient_opacity(alphas, gradients, g_low, g_high):
    m = np.linalg.norm(gradients, axis=1)
    return np.clip((m - g_low) / (g_high - g_low), 0, 1)
""",
            "multiply the sample's opacity",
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
    assert_solution_full_and_stub_zero("10", 8)
