"""Read a submission: the exercise cells of a notebook, or the code of a ``.py`` file.

Collection never loses a student: every file or folder of a class folder becomes a
:class:`Submission`, and one that cannot be graded carries the reason (``problem``) instead of
disappearing. What was chosen or ignored on the way is said in ``warnings``.
"""

from __future__ import annotations

import ast
import json
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

EXERCISE_TAG = "exercise"
SOLUTION_BEGIN = "### BEGIN SOLUTION"
SOLUTION_END = "### END SOLUTION"

SOURCE_SUFFIXES = (".ipynb", ".py")
# A notebook's outputs may hold pictures, so the file may be large; the code graded may not.
MAX_FILE_BYTES = 64 << 20
MAX_SOURCE_BYTES = 1 << 20
# Not students: left by operating systems and JupyterLab in folders that were copied around.
IGNORED_NAMES = frozenset({".DS_Store", ".ipynb_checkpoints", "__MACOSX", "Thumbs.db", "desktop.ini"})

_WHY_NOT = {
    ".zip": "a zip archive: unpack it into a folder named after the student and grade again",
    ".tar": "an archive: unpack it into a folder named after the student and grade again",
    ".gz": "an archive: unpack it into a folder named after the student and grade again",
    ".txt": "a text file: if it is a notebook or Python code saved as text, rename it to .ipynb or .py",
    ".html": "an exported page: ask for the .ipynb notebook itself",
    ".pdf": "a PDF: ask for the .ipynb notebook itself",
}
# A link unpacked from a student's archive could point at the solutions or at another student's
# work, and the grader would read it as this student's.
_LINKED = "a symbolic link: not followed inside a class folder (copy the file itself)"
_COPY = re.compile(r"(-Copy\d*|[ _-]?\(\d+\)|[ _-]copy( ?\d+)?)$", re.I)


@dataclass
class Submission:
    """One student's row: the code found, or why there is none.

    ``lesson`` comes from the file name (``NN_...``); ``metadata_lesson`` is what a notebook's
    metadata claims, which is reported when it disagrees but never obeyed.
    """

    path: Path
    student: str
    cells: list[tuple[int, str]] = field(default_factory=list)
    lesson: str | None = None
    problem: str = ""  # why nothing could be read, if so
    warnings: list[str] = field(default_factory=list)
    metadata_lesson: str | None = None

    def cell_defining(self, function: str) -> int | None:
        pattern = re.compile(rf"^\s*def\s+{re.escape(function)}\s*\(", re.M)
        for index, source in self.cells:
            if pattern.search(source):
                return index
        return None

    def lesson_for(self, requested: str | None) -> str | None:
        """The lesson to grade: ``requested`` (``--lesson``), else the file name's.

        A notebook's metadata is used only when neither says, and a disagreement is added to
        ``warnings`` (a renamed or copied notebook keeps its old metadata).
        """
        lesson = str(requested).zfill(2) if requested else self.lesson
        source = "--lesson" if requested else "the file name"
        if lesson is None and self.metadata_lesson:
            lesson = self.metadata_lesson
            self.warnings.append(f"lesson {lesson} taken from the notebook's metadata (not in the file name)")
        elif self.metadata_lesson and lesson and self.metadata_lesson != lesson:
            self.warnings.append(
                f"the notebook's metadata says lesson {self.metadata_lesson}; graded as lesson {lesson} "
                f"(from {source})"
            )
        return lesson


def _lesson_from_name(path: Path) -> str | None:
    match = re.match(r"(\d\d)[_\-.]", path.name)
    return match.group(1) if match else None


def student_name(path: Path) -> str:
    """The student a file belongs to: its name without its suffixes (``hank.ipynb.txt`` → ``hank``)."""
    name = path.name
    for _ in range(2):
        stem, dot, suffix = name.rpartition(".")
        if not dot or not stem or len(suffix) > 5:
            break
        name = stem
        if f".{suffix.lower()}" in SOURCE_SUFFIXES:
            break
    return name


def _read_text(path: Path) -> str:
    if not path.is_file():
        # A FIFO or a device would block or never end.
        raise ValueError("not a regular file")
    with open(path, "rb") as fh:
        data = fh.read(MAX_FILE_BYTES + 1)
    if len(data) > MAX_FILE_BYTES:
        raise ValueError(f"the file is over the {MAX_FILE_BYTES >> 20} MB limit")
    # Invalid bytes are replaced, as an editor would show them: the cells around them still count.
    return data.decode("utf-8", errors="replace")


