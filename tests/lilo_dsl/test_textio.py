"""Files and inputs: in-place rewrites keep the mode and follow links; inputs are read with a bound."""

from __future__ import annotations

import os
import stat
import subprocess
import sys
from pathlib import Path

import pytest

from lilo_dsl.cli import main
from lilo_dsl.textio import MAX_INPUT_BYTES, read_text, write_text_atomic

ROOT = Path(__file__).resolve().parents[2]
SCENE = ROOT / "tasks" / "scenes" / "kitchen_org.yaml"
UNFORMATTED = "pick(black_bowl_1)   ->place(black_bowl_1, plate_1)\n"
FORMATTED = "pick(black_bowl_1) -> place(black_bowl_1, plate_1)\n"
FMT_OUT = "pick(black_bowl_1)\n  -> place(black_bowl_1, plate_1)\n"
FIXABLE = "pick(black_bowl_1) -> place(black_bowl_1 plate_1)\n"


def _mode(path: Path) -> int:
    return stat.S_IMODE(path.stat().st_mode)


def _linked(tmp_path: Path, text: str) -> tuple[Path, Path]:
    target = tmp_path / "real" / "p.lilo"
    target.parent.mkdir()
    target.write_text(text, encoding="utf-8")
    target.chmod(0o644)
    link = tmp_path / "p.lilo"
    link.symlink_to(target)
    return link, target


def test_fmt_write_keeps_the_mode_and_the_link(tmp_path: Path) -> None:
    link, target = _linked(tmp_path, UNFORMATTED)
    assert main(["fmt", "--write", str(link)]) == 0
    assert link.is_symlink() and link.resolve() == target  # it used to become a regular file
    assert target.read_text(encoding="utf-8") == FMT_OUT
    assert _mode(target) == 0o644  # it used to become 0600
    assert [p.name for p in target.parent.iterdir()] == ["p.lilo"]  # no temporary file left


def test_check_fix_keeps_the_mode_and_the_link(tmp_path: Path) -> None:
    link, target = _linked(tmp_path, FIXABLE)
    target.chmod(0o664)
    assert main(["check", "--fix", "--scene", str(SCENE), str(link)]) == 0
    assert link.is_symlink() and target.read_text(encoding="utf-8") == FORMATTED
    assert _mode(target) == 0o664


def test_atomic_write_of_a_plain_file_keeps_an_executable_mode(tmp_path: Path) -> None:
    f = tmp_path / "x.lilo"
    f.write_text("old", encoding="utf-8")
    f.chmod(0o755)
    write_text_atomic(f, "new")
    assert f.read_text(encoding="utf-8") == "new" and _mode(f) == 0o755


def test_check_of_a_device_is_a_clear_error(capsys: pytest.CaptureFixture[str]) -> None:
    # /dev/zero used to be read until memory ran out (MemoryError and a traceback).
    assert main(["check", "/dev/zero"]) == 2
    assert "cannot read `/dev/zero`: it is a character device, not a regular file" in capsys.readouterr().err


def test_fifo_without_a_writer_is_refused_not_waited_on(tmp_path: Path) -> None:
    fifo = tmp_path / "p.lilo"
    os.mkfifo(fifo)
    program = tmp_path / "ok.lilo"
    program.write_text(FORMATTED, encoding="utf-8")
    # A subprocess, so that a regression hangs it and not the test run.
    for args in (["check", str(fifo)], ["fmt", str(fifo)], ["check", "--scene", str(fifo), str(program)]):
        done = subprocess.run(
            [sys.executable, "-m", "lilo_dsl.cli", *args], capture_output=True, text=True, timeout=60
        )
        assert done.returncode in (1, 2) and "Traceback" not in done.stderr, (args, done.stderr)
        assert "FIFO" in done.stderr or "cannot find the scene" in done.stderr, (args, done.stderr)


def test_oversized_input_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    big = tmp_path / "big.lilo"
    big.write_bytes(b"pick(a)\n" * (MAX_INPUT_BYTES // 8 + 1))
    assert main(["check", str(big)]) == 2
    assert f"larger than the limit of {MAX_INPUT_BYTES} bytes" in capsys.readouterr().err
    with pytest.raises(OSError, match="larger than the limit of 100 bytes"):
        read_text(big, limit=100)


def test_directory_is_refused(tmp_path: Path) -> None:
    with pytest.raises(OSError, match="it is a directory"):
        read_text(tmp_path)
