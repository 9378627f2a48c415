"""Ways to show a run: one readable text line per event with the step's ``file:line:col``, a summary,
and the JSON-lines trace file written and flushed event by event."""

from __future__ import annotations

import json
from pathlib import Path
from types import TracebackType
from typing import IO, Any

from .trace import Event, Trace

_ARROW = {
    "next": "next step {goto}",
    "done": "done",
    "retry": "retry step {goto}",
    "backtrack": "backtrack to step {goto}",
    "skip": "skip to step {goto}",
    "fallback": "fall back to step {goto}",
    "restart": "restart at step {goto}",
    "abort": "abort",
}


def event_line(event: Event) -> str:
    """``tasks/t.lilo:3:4  step 6 place(a, b)  exec 1  failure [injected]  -> backtrack to step 5``."""
    where = f"{event.file}:{event.line}:{event.column}"
    outcome = event.outcome if event.failure is None else f"{event.outcome} [{event.failure}]"
    arrow = (
        "skip, no step left" if event.decision == "skip" and event.goto is None else _ARROW[event.decision]
    )
    released = f" (after releasing {event.released})" if event.released else ""
    repair = " (goal repair)" if event.repair else ""
    line = (
        f"{where}  step {event.step} {event.call}  exec {event.execution}{repair}{released}  {outcome}"
        f"  -> {arrow.format(goto=event.goto)}"
    )
    # The start of a goal repair says which atoms no longer hold and which steps run again.
    return line + f"  ({event.message})" if event.message.startswith("goal repair") else line


def summary_lines(trace: Trace) -> list[str]:
    """The closing lines of a text trace: result and reason, SR, AP, goal, executions and time."""
    goal = "none" if trace.goal is None else "holds" if trace.goal else "does not hold"
    head = trace.result if trace.reason is None else f"{trace.result} ({trace.reason}: {trace.message})"
    lines = [
        f"result: {head}",
        f"SR {trace.sr}  AP {trace.ap:.3f} ({trace.completed}/{trace.steps})  goal {goal}"
        f"  executions {trace.executions}  time {trace.duration_s:.3f} s",
    ]
    false = [c.text for c in trace.goal_conjuncts or () if not c.value]
    if false:
        lines.append(f"goal: does not hold: {'; '.join(false)}")
    lines.append(
        "task: success"
        if trace.task_success
        else "task: failed (the goal does not hold at the end)"
        if trace.sr
        else "task: failed"
    )
    return lines


class TextTrace:
    """Writes :func:`event_line` for each event to a stream as it happens, optionally after the
    run's elapsed time at the end of the execution (for embodied runs, where steps take seconds)."""

    def __init__(self, stream: IO[str], *, elapsed: bool = False) -> None:
        self.stream = stream
        self.elapsed = elapsed

    def __call__(self, event: Event) -> None:
        line = event_line(event)
        if self.elapsed:
            line = f"[{event.started_s + event.duration_s:7.1f} s] {line}"
        print(line, file=self.stream, flush=True)


class TraceFile:
    """The ``--trace`` file: one JSON object per line per event, flushed as written, then a summary.

    A run killed midway leaves every event written before the kill. Use as a context manager.
    """

    def __init__(self, path: Path) -> None:
        self.path = path
        self._f: IO[str] | None = None

    def __enter__(self) -> TraceFile:
        self._f = self.path.open("w", encoding="utf-8", buffering=1)
        return self

    def __exit__(
        self, exc: type[BaseException] | None, val: BaseException | None, tb: TracebackType | None
    ) -> None:
        if self._f is not None:
            self._f.close()
            self._f = None

    def write(self, record: dict[str, Any]) -> None:
        """Write one line and flush it."""
        if self._f is None:
            raise RuntimeError("TraceFile is not open")
        self._f.write(json.dumps(record, ensure_ascii=False) + "\n")
        self._f.flush()

    def __call__(self, event: Event) -> None:
        self.write(event.record())

    def finish(self, trace: Trace) -> None:
        """Write the summary line."""
        self.write(trace.summary())
