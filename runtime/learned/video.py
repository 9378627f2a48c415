"""mp4 encoding and decoding of RGB frame streams with the ffmpeg binary that imageio-ffmpeg ships.

The codec is H.264 (libx264) in yuv420p, what LeRobot's and openpi's stock readers (PyAV, torchvision,
decord) decode. The loss: chroma is halved in each direction (4:2:0) and the constant-rate factor
:data:`CRF` quantises the rest; at 128 × 128 the mean absolute error per channel is about 1–2 of 255
on rendered scenes, larger at sharp colour edges (the border of a masking rectangle).
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path
from typing import Any

import imageio_ffmpeg
import numpy as np
import numpy.typing as npt

CRF = 14
"""libx264 constant-rate factor: lower is better quality (0 lossless in luma, 23 ffmpeg's default)."""
CODEC_INFO: dict[str, Any] = {
    "video.codec": "h264",
    "video.pix_fmt": "yuv420p",
    "video.is_depth_map": False,
    "video.channels": 3,
    "has_audio": False,
}
"""The ``info`` of a video feature in LeRobot's ``meta/info.json``."""

ImageArray = npt.NDArray[np.uint8]


class VideoError(Exception):
    """A video could not be written or read (the message names the file)."""


def _ffmpeg(args: list[str], data: bytes | None, path: Path) -> subprocess.CompletedProcess[bytes]:
    try:
        return subprocess.run(
            [imageio_ffmpeg.get_ffmpeg_exe(), "-hide_banner", "-nostdin", *args],
            input=data,
            capture_output=True,
            check=False,
        )
    except OSError as e:
        raise VideoError(f"{path}: ffmpeg could not run ({e})") from None


def _last_line(stderr: bytes) -> str:
    lines = [ln for ln in stderr.decode(errors="replace").splitlines() if ln.strip()]
    return lines[-1].strip() if lines else "no message"


def write_mp4(path: Path, frames: ImageArray, fps: int) -> None:
    """Encode (T, H, W, 3) uint8 frames (H and W even) into an mp4 file at ``path``."""
    if frames.ndim != 4 or frames.shape[3] != 3 or frames.dtype != np.uint8:
        raise ValueError(f"frames must be (T, H, W, 3) uint8, got {frames.shape} {frames.dtype}")
    _, h, w, _ = frames.shape
    args = ["-y", "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{w}x{h}", "-r", str(fps), "-i", "-"]
    args += ["-an", "-c:v", "libx264", "-pix_fmt", "yuv420p", "-crf", str(CRF), "-preset", "fast"]
    done = _ffmpeg([*args, "-loglevel", "error", str(path)], np.ascontiguousarray(frames).tobytes(), path)
    if done.returncode != 0:
        raise VideoError(f"{path}: ffmpeg could not encode ({_last_line(done.stderr)})")


_SIZE = re.compile(rb"Video: .*?, (\d+)x(\d+)")


def read_mp4(path: Path) -> ImageArray:
    """Decode every frame of an mp4 file into (T, H, W, 3) uint8."""
    if not path.is_file():
        raise VideoError(f"{path}: missing")
    done = _ffmpeg(["-i", str(path), "-f", "rawvideo", "-pix_fmt", "rgb24", "-"], None, path)
    size = _SIZE.search(done.stderr)
    if done.returncode != 0 or size is None:
        raise VideoError(f"{path}: not a readable video ({_last_line(done.stderr)})")
    w, h = int(size.group(1)), int(size.group(2))
    if not done.stdout or len(done.stdout) % (h * w * 3):
        raise VideoError(f"{path}: decoded {len(done.stdout)} bytes, not whole {w}x{h} frames")
    return np.frombuffer(done.stdout, dtype=np.uint8).reshape(-1, h, w, 3).copy()
