"""Rigid-transform helpers for the interaction module: inverses, axis-angle, yaw-only frames.

Every pose is a (4, 4) float64 homogeneous matrix named ``T_a_b`` (the pose of frame b in frame a).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from scipy.spatial.transform import Rotation

FloatArray = npt.NDArray[np.float64]

R_FACE_DOWN: FloatArray = np.diag([1.0, -1.0, -1.0])
"""The end-effector orientation, in a z-up frame, that points the gripper's z axis straight down."""


def inverse(T_a_b: FloatArray) -> FloatArray:
    """The inverse rigid transform ``T_b_a`` of ``T_a_b`` (4, 4)."""
    R = T_a_b[:3, :3]
    out = np.eye(4)
    out[:3, :3] = R.T
    out[:3, 3] = -R.T @ T_a_b[:3, 3]
    return out


def make_pose(R: FloatArray | None = None, p_m: npt.ArrayLike = (0.0, 0.0, 0.0)) -> FloatArray:
    """A (4, 4) pose from a rotation matrix (3, 3) (identity when None) and a translation in metres."""
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    T[:3, 3] = np.asarray(p_m, dtype=np.float64)
    return T


def rot_z(yaw_rad: float) -> FloatArray:
    """The rotation matrix (3, 3) of ``yaw_rad`` about z."""
    c, s = np.cos(yaw_rad), np.sin(yaw_rad)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _hat(w: FloatArray) -> FloatArray:
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def exp_so3(rotvec_rad: npt.ArrayLike) -> FloatArray:
    """The rotation matrix (3, 3) of an axis-angle vector (3,) in radians (Rodrigues' formula)."""
    w = np.asarray(rotvec_rad, dtype=np.float64)
    theta = float(np.linalg.norm(w))
    W = _hat(w)
    if theta < 1e-8:
        return np.eye(3) + W + 0.5 * (W @ W)
    out: FloatArray = np.eye(3) + np.sin(theta) / theta * W + (1.0 - np.cos(theta)) / theta**2 * (W @ W)
    return out


def log_so3(R: FloatArray) -> FloatArray:
    """The axis-angle vector (3,) in radians of a rotation matrix (3, 3); its norm is at most pi."""
    cos = float(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0))
    theta = float(np.arccos(cos))
    v: FloatArray = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]], dtype=np.float64)
    if theta < 1e-6:
        return 0.5 * v
    if np.pi - theta > 1e-4:
        scaled: FloatArray = theta / (2.0 * np.sin(theta)) * v
        return scaled
    # Near a half turn the antisymmetric part vanishes; scipy reads the axis from the symmetric part.
    out: FloatArray = Rotation.from_matrix(R).as_rotvec()
    return out
