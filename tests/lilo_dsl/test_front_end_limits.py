"""Limits (LANGUAGE.md §4, L002): a 2 MiB file, nesting 100 deep and 20,000 steps are refused with
one diagnostic at the first construct past the limit, without building the program. How fast that
happens is measured by benchmarks/bench_check.py, not asserted here."""

from __future__ import annotations

import pytest

from lilo_dsl.check import check_text
from lilo_dsl.diagnostics import Diagnostic
from lilo_dsl.parser import MAX_NESTING, MAX_STEPS, parse


def _only(text: str) -> Diagnostic:
    result = check_text(text)
    assert result.program is None and result.plan is None
    (diag,) = result.diagnostics
    assert diag.code == "L002"
    return diag


def test_two_mebibytes_is_refused_at_the_start() -> None:
    diag = _only("pick(a) -> place(a, b)\n" + "# padding\n" * (2 * 1024 * 1024 // 10))
    assert (diag.line, diag.column, diag.message) == (1, 1, "the program is larger than 1 MiB")


def test_size_counts_bytes_not_characters() -> None:
    text = "# " + "é" * (600 * 1024) + "\npick(a)"
    assert len(text) < 1024 * 1024 < len(text.encode())
    assert _only(text).message == "the program is larger than 1 MiB"


@pytest.mark.parametrize(
    ("opening", "closing", "body"),
    [("{ ", " }", "pick(a)"), ("(", ")", "a()"), ("[", "]", "")],
    ids=["groups", "goal parentheses", "brackets"],
)
def test_nesting_100_deep_points_at_the_first_bracket_past_64(opening: str, closing: str, body: str) -> None:
    prefix = "goal " if opening == "(" else ""
    text = prefix + opening * 100 + body + closing * 100
    diag = _only(text)
    assert diag.message == f"brackets nested more than {MAX_NESTING} deep"
    assert diag.column == len(prefix) + MAX_NESTING * len(opening) + 1


def test_tuple_values_nested_too_deep() -> None:
    diag = _only("pick(a, x=" + "(" * 100 + "1" + ")" * 100 + ")")
    assert diag.message.startswith("brackets nested")


def test_negation_100_deep() -> None:
    text = "goal " + "not " * 100 + "lifted(a)"
    diag = _only(text)
    assert diag.message == f"`not` nested more than {MAX_NESTING} deep"
    assert diag.column == len("goal ") + MAX_NESTING * len("not ") + 1


def test_20000_steps_points_at_step_10001() -> None:
    call = "pick(a) -> "
    text = call * 19_999 + "pick(a)"
    diag = _only(text)
    assert diag.message == f"the program has more than {MAX_STEPS:,} steps"
    assert (diag.column, diag.end_column) == (MAX_STEPS * len(call) + 1, MAX_STEPS * len(call) + 5)


def test_limits_themselves_are_allowed() -> None:
    # 63 groups and the brackets of the calls inside them: 64 deep.
    nested = "{ " * (MAX_NESTING - 1) + "pick(a) -> place(a, b)" + " }" * (MAX_NESTING - 1)
    assert parse(nested).program is not None
    many = parse(" -> ".join(["pick(a) -> place(a, b)"] * (MAX_STEPS // 2))).program
    assert many is not None and len(many.calls()) == MAX_STEPS
