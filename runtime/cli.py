"""``lilo run``: registered through the ``lilo.commands`` entry point (the interpreter fills it in)."""

from __future__ import annotations

import argparse
import sys
from typing import Any


def register_run(sub: Any) -> None:
    """Add the ``run`` subcommand."""
    p = sub.add_parser("run", help="run a program in a world")
    p.add_argument("file", metavar="FILE")
    p.add_argument("--world", choices=("sim", "symbolic"), default="sim")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    print("lilo run: the interpreter is not built yet", file=sys.stderr)
    return 2
