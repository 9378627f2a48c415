"""Gather `lilo bench` runs into docs/results.md: one Table 1 with a row per configuration and seed set
(development and held-out), the paper's rows beside them, and the command and wall time of each run.

Only the block between the :data:`BEGIN` and :data:`END` markers is rewritten; the sections other
benchmarks add to results.md (after :data:`OTHERS`) are kept.

Run: ``.venv/bin/python benchmarks/make_results.py runs/results`` after the runs of
``docs/results.md``'s commands (each run's directory holds the ``results.jsonl`` that
``lilo bench`` wrote).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from runtime.bench.results import ResultsFile  # noqa: E402
from runtime.bench.table import (  # noqa: E402
    BenchTask,
    aggregate,
    atomic_success,
    bar_chart,
    benchmark_tasks,
    exhausted_steps,
    markdown,
)

if TYPE_CHECKING:
    from runtime.interaction.embedded import ProfileFile

HELDOUT_SEED = 1887519870
"""The held-out base seed: drawn once (``secrets.randbelow(2**31)``) on 2026-12-17 before the final runs,
never used while developing and never looked at per episode. Base seed 0 is the development seed: the
embedded policy's behaviours were added while watching its episodes."""
SEEDS = (("dev", 0, "development seed 0"), ("heldout", HELDOUT_SEED, f"held-out seed {HELDOUT_SEED}"))

RUNS = [
    ("embedded", "clean", "--policy embedded"),
    ("embedded_noisy-80", "noisy-80", "--policy embedded:noisy-80"),
    (
        "embedded_noisy-80_no-recovery",
        "noisy-80, w/o recovery",
        "--policy embedded:noisy-80 --ablation no-recovery",
    ),
    ("embedded_no-recovery", "clean, w/o recovery", "--policy embedded --ablation no-recovery"),
]
"""(run name, row title, ``lilo bench`` flags); a run of the held-out seed is ``heldout_<name>``."""

BEGIN = "<!-- make_results.py: generated block; edit benchmarks/make_results.py, not the text below -->"
END = "<!-- make_results.py: end of the generated block -->"
OTHERS = "<!-- sections below are written by other benchmarks -->"


def run_dir(name: str, which: str) -> str:
    """The directory (under the runs directory) of run ``name`` on seed set ``which``."""
    return name if which == "dev" else f"heldout_{name}"


def merge_into(existing: str | None, generated: str) -> str:
    """``existing`` results.md with its generated block replaced by ``generated``; everything else kept.

    The block lies between :data:`BEGIN` and :data:`END`. A file without them (written before they
    existed) keeps what follows :data:`OTHERS`; without that either, it was generated whole.
    """
    block = f"{BEGIN}\n{generated.rstrip()}\n{END}\n"
    if existing and BEGIN in existing and END in existing:
        head, rest = existing.split(BEGIN, 1)
        tail = rest.split(END, 1)[1]
        return head + block + ("\n" + tail.lstrip("\n") if tail.strip() else "")
    if existing and OTHERS in existing:
        return block + "\n" + OTHERS + existing.split(OTHERS, 1)[1]
    kept = [part for part in _sections(existing or "") if part.splitlines()[0][3:] not in OLD_SECTIONS]
    return block + "\n" + OTHERS + "\n" + ("\n" + "\n".join(kept) if kept else "")


OLD_SECTIONS = frozenset(
    {
        "The calibrated noise",
        "Against the targets",
        "Skill success inside the tasks",
        "Before and after the first failure",
        "Where the failed episodes ended",
        "The goal at the end",
    }
)
"""The ``##`` sections this script wrote before it marked its block: a file without markers keeps every
other section (one another benchmark appended)."""


