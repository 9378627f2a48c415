"""What a run leaves: one :class:`Event` per step execution and the :class:`Trace` with the run's result
and metrics (SR, AP and goal success, LANGUAGE.md §5), in the JSON shapes of LANGUAGE.md §6."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

Result = Literal["success", "failure"]
Reason = Literal["exhausted", "budget", "skipped", "world"]
EventOutcome = Literal["success", "failure", "skipped"]
Decision = Literal["next", "done", "retry", "backtrack", "skip", "fallback", "restart", "abort"]
DECISIONS: tuple[Decision, ...] = (
    "next",
    "done",
    "retry",
    "backtrack",
    "skip",
    "fallback",
    "restart",
    "abort",
)
FailureClass = Literal["perception", "reach", "policy", "verify"]
EVENT_KEYS = ("step", "call", "execution", "outcome", "decision", "goto")
"""The event fields of LANGUAGE.md §6; ``lilo run --json`` adds :data:`EVENT_EXTRA_KEYS`."""
EVENT_EXTRA_KEYS = ("failure_kind", "failure", "message")
"""What a failed execution's JSON event says beyond the contract: the kind of failure (the phase it
failed in: ``perception``, ``reach``, ``policy``, ``verify``), its cause and its message."""
FAILURE_CLASS: dict[str, FailureClass] = {
    "perceive": "perception",
    "reach": "reach",
    "interact": "policy",
    "verify": "verify",
}
"""The phase a step execution failed in → the kind of its failure."""


@dataclass(frozen=True)
class Event:
    """One step execution and the decision taken after it.

    Attributes:
        step: the step number, 1..N in source order.
        call: the call as written in the source.
        execution: executions of this step so far, this one included.
        outcome: ``success``, ``failure``, or ``skipped`` (failed, and ``on_fail=skip`` went on).
        decision: what the run did next (LANGUAGE.md §5).
        goto: the step the run went to, or None (``done``, ``abort``, a ``skip`` of the last step).
        file: the program's file name.
        line: 1-based line of the call.
        column: 1-based column of the call.
        phase: the phase that failed (``perceive``, ``reach``, ``interact``, ``verify``), None on success.
        failure: the failure kind's value, None on success.
        message: what happened, for people.
        released: the object released from the hand before this execution, if any.
        index: position of this execution in the run, from 1.
        started_s: seconds from the start of the run to the start of this execution.
        duration_s: seconds this execution took.
        repair: whether the execution was part of the goal repair after the path (docs/interpreter.md,
            *Goal repair*); in the trace file, not in ``--json``'s events.
    """

    step: int
    call: str
    execution: int
    outcome: EventOutcome
    decision: Decision
    goto: int | None
    file: str = "<input>"
    line: int = 0
    column: int = 0
    phase: str | None = None
    failure: str | None = None
    message: str = ""
    released: str | None = None
    index: int = 0
    started_s: float = 0.0
    duration_s: float = 0.0
    repair: bool = False

    @property
    def failure_kind(self) -> FailureClass | None:
        """The kind of failure (``perception``, ``reach``, ``policy``, ``verify``): the phase the execution
        failed in; None on success, or when a broken world ended it outside every phase."""
        return None if self.outcome == "success" or self.phase is None else FAILURE_CLASS.get(self.phase)

    def contract(self) -> dict[str, Any]:
        """The event as LANGUAGE.md §6 prints it (``step, call, execution, outcome, decision, goto``),
        then ``failure_kind``, ``failure`` and ``message`` (null, null and "" on success)."""
        return {k: getattr(self, k) for k in (*EVENT_KEYS, *EVENT_EXTRA_KEYS)}

    def record(self) -> dict[str, Any]:
        """Every field, for the trace file (``kind: "event"`` first, ``failure_kind`` last)."""
        fields = {k: getattr(self, k) for k in self.__dataclass_fields__}
        return {"kind": "event", **fields, "failure_kind": self.failure_kind}


@dataclass(frozen=True)
class Conjunct:
    """One conjunct of the goal at the end of a run, and its atoms.

    Attributes:
        text: the conjunct as the formatter writes it (``in(alphabet_soup_1, basket_1)``).
        value: whether it holds.
        atoms: each atom inside it (itself, for an atom) and whether it holds, in source order.
    """

    text: str
    value: bool
    atoms: tuple[tuple[str, bool], ...]

    def contract(self) -> dict[str, Any]:
        """``{"conjunct", "value", "atoms": [{"atom", "value"}]}``."""
        return {
            "conjunct": self.text,
            "value": self.value,
            "atoms": [{"atom": a, "value": v} for a, v in self.atoms],
        }


@dataclass(frozen=True)
class Trace:
    """A finished run: its events in order, its result and its metrics.

    Attributes:
        result: ``success`` when the chain ran to its end with no step skipped, else ``failure``.
        reason: why it failed (``exhausted``, ``budget``, ``skipped``, ``world``), None on success.
        steps: N, the number of steps of the program.
        completed: steps got through in order (see :func:`completed_steps`).
        goal: whether the task goal holds at the end, None when the program has none.
        events: one per step execution, in order.
        message: what ended a failed run, for people.
        file: the program's file name.
        task: the task id, if the program has one.
        seed: the seed of the run.
        duration_s: wall time of the run, seconds.
        world: the kind of world it ran in (``symbolic``, ``sim``), if known.
        goal_conjuncts: the goal's conjuncts at the end and their atoms; None without a goal, or when the
            world broke while evaluating it.
    """

    result: Result
    reason: Reason | None
    steps: int
    completed: int
    goal: bool | None
    events: tuple[Event, ...]
    message: str = ""
    file: str = "<input>"
    task: str | None = None
    seed: int = 0
    duration_s: float = 0.0
    world: str | None = None
    goal_conjuncts: tuple[Conjunct, ...] | None = None

    @property
    def task_success(self) -> bool:
        """LANGUAGE.md §5: SR = 1 and the goal does not evaluate false (what benchmarks count)."""
        return self.sr == 1 and self.goal is not False

    @property
    def sr(self) -> int:
        """Success rate of this run: 1 when the chain succeeded with every step in order, else 0."""
        return 1 if self.result == "success" else 0

    @property
    def ap(self) -> float:
        """Average progress: ``completed / steps`` (1.0 for a program without steps)."""
        return self.completed / self.steps if self.steps else 1.0

    @property
    def executions(self) -> int:
        """Step executions in the run."""
        return len(self.events)

    def decisions(self) -> list[tuple[int, Decision, int | None]]:
        """``(step, decision, goto)`` of every event, in order."""
        return [(e.step, e.decision, e.goto) for e in self.events]

    def path(self) -> list[int]:
        """The steps executed, in order."""
        return [e.step for e in self.events]

    def contract(self) -> dict[str, Any]:
        """The run as ``lilo run --json`` prints it: the keys of LANGUAGE.md §6 in its order, then
        ``task_success`` and ``goal_conjuncts`` before the events (docs/interpreter.md)."""
        conjuncts = None if self.goal_conjuncts is None else [c.contract() for c in self.goal_conjuncts]
        return {
            "result": self.result,
            "reason": self.reason,
            "steps": self.steps,
            "completed": self.completed,
            "sr": self.sr,
            "ap": self.ap,
            "goal": self.goal,
            "task_success": self.task_success,
            "goal_conjuncts": conjuncts,
            "events": [e.contract() for e in self.events],
        }

    def summary(self) -> dict[str, Any]:
        """The final line of a trace file: the contract's fields without events, plus run facts."""
        out = {k: v for k, v in self.contract().items() if k != "events"}
        return {
            "kind": "summary",
            **out,
            "executions": self.executions,
            "duration_s": self.duration_s,
            "message": self.message,
            "file": self.file,
            "task": self.task,
            "seed": self.seed,
            "world": self.world,
        }


def completed_steps(steps: int, success: bool, reached: int, skipped: set[int]) -> int:
    """The steps a run got through in order (LANGUAGE.md §5, AP).

    Args:
        steps: N.
        success: whether the run succeeded (then N).
        reached: the highest step the run reached: executed, or moved on to with ``next``.
        skipped: steps whose failure ``on_fail=skip`` went past; the lowest one stops the count.

    Returns:
        ``reached - 1``, capped at ``min(skipped) - 1``; N on success.
    """
    if success:
        return steps
    done = max(reached - 1, 0)
    if skipped:
        done = min(done, min(skipped) - 1)
    return done
