"""The loss curves of a training run as a PNG (matplotlib, Agg: no display needed)."""

from __future__ import annotations

from pathlib import Path

from .train import History


def plot_history(history: History, path: Path, title: str) -> None:
    """Write the training loss, its action-L1 and done parts, and the validation action L1 to ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 3.8))
    left.plot(history.step, history.loss, label="train loss (L1 + w·done CE)")
    left.plot(history.step, history.l1, label="train action L1")
    val = [(s, v) for s, v in zip(history.step, history.val_l1, strict=True) if v is not None]
    if val:
        left.plot([s for s, _ in val], [v for _, v in val], label="validation action L1 (held-out episodes)")
    left.set_xlabel("step")
    left.set_ylabel("normalised L1")
    left.set_yscale("log")
    left.legend(fontsize=8)
    left.grid(alpha=0.3)
    right.plot(history.step, history.done_ce, color="tab:red")
    right.set_xlabel("step")
    right.set_ylabel("done-head cross-entropy")
    right.grid(alpha=0.3)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
