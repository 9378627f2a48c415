"""Runs bench episodes in worker processes; the parent appends each finished episode to the results
file as it arrives, skipping the ones a previous run already finished."""

from __future__ import annotations

import hashlib
import json
import multiprocessing
import os
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from .results import Record, ResultsFile, episode_key


@dataclass(frozen=True)
class EpisodeSpec:
    """One episode to run: a task's program, the trial number, its seed and the configuration."""

    task: str
    file: str
    trial: int
    seed: int
    world: str
    policy: str
    ablation: str | None
    base_seed: int = 0

    @property
    def config(self) -> str:
        """The configuration as a stable string (part of the episode's key): everything but the trial."""
        return json.dumps(
            {
                "world": self.world,
                "policy": self.policy,
                "ablation": self.ablation,
                "base_seed": self.base_seed,
                "file": str(Path(self.file).resolve()),
            },
            sort_keys=True,
        )


def episode_seed(base: int, task: str, trial: int) -> int:
    """A seed per (base seed, task, trial), stable across runs and machines."""
    digest = hashlib.sha256(f"{base}:{task}:{trial}".encode()).digest()
    return int.from_bytes(digest[:4], "little")


def plan_episodes(
    tasks: Iterable[tuple[str, Path]], trials: int, seed: int, world: str, policy: str, ablation: str | None
) -> list[EpisodeSpec]:
    """Every (task, trial) episode of a bench run, in order."""
    return [
        EpisodeSpec(tid, str(path), k, episode_seed(seed, tid, k), world, policy, ablation, seed)
        for tid, path in tasks
        for k in range(trials)
    ]


EpisodeFn = Callable[[EpisodeSpec], Record]


def run_all(
    specs: list[EpisodeSpec],
    results: ResultsFile,
    episode_fn: EpisodeFn,
    *,
    workers: int,
    on_record: Callable[[Record, int, int], None] | None = None,
) -> list[Record]:
    """Run the episodes not yet in ``results``; returns all records of ``specs`` (old and new)."""
    results.repair_tail()
    done = results.done()
    todo = [s for s in specs if (s.task, s.trial, s.config) not in done]
    total, finished = len(specs), len(specs) - len(todo)
    crashed: dict[tuple[str, int, str], Record] = {}
    for record in _execute(todo, episode_fn, workers):
        results.append(record)
        (crashed if "error" in record else done)[episode_key(record)] = record
        finished += 1
        if on_record is not None:
            on_record(record, finished, total)
    keys = [(s.task, s.trial, s.config) for s in specs]
    return [done.get(k) or crashed[k] for k in keys if k in done or k in crashed]


def _execute(todo: list[EpisodeSpec], episode_fn: EpisodeFn, workers: int) -> Iterator[Record]:
    if workers <= 1:
        for spec in todo:
            yield _guarded(episode_fn, spec)
        return
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(
        max_workers=workers, mp_context=ctx, initializer=watch_parent, initargs=(os.getpid(),)
    ) as pool:
        pending: set[Future[Record]] = set()
        queue = list(reversed(todo))
        while queue or pending:
            while queue and len(pending) < workers * 2:
                pending.add(pool.submit(_guarded, episode_fn, queue.pop()))
            finished, pending = wait(pending, return_when=FIRST_COMPLETED)
            for fut in finished:
                yield fut.result()


PARENT_POLL_S = 1.0


def watch_parent(parent_pid: int) -> None:
    """Worker initializer: end this worker within :data:`PARENT_POLL_S` once the bench process that
    started it is gone. A bench killed on its own (``kill PID``) cannot shut its pool down, and its
    workers would otherwise run on, holding a simulator each."""

    def watch() -> None:
        while os.getppid() == parent_pid:
            time.sleep(PARENT_POLL_S)
        os._exit(1)

    threading.Thread(target=watch, name="watch-parent", daemon=True).start()


def _guarded(episode_fn: EpisodeFn, spec: EpisodeSpec) -> Record:
    """Run one episode; a crash of the episode becomes a failed record with reason ``world``."""
    start = time.perf_counter()
    try:
        record = episode_fn(spec)
    except Exception as e:
        # Kept for the record, but not counted as done: a rerun tries the episode again.
        record = {"result": "failure", "reason": "world", "sr": 0, "ap": 0.0, "goal": None, "error": repr(e)}
    base: dict[str, Any] = {**asdict(spec), "config": spec.config}
    base.update(record)
    base.setdefault("wall_s", round(time.perf_counter() - start, 3))
    return base
