"""Graders of lesson 08 (fast marching and signed distance fields). Run against the solutions by default."""

from volvis_edu.grading.pytest_plugin import exercise_test

LESSON = "08"

test_naive_distance = exercise_test("08.naive_distance")
test_eikonal_update_2d = exercise_test("08.eikonal_update_2d")
test_fast_march_2d = exercise_test("08.fast_march_2d")
test_signed_distance_from_mask = exercise_test("08.signed_distance_from_mask")
