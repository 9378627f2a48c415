"""Reading a chain out of text that is not quite a program: the calls a reply wrote, and what it wrote
between them.

The reply is cut into *units* (a call ``name(...)`` with its options ``[...]``) and the *gaps* between
them. A gap that holds only what people write between steps — `->`, `;`, `=>`, `→`, a comma, a line
break, `then`, a numbered-list label (`2.`, `Step 2:`, `-`), braces and `|` — links two units into one
*segment*; anything else (a sentence) ends the segment. The segment with the most calls is the program;
every call of the others is reported as left out. Each gap that is not already a lilo joiner is
rewritten to one (`->`, or `|` when it holds one), and each rewrite is a :class:`Rewrite` with its span.
Header lines (``scene``, ``goal`` …, also written ``Goal:``) just before the segment are kept.
Inside a call, a quoted object argument (``"bowl_1"``, ``'bowl_1'``) loses its quotes and a
single-quoted value becomes double-quoted, which the parser reads.
"""

from __future__ import annotations

import itertools
import re
from dataclasses import dataclass, field

from ..parser import RESERVED

_TOKEN = re.compile(
    r"(?P<NL>\r?\n)|(?P<WS>[ \t\f\r]+)|(?P<COMMENT>\#[^\n]*|//[^\n]*)"
    r'|(?P<DQ>"(?:[^"\\\n]|\\.)*")'
    r"|(?P<ARROW>-{1,2}>|=+>|[→⇒⟶⇨➔➜➝⟹]|—>)"
    r"|(?P<NUMBER>-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?[A-Za-z_]*)|(?P<NAME>[A-Za-z_][A-Za-z0-9_]*)"
    r"|(?P<PUNCT>[(){}\[\],=|;:.`*])|(?P<OTHER>.)",
    re.DOTALL,
)
_SQ = re.compile(r"'(?:[^'\\\n]|\\.)*'")
_MARKER = re.compile(
    r"[ \t]*(?:(?:step|Step|STEP)[ \t]*\d+[ \t]*[:.)\-]?|\d{1,3}[ \t]*[.):]|\(\d{1,3}\)|[-*•+]"
    r"|[a-z][.)](?=[ \t])|\*\*|`)[ \t]*"
)
_JOIN_WORDS = frozenset({"then", "and", "next", "finally", "afterwards", "after", "that", "first", "lastly"})
_HEADER = re.compile(r"[ \t]*(?P<word>task|scene|skills|goal|budget)\b[ \t]*:?", re.IGNORECASE)
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
HEADERS = ("task", "scene", "skills", "goal", "budget")


@dataclass(frozen=True)
class Tok:
    """One lexeme of the reply: kind, text and offsets."""

    kind: str
    text: str
    start: int
    end: int


@dataclass(frozen=True)
class Rewrite:
    """One change to the reply's text: replace ``start``..``end`` with ``text``; ``fix`` names the rule."""

    start: int
    end: int
    text: str
    fix: str
    message: str


@dataclass(frozen=True)
class Unit:
    """A call (with its options) in the reply; ``closed`` is False when its `(` is never closed."""

    name: str
    start: int
    end: int
    closed: bool


@dataclass
class Chain:
    """The chain read from a stretch of the reply: its span, units, rewrites and the calls left out."""

    start: int
    end: int
    units: list[Unit]
    rewrites: list[Rewrite] = field(default_factory=list)
    left_out: list[Unit] = field(default_factory=list)
    headers: list[tuple[int, int]] = field(default_factory=list)


def tokens(text: str, start: int = 0, end: int | None = None) -> list[Tok]:
    """The lexemes of ``text[start:end]``."""
    stop = len(text) if end is None else end
    out = []
    for m in _TOKEN.finditer(text, start, stop):
        kind = m.lastgroup or "OTHER"
        out.append(Tok(kind, m.group(), m.start(), m.end()))
    return out


def _line_start(text: str, pos: int) -> int:
    return text.rfind("\n", 0, pos) + 1


def _line_end(text: str, pos: int) -> int:
    end = text.find("\n", pos)
    return len(text) if end == -1 else end


