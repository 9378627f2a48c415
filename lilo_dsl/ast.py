"""The typed AST of a LiLo program: frozen pydantic models, each node with its source span.

Node equality and hashing ignore spans, so ``parse(fmt(p)) == parse(p)`` compares meaning, not layout.
"""

from __future__ import annotations

from bisect import bisect_right
from collections.abc import Callable
from typing import Annotated, Any, Literal, TypeVar

from pydantic import BaseModel, ConfigDict, Field

M = TypeVar("M", bound=BaseModel)


def builder(model: type[M]) -> Callable[[dict[str, Any]], M]:
    """A quick constructor of ``model`` from a dict of its fields: the model's own pydantic-core
    validator, so the same validation as ``model(**fields)``, without ``BaseModel.__init__`` around it
    (half the cost of building one small node, which matters for the thousands a program makes)."""
    return model.__pydantic_validator__.validate_python


class Span(BaseModel):
    """Where a construct sits in the source: 1-based line and column, end exclusive; 0-based offsets."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    line: int
    column: int
    end_line: int
    end_column: int
    start: int
    end: int


_span = builder(Span)


class SourceMap:
    """Turns character offsets of one source text into 1-based lines and columns."""

    def __init__(self, text: str) -> None:
        self.text = text
        starts = [0]
        find = text.find
        pos = find("\n")
        while pos != -1:
            starts.append(pos + 1)
            pos = find("\n", pos + 1)
        self._starts = starts

    def position(self, offset: int) -> tuple[int, int]:
        """(line, column), both 1-based, of the character at ``offset``."""
        line = bisect_right(self._starts, offset)
        return line, offset - self._starts[line - 1] + 1

    def span(self, start: int, end: int) -> Span:
        """The :class:`Span` of the text between offsets ``start`` and ``end`` (exclusive)."""
        line, column = self.position(start)
        end_line, end_column = self.position(end) if end > start else (line, column + 1)
        return _span(
            {
                "line": line,
                "column": column,
                "end_line": end_line,
                "end_column": end_column,
                "start": start,
                "end": end,
            }
        )

    def of(self, node: Node) -> Span:
        """The :class:`Span` of an AST node."""
        return self.span(node.start, node.end)


class Node(BaseModel):
    """Base of every AST node: frozen and strict. ``start``/``end`` are its source span as character
    offsets (end exclusive); :class:`SourceMap` turns them into lines and columns. Equality and hashing
    ignore the span, so two programs that differ only in layout are equal."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    start: int = Field(default=0, description="Offset of the node's first character in the source.")
    end: int = Field(default=0, description="Offset just past the node's last character.")

    def __eq__(self, other: object) -> bool:
        if type(self) is not type(other):
            return NotImplemented
        return all(getattr(self, n) == getattr(other, n) for n in type(self).model_fields if n not in _SPAN)

    def __hash__(self) -> int:
        return hash(
            (type(self).__name__, *(getattr(self, n) for n in type(self).model_fields if n not in _SPAN))
        )


_SPAN = frozenset({"start", "end"})


class Ident(Node):
    """A name as written: a skill, an object, a predicate, a parameter or a header argument."""

    kind: Literal["ident"] = "ident"
    name: str


class NumberValue(Node):
    """A number, stored in SI units (metres, radians, seconds); ``unit`` is the unit as written."""

    kind: Literal["number"] = "number"
    value: float
    unit: str | None = None
    text: str = Field(description="The number as written, without its unit.")


class StringValue(Node):
    """A double-quoted string, escapes resolved."""

    kind: Literal["string"] = "string"
    value: str


class NameValue(Node):
    """A bare name used as a value, such as ``on_fail=skip``."""

    kind: Literal["name"] = "name"
    name: str


class BoolValue(Node):
    """``true`` or ``false``."""

    kind: Literal["bool"] = "bool"
    value: bool


class TupleValue(Node):
    """A parenthesised list of values, such as ``(0.1, 0.2)``."""

    kind: Literal["tuple"] = "tuple"
    items: tuple[Value, ...]


Value = Annotated[NumberValue | StringValue | NameValue | BoolValue | TupleValue, Field(discriminator="kind")]


class KwArg(Node):
    """``name=value``: a keyword parameter of a call, an option, or a budget entry."""

    kind: Literal["kwarg"] = "kwarg"
    name: Ident
    value: Value


Arg = Annotated[Ident | KwArg, Field(discriminator="kind")]


class Call(Node):
    """A skill call α(o, ρ): one step. ``args`` keeps source order (positional objects and keywords)."""

    kind: Literal["call"] = "call"
    skill: Ident
    args: tuple[Arg, ...] = ()
    options: tuple[KwArg, ...] = ()

    @property
    def objects(self) -> tuple[Ident, ...]:
        """The positional (object) arguments."""
        return tuple(a for a in self.args if isinstance(a, Ident))

    @property
    def keywords(self) -> tuple[KwArg, ...]:
        """The keyword arguments."""
        return tuple(a for a in self.args if isinstance(a, KwArg))


