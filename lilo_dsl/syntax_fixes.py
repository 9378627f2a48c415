"""Machine-applicable fixes for syntax errors, found by trying one-token edits at the error.

At an unexpected token the parser's LALR state is replayed and each candidate edit is tried: insert a
punctuation token the parser accepts (`,` `)` `(` `]` `}` `->`), delete the unexpected token or the
one before it, or replace the unexpected token by an accepted one. A candidate after which the whole
program parses is a fix; it is *safe* when it is the only such candidate. Bad characters get the fixes
of common arrow typos (``=>``, ``→``, ``>``, ``- >``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from lark.exceptions import UnexpectedInput, VisitError
from lark.lexer import Token

from .ast import SourceMap
from .diagnostics import Edit, Suggestion
from .lalr import SyntaxProblem

_INSERTABLE = ("COMMA", "RPAR", "LPAR", "RSQB", "RBRACE", "ARROW")
_PUNCT = frozenset({"COMMA", "RPAR", "LPAR", "RSQB", "RBRACE", "LSQB", "LBRACE", "ARROW", "BAR", "EQUAL"})
_TEXT = {
    "COMMA": ",",
    "RPAR": ")",
    "LPAR": "(",
    "RSQB": "]",
    "RBRACE": "}",
    "ARROW": "->",
    "LSQB": "[",
    "LBRACE": "{",
    "BAR": "|",
    "EQUAL": "=",
}
MAX_PROBE_TOKENS = 20_000


def _edit(source: SourceMap, start: int, end: int, text: str) -> Edit:
    line, column = source.position(start)
    end_line, end_column = source.position(end) if end > start else (line, column)
    return Edit(
        line=line, column=column, end_line=end_line, end_column=end_column, start=start, end=end, text=text
    )


def _span(tok: Token) -> tuple[int, int]:
    """A token's (start, end) offsets (our lexer always sets them)."""
    assert tok.start_pos is not None and tok.end_pos is not None
    return tok.start_pos, tok.end_pos


def _parses(state: Any, rest: Sequence[Token], end: Token) -> bool:
    try:
        for tok in rest:
            state.feed_token(tok)
        state.feed_token(end, True)
    except (UnexpectedInput, VisitError, ValueError, AssertionError):
        return False
    except SyntaxProblem:  # a limit the AST builder enforces: not a fix either
        return False
    return True


def token_fixes(
    text: str, tokens: Sequence[Token], index: int, accepts: set[str], new_state: Callable[[], Any]
) -> tuple[Suggestion, ...]:
    """Fixes for an unexpected ``tokens[index]`` (``index == len(tokens)``: the end of the program).

    Args:
        text: the program text.
        tokens: its tokens, without whitespace and comments.
        index: where the parser stopped.
        accepts: the terminals the parser would have accepted there.
        new_state: a fresh LALR parser state.
    """
    if len(tokens) > MAX_PROBE_TOKENS:
        return ()
    source = SourceMap(text)
    end = Token("$END", "", len(text), end_pos=len(text))
    before_prev = new_state()
    for t in tokens[: max(index - 1, 0)]:
        before_prev.feed_token(t)
    at = before_prev.copy(deepcopy_values=False)
    if index > 0:
        at.feed_token(tokens[index - 1])
    prev = tokens[index - 1] if index > 0 else None
    tok = tokens[index] if index < len(tokens) else None
    here = _span(tok)[0] if tok is not None else len(text)
    rest = list(tokens[index:])
    found: dict[str, Suggestion] = {}

    def attempt(state: Any, stream: list[Token], message: str, edit: Edit) -> None:
        result = text[: edit.start] + edit.text + text[edit.end :]
        if result not in found and _parses(state.copy(deepcopy_values=False), stream, end):
            found[result] = Suggestion(message=message, edits=(edit,))

    for kind in _INSERTABLE:
        if kind not in accepts:
            continue
        lit = _TEXT[kind]
        pos = _span(prev)[1] if (prev is not None and kind != "LPAR") else here
        new = Token(kind, lit, pos, end_pos=pos)
        shown = " ->" if kind == "ARROW" else lit
        attempt(at, [new, *rest], f"insert `{lit}`", _edit(source, pos, pos, shown))
    if tok is not None and tok.type in _PUNCT:
        t0, t1 = _span(tok)
        attempt(at, rest[1:], f"remove `{tok}`", _edit(source, t0, t1, ""))
        for kind in _INSERTABLE:
            if kind in accepts and kind != tok.type:
                lit = _TEXT[kind]
                new = Token(kind, lit, t0, end_pos=t1)
                attempt(
                    at,
                    [new, *rest[1:]],
                    f"replace `{tok}` with `{lit}`",
                    _edit(source, t0, t1, lit),
                )
    if prev is not None and prev.type in _PUNCT:
        p0, p1 = _span(prev)
        attempt(before_prev, rest, f"remove `{prev}`", _edit(source, p0, p1, ""))
    fixes = list(found.values())
    if len(fixes) == 1:
        return (fixes[0].model_copy(update={"safe": True}),)
    return tuple(fixes)


_ARROWS = ("→", "⇒", "⟶", "=>")


def char_fixes(text: str, pos: int, tokens: Sequence[Token]) -> tuple[Suggestion, ...]:
    """Fixes for an unexpected character at ``pos``: the arrow typos, each safe."""
    source = SourceMap(text)
    prev = tokens[-1] if tokens else None
    ch = text[pos]

    def arrow(start: int, end: int) -> tuple[Suggestion, ...]:
        shown = text[start:end]
        return (
            Suggestion(
                message=f"replace `{shown}` with `->`", edits=(_edit(source, start, end, "->"),), safe=True
            ),
        )

    if ch in _ARROWS:
        return arrow(pos, pos + 1)
    if ch == ".":
        after_number = prev is not None and prev.end_pos == pos and prev.type == "NUMBER"
        digit_next = pos + 1 < len(text) and text[pos + 1].isdigit()
        if digit_next and not after_number:  # `.5`: the digit before the point is missing
            edit = _edit(source, pos, pos, "0")
            return (Suggestion(message=f"write `0{text[pos : pos + 2]}`", edits=(edit,), safe=True),)
        if after_number and not digit_next:  # `2.`: the digit after it is missing
            edit = _edit(source, pos + 1, pos + 1, "0")
            return (Suggestion(message=f"write `{prev}.0`", edits=(edit,), safe=True),)
        return ()
    if ch == ">":
        if prev is not None and prev.end_pos == pos and str(prev) == "=":
            return arrow(_span(prev)[0], pos + 1)
        if prev is not None and prev.end_pos == pos and prev.type == "ARROW":
            return (Suggestion(message="remove `>`", edits=(_edit(source, pos, pos + 1, ""),), safe=True),)
        return arrow(pos, pos + 1)
    if ch == "-":
        j = pos + 1
        while j < len(text) and text[j] in " \t":
            j += 1
        if j < len(text) and text[j] == ">":
            return arrow(pos, j + 1)
        return arrow(pos, pos + 1)
    return ()
