"""The ``layout:`` section of a scene manifest: its schema, the seeded sampling of object placements in its
regions, and the checks that the simulator can build it (run by the scene loader, so ``lilo check`` reports
them at the YAML key).

Regions are LIBERO-style: a centre (x, y) and half-size in metres in the *table frame* (origin
``origin_m`` in the world, axes parallel to the world's: +x away from the robot, +y to the robot's left), and
a yaw range in degrees. Example::

    layout:
      regions:
        basket_init: {centre_m: [0.00, 0.26], half_m: [0.01, 0.01]}
        soup_init: {centre_m: [0.05, -0.10], yaw_deg: [-20, 20]}
      place: {basket_1: basket_init, alphabet_soup_1: soup_init}
      fixtures:
        cabinet_1: {category: cabinet, region: cabinet_init, drawer: bottom_drawer}
      distractors: {count: [1, 2], categories: [red_mug, milk], regions: [free_a, free_b]}

Footprints come from :mod:`lilo_dsl.catalogue`, the simulator's models as data.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from . import catalogue

TABLE_ORIGIN_M: tuple[float, float] = (0.55, 0.0)
"""Default world (x, y) of the table frame, in which regions are given (LIBERO's regions fit around it)."""

SPACING_M = 0.012
"""The least gap between two placed footprints."""
TRIES = 200
"""Draws per task object or fixture before its region counts as full."""
DISTRACTOR_TRIES = TRIES // 4
"""Draws per distractor before it is left out: a quarter of an object's :data:`TRIES`, since a distractor
left out only thins the clutter where an object left out breaks the layout."""
PROBE_SEEDS = 10
"""The scene loader samples the layouts of seeds 0..PROBE_SEEDS-1; one that cannot be placed is an error,
one that places fewer distractors than ``count``'s low end a warning (:func:`short_distractors`)."""


class _Strict(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)


class Region(_Strict):
    """A rectangle of the table, centre ± half-size (m, table frame), and a yaw range (degrees)."""

    centre_m: tuple[float, float]
    half_m: tuple[float, float] = (0.025, 0.025)
    yaw_deg: tuple[float, float] = (0.0, 0.0)


class Fixture(_Strict):
    """A fixture that is not itself a manifest object (a cabinet); ``drawer`` names its drawer object."""

    category: str
    region: str
    drawer: str | None = None


class Distractors(_Strict):
    """Random visual distractors: how many (inclusive range), of which categories, in which regions."""

    count: tuple[int, int] = (0, 0)
    categories: tuple[str, ...] = ()
    regions: tuple[str, ...] = ()


class Layout(_Strict):
    """Where everything of a scene goes: regions, the region of each object, fixtures and distractors."""

    origin_m: tuple[float, float] = TABLE_ORIGIN_M
    regions: dict[str, Region]
    place: dict[str, str] = Field(default_factory=dict)
    fixtures: dict[str, Fixture] = Field(default_factory=dict)
    distractors: Distractors = Distractors()


class SceneObjectLike(Protocol):
    """What the checks read of a manifest object (``lilo_dsl.scene.SceneObject``)."""

    @property
    def category(self) -> str: ...

    @property
    def kinds(self) -> tuple[str, ...]: ...


Loc = tuple[str | int, ...]
Problem = tuple[Loc, str]
"""A problem with a layout: the key path it is about (from the manifest's top) and what is wrong."""


@dataclass(frozen=True)
class Placement:
    """A sampled pose on the table: world (x, y) in metres and yaw in radians."""

    name: str
    category: str
    x_m: float
    y_m: float
    yaw_rad: float


class PlacementError(ValueError):
    """A task object or fixture found no free spot in its region; ``name`` is the one that did not fit."""

    def __init__(self, message: str, name: str) -> None:
        super().__init__(message)
        self.name = name


def _half(category: str) -> tuple[float, float]:
    return catalogue.MODELS[category].half_footprint_m


def _corners(p: Placement, margin_m: float) -> np.ndarray:
    hx, hy = _half(p.category)
    hx, hy = hx + margin_m / 2.0, hy + margin_m / 2.0
    c, s = np.cos(p.yaw_rad), np.sin(p.yaw_rad)
    local = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])
    rot = np.array([[c, -s], [s, c]])
    return np.asarray(local @ rot.T + np.array([p.x_m, p.y_m]))


