"""Reading a JSON reply as a program: the flat schema (``lilo schema --planner``), and the shapes planners
write without it — a list of calls as strings (``["pick(a)", "place(a, b)"]``), a list of step objects
(``{"skill": "pick", "args": ["a"]}``, ``{"action": …, "objects": …}``, arguments as an object by
parameter name), or such a list under ``steps``, ``plan`` or ``actions``.

Every call keeps the span of the JSON value it was made from, and every key that is not read (a step's
``note``, say) is a left-out warning with its span, so nothing in the reply is dropped silently.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from typing import Any

from ..diagnostics import Diagnostic
from .changes import LEFT_OUT_CODE
from .spans import Built

_WS = re.compile(r"[ \t\n\r]*")
_NUM = re.compile(r"-?(0|[1-9]\d*)(\.\d+)?([eE][-+]?\d+)?")
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_UNIT_NUMBER = re.compile(r"-?\d+(\.\d+)?([eE][-+]?\d+)?[A-Za-z_]*")
_SKILL_KEYS = ("skill", "action", "name", "op", "function", "tool", "call")
_ARG_KEYS = ("objects", "args", "arguments", "parameters", "params", "inputs")
_OPTION_KEYS = ("retries", "on_fail", "timeout")
_QUIET = frozenset(
    {"id", "parent", "kind", "step", "description", "comment", "reason", "thought", "explanation"}
)
_FIRST = ("object", "obj", "item", "entity")
_SECOND = ("target", "destination", "location", "to", "onto", "into")
_LIST_KEYS = ("steps", "plan", "actions", "program", "calls")


class JsonError(ValueError):
    """Not JSON, with the offset where reading stopped."""

    def __init__(self, pos: int) -> None:
        super().__init__(f"not JSON at offset {pos}")
        self.pos = pos


@dataclass
class JNode:
    """A JSON value with its span in the text; objects keep (key, key start, key end, value) in order."""

    value: Any
    start: int
    end: int
    items: list[JNode] = field(default_factory=list)
    members: list[tuple[str, int, int, JNode]] = field(default_factory=list)

    def get(self, *keys: str) -> tuple[str, JNode] | None:
        """The first member named one of ``keys`` (case-insensitive)."""
        for k, _, _, v in self.members:
            if k.lower() in keys:
                return k, v
        return None


def parse_json(text: str, pos: int = 0) -> JNode:
    """The JSON value at ``pos`` with spans; raises :class:`JsonError`."""
    return _Reader(text).value(pos)


class _Reader:
    def __init__(self, text: str) -> None:
        self.text = text

    def skip(self, pos: int) -> int:
        m = _WS.match(self.text, pos)
        return m.end() if m else pos

    def value(self, pos: int) -> JNode:
        t = self.text
        pos = self.skip(pos)
        if pos >= len(t):
            raise JsonError(pos)
        ch = t[pos]
        if ch == "{":
            node = JNode({}, pos, pos)
            pos = self.skip(pos + 1)
            while pos < len(t) and t[pos] != "}":
                if t[pos] != '"':
                    raise JsonError(pos)
                key = self.value(pos)
                pos = self.skip(key.end)
                if pos >= len(t) or t[pos] != ":":
                    raise JsonError(pos)
                val = self.value(pos + 1)
                node.members.append((str(key.value), key.start, key.end, val))
                node.value[str(key.value)] = val.value
                pos = self.skip(val.end)
                if pos < len(t) and t[pos] == ",":
                    pos = self.skip(pos + 1)
            if pos >= len(t):
                raise JsonError(pos)
            node.end = pos + 1
            return node
        if ch == "[":
            node = JNode([], pos, pos)
            pos = self.skip(pos + 1)
            while pos < len(t) and t[pos] != "]":
                item = self.value(pos)
                node.items.append(item)
                node.value.append(item.value)
                pos = self.skip(item.end)
                if pos < len(t) and t[pos] == ",":
                    pos = self.skip(pos + 1)
            if pos >= len(t):
                raise JsonError(pos)
            node.end = pos + 1
            return node
        if ch == '"':
            try:
                value, end = json.JSONDecoder().raw_decode(t, pos)
            except json.JSONDecodeError:
                raise JsonError(pos) from None
            return JNode(value, pos, end)
        for word, value in (("true", True), ("false", False), ("null", None)):
            if t.startswith(word, pos):
                return JNode(value, pos, pos + len(word))
        m = _NUM.match(t, pos)
        if m is None:
            raise JsonError(pos)
        return JNode(json.loads(m.group()), pos, m.end())


def value_text(v: Any) -> str:
    """A JSON value as a lilo value: numbers and names bare, true/false, other strings quoted."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int | float):
        return str(int(v)) if float(v).is_integer() else repr(float(v))
    if isinstance(v, str) and (_NAME.fullmatch(v) or _UNIT_NUMBER.fullmatch(v)):
        return v
    return json.dumps(str(v), ensure_ascii=False)


