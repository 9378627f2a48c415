"""Object-frame servoing: turn a target end-effector pose in the reference frame into 7-D delta actions.

A scripted controller only knows ``T_obj_ee`` and the robot's own ``T_world_ee``; from the two it gets
the reference frame's orientation in the world, ``R_world_obj = R_world_ee · R_obj_ee^T``, and so can
express an object-frame motion as the world-frame delta action the robot executes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from runtime.geometry import R_FACE_DOWN, FloatArray, exp_so3, log_so3, make_pose, rot_z


@dataclass(frozen=True)
class ServoLimits:
    """Per-step limits of one delta action (20 Hz control).

    Attributes:
        max_step_m: largest translation per step in metres.
        max_rot_rad: largest rotation per step in radians.
        gain: fraction of the remaining error commanded per step (1 = dead-beat).
    """

    max_step_m: float = 0.012
    max_rot_rad: float = 0.08
    gain: float = 1.0


def face_down(yaw_rad: float) -> FloatArray:
    """The face-down gripper orientation (3, 3) in a z-up frame, turned by ``yaw_rad`` about z."""
    return rot_z(yaw_rad) @ R_FACE_DOWN


def nearest_symmetric(R_obj_ee: FloatArray, R_target: FloatArray) -> FloatArray:
    """Of ``R_target`` and its half-turn about the gripper axis, the one nearer ``R_obj_ee``.

    A parallel gripper grasps the same way at yaw and yaw + pi, so a controller never spins half a turn.
    """
    flipped = R_target @ np.diag([-1.0, -1.0, 1.0])
    d0 = np.linalg.norm(log_so3(R_target @ R_obj_ee.T))
    d1 = np.linalg.norm(log_so3(flipped @ R_obj_ee.T))
    return R_target if d0 <= d1 else flipped


def _clip_norm(v: FloatArray, limit: float) -> FloatArray:
    n = float(np.linalg.norm(v))
    return v if n <= limit or n == 0.0 else v * (limit / n)


def servo_step(
    T_obj_ee: FloatArray,
    p_target_m: FloatArray,
    R_target: FloatArray,
    limits: ServoLimits,
    speed_m: float | None = None,
) -> tuple[FloatArray, FloatArray]:
    """One object-frame step toward a target pose.

    Args:
        T_obj_ee: (4, 4) current end-effector pose in the reference frame.
        p_target_m: (3,) target position in the reference frame.
        R_target: (3, 3) target orientation in the reference frame.
        limits: the step limits.
        speed_m: an optional tighter translation limit for this step.

    Returns:
        ``(dp_obj_m (3,), dr_obj_rad (3,))``: the translation and the axis-angle rotation of the step,
        both in the reference frame (the rotation pre-multiplies: ``R' = exp(dr) R``).
    """
    step = limits.max_step_m if speed_m is None else min(speed_m, limits.max_step_m)
    dp = _clip_norm(limits.gain * (p_target_m - T_obj_ee[:3, 3]), step)
    dr = _clip_norm(limits.gain * log_so3(R_target @ T_obj_ee[:3, :3].T), limits.max_rot_rad)
    return dp, dr


def apply_step(T_obj_ee: FloatArray, dp_obj_m: FloatArray, dr_obj_rad: FloatArray) -> FloatArray:
    """The pose (4, 4) a step would reach if the robot tracked it exactly (the in-chunk prediction)."""
    return make_pose(exp_so3(dr_obj_rad) @ T_obj_ee[:3, :3], T_obj_ee[:3, 3] + dp_obj_m)


def to_world(
    R_world_obj: FloatArray, dp_obj_m: FloatArray, dr_obj_rad: FloatArray, gripper: float
) -> FloatArray:
    """The 7-D world-frame delta action ``(dpos_m (3), drot_rad (3), gripper)`` of an object-frame step."""
    return np.concatenate([R_world_obj @ dp_obj_m, R_world_obj @ dr_obj_rad, [gripper]])


def world_rotation_of_reference(T_world_ee: FloatArray, T_obj_ee: FloatArray) -> FloatArray:
    """``R_world_obj`` (3, 3) from the two proprioceptive poses of the same end effector."""
    out: FloatArray = T_world_ee[:3, :3] @ T_obj_ee[:3, :3].T
    return out
