"""The scripted controllers on a kinematic end effector: object-frame plans, frame invariance, termination.

The kinematic robot tracks every delta action exactly (no physics), so these tests check the controller
math alone; ``test_bench_sim.py`` runs the same controllers in the pybullet world.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from runtime.geometry import exp_so3, inverse, make_pose, rot_z
from runtime.interaction.grasps import GRASPS, KNOBS, RELEASES
from runtime.interaction.phases import EXTRA_HELD, EXTRA_KNOB, EXTRA_RELATION
from runtime.interaction.policy import CHUNK, Observation, SkillPolicy
from runtime.interaction.scripted import Noise, ScriptedPolicy
from runtime.interaction.servo import face_down
from runtime.sim.models import model


class KinematicRobot:
    """An end effector that executes delta actions exactly; an optional wall stops it along -x."""

    def __init__(self, T_world_ee: np.ndarray, wall_x_m: float | None = None) -> None:
        self.T = T_world_ee.copy()
        self.width_m = 0.08
        self.wall_x_m = wall_x_m
        self.gripper: list[float] = []

    def apply(self, a: np.ndarray) -> None:
        self.T[:3, :3] = exp_so3(a[3:6]) @ self.T[:3, :3]
        self.T[:3, 3] += a[:3]
        if self.wall_x_m is not None:
            self.T[0, 3] = max(self.T[0, 3], self.wall_x_m)
        self.width_m = 0.0 if a[6] > 0 else 0.08
        self.gripper.append(float(a[6]))


def _observe(
    robot: KinematicRobot, T_world_obj: np.ndarray, skill: str, category: str, **extras: Any
) -> Observation:
    return Observation(
        wrist_rgb=np.zeros((0, 0, 3), np.uint8),
        T_obj_ee=inverse(T_world_obj) @ robot.T,
        gripper=robot.width_m,
        instruction="do it",
        skill=skill,
        category=category,
        extras=extras,
        T_world_ee=robot.T.copy(),
    )


def _run(
    policy: SkillPolicy,
    robot: KinematicRobot,
    T_world_obj: np.ndarray,
    skill: str,
    category: str,
    max_chunks: int = 80,
    **extras: Any,
) -> list[np.ndarray]:
    """Run to the empty chunk; the end-effector poses in the object frame after every step."""
    policy.reset("do it")
    path = []
    for _ in range(max_chunks):
        chunk = policy.act(_observe(robot, T_world_obj, skill, category, **extras))
        assert chunk.ndim == 2 and chunk.shape[1] == 7 and chunk.shape[0] <= CHUNK
        if chunk.shape[0] == 0:
            return path
        for a in chunk:
            robot.apply(a)
            path.append(inverse(T_world_obj) @ robot.T)
    raise AssertionError("the policy never finished")


def _start(T_world_obj: np.ndarray, offset_m: tuple[float, float, float], yaw_rad: float = 0.0) -> np.ndarray:
    return T_world_obj @ make_pose(face_down(yaw_rad), offset_m)


def test_pick_descends_closes_and_lifts_in_the_object_frame() -> None:
    T_obj = make_pose(rot_z(0.4), (0.5, 0.1, 0.0))
    robot = KinematicRobot(_start(T_obj, (0.0, 0.0, 0.15)))
    policy = ScriptedPolicy()
    assert policy.phase is None
    path = _run(policy, robot, T_obj, "pick", "cream_cheese")
    assert policy.phase is None  # every phase done
    z = np.array([T[2, 3] for T in path])
    grasp_z = GRASPS["cream_cheese"].center_ee_m[2]
    closing = [i for i, g in enumerate(robot.gripper) if g > 0]
    assert closing, "the gripper never closed"
    first = closing[0]
    assert abs(z[first] - grasp_z) < 0.004  # closed at the grasp height
    assert all(g > 0 for g in robot.gripper[first:])  # and stayed closed
    assert z[-1] > grasp_z + 0.09  # lifted
    assert np.allclose(path[-1][:2, 3], 0.0, atol=0.01)


def test_trajectories_are_the_same_in_every_object_frame() -> None:
    paths = []
    for pose in (make_pose(rot_z(0.0), (0.5, 0.0, 0.0)), make_pose(rot_z(2.1), (0.3, -0.4, 0.05))):
        robot = KinematicRobot(_start(pose, (0.01, -0.02, 0.2), 0.05))
        paths.append(np.array(_run(ScriptedPolicy(), robot, pose, "pick", "moka_pot")))
    assert paths[0].shape == paths[1].shape
    assert np.allclose(paths[0], paths[1], atol=1e-9)


@pytest.mark.parametrize(
    ("target", "relation", "held"), [("basket", "in", "alphabet_soup"), ("plate", "on", "black_bowl")]
)
def test_place_puts_the_held_object_at_the_release_point(target: str, relation: str, held: str) -> None:
    T_obj = make_pose(rot_z(-0.7), (0.45, 0.2, 0.0))
    robot = KinematicRobot(_start(T_obj, (0.0, 0.0, 0.25)))
    policy = ScriptedPolicy()
    path = _run(policy, robot, T_obj, "place", target, **{EXTRA_RELATION: relation, EXTRA_HELD: held})
    opened = robot.gripper.index(-1.0, robot.gripper.index(1.0))
    held_origin = path[opened] @ np.append(GRASPS[held].center_ee_m, 1.0)
    assert np.allclose(held_origin[:3], RELEASES[(target, relation)].point_m, atol=0.005)
    assert path[-1][2, 3] > path[opened][2, 3] + 0.07  # retreated upwards


def test_right_of_is_world_plus_y_whatever_the_target_yaw() -> None:
    T_obj = make_pose(rot_z(np.pi / 2), (0.5, 0.0, 0.0))  # the plate's +x points along world +y
    robot = KinematicRobot(_start(T_obj, (0.0, 0.0, 0.22)))
    extras = {EXTRA_RELATION: "right_of", EXTRA_HELD: "chocolate_pudding"}
    path = _run(ScriptedPolicy(), robot, T_obj, "place", "plate", **extras)
    opened = robot.gripper.index(-1.0, robot.gripper.index(1.0))
    world = T_obj @ path[opened] @ np.append(GRASPS["chocolate_pudding"].center_ee_m, 1.0)
    assert world[1] == pytest.approx(0.17, abs=0.005)
    assert world[0] == pytest.approx(0.5, abs=0.005)


def test_push_stops_when_the_drawer_stops() -> None:
    T_obj = make_pose(rot_z(np.pi), (0.6, 0.0, 0.05))  # drawer front facing the robot (-x in the world)
    wall = 0.6 - 0.10  # the fully closed drawer: the fingers cannot pass this world x
    robot = KinematicRobot(_start(T_obj, (0.18, 0.0, 0.10)), wall_x_m=None)
    policy = ScriptedPolicy()
    # In this drawer frame closing moves the fingers along world +x; a wall there stops them.
    robot.wall_x_m = None
    path: list[np.ndarray] = []
    policy.reset("close it")
    for _ in range(80):
        chunk = policy.act(_observe(robot, T_obj, "close", "drawer"))
        if chunk.shape[0] == 0:
            break
        for a in chunk:
            robot.apply(a)
            robot.T[0, 3] = min(robot.T[0, 3], wall)
            path.append(robot.T.copy())
    else:
        raise AssertionError("the push never ended")
    xs = np.array([T[0, 3] for T in path])
    assert xs.max() == pytest.approx(wall)
    assert len(path) < 60 * 2  # it stopped on the stall, not after the whole 26 cm stroke


def test_twist_turns_the_gripper_about_the_knob_axis() -> None:
    T_obj = make_pose(rot_z(0.3), (0.4, 0.2, 0.0))
    robot = KinematicRobot(_start(T_obj, (0.0, 0.0, 0.20)))
    path = _run(ScriptedPolicy(), robot, T_obj, "turn_on", "stove")
    closed = [i for i, g in enumerate(robot.gripper) if g > 0]
    R0, R1 = path[closed[0]][:3, :3], path[closed[-1]][:3, :3]
    turn = np.arctan2((R1 @ R0.T)[1, 0], (R1 @ R0.T)[0, 0])
    assert turn == pytest.approx(KNOBS["stove"].turn_rad, abs=0.06)
    assert np.allclose(path[closed[-1]][:3, 3], path[closed[0]][:3, 3], atol=0.004)


@pytest.mark.parametrize(("skill", "knob_rad", "goal_rad"), [("turn_off", 0.7, 0.0), ("turn_on", 0.3, None)])
def test_twist_grips_the_knob_where_it_stands(skill: str, knob_rad: float, goal_rad: float | None) -> None:
    # A turn_off planned for the full on angle came down across a bar a short turn_on had left at 0.73 rad.
    T_obj = make_pose(rot_z(0.3), (0.4, 0.2, 0.0))
    robot = KinematicRobot(_start(T_obj, (0.0, 0.0, 0.20)))
    path = _run(ScriptedPolicy(), robot, T_obj, skill, "stove", **{EXTRA_KNOB: knob_rad})
    closed = [i for i, g in enumerate(robot.gripper) if g > 0]

    def yaw_mod_pi(T: np.ndarray) -> float:
        yaw = float(np.arctan2(T[1, 0], T[0, 0]))
        return float(np.angle(np.exp(2j * yaw)) / 2.0)  # the grasp and its half turn are one

    goal = KNOBS["stove"].turn_rad if goal_rad is None else goal_rad
    assert yaw_mod_pi(path[closed[0]]) == pytest.approx(knob_rad, abs=0.05)
    assert yaw_mod_pi(path[closed[-1]]) == pytest.approx(goal, abs=0.06)


def test_noise_perturbs_and_level_zero_is_the_clean_policy() -> None:
    T_obj = make_pose(rot_z(0.2), (0.5, 0.0, 0.0))
    clean = _run(ScriptedPolicy(), KinematicRobot(_start(T_obj, (0, 0, 0.15))), T_obj, "pick", "butter")
    zero = _run(
        ScriptedPolicy(Noise.at_level(0.0)),
        KinematicRobot(_start(T_obj, (0, 0, 0.15))),
        T_obj,
        "pick",
        "butter",
    )
    noisy_policy = ScriptedPolicy(Noise.at_level(1.0), rng=np.random.default_rng(5))
    noisy = _run(noisy_policy, KinematicRobot(_start(T_obj, (0, 0, 0.15))), T_obj, "pick", "butter")
    assert np.allclose(np.array(clean), np.array(zero))
    assert not np.allclose(clean[-1], noisy[-1], atol=1e-3)
    with pytest.raises(ValueError, match="non-negative"):
        Noise.at_level(-1.0)


def test_unknown_skill_or_category_is_an_error() -> None:
    T_obj = np.eye(4)
    robot = KinematicRobot(_start(T_obj, (0, 0, 0.2)))
    policy = ScriptedPolicy()
    policy.reset("x")
    with pytest.raises(ValueError, match="no controller for skill `juggle`"):
        policy.act(_observe(robot, T_obj, "juggle", "ball"))
    policy.reset("x")
    with pytest.raises(ValueError, match="no scripted knob"):
        policy.act(_observe(robot, T_obj, "turn_on", "lamp"))


@pytest.mark.parametrize("category", ["alphabet_soup", "cream_cheese", "moka_pot"])
def test_a_lying_object_is_grasped_from_above_across_its_body(category: str) -> None:
    from runtime.interaction.phases import _pick_turned

    # The object lies on its side: its z (the can's axis, the box's height) along the world's (1, 1, 0).
    R_world_obj = rot_z(np.pi / 4) @ np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
    T_world_obj = make_pose(R_world_obj, (0.5, 0.0, 0.03))
    T_world_ee = make_pose(rot_z(0.3) @ np.diag([1.0, -1.0, -1.0]), (0.5, 0.0, 0.3))
    T_obj_ee = np.linalg.inv(T_world_obj) @ T_world_ee
    phases = _pick_turned(category, T_obj_ee, R_world_obj, np.zeros(3), GRASPS[category].center_ee_m[2])
    assert [p.name for p in phases] == ["pregrasp", "descend", "close", "lift"]
    R_world_ee = R_world_obj @ phases[1].R_target
    assert np.allclose(R_world_ee[:, 2], [0.0, 0.0, -1.0])  # face down
    closing = R_world_ee[:, 1]
    assert abs(closing[2]) < 1e-9  # the fingers close horizontally
    if GRASPS[category].round_body:  # square to a can's (or the moka pot's) axis
        assert abs(closing @ R_world_obj[:, 2]) < 1e-9
    else:  # along a box's thinner horizontal side: here its height, now lying horizontal
        assert abs(abs(closing @ R_world_obj[:, 2]) - 1.0) < 1e-9
    lift = R_world_obj @ (phases[3].target_m - phases[2].target_m)
    assert np.allclose(lift, [0.0, 0.0, 0.10])  # straight up in the world


def test_a_mug_lying_is_grasped_across_its_body_above_its_axis() -> None:
    from runtime.interaction.phases import plan

    grasp = GRASPS["red_mug"]
    # On its side, its axis along the world's (1, 1, 0) at its radius above the table, the handle up.
    R_world_obj = rot_z(np.pi / 4) @ np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
    R_world_obj = R_world_obj @ rot_z(-np.pi / 2)
    assert np.allclose(R_world_obj[:, 0], [0.0, 0.0, 1.0])
    T_world_obj = make_pose(R_world_obj, (0.5, 0.0, 0.04))
    robot = KinematicRobot(make_pose(rot_z(0.1) @ np.diag([1.0, -1.0, -1.0]), (0.5, 0.0, 0.25)))
    phases = plan(_observe(robot, T_world_obj, "pick", "red_mug"), np.zeros(3))
    assert [p.name for p in phases] == ["pregrasp", "descend", "close", "lift"]
    tcp_world = (T_world_obj @ np.r_[phases[2].target_m, 1.0])[:3]
    axis_point = (T_world_obj @ np.array([0.0, 0.0, grasp.along_lying_m, 1.0]))[:3]
    assert np.allclose(tcp_world - axis_point, [0.0, 0.0, grasp.lying_above_axis_m])
    # The fingertips close inside the hand's 8 cm opening: the body's chord there is narrower.
    tips_above_axis = grasp.lying_above_axis_m - 0.011
    assert 2.0 * np.sqrt(0.040**2 - tips_above_axis**2) < 0.076
    R_world_ee = R_world_obj @ phases[1].R_target
    assert np.allclose(R_world_ee[:, 2], [0.0, 0.0, -1.0])  # face down
    assert abs(R_world_ee[:, 1] @ R_world_obj[:, 2]) < 1e-9  # closing square to its axis


@pytest.mark.parametrize(
    "category",
    [
        "cream_cheese",
        "butter",
        "chocolate_pudding",
        "alphabet_soup",
        "tomato_sauce",
        "ketchup",
        "milk",
        "orange_juice",
    ],
)
def test_a_box_or_can_upside_down_is_grasped_as_high_above_the_table_as_upright(category: str) -> None:
    from runtime.interaction.phases import plan

    grasp = GRASPS[category]
    assert grasp.height_m is not None
    # Turned over about its x (its long side): the origin (its bottom centre) is now on top.
    R_world_obj = rot_z(0.4) @ np.diag([1.0, -1.0, -1.0])
    T_world_obj = make_pose(R_world_obj, (0.5, 0.1, grasp.height_m))
    robot = KinematicRobot(make_pose(rot_z(0.1) @ np.diag([1.0, -1.0, -1.0]), (0.5, 0.1, 0.25)))
    phases = plan(_observe(robot, T_world_obj, "pick", category), np.zeros(3))
    assert [p.name for p in phases] == ["pregrasp", "descend", "close", "lift"]
    grasp_world = T_world_obj @ np.r_[phases[2].target_m, 1.0]
    assert grasp_world[2] == pytest.approx(grasp.center_ee_m[2])  # above the face it stands on
    R_world_ee = R_world_obj @ phases[1].R_target
    assert np.allclose(R_world_ee[:, 2], [0.0, 0.0, -1.0])  # face down
    assert abs(R_world_ee[2, 1]) < 1e-9  # the fingers close horizontally
    if not grasp.round_body:  # across a box's narrower side (either of a square one's)
        hx, hy = model(category).half_footprint_m
        narrow = [k for k, h in enumerate((hx, hy)) if h <= min(hx, hy)]
        assert any(abs(abs(R_world_ee[:, 1] @ R_world_obj[:, k]) - 1.0) < 1e-9 for k in narrow)
    assert phases[1].guard_tip is grasp.tip_guard
    lift = R_world_obj @ (phases[3].target_m - phases[2].target_m)
    assert np.allclose(lift, [0.0, 0.0, 0.10])  # straight up in the world


def _pick_with_tip(tip_from_step: int | None) -> tuple[ScriptedPolicy, KinematicRobot, list[float]]:
    """A moka-pot pick whose reference object reports tipping over from ``tip_from_step`` on (None:
    never); the policy, the robot (its gripper commands) and the end effector's height per step."""
    T_obj = make_pose(rot_z(0.2), (0.5, 0.0, 0.0))
    robot = KinematicRobot(_start(T_obj, (0.0, 0.0, 0.2)))
    policy = ScriptedPolicy()
    policy.reset("pick up the moka pot")
    heights: list[float] = []
    for _ in range(80):
        tip = 0.4 if tip_from_step is not None and len(heights) >= tip_from_step else 0.0
        chunk = policy.act(_observe(robot, T_obj, "pick", "moka_pot", reference_tip_rad=tip))
        if chunk.shape[0] == 0:
            return policy, robot, heights
        for a in chunk:
            robot.apply(a)
            heights.append(float(robot.T[2, 3]))
    raise AssertionError("the policy never finished")


