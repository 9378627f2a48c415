"""The embedded policy's skill plans: each skill of ``skills/libero.yaml`` as a short list of
:class:`Phase` values (waypoints in the reference object's frame, gripper commands, waits), planned from an
observation and the skill's grasp or release offset by :func:`plan`; the observation extras the plans
read. :class:`~runtime.interaction.scripted.ScriptedPolicy` runs them (its module docstring says what
the policy reads)."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from runtime.geometry import FloatArray, exp_so3, rot_y, rot_z
from runtime.sim.models import model

from .grasps import (
    CLOSES,
    DEFAULT_GRASP,
    FINGERTIP_BELOW_TCP_M,
    GRASPS,
    KNOBS,
    OPENS,
    PICKED_LYING,
    Slide,
    is_box,
    lies_on_its_side,
    release_rotation,
    release_tcp,
    upside_down,
)
from .pick_geometry import CROWD_ACROSS_COS, across_world, body_m, lying_top_m, toward, turned_grasp_fits
from .policy import Observation
from .servo import (
    face_down,
    nearest_symmetric,
    world_rotation_of_reference,
)

OPEN, CLOSE = -1.0, 1.0
EXTRA_RELATION = "relation"
"""Observation extra: the relation a ``place`` must make true (``in``, ``on``, ``right_of``, ``left_of``)."""
EXTRA_HELD = "held_category"
"""Observation extra: the category of the object in the hand (``place``, ``stack``)."""
EXTRA_HELD_BOTTOM = "held_bottom_ee_m"
"""Observation extra: (3,) the held object's bottom in the end-effector frame, metres (``place``,
``stack``): at the height of its bounding box's lowest point, under its origin when upright, under the
box's middle when lying (:func:`~runtime.interaction.trials.held_bottom_in_ee`). A place puts that
point, not the category's nominal grasp, at its release point, so an object that slipped or tilted in
the hand, or was picked lying down, is let go where it was meant to be."""
EXTRA_HELD_UPRIGHT = "held_upright"
"""Observation extra: whether the held object stands upright in the hand (false: picked lying on its
side), for a place beside a target (:func:`~runtime.interaction.grasps.release_rotation`)."""
EXTRA_HELD_AXIS = "held_axis_ee"
"""Observation extra: (6,) the held object's origin (the middle of its bottom face) and its up axis in the
end-effector frame (``place``, ``stack``; :func:`~runtime.interaction.trials.held_axis_in_ee`). A bowl
held by its rim hangs tilted in the hand (up to 23 degrees); a place over another bowl (``on``/``in``)
turns the hand so that it comes down level (:func:`leveled`)."""
EXTRA_CROWDED = "reference_crowded_xy"
"""Observation extra: (2,) the world direction from a pick's reference, lying on its side or an upright
can or box, to a neighbour it lies or stands against (a basket's outer wall, or an inner wall of the
container it lies in); absent when nothing is that near."""
EXTRA_CROWDED_ALL = "reference_crowded_all_xy"
"""Observation extra: for a pick's reference lying on its side with more than one neighbour that near,
the world directions (2,) to every one of them, nearest first (the first is :data:`EXTRA_CROWDED`): the
nudge goes away from the nearest one on a finger's side, which need not be the nearest (a cream cheese
box lying against a cabinet's side, a bowl nearer to it off the fingers' line); absent otherwise."""
EXTRA_RIM = "rim_grasp"
"""Observation extra: (world yaw of the hand, rad; how much higher than nominal it closes, m) for a pick
by the rim (a bowl, :attr:`~runtime.interaction.grasps.Grasp.world_yaw_rad`): the side around it
where the open fingers and hand keep room from everything else
(:func:`~runtime.interaction.trials.rim_grasp`). Absent: the grasp's nominal side and height."""
EXTRA_KNOB = "knob_rad"
"""Observation extra: the switch's knob angle now, radians (``turn_on``, ``turn_off``). The twist grips
the bar where it stands: a ``turn_on`` that stopped short (at 0.73 rad, the wrist at its joint limit)
left it there, and a ``turn_off`` planned for the full on angle came down 35° across the bar with the
hand's length over a moka pot standing beside the stove, and knocked it over."""
EXTRA_RELEASE_OFFSET = "release_offset_m"
"""Observation extra: (3,) where to let go relative to the target's usual release point, in the target's
frame, metres (a free spot in a container that already holds something)."""
EXTRA_RELEASE_PUSH = "release_push_m"
"""Observation extra of a place: (6,) where, after letting go, the closed fingers' tool-centre point
starts and ends a push that tips the object over (the reference's frame: a drawer it stands too tall
for as it closes); absent: no push."""

