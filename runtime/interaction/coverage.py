"""The library's coverage: every combination the checker accepts, as atomic trials in generated scenes.

A *cell* is one skill of a library with one reference category and, for a two-object skill, one
target category and relation (``place`` × ``milk`` × ``basket`` × ``in``). Cells are enumerated from
the library (each parameter's kinds, the ``relation`` choices) and the categories that have an object
model (their kinds as the shipped scenes give them); a cell counts only when its call checks clean
against a scene generated for it. Each cell runs from three kinds of start: ``canonical`` (the
approach pose), ``perturbed`` (``T_approach · exp(ξ^)``, 2 cm / 5°) and ``after_failure`` (what a
failed attempt leaves: the object knocked against a basket's outer wall, lying on its side where its
category can be picked lying; a drawer left half open; a knob left part-turned). Used by
``benchmarks/bench_coverage.py``.
"""

from __future__ import annotations

import random
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Literal

import numpy as np
import yaml

from lilo_dsl.check import check_text
from lilo_dsl.scene import load_scene
from lilo_dsl.skills import SkillLibrary, load_library
from lilo_dsl.worlds import shipped_library, shipped_scene

from .grasps import LYING_PICKS
from .trials import SkillCase

if TYPE_CHECKING:
    from runtime.sim import SimWorld

Start = Literal["canonical", "perturbed", "after_failure"]
STARTS: tuple[Start, ...] = ("canonical", "perturbed", "after_failure")

HELD_REGION_M = (0.05, -0.12)
"""Table-frame (x, y) of the object a cell picks (± 2 cm, yaw ± 20°)."""
TARGET_REGION_M = (-0.05, 0.20)
"""Table-frame (x, y) of a free-standing target (a basket, plate or bowl)."""
WALL_REGION_M = (-0.10, -0.34)
"""Table-frame (x, y) of the basket a cell without one gets: the wall an object is knocked against."""
STOVE_REGION_M = (-0.10, 0.22)
CABINET_REGION_M = (0.08, 0.45)
DRAWER = "bottom_drawer"
DRAWER_HALF_OPEN_M = 0.10
KNOB_PART_TURNED_RAD = {"turn_on": 0.3, "turn_off": 0.8}
"""Where a failed twist leaves the knob (short of the 0.5 rad threshold, or just past it)."""
WALL_GAP_M = 0.003
RELATION_KINDS = {"in": "container", "on": "surface"}
"""The kind a target needs for a relation (``right_of``/``left_of`` need none): the rule the checker
applies (issue 15, item 4); cells breaking it are not enumerated even where the checker lets them by."""


@dataclass(frozen=True)
class Cell:
    """One combination: a skill, its reference category, and for two-object skills a target and relation."""

    skill: str
    category: str
    target: str | None = None
    relation: str | None = None

    @property
    def label(self) -> str:
        """``place milk → basket (in)``."""
        if self.target is None:
            return f"{self.skill} {self.category}"
        rel = f" ({self.relation})" if self.relation else ""
        return f"{self.skill} {self.category} → {self.target}{rel}"


def category_kinds(scenes_dir: Path | None = None) -> dict[str, frozenset[str]]:
    """Each category's kinds, the union over the shipped scene manifests (categories with a model only)."""
    from runtime.sim.models import MODELS

    directory = scenes_dir or shipped_scene("kitchen_org").parent
    kinds: dict[str, set[str]] = {}
    for path in sorted(directory.glob("*.yaml")):
        for obj in load_scene(path).objects.values():
            kinds.setdefault(obj.category, set()).update(obj.kinds)
    return {c: frozenset(k) for c, k in sorted(kinds.items()) if c in MODELS or c == "drawer"}