def test_a_guarded_pick_backs_off_open_when_its_object_tips() -> None:
    from runtime.interaction.scripted import BACK_OFF_DZ_M

    _, robot, _ = _pick_with_tip(None)
    closes = next(i for i, g in enumerate(robot.gripper) if g > 0)  # standing still, the pot is grasped
    tips = closes // 2  # on the way down
    policy, robot, heights = _pick_with_tip(tips)
    assert policy.phase is None
    assert all(g < 0 for g in robot.gripper), "a pick that gave up never closes the gripper"
    lowest = int(np.argmin(heights))
    assert lowest >= tips and heights[-1] >= heights[lowest] + BACK_OFF_DZ_M - 0.015  # and rose again


def test_an_unguarded_pick_ignores_the_tip_and_a_missing_tip_is_no_tip() -> None:
    T_obj = make_pose(rot_z(0.2), (0.5, 0.0, 0.0))
    for category, extras in (("cream_cheese", {"reference_tip_rad": 0.4}), ("moka_pot", {})):
        robot = KinematicRobot(_start(T_obj, (0.0, 0.0, 0.15)))
        _run(ScriptedPolicy(), robot, T_obj, "pick", category, **extras)
        assert any(g > 0 for g in robot.gripper)  # it closed on the object


def test_a_can_lying_against_a_wall_is_rolled_away_then_grasped_where_it_lies_now() -> None:
    from runtime.interaction.observation import EXTRA_REFERENCE_NOW
    from runtime.interaction.phases import EXTRA_CROWDED, plan

    # The can lies along world x; the wall is at its -y side, where a finger would have to go.
    R_world_obj = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
    T_world_obj = make_pose(R_world_obj, (0.5, -0.2, 0.033))
    robot = KinematicRobot(make_pose(np.diag([1.0, -1.0, -1.0]), (0.5, -0.15, 0.25)))
    observation = _observe(robot, T_world_obj, "pick", "alphabet_soup", **{EXTRA_CROWDED: (0.0, -1.0)})
    names = [p.name for p in plan(observation, np.zeros(3))]
    assert names[0].startswith("nudge") and names[-1] == "replan"
    along = _observe(robot, T_world_obj, "pick", "alphabet_soup", **{EXTRA_CROWDED: (1.0, 0.0)})
    assert [p.name for p in plan(along, np.zeros(3))] == ["pregrasp", "descend", "close", "lift"]
    # It rolled 3 cm away from the wall (world +y): the fingers close on it there.
    T_now = make_pose(R_world_obj, (0.5, -0.17, 0.033))
    extras = {EXTRA_CROWDED: (0.0, -1.0), EXTRA_REFERENCE_NOW: inverse(T_world_obj) @ T_now}
    path = [
        T_world_obj @ T for T in _run(ScriptedPolicy(), robot, T_world_obj, "pick", "alphabet_soup", **extras)
    ]
    # The closed fingertips pressed on its top and moved away from the wall (+y) before the grasp.
    assert min(T[1, 3] for T in path if T[2, 3] < 0.08) < -0.2 + 0.01
    lowest = min(float(T[2, 3]) for T in path)
    assert lowest == pytest.approx(0.033, abs=0.004)  # the grasp, at the can's axis
    grasp = next(T for T in path if abs(T[2, 3] - lowest) < 1e-3)
    assert grasp[1, 3] == pytest.approx(-0.17, abs=0.004)


