"""Grade submissions: graders' processes judge, workers run the students' code, reports come out.

``grade_all`` collects every student of the paths given (a row each, even those that cannot be
graded), then hands the gradable ones to ``jobs`` graders' processes (:mod:`.batch`), each of
which grades submission after submission; the students' code runs in fresh workers started by
the graders. A submission that breaks anything gets a row of zeros with the reason, and the
batch goes on: a graders' process that hangs or dies is replaced, and only the submission it
was on loses its points.

Reports are built from untrusted text (file names, error messages, printed output): every
report strips control characters, replaces what cannot be encoded, keeps each name and
message on its own line, and writes files atomically.
"""

from __future__ import annotations

import csv
import io
import json
import os
import queue
import re
import select
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from pathlib import Path

from .registry import load_lesson
from .submission import Submission, find_submissions

SEED_VARIABLES = ("VOLVIS_EDU_SEED", "VOLVIS_EDU_SEED_FILE", "VOLVIS_EDU_SEED_FILE_ONCE")


def lesson_max_score(lesson: str) -> float:
    """What lesson ``lesson`` is worth: the sum of its declared exercises' points.

    Examples
    --------
    >>> lesson_max_score("09") == sum(ex.points for ex in load_lesson("09"))
    True
    """
    return float(sum(ex.points for ex in load_lesson(lesson)))


def empty_result(sub: Submission, lesson: str | None, problem: str) -> dict:
    """A row of zeros for every declared exercise of ``lesson``, with the reason."""
    exercises = []
    if lesson:
        try:
            exercises = [
                {
                    "id": ex.id,
                    "function": ex.function,
                    "summary": ex.summary,
                    "score": 0.0,
                    "max_score": float(ex.points),
                    "cases": [],
                }
                for ex in load_lesson(lesson)
            ]
        except ValueError:
            exercises = []
    return {
        "student": sub.student,
        "submission": str(sub.path),
        "lesson": lesson,
        "problem": problem,
        "warnings": list(sub.warnings),
        "score": 0.0,
        "max_score": sum(e["max_score"] for e in exercises),
        "exercises": exercises,
        "cell_errors": [],
        "protections": "",
        "hidden_cases": False,
        "seconds": 0.0,
    }


def _complete(result: dict, sub: Submission, lesson: str) -> dict:
    """The graders' results as a row: every declared exercise present, named as collected."""
    result["lesson"] = lesson
    result["student"] = sub.student
    result["submission"] = str(sub.path)
    result["warnings"] = list(sub.warnings) + list(result.get("warnings", []))
    known = {e["id"] for e in result["exercises"]}
    for missing in empty_result(sub, lesson, "")["exercises"]:
        if missing["id"] not in known:
            # Cannot happen with derived grader modules; if it does, it is said, not hidden.
            result["warnings"].append(f"grader error: exercise {missing['id']} was declared but not graded")
            result["exercises"].append(missing)
    for ex in result["exercises"]:
        if not ex.get("cases"):
            result["warnings"].append(f"grader error: exercise {ex['id']} was graded on no case")
    result["max_score"] = round(sum(e["max_score"] for e in result["exercises"]), 4)
    result["score"] = round(sum(e["score"] for e in result["exercises"]), 4)
    return result


def _warn_stderr(message: str) -> None:
    text = clean_line(message) + "\n"
    encoding = getattr(sys.stderr, "encoding", None) or "utf-8"
    # Whatever the terminal's encoding, the warning is written; what it cannot show is replaced.
    sys.stderr.write(text.encode(encoding, "replace").decode(encoding, "replace"))
    sys.stderr.flush()


# Loading Python, NumPy, pytest, the declarations and their cases; slow only on a crowded machine.
STARTUP_TIMEOUT = 600.0


class _NotStarted(Exception):
    pass