def _sections(text: str) -> list[str]:
    """The ``## `` sections of a Markdown text, each from its heading to the next one (the part before
    the first heading left out)."""
    parts: list[list[str]] = []
    for line in text.splitlines(keepends=True):
        if line.startswith("## "):
            parts.append([])
        if parts:
            parts[-1].append(line)
    return ["".join(p) for p in parts]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", type=Path, help="the directory holding one directory per run")
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "results.md")
    ap.add_argument(
        "--calibration",
        type=Path,
        help="the --json of `bench_skills.py --policy embedded:noisy-80` on held-out seeds, to report",
    )
    args = ap.parse_args()
    tasks = benchmark_tasks()
    times = {}
    times_file = args.runs / "times.txt"
    if times_file.exists():
        for line in times_file.read_text().splitlines():
            parts = line.split()
            if len(parts) == 3:
                times[parts[0]] = int(parts[1])
    rows: dict[str, list[tuple[float, float] | None]] = {}
    lines = []
    runs: dict[str, list[dict[str, object]]] = {}
    by_config: dict[tuple[str, str], list[dict[str, object]]] = {}
    trial_counts: set[int] = set()
    for name, title, flags in RUNS:
        for which, seed, label in SEEDS:
            directory = run_dir(name, which)
            records = list(ResultsFile(args.runs / directory / "results.jsonl").records())
            if not records:
                continue
            trials = 1 + max(int(str(r["trial"])) for r in records)
            trial_counts.add(trials)
            row = f"{title} · {label}"
            runs[row] = records
            by_config[(name, which)] = records
            rows[row] = aggregate(records, tasks)
            wall = f"{times[directory] / 60:.1f} min" if directory in times else "not timed"
            episode_s = sum(float(r.get("episode_s", 0.0)) for r in records)
            lines.append(
                f"| {row} | `lilo bench --trials {trials} --seed {seed} --workers 2 {flags} --out"
                f" {args.runs}/{directory}` | {len(records)} of {len(tasks) * trials} | {wall} |"
                f" {episode_s / max(len(records), 1):.1f} s |"
            )
    text = [
        "# Results: the paper's Table 1 in the embedded simulation",
        "",
        f"All 21 tasks (T1–T21 of `tasks/benchmark.yaml`) × {_trials_text(trial_counts)} per configuration,",
        "on two sets of",
        "seeded layouts: the **development seed** (`--seed 0`) and the **held-out seed**",
        f"(`--seed {HELDOUT_SEED}`).",
        "The development seed's episodes were watched while the embedded policy's behaviours were added",
        "(commit messages cite their counts), so its rows flatter the policy; the held-out seed was drawn",
        "once, after that work, and its episodes were never looked at one by one. The held-out rows are",
        "the ones to quote.",
        "",
        "Cells are **task success / AP** in percent. Task success is LANGUAGE.md §5's: SR = 1 (every step",
        "succeeded in order) and the goal not false at the end, evaluated after the hand has let go and",
        "the world has come to rest; it is the paper's SR. The policy is the embedded one: a scripted",
        "expert with privileged simulator state, not a learned policy (README; `runtime/interaction/",
        "scripted.py` lists what it reads). Produced by `lilo bench` (one run per row) and gathered by",
        "`benchmarks/make_results.py runs/results` (`bash benchmarks/table1.sh` runs them all).",
        "",
        markdown(rows),
        *_side_by_side(by_config, tasks),
        "| row | command | episodes | wall time | mean episode |",
        "|---|---|---|---|---|",
        *lines,
        "",
        "Missing rows were not run in time for this report. `embedded:noisy-80` is the embedded scripted",
        "policy with action noise and grasp/release offsets, each skill at its own noise level, fitted by",
        "`benchmarks/bench_skills.py --fit` to 80% success (the paper's average skill success for its",
        "VLA; see *The calibrated noise* below). `--ablation no-recovery` sets every step's `retries` to",
        "0, so the first failure ends the episode. Per-episode records (decisions, each execution's",
        "outcome, time split) are in each run's `results.jsonl`; `lilo bench` resumes a run that was",
        "stopped. Every episode runs in a world, reacher and policy built for it and seeded with its own",
        "seed, and no clock decides anything in it (motion planning stops on iteration counts), so any",
        "one of them replays alone and exactly: `lilo run FILE --seed SEED --policy POLICY` with the",
        "`file`, `seed` and `policy` of its record.",
        "",
        *_comparison_section(),
        *_calibration_section(args.calibration),
        *_targets_section(by_config, tasks, times),
        *_atomic_section(runs),
        *_retry_section(runs),
        *_failure_section(runs),
        *_goal_section(runs),
    ]
    existing = args.out.read_text(encoding="utf-8") if args.out.exists() else None
    args.out.write_text(merge_into(existing, "\n".join(text)), encoding="utf-8")
    bar_chart(rows, args.out.with_suffix(".png"))
    print(json.dumps({"rows": list(rows), "out": str(args.out)}))
    return 0


