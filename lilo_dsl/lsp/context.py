"""Where a position sits in a program as it is being typed: in a header, a call's arguments, an option
list, a goal atom. Lexical, so it answers for text that does not parse yet (the usual state while typing).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Literal

HEADERS = ("task", "scene", "skills", "goal", "budget")
_TOKEN = re.compile(
    r"""(?P<comment>\#[^\n]*)
      | (?P<string>"(?:\\.|[^"\\\n])*"?)
      | (?P<number>-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?[A-Za-z_]*)
      | (?P<name>[A-Za-z_][A-Za-z0-9_]*)
      | (?P<punct>->|[|{}\[\]()=,])
      | (?P<space>\s+)
      | (?P<other>.)""",
    re.VERBOSE,
)
_WORD = re.compile(r"[A-Za-z0-9_]")

FrameKind = Literal["call", "options", "budget", "atom", "parens", "group"]


@dataclass
class Frame:
    """An open bracket: a call's ``(``, an option list's ``[``, ``budget(``, a goal atom's ``(``, a goal's
    grouping ``(``, or a group's ``{``."""

    kind: FrameKind
    name: str = ""
    """The skill of a call, the predicate of an atom; ``step`` or ``group`` for an option list."""
    arg: int = 0
    """The argument (0-based) the position is in, counting commas."""
    keyword: str | None = None
    """The keyword whose value is being written (after ``name=``), if any."""
    objects: int = 0
    """Positional (object) arguments before the position's argument."""


@dataclass
class Context:
    """What precedes a position: the section of the program, the open brackets, the last token."""

    section: str | None = None
    """``task``, ``scene``, ``skills``, ``goal``, ``budget``, ``chain``, or None before anything."""
    frames: list[Frame] = field(default_factory=list)
    prev: str | None = None
    """The last token before the position (its text), None at the start."""
    header_arg: bool = False
    """The position is where a ``task``, ``scene`` or ``skills`` header's name goes."""
    word_start: int = 0
    """Start offset of the word the position is in (the position itself when not in a word)."""
    in_text: bool = False
    """The position is inside a comment or a string, where nothing is completed."""

    @property
    def frame(self) -> Frame | None:
        """The innermost open bracket."""
        return self.frames[-1] if self.frames else None


def word_bounds(text: str, offset: int) -> tuple[int, int]:
    """The [start, end) offsets of the NAME-like word around ``offset`` (empty where there is none)."""
    start = offset
    while start > 0 and _WORD.match(text[start - 1]):
        start -= 1
    end = offset
    while end < len(text) and _WORD.match(text[end]):
        end += 1
    return start, end


def context_at(text: str, offset: int) -> Context:
    """The context of the position ``offset`` (a partial word before it is not counted as a token)."""
    start, _ = word_bounds(text, offset)
    ctx = Context(word_start=start)
    pending_header: str | None = None
    last_name: str | None = None
    closed: str | None = None  # what the last `)` or `}` closed, for the goal/chain boundary
    for m in _TOKEN.finditer(text, 0, start):
        kind = m.lastgroup
        tok = m.group()
        open_string = kind == "string" and (len(tok) == 1 or not tok.endswith('"') or tok.endswith('\\"'))
        ctx.in_text = m.end() == start and (kind == "comment" or open_string)
        if kind in ("space", "comment"):
            continue
        frame = ctx.frame
        if kind == "name" and not ctx.frames and tok in HEADERS and ctx.section != "chain":
            ctx.section = tok
            pending_header = tok if tok in ("task", "scene", "skills") else None
        elif kind == "name" and pending_header is not None:
            pending_header = None
        elif kind == "name" and not ctx.frames and ctx.section == "goal":
            # After a complete atom, a name that is not `and`/`or` starts the chain.
            if closed is not None and ctx.prev == ")" and tok not in ("and", "or"):
                ctx.section = "chain"
        elif kind == "name" and not ctx.frames and ctx.section != "goal":
            ctx.section = "chain"
        if kind == "punct":
            if tok == "(":
                if ctx.section == "budget" and not ctx.frames and ctx.prev == "budget":
                    ctx.frames.append(Frame("budget"))
                elif (ctx.section == "goal" and frame is None) or (frame and frame.kind == "parens"):
                    is_atom = last_name not in (None, "and", "or", "not") and ctx.prev == last_name
                    ctx.frames.append(Frame("atom", last_name or "") if is_atom else Frame("parens"))
                elif last_name is not None and ctx.prev == last_name:
                    ctx.frames.append(Frame("call", last_name))
                else:
                    ctx.frames.append(Frame("parens"))
            elif tok == "[":
                ctx.frames.append(Frame("options", "group" if ctx.prev == "}" else "step"))
            elif tok == "{":
                ctx.section = "chain"
                ctx.frames.append(Frame("group"))
            elif tok in (")", "]", "}"):
                if ctx.frames:
                    closed = ctx.frames.pop().kind
            elif tok == "," and frame is not None:
                if frame.keyword is None and ctx.prev not in (",", "(", "["):
                    frame.objects += 1
                frame.arg += 1
                frame.keyword = None
            elif tok == "=" and frame is not None and ctx.prev is not None:
                frame.keyword = ctx.prev
            elif tok in ("->", "|"):
                ctx.section = "chain"
        last_name = tok if kind == "name" else None
        ctx.prev = tok
    ctx.header_arg = pending_header is not None
    if ctx.header_arg and ctx.prev not in ("task", "scene", "skills"):
        ctx.header_arg = False
    return ctx
