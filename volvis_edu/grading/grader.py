"""Grade submissions: each one in its own pytest run, whose worker runs the student's code.

The pytest run (trusted: the course's graders) judges; the worker (untrusted: the student's
functions) only computes. A submission that breaks anything gets a row of zeros with the
reason, and the batch goes on.
"""

from __future__ import annotations

import csv
import io
import json
import os
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from .._paths import repo_root
from .registry import load_lesson
from .submission import Submission, find_submissions


def graders_file(lesson: str) -> Path:
    return repo_root() / "tests" / "graders" / f"test_lesson{lesson}.py"


def empty_result(sub: Submission, lesson: str | None, problem: str) -> dict:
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
        "score": 0.0,
        "max_score": sum(e["max_score"] for e in exercises),
        "exercises": exercises,
        "cell_errors": [],
        "protections": "",
        "hidden_cases": False,
        "seconds": 0.0,
    }


def grade_submission(
    sub: Submission,
    *,
    lesson: str | None = None,
    seed: str | None = None,
    timeout: float = 900.0,
    sandbox: bool = True,
) -> dict:
    lesson = (lesson or sub.lesson or "").zfill(2) if (lesson or sub.lesson) else None
    if lesson is None:
        return empty_result(
            sub, None, "cannot tell which lesson this is: name it NN_*.ipynb or pass --lesson"
        )
    if sub.problem:
        return empty_result(sub, lesson, sub.problem)
    tests = graders_file(lesson)
    if not tests.exists():
        return empty_result(sub, lesson, f"no graders for lesson {lesson} ({tests} is missing)")
    env = dict(os.environ)
    for name in ("VOLVIS_EDU_SEED", "VOLVIS_EDU_SEED_FILE", "VOLVIS_EDU_SEED_FILE_ONCE"):
        env.pop(name, None)
    start = time.time()
    with tempfile.TemporaryDirectory(prefix="volvis-results-") as tmp:
        out = Path(tmp) / "results.json"
        if seed is not None:
            # Not on a command line, not in an environment: a private file that the graders'
            # process deletes as soon as it has read it, before any submitted code runs.
            seed_file = Path(tmp) / "seed"
            seed_file.touch(mode=0o600)
            seed_file.write_text(str(seed))
            env["VOLVIS_EDU_SEED_FILE"] = str(seed_file)
            env["VOLVIS_EDU_SEED_FILE_ONCE"] = "1"
        cmd = [
            sys.executable,
            "-m",
            "pytest",
            str(tests),
            "-q",
            "-p",
            "no:cacheprovider",
            "-o",
            "addopts=",
            "--no-header",
            "-rN",
            "--submission",
            str(sub.path.resolve()),
            "--student",
            sub.student,
            "--grading-results",
            str(out),
        ]
        if not sandbox:
            cmd.append("--no-sandbox")
        try:
            done = subprocess.run(
                cmd,
                cwd=repo_root(),
                env=env,
                capture_output=True,
                text=True,
                timeout=timeout,
                stdin=subprocess.DEVNULL,
            )
        except subprocess.TimeoutExpired:
            return empty_result(sub, lesson, f"grading took longer than {timeout:g} s and was stopped")
        if not out.exists():
            tail = (done.stdout + done.stderr)[-1500:]
            return empty_result(sub, lesson, f"the graders failed to run (exit {done.returncode}): {tail}")
        result = json.loads(out.read_text())
    result["lesson"] = lesson
    result["student"] = sub.student
    result["seconds"] = round(time.time() - start, 2)
    # Exercises whose tests did not even run still count, with zero points.
    known = {e["id"] for e in result["exercises"]}
    for missing in empty_result(sub, lesson, "")["exercises"]:
        if missing["id"] not in known:
            result["exercises"].append(missing)
            result["max_score"] += missing["max_score"]
    return result


