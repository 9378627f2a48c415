"""Every recovery rule of LANGUAGE.md §5, each with its exact event sequence (step, decision, goto).

The paper's Algorithm 1 cases come first: a failed pick retries in place, a failed place backtracks
to its pick. Programs run in the symbolic world of ``scenes/kitchen.yaml``.
"""

from __future__ import annotations

from pathlib import Path

from lilo_dsl.check import check_text
from runtime.testing import assert_decisions, assert_events, assert_result, run_symbolic

SCENE = Path(__file__).parent / "scenes" / "kitchen.yaml"
SOUP = "pick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1)"
SOUP_CHEESE = SOUP + " -> pick(cream_cheese_1) -> place(cream_cheese_1, basket_1)"


def test_alg1_failed_pick_retries_in_place() -> None:
    trace = run_symbolic(SOUP, scene=SCENE, fail=[1])
    assert_events(
        trace, [(1, 1, "failure", "retry", 1), (1, 2, "success", "next", 2), (2, 1, "success", "done", None)]
    )
    assert_result(trace, "success", None, ap=1.0)
    assert trace.events[0].failure == "injected" and trace.events[0].phase == "interact"


def test_alg1_failed_place_backtracks_to_its_pick() -> None:
    trace = run_symbolic(SOUP, scene=SCENE, fail=[2])
    assert_decisions(trace, [(1, "next", 2), (2, "backtrack", 1), (1, "next", 2), (2, "done", None)])
    assert trace.events[2].released == "alphabet_soup_1", "the hand is emptied before the pick runs again"
    assert_result(trace, "success", None, ap=1.0)


def test_alg1_backtrack_goes_to_the_pick_of_that_object_not_the_first() -> None:
    trace = run_symbolic(SOUP_CHEESE, scene=SCENE, fail=[4])
    assert_decisions(
        trace,
        [
            (1, "next", 2),
            (2, "next", 3),
            (3, "next", 4),
            (4, "backtrack", 3),
            (3, "next", 4),
            (4, "done", None),
        ],
    )


def test_success_goes_next_then_done_and_the_goal_holds() -> None:
    trace = run_symbolic("goal in(alphabet_soup_1, basket_1) and open(bottom_drawer)\n" + SOUP, scene=SCENE)
    assert_decisions(trace, [(1, "next", 2), (2, "done", None)])
    assert_result(trace, "success", None, ap=1.0, goal=True)
    assert trace.sr == 1 and trace.completed == 2


def test_rule1_default_three_retries_then_exhausted() -> None:
    trace = run_symbolic(SOUP, scene=SCENE, fail={1: [1, 2, 3, 4]})
    assert_decisions(trace, [(1, "retry", 1), (1, "retry", 1), (1, "retry", 1), (1, "abort", None)])
    assert_result(trace, "failure", "exhausted", ap=0.0)


def test_rule1_step_retries_option() -> None:
    trace = run_symbolic(
        "pick(alphabet_soup_1) [retries=1] -> place(alphabet_soup_1, basket_1)", scene=SCENE, fail={1: [1, 2]}
    )
    assert_decisions(trace, [(1, "retry", 1), (1, "abort", None)])


def test_rule5_budget_retries_sets_the_default() -> None:
    trace = run_symbolic("budget(retries=0)\n" + SOUP, scene=SCENE, fail=[1])
    assert_decisions(trace, [(1, "abort", None)])
    assert_result(trace, "failure", "exhausted")


def test_recover_without_a_held_object_retries_in_place() -> None:
    trace = run_symbolic("turn_on(stove_1) -> " + SOUP, scene=SCENE, fail=[1])
    assert_decisions(trace, [(1, "retry", 1), (1, "next", 2), (2, "next", 3), (3, "done", None)])


