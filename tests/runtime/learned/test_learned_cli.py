"""``lilo train`` end to end on a tiny dataset, and its refusals (exit 2, a located message, no traceback)."""

from __future__ import annotations

import json
import shlex
from pathlib import Path

import pytest
from learned_demos import write_demos

from lilo_dsl.cli import main
from runtime.learned.checkpoint import dataset_digest, load_checkpoint
from runtime.learned.policy import LearnedPolicy


@pytest.fixture(scope="module")
def dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_demos(tmp_path_factory.mktemp("cli") / "ds", episodes=2, seed=5)


def test_train_writes_a_checkpoint_that_carries_its_config(
    dataset: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "models" / "tiny.pt"
    out.parent.mkdir()
    args = ["train", str(dataset), "--out", str(out), "--steps", "12", "--batch-size", "8", "--seed", "3"]
    assert main([*args, "--log-every", "4", "--image-hw", "32", "--hidden", "32", "--threads", "1"]) == 0
    printed = capsys.readouterr().out
    assert "trained 12 steps" in printed and f"checkpoint: {out}" in printed and "loss " in printed
    assert out.with_suffix(".png").read_bytes().startswith(b"\x89PNG")
    checkpoint = load_checkpoint(out)
    meta = checkpoint.meta
    assert meta["seed"] == 3 and meta["dataset_sha256"] == dataset_digest(dataset)
    assert meta["dataset"] == dataset.name and meta["train"]["steps"] == 12
    info = json.loads((dataset / "meta" / "info.json").read_text())
    assert meta["dataset_totals"] == {k: info[k] for k in ("total_episodes", "total_frames", "total_tasks")}
    # Only the command line, as typed, names this machine's directories.
    assert all(str(tmp_path.parent) not in json.dumps(v) for k, v in meta.items() if k != "command")
    assert len(meta["history"]["loss"]) == 3 and checkpoint.config.image_hw == 32
    assert {"<skill:pick>", "bowl", "mug"} <= set(checkpoint.vocab.tokens)
    recorded = shlex.split(meta["command"])
    assert recorded[:3] == ["lilo", "train", str(dataset)] and "--seed" in recorded
    assert isinstance(LearnedPolicy.load(f"learned:{out}"), LearnedPolicy)


def test_train_on_a_missing_dataset_is_a_clear_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    missing = tmp_path / "nowhere"
    assert main(["train", str(missing), "--out", str(tmp_path / "m.pt"), "--steps", "1"]) == 2
    err = capsys.readouterr().err
    assert str(missing) in err and "Traceback" not in err
    assert not (tmp_path / "m.pt").exists()


def test_train_on_a_directory_that_is_no_dataset_is_a_clear_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "junk").mkdir()
    (tmp_path / "junk" / "notes.txt").write_text("not a dataset")
    assert main(["train", str(tmp_path / "junk"), "--out", str(tmp_path / "m.pt"), "--steps", "1"]) == 2
    err = capsys.readouterr().err
    assert "junk" in err and "Traceback" not in err


def test_train_into_a_missing_directory_is_refused_before_training(
    dataset: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["train", str(dataset), "--out", str(tmp_path / "no" / "m.pt"), "--steps", "1"]) == 2
    assert "no such directory" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("flag", "value", "message"),
    [("--steps", "0", "--steps must be between"), ("--lr", "x", "a learning rate must be a number")],
)
def test_bad_arguments_are_usage_errors(
    flag: str, value: str, message: str, dataset: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main(["train", str(dataset), "--out", str(tmp_path / "m.pt"), flag, value])
    assert exit_info.value.code == 2 and message in capsys.readouterr().err
