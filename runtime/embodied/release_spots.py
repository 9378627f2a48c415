"""Release-spot geometry inside a container: where a place can let its object go there (and a tall
object's lane across a drawer), from footprints and obstacles given as arrays
(:mod:`runtime.embodied.releases` reads them from the world; beside a target and on a crowded surface:
:mod:`runtime.embodied.side_spots`)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from runtime.interpreter.protocols import FloatArray

if TYPE_CHECKING:
    from runtime.sim.models import ObjectModel

SPOT_GRID_M = 0.01
"""Spacing of the candidate release spots in a container's inner box."""
SPOT_GAP_M = 0.01
"""Least gap between a released object's footprint and an occupant's, or between spots worth packing."""
SPOT_WALL_M = 0.008
"""Least gap between a released object's footprint and the container's inner walls."""
GATHER_ROOM_M = 0.04
"""Along an axis where the object leaves room at least this wide (past :data:`SPOT_GAP_M`) when let go
at one end, it goes to that end, not the middle: room split on both sides of it holds less. The
narrowest object the scenes stand up is a ketchup carton, 4 cm across. A bowl let go in the middle of
a basket left 6 cm at either end, too little for a 7.2 cm can, and the can was let go on the bowl's
rim and fell out on every retry; at the basket's far end it leaves 11 cm."""
SPOT_TRIES = 4
"""At most this many release spots (the first one included) a reach tries before it fails for its
geometry: over each after the first it makes up to two plans (:data:`~runtime.embodied.reachers.
OTHER_SPOT_VARIANTS`), and a plan that finds no IK solution takes half a second to a second (measured
on a loaded two-core machine), so a hopeless reach costs a few seconds more than the first spot's four
approach yaws alone; four spots
:data:`SPOT_APART_M` apart reach 4 to 8 cm from the first one."""
SPOT_APART_M = 0.04
"""Least distance between two release spots a reach tries: a spot a centimetre or two from one that
failed puts the arm within as much of the same pose, and fails the same way."""
ON_SPOT_SHARE = 0.5
"""An ``on`` release tries spots this share of the target's ``on_tolerance_m`` from its release point:
the check accepts the object's middle anywhere within that tolerance, and half of it is left for
what the object slides or rocks as it comes to rest."""
ON_SPOT_TURNS = 8
"""Directions (evenly spaced) an ``on`` release's spots lie in around the nominal release point."""
OCCUPANT_SLACK_M = 0.02
"""An object counts as inside a container when its origin lies in the inner box grown by this (xy)."""
NEST_TOL_M = 0.01
"""A held object nests in an occupant of its category when let go over the occupant's middle, or this
near it where the walls keep the spot off it (a bowl let go 2 cm off another's middle came to rest
tilted on its rim, 4 cm higher)."""
SPOT_PREFER_WORLD_XY_M = (0.45, 0.0)
"""Of a free-standing container's equally good release spots, the one nearest this point is taken: the
middle of the arm's comfortable reach in front of its base. A near basket then fills from its far end
and a far one from its near end; the end nearest the base would put a release over the table's near
edge, where the elbow folds and a missed release drops the object off the table. A drawer fills from
the end nearest the base instead: its other end lies under the cabinet."""
HAND_WALL_SHORT_M = 0.015
"""The walls count for a later pick's hand (:func:`free_release_spots`) where they stand more than this
above its underside at the grasp: resting on them, it stops that much short of the grasp. A basket's
walls (7 cm) stop a box's hand 1.3 cm short, its fingers still 1.2 cm down the box's side, and it comes
up; a drawer's (8 cm) stop it 2.3 cm short, 2 mm of finger on the box: a cream cheese box let go toward
a side wall of a drawer, its 21 cm hand's line across the drawer, was picked out again in 0 of 6 layouts
(6 of 6 let go where the hand fits between the walls)."""


