"""Shared fixtures for the reaching tests: warmed kinematics and the small pybullet scene of
:mod:`reach_scene`."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pybullet as p
import pytest
import torch
from reach_scene import Scene, build_scene

from runtime.reaching import PandaKinematics


@pytest.fixture(autouse=True, scope="session")
def _one_torch_thread() -> Iterator[None]:
    """IK batches are small: a second intra-op thread only contends with pybullet and OMPL."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


@pytest.fixture(autouse=True)
def _seeded() -> None:
    torch.manual_seed(0)
    np.random.seed(0)


@pytest.fixture(scope="session")
def kinematics() -> PandaKinematics:
    """Panda kinematics with the base at the world origin."""
    return PandaKinematics(seed=0)


@pytest.fixture(scope="module")
def scene() -> Iterator[Scene]:
    """The test scene; tests must leave the arm where they found it (home)."""
    world = build_scene()
    yield world
    p.disconnect(world.client_id)