def read_notebook(path) -> tuple[list[tuple[int, str]], str | None, list[str]]:
    """The exercise cells of a notebook, the lesson its metadata names, and warnings.

    Parameters
    ----------
    path : path-like
        A ``.ipynb`` file.

    Returns
    -------
    cells : list of (int, str)
        Index and source of each code cell whose ``tags`` list holds ``"exercise"``.
    lesson : str or None
        ``metadata.volvis_edu.lesson``, for reporting only.
    warnings : list of str
        Cells skipped because their metadata is malformed.

    Raises
    ------
    ValueError
        ``"not a valid notebook (...)"`` when the JSON is truncated, corrupt or not a notebook.
    """
    text = _read_text(Path(path))
    try:
        nb = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ValueError(f"not a valid notebook (truncated or corrupt JSON at line {exc.lineno})") from None
    except RecursionError:
        raise ValueError("not a valid notebook (JSON nested too deeply)") from None
    if not isinstance(nb, dict) or not isinstance(nb.get("cells"), list):
        raise ValueError("not a valid notebook (no list of cells)")
    lesson = None
    meta = nb.get("metadata")
    if isinstance(meta, dict) and isinstance(meta.get("volvis_edu"), dict):
        value = meta["volvis_edu"].get("lesson")
        lesson = str(value).zfill(2) if isinstance(value, str | int) else None
    cells, warnings = [], []
    for index, cell in enumerate(nb["cells"]):
        if not isinstance(cell, dict) or cell.get("cell_type") != "code":
            continue
        cell_meta = cell.get("metadata")
        tags = cell_meta.get("tags", []) if isinstance(cell_meta, dict) else []
        if not isinstance(tags, list):
            # A string would be matched by substring ("not-exercise" holds "exercise").
            if isinstance(tags, str) and EXERCISE_TAG in tags:
                warnings.append(f"cell {index}: its tags are text, not a list, so it is not graded")
            continue
        if EXERCISE_TAG not in tags:
            continue
        source = cell.get("source", "")
        if isinstance(source, list):
            source = "".join(s for s in source if isinstance(s, str))
        elif not isinstance(source, str):
            warnings.append(f"cell {index}: its source is not text, so it is not graded")
            continue
        cells.append((index, source))
    return cells, lesson, warnings


def split_python(source: str) -> list[tuple[int, str]]:
    """A ``.py`` submission as cells: ``# %%`` markers if present, else top-level blocks.

    Splitting means one syntax error costs only the exercise it sits in, as in a notebook.
    """
    lines = source.splitlines(keepends=True)
    if any(line.startswith("# %%") for line in lines):
        chunks: list[list[str]] = []
        current: list[str] = []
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
        except (SyntaxError, ValueError, RecursionError, MemoryError):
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


def cells_to_python(cells: list[tuple[int, str]]) -> str:
    """Exercise cells as a ``.py`` submission, one ``# %%`` cell each (read back by :func:`split_python`).

    Examples
    --------
    >>> split_python(cells_to_python([(3, "def f():\\n    return 1"), (5, "x = 2")]))[1][1]
    '# %%\\nx = 2\\n\\n'
    """
    return "".join(f"# %%\n{source.rstrip()}\n\n" for _, source in cells)


def load_submission(path, *, student: str | None = None) -> Submission:
    """Read one file as a submission; what cannot be read becomes ``problem``, never an exception."""
    path = Path(path)
    sub = Submission(path=path, student=student or student_name(path), lesson=_lesson_from_name(path))
    suffix = path.suffix.lower()
    try:
        if path.is_dir():
            sub.problem = "a folder, not a file"
        elif suffix == ".ipynb":
            sub.cells, sub.metadata_lesson, notes = read_notebook(path)
            sub.warnings += notes
        elif suffix == ".py":
            sub.cells = split_python(_read_text(path))
        elif path.name.lower().endswith((".ipynb.txt", ".ipynb.json")):
            sub.problem = f"{path.name}: a notebook saved with the wrong suffix; rename it to .ipynb"
        else:
            why = _WHY_NOT.get(suffix, "not a notebook (.ipynb) or a Python file (.py)")
            sub.problem = f"{path.name}: {why}"
    except FileNotFoundError:
        sub.problem = f"no such file: {path}"
    except (OSError, ValueError) as exc:
        sub.problem = f"could not read {path.name}: {exc}"
    if not sub.problem:
        size = sum(len(src.encode("utf-8", "surrogatepass")) for _, src in sub.cells)
        if size > MAX_SOURCE_BYTES:
            sub.cells = []
            sub.problem = (
                f"the code to grade is {size / 2**20:.1f} MB, over the {MAX_SOURCE_BYTES >> 20} MB limit "
                "(data pasted into a cell? load it from a file instead)"
            )
        elif not sub.cells:
            sub.problem = (
                "no exercise cells found (cells tagged 'exercise')" if suffix == ".ipynb" else "empty file"
            )
    return sub


