"""Approach poses: yaw-only object frame, face-down grasp, skill offset, yaw twins."""

from __future__ import annotations

import numpy as np
import pytest

from runtime.geometry import make_T, rot_z, se3_exp
from runtime.reaching import PandaKinematics
from runtime.reaching.approach import (
    R_FACE_DOWN,
    approach_pose,
    approach_variants,
    face_down,
    object_yaw,
    pitched_variants,
    yaw_twins,
)
from runtime.reaching.kinematics import Q_HOME_RAD, THOROUGH_IK


@pytest.mark.parametrize("yaw", [0.0, 0.7, -2.5, np.pi])
def test_offset_is_applied_in_the_yawed_object_frame(yaw: float) -> None:
    T_obj = make_T(rot_z(yaw), np.array([0.5, -0.1, 0.02]))
    T = approach_pose(T_obj, (0.1, 0.0, 0.2))
    expected = np.array([0.5, -0.1, 0.22]) + 0.1 * np.array([np.cos(yaw), np.sin(yaw), 0.0])
    assert np.allclose(T[:3, 3], expected)
    assert np.allclose(T[:3, :3], rot_z(yaw) @ R_FACE_DOWN)
    assert np.allclose(T[:3, 2], [0.0, 0.0, -1.0])


def test_a_tilted_object_does_not_tilt_the_gripper() -> None:
    tilt = se3_exp(np.array([0.0, 0.0, 0.0, 0.3, -0.2, 0.0]))
    T_obj = make_T(rot_z(0.4), np.array([0.4, 0.2, 0.0])) @ tilt
    T = approach_pose(T_obj, (0.0, 0.0, 0.15))
    assert np.allclose(T[:3, 2], [0.0, 0.0, -1.0])
    assert np.isclose(T[2, 3], T_obj[2, 3] + 0.15)
    assert abs(object_yaw(T_obj) - 0.4) < 0.1


def test_object_lying_on_its_side_still_has_a_yaw() -> None:
    # x axis vertical: the heading comes from y.
    R = np.array([[0.0, -1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]])
    yaw = object_yaw(make_T(R, np.zeros(3)))
    assert np.isfinite(yaw)
    assert np.allclose(rot_z(yaw)[:, 1][:2], R[:2, 1] / np.linalg.norm(R[:2, 1]), atol=1e-9)


def test_yaw_twins_are_the_same_grasp_half_a_turn_apart() -> None:
    T = face_down(np.array([0.5, 0.0, 0.3]), 0.3)
    twins = yaw_twins(T)
    assert twins.shape == (2, 4, 4)
    assert np.allclose(twins[0], T)
    assert np.allclose(twins[1][:3, 3], T[:3, 3])
    assert np.allclose(twins[1][:3, :3], face_down(np.zeros(3), 0.3 + np.pi)[:3, :3])


@pytest.mark.parametrize("heading_deg", [-60.0, -20.0, 25.0, 55.0])
def test_past_the_face_down_reach_a_pitched_approach_reaches(
    kinematics: PandaKinematics, heading_deg: float
) -> None:
    # 84 cm from the base, 20 cm up (a can's approach): no face-down yaw has an IK solution; the
    # pitched approaches do, with the fingers pointing down and away from the base and closing along a
    # horizontal line.
    a = np.radians(heading_deg)
    T = face_down(np.array([0.84 * np.cos(a), 0.84 * np.sin(a), 0.20]), 0.3)

    def reached(T_target: np.ndarray) -> bool:
        return len(kinematics.ik_grasp(T_target, Q_HOME_RAD[None], THOROUGH_IK).q_rad) > 0

    assert not any(reached(T_v) for _, T_v in approach_variants(T))
    pitched = pitched_variants(T)
    across = [(pitch, T_p) for pitch, turn, T_p in pitched if turn == 0.0]
    assert [pitch for pitch, _ in across] == sorted(pitch for pitch, _ in across)
    assert [turn for _, turn, _ in pitched[: len(across)]] == [0.0] * len(across)  # tried first
    radial = np.array([np.cos(a), np.sin(a)])
    for pitch, T_p in across:
        assert np.allclose(T_p[:3, 3], T[:3, 3])
        assert np.isclose(float(np.arccos(-T_p[2, 2])), pitch)
        assert float(T_p[:2, 2] @ radial) > 0.0 and abs(T_p[2, 1]) < 1e-9
    assert reached(across[0][1])


@pytest.mark.parametrize("heading_deg", [-60.0, -20.0, 25.0, 55.0])
@pytest.mark.parametrize(("radius_m", "z_m"), [(0.82, 0.06), (0.82, 0.18), (0.85, 0.20)])
def test_past_the_face_down_reach_the_hand_pitched_along_the_line_from_the_base_reaches_too(
    kinematics: PandaKinematics, heading_deg: float, radius_m: float, z_m: float
) -> None:
    # The pitched hand turned a quarter about its axis: its 21 cm length (the line its fingers close
    # along) lies along the line from the base, clear of a wall beside the object (a cabinet's corner,
    # where the hand across that line reached into the cabinet), and the arm still reaches it, the
    # fingers pointing down and as far away from the base as the pitch says.
    a = np.radians(heading_deg)
    radial = np.array([np.cos(a), np.sin(a), 0.0])
    T = face_down(np.array([radius_m * np.cos(a), radius_m * np.sin(a), z_m]), 0.3)
    along = [(pitch, T_p) for pitch, turn, T_p in pitched_variants(T) if turn != 0.0]
    assert along
    for pitch, T_p in along:
        assert np.allclose(T_p[:3, 3], T[:3, 3])
        assert np.isclose(float(T_p[:3, 2] @ radial), np.sin(pitch))
        assert np.isclose(abs(float(T_p[:3, 1] @ radial)), np.cos(pitch))
    assert len(kinematics.ik_grasp(along[0][1], Q_HOME_RAD[None], THOROUGH_IK).q_rad) > 0


@pytest.mark.parametrize("heading_deg", [-40.0, -5.0, 30.0])
def test_at_the_edge_of_the_face_down_reach_a_lower_approach_reaches(
    kinematics: PandaKinematics, heading_deg: float
) -> None:
    # 79.5 cm from the base the face-down hand reaches at 16 cm up (a can's descent over a bowl) but at
    # no yaw 30 cm up (a place's approach 25 cm over the bowl): the reach shrinks with height, which is
    # what a place's lowered approach (runtime.embodied.reachers.LOWERED_GAIN_M) relies on.
    a = np.radians(heading_deg)

    def reached(z: float) -> bool:
        T = face_down(np.array([0.795 * np.cos(a), 0.795 * np.sin(a), z]), a)
        return any(
            len(kinematics.ik_grasp(T_v, Q_HOME_RAD[None], THOROUGH_IK).q_rad) > 0
            for _, T_v in approach_variants(T)
        )

    assert not reached(0.30)
    assert reached(0.16)
