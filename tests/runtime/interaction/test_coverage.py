"""The coverage benchmark's enumeration (from the library and the checker) and a tiny matrix in the world."""

from __future__ import annotations

import importlib.util
import sys
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING

import numpy as np
import pytest

from lilo_dsl.check import check_text
from lilo_dsl.plan import PlanStep
from lilo_dsl.skills import load_library
from lilo_dsl.worlds import shipped_library
from runtime.interaction.coverage import (
    RELATION_KINDS,
    Cell,
    category_kinds,
    enumerate_cells,
    resolve,
    sample_cells,
)

if TYPE_CHECKING:
    from runtime.interaction.policy import SkillPolicy
    from runtime.sim import SimWorld

ROOT = Path(__file__).resolve().parents[3]


def test_the_enumeration_covers_every_skill_and_every_category_of_its_kinds() -> None:
    kinds = category_kinds()
    cells = enumerate_cells(kinds=kinds)
    library = load_library(shipped_library("libero"))
    assert {c.skill for c in cells} == set(library.skills)
    graspable = {c for c, k in kinds.items() if "graspable" in k}
    assert {c.category for c in cells if c.skill == "pick"} == graspable
    assert {"milk", "ketchup", "orange_juice", "butter"} <= graspable
    assert {c.category for c in cells if c.skill in ("open", "close")} == {"drawer"}
    places = [c for c in cells if c.skill == "place"]
    assert {c.relation for c in places} == {"in", "on", "right_of", "left_of"}
    for c in places:
        need = RELATION_KINDS.get(c.relation or "")
        assert need is None or need in kinds[c.target or ""], c
    assert Cell("place", "milk", "basket", "in") in cells
    assert Cell("place", "milk", "plate", "in") not in cells


def test_every_enumerated_cell_checks_clean_but_a_side_with_no_table(tmp_path: Path) -> None:
    kinds = category_kinds()
    cells = enumerate_cells(kinds=kinds)
    refused = {c: r for c in cells if isinstance(r := resolve(c, kinds, tmp_path), str)}
    # The generated scenes put the cabinet where the shipped ones do, by the table's right edge.
    assert set(refused) == {c for c in cells if c.target == "drawer" and c.relation == "right_of"}
    assert refused and all("`right_of` cannot hold for `bottom_drawer`" in r for r in refused.values())


def test_a_sample_meets_every_category_of_every_skill_at_least_once() -> None:
    cells = enumerate_cells()
    sample = sample_cells(cells, 10, seed=3)
    assert len(sample) < len(cells)
    assert {(c.skill, c.category) for c in sample} == {(c.skill, c.category) for c in cells}
    for key in (lambda c: (c.skill, c.target), lambda c: (c.skill, c.relation)):
        assert {key(c) for c in cells} == {key(c) for c in sample}
    assert sample == sample_cells(cells, 10, seed=3)


