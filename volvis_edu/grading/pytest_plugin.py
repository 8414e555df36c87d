"""The pytest side of grading: exercise checks as pytest tests, points, and the results file.

``tests/conftest.py`` loads this plugin. A grader module in ``tests/graders/`` says which lesson
it grades and turns all of its declarations into tests (a missing one is a usage error)::

    LESSON = "00"
    globals().update(lesson_tests(LESSON))

Run plainly (``pytest tests/graders``) the implementation under test is the lesson's solution
notebook and every check must pass. With ``--submission PATH`` it is a student's notebook or
``.py`` file, run in the worker; ``--grading-results FILE`` writes points and feedback as JSON.
Hidden cases are added when the grader has a secret seed (``VOLVIS_EDU_SEED`` or the file named
by ``VOLVIS_EDU_SEED_FILE``); the seed stays in this process and never reaches the worker.
"""

from __future__ import annotations

import hashlib
import json
import os
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from .exercise import Case, Exercise, Outcome
from .registry import get_exercise, load_lesson
from .sandbox import DEFAULT_BLOCKED, Limits, Session, read_secret_file
from .submission import load_submission

SEED_ENV = "VOLVIS_EDU_SEED"
SEED_FILE_ENV = "VOLVIS_EDU_SEED_FILE"
_STATE_KEY = pytest.StashKey[dict]()


SEED_FILE_ONCE_ENV = "VOLVIS_EDU_SEED_FILE_ONCE"  # set by the grader: delete the seed file once read
_seed: int | None = None
_seed_read = False


def grading_seed() -> int | None:
    """The secret seed, if the grader was given one (a number, or any text, hashed).

    Read once per process. The grader hands it over in a private file that is deleted as soon
    as it is read, and the variables naming it are removed from this process's environment,
    so the worker started later finds it neither on disk nor in any environment. A seed file
    that group or others may read is refused (``chmod 600`` it).
    """
    global _seed, _seed_read
    if _seed_read:
        return _seed
    text = os.environ.pop(SEED_ENV, None)
    path = os.environ.pop(SEED_FILE_ENV, None)
    once = os.environ.pop(SEED_FILE_ONCE_ENV, None)
    if not text and path:
        try:
            text = read_secret_file(path)
        except (ValueError, OSError) as exc:
            raise pytest.UsageError(str(exc)) from None
        if once:
            Path(path).unlink(missing_ok=True)
    if not text:
        _seed = None
    else:
        try:
            _seed = int(text)
        except ValueError:
            _seed = int.from_bytes(hashlib.sha256(text.encode()).digest()[:8], "little")
    _seed_read = True
    return _seed


def pytest_addoption(parser):
    group = parser.getgroup("volvis-edu grading")
    group.addoption(
        "--submission", default=None, help="notebook or .py file to grade (default: the solutions)"
    )
    group.addoption("--student", default=None, help="the student's name in the results")
    group.addoption("--grading-results", default=None, help="write points and feedback as JSON here")
    group.addoption("--no-sandbox", action="store_true", help="no namespaces and no uid drop for the worker")


def pytest_configure(config):
    grading_seed()  # read (and for the grader's private file, delete) the seed before anything runs
    config.addinivalue_line("markers", "points(n): points of a grader check")
    config.addinivalue_line("markers", "exercise(id): the exercise a grader check belongs to")
    config.stash[_STATE_KEY] = {"records": [], "sessions": {}, "started": time.time()}


class Graded:
    """The implementation under test: a submission's functions, called in workers.

    Each exercise runs in a fresh worker, and its hidden cases in another fresh worker of their
    own: nothing a function keeps (a global, a file in ``/tmp``, a child process) crosses from
    one exercise to the next, or from a hidden case to a visible one. One worker lives at a
    time; cells that never finished at start-up are remembered, so later workers skip them.
    """

    def __init__(self, submission, make_session, is_solution: bool):
        self.submission = submission
        self.make_session = make_session  # (exercise, skip_cells) -> Session
        self.is_solution = is_solution
        self.skip_cells: dict[int, str] = {}
        self.sessions: dict[tuple[str, bool], Session] = {}
        self._first: Session | None = None

    def session_for(self, exercise: Exercise, hidden: bool) -> Session:
        key = (exercise.id, bool(hidden))
        if key not in self.sessions:
            for other in self.sessions.values():
                other.close()
            self.sessions[key] = self.make_session(exercise, self.skip_cells)
            self._first = self._first or self.sessions[key]
        return self.sessions[key]

    @property
    def first(self):
        """The first worker started (its protections and cell reports go into the results)."""
        return self._first.first if self._first is not None else None

    def close(self) -> None:
        for session in self.sessions.values():
            session.close()

    def run(self, exercise: Exercise, case: Case) -> Outcome:
        if self.submission.problem:
            return Outcome(case, "missing", self.submission.problem)
        args, kwargs = case.copy_args()
        session = self.session_for(exercise, case.hidden)
        result = session.call(exercise.function, args, kwargs)
        if result.status == "missing":
            index = self.submission.cell_defining(exercise.function)
            broken = {r.index: r for r in (session.first.cell_reports if session.first else []) if r.error}
            if index is not None and index in broken:
                return Outcome(
                    case,
                    "error",
                    f"the cell defining {exercise.function} failed: {broken[index].error}",
                    "fix this error first: the function never got defined",
                    result.output,
                )
            return exercise.judge(case, "missing", output=result.output)
        return exercise.judge(case, result.status, result.value, error=result.error, output=result.output)


