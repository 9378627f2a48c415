"""Where the shipped grammar, skill libraries, tasks and scenes live, installed or in a checkout."""

from __future__ import annotations

from functools import cache
from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent


@cache
def resource_dir(name: str) -> Path:
    """The directory of shipped resources ``name`` (``grammar``, ``skills``, ``tasks``).

    A wheel carries them under ``lilo_dsl/_share/``; a source checkout has them at the top level.
    """
    for candidate in (_PACKAGE / "_share" / name, _PACKAGE.parent / name):
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError(f"lilo resource directory {name!r} is missing from the installation")


def grammar_path() -> Path:
    """The path of ``grammar/lilo.lark``."""
    return resource_dir("grammar") / "lilo.lark"
