"""check(): the notebook's self-check table."""

import numpy as np
import pytest

from volvis_edu.grading import check
from volvis_edu.grading.check import STRICT_ENV


def trilinear_cell(corners, u, v, w):
    c = np.asarray(corners, float)
    cx = c[0] * (1 - u) + c[1] * u
    cy = cx[0] * (1 - v) + cx[1] * v
    return float(cy[0] * (1 - w) + cy[1] * w)


def test_correct_function_passes_by_name():
    report = check(trilinear_cell)
    assert report.passed and "all public cases pass" in repr(report)
    assert "<table>" in report._repr_html_()


def test_wrong_function_gets_a_table_with_hints():
    def swapped(corners, u, v, w):
        return trilinear_cell(corners, 1 - u, 1 - v, 1 - w)

    report = check("00.trilinear_cell", swapped)
    text = repr(report)
    assert not report.passed and "[FAIL]" in text and "weights are swapped" in text


def test_stub_says_not_implemented_and_strict_mode_ignores_it(monkeypatch):
    def trilinear_cell(corners, u, v, w):
        raise NotImplementedError

    monkeypatch.setenv(STRICT_ENV, "1")
    report = check(trilinear_cell)
    assert not report.implemented and "not implemented yet" in repr(report)


def test_strict_mode_raises_on_a_real_failure(monkeypatch):
    monkeypatch.setenv(STRICT_ENV, "1")
    with pytest.raises(AssertionError, match="FAIL"):
        check("00.trilinear_cell", lambda c, u, v, w: 0.0)


def test_exceptions_are_reported_not_raised():
    def central_gradient(f, spacing):
        return f[10_000]

    report = check(central_gradient)
    assert not report.passed and "IndexError" in repr(report)


def test_bad_arguments():
    with pytest.raises(TypeError, match="needs your function"):
        check("00.trilinear_cell")
    with pytest.raises(KeyError, match="no exercise asks for a function named"):
        check(lambda x: x)
