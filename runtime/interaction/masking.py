"""Deployment masking (LiLo-VLA): every non-target object in the wrist image under a black rectangle.

The rectangle of an object is the axis-aligned bounding box of its pixels in the segmentation image
(``cv2.boundingRect``). Foreground pixels (the reference object, the held object, the robot) are drawn
back on top, so a distractor's rectangle never hides the object the skill acts on.
"""

from __future__ import annotations

from collections.abc import Collection, Mapping
from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

ImageArray = npt.NDArray[np.uint8]
SegArray = npt.NDArray[np.int32]
BoolArray = npt.NDArray[np.bool_]


@dataclass(frozen=True)
class Box:
    """A pixel rectangle: top-left corner (x, y), width and height, as ``cv2.boundingRect`` gives it."""

    x: int
    y: int
    w: int
    h: int

    @property
    def area_px(self) -> int:
        """The rectangle's area in pixels."""
        return self.w * self.h


def object_boxes(seg: SegArray, seg_names: Mapping[int, str | None]) -> dict[str, Box]:
    """The bounding box of every named object visible in a segmentation image.

    Args:
        seg: (H, W) int32 segmentation image, one id per pixel.
        seg_names: segmentation id → object name (None for unnamed pixels: table, robot, background);
            several ids may name one object.

    Returns:
        Object name → the box around all of its pixels; objects with no visible pixel are absent.
    """
    ids_by_name: dict[str, list[int]] = {}
    for seg_id, name in seg_names.items():
        if name is not None:
            ids_by_name.setdefault(name, []).append(seg_id)
    boxes: dict[str, Box] = {}
    present = set(np.unique(seg).tolist())
    for name, ids in ids_by_name.items():
        visible = [i for i in ids if i in present]
        if not visible:
            continue
        mask = np.isin(seg, visible).astype(np.uint8)
        x, y, w, h = cv2.boundingRect(mask)
        boxes[name] = Box(int(x), int(y), int(w), int(h))
    return boxes


def pixels_of(seg: SegArray, seg_names: Mapping[int, str | None], names: Collection[str]) -> BoolArray:
    """The (H, W) boolean mask of the pixels that belong to any of the named objects."""
    ids = [seg_id for seg_id, name in seg_names.items() if name in names]
    out: BoolArray = np.isin(seg, ids)
    return out


def mask_non_targets(
    rgb: ImageArray,
    seg: SegArray,
    seg_names: Mapping[int, str | None],
    keep: Collection[str],
    *,
    maskable: Collection[str] | None = None,
    foreground: BoolArray | None = None,
    pad_px: int = 0,
) -> ImageArray:
    """Cover every non-target object of a wrist image with a black rectangle from its bounding box.

    Args:
        rgb: (H, W, 3) uint8 image; it is not modified.
        seg: (H, W) int32 segmentation image aligned with ``rgb``.
        seg_names: segmentation id → object name.
        keep: the objects left visible (the reference object and the held object).
        maskable: the names that count as objects (the scene's objects); default every name in
            ``seg_names``. Names outside it (the table, the robot) are never masked.
        foreground: optional (H, W) mask of further pixels drawn back on top (the gripper).
        pad_px: grow every rectangle by this many pixels on each side.

    Returns:
        A new (H, W, 3) uint8 image.
    """
    if rgb.shape[:2] != seg.shape:
        raise ValueError(f"image {rgb.shape[:2]} and segmentation {seg.shape} differ in size")
    out = rgb.copy()
    height, width = seg.shape
    candidates = {n for n in seg_names.values() if n is not None} if maskable is None else set(maskable)
    for name, box in object_boxes(seg, seg_names).items():
        if name in keep or name not in candidates:
            continue
        x0, y0 = max(box.x - pad_px, 0), max(box.y - pad_px, 0)
        x1, y1 = min(box.x + box.w + pad_px, width), min(box.y + box.h + pad_px, height)
        out[y0:y1, x0:x1] = 0
    shown = pixels_of(seg, seg_names, keep)
    if foreground is not None:
        shown |= foreground
    out[shown] = rgb[shown]
    return out
