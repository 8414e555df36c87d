"""Graders of lesson 07 (opaque cubes and dividing cubes). Run against the solutions by default."""

from volvis_edu.grading.pytest_plugin import exercise_test

LESSON = "07"

test_surface_cells = exercise_test("07.surface_cells")
test_shell_faces = exercise_test("07.shell_faces")
test_classify_subcell = exercise_test("07.classify_subcell")
test_shade_point = exercise_test("07.shade_point")
