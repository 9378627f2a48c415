"""Coverage of the skill library: every combination the checker accepts, as atomic trials.

Enumerates the cells (skill × reference category × target and relation) of ``skills/libero.yaml``
over the categories that have an object model (:mod:`runtime.interaction.coverage`), keeps those whose
call checks clean against a scene generated for the cell, and runs each from canonical, perturbed
and "after a failure" starts (the object knocked against a basket's wall, lying where its category
can be picked lying; a drawer half open; a knob part-turned), ``--trials`` trials per cell and start
kind. It prints the matrix (skill × category × target) with the success of each cell and the mean.
Targets: every cell >= 90 %, the mean >= 97 % (clean policy). A cell whose call the checker refuses for
its generated scene (a side of a fixed object with no table there: ``lilo_dsl/sides.py``) runs no trial;
it is listed under the matrix with the diagnostic and left out of the mean.

``--cells N`` samples N cells with ``--sample-seed`` (at least enough that every skill meets each of
its categories and targets once) and reports the sampled fraction; without it every cell runs:

    .venv/bin/python benchmarks/bench_coverage.py --trials 5 --jobs 2 --seed S              # all cells
    .venv/bin/python benchmarks/bench_coverage.py --trials 5 --jobs 2 --seed S --cells 42   # a sample

For a noise profile's unlisted instructions: ``--unlisted PROFILE`` keeps the cells whose instruction
the profile does not list, ``--per-skill K`` samples K of them per skill, ``--starts canonical`` runs
the canonical starts only and ``--setup-policy`` runs the setup pick of a two-object skill with a
noisy policy (a profile's levels are fitted so; ``bench_skills.py --fit-defaults`` fits from these):

    .venv/bin/python benchmarks/bench_coverage.py --policy embedded:1.5 --unlisted noisy-80 \\
        --per-skill 4 --starts canonical --setup-policy embedded:noisy-80 --setup-tries 5 --json c.json
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from collections import Counter
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

CELL_TARGET = 0.90
MEAN_TARGET = 0.97
START_SEED_STRIDE = 100_003
"""Seed offset between the start kinds of a cell, so their layouts differ."""
SETUP_POLICY_SEED_OFFSET = 500_000
"""Seed offset of a trial's setup policy from its skill policy (``bench_skills.py`` uses the same)."""


@dataclass(frozen=True)
class Unit:
    """The trials of one cell from one kind of start."""

    skill: str
    category: str
    target: str | None
    relation: str | None
    start: str
    trials: int
    seed: int
    policy: str = "embedded"
    setup_policy: str = "embedded"
    setup_tries: int = 1


@dataclass
class Tally:
    """The outcome of one unit."""

    unit: Unit
    successes: int = 0
    failures: Counter[str] = field(default_factory=Counter)
    wall_s: float = 0.0
    refused: str | None = None
    """The checker's diagnostics when the cell's call does not check clean: no trial runs."""


_WORLD: dict[str, Any] = {}
_DIR: list[Path] = []


def _world(path: Path) -> Any:
    """The worker's world of a generated scene; one at a time."""
    from runtime.sim import SimWorld

    key = str(path)
    if key not in _WORLD:
        for old in _WORLD.values():
            old.close()
        _WORLD.clear()
        _WORLD[key] = SimWorld.from_manifest(path)
    return _WORLD[key]


