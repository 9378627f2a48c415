"""Geometric predicates over ground-truth poses, with LIBERO's thresholds; :mod:`runtime.sim.checks`
adds the contact and rest tests and evaluates them on the world.

Conventions: ``right_of``/``left_of`` are seen from the third-person camera, which faces the robot across
the table as LIBERO's agentview does: right is world +y, left is world -y (LIBERO's ``plate_right_region``
lies at +y of its plate).
"""

from __future__ import annotations

import numpy as np

from runtime.geometry import FloatArray as Array

from .models import ObjectModel

PREDICATES: tuple[str, ...] = (
    "in",
    "on",
    "right_of",
    "left_of",
    "lifted",
    "open",
    "closed",
    "turned_on",
    "turned_off",
    "holding",
    "settled",
)
ARITY: dict[str, int] = {"in": 2, "on": 2, "right_of": 2, "left_of": 2}

LIFT_M = 0.03
"""``lifted(x)``: x rose at least this much over its marked height (the paper's pick check)."""
IN_WALL_TOL_M = 0.004
"""``in(a, c)``: a's body box may reach this far past c's inner walls (contacts sink a few millimetres
into the walls' collision margin); less than any wall is thick, so a body on a wall is outside."""
BELOW_RIM_M = 0.005
"""``in(a, c)``: a's lowest point lies at least this far below c's rim (the top of its inner box)."""
SUPPORT_NORMAL_Z = 0.3
"""A contact carries an object when the carrier's surface normal there is within about 72° of up (a
bowl nested in a bowl rests on the lower one's sloping wall, 63° from up); a wall touched from the side
carries nothing."""
ON_BELOW_SLACK_M = 0.005
"""``on(a, b)``: a's origin may sit at most this far below b's origin (z order)."""
CONTACT_M = 0.004
"""Bodies closer than this count as touching."""
SIDE_BAND_M = 0.15
"""``right_of(a, b)``: a's centre lies beyond b's edge by 0 to this much along the side axis."""
SIDE_ALONG_SLACK_M = 0.03
DRAWER_OPEN_M = 0.05
"""``open(drawer)``: pulled out at least this far (m); LIBERO's drawers open by about 0.15."""
DRAWER_CLOSED_M = 0.01
"""``closed(drawer)``: pushed in to within this much of fully closed (m)."""
KNOB_ON_RAD = 0.5
"""``turned_on(stove)``: knob at or past this angle (rad), LIBERO's flat-stove threshold."""
REST_LIN_M_S = 0.01
REST_ANG_RAD_S = 0.15


def on_xy(T_world_a: Array, T_world_b: Array, tolerance_m: float) -> bool:
    """a's origin within ``tolerance_m`` of b's in xy, and not below it (the geometric half of ``on``)."""
    d = T_world_a[:2, 3] - T_world_b[:2, 3]
    return bool(np.hypot(d[0], d[1]) <= tolerance_m and T_world_a[2, 3] >= T_world_b[2, 3] - ON_BELOW_SLACK_M)


def body_box(T_frame_obj: Array, m: ObjectModel) -> tuple[Array, Array]:
    """The centre (3,) and half extents (3,) along a frame's axes of an object's body, given its pose
    ``T_frame_obj`` (4, 4) in that frame: its model's footprint box (a cylinder of the larger half
    footprint for round ones) from its origin to ``height_m``."""
    R = T_frame_obj[:3, :3]
    half_h = m.height_m / 2.0
    centre = T_frame_obj[:3, :3] @ np.array([0.0, 0.0, half_h]) + T_frame_obj[:3, 3]
    if m.round_footprint:
        axis = R[:, 2]
        half = half_h * np.abs(axis) + max(m.half_footprint_m) * np.sqrt(np.clip(1.0 - axis**2, 0.0, 1.0))
    else:
        half = np.abs(R) @ np.array([m.half_footprint_m[0], m.half_footprint_m[1], half_h])
    return centre, half


def within_walls(centre_m: Array, half_m: Array, inner_lo_m: Array, inner_hi_m: Array) -> bool:
    """A body box (centre, half extents (3,), container frame) inside the inner box's walls in xy,
    within ``IN_WALL_TOL_M``."""
    lo, hi = centre_m[:2] - half_m[:2], centre_m[:2] + half_m[:2]
    return bool(np.all(lo >= inner_lo_m[:2] - IN_WALL_TOL_M) and np.all(hi <= inner_hi_m[:2] + IN_WALL_TOL_M))


def side_of(
    a_xy_m: Array, b_aabb_min_m: Array, b_aabb_max_m: Array, side: float, a_half_m: float = 0.0
) -> bool:
    """a's centre lies beside b: beyond b's edge along world y by 0..``SIDE_BAND_M`` (``side`` +1 right,
    -1 left), and within b's x extent grown by ``SIDE_ALONG_SLACK_M``.

    Args:
        a_xy_m: (2,) a's origin in the world.
        b_aabb_min_m: (3,) b's world AABB minimum.
        b_aabb_max_m: (3,) b's world AABB maximum.
        side: +1.0 for ``right_of``, -1.0 for ``left_of``.
        a_half_m: a's half width along y; its near edge must clear b's edge.
    """
    centre = (b_aabb_min_m + b_aabb_max_m) / 2.0
    half = (b_aabb_max_m - b_aabb_min_m) / 2.0
    beyond = side * (a_xy_m[1] - centre[1]) - half[1] - a_half_m
    along = abs(a_xy_m[0] - centre[0]) - half[0] - SIDE_ALONG_SLACK_M
    return bool(-a_half_m <= beyond <= SIDE_BAND_M and along <= 0.0)
