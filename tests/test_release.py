"""volvis-edu release: solution blocks become stubs, instructor cells vanish, --check notices."""

import json

import pytest

from volvis_edu.cli import main
from volvis_edu.grading.release import STUB, release, release_notebook, strip_solutions


def test_strip_keeps_indentation_and_code_around():
    src = "def f(x):\n    y = 1\n    ### BEGIN SOLUTION\n    return x + y\n    ### END SOLUTION\n"
    out = strip_solutions(src)
    assert "return x + y" not in out and f"    {STUB}\n" in out and "    y = 1\n" in out
    compile(out, "<stub>", "exec")


def test_unbalanced_markers_are_errors():
    with pytest.raises(ValueError, match="never closed"):
        strip_solutions("### BEGIN SOLUTION\nx = 1\n")
    with pytest.raises(ValueError, match="without"):
        strip_solutions("x = 1\n### END SOLUTION\n")


def _nb(cells):
    return {"cells": cells, "metadata": {}, "nbformat": 4, "nbformat_minor": 5}


def test_release_notebook_strips_outputs_and_instructor_cells():
    nb = _nb(
        [
            {
                "cell_type": "code",
                "metadata": {"tags": ["exercise"]},
                "execution_count": 3,
                "outputs": [{"output_type": "stream", "text": "hi"}],
                "source": "def f():\n    ### BEGIN SOLUTION\n    return 1\n    ### END SOLUTION\n",
            },
            {"cell_type": "markdown", "metadata": {"tags": ["instructor"]}, "source": "grading notes"},
            {"cell_type": "markdown", "metadata": {}, "source": "text"},
        ]
    )
    out = release_notebook(nb)
    assert len(out["cells"]) == 2
    code = out["cells"][0]
    assert code["outputs"] == [] and code["execution_count"] is None and "return 1" not in code["source"]


def test_check_detects_stale_and_extra_lessons(tmp_path):
    sols, less = tmp_path / "solutions", tmp_path / "lessons"
    sols.mkdir()
    nb = _nb(
        [
            {
                "cell_type": "code",
                "metadata": {},
                "outputs": [],
                "execution_count": None,
                "source": "x = 1\n### BEGIN SOLUTION\ny = 2\n### END SOLUTION\n",
            }
        ]
    )
    (sols / "00_a.ipynb").write_text(json.dumps(nb))
    assert release(sols, less, check=True) == ["00_a.ipynb"]
    assert release(sols, less) == ["00_a.ipynb"]
    assert release(sols, less, check=True) == []
    (less / "00_a.ipynb").write_text((less / "00_a.ipynb").read_text().replace("x = 1", "x = 2"))
    (less / "99_orphan.ipynb").write_text("{}")
    stale = release(sols, less, check=True)
    assert "00_a.ipynb" in stale and any("99_orphan" in s for s in stale)


def test_cli_release_check_fails_when_stale(tmp_path, capsys):
    sols, less = tmp_path / "s", tmp_path / "l"
    sols.mkdir()
    (sols / "00_a.ipynb").write_text(json.dumps(_nb([])))
    assert main(["release", "--check", "--solutions", str(sols), "--lessons", str(less)]) == 1
    assert "out of date" in capsys.readouterr().err
    assert main(["release", "--solutions", str(sols), "--lessons", str(less)]) == 0
    assert main(["release", "--check", "--solutions", str(sols), "--lessons", str(less)]) == 0


def test_repository_lessons_are_up_to_date():
    assert main(["release", "--check"]) == 0