def enumerate_cells(
    library: SkillLibrary | None = None, kinds: dict[str, frozenset[str]] | None = None
) -> list[Cell]:
    """Every cell of a library over the categories' kinds (before the checker's verdict on each)."""
    lib = library or load_library(shipped_library("libero"))
    kinds = kinds or category_kinds()
    cells: list[Cell] = []
    for name, skill in lib.skills.items():
        fits = [[c for c, k in kinds.items() if k & set(p.kinds)] for p in skill.params]
        relation = skill.keywords.get("relation")
        relations: Iterable[str | None] = relation.choices if relation is not None else (None,)
        if len(fits) == 1:
            cells += [Cell(name, c) for c in fits[0]]
        elif len(fits) == 2:
            for held in fits[0]:
                for target in fits[1]:
                    for rel in relations:
                        need = RELATION_KINDS.get(rel) if rel is not None else None
                        if need is None or need in kinds[target]:
                            cells.append(Cell(name, held, target, rel))
    return cells


@dataclass(frozen=True)
class CellScene:
    """A generated scene for one cell: its manifest text, the call, and the names in it."""

    manifest: str
    program: str
    obj: str
    target: str | None


def _name(category: str, taken: set[str]) -> str:
    if category == "drawer":
        return DRAWER
    k = 1
    while f"{category}_{k}" in taken:
        k += 1
    name = f"{category}_{k}"
    taken.add(name)
    return name


def cell_scene(cell: Cell, kinds: dict[str, frozenset[str]]) -> CellScene:
    """The scene of one cell: its object, its target, a basket as the wall where there is none, fixtures."""
    objects: dict[str, dict[str, object]] = {}
    regions: dict[str, dict[str, object]] = {}
    place: dict[str, str] = {}
    fixtures: dict[str, dict[str, str]] = {}
    initial: list[str] = []
    taken: set[str] = set()

    def add(category: str, centre: tuple[float, float], yaw: tuple[float, float], half: float) -> str:
        name = _name(category, taken)
        objects[name] = {"category": category, "kinds": sorted(kinds[category])}
        if category == "drawer":
            regions["cabinet_init"] = {"centre_m": list(CABINET_REGION_M), "half_m": [0.005, 0.005]}
            regions["cabinet_init"]["yaw_deg"] = [180, 180]
            fixtures["cabinet_1"] = {"category": "cabinet", "region": "cabinet_init", "drawer": name}
            return name
        regions[f"{name}_init"] = {"centre_m": list(centre), "half_m": [half, half], "yaw_deg": list(yaw)}
        place[name] = f"{name}_init"
        return name

    obj = add(cell.category, HELD_REGION_M, (-20, 20), 0.02)
    if cell.category == "stove":
        regions[f"{obj}_init"].update(centre_m=list(STOVE_REGION_M), yaw_deg=[180, 180], half_m=[0.01, 0.01])
    target = None
    if cell.target is not None:
        where = STOVE_REGION_M if cell.target == "stove" else TARGET_REGION_M
        yaw = (180, 180) if cell.target == "stove" else (0, 0)
        target = add(cell.target, where, yaw, 0.01)
    if "graspable" in kinds[cell.category] and cell.target != "basket":
        add("basket", WALL_REGION_M, (0, 0), 0.005)
    drawer = DRAWER in objects
    if drawer and (cell.skill == "close" or (cell.target == "drawer" and cell.relation == "in")):
        initial.append(f"open({DRAWER})")
    if cell.skill == "turn_off":
        initial.append(f"turned_on({obj})")
    manifest = {
        "scene": f"coverage_{cell.skill}_{cell.category}_{cell.target or 'none'}",
        "description": f"Generated for the coverage cell `{cell.label}`.",
        "objects": objects,
        "initial": initial,
        "layout": {"regions": regions, "place": place, "fixtures": fixtures},
    }
    if cell.target is None:
        program = f"{cell.skill}({obj})"
    else:
        keyword = f", relation={cell.relation}" if cell.relation is not None else ""
        program = f"pick({obj}) -> {cell.skill}({obj}, {target}{keyword})"
    return CellScene(yaml.safe_dump(manifest, sort_keys=False), program, obj, target)


