"""Overhead of the Ray backend against the local pool: the same small sim bench on both, in one run.

Usage: ``python benchmarks/bench_ray.py [--tasks T1 T3] [--trials 4] [--workers 2] [--policy P]
[--seed 0] [--order local-1thread,ray,local]``. Each run gets ``--workers`` worker slots (local: that
many spawned processes; Ray: a local instance of that many CPUs, loopback only) and a fresh results
file. ``local-1thread`` is the local pool with ``OMP_NUM_THREADS=1`` in its workers, which Ray sets
for a one-CPU task: against it the difference is the dispatch alone, against ``local`` (torch's
default threads) it is what a user sees. For each run the script prints its wall time (workers
starting, the episodes, the last result back), per episode, and the Ray instance's own start and
stop, which a run pays once, and the worker-slot time spent outside episodes (slots × run time less
the episodes' own wall time, per episode: worker start, dispatch, results coming back), which does
not move with how fast the episodes themselves run; then Ray's overhead per episode against each
local run, with and without the instance's start, and whether the records agree on everything but
wall-clock figures (decisions, outcomes, metrics). The load average is printed beside each run:
other jobs on the cores move the figures.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

from runtime.bench.episode import run_episode
from runtime.bench.results import Record, ResultsFile, episode_key
from runtime.bench.runner import EpisodeSpec, comparable, plan_episodes, run_all
from runtime.bench.table import benchmark_tasks
from runtime.dispatch.local import LocalPool


def _run_local(specs: list[EpisodeSpec], out: Path, workers: int) -> tuple[float, float, list[Record]]:
    """(start s, run s, records) on the local pool (its processes start inside the run)."""
    t0 = time.perf_counter()
    records = run_all(specs, ResultsFile(out), run_episode, backend=LocalPool(workers))
    return 0.0, time.perf_counter() - t0, records


def _run_local_one_thread(
    specs: list[EpisodeSpec], out: Path, workers: int
) -> tuple[float, float, list[Record]]:
    """The local pool with ``OMP_NUM_THREADS=1`` in its workers, as Ray sets it for a one-CPU task."""
    before = os.environ.get("OMP_NUM_THREADS")
    os.environ["OMP_NUM_THREADS"] = "1"  # read by torch in each spawned worker
    try:
        return _run_local(specs, out, workers)
    finally:
        if before is None:
            del os.environ["OMP_NUM_THREADS"]
        else:
            os.environ["OMP_NUM_THREADS"] = before


def _run_ray(specs: list[EpisodeSpec], out: Path, workers: int) -> tuple[float, float, list[Record]]:
    """(start + stop s of the Ray instance, run s, records) on a local Ray instance."""
    from runtime.dispatch.ray_cluster import RayBackend

    t0 = time.perf_counter()
    backend = RayBackend(num_cpus=workers)
    start_s = time.perf_counter() - t0
    try:
        t1 = time.perf_counter()
        records = run_all(specs, ResultsFile(out), run_episode, backend=backend)
        run_s = time.perf_counter() - t1
    finally:
        t2 = time.perf_counter()
        backend.close()
        start_s += time.perf_counter() - t2
    return start_s, run_s, records


RUNNERS = {"local": _run_local, "local-1thread": _run_local_one_thread, "ray": _run_ray}


def main() -> int:
    """Run the bench on both backends and print the comparison."""
    ap = argparse.ArgumentParser(description="Per-episode overhead of lilo bench --backend ray.")
    ap.add_argument("--tasks", nargs="+", default=["T1", "T3"], help="task ids (default T1 T3)")
    ap.add_argument("--trials", type=int, default=4, help="trials per task (default 4)")
    ap.add_argument("--workers", type=int, default=2, help="worker slots of each backend (default 2)")
    ap.add_argument("--policy", default="embedded", help="skill policy (default embedded)")
    ap.add_argument("--seed", type=int, default=0, help="base seed of the episodes (default 0)")
    ap.add_argument(
        "--order",
        default="local-1thread,ray,local",
        help="the runs, in order, from local, local-1thread and ray (default local-1thread,ray,local)",
    )
    args = ap.parse_args()
    order = args.order.split(",")
    if "ray" not in order or not {"local", "local-1thread"} & set(order) or not set(order) <= set(RUNNERS):
        ap.error("--order must name ray, local and/or local-1thread, each at most once")
    if len(set(order)) != len(order):
        ap.error("--order names a run twice")
    known = benchmark_tasks()
    unknown = [t for t in args.tasks if t not in known]
    if unknown:
        ap.error(f"unknown task ids: {' '.join(unknown)}")
    specs = plan_episodes(
        [(t, known[t].file) for t in args.tasks], args.trials, args.seed, "sim", args.policy, None
    )
    n = len(specs)
    print(
        f"{n} sim episodes ({' '.join(args.tasks)} × {args.trials}, policy {args.policy}, base seed"
        f" {args.seed}), {args.workers} worker slots each; {os.cpu_count()} cores"
    )
    figures: dict[str, tuple[float, float, list[Record]]] = {}
    with tempfile.TemporaryDirectory(prefix="bench_ray_") as tmp:
        for name in order:
            load = os.getloadavg()[0]
            figures[name] = RUNNERS[name](specs, Path(tmp) / f"{name}.jsonl", args.workers)
            start_s, run_s, records = figures[name]
            inside = sum(float(r.get("wall_s", 0.0)) for r in records) / max(1, len(records))
            # Slot time not spent inside an episode: starting workers, dispatch, results coming back.
            idle = (run_s * args.workers - inside * len(records)) / max(1, len(records))
            print(
                f"{name:>13}: run {run_s:6.1f} s = {run_s / n:5.2f} s/episode; inside the worker"
                f" {inside:5.2f} s/episode; slot time outside episodes {idle:5.2f} s/episode;"
                f" instance start+stop {start_s:5.1f} s; load before {load:.1f}"
            )
    ray_start, ray_s, ray_records = figures["ray"]
    b = {episode_key(r): comparable(r) for r in ray_records}
    same = True
    for name in [o for o in order if o != "ray"]:
        _, local_s, local_records = figures[name]
        over, over_all = (ray_s - local_s) / n, (ray_s + ray_start - local_s) / n
        a = {episode_key(r): comparable(r) for r in local_records}
        equal = a == b and len(a) == n
        same &= equal
        differ = sorted(k[:2] for k in a.keys() | b.keys() if a.get(k) != b.get(k))
        print(
            f"ray against {name}: {over:+.2f} s per episode ({100 * over / (local_s / n):+.1f}% of"
            f" {local_s / n:.2f} s); with the instance's start and stop spread over the run"
            f" {over_all:+.2f} s ({100 * over_all / (local_s / n):+.1f}%); records equal (all but *_s"
            f" fields): {equal}; differing episodes: {differ}"
        )
    broken = sum("error" in r for _, _, records in figures.values() for r in records)
    print(f"{broken} broken episodes in all runs")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
