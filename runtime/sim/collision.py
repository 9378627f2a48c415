"""Collision checking of Panda configurations against a pybullet world, for the reaching module.

Uses pybullet's distance queries (``getClosestPoints``) on the world's own bodies, so no geometry is
copied: the arm is posed with ``resetJointState`` for a check and put back afterwards. Self-collision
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

from runtime.reaching.se3 import FloatArray, invert_T, make_T, matrix_from_quat_xyzw, quat_xyzw_from_matrix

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
    return np.asarray(np.all((lo_a <= hi_b) & (lo_b <= hi_a), axis=-1))


class PybulletCollisionChecker:
    """:class:`runtime.reaching.collision.CollisionChecker` over the bodies of a pybullet client.

    Every body other than the robot is an obstacle, except a held object, which moves with the grasp
    frame and is checked against the obstacles and the arm links outside the gripper. A contact
    counts when the signed distance is below ``-tolerance_m`` (touching is not a collision). Exact
    distance queries run only for link/body pairs whose bounding boxes overlap.
    """

    def __init__(
        self,
        client_id: int,
        robot_id: int,
        arm_joint_indices: Sequence[int],
        ee_link_index: int,
        named_bodies: Mapping[str, int],
        tolerance_m: float = 1e-4,
    ) -> None:
        """Read the robot and the world's bodies.

        Args:
            client_id: the pybullet physics client.
            robot_id: the Panda's body id (pybullet_data's ``franka_panda/panda.urdf``).
            arm_joint_indices: the seven arm joints, in chain order.
            ee_link_index: the grasp-frame link (``panda_grasptarget``).
            named_bodies: object names to body ids, for :meth:`attach` and messages.
            tolerance_m: penetration depth tolerated before a contact counts.
        """
        cid = client_id
        self.client_id = cid
        self.robot_id = robot_id
        self.arm_joints = list(arm_joint_indices)
        self.ee_link = ee_link_index
        self.tolerance_m = tolerance_m
        self._bodies = dict(named_bodies)
        self._names = {body: name for name, body in named_bodies.items()}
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
        self._held: int | None = None
        self._T_ee_held = np.eye(4)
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
        """Hold object ``name`` at its current pose relative to the grasp frame."""
        if name not in self._bodies:
            raise KeyError(f"cannot attach unknown object {name!r}; known: {sorted(self._bodies)}")
        self._held = self._bodies[name]
        self._T_ee_held = invert_T(self._ee_pose()) @ self._body_pose(self._held)

    def detach(self) -> None:
        """Release the held object, if any."""
        self._held = None

    @contextmanager
    def session(self) -> Iterator[None]:
        """Save the arm's joint states and the held object's state and restore them when the outermost
        session ends; checks inside a session skip their own saving."""
        if self._depth > 0:
            self._depth += 1
            try:
                yield
            finally:
                self._depth -= 1
            return
        cid = self.client_id
        saved = [p.getJointState(self.robot_id, j, physicsClientId=cid)[:2] for j in self.arm_joints]
        held = self._held
        held_state = None
        if held is not None:
            held_state = (
                p.getBasePositionAndOrientation(held, physicsClientId=cid),
                p.getBaseVelocity(held, physicsClientId=cid),
            )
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
            if held is not None and held_state is not None:
                (pos, quat), (lin, ang) = held_state
                p.resetBasePositionAndOrientation(held, pos, quat, physicsClientId=cid)
                p.resetBaseVelocity(held, lin, ang, physicsClientId=cid)

    def _set(self, q_rad: FloatArray) -> None:
        cid = self.client_id
        values = [[float(v)] for v in q_rad]
        p.resetJointStatesMultiDof(self.robot_id, self.arm_joints, targetValues=values, physicsClientId=cid)
        if self._held is not None:
            T = self._ee_pose() @ self._T_ee_held
            quat = quat_xyzw_from_matrix(T[:3, :3])
            p.resetBasePositionAndOrientation(self._held, T[:3, 3].tolist(), quat.tolist(), physicsClientId=cid)

    def _hits(self, body_a: int, body_b: int, link_a: int, link_b: int) -> bool:
        points = p.getClosestPoints(
            body_a, body_b, 0.0, linkIndexA=link_a, linkIndexB=link_b, physicsClientId=self.client_id
        )
        return any(pt[8] < -self.tolerance_m for pt in points)

    def _first_contact(self) -> str | None:
        """The first contact at the current pose, described, or ``None``.

        Contacts with the scene come from pybullet's own collision pass (its broadphase keeps this
        cheap); self-collision is checked on :data:`PANDA_SELF_PAIRS` whose boxes overlap.
        """
        cid, robot, held, tol = self.client_id, self.robot_id, self._held, self.tolerance_m
        p.performCollisionDetection(physicsClientId=cid)
        for pt in p.getContactPoints(bodyA=robot, physicsClientId=cid):
            if pt[8] >= -tol:
                continue
            other, link = (pt[2], pt[3]) if pt[1] == robot else (pt[1], pt[4])
            if other == robot or link == BASE_LINK or (other == held and link in GRIPPER_LINKS):
                continue
            if other == held:
                return f"held {self._name(other)} hits {self._link_names[link]}"
            return f"{self._link_names[link]} hits {self._name(other)}"
        if held is not None:
            for pt in p.getContactPoints(bodyA=held, physicsClientId=cid):
                other = pt[2] if pt[1] == held else pt[1]
                if pt[8] < -tol and other != robot:
                    return f"held {self._name(held)} hits {self._name(other)}"
        boxes = np.array([self._base_aabb, *(p.getAABB(robot, j, physicsClientId=cid) for j in self._moving_links)])
        rows_a, rows_b = self._pair_rows
        near_pairs = _overlap(boxes[rows_a, 0], boxes[rows_a, 1], boxes[rows_b, 0], boxes[rows_b, 1])
        for k in np.nonzero(near_pairs)[0]:
            a, b = self._self_pairs[k]
            if self._hits(robot, robot, a, b):
                return f"{self._link_names[a]} hits {self._link_names[b]}"
        return None

    def _name(self, body: int) -> str:
        return self._names.get(body, f"body {body}")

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
        """Whether every configuration of ``q_rad (N, 7)`` is free, checked in order; stops at the first hit."""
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