def _header_line(text: str, pos: int) -> re.Match[str] | None:
    """The header word at the start of the line holding ``pos`` (after list labels), or None."""
    ls = _line_start(text, pos)
    m = _MARKER.match(text, ls)
    while m is not None and m.end() > m.start():
        ls = m.end()
        m = _MARKER.match(text, ls)
    h = _HEADER.match(text, ls)
    if h is None:
        return None
    after = text[h.end("word") : h.end("word") + 1]
    if after not in (" ", "\t", ":", "("):
        return None
    return h


def _goal_lines(text: str, pos: int) -> int:
    """The end of a goal header starting on the line of ``pos``: its line and the continuation lines
    (starting with `and`, `or`, `not` or `(`)."""
    end = _line_end(text, pos)
    while end < len(text):
        nxt = text[end + 1 : _line_end(text, end + 1)].lstrip(" \t").lower()
        if not re.match(r"(and|or|not)\b|\(", nxt):
            break
        end = _line_end(text, end + 1)
    return end


def find_units(text: str, start: int = 0, end: int | None = None) -> tuple[list[Unit], list[tuple[int, int]]]:
    """The calls of ``text[start:end]`` in order, and the header lines (spans), whose atoms are not calls."""
    stop = len(text) if end is None else end
    headers: list[tuple[int, int]] = []
    pos = start
    while pos < stop:
        line_end = min(_line_end(text, pos), stop)
        h = _header_line(text, pos) if text[pos:line_end].strip() else None
        if h is not None and _header_shape(text, h):
            hend = min(_goal_lines(text, pos), stop) if h.group("word").lower() == "goal" else line_end
            headers.append((pos, hend))
            line_end = hend
        pos = line_end + 1
    units: list[Unit] = []
    pos = start
    for m in re.finditer(r"[A-Za-z_][A-Za-z0-9_]*[ \t]*\(", text[:stop]):
        if m.start() < max(pos, start) or (m.start() > 0 and re.match(r"[A-Za-z0-9_]", text[m.start() - 1])):
            continue
        inside = next((e for s, e in headers if s <= m.start() < e), None)
        if inside is not None:
            pos = inside
            continue
        name = _NAME.match(text, m.start())
        assert name is not None
        if name.group() in RESERVED:
            continue
        close, closed = _close(text, m.end() - 1, stop)
        close = _options(text, close, stop)
        units.append(Unit(name.group(), m.start(), close, closed))
        pos = close
    return units, headers


def _header_shape(text: str, h: re.Match[str]) -> bool:
    """A header line has the shape of one: `scene NAME`, `goal COND`, `budget(...)`."""
    word = h.group("word").lower()
    rest = text[h.end() : _line_end(text, h.end())].strip()
    if word == "budget":
        return rest.startswith("(") or text[h.end() - 1 : h.end()] == "("
    if word == "goal":
        return bool(re.match(r"(not\b|\(|[A-Za-z_][A-Za-z0-9_]*[ \t]*\()", rest))
    if word == "task":
        return bool(re.fullmatch(r'[A-Za-z_][A-Za-z0-9_]*([ \t]+".*")?', rest))
    return bool(re.fullmatch(r"`?[A-Za-z_][A-Za-z0-9_]*`?\.?", rest))


def _close(text: str, lpar: int, stop: int) -> tuple[int, bool]:
    """The end of the call whose `(` is at ``lpar``: just past its `)`, or (end of line, False)."""
    depth = 0
    i = lpar
    while i < stop:
        ch = text[i]
        if ch in "\"'":
            m = re.compile(r'"(?:[^"\\\n]|\\.)*"' if ch == '"' else _SQ.pattern).match(text, i)
            if m is not None:
                i = m.end()
                continue
        if ch == "(":
            depth += 1
        elif ch == ")":
            depth -= 1
            if depth == 0:
                return i + 1, True
        elif ch == "\n":
            rest = text[i + 1 : _line_end(text, i + 1)]
            label = _MARKER.match(rest)
            body = rest[label.end() :] if label else rest
            if (
                not rest.strip()
                or re.match(r"[ \t]*[A-Za-z_][A-Za-z0-9_]*[ \t]*\(", body)
                or (label and label.end() > 0)
            ):
                return i, False
        i += 1
    return stop, False


def _options(text: str, end: int, stop: int) -> int:
    """Past ``[ … ]`` options right after a call or group end (same line), else ``end``."""
    m = re.compile(r"[ \t]*\[[^\[\]\n]*\]").match(text, end, stop)
    return m.end() if m else end


