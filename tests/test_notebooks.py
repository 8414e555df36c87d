"""Every solution notebook runs with all its checks passing.

The student's versions (``lessons/``) run to their end in JupyterLab instead, in
``tests/test_browser.py``, which also checks their widgets and 3D views (one run per version).
"""

import json
import os
from pathlib import Path

import pytest

from volvis_edu._notebook_client import sliced_polling_client
from volvis_edu._paths import lessons_dir, solutions_dir
from volvis_edu.grading.release import release

# Runs whole notebooks, workers or grading sessions: the full run only, not the fast lane.
pytestmark = pytest.mark.slow

SOLUTIONS = sorted(solutions_dir().glob("*.ipynb"))
LESSONS = sorted(lessons_dir().glob("*.ipynb"))


def execute(path: Path, tmp_path: Path, *, strict: bool):
    import nbformat
    from nbclient.exceptions import CellTimeoutError

    env_before = dict(os.environ)
    os.environ["VOLVIS_EDU_PV_BACKEND"] = "static"
    os.environ.pop("MPLBACKEND", None)  # the kernel's inline backend must draw the figures
    if strict:
        os.environ["VOLVIS_EDU_CHECK_STRICT"] = "1"
    try:
        # A cell here takes seconds. Should a reply still get lost (see volvis_edu._notebook_client), time
        # out early and run the notebook once more in a fresh kernel rather than fail the build.
        for attempt in (1, 2):
            nb = nbformat.read(path, as_version=4)
            client = sliced_polling_client()(
                nb, timeout=240, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}
            )
            try:
                client.execute()
                return nb
            except CellTimeoutError:
                if attempt == 2:
                    raise
    finally:
        os.environ.clear()
        os.environ.update(env_before)


def outputs_text(nb) -> str:
    chunks = []
    for cell in nb.cells:
        for out in cell.get("outputs", []):
            chunks.append(out.get("text", ""))
            chunks.append(json.dumps(out.get("data", {}).get("text/plain", "")))
    return "\n".join(chunks)


def images(nb) -> int:
    return sum("image/png" in out.get("data", {}) for cell in nb.cells for out in cell.get("outputs", []))


def test_there_are_notebooks_and_lessons_match_solutions(tmp_path):
    assert SOLUTIONS, "no solution notebooks"
    assert [p.name for p in SOLUTIONS] == [p.name for p in LESSONS]
    assert release(solutions_dir(), lessons_dir(), check=True) == [], "run `volvis-edu release`"


@pytest.mark.parametrize("path", SOLUTIONS, ids=[p.stem for p in SOLUTIONS])
def test_solution_notebook_runs_and_every_check_passes(path, tmp_path):
    nb = execute(path, tmp_path, strict=True)  # a failing check raises in strict mode
    text = outputs_text(nb)
    assert "all public cases pass" in text
    assert "not implemented" not in text
    assert images(nb) >= 3, "figures missing from the executed notebook"
