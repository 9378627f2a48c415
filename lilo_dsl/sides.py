"""Room beside an object that never moves: whether ``right_of``/``left_of`` can hold for a stove, a drawer
or a plate where the scene's layout puts it.

The simulator's side relations (``runtime/sim/predicates.py``) are world directions seen from the
third-person camera: ``right_of(a, b)`` puts a's centre beyond b's edge along world +y by at most
:data:`SIDE_BAND_M`, within b's x extent grown by :data:`SIDE_ALONG_SLACK_M`, a resting on what carries b.
An object that never moves stands where its layout region puts it, so the checker can tell when that band
has no room for the object: a cabinet near the table's +y edge leaves no table to its right, and a plate
7 cm from the cabinet leaves no spot between them. Objects never move when they are fixed
(:attr:`~lilo_dsl.catalogue.ModelInfo.fixed`, and a cabinet's drawer) or when their category cannot have
a kind in :data:`MOVED_KINDS`, the kind a skill needs to pick an object up (a plate, a basket). Objects
that can be picked (a bowl) may stand elsewhere by the time the step runs, so they are neither judged
nor in the way.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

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
MOVED_KINDS: frozenset[str] = frozenset({"graspable"})
"""The kinds of which an object needs one for a skill to move it: ``pick``'s ``obj`` needs ``graspable``
(``skills/libero.yaml``; every other skill moves only what the hand holds, or a fixture's joint).
``tests/lilo_dsl/test_sides.py`` checks this against the shipped library."""
HAND_HALF_WIDTH_M = 0.036
"""The least half width of the Panda hand's footprint seen from above (its collision box's half depth,
measured in the embedded simulator: 0.036 x 0.106 m around the grasp point, face down). The hand comes down
over the object's centre, so at any grasp yaw nothing fixed may stand nearer that centre than this (with
:data:`SIDE_CLEARANCE_M`): the hand, not the object, hits a cabinet beside a small object."""
GRID_M = 0.005
"""The step of the grid of centres searched for a free spot in a band; a gap narrower than this is no
room for a release that errs by a centimetre or two."""


def never_moves(category: str) -> bool:
    """Whether no skill moves an object of ``category``: a fixture, or a model that cannot be graspable."""
    info = catalogue.MODELS.get(category)
    return info is not None and (info.fixed or not (info.kinds & MOVED_KINDS))


def _fixed_region(layout: Layout, scene: Scene, name: str) -> tuple[str, str] | None:
    """(category whose footprint it has, region) of an object that never moves: a fixture's drawer takes
    the cabinet's."""
    for fixture in layout.fixtures.values():
        if fixture.drawer == name:
            return fixture.category, fixture.region
    obj = scene.objects.get(name)
    if obj is None or name not in layout.place:
        return None
    if not never_moves(obj.category):
        return None
    return obj.category, layout.place[name]


def _held_half_m(category: str) -> float | None:
    """The object's least half width over its turns about the vertical (its narrowest way in)."""
    info = catalogue.MODELS.get(category)
    if info is None:
        return None
    return max(info.half_footprint_m) if info.round_footprint else min(info.half_footprint_m)


