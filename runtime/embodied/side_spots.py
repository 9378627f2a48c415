"""Release spots among what stands on the table or on a surface: beside a target (``right_of``/``left_of``)
and on a surface that already carries something, from the parts that come down there (the held object,
the fingers, the hand) and their clearance from the obstacles (:mod:`runtime.embodied.release_spots` has
the spots inside a container)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from runtime.interaction.grasps import (
    FINGER_HALF_WIDTH_M,
    FINGER_OUT_M,
    FINGER_TOP_ABOVE_TCP_M,
    FINGERTIP_BELOW_TCP_M,
    HAND_HALF_M,
)
from runtime.interpreter.protocols import FloatArray

from .release_spots import SPOT_APART_M, SPOT_GAP_M, SPOT_GRID_M, SPOT_TRIES, spread

if TYPE_CHECKING:
    from runtime.sim.models import ObjectModel

SIDE_MARGIN_M = 0.01
"""A side spot keeps this far inside the ``right_of``/``left_of`` band's limits (and off b's edge)."""
SIDE_REACH_M = (0.30, 0.70)
"""Radial distances from the robot base (m) a moved side spot keeps to: where a later pick reaches it (a
bowl moved to 0.80 m could not be picked again)."""
TIGHT_GRID_M = 0.001
"""Spacing along the side of the spots a release beside a target falls back to where no spot keeps
:data:`SPOT_GAP_M` (:func:`free_side_spots`), and the step their room is ranked in: the roomiest of
them lies within half a millimetre of the middle of the gap. On a 5 mm grid an alphabet soup can 6.9 cm
wide between a bowl and an open drawer's wall 8.2 cm apart (6.6 mm each side at the middle) had no
spot keeping :data:`TIGHT_ROOM_M` (the nearest kept 4.9 mm), was let go at the nominal point 3.5 cm
over the drawer's wall and fell into the drawer."""
TIGHT_ROOM_M = 0.005
"""The least gap those fallback spots keep from everything: a box let go with 1 mm to spare between a
bowl and an open drawer's wall came to rest on one of them every time (0 of 4), where the nominal release
beside them got it right once in two."""
LOW_OVERLAP_M = 0.008
"""The most a held object's footprint may reach over an obstacle lower than its bottom at a release
beside a target (one it passes over on the way down, and falls onto once let go): a box let go 6 mm
over a plate's rim slid off it and stood upright on the table, where a bowl let go 3.4 cm over a
stove's edge came to rest on it, tilted 20°."""
ON_CROWDED_SHARE = 0.9
"""An ``on`` release onto a surface that already carries something, or that a later step puts another
object on (:func:`free_surface_spots`), lets the held object's middle go up to this share of the target's
``on_tolerance_m`` from its middle (4.5 cm on a plate), the rest left for what it slides as it comes to
rest: at :data:`ON_SPOT_SHARE` (2.5 cm) a pudding box let go in a plate's middle left a mug no room; at
0.8 (4 cm) a mug beside a pudding box let go 4 cm out found no spot (3 of 3 seeds), at 0.9 both stayed on
the plate (3 of 3)."""
SURFACE_GRID_M = 0.005
"""Spacing of the candidate spots on a surface's top (:func:`free_surface_spots`): a plate's few
centimetres of room beside what stands on it are found to within half of this."""


