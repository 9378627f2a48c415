"""The arm's delta end-effector control law: one action's pose target to joint targets (pybullet's IK,
a pull towards home in the Jacobian's null space, the datasheet's joint speeds)."""

from __future__ import annotations

import numpy as np
import pybullet as p

from runtime.geometry import FloatArray as Array
from runtime.geometry import matrix_to_pose

from . import bodies

LIMIT_MARGIN_RAD = bodies.LIMIT_MARGIN_RAD + 0.005
"""Joint targets stay this far inside the datasheet's limits."""
POSTURE_GAIN = 0.02
"""Per action, this fraction of the way to the home posture is taken in the arm's null space (elbow
self-motion), so a long stream of delta actions does not drift the arm into its joint limits."""


def _clip(q_rad: Array) -> Array:
    lo = np.array(bodies.Q_MIN_RAD) + LIMIT_MARGIN_RAD
    hi = np.array(bodies.Q_MAX_RAD) - LIMIT_MARGIN_RAD
    return np.clip(q_rad, lo, hi)


def ik(client_id: int, robot_id: int, ee_link: int, T_world_ee: Array) -> Array:
    """Joint positions (7,) reaching ``T_world_ee`` from the robot's current configuration (pybullet's
    iterative IK, no collision check), clipped to :data:`LIMIT_MARGIN_RAD` inside the datasheet's limits."""
    pos, orn = matrix_to_pose(T_world_ee)
    q = p.calculateInverseKinematics(
        robot_id, ee_link, pos, orn, maxNumIterations=100, residualThreshold=1e-5, physicsClientId=client_id
    )
    return _clip(np.asarray(q[:7], dtype=np.float64))


def towards_posture(client_id: int, robot_id: int, ee_link: int, q_rad: Array) -> Array:
    """``q_rad`` (7,) moved a little towards home in the null space of the end-effector Jacobian."""
    q_all = [*map(float, q_rad), bodies.FINGER_OPEN_M, bodies.FINGER_OPEN_M]
    zeros = [0.0] * len(q_all)
    lin, ang = p.calculateJacobian(
        robot_id, ee_link, [0.0, 0.0, 0.0], q_all, zeros, zeros, physicsClientId=client_id
    )
    J = np.vstack([np.asarray(lin)[:, :7], np.asarray(ang)[:, :7]])
    null = np.eye(7) - np.linalg.pinv(J) @ J
    return _clip(q_rad + null @ (POSTURE_GAIN * (np.array(bodies.HOME_Q_RAD) - q_rad)))


def within_speed(q_start: Array, q_goal: Array, control_hz: float) -> Array:
    """``q_goal`` (7,) moved back along the line from ``q_start`` until no joint needs more than its
    datasheet speed to get there in one control step (``1 / control_hz`` seconds).

    Near the workspace's edges (the hand low and close to the base, the elbow folded) the iterative IK
    can answer a configuration on another branch, a third of a radian or more away; a real arm's
    controller would refuse that step, and tracking it swings the hand through the scene.
    """
    step = q_goal - q_start
    reach = np.asarray(bodies.QD_MAX_RAD_S) / control_hz
    scale = min(1.0, float(np.min(reach / np.maximum(np.abs(step), 1e-12))))
    out: Array = q_start + scale * step
    return out
