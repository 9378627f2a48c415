"""Rigid-transform helpers for the reaching module: the SE(3) exponential and logarithm, rotation
builders, and the one place quaternions (pybullet order xyzw) are converted; pytorch-kinematics gets
matrices only, so its wxyz order never appears."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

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
