"""Room beside fixed objects: the checker refuses a side relation where the table has no room for it."""

from __future__ import annotations

import pytest

from lilo_dsl import catalogue
from lilo_dsl.check import check_text
from lilo_dsl.scene import load_scene
from lilo_dsl.sides import no_room_beside
from lilo_dsl.worlds import shipped_scene

GRASPABLE = sorted(c for c, m in catalogue.MODELS.items() if "graspable" in m.kinds)


@pytest.mark.parametrize("name", ["kitchen_org", "table_org"])
def test_nothing_fits_right_of_a_drawer_by_the_tables_edge_and_everything_left_of_it(name: str) -> None:
    scene = load_scene(shipped_scene(name))
    for obj, o in scene.objects.items():
        if o.category not in GRASPABLE:
            continue
        assert no_room_beside(scene, "right_of", obj, "bottom_drawer") is not None, obj
        assert no_room_beside(scene, "left_of", obj, "bottom_drawer") is None, obj


def test_objects_that_can_move_and_the_stove_in_the_tables_middle_are_never_refused() -> None:
    scene = load_scene(shipped_scene("kitchen_org"))
    for target in ("plate_1", "basket_1", "black_bowl_1"):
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
