"""Atomic-skill trials in the simulated world: set a skill up, start at its approach pose, run, verify.

A trial resets the scene, runs the skill's setup (for a place: the pick that puts the object in the
hand) with the clean scripted policy, brings the end effector to the canonical approach pose (or a
perturbed one, ``T_init = T_approach · exp(ξ^)``), runs the policy under test through
:func:`~runtime.interaction.runner.run_skill`, and checks the skill's success conditions with the
world's predicates. Used by ``benchmarks/bench_skills.py`` and the simulator tests.
"""

from __future__ import annotations

import re
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Protocol

import numpy as np

from lilo_dsl.check import check_text
from lilo_dsl.plan import PlanStep
from lilo_dsl.skills import load_library
from lilo_dsl.worlds import shipped_library, shipped_scene
from runtime.geometry import FloatArray, log_so3, se3_exp
from runtime.reaching.approach import approach_pose, yaw_twins
from runtime.reaching.sampler import perturbation_covariance

from .grasps import (
    DEFAULT_GRASP,
    GRASPS,
    GRIPPER_OPEN_M,
    KNOBS,
    RIM_CLOSED_M,
    RIM_FROM_BASE_M,
    RIM_RAISES_M,
    RIM_ROOM_M,
    RIM_SIDES,
    approach_offset_m,
    approach_rotation,
    is_box,
    lies_on_its_side,
    open_hand_boxes,
    upright,
)
from .phases import (
    EXTRA_CROWDED,
    EXTRA_CROWDED_ALL,
    EXTRA_HELD,
    EXTRA_HELD_AXIS,
    EXTRA_HELD_BOTTOM,
    EXTRA_HELD_UPRIGHT,
    EXTRA_KNOB,
    EXTRA_RELATION,
    EXTRA_RIM,
    PREGRASP_DZ_M,
)
from .policy import SkillPolicy
from .runner import SkillResult, run_skill
from .scripted import ScriptedPolicy
from .servo import face_down

if TYPE_CHECKING:
    from runtime.sim import SimWorld

MAX_STEPS = 300
"""The step budget of one skill execution (15 s at 20 Hz)."""
_IK_TOL_M = 0.003
_IK_TOL_RAD = 0.02
CROWD_GAP_M = 0.02
"""A pick's reference counts as crowded by a neighbour whose bounding box comes this close to its own
beside it (a finger, 1.5 cm thick, does not fit between them)."""
UPRIGHT_CROWD_GAP_M = 0.03
"""The same for an upright can or box, whose grasp can turn to close along the neighbour's side (a box
too long for that is nudged away first): a finger going down between them needs its 2-2.7 cm
(:data:`~runtime.interaction.grasps.FINGER_OUT_M`) and room to spare, or it pushes the can over or lands on
the neighbour."""


@dataclass(frozen=True)
class SkillCase:
    """One benchmark skill: its id, title, scene, and the resolved setup steps and skill step."""

    id: str
    title: str
    scene: str
    setup: tuple[PlanStep, ...]
    step: PlanStep


@dataclass(frozen=True)
class Perturbation:
    """A start-pose perturbation of fixed size in a random direction: ``|v| = pos_m``, ``|ω| = rot_rad``."""

    pos_m: float = 0.02
    rot_rad: float = float(np.deg2rad(5.0))

    def sample(self, rng: np.random.Generator) -> FloatArray:
        """A twist ξ (6,) = (v (m), ω (rad)) in the approach frame."""
        v, w = rng.normal(size=3), rng.normal(size=3)
        return np.concatenate([self.pos_m * v / np.linalg.norm(v), self.rot_rad * w / np.linalg.norm(w)])


