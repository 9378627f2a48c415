"""``lilo run`` against conformance servers built from the real client libraries.

Each server (``conformance/``) speaks its upstream wire format through the real codec (openpi-client's
``msgpack_numpy`` in its own venv, named by ``LILO_OPENPI_PYTHON``; ``json-numpy``) and serves a
stand-in for the stock LIBERO checkpoint that reads its input exactly as upstream's input transform
does and fails on anything else. It answers a known chunk, 0.2 normalised OSC units up per step; the
state of the next request then shows how far the end effector went: 0.2 x 0.05 m = 1 cm per step
(the world would move 5 cm a step, its limit, had lilo taken the units for metres).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from lilo_dsl.cli import main

pytestmark = pytest.mark.sim

HERE = Path(__file__).resolve().parent
OPENPI_PYTHON = os.environ.get("LILO_OPENPI_PYTHON")
PROGRAM = "scene soup_cheese\npick(alphabet_soup_1) [retries=0, timeout=1s]\n"
"""One pick with a 20-step budget (1 s at 20 Hz): stock checkpoints never say done."""
DZ_PER_STEP_M = 0.2 * 0.05


def _server(python: str, script: str, log: Path) -> Iterator[int]:
    proc = subprocess.Popen(
        [python, str(HERE / "conformance" / script), str(log)], stdout=subprocess.PIPE, text=True
    )
    try:
        assert proc.stdout is not None
        line = proc.stdout.readline()
        assert line.startswith("listening "), line
        yield int(line.split()[1])
    finally:
        proc.kill()
        proc.wait(10.0)
        if proc.stdout is not None:
            proc.stdout.close()


def _requests(log: Path) -> list[dict[str, Any]]:
    return [json.loads(line) for line in log.read_text(encoding="utf-8").splitlines()]


def _run(tmp_path: Path, address: str, capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    program = tmp_path / "pick.lilo"
    program.write_text(PROGRAM, encoding="utf-8")
    rc = main(["run", str(program), "--policy", address])
    out = capsys.readouterr()
    return rc, out.out + out.err


def _assert_moved_up(states: list[list[float]], steps_between: list[int]) -> None:
    """Each request's end-effector z rose by the chunk's executed steps x 1 cm, give or take tracking."""
    z = np.array([s[2] for s in states])
    for k, steps in enumerate(steps_between):
        rise = z[k + 1] - z[k]
        assert 0.6 * steps * DZ_PER_STEP_M < rise < 1.3 * steps * DZ_PER_STEP_M, (k, rise, z)


@pytest.mark.skipif(
    not OPENPI_PYTHON, reason="LILO_OPENPI_PYTHON (an interpreter with openpi-client) not set"
)
def test_lilo_run_against_an_openpi_pi05_libero_server(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert OPENPI_PYTHON is not None
    log = tmp_path / "requests.jsonl"
    for port in _server(OPENPI_PYTHON, "openpi_libero_server.py", log):
        address = f"openpi://127.0.0.1:{port}?checkpoint=openpi-pi05-libero&timeout_s=30"
        rc, output = _run(tmp_path, address, capsys)
    assert rc == 3, output  # the budget runs out: stock checkpoints never say done; verification fails
    assert "[timed_out]" in output and "Traceback" not in output
    requests = _requests(log)
    assert len(requests) == 4  # 20 steps, 5 executed of each 10-step chunk
    for r in requests:
        assert r["keys"] == ["observation/image", "observation/state", "observation/wrist_image", "prompt"]
        assert r["observation/image"] == ["|u1", [224, 224, 3]] == r["observation/wrist_image"]
        assert r["observation/state"][:2] == ["<f8", [8]]
        assert r["prompt"] == "pick up the alphabet soup"
        assert min(r["image_mean"]) > 5  # both cameras rendered something
    states = [r["observation/state"][2] for r in requests]
    # LIBERO's world frame: the robot base at (-0.66, 0, 0.912) m; the hand above the table.
    assert all(-0.66 < s[0] < 0.2 and 0.95 < s[2] < 1.6 for s in states), states
    _assert_moved_up(states, [5, 5, 5])
    assert all(abs(s[6] + s[7]) < 1e-6 and s[6] > 0.03 for s in states)  # fingers open, LIBERO's qpos


def test_lilo_run_against_an_openvla_oft_libero_server(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    pytest.importorskip("json_numpy")
    log = tmp_path / "requests.jsonl"
    for port in _server(sys.executable, "oft_libero_server.py", log):
        address = f"http://127.0.0.1:{port}/act?checkpoint=openvla-oft-libero&timeout_s=30"
        rc, output = _run(tmp_path, address, capsys)
    assert rc == 3, output
    assert "[timed_out]" in output and "Traceback" not in output
    requests = _requests(log)
    assert len(requests) == 3  # 20 steps, chunks of 8 run open loop
    for r in requests:
        assert r["keys"] == ["full_image", "wrist_image", "state", "instruction"]
        assert r["full_image"][0] == "|u1" == r["wrist_image"][0]
        assert r["full_image"][1][2] == 3 and r["wrist_image"][1][2] == 3
        assert r["state"][:2] == ["<f8", [8]]
        assert r["prompt"] == "In: What action should the robot take to pick up the alphabet soup?\nOut:"
    states = [r["state"][2] for r in requests]
    _assert_moved_up(states, [8, 8])
    assert all(s[6] > 0.03 for s in states)  # RLDS 1 = open reached the world as open
