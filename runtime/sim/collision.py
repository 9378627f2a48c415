"""Collision checking of Panda configurations against a pybullet world, for the reaching module.

Uses pybullet's distance queries (``getClosestPoints``) on the world's own bodies, so no geometry is
copied: the arm is posed with ``resetJointStatesMultiDof`` for a check and put back afterwards. Exact
queries run only for link pairs whose bounding boxes overlap (the obstacles' boxes are read once per
session). pybullet's own contact pass (``performCollisionDetection``) is not used: it recomputes every
resting contact in the scene on each call, which costs more than the queries themselves. Self-collision
uses an explicit list of link pairs, because pybullet reports a permanent contact between
``panda_link7`` and ``panda_hand`` (they overlap by design) and filter pairs do not affect
``getClosestPoints``.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager

import numpy as np
import pybullet as p
from numpy.typing import NDArray

from runtime.geometry import FloatArray, invert_T, make_T, matrix_from_quat_xyzw, quat_xyzw_from_matrix

from . import predicates as pr

BASE_LINK = -1
LINK7, HAND, LEFT_FINGER, RIGHT_FINGER = 6, 8, 9, 10
_PROXIMAL = (BASE_LINK, 0, 1)
_DISTAL = (4, 5, LINK7, HAND, LEFT_FINGER, RIGHT_FINGER)
PANDA_SELF_PAIRS = (*((a, b) for a in _PROXIMAL for b in _DISTAL), (4, LINK7), (4, HAND))
"""Link pairs of pybullet_data's Panda that can collide within the datasheet limits.