@dataclass(frozen=True)
class GaussianPerturbation:
    """The paper's start-pose perturbation ``ξ ~ N(0, Σ)``, ``Σ = diag(σ_pos² I₃, σ_rot² I₃)``.

    Attributes:
        sigma_pos_m: standard deviation of each translation component, metres.
        sigma_rot_rad: standard deviation of each rotation component, radians.
    """

    sigma_pos_m: float = 0.015
    sigma_rot_rad: float = float(np.deg2rad(3.0))

    def sample(self, rng: np.random.Generator) -> FloatArray:
        """A twist ξ (6,) = (v (m), ω (rad)) in the approach frame."""
        Sigma = perturbation_covariance(self.sigma_pos_m, self.sigma_rot_rad)
        out: FloatArray = rng.multivariate_normal(np.zeros(6), Sigma, method="eigh")
        return out


class StartPerturbation(Protocol):
    """Draws the twist of a start pose ``T_approach · exp(ξ^)``."""

    def sample(self, rng: np.random.Generator) -> FloatArray:
        """A twist ξ (6,) = (v (m), ω (rad)) in the approach frame."""
        ...


class SkillRecorder(Protocol):
    """Observes a trial's skill execution (not its setup): once at the start, then at every step."""

    def begin(self, world: SimWorld, step: PlanStep) -> None:
        """The skill is about to start from its start pose in ``world``."""
        ...

    def record(self, action: FloatArray) -> None:
        """``action`` (7,) is about to be applied."""
        ...


@dataclass(frozen=True)
class TrialOutcome:
    """The result of one trial.

    Attributes:
        success: every success check of the skill held.
        failed: the first check that did not hold (``on(mug_1, plate_1)``), or why the trial did not run.
        result: the skill execution (None when the setup failed).
        wall_s: wall-clock time of the whole trial.
    """

    success: bool
    failed: str | None
    result: SkillResult | None
    wall_s: float


_CALL = re.compile(r"\s*\w+\s*\(.*\)\s*")


def load_cases(library: Path | None = None, scenes: Path | None = None) -> list[SkillCase]:
    """The benchmark skills of a library's ``catalogue``, resolved against their scenes by the checker.

    Args:
        library: the skill library (default: the shipped ``libero``).
        scenes: the directory of scene manifests (default: the shipped scenes).

    Raises:
        ValueError: a catalogue entry does not check clean (its text and the diagnostics say why).
    """
    library = library or shipped_library("libero")
    cases = []
    for sid, entry in load_library(library).catalogue.items():
        scene_path = (scenes / f"{entry.scene}.yaml") if scenes else shipped_scene(entry.scene)
        calls = [c for c in (entry.setup, entry.call) if c]
        if not all(_CALL.fullmatch(c) for c in calls):
            raise ValueError(f"catalogue {sid}: `{' -> '.join(calls)}` is not a chain of calls")
        result = check_text(
            " -> ".join(calls), f"<catalogue {sid}>", scene_path=scene_path, skills_path=library
        )
        if result.plan is None:
            problems = "; ".join(d.message for d in result.diagnostics)
            raise ValueError(f"catalogue {sid} does not check against {scene_path}: {problems}")
        steps = result.plan.steps
        cases.append(SkillCase(sid, entry.title, entry.scene, tuple(steps[:-1]), steps[-1]))
    return cases


def _reference(step: PlanStep) -> str:
    if step.reference is None:
        raise ValueError(f"step `{step.text}` has no reference object")
    return step.reference


def approach_of(world: SimWorld, step: PlanStep) -> FloatArray:
    """The canonical approach pose (4, 4) of a step, of the yaw twins the one nearer the robot's heading;
    a place's turned as its release turns the hand (:func:`~runtime.interaction.grasps.approach_rotation`)."""
    T_world_obj = world.object_pose(_reference(step))
    relation = step.params.get("relation")
    T = approach_pose(
        T_world_obj,
        approach_offset_m(relation, world.category(_reference(step)), T_world_obj, step.approach_offset_m),
    )
    held = step.hand_before
    if step.skill == "place" and held is not None:
        held_upright = upright(world.object_pose(held)[:3, :3])
        T[:3, :3] = approach_rotation(relation, T[:3, :3], T_world_obj[:3, :3], held_upright)
    T_ee = world.ee_pose()
    heading = np.arctan2(T_ee[1, 0], T_ee[0, 0])  # a face-down frame's heading is its x axis's
    twins = yaw_twins(T)
    costs = [abs(np.angle(np.exp(1j * (np.arctan2(t[1, 0], t[0, 0]) - heading)))) for t in twins]
    out: FloatArray = twins[int(np.argmin(costs))]
    return out


