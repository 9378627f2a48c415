"""Printing a :class:`~lilo_dsl.planner.gmodel.GrammarModel` as portable Lark or as GBNF.

Portable Lark (what python-lark, llguidance and XGrammar all read): lowercase rules, UPPERCASE
regex terminals, double-quoted literals, ``*``/``+``/``?`` repetition, ``%ignore`` for whitespace and
comments, no priorities, templates, imports or lookaround. GBNF (llama.cpp): ``root``, names with
``-`` instead of ``_``, terminals as character classes, whitespace written out between lexemes
(mandatory only where two word characters would otherwise run together), no left recursion.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from typing import Any

from ..errors import LiloError
from .gmodel import OTHER, WORD, Choice, Edges, Expr, GrammarModel, Lit, Ref, Repeat, Seq


def _lark_expr(e: Expr, top: bool = False) -> str:
    if isinstance(e, Lit):
        return json.dumps(e.text, ensure_ascii=False)
    if isinstance(e, Ref):
        return e.name
    if isinstance(e, Seq):
        text = " ".join(_lark_expr(i) for i in e.items)
        return text if top else f"({text})"
    if isinstance(e, Choice):
        text = " | ".join(_lark_expr(i, top=True) for i in e.items)
        return text if top else f"({text})"
    inner = _lark_expr(e.item)
    if (e.low, e.high) == (0, 1):
        return inner + "?"
    if (e.low, e.high) == (0, None):
        return inner + "*"
    if (e.low, e.high) == (1, None):
        return inner + "+"
    high = e.high if e.high is not None else e.low
    return f"{inner}~{e.low}..{high}"


def to_lark(model: GrammarModel) -> str:
    """The model as a portable Lark grammar (entry rule ``start``) with whitespace written out.

    No ``%ignore``: whitespace and comments are one terminal ``WS`` placed between lexemes, optional
    (``WS?``) where the two sides cannot run together and mandatory (``WS``) where two word characters
    would touch — engines that lex greedily (llguidance) or not at all (XGrammar) would otherwise write
    ``scenekitchen_org``. A comment runs to its newline inside ``WS``, so no engine can end it early,
    and ``start: WS? program WS?`` allows blanks and comments before and after the program.
    """
    writer = _lark_writer(model)
    out = [f"// {line}" for line in model.comment]
    out.append(f"start: WS? {_lark_rule(model.start)} WS?")
    for name, expr in model.rules.items():
        body = writer.expr(expr)
        if body.startswith("(") and _balanced(body[1:-1]):
            body = body[1:-1]
        out.append(f"{_lark_rule(name)}: {body}")
    out.append("")
    for name, term in model.terminals.items():
        if name in model.ignore:
            continue
        if "/" in term.pattern:
            raise LiloError(f"terminal {name} has a `/` in its pattern")
        out.append(f"{name}: /{_regex_source(term.pattern)}/")
    comment = r"|#[^\n]*\n" if "COMMENT" in model.ignore else ""
    out.append(f"WS: /([ \\t\\f\\r\\n]{comment})+/")
    return "\n".join(out) + "\n"


def _lark_rule(name: str) -> str:
    return "program" if name == "start" else name


def _lark_writer(model: GrammarModel) -> _Gbnf:
    """The whitespace-threading writer of :class:`_Gbnf` (below), spelling literals, names and the two
    separators the Lark way."""
    writer = _Gbnf(model)
    writer.literal = lambda text: json.dumps(text, ensure_ascii=False)
    writer.name = _lark_rule
    writer.blank, writer.blank1 = "WS?", "WS"
    return writer


def _regex_source(pattern: str) -> str:
    """A regex with control characters written as escapes, so it fits on one line."""
    return pattern.replace("\n", "\\n").replace("\t", "\\t").replace("\r", "\\r").replace("\f", "\\f")


def _gbnf_name(name: str) -> str:
    # `start` is renamed: converters to Lark (llguidance's) turn `root` into `start`.
    return "program" if name == "start" else name.replace("_", "-")


# Escapes llama.cpp, llguidance and XGrammar all read in a class; `-` and `^` as hex escapes.
_CLASS_ESCAPE = {
    "\\": "\\\\",
    "]": "\\]",
    "[": "\\[",
    "\n": "\\n",
    "\t": "\\t",
    "\r": "\\r",
    "-": "\\x2D",
    "^": "\\x5E",
}


def _class_char(code: int) -> str:
    ch = chr(code)
    if ch in _CLASS_ESCAPE:
        return _CLASS_ESCAPE[ch]
    if ch == "\f":
        return "\\x0C"
    return ch


def _string(text: str) -> str:
    out = []
    for ch in text:
        if ch in '"\\':
            out.append("\\" + ch)
        elif ch == "\n":
            out.append("\\n")
        elif ch == "\t":
            out.append("\\t")
        elif ch == "\r":
            out.append("\\r")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


_CATEGORY = {"CATEGORY_DIGIT": "0-9", "CATEGORY_WORD": "A-Za-z0-9_", "CATEGORY_SPACE": " \\t\\n\\r\\x0C"}


def regex_to_gbnf(pattern: str) -> str:
    """A regex (portable subset) as a GBNF expression, translated from Python's regex parse tree."""
    import re._parser as sre  # type: ignore[import-not-found]

    return _sre_seq(list(sre.parse(pattern)))


