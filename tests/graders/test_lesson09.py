"""Graders of lesson 09 (emission-absorption and compositing). Run against the solutions by default."""

from volvis_edu.grading.pytest_plugin import exercise_test

LESSON = "09"

test_slab_opacity = exercise_test("09.slab_opacity")
test_front_to_back = exercise_test("09.front_to_back")
test_back_to_front = exercise_test("09.back_to_front")
test_mip_ray = exercise_test("09.mip_ray")
test_early_termination = exercise_test("09.early_termination")
