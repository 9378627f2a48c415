"""The Reaching Module: bring the grasp frame collision-free from the current configuration to a
target pose (the next skill's approach pose), within the arm's limits.

One reach is: one batched IK solve for the target and its half-turn twin, seeded with the current
configuration, pybullet's IK and fresh random seeds (a thorough second solve if that finds nothing
usable); the collision-free solutions ordered by distance from the start; a direct segment, else a
lift-and-go detour, else an RRT-Connect path; ruckig (straight segments) or TOPP-RA timing; a check
of the trajectory against the limits. Expected failures are values (:class:`ReachFailure` with a
message).

Every search in a reach stops on counts (IK iterations and seeds, escape samples, RRT-Connect
iterations, simplification passes) and draws from seeded generators; the clock is read only to
report where the time went (:class:`PhaseTimes`), never to decide.
"""

from __future__ import annotations

import enum
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from runtime.geometry import FloatArray
from runtime.reaching.approach import yaw_twins
from runtime.reaching.collision import CollisionChecker, IkSeeder
from runtime.reaching.kinematics import (
    Q_HOME_RAD,
    THOROUGH_IK,
    IkConfig,
    JointLimits,
    PandaKinematics,
    single_torch_thread,
)
from runtime.reaching.planner import PathPlanner, PlannerConfig, PlanStatus, densify
from runtime.reaching.timing import (
    TimingConfig,
    Trajectory,
    limit_violation,
    quiet_toppra,
    time_path,
    time_polyline,
    time_segment,
)


class ReachFailure(enum.Enum):
    """Why a reach failed."""

    UNREACHABLE = "unreachable"
    """No collision-free IK solution within the joint limits for the target (or its yaw twin)."""
    NO_PATH = "no_path"
    """The start collides, or no collision-free path was found for another reason than time."""
    EXHAUSTED = "exhausted"
    """RRT-Connect used up its iterations without a path."""
    LIMITS = "limits"
    """The start lies outside the joint limits, or no trajectory within the limits was produced."""


@dataclass(frozen=True)
class PhaseTimes:
    """Wall-clock seconds spent in each phase of a reach: measurements only, nothing depends on them."""

    ik_s: float = 0.0
    plan_s: float = 0.0
    timing_s: float = 0.0
    total_s: float = 0.0


@dataclass(frozen=True)
class ReachResult:
    """The outcome of :meth:`Reacher.reach`.

    Attributes:
        ok: whether a trajectory to the target was produced.
        failure: why not, when ``ok`` is false.
        message: what happened, for people and logs.
        trajectory: the timed motion (``None`` on failure); starts at the start configuration.
        q_goal_rad: the chosen goal configuration ``(7,)`` (``None`` on failure).
        method: ``"already_there"``, ``"direct"``, ``"detour"`` or ``"rrt_connect"`` (empty on failure).
        times: per-phase wall-clock times.
    """

    ok: bool
    failure: ReachFailure | None
    message: str
    trajectory: Trajectory | None = None
    q_goal_rad: FloatArray | None = None
    method: str = ""
    times: PhaseTimes = field(default_factory=PhaseTimes)


@dataclass(frozen=True)
class ReacherConfig:
    """Settings of the reaching module, one per component.

    Attributes:
        ik: IK settings of the first try.
        ik_fallback: IK settings of the second try, when the first finds no collision-free solution.
        planner: path-planning settings.
        timing: time-parameterisation settings.
    """

    ik: IkConfig = field(default_factory=IkConfig)
    ik_fallback: IkConfig = THOROUGH_IK
    planner: PlannerConfig = field(default_factory=PlannerConfig)
    timing: TimingConfig = field(default_factory=TimingConfig)


ESCAPE_RADII_RAD = (0.03, 0.08, 0.15, 0.3)
"""Per-joint half-widths of the boxes searched, in turn, for a free configuration near a start that
collides (an arm a skill left folded onto itself, say)."""
ESCAPE_SAMPLES = 64
"""Configurations drawn in each box."""
ESCAPE_HOME_STEPS = 20
"""Points tried on the straight joint-space line from a colliding start to the home configuration,
when no box holds a free configuration (a wrist folded at its limit needs one joint to move far)."""


def _unique_rows(q_rad: FloatArray, tol_rad: float = 1e-3) -> FloatArray:
    """Rows of ``q_rad (S, 7)`` with near-duplicates (within ``tol_rad`` per joint) removed, order kept."""
    kept: list[FloatArray] = []
    for q in q_rad:
        if all(np.abs(q - k).max() > tol_rad for k in kept):
            kept.append(q)
    return np.array(kept).reshape(-1, q_rad.shape[1])