def _solution_path(lesson: str) -> Path:
    from .._paths import solutions_dir

    found = sorted(solutions_dir().glob(f"{lesson}_*.ipynb"))
    if not found:
        raise FileNotFoundError(f"no solution notebook solutions/{lesson}_*.ipynb")
    return found[0]


@pytest.fixture(scope="module")
def graded(request) -> Iterator[Graded]:
    lesson = getattr(request.module, "LESSON", None)
    if lesson is None:
        raise pytest.UsageError(f"{request.module.__name__} must set LESSON = 'NN'")
    config = request.config
    path = config.getoption("--submission")
    is_solution = path is None
    sub = load_submission(
        Path(path) if path else _solution_path(lesson), student=config.getoption("--student")
    )
    isolate = not config.getoption("--no-sandbox")

    def make_session(exercise: Exercise, skip_cells: dict) -> Session:
        return Session(
            sub.cells,
            blocked=DEFAULT_BLOCKED,
            limits=Limits(call_timeout=exercise.timeout),
            isolate=isolate,
            forbidden=exercise.forbidden,
            skip_cells=skip_cells,
        )

    graded = Graded(sub, make_session, is_solution)
    state = config.stash[_STATE_KEY]
    state["sessions"][lesson] = (sub, graded)
    yield graded
    graded.close()


def _module_exercises(module) -> list[Exercise]:
    return [obj._volvis_exercise for obj in vars(module).values() if hasattr(obj, "_volvis_exercise")]


def exercise_test(exercise_id: str):
    """A pytest test running one declared exercise on every case (public, and hidden with a seed).

    Raises
    ------
    ValueError
        When the exercise declares no case: it would otherwise grade as 0 of 0 cases, silently.
    """
    exercise = get_exercise(exercise_id)
    cases = exercise.cases(grading_seed())
    if not cases:
        raise ValueError(f"exercise {exercise.id!r} declares no public case: it cannot be graded")

    @pytest.mark.exercise(exercise.id)
    @pytest.mark.points(exercise.points)
    @pytest.mark.parametrize("case", cases, ids=[c.name for c in cases])
    def test(graded: Graded, case: Case, record_property):
        try:
            outcome = graded.run(exercise, case)
        except (MemoryError, OverflowError, RecursionError) as exc:
            # The answer (or the reply carrying it) was built to break the grader: it is a bad
            # answer, with a message, not a traceback of the grader's own files.
            outcome = Outcome(
                case,
                "bad_output",
                f"the answer could not be read: {type(exc).__name__}: {str(exc)[:300]}",
            )
        record_property(
            "volvis_outcome",
            {
                "status": outcome.status,
                "message": outcome.message,
                "hint": outcome.hint,
                "output": outcome.output,
                "case": case.name,
                "hidden": case.hidden,
            },
        )
        if not outcome.passed:
            pytest.fail(outcome.feedback(), pytrace=False)

    test.__name__ = f"test_{exercise.function}"
    test.__doc__ = exercise.summary
    test._volvis_exercise = exercise
    return test


def lesson_tests(lesson: str) -> dict:
    """One :func:`exercise_test` per exercise the lesson declares, by test name.

    A grader module is ``LESSON = "NN"`` plus ``globals().update(lesson_tests(LESSON))``: the
    declarations are the only list of exercises, so none can be forgotten.

    Raises
    ------
    ValueError
        When the lesson declares no exercise.
    """
    exercises = load_lesson(lesson)
    if not exercises:
        raise ValueError(f"lesson {lesson!r} declares no exercise")
    return {f"test_{ex.function}": exercise_test(ex.id) for ex in exercises}


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(session, config, items):
    _check_every_exercise_has_a_test(items)
    # Only tests carrying points take part in scoring; a plain test's exercise is its own name.
    for item in items:
        points = item.get_closest_marker("points")
        if points is None:
            continue
        ex_marker = item.get_closest_marker("exercise")
        item._volvis_meta = {
            "exercise": ex_marker.args[0] if ex_marker else getattr(item, "originalname", None) or item.name,
            "points": float(points.args[0]),
        }


