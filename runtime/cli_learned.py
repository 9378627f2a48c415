"""``lilo collect`` (and ``lilo train``): demonstrations for, and training of, a learned skill policy.

Each command is one ``add_<name>_parser(sub)`` function, registered through the ``lilo.commands``
entry points; nothing heavy is imported until the command runs.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections import Counter
from pathlib import Path
from typing import TYPE_CHECKING, Any

from runtime import argtypes
from runtime.dispatch import add_backend_arguments, open_backend

if TYPE_CHECKING:
    from runtime.learned.collect import DemoResult

SIGMA_POS_M = 0.015
SIGMA_ROT_DEG = 3.0
"""The defaults of Σ's standard deviations as the help states them (those of
:class:`runtime.interaction.trials.GaussianPerturbation`, which apply when a flag is not given)."""


def _sigma(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"a standard deviation must be a number, not `{text}`") from None
    if not 0.0 <= value < 1e3 or math.isnan(value):
        raise argparse.ArgumentTypeError(f"a standard deviation must be 0 or more, not {value}")
    return value


def _count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, not `{text}`") from None
    if not 1 <= value <= 100_000:
        raise argparse.ArgumentTypeError(f"expected 1 to 100000, not {value}")
    return value


def add_collect_parser(sub: Any) -> None:
    """Add the ``collect`` subcommand to ``sub`` (an ``argparse`` subparsers action)."""
    p = sub.add_parser(
        "collect",
        help="record demonstrations of the skill catalogue from the scripted expert as a LeRobot dataset",
        description="Record demonstrations of each catalogue skill from the clean scripted expert, from "
        "starts T_approach·exp(ξ^), ξ ~ N(0, Σ), in the scenes with their random distractors; write the "
        "successful ones as a LeRobot v2.1 dataset (rerun to continue an interrupted collection).",
    )
    p.add_argument("out", type=Path, metavar="DIR", help="the dataset directory (created or continued)")
    p.add_argument(
        "--episodes-per-skill",
        type=_count,
        default=10,
        metavar="N",
        help="written demonstrations per skill (10)",
    )
    p.add_argument("--skills", default="", help="comma-separated catalogue ids (default: all)")
    p.add_argument("--seed", type=argtypes.seed, default=100_000, help="base layout seed (default 100000)")
    p.add_argument(
        "--sigma-pos-m",
        type=_sigma,
        default=None,
        metavar="M",
        help=f"per-axis std of the start's translation, metres (default {SIGMA_POS_M:g})",
    )
    p.add_argument(
        "--sigma-rot-deg",
        type=_sigma,
        default=None,
        metavar="DEG",
        help=f"per-axis std of the start's rotation, degrees (default {SIGMA_ROT_DEG:g})",
    )
    p.add_argument("--library", type=Path, default=None, help="skill library (default: the shipped libero)")
    p.add_argument(
        "--scenes", type=Path, default=None, help="directory of scene manifests (default: shipped)"
    )
    add_backend_arguments(p)
    p.add_argument(
        "--jobs", type=_count, dest="workers", default=argparse.SUPPRESS, help="the same as --workers"
    )
    p.set_defaults(func=_collect)


def _collect(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from runtime.learned.collect import CollectConfig, Collection, frames_per_second

    skill_ids = [s for s in args.skills.split(",") if s]
    default = CollectConfig()
    config = CollectConfig(
        library=str(args.library.resolve()) if args.library else None,
        scenes=str(args.scenes.resolve()) if args.scenes else None,
        sigma_pos_m=default.sigma_pos_m if args.sigma_pos_m is None else args.sigma_pos_m,
        sigma_rot_rad=default.sigma_rot_rad
        if args.sigma_rot_deg is None
        else math.radians(args.sigma_rot_deg),
        seed=args.seed,
    )
    # A LiloError (a dataset made with other settings, a damaged one, unknown ids) is reported by `lilo`.
    collection = Collection(args.out, config, skill_ids or None, args.episodes_per_skill)
    console = Console(highlight=False, stderr=True)
    wanted = collection.planned()
    counts: Counter[str] = Counter()
    bar = Progress(
        BarColumn(bar_width=20),
        MofNCompleteColumn(),
        TextColumn("{task.fields[info]}"),
        TimeElapsedColumn(),
        console=console,
    )
    task = bar.add_task("collect", total=wanted, info="")

    def show(result: DemoResult, index: int | None) -> None:
        counts["lost" if result.lost else "written" if index is not None else "dropped"] += 1
        counts["frames"] += len(result.frames)
        if index is None and not result.lost:
            bar.console.print(
                f"dropped {result.job.skill_id} seed {result.job.seed}: {result.failed}", markup=False
            )
        info = f"written · {counts['dropped']} dropped · {counts['lost']} lost · {counts['frames']} frames"
        bar.update(task, completed=counts["written"], info=info)

    print(
        f"collecting {wanted} demonstrations ({args.episodes_per_skill} per skill, "
        f"{len(collection.skill_ids)} skills; {collection.writer.num_episodes} already in {args.out})",
        flush=True,
    )
    flags = {"workers": args.workers, "address": args.address, "retries": args.retries}
    with open_backend(args.backend, **flags) as backend, bar:
        summary = collection.run(backend, show)
    fps = frames_per_second(summary)
    print(
        f"wrote {summary.written} episodes ({summary.frames} frames) in {summary.wall_s:.0f} s "
        f"with {args.workers} workers: {fps:.1f} frames/s; dropped {sum(summary.dropped.values())}"
        + (f", lost {summary.lost}" if summary.lost else "")
    )
    for why, n in summary.dropped.most_common():
        print(f"  dropped ×{n}: {why}")
    print(f"dataset {args.out}: {summary.total_episodes} episodes, {summary.total_frames} frames")
    if summary.short:
        short = ", ".join(f"{s} short by {n}" for s, n in summary.short.items())
        print(f"not every skill reached {args.episodes_per_skill} episodes: {short}", file=sys.stderr)
        return 1
    return 0
