"""The canonical formatter: one layout for every program, comments kept, ``parse(fmt(p)) == parse(p)``."""

from __future__ import annotations

import json
from dataclasses import dataclass

from . import ast
from .parser import Comment, parse

INDENT = "  "
MAX_INLINE = 88


@dataclass
class _Line:
    depth: int
    text: str
    src: int


def format_value(v: ast.Value) -> str:
    """A value as source text."""
    if isinstance(v, ast.NumberValue):
        return v.text + (v.unit or "")
    if isinstance(v, ast.StringValue):
        return json.dumps(v.value, ensure_ascii=False)
    if isinstance(v, ast.BoolValue):
        return "true" if v.value else "false"
    if isinstance(v, ast.NameValue):
        return v.name
    return "(" + ", ".join(format_value(i) for i in v.items) + ")"


def _kwargs(kws: tuple[ast.KwArg, ...]) -> str:
    return ", ".join(f"{k.name.name}={format_value(k.value)}" for k in kws)


def format_call(c: ast.Call) -> str:
    """A call with its options, on one line."""
    args = ", ".join(
        a.name if isinstance(a, ast.Ident) else f"{a.name.name}={format_value(a.value)}" for a in c.args
    )
    text = f"{c.skill.name}({args})"
    return text + (f" [{_kwargs(c.options)}]" if c.options else "")


def format_cond(c: ast.Cond, parent: str = "or") -> str:
    """A condition with the fewest parentheses that keep its structure."""
    if isinstance(c, ast.Atom):
        return f"{c.predicate.name}({', '.join(a.name for a in c.args)})"
    if isinstance(c, ast.Not):
        inner = format_cond(c.operand, "not")
        return f"not {inner}"
    if isinstance(c, ast.And):
        text = " and ".join(format_cond(o, "and") for o in c.operands)
        return f"({text})" if parent in ("and", "not") else text
    text = " or ".join(format_cond(o, "or") for o in c.operands)
    return text if parent == "or" else f"({text})"


def _inline(el: ast.Element | ast.Chain) -> str:
    if isinstance(el, ast.Call):
        return format_call(el)
    if isinstance(el, ast.Group):
        body = " -> ".join(_inline(e) for e in el.body.elements)
        return "{ " + body + " }" + (f" [{_kwargs(el.options)}]" if el.options else "")
    if isinstance(el, ast.Alternatives):
        return " | ".join(_inline(u) for u in el.choices)
    return " -> ".join(_inline(e) for e in el.elements)


class _Printer:
    def __init__(self, comments: list[Comment]) -> None:
        self.lines: list[_Line] = []
        self.comment_starts = [c.start for c in comments]

    def _needs_lines(self, el: ast.Group | ast.Alternatives) -> bool:
        """Whether a comment sits between the lines ``el`` would be broken into: before the start of
        its last choice, or of its body's last element. A later one ends up after that line's code
        either way, where the one-line form puts it too; counting it would make formatting twice
        differ from formatting once."""
        last = el.body.elements[-1].start if isinstance(el, ast.Group) else el.choices[-1].start
        return any(el.start < s < last for s in self.comment_starts)

    def chain(self, chain: ast.Chain, depth: int) -> None:
        for i, el in enumerate(chain.elements):
            self.element(el, depth, "" if i == 0 else "-> ", depth if i == 0 else depth + 1)

    def element(self, el: ast.Element, depth: int, prefix: str, line_depth: int) -> None:
        text = prefix + _inline(el)
        block = isinstance(el, ast.Group | ast.Alternatives) and (
            len(INDENT * line_depth + text) > MAX_INLINE or self._needs_lines(el)
        )
        if not block:
            self.lines.append(_Line(line_depth, text, el.start))
            return
        if isinstance(el, ast.Group):
            self.lines.append(_Line(line_depth, prefix + "{", el.start))
            self.chain(el.body, line_depth + 1)
            tail = "}" + (f" [{_kwargs(el.options)}]" if el.options else "")
            # The line of `}` starts at the `}` (or inside its options): a comment before it stays
            # with the body's last line, one after it with this line, however often it is formatted.
            self.lines.append(_Line(line_depth, tail, el.options[0].start if el.options else el.end - 1))
            return
        assert isinstance(el, ast.Alternatives)
        for i, choice in enumerate(el.choices):
            self.element(choice, depth, prefix if i == 0 else "| ", line_depth)

    def goal(self, cond: ast.And | ast.Or) -> None:
        """A long goal, one top-level operand a line: ``goal a`` then ``  and b``, as chains break."""
        word = "and" if isinstance(cond, ast.And) else "or"
        for i, operand in enumerate(cond.operands):
            text = format_cond(operand, word)
            self.lines.append(
                _Line(0, f"goal {text}", cond.start) if i == 0 else _Line(1, f"{word} {text}", operand.start)
            )

    def render(self, comments: list[Comment]) -> str:
        lines = self.lines
        leading: dict[int, list[str]] = {}
        trailing: dict[int, list[str]] = {}
        tail: list[str] = []
        for c in comments:
            if c.trailing:
                target = max((i for i, ln in enumerate(lines) if ln.src < c.start), default=None)
                if target is not None and target not in trailing:
                    trailing[target] = [c.text]
                    continue
                if target is not None:  # a line ends in one comment; the next gets a line of its own
                    if target + 1 < len(lines):
                        leading.setdefault(target + 1, []).append(c.text)
                    else:
                        tail.append(c.text)
                    continue
            target = next((i for i, ln in enumerate(lines) if ln.src >= c.start), None)
            if target is None:
                tail.append(c.text)
            else:
                leading.setdefault(target, []).append(c.text)
        out: list[str] = []
        for i, ln in enumerate(lines):
            pad = INDENT * ln.depth
            out.extend(pad + text for text in leading.get(i, []))
            if ln.text == "":
                out.append("")
                continue
            line = pad + ln.text
            for text in trailing.get(i, []):
                line += "  " + text
            out.append(line)
        out.extend(tail)
        while out and out[-1] == "":
            out.pop()
        return "\n".join(out) + "\n" if out else ""


def format_program(program: ast.Program, comments: list[Comment] | None = None) -> str:
    """The canonical text of a program; comments (from :func:`parse`) are kept at their places."""
    comments = comments or []
    p = _Printer(comments)
    for h in program.headers:
        text = _header(h)
        if isinstance(h, ast.GoalHeader) and len(text) > MAX_INLINE and isinstance(h.cond, ast.And | ast.Or):
            p.goal(h.cond)
        else:
            p.lines.append(_Line(0, text, h.start))
    if program.chain is not None:
        if program.headers:
            p.lines.append(_Line(0, "", program.chain.start))
        p.chain(program.chain, 0)
    return p.render(comments)


def _header(h: ast.Header) -> str:
    if isinstance(h, ast.TaskHeader):
        return f"task {h.id.name}" + (
            f" {json.dumps(h.title, ensure_ascii=False)}" if h.title is not None else ""
        )
    if isinstance(h, ast.SceneHeader):
        return f"scene {h.name.name}"
    if isinstance(h, ast.SkillsHeader):
        return f"skills {h.name.name}"
    if isinstance(h, ast.GoalHeader):
        return f"goal {format_cond(h.cond)}"
    return f"budget({_kwargs(h.entries)})"


def format_text(text: str, file: str = "<input>") -> str | None:
    """Format program text; None when it does not parse."""
    result = parse(text, file)
    if result.program is None:
        return None
    return format_program(result.program, result.comments)
