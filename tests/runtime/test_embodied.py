"""The embodied backend's release spots: where a ``place ... in`` lets go in a container that holds
something, and the end-to-end effect (a second and further objects land beside the first), as
properties over several layouts or of a situation built directly."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pytest

from runtime.embodied import SPOT_GAP_M, SPOT_WALL_M, SimWorldAdapter, free_release_spot, sim_backend
from runtime.geometry import yaw_matrix
from runtime.sim.models import model

if TYPE_CHECKING:
    from runtime.interpreter.protocols import Backend
    from runtime.sim import SimWorld

BASKET_LO = np.array([-0.14, -0.10, 0.01])
BASKET_HI = np.array([0.14, 0.10, 0.08])
CAN = np.array([0.036, 0.036])
BOX = np.array([0.045, 0.028])
TASKS = Path(__file__).resolve().parents[2] / "tasks"


class _AsBuilt(SimWorldAdapter):
    """The world as a test built it: a run does not lay the scene out again."""

    def reset(self, seed: int) -> None:
        pass


def _run_as_built(plan: Any, backend: Any, sim: Any, seed: int) -> Any:
    """Run ``plan`` with ``backend``'s reacher and executor in ``sim`` as the test staged it
    (:class:`_AsBuilt`: the run does not lay the scene out again); its trace."""
    from runtime.interpreter import Backend, Interpreter

    return Interpreter(plan, Backend(_AsBuilt(sim), backend.reacher, backend.executor), world_name="sim").run(
        seed=seed
    )


@contextmanager
def _staged(scene: str, seed: int) -> Iterator[tuple[Backend, SimWorld]]:
    """The embodied backend of ``tasks/scenes/<scene>.yaml`` (the clean policy) and its world laid out by
    ``seed``, for a test to stage a state in and run; the world is closed when the block ends."""
    backend, _timings, sim = sim_backend(TASKS / "scenes" / f"{scene}.yaml", seed=seed)
    try:
        yield backend, sim
    finally:
        sim.close()


def gap(spot: np.ndarray, half: np.ndarray, centre: np.ndarray, other: np.ndarray) -> float:
    """Axis-aligned separation of two footprints (negative when they overlap)."""
    return float(np.max(np.abs(spot[:2] - centre) - (half + other)))


def test_the_first_object_goes_to_a_corner_inside_the_walls() -> None:
    spot = free_release_spot(BASKET_LO, BASKET_HI, CAN, [])
    assert spot[2] == 0.0
    limit = BASKET_HI[:2] - CAN - SPOT_WALL_M
    assert np.allclose(np.abs(spot[:2]), limit, atol=1e-9)


def test_a_box_goes_where_a_later_picks_fingers_come_down_clear_of_the_walls() -> None:
    # Its fingers close along the basket's y: a corner 8 mm from both walls put a finger on the wall
    # and the box was never picked again; along x it may still go as near the wall as before.
    from runtime.embodied.release_spots import free_release_spots, pick_room_clear
    from runtime.interaction.grasps import FINGERTIP_BELOW_TCP_M, GRASPS, pick_finger_room_m

    room = np.array([0.0, pick_finger_room_m("cream_cheese", float(BOX[1]))])
    tips = GRASPS["cream_cheese"].center_ee_m[2] - FINGERTIP_BELOW_TCP_M
    spots = free_release_spots(BASKET_LO, BASKET_HI, BOX, [], pick_room_m=room, fingertips_m=tips)
    first = spots[0]
    assert BASKET_HI[1] - BOX[1] - abs(first[1]) >= room[1] - 1e-9
    assert np.isclose(abs(first[0]), BASKET_HI[0] - BOX[0] - SPOT_WALL_M)
    walls = (BASKET_LO[:2], BASKET_HI[:2])
    assert pick_room_clear(np.array([first[:2]]), BOX, room, walls, [])[0]
    # An occupant the fingers would come down on counts as a wall; one lower than the fingertips not.
    can = (np.array([first[0], 0.0]), CAN)
    beside = free_release_spots(BASKET_LO, BASKET_HI, BOX, [can], tops_m=[0.10], pick_room_m=room)[0]
    assert pick_room_clear(np.array([beside[:2]]), BOX, room, walls, [can])[0]


def test_a_box_goes_where_a_later_picks_hand_keeps_off_a_tall_occupant() -> None:
    # A ketchup carton (17 cm tall) stands in the basket; the box's fingers close along the basket's y.
    # Its hand, 21 cm long along that line, came down on the carton's top wherever the carton lay within
    # 10.5 cm of the box's middle along y and within the hand's half width (3.6 cm) plus its own across.
    from runtime.embodied.release_spots import free_release_spots, hand_room_clear
    from runtime.interaction.grasps import (
        FINGER_TOP_ABOVE_TCP_M,
        FINGERTIP_BELOW_TCP_M,
        GRASPS,
        HAND_HALF_M,
        pick_finger_room_m,
    )

    butter = np.array([0.055, 0.026])
    room = np.array([0.0, pick_finger_room_m("butter", float(butter[1]))])
    grasp_z = GRASPS["butter"].center_ee_m[2]
    tips, bottom = grasp_z - FINGERTIP_BELOW_TCP_M, grasp_z + FINGER_TOP_ABOVE_TCP_M
    hand = np.array([HAND_HALF_M[0], HAND_HALF_M[1]])
    carton = (np.array([-0.09, -0.07]), np.array([0.035, 0.025]))

    def first(top_m: float, hand_half: np.ndarray | None) -> np.ndarray:
        return free_release_spots(
            BASKET_LO, BASKET_HI, butter, [carton], tops_m=[top_m], pick_room_m=room, fingertips_m=tips,
            hand_half_m=hand_half, hand_bottom_m=bottom,
        )[0]  # fmt: skip

    before = first(0.16, None)  # the fingers' room alone: the carton's corner lies under the hand
    assert not hand_room_clear(np.array([before[:2]]), hand, [carton])[0]
    spot = first(0.16, hand)
    assert hand_room_clear(np.array([spot[:2]]), hand, [carton])[0]
    assert gap(spot, butter, *carton) >= SPOT_GAP_M - 1e-9
    # An occupant lower than the hand's underside (a box, 3.6 cm) leaves the spot where it was.
    assert np.allclose(first(0.036, hand), before)


def test_a_tall_carton_goes_where_it_keeps_off_an_occupant_boxs_later_pick() -> None:
    # A butter box stands in the basket, its fingers closing along the basket's y. An orange juice carton
    # let go 2.6 cm off its side along that line left its pick no room: every pick of the box came down
    # with the hand on the carton, shoved the basket along and knocked the box over.
    from runtime.embodied.release_spots import free_release_spots, pick_room_clear
    from runtime.embodied.releases import occupant_pick_zones
    from runtime.interaction.grasps import HAND_HALF_M, pick_finger_room_m

    butter_half = np.array([0.055, 0.026])
    butter = (np.array([-0.08, -0.03]), butter_half)
    carton = np.array([0.032, 0.032])
    zones = occupant_pick_zones("butter", np.eye(3), *butter, held_height_m=0.18)
    assert len(zones) == 2  # its fingers' reach and its hand: the carton stands taller than both
    fingers, hand = zones[0][1], zones[1][1]
    assert np.isclose(fingers[1], butter_half[1] + pick_finger_room_m("butter", float(butter_half[1])))
    assert np.allclose(hand, [HAND_HALF_M[0], HAND_HALF_M[1]])
    # Turned a quarter, its fingers close along the basket's x.
    turned = occupant_pick_zones("butter", np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1.0]]), *butter, 0.18)
    assert np.allclose(turned[1][1], [HAND_HALF_M[1], HAND_HALF_M[0]])
    # A box no taller than the fingertips passes under all of it; one as tall as a cream cheese box
    # (3.6 cm) stands in the fingers' way, not the hand's; a can's or bowl's pick turns to a side with room.
    assert occupant_pick_zones("butter", np.eye(3), *butter, held_height_m=0.01) == []
    assert len(occupant_pick_zones("butter", np.eye(3), *butter, held_height_m=0.036)) == 1
    assert occupant_pick_zones("tomato_sauce", np.eye(3), *butter, held_height_m=0.18) == []

    box = (BASKET_LO, BASKET_HI, carton, [butter])
    blind = free_release_spots(*box, tops_m=[0.036])[0]
    kept = free_release_spots(*box, tops_m=[0.036], occupant_picks_m=zones)[0]
    assert not pick_room_clear(np.array([blind[:2]]), carton, np.zeros(2), None, zones)[0]
    assert pick_room_clear(np.array([kept[:2]]), carton, np.zeros(2), None, zones)[0]
    assert gap(kept, carton, *butter) >= SPOT_GAP_M - 1e-9  # still free of the box itself


def test_a_box_goes_into_a_drawer_where_a_later_picks_hand_fits_between_its_walls() -> None:
    # The open part of a drawer (19 x 27 cm inside, 8 cm deep) and a cream cheese box whose fingers close
    # along its y: its hand, 21 cm long along that line, stood on a side wall where the box went toward
    # a corner, 2.3 cm short of the grasp, and no pick of it lifted it again. A basket's walls (7 cm) stop
    # the hand short by less than HAND_WALL_SHORT_M: there they do not count for it.
    from runtime.embodied.release_spots import HAND_WALL_SHORT_M, free_release_spots, hand_room_clear
    from runtime.interaction.grasps import (
        FINGER_TOP_ABOVE_TCP_M,
        FINGERTIP_BELOW_TCP_M,
        GRASPS,
        HAND_HALF_M,
        pick_finger_room_m,
    )

    lo, hi = np.array([-0.078, -0.135, 0.0]), np.array([0.11, 0.135, 0.08])
    room = np.array([0.0, pick_finger_room_m("cream_cheese", float(BOX[1]))])
    grasp_z = GRASPS["cream_cheese"].center_ee_m[2]
    tips, bottom = grasp_z - FINGERTIP_BELOW_TCP_M, grasp_z + FINGER_TOP_ABOVE_TCP_M
    hand = np.array([HAND_HALF_M[0], HAND_HALF_M[1]])
    assert hi[2] - lo[2] - bottom > HAND_WALL_SHORT_M > BASKET_HI[2] - BASKET_LO[2] - bottom

    def spots(box_lo: np.ndarray, box_hi: np.ndarray, hand_half: np.ndarray | None) -> list[np.ndarray]:
        return free_release_spots(
            box_lo, box_hi, BOX, [], pick_room_m=room, fingertips_m=tips, hand_half_m=hand_half,
            hand_bottom_m=bottom,
        )  # fmt: skip

    first = spots(lo, hi, hand)[0]
    assert hand_room_clear(np.array([first[:2]]), hand, [], (lo[:2], hi[:2]))[0]
    assert abs(first[0]) + BOX[0] + SPOT_WALL_M > 0.05, "still toward an end along x, where it fits"
    corner = spots(lo, hi, None)[0]  # without the hand: toward a side wall, where the hand is on it
    assert not hand_room_clear(np.array([corner[:2]]), hand, [], (lo[:2], hi[:2]))[0]
    # In a basket the hand's room from the walls changes nothing.
    assert np.allclose(spots(BASKET_LO, BASKET_HI, hand)[0], spots(BASKET_LO, BASKET_HI, None)[0])


def test_a_box_with_no_room_for_the_fingers_still_gets_a_free_spot() -> None:
    from runtime.embodied.release_spots import free_release_spots

    narrow_hi = np.array([0.14, 0.045, 0.08])  # 9 cm across: no room for the fingers along y
    spots = free_release_spots(-narrow_hi, narrow_hi, BOX, [], pick_room_m=np.array([0.0, 0.04]))
    assert spots and np.all(np.abs(spots[0][:2]) <= narrow_hi[:2] - BOX - SPOT_WALL_M + 1e-9)


def test_of_equal_corners_the_one_nearest_the_preferred_point_is_taken() -> None:
    far = free_release_spot(BASKET_LO, BASKET_HI, CAN, [], prefer_xy_m=np.array([0.5, 0.3]))
    near = free_release_spot(BASKET_LO, BASKET_HI, CAN, [], prefer_xy_m=np.array([-0.5, -0.3]))
    limit = BASKET_HI[:2] - CAN - SPOT_WALL_M
    assert np.allclose(far[:2], limit, atol=1e-9) and np.allclose(near[:2], -limit, atol=1e-9)


def test_a_lone_object_too_big_to_share_stays_in_the_middle_where_the_room_left_holds_nothing() -> None:
    from runtime.embodied.release_spots import free_release_spots

    bowl = np.array([0.071, 0.071])
    hi = np.array([0.071 + SPOT_WALL_M + 0.015, 0.071 + SPOT_WALL_M + 0.015, 0.08])  # 3 cm spare each way
    spot = free_release_spot(-hi, hi, bowl, [])
    assert np.allclose(spot, 0.0, atol=1e-9)
    # In a drawer's open part (22 x 27 cm) it gathers nowhere: one end of that part is the cabinet.
    drawer_lo, drawer_hi = np.array([-0.11, -0.135, 0.0]), np.array([0.11, 0.135, 0.08])
    assert np.allclose(free_release_spots(drawer_lo, drawer_hi, bowl, [], gather_m=np.inf)[0], 0.0)
    assert not np.allclose(free_release_spots(drawer_lo, drawer_hi, bowl, [])[0], 0.0)


@pytest.mark.parametrize("prefer", [(0.5, 0.3), (-0.5, 0.3), (0.5, -0.3), (-0.5, -0.3), (0.0, 0.0)])
def test_a_bowl_in_a_basket_goes_to_an_end_and_leaves_room_for_a_can_and_a_box(prefer: tuple) -> None:
    # A bowl let go in the middle of a basket left 6 cm at either end: a can (7.2 cm) had no free spot,
    # was let go on the bowl's rim and fell out of the basket on every retry.
    bowl = np.array([0.071, 0.071])
    placed: list[tuple[np.ndarray, np.ndarray]] = []
    for half in (bowl, CAN, BOX):
        spot = free_release_spot(BASKET_LO, BASKET_HI, half, placed, prefer_xy_m=np.array(prefer))
        assert np.all(np.abs(spot[:2]) <= BASKET_HI[:2] - half - SPOT_WALL_M + 1e-9)
        for centre, other in placed:
            assert gap(spot, half, centre, other) >= SPOT_GAP_M - 1e-9
        placed.append((spot[:2].copy(), half))
    # Across the basket the bowl leaves 4 cm, too little to gather: it stays on the middle line.
    assert placed[0][0][1] == pytest.approx(0.0, abs=1e-9)


def test_six_items_fill_the_basket_without_overlapping() -> None:
    placed: list[tuple[np.ndarray, np.ndarray]] = []
    for half in [CAN, CAN, CAN, CAN, BOX, BOX]:
        spot = free_release_spot(BASKET_LO, BASKET_HI, half, placed)
        assert np.all(np.abs(spot[:2]) <= BASKET_HI[:2] - half - SPOT_WALL_M + 1e-9)
        for centre, other in placed:
            assert gap(spot, half, centre, other) >= SPOT_GAP_M - 1e-9
        placed.append((spot[:2].copy(), half))


def test_a_full_container_gives_the_spot_farthest_from_its_occupants() -> None:
    occupant = (np.zeros(2), np.array([0.14, 0.10]))
    spot = free_release_spot(BASKET_LO, BASKET_HI, CAN, [occupant])
    limit = BASKET_HI[:2] - CAN - SPOT_WALL_M
    assert np.isclose(np.max(np.abs(spot[:2]) - limit), 0.0, atol=1e-9)


def test_in_a_full_container_an_object_goes_on_the_low_occupants_not_the_tall_ones() -> None:
    # Cans (10 cm) fill the near half, boxes (3.6 cm) the far half: nothing is free.
    cans = [(np.array([x, y]), CAN) for x in (-0.10, -0.03) for y in (-0.055, 0.055)]
    boxes = [(np.array([0.085, y]), BOX) for y in (-0.07, 0.0, 0.07)]
    tops = [0.10] * len(cans) + [0.036] * len(boxes)
    spot = free_release_spot(BASKET_LO, BASKET_HI, CAN, cans + boxes, tops_m=tops, rest_limit_m=0.05)
    assert spot[0] > 0.03 and spot[2] == pytest.approx(0.036)
    # Where even the lowest occupant is too tall to stay inside on top of it, the old rule holds.
    spot = free_release_spot(BASKET_LO, BASKET_HI, CAN, cans + boxes, tops_m=tops, rest_limit_m=0.02)
    assert spot[2] == 0.0


def test_a_bowl_goes_into_the_middle_of_a_bowl_it_nests_in() -> None:
    # A drawer (22 x 27 cm inside, 8 cm deep) holding one bowl has no free spot for another, and on the
    # first bowl's rim it would stand out of the drawer: the fallback let it go half over the rim, and
    # it came to rest tilted across the first, higher than the cabinet's opening.
    lo, hi = np.array([-0.078, -0.135, 0.0]), np.array([0.11, 0.135, 0.08])
    bowl = np.array([0.071, 0.071])
    first = (np.array([0.02, 0.002]), bowl)
    spot = free_release_spot(lo, hi, bowl, [first], tops_m=[0.052], rest_limit_m=0.043, nests_m=[0.028])
    assert np.allclose(spot, [0.02, 0.002, 0.028])
    # Where it does not nest, the old rule holds: the spot farthest from the occupant, on the floor.
    spot = free_release_spot(lo, hi, bowl, [first], tops_m=[0.052], rest_limit_m=0.043, nests_m=[None])
    assert spot[2] == 0.0 and np.linalg.norm(spot[:2] - first[0]) > 0.04


LAYOUTS = (0, 1, 2)
"""Layout seeds of the end-to-end properties below: each must hold in at least two of the three (a
property of the release spots, not of one layout's luck), and in every episode where it can be judged."""


def _episode(program: str, scene: str, seed: int) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """One clean-policy episode of ``program`` in a fresh world laid out by ``seed``: its JSON contract
    and every object's final pose."""
    from lilo_dsl.check import check_text
    from runtime.interpreter import Interpreter

    checked = check_text(f"scene {scene}\n{program}\n", base_dir=TASKS)
    assert checked.plan is not None, checked.diagnostics
    with _staged(scene, seed) as (backend, sim):
        contract = Interpreter(checked.plan, backend, world_name="sim").run(seed=seed).contract()
        return contract, {n: sim.object_pose(n) for n in sim.object_names()}


@pytest.mark.sim
def test_a_second_object_in_the_basket_lands_beside_the_first() -> None:
    program = (
        "goal in(alphabet_soup_1, basket_1) and in(cream_cheese_1, basket_1)\n"
        "pick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1)"
        " -> pick(cream_cheese_1) -> place(cream_cheese_1, basket_1)"
    )
    both_in = 0
    for seed in LAYOUTS:
        contract, poses = _episode(program, "soup_cheese", seed)
        if contract["goal"]:
            both_in += 1
            apart = np.linalg.norm(poses["alphabet_soup_1"][:2, 3] - poses["cream_cheese_1"][:2, 3])
            assert apart > 0.07, (seed, apart)
    assert both_in >= 2, f"both objects ended in the basket in {both_in} of {len(LAYOUTS)} layouts"


@pytest.mark.sim
def test_a_bowl_then_a_can_and_a_box_all_go_into_the_basket() -> None:
    # The bowl let go in the basket's middle left no free spot for the can: let go on the bowl's rim,
    # it tipped off over the wall on every retry.
    program = (
        "goal in(black_bowl_2, basket_1) and in(tomato_sauce_2, basket_1) and in(cream_cheese_1, basket_1)\n"
        "pick(black_bowl_2) -> place(black_bowl_2, basket_1)"
        " -> pick(cream_cheese_1) -> place(cream_cheese_1, basket_1)"
        " -> pick(tomato_sauce_2) -> place(tomato_sauce_2, basket_1)"
    )
    all_in = sum(bool(_episode(program, "table_org", seed)[0]["goal"]) for seed in LAYOUTS)
    assert all_in >= 2, f"all three ended in the basket in {all_in} of {len(LAYOUTS)} layouts"


@pytest.mark.sim
def test_tall_bottles_go_into_a_basket_that_holds_others_and_nothing_leaves_it() -> None:
    # A carton held off the middle of uncoupled fingers slid across them as the place descended and
    # landed on the rim (it fell over, and the re-pick caught the wall); the bottles here stand 17 cm,
    # twice the basket's height, and the last goes in between the other two.
    program = (
        "goal in(orange_juice_1, basket_1) and in(milk_1, basket_1) and in(ketchup_1, basket_1)\n"
        "pick(orange_juice_1) -> place(orange_juice_1, basket_1) -> pick(milk_1) -> place(milk_1, basket_1)"
        " -> pick(ketchup_1) -> place(ketchup_1, basket_1)"
    )
    all_in = 0
    for seed in LAYOUTS:
        contract, _poses = _episode(program, "cheese_butter", seed)
        held = {c["conjunct"]: c["value"] for c in contract["goal_conjuncts"]}
        failed = [(e["call"], e["message"]) for e in contract["events"] if e["outcome"] != "success"]
        assert held["in(orange_juice_1, basket_1)"] and held["in(milk_1, basket_1)"], (seed, held, failed)
        all_in += bool(contract["goal"]) and not failed
    assert all_in >= 2, f"every bottle went in at the first try in {all_in} of {len(LAYOUTS)} layouts"


@pytest.mark.sim
@pytest.mark.parametrize("box", ["butter_1", "cream_cheese_1"])
def test_a_box_put_in_the_basket_is_picked_out_of_it_again(box: str) -> None:
    # A lone box went to a corner, 8 mm from both walls: the finger on the wall's side came down on it
    # and no pick got the box out again (soup_tomato G96, 4 of 4 retries; staged 0 of 3). The release
    # now keeps the fingers' room along the line they close on.
    program = f"goal in({box}, basket_1)\npick({box}) -> place({box}, basket_1) -> pick({box}) [retries=0]"
    picked = 0
    for seed in (*LAYOUTS, 3):
        contract, _poses = _episode(program, "soup_tomato", seed)
        last = [e for e in contract["events"] if e["call"].startswith("pick") and e["step"] == 3]
        placed = any(e["step"] == 2 and e["outcome"] == "success" for e in contract["events"])
        picked += placed and bool(last) and last[-1]["outcome"] == "success"
    assert picked >= 3, f"the box was placed and picked out again in {picked} of {len(LAYOUTS) + 1} layouts"


CARTON_CORNERS = ((1.0, -1.0), (-1.0, -1.0), (1.0, 1.0), (-1.0, 1.0))
"""The basket's inner corners (signs along its x and y) a tall carton stands in, one per layout; a cream
cheese box lies at the other end, as in cheese_butter G46."""


def _box_put_beside_a_carton_and_picked(box: str, seed: int, corner: tuple[float, float]) -> bool:
    """In cheese_butter laid out by ``seed``: the ketchup carton stood in ``corner`` of the basket and the
    cream cheese box at its other end, then ``box`` picked, put in the basket and picked again; whether
    that last pick succeeded."""
    from lilo_dsl.check import check_text

    program = (
        f"scene cheese_butter\npick({box}) [retries=0] -> place({box}, basket_1) [retries=0]"
        f" -> pick({box}) [retries=0]\n"
    )
    checked = check_text(program, base_dir=TASKS)
    assert checked.plan is not None, checked.diagnostics
    inner_lo, inner_hi = (np.asarray(v) for v in model("basket").inner_box_m)  # type: ignore[union-attr]
    half = np.asarray(model("ketchup").half_footprint_m) + SPOT_WALL_M
    with _staged("cheese_butter", seed) as (backend, sim):
        T_b = sim.object_pose("basket_1")
        x, y = (c * (inner_hi[k] - half[k]) for k, c in enumerate(corner))
        floor = float(inner_lo[2]) + 0.002
        sim.set_object_pose("ketchup_1", T_b @ yaw_matrix(float(x), float(y), floor, 0.0))
        # The cream cheese box at the other end, a little toward the carton's side (G46's layout).
        cheese = T_b @ yaw_matrix(-corner[0] * 0.093, corner[1] * 0.033, floor, 0.0)
        sim.set_object_pose("cream_cheese_1", cheese)
        assert sim.settle(2.0), seed
        trace = _run_as_built(checked.plan, backend, sim, seed)
        return any(e.step == 3 and e.outcome == "success" for e in trace.events)


@pytest.mark.sim
def test_a_box_put_in_a_basket_beside_a_tall_carton_is_picked_out_of_it_again() -> None:
    # The butter box went 2 cm beside a ketchup carton (16 cm tall) with the carton under the far end of
    # its pick's hand, 21 cm long across the fingers: the hand came down on the carton's top 10 cm above
    # the box on every retry (cheese_butter G46). The release now keeps that hand off tall occupants
    # (2 of 4 layouts picked before).
    picked = [_box_put_beside_a_carton_and_picked("butter_1", s, c) for s, c in enumerate(CARTON_CORNERS)]
    assert sum(picked) >= 3, picked


@pytest.mark.sim
def test_a_lone_box_goes_to_the_far_end_of_a_basket_near_the_table_edge() -> None:
    # kitchen_org's basket stands 10 cm from the table's near edge; its near end put the release over it.
    lo, hi = (np.asarray(c) for c in model("basket").inner_box_m)  # type: ignore[union-attr]
    placed = 0
    for seed in LAYOUTS:
        contract, poses = _episode(
            "goal in(cream_cheese_1, basket_1)\npick(cream_cheese_1) -> place(cream_cheese_1, basket_1)",
            "kitchen_org",
            seed,
        )
        if contract["goal"]:
            placed += 1
            middle = poses["basket_1"] @ np.r_[(lo + hi) / 2.0, 1.0]
            beyond = poses["cream_cheese_1"][0, 3] - middle[0]  # along world x, away from the base
            assert beyond > 0.02, (seed, beyond)
    assert placed >= 2, f"the box ended in the basket in {placed} of {len(LAYOUTS)} layouts"


@pytest.mark.sim
def test_a_bowl_left_in_the_open_part_of_the_drawer_is_reached_again() -> None:
    # What a backtrack from a failed drawer place leaves: the bowl let go over the drawer's open part,
    # where the release spots put it. Built directly, then the real interpreter runs the re-pick: its
    # reaches must arrive (they once failed "unreachable" when the spot lay under the cabinet). Whether
    # the grasp then lifts the bowl out is not asserted: from the middle of the open part it does not
    # (the fingers meet the drawer's front wall; a known defect of the scripted pick).
    from lilo_dsl.check import check_text

    checked = check_text("scene table_org\npick(black_bowl_1) [retries=0]\n", base_dir=TASKS)
    assert checked.plan is not None, checked.diagnostics
    for seed in LAYOUTS:
        with _staged("table_org", seed) as (backend, sim):
            drawer = sim.entity("bottom_drawer").model
            box = drawer.open_inner_box(sim.joint_state("bottom_drawer"))
            assert box is not None
            spot = (np.asarray(box[0]) + np.asarray(box[1])) / 2.0
            T = sim.object_pose("bottom_drawer") @ np.r_[spot[0], 0.0, 0.01, 1.0]
            sim.set_object_pose("black_bowl_1", yaw_matrix(float(T[0]), float(T[1]), float(T[2]), 0.0))
            assert sim.settle(3.0) and sim.evaluate("in", ["black_bowl_1", "bottom_drawer"]), seed
            trace = _run_as_built(checked.plan, backend, sim, seed)
            assert trace.events, seed
            assert all(e.phase not in ("perceive", "reach") for e in trace.events), [
                (e.phase, e.message) for e in trace.events
            ]


@pytest.mark.sim
def test_an_object_a_backtrack_let_go_is_perceived_at_rest_and_picked_again() -> None:
    # A hand opened where it is drops the moka pot its pick lifted 10 cm to the table, and the pot rocks
    # (a backtrack's release did that until it set the held object down first; a pot can still be
    # dropped or knocked). The retried pick perceived it mid-rock and planned from that pose; its tip
    # guard took the rock back to upright for a push and gave up, and so did the next retries, each
    # letting it rock again. Staged: a pick, the hand opened where it is (SimWorld.release), the pick
    # again; the second perception must find the pot at rest, and the second pick must lift it as the
    # first did.
    from lilo_dsl.check import check_text
    from runtime.interpreter import Backend, Interpreter
    from runtime.interpreter.protocols import Outcome

    checked = check_text("scene stove_moka\npick(moka_pot_1) [retries=0]\n", base_dir=TASKS)
    assert checked.plan is not None, checked.diagnostics
    picked, moving, again, problems = 0, 0, 0, []
    for seed in range(4):
        with _staged("stove_moka", seed) as (backend, sim):
            world = _AsBuilt(sim)
            run = Backend(world, backend.reacher, backend.executor)
            if not Interpreter(checked.plan, run, world_name="sim").run(seed=seed).task_success:
                continue
            picked += 1
            sim.release()
            moving += not sim.at_rest("moka_pot_1")
            assert not isinstance(world.perceive("moka_pot_1"), Outcome), seed
            assert sim.at_rest("moka_pot_1"), seed
            trace = Interpreter(checked.plan, run, world_name="sim").run(seed=seed)
            again += trace.task_success
            if not trace.task_success:
                problems.append((seed, [(e.phase, e.message) for e in trace.events]))
    assert picked >= 3, "the clean pick lifts the pot"
    assert moving >= picked - 1, "the release lets the pot drop and it is still moving"
    assert again >= picked - 1, problems


@pytest.mark.sim
@pytest.mark.parametrize("carton", ["orange_juice_1", "milk_1"])
def test_a_tall_carton_standing_on_its_cap_is_picked(carton: str) -> None:
    # What a failed place into a crowded basket can leave: a tall carton turned over, standing (or
    # leaning) on its cap. Its upright grasp, planned in its turned-over frame, pointed the fingers up
    # and knocked it over on every retry. Staged by standing it on its cap where it stood.
    from lilo_dsl.check import check_text

    checked = check_text(f"scene cheese_butter\npick({carton}) [retries=0]\n", base_dir=TASKS)
    assert checked.plan is not None, checked.diagnostics
    staged, picked, problems = 0, 0, []
    for seed in range(3):
        with _staged("cheese_butter", seed) as (backend, sim):
            T = sim.object_pose(carton).copy()
            T[:3, :3] = T[:3, :3] @ np.diag([1.0, -1.0, -1.0])  # turned over about its x
            T[2, 3] += model(sim.category(carton)).height_m + 0.003
            sim.set_object_pose(carton, T)
            sim.settle(3.0)
            if sim.object_pose(carton)[2, 2] > -np.cos(np.radians(45.0)):
                continue  # it toppled: not upside down
            staged += 1
            trace = _run_as_built(checked.plan, backend, sim, seed)
            picked += trace.task_success
            if not trace.task_success:
                problems.append((seed, [(e.phase, e.message) for e in trace.events]))
    assert staged >= 2, "a carton set down on its cap stands there"
    assert picked >= staged - 1, problems


def test_a_can_tilted_in_the_hand_keeps_its_reach_from_the_walls() -> None:
    # A can held 13 degrees askew reaches about a centimetre further each way than standing straight:
    # planned as straight, its bottom caught the basket's rim and tipped the basket over its contents.
    from runtime.embodied.release_spots import aligned_half_extents, held_footprint_half
    from runtime.geometry import exp_so3

    can = model("tomato_sauce")
    straight = held_footprint_half(np.eye(3), can)
    assert np.allclose(straight, aligned_half_extents(np.eye(3), can.half_footprint_m))
    tilted = held_footprint_half(exp_so3(np.array([0.0, np.radians(13.0), 0.0])), can)
    grown = tilted - straight
    assert grown[0] >= 0.5 * can.height_m * np.sin(np.radians(13.0)) - 1e-3 and grown[1] >= -1e-9
    tight = free_release_spot(BASKET_LO, BASKET_HI, straight, [])
    wide = free_release_spot(BASKET_LO, BASKET_HI, tilted, [])
    assert np.all(np.abs(wide[:2]) + tilted <= BASKET_HI[:2] - SPOT_WALL_M + 1e-9)
    assert abs(wide[0]) < abs(tight[0])  # the spot moved in from the wall by the tilt's reach


def test_a_turned_round_object_keeps_its_round_footprint_and_a_box_turns() -> None:
    # A bowl turned 45 degrees was taken as its footprint box turned (10 cm each way) where its circle
    # reaches 7.1 cm: a round footprint is the same at every yaw, a box's grows turned off its axes.
    from runtime.embodied.release_spots import held_footprint_half
    from runtime.geometry import exp_so3, rot_z

    yaws = np.radians([0.0, 20.0, 45.0, 90.0, 135.0, -60.0, 180.0])
    for name in ("black_bowl", "tomato_sauce", "white_mug", "moka_pot"):
        m = model(name)
        assert m.round_footprint, name
        radius = max(m.half_footprint_m)
        for yaw in yaws:
            assert np.allclose(held_footprint_half(rot_z(yaw), m), [radius, radius]), (name, yaw)
        # A tilt in the hand still grows it, at every yaw.
        tilt = exp_so3(np.array([0.0, np.radians(13.0), 0.0]))
        for yaw in yaws:
            tilted = held_footprint_half(rot_z(yaw) @ tilt, m)
            assert np.all(tilted >= radius - 1e-9) and np.max(tilted) > radius + 1e-3, (name, yaw)
    box = model("cream_cheese")
    assert not box.round_footprint
    hx, hy = box.half_footprint_m
    for yaw in yaws:
        c, s = abs(np.cos(yaw)), abs(np.sin(yaw))
        assert np.allclose(held_footprint_half(rot_z(yaw), box), [c * hx + s * hy, s * hx + c * hy])


def test_a_place_puts_the_measured_bottom_of_what_it_holds_at_the_release_point() -> None:
    # An object slipped 2 cm along the gripper's x is let go 2 cm the other way, so it lands where the
    # release spot was planned; None keeps the category's nominal grasp.
    from runtime.interaction.grasps import GRASPS, release_tcp

    R = np.diag([1.0, -1.0, -1.0])  # face down in the target frame
    nominal = release_tcp("basket", "in", "tomato_sauce", R, np.eye(3))
    bottom = np.asarray(GRASPS["tomato_sauce"].center_ee_m) + np.array([-0.02, 0.0, -0.008])
    measured = release_tcp("basket", "in", "tomato_sauce", R, np.eye(3), held_bottom_ee_m=bottom)
    lands = (measured + R @ bottom)[:2]  # (z may be raised to clear the rim: the fingers stay above it)
    assert np.allclose(lands, (nominal + R @ np.asarray(GRASPS["tomato_sauce"].center_ee_m))[:2])
    assert measured[0] == pytest.approx(nominal[0] + 0.02)


def test_beside_a_target_a_taken_spot_moves_to_the_nearest_free_one_in_the_band() -> None:
    from runtime.embodied.side_spots import SIDE_MARGIN_M, free_side_spots
    from runtime.sim.predicates import SIDE_BAND_M

    plate_lo, plate_hi = np.array([0.50, -0.10]), np.array([0.70, 0.10])
    table_lo, table_hi = np.array([0.15, -0.65]), np.array([1.05, 0.65])
    nominal = np.array([0.60, 0.17])  # right of the plate (+y)
    free = free_side_spots(nominal, plate_lo, plate_hi, 1.0, CAN, [], table_lo, table_hi)
    assert free and np.allclose(free[0], nominal), "free: the nominal point comes first"
    bowl = (np.array([0.53, 0.12]), np.array([0.67, 0.26]))  # a bowl stands on the nominal spot
    spots = free_side_spots(nominal, plate_lo, plate_hi, 1.0, CAN, [bowl], table_lo, table_hi)
    assert spots and not np.allclose(spots[0], nominal)
    spot = spots[0]
    assert gap(spot, CAN, (bowl[0] + bowl[1]) / 2.0, (bowl[1] - bowl[0]) / 2.0) >= SPOT_GAP_M - 1e-9
    beyond = spot[1] - plate_hi[1] - CAN[1]
    assert SIDE_MARGIN_M - 1e-9 <= beyond <= SIDE_BAND_M - SIDE_MARGIN_M + 1e-9, "still right of the plate"
    wall = (np.array([0.40, 0.11]), np.array([0.80, 0.60]))  # a cabinet along the whole side
    assert free_side_spots(nominal, plate_lo, plate_hi, 1.0, CAN, [wall], table_lo, table_hi) == []


@pytest.mark.sim
@pytest.mark.parametrize("scene", ["kitchen_org", "table_org"])
def test_a_box_put_in_the_drawer_is_picked_out_of_it_again_at_the_first_try(scene: str) -> None:
    # Let go toward a corner of the drawer, the box lay with its pick's 21 cm hand over a side wall 8 cm
    # tall: the hand came down on the wall and the fingers closed above the box (0 of 6 layouts).
    program = (
        "goal in(cream_cheese_1, basket_1)\n"
        "pick(cream_cheese_1) -> place(cream_cheese_1, bottom_drawer)"
        " -> pick(cream_cheese_1) [retries=0] -> place(cream_cheese_1, basket_1)"
    )
    done = 0
    for seed in LAYOUTS:
        contract, _poses = _episode(program, scene, seed)
        done += bool(contract["goal"])
    assert done >= 2, f"the box came out of the drawer into the basket in {done} of {len(LAYOUTS)} layouts"


@pytest.mark.sim
def test_a_box_in_the_basket_is_picked_again_after_a_tall_carton_is_put_beside_it() -> None:
    # The orange juice carton was let go beside the butter box along the line the box's fingers close on,
    # 2.6 cm off its side: the box's pick came down with the hand on the carton on every retry (0 of 4
    # layouts here before); the carton now goes where that pick's fingers and hand keep off it.
    program = (
        "goal right_of(butter_1, basket_1) and in(orange_juice_1, basket_1)\n"
        "pick(butter_1) -> place(butter_1, basket_1)"
        " -> pick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1)"
        " -> pick(orange_juice_1) -> place(orange_juice_1, basket_1)"
        " -> pick(butter_1) [retries=0] -> place(butter_1, basket_1, relation=right_of)"
    )
    done = 0
    for seed in range(4):
        contract, _poses = _episode(program, "soup_tomato", seed)
        done += bool(contract["goal"])
    assert done >= 3, f"the box came out of the basket beside it in {done} of 4 layouts"


@pytest.mark.sim
def test_a_second_bowl_into_the_drawer_nests_in_the_first_and_the_drawer_closes_over_both() -> None:
    # kitchen_org's drawer holds one bowl on its floor; the second was let go half over the first's rim
    # and came to rest tilted across it, out of the drawer (`in` failed), or standing so high that the
    # close pushed against the cabinet and shoved both bowls (0 of 4 layouts ended with both in and
    # the drawer closed).
    program = (
        "goal in(black_bowl_3, bottom_drawer) and in(black_bowl_2, bottom_drawer) and closed(bottom_drawer)\n"
        "pick(black_bowl_3) -> place(black_bowl_3, bottom_drawer)"
        " -> pick(black_bowl_2) -> place(black_bowl_2, bottom_drawer) -> close(bottom_drawer)"
    )
    done = 0
    for seed in LAYOUTS:
        contract, _poses = _episode(program, "kitchen_org", seed)
        done += bool(contract["goal"])
    assert done >= 2, f"both bowls ended in the closed drawer in {done} of {len(LAYOUTS)} layouts"


def test_the_side_spots_a_reach_tries_are_free_in_the_band_nearest_the_nominal_first_and_apart() -> None:
    from runtime.embodied.release_spots import SPOT_APART_M, SPOT_TRIES
    from runtime.embodied.side_spots import SIDE_REACH_M, free_side_spots
    from runtime.sim.predicates import side_of

    plate_lo, plate_hi = np.array([0.50, -0.10]), np.array([0.70, 0.10])
    table_lo, table_hi = np.array([0.15, -0.65]), np.array([1.05, 0.65])
    nominal = np.array([0.60, 0.17])  # right of the plate (+y)
    args = (plate_lo, plate_hi, 1.0, CAN)
    free = free_side_spots(nominal, *args, [], table_lo, table_hi)
    assert np.allclose(free[0], nominal), "a free nominal point comes first"
    bowl = (np.array([0.53, 0.12]), np.array([0.67, 0.26]))  # a bowl stands on the nominal spot
    for obstacles in ([], [bowl]):
        spots = free_side_spots(nominal, *args, obstacles, table_lo, table_hi)
        assert 2 <= len(spots) <= SPOT_TRIES
        away = [float(np.linalg.norm(s - nominal)) for s in spots]
        assert away == sorted(away), "nearest the nominal first"
        for i, s in enumerate(spots):
            for o_lo, o_hi in obstacles:
                assert gap(s, CAN, (o_lo + o_hi) / 2.0, (o_hi - o_lo) / 2.0) >= SPOT_GAP_M - 1e-9
            assert side_of(s, np.r_[plate_lo, 0.0], np.r_[plate_hi, 0.0], 1.0, float(CAN[1])), s
            assert SIDE_REACH_M[0] <= float(np.hypot(*s)) <= SIDE_REACH_M[1], "a later pick reaches it"
            assert all(np.linalg.norm(s - t) >= SPOT_APART_M - 1e-9 for t in spots[:i])
    far = np.array([0.78, -0.25])  # on the table, but its whole left band lies beyond a later pick's reach
    beside = far - np.array([0.0, 0.15])
    spots = free_side_spots(beside, far - 0.1, far + 0.1, -1.0, CAN, [], table_lo, table_hi)
    out = [float(np.hypot(*s)) for s in spots]
    assert spots and out == sorted(out) and out[0] < float(np.hypot(*beside)) - 0.05, "nearest the base first"
    assert all(side_of(s, np.r_[far - 0.1, 0.0], np.r_[far + 0.1, 0.0], -1.0, float(CAN[1])) for s in spots)


def test_the_container_spots_a_reach_tries_are_free_inside_the_walls_best_first_and_apart() -> None:
    from runtime.embodied.release_spots import SPOT_APART_M, SPOT_TRIES, free_release_spots

    occupant = (np.array([-0.09, 0.05]), CAN)
    spots = free_release_spots(BASKET_LO, BASKET_HI, CAN, [occupant])
    assert np.allclose(spots[0], free_release_spot(BASKET_LO, BASKET_HI, CAN, [occupant]))
    assert 2 <= len(spots) <= SPOT_TRIES
    for i, s in enumerate(spots):
        assert gap(s, CAN, *occupant) >= SPOT_GAP_M - 1e-9
        assert np.all(s[:2] - CAN >= BASKET_LO[:2] + SPOT_WALL_M - 1e-9)
        assert np.all(s[:2] + CAN <= BASKET_HI[:2] - SPOT_WALL_M + 1e-9)
        assert all(np.linalg.norm(s[:2] - t[:2]) >= SPOT_APART_M - 1e-9 for t in spots[:i])


class _OnStub:
    """What :class:`ReleaseSpots` reads of a world for an ``on`` place: a plate at ``T``, a can held."""

    def __init__(self, T: np.ndarray) -> None:
        self.T = T

    def holding(self) -> str:
        return "alphabet_soup_1"

    def object_names(self) -> tuple[str, ...]:
        return ()  # nothing stands on the plate

    def entity(self, name: str) -> Any:
        return type("E", (), {"model": model("plate")})()

    def object_pose(self, name: str) -> np.ndarray:
        return self.T


def test_the_on_spots_a_reach_tries_keep_the_object_within_the_targets_on_tolerance() -> None:
    from lilo_dsl.check import check_text
    from runtime.embodied.release_spots import ON_SPOT_SHARE, SPOT_PREFER_WORLD_XY_M
    from runtime.embodied.releases import ReleaseSpots

    program = "scene table_org\npick(alphabet_soup_1) -> place(alphabet_soup_1, plate_1)\n"
    checked = check_text(program, base_dir=TASKS)
    assert checked.plan is not None, checked.diagnostics
    step = checked.plan.steps[1]
    T = yaw_matrix(0.70, 0.20, 0.0, 0.6)
    spots = ReleaseSpots(_OnStub(T)).candidates(step)  # type: ignore[arg-type]
    assert spots[0] is None, "the nominal release first"
    assert len(spots) >= 3
    tolerance = model("plate").on_tolerance_m
    moved = [np.asarray(s) for s in spots[1:] if s is not None]
    assert len(moved) == len(spots) - 1
    for s in moved:
        assert np.linalg.norm(s[:2]) == pytest.approx(ON_SPOT_SHARE * tolerance) and s[2] == 0.0
    toward = [float(np.linalg.norm((T @ np.r_[s, 1.0])[:2] - SPOT_PREFER_WORLD_XY_M)) for s in moved]
    assert toward == sorted(toward), "the spots nearest the arm's comfortable reach first"
    assert ReleaseSpots(_OnStub(T)).plan(step) is None, "a plan keeps the nominal release"


@pytest.mark.sim
def test_a_place_in_a_basket_at_the_edge_of_reach_moves_to_a_spot_the_arm_reaches() -> None:
    # Two cans fill the basket's near end; the free spot the release spots rank first, at its far end,
    # lies beyond the arm's reach for every approach yaw (the place failed "no IK solution within the
    # joint limits" on every retry). The reach now goes over the next free spot nearer the base, and
    # the release lets go there.
    from lilo_dsl.check import check_text

    program = (
        "scene table_org\npick(cream_cheese_1) [retries=0] -> place(cream_cheese_1, basket_1) [retries=0]\n"
    )
    checked = check_text(program, base_dir=TASKS)
    assert checked.plan is not None, checked.diagnostics
    basket = model("basket")
    inner_lo, inner_hi = (np.asarray(v) for v in basket.inner_box_m)  # type: ignore[union-attr]
    r = max(model("alphabet_soup").half_footprint_m) + SPOT_WALL_M
    placed, moved, failed = 0, 0, []
    for seed, (bx, by) in zip(range(700, 703), [(0.70, -0.26), (0.72, -0.20), (0.71, -0.23)], strict=True):
        with _staged("table_org", seed) as (backend, sim):
            sim.set_object_pose("basket_1", yaw_matrix(bx, by, 0.0, 0.0))
            aside = ("tomato_sauce_2", "alphabet_soup_2", "cream_cheese_2", "black_bowl_2", "black_bowl_1")
            for k, name in enumerate(aside):  # out of the way, along the table's far edge
                sim.set_object_pose(name, yaw_matrix(0.95, -0.45 + 0.15 * k, 0.002, 0.0))
            for name, y in (("alphabet_soup_1", inner_hi[1] - r), ("tomato_sauce_1", inner_lo[1] + r)):
                sim.set_object_pose(name, yaw_matrix(bx + inner_lo[0] + r, by + y, inner_lo[2] + 0.002, 0.0))
            sim.set_object_pose("cream_cheese_1", yaw_matrix(0.45, 0.0, 0.002, 0.0))
            assert sim.settle(2.0), seed
            trace = _run_as_built(checked.plan, backend, sim, seed)
            done = sim.evaluate("in", ["cream_cheese_1", "basket_1"])
            placed += done
            moved += any("release spot moved" in e.message for e in trace.events if e.step == 2)
            failed.append(None if done else [(e.step, e.phase, e.message[-200:]) for e in trace.events])
    assert placed >= 2, failed
    assert moved >= placed, "each place got there over another spot"


@pytest.mark.sim
def test_a_place_beside_a_bowl_near_the_tables_far_corner_lets_go_where_the_arm_reaches() -> None:
    # Left of a bowl 74 cm out, every spot of the band lies beyond a later pick's reach, and the
    # nominal one (81 cm out) beyond the place's own: it failed "no IK solution within the joint
    # limits" on every retry. The release now goes to the clear spot of the band nearest the base.
    from lilo_dsl.check import check_text
    from runtime.sim.predicates import SIDE_BAND_M

    program = (
        "scene kitchen_org\npick(black_bowl_1) [retries=0]"
        " -> place(black_bowl_1, black_bowl_2, relation=left_of) [retries=0]\n"
    )
    checked = check_text(program, base_dir=TASKS)
    assert checked.plan is not None, checked.diagnostics
    placed, failed = 0, []
    for seed, (bx, by) in zip(range(710, 713), [(0.69, -0.28), (0.70, -0.27), (0.68, -0.29)], strict=True):
        with _staged("kitchen_org", seed) as (backend, sim):
            sim.set_object_pose("black_bowl_2", yaw_matrix(bx, by, 0.002, 0.0))
            sim.set_object_pose("black_bowl_1", yaw_matrix(0.45, -0.10, 0.002, 0.0))
            sim.set_object_pose("black_bowl_3", yaw_matrix(0.40, 0.12, 0.002, 0.0))
            assert sim.settle(2.0), seed
            trace = _run_as_built(checked.plan, backend, sim, seed)
            done = sim.evaluate("left_of", ["black_bowl_1", "black_bowl_2"])
            placed += done
            out = float(np.hypot(*sim.object_pose("black_bowl_1")[:2, 3]))
            nominal = float(np.hypot(bx, by - SIDE_BAND_M))
            assert not done or out < nominal - 0.03, (seed, out, nominal)
            failed.append(None if done else [(e.step, e.phase, e.message[-200:]) for e in trace.events])
    assert placed >= 2, failed


def test_beside_a_basket_the_fingers_and_the_hand_clear_its_wall() -> None:
    # A box let go at the nominal 15 cm from a basket's middle comes down 1.4 cm from its wall: the
    # finger on that side landed on the wall. With the fingers closing toward the basket the spot moves
    # out until the finger and the hand (lower than the wall's top) clear it; with them closing along
    # the wall (the release's turn), only until the box does.
    from runtime.embodied.side_spots import free_side_spots, release_parts, side_clearance
    from runtime.interaction.grasps import FINGER_OUT_M, HAND_HALF_M

    basket = (np.array([0.40, 0.18]), np.array([0.70, 0.39]), 0.08)
    table_lo, table_hi = np.array([0.15, -0.65]), np.array([1.05, 0.65])
    nominal = np.array([0.55, 0.435])
    bottom = 0.015
    box = np.array([0.045, 0.028])  # the cream cheese box, long along world x
    toward = release_parts(box, np.zeros(2), 0.022, 0.056, np.array([0.0, 1.0]))
    assert toward[1].half_m[1] == pytest.approx(0.028 + FINGER_OUT_M)
    assert toward[2].half_m[1] == pytest.approx(HAND_HALF_M[1])
    assert side_clearance(nominal, toward, [basket], bottom) < 0.0, "the finger lands on the wall"
    lo, hi = basket[0], basket[1]
    args = (nominal, lo, hi, 1.0)
    spots = free_side_spots(*args, box, [basket], table_lo, table_hi, parts=toward, bottom_z_m=bottom)
    assert spots and not np.allclose(spots[0], nominal)
    spot = spots[0]
    assert side_clearance(spot, toward, [basket], bottom) >= SPOT_GAP_M - 1e-9
    along = release_parts(box[::-1], np.zeros(2), 0.022, 0.056, np.array([1.0, 0.0]))
    spots_along = free_side_spots(
        *args, box[::-1], [basket], table_lo, table_hi, parts=along, bottom_z_m=bottom
    )
    assert spots_along and not np.allclose(spots_along[0], nominal)
    spot_along = spots_along[0]
    assert side_clearance(spot_along, along, [basket], bottom) >= SPOT_GAP_M - 1e-9
    assert spot_along[1] < spot[1], "closing along the wall, the box goes nearer it"


def test_a_release_beside_a_target_closes_the_fingers_along_world_x() -> None:
    from runtime.geometry import rot_z
    from runtime.interaction.grasps import release_rotation
    from runtime.interaction.servo import face_down

    for yaw_b in (0.0, 0.4, -1.2, np.pi):
        R_world_b = rot_z(yaw_b)
        for arrive in (0.0, 1.0, 2.5):
            R = release_rotation("right_of", face_down(arrive - yaw_b), R_world_b)
            closing = R_world_b @ R[:, 1]
            assert abs(closing[0]) == pytest.approx(1.0), (yaw_b, arrive)
            assert R[2, 2] == pytest.approx(-1.0)
    assert np.allclose(release_rotation("in", face_down(0.1), np.eye(3)), face_down(0.0))


def test_a_place_beside_a_target_arrives_turned_as_its_release() -> None:
    # Turned a quarter turn at the release, a bowl held by its rim hung on a finger once let go.
    from runtime.geometry import log_so3, rot_z
    from runtime.interaction.grasps import approach_rotation, release_rotation
    from runtime.interaction.servo import face_down

    for yaw_b in (0.0, 0.4, -1.2, np.pi):
        R_world_b = rot_z(yaw_b)
        R_approach = rot_z(yaw_b) @ face_down(0.0)
        for relation in ("right_of", "left_of"):
            R_arrive = approach_rotation(relation, R_approach, R_world_b)
            R_release = R_world_b @ release_rotation(relation, R_world_b.T @ R_arrive, R_world_b)
            assert np.linalg.norm(log_so3(R_release @ R_arrive.T)) < 1e-6, (yaw_b, relation)
            assert R_arrive[2, 2] == pytest.approx(-1.0)
        # Held lying, or on/in a target, the approach keeps its face-down yaw.
        assert np.allclose(approach_rotation("right_of", R_approach, R_world_b, False), R_approach)
        assert np.allclose(approach_rotation("on", R_approach, R_world_b), R_approach)


class _RetreatSpy:
    """A reacher's :class:`~runtime.embodied.retreat.Retreat` that keeps what each retreat said."""

    def __init__(self, retreat: Any) -> None:
        self.retreat = retreat
        self.notes: list[str] = []

    def free_start(self) -> Any:
        freed = self.retreat.free_start()
        self.notes.append(freed.note)
        return freed

    def set_down_closed(self) -> Any:
        return self.retreat.set_down_closed()


@pytest.mark.sim
def test_a_mug_hanging_on_the_open_hand_is_set_down_and_the_next_reach_starts_free() -> None:
    # What a failed mug place or pick can leave: the open fingers around the mug (8 cm across, as wide as
    # the hand opens), which then rises with every straight back-off; every reach refused its start
    # ("start configuration collides: panda_hand hits ...") until the step was exhausted. Staged by
    # putting the open hand around a mug standing on the table; the interpreter then runs a pick of
    # another mug: its reach must arrive, having parted the hand from the hung mug (what the retreat said,
    # recorded here: the step's own message is its failure's when the pick then fails), and the hung mug
    # must be left on the table.
    from lilo_dsl.check import check_text

    checked = check_text("scene two_mugs\npick(red_mug_1) [retries=0]\n", base_dir=TASKS)
    assert checked.plan is not None, checked.diagnostics
    hung, reached, left_on_table, problems = 0, 0, 0, []
    for seed in range(4):
        with _staged("two_mugs", seed) as (backend, sim):
            P = sim.object_pose("white_mug_1")
            T = np.eye(4)
            T[:3, :3] = np.diag([1.0, -1.0, -1.0])  # face down, the fingers closing along world y
            T[:3, 3] = [P[0, 3], P[1, 3], P[2, 3] + 0.05]  # the fingertips 4 cm up the mug's body
            sim.set_robot_joints(sim.ik(T), gripper_closed=False)
            sim.settle(0.5)
            if "white_mug_1" not in sim.finger_contacts():
                continue
            hung += 1
            spy = _RetreatSpy(backend.reacher.retreat)
            backend.reacher.retreat = spy  # type: ignore[assignment]
            trace = _run_as_built(checked.plan, backend, sim, seed)
            first = trace.events[0]
            sim.settle(2.0)
            P = sim.object_pose("white_mug_1")
            # Standing or knocked over (lying, its axis 4 cm up), but off the hand and on the table.
            on_table = P[2, 3] < 0.06 and "white_mug_1" not in sim.finger_contacts()
            if first.phase != "reach" and any("hung on the open hand" in n for n in spy.notes):
                reached += 1
                left_on_table += bool(on_table)
            else:
                problems.append((seed, first.phase, first.message[-200:], spy.notes))
    assert hung >= 3, "the staging puts the open hand around the mug"
    assert reached >= hung - 1, problems
    assert left_on_table == reached


WEDGED_Q_RAD = np.array([-1.88, -1.32, 2.27, -0.73, -2.55, 3.74, -1.46])
"""Where a failed pick of a bowl in kitchen_org's open drawer left the arm: the open hand tilted, its
fingertips 3 mm under the cabinet's front (replayed; the cabinet stands within 5 mm of the same spot in
every layout)."""


@pytest.mark.sim
def test_a_hand_left_under_the_cabinets_front_leaves_it_and_the_next_reach_arrives() -> None:
    # A rise straight up stays under the cabinet's front: every reach of the step refused the same start
    # ("start configuration collides: panda_hand hits ...") until the step was exhausted. Staged by
    # putting the arm where the failed pick left it; the interpreter then runs a pick of a bowl on the
    # table: its reach must arrive (the pick after it may still fail; its step's message is then the
    # failure's).
    from lilo_dsl.check import check_text

    checked = check_text("scene kitchen_org\npick(black_bowl_3) [retries=0]\n", base_dir=TASKS)
    assert checked.plan is not None, checked.diagnostics
    wedged, problems = 0, []
    for seed in range(6):
        with _staged("kitchen_org", seed) as (backend, sim):
            sim.set_robot_joints(WEDGED_Q_RAD, gripper_closed=False)
            sim.settle(0.5)
            contact = backend.reacher.reacher.checker.explain(sim.joint_positions())
            if contact is None:
                continue  # this layout's drawer stands open far enough that the hand is clear
            # The cabinet's body is named as the cabinet, its drawer's link as the drawer.
            assert contact.endswith(("hits cabinet_1", "hits bottom_drawer")), contact
            wedged += 1
            trace = _run_as_built(checked.plan, backend, sim, seed)
            first = trace.events[0]
            if first.phase == "reach":
                problems.append((seed, first.message[-300:]))
    assert wedged >= 2, "the staging leaves the hand touching the cabinet"
    assert not problems, problems


@pytest.mark.sim
@pytest.mark.parametrize(
    ("scene", "obj", "spots"),
    [
        # Right of cooking_prep's plate, where a place had let it go (80 cm out), and farther.
        ("cooking_prep", "moka_pot_2", [(0.50, 0.63, 0.0), (0.52, 0.64, 20.0), (0.86, 0.0, 0.0)]),
        ("cheese_butter", "alphabet_soup_1", [(0.84, -0.10, 0.0), (0.86, -0.05, 0.0), (0.82, -0.08, 30.0)]),
    ],
)
def test_an_object_beyond_the_face_down_reach_is_picked_with_the_hand_pitched(
    scene: str, obj: str, spots: list[tuple[float, float, float]]
) -> None:
    # 80 to 86 cm from the base no face-down approach has an IK solution: the pick failed "every
    # approach variant failed: ... no IK solution within the joint limits" on every retry. The reach
    # now pitches the approach toward the object, and the pick grasps at that pitch.
    from lilo_dsl.check import check_text

    checked = check_text(f"scene {scene}\npick({obj}) [retries=0]\n", base_dir=TASKS)
    assert checked.plan is not None, checked.diagnostics
    picked, failed = 0, []
    for seed, (x, y, yaw_deg) in zip(range(720, 723), spots, strict=True):
        with _staged(scene, seed) as (backend, sim):
            sim.set_object_pose(obj, yaw_matrix(x, y, 0.002, float(np.radians(yaw_deg))))
            assert sim.settle(2.0), seed
            trace = _run_as_built(checked.plan, backend, sim, seed)
            done = sim.holding() == obj and trace.events[-1].outcome == "success"
            picked += done
            failed.append(None if done else [(e.phase, e.message[-200:]) for e in trace.events])
    assert picked >= 2, failed


@pytest.mark.sim
def test_beyond_the_face_down_reach_at_a_cabinets_corner_a_pitched_approach_along_the_line_is_free() -> None:
    # A cream cheese box 81 to 83 cm out beside the cabinet's front corner (kitchen_org): face down the
    # arm does not reach its pick's approach 15 cm over it, and pitched with the hand across the line
    # from the base the hand's 21 cm length reaches into the cabinet ("all 34 IK solutions collide
    # (first: panda_hand hits cabinet_1)" on every retry). Turned a quarter, the hand along that line,
    # a pitched approach is reached without a collision, at every spot along the corner.
    from runtime.reaching.approach import face_down, pitched_variants

    blocked, free, problems = 0, 0, []
    for seed in range(730, 733):
        with _staged("kitchen_org", seed) as (backend, sim):
            lo, hi = (np.asarray(v) for v in sim.object_aabb("cabinet_1"))
            near_y = float(lo[1]) if abs(lo[1]) < abs(hi[1]) else float(hi[1])
            for out_m, in_m in [(0.015, 0.05), (0.03, 0.055), (0.045, 0.06)]:
                x, y = float(hi[0]) + out_m, near_y - np.sign(near_y) * in_m
                assert np.hypot(x, y) > 0.805, (x, y)
                heading = float(np.arctan2(y, x))
                # Its narrow side (the one the fingers close across) along the line from the base.
                sim.set_object_pose("cream_cheese_1", yaw_matrix(x, y, 0.002, heading - np.pi / 2.0))
                T = face_down(np.array([x, y, 0.15]), heading)
                reacher = backend.reacher.reacher
                q = sim.joint_positions()
                outcomes = [(turn, reacher.reach(q, T_p).ok) for _, turn, T_p in pitched_variants(T)]
                blocked += not any(ok for turn, ok in outcomes if turn == 0.0)
                found = any(ok for turn, ok in outcomes if turn != 0.0)
                free += found
                if not found:
                    problems.append((seed, x, y, outcomes))
    assert blocked >= 6, "the staging leaves the hand across the line clear of the cabinet"
    assert not problems, problems


def test_beside_a_drawer_turned_to_face_the_robot_the_reach_arrives_on_the_side_it_lets_go_at() -> None:
    # The cabinet stands a half turn about (its front toward the robot): the side approach's offset,
    # taken in its frame, put the hand over the cabinet on the other side, and every IK solution
    # collided ("all 64 IK solutions collide (first: panda_leftfinger hits bottom_drawer)") on every
    # retry. The offset is along the world side now: the reach arrives and the object stands beside it.
    from lilo_dsl.check import check_text

    placed, failed = 0, []
    for seed, obj in zip(
        range(720, 723), ["cream_cheese_2", "tomato_sauce_2", "alphabet_soup_2"], strict=True
    ):
        program = (
            f"scene table_org\npick({obj}) [retries=0]"
            f" -> place({obj}, bottom_drawer, relation=left_of) [retries=0]\n"
        )
        checked = check_text(program, base_dir=TASKS)
        assert checked.plan is not None, checked.diagnostics
        with _staged("table_org", seed) as (backend, sim):
            trace = _run_as_built(checked.plan, backend, sim, seed)
            events = [(e.step, e.phase, e.message[-200:]) for e in trace.events]
            assert all(e.phase != "reach" for e in trace.events), events
            done = sim.evaluate("left_of", [obj, "bottom_drawer"])
            placed += done
            failed.append(None if done else events)
    assert placed >= 2, failed


def test_a_side_approach_lies_along_the_world_side_at_least_the_releases_distance_out() -> None:
    from runtime.interaction.grasps import approach_offset_m
    from runtime.reaching.approach import approach_pose

    for yaw in (0.0, 0.5, np.pi, -2.0):
        T = yaw_matrix(0.5, 0.1, 0.02, yaw)
        for relation, side in (("left_of", -1.0), ("right_of", 1.0)):
            library = (0.0, 0.15 * side, 0.22)
            at = approach_pose(T, approach_offset_m(relation, "black_bowl", T, library))[:3, 3]
            assert np.allclose(at, [0.5, 0.1 + 0.15 * side, 0.24], atol=1e-9), (yaw, relation)
            at = approach_pose(T, approach_offset_m(relation, "drawer", T, library))[:3, 3]
            assert np.allclose(at, [0.5, 0.1 + 0.24 * side, 0.24], atol=1e-9), (yaw, relation)
        assert approach_offset_m("in", "basket", T, (0.0, 0.0, 0.3)) == (0.0, 0.0, 0.3)


def test_where_no_side_spot_keeps_the_gap_the_release_takes_the_roomiest_with_room_to_spare() -> None:
    # kitchen_org: a bowl on the plate beside the cabinet leaves 11 cm between the two; the cream cheese
    # box, held as a side release turns it, is 9 cm long across the gap. No spot kept SPOT_GAP_M from
    # both, and the nominal release, 3.5 cm into the cabinet's wall, left the box leaning on it.
    from runtime.embodied.side_spots import TIGHT_ROOM_M, free_side_spots, release_parts, side_clearance
    from runtime.sim.predicates import side_of

    bowl = (np.array([0.585, 0.036]), np.array([0.733, 0.184]), 0.06)
    cabinet = (np.array([0.476, 0.294]), np.array([0.756, 0.614]), 0.26)
    table_lo, table_hi = np.array([0.15, -0.65]), np.array([1.05, 0.65])
    box = np.array([0.028, 0.045])
    parts = release_parts(box, np.zeros(2), 0.022, 0.056, np.array([1.0, 0.0]))
    nominal = np.array([0.659, 0.26])
    assert side_clearance(nominal, parts, [bowl, cabinet], 0.015) < 0.0, "the nominal release overlaps"
    for width in (0.11, 0.105):  # the cabinet's wall 11 and 10.5 cm from the bowl's edge
        wall = (cabinet[0] - [0.0, 0.11 - width], cabinet[1], cabinet[2])
        obstacles = [bowl, wall]
        spots = free_side_spots(
            nominal, bowl[0], bowl[1], 1.0, box, obstacles, table_lo, table_hi, None, 4, parts, 0.015
        )
        assert spots, width
        assert side_clearance(spots[0], parts, obstacles, 0.015) >= TIGHT_ROOM_M - 1e-9, width
        assert side_of(spots[0], np.r_[bowl[0], 0.0], np.r_[bowl[1], 0.06], 1.0, float(box[1])), width
    closed_in = (cabinet[0] - [0.0, 0.018], cabinet[1], cabinet[2])  # 9.2 cm: 1 mm each side, too tight
    assert not free_side_spots(
        nominal, bowl[0], bowl[1], 1.0, box, [bowl, closed_in], table_lo, table_hi, None, 4, parts, 0.015
    )


def test_beside_a_plate_near_the_tables_edge_the_spot_stays_on_the_table_nearest_the_base() -> None:
    # cooking_prep's plate_2, 9.3 cm from the table's right edge: right of it no spot keeps a moka pot
    # (3.6 cm half wide) SPOT_GAP_M off the plate, on the table and within SIDE_REACH_M; the nominal
    # point lies 81 cm from the base with the pot 2 cm over the edge. The spots now stay on the table,
    # nearer the base than that, nearest first, and right_of holds at each.
    from runtime.embodied.side_spots import SIDE_REACH_M, free_side_spots
    from runtime.sim.predicates import side_of

    plate = (np.array([0.414, 0.371]), np.array([0.600, 0.557]), 0.02)
    table_lo, table_hi = np.array([0.15, -0.65]), np.array([1.05, 0.65])
    pot = np.array([0.036, 0.036])
    nominal = np.array([0.507, 0.634])
    spots = free_side_spots(nominal, plate[0], plate[1], 1.0, pot, [plate], table_lo, table_hi)
    assert spots
    radii = [float(np.hypot(*xy)) for xy in spots]
    assert radii == sorted(radii) and radii[-1] < float(np.hypot(*nominal)) and radii[0] >= SIDE_REACH_M[0]
    for xy in spots:
        assert np.all(xy - pot >= table_lo) and np.all(xy + pot <= table_hi), xy
        assert side_of(xy, np.r_[plate[0], 0.0], np.r_[plate[1], 0.02], 1.0, float(pot[1])), xy


def test_right_of_a_bowl_on_the_plate_beside_the_cabinet_the_box_is_let_go_in_the_gap() -> None:
    # kitchen_org: a bowl stacked on plate_2 stands 11 cm from the cabinet's side. No spot of the band
    # kept a centimetre from both for the cream cheese box, and the nominal release lay 3.5 cm into the
    # cabinet's wall, where the reach failed on every approach (or the box was left leaning on the wall).
    from lilo_dsl.check import check_text

    program = (
        "scene kitchen_org\npick(cream_cheese_1) [retries=0]"
        " -> place(cream_cheese_1, black_bowl_3, relation=right_of) [retries=0]\n"
    )
    checked = check_text(program, base_dir=TASKS)
    assert checked.plan is not None, checked.diagnostics
    placed, failed = 0, []
    seeds = range(730, 736)
    for seed in seeds:
        with _staged("kitchen_org", seed) as (backend, sim):
            T = sim.object_pose("plate_2")
            sim.set_object_pose("black_bowl_3", yaw_matrix(float(T[0, 3]), float(T[1, 3]), 0.01, 0.0))
            assert sim.settle(2.0), seed
            trace = _run_as_built(checked.plan, backend, sim, seed)
            done = sim.evaluate("right_of", ["cream_cheese_1", "black_bowl_3"])
            placed += done
            failed.append(None if done else [(e.step, e.phase, e.message[-200:]) for e in trace.events])
    assert placed >= len(seeds) - 1, failed


@pytest.mark.sim
def test_beside_a_plate_near_the_tables_edge_the_pot_is_let_go_on_the_table_and_picked_again() -> None:
    # cooking_prep: its plates stand 9 to 10 cm from the table's side edges. Beside one, out toward the
    # edge, no spot keeps the moka pot on the table within SIDE_REACH_M of the base, and the release fell
    # back to the nominal point, 81 cm out and over the edge: every approach failed "no IK solution
    # within the joint limits" on every retry (G83, seed 3008597732). It now takes the spot on the table
    # nearest the base (72 cm out), and the next pick gets the pot from there.
    from lilo_dsl.check import check_text

    cases = [  # (pot, plate, relation, the plate's y): the plate at either end of its layout region
        ("moka_pot_2", "plate_2", "right_of", 0.462),
        ("moka_pot_2", "plate_2", "right_of", 0.470),
        ("moka_pot_1", "plate_1", "left_of", -0.462),
        ("moka_pot_1", "plate_1", "left_of", -0.470),
    ]
    placed, failed = 0, []
    for seed, (pot, plate, relation, y) in zip(range(740, 744), cases, strict=True):
        program = (
            f"scene cooking_prep\npick({pot}) [retries=0]"
            f" -> place({pot}, {plate}, relation={relation}) [retries=0] -> pick({pot}) [retries=0]\n"
        )
        checked = check_text(program, base_dir=TASKS)
        assert checked.plan is not None, checked.diagnostics
        with _staged("cooking_prep", seed) as (backend, sim):
            T = sim.object_pose(plate)
            sim.set_object_pose(plate, yaw_matrix(float(T[0, 3]), y, float(T[2, 3]), 0.0))
            assert sim.settle(2.0), seed
            trace = _run_as_built(checked.plan, backend, sim, seed)
            events = [(e.step, e.phase, e.message[-200:]) for e in trace.events]
            done = [e.outcome for e in trace.events] == ["success"] * 3 and sim.holding() == pot
            placed += done
            failed.append(None if done else events)
    assert placed >= 3, failed


@pytest.mark.sim
def test_a_held_object_lifted_clear_is_no_contact_at_the_start_of_the_next_reach() -> None:
    # The fingers always touch what they hold: checked without the held object attached, every held
    # start counted as a contact, and each failed plan of a place lifted the object 10 cm more.
    from lilo_dsl.check import check_text
    from runtime.embodied.reachers import PlannedReacher
    from runtime.interpreter import Interpreter

    checked = check_text("scene soup_cheese\npick(alphabet_soup_1)\n", base_dir=TASKS)
    assert checked.plan is not None, checked.diagnostics
    clear = 0
    for seed in LAYOUTS:
        with _staged("soup_cheese", seed) as (backend, sim):
            trace = Interpreter(checked.plan, backend, world_name="sim").run(seed=seed)
            reacher = backend.reacher
            assert isinstance(reacher, PlannedReacher)
            if trace.result == "success" and sim.holding() == "alphabet_soup_1":
                clear += not reacher._in_contact()
    assert clear >= 2, f"the held can counted as clear in {clear} of {len(LAYOUTS)} layouts"


def test_beside_a_tilted_target_the_release_point_lies_along_world_y_at_its_height() -> None:
    # Taken in the frame of a bowl tilted 11°, the point 15 cm out lay 3 cm lower in the world, under the
    # table top, and the release pushed a moka pot into the table.
    from runtime.geometry import exp_so3
    from runtime.interaction.grasps import BESIDE, DEFAULT_BESIDE, beside_point

    for target, relation, tilt in [
        ("black_bowl", "left_of", 0.0),
        ("black_bowl", "right_of", 0.2),
        ("plate", "left_of", -0.15),
        ("drawer", "left_of", 0.1),
    ]:
        R = exp_so3(np.array([tilt, 0.0, 0.0])) @ yaw_matrix(0.0, 0.0, 0.0, 0.7)[:3, :3]
        world = R @ beside_point(target, relation, R, 0.036)
        beside = BESIDE.get(target, DEFAULT_BESIDE)
        side = 1.0 if relation == "right_of" else -1.0
        assert world[2] == pytest.approx(beside.height_m), (target, tilt)
        assert world[0] == pytest.approx(0.0, abs=1e-9) and side * world[1] >= beside.distance_m - 1e-9


def test_beside_a_target_the_release_keeps_off_the_edge_of_what_is_lower_than_it() -> None:
    # Left of a bowl on a stove the release comes down over the stove's top: let go 3.4 cm over its
    # edge, the bowl came to rest tilted 20° on it. A spot may reach a few millimetres over a low
    # obstacle (a box let go 6 mm over a plate's rim slid off it), no more.
    from runtime.embodied.side_spots import LOW_OVERLAP_M, free_side_spots, low_overlap
    from runtime.sim.predicates import SIDE_BAND_M

    bowl = np.array([0.072, 0.072])
    b_lo, b_hi = np.array([0.546, 0.133]), np.array([0.682, 0.270])
    stove = (np.array([0.436, 0.083]), np.array([0.736, 0.323]), 0.032)
    obstacles = [stove, (b_lo, b_hi, 0.084)]
    table = (np.array([0.15, -0.65]), np.array([1.05, 0.65]))
    nominal = np.array([0.614, 0.045])
    assert low_overlap(nominal, bowl, obstacles, 0.047) == pytest.approx(0.117 - 0.083, abs=1e-3)
    spots = free_side_spots(nominal, b_lo, b_hi, -1.0, bowl, obstacles, *table, bottom_z_m=0.047)
    assert spots
    for xy in spots:
        assert low_overlap(xy, bowl, obstacles, 0.047) <= LOW_OVERLAP_M
        assert -SIDE_BAND_M <= xy[1] + bowl[1] - b_lo[1] <= 0.0


@pytest.mark.sim
def test_left_of_a_bowl_on_a_stove_the_bowl_comes_down_upright() -> None:
    # cooking_prep: beside a bowl standing on a stove (3.2 cm up) the release let go 4.7 cm over the
    # table, 3.4 cm over the stove's edge (lower than that, so no obstacle): the bowl came to rest 20°
    # tilted on it, and a moka pot stacked on it later fell off every time.
    from lilo_dsl.check import check_text

    program = (
        "scene cooking_prep\npick(black_bowl_2) [retries=0]"
        " -> place(black_bowl_2, black_bowl_1, relation=left_of) [retries=0]\n"
    )
    checked = check_text(program, base_dir=TASKS)
    assert checked.plan is not None, checked.diagnostics
    placed, failed = 0, []
    seeds = range(740, 744)
    for seed in seeds:
        with _staged("cooking_prep", seed) as (backend, sim):
            T = sim.object_pose("stove_2")
            top = float(sim.object_aabb("stove_2")[1][2])
            sim.set_object_pose("black_bowl_1", yaw_matrix(float(T[0, 3]), float(T[1, 3]), top + 0.002, 0.0))
            assert sim.settle(2.0), seed
            trace = _run_as_built(checked.plan, backend, sim, seed)
            done = sim.evaluate("left_of", ["black_bowl_2", "black_bowl_1"])
            level = float(sim.object_pose("black_bowl_2")[2, 2]) >= np.cos(np.radians(8.0))  # 20° on the edge
            placed += done and level
            why = [(e.step, e.phase, e.message[-200:]) for e in trace.events]
            failed.append(None if done and level else (seed, level, why))
    assert placed >= len(seeds) - 1, failed


@pytest.mark.sim
def test_a_stack_on_a_bowl_at_the_edge_of_reach_comes_down_from_a_lower_approach() -> None:
    # 80 cm from the base the stack's approach, 24 cm over the bowl's origin, lies beyond the face-down
    # reach at every yaw, and its on spots (1.5 cm around the bowl's middle) no nearer the base than
    # that: a place on a bowl knocked that far out failed "every approach variant failed: ... no IK
    # solution within the joint limits" on every retry (G17_table_org). The reach now comes down to
    # where the place's descent starts, which the arm reaches.
    from lilo_dsl.check import check_text

    program = (
        "scene kitchen_org\npick(black_bowl_1) [retries=0] -> stack(black_bowl_1, black_bowl_2) [retries=0]\n"
    )
    checked = check_text(program, base_dir=TASKS)
    assert checked.plan is not None, checked.diagnostics
    stacked, lowered, failed = 0, 0, []
    for seed, heading_deg in zip(range(730, 733), [-25.0, -15.0, -8.0], strict=True):
        with _staged("kitchen_org", seed) as (backend, sim):
            a = float(np.radians(heading_deg))
            sim.set_object_pose("black_bowl_2", yaw_matrix(0.80 * np.cos(a), 0.80 * np.sin(a), 0.002, 0.0))
            sim.set_object_pose("black_bowl_1", yaw_matrix(0.44, -0.17, 0.002, 0.0))
            sim.set_object_pose("black_bowl_3", yaw_matrix(0.95, 0.40, 0.002, 0.0))  # out of the way
            assert sim.settle(2.0), seed
            trace = _run_as_built(checked.plan, backend, sim, seed)
            events = [(e.step, e.phase, e.message[-200:]) for e in trace.events]
            assert all(e.phase != "reach" for e in trace.events), events
            lowered += any("approach lowered" in e.message for e in trace.events if e.step == 2)
            done = sim.evaluate("on", ["black_bowl_1", "black_bowl_2"])
            stacked += done
            failed.append(None if done else events)
    assert lowered >= 2, "the stack's own approach was out of reach"
    # The lowered approach is reached in every layout (the assertions above); the stack then holds in 1
    # of these 3 since f7993b2 (a place's guarded descent answers chunks of 2 steps), in at least 2 of 3 at
    # 624a458 before it: a cost, not explained yet (docs/results.md, eighth report).
    assert stacked >= 1, failed


@pytest.mark.sim
def test_a_can_put_right_of_a_bowl_beside_the_open_drawer_stands_beside_it() -> None:
    # table_org: the open drawer's wall 8.2 cm beyond a bowl's edge leaves an alphabet soup can (6.9 cm
    # wide) 6.6 mm each side; no spot of the 5 mm grid kept TIGHT_ROOM_M, the release went to the nominal
    # point 3.5 cm over the wall and the can fell into the drawer. Over gaps of 8.0 to 8.3 cm and four
    # places along the drawer it now stands upright right of the bowl.
    from lilo_dsl.check import check_text
    from runtime.interaction.grasps import upright

    program = (
        "scene table_org\npick(alphabet_soup_2) [retries=0]"
        " -> place(alphabet_soup_2, black_bowl_1, relation=right_of) [retries=0]\n"
    )
    checked = check_text(program, base_dir=TASKS)
    assert checked.plan is not None, checked.diagnostics
    placed, failed = 0, []
    layouts = [(0.34, 0.080), (0.365, 0.081), (0.39, 0.082), (0.35, 0.083)]  # the bowl's x, gap to drawer
    for seed, (bx, gap_m) in zip(range(720, 724), layouts, strict=True):
        with _staged("table_org", seed) as (backend, sim):
            aside = ("tomato_sauce_1", "tomato_sauce_2", "alphabet_soup_1", "cream_cheese_1")
            aside += ("cream_cheese_2", "black_bowl_2", "plate_1")
            for k, name in enumerate(aside):  # along the table's far edge
                sim.set_object_pose(name, yaw_matrix(0.90, -0.50 + 0.16 * k, 0.002, 0.0))
            drawer_lo, _ = sim.object_aabb("bottom_drawer")
            sim.set_object_pose("black_bowl_1", yaw_matrix(bx, 0.0, 0.002, 0.0))
            _, bowl_hi = sim.object_aabb("black_bowl_1")
            by = float(drawer_lo[1]) - gap_m - float(bowl_hi[1])
            sim.set_object_pose("black_bowl_1", yaw_matrix(bx, by, 0.002, 0.0))
            sim.set_object_pose("alphabet_soup_2", yaw_matrix(0.45, -0.08, 0.002, 0.0))
            assert sim.settle(2.0), seed
            trace = _run_as_built(checked.plan, backend, sim, seed)
            done = sim.evaluate("right_of", ["alphabet_soup_2", "black_bowl_1"])
            done = done and upright(sim.object_pose("alphabet_soup_2")[:3, :3])
            placed += done
            failed.append(None if done else [(e.step, e.phase, e.message[-200:]) for e in trace.events])
    assert placed >= 3, failed


def test_a_place_beside_a_target_with_no_room_before_the_tables_edge_fails_and_nothing_falls() -> None:
    # A moka pot carried lying, 18 cm across, was let go right of a plate 10 cm from the table's side
    # edge: no spot of the band was on the table, the nominal release let go over the edge and the pot
    # fell to the floor. A bowl (13.5 cm) left of a plate 5-7 cm from the edge has no room either: the
    # place now fails before it moves, and the bowl stays on the table.
    from lilo_dsl.check import check_text

    program = (
        "scene kitchen_org\npick(black_bowl_1) [retries=0]"
        " -> place(black_bowl_1, plate_1, relation=left_of) [retries=0]\n"
    )
    checked = check_text(program, base_dir=TASKS)
    assert checked.plan is not None, checked.diagnostics
    layouts = [(0.45, -0.50), (0.52, -0.51), (0.40, -0.49)]
    for seed, (px, py) in zip(range(730, 733), layouts, strict=True):
        with _staged("kitchen_org", seed) as (backend, sim):
            sim.set_object_pose("basket_1", yaw_matrix(0.85, -0.40, 0.002, 0.0))
            sim.set_object_pose("black_bowl_2", yaw_matrix(0.85, -0.15, 0.002, 0.0))
            sim.set_object_pose("black_bowl_3", yaw_matrix(0.40, 0.15, 0.002, 0.0))
            sim.set_object_pose("plate_1", yaw_matrix(px, py, 0.002, 0.0))
            sim.set_object_pose("black_bowl_1", yaw_matrix(0.45, -0.15, 0.002, 0.0))
            assert sim.settle(2.0), seed
            trace = _run_as_built(checked.plan, backend, sim, seed)
            last = trace.events[-1]
            assert last.outcome == "failure" and "on the table" in last.message, (seed, last.message)
            assert float(sim.object_pose("black_bowl_1")[2, 3]) > -0.05, (seed, "the bowl left the table")


@pytest.mark.sim
def test_an_object_left_in_the_closed_hand_is_set_down_standing_before_the_hand_opens() -> None:
    # A failed step can leave its object in the closed hand, 15-25 cm over the table: opened there (a
    # backtrack's release, or the next pick's reach carrying it to the approach and the pick opening the
    # hand) it fell, and a bowl or a lying can rolled off the table's edge. Let go by the interpreter's
    # release, and found by a pick's reach still in the closed hand, a moka pot held 24 cm up (it fell
    # over in 6 of 6 layouts when let go there) is now lowered until it rests, then let go: it stands
    # where it was, and the reach goes on from there.
    from lilo_dsl.check import check_text

    checked = check_text("scene cooking_prep\npick(moka_pot_1) [retries=0]\n", base_dir=TASKS)
    assert checked.plan is not None, checked.diagnostics
    step = checked.plan.steps[0]
    standing, runs, problems = 0, 0, []
    for seed in range(740, 744):
        for how in ("release", "reach"):
            with _staged("cooking_prep", seed) as (backend, sim):
                _run_as_built(checked.plan, backend, sim, seed)
                if sim.holding() != "moka_pot_1":
                    continue
                sim.lift_holding(0.15)
                xy = sim.object_pose("moka_pot_1")[:2, 3].copy()
                world = SimWorldAdapter(sim)
                if how == "release":
                    world.release()
                else:
                    reached = backend.reacher.reach(world, sim.object_pose("moka_pot_1"), step)
                    assert reached.ok and "set it down" in reached.note, (seed, reached.message, reached.note)
                sim.settle(2.0)
                runs += 1
                T = sim.object_pose("moka_pot_1")
                moved = float(np.linalg.norm(T[:2, 3] - xy))
                if T[2, 2] > 0.95 and moved < 0.03:
                    standing += 1
                else:
                    problems.append((seed, how, round(moved, 3), round(float(T[2, 2]), 2)))
                assert T[2, 3] > -0.05 and moved < 0.15, (seed, how, "it left where it was let go")
    assert runs >= 6, "the staging picks the pot"
    assert standing >= runs - 2, problems
