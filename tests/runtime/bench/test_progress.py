"""The bench progress: a line per episode and the counts of the bar."""

from __future__ import annotations

import io

from rich.console import Console

from runtime.bench.progress import BenchProgress


def test_counts_finished_running_broken_and_the_rate() -> None:
    out = io.StringIO()
    console = Console(file=out, width=120, force_terminal=False)
    running = [2]
    with BenchProgress(5, 1, lambda: running[0], console=console) as bar:
        assert bar.summary().startswith("1/5 finished · 2 running · 0 broken · –/min")
        bar.record({"task": "T1", "trial": 1, "sr": 1, "ap": 1.0, "wall_s": 2.0})
        bar.record({"task": "T1", "trial": 2, "sr": 0, "ap": 0.5, "reason": "grasp", "wall_s": 3.0})
        bar.record({"task": "T2", "trial": 0, "sr": 1, "ap": 1.0, "goal": False, "wall_s": 1.0})
        running[0] = 1
        bar.record({"task": "T3", "trial": 0, "sr": 0, "ap": 0.0, "error": "lost: WorkerCrashedError: x"})
        assert (bar.finished, bar.broken, bar.new) == (5, 1, 4)
        rate = bar.rate_per_min()
        assert rate is not None and rate > 0
        assert bar.summary().startswith("5/5 finished · 1 running · 1 broken · ")
    lines = out.getvalue().splitlines()
    assert lines[0] == "[2/5] T1 trial 1: success, AP 1.00, 2.0 s"
    assert lines[1] == "[3/5] T1 trial 2: failure (grasp), AP 0.50, 3.0 s"
    assert lines[2] == "[4/5] T2 trial 0: failure (the goal does not hold), AP 1.00, 1.0 s"
    assert lines[3] == (
        "[5/5] T3 trial 0: broken (lost: WorkerCrashedError: x; left out of SR, rerun on resume),"
        " AP 0.00, 0.0 s"
    )
    assert "5/5 finished · 1 running · 1 broken" in out.getvalue()