@dataclass(frozen=True)
class _Blocker:
    """Where an object that never moves stands wherever its region puts it: a box (half extents ``hx``,
    ``hy``) or a disc (radius ``hx``) about its region's centre, and how near the released object's centre
    may come to it (``room_m``)."""

    words: str
    x_m: float
    y_m: float
    hx_m: float
    hy_m: float
    disc: bool
    room_m: float

    def distance_m(self, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
        """How far each point (world x, y) lies from what the blocker covers."""
        if self.disc:
            return np.asarray(np.hypot(xs - self.x_m, ys - self.y_m) - self.hx_m)
        dx = np.maximum(np.abs(xs - self.x_m) - self.hx_m, 0.0)
        dy = np.maximum(np.abs(ys - self.y_m) - self.hy_m, 0.0)
        return np.asarray(np.hypot(dx, dy))

    def near_face_m(self, side: float) -> float:
        """The blocker's face toward the side's negative end, along the side (``side`` times world y)."""
        return side * self.y_m - (self.hx_m if self.disc else self.hy_m)


def _covered(
    category: str, half_m: tuple[float, float], yaw_deg: tuple[float, float]
) -> tuple[float, float, bool]:
    """What a footprint covers at every pose of its region (region half size ``half_m``): a box's half
    extents when its yaw is one multiple of 90 degrees, else the disc inside it (radius, 0, True)."""
    info = catalogue.MODELS[category]
    hx, hy = info.half_footprint_m
    rx, ry = half_m
    lo, hi = yaw_deg
    turns = lo / 90.0
    if info.round_footprint or hi - lo > 1e-9 or abs(turns - round(turns)) > 1e-9:
        inner = max(hx, hy) if info.round_footprint else min(hx, hy)
        return inner - math.hypot(rx, ry), 0.0, True
    if round(turns) % 2:
        hx, hy = hy, hx
    return hx - rx, hy - ry, False


def _blockers(layout: Layout, scene: Scene, obj: str, target: str, half: float) -> list[_Blocker]:
    """The fixtures and the objects that never move, other than ``obj`` and ``target`` (and the cabinet
    of a drawer ``target``), each where it stands wherever its region puts it. The released object's
    centre must keep its half width (``half``) from each, its footprint clear of theirs. A fixture that
    nothing goes on (no ``surface`` kind: a cabinet, 0.26 m high, above any held object) must keep
    :data:`HAND_HALF_WIDTH_M` or that half width, whichever is more, plus :data:`SIDE_CLEARANCE_M` from it:
    the hand coming down over the object, a centimetre or two off its aim, hits its side. Low ones (a
    stove's 3 cm top, a plate) are passed over: a bowl put left of one stove, 17 cm from the other, and a
    moka pot right of a plate 11 cm from the table's edge were placed on three seeds of three."""
    found: list[tuple[str, str, str]] = []
    for key, fixture in layout.fixtures.items():
        if fixture.drawer != target:
            words = f"`{fixture.drawer}`'s {fixture.category}" if fixture.drawer else f"`{key}`"
            found.append((words, fixture.category, fixture.region))
    for name, region_name in layout.place.items():
        o = scene.objects.get(name)
        if name not in (obj, target) and o is not None and never_moves(o.category):
            found.append((f"`{name}`", o.category, region_name))
    out = []
    for words, category, region_name in found:
        region = layout.regions.get(region_name)
        info = catalogue.MODELS.get(category)
        if region is None or info is None:
            continue
        hx, hy, disc = _covered(category, region.half_m, region.yaw_deg)
        if hx <= 0.0 or (hy <= 0.0 and not disc):
            continue
        x = layout.origin_m[0] + region.centre_m[0]
        y = layout.origin_m[1] + region.centre_m[1]
        tall = info.fixed and "surface" not in info.kinds
        room = max(half, HAND_HALF_WIDTH_M) + SIDE_CLEARANCE_M if tall else half
        out.append(_Blocker(words, x, y, hx, hy, disc, room))
    return out


def no_room_beside(scene: Scene, relation: str, obj: str, target: str) -> str | None:
    """Why ``relation(obj, target)`` cannot hold where the layout puts a ``target`` that never moves
    (:func:`never_moves`); None when it can (or when the target may move, the scene has no layout, or a
    category has no model).

    The most favourable case is judged: the target at the end of its region nearest the side, the object
    at its narrowest, its centre just clear of the target (:data:`SIDE_CLEARANCE_M`) and at the x in the
    band nearest the robot base. Beside a fixture it must lie on the table with that clearance from the
    edge, and within :data:`~lilo_dsl.catalogue.REACH_M` of the base. Then some centre in the band (any
    pose of the target in its region, on the table, within reach, searched every :data:`GRID_M`) must be
    clear of every fixture and object that never moves, each taken where its region lets it cover least
    (:func:`_blockers` says how clear); the refusal names the one that blocks most of the band.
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
    pinned = catalogue.MODELS[category].fixed  # a fixture keeps SIDE_CLEARANCE_M from the table's edge
    ex, ey = footprint_extent_m(category, region.yaw_deg)
    cx, cy = layout.origin_m[0] + region.centre_m[0], layout.origin_m[1] + region.centre_m[1]
    edge = side * (cy - side * region.half_m[1]) + ey  # along the side, the nearest the edge can be
    y = edge + SIDE_CLEARANCE_M + half  # the object's centre, along the side
    (tx0, tx1), (ty0, ty1) = catalogue.TABLE_X_M, catalogue.TABLE_Y_M
    table_end = ty1 if side > 0 else -ty0
    words = "right" if side > 0 else "left"
    if pinned and y + half + SIDE_CLEARANCE_M > table_end:
        return (
            f"`{target}` stands {table_end - edge:.2f} m from the table's {words} edge; "
            f"`{obj}` needs {2 * (half + SIDE_CLEARANCE_M):.2f} m beside it"
        )
    x_lo = max(cx - region.half_m[0] - ex - SIDE_ALONG_SLACK_M, tx0 + half + SIDE_CLEARANCE_M)
    x_hi = min(cx + region.half_m[0] + ex + SIDE_ALONG_SLACK_M, tx1 - half - SIDE_CLEARANCE_M)
    x = min(max(0.0, x_lo), x_hi)
    reach = math.hypot(x, side * y)
    if pinned and reach > catalogue.REACH_M[1]:
        return (
            f"the table {words} of `{target}` lies {reach:.2f} m from the robot base, out of reach"
            f" (objects must lie within {catalogue.REACH_M[1]:g} m of it)"
        )
    blockers = _blockers(layout, scene, obj, target, half)
    if not blockers:
        return None
    far = min(side * cy + region.half_m[1] + ey + SIDE_BAND_M, table_end - half)
    xs, ss = np.meshgrid(_steps(x_lo, x_hi), _steps(y, far))
    xs, ys = xs.ravel(), side * ss.ravel()
    spots = np.hypot(xs, ys) <= catalogue.REACH_M[1]
    if not spots.any():
        return None
    clear = [b.distance_m(xs, ys) >= b.room_m for b in blockers]
    if (spots & np.logical_and.reduce(clear)).any():
        return None
    worst = min(range(len(blockers)), key=lambda k: int((spots & clear[k]).sum()))
    b = blockers[worst]
    gap = max(b.near_face_m(side) - edge, 0.0)
    return (
        f"`{target}` stands {gap:.2f} m from {b.words}; "
        f"`{obj}` needs {half + SIDE_CLEARANCE_M + b.room_m:.2f} m beside it"
    )


def _steps(lo: float, hi: float) -> np.ndarray:
    """``lo`` to ``hi`` by :data:`GRID_M`, both ends included (nothing when ``hi < lo``)."""
    if hi < lo:
        return np.zeros(0)
    n = max(1, math.ceil((hi - lo) / GRID_M))
    return np.linspace(lo, hi, n + 1)