def grade_all(
    paths,
    *,
    lesson: str | None = None,
    seed: str | None = None,
    jobs: int = 1,
    timeout: float = 900.0,
    sandbox: bool = True,
    progress: bool = True,
) -> list[dict]:
    submissions = find_submissions(paths, lesson)
    if jobs < 1:
        raise ValueError(f"jobs must be >= 1, got {jobs}")

    def one(sub):
        try:
            return grade_submission(sub, lesson=lesson, seed=seed, timeout=timeout, sandbox=sandbox)
        except Exception as exc:  # the batch never dies for one submission
            return empty_result(sub, lesson or sub.lesson, f"internal error while grading: {exc!r}")

    results: list[dict] = [None] * len(submissions)  # type: ignore[list-item]
    bar = None
    if progress and len(submissions) > 1:
        from tqdm import tqdm

        bar = tqdm(total=len(submissions), desc="grading", unit="submission", file=sys.stderr)
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        futures = {pool.submit(one, sub): i for i, sub in enumerate(submissions)}
        for future in futures:
            results[futures[future]] = future.result()
            if bar:
                bar.update(1)
    if bar:
        bar.close()
    return results


# -- reports ------------------------------------------------------------------------------------


def _case_lines(exercise: dict, *, hidden_details: bool) -> list[str]:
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
        name = case.get("case") or case.get("name")
        if case.get("hidden") and not hidden_details:
            lines.append(f"  - {name}: {case.get('status', 'fail')}")
            continue
        lines.append(f"  - {name}: {case.get('status', 'fail')} — {case.get('message', '')}")
        if case.get("hint"):
            lines.append(f"    hint: {case['hint']}")
        if case.get("output"):
            lines.append("    your code printed: " + case["output"][:300].replace("\n", " | "))
    return lines


def text_report(results: list[dict]) -> str:
    out = []
    for r in results:
        out.append(
            f"{r['student']}: {r['score']:g} / {r['max_score']:g}  (lesson {r.get('lesson')}, {r['submission']})"
        )
        if r.get("problem"):
            out.append(f"  problem: {r['problem']}")
        for err in r.get("cell_errors", []):
            out.append(f"  cell {err['cell']} failed: {err['error']}")
        for ex in r["exercises"]:
            cases = ex.get("cases", [])
            passed = sum(1 for c in cases if c.get("passed"))
            out.append(
                f"  {ex['id']:<26} {ex['score']:>5.2f} / {ex['max_score']:<4g} ({passed}/{len(cases)} cases)"
            )
            out.extend("  " + line for line in _case_lines(ex, hidden_details=True))
        if r.get("protections"):
            out.append(f"  worker protections: {r['protections']}")
        out.append("")
    return "\n".join(out)


def gradescope_report(result: dict) -> dict:
    """Gradescope's results.json: per exercise one visible test for the public cases and, with a
    secret seed, one for the hidden cases that students see after the due date."""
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
            lines = [ex.get("summary", "")]
            lines += [
                ln.strip() for ln in _case_lines({"cases": group}, hidden_details=visibility != "visible")
            ]
            if not cases and result.get("problem"):
                lines.append(result["problem"])
            tests.append(
                {
                    "name": f"{ex['id']} ({ex.get('function', '')}): {label}",
                    "score": round(score, 4),
                    "max_score": round(share, 4),
                    "output": "\n".join(x for x in lines if x),
                    "visibility": visibility,
                    "status": "passed" if score >= share - 1e-9 else "failed",
                }
            )
    output = [f"Protections: {result['protections']}"] if result.get("protections") else []
    if result.get("problem"):
        output.insert(0, f"Problem: {result['problem']}")
    output += [f"cell {e['cell']} failed: {e['error']}" for e in result.get("cell_errors", [])]
    return {
        "score": round(sum(t["score"] for t in tests), 4),
        "execution_time": result.get("seconds", 0.0),
        "output": "\n".join(output),
        "visibility": "visible",
        "stdout_visibility": "hidden",
        "tests": tests,
    }


def csv_report(results: list[dict]) -> str:
    ids: list[str] = []
    for r in results:
        for ex in r["exercises"]:
            if ex["id"] not in ids:
                ids.append(ex["id"])
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(["student", *ids, "total", "max_score", "problem"])
    for r in results:
        by_id = {ex["id"]: ex["score"] for ex in r["exercises"]}
        writer.writerow(
            [
                r["student"],
                *[f"{by_id.get(i, 0.0):g}" for i in ids],
                f"{r['score']:g}",
                f"{r['max_score']:g}",
                r.get("problem", ""),
            ]
        )
    return buf.getvalue()


def write_report(results: list[dict], fmt: str) -> str:
    if fmt == "text":
        return text_report(results)
    if fmt == "json":
        return json.dumps(results if len(results) != 1 else results[0], indent=1) + "\n"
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
