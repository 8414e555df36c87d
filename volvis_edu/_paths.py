"""Where the course's folders are (the package is installed from a checkout, editable)."""

from __future__ import annotations

import os
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent


def repo_root() -> Path:
    """The checkout holding ``lessons/`` and ``solutions/``.

    ``VOLVIS_EDU_ROOT`` wins; then the current folder or one of its parents; then the folder
    above the package (an editable install from a clone).
    """
    env = os.environ.get("VOLVIS_EDU_ROOT")
    if env:
        return Path(env).resolve()
    here = Path.cwd().resolve()
    for candidate in (here, *here.parents):
        if (candidate / "solutions").is_dir() and (candidate / "volvis_edu").is_dir():
            return candidate
    return PACKAGE_DIR.parent


def lessons_dir() -> Path:
    return repo_root() / "lessons"


def solutions_dir() -> Path:
    return repo_root() / "solutions"
