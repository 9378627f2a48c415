"""Loopback servers that offer any :class:`SkillPolicy` over the openpi or OpenVLA-OFT wire format.

They are what ``lilo serve`` runs, so that the interpreter can drive its embedded policies through the
same network path as a real checkpoint. Both follow their upstream server's observable behaviour
(vla_protocols.md §1.1-1.4, §2.1-2.6): openpi sends metadata first, answers ``GET /healthz`` and
reports failures as a text frame then close code 1011; OpenVLA-OFT answers ``POST /act`` and reports
failures as the JSON string ``"error"`` with status 200. Unlike the upstream servers, they bound what a
client can make them hold (:class:`ServerLimits`: message size, read and idle time, connections), send
no traceback to a client (one line naming the error; the traceback goes to the log), and can require a
shared token on every request.
"""

from __future__ import annotations

import hmac
import json
import logging
import threading
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any

import websockets
from websockets.http11 import Request, Response
from websockets.sync.server import Server, ServerConnection, serve

from runtime.interaction.policy import FloatArray, SkillPolicy
from runtime.interaction.remote.adapters import check_servable, decode_observation, wire_actions
from runtime.interaction.remote.checkpoints import Checkpoint
from runtime.interaction.remote.checkpoints import Protocol as WireProtocol
from runtime.interaction.remote.codecs import json_dumps, json_loads, msgpack_packb, msgpack_unpackb
from runtime.interaction.remote.errors import ProtocolError, RemoteConfigError
from runtime.interaction.remote.transport import check_nesting, one_line

LOG = logging.getLogger(__name__)

OPENPI_ERROR_REASON = "Internal server error. Error included in previous frame."
TRY_AGAIN_LATER = 1013
"""Websocket close code of a connection refused because the server holds ``max_connections``."""
UNAUTHORISED = "a valid Authorization: Api-Key header is needed"
MAX_REQUEST_NESTING = 16
"""Deepest nesting of maps and lists accepted in a decoded request."""


@dataclass(frozen=True)
class ServerLimits:
    """What one client may make a server hold, and the shared token it may require.

    Attributes:
        max_message_bytes: largest request accepted (an HTTP body, a websocket message); larger ones get
            413 (HTTP) or close code 1009 (websocket) before they are read.
        read_timeout_s: how long an HTTP request body may take to arrive whole once its headers are in
            (408 after it), and a websocket opening handshake.
        idle_timeout_s: how long a connection may wait for its next request before it is closed, and
            the limit of each read of an HTTP request's headers (for a websocket, the time within which
            the next whole message must arrive).
        max_connections: connections served at once; more are refused (HTTP 503, websocket 503 at the
            handshake or close code 1013).
        token: when set, every request must carry ``Authorization: Api-Key <token>`` (401 otherwise).
    """

    max_message_bytes: int = 16 * 2**20
    read_timeout_s: float = 10.0
    idle_timeout_s: float = 60.0
    max_connections: int = 16
    token: str | None = None

    def authorised(self, header: str | None) -> bool:
        """Whether an ``Authorization`` header value carries the token (always true without one)."""
        if self.token is None:
            return True
        return hmac.compare_digest((header or "").encode(), f"Api-Key {self.token}".encode())


class _Slots:
    """A count of connections being served, bounded by ``limit``."""

    def __init__(self, limit: int) -> None:
        self.limit = limit
        self._held = 0
        self._lock = threading.Lock()

    def full(self) -> bool:
        with self._lock:
            return self._held >= self.limit

    def take(self) -> bool:
        with self._lock:
            if self._held >= self.limit:
                return False
            self._held += 1
            return True

    def give(self) -> None:
        with self._lock:
            self._held -= 1


def error_line(exc: BaseException) -> str:
    """What a client is told of a failure: the exception's type and first line, never a traceback."""
    return one_line(f"{type(exc).__name__}: {exc}")