def _trials_text(counts: set[int]) -> str:
    """How many trials per task the rows ran, in words."""
    if not counts:
        return "10 trials"
    if len(counts) == 1:
        n = next(iter(counts))
        return f"{n} trial{'s' if n != 1 else ''}" + ("" if n == 10 else " (the paper runs 10)")
    return f"{min(counts)} to {max(counts)} trials (the paper runs 10)"


def _overall(
    records: list[dict[str, object]] | None, tasks: dict[str, BenchTask]
) -> tuple[float, float] | None:
    """The overall (task success, AP) cell of a run, or None."""
    return aggregate(records, tasks)[-1] if records else None


def _cell(c: tuple[float, float] | None) -> str:
    return f"{c[0]:.1f} / {c[1]:.1f}" if c else "not run"


def _side_by_side(
    by_config: dict[tuple[str, str], list[dict[str, object]]], tasks: dict[str, BenchTask]
) -> list[str]:
    """Overall task success / AP per configuration, development seed beside held-out seed."""
    lines = [
        "Overall, development seed beside held-out seed (task success / AP, and the steps-only SR of",
        "LANGUAGE.md §5 that earlier versions of this page reported):",
        "",
        "| configuration | development (seed 0) | held-out | steps-only SR, dev / held-out |",
        "|---|---|---|---|",
    ]
    for name, title, _flags in RUNS:
        dev, held = by_config.get((name, "dev")), by_config.get((name, "heldout"))
        if dev is None and held is None:
            continue
        sr = [
            f"{100.0 * sum(r.get('sr') == 1 for r in rs) / len(rs):.1f}" if rs else "–" for rs in (dev, held)
        ]
        lines.append(
            f"| {title} | {_cell(_overall(dev, tasks))} | {_cell(_overall(held, tasks))} | {' / '.join(sr)} |"
        )
    lines.append("| LiLo-VLA (paper) | 69 / 86 | | |")
    lines.append("| w/o recovery (paper) | 8 / 33 | | |")
    return [*lines, ""]


def _comparison_section() -> list[str]:
    """Which comparisons with the paper are like-for-like and which are not."""
    return [
        "## What compares with the paper and what does not",
        "",
        "Like for like:",
        "",
        "* the 21 tasks, their skill sequences and orders (BENCHMARK.md); the paper runs 10 trials per",
        "  task, the rows above as many as their commands say (fewer trials: wider error bars);",
        "* the metrics: task success is the paper's SR (every skill in order and the goal at the end),",
        "  AP is the paper's AP;",
        "* the method's structure: oracle perception in simulation (as the paper), reach to the approach",
        "  pose, hand-over to a skill policy, geometric checks, the paper's recovery rules, and the",
        "  no-recovery ablation as the same change of those rules.",
        "",
        "Not like for like:",
        "",
        "* **the policy**: ours is a scripted expert that reads privileged simulator state and no pixels;",
        "  the paper's is a VLA (OpenVLA-OFT) fine-tuned on demonstrations, reading the masked wrist",
        "  image. The clean row measures the language, reaching and recovery around a near-perfect skill",
        "  policy. The noisy-80 row injects noise calibrated so each skill succeeds about as often as the",
        "  paper's VLA does on average (80%): its failures are of another kind (offsets and jitter, not a",
        "  learned policy's), so its numbers compare only in that one respect;",
        "* **the world**: our own pybullet scenes built from primitives (sizes after LIBERO's objects),",
        "  not LIBERO's MuJoCo assets; layouts, distractors and contact physics differ, and so do the",
        "  success checks in detail (LIBERO's thresholds, with the contact and rest tests of",
        "  `docs/scenes/README.md`);",
        "* **the rows without a counterpart**: the paper's w/o-masking and w/o-reaching ablations and its",
        "  Pi0.5 and OpenVLA-OFT end-to-end baselines. `--ablation no-masking` is refused for the",
        "  embedded policy (it reads no pixels, so masking cannot change it);",
        "* **the development seed**: tuned on; only the held-out rows are free of that.",
        "",
    ]


