"""An object too tall to stand in a drawer as it closes, put in one that the program closes later, is let
go against a side wall and pushed over across the drawer: the spots, the push, when it happens, and end
to end, every tall graspable model put in and the drawer closed over it, over several layouts."""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import pytest

from runtime.embodied.release_spots import (
    LANE_SPARE_M,
    SPOT_GAP_M,
    SPOT_WALL_M,
    lane_free,
    lying_lane_spots,
    push_over,
)
from runtime.interaction.grasps import FINGER_OUT_M, FINGERTIP_BELOW_TCP_M
from runtime.sim.models import MODELS, model

# The cabinet's drawer, pulled out 20 cm: the part of its inner box out of the cabinet.
DRAWER = model("cabinet")
assert DRAWER.inner_box_m is not None
_open = DRAWER.open_inner_box(0.20)
assert _open is not None
OPEN_LO, OPEN_HI = np.asarray(_open[0]), np.asarray(_open[1])
MILK = np.array(model("milk").half_footprint_m)
MILK_H = model("milk").height_m


def test_the_cabinet_leaves_less_headroom_than_its_tallest_graspables_stand() -> None:
    assert DRAWER.headroom_m is not None
    assert 0.09 < DRAWER.headroom_m < model("alphabet_soup").height_m < MILK_H


def test_a_tall_carton_goes_against_a_side_wall_with_its_lane_across_the_drawer_free() -> None:
    spots = lying_lane_spots(OPEN_LO, OPEN_HI, MILK, MILK_H, [], prefer_xy_m=np.array([0.0, -1.0]))
    assert spots
    for spot in spots:
        along_wall = min(spot[1] - MILK[1] - OPEN_LO[1], OPEN_HI[1] - spot[1] - MILK[1])
        assert along_wall == pytest.approx(SPOT_WALL_M)
        assert OPEN_LO[0] + MILK[0] <= spot[0] <= OPEN_HI[0] - MILK[0]
        assert lane_free(spot, OPEN_LO, OPEN_HI, MILK, MILK_H, [])
    # The wall nearer the preferred point first (the push goes away from the robot's base).
    assert spots[0][1] < 0.0


def test_an_occupant_in_one_lane_sends_the_tall_object_to_the_other_wall_or_nowhere() -> None:
    low_wall_spot = np.array([0.0, OPEN_LO[1] + MILK[1] + SPOT_WALL_M, 0.0])
    bowl = (np.array([0.0, 0.02]), np.array([0.071, 0.071]))  # in the middle, across both lanes' x
    assert not lane_free(low_wall_spot, OPEN_LO, OPEN_HI, MILK, MILK_H, [bowl])
    for spot in lying_lane_spots(OPEN_LO, OPEN_HI, MILK, MILK_H, [bowl]):
        assert lane_free(spot, OPEN_LO, OPEN_HI, MILK, MILK_H, [bowl])
        assert abs(spot[0] - bowl[0][0]) >= MILK[0] + bowl[1][0] + SPOT_GAP_M - 1e-9
    # A drawer too narrow for it to lie across: no spot.
    narrow_hi = OPEN_HI.copy()
    narrow_hi[1] = OPEN_LO[1] + 2.0 * MILK[1] + MILK_H - 0.01
    assert lying_lane_spots(OPEN_LO, narrow_hi, MILK, MILK_H, []) == []


def test_the_push_comes_down_beside_the_wall_side_over_the_walls_and_crosses_past_the_far_side() -> None:
    (spot, *_) = lying_lane_spots(OPEN_LO, OPEN_HI, MILK, MILK_H, [])
    for height in (MILK_H, model("alphabet_soup").height_m):
        push = push_over(spot, OPEN_LO, OPEN_HI, MILK, height, FINGER_OUT_M, FINGERTIP_BELOW_TCP_M)
        start, end = push[:3], push[3:]
        toward = np.sign(end[1] - start[1])
        near_side = spot[1] - toward * MILK[1]
        assert toward * (near_side - (start[1] + toward * FINGER_OUT_M)) > 0.0  # the fingers clear its side
        assert start[2] - FINGERTIP_BELOW_TCP_M > OPEN_HI[2]  # the fingertips over the walls
        assert start[2] < OPEN_LO[2] + height  # below its top
        assert toward * (end[1] + toward * FINGER_OUT_M - (spot[1] + toward * MILK[1])) > 0.0
        lying_end = spot[1] + toward * (MILK[1] + height + LANE_SPARE_M)
        assert OPEN_LO[1] - 1e-9 <= lying_end <= OPEN_HI[1] + 1e-9
        assert start[0] == end[0] == spot[0] and start[2] == end[2]


