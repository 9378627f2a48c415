"""The ``layout:`` section of a scene manifest, and seeded sampling of object placements within its regions.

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
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from lilo_dsl.scene import Scene
from lilo_dsl.yamlio import ConfigError, Located, validate

from .models import MODELS, model

TABLE_ORIGIN_M: tuple[float, float] = (0.55, 0.0)
"""Default world (x, y) of the table frame, in which regions are given (LIBERO's regions fit around it)."""

_SPACING_M = 0.012
_TRIES = 200


class Region(BaseModel):
    """A rectangle of the table, centre ± half-size (m, table frame), and a yaw range (degrees)."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    centre_m: tuple[float, float]
    half_m: tuple[float, float] = (0.025, 0.025)
    yaw_deg: tuple[float, float] = (0.0, 0.0)


class Fixture(BaseModel):
    """A fixture that is not itself a manifest object (a cabinet); ``drawer`` names its drawer object."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    category: str
    region: str
    drawer: str | None = None


class Distractors(BaseModel):
    """Random visual distractors: how many (inclusive range), of which categories, in which regions."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    count: tuple[int, int] = (0, 0)
    categories: tuple[str, ...] = ()
    regions: tuple[str, ...] = ()


class Layout(BaseModel):
    """Where everything of a scene goes: regions, the region of each object, fixtures and distractors."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    origin_m: tuple[float, float] = TABLE_ORIGIN_M
    regions: dict[str, Region]
    place: dict[str, str] = Field(default_factory=dict)
    fixtures: dict[str, Fixture] = Field(default_factory=dict)
    distractors: Distractors = Distractors()

    @model_validator(mode="after")
    def _refs(self) -> Layout:
        refs = [(f"place.{k}", v) for k, v in self.place.items()]
        refs += [(f"fixtures.{k}.region", f.region) for k, f in self.fixtures.items()]
        refs += [(f"distractors.regions.{i}", r) for i, r in enumerate(self.distractors.regions)]
        for where, region in refs:
            if region not in self.regions:
                raise ValueError(f"`{where}` names unknown region `{region}`")
        for name, f in self.fixtures.items():
            if f.category not in MODELS:
                raise ValueError(f"fixture `{name}` has unknown category `{f.category}`")
        for cat in self.distractors.categories:
            if cat not in MODELS:
                raise ValueError(f"unknown distractor category `{cat}`")
        lo, hi = self.distractors.count
        if not 0 <= lo <= hi or (hi > 0 and not (self.distractors.categories and self.distractors.regions)):
            raise ValueError("distractors need 0 <= count[0] <= count[1], categories and regions")
        return self


def parse_layout(scene: Scene, file: str, doc: Located | None = None) -> Layout:
    """Validate ``scene``'s ``layout`` section against its objects; errors are :class:`ConfigError`.

    Args:
        scene: The loaded manifest.
        file: The manifest's path (or a stand-in) for error messages.
        doc: The located YAML document, when available, so errors name lines.
    """
    raw = scene.extras.get("layout")
    if not isinstance(raw, dict):
        raise ConfigError(file, [(1, 1, f"scene `{scene.scene}` has no `layout:` mapping for the simulator")])
    marks = {} if doc is None else {k[1:]: v for k, v in doc.marks.items() if k[:1] == ("layout",)}
    located = Located(raw, file, marks)
    layout = validate(Layout, located)
    problems: list[tuple[int, int, str]] = []
    drawers = {f.drawer for f in layout.fixtures.values() if f.drawer}
    for name, obj in scene.objects.items():
        if obj.category == "drawer":
            if name not in drawers:
                problems.append((*located.where(()), f"drawer `{name}` is no fixture's `drawer`"))
        elif name not in layout.place:
            problems.append((*located.where(("place",)), f"object `{name}` has no region in `place`"))
        elif obj.category not in MODELS:
            problems.append((*located.where(("place", name)), f"`{name}`: no model for `{obj.category}`"))
    for name in layout.place:
        if name not in scene.objects:
            problems.append((*located.where(("place", name)), f"`place.{name}`: not an object of the scene"))
    for name in layout.fixtures:
        if name in scene.objects:
            problems.append((*located.where(("fixtures", name)), f"fixture `{name}` is also a scene object"))
    if problems:
        raise ConfigError(file, problems)
    return layout


@dataclass(frozen=True)
class Placement:
    """A sampled pose on the table: world (x, y) in metres and yaw in radians."""

    name: str
    category: str
    x_m: float
    y_m: float
    yaw_rad: float


def _corners(p: Placement, margin_m: float) -> np.ndarray:
    hx, hy = model(p.category).half_footprint_m
    hx, hy = hx + margin_m / 2.0, hy + margin_m / 2.0
    c, s = np.cos(p.yaw_rad), np.sin(p.yaw_rad)
    local = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])
    rot = np.array([[c, -s], [s, c]])
    return np.asarray(local @ rot.T + np.array([p.x_m, p.y_m]))


def _rect_circle(rect: Placement, circle: Placement, margin_m: float) -> bool:
    hx, hy = model(rect.category).half_footprint_m
    radius = max(model(circle.category).half_footprint_m) + margin_m
    c, s = np.cos(rect.yaw_rad), np.sin(rect.yaw_rad)
    dx, dy = circle.x_m - rect.x_m, circle.y_m - rect.y_m
    local = np.array([c * dx + s * dy, -s * dx + c * dy])
    nearest = np.clip(local, [-hx, -hy], [hx, hy])
    return bool(np.linalg.norm(local - nearest) < radius)


def overlaps(a: Placement, b: Placement, margin_m: float = _SPACING_M) -> bool:
    """Whether the footprints of two placements, ``margin_m`` apart at least, intersect.

    Round models (cans, bowls, plates, mugs, the moka pot) are circles, the others oriented rectangles.
    """
    round_a, round_b = model(a.category).round_footprint, model(b.category).round_footprint
    if round_a and round_b:
        reach = max(model(a.category).half_footprint_m) + max(model(b.category).half_footprint_m) + margin_m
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


def sample_placements(scene: Scene, layout: Layout, seed: int) -> list[Placement]:
    """Seeded placements for fixtures, then scene objects, then distractors, none overlapping.

    The same (scene, layout, seed) always gives the same list. A task object or fixture that finds no free
    spot in ``_TRIES`` draws is a broken layout (``ValueError``); a distractor that finds none is left out.
    """
    rng = np.random.default_rng(seed)
    placed: list[Placement] = []
    wanted = [(n, f.region, f.category) for n, f in layout.fixtures.items()]
    wanted += [(n, layout.place[n], scene.objects[n].category) for n in layout.place]
    for name, region, category in wanted:
        for _ in range(_TRIES):
            p = _sample(rng, layout, region, name, category)
            if not any(overlaps(p, q) for q in placed):
                placed.append(p)
                break
        else:
            others = ", ".join(
                q.name for q in placed if overlaps(_sample(rng, layout, region, name, category), q)
            )
            raise ValueError(
                f"scene `{scene.scene}`: no free spot for `{name}` in region `{region}` ({others})"
            )
    d = layout.distractors
    count = int(rng.integers(d.count[0], d.count[1] + 1)) if d.count[1] > 0 else 0
    for i in range(count):
        category = str(rng.choice(list(d.categories)))
        for _ in range(_TRIES // 4):
            p = _sample(rng, layout, str(rng.choice(list(d.regions))), f"distractor_{i + 1}", category)
            if not any(overlaps(p, q) for q in placed):
                placed.append(p)
                break
    return placed
