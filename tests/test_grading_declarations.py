"""Declarations are the single source: a declared exercise cannot be forgotten by the graders.

Also: what a notebook says about itself (its lesson, its cells' tags) is read strictly.
"""

import dataclasses
import json
import subprocess
import sys
import textwrap
import types

import conftest
import pytest

from volvis_edu.grading import registry
from volvis_edu.grading.exercise import Case
from volvis_edu.grading.pytest_plugin import (
    _check_every_exercise_has_a_test as check_every_exercise_has_a_test,
)
from volvis_edu.grading.pytest_plugin import exercise_test, lesson_tests
from volvis_edu.grading.registry import get_exercise, load_lesson
from volvis_edu.grading.submission import load_submission, read_notebook


@pytest.fixture
def extra_exercise(monkeypatch):
    """A further exercise declared for lesson 09, for this test only."""

    def declare(public_cases):
        ex = dataclasses.replace(
            get_exercise("09.mip_ray"), id="09.zz_extra", function="zz_extra", public_cases=public_cases
        )
        monkeypatch.setitem(registry._EXERCISES, ex.id, ex)
        return ex

    return declare


def test_a_newly_declared_exercise_gets_its_grader_test_without_editing_any_file(extra_exercise):
    extra_exercise(lambda: [Case("one", (1,))])
    tests = lesson_tests("09")
    assert {t._volvis_exercise.id for t in tests.values()} == {ex.id for ex in load_lesson("09")}
    assert "test_zz_extra" in tests


def test_an_exercise_without_cases_is_an_error_not_zero_of_zero(extra_exercise):
    extra_exercise(lambda: [])
    with pytest.raises(ValueError, match=r"09\.zz_extra"):
        exercise_test("09.zz_extra")


def test_a_grader_module_that_forgets_an_exercise_does_not_run():
    # What pytest's collection hands the plugin: items, each knowing its module (doctests: None).
    module = types.ModuleType("test_lesson09")
    module.LESSON = "09"
    module.test_mip_ray = exercise_test("09.mip_ray")
    items = [types.SimpleNamespace(module=module), types.SimpleNamespace(module=None)]
    with pytest.raises(pytest.UsageError, match=r"declared exercises without a test: 09\.back_to_front"):
        check_every_exercise_has_a_test(items)
    module.__dict__.update(lesson_tests("09"))
    check_every_exercise_has_a_test(items)  # complete now: no error


# What collecting the graders must not load: the plotting and notebook stacks (seconds each).
HEAVY_MODULES = ("matplotlib", "pyvista", "vtkmodules", "nbformat", "nbclient", "IPython", "ipywidgets")

_LAZY_PROBE = textwrap.dedent(
    """
    import ast, json, sys
    import numpy as np
    from volvis_edu.grading import exercise

    built, parsed = [], []
    case_init, parse = exercise.Case.__init__, ast.parse

    def counting_init(self, *args, **kwargs):
        built.append(args[0] if args else kwargs.get("name"))
        case_init(self, *args, **kwargs)

    def counting_parse(*args, **kwargs):
        if not sys._getframe(1).f_code.co_filename.endswith("inspect.py"):  # signatures of builtins
            parsed.append(sys._getframe(1).f_code.co_filename)
        return parse(*args, **kwargs)

    exercise.Case.__init__, ast.parse = counting_init, counting_parse
    import volvis_edu.grading.pytest_plugin  # what tests/conftest.py loads
    from volvis_edu.grading.registry import available_lessons, load_lesson

    exercises = [ex for lesson in available_lessons() for ex in load_lesson(lesson)]
    heavy = {HEAVY!r}
    modules = {{n: m for n, m in sys.modules.items() if n.startswith("volvis_edu.grading.lessons")}}
    # Constants imported from the library (the cube's CORNERS) are the library's, not built here.
    library = {{id(v) for n, m in list(sys.modules.items()) if n.startswith("volvis_edu.")
               and n not in modules for v in vars(m).values()}}
    report = {{
        "exercises": len(exercises),
        "cases built": list(built),
        "ast parses": list(parsed),
        "mistakes compiled": len(exercise._COMPILED),
        "module globals holding data": sorted(
            f"{{n}}.{{k}}" for n, m in modules.items() for k, v in vars(m).items()
            if isinstance(v, (np.ndarray, exercise.Case)) and id(v) not in library
        ),
        "heavy modules after import": sorted(m for m in heavy if m in sys.modules),
    }}
    # Collecting tests/graders: every exercise's cases (hidden ones too, as with a grading seed).
    n_cases = sum(len(ex.cases(seed=1)) for ex in exercises)
    report["cases after building them"] = n_cases
    report["heavy modules after the cases"] = sorted(m for m in heavy if m in sys.modules)
    print(json.dumps(report))
    """
).format(HEAVY=HEAVY_MODULES)


