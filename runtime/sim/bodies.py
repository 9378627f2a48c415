"""Turning object models into pybullet bodies (with shape caching), and the table, floor and Panda."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pybullet as p
import pybullet_data

from runtime.geometry import FloatArray as Array
from runtime.geometry import matrix_to_pose, translation

from .models import ObjectModel, Part

TABLE_TOP_Z_M = 0.0
"""World height of the table top; the robot base stands at the world origin on the same plane."""
TABLE_CENTRE_M: tuple[float, float] = (0.60, 0.0)
TABLE_HALF_M: tuple[float, float, float] = (0.45, 0.65, 0.025)
FLOOR_Z_M = -0.75

PANDA_URDF = "franka_panda/panda.urdf"
ARM_JOINTS: tuple[int, ...] = (0, 1, 2, 3, 4, 5, 6)
FINGER_JOINTS: tuple[int, int] = (9, 10)
HAND_LINK = 8
EE_LINK = 11
HOME_Q_RAD: tuple[float, ...] = (0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785)
Q_MIN_RAD: tuple[float, ...] = (-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973)
Q_MAX_RAD: tuple[float, ...] = (2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973)
"""The Panda datasheet's joint limits, narrower than the URDF's."""
QD_MAX_RAD_S: tuple[float, ...] = (2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61)
"""The Panda datasheet's joint speed limits."""
LIMIT_MARGIN_RAD = 0.01
"""The world's joint limits lie this far inside the datasheet's, so that a joint pressed against its
stop still reads inside them (the limit constraint is soft)."""
ARM_FORCE_N_M: tuple[float, ...] = (87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0)
FINGER_OPEN_M = 0.04
FINGER_FORCE_N = 70.0
"""Grip force per finger; the Franka Hand holds 70 N continuously."""
FINGER_FRICTION = 1.2
FINGER_SPINNING_FRICTION = 0.05
"""Torsional friction of the finger pads (m), which keeps rim-grasped bowls and mugs from pivoting."""
FINGER_COUPLING_FORCE_N = 50.0
"""Largest force of the gear constraint that moves the two fingers as one, mirrored about the hand's
middle (the Franka Hand's fingers are geared together). Uncoupled, each finger pressed its own 70 N on
a grasped object: any sideways push slid both fingers and the object together across the hand (a
carton held 2 cm off the middle swapped to 2 cm off the other side as the place descended, and landed
on the basket's rim). The force need only beat the inertia of what is held; a few kilograms' worth."""
FINGER_COUPLING_ERP = 0.1
"""How much of the fingers' mismatch the coupling corrects per physics tick (pybullet's error
reduction parameter): firm without making the fingers chatter."""


MAX_PARTS_PER_LINK = 16
_LINK_KEYS = (
    "linkMasses",
    "linkCollisionShapeIndices",
    "linkVisualShapeIndices",
    "linkPositions",
    "linkOrientations",
    "linkInertialFramePositions",
    "linkInertialFrameOrientations",
    "linkParentIndices",
    "linkJointTypes",
    "linkJointAxis",
)


@dataclass(frozen=True)
class Built:
    """A body made from a model: its id and the transform from the object frame to pybullet's base frame."""

    body_id: int
    T_obj_com: Array


def _shape_args(parts: tuple[Part, ...]) -> dict[str, list[object]]:
    types, radii, halves, lengths = [], [], [], []
    for part in parts:
        if part.shape == "box":
            types.append(p.GEOM_BOX)
            halves.append(list(part.size))
            radii.append(0.0)
            lengths.append(0.0)
        elif part.shape == "cylinder":
            types.append(p.GEOM_CYLINDER)
            radii.append(part.size[0])
            lengths.append(part.size[1])
            halves.append([0.0, 0.0, 0.0])
        else:
            types.append(p.GEOM_SPHERE)
            radii.append(part.size[0])
            lengths.append(0.0)
            halves.append([0.0, 0.0, 0.0])
    return {"shapeTypes": types, "radii": radii, "halfExtents": halves, "lengths": lengths}


