"""Speed of the embedded world: real-time factor without rendering and with the wrist camera at 20 Hz.

Usage: ``python benchmarks/bench_sim.py [--scene NAME] [--seconds S] [--size PX]``. Each run drives the arm
with a steady stream of 20 Hz delta actions (a slow circle over the table, gripper open) and reports
simulated seconds per wall second (and per CPU second of this process, which is what counts when other
jobs share the cores), and milliseconds per rendered frame.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from runtime.sim import CONTROL_HZ, CameraConfig, SimWorld

SCENES_DIR = Path(__file__).resolve().parents[1] / "tasks" / "scenes"


def drive(world: SimWorld, seconds: float, render: bool) -> tuple[float, float, float, int]:
    """Run ``seconds`` of simulated time; returns (wall s, CPU s, wall s spent rendering, frames)."""
    render_s, frames = 0.0, 0
    c0, t0 = time.process_time(), time.perf_counter()
    for k in range(int(seconds * CONTROL_HZ)):
        phase = 2.0 * np.pi * k / (4 * CONTROL_HZ)
        world.apply_action([0.01 * np.cos(phase), 0.01 * np.sin(phase), 0.0, 0.0, 0.0, 0.0, -1.0])
        if render:
            r0 = time.perf_counter()
            world.render("wrist")
            render_s += time.perf_counter() - r0
            frames += 1
    return time.perf_counter() - t0, time.process_time() - c0, render_s, frames


def main() -> int:
    """Print the figures for one scene."""
    ap = argparse.ArgumentParser(description="Real-time factor and render cost of the embedded world.")
    ap.add_argument("--scene", default="table_org", help="scene manifest name under tasks/scenes")
    ap.add_argument("--seconds", type=float, default=10.0, help="simulated seconds per measurement")
    ap.add_argument("--size", type=int, default=128, help="square image size in pixels")
    args = ap.parse_args()
    t0 = time.perf_counter()
    world = SimWorld.from_manifest(
        SCENES_DIR / f"{args.scene}.yaml", camera=CameraConfig(args.size, args.size)
    )
    build_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    world.reset(1)
    reset_s = time.perf_counter() - t0
    n = len(world.object_names())
    print(f"scene {args.scene}: {n} objects, build {build_s:.2f} s, reset {reset_s:.2f} s")
    sim_s = args.seconds
    wall, cpu, _, _ = drive(world, sim_s, render=False)
    print(f"no rendering:       real-time factor {sim_s / wall:5.1f} wall, {sim_s / cpu:5.1f} CPU")
    world.reset(1)
    wall, cpu, render_s, frames = drive(world, sim_s, render=True)
    print(
        f"wrist camera 20 Hz: real-time factor {sim_s / wall:5.1f} wall, {sim_s / cpu:5.1f} CPU; "
        f"{frames} frames of {args.size}x{args.size}, {1000.0 * render_s / frames:.1f} ms per frame"
    )
    r0 = time.perf_counter()
    for _ in range(20):
        world.render("agentview")
    print(f"agentview:          {1000.0 * (time.perf_counter() - r0) / 20:.1f} ms per frame")
    world.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
