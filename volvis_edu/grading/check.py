"""``check(fn)``: the notebook's self-check, on the public cases, in the student's own kernel."""

from __future__ import annotations

import html
import io
import os
import traceback
from contextlib import contextmanager, redirect_stdout
from dataclasses import dataclass

from .exercise import Exercise, Outcome
from .registry import get_exercise
from .worker import forbid

STRICT_ENV = "VOLVIS_EDU_CHECK_STRICT"  # set by the test that runs the solution notebooks
_MARK = {"pass": "PASS", "fail": "FAIL", "not_implemented": "TODO"}


@dataclass
class CheckReport:
    exercise: Exercise
    outcomes: list[Outcome]

    @property
    def passed(self) -> bool:
        return all(o.passed for o in self.outcomes)

    @property
    def implemented(self) -> bool:
        return not any(o.status == "not_implemented" for o in self.outcomes)

    def _rows(self):
        for o in self.outcomes:
            detail = o.message if o.status != "pass" else ""
            yield _MARK.get(o.status, o.status.upper()), o.case.name, detail, o.hint

    def headline(self) -> str:
        ex = self.exercise
        if not self.implemented:
            return f"{ex.id} ({ex.function}): not implemented yet — write the function, run its cell, then this one."
        n = sum(o.passed for o in self.outcomes)
        verdict = "all public cases pass" if self.passed else f"{n} of {len(self.outcomes)} public cases pass"
        return f"{ex.id} ({ex.function}): {verdict}"

    def __repr__(self) -> str:
        lines = [self.headline()]
        if self.implemented:
            for mark, name, detail, hint in self._rows():
                lines.append(f"  [{mark}] {name}" + (f" — {detail}" if detail else ""))
                if hint:
                    lines.append(f"         hint: {hint}")
        return "\n".join(lines)

    def _repr_html_(self) -> str:
        head = f"<p><b>{html.escape(self.headline())}</b></p>"
        if not self.implemented:
            return head
        colour = {"PASS": "#1a7f37", "FAIL": "#cf222e"}
        rows = "".join(
            f"<tr><td style='color:{colour.get(m, '#9a6700')};font-weight:bold'>{m}</td>"
            f"<td style='text-align:left'>{html.escape(n)}</td><td style='text-align:left'>{html.escape(d)}</td>"
            f"<td style='text-align:left'>{html.escape(h)}</td></tr>"
            for m, n, d, h in self._rows()
        )
        return (
            f"{head}<table><tr><th></th><th>case</th><th>what differed</th><th>hint</th></tr>{rows}</table>"
        )


@contextmanager
def forbidden_functions(names):
    """While a check runs, the functions that would do the exercise say so (as in the grader)."""
    replaced = forbid(names)
    try:
        yield
    finally:
        for module, attr, original in replaced:
            setattr(module, attr, original)


def run_public_cases(exercise: Exercise, fn) -> list[Outcome]:
    outcomes = []
    for case in exercise.cases():
        args, kwargs = case.copy_args()
        printed = io.StringIO()
        try:
            with redirect_stdout(printed), forbidden_functions(exercise.forbidden):
                answer = fn(*args, **kwargs)
        except NotImplementedError:
            outcomes.append(exercise.judge(case, "not_implemented"))
            continue
        except Exception as exc:
            error = "".join(traceback.format_exception_only(type(exc), exc)).strip()
            outcomes.append(exercise.judge(case, "error", error=error, output=printed.getvalue()[:500]))
            continue
        outcomes.append(exercise.judge(case, "ok", answer, output=printed.getvalue()[:500]))
    return outcomes


def check(exercise, fn=None, *, pictures: bool = True) -> CheckReport:
    """Run an exercise's public cases on your function and show what passed and what did not.

    ``check(trilinear_cell)`` finds the exercise by the function's name;
    ``check("00.trilinear_cell", my_function)`` names it.

    Examples
    --------
    >>> def trilinear_cell(corners, u, v, w):
    ...     raise NotImplementedError
    >>> check(trilinear_cell)
    00.trilinear_cell (trilinear_cell): not implemented yet — write the function, run its cell, then this one.
    """
    if fn is None:
        if not callable(exercise):
            raise TypeError("check(fn) needs your function, or check('NN.name', fn)")
        fn, key = exercise, getattr(exercise, "__name__", "")
    else:
        if not callable(fn):
            raise TypeError(f"fn must be your function, got {type(fn).__name__}")
        key = exercise
    ex = exercise if isinstance(exercise, Exercise) else get_exercise(key)
    report = CheckReport(ex, run_public_cases(ex, fn))
    if pictures and report.implemented:
        _show_first_failure_picture(ex, report)
    if os.environ.get(STRICT_ENV) and report.implemented and not report.passed:
        raise AssertionError(repr(report))
    return report


def _show_first_failure_picture(ex: Exercise, report: CheckReport) -> None:
    failed = [o for o in report.outcomes if o.status == "fail"]
    if ex.picture is None or not failed:
        return
    try:
        from IPython import get_ipython
        from IPython.display import display
    except ImportError:
        return
    if get_ipython() is None:
        return
    import matplotlib.pyplot as plt

    first = failed[0]
    fig = ex.picture(first.case, first.answer, first.expected)
    if fig is not None:
        display(fig)
        plt.close(fig)
