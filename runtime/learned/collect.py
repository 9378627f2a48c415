"""Collect demonstrations of a skill library's catalogue from the clean scripted expert.

Each demonstration is one atomic-skill trial (:func:`~runtime.interaction.trials.run_trial`): the scene
laid out by the trial's seed with its random distractors, the skill's setup (a place's pick) run by the
expert, the start pose ``T_init = T_approach · exp(ξ^)`` with ``ξ ~ N(0, Σ)``, then the skill, every
control step recorded by a :class:`~runtime.learned.recorder.FrameRecorder`. Demonstrations whose
success checks fail are dropped (and counted); the others are written to a LeRobot dataset.

Seeds are per skill and in order: the ``k``-th attempt of the catalogue's ``i``-th skill uses layout seed
``seed + SKILL_SEED_STRIDE · i + k``. A skill short of its episodes after a round (dropped
demonstrations) gets further attempts, up to ``MAX_ATTEMPTS_FACTOR`` times its target. Every attempt
is journalled (``meta/lilo_collect_attempts.jsonl``; written episodes also name their skill id and seed
in ``meta/episodes.jsonl``), so a rerun skips what was done and continues.
"""

from __future__ import annotations

import json
import time
from collections import Counter
from collections.abc import Callable, Iterator, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from runtime.interaction.scripted import ScriptedPolicy
from runtime.interaction.trials import MAX_STEPS, GaussianPerturbation, SkillCase, load_cases, run_trial

from .features import Frame
from .layout import DatasetError, read_json, read_jsonl, write_atomic
from .recorder import FrameRecorder
from .writer import DatasetWriter

if TYPE_CHECKING:
    from runtime.dispatch.base import Backend
    from runtime.sim import SimWorld

SKILL_SEED_STRIDE = 10_000
MAX_ATTEMPTS_FACTOR = 2
CONFIG_FILE = "meta/lilo_collect.json"
ATTEMPTS_FILE = "meta/lilo_collect_attempts.jsonl"
DEFAULT_SIGMA_POS_M = GaussianPerturbation().sigma_pos_m
DEFAULT_SIGMA_ROT_RAD = GaussianPerturbation().sigma_rot_rad


@dataclass(frozen=True)
class CollectConfig:
    """What a dataset's demonstrations were made with; a resumed collection must use the same.

    Attributes:
        library: the skill library file (None: the shipped ``libero``).
        scenes: the directory of scene manifests (None: the shipped scenes).
        sigma_pos_m: per-axis standard deviation of the start's translation, metres.
        sigma_rot_rad: per-axis standard deviation of the start's rotation, radians.
        seed: the base layout seed.
        max_steps: the step budget of one skill execution.
        fps: the control rate the frames are recorded at.
    """

    library: str | None = None
    scenes: str | None = None
    sigma_pos_m: float = DEFAULT_SIGMA_POS_M
    sigma_rot_rad: float = DEFAULT_SIGMA_ROT_RAD
    seed: int = 0
    max_steps: int = MAX_STEPS
    fps: int = 20


@dataclass(frozen=True)
class DemoJob:
    """One demonstration attempt: a catalogue skill and its layout seed."""

    skill_id: str
    seed: int
    config: CollectConfig


@dataclass(frozen=True)
class DemoResult:
    """An attempt's outcome; ``frames`` is empty unless it succeeded."""

    job: DemoJob
    success: bool
    failed: str | None
    frames: list[Frame]
    instruction: str
    skill: str
    category: str
    wall_s: float
    lost: bool = False


@dataclass
class CollectSummary:
    """The counts of a collection run (this run's attempts, and the dataset's totals after it)."""

    written: int = 0
    frames: int = 0
    dropped: Counter[str] = field(default_factory=Counter)
    lost: int = 0
    total_episodes: int = 0
    total_frames: int = 0
    short: dict[str, int] = field(default_factory=dict)
    wall_s: float = 0.0


