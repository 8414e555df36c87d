"""``python -m datasets_gen NAME --out FILE``: the same as ``volvis-edu datasets``."""

import argparse
import sys

from .cli import configure_parser, run


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m datasets_gen")
    configure_parser(parser)
    return run(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
