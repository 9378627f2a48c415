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
NEVER_CHECKED_SELF_PAIRS = frozenset({(LINK7, HAND), (HAND, LEFT_FINGER), (HAND, RIGHT_FINGER), (9, 10)})
"""link7↔hand overlap permanently; the fingers slide on the hand and on each other."""
GRIPPER_LINKS = frozenset({LINK7, 7, HAND, LEFT_FINGER, RIGHT_FINGER, 11})
"""Links a held object may touch: the flange, hand and fingers."""


def _link_parents(client_id: int, body: int) -> dict[int, int]:
    return {
        j: p.getJointInfo(body, j, physicsClientId=client_id)[16]
        for j in range(p.getNumJoints(body, physicsClientId=client_id))
    }


def _has_collision_shape(client_id: int, body: int, link: int) -> bool:
    return len(p.getCollisionShapeData(body, link, physicsClientId=client_id)) > 0


def self_collision_pairs(client_id: int, robot_id: int) -> list[tuple[int, int]]:
    """Link pairs of the robot worth checking: both links have geometry and neither is the other's
    parent or grandparent through a link without geometry, minus :data:`NEVER_CHECKED_SELF_PAIRS`."""
    parents = _link_parents(client_id, robot_id)
    links = [BASE_LINK, *parents]
    shaped = [link for link in links if _has_collision_shape(client_id, robot_id, link)]

    def solid_parent(link: int) -> int:
        parent = parents[link]
        while parent != BASE_LINK and not _has_collision_shape(client_id, robot_id, parent):
            parent = parents[parent]
        return parent

    adjacent = {(min(link, solid_parent(link)), max(link, solid_parent(link))) for link in shaped if link >= 0}
    pairs = []
    for i, a in enumerate(shaped):
        for b in shaped[i + 1 :]:
            pair = (min(a, b), max(a, b))
            if pair not in adjacent and pair not in NEVER_CHECKED_SELF_PAIRS:
                pairs.append(pair)
    return pairs


