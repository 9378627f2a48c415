"""Scenes from users in the simulator: the catalogue the checker judges layouts by is the simulator's own,
a layout that one seed cannot place is a located error of `lilo run` (exit 1, no traceback), and the
documented example scene runs."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from lilo_dsl import catalogue
from lilo_dsl.layout import PROBE_SEEDS, PlacementError, sample_placements
from lilo_dsl.scene import load_scene
from runtime.sim.models import MODELS

ROOT = Path(__file__).resolve().parents[3]
LILO = [sys.executable, "-m", "lilo_dsl.cli"]
EXAMPLE = ROOT / "docs" / "scenes" / "example" / "breakfast.lilo"

pytestmark = pytest.mark.sim


def test_the_catalogue_is_the_simulators_models() -> None:
    assert set(catalogue.MODELS) == set(MODELS)
    for name, info in catalogue.MODELS.items():
        model = MODELS[name]
        assert info.half_footprint_m == pytest.approx(model.half_footprint_m, abs=1e-9), name
        assert info.round_footprint == model.round_footprint, name
        assert info.fixed == (model.mass_kg == 0.0), name
        assert info.joint_name == (model.joint_name if model.joint_name == "drawer" else None), name
        if "container" in info.kinds:
            assert model.inner_box_m is not None, name
        if "switch" in info.kinds:
            assert model.joint is not None and model.joint.kind == "revolute", name
        if "graspable" in info.kinds:
            assert model.mass_kg > 0.0, name
    cabinet = MODELS["cabinet"]
    assert cabinet.joint is not None and cabinet.joint.kind == "prismatic"


TIGHT = """\
scene: tight
objects:
  alphabet_soup_1: {category: alphabet_soup, kinds: [graspable]}
  basket_1: {category: basket, kinds: [container]}
  tomato_sauce_1: {category: tomato_sauce, kinds: [graspable]}
layout:
  regions:
    row: {centre_m: [0.05, -0.10], half_m: [0.08, 0.005]}
    basket: {centre_m: [0.0, 0.26], half_m: [0.01, 0.01]}
  place:
    alphabet_soup_1: row
    basket_1: basket
    tomato_sauce_1: row
"""


def test_a_seed_whose_layout_cannot_be_placed_is_a_located_error(tmp_path: Path) -> None:
    scene_path = tmp_path / "tight.yaml"
    scene_path.write_text(TIGHT, encoding="utf-8")
    program = tmp_path / "p.lilo"
    program.write_text("pick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1)\n", encoding="utf-8")
    scene = load_scene(scene_path)  # seeds 0..PROBE_SEEDS-1 place: it checks clean
    assert scene.layout is not None
    bad = None
    for seed in range(PROBE_SEEDS, 2000):
        try:
            sample_placements(scene.scene, scene.objects, scene.layout, seed)
        except PlacementError:
            bad = seed
            break
    assert bad is not None, "the row holds both cans for every seed: make it tighter"
    done = subprocess.run(
        [*LILO, "run", str(program), "--scene", str(scene_path), "--seed", str(bad), "--json"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 1, done.stderr
    assert "Traceback" not in done.stderr
    (diag,) = json.loads(done.stdout)["diagnostics"]
    line = next(i for i, text in enumerate(TIGHT.splitlines(), 1) if "tomato_sauce_1: row" in text)
    assert (diag["code"], diag["file"], diag["line"]) == ("E002", str(scene_path), line)
    assert f"seed {bad}" in diag["message"]


def test_the_example_scene_runs_in_the_simulator() -> None:
    wins = 0
    for seed in (0, 1):
        done = subprocess.run(
            [*LILO, "run", str(EXAMPLE), "--seed", str(seed), "--json"],
            capture_output=True,
            text=True,
            timeout=300,
        )
        assert done.returncode in (0, 3), done.stderr
        run = json.loads(done.stdout)
        assert run["steps"] == 7
        wins += run["result"] == "success" and run["goal"] is True
    assert wins >= 1