def test_a_lying_can_is_nudged_from_the_nearest_neighbour_on_a_fingers_side_not_the_nearest_of_all() -> None:
    from runtime.interaction.phases import EXTRA_CROWDED, EXTRA_CROWDED_ALL, plan

    # The can lies along world x; the nearest neighbour is off its end (+x), off the fingers' line; the
    # next one, a wall, is at its -y side, where a finger would have to go.
    R_world_obj = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
    T_world_obj = make_pose(R_world_obj, (0.5, -0.2, 0.033))
    robot = KinematicRobot(make_pose(np.diag([1.0, -1.0, -1.0]), (0.5, -0.15, 0.25)))
    both = {EXTRA_CROWDED: (1.0, 0.0), EXTRA_CROWDED_ALL: ((1.0, 0.0), (0.0, -1.0))}
    observation = _observe(robot, T_world_obj, "pick", "alphabet_soup", **both)
    phases = {p.name: p for p in plan(observation, np.zeros(3))}
    assert "nudge" in phases and "replan" in phases and "pregrasp" not in phases
    # The closed fingertips move away from the wall (world +y), not from the end neighbour.
    move = R_world_obj @ (phases["nudge"].target_m - phases["nudge press"].target_m)
    assert move[1] > 0.05 and abs(move[0]) < 1e-6
    # Both off the fingers' line: the grasp as for a can with no neighbour.
    off = {EXTRA_CROWDED: (1.0, 0.0), EXTRA_CROWDED_ALL: ((1.0, 0.0), (-1.0, 0.0))}
    observation = _observe(robot, T_world_obj, "pick", "alphabet_soup", **off)
    assert [p.name for p in plan(observation, np.zeros(3))] == ["pregrasp", "descend", "close", "lift"]