def resolve(cell: Cell, kinds: dict[str, frozenset[str]], directory: Path) -> tuple[Path, SkillCase] | str:
    """Write the cell's scene under ``directory`` and check its call; the scene and the case, or why the
    checker refuses it."""
    generated = cell_scene(cell, kinds)
    path = directory / f"{cell.skill}-{cell.category}-{cell.target or 'none'}-{cell.relation or 'none'}.yaml"
    path.write_text(generated.manifest)
    library = shipped_library("libero")
    result = check_text(generated.program, "<coverage>", scene_path=path, skills_path=library)
    if result.plan is None:
        return "; ".join(d.message for d in result.diagnostics)
    steps = result.plan.steps
    return path, SkillCase(cell.label, cell.label, path.stem, tuple(steps[:-1]), steps[-1])


def sample_cells(cells: list[Cell], count: int, seed: int) -> list[Cell]:
    """``count`` cells drawn with ``seed`` such that every skill meets each of its reference categories,
    target categories and relations at least once (more cells than ``count`` when that needs more);
    all when ``count`` covers them. The order is the enumeration's."""
    if count >= len(cells):
        return list(cells)
    rng = random.Random(seed)
    order = list(cells)
    rng.shuffle(order)

    def pairs(c: Cell) -> set[tuple[str, ...]]:
        return {
            ("ref", c.skill, c.category),
            ("to", c.skill, str(c.target)),
            ("rel", c.skill, str(c.relation)),
        }

    need = set().union(*(pairs(c) for c in cells))
    chosen: list[Cell] = []
    for cell in order:
        covers = pairs(cell) & need
        if covers:
            chosen.append(cell)
            need -= covers
    for cell in order:
        if len(chosen) >= count:
            break
        if cell not in chosen:
            chosen.append(cell)
    picked = set(chosen)
    return [c for c in cells if c in picked]


def after_failure(cell: Cell, obj: str, target: str | None) -> Callable[[SimWorld], None]:
    """The state a failed attempt leaves, applied after the layout: see the module docstring."""

    def prepare(world: SimWorld) -> None:
        if cell.skill in ("open", "close"):
            world.set_joint_state(DRAWER, DRAWER_HALF_OPEN_M)
        elif cell.skill in KNOB_PART_TURNED_RAD:
            world.set_joint_state(obj, KNOB_PART_TURNED_RAD[cell.skill])
        elif world.entity(obj).graspable:
            against_wall(world, obj, _basket(world), lying=cell.category in LYING_PICKS)
        world.settle(1.0)

    return prepare


def _basket(world: SimWorld) -> str:
    return next(n for n in world.object_names() if world.category(n) == "basket")


def against_wall(world: SimWorld, obj: str, container: str, *, lying: bool) -> None:
    """Put ``obj`` against the outer wall of ``container`` on its side facing the table's middle (world
    y = 0), standing, or lying on its side with its axis along the wall."""
    from runtime.geometry import yaw_matrix

    T_c = world.object_pose(container)
    lo_c, hi_c = world.object_aabb(container)
    T = yaw_matrix(float(T_c[0, 3]), float(T_c[1, 3]), 0.0, float(np.pi / 2.0))
    if lying:
        # A quarter turn about its x axis (along world -y at this yaw): its z axis lies along world x.
        T = T @ np.array([[1.0, 0, 0, 0], [0, 0, -1.0, 0], [0, 1.0, 0, 0], [0, 0, 0, 1.0]])
    world.set_object_pose(obj, T)
    lo, hi = world.object_aabb(obj)
    if T_c[1, 3] < 0.0:
        T[1, 3] += hi_c[1] + WALL_GAP_M - lo[1]
    else:
        T[1, 3] += lo_c[1] - WALL_GAP_M - hi[1]
    T[2, 3] += 0.002 - lo[2]
    world.set_object_pose(obj, T)