PREGRASP_DZ_M = 0.06
LIFT_DZ_M = 0.10
RETREAT_DZ_M = 0.08
NUDGE_M = 0.07
"""How far the closed fingers, pressed on top of an object lying against a neighbour, move away from it:
a can rolls half that far, a carton tips onto its next side or slides; then the pick plans again."""
NUDGE_SETTLE_MAX_STEPS = 50
"""The longest a nudge waits (steps, 2.5 s at 20 Hz) for the object it moved to come to rest before the
pick plans again (:attr:`Phase.until_rest`): a mug set rocking on the table rests within 2.7 s, within
1.1 s at its rolling friction (:data:`~runtime.sim.models.MUG_ROLLING_FRICTION_M`)."""
NUDGE_PRESS_M = 0.010
"""How far below the top of the lying object the closed fingertips are commanded while they nudge it: the
arm's compliance stops them on it, pressing."""
PITCHED_ARRIVAL_RAD = float(np.radians(10.0))
"""A pick whose hand arrives tilted at least this far from face down grasps at that pitch: the reach
pitched its approach (the object lay beyond the face-down reach, 20 or 35 degrees); a face-down approach
arrives within the IK's 0.01 rad."""
PITCHED_FROM_M = 0.75
"""A pick grasps at a pitched arrival only for an object at least this far from the robot's base (its
origin, horizontally): nearer, face-down approaches reach (0.78 m and more, at every approach height), so
a hand arriving tilted there comes from another skill's pose (a drawer's slide, 34 degrees, with the
``no-reaching`` ablation), and the pick turns it face down as before."""


@dataclass(frozen=True)
class Phase:
    """One phase of a scripted skill: servo to a pose in the reference frame with a gripper command.

    A phase ends when the pose is reached (``hold_steps == 0``), after ``hold_steps`` steps (a gripper
    wait, the pose held), when a ``stall`` phase stops making progress, or after ``max_steps``. A
    ``relative`` phase's target is an offset from the position the phase starts at. A ``guard_tip``
    phase gives up the skill when the reference object tips
    (:data:`~runtime.interaction.scripted.TIP_GUARD_RAD`). A ``confirm`` phase that the in-chunk
    prediction says is done ends its chunk there: the next observation must show the pose reached before
    the phase after it (closing or opening the gripper) begins, so an arm that lags behind its commands
    does not grasp or let go short of the target.
    """

    name: str
    target_m: FloatArray
    R_target: FloatArray
    gripper: float
    tol_m: float = 0.004
    tol_rad: float = 0.04
    hold_steps: int = 0
    speed_m: float | None = None
    max_steps: int = 60
    stall: bool = False
    relative: bool = False
    confirm: bool = False
    guard_tip: bool = False
    replan: bool = False
    """A marker phase: the skill plans its pick again from the reference's live pose (after a nudge)."""
    until_rest: bool = False
    """A hold that also lasts until the reference object has come to rest: an observation shows it moved
    less than :data:`~runtime.interaction.scripted.REST_MOVE_M` and
    :data:`~runtime.interaction.scripted.REST_TURN_RAD` over the chunk before (at most ``max_steps``)."""
    guard_blocked: bool = False
    """A place's descent: when it is blocked farther than
    :data:`~runtime.interaction.scripted.BLOCKED_ABOVE_M` from its target, the held object is lifted and
    set down again at the planned release point (:data:`~runtime.interaction.scripted.RESEATS`)."""


def _lifted(p: FloatArray, dz: float) -> FloatArray:
    out: FloatArray = p + np.array([0.0, 0.0, dz])
    return out


