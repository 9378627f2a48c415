"""The flat JSON form of a program for JSON-mode planners, its JSON Schema, and conversion both ways.

No recursion and no ``oneOf``: the chain is a list of ``steps`` in source order (pre-order), each with
an ``id`` (1, 2, … in list order) and the ``parent`` it belongs to (null: the top-level chain). A
``call`` is a skill call; a ``group`` is ``{ … }`` whose children form its chain; ``alternatives`` is
``a | b`` whose children are the choices, in order. The goal is a list of condition nodes the same way
(``atom``, ``not``, ``and``, ``or``; the root has parent null). Values are written as in the
language (``"12cm"``, ``"skip"``, ``"true"``, ``"(0.1, 0.2)"``). Every property is required (null or
``[]`` when absent), ``additionalProperties`` is false, as OpenAI strict mode and Anthropic ask.
"""

from __future__ import annotations

import json
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from .. import ast
from ..errors import LiloError
from ..fmt import format_program, format_value
from ..parser import parse

HeaderKind = Literal["task", "scene", "skills", "goal", "budget"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", json_schema_serialization_defaults_required=True)


class FlatKw(_Strict):
    """``name=value``; the value as written in the language."""

    name: str
    value: str


class FlatStep(_Strict):
    """One node of the chain: a call, a group or a set of alternatives."""

    id: int = Field(description="1, 2, … in list order.")
    parent: int | None = Field(description="The group or alternatives this belongs to; null: the top chain.")
    kind: Literal["call", "group", "alternatives"]
    skill: str | None = Field(description="The skill of a call; null otherwise.")
    objects: list[str] = Field(description="The object arguments of a call, in order.")
    params: list[FlatKw] = Field(description="The keyword arguments of a call.")
    options: list[FlatKw] = Field(description="Options: `[retries=2]` on a call or a group.")


class FlatCond(_Strict):
    """One node of the goal condition."""

    id: int
    parent: int | None
    op: Literal["atom", "not", "and", "or"]
    predicate: str | None = Field(description="The predicate of an atom; null otherwise.")
    args: list[str] = Field(description="The objects of an atom.")


class FlatProgram(_Strict):
    """A whole program in flat form."""

    task: str | None = Field(description="The task id, or null.")
    title: str | None
    scene: str | None
    skills: str | None
    goal: list[FlatCond] = Field(description="The goal's nodes (empty: no goal).")
    budget: list[FlatKw] = Field(description="`budget(...)` entries (empty: no budget).")
    header_order: list[HeaderKind] = Field(description="The order headers are written in (empty: canonical).")
    steps: list[FlatStep]


def planner_schema() -> dict[str, Any]:
    """The JSON Schema of :class:`FlatProgram`: flat, every property required, nullable via type lists."""
    schema = FlatProgram.model_json_schema(mode="serialization")
    _strip(schema)
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["title"] = "LiLo program (flat form for planners)"
    return schema


def _strip(node: Any) -> None:
    """anyOf[T, null] → type [T, null]; drop titles and defaults; every property required."""
    if isinstance(node, dict):
        any_of = node.get("anyOf")
        if isinstance(any_of, list) and len(any_of) == 2 and {"type": "null"} in any_of:
            other = next(a for a in any_of if a != {"type": "null"})
            if set(other) == {"type"}:
                del node["anyOf"]
                node["type"] = [other["type"], "null"]
        node.pop("title", None)
        node.pop("default", None)
        props = node.get("properties")
        if node.get("type") == "object" and isinstance(props, dict):
            node["required"] = list(props)
            node["additionalProperties"] = False
            for v in props.values():
                _strip(v)
        for k, v in node.items():
            if k != "properties":
                _strip(v)
    elif isinstance(node, list):
        for v in node:
            _strip(v)


def to_flat(program: ast.Program) -> FlatProgram:
    """The flat form of a program (argument order is objects first, as `lilo check` requires)."""
    task = program.header("task")
    scene = program.header("scene")
    skills = program.header("skills")
    goal = program.header("goal")
    budget = program.header("budget")
    conds: list[FlatCond] = []
    if goal is not None:
        _conds(goal.cond, None, conds)
    steps: list[FlatStep] = []
    if program.chain is not None:
        for el in program.chain.elements:
            _steps(el, None, steps)
    kinds = [h.kind for h in program.headers]
    canonical = [k for k in ("task", "scene", "skills", "goal", "budget") if k in kinds]
    return FlatProgram(
        task=task.id.name if task else None,
        title=task.title if task else None,
        scene=scene.name.name if scene else None,
        skills=skills.name.name if skills else None,
        goal=conds,
        budget=[_kw(k) for k in budget.entries] if budget else [],
        header_order=[] if kinds == canonical else kinds,
        steps=steps,
    )


def _kw(k: ast.KwArg) -> FlatKw:
    return FlatKw(name=k.name.name, value=format_value(k.value))


def _conds(c: ast.Cond, parent: int | None, out: list[FlatCond]) -> None:
    me = len(out) + 1
    if isinstance(c, ast.Atom):
        out.append(
            FlatCond(
                id=me, parent=parent, op="atom", predicate=c.predicate.name, args=[a.name for a in c.args]
            )
        )
        return
    out.append(FlatCond(id=me, parent=parent, op=c.kind, predicate=None, args=[]))
    for sub in [c.operand] if isinstance(c, ast.Not) else list(c.operands):
        _conds(sub, me, out)


def _steps(el: ast.Element, parent: int | None, out: list[FlatStep]) -> None:
    me = len(out) + 1
    if isinstance(el, ast.Call):
        out.append(
            FlatStep(
                id=me,
                parent=parent,
                kind="call",
                skill=el.skill.name,
                objects=[o.name for o in el.objects],
                params=[_kw(k) for k in el.keywords],
                options=[_kw(k) for k in el.options],
            )
        )
        return
    if isinstance(el, ast.Group):
        out.append(
            FlatStep(
                id=me,
                parent=parent,
                kind="group",
                skill=None,
                objects=[],
                params=[],
                options=[_kw(k) for k in el.options],
            )
        )
        for sub in el.body.elements:
            _steps(sub, me, out)
        return
    out.append(
        FlatStep(id=me, parent=parent, kind="alternatives", skill=None, objects=[], params=[], options=[])
    )
    for choice in el.choices:
        _steps(choice, me, out)


class FlatError(LiloError):
    """The flat JSON is not a program: where (a JSON path) and what."""


def from_json(data: Any) -> ast.Program:
    """A program from flat JSON data (already decoded); raises :class:`FlatError` on bad input."""
    try:
        flat = FlatProgram.model_validate(data)
    except ValidationError as e:
        first = e.errors()[0]
        where = "/".join(str(p) for p in first["loc"]) or "(root)"
        raise FlatError(f"at `{where}`: {first['msg']} ({len(e.errors())} problem(s) in all)") from None
    return parse_text(to_text(flat))


def parse_text(text: str) -> ast.Program:
    """Parse the text made from flat JSON; a syntax error there is a FlatError naming the construct."""
    result = parse(text, "<flat>")
    if result.program is None:
        d = result.diagnostics[0]
        raise FlatError(f"the JSON does not make a program: {d.message} in `{_line(text, d.line)}`")
    return result.program


def _line(text: str, n: int) -> str:
    lines = text.split("\n")
    return lines[n - 1].strip() if 0 < n <= len(lines) else ""


def to_text(flat: FlatProgram) -> str:
    """Program text of a flat program, via the canonical formatter's layout."""
    kids: dict[int | None, list[FlatStep]] = {}
    for i, s in enumerate(flat.steps, 1):
        if s.id != i:
            raise FlatError(f"at `steps/{i - 1}/id`: expected {i}, got {s.id}")
        if s.parent is not None and not (1 <= s.parent < s.id and flat.steps[s.parent - 1].kind != "call"):
            raise FlatError(f"at `steps/{i - 1}/parent`: {s.parent} is not an earlier group or alternatives")
        kids.setdefault(s.parent, []).append(s)

    def kws(items: list[FlatKw]) -> str:
        return ", ".join(f"{k.name}={k.value}" for k in items)

    def node(s: FlatStep) -> str:
        opts = f" [{kws(s.options)}]" if s.options else ""
        if s.kind == "call":
            if not s.skill:
                raise FlatError(f"at `steps/{s.id - 1}/skill`: a call needs a skill")
            args = ", ".join([*s.objects, *(f"{k.name}={k.value}" for k in s.params)])
            return f"{s.skill}({args}){opts}"
        children = kids.get(s.id, [])
        if not children:
            raise FlatError(f"at `steps/{s.id - 1}`: a {s.kind} needs children")
        if s.kind == "group":
            return "{ " + " -> ".join(node(c) for c in children) + " }" + opts
        return " | ".join(node(c) for c in children)

    ckids: dict[int | None, list[FlatCond]] = {}
    for i, c in enumerate(flat.goal, 1):
        if c.id != i or (c.parent is not None and not 1 <= c.parent < c.id):
            raise FlatError(f"at `goal/{i - 1}`: ids must be 1, 2, … and parents earlier nodes")
        ckids.setdefault(c.parent, []).append(c)

    def cond(c: FlatCond) -> str:
        if c.op == "atom":
            return f"{c.predicate}({', '.join(c.args)})"
        parts = [f"({cond(k)})" for k in ckids.get(c.id, [])]
        if not parts:
            raise FlatError(f"at `goal/{c.id - 1}`: `{c.op}` needs operands")
        return "not " + parts[0] if c.op == "not" else f" {c.op} ".join(parts)

    headers: dict[str, str] = {}
    if flat.task is not None:
        headers["task"] = f"task {flat.task}" + (
            f" {json.dumps(flat.title, ensure_ascii=False)}" if flat.title else ""
        )
    if flat.scene is not None:
        headers["scene"] = f"scene {flat.scene}"
    if flat.skills is not None:
        headers["skills"] = f"skills {flat.skills}"
    roots = ckids.get(None, [])
    if len(roots) > 1:
        raise FlatError("at `goal`: more than one node has parent null")
    if roots:
        headers["goal"] = f"goal {cond(roots[0])}"
    if flat.budget:
        headers["budget"] = f"budget({kws(flat.budget)})"
    order = flat.header_order or ["task", "scene", "skills", "goal", "budget"]
    lines = [headers[k] for k in order if k in headers]
    chain = " -> ".join(node(s) for s in kids.get(None, []))
    return "\n".join([*lines, chain]) + "\n"


def to_json_text(text: str) -> tuple[str | None, list[Any]]:
    """Program text to flat JSON text; (None, diagnostics) when it does not parse."""
    result = parse(text)
    if result.program is None:
        return None, result.diagnostics
    return json.dumps(to_flat(result.program).model_dump(mode="json"), indent=2, ensure_ascii=False), []


def from_json_text(text: str) -> str:
    """Flat JSON text to canonical program text; raises :class:`FlatError` on bad input."""
    try:
        data = json.loads(text)
    except json.JSONDecodeError as e:
        raise FlatError(f"not JSON: {e.msg} at line {e.lineno}, column {e.colno}") from None
    return format_program(from_json(data))
