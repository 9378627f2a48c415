"""The OpenVLA-OFT HTTP client against lilo's server and against fault-injecting fakes (loopback only)."""

from __future__ import annotations

import json
import threading
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from remote_doubles import EchoPolicy, expected_chunk, observation
from remote_fakes import FakeOFTServer, OFTExchange, SilentTcpServer, chunk

from runtime.interaction.policy import Observation
from runtime.interaction.remote.checkpoints import Checkpoint, load_checkpoint
from runtime.interaction.remote.codecs import json_dumps, json_loads
from runtime.interaction.remote.errors import (
    PolicyServerError,
    PolicyTimeout,
    PolicyUnavailable,
    ProtocolError,
    RemoteConfigError,
)
from runtime.interaction.remote.openvla_oft import OpenVLAOFTClient
from runtime.interaction.remote.servers import make_server
from runtime.interaction.remote.transport import ClientSettings

FAST = ClientSettings(
    connect_timeout_s=0.5, call_timeout_s=0.3, first_call_timeout_s=None, connect_attempts=3, backoff_s=0.0
)
PATIENT = FAST.model_copy(update={"call_timeout_s": 5.0})
"""For tests whose fake answers at once: a loaded machine must not turn them into timeouts."""
STALE = 0.9
FRESH_GRIPPER_OPEN = 1.0  # RLDS: 1 = open, which lilo executes as -1


@pytest.fixture
def oft() -> Checkpoint:
    return load_checkpoint("openvla-oft-libero")


@pytest.fixture
def libero_obs() -> Observation:
    return observation(2, size=64, agentview_rgb=np.zeros((64, 64, 3), np.uint8))


def _fresh(exchange: OFTExchange) -> None:
    exchange.reply_actions(chunk(FRESH_GRIPPER_OPEN))


def _is_fresh(rows: np.ndarray) -> bool:
    units = [0.05, 0.05, 0.05, 0.5, 0.5, 0.5]  # LIBERO's OSC_POSE: 1 unit = 5 cm, 0.5 rad
    return rows.shape == (8, 7) and bool(
        np.allclose(rows[:, :6], np.multiply(FRESH_GRIPPER_OPEN, units)) and (rows[:, 6] == -1).all()
    )


@pytest.mark.parametrize("double_encode", [False, True])
def test_serves_an_embedded_policy_end_to_end(double_encode: bool) -> None:
    embedded = load_checkpoint("lilo-embedded")
    policy = EchoPolicy()
    with make_server("openvla-oft", lambda: policy, embedded).start() as server:
        client = OpenVLAOFTClient(server.url, embedded, PATIENT, double_encode=double_encode)
        client.reset("pick up the black bowl")
        for call in (1, 2, 3):
            obs = observation(call, held_category="bowl")
            np.testing.assert_allclose(client.act(obs), expected_chunk(obs, call))
        assert client.act(observation(0)).shape == (0, 7)
        client.close()
    assert policy.resets == ["pick up the black bowl"]
    assert policy.observations[0].extras == {"held_category": "bowl"}
    sent = observation(1).T_world_ee
    assert sent is not None and policy.observations[0].T_world_ee is not None
    np.testing.assert_allclose(policy.observations[0].T_world_ee, sent)


def test_oft_gripper_convention_survives_the_round_trip(
    oft: Checkpoint, libero_obs: Observation, tmp_path: Path
) -> None:
    # A LiLo-style OFT checkpoint (object-frame state) that lilo's server can rebuild observations for:
    # the server turns the policy's -1/+1 gripper into RLDS 0..1, the client's post-processing undoes it.
    data = oft.model_dump(mode="json")
    data["observation"]["state_layout"] = ["ee_pos_obj_m", "ee_axisangle_obj_rad", "gripper_qpos_m"]
    # EchoPolicy's motions exceed one OSC unit: this fine-tune answers metres and radians.
    data["actions"]["postprocess"] = ["gripper_01_to_pm1", "gripper_sign", "gripper_invert"]
    path = tmp_path / "oft-lilo.yaml"
    path.write_text(yaml.safe_dump(data))
    oft = load_checkpoint(str(path))
    policy = EchoPolicy()
    with make_server("openvla-oft", lambda: policy, oft).start() as server:
        client = OpenVLAOFTClient(server.url, oft, PATIENT)
        np.testing.assert_allclose(client.act(libero_obs), expected_chunk(libero_obs, 1))
        np.testing.assert_allclose(client.act(libero_obs), expected_chunk(libero_obs, 2))
        client.close()