def plan(observation: Observation, offset_m: FloatArray) -> list[Phase]:
    """The phases of the observation's skill, in the reference frame, from the current pose.

    Args:
        observation: the first observation of the execution (skill, category, extras, pose).
        offset_m: (3,) the execution's grasp or release point offset (noise), metres.

    Raises:
        ValueError: the skill or the category has no scripted controller.
    """
    skill, category, T = observation.skill, observation.category, observation.T_obj_ee
    if observation.T_world_ee is None:
        raise ValueError("the scripted policy needs T_world_ee (the robot's own pose) in the observation")
    R_world_obj = world_rotation_of_reference(observation.T_world_ee, T)
    if skill == "pick":
        pitch = _arrival_pitch_rad(observation.T_world_ee)
        T_world_obj = observation.T_world_ee @ np.linalg.inv(T)
        if pitch > 0.0 and float(np.hypot(*T_world_obj[:2, 3])) >= PITCHED_FROM_M:
            return _pitched(_pick_phases(observation, offset_m, R_world_obj), R_world_obj, T_world_obj, pitch)
        return _pick_phases(observation, offset_m, R_world_obj)
    if skill in ("place", "stack"):
        relation = str(observation.extras.get(EXTRA_RELATION, "on"))
        held = str(observation.extras.get(EXTRA_HELD, ""))
        spot = observation.extras.get(EXTRA_RELEASE_OFFSET)
        spot_m = None if spot is None else np.asarray(spot, dtype=np.float64).reshape(3)
        bottom = observation.extras.get(EXTRA_HELD_BOTTOM)
        bottom_m = None if bottom is None else np.asarray(bottom, dtype=np.float64).reshape(3)
        held_upright = bool(observation.extras.get(EXTRA_HELD_UPRIGHT, True))
        axis = observation.extras.get(EXTRA_HELD_AXIS)
        axis_m = None if axis is None else np.asarray(axis, dtype=np.float64).reshape(2, 3)
        phases = _place(
            category, relation, held, T, R_world_obj, offset_m, spot_m, bottom_m, held_upright, axis_m
        )
        push = observation.extras.get(EXTRA_RELEASE_PUSH)
        if push is not None:
            # The execution's offset across, not up: 2 cm too high, the fingers pass over a carton's top.
            across = np.array([offset_m[0], offset_m[1], 0.0])
            phases += _push_over(np.asarray(push, dtype=np.float64).reshape(2, 3) + across, phases[-1])
        return phases
    if skill in ("turn_on", "turn_off"):
        knob = KNOBS.get(category)
        if knob is None:
            raise ValueError(f"no scripted knob for category `{category}` (known: {', '.join(KNOBS)})")
        nominal = 0.0 if skill == "turn_on" else knob.turn_rad
        now = float(observation.extras.get(EXTRA_KNOB, nominal))
        goal = knob.turn_rad if skill == "turn_on" else 0.0
        return _twist(np.array(knob.point_m) + offset_m, now, goal - now, T)
    if skill in ("open", "close"):
        table = OPENS if skill == "open" else CLOSES
        slide = table.get(category)
        if slide is None:
            raise ValueError(f"no scripted `{skill}` for category `{category}` (known: {', '.join(table)})")
        return _slide(replace(slide, contact_m=tuple(np.array(slide.contact_m) + offset_m)), T)
    raise ValueError(f"the embedded policy has no controller for skill `{skill}`")


def _pick_phases(observation: Observation, offset_m: FloatArray, R_world_obj: FloatArray) -> list[Phase]:
    """The face-down pick of :func:`plan`: lying (nudged first where it lies against a neighbour), on
    its top, or upright (a box standing against a neighbour nudged first)."""
    category, T = observation.category, observation.T_obj_ee
    grasp = GRASPS.get(category, DEFAULT_GRASP)
    if category in PICKED_LYING and lies_on_its_side(R_world_obj):
        phases = _pick_turned(
            category, T, R_world_obj, offset_m, grasp.along_lying_m, above_m=grasp.lying_above_axis_m
        )
        crowds = observation.extras.get(EXTRA_CROWDED_ALL)
        if crowds is None:
            crowd = observation.extras.get(EXTRA_CROWDED)
            crowds = () if crowd is None else (crowd,)
        for crowd in crowds:  # nearest first: the nearest one on a finger's side is nudged away from
            crowd_xy = np.asarray(crowd, dtype=np.float64).reshape(2)
            nudge = _nudge_first(category, T, R_world_obj, offset_m, crowd_xy)
            if nudge is not None:
                return nudge
        return phases
    if grasp.height_m is not None and upside_down(R_world_obj):
        along = grasp.height_m - grasp.center_ee_m[2]
        return _pick_turned(category, T, R_world_obj, offset_m, along, guard=grasp.tip_guard)
    if _tipped_over_first(category, R_world_obj) and observation.T_world_ee is not None:
        return _tip_over_first(category, T, R_world_obj, observation.T_world_ee @ np.linalg.inv(T))
    beside = observation.extras.get(EXTRA_CROWDED)
    beside_xy = None if beside is None else np.asarray(beside, dtype=np.float64).reshape(2)
    rim = observation.extras.get(EXTRA_RIM)
    rim_grasp = None if rim is None else (float(rim[0]), float(rim[1]))
    phases = _pick(category, T, R_world_obj, offset_m, beside_xy, rim_grasp)
    if beside_xy is None or not is_box(category):
        return phases
    return _nudge_upright_first(category, T, R_world_obj, offset_m, beside_xy) or phases


def _arrival_pitch_rad(T_world_ee: FloatArray) -> float:
    """How far the hand arrived tilted from face down (its fingers' axis from the world's down), radians;
    0 below :data:`PITCHED_ARRIVAL_RAD` (a face-down approach, tracked to within its tolerances)."""
    tilt = float(np.arccos(np.clip(-T_world_ee[2, 2], -1.0, 1.0)))
    return tilt if tilt >= PITCHED_ARRIVAL_RAD else 0.0