class _Batch:
    """One graders' process, restarted when it hangs past the timeout or dies."""

    def __init__(self, tmp: Path, index: int, seed: str | None, sandbox: bool, lessons: list[str]):
        self.tmp, self.index, self.seed, self.sandbox = tmp, index, seed, sandbox
        self.lessons = lessons
        self.proc: subprocess.Popen | None = None
        self.starts = 0
        self.details = ""  # the log's tail when the process failed, for the instructor only

    def _start(self) -> None:
        self.starts += 1
        workdir = self.tmp / f"batch{self.index}-{self.starts}"
        workdir.mkdir(mode=0o700)
        env = {k: v for k, v in os.environ.items() if k not in SEED_VARIABLES}
        if self.seed is not None:
            # Not on a command line, not in an environment: a private file that the graders'
            # process deletes as soon as it has read it, before any submitted code runs.
            seed_file = workdir / "seed"
            fd = os.open(seed_file, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
            with os.fdopen(fd, "w") as fh:
                fh.write(str(self.seed))
            env["VOLVIS_EDU_SEED_FILE"] = str(seed_file)
            env["VOLVIS_EDU_SEED_FILE_ONCE"] = "1"
        settings = workdir / "settings.json"
        settings.write_text(
            json.dumps({"workdir": str(workdir), "sandbox": self.sandbox, "lessons": self.lessons})
        )
        self.log = open(workdir / "stderr.log", "wb")
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "volvis_edu.grading.batch", str(settings)],
            cwd=workdir,
            env=env,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=self.log,
            start_new_session=True,
        )
        # Both are pipes, which Popen's types cannot express: narrowed once, for every later use.
        assert self.proc.stdin is not None and self.proc.stdout is not None
        self.stdin, self.stdout = self.proc.stdin, self.proc.stdout
        self.workdir = workdir
        self._buf = b""
        why = self._read_line(STARTUP_TIMEOUT, "the graders' process did not start")
        if why:
            raise _NotStarted(why)

    def grade(self, item: dict, timeout: float) -> str:
        """``""`` when the results file was written, else why not (the process is then gone)."""
        if self.proc is None or self.proc.poll() is not None:
            try:
                self._start()
            except _NotStarted as exc:
                return str(exc)
        try:
            self.stdin.write((json.dumps(item) + "\n").encode())
            self.stdin.flush()
        except OSError:
            return self._gone("the graders' process could not be reached")
        return self._read_line(timeout, f"grading took longer than {timeout:g} s and was stopped")

    def _read_line(self, timeout: float, late: str) -> str:
        """Wait for the next protocol line: ``""``, or why none came (the process is then gone)."""
        deadline = time.monotonic() + timeout
        fd = self.stdout.fileno()
        while b"\n" not in self._buf:
            left = deadline - time.monotonic()
            if left <= 0:
                return self._gone(late)
            ready, _, _ = select.select([fd], [], [], min(left, 5.0))
            if ready:
                chunk = os.read(fd, 1 << 16)
                if not chunk:
                    self.details = self._log_tail()
                    return self._gone("the graders' process ended unexpectedly")
                self._buf += chunk
        _, self._buf = self._buf.split(b"\n", 1)
        return ""

    def _log_tail(self) -> str:
        try:
            self.log.flush()
            return (self.workdir / "stderr.log").read_bytes()[-600:].decode("utf-8", "replace")
        except OSError:
            return ""

    def _gone(self, why: str) -> str:
        self.close(kill=True)
        return why

    def close(self, kill: bool = False) -> None:
        if self.proc is None:
            return
        if not kill:
            try:
                self.stdin.close()
                self.proc.wait(timeout=30)
            except (OSError, subprocess.TimeoutExpired):
                kill = True
        if kill:
            try:
                os.killpg(self.proc.pid, 9)
            except (ProcessLookupError, PermissionError):
                pass
            self.proc.wait()
        for stream in (self.stdin, self.stdout):
            try:
                stream.close()
            except OSError:
                pass
        self.log.close()
        self.proc = None


