"""Layouts: seeded placements inside their regions, reproducible, apart; bad layouts name the line."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from conftest import SCENES, SCENES_DIR

from lilo_dsl.scene import load_scene
from lilo_dsl.yamlio import ConfigError
from runtime.sim import SimWorld, parse_layout, sample_placements
from runtime.sim.layout import overlaps

pytestmark = pytest.mark.sim
Worlds = Callable[[str], SimWorld]


@pytest.mark.parametrize("scene", SCENES)
def test_placements_stay_in_their_regions_apart(scene: str) -> None:
    s = load_scene(SCENES_DIR / f"{scene}.yaml")
    layout = parse_layout(s, scene)
    for seed in range(40):
        placed = sample_placements(s, layout, seed)
        regions = {**layout.place, **{n: f.region for n, f in layout.fixtures.items()}}
        for p in placed:
            if p.name in regions:
                r = layout.regions[regions[p.name]]
                for axis, v in enumerate((p.x_m, p.y_m)):
                    centre = layout.origin_m[axis] + r.centre_m[axis]
                    assert abs(v - centre) <= r.half_m[axis] + 1e-9
                yaw_deg = np.degrees(p.yaw_rad)
                assert r.yaw_deg[0] - 1e-9 <= yaw_deg <= r.yaw_deg[1] + 1e-9
        for i, a in enumerate(placed):
            for b in placed[i + 1 :]:
                assert not overlaps(a, b), f"seed {seed}: {a.name} overlaps {b.name}"


def test_suite_one_scenes_get_distractors() -> None:
    for scene in ("stove_moka", "soup_cheese", "soup_tomato", "cheese_butter", "two_mugs", "mug_pudding"):
        s = load_scene(SCENES_DIR / f"{scene}.yaml")
        layout = parse_layout(s, scene)
        counts = {
            sum(p.name.startswith("distractor_") for p in sample_placements(s, layout, k)) for k in range(20)
        }
        assert counts == {1, 2}, scene


def test_same_seed_same_layout(worlds: Worlds) -> None:
    world = worlds("soup_tomato")
    world.reset(11)
    first = {n: world.object_pose(n) for n in world.object_names()}
    categories = {n: world.category(n) for n in world.distractor_names()}
    world.reset(12)
    moved = max(np.linalg.norm(world.object_pose(n)[:3, 3] - first[n][:3, 3]) for n in world.scene.objects)
    assert moved > 0.005
    world.reset(11)
    assert {n: world.category(n) for n in world.distractor_names()} == categories
    for name, T in first.items():
        np.testing.assert_allclose(world.object_pose(name), T, atol=1e-4)


def write_scene(tmp_path: Path, layout: str) -> Path:
    path = tmp_path / "scene.yaml"
    path.write_text(
        "scene: tiny\n"
        "objects:\n"
        "  moka_pot_1: {category: moka_pot, kinds: [graspable]}\n"
        "  stove_1: {category: stove, kinds: [switch, surface]}\n"
        "layout:\n" + layout,
        encoding="utf-8",
    )
    return path


def test_a_missing_placement_names_the_object(tmp_path: Path) -> None:
    path = write_scene(tmp_path, "  regions:\n    a: {centre_m: [0, 0]}\n  place:\n    moka_pot_1: a\n")
    with pytest.raises(ConfigError, match=r"scene.yaml:8:\d+: object `stove_1` has no region"):
        SimWorld.from_manifest(path)


def test_an_unknown_region_names_the_line(tmp_path: Path) -> None:
    path = write_scene(
        tmp_path, "  regions:\n    a: {centre_m: [0, 0]}\n  place:\n    moka_pot_1: a\n    stove_1: b\n"
    )
    with pytest.raises(ConfigError, match=r"scene.yaml:\d+:\d+: .*unknown region `b`"):
        SimWorld.from_manifest(path)


def test_no_layout_is_an_error(tmp_path: Path) -> None:
    path = tmp_path / "bare.yaml"
    path.write_text(
        "scene: bare\nobjects:\n  plate_1: {category: plate, kinds: [surface]}\n", encoding="utf-8"
    )
    with pytest.raises(ConfigError, match="no `layout:`"):
        SimWorld.from_manifest(path)


def test_resets_keep_the_same_bodies(worlds: Worlds) -> None:
    """Distractors come from spares built once: a collision checker made on the world stays valid."""
    import pybullet as p

    world = worlds("two_mugs")
    world.reset(0)
    bodies = {
        p.getBodyUniqueId(i, physicsClientId=world.client_id)
        for i in range(p.getNumBodies(physicsClientId=world.client_id))
    }
    seen_categories = set()
    for seed in range(1, 8):
        world.reset(seed)
        now = {
            p.getBodyUniqueId(i, physicsClientId=world.client_id)
            for i in range(p.getNumBodies(physicsClientId=world.client_id))
        }
        assert now == bodies
        for name in world.distractor_names():
            seen_categories.add(world.category(name))
            assert world.object_pose(name)[2, 3] > -0.01, "an active distractor stands on the table"
    assert len(seen_categories) >= 2
