"""Typing of keyword values, options and budget entries against what they declare (L103)."""

from __future__ import annotations

import math
from difflib import get_close_matches

from . import ast
from .parser import UNITS
from .plan import ParamValue
from .skills import Keyword

DIMENSION_EXAMPLE = {"length": "`12cm`", "angle": "`30deg`", "time": "`2s`"}


def type_value(value: ast.Value, decl: Keyword) -> tuple[ParamValue | None, str | None, str | None]:
    """Check ``value`` against a declared type.

    Returns:
        (typed value, None, None) when it fits, else (None, message, suggested replacement or None).
    """
    t = decl.type
    if isinstance(value, ast.NumberValue) and not math.isfinite(value.value):
        return None, f"`{value.text}` is too large to be a number here", None
    if isinstance(value, ast.NumberValue) and value.unit is not None and value.unit not in UNITS:
        units = " ".join(UNITS)
        return None, f"unknown unit `{value.unit}` (units are {units})", None
    if t in ("length", "angle", "time"):
        if not isinstance(value, ast.NumberValue):
            return None, f"expected a {t} such as {DIMENSION_EXAMPLE[t]}", None
        if value.unit is None:
            return None, f"a {t} needs a unit, such as {DIMENSION_EXAMPLE[t]}", None
        if UNITS[value.unit][0] != t:
            return None, f"`{value.unit}` is a unit of {UNITS[value.unit][0]}, not of {t}", None
        return value.value, None, None
    if t == "int":
        if isinstance(value, ast.NumberValue) and value.unit is None and value.value == int(value.value):
            return int(value.value), None, None
        return None, "expected a whole number such as `3`", None
    if t == "number":
        if isinstance(value, ast.NumberValue) and value.unit is None:
            return value.value, None, None
        return None, "expected a plain number", None
    if t == "bool":
        if isinstance(value, ast.BoolValue):
            return value.value, None, None
        return None, "expected `true` or `false`", None
    if t == "string":
        if isinstance(value, ast.StringValue):
            return value.value, None, None
        return None, 'expected a string such as `"text"`', None
    # choice
    name = value.name if isinstance(value, ast.NameValue) else None
    if name is not None and name in decl.choices:
        return name, None, None
    options = ", ".join(f"`{c}`" for c in decl.choices)
    close = get_close_matches(name, decl.choices, n=1, cutoff=0.6) if name else []
    return None, f"expected one of {options}", close[0] if close else None
