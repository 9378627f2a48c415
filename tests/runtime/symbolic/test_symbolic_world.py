"""The symbolic world: skills apply the library's hand rule and assert their success facts, so checks
and goals evaluate without physics."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lilo_dsl.check import CheckResult, check_text
from lilo_dsl.plan import PlanStep
from runtime.interpreter import Outcome
from runtime.symbolic import ManualClock, SymbolicExecutor, SymbolicWorld, symbolic_backend
from runtime.symbolic.world import LIFT_M

SCENE = Path(__file__).parents[1] / "interpreter" / "scenes" / "kitchen.yaml"


def checked(text: str) -> CheckResult:
    result = check_text(text, scene_path=SCENE)
    assert result.plan is not None and result.library is not None
    return result


def setup(text: str) -> tuple[SymbolicWorld, SymbolicExecutor, tuple[PlanStep, ...]]:
    result = checked(text)
    assert result.plan is not None and result.library is not None
    backend = symbolic_backend(result.plan, result.scene, result.library)
    assert isinstance(backend.world, SymbolicWorld) and isinstance(backend.executor, SymbolicExecutor)
    return backend.world, backend.executor, result.plan.steps


def test_the_scene_sets_objects_and_initial_facts() -> None:
    world, _, _ = setup("turn_on(stove_1)")
    assert set(world.objects) >= {"alphabet_soup_1", "bottom_drawer", "stove_1"}
    assert world.evaluate("open", ["bottom_drawer"]) and not world.evaluate("closed", ["bottom_drawer"])
    assert world.evaluate("turned_off", ["stove_1"]) and not world.evaluate("turned_on", ["stove_1"])


def test_pick_holds_and_lifts_place_empties_and_asserts_the_relation() -> None:
    world, ex, (pick, place, pick_again, place_plate) = setup(
        "pick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1)"
        " -> pick(alphabet_soup_1) -> place(alphabet_soup_1, plate_1)"
    )
    world.mark("alphabet_soup_1")
    assert ex.run(world, pick).ok
    assert world.holding() == "alphabet_soup_1" and abs(world.rise_m("alphabet_soup_1") - LIFT_M) < 1e-12
    assert world.evaluate("lifted", ["alphabet_soup_1"]) and not world.evaluate(
        "settled", ["alphabet_soup_1"]
    )
    assert ex.run(world, place).ok
    assert world.holding() is None and world.evaluate("in", ["alphabet_soup_1", "basket_1"])
    assert world.evaluate("settled", ["alphabet_soup_1"])
    assert ex.run(world, pick_again).ok and not world.evaluate("in", ["alphabet_soup_1", "basket_1"])
    assert ex.run(world, place_plate).ok
    assert world.evaluate("on", ["alphabet_soup_1", "plate_1"])
    assert not world.evaluate("in", ["alphabet_soup_1", "basket_1"])
    pose = world.perceive("alphabet_soup_1")
    target = world.perceive("plate_1")
    assert isinstance(pose, np.ndarray) and isinstance(target, np.ndarray)
    assert np.allclose(pose[:2, 3], target[:2, 3])


def test_articulated_and_switch_skills_set_their_facts() -> None:
    world, ex, (close, open_, turn_on, turn_off) = setup(
        "close(bottom_drawer) -> open(bottom_drawer) -> turn_on(stove_1) -> turn_off(stove_1)"
    )
    assert ex.run(world, close).ok and world.evaluate("closed", ["bottom_drawer"])
    assert ex.run(world, open_).ok and world.evaluate("open", ["bottom_drawer"])
    assert ex.run(world, turn_on).ok and world.evaluate("turned_on", ["stove_1"])
    assert ex.run(world, turn_off).ok and world.evaluate("turned_off", ["stove_1"])


def test_a_skill_whose_hand_rule_does_not_hold_fails() -> None:
    world, ex, (pick, place) = setup("pick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1)")
    out = ex.run(world, place)
    assert (out.ok, out.failure and out.failure.value, out.phase) == (False, "skill_failed", "interact")
    assert out.message == "`place` needs `alphabet_soup_1` in the hand, it is empty"
    assert ex.run(world, pick).ok
    again = ex.run(world, pick)
    assert not again.ok and again.message == "`pick` needs an empty hand, the hand holds `alphabet_soup_1`"


def test_release_drops_the_object_where_it_is() -> None:
    world, ex, (pick, _) = setup("pick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1)")
    ex.run(world, pick)
    world.release()
    assert world.holding() is None and not world.evaluate("lifted", ["alphabet_soup_1"])
    assert not world.evaluate("in", ["alphabet_soup_1", "basket_1"])


def test_unknown_objects_are_not_perceived() -> None:
    world = SymbolicWorld(["a"])
    out = world.perceive("b")
    assert isinstance(out, Outcome) and out.failure is not None and out.failure.value == "not_perceived"
    pose = world.perceive("a")
    assert isinstance(pose, np.ndarray) and pose.shape == (4, 4)


def test_reset_restores_the_initial_state() -> None:
    world, ex, (close,) = setup("close(bottom_drawer)")
    ex.run(world, close)
    world.reset(3)
    assert world.evaluate("open", ["bottom_drawer"])


def test_simulated_time_and_timeouts() -> None:
    result = checked("turn_on(stove_1) [timeout=2s] -> turn_off(stove_1) [timeout=0.5s]")
    assert result.plan is not None and result.library is not None and result.scene is not None
    clock = ManualClock()
    ex = SymbolicExecutor(result.library, clock, seconds_per_step=1.0)
    world = SymbolicWorld(result.scene.objects)
    assert ex.run(world, result.plan.step(1)).ok and clock() == 1.0
    out = ex.run(world, result.plan.step(2))
    assert out.failure is not None and out.failure.value == "timed_out" and clock() == 1.5


def test_without_a_scene_the_program_names_the_objects() -> None:
    result = check_text("pick(a) -> stack(a, b)")
    assert result.plan is not None and result.library is not None
    backend = symbolic_backend(result.plan, None, result.library)
    world, ex = backend.world, backend.executor
    assert isinstance(world, SymbolicWorld) and world.objects == ("a", "b")
    for step in result.plan.steps:
        assert ex.run(world, step).ok
    assert world.evaluate("on", ["a", "b"])
