"""The names people give objects by where they stand: ``left plate``, ``right plate``.

Read from a scene manifest's ``layout`` (the simulator's regions: ``layout.place`` maps an object to a
region, ``layout.regions[r].centre_m`` is its (x, y) in metres). Left and right are as the goal
predicates see them (``runtime/sim/predicates.py``): from the third-person camera, right is world +y.
Two or three objects of one category whose regions lie at least ``MIN_APART_M`` apart along y are named
``left``/``right`` (and ``middle``); the rest get no place name.
"""

from __future__ import annotations

import itertools
from typing import Any

from ..scene import Scene

MIN_APART_M = 0.08


def centres(scene: Scene) -> dict[str, tuple[float, float]]:
    """Each placed object's region centre (x, y) in metres, from the scene's ``layout``."""
    layout: Any = (scene.model_extra or {}).get("layout")
    if not isinstance(layout, dict):
        return {}
    regions, place = layout.get("regions"), layout.get("place")
    if not isinstance(regions, dict) or not isinstance(place, dict):
        return {}
    out: dict[str, tuple[float, float]] = {}
    items: list[tuple[Any, Any]] = list(place.items())
    for obj, region in items:
        r = regions.get(region) if isinstance(region, str) else None
        c: Any = r.get("centre_m") if isinstance(r, dict) else None
        if obj in scene.objects and isinstance(c, list) and len(c) == 2:
            x, y = c
            if isinstance(x, int | float) and isinstance(y, int | float):
                out[obj] = (float(x), float(y))
    return out


def place_names(scene: Scene) -> dict[str, str]:
    """``{instance: "left plate"}`` for the objects the layout tells apart by side (module docstring)."""
    at = centres(scene)
    out: dict[str, str] = {}
    for category, instances in scene.by_category().items():
        if len(instances) not in (2, 3) or not all(i in at for i in instances):
            continue
        by_y = sorted(instances, key=lambda i: at[i][1])
        if any(at[b][1] - at[a][1] < MIN_APART_M for a, b in itertools.pairwise(by_y)):
            continue
        words = ("left", "right") if len(by_y) == 2 else ("left", "middle", "right")
        noun = category.replace("_", " ")
        for word, inst in zip(words, by_y, strict=True):
            out[inst] = f"{word} {noun}"
    return out
