"""Benchmark the embedded skill policy on the 22 atomic skills of the skill library's catalogue.

Each skill runs ``--trials`` trials from its canonical approach pose and as many from perturbed starts
(``T_approach · exp(ξ^)`` with |v| = 2 cm and |ω| = 5° in a random direction), in the simulated world,
success judged by the library's checks. Targets: >= 95 % per skill canonical, >= 90 % perturbed.

``--levels`` instead sweeps noise levels of the policy (canonical starts only) and prints each skill's
success at each level; ``--around PROFILE`` sweeps each skill around its level in a profile (a finer
second pass); ``--fit`` reads such sweeps (their ``--json``) and fits every skill's level to a target
success, the calibration behind the ``embedded:noisy-80`` profile:

    .venv/bin/python benchmarks/bench_skills.py --trials 20 --jobs 2 --json runs/bench_skills.json
    .venv/bin/python benchmarks/bench_skills.py --trials 20 --levels 0,0.25,0.5,1,2,4 --json runs/sweep.json
    .venv/bin/python benchmarks/bench_skills.py --fit runs/sweep.json --target 0.8 \\
        --write runtime/interaction/noise_profiles/noisy-80.yaml

``--fit-defaults`` fits the profile's ``defaults``, each library skill's level for the instructions the
profile does not list, from sweeps of unlisted coverage cells (``bench_coverage.py --unlisted``, one
``--policy embedded:LEVEL`` a run, their ``--json``): a skill's level is the one at which its cells,
pooled, succeed ``--target`` of the time; a skill with no such cell takes the median level of the listed
skills whose instructions fit its template:

    .venv/bin/python benchmarks/bench_skills.py --fit-defaults runs/cov_*.json --target 0.8 \\
        --setup-policy embedded:noisy-80 --update runtime/interaction/noise_profiles/noisy-80.yaml \\
        --write runtime/interaction/noise_profiles/noisy-80.yaml
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from collections import Counter
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

CANONICAL_TARGET = 0.95
PERTURBED_TARGET = 0.90
PERTURBED_SEED_OFFSET = 1000
SETUP_POLICY_SEED_OFFSET = 500_000


@dataclass(frozen=True)
class Unit:
    """One batch of trials: a skill, canonical or perturbed starts, a policy name."""

    skill: str
    perturbed: bool
    policy: str
    trials: int
    seed: int
    render: bool
    setup_policy: str = "embedded"
    setup_tries: int = 1


@dataclass
class Tally:
    """The outcome of one batch."""

    unit: Unit
    successes: int = 0
    failures: Counter[str] = field(default_factory=Counter)
    steps: list[int] = field(default_factory=list)
    wall_s: list[float] = field(default_factory=list)


_WORLD: dict[str, Any] = {}
_CASES: dict[str, Any] = {}


def _world(scene: str) -> Any:
    """The worker's world for a scene; one at a time (the previous one is closed)."""
    from lilo_dsl.worlds import shipped_scene
    from runtime.sim import SimWorld

    if scene not in _WORLD:
        for old in _WORLD.values():
            old.close()
        _WORLD.clear()
        _WORLD[scene] = SimWorld.from_manifest(shipped_scene(scene))
    return _WORLD[scene]


def run_unit(unit: Unit) -> Tally:
    """Run one batch of trials in this process."""
    from runtime.interaction.embedded import embedded_policy
    from runtime.interaction.trials import Perturbation, load_cases, run_trial

    if not _CASES:
        _CASES.update({c.id: c for c in load_cases()})
    case = _CASES[unit.skill]
    world = _world(case.scene)
    tally = Tally(unit)
    for k in range(unit.trials):
        seed = unit.seed + k + (PERTURBED_SEED_OFFSET if unit.perturbed else 0)
        policy = embedded_policy(unit.policy, seed=seed)
        setup = embedded_policy(unit.setup_policy, seed=seed + SETUP_POLICY_SEED_OFFSET)
        outcome = run_trial(
            world,
            case,
            policy,
            seed=seed,
            perturbation=Perturbation() if unit.perturbed else None,
            render=unit.render,
            setup_policy=setup,
            setup_tries=unit.setup_tries,
        )
        tally.successes += outcome.success
        if outcome.failed is not None:
            tally.failures[outcome.failed] += 1
        if outcome.result is not None:
            tally.steps.append(outcome.result.steps)
        tally.wall_s.append(outcome.wall_s)
    return tally


