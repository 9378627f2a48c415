"""Panda kinematics on pytorch-kinematics: forward kinematics and batched, seeded, limit-respecting IK.

Poses in and out are world-frame ``(4, 4)`` float64 matrices; the chain works in the robot base frame,
so the kinematics object is built with ``T_world_base``. Joint limits are Franka's datasheet limits
(narrower than the URDF's) shrunk by a margin, and they are the ones pytorch-kinematics clamps to.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from functools import cache

import numpy as np
import pybullet_data
import pytorch_kinematics as pk
import torch
from numpy.typing import NDArray
from pytorch_kinematics.urdf_parser_py.xml_reflection import core as _urdf_core

from runtime.geometry import FloatArray, invert_T

PANDA_URDF = os.path.join(pybullet_data.getDataPath(), "franka_panda", "panda.urdf")
EE_LINK = "panda_grasptarget"

DATASHEET_Q_MIN_RAD = np.array([-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973])
DATASHEET_Q_MAX_RAD = np.array([2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973])
DATASHEET_QD_MAX = np.array([2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61])
DATASHEET_QDD_MAX = np.array([15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0])
DATASHEET_QDDD_MAX = np.array([7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0])

Q_HOME_RAD = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
"""The Panda's usual ready pose: grasp frame face-down about 0.3 m in front of the base."""


@dataclass(frozen=True)
class JointLimits:
    """Joint limits used for planning and for checking trajectories, all ``(7,)`` (rad, rad/s, …)."""

    q_min_rad: FloatArray
    q_max_rad: FloatArray
    qd_max: FloatArray
    qdd_max: FloatArray
    qddd_max: FloatArray

    @classmethod
    def panda(
        cls,
        margin_rad: float = 0.02,
        velocity_scale: float = 1.0,
        acceleration_scale: float = 0.5,
        jerk_scale: float = 0.05,
    ) -> JointLimits:
        """Franka's datasheet limits: positions shrunk by ``margin_rad``, rates scaled.

        The defaults keep the full datasheet velocity, half its acceleration (MoveIt uses a quarter)
        and 5 % of its jerk (≈ 375–500 rad/s³; MoveIt uses 300).
        """
        return cls(
            q_min_rad=DATASHEET_Q_MIN_RAD + margin_rad,
            q_max_rad=DATASHEET_Q_MAX_RAD - margin_rad,
            qd_max=DATASHEET_QD_MAX * velocity_scale,
            qdd_max=DATASHEET_QDD_MAX * acceleration_scale,
            qddd_max=DATASHEET_QDDD_MAX * jerk_scale,
        )

    def contains(self, q_rad: FloatArray, tol_rad: float = 0.0) -> NDArray[np.bool_]:
        """Whether configurations ``q_rad (..., 7)`` lie within the position limits (± ``tol_rad``)."""
        inside = (q_rad >= self.q_min_rad - tol_rad) & (q_rad <= self.q_max_rad + tol_rad)
        return np.asarray(np.all(inside, axis=-1))


@dataclass(frozen=True)
class IkConfig:
    """Settings of the batched IK solve (pytorch-kinematics ``PseudoInverseIK``); the defaults are the
    fast first try of a reach, :data:`THOROUGH_IK` its fallback.

    Attributes:
        n_random_seeds: uniform random seeds drawn afresh on every call, besides the given ones.
        max_iterations: damped-least-squares iterations per solve.
        limit_refinement_iterations: clamped iterations after wrapping into the joint limits.
        stop_at_first_converged: end a goal's iterations once any of its seeds converged (faster,
            fewer alternatives to choose from).
        enforce_limits: let pytorch-kinematics wrap and clamp the solutions into the limits (one more
            solver pass); without it, solutions outside the limits are simply dropped.
        pos_tolerance_m: position tolerance for convergence.
        rot_tolerance_rad: rotation tolerance for convergence.
    """

    n_random_seeds: int = 5
    max_iterations: int = 20
    limit_refinement_iterations: int = 0
    stop_at_first_converged: bool = True
    enforce_limits: bool = False
    pos_tolerance_m: float = 1e-3
    rot_tolerance_rad: float = 1e-2


THOROUGH_IK = IkConfig(
    enforce_limits=True,
    n_random_seeds=31,
    max_iterations=40,
    limit_refinement_iterations=5,
    stop_at_first_converged=False,
)
"""The fallback when the fast solve finds no usable solution: more seeds, every seed run to the end."""


@dataclass(frozen=True)
class IkSolutions:
    """Converged IK solutions, each within the joint limits.

    Attributes:
        q_rad: solutions ``(S, 7)``; ``S`` may be 0.
        goal_index: ``(S,)`` which target each solution reaches.
    """

    q_rad: FloatArray
    goal_index: NDArray[np.int64] = field(repr=False)

    def __len__(self) -> int:
        return int(self.q_rad.shape[0])


