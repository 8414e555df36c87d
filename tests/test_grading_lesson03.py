"""The graders of lesson 03 are tested: a correct independent implementation passes, the stubs
score zero, and each typical mistake, written as a student would write it, loses points and
gets its hint."""

import numpy as np
import pytest

from volvis_edu import squares
from volvis_edu.grading.grader import grade_all
from volvis_edu.grading.registry import get_exercise
from volvis_edu.grading.testing import (
    assert_caught,
    assert_passes,
    assert_solution_full_and_stub_zero,
    mistake_cases,
)
from volvis_edu.grading.testing import judge_source as _judge

CORRECT = {
    "03.case_index": """
def case_index(values, iso):
    v = np.asarray(values) >= iso
    return (v[:-1, :-1] * 1 + v[1:, :-1] * 2 + v[1:, 1:] * 4 + v[:-1, 1:] * 8).astype(int)
""",
    "03.edge_crossing": """
def edge_crossing(fa, fb, iso):
    fa = np.asarray(fa, float)
    return (iso - fa) / (np.asarray(fb, float) - fa)
""",
    "03.decide_ambiguous": """
def decide_ambiguous(f0, f1, f2, f3, iso):
    f0, f1, f2, f3 = (np.asarray(f, float) - iso for f in (f0, f1, f2, f3))
    # shifted by iso, the saddle is above iso when its shifted value is >= 0
    return (f0 * f2 - f1 * f3) / (f0 + f2 - f1 - f3) >= 0
""",
}

# One student's whole contour: a per-cell loop; the variants below change one thing each.
CONTOUR = """
def contour_segments(field, iso):
    f = np.asarray(field, float)
    nx, ny = f.shape
    corner = [(0, 0), (1, 0), (1, 1), (0, 1)]
    segs = []
    for i in range(nx - 1):
        for j in range(ny - 1):
            v = [f[i + a, j + b] for a, b in corner]
            up = [x >= iso for x in v]                                  # CLASSIFY

            def point(e):
                a, b = e, (e + 1) % 4
                t = (iso - v[a]) / (v[b] - v[a])                        # INTERPOLATE
                (ai, aj), (bi, bj) = corner[a], corner[b]
                return (i + ai + t * (bi - ai), j + aj + t * (bj - aj))

            outs = [e for e in range(4) if up[e] and not up[(e + 1) % 4]]
            ins = [e for e in range(4) if not up[e] and up[(e + 1) % 4]]
            if len(outs) == 1:
                segs.append((point(outs[0]), point(ins[0])))            # ORIENT
            elif len(outs) == 2:
                s = (v[0] * v[2] - v[1] * v[3]) / (v[0] + v[2] - v[1] - v[3])
                for e in outs:
                    to = (e + 1) % 4 if s >= iso else (e - 1) % 4       # DECIDE
                    segs.append((point(e), point(to)))                  # ORIENT2
    return np.array(segs, dtype=float).reshape(-1, 2, 2)
"""


def _variant(old: str, new: str) -> str:
    assert old in CONTOUR
    return CONTOUR.replace(old, new)


CORRECT["03.contour_segments"] = CONTOUR

