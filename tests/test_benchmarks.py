"""The benchmark runner works end to end on tiny inputs (timings themselves are not asserted)."""

import argparse

from benchmarks import runner


def test_runner_prints_a_table_with_ratios(capsys):
    assert (
        runner.run(argparse.Namespace(cases=["trilinear", "gradient"], size="tiny", repeat=1, list=False))
        == 0
    )
    out = capsys.readouterr().out
    assert "volvis_edu.trilinear" in out and "numpy.gradient (stacked)" in out
    ours = [line for line in out.splitlines() if "volvis_edu." in line]
    assert ours and all(line.rstrip().endswith("1.00x") for line in ours)


def test_unknown_case_is_an_error(capsys):
    assert runner.run(argparse.Namespace(cases=["no-such-case"], size="tiny", repeat=1, list=False)) == 2
    assert "try --list" in capsys.readouterr().err


def test_cli_lists_cases(capsys):
    from volvis_edu.cli import main

    assert main(["bench", "--list"]) == 0
    assert "trilinear" in capsys.readouterr().out