def test_request_is_what_the_oft_server_reads(oft: Checkpoint, libero_obs: Observation) -> None:
    bodies: list[bytes] = []

    def record(index: int, exchange: OFTExchange, stop: threading.Event) -> None:
        bodies.append(exchange.body)
        _fresh(exchange)

    with FakeOFTServer(record) as fake, OpenVLAOFTClient(fake.url, oft, PATIENT) as client:
        client.act(libero_obs)
    raw = json.loads(bodies[0])
    assert list(raw) == ["full_image", "wrist_image", "state", "instruction"]
    assert raw["wrist_image"]["dtype"] == "|u1" and raw["wrist_image"]["shape"] == [64, 64, 3]
    assert raw["state"]["dtype"] == "<f8" and raw["state"]["shape"] == [8]
    assert raw["instruction"] == "pick up the black bowl"


def test_double_encoded_request_and_reply(oft: Checkpoint, libero_obs: Observation) -> None:
    def double(index: int, exchange: OFTExchange, stop: threading.Event) -> None:
        body = json.loads(exchange.body)
        assert list(body) == ["encoded"] and isinstance(body["encoded"], str)
        assert json_loads(body["encoded"])["state"].shape == (8,)
        exchange.reply(json.dumps(json_dumps(list(chunk(FRESH_GRIPPER_OPEN)))))

    with (
        FakeOFTServer(double) as fake,
        OpenVLAOFTClient(fake.url, oft, PATIENT, double_encode=True) as client,
    ):
        assert _is_fresh(client.act(libero_obs))


def test_refused_first_connections_are_retried(oft: Checkpoint, libero_obs: Observation) -> None:
    waits: list[float] = []
    with FakeOFTServer(lambda i, ex, stop: _fresh(ex), listen=False) as fake:

        def sleep(seconds: float) -> None:
            waits.append(seconds)
            if len(waits) == 2:
                fake.listen()

        client = OpenVLAOFTClient(fake.url, oft, PATIENT.model_copy(update={"backoff_s": 0.01}), sleep=sleep)
        assert _is_fresh(client.act(libero_obs))
        client.close()
    assert waits == [0.01, 0.02]


def test_refused_forever_is_unavailable(oft: Checkpoint, libero_obs: Observation) -> None:
    waits: list[float] = []
    with (
        FakeOFTServer(lambda i, ex, stop: _fresh(ex), listen=False) as fake,
        pytest.raises(PolicyUnavailable, match="no connection after 3 attempts"),
    ):
        OpenVLAOFTClient(fake.url, oft, FAST, sleep=waits.append).act(libero_obs)
    assert len(waits) == 2


def test_late_reply_is_discarded_and_never_executed(oft: Checkpoint, libero_obs: Observation) -> None:
    def late_then_fresh(index: int, exchange: OFTExchange, stop: threading.Event) -> None:
        if index == 0:
            stop.wait(0.6)
            exchange.reply_actions(chunk(STALE))
        else:
            _fresh(exchange)

    with FakeOFTServer(late_then_fresh) as fake:
        client = OpenVLAOFTClient(fake.url, oft, FAST)
        started = time.monotonic()
        with pytest.raises(PolicyTimeout, match=r"no reply within 0\.3 s"):
            client.act(libero_obs)
        assert time.monotonic() - started < 0.6
        rows = client.act(libero_obs)
        client.close()
    assert _is_fresh(rows)


