"""The embedded skill policy: a scripted expert with privileged simulator state, one object-centric
controller for every skill of ``skills/libero.yaml``. It is not a learned policy and renders no pixels.

Each skill is a short list of phases (waypoints in the reference object's frame, gripper commands,
waits), planned by :func:`~runtime.interaction.phases.plan`. What it reads, all of it ground truth
from the simulator:

* every control step (:func:`~runtime.interaction.observation.build_observation`): ``T_obj_ee`` (the
  reference object's true pose when the skill began, inverted, times the end effector's true pose),
  ``T_world_ee`` (the end effector's true pose, to turn object-frame motions into world-frame delta
  actions), ``gripper`` (the finger opening from the joint states), the skill and the reference's
  category, and the extras ``reference_tip_rad`` (how far the reference object has tipped since the skill
  began, from its live true pose) and ``reference_pose_now`` (that live pose in the frame of when the
  skill began: a pick that first moved its object plans its grasp again from where it lies);
* once per skill (:func:`~runtime.interaction.trials.skill_extras` and the embodied backend's release
  spots): ``reference_crowded_xy`` (for a pick of an object lying on its side, the world direction of a
  neighbour whose bounding box, or an inner wall of the container it lies in, comes within 2 cm of its
  own: the fingers, pressed on its top, roll or tip it away from the nearest one on a finger's side
  first; ``reference_crowded_all_xy`` gives the directions to all of them, nearest first, where more
  than one is that near; for an upright can or box, one within 3 cm: the fingers close along that
  neighbour's side, or, for a box too long to grasp that way, press on its top and slide it away first),
  ``held_category`` (the category of the object the simulator's contact test finds between the
  fingers), ``held_bottom_ee_m`` (where the held object's bottom is in the end-effector frame, from its true
  pose and bounding box: how it really hangs in the hand, slipped or tilted), ``held_upright`` (whether
  the held object stands upright, from its true pose) and ``release_offset_m`` (a free spot in a
  container, computed from the container's inner box, a drawer's joint opening, the true poses and
  footprints of the objects already inside and the held object's true orientation in the hand) and
  ``release_push_m`` (for an object too tall to stand in a drawer the program closes later, where the
  closed fingers push it over once let go, from the same and the drawer's headroom);
  ``relation`` and ``offset_m`` come from the plan and the skill library;
* built in: per-category grasp, release, push and knob tables (:mod:`runtime.interaction.grasps`)
  written from the simulator's object models (sizes, grasp heights, the stove knob's position).

Its wrist image is empty (:data:`~runtime.interaction.observation.NO_IMAGE`), so masking cannot change
what it does. It answers chunks of 8 actions and re-reads the observation between chunks (closed
loop). A :class:`Noise` adds the imperfection of a learned policy: action noise on every step and an
offset of the skill's grasp or release point.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace
from functools import cache

import numpy as np

from runtime.geometry import FloatArray, log_so3

from .grasps import (
    DEFAULT_GRASP,
    GRASPS,
)
from .observation import EXTRA_REFERENCE_NOW, EXTRA_REFERENCE_TIP
from .phases import OPEN, Phase, plan, replanned_pick
from .policy import ACTION_DIM, CHUNK, Observation
from .servo import (
    ServoLimits,
    apply_step,
    servo_step,
    to_world,
    world_rotation_of_reference,
)

CONFIRM_TOL_M = 0.012
"""How near the observed pose must be to a ``confirm`` phase's target for the next phase to begin (looser
than the phase's own tolerance: it catches an arm lagging centimetres behind, not a few mm of noise)."""
CONFIRM_TOL_RAD = 0.1
TIP_GUARD_RAD = 0.25
"""How far the reference object may tip (its z axis, from where it stood when the skill began) before a
guarded phase gives up: a pick whose fingers land on the object and start pushing it over backs off
instead, so the retry finds it standing rather than knocked over."""
BACK_OFF_DZ_M = 0.08
"""How far a pick that gave up rises, straight up in the world, with the fingers open."""
REDESCENTS = 2
"""How many times a pick of a can that tipped under a finger (an axisymmetric, tip-guarded grasp) backs
off and comes down again, shifted, before it gives up: the open fingers clear a tomato sauce can by
4 mm a side, and a grasp point 6 mm off put a finger on its rim on every retry of a noisy policy."""
REDESCENT_SHIFT_M = 0.006
"""How far each such new descent moves the grasp point along the line the fingers close on, toward the
side the can tipped to: a finger on the rim lies up to the can's clearance (4-6 mm) too far in."""
REST_MOVE_M = 0.004
"""A reference that moved less than this over a chunk (0.4 s) is at rest for an ``until_rest`` hold: the
world's at-rest speed (:data:`~runtime.sim.predicates.REST_LIN_M_S`, 1 cm/s) over a chunk."""
REST_TURN_RAD = 0.06
"""The same for its turn (:data:`~runtime.sim.predicates.REST_ANG_RAD_S`, 0.15 rad/s, over a chunk)."""
BLOCKED_ABOVE_M = 0.02
"""A place whose descent stops making progress (:data:`BLOCKED_PROGRESS`) more than this far
from its release point has set the held object down on something else: a container's rim, an object
beside the spot. Nearer, it is the support itself, reached a little early (a release point planned a few
millimetres low, the arm's compliance): the descent goes on as before."""
BLOCKED_PROGRESS = 2.0 / 3.0
"""A place's descent is blocked when a chunk brought it less than this share of what it commanded
nearer its target: a free descent makes 90% and more; a can whose bottom came down on a basket's rim
made 64% in the chunk it landed (tipping 13 degrees in the hand) and 10% in the next (30 degrees).
What it commanded is what the chunk's actions sent, a noisy policy's step noise included: measured
against its clean steps, a descent at the levels that put a box or butter in a basket (5.4 and 6.2: steps
wandering 1.1-1.2 cm per axis) fell short by chance by up to 9 cm a chunk, so no allowance for that
chance let the test see a block at all, and a box let go over the basket's long wall pressed on it
until the basket flipped and threw out the cans it held."""
BLOCKED_RISE_M = 0.04
"""How far a blocked place lifts the held object (straight up in the world) before it comes down again:
clear of the rim it stood on (a basket's rim is 1 cm wide; an upright can tips off it with 2 cm more)."""
RESEAT_MIN_SHIFT_M = 0.005
"""A blocked place whose offset across the table is smaller than this has nothing to correct: it would
come down again where it was blocked, so it goes on pressing as before (the clean policy, offset 0,
never reseats: a moka pot picked lying met the table 2 cm above its planned release point)."""
RESEATS = 1
"""How many times a blocked place lifts and comes down again at its planned release point, without its
execution's offset across the table. A place offset 3.5 cm onto a basket's rim that kept pressing slid
the basket 13 cm, tipped the can out of the hand onto the table and let it roll off its edge; a second
block leaves the place pressing until its phase ends and letting go there, as before."""
GUARDED_CHUNK = 2
"""A place's guarded descent answers chunks of at most this many steps (0.1 s at 20 Hz), so that the blocked
test (:meth:`ScriptedPolicy._check_stall`) looks every tenth of a second: over a whole chunk
(:data:`~runtime.interaction.policy.CHUNK`, 0.4 s), a box whose noisy descent came down on a basket's wall
had pushed the basket 3-9 cm aside before the test saw the chunk."""


