"""Deployment masking: rectangles from segmentation bounding boxes, foreground drawn back on top."""

from __future__ import annotations

import numpy as np
import pytest

from runtime.interaction.masking import Box, mask_non_targets, object_boxes

NAMES: dict[int, str | None] = {0: None, 1: "bowl", 2: "plate", 3: "mug", 4: "plate"}


def _scene() -> tuple[np.ndarray, np.ndarray]:
    seg = np.zeros((40, 60), dtype=np.int32)
    seg[5:15, 10:20] = 1  # bowl
    seg[20:30, 30:50] = 2  # plate, first id
    seg[32:35, 52:55] = 4  # plate, second id (another link)
    seg[12:18, 16:26] = 3  # mug, overlapping the bowl's box
    rgb = np.full((40, 60, 3), 200, dtype=np.uint8)
    rgb[seg == 1] = (10, 20, 30)
    return rgb, seg


def test_boxes_cover_every_id_of_an_object() -> None:
    _, seg = _scene()
    boxes = object_boxes(seg, NAMES)
    assert boxes["plate"] == Box(30, 20, 25, 15)
    assert boxes["mug"] == Box(16, 12, 10, 6)
    assert set(boxes) == {"bowl", "plate", "mug"}


def test_invisible_object_has_no_box() -> None:
    seg = np.zeros((8, 8), dtype=np.int32)
    assert object_boxes(seg, {1: "ghost"}) == {}


def test_non_targets_are_black_rectangles_and_target_pixels_survive() -> None:
    rgb, seg = _scene()
    out = mask_non_targets(rgb, seg, NAMES, keep={"bowl"})
    assert np.all(out[20:35, 30:55] == 0)  # the plate's whole box, background inside it included
    assert np.all(out[12:18, 20:26] == 0)  # the mug box outside the bowl
    assert np.array_equal(out[seg == 1], rgb[seg == 1])  # the bowl is drawn back over the mug's box
    assert np.all(out[0:5] == 200)  # untouched background
    assert np.array_equal(rgb[0, 0], [200, 200, 200])  # the input is not modified


def test_foreground_mask_and_unmaskable_names_are_kept() -> None:
    rgb, seg = _scene()
    robot = np.zeros(seg.shape, dtype=bool)
    robot[25, 40] = True
    out = mask_non_targets(rgb, seg, NAMES, keep={"bowl"}, maskable={"plate"}, foreground=robot)
    assert np.all(out[seg == 3] == 200)  # the mug is not a maskable object here
    assert np.array_equal(out[25, 40], rgb[25, 40])
    assert out[24, 40].sum() == 0


def test_padding_grows_boxes_within_the_image() -> None:
    rgb, seg = _scene()
    out = mask_non_targets(rgb, seg, NAMES, keep={"bowl", "mug"}, pad_px=2)
    assert np.all(out[18:37, 28:57] == 0)
    assert out[17, 40].sum() > 0


def test_size_mismatch_is_refused() -> None:
    rgb, seg = _scene()
    with pytest.raises(ValueError, match="differ in size"):
        mask_non_targets(rgb[:10], seg, NAMES, keep=())
