"""The embedded skills over the library, beyond the benchmark's catalogue: from the states a task
leaves behind (a drawer shut, with a bowl inside; a crowded basket; objects knocked over)."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from lilo_dsl.check import check_text
from lilo_dsl.plan import PlanStep
from lilo_dsl.worlds import shipped_library, shipped_scene
from runtime.interaction.scripted import ScriptedPolicy
from runtime.interaction.trials import approach_of, check, execute, teleport_to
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
