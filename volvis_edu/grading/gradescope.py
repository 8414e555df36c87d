"""A Gradescope autograder for one lesson: ``volvis-edu gradescope LESSON --seed-file F --out autograder.zip``.

The zip holds what Gradescope asks for (``setup.sh`` and ``run_autograder`` at its root), the
course's package source (installed by ``setup.sh``) and the secret seed (mode 0600). Gradescope
unpacks it into ``/autograder/source``, runs ``setup.sh`` once when it builds the image, and
``run_autograder`` once per submission: that finds the student's notebook in
``/autograder/submission`` whatever its name (the file holding the lesson's exercise functions),
grades it with the hidden cases and writes ``/autograder/results/results.json``.

The root is ``/autograder`` unless ``AUTOGRADER_ROOT`` names another (the kit's test runs it in
a temporary folder); ``VOLVIS_EDU_PYTHON`` overrides the Python that ``setup.sh`` installed.
"""

from __future__ import annotations

import argparse
import json
import os
import stat
import sys
import time
import zipfile
from pathlib import Path

from .._paths import PACKAGE_DIR
from .grader import clean_line, write_atomically
from .registry import load_lesson
from .submission import load_submission, source_files

KIT_DESCRIPTION = """Write a Gradescope autograder (a zip to upload) for one lesson: setup.sh installs the
course's package, run_autograder grades the one notebook or .py file of the student's upload that
holds the lesson's exercise functions (whatever its name) with the hidden cases of the secret seed,
which the zip stores with mode 0600."""

SETUP_SH = """#!/usr/bin/env bash
# Run once by Gradescope when it builds the autograder image.
set -euo pipefail
apt-get update
apt-get install -y --no-install-recommends python3 python3-venv python3-pip util-linux
python3 -m venv /autograder/venv
/autograder/venv/bin/pip install --upgrade pip
/autograder/venv/bin/pip install /autograder/source/volvis-edu pytest
chmod 600 /autograder/source/seed
# Compile the kernels once now, not during the first student's grading.
NUMBA_CACHE_DIR=/autograder/numba-cache /autograder/venv/bin/python -c "import volvis_edu"
"""

RUN_AUTOGRADER = """#!/usr/bin/env bash
# Run by Gradescope once per submission: grade it and write results/results.json.
set -u
ROOT="${{AUTOGRADER_ROOT:-/autograder}}"
PYTHON="${{VOLVIS_EDU_PYTHON:-$ROOT/venv/bin/python}}"
export NUMBA_CACHE_DIR="${{NUMBA_CACHE_DIR:-$ROOT/numba-cache}}"
cd "$ROOT/source"
exec "$PYTHON" -m volvis_edu.grading.gradescope run --root="$ROOT" --lesson={lesson}
"""

# The package source that setup.sh installs: the course's two packages and their metadata.
_SOURCE_ITEMS = ("pyproject.toml", "README.md", "volvis_edu", "datasets_gen")


def _add(zf: zipfile.ZipFile, name: str, data: bytes, mode: int) -> None:
    info = zipfile.ZipInfo(name, date_time=time.localtime()[:6])
    info.external_attr = (stat.S_IFREG | mode) << 16
    info.compress_type = zipfile.ZIP_DEFLATED
    zf.writestr(info, data)


def build_kit(lesson: str, seed: str, out, *, source_root=None) -> Path:
    """Write the autograder zip of lesson ``lesson`` to ``out``.

    Parameters
    ----------
    lesson : str
        The lesson number (``"09"``).
    seed : str
        The secret seed of the hidden cases, stored in the zip as ``seed`` (mode 0600).
    out : path-like
        The zip to write (atomically: an existing file is replaced only once the zip is whole).
    source_root : path-like, optional
        The checkout holding ``pyproject.toml``; by default the one this package comes from.

    Returns
    -------
    pathlib.Path
        ``out``.
    """
    lesson = str(lesson).zfill(2)
    load_lesson(lesson)  # a ValueError naming the lessons if there is no such one
    if not seed:
        raise ValueError("seed must not be empty: the hidden cases need a secret seed")
    root = Path(source_root) if source_root else PACKAGE_DIR.parent
    if not (root / "pyproject.toml").is_file():
        raise ValueError(
            f"source_root must be the course's checkout (with pyproject.toml), got {str(root)!r}"
        )
    out = Path(out)
    tmp = out.with_name(f".{out.name}.partial")
    with zipfile.ZipFile(tmp, "w") as zf:
        _add(zf, "setup.sh", SETUP_SH.encode(), 0o755)
        _add(zf, "run_autograder", RUN_AUTOGRADER.format(lesson=lesson).encode(), 0o755)
        _add(zf, "seed", str(seed).encode(), 0o600)
        for item in _SOURCE_ITEMS:
            path = root / item
            files = [path] if path.is_file() else sorted(p for p in path.rglob("*") if p.is_file())
            for f in files:
                rel = f.relative_to(root)
                if "__pycache__" in rel.parts or f.suffix in (".pyc", ".nbi", ".nbc"):
                    continue
                _add(zf, f"volvis-edu/{rel.as_posix()}", f.read_bytes(), 0o644)
    os.replace(tmp, out)
    return out


