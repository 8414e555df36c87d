"""Graders of lesson 02 (slicing and wire-frame contours). Run against the solutions by default."""

from volvis_edu.grading.pytest_plugin import exercise_test

LESSON = "02"

test_plane_points = exercise_test("02.plane_points")
test_sample_plane = exercise_test("02.sample_plane")
test_place_contours = exercise_test("02.place_contours")
