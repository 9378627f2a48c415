"""``lilo serve``'s servers facing a network: size caps, read and idle timeouts, bounded connections,
clear statuses for bad requests, no tracebacks to clients, and the optional shared token.

Each test drives a server on 127.0.0.1 with raw sockets or lilo's clients; every wait is bounded.
"""

from __future__ import annotations

import socket
import time
from collections.abc import Iterator

import numpy as np
import pytest
import websockets
from remote_doubles import EchoPolicy, observation
from websockets.sync.client import connect

from runtime.interaction.policy import FloatArray, Observation
from runtime.interaction.remote.checkpoints import Checkpoint, load_checkpoint
from runtime.interaction.remote.codecs import msgpack_packb
from runtime.interaction.remote.errors import PolicyServerError, PolicyUnavailable
from runtime.interaction.remote.openpi import OpenPIClient
from runtime.interaction.remote.openvla_oft import OpenVLAOFTClient
from runtime.interaction.remote.servers import (
    OpenPIServer,
    OpenVLAOFTServer,
    ServerLimits,
    make_server,
)
from runtime.interaction.remote.transport import ClientSettings

SETTINGS = ClientSettings(connect_timeout_s=2.0, call_timeout_s=2.0, connect_attempts=1)
LIMITS = ServerLimits(max_message_bytes=2**20, read_timeout_s=0.5, idle_timeout_s=0.8, max_connections=2)


class Failing(EchoPolicy):
    def act(self, observation: Observation) -> FloatArray:
        raise RuntimeError("policy exploded")


@pytest.fixture
def embedded() -> Checkpoint:
    return load_checkpoint("lilo-embedded")


@pytest.fixture
def oft_server(embedded: Checkpoint) -> Iterator[OpenVLAOFTServer]:
    server = make_server("openvla-oft", EchoPolicy, embedded, limits=LIMITS)
    assert isinstance(server, OpenVLAOFTServer)
    with server.start():
        yield server


@pytest.fixture
def openpi_server(embedded: Checkpoint) -> Iterator[OpenPIServer]:
    server = make_server("openpi", EchoPolicy, embedded, limits=LIMITS)
    assert isinstance(server, OpenPIServer)
    with server.start():
        yield server


def _address(url: str) -> tuple[str, int]:
    host, port = url.split("//")[1].split("/")[0].split(":")
    return host, int(port)


def _exchange(server: OpenVLAOFTServer, raw: bytes, wait_s: float = 3.0) -> bytes:
    """Send ``raw`` on a new connection and read until the server closes it (or ``wait_s``)."""
    with socket.create_connection(_address(server.url), timeout=wait_s) as sock:
        sock.sendall(raw)
        received = b""
        deadline = time.monotonic() + wait_s
        while time.monotonic() < deadline:
            try:
                part = sock.recv(65536)
            except TimeoutError:
                break
            if not part:
                break
            received += part
        return received


def _status(reply: bytes) -> int:
    assert reply.startswith(b"HTTP/1."), reply[:100]
    return int(reply.split(b" ", 2)[1])


def test_missing_content_length_is_411(oft_server: OpenVLAOFTServer) -> None:
    reply = _exchange(oft_server, b"POST /act HTTP/1.1\r\nHost: x\r\n\r\n{}")
    assert _status(reply) == 411


def test_negative_content_length_is_400_not_a_hang(oft_server: OpenVLAOFTServer) -> None:
    started = time.monotonic()
    reply = _exchange(oft_server, b"POST /act HTTP/1.1\r\nHost: x\r\nContent-Length: -1\r\n\r\n{}")
    assert _status(reply) == 400 and b"invalid Content-Length" in reply
    assert time.monotonic() - started < 2.0


def test_oversized_request_is_413_before_it_is_read(oft_server: OpenVLAOFTServer) -> None:
    header = f"POST /act HTTP/1.1\r\nHost: x\r\nContent-Length: {2**30}\r\n\r\n".encode()
    reply = _exchange(oft_server, header)  # the gigabyte is announced, never sent
    assert _status(reply) == 413 and b"exceeds the limit of 1048576" in reply


def test_headers_without_a_body_get_408_within_the_read_timeout(oft_server: OpenVLAOFTServer) -> None:
    started = time.monotonic()
    reply = _exchange(oft_server, b"POST /act HTTP/1.1\r\nHost: x\r\nContent-Length: 100\r\n\r\n")
    assert _status(reply) == 408
    assert time.monotonic() - started < LIMITS.read_timeout_s + 1.0


def test_json_bomb_is_400_with_an_answer(oft_server: OpenVLAOFTServer) -> None:
    body = b"[" * 200_000 + b"]" * 200_000
    header = f"POST /act HTTP/1.1\r\nHost: x\r\nContent-Length: {len(body)}\r\n\r\n".encode()
    reply = _exchange(oft_server, header + body)
    assert _status(reply) == 400 and b"too deeply" in reply and b"Traceback" not in reply


def test_idle_connection_is_closed(oft_server: OpenVLAOFTServer) -> None:
    started = time.monotonic()
    assert _exchange(oft_server, b"") == b""  # nothing sent: the server hangs up after the idle timeout
    assert LIMITS.idle_timeout_s - 0.1 < time.monotonic() - started < LIMITS.idle_timeout_s + 1.5


def test_connections_beyond_the_bound_get_503(oft_server: OpenVLAOFTServer) -> None:
    held = [socket.create_connection(_address(oft_server.url), timeout=3.0) for _ in range(2)]
    try:
        time.sleep(0.1)  # both accepted and being served (idle)
        assert _status(_exchange(oft_server, b"", wait_s=2.0)) == 503
    finally:
        for sock in held:
            sock.close()


