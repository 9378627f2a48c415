"""The one grammar model every export is printed from: rules as EBNF expressions, terminals as regexes.

The generic model is read from ``grammar/lilo.lark`` by walking lark's own parse of the grammar file
(rule trees before lark expands them to BNF), so the exported grammars cannot drift from the parser's.
The specialised model (``specialise.py``) is built directly in the same types.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cache
from typing import Any

from ..errors import LiloError


@dataclass(frozen=True)
class Lit:
    """A literal string (one lexeme)."""

    text: str


@dataclass(frozen=True)
class Ref:
    """A reference to a rule (lowercase name) or a terminal (UPPERCASE name)."""

    name: str


@dataclass(frozen=True)
class Seq:
    """Items in order."""

    items: tuple[Expr, ...]


@dataclass(frozen=True)
class Choice:
    """One of the items."""

    items: tuple[Expr, ...]


@dataclass(frozen=True)
class Repeat:
    """``item`` repeated ``low`` to ``high`` times (``high`` None: unbounded)."""

    item: Expr
    low: int
    high: int | None


Expr = Lit | Ref | Seq | Choice | Repeat


def opt(item: Expr) -> Repeat:
    """``item?``."""
    return Repeat(item, 0, 1)


def star(item: Expr) -> Repeat:
    """``item*``."""
    return Repeat(item, 0, None)


def seq(*items: Expr | str) -> Expr:
    """A sequence; strings become literals and a single item stands for itself."""
    parts = tuple(Lit(i) if isinstance(i, str) else i for i in items)
    return parts[0] if len(parts) == 1 else Seq(parts)


def choice(items: Sequence[Expr]) -> Expr:
    """A choice; a single item stands for itself."""
    return items[0] if len(items) == 1 else Choice(tuple(items))


@dataclass(frozen=True)
class Terminal:
    """A lexeme class: a regex in the intersection of Python ``re`` and Rust ``regex`` syntax."""

    name: str
    pattern: str


@dataclass
class GrammarModel:
    """A whole grammar: the start rule, rules, terminals and the terminals skipped between lexemes."""

    start: str
    rules: dict[str, Expr]
    terminals: dict[str, Terminal]
    ignore: tuple[str, ...] = ()
    comment: list[str] = field(default_factory=list)

    def is_terminal(self, name: str) -> bool:
        """True when ``name`` names a terminal rather than a rule."""
        return name in self.terminals


WORD = "w"
OTHER = "o"


def regex_edges(pattern: str) -> tuple[frozenset[str], frozenset[str]]:
    """Which character classes (word / other) a regex's matches can start and end with."""
    import re._parser as sre  # type: ignore[import-not-found]

    parsed = list(sre.parse(pattern))
    return _edge(parsed, sre), _edge(list(reversed(parsed)), sre, reverse=True)


def _edge(items: list[Any], sre: Any, reverse: bool = False) -> frozenset[str]:
    out: set[str] = set()
    for op, av in items:
        classes, nullable = _first_of(op, av, sre, reverse)
        out |= classes
        if not nullable:
            return frozenset(out)
    return frozenset(out)


def _char_class(code: int) -> str:
    return WORD if re.fullmatch(r"\w", chr(code)) else OTHER


def _first_of(op: Any, av: Any, sre: Any, reverse: bool) -> tuple[set[str], bool]:
    name = str(op)
    if name == "LITERAL":
        return {_char_class(av)}, False
    if name in ("NOT_LITERAL", "ANY"):
        return {WORD, OTHER}, False
    if name == "IN":
        classes: set[str] = set()
        for iop, iav in av:
            iname = str(iop)
            if iname == "LITERAL":
                classes.add(_char_class(iav))
            elif iname == "RANGE":
                classes |= {_char_class(c) for c in range(iav[0], iav[1] + 1)}
            else:  # a category or a negation: be conservative
                return {WORD, OTHER}, False
        return classes, False
    if name == "SUBPATTERN":
        body = list(av[-1])
        got = _edge(list(reversed(body)) if reverse else body, sre, reverse)
        return set(got), _nullable(body)
    if name == "BRANCH":
        classes = set()
        nullable = False
        for branch in av[1]:
            body = list(branch)
            classes |= _edge(list(reversed(body)) if reverse else body, sre, reverse)
            nullable |= _nullable(body)
        return classes, nullable
    if name in ("MAX_REPEAT", "MIN_REPEAT"):
        low, _high, body = av
        body = list(body)
        return set(_edge(list(reversed(body)) if reverse else body, sre, reverse)), low == 0 or _nullable(
            body
        )
    raise LiloError(f"regex construct {name} is outside the portable subset")


def _nullable(items: list[Any]) -> bool:
    for op, av in items:
        name = str(op)
        if name in ("MAX_REPEAT", "MIN_REPEAT"):
            if av[0] > 0 and not _nullable(list(av[2])):
                return False
        elif name == "SUBPATTERN":
            if not _nullable(list(av[-1])):
                return False
        elif name == "BRANCH":
            if not any(_nullable(list(b)) for b in av[1]):
                return False
        else:
            return False
    return True


