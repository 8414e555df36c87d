"""Every registered exercise's declared mistakes and correct alternatives, run as submissions.

Generated from the declarations (``volvis_edu/grading/lessons/``): nothing here names a mistake.
All sources of one exercise run in one worker. Each mistake must lose points on a public case,
get its own hint and no other mistake's; each alternative must keep full marks, hidden cases
included; each rule's mistake fails the rule's case.
"""

import pytest

from volvis_edu.grading.exercise import PRELUDE
from volvis_edu.grading.registry import available_lessons, load_lesson
from volvis_edu.grading.testing import _wrapped, judge_in_process, judge_sources, mistake_problems

# Runs whole notebooks, workers or grading sessions: the full run only, not the fast lane.
pytestmark = pytest.mark.slow

EXERCISES = {ex.id: ex for lesson in available_lessons() for ex in load_lesson(lesson)}


@pytest.mark.parametrize("exercise_id", sorted(EXERCISES))
def test_mistakes_lose_points_with_their_own_hint_and_alternatives_pass(exercise_id):
    ex = EXERCISES[exercise_id]
    written = [m for m in ex.mistakes if m.source]
    runs = judge_sources(ex, [m.source for m in written] + list(ex.alternatives))
    problems = []
    by_name = {m.name: outcomes for m, outcomes in zip(written, runs, strict=False)}
    for mistake in ex.mistakes:
        if mistake.implementation is not None:
            by_name[mistake.name] = judge_in_process(ex, mistake.implementation)
        problems += mistake_problems(ex, mistake, by_name[mistake.name])
    # A rule that names the mistake breaking it: that mistake fails the rule's case.
    for rule in ex.rules:
        if rule.mistake:
            failed = {o.case.name for o in by_name.get(rule.mistake, []) if not o.passed}
            if rule.case not in failed:
                problems.append(f"{exercise_id}: rule {rule.text!r}: {rule.mistake!r} passes {rule.case!r}")
    for k, outcomes in enumerate(runs[len(written) :]):
        failed = [o.feedback() for o in outcomes if not o.passed]
        if failed:
            problems.append(f"{exercise_id}: correct alternative {k} failed: {failed}")
        if not any(o.case.hidden for o in outcomes):
            problems.append(f"{exercise_id}: no hidden case was run")
    assert not problems, "\n".join(problems)


def test_every_exercise_declares_mistakes():
    assert all(ex.mistakes for ex in EXERCISES.values()), [
        i for i, ex in EXERCISES.items() if not ex.mistakes
    ]


# Hidden cases come from the class's secret seed: a correct answer must keep full marks whatever
# that seed is, not only for TEST_SEED. A hidden case outside what the lesson states (12.join_contours
# once drew clockwise contours the lesson rules out) makes a right answer lose points by chance.
OTHER_SEEDS = range(1, 5)
WITH_HIDDEN = sorted(i for i, ex in EXERCISES.items() if ex.hidden_cases is not None and ex.alternatives)


@pytest.mark.parametrize("exercise_id", WITH_HIDDEN)
def test_correct_alternatives_pass_the_hidden_cases_of_any_seed(exercise_id):
    ex = EXERCISES[exercise_id]
    answers = []
    for k, source in enumerate(ex.alternatives):
        namespace: dict = {}
        exec(PRELUDE + _wrapped(k, source, ex.function), namespace)  # our own sources, trusted
        answers.append(namespace[f"__run_{k}"])
    problems = []
    for seed in OTHER_SEEDS:
        hidden = [case for case in ex.cases(seed=seed) if case.hidden]
        for k, answer in enumerate(answers):
            for case in hidden:
                args, kwargs = case.copy_args()
                outcome = ex.judge(case, "ok", answer(*args, **kwargs))
                if not outcome.passed:
                    problems.append(f"seed {seed}, alternative {k}, {case.name}: {outcome.feedback()}")
    assert not problems, "\n".join(problems[:10])
