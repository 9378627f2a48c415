"""The learned skill policy's network: a small convolutional encoder of the masked wrist image, the
object-frame proprioception and the instruction's tokens, answering a chunk of actions and how many of
them remain before the skill is done.

Everything is trained from scratch; the hyper-parameters live in :class:`PolicyConfig`, which the
checkpoint carries, so a checkpoint rebuilds its network with nothing else.
"""

from __future__ import annotations

import torch
from pydantic import BaseModel, ConfigDict, Field
from torch import nn

from runtime.interaction.policy import ACTION_DIM, CHUNK

STATE_DIM = 10
"""Proprioception: ``state_vector(T_obj_ee, gripper_m)`` (position 3, 6-D rotation, gripper 1)."""


class PolicyConfig(BaseModel):
    """The network's hyper-parameters (saved in, and rebuilt from, the checkpoint).

    Attributes:
        image_hw: the side in pixels of the square image the encoder reads (the stored wrist image
            is average-pooled down to it).
        channels: output channels of the four convolutions (strides 2, 2, 2, 1).
        token_dim: width of a token embedding; an instruction is the mean of its tokens' embeddings.
        hidden: width of the two hidden layers after the image, state and instruction features meet.
        chunk: actions per answered chunk.
        vocab_size: number of tokens of the checkpoint's vocabulary.
    """

    model_config = ConfigDict(frozen=True, extra="forbid")

    image_hw: int = Field(64, ge=16)
    channels: tuple[int, int, int, int] = (16, 32, 64, 64)
    token_dim: int = Field(32, ge=1)
    hidden: int = Field(256, ge=8)
    chunk: int = Field(CHUNK, ge=1)
    vocab_size: int = Field(2, ge=2)


class SpatialSoftmax(nn.Module):
    """Feature maps (B, C, H, W) → the expected image coordinates (x, y) of each map, (B, 2C) in [-1, 1]."""

    def forward(self, features: torch.Tensor) -> torch.Tensor:
        b, c, h, w = features.shape
        weights = torch.softmax(features.reshape(b, c, h * w), dim=-1).reshape(b, c, h, w)
        ys = torch.linspace(-1.0, 1.0, h, device=features.device)
        xs = torch.linspace(-1.0, 1.0, w, device=features.device)
        x = (weights.sum(dim=2) * xs).sum(dim=-1)
        y = (weights.sum(dim=3) * ys).sum(dim=-1)
        return torch.cat([x, y], dim=1)


def _conv(c_in: int, c_out: int, kernel: int, stride: int) -> nn.Sequential:
    return nn.Sequential(
        nn.Conv2d(c_in, c_out, kernel, stride=stride, padding=kernel // 2),
        nn.GroupNorm(max(1, c_out // 8), c_out),
        nn.ReLU(),
    )


class PolicyNet(nn.Module):
    """image (B, 3, S, S) in [0, 1], normalised state (B, 10), token ids (B, L) →
    normalised object-frame actions (B, chunk, 7) and remaining-step logits (B, chunk).

    Class ``k`` of the logits means ``k + 1`` actions of the demonstration remained at this step
    (the last class: ``chunk`` or more).
    """

    def __init__(self, config: PolicyConfig) -> None:
        super().__init__()
        self.config = config
        c1, c2, c3, c4 = config.channels
        self.encoder = nn.Sequential(
            _conv(3, c1, 5, 2), _conv(c1, c2, 3, 2), _conv(c2, c3, 3, 2), _conv(c3, c4, 3, 1)
        )
        self.keypoints = SpatialSoftmax()
        self.image_fc = nn.Sequential(nn.Linear(3 * c4, 128), nn.ReLU())
        self.state_fc = nn.Sequential(nn.Linear(STATE_DIM, 64), nn.ReLU())
        self.embed = nn.Embedding(config.vocab_size, config.token_dim, padding_idx=0)
        self.trunk = nn.Sequential(
            nn.Linear(128 + 64 + config.token_dim, config.hidden),
            nn.ReLU(),
            nn.Linear(config.hidden, config.hidden),
            nn.ReLU(),
        )
        self.action_head = nn.Linear(config.hidden, config.chunk * ACTION_DIM)
        self.remaining_head = nn.Linear(config.hidden, config.chunk)

    def forward(
        self, image: torch.Tensor, state: torch.Tensor, tokens: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor]:
        maps = self.encoder(image)
        pooled = maps.mean(dim=(2, 3))
        visual = self.image_fc(torch.cat([self.keypoints(maps), pooled], dim=1))
        present = (tokens != 0).unsqueeze(-1).float()
        text = (self.embed(tokens) * present).sum(dim=1) / present.sum(dim=1).clamp(min=1.0)
        h = self.trunk(torch.cat([visual, self.state_fc(state), text], dim=1))
        actions = self.action_head(h).reshape(-1, self.config.chunk, ACTION_DIM)
        return actions, self.remaining_head(h)
