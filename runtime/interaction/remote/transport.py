"""What both remote-policy clients share: timeouts and bounded connect retries with backoff."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Self, TypeVar

from pydantic import BaseModel, ConfigDict, Field

from runtime.interaction.remote.errors import PolicyUnavailable

T = TypeVar("T")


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
    """Timeouts and retry bounds of one remote-policy client (seconds)."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    connect_timeout_s: float = Field(default=5.0, gt=0)
    """Limit of one connection attempt, handshake (and openpi's metadata frame) included."""
    call_timeout_s: float = Field(default=10.0, gt=0)
    """Limit of one ``act`` round trip, from sending the request to holding the whole reply."""
    first_call_timeout_s: float | None = Field(default=60.0, gt=0)
    """Limit of the client's first ``act`` (servers compile on their first call); None: ``call_timeout_s``."""
    connect_attempts: int = Field(default=5, ge=1)
    backoff_s: float = Field(default=0.25, ge=0)
    """Wait before the second attempt; it doubles per attempt up to ``backoff_max_s``."""
    backoff_max_s: float = Field(default=2.0, ge=0)
    close_timeout_s: float = Field(default=0.5, gt=0)
    """How long closing a discarded websocket may wait for the server's close frame."""

    def call_timeout(self, calls_made: int) -> float:
        """The timeout of the next call, given how many calls this client has completed."""
        if calls_made == 0 and self.first_call_timeout_s is not None:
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

    Raises:
        PolicyUnavailable: every attempt failed; the message names ``where`` and the last cause.
    """
    last: BaseException | None = None
    for index in range(settings.connect_attempts):
        if index:
            sleep(min(settings.backoff_s * 2 ** (index - 1), settings.backoff_max_s))
        try:
            return attempt()
        except retryable as exc:
            last = exc
    raise PolicyUnavailable(
        f"{where}: no connection after {settings.connect_attempts} attempts "
        f"(last: {type(last).__name__}: {last})"
    ) from last
