"""A :class:`SkillPolicy` served by an OpenVLA-OFT server (``vla-scripts/deploy.py``: ``POST /act``).

Wire contract (vla_protocols.md §1): the request is a JSON object with json-numpy arrays; the reply
is a JSON list of H arrays of shape (D,), or the JSON string ``"error"`` with status 200 when the
server failed. In double-encoded mode the request is ``{"encoded": <json-numpy text>}`` and the reply
a JSON string holding json-numpy text. After any failure the HTTP client and its pooled sockets are
thrown away, so nothing of a failed exchange can be read later.
"""

from __future__ import annotations

import ssl
import time
from collections.abc import Callable
from typing import Any

import httpx
import numpy as np

from runtime.interaction.policy import FloatArray, Observation
from runtime.interaction.remote.adapters import check_chunk, encode_observation, executed_rows
from runtime.interaction.remote.checkpoints import Checkpoint
from runtime.interaction.remote.codecs import json_dumps, json_loads
from runtime.interaction.remote.errors import (
    PolicyServerError,
    PolicyTimeout,
    PolicyUnavailable,
    ProtocolError,
    RemoteConfigError,
)
from runtime.interaction.remote.transport import ClientSettings, ClosingClient, connect_with_retries

_SERVER_ERROR = "error"
"""The body (a JSON string) OpenVLA-OFT's server answers, with status 200, when inference raised."""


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
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        """Prepare a client for ``url`` (``http://127.0.0.1:8777/act``); nothing is opened yet.

        Raises:
            RemoteConfigError: the checkpoint is not described for the OpenVLA-OFT protocol.
        """
        if "openvla-oft" not in checkpoint.protocols:
            raise RemoteConfigError(f"checkpoint {checkpoint.name!r} does not speak the openvla-oft protocol")
        self.url = url
        self.checkpoint = checkpoint
        self.settings = settings or ClientSettings()
        self.double_encode = double_encode
        self._sleep = sleep
        self._http: httpx.Client | None = None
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
        try:
            reply = self._post(body.encode("utf-8"), timeout_s)
            chunk = self._decode(reply)
        except BaseException:
            self.close()
            raise
        self._calls += 1
        self._first_after_reset = False
        return executed_rows(self.checkpoint.actions, chunk)

    def _client(self) -> httpx.Client:
        if self._http is None:
            verify: ssl.SSLContext | bool = False  # plain http: no TLS, so skip loading the CA store
            if self.url.startswith("https:"):
                # Clients are thrown away after failures; the TLS context (slow to build) is kept.
                self._ssl = self._ssl or ssl.create_default_context()
                verify = self._ssl
            self._http = httpx.Client(headers={"Content-Type": "application/json"}, verify=verify)
        return self._http

    def _post(self, body: bytes, timeout_s: float) -> bytes:
        """The reply body of one POST, connecting with bounded retries and reading under a deadline."""
        deadline = time.monotonic() + timeout_s
        timeout = httpx.Timeout(timeout_s, connect=self.settings.connect_timeout_s)
        http = self._client()

        def attempt() -> httpx.Response:
            # Only failures to connect are retried: the request has not reached the server then.
            return http.send(http.build_request("POST", self.url, content=body, timeout=timeout), stream=True)

        try:
            response = connect_with_retries(
                attempt, (httpx.ConnectError,), self.settings, f"OpenVLA-OFT server {self.url}", self._sleep
            )
            try:
                parts = []
                for part in response.iter_bytes():
                    parts.append(part)
                    if time.monotonic() > deadline:
                        raise PolicyTimeout(
                            f"OpenVLA-OFT server {self.url}: reply not complete in {timeout_s:g} s"
                        )
            finally:
                response.close()
        except httpx.TimeoutException as exc:
            raise PolicyTimeout(f"OpenVLA-OFT server {self.url}: no reply within {timeout_s:g} s") from exc
        except httpx.TransportError as exc:
            raise PolicyUnavailable(
                f"OpenVLA-OFT server {self.url}: connection failed mid-request ({exc})"
            ) from exc
        content = b"".join(parts)
        if response.status_code != 200:
            excerpt = content[:200].decode("utf-8", "replace")
            raise PolicyServerError(
                f"OpenVLA-OFT server {self.url} answered HTTP {response.status_code}: {excerpt}"
            )
        return content

    def _decode(self, content: bytes) -> FloatArray:
        reply: Any = json_loads(content)
        if reply == _SERVER_ERROR:
            raise PolicyServerError(f"OpenVLA-OFT server {self.url} reported an error (see its log)")
        if self.double_encode:
            if not isinstance(reply, str):
                raise ProtocolError(f"double-encoded reply must be a JSON string, got {type(reply).__name__}")
            reply = json_loads(reply)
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
        """Drop the HTTP client and its sockets; the next call opens new ones."""
        http, self._http = self._http, None
        if http is not None:
            http.close()
