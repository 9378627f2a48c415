"""Repairs for what planners write that the language spells otherwise, each a named fix.

- ``skill-case``, ``skill-alias`` (L101): ``PICK``, ``Pick`` → ``pick``; a synonym the skill library
  declares (``aliases:``: ``grab``, ``put``, ``switch_on``) → its skill. Safe.
- ``object-case`` (L201): ``Black_Bowl_1`` → ``black_bowl_1``. Safe.
- ``object-label`` (L201): the words of an object's label or place name (``left_plate``, ``"left plate"``,
  :mod:`~lilo_dsl.planner.places`) → it. Safe.
- ``object-word`` (L201): words that only one object's name, category or label holds (``soup`` in a scene
  with one soup) → it. Not safe (a guess), applied because it is the only one.
- ``keyword-by-name`` (L103): ``pick(obj=bowl_1)``, ``place(target=plate, obj=bowl)`` → positional
  arguments in parameter order. Safe.
- ``option-as-keyword`` (L103): ``pick(x, retries=5)`` → ``pick(x) [retries=5]``. Safe.
- ``word-number``, ``string-number`` (L103): ``retries=three``, ``retries="3"`` → ``3``. Safe.
- ``time-unit`` (L103): ``timeout=10`` → ``10s`` (a time without a unit is read as seconds). Safe.
- ``string-value`` (L103): ``relation="right_of"``, ``relation=Right_Of``, ``"right of"`` → ``right_of``,
  ``"true"`` → ``true``, ``"12cm"`` → ``12cm``. Safe.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from dataclasses import dataclass

from .. import ast
from ..check import BUDGET_ENTRIES, GROUP_OPTIONS, STEP_OPTIONS
from ..diagnostics import Edit, Suggestion
from ..parser import UNITS
from ..scene import Scene
from ..skills import Keyword, SkillLibrary
from .places import place_names

NUMBER_WORDS = {
    w: i
    for i, w in enumerate(
        [
            "zero",
            "one",
            "two",
            "three",
            "four",
            "five",
            "six",
            "seven",
            "eight",
            "nine",
            "ten",
            "eleven",
            "twelve",
            "thirteen",
            "fourteen",
            "fifteen",
            "sixteen",
            "seventeen",
            "eighteen",
            "nineteen",
            "twenty",
        ]
    )
}
_NUMBER = re.compile(r"-?\d+(\.\d+)?([eE][-+]?\d+)?")
_NUMBER_UNIT = re.compile(r"(-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?)\s*([A-Za-z]+)?")


@dataclass(frozen=True)
class Fix:
    """A chosen repair: the suggestion to apply, why, the fix's name and whether it is safe."""

    suggestion: Suggestion
    why: str
    fix: str
    safe: bool


def _replace(source: ast.SourceMap, start: int, end: int, text: str, message: str) -> Suggestion:
    edit = Edit.replace(source.span(start, end), text)
    return Suggestion(message=message, edits=(edit,))


def skill_fix(lib: SkillLibrary, call: ast.Call, source: ast.SourceMap) -> Fix | None:
    """``skill-case`` or ``skill-alias`` for the unknown skill of ``call``."""
    written = call.skill.name
    skill = lib.by_alias(written)
    if skill is None or skill == written:
        return None
    case = skill.lower() == written.lower()
    sugg = _replace(source, call.skill.start, call.skill.end, skill, f"replace `{written}` with `{skill}`")
    if case:
        return Fix(sugg, "the skill's name in another case", "skill-case", True)
    return Fix(sugg, f"the library declares `{written}` as a name of `{skill}`", "skill-alias", True)


def _words(text: str) -> tuple[str, ...]:
    """Lower-case words of a name or label: ``Left_Plate``, ``left plate`` → (left, plate)."""
    return tuple(w for w in re.split(r"[^a-z0-9]+", text.lower()) if w and w != "the")


