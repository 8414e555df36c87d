"""Each lesson's run time cold (empty Numba cache) and warm (after ``volvis-edu warmup``).

Not a benchmark case of ``volvis-edu bench`` (it runs notebooks, minutes each): run it by hand,

    python -m benchmarks.lesson_times 00 03 09            # both, cold then warm
    python -m benchmarks.lesson_times --mode warm         # all lessons, warm only
    python -m benchmarks.lesson_times --mode warm --cache DIR 09   # DIR already warmed
    python -m benchmarks.lesson_times --mode warm --upto 1 04      # the imports cell alone

It executes the SOLUTION notebooks (the slowest path: every exercise solved, every check run)
with nbclient in a fresh kernel, each mode in a fresh temporary ``NUMBA_CACHE_DIR``, and prints
a Markdown table: total time, slowest cell and its index, and the machine's load average (1 min)
when the lesson ended. The numbers for the README come from here; the machine and its load
belong next to them.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from datetime import datetime
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _seconds(cell) -> float | None:
    timing = cell.get("metadata", {}).get("execution", {})
    start, end = timing.get("iopub.execute_input"), timing.get("shell.execute_reply")
    if not (start and end):
        return None
    parse = lambda s: datetime.fromisoformat(s.replace("Z", "+00:00"))  # noqa: E731
    return (parse(end) - parse(start)).total_seconds()


def run_lesson(path: Path, workdir: Path, upto: int | None = None) -> tuple[float, list[tuple[float, int]]]:
    """Execute one notebook (its cells 0..``upto`` if given); return the total seconds and
    (seconds, index) of its cells, slowest first."""
    import nbformat

    from volvis_edu._notebook_client import sliced_polling_client

    nb = nbformat.read(path, as_version=4)
    if upto is not None:
        nb.cells = nb.cells[: upto + 1]
    started = time.monotonic()
    sliced_polling_client()(
        nb, timeout=900, kernel_name="python3", resources={"metadata": {"path": str(workdir)}}
    ).execute()
    total = time.monotonic() - started
    cells = [
        (s, i) for i, c in enumerate(nb.cells) if c.cell_type == "code" and (s := _seconds(c)) is not None
    ]
    return total, sorted(cells, reverse=True)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.lesson_times", description=__doc__)
    parser.add_argument("lessons", nargs="*", help="lesson numbers (default: all)")
    parser.add_argument("--mode", choices=["cold", "warm", "both"], default="both")
    parser.add_argument("--cache", help="warm mode: an already warmed NUMBA_CACHE_DIR (skips the warm-up)")
    parser.add_argument("--upto", type=int, help="run only the cells up to this index (1: the imports)")
    args = parser.parse_args(argv)
    solutions = sorted((ROOT / "solutions").glob("*.ipynb"))
    if args.lessons:
        solutions = [p for p in solutions if p.name[:2] in args.lessons]
    modes = ["cold", "warm"] if args.mode == "both" else [args.mode]
    saved = dict(os.environ)
    os.environ.update(VOLVIS_EDU_PV_BACKEND="static", VOLVIS_EDU_CHECK_STRICT="1")
    os.environ.pop("MPLBACKEND", None)
    rows = []
    try:
        for mode in modes:
            with tempfile.TemporaryDirectory(prefix=f"lesson-times-{mode}-") as tmp:
                os.environ["NUMBA_CACHE_DIR"] = str(Path(tmp) / "numba")
                if mode == "warm" and args.cache:
                    os.environ["NUMBA_CACHE_DIR"] = args.cache
                elif mode == "warm":
                    t0 = time.monotonic()
                    subprocess.run([sys.executable, "-m", "volvis_edu.warmup"], check=True)
                    print(f"warm-up: {time.monotonic() - t0:.0f} s", flush=True)
                for path in solutions:
                    total, cells = run_lesson(path, Path(tmp), args.upto)
                    load = os.getloadavg()[0]
                    rows.append((path.name[:2], mode, total, cells, load))
                    top = ", ".join(f"cell {i}: {s:.1f} s" for s, i in cells[:3])
                    print(
                        f"{path.name[:2]} {mode}: {total:.0f} s; slowest {top}; load {load:.1f}", flush=True
                    )
    finally:
        os.environ.clear()
        os.environ.update(saved)
    # Cell 1 of every lesson is its imports (numpy, matplotlib, pyvista/VTK): no kernel compiles there.
    print("\n| lesson | mode | run time (s) | slowest cell (s) | slowest after the imports (s) | load |")
    print("|---|---|---|---|---|---|")
    for lesson, mode, total, cells, load in rows:
        after = [(s, i) for s, i in cells if i > 1]
        rest = f"{after[0][0]:.1f} (cell {after[0][1]})" if after else "-"
        print(
            f"| {lesson} | {mode} | {total:.0f} | {cells[0][0]:.1f} (cell {cells[0][1]}) | {rest} | {load:.1f} |"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