def test_a_nudged_object_is_grasped_where_it_comes_to_rest_not_where_it_was_let_go() -> None:
    # A mug rolled off the basket's wall rocked on its handle for a second; planned from its pose when
    # the fingers rose off it, the grasp put a finger on it, and it hung 40 degrees tilted in the hand.
    from runtime.interaction.observation import EXTRA_REFERENCE_NOW
    from runtime.interaction.phases import EXTRA_CROWDED

    R_world_obj = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])  # along world x
    T_world_obj = make_pose(R_world_obj, (0.5, -0.2, 0.04))
    robot = KinematicRobot(make_pose(np.diag([1.0, -1.0, -1.0]), (0.5, -0.15, 0.25)))
    policy = ScriptedPolicy()
    policy.reset("do it")
    y_now, rolled, path = -0.17, 0, []
    for _ in range(120):
        if policy.phase == "nudge settle" and rolled < 5:  # still rolling away, 1 cm a chunk
            y_now, rolled = y_now + 0.01, rolled + 1
        T_now = make_pose(R_world_obj, (0.5, y_now, 0.04))
        extras = {EXTRA_CROWDED: (0.0, -1.0), EXTRA_REFERENCE_NOW: inverse(T_world_obj) @ T_now}
        chunk = policy.act(_observe(robot, T_world_obj, "pick", "red_mug", **extras))
        if chunk.shape[0] == 0:
            break
        for a in chunk:
            robot.apply(a)
            path.append((robot.T.copy(), rolled))
    assert rolled == 5 and policy.phase is None
    closes = next(i for i, g in enumerate(robot.gripper) if i > 0 and g > 0 and robot.gripper[i - 1] < 0)
    T_close, rolled_then = path[closes]
    assert rolled_then == 5  # planned once it had stopped
    assert T_close[1, 3] == pytest.approx(-0.12, abs=0.004)  # over where it rests, not where it was