def free_surface_spots(
    centre_xy_m: FloatArray,
    radius_m: float,
    held_half_m: FloatArray,
    obstacles: Sequence[Obstacle],
    parts: Sequence[Part],
    bottom_z_m: float,
    surface_lo_m: FloatArray,
    surface_hi_m: FloatArray,
    toward_xy_m: FloatArray | None = None,
    origin_from_centre_m: FloatArray | None = None,
    limit: int = SPOT_TRIES,
) -> list[FloatArray]:
    """Where on a surface's top to let an object go beside what already stands there (world xy (2,) of
    the held footprint's centre), best first: the spots on a :data:`SURFACE_GRID_M` grid whose held
    origin (the footprint's centre plus ``origin_from_centre_m``) lies within ``radius_m`` of
    ``centre_xy_m`` (where ``on`` accepts it), whose footprint (half extents ``held_half_m``) stays
    within the surface's xy box (``surface_lo_m``, ``surface_hi_m``), and where the held footprint and
    every part of ``parts`` (:class:`Part`: the fingers and the hand) keep :data:`SPOT_GAP_M` from every
    obstacle that reaches above that part's lowest point (:func:`side_clearance`, the held bottom at
    ``bottom_z_m``), the fingers and the hand too: a cream cheese box let go 7 mm from a soup can
    standing on a plate, free for the box alone, its fingers closing toward the can, knocked the can
    over. Ranked nearest ``toward_xy_m`` (None: ``centre_xy_m``) first, at most ``limit``,
    :func:`spread` apart (no farther than ``radius_m``); empty when no spot is free: a place there would
    come down on what stands on the surface and push it off."""
    centre = np.asarray(centre_xy_m, dtype=np.float64)
    offset = np.zeros(2) if origin_from_centre_m is None else np.asarray(origin_from_centre_m, float)
    half = np.asarray(held_half_m, dtype=np.float64)
    n = int(radius_m // SURFACE_GRID_M)
    steps = SURFACE_GRID_M * np.arange(-n, n + 1)
    xx, yy = np.meshgrid(steps, steps, indexing="ij")
    grid = np.stack([xx.ravel(), yy.ravel()], axis=1)
    grid = grid[np.hypot(grid[:, 0], grid[:, 1]) <= radius_m + 1e-9]
    spots = centre + grid - offset  # origins on the grid -> footprint centres
    lo, hi = np.asarray(surface_lo_m, dtype=np.float64)[:2], np.asarray(surface_hi_m, dtype=np.float64)[:2]
    on_top = np.all(spots - half >= lo - 1e-9, axis=1) & np.all(spots + half <= hi + 1e-9, axis=1)
    toward = centre if toward_xy_m is None else np.asarray(toward_xy_m, dtype=np.float64)
    rank = np.hypot(*(spots + offset - toward).T)
    every = [Part(np.zeros(2), half, 0.0), *parts[1:]]
    free = on_top & (side_clearances(spots, every, obstacles, bottom_z_m) >= SPOT_GAP_M)
    order = np.flatnonzero(free)[np.argsort(rank[free], kind="stable")]
    return spread([spots[k] for k in order], limit, min(SPOT_APART_M, radius_m))


@dataclass(frozen=True)
class Part:
    """One part of what comes down at a release beside a target, as a world-axis-aligned rectangle:
    the held object, the fingers around it, the hand above them.

    Attributes:
        offset_m: (2,) its centre's offset from the held footprint's centre, world xy.
        half_m: (2,) its half extents along world x and y.
        above_bottom_m: the height of its lowest point above the held object's bottom (the held
            object: 0); an obstacle lower than that passes under it.
    """

    offset_m: FloatArray
    half_m: FloatArray
    above_bottom_m: float
    disc_m: Disc | None = None
    """A disc that bounds the part too (its centre given, as ``offset_m`` is, from the held footprint's
    centre; the held object's: :func:`body_disc`); None: the rectangle alone bounds it."""


Disc = tuple[FloatArray, float]
"""A disc in world xy: its centre (2,) and radius (m)."""

Obstacle = (
    tuple[FloatArray, FloatArray]
    | tuple[FloatArray, FloatArray, float]
    | tuple[FloatArray, FloatArray, float, Disc]
)
"""An obstacle beside a release: its bounding box's lower and upper corners (2,) in world xy, its top's
height (m; left out: it reaches above every part) and, for a body standing upright, the disc (centre
(2,), radius; :func:`body_disc`) that bounds it too: the corners of a round body's box are empty, and two
round bodies whose boxes overlap on a diagonal may keep apart."""


def body_disc(m: ObjectModel, T_world_obj: FloatArray) -> Disc | None:
    """The disc (world xy centre (2,), radius) that holds every colliding part of a model standing at
    ``T_world_obj`` (4, 4): around its origin, out to the farthest those parts reach from its vertical
    axis as it stands (:func:`reach_from_axis_m`: a plate's or a bowl's rim, a mug's or a moka pot's
    handle, what a tilt adds). None for a body lying or tipped past
    :data:`~runtime.interaction.grasps.LYING_TILT_RAD`'s upright end, or one with a joint (a drawer
    slides out of its cabinet's box)."""
    from runtime.interaction.grasps import upright

    if m.joint is not None or not upright(T_world_obj[:3, :3]):
        return None
    return np.asarray(T_world_obj[:2, 3], dtype=np.float64).copy(), reach_from_axis_m(m, T_world_obj[:3, :3])


def reach_from_axis_m(m: ObjectModel, R_world_obj: FloatArray) -> float:
    """How far (m) any colliding part of a model turned by ``R_world_obj`` (3, 3) reaches in world xy from
    its origin: exact for a box (its corners), and for a cylinder (or a sphere) the farthest of its
    ends' (its centre's) centres plus its radius."""
    from runtime.geometry import matrix_from_quat_xyzw

    R_obj = np.asarray(R_world_obj, dtype=np.float64)
    reach = 0.0
    for part in m.parts:
        if not part.collide:
            continue
        R = R_obj @ matrix_from_quat_xyzw(np.asarray(part.quat_xyzw, dtype=np.float64))
        pos = R_obj @ np.asarray(part.pos_m, dtype=np.float64)
        if part.shape == "box":
            signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=np.float64)
            points = pos + (signs * np.asarray(part.size, dtype=np.float64)) @ R.T
            radius = 0.0
        else:
            half_length = part.size[1] / 2.0 if part.shape == "cylinder" else 0.0
            points = pos + np.array([[0.0, 0.0, -half_length], [0.0, 0.0, half_length]]) @ R.T
            radius = float(part.size[0])
        reach = max(reach, float(np.max(np.hypot(points[:, 0], points[:, 1]))) + radius)
    return reach


