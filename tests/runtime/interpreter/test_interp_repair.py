"""Goal repair (docs/language.md): after a path that succeeded with its goal false, the steps that
established an atom a side effect undid run again; the program's own changes are never undone, and
a repair never changes the run's result, SR or AP.

The symbolic world has no side effects, so a scripted executor knocks facts over where a test says.
"""

from __future__ import annotations

from pathlib import Path

from lilo_dsl.check import check_text
from lilo_dsl.plan import PlanStep
from runtime.interpreter import Backend, FailureKind, Interpreter, Outcome, Trace, World
from runtime.interpreter.engine import REPAIR_ROUNDS
from runtime.interpreter.render import event_line
from runtime.symbolic import SymbolicExecutor, SymbolicWorld, symbolic_backend

SCENE = Path(__file__).parent / "scenes" / "kitchen.yaml"

SOUP_IN = ("in", ("alphabet_soup_1", "basket_1"))
TWO = (
    "goal in(alphabet_soup_1, basket_1) and in(cream_cheese_1, basket_1)\n"
    "pick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1) -> "
    "pick(cream_cheese_1) -> place(cream_cheese_1, basket_1)"
)


class Knocking(SymbolicExecutor):
    """Runs skills as the symbolic executor does; after step ``at`` succeeds (its first ``times``
    executions), the fact ``fact`` is gone: a neighbour knocked over."""

    def __init__(self, library: object, at: int, fact: tuple[str, tuple[str, ...]], times: int = 1) -> None:
        super().__init__(library)  # type: ignore[arg-type]
        self.at, self.fact, self.times = at, fact, times
        self.knocked = 0

    def run(self, world: World, step: PlanStep) -> Outcome:
        out = super().run(world, step)
        if out.ok and step.index == self.at and self.knocked < self.times:
            assert isinstance(world, SymbolicWorld)
            world.facts.discard(self.fact)
            self.knocked += 1
        return out


class FailingAfter(SymbolicExecutor):
    """Fails every execution of step ``step`` after its first."""

    def __init__(self, library: object, step: int) -> None:
        super().__init__(library)  # type: ignore[arg-type]
        self.step, self.seen = step, 0

    def run(self, world: World, step: PlanStep) -> Outcome:
        if step.index == self.step:
            self.seen += 1
            if self.seen > 1:
                return Outcome.fail(FailureKind.SKILL_FAILED, "scripted failure", "interact")
        return super().run(world, step)


class Rolling(SymbolicWorld):
    """The soup rolls out of the basket whenever the world comes to rest."""

    def come_to_rest(self) -> None:
        super().come_to_rest()
        self.facts.discard(SOUP_IN)


def run(text: str, executor_of: object, *, repair: bool = True, rolling: bool = False) -> Trace:
    result = check_text(text, scene_path=SCENE)
    assert result.plan is not None and result.library is not None
    built = symbolic_backend(result.plan, result.scene, result.library)
    world = built.world
    if rolling:
        assert isinstance(world, SymbolicWorld)
        world = Rolling(world.objects, world.initial)
    executor = executor_of(result.library)  # type: ignore[operator]
    return Interpreter(result.plan, Backend(world, built.reacher, executor), repair=repair).run()


def assert_contract(trace: Trace) -> None:
    """The event invariants of LANGUAGE.md §6 hold through a repair."""
    for e, nxt in zip(trace.events, trace.events[1:], strict=False):
        assert (e.outcome == "success") == (e.decision in ("next", "done"))
        assert (e.outcome == "skipped") == (e.decision == "skip")
        assert e.goto == nxt.step
    assert trace.events[-1].goto is None and trace.events[-1].decision in ("done", "skip")


def test_an_atom_a_later_step_knocked_over_is_repaired_by_its_pick_and_place() -> None:
    trace = run(TWO, lambda lib: Knocking(lib, at=4, fact=SOUP_IN))
    assert trace.result == "success" and trace.sr == 1 and trace.ap == 1.0
    assert trace.goal is True and trace.task_success
    assert trace.path() == [1, 2, 3, 4, 1, 2]
    last_of_path = trace.events[3]
    assert (last_of_path.decision, last_of_path.goto) == ("next", 1)
    assert last_of_path.message.startswith("goal repair 1: `in(alphabet_soup_1, basket_1)` no longer holds")
    assert [e.repair for e in trace.events] == [False] * 4 + [True] * 2
    assert "(goal repair)" in event_line(trace.events[4])
    assert "re-running 1, 2" in event_line(last_of_path)
    assert_contract(trace)


def test_without_repair_the_knocked_goal_stays_false() -> None:
    trace = run(TWO, lambda lib: Knocking(lib, at=4, fact=SOUP_IN), repair=False)
    assert trace.path() == [1, 2, 3, 4] and trace.sr == 1 and trace.goal is False


def test_the_programs_own_change_is_not_undone() -> None:
    # The soup goes to the basket, then the program moves it to the plate: the goal is false by the
    # program's own doing, and repairing it would hide a wrong program.
    text = (
        "goal in(alphabet_soup_1, basket_1)\n"
        "pick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1) -> "
        "pick(alphabet_soup_1) -> place(alphabet_soup_1, plate_1)"
    )
    trace = run(text, SymbolicExecutor)
    assert trace.path() == [1, 2, 3, 4] and trace.goal is False


