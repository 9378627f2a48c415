"""Planner prompts: skill signatures with their hand rules, the scene's objects, a grammar summary,
example programs from the shipped tasks over other scenes (each checked before it is printed), and
the output framing (reason freely, then one fenced ``lilo`` block)."""

from __future__ import annotations

from pathlib import Path

from ..check import STEP_OPTIONS, check_file
from ..fmt import format_program
from ..resources import resource_dir
from ..scene import Scene
from ..skills import Keyword, SkillDef, SkillLibrary
from ..worlds import Worlds
from .places import centres, place_names

GRAMMAR_SUMMARY = """\
A program is optional headers, then a chain of steps:
  scene NAME                      the scene (given below)
  goal COND                       atoms like on(a, b), joined with and / or / not, parentheses
  step -> step -> ...             steps run in order
  a | b                           fallback: b runs if a is exhausted (binds tighter than ->)
  { a -> b } [retries=2]          a group that restarts as a whole
  skill(obj, ..., key=value)      object arguments first, then keyword parameters
  skill(...) [retries=5, on_fail=skip, timeout=20s]   step options
Names are [A-Za-z_][A-Za-z0-9_]*; numbers take units (12cm, 30deg, 2s); `#` starts a comment."""


def _keyword(name: str, k: Keyword) -> str:
    kind = " | ".join(k.choices) if k.type == "choice" else k.type
    default = ""
    if k.default_from is not None:
        by = ", ".join(
            f"{v} for a {kind_} {k.default_from.param}" for kind_, v in k.default_from.by_kind.items()
        )
        default = f"; default {by}, else {k.default_from.otherwise}"
    elif k.default is not None:
        default = f"; default {k.default}"
    return f"{name}=({kind}{default})"


def _hand(rule: str) -> str:
    return {"empty": "empty hand", "any": "any hand", "unchanged": "hand unchanged"}.get(
        rule, rule.replace("holding(", "holding ").rstrip(")")
    )


def signature(name: str, s: SkillDef) -> str:
    """One skill as a prompt line: signature, kinds, keywords, hand before → after, what it does."""
    params = ", ".join(f"{p.name}: {' | '.join(p.kinds)}" for p in s.params)
    kws = "".join(f", {_keyword(n, k)}" for n, k in s.keywords.items())
    return f"- {name}({params}{kws})  [{_hand(s.hand.before)} -> {_hand(s.hand.after)}]  {s.doc}"


def objects_lines(scene: Scene) -> list[str]:
    """The scene's objects with categories and kinds, the category names that refer to one object, the
    labels and the place names people use ("left plate"), and where the layout puts them."""
    cats = scene.by_category()
    places = place_names(scene)
    at = centres(scene)
    out = []
    for name, obj in scene.objects.items():
        alias = f" (also `{obj.category}`)" if len(cats[obj.category]) == 1 and obj.category != name else ""
        said = [w for w in (obj.label, places.get(name)) if w]
        words = "; " + " / ".join(f'"{w}"' for w in dict.fromkeys(said)) if said else ""
        where = f"; at x={at[name][0]:.2f} m, y={at[name][1]:.2f} m" if name in at else ""
        out.append(f"- {name}{alias}: {obj.category}; {', '.join(obj.kinds)}{words}{where}")
    if places:
        out.append("Left and right are seen from the camera facing the robot: right is +y.")
    if scene.initial:
        out.append("Initially: " + ", ".join(str(f) for f in scene.initial) + ".")
    return out


def examples(scene: Scene, shots: int, worlds: Worlds, tasks_dir: Path | None = None) -> list[str]:
    """Up to ``shots`` task programs from other scenes, each of a different scene, each checked clean."""
    tasks = tasks_dir or resource_dir("tasks")
    chosen: list[str] = []
    seen = {scene.scene}
    for path in sorted(tasks.glob("*.lilo"), key=lambda p: (len(p.read_text(encoding="utf-8")), p.name)):
        result = check_file(path, worlds=worlds)
        if not result.ok or result.program is None or result.plan is None or result.plan.scene in seen:
            continue
        seen.add(result.plan.scene or "")
        # No `task` header: the grammar specialised to a scene has none (its free name could be a
        # reserved word), so each example is a sentence of its own scene's grammar.
        headers = tuple(h for h in result.program.headers if h.kind != "task")
        chosen.append(format_program(result.program.model_copy(update={"headers": headers})))
        if len(chosen) == shots:
            break
    return chosen


def build_prompt(
    task: str,
    scene: Scene,
    library: SkillLibrary,
    *,
    shots: int = 2,
    worlds: Worlds | None = None,
    tasks_dir: Path | None = None,
) -> str:
    """The whole planner prompt for ``task`` in ``scene`` with ``library``."""
    worlds = worlds or Worlds()
    lines = [
        "You write task programs in LiLo, a language of chained robot skill calls.",
        "",
        f"## Skills (library `{library.library}`)",
        *(signature(n, s) for n, s in library.skills.items()),
        "The hand holds at most one object: pick it before placing it, and end with the hand empty.",
        "Step options: " + ", ".join(_keyword(n, k) for n, k in STEP_OPTIONS.items()) + ".",
        "",
        "## Goal predicates",
        ", ".join(f"{n}/{p.arity}" for n, p in library.predicates.items()),
        "",
        f"## Objects in scene `{scene.scene}`",
        *([scene.description] if scene.description else []),
        *objects_lines(scene),
        "",
        "## Grammar",
        GRAMMAR_SUMMARY,
    ]
    shown = examples(scene, shots, worlds, tasks_dir)
    for i, ex in enumerate(shown, 1):
        lines += ["", f"## Example {i}", "```lilo", ex.rstrip("\n"), "```"]
    lines += [
        "",
        "## Task",
        task,
        "",
        "Think it through in prose first if it helps. Then give the whole program in exactly one",
        f"fenced ```lilo block, with `scene {scene.scene}` and a `goal` header, using only the skills",
        "and objects above.",
    ]
    return "\n".join(lines) + "\n"