def side_clearance(
    xy_m: FloatArray, parts: Sequence[Part], obstacles: Sequence[Obstacle], bottom_z_m: float
) -> float:
    """The least gap (m; negative: overlap) between any part of a release with the held footprint's centre
    at ``xy_m`` (2,) and any obstacle that reaches above that part's lowest point, the held object's
    bottom at ``bottom_z_m``; infinite when none does."""
    return float(side_clearances(np.asarray(xy_m, dtype=np.float64)[None], parts, obstacles, bottom_z_m)[0])


def side_clearances(
    xy_m: FloatArray, parts: Sequence[Part], obstacles: Sequence[Obstacle], bottom_z_m: float
) -> FloatArray:
    """:func:`side_clearance` for each of the held footprint's centres ``xy_m`` (N, 2): (N,)."""
    xy = np.asarray(xy_m, dtype=np.float64)
    least: FloatArray = np.full(len(xy), np.inf)
    for part in parts:
        centre = xy + part.offset_m
        for obstacle in obstacles:
            top = obstacle[2] if len(obstacle) >= 3 else float("inf")
            if top > bottom_z_m + part.above_bottom_m:
                least = np.minimum(least, _gap(centre, part, obstacle))
    return least


def _gap(centre_m: FloatArray, part: Part, obstacle: Obstacle) -> FloatArray:
    """The gap (N,; negative: overlap) between a part centred at each of ``centre_m`` (N, 2) and an
    obstacle: each of the shapes bounding the part (its rectangle, its disc) against each bounding the
    obstacle (its box, its disc) gives a gap no larger than the bodies' own, and the largest of them is
    kept."""
    o_lo, o_hi = np.asarray(obstacle[0], dtype=np.float64), np.asarray(obstacle[1], dtype=np.float64)
    lo, hi = centre_m - part.half_m, centre_m + part.half_m
    gap: FloatArray = np.max(np.maximum(o_lo - hi, lo - o_hi), axis=1)
    disc: Disc | None = obstacle[3] if len(obstacle) == 4 else None
    own = None
    if part.disc_m is not None:  # the part's disc against the obstacle's box
        own = centre_m - part.offset_m + part.disc_m[0]
        out = np.maximum(np.maximum(o_lo - own, own - o_hi), 0.0)
        gap = np.maximum(gap, np.hypot(out[:, 0], out[:, 1]) - part.disc_m[1])
    if disc is not None:
        d_centre, d_radius = np.asarray(disc[0], dtype=np.float64), float(disc[1])
        out = np.maximum(np.abs(d_centre - centre_m) - part.half_m, 0.0)  # its disc against the rectangle
        gap = np.maximum(gap, np.hypot(out[:, 0], out[:, 1]) - d_radius)
        if own is not None and part.disc_m is not None:
            apart = np.hypot(*(d_centre - own).T)
            gap = np.maximum(gap, apart - d_radius - part.disc_m[1])
    return gap