@dataclass
class _Gap:
    ok: bool
    text: str | None  # the joiner text to write, None when the gap is already a lilo joiner
    message: str


def _gap(text: str, a: Unit, b: Unit, code: bool) -> _Gap:
    """Whether the text between units ``a`` and ``b`` joins them, and what to write there."""
    gap = text[a.end : b.start]
    if "\n" not in gap:
        return _inline_gap(gap, text, a.end)
    first = gap[: gap.index("\n")]
    last = gap[gap.rindex("\n") + 1 :]
    middle = gap[gap.index("\n") : gap.rindex("\n") + 1]
    head = _inline_gap(first, text, a.end)
    lead = _MARKER.match(last)
    marked = lead is not None and lead.end() > 0 and bool(last[: lead.end()].strip())
    tail = _inline_gap(last, text, b.start - len(last))
    if not tail.ok and not (marked or code):
        return _Gap(False, None, "")
    if not (head.ok or code or marked):
        return _Gap(False, None, "")
    structural = [t for t in tokens(gap) if t.kind not in ("WS", "NL", "COMMENT")]
    if middle.strip() and not (code or marked or _only_comments(middle)):
        return _Gap(False, None, "")
    joins = _joiners(gap if (head.ok and tail.ok) else "")
    if not structural or (head.ok and tail.ok and _is_lilo(gap)):
        if _is_lilo(gap):
            return _Gap(True, None, "")
        return _Gap(True, "\n  " + joins + " ", "read the line break between the calls as `->`")
    what = "the numbered list" if marked else "the lines"
    return _Gap(True, "\n  " + joins + " ", f"read {what} as a chain joined by `->`")


def _only_comments(middle: str) -> bool:
    return all(not ln.strip() or ln.lstrip().startswith(("#", "//")) for ln in middle.split("\n"))


def _inline_gap(gap: str, text: str, offset: int) -> _Gap:
    bare = re.sub(r"\}([ \t]*\[[^\[\]\n]*\])", "}", gap)
    toks = [t for t in tokens(bare) if t.kind not in ("WS", "COMMENT")]
    for t in toks:
        if t.kind == "ARROW" or t.text in (";", ",", "|", "{", "}", ".", ":", "`", "*"):
            continue
        if t.kind == "NAME" and t.text.lower() in _JOIN_WORDS:
            continue
        if t.kind == "PUNCT" and t.text in "[]":
            continue
        return _Gap(False, None, "")
    if _is_lilo(gap):
        return _Gap(True, None, "")
    shown = " ".join(t.text for t in toks) or "a space"
    return _Gap(True, " " + _joiners(gap) + " ", f"read `{shown}` between the calls as `{_joiners(gap)}`")


def _is_lilo(gap: str) -> bool:
    """True when ``gap`` is already a joiner the parser reads: `->` or `|` with braces, options and
    comments around it."""
    core = re.sub(r"#[^\n]*", "", gap)
    core = re.sub(r"\[[^\[\]\n]*\]", "[]", core)
    return re.fullmatch(r"\s*(\}\s*(\[\]\s*)?)*(->|\|)\s*(\{\s*)*", core) is not None


def _joiners(gap: str) -> str:
    """The joiner to write for ``gap``: its closing braces (with their options), `|` or `->`, its `{`s."""
    core = re.sub(r"#[^\n]*|//[^\n]*", "", gap)
    closes = "".join(m.group() for m in re.finditer(r"\}(?:[ \t]*\[[^\[\]\n]*\])?", core))
    opens = "{ " * core.count("{")
    joiner = "|" if "|" in core else "->"
    return (
        (closes.replace("}", "} ").strip() + " " if closes else "")
        + joiner
        + (" " + opens.strip() if opens else "")
    )


