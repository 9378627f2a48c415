"""What both remote-policy clients share: timeouts, reply bounds and bounded, reported connect retries."""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Mapping
from typing import Any, Self, TypeVar

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from runtime.interaction.remote.errors import PolicyUnavailable, ProtocolError

T = TypeVar("T")

LOG = logging.getLogger("runtime.interaction.remote")
"""Where the clients report the connect retries they make (a warning each; stderr when unconfigured)."""


class ClosingClient:
    """A client that holds a connection: ``with client:`` closes it at the end."""

    def close(self) -> None:
        """Close the connection, if open; the next call opens a new one."""
        raise NotImplementedError

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()


class ClientSettings(BaseModel):
    """Timeouts, retry bounds and reply bounds of one remote-policy client (seconds, bytes)."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    connect_timeout_s: float = Field(default=5.0, gt=0)
    """Limit of one connection attempt, handshake (and openpi's metadata frame) included."""
    call_timeout_s: float = Field(default=10.0, gt=0)
    """Limit of one ``act`` round trip, from sending the request to holding the whole reply."""
    first_call_timeout_s: float | None = Field(default=60.0, gt=0)
    """Limit of the client's first ``act`` attempt (servers compile on their first call); None:
    ``call_timeout_s``. Only the very first attempt gets it, whether or not it succeeds."""
    connect_attempts: int = Field(default=5, ge=1)
    backoff_s: float = Field(default=0.25, ge=0)
    """Wait before the second attempt; it doubles per attempt up to ``backoff_max_s``."""
    backoff_max_s: float = Field(default=2.0, ge=0)
    close_timeout_s: float = Field(default=0.5, gt=0)
    """How long closing a discarded websocket may wait for the server's close frame."""
    max_reply_bytes: int = Field(default=16 * 2**20, ge=1024)
    """Largest reply accepted; a larger one is refused as it arrives, before it is read whole."""
    max_nesting: int = Field(default=16, ge=2)
    """Deepest nesting of maps and lists accepted in a decoded reply."""

    def call_timeout(self, attempts_made: int) -> float:
        """The timeout of the next call, given how many calls this client has attempted."""
        if attempts_made == 0 and self.first_call_timeout_s is not None:
            return self.first_call_timeout_s
        return self.call_timeout_s


def connect_with_retries(
    attempt: Callable[[], T],
    retryable: tuple[type[BaseException], ...],
    settings: ClientSettings,
    where: str,
    sleep: Callable[[float], None] = time.sleep,
) -> T:
    """``attempt()``'s result, trying up to ``settings.connect_attempts`` times on ``retryable`` errors.

    Each retry is reported as a warning on :data:`LOG` (cause, attempt number, wait).

    Raises:
        PolicyUnavailable: every attempt failed; the message names ``where`` and the last cause.
    """
    last: BaseException | None = None
    for index in range(settings.connect_attempts):
        if index:
            wait_s = min(settings.backoff_s * 2 ** (index - 1), settings.backoff_max_s)
            LOG.warning(
                "%s: %s (attempt %d of %d); retrying in %g s",
                where,
                one_line(f"{type(last).__name__}: {last}"),
                index,
                settings.connect_attempts,
                wait_s,
            )
            sleep(wait_s)
        try:
            return attempt()
        except retryable as exc:
            last = exc
    raise PolicyUnavailable(
        f"{where}: no connection after {settings.connect_attempts} attempts "
        f"(last: {one_line(f'{type(last).__name__}: {last}')})"
    ) from last


def one_line(text: str, limit: int = 300) -> str:
    """``text`` on one line: its last non-empty line (a traceback's exception), at most ``limit`` chars."""
    lines = [line.strip() for line in text.splitlines() if line.strip()]
    line = lines[-1] if lines else ""
    return line if len(line) <= limit else line[: limit - 1] + "…"


def check_nesting(value: Any, max_depth: int) -> None:
    """Raise :class:`ProtocolError` if maps and lists in ``value`` nest deeper than ``max_depth``.

    Arrays are leaves. The walk stops at the bound, so it costs little whatever the input.
    """
    stack: list[tuple[Any, int]] = [(value, 1)]
    while stack:
        item, depth = stack.pop()
        if isinstance(item, np.ndarray):
            continue
        if isinstance(item, Mapping):
            children: Any = item.values()
        elif isinstance(item, list | tuple):
            children = item
        else:
            continue
        if depth > max_depth:
            raise ProtocolError(f"reply nests maps and lists deeper than {max_depth} levels")
        stack.extend((child, depth + 1) for child in children)
