"""The Gradescope kit: built, unpacked into a fake /autograder tree, its run_autograder run, and
results/results.json checked against Gradescope's specification."""

import json
import os
import shutil
import stat
import subprocess
import sys
import zipfile

import pytest

from volvis_edu._paths import solutions_dir
from volvis_edu.cli import main
from volvis_edu.grading.grader import lesson_max_score

# Runs whole notebooks, workers or grading sessions: the full run only, not the fast lane.
pytestmark = pytest.mark.slow

LESSON = "09"
NOTEBOOK = next(solutions_dir().glob(f"{LESSON}_*.ipynb"))

# https://gradescope-autograders.readthedocs.io/en/latest/specs/ (results.json)
TOP_KEYS = {
    "score", "execution_time", "output", "output_format", "test_output_format", "test_name_format",
    "visibility", "stdout_visibility", "extra_data", "tests", "leaderboard",
}  # fmt: skip
TEST_KEYS = {
    "score", "max_score", "status", "name", "name_format", "number", "output", "output_format",
    "tags", "visibility", "extra_data",
}  # fmt: skip
VISIBILITY = {"hidden", "after_due_date", "after_published", "visible"}


def check_results_json(results: dict) -> None:
    """Gradescope's results.json: a score or tests with scores, only keys it knows, right types."""
    assert set(results) <= TOP_KEYS, set(results) - TOP_KEYS
    assert isinstance(results["score"], int | float)
    assert results.get("visibility", "visible") in VISIBILITY
    assert results.get("stdout_visibility", "hidden") in VISIBILITY
    assert isinstance(results.get("output", ""), str)
    for test in results["tests"]:
        assert set(test) <= TEST_KEYS, set(test) - TEST_KEYS
        assert {"name", "score", "max_score", "output", "visibility"} <= set(test)
        assert isinstance(test["name"], str) and isinstance(test["output"], str)
        assert isinstance(test["score"], int | float) and isinstance(test["max_score"], int | float)
        assert 0 <= test["score"] <= test["max_score"] + 1e-9
        assert test["visibility"] in VISIBILITY
        assert test.get("status", "passed") in ("passed", "failed")


def unpack(kit, source):
    """Unpack as Gradescope's unzip does: with the modes stored in the zip."""
    with zipfile.ZipFile(kit) as zf:
        for info in zf.infolist():
            path = source / info.filename
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(zf.read(info))
            os.chmod(path, (info.external_attr >> 16) & 0o777)


@pytest.fixture(scope="module")
def autograder(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("gradescope")
    seed = tmp / "seed.txt"
    seed.write_text("the class secret\n")
    seed.chmod(0o600)
    kit = tmp / "autograder.zip"
    assert main(["gradescope", LESSON, f"--seed-file={seed}", f"--out={kit}"]) == 0
    root = tmp / "autograder"
    unpack(kit, root / "source")
    return kit, root


def run_autograder(root, files: dict) -> dict:
    submission = root / "submission"
    shutil.rmtree(submission, ignore_errors=True)
    shutil.rmtree(root / "results", ignore_errors=True)
    for name, data in files.items():
        (submission / name).parent.mkdir(parents=True, exist_ok=True)
        (submission / name).write_bytes(data)
    env = dict(os.environ, AUTOGRADER_ROOT=str(root), VOLVIS_EDU_PYTHON=sys.executable)
    done = subprocess.run(
        ["bash", str(root / "source" / "run_autograder")],
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads((root / "results" / "results.json").read_text())


def test_the_kit_holds_setup_run_autograder_and_a_private_seed(autograder):
    kit, root = autograder
    with zipfile.ZipFile(kit) as zf:
        modes = {i.filename: (i.external_attr >> 16) & 0o777 for i in zf.infolist()}
        assert zf.read("seed").decode() == "the class secret"
    assert modes["seed"] == 0o600
    assert modes["setup.sh"] & stat.S_IXUSR and modes["run_autograder"] & stat.S_IXUSR
    assert "volvis-edu/pyproject.toml" in modes and "volvis-edu/volvis_edu/grading/grader.py" in modes
    for script in ("setup.sh", "run_autograder"):
        assert subprocess.run(["bash", "-n", str(root / "source" / script)]).returncode == 0


def test_run_autograder_finds_the_notebook_whatever_its_name_and_writes_valid_results(autograder):
    _, root = autograder
    other = solutions_dir() / "00_scalar_fields.ipynb"
    results = run_autograder(
        root,
        {
            "My Homework (2).ipynb": NOTEBOOK.read_bytes(),
            "notes/another lesson.ipynb": other.read_bytes(),
            "readme.txt": b"hello",
        },
    )
    check_results_json(results)
    assert "max_score" not in results
    assert results["score"] == pytest.approx(lesson_max_score(LESSON))
    assert sum(t["max_score"] for t in results["tests"]) == pytest.approx(lesson_max_score(LESSON))
    hidden = [t for t in results["tests"] if t["visibility"] == "after_due_date"]
    assert hidden and all("hidden cases:" in t["output"] and " passed" in t["output"] for t in hidden)
    assert "My Homework (2).ipynb" in results["output"]


def test_an_upload_without_the_lessons_functions_gets_a_valid_zero_with_the_reason(autograder):
    _, root = autograder
    results = run_autograder(root, {"-rogue.py": b"def unrelated():\n    return 1\n"})
    check_results_json(results)
    assert results["score"] == 0 and "defines this lesson's functions" in results["output"]


def test_a_grader_failure_still_leaves_a_results_file_for_the_student(tmp_path, monkeypatch):
    from volvis_edu import cli
    from volvis_edu.grading import gradescope

    (tmp_path / "submission").mkdir()
    (tmp_path / "submission" / "mine.ipynb").write_bytes(NOTEBOOK.read_bytes())

    def broken(argv):
        raise RuntimeError("/venv/lib/secret/path.py exploded")

    monkeypatch.setattr(cli, "main", broken)
    assert gradescope.run(tmp_path, LESSON) == 1
    results = json.loads((tmp_path / "results" / "results.json").read_text())
    check_results_json(results)
    assert results["score"] == 0 and "tell your instructor" in results["output"]
    assert "secret" not in json.dumps(results)


def test_an_empty_seed_file_argument_is_refused_not_replaced_by_the_environment(
    tmp_path, monkeypatch, capsys
):
    # `--seed-file="$SEED_FILE"` with the variable unset: the kit must not quietly carry another seed.
    monkeypatch.setenv("VOLVIS_EDU_SEED", "a seed from the environment")
    kit = tmp_path / "autograder.zip"
    assert main(["gradescope", LESSON, "--seed-file=", f"--out={kit}"]) == 2
    assert not kit.exists()
    assert "volvis-edu gradescope:" in capsys.readouterr().err


@pytest.mark.parametrize("content", ["", "\n  \n"], ids=["empty", "blank"])
def test_an_empty_seed_file_is_a_one_line_error(tmp_path, capsys, content):
    seed_file = tmp_path / "seed.txt"
    seed_file.write_text(content)
    seed_file.chmod(0o600)
    kit = tmp_path / "autograder.zip"
    assert main(["gradescope", LESSON, f"--seed-file={seed_file}", f"--out={kit}"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("volvis-edu gradescope:") and "Traceback" not in err
    assert not kit.exists()
