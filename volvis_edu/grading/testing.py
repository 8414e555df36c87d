"""Helpers for testing graders: run an implementation (source text) through the real worker.

Used by ``tests/test_grading_lessonNN.py``: every typical mistake, written as a student would,
must lose points and receive its hint (:func:`assert_caught`, :func:`mistake_cases`); a correct
independent implementation must pass (:func:`assert_passes`); the solution notebook must score
full marks and the student stub zero (:func:`assert_solution_full_and_stub_zero`).
"""

from __future__ import annotations

import textwrap

from .._paths import lessons_dir, solutions_dir
from .exercise import Outcome
from .grader import grade_all, write_report
from .registry import get_exercise
from .sandbox import Limits, Session

PRELUDE = "import numpy as np\n"


def judge_source(
    exercise_id: str, source: str, *, seed: int | None = 2024
) -> tuple[float, set[str], list[Outcome]]:
    """Fraction of cases passed, the set of hints given, and the outcomes, for ``source``.

    The cases are the public ones plus, when ``seed`` is not None, the hidden ones.
    """
    ex = get_exercise(exercise_id)
    cases = ex.cases(seed=seed)
    with Session(
        [(0, PRELUDE + textwrap.dedent(source))],
        limits=Limits(call_timeout=max(ex.timeout, 5.0)),
        forbidden=ex.forbidden,
    ) as session:
        outcomes = []
        for case in cases:
            args, kwargs = case.copy_args()
            r = session.call(ex.function, args, kwargs)
            outcomes.append(ex.judge(case, r.status, r.value, error=r.error, output=r.output))
    passed = sum(o.passed for o in outcomes) / len(outcomes)
    return passed, {o.hint for o in outcomes if not o.passed}, outcomes


def assert_passes(exercise_id: str, source: str, *, seed: int | None = 2024) -> list[Outcome]:
    """Assert that ``source`` (a correct implementation) passes every case, hidden ones included."""
    score, _hints, outcomes = judge_source(exercise_id, source, seed=seed)
    failed = [o.feedback() for o in outcomes if not o.passed]
    assert score == 1.0 and not failed, f"{exercise_id}: a correct implementation failed: {failed}"
    return outcomes


def assert_caught(exercise_id: str, source: str, hint_words, *, name: str = "") -> set[str]:
    """Assert that ``source`` (a typical mistake) loses points and gets the right hint.

    ``hint_words``: words one of the hints must contain, or a tuple of alternatives (a mistake
    that shows up as either of two symptoms, depending on the case).
    """
    alternatives = (hint_words,) if isinstance(hint_words, str) else tuple(hint_words)
    score, hints, _ = judge_source(exercise_id, source)
    label = f"{exercise_id} {name}".strip()
    assert score < 1.0, f"{label}: the wrong implementation got full marks"
    assert any(words in h for h in hints for words in alternatives), (
        f"{label}: expected a hint with one of {alternatives}, got {hints}"
    )
    return hints


def mistake_cases(catalogue: dict[str, dict[str, tuple[str, str]]]) -> list:
    """One ``pytest.param(exercise_id, name, source, hint_words)`` per mistake of a catalogue.

    A catalogue maps an exercise id to ``{mistake name: (source, words its hint must contain)}``;
    the test ids are ``exercise_id:name``.
    """
    import pytest

    return [
        pytest.param(ex, name, src, words, id=f"{ex}:{name}")
        for ex, mistakes in catalogue.items()
        for name, (src, words) in mistakes.items()
    ]


def assert_solution_full_and_stub_zero(lesson: str, max_score: int, *, seed: str = "class-secret"):
    """Grade lesson ``lesson``'s solution notebook (with hidden cases) and its student stub.

    The solution must score ``max_score`` out of ``max_score`` and include hidden cases; the stub
    must score 0 with every case reported as not implemented. Returns both results.
    """
    (solved,) = grade_all(
        sorted(str(p) for p in solutions_dir().glob(f"{lesson}_*.ipynb")), seed=seed, progress=False
    )
    assert solved["score"] == solved["max_score"] == max_score, write_report([solved], "text")
    assert any(c["hidden"] for e in solved["exercises"] for c in e["cases"]), "no hidden case was graded"
    (stub,) = grade_all(sorted(str(p) for p in lessons_dir().glob(f"{lesson}_*.ipynb")), progress=False)
    assert stub["score"] == 0 and stub["max_score"] == max_score, write_report([stub], "text")
    assert {c["status"] for e in stub["exercises"] for c in e["cases"]} == {"not_implemented"}
    return solved, stub
