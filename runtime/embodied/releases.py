"""Where a place lets its object go in the pybullet world: :class:`ReleaseSpots` reads the poses and boxes of
what is in or around the step's target and asks :mod:`runtime.embodied.release_spots`' geometry."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from lilo_dsl import ast
from lilo_dsl.plan import Plan, PlanStep
from runtime.interaction.grasps import (
    DEFAULT_GRASP,
    FINGER_OUT_M,
    FINGER_TOP_ABOVE_TCP_M,
    FINGERTIP_BELOW_TCP_M,
    GRASPS,
    HAND_HALF_M,
    SIDE_RELATIONS,
    beside_point,
    held_half_along,
    is_box,
    pick_finger_room_m,
    release_rotation,
    upright,
)
from runtime.interpreter.protocols import FloatArray

from .release_spots import (
    GATHER_ROOM_M,
    HEADROOM_SPARE_M,
    OCCUPANT_SLACK_M,
    ON_SPOT_SHARE,
    ON_SPOT_TURNS,
    SPOT_APART_M,
    SPOT_GAP_M,
    SPOT_PREFER_WORLD_XY_M,
    SPOT_TRIES,
    aligned_half_extents,
    free_release_spots,
    held_footprint_half,
    lane_free,
    lying_lane_spots,
    push_over,
    spread,
    turned_footprint_half,
)
from .side_spots import (
    ON_CROWDED_SHARE,
    Obstacle,
    Part,
    body_disc,
    footprint_on_table,
    free_side_spots,
    free_surface_spots,
    release_parts,
    side_clearance,
)

if TYPE_CHECKING:
    from runtime.sim.models import ObjectModel
    from runtime.sim.world import SimWorld


class Inside(NamedTuple):
    """What a release ``in`` a container lays its spots out from, in the container's frame."""

    box: tuple[FloatArray, FloatArray]
    """The inner box: lower and upper corners (3,)."""
    reach: tuple[FloatArray, FloatArray]
    """The part of it a release reaches (a drawer's: the part pulled out of its cabinet)."""
    held_half: FloatArray
    """The held footprint's half extents (2,), as it will be turned at the release."""
    occupants: list[tuple[FloatArray, FloatArray]]
    """Each occupant's footprint: centre (2,), half extents (2,)."""
    tops: list[float]
    """Each occupant's top's height over the inner floor."""
    nests: list[float | None]
    """The height a held object of its category nests in each occupant at (None: it does not)."""
    prefer: FloatArray
    """The point (2,) that breaks ties (:data:`SPOT_PREFER_WORLD_XY_M`; a drawer's: the robot's base)."""
    picks: list[tuple[FloatArray, FloatArray]]
    """Where the later picks of the occupants the held object stands taller than come down
    (:func:`occupant_pick_zones`): centre (2,), half extents (2,)."""


class ComingDown(NamedTuple):
    """What comes down at a release beside or on a target, in world xy (:meth:`ReleaseSpots._coming_down`)."""

    held_half: FloatArray
    """The held footprint's half extents (2,), as it will be turned at the release."""
    origin_from_centre: FloatArray
    """The held object's origin (2,) from its footprint's centre, as it will be turned at the release."""
    parts: list[Part]
    """The held object, the fingers around it and the hand above them (:func:`release_parts`)."""
    obstacles: list[Obstacle]
    """Every object's box and top but the held object's (and the target's, where it is left out)."""