def _pitched(
    phases: list[Phase], R_world_obj: FloatArray, T_world_obj: FloatArray, pitch: float
) -> list[Phase]:
    """A face-down pick's phases pitched as the hand arrived (``pitch`` rad; the reach pitched a far
    object's approach: :func:`~runtime.reaching.approach.pitched_variants`): each grasp orientation tilted
    about the world's horizontal line square to the one from the robot's base (the world origin) to the
    object, so the fingers point down and away from the base (a hand whose fingers close across that
    line keeps the line they close along horizontal; one whose fingers close along it tilts that line:
    a box lying 81 cm out, its narrow side along the line, tilted about the fingers' closing line went
    sideways, no farther out); the fingers close at the same point, coming to it along their own axis
    from :data:`PREGRASP_DZ_M` back; the lift stays straight up. A nudge first (its rise, its replan) is
    left face down."""
    if phases[0].name != "pregrasp":
        return phases
    heading = float(np.arctan2(T_world_obj[1, 3], T_world_obj[0, 3]))
    # About the world's line square to the heading: the fingers' axis (down) gains sin(pitch) outward.
    R_tilt_obj = R_world_obj.T @ rot_z(heading) @ rot_y(-pitch) @ rot_z(-heading) @ R_world_obj
    out: list[Phase] = []
    tcp = phases[1].target_m
    for ph in phases:
        R = R_tilt_obj @ ph.R_target
        if ph.name == "pregrasp":
            out.append(replace(ph, target_m=tcp - R[:, 2] * PREGRASP_DZ_M, R_target=R))
        else:
            out.append(replace(ph, R_target=R))
    return out


def _pick(
    category: str,
    T: FloatArray,
    R_world_obj: FloatArray,
    offset_m: FloatArray,
    crowd_xy: FloatArray | None = None,
    rim: tuple[float, float] | None = None,
) -> list[Phase]:
    """An upright pick. ``crowd_xy``: the world direction to a neighbour the object stands against (a
    basket's outer wall): the fingers then close along that neighbour's side, so that neither has to go
    between them (one did, and pushed a can over onto its side); for a box, only where its other side
    fits between the open fingers
    (:func:`~runtime.interaction.pick_geometry.turned_grasp_fits`; a box too long for that is nudged
    away first: :func:`_nudge_upright_first`). ``rim``: for a grasp by the rim, the world yaw of the hand
    and how much higher it closes (:data:`EXTRA_RIM`), instead of the grasp's own. A rim grasp closes
    on the side of the rim that yaw names, the hand at that yaw or its half turn, whichever is nearer
    the yaw it arrives with (:func:`~runtime.interaction.servo.nearest_symmetric`)."""
    grasp = GRASPS.get(category, DEFAULT_GRASP)
    yaw_rad = grasp.yaw_rad
    R_side: FloatArray | None = None
    if is_box(category) and crowd_xy is not None and turned_grasp_fits(category, grasp.yaw_rad):
        closing = R_world_obj @ np.array([np.sin(grasp.yaw_rad), -np.cos(grasp.yaw_rad), 0.0])
        if toward(closing, crowd_xy):
            yaw_rad = grasp.yaw_rad + float(np.pi / 2.0)
    if grasp.axisymmetric and grasp.world_yaw_rad is None and crowd_xy is not None:
        # The hand's x along the neighbour's direction: its fingers close along y, square to it.
        yaw_world = float(np.arctan2(crowd_xy[1], crowd_xy[0]))
        yaw_obj = yaw_world - float(np.arctan2(R_world_obj[1, 0], R_world_obj[0, 0]))
        R = nearest_symmetric(T[:3, :3], face_down(yaw_obj))
    elif grasp.axisymmetric and grasp.world_yaw_rad is not None:
        yaw_world = grasp.world_yaw_rad if rim is None else rim[0]
        yaw_obj = yaw_world - float(np.arctan2(R_world_obj[1, 0], R_world_obj[0, 0]))
        # The side is the one face_down(yaw_obj) names; the hand may take it turned half a turn (the
        # open hand is the same either way round): the approach arrives at the bowl's own yaw, any
        # turn from the side's, and a wrist told to turn up to half a turn stopped at its joint limit
        # with the fingers along the rim, not across it, and closed on nothing or pushed the bowl.
        R_side = face_down(yaw_obj)
        R = nearest_symmetric(T[:3, :3], R_side)
    elif grasp.axisymmetric:
        R = face_down(float(np.arctan2(T[1, 0], T[0, 0])))
    else:
        R = nearest_symmetric(T[:3, :3], face_down(yaw_rad))
    tcp = grasp.tcp_in_object(R if R_side is None else R_side) + offset_m
    if rim is not None and grasp.world_yaw_rad is not None:
        tcp = tcp + np.array([0.0, 0.0, rim[1]])
    guard = grasp.tip_guard
    # The lift goes straight up in the world, as :func:`_pick_turned`'s, not along the object's axis: a
    # bowl nested 12 degrees tilted in another, lifted along its own axis, went 2 cm sideways per 10 cm
    # up into the lower one's wall, and the lower one came up with it.
    up = R_world_obj.T @ np.array([0.0, 0.0, 1.0])
    return [
        Phase("pregrasp", _lifted(tcp, PREGRASP_DZ_M), R, OPEN, tol_m=0.008, tol_rad=0.05, guard_tip=guard),
        Phase("descend", tcp, R, OPEN, tol_m=0.003, speed_m=0.008, confirm=True, guard_tip=guard),
        Phase("close", tcp, R, CLOSE, hold_steps=10),
        Phase("lift", tcp + up * LIFT_DZ_M, R, CLOSE, tol_m=0.01, tol_rad=0.1),
    ]