@dataclass(frozen=True)
class Noise:
    """The imperfection added to the scripted policy (a level of 0 is the clean policy).

    Attributes:
        step_m: standard deviation of the per-step translation noise, per axis, metres.
        step_rad: standard deviation of the per-step rotation noise, per axis, radians.
        offset_xy_m: standard deviation of the per-execution offset of the grasp or release point.
        offset_z_m: the same, vertically.
    """

    step_m: float = 0.0
    step_rad: float = 0.0
    offset_xy_m: float = 0.0
    offset_z_m: float = 0.0

    @staticmethod
    def at_level(level: float) -> Noise:
        """The noise of one scalar level: 1 means 2 mm / 0.01 rad per step and a 1 cm point offset."""
        if level < 0.0:
            raise ValueError(f"noise level must be non-negative, got {level}")
        return Noise(0.002 * level, 0.01 * level, 0.010 * level, 0.004 * level)


_PLACEHOLDER = re.compile(r"\{(\w+)\}")


@cache
def template_pattern(template: str) -> re.Pattern[str]:
    """The regular expression of an instruction template: each ``{name}`` stands for one or more
    characters, the rest is literal (``pick up the {obj}`` matches ``pick up the red mug``).

    Raises:
        ValueError: a brace that is not part of a ``{name}`` placeholder, or no literal text at all.
    """
    parts = _PLACEHOLDER.split(template)  # literal, name, literal, name, …, literal
    literal = parts[::2]
    if any("{" in part or "}" in part for part in literal):
        raise ValueError(f"instruction template `{template}`: a brace outside a {{name}} placeholder")
    if not "".join(literal).strip():
        raise ValueError(f"instruction template `{template}`: no literal text, it would match anything")
    return re.compile("".join(re.escape(part) if k % 2 == 0 else "(.+)" for k, part in enumerate(parts)))


