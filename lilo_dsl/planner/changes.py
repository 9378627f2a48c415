"""What reading and repairing a planner's reply changed: one :class:`Change` per fix, located."""

from __future__ import annotations

from dataclasses import dataclass

from ..diagnostics import Edit

READ_CODE = "P002"
"""The code of a change made while reading a reply into program text (separators, labels, JSON)."""
LEFT_OUT_CODE = "P001"
"""The code of the warning for a call of the reply that is not part of the program read from it."""


@dataclass(frozen=True)
class Change:
    """One applied fix: the diagnostic it answers, what it did, and why it was applied.

    ``fix`` names the rule (``skill-alias``, ``separator`` …); ``safe`` says whether the fix is safe
    without review (as the suggestion's ``safe``) or was applied because the context left only it.
    ``line``/``column`` and ``edits`` are in the text the fix was made to (round ``round`` of repair;
    round 0 is the reply itself); ``reply_start``/``reply_end`` locate it in the reply when known.
    """

    code: str
    message: str
    line: int
    column: int
    edits: tuple[Edit, ...]
    why: str
    fix: str = ""
    safe: bool = True
    round: int = 0
    reply_start: int | None = None
    reply_end: int | None = None
