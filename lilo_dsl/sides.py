"""Room beside a fixed object: whether ``right_of``/``left_of`` can hold for a stove or a drawer where the
scene's layout puts it.

The simulator's side relations (``runtime/sim/predicates.py``) are world directions seen from the
third-person camera: ``right_of(a, b)`` puts a's centre beyond b's edge along world +y by at most
:data:`SIDE_BAND_M`, within b's x extent grown by :data:`SIDE_ALONG_SLACK_M`, a resting on what carries b.
A fixture's position is fixed by its layout region, so the checker can tell when that band has no room on
the table within the robot's reach for the object: a cabinet near the table's +y edge leaves no table to
its right. Objects that can move (a plate, a basket) may stand elsewhere by the time the step runs, so
only fixed ones (:attr:`~lilo_dsl.catalogue.ModelInfo.fixed`, and a cabinet's drawer) are judged.
"""

from __future__ import annotations

import math

from . import catalogue
from .layout import Layout, footprint_extent_m
from .scene import Scene

SIDES: dict[str, float] = {"right_of": 1.0, "left_of": -1.0}
"""Side relations → the world-y sign they point along (the simulator's ``SIDE_RELATIONS``)."""
SIDE_BAND_M = 0.15
"""How far beyond the target's edge the object's centre may lie (the simulator's ``SIDE_BAND_M``)."""
SIDE_ALONG_SLACK_M = 0.03
"""How far past the target's x extent the object's centre may lie (the simulator's ``SIDE_ALONG_SLACK_M``)."""
SIDE_CLEARANCE_M = 0.02
"""The room a release needs around the object's footprint, between it and the fixture and between it and
the table's edge: a release lets go a centimetre or two off its aim, and nothing may stand on the edge."""


def _fixed_region(layout: Layout, scene: Scene, name: str) -> tuple[str, str] | None:
    """(category whose footprint it has, region) of a fixed object: a fixture's drawer takes the cabinet's."""
    for fixture in layout.fixtures.values():
        if fixture.drawer == name:
            return fixture.category, fixture.region
    obj = scene.objects.get(name)
    if obj is None or name not in layout.place:
        return None
    info = catalogue.MODELS.get(obj.category)
    if info is None or not info.fixed:
        return None
    return obj.category, layout.place[name]


def _held_half_m(category: str) -> float | None:
    """The object's least half width over its turns about the vertical (its narrowest way in)."""
    info = catalogue.MODELS.get(category)
    if info is None:
        return None
    return max(info.half_footprint_m) if info.round_footprint else min(info.half_footprint_m)


def no_room_beside(scene: Scene, relation: str, obj: str, target: str) -> str | None:
    """Why ``relation(obj, target)`` cannot hold where the layout puts a fixed ``target``; None when it can
    (or when the target may move, the scene has no layout, or a category has no model).

    The most favourable case is judged: the target at the end of its region nearest the side, the object
    at its narrowest, its centre just clear of the target (:data:`SIDE_CLEARANCE_M`) and at the x in the
    band nearest the robot base. It must lie on the table with that clearance from the edge, and within
    :data:`~lilo_dsl.catalogue.REACH_M` of the base.
    """
    side = SIDES.get(relation)
    layout = scene.layout
    if side is None or layout is None or obj not in scene.objects:
        return None
    fixed = _fixed_region(layout, scene, target)
    half = _held_half_m(scene.objects[obj].category)
    if fixed is None or half is None or fixed[1] not in layout.regions:
        return None
    category, region_name = fixed
    region = layout.regions[region_name]
    ex, ey = footprint_extent_m(category, region.yaw_deg)
    cx, cy = layout.origin_m[0] + region.centre_m[0], layout.origin_m[1] + region.centre_m[1]
    edge = side * (cy - side * region.half_m[1]) + ey  # along the side, the nearest the edge can be
    y = edge + SIDE_CLEARANCE_M + half  # the object's centre, along the side
    (tx0, tx1), (ty0, ty1) = catalogue.TABLE_X_M, catalogue.TABLE_Y_M
    table_end = ty1 if side > 0 else -ty0
    words = "right" if side > 0 else "left"
    if y + half + SIDE_CLEARANCE_M > table_end:
        return (
            f"`{target}` stands {table_end - edge:.2f} m from the table's {words} edge; "
            f"`{obj}` needs {2 * (half + SIDE_CLEARANCE_M):.2f} m beside it"
        )
    x_lo = max(cx - region.half_m[0] - ex - SIDE_ALONG_SLACK_M, tx0 + half + SIDE_CLEARANCE_M)
    x_hi = min(cx + region.half_m[0] + ex + SIDE_ALONG_SLACK_M, tx1 - half - SIDE_CLEARANCE_M)
    x = min(max(0.0, x_lo), x_hi)
    reach = math.hypot(x, side * y)
    if reach > catalogue.REACH_M[1]:
        return (
            f"the table {words} of `{target}` lies {reach:.2f} m from the robot base, out of reach"
            f" (objects must lie within {catalogue.REACH_M[1]:g} m of it)"
        )
    return None