class PolicyHost:
    """One served policy session: rebuilds each request's Observation, resets on new skill executions,
    answers the chunk in the checkpoint's wire convention. Requests are served one at a time.

    An openpi server gives every websocket connection a host of its own (a policy built for it), so
    that two clients never reset or advance each other's skill; an OpenVLA-OFT server has no sessions
    (HTTP requests carry none) and serves every request from one host."""

    def __init__(self, policy: SkillPolicy, checkpoint: Checkpoint) -> None:
        """Serve ``policy`` with ``checkpoint``'s keys and conventions.

        Raises:
            RemoteConfigError: a server cannot rebuild an Observation from this checkpoint's requests.
        """
        check_servable(checkpoint)
        self.policy = policy
        self.checkpoint = checkpoint
        self._lock = threading.Lock()
        self._instruction: str | None = None

    def infer(self, request: Any) -> FloatArray:
        """The wire-convention chunk (H, 7) float64 for one decoded request.

        Raises:
            ProtocolError: the request or the policy's chunk does not fit the checkpoint.
        """
        obs, reset = decode_observation(self.checkpoint, request)
        with self._lock:
            # Without a reset flag in the protocol, a new instruction is the only sign of a new skill.
            new_instruction = (
                self.checkpoint.observation.reset_key is None and obs.instruction != self._instruction
            )
            if reset or self._instruction is None or new_instruction:
                self.policy.reset(obs.instruction)
            self._instruction = obs.instruction
            actions = self.policy.act(obs)
        return wire_actions(self.checkpoint.actions, actions)


class OpenPIServer:
    """openpi-compatible websocket server: metadata frame first, then one binary reply per binary request."""

    def __init__(
        self,
        hosts: Callable[[], PolicyHost],
        bind: str = "127.0.0.1",
        port: int = 0,
        metadata: Mapping[str, Any] | None = None,
        limits: ServerLimits | None = None,
    ) -> None:
        """Bind ``bind:port`` (0: any free port) now; serve from :meth:`start` or :meth:`serve_forever`.

        ``hosts`` builds the policy session of each new connection (before its metadata frame)."""
        self.hosts = hosts
        self.metadata = dict(metadata or {})
        self.limits = limits or ServerLimits()
        self._slots = _Slots(self.limits.max_connections)
        self._server: Server = serve(
            self._handle,
            bind,
            port,
            compression=None,
            max_size=self.limits.max_message_bytes,
            open_timeout=self.limits.read_timeout_s,
            ping_interval=None,  # idle clients are closed by the idle timeout instead
            process_request=self._process_request,
        )
        self._thread: threading.Thread | None = None

    @property
    def url(self) -> str:
        """``ws://host:port`` of the listening socket."""
        host, port = self._server.socket.getsockname()[:2]
        return f"ws://{host}:{port}"

    def _process_request(self, connection: ServerConnection, request: Request) -> Response | None:
        if not self.limits.authorised(request.headers.get("Authorization")):
            return connection.respond(HTTPStatus.UNAUTHORIZED, UNAUTHORISED + "\n")
        if request.path == "/healthz":
            return connection.respond(HTTPStatus.OK, "OK\n")
        if self._slots.full():
            return connection.respond(HTTPStatus.SERVICE_UNAVAILABLE, "too many connections\n")
        return None

    def _handle(self, ws: ServerConnection) -> None:
        if not self._slots.take():  # the handshake check raced with another connection
            ws.close(TRY_AGAIN_LATER, "too many connections")
            return
        try:
            self._serve(ws)
        finally:
            self._slots.give()

    def _serve(self, ws: ServerConnection) -> None:
        prev_total_ms: float | None = None
        try:
            try:
                host = self.hosts()
            except Exception as exc:  # a policy that cannot be built for this connection
                LOG.exception("openpi connection: building its policy failed")
                ws.send(error_line(exc))
                ws.close(1011, OPENPI_ERROR_REASON)
                return
            ws.send(msgpack_packb(self.metadata))
            while True:
                try:
                    frame = ws.recv(timeout=self.limits.idle_timeout_s)
                except TimeoutError:
                    ws.close(1000, "idle timeout")
                    return
                started = time.monotonic()
                try:
                    if isinstance(frame, str):
                        raise ProtocolError("requests must be binary msgpack frames")
                    request = msgpack_unpackb(frame)
                    check_nesting(request, MAX_REQUEST_NESTING)
                    actions = host.infer(request)
                    infer_ms = 1000.0 * (time.monotonic() - started)
                    server_timing = {"infer_ms": infer_ms}
                    if prev_total_ms is not None:
                        server_timing["prev_total_ms"] = prev_total_ms
                    reply = {
                        "actions": actions,
                        "policy_timing": {"infer_ms": infer_ms},
                        "server_timing": server_timing,
                    }
                    ws.send(msgpack_packb(reply))
                except websockets.exceptions.ConnectionClosed:
                    raise
                except Exception as exc:  # every failure is reported, as openpi's server does, in one line
                    LOG.exception("openpi request failed")
                    ws.send(error_line(exc))
                    ws.close(1011, OPENPI_ERROR_REASON)
                    return
                prev_total_ms = 1000.0 * (time.monotonic() - started)
        except websockets.exceptions.ConnectionClosed:
            return

    def serve_forever(self) -> None:
        """Serve until :meth:`close` is called from another thread."""
        self._server.serve_forever()

    def start(self) -> OpenPIServer:
        """Serve from a background thread; returns self."""
        self._thread = threading.Thread(target=self.serve_forever, name="openpi-server", daemon=True)
        self._thread.start()
        return self

    def close(self) -> None:
        """Stop listening, close open connections, and wait for their handlers."""
        self._server.shutdown()
        if self._thread is not None:
            self._thread.join()

    def __enter__(self) -> OpenPIServer:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()


