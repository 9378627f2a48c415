"""The simulator's side of a scene's ``layout:``: the validated layout of a manifest, and seeded placements.

The schema, the checks and the sampler live with the language (:mod:`lilo_dsl.layout`), so that
``lilo check`` refuses a layout the simulator cannot build; this module binds them to a :class:`Scene` and
turns a placement that fails at build time into a located :class:`LayoutError`.
"""

from __future__ import annotations

from lilo_dsl import layout as _layout
from lilo_dsl.layout import Distractors, Fixture, Layout, Placement, Region, check_layout, overlaps
from lilo_dsl.scene import Scene
from lilo_dsl.yamlio import ConfigError, Located

TABLE_ORIGIN_M = _layout.TABLE_ORIGIN_M

__all__ = [
    "TABLE_ORIGIN_M",
    "Distractors",
    "Fixture",
    "Layout",
    "LayoutError",
    "Placement",
    "Region",
    "overlaps",
    "parse_layout",
    "sample_placements",
]


class LayoutError(ConfigError):
    """A layout the simulator cannot build; ``problems`` name the manifest's file, line and key."""


def _where(scene: Scene, file: str, doc: Located | None, loc: tuple[str | int, ...]) -> tuple[str, int, int]:
    if doc is not None:
        return (file, *doc.where(loc))
    if scene.source is not None:
        return scene.where(loc)
    return file, 1, 1


def parse_layout(scene: Scene, file: str | None = None, doc: Located | None = None) -> Layout:
    """``scene``'s layout, checked (:func:`lilo_dsl.layout.check_layout`); problems: :class:`LayoutError`.

    Args:
        scene: The loaded manifest.
        file: The manifest's path (or a stand-in) for error messages; default: where it was loaded from.
        doc: The located YAML document, when the scene does not carry its own (:attr:`Scene.source`).
    """
    name = file or (scene.source.file if scene.source is not None else f"<scene {scene.scene}>")
    if scene.layout is None:
        _, line, col = _where(scene, name, doc, ("scene",))
        raise LayoutError(
            name, [(line, col, f"scene `{scene.scene}` has no `layout:` mapping for the simulator")]
        )
    problems = check_layout(scene.scene, scene.objects, scene.layout)
    if problems:
        located = [_where(scene, name, doc, loc) for loc, _ in problems]
        raise LayoutError(
            located[0][0], sorted((w[1], w[2], m) for w, (_, m) in zip(located, problems, strict=True))
        )
    return scene.layout


def sample_placements(scene: Scene, layout: Layout, seed: int) -> list[Placement]:
    """Seeded placements of ``scene`` (:func:`lilo_dsl.layout.sample_placements`).

    Raises:
        LayoutError: a task object or fixture finds no free spot with this seed, located at its key.
    """
    try:
        return _layout.sample_placements(scene.scene, scene.objects, layout, seed)
    except _layout.PlacementError as e:
        file, line, col = scene.where(_layout.placement_key(layout, e.name))
        raise LayoutError(file, [(line, col, str(e))]) from None