class Edges:
    """First/last character classes and nullability of every expression of a model (a fixpoint)."""

    def __init__(self, model: GrammarModel) -> None:
        self.model = model
        self.term: dict[str, tuple[frozenset[str], frozenset[str]]] = {
            n: regex_edges(t.pattern) for n, t in model.terminals.items()
        }
        self.rule_first: dict[str, frozenset[str]] = {n: frozenset() for n in model.rules}
        self.rule_last: dict[str, frozenset[str]] = {n: frozenset() for n in model.rules}
        self.rule_null: dict[str, bool] = dict.fromkeys(model.rules, False)
        changed = True
        while changed:
            changed = False
            for n, e in model.rules.items():
                f, la, nu = self.first(e), self.last(e), self.nullable(e)
                if (f, la, nu) != (self.rule_first[n], self.rule_last[n], self.rule_null[n]):
                    self.rule_first[n], self.rule_last[n], self.rule_null[n] = f, la, nu
                    changed = True

    def nullable(self, e: Expr) -> bool:
        """Whether ``e`` can match the empty string."""
        if isinstance(e, Lit):
            return e.text == ""
        if isinstance(e, Ref):
            return False if self.model.is_terminal(e.name) else self.rule_null[e.name]
        if isinstance(e, Seq):
            return all(self.nullable(i) for i in e.items)
        if isinstance(e, Choice):
            return any(self.nullable(i) for i in e.items)
        return e.low == 0 or self.nullable(e.item)

    def first(self, e: Expr) -> frozenset[str]:
        """Classes of the first character of ``e``'s matches."""
        return self._edge(e, 0)

    def last(self, e: Expr) -> frozenset[str]:
        """Classes of the last character of ``e``'s matches."""
        return self._edge(e, 1)

    def _edge(self, e: Expr, side: int) -> frozenset[str]:
        if isinstance(e, Lit):
            return frozenset({_char_class(ord(e.text[-side]))}) if e.text else frozenset()
        if isinstance(e, Ref):
            if self.model.is_terminal(e.name):
                return self.term[e.name][side]
            return (self.rule_first, self.rule_last)[side][e.name]
        if isinstance(e, Seq):
            out: set[str] = set()
            for item in e.items if side == 0 else reversed(e.items):
                out |= self._edge(item, side)
                if not self.nullable(item):
                    break
            return frozenset(out)
        if isinstance(e, Choice):
            return frozenset().union(*(self._edge(i, side) for i in e.items))
        return self._edge(e.item, side)


def _convert(tree: Any, terminals: set[str]) -> Expr:
    """One node of lark's grammar-file tree to an :data:`Expr`."""
    from lark import Token, Tree
    from lark.grammar import NonTerminal
    from lark.grammar import Terminal as LarkTerminal

    if isinstance(tree, NonTerminal | LarkTerminal):
        if isinstance(tree, LarkTerminal):
            terminals.add(tree.name)
        return Ref(tree.name)
    if isinstance(tree, Token):
        raise LiloError(f"unexpected token {tree!r} in grammar/lilo.lark")
    assert isinstance(tree, Tree)
    kind = tree.data
    kids = tree.children
    if kind == "expansions":
        return choice([_convert(k, terminals) for k in kids])
    if kind == "expansion":
        items = tuple(_convert(k, terminals) for k in kids)
        return items[0] if len(items) == 1 else Seq(items)
    if kind == "alias":
        return _convert(kids[0], terminals)
    if kind == "value":
        return _convert(kids[0], terminals)
    if kind == "maybe":
        return opt(_convert(kids[0], terminals))
    if kind == "expr":
        item = _convert(kids[0], terminals)
        op = str(kids[1])
        if op == "*":
            return star(item)
        if op == "+":
            return Repeat(item, 1, None)
        if op == "?":
            return opt(item)
        if op == "~":
            low = int(str(kids[2]))
            high = int(str(kids[3])) if len(kids) > 3 else low
            return Repeat(item, low, high)
    raise LiloError(f"grammar construct `{kind}` in grammar/lilo.lark has no export")


@cache
def generic() -> GrammarModel:
    """The language of LANGUAGE.md §2, read from ``grammar/lilo.lark``."""
    import lark
    from lark.load_grammar import GrammarBuilder

    from ..resources import grammar_path

    text = grammar_path().read_text(encoding="utf-8")
    builder = GrammarBuilder()
    builder.load_grammar(text, "lilo.lark")
    compiled = lark.Lark(text, parser="lalr", lexer="basic")
    patterns = {t.name: t.pattern for t in compiled.terminals}
    rules: dict[str, Expr] = {}
    used: set[str] = set()
    for name, definition in builder._definitions.items():
        if not definition.is_term:
            rules[name] = _convert(definition.tree, used)
    ignore = tuple(builder._ignore_names)
    terminals: dict[str, Terminal] = {}
    for name in sorted(used | set(ignore)):
        pat = patterns[name]
        if pat.type == "str":
            terminals[name] = Terminal(name, re.escape(pat.value))
        else:
            terminals[name] = Terminal(name, pat.value)
    # Literal terminals become literals, so that every export spells keywords and punctuation out.
    literal = {n: p.value for n, p in patterns.items() if p.type == "str"}
    rules = {n: _inline_literals(e, literal) for n, e in rules.items()}
    terminals = {n: t for n, t in terminals.items() if n not in literal}
    return GrammarModel(
        start="start",
        rules=rules,
        terminals=terminals,
        ignore=ignore,
        comment=["The LiLo task language (LANGUAGE.md §2), generic: any names."],
    )


def _inline_literals(e: Expr, literal: dict[str, str]) -> Expr:
    if isinstance(e, Ref):
        return Lit(literal[e.name]) if e.name in literal else e
    if isinstance(e, Seq):
        return Seq(tuple(_inline_literals(i, literal) for i in e.items))
    if isinstance(e, Choice):
        return Choice(tuple(_inline_literals(i, literal) for i in e.items))
    if isinstance(e, Repeat):
        return Repeat(_inline_literals(e.item, literal), e.low, e.high)
    return e
