"""Graders of lesson 03 (marching squares). Run against the solutions by default."""

from volvis_edu.grading.pytest_plugin import exercise_test

LESSON = "03"

test_case_index = exercise_test("03.case_index")
test_edge_crossing = exercise_test("03.edge_crossing")
test_decide_ambiguous = exercise_test("03.decide_ambiguous")
test_contour_segments = exercise_test("03.contour_segments")