def lesson_file_names(lesson: str) -> set[str]:
    """The names the course hands lesson ``lesson`` out as (``09_emission_absorption``), if known."""
    from .._paths import lessons_dir, solutions_dir

    names = set()
    for folder in (lessons_dir(), solutions_dir()):
        if folder.is_dir():
            names |= {p.stem for p in folder.glob(f"{lesson}_*.ipynb")}
    return names


def _choose(student: str, files: list[Path], lesson: str | None) -> Submission:
    """The one file graded for a student with several candidates, and a warning naming the rest."""
    subs = [load_submission(f, student=student) for f in files]
    if len(subs) == 1:
        return subs[0]
    wanted = lesson
    if wanted is None:
        named = {s.lesson for s in subs if s.lesson}
        wanted = named.pop() if len(named) == 1 else None
    exact = lesson_file_names(wanted) if wanted else set()

    def rank(sub: Submission):
        stem = sub.path.stem
        return (
            not sub.problem,
            stem in exact,
            wanted is not None and sub.lesson == wanted,
            not _COPY.search(stem),
            sub.path.suffix == ".ipynb",
            len(sub.cells),
            -len(sub.path.name),
        )

    ranked = sorted(subs, key=rank, reverse=True)
    chosen = ranked[0]
    why = "the lesson's own file name" if chosen.path.stem in exact else "the most likely candidate"
    chosen.warnings.append(
        f"{len(subs)} candidate files: graded {chosen.path.name} ({why}); ignored "
        + ", ".join(s.path.name for s in ranked[1:])
    )
    return chosen


def source_files(folder) -> tuple[list[Path], list[str]]:
    """Notebooks and ``.py`` files anywhere in a student's folder, and the names of the rest."""
    folder = Path(folder)
    found: list[Path] = []
    others: list[Path] = []
    for root, dirs, files in os.walk(folder):  # os.walk does not enter linked folders
        dirs[:] = sorted(d for d in dirs if d not in IGNORED_NAMES and not d.startswith("."))
        for name in sorted(files):
            if name in IGNORED_NAMES or name.startswith("."):
                continue
            path = Path(root) / name
            if path.is_symlink():
                others.append(path)  # see _LINKED
                continue
            (found if path.suffix.lower() in SOURCE_SUFFIXES else others).append(path)
    return found, [
        str(p.relative_to(folder)) + (" (a link, not followed)" if p.is_symlink() else "") for p in others
    ]


def find_submissions(paths, lesson: str | None = None) -> list[Submission]:
    """One :class:`Submission` per student, in a stable order.

    A folder's files are one student each and its sub-folders one student each (all notebooks
    and ``.py`` files inside are candidates; the lesson's exact file name wins over copies such
    as ``-Copy1``). Files that cannot be graded (archives, text files, folders without code) are
    rows with the reason; only operating-system leftovers (``.DS_Store``, ``__MACOSX``, hidden
    files) are passed over.

    Parameters
    ----------
    paths : iterable of path-like
        Submission files and class folders.
    lesson : str, optional
        The lesson being graded, to pick among a student's candidate files.
    """
    found: list[Submission] = []
    for raw in paths:
        p = Path(raw)
        if not p.is_dir():
            found.append(load_submission(p))
            continue
        for entry in sorted(p.iterdir(), key=lambda e: os.fsencode(e.name)):
            if entry.name in IGNORED_NAMES or entry.name.startswith("."):
                continue
            if entry.is_symlink():
                found.append(Submission(entry, student_name(entry), problem=f"{entry.name}: {_LINKED}"))
            elif entry.is_dir():
                files, others = source_files(entry)
                if files:
                    found.append(_choose(entry.name, files, lesson))
                else:
                    listed = f" (found: {', '.join(others[:5])})" if others else " (it is empty)"
                    found.append(
                        Submission(
                            entry, entry.name, problem="no notebook or .py file in the folder" + listed
                        )
                    )
            else:
                found.append(load_submission(entry))
    return found