def _sre_seq(items: list[Any]) -> str:
    parts = [_sre_item(op, av) for op, av in items]
    return " ".join(parts) if len(parts) == 1 else "(" + " ".join(parts) + ")"


def _sre_item(op: Any, av: Any) -> str:
    name = str(op)
    if name == "LITERAL":
        return _string(chr(av))
    if name == "NOT_LITERAL":
        return f"[^{_class_char(av)}]"
    if name == "ANY":
        return "[^\\n]"
    if name == "IN":
        negate = ""
        body = []
        for iop, iav in av:
            iname = str(iop)
            if iname == "NEGATE":
                negate = "^"
            elif iname == "LITERAL":
                body.append(_class_char(iav))
            elif iname == "RANGE":
                body.append(f"{_class_char(iav[0])}-{_class_char(iav[1])}")
            elif iname == "CATEGORY" and str(iav) in _CATEGORY:
                body.append(_CATEGORY[str(iav)])
            else:
                raise LiloError(f"regex class item {iname} {iav} has no GBNF form")
        return f"[{negate}{''.join(body)}]"
    if name == "SUBPATTERN":
        return _sre_seq(list(av[-1]))
    if name == "BRANCH":
        return "(" + " | ".join(_sre_seq(list(b)) for b in av[1]) + ")"
    if name == "MAX_REPEAT":
        low, high, body = av
        inner = _sre_seq(list(body))
        from re._constants import MAXREPEAT  # type: ignore[import-not-found]

        if (low, high) == (0, 1):
            return inner + "?"
        if (low, high) == (0, MAXREPEAT):
            return inner + "*"
        if (low, high) == (1, MAXREPEAT):
            return inner + "+"
        return f"{inner}{{{low},{'' if high == MAXREPEAT else high}}}"
    raise LiloError(f"regex construct {name} has no GBNF form")


