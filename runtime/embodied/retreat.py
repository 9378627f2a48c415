"""Retreat to a free start: the moves a reach makes when its start touches the scene with the hand empty.

The Reaching Module refuses a start that touches the scene; its caller backs off and plans again. The
plain back-off opens the fingers and rises straight up (:meth:`SimWorld.release`). That frees the hand
from an object it only touches, but not from one that hangs on the open hand: a mug is 8 cm across its
wall's flats and 8.4 cm across the corners of its ten-sided ring, and the hand opens 8 cm (pressed, 8.2
to 8.5), so a mug left between the open fingers (a failed place or pick) jams there, and so can a bowl
by its rim or a box wedged against a finger. Every straight rise then carries the
object along, and every plan from there refuses the same start.

:meth:`Retreat.free_start` backs off as before, and when an object touching the fingers rose with the
hand, it sets the object down (lowering until it rests) and tries, in turn, what can part it from the
hand: closing the fingers, rising closed and opening them there (a body jammed between the open fingers
is let go of; one then caught between them falls back onto its support from the rise), then sliding the
open fingers off it sideways, across their closing axis (where a round body narrows at once), toward the
table's middle; :data:`SHED_ROUNDS` rounds of the two, as a move that fails leaves the object sitting
differently. After each move it asks whether the start is free. What it did is said in its answer, for
the reach's note in the trace.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from runtime.sim.world import SimWorld

BACK_OFF_M = 0.10
"""How far the plain back-off rises (:meth:`SimWorld.release`: four 2.5 cm steps)."""
CARRIED_FRACTION = 0.5
"""An object touching the fingers whose height rose by at least this fraction of a back-off went up with
the hand (it hangs on it); one merely touched stays where it was."""
SET_DOWN_STEP_M = 0.01
"""Descent per control step while setting a hanging object down: 1 cm at 20 Hz (0.2 m/s) lands a mug
without a bounce."""
SET_DOWN_MAX_M = 0.5
"""Longest descent while setting a hanging object down: two failed reaches' back-offs and a pick's lift
(about 0.4 m) above the table, with room to spare."""
RESTED_FRACTION = 0.3
"""A descent step over which the object (or the hand) went down less than this fraction of the step
ends the set-down: the object rests on something (or the hand is stopped)."""
SHED_ROUNDS = 2
"""Rounds of the two parting moves (close, slide) tried on a hanging object: which one frees the hand
depends on how the object sits in it, and a move that fails leaves it sitting differently."""
SLIDE_STEP_M = 0.01
"""Sideways step of the open fingers sliding off a set-down object."""
SLIDE_MAX_M = 0.12
"""Longest slide: the fingers (2 cm wide) clear a round body 8 cm across (a mug) after 5 cm and the
widest graspable (a bowl, 12.5 cm) after 7.5 cm; the slide stops a step after the fingers part from it."""


@dataclass(frozen=True)
class Freed:
    """What :meth:`Retreat.free_start` did.

    Attributes:
        free: whether the start is free now.
        note: the moves beyond the plain back-off, for the trace ("" when the plain back-off did).
    """

    free: bool
    note: str = ""


class Retreat:
    """The back-off of an empty hand whose start touches the scene.

    Args:
        sim: the world.
        in_contact: whether the arm, as it stands, touches something (the collision checker's view).
    """

    def __init__(self, sim: SimWorld, in_contact: Callable[[], bool]) -> None:
        self.sim = sim
        self.in_contact = in_contact

    def free_start(self) -> Freed:
        """Back off straight up; when an object touching the fingers went up with the hand, set it down
        and part it from the hand (sliding off, then closing and rising closed) until the start is free."""
        touched = self.sim.finger_contacts()
        before = {name: self._z(name) for name in touched}
        self.sim.release()
        if not self.in_contact():
            return Freed(True)
        hanging = [
            name
            for name in touched
            if name in self.sim.finger_contacts()
            and self._z(name) - before[name] >= CARRIED_FRACTION * BACK_OFF_M
        ]
        if not hanging:
            return Freed(False)
        name = hanging[0]
        moves = 0
        for _ in range(SHED_ROUNDS):
            for move, label in (
                (self._close_off, "closed the fingers, rose and opened them"),
                (self._slide_off, "slid the open fingers off it"),
            ):
                self._set_down(name)
                move(name)
                moves += 1
                if not self.in_contact():
                    return Freed(
                        True, f"`{name}` hung on the open hand: set it down and {label} (move {moves})"
                    )
        return Freed(
            False,
            f"`{name}` hung on the open hand: set down and parted from it {moves} times, still touching",
        )

    def set_down_closed(self) -> str | None:
        """Lower the closed hand until the object it holds (:meth:`SimWorld.holding`: between the
        fingers, lifted off its support) rests on something (or the hand is stopped), then open it and
        back off (:meth:`SimWorld.release`); the object's name, or None (and nothing moves) when the hand
        is open or holds nothing: closed fingers merely touching an object that rests are not pressed
        down onto it.

        A pick that failed its check can leave its object in the closed hand, lifted with another it
        sat in (a can in a bowl): the next pick carried it to its approach pose and opened the hand
        there, 15-25 cm over the table, and the can fell and rolled off the table's near edge."""
        held = self.sim.holding()
        if not self.sim.gripper_closed or held is None:
            return None
        self._set_down(held, closed=True)
        self.sim.release()
        return held

    def _z(self, name: str) -> float:
        return float(self.sim.object_pose(name)[2, 3])

    def _set_down(self, name: str, closed: bool = False) -> None:
        """Lower the hand, open (``name`` hanging on it) or ``closed`` (``name`` in it), until ``name``
        rests on something or the hand is stopped."""
        went = 0.0
        while went < SET_DOWN_MAX_M:
            z_obj, z_hand = self._z(name), float(self.sim.ee_pose()[2, 3])
            self.sim.apply_action([0.0, 0.0, -SET_DOWN_STEP_M, 0.0, 0.0, 0.0, 1.0 if closed else -1.0])
            went += SET_DOWN_STEP_M
            fell = z_obj - self._z(name)
            lowered = z_hand - float(self.sim.ee_pose()[2, 3])
            if min(fell, lowered) < RESTED_FRACTION * SET_DOWN_STEP_M:
                break

    def _slide_off(self, name: str) -> None:
        """Slide the open hand sideways, across the fingers' closing axis and toward the table's middle, until
        the fingers part from ``name`` (a step more), then rise :data:`BACK_OFF_M`."""
        direction = self._across_fingers()
        went = 0.0
        while went < SLIDE_MAX_M and name in self.sim.finger_contacts():
            self.sim.apply_action([*(SLIDE_STEP_M * direction), 0.0, 0.0, 0.0, -1.0])
            went += SLIDE_STEP_M
        self.sim.apply_action([*(SLIDE_STEP_M * direction), 0.0, 0.0, 0.0, -1.0])
        self._rise(closed=False)

    def _close_off(self, name: str) -> None:
        """Close the fingers, rise :data:`BACK_OFF_M` closed, and open them there."""
        self.sim.set_gripper(True)
        self._rise(closed=True)
        self.sim.set_gripper(False)

    def _rise(self, closed: bool) -> None:
        steps = int(np.ceil(BACK_OFF_M / 0.025))
        for _ in range(steps):
            self.sim.apply_action([0.0, 0.0, BACK_OFF_M / steps, 0.0, 0.0, 0.0, 1.0 if closed else -1.0])

    def _across_fingers(self) -> np.ndarray:
        """The horizontal unit vector across the fingers' closing axis (the hand's y), pointing toward the
        table's middle (toward the robot's base, an object dragged along went off the table's edge)."""
        from runtime.sim.bodies import TABLE_CENTRE_M

        T_hand = self.sim.hand_pose()
        y = T_hand[:3, 1]
        d = np.array([-y[1], y[0], 0.0])
        n = float(np.linalg.norm(d))
        if n < 1e-6:  # the fingers close vertically: slide along the hand's x, flattened
            d = np.array([T_hand[0, 0], T_hand[1, 0], 0.0])
            n = float(np.linalg.norm(d))
        d /= max(n, 1e-9)
        if float(d[:2] @ (np.asarray(TABLE_CENTRE_M) - T_hand[:2, 3])) < 0.0:
            d = -d
        return d
