"""grammar/lilo.lark loaded: lark's LALR(1) tables, the lexicon derived from the same file, the limits, and
the reduce callbacks that build the AST (shared by the parser, its error messages and the planner).
"""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import cache
from typing import Any

import lark
from lark.lexer import Token

from . import ast
from .diagnostics import Suggestion

MAX_BYTES = 1024 * 1024
MAX_STEPS = 10_000
MAX_NESTING = 64

RESERVED = frozenset({"task", "scene", "skills", "goal", "budget", "and", "or", "not", "true", "false"})
UNITS: dict[str, tuple[str, float]] = {
    "mm": ("length", 1e-3),
    "cm": ("length", 1e-2),
    "m": ("length", 1.0),
    "deg": ("angle", 0.017453292519943295),
    "rad": ("angle", 1.0),
    "ms": ("time", 1e-3),
    "s": ("time", 1.0),
}


_NUMBER_SPLIT = re.compile(r"(-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?)([A-Za-z_]*)")
ESCAPES = {"n": "\n", "t": "\t", "r": "\r", '"': '"', "\\": "\\", "0": "\0"}


class SyntaxProblem(Exception):
    """A syntax or limit error found while lexing or building the AST (code, message, offsets), with
    what the parser expected there and the edits that fix it (filled in on the error path)."""

    def __init__(self, code: str, message: str, start: int, end: int, help: str | None = None) -> None:
        super().__init__(message)
        self.code, self.message, self.start, self.end, self.help = code, message, start, end, help
        self.expected: Sequence[str] = ()
        self.suggestions: tuple[Suggestion, ...] = ()


Tok = tuple[str, str, int, int]
"""A token as the lexer makes it: (terminal, text, start offset, end offset). Plain tuples: a program's
hundreds of tokens cost a fraction of lark ``Token`` objects; those are made only to replay a rejected
program through lark (:func:`lark_tokens`)."""

_assemble = ast.assemble


def _ident(tok: Tok) -> ast.Ident:
    return _assemble(ast.Ident, {"start": tok[2], "end": tok[3], "kind": "ident", "name": tok[1]})


def _first(item: Any) -> int:
    return item[2] if item.__class__ is tuple else item.start  # type: ignore[no-any-return]


def _last(item: Any) -> int:
    return item[3] if item.__class__ is tuple else item.end  # type: ignore[no-any-return]


def unescape(raw: str) -> str:
    """The value of a string literal as written (with its quotes)."""
    body = raw[1:-1]
    if "\\" not in body:
        return body
    out: list[str] = []
    i = 0
    while i < len(body):
        ch = body[i]
        if ch == "\\" and i + 1 < len(body):
            nxt = body[i + 1]
            if nxt == "u" and re.fullmatch(r"[0-9a-fA-F]{4}", body[i + 2 : i + 6]):
                out.append(chr(int(body[i + 2 : i + 6], 16)))
                i += 6
                continue
            out.append(ESCAPES.get(nxt, nxt))
            i += 2
            continue
        out.append(ch)
        i += 1
    return "".join(out)


def _value(item: Any) -> ast.Value:
    if isinstance(item, ast.TupleValue):
        return item
    kind, text, s, e = item
    if kind == "NUMBER":
        m = _NUMBER_SPLIT.fullmatch(text)
        assert m is not None
        number, unit = m.group(1), m.group(2) or None
        scale = UNITS[unit][1] if unit in UNITS else 1.0
        return _assemble(
            ast.NumberValue,
            {
                "start": s,
                "end": e,
                "kind": "number",
                "value": float(number) * scale,
                "unit": unit,
                "text": number,
            },
        )
    if kind == "STRING":
        return _assemble(ast.StringValue, {"start": s, "end": e, "kind": "string", "value": unescape(text)})
    if kind in ("TRUE", "FALSE"):
        return _assemble(ast.BoolValue, {"start": s, "end": e, "kind": "bool", "value": kind == "TRUE"})
    return _assemble(ast.NameValue, {"start": s, "end": e, "kind": "name", "name": text})


def _kwargs(children: Sequence[Any]) -> tuple[ast.KwArg, ...]:
    return tuple(c for c in children if c.__class__ is ast.KwArg)


