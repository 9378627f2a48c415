"""The embedded skills over the library, beyond the benchmark's catalogue: from the states a task
leaves behind (a drawer shut, with a bowl inside; a crowded basket; objects knocked over)."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from lilo_dsl.check import check_text
from lilo_dsl.plan import PlanStep
from lilo_dsl.worlds import shipped_library, shipped_scene
from runtime.embodied import SimWorldAdapter, free_release_spot, sim_backend
from runtime.interaction.scripted import ScriptedPolicy
from runtime.interaction.trials import approach_of, check, execute, teleport_to
from runtime.interpreter import Interpreter
from runtime.interpreter.protocols import Backend
from runtime.sim import SimWorld

pytestmark = pytest.mark.sim


def resolved(text: str, scene: str) -> list[PlanStep]:
    """The plan steps of a chain of calls over a shipped scene."""
    library = shipped_library("libero")
    result = check_text(text, "<test>", scene_path=shipped_scene(scene), skills_path=library)
    assert result.plan is not None, [d.message for d in result.diagnostics]
    return list(result.plan.steps)


def run_from_approach(world: SimWorld, step: PlanStep) -> str | None:
    """Run ``step`` with the clean policy from its canonical approach pose; the failed check or None."""
    assert teleport_to(world, approach_of(world, step))
    execute(world, step, ScriptedPolicy())
    return check(world, step)


@pytest.fixture(scope="module")
def kitchen() -> Iterator[SimWorld]:
    w = SimWorld.from_manifest(shipped_scene("kitchen_org"))
    yield w
    w.close()


@pytest.fixture(scope="module")
def table() -> Iterator[SimWorld]:
    w = SimWorld.from_manifest(shipped_scene("table_org"))
    yield w
    w.close()


def test_open_pulls_a_closed_drawer_open(kitchen: SimWorld) -> None:
    (step,) = resolved("open(bottom_drawer)", "kitchen_org")
    failed = []
    for seed in range(3):
        kitchen.reset(seed)
        kitchen.set_joint_state("bottom_drawer", 0.0)
        kitchen.settle(0.5)
        assert kitchen.evaluate("closed", ["bottom_drawer"])
        failed.append(run_from_approach(kitchen, step))
    assert failed.count(None) >= 2, failed


def test_open_pulls_a_drawer_with_a_bowl_inside(table: SimWorld) -> None:
    (step,) = resolved("open(bottom_drawer)", "table_org")
    failed = []
    for seed in range(3):
        table.reset(seed)
        table.set_joint_state("bottom_drawer", 0.0)
        T_world_bowl = table.object_pose("bottom_drawer")  # the middle of the drawer's floor
        T_world_bowl[2, 3] += 0.003
        table.set_object_pose("black_bowl_1", T_world_bowl)
        table.settle(1.0)
        assert table.evaluate("in", ["black_bowl_1", "bottom_drawer"])
        assert table.evaluate("closed", ["bottom_drawer"])
        failed.append(run_from_approach(table, step))
        if failed[-1] is None:
            assert table.evaluate("in", ["black_bowl_1", "bottom_drawer"]), "the bowl came out"
    assert failed.count(None) >= 2, failed


def test_a_drawer_opens_again_after_it_was_closed(kitchen: SimWorld) -> None:
    close, open_ = resolved("close(bottom_drawer) -> open(bottom_drawer)", "kitchen_org")
    kitchen.reset(5)
    assert run_from_approach(kitchen, close) is None
    assert run_from_approach(kitchen, open_) is None


CROWDED = Path(__file__).resolve().parent / "scenes" / "crowded_basket.yaml"
SIX = ("tomato_sauce_1", "tomato_sauce_2", "alphabet_soup_1", "alphabet_soup_2", "cream_cheese_1")
SIX += ("cream_cheese_2",)


class SixInTheBasket(SimWorldAdapter):
    """The world as six earlier steps leave it: six groceries packed in the basket, from its ends (where
    the release spots put them), before the program's first step."""

    def reset(self, seed: int) -> None:
        super().reset(seed)
        basket = self.sim.entity("basket_1").model
        assert basket.inner_box_m is not None
        lo, hi = (np.asarray(v) for v in basket.inner_box_m)
        T_world_basket = self.sim.object_pose("basket_1")
        placed: list[tuple[np.ndarray, np.ndarray]] = []
        for name in SIX:
            half = np.asarray(self.sim.entity(name).model.half_footprint_m)
            spot = free_release_spot(lo, hi, half, placed)
            placed.append((spot[:2], half))
            T = T_world_basket.copy()
            T[:3, 3] = (T_world_basket @ np.array([spot[0], spot[1], lo[2] + 0.002, 1.0]))[:3]
            self.sim.set_object_pose(name, T)
        self.sim.settle(1.0)


@pytest.mark.parametrize("seventh", ["butter_1", "milk_1"])
def test_a_seventh_object_goes_into_a_basket_that_holds_six(seventh: str) -> None:
    checked = check_text(f"pick({seventh}) -> place({seventh}, basket_1)", "<test>", scene_path=CROWDED)
    assert checked.plan is not None
    backend, _timings, sim = sim_backend(CROWDED, seed=0)
    world = SixInTheBasket(sim)
    try:
        done = 0
        for seed in range(3):
            trace = Interpreter(checked.plan, Backend(world, backend.reacher, backend.executor)).run(seed)
            inside = [n for n in (*SIX, seventh) if sim.evaluate("in", [n, "basket_1"])]
            done += trace.result == "success" and len(inside) == 7
        assert done >= 2, done
    finally:
        sim.close()


def test_a_reach_into_a_wall_takes_a_turned_approach_and_says_so() -> None:
    # A bowl lying where a failed drawer place let it go, turned so that the canonical approach puts
    # the hand (21 cm across its fingers) into the cabinet over the drawer.
    from runtime.reaching.approach import approach_pose

    (step,) = resolved("pick(black_bowl_1)", "table_org")
    backend, _timings, sim = sim_backend(shipped_scene("table_org"), seed=0)
    try:
        sim.reset(0)
        T_world_drawer = sim.object_pose("bottom_drawer")
        c, s_ = np.cos(np.pi / 2.0), np.sin(np.pi / 2.0)
        T_drawer_bowl = np.array([[c, -s_, 0, 0.014], [s_, c, 0, 0.052], [0, 0, 1, 0.002], [0, 0, 0, 1.0]])
        sim.set_object_pose("black_bowl_1", T_world_drawer @ T_drawer_bowl)
        sim.settle(1.0)
        T_world_bowl = sim.object_pose("black_bowl_1")
        reacher = backend.reacher.reacher  # type: ignore[attr-defined]
        canonical = reacher.reach(sim.joint_positions(), approach_pose(T_world_bowl, step.approach_offset_m))
        assert not canonical.ok and "collide" in canonical.message, canonical.message
        outcome = backend.reacher.reach(backend.world, T_world_bowl, step)
        assert outcome.ok, outcome.message
        assert outcome.note.startswith("reach: approach turned") and "collide" in outcome.note
    finally:
        sim.close()
