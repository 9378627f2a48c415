"""The interpreter over its protocols: each phase's failures reach the recovery rules with their kind,
a broken world ends the run with reason ``world``, and listeners see every event as it happens.

The doubles here are scripted: they produce failures the symbolic world never does by itself.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import pytest

from lilo_dsl.check import CheckResult, check_text
from lilo_dsl.plan import PlanStep
from runtime.interpreter import (
    Backend,
    Event,
    FailureKind,
    Interpreter,
    Outcome,
    World,
    WorldError,
)
from runtime.interpreter.protocols import FloatArray
from runtime.symbolic import SymbolicExecutor, SymbolicReacher, SymbolicWorld, symbolic_backend

SCENE = Path(__file__).parent / "scenes" / "kitchen.yaml"
SOUP = "pick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1)"


def checked(text: str) -> CheckResult:
    result = check_text(text, scene_path=SCENE)
    assert result.plan is not None and result.library is not None
    return result


class ScriptedReacher:
    """Fails the listed (step, call number) reaches with the given kind; records the poses it got."""

    def __init__(self, failures: dict[tuple[int, int], FailureKind]) -> None:
        self.failures = failures
        self.calls: dict[int, int] = {}
        self.poses: list[FloatArray] = []

    def reach(self, world: World, T_world_obj: FloatArray, step: PlanStep) -> Outcome:
        self.calls[step.index] = self.calls.get(step.index, 0) + 1
        self.poses.append(T_world_obj)
        kind = self.failures.get((step.index, self.calls[step.index]))
        return Outcome.fail(kind, "scripted", None) if kind else Outcome.success()


class InertExecutor:
    """A skill that reports success but changes nothing: only the verify phase can catch it."""

    def run(self, world: World, step: PlanStep) -> Outcome:
        return Outcome.success()


class BreakingWorld(SymbolicWorld):
    """A symbolic world whose perception breaks (a crashed simulator) when it sees ``broken``."""

    def __init__(self, objects: Sequence[str], broken: str, at_reset: bool = False) -> None:
        self.broken, self.at_reset = broken, False
        super().__init__(objects)
        self.at_reset = at_reset

    def reset(self, seed: int) -> None:
        if self.at_reset:
            raise WorldError("the simulator did not start")
        super().reset(seed)

    def perceive(self, name: str) -> FloatArray | Outcome:
        if name == self.broken:
            raise WorldError("the simulator crashed")
        return super().perceive(name)


def test_reach_failures_are_retried_with_their_kind_and_phase() -> None:
    result = checked(SOUP)
    assert result.plan is not None and result.library is not None
    reacher = ScriptedReacher({(1, 1): FailureKind.UNREACHABLE, (2, 1): FailureKind.NO_PATH})
    world = SymbolicWorld(result.scene.objects if result.scene else ())
    trace = Interpreter(result.plan, Backend(world, reacher, SymbolicExecutor(result.library))).run()
    assert trace.decisions() == [
        (1, "retry", 1),
        (1, "next", 2),
        (2, "backtrack", 1),
        (1, "next", 2),
        (2, "done", None),
    ]
    assert [(e.phase, e.failure) for e in trace.events[:3]] == [
        ("reach", "unreachable"),
        (None, None),
        ("reach", "no_path"),
    ]
    assert all(T.shape == (4, 4) for T in reacher.poses) and len(reacher.poses) == 5


def test_an_object_the_world_cannot_see_fails_in_the_perceive_phase() -> None:
    result = checked(SOUP)
    assert result.plan is not None and result.library is not None
    world = SymbolicWorld(["alphabet_soup_1"])
    trace = Interpreter(
        result.plan, Backend(world, SymbolicReacher(), SymbolicExecutor(result.library))
    ).run()
    assert trace.decisions()[-1] == (2, "abort", None)
    assert {(e.phase, e.failure) for e in trace.events if e.step == 2} == {("perceive", "not_perceived")}
    assert trace.reason == "exhausted" and trace.completed == 1


def test_a_skill_without_effect_fails_its_success_check() -> None:
    result = checked("pick(alphabet_soup_1) [retries=0]")
    assert result.plan is not None and result.library is not None
    world = SymbolicWorld(["alphabet_soup_1"])
    trace = Interpreter(result.plan, Backend(world, SymbolicReacher(), InertExecutor())).run()
    (event,) = trace.events
    assert (event.phase, event.failure, event.decision) == ("verify", "check_failed", "abort")
    assert event.message == "`lifted(alphabet_soup_1)`: rose 0.0 cm, needs 3 cm"


def test_a_broken_world_ends_the_run_with_reason_world() -> None:
    result = checked(SOUP)
    assert result.plan is not None and result.library is not None
    world = BreakingWorld(["alphabet_soup_1", "basket_1"], broken="basket_1")
    trace = Interpreter(
        result.plan, Backend(world, SymbolicReacher(), SymbolicExecutor(result.library))
    ).run()
    assert trace.decisions() == [(1, "next", 2), (2, "abort", None)]
    last = trace.events[-1]
    assert (last.outcome, last.phase, last.failure, last.message) == (
        "failure",
        "perceive",
        "world",
        "the simulator crashed",
    )
    assert (trace.result, trace.reason, trace.completed) == ("failure", "world", 1)
    assert "the simulator crashed" in trace.message


def test_a_world_that_breaks_at_reset_runs_no_step() -> None:
    result = checked(SOUP)
    assert result.plan is not None and result.library is not None
    world = BreakingWorld(["alphabet_soup_1", "basket_1"], broken="", at_reset=True)
    trace = Interpreter(
        result.plan, Backend(world, SymbolicReacher(), SymbolicExecutor(result.library))
    ).run()
    assert (trace.events, trace.reason, trace.completed) == ((), "world", 0)


def test_listeners_see_each_event_before_the_next_execution() -> None:
    result = checked(SOUP)
    assert result.plan is not None and result.library is not None
    seen: list[tuple[int, bool]] = []
    backend = symbolic_backend(result.plan, result.scene, result.library)
    world = backend.world
    assert isinstance(world, SymbolicWorld)

    def listener(event: Event) -> None:
        seen.append((event.step, world.hand is not None))

    trace = Interpreter(result.plan, backend, listeners=[listener]).run()
    assert seen == [(1, True), (2, False)] and len(trace.events) == 2


def test_an_empty_program_succeeds_without_events() -> None:
    result = check_text("task empty", scene_path=SCENE)
    assert result.plan is not None and result.library is not None
    trace = Interpreter(result.plan, symbolic_backend(result.plan, result.scene, result.library)).run()
    assert (trace.result, trace.events, trace.steps, trace.ap) == ("success", (), 0, 1.0)


@pytest.mark.parametrize("seed", [0, 7])
def test_the_world_is_reset_with_the_seed(seed: int) -> None:
    result = checked(SOUP)
    assert result.plan is not None and result.library is not None
    seeds: list[int] = []

    class Recording(SymbolicWorld):
        def reset(self, seed: int) -> None:
            seeds.append(seed)
            super().reset(seed)

    world = Recording(["alphabet_soup_1", "basket_1"])
    Interpreter(result.plan, Backend(world, SymbolicReacher(), SymbolicExecutor(result.library))).run(
        seed=seed
    )
    assert seeds[-1] == seed


def test_the_goal_is_evaluated_after_the_hand_lets_go_and_the_world_rests() -> None:
    result = checked("goal holding(alphabet_soup_1)\npick(alphabet_soup_1)")
    assert result.plan is not None and result.library is not None
    calls: list[str] = []

    class Recording(SymbolicWorld):
        def come_to_rest(self) -> None:
            calls.append(f"rest holding={self.hand}")
            super().come_to_rest()

        def evaluate(self, predicate: str, args: Sequence[str]) -> bool:
            calls.append(predicate)
            return super().evaluate(predicate, args)

    world = Recording(["alphabet_soup_1", "basket_1"])
    trace = Interpreter(
        result.plan, Backend(world, SymbolicReacher(), SymbolicExecutor(result.library))
    ).run()
    assert trace.result == "success"
    assert calls[-2:] == ["rest holding=alphabet_soup_1", "holding"]
    assert trace.goal is False, "a goal is never met by what is still in the hand"
