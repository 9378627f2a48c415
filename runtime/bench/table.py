"""The paper's Table 1 layout: SR and AP per suite and order, averages and overall, ours beside theirs."""

from __future__ import annotations

import csv
import io
from collections import defaultdict
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from lilo_dsl.resources import resource_dir

COLUMNS = [
    ("long_plus", "original", "S1 original"),
    ("long_plus", "variant", "S1 variant"),
    ("long_plus", "avg", "S1 avg"),
    ("ultra_long", "original", "S2 original"),
    ("ultra_long", "variant_1", "S2 var 1"),
    ("ultra_long", "variant_2", "S2 var 2"),
    ("ultra_long", "avg", "S2 avg"),
    ("all", "overall", "overall"),
]

# LiLo-VLA, Table 1 (SR / AP in percent), from BENCHMARK.md.
PAPER: dict[str, list[tuple[float, float]]] = {
    "Pi0.5": [(83, 93), (0, 0), (42, 46), (0, 1), (0, 0), (0, 0), (0, 0.3), (28, 31)],
    "OpenVLA-OFT": [(7, 11), (0, 0), (3, 5), (0, 0), (0, 0), (0, 0), (0, 0), (2, 4)],
    "w/o reaching": [(0, 0)] * 8,
    "w/o masking": [(67, 80), (77, 87), (72, 83), (0, 16), (0, 32), (0, 10), (0, 20), (48, 64)],
    "w/o recovery": [(2, 25), (23, 59), (13, 42), (0, 16), (0, 16), (0, 21), (0, 18), (8, 33)],
    "LiLo-VLA": [(78, 88), (85, 89), (82, 89), (53, 79), (37, 84), (43, 74), (44, 79), (69, 86)],
}


@dataclass(frozen=True)
class BenchTask:
    """One benchmark task: its id (T19), program file, suite and order column."""

    id: str
    file: Path
    suite: str
    column: str


def benchmark_tasks() -> dict[str, BenchTask]:
    """The 21 tasks of ``tasks/benchmark.yaml`` by id, in order."""
    root = resource_dir("tasks")
    data = yaml.safe_load((root / "benchmark.yaml").read_text(encoding="utf-8"))
    return {
        tid: BenchTask(tid, root / entry["file"], entry["suite"], entry["column"])
        for tid, entry in data["tasks"].items()
    }


def _mean(xs: list[float]) -> float | None:
    return sum(xs) / len(xs) if xs else None


def task_success(record: dict[str, Any]) -> float:
    """1.0 when an episode is a task success (LANGUAGE.md §5: SR = 1 and its goal not false), else 0.0:
    the paper's SR, which counts a task only when its goal holds at the end."""
    return 1.0 if record.get("sr") == 1 and record.get("goal") is not False else 0.0


def aggregate(
    records: Iterable[dict[str, Any]], tasks: dict[str, BenchTask]
) -> list[tuple[float, float] | None]:
    """Task success and AP (percent) per Table 1 column (the paper's SR and AP); the averages are over
    the columns' task means.

    Broken episodes (records with an ``error``: a crash, a broken world or policy server) are left
    out: they say nothing of the policy's success.
    """
    per_task: dict[str, list[tuple[float, float]]] = defaultdict(list)
    for r in records:
        if "error" in r:
            continue
        per_task[str(r["task"])].append((task_success(r), float(r["ap"])))
    task_means = {
        t: (sum(s for s, _ in v) / len(v) * 100, sum(a for _, a in v) / len(v) * 100)
        for t, v in per_task.items()
    }
    cells: list[tuple[float, float] | None] = []
    for suite, column, _ in COLUMNS:
        if column in ("avg", "overall"):
            members = [t for t in task_means if t in tasks and (suite == "all" or tasks[t].suite == suite)]
        else:
            members = [
                t for t in task_means if t in tasks and tasks[t].suite == suite and tasks[t].column == column
            ]
        sr = _mean([task_means[t][0] for t in members])
        ap = _mean([task_means[t][1] for t in members])
        cells.append(None if sr is None or ap is None else (sr, ap))
    return cells


POLICY_PHASES = frozenset({"interact", "verify"})
"""The phases of a failed execution in which the skill policy had run (a perceive or reach failure
never handed over to it)."""