class PybulletCollisionChecker:
    """:class:`runtime.reaching.collision.CollisionChecker` over the bodies of a pybullet client.

    Every body other than the robot is an obstacle, except a held object, which moves with the grasp
    frame and is checked against the obstacles and the arm links outside the gripper. A contact
    counts when the signed distance is below ``-tolerance_m`` (touching is not a collision).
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
            robot_id: the Panda's body id.
            arm_joint_indices: the seven arm joints, in chain order.
            ee_link_index: the grasp-frame link (``panda_grasptarget``).
            named_bodies: object names to body ids, for :meth:`attach` and messages.
            tolerance_m: penetration depth tolerated before a contact counts.
        """
        self.client_id = client_id
        self.robot_id = robot_id
        self.arm_joints = list(arm_joint_indices)
        self.ee_link = ee_link_index
        self.names = {body: name for name, body in named_bodies.items()}
        self._bodies = dict(named_bodies)
        self.tolerance_m = tolerance_m
        self.self_pairs = self_collision_pairs(client_id, robot_id)
        n_bodies = p.getNumBodies(physicsClientId=client_id)
        all_ids = [p.getBodyUniqueId(i, physicsClientId=client_id) for i in range(n_bodies)]
        self._obstacles = [b for b in all_ids if b != robot_id]
        n_links = p.getNumJoints(robot_id, physicsClientId=client_id)
        self._held_vs_links = [link for link in range(n_links) if link not in GRIPPER_LINKS]
        self._held: int | None = None
        self._T_ee_held = np.eye(4)

    @property
    def T_world_base(self) -> FloatArray:
        """The robot base pose ``(4, 4)`` in the world."""
        pos, quat_xyzw = p.getBasePositionAndOrientation(self.robot_id, physicsClientId=self.client_id)
        return make_T(matrix_from_quat_xyzw(np.asarray(quat_xyzw)), np.asarray(pos))

    def _body_pose(self, body: int) -> FloatArray:
        pos, quat_xyzw = p.getBasePositionAndOrientation(body, physicsClientId=self.client_id)
        return make_T(matrix_from_quat_xyzw(np.asarray(quat_xyzw)), np.asarray(pos))

    def _ee_pose(self) -> FloatArray:
        state = p.getLinkState(self.robot_id, self.ee_link, computeForwardKinematics=True, physicsClientId=self.client_id)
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
    def _posed(self) -> Iterator[None]:
        """Save the arm's joint states and the held object's pose; restore them on exit."""
        cid = self.client_id
        saved = [p.getJointState(self.robot_id, j, physicsClientId=cid)[:2] for j in self.arm_joints]
        held = self._held
        held_state = None
        if held is not None:
            held_state = (
                p.getBasePositionAndOrientation(held, physicsClientId=cid),
                p.getBaseVelocity(held, physicsClientId=cid),
            )
        try:
            yield
        finally:
            for j, (pos, vel) in zip(self.arm_joints, saved, strict=True):
                p.resetJointState(self.robot_id, j, pos, vel, physicsClientId=cid)
            if held is not None and held_state is not None:
                (pos, quat), (lin, ang) = held_state
                p.resetBasePositionAndOrientation(held, pos, quat, physicsClientId=cid)
                p.resetBaseVelocity(held, lin, ang, physicsClientId=cid)

    def _set(self, q_rad: FloatArray) -> None:
        for j, value in zip(self.arm_joints, q_rad, strict=True):
            p.resetJointState(self.robot_id, j, float(value), physicsClientId=self.client_id)
        if self._held is not None:
            T = self._ee_pose() @ self._T_ee_held
            p.resetBasePositionAndOrientation(
                self._held, T[:3, 3].tolist(), quat_xyzw_from_matrix(T[:3, :3]).tolist(), physicsClientId=self.client_id
            )

    def _first_contact(self) -> str | None:
        """The first contact at the current pose, described, or ``None``."""
        cid, robot, tol = self.client_id, self.robot_id, self.tolerance_m
        for body in self._obstacles:
            if body == self._held:
                continue
            for point in p.getClosestPoints(robot, body, 0.0, physicsClientId=cid):
                if point[8] < -tol and point[3] != BASE_LINK:
                    return f"robot link {point[3]} hits {self._name(body)}"
        for a, b in self.self_pairs:
            for point in p.getClosestPoints(robot, robot, 0.0, linkIndexA=a, linkIndexB=b, physicsClientId=cid):
                if point[8] < -tol:
                    return f"robot link {a} hits robot link {b}"
        held = self._held
        if held is not None:
            for body in self._obstacles:
                if body == held:
                    continue
                for point in p.getClosestPoints(held, body, 0.0, physicsClientId=cid):
                    if point[8] < -tol:
                        return f"held {self._name(held)} hits {self._name(body)}"
            for link in self._held_vs_links:
                for point in p.getClosestPoints(held, robot, 0.0, linkIndexB=link, physicsClientId=cid):
                    if point[8] < -tol:
                        return f"held {self._name(held)} hits robot link {link}"
        return None

    def _name(self, body: int) -> str:
        return self.names.get(body, f"body {body}")

    def is_free(self, q_rad: FloatArray) -> bool:
        """Whether ``q_rad (7,)`` is collision-free."""
        return self.explain(q_rad) is None

    def are_free(self, q_rad: FloatArray) -> NDArray[np.bool_]:
        """Per-configuration freedom of ``q_rad (N, 7)``, shape ``(N,)``."""
        q = np.atleast_2d(np.asarray(q_rad, dtype=np.float64))
        out = np.zeros(q.shape[0], dtype=bool)
        with self._posed():
            for i, qi in enumerate(q):
                self._set(qi)
                out[i] = self._first_contact() is None
        return out

    def explain(self, q_rad: FloatArray) -> str | None:
        """The first collision at ``q_rad (7,)``, described, or ``None`` when it is free."""
        with self._posed():
            self._set(np.asarray(q_rad, dtype=np.float64))
            return self._first_contact()
