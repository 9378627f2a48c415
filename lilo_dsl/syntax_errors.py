"""What a syntax error says: the expected set in the language's own words, hints for common slips,
and the L001 of an unexpected character, token or string escape.

Only a rejected program comes here (the parser imports this module on its error paths), so none of it
costs a program that parses.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from typing import Any

from lark.exceptions import UnexpectedToken
from lark.lexer import Token

from .lalr import ESCAPES, RESERVED, Grammar, SyntaxProblem, Tok, as_tok, grammar, lark_tokens
from .syntax_fixes import char_fixes, token_fixes

_DESCRIBE = {"NAME": "a name", "NUMBER": "a number", "STRING": "a string", "$END": "the end of the program"}


def describe(terminal: str) -> str:
    """A terminal in the language's own words: ``a name``, `` `->` ``, ``the end of the program``."""
    if terminal in _DESCRIBE:
        return _DESCRIBE[terminal]
    lit = grammar().literal.get(terminal)
    return f"`{lit}`" if lit is not None else terminal.lower()


_HEADERS = {"TASK", "SCENE", "SKILLS", "GOAL", "BUDGET"}


_VALUES = {"NUMBER", "STRING", "NAME", "TRUE", "FALSE", "LPAR"}


_ORDER = [
    "NAME",
    "RPAR",
    "COMMA",
    "ARROW",
    "BAR",
    "LSQB",
    "RSQB",
    "RBRACE",
    "EQUAL",
    "LPAR",
    "AND",
    "OR",
    "NOT",
]


def describe_expected(terminals: set[str] | frozenset[str]) -> list[str]:
    """Group what the parser would accept into a short, ordered list of phrases."""
    names = set(terminals)
    phrases: list[str] = []
    if names >= _HEADERS:
        names -= _HEADERS
        phrases.append("a header (`task`, `scene`, `skills`, `goal`, `budget`)")
    if {"NAME", "LBRACE"} <= names:
        names -= {"NAME", "LBRACE"}
        phrases.append("a step (a skill call or `{`)")
    if names >= _VALUES:
        names -= _VALUES
        phrases.append("a value (a number, a string, a name, `true`, `false` or a tuple)")
    rank = {n: i for i, n in enumerate(_ORDER)}
    for t in sorted(names - {"$END"}, key=lambda n: (rank.get(n, len(_ORDER)), n)):
        phrases.append(describe(t))
    if "$END" in names:
        phrases.append(describe("$END"))
    return phrases


def join_or(phrases: Sequence[str]) -> str:
    """``a, b or c``."""
    if len(phrases) <= 1:
        return "".join(phrases)
    return ", ".join(phrases[:-1]) + " or " + phrases[-1]


def _bad_escape(text: str, start: int) -> SyntaxProblem | None:
    """L001 at the first escape the language does not know in the string literal opening at ``start``
    (the grammar's STRING rejects it, so the lexer stops at its quote), or None."""
    i, end = start + 1, len(text)
    while i < end and text[i] not in '"\n':
        if text[i] != "\\":
            i += 1
            continue
        code = text[i + 1 : i + 2]
        if code in ("", "\n"):
            return None  # the string runs to the end of the line: unterminated
        if code in ESCAPES:
            i += 2
        elif code == "u" and re.fullmatch(r"[0-9a-fA-F]{4}", text[i + 2 : i + 6]):
            i += 6
        else:
            shown = f"\\{code}" if code.isprintable() and not code.isspace() else repr(f"\\{code}")
            return SyntaxProblem(
                "L001",
                f"unknown escape `{shown}` in a string",
                i,
                min(i + 2, end),
                'escapes are `\\n`, `\\t`, `\\r`, `\\0`, `\\"`, `\\\\` and `\\uXXXX`;'
                " write `\\\\` for a backslash",
            )
    return None


def _advance(g: Grammar, stack: list[int], kind: str) -> bool:
    """Feed one terminal to the LALR state ``stack`` (changed in place): True when it is shifted (or,
    for ``$END``, the program accepted), False when the table rejects it."""
    table = g.table
    while True:
        act = table[stack[-1]].get(kind)
        if act is None:
            return False
        if act.__class__ is int:
            stack.append(act)
            return True
        size, symbol, build = act
        if build is None:
            del stack[-1]
        elif size:
            del stack[-size:]
        state = table[stack[-1]][symbol]
        if state == g.end_state:
            return True
        stack.append(state)


