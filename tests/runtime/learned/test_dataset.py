"""The LeRobot dataset: write → read round trip, resumed writing, located errors, LeRobot's fields."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from runtime.learned import features as F
from runtime.learned.dataset import DatasetError, DatasetWriter, LeRobotDataset
from runtime.learned.layout import EPISODES, EPISODES_STATS, INFO, STAGING, TASKS, data_path, video_path

H, W = F.WRIST_HW


def _frames(rng: np.random.Generator, n: int) -> list[F.Frame]:
    """Frames of a smooth synthetic scene (a coloured box moving over a two-tone background)."""
    out = []
    for t in range(n):
        img = np.zeros((H, W, 3), dtype=np.uint8)
        img[H // 2 :] = (60, 140, 200)
        y, x = 20 + t % 30, 30 + (2 * t) % 40
        img[y : y + 30, x : x + 40] = (210, 90, 40)
        fg = np.zeros((H, W), dtype=bool)
        fg[y : y + 30, x : x + 40] = True
        masked = img.copy()
        masked[~fg & (np.arange(H)[:, None] < H // 2)] = 0
        out.append(
            F.Frame(
                wrist=masked,
                wrist_unmasked=img,
                foreground=fg,
                state=rng.normal(size=10).astype(np.float32),
                ee_pose_world=rng.normal(size=9).astype(np.float32),
                action=rng.uniform(-1, 1, size=7).astype(np.float32),
            )
        )
    return out


def _write(root: Path, lengths: list[int], seed: int = 0) -> list[list[F.Frame]]:
    rng = np.random.default_rng(seed)
    writer = DatasetWriter(root, fps=20)
    episodes = []
    for k, n in enumerate(lengths):
        frames = _frames(rng, n)
        index = writer.add_episode(
            frames, instruction=f"pick the object {k % 2}", skill="pick", category=f"cat{k % 2}"
        )
        assert index == writer.num_episodes - 1
        episodes.append(frames)
    writer.finalize()
    return episodes


def test_round_trip_shapes_dtypes_values(tmp_path: Path) -> None:
    written = _write(tmp_path / "ds", [12, 7, 9])
    ds = LeRobotDataset.open(tmp_path / "ds")
    assert ds.num_episodes == 3 and ds.fps == 20 and ds.num_frames == 28
    for i, frames in enumerate(written):
        ep = ds.episode(i)
        assert len(ep) == len(frames)
        assert ep.wrist.shape == (len(frames), H, W, 3) and ep.wrist.dtype == np.uint8
        assert ep.foreground.shape == (len(frames), H, W) and ep.foreground.dtype == np.bool_
        assert ep.state.dtype == np.float32 and ep.action.dtype == np.float32
        np.testing.assert_array_equal(ep.state, np.stack([f.state for f in frames]))
        np.testing.assert_array_equal(ep.ee_pose_world, np.stack([f.ee_pose_world for f in frames]))
        np.testing.assert_array_equal(ep.action, np.stack([f.action for f in frames]))
        np.testing.assert_array_equal(ep.foreground, np.stack([f.foreground for f in frames]))
        for got, key in ((ep.wrist, "wrist"), (ep.wrist_unmasked, "wrist_unmasked")):
            want = np.stack([getattr(f, key) for f in frames]).astype(np.int16)
            err = np.abs(got.astype(np.int16) - want)
            assert err.mean() < 3.0, (key, err.mean())  # H.264 yuv420p at CRF 14
        assert (
            ep.instruction == f"pick the object {i % 2}"
            and ep.skill == "pick"
            and ep.category == f"cat{i % 2}"
        )
    # The statistics pool every frame: the mean of the actions over all episodes.
    all_actions = np.concatenate([np.stack([f.action for f in fr]) for fr in written])
    np.testing.assert_allclose(ds.stats[F.ACTION]["mean"], all_actions.mean(axis=0), rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(ds.stats[F.ACTION]["std"], all_actions.std(axis=0), rtol=1e-4, atol=1e-6)
    assert ds.stats[F.WRIST]["mean"].shape == (3, 1, 1)


def test_info_json_has_what_lerobot_reads(tmp_path: Path) -> None:
    _write(tmp_path / "ds", [5, 6])
    info = json.loads((tmp_path / "ds" / INFO).read_text())
    for key in (
        "codebase_version",
        "robot_type",
        "total_episodes",
        "total_frames",
        "total_tasks",
        "total_videos",
        "total_chunks",
        "chunks_size",
        "fps",
        "splits",
        "data_path",
        "video_path",
        "features",
    ):
        assert key in info, key
    assert info["codebase_version"] == "v2.1" and info["total_frames"] == 11 and info["total_videos"] == 4
    assert info["splits"] == {"train": "0:2"}
    assert info["features"][F.WRIST]["dtype"] == "video"
    assert info["features"][F.WRIST]["info"]["video.codec"] == "h264"
    assert info["features"][F.STATE]["names"] == F.STATE_NAMES
    # Every path template resolves to a file that exists.
    root = tmp_path / "ds"
    for ep in range(2):
        assert (root / info["data_path"].format(episode_chunk=0, episode_index=ep)).is_file()
        for key in F.VIDEO_KEYS:
            assert (
                root / info["video_path"].format(episode_chunk=0, video_key=key, episode_index=ep)
            ).is_file()
    # The parquet columns are the non-video features, with Hugging Face's feature metadata.
    table = pq.read_table(data_path(root, 0))
    video = {k for k, v in info["features"].items() if v["dtype"] == "video"}
    assert set(table.column_names) == set(info["features"]) - video
    hf = json.loads(table.schema.metadata[b"huggingface"])
    assert hf["info"]["features"][F.FOREGROUND] == {"_type": "Image"}
    lines = [json.loads(x) for x in (root / EPISODES).read_text().splitlines()]
    assert [ln["length"] for ln in lines] == [5, 6] and lines[0]["tasks"] == ["pick the object 0"]
    tasks = [json.loads(x) for x in (root / TASKS).read_text().splitlines()]
    assert tasks == [
        {"task_index": 0, "task": "pick the object 0"},
        {"task_index": 1, "task": "pick the object 1"},
    ]


def test_resumed_writing_appends_and_discards_a_killed_episode(tmp_path: Path) -> None:
    root = tmp_path / "ds"
    first = _write(root, [4, 5])
    # A killed run: a staged episode, the files of an uncommitted episode 2, a half-written line.
    (root / STAGING / "episode_000002").mkdir(parents=True)
    orphan = data_path(root, 2)
    orphan.write_bytes(b"partial")
    with (root / EPISODES).open("a") as fh:
        fh.write('{"episode_index": 2, "tas')
    with (root / EPISODES_STATS).open("a") as fh:
        fh.write('{"episode_index": 2, "stats": {}}\n')
    writer = DatasetWriter(root, fps=20)
    assert writer.num_episodes == 2 and not orphan.exists() and not (root / STAGING).exists()
    rng = np.random.default_rng(7)
    more = _frames(rng, 6)
    assert writer.add_episode(more, instruction="pick the object 0", skill="pick", category="cat0") == 2
    writer.finalize()
    ds = LeRobotDataset.open(root)
    assert ds.num_episodes == 3 and ds.num_frames == 15
    np.testing.assert_array_equal(ds.episode(0).action, np.stack([f.action for f in first[0]]))
    np.testing.assert_array_equal(ds.episode(2).action, np.stack([f.action for f in more]))
    index = pq.read_table(data_path(root, 2)).column("index").to_pylist()
    assert index == list(range(9, 15))  # the global frame index continues


def test_reopening_with_another_fps_is_refused(tmp_path: Path) -> None:
    _write(tmp_path / "ds", [3])
    with pytest.raises(DatasetError, match="fps"):
        DatasetWriter(tmp_path / "ds", fps=10)
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "notes.txt").write_text("x")
    with pytest.raises(DatasetError, match="not a dataset"):
        DatasetWriter(tmp_path / "other")


@pytest.mark.parametrize(
    ("damage", "where"),
    [
        (lambda r: data_path(r, 1).unlink(), "episode_000001.parquet: missing"),
        (lambda r: data_path(r, 0).write_bytes(b"not parquet"), "episode_000000.parquet: not a parquet"),
        (lambda r: video_path(r, 1, F.WRIST).unlink(), "episode_000001.mp4: missing"),
        (lambda r: (r / INFO).write_text("{"), "info.json: not JSON"),
        (lambda r: (r / EPISODES).write_text("{}\n[1]\n"), "episodes.jsonl:2: not a JSON object"),
        (
            lambda r: (r / EPISODES).write_text('{"episode_index": 1}\n{"episode_index": 0}\n'),
            "episodes.jsonl:1: episode_index 1, expected 0",
        ),
        (lambda r: (r / INFO).unlink(), "info.json: missing"),
    ],
)
def test_a_damaged_file_gives_a_located_error(tmp_path: Path, damage: object, where: str) -> None:
    root = tmp_path / "ds"
    _write(root, [3, 4])
    damage(root)  # type: ignore[operator]
    with pytest.raises(DatasetError, match=where.replace(".", r"\.")):
        LeRobotDataset.open(root)


def test_a_truncated_video_is_reported_when_its_episode_is_read(tmp_path: Path) -> None:
    root = tmp_path / "ds"
    _write(root, [6, 4])
    path = video_path(root, 0, F.WRIST_UNMASKED)
    path.write_bytes(path.read_bytes()[:200])
    ds = LeRobotDataset.open(root)
    ds.episode(1)
    with pytest.raises(DatasetError, match=r"observation\.images\.wrist_unmasked/episode_000000\.mp4"):
        ds.episode(0)


def test_a_feature_of_the_wrong_shape_is_reported(tmp_path: Path) -> None:
    root = tmp_path / "ds"
    _write(root, [3])
    info = json.loads((root / INFO).read_text())
    info["features"][F.STATE]["shape"] = [8]
    (root / INFO).write_text(json.dumps(info))
    with pytest.raises(DatasetError, match=r"feature `observation\.state` is float32 \[8\]"):
        LeRobotDataset.open(root)


def test_state_vector_layout() -> None:
    T = np.eye(4)
    T[:3, :3] = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    T[:3, 3] = (0.1, -0.2, 0.3)
    s = F.state_vector(T, 0.04)
    assert s.dtype == np.float32 and s.shape == (10,) and len(F.STATE_NAMES) == 10
    np.testing.assert_allclose(s, [0.1, -0.2, 0.3, 0, 1, 0, -1, 0, 0, 0.04], atol=1e-7)
    np.testing.assert_allclose(F.pose_from9(s[:9]), T, atol=1e-7)
