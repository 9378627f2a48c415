"""From recorded demonstrations to the learned policy's inputs and targets, and back.

The policy is object-centric: it reads the end-effector pose in the reference object's frame and
answers actions in that frame too (``R_world_obj^T`` times the recorded world-frame translation and
rotation), which the policy turns back into world-frame actions at run time with
``R_world_obj = R_world_ee · R_obj_ee^T``, from the robot's own pose and the object-frame pose. A target
is the chunk of the next ``chunk`` actions (past a demonstration's end: no motion, the last gripper
command) and how many actions remained (the done signal).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

from runtime.interaction.policy import ACTION_DIM

from .features import pose_from9
from .vocab import Vocabulary

Float32Array = npt.NDArray[np.float32]
FloatArray = npt.NDArray[np.float64]
ImageArray = npt.NDArray[np.uint8]
BoolArray = npt.NDArray[np.bool_]


class EpisodeLike(Protocol):
    """What training reads of a recorded episode (:class:`runtime.learned.dataset.Episode`)."""

    @property
    def wrist(self) -> ImageArray: ...
    @property
    def wrist_unmasked(self) -> ImageArray: ...
    @property
    def foreground(self) -> BoolArray: ...
    @property
    def state(self) -> Float32Array: ...
    @property
    def ee_pose_world(self) -> Float32Array: ...
    @property
    def action(self) -> Float32Array: ...
    @property
    def instruction(self) -> str: ...
    @property
    def skill(self) -> str: ...


def shrink_image(rgb: ImageArray, side: int) -> ImageArray:
    """(..., H, W, 3) uint8 → (..., side, side, 3) uint8 by averaging blocks of pixels.

    Raises:
        ValueError: H or W is not a multiple of ``side``.
    """
    h, w = rgb.shape[-3], rgb.shape[-2]
    if h % side or w % side:
        raise ValueError(f"a {h}×{w} image does not shrink to {side}×{side} by whole blocks")
    fh, fw = h // side, w // side
    blocks = rgb.reshape(*rgb.shape[:-3], side, fh, side, fw, 3).astype(np.float32)
    out: ImageArray = np.rint(blocks.mean(axis=(-4, -2))).astype(np.uint8)
    return out


def shrink_mask(mask: BoolArray, side: int) -> BoolArray:
    """(..., H, W) bool → (..., side, side) bool: a block is foreground when any of its pixels is, so
    what is kept at the small size covers every foreground pixel of the large one."""
    h, w = mask.shape[-2], mask.shape[-1]
    if h % side or w % side:
        raise ValueError(f"a {h}×{w} mask does not shrink to {side}×{side} by whole blocks")
    blocks = mask.reshape(*mask.shape[:-2], side, h // side, side, w // side)
    out: BoolArray = np.asarray(blocks.any(axis=(-3, -1)), dtype=bool)
    return out


def rotation_world_obj(ee_pose_world: Float32Array, state: Float32Array) -> FloatArray:
    """``R_world_obj`` (T, 3, 3) from the recorded robot poses (T, 9) and object-frame states (T, 10)."""
    out = np.empty((len(state), 3, 3))
    for i, (world9, state10) in enumerate(zip(ee_pose_world, state, strict=True)):
        out[i] = pose_from9(world9)[:3, :3] @ pose_from9(state10[:9])[:3, :3].T
    return out


def to_object_frame(action: Float32Array, R_world_obj: FloatArray) -> FloatArray:
    """World-frame actions (T, 7) → object-frame actions (T, 7) (translation and rotation turned by
    ``R_world_obj^T``; the gripper command unchanged)."""
    R_obj_world = np.transpose(R_world_obj, (0, 2, 1))
    out = np.asarray(action, dtype=np.float64).copy()
    out[:, 0:3] = np.einsum("tij,tj->ti", R_obj_world, out[:, 0:3])
    out[:, 3:6] = np.einsum("tij,tj->ti", R_obj_world, out[:, 3:6])
    return out


def to_world_frame(chunk_obj: FloatArray, R_world_obj: FloatArray) -> FloatArray:
    """Object-frame actions (H, 7) → world-frame actions (H, 7) for one reference frame (3, 3)."""
    out = np.asarray(chunk_obj, dtype=np.float64).copy()
    out[:, 0:3] = out[:, 0:3] @ R_world_obj.T
    out[:, 3:6] = out[:, 3:6] @ R_world_obj.T
    return out


def action_chunks(actions: FloatArray, chunk: int) -> FloatArray:
    """(T, 7) → (T, chunk, 7): at step t the actions t … t + chunk − 1; past the end, no motion and the
    last gripper command (what the robot does once the skill is done)."""
    T = len(actions)
    tail = np.zeros((chunk - 1, ACTION_DIM))
    tail[:, 6] = actions[-1, 6]
    padded = np.concatenate([actions, tail])
    index = np.arange(T)[:, None] + np.arange(chunk)[None, :]
    out: FloatArray = padded[index]
    return out


def remaining_classes(T: int, chunk: int) -> npt.NDArray[np.int64]:
    """(T,) the class of the done head at each step: ``min(T − t, chunk) − 1``."""
    return (np.minimum(T - np.arange(T), chunk) - 1).astype(np.int64)


@dataclass(frozen=True)
class Normalizer:
    """Per-dimension mean and std of the state (10) and the object-frame action (7)."""

    state_mean: Float32Array
    state_std: Float32Array
    action_mean: Float32Array
    action_std: Float32Array

    STD_FLOOR = 1e-4

    @staticmethod
    def fit(state: Float32Array, action_obj: FloatArray) -> Normalizer:
        """From the training frames' states (N, 10) and object-frame actions (N, 7)."""
        floor = Normalizer.STD_FLOOR
        return Normalizer(
            state.mean(axis=0).astype(np.float32),
            np.maximum(state.std(axis=0), floor).astype(np.float32),
            action_obj.mean(axis=0).astype(np.float32),
            np.maximum(action_obj.std(axis=0), floor).astype(np.float32),
        )

    def to_dict(self) -> dict[str, list[float]]:
        """A JSON-able form (the checkpoint's ``normalizer``)."""
        return {
            k: [float(v) for v in getattr(self, k)]
            for k in ("state_mean", "state_std", "action_mean", "action_std")
        }

    @staticmethod
    def from_dict(d: dict[str, list[float]]) -> Normalizer:
        """The inverse of :meth:`to_dict`."""
        return Normalizer(
            *(
                np.asarray(d[k], dtype=np.float32)
                for k in ("state_mean", "state_std", "action_mean", "action_std")
            )
        )


