"""``lilo collect`` (and ``lilo train``): demonstrations for, and training of, a learned skill policy.

Each command is one ``add_<name>_parser(sub)`` function, registered through the ``lilo.commands``
entry points; nothing heavy is imported until the command runs. ``lilo train`` shows a progress bar and
a line per loss record (stderr), then prints the run's figures, and writes the checkpoint (``--out``)
and its loss curves as a PNG (``--curves``, default: beside the checkpoint).
"""

from __future__ import annotations

import argparse
import math
import shlex
import sys
import time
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
EXIT_USAGE = 2


_COUNT = argtypes.bounded_int(1, 100_000, "a count")
"""--episodes-per-skill and --jobs: 1 to 100000."""


_sigma = argtypes.bounded_float("a standard deviation", lambda v: 0.0 <= v < 1e3, "0 or more")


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
        type=_COUNT,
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
        "--jobs", type=_COUNT, dest="workers", default=argparse.SUPPRESS, help="the same as --workers"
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


_fraction = argtypes.bounded_float("a fraction", lambda v: 0.0 <= v < 1.0, "in [0, 1)")


_rate = argtypes.bounded_float("a learning rate", lambda v: 0.0 < v <= 1.0, "in (0, 1]")


def add_train_parser(sub: Any) -> None:
    """Add the ``train`` subcommand to ``sub`` (an ``argparse`` subparsers action)."""
    p = sub.add_parser("train", help="train the learned skill policy on a dataset from `lilo collect`")
    p.add_argument("dataset", type=Path, metavar="DATASET", help="a LeRobot dataset directory")
    p.add_argument("--out", type=Path, required=True, metavar="PATH", help="the checkpoint to write (.pt)")
    p.add_argument(
        "--steps", type=argtypes.bounded_int(1, 10**7, "--steps"), default=3000, help="optimiser steps (3000)"
    )
    p.add_argument(
        "--seed", type=argtypes.seed, default=0, help="seed of the initialisation, split, batches, erasing"
    )
    p.add_argument(
        "--batch-size",
        type=argtypes.bounded_int(1, 4096, "--batch-size"),
        default=64,
        help="frames per step (64)",
    )
    p.add_argument("--lr", type=_rate, default=1e-3, help="peak learning rate (1e-3)")
    p.add_argument(
        "--val-fraction", type=_fraction, default=0.05, help="episodes held out for validation (0.05)"
    )
    p.add_argument(
        "--image", choices=("masked", "unmasked"), default="masked", help="wrist image to train on"
    )
    p.add_argument("--no-erasing", action="store_true", help="train without random erasing")
    p.add_argument(
        "--image-hw",
        type=argtypes.bounded_int(16, 512, "--image-hw"),
        default=64,
        help="encoder input side (64)",
    )
    p.add_argument(
        "--hidden", type=argtypes.bounded_int(8, 4096, "--hidden"), default=256, help="hidden width (256)"
    )
    p.add_argument(
        "--log-every",
        type=argtypes.bounded_int(1, 10**6, "--log-every"),
        default=50,
        help="steps per loss record",
    )
    p.add_argument(
        "--threads",
        type=argtypes.bounded_int(1, 256, "--threads"),
        default=1,
        help="torch CPU threads (the same seed and thread count give the same weights)",
    )
    p.add_argument(
        "--curves", type=Path, default=None, metavar="PNG", help="loss curves (default: OUT with .png)"
    )
    p.set_defaults(func=run_train)


def _command(args: argparse.Namespace) -> str:
    """The command line of this run with every option spelled out (what the checkpoint records)."""
    words = ["lilo", "train", str(args.dataset), "--out", str(args.out), "--steps", str(args.steps)]
    words += ["--seed", str(args.seed), "--batch-size", str(args.batch_size), "--lr", str(args.lr)]
    words += [
        "--val-fraction",
        str(args.val_fraction),
        "--image",
        args.image,
        "--image-hw",
        str(args.image_hw),
    ]
    words += [
        "--hidden",
        str(args.hidden),
        "--log-every",
        str(args.log_every),
        "--threads",
        str(args.threads),
    ]
    words += ["--no-erasing"] if args.no_erasing else []
    words += ["--curves", str(args.curves)] if args.curves else []
    return shlex.join(words)


