import itertools
import os
import re
from pathlib import Path

import pytest

# Headless everywhere: pyvista renders offscreen through EGL, notebooks use the static backend.
os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
os.environ.setdefault("VOLVIS_EDU_PV_BACKEND", "static")

pytest_plugins = ["volvis_edu.grading.pytest_plugin"]

# Every test in these folders is slow (each grades a lesson's solution in sealed workers). When
# the run leaves slow tests out (the fast lane, ``-m "not slow"``), the folder is not even
# collected: collecting it builds every exercise's cases, which costs more than the lane's tests.
SLOW_FOLDERS = (Path(__file__).parent / "graders",)
# The markers every test there carries (the grader plugin's, slow, and parametrize: one test a case).
SLOW_FOLDER_MARKERS = frozenset({"slow", "points", "exercise", "parametrize"})
# A test file whose module-level ``pytestmark`` names ``pytest.mark.slow`` is slow throughout: the
# fast lane does not import it either (test_browser.py alone would import nbformat, ~2 s).
_SLOW_PYTESTMARK = re.compile(r"^pytestmark\s*=.*\bpytest\.mark\.slow\b", re.MULTILINE)
# What pytest's -m grammar reads as a name (its own lexer's pattern), less the operators.
_MARK_NAME = re.compile(r"[\w:+\-.\[\]\\/]+")


def _always_deselected(config, markers: frozenset) -> bool:
    """Whether ``-m`` leaves out every test carrying ``markers``, whatever other markers it carries.

    Each other name the expression mentions is tried both ways (present and absent), so a file is
    skipped only when none of its tests could be selected.
    """
    markexpr = config.getoption("markexpr", "")
    if not markexpr:
        return False
    try:  # pytest's own parser of -m, so that any expression is read as pytest reads it
        from _pytest.mark.expression import Expression
    except ImportError:  # a pytest that moved it: collect everything, as before
        return False
    expression = Expression.compile(markexpr)
    free = sorted(set(_MARK_NAME.findall(markexpr)) - {"and", "or", "not"} - markers)
    if len(free) > 12:  # too many combinations to try: collect, as without this shortcut
        return False
    for present in itertools.product((False, True), repeat=len(free)):
        names = markers | {name for name, on in zip(free, present, strict=True) if on}
        if expression.evaluate(lambda name, names=names, **kwargs: name in names):
            return False
    return True


def _slow_file(path: Path) -> bool:
    if path.suffix != ".py" or not path.name.startswith("test_"):
        return False
    try:
        return bool(_SLOW_PYTESTMARK.search(path.read_text(encoding="utf-8")))
    except (OSError, UnicodeDecodeError):
        return False


def pytest_ignore_collect(collection_path, config):
    if any(collection_path.is_relative_to(f) for f in SLOW_FOLDERS):
        if _always_deselected(config, SLOW_FOLDER_MARKERS):
            return True
    elif _always_deselected(config, frozenset({"slow"})) and _slow_file(collection_path):
        return True
    return None


def pytest_collection_modifyitems(config, items):
    for item in items:
        if any(item.path.is_relative_to(f) for f in SLOW_FOLDERS):
            item.add_marker(pytest.mark.slow)