def object_fix(scene: Scene, written: str, start: int, end: int, source: ast.SourceMap) -> Fix | None:
    """``object-case``, ``object-label`` or ``object-word`` for an unknown object reference."""
    cats = scene.by_category()
    refs = {**{n: n for n in scene.objects}, **{c: i[0] for c, i in cats.items() if len(i) == 1}}
    low = written.lower()
    same_case = {n for n in refs if n.lower() == low}
    if len(same_case) == 1:
        name = same_case.pop()
        sugg = _replace(source, start, end, name, f"replace `{written}` with `{name}`")
        return Fix(sugg, "the object's name in another case", "object-case", True)
    words = _words(written)
    if not words:
        return None
    places = place_names(scene)
    labelled = [
        n
        for n, o in scene.objects.items()
        if (o.label is not None and _words(o.label) == words) or (n in places and _words(places[n]) == words)
    ]
    if len(labelled) == 1:
        name = labelled[0]
        sugg = _replace(source, start, end, name, f"replace `{written}` with `{name}`")
        return Fix(sugg, f"`{written}` is the label or the place name of `{name}`", "object-label", True)
    holders = word_holders(scene, written)
    if len(holders) == 1:
        name = holders[0]
        sugg = _replace(source, start, end, name, f"replace `{written}` with `{name}`")
        return Fix(
            sugg, f"`{name}` is the only object whose name has the words of `{written}`", "object-word", False
        )
    return None


def word_holders(scene: Scene, written: str) -> list[str]:
    """The objects whose name, category or label hold every word of ``written`` (``mug``: every mug)."""
    words = set(_words(written))
    if not words:
        return []
    places = place_names(scene)
    return [
        n
        for n, o in scene.objects.items()
        if words
        <= {
            *_words(n),
            *_words(o.category),
            *(_words(o.label) if o.label else ()),
            *_words(places.get(n, "")),
        }
    ]


@dataclass(frozen=True)
class _Kw:
    kw: ast.KwArg
    decl: Keyword | None
    call: ast.Call | None
    is_option: bool


def _kwargs(program: ast.Program, lib: SkillLibrary | None) -> Iterator[_Kw]:
    budget = program.header("budget")
    if budget is not None:
        for kw in budget.entries:
            yield _Kw(kw, BUDGET_ENTRIES.get(kw.name.name), None, True)
    stack: list[ast.Chain] = [program.chain] if program.chain else []
    while stack:
        chain = stack.pop()
        for el in chain.elements:
            units = el.choices if isinstance(el, ast.Alternatives) else (el,)
            for u in units:
                if isinstance(u, ast.Group):
                    stack.append(u.body)
                    for kw in u.options:
                        yield _Kw(kw, GROUP_OPTIONS.get(kw.name.name), None, True)
                    continue
                skill = lib.skills.get(u.skill.name) if lib else None
                for kw in u.keywords:
                    yield _Kw(kw, skill.keywords.get(kw.name.name) if skill else None, u, False)
                for kw in u.options:
                    yield _Kw(kw, STEP_OPTIONS.get(kw.name.name), u, True)


def value_fix(
    program: ast.Program, lib: SkillLibrary | None, offset: int, source: ast.SourceMap
) -> Fix | None:
    """A fix for the ill-typed value at ``offset``: ``word-number``, ``string-number``, ``time-unit``,
    ``string-value``."""
    for k in _kwargs(program, lib):
        v = k.kw.value
        if v.start != offset or k.decl is None:
            continue
        found = _retype(v, k.decl)
        if found is None:
            return None
        text, fix, why = found
        shown = source.text[v.start : v.end]
        sugg = _replace(source, v.start, v.end, text, f"replace `{shown}` with `{text}`")
        return Fix(sugg, why, fix, True)
    return None


