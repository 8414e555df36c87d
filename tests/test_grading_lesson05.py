"""The graders of lesson 05 are tested: a correct independent implementation passes; each typical
mistake, written as a student would write it, loses points and gets its hint; stubs score zero."""

import pytest

from volvis_edu._paths import lessons_dir, solutions_dir
from volvis_edu.grading.grader import grade_all, write_report
from volvis_edu.grading.testing import judge_source as _judge


def judge_source(exercise_id: str, source: str):
    score, hints, _ = _judge(exercise_id, source)
    return score, hints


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
    score, hints = judge_source(exercise_id, source)
    assert score == 1.0 and not hints, hints


@pytest.mark.parametrize(("exercise_id", "name"), [(e, n) for e, cat in CATALOGUE.items() for n in cat])
def test_typical_mistakes_lose_points_with_the_matching_hint(exercise_id, name):
    source, hint_words = CATALOGUE[exercise_id][name]
    score, hints = judge_source(exercise_id, source)
    assert score < 1.0, f"{name}: the wrong implementation got full marks"
    assert any(hint_words in h for h in hints), f"{name}: hints given were {hints}"


def test_solutions_get_full_marks_and_stubs_zero():
    (solved,) = grade_all(sorted(solutions_dir().glob("05_*.ipynb")), seed="class-secret", progress=False)
    assert solved["score"] == solved["max_score"] == 6, write_report([solved], "text")
    (stub,) = grade_all(sorted(lessons_dir().glob("05_*.ipynb")), progress=False)
    assert stub["score"] == 0 and stub["max_score"] == 6
    assert {c["status"] for e in stub["exercises"] for c in e["cases"]} == {"not_implemented"}