def _run_all(units: list[Unit], jobs: int) -> list[Tally]:
    if jobs <= 1:
        return [run_unit(u) for u in units]
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        return list(pool.map(run_unit, units))


def _rate(t: Tally) -> float:
    return t.successes / max(t.unit.trials, 1)


def _mean(xs: list[float] | list[int]) -> float:
    return sum(xs) / len(xs) if xs else float("nan")


def _skill_table(tallies: list[Tally], titles: dict[str, str]) -> tuple[str, bool]:
    by = {(t.unit.skill, t.unit.perturbed): t for t in tallies}
    lines = [
        "| id | skill | canonical | perturbed (2 cm, 5°) | steps (mean) | s / trial | failures |",
        "|---|---|---|---|---|---|---|",
    ]
    ok = True
    for sid in titles:
        canon, pert = by.get((sid, False)), by.get((sid, True))
        if canon is None or pert is None:
            continue
        ok &= _rate(canon) >= CANONICAL_TARGET and _rate(pert) >= PERTURBED_TARGET
        fails = (canon.failures + pert.failures).most_common(2)
        rates = f"{canon.successes}/{canon.unit.trials} | {pert.successes}/{pert.unit.trials}"
        cost = f"{_mean(canon.steps + pert.steps):.0f} | {_mean(canon.wall_s + pert.wall_s):.2f}"
        why = "; ".join(f"{k} ×{v}" for k, v in fails) or "-"
        lines.append(f"| {sid} | {titles[sid]} | {rates} | {cost} | {why} |")
    canon_all = [t for t in tallies if not t.unit.perturbed]
    pert_all = [t for t in tallies if t.unit.perturbed]
    averages = f"{_mean([_rate(t) for t in canon_all]):.1%} | {_mean([_rate(t) for t in pert_all]):.1%}"
    lines.append(f"| | **average** | {averages} | | | |")
    return "\n".join(lines), ok


def _level_table(tallies: list[Tally], titles: dict[str, str], levels: list[str]) -> str:
    by = {(t.unit.skill, t.unit.policy): t for t in tallies}
    lines = ["| id | " + " | ".join(levels) + " |", "|---|" + "---|" * len(levels)]
    for sid in titles:
        cells = [f"{by[(sid, lv)].successes}/{by[(sid, lv)].unit.trials}" for lv in levels if (sid, lv) in by]
        lines.append(f"| {sid} | " + " | ".join(cells) + " |")
    avg = [_mean([_rate(t) for t in tallies if t.unit.policy == lv]) for lv in levels]
    lines.append("| **average** | " + " | ".join(f"{a:.1%}" for a in avg) + " |")
    return "\n".join(lines)


def _id_order(skill_id: str) -> int:
    """Sort key of a skill id: S2 before S10."""
    return int(skill_id.lstrip("S") or 0)


def _write_profile(write: Path, profile: Any) -> None:
    """Write a noise profile (a ``ProfileFile``) as YAML under a header saying what wrote it."""
    target = f"{profile.target:.0%}"
    header = f"# Noise profile: each skill's level fitted to {target} atomic success. Written by\n"
    header += "# `bench_skills.py --fit` from sweeps by `bench_skills.py --levels ... --json`"
    if profile.defaults:
        header += "; its\n# defaults (the levels of unlisted instructions)"
        header += " by `bench_skills.py --fit-defaults`"
    text = yaml.safe_dump(profile.model_dump(), sort_keys=False, allow_unicode=True)
    write.parent.mkdir(parents=True, exist_ok=True)
    write.write_text(header + ".\n" + text, encoding="utf-8")
    print(f"\nwrote {write}")


