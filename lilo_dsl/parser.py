"""Program text to typed AST: a regex lexer built from grammar/lilo.lark feeding lark's LALR(1) tables.

The lexer reads its token patterns from the grammar file itself, so the grammar stays the one
reference for what is accepted. It also enforces the size, nesting and step limits before any parsing.
Tokens go through lark's LALR(1) action table in a short loop here that builds the AST directly (no
lark trees); a rejected program is replayed through lark's own parser to find the unexpected token, and
:mod:`lilo_dsl.syntax_errors` says what was expected there. The grammar, its tables and the AST builder
live in :mod:`lilo_dsl.lalr`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import lark
from lark.exceptions import UnexpectedToken
from lark.lexer import Token

from . import ast
from .diagnostics import Diagnostic
from .lalr import (
    MAX_BYTES,
    MAX_NESTING,
    MAX_STEPS,
    RESERVED,
    UNITS,
    Grammar,
    SyntaxProblem,
    Tok,
    grammar,
    lark_tokens,
    unescape,
)

__all__ = [
    "MAX_BYTES",
    "MAX_NESTING",
    "MAX_STEPS",
    "RESERVED",
    "UNITS",
    "Comment",
    "ParseResult",
    "grammar",
    "lex",
    "parse",
    "unescape",
]

_OPEN = {"LPAR": "RPAR", "LBRACE": "RBRACE", "LSQB": "RSQB"}
_CLOSERS = frozenset(_OPEN.values())
_ATOM_LEADS = frozenset({"GOAL", "AND", "OR", "NOT", "LPAR"})


@dataclass(frozen=True)
class Comment:
    """A ``#`` comment: its text (with the ``#``), its offset, and whether code precedes it on its line."""

    text: str
    start: int
    trailing: bool


@dataclass
class ParseResult:
    """What parsing produced: a program (None after a syntax or limit error), comments, diagnostics."""

    program: ast.Program | None
    source: ast.SourceMap
    comments: list[Comment] = field(default_factory=list)
    diagnostics: list[Diagnostic] = field(default_factory=list)


def lex(text: str, comments: list[Comment]) -> list[Tok]:
    """Tokens of ``text`` without whitespace and comments; raises :class:`SyntaxProblem` on a bad character
    or past a limit (nesting, steps)."""
    g = grammar()
    kinds, keywords, punct = g.kinds, g.keywords, g.punct
    tokens: list[Tok] = []
    append = tokens.append
    # Brackets and calls cannot pass a limit unless the text has that many of them.
    careful = text.count("(") + text.count("[") + text.count("{") > MAX_NESTING
    depth = steps = 0
    pos = 0
    code_end = -1
    for m in g.master.finditer(text):
        if m.start() != pos:
            break  # a character no token starts with; reported below
        group = m.lastindex or 0
        value = m[group]
        pos = m.end()
        start = pos - len(value)
        kind = kinds[group]
        if kind == "NAME":
            kind = keywords.get(value, "NAME")
        elif kind == "PUNCT":
            kind = punct[value]
            if careful and kind in _OPEN:
                depth += 1
                if depth > MAX_NESTING:
                    raise SyntaxProblem("L002", f"brackets nested more than {MAX_NESTING} deep", start, pos)
                if kind == "LPAR" and _calls(tokens):
                    steps += 1
                    if steps > MAX_STEPS:
                        t = tokens[-1]
                        raise SyntaxProblem(
                            "L002", f"the program has more than {MAX_STEPS:,} steps", t[2], t[3]
                        )
            elif careful and kind in _CLOSERS and depth:
                depth -= 1
        elif kind == "COMMENT":
            trailing = code_end >= 0 and "\n" not in text[code_end:start]
            comments.append(Comment(value.rstrip(), start, trailing))
            continue
        append((kind, value, start, pos))
        code_end = pos
    blank = g.space.match(text, pos)
    rest = blank.end() if blank is not None else pos
    if rest != len(text):
        from .syntax_errors import bad_character

        raise bad_character(text, rest, tokens)
    return tokens


def _calls(tokens: list[Tok]) -> bool:
    """Whether a `(` after ``tokens`` opens a call (a name before it that does not start an atom)."""
    return (
        len(tokens) > 0 and tokens[-1][0] == "NAME" and (len(tokens) < 2 or tokens[-2][0] not in _ATOM_LEADS)
    )


def _drive(g: Grammar, tokens: list[Tok], end: Tok) -> Any:
    """Run lark's LALR(1) table over ``tokens`` and ``end``, calling the rule callbacks; None when the
    table rejects a token (the caller then replays the tokens through lark for the error)."""
    table, end_state = g.table, g.end_state
    stack = [g.start_state]
    values: list[Any] = []
    push_state, push_value = stack.append, values.append
    for tok in (*tokens, end):
        kind = tok[0]
        while True:
            act = table[stack[-1]].get(kind)
            if act.__class__ is int:
                push_state(act)
                push_value(tok)
                break
            if act is None:
                return None
            size, symbol, build = act
            if build is None:  # a ?rule of one symbol: its child is its value, its state the goto's
                state = table[stack[-2]][symbol]
                if state == end_state:
                    return values[-1]
                stack[-1] = state
                continue
            if size:
                children = values[-size:]
                del stack[-size:], values[-size:]
            else:
                children = []
            push_value(build(children))
            state = table[stack[-1]][symbol]
            if state == end_state:
                return values[-1]
            push_state(state)
    return None


def parse(text: str, file: str = "<input>") -> ParseResult:
    """Parse program text; syntax and limit errors come back as diagnostics, never as exceptions.

    Args:
        text: the program source.
        file: the name that diagnostics carry.
    """
    source = ast.SourceMap(text)
    comments: list[Comment] = []
    if len(text) > MAX_BYTES // 4 and len(text.encode("utf-8", "surrogatepass")) > MAX_BYTES:
        diag = Diagnostic.at(file, "L002", "the program is larger than 1 MiB", source.span(0, 0))
        return ParseResult(None, source, comments, [diag])
    tokens: list[Token] = []
    index = 0
    try:
        lexed = lex(text, comments)
        g = grammar()
        program: ast.Program | None = _drive(g, lexed, ("$END", "", len(text), len(text)))
        if program is None:
            # Rejected: replay through lark's own parser, whose UnexpectedToken says what it expected.
            tokens = lark_tokens(lexed)
            feed = g.lark.parse_interactive(None).parser_state.feed_token
            for index, tok in enumerate(tokens):  # noqa: B007 - the index is read after a failure
                feed(tok)
            index = len(tokens)
            feed(Token("$END", "", len(text), end_pos=len(text)), True)
            raise AssertionError("lark accepted a program that the LALR table rejected")
    except UnexpectedToken as e:
        from .syntax_errors import unexpected

        return ParseResult(
            None, source, comments, [_diagnostic(unexpected(e, text, tokens, index), file, source)]
        )
    except SyntaxProblem as p:
        return ParseResult(None, source, comments, [_diagnostic(p, file, source)])
    except lark.exceptions.VisitError as e:
        if isinstance(e.orig_exc, SyntaxProblem):
            return ParseResult(None, source, comments, [_diagnostic(e.orig_exc, file, source)])
        raise
    return ParseResult(program, source, comments, [])


def _diagnostic(p: SyntaxProblem, file: str, source: ast.SourceMap) -> Diagnostic:
    return Diagnostic.at(
        file,
        p.code,
        p.message,
        source.span(p.start, p.end),
        help=p.help,
        expected=p.expected,
        suggestions=p.suggestions,
    )