class CollectError(DatasetError):
    """A collection cannot start (a resumed dataset made with other settings, an unknown skill id)."""


_WORLD: dict[str, Any] = {}
_CASES: dict[tuple[str | None, str | None], dict[str, SkillCase]] = {}


def _cases(config: CollectConfig) -> dict[str, SkillCase]:
    key = (config.library, config.scenes)
    if key not in _CASES:
        lib = Path(config.library) if config.library else None
        scenes = Path(config.scenes) if config.scenes else None
        _CASES[key] = {c.id: c for c in load_cases(lib, scenes)}
    return _CASES[key]


def _world(case: SkillCase, config: CollectConfig) -> SimWorld:
    """This process's world of a scene; one at a time (the previous one is closed)."""
    from lilo_dsl.worlds import shipped_scene
    from runtime.sim import SimWorld

    path = Path(config.scenes) / f"{case.scene}.yaml" if config.scenes else shipped_scene(case.scene)
    key = str(path)
    if key not in _WORLD:
        for old in _WORLD.values():
            old.close()
        _WORLD.clear()
        _WORLD[key] = SimWorld.from_manifest(path)
    world: SimWorld = _WORLD[key]
    return world


def collect_demo(job: DemoJob) -> DemoResult:
    """Run and record one demonstration attempt in this process (a dispatch job function)."""
    start = time.perf_counter()
    case = _cases(job.config)[job.skill_id]
    world = _world(case, job.config)
    recorder = FrameRecorder()
    outcome = run_trial(
        world,
        case,
        ScriptedPolicy(),
        seed=job.seed,
        perturbation=GaussianPerturbation(job.config.sigma_pos_m, job.config.sigma_rot_rad),
        recorder=recorder,
    )
    ok = outcome.success and bool(recorder.frames)
    return DemoResult(
        job=job,
        success=ok,
        failed=None if ok else (outcome.failed or "no control step was recorded"),
        frames=recorder.frames if ok else [],
        instruction=case.step.instruction,
        skill=case.step.skill,
        category=recorder.category,
        wall_s=time.perf_counter() - start,
    )


def lost_demo(job: DemoJob, why: str) -> DemoResult:
    """What stands in for an attempt whose worker died (not journalled: a rerun tries it again)."""
    return DemoResult(job, False, f"lost: {why}", [], "", "", "", 0.0, lost=True)