def test_oft_failures_carry_no_traceback(embedded: Checkpoint) -> None:
    with make_server("openvla-oft", Failing, embedded, limits=LIMITS).start() as server:
        body = b'{"not": "a request"}'
        header = f"POST /act HTTP/1.1\r\nHost: x\r\nContent-Length: {len(body)}\r\n\r\n".encode()
        reply = _exchange(server, header + body, wait_s=1.5)
    assert _status(reply) == 200 and reply.endswith(b'"error"') and b"Traceback" not in reply


@pytest.mark.parametrize("protocol", ["openpi", "openvla-oft"])
def test_token_is_checked_on_every_request(protocol: str, embedded: Checkpoint) -> None:
    limits = ServerLimits(token="s3cret")
    with make_server(protocol, EchoPolicy, embedded, limits=limits).start() as server:  # type: ignore[arg-type]
        if isinstance(server, OpenPIServer):
            assert not OpenPIClient(server.url, embedded, SETTINGS).health()
            assert OpenPIClient(server.url, embedded, SETTINGS, api_key="s3cret").health()
            without = OpenPIClient(server.url, embedded, SETTINGS)
            wrong = OpenPIClient(server.url, embedded, SETTINGS, api_key="guess")
            right = OpenPIClient(server.url, embedded, SETTINGS, api_key="s3cret")
            refused: type[Exception] = PolicyUnavailable
            message = "401"
        else:
            without = OpenVLAOFTClient(server.url, embedded, SETTINGS)  # type: ignore[assignment]
            wrong = OpenVLAOFTClient(server.url, embedded, SETTINGS, api_key="guess")  # type: ignore[assignment]
            right = OpenVLAOFTClient(server.url, embedded, SETTINGS, api_key="s3cret")  # type: ignore[assignment]
            refused, message = PolicyServerError, "HTTP 401"
        for client in (without, wrong):
            with pytest.raises(refused, match=message):
                client.act(observation(1))
            client.close()
        assert right.act(observation(1)).shape == (8, 7)
        assert right.act(observation(2)).shape == (8, 7)  # and on the next request of the connection
        right.close()


def test_openpi_message_over_the_cap_is_refused(openpi_server: OpenPIServer) -> None:
    with connect(openpi_server.url, max_size=None, open_timeout=2.0) as ws:
        ws.recv(timeout=2.0)  # metadata
        ws.send(b"\0" * (2**20 + 1))
        with pytest.raises(websockets.exceptions.ConnectionClosed) as closed:
            ws.recv(timeout=2.0)
    assert closed.value.rcvd is not None and closed.value.rcvd.code == 1009


def test_openpi_idle_connection_is_closed(openpi_server: OpenPIServer) -> None:
    started = time.monotonic()
    with connect(openpi_server.url, open_timeout=2.0) as ws:
        ws.recv(timeout=2.0)  # metadata
        with pytest.raises(websockets.exceptions.ConnectionClosed):
            ws.recv(timeout=LIMITS.idle_timeout_s + 2.0)
    assert time.monotonic() - started < LIMITS.idle_timeout_s + 1.5


def test_openpi_handshake_that_never_comes_is_dropped(openpi_server: OpenPIServer) -> None:
    started = time.monotonic()
    with socket.create_connection(_address(openpi_server.url), timeout=3.0) as sock:
        assert sock.recv(1024) == b""  # the server hangs up after the read timeout
    assert time.monotonic() - started < LIMITS.read_timeout_s + 1.5


def test_openpi_connections_beyond_the_bound_are_refused(openpi_server: OpenPIServer) -> None:
    held = [connect(openpi_server.url, open_timeout=2.0, legacy=True) for _ in range(2)]
    try:
        for ws in held:
            ws.recv(timeout=2.0)
        with pytest.raises(websockets.exceptions.InvalidStatus, match="503"):
            connect(openpi_server.url, open_timeout=2.0, legacy=True)
    finally:
        for ws in held:
            ws.close()


def test_openpi_failures_carry_no_traceback(embedded: Checkpoint) -> None:
    with (
        make_server("openpi", Failing, embedded, limits=LIMITS).start() as server,
        connect(server.url, open_timeout=2.0) as ws,
    ):
        ws.recv(timeout=2.0)
        ws.send(msgpack_packb({"junk": np.zeros(3)}))
        text = ws.recv(timeout=2.0)
        with pytest.raises(websockets.exceptions.ConnectionClosed) as closed:
            ws.recv(timeout=2.0)
    assert isinstance(text, str) and "\n" not in text and "Traceback" not in text
    assert text.startswith("ProtocolError: request lacks key")
    assert closed.value.rcvd is not None and closed.value.rcvd.code == 1011


@pytest.mark.parametrize("protocol", ["openpi", "openvla-oft"])
def test_a_client_reconnects_after_the_idle_timeout(protocol: str, embedded: Checkpoint) -> None:
    limits = ServerLimits(idle_timeout_s=0.3)
    with make_server(protocol, EchoPolicy, embedded, limits=limits).start() as server:  # type: ignore[arg-type]
        if isinstance(server, OpenPIServer):
            client: OpenPIClient | OpenVLAOFTClient = OpenPIClient(server.url, embedded, SETTINGS)
        else:
            client = OpenVLAOFTClient(server.url, embedded, SETTINGS)
        assert client.act(observation(1)).shape == (8, 7)
        time.sleep(1.0)  # the server has closed the idle connection by now
        assert client.act(observation(2)).shape == (8, 7)
        client.close()
