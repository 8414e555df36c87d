"""Graders of lesson 10 (transfer functions and shading). Run against the solutions by default."""

from volvis_edu.grading.pytest_plugin import exercise_test

LESSON = "10"

test_apply_transfer_function = exercise_test("10.apply_transfer_function")
test_shade_sample = exercise_test("10.shade_sample")
test_gradient_opacity = exercise_test("10.gradient_opacity")
