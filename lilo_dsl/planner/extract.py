"""Pulling a program out of an LLM's reply: the last fenced ``lilo`` block, else the last fenced block
that parses, else the longest span of the text that parses as a program with at least one step."""

from __future__ import annotations

import re
from dataclasses import dataclass

from ..parser import parse

_FENCE = re.compile(r"```[ \t]*([A-Za-z0-9_+-]*)[^\n]*\n(.*?)```", re.DOTALL)
_START = re.compile(r"(?m)^[ \t]*(?:task|scene|skills|goal|budget)\b|[A-Za-z_][A-Za-z0-9_]*[ \t]*\(|\{")


@dataclass(frozen=True)
class Extraction:
    """The program text found, where it was (offsets into the reply), and how it was found."""

    text: str
    start: int
    end: int
    how: str


def extract(reply: str) -> Extraction | None:
    """The program in ``reply``, or None when nothing in it parses as one.

    A fenced block tagged ``lilo`` is returned even when it does not parse, so that its diagnostics
    point at what the model wrote.
    """
    blocks = list(_FENCE.finditer(reply))
    tagged = [m for m in blocks if m.group(1).lower() == "lilo"]
    if tagged:
        m = tagged[-1]
        return Extraction(m.group(2), m.start(2), m.end(2), "fenced lilo block")
    for m in reversed(blocks):
        if _is_program(m.group(2)):
            return Extraction(m.group(2), m.start(2), m.end(2), "fenced block")
    return _longest_span(reply)


def _is_program(text: str) -> bool:
    result = parse(text)
    return result.program is not None and result.program.chain is not None


def _longest_span(reply: str) -> Extraction | None:
    """The longest parsing span: from each plausible start, the longest prefix ending at a line end
    or a closing bracket that parses."""
    ends = sorted({m.end() for m in re.finditer(r"[)\]}]|\n|$", reply)})
    best: tuple[int, int] | None = None
    covered = -1
    for m in _START.finditer(reply):
        start = m.start() + (len(m.group()) - len(m.group().lstrip(" \t")))
        if start < covered:
            continue
        for end in reversed([e for e in ends if e > start]):
            if best is not None and end - start <= best[1] - best[0]:
                break
            if _is_program(reply[start:end]):
                best = (start, end)
                covered = end
                break
    if best is None:
        return None
    text = reply[best[0] : best[1]].strip()
    return Extraction(text, best[0], best[1], "longest parsing span")
