"""The named things of the pybullet world and their bodies: :class:`Entity`, the bodies a scene's fixtures,
objects and spare distractors are built as, and which spares play a layout's distractors
(:class:`~runtime.sim.world.SimWorld` builds them once and lays them out at each reset)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
import pybullet as p

from lilo_dsl.scene import Scene
from runtime.geometry import FloatArray as Array
from runtime.geometry import matrix_to_pose, yaw_matrix

from . import bodies
from .layout import Layout, Placement
from .models import ObjectModel, model

DROP_M = 0.002
"""How far above its support a body with mass is put (a layout's objects, a parked spare): just clear
of it, so that it starts out of contact and drops onto it as the world settles."""


@dataclass(frozen=True)
class Entity:
    """A named thing of the world: which body and link carry it, and its model.

    ``role`` is ``object`` (in the manifest), ``fixture`` (layout only, e.g. ``cabinet_1``) or ``distractor``.
    """

    name: str
    category: str
    body_id: int
    link: int
    model: ObjectModel
    T_obj_com: Array
    role: str
    graspable: bool


def build_entity(
    shapes: bodies.ShapeCache, name: str, category: str, role: str, *, graspable: bool, client_id: int
) -> Entity:
    """The body of a ``category`` model, built 10 m below the floor (a layout moves it into place)."""
    m = model(category)
    built = bodies.build_object(shapes, m, yaw_matrix(0.0, 0.0, -10.0, 0.0), client_id)
    return Entity(name, category, built.body_id, -1, m, built.T_obj_com, role, graspable)


def build_entities(
    shapes: bodies.ShapeCache, scene: Scene, layout: Layout, client_id: int
) -> dict[str, Entity]:
    """The entities of the layout's fixtures (each followed by its drawer, link 0 of the fixture's body)
    and then of the scene's objects, drawers left out, in that order (the order of their body ids)."""
    entities: dict[str, Entity] = {}
    for name, fixture in layout.fixtures.items():
        entities[name] = cab = build_entity(shapes, name, fixture.category, "fixture", graspable=False,
                                            client_id=client_id)  # fmt: skip
        if fixture.drawer is not None:
            entities[fixture.drawer] = Entity(
                fixture.drawer, "drawer", cab.body_id, 0, cab.model, np.eye(4), "object", False
            )
    for name, obj in scene.objects.items():
        if obj.category != "drawer":
            entities[name] = build_entity(
                shapes, name, obj.category, "object", graspable="graspable" in obj.kinds, client_id=client_id
            )
    return entities


def build_spares(shapes: bodies.ShapeCache, layout: Layout, client_id: int) -> list[Entity]:
    """Every body a distractor may need, built once, so that the set of bodies never changes (a
    collision checker built on the world stays valid across resets)."""
    d = layout.distractors
    return [
        build_entity(shapes, f"spare_{cat}_{i}", cat, "distractor", graspable=True, client_id=client_id)
        for cat in d.categories
        for i in range(d.count[1])
    ]


def cast_distractors(
    entities: dict[str, Entity], spares: Sequence[Entity], placements: Sequence[Placement], client_id: int
) -> None:
    """Let a spare of its category play each distractor of ``placements`` (``distractor_1`` …) in
    ``entities``, in place of the last layout's distractors, and park the spares left over."""
    for name in [n for n, e in entities.items() if e.role == "distractor"]:
        del entities[name]
    free = list(spares)
    for pl in placements:
        if pl.name.startswith("distractor_"):
            spare = next(e for e in free if e.category == pl.category)
            free.remove(spare)
            entities[pl.name] = replace(spare, name=pl.name)
    for k, spare in enumerate(spares):
        if spare in free:
            park(k, spare, client_id)


def park(k: int, e: Entity, client_id: int) -> None:
    """Put the ``k``-th spare, unused, on the floor under the table: out of the robot's reach and out of
    view."""
    x, y = 0.30 + 0.18 * (k % 4), -0.45 + 0.18 * (k // 4)
    T = yaw_matrix(x, y, bodies.FLOOR_Z_M + DROP_M, 0.0) @ e.T_obj_com
    pos, orn = matrix_to_pose(T)
    p.resetBasePositionAndOrientation(e.body_id, pos, orn, physicsClientId=client_id)
    p.resetBaseVelocity(e.body_id, [0.0] * 3, [0.0] * 3, physicsClientId=client_id)
