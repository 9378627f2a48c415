"""The simulator's object catalogue and workspace as data, for checking scene layouts without the simulator.

The embedded world (``runtime/sim/models.py``) builds every category from primitives; the language side
may not import it, but a scene's ``layout:`` can only be judged knowing each category's footprint and
what its model can be (a plate is a surface, never a container). This module holds exactly that, and
``tests/runtime/sim/test_sim_catalogue.py`` checks it against the models, so the two cannot drift apart.
"""

from __future__ import annotations

from dataclasses import dataclass

from .kinds import Kind


@dataclass(frozen=True)
class ModelInfo:
    """What a layout needs to know of one category's model.

    Attributes:
        category: the category name scene manifests use (``black_bowl``).
        half_footprint_m: half extents (x, y) of the footprint in the object frame, metres.
        round_footprint: whether layouts treat the footprint as a circle of radius ``max(half_footprint_m)``.
        kinds: the kinds an object of this category may declare (its model and skills support them).
        fixed: whether the model is a fixture fixed to the table (a stove, a cabinet).
        joint_name: the object a fixture's joint is, when it has one (a cabinet's ``drawer``).
    """

    category: str
    half_footprint_m: tuple[float, float]
    round_footprint: bool
    kinds: frozenset[Kind]
    fixed: bool = False
    joint_name: str | None = None

    @property
    def radius_m(self) -> float:
        """The radius of the circle around the footprint (an upper bound of its reach from the origin)."""
        hx, hy = self.half_footprint_m
        return float((hx * hx + hy * hy) ** 0.5)


def _info(
    category: str,
    half: tuple[float, float],
    kinds: tuple[Kind, ...],
    *,
    round_: bool = False,
    fixed: bool = False,
    joint_name: str | None = None,
) -> ModelInfo:
    return ModelInfo(category, half, round_, frozenset(kinds), fixed, joint_name)


_GRASP: tuple[Kind, ...] = ("graspable",)

MODELS: dict[str, ModelInfo] = {
    m.category: m
    for m in (
        _info("alphabet_soup", (0.033, 0.033), _GRASP, round_=True),
        _info("tomato_sauce", (0.036, 0.036), _GRASP, round_=True),
        _info("cream_cheese", (0.045, 0.028), _GRASP),
        _info("butter", (0.055, 0.026), _GRASP),
        _info("chocolate_pudding", (0.040, 0.030), _GRASP),
        _info("ketchup", (0.032, 0.020), _GRASP),
        _info("milk", (0.032, 0.032), _GRASP),
        _info("orange_juice", (0.032, 0.032), _GRASP),
        _info("black_bowl", (0.071, 0.071), ("graspable", "surface"), round_=True),
        _info("plate", (0.092, 0.092), ("surface",), round_=True),
        _info("basket", (0.148, 0.108), ("container",)),
        _info("moka_pot", (0.036, 0.036), _GRASP, round_=True),
        _info("stove", (0.180, 0.120), ("switch", "surface"), fixed=True),
        _info("cabinet", (0.130, 0.160), (), fixed=True, joint_name="drawer"),
        _info("white_mug", (0.052, 0.040), _GRASP, round_=True),
        _info("yellow_white_mug", (0.052, 0.040), _GRASP, round_=True),
        _info("red_mug", (0.052, 0.040), _GRASP, round_=True),
    )
}
"""Every category the simulator has a model of. A cabinet is a layout fixture only; its drawer is the
object :data:`JOINT_CATEGORIES` names."""

JOINT_CATEGORIES: dict[str, frozenset[Kind]] = {"drawer": frozenset(("container", "articulated"))}
"""Categories that are a fixture's joint rather than a model of their own, and the kinds they may declare
(a ``drawer`` object is the drawer of a ``cabinet`` fixture whose ``drawer`` names it)."""

TABLE_X_M: tuple[float, float] = (0.15, 1.05)
"""World x range of the table top, metres (the robot base is the world origin)."""
TABLE_Y_M: tuple[float, float] = (-0.65, 0.65)
"""World y range of the table top, metres."""
REACH_M: tuple[float, float] = (0.25, 0.80)
"""Horizontal distance from the robot base within which every point of a task object's region must lie:
closer than 0.25 m the hand cannot face down over it, and 0.80 m keeps the approach poses (up to 0.30 m
above an object) inside the Panda's 0.855 m reach from its shoulder. The shipped scenes span 0.29-0.79 m."""
MAX_DISTRACTORS = 8
"""The most random distractors a layout may ask for (each category builds this many spare bodies)."""
MAX_OBJECTS = 32
"""The most objects and fixtures a simulator scene may have."""


def kinds_of(category: str) -> frozenset[Kind] | None:
    """The kinds an object of ``category`` may declare, or None when the simulator has no such category."""
    if category in JOINT_CATEGORIES:
        return JOINT_CATEGORIES[category]
    info = MODELS.get(category)
    return None if info is None else info.kinds