def test_recover_backtracks_to_the_pick_on_the_path_actually_taken() -> None:
    text = "pick(alphabet_soup_1) [retries=0] | pick(alphabet_soup_1)\n  -> place(alphabet_soup_1, basket_1)"
    plan = check_text(text, scene_path=SCENE).plan
    assert plan is not None and plan.step(3).backtrack_to == 1, "the static hint names the first choice"
    trace = run_symbolic(text, scene=SCENE, fail=[1, 3])
    assert_decisions(
        trace, [(1, "fallback", 2), (2, "next", 3), (3, "backtrack", 2), (2, "next", 3), (3, "done", None)]
    )


def test_on_fail_retry_retries_in_place_while_holding() -> None:
    trace = run_symbolic(
        "pick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1) [on_fail=retry]", scene=SCENE, fail=[2]
    )
    assert_decisions(trace, [(1, "next", 2), (2, "retry", 2), (2, "done", None)])
    assert trace.events[2].released is None, "the hand keeps the object"


def test_on_fail_backtrack_goes_to_the_first_step_of_the_innermost_group() -> None:
    text = (
        SOUP + " -> { turn_on(stove_1) -> pick(cream_cheese_1)"
        " -> place(cream_cheese_1, plate_1) [on_fail=backtrack] }"
    )
    trace = run_symbolic(text, scene=SCENE, fail=[5])
    assert_decisions(
        trace,
        [
            (1, "next", 2),
            (2, "next", 3),
            (3, "next", 4),
            (4, "next", 5),
            (5, "backtrack", 3),
            (3, "next", 4),
            (4, "next", 5),
            (5, "done", None),
        ],
    )
    assert trace.events[5].released == "cream_cheese_1"


def test_on_fail_backtrack_outside_a_group_acts_as_recover() -> None:
    text = (
        "turn_on(stove_1) [on_fail=backtrack]"
        " -> pick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1) [on_fail=backtrack]"
    )
    trace = run_symbolic(text, scene=SCENE, fail=[1, 3])
    assert_decisions(
        trace,
        [
            (1, "retry", 1),
            (1, "next", 2),
            (2, "next", 3),
            (3, "backtrack", 2),
            (2, "next", 3),
            (3, "done", None),
        ],
    )


def test_on_fail_skip_goes_on_and_the_run_cannot_succeed() -> None:
    text = "goal in(alphabet_soup_1, basket_1)\nturn_on(stove_1) [on_fail=skip] -> " + SOUP
    trace = run_symbolic(text, scene=SCENE, fail=[1])
    assert_events(
        trace, [(1, 1, "skipped", "skip", 2), (2, 1, "success", "next", 3), (3, 1, "success", "done", None)]
    )
    assert_result(trace, "failure", "skipped", ap=0.0, goal=True)
    assert trace.sr == 0


def test_skip_in_the_middle_stops_the_progress_count() -> None:
    text = (
        SOUP
        + " -> turn_on(stove_1) [on_fail=skip] -> pick(cream_cheese_1) -> place(cream_cheese_1, basket_1)"
    )
    trace = run_symbolic(text, scene=SCENE, fail=[3])
    assert_decisions(
        trace, [(1, "next", 2), (2, "next", 3), (3, "skip", 4), (4, "next", 5), (5, "done", None)]
    )
    assert_result(trace, "failure", "skipped", ap=2 / 5)


def test_skip_of_the_last_step_ends_the_run() -> None:
    trace = run_symbolic(SOUP + " -> turn_on(stove_1) [on_fail=skip]", scene=SCENE, fail=[3])
    assert_decisions(trace, [(1, "next", 2), (2, "next", 3), (3, "skip", None)])
    assert_result(trace, "failure", "skipped", ap=2 / 3)


def test_skip_is_not_taken_once_the_step_is_exhausted() -> None:
    trace = run_symbolic("turn_on(stove_1) [on_fail=skip, retries=0]", scene=SCENE, fail=[1])
    assert_decisions(trace, [(1, "abort", None)])
    assert_result(trace, "failure", "exhausted")


