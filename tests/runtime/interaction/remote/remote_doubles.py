"""Test doubles for the remote-policy tests: a deterministic SkillPolicy and observation factories.

``EchoPolicy`` writes what it observed into its actions, so a test on the far side of a wire can check
that the observation arrived intact; ``lilo serve --policy remote_doubles:EchoPolicy`` serves it.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from runtime.interaction.policy import FloatArray, Observation

CHUNK = 8
DONE_AFTER = 3
"""EchoPolicy answers the empty (done) chunk on its fourth call after a reset."""


class EchoPolicy:
    """Chunks (8, 7) whose columns echo the observation; done after three chunks per execution.

    Columns: 0-2 the end-effector position in the object frame, 3 the call number since the last
    reset (1-based), 4 the wrist image's mean over 255, 5 the gripper opening, 6 the gripper command
    (-1 open on odd calls, +1 close on even ones).
    """

    def __init__(self) -> None:
        self.resets: list[str] = []
        self.observations: list[Observation] = []
        self._calls = 0

    def reset(self, instruction: str) -> None:
        self.resets.append(instruction)
        self._calls = 0

    def act(self, observation: Observation) -> FloatArray:
        self.observations.append(observation)
        self._calls += 1
        if self._calls > DONE_AFTER:
            return np.zeros((0, 7))
        return expected_chunk(observation, self._calls)


def expected_chunk(observation: Observation, call: int) -> FloatArray:
    """What EchoPolicy answers for ``observation`` on call number ``call`` after a reset."""
    chunk = np.zeros((CHUNK, 7))
    chunk[:, :3] = observation.T_obj_ee[:3, 3]
    chunk[:, 3] = call
    chunk[:, 4] = observation.wrist_rgb.mean() / 255.0
    chunk[:, 5] = observation.gripper
    chunk[:, 6] = -1.0 if call % 2 else 1.0
    return chunk


def pose(x: float, y: float, z: float, yaw_rad: float = 0.3) -> FloatArray:
    """A (4, 4) pose rotated by ``yaw_rad`` about z and translated to (x, y, z) metres."""
    c, s = np.cos(yaw_rad), np.sin(yaw_rad)
    T = np.eye(4)
    T[:3, :3] = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
    T[:3, 3] = (x, y, z)
    return T


def observation(seed: int = 0, size: int = 96, **extras: Any) -> Observation:
    """A reproducible observation with a random wrist image and end-effector poses."""
    rng = np.random.default_rng(seed)
    x, y, z = rng.uniform(-0.2, 0.2, 3)
    wx, wy, wz = rng.uniform(0.2, 0.6, 3)
    return Observation(
        wrist_rgb=rng.integers(0, 256, (size, size, 3), dtype=np.uint8),
        T_obj_ee=pose(x, y, z, yaw_rad=float(rng.uniform(-1.0, 1.0))),
        gripper=float(rng.uniform(0.0, 0.08)),
        instruction="pick up the black bowl",
        skill="pick",
        category="black_bowl",
        extras=dict(extras),
        T_world_ee=pose(wx, wy, wz, yaw_rad=float(rng.uniform(-1.0, 1.0))),
    )
