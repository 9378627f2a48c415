"""Write demonstrations as a LeRobot v2.1 dataset, one episode at a time, resumably.

An episode is written into ``.staging/`` first (its parquet file and its videos), moved into place,
and committed by its line in ``meta/episodes.jsonl``; ``meta/info.json`` and ``meta/stats.json`` are
rewritten (atomically) after every episode. Reopening a directory appends to it: what a killed run
left (the staging directory, files of an episode that was never committed, a half-written last line)
is discarded, and the committed episodes are kept as they are.
"""

from __future__ import annotations

import json
import os
import shutil
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from . import features as F
from .layout import (
    CHUNKS_SIZE,
    CODEBASE_VERSION,
    DATA_PATH,
    EPISODES,
    EPISODES_STATS,
    INFO,
    STAGING,
    STATS,
    TASKS,
    VIDEO_PATH,
    DatasetError,
    aggregate,
    data_path,
    episode_stats,
    jsonl,
    read_json,
    read_jsonl,
    stats_from_json,
    stats_to_json,
    video_path,
    write_atomic,
)
from .video import CODEC_INFO, write_mp4

ROBOT_TYPE = "panda"

_HF_FEATURES: dict[str, Any] = {
    F.FOREGROUND: {"_type": "Image"},
    F.STATE: {"feature": {"dtype": "float32", "_type": "Value"}, "length": 10, "_type": "Sequence"},
    F.EE_POSE_WORLD: {"feature": {"dtype": "float32", "_type": "Value"}, "length": 9, "_type": "Sequence"},
    F.ACTION: {"feature": {"dtype": "float32", "_type": "Value"}, "length": 7, "_type": "Sequence"},
    F.DONE: {"dtype": "bool", "_type": "Value"},
    "timestamp": {"dtype": "float32", "_type": "Value"},
    "frame_index": {"dtype": "int64", "_type": "Value"},
    "episode_index": {"dtype": "int64", "_type": "Value"},
    "index": {"dtype": "int64", "_type": "Value"},
    "task_index": {"dtype": "int64", "_type": "Value"},
}
"""The Hugging Face ``datasets`` features of the parquet columns, stored in the file's schema metadata
(LeRobot loads the parquet files with ``datasets``, which decodes the PNG column as an image by it)."""


def png(mask: np.ndarray) -> bytes:
    """A foreground mask (H, W) bool as an 8-bit greyscale PNG, 0 or 255 (LeRobot's ÷255 gives 0/1)."""
    ok, buf = cv2.imencode(".png", np.where(mask, 255, 0).astype(np.uint8))
    if not ok:
        raise ValueError("cv2 could not encode a PNG")
    return bytes(buf)