def test_a_mug_on_its_rim_is_dragged_over_away_from_the_robot_then_picked_again() -> None:
    from runtime.interaction.phases import plan

    R_world_obj = np.diag([1.0, -1.0, -1.0])  # on its rim: its z axis down, its bottom 9 cm up
    T_world_obj = make_pose(R_world_obj, (0.5, 0.1, 0.09))
    robot = KinematicRobot(make_pose(np.diag([1.0, -1.0, -1.0]), (0.5, 0.1, 0.3)))
    phases = {p.name: p for p in plan(_observe(robot, T_world_obj, "pick", "red_mug"), np.zeros(3))}
    assert list(phases)[-1] == "replan" and "pregrasp" not in phases
    press = R_world_obj @ phases["tip press"].target_m + T_world_obj[:3, 3]
    end = R_world_obj @ phases["tip"].target_m + T_world_obj[:3, 3]
    assert press[2] == pytest.approx(0.09, abs=0.005)  # the fingertips on its top
    away = np.array([0.5, 0.1]) / np.linalg.norm([0.5, 0.1])
    assert float((press[:2] - T_world_obj[:2, 3]) @ away) > 0.0  # off its axis, away from the robot
    assert float((end - press)[:2] @ away) > 0.05 and abs(end[2] - press[2]) < 1e-6
    assert phases["tip settle"].until_rest and phases["tip settle"].gripper < 0