def _rect_circle(rect: Placement, circle: Placement, margin_m: float) -> bool:
    hx, hy = _half(rect.category)
    radius = max(_half(circle.category)) + margin_m
    c, s = np.cos(rect.yaw_rad), np.sin(rect.yaw_rad)
    dx, dy = circle.x_m - rect.x_m, circle.y_m - rect.y_m
    local = np.array([c * dx + s * dy, -s * dx + c * dy])
    nearest = np.clip(local, [-hx, -hy], [hx, hy])
    return bool(np.linalg.norm(local - nearest) < radius)


def overlaps(a: Placement, b: Placement, margin_m: float = SPACING_M) -> bool:
    """Whether the footprints of two placements, ``margin_m`` apart at least, intersect.

    Round models (cans, bowls, plates, mugs, the moka pot) are circles, the others oriented rectangles.
    """
    round_a = catalogue.MODELS[a.category].round_footprint
    round_b = catalogue.MODELS[b.category].round_footprint
    if round_a and round_b:
        reach = max(_half(a.category)) + max(_half(b.category)) + margin_m
        return bool(np.hypot(a.x_m - b.x_m, a.y_m - b.y_m) < reach)
    if round_a or round_b:
        return _rect_circle(b, a, margin_m) if round_a else _rect_circle(a, b, margin_m)
    ca, cb = _corners(a, margin_m), _corners(b, margin_m)
    for poly in (ca, cb):
        for i in range(4):
            edge = poly[(i + 1) % 4] - poly[i]
            axis = np.array([-edge[1], edge[0]])
            pa, pb = ca @ axis, cb @ axis
            if pa.max() < pb.min() or pb.max() < pa.min():
                return False
    return True


def _sample(rng: np.random.Generator, layout: Layout, region: str, name: str, category: str) -> Placement:
    r = layout.regions[region]
    x = layout.origin_m[0] + r.centre_m[0] + rng.uniform(-r.half_m[0], r.half_m[0])
    y = layout.origin_m[1] + r.centre_m[1] + rng.uniform(-r.half_m[1], r.half_m[1])
    yaw = np.deg2rad(rng.uniform(r.yaw_deg[0], r.yaw_deg[1]))
    return Placement(name, category, float(x), float(y), float(yaw))


def sample_placements(
    scene_name: str, objects: Mapping[str, SceneObjectLike], layout: Layout, seed: int
) -> list[Placement]:
    """Seeded placements for fixtures, then scene objects, then distractors, none overlapping.

    The same (objects, layout, seed) always gives the same list. A task object or fixture that finds no
    free spot in :data:`TRIES` draws is a broken layout (:class:`PlacementError`); a distractor that finds
    none in :data:`DISTRACTOR_TRIES` is left out (:func:`short_distractors` warns of it).
    """
    rng = np.random.default_rng(seed)
    placed: list[Placement] = []
    wanted = [(n, f.region, f.category) for n, f in layout.fixtures.items()]
    wanted += [(n, layout.place[n], objects[n].category) for n in layout.place]
    for name, region, category in wanted:
        for _ in range(TRIES):
            p = _sample(rng, layout, region, name, category)
            if not any(overlaps(p, q) for q in placed):
                placed.append(p)
                break
        else:
            others = ", ".join(
                q.name for q in placed if overlaps(_sample(rng, layout, region, name, category), q)
            )
            raise PlacementError(
                f"scene `{scene_name}`: no free spot for `{name}` in region `{region}` with seed {seed}"
                f" ({TRIES} draws; it overlaps {others or 'what is placed'})",
                name,
            )
    d = layout.distractors
    count = int(rng.integers(d.count[0], d.count[1] + 1)) if d.count[1] > 0 else 0
    for i in range(count):
        category = str(rng.choice(list(d.categories)))
        for _ in range(DISTRACTOR_TRIES):
            p = _sample(rng, layout, str(rng.choice(list(d.regions))), f"distractor_{i + 1}", category)
            if not any(overlaps(p, q) for q in placed):
                placed.append(p)
                break
    return placed


