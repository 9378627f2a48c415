"""Panda kinematics: FK against pybullet, FK → IK → FK round trips, datasheet limits, fresh seeds, twins."""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest
import torch
from reach_scene import Scene

from runtime.geometry import make_T, matrix_from_quat_xyzw, rot_z, rotation_angle
from runtime.reaching import JointLimits, PandaKinematics
from runtime.reaching.kinematics import DATASHEET_Q_MAX_RAD, DATASHEET_Q_MIN_RAD, Q_HOME_RAD, THOROUGH_IK


@pytest.mark.sim
def test_fk_matches_pybullet_with_a_moved_base(scene: Scene) -> None:
    T_world_base = make_T(rot_z(0.7), np.array([0.1, -0.2, 0.3]))
    kin = PandaKinematics(T_world_base, seed=1)
    base = PandaKinematics(seed=1)
    rng = np.random.default_rng(0)
    q = JointLimits.panda().q_min_rad + rng.random((20, 7)) * (
        DATASHEET_Q_MAX_RAD - DATASHEET_Q_MIN_RAD - 0.04
    )
    T_moved = kin.fk(q)
    assert np.allclose(T_moved, T_world_base @ base.fk(q), atol=1e-12)
    for qi, T in zip(q, base.fk(q), strict=True):
        scene.set_arm(qi)
        state = p.getLinkState(
            scene.robot_id, 11, computeForwardKinematics=True, physicsClientId=scene.client_id
        )
        assert np.allclose(T[:3, 3], state[4], atol=1e-5)
        assert rotation_angle(T[:3, :3], matrix_from_quat_xyzw(np.asarray(state[5]))) < 1e-5
    scene.set_arm(Q_HOME_RAD)


def test_round_trip_fk_ik_fk_within_1mm_and_10mrad(kinematics: PandaKinematics) -> None:
    rng = np.random.default_rng(7)
    limits = kinematics.limits
    q_true = limits.q_min_rad + 0.05 + rng.random((40, 7)) * (limits.q_max_rad - limits.q_min_rad - 0.1)
    targets = kinematics.fk(q_true)
    solved = 0
    for T in targets:
        # Seeded away from the true configuration: the solver must find its own way.
        sols = kinematics.ik(T[None], Q_HOME_RAD[None])
        if len(sols) == 0:
            sols = kinematics.ik(T[None], Q_HOME_RAD[None], THOROUGH_IK)
        assert len(sols) > 0
        solved += 1
        T_back = kinematics.fk(sols.q_rad)
        assert np.linalg.norm(T_back[:, :3, 3] - T[:3, 3], axis=1).max() <= 1e-3
        assert rotation_angle(T_back[:, :3, :3], T[None, :3, :3]).max() <= 1e-2
        assert kinematics.limits.contains(sols.q_rad).all()
    assert solved == len(targets)


def test_solutions_respect_the_datasheet_limits_not_the_urdf(kinematics: PandaKinematics) -> None:
    limits = JointLimits.panda()
    assert torch.allclose(kinematics.chain.low, torch.as_tensor(limits.q_min_rad, dtype=torch.float64))
    assert torch.allclose(kinematics.chain.high, torch.as_tensor(limits.q_max_rad, dtype=torch.float64))
    # Joint 4 at its URDF limit (0) is outside the datasheet's (-0.0698): a pose needing it must be
    # reached another way or not at all, never with joint 4 above -0.0698 + margin.
    q = Q_HOME_RAD.copy()
    q[3] = -0.01
    sols = kinematics.ik(kinematics.fk(q), Q_HOME_RAD[None], THOROUGH_IK)
    assert np.all(sols.q_rad[:, 3] <= limits.q_max_rad[3] + 1e-9)


def test_every_call_draws_fresh_seeds(kinematics: PandaKinematics) -> None:
    a = kinematics.random_configurations(8)
    b = kinematics.random_configurations(8)
    assert not np.allclose(a, b)
    assert kinematics.limits.contains(np.concatenate([a, b])).all()


def test_current_configuration_seed_gives_the_nearby_solution(kinematics: PandaKinematics) -> None:
    q = Q_HOME_RAD + np.array([0.2, 0.1, -0.1, 0.2, 0.1, -0.2, 0.3])
    sols = kinematics.ik_grasp(kinematics.fk(q)[0], q[None])
    assert np.linalg.norm(sols.q_rad - q, axis=1).min() < 1e-2


def test_twins_turn_joint_7_by_half_a_turn(kinematics: PandaKinematics) -> None:
    q = np.stack([Q_HOME_RAD, Q_HOME_RAD])
    q[1, 6] = 0.1  # no room for ±π within ±2.8973 - margin
    twins, source = kinematics.twins(q)
    assert source.tolist() == [0]
    assert np.isclose(twins[0, 6], Q_HOME_RAD[6] - np.pi)
    T, T_twin = kinematics.fk(q[0])[0], kinematics.fk(twins)[0]
    assert np.allclose(T_twin, T @ make_T(rot_z(np.pi), np.zeros(3)), atol=1e-12)


def test_ik_grasp_returns_solutions_of_both_twins(kinematics: PandaKinematics) -> None:
    T = kinematics.fk(Q_HOME_RAD)[0]
    sols = kinematics.ik_grasp(T, Q_HOME_RAD[None])
    assert set(sols.goal_index.tolist()) == {0, 1}
    reached = kinematics.fk(sols.q_rad)
    for k, goal in ((0, T), (1, T @ make_T(rot_z(np.pi), np.zeros(3)))):
        assert np.allclose(reached[sols.goal_index == k], goal, atol=2e-3)


def test_an_out_of_reach_pose_has_no_solution(kinematics: PandaKinematics) -> None:
    T = make_T(np.diag([1.0, -1.0, -1.0]), np.array([1.5, 0.0, 0.3]))
    assert len(kinematics.ik_grasp(T, Q_HOME_RAD[None], THOROUGH_IK)) == 0


@pytest.mark.parametrize("dz_m", [0.1, 0.2])
def test_lifted_raises_the_gripper(kinematics: PandaKinematics, dz_m: float) -> None:
    q = np.stack([Q_HOME_RAD, Q_HOME_RAD + 0.2])
    before, after = kinematics.fk(q), kinematics.fk(kinematics.lifted(q, dz_m))
    rise = after[:, 2, 3] - before[:, 2, 3]
    assert np.all(np.abs(rise - dz_m) < 0.2 * dz_m)
    assert np.all(np.linalg.norm(after[:, :2, 3] - before[:, :2, 3], axis=1) < 0.2 * dz_m)
