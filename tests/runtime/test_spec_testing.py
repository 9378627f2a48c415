"""The spec-test API: ``run_symbolic`` and the assertion helpers, whose failures must read well."""

from __future__ import annotations

from pathlib import Path

import pytest

from runtime.interpreter import InjectionError
from runtime.interpreter.inject import FailSpec
from runtime.testing import (
    ProgramError,
    assert_decisions,
    assert_events,
    assert_path,
    assert_result,
    format_trace,
    run_symbolic,
    run_symbolic_file,
)

SCENE = Path(__file__).parent / "interpreter" / "scenes" / "kitchen.yaml"
SOUP = "pick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1)"


def test_every_way_of_naming_failures_gives_the_same_run() -> None:
    fails: list[list[FailSpec] | dict[int, list[int]]] = [
        [2, (2, 2)],
        ["2", "2:2"],
        {2: [1, 2]},
        [(2, 1), (2, 2)],
    ]
    runs = [run_symbolic(SOUP, scene=SCENE, fail=fail) for fail in fails]
    assert all(r.decisions() == runs[0].decisions() for r in runs)
    assert runs[0].path() == [1, 2, 1, 2, 1, 2]


def test_assert_decisions_shows_where_the_run_differs() -> None:
    trace = run_symbolic(SOUP, scene=SCENE, fail=[2])
    assert_decisions(trace, [(1, "next", 2), (2, "backtrack", 1), (1, "next", 2), (2, "done", None)])
    with pytest.raises(AssertionError) as info:
        assert_decisions(trace, [(1, "next", 2), (2, "retry", 2), (2, "done", None)])
    message = str(info.value)
    assert message.startswith("decisions differ (first difference at event 2):")
    assert "!!   2  expected (2, 'retry', 2)" in message and "got (2, 'backtrack', 1)" in message
    assert "!!   4  expected —" in message
    assert "<test>:1:26  step 2 place(alphabet_soup_1, basket_1)  exec 1  failure [injected]" in message


def test_assert_events_and_path() -> None:
    trace = run_symbolic(SOUP, scene=SCENE, fail=[1])
    assert_events(
        trace, [(1, 1, "failure", "retry", 1), (1, 2, "success", "next", 2), (2, 1, "success", "done", None)]
    )
    assert_path(trace, [1, 1, 2])
    with pytest.raises(AssertionError, match="expected 2 events, got 3"):
        assert_path(trace, [1, 1])


def test_assert_result_names_what_differs() -> None:
    trace = run_symbolic(SOUP, scene=SCENE, fail={1: [1, 2, 3, 4]})
    assert_result(trace, "failure", "exhausted", ap=0.0, goal=None)
    with pytest.raises(AssertionError) as info:
        assert_result(trace, "success", None, ap=1.0)
    assert str(info.value).splitlines()[:2] == [
        "expected result success (reason None), got failure (reason exhausted)",
        "expected AP 1.000, got 0.000 (0/2)",
    ]


def test_a_program_with_errors_raises_with_the_diagnostics() -> None:
    with pytest.raises(ProgramError) as info:
        run_symbolic("pick(alphabet_sop)", scene=SCENE)
    assert "L201" in str(info.value) and "alphabet_sop" in str(info.value)


def test_failures_of_missing_steps_are_refused() -> None:
    with pytest.raises(InjectionError, match="the program has 2 steps"):
        run_symbolic(SOUP, scene=SCENE, fail=[3])


def test_run_symbolic_file_finds_the_scene_beside_the_program(tmp_path: Path) -> None:
    (tmp_path / "scenes").mkdir()
    (tmp_path / "scenes" / "kitchen.yaml").write_text(SCENE.read_text(encoding="utf-8"), encoding="utf-8")
    task = tmp_path / "soup.lilo"
    task.write_text("scene kitchen\ngoal in(alphabet_soup, basket)\n" + SOUP + "\n", encoding="utf-8")
    trace = run_symbolic_file(task, fail=[2])
    assert_result(trace, "success", None, goal=True)
    assert format_trace(trace).splitlines()[1].startswith(f"{task}:3:26  step 2")
