"""Rigid-body geometry shared by the simulator, the reaching and the interaction modules: pose builders,
the SE(3) and SO(3) maps, and the one place quaternions (pybullet order xyzw) are converted;
pytorch-kinematics gets matrices only, so its wxyz order never appears.

Every pose is a (4, 4) float64 homogeneous matrix named ``T_a_b`` (the pose of frame b in frame a).
Some operations have two implementations of different numerics (``invert_T``/``inverse``,
``se3_exp``/``exp_so3``, ``so3_log``/``log_so3``, ``rotation_angle``/``rotation_angle_rad``, the numpy
and the scipy quaternion conversions): each caller keeps the one it was written against, because a
last-bit difference changes a simulated episode.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

FloatArray = NDArray[np.float64]

R_FACE_DOWN: FloatArray = np.diag([1.0, -1.0, -1.0])
"""The end-effector orientation, in a z-up frame, that points the gripper's z axis straight down."""

_EPS = 1e-9


def hat(w: FloatArray) -> FloatArray:
    """Skew-symmetric matrices of vectors ``w (..., 3)``, shape ``(..., 3, 3)``."""
    w = np.asarray(w, dtype=np.float64)
    out = np.zeros((*w.shape[:-1], 3, 3))
    out[..., 0, 1], out[..., 0, 2] = -w[..., 2], w[..., 1]
    out[..., 1, 0], out[..., 1, 2] = w[..., 2], -w[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -w[..., 1], w[..., 0]
    return out


def rot_z(yaw_rad: float) -> FloatArray:
    """Rotation by ``yaw_rad`` about z, shape ``(3, 3)``."""
    c, s = np.cos(yaw_rad), np.sin(yaw_rad)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_y(angle_rad: float) -> FloatArray:
    """Rotation by ``angle_rad`` about y, shape ``(3, 3)``."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def make_T(R: FloatArray, p: FloatArray) -> FloatArray:
    """Homogeneous transform ``(4, 4)`` from a rotation ``(3, 3)`` and a translation ``(3,)``."""
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


def invert_T(T: FloatArray) -> FloatArray:
    """Inverse of homogeneous transforms ``(..., 4, 4)``."""
    R_t = np.swapaxes(T[..., :3, :3], -1, -2)
    out = np.zeros_like(T)
    out[..., :3, :3] = R_t
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", R_t, T[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out


def make_pose(R: FloatArray | None = None, p_m: npt.ArrayLike = (0.0, 0.0, 0.0)) -> FloatArray:
    """A (4, 4) pose from a rotation matrix (3, 3) (identity when None) and a translation in metres."""
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    T[:3, 3] = np.asarray(p_m, dtype=np.float64)
    return T


def inverse(T_a_b: FloatArray) -> FloatArray:
    """The inverse rigid transform ``T_b_a`` of one ``T_a_b`` (4, 4) (the interaction module's)."""
    R = T_a_b[:3, :3]
    out = np.eye(4)
    out[:3, :3] = R.T
    out[:3, 3] = -R.T @ T_a_b[:3, 3]
    return out


def translation(v_m: Sequence[float] | FloatArray) -> FloatArray:
    """A pure translation by ``v_m`` (3,)."""
    T = np.eye(4)
    T[:3, 3] = np.asarray(v_m, dtype=np.float64)
    return T


def yaw_matrix(x_m: float, y_m: float, z_m: float, yaw_rad: float) -> FloatArray:
    """The transform of a frame at (x, y, z) turned by ``yaw_rad`` about world z."""
    T = np.eye(4)
    c, s = np.cos(yaw_rad), np.sin(yaw_rad)
    T[:2, :2] = [[c, -s], [s, c]]
    T[:3, 3] = (x_m, y_m, z_m)
    return T


def _left_jacobian_coeffs(theta: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Coefficients ``A = sinθ/θ, B = (1-cosθ)/θ², C = (θ-sinθ)/θ³`` with small-angle series."""
    small = theta < 1e-4
    t = np.where(small, 1.0, theta)
    t2 = theta * theta
    a = np.where(small, 1.0 - t2 / 6.0, np.sin(t) / t)
    b = np.where(small, 0.5 - t2 / 24.0, (1.0 - np.cos(t)) / (t * t))
    c = np.where(small, 1.0 / 6.0 - t2 / 120.0, (t - np.sin(t)) / (t * t * t))
    return a, b, c


def se3_exp(xi: FloatArray) -> FloatArray:
    """Exponential map of twists ``xi (..., 6) = (v, ω)`` (translation first, metres and radians).

    Returns:
        Transforms ``(..., 4, 4)``: ``exp(ξ^)``.
    """
    xi = np.asarray(xi, dtype=np.float64)
    v, w = xi[..., :3], xi[..., 3:]
    theta = np.linalg.norm(w, axis=-1)
    a, b, c = _left_jacobian_coeffs(theta)
    W = hat(w)
    W2 = W @ W
    eye = np.eye(3)
    R = eye + a[..., None, None] * W + b[..., None, None] * W2
    V = eye + b[..., None, None] * W + c[..., None, None] * W2
    T = np.zeros((*xi.shape[:-1], 4, 4))
    T[..., :3, :3] = R
    T[..., :3, 3] = np.einsum("...ij,...j->...i", V, v)
    T[..., 3, 3] = 1.0
    return T


def so3_log(R: FloatArray) -> FloatArray:
    """Rotation vectors ``(..., 3)`` of rotations ``R (..., 3, 3)`` (angle at most π)."""
    R = np.asarray(R, dtype=np.float64)
    cos = np.clip((np.trace(R, axis1=-2, axis2=-1) - 1.0) / 2.0, -1.0, 1.0)
    vee = np.stack(
        [R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]], -1
    )
    # atan2(sin θ, cos θ), not arccos: arccos loses half the digits near 0 and near π.
    theta = np.arctan2(0.5 * np.linalg.norm(vee, axis=-1), cos)
    small = theta < 1e-4
    near_pi = theta > np.pi - 1e-3
    safe_sin = np.where(small | near_pi, 1.0, np.sin(theta))
    w = np.where(small[..., None], 0.5 * vee, vee * (theta / (2.0 * safe_sin))[..., None])
    if np.any(near_pi):
        # Near π the antisymmetric part vanishes: take the axis from the symmetric part instead,
        # (R + Rᵀ) / 2 = cos θ I + (1 - cos θ) a aᵀ (the antisymmetric part left in would tilt the axis
        # by about sin θ / 2, which is 5e-4 at a milliradian from π).
        Rn = R[near_pi]
        c_n = cos[near_pi][..., None, None]
        S = ((Rn + np.swapaxes(Rn, -1, -2)) / 2.0 - c_n * np.eye(3)) / np.maximum(1.0 - c_n, _EPS)
        diag = np.einsum("...ii->...i", S)
        k = np.argmax(diag, axis=-1)
        axis = S[np.arange(len(k)), :, k] / np.sqrt(np.maximum(diag[np.arange(len(k)), k], _EPS))[..., None]
        sign = np.where(np.einsum("...i,...i->...", axis, vee[near_pi]) < 0.0, -1.0, 1.0)
        w[near_pi] = axis * (sign * theta[near_pi])[..., None]
    return w


def se3_log(T: FloatArray) -> FloatArray:
    """Logarithm of transforms ``T (..., 4, 4)``: twists ``(..., 6) = (v, ω)``, inverse of :func:`se3_exp`."""
    T = np.asarray(T, dtype=np.float64)
    w = so3_log(T[..., :3, :3])
    theta = np.linalg.norm(w, axis=-1)
    _, b, c = _left_jacobian_coeffs(theta)
    W = hat(w)
    W2 = W @ W
    V = np.eye(3) + b[..., None, None] * W + c[..., None, None] * W2
    v = np.linalg.solve(V, T[..., :3, 3, None])[..., 0]
    return np.concatenate([v, w], axis=-1)


def rotation_angle(R_a: FloatArray, R_b: FloatArray) -> FloatArray:
    """Angle in radians of the relative rotation between ``R_a`` and ``R_b`` (both ``(..., 3, 3)``)."""
    return np.asarray(np.linalg.norm(so3_log(np.swapaxes(R_a, -1, -2) @ R_b), axis=-1))


def exp_so3(rotvec_rad: npt.ArrayLike) -> FloatArray:
    """The rotation matrix (3, 3) of one axis-angle vector (3,) in radians (Rodrigues' formula)."""
    w = np.asarray(rotvec_rad, dtype=np.float64)
    theta = float(np.linalg.norm(w))
    W = hat(w)
    if theta < 1e-8:
        return np.eye(3) + W + 0.5 * (W @ W)
    out: FloatArray = np.eye(3) + np.sin(theta) / theta * W + (1.0 - np.cos(theta)) / theta**2 * (W @ W)
    return out


def log_so3(R: FloatArray) -> FloatArray:
    """The axis-angle vector (3,) in radians of one rotation matrix (3, 3); its norm is at most pi."""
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


def rotvec_to_matrix(rotvec_rad: Sequence[float] | FloatArray) -> FloatArray:
    """A 3x3 rotation matrix from an axis-angle vector (3,) in radians (scipy's)."""
    return np.asarray(Rotation.from_rotvec(np.asarray(rotvec_rad, dtype=np.float64)).as_matrix())


def rotation_angle_rad(R_a: FloatArray, R_b: FloatArray) -> float:
    """The angle of the rotation that takes ``R_a`` to ``R_b`` (both 3x3), in radians (scipy's)."""
    return float(np.linalg.norm(Rotation.from_matrix(R_a.T @ R_b).as_rotvec()))


def matrix_from_quat_xyzw(quat_xyzw: FloatArray) -> FloatArray:
    """Rotation matrix ``(3, 3)`` of a pybullet-order quaternion ``(x, y, z, w)``."""
    x, y, z, w = np.asarray(quat_xyzw, dtype=np.float64) / np.linalg.norm(quat_xyzw)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def quat_xyzw_from_matrix(R: FloatArray) -> FloatArray:
    """Pybullet-order quaternion ``(x, y, z, w)`` of a rotation matrix ``(3, 3)`` (Shepperd's method)."""
    m = np.asarray(R, dtype=np.float64)
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0.0:
        s = 2.0 * np.sqrt(tr + 1.0)
        q = [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = [0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s]
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = [(m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = [(m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s, (m[1, 0] - m[0, 1]) / s]
    out = np.array(q)
    return out if out[3] >= 0.0 else -out


def pose_to_matrix(
    pos_m: Sequence[float] | FloatArray, quat_xyzw: Sequence[float] | FloatArray
) -> FloatArray:
    """A 4x4 homogeneous transform from a position (3,) in metres and a pybullet quaternion (x, y, z, w)."""
    T = np.eye(4)
    T[:3, :3] = Rotation.from_quat(np.asarray(quat_xyzw, dtype=np.float64)).as_matrix()
    T[:3, 3] = np.asarray(pos_m, dtype=np.float64)
    return T


def matrix_to_pose(T: FloatArray) -> tuple[list[float], list[float]]:
    """Split a 4x4 transform into (position (3,) m, quaternion xyzw (4,)) lists, as pybullet takes them."""
    quat_xyzw = Rotation.from_matrix(T[:3, :3]).as_quat()
    return [float(v) for v in T[:3, 3]], [float(v) for v in quat_xyzw]


def quat_from_euler(roll_rad: float, pitch_rad: float, yaw_rad: float) -> list[float]:
    """A quaternion xyzw for extrinsic roll-pitch-yaw (about world x, then y, then z)."""
    return [float(v) for v in Rotation.from_euler("xyz", [roll_rad, pitch_rad, yaw_rad]).as_quat()]
