"""The world itself: scenes load and rest, the robot tracks trajectories and actions, cameras render,
a scripted top-down grasp lifts every graspable category, the knob turns and the drawer closes."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pybullet as p
import pytest
from conftest import SCENES
from scipy.spatial.transform import Rotation
from sim_scripted import CLOSE, pick, push_drawer_closed, servo, turn_knob

from runtime.sim import CameraConfig, SimWorld
from runtime.sim.arm import within_speed
from runtime.sim.bodies import HOME_Q_RAD, QD_MAX_RAD_S
from runtime.sim.world import CONTROL_HZ, MAX_DPOS_M

pytestmark = pytest.mark.sim
Worlds = Callable[[str], SimWorld]


NINE = (
    "stove_moka soup_cheese soup_tomato cheese_butter two_mugs mug_pudding kitchen_org cooking_prep table_org"
)


def test_the_nine_scenes_exist() -> None:
    assert sorted(NINE.split()) == SCENES


@pytest.mark.parametrize("scene", SCENES)
def test_scene_loads_and_comes_to_rest(worlds: Worlds, scene: str) -> None:
    world = worlds(scene)
    world.reset(7)
    for name in world.scene.objects:
        assert name in world.object_names()
    before = {n: world.object_pose(n)[:3, 3].copy() for n in world.object_names()}
    t0 = world.simulated_time_s
    world.step(2 * 240)
    assert world.simulated_time_s - t0 == pytest.approx(2.0)
    for name, p0 in before.items():
        drift = np.linalg.norm(world.object_pose(name)[:3, 3] - p0)
        assert drift < 0.005, f"{scene}: {name} drifted {drift * 1000:.1f} mm"
    for name in world.object_names():
        if world.category(name) not in ("drawer",):
            assert abs(world.object_pose(name)[2, 3]) < 0.005, f"{name} does not stand on the table"


def test_home_pose_is_face_down(worlds: Worlds) -> None:
    world = worlds("stove_moka")
    world.reset(0)
    T = world.ee_pose()
    assert T[:3, 2] @ np.array([0.0, 0.0, -1.0]) > 0.999
    np.testing.assert_allclose(world.joint_positions(), HOME_Q_RAD, atol=0.01)
    assert world.gripper_width_m() == pytest.approx(0.08, abs=0.002)
    assert world.holding() is None


def test_joint_trajectory_is_tracked(worlds: Worlds) -> None:
    world = worlds("stove_moka")
    world.reset(0)
    q0 = world.joint_positions()
    q1 = q0 + np.array([0.4, 0.2, -0.3, 0.3, 0.2, -0.2, 0.5])
    t_s = np.linspace(0.0, 1.5, 31)
    s = 0.5 - 0.5 * np.cos(np.pi * t_s / t_s[-1])
    world.execute_joint_trajectory(t_s, q0 + s[:, None] * (q1 - q0))
    assert np.max(np.abs(world.joint_positions() - q1)) < 0.01
    with pytest.raises(ValueError, match="q_rad"):
        world.execute_joint_trajectory(t_s, np.zeros((5, 7)))


def test_actions_move_the_end_effector_and_are_clipped(worlds: Worlds) -> None:
    world = worlds("stove_moka")
    world.reset(0)
    p0 = world.ee_pose()[:3, 3]
    world.apply_action([0.02, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0])
    world.step(24)
    moved = world.ee_pose()[:3, 3] - p0
    assert 0.8 * 0.02 < moved[0] < 1.1 * 0.02
    assert np.linalg.norm(moved[1:]) < 0.003
    p0 = world.ee_pose()[:3, 3]
    world.apply_action([1.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0])  # clipped to MAX_DPOS_M, then to joint speeds
    world.step(24)
    moved = world.ee_pose()[:3, 3] - p0
    assert 0.02 < moved[0] < 1.1 * MAX_DPOS_M
    assert np.linalg.norm(moved[1:]) < 0.005
    R0 = world.ee_pose()[:3, :3]
    for _ in range(3):
        world.apply_action([0.0, 0.0, 0.0, 0.0, 0.0, 0.1, -1.0])
    world.step(24)
    turned = Rotation.from_matrix(world.ee_pose()[:3, :3] @ R0.T).as_rotvec()
    assert turned[2] == pytest.approx(0.3, abs=0.03)
    world.apply_action([0.0] * 6 + [1.0])
    world.step(60)
    assert world.gripper_closed and world.gripper_width_m() < 0.005
    with pytest.raises(ValueError, match="7 finite"):
        world.apply_action([0.0] * 6)


def test_an_action_never_asks_a_joint_for_more_than_its_datasheet_speed() -> None:
    per_step = np.array(QD_MAX_RAD_S) / CONTROL_HZ
    q0 = np.array(HOME_Q_RAD)
    near = q0 + 0.5 * per_step * np.array([1, -1, 1, -1, 1, -1, 1])
    assert np.array_equal(within_speed(q0, near, CONTROL_HZ), near)
    flip = q0 + np.array([0.0, 0.05, 0.0, 0.4, 0.0, -0.2, 0.6])  # an IK answer on another branch
    q = within_speed(q0, flip, CONTROL_HZ)
    assert np.max(np.abs(q - q0) / per_step) == pytest.approx(1.0)
    unit = (flip - q0) / np.linalg.norm(flip - q0)
    assert np.allclose((q - q0) / np.linalg.norm(q - q0), unit)  # along the same line


GRASP_CASES = [
    ("soup_tomato", "alphabet_soup_1"),
    ("soup_tomato", "cream_cheese_1"),
    ("soup_tomato", "tomato_sauce_1"),
    ("soup_tomato", "butter_1"),
    ("soup_tomato", "ketchup_1"),
    ("soup_tomato", "milk_1"),
    ("soup_tomato", "orange_juice_1"),
    ("mug_pudding", "chocolate_pudding_1"),
    ("kitchen_org", "black_bowl_1"),
    ("stove_moka", "moka_pot_1"),
    ("mug_pudding", "white_mug_1"),
    ("two_mugs", "yellow_white_mug_1"),
    ("mug_pudding", "red_mug_1"),
]


def test_grasp_cases_cover_every_graspable_category(worlds: Worlds) -> None:
    categories = {worlds(s).category(n) for s, n in GRASP_CASES}
    graspable = {
        o.category for s in SCENES for o in worlds(s).scene.objects.values() if "graspable" in o.kinds
    }
    assert graspable <= categories


@pytest.mark.parametrize(("scene", "name"), GRASP_CASES)
def test_scripted_top_down_grasp_lifts(worlds: Worlds, scene: str, name: str) -> None:
    world = worlds(scene)
    world.reset(2)
    assert not world.evaluate("lifted", [name])
    assert pick(world, name)
    assert world.rise_m(name) >= 0.03
    assert world.holding() == name
    assert world.evaluate("lifted", [name]) and world.evaluate("holding", [name])
    tilt_deg = np.degrees(np.arccos(np.clip(world.object_pose(name)[2, 2], -1.0, 1.0)))
    assert tilt_deg < 20.0


def test_knob_turns_on_with_a_twist(worlds: Worlds) -> None:
    world = worlds("cooking_prep")
    world.reset(0)
    assert world.evaluate("turned_off", ["stove_1"])
    turn_knob(world, "stove_1")
    assert world.evaluate("turned_on", ["stove_1"]) and world.evaluate("turned_off", ["stove_2"])
    assert world.ee_pose()[2, 3] > world.switch_pose("stove_1")[2, 3] + 0.1, "retreated"


@pytest.mark.parametrize("speed_rad_s", [-3.0, -1.0, 1.0, 3.0])
def test_a_knob_driven_past_a_limit_stops_there(worlds: Worlds, speed_rad_s: float) -> None:
    """A knob pushed the wrong way (a finger closing beside its bar) or past its full turn stays within
    its joint's limits, from wherever in its range it starts; left alone there, it stays."""
    world = worlds("stove_moka")
    world.reset(0)
    e = world.entity("stove_1")
    assert e.model.joint is not None
    lower, upper = e.model.joint.lower, e.model.joint.upper
    for start in (0.0, 0.3, 1.0):
        world.set_joint_state("stove_1", start)
        # A strong velocity motor stands in for the hand (the knob's own friction motor is 0.05 N m).
        motor = {"targetVelocity": speed_rad_s, "force": 2.0, "physicsClientId": world.client_id}
        p.setJointMotorControl2(e.body_id, 0, p.VELOCITY_CONTROL, **motor)
        world.step(240 * 2)
        q = world.joint_state("stove_1")
        motor = {"targetVelocity": 0.0, "force": e.model.joint.friction, "physicsClientId": world.client_id}
        p.setJointMotorControl2(e.body_id, 0, p.VELOCITY_CONTROL, **motor)
        assert lower - 1e-6 <= q <= upper + 1e-6, f"from {start} at {speed_rad_s} rad/s: {q:.3f} rad"
        assert abs(q - (lower if speed_rad_s < 0 else upper)) < 0.01, f"from {start}: stopped at {q:.3f}"
        world.step(240)
        assert abs(world.joint_state("stove_1") - q) < 0.01, "moved on once let alone"


