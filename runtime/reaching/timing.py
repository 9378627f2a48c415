"""Time parameterisation of joint-space paths within the Panda's limits, and the limit check that
every produced trajectory passes.

A single straight segment is timed with ruckig (jerk-limited, along the segment's path parameter so
the motion stays on the checked line); a multi-segment path with TOPP-RA's constant-acceleration
parametriser over a chord-length cubic spline through the densified path. Ruckig's community build
ignores position limits and sends waypoint problems to a cloud service, so only state-to-state
problems are given to it and positions are checked here.
"""

from __future__ import annotations

import itertools
import logging
from dataclasses import dataclass

import numpy as np
import ruckig
import toppra
import toppra.algorithm
import toppra.constraint

from runtime.geometry import FloatArray
from runtime.reaching.kinematics import JointLimits
from runtime.reaching.planner import drop_duplicates

DOF = 7


@dataclass(frozen=True)
class Trajectory:
    """A joint trajectory sampled every ``dt_s`` (a step is shorter where a segment ends).

    Attributes:
        t_s: sample times ``(N,)`` from 0 to the duration.
        q_rad: positions ``(N, 7)``.
        qd: velocities ``(N, 7)`` in rad/s.
        qdd: accelerations ``(N, 7)`` in rad/s².
    """

    t_s: FloatArray
    q_rad: FloatArray
    qd: FloatArray
    qdd: FloatArray

    @property
    def duration_s(self) -> float:
        """Time from the first to the last sample."""
        return float(self.t_s[-1])

    @classmethod
    def stationary(cls, q_rad: FloatArray) -> Trajectory:
        """A one-sample trajectory that stays at ``q_rad (7,)``."""
        zeros = np.zeros((1, DOF))
        return cls(np.zeros(1), np.asarray(q_rad, dtype=np.float64)[None], zeros, zeros.copy())


@dataclass(frozen=True)
class TimingConfig:
    """Settings of the time parameterisation.

    Attributes:
        dt_s: sample step of the produced trajectories.
    """

    dt_s: float = 0.01


def _sample_times(duration_s: float, dt_s: float) -> FloatArray:
    n = int(np.floor(duration_s / dt_s + 1e-9))
    t = np.arange(n + 1, dtype=np.float64) * dt_s
    return t if t[-1] >= duration_s - 1e-12 else np.append(t, np.float64(duration_s))


def time_segment(q_a_rad: FloatArray, q_b_rad: FloatArray, limits: JointLimits, dt_s: float) -> Trajectory:
    """Rest-to-rest, jerk-limited, straight-line motion between two configurations (ruckig).

    Ruckig's phase synchronisation falls back to time synchronisation (which leaves the line) when the
    joints' limits do not allow it, so the motion is planned as one degree of freedom instead: the
    path parameter ``s ∈ [0, 1]`` of ``q = q_a + s·(q_b − q_a)``, under the tightest of the joints'
    limits scaled by their share of the displacement. Every joint then keeps within its limits and
    every sample lies on the checked segment.

    Raises:
        RuntimeError: if ruckig rejects the problem (a bug: it is always a valid rest-to-rest problem).
    """
    q_a, q_b = np.asarray(q_a_rad, dtype=np.float64), np.asarray(q_b_rad, dtype=np.float64)
    d = q_b - q_a
    moving = np.abs(d) > 1e-12
    if not moving.any():
        return Trajectory.stationary(q_a)
    span = np.abs(d[moving])
    otg = ruckig.Ruckig(1)
    inp = ruckig.InputParameter(1)
    inp.current_position = [0.0]
    inp.target_position = [1.0]
    inp.max_velocity = [float(np.min(limits.qd_max[moving] / span))]
    inp.max_acceleration = [float(np.min(limits.qdd_max[moving] / span))]
    inp.max_jerk = [float(np.min(limits.qddd_max[moving] / span))]
    traj = ruckig.Trajectory(1)
    result = otg.calculate(inp, traj)
    if result not in (ruckig.Result.Working, ruckig.Result.Finished):
        raise RuntimeError(f"ruckig rejected a rest-to-rest problem: {result}")
    t = _sample_times(traj.duration, dt_s)
    states = np.array([[values[0] for values in traj.at_time(float(ti))] for ti in t])
    s_, sd, sdd = states[:, 0], states[:, 1], states[:, 2]
    return Trajectory(t, q_a + s_[:, None] * d, sd[:, None] * d, sdd[:, None] * d)