def test_a_mug_a_nudge_stood_on_its_rim_is_dragged_over_when_the_pick_plans_again() -> None:
    from runtime.interaction.phases import replanned_pick

    R_world_obj = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])  # lying along world x
    T_world_obj = make_pose(R_world_obj, (0.5, -0.2, 0.04))
    T_world_rim = make_pose(np.diag([1.0, -1.0, -1.0]), (0.52, -0.15, 0.09))  # now on its rim
    T_ee = inverse(T_world_obj) @ make_pose(np.diag([1.0, -1.0, -1.0]), (0.5, -0.15, 0.2))
    live = inverse(T_world_obj) @ T_world_rim
    names = [p.name for p in replanned_pick("red_mug", T_ee, R_world_obj, live, np.zeros(3), T_world_obj)]
    assert names[0] == "tip above" and names[-1] == "replan"
    # Without the frame in the world it cannot tell away from the robot: the upright pick, as before.
    names = [p.name for p in replanned_pick("red_mug", T_ee, R_world_obj, live, np.zeros(3))]
    assert names[0] == "pregrasp"


@pytest.mark.parametrize("yaw_world", [float(np.pi / 2.0), 0.3, -2.5, 0.7 + float(np.pi)])
def test_a_rim_grasp_closes_on_the_side_and_at_the_height_it_is_told(yaw_world: float) -> None:
    # The hand arrives at world yaw 0.7 (the bowl's own): -2.5 and 0.7 + pi lie about a half turn away.
    T_obj = make_pose(rot_z(0.7), (0.5, 0.1, 0.0))
    robot = KinematicRobot(_start(T_obj, (0.0, 0.0, 0.15)))
    rim = (yaw_world, 0.01)
    path = _run(ScriptedPolicy(), robot, T_obj, "pick", "black_bowl", rim_grasp=rim)
    first = next(i for i, g in enumerate(robot.gripper) if g > 0)
    grasp = GRASPS["black_bowl"]
    T_close = path[first]
    assert abs(T_close[2, 3] - (grasp.center_ee_m[2] + 0.01)) < 0.004  # 1 cm higher than nominal
    # The rim point lies 6.1 cm from the bowl's middle, against the direction face_down(yaw_world)
    # closes the fingers along, (sin yaw, -cos yaw): at pi/2, on the side toward the robot.
    side_world = T_obj[:3, :3] @ T_close[:3, 3]
    side_world[2] = 0.0
    closing = np.array([np.sin(yaw_world), -np.cos(yaw_world), 0.0])
    assert np.allclose(side_world, -grasp.center_ee_m[1] * closing, atol=0.004)
    # The hand closes along that line, at the yaw or its half turn, whichever is nearer its arrival:
    # it never turns more than a quarter turn about its fingers.
    R_world_ee = T_obj[:3, :3] @ T_close[:3, :3]
    assert abs(float(R_world_ee[:, 1] @ closing)) > 0.99
    hand_yaw = float(np.arctan2(R_world_ee[1, 0], R_world_ee[0, 0]))
    assert abs(float(np.angle(np.exp(2j * (hand_yaw - yaw_world))))) < 0.1
    assert abs(float(np.angle(np.exp(1j * (hand_yaw - 0.7))))) < np.pi / 2.0 + 0.05


