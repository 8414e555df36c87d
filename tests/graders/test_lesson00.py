"""Graders of lesson 00 (scalar fields). Run against the solutions by default."""

from volvis_edu.grading.pytest_plugin import exercise_test

LESSON = "00"

test_trilinear_cell = exercise_test("00.trilinear_cell")
test_sample_trilinear = exercise_test("00.sample_trilinear")
test_central_gradient = exercise_test("00.central_gradient")