HEADROOM_SPARE_M = 0.003
"""An object let go standing in a drawer is pushed over (:func:`lying_lane_spots`, :func:`push_over`) when
its top comes within this of the drawer's headroom (:attr:`~runtime.sim.models.ObjectModel.headroom_m`):
an alphabet soup can standing 2 mm taller than it blocked the drawer's close."""
LANE_SPARE_M = 0.01
"""Room kept beyond the far end of an object pushed over in a drawer, lying across it, to its far wall."""
PUSH_GAP_M = 0.005
"""Gap between the pushing fingers and the side of the object they push over, where they come down."""
PUSH_BELOW_TOP_M = 0.02
"""The tool-centre point pushes this far below the top of the object it pushes over (the hand's
underside, :data:`~runtime.interaction.grasps.FINGER_TOP_ABOVE_TCP_M` above it, stays over the top)."""
PUSH_OVER_WALL_M = 0.005
"""The pushing fingertips keep this far above the drawer's walls as they come down beside the object."""
PUSH_PAST_M = 0.03
"""How far the pushing fingers go past where the object's far side stood: well past the tipping point
(the top of a 17 cm carton 6.4 cm wide tips over once it has moved about 6 cm)."""


def aligned_half_extents(R_c_o: FloatArray, half_footprint_m: Sequence[float]) -> FloatArray:
    """Half extents (2,) along a container's x and y of a footprint turned by ``R_c_o`` (3, 3)."""
    out: FloatArray = np.abs(R_c_o[:2, :2]) @ np.asarray(half_footprint_m, dtype=np.float64)
    return out


def held_footprint_half(R_c_held: FloatArray, m: ObjectModel) -> FloatArray:
    """Half extents (2,) along a container's x and y of an upright held object's footprint, turned by
    ``R_c_held`` (3, 3) as it will be at the release and grown by any tilt in the hand: a can held 13°
    askew reaches about a centimetre further each way (its bottom caught the basket's rim, which
    tipped the basket and knocked over what stood inside). A round object's footprint is the circle of
    its larger half extent whatever its yaw (turning it as a box took a bowl at 45° as 10 cm each way
    where it reaches 7.1 cm); any other's is its box turned."""
    from runtime.sim.predicates import body_box  # here: importing runtime.sim loads pybullet

    T_c_held = np.eye(4)
    T_c_held[:3, :3] = R_c_held
    _, tilted = body_box(T_c_held, m)
    if m.round_footprint:
        upright = np.full(2, max(m.half_footprint_m))
    else:
        upright = aligned_half_extents(R_c_held, m.half_footprint_m)
    out: FloatArray = np.maximum(upright, tilted[:2])
    return out


def turned_footprint_half(R_frame_held: FloatArray, m: ObjectModel) -> FloatArray:
    """Half extents (2,) along a frame's x and y of an upright held object's model footprint box turned by
    ``R_frame_held`` (3, 3), grown by what its tilt in the hand adds (:func:`held_footprint_half` less the
    same for it standing straight): for a round object its box, not the circle of its larger half
    extent that :func:`held_footprint_half` takes. A mug's circle (10.4 cm across, its handle's reach)
    left no room on a plate beside a pudding box, where the mug's body (8 cm) with its handle turned
    along the free side fits."""
    yaw = float(np.arctan2(R_frame_held[1, 0], R_frame_held[0, 0]))
    c, s = np.cos(yaw), np.sin(yaw)
    R_straight = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    grown = np.maximum(held_footprint_half(R_frame_held, m) - held_footprint_half(R_straight, m), 0.0)
    out: FloatArray = aligned_half_extents(R_frame_held, m.half_footprint_m) + grown
    return out


def spread(
    ranked: Sequence[FloatArray], limit: int = SPOT_TRIES, apart_m: float = SPOT_APART_M
) -> list[FloatArray]:
    """Of spots ranked best first, the first ``limit`` that lie at least ``apart_m`` (in xy) from every
    better one taken: the spots a reach tries in turn, the first of them the best."""
    out: list[FloatArray] = []
    for spot in ranked:
        if len(out) >= limit:
            break
        if all(float(np.hypot(*(spot[:2] - o[:2]))) >= apart_m for o in out):
            out.append(spot)
    return out


