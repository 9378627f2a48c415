"""Bench results file (append, torn lines, resume keys) and the Table 1 aggregation."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import pytest

from lilo_dsl.cli import main
from runtime.bench.results import ResultsError, ResultsFile
from runtime.bench.runner import episode_seed, plan_episodes
from runtime.bench.table import (
    COLUMNS,
    PAPER,
    BenchTask,
    aggregate,
    atomic_success,
    benchmark_tasks,
    csv_text,
    exhausted_steps,
    markdown,
    task_success,
)


def _rec(task: str, trial: int, sr: int, ap: float, config: str = "c") -> dict[str, object]:
    return {"task": task, "trial": trial, "config": config, "sr": sr, "ap": ap}


def test_append_then_read_back(tmp_path: Path) -> None:
    rf = ResultsFile(tmp_path / "r.jsonl")
    rf.append(_rec("T1", 0, 1, 1.0))
    rf.append(_rec("T1", 1, 0, 0.5))
    assert [r["trial"] for r in rf.records()] == [0, 1]
    assert set(rf.done()) == {("T1", 0, "c"), ("T1", 1, "c")}


def test_torn_last_line_is_skipped_and_cut(tmp_path: Path) -> None:
    path = tmp_path / "r.jsonl"
    rf = ResultsFile(path)
    rf.append(_rec("T1", 0, 1, 1.0))
    with path.open("a") as f:
        f.write('{"task": "T1", "trial": 1, "con')
    assert len(list(rf.records())) == 1
    rf.repair_tail()
    rf.append(_rec("T1", 1, 1, 1.0))
    assert [r["trial"] for r in rf.records()] == [0, 1]


def test_corrupt_line_in_the_middle_names_the_line_and_the_way_out(tmp_path: Path) -> None:
    # It used to be skipped in silence: its episode counted as never run, its record lost.
    path = tmp_path / "r.jsonl"
    rf = ResultsFile(path)
    rf.append(_rec("T1", 0, 1, 1.0))
    with path.open("a") as f:
        f.write('{"task": "T1", "tri\x00al": 1,,\n')
    rf.append(_rec("T1", 2, 1, 1.0))
    with pytest.raises(ResultsError, match=r"r\.jsonl:2: not JSON .*delete that line .* move the file aside"):
        rf.done()
    path.write_text('{"task": "T1"}\n' + path.read_text().split("\n", 1)[1])
    with pytest.raises(ResultsError, match=r"r\.jsonl:1: not an episode record"):
        list(rf.records())


def test_bench_on_a_corrupt_results_file_is_a_clear_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "results.jsonl").write_text('{"task": "T1", "trial": 0, "config": "c"}\n[oops\n\n')
    assert main(["bench", "T1", "--trials", "1", "--world", "symbolic", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "results.jsonl:2: not JSON" in err and "Traceback" not in err


def test_broken_episodes_are_not_done_and_not_in_sr(tmp_path: Path) -> None:
    rf = ResultsFile(tmp_path / "r.jsonl")
    rf.append({**_rec("T1", 0, 0, 0.0), "error": "world: policy server answered HTTP 500"})
    rf.append(_rec("T1", 1, 1, 1.0))
    assert set(rf.done()) == {("T1", 1, "c")}
    tasks = {"T1": BenchTask("T1", Path("a"), "long_plus", "original")}
    cells = dict(zip([label for _, _, label in COLUMNS], aggregate(rf.records(), tasks), strict=True))
    assert cells["S1 original"] == (100.0, 100.0)


def test_seeds_are_stable_and_distinct() -> None:
    assert episode_seed(0, "T19", 3) == episode_seed(0, "T19", 3)
    seeds = {episode_seed(0, t, k) for t in ("T1", "T2") for k in range(10)}
    assert len(seeds) == 20
    specs = plan_episodes([("T1", Path("a.lilo"))], 3, 7, "symbolic", "embedded", None)
    assert [s.trial for s in specs] == [0, 1, 2]
    assert specs[0].config == specs[1].config


def test_benchmark_manifest_lists_21_tasks_in_two_suites() -> None:
    tasks = benchmark_tasks()
    assert list(tasks) == [f"T{i}" for i in range(1, 22)]
    assert sum(t.suite == "long_plus" for t in tasks.values()) == 12
    assert tasks["T19"].file.name == "table_org.lilo"
    assert all(t.file.is_file() for t in tasks.values())


def test_aggregate_averages_task_means_per_column() -> None:
    tasks = {
        "T1": BenchTask("T1", Path("a"), "long_plus", "original"),
        "T2": BenchTask("T2", Path("b"), "long_plus", "variant"),
        "T13": BenchTask("T13", Path("c"), "ultra_long", "original"),
    }
    records = [_rec("T1", 0, 1, 1.0), _rec("T1", 1, 0, 0.5), _rec("T2", 0, 0, 0.25), _rec("T13", 0, 1, 1.0)]
    cells = dict(zip([label for _, _, label in COLUMNS], aggregate(records, tasks), strict=True))
    assert cells["S1 original"] == (50.0, 75.0)
    assert cells["S1 variant"] == (0.0, 25.0)
    assert cells["S1 avg"] == (25.0, 50.0)
    assert cells["S2 original"] == (100.0, 100.0)
    assert cells["S2 var 1"] is None
    assert cells["overall"] == (50.0, (75.0 + 25.0 + 100.0) / 3)


def test_the_table_counts_task_success_an_sr_1_episode_whose_goal_fails_counts_0() -> None:
    tasks = {"T1": BenchTask("T1", Path("a"), "long_plus", "original")}
    records = [
        {**_rec("T1", 0, 1, 1.0), "goal": True},
        {**_rec("T1", 1, 1, 1.0), "goal": False},  # every step succeeded, the goal did not hold at the end
        {**_rec("T1", 2, 1, 1.0), "goal": None},  # a program without a goal
        {**_rec("T1", 3, 0, 0.5), "goal": True},
    ]
    cells = dict(zip([label for _, _, label in COLUMNS], aggregate(records, tasks), strict=True))
    assert cells["S1 original"] == (50.0, 87.5)
    assert [task_success(r) for r in records] == [1.0, 0.0, 1.0, 0.0]


def test_markdown_and_csv_carry_ours_and_the_papers_rows() -> None:
    rows = {"embedded": [(90.0, 95.0)] * len(COLUMNS)}
    md = markdown(rows)
    assert "| **embedded** (lilo) | 90 / 95 |" in md
    assert "| LiLo-VLA (paper) | 78 / 88 |" in md
    table = list(csv.reader(io.StringIO(csv_text(rows))))
    assert table[0][:4] == ["method", "source", "S1 original SR", "S1 original AP"]
    assert len(table) == 1 + 1 + len(PAPER)


def test_atomic_success_counts_what_reached_the_policy() -> None:
    records = [
        {
            "result": "failure",
            "attempts": [
                ["pick up the soup", "success", None],
                ["put the soup in the basket", "failure", "verify"],
                ["pick up the soup", "failure", "reach"],
                ["pick up the soup", "failure", "interact"],
            ],
        },
        {"result": "success", "attempts": [["pick up the soup", "success", None]]},
        {"result": "failure"},  # written before attempts were recorded: skipped
    ]
    tallies = atomic_success(records)
    pick = tallies["pick up the soup"]
    assert (pick.executions, pick.successes, pick.reach_failures) == (3, 2, 1)
    assert pick.rate == 2 / 3
    assert tallies["put the soup in the basket"].rate == 0.0
    assert exhausted_steps(records) == {"pick up the soup": 1}


def test_a_worker_ends_when_the_bench_that_started_it_is_gone() -> None:
    """A worker whose parent is not the process it was started for exits within a poll or two."""
    import subprocess
    import sys
    import time

    code = "import time; from runtime.dispatch.local import watch_parent; watch_parent(-1); time.sleep(30)"
    start = time.monotonic()
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, timeout=20)
    assert done.returncode == 1
    assert time.monotonic() - start < 10


def test_a_worker_lives_while_its_bench_does() -> None:
    import subprocess
    import sys

    code = (
        "import os, time; from runtime.dispatch.local import watch_parent;"
        " watch_parent(os.getppid()); time.sleep(2.5); print('alive')"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=20)
    assert done.returncode == 0 and done.stdout.strip() == "alive"
