"""``volvis-edu warmup`` and the first-start warm-up of ``volvis-edu lab``."""

from __future__ import annotations

import io
import os

import pytest

from volvis_edu import cli, warmup


def _boom():
    raise RuntimeError("boom")


def test_run_reports_progress_and_goes_on_after_a_failing_step():
    calls = []
    out = io.StringIO()
    failed = warmup.run(out=out, steps=[("broken", _boom), ("fine", lambda: calls.append(1))])
    text = out.getvalue()
    assert failed == ["broken"] and calls == [1]
    assert "[1/2] broken ..." in text and "broken failed: RuntimeError: boom" in text
    assert "[2/2] fine:" in text and "1 step(s) failed" in text


def test_main_marks_the_sources_warm_only_when_every_step_passed(tmp_path, monkeypatch):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(warmup, "STEPS", [("broken", _boom)])
    assert warmup.main() == 1 and not warmup.is_warm()
    monkeypatch.setattr(warmup, "STEPS", [("fine", lambda: None)])
    assert warmup.main() == 0 and warmup.is_warm()
    assert warmup.marker_path().parent == tmp_path


def test_the_marker_changes_when_a_source_changes(tmp_path, monkeypatch):
    (tmp_path / "kernels.py").write_text("x = 1\n")
    monkeypatch.setattr(warmup, "PACKAGE_DIR", tmp_path)
    before = warmup.fingerprint()
    (tmp_path / "kernels.py").write_text("x = 22\n")  # Numba's cache index sees size and mtime
    assert warmup.fingerprint() != before


@pytest.mark.parametrize(
    ("warm", "argv", "started"),
    [(False, [], True), (True, [], False), (False, ["--no-warmup"], False)],
)
def test_lab_warms_up_in_the_background_the_first_time(tmp_path, monkeypatch, warm, argv, started):
    launched, jupyter = [], []
    monkeypatch.setattr(warmup, "is_warm", lambda: warm)
    monkeypatch.setattr(warmup, "start_background", lambda: launched.append(True))
    monkeypatch.setattr(cli.subprocess, "call", lambda cmd: jupyter.append(cmd) or 0)
    assert cli.main(["lab", "--dir", str(tmp_path), "--no-browser", *argv]) == 0
    assert bool(launched) is started and len(jupyter) == 1


def test_lab_dry_run_starts_no_warm_up(tmp_path, monkeypatch):
    monkeypatch.setattr(warmup, "is_warm", lambda: False)
    monkeypatch.setattr(warmup, "start_background", lambda: pytest.fail("dry run started the warm-up"))
    assert cli.main(["lab", "--dir", str(tmp_path), "--dry-run"]) == 0


@pytest.mark.slow
def test_every_warmup_step_runs(monkeypatch):
    # A step that raises would leave its kernels cold without anyone noticing.
    out = io.StringIO()
    monkeypatch.setenv("NUMBA_CACHE_DIR", os.environ.get("NUMBA_CACHE_DIR", ""))
    assert warmup.run(out=out) == [], out.getvalue()
    assert out.getvalue().count(" s\n") >= len(warmup.STEPS)


@pytest.mark.slow
def test_the_capstone_step_compiles_every_kernel_of_its_modules():
    # Each of these modules' kernels costs 22-71 s cold: one left out means a cell that "hangs".
    # The kernels the Python wrappers call (``_k.name(``) are the entry points; the helpers they
    # call are compiled into them.
    import importlib
    import inspect
    import re

    steps = dict(warmup.STEPS)
    steps["segmentation, mesh clean-up, slice-contour-connect"]()
    cold, seen = [], 0
    for name in ("segmentation", "mesh_cleanup", "contour_connect"):
        wrapper = importlib.import_module(f"volvis_edu.{name}")
        kernels = importlib.import_module(f"volvis_edu._{name}_kernels")
        for called in sorted(set(re.findall(r"\b_k\.(\w+)\(", inspect.getsource(wrapper)))):
            seen += 1
            if not getattr(kernels, called).signatures:
                cold.append(f"{kernels.__name__}.{called}")
    assert seen >= 8, f"only {seen} kernel calls found in the wrappers: has the layout changed?"
    assert not cold, f"kernels the warm-up leaves cold: {cold}"


@pytest.mark.slow
def test_the_rendering_step_compiles_the_gradient_opacity_paths():
    # Lesson 10's gradient opacity makes the ray caster read the gradient: other kernel
    # signatures (the gradient argument an array, not None), 11 s of compiling in a cell when cold.
    from numba import types

    from volvis_edu.rendering import _raycast_kernels as _k

    dict(warmup.STEPS)["ray casting, texture slices, splatting"]()
    kinds = {
        (isinstance(sig[1], types.Array), isinstance(sig[2], types.Array))
        for sig in _k.composite_kernel.signatures
    }
    # (gradient opacity, shading): all four combinations are lessons' renders
    assert kinds == {(False, False), (False, True), (True, False), (True, True)}, kinds