def run_unit(unit: Unit) -> Tally:
    """Run one unit's trials in this process."""
    from runtime.interaction.coverage import Cell, after_failure, category_kinds, resolve
    from runtime.interaction.embedded import embedded_policy
    from runtime.interaction.trials import Perturbation, run_trial

    if not _DIR:
        _DIR.append(Path(tempfile.mkdtemp(prefix="lilo-coverage-")))
    cell = Cell(unit.skill, unit.category, unit.target, unit.relation)
    kinds = category_kinds()
    t0 = time.perf_counter()
    tally = Tally(unit)
    resolved = resolve(cell, kinds, _DIR[0])
    if isinstance(resolved, str):
        tally.refused = resolved
        return tally
    path, case = resolved
    world = _world(path)
    names = list(case.step.objects)
    prepare = after_failure(cell, names[0], names[1] if len(names) > 1 else None)
    for k in range(unit.trials):
        seed = unit.seed + k
        try:
            outcome = run_trial(
                world,
                case,
                embedded_policy(unit.policy, seed=seed),
                seed=seed,
                setup_policy=embedded_policy(unit.setup_policy, seed=seed + SETUP_POLICY_SEED_OFFSET),
                setup_tries=unit.setup_tries,
                perturbation=Perturbation() if unit.start == "perturbed" else None,
                prepare=prepare if unit.start == "after_failure" else None,
            )
        except (ValueError, KeyError) as e:  # a predicate the target cannot hold: the cell is broken
            tally.failures[f"error: {e}"] += 1
            continue
        tally.successes += outcome.success
        if outcome.failed is not None:
            tally.failures[outcome.failed] += 1
    tally.wall_s = time.perf_counter() - t0
    return tally


def units_for(
    cells: list[Any],
    trials: int,
    seed: int,
    policy: str,
    starts: tuple[str, ...] | None = None,
    setup: tuple[str, int] = ("embedded", 1),
) -> list[Unit]:
    """One unit per cell and start kind (``starts``, default all); seeds differ per start kind (by its
    place in :data:`~runtime.interaction.coverage.STARTS`, so a subset keeps each start's seeds)."""
    from runtime.interaction.coverage import STARTS

    return [
        Unit(
            c.skill,
            c.category,
            c.target,
            c.relation,
            start,
            trials,
            seed + k * START_SEED_STRIDE,
            policy,
            *setup,
        )
        for c in cells
        for k, start in enumerate(STARTS)
        if starts is None or start in starts
    ]


def unlisted_cells(cells: list[Any], profile: str) -> list[Any]:
    """The cells whose call's instruction the embedded profile ``profile`` does not list (those that
    take its default levels); a cell the checker refuses is left out."""
    from runtime.interaction.coverage import category_kinds, resolve
    from runtime.interaction.embedded import PROFILE_DIR, read_profile

    listed = {s.instruction for s in read_profile(PROFILE_DIR / f"{profile}.yaml").skills.values()}
    kinds = category_kinds()
    keep = []
    with tempfile.TemporaryDirectory(prefix="lilo-coverage-") as tmp:
        for cell in cells:
            resolved = resolve(cell, kinds, Path(tmp))
            if not isinstance(resolved, str) and resolved[1].step.instruction not in listed:
                keep.append(cell)
    return keep


def per_skill_sample(cells: list[Any], count: int, seed: int) -> list[Any]:
    """``count`` cells of each skill drawn with ``seed`` (all of a skill that has fewer), in the
    enumeration's order."""
    import random

    rng = random.Random(seed)
    picked: set[Any] = set()
    for skill in dict.fromkeys(c.skill for c in cells):
        mine = [c for c in cells if c.skill == skill]
        picked.update(rng.sample(mine, min(count, len(mine))))
    return [c for c in cells if c in picked]


def _progress(k: int, n: int, t: Tally) -> None:
    u = t.unit
    where = f" → {u.target} ({u.relation})" if u.target else ""
    result = "refused by the checker" if t.refused is not None else f"{t.successes}/{u.trials}"
    print(f"[{k}/{n}] {u.skill} {u.category}{where} {u.start}: {result}", flush=True)


def run_all(units: list[Unit], jobs: int, progress: bool = False) -> list[Tally]:
    """Run units, in this process or a pool of ``jobs`` workers; ``progress`` prints each as it ends."""
    if jobs <= 1:
        out = []
        for k, u in enumerate(units, 1):
            out.append(run_unit(u))
            if progress:
                _progress(k, len(units), out[-1])
        return out
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        futures = [pool.submit(run_unit, u) for u in units]
        if progress:
            for k, done in enumerate(as_completed(futures), 1):
                _progress(k, len(units), done.result())
        return [f.result() for f in futures]


