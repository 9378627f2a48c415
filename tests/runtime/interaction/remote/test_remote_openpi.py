"""The openpi websocket client against lilo's server and against fault-injecting fakes (loopback only).

Every failure must be a typed PolicyError within a bounded time, and the client must fail closed: no
partial chunk, and no late reply ever returned by a later call.
"""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest
from remote_doubles import EchoPolicy, expected_chunk, observation
from remote_fakes import FakeOFTServer, FakeOpenPIServer, SilentTcpServer, chunk, send_actions, send_metadata
from websockets.sync.server import ServerConnection

from runtime.interaction.policy import FloatArray, Observation
from runtime.interaction.remote.checkpoints import Checkpoint, load_checkpoint
from runtime.interaction.remote.codecs import msgpack_packb
from runtime.interaction.remote.errors import (
    PolicyServerError,
    PolicyTimeout,
    PolicyUnavailable,
    ProtocolError,
    RemoteConfigError,
)
from runtime.interaction.remote.openpi import OpenPIClient
from runtime.interaction.remote.servers import make_server
from runtime.interaction.remote.transport import ClientSettings

FAST = ClientSettings(
    connect_timeout_s=0.5, call_timeout_s=0.3, first_call_timeout_s=None, connect_attempts=3, backoff_s=0.0
)
PATIENT = FAST.model_copy(update={"call_timeout_s": 5.0})
"""For tests whose fake answers at once: a loaded machine must not turn them into timeouts."""
STALE, FRESH = 9.0, 0.5


def _is_fresh(rows: FloatArray) -> bool:
    """Whether ``rows`` are the FRESH chunk's first five steps in metres and radians."""
    units = np.array([0.05, 0.05, 0.05, 0.5, 0.5, 0.5, 1.0])  # LIBERO's OSC_POSE: 1 unit = 5 cm, 0.5 rad
    return rows.shape == (5, 7) and np.allclose(rows, FRESH * units)


def _nested(depth: int) -> list[object]:
    value: list[object] = []
    for _ in range(depth - 1):
        value = [value]
    return value


@pytest.fixture
def embedded() -> Checkpoint:
    return load_checkpoint("lilo-embedded")


@pytest.fixture
def pi05() -> Checkpoint:
    return load_checkpoint("openpi-pi05-libero")


@pytest.fixture
def libero_obs() -> Observation:
    return observation(1, size=224, agentview_rgb=np.zeros((224, 224, 3), np.uint8))


def test_serves_an_embedded_policy_end_to_end(embedded: Checkpoint) -> None:
    policy = EchoPolicy()
    with (
        make_server("openpi", lambda: policy, embedded).start() as server,
        OpenPIClient(server.url, embedded, PATIENT) as client,
    ):
        assert client.health()
        assert client.connect() == {"lilo_checkpoint": "lilo-embedded"}
        assert client.server_timing == {}
        for execution in range(2):
            client.reset("pick up the black bowl")
            for call in (1, 2, 3):
                obs = observation(10 * execution + call)
                np.testing.assert_allclose(client.act(obs), expected_chunk(obs, call))
            assert client.act(observation(0)).shape == (0, 7)  # done
            assert set(client.server_timing) == {"infer_ms", "prev_total_ms"}
    assert len(policy.resets) == 2  # one per execution, carried by the request's reset flag
    assert policy.observations[0].extras == {}


def test_each_connection_gets_a_policy_of_its_own(embedded: Checkpoint) -> None:
    built: list[EchoPolicy] = []

    def policies() -> EchoPolicy:
        built.append(EchoPolicy())
        return built[-1]

    with (
        make_server("openpi", policies, embedded).start() as server,
        OpenPIClient(server.url, embedded, PATIENT) as a,
        OpenPIClient(server.url, embedded, PATIENT) as b,
    ):
        a.reset("pick up the black bowl")
        b.reset("pick up the black bowl")
        for call in (1, 2, 3):  # interleaved: neither client resets or advances the other's skill
            for client in (a, b):
                obs = observation(call)
                np.testing.assert_allclose(client.act(obs), expected_chunk(obs, call))
    assert len(built) == 2
    assert all(len(p.resets) == 1 and len(p.observations) == 3 for p in built)


def test_health_is_false_without_a_server(embedded: Checkpoint) -> None:
    with FakeOpenPIServer(lambda *_: None, listen=False) as fake:
        assert not OpenPIClient(fake.url, embedded, FAST).health()


