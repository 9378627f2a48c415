"""The skill-policy protocol: what any object-centric skill policy (scripted, learned or remote) offers.

A policy sees an :class:`Observation` (the masked wrist image, the end-effector pose in the reference
object's frame, the gripper state and the instruction) and answers an action chunk of 7-D delta
end-effector actions: ``dpos_m (3,)``, axis-angle ``drot_rad (3,)``, gripper (-1 open, +1 close).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np
import numpy.typing as npt

ACTION_DIM = 7
CHUNK = 8

FloatArray = npt.NDArray[np.float64]
ImageArray = npt.NDArray[np.uint8]


@dataclass(frozen=True)
class Observation:
    """What a skill policy is given at one control step.

    Attributes:
        wrist_rgb: (H, W, 3) uint8 wrist-camera image, non-target objects masked black.
        T_obj_ee: (4, 4) end-effector pose in the reference object's frame,
            ``inverse(T_world_obj) @ T_world_ee``.
        gripper: gripper opening in metres (0 closed, about 0.08 fully open).
        instruction: the skill's instruction, from the skill library's template.
        skill: the skill's name in the library (``pick``, ``place``, …).
        category: the reference object's category (``black_bowl``).
        extras: further named inputs a policy may use (for example the held object's category).
        T_world_ee: (4, 4) end-effector pose in the world (robot base) frame, the robot's own
            proprioception (OpenVLA-OFT's ``state``); None when the caller has none.
    """

    wrist_rgb: ImageArray
    T_obj_ee: FloatArray
    gripper: float
    instruction: str
    skill: str
    category: str
    extras: dict[str, Any] = field(default_factory=dict)
    T_world_ee: FloatArray | None = None


@runtime_checkable
class SkillPolicy(Protocol):
    """An object-centric skill policy: ``reset`` before each skill execution, then ``act`` per chunk."""

    def reset(self, instruction: str) -> None:
        """Forget any state from a previous skill execution."""
        ...

    def act(self, observation: Observation) -> FloatArray:
        """The next action chunk, shape (H, 7), for the given observation; shape (0, 7) means done."""
        ...
