"""The embodied reachers: the Reaching Module run in the pybullet world, and the ``no-reaching`` ablation."""

from __future__ import annotations

import time
from typing import TYPE_CHECKING

import numpy as np

from lilo_dsl.plan import PlanStep
from runtime.interpreter.protocols import FailureKind, FloatArray, Outcome, World

from .releases import ReleaseSpots
from .retreat import Retreat
from .timings import Timings

if TYPE_CHECKING:
    from runtime.reaching.reacher import Reacher, ReachResult
    from runtime.sim.world import SimWorld

ARRIVAL_TOLERANCE_M = 0.01
BACK_OFFS = 2
"""How many times a reach that starts touching something backs 10 cm straight up and plans again."""
LIFT_HELD_M = 0.10
"""How far a reach holding an object whose start collides lifts it straight up before planning again."""
GEOMETRIC_FAILURES = ("unreachable", "collide", "joint limits")
"""Words of a reach failure that another approach (or start) can change: no free IK solution, none
within the joint limits, a start that collides."""


START_COLLIDES = "start configuration collides"
"""A reach failure's words for a start that touches something (the Reaching Module's refusal)."""
OUT_OF_REACH = "no IK solution within the joint limits"
"""A reach failure's words for a target the arm cannot get to at all (rather than only into a wall)."""
REACH_GAIN_M = 0.02
"""Where the first release spot lay out of the arm's reach, a later spot is tried only when it lies at
least this much nearer the robot's base: one a centimetre or so nearer (a spot on a bowl's top, 1.5 cm
off its middle) failed the same way every time, and each try costs two IK searches."""
OTHER_SPOT_VARIANTS = 2
"""Over a release spot after the first, a reach tries this many approach variants (the canonical one and
the quarter turn, the hand's length along either horizontal axis): the first spot's other turns
already showed what turning does, and each variant that fails costs a full IK search (about half a
second), so a hopeless reach over :data:`~runtime.embodied.release_spots.SPOT_TRIES` spots stays at a
few seconds."""
LOWERED_GAIN_M = 0.03
"""A place whose every approach over its first release spot lay out of the arm's reach tries its spots
again from a lower approach (:meth:`PlannedReacher._lowered_z`) only when that lowers the grasp frame at
least this much: face down, the Panda's reach shrinks with height above about 0.2 m (0.806 m at 15 cm,
0.800 m at 22 cm, 0.784 m at 30 cm, its IK with 400 seeds finding no more than with 31), and a place's
approach 25 cm over a bowl's origin put the hand at 30 cm."""


def geometric(message: str) -> bool:
    """Whether a reach failure's message names a geometric cause (:data:`GEOMETRIC_FAILURES`)."""
    return any(word in message for word in GEOMETRIC_FAILURES)