WRONG = {
    "03.case_index": {
        "inverted bits": (
            """
def case_index(values, iso):
    below = np.asarray(values) < iso
    return below[:-1, :-1] + 2 * below[1:, :-1] + 4 * below[1:, 1:] + 8 * below[:-1, 1:]
""",
            "every bit is inverted",
        ),
        "reading order": (
            """
def case_index(values, iso):
    v = (np.asarray(values) >= iso).astype(int)
    nx, ny = v.shape
    out = np.zeros((nx - 1, ny - 1), int)
    for i in range(nx - 1):
        for j in range(ny - 1):
            # corners left to right, bottom to top
            out[i, j] = v[i, j] + 2 * v[i + 1, j] + 4 * v[i, j + 1] + 8 * v[i + 1, j + 1]
    return out
""",
            "reading order",
        ),
        "x and y swapped": (
            """
def case_index(values, iso):
    v = (np.asarray(values) >= iso).astype(int)
    return v[:-1, :-1] + 2 * v[:-1, 1:] + 4 * v[1:, 1:] + 8 * v[1:, :-1]
""",
            "swapped the two axes",
        ),
        "bits reversed": (
            """
def case_index(values, iso):
    v = (np.asarray(values) >= iso).astype(int)
    return 8 * v[:-1, :-1] + 4 * v[1:, :-1] + 2 * v[1:, 1:] + v[:-1, 1:]
""",
            "bit order is reversed",
        ),
        "strict comparison": (
            """
def case_index(values, iso):
    v = (np.asarray(values) > iso).astype(int)
    return v[:-1, :-1] + 2 * v[1:, :-1] + 4 * v[1:, 1:] + 8 * v[:-1, 1:]
""",
            "not >",
        ),
    },
    "03.edge_crossing": {
        "midpoints": (
            """
def edge_crossing(fa, fb, iso):
    return np.ones_like(np.asarray(fa, float)) / 2
""",
            "midpoint",
        ),
        "from the other end": (
            """
def edge_crossing(fa, fb, iso):
    fa, fb = np.asarray(fa, float), np.asarray(fb, float)
    return (iso - fb) / (fa - fb)
""",
            "measured from b",
        ),
        "absolute value": (
            """
def edge_crossing(fa, fb, iso):
    fa, fb = np.asarray(fa, float), np.asarray(fb, float)
    return (iso - fa) / abs(fb - fa)
""",
            "keep the sign",
        ),
    },
    "03.decide_ambiguous": {
        "fixed choice (separate)": (
            """
def decide_ambiguous(f0, f1, f2, f3, iso):
    return np.zeros(len(f0), dtype=bool)
""",
            "fixed choice",
        ),
        "fixed choice (join)": (
            """
def decide_ambiguous(f0, f1, f2, f3, iso):
    return np.full(np.shape(f0), True)
""",
            "fixed choice",
        ),
        "centre average": (
            """
def decide_ambiguous(f0, f1, f2, f3, iso):
    centre = 0.25 * (np.asarray(f0) + np.asarray(f1) + np.asarray(f2) + np.asarray(f3))
    return centre >= iso
""",
            "not at its saddle",
        ),
        "comparison reversed": (
            """
def decide_ambiguous(f0, f1, f2, f3, iso):
    f0, f1, f2, f3 = (np.asarray(f, float) for f in (f0, f1, f2, f3))
    saddle = (f0 * f2 - f1 * f3) / (f0 + f2 - f1 - f3)
    return saddle <= iso
""",
            "opposite",
        ),
        "adjacent corners": (
            """
def decide_ambiguous(f0, f1, f2, f3, iso):
    f0, f1, f2, f3 = (np.asarray(f, float) for f in (f0, f1, f2, f3))
    saddle = (f0 * f1 - f2 * f3) / (f0 + f1 - f2 - f3)
    return saddle >= iso
""",
            "pairs opposite corners",
        ),
    },
    "03.contour_segments": {
        "midpoints": (_variant("t = (iso - v[a]) / (v[b] - v[a])", "t = 0.5"), "midpoints of the edges"),
        "fixed choice (separate)": (
            _variant("(e + 1) % 4 if s >= iso else (e - 1) % 4", "(e - 1) % 4"),
            "always separates",
        ),
        "fixed choice (join)": (
            _variant("(e + 1) % 4 if s >= iso else (e - 1) % 4", "(e + 1) % 4"),
            "always joins",
        ),
        "inverted bits": (_variant("up = [x >= iso for x in v]", "up = [x < iso for x in v]"), "BELOW"),
        "reversed": (
            _variant(
                "segs.append((point(outs[0]), point(ins[0])))", "segs.append((point(ins[0]), point(outs[0])))"
            ).replace("segs.append((point(e), point(to)))", "segs.append((point(to), point(e)))"),
            "all your segments run the wrong way",
        ),
        "orientation lost": (
            _variant(
                "segs.append((point(outs[0]), point(ins[0])))",
                "segs.append(sorted((point(outs[0]), point(ins[0]))))",
            ).replace("segs.append((point(e), point(to)))", "segs.append(sorted((point(e), point(to))))"),
            "some run the wrong way",
        ),
    },
}


@pytest.mark.parametrize("exercise_id", sorted(CORRECT))
def test_a_correct_independent_implementation_passes_everything(exercise_id):
    assert_passes(exercise_id, CORRECT[exercise_id])


@pytest.mark.parametrize(("exercise_id", "name", "source", "hint_words"), mistake_cases(WRONG))
def test_typical_mistakes_lose_points_with_the_matching_hint(exercise_id, name, source, hint_words):
    assert_caught(exercise_id, source, hint_words, name=name)


def test_each_mistake_already_fails_a_public_case():
    """Students see their mistake in the notebook's check, not only in the final grade."""
    for exercise_id, catalogue in WRONG.items():
        for name, (source, _) in catalogue.items():
            score, _, _ = _judge(exercise_id, source, seed=None)
            assert score < 1.0, f"{exercise_id} {name}: passes every public case"


def test_public_cases_are_far_from_ties():
    """Rounding cannot flip a decision: no ambiguous cell's saddle sits within 1e-3 of iso."""
    for case in get_exercise("03.contour_segments").cases(seed=3):
        field, iso = case.args
        f = np.asarray(field, float)
        cells = np.argwhere(np.isin(squares.square_case_index(f, iso), squares.AMBIGUOUS_CASES))
        s = [squares.saddle_value(f[i, j], f[i + 1, j], f[i + 1, j + 1], f[i, j + 1]) for i, j in cells]
        assert np.abs(np.asarray(s) - iso).min(initial=1.0) > 1e-3, case.name
        assert np.abs(f - iso).min() > 1e-6, case.name
    for case in get_exercise("03.decide_ambiguous").cases(seed=3):
        assert np.abs(squares.saddle_value(*case.args[:4]) - case.args[4]).min() > 1e-6, case.name


def test_segment_comparator_says_what_differs():
    compare = get_exercise("03.contour_segments").compare
    ref = squares.contour_segments(np.array([[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0]]), 0.5)
    assert compare(ref[::-1], ref).ok  # order of segments is free
    verdict = compare(ref[:, ::-1], ref)
    assert not verdict.ok and "run the wrong way" in verdict.message
    verdict = compare(ref[:2], ref)
    assert not verdict.ok and "2 segments where 4 were expected" in verdict.message
    verdict = compare(np.zeros((4, 3)), ref)
    assert not verdict.ok and "(m, 2, 2)" in verdict.message
    assert compare([], np.empty((0, 2, 2))).ok


def _grade(paths, **kw):
    return grade_all([str(p) for p in paths], progress=False, **kw)


def test_the_solution_scores_full_marks_and_the_stub_zero():
    assert_solution_full_and_stub_zero("03", 10)
