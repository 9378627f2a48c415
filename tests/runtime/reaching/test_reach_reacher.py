"""The Reacher end to end: reaches that arrive within the limits and collision-free, and failures
that say why (unreachable, no path, timed out, limits); one reach in a benchmark scene."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pybullet as p
import pytest
from reach_scene import Scene

from runtime.geometry import FloatArray, make_T, rot_z, rotation_angle
from runtime.reaching import PandaKinematics, Reacher, ReacherConfig, ReachFailure, ReachResult
from runtime.reaching.approach import approach_pose, face_down, yaw_twins
from runtime.reaching.kinematics import Q_HOME_RAD, JointLimits
from runtime.reaching.planner import PlannerConfig, densify

pytestmark = pytest.mark.sim

SCENES = Path(__file__).resolve().parents[3] / "tasks" / "scenes"


@pytest.fixture(scope="module")
def reacher(scene: Scene) -> Reacher:
    kinematics = PandaKinematics(scene.checker.T_world_base, seed=3)
    return Reacher(kinematics, scene.checker, seed=3, seeder=scene.checker.ik_seeds)


def _assert_arrives(
    reacher: Reacher, result: ReachResult, q_start: np.ndarray, T_target: np.ndarray, held: str | None = None
) -> None:
    assert result.ok, result.message
    assert result.failure is None and result.trajectory is not None and result.q_goal_rad is not None
    traj = result.trajectory
    assert np.allclose(traj.q_rad[0], q_start, atol=1e-9)
    assert np.allclose(traj.q_rad[-1], result.q_goal_rad, atol=1e-6)
    T_end = reacher.kinematics.fk(traj.q_rad[-1])[0]
    twins = yaw_twins(T_target)
    position_error = np.linalg.norm(T_end[:3, 3] - T_target[:3, 3])
    rotation_error = rotation_angle(twins[:, :3, :3], T_end[None, :3, :3]).min()
    assert position_error <= 1e-3 and rotation_error <= 1e-2
    limits = JointLimits.panda(margin_rad=0.0)
    assert np.all(traj.q_rad >= limits.q_min_rad) and np.all(traj.q_rad <= limits.q_max_rad)
    assert np.all(np.abs(traj.qd) <= reacher.limits.qd_max * (1 + 1e-6))
    assert np.all(np.abs(traj.qdd) <= reacher.limits.qdd_max * (1 + 1e-6))
    # The executed motion, at the planner's resolution, touches nothing (and nor does the held object).
    if held is not None:
        reacher.checker.attach(held)
    try:
        assert reacher.checker.are_free(densify(traj.q_rad, 0.05)).all()
    finally:
        reacher.checker.detach()
    t = result.times
    assert 0.0 < t.ik_s <= t.total_s and t.plan_s <= t.total_s and t.timing_s <= t.total_s


@pytest.mark.parametrize(
    ("box", "offset"),
    [("box_left", (0.0, 0.0, 0.2)), ("box_right", (0.0, 0.0, 0.15)), ("box_far", (0.0, 0.0, 0.2))],
)
def test_reach_the_approach_pose_of_each_box(
    scene: Scene, reacher: Reacher, box: str, offset: tuple[float, ...]
) -> None:
    pos, _ = p.getBasePositionAndOrientation(scene.bodies[box], physicsClientId=scene.client_id)
    T_obj = make_T(rot_z(0.3), np.array([pos[0], pos[1], 0.0]))
    T_target = approach_pose(T_obj, offset)  # type: ignore[arg-type]
    result = reacher.reach(Q_HOME_RAD, T_target)
    _assert_arrives(reacher, result, Q_HOME_RAD, T_target)
    assert np.allclose(scene.arm(), Q_HOME_RAD)


def test_reach_across_the_wall_with_a_detour(scene: Scene, reacher: Reacher) -> None:
    start = reacher.reach(Q_HOME_RAD, face_down(np.array([0.5, 0.15, 0.12]), np.pi / 2))
    assert start.ok and start.q_goal_rad is not None
    T_target = face_down(np.array([0.5, -0.15, 0.12]), np.pi / 2)
    result = reacher.reach(start.q_goal_rad, T_target)
    _assert_arrives(reacher, result, start.q_goal_rad, T_target)
    assert result.method in ("detour", "rrt_connect")


def test_already_there(reacher: Reacher) -> None:
    T = reacher.kinematics.fk(Q_HOME_RAD)[0]
    result = reacher.reach(Q_HOME_RAD, T @ make_T(rot_z(np.pi), np.zeros(3)))
    assert result.ok and result.method == "already_there"
    assert result.trajectory is not None and len(result.trajectory.t_s) == 1


def test_out_of_reach_is_unreachable(reacher: Reacher) -> None:
    result = reacher.reach(Q_HOME_RAD, face_down(np.array([1.6, 0.0, 0.3]), 0.0))
    assert not result.ok and result.failure is ReachFailure.UNREACHABLE
    assert "no IK solution" in result.message


def test_target_inside_an_obstacle_is_unreachable(scene: Scene, reacher: Reacher) -> None:
    result = reacher.reach(Q_HOME_RAD, face_down(np.array([0.45, 0.25, 0.06]), 0.0))
    assert not result.ok and result.failure is ReachFailure.UNREACHABLE
    assert "collide" in result.message and "box_left" in result.message


def test_a_start_touching_the_scene_is_no_path(reacher: Reacher) -> None:
    """The hand inside an obstacle: the caller backs off the way it came, the reacher does not guess."""
    sols = reacher.kinematics.ik_grasp(face_down(np.array([0.45, 0.25, 0.08]), 0.0), Q_HOME_RAD[None])
    result = reacher.reach(sols.q_rad[0], face_down(np.array([0.4, 0.0, 0.3]), 0.0))
    assert not result.ok and result.failure is ReachFailure.NO_PATH
    assert "start configuration collides" in result.message


def test_a_start_touching_the_scene_asked_to_escape_is_left_first(reacher: Reacher) -> None:
    """Asked to (its caller's back-off did not free it), a start touching the scene steps to the nearest
    free configuration, then plans from there: the trajectory begins at the start and is free from its
    second point on."""
    sols = reacher.kinematics.ik_grasp(face_down(np.array([0.45, 0.25, 0.08]), 0.0), Q_HOME_RAD[None])
    q_start = sols.q_rad[0]
    assert reacher.checker.explain(q_start) is not None
    assert reacher.checker.self_contact(q_start) is None
    result = reacher.reach(q_start, face_down(np.array([0.4, 0.0, 0.3]), 0.0), escape_contact=True)
    _assert_left_first(reacher, result, q_start)


def _assert_left_first(reacher: Reacher, result: ReachResult, q_start: FloatArray) -> None:
    """The reach left a start in collision first: it arrives, begins at ``q_start`` and is free from its
    second point on."""
    assert result.ok and result.trajectory is not None, result.message
    assert "out of a collision" in result.message
    q = result.trajectory.q_rad
    np.testing.assert_allclose(q[0], q_start, atol=1e-6)
    left = int(np.argmax(reacher.checker.are_free(q)))
    assert left > 0 and reacher.checker.all_free(q[left:])


FOLDED_Q_RAD = np.array([1.48, 0.032, -0.3, -2.996, -2.031, -0.002, 2.133])
"""A wrist a skill left folded at joint 6's lower limit: panda_link5 touches panda_link7 (seen in a bench)."""


def test_a_start_folded_onto_itself_is_left_first(reacher: Reacher) -> None:
    """The arm touching itself steps to the nearest free configuration, then plans from there: the
    trajectory begins at the start and is free from its second point on."""
    assert reacher.checker.self_contact(FOLDED_Q_RAD) is not None
    result = reacher.reach(FOLDED_Q_RAD, face_down(np.array([0.4, 0.0, 0.3]), 0.0))
    _assert_left_first(reacher, result, FOLDED_Q_RAD)


def test_a_folded_start_with_no_way_out_is_no_path(reacher: Reacher) -> None:
    checker = reacher.checker
    reacher.checker = _Blocked(checker)  # type: ignore[assignment]
    try:
        result = reacher.reach(FOLDED_Q_RAD, face_down(np.array([0.4, 0.0, 0.3]), 0.0))
    finally:
        reacher.checker = checker
    assert not result.ok and result.failure is ReachFailure.NO_PATH
    assert "start configuration collides" in result.message and "no free configuration" in result.message


class _Blocked:
    """A checker over a world with no free configuration at all."""

    def __init__(self, inner: Any) -> None:
        self.inner = inner

    def __getattr__(self, name: str) -> Any:
        return getattr(self.inner, name)

    def are_free(self, q_rad: Any) -> Any:
        return np.zeros(len(np.atleast_2d(q_rad)), dtype=bool)

    def explain(self, q_rad: Any) -> str:
        return "everything hits everything"

    def self_contact(self, q_rad: Any) -> str:
        return "panda_link5 hits panda_link7"


def test_start_outside_the_limits(reacher: Reacher) -> None:
    q = Q_HOME_RAD.copy()
    q[3] = 0.0  # the URDF allows it, the datasheet does not
    result = reacher.reach(q, face_down(np.array([0.4, 0.0, 0.3]), 0.0))
    assert not result.ok and result.failure is ReachFailure.LIMITS


def test_a_search_out_of_iterations_is_exhausted(scene: Scene) -> None:
    kinematics = PandaKinematics(scene.checker.T_world_base, seed=4)
    left = Reacher(kinematics, scene.checker, seed=4).reach(
        Q_HOME_RAD, face_down(np.array([0.5, 0.15, 0.12]), np.pi / 2)
    )
    assert left.ok and left.q_goal_rad is not None
    no_shortcuts = ReacherConfig(planner=PlannerConfig(direct_candidates=0, rrt_iterations=1))
    reacher = Reacher(kinematics, scene.checker, no_shortcuts, seed=4)
    result = reacher.reach(left.q_goal_rad, face_down(np.array([0.5, -0.15, 0.12]), np.pi / 2))
    assert not result.ok and result.failure is ReachFailure.EXHAUSTED, result.message


def test_reach_holding_an_object_keeps_it_clear(scene: Scene, reacher: Reacher) -> None:
    cid, box = scene.client_id, scene.bodies["box_far"]
    pos0, orn0 = p.getBasePositionAndOrientation(box, physicsClientId=cid)
    lift = reacher.reach(Q_HOME_RAD, face_down(np.array([0.65, 0.0, 0.35]), 0.0))
    assert lift.ok and lift.q_goal_rad is not None
    scene.set_arm(lift.q_goal_rad)
    T_ee = reacher.kinematics.fk(lift.q_goal_rad)[0]
    p.resetBasePositionAndOrientation(
        box, (T_ee[:3, 3] - [0, 0, 0.07]).tolist(), [0, 0, 0, 1], physicsClientId=cid
    )
    try:
        T_target = face_down(np.array([0.35, -0.3, 0.25]), 0.0)
        result = reacher.reach(lift.q_goal_rad, T_target, held="box_far")
        _assert_arrives(reacher, result, lift.q_goal_rad, T_target, held="box_far")
        # Without the box in the hand, the same motion would run the arm through where it hung.
        assert result.trajectory is not None
        assert not reacher.checker.are_free(densify(result.trajectory.q_rad, 0.05)).all()
        assert np.allclose(
            p.getBasePositionAndOrientation(box, physicsClientId=cid)[0], T_ee[:3, 3] - [0, 0, 0.07]
        )
    finally:
        p.resetBasePositionAndOrientation(box, pos0, orn0, physicsClientId=cid)
        scene.set_arm(Q_HOME_RAD)


@pytest.fixture(scope="module")
def kitchen() -> Iterator[object]:
    from runtime.sim.world import SimWorld

    world = SimWorld.from_manifest(SCENES / "kitchen_org.yaml", seed=5)
    yield world
    world.close()


def test_reach_in_a_benchmark_scene(kitchen: object) -> None:
    from runtime.sim.world import SimWorld

    assert isinstance(kitchen, SimWorld)
    reacher = Reacher.from_world(kitchen, seed=5)
    q0 = kitchen.joint_positions()
    for name, offset in (("black_bowl_1", (0.0, 0.0, 0.16)), ("plate_1", (0.0, 0.0, 0.25))):
        T_target = approach_pose(kitchen.object_pose(name), offset)
        result = reacher.reach(kitchen.joint_positions(), T_target)
        _assert_arrives(reacher, result, kitchen.joint_positions(), T_target)
        assert np.allclose(kitchen.joint_positions(), q0)
    assert result.trajectory is not None
    kitchen.execute_joint_trajectory(result.trajectory.t_s, result.trajectory.q_rad)
    assert np.linalg.norm(kitchen.ee_pose()[:3, 3] - T_target[:3, 3]) < 0.01
