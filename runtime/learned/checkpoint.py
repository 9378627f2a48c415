"""The learned policy's checkpoint: the network's weights with everything needed to rebuild and run it.

A checkpoint is one ``torch.save`` file of plain data (loaded with ``weights_only=True``, so opening
one runs no code): the format tag, the network's :class:`PolicyConfig`, the vocabulary, the
normalisation statistics, and the provenance (the dataset's directory name, totals and content hash,
the training configuration and seed, the command line, the loss history).
"""

from __future__ import annotations

import hashlib
import pickle
import zipfile
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import torch
from pydantic import ValidationError

from lilo_dsl.errors import LiloError

from .model import PolicyConfig, PolicyNet
from .samples import Normalizer
from .vocab import Vocabulary

FORMAT = "lilo-learned-policy/1"
"""The checkpoint format tag; a file with another tag is refused."""


class CheckpointError(LiloError):
    """A checkpoint file that is missing, unreadable or not a lilo learned-policy checkpoint."""


@dataclass(frozen=True)
class Checkpoint:
    """A trained policy network and what it needs to run.

    Attributes:
        config: the network's hyper-parameters.
        vocab: the instruction vocabulary.
        normalizer: state and object-frame action statistics.
        weights: the network's state dict.
        meta: provenance, JSON-able (``dataset``, ``dataset_totals``, ``dataset_sha256``, ``train``,
            ``seed``, ``command``, ``history``, ``wall_s``; see :func:`dataset_provenance`).
    """

    config: PolicyConfig
    vocab: Vocabulary
    normalizer: Normalizer
    weights: dict[str, torch.Tensor]
    meta: dict[str, Any] = field(default_factory=dict)

    def network(self) -> PolicyNet:
        """A :class:`PolicyNet` with these weights, in evaluation mode."""
        net = PolicyNet(self.config)
        net.load_state_dict(self.weights)
        net.eval()
        return net

    def save(self, path: Path) -> None:
        """Write the checkpoint to ``path`` (its directory is created), atomically."""
        payload = {
            "format": FORMAT,
            "config": self.config.model_dump(mode="json"),
            "vocab": {"tokens": list(self.vocab.tokens), "max_tokens": self.vocab.max_tokens},
            "normalizer": self.normalizer.to_dict(),
            "weights": {k: v.detach().cpu().clone() for k, v in self.weights.items()},
            "meta": self.meta,
        }
        path.parent.mkdir(parents=True, exist_ok=True)
        partial = path.with_name(path.name + ".partial")
        torch.save(payload, partial)
        partial.replace(path)


def load_checkpoint(path: Path) -> Checkpoint:
    """Read a checkpoint written by :meth:`Checkpoint.save`.

    Raises:
        CheckpointError: the file is missing, is not a torch checkpoint, has another format tag, or its
            weights do not fit its configuration.
    """
    if not path.is_file():
        raise CheckpointError(f"{path}: no such checkpoint file")
    try:
        payload = torch.load(path, map_location="cpu", weights_only=True)
    except (RuntimeError, OSError, EOFError, pickle.UnpicklingError, zipfile.BadZipFile, ValueError) as e:
        raise CheckpointError(f"{path}: not a readable torch checkpoint ({type(e).__name__}: {e})") from e
    if not isinstance(payload, dict) or payload.get("format") != FORMAT:
        found = payload.get("format") if isinstance(payload, dict) else type(payload).__name__
        raise CheckpointError(
            f"{path}: not a lilo learned-policy checkpoint (format {found!r}, expected {FORMAT!r})"
        )
    try:
        config = PolicyConfig.model_validate(payload["config"])
        vocab = Vocabulary(tuple(payload["vocab"]["tokens"]), int(payload["vocab"]["max_tokens"]))
        normalizer = Normalizer.from_dict(payload["normalizer"])
        weights = dict(payload["weights"])
        meta = dict(payload.get("meta", {}))
    except (KeyError, TypeError, ValueError, ValidationError) as e:
        raise CheckpointError(f"{path}: a malformed checkpoint ({type(e).__name__}: {e})") from e
    checkpoint = Checkpoint(config, vocab, normalizer, weights, meta)
    if len(vocab) != config.vocab_size:
        raise CheckpointError(
            f"{path}: {len(vocab)} vocabulary tokens but the network has {config.vocab_size}"
        )
    try:
        checkpoint.network()
    except RuntimeError as e:
        raise CheckpointError(f"{path}: the weights do not fit the network's configuration: {e}") from e
    return checkpoint


def dataset_digest(root: Path) -> str:
    """The SHA-256 of a dataset directory's files (relative paths and bytes, in sorted order)."""
    digest = hashlib.sha256()
    for file in sorted(p for p in root.rglob("*") if p.is_file()):
        digest.update(str(file.relative_to(root)).encode() + b"\0")
        with file.open("rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                digest.update(block)
    return digest.hexdigest()


DATASET_TOTALS = ("total_episodes", "total_frames", "total_tasks")


def dataset_provenance(root: Path, info: Mapping[str, Any]) -> dict[str, Any]:
    """What a checkpoint records of the dataset it was trained on, the same on every machine.

    Args:
        root: the dataset directory.
        info: its ``meta/info.json``.

    Returns:
        ``dataset`` (the directory's name, not its path), ``dataset_totals`` (the totals of
        ``info.json`` it has, of :data:`DATASET_TOTALS`) and ``dataset_sha256``
        (:func:`dataset_digest`). Checkpoints written before recorded ``dataset`` as the directory's
        absolute path (the shipped ``lilo-wrist-v1.pt`` does) and no totals; nothing reads these
        fields, so old and new checkpoints load alike.
    """
    return {
        "dataset": root.resolve().name,
        "dataset_totals": {k: int(info[k]) for k in DATASET_TOTALS if k in info},
        "dataset_sha256": dataset_digest(root),
    }
