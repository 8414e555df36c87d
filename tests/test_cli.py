"""The volvis-edu command answers --help for every subcommand and wires them up."""

import subprocess
import sys

import pytest

from volvis_edu.cli import main


@pytest.mark.parametrize("sub", ["lab", "datasets", "grade", "release", "bench"])
def test_help(sub):
    done = subprocess.run(
        [sys.executable, "-m", "volvis_edu.cli", sub, "--help"], capture_output=True, text=True
    )
    assert done.returncode == 0 and "usage: volvis-edu" in done.stdout


def test_lab_dry_run_points_at_lessons(capsys):
    assert main(["lab", "--dry-run", "--no-browser", "--port", "8899"]) == 0
    out = capsys.readouterr().out
    assert "jupyter lab" in out and "lessons" in out and "--no-browser" in out and "--port=8899" in out


def test_lab_refuses_a_missing_folder(tmp_path, capsys):
    assert main(["lab", "--dir", str(tmp_path / "nope"), "--dry-run"]) == 2
    assert "no lessons folder" in capsys.readouterr().err


def test_datasets_list(capsys):
    assert main(["datasets", "--list"]) == 0
    assert "metaballs" in capsys.readouterr().out