def _pick_turned(
    category: str,
    T: FloatArray,
    R_world_obj: FloatArray,
    offset_m: FloatArray,
    along_axis_m: float,
    guard: bool = False,
    above_m: float = 0.0,
) -> list[Phase]:
    """Pick an object lying on its side or standing on its top: face down from above, the fingers
    closing across its body (horizontally: square to its axis for a can lying, at the yaw the hand
    arrives with for one standing, along its thinner horizontal side for a box) ``along_axis_m`` from
    its origin along its axis and ``above_m`` above that point; every "up" is the world's, expressed in
    the object frame. ``guard``: give up when the object tips before the fingers close (as an upright
    pick of a tall object)."""
    up = R_world_obj.T @ np.array([0.0, 0.0, 1.0])
    across = across_world(category, T, R_world_obj)
    # face_down(yaw) closes its fingers along (sin yaw, -cos yaw, 0) in the frame it is given in.
    R_world_ee = face_down(float(np.arctan2(across[0], -across[1])))
    R = nearest_symmetric(T[:3, :3], R_world_obj.T @ R_world_ee)
    tcp = np.array([0.0, 0.0, along_axis_m]) + up * above_m + offset_m
    return [
        Phase("pregrasp", tcp + up * PREGRASP_DZ_M, R, OPEN, tol_m=0.008, tol_rad=0.05, guard_tip=guard),
        Phase("descend", tcp, R, OPEN, tol_m=0.003, speed_m=0.008, confirm=True, guard_tip=guard),
        Phase("close", tcp, R, CLOSE, hold_steps=10),
        Phase("lift", tcp + up * LIFT_DZ_M, R, CLOSE, tol_m=0.01, tol_rad=0.1),
    ]


def _nudge_first(
    category: str, T: FloatArray, R_world_obj: FloatArray, offset_m: FloatArray, crowd_xy: FloatArray
) -> list[Phase] | None:
    """For an object lying against a neighbour on a finger's side (``crowd_xy``, world): press the closed
    fingertips on its top, over its side toward the neighbour, move them :data:`NUDGE_M` away from it
    (a can rolls, a carton tips over or slides), rise, and plan the pick again from where it lies then.
    None when the neighbour leaves the fingers room."""
    across = across_world(category, T, R_world_obj)
    axis_point = np.array([0.0, 0.0, GRASPS.get(category, DEFAULT_GRASP).along_lying_m]) + offset_m
    return _nudge(T, R_world_obj, crowd_xy, across, axis_point, lying_top_m(category, R_world_obj))


TIP_PRESS_OUT_M = 0.015
"""How far from its axis, away from the robot, the closed fingertips press on the top of an object
standing on its top before they drag it over: pressing there adds to its weight on the far rim it
tips over, so it tips rather than slides (pushed from the side 1.5 cm below its top, a mug slid 7 cm
on its rim and stood)."""
TIP_DRAG_M = 0.10
"""How far the fingertips drag its top away: an upside-down mug (9 cm tall, its centre of mass 5 cm up,
4 cm round) tips over its far rim once its top has moved 4 cm."""


def _tipped_over_first(category: str, R_world_obj: FloatArray) -> bool:
    """Whether a pick of ``category`` at orientation ``R_world_obj`` (3, 3) tips it onto its side first
    (:func:`_tip_over_first`): one picked lying that stands on its top and has no upside-down grasp."""
    grasp = GRASPS.get(category, DEFAULT_GRASP)
    return category in PICKED_LYING and grasp.height_m is None and upside_down(R_world_obj)