def matrix(tallies: list[Tally]) -> tuple[str, float, float]:
    """The markdown matrix (a row per skill × category, a column per target and relation … as one table
    of cells), the mean cell success and the fraction of cells at or above :data:`CELL_TARGET`."""
    from runtime.interaction.coverage import STARTS

    by: dict[tuple[str, str, str | None, str | None], dict[str, Tally]] = {}
    refused: dict[str, str] = {}
    for t in tallies:
        u = t.unit
        if t.refused is not None:
            where = f" → {u.target} ({u.relation})" if u.target else ""
            refused[f"{u.skill} {u.category}{where}"] = t.refused
            continue
        by.setdefault((u.skill, u.category, u.target, u.relation), {})[u.start] = t
    lines = [
        "| skill | category | target (relation) | canonical | perturbed | after failure | cell | failures |",
        "|---|---|---|---|---|---|---|---|",
    ]
    rates = []
    for (skill, category, target, relation), starts in by.items():
        cols = []
        ok = n = 0
        fails: Counter[str] = Counter()
        for start in STARTS:
            t = starts.get(start)
            if t is None:
                cols.append("-")
                continue
            cols.append(f"{t.successes}/{t.unit.trials}")
            ok += t.successes
            n += t.unit.trials
            fails += t.failures
        rate = ok / max(n, 1)
        rates.append(rate)
        where = "-" if target is None else f"{target}" + (f" ({relation})" if relation else "")
        why = "; ".join(f"{k} ×{v}" for k, v in fails.most_common(2)) or "-"
        lines.append(f"| {skill} | {category} | {where} | {' | '.join(cols)} | {rate:.0%} | {why} |")
    mean = sum(rates) / max(len(rates), 1)
    at_target = sum(r >= CELL_TARGET for r in rates) / max(len(rates), 1)
    lines.append(f"| **mean** | | | | | | **{mean:.1%}** | {at_target:.0%} of cells >= 90% |")
    if refused:
        lines += ["", "Refused by the checker (no program with this call checks clean, so none runs):", ""]
        lines += [f"- `{label}`: {why}" for label, why in refused.items()]
    return "\n".join(lines), mean, at_target


