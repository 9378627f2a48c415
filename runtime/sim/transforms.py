"""Homogeneous transforms for the simulator: pybullet (position, ``quat_xyzw``) pairs and 4x4 arrays."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

Array = NDArray[np.float64]


def pose_to_matrix(pos_m: Sequence[float] | Array, quat_xyzw: Sequence[float] | Array) -> Array:
    """A 4x4 homogeneous transform from a position (3,) in metres and a pybullet quaternion (x, y, z, w)."""
    T = np.eye(4)
    T[:3, :3] = Rotation.from_quat(np.asarray(quat_xyzw, dtype=np.float64)).as_matrix()
    T[:3, 3] = np.asarray(pos_m, dtype=np.float64)
    return T


def matrix_to_pose(T: Array) -> tuple[list[float], list[float]]:
    """Split a 4x4 transform into (position (3,) m, quaternion xyzw (4,)) lists, as pybullet takes them."""
    quat_xyzw = Rotation.from_matrix(T[:3, :3]).as_quat()
    return [float(v) for v in T[:3, 3]], [float(v) for v in quat_xyzw]


def yaw_matrix(x_m: float, y_m: float, z_m: float, yaw_rad: float) -> Array:
    """The transform of a frame at (x, y, z) turned by ``yaw_rad`` about world z."""
    T = np.eye(4)
    c, s = np.cos(yaw_rad), np.sin(yaw_rad)
    T[:2, :2] = [[c, -s], [s, c]]
    T[:3, 3] = (x_m, y_m, z_m)
    return T


def translation(v_m: Sequence[float] | Array) -> Array:
    """A pure translation by ``v_m`` (3,)."""
    T = np.eye(4)
    T[:3, 3] = np.asarray(v_m, dtype=np.float64)
    return T


def rotvec_to_matrix(rotvec_rad: Sequence[float] | Array) -> Array:
    """A 3x3 rotation matrix from an axis-angle vector (3,) in radians."""
    return np.asarray(Rotation.from_rotvec(np.asarray(rotvec_rad, dtype=np.float64)).as_matrix())


def rotation_angle_rad(R_a: Array, R_b: Array) -> float:
    """The angle of the rotation that takes ``R_a`` to ``R_b`` (both 3x3), in radians."""
    return float(np.linalg.norm(Rotation.from_matrix(R_a.T @ R_b).as_rotvec()))


def quat_from_euler(roll_rad: float, pitch_rad: float, yaw_rad: float) -> list[float]:
    """A quaternion xyzw for extrinsic roll-pitch-yaw (about world x, then y, then z)."""
    return [float(v) for v in Rotation.from_euler("xyz", [roll_rad, pitch_rad, yaw_rad]).as_quat()]