def placement_key(layout: Layout, name: str) -> Loc:
    """The manifest key a placement of ``name`` comes from (``layout.place.NAME`` or its fixture)."""
    return ("layout", "fixtures", name) if name in layout.fixtures else ("layout", "place", name)


def check_layout(scene_name: str, objects: Mapping[str, SceneObjectLike], layout: Layout) -> list[Problem]:
    """Everything the simulator needs of a scene with a layout, as located problems (none: it builds).

    Objects must be categories the simulator has models of, with kinds those models support; every object
    needs a region (a drawer, a fixture); regions must lie on the table, those of task objects and fixtures
    within the arm's reach; distractors must be few and movable; and the layouts of seeds
    0..:data:`PROBE_SEEDS`-1 must place every object and fixture.
    """
    problems = _objects(objects, layout) + _references(objects, layout)
    if problems:
        return problems
    problems = _regions(objects, layout)
    if problems:
        return problems
    for seed in range(PROBE_SEEDS):
        try:
            sample_placements(scene_name, objects, layout, seed)
        except PlacementError as e:
            return [(placement_key(layout, e.name), str(e).removeprefix(f"scene `{scene_name}`: "))]
    return []


def short_distractors(
    scene_name: str, objects: Mapping[str, SceneObjectLike], layout: Layout
) -> list[Problem]:
    """The layout's distractors falling short, as a located warning (none: they do not): with each seed
    of 0..:data:`PROBE_SEEDS`-1, :func:`sample_placements` (what the simulator builds with that seed) is
    counted, and where it places fewer distractors than ``count``'s low end with any of them (a distractor
    that finds no free spot in its draws is left out), one problem at ``layout.distractors.count`` names
    those seeds and the fewest placed. It is sound for those seeds: their runs show that few. Seeds past
    them are not sampled, so a layout that falls short only with later seeds has no warning. Call it on
    a layout :func:`check_layout` passes (it places every object and fixture with these seeds)."""
    lo = layout.distractors.count[0]
    if lo == 0:
        return []
    others = len(layout.fixtures) + len(layout.place)
    placed = {
        seed: len(sample_placements(scene_name, objects, layout, seed)) - others
        for seed in range(PROBE_SEEDS)
    }
    short = [seed for seed, n in placed.items() if n < lo]
    if not short:
        return []
    fewest = min(placed[seed] for seed in short)
    which = (
        f"every one of seeds 0-{PROBE_SEEDS - 1} (the fewest placed: {fewest})"
        if len(short) == PROBE_SEEDS
        else f"{len(short)} of seeds 0-{PROBE_SEEDS - 1} ({', '.join(map(str, short))}; the fewest placed:"
        f" {fewest})"
    )
    return [
        (
            ("layout", "distractors", "count"),
            f"the layout places fewer distractors than `count`'s low end {lo} with {which}: a distractor"
            f" that finds no free spot in {DISTRACTOR_TRIES} draws is left out",
        )
    ]


