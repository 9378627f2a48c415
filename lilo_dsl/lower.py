"""Lowering: a call the checker found free of errors becomes the :class:`~lilo_dsl.plan.PlanStep` the
interpreter runs (its objects, instruction, approach offset, success checks and recovery)."""

from __future__ import annotations

from dataclasses import dataclass

from . import ast
from .plan import Check, ParamValue, PlanStep
from .scene import Scene
from .skills import SkillDef, SkillLibrary

UNKNOWN_HAND = "<unknown>"
"""The hand's state after a step with errors: neither empty nor holding a known object."""


@dataclass(frozen=True)
class CheckedCall:
    """What the checker learned about one call, all a :class:`PlanStep` is built from.

    Attributes:
        call: the call in the program.
        index: its step number (1-based, source order).
        skill: the library's skill.
        resolved: parameter name → object instance.
        params: keyword parameters, typed, defaults filled in.
        opts: step options (``retries``, ``on_fail``, ``timeout``), typed.
        hand: what the hand holds before the step (None: empty; :data:`UNKNOWN_HAND`).
        hand_after: what it holds after.
        needs: the object the step needs held (None when it needs none).
        source: the step that put the held object in the hand (its backtrack target).
        groups: ids of the enclosing groups, outermost first.
        alt: (alternative id, branch) when the step is inside an alternative.
    """

    call: ast.Call
    index: int
    skill: SkillDef
    resolved: dict[str, str]
    params: dict[str, ParamValue]
    opts: dict[str, ParamValue]
    hand: str | None
    hand_after: str | None
    needs: str | None
    source: int | None
    groups: tuple[int, ...]
    alt: tuple[int, int] | None


def plan_step(
    c: CheckedCall, src: ast.SourceMap, scene: Scene | None, lib: SkillLibrary, default_retries: int
) -> PlanStep:
    """The plan step of a checked call.

    Args:
        c: the call and what the checker resolved of it.
        src: the program's source map (for the step's text and span).
        scene: the scene manifest (None: instance names stand for themselves).
        lib: the skill library (relation words).
        default_retries: the retries of a step that sets none (the budget's, else the library's).
    """
    skill, resolved, params = c.skill, c.resolved, c.params
    objects = tuple(resolved[p.name] for p in skill.params)
    categories = tuple(scene.objects[o].category if scene else None for o in objects)
    reference = resolved.get(skill.approach.frame)
    ref_category = scene.objects[reference].category if (scene and reference) else ""
    words: dict[str, str] = {}
    for p in skill.params:
        inst = resolved[p.name]
        words[p.name] = scene.objects[inst].words if scene else inst.replace("_", " ")
    for k, v in params.items():
        words[k] = lib.relation_words.get(str(v), str(v).replace("_", " "))
    values = {k: str(v) for k, v in params.items()}
    success = tuple(
        _new_check(
            {
                "predicate": s.predicate.format(**values) if "{" in s.predicate else s.predicate,
                "args": tuple(resolved[a] for a in s.args),
                "min_rise_m": s.min_rise_m,
                "settled": s.settled,
            }
        )
        for s in skill.success
    )
    retries = c.opts.get("retries", skill.retries if skill.retries is not None else default_retries)
    return _new_step(
        {
            "index": c.index,
            "text": src.text[c.call.start : c.call.end],
            "span": src.of(c.call),
            "skill": c.call.skill.name,
            "objects": objects,
            "categories": categories,
            "params": params,
            "retries": retries,
            "on_fail": c.opts.get("on_fail", "recover"),
            "timeout_s": c.opts.get("timeout"),
            "reference": reference,
            "approach_offset_m": skill.approach.offset(ref_category, dict(params)),
            "instruction": skill.instruction.format(**words),
            "success": success,
            "hand_before": None if c.hand == UNKNOWN_HAND else c.hand,
            "hand_after": None if c.hand_after == UNKNOWN_HAND else c.hand_after,
            "needs_held": c.needs,
            "backtrack_to": c.source if c.needs is not None else None,
            "groups": c.groups,
            "alternative": c.alt,
        }
    )


_new_step = ast.builder(PlanStep)
_new_check = ast.builder(Check)