def _bench() -> ModuleType:
    spec = importlib.util.spec_from_file_location("bench_coverage", ROOT / "benchmarks" / "bench_coverage.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["bench_coverage"] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def test_the_unlisted_cells_of_a_profile_and_a_sample_of_each_skill() -> None:
    """``--unlisted``: the cells whose instruction the profile has no level for; ``--per-skill``: a
    fixed-seed draw of K of each skill's; ``--starts``: a subset of starts with the seeds it has in all."""
    from runtime.interaction.embedded import PROFILE_DIR, read_profile

    bench = _bench()
    cells = enumerate_cells()
    unlisted = bench.unlisted_cells(cells, "noisy-80")
    listed = {s.instruction for s in read_profile(PROFILE_DIR / "noisy-80.yaml").skills.values()}
    assert "pick up the alphabet soup" in listed and Cell("pick", "alphabet_soup") not in unlisted
    assert Cell("pick", "ketchup") in unlisted and Cell("place", "ketchup", "basket", "in") in unlisted
    assert len(unlisted) < len(cells)
    sample = bench.per_skill_sample(unlisted, 3, 7)
    by_skill = {k: [c for c in sample if c.skill == k] for k in {c.skill for c in unlisted}}
    assert all(len(v) == min(3, sum(c.skill == k for c in unlisted)) for k, v in by_skill.items())
    assert sample == bench.per_skill_sample(unlisted, 3, 7) != bench.per_skill_sample(unlisted, 3, 8)
    every = bench.units_for(sample[:1], 2, 7, "embedded")
    canonical = bench.units_for(sample[:1], 2, 7, "embedded:1", ("after_failure",), ("embedded:2", 5))
    assert [u.start for u in canonical] == ["after_failure"]
    assert canonical[0].seed == every[-1].seed and canonical[0].setup_policy == "embedded:2"
    assert canonical[0].setup_tries == 5


def test_a_cell_the_checker_refuses_runs_no_trial_and_stays_out_of_the_mean() -> None:
    bench = _bench()
    (unit,) = bench.units_for([Cell("place", "red_mug", "drawer", "right_of")], 2, 7, "embedded")[:1]
    tally = bench.run_unit(unit)
    assert tally.refused is not None and "right edge" in tally.refused and not tally.failures
    table, _, _ = bench.matrix([tally])
    assert "Refused by the checker" in table and "`place red_mug → drawer (right_of)`" in table
    assert "| place | red_mug |" not in table
    assert bench.per_skill([tally]) == "pooled per skill: "


@pytest.mark.sim
def test_a_tiny_matrix_runs_one_trial_of_two_cells() -> None:
    bench = _bench()
    cells = [Cell("pick", "butter"), Cell("place", "alphabet_soup", "basket", "in")]
    units = [u for u in bench.units_for(cells, 1, 7, "embedded") if u.start != "perturbed"]
    tallies = bench.run_all(units, 1)
    table, mean, at_target = bench.matrix(tallies)
    assert table.count("\n| pick | butter |") == 1 and "| place | alphabet_soup | basket (in) |" in table
    assert sum(t.unit.trials for t in tallies) == 4
    assert 0.0 <= at_target <= 1.0 and 0.0 <= mean <= 1.0
    pooled = bench.per_skill(tallies)
    assert pooled.startswith("pooled per skill: pick ") and ", place " in pooled and "/2 (" in pooled
    assert all(not any(k.startswith(("error", "does not check")) for k in t.failures) for t in tallies)


def _one_step(call: str, scene: Path) -> PlanStep:
    """The plan step of a one-call program checked against ``scene`` and the shipped library."""
    checked = check_text(call, "<test>", scene_path=scene, skills_path=shipped_library("libero"))
    assert checked.plan is not None, checked.diagnostics
    (step,) = checked.plan.steps
    return step


def _run_from_approach(world: SimWorld, step: PlanStep, policy: SkillPolicy) -> str | None:
    """``step`` run by ``policy`` from its approach pose, the arm teleported there (the pose must be
    reachable): what its success check says failed, None where it succeeded."""
    from runtime.interaction.trials import approach_of, check, execute, teleport_to

    assert teleport_to(world, approach_of(world, step))
    execute(world, step, policy)
    return check(world, step)


def _wins(
    cell: Cell,
    directory: Path,
    seeds: range,
    start: str = "canonical",
    stage: Callable[[SimWorld, str], None] | None = None,
) -> tuple[int, list[str | None]]:
    """Successes of a cell's trials over ``seeds`` from one kind of start, and what failed in each;
    ``stage(world, obj)`` replaces the start's changes to the layout (an ``after_failure`` state of
    the test's own)."""
    from runtime.interaction.coverage import after_failure
    from runtime.interaction.embedded import embedded_policy
    from runtime.interaction.trials import Perturbation, run_trial
    from runtime.sim import SimWorld

    resolved = resolve(cell, category_kinds(), directory)
    assert not isinstance(resolved, str), resolved
    path, case = resolved
    names = list(case.step.objects)
    prepare = after_failure(cell, names[0], names[1] if len(names) > 1 else None)
    if stage is not None:
        staged = stage

        def prepare(world: SimWorld) -> None:
            staged(world, names[0])
            world.settle(1.0)

    with SimWorld.from_manifest(path) as world:
        outcomes = [
            run_trial(
                world,
                case,
                embedded_policy("embedded", seed=s),
                seed=s,
                perturbation=Perturbation() if start == "perturbed" else None,
                prepare=prepare if start == "after_failure" or stage is not None else None,
            )
            for s in seeds
        ]
    return sum(o.success for o in outcomes), [o.failed for o in outcomes]


@pytest.mark.sim
def test_a_place_left_of_the_drawer_holds_in_most_trials(tmp_path: Path) -> None:
    wins, failed = _wins(Cell("place", "red_mug", "drawer", "left_of"), tmp_path, range(500, 505))
    assert wins >= 4, failed


@pytest.mark.sim
@pytest.mark.parametrize(("relation", "start"), [("left_of", "after_failure"), ("right_of", "perturbed")])
def test_a_bowl_put_beside_a_bowl_is_let_go_there(relation: str, start: str, tmp_path: Path) -> None:
    # Held by its rim and turned a quarter turn at the release, the bowl hung on the inner finger once
    # let go and rose with the retreat (8 of 30 trials beside a bowl); the approach arrives turned.
    cell = Cell("place", "black_bowl", "black_bowl", relation)
    wins, failed = _wins(cell, tmp_path, range(15330, 15336), start)
    assert wins >= 5, failed


@pytest.mark.sim
def test_a_tall_carton_stacked_on_a_bowl_stays_on_it(tmp_path: Path) -> None:
    # Before the carton grasp cleared its cap, the palm pushed it over in the hand and 1 in 10 stayed on.
    wins, failed = _wins(Cell("stack", "milk", "black_bowl"), tmp_path, range(510, 515), "perturbed")
    assert wins >= 4, failed


@pytest.mark.sim
@pytest.mark.parametrize("category", ["alphabet_soup", "milk", "red_mug"])
def test_an_object_lying_against_the_baskets_outer_wall_is_picked(category: str, tmp_path: Path) -> None:
    # The fingers, closing across its body, have no room on the wall's side: the pick rolls or tips it
    # away with the closed fingers first (0 of 5 for either can or carton before; a mug lying was not
    # picked at all).
    wins, failed = _wins(Cell("pick", category), tmp_path, range(520, 525), "after_failure")
    assert wins >= 4, failed


@pytest.mark.sim
def test_a_mug_rolled_off_the_baskets_wall_is_held_level_and_stacked_on_the_stove(tmp_path: Path) -> None:
    # The pick planned its grasp from the mug still rocking after the nudge: a finger came down on it,
    # it hung 30-43 degrees tilted in the hand, and let go so on the stove it rolled off (4 of 6 here,
    # 8 of 12 over 12 seeds; 12 of 12 waiting for it to rest).
    wins, failed = _wins(Cell("stack", "white_mug", "stove"), tmp_path, range(16637, 16643), "after_failure")
    assert wins >= 5, failed


def _picked_lying_against_wall_beside(obj: str, beside: str, seeds: range) -> tuple[int, list[str | None]]:
    """Over ``seeds`` in ``table_org``: ``obj`` put lying against the basket's outer wall (as an
    ``after_failure`` start) with ``beside`` standing 1 mm off one end of it, along its axis (nearer than
    the wall, but off the line its fingers close along), then picked."""
    from lilo_dsl.worlds import shipped_scene
    from runtime.geometry import yaw_matrix
    from runtime.interaction.coverage import against_wall
    from runtime.interaction.grasps import is_box
    from runtime.interaction.scripted import ScriptedPolicy
    from runtime.interaction.trials import crowded_neighbours
    from runtime.sim import SimWorld
    from runtime.sim.models import model

    path = shipped_scene("table_org")
    step = _one_step(f"pick({obj})", path)
    wins, failed = 0, []
    with SimWorld.from_manifest(path) as world:
        for seed in seeds:
            world.reset(seed)
            against_wall(world, obj, "basket_1", lying=True)
            if is_box(
                world.category(obj)
            ):  # on its long side: its height, the side grasped across, square to the wall
                T_obj = world.object_pose(obj)
                hx, hy = model(world.category(obj)).half_footprint_m
                R = (
                    np.array([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]])
                    if hx >= hy
                    else np.array([[0, 1.0, 0], [0, 0, -1.0], [-1.0, 0, 0]])
                )
                T_obj[:3, :3] = R
                world.set_object_pose(obj, T_obj)
                lo, hi = world.object_aabb(obj)
                lo_c, hi_c = world.object_aabb("basket_1")
                T_obj[1, 3] += hi_c[1] + 0.003 - lo[1] if T_obj[1, 3] > hi_c[1] else lo_c[1] - 0.003 - hi[1]
                T_obj[2, 3] += 0.002 - lo[2]
                world.set_object_pose(obj, T_obj)
            lo, hi = world.object_aabb(obj)
            T = yaw_matrix(0.0, float((lo[1] + hi[1]) / 2.0), 0.0, 0.0)
            world.set_object_pose(beside, T)
            o_lo, _ = world.object_aabb(beside)
            T[0, 3] += hi[0] + 0.001 - o_lo[0]
            T[2, 3] += 0.002 - o_lo[2]
            world.set_object_pose(beside, T)
            world.settle(1.0)
            assert len(crowded_neighbours(world, obj)) >= 2  # the staged state: both are that near
            world.mark(obj)
            why = _run_from_approach(world, step, ScriptedPolicy())
            wins += why is None
            failed.append(why)
    return wins, failed


@pytest.mark.sim
def test_a_box_lying_against_the_wall_with_a_nearer_neighbour_off_its_fingers_line_is_picked() -> None:
    # The nudge goes away from the wall, the nearest neighbour on a finger's side (before, only the
    # nearest of all, off the fingers' line, was told, and no nudge was planned: 3 of 4 picked then too,
    # the basket's wall being low; the cabinet's side, as tall as the hand's reach, left none).
    # Picked in 10 of these 16 layouts at 4147255 and 9 of 16 with the cans' rolling friction: over
    # 4 layouts (3 needed) any change to the physics flipped it by chance (3, then 1 of 530-533).
    # 7 of 16 since b245e2d (after the nudge the pick plans again only once the box is at rest; it was
    # for mugs, which rock on their handle): a cost, not explained yet (docs/results.md, eighth report).
    wins, failed = _picked_lying_against_wall_beside("cream_cheese_1", "cream_cheese_2", range(530, 546))
    assert wins >= 6, failed