def test_drawer_closes_when_pushed(worlds: Worlds) -> None:
    world = worlds("kitchen_org")
    world.reset(0)
    assert world.evaluate("open", ["bottom_drawer"])
    push_drawer_closed(world, "bottom_drawer")
    assert world.evaluate("closed", ["bottom_drawer"]) and not world.evaluate("open", ["bottom_drawer"])


def test_render_both_cameras(worlds: Worlds) -> None:
    world = worlds("two_mugs")
    world.reset(0)
    view = world.render("agentview")
    assert view.rgb.shape == (128, 128, 3) and view.rgb.dtype == np.uint8
    assert view.seg.shape == (128, 128) and view.seg.dtype == np.int32
    visible = {view.seg_names[int(i)] for i in np.unique(view.seg)}
    assert {"white_mug_1", "plate_1", "plate_2", None} <= visible
    assert view.K[0, 0] > 0 and view.depth_m.min() > 0.0
    wrist = world.render("wrist")
    assert wrist.robot_mask.any(), "the fingers are in the wrist camera's view"
    np.testing.assert_allclose(wrist.T_world_cam[:3, 3], world.hand_pose()[:3, 3], atol=0.1)
    with pytest.raises(ValueError, match="unknown camera"):
        world.render("top")


def test_camera_size_is_configurable() -> None:
    from conftest import SCENES_DIR

    with SimWorld.from_manifest(SCENES_DIR / "stove_moka.yaml", camera=CameraConfig(64, 48)) as world:
        view = world.render("wrist")
        assert view.rgb.shape == (48, 64, 3) and view.seg.shape == (48, 64)
    assert world.client_id == -1