def _calibration_section(path: Path | None) -> list[str]:
    """The noise profile and how its skills fared on seeds the fit never saw."""
    from runtime.interaction.embedded import PROFILE_DIR, read_profile

    profile = read_profile(PROFILE_DIR / "noisy-80.yaml")
    levels = sorted(s.level for s in profile.skills.values())
    lines = [
        "## The calibrated noise",
        "",
        f"`runtime/interaction/noise_profiles/noisy-80.yaml` gives each of the {len(levels)} skills its",
        f"own noise level, from {levels[0]:.2f} to {levels[-1]:.2f} (1 is 2 mm and 0.01 rad of action noise",
        "a step and a 1 cm grasp or release offset): a narrow can tolerates far less than a wide basket.",
        f"Each level is fitted to {profile.target:.0%} success from canonical starts, a place after a pick",
        "made with the profile's own noise (so its grasp is as imperfect as inside a task); the sweeps and",
        "the fit are the profile's `command`.",
        *_defaults_paragraph(profile),
    ]
    if path is not None and path.exists():
        rows = json.loads(path.read_text(encoding="utf-8"))
        rate = {
            kind: sum(r["successes"] for r in rows if r["perturbed"] == kind)
            / max(sum(r["trials"] for r in rows if r["perturbed"] == kind), 1)
            for kind in (False, True)
        }
        command = (
            rows[0].get("command", "benchmarks/bench_skills.py --policy embedded:noisy-80") if rows else ""
        )
        # The run may have written its tallies anywhere; the report names where they are read from.
        words = command.split()
        if "--json" in words[:-1]:
            words[words.index("--json") + 1] = _shown(path)
        command = " ".join(words)
        lines += [
            "",
            f"On held-out seeds (`{command}`) the skills average **{rate[False]:.1%}** from canonical",
            f"starts and **{rate[True]:.1%}** from perturbed ones (2 cm, 5°); the paper's VLA: 80.0% and",
            "73.3%.",
        ]
    return [*lines, ""]


def _defaults_paragraph(profile: ProfileFile) -> list[str]:
    """What an instruction the profile does not list gets: its skill's ``defaults`` entry, else
    ``default``."""
    import textwrap

    if not profile.defaults:
        return ["", f"An instruction the profile does not list gets `default`, level {profile.default:.2f}."]
    fitted = [(skill, d) for skill, d in profile.defaults.items() if d.cells]
    copied = [(skill, d) for skill, d in profile.defaults.items() if not d.cells]
    most = max((n for _, d in fitted for n in d.trials.values()), default=0)
    cells = ", ".join(
        f"{skill} {d.level:.2f} ({len(d.cells)} cell{'s' if len(d.cells) > 1 else ''})" for skill, d in fitted
    )
    text = (
        "An instruction the profile does not list (another object or target than Table 1's: `pick up the"
        " ketchup`, `put the ketchup in the basket`: nearly half the calls of generated programs) gets the"
        " level of its skill, the `defaults` entry whose instruction template it fits: the level at which a"
        " fixed-seed sample of that skill's unlisted coverage cells (`bench_coverage.py --unlisted noisy-80"
        " --per-skill K --starts canonical`, a place after a pick with the profile's noise) succeeds"
        f" {profile.target:.0%} of the time, pooled: {cells}. At most {most} trials per swept level and"
        " skill, so each level is coarse (a rate near 80% from that many trials has a standard error of"
        f" about {40 / max(most, 1) ** 0.5:.0f} points)."
    )
    if copied:
        median = ", ".join(f"{skill} {d.level:.2f} ({', '.join(d.from_skills)})" for skill, d in copied)
        text += (
            " A skill that was not swept takes the median level of the listed skills whose instruction"
            f" fits its template: {median}."
        )
    text += f" An instruction that fits no template gets `default`, {profile.default:.2f}."
    return ["", *textwrap.wrap(text, 100, break_on_hyphens=False)]


