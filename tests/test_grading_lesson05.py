"""The graders of lesson 05 are tested: a correct independent implementation passes; each typical
mistake, written as a student would write it, loses points and gets its hint; stubs score zero."""

import pytest

from volvis_edu.grading.testing import (
    assert_caught,
    assert_passes,
    assert_solution_full_and_stub_zero,
    mistake_cases,
)

CORRECT_DECIDER = """
def asymptotic_decider(f00, f10, f01, f11, iso):
    saddle = (f00 * f11 - f10 * f01) / (f00 + f11 - f10 - f01)
    return saddle, bool(saddle >= iso)
"""

WRONG_DECIDER = {
    "wrong side": (CORRECT_DECIDER.replace("saddle >= iso", "saddle < iso"), "wrong side"),
    "face centre": (
        """
def asymptotic_decider(f00, f10, f01, f11, iso):
    centre = (f00 + f10 + f01 + f11) / 4
    return centre, centre >= iso
""",
        "centre",
    ),
    "plus in the numerator": (
        CORRECT_DECIDER.replace("f00 * f11 - f10 * f01", "f00 * f11 + f10 * f01"),
        "a minus",
    ),
    "iso ignored": (CORRECT_DECIDER.replace("saddle >= iso", "saddle >= 0"), "not with 0"),
}

CORRECT_HOLES = """
def count_holes(faces):
    uses = {}
    for a, b, c in np.asarray(faces).tolist():
        for e in ((a, b), (b, c), (c, a)):
            key = (min(e), max(e))
            uses[key] = uses.get(key, 0) + 1
    parent = {}

    def root(x):
        while parent.setdefault(x, x) != x:
            x = parent[x]
        return x

    boundary = [e for e, n in uses.items() if n == 1]
    for a, b in boundary:
        parent[root(a)] = root(b)
    return len({root(a) for a, _ in boundary})
"""

WRONG_HOLES = {
    "boundary edges counted": (
        """
def count_holes(faces):
    uses = {}
    for a, b, c in np.asarray(faces).tolist():
        for e in ((a, b), (b, c), (c, a)):
            key = (min(e), max(e))
            uses[key] = uses.get(key, 0) + 1
    return sum(1 for n in uses.values() if n == 1)
""",
        "number of boundary edges",
    ),
    "directed edges": (CORRECT_HOLES.replace("key = (min(e), max(e))", "key = e"), "same edge"),
}

CATALOGUE = {"05.asymptotic_decider": WRONG_DECIDER, "05.count_holes": WRONG_HOLES}


@pytest.mark.parametrize(
    ("exercise_id", "source"), [("05.asymptotic_decider", CORRECT_DECIDER), ("05.count_holes", CORRECT_HOLES)]
)
def test_a_correct_independent_implementation_passes_everything(exercise_id, source):
    assert_passes(exercise_id, source)


@pytest.mark.parametrize(("exercise_id", "name", "source", "hint_words"), mistake_cases(CATALOGUE))
def test_typical_mistakes_lose_points_with_the_matching_hint(exercise_id, name, source, hint_words):
    assert_caught(exercise_id, source, hint_words, name=name)


def test_the_solution_scores_full_marks_and_the_stub_zero():
    assert_solution_full_and_stub_zero("05", 6)