def low_overlap(
    xy_m: FloatArray, held_half_m: FloatArray, obstacles: Sequence[Obstacle], bottom_z_m: float
) -> float:
    """How far (m; 0 where none) the held footprint (centre ``xy_m`` (2,), half extents ``held_half_m``
    (2,)) reaches over any obstacle whose top lies at or below its bottom at ``bottom_z_m``: what
    :func:`side_clearance` leaves out, and what the object falls onto once let go."""
    lo, hi = xy_m - held_half_m, xy_m + held_half_m
    deepest = 0.0
    for obstacle in obstacles:
        top = obstacle[2] if len(obstacle) >= 3 else float("inf")
        if top <= bottom_z_m:
            deepest = max(deepest, -float(np.max(np.maximum(obstacle[0] - hi, lo - obstacle[1]))))
    return deepest


def release_parts(
    held_half_m: FloatArray,
    tcp_from_centre_m: FloatArray,
    tcp_above_bottom_m: float,
    opening_m: float,
    closing_xy: FloatArray,
    held_disc_m: Disc | None = None,
) -> list[Part]:
    """The parts that come down at a release (:class:`Part`): the held footprint (half extents
    ``held_half_m`` (2,), world x and y; within ``held_disc_m`` too where given, its centre from the
    footprint's), the fingers (as wide apart as ``opening_m``, each reaching
    :data:`~runtime.interaction.grasps.FINGER_OUT_M` beyond, from their tips up to the hand) and the
    hand, both centred on the tool-centre point (``tcp_from_centre_m`` (2,) from the held footprint's
    centre, ``tcp_above_bottom_m`` above its bottom) and turned so that the fingers close along
    ``closing_xy`` (a world xy direction)."""
    along = np.abs(np.asarray(closing_xy, dtype=np.float64)) / max(float(np.linalg.norm(closing_xy)), 1e-9)
    across = along[::-1]

    def rect(half_across: float, half_along: float) -> FloatArray:
        out: FloatArray = half_along * along + half_across * across
        return out

    tcp = np.asarray(tcp_from_centre_m, dtype=np.float64)
    return [
        Part(np.zeros(2), np.asarray(held_half_m, dtype=np.float64), 0.0, held_disc_m),
        Part(
            tcp,
            rect(FINGER_HALF_WIDTH_M, opening_m / 2.0 + FINGER_OUT_M),
            tcp_above_bottom_m - FINGERTIP_BELOW_TCP_M,
        ),
        Part(tcp, rect(*HAND_HALF_M), tcp_above_bottom_m + FINGER_TOP_ABOVE_TCP_M),
    ]


def footprint_on_table(
    xy_m: FloatArray, half_m: FloatArray, table_lo_m: FloatArray, table_hi_m: FloatArray
) -> bool:
    """Whether a footprint (centre ``xy_m`` (2,), half extents ``half_m`` (2,), world) lies wholly
    within the table's top (its corners ``table_lo_m``, ``table_hi_m`` (2,))."""
    return bool(np.all(xy_m - half_m >= table_lo_m) and np.all(xy_m + half_m <= table_hi_m))


