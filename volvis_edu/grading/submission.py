"""Read a submission: the exercise cells of a notebook, or the code of a ``.py`` file."""

from __future__ import annotations

import ast
import json
import re
from dataclasses import dataclass, field
from pathlib import Path

EXERCISE_TAG = "exercise"
SOLUTION_BEGIN = "### BEGIN SOLUTION"
SOLUTION_END = "### END SOLUTION"


@dataclass
class Submission:
    path: Path
    student: str
    cells: list[tuple[int, str]] = field(default_factory=list)
    lesson: str | None = None
    problem: str = ""  # why nothing could be read, if so

    def cell_defining(self, function: str) -> int | None:
        pattern = re.compile(rf"^\s*def\s+{re.escape(function)}\s*\(", re.M)
        for index, source in self.cells:
            if pattern.search(source):
                return index
        return None


def _lesson_from_name(path: Path) -> str | None:
    match = re.match(r"(\d\d)[_\-.]", path.name)
    return match.group(1) if match else None


def student_name(path: Path) -> str:
    """The student a submission belongs to: its folder's name, or the file name's stem."""
    return path.stem


def read_notebook(path: Path) -> tuple[list[tuple[int, str]], str | None]:
    with open(path, encoding="utf-8") as fh:
        nb = json.load(fh)
    if not isinstance(nb, dict) or not isinstance(nb.get("cells"), list):
        raise ValueError("not a Jupyter notebook (no cell list)")
    lesson = None
    meta = nb.get("metadata", {})
    if isinstance(meta, dict) and isinstance(meta.get("volvis_edu"), dict):
        lesson = meta["volvis_edu"].get("lesson")
    cells = []
    for index, cell in enumerate(nb["cells"]):
        if not isinstance(cell, dict) or cell.get("cell_type") != "code":
            continue
        tags = cell.get("metadata", {}).get("tags", []) if isinstance(cell.get("metadata"), dict) else []
        if EXERCISE_TAG not in tags:
            continue
        source = cell.get("source", "")
        source = "".join(source) if isinstance(source, list) else str(source)
        cells.append((index, source))
    return cells, (str(lesson) if lesson is not None else None)


def split_python(source: str) -> list[tuple[int, str]]:
    """A ``.py`` submission as cells: ``# %%`` markers if present, else top-level blocks.

    Splitting means one syntax error costs only the exercise it sits in, as in a notebook.
    """
    lines = source.splitlines(keepends=True)
    if any(line.startswith("# %%") for line in lines):
        chunks, current = [], []
        for line in lines:
            if line.startswith("# %%") and current:
                chunks.append(current)
                current = []
            current.append(line)
        chunks.append(current)
    else:
        try:
            ast.parse(source)
            return [(0, source)]
        except SyntaxError:
            pass
        # Broken file: cut before every top-level statement that starts a definition or import.
        chunks, current = [], []
        for line in lines:
            if re.match(r"(def|class|import|from|@)\b", line) and current:
                chunks.append(current)
                current = []
            current.append(line)
        chunks.append(current)
    return [(i, "".join(chunk)) for i, chunk in enumerate(chunks) if "".join(chunk).strip()]


def load_submission(path, *, student: str | None = None) -> Submission:
    path = Path(path)
    sub = Submission(path=path, student=student or student_name(path), lesson=_lesson_from_name(path))
    try:
        if path.suffix == ".ipynb":
            sub.cells, lesson = read_notebook(path)
            sub.lesson = lesson or sub.lesson
        elif path.suffix == ".py":
            sub.cells = split_python(path.read_text(encoding="utf-8", errors="replace"))
        else:
            sub.problem = f"not a notebook or a .py file: {path.name}"
    except (OSError, ValueError, UnicodeDecodeError) as exc:
        sub.problem = f"could not read {path.name}: {exc}"
    if not sub.problem and not sub.cells:
        sub.problem = (
            "no exercise cells found (cells tagged 'exercise')" if path.suffix == ".ipynb" else "empty file"
        )
    return sub


def find_submissions(paths, lesson: str | None = None) -> list[Submission]:
    """Expand folders: files directly inside are one student each; a sub-folder is one student."""
    found: list[Submission] = []
    for raw in paths:
        p = Path(raw)
        if p.is_dir():
            for entry in sorted(p.iterdir()):
                if entry.is_dir():
                    files = sorted(f for f in entry.iterdir() if f.suffix in (".ipynb", ".py"))
                    if lesson:
                        files = [f for f in files if _lesson_from_name(f) in (lesson, None)] or files
                    if files:
                        found.append(load_submission(files[0], student=entry.name))
                    else:
                        found.append(
                            Submission(entry, entry.name, problem="no notebook or .py file in the folder")
                        )
                elif entry.suffix in (".ipynb", ".py") and not entry.name.startswith("."):
                    found.append(load_submission(entry))
        else:
            found.append(load_submission(p))
    return found
