"""docs/language.md stays true: its examples parse, and its diagnostics are the goldens' output."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from lilo_dsl.diagnostics import CODES
from lilo_dsl.parser import parse

ROOT = Path(__file__).resolve().parents[2]
DOC = (ROOT / "docs" / "language.md").read_text(encoding="utf-8")
GOLDEN = Path(__file__).parent / "golden"
BLOCK = re.compile(r"(?:<!-- (golden|golden-json): (\w+) -->\n)?```(\w+)\n(.*?)```", re.S)
BLOCKS = BLOCK.findall(DOC)


def test_every_code_is_documented() -> None:
    for code in CODES:
        assert f"\n### {code}\n" in DOC, code


@pytest.mark.parametrize("source", [b[3] for b in BLOCKS if b[2] == "lilo" and not b[0]])
def test_tour_examples_parse(source: str) -> None:
    assert parse(source).diagnostics == []


def test_examples_are_the_goldens() -> None:
    shown = 0
    for i, (marker, case, lang, body) in enumerate(BLOCKS):
        if marker == "golden":
            assert (lang, body) == ("lilo", (GOLDEN / f"{case}.lilo").read_text(encoding="utf-8"))
            output = BLOCKS[i + 1]
            expected = (GOLDEN / f"{case}.txt").read_text(encoding="utf-8").split("--- stderr\n", 1)[1]
            assert (output[2], output[3]) == ("text", expected), case
            shown += 1
        elif marker == "golden-json":
            assert (lang, body) == ("json", (GOLDEN / f"{case}.json").read_text(encoding="utf-8"))
    assert shown >= len(CODES)
