"""Approach poses: ``T_approach = T_obj(yaw only) · T_offset(skill)`` with the gripper face-down.

Only the object's yaw is used, so a tilted object never tilts the gripper. A parallel gripper is
symmetric under a half turn about its axis, so every approach pose comes with its twin at yaw + π;
the reacher solves both and keeps the cheaper.
"""

from __future__ import annotations

import numpy as np

from runtime.geometry import FloatArray, make_T, rot_y, rot_z

R_FACE_DOWN = np.diag([1.0, -1.0, -1.0])
"""``Rx(π)``: the grasp frame's z axis (the approach direction) pointing down, world x kept."""


def object_yaw(T_world_obj: FloatArray) -> float:
    """Yaw in radians of an object frame: the heading of its x axis projected on the world xy plane.

    An object lying with its x axis near vertical has no meaningful heading from x; its y axis
    (rotated back by a quarter turn) is used instead.
    """
    x_axis, y_axis = T_world_obj[:3, 0], T_world_obj[:3, 1]
    if np.hypot(x_axis[0], x_axis[1]) >= np.hypot(y_axis[0], y_axis[1]):
        return float(np.arctan2(x_axis[1], x_axis[0]))
    return float(np.arctan2(y_axis[1], y_axis[0]) - np.pi / 2.0)


def face_down(position_m: FloatArray, yaw_rad: float) -> FloatArray:
    """Face-down grasp pose ``(4, 4)`` at ``position_m (3,)`` with heading ``yaw_rad``: ``Rz(ψ)·Rx(π)``."""
    return make_T(rot_z(yaw_rad) @ R_FACE_DOWN, np.asarray(position_m, dtype=np.float64))


def approach_pose(T_world_obj: FloatArray, offset_m: tuple[float, float, float]) -> FloatArray:
    """The approach pose ``T_world_approach (4, 4)`` for an object pose and a skill's offset.

    Args:
        T_world_obj: the reference object's pose ``(4, 4)`` (origin at its bottom centre, z up).
        offset_m: the skill's translation in the object's yaw-only frame, metres (``z`` is clearance).

    Returns:
        ``T_world_obj(yaw only) · T_offset`` with the face-down orientation.
    """
    yaw = object_yaw(T_world_obj)
    position = T_world_obj[:3, 3] + rot_z(yaw) @ np.asarray(offset_m, dtype=np.float64)
    return face_down(position, yaw)


def yaw_twins(T_world_target: FloatArray) -> FloatArray:
    """The target and its half-turn twin about the grasp axis, shape ``(2, 4, 4)``.

    The two poses are the same grasp for a parallel gripper; for a face-down target the twin is the
    pose at yaw + π.
    """
    flip = make_T(rot_z(np.pi), np.zeros(3))
    return np.stack([T_world_target, T_world_target @ flip])


APPROACH_TURNS_RAD = (0.0, np.pi / 2.0, np.pi / 4.0, -np.pi / 4.0)
"""The approach yaws a reach tries, in turn, about the reference object's vertical (each with its
half-turn twin): the hand is 21 cm long across its fingers, so a turn of its yaw is what changes the
outcome when every solution of the canonical approach puts it into a wall (a cabinet over a drawer, a
basket's rim). The skill policy turns the hand to its grasp from wherever the approach leaves it."""


def approach_variants(T_world_target: FloatArray) -> list[tuple[float, FloatArray]]:
    """The approach pose and its turned variants, ``(turn_rad, T_world_target (4, 4))`` in the order of
    :data:`APPROACH_TURNS_RAD`: the same position, the face-down gripper turned about the world z."""
    return [(turn, T_world_target @ make_T(rot_z(turn), np.zeros(3))) for turn in APPROACH_TURNS_RAD]


APPROACH_PITCHES_RAD = (float(np.radians(20.0)), float(np.radians(35.0)))
"""The pitches a pick's approach tries, in turn, once every face-down variant is out of the arm's reach:
the fingers tilted this far from straight down toward the target, away from the robot's base, so the
wrist comes back toward it. Face down, the Panda reaches about 0.80 m from its base (0.78 m at a moka
pot's approach, 28 cm up); pitched 20 degrees, about 0.86 m, and 35 degrees, about 0.89 m (its IK, at
heights 5 to 30 cm): a can or moka pot let go, or pushed, past 0.80 m is picked from there."""


PITCH_TURNS_RAD = (0.0, np.pi / 2.0)
"""The hand's turns about its own (pitched) axis a pitched approach tries, in turn, for each of
:data:`APPROACH_PITCHES_RAD`: the fingers closing across the line from the base (the hand's 21 cm length
across it), then along it. A cream cheese box lying 81 cm out beside a cabinet's corner had the hand's
length reach into the cabinet at both pitches ("all 34 IK solutions collide (first: panda_hand hits
cabinet_1)"); the grasp the pick closes there, across the box's narrow side, puts the fingers along
the line from the base, clear of it."""


def pitched_variants(T_world_target: FloatArray) -> list[tuple[float, float, FloatArray]]:
    """The approach pose pitched for a target beyond the face-down reach, ``(pitch_rad, turn_rad,
    T (4, 4))``: for each turn of :data:`PITCH_TURNS_RAD`, each pitch of :data:`APPROACH_PITCHES_RAD`. At
    the same position, the face-down hand (its x axis along the horizontal line from the robot's base,
    the world origin, to the target, then turned ``turn_rad`` about the vertical) tilted ``pitch_rad``
    about the horizontal line square to that one, so the fingers point down and away from the base. At
    turn 0 that is a turn about the hand's own y axis (the line its fingers close along stays
    horizontal); at a quarter turn, about its x axis (the line they close along tilts with the pitch)."""
    p = np.asarray(T_world_target, dtype=np.float64)[:3, 3]
    heading = float(np.arctan2(p[1], p[0]))
    return [
        (pitch, turn, make_T(rot_z(heading) @ rot_y(-pitch) @ rot_z(turn) @ R_FACE_DOWN, p))
        for turn in PITCH_TURNS_RAD
        for pitch in APPROACH_PITCHES_RAD
    ]