def teleport_to(world: SimWorld, T_world_ee: FloatArray, gripper_closed: bool = False) -> bool:
    """Put the arm at rest at an end-effector pose by iterated IK; whether it got within 3 mm / 1°.

    IK starts from the current configuration, then, if that fails, from a few random ones.
    """
    rng = np.random.default_rng(0)
    q_now = world.joint_positions()
    for attempt in range(4):
        if attempt:
            q_now = q_now + rng.normal(0.0, 0.5, 7)
            world.set_robot_joints(q_now, gripper_closed=gripper_closed)
        for _ in range(6):
            world.set_robot_joints(world.ik(T_world_ee), gripper_closed=gripper_closed)
            pos, rot = _pose_error(world.ee_pose(), T_world_ee)
            if pos <= _IK_TOL_M and rot <= _IK_TOL_RAD:
                return True
    return False


def carry_to(world: SimWorld, T_world_ee: FloatArray, max_step_m: float = 0.02) -> None:
    """Move the end effector, gripper closed, up to a safe height, across, and down to a pose."""
    T_now = world.ee_pose()
    high = max(T_now[2, 3], T_world_ee[2, 3])
    waypoints = [(T_now[:3, 3].copy(), T_now[:3, :3])]
    waypoints[0][0][2] = high
    above = T_world_ee[:3, 3].copy()
    above[2] = high
    waypoints += [(above, T_world_ee[:3, :3]), (T_world_ee[:3, 3], T_world_ee[:3, :3])]
    for p_goal, R_goal in waypoints:
        for _ in range(200):
            T_now = world.ee_pose()
            dp = p_goal - T_now[:3, 3]
            dr = log_so3(R_goal @ T_now[:3, :3].T)
            if np.linalg.norm(dp) < 0.002 and np.linalg.norm(dr) < 0.01:
                break
            dp *= min(1.0, max_step_m / max(float(np.linalg.norm(dp)), 1e-9))
            dr *= min(1.0, 0.1 / max(float(np.linalg.norm(dr)), 1e-9))
            world.apply_action(np.concatenate([dp, dr, [1.0]]))


def _pose_error(T_a: FloatArray, T_b: FloatArray) -> tuple[float, float]:
    return float(np.linalg.norm(T_a[:3, 3] - T_b[:3, 3])), float(
        np.linalg.norm(log_so3(T_a[:3, :3] @ T_b[:3, :3].T))
    )


def crowded_from(
    world: SimWorld, name: str, gap_m: float = CROWD_GAP_M, above_m: float = 0.0
) -> FloatArray | None:
    """The world direction (2,) from ``name`` to its nearest neighbour beside it
    (:func:`crowded_neighbours`); None when nothing comes within ``gap_m``."""
    near = crowded_neighbours(world, name, gap_m, above_m)
    return near[0] if near else None


def crowded_neighbours(
    world: SimWorld, name: str, gap_m: float = CROWD_GAP_M, above_m: float = 0.0
) -> list[FloatArray]:
    """The world directions (2,) from ``name`` to every neighbour beside it, nearest first: each whose
    bounding box comes within ``gap_m`` of its own at the same height (a wall it lies against), its top
    more than ``above_m`` above ``name``'s bottom, and, when it lies in a container, that container's
    nearest inner wall where it comes that near (:func:`_inner_wall_near`). A container around it is
    not a neighbour beside it; its inner walls are."""
    lo, hi = world.object_aabb(name)
    centre = (lo[:2] + hi[:2]) / 2.0
    found: list[tuple[float, FloatArray]] = []
    for other in world.object_names():
        if other == name or other == world.holding():
            continue
        o_lo, o_hi = world.object_aabb(other)
        if o_lo[2] >= hi[2] or o_hi[2] <= lo[2] + above_m:
            continue
        if np.all((o_lo[:2] <= centre) & (centre <= o_hi[:2])):
            wall = _inner_wall_near(world, name, other, gap_m)
            if wall is not None:
                found.append(wall)
            continue
        gap = np.maximum(np.maximum(o_lo[:2] - hi[:2], lo[:2] - o_hi[:2]), 0.0)
        if float(gap.max()) > gap_m:
            continue
        nearest = np.clip(centre, o_lo[:2], o_hi[:2]) - centre
        if np.linalg.norm(nearest) > 1e-6:
            found.append((float(gap.max()), nearest / np.linalg.norm(nearest)))
    found.sort(key=lambda f: f[0])
    return [direction for _, direction in found]


