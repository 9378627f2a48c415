"""Time parameterisation: ruckig segments and TOPP-RA paths keep within the limits at every sample."""

from __future__ import annotations

import numpy as np
import pytest

from runtime.reaching import JointLimits, TimingConfig, Trajectory
from runtime.reaching.kinematics import Q_HOME_RAD
from runtime.reaching.planner import densify
from runtime.reaching.timing import limit_violation, time_path, time_polyline, time_segment

LIMITS = JointLimits.panda()


def _random_configurations(rng: np.random.Generator, n: int) -> np.ndarray:
    return LIMITS.q_min_rad + rng.random((n, 7)) * (LIMITS.q_max_rad - LIMITS.q_min_rad)


def _assert_valid(traj: Trajectory, start: np.ndarray, goal: np.ndarray, dt_s: float) -> None:
    assert limit_violation(traj, LIMITS) is None
    assert np.allclose(traj.q_rad[0], start, atol=1e-9) and np.allclose(traj.q_rad[-1], goal, atol=1e-6)
    steps = np.diff(traj.t_s)
    assert np.all(steps > 0.0) and np.all(steps <= dt_s + 1e-9)
    assert np.abs(traj.qd[[0, -1]]).max() < 1e-6


@pytest.mark.parametrize("seed", range(5))
def test_ruckig_segment_within_limits_and_on_the_line(seed: int) -> None:
    rng = np.random.default_rng(seed)
    a, b = _random_configurations(rng, 2)
    traj = time_segment(a, b, LIMITS, 0.01)
    _assert_valid(traj, a, b, 0.01)
    # Phase synchronisation keeps every sample on the straight line from a to b.
    s = (traj.q_rad - a) @ (b - a) / np.dot(b - a, b - a)
    assert np.allclose(traj.q_rad, a + s[:, None] * (b - a), atol=1e-9)


@pytest.mark.parametrize("seed", range(5))
def test_toppra_path_within_limits_at_every_sample(seed: int) -> None:
    rng = np.random.default_rng(10 + seed)
    waypoints = np.concatenate([_random_configurations(rng, 1), Q_HOME_RAD + rng.normal(0, 0.4, (2, 7))])
    waypoints = np.clip(waypoints, LIMITS.q_min_rad, LIMITS.q_max_rad)
    config = TimingConfig(dt_s=0.005)
    traj = time_path(densify(waypoints, 0.05), LIMITS, config)
    assert traj is not None
    _assert_valid(traj, waypoints[0], waypoints[-1], config.dt_s)


def test_polyline_stops_at_vertices_and_keeps_within_limits() -> None:
    waypoints = np.stack([Q_HOME_RAD, Q_HOME_RAD + 0.3, Q_HOME_RAD - 0.2])
    traj = time_polyline(waypoints, LIMITS, 0.01)
    _assert_valid(traj, waypoints[0], waypoints[-1], 0.01)
    at_vertex = np.argmin(np.linalg.norm(traj.q_rad - waypoints[1], axis=1))
    assert np.linalg.norm(traj.q_rad[at_vertex] - waypoints[1]) < 1e-9
    assert np.abs(traj.qd[at_vertex]).max() < 1e-6


def test_limit_violations_are_reported() -> None:
    traj = time_segment(Q_HOME_RAD, Q_HOME_RAD + 0.5, LIMITS, 0.01)
    fast = Trajectory(traj.t_s / 2.0, traj.q_rad, traj.qd * 2.0, traj.qdd * 4.0)
    assert "velocity" in (limit_violation(fast, LIMITS) or "")
    out = Trajectory(traj.t_s, traj.q_rad + np.array([0, 0, 0, 3.0, 0, 0, 0]), traj.qd, traj.qdd)
    assert "position" in (limit_violation(out, LIMITS) or "")
    moving = Trajectory(traj.t_s[:10], traj.q_rad[:10], traj.qd[:10], traj.qdd[:10])
    assert "rest" in (limit_violation(moving, LIMITS) or "")


def test_degenerate_paths() -> None:
    assert time_path(np.stack([Q_HOME_RAD, Q_HOME_RAD]), LIMITS, TimingConfig()) is None
    still = time_polyline(np.stack([Q_HOME_RAD, Q_HOME_RAD]), LIMITS, 0.01)
    assert len(still.t_s) == 1 and still.duration_s == 0.0
