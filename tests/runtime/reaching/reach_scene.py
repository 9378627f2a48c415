"""The reaching tests' pybullet scene: a Panda at the origin on a table, a few boxes and a wall."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pybullet as p
import pybullet_data

from runtime.reaching.kinematics import Q_HOME_RAD
from runtime.sim.collision import PybulletCollisionChecker


@dataclass
class Scene:
    """A test world: the client, robot, named bodies and a checker over them."""

    client_id: int
    robot_id: int
    bodies: dict[str, int]
    checker: PybulletCollisionChecker

    def set_arm(self, q_rad: np.ndarray) -> None:
        """Put the arm at ``q_rad`` (7,) at rest."""
        for j, q in enumerate(q_rad):
            p.resetJointState(self.robot_id, j, float(q), 0.0, physicsClientId=self.client_id)

    def arm(self) -> np.ndarray:
        """The arm's joint positions (7,)."""
        return np.array(
            [s[0] for s in p.getJointStates(self.robot_id, range(7), physicsClientId=self.client_id)]
        )


BOXES = {
    "box_left": ([0.03, 0.03, 0.05], [0.45, 0.25, 0.05]),
    "box_right": ([0.03, 0.03, 0.05], [0.45, -0.25, 0.05]),
    "box_far": ([0.04, 0.04, 0.06], [0.65, 0.0, 0.06]),
}
WALL = ([0.12, 0.01, 0.1], [0.5, 0.0, 0.1])
"""A thin wall between the two side boxes, high enough that crossing it needs a detour."""


def build_scene() -> Scene:
    """Connect a DIRECT client and build the scene with the arm at home."""
    cid = p.connect(p.DIRECT)
    p.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=cid)
    p.setGravity(0.0, 0.0, -9.81, physicsClientId=cid)
    robot = p.loadURDF("franka_panda/panda.urdf", [0.0, 0.0, 0.0], useFixedBase=True, physicsClientId=cid)

    def box(half: list[float], pos: list[float], mass: float) -> int:
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=cid)
        return int(p.createMultiBody(mass, shape, -1, pos, physicsClientId=cid))

    bodies = {"table": box([0.6, 0.8, 0.025], [0.5, 0.0, -0.025], 0.0)}
    bodies |= {name: box(half, pos, 0.2) for name, (half, pos) in BOXES.items()}
    bodies["wall"] = box(*WALL, 0.0)
    world = Scene(cid, robot, bodies, PybulletCollisionChecker(cid, robot, range(7), 11, bodies))
    world.set_arm(Q_HOME_RAD)
    return world
