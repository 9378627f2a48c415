"""The run recorder (runtime/embodied/recorder.py): both camera views side by side, per frame, to a GIF
or an MP4; an unwritable path refused before the run."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest


class _Frames:
    """What a Recorder reads of a world: the simulated time and the two cameras' images."""

    def __init__(self) -> None:
        self.simulated_time_s = 0.0

    def render(self, camera: str) -> Any:
        shade = 60 if camera == "agentview" else 200
        rgb = np.full((24, 32, 3), shade, dtype=np.uint8)
        rgb[:, :4] = (255, 0, 0)  # a red band on the left: the channel order must survive
        rgb[0, 8 + round(self.simulated_time_s * 10)] = 0  # every frame differs (GIFs merge repeats)
        return type("View", (), {"rgb": rgb})()


@pytest.mark.parametrize("suffix", [".gif", ".mp4"])
def test_the_recorder_writes_both_views_side_by_side(tmp_path: Path, suffix: str) -> None:
    import cv2
    import imageio.v3 as iio

    from runtime.embodied import Recorder

    out = tmp_path / f"run{suffix}"
    recorder = Recorder(out, fps=10.0, scale=2)
    world = _Frames()
    for k in range(5):
        world.simulated_time_s = 0.1 * k
        recorder(world)  # type: ignore[arg-type]
    recorder.close()
    assert recorder.frames == 5 and out.stat().st_size > 0
    if suffix == ".gif":
        frames = iio.imread(out, index=None)
        assert frames.shape[:3] == (5, 48, 128)
        first = frames[0]
    else:
        video = cv2.VideoCapture(str(out))
        ok, bgr = video.read()
        assert ok and bgr.shape[:2] == (48, 128)
        count = 1 + sum(1 for _ in iter(lambda: video.read()[0], False))
        assert count == 5
        first = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
    assert first[24, 2, 0] > 200 and first[24, 2, 2] < 60  # red stays red
    assert abs(int(first[24, 40, 1]) - 60) < 20 and abs(int(first[24, 100, 1]) - 200) < 20


def test_the_recorder_refuses_an_unwritable_path_before_the_run(tmp_path: Path) -> None:
    from runtime.embodied import Recorder
    from runtime.worlds import WorldUnavailable

    with pytest.raises(WorldUnavailable, match="cannot write"):
        Recorder(tmp_path / "missing" / "run.mp4")
