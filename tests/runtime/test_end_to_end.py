"""End to end in the simulated world: `lilo run` of a short task, a `lilo bench` run killed midway
that a rerun completes with every episode counted once, and a bench episode that `lilo run --seed`
reproduces."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from runtime.bench.results import ResultsFile

ROOT = Path(__file__).resolve().parents[2]
LILO = [sys.executable, "-m", "lilo_dsl.cli"]

pytestmark = pytest.mark.sim


def test_lilo_run_stove_and_moka_in_the_simulator(tmp_path: Path) -> None:
    trace = tmp_path / "run.jsonl"
    done = subprocess.run(
        [*LILO, "run", "tasks/stove_moka.lilo", "--seed", "0", "--json", "--trace", str(trace)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    # Whether this one layout succeeds is not the point (test_embodied.py has the k-of-n properties):
    # the command runs the task to an end and reports it consistently.
    assert done.returncode in (0, 3), done.stderr
    run = json.loads(done.stdout)
    assert set(run) == {"result", "reason", "steps", "completed", "sr", "ap", "goal", "events"}
    assert (run["result"] == "success") == (done.returncode == 0) == (run["sr"] == 1)
    assert run["steps"] == 3 and len(run["events"]) >= 1 and isinstance(run["goal"], bool)
    assert run["events"][0]["call"] == "turn_on(stove_1)"
    lines = [json.loads(line) for line in trace.read_text().splitlines()]
    assert len(lines) == len(run["events"]) + 1


def _records(path: Path) -> list[dict[str, object]]:
    return list(ResultsFile(path).records())


def test_a_killed_bench_resumes_and_counts_every_episode_once(tmp_path: Path) -> None:
    out = tmp_path / "bench"
    results = out / "results.jsonl"
    args = [*LILO, "bench", "T1", "--trials", "3", "--workers", "1", "--out", str(out)]
    proc = subprocess.Popen(
        args, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
    )
    try:
        deadline = time.monotonic() + 240
        while len(_records(results)) < 1 and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.2)
        assert len(_records(results)) >= 1, "the first episode never finished"
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(30)
    before = _records(results)
    assert 1 <= len(before) < 3
    rerun = subprocess.run(args, cwd=ROOT, capture_output=True, text=True, timeout=400)
    assert rerun.returncode == 0, rerun.stderr
    after = _records(results)
    assert sorted(int(r["trial"]) for r in after) == [0, 1, 2]
    assert after[: len(before)] == before
    assert "| **embedded** (lilo) |" in (out / "table1.md").read_text()
    assert (out / "table1.csv").exists() and (out / "table1.png").stat().st_size > 0


def test_a_bench_episode_runs_as_lilo_run_with_its_seed(tmp_path: Path) -> None:
    # A worker that ran another episode first (this pair once ended apart: the reused pybullet world
    # solved the fingers' contacts with the box in another order) against a fresh process.
    from runtime.bench.episode import run_episode
    from runtime.bench.runner import EpisodeSpec

    file, policy = str(ROOT / "tasks/kitchen_org_v1.lilo"), "embedded:noisy-80"
    run_episode(EpisodeSpec("T14", file, 0, 994441722, "sim", policy, None, 0))
    bench = run_episode(EpisodeSpec("T14", file, 1, 2124310594, "sim", policy, None, 0))
    done = subprocess.run(
        [*LILO, "run", file, "--seed", "2124310594", "--policy", policy, "--json"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode in (0, 3), done.stderr
    run = json.loads(done.stdout)
    ran = [(e["outcome"], e["decision"]) for e in run["events"]]
    benched = [(o, d) for (_, o, _), d in zip(bench["attempts"], bench["decisions"], strict=True)]
    assert ran == benched
    assert (run["sr"], run["ap"], run["goal"]) == (bench["sr"], bench["ap"], bench["goal"])


ZERO_SHOT = {
    # An object no task picks (the red mug) and a relation no task uses (left_of).
    "mug_pudding": """task zero_shot "Red mug and pudding, an order no task has"
scene mug_pudding
goal on(red_mug_1, plate_1) and left_of(chocolate_pudding_1, plate_1)

pick(red_mug_1)
  -> place(red_mug_1, plate_1)
  -> pick(chocolate_pudding_1)
  -> place(chocolate_pudding_1, plate_1, relation=left_of)
""",
    # Another order and another target over the dense kitchen: close first, cheese onto a plate.
    "kitchen_org": """task zero_shot_2 "Close the drawer, then the cheese onto a plate"
scene kitchen_org
goal on(cream_cheese_1, plate_2) and closed(bottom_drawer)

close(bottom_drawer)
  -> pick(cream_cheese_1)
  -> place(cream_cheese_1, plate_2)
""",
}


@pytest.mark.parametrize("scene", sorted(ZERO_SHOT))
def test_new_programs_over_the_same_scenes_run_without_change(scene: str, tmp_path: Path) -> None:
    # Task success in at least two of three layouts: a property of the skills, not of one layout.
    program = tmp_path / f"{scene}_zero_shot.lilo"
    program.write_text(ZERO_SHOT[scene], encoding="utf-8")
    manifest = str(ROOT / "tasks" / "scenes" / f"{scene}.yaml")
    succeeded = 0
    for seed in ("0", "1", "2"):
        done = subprocess.run(
            [*LILO, "run", str(program), "--scene", manifest, "--seed", seed, "--json"],
            cwd=tmp_path,
            capture_output=True,
            text=True,
            timeout=300,
        )
        assert done.returncode in (0, 3), done.stderr
        run = json.loads(done.stdout)
        succeeded += (run["result"], run["goal"]) == ("success", True)
    assert succeeded >= 2, f"task success in {succeeded} of 3 layouts"