class Group(Node):
    """``{ chain } [options]``: a braced chain that can restart as a whole."""

    kind: Literal["group"] = "group"
    body: Chain
    options: tuple[KwArg, ...] = ()


Unit = Annotated[Call | Group, Field(discriminator="kind")]


class Alternatives(Node):
    """``a | b | …``: fallback alternatives, tried left to right when one is exhausted."""

    kind: Literal["alternatives"] = "alternatives"
    choices: tuple[Unit, ...]


Element = Annotated[Call | Group | Alternatives, Field(discriminator="kind")]


class Chain(Node):
    """``a -> b -> …``: elements executed in order."""

    kind: Literal["chain"] = "chain"
    elements: tuple[Element, ...]


class Atom(Node):
    """A predicate over objects, such as ``on(black_bowl_1, plate_1)``."""

    kind: Literal["atom"] = "atom"
    predicate: Ident
    args: tuple[Ident, ...] = ()


class Not(Node):
    """Negation of a condition."""

    kind: Literal["not"] = "not"
    operand: Cond


class And(Node):
    """Conjunction of two or more conditions (flattened)."""

    kind: Literal["and"] = "and"
    operands: tuple[Cond, ...]


class Or(Node):
    """Disjunction of two or more conditions (flattened)."""

    kind: Literal["or"] = "or"
    operands: tuple[Cond, ...]


Cond = Annotated[Atom | Not | And | Or, Field(discriminator="kind")]


class TaskHeader(Node):
    """``task ID "Title"``."""

    kind: Literal["task"] = "task"
    id: Ident
    title: str | None = None


class SceneHeader(Node):
    """``scene NAME``: the scene manifest to check against and run in."""

    kind: Literal["scene"] = "scene"
    name: Ident


class SkillsHeader(Node):
    """``skills NAME``: the skill library (default ``libero``)."""

    kind: Literal["skills"] = "skills"
    name: Ident


class GoalHeader(Node):
    """``goal COND``: the task-level goal, checked at the end of a run."""

    kind: Literal["goal"] = "goal"
    cond: Cond


class BudgetHeader(Node):
    """``budget(attempts=A, time=T, retries=R)``: caps on a run."""

    kind: Literal["budget"] = "budget"
    entries: tuple[KwArg, ...]


Header = Annotated[
    TaskHeader | SceneHeader | SkillsHeader | GoalHeader | BudgetHeader, Field(discriminator="kind")
]


class Program(Node):
    """A whole program: headers in source order, then an optional chain of steps."""

    kind: Literal["program"] = "program"
    headers: tuple[Header, ...] = ()
    chain: Chain | None = None

    def header(self, kind: str) -> Any:
        """The first header of ``kind`` (``"task"``, ``"scene"``, …), or None."""
        for h in self.headers:
            if h.kind == kind:
                return h
        return None

    def calls(self) -> list[Call]:
        """Every call of the program in source order: the steps 1..N."""
        found: list[Call] = []
        if self.chain is not None:
            _collect_calls(self.chain, found)
        return found


def _collect_calls(node: Chain | Element, out: list[Call]) -> None:
    stack: list[Chain | Element] = [node]
    while stack:
        item = stack.pop()
        if isinstance(item, Call):
            out.append(item)
        elif isinstance(item, Group):
            stack.append(item.body)
        elif isinstance(item, Alternatives):
            stack.extend(reversed(item.choices))
        else:
            stack.extend(reversed(item.elements))


for _model in (TupleValue, Group, Alternatives, Chain, Not, And, Or, GoalHeader, Program):
    _model.model_rebuild()


_new_object = object.__new__
_set_dict = BaseModel.__dict__["__dict__"].__set__
_set_fields_set = BaseModel.__dict__["__pydantic_fields_set__"].__set__
_set_extra = BaseModel.__dict__["__pydantic_extra__"].__set__
_set_private = BaseModel.__dict__["__pydantic_private__"].__set__


def assemble(model: type[M], fields: dict[str, Any]) -> M:
    """A node of ``model`` from values that are already of its field types, without validating them.

    The parser builds every node this way from values it makes itself (tokens' text and offsets, nodes
    it built): the result is the same frozen model that validation gives, at half the cost, which is
    most of the parse of a program. ``fields`` must hold every field, in the model's field order
    (``start``, ``end``, ``kind``, then its own); property tests check that every node the parser
    assembles validates to an equal node with the same field order, and that lark's own parser, whose
    callbacks are the same, builds the same tree.
    """
    node = _new_object(model)
    _set_dict(node, fields)
    _set_fields_set(node, set(fields))
    _set_extra(node, None)
    _set_private(node, None)
    return node