def free_side_spots(
    nominal_xy_m: FloatArray,
    b_lo_m: FloatArray,
    b_hi_m: FloatArray,
    side: float,
    held_half_m: FloatArray,
    obstacles: Sequence[Obstacle],
    table_lo_m: FloatArray,
    table_hi_m: FloatArray,
    origin_from_centre_m: FloatArray | None = None,
    limit: int = SPOT_TRIES,
    parts: Sequence[Part] | None = None,
    bottom_z_m: float = 0.0,
) -> list[FloatArray]:
    """Where beside b a release may let go (world xy (2,) of the held footprint's centre), best first:
    the nominal point when it is free, then the free spots inside the ``right_of``/``left_of`` band,
    nearest it first (at most ``limit`` in all, :func:`spread` apart). When none is free with the
    fingers and the hand (``parts``), those free for the held object alone. When none is free but some
    lie clear of the obstacles beyond :data:`SIDE_REACH_M`'s far end but nearer the base than the
    nominal point (a target near the table's far corner), those, nearest the base first: a later pick
    is likelier to reach them than the nominal point. When there are none of those either, the spots
    from b's edge out (every :data:`TIGHT_GRID_M`) that keep :data:`TIGHT_ROOM_M` from everything, with
    the fingers and the hand or else the held object alone, on the table, within reach and reaching at
    most :data:`LOW_OVERLAP_M` over anything lower than the release, the most room (in whole
    :data:`TIGHT_GRID_M` steps) first, of as much room the nearest the base: a box 9 cm long
    between a bowl and a cabinet 11 cm apart was let go at the nominal point instead, 3.5 cm into the
    cabinet's wall, and came to rest leaning on it, where no pick reached it again. When none of those is
    within reach either, those of them on the table (over anything lower or not) beyond
    :data:`SIDE_REACH_M`'s far end but nearer the base than the nominal point, nearest the base first:
    beside a plate 9 cm from the table's side edge, a moka pot's nominal point lay 81 cm from the base
    and over the edge, out of the arm's reach, where a spot on the table 72 cm out was reached and
    picked from again. Empty when no spot is.
    ``origin_from_centre_m`` (2,): where the held object's origin lies from its footprint's centre (a
    moka pot's handle puts them 2 cm apart): the band is the origin's.

    A spot is free when the held footprint (half extents ``held_half_m`` along world x and y) and every
    part of ``parts`` (:class:`Part`: the fingers and the hand, beside the held object; None: none)
    keep :data:`SPOT_GAP_M` from every obstacle that reaches above their lowest point
    (:func:`side_clearance`; an obstacle is ``(lo (2,), hi (2,)[, top])``, world, b among them where
    it counts), the held footprint, its bottom at ``bottom_z_m``, stays on the table and reaches at
    most :data:`LOW_OVERLAP_M` over any obstacle lower than that (:func:`low_overlap`), and it lies
    within :data:`SIDE_REACH_M` of the robot's base (at the world origin). Candidates lie along world
    y (``side`` +1 right, -1 left) with the held origin from :data:`SIDE_MARGIN_M` beyond b's edge out to
    the band's end, less that margin (:func:`_beyond`; the footprint may reach over b, where the
    clearance keeps it off what reaches above the release), and along x within b's extent and the
    band's slack: what the checks (:func:`runtime.sim.predicates.side_of`) accept. An obstacle with a
    disc (:func:`body_disc`) and a held part with one are apart by the most any of their bounding shapes
    are (:func:`side_clearance`).
    """
    from runtime.sim.predicates import SIDE_ALONG_SLACK_M  # importing runtime.sim loads pybullet

    held = Part(
        np.zeros(2), np.asarray(held_half_m, dtype=np.float64), 0.0, parts[0].disc_m if parts else None
    )
    every = [held, *(parts or [])[1:]] if parts else [held]

    def on_table(xy: FloatArray) -> bool:
        return footprint_on_table(xy, held_half_m, table_lo_m, table_hi_m)

    def lands(xy: FloatArray) -> bool:
        # Not over the edge of something lower than the release, where it would come to rest tilted.
        return low_overlap(xy, np.asarray(held_half_m), obstacles, bottom_z_m) <= LOW_OVERLAP_M

    def clear(xy: FloatArray, what: Sequence[Part]) -> bool:
        return on_table(xy) and side_clearance(xy, what, obstacles, bottom_z_m) >= SPOT_GAP_M and lands(xy)

    def placeable(xy: FloatArray) -> bool:
        # Within reach: the next step picks it up again from there.
        reach = SIDE_REACH_M[0] <= float(np.hypot(xy[0], xy[1])) <= SIDE_REACH_M[1]
        return reach and on_table(xy) and lands(xy)

    def free(xy: FloatArray, what: Sequence[Part]) -> bool:
        return placeable(xy) and clear(xy, what)

    nominal = np.asarray(nominal_xy_m, dtype=np.float64)
    centre, half = (b_lo_m + b_hi_m) / 2.0, (b_hi_m - b_lo_m) / 2.0
    ys = centre[1] + side * (half[1] + held_half_m[1] + _beyond(held_half_m[1], SIDE_MARGIN_M, SPOT_GRID_M))
    reach_x = max(float(half[0] + SIDE_ALONG_SLACK_M - SIDE_MARGIN_M), 0.0)
    xs = centre[0] + np.arange(-reach_x, reach_x + 1e-9, SPOT_GRID_M)
    offset = np.zeros(2) if origin_from_centre_m is None else np.asarray(origin_from_centre_m)
    candidates = np.array([[x, y] for x in xs for y in ys]) - offset  # origins in the band → centres
    order = np.argsort(np.linalg.norm(candidates - nominal, axis=1), kind="stable")
    ranked: list[FloatArray] = []
    for what in (every, [held]) if len(every) > 1 else ([held],):
        ranked = [nominal] if free(nominal, what) else []
        ranked += [candidates[k] for k in order if free(candidates[k], what)]
        if ranked:
            break
    if not ranked:
        out_to = float(np.hypot(*nominal))  # no farther out than the nominal point
        far = [c for c in candidates if SIDE_REACH_M[1] < float(np.hypot(*c)) < out_to and clear(c, [held])]
        ranked = sorted(far, key=lambda c: float(np.hypot(*c)))
    if not ranked:
        # No spot keeps SPOT_GAP_M: of those from b's edge out keeping TIGHT_ROOM_M, the most room first
        # (within SIDE_REACH_M).
        ys = centre[1] + side * (half[1] + held_half_m[1] + _beyond(held_half_m[1], 0.0, TIGHT_GRID_M))
        tight = np.array([[x, y] for x in xs for y in ys]) - offset
        rooms = []
        to_base = np.linalg.norm(tight, axis=1)
        for what in (every, [held]) if len(every) > 1 else ([held],):
            room = side_clearances(tight, what, obstacles, bottom_z_m)
            rooms.append(room)
            # The most room (in whole TIGHT_GRID_M steps) first; of as much room, the nearest the base.
            order = np.lexsort((to_base, -np.floor(room / TIGHT_GRID_M + 1e-6)))
            ranked = [tight[k] for k in order if room[k] >= TIGHT_ROOM_M and placeable(tight[k])]
            if ranked:
                break
        if not ranked:
            # None within SIDE_REACH_M either: those on the table beyond its far end but nearer the base
            # than the nominal point, nearest the base first (the reach finds which the arm gets to).
            out_to = float(np.hypot(*nominal))
            for room in rooms:
                near = [k for k in range(len(tight)) if room[k] >= TIGHT_ROOM_M and on_table(tight[k])]
                near = [k for k in near if SIDE_REACH_M[0] <= float(np.hypot(*tight[k])) < out_to]
                ranked = [tight[k] for k in sorted(near, key=lambda k: float(np.hypot(*tight[k])))]
                if ranked:
                    break
    return spread(ranked, limit)


