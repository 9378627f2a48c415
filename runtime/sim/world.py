"""The embedded pybullet world: a Panda at a table with a scene's objects, oracle state, actions, cameras.

Frames: world z up, the robot base at the world origin (identity), the table top at ``TABLE_TOP_Z_M`` (0 m),
the table frame of the layouts at ``layout.origin_m``. Object frames ``T_world_obj`` have their origin at
the bottom centre, z up. The end effector is ``panda_grasptarget`` (link 11); face-down means its z axis
points down. Physics runs at 240 Hz; ``apply_action`` is one 20 Hz control step.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np
import pybullet as p

from lilo_dsl.scene import Scene, scene_from
from lilo_dsl.yamlio import Located, read_yaml
from runtime.geometry import FloatArray as Array
from runtime.geometry import (
    matrix_to_pose,
    pose_to_matrix,
    rotation_angle_rad,
    rotvec_to_matrix,
    yaw_matrix,
)

from . import arm, bodies, checks, entities, predicates
from .camera import CameraConfig, RenderedView, camera_pose, render
from .entities import DROP_M, Entity
from .layout import Layout, LayoutError, parse_layout, sample_placements
from .models import model

PHYSICS_HZ = 240
CONTROL_HZ = 20
SUBSTEPS = PHYSICS_HZ // CONTROL_HZ
MAX_DPOS_M = 0.05
"""Largest position delta of one action (norm, m); larger ones are scaled down."""
MAX_DROT_RAD = 0.5
"""Largest rotation delta of one action (axis-angle norm, rad)."""
SOLVER_ITERATIONS = 20
"""Constraint solver iterations per tick: 20 holds grasps and stacks and costs a fifth of pybullet's 50+."""
DRAWER_OPEN_INIT_M = 0.20
KNOB_ON_INIT_RAD = 1.0
_ARM_LINKS_BEHIND_WRIST = (-1, 0, 1, 2, 3, 4, 5, 6, 7)
_RESYNC_M = 0.03
"""An action starts from the hand's actual pose, not the last target, once the two are this far apart
(the hand was stopped by a contact): a blocked arm does not wind its target up."""