def test_a_stacked_bowl_stays_in_the_bowl_under_it(worlds: Worlds) -> None:
    """Two nested bowls standing still stay where they are: without friction anchors the pair crept
    centimetres across the table, and the upper bowl climbed out, within a dozen simulated seconds."""
    world = worlds("kitchen_org")
    world.reset(3641759404)
    T = world.object_pose("black_bowl_2").copy()
    T[1, 3] -= 0.3  # onto the bare table
    world.set_object_pose("black_bowl_2", T)
    T[2, 3] += 0.035
    world.set_object_pose("black_bowl_3", T)
    world.settle(2.0)
    lower, upper = world.object_pose("black_bowl_2")[:3, 3], world.object_pose("black_bowl_3")[:3, 3]
    world.step(240 * 12)
    assert np.linalg.norm(world.object_pose("black_bowl_2")[:3, 3] - lower) < 0.01
    assert np.linalg.norm(world.object_pose("black_bowl_3")[:3, 3] - upper) < 0.02
    assert world.evaluate("on", ("black_bowl_3", "black_bowl_2"))


@pytest.mark.parametrize("name", ["ketchup_1", "orange_juice_1", "alphabet_soup_1"])
def test_a_held_object_stays_in_the_middle_of_the_fingers_as_the_hand_swings(
    worlds: Worlds, name: str
) -> None:
    # Uncoupled fingers let a sideways push slide both of them, and the object, across the hand: a
    # carton ended 2 cm off the middle, then 2 cm off the other side, and a place let it go on a rim.
    world = worlds("soup_tomato")
    world.reset(3)
    assert pick(world, name)
    T = world.ee_pose()
    across = T[:3, 1]  # the fingers close along the end effector's y
    for k in range(6):
        side = 0.06 if k % 2 == 0 else -0.06
        servo(world, T[:3, 3] + side * across, T[:3, :3], CLOSE)
        offset = float((world.object_pose(name)[:3, 3] - world.ee_pose()[:3, 3]) @ across)
        assert abs(offset) < 0.006, (k, offset)
    assert world.holding() == name
