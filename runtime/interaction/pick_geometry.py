"""The geometry a scripted pick plans its fingers from (:mod:`runtime.interaction.phases`): the line they
close along on a body lying on its side, whether a box fits between them turned a quarter, whether a
neighbour lies toward that line, a body's extents and the height of its top when it lies."""

from __future__ import annotations

import numpy as np

from runtime.geometry import FloatArray
from runtime.sim.models import model

from .grasps import DEFAULT_GRASP, GRASPS, GRIPPER_OPEN_M

CROWD_ACROSS_COS = 0.5
"""A neighbour within 60 degrees of the fingers' closing direction leaves a finger no room: nudge first."""
TURNED_GRASP_ROOM_M = 0.012
"""How much wider than a box's side the open fingers must be to grasp it across that side instead of
its usual one: 6 mm each side for a grasp planned a few millimetres off."""


def turned_grasp_fits(category: str, yaw_rad: float) -> bool:
    """Whether the box ``category`` fits between the open fingers across the side a quarter turn from
    its grasp's (``yaw_rad``: 0 closes along its y, so the turned grasp closes along its x)."""
    body = body_m(category)
    side = body[0] if abs(np.cos(yaw_rad)) >= abs(np.sin(yaw_rad)) else body[1]
    return bool(side <= GRIPPER_OPEN_M - TURNED_GRASP_ROOM_M)


def toward(closing_world: FloatArray, crowd_xy: FloatArray) -> bool:
    """Whether a neighbour in the world direction ``crowd_xy`` (2,) lies within 60 degrees of the line the
    fingers close along (``closing_world`` (3,)): a finger would go down between them."""
    c = np.array([closing_world[0], closing_world[1]])
    c = c / max(float(np.linalg.norm(c)), 1e-9)
    d = crowd_xy / max(float(np.linalg.norm(crowd_xy)), 1e-9)
    return bool(abs(float(c @ d)) >= CROWD_ACROSS_COS)


def across_world(category: str, T: FloatArray, R_world_obj: FloatArray) -> FloatArray:
    """The horizontal world direction (3,) the fingers close along to pick ``category`` lying (or on its
    top): square to a round body's axis; for a box, along its narrowest horizontal side (a carton lying
    is grasped across its width, not along its length)."""
    grasp = GRASPS.get(category, DEFAULT_GRASP)
    if grasp.round_body:
        across = np.cross([0.0, 0.0, 1.0], R_world_obj[:, 2])
        if np.linalg.norm(across) < 1e-3:  # standing (on its top): any yaw; keep the hand's
            across = (R_world_obj @ T[:3, :3])[:, 1].copy()
            across[2] = 0.0
    else:
        extents = body_m(category)
        level = [k for k in range(3) if abs(float(R_world_obj[2, k])) < np.cos(np.pi / 4.0)]
        k = min(level or [1], key=lambda i: extents[i])
        across = R_world_obj[:, k].copy()
        across[2] = 0.0
    out: FloatArray = across / max(float(np.linalg.norm(across)), 1e-9)
    return out


def body_m(category: str) -> FloatArray:
    """The full extents (3,) of ``category``'s body along its own axes (its model's footprint and height)."""
    m = model(category)
    hx, hy = m.half_footprint_m
    return np.array([2.0 * hx, 2.0 * hy, m.height_m])


def lying_top_m(category: str, R_world_obj: FloatArray) -> float:
    """How far the top of ``category``'s body, lying on its side, lies above its axis (metres): a round
    body's radius (the smaller half footprint: a mug's larger one reaches out to its handle's end)."""
    if GRASPS.get(category, DEFAULT_GRASP).round_body:
        return float(min(model(category).half_footprint_m))
    half = body_m(category) / 2.0
    return float(abs(R_world_obj[2, 0]) * half[0] + abs(R_world_obj[2, 1]) * half[1])
