"""Graders of lesson 04 (marching cubes). Run against the solutions by default."""

from volvis_edu.grading.pytest_plugin import exercise_test

LESSON = "04"

test_cube_index = exercise_test("04.cube_index")
test_edge_vertex = exercise_test("04.edge_vertex")
test_table_entry = exercise_test("04.table_entry")
test_small_marching_cubes = exercise_test("04.small_marching_cubes")