def _beyond(held_half_y_m: float, start_m: float, step_m: float) -> FloatArray:
    """How far beyond b's edge (m) the held footprint's near side lies at the side spots' rows, every
    ``step_m`` from ``start_m`` out to :data:`SIDE_MARGIN_M` short of the band's end, and in from
    ``start_m`` down to where the held origin lies :data:`SIDE_MARGIN_M` beyond b's edge (the footprint
    then reaching over b by ``held_half_y_m`` less that): ``right_of``/``left_of`` take the held object's
    middle anywhere from b's edge out (:func:`runtime.sim.predicates.side_of`), and what stands there
    (b, where it reaches above the release) the clearance keeps off. A moka pot or a bowl beside a plate
    near the table's side edge had room only with its footprint reaching over the plate's side (its
    middle 1 to 4 cm beyond the plate's edge), which rows from its near side out did not reach."""
    from runtime.sim.predicates import SIDE_BAND_M  # importing runtime.sim loads pybullet

    inner, outer = SIDE_MARGIN_M - float(held_half_y_m), SIDE_BAND_M - SIDE_MARGIN_M
    first = start_m - step_m * np.floor((start_m - inner) / step_m + 1e-9)
    out: FloatArray = np.unique(np.r_[inner, np.arange(first, outer + 1e-9, step_m)])
    return out[out <= outer + 1e-9]
