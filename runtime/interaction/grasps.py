"""The embedded scripted policy's data table: per category, where it grasps, releases and pushes.

Every number is in the reference object's frame (origin at the bottom centre, z up, x along the long
axis or handle) and in metres. These describe the scripted controllers only; the skill library keeps
the approach offsets and the instructions.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from runtime.geometry import FloatArray, rot_z
from runtime.reaching.approach import object_yaw

from .servo import face_down, nearest_symmetric

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class Grasp:
    """A top-down grasp, given as where the held object sits in the gripper.

    Attributes:
        center_ee_m: the held object's origin in the end-effector frame (z points down the fingers,
            so z is the grasp height above the object's bottom; y is across the fingers).
        yaw_rad: gripper yaw about the object's z (0: the fingers close along the object's y).
        axisymmetric: the object looks the same at every yaw (a can, a bowl): any gripper yaw grasps it.
        world_yaw_rad: for an axisymmetric object, the gripper yaw in the world (robot base) frame to
            grasp at; None keeps the yaw the gripper arrives with. A bowl held by its rim is grasped on
            the side facing the robot, the hand reaching along the robot's x, where there is room.
        tip_guard: a tall object a finger landing on would push over (a can, a mug, the moka pot): the pick
            gives up (and backs off) when the object tips before the fingers close, so a retry finds
            it standing, not rolled away or lying where a place could not stand it up again.
        round_body: lying on its side, its body is round across its axis (a can, the moka pot, a mug):
            the fingers close square to the axis.
        height_m: for a body that is the same turned over (a carton, a can), its height (a tall carton's
            body's, without its cap): upside down
            it is grasped ``center_ee_m[2]`` above the face it now stands on, as upright. None: not
            picked upside down.
        lying_along_m: for a category picked lying (:data:`LYING_PICKS`), how far from its bottom along
            its axis the fingers close across it; None: ``center_ee_m[2]``, the upright grasp's height.
        lying_above_axis_m: for a category picked lying, how far above its axis (in the world's up) the
            tool-centre point closes: 0 for a body narrower than the open hand (a can), so the fingertips
            pass its widest line; for one about as wide as the hand opens (a mug, 8 cm), the fingertips
            close on a chord above its widest line, where it is narrower.
    """

    center_ee_m: Vec3
    yaw_rad: float = 0.0
    axisymmetric: bool = False
    world_yaw_rad: float | None = None
    tip_guard: bool = False
    round_body: bool = False
    height_m: float | None = None
    lying_along_m: float | None = None
    lying_above_axis_m: float = 0.0

    @property
    def along_lying_m(self) -> float:
        """How far along its axis from its bottom the fingers close on the object lying on its side."""
        return self.center_ee_m[2] if self.lying_along_m is None else self.lying_along_m

    def tcp_in_object(self, R_obj_ee: FloatArray) -> FloatArray:
        """The tool-centre point (3,) in the object frame for a gripper orientation (3, 3) in that frame."""
        out: FloatArray = -R_obj_ee @ np.asarray(self.center_ee_m)
        return out


MUG_GRASP = Grasp(
    (0.0, 0.0375, 0.072), tip_guard=True, round_body=True, lying_along_m=0.045, lying_above_axis_m=0.026
)
"""A mug (8 cm across, 9 cm tall, its handle along x) is grasped upright by its wall at the rim, away from
the handle. Lying on its side, knocked over by a failed attempt, it is grasped across its body near its
middle (the centre of mass), the tool-centre point 2.6 cm above its axis: the fingertips (1.1 cm below
it) close 1.5 cm above the axis, where the body is 7.4 cm across, inside the hand's 8 cm opening, above
the handle wherever it points but up (lying, a mug rolls onto its handle, below the axis; pointing up,
the handle stands between the fingers)."""

GRASPS: dict[str, Grasp] = {
    "alphabet_soup": Grasp(
        (0.0, 0.0, 0.065), axisymmetric=True, tip_guard=True, round_body=True, height_m=0.100
    ),
    "tomato_sauce": Grasp(
        (0.0, 0.0, 0.055), axisymmetric=True, tip_guard=True, round_body=True, height_m=0.085
    ),
    "cream_cheese": Grasp((0.0, 0.0, 0.022), height_m=0.036),
    "butter": Grasp((0.0, 0.0, 0.022), height_m=0.036),
    "chocolate_pudding": Grasp((0.0, 0.0, 0.035), height_m=0.060),
    # A tall carton is grasped high enough that the palm clears its cap (the hand's underside lies 3.5 cm
    # above the tool-centre point): lower, the descending palm pushes the carton over by 15-30 degrees,
    # and a carton held tilted falls off the plate or bowl it is stacked on. Lying, it is grasped nearer
    # its middle, where the fingers close across its body rather than past its end. Upside down (a failed
    # place lets it fall in the basket, where it leans on its cap), it is grasped as far below its bottom,
    # now on top, as upright below its body's top: ``height_m`` is the body's height without the cap.
    # Without one, its upright grasp was planned in its own turned-over frame, the fingers pointing up,
    # and knocked it over on every retry.
    "ketchup": Grasp((0.0, 0.0, 0.12), lying_along_m=0.10, height_m=0.136),
    "milk": Grasp((0.0, 0.0, 0.135), lying_along_m=0.11, height_m=0.150),
    "orange_juice": Grasp((0.0, 0.0, 0.135), lying_along_m=0.11, height_m=0.150),
    "black_bowl": Grasp((0.0, 0.061, 0.040), axisymmetric=True, world_yaw_rad=float(np.pi / 2.0)),
    # Lying (FALLEN_PICKS), across its base (7.2 cm) near the centre of mass, the fingertips passing
    # just above the axis: the upper body is narrower, but the handle stands out beside it.
    "moka_pot": Grasp(
        (0.0, 0.0, 0.100), tip_guard=True, round_body=True, lying_along_m=0.04, lying_above_axis_m=0.015
    ),
    "white_mug": MUG_GRASP,
    "yellow_white_mug": MUG_GRASP,
    "red_mug": MUG_GRASP,
}
"""Category → how the scripted policy grasps it."""

LYING_PICKS = frozenset(
    {"alphabet_soup", "tomato_sauce", "cream_cheese", "butter", "chocolate_pudding", "ketchup", "milk"}
    | {"orange_juice", "white_mug", "yellow_white_mug", "red_mug"}
)
"""Categories the scripted pick also grasps lying on their side (a can, box or mug knocked over by a failed
attempt): from above, across the body at :attr:`Grasp.along_lying_m` along its axis. Not the moka pot: a
place cannot stand it on the stove again, so its pick backs off before pushing it over (``tip_guard``), and
the coverage benchmark's failed attempt leaves it standing (:data:`FALLEN_PICKS`)."""

FALLEN_PICKS = frozenset({"moka_pot"})
"""Categories the scripted pick grasps lying only because nothing else picks them up once they lie: the
moka pot, let go tilted against a bowl or beside the stove by a noisy place, fell over, and every retry of
its upright pick failed (its tip guard backed off, or the fingers closed on nothing); picked across its
base it comes up (10 of 12 clean, 5 of 8 noisy, lying at any roll on the table)."""

PICKED_LYING = LYING_PICKS | FALLEN_PICKS
"""Every category the scripted pick grasps lying on its side."""


def is_box(category: str) -> bool:
    """Whether ``category`` is a box (a carton of :data:`LYING_PICKS`: not round lying, not the same at
    every yaw): its pick turns or nudges it away from a neighbour on a finger's side."""
    grasp = GRASPS.get(category, DEFAULT_GRASP)
    return category in LYING_PICKS and not grasp.axisymmetric and not grasp.round_body


LYING_TILT_RAD = (float(np.radians(45.0)), float(np.radians(135.0)))
"""The tilt of an object's z axis from the world's up at which it counts as lying on its side."""


def _tilt_rad(R_world_obj: FloatArray) -> float:
    return float(np.arccos(np.clip(R_world_obj[2, 2], -1.0, 1.0)))


def lies_on_its_side(R_world_obj: FloatArray) -> bool:
    """Whether an object of orientation ``R_world_obj`` (3, 3) lies on its side (:data:`LYING_TILT_RAD`)."""
    return LYING_TILT_RAD[0] < _tilt_rad(R_world_obj) < LYING_TILT_RAD[1]


def upside_down(R_world_obj: FloatArray) -> bool:
    """Whether an object of orientation ``R_world_obj`` (3, 3) stands on its top (tilted past
    :data:`LYING_TILT_RAD`)."""
    return _tilt_rad(R_world_obj) >= LYING_TILT_RAD[1]


def upright(R_world_obj: FloatArray) -> bool:
    """Whether an object of orientation ``R_world_obj`` (3, 3) stands on its bottom."""
    return _tilt_rad(R_world_obj) <= LYING_TILT_RAD[0]


DEFAULT_GRASP = Grasp((0.0, 0.0, 0.04))
"""The grasp assumed for a category missing from :data:`GRASPS`."""


@dataclass(frozen=True)
class Release:
    """Where a placed object's origin (its bottom centre) goes, in the target's frame, before letting go.

    Attributes:
        point_m: the release point of the held object's origin.
        rim_m: for a container narrower than the open hand, the height of its rim: the fingertips are
            let go above it (:data:`FINGERTIP_BELOW_TCP_M`, :data:`RIM_CLEARANCE_M`), so a release spot
            near a wall does not drive a finger into it.
    """

    point_m: Vec3
    rim_m: float | None = None


FINGERTIP_BELOW_TCP_M = 0.011
"""How far the fingertips reach below the tool-centre point (the Panda's ``panda_grasptarget``)."""
RIM_CLEARANCE_M = 0.01
"""Height of the fingertips over a container's rim at release."""

RELEASES: dict[tuple[str, str], Release] = {
    ("basket", "in"): Release((0.0, 0.0, 0.035), rim_m=0.080),
    ("plate", "on"): Release((0.0, 0.0, 0.030)),
    ("stove", "on"): Release((0.0, 0.0, 0.045)),
    ("black_bowl", "on"): Release((0.0, 0.0, 0.035)),
    ("drawer", "in"): Release((0.0, 0.0, 0.030)),
}
"""(target category, relation) → release point of the held object."""

SIDE_RELATIONS: dict[str, float] = {"right_of": 1.0, "left_of": -1.0}
"""Side relations → the world-y sign they point along (seen from the third-person camera: right is +y)."""


@dataclass(frozen=True)
class Beside:
    """Where a held object goes to stand beside a target: its distance along the side and its height."""

    distance_m: float
    height_m: float


BESIDE: dict[str, Beside] = {"plate": Beside(0.17, 0.015), "drawer": Beside(0.24, 0.015)}
"""Target category → the release of ``right_of`` / ``left_of`` (the side is a world direction). A drawer's
is its cabinet's half width (0.16 m) and the widest graspable's (a bowl, 0.071 m) with a centimetre to
spare: the object comes down clear of the cabinet's side wall, still within the predicate's band."""

DEFAULT_BESIDE = Beside(0.15, 0.015)


def approach_offset_m(
    relation: object, target_category: str, T_world_obj: FloatArray, offset_m: tuple[float, float, float]
) -> tuple[float, float, float]:
    """A step's approach offset (metres, in the reference object's yaw-only frame, as
    :func:`~runtime.reaching.approach.approach_pose` takes it) for a place of ``relation`` over a target
    of ``target_category`` at ``T_world_obj`` (4, 4). Beside a target (``right_of``/``left_of``, world
    directions) the library's offset is a world one, out along the side at least as far as the
    release's :data:`BESIDE` distance, turned into the target's yaw frame: the hand arrives over the
    side the release lets go at. Taken in the target's frame, it put the approach beside a cabinet
    turned a half turn (its front toward the robot) on the other side, over the cabinet; and 15 cm
    out, 9 cm short of the drawer's release, a spot moved along the drawer put it inside the
    cabinet's corner: every IK solution collided on every retry. Otherwise ``offset_m`` itself."""
    side = SIDE_RELATIONS.get(relation) if isinstance(relation, str) else None
    if side is None:
        return offset_m
    beside = BESIDE.get(target_category, DEFAULT_BESIDE)
    world = np.array([offset_m[0], side * max(abs(offset_m[1]), beside.distance_m), offset_m[2]])
    turned = rot_z(-object_yaw(T_world_obj)) @ world
    return (float(turned[0]), float(turned[1]), float(turned[2]))


FINGER_OUT_M = 0.027
"""How far a finger's outer face lies beyond the face of the object it grips, along the closing direction
(the Panda finger's collision mesh: 2.0 cm at the tool-centre point, 2.7 cm 3 cm above it)."""
FINGER_HALF_WIDTH_M = 0.015
"""Half a finger's width across the closing direction (its collision mesh)."""
FINGER_TOP_ABOVE_TCP_M = 0.035
"""Where the fingers end and the hand begins, above the tool-centre point."""
GRIPPER_OPEN_M = 0.08
"""The open fingers' gap (the Panda's, 2 × 4 cm)."""
HAND_HALF_M = (0.036, 0.105)
"""The hand's half extents (across, along the fingers' closing direction) from the tool-centre point: it
is 21 cm long across its fingers."""

HAND_HALF_HEIGHT_M = 0.03
"""Half the hand's height above the fingers (the Panda hand, about 6 cm from the fingers to the flange)."""


def open_hand_boxes(opening_m: float) -> list[tuple[FloatArray, FloatArray]]:
    """The open hand as boxes in the end-effector frame (z down the fingers, y along their closing
    direction): each finger (``opening_m`` apart, :data:`FINGER_OUT_M` thick, from its tip up to the
    hand) and the hand above them, each ``(T_ee_box (4, 4), half extents (3,))``."""
    up = (FINGER_TOP_ABOVE_TCP_M + FINGERTIP_BELOW_TCP_M) / 2.0
    finger_z = (FINGERTIP_BELOW_TCP_M - FINGER_TOP_ABOVE_TCP_M) / 2.0
    finger_y = opening_m / 2.0 + FINGER_OUT_M / 2.0
    finger_half = np.array([FINGER_HALF_WIDTH_M, FINGER_OUT_M / 2.0, up])
    hand = np.array([HAND_HALF_M[0], HAND_HALF_M[1], HAND_HALF_HEIGHT_M])
    out: list[tuple[FloatArray, FloatArray]] = []
    for centre, half in (
        ((0.0, finger_y, finger_z), finger_half),
        ((0.0, -finger_y, finger_z), finger_half),
        ((0.0, 0.0, -FINGER_TOP_ABOVE_TCP_M - HAND_HALF_HEIGHT_M), hand),
    ):
        T = np.eye(4)
        T[:3, 3] = centre
        out.append((T, half))
    return out


RIM_SIDES = 24
"""How many sides (every 15 degrees) a rim grasp (:attr:`Grasp.world_yaw_rad`) is tried at for room."""
RIM_RAISES_M = (0.0, 0.005, 0.010)
"""How much higher than its nominal height a rim grasp may close, lowest first: the fingers still
cover a bowl's 2.2 cm rim band from 1 cm up, and the hand, 7.5 cm above the bowl's bottom at the
nominal height, clears a drawer's walls (8 cm) or a basket's (7 cm over its floor) only raised."""
RIM_ROOM_M = 0.008
"""The room a rim grasp's fingers and hand must keep from everything but the grasped object (the
drawer's front, a basket's walls, the rim of a bowl the grasped one stands in) for its side to be
taken at a height, the nominal side first: the point is planned a few millimetres off, and the noisy
policy's is off by 8 mm. More room counts the same."""


RIM_CLOSED_M = 0.013
"""The gap between the fingers closed on a bowl's rim, centred on the rim grasp's tool-centre point: twice
the 6.5 mm from it (6.1 cm from the bowl's axis) to the outer face of the rim's band (6.75 cm out). Closed
there at the nominal height, the outer finger's tip lies 5 mm over the rim of a bowl the grasped one is
nested in (its band, at the same radius, ends 2.8 cm below the upper one's top), less where the upper one
nests tilted or pressed in; the open hand's boxes, 4 cm farther out, keep their room there."""


RIM_FROM_BASE_M = 0.28
"""How far from the robot's base (the world origin, horizontally) a rim grasp's tool-centre point must
close for its side to be taken while another side with the same room closes at least that far: nearer,
the low, face-down hand folds the elbow to its joint limit (the Panda's fourth joint within 0.1 rad of it
at 25 cm), where a noisy policy's steps are not followed and its descent does not converge. Over 16
noisy-80 trials of a lone bowl, its nominal side (toward the robot) closing 22, 26 and 30 cm out was
picked 4, 9 and 13 times, its far side 12 times at either of the first two; a failed pick that hooked
the rim dragged the bowl toward the robot, so every retry came down nearer still."""


def pick_finger_room_m(category: str, half_along_closing_m: float) -> float:
    """How far beyond ``category``'s face, along the line its upright pick closes the fingers on, the
    open fingers come down: the open hand's half gap less the object's half extent along that line
    (``half_along_closing_m``), plus a finger's thickness (:data:`FINGER_OUT_M`). 0 for a grasp that
    is not centred on the object (a bowl or mug held by its rim)."""
    grasp = GRASPS.get(category, DEFAULT_GRASP)
    if abs(grasp.center_ee_m[0]) > 1e-9 or abs(grasp.center_ee_m[1]) > 1e-9:
        return 0.0
    return max(GRIPPER_OPEN_M / 2.0 - half_along_closing_m, 0.0) + FINGER_OUT_M


DEFAULT_RELEASE_CLEARANCE_M = 0.03
"""For a target missing from :data:`RELEASES`: release this far above the target's approach-free origin."""


@dataclass(frozen=True)
class Knob:
    """A switch turned by grasping its bar and twisting about the vertical axis through it.

    Attributes:
        point_m: tool-centre point on the bar.
        turn_rad: the knob angle a switch-on twists it to (switching off twists it back to 0).
    """

    point_m: Vec3
    turn_rad: float


KNOBS: dict[str, Knob] = {"stove": Knob((0.140, 0.075, 0.056), 1.0)}
"""Switch category → its knob. The stove's is turned on to 1.0 rad, twice ``turned_on``'s 0.5: at
1.35 the hand's length, across the bar, came within 0.5 mm of a moka pot standing beside the stove
(cooking_prep's layout) on 6 of 12 layouts; at 1.0 it keeps 3 mm or more."""


@dataclass(frozen=True)
class Slide:
    """A drawer moved along its axis: pushed closed with closed fingers, or pulled open by its front.

    Attributes:
        contact_m: tool-centre point where the motion starts (in front of the drawer, or on its edge).
        direction: unit direction of the motion in the drawer's frame.
        max_travel_m: the farthest the motion goes; it ends earlier once the drawer stops moving.
        grip: grasp at the contact before moving (pulling) instead of pushing with closed fingers.
        yaw_rad: gripper yaw at the contact.
        tilt_rad: tilt of the fingers toward the motion, about the horizontal axis across it, so the
            wrist stays back from the cabinet while the fingertips push low (negative: away from the
            motion, for a pull that moves away from the cabinet).
        above_m: where the hand lines up before it moves onto the contact, relative to the contact
            (a pull comes in from the front, level with its pull, and the fingers pass either side of it).
    """

    contact_m: Vec3
    direction: Vec3
    max_travel_m: float
    grip: bool = False
    yaw_rad: float = 0.0
    tilt_rad: float = 0.0
    above_m: Vec3 = (0.0, 0.0, 0.04)


CLOSES: dict[str, Slide] = {
    "drawer": Slide((0.165, 0.0, 0.050), (-1.0, 0.0, 0.0), 0.26, yaw_rad=float(np.pi), tilt_rad=0.6)
}
"""Articulated category → how to push it closed."""

OPENS: dict[str, Slide] = {
    "drawer": Slide(
        (0.147, 0.0, 0.050),
        (1.0, 0.0, 0.0),
        0.20,
        grip=True,
        yaw_rad=0.0,
        tilt_rad=-0.6,
        above_m=(0.05, 0.0, 0.02),
    )
}
"""Articulated category → how to pull it open: pinch its pull across its width (the fingers closing
along the front), the hand leaning out away from the cabinet above the drawer, and pull."""


def release_rotation(
    relation: str, R_obj_ee: FloatArray, R_world_obj: FloatArray, held_upright: bool = True
) -> FloatArray:
    """The gripper orientation (3, 3) at a place's release, in the target's frame, for a hand arriving at
    ``R_obj_ee`` (3, 3) over a target of orientation ``R_world_obj`` (3, 3): face down, of a yaw and
    its half turn the one nearer the arrival. Beside a target (``right_of``/``left_of``, a world-y
    direction) the fingers close along world x, square to the side: neither finger nor the hand, 21 cm
    long across its fingers, comes down between the held object and the target (a finger landed on a
    basket's wall, and the box was let go leaning on it, where no pick could get a finger beside it).
    Otherwise, and beside a target for an object held lying (``held_upright`` false: a carton picked
    after it fell over, grasped across its width), at the quarter turn of the target's axes nearest the
    arrival yaw (a box goes into a basket along its walls): square to the side, a lying carton's
    15-17 cm length would point at the target, and the release, which spaces it by its upright
    footprint, let it go over the basket's wall (0 of 5 beside the basket)."""
    if relation in SIDE_RELATIONS and held_upright:
        # face_down(yaw) closes the fingers along (sin yaw, -cos yaw, 0): world x at pi/2 - target yaw.
        yaw = float(np.pi / 2.0) - float(np.arctan2(R_world_obj[1, 0], R_world_obj[0, 0]))
        return nearest_symmetric(R_obj_ee, face_down(yaw))
    yaw_now = float(np.arctan2(R_obj_ee[1, 0], R_obj_ee[0, 0]))
    quarter = 0.0 if abs(np.cos(yaw_now)) >= abs(np.sin(yaw_now)) else float(np.pi / 2.0)
    return nearest_symmetric(R_obj_ee, face_down(quarter))


def approach_rotation(
    relation: object, R_world_approach: FloatArray, R_world_obj: FloatArray, held_upright: bool = True
) -> FloatArray:
    """The orientation (3, 3, world) a place's approach arrives at, given its face-down one at the
    target's yaw (``R_world_approach``) over a target of orientation ``R_world_obj`` (3, 3): beside a
    target (``right_of``/``left_of``) with the object held upright, the release's yaw
    (:func:`release_rotation`: the fingers along world x), face down in the world, so that the place
    does not turn the held object in its grasp on the way down. Turned there by a quarter turn at
    1.6 rad/s, a bowl held by its rim came to hang on the inner finger once let go, rose with the
    retreat and was set down nowhere (8 of 30 trials beside a bowl; arriving turned, 0 of 30).
    Otherwise ``R_world_approach`` (``on``/``in`` turn to the quarter turn of the target's axes nearest
    it, which the face-down approach at the target's yaw already is)."""
    if not isinstance(relation, str) or relation not in SIDE_RELATIONS or not held_upright:
        return np.asarray(R_world_approach, dtype=np.float64)
    R_yaw = rot_z(float(np.arctan2(R_world_obj[1, 0], R_world_obj[0, 0])))
    out: FloatArray = R_yaw @ release_rotation(relation, R_yaw.T @ R_world_approach, R_yaw, held_upright)
    return out


BESIDE_GAP_M = 0.015
"""The least gap a release beside a target leaves between the held object's footprint and the target's
(their models' footprints, the held one turned as the hand holds it): a basket's half width (10.8 cm)
and a box's length (4.5 cm half) do not fit in :data:`DEFAULT_BESIDE`'s 15 cm, and the box came down
on the basket's wall."""


def half_along(category: str, R_frame_body: FloatArray, direction: FloatArray) -> float | None:
    """Half the extent of ``category``'s footprint along a horizontal ``direction`` (3,) of a frame, its
    body turned by ``R_frame_body`` (3, 3) in that frame; None for a category without a model."""
    from runtime.sim.models import MODELS  # here: importing runtime.sim loads pybullet

    m = MODELS.get(category)
    if m is None:
        return None
    hx, hy = m.half_footprint_m
    if m.round_footprint:
        return float(max(hx, hy))
    d = np.asarray(direction, dtype=np.float64)
    return float(abs(d @ R_frame_body[:, 0]) * hx + abs(d @ R_frame_body[:, 1]) * hy)


def held_half_along(held_category: str, R_obj_ee: FloatArray, direction: FloatArray) -> float | None:
    """:func:`half_along` for an object held in its category's upright grasp by a gripper of orientation
    ``R_obj_ee`` (3, 3) in the frame of ``direction`` (the grasp closes the fingers along its y)."""
    grasp = GRASPS.get(held_category, DEFAULT_GRASP)
    return half_along(held_category, R_obj_ee @ face_down(grasp.yaw_rad).T, direction)


def beside_point(
    target_category: str, relation: str, R_world_obj: FloatArray, held_half_m: float | None = None
) -> FloatArray:
    """Where a ``right_of``/``left_of`` release puts the held object's bottom (3,), in the target's frame:
    :data:`BESIDE`'s distance along the world side (``R_world_obj`` (3, 3), the target's orientation),
    farther where the held object's footprint, ``held_half_m`` along the side, would come nearer the
    target's than :data:`BESIDE_GAP_M`, at :data:`BESIDE`'s height over the target's origin. The offset
    is a world one (along world y, straight up) turned into the target's frame: in the frame of a bowl
    tilted 11°, a point 15 cm along its y lay 3 cm lower in the world, under the table top, and the
    release pushed a moka pot into the table."""
    beside = BESIDE.get(target_category, DEFAULT_BESIDE)
    side_obj = R_world_obj.T @ np.array([0.0, SIDE_RELATIONS[relation], 0.0])
    side_obj[2] = 0.0
    side_obj = side_obj / max(float(np.linalg.norm(side_obj)), 1e-9)
    distance = beside.distance_m
    target_half = half_along(target_category, np.eye(3), side_obj)
    if held_half_m is not None and target_half is not None:
        distance = max(distance, target_half + held_half_m + BESIDE_GAP_M)
    world = np.array([0.0, SIDE_RELATIONS[relation] * distance, beside.height_m])
    out: FloatArray = R_world_obj.T @ world
    return out


def release_tcp(
    target_category: str,
    relation: str,
    held_category: str,
    R_obj_ee: FloatArray,
    R_world_obj: FloatArray,
    spot_m: FloatArray | None = None,
    held_bottom_ee_m: FloatArray | None = None,
) -> FloatArray:
    """The tool-centre point (3,) in the target frame that puts the held object at its release point.

    Args:
        target_category: the target's category.
        relation: ``in``, ``on``, ``right_of`` or ``left_of``.
        held_category: the held object's category (how it sits in the gripper).
        R_obj_ee: (3, 3) the gripper orientation at release, in the target frame.
        R_world_obj: (3, 3) the target frame's orientation in the world (sides are world directions).
        spot_m: (3,) an offset of the release point in the target frame (a free spot in a container
            that already holds something); None releases at the category's point.
        held_bottom_ee_m: (3,) where the held object's bottom is in the end-effector frame, as measured
            (:func:`~runtime.interaction.trials.held_bottom_in_ee`): it goes to the release point. None
            assumes the category's upright grasp (its origin at ``center_ee_m``).
    """
    rim_m: float | None = None
    if relation in SIDE_RELATIONS:
        side = R_world_obj.T @ np.array([0.0, SIDE_RELATIONS[relation], 0.0])
        side[2] = 0.0
        half = held_half_along(held_category, R_obj_ee, side / max(float(np.linalg.norm(side)), 1e-9))
        point = beside_point(target_category, relation, R_world_obj, half)
    else:
        release = RELEASES.get((target_category, relation))
        point = np.array(release.point_m if release else (0.0, 0.0, DEFAULT_RELEASE_CLEARANCE_M))
        rim_m = release.rim_m if release else None
    if spot_m is not None:
        point = point + np.asarray(spot_m, dtype=np.float64)
    nominal = GRASPS.get(held_category, DEFAULT_GRASP).center_ee_m
    held = nominal if held_bottom_ee_m is None else held_bottom_ee_m
    out: FloatArray = point - R_obj_ee @ np.asarray(held, dtype=np.float64)
    if rim_m is not None:
        out[2] = max(float(out[2]), rim_m + FINGERTIP_BELOW_TCP_M + RIM_CLEARANCE_M)
    return out
