"""Typed errors of the remote-policy clients; every one means "stop executing, this chunk is unusable"."""

from __future__ import annotations

from lilo_dsl.errors import LiloError


class PolicyError(LiloError):
    """Root of the errors a remote skill policy raises; the caller must fail the skill closed."""


class PolicyUnavailable(PolicyError):
    """The server could not be reached (refused, reset, dropped) within the bounded connect retries."""


class PolicyTimeout(PolicyError):
    """The server did not answer within the call's timeout; the connection has been discarded."""


class PolicyServerError(PolicyError):
    """The server reported a failure of its own (OpenVLA-OFT's ``"error"`` body, an openpi text frame)."""


class ProtocolError(PolicyError):
    """A message broke the wire contract: undecodable bytes, wrong keys, shapes or dtypes."""


class RemoteConfigError(LiloError):
    """A checkpoint description (``checkpoint_specs/*.yaml`` or a user file), a policy address or a
    served policy is missing or invalid."""
