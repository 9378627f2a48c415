"""Spec tests of a task program, run in the symbolic world: no robot, no simulator, milliseconds each.

Copy this file into your own repository's tests and point ``TASK`` at your program. Each test injects
failures (``fail=[step, (step, execution), ...]``) and states the recovery path the program must take.
"""

from __future__ import annotations

from pathlib import Path

from runtime.testing import assert_decisions, assert_result, run_symbolic_file

TASK = Path(__file__).parents[2] / "tasks" / "table_org.lilo"


def test_without_failures_the_task_reaches_its_goal() -> None:
    trace = run_symbolic_file(TASK)
    assert_result(trace, "success", None, ap=1.0, goal=True)
    assert trace.path() == list(range(1, 17))


def test_a_dropped_soup_is_picked_again_before_the_next_place() -> None:
    trace = run_symbolic_file(TASK, fail=[6, (6, 2)])
    assert_decisions(
        trace,
        [(s, "next", s + 1) for s in range(1, 6)]
        + [(6, "backtrack", 5), (5, "next", 6), (6, "backtrack", 5), (5, "next", 6)]
        + [(s, "next", s + 1) for s in range(6, 16)]
        + [(16, "done", None)],
    )
    assert_result(trace, "success", None, goal=True)


def test_a_bowl_that_never_fits_the_drawer_ends_the_run_after_its_retries() -> None:
    trace = run_symbolic_file(TASK, fail={14: [1, 2, 3, 4]})
    assert trace.decisions()[-1] == (14, "abort", None)
    assert_result(trace, "failure", "exhausted", ap=13 / 16, goal=False)
