"""A :class:`SkillPolicy` served by an OpenVLA-OFT server (``vla-scripts/deploy.py``: ``POST /act``).

Wire contract (vla_protocols.md §1): the request is a JSON object with json-numpy arrays; the reply
is a JSON list of H arrays of shape (D,), or the JSON string ``"error"`` with status 200 when the
server failed. In double-encoded mode the request is ``{"encoded": <json-numpy text>}`` and the reply
a JSON string holding json-numpy text. After any failure the connection is thrown away, so nothing of a
failed exchange can be read later. Replies are read in pieces under one deadline and a size cap.
"""

from __future__ import annotations

import http.client
import select
import socket
import ssl
import time
from collections.abc import Callable
from typing import Any
from urllib.parse import urlsplit

import numpy as np

from runtime.interaction.policy import FloatArray, Observation
from runtime.interaction.remote.adapters import cameras, check_chunk, encode_observation, executed_rows
from runtime.interaction.remote.checkpoints import Checkpoint
from runtime.interaction.remote.codecs import json_dumps, json_loads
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

_SERVER_ERROR = "error"
"""The body (a JSON string) OpenVLA-OFT's server answers, with status 200, when inference raised."""
_HEADERS = {"Content-Type": "application/json"}
_READ_BYTES = 64 * 1024
_RETRYABLE = (ConnectionRefusedError, ConnectionResetError, ConnectionAbortedError, socket.timeout)
"""Connect failures worth another attempt: the request has not reached the server then."""


