"""`lilo prompt --image`: the third-person view with each scene object's name marked where it is seen."""

from __future__ import annotations

from pathlib import Path

import imageio.v2 as imageio
import numpy as np
import pytest

from lilo_dsl.cli import main
from runtime.scene_image import mark_names

ROOT = Path(__file__).resolve().parents[2]


def test_names_are_written_over_their_objects_only() -> None:
    rgb = np.zeros((120, 160, 3), np.uint8)
    seg = np.zeros((120, 160), np.int32)
    seg[40:60, 20:50] = 1
    seg[80:100, 100:140] = 2
    drawn = mark_names(rgb, seg, {0: None, 1: "plate_1", 2: "distractor_1"}, {"plate_1"})
    assert drawn == ["plate_1"]
    assert rgb[30:60, 0:80].any() and not rgb[70:120, 90:160].any()


@pytest.mark.sim
def test_prompt_image_marks_every_visible_object(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "scene.png"
    scene = ROOT / "tasks" / "scenes" / "two_mugs.yaml"
    assert main(["prompt", "--scene", str(scene), "--task", "x", "--image", str(out)]) == 0
    text = capsys.readouterr().out
    image = imageio.imread(out)
    assert image.shape[2] == 3 and image.shape[0] >= 256
    assert "plate_1" in text.splitlines()[-1] and "distractor" not in text.splitlines()[-1]
