"""Synthetic demonstrations for the learned-policy tests, written with the dataset's own DatasetWriter.

Each episode servos an end effector, in a reference frame turned by a random yaw, from a perturbed start
down to a grasp point (the scripted expert's delta actions: at most 12 mm a step, then the gripper
closes); the wrist image shows the reference object as a coloured disc whose place in the image follows
the end effector's offset from it, over a background of random grey squares (the distractors that
masking and erasing are about). Real frames, real actions: a policy can learn them.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from runtime.geometry import R_FACE_DOWN, make_pose, rot_z
from runtime.learned import features as F
from runtime.learned.checkpoint import Checkpoint
from runtime.learned.dataset import DatasetWriter
from runtime.learned.model import PolicyConfig, PolicyNet
from runtime.learned.samples import Normalizer
from runtime.learned.vocab import Vocabulary

H, W = F.WRIST_HW
STEP_M = 0.012
GRASP_M = np.array([0.0, 0.0, 0.02])
SKILLS = (("pick", "pick up the black bowl", "black_bowl"), ("pick", "pick up the red mug", "red_mug"))


def wrist_image(
    p_obj_ee: np.ndarray, rng: np.random.Generator, colour: tuple[int, int, int]
) -> tuple[np.ndarray, np.ndarray]:
    """(H, W, 3) unmasked image and (H, W) foreground of the disc seen from ``p_obj_ee``."""
    img = np.full((H, W, 3), 90, dtype=np.uint8)
    for _ in range(4):
        y, x = rng.integers(0, H - 16), rng.integers(0, W - 16)
        img[y : y + 16, x : x + 16] = rng.integers(30, 220)
    depth = max(float(p_obj_ee[2]), 0.02)
    cy = int(np.clip(H / 2 - 300 * p_obj_ee[1] * 0.1 / depth, 8, H - 8))
    cx = int(np.clip(W / 2 - 300 * p_obj_ee[0] * 0.1 / depth, 8, W - 8))
    radius = int(np.clip(2.0 / depth, 6, 40))
    yy, xx = np.mgrid[:H, :W]
    fg = (yy - cy) ** 2 + (xx - cx) ** 2 <= radius**2
    img[fg] = colour
    return img, fg


def episode(rng: np.random.Generator, colour: tuple[int, int, int]) -> list[F.Frame]:
    """One demonstration: servo from a perturbed start to the grasp point, then close for 4 steps."""
    T_world_obj = make_pose(rot_z(float(rng.uniform(-np.pi, np.pi))), [0.5, 0.1, 0.0])
    p = np.array([0.0, 0.0, 0.15]) + rng.normal(0.0, 0.03, size=3)
    R_obj_ee = R_FACE_DOWN
    frames: list[F.Frame] = []
    closing = 0
    while closing < 4 and len(frames) < 60:
        T_obj_ee = make_pose(R_obj_ee, p)
        T_world_ee = T_world_obj @ T_obj_ee
        delta = GRASP_M - p
        dp = delta if np.linalg.norm(delta) <= STEP_M else delta * (STEP_M / np.linalg.norm(delta))
        near = np.linalg.norm(delta) < 0.004
        gripper = 1.0 if near else -1.0
        closing += int(near)
        img, fg = wrist_image(p, rng, colour)
        masked = img.copy()
        masked[~fg] = 0
        action = np.concatenate([T_world_obj[:3, :3] @ dp, np.zeros(3), [gripper]]).astype(np.float32)
        frames.append(
            F.Frame(
                wrist=masked,
                wrist_unmasked=img,
                foreground=fg,
                state=F.state_vector(T_obj_ee, 0.08 if not near else 0.04),
                ee_pose_world=F.pose9(T_world_ee),
                action=action,
            )
        )
        p = p + dp
    return frames


def write_demos(root: Path, episodes: int, seed: int = 0) -> Path:
    """Write ``episodes`` synthetic demonstrations (alternating the two prompts) to ``root``."""
    rng = np.random.default_rng(seed)
    writer = DatasetWriter(root, fps=20)
    for k in range(episodes):
        skill, instruction, category = SKILLS[k % len(SKILLS)]
        colour = (200, 60, 40) if k % 2 == 0 else (40, 180, 90)
        writer.add_episode(episode(rng, colour), instruction=instruction, skill=skill, category=category)
    writer.finalize()
    return root


def tiny_checkpoint(remaining_bias: int | None = None) -> Checkpoint:
    """An untrained, seeded checkpoint of a small network (its done head fixed when asked)."""
    torch.manual_seed(0)
    vocab = Vocabulary.build(["pick up the black bowl", "put the black bowl on the plate"], ["pick", "place"])
    config = PolicyConfig(image_hw=32, channels=(8, 8, 8, 8), hidden=32, vocab_size=len(vocab))
    net = PolicyNet(config)
    if remaining_bias is not None:  # the done head then always says `remaining_bias + 1` actions remain
        with torch.no_grad():
            net.remaining_head.weight.zero_()
            net.remaining_head.bias.fill_(-10.0)
            net.remaining_head.bias[remaining_bias] = 10.0
    rng = np.random.default_rng(0)
    norm = Normalizer(
        rng.normal(size=10).astype(np.float32),
        rng.uniform(0.5, 1.5, size=10).astype(np.float32),
        rng.normal(0, 0.01, size=7).astype(np.float32),
        rng.uniform(0.005, 0.01, size=7).astype(np.float32),
    )
    return Checkpoint(config, vocab, norm, {k: v.clone() for k, v in net.state_dict().items()}, {"seed": 0})
