"""Spec-level tests of task programs without a robot or a simulator: :func:`run_symbolic` runs a
program in the symbolic world with injected failures and returns its :class:`Trace`; the ``assert_*``
helpers compare a trace with what the test expects and show a readable diff when they differ.

Example::

    from runtime.testing import assert_decisions, run_symbolic

    def test_failed_place_backtracks_to_its_pick():
        trace = run_symbolic("pick(soup) -> place(soup, basket)", fail=[2])
        assert_decisions(trace, [(1, "next", 2), (2, "backtrack", 1), (1, "next", 2), (2, "done", None)])
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from lilo_dsl.check import check_text
from lilo_dsl.diagnostics import render_text
from lilo_dsl.errors import LiloError
from runtime.interpreter import FailureSchedule, Interpreter
from runtime.interpreter.inject import FailSpec
from runtime.interpreter.render import event_line, summary_lines
from runtime.interpreter.trace import Trace
from runtime.symbolic import ManualClock, symbolic_backend

__all__ = [
    "ProgramError",
    "Trace",
    "assert_decisions",
    "assert_events",
    "assert_path",
    "assert_result",
    "format_trace",
    "run_symbolic",
    "run_symbolic_file",
]


class ProgramError(LiloError):
    """The program given to :func:`run_symbolic` does not check; the message holds the diagnostics."""


def run_symbolic(
    text: str,
    *,
    fail: Iterable[FailSpec] | Mapping[int, int | Iterable[int]] = (),
    fail_rate: float = 0.0,
    seed: int = 0,
    scene: str | Path | None = None,
    skills: str | Path | None = None,
    file: str = "<test>",
    base_dir: str | Path | None = None,
    seconds_per_step: float = 0.0,
) -> Trace:
    """Check ``text`` and run it in the symbolic world; every step succeeds unless ``fail`` says otherwise.

    Args:
        text: the program.
        fail: failing executions: ``[6, (6, 2), "14"]`` (step, or (step, execution)) or ``{6: [1, 2]}``.
        fail_rate: probability that any execution fails, drawn from ``seed``.
        seed: the run's seed.
        scene: a scene manifest file (wins over the program's ``scene`` header).
        skills: a skill library file (wins over the ``skills`` header).
        file: the file name events and diagnostics carry.
        base_dir: where ``scene NAME`` is looked up (``scenes/NAME.yaml``); default: the cwd.
        seconds_per_step: simulated seconds each skill takes (for ``budget(time=…)`` and ``timeout``);
            with it the run's clock is simulated, else it is the wall clock.

    Returns:
        The trace: events, result, reason and metrics.

    Raises:
        ProgramError: the program has errors (the message shows them as ``lilo check`` does).
        InjectionError: a malformed ``fail`` item, or a step the program does not have.
    """
    result = check_text(
        text,
        file,
        base_dir=Path(base_dir) if base_dir is not None else None,
        scene_path=Path(scene) if scene is not None else None,
        skills_path=Path(skills) if skills is not None else None,
    )
    if result.plan is None or result.library is None:
        raise ProgramError("the program does not check:\n" + render_text(result.diagnostics, {file: text}))
    schedule = FailureSchedule(fail, rate=fail_rate, seed=seed)
    schedule.validate(len(result.plan.steps))
    clock = ManualClock() if seconds_per_step else None
    backend = symbolic_backend(result.plan, result.scene, result.library, clock, seconds_per_step)
    interp = Interpreter(
        result.plan, backend, inject=schedule, clock=clock or time.monotonic, world_name="symbolic"
    )
    return interp.run(seed=seed)


def run_symbolic_file(path: str | Path, **kw: Any) -> Trace:
    """:func:`run_symbolic` on a program file; ``scene NAME`` is looked up beside it, as ``lilo run`` does.

    Args:
        path: the program file.
        **kw: as for :func:`run_symbolic` (``fail``, ``fail_rate``, ``seed``, ``scene``, ...).
    """
    path = Path(path)
    kw.setdefault("base_dir", path.parent)
    kw.setdefault("file", str(path))
    return run_symbolic(path.read_text(encoding="utf-8"), **kw)


def format_trace(trace: Trace) -> str:
    """The text trace of a run, as ``lilo run`` prints it."""
    return "\n".join([*(event_line(e) for e in trace.events), *summary_lines(trace)])


def _table(rows: Sequence[tuple[Any, ...]], other: Sequence[tuple[Any, ...]]) -> str:
    lines = []
    for k in range(max(len(rows), len(other))):
        a = rows[k] if k < len(rows) else "—"
        b = other[k] if k < len(other) else "—"
        mark = "  " if a == b else "!!"
        lines.append(f"{mark} {k + 1:3d}  expected {a!s:<32} got {b}")
    return "\n".join(lines)


def _compare(
    what: str, expected: Sequence[tuple[Any, ...]], actual: Sequence[tuple[Any, ...]], trace: Trace
) -> None:
    expected = [tuple(e) for e in expected]
    if list(expected) == list(actual):
        return
    first = next((k for k, (a, b) in enumerate(zip(expected, actual, strict=False)) if a != b), None)
    where = (
        f"first difference at event {first + 1}"
        if first is not None
        else (f"expected {len(expected)} events, got {len(actual)}")
    )
    raise AssertionError(
        f"{what} differ ({where}):\n{_table(expected, actual)}\n\nthe run:\n{format_trace(trace)}"
    )


def assert_decisions(trace: Trace, expected: Sequence[tuple[int, str, int | None]]) -> None:
    """Assert the run's ``(step, decision, goto)`` sequence, event by event.

    Raises:
        AssertionError: with a side-by-side table marking the differing events, and the whole trace.
    """
    _compare("decisions", expected, trace.decisions(), trace)


def assert_events(trace: Trace, expected: Sequence[tuple[int, int, str, str, int | None]]) -> None:
    """Assert the run's ``(step, execution, outcome, decision, goto)`` sequence, event by event."""
    actual = [(e.step, e.execution, e.outcome, e.decision, e.goto) for e in trace.events]
    _compare("events", expected, actual, trace)


def assert_path(trace: Trace, expected: Sequence[int]) -> None:
    """Assert the steps executed, in order."""
    _compare("paths", [(s,) for s in expected], [(s,) for s in trace.path()], trace)


def assert_result(
    trace: Trace, result: str, reason: str | None = None, *, ap: float | None = None, goal: bool | None = None
) -> None:
    """Assert the run's result and reason (and AP and goal, when given)."""
    problems = []
    if trace.result != result or trace.reason != reason:
        problems.append(
            f"expected result {result} (reason {reason}), got {trace.result} (reason {trace.reason})"
        )
    if ap is not None and abs(trace.ap - ap) > 1e-9:
        problems.append(f"expected AP {ap:.3f}, got {trace.ap:.3f} ({trace.completed}/{trace.steps})")
    if goal is not None and trace.goal is not goal:
        problems.append(f"expected goal {goal}, got {trace.goal}")
    if problems:
        raise AssertionError("\n".join(problems) + f"\n\nthe run:\n{format_trace(trace)}")