def test_importing_the_declarations_builds_nothing_and_collecting_loads_no_plotting():
    # A fresh interpreter: this one has long imported everything.
    run = subprocess.run([sys.executable, "-c", _LAZY_PROBE], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-3000:]
    report = json.loads(run.stdout.strip().splitlines()[-1])
    assert report["exercises"] == sum(len(load_lesson(lesson)) for lesson in registry.available_lessons())
    # Import declares; cases, arrays, compiled mistakes and parsed sources come on first use.
    assert report["cases built"] == []
    assert report["ast parses"] == [] and report["mistakes compiled"] == 0
    assert report["module globals holding data"] == []
    assert report["heavy modules after import"] == []
    # The probe did build the cases (so the counts above could have seen them), still without plotting.
    assert report["cases after building them"] > report["exercises"]
    assert report["heavy modules after the cases"] == []


def notebook(tmp_path, tags, lesson="09"):
    nb = {
        "cells": [
            {"cell_type": "code", "metadata": {"tags": tags}, "source": ["def f():\n", "    return 1\n"]},
            {"cell_type": "code", "metadata": {"tags": ["exercise"]}, "source": "def g():\n    return 2\n"},
        ],
        "metadata": {"volvis_edu": {"lesson": lesson}},
        "nbformat": 4,
        "nbformat_minor": 5,
    }
    path = tmp_path / "09_lesson.ipynb"
    path.write_text(json.dumps(nb))
    return path


def test_tags_must_be_a_list_a_string_is_not_matched_by_substring(tmp_path):
    cells, _, warnings = read_notebook(notebook(tmp_path, "not-exercise"))
    assert [src for _, src in cells] == ["def g():\n    return 2\n"]
    assert any("tags are text" in w for w in warnings)
    cells, _, warnings = read_notebook(notebook(tmp_path, ["exercise"]))
    assert len(cells) == 2 and not warnings


def test_the_lesson_comes_from_the_name_or_the_option_and_metadata_only_reports(tmp_path):
    sub = load_submission(notebook(tmp_path, ["exercise"], lesson="05"))
    assert sub.lesson_for(None) == "09" and "metadata says lesson 05" in sub.warnings[-1]
    assert sub.lesson_for("9") == "09"
    renamed = tmp_path / "mine.ipynb"
    renamed.write_bytes(notebook(tmp_path, ["exercise"], lesson="05").read_bytes())
    assert load_submission(renamed).lesson_for(None) == "05"  # nothing else says: used, and said
    assert load_submission(renamed).lesson_for("09") == "09"


@pytest.mark.parametrize(
    ("markexpr", "markers", "skipped"),
    [
        ("", {"slow"}, False),
        ("not slow", {"slow"}, True),
        ("not slow", conftest.SLOW_FOLDER_MARKERS, True),
        ("slow", {"slow"}, False),
        ("browser", {"slow"}, False),  # a test of the file may carry browser too
        ("not slow or browser", {"slow"}, False),
        ("not (slow or browser)", {"slow"}, True),
        ("points and not slow", conftest.SLOW_FOLDER_MARKERS, True),
        ("parametrize and exercise", conftest.SLOW_FOLDER_MARKERS, False),
    ],
)
def test_the_fast_lane_skips_a_slow_file_only_when_none_of_its_tests_could_be_selected(
    markexpr, markers, skipped
):
    config = types.SimpleNamespace(getoption=lambda name, default=None: markexpr)
    assert conftest._always_deselected(config, frozenset(markers)) is skipped


def test_a_file_is_slow_throughout_by_its_module_level_pytestmark(tmp_path):
    for text, slow in [
        ("import pytest\npytestmark = [pytest.mark.browser, pytest.mark.slow]\n", True),
        ("import pytest\npytestmark = pytest.mark.slow\n", True),
        ("import pytest\n\n@pytest.mark.slow\ndef test_one():\n    pass\n", False),  # one test only
        ("import pytest\npytestmark = pytest.mark.browser\n", False),
    ]:
        path = tmp_path / "test_probe.py"
        path.write_text(text)
        assert conftest._slow_file(path) is slow, text