TALL = sorted(
    c for c, m in MODELS.items() if DRAWER.headroom_m is not None and m.height_m > DRAWER.headroom_m - 0.003
)
"""The graspable models the checker lets a program put ``in`` a drawer that stand too tall for it."""


def test_the_tall_models_are_the_cans_cartons_and_pot_that_blocked_the_close() -> None:
    assert {"alphabet_soup", "ketchup", "milk", "moka_pot", "orange_juice"} <= set(TALL)


@pytest.mark.sim
@pytest.mark.parametrize("category", ["alphabet_soup", "ketchup", "milk", "moka_pot", "orange_juice"])
def test_a_tall_object_put_in_the_drawer_lets_it_close(category: str) -> None:
    # Standing, its top met the cabinet's front rail as the drawer closed: the soup can 2 mm over it
    # blocked the close, the cartons and the pot stood 4-7 cm over it (0 of 2 layouts closed but one
    # where the push happened to tip a carton over).
    from lilo_dsl.check import check_text
    from lilo_dsl.worlds import shipped_library
    from runtime.embodied import sim_backend
    from runtime.interaction.coverage import Cell, category_kinds, cell_scene
    from runtime.interpreter import Interpreter

    generated = cell_scene(Cell("place", category, "drawer", "in"), category_kinds())
    obj = generated.obj
    program = (
        f"goal in({obj}, bottom_drawer) and closed(bottom_drawer)\n"
        f"pick({obj}) -> place({obj}, bottom_drawer, relation=in) -> close(bottom_drawer)"
    )
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "scene.yaml"
        path.write_text(generated.manifest)
        checked = check_text(program, "<test>", scene_path=path, skills_path=shipped_library("libero"))
        assert checked.plan is not None, checked.diagnostics
        done = []
        for seed in (11601, 11602, 11603):
            backend, _timings, sim = sim_backend(path, seed=seed, plan=checked.plan)
            try:
                contract = Interpreter(checked.plan, backend, world_name="sim").run(seed=seed).contract()
            finally:
                sim.close()
            done.append(bool(contract["goal"]))
    assert sum(done) >= 2, done


def test_only_a_drawer_the_plan_closes_later_gets_the_push() -> None:
    from lilo_dsl.check import check_text
    from lilo_dsl.worlds import shipped_library
    from runtime.embodied.releases import closes_after
    from runtime.interaction.coverage import Cell, category_kinds, cell_scene

    generated = cell_scene(Cell("place", "milk", "drawer", "in"), category_kinds())
    o = generated.obj
    put = f"pick({o}) -> place({o}, bottom_drawer, relation=in)"
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "scene.yaml"
        path.write_text(generated.manifest)

        def plan(text: str):  # type: ignore[no-untyped-def]
            checked = check_text(text, "<test>", scene_path=path, skills_path=shipped_library("libero"))
            assert checked.plan is not None, checked.diagnostics
            return checked.plan

        assert closes_after(plan(f"{put} -> close(bottom_drawer)"), 2, "bottom_drawer")
        assert closes_after(plan(f"goal closed(bottom_drawer)\n{put}"), 2, "bottom_drawer")
        assert not closes_after(plan(f"{put} -> pick({o})"), 2, "bottom_drawer")
        assert not closes_after(plan(f"goal not closed(bottom_drawer)\n{put}"), 2, "bottom_drawer")
        assert not closes_after(
            plan(f"close(bottom_drawer) -> open(bottom_drawer) -> {put}"), 4, "bottom_drawer"
        )
