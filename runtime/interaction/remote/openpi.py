"""A :class:`SkillPolicy` served by an openpi websocket policy server (Pi0, Pi0.5, RoboArena-style).

Wire contract (vla_protocols.md §2): after the websocket opens the server sends one binary msgpack
frame of metadata; then each request is one binary frame and each reply one binary frame holding
``{"actions": (H, D), ...}``; a text frame is a server-side traceback, followed by close code 1011.
The protocol has no request ids, so after any timeout or failure the socket is closed and the next
call opens a new one: a late reply can never be read as the answer to a later request.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any
from urllib.parse import urlsplit

import httpx
import websockets
from websockets.protocol import State
from websockets.sync.client import ClientConnection, connect

from runtime.interaction.policy import FloatArray, Observation
from runtime.interaction.remote.adapters import cameras, check_chunk, encode_observation, executed_rows
from runtime.interaction.remote.checkpoints import Checkpoint
from runtime.interaction.remote.codecs import msgpack_packb, msgpack_unpackb
from runtime.interaction.remote.errors import (
    PolicyServerError,
    PolicyTimeout,
    PolicyUnavailable,
    ProtocolError,
    RemoteConfigError,
)
from runtime.interaction.remote.transport import (
    ClientSettings,
    ClosingClient,
    check_nesting,
    connect_with_retries,
    one_line,
)

INTERNAL_ERROR = 1011
"""Close code an openpi server sends after the text frame of a failed inference."""
MESSAGE_TOO_BIG = 1009
"""Close code the client sends when a frame's header announces more than ``max_reply_bytes``."""

_RETRYABLE = (OSError, websockets.exceptions.InvalidMessage, websockets.exceptions.ConnectionClosed)
"""Connect failures worth another attempt: refused, reset, timed out, closed during the handshake."""