def _fit(
    paths: list[Path],
    target: float,
    write: Path | None,
    argv: list[str],
    setup_policy: str,
    update: Path | None = None,
) -> int:
    """Fit each skill's noise level to ``target`` from sweep tallies; print them, write a profile.

    A skill with a setup (a ``place`` after its ``pick``) is fitted from the trials whose setup ran
    with ``setup_policy`` only: the same skill after a clean grasp is another measurement. With
    ``update`` (a profile file), only the swept skills are refitted (after a change to their
    controllers, say) and the profile's other skills, its ``defaults`` and its command are kept."""
    from runtime.interaction.embedded import PolicyNameError, ProfileFile, SkillLevel, fit_level, read_profile
    from runtime.interaction.trials import load_cases

    base: ProfileFile | None = None
    if update is not None:
        try:
            base = read_profile(update)
        except PolicyNameError as e:
            print(f"bench_skills: {e}", file=sys.stderr)
            return 2

    cases = {c.id: c for c in load_cases()}
    counts: dict[str, dict[float, list[int]]] = {}  # skill -> level -> [successes, trials]
    sweeps: list[str] = []
    for path in paths:
        try:
            rows = json.loads(path.read_text(encoding="utf-8"))
            for row in rows:
                if row["perturbed"] or not str(row["policy"]).startswith("embedded:"):
                    continue
                case = cases.get(str(row["skill"]))
                if case is not None and case.setup and row.get("setup_policy", "embedded") != setup_policy:
                    continue
                level = float(str(row["policy"]).partition(":")[2])
                c = counts.setdefault(str(row["skill"]), {}).setdefault(level, [0, 0])
                c[0] += int(row["successes"])
                c[1] += int(row["trials"])
                if row.get("command") and row["command"] not in sweeps:
                    sweeps.append(str(row["command"]))
        except (OSError, ValueError, KeyError, TypeError) as e:
            print(f"bench_skills: {path}: not a sweep written by --levels --json ({e})", file=sys.stderr)
            return 2
    measured = {s: {lv: k / n for lv, (k, n) in by.items() if n} for s, by in counts.items()}
    trials = {s: {lv: n for lv, (_, n) in by.items() if n} for s, by in counts.items()}
    unknown = sorted(set(measured) - set(cases))
    if not measured or unknown:
        print(f"bench_skills: no sweep of the catalogue's skills in {paths} {unknown or ''}", file=sys.stderr)
        return 2
    skills = {
        sid: SkillLevel(
            instruction=cases[sid].step.instruction,
            level=round(fit_level(m, target, trials[sid]), 3),
            measured={lv: round(r, 3) for lv, r in sorted(m.items())},
            trials=dict(sorted(trials[sid].items())),
        )
        for sid, m in sorted(measured.items(), key=lambda kv: _id_order(kv[0]))
    }
    refitted = sorted(skills, key=_id_order)
    if base is not None:
        kept = {sid: sk for sid, sk in base.skills.items() if sid not in skills}
        skills = dict(sorted({**kept, **skills}.items(), key=lambda kv: _id_order(kv[0])))
    # An instruction no skill has gets the median skill's level.
    default = float(statistics.median(sk.level for sk in skills.values()))
    lines = ["| id | skill | success at each level (trials) | fitted level |", "|---|---|---|---|"]
    for sid, sk in skills.items():
        if sid not in refitted:
            continue
        cells = ", ".join(f"{lv:g}: {r:.0%} ({sk.trials[lv]})" for lv, r in sk.measured.items())
        lines.append(f"| {sid} | {cases[sid].title} | {cells} | {sk.level:.2f} |")
    lines.append(f"| | **median** (the level of an unlisted instruction) | | {default:.2f} |")
    if base is not None:
        kept_n = len(skills) - len(refitted)
        lines.append(f"\nrefitted {', '.join(refitted)}; the other {kept_n} skills kept from {update}")
    print(f"success per noise level; each skill's level fitted to {target:.0%}\n")
    print("\n".join(lines))
    if write is not None:
        profile = ProfileFile(
            target=target,
            default=round(default, 3),
            trials=min(n for sk in skills.values() for n in sk.trials.values()),
            command="; ".join(
                [
                    *([base.command] if base is not None else []),
                    *sweeps,
                    "benchmarks/bench_skills.py " + " ".join(argv),
                ]
            ),
            skills=skills,
            defaults=base.defaults if base is not None else {},
        )
        _write_profile(write, profile)
    return 0