def test_refused_first_connections_are_retried(pi05: Checkpoint, libero_obs: Observation) -> None:
    def answer(index: int, ws: ServerConnection, stop: threading.Event) -> None:
        send_metadata(ws)
        ws.recv()
        send_actions(ws, chunk(FRESH, 10, np.float32))

    waits: list[float] = []
    with FakeOpenPIServer(answer, listen=False) as fake:

        def sleep(seconds: float) -> None:
            waits.append(seconds)
            if len(waits) == 2:  # two refused attempts, then the server comes up
                fake.listen()

        client = OpenPIClient(fake.url, pi05, PATIENT.model_copy(update={"backoff_s": 0.01}), sleep=sleep)
        rows = client.act(libero_obs)
        client.close()
    assert waits == [0.01, 0.02]
    assert rows.shape == (5, 7) and _is_fresh(rows)


def test_refused_forever_is_unavailable(pi05: Checkpoint, libero_obs: Observation) -> None:
    waits: list[float] = []
    with FakeOpenPIServer(lambda *_: None, listen=False) as fake:
        client = OpenPIClient(fake.url, pi05, FAST, sleep=waits.append)
        with pytest.raises(
            PolicyUnavailable, match=r"no connection after 3 attempts.*ConnectionRefusedError"
        ):
            client.act(libero_obs)
    assert len(waits) == 2


def test_half_open_handshake_times_out_into_unavailable(pi05: Checkpoint, libero_obs: Observation) -> None:
    settings = FAST.model_copy(update={"connect_timeout_s": 0.2, "connect_attempts": 2})
    with SilentTcpServer() as silent:
        client = OpenPIClient(f"ws://127.0.0.1:{silent.port}", pi05, settings)
        started = time.monotonic()
        with pytest.raises(PolicyUnavailable, match="no connection after 2 attempts"):
            client.act(libero_obs)
    assert time.monotonic() - started < 2.0


def test_late_reply_is_discarded_and_never_executed(pi05: Checkpoint, libero_obs: Observation) -> None:
    late_sent = threading.Event()

    def late_then_fresh(index: int, ws: ServerConnection, stop: threading.Event) -> None:
        send_metadata(ws)
        ws.recv()
        if index == 0:
            stop.wait(0.6)  # twice the client's timeout
            try:
                send_actions(ws, chunk(STALE, 10))
            finally:
                late_sent.set()
            ws.recv()
        else:
            send_actions(ws, chunk(FRESH, 10))

    with FakeOpenPIServer(late_then_fresh) as fake:
        client = OpenPIClient(fake.url, pi05, FAST)
        started = time.monotonic()
        with pytest.raises(PolicyTimeout, match=r"no reply within 0\.3 s"):
            client.act(libero_obs)
        assert time.monotonic() - started < 0.6
        late_sent.wait(2.0)
        rows = client.act(libero_obs)
        client.close()
        assert fake.connections == 2  # the timed-out socket was not reused
    assert _is_fresh(rows)


def test_first_call_gets_the_warm_up_timeout(pi05: Checkpoint, libero_obs: Observation) -> None:
    def slow_first(index: int, ws: ServerConnection, stop: threading.Event) -> None:
        send_metadata(ws)
        ws.recv()
        stop.wait(0.4)
        send_actions(ws, chunk(FRESH, 10))
        ws.recv()
        stop.wait(0.4)
        send_actions(ws, chunk(STALE, 10))

    settings = FAST.model_copy(update={"first_call_timeout_s": 2.0})
    with FakeOpenPIServer(slow_first) as fake:
        client = OpenPIClient(fake.url, pi05, settings)
        assert _is_fresh(client.act(libero_obs))
        with pytest.raises(PolicyTimeout):
            client.act(libero_obs)
        client.close()


def test_drop_mid_request_is_unavailable_then_recovers(pi05: Checkpoint, libero_obs: Observation) -> None:
    def drop_first(index: int, ws: ServerConnection, stop: threading.Event) -> None:
        send_metadata(ws)
        ws.recv()
        if index == 0:
            ws.socket.close()  # no close frame: the TCP connection just ends
            return
        send_actions(ws, chunk(FRESH, 10))

    with FakeOpenPIServer(drop_first) as fake:
        client = OpenPIClient(fake.url, pi05, PATIENT)
        with pytest.raises(PolicyUnavailable, match="connection dropped mid-request"):
            client.act(libero_obs)
        assert _is_fresh(client.act(libero_obs))
        client.close()