def time_path(dense_rad: FloatArray, limits: JointLimits, config: TimingConfig) -> Trajectory | None:
    """Rest-to-rest timing of a densified path with TOPP-RA's constant-acceleration parametriser.

    The path is a chord-length cubic spline through the densified configurations; grid points sit at
    its knots and their midpoints. TOPP-RA meets the limits at the grid points only, and a spline
    through a polyline bends sharply at the polyline's corners, so the result is then slowed down
    uniformly (``t → k·t``) by the smallest factor that keeps it within the limits on a grid four
    times finer than the output and on the output samples themselves.

    Args:
        dense_rad: the densified path ``(M, 7)``, ``M ≥ 2``.
        limits: velocity and acceleration limits.
        config: timing settings.

    Returns:
        The trajectory, or ``None`` when TOPP-RA finds no parameterisation.
    """
    w = drop_duplicates(dense_rad)
    if len(w) < 2:
        return None
    chord = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(w, axis=0), axis=1))])
    knots = chord / chord[-1]
    path = toppra.SplineInterpolator(knots, w)
    constraints = [
        toppra.constraint.JointVelocityConstraint(limits.qd_max),
        toppra.constraint.JointAccelerationConstraint(
            limits.qdd_max, discretization_scheme=toppra.constraint.DiscretizationType.Interpolation
        ),
    ]
    gridpoints = np.unique(np.concatenate([knots, (knots[1:] + knots[:-1]) / 2.0]))
    instance = toppra.algorithm.TOPPRA(
        constraints, path, gridpoints=gridpoints, parametrizer="ParametrizeConstAccel"
    )
    traj = instance.compute_trajectory(0.0, 0.0)
    if traj is None:
        return None
    duration = float(traj.duration)
    fine = np.linspace(0.0, duration, 4 * int(np.ceil(duration / config.dt_s)) + 1)
    k = _slowdown(limits, traj(fine, 1), traj(fine, 2))
    for _ in range(10):  # converges in one or two rounds; the caller checks the limits anyway
        t = _sample_times(k * duration, config.dt_s)
        u = np.minimum(t / k, duration)
        qd, qdd = np.asarray(traj(u, 1)) / k, np.asarray(traj(u, 2)) / k**2
        extra = _slowdown(limits, qd, qdd)
        if extra <= 1.0:
            break
        k *= extra
    return Trajectory(t, np.asarray(traj(u)), qd, qdd)


def _slowdown(limits: JointLimits, qd: FloatArray, qdd: FloatArray) -> float:
    """The time-scaling factor ``k ≥ 1`` (``t → k·t``) that brings velocities ``qd`` and accelerations
    ``qdd`` within the limits, with a hair of slack; 1 when they already are."""
    vel_ratio = float((np.abs(qd) / limits.qd_max).max())
    acc_ratio = float((np.abs(qdd) / limits.qdd_max).max())
    need = max(vel_ratio, float(np.sqrt(acc_ratio)))
    return 1.0 if need <= 1.0 else need * (1.0 + 1e-4)


def time_polyline(waypoints_rad: FloatArray, limits: JointLimits, dt_s: float) -> Trajectory:
    """Rest-to-rest ruckig segments along a polyline ``(K, 7)``, stopping at every vertex: exactly on
    the checked path, slower than TOPP-RA through the corners."""
    w = drop_duplicates(waypoints_rad)
    if len(w) < 2:
        return Trajectory.stationary(w[0])
    parts = [time_segment(a, b, limits, dt_s) for a, b in itertools.pairwise(w)]
    offsets = np.concatenate([[0.0], np.cumsum([part.duration_s for part in parts])])
    t = np.concatenate(
        [parts[0].t_s] + [part.t_s[1:] + off for part, off in zip(parts[1:], offsets[1:-1], strict=True)]
    )
    stack = [parts[0]] + [
        Trajectory(part.t_s[1:], part.q_rad[1:], part.qd[1:], part.qdd[1:]) for part in parts[1:]
    ]
    return Trajectory(
        t,
        np.concatenate([part.q_rad for part in stack]),
        np.concatenate([part.qd for part in stack]),
        np.concatenate([part.qdd for part in stack]),
    )


def limit_violation(traj: Trajectory, limits: JointLimits, rel_tol: float = 1e-6) -> str | None:
    """Describe the first limit a trajectory breaks, or ``None`` when it keeps within all of them.

    Positions must lie within ``[q_min_rad, q_max_rad]``; rates must satisfy ``|qd| ≤ qd_max`` and
    ``|qdd| ≤ qdd_max`` up to a relative tolerance ``rel_tol``; the motion must start and end at rest.
    """
    below = limits.q_min_rad - traj.q_rad
    above = traj.q_rad - limits.q_max_rad
    worst_pos = float(max(below.max(), above.max()))
    if worst_pos > 1e-9:
        return f"position limit exceeded by {worst_pos:.4f} rad"
    for name, values, bound in (
        ("velocity", traj.qd, limits.qd_max),
        ("acceleration", traj.qdd, limits.qdd_max),
    ):
        ratio = np.abs(values) / bound
        if ratio.max() > 1.0 + rel_tol:
            sample, joint = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
            return f"{name} {ratio.max():.3f}× the limit at joint {joint + 1}, t = {traj.t_s[sample]:.3f} s"
    if np.abs(traj.qd[[0, -1]]).max() > 1e-6:
        return "trajectory does not start and end at rest"
    return None


def quiet_toppra() -> None:
    """TOPP-RA logs every solve at INFO/DEBUG; keep only its warnings."""
    logging.getLogger("toppra").setLevel(logging.WARNING)