class OpenPIClient(ClosingClient):
    """Skill policy over openpi's websocket: one request, one reply, a fresh socket after any failure.

    ``reset`` only records that the next request starts a new skill execution (openpi itself has no
    reset message; checkpoints with a ``reset_key`` carry the flag in the request). The connection is
    opened by :meth:`connect` or lazily by the first :meth:`act`. Not thread-safe: one client per
    control loop.
    """

    def __init__(
        self,
        uri: str,
        checkpoint: Checkpoint,
        settings: ClientSettings | None = None,
        *,
        api_key: str | None = None,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        """Prepare a client for ``uri`` (``ws://127.0.0.1:8000``); nothing is opened yet.

        Raises:
            RemoteConfigError: the checkpoint is not described for the openpi protocol.
        """
        if "openpi" not in checkpoint.protocols:
            raise RemoteConfigError(f"checkpoint {checkpoint.name!r} does not speak the openpi protocol")
        self.uri = uri
        self.checkpoint = checkpoint
        self.cameras = cameras(checkpoint)
        """The cameras besides the wrist one each request needs rendered (``agentview``)."""
        self.settings = settings or ClientSettings()
        self._headers = {"Authorization": f"Api-Key {api_key}"} if api_key else None
        self._sleep = sleep
        self._ws: ClientConnection | None = None
        self._metadata: dict[str, Any] = {}
        self.server_timing: dict[str, Any] = {}
        """The ``server_timing`` map of the last reply (``infer_ms``, ``prev_total_ms``), for latency logs."""
        self._calls = 0
        self._first_after_reset = True

    @property
    def metadata(self) -> dict[str, Any]:
        """The metadata map the server sent on the current connection (empty before connecting)."""
        return self._metadata

    def connect(self) -> dict[str, Any]:
        """Open the connection if none is open and return the server's metadata.

        Raises:
            PolicyUnavailable: no connection within the bounded retries.
            PolicyServerError: the server answered the handshake with a text (error) frame.
            ProtocolError: the metadata frame is not a msgpack map.
        """
        if self._ws is not None and self._ws.state is not State.OPEN:
            self.close()  # the server closed it while idle (lilo serve's idle timeout): open a new one
        if self._ws is None:
            self._ws, self._metadata = connect_with_retries(
                self._open, _RETRYABLE, self.settings, f"openpi server {self.uri}", self._sleep
            )
        return self._metadata

    def _open(self) -> tuple[ClientConnection, dict[str, Any]]:
        timeout_s = self.settings.connect_timeout_s
        try:
            ws = connect(
                self.uri,
                open_timeout=timeout_s,
                close_timeout=self.settings.close_timeout_s,
                ping_interval=None,  # our own recv timeout bounds every call; pings die on busy servers
                compression=None,
                max_size=self.settings.max_reply_bytes,  # refused from the frame header, before reading
                additional_headers=self._headers,
                legacy=True,  # websockets >= 17.1: a connection we manage ourselves, not a context manager
            )
        except websockets.exceptions.InvalidURI as exc:
            raise PolicyUnavailable(f"openpi server {self.uri}: invalid URI: {exc}") from exc
        except websockets.exceptions.InvalidStatus as exc:
            raise PolicyUnavailable(f"openpi server {self.uri}: handshake refused: {exc}") from exc
        try:
            frame = ws.recv(timeout=timeout_s)
            if isinstance(frame, str):
                raise PolicyServerError(
                    f"openpi server {self.uri} sent an error instead of metadata: {one_line(frame)}"
                )
            metadata = msgpack_unpackb(frame)
            if not isinstance(metadata, dict):
                raise ProtocolError(f"openpi metadata must be a map, got {type(metadata).__name__}")
        except BaseException:
            ws.close()
            raise
        return ws, metadata

    def reset(self, instruction: str) -> None:
        """Mark the next request as the first of a new skill execution."""
        del instruction  # carried by every request; openpi has no reset message
        self._first_after_reset = True

    def act(self, observation: Observation) -> FloatArray:
        """The executed rows (k, 7) float64 of the server's next chunk, post-processed.

        Raises:
            PolicyUnavailable: no connection, or it dropped mid-request.
            PolicyTimeout: no complete reply within the call's timeout.
            PolicyServerError: the server sent an error (text frame, close code 1011).
            ProtocolError: the observation does not fit the checkpoint, or the reply breaks the contract.
        """
        request = encode_observation(self.checkpoint, observation, first_after_reset=self._first_after_reset)
        try:
            payload = msgpack_packb(request)
        except (TypeError, ValueError) as exc:
            raise ProtocolError(f"cannot encode the observation for {self.uri}: {exc}") from exc
        self.connect()
        assert self._ws is not None
        timeout_s = self.settings.call_timeout(self._calls)
        self._calls += 1
        try:
            chunk = self._exchange(self._ws, payload, timeout_s)
        except BaseException:
            self.close()
            raise
        self._first_after_reset = False
        return executed_rows(self.checkpoint.actions, chunk)

    def _exchange(self, ws: ClientConnection, payload: bytes, timeout_s: float) -> FloatArray:
        try:
            ws.send(payload)
            reply = ws.recv(timeout=timeout_s)
        except TimeoutError as exc:
            raise PolicyTimeout(f"openpi server {self.uri}: no reply within {timeout_s:g} s") from exc
        except websockets.exceptions.ConnectionClosed as exc:
            if exc.rcvd is not None and exc.rcvd.code == INTERNAL_ERROR:
                raise PolicyServerError(f"openpi server {self.uri} failed: {exc.rcvd.reason}") from exc
            if exc.sent is not None and exc.sent.code == MESSAGE_TOO_BIG:
                cap = self.settings.max_reply_bytes
                message = f"openpi server {self.uri}: reply exceeds the cap of {cap} bytes"
                raise ProtocolError(message) from exc
            raise PolicyUnavailable(
                f"openpi server {self.uri}: connection dropped mid-request ({exc})"
            ) from exc
        except OSError as exc:
            raise PolicyUnavailable(
                f"openpi server {self.uri}: connection failed mid-request ({exc})"
            ) from exc
        if isinstance(reply, str):
            raise PolicyServerError(f"openpi server {self.uri} reported an error: {one_line(reply)}")
        result = msgpack_unpackb(reply)
        check_nesting(result, self.settings.max_nesting)
        if not isinstance(result, dict) or "actions" not in result:
            keys = sorted(map(str, result)) if isinstance(result, dict) else type(result).__name__
            raise ProtocolError(f"openpi reply must be a map with key 'actions', got {keys}")
        chunk = check_chunk(self.checkpoint.actions, result["actions"])
        timing = result.get("server_timing")
        self.server_timing = dict(timing) if isinstance(timing, dict) else {}
        return chunk

    def health(self) -> bool:
        """Whether ``GET /healthz`` on the server's host and port answers 200 within the connect timeout."""
        parts = urlsplit(self.uri)
        scheme = "https" if parts.scheme == "wss" else "http"
        try:
            response = httpx.get(
                f"{scheme}://{parts.netloc}/healthz",
                timeout=self.settings.connect_timeout_s,
                headers=self._headers,
            )
        except httpx.HTTPError:
            return False
        return response.status_code == 200

    def close(self) -> None:
        """Close the connection, if open; the next call opens a new one."""
        ws, self._ws = self._ws, None
        if ws is not None:
            ws.close()