def test_on_fail_fail_exhausts_at_once() -> None:
    trace = run_symbolic(
        "pick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1) [on_fail=fail]", scene=SCENE, fail=[2]
    )
    assert_decisions(trace, [(1, "next", 2), (2, "abort", None)])
    assert_result(trace, "failure", "exhausted", ap=0.5)


def test_rule3_a_place_that_keeps_failing_exhausts_itself() -> None:
    trace = run_symbolic(SOUP, scene=SCENE, fail={2: [1, 2, 3, 4]})
    assert_decisions(
        trace,
        [
            (1, "next", 2),
            (2, "backtrack", 1),
            (1, "next", 2),
            (2, "backtrack", 1),
            (1, "next", 2),
            (2, "backtrack", 1),
            (1, "next", 2),
            (2, "abort", None),
        ],
    )
    assert_result(trace, "failure", "exhausted", ap=0.5)


def test_rule3_pick_failures_during_a_backtrack_count_too() -> None:
    trace = run_symbolic(
        "pick(alphabet_soup_1) [retries=1] -> place(alphabet_soup_1, basket_1)",
        scene=SCENE,
        fail={1: [1, 3], 2: [1]},
    )
    assert_decisions(trace, [(1, "retry", 1), (1, "next", 2), (2, "backtrack", 1), (1, "abort", None)])


def test_rule4_exhausted_step_falls_back_to_the_next_alternative() -> None:
    text = (
        "goal on(alphabet_soup_1, plate_1)\n"
        "pick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1) [on_fail=fail]"
        " | place(alphabet_soup_1, plate_1)"
    )
    trace = run_symbolic(text, scene=SCENE, fail=[2])
    assert_decisions(trace, [(1, "next", 2), (2, "fallback", 3), (3, "done", None)])
    assert_result(trace, "success", None, ap=1.0, goal=True)


def test_rule4_fallback_after_the_backtracks_run_out() -> None:
    text = "pick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1) | place(alphabet_soup_1, plate_1)"
    trace = run_symbolic(text, scene=SCENE, fail={2: [1, 2, 3, 4]})
    assert_decisions(
        trace,
        [
            (1, "next", 2),
            (2, "backtrack", 1),
            (1, "next", 2),
            (2, "backtrack", 1),
            (1, "next", 2),
            (2, "backtrack", 1),
            (1, "next", 2),
            (2, "fallback", 3),
            (3, "done", None),
        ],
    )


def test_rule4_the_chosen_alternative_stays_chosen_after_a_backtrack() -> None:
    text = (
        "pick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1) [on_fail=fail]"
        " | place(alphabet_soup_1, plate_1)"
        " -> pick(cream_cheese_1) -> place(cream_cheese_1, basket_1)"
    )
    trace = run_symbolic(text, scene=SCENE, fail=[2, 3])
    assert_decisions(
        trace,
        [
            (1, "next", 2),
            (2, "fallback", 3),
            (3, "backtrack", 1),
            (1, "next", 3),
            (3, "next", 4),
            (4, "next", 5),
            (5, "done", None),
        ],
    )


def test_rule4_group_restart_resets_its_failure_counts() -> None:
    text = "{ pick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1) [retries=1] } [retries=1]"
    trace = run_symbolic(text, scene=SCENE, fail={2: [1, 2, 3, 4]})
    assert_decisions(
        trace,
        [
            (1, "next", 2),
            (2, "backtrack", 1),
            (1, "next", 2),
            (2, "restart", 1),
            (1, "next", 2),
            (2, "backtrack", 1),
            (1, "next", 2),
            (2, "abort", None),
        ],
    )
    assert trace.events[4].released == "alphabet_soup_1", (
        "a restart empties a hand the group's first step does not expect"
    )


def test_rule4_group_restart_then_success() -> None:
    trace = run_symbolic("{ " + SOUP + " [retries=0] } [retries=1]", scene=SCENE, fail=[2])
    assert_decisions(trace, [(1, "next", 2), (2, "restart", 1), (1, "next", 2), (2, "done", None)])
    assert_result(trace, "success", None)


