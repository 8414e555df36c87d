"""The table exercise -> the rules its lesson states -> the public case testing each, from the declarations.

``python -m volvis_edu.grading.rules > docs/rules.md`` writes it; a test checks it is current.
"""

from __future__ import annotations

from .exercise import Rule
from .registry import available_lessons, load_lesson


def rules_markdown() -> str:
    """``docs/rules.md``: per lesson, each exercise's declared rules, the case testing each, its mistakes."""
    out = [
        "# Rules the lessons state and the cases that test them",
        "",
        "Generated from the exercise declarations (`volvis_edu/grading/lessons/`) by",
        "`python -m volvis_edu.grading.rules > docs/rules.md`; do not edit by hand. Each rule is a",
        "convention the lesson text promises; the public case named beside it fails an answer that",
        "breaks it, and `tests/test_mistakes.py` checks that the declared mistake named under",
        '"broken by" fails that case. The last column counts the exercise\'s declared typical',
        "mistakes (each tested to lose points with its own hint).",
        "",
    ]
    for lesson in available_lessons():
        out += [
            f"## Lesson {lesson}",
            "",
            "| exercise | rule | public case | broken by | mistakes |",
            "|---|---|---|---|---|",
        ]
        for ex in load_lesson(lesson):
            rules: list[Rule | None] = list(ex.rules) or [None]
            for k, rule in enumerate(rules):
                name = f"`{ex.id}`" if k == 0 else ""
                count = str(len(ex.mistakes)) if k == 0 else ""
                if rule is None:
                    out.append(f"| {name} | (no rule declared yet) | | | {count} |")
                else:
                    row = [name, _cell(rule.text), _cell(rule.case), _cell(rule.mistake), count]
                    out.append("| " + " | ".join(row) + " |")
        out.append("")
    return "\n".join(out)


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


if __name__ == "__main__":
    print(rules_markdown())