Found MoveIt-setup-assistant style: of the non-adjacent pairs, only these touched in 20,000 uniform
random configurations (panda_link0–2 against link5 onwards, link5 against link7 and the hand). The
others never did, and ``panda_link7``↔``panda_hand`` always does (their meshes overlap by design)."""
GRIPPER_LINKS = frozenset({LINK7, 7, HAND, LEFT_FINGER, RIGHT_FINGER, 11})
"""Links a held object may touch: link7, the flange, hand, fingers and grasp frame."""


def _overlap(lo_a: FloatArray, hi_a: FloatArray, lo_b: FloatArray, hi_b: FloatArray) -> NDArray[np.bool_]:
    """Whether axis-aligned boxes overlap, broadcasting over leading axes; corners ``(..., 3)``."""
    return np.asarray(((lo_a <= hi_b) & (lo_b <= hi_a)).all(axis=-1))


class PybulletCollisionChecker:
    """:class:`runtime.reaching.collision.CollisionChecker` over the bodies of a pybullet client.

    Every link of every body other than the robot (present when the checker is built) is an obstacle,
    except a held object and what rides on it (a bowl nested in the held bowl, a box in it), which move
    with the grasp frame and are checked against the obstacles and the arm links outside the gripper.
    A contact counts when the signed distance is below ``-tolerance_m`` (touching is not a collision).
    """

    def __init__(
        self,
        client_id: int,
        robot_id: int,
        arm_joint_indices: Sequence[int],
        ee_link_index: int,
        named_bodies: Mapping[str, int],
        tolerance_m: float = 1e-4,
        named_links: Mapping[tuple[int, int], str] | None = None,
    ) -> None:
        """Read the robot and the world's bodies.

        Args:
            client_id: the pybullet physics client.
            robot_id: the Panda's body id (pybullet_data's ``franka_panda/panda.urdf``).
            arm_joint_indices: the seven arm joints, in chain order.
            ee_link_index: the grasp-frame link (``panda_grasptarget``).
            named_bodies: object names to body ids, for :meth:`attach` and messages.
            tolerance_m: penetration depth tolerated before a contact counts.
            named_links: (body id, link index) to the name of what that link is (a drawer of a
                cabinet), for messages; a body's other links are named by its first name in
                ``named_bodies`` (the fixture's, not its drawer's).
        """
        cid = client_id
        self.client_id = cid
        self.robot_id = robot_id
        self.arm_joints = list(arm_joint_indices)
        self.ee_link = ee_link_index
        self.tolerance_m = tolerance_m
        self._bodies = dict(named_bodies)
        self._names: dict[int, str] = {}
        for name, body in named_bodies.items():
            self._names.setdefault(body, name)
        self._link_labels = dict(named_links or {})
        n_links = p.getNumJoints(robot_id, physicsClientId=cid)
        self._link_names = {-1: "panda_link0"} | {
            j: p.getJointInfo(robot_id, j, physicsClientId=cid)[12].decode() for j in range(n_links)
        }
        shaped = [j for j in range(n_links) if p.getCollisionShapeData(robot_id, j, physicsClientId=cid)]
        self._moving_links = shaped
        # Rows of the per-check box array: the base first, then the moving links.
        row = {BASE_LINK: 0} | {link: i + 1 for i, link in enumerate(shaped)}
        pairs = [(a, b) for a, b in PANDA_SELF_PAIRS if a in row and b in row]
        self._self_pairs = pairs
        self._pair_rows = (np.array([row[a] for a, _ in pairs]), np.array([row[b] for _, b in pairs]))
        self._base_aabb = np.array(p.getAABB(robot_id, BASE_LINK, physicsClientId=cid))
        self._held_rows = np.array([row[j] for j in shaped if j not in GRIPPER_LINKS])
        parts = []
        for i in range(p.getNumBodies(physicsClientId=cid)):
            body = p.getBodyUniqueId(i, physicsClientId=cid)
            if body == robot_id:
                continue
            for link in range(-1, p.getNumJoints(body, physicsClientId=cid)):
                if p.getCollisionShapeData(body, link, physicsClientId=cid):
                    parts.append((body, link))
        self._part_body = np.array([b for b, _ in parts], dtype=int)
        self._part_link = np.array([k for _, k in parts], dtype=int)
        self._part_aabbs = np.zeros((len(parts), 2, 3))
        self._held: int | None = None
        self._T_ee_held = np.eye(4)
        self._riders: dict[int, FloatArray] = {}  # body -> its pose in the grasp frame
        self._depth = 0

    @property
    def T_world_base(self) -> FloatArray:
        """The robot base link's pose ``(4, 4)`` in the world.

        pybullet reports a base's centre-of-mass frame; the link frame (what the URDF's kinematics
        start from) is that frame times the inverse of the link's local inertial frame.
        """
        info = p.getDynamicsInfo(self.robot_id, BASE_LINK, physicsClientId=self.client_id)
        T_link_com = make_T(matrix_from_quat_xyzw(np.asarray(info[4])), np.asarray(info[3]))
        return self._body_pose(self.robot_id) @ invert_T(T_link_com)

    def _body_pose(self, body: int) -> FloatArray:
        pos, quat_xyzw = p.getBasePositionAndOrientation(body, physicsClientId=self.client_id)
        return make_T(matrix_from_quat_xyzw(np.asarray(quat_xyzw)), np.asarray(pos))

    def _ee_pose(self) -> FloatArray:
        state = p.getLinkState(
            self.robot_id, self.ee_link, computeForwardKinematics=True, physicsClientId=self.client_id
        )
        return make_T(matrix_from_quat_xyzw(np.asarray(state[5])), np.asarray(state[4]))

    def attach(self, name: str) -> None:
        """Hold object ``name`` at its current pose relative to the grasp frame, with what rides on it
        (:meth:`_riders_of`) at theirs: they move with the hand and are no obstacles to it."""
        if name not in self._bodies:
            raise KeyError(f"cannot attach unknown object {name!r}; known: {sorted(self._bodies)}")
        self._held = self._bodies[name]
        T_ee_world = invert_T(self._ee_pose())
        self._T_ee_held = T_ee_world @ self._body_pose(self._held)
        self._riders = {b: T_ee_world @ self._body_pose(b) for b in self._riders_of(self._held)}

    def _riders_of(self, held: int) -> list[int]:
        """The named movable bodies (base mass above zero, fixed joints only: a bowl's body and its
        collision link) resting on ``held``, and on those, and so on: a support contact (within
        ``CONTACT_M``, the normal on the body below pointing up by at least ``SUPPORT_NORMAL_Z``, the
        success checks' own test). Lifted with the held object, they stay where they rest in it; as
        obstacles, a bowl nested in a held bowl touches the hand that grips the pair."""
        cid = self.client_id
        movable = [
            b
            for b in dict.fromkeys(self._bodies.values())
            if b not in (held, self.robot_id)
            and all(
                p.getJointInfo(b, j, physicsClientId=cid)[2] == p.JOINT_FIXED
                for j in range(p.getNumJoints(b, physicsClientId=cid))
            )
            and p.getDynamicsInfo(b, BASE_LINK, physicsClientId=cid)[0] > 0.0
        ]
        out: list[int] = []
        todo = [held]
        while todo:
            below = todo.pop()
            for b in movable:
                if b in out:
                    continue
                pts = p.getClosestPoints(b, below, pr.CONTACT_M, physicsClientId=cid)
                if any(pt[7][2] >= pr.SUPPORT_NORMAL_Z for pt in pts):
                    out.append(b)
                    todo.append(b)
        return out

    def detach(self) -> None:
        """Release the held object (and what rides on it), if any."""
        self._held = None
        self._riders = {}

    @contextmanager
    def session(self) -> Iterator[None]:
        """Save the arm's joint states and the held object's state, read the obstacles' boxes, and
        restore the saved state when the outermost session ends; checks inside a session skip all that."""
        if self._depth > 0:
            self._depth += 1
            try:
                yield
            finally:
                self._depth -= 1
            return
        cid = self.client_id
        saved = [p.getJointState(self.robot_id, j, physicsClientId=cid)[:2] for j in self.arm_joints]
        carried = self._carried()
        carried_state = [
            (
                b,
                p.getBasePositionAndOrientation(b, physicsClientId=cid),
                p.getBaseVelocity(b, physicsClientId=cid),
            )
            for b in carried
        ]
        for i, (body, link) in enumerate(zip(self._part_body, self._part_link, strict=True)):
            self._part_aabbs[i] = p.getAABB(int(body), int(link), physicsClientId=cid)
        self._depth = 1
        try:
            yield
        finally:
            self._depth = 0
            p.resetJointStatesMultiDof(
                self.robot_id,
                self.arm_joints,
                targetValues=[[pos] for pos, _ in saved],
                targetVelocities=[[vel] for _, vel in saved],
                physicsClientId=cid,
            )
            for b, (pos, quat), (lin, ang) in carried_state:
                p.resetBasePositionAndOrientation(b, pos, quat, physicsClientId=cid)
                p.resetBaseVelocity(b, lin, ang, physicsClientId=cid)

    def _carried(self) -> dict[int, FloatArray]:
        """The bodies that move with the hand (the held object, then its riders): their grasp-frame poses."""
        if self._held is None:
            return {}
        return {self._held: self._T_ee_held} | self._riders

    def _set(self, q_rad: FloatArray) -> None:
        cid = self.client_id
        values = [[float(v)] for v in q_rad]
        p.resetJointStatesMultiDof(self.robot_id, self.arm_joints, targetValues=values, physicsClientId=cid)
        carried = self._carried()
        if carried:
            T_world_ee = self._ee_pose()
            for body, T_ee_body in carried.items():
                T = T_world_ee @ T_ee_body
                quat = quat_xyzw_from_matrix(T[:3, :3])
                p.resetBasePositionAndOrientation(body, T[:3, 3].tolist(), quat.tolist(), physicsClientId=cid)

    def _hits(self, body_a: int, body_b: int, link_a: int, link_b: int) -> bool:
        points = p.getClosestPoints(
            body_a, body_b, 0.0, linkIndexA=link_a, linkIndexB=link_b, physicsClientId=self.client_id
        )
        return any(pt[8] < -self.tolerance_m for pt in points)

    def _first_self_contact(self, boxes: FloatArray) -> str | None:
        """The first contact of the arm with itself at the current pose (link AABBs ``boxes``), or None."""
        rows_a, rows_b = self._pair_rows
        near_pairs = _overlap(boxes[rows_a, 0], boxes[rows_a, 1], boxes[rows_b, 0], boxes[rows_b, 1])
        for k in np.nonzero(near_pairs)[0]:
            a, b = self._self_pairs[k]
            if self._hits(self.robot_id, self.robot_id, a, b):
                return f"{self._link_names[a]} hits {self._link_names[b]}"
        return None

    def _link_boxes(self) -> FloatArray:
        cid, robot = self.client_id, self.robot_id
        return np.array(
            [self._base_aabb, *(p.getAABB(robot, j, physicsClientId=cid) for j in self._moving_links)]
        )

    def self_contact(self, q_rad: FloatArray) -> str | None:
        """The first contact of the arm with itself at ``q_rad (7,)``, described, or ``None``."""
        with self.session():
            self._set(np.asarray(q_rad, dtype=np.float64))
            return self._first_self_contact(self._link_boxes())

    def _first_contact(self) -> str | None:
        """The first contact at the current pose, described, or ``None``."""
        cid, robot = self.client_id, self.robot_id
        boxes = self._link_boxes()
        carried = list(self._carried())
        active = ~np.isin(self._part_body, carried)
        parts_lo, parts_hi = self._part_aabbs[:, 0], self._part_aabbs[:, 1]
        near = _overlap(boxes[1:, None, 0], boxes[1:, None, 1], parts_lo[None], parts_hi[None]) & active[None]
        for li, pi in zip(*np.nonzero(near), strict=True):
            link, body, part = self._moving_links[li], int(self._part_body[pi]), int(self._part_link[pi])
            if self._hits(robot, body, link, part):
                return f"{self._link_names[link]} hits {self._name(body, part)}"
        itself = self._first_self_contact(boxes)
        if itself is not None:
            return itself
        for held in carried:
            lo, hi = np.array(p.getAABB(held, BASE_LINK, physicsClientId=cid))
            for pi in np.nonzero(_overlap(lo, hi, parts_lo, parts_hi) & active)[0]:
                body, part = int(self._part_body[pi]), int(self._part_link[pi])
                if self._hits(held, body, BASE_LINK, part):
                    return f"held {self._name(held)} hits {self._name(body, part)}"
            rows = self._held_rows
            for k in np.nonzero(_overlap(lo, hi, boxes[rows, 0], boxes[rows, 1]))[0]:
                link = self._moving_links[int(rows[k]) - 1]
                if self._hits(held, robot, BASE_LINK, link):
                    return f"held {self._name(held)} hits {self._link_names[link]}"
        return None

    def _name(self, body: int, link: int = BASE_LINK) -> str:
        label = self._link_labels.get((body, link))
        if label is not None:
            return label
        name = self._names.get(body, f"body {body}")
        return name if link == BASE_LINK else f"{name} (link {link})"

    def ik_seeds(self, q_start_rad: FloatArray, T_world_targets: FloatArray) -> FloatArray:
        """Seeds for the IK solver of record: pybullet's iterative IK from ``q_start_rad`` towards each
        target ``(G, 4, 4)``; returns ``(G, 7)``, not checked against limits or collisions."""
        cid = self.client_id
        seeds = []
        with self.session():
            for T in np.asarray(T_world_targets):
                self._set(np.asarray(q_start_rad, dtype=np.float64))
                q = p.calculateInverseKinematics(
                    self.robot_id,
                    self.ee_link,
                    T[:3, 3].tolist(),
                    quat_xyzw_from_matrix(T[:3, :3]).tolist(),
                    maxNumIterations=100,
                    residualThreshold=1e-4,
                    physicsClientId=cid,
                )
                seeds.append(q[: len(self.arm_joints)])
        return np.array(seeds, dtype=np.float64)

    def is_free(self, q_rad: FloatArray) -> bool:
        """Whether ``q_rad (7,)`` is collision-free."""
        if self._depth == 0:
            return self.explain(q_rad) is None
        self._set(q_rad)
        return self._first_contact() is None

    def are_free(self, q_rad: FloatArray) -> NDArray[np.bool_]:
        """Per-configuration freedom of ``q_rad (N, 7)``, shape ``(N,)``."""
        q = np.atleast_2d(np.asarray(q_rad, dtype=np.float64))
        out = np.zeros(q.shape[0], dtype=bool)
        with self.session():
            for i, qi in enumerate(q):
                self._set(qi)
                out[i] = self._first_contact() is None
        return out

    def all_free(self, q_rad: FloatArray) -> bool:
        """Whether every configuration of ``q_rad (N, 7)`` is free, checked in order (stops at a hit)."""
        with self.session():
            for qi in np.atleast_2d(np.asarray(q_rad, dtype=np.float64)):
                self._set(qi)
                if self._first_contact() is not None:
                    return False
        return True

    def explain(self, q_rad: FloatArray) -> str | None:
        """The first collision at ``q_rad (7,)``, described, or ``None`` when it is free."""
        with self.session():
            self._set(np.asarray(q_rad, dtype=np.float64))
            return self._first_contact()