class ShapeCache:
    """Collision and visual shapes per (category, link), created once per physics client and reused."""

    def __init__(self, client_id: int) -> None:
        self._cid = client_id
        self._shapes: dict[tuple[str, str], tuple[int, int]] = {}

    def shapes(self, key: tuple[str, str], parts: tuple[Part, ...], offset_m: Array) -> tuple[int, int]:
        """(collision id, visual id) for ``parts`` shifted by ``-offset_m`` (so the CoM is the link frame)."""
        if key not in self._shapes:
            solid = tuple(q for q in parts if q.collide)
            drawn = tuple(q for q in parts if q.visible)
            col, vis = -1, -1
            if solid:
                col = p.createCollisionShapeArray(
                    **_shape_args(solid),
                    collisionFramePositions=[list(np.asarray(q.pos_m) - offset_m) for q in solid],
                    collisionFrameOrientations=[list(q.quat_xyzw) for q in solid],
                    physicsClientId=self._cid,
                )
            if drawn:
                vis = p.createVisualShapeArray(
                    **_shape_args(drawn),
                    visualFramePositions=[list(np.asarray(q.pos_m) - offset_m) for q in drawn],
                    visualFrameOrientations=[list(q.quat_xyzw) for q in drawn],
                    rgbaColors=[list(q.rgba) for q in drawn],
                    physicsClientId=self._cid,
                )
            self._shapes[key] = (col, vis)
        return self._shapes[key]


def _chunks(parts: tuple[Part, ...]) -> list[tuple[Part, ...]]:
    """Split parts into links of at most 16 collision and 16 visual primitives each."""
    chunks: list[list[Part]] = [[]]
    for part in parts:
        cur = chunks[-1]
        n_col = sum(q.collide for q in cur) + part.collide
        n_vis = sum(q.visible for q in cur) + part.visible
        if n_col > MAX_PARTS_PER_LINK or n_vis > MAX_PARTS_PER_LINK:
            chunks.append([])
        chunks[-1].append(part)
    return [tuple(c) for c in chunks]


def build_object(cache: ShapeCache, m: ObjectModel, T_world_obj: Array, client_id: int) -> Built:
    """Create the body of model ``m`` with its object frame at ``T_world_obj`` (4, 4).

    pybullet takes at most 16 primitives per link, so parts beyond that ride on extra links welded to the
    base (fixed joints, after a fixture's joint link, which is always link 0).
    """
    com = np.asarray(m.com_m, dtype=np.float64)
    chunks = _chunks(m.parts)
    col, vis = cache.shapes((m.category, "base"), chunks[0], com)
    pos, orn = matrix_to_pose(T_world_obj @ translation(com))
    links: dict[str, list[object]] = {k: [] for k in _LINK_KEYS}

    def add_link(key: str, parts: tuple[Part, ...], offset: Array, origin: Array, mass: float, kind: int,
                 axis: list[float]) -> None:  # fmt: skip
        lcol, lvis = cache.shapes((m.category, key), parts, offset)
        for k, v in zip(_LINK_KEYS, (mass, lcol, lvis, list(origin), [0.0, 0.0, 0.0, 1.0], [0.0] * 3,
                                     [0.0, 0.0, 0.0, 1.0], 0, kind, axis), strict=True):  # fmt: skip
            links[k].append(v)

    if m.joint is not None:
        j = m.joint
        kind = p.JOINT_PRISMATIC if j.kind == "prismatic" else p.JOINT_REVOLUTE
        add_link("joint", j.parts, np.zeros(3), np.asarray(j.origin_m) - com, j.mass_kg, kind, list(j.axis))
    extra_mass = 0.0 if m.mass_kg == 0.0 else 0.25 * m.mass_kg / max(1, len(chunks) - 1)
    for i, chunk in enumerate(chunks[1:]):
        add_link(f"extra{i}", chunk, com, np.zeros(3), extra_mass, p.JOINT_FIXED, [0.0, 0.0, 1.0])
    base_mass = m.mass_kg - extra_mass * (len(chunks) - 1)
    body = p.createMultiBody(
        baseMass=base_mass,
        baseCollisionShapeIndex=col,
        baseVisualShapeIndex=vis,
        basePosition=pos,
        baseOrientation=orn,
        baseInertialFramePosition=[0.0, 0.0, 0.0],
        physicsClientId=client_id,
        **links,
    )
    for link in range(-1, len(links["linkMasses"])):
        p.changeDynamics(
            body,
            link,
            lateralFriction=m.friction,
            spinningFriction=m.spinning_friction,
            rollingFriction=m.rolling_friction,
            restitution=0.0,
            frictionAnchor=int(m.friction_anchor),
            physicsClientId=client_id,
        )
    if m.joint is not None:
        p.changeDynamics(
            body, 0, jointLowerLimit=m.joint.lower, jointUpperLimit=m.joint.upper, physicsClientId=client_id
        )
        # A velocity motor with a small force acts as joint friction: the drawer or knob stays where left.
        p.setJointMotorControl2(
            body, 0, p.VELOCITY_CONTROL, targetVelocity=0.0, force=m.joint.friction, physicsClientId=client_id
        )
    return Built(body, translation(com))