class ReleaseSpots:
    """Chooses where a place lets go: a free spot in a container (from the oracle poses of what it
    holds), a free spot beside a target, and, for a reach that cannot get to the first choice, the
    next ones (:meth:`candidates`).

    The reacher asks first (it shifts the approach pose over the spot) and :meth:`keep` records the
    one it went to; the executor then takes that spot for the step and hands it to the policy as
    ``extras["release_offset_m"]``, and the push over of an object too tall to stand in a drawer the
    ``program`` (its plan) closes (:meth:`push`) as ``extras["release_push_m"]``.
    """

    def __init__(self, sim: SimWorld, program: Plan | None = None) -> None:
        self.sim = sim
        self.program = program
        self._last: tuple[int, FloatArray | None] | None = None
        self.no_room: str | None = None
        """Why the last :meth:`candidates` found no spot (it returned an empty list); None otherwise."""

    def plan(self, step: PlanStep, R_world_ee_at_release: FloatArray | None = None) -> FloatArray | None:
        """The release spot (3,) for ``step`` in its reference's frame (the first of :meth:`candidates`);
        None where none applies (the nominal release), or where none is (:meth:`candidates` empty).

        Args:
            step: the plan step (a ``place`` into a container, or beside a target, gets a spot).
            R_world_ee_at_release: (3, 3) the gripper orientation the release will have, to turn the held
                object's footprint; None takes the gripper as it is now.
        """
        found = self.candidates(step, R_world_ee_at_release, 1)
        spot = found[0] if found else None
        self.keep(step, spot)
        return spot

    def candidates(
        self, step: PlanStep, R_world_ee_at_release: FloatArray | None = None, limit: int = SPOT_TRIES
    ) -> list[FloatArray | None]:
        """The release spots (3,) for ``step`` in its reference's frame, best first (None: the nominal
        release), at most ``limit``, :data:`SPOT_APART_M` apart; the first is :meth:`plan`'s. Each is a
        release the step's check accepts: ``in``, the free spots in the container in
        :func:`free_release_spots`' order; ``right_of``/``left_of``, the free ones in the band where a
        later pick reaches them, nearest the nominal first (:func:`free_side_spots`); ``on``, the
        nominal, then spots :data:`ON_SPOT_SHARE` of the target's ``on_tolerance_m`` around it
        (:meth:`_on`), or on a surface that already carries something the free spots beside it
        (:meth:`_crowded`; empty, with :attr:`no_room` saying why, where there are none). Anything else:
        the nominal release alone. Empty too where a side release has no free spot and the nominal one
        would let the held object go over the table's edge: no release the step may make (the reach
        fails, still holding it)."""
        self.no_room = None
        container, held = step.reference, self.sim.holding()
        relation = step.params.get("relation", "on" if step.skill == "stack" else None)
        if step.skill not in ("place", "stack") or container is None or held is None:
            return [None]
        if relation in SIDE_RELATIONS:
            return self._beside(container, held, str(relation), R_world_ee_at_release, limit)
        if relation == "on":
            on_it = self._carried(container, held)
            if on_it or self._shared(step, container):
                return self._crowded(step, container, held, on_it, R_world_ee_at_release, limit)
            return self._on(container, limit)
        if relation != "in":
            return [None]
        found = self._in(step, held, R_world_ee_at_release, limit)
        return [None] if found is None else list(found)

    def keep(self, step: PlanStep, spot: FloatArray | None) -> None:
        """Record ``spot`` as the one ``step``'s release goes to (the one its reach went over)."""
        self._last = (step.index, spot)

    def take(self, step: PlanStep) -> FloatArray | None:
        """The spot kept for ``step`` by the reach before it, else one planned now."""
        if self._last is not None and self._last[0] == step.index:
            return self._last[1]
        return self.plan(step)

    def push(self, step: PlanStep, spot: FloatArray | None) -> FloatArray | None:
        """For a place ``in`` a drawer of an object too tall to stand in it as it closes, let go at
        ``spot`` (the step's, :meth:`take`): where the closed fingers then push it over across the drawer
        (:func:`push_over`: the tool-centre point's start and end (6,), the drawer's frame); None where
        the object stands low enough, or its lane across the drawer from ``spot`` is not free
        (:func:`lane_free`)."""
        container, held = step.reference, self.sim.holding()
        if spot is None or step.skill != "place" or step.params.get("relation") != "in":
            return None
        if container is None or held is None:
            return None
        tall = self._tall(step, held)
        inside = self._inside(container, held, None)
        if tall is None or inside is None:
            return None
        if not lane_free(spot, *inside.reach, inside.held_half, tall, inside.occupants):
            return None
        return push_over(spot, *inside.reach, inside.held_half, tall, FINGER_OUT_M, FINGERTIP_BELOW_TCP_M)

    def _tall(self, step: PlanStep, held: str) -> float | None:
        """The height of ``held``, upright, where its top comes within :data:`HEADROOM_SPARE_M` of the
        headroom of the drawer ``step`` puts it in (:attr:`~runtime.sim.models.ObjectModel.headroom_m`)
        and the program closes that drawer after ``step`` (:func:`closes_after`); None where it stays below
        it, lies, the step's target is no drawer, or nothing closes it (a later pick takes it again,
        standing, more surely than lying)."""
        sim = self.sim
        container = step.reference
        program = self.program
        if container is None or program is None or not closes_after(program, step.index, container):
            return None
        headroom = sim.entity(container).model.headroom_m
        if sim.entity(container).link < 0 or headroom is None or not upright(sim.object_pose(held)[:3, :3]):
            return None
        height = sim.entity(held).model.height_m
        return height if height > headroom - HEADROOM_SPARE_M else None

    def _on(self, target: str, limit: int) -> list[FloatArray | None]:
        """``on``: the nominal release, then up to ``limit - 1`` spots (target frame) around it,
        :data:`ON_SPOT_SHARE` of the target's ``on_tolerance_m`` away (the check's reach for the
        object's middle), those nearest :data:`SPOT_PREFER_WORLD_XY_M` (the arm's comfortable reach)
        first."""
        sim = self.sim
        radius = ON_SPOT_SHARE * sim.entity(target).model.on_tolerance_m
        T_world_b = sim.object_pose(target)
        turns = 2.0 * np.pi * np.arange(ON_SPOT_TURNS) / ON_SPOT_TURNS
        around = [radius * np.array([np.cos(a), np.sin(a), 0.0]) for a in turns]
        world = [(T_world_b[:3, :3] @ v + T_world_b[:3, 3])[:2] for v in around]
        order = np.argsort([np.linalg.norm(w - SPOT_PREFER_WORLD_XY_M) for w in world], kind="stable")
        zero = np.zeros(3)
        # The ring is closer than SPOT_APART_M around a small target: its spots keep its radius apart.
        ranked = spread([zero, *(around[k] for k in order)], limit, min(SPOT_APART_M, radius))
        return [None if spot is zero else spot for spot in ranked]

    def _carried(self, target: str, held: str) -> list[str]:
        """The objects ``target`` carries (directly or under others), ``held`` left out."""
        from runtime.sim.checks import carried_by  # here: importing runtime.sim loads pybullet

        sim = self.sim
        out = []
        for name in sim.object_names():
            entity = sim.entity(name)
            if name in (target, held) or entity.link >= 0 or entity.model.mass_kg == 0.0:
                continue
            if target in carried_by(sim, entity):
                out.append(name)
        return out

    def _shared(self, step: PlanStep, target: str) -> bool:
        """Whether the program places or stacks another object ``on`` ``target`` after ``step`` while the
        object ``step`` places there still stands there (no step picks it up again before)."""
        program = self.program
        if program is None:
            return False
        for later in program.steps[step.index :]:  # index is 1-based: the steps after this one
            if later.hand_after == step.needs_held and later.hand_before != step.needs_held:
                return False  # picked off again first: the later object has the surface to itself
            relation = later.params.get("relation", "on" if later.skill == "stack" else None)
            placed = later.skill in ("place", "stack") and later.reference == target and relation == "on"
            if placed and later.needs_held != step.needs_held:
                return True
        return False

    def _crowded(
        self,
        step: PlanStep,
        target: str,
        held: str,
        on_it: list[str],
        R_world_ee_at_release: FloatArray | None,
        limit: int,
    ) -> list[FloatArray | None]:
        """``on`` a surface that carries ``on_it`` already, or that a later step puts another object on
        (:meth:`_shared`): spots (3,, the target's frame, from the nominal release) where the held
        object's middle lies within :data:`ON_CROWDED_SHARE` of the target's ``on_tolerance_m`` of the
        target's middle and it, the fingers and the hand (turned as the policy turns them,
        :func:`~runtime.interaction.grasps.release_rotation`) keep clear of everything standing there
        (:func:`free_surface_spots`). Nearest the middle first where something stands there; where the
        surface is still empty, nearest that radius out along world y, away from the robot's middle line
        (``y = 0``), so that the next object has the other side (no spot free there: :meth:`_on`'s; a moka
        pot on a bowl had none). Where something stands there and no spot is free, the nominal release
        where it keeps the held object itself :data:`SPOT_GAP_M` off them; else empty, with
        :attr:`no_room` saying why."""
        sim = self.sim
        T_world_b = sim.object_pose(target)
        R_world_b = T_world_b[:3, :3]
        T_world_ee = sim.ee_pose()
        R_arrive = T_world_ee[:3, :3] if R_world_ee_at_release is None else R_world_ee_at_release
        held_upright = upright(sim.object_pose(held)[:3, :3])
        R_world_ee = R_world_b @ release_rotation("on", R_world_b.T @ R_arrive, R_world_b, held_upright)
        held_half, origin_from_centre, parts, obstacles = self._coming_down(
            held, T_world_ee, R_world_ee, turned_footprint_half, (held, target)
        )
        b_lo, b_hi = (np.asarray(v, dtype=np.float64) for v in sim.object_aabb(target))
        tolerance = sim.entity(target).model.on_tolerance_m
        radius = ON_CROWDED_SHARE * tolerance
        centre = T_world_b[:2, 3]
        toward = None
        if not on_it:
            away = 1.0 if centre[1] >= 0.0 else -1.0
            toward = centre + np.array([0.0, away * radius])
        found = free_surface_spots(
            centre, radius, held_half, obstacles, parts, float(b_hi[2]), b_lo[:2], b_hi[:2],
            toward, origin_from_centre, limit,
        )  # fmt: skip
        if not found and not on_it:
            return self._on(target, limit)  # nothing stands there yet: the nominal release and its ring
        held_alone = [Part(np.zeros(2), np.asarray(held_half, dtype=np.float64), 0.0)]
        if (
            not found
            and side_clearance(centre - origin_from_centre, held_alone, obstacles, float(b_hi[2]))
            >= SPOT_GAP_M
        ):
            # The nominal release keeps the held object off what stands there (a bowl on a stove beside
            # a moka pot, its hand over the pot's top): as before, let go there.
            return [None]
        if not found:
            self.no_room = (
                f"no free spot on {target} for {held}: {', '.join(on_it)} already on it leave(s) no room "
                f"for its {2 * held_half[0] * 100:.1f} x {2 * held_half[1] * 100:.1f} cm footprint (and the "
                f"fingers) with its middle within {radius * 100:.1f} cm of {target}'s"
            )
            return []
        out: list[FloatArray | None] = []
        for xy in found:
            # The held origin's move from the target's middle (the nominal release), in b's frame.
            move = xy + origin_from_centre - centre
            out.append(R_world_b.T @ np.array([move[0], move[1], 0.0]))
        return out

    def _coming_down(
        self,
        held: str,
        T_world_ee: FloatArray,
        R_world_ee: FloatArray,
        footprint_half: Callable[[FloatArray, ObjectModel], FloatArray],
        skip: tuple[str, ...],
        discs: bool = False,
    ) -> ComingDown:
        """What comes down at a release beside or on a target once the hand, at ``T_world_ee`` (4, 4) now,
        is turned to ``R_world_ee`` (3, 3): the held footprint's half extents (2,, world xy), from
        ``footprint_half`` of the turned held object where it is upright and its bounding box turned
        otherwise; the held object's origin (2,) from its footprint's centre; the held object, fingers and
        hand (:func:`release_parts`); and every object but those in ``skip`` as an obstacle. With
        ``discs``, a round held object and round obstacles carry the disc that bounds them too
        (:func:`round_disc`)."""
        sim = self.sim
        turn = R_world_ee @ T_world_ee[:3, :3].T  # the hand's turn from now to the release
        T_world_held = sim.object_pose(held)
        h_lo, h_hi = (np.asarray(v, dtype=np.float64) for v in sim.object_aabb(held))
        if upright(T_world_held[:3, :3]):
            held_half = footprint_half(turn @ T_world_held[:3, :3], sim.entity(held).model)
        else:
            held_half = np.abs(turn[:2, :2]) @ ((h_hi[:2] - h_lo[:2]) / 2.0)
        centre_now = (h_lo + h_hi) / 2.0
        origin_now = T_world_held[:3, 3] - centre_now
        origin_now[2] = 0.0
        tcp_now = T_world_ee[:3, 3] - centre_now
        tcp_now[2] = 0.0
        held_disc = None
        if discs:  # around the held origin as it will be at the release, the hand turned
            T_release = T_world_held.copy()
            T_release[:3, :3] = turn @ T_world_held[:3, :3]
            turned = body_disc(sim.entity(held).model, T_release)
            held_disc = None if turned is None else ((turn @ origin_now)[:2], turned[1])
        parts = release_parts(
            held_half,
            (turn @ tcp_now)[:2],
            float(T_world_ee[2, 3] - h_lo[2]),
            sim.gripper_width_m(),
            R_world_ee[:2, 1],
            held_disc,
        )
        obstacles: list[Obstacle] = []
        for name in sim.object_names():
            if name in skip:
                continue
            o_lo, o_hi = (np.asarray(v, dtype=np.float64) for v in sim.object_aabb(name))
            disc = body_disc(sim.entity(name).model, sim.object_pose(name)) if discs else None
            if disc is None:
                obstacles.append((o_lo[:2], o_hi[:2], float(o_hi[2])))
            else:
                obstacles.append((o_lo[:2], o_hi[:2], float(o_hi[2]), disc))
        return ComingDown(held_half, (turn @ origin_now)[:2], parts, obstacles)

    def _in(
        self, step: PlanStep, held: str, R_world_ee_at_release: FloatArray | None, limit: int
    ) -> list[FloatArray] | None:
        """``in``: the free spots in the container (:func:`free_release_spots`); for an object too tall
        to stand in a drawer as it closes (:meth:`_tall`), those from which it is pushed over across it
        (:func:`lying_lane_spots`) where there are any; None for a target that is no container."""
        container = step.reference
        assert container is not None
        inside = self._inside(container, held, R_world_ee_at_release)
        if inside is None:
            return None
        sim = self.sim
        (lo, hi), spot_box, held_half, occupants, tops, nests, prefer, picks = inside
        tall = self._tall(step, held)
        if tall is not None:
            lane = lying_lane_spots(*spot_box, held_half, tall, occupants, prefer, limit)
            if lane:
                return lane
        held_model = sim.entity(held).model
        held_lo, held_hi = sim.object_aabb(held)
        T_world_ee = sim.ee_pose()
        R_world_ee = T_world_ee[:3, :3] if R_world_ee_at_release is None else R_world_ee_at_release
        T_c_world: FloatArray = np.asarray(np.linalg.inv(sim.object_pose(container)), dtype=np.float64)
        room, fingertips, hand, hand_bottom = None, 0.0, None, 0.0
        if upright(sim.object_pose(held)[:3, :3]):
            # A later upright pick closes the fingers along the line they close on now (a box's y; a
            # can's pick turns its fingers along a wall it stands against), a quarter turn of the
            # container's axes (release_rotation).
            closing = np.abs((T_c_world[:3, :3] @ R_world_ee)[:2, 1])
            k = int(np.argmax(closing))
            room = np.zeros(2)
            room[k] = pick_finger_room_m(held_model.category, float(held_half[k]))
            grasp = GRASPS.get(held_model.category, DEFAULT_GRASP)
            fingertips = grasp.center_ee_m[2] - FINGERTIP_BELOW_TCP_M
            if room[k] > 0.0:  # a grasp centred on the object: so is the hand
                hand = np.full(2, HAND_HALF_M[0])
                hand[k] = HAND_HALF_M[1]
                hand_bottom = grasp.center_ee_m[2] + FINGER_TOP_ABOVE_TCP_M
        # It stays in when the middle of its body does (``in``'s test, less a centimetre to spare).
        rest_limit = float(hi[2] - lo[2]) - float(held_hi[2] - held_lo[2]) / 2.0
        return free_release_spots(
            *spot_box,
            held_half,
            occupants,
            prefer,
            tops,
            rest_limit,
            nests,
            limit,
            room,
            fingertips,
            hand,
            hand_bottom,
            picks,
            # A drawer's open part ends at the cabinet's front, no wall: a bowl gathered to that end
            # came to rest tilted against it, out of the drawer.
            np.inf if sim.entity(container).link >= 0 else GATHER_ROOM_M,
        )

    def _inside(self, container: str, held: str, R_world_ee_at_release: FloatArray | None) -> Inside | None:
        """What :meth:`_in` lays its spots out from (:class:`Inside`, the container's frame); None for a
        target that is no container."""
        sim = self.sim
        holder = sim.entity(container)
        box = holder.model.inner_box_m
        if box is None:
            return None
        lo, hi = np.asarray(box[0], dtype=np.float64), np.asarray(box[1], dtype=np.float64)
        # A drawer offers only the part pulled out of its cabinet; objects anywhere in it are occupants.
        sliding = holder.link >= 0
        spot_box = holder.model.open_inner_box(sim.joint_state(container)) if sliding else box
        assert spot_box is not None
        T_c_world: FloatArray = np.asarray(np.linalg.inv(sim.object_pose(container)), dtype=np.float64)
        T_world_ee = sim.ee_pose()
        R_ee_held = T_world_ee[:3, :3].T @ sim.object_pose(held)[:3, :3]
        R_world_ee = T_world_ee[:3, :3] if R_world_ee_at_release is None else R_world_ee_at_release
        R_c_held = T_c_world[:3, :3] @ R_world_ee @ R_ee_held
        if upright(sim.object_pose(held)[:3, :3]):
            held_half = held_footprint_half(R_c_held, sim.entity(held).model)
        else:  # held lying (picked after it fell over): its footprint is its side's
            _, held_half, _ = _box_in(sim, held, T_c_world)
        occupants: list[tuple[FloatArray, FloatArray]] = []
        tops: list[float] = []
        nests: list[float | None] = []
        picks: list[tuple[FloatArray, FloatArray]] = []
        held_model = sim.entity(held).model
        held_lo, held_hi = sim.object_aabb(held)
        held_height = float(held_hi[2] - held_lo[2])
        for name in sim.object_names():
            entity = sim.entity(name)
            if name in (container, held) or entity.link >= 0 or entity.model.mass_kg == 0.0:
                continue
            T_c_o = T_c_world @ sim.object_pose(name)
            p = T_c_o[:3, 3]
            inside_xy = np.all(p[:2] >= lo[:2] - OCCUPANT_SLACK_M) and np.all(
                p[:2] <= hi[:2] + OCCUPANT_SLACK_M
            )
            if inside_xy and lo[2] - 0.03 <= p[2] <= hi[2] + 0.05:
                centre, half, top = _box_in(sim, name, T_c_world)
                if upright(T_c_o[:3, :3]):
                    centre = p[:2].copy()
                    half = aligned_half_extents(T_c_o[:3, :3], entity.model.half_footprint_m)
                    category = entity.model.category
                    picks += occupant_pick_zones(category, T_c_o[:3, :3], centre, half, held_height)
                occupants.append((centre, half))
                tops.append(top - float(lo[2]))
                nest = entity.model.nest_rest_m
                nestable = nest is not None and entity.category == held_model.category
                nestable = nestable and upright(T_c_o[:3, :3]) and upright(sim.object_pose(held)[:3, :3])
                nests.append(float(p[2] - lo[2]) + nest if nestable and nest is not None else None)
        toward = (0.0, 0.0) if sliding else SPOT_PREFER_WORLD_XY_M
        prefer = (T_c_world @ np.array([*toward, 0.0, 1.0]))[:2].astype(np.float64)
        reach = (np.asarray(spot_box[0], dtype=np.float64), np.asarray(spot_box[1], dtype=np.float64))
        return Inside((lo, hi), reach, held_half, occupants, tops, nests, prefer, picks)

    def _beside(
        self, target: str, held: str, relation: str, R_world_ee_at_release: FloatArray | None, limit: int
    ) -> list[FloatArray | None]:
        """Spots (3,) in the target's frame, relative to the nominal release beside it, in
        :func:`free_side_spots`' order: None for the nominal release (first where it is free, alone
        where no spot is and the held footprint there lies on the table and on nothing taller than the
        fingertips (:meth:`_standing_at`); none at all where it does not: a moka pot carried lying, 18
        cm across, let go right of a plate 10 cm from the table's side edge fell off the table, and
        :attr:`no_room` names what stands there), the others where the held object, the fingers or the
        hand would come down on something there (the target, another object, a cabinet) or a reach
        cannot get there. The hand is turned as the policy turns it
        (:func:`~runtime.interaction.grasps.release_rotation`)."""
        sim = self.sim
        T_world_b = sim.object_pose(target)
        R_world_b = T_world_b[:3, :3]
        T_world_ee = sim.ee_pose()
        R_arrive = T_world_ee[:3, :3] if R_world_ee_at_release is None else R_world_ee_at_release
        held_upright = upright(sim.object_pose(held)[:3, :3])
        R_b_ee = release_rotation(relation, R_world_b.T @ R_arrive, R_world_b, held_upright)
        R_world_ee = R_world_b @ R_b_ee
        # The policy's nominal point (release_tcp's): from the held category's footprint and grasp.
        side_b = R_world_b.T @ np.array([0.0, SIDE_RELATIONS[relation], 0.0])
        side_b[2] = 0.0
        side_b /= max(float(np.linalg.norm(side_b)), 1e-9)
        held_half_side = held_half_along(sim.category(held), R_b_ee, side_b)
        nominal_b = beside_point(sim.category(target), relation, R_world_b, held_half_side)
        nominal = R_world_b @ nominal_b + T_world_b[:3, 3]
        bottom_z, nominal_xy = float(nominal[2]), nominal[:2]
        held_half, origin_from_centre, parts, obstacles = self._coming_down(
            held, T_world_ee, R_world_ee, held_footprint_half, (held,), discs=True
        )
        b_lo, b_hi = (np.asarray(v, dtype=np.float64) for v in sim.object_aabb(target))
        from runtime.sim.bodies import TABLE_CENTRE_M, TABLE_HALF_M

        table_lo = np.array(TABLE_CENTRE_M) - np.array(TABLE_HALF_M[:2])
        table_hi = np.array(TABLE_CENTRE_M) + np.array(TABLE_HALF_M[:2])
        side = SIDE_RELATIONS[relation]
        args = (nominal_xy, b_lo[:2], b_hi[:2], side, held_half, obstacles, table_lo, table_hi)
        found = free_side_spots(*args, origin_from_centre, limit, parts, bottom_z)
        if not found and not footprint_on_table(nominal_xy, held_half, table_lo, table_hi):
            return []  # the nominal release lets go over the table's edge
        # What reaches above the fingertips at the nominal point: the held object, the fingers and the
        # hand come down on it (a plate or a bowl lower than them takes the held object on or beside it,
        # and the check may still hold).
        tips_z = bottom_z + parts[1].above_bottom_m
        standing = [] if found else self._standing_at(nominal_xy, parts[0], tips_z, (held, target))
        if standing:
            self.no_room = (
                f"no free spot {relation} {target} for {held}: {', '.join(standing)} stand(s) where it "
                f"would be let go, and no spot beside {target} keeps it on the table, off the others and "
                "within reach"
            )
            return []
        out: list[FloatArray | None] = []
        for xy in found:
            if np.allclose(xy, nominal_xy):
                out.append(None)
                continue
            # A world move along the table, in b's frame (with a z of its own where b is tilted).
            spot: FloatArray = R_world_b.T @ np.array([xy[0] - nominal_xy[0], xy[1] - nominal_xy[1], 0.0])
            out.append(spot)
        return out or [None]

    def _standing_at(
        self, xy_m: FloatArray, held: Part, top_above_m: float, skip: tuple[str, ...]
    ) -> list[str]:
        """The objects (but those in ``skip``) reaching above ``top_above_m`` that the held footprint
        (``held``, :func:`~runtime.embodied.side_spots.release_parts`' first part, its centre at ``xy_m``
        (2,)) reaches more than :data:`STANDING_OVERLAP_M` into (its box, or the disc that bounds a
        body: :func:`~runtime.embodied.side_spots.body_disc`): what a release there would come down on."""
        out: list[str] = []
        for name in self.sim.object_names():
            if name in skip:
                continue
            lo, hi = (np.asarray(v, dtype=np.float64) for v in self.sim.object_aabb(name))
            if float(hi[2]) <= top_above_m:
                continue
            disc = body_disc(self.sim.entity(name).model, self.sim.object_pose(name))
            obstacle: Obstacle = (
                (lo[:2], hi[:2], float(hi[2])) if disc is None else (lo[:2], hi[:2], float(hi[2]), disc)
            )
            if side_clearance(xy_m, [held], [obstacle], top_above_m) < -STANDING_OVERLAP_M:
                out.append(name)
        return out