def test_an_atom_under_not_is_not_repaired() -> None:
    text = (
        "goal not in(alphabet_soup_1, basket_1) and in(cream_cheese_1, basket_1)\n"
        "pick(cream_cheese_1) -> place(cream_cheese_1, basket_1) -> "
        "pick(alphabet_soup_1) -> place(alphabet_soup_1, plate_1)"
    )
    trace = run(text, lambda lib: Knocking(lib, at=4, fact=("in", ("cream_cheese_1", "basket_1"))))
    assert trace.path() == [1, 2, 3, 4, 1, 2] and trace.goal is True


def test_an_accident_that_recurs_ends_after_the_last_round() -> None:
    # The soup rolls out every time the world rests, the repair's too: the run ends after
    # REPAIR_ROUNDS rounds with its goal false, and still with the path's result.
    trace = run(TWO, SymbolicExecutor, rolling=True)
    assert trace.path() == [1, 2, 3, 4] + [1, 2] * REPAIR_ROUNDS
    assert trace.result == "success" and trace.goal is False and not trace.task_success
    assert_contract(trace)


def test_a_repair_step_out_of_retries_is_skipped_and_the_run_keeps_its_result() -> None:
    text = (
        "goal in(alphabet_soup_1, basket_1) and in(cream_cheese_1, basket_1)\n"
        "pick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1) -> "
        "pick(cream_cheese_1) -> place(cream_cheese_1, basket_1)"
    )

    class KnockThenFail(FailingAfter):
        def run(self, world: World, step: PlanStep) -> Outcome:
            out = super().run(world, step)
            if out.ok and step.index == 4:
                assert isinstance(world, SymbolicWorld)
                world.facts.discard(SOUP_IN)
            return out

    trace = run(text, lambda lib: KnockThenFail(lib, step=1))
    repair = [e for e in trace.events if e.repair]
    assert [e.outcome for e in repair] == ["failure"] * 3 + ["skipped"]
    assert repair[-1].decision == "skip" and repair[-1].goto is None
    assert trace.result == "success" and trace.reason is None and trace.goal is False
    assert_contract(trace)


def test_a_repair_stops_at_the_budget_without_failing_the_run() -> None:
    text = "budget(attempts=5)\n" + TWO
    trace = run(text, lambda lib: Knocking(lib, at=4, fact=SOUP_IN))
    assert trace.executions == 5 and trace.path() == [1, 2, 3, 4, 1]
    assert trace.result == "success" and trace.reason is None
    assert trace.message.startswith("goal repair stopped: the budget of 5")


def test_a_close_of_the_drawer_beside_it_does_not_stop_a_repair_of_left_of() -> None:
    text = (
        "goal left_of(alphabet_soup_1, bottom_drawer) and closed(bottom_drawer)\n"
        "pick(alphabet_soup_1) -> place(alphabet_soup_1, bottom_drawer, relation=left_of) "
        "-> close(bottom_drawer)"
    )
    knocked = ("left_of", ("alphabet_soup_1", "bottom_drawer"))
    trace = run(text, lambda lib: Knocking(lib, at=3, fact=knocked))
    assert trace.path() == [1, 2, 3, 1, 2] and trace.goal is True


def test_a_state_the_program_turns_back_is_not_repaired() -> None:
    trace = run("goal turned_on(stove_1)\nturn_on(stove_1) -> turn_off(stove_1)", SymbolicExecutor)
    assert trace.path() == [1, 2] and trace.goal is False


def test_a_place_into_a_drawer_the_path_closed_is_repaired_between_its_open_and_close() -> None:
    text = (
        "goal in(alphabet_soup_1, bottom_drawer) and closed(bottom_drawer)\n"
        "open(bottom_drawer) -> pick(alphabet_soup_1) -> place(alphabet_soup_1, bottom_drawer) "
        "-> close(bottom_drawer)"
    )
    knocked = ("in", ("alphabet_soup_1", "bottom_drawer"))
    trace = run(text, lambda lib: Knocking(lib, at=4, fact=knocked))
    assert trace.path() == [1, 2, 3, 4, 1, 2, 3, 4] and trace.goal is True
    assert "re-running 1, 2, 3, 4" in trace.events[3].message
    assert_contract(trace)


def test_a_place_into_a_container_nothing_closes_is_repaired_from_its_pick_alone() -> None:
    text = (
        "goal in(alphabet_soup_1, bottom_drawer)\n"
        "open(bottom_drawer) -> pick(alphabet_soup_1) -> place(alphabet_soup_1, bottom_drawer) "
        "-> pick(cream_cheese_1) -> place(cream_cheese_1, basket_1)"
    )
    knocked = ("in", ("alphabet_soup_1", "bottom_drawer"))
    trace = run(text, lambda lib: Knocking(lib, at=5, fact=knocked))
    assert trace.path() == [1, 2, 3, 4, 5, 2, 3] and trace.goal is True