def template_specificity(template: str) -> int:
    """How many literal characters a template has: of two templates an instruction fits, the one with
    more is the more specific and wins."""
    return len("".join(_PLACEHOLDER.split(template)[::2]))


@dataclass(frozen=True)
class NoiseProfile:
    """Noise that depends on the skill, as a learned policy's competence does: a level per instruction.

    Attributes:
        default: the level of an instruction the profile does not list and that fits no template.
        levels: (instruction, level) pairs; the level scales :meth:`Noise.at_level`.
        templates: (instruction template, level) pairs, a skill's level for the instructions the
            profile does not list (``pick up the {obj}``: every unlisted pick); of several templates an
            instruction fits, the most specific (:func:`template_specificity`, then the first) wins.
    """

    default: float = 0.0
    levels: tuple[tuple[str, float], ...] = ()
    templates: tuple[tuple[str, float], ...] = ()

    def level(self, instruction: str) -> float:
        """The noise level for an instruction: its listed level, else the level of the most specific
        template it fits, else the default."""
        listed = dict(self.levels).get(instruction)
        if listed is not None:
            return listed
        fits = [(t, lv) for t, lv in self.templates if template_pattern(t).fullmatch(instruction)]
        if not fits:
            return self.default
        return max(fits, key=lambda f: template_specificity(f[0]))[1]

    def noise(self, instruction: str) -> Noise:
        """The noise of one execution of ``instruction``."""
        return Noise.at_level(self.level(instruction))


