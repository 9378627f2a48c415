"""The progress of a bench run: a line per finished episode above a bar of finished, running and
broken episodes and the rate."""

from __future__ import annotations

import time
from collections.abc import Callable
from types import TracebackType

from rich.console import Console
from rich.progress import BarColumn, Progress, ProgressColumn, Task, TimeElapsedColumn
from rich.text import Text

from .results import Record


def outcome(record: Record) -> str:
    """How a finished episode's line names its end: broken, success (every step and the goal), or failure
    and why (a step's reason, or ``the goal does not hold`` when every step succeeded but the goal is false).
    """
    if "error" in record:
        return f"broken ({record['error']}; left out of SR, rerun on resume)"
    if record.get("sr") and record.get("goal") is False:
        return "failure (the goal does not hold)"
    if record.get("sr"):
        return "success"
    return f"failure ({record.get('reason')})"


def episode_line(record: Record, finished: int, total: int) -> str:
    """One finished episode's progress line: its count, task, trial, :func:`outcome`, AP and wall time."""
    return (
        f"[{finished}/{total}] {record['task']} trial {record['trial']}: {outcome(record)},"
        f" AP {float(record['ap']):.2f}, {float(record.get('wall_s', 0)):.1f} s"
    )


class _Live(ProgressColumn):
    """A column read from a callable at each refresh (the backend's running count)."""

    def __init__(self, read: Callable[[], str]) -> None:
        super().__init__()
        self._read = read

    def render(self, task: Task) -> Text:
        return Text(self._read())


class BenchProgress:
    """Counts of a bench run and their display.

    ``finished`` counts every episode with a record, from this run or a run before (broken ones
    too); ``broken`` the episodes of this run that crashed or were lost (a rerun tries them again);
    ``running`` is read from the backend; the rate is this run's finished episodes per minute.
    """

    def __init__(
        self, total: int, already: int, running: Callable[[], int], console: Console | None = None
    ) -> None:
        self.total, self.finished, self.broken, self.new = total, already, 0, 0
        self._running = running
        self._start = time.monotonic()
        self.console = console or Console(highlight=False)
        self._bar = Progress(
            BarColumn(bar_width=16),
            _Live(self.summary),
            TimeElapsedColumn(),
            console=self.console,
            transient=False,
        )
        self._task = self._bar.add_task("bench", total=total, completed=already)

    def rate_per_min(self) -> float | None:
        """Episodes of this run finished per minute of wall time; None before the first."""
        elapsed = time.monotonic() - self._start
        return self.new / elapsed * 60.0 if self.new and elapsed > 0 else None

    def summary(self) -> str:
        """``12/40 finished · 2 running · 1 broken · 5.3/min``."""
        rate = self.rate_per_min()
        return (
            f"{self.finished}/{self.total} finished · {self._running()} running · {self.broken} broken"
            f" · {'–' if rate is None else f'{rate:.1f}'}/min"
        )

    def record(self, record: Record) -> None:
        """Count one finished episode and print its line above the bar."""
        self.finished += 1
        self.new += 1
        self.broken += "error" in record
        self.console.print(episode_line(record, self.finished, self.total), markup=False)
        self._bar.update(self._task, completed=self.finished)

    def __enter__(self) -> BenchProgress:
        self._bar.start()
        return self

    def __exit__(
        self, kind: type[BaseException] | None, error: BaseException | None, tb: TracebackType | None
    ) -> None:
        self._bar.stop()
