"""Argument types of the runtime commands: a bad value is a usage error (exit 2), never a traceback."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable


def _bounded_int(text: str, low: int, high: int, what: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{what} must be a whole number, not `{text}`") from None
    if not low <= value <= high:
        raise argparse.ArgumentTypeError(f"{what} must be between {low} and {high}, not {value}")
    return value


def bounded_int(low: int, high: int, what: str) -> Callable[[str], int]:
    """An argument type for a whole number from ``low`` to ``high``, named ``what`` in its errors."""

    def parse(text: str) -> int:
        return _bounded_int(text, low, high, what)

    return parse


def seed(text: str) -> int:
    """A seed: 0 ≤ N < 2³² (what numpy, pybullet and torch all accept)."""
    return _bounded_int(text, 0, 2**32 - 1, "a seed")


def port(text: str) -> int:
    """A TCP port, 0 (any free port) to 65535."""
    return _bounded_int(text, 0, 65535, "a port")


def bounded_float(
    what: str, accepts: Callable[[float], bool], bounds: str, unit: str = "a number"
) -> Callable[[str], float]:
    """An argument type for a finite number that ``accepts`` holds for, named ``what`` in its errors:
    ``{what} must be {unit}, not `text``` when it is no number, ``{what} must be {bounds}, not value``
    when it is out of bounds (NaN and infinities are always out)."""

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{what} must be {unit}, not `{text}`") from None
        if not math.isfinite(value) or not accepts(value):
            raise argparse.ArgumentTypeError(f"{what} must be {bounds}, not {value}")
        return value

    return parse


positive_seconds = bounded_float(
    "a duration", lambda v: 0 < v <= 86400, "more than 0 and at most 86400 s", "a number of seconds"
)
"""A duration in seconds, more than 0 and at most a day."""


def connections(text: str) -> int:
    """A number of connections, 1 to 1024."""
    return _bounded_int(text, 1, 1024, "a number of connections")


def megabytes(text: str) -> int:
    """A size in whole megabytes (MiB), 1 to 4096."""
    return _bounded_int(text, 1, 4096, "a size in MB")
