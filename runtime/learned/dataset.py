"""lilo's reader of the LeRobot v2.1 datasets that ``lilo collect`` writes, for training and checks.

:meth:`LeRobotDataset.open` validates the whole directory before anything is read: ``meta/info.json``
(version, fps, path templates, every feature lilo's frames have, with its shape and dtype), the
episodes, tasks and statistics, and that every episode's parquet file and videos exist with the
episode's length of rows. :meth:`LeRobotDataset.episode` decodes one episode and checks that its
videos have as many frames. Every problem is a :class:`~runtime.learned.layout.DatasetError` that
names the file (and line) and says what is wrong.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import numpy.typing as npt
import pyarrow as pa
import pyarrow.parquet as pq

from . import features as F
from .layout import (
    CODEBASE_VERSION,
    EPISODES,
    EPISODES_STATS,
    INFO,
    STATS,
    TASKS,
    DatasetError,
    Stats,
    aggregate,
    data_path,
    read_json,
    read_jsonl,
    stats_from_json,
    video_path,
)
from .video import VideoError, read_mp4
from .writer import DatasetWriter

__all__ = ["DatasetError", "DatasetWriter", "Episode", "LeRobotDataset"]

_COLUMNS = (
    F.STATE,
    F.EE_POSE_WORLD,
    F.ACTION,
    F.FOREGROUND,
    F.DONE,
    "timestamp",
    "frame_index",
    "episode_index",
    "index",
    "task_index",
)


@dataclass(frozen=True)
class Episode:
    """One demonstration, decoded.

    Attributes:
        index: its episode index.
        wrist: (T, H, W, 3) uint8 masked wrist images (decoded from the mp4: lossy).
        wrist_unmasked: (T, H, W, 3) uint8 unmasked wrist images (lossy likewise).
        foreground: (T, H, W) bool, the pixels masking keeps (lossless).
        state: (T, 10) float32 :func:`~runtime.learned.features.state_vector` per frame.
        ee_pose_world: (T, 9) float32 :func:`~runtime.learned.features.pose9` of ``T_world_ee``.
        action: (T, 7) float32 the action applied after each frame.
        instruction: the skill's instruction (the LeRobot task).
        skill: the skill's name.
        category: the reference object's category.
    """

    index: int
    wrist: npt.NDArray[np.uint8]
    wrist_unmasked: npt.NDArray[np.uint8]
    foreground: npt.NDArray[np.bool_]
    state: npt.NDArray[np.float32]
    ee_pose_world: npt.NDArray[np.float32]
    action: npt.NDArray[np.float32]
    instruction: str
    skill: str
    category: str

    def __len__(self) -> int:
        return int(self.action.shape[0])


def _check_info(info: Any, path: Path) -> None:
    if not isinstance(info, dict):
        raise DatasetError(f"{path}: not a JSON object")
    for key in ("codebase_version", "fps", "features", "data_path", "video_path", "total_episodes"):
        if key not in info:
            raise DatasetError(f"{path}: no `{key}`")
    if info["codebase_version"] != CODEBASE_VERSION:
        raise DatasetError(
            f"{path}: codebase_version {info['codebase_version']!r}, expected {CODEBASE_VERSION}"
        )
    if not isinstance(info["fps"], int) or info["fps"] <= 0:
        raise DatasetError(f"{path}: fps must be a positive integer, got {info['fps']!r}")
    expected = F.features(int(info["fps"]), {})
    feats = info["features"]
    if not isinstance(feats, dict):
        raise DatasetError(f"{path}: `features` is not an object")
    for key, spec in expected.items():
        got = feats.get(key)
        if not isinstance(got, dict):
            raise DatasetError(f"{path}: feature `{key}` missing")
        if got.get("dtype") != spec["dtype"] or list(got.get("shape", [])) != spec["shape"]:
            raise DatasetError(
                f"{path}: feature `{key}` is {got.get('dtype')} {got.get('shape')}, "
                f"expected {spec['dtype']} {spec['shape']}"
            )


class LeRobotDataset:
    """A validated dataset directory; episodes are decoded on demand.

    Use :meth:`open`; the attributes are read-only views of the metadata.
    """

    def __init__(
        self, root: Path, info: dict[str, Any], episodes: list[dict[str, Any]], stats: Stats
    ) -> None:
        self.root = root
        self.info = info
        self._episodes = episodes
        self._stats = stats

    @classmethod
    def open(cls, root: Path | str) -> LeRobotDataset:
        """Validate and open the dataset at ``root``.

        Raises:
            DatasetError: anything missing or malformed, naming the file.
        """
        root = Path(root)
        if not root.is_dir():
            raise DatasetError(f"{root}: no such dataset directory")
        info = read_json(root / INFO)
        _check_info(info, root / INFO)
        episodes = read_jsonl(root / EPISODES)
        tasks = {t.get("task") for t in read_jsonl(root / TASKS)}
        if len(episodes) != info["total_episodes"]:
            raise DatasetError(
                f"{root / INFO}: total_episodes {info['total_episodes']}, "
                f"but {EPISODES} lists {len(episodes)}"
            )
        for n, e in enumerate(episodes):
            where = f"{root / EPISODES}:{n + 1}"
            if e.get("episode_index") != n:
                raise DatasetError(f"{where}: episode_index {e.get('episode_index')!r}, expected {n}")
            if not isinstance(e.get("length"), int) or e["length"] < 1:
                raise DatasetError(f"{where}: length must be a positive integer")
            if not isinstance(e.get("tasks"), list) or len(e["tasks"]) != 1 or e["tasks"][0] not in tasks:
                raise DatasetError(f"{where}: `tasks` must name one task of {TASKS}")
            for key in ("skill", "category"):
                if not isinstance(e.get(key), str):
                    raise DatasetError(f"{where}: no `{key}`")
            cls._check_files(root, n, int(e["length"]))
        rows = read_jsonl(root / EPISODES_STATS)
        parts = [
            stats_from_json(r.get("stats"), f"{root / EPISODES_STATS}:{k + 1}") for k, r in enumerate(rows)
        ]
        if len(parts) != len(episodes):
            raise DatasetError(f"{root / EPISODES_STATS}: {len(parts)} rows for {len(episodes)} episodes")
        if not (root / STATS).exists():
            raise DatasetError(f"{root / STATS}: missing")
        return cls(root, info, episodes, aggregate(parts))

    @staticmethod
    def _check_files(root: Path, n: int, length: int) -> None:
        path = data_path(root, n)
        try:
            meta = pq.read_metadata(path)
        except FileNotFoundError:
            raise DatasetError(f"{path}: missing (episode {n})") from None
        except (OSError, pa.ArrowInvalid) as e:
            raise DatasetError(f"{path}: not a parquet file ({e})") from None
        names = set(meta.schema.to_arrow_schema().names)
        lacking = [c for c in _COLUMNS if c not in names]
        if lacking:
            raise DatasetError(f"{path}: no column {', '.join(lacking)}")
        if meta.num_rows != length:
            raise DatasetError(f"{path}: {meta.num_rows} rows, but episode {n} has length {length}")
        for key in F.VIDEO_KEYS:
            video = video_path(root, n, key)
            if not video.is_file() or video.stat().st_size == 0:
                raise DatasetError(f"{video}: missing or empty (episode {n})")

    @property
    def num_episodes(self) -> int:
        """Episodes in the dataset."""
        return len(self._episodes)

    @property
    def num_frames(self) -> int:
        """Frames over all episodes."""
        return sum(int(e["length"]) for e in self._episodes)

    @property
    def fps(self) -> int:
        """Frames per second of the recording."""
        return int(self.info["fps"])

    @property
    def stats(self) -> Stats:
        """Per-feature statistics over all episodes: ``min``, ``max``, ``mean``, ``std``, ``count``."""
        return self._stats

    def meta(self, i: int) -> dict[str, Any]:
        """Episode ``i``'s line of ``meta/episodes.jsonl`` (length, task, skill, category)."""
        return dict(self._episodes[self._index(i)])

    def _index(self, i: int) -> int:
        if not 0 <= i < len(self._episodes):
            raise IndexError(f"episode {i} out of range (the dataset has {len(self._episodes)})")
        return i

    def episode(self, i: int) -> Episode:
        """Decode episode ``i``.

        Raises:
            DatasetError: a file of the episode cannot be read or disagrees with its length.
        """
        e = self._episodes[self._index(i)]
        length = int(e["length"])
        path = data_path(self.root, i)
        try:
            table = pq.read_table(path, columns=list(_COLUMNS))
        except (OSError, pa.ArrowInvalid) as err:
            raise DatasetError(f"{path}: unreadable ({err})") from None

        def vectors(key: str, width: int) -> npt.NDArray[np.float32]:
            col = table.column(key).combine_chunks()
            values = np.asarray(col.flatten() if hasattr(col, "flatten") else col, dtype=np.float32)
            if values.size != length * width:
                raise DatasetError(
                    f"{path}: column `{key}` holds {values.size} values, expected {length}×{width}"
                )
            return values.reshape(length, width)

        state = vectors(F.STATE, len(F.STATE_NAMES))
        ee = vectors(F.EE_POSE_WORLD, len(F.POSE9_NAMES))
        action = vectors(F.ACTION, 7)
        foreground = np.stack(
            [
                self._decode_mask(cell, path, k)
                for k, cell in enumerate(table.column(F.FOREGROUND).to_pylist())
            ]
        )
        videos = {}
        for key in F.VIDEO_KEYS:
            video = video_path(self.root, i, key)
            try:
                frames = read_mp4(video)
            except VideoError as err:
                raise DatasetError(str(err)) from None
            if frames.shape[0] != length or frames.shape[1:3] != foreground.shape[1:]:
                raise DatasetError(
                    f"{video}: {frames.shape[0]} frames of {frames.shape[1:3]}, "
                    f"expected {length} of {foreground.shape[1:]}"
                )
            videos[key] = frames
        return Episode(
            index=i,
            wrist=videos[F.WRIST],
            wrist_unmasked=videos[F.WRIST_UNMASKED],
            foreground=foreground,
            state=state,
            ee_pose_world=ee,
            action=action,
            instruction=str(e["tasks"][0]),
            skill=str(e["skill"]),
            category=str(e["category"]),
        )

    @staticmethod
    def _decode_mask(cell: Any, path: Path, k: int) -> npt.NDArray[np.bool_]:
        raw = cell.get("bytes") if isinstance(cell, dict) else None
        img = cv2.imdecode(np.frombuffer(raw, dtype=np.uint8), cv2.IMREAD_GRAYSCALE) if raw else None
        if img is None or img.shape != F.WRIST_HW:
            raise DatasetError(f"{path}: row {k}: `{F.FOREGROUND}` is not a {F.WRIST_HW} PNG")
        out: npt.NDArray[np.bool_] = img > 127
        return out