def test_trickled_reply_hits_the_call_deadline(oft: Checkpoint, libero_obs: Observation) -> None:
    def trickle(index: int, exchange: OFTExchange, stop: threading.Event) -> None:
        text = json_dumps(list(chunk(STALE))).encode()
        exchange.handler.send_response(200)
        exchange.handler.send_header("Content-Length", str(len(text)))
        exchange.handler.end_headers()
        for i in range(0, len(text), 64):
            exchange.handler.wfile.write(text[i : i + 64])
            exchange.handler.wfile.flush()
            if stop.wait(0.1):
                return

    with FakeOFTServer(trickle) as fake:
        started = time.monotonic()
        with pytest.raises(PolicyTimeout, match=r"no reply within 0\.3 s"):
            OpenVLAOFTClient(fake.url, oft, FAST).act(libero_obs)
        # Every read waits only for what is left of the call's deadline.
        assert time.monotonic() - started < 1.0


def test_drop_mid_request_and_truncated_reply(oft: Checkpoint, libero_obs: Observation) -> None:
    def drop_then_truncate_then_fresh(index: int, exchange: OFTExchange, stop: threading.Event) -> None:
        if index == 0:
            exchange.drop()
        elif index == 1:
            exchange.reply(json_dumps(list(chunk(STALE)))[:100], declared_length=2000)
            exchange.drop()
        else:
            _fresh(exchange)

    with FakeOFTServer(drop_then_truncate_then_fresh) as fake:
        client = OpenVLAOFTClient(fake.url, oft, FAST)
        with pytest.raises(PolicyUnavailable, match="mid-request"):
            client.act(libero_obs)
        with pytest.raises(PolicyUnavailable, match="mid-request"):
            client.act(libero_obs)
        assert _is_fresh(client.act(libero_obs))
        client.close()


def _never(index: int, exchange: OFTExchange, stop: threading.Event) -> None:
    stop.wait(10.0)


def test_never_answering_server_times_out(oft: Checkpoint, libero_obs: Observation) -> None:
    with FakeOFTServer(_never) as fake:
        started = time.monotonic()
        with pytest.raises(PolicyTimeout):
            OpenVLAOFTClient(fake.url, oft, FAST).act(libero_obs)
        assert time.monotonic() - started < 1.0


def test_half_open_server_times_out(oft: Checkpoint, libero_obs: Observation) -> None:
    with SilentTcpServer() as silent:
        started = time.monotonic()
        with pytest.raises(PolicyTimeout):
            OpenVLAOFTClient(f"http://127.0.0.1:{silent.port}/act", oft, FAST).act(libero_obs)
        assert time.monotonic() - started < 1.0