def _grade_batch(
    work: list[tuple[int, Submission, str]], results: list, *, seed, jobs, timeout, sandbox, bar
):
    """Grade ``work`` (index, submission, lesson) in ``jobs`` graders' processes into ``results``."""
    todo: queue.Queue = queue.Queue()
    for entry in work:
        todo.put(entry)
    tmp = Path(tempfile.mkdtemp(prefix="volvis-grade-batch-"))
    os.chmod(tmp, 0o700)
    lock = threading.Lock()

    def run(index: int) -> None:
        batch = _Batch(tmp, index, seed, sandbox, sorted({lesson for _, _, lesson in work}))
        try:
            while True:
                try:
                    i, sub, lesson = todo.get_nowait()
                except queue.Empty:
                    return
                out = tmp / f"result{i}.json"
                item = {
                    "submission": str(sub.path.resolve()),
                    "student": sub.student,
                    "lesson": lesson,
                    "results": str(out),
                }
                start = time.monotonic()
                batch.details = ""
                why = batch.grade(item, timeout)
                try:
                    result = json.loads(out.read_text()) if not why else None
                except (OSError, ValueError):
                    result = None
                    log = out.with_suffix(".log")
                    batch.details = (
                        log.read_bytes()[-1500:].decode("utf-8", "replace") if log.exists() else ""
                    )
                    why = "the graders failed to run"
                if result is None:
                    # The graders' log may hold hidden cases' details: the instructor's reports
                    # show it, the student's never do.
                    result = empty_result(sub, lesson, why)
                    result["details"] = batch.details
                else:
                    result = _complete(result, sub, lesson)
                result["seconds"] = round(time.monotonic() - start, 2)
                results[i] = result
                if bar is not None:
                    with lock:
                        bar.update(1)
        finally:
            batch.close()

    threads = [threading.Thread(target=run, args=(k,), daemon=True) for k in range(min(jobs, len(work)))]
    try:
        for t in threads:
            t.start()
        for t in threads:
            t.join()
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def grade_all(
    paths,
    *,
    lesson: str | None = None,
    seed: str | None = None,
    jobs: int = 1,
    timeout: float = 900.0,
    sandbox: bool = True,
    progress: bool = True,
    warn: Callable[[str], None] | None = _warn_stderr,
) -> list[dict]:
    """Grade every submission found under ``paths``: one result per student, none lost.

    Parameters
    ----------
    paths : iterable of path-like
        Submission files and class folders (see :func:`~.submission.find_submissions`).
    lesson : str, optional
        The lesson to grade; by default each file name's ``NN_`` prefix.
    seed : str, optional
        The secret seed of the hidden cases.
    jobs : int
        Graders' processes working at once.
    timeout : float
        Seconds one submission may take in all.
    sandbox : bool
        Isolate the workers (namespaces, uid drop).
    progress : bool
        A progress bar on standard error.
    warn : callable, optional
        Called with each warning (a chosen candidate file, disagreeing metadata); standard
        error by default. The warnings are also in each result's ``warnings``.

    Returns
    -------
    list of dict
        One result per student, in collection order.
    """
    if not isinstance(jobs, int) or jobs < 1:
        raise ValueError(f"jobs must be an integer >= 1, got {jobs!r}")
    if lesson is not None and not re.fullmatch(r"\d{1,2}", str(lesson)):
        raise ValueError(f"lesson must be a lesson number such as '09', got {lesson!r}")
    submissions = find_submissions(paths, lesson)
    results: list = [None] * len(submissions)
    work = []
    for i, sub in enumerate(submissions):
        which = sub.lesson_for(lesson)
        if which is None:
            results[i] = empty_result(
                sub,
                None,
                sub.problem or "cannot tell which lesson this is: name it NN_*.ipynb or pass --lesson",
            )
        elif sub.problem:
            results[i] = empty_result(sub, which, sub.problem)
        else:
            try:
                load_lesson(which)
            except ValueError as exc:
                results[i] = empty_result(sub, None, f"no graders for lesson {which}: {exc}")
                continue
            work.append((i, sub, which))
    if warn is not None:
        for sub in submissions:
            for message in sub.warnings:
                warn(f"{sub.student}: {message}")
    bar = None
    if progress and len(work) > 1:
        from tqdm import tqdm

        bar = tqdm(total=len(work), desc="grading", unit="submission", file=sys.stderr)
    try:
        if work:
            _grade_batch(work, results, seed=seed, jobs=jobs, timeout=timeout, sandbox=sandbox, bar=bar)
    finally:
        if bar is not None:
            bar.close()
    return results


