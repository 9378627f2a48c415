"""Fault-injecting fake policy servers on 127.0.0.1 for the client tests.

Each fake runs a *behaviour* per connection (openpi) or per request (OpenVLA-OFT) that a test writes
in a few lines: answer, answer late, drop, send junk, or never answer. A fake created with
``listen=False`` holds its port bound but refuses connections until :meth:`listen` is called, which is
how the tests refuse the first connection attempts deterministically. Every wait in a behaviour is on
the fake's ``stop`` event, so closing a fake ends all of its threads at once.
"""

from __future__ import annotations

import contextlib
import socket
import threading
from collections.abc import Callable
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any

import numpy as np
import websockets
from websockets.sync.server import Server, ServerConnection, serve

from runtime.interaction.remote.codecs import json_dumps, msgpack_packb

OpenPIBehaviour = Callable[[int, ServerConnection, threading.Event], None]


def chunk(value: float, horizon: int = 8, dtype: Any = np.float64) -> np.ndarray[Any, Any]:
    """An (horizon, 7) chunk filled with ``value``."""
    return np.full((horizon, 7), value, dtype=dtype)


def send_metadata(ws: ServerConnection, metadata: dict[str, Any] | None = None) -> None:
    ws.send(msgpack_packb(metadata or {}))


def send_actions(ws: ServerConnection, actions: Any) -> None:
    ws.send(msgpack_packb({"actions": actions, "server_timing": {"infer_ms": 1.0}}))


class FakeOpenPIServer:
    """A websocket server on 127.0.0.1 that runs ``behaviour(index, ws, stop)`` for each connection."""

    def __init__(self, behaviour: OpenPIBehaviour, *, listen: bool = True) -> None:
        self.behaviour = behaviour
        self.stop = threading.Event()
        self.connections = 0
        # A bound socket that has not called listen() refuses connections (ECONNREFUSED).
        self._sock = socket.socket()
        self._sock.bind(("127.0.0.1", 0))
        self._server: Server | None = None
        self._thread: threading.Thread | None = None
        if listen:
            self.listen()

    @property
    def url(self) -> str:
        return f"ws://127.0.0.1:{self._sock.getsockname()[1]}"

    def listen(self) -> None:
        self._sock.listen()
        self._server = serve(self._handle, sock=self._sock, compression=None, max_size=None)
        self._thread = threading.Thread(target=self._server.serve_forever, daemon=True)
        self._thread.start()

    def _handle(self, ws: ServerConnection) -> None:
        index, self.connections = self.connections, self.connections + 1
        with contextlib.suppress(websockets.exceptions.ConnectionClosed, OSError):
            self.behaviour(index, ws, self.stop)

    def close(self) -> None:
        self.stop.set()
        if self._server is not None and self._thread is not None:
            self._server.shutdown()
            self._thread.join()
        else:
            self._sock.close()

    def __enter__(self) -> FakeOpenPIServer:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()


class SilentTcpServer:
    """A socket that completes TCP handshakes (the kernel does) and never reads or writes: half-open."""

    def __init__(self) -> None:
        self._sock = socket.create_server(("127.0.0.1", 0))

    @property
    def port(self) -> int:
        return int(self._sock.getsockname()[1])

    def close(self) -> None:
        self._sock.close()

    def __enter__(self) -> SilentTcpServer:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()


class OFTExchange:
    """One request to :class:`FakeOFTServer` and the means to answer it (or not)."""

    def __init__(self, handler: BaseHTTPRequestHandler, body: bytes) -> None:
        self.handler = handler
        self.body = body

    def reply(self, text: str, status: int = 200, declared_length: int | None = None) -> None:
        """Answer ``text``; a ``declared_length`` longer than the text makes a truncated reply."""
        data = text.encode("utf-8")
        self.handler.send_response(status)
        self.handler.send_header("Content-Type", "application/json")
        self.handler.send_header("Content-Length", str(declared_length or len(data)))
        self.handler.end_headers()
        self.handler.wfile.write(data)
        self.handler.wfile.flush()

    def reply_actions(self, actions: Any) -> None:
        """Answer as OpenVLA-OFT does: a JSON list of json-numpy rows."""
        self.reply(json_dumps(list(actions)))

    def drop(self) -> None:
        """Close the connection without an answer."""
        self.handler.close_connection = True
        self.handler.connection.shutdown(socket.SHUT_RDWR)


OFTBehaviour = Callable[[int, OFTExchange, threading.Event], None]


class FakeOFTServer:
    """An HTTP server on 127.0.0.1 that runs ``behaviour(index, exchange, stop)`` for each ``POST /act``."""

    def __init__(self, behaviour: OFTBehaviour, *, listen: bool = True) -> None:
        self.behaviour = behaviour
        self.stop = threading.Event()
        self.requests = 0
        fake = self

        class Handler(BaseHTTPRequestHandler):
            protocol_version = "HTTP/1.1"
            disable_nagle_algorithm = True

            def log_message(self, format: str, *args: Any) -> None:
                pass

            def do_POST(self) -> None:
                body = self.rfile.read(int(self.headers["Content-Length"]))
                index, fake.requests = fake.requests, fake.requests + 1
                try:
                    fake.behaviour(index, OFTExchange(self, body), fake.stop)
                except OSError:
                    self.close_connection = True

        self._server = ThreadingHTTPServer(("127.0.0.1", 0), Handler, bind_and_activate=False)
        self._server.server_bind()
        self._thread: threading.Thread | None = None
        if listen:
            self.listen()

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self._server.server_address[1]}/act"

    def listen(self) -> None:
        self._server.server_activate()
        self._thread = threading.Thread(target=self._server.serve_forever, args=(0.05,), daemon=True)
        self._thread.start()

    def close(self) -> None:
        self.stop.set()
        if self._thread is not None:
            self._server.shutdown()
            self._thread.join()
        self._server.server_close()

    def __enter__(self) -> FakeOFTServer:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()
