"""The predicates of :mod:`runtime.sim.predicates` evaluated on a :class:`SimWorld`'s state: poses,
contacts and velocities read from pybullet.

Placement relations ask that the object *rest*: a support contact (:func:`supporters`) and not in the
closed hand. A support contact of a by b is a point where the two are within ``CONTACT_M`` and b's
surface faces up there (its normal towards a has ``z >= SUPPORT_NORMAL_Z``): b carries a, it is not
merely touched from the side.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
import pybullet as p

from . import predicates as pr

if TYPE_CHECKING:
    from .entities import Entity
    from .world import SimWorld

FIXED_SUPPORTS = ("table", "floor")
"""The world's nameless fixed bodies that can carry an object (every named one is an entity)."""


def _link_kw(e: Entity, key: str) -> dict[str, int]:
    """pybullet's link filter for an entity: its joint link, a fixture's base, or (empty) every link."""
    if e.link < 0 and e.model.joint is None:
        return {}
    return {key: e.link}


def supported_by(world: SimWorld, a: Entity, b: Entity | str) -> bool:
    """Whether ``b`` (an entity, or ``"table"``/``"floor"``) carries ``a``: a support contact."""
    kw = _link_kw(a, "linkIndexA")
    if isinstance(b, str):
        body_b = world.fixed_body_ids[b]
    else:
        body_b = b.body_id
        kw |= _link_kw(b, "linkIndexB")
    if body_b == a.body_id:
        return False
    pts = p.getClosestPoints(a.body_id, body_b, pr.CONTACT_M, physicsClientId=world.client_id, **kw)
    return any(pt[7][2] >= pr.SUPPORT_NORMAL_Z for pt in pts)


def supporters(world: SimWorld, a: Entity) -> set[str]:
    """The names of everything carrying ``a`` (entities, ``table``, ``floor``)."""
    out = {name for name in FIXED_SUPPORTS if supported_by(world, a, name)}
    for name in world.object_names():
        e = world.entity(name)
        if name != a.name and supported_by(world, a, e):
            out.add(name)
    return out


def gripped(world: SimWorld, a: Entity) -> bool:
    """Whether ``a`` is in the closed hand (touching a finger while the gripper is closed)."""
    return world.gripper_closed and a.name in world.finger_contacts()


def inside(world: SimWorld, a: Entity, c: Entity, _seen: frozenset[str] = frozenset()) -> bool:
    """``in(a, c)``: a's body within c's inner walls (``IN_WALL_TOL_M``), its lowest point at least
    ``BELOW_RIM_M`` below the rim, and a resting on c or on something that is itself in c."""
    if c.model.inner_box_m is None:
        raise ValueError(f"`in` needs a container, `{c.name}` is a {c.category}")
    lo, hi = (np.asarray(v, dtype=np.float64) for v in c.model.inner_box_m)
    T_c_a = np.linalg.inv(world.object_pose(c.name)) @ world.object_pose(a.name)
    centre_c, half_c = pr.body_box(T_c_a, a.model)
    if not pr.within_walls(centre_c, half_c, lo, hi) or centre_c[2] - half_c[2] > hi[2] - pr.BELOW_RIM_M:
        return False
    if gripped(world, a):
        return False
    if supported_by(world, a, c):
        return True
    seen = _seen | {a.name}
    return any(
        inside(world, world.entity(s), c, seen)
        for s in supporters(world, a) - seen - {c.name, *FIXED_SUPPORTS}
    )


def on(world: SimWorld, a: Entity, b: Entity) -> bool:
    """``on(a, b)``: the middle of a's body within b's ``on_tolerance_m`` in xy (for a standing upright,
    its origin's xy; for a can or carton lying on its side, not its bottom face, half its length away),
    a's origin not below b's, and b carrying a."""
    T_a, T_b = world.object_pose(a.name), world.object_pose(b.name)
    centre, _ = pr.body_box(T_a, a.model)
    T_middle = T_a.copy()
    T_middle[:2, 3] = centre[:2]
    return (
        pr.on_xy(T_middle, T_b, b.model.on_tolerance_m)
        and supported_by(world, a, b)
        and not gripped(world, a)
    )


