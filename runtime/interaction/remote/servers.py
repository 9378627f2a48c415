"""Loopback servers that offer any :class:`SkillPolicy` over the openpi or OpenVLA-OFT wire format.

They are what ``lilo serve`` runs, so that the interpreter can drive its embedded policies through the
same network path as a real checkpoint. Both follow their upstream server's observable behaviour
(vla_protocols.md §1.1-1.4, §2.1-2.6): openpi sends metadata first, answers ``GET /healthz`` and
reports failures as a text frame then close code 1011; OpenVLA-OFT answers ``POST /act`` and reports
failures as the JSON string ``"error"`` with status 200.
"""

from __future__ import annotations

import json
import logging
import threading
import time
import traceback
from collections.abc import Mapping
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

LOG = logging.getLogger(__name__)

OPENPI_ERROR_REASON = "Internal server error. Traceback included in previous frame."


class PolicyHost:
    """One served policy: rebuilds each request's Observation, resets on new skill executions, answers
    the chunk in the checkpoint's wire convention. Requests are served one at a time."""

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
        host: PolicyHost,
        bind: str = "127.0.0.1",
        port: int = 0,
        metadata: Mapping[str, Any] | None = None,
    ) -> None:
        """Bind ``bind:port`` (0: any free port) now; serve from :meth:`start` or :meth:`serve_forever`."""
        self.host = host
        self.metadata = dict(metadata or {})
        self._server: Server = serve(
            self._handle,
            bind,
            port,
            compression=None,
            max_size=None,
            process_request=self._health_check,
        )
        self._thread: threading.Thread | None = None

    @property
    def url(self) -> str:
        """``ws://host:port`` of the listening socket."""
        host, port = self._server.socket.getsockname()[:2]
        return f"ws://{host}:{port}"

    @staticmethod
    def _health_check(connection: ServerConnection, request: Request) -> Response | None:
        if request.path == "/healthz":
            return connection.respond(HTTPStatus.OK, "OK\n")
        return None

    def _handle(self, ws: ServerConnection) -> None:
        prev_total_ms: float | None = None
        try:
            ws.send(msgpack_packb(self.metadata))
            while True:
                frame = ws.recv()
                started = time.monotonic()
                try:
                    if isinstance(frame, str):
                        raise ProtocolError("requests must be binary msgpack frames")
                    actions = self.host.infer(msgpack_unpackb(frame))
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
                except Exception:  # every failure is reported to the client, as openpi's server does
                    LOG.exception("openpi request failed")
                    ws.send(traceback.format_exc())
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


def _oft_handler(host: PolicyHost) -> type[BaseHTTPRequestHandler]:
    class Handler(BaseHTTPRequestHandler):
        protocol_version = "HTTP/1.1"  # keep-alive, as uvicorn
        disable_nagle_algorithm = True  # headers and body go out as separate writes

        def log_message(self, format: str, *args: Any) -> None:
            LOG.debug("%s " + format, self.address_string(), *args)

        def _reply(self, status: HTTPStatus, body: str) -> None:
            data = body.encode("utf-8")
            self.send_response(status)
            self.send_header("Content-Type", "application/json")
            self.send_header("Content-Length", str(len(data)))
            self.end_headers()
            self.wfile.write(data)

        def do_POST(self) -> None:
            if self.path != "/act":
                self._reply(HTTPStatus.NOT_FOUND, json.dumps({"detail": "Not Found"}))
                return
            try:
                length = int(self.headers.get("Content-Length", ""))
                body = json_loads(self.rfile.read(length))
            except (ValueError, ProtocolError) as exc:
                self._reply(HTTPStatus.BAD_REQUEST, json.dumps({"detail": f"unreadable request body: {exc}"}))
                return
            double = isinstance(body, dict) and set(body) == {"encoded"}
            try:
                request = json_loads(body["encoded"]) if double else body
                rows = list(host.infer(request))
                answer = json_dumps(json_dumps(rows)) if double else json_dumps(rows)
            except Exception:  # the OFT server answers "error" for every failure
                LOG.exception("OpenVLA-OFT request failed")
                answer = json.dumps("error")
            self._reply(HTTPStatus.OK, answer)

    return Handler


class OpenVLAOFTServer:
    """OpenVLA-OFT-compatible HTTP server: ``POST /act`` with json-numpy, plain or double-encoded."""

    def __init__(self, host: PolicyHost, bind: str = "127.0.0.1", port: int = 0) -> None:
        """Bind ``bind:port`` (0: any free port) now; serve from :meth:`start` or :meth:`serve_forever`."""
        self.host = host
        self._server = ThreadingHTTPServer((bind, port), _oft_handler(host))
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
    policy: SkillPolicy,
    checkpoint: Checkpoint,
    bind: str = "127.0.0.1",
    port: int = 0,
) -> OpenPIServer | OpenVLAOFTServer:
    """A server for ``policy`` speaking ``protocol`` with ``checkpoint``'s conventions, already listening.

    Raises:
        RemoteConfigError: the checkpoint does not describe this protocol or cannot be served.
        OSError: the address cannot be bound.
    """
    if protocol not in checkpoint.protocols:
        raise RemoteConfigError(f"checkpoint {checkpoint.name!r} does not speak the {protocol} protocol")
    host = PolicyHost(policy, checkpoint)
    if protocol == "openpi":
        return OpenPIServer(host, bind, port, metadata={"lilo_checkpoint": checkpoint.name})
    return OpenVLAOFTServer(host, bind, port)
