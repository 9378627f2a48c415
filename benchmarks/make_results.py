"""Gather `lilo bench` runs into docs/results.md: one Table 1 with a row per configuration, the
paper's rows beside them, and the command and wall time of each run.

Run: ``.venv/bin/python benchmarks/make_results.py runs/results`` after the runs of
``docs/results.md``'s commands (each run's directory holds the ``results.jsonl`` that
``lilo bench`` wrote).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from runtime.bench.results import ResultsFile  # noqa: E402
from runtime.bench.table import (  # noqa: E402
    aggregate,
    atomic_success,
    bar_chart,
    benchmark_tasks,
    exhausted_steps,
    markdown,
)

RUNS = [
    ("embedded", "LiLo, embedded policy (clean)", "--policy embedded"),
    ("embedded_noisy-80", "LiLo, embedded:noisy-80 (80% per skill)", "--policy embedded:noisy-80"),
    (
        "embedded_noisy-80_no-recovery",
        "embedded:noisy-80, w/o recovery",
        "--policy embedded:noisy-80 --ablation no-recovery",
    ),
    ("embedded_no-recovery", "embedded (clean), w/o recovery", "--policy embedded --ablation no-recovery"),
]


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
    rows = {}
    lines = []
    runs: dict[str, list[dict[str, object]]] = {}
    for name, title, flags in RUNS:
        records = list(ResultsFile(args.runs / name / "results.jsonl").records())
        if not records:
            continue
        runs[title] = records
        rows[title] = aggregate(records, tasks)
        wall = f"{times[name] / 60:.1f} min" if name in times else "still running"
        episode_s = sum(float(r.get("episode_s", 0.0)) for r in records)
        lines.append(
            f"| {title} | `lilo bench --trials 10 --seed 0 --workers 2 {flags} --out runs/results/{name}` |"
            f" {len(records)} | {wall} | {episode_s / max(len(records), 1):.1f} s |"
        )
    text = [
        "# Results: the paper's Table 1, reproduced in the embedded simulation",
        "",
        "All 21 tasks (T1–T21 of `tasks/benchmark.yaml`) × 10 trials per configuration, seeded layouts",
        "(`--seed 0`), SR / AP in percent, on the 2-core development machine. Our rows are bold; the",
        "paper's rows (its VLA policies on LIBERO) follow. Produced by `lilo bench` (one run per row)",
        "and gathered by `benchmarks/make_results.py runs/results`.",
        "",
        markdown(rows),
        "| row | command | episodes | wall time | mean episode |",
        "|---|---|---|---|---|",
        *lines,
        "",
        "`embedded:noisy-80` is the embedded scripted policy with action noise and grasp/release",
        "offsets, each skill at its own noise level, fitted by `benchmarks/bench_skills.py --fit` to 80%",
        "success (the paper's average skill success for its VLA; see *The calibrated noise* below).",
        "`--ablation no-recovery`",
        "sets every step's `retries` to 0, so the first failure ends the episode. Per-episode records",
        "(decisions, each execution's outcome, time split) are in each run's `results.jsonl`; `lilo bench`",
        "resumes a run that was stopped. Every episode runs in a world, reacher and policy built for it and",
        "seeded with its own seed, so any one of them replays alone: `lilo run FILE --seed SEED --policy",
        "POLICY` with the `file`, `seed` and `policy` of its record (exactly, unless a motion plan runs out",
        "of its wall-clock budget on a loaded machine).",
        "",
        *_calibration_section(args.calibration),
        *_targets_section(rows, times),
        *_atomic_section(runs),
        *_retry_section(runs),
        *_failure_section(runs),
        *_goal_section(runs),
    ]
    args.out.write_text("\n".join(text), encoding="utf-8")
    bar_chart(rows, args.out.with_suffix(".png"))
    print(json.dumps({"rows": list(rows), "out": str(args.out)}))
    return 0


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


def _shown(path: Path) -> str:
    """``path`` relative to the project root where it lies inside it."""
    try:
        return str(path.resolve().relative_to(ROOT))
    except ValueError:
        return str(path)


def _targets_section(rows: dict[str, list[tuple[float, float] | None]], times: dict[str, int]) -> list[str]:
    """The issue's targets against the overall column of our rows."""
    titles = {name: title for name, title, _ in RUNS}

    def overall(name: str) -> tuple[float, float] | None:
        cells = rows.get(titles[name])
        return cells[-1] if cells else None

    lines = ["## Against the targets", ""]
    clean, noisy, collapse = (
        overall("embedded"),
        overall("embedded_noisy-80"),
        overall("embedded_noisy-80_no-recovery"),
    )
    if clean:
        verdict = "met" if clean[0] >= 90 else "missed"
        lines.append(f"* Clean embedded policy: overall SR {clean[0]:.1f}% (target at least 90%: {verdict}).")
    if noisy:
        said = [
            f"{name} {'beaten' if ours > paper else 'not beaten'}"
            for name, ours, paper in (("SR", noisy[0], 69), ("AP", noisy[1], 86))
        ]
        lines.append(
            f"* Calibrated noise (`embedded:noisy-80`): SR {noisy[0]:.1f}% / AP {noisy[1]:.1f}% against the"
            f" paper's 69% / 86% (to beat both: {', '.join(said)})."
        )
    if collapse and noisy:
        lines.append(
            f"* Without recovery at the same noise: SR {collapse[0]:.0f}% / AP {collapse[1]:.0f}% (the paper:"
            f" 8% / 33%), {noisy[0] - collapse[0]:.0f} points of SR that recovery wins back."
        )
    slowest = max((t for name, t in times.items() if name in titles), default=0)
    if slowest:
        verdict = "met" if slowest <= 45 * 60 else "missed"
        lines.append(f"* Slowest 210-episode run: {slowest / 60:.1f} min (target within 45 min: {verdict}).")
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
    """How many successful episodes (SR 1: every step succeeded in order) end with the goal holding."""
    lines = [
        "## The goal at the end",
        "",
        "SR counts an episode whose every step succeeded in order (LANGUAGE.md §5). The paper's SR also",
        "asks that the goal hold at the end, and a later step can undo an earlier one (knock a placed",
        "object out of the basket or off its plate). Per run, the successful episodes whose goal holds",
        "at the end:",
        "",
        "| run | SR-1 episodes with the goal holding | SR counting the goal too |",
        "|---|---|---|",
    ]
    for title, records in runs.items():
        ok = [r for r in records if r.get("sr") == 1]
        held = sum(1 for r in ok if r.get("goal") is not False)
        rate = 100.0 * held / len(records) if records else 0.0
        lines.append(f"| {title} | {held}/{len(ok)} | {rate:.0f}% |")
    return [*lines, ""]


if __name__ == "__main__":
    raise SystemExit(main())
