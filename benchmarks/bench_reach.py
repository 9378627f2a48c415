"""Benchmark of the Reaching Module on the benchmark scenes.

For every task program in ``tasks/*.lilo`` and several random layouts of its scene, the task's steps
are walked in order: each step's approach pose (reference object's pose × the skill's offset) is
reached from the configuration where the previous skill ended, holding what that skill left in the
hand. A skill's end is emulated without physics: after a pick the gripper is at the object's centre,
lifted 5 cm, with the object teleported between the fingers; after any other skill the gripper is a
few centimetres above the approach pose's footprint and what it placed sits on the target.

Targets are kept only when reachable: a reach that fails as unreachable is dropped when a thorough
IK (64 seeds, every seed to 60 iterations) finds no collision-free solution either, and counted as a
failure otherwise.
Prints the success rate, the median and 95th percentile of the phase times (IK, planning, timing,
whole reach; wall clock) and the mean trajectory duration; also each reach's CPU time and the load
average, since wall-clock times on a shared machine include waiting for a core.

Run: ``.venv/bin/python benchmarks/bench_reach.py`` (``--help`` for options).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from lilo_dsl.check import check_file
from runtime.geometry import make_T
from runtime.reaching import IkConfig, PandaKinematics, Reacher, ReachFailure, ReachResult
from runtime.reaching.approach import approach_pose, face_down, object_yaw, yaw_twins
from runtime.reaching.kinematics import Q_HOME_RAD, THOROUGH_IK
from runtime.sim.world import SimWorld

ROOT = Path(__file__).resolve().parents[1]
R_X_PI = np.diag([1.0, -1.0, -1.0])


@dataclass
class Sample:
    """One measured reach."""

    task: str
    step: str
    held: str | None
    result: ReachResult
    cpu_s: float


def skill_end(
    world: SimWorld,
    reacher: Reacher,
    q_goal: np.ndarray,
    T_goal: np.ndarray,
    skill: str,
    obj: str | None,
    reference: str,
    rng: np.random.Generator,
) -> np.ndarray:
    """Emulate where a skill leaves the arm (and the objects); returns the arm configuration."""
    yaw = object_yaw(T_goal @ make_T(R_X_PI, np.zeros(3)))
    if skill == "pick" and obj is not None:
        lo, hi = world.object_aabb(obj)
        centre = np.array([*(world.object_pose(obj)[:2, 3]), (lo[2] + hi[2]) / 2.0])
        T_end = face_down(centre + np.array([0.0, 0.0, 0.05]), yaw)
    else:
        T_end = face_down(
            T_goal[:3, 3] + np.append(rng.uniform(-0.02, 0.02, 2), -rng.uniform(0.0, 0.06)), yaw
        )
    sols = reacher.kinematics.ik_grasp(T_end, q_goal[None], THOROUGH_IK)
    q_end = q_goal
    if len(sols):
        order = np.argsort(np.linalg.norm(sols.q_rad - q_goal, axis=1))
        free = [q for q in sols.q_rad[order] if reacher.checker.is_free(q)]
        if free:
            q_end = free[0]
    if skill in ("place", "stack") and obj is not None:
        lo, hi = world.object_aabb(reference)
        T_ref = world.object_pose(reference)
        world.set_object_pose(obj, make_T(np.eye(3), np.array([T_ref[0, 3], T_ref[1, 3], hi[2] + 0.002])))
    world.set_robot_joints(q_end, gripper_closed=skill == "pick")
    if skill == "pick" and obj is not None:
        lo, hi = world.object_aabb(obj)
        T_ee = reacher.kinematics.fk(q_end)[0]
        world.set_object_pose(obj, T_ee @ make_T(R_X_PI, np.array([0.0, 0.0, (hi[2] - lo[2]) / 2.0])))
    return np.asarray(q_end)


def reachable(oracle: PandaKinematics, reacher: Reacher, T: np.ndarray, held: str | None) -> bool:
    """Whether a thorough IK finds a collision-free configuration for the target (or its twin)."""
    sols = oracle.ik(yaw_twins(T), Q_HOME_RAD[None])
    if held is not None:
        reacher.checker.attach(held)
    try:
        return bool(len(sols) and reacher.checker.are_free(sols.q_rad).any())
    finally:
        if held is not None:
            reacher.checker.detach()


def run(layouts: int, seed: int, min_reaches: int) -> list[Sample]:
    """Walk every task over ``layouts`` random layouts; returns the measured reaches."""
    rng = np.random.default_rng(seed)
    tasks = sorted((ROOT / "tasks").glob("*.lilo"))
    samples: list[Sample] = []
    worlds: dict[str, tuple[SimWorld, Reacher, PandaKinematics]] = {}
    skipped = 0
    for layout in range(layouts):
        for task in tasks:
            checked = check_file(task)
            if checked.plan is None or checked.scene is None:
                raise SystemExit(f"{task}: does not check clean")
            scene = checked.scene.scene
            if scene not in worlds:
                world = SimWorld.from_manifest(ROOT / "tasks" / "scenes" / f"{scene}.yaml", seed=seed)
                reacher = Reacher.from_world(world, seed=seed)
                oracle_cfg = IkConfig(n_random_seeds=63, max_iterations=60, stop_at_first_converged=False)
                oracle = PandaKinematics(reacher.kinematics.T_world_base, config=oracle_cfg, seed=seed + 1)
                worlds[scene] = (world, reacher, oracle)
            world, reacher, oracle = worlds[scene]
            world.reset(seed * 1000 + layout)
            q = Q_HOME_RAD.copy()
            world.set_robot_joints(q)
            for step in checked.plan.steps:
                if step.reference is None:
                    continue
                T = approach_pose(world.object_pose(step.reference), step.approach_offset_m)
                held = step.hand_before
                cpu0 = time.thread_time()
                result = reacher.reach(q, T, held=held)
                cpu_s = time.thread_time() - cpu0
                if result.failure is ReachFailure.UNREACHABLE and not reachable(oracle, reacher, T, held):
                    skipped += 1
                    continue
                samples.append(Sample(task.stem, step.text, held, result, cpu_s))
                if not result.ok or result.q_goal_rad is None:
                    break
                obj = step.objects[0] if step.objects else None
                q = skill_end(world, reacher, result.q_goal_rad, T, step.skill, obj, step.reference, rng)
        if len(samples) >= min_reaches:
            break
    for world, _, _ in worlds.values():
        world.close()
    print(f"targets skipped as unreachable by the oracle IK: {skipped}")
    return samples


def report(samples: list[Sample]) -> None:
    """Print the figures the issue asks for."""
    ok = [s for s in samples if s.result.ok]
    moving = [s for s in ok if s.result.method != "already_there"]

    def stats(values: list[float]) -> str:
        a = np.array(values) * 1e3
        return f"median {np.median(a):6.1f} ms   p95 {np.percentile(a, 95):6.1f} ms   max {a.max():6.1f} ms"

    print(
        f"reaches: {len(samples)}   success: {len(ok)}/{len(samples)} "
        f"= {100.0 * len(ok) / len(samples):.1f} %"
    )
    print(f"held object during {sum(s.held is not None for s in samples)} reaches")
    print(f"methods: {dict(Counter(s.result.method or 'failed' for s in samples))}")
    print(f"IK        {stats([s.result.times.ik_s for s in ok])}")
    print(f"planning  {stats([s.result.times.plan_s for s in ok])}")
    print(f"timing    {stats([s.result.times.timing_s for s in ok])}")
    print(f"whole     {stats([s.result.times.total_s for s in ok])}")
    print(f"whole, all reaches incl. failures  {stats([s.result.times.total_s for s in samples])}")
    print(f"whole, CPU time of this thread     {stats([s.cpu_s for s in samples])}")
    durations = [s.result.trajectory.duration_s for s in moving if s.result.trajectory is not None]
    print(f"mean trajectory duration: {np.mean(durations):.2f} s (over {len(durations)} moving reaches)")
    for s in samples:
        if not s.result.ok:
            failure = s.result.failure.value if s.result.failure else "?"
            print(f"  FAILED {s.task} {s.step} held={s.held}: {failure}: {s.result.message}")


def main(argv: list[str] | None = None) -> int:
    """Parse options, run, report."""
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--layouts", type=int, default=6, help="maximum random layouts per task (default 6)")
    parser.add_argument(
        "--min-reaches", type=int, default=200, help="stop after the layout that reaches this"
    )
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    torch.manual_seed(args.seed)
    t0 = time.perf_counter()
    load_before = os.getloadavg()
    samples = run(args.layouts, args.seed, args.min_reaches)
    report(samples)
    print(f"bench wall time {time.perf_counter() - t0:.1f} s on {os.cpu_count()} CPUs")
    print(f"load average (1, 5, 15 min) before {load_before}, after {os.getloadavg()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
