"""The ``sim`` backend's assembly: a scene's pybullet world, reacher and policy executor, built together."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from lilo_dsl.plan import Plan
from lilo_dsl.scene import Scene
from runtime.ablations import refusal
from runtime.errors import WorldUnavailable
from runtime.interpreter.protocols import Backend

from .adapter import SimWorldAdapter
from .executor import PolicyExecutor
from .policies import make_policy
from .reachers import PlannedReacher, StayReacher
from .releases import ReleaseSpots
from .timings import Timings

if TYPE_CHECKING:
    from runtime.sim.world import SimWorld


def sim_backend(
    scene: Scene | Path,
    *,
    seed: int = 0,
    policy: str = "embedded",
    gui: bool = False,
    ablation: str | None = None,
    plan: Plan | None = None,
) -> tuple[Backend, Timings, SimWorld]:
    """Build the embodied backend for a scene manifest: world, reacher, policy executor. ``plan``: the
    program it runs, which the release spots read ahead in (whether a drawer is closed later).

    Raises:
        WorldUnavailable: the policy name is unknown, or ``ablation`` cannot change the policy
            (:func:`runtime.ablations.refusal`: ``no-masking`` for a policy that reads no pixels).
    """
    from runtime.reaching.reacher import Reacher
    from runtime.sim.world import SimWorld

    refused = refusal(policy, ablation)
    if refused is not None:
        raise WorldUnavailable(refused)
    skill_policy, needs_pixels = make_policy(policy, seed)  # a bad name fails before pybullet loads
    sim = (
        SimWorld.from_manifest(scene, seed=seed, gui=gui)
        if isinstance(scene, Path)
        else SimWorld(scene, seed=seed, gui=gui)
    )
    timings = Timings()
    spots = ReleaseSpots(sim, plan)
    reacher = (
        StayReacher()
        if ablation == "no-reaching"
        else PlannedReacher(sim, Reacher.from_world(sim, seed=seed), timings, spots)
    )
    executor = PolicyExecutor(
        sim,
        skill_policy,
        timings,
        masking=ablation != "no-masking",
        render=needs_pixels,
        spots=spots,
        cameras=tuple(getattr(skill_policy, "cameras", ())),
    )
    return Backend(SimWorldAdapter(sim), reacher, executor), timings, sim