def fixture_of(world: SimWorld, e: Entity) -> Entity:
    """The entity that stands for ``e``'s body: for a joint link (a drawer) its fixture (the cabinet), whose
    base stands on the table; ``e`` itself otherwise."""
    if e.link < 0:
        return e
    for name in world.object_names():
        other = world.entity(name)
        if other.body_id == e.body_id and other.link < 0:
            return other
    return e


def carried_by(world: SimWorld, a: Entity) -> set[str]:
    """Everything under ``a``: what carries it, what carries that, down to the table or the floor."""
    out: set[str] = set()
    todo = [a]
    while todo:
        for name in supporters(world, todo.pop()):
            if name not in out and name != a.name:
                out.add(name)
                if name not in FIXED_SUPPORTS:
                    todo.append(world.entity(name))
    return out


def beside(world: SimWorld, a: Entity, b: Entity, side: float) -> bool:
    """``right_of`` (``side`` +1) / ``left_of`` (-1): a beside b along world ±y, both carried by a common
    base: something under a is also under b, directly or through what b stands on (a box on the table
    beside a bowl stacked on another bowl, or a mug on a plate beside a bowl, but not a box in the air or
    on the floor). A drawer stands for its cabinet: the drawer hangs in it, carried by nothing."""
    lo, hi = world.object_aabb(b.name)
    a_lo, a_hi = world.object_aabb(a.name)
    T_a = world.object_pose(a.name)
    if not pr.side_of(T_a[:2, 3], lo, hi, side, float(a_hi[1] - a_lo[1]) / 2.0) or gripped(world, a):
        return False
    return bool(carried_by(world, a) & carried_by(world, fixture_of(world, b)))


def settled(world: SimWorld, a: Entity) -> bool:
    """``settled(a)``: carried by something, at rest, the gripper open, and no part of the robot
    touching a."""
    return (
        not world.gripper_closed
        and world.at_rest(a.name)
        and not world.touching(a.name, world.robot_id)
        and bool(supporters(world, a))
    )


def evaluate(world: SimWorld, predicate: str, args: Sequence[str]) -> bool:
    """Evaluate a predicate on the world's current state (see :meth:`SimWorld.evaluate`)."""
    if predicate not in pr.PREDICATES:
        raise ValueError(f"unknown predicate `{predicate}` (known: {', '.join(pr.PREDICATES)})")
    arity = pr.ARITY.get(predicate, 1)
    if len(args) != arity:
        raise ValueError(f"`{predicate}` takes {arity} argument(s), got {list(args)}")
    a = world.entity(args[0])
    if arity == 2:
        b = world.entity(args[1])
        if predicate == "in":
            return inside(world, a, b)
        if predicate == "on":
            return on(world, a, b)
        return beside(world, a, b, 1.0 if predicate == "right_of" else -1.0)
    if predicate == "lifted":
        return world.rise_m(a.name) >= pr.LIFT_M
    if predicate == "holding":
        return world.holding() == a.name
    if predicate == "settled":
        return settled(world, a)
    if predicate in ("open", "closed"):
        if a.category != "drawer":
            raise ValueError(f"`{predicate}` needs a drawer, `{a.name}` is a {a.category}")
        q = world.joint_state(a.name)
        return q >= pr.DRAWER_OPEN_M if predicate == "open" else q <= pr.DRAWER_CLOSED_M
    if a.category != "stove":
        raise ValueError(f"`{predicate}` needs a stove, `{a.name}` is a {a.category}")
    turned_on = world.joint_state(a.name) >= pr.KNOB_ON_RAD
    return turned_on if predicate == "turned_on" else not turned_on
