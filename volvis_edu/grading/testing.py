"""Helpers for testing graders: run an implementation (source text) through the real worker.

Used by ``tests/test_grading_lessonNN.py``: every typical mistake, written as a student would,
must lose points and receive its hint; a correct independent implementation must pass.
"""

from __future__ import annotations

import textwrap

from .exercise import Outcome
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