def _inner_wall_near(
    world: SimWorld, name: str, container: str, gap_m: float
) -> tuple[float, FloatArray] | None:
    """For ``name`` inside ``container``: the gap (m) to the container's nearest inner wall and that
    wall's outward direction in the world (2,), when the gap is within ``gap_m`` (a bottle lying along
    a basket's wall, where a finger would come down on the wall and close on it with the bottle);
    None when no wall is that near or ``container`` has no inner box in its own frame."""
    e = world.entity(container)
    box = e.model.inner_box_m
    if box is None or (e.link < 0 and e.model.joint is not None):
        return None  # not a container, or a fixture whose inner box is its drawer's
    T_c = world.object_pose(container)
    lo, hi = world.object_aabb(name)
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    in_c = (corners - T_c[:3, 3]) @ T_c[:3, :3]  # the object's box corners in the container frame
    c_lo, c_hi = in_c.min(axis=0), in_c.max(axis=0)
    if c_lo[2] >= box[1][2]:
        return None  # above the walls
    gaps = np.array([c_lo[0] - box[0][0], box[1][0] - c_hi[0], c_lo[1] - box[0][1], box[1][1] - c_hi[1]])
    k = int(np.argmin(gaps))
    if float(gaps[k]) > gap_m:
        return None
    outward = np.array([(-1.0, 0.0), (1.0, 0.0), (0.0, -1.0), (0.0, 1.0)][k])
    direction = T_c[:2, :2] @ outward
    return max(float(gaps[k]), 0.0), direction / np.linalg.norm(direction)


def skill_extras(world: SimWorld, step: PlanStep, held: str | None) -> dict[str, object]:
    """What a policy is told beside its observation for ``step``: the relation a place must make, the
    category of the object in the hand and where its lowest point hangs in the end-effector frame
    (:func:`held_bottom_in_ee`); for a turn of a knob, the knob's angle now; for a pick of an object
    lying on its side, or of an upright can or box (:func:`~runtime.interaction.grasps.is_box`),
    the direction of a neighbour it stands against (:func:`crowded_from`; for an upright box, one whose
    top stands above the grasp's tool-centre point), and for one lying, where more than one is that
    near, the directions of all of them, nearest first (:func:`crowded_neighbours`)."""
    extras: dict[str, object] = {}
    if step.skill == "pick" and step.reference is not None:
        R = world.object_pose(step.reference)[:3, :3]
        category = world.category(step.reference)
        grasp = GRASPS.get(category, DEFAULT_GRASP)
        crowd = None
        if lies_on_its_side(R):
            near = crowded_neighbours(world, step.reference)
            crowd = near[0] if near else None
            if len(near) > 1:
                extras[EXTRA_CROWDED_ALL] = tuple((float(d[0]), float(d[1])) for d in near)
        elif upright(R) and grasp.world_yaw_rad is None and (grasp.axisymmetric or is_box(category)):
            # A box's neighbour no higher than its grasp's tool-centre point (a plate's rim) is none: a
            # finger stopped on it still closes on the box's side, where the nudge away from it
            # (:func:`~runtime.interaction.phases._nudge_upright_first`) tipped a cream cheese box onto
            # its side in 5 of 6 layouts 2.5 cm from a plate; picked without it, 6 of 6 came up upright.
            low = grasp.center_ee_m[2] if is_box(category) else 0.0
            crowd = crowded_from(world, step.reference, UPRIGHT_CROWD_GAP_M, low)
        if crowd is not None:
            extras[EXTRA_CROWDED] = (float(crowd[0]), float(crowd[1]))
        rim = rim_grasp(world, step.reference)
        if rim is not None:
            extras[EXTRA_RIM] = rim
    turn = step.skill in ("turn_on", "turn_off")
    if turn and step.reference is not None and world.category(step.reference) in KNOBS:
        extras[EXTRA_KNOB] = world.joint_state(step.reference)
    if "relation" in step.params:
        extras[EXTRA_RELATION] = step.params["relation"]
    if held is not None:
        extras[EXTRA_HELD] = world.category(held)
        extras[EXTRA_HELD_BOTTOM] = tuple(float(v) for v in held_bottom_in_ee(world, held))
        extras[EXTRA_HELD_UPRIGHT] = upright(world.object_pose(held)[:3, :3])
        extras[EXTRA_HELD_AXIS] = tuple(float(v) for v in held_axis_in_ee(world, held).ravel())
    return extras


