"""Path planning: densification, the direct segment, detours and RRT-Connect, every densified
configuration collision-free."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from reach_scene import Scene

from runtime.reaching import PandaKinematics
from runtime.reaching.approach import face_down
from runtime.reaching.kinematics import Q_HOME_RAD, THOROUGH_IK
from runtime.reaching.planner import (
    PathPlanner,
    PlannerConfig,
    PlanStatus,
    coarse_to_fine,
    densify,
    drop_duplicates,
)

pytestmark = pytest.mark.sim

polylines = st.lists(st.lists(st.floats(-3.0, 3.0), min_size=7, max_size=7), min_size=1, max_size=6).map(
    np.array
)


@settings(max_examples=100, deadline=None)
@given(polylines, st.floats(0.01, 0.5))
# Found by this test: a goal 1.19e-07 from the start was dropped as a repeat, so the path ended short.
@example(np.array([[0.0] * 7, [1.1920929e-07] + [0.0] * 6]), 0.5)
def test_densify_bounds_steps_and_keeps_vertices(waypoints: np.ndarray, step: float) -> None:
    dense = densify(waypoints, step)
    assert np.all(np.linalg.norm(np.diff(dense, axis=0), axis=1) <= step + 1e-12)
    for w in drop_duplicates(waypoints):
        assert np.min(np.linalg.norm(dense - w, axis=1)) < 1e-12
    assert np.allclose(dense[0], waypoints[0]) and np.allclose(dense[-1], waypoints[-1])


@pytest.mark.parametrize("n", [1, 2, 3, 10, 33])
def test_coarse_to_fine_is_a_permutation_ends_first(n: int) -> None:
    order = coarse_to_fine(n)
    assert sorted(order) == list(range(n))
    assert order[: min(n, 2)] == [0, n - 1][: min(n, 2)]


def _goal(
    kinematics: PandaKinematics,
    position: list[float],
    q_near: np.ndarray,
    yaw: float = 0.0,
    scene: Scene | None = None,
) -> np.ndarray:
    """The IK solution nearest ``q_near`` (the nearest free one when a scene is given)."""
    sols = kinematics.ik_grasp(face_down(np.array(position), yaw), q_near[None], THOROUGH_IK).q_rad
    if scene is not None:
        sols = sols[scene.checker.are_free(sols)]
    assert len(sols) > 0
    return np.asarray(sols[np.argmin(np.linalg.norm(sols - q_near, axis=1))])


def _either_side_of_the_wall(kinematics: PandaKinematics, scene: Scene) -> tuple[np.ndarray, np.ndarray]:
    """Gripper low on either side of the wall, fingers along it."""
    q_left = _goal(kinematics, [0.5, 0.15, 0.12], Q_HOME_RAD, np.pi / 2, scene)
    return q_left, _goal(kinematics, [0.5, -0.15, 0.12], q_left, np.pi / 2, scene)


def _assert_path_free(scene: Scene, q_start: np.ndarray, q_goal: np.ndarray, path_dense: np.ndarray) -> None:
    assert np.allclose(path_dense[0], q_start) and np.allclose(path_dense[-1], q_goal)
    assert np.all(np.linalg.norm(np.diff(path_dense, axis=0), axis=1) <= 0.05 + 1e-12)
    assert scene.checker.are_free(path_dense).all()


def test_free_space_uses_the_direct_segment(scene: Scene, kinematics: PandaKinematics) -> None:
    planner = PathPlanner(scene.checker)
    q_goal = _goal(kinematics, [0.35, 0.15, 0.35], Q_HOME_RAD)
    path = planner.plan(Q_HOME_RAD, q_goal[None])
    assert path.status is PlanStatus.FOUND and path.method == "direct"
    _assert_path_free(scene, Q_HOME_RAD, q_goal, path.dense_rad)


def test_crossing_the_wall_needs_a_collision_free_detour(scene: Scene, kinematics: PandaKinematics) -> None:
    q_left, q_right = _either_side_of_the_wall(kinematics, scene)
    assert scene.checker.is_free(q_left) and scene.checker.is_free(q_right)
    planner = PathPlanner(scene.checker, lift=kinematics.lifted)
    assert not planner.segment_free(q_left, q_right)
    path = planner.plan(q_left, q_right[None])
    assert path.status is PlanStatus.FOUND and path.method == "detour"
    _assert_path_free(scene, q_left, q_right, path.dense_rad)


def test_rrt_connect_finds_a_collision_free_path(scene: Scene, kinematics: PandaKinematics) -> None:
    q_left, q_right = _either_side_of_the_wall(kinematics, scene)
    planner = PathPlanner(scene.checker, PlannerConfig(direct_candidates=0))
    path = planner.plan(q_left, q_right[None])
    assert path.status is PlanStatus.FOUND and path.method == "rrt_connect"
    assert len(path.waypoints_rad) >= 3
    _assert_path_free(scene, q_left, q_right, path.dense_rad)


def test_no_iterations_means_exhausted(scene: Scene, kinematics: PandaKinematics) -> None:
    q_left, q_right = _either_side_of_the_wall(kinematics, scene)
    for iterations in (0, 1):
        planner = PathPlanner(scene.checker, PlannerConfig(direct_candidates=0, rrt_iterations=iterations))
        path = planner.plan(q_left, q_right[None])
        assert path.status is PlanStatus.EXHAUSTED, iterations
        assert len(path.waypoints_rad) == 0
