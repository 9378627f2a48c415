"""Frames of a ``--record`` recording (GIF or MP4) for the report: a few, evenly spaced, as JPEG bytes."""

from __future__ import annotations

import io
from dataclasses import dataclass
from pathlib import Path

from runtime.report.load import TraceError

MAX_WIDTH_PX = 640


@dataclass(frozen=True)
class Frame:
    """One frame: its index in the recording, its time in the recording's seconds, and JPEG bytes."""

    index: int
    time_s: float
    jpeg: bytes


def sample_frames(path: Path, count: int = 12) -> tuple[list[Frame], int]:
    """Up to ``count`` frames spread evenly over the recording, first and last included; returns them
    and the recording's frame count. A file that cannot be read is a :class:`TraceError`."""
    suffix = path.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise TraceError(str(path), 0, "a recording is a .gif or .mp4 file (as `lilo run --record` writes)")
    if not path.is_file():
        raise TraceError(str(path), 0, "cannot read the recording: no such file")
    return _gif(path, count) if suffix == ".gif" else _mp4(path, count)


def _picks(total: int, count: int) -> list[int]:
    if total <= count:
        return list(range(total))
    return sorted({round(i * (total - 1) / (count - 1)) for i in range(count)})


def _jpeg(image: object) -> bytes:
    from PIL import Image

    assert isinstance(image, Image.Image)
    rgb = image.convert("RGB")
    if rgb.width > MAX_WIDTH_PX:
        rgb = rgb.resize((MAX_WIDTH_PX, round(rgb.height * MAX_WIDTH_PX / rgb.width)))
    buf = io.BytesIO()
    rgb.save(buf, format="JPEG", quality=82)
    return buf.getvalue()


def _gif(path: Path, count: int) -> tuple[list[Frame], int]:
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(path) as gif:
            total = int(getattr(gif, "n_frames", 1))
            frame_s = float(gif.info.get("duration", 100)) / 1000.0  # Recorder writes a fixed rate
            out = []
            for index in _picks(total, count):
                gif.seek(index)
                out.append(Frame(index, index * frame_s, _jpeg(gif)))
    except (OSError, UnidentifiedImageError, EOFError, ValueError) as e:
        raise TraceError(str(path), 0, f"cannot read the recording: {e}") from None
    return out, total


def _mp4(path: Path, count: int) -> tuple[list[Frame], int]:
    import cv2
    from PIL import Image

    video = cv2.VideoCapture(str(path))
    try:
        if not video.isOpened():
            raise TraceError(str(path), 0, "cannot read the recording: OpenCV could not open it")
        total = int(video.get(cv2.CAP_PROP_FRAME_COUNT))
        fps = float(video.get(cv2.CAP_PROP_FPS)) or 10.0
        out = []
        for index in _picks(total, count):
            video.set(cv2.CAP_PROP_POS_FRAMES, index)
            ok, bgr = video.read()
            if ok:
                out.append(Frame(index, index / fps, _jpeg(Image.fromarray(bgr[:, :, ::-1]))))
    finally:
        video.release()
    if total and not out:
        raise TraceError(str(path), 0, "cannot read the recording: no frame decodes")
    return out, total