class Reacher:
    """Plans reaches for the Panda in one world.

    Build it once per world (the IK solver is warmed at construction) and call :meth:`reach` before
    every skill. A reach runs torch on one thread (see :func:`single_torch_thread`).
    """

    def __init__(
        self,
        kinematics: PandaKinematics,
        checker: CollisionChecker,
        config: ReacherConfig | None = None,
        seed: int = 0,
        seeder: IkSeeder | None = None,
    ) -> None:
        """Wire the components.

        Args:
            kinematics: FK/IK with the robot's base pose.
            checker: the collision checker over the world.
            config: settings.
            seed: seed of OMPL's process-wide generator (restarted when the planner is built) and of
                the escapes' random boxes.
            seeder: extra IK seeds near the start (besides the start itself and random seeds).
        """
        self.seeder = seeder
        self.config = config or ReacherConfig()
        self.kinematics = kinematics
        self.checker = checker
        # Plans use the kinematics' limits; trajectories are checked against the same rates and the
        # full datasheet position range.
        self.limits = kinematics.limits
        full = JointLimits.panda(margin_rad=0.0)
        self.check_limits = JointLimits(
            full.q_min_rad, full.q_max_rad, self.limits.qd_max, self.limits.qdd_max, self.limits.qddd_max
        )
        self.planner = PathPlanner(checker, self.config.planner, seed=seed, lift=kinematics.lifted)
        self._escape_rng = np.random.default_rng(seed)
        quiet_toppra()

    @classmethod
    def from_world(cls, world: Any, config: ReacherConfig | None = None, seed: int = 0) -> Reacher:
        """A reacher for a :class:`runtime.sim` world (anything with ``client_id``, ``robot_id``,
        ``body_ids``, ``arm_joint_indices`` and ``ee_link_index``, and optionally ``named_links`` for
        messages); every other body is an obstacle."""
        from runtime.sim.collision import PybulletCollisionChecker

        checker = PybulletCollisionChecker(
            world.client_id,
            world.robot_id,
            world.arm_joint_indices,
            world.ee_link_index,
            world.body_ids,
            named_links=getattr(world, "named_links", None),
        )
        cfg = config or ReacherConfig()
        kinematics = PandaKinematics(checker.T_world_base, config=cfg.ik, seed=seed)
        return cls(kinematics, checker, cfg, seed=seed, seeder=checker.ik_seeds)

    def _fail(self, failure: ReachFailure, message: str, t0: float, **times: float) -> ReachResult:
        return ReachResult(
            False, failure, message, times=PhaseTimes(**times, total_s=time.perf_counter() - t0)
        )

    def reach(
        self,
        q_start_rad: FloatArray,
        T_world_target: FloatArray,
        *,
        held: str | None = None,
        escape_contact: bool = False,
    ) -> ReachResult:
        """Plan a timed, collision-free motion from ``q_start_rad`` to the grasp pose ``T_world_target``.

        Args:
            q_start_rad: the current configuration ``(7,)`` (the world must be in it when ``held`` is
                given: the grasp is read from the world).
            T_world_target: target pose of ``panda_grasptarget`` ``(4, 4)``; its half-turn twin about
                the grasp axis is an equally good target.
            held: name of the object in the hand, checked for collisions along the way.
            escape_contact: a start that touches the scene is left as one folded onto itself is (the
                nearest free configuration first, then the plan from there), instead of refused: for a
                caller whose own back-off did not free it (the hand wedged under a cabinet's front,
                where a rise straight up stays in contact).

        Returns:
            The trajectory and timings, or the failure and why.
        """
        t0 = time.perf_counter()
        q_start = np.asarray(q_start_rad, dtype=np.float64)
        if not self.check_limits.contains(q_start, tol_rad=1e-6):
            return self._fail(
                ReachFailure.LIMITS, f"start {np.round(q_start, 3).tolist()} is outside the joint limits", t0
            )
        if held is not None:
            self.checker.attach(held)
        try:
            with self.checker.session(), single_torch_thread():
                return self._reach(q_start, np.asarray(T_world_target, dtype=np.float64), t0, escape_contact)
        finally:
            if held is not None:
                self.checker.detach()

    def _reach(
        self, q_start: FloatArray, T_world_target: FloatArray, t0: float, escape_contact: bool = False
    ) -> ReachResult:
        cfg = self.config
        contact = self.checker.explain(q_start)
        q_folded: FloatArray | None = None  # the start, when the plan starts from its way out instead
        if contact is not None and not escape_contact and self.checker.self_contact(q_start) is None:
            # Touching the scene: the caller backs off (straight up, the way it came) and asks again.
            return self._fail(ReachFailure.NO_PATH, f"start configuration collides: {contact}", t0)
        if contact is not None:
            # Folded onto itself (or touching the scene, asked to escape): step to the nearest free
            # configuration first, then plan from there.
            escape = self._escape(q_start)
            if escape is None:
                return self._fail(
                    ReachFailure.NO_PATH,
                    f"start configuration collides: {contact}, and no free configuration lies within "
                    f"{ESCAPE_RADII_RAD[-1]} rad of it",
                    t0,
                )
            q_start, q_folded = escape, q_start
        t_ik = time.perf_counter()
        seeds = q_start[None]
        if self.seeder is not None:
            seeds = np.concatenate([seeds, self.seeder(q_start, yaw_twins(T_world_target))])
        candidates, free = self._goal_configurations(T_world_target, seeds, q_start, cfg.ik)
        if len(free) == 0:
            candidates, free = self._goal_configurations(T_world_target, seeds, q_start, cfg.ik_fallback)
        ik_s = time.perf_counter() - t_ik
        if len(free) == 0:
            why = "no IK solution within the joint limits"
            if len(candidates):
                first = self.checker.explain(candidates[0])
                why = f"all {len(candidates)} IK solutions collide (first: {first})"
            return self._fail(ReachFailure.UNREACHABLE, f"target unreachable: {why}", t0, ik_s=ik_s)
        if np.abs(free[0] - q_start).max() < 1e-9 and q_folded is None:
            # The start seed converged where it was: the start already reaches the target (or its twin)
            # within the IK tolerances.
            return ReachResult(
                True,
                None,
                "already at the target",
                Trajectory.stationary(q_start),
                q_start,
                "already_there",
                PhaseTimes(ik_s=ik_s, total_s=time.perf_counter() - t0),
            )

        t_plan = time.perf_counter()
        path = self.planner.plan(q_start, free)
        plan_s = time.perf_counter() - t_plan
        if path.status is not PlanStatus.FOUND:
            failure = ReachFailure.EXHAUSTED if path.status is PlanStatus.EXHAUSTED else ReachFailure.NO_PATH
            return self._fail(failure, path.message, t0, ik_s=ik_s, plan_s=plan_s)

        t_timing = time.perf_counter()
        q_goal = path.waypoints_rad[-1]
        timer = "ruckig"
        trajectory: Trajectory | None
        if q_folded is not None:
            timer = f"out of a collision ({contact}), then ruckig per segment"
            trajectory = time_polyline(
                np.concatenate([q_folded[None], path.waypoints_rad]), self.limits, cfg.timing.dt_s
            )
        elif len(path.waypoints_rad) == 2:
            trajectory = time_segment(q_start, q_goal, self.limits, cfg.timing.dt_s)
        else:
            timer = "TOPP-RA"
            trajectory = time_path(path.dense_rad, self.limits, cfg.timing)
            if trajectory is None or not self._trajectory_free(trajectory):
                # The spline cut a corner into an obstacle (or TOPP-RA failed): stop at the vertices.
                timer = "ruckig per segment"
                trajectory = time_polyline(path.waypoints_rad, self.limits, cfg.timing.dt_s)
        timing_s = time.perf_counter() - t_timing
        times = {"ik_s": ik_s, "plan_s": plan_s, "timing_s": timing_s}
        violation = limit_violation(trajectory, self.check_limits)
        if violation is not None:
            return self._fail(ReachFailure.LIMITS, f"trajectory breaks a limit: {violation}", t0, **times)
        message = (
            f"{path.method}, {len(path.waypoints_rad)} waypoints, {timer}: {trajectory.duration_s:.2f} s"
        )
        return ReachResult(
            True,
            None,
            message,
            trajectory,
            q_goal,
            path.method,
            PhaseTimes(**times, total_s=time.perf_counter() - t0),
        )

    def _escape(self, q_start: FloatArray) -> FloatArray | None:
        """The nearest free configuration within the joint limits found around ``q_start``, searching
        ever wider boxes (:data:`ESCAPE_RADII_RAD`), then the first free point on the way home
        (:data:`ESCAPE_HOME_STEPS`); None when there is none."""
        lo, hi = self.limits.q_min_rad, self.limits.q_max_rad
        for radius in ESCAPE_RADII_RAD:
            q = np.clip(q_start + self._escape_rng.uniform(-radius, radius, (ESCAPE_SAMPLES, 7)), lo, hi)
            q = q[np.argsort(np.linalg.norm(q - q_start, axis=1))]
            free = q[self.checker.are_free(q)]
            if len(free):
                out: FloatArray = free[0]
                return out
        t = np.linspace(1.0 / ESCAPE_HOME_STEPS, 1.0, ESCAPE_HOME_STEPS)[:, None]
        line = np.clip(q_start + t * (Q_HOME_RAD - q_start), lo, hi)
        on_way = line[self.checker.are_free(line)]
        return on_way[0] if len(on_way) else None

    def _goal_configurations(
        self, T_world_target: FloatArray, seeds: FloatArray, q_start: FloatArray, config: IkConfig
    ) -> tuple[FloatArray, FloatArray]:
        """IK solutions for the target and its twin, nearest to the start first, and the free ones."""
        solutions = self.kinematics.ik_grasp(T_world_target, seeds, config)
        order = np.argsort(np.linalg.norm(solutions.q_rad - q_start, axis=1))
        candidates = _unique_rows(solutions.q_rad[order])
        free = candidates[self.checker.are_free(candidates)] if len(candidates) else candidates
        return candidates, free

    def _trajectory_free(self, trajectory: Trajectory) -> bool:
        """Check a spline-timed trajectory at the planner's resolution (it may leave the polyline)."""
        step = self.config.planner.max_step_rad
        q = trajectory.q_rad
        travelled = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(q, axis=0), axis=1))])
        marks = np.searchsorted(travelled, np.arange(0.0, travelled[-1], step))
        picked = q[np.unique(np.append(marks, len(q) - 1))]
        return self.checker.all_free(densify(picked, step))
