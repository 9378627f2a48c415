"""Room beside objects that never move: the checker refuses a side relation where the table has no room
for it, or where a fixture stands in the way."""

from __future__ import annotations

import json

import pytest

from lilo_dsl import catalogue
from lilo_dsl.check import check_text
from lilo_dsl.diagnostics import render_json
from lilo_dsl.scene import load_scene
from lilo_dsl.sides import MOVED_KINDS, never_moves, no_room_beside
from lilo_dsl.skills import load_library
from lilo_dsl.worlds import shipped_library, shipped_scene

GRASPABLE = sorted(c for c, m in catalogue.MODELS.items() if "graspable" in m.kinds)


@pytest.mark.parametrize("name", ["kitchen_org", "table_org"])
def test_nothing_fits_right_of_a_drawer_by_the_tables_edge_and_everything_left_of_it(name: str) -> None:
    scene = load_scene(shipped_scene(name))
    for obj, o in scene.objects.items():
        if o.category not in GRASPABLE:
            continue
        assert no_room_beside(scene, "right_of", obj, "bottom_drawer") is not None, obj
        assert no_room_beside(scene, "left_of", obj, "bottom_drawer") is None, obj


def test_objects_that_can_be_picked_and_the_stove_in_the_tables_middle_are_never_refused() -> None:
    scene = load_scene(shipped_scene("kitchen_org"))
    for target in ("black_bowl_1", "black_bowl_2"):
        for side in ("right_of", "left_of"):
            assert no_room_beside(scene, side, "cream_cheese_1", target) is None
    stove = load_scene(shipped_scene("stove_moka"))
    pot = next(n for n, o in stove.objects.items() if o.category == "moka_pot")
    target = next(n for n, o in stove.objects.items() if o.category == "stove")
    assert all(no_room_beside(stove, side, pot, target) is None for side in ("right_of", "left_of"))


def test_the_refusal_points_at_the_relation_and_names_the_side_with_room() -> None:
    call = "place(cream_cheese_1, bottom_drawer, relation=right_of)"
    text = f"scene kitchen_org\npick(cream_cheese_1) -> {call}"
    result = check_text(text, "<t>")
    assert result.plan is None
    (d,) = result.diagnostics
    assert d.code == "L203" and text.splitlines()[1][d.column - 1 :].startswith("right_of")
    assert "`left_of`" in (d.help or "")
    left = text.replace("right_of", "left_of")
    assert check_text(left, "<t>").plan is not None


def test_only_what_the_library_can_pick_moves() -> None:
    pick = load_library(shipped_library("libero")).skills["pick"]
    assert set(pick.params[0].kinds) == MOVED_KINDS
    assert {c for c in catalogue.MODELS if not never_moves(c)} == set(GRASPABLE)
    assert {"plate", "basket", "stove", "cabinet"} <= {c for c in catalogue.MODELS if never_moves(c)}


@pytest.mark.parametrize(("name", "plate"), [("kitchen_org", "plate_2"), ("table_org", "plate_1")])
def test_nothing_fits_between_a_plate_and_the_cabinet_beside_it_and_everything_left_of_it(
    name: str, plate: str
) -> None:
    scene = load_scene(shipped_scene(name))
    for obj, o in scene.objects.items():
        if o.category not in GRASPABLE:
            continue
        why = no_room_beside(scene, "right_of", obj, plate)
        assert why is not None and "`bottom_drawer`'s cabinet" in why, obj
        assert no_room_beside(scene, "left_of", obj, plate) is None, obj


def test_a_plate_far_from_the_cabinet_keeps_room_on_both_sides() -> None:
    scene = load_scene(shipped_scene("kitchen_org"))
    for obj in ("cream_cheese_1", "black_bowl_1"):
        for side in ("right_of", "left_of"):
            assert no_room_beside(scene, side, obj, "plate_1") is None, (obj, side)


def test_the_plate_by_the_cabinet_is_refused_in_the_json_the_planner_reads() -> None:
    text = "scene table_org\npick(tomato_sauce_1) -> place(tomato_sauce_1, plate_1, relation=right_of)"
    result = check_text(text, "<t>")
    assert result.plan is None
    (d,) = json.loads(render_json(result.diagnostics))["diagnostics"]
    assert d["code"] == "L203" and d["line"] == 2
    assert text.splitlines()[1][d["column"] - 1 :].startswith("right_of")
    assert "`plate_1` stands 0.08 m from `bottom_drawer`'s cabinet" in d["message"]
    assert "`tomato_sauce_1` needs 0.11 m beside it" in d["message"]
    assert "`left_of`" in (d["help"] or "")
    assert check_text(text.replace("right_of", "left_of"), "<t>").plan is not None


def test_low_objects_in_the_way_and_a_plate_by_the_tables_edge_leave_room() -> None:
    """Placed on every seed tried: a bowl between the two stoves, a moka pot between a plate and the edge."""
    scene = load_scene(shipped_scene("cooking_prep"))
    assert no_room_beside(scene, "left_of", "black_bowl_1", "stove_2") is None
    assert no_room_beside(scene, "right_of", "moka_pot_2", "plate_2") is None
