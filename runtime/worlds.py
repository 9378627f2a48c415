"""The worlds ``lilo run --world`` can run in: a registry of names to backend factories, each loaded
only when chosen, so a symbolic run never imports the simulator."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from lilo_dsl.plan import Plan
from lilo_dsl.scene import Scene
from lilo_dsl.skills import SkillLibrary
from runtime.errors import WorldUnavailable
from runtime.interpreter.protocols import Backend

__all__ = ["WORLDS", "WorldFactory", "WorldRequest", "WorldUnavailable", "build_backend"]


@dataclass(frozen=True)
class WorldRequest:
    """What a world factory is given to build a backend for one program.

    Attributes:
        plan: the checked plan.
        scene: its scene manifest, if any.
        library: its skill library.
        seed: the run's seed.
        clock: the run's clock (seconds).
        policy: the skill policy (``embedded``, ``embedded:LEVEL`` or a server address).
        gui: open a simulator window where a display exists.
        ablation: ``no-reaching`` or ``no-masking`` (``no-recovery`` is a change of the plan, and
            ``no-repair`` one of the interpreter).
        attach: called with the built world object of worlds that have one (a recorder hooks in).
    """

    plan: Plan
    scene: Scene | None
    library: SkillLibrary
    seed: int
    clock: Callable[[], float]
    policy: str = "embedded"
    gui: bool = False
    ablation: str | None = None
    attach: Callable[[Any], None] | None = field(default=None, compare=False)


WorldFactory = Callable[[WorldRequest], Backend]


def _symbolic(request: WorldRequest) -> Backend:
    from runtime.symbolic import symbolic_backend

    return symbolic_backend(request.plan, request.scene, request.library)


def _sim(request: WorldRequest) -> Backend:
    if request.scene is None:
        raise WorldUnavailable(
            "the simulated world needs a scene: add a `scene NAME` header or pass --scene PATH"
        )
    from runtime.embodied import sim_backend

    backend, _timings, sim = sim_backend(
        request.scene,
        seed=request.seed,
        policy=request.policy,
        gui=request.gui,
        ablation=request.ablation,
        plan=request.plan,
    )
    if request.attach is not None:
        request.attach(sim)
    return backend


WORLDS: dict[str, WorldFactory] = {"sim": _sim, "symbolic": _symbolic}
"""World name → factory. A factory imports its implementation when called, never at import time."""


def build_backend(name: str, request: WorldRequest) -> Backend:
    """The backend of world ``name``.

    Raises:
        WorldUnavailable: ``name`` is unknown or its world cannot be built here.
    """
    factory = WORLDS.get(name)
    if factory is None:
        raise WorldUnavailable(f"unknown world `{name}` (worlds: {', '.join(sorted(WORLDS))})")
    return factory(request)
