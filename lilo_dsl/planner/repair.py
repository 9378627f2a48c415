"""Automatic repair: apply the fixes that are safe without review, check again, repeat (bounded).

A fix is applied when the diagnostic's suggestion is marked safe, or when the context leaves exactly
one of its suggestions standing (``repair`` says which in each :class:`Change`):

- syntax errors (L001): the one-token edits of :mod:`lilo_dsl.syntax_fixes`;
- unknown skills (L101): the close matches that take as many objects as the call passes;
- unknown objects (L201): the close matches whose kinds fit the parameter, or that all name one instance;
- a ``place`` of an object the hand does not hold, with the hand empty (L301): ``pick(obj) ->`` before it;
- wrong arity (L102): a duplicated object argument is dropped; a missing held object is the one the hand
  holds; a missing target is the one the goal relates the object to, when the goal names exactly one.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from difflib import SequenceMatcher
from pathlib import Path

from ..check import check_text
from ..diagnostics import Diagnostic, Edit, Suggestion
from ..scene import Scene
from ..skills import Hand, SkillDef, SkillLibrary
from ..worlds import Worlds
from .changes import Change
from .context import ProgramContext
from .fixes import Fix, by_name_pending, keyword_fix, object_fix, skill_fix, value_fix, word_holders

__all__ = ["Change", "RepairResult", "repair"]


@dataclass
class RepairResult:
    """The repaired text, the changes made (in order), the diagnostics left, and whether none is an error."""

    text: str
    changes: list[Change] = field(default_factory=list)
    diagnostics: list[Diagnostic] = field(default_factory=list)
    ok: bool = False
    rounds: int = 0


class _FixedWorlds(Worlds):
    """Worlds that answer with given in-memory scene and library objects where they are given."""

    def __init__(self, scene: Scene | None, library: SkillLibrary | None) -> None:
        super().__init__()
        self._scene_obj, self._library_obj = scene, library

    def scene(self, path, name, base, file, where):  # type: ignore[no-untyped-def]
        if self._scene_obj is not None:
            return self._scene_obj, []
        return super().scene(path, name, base, file, where)

    def library(self, path, name, base, file, where):  # type: ignore[no-untyped-def]
        if self._library_obj is not None:
            return self._library_obj, []
        return super().library(path, name, base, file, where)


def _offset(text: str, line: int, column: int) -> int:
    pos = 0
    for _ in range(line - 1):
        pos = text.index("\n", pos) + 1
    return pos + column - 1


def _ratio(a: str, b: str) -> float:
    return SequenceMatcher(None, a, b).ratio()


class _Context(ProgramContext):
    """The fixes that need context: each looks at the program through :class:`ProgramContext`."""

    def choose(self, d: Diagnostic) -> Fix | None:
        """The one fix for ``d`` to apply, or None."""
        offset = _offset(self.r.text, d.line, d.column)
        named = self.named(d, offset)
        if named is not None:
            return named
        if d.code == "L001":
            glued = self.glued()
            if glued is not None:
                return Fix(glued[0], glued[1], "glued-skill", False)
        if d.code == "L201" and self.scene is not None:
            end = _offset(self.r.text, d.end_line, d.end_column)
            holders = word_holders(self.scene, self.r.text[offset:end])
            if len(holders) > 1:  # `mug` among three mugs: only the program's context may choose
                return self._context_object(d, offset, end, holders)
        safe = [s for s in d.suggestions if s.safe]
        if len(safe) == 1:
            return Fix(safe[0], "marked safe", _SAFE_NAMES.get(d.code, "safe-suggestion"), True)
        pair: tuple[Suggestion, str] | None = None
        name = ""
        if d.code == "L101" and d.suggestions and self.lib is not None:
            pair, name = self._skill(d), "skill-spelling"
        elif d.code == "L201" and d.suggestions:
            pair, name = self._object(d), "object-spelling"
        elif d.code == "L301":
            pair, name = self._missing_pick(offset), "missing-pick"
        elif d.code == "L102":
            call = self.call_at(offset)
            if call is not None and self.lib is not None and by_name_pending(call, self.lib):
                return None
            pair, name = self._arity(offset), "arity"
        return Fix(pair[0], pair[1], name, False) if pair is not None else None

    def named(self, d: Diagnostic, offset: int) -> Fix | None:
        """The fixes of :mod:`~lilo_dsl.planner.fixes` (names, synonyms, values, keywords)."""
        if self.program is None:
            return None
        src = self.r.source
        if d.code == "L101" and self.lib is not None:
            call = self.call_at(offset)
            return skill_fix(self.lib, call, src) if call is not None else None
        if d.code == "L201" and self.scene is not None:
            end = _offset(self.r.text, d.end_line, d.end_column)
            return object_fix(self.scene, self.r.text[offset:end], offset, end, src)
        if d.code == "L103":
            fixed = value_fix(self.program, self.lib, offset, src)
            if fixed is not None or self.lib is None:
                return fixed
            call = next((c for c in self.calls if any(k.name.start == offset for k in c.keywords)), None)
            return keyword_fix(call, self.lib, offset, src) if call is not None else None
        return None

    def _context_object(self, d: Diagnostic, offset: int, end: int, holders: list[str]) -> Fix | None:
        """The one of ``holders`` the rest of the program names at ``offset`` (a spelling match would be
        a guess between objects the written words fit equally)."""
        expected = self.expected_at(offset)
        if expected is None or expected not in holders:
            return None
        written = self.r.text[offset:end]
        name = self.spelling(expected)
        edit = Edit.replace(self.r.source.span(offset, end), name)
        sugg = Suggestion(message=f"replace `{written}` with `{name}`", edits=(edit,))
        return Fix(sugg, "the program's context names that object", "object-spelling", False)

    def _skill(self, d: Diagnostic) -> tuple[Suggestion, str] | None:
        assert self.lib is not None
        call = self.call_at(_offset(self.r.text, d.line, d.column))
        if call is None:
            return None
        written = call.skill.name
        fits = [s for s in d.suggestions if len(self.lib.skills[s.edits[0].text].params) == len(call.objects)]
        if len(fits) == 1:
            return fits[0], "the only close match with that many object arguments"
        args = tuple(self.resolve(a.name) for a in call.objects)
        goal = {(a.predicate.name, tuple(self.resolve(x.name) for x in a.args)) for a in self.atoms()}
        meant = [
            s
            for s in fits
            if any(
                (pred, args[: len(c.args)]) in goal
                for c in self.lib.skills[s.edits[0].text].success
                for pred in _predicates(c.predicate, self.lib.skills[s.edits[0].text])
            )
        ]
        if len(meant) == 1:
            return meant[0], "the only close match whose success the goal asks for"
        ranked = sorted(fits, key=lambda s: _ratio(written, s.edits[0].text), reverse=True)
        if (
            len(ranked) >= 2
            and _ratio(written, ranked[0].edits[0].text) - _ratio(written, ranked[1].edits[0].text) >= 0.08
        ):
            return ranked[0], "the closest spelling by a clear margin"
        return None

    def glued(self) -> tuple[Suggestion, str] | None:
        """A skill name run into its first argument (``pickbowl_1)``, a lost `(`): split it."""
        if self.lib is None:
            return None
        names = set(self.names())
        found = []
        for m in re.finditer(r"[A-Za-z_][A-Za-z0-9_]*", self.r.text):
            word = m.group()
            line_start = self.r.text.rfind("\n", 0, m.start()) + 1
            if "#" in self.r.text[line_start : m.start()] or word in self.lib.skills:
                continue
            after = self.r.text[m.end() :].lstrip(" \t")
            if not after[:1] or after[0] not in ",)":
                continue
            for skill in self.lib.skills:
                rest = word[len(skill) :]
                if (
                    word.startswith(skill)
                    and rest
                    and (rest in names or (self.scene is None and rest[0] != "_"))
                ):
                    found.append((m.start() + len(skill), skill, rest))
        if len(found) != 1:
            return None
        pos, skill, rest = found[0]
        edit = Edit.replace(self.r.source.span(pos, pos), "(")
        edit = edit.model_copy(update={"end_column": edit.column, "end_line": edit.line})
        return Suggestion(
            message=f"insert `(` between `{skill}` and `{rest}`", edits=(edit,)
        ), "a skill name run into its argument"

    def _object(self, d: Diagnostic) -> tuple[Suggestion, str] | None:
        offset = _offset(self.r.text, d.line, d.column)
        end = _offset(self.r.text, d.end_line, d.end_column)
        written = self.r.text[offset:end]
        cands = [n for n in self.names() if _ratio(written, n) >= 0.6] or [
            s.edits[0].text for s in d.suggestions
        ]
        span = self.r.source.span(offset, end)

        def fix(name: str, why: str) -> tuple[Suggestion, str]:
            return Suggestion(
                message=f"replace `{written}` with `{name}`", edits=(Edit.replace(span, name),)
            ), why

        expected = self.expected_at(offset)
        if expected is not None:
            same = [n for n in cands if self.resolve(n) == expected]
            if same:
                return fix(
                    max(same, key=lambda n: _ratio(written, n)), "the program's context names that object"
                )
        where = self.arg_at(offset)
        if where is not None and self.scene is not None and self.lib is not None:
            call, i = where
            skill = self.lib.skills.get(call.skill.name)
            if skill is not None and i < len(skill.params):
                kinds = set(skill.params[i].kinds)
                cands = [
                    n
                    for n in cands
                    if (inst := self.resolve(n)) and kinds & set(self.scene.objects[inst].kinds)
                ]
        ranked = sorted(cands, key=lambda n: _ratio(written, n), reverse=True)
        if not ranked:
            return None
        rivals = [n for n in ranked if self.resolve(n) != self.resolve(ranked[0])]
        if not rivals or _ratio(written, ranked[0]) - _ratio(written, rivals[0]) >= 0.08:
            return fix(ranked[0], "the closest spelling by a clear margin")
        return None

    def _missing_pick(self, offset: int) -> tuple[Suggestion, str] | None:
        call = self.call_at(offset)
        if call is None or self.lib is None or self.program is None or self.program.chain is None:
            return None
        if not any(el is call for el in self.program.chain.elements) and not self.in_plain_group(call):
            return None
        hand, certain = self.hand_before(call)
        skill = self.lib.skills.get(call.skill.name)
        if not certain or hand is not None or skill is None:
            return None
        held = Hand.held(skill.hand.before)
        names = {p.name: a.name for p, a in zip(skill.params, call.objects, strict=False)}
        obj = names.get(held or "")
        takers = [
            n for n, s in self.lib.skills.items() if s.hand.before == "empty" and Hand.held(s.hand.after)
        ]
        if obj is None or len(takers) != 1:
            return None
        text = f"{takers[0]}({obj}) -> "
        edit = Edit.replace(self.r.source.span(call.start, call.start), text)
        edit = edit.model_copy(update={"end_column": edit.column, "end_line": edit.line})
        return Suggestion(message=f"insert `{text.strip()}`", edits=(edit,)), "the hand is empty before it"

    def _arity(self, offset: int) -> tuple[Suggestion, str] | None:
        call = self.call_at(offset)
        if call is None or self.lib is None or call.skill.name not in self.lib.skills:
            return None
        skill = self.lib.skills[call.skill.name]
        objs = call.objects
        src = self.r.source
        if len(objs) == len(skill.params) + 1:
            for i in range(1, len(objs)):
                if objs[i].name == objs[i - 1].name:
                    cut = src.span(objs[i - 1].end, objs[i].end)
                    return (
                        Suggestion(
                            message=f"remove the repeated `{objs[i].name}`", edits=(Edit.replace(cut, ""),)
                        ),
                        "a repeated object argument",
                    )
            return None
        if len(skill.params) == 1 and not call.args:
            want = self.expected_arg(call, 0)
            if want is None:
                return None
            name = self.spelling(want)
            close = call.end - 1
            edit = Edit.replace(src.span(close, close), name)
            edit = edit.model_copy(update={"end_column": edit.column, "end_line": edit.line})
            return Suggestion(
                message=f"insert `{name}`", edits=(edit,)
            ), "the program's context names that object"
        if len(objs) != len(skill.params) - 1 or len(skill.params) != 2 or not objs:
            return None
        held = Hand.held(skill.hand.before)
        hand, certain = self.hand_before(call)
        first = skill.params[0]
        if (
            held == first.name
            and certain
            and hand is not None
            and self.resolve(objs[0].name) != self.resolve(hand)
        ):
            edit = Edit.replace(src.span(objs[0].start, objs[0].start), f"{hand}, ")
            edit = edit.model_copy(update={"end_column": edit.column, "end_line": edit.line})
            return Suggestion(message=f"insert `{hand},`", edits=(edit,)), "the hand holds it"
        target = self.goal_target(objs[0].name)
        if target is not None:
            edit = Edit.replace(src.span(objs[0].end, objs[0].end), f", {target}")
            edit = edit.model_copy(update={"end_column": edit.column, "end_line": edit.line})
            return Suggestion(
                message=f"insert `, {target}`", edits=(edit,)
            ), "the goal relates it to that object"
        return None


_SAFE_NAMES = {
    "L001": "syntax",
    "L101": "skill-spelling",
    "L103": "value-spelling",
    "L201": "object-spelling",
}


def _predicates(template: str, skill: SkillDef) -> list[str]:
    """The predicates a success check can name: ``{relation}`` stands for each choice of ``relation``."""
    m = re.fullmatch(r"\{(\w+)\}", template)
    if m is None:
        return [template]
    decl = skill.keywords.get(m.group(1))
    return list(decl.choices) if decl is not None else []


_HEADER = re.compile(r"^[ \t]*(scene|skills)[ \t]+([A-Za-z_][A-Za-z0-9_]*)", re.MULTILINE)


def _headers_world(
    text: str, worlds: Worlds, base: Path | None, scene_path: Path | None, library_path: Path | None
) -> tuple[Scene | None, SkillLibrary | None]:
    """The scene and library of a program that does not parse, from its header lines (context only)."""
    named = {m.group(1): m.group(2) for m in _HEADER.finditer(text)}
    where = base or Path.cwd()
    scene, _ = worlds.scene(scene_path, named.get("scene"), where, "<input>", None)
    library, _ = worlds.library(library_path, named.get("skills"), where, "<input>", None)
    return scene, library


def _apply(text: str, edits: list[Edit]) -> str:
    for e in sorted(edits, key=lambda e: (e.start, e.end), reverse=True):
        text = text[: e.start] + e.text + text[e.end :]
    return text


def repair(
    text: str,
    *,
    scene: Scene | Path | None = None,
    library: SkillLibrary | Path | None = None,
    base_dir: Path | None = None,
    file: str = "<input>",
    max_rounds: int = 3,
    worlds: Worlds | None = None,
) -> RepairResult:
    """Apply safe fixes to ``text`` until it checks clean, nothing safe is left, or the rounds run out.

    A round checks the text and applies every chosen fix that does not overlap another; a syntax error
    (one per check) takes a round of its own.

    Args:
        text: the program.
        scene: a scene (object or manifest path) that wins over the ``scene`` header.
        library: a skill library (object or path) that wins over the ``skills`` header.
        base_dir: where ``scene``/``skills`` headers are looked up (default: the cwd).
        file: the name diagnostics carry.
        max_rounds: the most check-and-fix rounds.
        worlds: a loader to reuse (its cache) when scene and library are paths or headers.
    """
    scene_path = scene if isinstance(scene, Path) else None
    library_path = library if isinstance(library, Path) else None
    if not isinstance(scene, Path | None) or not isinstance(library, Path | None):
        worlds = _FixedWorlds(
            None if isinstance(scene, Path) else scene, None if isinstance(library, Path) else library
        )
    worlds = worlds or Worlds()
    out = RepairResult(text=text)
    for round_no in range(1, max_rounds + 2):
        result = check_text(
            out.text, file, worlds=worlds, base_dir=base_dir, scene_path=scene_path, skills_path=library_path
        )
        out.diagnostics, out.ok = result.diagnostics, result.ok
        if result.ok or round_no > max_rounds:
            break
        out.rounds = round_no
        scene_obj, lib_obj = result.scene, result.library
        if result.program is None:
            scene_obj, lib_obj = _headers_world(out.text, worlds, base_dir, scene_path, library_path)
        ctx = _Context(result, scene_obj, lib_obj)
        chosen: list[tuple[Diagnostic, Fix]] = []
        taken: list[tuple[int, int]] = []
        for d in result.diagnostics:
            if not d.is_error:
                continue
            pick = ctx.choose(d)
            if pick is None:
                continue
            spans = [(e.start, e.end) for e in pick.suggestion.edits]
            if any((s < te and ts < e) or (s == e == ts) for s, e in spans for ts, te in taken):
                continue
            taken.extend(spans)
            chosen.append((d, pick))
        if not chosen:
            break
        out.text = _apply(out.text, [e for _, f in chosen for e in f.suggestion.edits])
        out.changes.extend(
            Change(
                d.code,
                f.suggestion.message,
                d.line,
                d.column,
                f.suggestion.edits,
                f.why,
                fix=f.fix,
                safe=f.safe,
                round=round_no,
            )
            for d, f in chosen
        )
    return out
