"""Joint-space path planning: the direct segment when it is free, else a lift-and-go detour through
via points above the start and the goal, else OMPL RRT-Connect with path simplification. Paths are
densified so that consecutive configurations are at most ``max_step_rad`` apart (L2 over the seven
joints) and every densified configuration is checked.

No clock decides anything here: RRT-Connect stops after a fixed number of iterations and the
simplification runs a fixed number of passes, both drawing from OMPL's seeded generator, so a plan is
the same on a fast machine and on a loaded one."""

from __future__ import annotations

import enum
import itertools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from runtime.geometry import FloatArray
from runtime.reaching.collision import CollisionChecker
from runtime.reaching.kinematics import DATASHEET_Q_MAX_RAD, DATASHEET_Q_MIN_RAD

DOF = 7
RRT_ITERATIONS = 400
"""RRT-Connect's iteration cap. The wall crossing of the planner tests takes 3 to 19; an iteration costs
about 5 ms here, so the cap is about the 2 s wall-clock budget it replaces (on this machine)."""


def drop_duplicates(waypoints_rad: FloatArray, tol_rad: float = 1e-6) -> FloatArray:
    """Waypoints ``(K, 7)`` without near repeats (closer than ``tol_rad`` to the vertex kept before).

    The first and the last waypoint are always kept, exactly, so a path starts at its start and ends at
    its goal: a last waypoint that repeats the vertex before it takes that vertex's place, or follows it
    when that vertex is the first and differs from it at all (a start and a goal closer than
    ``tol_rad`` stay two vertices; exact repeats of the start collapse into it).
    """
    w = np.atleast_2d(np.asarray(waypoints_rad, dtype=np.float64))
    keep = [0]
    for k in range(1, len(w)):
        if np.linalg.norm(w[k] - w[keep[-1]]) > tol_rad:
            keep.append(k)
    last = len(w) - 1
    if keep[-1] != last:
        if len(keep) > 1:
            keep[-1] = last
        elif np.any(w[last] != w[0]):
            keep.append(last)
    return w[keep]


def densify(waypoints_rad: FloatArray, max_step_rad: float) -> FloatArray:
    """Linear interpolation of a polyline ``(K, 7)`` so that steps are at most ``max_step_rad`` (L2).

    Every waypoint is kept. Returns ``(M, 7)`` with ``M ≥ K``.
    """
    w = drop_duplicates(waypoints_rad)
    parts = [w[:1]]
    for a, b in itertools.pairwise(w):
        n = max(1, int(np.ceil(np.linalg.norm(b - a) / max_step_rad)))
        s = np.arange(1, n + 1)[:, None] / n
        parts.append(a + s * (b - a))
    return np.concatenate(parts)


