"""SE(3) helpers: exp/log round trips, quaternion conversions."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from runtime.geometry import (
    invert_T,
    matrix_from_quat_xyzw,
    quat_xyzw_from_matrix,
    rotation_angle,
    se3_exp,
    se3_log,
)

twists = st.lists(st.floats(-3.0, 3.0), min_size=6, max_size=6).map(np.array)


@settings(max_examples=200, deadline=None)
@given(twists)
def test_log_inverts_exp(xi: np.ndarray) -> None:
    # Rotation vectors longer than π come back as their shorter equivalent, so compare transforms.
    T = se3_exp(xi)
    assert np.allclose(se3_exp(se3_log(T)), T, atol=1e-8)
    if np.linalg.norm(xi[3:]) < np.pi - 1e-3:
        assert np.allclose(se3_log(T), xi, atol=1e-7)


def test_exp_is_a_rigid_transform_and_small_angles_are_exact() -> None:
    rng = np.random.default_rng(0)
    T = se3_exp(rng.normal(0.0, 1.0, (50, 6)))
    R = T[:, :3, :3]
    assert np.allclose(R @ np.swapaxes(R, 1, 2), np.eye(3), atol=1e-12)
    assert np.allclose(np.linalg.det(R), 1.0)
    assert np.allclose(invert_T(T) @ T, np.eye(4), atol=1e-12)
    tiny = np.array([1e-3, 0.0, 0.0, 0.0, 0.0, 1e-9])
    assert np.allclose(se3_exp(tiny)[:3, 3], [1e-3, 0.0, 0.0])


def test_rotation_angle_near_pi() -> None:
    xi = np.array([0.0, 0.0, 0.0, np.pi - 1e-6, 0.0, 0.0])
    R = se3_exp(xi)[:3, :3]
    assert np.isclose(rotation_angle(np.eye(3), R), np.pi - 1e-6, atol=1e-5)
    assert np.allclose(se3_exp(se3_log(se3_exp(xi))), se3_exp(xi), atol=1e-6)


@settings(max_examples=200, deadline=None)
@given(twists)
def test_quaternion_round_trip(xi: np.ndarray) -> None:
    R = se3_exp(xi)[:3, :3]
    q = quat_xyzw_from_matrix(R)
    assert np.isclose(np.linalg.norm(q), 1.0)
    assert q[3] >= 0.0
    assert np.allclose(matrix_from_quat_xyzw(q), R, atol=1e-9)


def test_quaternion_order_is_xyzw() -> None:
    # A half turn about x is (1, 0, 0, 0) in pybullet's order.
    assert np.allclose(quat_xyzw_from_matrix(np.diag([1.0, -1.0, -1.0])), [1.0, 0.0, 0.0, 0.0])


def test_log_inverts_exp_a_hair_from_a_half_turn() -> None:
    """Rotations within 1e-9 to 1e-2 rad of π (hypothesis found |ω| = 3.1416 off by 6e-6): the axis comes
    from the symmetric part alone and the angle from atan2, so the round trip stays exact."""
    rng = np.random.default_rng(1)
    axes = rng.normal(size=(2000, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    angles = np.pi - 10.0 ** rng.uniform(-9.0, -2.0, 2000)
    xi = np.concatenate([rng.uniform(-3.0, 3.0, (2000, 3)), axes * angles[:, None]], axis=1)
    xi = np.vstack([xi, [0.0, 0.0, 0.0, 1.8125, 1.814453125, 1.814453125]])
    T = se3_exp(xi)
    assert np.abs(se3_exp(se3_log(T)) - T).max() < 1e-10
