"""``volvis-edu release``: write ``lessons/`` from ``solutions/``.

- every block between ``### BEGIN SOLUTION`` and ``### END SOLUTION`` becomes
  ``raise NotImplementedError(...)`` at the block's indentation (nbgrader's convention);
- cells tagged ``instructor`` (or ``solution-only``) are removed;
- outputs and execution counts are stripped, so lessons are committed clean.

Solutions are kept in the same canonical form: no outputs, each cell's source a list of lines
(nbformat's usual on-disk form), so a one-line change of a lesson is a one-line diff. ``release``
rewrites a solution that is not canonical; ``--check`` writes nothing and fails when a lesson
differs from what its solution makes or a solution is not canonical.
"""

from __future__ import annotations

import json
from pathlib import Path

from .submission import SOLUTION_BEGIN, SOLUTION_END

REMOVE_TAGS = {"instructor", "solution-only"}
STUB = 'raise NotImplementedError("write this part, then run the check below")'


def strip_solutions(source: str, *, where: str = "") -> str:
    out, inside, indent = [], False, ""
    for number, line in enumerate(source.splitlines(keepends=True), 1):
        stripped = line.strip()
        if stripped.startswith(SOLUTION_BEGIN):
            if inside:
                raise ValueError(f"{where}: line {number}: {SOLUTION_BEGIN} inside another solution block")
            inside = True
            indent = line[: len(line) - len(line.lstrip())]
            out.append(f"{indent}# YOUR CODE HERE\n{indent}{STUB}\n")
            continue
        if stripped.startswith(SOLUTION_END):
            if not inside:
                raise ValueError(f"{where}: line {number}: {SOLUTION_END} without {SOLUTION_BEGIN}")
            inside = False
            continue
        if not inside:
            out.append(line)
    if inside:
        raise ValueError(f"{where}: {SOLUTION_BEGIN} is never closed")
    return "".join(out)


def release_notebook(nb: dict, *, where: str = "") -> dict:
    cells = []
    for index, cell in enumerate(nb.get("cells", [])):
        tags = set(cell.get("metadata", {}).get("tags", []))
        if tags & REMOVE_TAGS:
            continue
        cell = json.loads(json.dumps(cell))
        source = cell_source(cell)
        if cell.get("cell_type") == "code":
            source = strip_solutions(source, where=f"{where} cell {index}")
            cell["outputs"] = []
            cell["execution_count"] = None
        elif SOLUTION_BEGIN in source:
            source = strip_solutions(source, where=f"{where} cell {index}")
        cell["source"] = source
        cell.get("metadata", {}).pop("execution", None)
        cells.append(cell)
    out = dict(nb)
    out["cells"] = cells
    return out


def cell_source(cell: dict) -> str:
    """A cell's source as one string, whichever of nbformat's two forms it is stored in."""
    source = cell.get("source", "")
    return "".join(source) if isinstance(source, list) else source


def render(nb: dict) -> str:
    """Notebook JSON exactly as it is written (stable, so --check can compare text).

    Sources are written as lists of lines, so diffs of a notebook read line by line.
    """
    out = dict(nb)
    out["cells"] = [
        {**cell, "source": cell_source(cell).splitlines(keepends=True)} for cell in nb.get("cells", [])
    ]
    return json.dumps(out, indent=1, ensure_ascii=False, sort_keys=True) + "\n"


def canonical_solution(nb: dict) -> dict:
    """A solution notebook as it is committed: outputs and execution counts dropped."""
    out = dict(nb)
    out["cells"] = []
    for cell in nb.get("cells", []):
        cell = dict(cell)
        if cell.get("cell_type") == "code":
            cell["outputs"] = []
            cell["execution_count"] = None
        if isinstance(cell.get("metadata"), dict):
            cell["metadata"] = {k: v for k, v in cell["metadata"].items() if k != "execution"}
        out["cells"].append(cell)
    return out


def release(solutions: Path, lessons: Path, *, check: bool = False) -> list[str]:
    """Write (or with ``check`` compare) every lesson; returns the names that were stale."""
    stale = []
    sources = sorted(solutions.glob("*.ipynb"))
    if not sources:
        raise FileNotFoundError(f"no notebooks in {solutions}")
    lessons.mkdir(parents=True, exist_ok=True)
    for src in sources:
        stored = src.read_text(encoding="utf-8")
        nb = json.loads(stored)
        canonical = render(canonical_solution(nb))
        if stored != canonical:
            stale.append(f"{src.parent.name}/{src.name} (outputs or one-string sources: not canonical)")
            if not check:
                src.write_text(canonical, encoding="utf-8")
        text = render(release_notebook(nb, where=src.name))
        dst = lessons / src.name
        current = dst.read_text(encoding="utf-8") if dst.exists() else None
        if current != text:
            stale.append(src.name)
            if not check:
                dst.write_text(text, encoding="utf-8")
    expected = {s.name for s in sources}
    for extra in sorted(lessons.glob("*.ipynb")):
        if extra.name not in expected:
            stale.append(f"{extra.name} (no solution notebook)")
    return stale