def _tip_over_first(
    category: str, T: FloatArray, R_world_obj: FloatArray, T_world_obj: FloatArray
) -> list[Phase]:
    """For an object of :data:`~runtime.interaction.grasps.PICKED_LYING` standing on its top that no
    grasp holds so (a mug on its rim, its closed bottom up: 8 cm across its flats, what the open hand
    spans): the closed fingertips press on its top, off its axis away from the robot, and drag it that
    way (:data:`TIP_DRAG_M`), so it tips over onto its side; then the pick plans again from where it
    lies (:func:`replanned_pick`) once it is at rest. A nudge off a wall stood a mug on its rim in 3 of
    20 trials, and no pick lifted it from there."""
    away = np.array([T_world_obj[0, 3], T_world_obj[1, 3], 0.0])
    away = away / max(float(np.linalg.norm(away)), 1e-9)
    up = R_world_obj.T @ np.array([0.0, 0.0, 1.0])
    away_obj = R_world_obj.T @ away
    # Its origin (the middle of its bottom face) is its top: the fingertips press NUDGE_PRESS_M into it.
    press = up * (FINGERTIP_BELOW_TCP_M - NUDGE_PRESS_M) + away_obj * TIP_PRESS_OUT_M
    end = press + away_obj * TIP_DRAG_M
    R = nearest_symmetric(T[:3, :3], R_world_obj.T @ face_down(float(np.arctan2(away[1], away[0]))))
    return [
        Phase("tip above", press + up * 0.05, R, CLOSE, tol_m=0.008, tol_rad=0.05),
        Phase("tip press", press, R, CLOSE, tol_m=0.004, speed_m=0.008, max_steps=40),
        Phase("tip hold", press, R, CLOSE, hold_steps=4),
        Phase("tip", end, R, CLOSE, tol_m=0.006, speed_m=0.004, max_steps=80),
        Phase("tip rise", end + up * 0.06, R, CLOSE, tol_m=0.01, tol_rad=0.1, confirm=True),
        Phase(
            "tip settle",
            end + up * 0.06,
            R,
            OPEN,
            hold_steps=10,
            confirm=True,
            until_rest=True,
            max_steps=NUDGE_SETTLE_MAX_STEPS,
        ),
        Phase("replan", np.zeros(3), R, OPEN, replan=True),
    ]


def _nudge_upright_first(
    category: str, T: FloatArray, R_world_obj: FloatArray, offset_m: FloatArray, crowd_xy: FloatArray
) -> list[Phase] | None:
    """For an upright box standing against a neighbour on a finger's side (``crowd_xy``, world) whose
    other side does not fit between the open fingers (a cream cheese box, 9 cm long, let go 1 cm
    from a basket's wall): press the closed fingertips on its top and slide it :data:`NUDGE_M` away
    (as :func:`_nudge_first`), then plan the pick again. None when the fingers have room, or the grasp
    turns instead (:func:`_pick`)."""
    grasp = GRASPS.get(category, DEFAULT_GRASP)
    if turned_grasp_fits(category, grasp.yaw_rad):
        return None
    closing = R_world_obj @ np.array([np.sin(grasp.yaw_rad), -np.cos(grasp.yaw_rad), 0.0])
    closing[2] = 0.0
    across = closing / max(float(np.linalg.norm(closing)), 1e-9)
    return _nudge(T, R_world_obj, crowd_xy, across, offset_m.copy(), float(body_m(category)[2]))


def _nudge(
    T: FloatArray,
    R_world_obj: FloatArray,
    crowd_xy: FloatArray,
    across: FloatArray,
    centre_obj: FloatArray,
    top_m: float,
) -> list[Phase] | None:
    """The nudge of :func:`_nudge_first`: the fingers would close along ``across`` (3,, world); the top
    of the body lies ``top_m`` above ``centre_obj`` (3,, object frame) along the world's up. None when
    the neighbour in ``crowd_xy`` (2,, world) is not on a finger's side."""
    away = -np.array([crowd_xy[0], crowd_xy[1], 0.0]) / max(float(np.linalg.norm(crowd_xy)), 1e-9)
    if abs(float(across @ away)) < CROWD_ACROSS_COS:
        return None
    up = R_world_obj.T @ np.array([0.0, 0.0, 1.0])
    away_obj = R_world_obj.T @ away
    # face_down(yaw) closes the fingers along (sin yaw, -cos yaw): square to the motion.
    R = nearest_symmetric(T[:3, :3], R_world_obj.T @ face_down(float(np.arctan2(away[1], away[0]))))
    press = centre_obj + up * (top_m - NUDGE_PRESS_M + FINGERTIP_BELOW_TCP_M) - away_obj * (top_m / 3.0)
    end = press + away_obj * NUDGE_M
    return [
        Phase("nudge above", press + up * 0.05, R, CLOSE, tol_m=0.008, tol_rad=0.05),
        Phase("nudge press", press, R, CLOSE, tol_m=0.004, speed_m=0.008, max_steps=40),
        Phase("nudge hold", press, R, CLOSE, hold_steps=4),
        Phase("nudge", end, R, CLOSE, tol_m=0.006, speed_m=0.004, max_steps=80),
        # Still pressing, the fingertips stop a rolling can before they let it go.
        Phase("nudge stop", end, R, CLOSE, hold_steps=6),
        Phase("nudge rise", end + up * 0.06, R, CLOSE, tol_m=0.01, tol_rad=0.1, confirm=True),
        # The pick is planned again from where the object lies once it is at rest: a mug rolled off a
        # wall rocks on its handle for a second, and a grasp planned from a pose it then rolled out of
        # put a finger on its handle or body (it hung 40 degrees tilted, or was knocked over).
        Phase(
            "nudge settle",
            end + up * 0.06,
            R,
            OPEN,
            hold_steps=10,
            confirm=True,
            until_rest=True,
            max_steps=NUDGE_SETTLE_MAX_STEPS,
        ),
        Phase("replan", np.zeros(3), R, OPEN, replan=True),
    ]


