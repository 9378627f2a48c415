"""Offsets into a text (code points, as the checker counts them) to LSP positions in the client's units
(UTF-16 by default), and back."""

from __future__ import annotations

from bisect import bisect_right

from lsprotocol import types
from pygls.workspace import PositionCodec


class Positions:
    """Converts between character offsets of ``text`` and LSP :class:`~lsprotocol.types.Position` s.

    Lines are split at ``\\n`` only, as :class:`lilo_dsl.ast.SourceMap` splits them, so a diagnostic's
    line and column mean the same here as in ``lilo check``.
    """

    def __init__(self, text: str, codec: PositionCodec) -> None:
        self.text = text
        self.codec = codec
        self.lines = text.split("\n")
        self._starts = [0]
        for line in self.lines[:-1]:
            self._starts.append(self._starts[-1] + len(line) + 1)

    def position(self, offset: int) -> types.Position:
        """The client position of the character at ``offset`` (clamped to the text)."""
        offset = max(0, min(offset, len(self.text)))
        line = bisect_right(self._starts, offset) - 1
        return self.at(line, offset - self._starts[line])

    def at(self, line: int, column: int) -> types.Position:
        """The client position of 0-based ``line`` and code-point ``column`` (clamped to the line)."""
        if line >= len(self.lines):
            return types.Position(line=len(self.lines) - 1, character=self._units(self.lines[-1]))
        text = self.lines[max(line, 0)]
        return types.Position(line=max(line, 0), character=self._units(text[: max(column, 0)]))

    def range(self, start: int, end: int) -> types.Range:
        """The client range of offsets [start, end)."""
        return types.Range(start=self.position(start), end=self.position(end))

    def span(self, line: int, column: int, end_line: int, end_column: int) -> types.Range:
        """The client range of a 1-based, end-exclusive line/column span (a diagnostic's)."""
        return types.Range(start=self.at(line - 1, column - 1), end=self.at(end_line - 1, end_column - 1))

    def offset(self, position: types.Position) -> int:
        """The character offset of a client position (clamped to the text)."""
        if position.line >= len(self.lines):
            return len(self.text)
        text = self.lines[position.line]
        column, units = 0, 0
        while column < len(text) and units < position.character:
            units += self._units(text[column])
            column += 1
        return self._starts[position.line] + column

    def end(self) -> types.Position:
        """The position just past the last character."""
        return self.position(len(self.text))

    def _units(self, chars: str) -> int:
        return int(self.codec.client_num_units(chars))