def run_train(args: argparse.Namespace) -> int:
    """Handle ``lilo train``; returns the exit code (2 for a bad dataset or output path)."""
    import torch
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    from runtime.learned.checkpoint import dataset_provenance
    from runtime.learned.curves import plot_history
    from runtime.learned.dataset import LeRobotDataset
    from runtime.learned.model import PolicyConfig
    from runtime.learned.train import History, TrainConfig, train

    out: Path = args.out
    if out.is_dir() or (out.parent != Path() and not out.parent.is_dir()):
        print(f"lilo train: error: cannot write the checkpoint `{out}`: no such directory", file=sys.stderr)
        return EXIT_USAGE
    curves: Path = args.curves or out.with_suffix(".png")
    dataset = LeRobotDataset.open(args.dataset)
    config = TrainConfig(
        steps=args.steps,
        batch_size=args.batch_size,
        lr=args.lr,
        seed=args.seed,
        val_fraction=args.val_fraction,
        erasing=not args.no_erasing,
        image=args.image,
        log_every=args.log_every,
        policy=PolicyConfig(image_hw=args.image_hw, hidden=args.hidden),
    )
    torch.set_num_threads(args.threads)
    console = Console(stderr=True, highlight=False)
    start = time.perf_counter()
    with Progress(
        TextColumn("{task.description}"),
        BarColumn(bar_width=24),
        MofNCompleteColumn(),
        TextColumn("{task.fields[info]}"),
        TimeElapsedColumn(),
        TimeRemainingColumn(),
        console=console,
    ) as bar:
        loading = bar.add_task("load", total=dataset.num_episodes, info="episodes")
        task = bar.add_task("train", total=config.steps, info="", start=False)
        smooth: list[float] = []

        def loaded(n: int, total: int) -> None:
            bar.update(loading, advance=1)

        def stepped(step: int, loss: float) -> None:
            if step == 1:
                bar.start_task(task)
            smooth.append(loss)
            bar.update(task, completed=step, info=f"loss {sum(smooth[-50:]) / len(smooth[-50:]):.4f}")

        def recorded(history: History) -> None:
            val = history.val_l1[-1]
            bar.console.print(
                f"step {history.step[-1]}/{config.steps}: loss {history.loss[-1]:.4f} (action L1 "
                f"{history.l1[-1]:.4f}, done CE {history.done_ce[-1]:.3f})"
                + ("" if val is None else f", validation action L1 {val:.4f}")
                + f", {time.perf_counter() - start:.0f} s",
                markup=False,
            )

        checkpoint, history = train(dataset, config, on_step=stepped, on_load=loaded, on_record=recorded)
    wall_s = time.perf_counter() - start
    command = _command(args)
    checkpoint.meta.update(
        {
            **dataset_provenance(Path(args.dataset), dataset.info),
            "dataset_episodes": dataset.num_episodes,
            "command": command,
            "threads": args.threads,
            "wall_s": wall_s,
        }
    )
    try:
        checkpoint.save(out)
        plot_history(history, curves, f"lilo train {args.dataset} (seed {args.seed}, {config.steps} steps)")
    except OSError as e:
        print(f"lilo train: error: cannot write `{out}`: {e.strerror or e}", file=sys.stderr)
        return EXIT_USAGE
    frames = checkpoint.meta["frames"]
    split = checkpoint.meta["split"]
    print(
        f"trained {config.steps} steps in {wall_s:.0f} s on {frames['train']} frames of "
        f"{len(split['train'])} episodes ({len(split['val'])} held out, {frames['val']} frames)"
    )
    first, last = history.loss[0], history.loss[-1]
    val = [v for v in history.val_l1 if v is not None]
    print(
        f"loss {first:.4f} → {last:.4f} (action L1 {history.l1[0]:.4f} → {history.l1[-1]:.4f}, done CE "
        f"{history.done_ce[0]:.3f} → {history.done_ce[-1]:.3f})"
        + (f"; validation action L1 {val[0]:.4f} → {val[-1]:.4f}" if val else "")
    )
    print(f"checkpoint: {out} ({out.stat().st_size / 2**20:.1f} MB); loss curves: {curves}")
    return 0
