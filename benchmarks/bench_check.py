"""Front-end throughput: parse+check of T19 in process (programs/s), and `lilo check` as a whole process.

Targets (issue 2): at least 2,000 T19 programs/s on one core, and the `lilo check tasks/table_org.lilo`
process under 0.5 s. Run: ``.venv/bin/python benchmarks/bench_check.py [--seconds S] [--runs N]``.
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
T19 = ROOT / "tasks" / "table_org.lilo"


def throughput(work: Callable[[], object], seconds: float) -> float:
    """Calls of ``work`` per second over about ``seconds`` of wall time (best of three rounds)."""
    work()
    rates = []
    for _ in range(3):
        n, start = 0, time.perf_counter()
        while (elapsed := time.perf_counter() - start) < seconds / 3:
            for _ in range(50):
                work()
            n += 50
        rates.append(n / elapsed)
    return max(rates)


def process_times(runs: int) -> list[float]:
    """Wall times in seconds of ``lilo check tasks/table_org.lilo`` as a fresh process, ``runs`` times."""
    script = Path(sys.executable).with_name("lilo")
    command = [str(script)] if script.exists() else [shutil.which("lilo") or "lilo"]
    command += ["check", str(T19.relative_to(ROOT))]
    subprocess.run(command, cwd=ROOT, check=True, capture_output=True)  # warm the grammar cache
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        done = subprocess.run(command, cwd=ROOT, capture_output=True, text=True)
        times.append(time.perf_counter() - start)
        if done.returncode != 0:
            raise SystemExit(f"bench: `{' '.join(command)}` failed:\n{done.stderr}")
    return times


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
    parse_rate = throughput(lambda: parse(text, str(T19)), args.seconds)
    check_rate = throughput(
        lambda: check_text(text, str(T19), worlds=worlds, base_dir=T19.parent), args.seconds
    )
    print(f"T19 ({len(text)} chars, 16 steps), one core, in process:")
    print(f"  parse          {parse_rate:8.0f} programs/s  ({1e3 / parse_rate:.3f} ms each)")
    print(
        f"  parse+check    {check_rate:8.0f} programs/s  ({1e3 / check_rate:.3f} ms each)  target >= 2000/s"
    )
    times = process_times(args.runs)
    print(f"`lilo check {T19.relative_to(ROOT)}` as a process, {args.runs} runs:")
    print(
        f"  median {statistics.median(times):.3f} s, min {min(times):.3f} s, max {max(times):.3f} s"
        "  target < 0.5 s"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
