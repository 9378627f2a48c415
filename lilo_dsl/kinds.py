"""The kinds an object of a scene can have; what a skill's parameter or a predicate's argument accepts."""

from __future__ import annotations

from typing import Literal

Kind = Literal["graspable", "container", "surface", "switch", "articulated"]
KINDS: tuple[Kind, ...] = ("graspable", "container", "surface", "switch", "articulated")