def _retype(v: ast.Value, decl: Keyword) -> tuple[str, str, str] | None:
    """(new text, fix, why) for value ``v`` of a keyword declared ``decl``."""
    raw = v.value if isinstance(v, ast.StringValue) else v.name if isinstance(v, ast.NameValue) else None
    t = decl.type
    if t in ("int", "number"):
        if raw is not None and raw.strip().lower() in NUMBER_WORDS:
            return str(NUMBER_WORDS[raw.strip().lower()]), "word-number", "a number written as a word"
        if isinstance(v, ast.StringValue) and _NUMBER.fullmatch(v.value.strip()):
            return v.value.strip(), "string-number", "a number written as a string"
        return None
    if t in ("time", "length", "angle"):
        if isinstance(v, ast.NumberValue) and v.unit is None and t == "time":
            return f"{v.text}s", "time-unit", "a time without a unit is in seconds"
        if isinstance(v, ast.StringValue):
            m = _NUMBER_UNIT.fullmatch(v.value.strip())
            if m is not None and m.group(2) in UNITS and UNITS[m.group(2)][0] == t:
                return m.group(1) + m.group(2), "string-value", f"a {t} written as a string"
            if m is not None and m.group(2) is None and t == "time":
                return m.group(1) + "s", "time-unit", "a time without a unit is in seconds"
        return None
    if t == "bool" and raw is not None and raw.strip().lower() in ("true", "false"):
        return raw.strip().lower(), "string-value", "true or false written as a string or in another case"
    if t == "choice" and raw is not None:
        key = re.sub(r"[\s\-]+", "_", raw.strip().lower())
        hits = [c for c in decl.choices if c.lower() == key]
        if len(hits) == 1:
            return hits[0], "string-value", "a choice written as a string or in another case"
    return None


def keyword_fix(call: ast.Call, lib: SkillLibrary, offset: int, source: ast.SourceMap) -> Fix | None:
    """``keyword-by-name`` or ``option-as-keyword`` for the unknown keyword at ``offset`` in ``call``."""
    skill = lib.skills.get(call.skill.name)
    if skill is None:
        return None
    kw = next((k for k in call.keywords if k.name.start == offset), None)
    if kw is None:
        return None
    params = [p.name for p in skill.params]
    name = kw.name.name
    text = source.text
    if name in params:
        given: dict[str, str] = {}
        objects = list(call.objects)
        rest: list[str] = []
        for k in call.keywords:
            if k.name.name in params and isinstance(k.value, ast.NameValue | ast.StringValue):
                value = k.value.name if isinstance(k.value, ast.NameValue) else k.value.value
                value = re.sub(r"[ \-]+", "_", value.strip())
                if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", value) or k.name.name in given:
                    return None
                given[k.name.name] = value
            elif k.name.name in params:
                return None
            else:
                rest.append(text[k.start : k.end])
        order: list[str] = []
        for p in params:
            if p in given:
                order.append(given[p])
            elif objects:
                order.append(objects.pop(0).name)
        if objects or len(order) != len(given) + len(call.objects):
            return None
        args = ", ".join([*order, *rest])
        first, last = call.args[0].start, call.args[-1].end
        sugg = _replace(source, first, last, args, f"write the arguments as `{args}`")
        return Fix(sugg, "objects passed by parameter name are positional arguments", "keyword-by-name", True)
    if name in STEP_OPTIONS and name not in skill.keywords:
        kept = [text[a.start : a.end] for a in call.args if a is not kw]
        opts = [text[o.start : o.end] for o in call.options] + [text[kw.start : kw.end]]
        new = f"{call.skill.name}({', '.join(kept)}) [{', '.join(opts)}]"
        sugg = _replace(source, call.start, call.end, new, f"write `{new}`")
        return Fix(
            sugg, f"`{name}` is a step option, written in `[...]` after the call", "option-as-keyword", True
        )
    return None


def by_name_pending(call: ast.Call, lib: SkillLibrary) -> bool:
    """True when ``call`` passes an object by parameter name (``keyword-by-name`` will fix its arity)."""
    skill = lib.skills.get(call.skill.name)
    return skill is not None and any(k.name.name in {p.name for p in skill.params} for k in call.keywords)