STANDING_OVERLAP_M = 0.025
"""How far another object reaching above the fingertips may reach into the held footprint at a side
release's nominal point (where no spot is free) before the release counts as coming down on it: a mug let
go right of a plate where another mug stood came to rest on top of it, and a pudding box let go left of a
plate where a moka pot stood knocked the pot over (generated teatime G18, G6: the mug's box reached 9.6 cm
into the held mug's 10.6), where an overlap of a centimetre or two leaves the held object let go against
its side, standing on the table."""


def closes_after(plan: Plan, index: int, drawer: str) -> bool:
    """Whether ``plan`` closes ``drawer`` after its step ``index``: a later step's ``close`` of it, or a
    ``closed(drawer)`` atom of the goal that no ``not`` negates."""
    if any(s.index > index and s.skill == "close" and s.reference == drawer for s in plan.steps):
        return True

    def wants_closed(cond: ast.Cond) -> bool:
        if isinstance(cond, ast.Atom):
            return cond.predicate.name == "closed" and [a.name for a in cond.args] == [drawer]
        if isinstance(cond, ast.Not):
            return False
        return any(wants_closed(c) for c in cond.operands)

    return plan.goal is not None and wants_closed(plan.goal)


def _box_in(sim: SimWorld, name: str, T_c_world: FloatArray) -> tuple[FloatArray, FloatArray, float]:
    """The world bounding box of ``name`` seen in a container's frame: its centre (2,) and half extents
    (2,) in the container's xy, and its top's height (container frame)."""
    lo, hi = sim.object_aabb(name)
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    c = corners @ T_c_world[:3, :3].T + T_c_world[:3, 3]
    c_lo, c_hi = c.min(axis=0), c.max(axis=0)
    return (c_lo[:2] + c_hi[:2]) / 2.0, (c_hi[:2] - c_lo[:2]) / 2.0, float(c_hi[2])