@contextmanager
def single_torch_thread() -> Iterator[None]:
    """Run torch on one intra-op thread for a while (restored afterwards).

    IK batches are a few dozen 7-DoF configurations: a second thread gains nothing and, on a
    two-core machine, its spinning starves pybullet and OMPL (measured: a 0.3 s solve took 2.7 s).
    """
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(threads)


@cache
def _panda_urdf_bytes() -> bytes:
    with open(PANDA_URDF, "rb") as f:
        return f.read()


def _silence_urdf_parser() -> None:
    """The URDF parser prints a line for every tag it does not know (``material``, ``contact``)."""
    _urdf_core.on_error = lambda message: None


class PandaKinematics:
    """FK and IK of the Panda arm to ``panda_grasptarget``, in the world frame.

    IK is one batched ``PseudoInverseIK`` solve over every target and every seed: the given seeds
    (the current configuration first) plus fresh uniform seeds from this object's generator, so a
    failing goal is not retried with the same seeds. Solutions are clamped to the datasheet limits.
    """

    def __init__(
        self,
        T_world_base: FloatArray | None = None,
        limits: JointLimits | None = None,
        config: IkConfig | None = None,
        seed: int = 0,
    ) -> None:
        """Build the chain and warm the solver.

        Args:
            T_world_base: the robot base pose ``(4, 4)``; identity when ``None``.
            limits: joint limits; Franka's datasheet limits with a margin when ``None``.
            config: IK settings.
            seed: seed of the generator that draws the random IK seeds.
        """
        _silence_urdf_parser()
        self.limits = limits or JointLimits.panda()
        self.config = config or IkConfig()
        self.T_world_base = np.eye(4) if T_world_base is None else np.asarray(T_world_base, dtype=np.float64)
        self._T_base_world = invert_T(self.T_world_base)
        self._dtype = torch.float64
        chain = pk.build_serial_chain_from_urdf(_panda_urdf_bytes(), EE_LINK).to(dtype=self._dtype)
        # pytorch-kinematics clamps to chain.low/high, which the URDF sets wider than the datasheet.
        chain.low = torch.as_tensor(self.limits.q_min_rad, dtype=self._dtype)
        chain.high = torch.as_tensor(self.limits.q_max_rad, dtype=self._dtype)
        self.chain = chain
        self._generator = torch.Generator().manual_seed(seed)
        self._solvers: dict[tuple[int, IkConfig], pk.PseudoInverseIK] = {}
        self.ik(self.fk(Q_HOME_RAD), Q_HOME_RAD[None])
        self._generator.manual_seed(seed)  # the warm-up drew seeds: the first reach draws from ``seed``

    def fk(self, q_rad: FloatArray) -> FloatArray:
        """World poses of the grasp frame for configurations ``q_rad (N, 7)`` or ``(7,)``.

        Returns:
            ``T_world_ee (N, 4, 4)`` (``N = 1`` for a single configuration).
        """
        q = torch.as_tensor(np.atleast_2d(q_rad), dtype=self._dtype)
        with torch.no_grad():
            T_base_ee = self.chain.forward_kinematics(q).get_matrix().numpy()
        return np.asarray(self.T_world_base @ T_base_ee)

    def _solver(self, n_seeds: int, config: IkConfig) -> pk.PseudoInverseIK:
        key = (n_seeds, config)
        if key not in self._solvers:
            self._solvers[key] = pk.PseudoInverseIK(
                self.chain,
                retry_configs=torch.zeros(n_seeds, 7, dtype=self._dtype),
                max_iterations=config.max_iterations,
                num_limit_refinement_iterations=config.limit_refinement_iterations,
                early_stopping_any_converged=config.stop_at_first_converged,
                enforce_joint_limits=config.enforce_limits,
                pos_tolerance=config.pos_tolerance_m,
                rot_tolerance=config.rot_tolerance_rad,
                lr=1.0,
            )
        return self._solvers[key]

    def lifted(self, q_rad: FloatArray, dz_m: float, steps: int = 2) -> FloatArray:
        """Configurations that raise the grasp frame by about ``dz_m`` along world z, orientation kept.

        A few damped-least-squares steps along the Jacobian, clipped to the limits: good enough for a
        detour's via point (which is collision-checked like any other), not for a goal.

        Args:
            q_rad: configurations ``(N, 7)``.
            dz_m: height to gain, metres.
            steps: Jacobian steps (each moves ``dz_m / steps``).

        Returns:
            Configurations ``(N, 7)``.
        """
        q = torch.as_tensor(np.atleast_2d(q_rad), dtype=self._dtype)
        dx = torch.zeros(6, 1, dtype=self._dtype)
        dx[:3, 0] = torch.as_tensor(self._T_base_world[:3, 2] * (dz_m / steps), dtype=self._dtype)
        damping = 1e-4 * torch.eye(6, dtype=self._dtype)
        with torch.no_grad():
            for _ in range(steps):
                J = self.chain.jacobian(q)
                q = q + (J.transpose(1, 2) @ torch.linalg.solve(J @ J.transpose(1, 2) + damping, dx))[..., 0]
        return np.asarray(np.clip(q.numpy(), self.limits.q_min_rad, self.limits.q_max_rad))

    def random_configurations(self, n: int) -> FloatArray:
        """``n`` configurations ``(n, 7)`` drawn uniformly within the limits from this object's generator."""
        u = torch.rand(n, 7, generator=self._generator, dtype=self._dtype).numpy()
        return np.asarray(self.limits.q_min_rad + u * (self.limits.q_max_rad - self.limits.q_min_rad))

    def twins(self, q_rad: FloatArray) -> tuple[FloatArray, NDArray[np.int64]]:
        """Half-turn twins of configurations ``q_rad (S, 7)``: joint 7 turned by π, within the limits.

        The grasp frame's z axis is joint 7's axis, so a twin reaches ``T · Rz(π)`` (the same grasp for
        a parallel gripper) with every other joint unchanged. At most one of ``q7 ± π`` fits the
        limits; configurations with neither have no twin.

        Returns:
            The twins ``(S', 7)`` and the index of the configuration each comes from ``(S',)``.
        """
        q = np.atleast_2d(q_rad)
        lo, hi = self.limits.q_min_rad[6], self.limits.q_max_rad[6]
        shifted = np.where(q[:, 6] - np.pi >= lo, q[:, 6] - np.pi, q[:, 6] + np.pi)
        has_twin = (shifted >= lo) & (shifted <= hi)
        twins = q[has_twin].copy()
        twins[:, 6] = shifted[has_twin]
        return twins, np.nonzero(has_twin)[0]

    def ik_grasp(
        self, T_world_target: FloatArray, q_seeds_rad: FloatArray, config: IkConfig | None = None
    ) -> IkSolutions:
        """IK for a grasp pose and its half-turn twin ``T · Rz(π)`` in one single-goal solve.

        The given seeds are used as they are and as twins (aimed at the twin pose); every solution's
        twin is added. ``goal_index`` is 0 for solutions of ``T_world_target`` and 1 for its twin.

        Args:
            T_world_target: the grasp pose ``(4, 4)`` in the world frame.
            q_seeds_rad: given seeds ``(K, 7)``, the current configuration first.
            config: IK settings for this call; this object's own when ``None``.
        """
        seeds = np.atleast_2d(q_seeds_rad)
        twin_seeds, _ = self.twins(seeds)
        solved = self.ik(np.asarray(T_world_target)[None], np.concatenate([seeds, twin_seeds]), config)
        twins, source = self.twins(solved.q_rad)
        return IkSolutions(
            q_rad=np.concatenate([solved.q_rad, twins]),
            goal_index=np.concatenate(
                [np.zeros(len(solved), dtype=np.int64), np.ones(len(source), dtype=np.int64)]
            ),
        )

    def ik(
        self, T_world_targets: FloatArray, q_seeds_rad: FloatArray, config: IkConfig | None = None
    ) -> IkSolutions:
        """Solve IK for every target from every seed in one batch.

        Args:
            T_world_targets: targets ``(G, 4, 4)`` in the world frame.
            q_seeds_rad: given seeds ``(K, 7)`` (put the current configuration here); fresh random
                seeds are added.
            config: IK settings for this call; this object's own when ``None``.

        Returns:
            The converged solutions within the joint limits, with the target each one reaches.
        """
        config = config or self.config
        seeds = np.concatenate(
            [np.atleast_2d(q_seeds_rad), self.random_configurations(config.n_random_seeds)]
        )
        seeds = np.clip(seeds, self.limits.q_min_rad, self.limits.q_max_rad)
        solver = self._solver(seeds.shape[0], config)
        solver.initial_config = torch.as_tensor(seeds, dtype=self._dtype)
        T_base_targets = torch.as_tensor(self._T_base_world @ np.asarray(T_world_targets), dtype=self._dtype)
        with torch.no_grad():
            sol = solver.solve(pk.Transform3d(matrix=T_base_targets, dtype=self._dtype))
        converged = sol.converged.numpy()
        q = sol.solutions.numpy()[converged]
        goal_index = np.nonzero(converged)[0]
        inside = self.limits.contains(q, tol_rad=1e-9)
        return IkSolutions(q_rad=np.asarray(q[inside], dtype=np.float64), goal_index=goal_index[inside])
