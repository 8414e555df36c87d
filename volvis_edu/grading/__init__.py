"""Grading: exercise declarations, the isolated worker, pytest graders, reports, release.

In a notebook: ``from volvis_edu.grading import check`` and ``check(my_function)``.
"""

from .check import check
from .exercise import Case, Exercise, Mistake
from .registry import get_exercise, load_lesson

__all__ = ["Case", "Exercise", "Mistake", "check", "get_exercise", "load_lesson"]
