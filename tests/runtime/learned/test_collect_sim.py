"""Recording demonstrations in the pybullet world and ``lilo collect``: frames, drops, resuming."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from lilo_dsl.cli import main
from lilo_dsl.worlds import shipped_scene
from runtime.dispatch.local import LocalPool
from runtime.interaction.scripted import ScriptedPolicy
from runtime.interaction.trials import GaussianPerturbation, SkillCase, load_cases, run_trial
from runtime.learned import features as F
from runtime.learned.collect import (
    ATTEMPTS_FILE,
    CollectConfig,
    CollectError,
    Collection,
    DemoJob,
    DemoResult,
)
from runtime.learned.dataset import LeRobotDataset
from runtime.learned.recorder import FrameRecorder
from runtime.sim import SimWorld

pytestmark = pytest.mark.sim


@pytest.fixture(scope="module")
def cases() -> dict[str, SkillCase]:
    return {c.id: c for c in load_cases()}


def test_a_recorded_pick_has_one_frame_per_applied_step(cases: dict[str, SkillCase]) -> None:
    with SimWorld.from_manifest(shipped_scene("soup_cheese")) as world:
        recorder = FrameRecorder()
        outcome = run_trial(
            world,
            cases["S1"],
            ScriptedPolicy(),
            seed=3,
            perturbation=GaussianPerturbation(),
            recorder=recorder,
        )
    assert outcome.result is not None
    frames = recorder.frames
    assert len(frames) == outcome.result.steps > 0
    for f in frames:
        assert f.wrist.shape == (*F.WRIST_HW, 3) and f.foreground.shape == F.WRIST_HW
        # Masking keeps the foreground as rendered and blacks out only pixels outside it.
        np.testing.assert_array_equal(f.wrist[f.foreground], f.wrist_unmasked[f.foreground])
        changed = np.any(f.wrist != f.wrist_unmasked, axis=-1)
        assert not np.any(changed & f.foreground)
        assert np.all(f.wrist[changed] == 0)
        assert f.state.dtype == np.float32 and f.action.dtype == np.float32
        assert f.action[6] in (-1.0, 1.0)
    # The gripper opens wide at the start of a pick and closes on the object by its end.
    assert frames[0].state[9] > frames[-1].state[9]
    assert frames[-1].action[6] == 1.0
    # The robot (the fingers at the bottom of the image) is always foreground.
    assert all(f.foreground.any() for f in frames)
    # The rotation columns are unit vectors; the reference frame sees the hand above the object.
    s = np.stack([f.state for f in frames])
    np.testing.assert_allclose(np.linalg.norm(s[:, 3:6], axis=1), 1.0, atol=1e-5)
    assert s[0, 2] > 0.05


def test_collection_writes_resumes_and_refuses_other_settings(tmp_path: Path) -> None:
    root = tmp_path / "ds"
    config = CollectConfig(seed=200)
    first = Collection(root, config, ["S1"], episodes_per_skill=2)
    jobs = first.next_round()
    assert [j.seed for j in jobs] == [first.seed_of("S1", 0), first.seed_of("S1", 1)]
    summary = first.run(LocalPool(1))
    assert summary.written + sum(summary.dropped.values()) >= 2
    ds = LeRobotDataset.open(root)
    assert ds.num_episodes == summary.total_episodes == summary.written
    assert all(ds.meta(i)["lilo_skill_id"] == "S1" for i in range(ds.num_episodes))
    assert ds.episode(0).instruction == "pick up the alphabet soup" and ds.episode(0).skill == "pick"
    # A rerun with the same settings continues: the seeds already attempted are not run again.
    again = Collection(root, config, ["S1"], episodes_per_skill=3)
    done = {int(ds.meta(i)["lilo_seed"]) for i in range(ds.num_episodes)}
    nxt = again.next_round()
    assert len(nxt) == 3 - ds.num_episodes and not {j.seed for j in nxt} & done
    # A dropped attempt is journalled and counts as attempted; it is not written.
    failed = DemoResult(DemoJob("S1", nxt[0].seed, config), False, "rise(x) >= 0.03 m", [], "", "", "", 0.0)
    assert again.take(failed) is None
    assert nxt[0].seed not in {j.seed for j in Collection(root, config, ["S1"], 3).next_round()}
    rows = [json.loads(x) for x in (root / ATTEMPTS_FILE).read_text().splitlines()]
    assert rows[-1] == {"skill_id": "S1", "seed": nxt[0].seed, "ok": False, "failed": "rise(x) >= 0.03 m"} | {
        "episode_index": None
    }
    with pytest.raises(CollectError, match="other settings"):
        Collection(root, CollectConfig(seed=200, sigma_pos_m=0.05), ["S1"], 2)
    with pytest.raises(CollectError, match="unknown skill ids S99"):
        Collection(root, config, ["S99"], 2)


def test_lilo_collect_reports_bad_input_without_a_traceback(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "busy").mkdir()
    (tmp_path / "busy" / "notes.txt").write_text("not a dataset")
    assert main(["collect", str(tmp_path / "busy"), "--skills", "S1", "--episodes-per-skill", "1"]) == 2
    assert "not empty and not a dataset" in capsys.readouterr().err
    assert main(["collect", str(tmp_path / "new"), "--skills", "S1,S99"]) == 2
    assert "unknown skill ids S99" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exit_info:
        main(["collect", str(tmp_path / "new"), "--sigma-pos-m", "-1"])
    assert exit_info.value.code == 2
    assert "0 or more" in capsys.readouterr().err


def test_lilo_collect_writes_a_dataset_and_prints_its_counts(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "ds"
    args = ["collect", str(out), "--skills", "S14", "--episodes-per-skill", "1", "--workers", "1"]
    code = main(args)
    printed = capsys.readouterr().out
    ds = LeRobotDataset.open(out)
    assert code == (0 if ds.num_episodes == 1 else 1)
    assert f"dataset {out}: {ds.num_episodes} episodes, {ds.num_frames} frames" in printed
    assert "frames/s" in printed