def _objects(objects: Mapping[str, SceneObjectLike], layout: Layout) -> list[Problem]:
    problems: list[Problem] = []
    if len(objects) + len(layout.fixtures) > catalogue.MAX_OBJECTS:
        problems.append(
            (
                ("objects",),
                f"{len(objects) + len(layout.fixtures)} objects and fixtures: a simulator scene"
                f" holds at most {catalogue.MAX_OBJECTS}",
            )
        )
    for name, obj in objects.items():
        allowed = catalogue.kinds_of(obj.category)
        if allowed is None:
            problems.append((("objects", name, "category"), _no_model(obj.category)))
            continue
        extra = [k for k in obj.kinds if k not in allowed]
        if extra:
            can = ", ".join(sorted(allowed)) or "no kinds: it is a layout fixture"
            problems.append(
                (
                    ("objects", name, "kinds"),
                    f"`{name}`: a {obj.category} in the simulator cannot be {', '.join(extra)} (it can be:"
                    f" {can})",
                )
            )
    for name, fixture in layout.fixtures.items():
        info = catalogue.MODELS.get(fixture.category)
        if info is None:
            problems.append((("layout", "fixtures", name, "category"), _no_model(fixture.category)))
        elif fixture.drawer is not None and info.joint_name != "drawer":
            problems.append((("layout", "fixtures", name, "drawer"), f"a {fixture.category} has no drawer"))
    d = layout.distractors
    for i, category in enumerate(d.categories):
        info = catalogue.MODELS.get(category)
        if info is None:
            problems.append((("layout", "distractors", "categories", i), _no_model(category)))
        elif info.fixed:
            problems.append(
                (("layout", "distractors", "categories", i), f"a {category} is a fixture, not a distractor")
            )
    lo, hi = d.count
    if not 0 <= lo <= hi:
        problems.append((("layout", "distractors", "count"), "needs 0 <= count[0] <= count[1]"))
    elif hi > catalogue.MAX_DISTRACTORS:
        problems.append(
            (
                ("layout", "distractors", "count"),
                f"{hi} distractors: at most {catalogue.MAX_DISTRACTORS} (each is a body of the simulation)",
            )
        )
    elif hi > 0 and not (d.categories and d.regions):
        problems.append((("layout", "distractors"), "distractors need `categories` and `regions`"))
    return problems


def _no_model(category: str) -> str:
    known = ", ".join(sorted([*catalogue.MODELS, *catalogue.JOINT_CATEGORIES]))
    return f"the simulator has no model of category `{category}` (it has: {known})"


def _references(objects: Mapping[str, SceneObjectLike], layout: Layout) -> list[Problem]:
    problems: list[Problem] = []
    refs: list[tuple[Loc, str]] = [(("layout", "place", k), v) for k, v in layout.place.items()]
    refs += [(("layout", "fixtures", k, "region"), f.region) for k, f in layout.fixtures.items()]
    refs += [(("layout", "distractors", "regions", i), r) for i, r in enumerate(layout.distractors.regions)]
    for loc, region in refs:
        if region not in layout.regions:
            problems.append((loc, f"`{'.'.join(map(str, loc[1:]))}` names unknown region `{region}`"))
    drawers: dict[str, str] = {}
    for name, fixture in layout.fixtures.items():
        if name in objects:
            problems.append((("layout", "fixtures", name), f"fixture `{name}` is also a scene object"))
        if fixture.drawer is None:
            continue
        drawer = objects.get(fixture.drawer)
        if drawer is None or drawer.category != "drawer":
            problems.append(
                (
                    ("layout", "fixtures", name, "drawer"),
                    f"`{fixture.drawer}` is no drawer object of the scene",
                )
            )
        elif fixture.drawer in drawers:
            problems.append(
                (
                    ("layout", "fixtures", name, "drawer"),
                    f"`{fixture.drawer}` is already the drawer of `{drawers[fixture.drawer]}`",
                )
            )
        drawers.setdefault(fixture.drawer, name)
    for name, obj in objects.items():
        if obj.category == "drawer":
            if name not in drawers:
                problems.append((("objects", name), f"drawer `{name}` is no fixture's `drawer`"))
            if name in layout.place:
                problems.append((("layout", "place", name), f"drawer `{name}` moves with its fixture"))
        elif name not in layout.place:
            problems.append((("layout", "place"), f"object `{name}` has no region in `place`"))
    for name in layout.place:
        if name not in objects:
            problems.append((("layout", "place", name), f"`place.{name}`: not an object of the scene"))
    return problems


