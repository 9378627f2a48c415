"""No clock decides an outcome: an episode run with the process's clocks slowed a thousandfold makes
the same decisions and ends with every body in the same pose as one run at normal speed.

The slowed clock stands for a loaded or slower machine: every reading of ``time.perf_counter`` or
``time.monotonic`` jumps a second ahead, so a wall-clock deadline anywhere in reaching, planning or
the skill policy would expire at once.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from lilo_dsl.check import check_file

ROOT = Path(__file__).resolve().parents[2]
TASK, SCENE, SEED, POLICY = "soup_cheese", "soup_cheese", 7, "embedded:noisy-80"

pytestmark = pytest.mark.sim


def _episode() -> tuple[list[tuple[Any, ...]], dict[str, np.ndarray], dict[str, Any]]:
    """One episode in a fresh world: its events, every object's final pose, and its metrics."""
    from runtime.embodied import sim_backend
    from runtime.interpreter import Interpreter

    checked = check_file(ROOT / "tasks" / f"{TASK}.lilo")
    assert checked.plan is not None
    backend, _timings, sim = sim_backend(
        ROOT / "tasks" / "scenes" / f"{SCENE}.yaml", seed=SEED, policy=POLICY
    )
    try:
        trace = Interpreter(checked.plan, backend, world_name="sim").run(seed=SEED)
        poses = {name: sim.object_pose(name) for name in sim.object_names()}
        poses["robot_q"] = sim.joint_positions()
    finally:
        sim.close()
    events = [(e.step, e.outcome, e.decision, e.goto, e.message) for e in trace.events]
    contract = trace.contract()
    return events, poses, {k: contract[k] for k in ("result", "reason", "sr", "ap", "goal")}


class _SlowClock:
    """A clock that moves a second on at every reading (a thousand times the ~1 ms between readings)."""

    def __init__(self) -> None:
        self.now_s = time.perf_counter()

    def __call__(self) -> float:
        self.now_s += 1.0
        return self.now_s


def test_a_slowed_clock_changes_no_decision_and_no_pose(monkeypatch: pytest.MonkeyPatch) -> None:
    events, poses, metrics = _episode()
    with monkeypatch.context() as m:
        m.setattr(time, "perf_counter", _SlowClock())
        m.setattr(time, "monotonic", _SlowClock())
        slow_events, slow_poses, slow_metrics = _episode()
    assert slow_metrics == metrics
    assert [e[:4] for e in slow_events] == [e[:4] for e in events]
    assert slow_events == events, "the events' messages differ (same decisions)"
    assert slow_poses.keys() == poses.keys()
    for name, T in poses.items():
        assert np.array_equal(slow_poses[name], T), name