def _fit_defaults(
    paths: list[Path], target: float, update: Path, write: Path | None, argv: list[str], setup_policy: str
) -> int:
    """Fit the ``defaults`` of the profile file ``update`` from coverage sweeps; print them, write it.

    Only canonical starts count, and of a two-object cell (a place after its pick) only the trials
    whose setup ran with ``setup_policy``, as :func:`_fit` does. The skills the sweeps do not cover keep
    their entry in ``update``; a library skill with neither gets the median level of the listed skills
    whose instruction fits its template, and one with no such skill gets no entry (its instructions
    take the profile's ``default``)."""
    from lilo_dsl.skills import load_library
    from lilo_dsl.worlds import shipped_library
    from runtime.interaction.embedded import PolicyNameError, SkillDefault, fit_level, read_profile
    from runtime.interaction.scripted import template_pattern

    try:
        base = read_profile(update)
    except PolicyNameError as e:
        print(f"bench_skills: {e}", file=sys.stderr)
        return 2
    library = load_library(shipped_library("libero"))
    counts: dict[str, dict[float, list[int]]] = {}  # skill -> level -> [successes, trials]
    cells: dict[str, set[str]] = {}
    sweeps: list[str] = []
    for path in paths:
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
            for row in data["tallies"]:
                if row["start"] != "canonical" or row.get("refused") is not None:
                    continue
                if row["target"] is not None and row.get("setup_policy", "embedded") != setup_policy:
                    continue
                head, _, level = str(row["policy"]).partition(":")
                if head != "embedded" or not level:
                    raise ValueError(f"policy {row['policy']} is not embedded:LEVEL")
                c = counts.setdefault(str(row["skill"]), {}).setdefault(float(level), [0, 0])
                c[0] += int(row["successes"])
                c[1] += int(row["trials"])
                relation = f" ({row['relation']})" if row["relation"] else ""
                where = f" → {row['target']}{relation}" if row["target"] else ""  # as Cell.label
                cells.setdefault(str(row["skill"]), set()).add(f"{row['skill']} {row['category']}{where}")
            if data.get("command") and data["command"] not in sweeps:
                sweeps.append(str(data["command"]))
        except (OSError, ValueError, KeyError, TypeError) as e:
            print(
                f"bench_skills: {path}: not a sweep written by bench_coverage.py --json ({e})",
                file=sys.stderr,
            )
            return 2
    unknown = sorted(set(counts) - set(library.skills))
    if not counts or unknown:
        print(
            f"bench_skills: no coverage sweep of the library's skills in {paths} {unknown or ''}",
            file=sys.stderr,
        )
        return 2
    defaults = dict(base.defaults)
    for skill, by in counts.items():
        measured = {lv: k / n for lv, (k, n) in sorted(by.items()) if n}
        trials = {lv: n for lv, (_, n) in sorted(by.items()) if n}
        defaults[skill] = SkillDefault(
            template=library.skills[skill].instruction,
            level=round(fit_level(measured, target, trials), 3),
            cells=sorted(cells[skill]),
            measured={lv: round(r, 3) for lv, r in measured.items()},
            trials=trials,
        )
    for skill, spec in library.skills.items():
        pattern = template_pattern(spec.instruction)
        listed = {sid: sk for sid, sk in base.skills.items() if pattern.fullmatch(sk.instruction)}
        if skill not in defaults and listed:
            level = float(statistics.median(sk.level for sk in listed.values()))
            defaults[skill] = SkillDefault(
                template=spec.instruction, level=round(level, 3), from_skills=sorted(listed, key=_id_order)
            )
    order = {skill: k for k, skill in enumerate(library.skills)}  # the library's order, others after
    defaults = dict(sorted(defaults.items(), key=lambda kv: order.get(kv[0], len(order))))
    lines = ["| skill | template | pooled success at each level (trials) | level |", "|---|---|---|---|"]
    for skill, d in defaults.items():
        if d.cells:
            how = ", ".join(f"{lv:g}: {r:.0%} ({d.trials[lv]})" for lv, r in d.measured.items())
            how += f" over {len(d.cells)} cells" + ("" if skill in counts else f", kept from {update}")
        else:
            how = f"median of {', '.join(d.from_skills)}"
        lines.append(f"| {skill} | {d.template} | {how} | {d.level:.2f} |")
    print(f"the level of each skill's unlisted instructions, fitted to {target:.0%}\n")
    print("\n".join(lines))
    if write is not None:
        command = "; ".join([base.command, *sweeps, "benchmarks/bench_skills.py " + " ".join(argv)])
        profile = base.model_copy(update={"defaults": defaults, "command": command})
        _write_profile(write, profile)
    return 0


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; exit 0 when every skill meets its targets (or in calibration mode), else 1."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=20, help="trials per skill and start kind (default 20)")
    parser.add_argument("--skills", default="", help="comma-separated skill ids (default: all)")
    parser.add_argument("--policy", default="embedded", help="embedded policy name (default: embedded)")
    parser.add_argument("--levels", default="", help="comma-separated noise levels to sweep (calibration)")
    parser.add_argument("--jobs", type=int, default=2, help="worker processes (default 2)")
    parser.add_argument("--seed", type=int, default=0, help="first trial seed (default 0)")
    parser.add_argument("--render", action="store_true", help="render the masked wrist image every step")
    parser.add_argument("--json", type=Path, help="write the raw tallies here")
    parser.add_argument(
        "--around", default="", help="sweep each skill around its level in this embedded profile name"
    )
    parser.add_argument("--factors", default="0.7,1,1.4", help="with --around: level factors (0.7,1,1.4)")
    parser.add_argument(
        "--setup-policy",
        default="embedded",
        help="embedded policy of a place's setup pick (default: clean); with --fit, the setups to fit from",
    )
    parser.add_argument("--setup-tries", type=int, default=1, help="layouts to try for a failing setup")
    parser.add_argument("--fit", type=Path, nargs="+", help="sweep tallies (--levels --json) to fit from")
    parser.add_argument(
        "--fit-defaults",
        type=Path,
        nargs="+",
        help="coverage sweeps (bench_coverage.py --unlisted --json) to fit --update's defaults from",
    )
    parser.add_argument("--target", type=float, default=0.8, help="atomic success to fit to (default 0.8)")
    parser.add_argument("--write", type=Path, help="with --fit: write the noise profile YAML here")
    parser.add_argument(
        "--update",
        type=Path,
        help="with --fit: refit only the swept skills, keeping the rest of this profile file",
    )
    args = parser.parse_args(argv)
    if args.fit_defaults:
        if not 0.0 < args.target < 1.0:
            parser.error("--target must lie between 0 and 1")
        if args.update is None:
            parser.error("--fit-defaults needs --update PROFILE (the profile whose defaults it fits)")
        return _fit_defaults(
            args.fit_defaults,
            args.target,
            args.update,
            args.write,
            sys.argv[1:] if argv is None else argv,
            args.setup_policy,
        )
    if args.around and not args.around.startswith("embedded"):
        args.around = f"embedded:{args.around}"
    if args.fit:
        if not 0.0 < args.target < 1.0:
            parser.error("--target must lie between 0 and 1")
        return _fit(
            args.fit,
            args.target,
            args.write,
            sys.argv[1:] if argv is None else argv,
            args.setup_policy,
            args.update,
        )

    from runtime.interaction.embedded import PolicyNameError, noise_profile
    from runtime.interaction.trials import load_cases

    titles = {c.id: c.title for c in load_cases()}
    wanted = [s for s in args.skills.split(",") if s] or list(titles)
    unknown = [s for s in wanted if s not in titles]
    if unknown:
        print(
            f"bench_skills: unknown skill ids {', '.join(unknown)} (known: {', '.join(titles)})",
            file=sys.stderr,
        )
        return 2
    titles = {s: titles[s] for s in wanted}
    levels = [f"embedded:{lv}" for lv in args.levels.split(",") if lv]
    try:
        for name in [args.policy, args.setup_policy, *levels, *([args.around] if args.around else [])]:
            noise_profile(name)
    except PolicyNameError as e:
        print(f"bench_skills: {e}", file=sys.stderr)
        return 2
    setup = (args.setup_policy, args.setup_tries)
    factors = [float(f) for f in args.factors.split(",") if f] if args.around else []
    if args.around:
        # A finer sweep around a profile: each skill at its own level times each factor.
        profile = noise_profile(args.around)
        level = {c.id: profile.level(c.step.instruction) for c in load_cases()}
        units = [
            Unit(s, False, f"embedded:{level[s] * f:.4g}", args.trials, args.seed, args.render, *setup)
            for s in wanted
            for f in factors
        ]
    elif levels:
        units = [
            Unit(s, False, lv, args.trials, args.seed, args.render, *setup) for lv in levels for s in wanted
        ]
    else:
        units = [
            Unit(s, p, args.policy, args.trials, args.seed, args.render, *setup)
            for s in wanted
            for p in (False, True)
        ]
    start = time.perf_counter()
    tallies = _run_all(units, args.jobs)
    elapsed = time.perf_counter() - start
    if args.around:
        lines = ["| id | " + " | ".join(f"×{f:g}" for f in factors) + " |", "|---|" + "---|" * len(factors)]
        for sid in titles:
            row = [t for t in tallies if t.unit.skill == sid]
            cells = [f"{t.successes}/{t.unit.trials} at {t.unit.policy.partition(':')[2]}" for t in row]
            lines.append(f"| {sid} | " + " | ".join(cells) + " |")
        print("\n".join(lines))
        ok = True
    elif levels:
        print(_level_table(tallies, titles, levels))
        ok = True
    else:
        table, ok = _skill_table(tallies, titles)
        print(f"policy `{args.policy}`, {args.trials} trials per skill and start kind\n")
        print(table)
        targets = f">= {CANONICAL_TARGET:.0%} canonical, >= {PERTURBED_TARGET:.0%} perturbed"
        print(f"\ntargets ({targets}): {'met' if ok else 'NOT met'}")
    print(f"{len(units) * args.trials} trials in {elapsed:.0f} s with {args.jobs} jobs")
    if args.json:
        command = "benchmarks/bench_skills.py " + " ".join(sys.argv[1:] if argv is None else argv)
        args.json.parent.mkdir(parents=True, exist_ok=True)
        raw = [
            {
                "skill": t.unit.skill,
                "perturbed": t.unit.perturbed,
                "policy": t.unit.policy,
                "trials": t.unit.trials,
                "successes": t.successes,
                "failures": dict(t.failures),
                "mean_steps": _mean(t.steps),
                "mean_wall_s": _mean(t.wall_s),
                "setup_policy": t.unit.setup_policy,
                "command": command,
            }
            for t in tallies
        ]
        args.json.write_text(json.dumps(raw, indent=2) + "\n", encoding="utf-8")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
