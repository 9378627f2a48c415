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
from runtime.bench.table import aggregate, bar_chart, benchmark_tasks, markdown  # noqa: E402

RUNS = [
    ("embedded", "LiLo, embedded policy (clean)", "--policy embedded"),
    ("embedded_noisy-80", "LiLo, embedded:noisy-80 (~80% atomic)", "--policy embedded:noisy-80"),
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
    for name, title, flags in RUNS:
        records = list(ResultsFile(args.runs / name / "results.jsonl").records())
        if not records:
            continue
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
        "offsets at the level calibrated by `benchmarks/bench_skills.py` to about 80% average atomic",
        "success (the paper's figure for its VLA). `--ablation no-recovery` sets every step's `retries`",
        "to 0, so the first failure ends the episode. Per-episode records (decisions, time split) are",
        "in each run's `results.jsonl`; `lilo bench` resumes a run that was stopped.",
        "",
    ]
    args.out.write_text("\n".join(text), encoding="utf-8")
    bar_chart(rows, args.out.with_suffix(".png"))
    print(json.dumps({"rows": list(rows), "out": str(args.out)}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
