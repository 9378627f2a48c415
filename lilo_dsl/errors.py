"""The root error type of lilo and the few errors raised rather than collected."""

from __future__ import annotations


class LiloError(Exception):
    """Root of every error lilo raises on purpose (bad input, broken infrastructure)."""


class ResourceError(LiloError):
    """A file lilo needs (a scene, a skill library, a program) cannot be found or read."""