class _Build:
    """LALR reduce callbacks: a rule's children (tokens and built nodes) to one AST node."""

    def start(self, c: list[Any]) -> ast.Program:
        if not c:
            return _assemble(
                ast.Program, {"start": 0, "end": 0, "kind": "program", "headers": (), "chain": None}
            )
        # Not c[:-1]: lark's interactive parser, copied without its values, can leave an earlier
        # attempt's chain in the header list it grows in place.
        headers = tuple(x for x in c if x.__class__ is not ast.Chain)
        last = c[-1]
        chain = last if last.__class__ is ast.Chain else None
        return _assemble(
            ast.Program,
            {
                "start": _first(c[0]),
                "end": _last(last),
                "kind": "program",
                "headers": headers,
                "chain": chain,
            },
        )

    def task_header(self, c: list[Any]) -> ast.TaskHeader:
        title = unescape(c[2][1]) if len(c) > 2 else None
        return _assemble(
            ast.TaskHeader,
            {"start": c[0][2], "end": c[-1][3], "kind": "task", "id": _ident(c[1]), "title": title},
        )

    def scene_header(self, c: list[Any]) -> ast.SceneHeader:
        return _assemble(
            ast.SceneHeader, {"start": c[0][2], "end": c[1][3], "kind": "scene", "name": _ident(c[1])}
        )

    def skills_header(self, c: list[Any]) -> ast.SkillsHeader:
        return _assemble(
            ast.SkillsHeader, {"start": c[0][2], "end": c[1][3], "kind": "skills", "name": _ident(c[1])}
        )

    def goal_header(self, c: list[Any]) -> ast.GoalHeader:
        return _assemble(ast.GoalHeader, {"start": c[0][2], "end": c[1].end, "kind": "goal", "cond": c[1]})

    def budget_header(self, c: list[Any]) -> ast.BudgetHeader:
        return _assemble(
            ast.BudgetHeader, {"start": c[0][2], "end": c[-1][3], "kind": "budget", "entries": _kwargs(c)}
        )

    def cond(self, c: list[Any]) -> ast.Or:
        return _assemble(
            ast.Or,
            {"start": _first(c[0]), "end": _last(c[-1]), "kind": "or", "operands": _flatten(c, ast.Or)},
        )

    def conj(self, c: list[Any]) -> ast.And:
        return _assemble(
            ast.And,
            {"start": _first(c[0]), "end": _last(c[-1]), "kind": "and", "operands": _flatten(c, ast.And)},
        )

    def paren(self, c: list[Any]) -> ast.Cond:
        return c[1]  # type: ignore[no-any-return]

    def negation(self, c: list[Any]) -> ast.Cond:
        nots = [t for t in c if t.__class__ is tuple and t[0] == "NOT"]
        if len(nots) > MAX_NESTING:
            bad = nots[MAX_NESTING]
            raise SyntaxProblem("L002", f"`not` nested more than {MAX_NESTING} deep", bad[2], bad[3])
        inner: ast.Cond = c[len(nots)] if c[len(nots)].__class__ is not tuple else c[len(nots) + 1]
        end = _last(c[-1])
        for tok in reversed(nots):
            inner = _assemble(ast.Not, {"start": tok[2], "end": end, "kind": "not", "operand": inner})
        return inner

    def atom(self, c: list[Any]) -> ast.Atom:
        first, last = c[0], c[-1]
        args = tuple(_ident(t) for t in c[2:-1] if t[0] == "NAME")
        return _assemble(
            ast.Atom,
            {"start": first[2], "end": last[3], "kind": "atom", "predicate": _ident(first), "args": args},
        )

    def chain(self, c: list[Any]) -> ast.Chain:
        elements = tuple(x for x in c if x.__class__ is not tuple)
        return _assemble(
            ast.Chain, {"start": _first(c[0]), "end": _last(c[-1]), "kind": "chain", "elements": elements}
        )

    def alt(self, c: list[Any]) -> ast.Alternatives:
        units = tuple(x for x in c if x.__class__ is not tuple)
        return _assemble(
            ast.Alternatives,
            {"start": _first(c[0]), "end": _last(c[-1]), "kind": "alternatives", "choices": units},
        )

    def unit(self, c: list[Any]) -> ast.Call | ast.Group:
        base: ast.Call | ast.Group = c[0]
        opts, end = c[1]
        # The same fields in the same order, with the options and the end after them.
        return _assemble(type(base), {**base.__dict__, "end": end, "options": opts})

    def options(self, c: list[Any]) -> tuple[tuple[ast.KwArg, ...], int]:
        return _kwargs(c), c[-1][3]

    def group(self, c: list[Any]) -> ast.Group:
        return _assemble(
            ast.Group, {"start": c[0][2], "end": c[-1][3], "kind": "group", "body": c[1], "options": ()}
        )

    def call(self, c: list[Any]) -> ast.Call:
        first, last = c[0], c[-1]
        args = tuple(
            _ident(x) if x.__class__ is tuple else x
            for x in c[2:-1]
            if x.__class__ is not tuple or x[0] == "NAME"
        )
        return _assemble(
            ast.Call,
            {
                "start": first[2],
                "end": last[3],
                "kind": "call",
                "skill": _ident(first),
                "args": args,
                "options": (),
            },
        )

    def kwarg(self, c: list[Any]) -> ast.KwArg:
        name, value = c[0], c[2]
        return _assemble(
            ast.KwArg,
            {
                "start": name[2],
                "end": _last(value),
                "kind": "kwarg",
                "name": _ident(name),
                "value": _value(value),
            },
        )

    def tuple(self, c: list[Any]) -> ast.TupleValue:
        items = tuple(_value(x) for x in c[1:-1] if x.__class__ is not tuple or x[0] != "COMMA")
        return _assemble(ast.TupleValue, {"start": c[0][2], "end": c[-1][3], "kind": "tuple", "items": items})


