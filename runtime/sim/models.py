"""Object models built from primitives: real-world sizes, masses, friction and colours for every category.

Every model is described in its object frame: origin at the bottom centre (the resting point), z up, x along
the handle or long axis. Fixtures (stove, cabinet) have a fixed base and one joint; their front faces +x.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Literal

from runtime.geometry import quat_from_euler

Vec3 = tuple[float, float, float]
Rgba = tuple[float, float, float, float]
IDENTITY_QUAT: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)


@dataclass(frozen=True)
class Part:
    """One primitive of a model, in the frame of the link that carries it.

    ``size``: box → half extents (3,) m; cylinder → (radius, length) m, axis along the part's z; sphere →
    (radius,) m. Contacts are computed for ``collide`` parts only and ``visible`` parts are drawn: colour
    bands are visual only, and one simple solid stands in for them in the physics.
    """

    shape: Literal["box", "cylinder", "sphere"]
    size: tuple[float, ...]
    pos_m: Vec3
    rgba: Rgba
    quat_xyzw: tuple[float, float, float, float] = IDENTITY_QUAT
    collide: bool = True
    visible: bool = True


@dataclass(frozen=True)
class JointModel:
    """The single joint of a fixture: a moving link of parts, its axis and limits in the parent frame.

    The link frame sits at ``origin_m`` (parent frame) when ``q = 0``; ``q`` is metres for a prismatic and
    radians for a revolute joint. ``friction`` (N or N·m) holds the joint where it is left.
    """

    kind: Literal["prismatic", "revolute"]
    origin_m: Vec3
    axis: Vec3
    lower: float
    upper: float
    parts: tuple[Part, ...]
    mass_kg: float
    friction: float


@dataclass(frozen=True)
class ObjectModel:
    """A category's geometry and physics.

    Attributes:
        category: The category name used by scene manifests (``black_bowl``).
        parts: Primitives of the base link, in the object frame.
        mass_kg: Mass of the base; 0 makes a fixed fixture.
        friction: Lateral friction coefficient.
        half_footprint_m: Half extents (x, y) of the footprint in the object frame, for spacing and bands.
        height_m: Height of the top above the origin.
        inner_box_m: For containers, the inner box (min (3,), max (3,)) in the object (or joint link) frame.
        on_tolerance_m: xy distance within which another object counts as ``on`` this one.
        joint: The fixture's joint, if any.
        joint_name: What the joint's link is called in scenes (``bottom_drawer``, ``knob``).
        spinning_friction: Torsional friction (m).
        rolling_friction: Rolling friction (m): this body's share of the resisting lever on each of its
            contacts, to which pybullet adds the other body's (``rf_a * friction_b + rf_b * friction_a``).
            The table and the finger pads have none of their own. Cans: :data:`CAN_ROLLING_FRICTION_M`.
        com_m: Centre of mass in the object frame.
        round_footprint: Whether layouts treat the footprint as a circle of radius ``max(half_footprint_m)``.
        friction_anchor: pybullet's positional friction correction on its contacts: two nested bowls
            (many contact points between polygonal walls) otherwise creep across the table, and a
            stacked bowl climbs out of the one under it, in a dozen seconds of standing still.
        nest_rest_m: For a category whose objects nest (bowls), the height above one's bottom at which
            another of its category, let go centred over it, comes to rest inside it; None when they
            do not nest.
        headroom_m: For a fixture whose container slides into it (a cabinet's drawer), the height above
            the container's inner floor that the fixture's front leaves for what stands in it as it
            closes; None where nothing limits it.
    """

    category: str
    parts: tuple[Part, ...]
    mass_kg: float
    friction: float
    half_footprint_m: tuple[float, float]
    height_m: float
    inner_box_m: tuple[Vec3, Vec3] | None = None
    on_tolerance_m: float = 0.03
    joint: JointModel | None = None
    joint_name: str | None = None
    spinning_friction: float = 0.002
    rolling_friction: float = 0.0002
    com_m: Vec3 = field(default=(0.0, 0.0, 0.0))
    round_footprint: bool = False
    friction_anchor: bool = False
    nest_rest_m: float | None = None
    headroom_m: float | None = None

    def open_inner_box(self, q: float) -> tuple[Vec3, Vec3] | None:
        """The part of the inner box (joint link frame) out of the fixture's body with the joint at ``q``:
        where a drawer pulled out ``q`` metres can be reached from above. The whole inner box for a
        container that does not slide out along +x (the fixture's front)."""
        if self.inner_box_m is None or self.joint is None:
            return self.inner_box_m
        j = self.joint
        if j.kind != "prismatic" or tuple(j.axis) != (1.0, 0.0, 0.0):
            return self.inner_box_m
        lo, hi = self.inner_box_m
        face_x = self.half_footprint_m[0] - (j.origin_m[0] + q)  # the body's front, in the link frame
        return (min(max(lo[0], face_x), hi[0]), lo[1], lo[2]), hi

    @property
    def graspable_width_m(self) -> float:
        """The narrower footprint width, the span a top-down grasp across the object closes on."""
        return 2.0 * min(self.half_footprint_m)


def _box(half: Vec3, pos: Vec3, rgba: Rgba, rpy: Vec3 = (0.0, 0.0, 0.0)) -> Part:
    return Part("box", half, pos, rgba, tuple(quat_from_euler(*rpy)))  # type: ignore[arg-type]


def _cyl(radius: float, length: float, z0: float, rgba: Rgba, xy: tuple[float, float] = (0.0, 0.0)) -> Part:
    return Part("cylinder", (radius, length), (xy[0], xy[1], z0 + length / 2.0), rgba)


def _ghost(part: Part) -> Part:
    """``part`` drawn but not touched: a colour band of a can, the fine facets of a mug."""
    return replace(part, collide=False)


def _solid(part: Part) -> Part:
    """``part`` touched but not drawn: the simple stand-in of visual-only parts."""
    return replace(part, visible=False)


def _ring(
    r_bottom: float, r_top: float, z0: float, z1: float, thickness: float, rgba: Rgba, n: int = 14
) -> list[Part]:
    """A wall of ``n`` boxes around the z axis, from radius ``r_bottom`` at ``z0`` to ``r_top`` at ``z1``."""
    tilt = math.atan2(r_top - r_bottom, z1 - z0)
    length = math.hypot(r_top - r_bottom, z1 - z0)
    r_mid = (r_bottom + r_top) / 2.0 + thickness / 2.0
    width = 2.0 * math.pi * (r_mid + thickness / 2.0) / n * 1.04
    parts = []
    for i in range(n):
        theta = 2.0 * math.pi * i / n
        pos = (r_mid * math.cos(theta), r_mid * math.sin(theta), (z0 + z1) / 2.0)
        # Extrinsic xyz: tilt about y (top outwards along the local radial x), then turn to the angle.
        parts.append(_box((thickness / 2.0, width / 2.0, length / 2.0), pos, rgba, (0.0, tilt, theta)))
    return parts


WHITE: Rgba = (0.93, 0.93, 0.91, 1.0)


CAN_ROLLING_FRICTION_M = 0.0013
"""Rolling friction of a can (m), 1.04 mm of lever on the table (friction 0.8; pybullet's combined value
on a contact is ``rf_a * friction_b + rf_b * friction_a`` and the table has none of its own).

The simulated contact of a round primitive on a flat box pushes a rolling body forward: its contact
manifold keeps points from the last few ticks, which lie behind the rolling axis and carry part of
the weight, a torque that grows with speed (measured with no rolling friction: a lying soup can at
0.15 m/s on the empty, level table gains 0.04 m/s per second, as if its lever were -0.2 mm, and -0.4
mm at 0.25 m/s; at four substeps a tick it is nearly gone, so it comes from the 240 Hz tick). At the
models' 0.0002 m (0.16 mm) a lying can set rolling sped up and rolled off the table. 1.04 mm outweighs
the push up to about 0.5 m/s and leaves 0.6 to 0.9 mm of resistance at the speeds a knocked or dropped
can rolls (0.1 to 0.3 m/s), a coefficient of about 0.02 (a soft, cloth-covered top): from 0.3 m/s a can
stops within 30 cm. On the cans, not the table: the table's own rolling friction (1 mm) also held back
a box lying against a wall that the pick tips away (1 of 4 picked, 3 needed). It adds 1.6 mm on the
finger pads (friction 1.2): a held can resists turning in the fingers by 1.6 mm times the grip force."""


def _can(category: str, radius: float, height: float, body: Rgba, band: Rgba, mass: float) -> ObjectModel:
    parts = (
        _ghost(_cyl(radius, height * 0.45, 0.0, body)),
        _ghost(_cyl(radius, height * 0.35, height * 0.45, band)),
        _ghost(_cyl(radius, height * 0.20, height * 0.80, body)),
        _solid(_cyl(radius, height, 0.0, body)),
    )
    return ObjectModel(
        category,
        parts,
        mass,
        0.9,
        (radius, radius),
        height,
        com_m=(0.0, 0.0, height / 2.0),
        round_footprint=True,
        rolling_friction=CAN_ROLLING_FRICTION_M,
    )


def _carton(category: str, half: Vec3, body: Rgba, band: Rgba, mass: float, cap: Rgba | None) -> ObjectModel:
    hx, hy, hz = half
    parts = [
        _ghost(_box((hx, hy, hz * 0.6), (0.0, 0.0, hz * 0.6), body)),
        _ghost(_box((hx, hy, hz * 0.25), (0.0, 0.0, hz * 1.45), band)),
        _ghost(_box((hx, hy, hz * 0.15), (0.0, 0.0, hz * 1.85), body)),
        _solid(_box((hx, hy, hz), (0.0, 0.0, hz), body)),
    ]
    height = 2.0 * hz
    if cap is not None:
        parts.append(_cyl(0.012, 0.022, height, cap))
        height += 0.022
    return ObjectModel(category, tuple(parts), mass, 0.9, (hx, hy), height, com_m=(0.0, 0.0, hz))


MUG_ROLLING_FRICTION_M = CAN_ROLLING_FRICTION_M
"""Rolling friction of a mug (m), the cans' (:data:`CAN_ROLLING_FRICTION_M`): at the models' 0.2 mm a mug
tipped by a pick's finger and let go by its tip guard wobbled on its base's rim (7 degrees, 3 rad/s, the
tilt turning round like a spun coin's) for 6 s, past the 2 s a step waits for its reference to come to
rest, and the retry planned its grasp from the pose of a mug in motion; set wobbling on the empty table
(6-12 degrees, 2.3-5 rad/s) a mug came to rest after up to 2.7 s, at 1.3 mm after at most 1.1 s."""


def _mug(category: str, lower: Rgba, upper: Rgba) -> ObjectModel:
    r_out, h, t = 0.040, 0.090, 0.005
    parts = [_cyl(r_out - 0.002, 0.008, 0.0, lower)]
    if upper == lower:
        parts += [_ghost(q) for q in _ring(r_out - t, r_out - t, 0.004, h, t, lower, n=12)]
    else:
        parts += [_ghost(q) for q in _ring(r_out - t, r_out - t, 0.004, h * 0.55, t, lower, n=12)]
        parts += [_ghost(q) for q in _ring(r_out - t, r_out - t, h * 0.55, h, t, upper, n=12)]
    parts += [_solid(q) for q in _ring(r_out - t, r_out - t, 0.004, h, t, lower, n=10)]
    handle = upper
    parts += [
        _ghost(_box((0.012, 0.006, 0.004), (r_out + 0.010, 0.0, 0.072), handle)),
        _ghost(_box((0.012, 0.006, 0.004), (r_out + 0.010, 0.0, 0.022), handle)),
        _ghost(_box((0.004, 0.006, 0.029), (r_out + 0.019, 0.0, 0.047), handle)),
        _solid(_box((0.013, 0.006, 0.029), (r_out + 0.010, 0.0, 0.047), handle)),
    ]
    return ObjectModel(
        category,
        tuple(parts),
        0.30,
        1.0,
        (r_out + 0.012, r_out),
        h,
        inner_box_m=((-r_out + t, -r_out + t, 0.008), (r_out - t, r_out - t, h)),
        com_m=(0.004, 0.0, 0.040),
        round_footprint=True,
        rolling_friction=MUG_ROLLING_FRICTION_M,
    )


def _bowl() -> ObjectModel:
    black: Rgba = (0.08, 0.08, 0.09, 1.0)
    parts = [_cyl(0.048, 0.006, 0.0, black)]
    parts += _ring(0.046, 0.061, 0.003, 0.032, 0.006, black, n=12)
    # A vertical band at the rim, so that parallel fingers clamping the wall keep the bowl level.
    parts += _ring(0.0625, 0.0625, 0.030, 0.052, 0.005, black, n=12)
    return ObjectModel(
        "black_bowl",
        tuple(parts),
        0.25,
        1.2,
        (0.071, 0.071),
        0.052,
        inner_box_m=((-0.05, -0.05, 0.006), (0.05, 0.05, 0.052)),
        com_m=(0.0, 0.0, 0.02),
        round_footprint=True,
        friction_anchor=True,
        nest_rest_m=0.028,  # settled centred in another: 2.4 cm below its rim (measured in the sim)
    )


def _plate() -> ObjectModel:
    parts = [_cyl(0.068, 0.008, 0.0, WHITE)]
    parts += [_ghost(q) for q in _ring(0.068, 0.090, 0.004, 0.018, 0.004, WHITE, n=14)]
    parts += [_solid(q) for q in _ring(0.068, 0.090, 0.004, 0.018, 0.004, WHITE, n=8)]
    return ObjectModel(
        "plate",
        tuple(parts),
        0.40,
        0.9,
        (0.092, 0.092),
        0.018,
        on_tolerance_m=0.05,
        com_m=(0.0, 0.0, 0.006),
        round_footprint=True,
    )


def _basket() -> ObjectModel:
    tan: Rgba = (0.70, 0.52, 0.30, 1.0)
    ix, iy, floor, wall_top, t = 0.14, 0.10, 0.010, 0.080, 0.008
    zc, hz = (floor + wall_top) / 2.0, (wall_top - floor) / 2.0
    parts = (
        _box((ix + t, iy + t, floor / 2.0), (0.0, 0.0, floor / 2.0), tan),
        _box((t / 2.0, iy + t, hz), (ix + t / 2.0, 0.0, zc), tan),
        _box((t / 2.0, iy + t, hz), (-ix - t / 2.0, 0.0, zc), tan),
        _box((ix, t / 2.0, hz), (0.0, iy + t / 2.0, zc), tan),
        _box((ix, t / 2.0, hz), (0.0, -iy - t / 2.0, zc), tan),
    )
    return ObjectModel(
        "basket",
        parts,
        0.80,
        0.9,
        (ix + t, iy + t),
        wall_top,
        inner_box_m=((-ix, -iy, floor), (ix, iy, wall_top)),
        on_tolerance_m=0.10,
        com_m=(0.0, 0.0, 0.025),
    )


MOKA_POT_ROLLING_FRICTION_M = 0.002
"""Rolling friction of a moka pot (m): at the models' 0.2 mm a pot let go beside a bowl stacked on another
(its bottom 5 cm over the table) wobbled on its base's rim (3 to 6 degrees, the tilt turning round like a
spun coin's) for more than 2 s after the release, and every retry of the place failed its check, the pot
beside the bowl but not settled. Set wobbling on the empty table as the mugs are (6-12 degrees, 2.5-5
rad/s), it was still moving after the 2 s a step waits at 0.2 mm and, for the 12 degrees at 5 rad/s, at
the cans' and mugs' 1.3 mm (:data:`CAN_ROLLING_FRICTION_M`; the pot is taller and heavier); at 2 mm it
came to rest within them every time."""


def _moka_pot() -> ObjectModel:
    steel: Rgba = (0.62, 0.63, 0.66, 1.0)
    dark: Rgba = (0.12, 0.12, 0.12, 1.0)
    parts = (
        _cyl(0.036, 0.060, 0.0, steel),
        _cyl(0.024, 0.012, 0.060, dark),
        _cyl(0.031, 0.055, 0.072, steel),
        _cyl(0.010, 0.012, 0.127, dark),
        _box((0.020, 0.006, 0.008), (0.050, 0.0, 0.112), dark),
        _box((0.006, 0.006, 0.024), (0.066, 0.0, 0.090), dark),
        _box((0.008, 0.004, 0.008), (-0.034, 0.0, 0.119), steel),
    )
    return ObjectModel(
        "moka_pot",
        parts,
        0.45,
        1.0,
        (0.036, 0.036),
        0.139,
        com_m=(0.0, 0.0, 0.055),
        round_footprint=True,
        rolling_friction=MOKA_POT_ROLLING_FRICTION_M,
    )


def _stove() -> ObjectModel:
    grey: Rgba = (0.25, 0.25, 0.27, 1.0)
    black: Rgba = (0.05, 0.05, 0.05, 1.0)
    knob_rgba: Rgba = (0.85, 0.85, 0.85, 1.0)
    top = 0.030
    parts = (
        _box((0.150, 0.120, top / 2.0), (0.030, 0.0, top / 2.0), grey),
        _cyl(0.070, 0.004, top - 0.002, black),
    )
    knob = JointModel(
        kind="revolute",
        origin_m=(0.140, 0.075, top),
        axis=(0.0, 0.0, 1.0),
        lower=0.0,
        upper=math.pi / 2.0,
        parts=(_cyl(0.018, 0.012, 0.0, knob_rgba), _box((0.024, 0.006, 0.012), (0.0, 0.0, 0.024), knob_rgba)),
        mass_kg=0.05,
        friction=0.05,
    )
    return ObjectModel(
        "stove", parts, 0.0, 0.9, (0.18, 0.12), top, on_tolerance_m=0.05, joint=knob, joint_name="knob"
    )


CABINET_FRONT_X_M = 0.130
DRAWER_TRAVEL_M = 0.22
HANDLE_HALF_M: Vec3 = (0.019, 0.020, 0.009)
"""Half extents of a drawer's pull (depth out of the front, width, height): narrower than the open
hand, so a face-down grasp pinches its ends, and deep enough that the fingers close on it clear of
the front (with the drawer shut the cabinet stands right above it, so nothing can reach behind it)."""


def _cabinet() -> ObjectModel:
    wood: Rgba = (0.93, 0.92, 0.88, 1.0)
    front: Rgba = (0.85, 0.82, 0.76, 1.0)
    handle: Rgba = (0.30, 0.30, 0.32, 1.0)
    hx, hy, h, t = CABINET_FRONT_X_M, 0.16, 0.26, 0.012
    rail_z, rail_half_z = 0.130, 0.006  # the front rail above the drawer's opening
    parts = (
        _box((hx, hy, t / 2.0), (0.0, 0.0, t / 2.0), wood),
        _box((hx, hy, t / 2.0), (0.0, 0.0, h - t / 2.0), wood),
        _box((hx, t / 2.0, h / 2.0), (0.0, hy - t / 2.0, h / 2.0), wood),
        _box((hx, t / 2.0, h / 2.0), (0.0, -hy + t / 2.0, h / 2.0), wood),
        _box((t / 2.0, hy, h / 2.0), (-hx + t / 2.0, 0.0, h / 2.0), wood),
        _box((t / 2.0, hy - t, rail_half_z), (hx - t / 2.0, 0.0, rail_z), wood),
        _box((t / 2.0, hy - t, 0.058), (hx - t / 2.0, 0.0, 0.190), front),
        _box((0.010, 0.040, 0.006), (hx + 0.010, 0.0, 0.195), handle),
    )
    # The drawer link frame is the bottom centre of its inner box, at the closed position.
    ix, iy, iz, w = 0.110, 0.135, 0.080, 0.008
    floor_z = 0.018
    x0 = hx - t - ix
    drawer_parts = (
        _box((ix + w, iy + w, w / 2.0), (0.0, 0.0, -w / 2.0), wood),
        _box((ix + w, w / 2.0, iz / 2.0), (0.0, iy + w / 2.0, iz / 2.0), wood),
        _box((ix + w, w / 2.0, iz / 2.0), (0.0, -iy - w / 2.0, iz / 2.0), wood),
        _box((w / 2.0, iy, iz / 2.0), (-ix - w / 2.0, 0.0, iz / 2.0), wood),
        _box((t / 2.0, hy - t - 0.002, 0.052), (ix + t / 2.0, 0.0, 0.044), front),
        _box(HANDLE_HALF_M, (ix + t + HANDLE_HALF_M[0], 0.0, 0.050), handle),
    )
    drawer = JointModel(
        kind="prismatic",
        origin_m=(x0, 0.0, floor_z + w),
        axis=(1.0, 0.0, 0.0),
        lower=0.0,
        upper=DRAWER_TRAVEL_M,
        parts=drawer_parts,
        mass_kg=1.0,
        friction=3.0,
    )
    return ObjectModel(
        "cabinet",
        parts,
        0.0,
        0.8,
        (hx, hy),
        h,
        inner_box_m=((-ix, -iy, 0.0), (ix, iy, iz)),
        joint=drawer,
        joint_name="drawer",
        headroom_m=rail_z - rail_half_z - (floor_z + w),  # the rail's underside over the drawer's floor
    )


RED: Rgba = (0.78, 0.08, 0.07, 1.0)

MODELS: dict[str, ObjectModel] = {
    m.category: m
    for m in (
        _can("alphabet_soup", 0.033, 0.100, (0.80, 0.10, 0.10, 1.0), WHITE, 0.35),
        _can("tomato_sauce", 0.036, 0.085, (0.55, 0.07, 0.05, 1.0), (0.20, 0.55, 0.15, 1.0), 0.32),
        _carton(
            "cream_cheese",
            (0.045, 0.028, 0.018),
            (0.70, 0.75, 0.82, 1.0),
            (0.10, 0.25, 0.60, 1.0),
            0.23,
            None,
        ),
        _carton("butter", (0.055, 0.026, 0.018), (0.98, 0.85, 0.30, 1.0), WHITE, 0.25, None),
        _carton(
            "chocolate_pudding",
            (0.040, 0.030, 0.030),
            (0.40, 0.22, 0.10, 1.0),
            (0.85, 0.70, 0.45, 1.0),
            0.15,
            None,
        ),
        _carton("ketchup", (0.032, 0.020, 0.068), RED, WHITE, 0.40, WHITE),
        _carton("milk", (0.032, 0.032, 0.075), WHITE, (0.15, 0.35, 0.80, 1.0), 0.45, (0.15, 0.35, 0.80, 1.0)),
        _carton(
            "orange_juice",
            (0.032, 0.032, 0.075),
            (0.98, 0.55, 0.05, 1.0),
            WHITE,
            0.45,
            (0.10, 0.55, 0.10, 1.0),
        ),
        _bowl(),
        _plate(),
        _basket(),
        _moka_pot(),
        _stove(),
        _cabinet(),
        _mug("white_mug", WHITE, WHITE),
        _mug("yellow_white_mug", WHITE, (0.98, 0.82, 0.15, 1.0)),
        _mug("red_mug", RED, RED),
    )
}
"""Every category the scenes use, by name. ``drawer`` is the joint link of ``cabinet``."""


def model(category: str) -> ObjectModel:
    """The model of ``category``; an unknown category is a :class:`KeyError` naming the known ones."""
    try:
        return MODELS[category]
    except KeyError:
        raise KeyError(
            f"no object model for category `{category}` (known: {', '.join(sorted(MODELS))})"
        ) from None
