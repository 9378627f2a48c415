"""Scripted end-effector motions for the world's tests: servo with 7-D delta actions, top-down grasps."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from runtime.sim import SimWorld
from runtime.sim.transforms import Array

OPEN, CLOSE = -1.0, 1.0


def face_down(yaw_rad: float) -> Array:
    """The face-down end-effector rotation (3, 3) turned by ``yaw_rad``: ``Rz(yaw) · Rx(π)``."""
    c, s = np.cos(yaw_rad), np.sin(yaw_rad)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ np.diag([1.0, -1.0, -1.0])


def servo(world: SimWorld, pos_m: Array, R: Array, gripper: float, max_steps: int = 80) -> bool:
    """Drive the end effector to (``pos_m`` (3,), ``R`` (3, 3)) with delta actions; whether it got there."""
    for _ in range(max_steps):
        T = world.ee_pose()
        d = pos_m - T[:3, 3]
        rv = Rotation.from_matrix(R @ T[:3, :3].T).as_rotvec()
        if np.linalg.norm(d) < 0.003 and np.linalg.norm(rv) < 0.02:
            return True
        world.apply_action(np.r_[np.clip(d, -0.03, 0.03), rv, gripper])
    return False


def yaw_of(T_world_obj: Array) -> float:
    """The object's yaw about world z, radians."""
    return float(np.arctan2(T_world_obj[1, 0], T_world_obj[0, 0]))


def grasp_pose(world: SimWorld, name: str) -> tuple[Array, Array]:
    """A top-down grasp (position (3,), rotation (3, 3)) for ``name``: across the narrow side of solid
    objects, over the wall on the far side from the handle for mugs and bowls (open fingers straddle it)."""
    e = world.entity(name)
    T = world.object_pose(name)
    yaw = yaw_of(T)
    top = world.object_aabb(name)[1][2]
    if e.model.inner_box_m is not None:  # mug or bowl: the wall opposite +x (the handle side)
        r = 0.065 if e.category == "black_bowl" else 0.0375
        pos = T[:3, :3] @ np.array([-r, 0.0, 0.0]) + T[:3, 3]
        pos[2] = top - 0.015
        return pos, face_down(yaw + np.pi / 2.0)
    hx, hy = e.model.half_footprint_m
    pos = T[:3, 3].copy()
    pos[2] = max(top - 0.03, T[2, 3] + 0.015) if e.category != "moka_pot" else T[2, 3] + 0.10
    return pos, face_down(yaw if hx >= hy else yaw + np.pi / 2.0)


def pick(world: SimWorld, name: str, lift_m: float = 0.10) -> bool:
    """Approach from 12 cm above, descend, close, lift by ``lift_m``; whether every motion arrived."""
    pos, R = grasp_pose(world, name)
    above = pos + np.array([0.0, 0.0, 0.12])
    ok = servo(world, above, R, OPEN) and servo(world, pos, R, OPEN)
    world.set_gripper(True)
    return servo(world, pos + np.array([0.0, 0.0, lift_m]), R, CLOSE) and ok


def place_at(world: SimWorld, name: str, xy_m: Array, bottom_z_m: float, carry_z_m: float = 0.25) -> bool:
    """Carry the held ``name`` over ``xy_m`` (2,), lower its bottom to ``bottom_z_m``, open, retreat."""
    T_ee, T_obj = world.ee_pose(), world.object_pose(name)
    drop = T_ee[:3, 3] - T_obj[:3, 3]  # the object hangs below the hand by this much
    R = T_ee[:3, :3]
    goal = np.array([xy_m[0], xy_m[1], bottom_z_m]) + drop
    ok = servo(world, np.array([T_ee[0, 3], T_ee[1, 3], carry_z_m]), R, CLOSE)
    ok = servo(world, np.array([goal[0], goal[1], carry_z_m]), R, CLOSE) and ok
    ok = servo(world, goal, R, CLOSE) and ok
    world.release()
    return ok