class _LarkBuild:
    """The same callbacks for lark's own parser, which hands them lark ``Token`` objects: used to replay
    a rejected program for lark's error, by the planner tools that drive lark's interactive parser, and
    by the test that lark builds the same AST."""

    def __init__(self, build: _Build) -> None:
        for name in dir(_Build):
            if not name.startswith("_"):
                setattr(self, name, _tokens_as_tuples(getattr(build, name)))


def _tokens_as_tuples(method: Callable[[list[Any]], Any]) -> Callable[[list[Any]], Any]:
    def callback(children: list[Any]) -> Any:
        return method([as_tok(c) if isinstance(c, Token) else c for c in children])

    return callback


def as_tok(t: Token) -> Tok:
    return (t.type, str(t), t.start_pos or 0, t.end_pos or 0)


def lark_tokens(tokens: Sequence[Tok]) -> list[Token]:
    """lark ``Token`` objects of our tokens (for lark's parser on the error path)."""
    return [Token(kind, text, start, end_pos=end) for kind, text, start, end in tokens]


def _flatten(c: list[Any], kind: type[ast.And] | type[ast.Or]) -> tuple[ast.Cond, ...]:
    flat: list[ast.Cond] = []
    for t in c:
        if isinstance(t, kind):
            flat.extend(t.operands)
        elif isinstance(t, ast.Node):
            flat.append(t)  # type: ignore[arg-type]
    return tuple(flat)


@dataclass(frozen=True)
class Grammar:
    """The loaded grammar: lark's LALR(1) parser and tables, and the lexer derived from the same file.

    ``master`` matches optional whitespace and then one token; ``kinds[i]`` names what group ``i``
    matched (a terminal, or ``PUNCT`` for every literal). ``table`` is lark's action table in a form
    that is quick to walk: a shift is the next state (an int), a reduce is (symbols popped, the rule's
    symbol, its :func:`_reducer`, or None for a ``?rule`` that passes its one child up); the gotos of
    rule symbols are shifts.
    """

    lark: lark.Lark
    master: re.Pattern[str]
    kinds: tuple[str, ...]
    space: re.Pattern[str]
    keywords: dict[str, str]
    punct: dict[str, str]
    literal: dict[str, str]
    table: dict[int, dict[str, Any]]
    start_state: int
    end_state: int