def test_rule4_a_group_without_retries_does_not_restart() -> None:
    trace = run_symbolic("{ " + SOUP + " [on_fail=fail] }", scene=SCENE, fail=[2])
    assert_decisions(trace, [(1, "next", 2), (2, "abort", None)])


def test_rule4_innermost_first_alternative_inside_a_group() -> None:
    text = (
        "{ pick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1) [on_fail=fail]"
        " | place(alphabet_soup_1, plate_1) [on_fail=fail] } [retries=1]"
    )
    trace = run_symbolic(text, scene=SCENE, fail=[2, 3])
    # the restart puts the alternatives back to their first choice
    assert_decisions(
        trace, [(1, "next", 2), (2, "fallback", 3), (3, "restart", 1), (1, "next", 2), (2, "done", None)]
    )


def test_rule4_innermost_first_group_inside_an_alternative() -> None:
    text = (
        "{ pick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1) [on_fail=fail] } [retries=1]"
        " | { pick(alphabet_soup_1) -> place(alphabet_soup_1, plate_1) }"
    )
    trace = run_symbolic(text, scene=SCENE, fail={2: [1, 2]})
    assert_decisions(
        trace,
        [
            (1, "next", 2),
            (2, "restart", 1),
            (1, "next", 2),
            (2, "fallback", 3),
            (3, "next", 4),
            (4, "done", None),
        ],
    )
    assert trace.events[3].released is None and trace.events[4].released == "alphabet_soup_1"


def test_rule4_an_outer_restart_resets_the_restarts_of_inner_groups() -> None:
    text = (
        "{ pick(alphabet_soup_1) -> { place(alphabet_soup_1, basket_1) [on_fail=fail] } [retries=1] }"
        " [retries=1]"
    )
    trace = run_symbolic(text, scene=SCENE, fail={2: [1, 2, 3, 4]})
    assert_decisions(
        trace,
        [
            (1, "next", 2),
            (2, "restart", 2),
            (2, "restart", 1),
            (1, "next", 2),
            (2, "restart", 2),
            (2, "abort", None),
        ],
    )


def test_rule5_attempts_cap_the_executions_and_the_last_decision_stays() -> None:
    trace = run_symbolic("budget(attempts=3)\n" + SOUP, scene=SCENE, fail={1: [1, 2, 3]})
    assert_decisions(trace, [(1, "retry", 1), (1, "retry", 1), (1, "retry", 1)])
    assert_result(trace, "failure", "budget", ap=0.0)


def test_rule5_budget_stops_after_a_success_and_counts_it_as_completed() -> None:
    trace = run_symbolic("budget(attempts=2)\n" + SOUP + " -> turn_on(stove_1)", scene=SCENE)
    assert_decisions(trace, [(1, "next", 2), (2, "next", 3)])
    assert_result(trace, "failure", "budget", ap=2 / 3)


def test_rule5_default_attempts_are_five_per_step() -> None:
    text = "pick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1) [retries=50]"
    trace = run_symbolic(text, scene=SCENE, fail={2: range(1, 51)})
    assert trace.executions == 10
    assert trace.decisions()[-1] == (2, "backtrack", 1)
    assert_result(trace, "failure", "budget")


def test_rule5_time_caps_the_run() -> None:
    trace = run_symbolic(
        "budget(time=1.5s)\n" + SOUP + " -> turn_on(stove_1)", scene=SCENE, seconds_per_step=1.0
    )
    assert_decisions(trace, [(1, "next", 2), (2, "next", 3)])
    assert_result(trace, "failure", "budget", ap=2 / 3)


def test_step_timeout_is_a_failure_the_rules_act_on() -> None:
    trace = run_symbolic("turn_on(stove_1) [timeout=0.5s, retries=1]", scene=SCENE, seconds_per_step=1.0)
    assert_decisions(trace, [(1, "retry", 1), (1, "abort", None)])
    assert {e.failure for e in trace.events} == {"timed_out"}