def read_chain(text: str, start: int = 0, end: int | None = None, *, code: bool = False) -> Chain | None:
    """The chain in ``text[start:end]``, or None when there is no call in it.

    Args:
        text: the reply.
        start: where to start looking.
        end: where to stop.
        code: the stretch is a code block, so lines between calls that are not prose are not sentences.
    """
    stop = len(text) if end is None else end
    units, headers = find_units(text, start, stop)
    if not units:
        return None
    segments: list[list[Unit]] = [[units[0]]]
    joins: list[list[_Gap]] = [[]]
    for a, b in itertools.pairwise(units):
        g = _gap(text, a, b, code) if a.closed else _Gap(False, None, "")
        if g.ok and not any(s <= a.end and b.start <= e and s >= a.end for s, e in headers):
            segments[-1].append(b)
            joins[-1].append(g)
        else:
            segments.append([b])
            joins.append([])
    best = max(range(len(segments)), key=lambda i: (len(segments[i]), i))
    seg, gaps = segments[best], joins[best]
    chain = Chain(seg[0].start, seg[-1].end, seg)
    chain.left_out = [u for i, s in enumerate(segments) if i != best for u in s]
    for a, b, g in zip(seg[:-1], seg[1:], gaps, strict=True):
        if g.text is not None:
            chain.rewrites.append(Rewrite(a.end, b.start, g.text, "separator", g.message))
    _braces(text, chain)
    for u in seg:
        chain.rewrites.extend(_quotes(text, u))
    before = [h for h in headers if h[1] <= seg[0].start]
    previous_end = max((u.end for u in units if u.end <= seg[0].start), default=start)
    kept = [h for h in before if h[0] >= previous_end]
    chain.headers = kept
    for s, e in kept:
        chain.rewrites.extend(_header_rewrites(text, s, e))
    return chain


def _braces(text: str, chain: Chain) -> None:
    """Take in the `{` before the first call and the `}` (with options) after the last one that the
    chain's groups need."""
    body = re.sub(r'"(?:[^"\\\n]|\\.)*"', "", text[chain.start : chain.end])
    opens, closes = body.count("{"), body.count("}")
    while closes > opens:
        m = re.search(r"\{[ \t\n]*$", text[: chain.start])
        if m is None:
            break
        chain.start, opens = m.start(), opens + 1
    close = re.compile(r"[ \t\n]*\}(?:[ \t]*\[[^\[\]\n]*\])?")
    while opens > closes:
        m = close.match(text, chain.end)
        if m is None:
            break
        chain.end, closes = m.end(), closes + 1


def _quotes(text: str, unit: Unit) -> list[Rewrite]:
    """Quoted object arguments lose their quotes; single-quoted values become double-quoted."""
    out = []
    lpar = text.index("(", unit.start)
    depth = 0
    i = lpar
    prev = ""
    while i < unit.end:
        ch = text[i]
        if ch in "\"'":
            m = re.compile(r'"(?:[^"\\\n]|\\.)*"' if ch == '"' else _SQ.pattern).match(text, i)
            if m is None:
                i += 1
                continue
            inner = m.group()[1:-1]
            positional = prev in ("(", ",") and depth == 1
            if positional and re.fullmatch(r"[A-Za-z_][A-Za-z0-9_ \-]*", inner):
                name = re.sub(r"[ \-]+", "_", inner.strip())
                out.append(
                    Rewrite(m.start(), m.end(), name, "quoted-name", f"read `{m.group()}` as `{name}`")
                )
            elif ch == "'":
                new = '"' + inner.replace('"', '\\"') + '"'
                out.append(Rewrite(m.start(), m.end(), new, "quotes", f"read `{m.group()}` as `{new}`"))
            i = m.end()
            prev = "s"
            continue
        if ch == "(":
            depth += 1
        elif ch == ")":
            depth -= 1
        elif ch == ",":
            m = re.compile(r",[ \t]*(?=[)\]])").match(text, i)
            if m is not None:
                out.append(Rewrite(i, m.end(), "", "trailing-comma", "removed the trailing `,`"))
        if not ch.isspace():
            prev = ch
        i += 1
    return out


def _header_rewrites(text: str, start: int, end: int) -> list[Rewrite]:
    """`Goal: on(a, b)` → `goal on(a, b)`; a list label before a header goes."""
    h = _header_line(text, start)
    if h is None:
        return []
    written = h.group()
    word = h.group("word").lower()
    want = word if word == "budget" else word + " "
    lead = start
    if written.strip() == word and lead == h.start() and text[h.end() : h.end() + 1] in (" ", "\t", "("):
        return []
    stripped = text[h.end() :].lstrip(" \t")
    after = h.end() + (len(text[h.end() :]) - len(stripped))
    new = want if word != "budget" else "budget"
    return [Rewrite(lead, after, new, "header", f"read `{text[lead:after].strip()}` as the `{word}` header")]
