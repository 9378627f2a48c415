"""The runtime's error for a world that cannot be built here, below both the world registry and the
backends that raise it."""

from __future__ import annotations

from lilo_dsl.errors import LiloError


class WorldUnavailable(LiloError):
    """The chosen world cannot be built here (not wired yet, or a dependency is missing)."""