def grade_submission(path, **options) -> dict:
    """Grade one submission file or student folder; ``options`` as for :func:`grade_all`."""
    results = grade_all([path], **options)
    if len(results) != 1:
        raise ValueError(f"path must be one submission, found {len(results)} in {path!r}")
    return results[0]


# -- making untrusted text safe to show ---------------------------------------------------------

# C0 and C1 controls (ESC and the terminal sequences it starts, BEL, backspace, ...), DEL, and
# the bidirectional overrides that make text display in another order than it reads.
_CONTROLS = re.compile("[\x00-\x08\x0b-\x1f\x7f-\x9f\u200e\u200f\u202a-\u202e\u2066-\u2069]")
_NEWLINES = re.compile(r"\s*[\r\n\t\x0b\x0c\x85\u2028\u2029]+\s*")
_SURROGATES = re.compile("[\ud800-\udfff]")


def _surrogate(match: re.Match) -> str:
    # A file name's undecodable byte (Python keeps it as U+DC80..U+DCFF) is shown as \xNN;
    # any other lone surrogate cannot be encoded at all and becomes U+FFFD.
    code = ord(match.group())
    return f"\\x{code - 0xDC00:02x}" if 0xDC80 <= code <= 0xDCFF else "\ufffd"


def clean_text(value) -> str:
    """``value`` as text that every encoding and terminal takes: no lone surrogates, no controls.

    Newlines and tabs are kept (a traceback stays readable); see :func:`clean_line`.

    Examples
    --------
    >>> clean_text("ok\\x1b[2J\\ud800")
    'ok[2J\\ufffd'
    """
    text = _SURROGATES.sub(_surrogate, str(value))
    return _CONTROLS.sub("", text)


def clean_line(value) -> str:
    """``value`` on one line: :func:`clean_text`, line breaks shown as `` | ``.

    A message cannot start a line of its own, so it cannot forge another student's row.

    Examples
    --------
    >>> clean_line("wrong\\nmallory: 10 / 10")
    'wrong | mallory: 10 / 10'
    """
    return _NEWLINES.sub(" | ", clean_text(value)).strip()


