"""Geometric predicates over ground-truth poses, with LIBERO's thresholds (contact tests live in the world).

Conventions: ``right_of``/``left_of`` are seen from the third-person camera, which faces the robot across
the table as LIBERO's agentview does: right is world +y, left is world -y (LIBERO's ``plate_right_region``
lies at +y of its plate).
"""

from __future__ import annotations

import numpy as np

from runtime.geometry import FloatArray as Array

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
IN_SLACK_M = 0.01
"""``in(a, c)``: a's origin or the middle of its body lies in c's inner box grown by this much."""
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


def in_box(T_world_a: Array, T_world_c: Array, inner_box_m: tuple[Array, Array]) -> bool:
    """The position of ``T_world_a`` inside container c's inner box (min, max in c's frame), grown by
    ``IN_SLACK_M``."""
    p_c = np.linalg.inv(T_world_c) @ np.append(T_world_a[:3, 3], 1.0)
    lo, hi = np.asarray(inner_box_m[0]) - IN_SLACK_M, np.asarray(inner_box_m[1]) + IN_SLACK_M
    return bool(np.all(p_c[:3] >= lo) and np.all(p_c[:3] <= hi))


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
