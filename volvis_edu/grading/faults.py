"""Planted faults: how many small mutations of the solution blocks does the grader catch?

``python -m volvis_edu.grading.faults 03 09`` mutates every solution block of those lessons one
change at a time — a comparison flipped (``<`` / ``<=``, ``==`` / ``!=``), an arithmetic operator
swapped (``+`` / ``-``, ``*`` / ``/``), a constant moved by one (off-by-one; 0.5 -> 1.5), a sign
dropped — grades each mutant on the public and hidden cases of the exercise it belongs to (all
mutants of an exercise in one worker) and reports, per lesson, the share that loses points, the
share of those with a specific hint, and the survivors (some are equivalent mutants that no grader
can catch; the others point at a missing case). A development tool, not a test: a lesson takes
one to a few minutes.
"""

from __future__ import annotations

import argparse
import ast
import copy
from collections.abc import Iterator
from dataclasses import dataclass

from .._paths import solutions_dir
from .registry import available_lessons, load_lesson
from .submission import load_submission
from .testing import judge_sources

BEGIN, END = "### BEGIN SOLUTION", "### END SOLUTION"

_COMPARE_SWAP = {
    ast.Lt: ast.LtE,
    ast.LtE: ast.Lt,
    ast.Gt: ast.GtE,
    ast.GtE: ast.Gt,
    ast.Eq: ast.NotEq,
    ast.NotEq: ast.Eq,
}
_BINOP_SWAP = {
    ast.Add: ast.Sub,
    ast.Sub: ast.Add,
    ast.Mult: ast.Div,
    ast.Div: ast.Mult,
    ast.FloorDiv: ast.Mult,
}


@dataclass
class Mutant:
    exercise: str
    line: int
    change: str
    source: str
    text: str = ""  # the original line


@dataclass
class Result:
    mutant: Mutant
    caught: bool
    specific_hint: bool
    any_hint: bool


def _solution_lines(source: str) -> set[int]:
    """1-based line numbers strictly inside the cell's solution blocks."""
    inside, lines = False, set()
    for number, text in enumerate(source.splitlines(), start=1):
        if text.strip().startswith(BEGIN):
            inside = True
        elif text.strip().startswith(END):
            inside = False
        elif inside:
            lines.add(number)
    return lines


def _mutations(node: ast.AST) -> Iterator[tuple[str, ast.AST]]:
    """(description, replacement node) for each planted fault of one node."""
    if isinstance(node, ast.Compare):
        for k, op in enumerate(node.ops):
            if type(op) in _COMPARE_SWAP:
                compare = copy.deepcopy(node)
                compare.ops[k] = _COMPARE_SWAP[type(op)]()
                yield f"{type(op).__name__} -> {type(compare.ops[k]).__name__}", compare
    elif isinstance(node, ast.BinOp | ast.AugAssign) and type(node.op) in _BINOP_SWAP:
        binop = copy.deepcopy(node)
        binop.op = _BINOP_SWAP[type(node.op)]()
        yield f"{type(node.op).__name__} -> {type(binop.op).__name__}", binop
    elif (
        isinstance(node, ast.Constant)
        and isinstance(node.value, int | float)
        and not isinstance(node.value, bool)
    ):
        for delta in (1, -1):
            constant = copy.deepcopy(node)
            constant.value = node.value + delta
            yield f"{node.value!r} -> {constant.value!r}", constant
    elif isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
        yield "sign dropped", copy.deepcopy(node.operand)


class _Replace(ast.NodeTransformer):
    def __init__(self, target: ast.AST, replacement: ast.AST):
        self.target, self.replacement = target, replacement

    def visit(self, node):
        if node is self.target:
            return self.replacement
        return super().visit(node)


def _candidates(tree: ast.AST, lines: set[int]) -> list[tuple[ast.expr | ast.stmt, str, ast.AST]]:
    # _mutations changes only expressions and statements (nodes with a line number).
    return [
        (node, change, replacement)
        for node in ast.walk(tree)
        if isinstance(node, ast.expr | ast.stmt)
        and node.lineno in lines
        and not (isinstance(node, ast.Constant) and isinstance(node.value, bool))
        for change, replacement in _mutations(node)
    ]


def mutants(lesson: str) -> list[Mutant]:
    """Every single-fault mutant of the lesson's solution blocks, with the lesson's other exercise cells."""
    (path,) = sorted(solutions_dir().glob(f"{lesson}_*.ipynb"))
    cells = [src for _, src in load_submission(path).cells]
    out = []
    for ex in load_lesson(lesson):
        for k, source in enumerate(cells):
            if ex.function not in {n.name for n in ast.parse(source).body if isinstance(n, ast.FunctionDef)}:
                continue
            lines = _solution_lines(source)
            others = "\n\n".join(c for j, c in enumerate(cells) if j != k)
            for index in range(len(_candidates(ast.parse(source), lines))):
                tree = ast.parse(source)  # the transformer edits in place: a fresh tree per mutant
                node, change, replacement = _candidates(tree, lines)[index]
                mutated = ast.unparse(_Replace(node, replacement).visit(tree))
                text = source.splitlines()[node.lineno - 1].strip()
                out.append(Mutant(ex.id, node.lineno, change, others + "\n\n" + mutated, text))
    return out


def measure(lesson: str, *, seed: int = 2024) -> list[Result]:
    """Grade every mutant of ``lesson`` on its exercise's public and hidden cases."""
    results = []
    exercises = {ex.id: ex for ex in load_lesson(lesson)}
    all_mutants = mutants(lesson)
    for exercise_id, ex in exercises.items():
        own = [m for m in all_mutants if m.exercise == exercise_id]
        if not own:
            continue
        for mutant, outcomes in zip(own, judge_sources(ex, [m.source for m in own], seed=seed), strict=True):
            failed = [o for o in outcomes if not o.passed]
            specific = any(o.hint and o.hint != ex.generic_hint for o in failed)
            results.append(Result(mutant, bool(failed), specific, any(o.hint for o in failed)))
    return results


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("lessons", nargs="*", help="lesson numbers (default: all)")
    parser.add_argument("--survivors", action="store_true", help="list the mutants that keep full marks")
    args = parser.parse_args(argv)
    for lesson in args.lessons or available_lessons():
        lesson = lesson.zfill(2)
        results = measure(lesson)
        caught = [r for r in results if r.caught]
        share = len(caught) / len(results) if results else 1.0
        hinted = sum(r.any_hint for r in caught)
        specific = sum(r.specific_hint for r in caught)
        print(
            f"lesson {lesson}: {len(caught)} of {len(results)} planted faults lose points ({share:.0%}); "
            f"{hinted} of those with a hint, {specific} with a specific one"
        )
        if args.survivors:
            for r in results:
                if not r.caught:
                    print(
                        f"    survives: {r.mutant.exercise} line {r.mutant.line}: {r.mutant.change} in {r.mutant.text!r}"
                    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
