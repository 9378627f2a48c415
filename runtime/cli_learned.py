"""``lilo train``: train the learned skill policy on a LeRobot dataset written by ``lilo collect``.

Registered through the ``lilo.commands`` entry points; imports torch and the dataset reader only when
the command runs. It prints a progress bar (stderr), then the run's figures, and writes the checkpoint
(``--out``) and its loss curves as a PNG (``--curves``, default: beside the checkpoint).
"""

from __future__ import annotations

import argparse
import shlex
import sys
import time
from pathlib import Path
from typing import Any

from runtime import argtypes

EXIT_USAGE = 2


def _count(low: int, high: int, what: str) -> Any:
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{what} must be a whole number, not `{text}`") from None
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"{what} must be between {low} and {high}, not {value}")
        return value

    return parse


def _fraction(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"a fraction must be a number, not `{text}`") from None
    if not 0.0 <= value < 1.0:
        raise argparse.ArgumentTypeError(f"a fraction must be in [0, 1), not {value}")
    return value


def _rate(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"a learning rate must be a number, not `{text}`") from None
    if not 0.0 < value <= 1.0:
        raise argparse.ArgumentTypeError(f"a learning rate must be in (0, 1], not {value}")
    return value


def add_train_parser(sub: Any) -> None:
    """Add the ``train`` subcommand to ``sub`` (an ``argparse`` subparsers action)."""
    p = sub.add_parser("train", help="train the learned skill policy on a dataset from `lilo collect`")
    p.add_argument("dataset", type=Path, metavar="DATASET", help="a LeRobot dataset directory")
    p.add_argument("--out", type=Path, required=True, metavar="PATH", help="the checkpoint to write (.pt)")
    p.add_argument("--steps", type=_count(1, 10**7, "--steps"), default=3000, help="optimiser steps (3000)")
    p.add_argument(
        "--seed", type=argtypes.seed, default=0, help="seed of the initialisation, split, batches, erasing"
    )
    p.add_argument(
        "--batch-size", type=_count(1, 4096, "--batch-size"), default=64, help="frames per step (64)"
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
        "--image-hw", type=_count(16, 512, "--image-hw"), default=64, help="encoder input side (64)"
    )
    p.add_argument("--hidden", type=_count(8, 4096, "--hidden"), default=256, help="hidden layer width (256)")
    p.add_argument(
        "--log-every", type=_count(1, 10**6, "--log-every"), default=50, help="steps per loss record"
    )
    p.add_argument(
        "--threads",
        type=_count(1, 256, "--threads"),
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

    from runtime.learned.checkpoint import dataset_digest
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
            "dataset": str(Path(args.dataset).resolve()),
            "dataset_sha256": dataset_digest(Path(args.dataset)),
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