@cache
def grammar() -> Grammar:
    """Load grammar/lilo.lark once per process (LALR, strict: conflicts and collisions are errors)."""
    from lark.parsers.lalr_analysis import Shift

    from .resources import grammar_path

    parser = lark.Lark(
        grammar_path().read_text(encoding="utf-8"),
        parser="lalr",
        lexer="basic",
        strict=True,
        maybe_placeholders=False,
        transformer=_LarkBuild(_Build()),
        cache=True,
    )
    name_re = re.compile(next(t.pattern.to_regexp() for t in parser.terminals if t.name == "NAME"))
    keywords: dict[str, str] = {}
    punct: dict[str, str] = {}
    literal: dict[str, str] = {}
    groups: list[str] = []
    space = ""
    for term in parser.terminals:
        pat = term.pattern
        if pat.type == "str":
            literal[term.name] = pat.value
            (keywords if name_re.fullmatch(pat.value) else punct)[pat.value] = term.name
        elif term.name == "WS":
            space = pat.to_regexp()
        else:
            groups.append(f"(?P<{term.name}>{pat.to_regexp()})")
    # Longest punctuation first, so "->" is never read as "-".
    groups.append("(?P<PUNCT>" + "|".join(re.escape(p) for p in sorted(punct, key=len, reverse=True)) + ")")
    master = re.compile(f"(?:{space})?(?:" + "|".join(groups) + ")")
    kinds: list[str] = [""] * (master.groups + 1)
    for name, index in master.groupindex.items():
        kinds[index] = name
    lalr = parser.parser.parser.parser  # lark's _Parser: the LALR(1) table and the rule callbacks
    build = _Build()
    # A ?rule of one symbol passes its child up unchanged: it gets no callback (None) at all.
    reducers = {
        rule: _reducer(rule, build)
        for rule in lalr.callbacks
        if isinstance(rule, lark.grammar.Rule) and not (_inlined(rule) and len(rule.expansion) == 1)
    }
    table: dict[int, dict[str, Any]] = {
        state: {
            symbol: arg if action is Shift else (len(arg.expansion), arg.origin.name, reducers.get(arg))
            for symbol, (action, arg) in actions.items()
        }
        for state, actions in lalr.parse_table.states.items()
    }
    return Grammar(
        parser,
        master,
        tuple(kinds),
        re.compile(space),
        keywords,
        punct,
        literal,
        table,
        lalr.parse_table.start_states["start"],
        lalr.parse_table.end_states["start"],
    )


def _inlined(rule: lark.grammar.Rule) -> bool:
    """Whether lark inlines the rule when it has one child (a ``?rule`` alternative without an alias)."""
    return bool(rule.options.expand1 and not rule.alias)


def _reducer(rule: lark.grammar.Rule, build: _Build) -> Callable[[list[Any]], Any]:
    """The reduce callback of one grammar rule, with the semantics of lark's tree builder but no lark
    trees: children from ``_rules`` (lark's helpers for ``*`` and ``+``) are spliced into the parent,
    filtered-out tokens dropped, and a ``?rule`` left with one child is that child."""
    keep = [
        (i, not sym.is_term and sym.name.startswith("_"))
        for i, sym in enumerate(rule.expansion)
        if not (isinstance(sym, lark.grammar.Terminal) and sym.filter_out)
    ]
    name = rule.alias or rule.origin.name
    node: Callable[[list[Any]], Any] | None = None if name.startswith("_") else getattr(build, name, None)
    inline = _inlined(rule)
    if node is None and not name.startswith("_") and not (inline and len(keep) == 1):
        raise TypeError(f"the AST builder has no method for grammar rule `{name}`")
    plain = len(keep) == len(rule.expansion) and not any(splice for _, splice in keep)
    if plain and node is not None and not inline:
        return node
    splices = [i for i, splice in keep if splice]
    if len(keep) == len(rule.expansion) and len(splices) == 1:
        # The shapes of lark's expansion of `x*`, which every spliced rule here has (no token is
        # filtered out): a helper growing its own list (left recursion, so it stays linear), or a
        # rule with one helper among its children. Neither leaves a ?rule with one child.
        k = splices[0]
        if k == 0:

            def grow(children: list[Any]) -> Any:
                flat: list[Any] = children[0]
                flat += children[1:]
                return flat if node is None else node(flat)

            return grow
        if node is not None:
            build_node = node

            def spliced(children: list[Any]) -> Any:
                return build_node([*children[:k], *children[k], *children[k + 1 :]])

            return spliced

    def reduce(children: list[Any]) -> Any:
        if not plain:
            flat: list[Any] = []
            for i, splice in keep:
                if not splice:
                    flat.append(children[i])
                elif flat:
                    flat.extend(children[i])
                else:  # left recursion: grow the helper's list in place, so long repetitions stay linear
                    flat = children[i]
            children = flat
        if inline and len(children) == 1:
            return children[0]
        return children if node is None else node(children)

    return reduce