def held_axis_in_ee(world: SimWorld, held: str) -> FloatArray:
    """``held``'s origin and up axis in the end-effector frame (2, 3), as it hangs in the hand now."""
    T = np.linalg.inv(world.ee_pose()) @ world.object_pose(held)
    out: FloatArray = np.stack([T[:3, 3], T[:3, 2]])
    return out


def rim_grasp(world: SimWorld, name: str) -> tuple[float, float] | None:
    """For a pick of an object grasped by its rim (a bowl: :attr:`~runtime.interaction.grasps.Grasp.
    world_yaw_rad`), the world yaw of the hand and how much higher than nominal it closes
    (:data:`~runtime.interaction.phases.EXTRA_RIM`): of :data:`RIM_SIDES` sides around it, at the
    lowest of :data:`RIM_RAISES_M` where one keeps :data:`RIM_ROOM_M` (:func:`rim_room`), the one
    nearest the nominal side of those whose grasp point closes at least :data:`RIM_FROM_BASE_M` from
    the robot's base (:func:`rim_from_base_m`), of all where none does; where none keeps that room at
    any height, the roomiest of all. The nominal side (toward the robot) came down on a drawer's front
    or a basket's wall the same way on every retry, and, for a bowl near the base, folded the arm to
    its joint limit. What the object carries (a bowl nested in it) comes up with it: it is no
    obstacle. None for another grasp."""
    grasp = GRASPS.get(world.category(name), DEFAULT_GRASP)
    if grasp.world_yaw_rad is None or not grasp.axisymmetric:
        return None
    from runtime.sim import checks  # here: importing runtime.sim loads pybullet

    e = world.entity(name)
    load = tuple(
        o
        for o in world.object_names()
        if o != name and world.entity(o).graspable and checks.supported_by(world, world.entity(o), e)
    )
    best: tuple[float, float, float] | None = None  # (room, yaw, raise)
    for raise_m in RIM_RAISES_M:
        sides: list[tuple[float, bool, float, float]] = []  # (room, far enough from the base, -|turn|, yaw)
        for k in range(RIM_SIDES):
            turn = float(np.angle(np.exp(2j * np.pi * k / RIM_SIDES)))
            yaw = float(np.angle(np.exp(1j * (grasp.world_yaw_rad + turn))))
            room = round(rim_room(world, name, yaw, raise_m, load), 4)
            far = rim_from_base_m(world, name, yaw, raise_m) >= RIM_FROM_BASE_M
            sides.append((room, far, -abs(turn), yaw))
        room, _, _, yaw = max(sides)
        if room >= RIM_ROOM_M:
            return yaw, raise_m
        if best is None or room > best[0]:
            best = (room, yaw, raise_m)
    assert best is not None
    return best[1], best[2]


