"""``volvis-edu datasets``: write a procedural data set to ``.npy``, ``.vti`` or a PNG slice stack.

Usage::

    volvis-edu datasets --list
    volvis-edu datasets NAME --out FILE [--size N] [--seed S] [--param KEY=VALUE ...]

The format follows ``FILE``: ``*.npy`` (+ ``*.json`` sidecar), ``*.vti`` (VTK XML ImageData,
for ParaView), a folder (``out/``, or a path without suffix) or ``out/PREFIX.png`` for one PNG
per slice. ``--size`` is samples per axis, ``64`` or ``64,64,32``. ``--param`` passes any other
keyword of the generator (``--param n=3 --param l=1``), values read as Python literals.

The console script builds the parser and calls :func:`configure_parser` and :func:`run`;
``python -m datasets_gen`` does the same.
"""

from __future__ import annotations

import argparse
import ast
import difflib
import inspect
import sys
from pathlib import Path

__all__ = ["configure_parser", "run"]


def _parse_size(text: str):
    parts = [p for p in text.replace("x", ",").split(",") if p.strip()]
    try:
        values = [int(p) for p in parts]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"--size must be an int or ints separated by commas, got {text!r}"
        ) from None
    if not values:
        raise argparse.ArgumentTypeError("--size must not be empty")
    return values[0] if len(values) == 1 else tuple(values)


def _parse_param(text: str):
    key, sep, value = text.partition("=")
    key = key.strip()
    if not sep or not key.isidentifier():
        raise argparse.ArgumentTypeError(f"--param must look like KEY=VALUE, got {text!r}")
    try:
        parsed = ast.literal_eval(value.strip())
    except (ValueError, SyntaxError):
        parsed = value.strip()  # a bare word, e.g. kind=quadratic
    return key, parsed


def configure_parser(parser: argparse.ArgumentParser) -> None:
    """Add the ``datasets`` subcommand's arguments to ``parser``."""
    parser.description = "Write one of the course's procedural data sets (nothing is downloaded)."
    parser.add_argument("name", nargs="?", help="data set name (see --list)")
    parser.add_argument("--list", action="store_true", help="list the data sets and what they are for")
    parser.add_argument("--out", "-o", help="output: FILE.npy, FILE.vti, a folder/ or folder/PREFIX.png")
    parser.add_argument("--size", type=_parse_size, help="samples per axis: N or N,N,N")
    parser.add_argument("--seed", type=int, help="seed, for the generators that take one")
    parser.add_argument(
        "--param",
        "-p",
        type=_parse_param,
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="any other keyword argument of the generator (repeatable)",
    )
    parser.add_argument("--axis", type=int, default=2, choices=(0, 1, 2), help="slicing axis of a PNG stack")
    parser.add_argument(
        "--encoding", default="binary", choices=("binary", "ascii"), help="data encoding of a .vti file"
    )


def _error(message: str) -> int:
    print(f"volvis-edu datasets: error: {message}", file=sys.stderr)
    return 2


def _list() -> int:
    from . import describe

    table = describe()
    width = max(map(len, table))
    for name, purpose in table.items():
        print(f"{name:<{width}}  {purpose}")
    return 0


def run(args: argparse.Namespace) -> int:
    """Run ``volvis-edu datasets`` with parsed ``args``; returns the exit status (0 ok, 2 usage error)."""
    from . import REGISTRY
    from .io import write_npy, write_png_stack, write_vti

    if getattr(args, "list", False):
        return _list()
    name = getattr(args, "name", None)
    if not name:
        return _error("give a data set NAME (or --list to see them)")
    if name not in REGISTRY:
        close = difflib.get_close_matches(name, REGISTRY, n=3)
        hint = f"; did you mean {', '.join(close)}?" if close else "; see --list"
        return _error(f"unknown data set {name!r}{hint}")
    out = getattr(args, "out", None)
    if not out:
        return _error("--out is required: FILE.npy, FILE.vti, a folder/ or folder/PREFIX.png")

    generator = REGISTRY[name]
    accepted = inspect.signature(generator).parameters
    kwargs = dict(getattr(args, "param", None) or [])
    for key, value in (("size", getattr(args, "size", None)), ("seed", getattr(args, "seed", None))):
        if value is not None:
            kwargs[key] = value
    unknown = sorted(set(kwargs) - set(accepted))
    if unknown:
        options = ", ".join(accepted)
        return _error(f"{name} does not take {', '.join(unknown)} (its arguments: {options})")
    try:
        volume = generator(**kwargs)
    except (TypeError, ValueError) as exc:
        return _error(f"{name}: {exc}")

    out_text = str(out)
    target = Path(out_text)
    try:
        if target.suffix == ".npy":
            written = list(write_npy(volume, target))
        elif target.suffix == ".vti":
            written = [write_vti(volume, target, encoding=getattr(args, "encoding", "binary"))]
        elif (
            target.suffix == ".png"
            or target.suffix == ""
            or out_text.endswith(("/", "\\"))
            or target.is_dir()
        ):
            if volume.ndim != 3:
                return _error(f"{name} is 2D: PNG stacks need a 3D data set; write .npy or .vti instead")
            if target.suffix == ".png":
                folder, prefix = target.parent, target.stem
            else:
                folder, prefix = target, "slice"
            written = write_png_stack(volume, folder, axis=getattr(args, "axis", 2), prefix=prefix)
            written = [folder / "slices.json", written[0], written[-1]]
        else:
            return _error(f"--out must end in .npy, .vti, .png or be a folder, got {out_text!r}")
    except OSError as exc:
        return _error(f"cannot write {out_text}: {exc}")
    print(f"{name}: {volume!r}")
    for path in written:
        print(f"wrote {path}")
    return 0
