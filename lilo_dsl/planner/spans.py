"""Where a piece of a program came from in the reply it was read from.

A program read out of a reply is built from pieces: verbatim runs of the reply and rewritten text (an
arrow for a `;`, a call made from JSON). :class:`Built` keeps each piece's origin, so that any offset
in the program (a diagnostic, a repair's edit) can be given back as an offset in the reply.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..ast import SourceMap
from ..diagnostics import Edit


@dataclass(frozen=True)
class Piece:
    """Program text and the span of the reply it stands for; a verbatim piece maps offset by offset."""

    text: str
    start: int
    end: int
    verbatim: bool


@dataclass
class Built:
    """Program text assembled from pieces of a reply."""

    pieces: list[Piece] = field(default_factory=list)

    def add(self, text: str, start: int, end: int, verbatim: bool) -> None:
        """Append a piece (empty text is kept out)."""
        if text:
            self.pieces.append(Piece(text, start, end, verbatim))

    @property
    def text(self) -> str:
        """The program text."""
        return "".join(p.text for p in self.pieces)

    def span(self, start: int, end: int) -> tuple[int, int]:
        """The reply span of the program span ``start``..``end``: a rewritten piece stands for all of
        the reply it replaced."""
        s = self.origin(start)
        if end <= start:
            return s, s
        pos = 0
        e = s
        for p in self.pieces:
            if pos < end and start < pos + len(p.text):
                e = p.start + (end - pos) if p.verbatim and end <= pos + len(p.text) else p.end
            pos += len(p.text)
        return s, max(s, e)

    def origin(self, offset: int) -> int:
        """The reply offset of program offset ``offset`` (a rewritten piece maps to its start)."""
        pos = 0
        last = 0
        for p in self.pieces:
            if offset < pos + len(p.text):
                return p.start + (offset - pos if p.verbatim else 0)
            pos += len(p.text)
            last = p.end
        return last


def back_through(offset: int, edits: tuple[Edit, ...] | list[Edit], *, end: bool = False) -> int:
    """The offset in the text before ``edits`` (non-overlapping, made to it) of ``offset`` after them.

    An offset inside replaced text maps to the start of what it replaced (its end with ``end``).
    """
    delta = 0
    for e in sorted(edits, key=lambda e: e.start):
        new_start = e.start + delta
        new_end = new_start + len(e.text)
        if offset < new_start:
            break
        if offset < new_end or (end and offset == new_end and e.end > e.start):
            return e.end if end else e.start
        delta += len(e.text) - (e.end - e.start)
    return offset - delta


def edit_at(source: SourceMap, start: int, end: int, text: str) -> Edit:
    """An :class:`Edit` replacing ``start``..``end`` of ``source`` with ``text`` (an insertion when empty)."""
    e = Edit.replace(source.span(start, end), text)
    if end == start:
        e = e.model_copy(update={"end_line": e.line, "end_column": e.column})
    return e