class SimWorld:
    """A scene in pybullet; ``reset`` lays it out by seed, the methods read state, act and render.

    Lifecycle: construct (bodies are built once) → ``reset(seed)`` as often as wanted → ``close``.
    """

    def __init__(
        self,
        scene: Scene,
        *,
        seed: int = 0,
        gui: bool = False,
        camera: CameraConfig | None = None,
        file: str | None = None,
        doc: Located | None = None,
    ) -> None:
        """Connect, build the table, Panda and the scene's objects, then ``reset(seed)``.

        Args:
            scene: A manifest with a ``layout:`` section.
            seed: Seed of the first layout.
            gui: Open a pybullet window (only where a display exists; else DIRECT is used).
            camera: Image size and optics; default 128x128.
            file: The manifest path, for error messages.
            doc: The located manifest document, so layout errors name lines.
        """
        self.scene = scene
        self.layout: Layout = parse_layout(scene, file, doc)
        self.camera_config = camera or CameraConfig()
        use_gui = gui and bool(os.environ.get("DISPLAY"))
        self.client_id: int = p.connect(p.GUI if use_gui else p.DIRECT)
        cid = self.client_id
        p.setGravity(0.0, 0.0, -9.81, physicsClientId=cid)
        p.setPhysicsEngineParameter(
            fixedTimeStep=1.0 / PHYSICS_HZ, numSolverIterations=SOLVER_ITERATIONS, physicsClientId=cid
        )
        self.simulated_time_s: float = 0.0
        self._shapes = bodies.ShapeCache(cid)
        self._probe_shapes: dict[tuple[float, ...], int] = {}
        table, floor = bodies.build_table(cid)
        self.robot_id: int = bodies.build_panda(cid)
        self._robot_rgba: dict[int, tuple[float, ...]] = {}
        for shape in p.getVisualShapeData(self.robot_id, physicsClientId=cid):
            self._robot_rgba.setdefault(int(shape[1]), tuple(shape[7]))
        self.arm_joint_indices: tuple[int, ...] = bodies.ARM_JOINTS
        self.finger_joint_indices: tuple[int, int] = bodies.FINGER_JOINTS
        self.ee_link_index: int = bodies.EE_LINK
        self.table_id: int = table
        self.fixed_body_ids: dict[str, int] = {"table": table, "floor": floor}
        self._entities: dict[str, Entity] = entities.build_entities(self._shapes, scene, self.layout, cid)
        self.fixed_body_ids |= {
            n: e.body_id for n, e in self._entities.items() if e.link < 0 and e.model.mass_kg == 0.0
        }
        self._spares = entities.build_spares(self._shapes, self.layout, cid)
        self._knobs = tuple(
            (e.body_id, e.model.joint.lower, e.model.joint.upper)
            for e in self._entities.values()
            if e.link == -1 and e.model.joint is not None and e.model.joint.kind == "revolute"
        )
        """(body, lower, upper, rad) of every revolute fixture joint (a stove's knob), held within its limits
        by :meth:`step` (:meth:`_hold_knob_limits`)."""
        self._marks: dict[str, float] = {}
        self._gripper_closed = False
        self.step_listeners: list[Callable[[SimWorld], None]] = []
        """Called after every :meth:`step` with the world (used by ``lilo run --record``)."""
        self._q_target = np.array(bodies.HOME_Q_RAD)
        self._ee_target = np.eye(4)
        try:
            self.reset(seed)
        except LayoutError:  # this seed's layout cannot be placed: nothing to keep connected
            self.close()
            raise

    @classmethod
    def from_manifest(cls, path: Path, **kw: Any) -> SimWorld:
        """Load a scene manifest (``tasks/scenes/<name>.yaml``) and build its world; bad files raise
        :class:`lilo_dsl.yamlio.ConfigError` naming the line."""
        doc = read_yaml(path)
        return cls(scene_from(doc), file=str(path), doc=doc, **kw)

    @property
    def body_ids(self) -> dict[str, int]:
        """Object name → pybullet body id (a drawer maps to its cabinet's body; its link is 0)."""
        return {n: e.body_id for n, e in self._entities.items()}

    @property
    def named_links(self) -> dict[tuple[int, int], str]:
        """(body id, link index) → name of each object that is a fixture's link (a drawer of its
        cabinet), for messages that tell the two apart: :attr:`body_ids` maps both to the cabinet's body."""
        return {(e.body_id, e.link): n for n, e in self._entities.items() if e.link >= 0}

    def entity(self, name: str) -> Entity:
        """The entity called ``name``; an unknown name is a ``KeyError`` listing the known ones."""
        try:
            return self._entities[name]
        except KeyError:
            raise KeyError(f"no object `{name}` (objects: {', '.join(self._entities)})") from None

    # -- lifecycle -------------------------------------------------------------------------------------
    def reset(self, seed: int | None = None) -> None:
        """Lay the scene out anew (by ``seed``; None keeps the current one), settle it, robot at home."""
        if seed is not None:
            self.seed = seed
        placements = sample_placements(self.scene, self.layout, self.seed)
        entities.cast_distractors(self._entities, self._spares, placements, self.client_id)
        for pl in placements:
            z = bodies.TABLE_TOP_Z_M + (0.0 if model(pl.category).mass_kg == 0.0 else DROP_M)
            self.set_object_pose(pl.name, yaw_matrix(pl.x_m, pl.y_m, z, pl.yaw_rad))
        facts = {(f.predicate, f.args) for f in self.scene.initial}
        for name, e in self._entities.items():
            if e.category == "drawer":
                self.set_joint_state(name, DRAWER_OPEN_INIT_M if ("open", (name,)) in facts else 0.0)
            elif e.category == "stove":
                self.set_joint_state(name, KNOB_ON_INIT_RAD if ("turned_on", (name,)) in facts else 0.0)
        self.set_robot_joints(np.array(bodies.HOME_Q_RAD))
        self.settle(1.5)
        for name in self._entities:
            self.mark(name)

    def close(self) -> None:
        """Disconnect from the physics server (idempotent)."""
        if self.client_id >= 0 and p.isConnected(self.client_id):
            p.disconnect(self.client_id)
        self.client_id = -1

    def __enter__(self) -> SimWorld:
        return self

    def __exit__(
        self, exc: type[BaseException] | None, val: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()

    # -- state (oracle perception) ---------------------------------------------------------------------
    def object_names(self) -> tuple[str, ...]:
        """All named things: fixtures, the manifest's objects (drawers included), then distractors."""
        return tuple(self._entities)

    def distractor_names(self) -> tuple[str, ...]:
        """The distractors of the current layout (``distractor_1`` …)."""
        return tuple(n for n, e in self._entities.items() if e.role == "distractor")

    def category(self, name: str) -> str:
        """The category of ``name`` (``black_bowl``, ``drawer``, ``cabinet`` …)."""
        return self.entity(name).category

    def object_pose(self, name: str) -> Array:
        """``T_world_obj`` (4, 4): bottom centre, z up; a drawer's frame is its inner box's bottom centre."""
        e = self.entity(name)
        if e.link >= 0:
            state = p.getLinkState(
                e.body_id, e.link, computeForwardKinematics=True, physicsClientId=self.client_id
            )
            return pose_to_matrix(state[4], state[5])
        pos, orn = p.getBasePositionAndOrientation(e.body_id, physicsClientId=self.client_id)
        return pose_to_matrix(pos, orn) @ np.linalg.inv(e.T_obj_com)

    def set_object_pose(self, name: str, T_world_obj: Array) -> None:
        """Teleport ``name`` (not a drawer) to ``T_world_obj`` (4, 4) at rest; for layouts and tests."""
        e = self.entity(name)
        if e.link >= 0:
            raise ValueError(f"`{name}` moves on a joint; use set_joint_state")
        pos, orn = matrix_to_pose(T_world_obj @ e.T_obj_com)
        p.resetBasePositionAndOrientation(e.body_id, pos, orn, physicsClientId=self.client_id)
        p.resetBaseVelocity(e.body_id, [0.0] * 3, [0.0] * 3, physicsClientId=self.client_id)

    def object_aabb(self, name: str) -> tuple[Array, Array]:
        """World AABB (min (3,), max (3,)) in metres; for a stove or cabinet, the base only."""
        e = self.entity(name)
        if e.link >= 0:
            links = [e.link]
        else:
            first = 0 if e.model.joint is None else 1
            links = [-1, *range(first, p.getNumJoints(e.body_id, physicsClientId=self.client_id))]
        boxes = np.array([p.getAABB(e.body_id, k, physicsClientId=self.client_id) for k in links])
        return boxes[:, 0].min(axis=0), boxes[:, 1].max(axis=0)

    def joint_state(self, name: str) -> float:
        """A drawer's opening (m, 0 = closed) or a stove knob's angle (rad, 0 = off)."""
        e = self.entity(name)
        if e.model.joint is None:
            raise ValueError(f"`{name}` ({e.category}) has no joint")
        return float(p.getJointState(e.body_id, 0, physicsClientId=self.client_id)[0])

    def set_joint_state(self, name: str, value: float) -> None:
        """Set a drawer's opening (m) or a knob's angle (rad), at rest."""
        e = self.entity(name)
        if e.model.joint is None:
            raise ValueError(f"`{name}` ({e.category}) has no joint")
        p.resetJointState(e.body_id, 0, value, 0.0, physicsClientId=self.client_id)

    def switch_pose(self, name: str) -> Array:
        """``T_world_knob`` (4, 4) of a stove's knob: its base centre on the stove top, z along the axis."""
        e = self.entity(name)
        if e.category != "stove":
            raise ValueError(f"`{name}` ({e.category}) has no knob")
        state = p.getLinkState(e.body_id, 0, computeForwardKinematics=True, physicsClientId=self.client_id)
        return pose_to_matrix(state[4], state[5])

    def ee_pose(self) -> Array:
        """``T_world_ee`` (4, 4) of ``panda_grasptarget``."""
        state = p.getLinkState(self.robot_id, self.ee_link_index, computeForwardKinematics=True,
                               physicsClientId=self.client_id)  # fmt: skip
        return pose_to_matrix(state[4], state[5])

    def hand_pose(self) -> Array:
        """``T_world_hand`` (4, 4) of ``panda_hand`` (link 8), where the wrist camera is mounted."""
        state = p.getLinkState(self.robot_id, bodies.HAND_LINK, computeForwardKinematics=True,
                               physicsClientId=self.client_id)  # fmt: skip
        return pose_to_matrix(state[4], state[5])

    def joint_positions(self) -> Array:
        """``q_rad`` (7,) of the arm."""
        states = p.getJointStates(self.robot_id, self.arm_joint_indices, physicsClientId=self.client_id)
        return np.array([s[0] for s in states])

    def gripper_width_m(self) -> float:
        """The distance between the finger pads, 0 to 0.08 m."""
        states = p.getJointStates(self.robot_id, self.finger_joint_indices, physicsClientId=self.client_id)
        return float(states[0][0] + states[1][0])

    @property
    def gripper_closed(self) -> bool:
        """Whether the last gripper command was *close*."""
        return self._gripper_closed

    def touching(self, a: str, b: str | int) -> bool:
        """Whether ``a`` and ``b`` (a name, or a body id meaning all its links) are within ``CONTACT_M``."""
        ea = self.entity(a)
        kw: dict[str, int] = {} if ea.link < 0 and ea.model.joint is None else {"linkIndexA": ea.link}
        if isinstance(b, str):
            eb = self.entity(b)
            body_b = eb.body_id
            if eb.link >= 0 or eb.model.joint is not None:
                kw["linkIndexB"] = eb.link
        else:
            body_b = b
        pts = p.getClosestPoints(
            ea.body_id, body_b, predicates.CONTACT_M, physicsClientId=self.client_id, **kw
        )
        return len(pts) > 0

    def _touches_finger(self, e: Entity, finger: int) -> bool:
        pts = p.getClosestPoints(e.body_id, self.robot_id, predicates.CONTACT_M, linkIndexB=finger,
                                 physicsClientId=self.client_id)  # fmt: skip
        return len(pts) > 0

    def boxes_clearance(
        self, boxes: Sequence[tuple[Array, Array]], ignore: Sequence[str] = (), limit_m: float = 0.05
    ) -> float:
        """The least distance (m; negative: they overlap) between any of ``boxes`` (each ``T_world_box``
        (4, 4), half extents (3,)) and any body but the robot and ``ignore``'s, the table included;
        ``limit_m`` when nothing comes nearer. A query of shapes, not of bodies: nothing is added to
        the world (a hand planned to come down somewhere, tested before it moves)."""
        skip = {self.robot_id} | {self.entity(n).body_id for n in ignore}
        others = {e.body_id for e in self._entities.values()} | set(self.fixed_body_ids.values())
        least = float(limit_m)
        for T, half in boxes:
            key = tuple(round(float(h), 4) for h in half)
            shape = self._probe_shapes.get(key)
            if shape is None:
                shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=key, physicsClientId=self.client_id)
                self._probe_shapes[key] = shape
            pos, orn = matrix_to_pose(T)
            for body in others - skip:
                pts = p.getClosestPoints(
                    bodyA=-1, bodyB=body, distance=limit_m, collisionShapeA=shape,
                    collisionShapePositionA=pos, collisionShapeOrientationA=orn,
                    physicsClientId=self.client_id,
                )  # fmt: skip
                least = min([least, *(float(pt[8]) for pt in pts)])
        return least

    def finger_contacts(self) -> tuple[str, ...]:
        """The graspable objects touching either finger (held or not)."""
        return tuple(
            name
            for name, e in self._entities.items()
            if e.graspable and any(self._touches_finger(e, f) for f in self.finger_joint_indices)
        )

    def holding(self) -> str | None:
        """The graspable object between both fingers that nothing else carries (no support contact:
        not standing on the table, a wall's top or another object), else None. A neighbour it only
        brushes from the side does not count: a box lifted along a tall carton placed against it is
        held. Where no object touches both fingers, one that touches a finger while what it carries
        touches the other: a bowl gripped by its rim with another nested in it, whose wall lies against
        its own between the fingers (one finger on each bowl, the pair lifted)."""
        if not self._gripper_closed:
            return None
        fingers = self.finger_joint_indices
        touched = {
            name: {f for f in fingers if self._touches_finger(e, f)}
            for name, e in self._entities.items()
            if e.graspable
        }
        for name in (n for n, fs in touched.items() if len(fs) == len(fingers)):
            if not self._carried(name):
                return name
        for name, fs in touched.items():
            if not fs:
                continue
            e = self._entities[name]
            load = [o for o, ofs in touched.items() if o != name and ofs - fs]
            load = [o for o in load if checks.supported_by(self, self._entities[o], e)]
            if fs.union(*(touched[o] for o in load)) == set(fingers) and load and not self._carried(name):
                return name
        return None

    def _carried(self, name: str) -> bool:
        """Whether anything (another object, a fixture, the table) carries ``name``: a support contact."""
        e = self._entities[name]
        carriers: list[Entity | str] = [o for n, o in self._entities.items() if n != name]
        carriers += list(self.fixed_body_ids)
        return any(checks.supported_by(self, e, c) for c in carriers)

    def at_rest(self, name: str) -> bool:
        """Whether ``name`` moves slower than ``REST_LIN_M_S`` and ``REST_ANG_RAD_S``."""
        e = self.entity(name)
        if e.link >= 0:
            v = p.getJointState(e.body_id, e.link, physicsClientId=self.client_id)[1]
            return bool(abs(v) < predicates.REST_LIN_M_S)
        lin, ang = p.getBaseVelocity(e.body_id, physicsClientId=self.client_id)
        return bool(
            np.linalg.norm(lin) < predicates.REST_LIN_M_S and np.linalg.norm(ang) < predicates.REST_ANG_RAD_S
        )

    def mark(self, name: str) -> None:
        """Record ``name``'s current height as the reference of ``lifted``/``rise_m`` (done at reset)."""
        self._marks[name] = float(self.object_pose(name)[2, 3])

    def rise_m(self, name: str) -> float:
        """How far ``name`` is above its marked height, metres."""
        return float(self.object_pose(name)[2, 3]) - self._marks[name]

    # -- acting ----------------------------------------------------------------------------------------
    def step(self, n: int = 1) -> None:
        """Advance the physics by ``n`` ticks of 1/240 s with the current motor targets; then call the
        step listeners (a recorder) with the world."""
        for _ in range(n):
            p.stepSimulation(physicsClientId=self.client_id)
            self._hold_knob_limits()
        self.simulated_time_s += n / PHYSICS_HZ
        for listener in self.step_listeners:
            listener(self)

    def _hold_knob_limits(self) -> None:
        """Put a knob turned past a limit back at it, at rest. pybullet holds no limit of a revolute joint
        built by ``createMultiBody`` (``changeDynamics``' limits included: a velocity motor spun the stove's
        knob, limited to 0..pi/2, on to -3.6 rad); a finger closing beside the bar flicked it to -1.1
        rad, it spun on to -2.5, and every retry of ``turn_on`` then had to twist it 3.5 rad to reach
        ``turned_on``'s 0.5, past what the wrist turns. A drawer's prismatic limits hold as they are."""
        for body, lower, upper in self._knobs:
            q = p.getJointState(body, 0, physicsClientId=self.client_id)[0]
            if q < lower or q > upper:
                p.resetJointState(body, 0, min(max(q, lower), upper), 0.0, physicsClientId=self.client_id)

    def set_robot_joints(self, q_rad: Array, gripper_closed: bool = False) -> None:
        """Teleport the arm to ``q_rad`` (7,) at rest and the fingers open/closed; targets follow."""
        for j, q in zip(self.arm_joint_indices, q_rad, strict=True):
            p.resetJointState(self.robot_id, j, float(q), 0.0, physicsClientId=self.client_id)
        width = 0.0 if gripper_closed else bodies.FINGER_OPEN_M
        for j in self.finger_joint_indices:
            p.resetJointState(self.robot_id, j, width, 0.0, physicsClientId=self.client_id)
        self._gripper_closed = gripper_closed
        self._command_arm(np.asarray(q_rad, dtype=np.float64))
        self._command_gripper()
        self._ee_target = self.ee_pose()

    def _command_arm(self, q_rad: Array, qd_rad_s: Array | None = None) -> None:
        self._q_target = q_rad
        p.setJointMotorControlArray(
            self.robot_id,
            self.arm_joint_indices,
            p.POSITION_CONTROL,
            targetPositions=list(q_rad),
            targetVelocities=list(np.zeros(7) if qd_rad_s is None else qd_rad_s),
            forces=list(bodies.ARM_FORCE_N_M),
            positionGains=[0.2] * 7,
            velocityGains=[1.0] * 7,
            physicsClientId=self.client_id,
        )

    def _command_gripper(self) -> None:
        width = 0.0 if self._gripper_closed else bodies.FINGER_OPEN_M
        p.setJointMotorControlArray(
            self.robot_id,
            self.finger_joint_indices,
            p.POSITION_CONTROL,
            targetPositions=[width, width],
            forces=[bodies.FINGER_FORCE_N] * 2,
            physicsClientId=self.client_id,
        )

    def set_gripper(self, closed: bool) -> None:
        """Command the fingers closed (+1) or open (-1) and step until they stop (at most 0.5 s)."""
        self._gripper_closed = closed
        self._command_gripper()
        last = self.gripper_width_m()
        for _ in range(10):
            self.step(SUBSTEPS)
            width = self.gripper_width_m()
            if abs(width - last) < 2e-4:
                break
            last = width

    def execute_joint_trajectory(self, t_s: Array, q_rad: Array) -> None:
        """Track a joint trajectory with position control at 240 Hz, then hold its end until reached.

        Args:
            t_s: (N,) strictly increasing times in seconds (the first is the start, usually 0).
            q_rad: (N, 7) arm joint positions.
        """
        t_s, q_rad = np.asarray(t_s, dtype=np.float64), np.asarray(q_rad, dtype=np.float64)
        if t_s.ndim != 1 or q_rad.shape != (len(t_s), 7) or len(t_s) < 1 or np.any(np.diff(t_s) <= 0):
            raise ValueError(f"need t_s (N,) increasing and q_rad (N, 7); got {t_s.shape} and {q_rad.shape}")
        qd = np.gradient(q_rad, t_s, axis=0) if len(t_s) > 1 else np.zeros_like(q_rad)
        ticks = np.arange(t_s[0], t_s[-1], 1.0 / PHYSICS_HZ)[1:]
        for t in ticks:
            q = np.array([np.interp(t, t_s, q_rad[:, j]) for j in range(7)])
            v = np.array([np.interp(t, t_s, qd[:, j]) for j in range(7)])
            self._command_arm(q, v)
            self.step()
        self._command_arm(q_rad[-1])
        for _ in range(PHYSICS_HZ // 4):
            self.step()
            if np.max(np.abs(self.joint_positions() - q_rad[-1])) < 2e-3:
                break
        self._ee_target = self.ee_pose()

    def ik(self, T_world_ee: Array) -> Array:
        """Joint positions (7,) reaching ``T_world_ee`` from the current configuration (:func:`arm.ik`)."""
        return arm.ik(self.client_id, self.robot_id, self.ee_link_index, T_world_ee)

    def apply_action(self, action: Sequence[float] | Array) -> None:
        """One 20 Hz control step (12 physics ticks) of a 7-D delta end-effector action.

        Args:
            action: (7,) ``dpos_m`` (3,) in the world frame, ``drot`` (3,) axis-angle in radians about world
                axes applied at the end effector, and the gripper: > 0 closes (+1), <= 0 opens (-1). The
                position delta is scaled to at most ``MAX_DPOS_M``, the rotation to ``MAX_DROT_RAD``, and
                the joint motion to the datasheet speeds (:func:`arm.within_speed`).
        """
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        if a.shape != (7,) or not np.all(np.isfinite(a)):
            raise ValueError(f"an action is 7 finite numbers; got {a.shape} {a}")
        dpos, drot = a[:3], a[3:6]
        dpos = dpos * min(1.0, MAX_DPOS_M / max(float(np.linalg.norm(dpos)), 1e-12))
        drot = drot * min(1.0, MAX_DROT_RAD / max(float(np.linalg.norm(drot)), 1e-12))
        T_now = self.ee_pose()
        base = self._ee_target
        if (
            np.linalg.norm(base[:3, 3] - T_now[:3, 3]) > _RESYNC_M
            or rotation_angle_rad(base[:3, :3], T_now[:3, :3]) > 0.3
        ):
            base = T_now  # blocked by contact: do not wind up the target
        target = np.eye(4)
        target[:3, :3] = rotvec_to_matrix(drot) @ base[:3, :3]
        target[:3, 3] = base[:3, 3] + dpos
        self._ee_target = target
        q_start = self._q_target
        q_posture = arm.towards_posture(self.client_id, self.robot_id, self.ee_link_index, self.ik(target))
        q_goal = arm.within_speed(q_start, q_posture, CONTROL_HZ)
        closed = bool(a[6] > 0.0)
        if closed != self._gripper_closed:
            self._gripper_closed = closed
            self._command_gripper()
        for k in range(1, SUBSTEPS + 1):
            # Feed the step's joint velocity forward, except at its end, so a lone action does not overshoot.
            qd = (q_goal - q_start) * CONTROL_HZ if k < SUBSTEPS else None
            self._command_arm(q_start + (q_goal - q_start) * k / SUBSTEPS, qd)
            self.step()

    def release(self) -> None:
        """Open the gripper, then retreat 10 cm straight up (used when the interpreter backtracks)."""
        self.set_gripper(False)
        for _ in range(4):
            self.apply_action([0.0, 0.0, 0.025, 0.0, 0.0, 0.0, -1.0])
        self.step(SUBSTEPS)

    def lift_holding(self, dz_m: float) -> None:
        """Raise the hand ``dz_m`` straight up with the gripper as it is (an object in it stays held)."""
        closed = 1.0 if self._gripper_closed else -1.0
        steps = max(1, int(np.ceil(dz_m / 0.025)))
        for _ in range(steps):
            self.apply_action([0.0, 0.0, dz_m / steps, 0.0, 0.0, 0.0, closed])
        self.step(SUBSTEPS)

    def settle(self, max_s: float, names: Sequence[str] | None = None) -> bool:
        """Step with the robot holding still until every free body (or each of ``names``) is at rest, for
        at most ``max_s`` (simulated); whether it came to rest."""
        movers = (
            [n for n, e in self._entities.items() if e.model.mass_kg > 0.0 or e.link >= 0]
            if names is None
            else list(names)
        )
        for _ in range(max(1, int(max_s * CONTROL_HZ))):
            self.step(SUBSTEPS)
            if all(self.at_rest(n) for n in movers):
                return True
        return False

    # -- sensing -----------------------------------------------------------------------------------------
    def render(self, camera: str) -> RenderedView:
        """Render ``wrist`` or ``agentview`` (RGB, segmentation by object, robot mask, depth, K, pose)."""
        names = self.object_names()
        lookup: dict[tuple[int, int], int] = {}
        for k, name in enumerate(names):
            e = self._entities[name]
            if e.category == "drawer":
                lookup[(e.body_id, 0)] = k + 1
            elif e.model.joint is not None and e.category != "cabinet":
                lookup[(e.body_id, -2)] = k + 1
            else:
                lookup[(e.body_id, -1)] = k + 1
        seg_names: dict[int, str | None] = {0: None} | {k + 1: n for k, n in enumerate(names)}
        T_world_cam = camera_pose(camera, self.hand_pose())
        # The arm is behind the wrist camera; not drawing its meshes saves two thirds of the frame time.
        hidden = _ARM_LINKS_BEHIND_WRIST if camera == "wrist" else ()
        for link in hidden:
            p.changeVisualShape(self.robot_id, link, rgbaColor=[1, 1, 1, 0], physicsClientId=self.client_id)
        try:
            return render(
                self.client_id, self.camera_config, camera, T_world_cam, lookup, seg_names, self.robot_id
            )
        finally:
            for link in hidden:
                rgba = self._robot_rgba.get(link, (1.0, 1.0, 1.0, 1.0))
                p.changeVisualShape(self.robot_id, link, rgbaColor=list(rgba), physicsClientId=self.client_id)

    # -- predicates --------------------------------------------------------------------------------------
    def evaluate(self, predicate: str, args: Sequence[str]) -> bool:
        """Evaluate a predicate on the current state (:mod:`runtime.sim.checks`; thresholds in
        :mod:`runtime.sim.predicates`).

        ``in(a, c)``: a's body inside c's inner walls, its lowest point below the rim, and a resting on
        c's floor or on what is in c. ``on(a, b)``: a's origin within b's xy tolerance (3 cm; plates and
        stoves 5 cm), not below b's, and resting on b. ``right_of``/``left_of``: beside b along world ±y
        and resting on something that carries b too. "Resting" is a support contact (the carrier's
        surface faces up there) with a not in the closed hand. ``settled(x)``: carried by something, at
        rest, the gripper open and no part of the robot touching x. ``lifted(x)``: risen >= 3 cm over
        its mark; ``open``/``closed`` drawer; ``turned_on``/``turned_off`` stove knob; ``holding(x)``.
        Unknown predicates, names or a wrong arity raise ``ValueError``/``KeyError`` (a caller's bug).
        """
        return checks.evaluate(self, predicate, args)