@dataclass(frozen=True)
class Samples:
    """Every training frame, flattened over episodes.

    Attributes:
        images: (N, S, S, 3) uint8 wrist images shrunk to the encoder's side.
        foreground: (N, S, S) bool, the shrunk foreground (what erasing must not touch).
        state: (N, 10) float32 object-frame proprioception.
        targets: (N, chunk, 7) float64 object-frame action chunks.
        remaining: (N,) int64 classes of the done head.
        prompt: (N,) int64 each frame's index into ``prompts``.
        episode: (N,) int64 the episode each frame came from.
        prompts: per episode, its ``(instruction, skill)``.
    """

    images: ImageArray
    foreground: BoolArray
    state: Float32Array
    targets: FloatArray
    remaining: npt.NDArray[np.int64]
    prompt: npt.NDArray[np.int64]
    episode: npt.NDArray[np.int64]
    prompts: list[tuple[str, str]]

    def __len__(self) -> int:
        return len(self.state)

    def token_table(self, vocab: Vocabulary) -> npt.NDArray[np.int64]:
        """(len(prompts), L) the token ids of each prompt; ``table[prompt[i]]`` are frame i's."""
        if not self.prompts:
            return np.zeros((0, vocab.max_tokens), dtype=np.int64)
        return np.stack([vocab.encode(text, skill) for text, skill in self.prompts])


def build_samples(
    episodes: Iterable[tuple[int, EpisodeLike]], side: int, chunk: int, unmasked: bool = False
) -> Samples:
    """The training frames of ``(index, episode)`` pairs (the masked wrist image, or ``unmasked``); each
    episode is shrunk as it comes, so only the small images are held.

    Raises:
        ValueError: no episode was given, or an image does not shrink to ``side`` by whole blocks.
    """
    parts: dict[str, list[npt.NDArray[np.generic]]] = {
        k: [] for k in ("images", "foreground", "state", "targets", "remaining", "prompt", "episode")
    }
    prompts: list[tuple[str, str]] = []
    for index, ep in episodes:
        T = len(ep.action)
        actions = to_object_frame(ep.action, rotation_world_obj(ep.ee_pose_world, ep.state))
        parts["images"].append(shrink_image(ep.wrist_unmasked if unmasked else ep.wrist, side))
        parts["foreground"].append(shrink_mask(ep.foreground, side))
        parts["state"].append(np.asarray(ep.state, dtype=np.float32))
        parts["targets"].append(action_chunks(actions, chunk))
        parts["remaining"].append(remaining_classes(T, chunk))
        parts["prompt"].append(np.full(T, len(prompts), dtype=np.int64))
        parts["episode"].append(np.full(T, index, dtype=np.int64))
        prompts.append((ep.instruction, ep.skill))
    if not prompts:
        raise ValueError("no episodes")

    def joined(key: str, dtype: type[np.generic]) -> Any:
        return np.concatenate(parts[key]).astype(dtype, copy=False)

    return Samples(
        images=joined("images", np.uint8),
        foreground=joined("foreground", np.bool_),
        state=joined("state", np.float32),
        targets=joined("targets", np.float64),
        remaining=joined("remaining", np.int64),
        prompt=joined("prompt", np.int64),
        episode=joined("episode", np.int64),
        prompts=prompts,
    )
