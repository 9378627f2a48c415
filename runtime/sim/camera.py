"""Cameras of the simulated world: a wrist camera fixed to the hand and a third-person ``agentview``.

Images come from pybullet's TinyRenderer (the only renderer in DIRECT mode), RGB plus a segmentation map
whose ids index the world's named objects.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pybullet as p
from numpy.typing import NDArray

from runtime.geometry import FloatArray as Array

CAMERAS: tuple[str, ...] = ("wrist", "agentview")

# The wrist camera sits on the hand (panda_hand frame: z towards the fingertips, y the closing axis),
# offset along hand x and looking down the fingers, so the fingertips show at the bottom of the image.
WRIST_EYE_IN_HAND_M = np.array([0.07, 0.0, 0.04])
WRIST_TARGET_IN_HAND_M = np.array([0.0, 0.0, 0.16])
AGENTVIEW_EYE_M = np.array([1.22, 0.0, 0.80])
AGENTVIEW_TARGET_M = np.array([0.42, 0.0, 0.0])


@dataclass(frozen=True)
class CameraConfig:
    """Image size and optics of both cameras.

    Attributes:
        width_px: Image width.
        height_px: Image height.
        wrist_fov_deg: Vertical field of view of the wrist camera.
        agentview_fov_deg: Vertical field of view of the third-person camera.
        near_m: Near clipping plane.
        far_m: Far clipping plane.
    """

    width_px: int = 128
    height_px: int = 128
    wrist_fov_deg: float = 75.0
    agentview_fov_deg: float = 60.0
    near_m: float = 0.01
    far_m: float = 4.0


@dataclass(frozen=True)
class RenderedView:
    """One rendered frame.

    Attributes:
        camera: ``wrist`` or ``agentview``.
        rgb: (H, W, 3) uint8.
        seg: (H, W) int32; 0 for nothing named (table, floor, background, robot), else ``k + 1`` for the
            world's ``object_names()[k]``.
        seg_names: seg id → object name (``None`` for 0).
        robot_mask: (H, W) bool, the robot's pixels (gripper and arm).
        depth_m: (H, W) float32 distance along the optical axis, metres.
        K: (3, 3) pinhole intrinsics in pixels.
        T_world_cam: (4, 4) camera pose, OpenCV convention (x right, y down, z forward).
    """

    camera: str
    rgb: NDArray[np.uint8]
    seg: NDArray[np.int32]
    seg_names: dict[int, str | None]
    robot_mask: NDArray[np.bool_]
    depth_m: NDArray[np.float32]
    K: Array
    T_world_cam: Array


def look_at(eye_m: Array, target_m: Array, up: Array) -> Array:
    """The OpenCV-convention camera pose (4, 4) at ``eye_m`` looking at ``target_m`` with ``up`` upwards."""
    z = target_m - eye_m
    z = z / np.linalg.norm(z)
    x = np.cross(z, up)
    x = x / np.linalg.norm(x)
    y = np.cross(z, x)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, y, z, eye_m
    return T


def intrinsics(cfg: CameraConfig, fov_deg: float) -> Array:
    """Pinhole intrinsics (3, 3) for the vertical field of view ``fov_deg``."""
    f = (cfg.height_px / 2.0) / np.tan(np.deg2rad(fov_deg) / 2.0)
    return np.array([[f, 0.0, cfg.width_px / 2.0], [0.0, f, cfg.height_px / 2.0], [0.0, 0.0, 1.0]])


def camera_pose(camera: str, T_world_hand: Array) -> Array:
    """The pose (4, 4, OpenCV) of ``camera`` given the hand pose ``T_world_hand`` (4, 4)."""
    if camera == "agentview":
        return look_at(AGENTVIEW_EYE_M, AGENTVIEW_TARGET_M, np.array([0.0, 0.0, 1.0]))
    if camera == "wrist":
        R, t = T_world_hand[:3, :3], T_world_hand[:3, 3]
        return look_at(
            R @ WRIST_EYE_IN_HAND_M + t, R @ WRIST_TARGET_IN_HAND_M + t, R @ np.array([1.0, 0.0, 0.0])
        )
    raise ValueError(f"unknown camera `{camera}` (cameras: {', '.join(CAMERAS)})")


def render(
    client_id: int,
    cfg: CameraConfig,
    camera: str,
    T_world_cam: Array,
    seg_lookup: dict[tuple[int, int], int],
    seg_names: dict[int, str | None],
    robot_id: int,
) -> RenderedView:
    """Render one frame with TinyRenderer (no shadows) and map pybullet's (body, link) ids to object ids.

    Args:
        client_id: The physics client.
        cfg: Image size and optics.
        camera: Which camera, for the field of view.
        T_world_cam: (4, 4) OpenCV-convention camera pose.
        seg_lookup: (body id, link index) → seg id; a body listed with link ``-2`` matches all its links.
        seg_names: seg id → object name, passed through into the view.
        robot_id: The robot's body id, for ``robot_mask``.
    """
    fov = cfg.wrist_fov_deg if camera == "wrist" else cfg.agentview_fov_deg
    eye = T_world_cam[:3, 3]
    view = p.computeViewMatrix(
        list(eye), list(eye + T_world_cam[:3, 2]), list(-T_world_cam[:3, 1]), physicsClientId=client_id
    )
    proj = p.computeProjectionMatrixFOV(
        fov, cfg.width_px / cfg.height_px, cfg.near_m, cfg.far_m, physicsClientId=client_id
    )
    _, _, rgba, depth, raw = p.getCameraImage(
        cfg.width_px,
        cfg.height_px,
        view,
        proj,
        shadow=0,
        renderer=p.ER_TINY_RENDERER,
        flags=p.ER_SEGMENTATION_MASK_OBJECT_AND_LINKINDEX,
        physicsClientId=client_id,
    )
    h, w = cfg.height_px, cfg.width_px
    rgb = np.ascontiguousarray(np.asarray(rgba, dtype=np.uint8).reshape(h, w, 4)[:, :, :3])
    raw_ids = np.asarray(raw, dtype=np.int64).reshape(h, w)
    body = np.where(raw_ids >= 0, raw_ids & ((1 << 24) - 1), -1)
    link = np.where(raw_ids >= 0, (raw_ids >> 24) - 1, -3)
    seg = np.zeros((h, w), dtype=np.int32)
    for (b, lk), sid in seg_lookup.items():
        hit = (body == b) if lk == -2 else ((body == b) & (link == lk))
        seg[hit] = sid
    zbuf = np.asarray(depth, dtype=np.float32).reshape(h, w)
    near, far = cfg.near_m, cfg.far_m
    depth_m = (far * near / (far - (far - near) * zbuf)).astype(np.float32)
    return RenderedView(
        camera=camera,
        rgb=rgb,
        seg=seg,
        seg_names=dict(seg_names),
        robot_mask=np.asarray(body == robot_id),
        depth_m=depth_m,
        K=intrinsics(cfg, fov),
        T_world_cam=T_world_cam,
    )
