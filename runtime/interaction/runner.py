"""Run one skill policy in a world: observe, act a chunk, apply it step by step, until done or budget.

The runner does not judge success; the interpreter verifies the skill's effect with the world's
predicates afterwards. The reference object's pose is perceived once, when the skill begins (as a
one-shot pose estimate would be), and proprioception is expressed in that frame throughout.
"""

from __future__ import annotations

import enum
import time
from collections.abc import Callable, Collection, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from lilo_dsl.errors import LiloError

from .observation import InteractionWorld, build_observation
from .policy import ACTION_DIM, SkillPolicy


class StopReason(enum.Enum):
    """Why a skill execution stopped."""

    DONE = "done"
    """The policy answered an empty chunk."""
    BUDGET = "budget"
    """The step budget ran out first."""


class PolicyError(LiloError):
    """A policy answered something that is not an action chunk (broken infrastructure, not a failure)."""


@dataclass(frozen=True)
class SkillResult:
    """What happened in one skill execution.

    Attributes:
        stopped: why it stopped.
        steps: control steps applied to the world.
        chunks: action chunks the policy answered (the final empty one included).
        wall_s: wall-clock time of the execution in seconds.
        policy_s: of which time spent inside ``policy.act``.
    """

    stopped: StopReason
    steps: int
    chunks: int
    wall_s: float
    policy_s: float


def run_skill(
    world: InteractionWorld,
    policy: SkillPolicy,
    *,
    skill: str,
    reference: str,
    category: str,
    target_objects: Collection[str],
    instruction: str,
    max_steps: int,
    masking: bool = True,
    render: bool = True,
    extras: Mapping[str, Any] | None = None,
    cameras: Collection[str] = (),
    on_action: Callable[[npt.NDArray[np.float64]], None] | None = None,
) -> SkillResult:
    """Execute one skill: ``policy.reset``, then observe → act → apply, chunk by chunk.

    Args:
        world: the world acted in.
        policy: the skill policy.
        skill: the skill's name (``pick``, ``place``, …).
        reference: the reference object, whose frame the proprioception is in.
        category: the reference object's category.
        target_objects: the objects left unmasked (the reference object and the held object).
        instruction: the instruction given to the policy.
        max_steps: the step budget.
        masking: cover the other objects in the wrist image.
        render: render the wrist image at all (a scripted policy needs none).
        extras: further named inputs for the policy (``held_category``, ``relation``).
        cameras: further cameras rendered into every observation (``agentview``; see
            :func:`build_observation`).
        on_action: called with each action (7,) just before it is applied (a demonstration recorder
            observes the world there, once per control step).

    Returns:
        The execution's :class:`SkillResult`.

    Raises:
        PolicyError: the policy answered an array that is not (H, 7) and finite.
    """
    start = time.perf_counter()
    policy_s = 0.0
    T_world_ref = world.object_pose(reference)
    keep = {reference, *target_objects}
    policy.reset(instruction)
    steps = chunks = 0
    while steps < max_steps:
        obs = build_observation(
            world,
            T_world_ref=T_world_ref,
            keep=keep,
            instruction=instruction,
            skill=skill,
            category=category,
            extras=extras,
            render=render,
            masking=masking,
            reference=reference,
            cameras=cameras,
        )
        t0 = time.perf_counter()
        chunk = np.asarray(policy.act(obs), dtype=np.float64)
        policy_s += time.perf_counter() - t0
        chunks += 1
        if chunk.ndim != 2 or chunk.shape[1] != ACTION_DIM or not np.all(np.isfinite(chunk)):
            raise PolicyError(f"policy answered an array of shape {chunk.shape}; expected finite (H, 7)")
        if chunk.shape[0] == 0:
            return SkillResult(StopReason.DONE, steps, chunks, time.perf_counter() - start, policy_s)
        for action in chunk[: max_steps - steps]:
            if on_action is not None:
                on_action(action)
            world.apply_action(action)
            steps += 1
    return SkillResult(StopReason.BUDGET, steps, chunks, time.perf_counter() - start, policy_s)