def _shown(path: Path) -> str:
    """``path`` relative to the project root where it lies inside it."""
    try:
        return str(path.resolve().relative_to(ROOT))
    except ValueError:
        return str(path)


def _targets_section(
    by_config: dict[tuple[str, str], list[dict[str, object]]],
    tasks: dict[str, BenchTask],
    times: dict[str, int],
) -> list[str]:
    """The targets (issue 15's: clean >= 99.5%, noisy-80 >= 76% task success) against the overall
    column, held-out seed first."""
    lines = ["## Against the targets", ""]
    for which, _seed, label in reversed(SEEDS):
        clean = _overall(by_config.get(("embedded", which)), tasks)
        noisy = _overall(by_config.get(("embedded_noisy-80", which)), tasks)
        collapse = _overall(by_config.get(("embedded_noisy-80_no-recovery", which)), tasks)
        if clean:
            verdict = "met" if clean[0] >= 99.5 else "missed"
            lines.append(f"* {label}, clean: task success {clean[0]:.1f}% (target >= 99.5%: {verdict}).")
        if noisy:
            said = [
                f"{name} {'beaten' if ours > paper else 'not beaten'}"
                for name, ours, paper in (("task success", noisy[0], 69), ("AP", noisy[1], 86))
            ]
            verdict = "met" if noisy[0] >= 76 else "missed"
            lines.append(
                f"* {label}, noisy-80: task success {noisy[0]:.1f}% / AP {noisy[1]:.1f}% (target >= 76%:"
                f" {verdict}) against the paper's 69% / 86% ({', '.join(said)}; not like for like, see"
                " above)."
            )
        if collapse and noisy:
            lines.append(
                f"* {label}, noisy-80 without recovery: {collapse[0]:.0f}% / {collapse[1]:.0f}% (the paper:"
                f" 8% / 33%), {noisy[0] - collapse[0]:.0f} points of task success that recovery wins back."
            )
    slowest = max(times.values(), default=0)
    if slowest:
        lines.append(
            f"* Slowest run: {slowest / 60:.1f} min on the 2-core development machine, other work running"
            " beside it at times (the 45-minute target is for a 210-episode run)."
        )
    return [*lines, ""] if len(lines) > 2 else []


def _atomic_section(runs: dict[str, list[dict[str, object]]]) -> list[str]:
    """Each skill's success inside the tasks, per run that recorded its executions."""
    tallies = {title: atomic_success(records) for title, records in runs.items()}
    tallies = {title: t for title, t in tallies.items() if t}
    if not tallies:
        return []
    skills = sorted({i for t in tallies.values() for i in t})
    lines = [
        "## Skill success inside the tasks",
        "",
        "Per skill (by its instruction), the executions in the episodes that reached the policy and how",
        "many succeeded; failures before the hand-over (perception, reaching) are counted apart. The mean",
        "is over skills, as the paper's average skill success is.",
        "",
        "| skill | " + " | ".join(tallies) + " |",
        "|---|" + "---|" * len(tallies),
    ]
    for skill in skills:
        cells = []
        for t in tallies.values():
            a = t.get(skill)
            cells.append(f"{a.successes}/{a.executions} ({a.rate:.0%})" if a and a.executions else "–")
        lines.append(f"| {skill} | " + " | ".join(cells) + " |")
    means = [sum(a.rate for a in t.values() if a.executions) / max(len(t), 1) for t in tallies.values()]
    reach = [sum(a.reach_failures for a in t.values()) for t in tallies.values()]
    lines.append("| **mean over skills** | " + " | ".join(f"**{m:.0%}**" for m in means) + " |")
    lines.append("| reach or perception failures | " + " | ".join(str(r) for r in reach) + " |")
    return [*lines, ""]


