"""Graders of lesson 01 (colour mapping and height fields). Run against the solutions by default."""

from volvis_edu.grading.pytest_plugin import exercise_test

LESSON = "01"

test_apply_colour_table = exercise_test("01.apply_colour_table")
test_banded_colours = exercise_test("01.banded_colours")
test_height_field = exercise_test("01.height_field")
