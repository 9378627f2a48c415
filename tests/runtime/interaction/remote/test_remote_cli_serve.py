"""``lilo serve`` as a process: driven by lilo's clients and by the real ``openpi-client`` from PyPI.

The openpi-client check runs under the interpreter named by ``LILO_OPENPI_PYTHON`` (openpi-client pins
numpy<2, so it lives in its own venv, built by ``.ci/run``) and is skipped when that is not set.
"""

from __future__ import annotations

import json
import os
import select
import signal
import socket
import subprocess
import sys
import textwrap
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from remote_doubles import expected_chunk, observation, pose

from lilo_dsl.cli import main
from runtime.embodied import make_policy
from runtime.interaction.policy import Observation
from runtime.interaction.remote.checkpoints import load_checkpoint
from runtime.interaction.remote.errors import PolicyServerError
from runtime.interaction.remote.factory import remote_policy
from runtime.interaction.remote.openpi import OpenPIClient
from runtime.interaction.remote.openvla_oft import OpenVLAOFTClient
from runtime.interaction.remote.transport import ClientSettings

HERE = Path(__file__).resolve().parent
OPENPI_PYTHON = os.environ.get("LILO_OPENPI_PYTHON")
SETTINGS = ClientSettings(connect_timeout_s=5.0, call_timeout_s=5.0, connect_attempts=3)
DOUBLE = "remote_doubles:EchoPolicy"


