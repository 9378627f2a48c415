"""``lilo bench``: run benchmark tasks for N trials in parallel workers (local processes or Ray tasks)
and print the paper's Table 1."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

from runtime import argtypes
from runtime.ablations import ABLATIONS, refusal
from runtime.dispatch import add_backend_arguments, open_backend


def register(sub: Any) -> None:
    """Add the ``bench`` subcommand."""
    p = sub.add_parser("bench", help="run benchmark tasks and print the paper's Table 1")
    p.add_argument(
        "tasks", nargs="*", metavar="TASK", help="task ids (T1…T21) or program files; default: all 21"
    )
    p.add_argument("--trials", type=int, default=None, help="episodes per task (default 10)")
    p.add_argument(
        "--seed", type=argtypes.seed, default=0, help="base seed of the episodes' layouts (default 0)"
    )
    p.add_argument(
        "--out", type=Path, default=Path("runs/bench"), help="results directory (default runs/bench)"
    )
    p.add_argument("--world", choices=("sim", "symbolic"), default="sim")
    p.add_argument(
        "--policy",
        default="embedded",
        help="skill policy: embedded[:LEVEL], learned[:CHECKPOINT] or a server URL",
    )
    p.add_argument("--ablation", choices=ABLATIONS, default=None)
    p.add_argument("--name", default=None, help="row name in the table (default: from policy and ablation)")
    p.add_argument(
        "--generated",
        type=int,
        default=None,
        metavar="N",
        help="run N random programs that check clean (the zero-shot benchmark), generated from --seed, "
        "instead of the benchmark tasks; --trials episodes each (default 1 with --generated)",
    )
    p.add_argument(
        "--scene",
        action="append",
        default=[],
        metavar="NAME|PATH",
        help="with --generated: a scene to generate over (repeatable; default: the shipped simulator scenes)",
    )
    add_backend_arguments(p)
    p.set_defaults(func=_bench)


def _bench(args: argparse.Namespace) -> int:
    from .bench.results import ResultsError, ResultsFile
    from .bench.runner import plan_episodes, run_all
    from .bench.table import aggregate, bar_chart, benchmark_tasks, csv_text, markdown

    if args.trials is None:
        args.trials = 1 if args.generated is not None else 10
    if args.trials < 1 or args.workers < 1:
        print("lilo bench: --trials and --workers must be at least 1", file=sys.stderr)
        return 2
    refused = refusal(args.policy, args.ablation)
    if refused is not None:
        print(f"lilo bench: {refused}", file=sys.stderr)
        return 2
    if args.generated is not None:
        return _generated(args)
    if args.scene:
        print("lilo bench: --scene goes with --generated", file=sys.stderr)
        return 2
    known = benchmark_tasks()
    chosen: list[tuple[str, Path]] = []
    for name in args.tasks or list(known):
        if name in known:
            chosen.append((name, known[name].file))
        elif Path(name).is_file():
            chosen.append((Path(name).stem, Path(name)))
        else:
            print(f"lilo bench: `{name}` is neither a task id (T1…T21) nor a program file", file=sys.stderr)
            return 2
    from lilo_dsl.check import check_file
    from lilo_dsl.diagnostics import render_text

    for _tid, path in chosen:
        checked = check_file(path)
        if not checked.ok:
            print(render_text(checked.diagnostics, {checked.file: checked.text}), file=sys.stderr, end="")
            print(f"lilo bench: `{path}` has errors; nothing was run", file=sys.stderr)
            return 2 if any(d.code == "E001" for d in checked.diagnostics) else 1
    if args.out.exists() and not args.out.is_dir():
        print(f"lilo bench: --out `{args.out}` is a file, not a directory", file=sys.stderr)
        return 2
    specs = plan_episodes(chosen, args.trials, args.seed, args.world, args.policy, args.ablation)
    results = ResultsFile(args.out / "results.jsonl")
    started = time.perf_counter()

    from .bench.episode import run_episode
    from .bench.progress import BenchProgress

    flags = {"workers": args.workers, "address": args.address, "retries": args.retries}
    try:
        with open_backend(args.backend, **flags) as be:
            already = len({(s.task, s.trial, s.config) for s in specs} & results.done().keys())
            with BenchProgress(len(specs), already, lambda: be.running) as bar:
                show = lambda r, *_: bar.record(r)  # noqa: E731
                records = run_all(specs, results, run_episode, backend=be, on_record=show)
    except ResultsError as e:
        print(f"lilo bench: {e}", file=sys.stderr)
        return 2
    wall = time.perf_counter() - started
    name = args.name or (args.policy + (f" {args.ablation}" if args.ablation else ""))
    if any(tid not in known for tid, _ in chosen):
        return _programs_summary(args, name, records, [tid for tid, _ in chosen], wall)
    rows = {name: aggregate(records, known)}
    table = markdown(rows)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "table1.md").write_text(table, encoding="utf-8")
    (args.out / "table1.csv").write_text(csv_text(rows), encoding="utf-8")
    bar_chart(rows, args.out / "table1.png")
    print()
    print(table)
    print(
        f"{len(records)} episodes ({sum('error' in r for r in records)} broken, left out of SR; a rerun "
        "retries them), "
        f"{wall:.0f} s wall; table in {args.out / 'table1.md'}, chart in {args.out / 'table1.png'}"
    )
    return 0


def _programs_summary(
    args: argparse.Namespace, name: str, records: list[dict[str, Any]], tasks: list[str], wall: float
) -> int:
    """Program files among the tasks: no Table 1 (its columns are the 21 tasks); task success, SR and AP per
    program, written to ``programs.md`` and printed."""
    from .bench.generated import summary

    table = summary(records, {t: t for t in tasks}, by="program")
    text = f"# Programs: {name}\n\n{args.trials} episode(s) each, base seed {args.seed}.\n\n{table}"
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "programs.md").write_text(text, encoding="utf-8")
    print()
    print(table)
    print(
        f"{len(records)} episodes ({sum('error' in r for r in records)} broken, left out of SR; a rerun "
        f"retries them), {wall:.0f} s wall; summary in {args.out / 'programs.md'}"
    )
    return 0


def _progress(record: dict[str, Any], finished: int, total: int) -> None:
    from .bench.progress import episode_line

    print(episode_line(record, finished, total), flush=True)


def _generated(args: argparse.Namespace) -> int:
    """``lilo bench --generated N``: generate, write, run and summarise the zero-shot programs."""
    from .bench.episode import run_episode
    from .bench.generated import GeneratedError, resolve_scene, shipped_sim_scenes, summary, write_programs
    from .bench.results import ResultsError, ResultsFile
    from .bench.runner import plan_episodes, run_all

    if args.tasks:
        print("lilo bench: --generated runs generated programs, not TASK arguments", file=sys.stderr)
        return 2
    if not 1 <= args.generated <= 10_000:
        print("lilo bench: --generated must be between 1 and 10000", file=sys.stderr)
        return 2
    if args.out.exists() and not args.out.is_dir():
        print(f"lilo bench: --out `{args.out}` is a file, not a directory", file=sys.stderr)
        return 2
    scenes = [resolve_scene(s) for s in args.scene] or shipped_sim_scenes()
    missing = [str(p) for p in scenes if not p.is_file()]
    if missing:
        print(f"lilo bench: no scene manifest {', '.join(missing)}", file=sys.stderr)
        return 2
    try:
        tasks = write_programs(args.generated, args.seed, scenes, args.out / "programs")
    except GeneratedError as e:
        print(f"lilo bench: {e}", file=sys.stderr)
        return 1
    scene_of = {tid: path.stem.split("_", 1)[1] for tid, path in tasks}
    specs = plan_episodes(tasks, args.trials, args.seed, args.world, args.policy, args.ablation)
    started = time.perf_counter()
    flags = {"workers": args.workers, "address": args.address, "retries": args.retries}
    try:
        with open_backend(args.backend, **flags) as be:
            records = run_all(
                specs, ResultsFile(args.out / "results.jsonl"), run_episode, backend=be, on_record=_progress
            )
    except ResultsError as e:
        print(f"lilo bench: {e}", file=sys.stderr)
        return 2
    wall = time.perf_counter() - started
    name = args.name or (args.policy + (f" {args.ablation}" if args.ablation else ""))
    table = summary(records, scene_of)
    text = (
        f"# Generated programs: {name}\n\n`lilo bench --generated {args.generated} --seed {args.seed}`"
        f" ({args.world}, {args.trials} episode(s) each); programs in `{args.out / 'programs'}`.\n\n{table}"
    )
    (args.out / "generated.md").write_text(text, encoding="utf-8")
    print()
    print(table)
    print(
        f"{len(records)} episodes ({sum('error' in r for r in records)} crashed; a rerun retries them), "
        f"{wall:.0f} s wall; summary in {args.out / 'generated.md'}"
    )
    return 0
