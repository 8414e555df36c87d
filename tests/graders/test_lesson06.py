"""Graders of lesson 06 (marching tetrahedra). Run against the solutions by default."""

from volvis_edu.grading.pytest_plugin import exercise_test

LESSON = "06"

test_cube_tetrahedra = exercise_test("06.cube_tetrahedra")
test_tetra_triangles = exercise_test("06.tetra_triangles")
test_fusion_error = exercise_test("06.fusion_error")