class _RequestTooSlow(Exception):
    """A request body did not arrive whole within the read timeout."""


def _oft_handler(host: PolicyHost, limits: ServerLimits) -> type[BaseHTTPRequestHandler]:
    class Handler(BaseHTTPRequestHandler):
        protocol_version = "HTTP/1.1"  # keep-alive, as uvicorn
        disable_nagle_algorithm = True  # headers and body go out as separate writes
        timeout = limits.idle_timeout_s  # socket timeout while waiting for the next request line

        def log_message(self, format: str, *args: Any) -> None:
            LOG.debug("%s " + format, self.address_string(), *args)

        def _reply(self, status: HTTPStatus, body: str, *, close: bool = False) -> None:
            data = body.encode("utf-8")
            self.send_response(status)
            self.send_header("Content-Type", "application/json")
            self.send_header("Content-Length", str(len(data)))
            if close:
                self.send_header("Connection", "close")
                self.close_connection = True
            self.end_headers()
            self.wfile.write(data)

        def _fail(self, status: HTTPStatus, detail: str) -> None:
            # The rest of a refused request is never read, so the connection cannot carry another.
            self._reply(status, json.dumps({"detail": detail}), close=True)

        def _body(self, length: int) -> bytes:
            """The request body, read under one deadline for all of it."""
            deadline = time.monotonic() + limits.read_timeout_s
            parts: list[bytes] = []
            left = length
            while left:
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    raise _RequestTooSlow
                self.connection.settimeout(remaining)
                try:
                    part = self.rfile.read1(min(left, 65536))
                except TimeoutError as exc:
                    raise _RequestTooSlow from exc
                if not part:
                    raise ConnectionResetError("the client closed the connection mid-body")
                parts.append(part)
                left -= len(part)
            self.connection.settimeout(limits.idle_timeout_s)
            return b"".join(parts)

        def do_GET(self) -> None:
            if not limits.authorised(self.headers.get("Authorization")):
                self._fail(HTTPStatus.UNAUTHORIZED, UNAUTHORISED)
                return
            self._fail(HTTPStatus.METHOD_NOT_ALLOWED, "use POST /act")

        def do_POST(self) -> None:
            if not limits.authorised(self.headers.get("Authorization")):
                self._fail(HTTPStatus.UNAUTHORIZED, UNAUTHORISED)
                return
            if self.path != "/act":
                self._fail(HTTPStatus.NOT_FOUND, "Not Found")
                return
            declared = self.headers.get("Content-Length")
            if declared is None or self.headers.get("Transfer-Encoding"):
                self._fail(HTTPStatus.LENGTH_REQUIRED, "a Content-Length header is needed")
                return
            if not declared.strip().isdigit():
                self._fail(HTTPStatus.BAD_REQUEST, f"invalid Content-Length {declared!r}")
                return
            length = int(declared)
            if length > limits.max_message_bytes:
                self._fail(
                    HTTPStatus.REQUEST_ENTITY_TOO_LARGE,
                    f"request of {length} bytes exceeds the limit of {limits.max_message_bytes}",
                )
                return
            try:
                raw = self._body(length)
            except _RequestTooSlow:
                self._fail(HTTPStatus.REQUEST_TIMEOUT, f"request not complete in {limits.read_timeout_s:g} s")
                return
            try:
                body = json_loads(raw)
                check_nesting(body, MAX_REQUEST_NESTING)
            except ProtocolError as exc:
                self._fail(HTTPStatus.BAD_REQUEST, f"unreadable request body: {exc}")
                return
            double = isinstance(body, dict) and set(body) == {"encoded"}
            try:
                request = json_loads(body["encoded"]) if double else body
                check_nesting(request, MAX_REQUEST_NESTING)
                rows = list(host.infer(request))
                answer = json_dumps(json_dumps(rows)) if double else json_dumps(rows)
            except Exception:  # the OFT server answers "error" for every failure
                LOG.exception("OpenVLA-OFT request failed")
                answer = json.dumps("error")
            self._reply(HTTPStatus.OK, answer)

    return Handler