def _object_name(v: Any) -> str:
    s = str(v).strip()
    return s if _NAME.fullmatch(s) else re.sub(r"[^A-Za-z0-9_]+", "_", s).strip("_") or s


@dataclass
class JsonProgram:
    """The program text made from a JSON reply, its pieces' origins, and the warnings for unread keys."""

    built: Built
    left_out: list[tuple[int, int, str]] = field(default_factory=list)
    shape: str = ""


def read_json(text: str, start: int, end: int) -> JsonProgram | None:
    """The program in the JSON value at ``text[start:end]``, or None when it is not JSON or holds no call."""
    try:
        root = parse_json(text, start)
    except JsonError:
        return None
    if text[root.end : end].strip():
        return None
    out = JsonProgram(Built())
    flat = _strict_flat(root)
    if flat is not None:
        out.built.add(flat, root.start, root.end, False)
        out.shape = "the flat JSON schema"
        return out
    steps: JNode | None = None
    if isinstance(root.value, list):
        steps, out.shape = root, "a JSON list of calls"
    elif isinstance(root.value, dict):
        found = root.get(*_LIST_KEYS)
        if found is None or not isinstance(found[1].value, list | str):
            return None
        steps, out.shape = found[1], "a JSON object of calls"
        _headers(root, found[0], out)
    if steps is None:
        return None
    if isinstance(steps.value, str):
        out.built.add(steps.value, steps.start, steps.end, False)
        return out
    calls = _calls(steps, out)
    if not calls:
        return None
    for i, (call, node) in enumerate(calls):
        if i:
            out.built.add(" -> ", node.start, node.start, False)
        out.built.add(call, node.start, node.end, False)
    out.built.add("\n", steps.end, steps.end, False)
    return out


def _strict_flat(root: JNode) -> str | None:
    """The program of a reply in the flat schema exactly (groups and alternatives too), or None."""
    from pydantic import ValidationError

    from .flat import FlatError, FlatProgram, to_text

    if not isinstance(root.value, dict):
        return None
    try:
        return to_text(FlatProgram.model_validate(root.value))
    except (ValidationError, FlatError):
        return None


def _headers(root: JNode, steps_key: str, out: JsonProgram) -> None:
    lines: list[tuple[str, JNode]] = []
    for key, ks, _ke, node in root.members:
        k = key.lower()
        if key == steps_key:
            continue
        if k in ("scene", "skills", "task") and isinstance(node.value, str) and _NAME.fullmatch(node.value):
            lines.append((f"{k} {node.value}\n", node))
        elif k == "goal" and isinstance(node.value, str) and node.value.strip():
            lines.append((f"goal {node.value.strip()}\n", node))
        elif k == "goal" and isinstance(node.value, list) and node.value:
            goal = _flat_goal(node.value)
            if goal is None:
                out.left_out.append((ks, node.end, f"the `{key}` value is not a goal this reader knows"))
            else:
                lines.append((goal, node))
        elif k == "budget" and isinstance(node.value, dict | list) and node.value:
            entries = _kwargs(node)
            if entries:
                lines.append((f"budget({', '.join(entries)})\n", node))
        elif k in ("title", "header_order") or node.value in (None, [], ""):
            continue
        elif k not in _QUIET:
            out.left_out.append((ks, node.end, f"the key `{key}` is not part of a program"))
    order = {"task": 0, "scene": 1, "skills": 2, "goal": 3, "budget": 4}
    for line, node in sorted(lines, key=lambda x: order.get(x[0].split()[0].split("(")[0], 9)):
        out.built.add(line, node.start, node.end, False)