def _lilo(*args: str, **extra_env: str) -> subprocess.Popen[str]:
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(HERE), os.environ.get("PYTHONPATH", "")]),
        **extra_env,
    }
    return subprocess.Popen(
        [sys.executable, "-m", "lilo_dsl.cli", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )


def _serving_url(proc: subprocess.Popen[str]) -> str:
    assert proc.stdout is not None
    ready, _, _ = select.select([proc.stdout], [], [], 30.0)
    assert ready, "lilo serve printed nothing within 30 s"
    line = proc.stdout.readline()
    assert line.startswith("serving "), line + (proc.stderr.read() if proc.stderr else "")
    return line.split(" at ")[1].strip()


def _stop(proc: subprocess.Popen[str]) -> None:
    proc.send_signal(signal.SIGINT)
    try:
        assert proc.wait(10.0) == 0
    finally:
        proc.kill()
        proc.communicate()


@pytest.fixture(scope="module")
def openpi_url() -> Iterator[str]:
    proc = _lilo("serve", "--protocol", "openpi", "--port", "0", "--policy", DOUBLE)
    try:
        yield _serving_url(proc)
    finally:
        _stop(proc)


def test_serve_openpi_with_lilos_client(openpi_url: str) -> None:
    assert openpi_url.startswith("ws://127.0.0.1:")
    ckpt = load_checkpoint("lilo-embedded")
    with OpenPIClient(openpi_url, ckpt, SETTINGS) as client:
        assert client.health()
        client.reset("pick up the black bowl")
        for call in (1, 2, 3):
            obs = observation(call, size=128)
            np.testing.assert_allclose(client.act(obs), expected_chunk(obs, call))
        assert client.act(observation()).shape == (0, 7)


_OPENPI_CLIENT_SCRIPT = textwrap.dedent(
    """
    import json, sys
    import numpy as np
    from openpi_client import websocket_client_policy

    host, port = sys.argv[1].removeprefix("ws://").split(":")
    state = np.array(json.loads(sys.argv[2]))
    image = np.array(json.loads(sys.argv[3]), dtype=np.uint8)
    policy = websocket_client_policy.WebsocketClientPolicy(host=host, port=int(port))
    replies = []
    for call in range(4):
        obs = {
            "observation/wrist_image": image,
            "observation/state": state,
            "prompt": "pick up the black bowl",
            "lilo/skill": "pick",
            "lilo/category": "black_bowl",
            "lilo/T_world_ee": None,
            "lilo/extras": {},
            "lilo/reset": call == 0,
        }
        reply = policy.infer(obs)
        actions = reply["actions"]
        replies.append({
            "actions": actions.tolist(), "dtype": actions.dtype.str, "shape": list(actions.shape),
            "timing": sorted(reply["server_timing"]),
        })
    print(json.dumps({"metadata": policy.get_server_metadata(), "replies": replies}))
    """
)


@pytest.mark.skipif(
    not OPENPI_PYTHON, reason="LILO_OPENPI_PYTHON (an interpreter with openpi-client) not set"
)
def test_serve_openpi_with_the_real_openpi_client(openpi_url: str) -> None:
    assert OPENPI_PYTHON is not None
    obs = observation(7, size=32)
    state = [*obs.T_obj_ee.reshape(16), obs.gripper]
    done = subprocess.run(
        [
            OPENPI_PYTHON,
            "-c",
            _OPENPI_CLIENT_SCRIPT,
            openpi_url,
            json.dumps(state),
            json.dumps(obs.wrist_rgb.tolist()),
        ],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    assert result["metadata"] == {"lilo_checkpoint": "lilo-embedded"}
    replies = result["replies"]
    for call, reply in enumerate(replies[:3], start=1):
        assert (reply["dtype"], reply["shape"]) == ("<f8", [8, 7])
        np.testing.assert_allclose(reply["actions"], expected_chunk(obs, call))
    assert replies[3]["shape"] == [0, 7]  # done
    assert replies[0]["timing"] == ["infer_ms"]
    assert replies[1]["timing"] == ["infer_ms", "prev_total_ms"]


def _skill_observations() -> list[Observation]:
    """A pick seen from a few end-effector poses closing in on the bowl."""
    return [
        replace(observation(k), T_obj_ee=pose(0.03 - 0.01 * k, 0.01, 0.15 - 0.03 * k, 0.2)) for k in range(4)
    ]


def test_serve_openvla_oft_embedded_policy_matches_in_process() -> None:
    proc = _lilo(
        "serve", "--protocol", "openvla-oft", "--port", "0", "--policy", "embedded:noisy-80", "--seed", "3"
    )
    try:
        url = _serving_url(proc)
        assert url.startswith("http://127.0.0.1:") and url.endswith("/act")
        local, _ = make_policy("embedded:noisy-80", 3)
        local.reset("pick up the black bowl")
        with OpenVLAOFTClient(url, load_checkpoint("lilo-embedded"), SETTINGS) as client:
            client.reset("pick up the black bowl")
            for obs in _skill_observations():
                np.testing.assert_array_equal(client.act(obs), local.act(obs))
    finally:
        _stop(proc)


def test_bad_invocations_are_clear_errors(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.syspath_prepend(str(HERE))
    with socket.create_server(("127.0.0.1", 0)) as taken:
        port = str(taken.getsockname()[1])
        pi = ("--protocol", "openpi")
        cases = {
            (*pi, "--port", port, "--policy", DOUBLE): f"cannot listen on 127.0.0.1:{port}",
            (*pi, "--checkpoint", "nope", "--policy", DOUBLE): "unknown checkpoint 'nope'",
            ("--protocol", "openvla-oft", "--checkpoint", "openpi-pi05-libero", "--policy", DOUBLE): (
                "does not speak the openvla-oft protocol"
            ),
            (*pi, "--policy", "no_such_module:Policy"): "No module named 'no_such_module'",
            (*pi, "--policy", "remote_doubles:observation"): "is not a SkillPolicy",
            (*pi, "--policy", "nonsense"): "neither embedded[:LEVEL], learned[:PATH] nor module:callable",
            (*pi, "--policy", "embedded:loud"): "`loud`",
        }
        for args, message in cases.items():
            assert main(["serve", *args]) == 2, args
            err = capsys.readouterr().err
            assert message in err, (args, err)
    for flags, message in [
        (("--max-connections", "0"), "between 1 and 1024"),
        (("--idle-timeout-s", "-3"), "more than 0"),
        (("--max-message-mb", "x"), "whole number"),
    ]:
        with pytest.raises(SystemExit) as done:
            main(["serve", "--protocol", "openpi", *flags])
        assert done.value.code == 2 and message in capsys.readouterr().err


def test_serve_token_from_the_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    proc = _lilo(
        "serve", "--protocol", "openvla-oft", "--port", "0", "--policy", DOUBLE, LILO_SERVE_TOKEN="t0k"
    )
    try:
        url = _serving_url(proc)
        assert url.startswith("http://127.0.0.1:")  # the default bind is loopback only
        monkeypatch.delenv("LILO_POLICY_TOKEN", raising=False)
        refused = remote_policy(url + "?timeout_s=5")
        with pytest.raises(PolicyServerError, match="HTTP 401"):
            refused.act(observation(1))
        monkeypatch.setenv("LILO_POLICY_TOKEN", "t0k")
        accepted = remote_policy(url + "?timeout_s=5")
        accepted.reset("pick up the black bowl")
        obs = observation(1)
        np.testing.assert_allclose(accepted.act(obs), expected_chunk(obs, 1))
        accepted.close()
    finally:
        _stop(proc)
