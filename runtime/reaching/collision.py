"""The collision-checking interface the planner needs; the pybullet implementation lives in
``runtime.sim.collision`` (the only reaching code that touches pybullet)."""

from __future__ import annotations

from contextlib import AbstractContextManager
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from runtime.geometry import FloatArray


class CollisionChecker(Protocol):
    """Answers whether arm configurations are free of collisions with the scene and with the arm itself.

    Checks never change the world: any state a check moves is put back before it returns, or, inside
    a :meth:`session`, when the session ends (the world must not be stepped during a session).
    """

    def session(self) -> AbstractContextManager[None]:
        """A context in which many checks run without restoring the world between them (faster)."""
        ...

    def is_free(self, q_rad: FloatArray) -> bool:
        """Whether the configuration ``q_rad (7,)`` (and a held object, if attached) is collision-free."""
        ...

    def are_free(self, q_rad: FloatArray) -> NDArray[np.bool_]:
        """Per-configuration :meth:`is_free` for ``q_rad (N, 7)``, shape ``(N,)``."""
        ...

    def all_free(self, q_rad: FloatArray) -> bool:
        """Whether every configuration of ``q_rad (N, 7)`` is free; stops at the first collision."""
        ...

    def explain(self, q_rad: FloatArray) -> str | None:
        """A short description of the first collision at ``q_rad (7,)``, or ``None`` when it is free."""
        ...

    def self_contact(self, q_rad: FloatArray) -> str | None:
        """A short description of the arm's first contact with itself at ``q_rad (7,)``, or ``None``."""
        ...

    def attach(self, name: str) -> None:
        """Treat object ``name`` as rigidly held by the gripper from its current relative pose."""
        ...

    def detach(self) -> None:
        """Stop treating any object as held; it becomes an obstacle again."""
        ...


class IkSeeder(Protocol):
    """Produces extra IK seeds (the IK solver of record still decides), e.g. from a simulator's own IK."""

    def __call__(self, q_start_rad: FloatArray, T_world_targets: FloatArray) -> FloatArray:
        """Seeds ``(S, 7)`` for reaching targets ``(G, 4, 4)`` from ``q_start_rad (7,)``."""
        ...
