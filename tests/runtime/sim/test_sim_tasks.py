"""Every scene's task goals can be reached in the world: scripted top-down motions achieve them.

This is the world's test (reachability, grasp physics, containment, stacking, the knob and the drawer),
not the skill policy's; the scripts know the ground truth and move the hand with delta actions.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest
from sim_scripted import pick, place_at, push_drawer_closed, put, turn_knob

from runtime.sim import SimWorld

pytestmark = pytest.mark.sim
Worlds = Callable[[str], SimWorld]

IN_BASKET = [(0.09, -0.05), (0.09, 0.05), (-0.09, -0.05), (-0.09, 0.05), (0.0, -0.05), (0.0, 0.05)]
"""Drop spots in the basket frame (m) for up to six items: boxes first, at the far end, where the hand
(21 cm across the fingers) does not sweep the cans dropped later."""


def into_basket(world: SimWorld, names: list[str]) -> None:
    for name, (dx, dy) in zip(names, IN_BASKET, strict=False):
        # A box is held with the fingers across the basket, so the hand (21 cm that way) must stay above
        # the rim: it is let go 4 cm higher than a can.
        box = world.category(name) in ("cream_cheese", "butter")
        put(world, name, "basket_1", (dx, dy, -0.02 if box else -0.06))


def into_drawer(world: SimWorld, name: str) -> None:
    # Over the middle of the part pulled out of the cabinet (in the drawer's frame: its AABB includes the
    # pull, whose size is no measure of where the inside begins).
    assert pick_up(world, name)
    D = world.object_pose("bottom_drawer")
    box = world.entity("bottom_drawer").model.open_inner_box(world.joint_state("bottom_drawer"))
    assert box is not None
    middle = D @ np.array([(box[0][0] + box[1][0]) / 2.0, 0.0, 0.0, 1.0])
    place_at(world, name, middle[:2], D[2, 3] + 0.01)
    world.settle(1.0)


def pick_up(world: SimWorld, name: str) -> bool:
    return pick(world, name, lift_m=0.15)


def beside(world: SimWorld, name: str, target: str, side: float) -> None:
    assert pick_up(world, name)
    T = world.object_pose(target)
    place_at(world, name, T[:2, 3] + np.array([0.0, side * 0.17]), 0.01)
    world.settle(1.0)


ON = (0.0, 0.0, 0.005)
"""Set an object down with its bottom 5 mm above the target's top."""


def stove_moka(w: SimWorld) -> None:
    turn_knob(w, "stove_1")
    put(w, "moka_pot_1", "stove_1", ON)


def two_mugs(w: SimWorld) -> None:
    put(w, "white_mug_1", "plate_1", ON)
    put(w, "yellow_white_mug_1", "plate_2", ON)


def mug_pudding(w: SimWorld) -> None:
    put(w, "white_mug_1", "plate_1", ON)
    beside(w, "chocolate_pudding_1", "plate_1", 1.0)


def kitchen_org(w: SimWorld) -> None:
    put(w, "black_bowl_1", "plate_1", ON)
    put(w, "black_bowl_2", "plate_2", ON)
    put(w, "black_bowl_3", "black_bowl_2", (0.0, 0.0, -0.012))
    into_basket(w, ["cream_cheese_1"])
    push_drawer_closed(w, "bottom_drawer")


def cooking_prep(w: SimWorld) -> None:
    for stove, pot in (("stove_1", "moka_pot_1"), ("stove_2", "moka_pot_2")):
        turn_knob(w, stove)
        put(w, pot, stove, ON)
    put(w, "black_bowl_1", "plate_1", ON)
    put(w, "black_bowl_2", "plate_2", ON)


SIX = [
    "cream_cheese_1",
    "cream_cheese_2",
    "tomato_sauce_1",
    "tomato_sauce_2",
    "alphabet_soup_1",
    "alphabet_soup_2",
]


def table_org(w: SimWorld) -> None:
    into_basket(w, SIX)
    into_drawer(w, "black_bowl_1")
    put(w, "black_bowl_2", "plate_1", ON)


SCRIPTS: dict[str, tuple[Callable[[SimWorld], None], list[str]]] = {
    "stove_moka": (stove_moka, ["turned_on(stove_1)", "on(moka_pot_1, stove_1)"]),
    "soup_cheese": (
        lambda w: into_basket(w, ["cream_cheese_1", "alphabet_soup_1"]),
        ["in(alphabet_soup_1, basket_1)", "in(cream_cheese_1, basket_1)"],
    ),
    "soup_tomato": (
        lambda w: into_basket(w, ["tomato_sauce_1", "alphabet_soup_1"]),
        ["in(alphabet_soup_1, basket_1)", "in(tomato_sauce_1, basket_1)"],
    ),
    "cheese_butter": (
        lambda w: into_basket(w, ["cream_cheese_1", "butter_1"]),
        ["in(cream_cheese_1, basket_1)", "in(butter_1, basket_1)"],
    ),
    "two_mugs": (two_mugs, ["on(white_mug_1, plate_1)", "on(yellow_white_mug_1, plate_2)"]),
    "mug_pudding": (mug_pudding, ["on(white_mug_1, plate_1)", "right_of(chocolate_pudding_1, plate_1)"]),
    "kitchen_org": (
        kitchen_org,
        [
            "on(black_bowl_1, plate_1)",
            "on(black_bowl_2, plate_2)",
            "on(black_bowl_3, black_bowl_2)",
            "in(cream_cheese_1, basket_1)",
            "closed(bottom_drawer)",
        ],
    ),
    "cooking_prep": (
        cooking_prep,
        [
            "turned_on(stove_1)",
            "on(moka_pot_1, stove_1)",
            "turned_on(stove_2)",
            "on(moka_pot_2, stove_2)",
            "on(black_bowl_1, plate_1)",
            "on(black_bowl_2, plate_2)",
        ],
    ),
    "table_org": (
        table_org,
        [f"in({n}, basket_1)" for n in SIX]
        + ["in(black_bowl_1, bottom_drawer)", "on(black_bowl_2, plate_1)"],
    ),
}
"""Scene → (script, goal facts): the goals of its tasks in BENCHMARK.md (T1–T21)."""


def holds(world: SimWorld, fact: str) -> bool:
    predicate, rest = fact.split("(")
    args = [a.strip() for a in rest.rstrip(")").split(",")]
    if not world.evaluate(predicate, args):
        return False
    placed = predicate in ("in", "on", "right_of", "left_of")
    return not placed or world.evaluate("settled", [args[0]])


@pytest.mark.parametrize("scene", sorted(SCRIPTS))
def test_scripted_motions_reach_the_goal(worlds: Worlds, scene: str) -> None:
    world = worlds(scene)
    world.reset(0)
    script, goal = SCRIPTS[scene]
    assert not all(holds(world, fact) for fact in goal)
    script(world)
    world.settle(2.0)
    missed = [fact for fact in goal if not holds(world, fact)]
    where = {
        n: world.object_pose(n)[:3, 3].round(3).tolist() for n in world.scene.objects if n != "bottom_drawer"
    }
    assert not missed, f"{scene}: {missed} {where}"