def replanned_pick(
    category: str,
    T: FloatArray,
    R_world_obj: FloatArray,
    live: FloatArray | None,
    offset_m: FloatArray,
    T_world_start: FloatArray | None = None,
) -> list[Phase]:
    """The pick of ``category`` planned again from its live pose ``live`` (4, 4) in the frame the skill
    began in (:data:`~runtime.interaction.observation.EXTRA_REFERENCE_NOW`; None: where it was), with
    its phases' targets brought back to that frame. ``T_world_start`` (4, 4): that frame in the world,
    for an object now standing on its top that is tipped over away from the robot first
    (:func:`_tip_over_first`); None plans its upright pick."""
    T_start_now = np.eye(4) if live is None else live
    T_now_ee = np.linalg.inv(T_start_now) @ T
    R_world_now = R_world_obj @ T_start_now[:3, :3]
    grasp = GRASPS.get(category, DEFAULT_GRASP)
    if category in PICKED_LYING and lies_on_its_side(R_world_now):
        phases = _pick_turned(
            category, T_now_ee, R_world_now, offset_m, grasp.along_lying_m, above_m=grasp.lying_above_axis_m
        )
    elif _tipped_over_first(category, R_world_now) and T_world_start is not None:
        phases = _tip_over_first(category, T_now_ee, R_world_now, T_world_start @ T_start_now)
    else:
        phases = _pick(category, T_now_ee, R_world_now, offset_m)
    R0, p0 = T_start_now[:3, :3], T_start_now[:3, 3]
    return [replace(ph, target_m=R0 @ ph.target_m + p0, R_target=R0 @ ph.R_target) for ph in phases]


def _place(
    target: str,
    relation: str,
    held: str,
    T: FloatArray,
    R_world_obj: FloatArray,
    offset_m: FloatArray,
    spot_m: FloatArray | None = None,
    held_bottom_ee_m: FloatArray | None = None,
    held_upright: bool = True,
    held_axis_m: FloatArray | None = None,
) -> list[Phase]:
    """A place's phases: line up over the release point, come down to it, open, retreat. ``held_axis_m``
    (2, 3): the held object's origin and up axis in the hand (:data:`EXTRA_HELD_AXIS`): a bowl put on or
    in another bowl comes down level (:func:`leveled`), its origin at the release point."""
    R = release_rotation(relation, T[:3, :3], R_world_obj, held_upright)
    nests = held == target and relation in ("on", "in") and model(held).nest_rest_m is not None
    if held_axis_m is not None and nests:
        R = leveled(R, held_axis_m[1])
        held_bottom_ee_m = held_axis_m[0]
    tcp = release_tcp(target, relation, held, R, R_world_obj, spot_m, held_bottom_ee_m) + offset_m
    transit = tcp.copy()
    transit[2] = max(T[2, 3], tcp[2] + PREGRASP_DZ_M)
    return [
        Phase("align", transit, R, CLOSE, tol_m=0.01, tol_rad=0.06),
        Phase("descend", tcp, R, CLOSE, tol_m=0.004, speed_m=0.008, confirm=True, guard_blocked=True),
        Phase("release", tcp, R, OPEN, hold_steps=8),
        Phase("retreat", _lifted(tcp, RETREAT_DZ_M), R, OPEN, tol_m=0.015, tol_rad=0.1),
    ]


LEVEL_MAX_RAD = float(np.radians(30.0))
"""The most :func:`leveled` turns the hand from its release orientation: a bowl hangs up to 23 degrees
tilted from its rim grasp."""


def leveled(R_obj_ee: FloatArray, up_ee: FloatArray) -> FloatArray:
    """The hand orientation (3, 3, the target's frame) nearest ``R_obj_ee`` that holds the object whose up
    axis lies along ``up_ee`` (3,) in the hand with that axis along the target's z (turned at most
    :data:`LEVEL_MAX_RAD`). A bowl let go tilted over another nested tilted in it (12 degrees and more:
    half of those picked again came up with the lower one wedged on them); let go level, it nests
    level."""
    u = R_obj_ee @ (np.asarray(up_ee, dtype=np.float64) / max(float(np.linalg.norm(up_ee)), 1e-9))
    axis = np.cross(u, np.array([0.0, 0.0, 1.0]))
    sin = float(np.linalg.norm(axis))
    if sin < 1e-9:
        return R_obj_ee
    angle = min(float(np.arctan2(sin, float(u[2]))), LEVEL_MAX_RAD)
    out: FloatArray = exp_so3(axis / sin * angle) @ R_obj_ee
    return out


