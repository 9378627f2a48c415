"""A picture of a scene for VLM planners: the third-person camera's view with each object's name marked
where the object is seen (``lilo prompt --image PNG``, registered through the ``lilo.scene_image``
entry point so that the language never imports the runtime)."""

from __future__ import annotations

from pathlib import Path

import cv2
import imageio.v2 as imageio
import numpy as np
from numpy.typing import NDArray

from lilo_dsl.scene import load_scene

from .sim.camera import CameraConfig
from .sim.world import SimWorld


def mark_names(
    rgb: NDArray[np.uint8], seg: NDArray[np.int32], names: dict[int, str | None], keep: set[str]
) -> list[str]:
    """Write each object's name at the middle of its visible pixels (in place); the names drawn.

    Args:
        rgb: (H, W, 3) uint8 image, drawn on.
        seg: (H, W) segmentation, ``names[id]`` the object of each id (None: nothing named).
        names: segmentation id → object name.
        keep: the names to mark (the scene manifest's objects: distractors have no name a program uses).
    """
    drawn = []
    h, w = seg.shape
    for k, name in sorted(names.items()):
        if name is None or name not in keep:
            continue
        ys, xs = np.nonzero(seg == k)
        if len(xs) == 0:
            continue
        x, y = int(np.median(xs)), int(np.median(ys))
        scale = max(0.35, w / 1200)
        (tw, th), _ = cv2.getTextSize(name, cv2.FONT_HERSHEY_SIMPLEX, scale, 1)
        tx = min(max(2, x - tw // 2), max(2, w - tw - 2))
        ty = min(max(th + 2, y - 6), h - 2)
        cv2.circle(rgb, (x, y), 3, (255, 255, 0), -1)
        cv2.putText(rgb, name, (tx, ty), cv2.FONT_HERSHEY_SIMPLEX, scale, (0, 0, 0), 3, cv2.LINE_AA)
        cv2.putText(rgb, name, (tx, ty), cv2.FONT_HERSHEY_SIMPLEX, scale, (255, 255, 255), 1, cv2.LINE_AA)
        drawn.append(name)
    return drawn


def render_scene_labels(scene: Path, out: Path, *, size_px: int = 512, seed: int = 0) -> list[str]:
    """Render ``scene`` (a manifest) from ``agentview`` at layout ``seed``, mark the names, write ``out``
    (PNG); the names marked (an object the camera does not see is not marked)."""
    with SimWorld.from_manifest(scene, seed=seed, camera=CameraConfig(size_px, size_px)) as world:
        view = world.render("agentview")
    rgb = np.ascontiguousarray(view.rgb.copy())
    drawn = mark_names(rgb, view.seg, view.seg_names, set(load_scene(scene).objects))
    imageio.imwrite(out, rgb)
    return drawn