def test_never_answering_server_times_out(pi05: Checkpoint, libero_obs: Observation) -> None:
    def never(index: int, ws: ServerConnection, stop: threading.Event) -> None:
        send_metadata(ws)
        ws.recv()
        stop.wait(10.0)

    with FakeOpenPIServer(never) as fake:
        client = OpenPIClient(fake.url, pi05, FAST)
        started = time.monotonic()
        with pytest.raises(PolicyTimeout):
            client.act(libero_obs)
        assert time.monotonic() - started < 1.5


@pytest.mark.parametrize(
    ("reply", "error", "message"),
    [
        ({"actions": chunk(FRESH, 9)}, ProtocolError, r"shape \(10, 7\), got \(9, 7\)"),
        ({"actions": chunk(FRESH, 10)[:, :6]}, ProtocolError, r"got \(10, 6\)"),
        ({"actions": chunk(1, 10, np.int64)}, ProtocolError, "floating point, got dtype int64"),
        ({"actions": chunk(np.inf, 10)}, ProtocolError, "NaN or infinity"),
        ({"actions": chunk(np.nan, 10)}, ProtocolError, "NaN or infinity"),
        ({"actions": np.array(0.5)}, ProtocolError, r"got \(\)"),  # 0-d: an IndexError before
        ({"actions": np.zeros((10, 7, 1))}, ProtocolError, r"got \(10, 7, 1\)"),
        ({"actions": chunk(FRESH, 10), "x": _nested(40)}, ProtocolError, "deeper than 16 levels"),
        (b"\x91" * 2000 + b"\x90", ProtocolError, "not valid msgpack"),  # 2000 nested arrays
        ({"action": chunk(FRESH, 10)}, ProtocolError, r"key 'actions', got \['action'\]"),
        ({"actions": [[0.0] * 7] * 10}, ProtocolError, "must be an array, got list"),
        ([1, 2, 3], ProtocolError, "got list"),
        (b"\xc1", ProtocolError, "not valid msgpack"),
        ("Traceback (most recent call last): KeyError 'observation/image'", PolicyServerError, "KeyError"),
    ],
)
def test_bad_replies_fail_closed(
    pi05: Checkpoint, libero_obs: Observation, reply: object, error: type[Exception], message: str
) -> None:
    def bad_then_good(index: int, ws: ServerConnection, stop: threading.Event) -> None:
        send_metadata(ws)
        ws.recv()
        if index == 0:
            ws.send(reply if isinstance(reply, bytes | str) else msgpack_packb(reply))
            ws.recv()
        else:
            send_actions(ws, chunk(FRESH, 10))

    with FakeOpenPIServer(bad_then_good) as fake:
        client = OpenPIClient(fake.url, pi05, PATIENT)
        with pytest.raises(error, match=message):
            client.act(libero_obs)
        assert _is_fresh(client.act(libero_obs))
        client.close()
        assert fake.connections == 2


def test_error_frame_then_1011_from_lilos_server(embedded: Checkpoint) -> None:
    class Failing(EchoPolicy):
        def act(self, observation: Observation) -> FloatArray:
            raise RuntimeError("policy exploded")

    with make_server("openpi", Failing, embedded).start() as server:
        client = OpenPIClient(server.url, embedded, PATIENT)
        with pytest.raises(PolicyServerError, match="RuntimeError: policy exploded"):
            client.act(observation())
        client.close()


def test_close_code_1011_without_text_frame(pi05: Checkpoint, libero_obs: Observation) -> None:
    def close_1011(index: int, ws: ServerConnection, stop: threading.Event) -> None:
        send_metadata(ws)
        ws.recv()
        ws.close(1011, "inference failed")

    with FakeOpenPIServer(close_1011) as fake, pytest.raises(PolicyServerError, match="inference failed"):
        OpenPIClient(fake.url, pi05, PATIENT).act(libero_obs)


