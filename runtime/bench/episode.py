"""One bench episode in a worker process: check the task, build (or reuse) its world, run, summarise."""

from __future__ import annotations

import time
from functools import cache
from pathlib import Path
from typing import Any

from lilo_dsl.check import CheckResult, check_file
from lilo_dsl.plan import Plan

from .runner import EpisodeSpec


def without_recovery(plan: Plan) -> Plan:
    """The ``no-recovery`` ablation: every step is exhausted by its first failure."""
    return plan.model_copy(update={"steps": tuple(s.model_copy(update={"retries": 0}) for s in plan.steps)})


@cache
def _checked(file: str) -> CheckResult:
    result = check_file(Path(file))
    if result.plan is None or result.library is None:
        problems = "; ".join(f"{d.code} {d.message}" for d in result.diagnostics if d.is_error)
        raise ValueError(f"{file} does not check: {problems}")
    return result


def run_episode(spec: EpisodeSpec) -> dict[str, Any]:
    """Run one episode and return its record (metrics, reason, time split; ``error`` when it broke)."""
    from runtime.ablations import repairs
    from runtime.embodied.policies import close_policy
    from runtime.interpreter import Interpreter

    checked = _checked(spec.file)
    assert checked.plan is not None and checked.library is not None
    plan = checked.plan
    if spec.ablation == "no-recovery":
        plan = without_recovery(plan)
    t0 = time.perf_counter()
    timings: dict[str, float] = {}
    if spec.world == "symbolic":
        from runtime.symbolic import symbolic_backend

        backend = symbolic_backend(plan, checked.scene, checked.library)
        trace = Interpreter(plan, backend, world_name=spec.world, repair=repairs(spec.ablation)).run(
            seed=spec.seed
        )
    else:
        backend, timing, sim = _sim_backend(checked, spec, plan)
        try:
            trace = Interpreter(plan, backend, world_name=spec.world, repair=repairs(spec.ablation)).run(
                seed=spec.seed
            )
        finally:
            sim.close()
            close_policy(backend)
        timings = timing.as_dict()
    contract = trace.contract()
    broken: dict[str, Any] = {}
    if contract["reason"] == "world":
        # The world or the policy server broke: no sample of the policy's success; a rerun retries it.
        broken["error"] = trace.message
    return {
        "result": contract["result"],
        "reason": contract["reason"],
        "sr": contract["sr"],
        "ap": contract["ap"],
        "goal": contract["goal"],
        "task_success": contract["task_success"],
        "goal_conjuncts": contract["goal_conjuncts"],
        "steps": contract["steps"],
        "completed": contract["completed"],
        "executions": len(contract["events"]),
        "decisions": [e["decision"] for e in contract["events"]],
        # Executions of the goal repair after the path (docs/interpreter.md, *Goal repair*).
        "repair_executions": sum(e.repair for e in trace.events),
        # Per execution: the skill's instruction, its outcome and the phase that failed (None on
        # success), so the results can say how often each skill succeeded inside the tasks.
        "attempts": [[plan.steps[e.step - 1].instruction, e.outcome, e.phase] for e in trace.events],
        # Per failed execution: step, the kind of failure, its cause and message (docs/interpreter.md).
        "failures": [
            [e.step, e.failure_kind, e.failure, e.message] for e in trace.events if e.outcome != "success"
        ],
        "episode_s": round(time.perf_counter() - t0, 3),
        "timings": timings,
        **broken,
    }


def _sim_backend(checked: CheckResult, spec: EpisodeSpec, plan: Plan) -> tuple[Any, Any, Any]:
    """A fresh world, reacher and policy for the episode running ``plan``, all seeded with its seed.

    Nothing carries over from the episode before, so an episode runs exactly as ``lilo run --seed``
    runs it in a fresh process. A reused pybullet world would not: its contact manifolds are kept in
    an order that depends on everything simulated since it was built, and contacts solved in another
    order end apart. Building one costs about 0.1 s once the first is built.
    """
    from runtime.embodied import sim_backend

    assert checked.scene is not None
    return sim_backend(checked.scene, seed=spec.seed, policy=spec.policy, ablation=spec.ablation, plan=plan)
