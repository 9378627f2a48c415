"""Predicates on constructed states: objects teleported into and next to each other, joints set."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest
from sim_scripted import CLOSE, pick, servo

from runtime.geometry import translation, yaw_matrix
from runtime.sim import SimWorld
from runtime.sim.predicates import SIDE_BAND_M

pytestmark = pytest.mark.sim
Worlds = Callable[[str], SimWorld]


def put(world: SimWorld, name: str, x_m: float, y_m: float, z_m: float, settle: bool = True) -> None:
    world.set_object_pose(name, yaw_matrix(x_m, y_m, z_m, 0.0))
    if settle:
        assert world.settle(3.0)


def test_in_basket(worlds: Worlds) -> None:
    world = worlds("soup_cheese")
    world.reset(0)
    assert not world.evaluate("in", ["cream_cheese_1", "basket_1"])
    B = world.object_pose("basket_1")
    put(world, "cream_cheese_1", B[0, 3] + 0.06, B[1, 3] - 0.03, 0.03)
    assert world.evaluate("in", ["cream_cheese_1", "basket_1"])
    assert world.evaluate("settled", ["cream_cheese_1"])
    assert not world.evaluate("in", ["alphabet_soup_1", "basket_1"])
    put(world, "cream_cheese_1", B[0, 3] + 0.20, B[1, 3], 0.01)
    assert not world.evaluate("in", ["cream_cheese_1", "basket_1"])


def test_a_can_on_its_top_or_its_side_in_the_basket_is_in_it(worlds: Worlds) -> None:
    world = worlds("soup_cheese")
    world.reset(0)
    B = world.object_pose("basket_1")
    height = world.entity("alphabet_soup_1").model.height_m
    upside_down = yaw_matrix(B[0, 3] - 0.06, B[1, 3], 0.012 + height, 0.0) @ np.diag([1.0, -1.0, -1.0, 1.0])
    world.set_object_pose("alphabet_soup_1", upside_down)
    assert world.settle(3.0)
    assert world.object_pose("alphabet_soup_1")[2, 2] < -0.9  # still on its top
    assert world.object_pose("alphabet_soup_1")[2, 3] > 0.08  # its origin (bottom) is above the walls
    assert world.evaluate("in", ["alphabet_soup_1", "basket_1"])
    lying = yaw_matrix(B[0, 3] + 0.06, B[1, 3], 0.05, 0.3) @ np.array(
        [[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
    )
    world.set_object_pose("alphabet_soup_1", lying)
    assert world.settle(3.0)
    assert abs(world.object_pose("alphabet_soup_1")[2, 2]) < 0.3  # on its side
    assert world.evaluate("in", ["alphabet_soup_1", "basket_1"])
    world.reset(0)


def test_basket_holds_six_items(worlds: Worlds) -> None:
    world = worlds("table_org")
    world.reset(0)
    B = world.object_pose("basket_1")
    items = [
        "tomato_sauce_1",
        "tomato_sauce_2",
        "alphabet_soup_1",
        "alphabet_soup_2",
        "cream_cheese_1",
        "cream_cheese_2",
    ]
    spots = [(-0.09, -0.05), (-0.09, 0.05), (0.0, -0.05), (0.0, 0.05), (0.09, -0.05), (0.09, 0.05)]
    for name, (dx, dy) in zip(items, spots, strict=True):
        p = B @ np.array([dx, dy, 0.012, 1.0])
        put(world, name, p[0], p[1], p[2], settle=False)
    assert world.settle(3.0)
    assert all(world.evaluate("in", [n, "basket_1"]) for n in items)


def test_in_open_drawer_and_open_closed(worlds: Worlds) -> None:
    world = worlds("table_org")
    world.reset(0)
    assert world.evaluate("open", ["bottom_drawer"]) and not world.evaluate("closed", ["bottom_drawer"])
    D = world.object_pose("bottom_drawer")
    # The exposed part of the open drawer is the half nearer the robot (world -x of its frame here).
    spot = D @ np.array([-0.04, 0.0, 0.005, 1.0]) if D[0, 0] > 0 else D @ np.array([0.04, 0.0, 0.005, 1.0])
    put(world, "black_bowl_1", spot[0], spot[1], spot[2])
    assert world.evaluate("in", ["black_bowl_1", "bottom_drawer"])
    assert not world.evaluate("in", ["black_bowl_2", "bottom_drawer"])
    world.set_joint_state("bottom_drawer", 0.03)
    assert not world.evaluate("open", ["bottom_drawer"]) and not world.evaluate("closed", ["bottom_drawer"])
    world.set_joint_state("bottom_drawer", 0.0)
    assert world.evaluate("closed", ["bottom_drawer"]) and not world.evaluate("open", ["bottom_drawer"])


def test_the_open_part_of_a_drawer_is_what_came_out_of_the_cabinet(worlds: Worlds) -> None:
    world = worlds("table_org")
    world.reset(0)
    model = world.entity("bottom_drawer").model
    assert model.inner_box_m is not None
    depth = model.inner_box_m[1][0] - model.inner_box_m[0][0]
    hx = model.half_footprint_m[0]
    face = world.object_pose("cabinet_1") @ np.array([hx, 0.0, 0.0, 1.0])  # its front (+x) face
    for q in (0.05, 0.12, 0.20):
        world.set_joint_state("bottom_drawer", q)
        D = world.object_pose("bottom_drawer")
        box = model.open_inner_box(q)
        assert box is not None and box[1] == model.inner_box_m[1]
        assert box[1][0] - box[0][0] < depth
        back = D @ np.array([box[0][0], 0.0, 0.0, 1.0])  # the open part's far end, in the world
        assert back[0] == pytest.approx(face[0], abs=1e-6)  # at the cabinet's face
    world.set_joint_state("bottom_drawer", 0.0)
    box = model.open_inner_box(0.0)
    assert box is not None and box[0][0] == box[1][0]  # closed: nothing open
    assert world.entity("basket_1").model.open_inner_box(0.0) == world.entity("basket_1").model.inner_box_m
    world.reset(0)


def test_on_plate_needs_xy_and_contact(worlds: Worlds) -> None:
    world = worlds("two_mugs")
    world.reset(0)
    P = world.object_pose("plate_1")
    put(world, "white_mug_1", P[0, 3] + 0.01, P[1, 3] + 0.01, 0.01)
    assert world.evaluate("on", ["white_mug_1", "plate_1"])
    assert not world.evaluate("on", ["white_mug_1", "plate_2"])
    assert not world.evaluate("on", ["plate_1", "white_mug_1"]), "z order"
    put(world, "white_mug_1", P[0, 3] + 0.01, P[1, 3] + 0.01, 0.06, settle=False)
    assert not world.evaluate("on", ["white_mug_1", "plate_1"]), "in the air: no contact"
    put(world, "white_mug_1", P[0, 3] + 0.07, P[1, 3], 0.02)
    assert not world.evaluate("on", ["white_mug_1", "plate_1"]), "beyond the plate's 5 cm"


def test_stacked_bowls(worlds: Worlds) -> None:
    world = worlds("kitchen_org")
    world.reset(0)
    B2 = world.object_pose("black_bowl_2")
    put(world, "black_bowl_3", B2[0, 3] + 0.01, B2[1, 3], 0.06)
    assert world.evaluate("on", ["black_bowl_3", "black_bowl_2"])
    assert not world.evaluate("on", ["black_bowl_2", "black_bowl_3"])
    rise = world.object_pose("black_bowl_3")[2, 3] - B2[2, 3]
    assert 0.003 < rise < 0.04, f"a stacked bowl nests ({rise * 1000:.0f} mm up)"


def test_right_and_left_of_the_plate(worlds: Worlds) -> None:
    world = worlds("mug_pudding")
    world.reset(0)
    P = world.object_pose("plate_1")
    assert not world.evaluate("right_of", ["chocolate_pudding_1", "plate_1"])
    put(world, "chocolate_pudding_1", P[0, 3], P[1, 3] + 0.16, 0.0)
    assert world.evaluate("right_of", ["chocolate_pudding_1", "plate_1"])
    assert not world.evaluate("left_of", ["chocolate_pudding_1", "plate_1"])
    put(world, "chocolate_pudding_1", P[0, 3] + 0.02, P[1, 3] - 0.16, 0.0)
    assert world.evaluate("left_of", ["chocolate_pudding_1", "plate_1"])
    put(world, "chocolate_pudding_1", P[0, 3], P[1, 3] + 0.13 + SIDE_BAND_M, 0.0)
    assert not world.evaluate("right_of", ["chocolate_pudding_1", "plate_1"]), "too far"
    put(world, "chocolate_pudding_1", P[0, 3] - 0.2, P[1, 3] + 0.16, 0.0)
    assert not world.evaluate("right_of", ["chocolate_pudding_1", "plate_1"]), "not beside it"


def test_lifted_is_relative_to_the_mark(worlds: Worlds) -> None:
    world = worlds("stove_moka")
    world.reset(0)
    T = world.object_pose("moka_pot_1")
    world.set_object_pose("moka_pot_1", translation([0.0, 0.0, 0.02]) @ T)
    assert not world.evaluate("lifted", ["moka_pot_1"])
    world.set_object_pose("moka_pot_1", translation([0.0, 0.0, 0.04]) @ T)
    assert world.evaluate("lifted", ["moka_pot_1"])
    world.mark("moka_pot_1")
    assert not world.evaluate("lifted", ["moka_pot_1"]) and world.rise_m("moka_pot_1") == pytest.approx(0.0)


def test_knob_states(worlds: Worlds) -> None:
    world = worlds("stove_moka")
    world.reset(0)
    assert world.evaluate("turned_off", ["stove_1"]) and not world.evaluate("turned_on", ["stove_1"])
    world.set_joint_state("stove_1", 0.6)
    assert world.evaluate("turned_on", ["stove_1"]) and not world.evaluate("turned_off", ["stove_1"])
    world.step(240)
    assert world.evaluate("turned_on", ["stove_1"]), "the knob stays where it was turned"


def test_moka_pot_on_stove(worlds: Worlds) -> None:
    world = worlds("stove_moka")
    world.reset(0)
    S = world.object_pose("stove_1")
    assert not world.evaluate("on", ["moka_pot_1", "stove_1"])
    put(world, "moka_pot_1", S[0, 3] + 0.02, S[1, 3] - 0.02, 0.035)
    assert world.evaluate("on", ["moka_pot_1", "stove_1"]) and world.evaluate("settled", ["moka_pot_1"])


def test_holding_settled_and_release(worlds: Worlds) -> None:
    world = worlds("soup_cheese")
    world.reset(1)
    assert pick(world, "alphabet_soup_1", lift_m=0.05)
    assert world.evaluate("holding", ["alphabet_soup_1"]) and not world.evaluate("holding", ["ketchup_1"])
    assert not world.evaluate("settled", ["alphabet_soup_1"]), "in the hand"
    T = world.ee_pose()
    servo(world, T[:3, 3] - np.array([0.0, 0.0, 0.035]), T[:3, :3], CLOSE)
    world.release()
    assert world.holding() is None and world.ee_pose()[2, 3] > 0.15
    assert world.settle(3.0)
    assert world.evaluate("settled", ["alphabet_soup_1"]) and not world.evaluate(
        "lifted", ["alphabet_soup_1"]
    )


def test_a_can_lifted_against_a_neighbours_side_is_held_and_one_on_the_table_is_not(
    worlds: Worlds,
) -> None:
    # A neighbour brushed from the side carries nothing: the can lifted along a carton is held (with
    # "touches nothing else" a box lifted along the tall carton a place had put against it was never
    # held, and every retry of its pick failed). Lowered onto the table in the closed hand, it is not.
    world = worlds("soup_cheese")
    world.reset(1)
    assert pick(world, "alphabet_soup_1", lift_m=0.05)
    T_can = world.object_pose("alphabet_soup_1")
    y = float(T_can[1, 3]) + 0.12
    while not world.touching("alphabet_soup_1", "ketchup_1") and y > T_can[1, 3]:  # slid in, 1 mm a time
        y -= 0.001
        put(world, "ketchup_1", T_can[0, 3], y, 0.0, settle=False)
    assert world.touching("alphabet_soup_1", "ketchup_1")
    assert world.holding() == "alphabet_soup_1"
    T = world.ee_pose()
    servo(world, T[:3, 3] - np.array([0.0, 0.0, 0.06]), T[:3, :3], CLOSE)
    assert world.gripper_closed and world.holding() is None, "carried by the table"


def test_bad_predicates_are_errors(worlds: Worlds) -> None:
    world = worlds("stove_moka")
    with pytest.raises(ValueError, match="unknown predicate"):
        world.evaluate("near", ["moka_pot_1"])
    with pytest.raises(ValueError, match="takes 2"):
        world.evaluate("on", ["moka_pot_1"])
    with pytest.raises(KeyError, match="no object"):
        world.evaluate("lifted", ["teapot_1"])
    with pytest.raises(ValueError, match="needs a drawer"):
        world.evaluate("open", ["stove_1"])
    with pytest.raises(ValueError, match="needs a container"):
        world.evaluate("in", ["moka_pot_1", "stove_1"])


# -- Sound predicates: each false positive the loose predicates gave, next to its true positive. --------


def test_a_box_resting_on_the_baskets_wall_is_not_in_it(worlds: Worlds) -> None:
    world = worlds("soup_cheese")
    world.reset(0)
    B = world.object_pose("basket_1")
    model = world.entity("basket_1").model
    assert model.inner_box_m is not None
    wall_x = model.inner_box_m[1][0] + 0.004  # the middle of the 8 mm wall at the basket's +x end
    top = B @ np.array([wall_x, 0.0, model.height_m + 0.001, 1.0])
    world.set_object_pose(
        "cream_cheese_1", yaw_matrix(top[0], top[1], top[2], np.pi / 2 + float(np.arctan2(B[1, 0], B[0, 0])))
    )
    assert world.settle(3.0)
    T = world.object_pose("cream_cheese_1")
    assert T[2, 3] > B[2, 3] + model.height_m - 0.003, "the box still lies on the wall"
    assert not world.evaluate("in", ["cream_cheese_1", "basket_1"])
    inside = B @ np.array([0.06, 0.0, 0.012, 1.0])
    put(world, "cream_cheese_1", inside[0], inside[1], inside[2])
    assert world.evaluate("in", ["cream_cheese_1", "basket_1"])
    assert world.evaluate("settled", ["cream_cheese_1"])
    world.reset(0)


def test_in_needs_the_object_to_rest_in_the_container(worlds: Worlds) -> None:
    world = worlds("soup_cheese")
    world.reset(0)
    B = world.object_pose("basket_1")
    above = B @ np.array([0.06, 0.0, 0.03, 1.0])
    put(world, "alphabet_soup_1", above[0], above[1], above[2], settle=False)  # hanging inside the walls
    assert not world.evaluate("in", ["alphabet_soup_1", "basket_1"])
    assert not world.evaluate("settled", ["alphabet_soup_1"])
    assert world.settle(3.0)
    assert world.evaluate("in", ["alphabet_soup_1", "basket_1"])
    world.reset(0)


def test_a_box_on_a_box_in_the_basket_is_in_it(worlds: Worlds) -> None:
    world = worlds("table_org")
    world.reset(0)
    B = world.object_pose("basket_1")
    yaw = float(np.arctan2(B[1, 0], B[0, 0]))
    low, high = B @ np.array([0.05, 0.0, 0.012, 1.0]), B @ np.array([0.05, 0.0, 0.05, 1.0])
    world.set_object_pose("cream_cheese_1", yaw_matrix(low[0], low[1], low[2], yaw))
    world.set_object_pose("cream_cheese_2", yaw_matrix(high[0], high[1], high[2], yaw))
    assert world.settle(3.0)
    assert world.object_pose("cream_cheese_2")[2, 3] > world.object_pose("cream_cheese_1")[2, 3] + 0.03
    assert not world.touching("cream_cheese_2", "basket_1")
    assert world.evaluate("in", ["cream_cheese_2", "basket_1"]) and world.evaluate(
        "in", ["cream_cheese_1", "basket_1"]
    )
    world.reset(0)


def test_a_bowl_stacked_on_a_bowl_on_a_plate(worlds: Worlds) -> None:
    world = worlds("kitchen_org")
    world.reset(0)
    P = world.object_pose("plate_1")
    put(world, "black_bowl_1", P[0, 3], P[1, 3], P[2, 3] + 0.02)
    put(world, "black_bowl_2", P[0, 3], P[1, 3], P[2, 3] + 0.06)
    assert world.evaluate("on", ["black_bowl_1", "plate_1"])
    assert world.evaluate("on", ["black_bowl_2", "black_bowl_1"])
    assert not world.evaluate("on", ["black_bowl_2", "plate_1"]), "it rests on the bowl, not the plate"
    assert world.evaluate("settled", ["black_bowl_2"]) and world.evaluate("settled", ["black_bowl_1"])
    world.reset(0)


def test_beside_needs_the_same_support_as_the_reference(worlds: Worlds) -> None:
    world = worlds("mug_pudding")
    world.reset(0)
    P = world.object_pose("plate_1")
    put(world, "chocolate_pudding_1", P[0, 3], P[1, 3] + 0.16, 0.40, settle=False)
    assert not world.evaluate("right_of", ["chocolate_pudding_1", "plate_1"]), "40 cm in the air"
    put(world, "chocolate_pudding_1", P[0, 3], P[1, 3] - 0.16, -0.745)
    assert world.object_pose("chocolate_pudding_1")[2, 3] < -0.7
    assert not world.evaluate("left_of", ["chocolate_pudding_1", "plate_1"]), "on the floor under the table"
    put(world, "chocolate_pudding_1", P[0, 3], P[1, 3] - 0.16, 0.0)
    assert world.evaluate("left_of", ["chocolate_pudding_1", "plate_1"])
    world.reset(0)


def test_beside_a_stacked_bowl_is_beside_its_stack(worlds: Worlds) -> None:
    # The box stands on the table, the bowl on another bowl: they share the table beneath. (Asking
    # for a common *direct* support failed every place beside a stacked bowl.)
    world = worlds("kitchen_org")
    world.reset(0)
    B = world.object_pose("black_bowl_2")
    put(world, "black_bowl_1", B[0, 3], B[1, 3], 0.03)
    assert world.evaluate("on", ["black_bowl_1", "black_bowl_2"])
    put(world, "cream_cheese_1", B[0, 3], B[1, 3] - 0.13, 0.0)
    assert world.evaluate("left_of", ["cream_cheese_1", "black_bowl_1"])
    assert not world.evaluate("right_of", ["cream_cheese_1", "black_bowl_1"])
    put(world, "cream_cheese_1", B[0, 3], B[1, 3] - 0.13, 0.40, settle=False)
    assert not world.evaluate("left_of", ["cream_cheese_1", "black_bowl_1"]), "in the air"
    world.reset(0)


def test_a_can_lying_on_a_plate_is_on_it_by_the_middle_of_its_body(worlds: Worlds) -> None:
    # Lying, the can's origin (its bottom face) is 5 cm from the middle of its body: the middle counts.
    world = worlds("table_org")
    world.reset(0)
    P = world.object_pose("plate_1")
    lying = np.array(
        [[0.0, 0.0, 1.0, 0.0], [0.0, 1.0, 0.0, 0.0], [-1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
    )
    for shift_m, expected in ((0.0, True), (0.16, False)):
        T = lying.copy()
        # The axis along world +x from the origin: the body's middle 2 cm short of the plate's (or 14 beyond).
        T[:3, 3] = (P[0, 3] - 0.07 + shift_m, P[1, 3], 0.06)
        world.set_object_pose("alphabet_soup_1", T)
        assert world.settle(3.0)
        origin_off = float(np.hypot(*(world.object_pose("alphabet_soup_1")[:2, 3] - P[:2, 3])))
        assert world.evaluate("on", ["alphabet_soup_1", "plate_1"]) is expected, origin_off
        if expected:
            assert origin_off > 0.06  # the old test, by the origin (within 5 cm), said no
    world.reset(0)


def test_beside_a_drawer_is_beside_its_cabinet_on_the_table(worlds: Worlds) -> None:
    # The drawer hangs in its cabinet, carried by nothing: the object shares the cabinet's support.
    world = worlds("kitchen_org")
    world.reset(0)
    lo, _ = world.object_aabb("cabinet_1")
    x = float(world.object_pose("bottom_drawer")[0, 3])
    put(world, "cream_cheese_1", x, float(lo[1]) - 0.06, 0.0)
    assert world.evaluate("left_of", ["cream_cheese_1", "bottom_drawer"])
    assert not world.evaluate("right_of", ["cream_cheese_1", "bottom_drawer"])
    put(world, "cream_cheese_1", x, float(lo[1]) - 0.06, 0.40, settle=False)
    assert not world.evaluate("left_of", ["cream_cheese_1", "bottom_drawer"]), "40 cm in the air"
    put(world, "cream_cheese_1", x, float(lo[1]) - SIDE_BAND_M - 0.10, 0.0)
    assert not world.evaluate("left_of", ["cream_cheese_1", "bottom_drawer"]), "too far"
    world.reset(0)


def test_settled_needs_a_support(worlds: Worlds) -> None:
    world = worlds("stove_moka")
    world.reset(0)
    T = world.object_pose("moka_pot_1")
    world.set_object_pose("moka_pot_1", translation([0.0, 0.0, 0.30]) @ T)  # still, in the air
    assert world.at_rest("moka_pot_1") and not world.evaluate("settled", ["moka_pot_1"])
    world.set_object_pose("moka_pot_1", T)
    assert world.settle(2.0) and world.evaluate("settled", ["moka_pot_1"])
    world.reset(0)
