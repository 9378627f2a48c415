"""Pulling a program out of an LLM's reply, without dropping or changing any of it silently.

Where the program is: the last fenced ``lilo`` block; else the last fenced block that is JSON or
holds calls (```` ```python ````, untagged …); else the whole reply. A JSON reply is read by
:mod:`~lilo_dsl.planner.jsonreply`. Text that parses as it is is taken as it is; other text is read by
:mod:`~lilo_dsl.planner.lenient`, which reads the separators people write (`;`, line breaks, `=>`, `→`,
numbered lists, "Step N:") as the chain they mean. Every rewrite is a :class:`Change` located in the
reply, and every call of the reply that is not in the program is a ``P001`` warning located there.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from ..ast import SourceMap
from ..diagnostics import Diagnostic
from ..parser import parse
from ..skills import SkillLibrary
from .changes import LEFT_OUT_CODE, READ_CODE, Change
from .jsonreply import left_out_diagnostics, read_json
from .lenient import Unit, find_units, read_chain
from .spans import Built, edit_at

_FENCE = re.compile(r"```[ \t]*([A-Za-z0-9_+-]*)[^\n]*\n(.*?)(?:```|\Z)", re.DOTALL)
FILE = "<reply>"


@dataclass(frozen=True)
class Extraction:
    """The program text found, where it was (offsets into the reply), how it was found, what was
    rewritten on the way (``changes``, in reply coordinates) and what was left out (``P001`` warnings)."""

    text: str
    start: int
    end: int
    how: str
    changes: tuple[Change, ...] = ()
    left_out: tuple[Diagnostic, ...] = ()
    built: Built = field(default_factory=Built)

    def origin(self, offset: int) -> int:
        """The reply offset of an offset into :attr:`text`."""
        return self.built.origin(offset)


def extract(reply: str, library: SkillLibrary | None = None) -> Extraction | None:
    """The program in ``reply``, or None when there is none.

    A fenced block tagged ``lilo`` is returned even when it does not parse, so that its diagnostics
    point at what the model wrote.

    Args:
        reply: the model's whole reply.
        library: when given, only calls of its skills (by name, in any case, or by alias) count as
            left out when they are not part of the program.
    """
    blocks = list(_FENCE.finditer(reply))
    tagged = [m for m in blocks if m.group(1).lower() == "lilo"]
    if tagged:
        m = tagged[-1]
        found = _read(reply, m.start(2), m.end(2), "fenced lilo block", library, code=True)
        if found is None:
            found = _verbatim(reply, m.start(2), m.end(2), "fenced lilo block")
        return _with_left_out(found, reply, [b for b in tagged[:-1]], library)
    for m in reversed(blocks):
        kind = m.group(1).lower() or "untagged"
        found = _read(reply, m.start(2), m.end(2), f"fenced {kind} block", library, code=True)
        if found is not None:
            return _with_left_out(
                found, reply, [b for b in blocks if b is not m and b.start() < m.start()], library
            )
    return _read(reply, 0, len(reply), "the reply", library, code=False)


def _verbatim(reply: str, start: int, end: int, how: str) -> Extraction:
    built = Built()
    built.add(reply[start:end], start, end, True)
    return Extraction(reply[start:end], start, end, how, built=built)


def _parses(text: str) -> bool:
    result = parse(text)
    return result.program is not None and result.program.chain is not None


def _read(
    reply: str, start: int, end: int, how: str, library: SkillLibrary | None, *, code: bool
) -> Extraction | None:
    body = reply[start:end]
    lead = len(body) - len(body.lstrip())
    s, e = start + lead, start + len(body.rstrip())
    if s < e and _parses(reply[s:e]):
        return _verbatim(reply, start, end, how) if code else _verbatim(reply, s, e, how)
    if s < e and reply[s] in "[{":
        found = read_json(reply, s, e)
        if found is not None:
            source = SourceMap(reply)
            change = Change(
                READ_CODE,
                f"read {found.shape} as a program",
                *source.position(s),
                (edit_at(source, s, e, found.built.text),),
                "a JSON reply",
                fix="json",
                reply_start=s,
                reply_end=e,
            )
            left = tuple(left_out_diagnostics(found, reply, FILE))
            return Extraction(found.built.text, s, e, f"{how} ({found.shape})", (change,), left, found.built)
    if not code:
        for m in re.finditer(r"[\[{]", reply, s):
            if m.start() >= e:
                break
            found = read_json(reply, m.start(), _json_end(reply, m.start(), e))
            if found is not None and found.built.pieces:
                return _read(reply, m.start(), _json_end(reply, m.start(), e), how, library, code=True)
    chain = read_chain(reply, s, e, code=code)
    if chain is None:
        return None
    return _from_chain(reply, chain, how, library)


def _json_end(reply: str, start: int, stop: int) -> int:
    """The end of the bracketed value starting at ``start`` (strings skipped), or ``stop``."""
    depth = 0
    i = start
    while i < stop:
        ch = reply[i]
        if ch == '"':
            m = re.compile(r'"(?:[^"\\\n]|\\.)*"').match(reply, i)
            i = m.end() if m else i + 1
            continue
        if ch in "[{":
            depth += 1
        elif ch in "]}":
            depth -= 1
            if depth == 0:
                return i + 1
        i += 1
    return stop


def _from_chain(reply: str, chain: object, how: str, library: SkillLibrary | None) -> Extraction:
    from .lenient import Chain

    assert isinstance(chain, Chain)
    source = SourceMap(reply)
    built = Built()
    changes: list[Change] = []
    rewrites = sorted(chain.rewrites, key=lambda r: r.start)
    pieces: list[tuple[int, int]] = [*chain.headers, (chain.start, chain.end)]
    for i, (ps, pe) in enumerate(pieces):
        if i:
            built.add("\n", ps, ps, False)
        pos = ps
        for r in rewrites:
            if r.start < ps or r.end > pe:
                continue
            built.add(reply[pos : r.start], pos, r.start, True)
            built.add(r.text, r.start, r.end, False)
            pos = r.end
            changes.append(
                Change(
                    READ_CODE,
                    r.message,
                    *source.position(r.start),
                    (edit_at(source, r.start, r.end, r.text),),
                    "what the reply wrote means that",
                    fix=r.fix,
                    reply_start=r.start,
                    reply_end=r.end,
                )
            )
        built.add(reply[pos:pe], pos, pe, True)
    left = [_left_out(source, u) for u in chain.left_out if _is_skill(u.name, library)]
    start = min(p[0] for p in pieces)
    return Extraction(built.text, start, chain.end, how, tuple(changes), tuple(left), built)


def _is_skill(name: str, library: SkillLibrary | None) -> bool:
    if library is None:
        return True
    low = name.lower()
    return any(low == s.lower() or low in (a.lower() for a in d.aliases) for s, d in library.skills.items())


def _left_out(source: SourceMap, unit: Unit) -> Diagnostic:
    text = source.text[unit.start : unit.end]
    shown = text if len(text) <= 60 else text[:57] + "..."
    return Diagnostic.at(
        FILE,
        LEFT_OUT_CODE,
        f"`{shown}` is not part of the program read from the reply",
        source.span(unit.start, unit.end),
        severity="warning",
        help="it is separated from the program by prose; write the whole program in one block",
    )


def _with_left_out(
    found: Extraction, reply: str, others: list[re.Match[str]], library: SkillLibrary | None
) -> Extraction:
    """Calls in earlier fenced blocks that were not taken are left-out warnings too."""
    source = SourceMap(reply)
    extra: list[Diagnostic] = []
    for m in others:
        units, _ = find_units(reply, m.start(2), m.end(2))
        extra.extend(_left_out(source, u) for u in units if _is_skill(u.name, library))
    if not extra:
        return found
    return Extraction(
        found.text,
        found.start,
        found.end,
        found.how,
        found.changes,
        (*extra, *found.left_out),
        found.built,
    )