def _check_every_exercise_has_a_test(items) -> None:
    """A grader module must define a test for every exercise its lesson declares.

    A grader module sets ``LESSON`` and holds exercise tests or lives in a ``graders`` folder.

    The module's tests are read from the module itself, not from the items selected, so that
    ``-k`` or a node id still work.
    """
    # A doctest item has no module.
    modules = {module for item in items if (module := getattr(item, "module", None)) is not None}
    for module in modules:
        lesson = getattr(module, "LESSON", None)
        if lesson is None:  # not a grader module
            continue
        tested = {ex.id for ex in _module_exercises(module)}
        in_graders = Path(getattr(module, "__file__", "") or ".").parent.name == "graders"
        if not (tested or in_graders):
            continue
        missing = {ex.id for ex in load_lesson(lesson)} - tested
        if missing:
            raise pytest.UsageError(
                f"{module.__name__}: declared exercises without a test: {', '.join(sorted(missing))} "
                "(write the module as globals().update(lesson_tests(LESSON)))"
            )


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    report = outcome.get_result()
    meta = getattr(item, "_volvis_meta", None)
    if meta is None or meta["points"] <= 0:
        return
    if report.when == "call" or (report.when == "setup" and not report.passed):
        record = {
            "exercise": meta["exercise"],
            "points": meta["points"],
            "passed": report.passed,
            "name": item.name,
        }
        for key, value in item.user_properties:
            if key == "volvis_outcome":
                record.update(value)
        if not report.passed and "message" not in record:
            record["status"] = "error"
            record["message"] = str(report.longreprtext)[-1500:]
        item.config.stash[_STATE_KEY]["records"].append(record)


def build_results(config) -> dict:
    """Points per exercise: its points shared equally by its cases."""
    state = config.stash[_STATE_KEY]
    exercises: dict[str, dict] = {}
    for rec in state["records"]:
        entry = exercises.setdefault(
            rec["exercise"], {"id": rec["exercise"], "max_score": rec["points"], "cases": []}
        )
        entry["cases"].append(
            {
                k: rec.get(k)
                for k in ("case", "name", "passed", "status", "message", "hint", "output", "hidden")
            }
        )
    for entry in exercises.values():
        n = len(entry["cases"])
        passed = sum(1 for c in entry["cases"] if c["passed"])
        entry["score"] = round(entry["max_score"] * passed / n, 4) if n else 0.0
        try:
            ex = get_exercise(entry["id"])
            entry["function"], entry["summary"] = ex.function, ex.summary
        except KeyError:
            entry["function"], entry["summary"] = entry["id"], ""
    cell_errors, protections, student, submission, problem = [], "", None, None, ""
    for sub, session in state["sessions"].values():
        student, submission, problem = sub.student, str(sub.path), sub.problem
        if session.first is not None:
            protections = session.first.protections.summary()
            cell_errors = [{"cell": r.index, "error": r.error} for r in session.first.cell_reports if r.error]
    return {
        "student": student,
        "submission": submission,
        "problem": problem,
        "score": round(sum(e["score"] for e in exercises.values()), 4),
        "max_score": round(sum(e["max_score"] for e in exercises.values()), 4),
        "exercises": list(exercises.values()),
        "cell_errors": cell_errors,
        "protections": protections,
        "hidden_cases": grading_seed() is not None,
        "seconds": round(time.time() - state["started"], 2),
    }


def pytest_sessionfinish(session, exitstatus):
    config = session.config
    path = config.getoption("--grading-results", None)
    if path:
        Path(path).write_text(json.dumps(build_results(config), indent=1))


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    results = build_results(config)
    if not results["exercises"]:
        return
    tr = terminalreporter
    tr.section("volvis-edu points")
    for ex in results["exercises"]:
        tr.write_line(
            f"{ex['id']:<28} {ex['score']:>6.2f} / {ex['max_score']:<5g} {ex.get('summary', '')[:60]}"
        )
    tr.write_line(f"{'total':<28} {results['score']:>6.2f} / {results['max_score']:<5g}")
    if results["protections"]:
        tr.write_line(f"worker protections: {results['protections']}")