class OpenVLAOFTClient(ClosingClient):
    """Skill policy over OpenVLA-OFT's HTTP protocol: a deadline per call, a new client after any failure.

    The protocol has no reset; ``reset`` only marks the next request as the first of a skill execution
    (sent when the checkpoint has a ``reset_key``). Not thread-safe: one client per control loop.
    """

    def __init__(
        self,
        url: str,
        checkpoint: Checkpoint,
        settings: ClientSettings | None = None,
        *,
        double_encode: bool = False,
        api_key: str | None = None,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        """Prepare a client for ``url`` (``http://127.0.0.1:8777/act``); nothing is opened yet.

        ``api_key``, when given, travels as ``Authorization: Api-Key <key>`` (what ``lilo serve --token``
        checks).

        Raises:
            RemoteConfigError: the checkpoint is not described for the OpenVLA-OFT protocol.
        """
        if "openvla-oft" not in checkpoint.protocols:
            raise RemoteConfigError(f"checkpoint {checkpoint.name!r} does not speak the openvla-oft protocol")
        self.url = url
        self.checkpoint = checkpoint
        self.cameras = cameras(checkpoint)
        """The cameras besides the wrist one each request needs rendered (``agentview``)."""
        self.settings = settings or ClientSettings()
        self.double_encode = double_encode
        self._sleep = sleep
        self._path = urlsplit(url).path or "/act"
        self._headers = {**_HEADERS, "Authorization": f"Api-Key {api_key}"} if api_key else _HEADERS
        self._conn: http.client.HTTPConnection | None = None
        self._ssl: ssl.SSLContext | None = None
        self._calls = 0
        self._first_after_reset = True

    def reset(self, instruction: str) -> None:
        """Mark the next request as the first of a new skill execution."""
        del instruction  # carried by every request; the protocol has no reset message
        self._first_after_reset = True

    def act(self, observation: Observation) -> FloatArray:
        """The executed rows (k, 7) float64 of the server's next chunk, post-processed.

        Raises:
            PolicyUnavailable: the server cannot be reached, or the connection dropped mid-request.
            PolicyTimeout: no complete reply within the call's timeout.
            PolicyServerError: the server answered ``"error"`` or an HTTP error status.
            ProtocolError: the observation does not fit the checkpoint, or the reply breaks the contract.
        """
        request = encode_observation(self.checkpoint, observation, first_after_reset=self._first_after_reset)
        try:
            body = json_dumps({"encoded": json_dumps(request)} if self.double_encode else request)
        except (TypeError, ValueError) as exc:
            raise ProtocolError(f"cannot encode the observation for {self.url}: {exc}") from exc
        timeout_s = self.settings.call_timeout(self._calls)
        self._calls += 1
        try:
            reply = self._post(body.encode("utf-8"), timeout_s)
            chunk = self._decode(reply)
        except BaseException:
            self.close()
            raise
        self._first_after_reset = False
        return executed_rows(self.checkpoint.actions, chunk)

    def _connection(self, timeout_s: float) -> http.client.HTTPConnection:
        """The kept-alive connection, or a new one opened with bounded, reported retries."""
        if self._conn is not None:
            sock = self._conn.sock
            # An idle kept-alive connection has nothing to read: readable means the server closed it.
            if sock is not None and not select.select([sock], [], [], 0)[0]:
                return self._conn
            self.close()
        parts = urlsplit(self.url)
        host, port = parts.hostname or "", parts.port
        if parts.scheme == "https":
            # Connections are thrown away after failures; the TLS context (slow to build) is kept.
            self._ssl = self._ssl or ssl.create_default_context()
            context = self._ssl

            def make() -> http.client.HTTPConnection:
                return http.client.HTTPSConnection(host, port, timeout=timeout_s, context=context)
        else:

            def make() -> http.client.HTTPConnection:
                return http.client.HTTPConnection(host, port, timeout=timeout_s)

        def attempt() -> http.client.HTTPConnection:
            conn = make()
            conn.timeout = self.settings.connect_timeout_s
            try:
                conn.connect()
            except BaseException:
                conn.close()
                raise
            return conn

        self._conn = connect_with_retries(
            attempt, _RETRYABLE, self.settings, f"OpenVLA-OFT server {self.url}", self._sleep
        )
        return self._conn

    def _post(self, body: bytes, timeout_s: float) -> bytes:
        """The reply body of one POST, read under one deadline for the whole exchange and a size cap.

        Every socket read waits at most for what is left of the deadline, so a server that answers
        slowly, or a byte at a time, fails the call within ``timeout_s`` (plus one connect timeout when
        a connection has to be opened first).
        """
        conn = self._connection(timeout_s)
        deadline = time.monotonic() + timeout_s
        cap = self.settings.max_reply_bytes

        def remaining() -> float:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError
            return left

        try:
            sock = conn.sock  # kept: a reply that closes the connection takes it off ``conn``
            assert sock is not None
            sock.settimeout(remaining())
            conn.request("POST", self._path, body=body, headers=self._headers)
            sock.settimeout(remaining())
            response = conn.getresponse()
            declared = response.getheader("Content-Length")
            if declared is not None and declared.isdigit() and int(declared) > cap:
                raise ProtocolError(
                    f"OpenVLA-OFT server {self.url}: reply of {int(declared)} bytes exceeds the cap of {cap}"
                )
            parts: list[bytes] = []
            size = 0
            while True:
                sock.settimeout(remaining())
                part = response.read1(_READ_BYTES)
                if not part:
                    if response.length:  # read1 answers b"" when the server closes early
                        raise http.client.IncompleteRead(b"".join(parts), response.length)
                    break
                size += len(part)
                if size > cap:
                    raise ProtocolError(
                        f"OpenVLA-OFT server {self.url}: reply exceeds the cap of {cap} bytes"
                    )
                parts.append(part)
            response.close()  # the whole body is read: the connection can carry the next request
            if response.will_close:
                self.close()
        except TimeoutError as exc:
            raise PolicyTimeout(f"OpenVLA-OFT server {self.url}: no reply within {timeout_s:g} s") from exc
        except (http.client.HTTPException, OSError) as exc:
            raise PolicyUnavailable(
                f"OpenVLA-OFT server {self.url}: connection failed mid-request "
                f"({one_line(f'{type(exc).__name__}: {exc}')})"
            ) from exc
        content = b"".join(parts)
        if response.status != 200:
            excerpt = one_line(content[:200].decode("utf-8", "replace"))
            raise PolicyServerError(
                f"OpenVLA-OFT server {self.url} answered HTTP {response.status}: {excerpt}"
            )
        return content

    def _decode(self, content: bytes) -> FloatArray:
        reply: Any = json_loads(content)
        check_nesting(reply, self.settings.max_nesting)
        if isinstance(reply, str) and reply == _SERVER_ERROR:
            raise PolicyServerError(f"OpenVLA-OFT server {self.url} reported an error (see its log)")
        if self.double_encode:
            if not isinstance(reply, str):
                raise ProtocolError(f"double-encoded reply must be a JSON string, got {type(reply).__name__}")
            reply = json_loads(reply)
            check_nesting(reply, self.settings.max_nesting)
        spec = self.checkpoint.actions
        if isinstance(reply, list):
            # The server's native form: H json-numpy arrays of shape (D,).
            if not all(isinstance(r, np.ndarray) and r.ndim == 1 and r.dtype.kind == "f" for r in reply):
                raise ProtocolError(
                    "OpenVLA-OFT reply must be a list of 1-D floating-point json-numpy arrays"
                )
            if len({r.shape for r in reply}) > 1:
                raise ProtocolError(
                    f"OpenVLA-OFT reply rows differ in shape: {sorted({r.shape for r in reply})}"
                )
            reply = np.stack(reply) if reply else np.zeros((0, spec.dim))
        return check_chunk(spec, reply)

    def close(self) -> None:
        """Drop the connection; the next call opens a new one."""
        conn, self._conn = self._conn, None
        if conn is not None:
            conn.close()