def find_student_file(folder, lesson: str):
    """The submission in ``folder`` (searched recursively) holding the lesson's exercise functions.

    Students upload notebooks under any name; the one that defines the most of the lesson's
    functions wins, ties going to a notebook, then to the shorter path. Returns the chosen
    :class:`~.submission.Submission` (or ``None``) and the names passed over.
    """
    functions = [ex.function for ex in load_lesson(lesson)]
    found = []
    for path in source_files(folder)[0]:
        sub = load_submission(path, student="submission")
        defined = sum(sub.cell_defining(f) is not None for f in functions)
        found.append((defined, sub.path.suffix == ".ipynb", -len(str(sub.path)), sub))
    found.sort(key=lambda t: t[:3], reverse=True)
    if not found or found[0][0] == 0:
        return None, [str(t[3].path.name) for t in found]
    return found[0][3], [str(t[3].path.name) for t in found[1:]]


def _empty_results(message: str) -> dict:
    return {"score": 0.0, "output": clean_line(message), "visibility": "visible", "tests": []}


def run(root, lesson: str) -> int:
    """Grade the submission under ``root/submission`` into ``root/results/results.json``."""
    from ..cli import main

    root = Path(root)
    results = root / "results" / "results.json"
    results.parent.mkdir(parents=True, exist_ok=True)
    chosen, others = find_student_file(root / "submission", lesson)
    if chosen is None:
        names = ", ".join(others) or "no notebook or .py file"
        functions = ", ".join(ex.function for ex in load_lesson(lesson))
        write_atomically(
            results,
            json.dumps(
                _empty_results(
                    f"No file of your submission defines this lesson's functions ({functions}); found: {names}. "
                    "Upload the lesson's notebook with your exercise cells."
                ),
                indent=1,
            ),
        )
        return 0
    argv = ["grade", f"--lesson={lesson}", f"--seed-file={root / 'source' / 'seed'}"]
    argv += ["--format=gradescope", f"--out={results}", "--", str(chosen.path)]
    try:
        code = main(argv)
    except (Exception, SystemExit) as exc:
        # Gradescope shows the student a results file, never a traceback of the grader's files.
        print(f"volvis-edu gradescope: grading failed: {exc!r}", file=sys.stderr)
        write_atomically(
            results,
            json.dumps(
                _empty_results("The autograder failed before grading; please tell your instructor."), indent=1
            ),
        )
        return 1
    if others:
        report = json.loads(results.read_text())
        report["output"] = "\n".join(
            x for x in (report.get("output", ""), f"Graded {clean_line(chosen.path.name)}.") if x
        )
        write_atomically(results, json.dumps(report, indent=1) + "\n")
    return code


def configure_parser(p: argparse.ArgumentParser) -> None:
    p.add_argument("lesson", help="lesson number NN")
    p.add_argument("--seed-file", required=True, help="file holding the secret seed (readable by you only)")
    p.add_argument("--out", default="autograder.zip", help="the zip to write (default: autograder.zip)")


def run_kit(args: argparse.Namespace) -> int:
    from .sandbox import read_secret_file

    try:
        # The named file only: an empty --seed-file (an unset shell variable) is an error, not a
        # fall back to VOLVIS_EDU_SEED.
        seed = read_secret_file(args.seed_file)
        out = build_kit(args.lesson, seed, args.out)  # an empty seed or an unknown lesson: ValueError
    except (ValueError, OSError) as exc:
        print(f"volvis-edu gradescope: {clean_line(exc)}", file=sys.stderr)
        return 2
    print(
        f"wrote {clean_line(out)}: upload it as the autograder of lesson {str(args.lesson).zfill(2)} "
        "(Gradescope: Configure Autograder, Zip file upload)",
        file=sys.stderr,
    )
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m volvis_edu.grading.gradescope")
    sub = parser.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="grade /autograder/submission (what run_autograder does)")
    r.add_argument("--root", default=os.environ.get("AUTOGRADER_ROOT", "/autograder"))
    r.add_argument("--lesson", required=True)
    args = parser.parse_args(argv)
    return run(args.root, args.lesson)


if __name__ == "__main__":
    sys.exit(main())
