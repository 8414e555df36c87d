"""Graders of lesson 05 (ambiguity and the asymptotic decider). Run against the solutions by default."""

from volvis_edu.grading.pytest_plugin import exercise_test

LESSON = "05"

test_asymptotic_decider = exercise_test("05.asymptotic_decider")
test_count_holes = exercise_test("05.count_holes")
