"""The interpreter's :class:`~runtime.interpreter.protocols.World` over the pybullet world (oracle poses)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from runtime.interpreter.protocols import FailureKind, FloatArray, Outcome

from .retreat import Retreat

if TYPE_CHECKING:
    from runtime.sim.world import SimWorld

GOAL_SETTLE_S = 3.0
"""At the end of a run, the world is given up to this long (simulated) to come to rest before the goal
is evaluated."""
PERCEIVE_SETTLE_S = 2.0
"""A step perceives its reference object only once it is at rest, waiting at most this long (simulated):
an object let go by a backtrack's release, or pushed over by the failed attempt before a retry, is still
falling or rocking when the retry starts (a moka pot dropped from the hand rocked 17 degrees back to
upright after its pick began, its tip guard took that for a push and gave up), and a plan from its
pose in mid-motion grasps where it no longer is. Two seconds bring a dropped pot or a toppled carton to
rest; an object that rolls longer is perceived where it is then."""


class SimWorldAdapter:
    """The interpreter's :class:`World` over a :class:`SimWorld` (oracle perception, as in the paper)."""

    def __init__(self, sim: SimWorld) -> None:
        self.sim = sim

    def reset(self, seed: int) -> None:
        """Lay the scene out anew for ``seed``, robot at home."""
        self.sim.reset(seed)

    def perceive(self, name: str) -> FloatArray | Outcome:
        """The ground-truth pose of ``name`` once it is at rest (the robot holds still up to
        :data:`PERCEIVE_SETTLE_S` while it moves); an object that fell off the table is not perceived."""
        if not self.sim.at_rest(name):
            self.sim.settle(PERCEIVE_SETTLE_S, (name,))
        T = self.sim.object_pose(name)
        if not np.all(np.isfinite(T)) or T[2, 3] < -0.5:
            return Outcome.fail(FailureKind.NOT_PERCEIVED, f"`{name}` is not in view (it left the table)")
        return T

    def holding(self) -> str | None:
        """The object between the fingers, lifted off its support."""
        return self.sim.holding()

    def release(self) -> None:
        """Set down what the closed hand holds (:meth:`Retreat.set_down_closed`: lowered until it rests),
        then open the gripper and retreat. Opened where the step that failed left it, the hand dropped a
        bowl with a box in it from 18 cm: the bowl rolled off the table's near edge with the box."""
        if Retreat(self.sim, lambda: False).set_down_closed() is None:
            self.sim.release()

    def mark(self, name: str) -> None:
        """Remember ``name``'s height before the skill."""
        self.sim.mark(name)

    def rise_m(self, name: str) -> float:
        """Height of ``name`` above its mark."""
        return self.sim.rise_m(name)

    def evaluate(self, predicate: str, args: Sequence[str]) -> bool:
        """LIBERO-style geometric predicates on the simulated state."""
        return self.sim.evaluate(predicate, args)

    def come_to_rest(self) -> None:
        """Open the hand and back off (when it is closed or touches an object), then step the world with
        the robot still until every free body is at rest, for at most :data:`GOAL_SETTLE_S`."""
        if self.sim.gripper_closed or self.sim.finger_contacts():
            self.sim.release()
        self.sim.settle(GOAL_SETTLE_S)