def _rim_tcp_in_object(world: SimWorld, name: str, yaw_world_rad: float, raise_m: float) -> FloatArray:
    """The pose (4, 4) in ``name``'s frame of the hand closing a rim grasp at the hand's world yaw
    ``yaw_world_rad``, ``raise_m`` above its nominal height."""
    grasp = GRASPS.get(world.category(name), DEFAULT_GRASP)
    T_world_obj = world.object_pose(name)
    T_obj_ee = np.eye(4)
    T_obj_ee[:3, :3] = face_down(yaw_world_rad - float(np.arctan2(T_world_obj[1, 0], T_world_obj[0, 0])))
    T_obj_ee[:3, 3] = grasp.tcp_in_object(T_obj_ee[:3, :3]) + np.array([0.0, 0.0, raise_m])
    return T_obj_ee


def rim_from_base_m(world: SimWorld, name: str, yaw_world_rad: float, raise_m: float) -> float:
    """How far from the robot's base (the world origin), horizontally, the tool-centre point of a rim
    grasp of ``name`` at the hand's world yaw ``yaw_world_rad``, ``raise_m`` above its nominal height,
    closes (metres)."""
    T_world_ee = world.object_pose(name) @ _rim_tcp_in_object(world, name, yaw_world_rad, raise_m)
    return float(np.hypot(T_world_ee[0, 3], T_world_ee[1, 3]))


def rim_room(
    world: SimWorld, name: str, yaw_world_rad: float, raise_m: float, load: tuple[str, ...] = ()
) -> float:
    """The room (m, up to :data:`RIM_ROOM_M`; negative: they overlap) the open fingers and hand
    (:func:`~runtime.interaction.grasps.open_hand_boxes`) keep from every body but ``name``, what it
    carries (``load``) and the robot, where a rim grasp at the hand's world yaw ``yaw_world_rad``,
    ``raise_m`` above its nominal height, closes on ``name`` and on their way down to there from the
    pregrasp pose, and that the fingers keep once closed on the rim (:data:`RIM_CLOSED_M` apart)."""
    T_world_obj = world.object_pose(name)
    T_obj_ee = _rim_tcp_in_object(world, name, yaw_world_rad, raise_m)
    boxes = []
    for dz in (0.0, PREGRASP_DZ_M / 2.0, PREGRASP_DZ_M):
        T_world_ee = T_world_obj @ T_obj_ee
        T_world_ee[2, 3] += dz
        boxes += [(T_world_ee @ T_ee_box, half) for T_ee_box, half in open_hand_boxes(GRIPPER_OPEN_M)]
    # The fingers closed on the rim: the outer one ends over whatever lies just below the rim's band
    # (the rim of a bowl the grasped one is nested in), where the open hand's boxes do not reach.
    T_world_ee = T_world_obj @ T_obj_ee
    boxes += [(T_world_ee @ T_ee_box, half) for T_ee_box, half in open_hand_boxes(RIM_CLOSED_M)]
    return world.boxes_clearance(boxes, ignore=(name, *load), limit_m=RIM_ROOM_M)


