"""The small protocols the interpreter runs over: a :class:`World`, a :class:`Reacher` and a
:class:`SkillExecutor`, and the :class:`Outcome` values they answer.

Expected failures (unreachable pose, skill failed, check failed) are :class:`Outcome` values that the
recovery rules act on; broken infrastructure (a policy server gone, the simulator crashed) raises
:class:`WorldError`, which ends the run with reason ``world``.
"""

from __future__ import annotations

import enum
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal, Protocol

import numpy as np
import numpy.typing as npt

from lilo_dsl.errors import LiloError
from lilo_dsl.plan import PlanStep

FloatArray = npt.NDArray[np.float64]
Phase = Literal["perceive", "reach", "interact", "verify"]
PHASES: tuple[Phase, ...] = ("perceive", "reach", "interact", "verify")


class WorldError(LiloError):
    """The world or a policy server broke: the run cannot go on (reason ``world``, exit code 4)."""


class FailureKind(enum.Enum):
    """Why one step execution failed."""

    NOT_PERCEIVED = "not_perceived"
    """The reference object's pose could not be estimated."""
    UNREACHABLE = "unreachable"
    """No arm configuration reaches the approach pose."""
    NO_PATH = "no_path"
    """No collision-free path to the approach pose."""
    TIMED_OUT = "timed_out"
    """The step ran past its ``timeout`` (or a planner past its time)."""
    SKILL_FAILED = "skill_failed"
    """The skill policy (or the symbolic skill) could not do the skill."""
    CHECK_FAILED = "check_failed"
    """The skill ran, but its success check does not hold."""
    INJECTED = "injected"
    """A failure injected by ``--fail`` or ``--fail-rate``."""
    WORLD = "world"
    """Set by the interpreter on the event of an execution a :class:`WorldError` ended; never returned."""


@dataclass(frozen=True)
class Outcome:
    """The result of one phase of a step execution, or of the whole execution.

    Attributes:
        ok: whether the phase succeeded.
        failure: why not, when ``ok`` is false.
        message: what happened, for people and logs.
        phase: the phase that answered (``perceive``, ``reach``, ``interact`` or ``verify``).
        note: what the phase did beyond its usual course to succeed (a reach that took another
            approach variant after the canonical one failed); the trace keeps it.
    """

    ok: bool
    failure: FailureKind | None = None
    message: str = ""
    phase: Phase | None = None
    note: str = ""

    @staticmethod
    def success(phase: Phase | None = None, message: str = "", note: str = "") -> Outcome:
        """A successful outcome."""
        return Outcome(True, None, message, phase, note)

    @staticmethod
    def fail(failure: FailureKind, message: str, phase: Phase | None = None) -> Outcome:
        """A failed outcome saying why."""
        return Outcome(False, failure, message, phase)


class World(Protocol):
    """What the interpreter needs of a world: object poses, the hand, and predicates.

    The pybullet world and the symbolic world implement it. Methods raise :class:`WorldError` only
    when the world itself broke.
    """

    def reset(self, seed: int) -> None:
        """Put the world in its initial state; ``seed`` draws any randomness of the layout."""
        ...

    def perceive(self, name: str) -> FloatArray | Outcome:
        """The pose ``T_world_obj (4, 4)`` of object ``name``, or a failed :class:`Outcome` saying why."""
        ...

    def holding(self) -> str | None:
        """The object in the hand, or None."""
        ...

    def release(self) -> None:
        """Empty the hand (open the gripper and retreat); used before a backtrack."""
        ...

    def mark(self, name: str) -> None:
        """Record the state of ``name`` before a skill (its height, for ``lifted`` and :meth:`rise_m`)."""
        ...

    def rise_m(self, name: str) -> float:
        """How far ``name`` is above its marked height, metres."""
        ...

    def evaluate(self, predicate: str, args: Sequence[str]) -> bool:
        """Whether ``predicate(args...)`` holds now (success checks and the task goal)."""
        ...

    def come_to_rest(self) -> None:
        """Let go of whatever the hand holds and wait, for a bounded (simulated) time, until nothing
        moves; called once when a run ends, before its goal is evaluated."""
        ...


class Reacher(Protocol):
    """Moves the end effector to a step's approach pose.

    The approach pose is ``T_world_obj(yaw only) · T_offset`` with ``step.approach_offset_m`` and the
    gripper face-down: :func:`runtime.reaching.approach.approach_pose` computes it, so the math lives
    in the reaching module and the interpreter stays free of it (and of its imports).
    """

    def reach(self, world: World, T_world_obj: FloatArray, step: PlanStep) -> Outcome:
        """Reach ``step``'s approach pose for its reference object, perceived at ``T_world_obj (4, 4)``."""
        ...


class SkillExecutor(Protocol):
    """Runs a step's skill from the approach pose (the embodied one drives a skill policy)."""

    def run(self, world: World, step: PlanStep) -> Outcome:
        """Execute the skill of ``step``; its success check is verified afterwards by the interpreter.

        An executor that can enforce ``step.timeout_s`` answers ``timed_out`` past it.
        """
        ...


@dataclass(frozen=True)
class Backend:
    """The three parts a run needs: a world, a reacher and a skill executor."""

    world: World
    reacher: Reacher
    executor: SkillExecutor
