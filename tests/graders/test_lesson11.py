"""Graders of lesson 11 (object-order rendering). Run against the solutions by default."""

from volvis_edu.grading.pytest_plugin import exercise_test

LESSON = "11"

test_slice_axis = exercise_test("11.slice_axis")
test_slice_opacity = exercise_test("11.slice_opacity")
test_footprint_table = exercise_test("11.footprint_table")
test_composite_slices = exercise_test("11.composite_slices")