def _retry_section(runs: dict[str, list[dict[str, object]]]) -> list[str]:
    """How often executions succeeded before an episode's first failure, and after it."""
    lines = [
        "## Before and after the first failure",
        "",
        "A failed attempt is not always benign: it can leave the object knocked over, pushed against a",
        "wall or wedged in a container, and the retry starts from there. Per run, the executions that",
        "succeeded before each episode's first failure, and after it (retries, picks again after a",
        "backtrack, and the steps that follow them):",
        "",
        "| run | before the first failure | after it |",
        "|---|---|---|",
    ]
    rows = 0
    for title, records in runs.items():
        first, later = [0, 0], [0, 0]
        for r in records:
            failed = False
            for _instruction, outcome, _phase in r.get("attempts") or ():  # type: ignore[attr-defined]
                tally = later if failed else first
                tally[0] += outcome == "success"
                tally[1] += 1
                failed = failed or outcome != "success"
        if first[1]:
            rows += 1
            rest = f"{later[0]}/{later[1]} ({later[0] / later[1]:.0%})" if later[1] else "–"
            lines.append(f"| {title} | {first[0]}/{first[1]} ({first[0] / first[1]:.0%}) | {rest} |")
    return [*lines, ""] if rows else []


def _failure_section(runs: dict[str, list[dict[str, object]]]) -> list[str]:
    """Which step ended the failed episodes of each run."""
    lines = ["## Where the failed episodes ended", ""]
    any_run = False
    for title, records in runs.items():
        ends = exhausted_steps(records)
        failed = sum(1 for r in records if r.get("result") != "success")
        if not failed:
            continue
        any_run = True
        reasons: dict[str, int] = {}
        for r in records:
            if r.get("result") != "success":
                reasons[str(r.get("reason"))] = reasons.get(str(r.get("reason")), 0) + 1
        top = ", ".join(f"{skill} ({n})" for skill, n in list(ends.items())[:5]) or "not recorded"
        why = ", ".join(f"{k} {v}" for k, v in sorted(reasons.items()))
        lines.append(f"* **{title}**: {failed} of {len(records)} failed ({why}); last step: {top}.")
    return [*lines, ""] if any_run else []


def _goal_section(runs: dict[str, list[dict[str, object]]]) -> list[str]:
    """How many steps-only successes (SR 1) are task successes (their goal holds at the end)."""
    lines = [
        "## Steps-only SR and task success",
        "",
        "A later step can undo an earlier one (knock a placed object out of the basket or off its plate),",
        "so an episode whose every step succeeded can still miss its goal. Per run, the SR-1 episodes",
        "whose goal holds at the end (the task successes Table 1 counts):",
        "",
        "| run | SR-1 episodes with the goal holding | steps-only SR | task success |",
        "|---|---|---|---|",
    ]
    for title, records in runs.items():
        ok = [r for r in records if r.get("sr") == 1]
        held = sum(1 for r in ok if r.get("goal") is not False)
        n = max(len(records), 1)
        lines.append(f"| {title} | {held}/{len(ok)} | {100.0 * len(ok) / n:.1f}% | {100.0 * held / n:.1f}% |")
    return [*lines, ""]


if __name__ == "__main__":
    raise SystemExit(main())
