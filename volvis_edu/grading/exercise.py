"""Exercise declarations: what a student writes, how it is checked, what to tell them.

An exercise is declared once (see ``volvis_edu/grading/lessons/``) and serves three users:
the notebook's :func:`~volvis_edu.grading.check` (public cases, in-process), the pytest
autograders in ``tests/graders/`` (public and hidden cases, through the worker), and the tests
of the graders themselves (each typical mistake must lose points and get its hint).
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from .compare import Comparator, Verdict, close


@dataclass(frozen=True)
class Case:
    """One input to run a submitted function on. ``args`` hold plain data only (arrays, numbers)."""

    name: str
    args: tuple
    kwargs: dict = field(default_factory=dict)
    hidden: bool = False

    def copy_args(self) -> tuple[tuple, dict]:
        return copy.deepcopy(self.args), copy.deepcopy(self.kwargs)


@dataclass(frozen=True)
class Mistake:
    """A typical wrong implementation (same signature as the exercise) and the hint it earns.

    When an answer fails, the grader runs each mistake on the same case; the hint of the one
    whose output matches the student's answer is shown.
    """

    name: str
    implementation: Callable
    hint: str


@dataclass
class Outcome:
    """The judgement of one case."""

    case: Case
    status: str  # "pass", "fail", "not_implemented", "error", "timeout", "crashed", "missing", "skipped"
    message: str = ""
    hint: str = ""
    output: str = ""
    answer: object = None
    expected: object = None

    @property
    def passed(self) -> bool:
        return self.status == "pass"

    def feedback(self) -> str:
        lines = [f"{self.case.name}: {self.status.replace('_', ' ').upper()}"]
        if self.message:
            lines.append(f"  {self.message}")
        if self.hint:
            lines.append(f"  hint: {self.hint}")
        if self.output:
            lines.append("  your code printed:\n    " + self.output.replace("\n", "\n    ")[:800])
        return "\n".join(lines)


STATUS_MESSAGES = {
    "not_implemented": "not implemented yet (the function still raises NotImplementedError)",
    "missing": "the function is not defined in the submission",
    "timeout": "the function did not finish in time",
    "crashed": "the function crashed the process",
    "skipped": "not run",
    "bad_output": "the answer could not be read",
}


@dataclass
class Exercise:
    """The declaration of one exercise.

    Parameters
    ----------
    id : str
        ``"NN.name"``, NN being the lesson number.
    function : str
        The name of the function the student writes.
    signature : str
        How it is called, as shown to the student.
    points : float
        What the exercise is worth; cases share it equally.
    summary : str
        One line: what the function must do.
    reference : callable
        The correct implementation (the library's), same signature.
    public_cases : callable () -> list of Case
        Cases a student may see and run with ``check``.
    hidden_cases : callable (numpy.random.Generator) -> list of Case
        Cases made from the grader's secret seed; nothing secret lives in the repository.
    compare : Comparator
        Decides whether an answer matches the expected value (and says what differs).
    mistakes : sequence of Mistake
        Typical wrong implementations with their hints.
    generic_hint : str
        Shown when a failing answer matches none of the mistakes.
    error_hints : sequence of (str, str)
        ``(words, hint)``: when a call raises an error whose text contains ``words``, the hint.
    timeout : float
        Seconds one call may take in the worker.
    forbidden : sequence of str
        NumPy functions that would do the exercise (``"numpy.gradient"``); the worker replaces
        them with one that says so.
    picture : callable (case, answer, expected) -> Figure, optional
        Drawn by ``check`` for the first failing case, when a picture says more than numbers.
    """

    id: str
    function: str
    signature: str
    points: float
    summary: str
    reference: Callable
    public_cases: Callable[[], list[Case]]
    hidden_cases: Callable[[np.random.Generator], list[Case]] | None = None
    compare: Comparator = field(default_factory=close)
    mistakes: Sequence[Mistake] = ()
    generic_hint: str = ""
    error_hints: Sequence[tuple[str, str]] = ()
    timeout: float = 5.0
    forbidden: Sequence[str] = ()
    picture: Callable | None = None

    @property
    def lesson(self) -> str:
        return self.id.split(".", 1)[0]

    def cases(self, seed: int | None = None) -> list[Case]:
        """Public cases, plus the hidden ones when the grader has a secret seed."""
        cases = list(self.public_cases())
        if seed is not None and self.hidden_cases is not None:
            # The exercise id is mixed in so exercises do not share their random inputs.
            rng = np.random.default_rng([seed, *self.id.encode()])
            for case in self.hidden_cases(rng):
                cases.append(Case(f"hidden: {case.name}", case.args, case.kwargs, hidden=True))
        return cases

    def expected(self, case: Case):
        args, kwargs = case.copy_args()
        return self.reference(*args, **kwargs)

    def judge(self, case: Case, status: str, answer=None, *, error: str = "", output: str = "") -> Outcome:
        """Judge one answer (``status`` is the worker's: ``"ok"`` or why there is no answer)."""
        if status != "ok":
            message = STATUS_MESSAGES.get(status, "")
            if error and status not in ("not_implemented",):
                message = f"{message}: {error}" if message else error
            mapped = status if status in STATUS_MESSAGES else "error"
            hint = ""
            if status == "error" and error:
                hint = _hint_for_exception(error, self)
            return Outcome(case, mapped, message, hint, output)
        expected = self.expected(case)
        verdict: Verdict = self.compare(answer, expected)
        if verdict.ok:
            return Outcome(case, "pass", output=output, answer=answer, expected=expected)
        hint = self.diagnose(case, answer)
        if not hint and verdict.message.startswith("your answer has shape"):
            hint = f"return what the signature promises: {self.signature}"
        return Outcome(case, "fail", verdict.message, hint or self.generic_hint, output, answer, expected)

    def diagnose(self, case: Case, answer) -> str:
        """The hint of the typical mistake this answer matches, or ``""``."""
        for mistake in self.mistakes:
            try:
                args, kwargs = case.copy_args()
                wrong = mistake.implementation(*args, **kwargs)
            except Exception:
                continue
            if self.compare(answer, wrong).ok:
                return mistake.hint
        return ""


def _hint_for_exception(error: str, exercise: Exercise) -> str:
    for words, hint in exercise.error_hints:
        if words in error:
            return hint
    if "blocked while grading" in error or "switched off while grading" in error:
        return "write it with NumPy array arithmetic and plain Python: a ready-made version is what you are re-creating"
    if error.startswith(("IndexError", "ValueError: operands could not be broadcast")):
        return f"check the shapes of your arrays against the signature: {exercise.signature}"
    return ""
