"""Train the learned skill policy on a recorded dataset: L1 on normalised object-frame action chunks
(as OpenVLA-OFT) plus a cross-entropy done head, with the paper's random erasing on background pixels.

Seeded: the same dataset, configuration, seed and thread count give the same weights on the CPU (the
sampling and the erasing draw from one ``numpy`` generator; the initialisation from ``torch``'s).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Literal, Protocol

import numpy as np
import numpy.typing as npt
import torch
import torch.nn.functional as F
from pydantic import BaseModel, ConfigDict, Field

from lilo_dsl.errors import LiloError
from runtime.interaction.augment import ErasingConfig, random_erasing

from .checkpoint import Checkpoint
from .model import PolicyConfig, PolicyNet
from .samples import EpisodeLike, Normalizer, Samples, build_samples
from .vocab import Vocabulary

VAL_FRAMES = 1024
"""Validation frames evaluated at each log point (a fixed subset of the held-out episodes)."""


class TrainError(LiloError):
    """Training cannot start (an empty dataset, an image size the encoder cannot read)."""


class DatasetLike(Protocol):
    """What training reads of a dataset (:class:`runtime.learned.dataset.LeRobotDataset`)."""

    @property
    def num_episodes(self) -> int: ...

    def episode(self, index: int) -> EpisodeLike: ...


class TrainConfig(BaseModel):
    """One training run's settings (saved in the checkpoint's ``meta.train``).

    Attributes:
        steps: optimiser steps.
        batch_size: frames per step.
        lr: peak learning rate (AdamW; linear warm-up, then cosine decay to a tenth).
        weight_decay: AdamW's decoupled weight decay.
        seed: seeds the initialisation, the episode split, the batches and the erasing.
        val_fraction: of the episodes, the share held out for the validation loss (none with fewer
            than two episodes per held-out one).
        erasing: apply random erasing (count and area ratio uniform, background pixels only).
        erase_count: inclusive range of the number of rectangles.
        erase_area: range of the total erased area over the image area.
        image: train on the ``masked`` wrist image (as deployed) or the ``unmasked`` one.
        done_weight: weight of the done head's cross-entropy beside the action L1.
        log_every: steps between loss records (and validation).
        policy: the network's hyper-parameters (``vocab_size`` is set from the dataset).
    """

    model_config = ConfigDict(frozen=True, extra="forbid")

    steps: int = Field(3000, ge=1)
    batch_size: int = Field(64, ge=1)
    lr: float = Field(1e-3, gt=0)
    weight_decay: float = Field(1e-4, ge=0)
    seed: int = 0
    val_fraction: float = Field(0.05, ge=0, lt=1)
    erasing: bool = True
    erase_count: tuple[int, int] = ErasingConfig().count
    erase_area: tuple[float, float] = ErasingConfig().area_ratio
    image: Literal["masked", "unmasked"] = "masked"
    done_weight: float = Field(0.1, ge=0)
    log_every: int = Field(50, ge=1)
    policy: PolicyConfig = PolicyConfig()


@dataclass
class History:
    """Loss records: per record the step, the mean training loss, action L1 and done cross-entropy
    since the last record, and the validation action L1 (None without held-out episodes)."""

    step: list[int] = field(default_factory=list)
    loss: list[float] = field(default_factory=list)
    l1: list[float] = field(default_factory=list)
    done_ce: list[float] = field(default_factory=list)
    val_l1: list[float | None] = field(default_factory=list)

    def to_dict(self) -> dict[str, list[float | None] | list[float] | list[int]]:
        """A JSON-able form (the checkpoint's ``meta.history``)."""
        return {
            "step": self.step,
            "loss": self.loss,
            "l1": self.l1,
            "done_ce": self.done_ce,
            "val_l1": self.val_l1,
        }


@dataclass(frozen=True)
class Split:
    """The episodes trained on and those held out for validation."""

    train: list[int]
    val: list[int]


def split_episodes(n: int, fraction: float, rng: np.random.Generator) -> Split:
    """A seeded split of ``n`` episodes; at least one is always trained on."""
    order = [int(i) for i in rng.permutation(n)]
    n_val = min(int(n * fraction), n - 1)
    return Split(sorted(order[n_val:]), sorted(order[:n_val]))


def make_batch(
    samples: Samples,
    tokens: npt.NDArray[np.int64],
    index: npt.NDArray[np.int64],
    normalizer: Normalizer,
    rng: np.random.Generator | None,
    erasing: ErasingConfig | None,
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
    """The tensors of the frames ``index`` (``tokens``: the samples' token table): image (B, 3, S, S)
    in [0, 1] (erased on the background when ``erasing`` is given), normalised state (B, 10), tokens
    (B, L), normalised target chunks (B, chunk, 7) and done classes (B,)."""
    images = samples.images[index]
    if erasing is not None and rng is not None:
        images = np.stack(
            [
                random_erasing(img, samples.foreground[i], rng, erasing)
                for img, i in zip(images, index, strict=True)
            ]
        )
    image = torch.from_numpy(images).permute(0, 3, 1, 2).float().div_(255.0)
    state = torch.from_numpy((samples.state[index] - normalizer.state_mean) / normalizer.state_std)
    target = torch.from_numpy(
        ((samples.targets[index] - normalizer.action_mean) / normalizer.action_std).astype(np.float32)
    )
    return (
        image,
        state.float(),
        torch.from_numpy(tokens[samples.prompt[index]]),
        target,
        torch.from_numpy(samples.remaining[index]),
    )


def _lr_at(step: int, config: TrainConfig) -> float:
    warmup = max(1, min(100, config.steps // 10))
    if step < warmup:
        return config.lr * (step + 1) / warmup
    progress = (step - warmup) / max(1, config.steps - warmup)
    return config.lr * (0.1 + 0.9 * 0.5 * (1.0 + math.cos(math.pi * progress)))


def losses(
    net: PolicyNet, batch: tuple[torch.Tensor, ...], done_weight: float
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """(total, action L1, done cross-entropy) of one batch."""
    image, state, tokens, target, remaining = batch
    actions, logits = net(image, state, tokens)
    l1 = F.l1_loss(actions, target)
    ce = F.cross_entropy(logits, remaining)
    return l1 + done_weight * ce, l1, ce


def train(
    dataset: DatasetLike,
    config: TrainConfig,
    *,
    on_step: Callable[[int, float], None] | None = None,
    on_load: Callable[[int, int], None] | None = None,
    on_record: Callable[[History], None] | None = None,
) -> tuple[Checkpoint, History]:
    """Train a policy on every episode of ``dataset`` (but the held-out ones).

    Args:
        dataset: the demonstrations.
        config: the run's settings.
        on_step: called after each step with the step count and its loss (a progress bar).
        on_load: called after each episode is loaded with the count loaded and the total.
        on_record: called with the history after each loss record (every ``log_every`` steps).

    Returns:
        The checkpoint (its ``meta`` holds ``train``, ``seed``, ``split`` and ``wall_s``; the caller adds
        the dataset's provenance and the command) and the loss history.

    Raises:
        TrainError: the dataset has no episode, or its wrist images cannot shrink to ``image_hw``.
    """
    start = time.perf_counter()
    if dataset.num_episodes < 1:
        raise TrainError("the dataset has no episodes")
    rng = np.random.default_rng(config.seed)
    torch.manual_seed(config.seed)
    split = split_episodes(dataset.num_episodes, config.val_fraction, rng)

    def loading(indices: list[int]) -> Iterator[tuple[int, EpisodeLike]]:
        for n, i in enumerate(indices):
            yield i, dataset.episode(i)
            if on_load is not None:
                on_load(n + 1, len(indices))

    side, chunk, unmasked = config.policy.image_hw, config.policy.chunk, config.image == "unmasked"
    try:
        train_set = build_samples(loading(split.train), side, chunk, unmasked)
        val_set = build_samples(loading(split.val), side, chunk, unmasked) if split.val else None
    except ValueError as e:
        raise TrainError(f"cannot read the dataset's images at {side}×{side}: {e}") from e
    vocab = Vocabulary.build(
        (text for text, _ in train_set.prompts), (skill for _, skill in train_set.prompts)
    )
    train_tokens = train_set.token_table(vocab)
    val_tokens = val_set.token_table(vocab) if val_set else None
    normalizer = Normalizer.fit(train_set.state, train_set.targets[:, 0, :])
    policy_config = config.policy.model_copy(update={"vocab_size": len(vocab)})
    net = PolicyNet(policy_config)
    optimiser = torch.optim.AdamW(net.parameters(), lr=config.lr, weight_decay=config.weight_decay)
    erasing = (
        ErasingConfig(count=config.erase_count, area_ratio=config.erase_area) if config.erasing else None
    )
    val_index = (
        np.sort(rng.choice(len(val_set), size=min(VAL_FRAMES, len(val_set)), replace=False))
        if val_set
        else None
    )
    history = History()
    sums = np.zeros(3)
    count = 0
    for step in range(config.steps):
        for group in optimiser.param_groups:
            group["lr"] = _lr_at(step, config)
        index = rng.integers(0, len(train_set), size=config.batch_size)
        net.train()
        total, l1, ce = losses(
            net, make_batch(train_set, train_tokens, index, normalizer, rng, erasing), config.done_weight
        )
        optimiser.zero_grad(set_to_none=True)
        total.backward()  # type: ignore[no-untyped-call]
        optimiser.step()
        sums += [total.item(), l1.item(), ce.item()]
        count += 1
        if on_step is not None:
            on_step(step + 1, total.item())
        if (step + 1) % config.log_every == 0 or step + 1 == config.steps:
            history.step.append(step + 1)
            history.loss.append(float(sums[0] / count))
            history.l1.append(float(sums[1] / count))
            history.done_ce.append(float(sums[2] / count))
            history.val_l1.append(
                _validate(net, val_set, val_tokens, val_index, normalizer, config) if val_set else None
            )
            sums[:] = 0.0
            count = 0
            if on_record is not None:
                on_record(history)
    meta = {
        "train": config.model_dump(mode="json"),
        "seed": config.seed,
        "split": {"train": split.train, "val": split.val},
        "frames": {"train": len(train_set), "val": len(val_set) if val_set else 0},
        "history": history.to_dict(),
        "wall_s": time.perf_counter() - start,
    }
    weights = {k: v.detach().clone() for k, v in net.state_dict().items()}
    return Checkpoint(policy_config, vocab, normalizer, weights, meta), history


def _validate(
    net: PolicyNet,
    val_set: Samples,
    tokens: npt.NDArray[np.int64] | None,
    index: npt.NDArray[np.int64] | None,
    normalizer: Normalizer,
    config: TrainConfig,
) -> float:
    assert index is not None and tokens is not None
    net.eval()
    total, frames = 0.0, 0
    with torch.no_grad():
        for lo in range(0, len(index), 256):
            part = index[lo : lo + 256]
            _, l1, _ = losses(
                net, make_batch(val_set, tokens, part, normalizer, None, None), config.done_weight
            )
            total += l1.item() * len(part)
            frames += len(part)
    return total / frames