def coarse_to_fine(n: int) -> list[int]:
    """Indices ``0..n-1`` in bisection order (ends, middle, quarters, …): collisions show up early."""
    order, seen = [], set()
    level = [0, n - 1]
    while level:
        nxt: list[int] = []
        for i in level:
            if i not in seen:
                seen.add(i)
                order.append(i)
        for a, b in zip(sorted(seen)[:-1], sorted(seen)[1:], strict=True):
            if b - a > 1:
                nxt.append((a + b) // 2)
        level = nxt
    return order


class PlanStatus(enum.Enum):
    """How a planning call ended."""

    FOUND = "found"
    NO_PATH = "no_path"
    EXHAUSTED = "exhausted"
    """RRT-Connect used up its iterations (:attr:`PlannerConfig.rrt_iterations`) without a path."""


@dataclass(frozen=True)
class PlannerConfig:
    """Settings of the path planner.

    Attributes:
        max_step_rad: densification and collision-check resolution (L2 over the joints).
        direct_candidates: how many goal configurations get a direct-segment (and a detour) try
            before RRT-Connect.
        lift_m: height of the detour's via points above the start and the goal.
        rrt_goals: how many goal configurations RRT-Connect may connect to.
        rrt_range_rad: RRT-Connect's extension step.
        rrt_iterations: how many iterations RRT-Connect may run (OMPL asks its termination condition
            once per iteration; this many asks, then it stops).
        simplify_passes: passes of OMPL's vertex reduction and partial shortcutting over a found
            path (fewer when a pass changes nothing).
    """

    max_step_rad: float = 0.05
    direct_candidates: int = 3
    lift_m: float = 0.2
    rrt_goals: int = 4
    rrt_range_rad: float = 0.6
    rrt_iterations: int = RRT_ITERATIONS
    simplify_passes: int = 4


@dataclass(frozen=True)
class PlannedPath:
    """A planning result.

    Attributes:
        status: whether a path was found, and why not.
        message: what happened, for people.
        waypoints_rad: ``(K, 7)`` polyline vertices from start to goal (empty unless found).
        dense_rad: ``(M, 7)`` the densified, collision-checked polyline (empty unless found).
        method: ``"direct"``, ``"detour"`` or ``"rrt_connect"``.
    """

    status: PlanStatus
    message: str
    waypoints_rad: FloatArray
    dense_rad: FloatArray
    method: str = ""


def _failed(status: PlanStatus, message: str) -> PlannedPath:
    empty = np.zeros((0, DOF))
    return PlannedPath(status, message, empty, empty)


class PathPlanner:
    """Plans collision-free joint-space paths with a :class:`CollisionChecker`.

    The state space is bounded by the datasheet joint limits. OMPL's random generator is one per
    process: building a planner seeds it (``seed``), and :meth:`reseed` restarts it, so a run is
    reproducible whatever the process planned before.
    """

    def __init__(
        self,
        checker: CollisionChecker,
        config: PlannerConfig | None = None,
        seed: int = 0,
        lift: Callable[[FloatArray, float], FloatArray] | None = None,
    ) -> None:
        """Set up the OMPL state space.

        Args:
            checker: the collision checker.
            config: planner settings.
            seed: OMPL's random seed.
            lift: maps configurations ``(N, 7)`` and a height in metres to configurations that raise
                the gripper by about that much (:meth:`PandaKinematics.lifted`); no detours without it.
        """
        self.checker = checker
        self.lift = lift
        self.config = config or PlannerConfig()
        self.reseed(seed)
        self._space = ob.RealVectorStateSpace(DOF)
        bounds = ob.RealVectorBounds(DOF)
        for i in range(DOF):
            bounds.setLow(i, float(DATASHEET_Q_MIN_RAD[i]))
            bounds.setHigh(i, float(DATASHEET_Q_MAX_RAD[i]))
        self._space.setBounds(bounds)
        self._space.setLongestValidSegmentFraction(self.config.max_step_rad / self._space.getMaximumExtent())

    @staticmethod
    def reseed(seed: int) -> None:
        """Restart OMPL's (process-wide) seed generator from ``seed``.

        Every planner OMPL builds afterwards draws its generator from it, and one is built per plan.
        OMPL logs an error when sampling has already begun (its seeds then depend on the order of
        planners built, which is exactly what restarting per episode makes fixed), so the log is off
        for the call.
        """
        ou.setLogLevel(ou.LogLevel.LOG_NONE)
        ou.RNG.setSeed(seed % 0xFFFFFFFF + 1)  # OMPL takes 32 bits and rejects 0
        ou.setLogLevel(ou.LogLevel.LOG_WARN)

    def segment_free(self, q_a_rad: FloatArray, q_b_rad: FloatArray) -> bool:
        """Whether the straight segment between two configurations is free at the check resolution."""
        dense = densify(np.stack([q_a_rad, q_b_rad]), self.config.max_step_rad)
        return self.checker.all_free(dense[coarse_to_fine(len(dense))])

    def plan(self, q_start_rad: FloatArray, q_goals_rad: FloatArray) -> PlannedPath:
        """Find a path from a (free) start to any of the (free) goals, best goal first.

        Args:
            q_start_rad: the start configuration ``(7,)``.
            q_goals_rad: goal configurations ``(C, 7)``, in order of preference.

        Returns:
            The path, or why there is none.
        """
        cfg = self.config
        goals = q_goals_rad[: cfg.direct_candidates]
        for goal in goals:
            if self.segment_free(q_start_rad, goal):
                return self._found(np.stack([q_start_rad, goal]), "direct")
        if self.lift is not None:
            lifted = self.lift(np.concatenate([q_start_rad[None], goals]), cfg.lift_m)
            for i, goal in enumerate(goals):
                for waypoints in (
                    np.stack([q_start_rad, lifted[0], goal]),
                    np.stack([q_start_rad, lifted[0], lifted[i + 1], goal]),
                ):
                    if all(self.segment_free(a, b) for a, b in itertools.pairwise(waypoints)):
                        return self._found(waypoints, "detour")
        return self._rrt_connect(q_start_rad, q_goals_rad[: cfg.rrt_goals])

    def _found(self, waypoints: FloatArray, method: str) -> PlannedPath:
        waypoints = drop_duplicates(waypoints)
        dense = densify(waypoints, self.config.max_step_rad)
        return PlannedPath(PlanStatus.FOUND, method, waypoints, dense, method)

    def _state(self, q_rad: FloatArray) -> ob.State:
        state = self._space.allocState()
        for i in range(DOF):
            state[i] = float(q_rad[i])
        return state

    def _rrt_connect(self, q_start_rad: FloatArray, q_goals_rad: FloatArray) -> PlannedPath:
        cfg = self.config
        setup = og.SimpleSetup(self._space)
        checker = self.checker
        setup.setStateValidityChecker(lambda s: checker.is_free(np.array([s[i] for i in range(DOF)])))
        info = setup.getSpaceInformation()
        planner = og.RRTConnect(info)
        planner.setRange(cfg.rrt_range_rad)
        setup.setPlanner(planner)
        setup.setStartState(self._state(q_start_rad))
        goals = ob.GoalStates(info)
        for q in q_goals_rad:
            goals.addState(self._state(q))
        setup.setGoal(goals)
        if cfg.rrt_iterations <= 0:
            return _failed(PlanStatus.EXHAUSTED, "RRT-Connect has no iterations to run")
        asks = itertools.count(1)
        setup.solve(ob.PlannerTerminationCondition(lambda: next(asks) > cfg.rrt_iterations))
        if not setup.haveExactSolutionPath():
            return _failed(
                PlanStatus.EXHAUSTED, f"RRT-Connect found no path in {cfg.rrt_iterations} iterations"
            )
        path = setup.getSolutionPath()
        simplifier = og.PathSimplifier(info)
        for _ in range(cfg.simplify_passes):
            reduced = simplifier.reduceVertices(path)
            if not simplifier.partialShortcutPath(path) and not reduced:
                break
        waypoints = drop_duplicates(
            np.array([[path.getState(k)[i] for i in range(DOF)] for k in range(path.getStateCount())])
        )
        dense = densify(waypoints, cfg.max_step_rad)
        if not checker.all_free(dense[coarse_to_fine(len(dense))]):
            return _failed(
                PlanStatus.NO_PATH, "the simplified RRT-Connect path collides at the check resolution"
            )
        return PlannedPath(PlanStatus.FOUND, "RRT-Connect", waypoints, dense, "rrt_connect")
