"""The one definition of a recorded frame: its feature keys, shapes, dtypes and the state vector.

A frame is what a learned skill policy is trained on at one control step: the wrist image masked as
at deployment (and, for ablations, unmasked, with the foreground mask that masking keeps), the
end-effector pose in the reference object's frame with the gripper opening (the policy's
proprioception), the robot's own end-effector pose in the world, and the 7-D action the expert
applied (the action of :mod:`runtime.interaction.policy`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from runtime.interaction.policy import ACTION_DIM

WRIST_HW: tuple[int, int] = (128, 128)
"""The stored wrist image's (height, width) in pixels: the simulated wrist camera's own size."""

WRIST = "observation.images.wrist"
"""(H, W, 3) uint8 wrist RGB, every non-target object under a black rectangle (as at deployment)."""
WRIST_UNMASKED = "observation.images.wrist_unmasked"
"""(H, W, 3) uint8 wrist RGB as rendered (for the w/o-masking ablation)."""
FOREGROUND = "observation.foreground"
"""(H, W) uint8 0/1: the pixels masking keeps (robot and gripper, reference object, held object)."""
STATE = "observation.state"
"""(10,) float32 :func:`state_vector` of ``T_obj_ee`` and the gripper opening."""
EE_POSE_WORLD = "observation.ee_pose_world"
"""(9,) float32 :func:`pose9` of ``T_world_ee`` (the robot's own proprioception)."""
ACTION = "action"
"""(7,) float32 world-frame dpos_m (3), axis-angle drot_rad (3), gripper (-1 open, +1 close)."""
DONE = "next.done"
"""bool: the expert stopped after this frame's action (the last frame of an episode)."""

VIDEO_KEYS: tuple[str, ...] = (WRIST, WRIST_UNMASKED)
"""The features stored as mp4 videos."""

STATE_NAMES: list[str] = [
    "x_m",
    "y_m",
    "z_m",
    "r00",
    "r10",
    "r20",
    "r01",
    "r11",
    "r21",
    "gripper_m",
]
"""Names of :func:`state_vector`'s entries: position (m) in the reference frame, the first two columns
of the rotation matrix (column-major), the gripper opening (m)."""
POSE9_NAMES: list[str] = STATE_NAMES[:9]
ACTION_NAMES: list[str] = ["dx_m", "dy_m", "dz_m", "drx_rad", "dry_rad", "drz_rad", "gripper"]

Float32Array = npt.NDArray[np.float32]
FloatArray = npt.NDArray[np.float64]
ImageArray = npt.NDArray[np.uint8]
BoolArray = npt.NDArray[np.bool_]


def pose9(T: FloatArray) -> Float32Array:
    """A pose (4, 4) as position (3) and the 6-D rotation R[:, 0], R[:, 1] (6), float32 (9,)."""
    T = np.asarray(T, dtype=np.float64)
    if T.shape != (4, 4):
        raise ValueError(f"a pose is a (4, 4) matrix, got shape {T.shape}")
    return np.concatenate([T[:3, 3], T[:3, 0], T[:3, 1]]).astype(np.float32)


def state_vector(T_obj_ee: FloatArray, gripper_m: float) -> Float32Array:
    """The policy's proprioception (10,) float32: :func:`pose9` of ``T_obj_ee``, then the gripper (m)."""
    return np.concatenate([pose9(T_obj_ee), np.array([gripper_m], dtype=np.float32)]).astype(np.float32)


def pose_from9(v: npt.ArrayLike) -> FloatArray:
    """The pose (4, 4) of a :func:`pose9` vector; the rotation is re-orthonormalised (Gram-Schmidt)."""
    v = np.asarray(v, dtype=np.float64)
    a, b = v[3:6], v[6:9]
    x = a / np.linalg.norm(a)
    y = b - (x @ b) * x
    y = y / np.linalg.norm(y)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, y, np.cross(x, y), v[:3]
    return T


@dataclass(frozen=True)
class Frame:
    """One control step of a demonstration, before it is written.

    Attributes:
        wrist: (H, W, 3) uint8 masked wrist image.
        wrist_unmasked: (H, W, 3) uint8 wrist image as rendered.
        foreground: (H, W) bool, the pixels masking keeps.
        state: (10,) float32 :func:`state_vector`.
        ee_pose_world: (9,) float32 :func:`pose9` of ``T_world_ee``.
        action: (7,) float32 action applied after this observation.
    """

    wrist: ImageArray
    wrist_unmasked: ImageArray
    foreground: BoolArray
    state: Float32Array
    ee_pose_world: Float32Array
    action: Float32Array


def features(fps: int, video_info: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """The ``features`` entry of LeRobot's ``meta/info.json`` for lilo's frames.

    Args:
        fps: frames per second of the recording.
        video_info: the ``info`` of every video feature (codec, pixel format, …).
    """
    h, w = WRIST_HW

    def video() -> dict[str, Any]:
        return {
            "dtype": "video",
            "shape": [h, w, 3],
            "names": ["height", "width", "channels"],
            "info": {"video.fps": float(fps), "video.height": h, "video.width": w, **video_info},
        }

    def vector(n: int, names: list[str] | None, dtype: str = "float32") -> dict[str, Any]:
        return {"dtype": dtype, "shape": [n], "names": names}

    return {
        WRIST: video(),
        WRIST_UNMASKED: video(),
        FOREGROUND: {"dtype": "image", "shape": [h, w, 1], "names": ["height", "width", "channels"]},
        STATE: vector(len(STATE_NAMES), STATE_NAMES),
        EE_POSE_WORLD: vector(len(POSE9_NAMES), POSE9_NAMES),
        ACTION: vector(ACTION_DIM, ACTION_NAMES),
        DONE: vector(1, None, "bool"),
        "timestamp": vector(1, None),
        "frame_index": vector(1, None, "int64"),
        "episode_index": vector(1, None, "int64"),
        "index": vector(1, None, "int64"),
        "task_index": vector(1, None, "int64"),
    }
