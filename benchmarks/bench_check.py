"""Front-end throughput: parse+check of T19 in process (programs/s), and `lilo check` as a whole process.

Targets (issue 2): at least 2,000 T19 programs/s on one core, and the `lilo check tasks/table_org.lilo`
process under 0.5 s. Run: ``.venv/bin/python benchmarks/bench_check.py [--seconds S] [--runs N]``.
Both are printed per wall second and per CPU second: on a machine that other work shares, wall time
counts the waits for a core and CPU time does not.
"""

from __future__ import annotations

import argparse
import resource
import shutil
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
T19 = ROOT / "tasks" / "table_org.lilo"


ROUNDS = 10


def throughput(work: Callable[[], object], seconds: float) -> tuple[float, float, float]:
    """Calls of ``work`` per second: the best round's per wall second and per CPU second of this
    process, and the median round's per CPU second, over :data:`ROUNDS` rounds of ``seconds /
    ROUNDS`` each. The best round is timeit's measure of what the code costs; the median shows how
    much a machine shared with other work (a virtual machine's neighbours included) takes away."""
    work()
    wall_rates, cpu_rates = [], []
    for _ in range(ROUNDS):
        n, wall0, cpu0 = 0, time.perf_counter(), time.process_time()
        while (wall := time.perf_counter() - wall0) < seconds / ROUNDS:
            for _ in range(20):
                work()
            n += 20
        wall_rates.append(n / wall)
        cpu_rates.append(n / (time.process_time() - cpu0))
    return max(wall_rates), max(cpu_rates), statistics.median(cpu_rates)


def process_times(runs: int) -> tuple[list[float], list[float]]:
    """Wall and CPU (user + system) seconds of ``lilo check tasks/table_org.lilo`` as a fresh process."""
    script = Path(sys.executable).with_name("lilo")
    command = [str(script)] if script.exists() else [shutil.which("lilo") or "lilo"]
    command += ["check", str(T19.relative_to(ROOT))]
    subprocess.run(command, cwd=ROOT, check=True, capture_output=True)  # warm the grammar cache
    walls, cpus = [], []
    for _ in range(runs):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        done = subprocess.run(command, cwd=ROOT, capture_output=True, text=True)
        walls.append(time.perf_counter() - start)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpus.append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
        if done.returncode != 0:
            raise SystemExit(f"bench: `{' '.join(command)}` failed:\n{done.stderr}")
    return walls, cpus


def main() -> int:
    """Print the figures."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=3.0, help="wall time of each throughput measurement")
    ap.add_argument("--runs", type=int, default=10, help="processes to time")
    args = ap.parse_args()

    from lilo_dsl.check import check_text
    from lilo_dsl.parser import parse
    from lilo_dsl.worlds import Worlds

    text = T19.read_text(encoding="utf-8")
    worlds = Worlds()
    result = check_text(text, str(T19), worlds=worlds, base_dir=T19.parent)
    if not result.ok or result.plan is None or len(result.plan.steps) != 16:
        raise SystemExit(f"bench: {T19} does not check clean into 16 steps")
    parse_wall, parse_cpu, parse_med = throughput(lambda: parse(text, str(T19)), args.seconds)
    check_wall, check_cpu, check_med = throughput(
        lambda: check_text(text, str(T19), worlds=worlds, base_dir=T19.parent), args.seconds
    )
    plan_wall, plan_cpu, plan_med = throughput(
        lambda: check_text(text, str(T19), worlds=worlds, base_dir=T19.parent).plan, args.seconds
    )
    print(
        f"T19 ({len(text)} chars, 16 steps), one core, in process, best of {ROUNDS} rounds per CPU second"
        " (median round; best per wall second):"
    )
    for label, cpu, med, wall, note in (
        ("parse        ", parse_cpu, parse_med, parse_wall, ""),
        ("parse+check  ", check_cpu, check_med, check_wall, "   target >= 2000/s"),
        ("… and the plan", plan_cpu, plan_med, plan_wall, "   (built on first use; `lilo check` never asks)"),
    ):
        print(
            f"  {label} {cpu:6.0f} programs/s ({1e3 / cpu:.3f} ms)  (median {med:5.0f}/s; wall {wall:5.0f}/s)"
            + note
        )
    walls, cpus = process_times(args.runs)
    print(f"`lilo check {T19.relative_to(ROOT)}` as a process, {args.runs} runs (median, min):")
    print(f"  wall {statistics.median(walls):.3f} s, {min(walls):.3f} s   target < 0.5 s")
    print(f"  CPU  {statistics.median(cpus):.3f} s, {min(cpus):.3f} s   (user + system)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