class _BoundedHTTPServer(ThreadingHTTPServer):
    """A threading HTTP server that serves at most ``slots.limit`` connections at once (503 beyond)."""

    daemon_threads = True

    def __init__(
        self, address: tuple[str, int], handler: type[BaseHTTPRequestHandler], slots: _Slots
    ) -> None:
        self.slots = slots
        super().__init__(address, handler)

    def process_request(self, request: Any, client_address: Any) -> None:
        if not self.slots.take():
            try:
                request.settimeout(1.0)
                request.sendall(
                    b"HTTP/1.1 503 Service Unavailable\r\nContent-Type: application/json\r\n"
                    b'Content-Length: 34\r\nConnection: close\r\n\r\n{"detail": "too many connections"}'
                )
            except OSError:
                pass
            self.shutdown_request(request)
            return
        super().process_request(request, client_address)

    def process_request_thread(self, request: Any, client_address: Any) -> None:
        try:
            super().process_request_thread(request, client_address)
        finally:
            self.slots.give()


class OpenVLAOFTServer:
    """OpenVLA-OFT-compatible HTTP server: ``POST /act`` with json-numpy, plain or double-encoded."""

    def __init__(
        self, host: PolicyHost, bind: str = "127.0.0.1", port: int = 0, limits: ServerLimits | None = None
    ) -> None:
        """Bind ``bind:port`` (0: any free port) now; serve from :meth:`start` or :meth:`serve_forever`."""
        self.host = host
        self.limits = limits or ServerLimits()
        self._server = _BoundedHTTPServer(
            (bind, port), _oft_handler(host, self.limits), _Slots(self.limits.max_connections)
        )
        self._thread: threading.Thread | None = None

    @property
    def url(self) -> str:
        """``http://host:port/act`` of the listening socket."""
        host, port = self._server.server_address[:2]
        return f"http://{host!s}:{port}/act"

    def serve_forever(self) -> None:
        """Serve until :meth:`close` is called from another thread."""
        self._server.serve_forever(poll_interval=0.05)

    def start(self) -> OpenVLAOFTServer:
        """Serve from a background thread; returns self."""
        self._thread = threading.Thread(target=self.serve_forever, name="oft-server", daemon=True)
        self._thread.start()
        return self

    def close(self) -> None:
        """Stop serving and release the socket."""
        if self._thread is not None:
            self._server.shutdown()
            self._thread.join()
        self._server.server_close()

    def __enter__(self) -> OpenVLAOFTServer:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()


def make_server(
    protocol: WireProtocol,
    policies: Callable[[], SkillPolicy],
    checkpoint: Checkpoint,
    bind: str = "127.0.0.1",
    port: int = 0,
    limits: ServerLimits | None = None,
) -> OpenPIServer | OpenVLAOFTServer:
    """A server speaking ``protocol`` with ``checkpoint``'s conventions, already listening.

    ``policies`` builds a policy (a class or any factory): one now, which an OpenVLA-OFT server serves
    every request with (and which shows a broken factory before anything listens), then one for each
    openpi connection after the first.

    Raises:
        RemoteConfigError: the checkpoint does not describe this protocol or cannot be served.
        OSError: the address cannot be bound.
    """
    if protocol not in checkpoint.protocols:
        raise RemoteConfigError(f"checkpoint {checkpoint.name!r} does not speak the {protocol} protocol")
    first = [PolicyHost(policies(), checkpoint)]
    if protocol == "openpi":
        lock = threading.Lock()

        def hosts() -> PolicyHost:
            with lock:
                if first:
                    return first.pop()
            return PolicyHost(policies(), checkpoint)

        return OpenPIServer(hosts, bind, port, metadata={"lilo_checkpoint": checkpoint.name}, limits=limits)
    return OpenVLAOFTServer(first[0], bind, port, limits)