class ScriptedPolicy:
    """Scripted controllers behind the :class:`~runtime.interaction.policy.SkillPolicy` protocol.

    Lifecycle: ``reset(instruction)`` forgets the plan and draws this execution's point offset; the first
    ``act`` builds the plan from the observation; each ``act`` advances it and answers up to 8 actions;
    an empty (0, 7) chunk once every phase is done.
    """

    def __init__(
        self,
        noise: Noise | NoiseProfile | None = None,
        rng: np.random.Generator | None = None,
        limits: ServoLimits | None = None,
    ) -> None:
        """Args:
        noise: the imperfection to add, the same for every skill (a :class:`Noise`) or per instruction
            (a :class:`NoiseProfile`); None for the clean policy.
        rng: random generator for the noise.
        limits: per-step motion limits.
        """
        self.profile = noise if isinstance(noise, NoiseProfile) else None
        self.noise = noise if isinstance(noise, Noise) else Noise()
        """The noise of the current execution (the profile's for its instruction, after ``reset``)."""
        self.rng = rng or np.random.default_rng(0)
        self.limits = limits or ServoLimits()
        self._phases: list[Phase] | None = None
        self._index = 0
        self._steps_in_phase = 0
        self._target_m = np.zeros(3)
        self._offset_m = np.zeros(3)
        self._push_start_m: FloatArray | None = None
        self._push_commanded_m = 0.0
        self._push_sent_m = np.zeros(3)
        self._stalled = False
        self._blocked = False
        self._push_observed = False
        self._live: FloatArray | None = None
        self._at_rest = True
        self._R_world_obj = np.eye(3)
        self._T_world_ref: FloatArray | None = None
        self._category = ""
        self._redescents = 0
        self._reseats = 0

    def reset(self, instruction: str) -> None:
        """Forget the previous execution; draw a new grasp or release offset (and, with a profile, take
        the instruction's noise)."""
        self._phases = None
        self._index = 0
        self._live = None
        self._redescents = 0
        self._reseats = 0
        if self.profile is not None:
            self.noise = self.profile.noise(instruction)
        n = self.noise
        self._offset_m = self.rng.normal(0.0, [n.offset_xy_m, n.offset_xy_m, n.offset_z_m])

    @property
    def phase(self) -> str | None:
        """The current phase's name (None before the first act and after the last phase)."""
        if self._phases is None or self._index >= len(self._phases):
            return None
        return self._phases[self._index].name

    def act(self, observation: Observation) -> FloatArray:
        """The next chunk (H <= 8, 7) for the observation; (0, 7) once the skill is done."""
        if observation.T_world_ee is None:
            raise ValueError("the scripted policy needs T_world_ee (the robot's own pose) in the observation")
        T = observation.T_obj_ee
        R_world_obj = world_rotation_of_reference(observation.T_world_ee, T)
        live = observation.extras.get(EXTRA_REFERENCE_NOW)
        before = self._live
        self._live = None if live is None else np.asarray(live, dtype=np.float64).reshape(4, 4)
        self._at_rest = before is None or self._live is None or _rested(before, self._live)
        self._R_world_obj = R_world_obj
        self._T_world_ref = observation.T_world_ee @ np.linalg.inv(T)
        self._category = observation.category
        if self._phases is None:
            self._phases = plan(observation, self._offset_m)
            self._begin(T)
        self._check_stall(T)
        self._check_blocked(T, R_world_obj)
        tip = observation.extras.get(EXTRA_REFERENCE_TIP)
        self._check_tip(T, R_world_obj, None if tip is None else float(tip))
        actions: list[FloatArray] = []
        while len(actions) < CHUNK:
            while self._index < len(self._phases) and self._finished(
                self._phases[self._index], T, not actions
            ):
                if self._phases[self._index].confirm and actions:
                    break
                self._index += 1
                self._begin(T)
            if self._index >= len(self._phases) or (actions and self._finished(self._phases[self._index], T)):
                break
            phase = self._phases[self._index]
            if phase.guard_blocked and len(actions) >= GUARDED_CHUNK:
                break
            dp, dr = servo_step(T, self._target_m, phase.R_target, self.limits, phase.speed_m)
            if phase.stall or phase.guard_blocked:
                self._push_commanded_m += float(np.linalg.norm(dp))
            T = apply_step(T, dp, dr)
            n = self.noise
            dp_noisy = dp + self.rng.normal(0.0, n.step_m, 3) if n.step_m else dp
            if phase.stall or phase.guard_blocked:
                self._push_sent_m = self._push_sent_m + dp_noisy
            dr_noisy = dr + self.rng.normal(0.0, n.step_rad, 3) if n.step_rad else dr
            actions.append(to_world(R_world_obj, dp_noisy, dr_noisy, phase.gripper))
            self._steps_in_phase += 1
        return np.array(actions, dtype=np.float64).reshape(-1, ACTION_DIM)

    def _begin(self, T_obj_ee: FloatArray) -> None:
        """Start the current phase: resolve a relative target against the pose it starts from."""
        self._steps_in_phase = 0
        self._stalled = False
        self._blocked = False
        self._push_observed = False
        self._push_start_m = None
        if self._phases is None or self._index >= len(self._phases):
            return
        phase = self._phases[self._index]
        if phase.replan:
            self._phases[self._index :] = replanned_pick(
                self._category, T_obj_ee, self._R_world_obj, self._live, self._offset_m, self._T_world_ref
            )
            self._begin(T_obj_ee)
            return
        self._target_m = phase.target_m + (T_obj_ee[:3, 3] if phase.relative else 0.0)
        if phase.stall or phase.guard_blocked:
            self._push_start_m = T_obj_ee[:3, 3].copy()
            self._push_commanded_m = 0.0
            self._push_sent_m = np.zeros(3)

    def _check_stall(self, T_obj_ee: FloatArray) -> None:
        """At a chunk boundary: has the last chunk of a push moved under a third of what it commanded
        toward its target? (A hand slipping sideways along a drawer that stopped makes no progress.)"""
        if self._push_start_m is None:
            return
        to_go = float(np.linalg.norm(self._target_m - self._push_start_m))
        moved = to_go - float(np.linalg.norm(self._target_m - T_obj_ee[:3, 3]))
        if self._push_commanded_m > 0.004 and moved < self._push_commanded_m / 3.0:
            self._stalled = True
        # Blocked: short of the progress the chunk's actions, noise included, sent it toward the target.
        # Only over a whole chunk from an observed pose: the first one starts from the in-chunk
        # prediction of where the phase began, which an arm still catching up has not reached.
        sent = to_go - float(np.linalg.norm(self._target_m - (self._push_start_m + self._push_sent_m)))
        self._blocked = self._push_observed and sent > 0.004 and moved < sent * BLOCKED_PROGRESS
        self._push_start_m = T_obj_ee[:3, 3].copy()
        self._push_observed = True
        self._push_commanded_m = 0.0
        self._push_sent_m = np.zeros(3)

    def _check_blocked(self, T_obj_ee: FloatArray, R_world_obj: FloatArray) -> None:
        """At a chunk boundary, after :meth:`_check_stall`: has a guarded descent (a place's) been
        blocked (:data:`BLOCKED_PROGRESS`) farther than :data:`BLOCKED_ABOVE_M` from its target? Then
        lift the held object :data:`BLOCKED_RISE_M`, move over the release point without the execution's
        offset across the table (its part along the world's up is kept), each move confirmed, and come
        down again (:data:`RESEATS` times; not for an offset under :data:`RESEAT_MIN_SHIFT_M`)."""
        if not self._blocked or self._phases is None or self._index >= len(self._phases):
            return
        phase = self._phases[self._index]
        if not phase.guard_blocked or self._reseats >= RESEATS:
            return
        if float(np.linalg.norm(self._target_m - T_obj_ee[:3, 3])) <= BLOCKED_ABOVE_M:
            return
        across_world = R_world_obj @ self._offset_m
        across_world[2] = 0.0
        if float(np.linalg.norm(across_world)) < RESEAT_MIN_SHIFT_M:
            return
        self._reseats += 1
        shift = R_world_obj.T @ across_world
        self._offset_m = self._offset_m - shift
        up = R_world_obj.T @ np.array([0.0, 0.0, 1.0])
        rest = [replace(ph, target_m=ph.target_m - shift) for ph in self._phases[self._index :]]
        rise = T_obj_ee[:3, 3] + up * BLOCKED_RISE_M
        over = rest[0].target_m + up * float((rise - rest[0].target_m) @ up)
        R = phase.R_target
        self._phases = [
            # Confirmed: an arm pressed on the rim lags centimetres behind its commands, and moving over
            # before it has risen drags the held object across the rim.
            Phase("blocked rise", rise, R, phase.gripper, tol_m=0.01, tol_rad=0.1, confirm=True),
            Phase("blocked over", over, R, phase.gripper, tol_m=0.006, tol_rad=0.06, confirm=True),
            *rest,
        ]
        self._index = 0
        self._begin(T_obj_ee)

    def _check_tip(self, T_obj_ee: FloatArray, R_world_obj: FloatArray, tip_rad: float | None) -> None:
        """At a chunk boundary: in a guarded phase, has the object tipped (``tip_rad``, None when the
        observation does not say)? Then back off and end the skill; a can (:meth:`_redescent_shift`)
        is left to settle and the pick is planned again from where it stands, shifted."""
        if self._phases is None or self._index >= len(self._phases) or tip_rad is None:
            return
        if not self._phases[self._index].guard_tip or tip_rad <= TIP_GUARD_RAD:
            return
        # Straight up in the world (the reference frame is the object's pose when the skill began), the
        # hand's orientation held.
        up = R_world_obj.T @ np.array([0.0, 0.0, BACK_OFF_DZ_M])
        R = T_obj_ee[:3, :3].copy()
        self._phases = [Phase("back off", up, R, OPEN, tol_m=0.015, relative=True)]
        shift = self._redescent_shift(T_obj_ee, R_world_obj)
        if shift is not None:
            self._redescents += 1
            self._offset_m = self._offset_m + shift
            self._phases += [
                Phase("back off settle", np.zeros(3), R, OPEN, hold_steps=24, relative=True),
                Phase("replan", np.zeros(3), R, OPEN, replan=True),
            ]
        self._index = 0
        self._begin(T_obj_ee)

    def _redescent_shift(self, T_obj_ee: FloatArray, R_world_obj: FloatArray) -> FloatArray | None:
        """For a can that tipped under a finger (:data:`REDESCENTS`): the grasp point's shift (3,, in the
        frame the skill began in) :data:`REDESCENT_SHIFT_M` along the line the fingers close on,
        toward the side the can tipped to (the finger came down on its rim there, the hand that far
        off its middle the other way); None when the pick gives up instead."""
        grasp = GRASPS.get(self._category, DEFAULT_GRASP)
        if not (grasp.axisymmetric and grasp.tip_guard) or self._live is None:
            return None
        if self._redescents >= REDESCENTS:
            return None
        tilt = R_world_obj @ self._live[:3, 2]
        closing = R_world_obj @ T_obj_ee[:3, 1]
        tilt[2], closing[2] = 0.0, 0.0
        if float(np.linalg.norm(closing)) < 1e-6 or abs(float(tilt @ closing)) < 1e-6:
            return None
        closing = closing / float(np.linalg.norm(closing))
        out: FloatArray = R_world_obj.T @ (np.sign(float(tilt @ closing)) * REDESCENT_SHIFT_M * closing)
        return out

    def _finished(self, phase: Phase, T_obj_ee: FloatArray, observed: bool = False) -> bool:
        """Whether ``phase`` is done at ``T_obj_ee`` (``observed``: the pose is the observation's)."""
        if self._steps_in_phase >= phase.max_steps:
            return True
        if phase.stall:
            return self._stalled
        if phase.hold_steps:
            held = self._steps_in_phase >= phase.hold_steps
            return held and (not phase.until_rest or (observed and self._at_rest))
        dist = float(np.linalg.norm(self._target_m - T_obj_ee[:3, 3]))
        angle = float(np.linalg.norm(log_so3(phase.R_target @ T_obj_ee[:3, :3].T)))
        if phase.confirm and observed:
            return dist <= max(phase.tol_m, CONFIRM_TOL_M) and angle <= max(phase.tol_rad, CONFIRM_TOL_RAD)
        return dist <= phase.tol_m and angle <= phase.tol_rad


def _rested(T_before: FloatArray, T_now: FloatArray) -> bool:
    """Whether a reference's live pose (4, 4) moved less than :data:`REST_MOVE_M` and turned less than
    :data:`REST_TURN_RAD` from ``T_before`` (one chunk earlier) to ``T_now``."""
    moved = float(np.linalg.norm(T_now[:3, 3] - T_before[:3, 3]))
    turned = float(np.linalg.norm(log_so3(T_now[:3, :3] @ T_before[:3, :3].T)))
    return moved < REST_MOVE_M and turned < REST_TURN_RAD