def occupant_pick_zones(
    category: str, R_c_o: FloatArray, centre: FloatArray, half: FloatArray, held_height_m: float
) -> list[tuple[FloatArray, FloatArray]]:
    """Where a later upright pick of an occupant box (:func:`~runtime.interaction.grasps.is_box`) of
    ``category``, turned ``R_c_o`` (3, 3) in the container frame, its footprint ``centre`` (2,) and
    ``half`` (2,) there, comes down, for a held object ``held_height_m`` tall let go beside it (each
    centre (2,), half extents (2,)): its open fingers' reach along the line they close on
    (:func:`~runtime.interaction.grasps.pick_finger_room_m`), where the held object stands taller
    than their tips, and its open hand (:data:`~runtime.interaction.grasps.HAND_HALF_M`, 21 cm long
    along that line), where it stands taller than the hand's underside. Empty for another category
    (a can's or a bowl's pick turns to a side with room). A carton let go in a basket 2.6 cm from a
    butter box's side, along that line, had every pick of the box come down with the hand on it: the
    hand shoved the basket along and the box fell over."""
    if not is_box(category):
        return []
    grasp = GRASPS.get(category, DEFAULT_GRASP)
    closing = R_c_o[:2, :2] @ np.array([np.sin(grasp.yaw_rad), -np.cos(grasp.yaw_rad)])
    k = int(np.argmax(np.abs(closing)))
    zones: list[tuple[FloatArray, FloatArray]] = []
    if held_height_m > grasp.center_ee_m[2] - FINGERTIP_BELOW_TCP_M:
        fingers = np.asarray(half, dtype=np.float64).copy()
        fingers[k] += pick_finger_room_m(category, float(half[k]))
        zones.append((np.asarray(centre, dtype=np.float64), fingers))
    if held_height_m > grasp.center_ee_m[2] + FINGER_TOP_ABOVE_TCP_M:
        hand = np.full(2, HAND_HALF_M[0])
        hand[k] = HAND_HALF_M[1]
        zones.append((np.asarray(centre, dtype=np.float64), hand))
    return zones