def test_metadata_problems(pi05: Checkpoint, libero_obs: Observation) -> None:
    def text_metadata(index: int, ws: ServerConnection, stop: threading.Event) -> None:
        ws.send("server misconfigured")
        stop.wait(1.0)

    def list_metadata(index: int, ws: ServerConnection, stop: threading.Event) -> None:
        ws.send(msgpack_packb([1, 2]))
        stop.wait(1.0)

    with (
        FakeOpenPIServer(text_metadata) as fake,
        pytest.raises(PolicyServerError, match="instead of metadata"),
    ):
        OpenPIClient(fake.url, pi05, FAST).connect()
    with (
        FakeOpenPIServer(list_metadata) as fake,
        pytest.raises(ProtocolError, match="metadata must be a map"),
    ):
        OpenPIClient(fake.url, pi05, FAST).connect()


def test_wrong_protocol_checkpoint_is_refused() -> None:
    with pytest.raises(RemoteConfigError, match="does not speak the openpi protocol"):
        OpenPIClient("ws://127.0.0.1:1", load_checkpoint("openvla-oft-libero"))


def test_unencodable_observation_is_a_protocol_error(embedded: Checkpoint) -> None:
    with pytest.raises(ProtocolError, match="cannot encode the observation"):
        OpenPIClient("ws://127.0.0.1:1", embedded, FAST).act(observation(thing=object()))


def test_api_key_travels_as_authorization_header(pi05: Checkpoint, libero_obs: Observation) -> None:
    headers: list[str | None] = []

    def record(index: int, ws: ServerConnection, stop: threading.Event) -> None:
        assert ws.request is not None
        headers.append(ws.request.headers.get("Authorization"))
        send_metadata(ws)
        ws.recv()
        send_actions(ws, chunk(FRESH, 10))

    with FakeOpenPIServer(record) as fake, OpenPIClient(fake.url, pi05, PATIENT, api_key="k3y") as client:
        client.act(libero_obs)
    assert headers == ["Api-Key k3y"]


def test_wrong_server_or_address_is_unavailable(pi05: Checkpoint) -> None:
    with FakeOFTServer(lambda *_: None) as http_only:  # answers the upgrade request with HTTP 501
        url = http_only.url.replace("http://", "ws://")
        with pytest.raises(PolicyUnavailable, match=r"handshake refused.*501"):
            OpenPIClient(url, pi05, FAST).connect()
    with pytest.raises(PolicyUnavailable, match="invalid URI"):
        OpenPIClient("127.0.0.1:8000", pi05, FAST).connect()


def test_reply_over_the_size_cap_is_refused_unread(pi05: Checkpoint, libero_obs: Observation) -> None:
    def huge(index: int, ws: ServerConnection, stop: threading.Event) -> None:
        send_metadata(ws)
        ws.recv()
        send_actions(ws, np.zeros((40_000, 7)))  # 2.2 MB
        stop.wait(1.0)

    settings = PATIENT.model_copy(update={"max_reply_bytes": 2**20})
    with (
        FakeOpenPIServer(huge) as fake,
        OpenPIClient(fake.url, pi05, settings) as client,
        pytest.raises(ProtocolError, match=f"exceeds the cap of {2**20} bytes"),
    ):
        client.act(libero_obs)


def test_server_error_is_one_line(pi05: Checkpoint, libero_obs: Observation) -> None:
    def traceback_frame(index: int, ws: ServerConnection, stop: threading.Event) -> None:
        send_metadata(ws)
        ws.recv()
        ws.send("Traceback (most recent call last):\n  File \"x.py\"\nKeyError: 'observation/image'\n")
        ws.close(1011, "Internal server error. Traceback included in previous frame.")

    with (
        FakeOpenPIServer(traceback_frame) as fake,
        OpenPIClient(fake.url, pi05, PATIENT) as client,
        pytest.raises(PolicyServerError) as caught,
    ):
        client.act(libero_obs)
    assert "\n" not in str(caught.value) and str(caught.value).endswith("KeyError: 'observation/image'")


def test_connect_retries_are_reported(
    pi05: Checkpoint, libero_obs: Observation, caplog: pytest.LogCaptureFixture
) -> None:
    with FakeOpenPIServer(lambda *_: None, listen=False) as fake:
        client = OpenPIClient(fake.url, pi05, PATIENT, sleep=lambda _: None)
        with pytest.raises(PolicyUnavailable, match="no connection after 3 attempts"):
            client.act(libero_obs)
    retries = [r.getMessage() for r in caplog.records if "retrying" in r.getMessage()]
    assert len(retries) == 2 and "(attempt 1 of 3)" in retries[0] and "(attempt 2 of 3)" in retries[1]