def test_events_carry_the_source_span_of_their_step() -> None:
    text = "pick(alphabet_soup_1)\n  -> place(alphabet_soup_1, basket_1)\n"
    trace = run_symbolic(text, scene=SCENE, fail=[2], file="tasks/x.lilo")
    assert [(e.file, e.line, e.column) for e in trace.events] == [
        ("tasks/x.lilo", 1, 1),
        ("tasks/x.lilo", 2, 6),
        ("tasks/x.lilo", 1, 1),
        ("tasks/x.lilo", 2, 6),
    ]
    assert [e.execution for e in trace.events] == [1, 1, 2, 2]
    assert [e.index for e in trace.events] == [1, 2, 3, 4]


def test_goal_is_evaluated_at_the_end_even_when_the_run_fails() -> None:
    text = "goal closed(bottom_drawer) or not open(bottom_drawer)\n" + SOUP + " -> close(bottom_drawer)"
    assert run_symbolic(text, scene=SCENE).goal is True
    failed = run_symbolic(text, scene=SCENE, fail={3: [1, 2, 3, 4]})
    assert_result(failed, "failure", "exhausted", ap=2 / 3, goal=False)
    assert run_symbolic(SOUP, scene=SCENE).goal is None


def test_ap_counts_the_highest_step_reached() -> None:
    trace = run_symbolic(SOUP_CHEESE, scene=SCENE, fail={4: [1, 2, 3, 4]})
    assert_result(trace, "failure", "exhausted", ap=3 / 4)


def test_a_reach_that_needed_another_approach_says_so_in_the_step_event() -> None:
    from lilo_dsl.check import check_text
    from runtime.interpreter import Interpreter
    from runtime.interpreter.protocols import Backend, Outcome
    from runtime.symbolic.world import symbolic_backend

    class TurnedReacher:
        """A scripted test double: the reach of step 1 needed a turned approach; the others did not."""

        def reach(self, world: object, T_world_obj: object, step: object) -> Outcome:
            note = "reach: approach turned +90°" if getattr(step, "index", 0) == 1 else ""
            return Outcome.success("reach", "direct", note)

    checked = check_text(SOUP, "<test>", scene_path=SCENE)
    assert checked.plan is not None and checked.library is not None
    plain = symbolic_backend(checked.plan, checked.scene, checked.library)
    backend = Backend(plain.world, TurnedReacher(), plain.executor)
    trace = Interpreter(checked.plan, backend).run(seed=0)
    assert_decisions(trace, [(1, "next", 2), (2, "done", None)])
    assert [e.message for e in trace.events] == ["reach: approach turned +90°", ""]


def test_a_step_that_fails_after_a_reach_that_retreated_says_both_in_its_event() -> None:
    from lilo_dsl.check import check_text
    from runtime.interpreter import Interpreter
    from runtime.interpreter.inject import FailureSchedule
    from runtime.interpreter.protocols import Backend, Outcome
    from runtime.symbolic.world import symbolic_backend

    class RetreatedReacher:
        """A scripted test double: every reach first retreated to a free start."""

        def reach(self, world: object, T_world_obj: object, step: object) -> Outcome:
            return Outcome.success("reach", "direct", "reach: retreated to a free start")

    checked = check_text(SOUP, "<test>", scene_path=SCENE)
    assert checked.plan is not None and checked.library is not None
    plain = symbolic_backend(checked.plan, checked.scene, checked.library)
    backend = Backend(plain.world, RetreatedReacher(), plain.executor)
    trace = Interpreter(checked.plan, backend, inject=FailureSchedule({1: 1})).run(seed=0)
    assert_decisions(trace, [(1, "retry", 1), (1, "next", 2), (2, "done", None)])
    assert trace.events[0].failure == "injected" and trace.events[0].phase == "interact"
    assert trace.events[0].message == (
        "injected failure of execution 1 (after reach: retreated to a free start)"
    )
    assert trace.events[1].message == "reach: retreated to a free start"
