"""The Interaction Module's executor: runs a step's skill with a skill policy from the approach pose."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from lilo_dsl.plan import PlanStep
from runtime.interpreter.protocols import FailureKind, Outcome, World, WorldError

from .releases import ReleaseSpots
from .timings import Timings

if TYPE_CHECKING:
    from runtime.interaction.policy import SkillPolicy
    from runtime.sim.world import SimWorld

SKILL_STEP_BUDGET = 400
"""Control steps (20 Hz) a skill may take before it counts as failed: 20 s of robot time."""
SETTLE_AFTER_RELEASE_S = 1.5
"""After a skill that lets an object go, the robot holds still up to this long (simulated) for it to come
to rest before the step is verified (a bowl rocks on a drawer floor for about a second)."""
RELEASE_OFFSET_EXTRA = "release_offset_m"
"""The policy extra naming the release spot (the scripted policy's ``EXTRA_RELEASE_OFFSET``)."""
RELEASE_PUSH_EXTRA = "release_push_m"
"""The policy extra naming where the closed fingers push an object over after letting it go in a drawer it
stands too tall for (:meth:`~runtime.embodied.releases.ReleaseSpots.push`; the scripted policy's
``EXTRA_RELEASE_PUSH``)."""


@dataclass
class PolicyExecutor:
    """Runs a step's skill with a skill policy from the approach pose (the Interaction Module)."""

    sim: SimWorld
    policy: SkillPolicy
    timings: Timings
    masking: bool = True
    render: bool = False
    max_steps: int = SKILL_STEP_BUDGET
    spots: ReleaseSpots | None = None
    cameras: tuple[str, ...] = ()
    """Cameras besides the wrist one rendered into every observation (``agentview``), for policies
    that ask for them (a stock checkpoint's third-person image)."""

    def run(self, world: World, step: PlanStep) -> Outcome:
        """Drive the policy until it says done or the step budget runs out; verification follows.

        Raises:
            WorldError: the policy broke: a policy server did not answer in time, answered an error or
                something malformed, or could not be reached (a world fault: recovery cannot help).
        """
        from runtime.interaction.remote.errors import PolicyError as RemotePolicyError
        from runtime.interaction.runner import PolicyError, StopReason, run_skill
        from runtime.interaction.trials import skill_extras

        if step.reference is None:
            return Outcome.fail(FailureKind.SKILL_FAILED, "the skill names no reference object", "interact")
        held = self.sim.holding()
        extras: dict[str, Any] = {"offset_m": step.approach_offset_m, **skill_extras(self.sim, step, held)}
        spots = self.spots or ReleaseSpots(self.sim)
        spot = spots.take(step)
        if spot is not None:
            extras[RELEASE_OFFSET_EXTRA] = tuple(float(v) for v in spot)
        push = spots.push(step, spot)
        if push is not None:
            extras[RELEASE_PUSH_EXTRA] = tuple(float(v) for v in push)
        budget = self.max_steps
        if step.timeout_s is not None:
            budget = min(budget, max(1, int(step.timeout_s * 20)))
        try:
            result = run_skill(
                self.sim,
                self.policy,
                skill=step.skill,
                reference=step.reference,
                category=self.sim.category(step.reference),
                target_objects=[held] if held else [],
                instruction=step.instruction,
                max_steps=budget,
                masking=self.masking,
                render=self.render,
                extras=extras,
                cameras=self.cameras,
            )
        except (PolicyError, RemotePolicyError) as e:
            # No action of a failed exchange was executed; the run ends as a world fault (exit 4).
            raise WorldError(f"policy server: {e}") from e
        settle_s = 0.0
        if result.stopped is StopReason.DONE and held is not None and step.hand_after is None:
            t0 = time.perf_counter()
            self.sim.settle(SETTLE_AFTER_RELEASE_S)
            settle_s = time.perf_counter() - t0
        self.timings.skill_s += result.wall_s + settle_s
        self.timings.policy_s += result.policy_s
        self.timings.skills += 1
        if result.stopped is StopReason.BUDGET:
            kind = FailureKind.TIMED_OUT if step.timeout_s is not None else FailureKind.SKILL_FAILED
            return Outcome.fail(kind, f"the policy did not finish within {budget} control steps", "interact")
        return Outcome.success("interact", f"{result.steps} control steps")
