"""The video recorder: the third-person and wrist views of a run, streamed to a GIF or MP4."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from runtime.errors import WorldUnavailable

if TYPE_CHECKING:
    from runtime.sim.world import SimWorld


class Recorder:
    """Writes the third-person and wrist views side by side to a GIF or MP4 as the world steps.

    Frames are taken every ``1 / fps`` seconds of simulated time and streamed to the file, so a long
    run does not hold its video in memory.
    """

    def __init__(self, path: Path, fps: float = 10.0, scale: int = 2) -> None:
        suffix = path.suffix.lower()
        if suffix not in (".gif", ".mp4"):
            raise WorldUnavailable(f"--record writes .gif or .mp4 files, not `{path.name}`")
        self.path = path
        self.fps = fps
        self.scale = scale
        self.frames = 0
        self._next_s = 0.0
        self._suffix = suffix
        self._writer: Any = self._open()  # an unwritable path fails now, before the run

    def _open(self) -> Any:
        """The GIF writer (imageio), or None for an MP4, whose OpenCV writer needs the first frame's
        size; either way the path is opened for writing now."""
        try:
            if self._suffix == ".gif":
                import imageio.v2 as imageio

                return imageio.get_writer(self.path, mode="I", duration=1000.0 / self.fps, loop=0)
            with open(self.path, "wb"):
                pass
            return None
        except (ImportError, ValueError, OSError) as e:
            raise WorldUnavailable(f"cannot write `{self.path}`: {e}") from e

    def _mp4(self, frame: Any) -> Any:
        """An OpenCV MP4 writer sized for ``frame`` (OpenCV is part of the install; no ffmpeg needed)."""
        import cv2

        height, width = frame.shape[:2]
        fourcc = cv2.VideoWriter.fourcc(*"mp4v")
        writer = cv2.VideoWriter(str(self.path), fourcc, self.fps, (width, height))
        if not writer.isOpened():
            raise WorldUnavailable(f"cannot write `{self.path}`: OpenCV could not open an MP4 writer")
        return writer

    def __call__(self, sim: SimWorld) -> None:
        if sim.simulated_time_s + 1e-9 < self._next_s:
            return
        self._next_s = sim.simulated_time_s + 1.0 / self.fps
        import cv2

        views = [sim.render("agentview").rgb, sim.render("wrist").rgb]
        frame = np.concatenate(views, axis=1)
        if self.scale > 1:
            frame = np.asarray(
                cv2.resize(frame, None, fx=self.scale, fy=self.scale, interpolation=cv2.INTER_NEAREST),
                dtype=np.uint8,
            )
        if self._suffix == ".mp4":
            if self._writer is None:
                self._writer = self._mp4(frame)
            self._writer.write(cv2.cvtColor(frame, cv2.COLOR_RGB2BGR))
        elif self._writer is not None:
            self._writer.append_data(frame)
        self.frames += 1

    def close(self) -> None:
        """Finish the file."""
        if self._writer is not None:
            if self._suffix == ".mp4":
                self._writer.release()
            else:
                self._writer.close()
            self._writer = None
