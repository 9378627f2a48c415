"""The pybullet collision checker: scene, self and held-object collisions, no false link7–hand
contact, and the world left as it was."""

from __future__ import annotations

import itertools

import numpy as np
import pybullet as p
import pytest
from reach_scene import Scene

from runtime.reaching import PandaKinematics
from runtime.reaching.approach import face_down
from runtime.reaching.kinematics import Q_HOME_RAD, JointLimits
from runtime.sim.collision import HAND, LINK7, PANDA_SELF_PAIRS

pytestmark = pytest.mark.sim


def _ik(kinematics: PandaKinematics, position: list[float]) -> np.ndarray:
    sols = kinematics.ik_grasp(face_down(np.array(position), 0.0), Q_HOME_RAD[None])
    assert len(sols) > 0
    return np.asarray(sols.q_rad[np.argmin(np.linalg.norm(sols.q_rad - Q_HOME_RAD, axis=1))])


def test_home_is_free_and_link7_hand_is_not_reported(scene: Scene) -> None:
    assert (LINK7, HAND) not in PANDA_SELF_PAIRS
    contact = p.getClosestPoints(
        scene.robot_id,
        scene.robot_id,
        0.0,
        linkIndexA=LINK7,
        linkIndexB=HAND,
        physicsClientId=scene.client_id,
    )
    assert any(pt[8] < 0.0 for pt in contact), "pybullet's permanent link7-hand overlap is gone"
    assert scene.checker.is_free(Q_HOME_RAD)
    assert scene.checker.explain(Q_HOME_RAD) is None


def test_gripper_inside_a_box_collides(scene: Scene, kinematics: PandaKinematics) -> None:
    q = _ik(kinematics, [0.45, 0.25, 0.08])
    assert not scene.checker.is_free(q)
    message = scene.checker.explain(q)
    assert message is not None and "box_left" in message
    assert scene.checker.is_free(_ik(kinematics, [0.45, 0.25, 0.3]))


def test_gripper_below_the_table_top_collides(scene: Scene, kinematics: PandaKinematics) -> None:
    q = _ik(kinematics, [0.3, -0.5, -0.01])
    message = scene.checker.explain(q)
    assert message is not None and "table" in message


def test_self_collisions_are_found() -> None:
    """Every configuration where a listed pair penetrates is reported (checked on random samples)."""
    from reach_scene import build_scene

    world = build_scene()
    try:
        for name in ("box_left", "box_right", "box_far", "wall", "table"):
            p.resetBasePositionAndOrientation(
                world.bodies[name], [5.0, 5.0, -5.0], [0, 0, 0, 1], physicsClientId=world.client_id
            )
        from runtime.sim.collision import PybulletCollisionChecker

        checker = PybulletCollisionChecker(world.client_id, world.robot_id, range(7), 11, world.bodies)
        limits = JointLimits.panda(margin_rad=0.0)
        rng = np.random.default_rng(3)
        q = limits.q_min_rad + rng.random((400, 7)) * (limits.q_max_rad - limits.q_min_rad)
        free = checker.are_free(q)
        chain = [-1, 0, 1, 2, 3, 4, 5, 6, HAND]
        skipped = {(a, b) for a, b in itertools.pairwise(chain)} | {(LINK7, HAND), (8, 9), (8, 10), (9, 10)}
        every_pair = [(a, b) for a, b in itertools.combinations([*chain, 9, 10], 2) if (a, b) not in skipped]

        def touching(pairs: list[tuple[int, int]]) -> bool:
            return any(
                pt[8] < -1e-4
                for a, b in pairs
                for pt in p.getClosestPoints(
                    world.robot_id,
                    world.robot_id,
                    0.0,
                    linkIndexA=a,
                    linkIndexB=b,
                    physicsClientId=world.client_id,
                )
            )

        hits = 0
        for qi, ok in zip(q, free, strict=True):
            world.set_arm(qi)
            listed = touching(list(PANDA_SELF_PAIRS))
            assert ok == (not listed)
            # The pairs left out of the list never touch where the listed ones do not.
            assert listed or not touching(every_pair)
            hits += listed
        assert hits > 10
    finally:
        p.disconnect(world.client_id)


def test_checks_restore_the_world(scene: Scene, kinematics: PandaKinematics) -> None:
    q0 = Q_HOME_RAD + 0.05
    scene.set_arm(q0)
    scene.checker.are_free(np.stack([Q_HOME_RAD, _ik(kinematics, [0.45, 0.25, 0.08])]))
    scene.checker.is_free(Q_HOME_RAD - 0.3)
    with scene.checker.session():
        scene.checker.is_free(Q_HOME_RAD - 0.2)
        scene.checker.all_free(np.stack([Q_HOME_RAD, Q_HOME_RAD + 0.1]))
    assert np.allclose(scene.arm(), q0)
    scene.set_arm(Q_HOME_RAD)


def test_held_object_collides_and_stops_after_detach(scene: Scene, kinematics: PandaKinematics) -> None:
    cid, box = scene.client_id, scene.bodies["box_right"]
    pos0, orn0 = p.getBasePositionAndOrientation(box, physicsClientId=cid)
    q_hold = _ik(kinematics, [0.3, 0.0, 0.35])
    scene.set_arm(q_hold)
    # Hang the box 10 cm below the grasp frame, as if carried by its top.
    T_ee = kinematics.fk(q_hold)[0]
    p.resetBasePositionAndOrientation(
        box, (T_ee[:3, 3] - [0.0, 0.0, 0.1]).tolist(), [0, 0, 0, 1], physicsClientId=cid
    )
    try:
        scene.checker.attach("box_right")
        # Low enough for the box, not the gripper, to dig into the table.
        q_low = _ik(kinematics, [0.3, 0.0, 0.13])
        message = scene.checker.explain(q_low)
        assert message is not None and message.startswith("held box_right")
        assert scene.checker.is_free(q_hold)
        box_now = p.getBasePositionAndOrientation(box, physicsClientId=cid)[0]
        assert np.allclose(box_now, T_ee[:3, 3] - [0.0, 0.0, 0.1])
        scene.checker.detach()
        # Released where it hung, the box is an obstacle again for an arm moving through that spot.
        message = scene.checker.explain(q_low)
        assert message is not None and message.endswith("hits box_right")
    finally:
        scene.checker.detach()
        p.resetBasePositionAndOrientation(box, pos0, orn0, physicsClientId=cid)
        scene.set_arm(Q_HOME_RAD)


def test_unknown_objects_cannot_be_attached(scene: Scene) -> None:
    with pytest.raises(KeyError, match="unknown object"):
        scene.checker.attach("no_such_thing")


def test_sleeping_bodies_are_still_obstacles(scene: Scene, kinematics: PandaKinematics) -> None:
    cid = scene.client_id
    states = [p.getBasePositionAndOrientation(b, physicsClientId=cid) for b in scene.bodies.values()]
    for _ in range(600):
        p.stepSimulation(physicsClientId=cid)
    try:
        assert not scene.checker.is_free(_ik(kinematics, [0.45, 0.25, 0.08]))
    finally:
        for body, (pos, orn) in zip(scene.bodies.values(), states, strict=True):
            p.resetBasePositionAndOrientation(body, pos, orn, physicsClientId=cid)
        scene.set_arm(Q_HOME_RAD)