def free_release_spot(
    inner_lo_m: FloatArray,
    inner_hi_m: FloatArray,
    held_half_m: FloatArray,
    occupants: Sequence[tuple[FloatArray, FloatArray]],
    prefer_xy_m: FloatArray | None = None,
    tops_m: Sequence[float] | None = None,
    rest_limit_m: float | None = None,
    nests_m: Sequence[float | None] | None = None,
) -> FloatArray:
    """The best of :func:`free_release_spots`: where in a container to let an object go."""
    box = (inner_lo_m, inner_hi_m)
    return free_release_spots(*box, held_half_m, occupants, prefer_xy_m, tops_m, rest_limit_m, nests_m)[0]


def free_release_spots(
    inner_lo_m: FloatArray,
    inner_hi_m: FloatArray,
    held_half_m: FloatArray,
    occupants: Sequence[tuple[FloatArray, FloatArray]],
    prefer_xy_m: FloatArray | None = None,
    tops_m: Sequence[float] | None = None,
    rest_limit_m: float | None = None,
    nests_m: Sequence[float | None] | None = None,
    limit: int = SPOT_TRIES,
    pick_room_m: FloatArray | None = None,
    fingertips_m: float = 0.0,
    hand_half_m: FloatArray | None = None,
    hand_bottom_m: float = 0.0,
    occupant_picks_m: Sequence[tuple[FloatArray, FloatArray]] = (),
    gather_m: float = GATHER_ROOM_M,
) -> list[FloatArray]:
    """Where in a container to let an object go: a spot (3,) in the container frame, z the height
    above the inner floor the object comes to rest at (0 unless it goes on top of others).

    Candidates are a grid (symmetric about the middle, reaching the bounds) over the part of the
    inner box where the held footprint keeps :data:`SPOT_WALL_M` from the walls. A candidate is free
    when its footprint keeps :data:`SPOT_GAP_M` from every occupant's (axis-aligned rectangles in the
    container frame). Of the free ones, the spot nearest the walls along every axis where it leaves
    room for another object of this size or ``gather_m`` at the other end, and nearest the
    middle along the others, is taken: a container fills from its ends, and a large object goes to an
    end where what it leaves there holds a smaller one (ties: the spot nearest ``prefer_xy_m``). When
    none is free and the occupants' heights are given, the spot where the
    object rests lowest on the occupants it overlaps, if that keeps it in the container (its resting
    height within ``rest_limit_m``; ties: the spot farthest from the occupants): a seventh object
    goes on the boxes, not on the cans. An occupant the object nests in (``nests_m``) offers its middle
    (moved into the grid's bounds), where the object rests at that height instead of on its top: a
    second bowl goes into the one a drawer holds, low enough for the drawer to close over both.
    Otherwise the spot farthest from the occupants.

    With ``pick_room_m``, the free spots where a later pick's open fingers come down clear
    (:func:`pick_room_clear`) rank before the other free ones: a box let go 3-6 mm from a basket's
    wall along the line its fingers close on was never picked again (a finger landed on the wall);
    2.5 cm off, 1 of 1 clean picks failed, 3.8 cm off none. With ``hand_half_m``, so do the free
    spots where that pick's open hand, 21 cm long across its fingers, keeps off every occupant whose top
    stands above the hand's underside (:func:`hand_room_clear`): a butter box let go in a basket with
    the far end of its hand's line over a ketchup carton standing 2 cm from it was never picked again
    (the hand came down on the carton's top, 10 cm above the box, on every retry). The walls are not
    counted for the hand: a basket is narrower than the hand is long, and the hand pressing on its rim
    stops a centimetre short with the fingers still on the box. Walls higher than that above the hand's
    underside (a drawer's: :data:`HAND_WALL_SHORT_M`) count for it: the hand must fit between them.
    With ``occupant_picks_m``, so do the free spots whose footprint keeps off every one of those
    rectangles (where the occupants' later picks come down): a carton let go 2.6 cm from a butter
    box's side, along the line its fingers close on, left its pick no room.

    That spot comes first in the list; after it, while there are free spots, the next free ones in
    score order (at most ``limit`` in all, :func:`spread` apart): where a reach that cannot get over
    the first one goes instead.

    Args:
        inner_lo_m: (3,) the inner box's lower corner in the container frame.
        inner_hi_m: (3,) its upper corner.
        held_half_m: (2,) the held object's half extents along the container's x and y.
        occupants: (centre (2,), half extents (2,)) of every object already inside, container frame.
        prefer_xy_m: (2,) a point in the container frame that breaks ties (:data:`SPOT_PREFER_WORLD_XY_M`).
        tops_m: the height of each occupant's top above the inner floor, metres; None: unknown.
        rest_limit_m: the highest the object may rest above the inner floor and still be inside.
        nests_m: for each occupant, the height above the inner floor the object rests at let go
            centred over it, inside it (:attr:`~runtime.sim.models.ObjectModel.nest_rest_m`); None
            for one it does not nest in. None: it nests in none.
        limit: the most spots returned.
        pick_room_m: (2,) how far beyond the held footprint, each way along the container's x and y,
            a later upright pick's open fingers come down (:func:`~runtime.interaction.grasps.
            pick_finger_room_m` along the line they close on, 0 across it); None: no preference.
        fingertips_m: how high above the held object's bottom those fingertips close: a wall or an
            occupant lower than that passes under them.
        hand_half_m: (2,) the half extents, along the container's x and y, of that pick's hand around
            the held footprint's centre (:data:`~runtime.interaction.grasps.HAND_HALF_M`, turned as the
            fingers close); None: no preference.
        hand_bottom_m: how high above the held object's bottom the hand's underside comes down to: an
            occupant lower than that passes under it.
        occupant_picks_m: (centre (2,), half extents (2,)) of each place where an occupant's later
            pick comes down, container frame (:func:`~runtime.embodied.releases.occupant_pick_zones`).
        gather_m: the least room an object let go at one end must leave there for it to go to that
            end when another of its size does not fit (:data:`GATHER_ROOM_M`); ``inf``: only where
            another of its size fits.
    """
    lo, hi = np.asarray(inner_lo_m, dtype=np.float64)[:2], np.asarray(inner_hi_m, dtype=np.float64)[:2]
    mid = (lo + hi) / 2.0
    a = np.minimum(lo + held_half_m + SPOT_WALL_M, mid)
    b = np.maximum(hi - held_half_m - SPOT_WALL_M, mid)
    fingers = np.zeros(2) if pick_room_m is None else np.asarray(pick_room_m, dtype=np.float64)
    if float(np.asarray(inner_hi_m)[2] - np.asarray(inner_lo_m)[2]) <= fingertips_m:
        room_walls = np.zeros(2)  # the fingertips stay above the walls
    else:
        room_walls = fingers
    # The grid's points nearest the walls where the fingers (and the hand, where the walls count for
    # it) have room, so that the best of those is exact.
    a_room, b_room = lo + held_half_m + room_walls, hi - held_half_m - room_walls
    height = float(np.asarray(inner_hi_m)[2] - np.asarray(inner_lo_m)[2])
    hand_walls = None
    if hand_half_m is not None and height - hand_bottom_m > HAND_WALL_SHORT_M:
        hand_walls = (lo, hi)
    axes = []
    for k in (0, 1):
        n = int((b[k] - mid[k]) // SPOT_GRID_M)
        extra = [v for v in (a_room[k], b_room[k]) if a[k] < v < b[k]] if fingers[k] > 0.0 else []
        if hand_walls is not None and hand_half_m is not None:
            hand_k = float(hand_half_m[k])
            extra += [v for v in (lo[k] + hand_k, hi[k] - hand_k) if a[k] < v < b[k]]
        axes.append(np.unique(np.r_[mid[k] + SPOT_GRID_M * np.arange(-n, n + 1), a[k], b[k], extra]))
    xx, yy = np.meshgrid(axes[0], axes[1], indexing="ij")
    spots = np.stack([xx.ravel(), yy.ravel()], axis=1)
    # Each nest's spot: the occupant's middle moved into the bounds, kept only when that is near it.
    nests = list(nests_m) if nests_m is not None else [None] * len(occupants)
    nest_at: list[int | None] = []
    for (centre, _), nest in zip(occupants, nests, strict=True):
        spot = np.clip(centre, a, b)
        if nest is None or float(np.linalg.norm(spot - centre)) > NEST_TOL_M:
            nest_at.append(None)
            continue
        nest_at.append(len(spots))
        spots = np.vstack([spots, spot])
    clearance = np.full(len(spots), np.inf)
    for centre, half in occupants:
        apart = np.abs(spots - centre) - (held_half_m + half)
        clearance = np.minimum(clearance, apart.max(axis=1))
    room = (b - a) - SPOT_GAP_M >= np.minimum(2.0 * held_half_m, gather_m)
    span = np.maximum((b - a) / 2.0, 1e-9)
    toward_walls = np.abs(spots - mid) / span
    score = np.where(room, toward_walls, -toward_walls).sum(axis=1)
    toward = mid if prefer_xy_m is None else np.asarray(prefer_xy_m, dtype=np.float64)
    score = score - 1e-6 * np.linalg.norm(spots - toward, axis=1)
    free = clearance >= SPOT_GAP_M
    if free.any():
        if np.any(fingers > 0.0):
            walls = (lo, hi) if np.any(room_walls > 0.0) else None
            tops = list(tops_m) if tops_m is not None else [np.inf] * len(occupants)
            near = [o for o, top in zip(occupants, tops, strict=True) if top > fingertips_m]
            clear = pick_room_clear(spots, held_half_m, fingers, walls, near)
            score = score + np.where(clear, 1e3, 0.0)  # the clear ones first, in their own order
        if hand_half_m is not None:
            tops = list(tops_m) if tops_m is not None else [np.inf] * len(occupants)
            tall = [o for o, top in zip(occupants, tops, strict=True) if top > hand_bottom_m]
            clear = hand_room_clear(spots, hand_half_m, tall, hand_walls)
            score = score + np.where(clear, 1e3, 0.0)
        if occupant_picks_m:
            clear = pick_room_clear(spots, held_half_m, np.zeros(2), None, occupant_picks_m)
            score = score + np.where(clear, 1e3, 0.0)
        ranked = np.flatnonzero(free)[np.argsort(-score[free], kind="stable")]
        return spread([np.array([spots[k, 0], spots[k, 1], 0.0]) for k in ranked], limit)
    if tops_m is not None and rest_limit_m is not None and len(occupants):
        rest = np.zeros(len(spots))
        for (centre, half), top, nest, at in zip(occupants, tops_m, nests, nest_at, strict=True):
            under = (np.abs(spots - centre) - (held_half_m + half)).max(axis=1) < 0.0
            on_it = np.full(len(spots), float(top))
            if at is not None and nest is not None:
                on_it[at] = nest
            rest = np.where(under, np.maximum(rest, on_it), rest)
        fits = rest <= rest_limit_m
        if fits.any():
            # Lowest rest first; of equal rests (within a centimetre), the most clearance.
            key = np.where(fits, -np.round(rest, 2) * 1e3 + clearance, -np.inf)
            best = int(np.argmax(key))
            return [np.array([spots[best, 0], spots[best, 1], float(rest[best])])]
    best = int(np.argmax(clearance))
    return [np.array([spots[best, 0], spots[best, 1], 0.0])]


def lying_lane_spots(
    inner_lo_m: FloatArray,
    inner_hi_m: FloatArray,
    held_half_m: FloatArray,
    height_m: float,
    occupants: Sequence[tuple[FloatArray, FloatArray]],
    prefer_xy_m: FloatArray | None = None,
    limit: int = SPOT_TRIES,
) -> list[FloatArray]:
    """Release spots (3,, container frame, z 0) for an object too tall to stand in a drawer as it closes
    (:data:`HEADROOM_SPARE_M`), from which :func:`push_over` tips it over across the drawer: its footprint
    :data:`SPOT_WALL_M` from one side wall (the container's y), and the lane it falls into, from its
    footprint to ``height_m`` beyond its side facing the other wall and :data:`LANE_SPARE_M` more,
    inside the inner box and :data:`SPOT_GAP_M` from every occupant (centre (2,), half extents (2,)).
    Along x the spots lie on a grid (:data:`SPOT_GRID_M`, symmetric about the middle), those nearest the
    middle first; of the two walls, the one whose spots lie nearer ``prefer_xy_m`` first (the arm then
    pushes away from its base, where it reaches). At most ``limit``, :func:`spread` apart; empty when
    no lane is free or the drawer is too narrow for the object to lie across it.

    Args:
        inner_lo_m: (3,) the reachable part of the inner box's lower corner (container frame).
        inner_hi_m: (3,) its upper corner.
        held_half_m: (2,) the held object's half extents along the container's x and y.
        height_m: the held object's height, standing.
        occupants: (centre (2,), half extents (2,)) of every object already inside, container frame.
        prefer_xy_m: (2,) a point in the container frame that orders the walls (None: the middle).
        limit: the most spots returned.
    """
    lo, hi = np.asarray(inner_lo_m, dtype=np.float64)[:2], np.asarray(inner_hi_m, dtype=np.float64)[:2]
    half = np.asarray(held_half_m, dtype=np.float64)
    a, b = lo + half + SPOT_WALL_M, hi - half - SPOT_WALL_M
    if a[0] > b[0]:
        return []
    mid = (a[0] + b[0]) / 2.0
    n = int(((b[0] - a[0]) / 2.0) // SPOT_GRID_M)
    xs = np.unique(np.r_[mid + SPOT_GRID_M * np.arange(-n, n + 1), a[0], b[0]])
    xs = xs[np.argsort(np.abs(xs - mid), kind="stable")]
    toward = (lo + hi) / 2.0 if prefer_xy_m is None else np.asarray(prefer_xy_m, dtype=np.float64)
    walls = []
    for y in (float(a[1]), float(b[1])):
        spots = [np.array([x, y, 0.0]) for x in xs]
        walls.append([p for p in spots if lane_free(p, inner_lo_m, inner_hi_m, half, height_m, occupants)])
    walls.sort(key=lambda spots: float(np.linalg.norm(spots[0][:2] - toward)) if spots else np.inf)
    return spread([spot for spots in walls for spot in spots], limit)


def lane_free(
    spot_m: FloatArray,
    inner_lo_m: FloatArray,
    inner_hi_m: FloatArray,
    held_half_m: FloatArray,
    height_m: float,
    occupants: Sequence[tuple[FloatArray, FloatArray]],
) -> bool:
    """Whether an object standing at ``spot_m`` (3,, container frame; half extents ``held_half_m`` (2,)),
    pushed over toward the farther side wall (the container's y, :func:`push_over`), ends inside the inner
    box with :data:`LANE_SPARE_M` to spare, its lane (its footprint, out to ``height_m`` beyond its side
    facing that wall) :data:`SPOT_GAP_M` from every occupant (centre (2,), half extents (2,))."""
    lo, hi = np.asarray(inner_lo_m, dtype=np.float64)[:2], np.asarray(inner_hi_m, dtype=np.float64)[:2]
    spot, half = np.asarray(spot_m, dtype=np.float64)[:2], np.asarray(held_half_m, dtype=np.float64)
    s = 1.0 if spot[1] <= (lo[1] + hi[1]) / 2.0 else -1.0
    near = spot[1] - s * half[1]
    far = spot[1] + s * (half[1] + height_m + LANE_SPARE_M)
    if not lo[1] - 1e-9 <= far <= hi[1] + 1e-9:
        return False
    lane_c = np.array([spot[0], (near + far) / 2.0])
    lane_h = np.array([half[0], abs(far - near) / 2.0])
    return all(float(np.max(np.abs(lane_c - c) - (lane_h + h))) >= SPOT_GAP_M for c, h in occupants)


def push_over(
    spot_m: FloatArray,
    inner_lo_m: FloatArray,
    inner_hi_m: FloatArray,
    held_half_m: FloatArray,
    height_m: float,
    finger_out_m: float,
    fingertip_below_m: float,
) -> FloatArray:
    """For an object let go standing at ``spot_m`` (3,) (one of :func:`lying_lane_spots`, container
    frame): where the closed fingers push it over across the drawer, as (6,) the tool-centre point's start
    and end in the container frame. They come down beside its side facing the nearer side wall,
    :data:`PUSH_GAP_M` off it (``finger_out_m``: how far the fingers reach from the tool-centre point
    toward it), :data:`PUSH_BELOW_TOP_M` below its top but with the fingertips (``fingertip_below_m``
    under the tool-centre point) :data:`PUSH_OVER_WALL_M` over the walls, and move across to
    :data:`PUSH_PAST_M` past where its other side stood."""
    lo, hi = np.asarray(inner_lo_m, dtype=np.float64), np.asarray(inner_hi_m, dtype=np.float64)
    spot = np.asarray(spot_m, dtype=np.float64)
    half_y = float(np.asarray(held_half_m)[1])
    s = 1.0 if spot[1] <= (lo[1] + hi[1]) / 2.0 else -1.0  # toward the farther wall
    z = max(float(lo[2]) + height_m - PUSH_BELOW_TOP_M, float(hi[2]) + fingertip_below_m + PUSH_OVER_WALL_M)
    start = np.array([spot[0], spot[1] - s * (half_y + PUSH_GAP_M + finger_out_m), z])
    end = start + np.array([0.0, s * (PUSH_GAP_M + 2.0 * half_y + PUSH_PAST_M), 0.0])
    out: FloatArray = np.r_[start, end]
    return out


def pick_room_clear(
    spots_m: FloatArray,
    held_half_m: FloatArray,
    room_m: FloatArray,
    walls_m: tuple[FloatArray, FloatArray] | None,
    occupants: Sequence[tuple[FloatArray, FloatArray]],
) -> NDArray[np.bool_]:
    """For spots (N, 2) of a held footprint's centre (half extents ``held_half_m`` (2,)) in a container
    frame: whether that footprint grown by ``room_m`` (2,) each way (where a later pick's open fingers
    come down) stays inside the walls (``walls_m``: the inner box's lower and upper xy corners; None:
    the fingers pass over them) and off every occupant's footprint (centre (2,), half extents (2,))."""
    grown = np.asarray(held_half_m, dtype=np.float64) + np.asarray(room_m, dtype=np.float64)
    spots = np.asarray(spots_m, dtype=np.float64)
    ok = np.ones(len(spots), dtype=bool)
    if walls_m is not None:
        lo, hi = walls_m
        ok &= np.all(spots - grown >= np.asarray(lo)[:2] - 1e-9, axis=1)
        ok &= np.all(spots + grown <= np.asarray(hi)[:2] + 1e-9, axis=1)
    for centre, half in occupants:
        ok &= (np.abs(spots - centre) - (grown + half)).max(axis=1) >= 0.0
    return ok


def hand_room_clear(
    spots_m: FloatArray,
    hand_half_m: FloatArray,
    occupants: Sequence[tuple[FloatArray, FloatArray]],
    walls_m: tuple[FloatArray, FloatArray] | None = None,
) -> NDArray[np.bool_]:
    """For spots (N, 2) of a held footprint's centre in a container frame: whether a later pick's hand,
    of half extents ``hand_half_m`` (2,) around that centre, keeps off every occupant's footprint
    (centre (2,), half extents (2,)) and inside the walls (``walls_m``: the inner box's lower and upper
    xy corners; None: the hand passes over them)."""
    spots = np.asarray(spots_m, dtype=np.float64)
    ok = np.ones(len(spots), dtype=bool)
    if walls_m is not None:
        half = np.asarray(hand_half_m, dtype=np.float64)
        ok &= np.all(spots - half >= np.asarray(walls_m[0])[:2] - 1e-9, axis=1)
        ok &= np.all(spots + half <= np.asarray(walls_m[1])[:2] + 1e-9, axis=1)
    for centre, half in occupants:
        ok &= (np.abs(spots - centre) - (np.asarray(hand_half_m) + half)).max(axis=1) >= 0.0
    return ok
