"""The graders of lesson 09 are tested: a correct independent implementation passes, the stubs
score zero, and each typical mistake, written as a student would, loses points with its hint."""

import pytest

from volvis_edu.grading.testing import (
    assert_caught,
    assert_passes,
    assert_solution_full_and_stub_zero,
    mistake_cases,
)

CORRECT = {
    "09.slab_opacity": """
def slab_opacity(alpha, thickness, reference):
    transparency = (1.0 - np.asarray(alpha, dtype=float)) ** (thickness / reference)
    return 1.0 - transparency
""",
    "09.front_to_back": """
def front_to_back(colors, alphas):
    total = np.zeros(4)
    for c, a in zip(colors, alphas):
        seen = 1.0 - total[3]
        total[:3] += seen * a * np.asarray(c)
        total[3] += seen * a
    return total
""",
    "09.back_to_front": """
def back_to_front(colors, alphas):
    out = np.zeros(4)
    for c, a in zip(colors[::-1], alphas[::-1]):
        out[:3] = a * np.asarray(c) + (1 - a) * out[:3]
        out[3] = a + (1 - a) * out[3]
    return out
""",
    "09.mip_ray": """
def mip_ray(samples, step):
    best, where = -math.inf, 0
    for i, s in enumerate(samples):
        if s > best:
            best, where = s, i
    return np.array([best, where * step])
""",
    "09.early_termination": """
def composite_until(colors, alphas, threshold):
    rgb, a, n = np.zeros(3), 0.0, 0
    for c, alpha in zip(colors, alphas):
        rgb = rgb + (1 - a) * alpha * np.asarray(c)
        a = a + (1 - a) * alpha
        n += 1
        if a >= threshold:
            break
    return np.array([*rgb, a, n])
""",
}

WRONG = {
    "09.slab_opacity": {
        "linear (0.4 instead of 0.55)": (
            "def slab_opacity(alpha, thickness, reference):\n    return np.asarray(alpha) * thickness / reference\n",
            "not proportional to thickness",
        ),
        "not corrected": (
            "def slab_opacity(alpha, thickness, reference):\n    return alpha\n",
            "returned alpha unchanged",
        ),
        "exponent upside down": (
            "def slab_opacity(alpha, thickness, reference):\n"
            "    return 1 - (1 - np.asarray(alpha)) ** (reference / thickness)\n",
            "not reference / thickness",
        ),
        "transparency": (
            "def slab_opacity(alpha, thickness, reference):\n"
            "    return (1 - np.asarray(alpha)) ** (thickness / reference)\n",
            "opacity is 1 minus that",
        ),
    },
    "09.front_to_back": {
        "back-to-front formula used front to back": (
            """
def front_to_back(colors, alphas):
    C, A = np.zeros(3), 0.0
    for i in range(len(alphas)):
        C = alphas[i] * colors[i] + (1 - alphas[i]) * C
        A = alphas[i] + (1 - alphas[i]) * A
    return np.array([*C, A])
""",
            "puts the first sample BEHIND",
        ),
        "colour not premultiplied by alpha": (
            """
def front_to_back(colors, alphas):
    C, A = np.zeros(3), 0.0
    for i in range(len(alphas)):
        C = C + (1 - A) * colors[i]
        A = A + (1 - A) * alphas[i]
    return np.array([*C, A])
""",
            "multiply each sample's colour by its alpha",
        ),
        "no (1 - A)": (
            """
def front_to_back(colors, alphas):
    C, A = np.zeros(3), 0.0
    for i in range(len(alphas)):
        C = C + alphas[i] * colors[i]
        A = A + (1 - A) * alphas[i]
    return np.array([*C, A])
""",
            "dimmed by everything in front",
        ),
        "opacities added": (
            """
def front_to_back(colors, alphas):
    C, A = np.zeros(3), 0.0
    for i in range(len(alphas)):
        C = C + (1 - A) * alphas[i] * colors[i]
        A = A + (1 - A) * alphas[i]
    return np.array([*C, np.sum(alphas)])
""",
            "transparencies multiply",
        ),
    },
    "09.back_to_front": {
        "loop from the front": (
            """
def back_to_front(colors, alphas):
    C, A = np.zeros(3), 0.0
    for c, a in zip(colors, alphas):
        C = a * c + (1 - a) * C
        A = a + (1 - a) * A
    return np.array([*C, A])
""",
            "starting with the LAST one",
        ),
        "colour not premultiplied by alpha": (
            """
def back_to_front(colors, alphas):
    C, A = np.zeros(3), 0.0
    for c, a in zip(colors[::-1], alphas[::-1]):
        C = c + (1 - a) * C
        A = a + (1 - a) * A
    return np.array([*C, A])
""",
            "multiply each sample's colour by its alpha",
        ),
        "weights swapped": (
            """
def back_to_front(colors, alphas):
    C, A = np.zeros(3), 0.0
    for c, a in zip(colors[::-1], alphas[::-1]):
        C = (1 - a) * c + a * C
        A = a + (1 - a) * A
    return np.array([*C, A])
""",
            "covers a fraction alpha",
        ),
    },
    "09.mip_ray": {
        "last maximum": (
            """
def mip_ray(samples, step):
    best, where = -1e300, 0
    for i, s in enumerate(samples):
        if s >= best:
            best, where = s, i
    return np.array([best, where * step])
""",
            "FIRST one",
        ),
        "index, not depth": (
            "def mip_ray(samples, step):\n    return np.array([np.max(samples), np.argmax(samples)])\n",
            "index times step",
        ),
        "average intensity": (
            "def mip_ray(samples, step):\n    return np.array([np.mean(samples), np.argmax(samples) * step])\n",
            "average along the ray",
        ),
    },
    "09.early_termination": {
        "no early termination when asked": (
            """
def composite_until(colors, alphas, threshold):
    rgb, a, n = np.zeros(3), 0.0, 0
    for c, alpha in zip(colors, alphas):
        rgb = rgb + (1 - a) * alpha * np.asarray(c)
        a = a + (1 - a) * alpha
        n += 1
    return np.array([*rgb, a, n])
""",
            "went on to the last sample",
        ),
        "stops before the sample that crosses the threshold": (
            """
def composite_until(colors, alphas, threshold):
    rgb, a, n = np.zeros(3), 0.0, 0
    for c, alpha in zip(colors, alphas):
        if a + (1 - a) * alpha >= threshold:
            break
        rgb = rgb + (1 - a) * alpha * np.asarray(c)
        a = a + (1 - a) * alpha
        n += 1
    return np.array([*rgb, a, n])
""",
            "THEN stop",
        ),
        "transparency compared": (
            """
def composite_until(colors, alphas, threshold):
    rgb, a, n = np.zeros(3), 0.0, 0
    for c, alpha in zip(colors, alphas):
        rgb = rgb + (1 - a) * alpha * np.asarray(c)
        a = a + (1 - a) * alpha
        n += 1
        if 1 - a >= threshold:
            break
    return np.array([*rgb, a, n])
""",
            "1 - A is the transparency",
        ),
        "index returned": (
            """
def composite_until(colors, alphas, threshold):
    rgb, a = np.zeros(3), 0.0
    for i in range(len(alphas)):
        rgb = rgb + (1 - a) * alphas[i] * np.asarray(colors[i])
        a = a + (1 - a) * alphas[i]
        if a >= threshold:
            break
    return np.array([*rgb, a, i])
""",
            "plus 1",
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
    assert_solution_full_and_stub_zero("09", 10)
