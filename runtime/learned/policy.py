"""The learned skill policy behind the :class:`~runtime.interaction.policy.SkillPolicy` protocol
(``--policy learned[:PATH]``).

What it reads of an :class:`~runtime.interaction.policy.Observation`, and nothing else: the wrist image
(masked, as the runner gives it), ``T_obj_ee`` and the gripper opening (the proprioception it was trained
on), the instruction and the skill's name (its tokens), and the robot's own pose ``T_world_ee`` only to
turn its object-frame actions into the world-frame actions the robot executes
(``R_world_obj = R_world_ee · R_obj_ee^T``). It never reads ``extras`` (the scripted expert's privileged
state) or the category field.

Done: the network's done head says how many actions of the demonstration remained at this step; when
that is fewer than a chunk, the policy answers only those, and the next call answers the empty chunk
(done). A policy whose head never says so runs out the executor's step budget and the step fails.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import torch

from lilo_dsl.errors import LiloError
from runtime.interaction.policy import ACTION_DIM, FloatArray, ImageArray, Observation

from .checkpoint import Checkpoint, CheckpointError, load_checkpoint
from .features import state_vector
from .samples import shrink_image, to_world_frame

SHIPPED = Path(__file__).parent / "checkpoints" / "lilo-wrist-v1.pt"
"""The checkpoint ``--policy learned`` loads (package data; ``docs/learned.md`` says how it was made)."""


class ObservationError(LiloError):
    """The learned policy was given an observation it cannot act on (no wrist image, no robot pose)."""


def checkpoint_path(spec: str) -> Path:
    """The checkpoint of a ``--policy`` name: ``learned`` → the shipped one, ``learned:PATH`` → PATH.

    Raises:
        CheckpointError: the name is not ``learned`` or ``learned:PATH`` with a non-empty PATH.
    """
    if spec == "learned":
        return SHIPPED
    name, sep, path = spec.partition(":")
    if name != "learned" or not sep or not path:
        raise CheckpointError(f"--policy {spec!r}: expected `learned` or `learned:PATH`")
    return Path(path).expanduser()


class LearnedPolicy:
    """A trained :class:`~runtime.learned.model.PolicyNet` as a skill policy: one forward pass per chunk."""

    def __init__(self, checkpoint: Checkpoint, name: str = "learned") -> None:
        self.checkpoint = checkpoint
        self.name = name
        self._net = checkpoint.network()
        self._side = checkpoint.config.image_hw
        self._done = False

    @staticmethod
    def load(spec: str) -> LearnedPolicy:
        """The policy of a ``--policy learned[:PATH]`` name.

        Raises:
            CheckpointError: a bad name, or a checkpoint file missing, unreadable or malformed.
        """
        return LearnedPolicy(load_checkpoint(checkpoint_path(spec)), spec)

    def reset(self, instruction: str) -> None:
        """Begin a skill execution (the policy keeps no state but whether it said done)."""
        self._done = False

    def _image(self, rgb: ImageArray) -> torch.Tensor:
        h, w = rgb.shape[:2]
        small: ImageArray = (
            shrink_image(rgb, self._side)
            if h % self._side == 0 and w % self._side == 0
            else np.asarray(cv2.resize(rgb, (self._side, self._side), interpolation=cv2.INTER_AREA))
        )
        return torch.from_numpy(np.ascontiguousarray(small)).permute(2, 0, 1).float().div_(255.0)[None]

    def act(self, observation: Observation) -> FloatArray:
        """The next world-frame chunk (H <= chunk, 7); (0, 7) once the done head has said so.

        Raises:
            ObservationError: the observation has no wrist image (``NO_IMAGE``: a world that does not
                render) or no ``T_world_ee``.
        """
        rgb = observation.wrist_rgb
        if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.shape[0] == 0 or rgb.shape[1] == 0:
            raise ObservationError(
                f"the learned policy needs the (H, W, 3) wrist image; this observation has shape {rgb.shape} "
                "(an observation built without rendering: run it in a world that renders the wrist camera)"
            )
        if observation.T_world_ee is None:
            raise ObservationError(
                "the learned policy needs the robot's pose T_world_ee for world-frame actions"
            )
        if self._done:
            return np.zeros((0, ACTION_DIM))
        norm = self.checkpoint.normalizer
        state = (state_vector(observation.T_obj_ee, observation.gripper) - norm.state_mean) / norm.state_std
        tokens = self.checkpoint.vocab.encode(observation.instruction, observation.skill)
        with torch.no_grad():
            actions, logits = self._net(
                self._image(rgb), torch.from_numpy(state).float()[None], torch.from_numpy(tokens)[None]
            )
        chunk_obj = actions[0].double().numpy() * norm.action_std + norm.action_mean
        R_world_obj = observation.T_world_ee[:3, :3] @ observation.T_obj_ee[:3, :3].T
        chunk = to_world_frame(chunk_obj, R_world_obj)
        chunk[:, 6] = np.clip(chunk[:, 6], -1.0, 1.0)
        remaining = int(torch.argmax(logits[0]).item()) + 1
        if remaining < len(chunk):
            self._done = True
            return chunk[:remaining]
        return chunk


def learned_policy(spec: str) -> LearnedPolicy:
    """:meth:`LearnedPolicy.load`, for factories that name a callable."""
    return LearnedPolicy.load(spec)


__all__ = [
    "SHIPPED",
    "CheckpointError",
    "LearnedPolicy",
    "ObservationError",
    "checkpoint_path",
    "learned_policy",
]