@pytest.mark.parametrize("category", ["black_bowl", "alphabet_soup"])
def test_an_upright_pick_of_a_tilted_object_lifts_straight_up_in_the_world(category: str) -> None:
    # A bowl nested in another stands tilted (12 degrees here); a lift along its own axis went 2 cm
    # sideways per 10 cm up, pressing it into the lower bowl's wall, and the lower one came up with it.
    tilt = exp_so3(np.array([np.radians(12.0), 0.0, 0.0]))
    T_obj = make_pose(tilt @ rot_z(0.7), (0.5, 0.1, 0.03))
    robot = KinematicRobot(_start(T_obj, (0.0, 0.0, 0.15)))
    path = _run(ScriptedPolicy(), robot, T_obj, "pick", category)
    first = next(i for i, g in enumerate(robot.gripper) if g > 0)
    rise = T_obj[:3, :3] @ (path[-1][:3, 3] - path[first][:3, 3])  # in the world
    assert rise[2] > 0.09  # lifted
    assert float(np.hypot(rise[0], rise[1])) < 0.005  # and not sideways


@pytest.mark.parametrize("tilt_deg", [0.0, 12.0, 23.0, 40.0])
def test_a_bowl_held_tilted_is_let_go_level_over_another_bowl(tilt_deg: float) -> None:
    # A bowl hangs tilted in the hand from its rim grasp; over another bowl the hand turns so that the
    # bowl's axis is upright (at most LEVEL_MAX_RAD), its origin at the release point.
    from runtime.interaction.phases import EXTRA_HELD_AXIS, LEVEL_MAX_RAD

    tilt = exp_so3(np.array([np.radians(tilt_deg), 0.0, 0.0]))
    up_ee = face_down(0.0).T @ tilt @ np.array([0.0, 0.0, 1.0])  # the bowl's axis, in the hand
    origin_ee = np.array([0.0, 0.061, 0.04])
    T_target = make_pose(rot_z(0.3), (0.5, 0.1, 0.0))
    robot = KinematicRobot(_start(T_target, (0.0, 0.0, 0.25)))
    extras = {EXTRA_RELATION: "on", EXTRA_HELD: "black_bowl", EXTRA_HELD_AXIS: (*origin_ee, *up_ee)}
    path = _run(ScriptedPolicy(), robot, T_target, "stack", "black_bowl", **extras)
    first = next(i for i, g in enumerate(robot.gripper) if g < 0)
    T_release = path[first]
    turned = np.radians(tilt_deg) if np.radians(tilt_deg) <= LEVEL_MAX_RAD else LEVEL_MAX_RAD
    up = T_release[:3, :3] @ up_ee
    assert (
        abs(float(np.degrees(np.arccos(np.clip(up[2], -1.0, 1.0)))) - (tilt_deg - np.degrees(turned))) < 1.0
    )
    if tilt_deg <= np.degrees(LEVEL_MAX_RAD):
        release = np.array(RELEASES[("black_bowl", "on")].point_m)
        assert np.allclose(T_release[:3, :3] @ origin_ee + T_release[:3, 3], release, atol=0.004)


class _OffsetPlace(ScriptedPolicy):
    """The clean policy with one fixed release offset (3,, in the target's frame) for every execution."""

    def __init__(self, offset_m: tuple[float, float, float]) -> None:
        super().__init__()
        self.fixed_offset_m = np.array(offset_m)

    def reset(self, instruction: str) -> None:
        super().reset(instruction)
        self._offset_m = self.fixed_offset_m.copy()


class _RimRobot(KinematicRobot):
    """A kinematic end effector that cannot go below ``rim_z_m`` (world) within ``radius_m`` of ``rim_xy``:
    the held object's bottom resting on a container's rim."""

    def __init__(self, T_world_ee: np.ndarray, rim_xy: np.ndarray, radius_m: float, rim_z_m: float) -> None:
        super().__init__(T_world_ee)
        self.rim_xy, self.radius_m, self.rim_z_m = rim_xy, radius_m, rim_z_m

    def apply(self, a: np.ndarray) -> None:
        super().apply(a)
        if float(np.linalg.norm(self.T[:2, 3] - self.rim_xy)) < self.radius_m:
            self.T[2, 3] = max(self.T[2, 3], self.rim_z_m)


@pytest.mark.parametrize("blocked", [True, False])
def test_a_place_blocked_above_its_release_point_sets_the_object_down_again_at_the_planned_point(
    blocked: bool,
) -> None:
    T_obj = make_pose(rot_z(0.6), (0.5, 0.1, 0.0))
    offset = (0.0, 0.104, 0.002)  # over the basket's long wall; 2 mm up
    extras = {EXTRA_RELATION: "in", EXTRA_HELD: "alphabet_soup"}
    point = np.asarray(RELEASES[("basket", "in")].point_m)
    over_rim = (T_obj @ np.append(point + np.array(offset), 1.0))[:2]
    robot = _RimRobot(_start(T_obj, (0.0, 0.0, 0.25)), over_rim, 0.03 if blocked else 0.0, 0.14)
    path = _run(_OffsetPlace(offset), robot, T_obj, "place", "basket", **extras)
    opened = robot.gripper.index(-1.0, robot.gripper.index(1.0))
    held_origin = path[opened] @ np.append(GRASPS["alphabet_soup"].center_ee_m, 1.0)
    # Blocked: let go at the planned point, only the offset's height kept; free: where the offset put it.
    expected = point + (np.array([0.0, 0.0, offset[2]]) if blocked else np.array(offset))
    assert np.allclose(held_origin[:3], expected, atol=0.005)