class _Gbnf:
    """Writes rule bodies with whitespace threaded between lexemes (GBNF by default; ``to_lark``
    swaps in Lark's spelling of literals, names and the two separators)."""

    def __init__(self, model: GrammarModel) -> None:
        self.model = model
        self.edges = Edges(model)
        self.literal: Callable[[str], str] = _string
        self.name: Callable[[str], str] = _gbnf_name
        self.blank, self.blank1 = "ws", "ws1"

    def sep(self, before: frozenset[str], after: frozenset[str]) -> str:
        return self.blank1 if WORD in before and WORD in after else self.blank

    def expr(self, e: Expr) -> str:
        if isinstance(e, Lit):
            return self.literal(e.text)
        if isinstance(e, Ref):
            return self.name(e.name)
        if isinstance(e, Choice):
            return "(" + " | ".join(self.expr(i) for i in e.items) + ")"
        if isinstance(e, Repeat):
            return self.seq((e,))
        return self.seq(e.items)

    def seq(self, items: tuple[Expr, ...]) -> str:
        """Items with separators: a nullable item carries its separator inside its own group (before
        it, or after it while everything before is still possibly empty)."""
        ed = self.edges
        parts: list[str] = []
        prefix_empty = True
        prev: frozenset[str] = frozenset()
        for i, item in enumerate(items):
            rest = _first_of_rest(ed, items[i + 1 :])
            inner = item.item if isinstance(item, Repeat) else item
            body = self.expr(inner)
            if isinstance(item, Repeat) and item.high == 1:
                if prefix_empty:
                    parts.append(f"({body} {self.sep(ed.last(inner), rest)})?" if rest else f"{body}?")
                else:
                    parts.append(f"({self.sep(prev, ed.first(inner))} {body})?")
                    prev = prev | ed.last(inner)
                continue
            if isinstance(item, Repeat):
                again = self.sep(ed.last(inner), ed.first(inner))
                if prefix_empty:
                    if item.low == 0:
                        tail = self.sep(ed.last(inner), ed.first(inner) | rest)
                        parts.append(f"({body} {tail})*" if rest else f"({body} ({again} {body})*)?")
                        continue
                    parts.append(f"{body} ({again} {body})*")
                else:
                    lead = self.sep(prev | ed.last(inner), ed.first(inner))
                    if item.low == 0:
                        parts.append(f"({lead} {body})*")
                        prev = prev | ed.last(inner)
                        continue
                    parts.append(f"{self.sep(prev, ed.first(inner))} {body} ({lead} {body})*")
                prev, prefix_empty = ed.last(inner), False
                continue
            if prefix_empty:
                parts.append(body)
            else:
                parts.append(f"{self.sep(prev, ed.first(item))} {body}")
            if ed.nullable(item):
                prev = prev | ed.last(item)
            else:
                prev, prefix_empty = ed.last(item), False
        return parts[0] if len(parts) == 1 else "(" + " ".join(parts) + ")"


def _first_of_rest(ed: Edges, items: tuple[Expr, ...]) -> frozenset[str]:
    out: set[str] = set()
    for item in items:
        out |= ed.first(item)
        if not ed.nullable(item):
            break
    return frozenset(out)


def to_gbnf(model: GrammarModel) -> str:
    """The model as GBNF for llama.cpp (entry rule ``root``)."""
    writer = _Gbnf(model)
    out = [f"# {line}" for line in model.comment]
    out.append(f"root ::= ws {_gbnf_name(model.start)} ws")
    for name, expr in model.rules.items():
        body = writer.expr(expr)
        if body.startswith("(") and _balanced(body[1:-1]):
            body = body[1:-1]
        out.append(f"{_gbnf_name(name)} ::= {body}")
    for name, term in model.terminals.items():
        if name in model.ignore:
            continue
        out.append(f"{_gbnf_name(name)} ::= {regex_to_gbnf(term.pattern)}")
    # Whitespace is written out: `ws` between lexemes, `ws1` where two word characters would touch.
    # A comment must end at a newline here, as the lexer would read it to the end of its line.
    blank = "[ \\t\\n\\r\\x0C]"
    if "COMMENT" in model.ignore:
        out.append(f"ws ::= ({blank} | comment)*")
        out.append(f"ws1 ::= ({blank} | comment) ws")
        out.append('comment ::= "#" [^\\n]* "\\n"')
    else:
        out.append(f"ws ::= {blank}*")
        out.append(f"ws1 ::= {blank} ws")
    return "\n".join(out) + "\n"


def _balanced(text: str) -> bool:
    depth = 0
    in_str = in_cls = False
    esc = False
    for ch in text:
        if esc:
            esc = False
            continue
        if ch == "\\":
            esc = True
        elif in_str:
            in_str = ch != '"'
        elif in_cls:
            in_cls = ch != "]"
        elif ch == '"':
            in_str = True
        elif ch == "[":
            in_cls = True
        elif ch == "(":
            depth += 1
        elif ch == ")":
            depth -= 1
            if depth < 0:
                return False
    return depth == 0


__all__ = ["OTHER", "WORD", "regex_to_gbnf", "to_gbnf", "to_lark"]
