"""Object-frame servoing: an object-frame step, turned into a world action, moves the robot the same way."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from runtime.geometry import exp_so3, inverse, log_so3, make_pose, rot_z
from runtime.interaction.servo import (
    ServoLimits,
    apply_step,
    face_down,
    nearest_symmetric,
    servo_step,
    to_world,
    world_rotation_of_reference,
)


def _pose(rng: np.random.Generator) -> np.ndarray:
    return make_pose(exp_so3(rng.normal(0, 1.0, 3)), rng.normal(0, 0.5, 3))


@settings(max_examples=50, deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_world_action_matches_object_frame_step(seed: int) -> None:
    rng = np.random.default_rng(seed)
    T_world_obj, T_world_ee = _pose(rng), _pose(rng)
    T_obj_ee = inverse(T_world_obj) @ T_world_ee
    dp, dr = rng.normal(0, 0.01, 3), rng.normal(0, 0.05, 3)
    R_world_obj = world_rotation_of_reference(T_world_ee, T_obj_ee)
    assert np.allclose(R_world_obj, T_world_obj[:3, :3])
    a = to_world(R_world_obj, dp, dr, 1.0)
    # The world applies the action as the simulator does: R' = exp(drot) R, p' = p + dpos.
    T_world_next = make_pose(exp_so3(a[3:6]) @ T_world_ee[:3, :3], T_world_ee[:3, 3] + a[:3])
    assert np.allclose(T_world_obj @ apply_step(T_obj_ee, dp, dr), T_world_next)
    assert a[6] == 1.0


def test_servo_step_is_limited_and_converges() -> None:
    limits = ServoLimits(max_step_m=0.01, max_rot_rad=0.05)
    T = make_pose(face_down(0.3), (0.1, -0.05, 0.2))
    target_p, target_R = np.array([0.0, 0.0, 0.05]), face_down(0.0)
    for _ in range(60):
        dp, dr = servo_step(T, target_p, target_R, limits)
        assert np.linalg.norm(dp) <= 0.01 + 1e-12 and np.linalg.norm(dr) <= 0.05 + 1e-12
        T = apply_step(T, dp, dr)
    assert np.allclose(T[:3, 3], target_p, atol=1e-9)
    assert np.linalg.norm(log_so3(target_R @ T[:3, :3].T)) < 1e-9


def test_nearest_symmetric_avoids_half_turns() -> None:
    current = face_down(np.pi - 0.1)
    chosen = nearest_symmetric(current, face_down(0.0))
    assert np.allclose(chosen, face_down(np.pi))
    assert np.allclose(nearest_symmetric(face_down(0.2), face_down(0.0)), face_down(0.0))


def test_face_down_points_the_gripper_down() -> None:
    R = face_down(0.7)
    assert np.allclose(R[:, 2], [0, 0, -1])
    assert np.allclose(R, rot_z(0.7) @ np.diag([1.0, -1.0, -1.0]))


@settings(max_examples=100, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), scale=st.sampled_from([1e-9, 1e-3, 1.0, 3.0, np.pi - 1e-6]))
def test_so3_exp_log_round_trip(seed: int, scale: float) -> None:
    rng = np.random.default_rng(seed)
    axis = rng.normal(size=3)
    w = scale * axis / np.linalg.norm(axis)
    R = exp_so3(w)
    assert np.allclose(R @ R.T, np.eye(3)) and np.isclose(np.linalg.det(R), 1.0)
    assert np.allclose(exp_so3(log_so3(R)), R, atol=1e-9)
    if scale < np.pi - 1e-3:
        assert np.allclose(log_so3(R), w, atol=1e-9)
