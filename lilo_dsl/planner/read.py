"""A planner's reply to a checked program: extract it, repair it, and say every change in the reply's
own coordinates.

``read_reply`` is :func:`~lilo_dsl.planner.extract.extract` then :func:`~lilo_dsl.planner.repair.repair`;
each :class:`~lilo_dsl.planner.changes.Change` of either carries ``reply_start``/``reply_end``, and
every call of the reply that the program does not hold is a ``P001`` warning, so a program never
has fewer calls or other options than the reply without saying so.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

from ..diagnostics import Diagnostic, Edit
from ..scene import Scene
from ..skills import SkillLibrary
from ..worlds import Worlds
from .changes import Change
from .extract import FILE, Extraction, extract
from .repair import repair
from .spans import back_through

NO_PROGRAM_CODE = "P003"


@dataclass
class ReplyResult:
    """What was read from a reply: the program text, whether it checks clean, every change (located in
    the reply), the calls left out (``P001`` warnings in the reply) and the diagnostics still standing
    (in the program text)."""

    reply: str
    text: str
    ok: bool
    how: str
    changes: list[Change] = field(default_factory=list)
    left_out: list[Diagnostic] = field(default_factory=list)
    diagnostics: list[Diagnostic] = field(default_factory=list)
    rounds: int = 0


def read_reply(
    reply: str,
    *,
    scene: Scene | Path | None = None,
    library: SkillLibrary | Path | None = None,
    base_dir: Path | None = None,
    max_rounds: int = 3,
    worlds: Worlds | None = None,
) -> ReplyResult:
    """The program a planner's ``reply`` means, repaired, with every change located in the reply.

    Args:
        reply: the model's whole reply.
        scene: the scene (object or manifest path), winning over the program's ``scene`` header.
        library: the skill library (object or path), winning over its ``skills`` header.
        base_dir: where ``scene``/``skills`` headers are looked up.
        max_rounds: the most repair rounds.
        worlds: a loader to reuse.
    """
    worlds = worlds or Worlds()
    lib: SkillLibrary | None
    if isinstance(library, SkillLibrary):
        lib = library
    else:
        lib, _ = worlds.library(library, None, base_dir or Path.cwd(), FILE, None)
    found = extract(reply, lib)
    if found is None:
        d = Diagnostic(
            file=FILE,
            code=NO_PROGRAM_CODE,
            severity="error",
            message="the reply holds no program (no skill call was found)",
            line=1,
            column=1,
            end_line=1,
            end_column=1,
            help="write the program in one fenced ```lilo block",
        )
        return ReplyResult(reply, "", False, "nothing", diagnostics=[d])
    fixed = repair(
        found.text, scene=scene, library=library, base_dir=base_dir, max_rounds=max_rounds, worlds=worlds
    )
    out = ReplyResult(
        reply,
        fixed.text,
        fixed.ok,
        found.how,
        list(found.changes),
        list(found.left_out),
        fixed.diagnostics,
        fixed.rounds,
    )
    out.changes.extend(_locate(fixed.changes, found))
    return out


def _locate(changes: list[Change], found: Extraction) -> list[Change]:
    """Repair's changes with their spans in the reply: back through the earlier rounds' edits, then
    through the extraction's pieces."""
    by_round: dict[int, list[Edit]] = {}
    for c in changes:
        by_round.setdefault(c.round, []).extend(c.edits)
    out = []
    for c in changes:
        start = min(e.start for e in c.edits)
        end = max(e.end for e in c.edits)
        for r in range(c.round - 1, 0, -1):
            edits = by_round.get(r, [])
            start, end = back_through(start, edits), back_through(end, edits, end=True)
        s, e = found.built.span(start, end)
        out.append(replace(c, reply_start=s, reply_end=e))
    return out