def build_table(client_id: int) -> tuple[int, int]:
    """The table slab (top at ``TABLE_TOP_Z_M``) and a floor plane; returns (table id, floor id)."""
    half = list(TABLE_HALF_M)
    col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=client_id)
    vis = p.createVisualShape(
        p.GEOM_BOX, halfExtents=half, rgbaColor=[0.55, 0.42, 0.30, 1.0], physicsClientId=client_id
    )
    centre = [TABLE_CENTRE_M[0], TABLE_CENTRE_M[1], TABLE_TOP_Z_M - TABLE_HALF_M[2]]
    table = p.createMultiBody(0.0, col, vis, basePosition=centre, physicsClientId=client_id)
    p.changeDynamics(table, -1, lateralFriction=0.8, physicsClientId=client_id)
    floor_half = [3.0, 3.0, 0.01]
    fcol = p.createCollisionShape(p.GEOM_BOX, halfExtents=floor_half, physicsClientId=client_id)
    fvis = p.createVisualShape(p.GEOM_BOX, halfExtents=floor_half, rgbaColor=[0.35, 0.35, 0.38, 1.0],
                               physicsClientId=client_id)  # fmt: skip
    floor_z = FLOOR_Z_M - floor_half[2]
    floor = p.createMultiBody(0.0, fcol, fvis, basePosition=[0.0, 0.0, floor_z], physicsClientId=client_id)
    return table, floor


def build_panda(client_id: int) -> int:
    """Load the Panda from ``pybullet_data`` with its base at the world origin, the datasheet's joint
    limits, and fingers with grip friction that move as one (:data:`FINGER_COUPLING_FORCE_N`)."""
    p.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=client_id)
    robot = int(p.loadURDF(PANDA_URDF, [0.0, 0.0, 0.0], useFixedBase=True, physicsClientId=client_id))
    for j, lo, hi in zip(ARM_JOINTS, Q_MIN_RAD, Q_MAX_RAD, strict=True):
        lo, hi = lo + LIMIT_MARGIN_RAD, hi - LIMIT_MARGIN_RAD
        p.changeDynamics(robot, j, jointLowerLimit=lo, jointUpperLimit=hi, physicsClientId=client_id)
    for link in FINGER_JOINTS:
        p.changeDynamics(
            robot,
            link,
            lateralFriction=FINGER_FRICTION,
            spinningFriction=FINGER_SPINNING_FRICTION,
            physicsClientId=client_id,
        )
    left, right = FINGER_JOINTS
    coupling = p.createConstraint(
        robot, left, robot, right, p.JOINT_GEAR, [1, 0, 0], [0, 0, 0], [0, 0, 0], physicsClientId=client_id
    )
    # Gear ratio -1 keeps the two finger joints equal (each opens along its own axis).
    p.changeConstraint(
        coupling,
        gearRatio=-1,
        erp=FINGER_COUPLING_ERP,
        maxForce=FINGER_COUPLING_FORCE_N,
        physicsClientId=client_id,
    )
    return robot