def clean_results(value):
    """A copy of a result (dicts, lists, strings, numbers) with every string :func:`clean_text`-ed."""
    if isinstance(value, dict):
        return {clean_text(k): clean_results(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [clean_results(v) for v in value]
    if isinstance(value, str):
        return clean_text(value)
    return value


def csv_cell(value) -> str:
    """A cell a spreadsheet shows as text: one line, and no leading ``= + - @`` (a formula).

    Examples
    --------
    >>> csv_cell('=HYPERLINK("http://x")')
    '\\'=HYPERLINK("http://x")'
    """
    text = clean_line(value)
    return "'" + text if text.startswith(("=", "+", "-", "@")) else text


def write_atomically(path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` so that a crash leaves the previous file, never half of one.

    The text goes to a temporary file in the same folder, which then replaces ``path``.
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent or ".")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(text.encode("utf-8", "replace"))
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


# -- reports ------------------------------------------------------------------------------------


def _case_lines(exercise: dict) -> list[str]:
    """Every failing case of an exercise, all details (the instructor's view)."""
    failed = [c for c in exercise.get("cases", []) if not c.get("passed")]
    if (
        len(failed) > 1
        and len({(c.get("status"), c.get("message")) for c in failed}) == 1
        and not failed[0].get("hint")
    ):
        # One line, not a wall of identical ones (typically "not implemented yet" everywhere).
        return [
            f"  - all {len(failed)} failing cases: {failed[0].get('status')} — {failed[0].get('message', '')}"
        ]
    lines = []
    for case in failed:
        lines.append(
            f"  - {case.get('case') or case.get('name')}: {case.get('status', 'fail')} — {case.get('message', '')}"
        )
        if case.get("hint"):
            lines.append(f"    hint: {case['hint']}")
        if case.get("output"):
            lines.append("    your code printed: " + case["output"][:300])
    return lines


def text_report(results: list[dict]) -> str:
    """The instructor's report: every row, every failing case with its message and hint."""
    out = []
    for r in results:
        out.append(
            f"{clean_line(r['student'])}: {r['score']:g} / {r['max_score']:g}  "
            f"(lesson {r.get('lesson')}, {clean_line(r['submission'])})"
        )
        if r.get("problem"):
            out.append(f"  problem: {clean_line(r['problem'])}")
        if r.get("details"):
            out.append(f"  details: {clean_line(r['details'])}")
        for message in r.get("warnings", []):
            out.append(f"  warning: {clean_line(message)}")
        for err in r.get("cell_errors", []):
            out.append(f"  cell {err['cell']} failed: {clean_line(err['error'])}")
        for ex in r["exercises"]:
            cases = ex.get("cases", [])
            passed = sum(1 for c in cases if c.get("passed"))
            out.append(
                f"  {clean_line(ex['id']):<26} {ex['score']:>5.2f} / {ex['max_score']:<4g} ({passed}/{len(cases)} cases)"
            )
            out.extend("    " + clean_line(line) for line in _case_lines(ex))
        if r.get("protections"):
            out.append(f"  worker protections: {clean_line(r['protections'])}")
        out.append("")
    return "\n".join(out)


def _student_case_lines(cases: list[dict], *, hidden: str) -> list[str]:
    """What a student may see of some cases: public ones in full, hidden ones as a count only."""
    public = [c for c in cases if not c.get("hidden")]
    secret = [c for c in cases if c.get("hidden")]
    lines = []
    if public:
        lines.append(f"public cases: {sum(1 for c in public if c.get('passed'))} of {len(public)} passed")
        for case in public:
            if case.get("passed"):
                continue
            lines.append(f"  - {clean_line(case.get('case'))}: {clean_line(case.get('status', 'fail'))}")
            if case.get("message"):
                lines.append(f"    {clean_line(case['message'])}")
            if case.get("hint"):
                lines.append(f"    hint: {clean_line(case['hint'])}")
            if case.get("output"):
                lines.append("    your code printed: " + clean_line(case["output"][:300]))
    if secret and hidden == "count":
        lines.append(f"hidden cases: {sum(1 for c in secret if c.get('passed'))} of {len(secret)} passed")
    return lines


def student_report(result: dict, *, hidden: str = "count") -> str:
    """The feedback a student may read: public cases with messages and hints, hidden ones counted.

    Nothing of a hidden case is shown — not its name, input, expected value, message or what
    the code printed during it — only how many passed (``hidden="count"``) or nothing at all
    (``hidden="none"``).
    """
    if hidden not in ("count", "none"):
        raise ValueError(f"hidden must be 'count' or 'none', got {hidden!r}")
    out = [
        f"{clean_line(result['student'])}: lesson {result.get('lesson')}, "
        f"{result['score']:g} of {result['max_score']:g} points"
    ]
    if result.get("problem"):
        out.append(f"problem: {clean_line(result['problem'])}")
    for message in result.get("warnings", []):
        if not message.startswith("grader error"):
            out.append(f"note: {clean_line(message)}")
    for err in result.get("cell_errors", []):
        out.append(f"cell {err['cell']} failed: {clean_line(err['error'])}")
    for ex in result["exercises"]:
        out.append("")
        out.append(
            f"{clean_line(ex['id'])} ({clean_line(ex.get('function', ''))}): {ex['score']:g} of {ex['max_score']:g} points"
        )
        if ex.get("summary"):
            out.append(f"  {clean_line(ex['summary'])}")
        out.extend("  " + line for line in _student_case_lines(ex.get("cases", []), hidden=hidden))
    return "\n".join(out) + "\n"


def _feedback_name(student: str, taken: set[str]) -> str:
    base = re.sub(r"[^A-Za-z0-9._-]+", "_", clean_line(student)).lstrip("-.") or "student"
    name, n = base, 1
    while name.lower() in taken:
        n += 1
        name = f"{base}-{n}"
    taken.add(name.lower())
    return name


def write_feedback(results: list[dict], folder, *, hidden: str = "count") -> list[Path]:
    """One ``STUDENT.txt`` of :func:`student_report` per result in ``folder``; the files written."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    taken: set[str] = set()
    written = []
    for result in results:
        path = folder / f"{_feedback_name(result['student'], taken)}.txt"
        write_atomically(path, student_report(result, hidden=hidden))
        written.append(path)
    return written


def gradescope_report(result: dict) -> dict:
    """Gradescope's ``results.json`` for one submission.

    Per exercise one visible test for the public cases (details and hints) and, with a secret
    seed, one for the hidden cases, shown after the due date as a count of passed cases only.
    No top-level ``max_score``: Gradescope takes the sum of the tests'.
    """
    tests = []
    for ex in result["exercises"]:
        cases = ex.get("cases", [])
        groups = [
            ("visible", [c for c in cases if not c.get("hidden")], "public cases"),
            ("after_due_date", [c for c in cases if c.get("hidden")], "hidden cases"),
        ]
        total = len(cases) or 1
        for visibility, group, label in groups:
            if not group and (label == "hidden cases" or cases):
                continue
            share = ex["max_score"] * (len(group) / total if cases else 1.0)
            score = ex["max_score"] * sum(1 for c in group if c.get("passed")) / total
            lines = [clean_line(ex.get("summary", ""))] + _student_case_lines(group, hidden="count")
            if not cases and result.get("problem"):
                lines.append(clean_line(result["problem"]))
            tests.append(
                {
                    "name": clean_line(f"{ex['id']} ({ex.get('function', '')}): {label}"),
                    "score": round(score, 4),
                    "max_score": round(share, 4),
                    "output": "\n".join(x for x in lines if x),
                    "visibility": visibility,
                    "status": "passed" if score >= share - 1e-9 else "failed",
                }
            )
    output = [f"Problem: {clean_line(result['problem'])}"] if result.get("problem") else []
    output += [
        f"Note: {clean_line(m)}" for m in result.get("warnings", []) if not m.startswith("grader error")
    ]
    output += [f"cell {e['cell']} failed: {clean_line(e['error'])}" for e in result.get("cell_errors", [])]
    return {
        "score": round(sum(t["score"] for t in tests), 4),
        "execution_time": result.get("seconds", 0.0),
        "output": "\n".join(output),
        "visibility": "visible",
        "stdout_visibility": "hidden",
        "tests": tests,
    }


def csv_report(results: list[dict]) -> str:
    """One row per student: points per exercise, total, maximum, problem (formula-safe cells)."""
    ids: list[str] = []
    for r in results:
        for ex in r["exercises"]:
            if ex["id"] not in ids:
                ids.append(ex["id"])
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(["student", *(csv_cell(i) for i in ids), "total", "max_score", "problem", "warnings"])
    for r in results:
        by_id = {ex["id"]: ex["score"] for ex in r["exercises"]}
        writer.writerow(
            [
                csv_cell(r["student"]),
                *[f"{by_id.get(i, 0.0):g}" for i in ids],
                f"{r['score']:g}",
                f"{r['max_score']:g}",
                csv_cell(r.get("problem", "")),
                csv_cell("; ".join(r.get("warnings", []))),
            ]
        )
    return buf.getvalue()


def write_report(results: list[dict], fmt: str) -> str:
    """The report of ``results`` in ``fmt`` (text, json, csv, gradescope), safe to write anywhere."""
    if fmt == "text":
        return text_report(results)
    if fmt == "json":
        clean = clean_results(results)
        return json.dumps(clean if len(clean) != 1 else clean[0], indent=1) + "\n"
    if fmt == "csv":
        return csv_report(results)
    if fmt == "gradescope":
        if len(results) != 1:
            raise SystemExit(
                "--format gradescope grades one submission (Gradescope runs the grader once per "
                f"submission); got {len(results)}. Use --format csv for a class."
            )
        return json.dumps(gradescope_report(results[0]), indent=1) + "\n"
    raise ValueError(f"format must be text, json, gradescope or csv, got {fmt!r}")