class DatasetWriter:
    """Appends episodes to a LeRobot v2.1 dataset directory (created when absent).

    Args:
        root: the dataset directory; an existing dataset is reopened and appended to.
        fps: frames per second of the recording (an existing dataset's must match).
        robot_type: ``robot_type`` of ``meta/info.json``.

    Raises:
        DatasetError: ``root`` holds something that is not a dataset written with these settings.
    """

    def __init__(self, root: Path, fps: int = 20, robot_type: str = ROBOT_TYPE) -> None:
        self.root, self.fps, self.robot_type = Path(root), int(fps), robot_type
        self._episodes: list[dict[str, Any]] = []
        self._tasks: dict[str, int] = {}
        self._stats: list[dict[str, Any]] = []
        if (self.root / INFO).exists():
            self._reopen()
        elif self.root.exists() and any(p.name != STAGING for p in self.root.iterdir()):
            raise DatasetError(f"{self.root}: not empty and not a dataset (no {INFO})")
        self.root.mkdir(parents=True, exist_ok=True)
        shutil.rmtree(self.root / STAGING, ignore_errors=True)
        self._write_meta()

    @property
    def num_episodes(self) -> int:
        """Episodes committed so far."""
        return len(self._episodes)

    @property
    def total_frames(self) -> int:
        """Frames over all committed episodes."""
        return sum(int(e["length"]) for e in self._episodes)

    @property
    def episodes(self) -> list[dict[str, Any]]:
        """The committed episodes' lines of ``meta/episodes.jsonl`` (copies)."""
        return [dict(e) for e in self._episodes]

    def _reopen(self) -> None:
        info = read_json(self.root / INFO)
        if not isinstance(info, dict) or info.get("codebase_version") != CODEBASE_VERSION:
            raise DatasetError(f"{self.root / INFO}: not a LeRobot {CODEBASE_VERSION} dataset")
        if int(info.get("fps", -1)) != self.fps:
            raise DatasetError(
                f"{self.root / INFO}: fps {info.get('fps')}, this writer records at {self.fps}"
            )
        episodes = read_jsonl(self.root / EPISODES, drop_partial_last=True)
        # An episode is committed by its line; keep the consecutive run 0, 1, … and nothing after a gap.
        for n, e in enumerate(episodes):
            if e.get("episode_index") != n:
                break
            files = [data_path(self.root, n), *(video_path(self.root, n, k) for k in F.VIDEO_KEYS)]
            if not all(f.exists() for f in files):
                raise DatasetError(f"{self.root / EPISODES}: episode {n} is committed but a file is missing")
            self._episodes.append(e)
        n = len(self._episodes)
        tasks = read_jsonl(self.root / TASKS, drop_partial_last=True) if (self.root / TASKS).exists() else []
        used = {t for e in self._episodes for t in e.get("tasks", [])}
        for t in tasks:
            if t.get("task") in used and t.get("task") not in self._tasks:
                self._tasks[str(t["task"])] = len(self._tasks)
        if len(self._tasks) != len(used) or any(
            self._tasks[str(t["task"])] != t["task_index"] for t in tasks if t.get("task") in self._tasks
        ):
            raise DatasetError(f"{self.root / TASKS}: does not list the tasks of {EPISODES} in order")
        stats_file = self.root / EPISODES_STATS
        rows = read_jsonl(stats_file, drop_partial_last=True) if stats_file.exists() else []
        by_index = {r.get("episode_index"): r for r in rows}
        missing = [i for i in range(n) if i not in by_index]
        if missing:
            raise DatasetError(f"{stats_file}: no statistics of episodes {missing[:5]}")
        self._stats = [by_index[i] for i in range(n)]
        self._discard_uncommitted()

    def _discard_uncommitted(self) -> None:
        """Remove the data and video files of episodes past the committed ones (a killed run's)."""
        n = len(self._episodes)
        for pattern in ("data/chunk-*/episode_*.parquet", "videos/chunk-*/*/episode_*.mp4"):
            for path in self.root.glob(pattern):
                try:
                    index = int(path.stem.rpartition("_")[2])
                except ValueError:
                    continue
                if index >= n:
                    path.unlink()

    def add_episode(
        self,
        frames: Sequence[F.Frame],
        *,
        instruction: str,
        skill: str,
        category: str,
        extra: Mapping[str, Any] | None = None,
    ) -> int:
        """Write and commit one demonstration; its episode index.

        Args:
            frames: the control steps in order (at least one).
            instruction: the skill's instruction (LeRobot's ``task`` string).
            skill: the skill's name in the library (``pick``).
            category: the reference object's category (``black_bowl``).
            extra: further JSON values for the episode's line of ``meta/episodes.jsonl`` (how it was
                made: ``lilo collect`` records the catalogue id and the seed).
        """
        if not frames:
            raise ValueError("an episode needs at least one frame")
        clash = set(extra or {}) & {"episode_index", "tasks", "length", "skill", "category"}
        if clash:
            raise ValueError(f"extra keys {sorted(clash)} would overwrite the episode's own")
        h, w = F.WRIST_HW
        for k, f in enumerate(frames):
            if (
                f.wrist.shape != (h, w, 3)
                or f.wrist_unmasked.shape != (h, w, 3)
                or f.foreground.shape != (h, w)
            ):
                raise ValueError(f"frame {k}: images must be {F.WRIST_HW}, got {f.wrist.shape}")
        index = len(self._episodes)
        new_task = instruction not in self._tasks
        task_index = self._tasks.get(instruction, len(self._tasks))
        stage = self.root / STAGING / f"episode_{index:06d}"
        shutil.rmtree(stage, ignore_errors=True)
        stage.mkdir(parents=True)
        videos = {
            F.WRIST: np.stack([f.wrist for f in frames]),
            F.WRIST_UNMASKED: np.stack([f.wrist_unmasked for f in frames]),
        }
        for key, stack in videos.items():
            write_mp4(stage / f"{key}.mp4", stack, self.fps)
        T = len(frames)
        first = self.total_frames
        columns: dict[str, np.ndarray] = {
            F.STATE: np.stack([f.state for f in frames]).astype(np.float32),
            F.EE_POSE_WORLD: np.stack([f.ee_pose_world for f in frames]).astype(np.float32),
            F.ACTION: np.stack([f.action for f in frames]).astype(np.float32),
            F.DONE: np.arange(T) == T - 1,
            "timestamp": (np.arange(T) / self.fps).astype(np.float32),
            "frame_index": np.arange(T, dtype=np.int64),
            "episode_index": np.full(T, index, dtype=np.int64),
            "index": np.arange(first, first + T, dtype=np.int64),
            "task_index": np.full(T, task_index, dtype=np.int64),
        }
        foreground = np.stack([f.foreground for f in frames]).astype(bool)
        self._write_parquet(stage / "episode.parquet", columns, foreground)
        stats = episode_stats(
            columns,
            {**videos, F.FOREGROUND: foreground[..., None].astype(np.uint8) * 255},
        )
        for key in F.VIDEO_KEYS:
            dst = video_path(self.root, index, key)
            dst.parent.mkdir(parents=True, exist_ok=True)
            os.replace(stage / f"{key}.mp4", dst)
        dst = data_path(self.root, index)
        dst.parent.mkdir(parents=True, exist_ok=True)
        os.replace(stage / "episode.parquet", dst)
        shutil.rmtree(stage, ignore_errors=True)
        stats_row = {"episode_index": index, "stats": stats_to_json(stats)}
        self._append(EPISODES_STATS, stats_row)
        if new_task:
            self._append(TASKS, {"task_index": task_index, "task": instruction})
            self._tasks[instruction] = task_index
        line = {
            "episode_index": index,
            "tasks": [instruction],
            "length": T,
            "skill": skill,
            "category": category,
            **(extra or {}),
        }
        self._append(EPISODES, line)  # the commit
        self._episodes.append(line)
        self._stats.append(stats_row)
        self._write_meta()
        return index

    def _append(self, name: str, row: dict[str, Any]) -> None:
        path = self.root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        with path.open("a", encoding="utf-8") as fh:
            fh.write(json.dumps(row) + "\n")
            fh.flush()
            os.fsync(fh.fileno())

    def _write_parquet(self, path: Path, columns: dict[str, np.ndarray], foreground: np.ndarray) -> None:
        arrays: dict[str, pa.Array] = {}
        for key, v in columns.items():
            if v.ndim == 2:
                arrays[key] = pa.FixedSizeListArray.from_arrays(pa.array(v.reshape(-1)), v.shape[1])
            else:
                arrays[key] = pa.array(v)
        arrays[F.FOREGROUND] = pa.array(
            [{"bytes": png(m), "path": None} for m in foreground],
            type=pa.struct([("bytes", pa.binary()), ("path", pa.string())]),
        )
        table = pa.table(arrays)
        meta = {b"huggingface": json.dumps({"info": {"features": _HF_FEATURES}}).encode()}
        pq.write_table(table.replace_schema_metadata(meta), path)

    def _write_meta(self) -> None:
        """Rewrite ``info.json``, ``stats.json`` and the metadata files' committed lines."""
        n = len(self._episodes)
        info = {
            "codebase_version": CODEBASE_VERSION,
            "robot_type": self.robot_type,
            "total_episodes": n,
            "total_frames": self.total_frames,
            "total_tasks": len(self._tasks),
            "total_videos": n * len(F.VIDEO_KEYS),
            "total_chunks": (n + CHUNKS_SIZE - 1) // CHUNKS_SIZE if n else 0,
            "chunks_size": CHUNKS_SIZE,
            "fps": self.fps,
            "splits": {"train": f"0:{n}"},
            "data_path": DATA_PATH,
            "video_path": VIDEO_PATH,
            "features": F.features(self.fps, CODEC_INFO),
        }
        write_atomic(self.root / INFO, json.dumps(info, indent=4) + "\n")
        write_atomic(self.root / EPISODES, jsonl(self._episodes))
        write_atomic(self.root / EPISODES_STATS, jsonl(self._stats))
        tasks = sorted(self._tasks.items(), key=lambda kv: kv[1])
        write_atomic(self.root / TASKS, jsonl([{"task_index": i, "task": t} for t, i in tasks]))
        parts = [stats_from_json(r["stats"], str(self.root / EPISODES_STATS)) for r in self._stats]
        write_atomic(self.root / STATS, json.dumps(stats_to_json(aggregate(parts)), indent=2) + "\n")

    def finalize(self) -> None:
        """Write the metadata and statistics once more and remove the staging directory."""
        self._write_meta()
        shutil.rmtree(self.root / STAGING, ignore_errors=True)
