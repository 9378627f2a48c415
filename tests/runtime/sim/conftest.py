"""Shared worlds for the simulator tests: one per scene, built once per module and reset by each test."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from runtime.sim import SimWorld

SCENES_DIR = Path(__file__).resolve().parents[3] / "tasks" / "scenes"
SCENES = sorted(p.stem for p in SCENES_DIR.glob("*.yaml"))


@pytest.fixture(scope="module")
def worlds() -> Iterator[Callable[[str], SimWorld]]:
    """``worlds(scene)``: the module's world of ``scene``, built on first use and closed at the end."""
    built: dict[str, SimWorld] = {}

    def get(scene: str) -> SimWorld:
        if scene not in built:
            built[scene] = SimWorld.from_manifest(SCENES_DIR / f"{scene}.yaml")
        return built[scene]

    yield get
    for world in built.values():
        world.close()