@pytest.mark.parametrize("object_yaw", [0.0, 0.4, np.pi / 2.0, 2.0, -1.2])
@pytest.mark.parametrize("heading", [-0.5, 0.3])
def test_a_pitched_pick_tilts_every_grasp_away_from_the_base_whatever_line_its_fingers_close_on(
    object_yaw: float, heading: float
) -> None:
    # The hand arrives pitched 20 degrees (the reach's far-object approach). Whatever yaw the box's grasp
    # has (its fingers across the line from the base, along it, or between), every phase points the
    # fingers down and that far away from the base, and the fingers close where the face-down pick
    # closes them: tilted about the fingers' closing line, a grasp along the line went sideways instead.
    from runtime.geometry import rot_y
    from runtime.interaction import phases as ph

    pitch = float(np.radians(20.0))
    radial = np.array([np.cos(heading), np.sin(heading), 0.0])
    T_obj = make_pose(rot_z(object_yaw), tuple(0.82 * radial))
    R_arrive = rot_z(heading) @ rot_y(-pitch) @ face_down(0.0)
    T_arrive = make_pose(R_arrive, tuple(0.82 * radial + np.array([0.0, 0.0, 0.15])))
    level = make_pose(face_down(object_yaw), tuple(0.82 * radial + np.array([0.0, 0.0, 0.15])))

    def observed(T_world_ee: np.ndarray) -> Observation:
        robot = KinematicRobot(T_world_ee)
        return _observe(robot, T_obj, "pick", "cream_cheese")

    pitched = ph.plan(observed(T_arrive), np.zeros(3))
    face_down_plan = ph.plan(observed(level), np.zeros(3))
    assert [p.name for p in pitched] == [p.name for p in face_down_plan]
    for p in pitched:
        fingers = T_obj[:3, :3] @ p.R_target[:, 2]
        assert np.isclose(float(fingers @ radial), np.sin(pitch), atol=1e-9), p.name
        assert np.isclose(float(fingers[2]), -np.cos(pitch), atol=1e-9), p.name
    # Phase 1 comes down to the point the fingers close at (after the pregrasp above it).
    assert np.allclose(pitched[1].target_m, face_down_plan[1].target_m)


class _NoisyOffsetPlace(ScriptedPolicy):
    """A policy with step noise of ``step_m`` per axis and one fixed release offset (3,, the target's
    frame) for every execution."""

    def __init__(self, offset_m: tuple[float, float, float], step_m: float, seed: int) -> None:
        super().__init__(Noise(step_m=step_m), rng=np.random.default_rng(seed))
        self.fixed_offset_m = np.array(offset_m)

    def reset(self, instruction: str) -> None:
        super().reset(instruction)
        self._offset_m = self.fixed_offset_m.copy()


@pytest.mark.parametrize("seed", range(8))
def test_a_noisy_place_blocked_on_the_rim_is_seen_blocked_and_let_go_at_its_planned_point(seed: int) -> None:
    # Step noise of 1.1 cm per axis (the level of a box's place in a basket): measured against its clean
    # steps, a free descent fell short by chance by centimetres, and the test that allowed for that never
    # saw a block (it let go on the rim in 12 of 12 seeds); a box pressed on the basket's wall until the
    # basket flipped over. Measured against the steps it sent, the block is seen and the place reseats.
    T_obj = make_pose(rot_z(0.6), (0.5, 0.1, 0.0))
    offset = (0.0, 0.104, 0.0)  # over the basket's long wall
    extras = {EXTRA_RELATION: "in", EXTRA_HELD: "alphabet_soup"}
    point = np.asarray(RELEASES[("basket", "in")].point_m)
    over_rim = (T_obj @ np.append(point + np.array(offset), 1.0))[:2]
    robot = _RimRobot(_start(T_obj, (0.0, 0.0, 0.25)), over_rim, 0.05, 0.14)
    policy = _NoisyOffsetPlace(offset, 0.011, seed)
    path = _run(policy, robot, T_obj, "place", "basket", **extras)
    opened = robot.gripper.index(-1.0, robot.gripper.index(1.0))
    held_origin = path[opened] @ np.append(GRASPS["alphabet_soup"].center_ee_m, 1.0)
    assert policy._reseats == 1
    # Let go inside, off the rim: nearer the planned point than the wall along the offset, and down.
    assert held_origin[1] - point[1] < offset[1] / 2.0, held_origin[:3] - point
    assert held_origin[2] < point[2] + 0.03, held_origin[:3] - point
