"""Runs bench episodes on a dispatch backend (worker processes here, or Ray tasks); this process
appends each finished episode to the results file as it arrives, skipping the ones a previous run
already finished."""

from __future__ import annotations

import hashlib
import json
import time
from collections.abc import Callable, Iterable
from dataclasses import asdict, dataclass
from functools import partial
from pathlib import Path

from runtime.dispatch.base import Backend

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
    backend: Backend,
    on_record: Callable[[Record, int, int], None] | None = None,
) -> list[Record]:
    """Run the episodes not yet in ``results`` on ``backend``; returns all records of ``specs`` (old
    and new). Each record is appended to ``results`` the moment it comes back, so a run stopped at
    any point resumes with the episodes it had not finished."""
    results.repair_tail()
    done = results.done()
    todo = [s for s in specs if (s.task, s.trial, s.config) not in done]
    total, finished = len(specs), len(specs) - len(todo)
    crashed: dict[tuple[str, int, str], Record] = {}
    for record in backend.map_unordered(partial(_guarded, episode_fn), todo, lost_episode):
        results.append(record)
        (crashed if "error" in record else done)[episode_key(record)] = record
        finished += 1
        if on_record is not None:
            on_record(record, finished, total)
    keys = [(s.task, s.trial, s.config) for s in specs]
    return [done.get(k) or crashed[k] for k in keys if k in done or k in crashed]


def _spec_fields(spec: EpisodeSpec) -> Record:
    return {**asdict(spec), "config": spec.config}


def _crashed(spec: EpisodeSpec, error: str, wall_s: float | None) -> Record:
    # Kept for the record, but not counted as done: a rerun tries the episode again.
    record = {"result": "failure", "reason": "world", "sr": 0, "ap": 0.0, "goal": None, "error": error}
    return {**_spec_fields(spec), **record, **({} if wall_s is None else {"wall_s": wall_s})}


def _guarded(episode_fn: EpisodeFn, spec: EpisodeSpec) -> Record:
    """Run one episode; a crash of the episode becomes a failed record with reason ``world``."""
    start = time.perf_counter()
    try:
        record = episode_fn(spec)
    except Exception as e:
        return _crashed(spec, repr(e), round(time.perf_counter() - start, 3))
    base = _spec_fields(spec)
    base.update(record)
    base.setdefault("wall_s", round(time.perf_counter() - start, 3))
    return base


def lost_episode(spec: EpisodeSpec, why: str) -> Record:
    """The record of an episode the backend lost (its worker died past every retry): a crash."""
    return _crashed(spec, f"lost: {why}", None)


def comparable(record: Record) -> Record:
    """A record without its wall-clock figures (every ``*_s`` field, at the top and in ``timings``):
    what two runs of the same episode must agree on (decisions, outcomes, metrics, counts)."""
    out = {k: v for k, v in record.items() if not k.endswith("_s")}
    if isinstance(out.get("timings"), dict):
        out["timings"] = {k: v for k, v in out["timings"].items() if not k.endswith("_s")}
    return out
