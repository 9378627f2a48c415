"""The flat JSON schema closed to one skill library (and scene): what a JSON-mode decoder held to it
cannot write wrong.

A step is one of: a call of each skill (its name as a constant, its object arguments per parameter as
``prefixItems`` enums of the scene's objects whose kinds fit, exactly as many as it takes, its keyword
parameters by name with their values typed — a choice as an enum, a number, time, length or angle as a
pattern in the language's syntax), a group, or alternatives; options are ``retries`` (digits),
``on_fail`` (an enum) and ``timeout`` (a positive time). Steps and keyword entries are ``anyOf`` one
object per case, which OpenAI's strict mode and llama.cpp read; a reader that ignores ``prefixItems``
still gets each call's arity (``minItems``/``maxItems``). The goal's predicates and arguments are enums.
"""

from __future__ import annotations

import copy
from typing import Any

from ..check import GROUP_OPTIONS, STEP_OPTIONS
from ..scene import Scene
from ..skills import Keyword, SkillLibrary
from .places import place_names

_PATTERNS = {
    "int": r"^[0-9]{1,4}$",
    "number": r"^-?[0-9]{1,6}(\.[0-9]{1,6})?$",
    "length": r"^-?[0-9]{1,4}(\.[0-9]{1,4})?(mm|cm|m)$",
    "angle": r"^-?[0-9]{1,4}(\.[0-9]{1,4})?(deg|rad)$",
    "time": r"^(0\.[0-9]{0,2}[1-9]|[1-9][0-9]{0,4}(\.[0-9]{1,3})?)(ms|s)$",
    "string": r'^"([^"\\]|\\.)*"$',
}


def value_schema(decl: Keyword) -> dict[str, Any]:
    """The schema of a keyword's value, written as in the language."""
    if decl.type == "choice":
        return {"type": "string", "enum": list(decl.choices)}
    if decl.type == "bool":
        return {"type": "string", "enum": ["true", "false"]}
    return {"type": "string", "pattern": _PATTERNS[decl.type]}


def _entries(decls: dict[str, Keyword]) -> dict[str, Any]:
    """A list of ``{name, value}`` entries, each one of ``decls``."""
    cases = [
        {
            "type": "object",
            "properties": {"name": {"type": "string", "const": n}, "value": value_schema(d)},
            "required": ["name", "value"],
            "additionalProperties": False,
        }
        for n, d in decls.items()
    ]
    items: dict[str, Any] = {"anyOf": cases} if cases else {"not": {}}
    return {"type": "array", "items": items, "maxItems": len(cases)}


def references(scene: Scene, kinds: tuple[str, ...] | None = None) -> list[str]:
    """The names that refer to one object of ``kinds`` (any for None): instance names, and categories
    with a single instance."""
    cats = scene.by_category()
    out = []
    for name, obj in scene.objects.items():
        if kinds is None or set(obj.kinds) & set(kinds):
            out.append(name)
            if len(cats[obj.category]) == 1 and obj.category not in scene.objects:
                out.append(obj.category)
    return out


def specialise_schema(schema: dict[str, Any], library: SkillLibrary, scene: Scene | None) -> dict[str, Any]:
    """The planner schema closed to ``library`` (and ``scene``): a new schema, ``schema`` untouched."""
    out = copy.deepcopy(schema)
    defs = out["$defs"]
    base = defs["FlatStep"]
    nullable_int = base["properties"]["parent"]
    step_options = _entries(STEP_OPTIONS)
    calls = []
    for name, skill in library.skills.items():
        objects: dict[str, Any] = {
            "type": "array",
            "minItems": len(skill.params),
            "maxItems": len(skill.params),
        }
        if scene is not None:
            objects["prefixItems"] = [
                {"type": "string", "enum": references(scene, p.kinds)} for p in skill.params
            ]
            objects["items"] = False
        else:
            objects["items"] = {"type": "string"}
        calls.append(
            {
                "type": "object",
                "description": skill.doc,
                "properties": {
                    "id": {"type": "integer"},
                    "parent": nullable_int,
                    "kind": {"type": "string", "const": "call"},
                    "skill": {"type": "string", "const": name},
                    "objects": objects,
                    "params": _entries(skill.keywords),
                    "options": step_options,
                },
                "required": ["id", "parent", "kind", "skill", "objects", "params", "options"],
                "additionalProperties": False,
            }
        )
    others = []
    for kind, options in (
        ("group", _entries(GROUP_OPTIONS)),
        ("alternatives", {"type": "array", "maxItems": 0}),
    ):
        others.append(
            {
                "type": "object",
                "properties": {
                    "id": {"type": "integer"},
                    "parent": nullable_int,
                    "kind": {"type": "string", "const": kind},
                    "skill": {"type": "null"},
                    "objects": {"type": "array", "maxItems": 0},
                    "params": {"type": "array", "maxItems": 0},
                    "options": options,
                },
                "required": ["id", "parent", "kind", "skill", "objects", "params", "options"],
                "additionalProperties": False,
            }
        )
    defs["FlatStep"] = {"anyOf": [*calls, *others]}
    cond = defs["FlatCond"]["properties"]
    cond["predicate"]["enum"] = [*library.predicates, None]
    if scene is not None:
        cond["args"]["items"]["enum"] = references(scene)
    names = place_names(scene) if scene is not None else {}
    if names:
        out["description"] = "Objects by place: " + ", ".join(f"{v} = {k}" for k, v in names.items()) + "."
    return out