def _regions(objects: Mapping[str, SceneObjectLike], layout: Layout) -> list[Problem]:
    """Regions on the table (with the footprints placed in them), and those of task objects in reach."""
    users: dict[str, list[tuple[str, bool]]] = {r: [] for r in layout.regions}
    for name, region in layout.place.items():
        users[region].append((objects[name].category, True))
    for fixture in layout.fixtures.values():
        users[fixture.region].append((fixture.category, True))
    for region in layout.distractors.regions:
        users[region] += [(c, False) for c in layout.distractors.categories]
    problems: list[Problem] = []
    ox, oy = layout.origin_m
    for name, r in layout.regions.items():
        loc: Loc = ("layout", "regions", name)
        if min(r.half_m) < 0.0:
            problems.append(((*loc, "half_m"), "half sizes must not be negative"))
            continue
        if r.yaw_deg[0] > r.yaw_deg[1]:
            problems.append(((*loc, "yaw_deg"), "needs yaw_deg[0] <= yaw_deg[1]"))
        x0, x1 = ox + r.centre_m[0] - r.half_m[0], ox + r.centre_m[0] + r.half_m[0]
        y0, y1 = oy + r.centre_m[1] - r.half_m[1], oy + r.centre_m[1] + r.half_m[1]
        pads = [footprint_extent_m(c, r.yaw_deg) for c, _ in users[name]]
        px, py = max((p[0] for p in pads), default=0.0), max((p[1] for p in pads), default=0.0)
        (tx0, tx1), (ty0, ty1) = catalogue.TABLE_X_M, catalogue.TABLE_Y_M
        if x0 - px < tx0 or x1 + px > tx1 or y0 - py < ty0 or y1 + py > ty1:
            problems.append(
                (
                    (*loc, "centre_m"),
                    f"region `{name}` (world x {x0 - px:.2f}..{x1 + px:.2f}, y {y0 - py:.2f}..{y1 + py:.2f} m"
                    f" with the footprints placed in it) is not on the table (x {tx0:g}..{tx1:g},"
                    f" y {ty0:g}..{ty1:g} m)",
                )
            )
            continue
        if any(task for _, task in users[name]):
            near, far = _distances_m((x0, x1), (y0, y1))
            lo, hi = catalogue.REACH_M
            if near < lo or far > hi:
                problems.append(
                    (
                        (*loc, "centre_m"),
                        f"region `{name}` lies {near:.2f}..{far:.2f} m from the robot base: out of reach"
                        f" (objects must lie {lo:g}..{hi:g} m from it)",
                    )
                )
    return problems


def footprint_extent_m(category: str, yaw_deg: tuple[float, float]) -> tuple[float, float]:
    """The largest half extents (x, y) in the world of ``category``'s footprint at yaws in ``yaw_deg``."""
    info = catalogue.MODELS[category]
    hx, hy = info.half_footprint_m
    if info.round_footprint:
        return max(hx, hy), max(hx, hy)
    lo, hi = yaw_deg
    yaws = [lo + (hi - lo) * k / 36.0 for k in range(37)]
    yaws += [90.0 * k for k in range(math.ceil(lo / 90.0), math.floor(hi / 90.0) + 1)]
    ex = max(abs(hx * math.cos(math.radians(a))) + abs(hy * math.sin(math.radians(a))) for a in yaws)
    ey = max(abs(hx * math.sin(math.radians(a))) + abs(hy * math.cos(math.radians(a))) for a in yaws)
    return ex, ey


def _distances_m(xs: Sequence[float], ys: Sequence[float]) -> tuple[float, float]:
    """The nearest and farthest horizontal distance of a world rectangle from the robot base (origin)."""
    far = max(math.hypot(x, y) for x in xs for y in ys)
    nx = 0.0 if xs[0] <= 0.0 <= xs[1] else min(abs(xs[0]), abs(xs[1]))
    ny = 0.0 if ys[0] <= 0.0 <= ys[1] else min(abs(ys[0]), abs(ys[1]))
    return math.hypot(nx, ny), far
