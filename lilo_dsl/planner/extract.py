"""Pulling a program out of an LLM's reply: the last fenced ``lilo`` block, else the last fenced block
that parses, else the longest span of the text that parses as a program with at least one step
(found in one pass of the LALR parser from each place a program could start)."""

from __future__ import annotations

import re
from dataclasses import dataclass

from lark.exceptions import UnexpectedInput, VisitError
from lark.lexer import Token

from ..lalr import SyntaxProblem, grammar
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


_LEX = re.compile(
    r"(?P<WS>[ \t\f\r\n]+)|(?P<COMMENT>#[^\n]*)|(?P<STRING>\"(?:[^\"\\\n]|\\[ntr0\"\\]|\\u[0-9a-fA-F]{4})*\")"
    r"|(?P<NUMBER>-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?[A-Za-z_]*)|(?P<NAME>[A-Za-z_][A-Za-z0-9_]*)"
    r"|(?P<PUNCT>->|[(){}\[\],=|])"
)
_ENDERS = frozenset({"RPAR", "RBRACE", "RSQB", "NAME", "STRING", "NUMBER", "TRUE", "FALSE"})


def _longest_prefix(reply: str, start: int) -> int | None:
    """The end of the longest program starting at ``start`` (one pass of the LALR parser), or None."""
    g = grammar()
    state = g.lark.parse_interactive(None).parser_state
    pos, best = start, None
    while pos < len(reply):
        m = _LEX.match(reply, pos)
        if m is None:
            break
        kind = m.lastgroup or ""
        pos = m.end()
        if kind in ("WS", "COMMENT"):
            continue
        value = m.group()
        kind = g.keywords.get(value, "NAME") if kind == "NAME" else g.punct.get(value, kind)
        try:
            state.feed_token(Token(kind, value, m.start(), end_pos=m.end()))
        except (UnexpectedInput, VisitError, SyntaxProblem):
            break
        if kind in _ENDERS:
            try:
                program = state.copy(deepcopy_values=False).feed_token(_END, True)
            except (UnexpectedInput, VisitError, SyntaxProblem):
                continue
            if program is not None and program.chain is not None:
                best = pos
    return best


_END = Token("$END", "", 0, end_pos=0)


def _longest_span(reply: str) -> Extraction | None:
    """The longest span that parses as a program with at least one step."""
    best: tuple[int, int] | None = None
    for m in _START.finditer(reply):
        start = m.start() + (len(m.group()) - len(m.group().lstrip(" \t")))
        if best is not None and start < best[1]:
            continue
        end = _longest_prefix(reply, start)
        if end is not None and (best is None or end - start > best[1] - best[0]):
            best = (start, end)
    if best is None:
        return None
    return Extraction(reply[best[0] : best[1]], best[0], best[1], "longest parsing span")
