"""Scripted end-effector motions for the world's tests: servo with 7-D delta actions, top-down grasps."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from runtime.geometry import FloatArray as Array
from runtime.sim import SimWorld
from runtime.sim.bodies import HOME_Q_RAD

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


def go_home(world: SimWorld, duration_s: float = 0.8) -> None:
    """Move the arm to the home configuration along a straight joint-space path (as a reach would start
    from a planned configuration), so that delta-action servoing does not drift in the null space."""
    q0, q1 = world.joint_positions(), np.array(HOME_Q_RAD)
    t_s = np.linspace(0.0, duration_s, 9)
    s = 0.5 - 0.5 * np.cos(np.pi * t_s / duration_s)
    world.execute_joint_trajectory(t_s, q0 + s[:, None] * (q1 - q0))


def pick(world: SimWorld, name: str, lift_m: float = 0.10) -> bool:
    """From home, approach from 12 cm above, descend, close, lift by ``lift_m``; whether every motion
    arrived."""
    go_home(world)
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


def turn_knob(world: SimWorld, stove: str, turns: int = 8) -> None:
    """Grasp the knob's bar and twist it by ``turns`` × 0.15 rad about +z, then let go and retreat.

    The bar is grasped at the one of its two yaws within ±90° of the robot's x, which leaves joint 7 room
    for the twist (a face-down twist about +z turns joint 7 the other way).
    """
    K = world.switch_pose(stove)
    yaw = (yaw_of(K) + np.pi / 2.0) % np.pi - np.pi / 2.0
    R = face_down(yaw)
    grasp = K[:3, 3] + np.array([0.0, 0.0, 0.025])
    servo(world, grasp + np.array([0.0, 0.0, 0.1]), R, OPEN)
    servo(world, grasp, R, OPEN)
    world.set_gripper(True)
    for k in range(1, turns + 1):
        twist = Rotation.from_rotvec([0.0, 0.0, 0.15 * k]).as_matrix()
        servo(world, grasp, twist @ R, CLOSE, max_steps=10)
    world.release()


def put(world: SimWorld, name: str, target: str, offset_m: tuple[float, float, float]) -> None:
    """Pick ``name`` and set it down with its bottom at ``offset_m`` from the target's origin (x, y in the
    target's frame) above the target's top (z); then wait for it to settle."""
    assert pick(world, name, lift_m=0.15), f"pick {name}"
    T = world.object_pose(target)
    xy = (T @ np.array([offset_m[0], offset_m[1], 0.0, 1.0]))[:2]
    place_at(world, name, xy, world.object_aabb(target)[1][2] + offset_m[2])
    world.settle(1.0)


def push_drawer_closed(world: SimWorld, drawer: str) -> None:
    """Push a drawer that opens towards the robot (world -x) shut: closed fingers at its front, 5 cm above
    the table, moved along +x by 24 cm; then let go and retreat."""
    D = world.object_pose(drawer)
    lo, _ = world.object_aabb(drawer)
    R = face_down(np.pi / 2.0)
    world.set_gripper(True)
    start = np.array([lo[0] - 0.03, D[1, 3], 0.05])
    servo(world, start + np.array([0.0, 0.0, 0.1]), R, CLOSE)
    servo(world, start, R, CLOSE)
    for x in np.linspace(start[0], start[0] + 0.24, 12):
        servo(world, np.array([x, D[1, 3], 0.05]), R, CLOSE, max_steps=6)
    world.release()