def per_skill(tallies: list[Tally]) -> str:
    """Each skill's successes over all its trials (every cell and start pooled), one line."""
    pooled: dict[str, list[int]] = {}
    for t in tallies:
        if t.refused is None:
            c = pooled.setdefault(t.unit.skill, [0, 0])
            c[0] += t.successes
            c[1] += t.unit.trials
    rates = ", ".join(f"{skill} {k}/{n} ({k / max(n, 1):.0%})" for skill, (k, n) in pooled.items())
    return f"pooled per skill: {rates}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--trials", type=int, default=5, help="trials per cell and start kind (default 5)")
    parser.add_argument("--jobs", type=int, default=2, help="worker processes (default 2)")
    parser.add_argument("--seed", type=int, default=0, help="first trial seed (default 0)")
    parser.add_argument("--cells", type=int, default=0, help="sample this many cells (default: all)")
    parser.add_argument("--sample-seed", type=int, default=15, help="seed of the cell sample (default 15)")
    parser.add_argument("--skills", default="", help="comma-separated skills to keep (default: all)")
    parser.add_argument("--policy", default="embedded", help="embedded policy name (default: embedded)")
    parser.add_argument(
        "--starts", default="", help="comma-separated start kinds to run (default: all three)"
    )
    parser.add_argument(
        "--setup-policy", default="embedded", help="embedded policy of a cell's setup pick (default: clean)"
    )
    parser.add_argument("--setup-tries", type=int, default=1, help="layouts to try for a failing setup")
    parser.add_argument(
        "--unlisted", default="", help="keep the cells whose instruction this noise profile does not list"
    )
    parser.add_argument("--per-skill", type=int, default=0, help="sample this many cells per skill")
    parser.add_argument("--list", action="store_true", help="print the cells and exit")
    parser.add_argument("--json", type=Path, help="write the raw tallies here")
    args = parser.parse_args(argv)
    if args.trials < 1 or args.jobs < 1 or args.cells < 0 or args.per_skill < 0:
        parser.error("--trials and --jobs must be >= 1, --cells and --per-skill >= 0")
    if args.cells and args.per_skill:
        parser.error("--cells and --per-skill are two ways to sample: give one")

    from runtime.interaction.coverage import STARTS, enumerate_cells, sample_cells
    from runtime.interaction.embedded import PolicyNameError, noise_profile, profile_names

    starts = tuple(s for s in args.starts.split(",") if s) or None
    if starts is not None and not set(starts) <= set(STARTS):
        parser.error(f"--starts: unknown start kinds (known: {', '.join(STARTS)})")
    if args.unlisted and args.unlisted not in profile_names()[1:]:
        parser.error(
            f"--unlisted: no shipped profile `{args.unlisted}` (known: {', '.join(profile_names()[1:])})"
        )
    try:
        for name in (args.policy, args.setup_policy):
            noise_profile(name)
    except PolicyNameError as e:
        parser.error(str(e))

    cells = enumerate_cells()
    if args.skills:
        keep = set(args.skills.split(","))
        cells = [c for c in cells if c.skill in keep]
    if args.unlisted:
        cells = unlisted_cells(cells, args.unlisted)
    total = len(cells)
    if args.per_skill:
        chosen = per_skill_sample(cells, args.per_skill, args.sample_seed)
    else:
        chosen = sample_cells(cells, args.cells, args.sample_seed) if args.cells else cells
    if args.list:
        for c in chosen:
            print(c.label)
        print(f"{len(chosen)} of {total} cells")
        return 0
    t0 = time.perf_counter()
    setup = (args.setup_policy, args.setup_tries)
    units = units_for(chosen, args.trials, args.seed, args.policy, starts, setup)
    tallies = run_all(units, args.jobs, progress=True)
    table, mean, at_target = matrix(tallies)
    print(table)
    print()
    print(per_skill(tallies))
    fraction = len(chosen) / max(total, 1)
    ran = sum(t.unit.trials for t in tallies if t.refused is None)
    refused = len(
        {(t.unit.skill, t.unit.category, t.unit.target, t.unit.relation) for t in tallies if t.refused}
    )
    print(
        f"{len(chosen)} of {total} cells ({fraction:.0%}; sample seed {args.sample_seed}; "
        f"{refused} refused by the checker, left out of the mean), "
        f"{args.trials} trials per cell and start kind, seed {args.seed}, policy {args.policy}: "
        f"mean {mean:.1%}, {at_target:.0%} of cells >= {CELL_TARGET:.0%} "
        f"(targets: every cell >= {CELL_TARGET:.0%}, mean >= {MEAN_TARGET:.0%}), "
        f"{ran} trials in {time.perf_counter() - t0:.0f} s "
        f"with {args.jobs} jobs"
    )
    if args.json:
        rows = [
            {**asdict(t.unit), "successes": t.successes, "failures": dict(t.failures), "refused": t.refused}
            for t in tallies
        ]
        command = "benchmarks/bench_coverage.py " + " ".join(sys.argv[1:] if argv is None else argv)
        summary = {"cells": total, "sampled": len(chosen), "command": command, "tallies": rows}
        args.json.write_text(json.dumps(summary, indent=1))
    return 0 if mean >= MEAN_TARGET and at_target >= 1.0 else 1


if __name__ == "__main__":
    sys.exit(main())