@dataclass(frozen=True)
class AtomicTally:
    """How one skill fared inside the tasks: executions that reached the policy, and their successes."""

    instruction: str
    executions: int
    successes: int
    reach_failures: int

    @property
    def rate(self) -> float:
        """Successes per execution that reached the policy (0 when none did)."""
        return self.successes / self.executions if self.executions else 0.0


def atomic_success(records: Iterable[dict[str, Any]]) -> dict[str, AtomicTally]:
    """Per skill instruction, the outcomes of its executions in the episodes (their ``attempts``).

    An execution counts for the skill when the policy ran: it succeeded, or it failed while
    interacting or in the success check; failures before the hand-over (perception, reaching) are
    counted apart. Episodes written before bench recorded ``attempts`` are skipped.
    """
    counts: dict[str, list[int]] = defaultdict(lambda: [0, 0, 0])
    for r in records:
        for instruction, outcome, phase in r.get("attempts") or ():
            c = counts[str(instruction)]
            if outcome == "success":
                c[0] += 1
                c[1] += 1
            elif phase in POLICY_PHASES:
                c[0] += 1
            else:
                c[2] += 1
    return {k: AtomicTally(k, *v) for k, v in sorted(counts.items())}


def exhausted_steps(records: Iterable[dict[str, Any]]) -> dict[str, int]:
    """Failed episodes by the instruction of their last execution (the step that ended them), most
    first; episodes without ``attempts`` are skipped."""
    ends: dict[str, int] = defaultdict(int)
    for r in records:
        attempts = r.get("attempts") or ()
        if r.get("result") != "success" and attempts:
            ends[str(attempts[-1][0])] += 1
    return dict(sorted(ends.items(), key=lambda kv: (-kv[1], kv[0])))


def _cell(c: tuple[float, float] | None) -> str:
    if c is None:
        return "–"
    return f"{c[0]:.0f} / {c[1]:.0f}" if c[1] >= 1 or c[1] == 0 else f"{c[0]:.0f} / {c[1]:.1f}"


def markdown(rows: dict[str, list[tuple[float, float] | None]]) -> str:
    """Rows (method → cells) as a Markdown table with the paper's rows below ours."""
    header = "| method | " + " | ".join(label for _, _, label in COLUMNS) + " |"
    sep = "|---|" + "---|" * len(COLUMNS)
    lines = [header, sep]
    for name, cells in rows.items():
        lines.append(f"| **{name}** (lilo) | " + " | ".join(_cell(c) for c in cells) + " |")
    for name, paper in PAPER.items():
        lines.append(f"| {name} (paper) | " + " | ".join(_cell(c) for c in paper) + " |")
    return "\n".join(lines) + "\n"


def csv_text(rows: dict[str, list[tuple[float, float] | None]]) -> str:
    """The same table as CSV: one row per method and source, SR and AP columns per Table 1 column."""
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["method", "source"] + [f"{label} {m}" for _, _, label in COLUMNS for m in ("SR", "AP")])
    for source, table in (("lilo", rows), ("paper", PAPER)):
        for name, cells in table.items():
            flat: list[str] = []
            for c in cells:
                flat.extend(["", ""] if c is None else [f"{c[0]:.1f}", f"{c[1]:.1f}"])
            w.writerow([name, source, *flat])
    return buf.getvalue()


def bar_chart(rows: dict[str, list[tuple[float, float] | None]], path: Path) -> None:
    """Grouped bars of SR per Table 1 column, ours and the paper's LiLo-VLA row."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    series: dict[str, list[tuple[float, float] | None]] = {f"{k} (lilo)": v for k, v in rows.items()}
    series["LiLo-VLA (paper)"] = list(PAPER["LiLo-VLA"])
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.2), sharey=True)
    labels = [label for _, _, label in COLUMNS]
    width = 0.8 / max(len(series), 1)
    for ax, metric, idx in ((axes[0], "SR", 0), (axes[1], "AP", 1)):
        for i, (name, cells) in enumerate(series.items()):
            xs = [j + i * width for j in range(len(labels))]
            ys = [c[idx] if c else 0.0 for c in cells]
            ax.bar(xs, ys, width=width, label=name)
        ax.set_xticks([j + width * (len(series) - 1) / 2 for j in range(len(labels))])
        ax.set_xticklabels(labels, rotation=30, ha="right")
        ax.set_title(metric + " (%)")
        ax.set_ylim(0, 100)
        ax.grid(axis="y", alpha=0.3)
    axes[0].legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
