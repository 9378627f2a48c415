"""The LeRobot v2.1 dataset layout on disk: paths, the metadata files, frame columns and statistics.

::

    meta/info.json              codebase_version, fps, features, counts, path templates, splits
    meta/episodes.jsonl         {"episode_index", "tasks": [instruction], "length", "skill", "category"}
    meta/tasks.jsonl            {"task_index", "task"}
    meta/episodes_stats.jsonl   {"episode_index", "stats": {feature: {min, max, mean, std, count}}}
    meta/stats.json             the statistics over all episodes (LeRobot v2.0's file, openpi reads it)
    data/chunk-000/episode_000000.parquet
    videos/chunk-000/observation.images.wrist/episode_000000.mp4

``episodes.jsonl`` is the commit record: an episode exists when its line is there, and every other
file of an episode is in place before its line is written.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from lilo_dsl.errors import LiloError

CODEBASE_VERSION = "v2.1"
CHUNKS_SIZE = 1000
DATA_PATH = "data/chunk-{episode_chunk:03d}/episode_{episode_index:06d}.parquet"
VIDEO_PATH = "videos/chunk-{episode_chunk:03d}/{video_key}/episode_{episode_index:06d}.mp4"
INFO = "meta/info.json"
EPISODES = "meta/episodes.jsonl"
TASKS = "meta/tasks.jsonl"
EPISODES_STATS = "meta/episodes_stats.jsonl"
STATS = "meta/stats.json"
STAGING = ".staging"
"""The directory (under the root) an episode is written into before it is moved into place."""

Stats = dict[str, dict[str, npt.NDArray[np.float64]]]
"""feature → {"min", "max", "mean", "std", "count"} arrays (per dimension; per channel for images)."""


class DatasetError(LiloError):
    """A dataset directory is missing, malformed or inconsistent; the message names the file."""


def data_path(root: Path, episode: int, chunks_size: int = CHUNKS_SIZE) -> Path:
    """The parquet file of an episode."""
    return root / DATA_PATH.format(episode_chunk=episode // chunks_size, episode_index=episode)


def video_path(root: Path, episode: int, key: str, chunks_size: int = CHUNKS_SIZE) -> Path:
    """The mp4 file of an episode's video feature ``key``."""
    return root / VIDEO_PATH.format(
        episode_chunk=episode // chunks_size, video_key=key, episode_index=episode
    )


def write_atomic(path: Path, text: str) -> None:
    """Write a file through a temporary sibling and a rename, so that a reader never sees half of it."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def read_json(path: Path) -> Any:
    """A JSON file's content; a missing or malformed file is a :class:`DatasetError` naming it."""
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise DatasetError(f"{path}: missing") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise DatasetError(f"{path}: not JSON ({e})") from None


def read_jsonl(path: Path, *, drop_partial_last: bool = False) -> list[dict[str, Any]]:
    """The objects of a JSON-lines file.

    Args:
        path: the file.
        drop_partial_last: ignore a last line without its newline (the line a killed writer left
            half written) instead of reporting it.

    Raises:
        DatasetError: the file is missing, or a line is not a JSON object (with its line number).
    """
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise DatasetError(f"{path}: missing") from None
    except (OSError, UnicodeDecodeError) as e:
        raise DatasetError(f"{path}: unreadable ({e})") from None
    lines = text.split("\n")
    if drop_partial_last:
        lines = lines[:-1]  # "" after a final newline, else the unfinished line
    out = []
    for n, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            obj = json.loads(line)
        except json.JSONDecodeError as e:
            raise DatasetError(f"{path}:{n}: not JSON ({e.msg})") from None
        if not isinstance(obj, dict):
            raise DatasetError(f"{path}:{n}: not a JSON object")
        out.append(obj)
    return out


def jsonl(rows: list[dict[str, Any]]) -> str:
    """JSON-lines text, one object a line, each line ended."""
    return "".join(json.dumps(r) + "\n" for r in rows)


def episode_stats(columns: dict[str, npt.NDArray[Any]], images: dict[str, npt.NDArray[np.uint8]]) -> Stats:
    """Statistics of one episode, as LeRobot v2.1 computes them.

    Args:
        columns: feature → (T, D) or (T,) numeric values.
        images: feature → (T, H, W, C) uint8; their statistics are per channel, of values scaled to
            [0, 1], shaped (C, 1, 1).
    """
    out: Stats = {}
    for key, v in columns.items():
        x = np.asarray(v, dtype=np.float64)
        x = x.reshape(len(x), -1)
        out[key] = {
            "min": x.min(axis=0),
            "max": x.max(axis=0),
            "mean": x.mean(axis=0),
            "std": x.std(axis=0),
            "count": np.array([len(x)], dtype=np.float64),
        }
    for key, img in images.items():
        x = img.reshape(-1, img.shape[-1]).astype(np.float64) / 255.0
        per = {
            "min": x.min(axis=0),
            "max": x.max(axis=0),
            "mean": x.mean(axis=0),
            "std": x.std(axis=0),
        }
        out[key] = {k: a.reshape(-1, 1, 1) for k, a in per.items()}
        out[key]["count"] = np.array([len(img)], dtype=np.float64)
    return out


def aggregate(parts: list[Stats]) -> Stats:
    """The statistics over several episodes: count-weighted means, pooled variances, extremes."""
    out: Stats = {}
    for key in parts[0] if parts else {}:
        ss = [p[key] for p in parts if key in p]
        w = np.array([float(s["count"].reshape(-1)[0]) for s in ss])
        shape = (len(ss), *ss[0]["mean"].shape)
        means = np.stack([s["mean"] for s in ss]).reshape(shape)
        var = np.stack([s["std"] ** 2 for s in ss]).reshape(shape)
        wb = w.reshape(-1, *([1] * (len(shape) - 1)))
        mean = (wb * means).sum(axis=0) / w.sum()
        pooled = (wb * (var + (means - mean) ** 2)).sum(axis=0) / w.sum()
        out[key] = {
            "min": np.min(np.stack([s["min"] for s in ss]), axis=0),
            "max": np.max(np.stack([s["max"] for s in ss]), axis=0),
            "mean": mean,
            "std": np.sqrt(pooled),
            "count": np.array([w.sum()]),
        }
    return out


def stats_to_json(stats: Stats) -> dict[str, dict[str, Any]]:
    """Statistics as JSON-ready nested lists."""
    return {k: {n: a.tolist() for n, a in s.items()} for k, s in stats.items()}


def stats_from_json(obj: Any, where: str) -> Stats:
    """Statistics read back from JSON; ``where`` names the file (and line) in an error."""
    if not isinstance(obj, dict):
        raise DatasetError(f"{where}: statistics are not an object")
    out: Stats = {}
    for key, s in obj.items():
        try:
            out[key] = {n: np.asarray(s[n], dtype=np.float64) for n in ("min", "max", "mean", "std", "count")}
        except (KeyError, TypeError, ValueError) as e:
            raise DatasetError(f"{where}: statistics of `{key}` are malformed ({e})") from None
    return out