def accepted_after(tokens: Sequence[Tok]) -> set[str] | None:
    """The terminals that can come after ``tokens``, or None when the table rejects one of them.

    Exact: each terminal of the state's row is tried through the reductions it would trigger, so a
    lookahead that LALR's merged states carry but that fails after reducing (a `}` at the top level)
    is not offered.
    """
    g = grammar()
    stack = [g.start_state]
    for tok in tokens:
        if not _advance(g, stack, tok[0]):
            return None
    # The rows hold the gotos of rule symbols (lower case) beside the terminals.
    return {k for k in g.table[stack[-1]] if k.isupper() and _advance(g, list(stack), k)}


def bad_character(text: str, pos: int, tokens: list[Tok]) -> SyntaxProblem:
    ch = text[pos]
    if ch == '"':
        bad = _bad_escape(text, pos)
        if bad is not None:
            return bad
        eol = text.find("\n", pos)
        return SyntaxProblem(
            "L001", "unterminated string", pos, eol if eol != -1 else len(text), 'close the string with `"`'
        )
    help = None
    prev = tokens[-1] if tokens else None
    if ch == ">" and prev is not None and prev[3] == pos and prev[1] in ("=", "-"):
        help = "steps are joined with `->`"
    elif ch == "-":
        help = "steps are joined with `->`; a negative number is written `-0.5`"
    elif ch in ";&":
        help = "steps are joined with `->`, alternatives with `|`"
    elif ch == ".":
        help = "a number has digits on both sides of its point, as `0.5` or `2.0`"
    shown = ch if ch.isprintable() and not ch.isspace() else repr(ch)
    accepts = accepted_after(tokens)
    phrases = describe_expected(accepts) if accepts else []
    message = f"unexpected character `{shown}`" + (f"; expected {join_or(phrases)}" if phrases else "")
    problem = SyntaxProblem("L001", message, pos, pos + 1, help)
    problem.expected = phrases
    problem.suggestions = char_fixes(text, pos, lark_tokens(tokens[-1:]))
    return problem


def unexpected(e: UnexpectedToken, text: str, tokens: list[Token], index: int) -> SyntaxProblem:
    """The L001 of lark's error at ``tokens[index]`` (lark tokens: the replay's)."""
    tok: Token = e.token
    exact = accepted_after([as_tok(t) for t in tokens[:index]])
    accepts: set[str] = exact if exact is not None else set(e.accepts or e.expected or ())
    phrases = describe_expected(accepts)
    if tok.type == "$END":
        start = end = len(text)
        message = "unexpected end of the program"
    else:
        start, end = tok.start_pos or 0, tok.end_pos or 0
        kind = {"NAME": "name ", "NUMBER": "number ", "STRING": "string "}.get(tok.type, "")
        if str(tok) in RESERVED:
            kind = "keyword "
        message = f"unexpected {kind}`{tok}`"
    if phrases:
        message += f"; expected {join_or(phrases)}"
    problem = SyntaxProblem("L001", message, start, end, _hint(tok, accepts, tokens, index))
    problem.expected = phrases
    problem.suggestions = _token_fixes(text, tokens, index, accepts)
    return problem


def _token_fixes(text: str, tokens: list[Token], index: int, accepts: set[str]) -> tuple[Any, ...]:
    """One-token edits that make the program parse."""
    return token_fixes(
        text, tokens, index, accepts, lambda: grammar().lark.parse_interactive(None).parser_state
    )


def _hint(tok: Token, accepts: set[str], tokens: list[Token], index: int) -> str | None:
    prev = tokens[index - 1] if 0 < index <= len(tokens) else None
    if str(tok) in RESERVED and "NAME" in accepts:
        return f"`{tok}` is a reserved word and cannot name an object, a skill or a parameter"
    if tok.type in ("NAME", "LBRACE") and "ARROW" in accepts:
        return "join steps with `->`, as in `pick(x) -> place(x, basket)`"
    if tok.type == "NAME" and "COMMA" in accepts and prev is not None and prev.type == "NAME":
        return "separate arguments with `,`"
    if tok.type in ("RPAR", "RSQB") and prev is not None and prev.type == "COMMA":
        return "remove the trailing `,`"
    if tok.type == "$END" and prev is not None and prev.type == "ARROW":
        return "a `->` must be followed by another step"
    if tok.type == "$END" and "RPAR" in accepts:
        return "close the call with `)`"
    if tok.type == "$END" and "RBRACE" in accepts:
        return "close the group with `}`"
    if tok.type == "NAME" and "EQUAL" in accepts:
        return "options and budget entries are written `name=value`"
    return None