def _flat_goal(value: list[Any]) -> str | None:
    from pydantic import ValidationError

    from .flat import FlatCond, FlatProgram, to_text

    try:
        conds = [FlatCond.model_validate(c) for c in value]
        flat = FlatProgram(
            task=None, title=None, scene=None, skills=None, goal=conds, budget=[], header_order=[], steps=[]
        )
        return to_text(flat).rstrip("\n") + "\n"
    except (ValidationError, ValueError, KeyError, TypeError):
        return None


def _kwargs(node: JNode) -> list[str]:
    """``name=value`` entries of a JSON object (``{"retries": 2}``) or flat list (``[{"name", "value"}]``)."""
    if isinstance(node.value, dict):
        return [f"{k}={value_text(v)}" for k, v in node.value.items()]
    out = []
    for item in node.value:
        if isinstance(item, dict) and "name" in item and "value" in item:
            out.append(f"{item['name']}={value_text(item['value'])}")
    return out


def _calls(steps: JNode, out: JsonProgram) -> list[tuple[str, JNode]]:
    calls: list[tuple[str, JNode]] = []
    for node in steps.items:
        if isinstance(node.value, str):
            text = node.value.strip()
            if re.match(r"[A-Za-z_][A-Za-z0-9_]*\s*\(", text):
                calls.append((text, node))
            elif _NAME.fullmatch(text):
                calls.append((f"{text}()", node))
            else:
                out.left_out.append((node.start, node.end, f"`{text[:40]}` is not a call"))
        elif isinstance(node.value, dict):
            call = _call(node, out)
            if call is not None:
                calls.append((call, node))
        else:
            out.left_out.append((node.start, node.end, "a step that is neither a call nor an object"))
    return calls


def _call(node: JNode, out: JsonProgram) -> str | None:
    found = node.get(*_SKILL_KEYS)
    if found is None or not isinstance(found[1].value, str):
        out.left_out.append((node.start, node.end, "a step object without a skill name"))
        return None
    skill_key, skill = found
    kind = node.get("kind")
    if kind is not None and kind[1].value not in (None, "call"):
        out.left_out.append((node.start, node.end, "a group or alternatives outside the flat schema"))
        return None
    args: list[str] = []
    first: list[str] = []
    second: list[str] = []
    options: list[str] = []
    used = {skill_key.lower()}
    for key, ks, _ke, val in node.members:
        k = key.lower()
        if k in used:
            continue
        if k in _ARG_KEYS and isinstance(val.value, list):
            for item in val.value:
                if isinstance(item, dict) and "name" in item and "value" in item:
                    args.append(f"{item['name']}={value_text(item['value'])}")
                else:
                    args.append(_object_name(item))
        elif k in _ARG_KEYS and isinstance(val.value, dict):
            args.extend(f"{n}={value_text(v)}" for n, v in val.value.items())
        elif k in ("options",) and isinstance(val.value, list | dict):
            options.extend(_kwargs(val))
        elif k in _OPTION_KEYS and val.value is not None:
            options.append(f"{k}={value_text(val.value)}")
        elif k in _FIRST and isinstance(val.value, str):
            first.append(_object_name(val.value))
        elif k in _SECOND and isinstance(val.value, str):
            second.append(_object_name(val.value))
        elif k in _QUIET or val.value in (None, [], {}):
            continue
        else:
            out.left_out.append((ks, val.end, f"the key `{key}` of a step is not part of the call"))
    positional = [*first, *second, *(a for a in args if "=" not in a)]
    keywords = [a for a in args if "=" in a]
    opts = f" [{', '.join(options)}]" if options else ""
    return f"{str(skill.value).strip()}({', '.join(positional + keywords)}){opts}"


def left_out_diagnostics(found: JsonProgram, reply: str, file: str) -> list[Diagnostic]:
    """The unread keys as ``P001`` warnings located in the reply."""
    from ..ast import SourceMap

    source = SourceMap(reply)
    return [
        Diagnostic.at(file, LEFT_OUT_CODE, message, source.span(s, e), severity="warning")
        for s, e, message in found.left_out
    ]