class PlannedReacher:
    """Reaching Module: IK → direct segment or RRT-Connect → TOPP-RA/ruckig, executed in the world."""

    def __init__(
        self, sim: SimWorld, reacher: Reacher, timings: Timings, spots: ReleaseSpots | None = None
    ) -> None:
        self.sim = sim
        self.reacher = reacher
        self.timings = timings
        self.spots = spots or ReleaseSpots(sim)
        self.retreat = Retreat(sim, self._in_contact)
        self._retreats: list[str] = []  # what the retreats of the current reach did beyond backing off

    def reach(self, world: World, T_world_obj: FloatArray, step: PlanStep) -> Outcome:
        """Plan from the current configuration to the step's approach pose and track the trajectory.

        A pick that finds the closed hand holding something (a failed pick's object, lifted with another
        it sat in) first sets it down and lets go (:meth:`Retreat.set_down_closed`), and perceives its own
        object again: opened at the approach pose, the hand dropped it from 15-25 cm.
        A ``place ... in`` a container that already holds something approaches over a free spot in it
        (beside a target: over a free spot in the side's band; where there is none and the nominal
        release lies over the table's edge, the reach fails at once, unreachable, still holding the
        object). When the approach fails for its
        geometry (no IK solution is free or within the limits, or the start collides), the reach tries
        what can change that before it answers: the approach turned about the vertical
        (:data:`~runtime.reaching.approach.APPROACH_TURNS_RAD`); holding an object whose start
        collides, a lift straight up first; and for a place, the next release spots the step's check
        also accepts (:meth:`ReleaseSpots.candidates`, at most
        :data:`~runtime.embodied.release_spots.SPOT_TRIES` in all), each with the first
        :data:`OTHER_SPOT_VARIANTS` approaches; where the first spot lay out of the arm's reach
        (:data:`OUT_OF_REACH` for every approach), only the spots :data:`REACH_GAIN_M` nearer the robot's
        base; for a place or stack whose every approach over its first spot lay out of the arm's reach,
        each spot again from a lower approach (:meth:`_lowered_z`, the first :data:`OTHER_SPOT_VARIANTS`
        approaches each); for a pick whose every approach over its object lay out of the arm's reach, the
        approach pitched toward the object, the hand across the line from the base, then along it
        (:func:`~runtime.reaching.approach.pitched_variants`,
        :meth:`_may_pitch`). The spot the reach went over is the one the release uses
        (:meth:`ReleaseSpots.keep`). A success that needed a variant or another spot says which in its
        ``note`` (the trace keeps it); a failure says what each variant over the first spot hit, and
        what the first approach over each other spot hit.
        """
        from runtime.interaction.grasps import approach_offset_m
        from runtime.reaching.approach import approach_pose, approach_variants, pitched_variants
        from runtime.reaching.reacher import ReachFailure

        self._retreats = []
        if step.skill == "pick" and step.reference is not None:
            put = self.retreat.set_down_closed()
            if put is not None:
                # The object moved with the hand: where it rests now is where the pick goes.
                self._retreats.append(f"`{put}` was in the closed hand: set it down and let go")
                seen = world.perceive(step.reference)
                if isinstance(seen, Outcome):
                    return seen
                T_world_obj = seen
        category = self.sim.category(step.reference) if step.reference is not None else ""
        offset_m = approach_offset_m(
            step.params.get("relation"), category, T_world_obj, step.approach_offset_m
        )
        T_world_nominal = approach_pose(T_world_obj, offset_m)
        R_arrive = self._arrival(step, T_world_obj, T_world_nominal[:3, :3])
        T_world_nominal[:3, :3] = R_arrive
        t0 = time.perf_counter()
        spots = self.spots.candidates(step, T_world_nominal[:3, :3])
        if not spots:
            self.spots.keep(step, None)
            if self.spots.no_room is not None:  # a surface that carries others: coming down would push them
                return Outcome.fail(FailureKind.SKILL_FAILED, self.spots.no_room, "reach")
            where = f"{step.params.get('relation')} `{step.reference}`"
            why = f"no release spot {where} keeps the held object on the table"
            return Outcome.fail(FailureKind.UNREACHABLE, why, "reach")
        if self.sim.holding() is None and self.sim.finger_contacts():
            # A failed grasp can leave the object against (or wedged between) the open fingers: lift
            # straight off it first (parting it from the hand if it hangs on it), or the reach drags it
            # along (off the table, at worst).
            self._retreat()
        first: list[str] = []  # what each variant hit over the first spot
        missed: list[str] = []  # what the canonical approach hit over each later spot
        first_radius = 0.0
        for spot in spots:
            T_world_target = self._over(T_world_obj, offset_m, spot, R_arrive)
            radius = float(np.hypot(T_world_target[0, 3], T_world_target[1, 3]))
            variants = approach_variants(T_world_target)
            if spot is spots[0]:
                first_radius = radius
            elif all(OUT_OF_REACH in why for why in first) and radius > first_radius - REACH_GAIN_M:
                continue  # out of the arm's reach: a spot not nearer its base is no better
            else:
                variants = variants[:OTHER_SPOT_VARIANTS]
            tried: list[str] = []
            for turn, T_variant in variants:
                result = self._plan(T_variant)
                if result.ok or not geometric(result.message):
                    break
                tried.append(f"turned {np.degrees(turn):+.0f}°: {result.message}" if turn else result.message)
            if spot is spots[0]:
                first = tried
            if result.ok or not geometric(result.message):
                break
            if spot is not spots[0]:
                missed.append(f"{self._moved_cm(spots[0], spot):.1f} cm: {tried[0]}")
        lowered = None
        low_missed: list[str] = []  # what the lowered canonical approach hit over each spot
        if (
            not result.ok
            and geometric(result.message)
            and first
            and all(OUT_OF_REACH in why for why in first)
        ):
            lowered = self._lowered_z(step, float(T_world_nominal[2, 3]))
        low_z = lowered
        if lowered is not None:
            for spot in spots:
                T_world_target = self._over(T_world_obj, offset_m, spot, R_arrive)
                T_world_target[2, 3] = lowered
                tried = []
                for turn, T_variant in approach_variants(T_world_target)[:OTHER_SPOT_VARIANTS]:
                    result = self._plan(T_variant)
                    if result.ok or not geometric(result.message):
                        break
                    tried.append(
                        f"turned {np.degrees(turn):+.0f}°: {result.message}" if turn else result.message
                    )
                if result.ok or not geometric(result.message):
                    break
                low_missed.append(f"{self._moved_cm(spots[0], spot):.1f} cm: {tried[0]}")
            if not result.ok:
                lowered = None
        pitch, pitch_turn = 0.0, 0.0
        if not result.ok and self._may_pitch(step, first):
            for pitch, pitch_turn, T_variant in pitched_variants(T_world_nominal):
                result = self._plan(T_variant)
                if result.ok or not geometric(result.message):
                    break
                first.append(f"{self._pitched_words(pitch, pitch_turn)}: {result.message}")
        self.spots.keep(step, spot if result.ok else spots[0])
        self.timings.reach_plan_s += time.perf_counter() - t0
        self.timings.reaches += 1
        if not result.ok or result.trajectory is None:
            unreachable = result.failure is ReachFailure.UNREACHABLE
            kind = FailureKind.UNREACHABLE if unreachable else FailureKind.NO_PATH
            message = result.message
            if len(first) > 1:
                message = "every approach variant failed: " + "; ".join(first)
            if missed:
                message += f"; over {len(missed)} other release spot(s) too, moved " + "; ".join(missed)
            if low_missed:
                message += (
                    f"; lowered to {(low_z or 0.0) * 100:.0f} cm over {len(low_missed)} spot(s), moved "
                    + "; ".join(low_missed)
                )
            if self._retreats:
                message += "; retreats: " + "; ".join(self._retreats)
            return Outcome.fail(kind, message, "reach")
        T_world_target = T_variant
        t1 = time.perf_counter()
        traj = result.trajectory
        if len(traj.t_s) > 1:
            self.sim.execute_joint_trajectory(traj.t_s, traj.q_rad)
        self.timings.reach_move_s += time.perf_counter() - t1
        error = float(np.linalg.norm(self.sim.ee_pose()[:3, 3] - T_world_target[:3, 3]))
        if error > ARRIVAL_TOLERANCE_M:
            if self._in_contact():
                self.sim.release()
                why = f"the arm was stopped {error * 100:.1f} cm short by a contact"
            else:
                why = f"the arm stopped {error * 100:.1f} cm short of the approach pose"
            return Outcome.fail(FailureKind.NO_PATH, why, "reach")
        notes = []
        if lowered is not None:
            notes.append(
                f"reach: approach lowered to {lowered * 100:.0f} cm, release spot moved "
                f"{self._moved_cm(spots[0], spot):.1f} cm (the first one: {first[0]})"
            )
        elif spot is not spots[0]:
            also = f"; {len(missed)} more missed" if missed else ""
            notes.append(
                f"reach: release spot moved {self._moved_cm(spots[0], spot):.1f} cm "
                f"(the first one: {first[0]}{also})"
            )
        if self._retreats:
            notes.append("reach: retreated to a free start (" + "; ".join(self._retreats) + ")")
        if pitch:
            notes.append(f"reach: approach {self._pitched_words(pitch, pitch_turn)} (face down: {first[0]})")
        elif tried:
            notes.append(f"reach: approach turned {np.degrees(turn):+.0f}° (the canonical one: {tried[0]})")
        if notes:
            return Outcome.success("reach", result.message, "; ".join(notes))
        return Outcome.success("reach", result.message)

    def _arrival(self, step: PlanStep, T_world_obj: FloatArray, R_world_approach: FloatArray) -> FloatArray:
        """The orientation (3, 3) the approach arrives at: for a place, turned as its release turns the
        hand (:func:`~runtime.interaction.grasps.approach_rotation`, from how the held object stands in
        the hand); else the face-down ``R_world_approach``."""
        from runtime.interaction.grasps import approach_rotation, upright

        held = self.sim.holding()
        if step.skill != "place" or held is None:
            return R_world_approach
        held_upright = upright(self.sim.object_pose(held)[:3, :3])
        relation = step.params.get("relation")
        return approach_rotation(relation, R_world_approach, T_world_obj[:3, :3], held_upright)

    @staticmethod
    def _over(
        T_world_obj: FloatArray,
        offset_m: tuple[float, float, float],
        spot: FloatArray | None,
        R_world_ee: FloatArray,
    ) -> FloatArray:
        """The approach pose ``(4, 4)`` (a new array) over a release spot (None: the nominal release),
        the hand at ``R_world_ee`` (3, 3)."""
        from runtime.reaching.approach import approach_pose

        shift = np.zeros(3) if spot is None else np.asarray(spot, dtype=np.float64)
        out = approach_pose(T_world_obj, tuple(np.asarray(offset_m) + shift))
        out[:3, :3] = R_world_ee
        return out

    def _lowered_z(self, step: PlanStep, approach_z_m: float) -> float | None:
        """The lower approach height (world z of the grasp frame) a place or stack holding an object
        tries once every approach over its first spot lay out of the arm's reach: the held object's
        bottom :data:`~runtime.interaction.phases.PREGRASP_DZ_M` over the target's top, where the scripted
        place's descent starts anyway (its transit is the higher of the arrival and the release point
        plus that); the reach checks the held object against the target on the way. None for another
        skill, an empty hand, or where that lowers the approach less than :data:`LOWERED_GAIN_M`."""
        from runtime.interaction.phases import PREGRASP_DZ_M

        held = self.sim.holding()
        if step.skill not in ("place", "stack") or held is None or step.reference is None:
            return None
        _, target_hi = self.sim.object_aabb(step.reference)
        held_lo, _ = self.sim.object_aabb(held)
        drop = float(self.sim.ee_pose()[2, 3] - held_lo[2])  # the grasp frame over the held bottom
        z = float(target_hi[2]) + PREGRASP_DZ_M + drop
        return z if z <= approach_z_m - LOWERED_GAIN_M else None

    def _may_pitch(self, step: PlanStep, first: list[str]) -> bool:
        """Whether a reach whose face-down approaches failed as ``first`` says tries them pitched
        (:func:`~runtime.reaching.approach.pitched_variants`): a pick, the hand empty, every face-down
        variant out of the arm's reach (:data:`OUT_OF_REACH`; one that collides is not helped by tilting
        the hand). The scripted pick grasps at the pitch it arrives with; a held object would tilt."""
        return (
            step.skill == "pick"
            and self.sim.holding() is None
            and bool(first)
            and all(OUT_OF_REACH in why for why in first)
        )

    @staticmethod
    def _pitched_words(pitch: float, turn: float) -> str:
        """How a pitched approach is named in notes and messages: ``pitched 20°``, and ``, turned +90°``
        where the hand was turned about its axis (:data:`~runtime.reaching.approach.PITCH_TURNS_RAD`)."""
        words = f"pitched {np.degrees(pitch):.0f}°"
        return f"{words}, turned {np.degrees(turn):+.0f}°" if turn else words

    @staticmethod
    def _moved_cm(first: FloatArray | None, spot: FloatArray | None) -> float:
        """How far (cm, in the horizontal) ``spot`` lies from ``first`` (None: the nominal release)."""
        a = np.zeros(2) if first is None else np.asarray(first, dtype=np.float64)[:2]
        b = np.zeros(2) if spot is None else np.asarray(spot, dtype=np.float64)[:2]
        return float(np.hypot(*(b - a))) * 100.0

    def _plan(self, T_world_target: FloatArray) -> ReachResult:
        """One reach plan to ``T_world_target``, backing off a contact at the start first (an empty
        hand: 10 cm up, parting it from an object that hangs on it, up to :data:`BACK_OFFS` times
        (:class:`~runtime.embodied.retreat.Retreat`); holding: the object lifted :data:`LIFT_HELD_M`).
        A start that still touches the scene after that is left for the nearest free configuration
        (:meth:`Reacher.reach`'s ``escape_contact``) where a plan from there arrives: a hand a failed pick
        left tilted under a cabinet's front, or holding a bowl with another nested in it that touches a
        finger, stayed in contact through every straight rise, and every reach of the step refused the
        same start. Where that plan fails too, the start's refusal stands (the next approach variant
        backs off again)."""
        result = self.reacher.reach(self.sim.joint_positions(), T_world_target, held=self.sim.holding())
        if not result.ok and self.sim.holding() is not None and self._in_contact():
            # The held object (or the arm) touches something where the last skill left it: lift it
            # straight up, still holding, and plan from there.
            self.sim.lift_holding(LIFT_HELD_M)
            result = self.reacher.reach(self.sim.joint_positions(), T_world_target, held=self.sim.holding())
        for _ in range(BACK_OFFS):
            if result.ok or self.sim.holding() is not None or not self._in_contact():
                break
            # A failed grasp or place can leave the fingers touching the object: back straight off
            # (again, while something still touches; parting an object that hangs on the open hand from
            # it), and plan again.
            self._retreat()
            result = self.reacher.reach(self.sim.joint_positions(), T_world_target, held=None)
        if not result.ok and START_COLLIDES in result.message:
            escaped = self.reacher.reach(
                self.sim.joint_positions(), T_world_target, held=self.sim.holding(), escape_contact=True
            )
            if escaped.ok:
                self._retreats.append(f"{result.message}: left for the nearest free configuration")
                return escaped
        return result

    def _retreat(self) -> None:
        """Back the empty hand off to a free start (:meth:`Retreat.free_start`); keep what it did beyond
        backing straight up for the reach's note."""
        freed = self.retreat.free_start()
        if freed.note:
            self._retreats.append(freed.note)

    def _in_contact(self) -> bool:
        """Whether the arm, or the object it holds, touches something as it stands (the collision
        checker's view, the held object attached as :meth:`Reacher.reach` attaches it). Unattached, the
        fingers touch what they hold: every failed plan of a held object lifted it another
        :data:`LIFT_HELD_M` (a mug from 0.2 to 0.5 m over one place's variants), and an arm stopped short
        while holding let go."""
        held = self.sim.holding()
        checker = self.reacher.checker
        if held is not None:
            checker.attach(held)
        try:
            return checker.explain(self.sim.joint_positions()) is not None
        finally:
            if held is not None:
                checker.detach()


class StayReacher:
    """The ``no-reaching`` ablation: the policy starts wherever the previous skill ended."""

    def reach(self, world: World, T_world_obj: FloatArray, step: PlanStep) -> Outcome:
        """Do not move."""
        return Outcome.success("reach", "reaching disabled (ablation)")