class Collection:
    """A collection into one dataset directory: its settings, what was attempted, what comes next.

    Args:
        root: the dataset directory (created, or reopened to continue).
        config: the settings; a reopened dataset's recorded settings must equal them.
        skill_ids: the catalogue skills to collect (default: all).
        episodes_per_skill: written demonstrations wanted per skill (counting earlier runs').

    Raises:
        CollectError: unknown skill ids, or a dataset collected with other settings.
        DatasetError: ``root`` is not a dataset this writer can append to.
    """

    def __init__(
        self,
        root: Path,
        config: CollectConfig,
        skill_ids: Sequence[str] | None,
        episodes_per_skill: int,
    ) -> None:
        if episodes_per_skill < 1:
            raise CollectError("--episodes-per-skill must be at least 1")
        self.root, self.config, self.target = Path(root), config, episodes_per_skill
        try:
            cases = _cases(config)
        except ValueError as e:
            raise CollectError(str(e)) from None
        self.order = list(cases)
        unknown = [s for s in skill_ids or [] if s not in cases]
        if unknown:
            raise CollectError(f"unknown skill ids {', '.join(unknown)} (known: {', '.join(self.order)})")
        self.skill_ids = list(skill_ids) if skill_ids else self.order
        saved = self.root / CONFIG_FILE
        if saved.exists():
            recorded = read_json(saved)
            if recorded != asdict(config):
                diff = {k: (recorded.get(k), v) for k, v in asdict(config).items() if recorded.get(k) != v}
                raise CollectError(f"{saved}: the dataset was collected with other settings {diff}")
        self.writer = DatasetWriter(self.root, fps=config.fps)
        write_atomic(saved, json.dumps(asdict(config), indent=2) + "\n")
        self.successes: Counter[str] = Counter()
        self.attempted: dict[str, set[int]] = {s: set() for s in self.order}
        for ep in self.writer.episodes:
            if "lilo_skill_id" in ep and "lilo_seed" in ep:
                self.successes[str(ep["lilo_skill_id"])] += 1
                self.attempted.setdefault(str(ep["lilo_skill_id"]), set()).add(int(ep["lilo_seed"]))
        journal = self.root / ATTEMPTS_FILE
        for row in read_jsonl(journal, drop_partial_last=True) if journal.exists() else []:
            if not row.get("ok"):
                self.attempted.setdefault(str(row.get("skill_id")), set()).add(int(row.get("seed", -1)))

    def seed_of(self, skill_id: str, k: int) -> int:
        """The layout seed of a skill's ``k``-th attempt."""
        return self.config.seed + SKILL_SEED_STRIDE * self.order.index(skill_id) + k

    def next_round(self) -> list[DemoJob]:
        """The attempts that may bring every skill to its target: as many as it is short, unattempted."""
        jobs = []
        for sid in self.skill_ids:
            need = self.target - self.successes[sid]
            k = 0
            while need > 0 and k < MAX_ATTEMPTS_FACTOR * self.target:
                seed = self.seed_of(sid, k)
                if seed not in self.attempted[sid]:
                    jobs.append(DemoJob(sid, seed, self.config))
                    need -= 1
                k += 1
        return jobs

    def planned(self) -> int:
        """Episodes still wanted over the chosen skills."""
        return sum(max(self.target - self.successes[s], 0) for s in self.skill_ids)

    def take(self, result: DemoResult) -> int | None:
        """Write a successful demonstration (its episode index) or journal a dropped one (None)."""
        job = result.job
        if result.lost:
            return None
        self.attempted[job.skill_id].add(job.seed)
        index = None
        if result.success:
            index = self.writer.add_episode(
                result.frames,
                instruction=result.instruction,
                skill=result.skill,
                category=result.category,
                extra={"lilo_skill_id": job.skill_id, "lilo_seed": job.seed},
            )
            self.successes[job.skill_id] += 1
        row = {"skill_id": job.skill_id, "seed": job.seed, "ok": result.success, "failed": result.failed}
        row["episode_index"] = index
        with (self.root / ATTEMPTS_FILE).open("a", encoding="utf-8") as fh:
            fh.write(json.dumps(row) + "\n")
        return index

    def run(
        self, backend: Backend, on_result: Callable[[DemoResult, int | None], None] | None = None
    ) -> CollectSummary:
        """Attempt rounds until every chosen skill has its episodes or its attempts; write as they come."""
        start = time.perf_counter()
        summary = CollectSummary()
        for result in self._results(backend):
            index = self.take(result)
            if result.lost:
                summary.lost += 1
            elif index is None:
                summary.dropped[result.failed or "unknown"] += 1
            else:
                summary.written += 1
                summary.frames += len(result.frames)
            if on_result is not None:
                on_result(result, index)
        self.writer.finalize()
        summary.total_episodes = self.writer.num_episodes
        summary.total_frames = self.writer.total_frames
        summary.short = {s: self.target - n for s in self.skill_ids if (n := self.successes[s]) < self.target}
        summary.wall_s = time.perf_counter() - start
        return summary

    def _results(self, backend: Backend) -> Iterator[DemoResult]:
        while True:
            jobs = self.next_round()
            if not jobs:
                return
            lost = 0
            for result in backend.map_unordered(collect_demo, jobs, lost_demo):
                lost += result.lost
                yield result
            if lost:  # a worker keeps dying: stop, a rerun tries those attempts again
                return


def frames_per_second(summary: CollectSummary) -> float:
    """Frames written per second of wall time in this run."""
    return summary.frames / summary.wall_s if summary.wall_s > 0 else float("nan")