PUSH_ABOVE_M = 0.05
"""The closed fingers line up this far above a push's start (:data:`EXTRA_RELEASE_PUSH`) before they come
down to it: over the object's top (the push starts at most 2 cm below it)."""


def _push_over(push: FloatArray, retreat: Phase) -> list[Phase]:
    """After a place's ``retreat``: close the fingers, line up over the push's start (``push`` (2, 3): its
    start and end, reference frame), come down to it, push across to its end, rise, and open the fingers
    again (the place's check needs the gripper open)."""
    start, end = push
    R = retreat.R_target
    return [
        Phase("push_close", retreat.target_m, R, CLOSE, hold_steps=6),
        Phase("push_above", _lifted(start, PUSH_ABOVE_M), R, CLOSE, tol_m=0.008),
        Phase("push_down", start, R, CLOSE, tol_m=0.006, speed_m=0.008),
        Phase("push", end, R, CLOSE, tol_m=0.008, speed_m=0.008),
        Phase("push_retreat", _lifted(end, RETREAT_DZ_M), R, CLOSE, tol_m=0.015, tol_rad=0.1),
        Phase("push_open", _lifted(end, RETREAT_DZ_M), R, OPEN, hold_steps=6),
    ]


def _twist(point: FloatArray, yaw_from: float, turn_rad: float, T: FloatArray) -> list[Phase]:
    R0 = nearest_symmetric(T[:3, :3], face_down(yaw_from))
    R1 = rot_z(turn_rad) @ R0
    above = _lifted(point, 0.05)
    # Over the knob at the height the hand arrives at, then down: the approach pose is over the
    # switch's middle, and a slanting line from there to the knob swept the fingers through a pot
    # standing on the stove (it tipped over, off the stove).
    transit = above.copy()
    transit[2] = max(float(T[2, 3]), float(above[2]))
    return [
        Phase("transit", transit, R0, OPEN, tol_m=0.01, tol_rad=0.06),
        Phase("above", above, R0, OPEN, tol_m=0.006),
        Phase("descend", point, R0, OPEN, tol_m=0.003, speed_m=0.008, confirm=True),
        Phase("grip", point, R0, CLOSE, hold_steps=8),
        Phase("twist", point, R1, CLOSE, tol_m=0.006, tol_rad=0.05),
        Phase("release", point, R1, OPEN, hold_steps=6),
        Phase("retreat", _lifted(point, RETREAT_DZ_M), R1, OPEN, tol_m=0.015, tol_rad=0.1),
    ]


def _slide(slide: Slide, T: FloatArray) -> list[Phase]:
    direction = np.array(slide.direction)
    axis = np.cross(direction, [0.0, 0.0, 1.0])
    R = exp_so3(slide.tilt_rad * axis / max(float(np.linalg.norm(axis)), 1e-9)) @ face_down(slide.yaw_rad)
    # Of the grasp and its half turn about the fingers' axis, the one the hand arrives nearer: the
    # wrist's last joint cannot spin half a turn at the cabinet.
    R = nearest_symmetric(T[:3, :3], R)
    contact = np.array(slide.contact_m)
    end = contact + slide.max_travel_m * np.array(slide.direction)
    fingers = OPEN if slide.grip else CLOSE
    away = (0.05 if slide.grip else -0.05) * direction
    phases = [
        Phase("above", contact + np.array(slide.above_m), R, fingers, tol_m=0.008),
        Phase("contact", contact, R, fingers, tol_m=0.004, speed_m=0.008),
    ]
    if slide.grip:
        phases.append(Phase("grip", contact, R, CLOSE, hold_steps=10))
    phases.append(Phase("slide", end, R, CLOSE, speed_m=0.008, max_steps=60, stall=True))
    # Away from the fixture: back against a push, on along a pull (off the front of the pull). A pull
    # lets go first; a push backs off with its fingers still closed and opens them clear of the drawer:
    # fingers opened against its front catch its pull, and backing off drew it 2 cm open again.
    retreat = Phase("retreat", _lifted(away, 0.03), R, OPEN, tol_m=0.01, tol_rad=0.1, relative=True)
    if slide.grip:
        phases += [Phase("release", np.zeros(3), R, OPEN, hold_steps=6, relative=True), retreat]
    else:
        phases += [
            replace(retreat, gripper=CLOSE),
            Phase("release", np.zeros(3), R, OPEN, hold_steps=6, relative=True),
        ]
    return phases