def _lying_inside_along(wall: str) -> Callable[[SimWorld, str], None]:
    """Stage an object lying on the floor of the basket with its axis along one inner wall (``near``:
    the basket's -x, ``left``: its -y), 3 mm from it: where a release that tipped over leaves it."""

    def stage(world: SimWorld, obj: str) -> None:
        basket = next(n for n in world.object_names() if world.category(n) == "basket")
        T_c = world.object_pose(basket)
        inner = world.entity(basket).model.inner_box_m
        assert inner is not None
        normal = np.array([-1.0, 0.0]) if wall == "near" else np.array([0.0, -1.0])
        yaw = float(np.arctan2(normal[1], normal[0])) + np.pi / 2.0  # its axis along the wall
        lying = np.array([[0.0, 0, 1, 0], [0, 1, 0, 0], [-1, 0, 0, 0], [0, 0, 0, 1]])  # z along x
        T = T_c @ np.array(
            [[np.cos(yaw), -np.sin(yaw), 0, 0], [np.sin(yaw), np.cos(yaw), 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
        )
        T = T @ lying
        world.set_object_pose(obj, T)
        lo, hi = world.object_aabb(obj)
        across = abs((np.asarray(hi) - np.asarray(lo))[:2] @ np.abs(T_c[:2, :2] @ normal)) / 2.0
        reach = -inner[0][0] if wall == "near" else -inner[0][1]
        target = T_c[:2, 3] + T_c[:2, :2] @ (normal * (reach - across - 0.003))
        T[:2, 3] += target - (np.asarray(lo[:2]) + np.asarray(hi[:2])) / 2.0
        T[2, 3] += T_c[2, 3] + inner[0][2] + 0.002 - lo[2]
        world.set_object_pose(obj, T)

    return stage


@pytest.mark.sim
@pytest.mark.parametrize(
    ("category", "wall"), [("ketchup", "near"), ("ketchup", "left"), ("tomato_sauce", "left")]
)
def test_a_bottle_lying_in_the_basket_along_its_wall_is_picked_again(
    category: str, wall: str, tmp_path: Path
) -> None:
    # A bottle that tipped over as it was let go lay along the basket's inner wall: a finger came down
    # on the wall and closed on it with the bottle, and the pick lifted the basket (0 of 2 each before);
    # the closed fingers now roll or tip it away from the wall first.
    wins, failed = _wins(Cell("pick", category), tmp_path, range(6100, 6104), stage=_lying_inside_along(wall))
    assert wins >= 3, failed


@pytest.mark.sim
def test_closing_the_drawer_leaves_it_closed(tmp_path: Path) -> None:
    # Backing off with the fingers opened against its front drew it 1-2 cm open again (2 of 10 before).
    wins, failed = _wins(Cell("close", "drawer"), tmp_path, range(530, 538))
    assert wins >= 7, failed


@pytest.mark.sim
def test_the_moka_pot_is_picked_again_from_the_stove_it_was_put_on(tmp_path: Path) -> None:
    from runtime.interaction.embedded import embedded_policy
    from runtime.interaction.trials import run_trial
    from runtime.sim import SimWorld

    resolved = resolve(Cell("place", "moka_pot", "stove", "on"), category_kinds(), tmp_path)
    assert not isinstance(resolved, str), resolved
    path, case = resolved
    pick = _one_step("pick(moka_pot_1)", path)
    wins, failed = 0, []
    with SimWorld.from_manifest(path) as world:
        for seed in range(540, 545):
            placed = run_trial(world, case, embedded_policy("embedded", seed=seed), seed=seed)
            if not placed.success:
                failed.append(f"place: {placed.failed}")
                continue
            world.mark("moka_pot_1")
            why = _run_from_approach(world, pick, embedded_policy("embedded", seed=seed))
            wins += why is None
            failed.append(why)
    assert wins >= 4, failed


@pytest.mark.sim
def test_a_can_picked_lying_from_against_the_wall_is_put_on_a_plate(tmp_path: Path) -> None:
    # It lies on the plate as it was held; `on` asks for the middle of its body (0 of 5 before both the
    # nudge and that).
    wins, failed = _wins(
        Cell("place", "tomato_sauce", "plate", "on"), tmp_path, range(550, 555), "after_failure"
    )
    assert wins >= 4, failed


@pytest.mark.sim
@pytest.mark.parametrize(("category", "relation"), [("ketchup", "right_of"), ("milk", "left_of")])
def test_a_carton_picked_lying_is_put_beside_the_basket(category: str, relation: str, tmp_path: Path) -> None:
    # Held lying, the release beside a target keeps the quarter turn nearest the arrival: turned to
    # close square to the side, the carton's length pointed at the basket and it was let go over the
    # wall (0 of 5 for each carton beside the basket).
    wins, failed = _wins(
        Cell("place", category, "basket", relation), tmp_path, range(9100, 9104), "after_failure"
    )
    assert wins >= 3, failed


@pytest.mark.sim
def test_turning_on_the_stove_never_touches_the_pot_on_it() -> None:
    # From the approach pose over the stove's middle, a slanting line down to the knob swept the
    # fingers through a pot standing there (it touched the pot on every seed; now and then it tipped
    # the pot over and off the stove, and T2 failed its goal). The hand now goes over the knob first.
    from lilo_dsl.worlds import shipped_scene
    from runtime.interaction.scripted import ScriptedPolicy
    from runtime.interaction.trials import approach_of, check, execute, teleport_to
    from runtime.sim import SimWorld

    scene = shipped_scene("stove_moka")
    step = _one_step("turn_on(stove_1)", scene)
    touched: list[float] = []
    with SimWorld.from_manifest(scene) as world:
        for seed in range(560, 563):
            world.reset(seed)
            T_pot = world.object_pose("stove_1").copy()
            T_pot[:3, 3] = (T_pot @ np.array([0.0, 0.0, 0.04, 1.0]))[:3]  # where a place lets it go
            world.set_object_pose("moka_pot_1", T_pot)
            world.settle(1.5)
            assert world.evaluate("on", ["moka_pot_1", "stove_1"])
            assert teleport_to(world, approach_of(world, step))
            assert not world.touching("moka_pot_1", world.robot_id)

            def watch(w: object) -> None:
                if world.touching("moka_pot_1", world.robot_id):
                    touched.append(world.simulated_time_s)

            world.step_listeners.append(watch)
            try:
                execute(world, step, ScriptedPolicy())
            finally:
                world.step_listeners.remove(watch)
            assert check(world, step) is None
            assert world.evaluate("on", ["moka_pot_1", "stove_1"])
    assert not touched, f"the hand touched the pot at {len(touched)} physics steps"


@pytest.mark.sim
def test_turning_the_stove_on_and_off_keeps_off_the_pot_standing_beside_it() -> None:
    # cooking_prep lays a moka pot out 14 cm from the knob; twisted to 1.35 rad the hand's length,
    # across the bar, came within 0.5 mm of it on 6 of 12 layouts. Turned to 1.0 rad it keeps 3 mm
    # or more (a layout or two may still come within the 4 mm `touching` counts).
    from lilo_dsl.worlds import shipped_scene
    from runtime.interaction.embedded import embedded_policy
    from runtime.sim import SimWorld

    scene = shipped_scene("cooking_prep")
    steps = [_one_step(call, scene) for call in ("turn_on(stove_1)", "turn_off(stove_1)")]
    touched: set[int] = set()
    failed: list[str] = []
    seeds = range(580, 586)
    with SimWorld.from_manifest(scene) as world:
        for seed in seeds:
            world.reset(seed)
            T_pot = world.object_pose("moka_pot_1")

            def watch(w: object, seed: int = seed) -> None:
                if world.touching("moka_pot_1", world.robot_id):
                    touched.add(seed)

            world.step_listeners.append(watch)
            try:
                for step in steps:
                    why = _run_from_approach(world, step, embedded_policy("embedded", seed=seed))
                    if why is not None:
                        failed.append(f"seed {seed}: `{step.text}` failed {why}")
            finally:
                world.step_listeners.remove(watch)
            moved = float(np.linalg.norm(world.object_pose("moka_pot_1")[:3, 3] - T_pot[:3, 3]))
            if moved > 0.005:
                failed.append(f"seed {seed}: the pot moved {moved:.3f} m")
    assert not failed, failed
    assert len(touched) <= 1, f"the hand touched the pot in layouts {sorted(touched)}"


@pytest.mark.sim
@pytest.mark.parametrize("knob_rad", [0.7, 0.9])
def test_turning_off_a_knob_left_short_of_full_grips_it_where_it_stands(knob_rad: float) -> None:
    # A turn_on that stopped short (the wrist at its joint limit) left the knob at 0.73 rad; turn_off,
    # planned for the full on angle, came down across the bar with the hand's length over the moka pot
    # standing beside the stove (cooking_prep's layout) and knocked it over (here it touched the pot on
    # 2 of these 4 seeds at either angle). It grips the bar where it stands now, 1.8 cm or more clear
    # of the pot.
    from lilo_dsl.worlds import shipped_scene
    from runtime.interaction.embedded import embedded_policy
    from runtime.interaction.trials import approach_of, check, execute, teleport_to
    from runtime.sim import SimWorld

    scene = shipped_scene("cooking_prep")
    step = _one_step("turn_off(stove_1)", scene)
    failed: list[str] = []
    touched: list[float] = []

    with SimWorld.from_manifest(scene) as world:

        def watch(w: object) -> None:
            if world.touching("moka_pot_1", world.robot_id):
                touched.append(world.simulated_time_s)

        for seed in range(570, 574):
            world.reset(seed)
            world.set_joint_state("stove_1", knob_rad)
            assert world.evaluate("turned_on", ["stove_1"])
            assert teleport_to(world, approach_of(world, step))
            touched.clear()
            world.step_listeners.append(watch)
            try:
                execute(world, step, embedded_policy("embedded", seed=seed))
            finally:
                world.step_listeners.remove(watch)
            why = check(world, step)
            if why is not None or touched:
                failed.append(f"seed {seed}: {why}, the hand touched the pot at {len(touched)} physics steps")
    assert not failed, failed


@pytest.mark.sim
@pytest.mark.parametrize("side", [1.0, -1.0])
def test_an_upright_can_against_the_baskets_outer_wall_is_picked(side: float) -> None:
    # A finger went down between the can and the wall and pushed the can over (a place left of the
    # basket lets it go 1 cm from the wall); the fingers now close along the wall.
    from lilo_dsl.worlds import shipped_scene
    from runtime.geometry import yaw_matrix
    from runtime.interaction.scripted import ScriptedPolicy
    from runtime.sim import SimWorld

    scene = shipped_scene("soup_cheese")
    step = _one_step("pick(alphabet_soup_1)", scene)
    wins, failed = 0, []
    with SimWorld.from_manifest(scene) as world:
        for seed in range(570, 574):
            world.reset(seed)
            lo, hi = world.object_aabb("basket_1")
            r = max(world.entity("alphabet_soup_1").model.half_footprint_m)
            y = (hi[1] + r + 0.01) if side > 0 else (lo[1] - r - 0.01)
            x = (lo[0] + hi[0]) / 2.0
            world.set_object_pose("alphabet_soup_1", yaw_matrix(x, y, 0.002, 0.0))
            for other in world.object_names():  # nothing else in the way of the hand
                if other not in ("alphabet_soup_1", "basket_1"):
                    o_lo, o_hi = world.object_aabb(other)
                    if np.hypot((o_lo[0] + o_hi[0]) / 2 - x, (o_lo[1] + o_hi[1]) / 2 - y) < 0.15:
                        world.set_object_pose(other, yaw_matrix(0.9, -0.5 + 0.2 * (seed % 5), 0.002, 0.0))
            world.settle(1.0)
            world.mark("alphabet_soup_1")
            why = _run_from_approach(world, step, ScriptedPolicy())
            wins += why is None
            failed.append(why)
    assert wins >= 3, failed


@pytest.mark.sim
def test_a_noisy_pick_of_a_can_that_tips_under_a_finger_comes_down_again_and_lifts_it() -> None:
    # The open fingers clear a tomato sauce can by 4 mm a side: a noisy grasp point put a finger on its
    # rim, the can tipped, and the pick gave up on every retry (3 of 10 seeds lifted it before). It now
    # backs off, lets the can settle and comes down again shifted toward the side it tipped to. The
    # noise is the level noisy-80 gave this pick when the test was written (0.487): since the refit of
    # 94347b2 the profile's level is heavier, and this test is about the re-descent, not the profile.
    from lilo_dsl.worlds import shipped_scene
    from runtime.interaction.scripted import Noise, ScriptedPolicy
    from runtime.sim import SimWorld

    scene = shipped_scene("table_org")
    step = _one_step("pick(tomato_sauce_1)", scene)
    wins, failed = 0, []
    with SimWorld.from_manifest(scene) as world:
        for seed in range(100, 110):
            world.reset(seed)
            world.mark("tomato_sauce_1")
            policy = ScriptedPolicy(Noise.at_level(0.487), rng=np.random.default_rng(seed))
            why = _run_from_approach(world, step, policy)
            wins += why is None
            failed.append(why)
    assert wins >= 6, failed


@pytest.mark.sim
def test_a_mug_lying_on_its_side_is_picked_wherever_its_handle_points() -> None:
    # A failed pick knocks a mug over; the retries grasped it as if upright and never lifted it (5 of 24
    # over handle rolls and seeds before grasping across its body above its axis).
    from lilo_dsl.worlds import shipped_scene
    from runtime.geometry import yaw_matrix
    from runtime.interaction.scripted import ScriptedPolicy
    from runtime.sim import SimWorld

    scene = shipped_scene("two_mugs")
    step = _one_step("pick(red_mug_1)", scene)
    lie = np.array([[0.0, 0, 1, 0], [0, 1, 0, 0], [-1, 0, 0, 0], [0, 0, 0, 1]])  # its axis along x
    wins, failed = 0, []
    with SimWorld.from_manifest(scene) as world:
        for seed in range(580, 583):
            for roll_deg in (0.0, 90.0, 180.0):  # its handle down, to a side (it rolls onto it), up
                world.reset(seed)
                p = world.object_pose("red_mug_1")[:3, 3]
                yaw = float(np.random.default_rng(seed).uniform(-np.pi, np.pi))
                T = yaw_matrix(float(p[0]), float(p[1]), 0.06, yaw) @ lie
                world.set_object_pose("red_mug_1", T @ yaw_matrix(0.0, 0.0, 0.0, np.radians(roll_deg)))
                world.settle(1.5)
                world.mark("red_mug_1")
                why = _run_from_approach(world, step, ScriptedPolicy())
                wins += why is None
                failed.append(why)
    assert wins >= 8, failed


@pytest.mark.sim
@pytest.mark.parametrize("category", ["red_mug", "yellow_white_mug"])
def test_a_mug_standing_on_its_rim_is_tipped_onto_its_side_and_picked(category: str) -> None:
    # A nudge off the basket's wall stood a mug on its rim (3 of 20 pick trials after a failure); no
    # grasp spans its closed bottom (8 cm across its flats, the open hand's 8 cm), and every pick
    # failed from there. The closed fingertips now drag its top over, and it is picked lying.
    from lilo_dsl.worlds import shipped_scene
    from runtime.geometry import yaw_matrix
    from runtime.interaction.scripted import ScriptedPolicy
    from runtime.sim import SimWorld

    scene = shipped_scene("two_mugs")
    name = f"{category}_1"
    step = _one_step(f"pick({name})", scene)
    on_rim = np.array([[1.0, 0, 0, 0], [0, -1, 0, 0], [0, 0, -1, 0.09], [0, 0, 0, 1]])
    wins, failed = 0, []
    with SimWorld.from_manifest(scene) as world:
        for seed in range(600, 604):
            world.reset(seed)
            p = world.object_pose(name)[:3, 3]
            yaw = float(np.random.default_rng(seed).uniform(-np.pi, np.pi))
            world.set_object_pose(name, yaw_matrix(float(p[0]), float(p[1]), 0.0, yaw) @ on_rim)
            world.settle(1.0)
            world.mark(name)
            why = _run_from_approach(world, step, ScriptedPolicy())
            wins += why is None
            failed.append(why)
    assert wins >= 3, failed


def _placed_then_picked(cell: Cell, directory: Path, seeds: range) -> tuple[int, list[str | None]]:
    """Over ``seeds``: the cell's place (its pick first), then a pick of the placed object from where it
    was let go; how many of both succeeded with the placed object left standing clear of the target,
    and what failed in each."""
    from runtime.interaction.embedded import embedded_policy
    from runtime.interaction.grasps import upright
    from runtime.interaction.trials import run_trial
    from runtime.sim import SimWorld

    resolved = resolve(cell, category_kinds(), directory)
    assert not isinstance(resolved, str), resolved
    path, case = resolved
    obj, target = case.step.objects[0], case.step.objects[1]
    pick = _one_step(f"pick({obj})", path)
    wins, failed = 0, []
    with SimWorld.from_manifest(path) as world:
        for seed in seeds:
            placed = run_trial(world, case, embedded_policy("embedded", seed=seed), seed=seed)
            if not placed.success:
                failed.append(f"place: {placed.failed}")
                continue
            if not upright(world.object_pose(obj)[:3, :3]) or world.touching(obj, target):
                failed.append("place: let go leaning or against the target")
                continue
            world.mark(obj)
            why = _run_from_approach(world, pick, embedded_policy("embedded", seed=seed))
            wins += why is None
            failed.append(why)
    return wins, failed


@pytest.mark.sim
@pytest.mark.parametrize(
    ("category", "relation"), [("cream_cheese", "right_of"), ("butter", "left_of"), ("milk", "right_of")]
)
def test_a_box_put_beside_a_basket_stands_clear_of_it_and_is_picked_again(
    category: str, relation: str, tmp_path: Path
) -> None:
    # The fingers closed toward the basket: the one on its side landed on the wall, the box was let go
    # against it (or leaning on it) and every later pick failed. They now close along the wall, and the
    # release spot keeps the box, the fingers and the hand clear of it.
    wins, failed = _placed_then_picked(Cell("place", category, "basket", relation), tmp_path, range(580, 585))
    assert wins >= 4, failed


@pytest.mark.sim
def test_a_can_put_beside_a_bowl_is_picked_again(tmp_path: Path) -> None:
    wins, failed = _placed_then_picked(
        Cell("place", "alphabet_soup", "black_bowl", "right_of"), tmp_path, range(590, 594)
    )
    assert wins >= 3, failed


def _staged_pick(
    scene: str,
    obj: str,
    neighbour: str,
    seeds: range,
    *,
    lying: bool,
    gap_m: float,
    standing: list[bool] | None = None,
) -> tuple[int, list[str | None]]:
    """Over ``seeds``: ``obj`` put ``gap_m`` beside ``neighbour`` on its side toward the table's middle
    (lying with its axis along it, or standing with its long side along it), then picked; with
    ``standing``, whether it stood upright after each pick is appended to it."""
    from lilo_dsl.worlds import shipped_scene
    from runtime.geometry import yaw_matrix
    from runtime.interaction.grasps import upright
    from runtime.interaction.scripted import ScriptedPolicy
    from runtime.sim import SimWorld

    path = shipped_scene(scene)
    step = _one_step(f"pick({obj})", path)
    wins, failed = 0, []
    with SimWorld.from_manifest(path) as world:
        for seed in seeds:
            world.reset(seed)
            T_n = world.object_pose(neighbour)
            lo_n, hi_n = world.object_aabb(neighbour)
            T = yaw_matrix(float(T_n[0, 3]), float(T_n[1, 3]), 0.0, 0.0)
            if lying:  # a quarter turn about its x: its axis along world y, then along x
                T = yaw_matrix(float(T_n[0, 3]), float(T_n[1, 3]), 0.0, float(np.pi / 2.0))
                T = T @ np.array([[1.0, 0, 0, 0], [0, 0, -1.0, 0], [0, 1.0, 0, 0], [0, 0, 0, 1.0]])
            world.set_object_pose(obj, T)
            lo, hi = world.object_aabb(obj)
            toward_middle = -1.0 if T_n[1, 3] > 0.0 else 1.0
            T[1, 3] += (lo_n[1] - gap_m - hi[1]) if toward_middle < 0 else (hi_n[1] + gap_m - lo[1])
            T[2, 3] += 0.002 - lo[2]
            world.set_object_pose(obj, T)
            x, y = T[0, 3], T[1, 3]
            for other in world.object_names():  # nothing else in the way of the hand
                entity = world.entity(other)
                if other not in (obj, neighbour) and entity.link < 0 and entity.model.mass_kg > 0.0:
                    o_lo, o_hi = world.object_aabb(other)
                    if np.hypot((o_lo[0] + o_hi[0]) / 2 - x, (o_lo[1] + o_hi[1]) / 2 - y) < 0.18:
                        world.set_object_pose(other, yaw_matrix(0.9, -0.5 + 0.25 * (seed % 5), 0.002, 0.0))
            world.settle(1.0)
            world.mark(obj)
            why = _run_from_approach(world, step, ScriptedPolicy())
            wins += why is None
            failed.append(why)
            if standing is not None:
                standing.append(upright(world.object_pose(obj)[:3, :3]))
    return wins, failed


@pytest.mark.sim
@pytest.mark.parametrize("gap_m", [0.01, 0.025])
def test_a_box_standing_beside_a_plate_is_picked_standing(gap_m: float) -> None:
    # The plate's rim (2 cm) is lower than the box's grasp: a finger stopped on it still closes on the
    # box's side. Taken for a neighbour, it had the closed fingers slide the box away first, and that
    # tipped it onto its side in 5 of 6 layouts (a box held lying lands lying, where a drawer's walls
    # leave its hand no room to pick it again).
    standing: list[bool] = []
    wins, failed = _staged_pick(
        "kitchen_org", "cream_cheese_1", "plate_1", range(640, 644), lying=False, gap_m=gap_m,
        standing=standing,
    )  # fmt: skip
    assert wins >= 3, failed
    assert sum(standing) >= 3, standing


@pytest.mark.sim
def test_a_can_lying_beside_a_bowl_is_picked(tmp_path: Path) -> None:
    wins, failed = _staged_pick(
        "table_org", "alphabet_soup_1", "black_bowl_1", range(600, 604), lying=True, gap_m=0.005
    )
    assert wins >= 3, failed


@pytest.mark.sim
@pytest.mark.parametrize("obj", ["cream_cheese_1", "milk_1"])
def test_a_box_standing_against_the_baskets_outer_wall_is_picked(obj: str) -> None:
    # Its fingers close toward the wall: the milk carton's grasp turns a quarter (its other side fits the
    # open hand); the cream cheese box, 9 cm long, is slid away from the wall with the closed fingers first.
    wins, failed = _staged_pick("soup_tomato", obj, "basket_1", range(610, 614), lying=False, gap_m=0.005)
    assert wins >= 3, failed


def _bowl_in(world: SimWorld, container: str, seed: int) -> str:
    """Stage ``black_bowl_1`` standing in ``container`` (the bottom drawer, opened 20 cm, or a basket),
    a little off its middle and turned by ``seed``, everything else moved away; returns the bowl."""
    from runtime.geometry import yaw_matrix

    bowl = "black_bowl_1"
    r = np.random.default_rng(seed)
    if world.category(container) == "drawer":
        world.set_joint_state(container, 0.20)
    T_c = world.object_pose(container)
    m = world.entity(container).model
    box = m.open_inner_box(world.joint_state(container)) if m.joint is not None else m.inner_box_m
    assert box is not None
    (lo_x, _, _), (hi_x, _, _) = box
    # Where a release spot puts it: the middle of the part out of the cabinet (its frame's x), on the floor.
    x = (lo_x + hi_x) / 2.0 if world.category(container) == "drawer" else 0.0
    lift = 0.002 + (box[0][2] if world.category(container) != "drawer" else 0.0)
    T = T_c @ yaw_matrix(x + r.uniform(-0.01, 0.01), r.uniform(-0.02, 0.02), lift, r.uniform(-np.pi, np.pi))
    world.set_object_pose(bowl, T)
    for other in world.object_names():  # nothing else in the way of the hand
        entity = world.entity(other)
        if other not in (bowl, container) and entity.link < 0 and entity.model.mass_kg > 0.0:
            lo, hi = world.object_aabb(other)
            if np.hypot((lo[0] + hi[0]) / 2 - T[0, 3], (lo[1] + hi[1]) / 2 - T[1, 3]) < 0.25:
                world.set_object_pose(other, yaw_matrix(0.9, -0.5 + 0.25 * (seed % 5), 0.002, 0.0))
    world.settle(1.0)
    return bowl


def _bowl_picked_from(scene: str, container: str, seeds: range) -> tuple[int, list[str | None]]:
    """Over ``seeds`` (those whose approach the arm reaches): a bowl standing in ``container``
    (:func:`_bowl_in`) picked by the clean policy; the successes and what failed in each."""
    from lilo_dsl.worlds import shipped_scene
    from runtime.interaction.scripted import ScriptedPolicy
    from runtime.interaction.trials import approach_of, check, execute, teleport_to
    from runtime.sim import SimWorld

    path = shipped_scene(scene)
    step = _one_step("pick(black_bowl_1)", path)
    wins, failed = 0, []
    with SimWorld.from_manifest(path) as world:
        for seed in seeds:
            world.reset(seed)
            world.mark(_bowl_in(world, container, seed))
            if not teleport_to(world, approach_of(world, step)):
                continue  # the layout put the container out of the arm's reach
            execute(world, step, ScriptedPolicy())
            why = check(world, step)
            wins += why is None
            failed.append(why)
    return wins, failed


@pytest.mark.sim
@pytest.mark.parametrize(
    ("scene", "container"), [("kitchen_org", "bottom_drawer"), ("table_org", "basket_1")]
)
def test_a_bowl_standing_in_a_drawer_or_basket_is_picked(scene: str, container: str) -> None:
    # Its rim's nominal side (toward the robot) put a finger on the drawer's front (0 of 5 picked) or a
    # basket's wall, and the hand on the walls' tops; a side with room, the grasp 5-10 mm higher, clears them.
    wins, failed = _bowl_picked_from(scene, container, range(700, 708))
    assert len(failed) >= 4, "too few layouts within reach"
    assert wins >= len(failed) - 1, failed


@pytest.mark.sim
def test_a_rim_grasp_takes_a_side_with_room_where_the_nominal_side_has_none() -> None:
    from lilo_dsl.worlds import shipped_scene
    from runtime.interaction.grasps import GRASPS, RIM_ROOM_M
    from runtime.interaction.trials import rim_grasp, rim_room
    from runtime.sim import SimWorld

    nominal = GRASPS["black_bowl"].world_yaw_rad
    assert nominal is not None
    with SimWorld.from_manifest(shipped_scene("kitchen_org")) as world:
        for seed in range(700, 704):
            world.reset(seed)
            rim = rim_grasp(world, "black_bowl_1")  # on the open table: the nominal side where it has room
            assert rim is not None
            if rim_room(world, "black_bowl_1", nominal, 0.0) >= RIM_ROOM_M:
                assert rim == (pytest.approx(nominal), 0.0)
            bowl = _bowl_in(world, "bottom_drawer", seed)
            rim = rim_grasp(world, bowl)
            assert rim is not None
            assert rim_room(world, bowl, nominal, 0.0) < 0.0  # a finger on the drawer's front
            assert rim_room(world, bowl, *rim) > 0.0
            assert rim_room(world, bowl, *rim) > rim_room(world, bowl, nominal, rim[1]) + RIM_ROOM_M / 4.0


def _bowl_near_the_base(world: SimWorld, seed: int) -> None:
    """Stage ``black_bowl_1`` upright on the open table 27-30 cm from the robot's base, as a noisy pick
    whose inner finger hooked its rim leaves it (dragged toward the robot), turned by ``seed``."""
    from runtime.geometry import yaw_matrix

    r = np.random.default_rng(seed)
    T = yaw_matrix(r.uniform(0.27, 0.30), r.uniform(-0.13, -0.07), 0.002, r.uniform(-np.pi, np.pi))
    world.set_object_pose("black_bowl_1", T)
    world.settle(1.0)


@pytest.mark.sim
def test_a_rim_grasp_of_a_bowl_near_the_base_closes_out_of_the_folded_arms_reach() -> None:
    # Its nominal side (toward the robot) closed 21-24 cm from the base, where the low hand folds the
    # elbow to its joint limit; a side with as much room that closes farther out is taken instead.
    from lilo_dsl.worlds import shipped_scene
    from runtime.interaction.grasps import GRASPS, RIM_FROM_BASE_M, RIM_ROOM_M
    from runtime.interaction.trials import rim_from_base_m, rim_grasp, rim_room
    from runtime.sim import SimWorld

    nominal = GRASPS["black_bowl"].world_yaw_rad
    assert nominal is not None
    with SimWorld.from_manifest(shipped_scene("cooking_prep")) as world:
        for seed in range(760, 766):
            world.reset(seed)
            _bowl_near_the_base(world, seed)
            assert rim_from_base_m(world, "black_bowl_1", nominal, 0.0) < RIM_FROM_BASE_M
            rim = rim_grasp(world, "black_bowl_1")
            assert rim is not None
            assert rim_from_base_m(world, "black_bowl_1", *rim) >= RIM_FROM_BASE_M
            assert rim_room(world, "black_bowl_1", *rim) >= RIM_ROOM_M


@pytest.mark.sim
def test_a_bowl_a_noisy_pick_dragged_toward_the_robot_is_picked_within_three_attempts() -> None:
    # The nominal side there was picked in 4 of 16 noisy-80 attempts (every retry came down at the
    # folded arm's joint limit again, and a failed one dragged the bowl nearer still); a side closing
    # farther out in 12 of 16.
    from lilo_dsl.worlds import shipped_scene
    from runtime.interaction.embedded import embedded_policy
    from runtime.interaction.trials import approach_of, check, execute, teleport_to
    from runtime.sim import SimWorld

    path = shipped_scene("cooking_prep")
    step = _one_step("pick(black_bowl_1)", path)
    wins, failed = 0, []
    with SimWorld.from_manifest(path) as world:
        for seed in range(770, 778):
            world.reset(seed)
            _bowl_near_the_base(world, seed)
            policy = embedded_policy("embedded:noisy-80", seed=seed)
            why: str | None = "not tried"
            for _ in range(3):  # a step's first execution and two of its retries
                world.mark("black_bowl_1")
                if not teleport_to(world, approach_of(world, step)):
                    why = "approach unreachable"
                    continue
                execute(world, step, policy)
                why = check(world, step)
                if why is None:
                    break
            wins += why is None
            failed.append(why)
    assert wins >= 7, failed


@pytest.mark.sim
def test_a_moka_pot_lying_on_the_table_is_picked() -> None:
    # A noisy place let it go tilted against a bowl; it fell over, and its upright pick failed every retry.
    from lilo_dsl.worlds import shipped_scene
    from runtime.geometry import yaw_matrix
    from runtime.interaction.grasps import lies_on_its_side
    from runtime.interaction.scripted import ScriptedPolicy
    from runtime.interaction.trials import approach_of, check, execute, teleport_to
    from runtime.sim import SimWorld

    path = shipped_scene("cooking_prep")
    step = _one_step("pick(moka_pot_1)", path)
    on_side = np.array([[1.0, 0, 0, 0], [0, 0, -1.0, 0], [0, 1.0, 0, 0], [0, 0, 0, 1.0]])  # axis level
    wins, failed = 0, []
    with SimWorld.from_manifest(path) as world:
        for seed in range(706, 714):
            world.reset(seed)
            r = np.random.default_rng(seed)
            T0 = world.object_pose("moka_pot_1")
            T = yaw_matrix(float(T0[0, 3]), float(T0[1, 3]), 0.04, r.uniform(-np.pi, np.pi)) @ on_side
            world.set_object_pose("moka_pot_1", T @ yaw_matrix(0.0, 0.0, 0.0, r.uniform(-np.pi, np.pi)))
            world.settle(1.5)
            assert lies_on_its_side(world.object_pose("moka_pot_1")[:3, :3])
            world.mark("moka_pot_1")
            if not teleport_to(world, approach_of(world, step)):
                continue
            execute(world, step, ScriptedPolicy())
            why = check(world, step)
            wins += why is None
            failed.append(why)
    assert len(failed) >= 5, "too few layouts within reach"
    assert wins >= len(failed) - 2, failed


@pytest.mark.sim
def test_a_bowl_with_another_nested_in_it_is_picked_with_it() -> None:
    # Gripped by the rim, a finger lies on each bowl (their walls lie together between the fingers):
    # `holding` found neither held, and every retry failed the same way (two bowls put in a basket).
    from lilo_dsl.worlds import shipped_scene
    from runtime.geometry import yaw_matrix
    from runtime.interaction.scripted import ScriptedPolicy
    from runtime.interaction.trials import approach_of, check, execute, teleport_to
    from runtime.sim import SimWorld

    path = shipped_scene("kitchen_org")
    step = _one_step("pick(black_bowl_2)", path)
    with SimWorld.from_manifest(path) as world:
        nest = world.entity("black_bowl_1").model.nest_rest_m
        assert nest is not None
        wins, failed = 0, []
        for seed in range(710, 716):
            world.reset(seed)
            T = world.object_pose("black_bowl_2")
            yaw = np.random.default_rng(seed).uniform(-np.pi, np.pi)
            world.set_object_pose("black_bowl_1", T @ yaw_matrix(0.0, 0.0, nest + 0.001, yaw))
            world.settle(1.0)
            world.mark("black_bowl_2")
            if not teleport_to(world, approach_of(world, step)):
                continue
            execute(world, step, ScriptedPolicy())
            why = check(world, step)
            wins += why is None
            failed.append(why)
    assert len(failed) >= 4, "too few layouts within reach"
    assert wins >= len(failed) - 1, failed


@pytest.mark.sim
def test_a_bowl_nested_in_the_held_bowl_moves_with_it_and_is_no_obstacle() -> None:
    # A person's program stacked a bowl on a bowl, then carried the bottom one to a plate: the reach
    # checked the nested bowl as an obstacle, and the hand that held its carrier touched it at the start
    # of every plan ("start configuration collides: panda_hand hits black_bowl_3"); retries failed.
    from lilo_dsl.worlds import shipped_scene
    from runtime.geometry import yaw_matrix
    from runtime.interaction.scripted import ScriptedPolicy
    from runtime.interaction.trials import approach_of, check, execute, teleport_to
    from runtime.reaching import Reacher
    from runtime.sim import SimWorld

    path = shipped_scene("kitchen_org")
    pick = _one_step("pick(black_bowl_2)", path)
    checked = check_text(
        "pick(black_bowl_2) -> place(black_bowl_2, plate_1)",
        "<test>",
        scene_path=path,
        skills_path=shipped_library("libero"),
    )
    assert checked.plan is not None, checked.diagnostics
    place = checked.plan.steps[1]
    with SimWorld.from_manifest(path) as world:
        nest = world.entity("black_bowl_1").model.nest_rest_m
        assert nest is not None
        held, reached = 0, 0
        for seed in range(730, 736):
            world.reset(seed)
            T = world.object_pose("black_bowl_2")
            yaw = np.random.default_rng(seed).uniform(-np.pi, np.pi)
            world.set_object_pose("black_bowl_1", T @ yaw_matrix(0.0, 0.0, nest + 0.001, yaw))
            world.settle(1.0)
            world.mark("black_bowl_2")
            if not teleport_to(world, approach_of(world, pick)):
                continue
            execute(world, pick, ScriptedPolicy())
            if check(world, pick) is not None:
                continue
            held += 1
            reacher = Reacher.from_world(world, seed=seed)
            q = world.joint_positions()
            reacher.checker.attach("black_bowl_2")
            try:
                contact = reacher.checker.explain(q)
                assert contact is None or "hits black_bowl_1" not in contact, contact
            finally:
                reacher.checker.detach()
            result = reacher.reach(q, approach_of(world, place), held="black_bowl_2")
            reached += result.ok
    assert held >= 4, "too few layouts where the pair was picked"
    assert reached >= held - 1


@pytest.mark.sim
def test_a_bowl_put_on_another_bowl_is_picked_again() -> None:
    # Put on another, a bowl nests tilted 4-12 degrees, often 0.7-0.75 m out; the rim grasp's side
    # asked the wrist for up to a half turn from the approach's yaw, it stopped at its joint limit with
    # the fingers along the rim, and the pick closed on nothing and pushed the bowl on every retry.
    from lilo_dsl.worlds import shipped_scene
    from runtime.interaction.scripted import ScriptedPolicy
    from runtime.interaction.trials import approach_of, carry_to, check, execute, teleport_to
    from runtime.sim import SimWorld

    path = shipped_scene("kitchen_org")
    pick = _one_step("pick(black_bowl_1)", path)
    checked = check_text(
        "pick(black_bowl_1) -> place(black_bowl_1, black_bowl_2)",
        "<test>",
        scene_path=path,
        skills_path=shipped_library("libero"),
    )
    assert checked.plan is not None, checked.diagnostics
    first, place = checked.plan.steps
    wins, failed = 0, []
    with SimWorld.from_manifest(path) as world:
        for seed in range(720, 730):
            world.reset(seed)
            if not teleport_to(world, approach_of(world, first)):
                continue
            execute(world, first, ScriptedPolicy())
            if check(world, first) is not None:
                continue
            carry_to(world, approach_of(world, place))
            execute(world, place, ScriptedPolicy())
            world.settle(1.5)
            if check(world, place) is not None:
                continue  # not nested: nothing to test in this layout
            world.mark("black_bowl_1")
            if not teleport_to(world, approach_of(world, pick)):
                continue
            execute(world, pick, ScriptedPolicy())
            why = check(world, pick)
            wins += why is None
            failed.append(why)
    assert len(failed) >= 4, "too few nested layouts within reach"
    assert wins >= len(failed) - 1, failed


@pytest.mark.sim
def test_a_bowl_put_on_another_bowl_comes_down_level_and_is_picked_alone() -> None:
    # Held by its rim, a bowl hangs tilted in the hand (up to 23 degrees); let go so over another, it
    # nested tilted, 12 degrees and more in a third of these layouts, wedged across the lower one's rim,
    # and half of those came up with the lower one when picked again. The place now turns the hand so
    # that the bowl comes down level.
    from lilo_dsl.worlds import shipped_scene
    from runtime.interaction.scripted import ScriptedPolicy
    from runtime.interaction.trials import approach_of, carry_to, check, execute, teleport_to
    from runtime.sim import SimWorld

    path = shipped_scene("cooking_prep")
    pick = _one_step("pick(black_bowl_1)", path)
    checked = check_text(
        "pick(black_bowl_1) -> place(black_bowl_1, black_bowl_2)",
        "<test>",
        scene_path=path,
        skills_path=shipped_library("libero"),
    )
    assert checked.plan is not None, checked.diagnostics
    first, place = checked.plan.steps
    tilts: list[float] = []
    picked, failed = 0, []
    with SimWorld.from_manifest(path) as world:
        for seed in range(800, 810):
            world.reset(seed)
            if not teleport_to(world, approach_of(world, first)):
                continue
            execute(world, first, ScriptedPolicy())
            if check(world, first) is not None:
                continue
            carry_to(world, approach_of(world, place))
            execute(world, place, ScriptedPolicy())
            world.settle(1.5)
            if check(world, place) is not None:
                continue  # not nested: nothing to test in this layout
            up = world.object_pose("black_bowl_1")[2, 2]
            tilts.append(round(float(np.degrees(np.arccos(np.clip(up, -1.0, 1.0)))), 1))
            world.mark("black_bowl_1")
            world.mark("black_bowl_2")
            if not teleport_to(world, approach_of(world, pick)):
                continue
            execute(world, pick, ScriptedPolicy())
            why = check(world, pick)
            if why is None and world.rise_m("black_bowl_2") > 0.01:
                why = "the lower bowl came up with it"
            picked += why is None
            failed.append(why)
    assert len(tilts) >= 7, "too few nested layouts"
    # Two of these 9 nests rest tilted 9 degrees or more since f7993b2 (a place's guarded descent
    # answers chunks of 2 steps), at most one at 624a458 before it: a cost, not explained yet
    # (docs/results.md, eighth report). 17 of 48 over cooking_prep layouts did before af9ea19.
    assert sum(t < 9.0 for t in tilts) >= len(tilts) - 2, tilts
    assert len(failed) >= 5, "too few nested layouts within reach"
    assert picked >= len(failed) - 1, failed


@pytest.mark.sim
def test_a_bowl_set_down_into_another_is_picked_alone() -> None:
    # A place that found no release spot backtracked to the pick of a bowl nested in another: the hand
    # set it down closed (the re-pick of what it held) and picked it again, the fingers closed on its
    # rim 5 mm over the lower one's, and the pair came up on every retry (`holding` failed: generated
    # G56 cooking_prep). The rim grasp now keeps room from what the closed fingers lie over, and closes
    # higher there.
    from lilo_dsl.worlds import shipped_scene
    from runtime.embodied.retreat import Retreat
    from runtime.interaction.grasps import GRASPS, RIM_CLOSED_M, RIM_ROOM_M, open_hand_boxes
    from runtime.interaction.scripted import ScriptedPolicy
    from runtime.interaction.servo import face_down
    from runtime.interaction.trials import (
        approach_of,
        carry_to,
        check,
        execute,
        rim_grasp,
        rim_room,
        teleport_to,
    )
    from runtime.sim import SimWorld

    path = shipped_scene("cooking_prep")
    checked = check_text(
        "pick(black_bowl_1) -> place(black_bowl_1, black_bowl_2)",
        "<test>",
        scene_path=path,
        skills_path=shipped_library("libero"),
    )
    assert checked.plan is not None, checked.diagnostics
    pick, place = checked.plan.steps
    picked, failed = 0, []
    with SimWorld.from_manifest(path) as world:
        for seed in range(800, 808):
            world.reset(seed)
            if not teleport_to(world, approach_of(world, pick)):
                continue
            execute(world, pick, ScriptedPolicy())
            if check(world, pick) is not None:
                continue
            carry_to(world, approach_of(world, place))
            execute(world, place, ScriptedPolicy())
            world.settle(1.5)
            if check(world, place) is not None:
                continue  # not nested: nothing to test in this layout
            why = _run_from_approach(world, pick, ScriptedPolicy())
            if why is not None:
                continue
            assert Retreat(world, lambda: False).set_down_closed() == "black_bowl_1"
            world.settle(0.5)
            rim = rim_grasp(world, "black_bowl_1")
            assert rim is not None
            assert rim_room(world, "black_bowl_1", *rim) >= RIM_ROOM_M, rim
            # Closed on the rim there, the fingers keep that room from the lower bowl's rim.
            T_bowl = world.object_pose("black_bowl_1")
            T_ee = np.eye(4)
            T_ee[:3, :3] = face_down(rim[0] - float(np.arctan2(T_bowl[1, 0], T_bowl[0, 0])))
            T_ee[:3, 3] = GRASPS["black_bowl"].tcp_in_object(T_ee[:3, :3]) + np.array([0.0, 0.0, rim[1]])
            closed = [(T_bowl @ T_ee @ T, half) for T, half in open_hand_boxes(RIM_CLOSED_M)]
            assert world.boxes_clearance(closed, ignore=("black_bowl_1",)) >= RIM_ROOM_M, rim
            world.mark("black_bowl_1")
            world.mark("black_bowl_2")
            why = _run_from_approach(world, pick, ScriptedPolicy())
            if why is None and world.rise_m("black_bowl_2") > 0.01:
                why = "the lower bowl came up with it"
            picked += why is None
            failed.append(why)
    assert len(failed) >= 4, "too few nested layouts within reach"
    assert picked >= len(failed) - 1, failed


@pytest.mark.sim
def test_a_can_let_down_onto_the_baskets_rim_is_set_in_it_not_pressed_through(tmp_path: Path) -> None:
    # A noisy release point 3.5 cm off put a can's bottom on the basket's rim; the descent kept pressing,
    # slid the basket 13 cm, tipped the can out of the hand and it rolled off the table. A descent
    # blocked above its release point now lifts the can and sets it down at the planned point.
    from runtime.interaction.scripted import ScriptedPolicy
    from runtime.interaction.trials import run_trial
    from runtime.sim import SimWorld

    class OnTheRim(ScriptedPolicy):
        """The clean policy, but every place's release point is over the middle of a long wall."""

        def reset(self, instruction: str) -> None:
            super().reset(instruction)
            if instruction.startswith("put"):
                self._offset_m = np.array([0.0, 0.104, 0.0])  # inner half width 10 cm + half the wall

    resolved = resolve(Cell("place", "alphabet_soup", "basket", "in"), category_kinds(), tmp_path)
    assert not isinstance(resolved, str), resolved
    path, case = resolved
    wins, failed = 0, []
    with SimWorld.from_manifest(path) as world:
        for seed in range(620, 624):
            world.reset(seed)
            basket_xy = world.object_pose("basket_1")[:2, 3].copy()
            outcome = run_trial(world, case, OnTheRim(), seed=seed)
            moved_m = float(np.linalg.norm(world.object_pose("basket_1")[:2, 3] - basket_xy))
            ok = outcome.success and moved_m < 0.02
            wins += ok
            failed.append(None if ok else f"{outcome.failed}; the basket moved {moved_m * 100:.1f} cm")
    assert wins >= 3, failed


@pytest.mark.sim
def test_a_noisy_box_let_down_onto_the_baskets_rim_is_set_in_it_not_pressed_through(tmp_path: Path) -> None:
    # At the step noise of a box's noisy place in a basket (1.1 cm per axis per step), the blocked test
    # once allowed for more than a chunk's descent and never fired: a box let go over the basket's wall
    # pressed on it until the basket flipped and threw out the cans it held. Measured against the steps
    # it sent, the block is seen and the box is set down again at the planned point.
    from runtime.interaction.scripted import Noise, ScriptedPolicy
    from runtime.interaction.trials import run_trial
    from runtime.sim import SimWorld

    class OnTheRim(ScriptedPolicy):
        """Step noise of 1.1 cm per axis; every place's release point over the middle of a long wall."""

        def __init__(self, seed: int) -> None:
            super().__init__(Noise(step_m=0.011), rng=np.random.default_rng(seed))

        def reset(self, instruction: str) -> None:
            super().reset(instruction)
            if instruction.startswith("put"):
                self._offset_m = np.array([0.0, 0.104, 0.0])  # inner half width 10 cm + half the wall

    resolved = resolve(Cell("place", "cream_cheese", "basket", "in"), category_kinds(), tmp_path)
    assert not isinstance(resolved, str), resolved
    path, case = resolved
    wins, failed = 0, []
    with SimWorld.from_manifest(path) as world:
        for seed in range(630, 634):
            world.reset(seed)
            basket_xy = world.object_pose("basket_1")[:2, 3].copy()
            outcome = run_trial(world, case, OnTheRim(seed), seed=seed)
            moved_m = float(np.linalg.norm(world.object_pose("basket_1")[:2, 3] - basket_xy))
            ok = outcome.success and moved_m < 0.02
            wins += ok
            failed.append(None if ok else f"{outcome.failed}; the basket moved {moved_m * 100:.1f} cm")
    assert wins >= 3, failed