def held_bottom_in_ee(world: SimWorld, held: str) -> FloatArray:
    """Where ``held``'s bottom is in the end-effector frame (3,), as it hangs in the hand now (slipped,
    tilted or picked lying down): at the height of the lowest point of its true bounding box, under
    its origin (the middle of its bottom face) when it is upright, else under the middle of the box (a
    can picked lying). A place puts that point at its release point: upright, the bottom face lands
    where it was meant to (a tall carton held tilted, placed by its box's middle, landed off a bowl)."""
    lo, hi = world.object_aabb(held)
    T = world.object_pose(held)
    x, y = (T[0, 3], T[1, 3]) if upright(T[:3, :3]) else ((lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0)
    bottom = np.array([x, y, lo[2], 1.0])
    out: FloatArray = (np.linalg.inv(world.ee_pose()) @ bottom)[:3]
    return out


def execute(
    world: SimWorld,
    step: PlanStep,
    policy: SkillPolicy,
    *,
    render: bool = False,
    masking: bool = True,
    max_steps: int = MAX_STEPS,
    on_action: Callable[[FloatArray], None] | None = None,
) -> SkillResult:
    """Run one resolved step's skill from wherever the robot is, with the step's instruction and extras.

    ``on_action`` is called with each action just before it is applied (see :func:`run_skill`)."""
    reference = _reference(step)
    held = step.hand_before
    return run_skill(
        world,
        policy,
        skill=step.skill,
        reference=reference,
        category=world.category(reference),
        target_objects=[held] if held else [],
        instruction=step.instruction,
        max_steps=max_steps,
        masking=masking,
        render=render,
        extras=skill_extras(world, step, held),
        on_action=on_action,
    )


def check(world: SimWorld, step: PlanStep) -> str | None:
    """The first of the step's success checks that fails (as text), or None when all hold."""
    if any(c.settled for c in step.success):
        world.settle(1.0)
    for c in step.success:
        if not world.evaluate(c.predicate, c.args):
            return f"{c.predicate}({', '.join(c.args)})"
        if c.min_rise_m is not None and world.rise_m(c.args[0]) < c.min_rise_m:
            return f"rise({c.args[0]}) >= {c.min_rise_m:g} m"
        if c.settled and not world.evaluate("settled", c.args[:1]):
            return f"settled({c.args[0]})"
    return None


SETUP_SEED_STRIDE = 7919
"""Seed step between the layouts a trial tries when its setup fails."""


def _set_up(world: SimWorld, case: SkillCase, policy: SkillPolicy) -> str:
    """Run the case's setup steps from their approach poses; what failed, or "" when all succeeded."""
    for setup in case.setup:
        if not teleport_to(world, approach_of(world, setup)):
            return f"setup: approach of `{setup.text}` unreachable"
        execute(world, setup, policy)
        failed = check(world, setup)
        if failed is not None:
            return f"setup: `{setup.text}` failed {failed}"
    return ""


def run_trial(
    world: SimWorld,
    case: SkillCase,
    policy: SkillPolicy,
    *,
    seed: int,
    perturbation: StartPerturbation | None = None,
    render: bool = False,
    masking: bool = True,
    setup_policy: SkillPolicy | None = None,
    setup_tries: int = 1,
    prepare: Callable[[SimWorld], None] | None = None,
    recorder: SkillRecorder | None = None,
) -> TrialOutcome:
    """One trial of a benchmark skill: reset by ``seed``, set up, start (perturbed or not), run, check.

    Args:
        setup_policy: runs the setup steps (the ``pick`` before a ``place``); None is the clean
            scripted policy. A noisy one hands the skill an object held as a noisy grasp leaves it,
            as inside a task.
        setup_tries: layouts to try (seeds ``seed``, ``seed + SETUP_SEED_STRIDE``, …) until the setup
            succeeds; a trial whose every setup fails is a failure that says so.
        prepare: changes the laid-out world before the setup (the state a failed attempt leaves:
            an object knocked over, a drawer left half open); None keeps the layout.
        recorder: observes the skill's execution from its start pose on (a demonstration recorder);
            the setup is not recorded.
    """
    start = time.perf_counter()
    rng = np.random.default_rng(seed)
    failed_setup = ""
    for k in range(max(setup_tries, 1)):
        world.reset(seed + k * SETUP_SEED_STRIDE)
        if prepare is not None:
            prepare(world)
        failed_setup = _set_up(world, case, setup_policy or ScriptedPolicy())
        if not failed_setup:
            break
    if failed_setup:
        return TrialOutcome(False, failed_setup, None, time.perf_counter() - start)
    T_start = approach_of(world, case.step)
    if perturbation is not None:
        T_start = T_start @ se3_exp(perturbation.sample(rng))
    if case.step.hand_before is None:
        if not teleport_to(world, T_start):
            return TrialOutcome(False, "start pose unreachable", None, time.perf_counter() - start)
    else:
        carry_to(world, T_start)
    if recorder is not None:
        recorder.begin(world, case.step)
    on_action = recorder.record if recorder is not None else None
    result = execute(world, case.step, policy, render=render, masking=masking, on_action=on_action)
    failed = check(world, case.step)
    return TrialOutcome(failed is None, failed, result, time.perf_counter() - start)