@pytest.mark.parametrize(
    ("body", "status", "error", "message"),
    [
        ('"error"', 200, PolicyServerError, "reported an error"),
        ('{"detail": "Not Found"}', 404, PolicyServerError, "HTTP 404"),
        ("Internal Server Error", 500, PolicyServerError, "HTTP 500: Internal Server Error"),
        ("<html>", 200, ProtocolError, "not valid JSON"),
        (json_dumps(list(chunk(0.5, 9))), 200, ProtocolError, r"shape \(8, 7\), got \(9, 7\)"),
        (json_dumps(list(chunk(0.5)[:, :6])), 200, ProtocolError, r"got \(8, 6\)"),
        (json_dumps(list(chunk(1, dtype=np.int64))), 200, ProtocolError, "1-D floating-point"),
        (json_dumps([np.zeros(7), np.zeros(6)]), 200, ProtocolError, "rows differ in shape"),
        (json_dumps([[0.0] * 7] * 8), 200, ProtocolError, "1-D floating-point json-numpy arrays"),
        (json_dumps({"actions": chunk(0.5)}), 200, ProtocolError, "must be an array, got dict"),
        (json_dumps(list(chunk(np.nan))), 200, ProtocolError, "NaN or infinity"),
        (json_dumps([]), 200, ProtocolError, r"got \(0, 7\)"),
        (json_dumps(np.array(0.5)), 200, ProtocolError, "must be an array, got float64"),
        (json_dumps(np.zeros((8, 7, 1))), 200, ProtocolError, r"got \(8, 7, 1\)"),
        ("[" * 100_000 + "]" * 100_000, 200, ProtocolError, "too deeply"),  # a RecursionError before
        ("[" * 40 + "]" * 40, 200, ProtocolError, "deeper than 16 levels"),
        ("Internal Server Error\nTraceback (most recent call last)", 500, PolicyServerError, "HTTP 500"),
    ],
)
def test_bad_replies_fail_closed(
    oft: Checkpoint, libero_obs: Observation, body: str, status: int, error: type[Exception], message: str
) -> None:
    def bad_then_good(index: int, exchange: OFTExchange, stop: threading.Event) -> None:
        if index == 0:
            exchange.reply(body, status)
        else:
            _fresh(exchange)

    with FakeOFTServer(bad_then_good) as fake:
        client = OpenVLAOFTClient(fake.url, oft, PATIENT)
        with pytest.raises(error, match=message):
            client.act(libero_obs)
        assert _is_fresh(client.act(libero_obs))
        client.close()


def test_lilos_server_answers_error_for_bad_requests(oft: Checkpoint) -> None:
    embedded = load_checkpoint("lilo-embedded")
    with make_server("openvla-oft", EchoPolicy, embedded).start() as server:
        # A client speaking another checkpoint's keys: the server answers "error", status 200, as OFT does.
        client = OpenVLAOFTClient(server.url, oft, PATIENT)
        with pytest.raises(PolicyServerError, match="reported an error"):
            client.act(observation(agentview_rgb=np.zeros((8, 8, 3), np.uint8)))
        client.close()


def test_wrong_protocol_checkpoint_is_refused() -> None:
    with pytest.raises(RemoteConfigError, match="does not speak the openvla-oft protocol"):
        OpenVLAOFTClient("http://127.0.0.1:1/act", load_checkpoint("openpi-pi05-libero"))


def test_reply_over_the_size_cap_is_refused(oft: Checkpoint, libero_obs: Observation) -> None:
    def huge(index: int, exchange: OFTExchange, stop: threading.Event) -> None:
        if index == 0:
            exchange.reply(" " * 3 * 2**20)  # declared in Content-Length: refused before it is read
        else:  # no Content-Length: the cap holds on the bytes as they arrive
            exchange.handler.send_response(200)
            exchange.handler.send_header("Connection", "close")
            exchange.handler.end_headers()
            for _ in range(64):
                exchange.handler.wfile.write(b" " * 65536)
            exchange.handler.close_connection = True

    settings = PATIENT.model_copy(update={"max_reply_bytes": 2**20})
    with FakeOFTServer(huge) as fake:
        client = OpenVLAOFTClient(fake.url, oft, settings)
        with pytest.raises(ProtocolError, match=r"reply of \d+ bytes exceeds the cap of 1048576"):
            client.act(libero_obs)
        with pytest.raises(ProtocolError, match="reply exceeds the cap of 1048576 bytes"):
            client.act(libero_obs)


def test_first_timeout_is_spent_by_a_failed_first_call(oft: Checkpoint, libero_obs: Observation) -> None:
    # Once the first call has been tried, every call gets the ordinary limit, even if none succeeded.
    settings = FAST.model_copy(update={"first_call_timeout_s": 0.6})
    with FakeOFTServer(_never) as fake:
        client = OpenVLAOFTClient(fake.url, oft, settings)
        for limit in (0.6, 0.3):
            started = time.monotonic()
            with pytest.raises(PolicyTimeout, match=f"no reply within {limit:g} s"):
                client.act(libero_obs)
            assert time.monotonic() - started < limit + 1.0
