"""The interpreter: runs a checked :class:`~lilo_dsl.plan.Plan` step by step over a :class:`Backend`
and owns the recovery rules of LANGUAGE.md §5 (retry, backtrack, skip, exhaustion, fallback, group
restart, budget). Each step execution is perceive → reach → interact → verify and emits one event.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from lilo_dsl import ast
from lilo_dsl.plan import Check, Plan, PlanStep

from .inject import FailureSchedule
from .protocols import Backend, FailureKind, Outcome, Phase, World, WorldError
from .structure import AltFrame, Structure
from .trace import Decision, Event, EventOutcome, Reason, Trace, completed_steps

Listener = Callable[[Event], None]
Clock = Callable[[], float]


@dataclass(frozen=True)
class _Next:
    decision: Decision
    goto: int | None


class Interpreter:
    """Runs one plan over one backend; :meth:`run` may be called again for another seeded run.

    Args:
        plan: the checked plan.
        backend: the world, reacher and skill executor.
        inject: injected failures, if any.
        clock: seconds, monotonic; the time budget and event times read it.
        listeners: called with each event as it happens (text trace, trace file).
        world_name: the kind of world, recorded in the trace.
    """

    def __init__(
        self,
        plan: Plan,
        backend: Backend,
        *,
        inject: FailureSchedule | None = None,
        clock: Clock = time.monotonic,
        listeners: Sequence[Listener] = (),
        world_name: str | None = None,
    ) -> None:
        self.plan = plan
        self.backend = backend
        self.inject = inject
        self.clock = clock
        self.listeners = tuple(listeners)
        self.world_name = world_name

    def run(self, seed: int = 0) -> Trace:
        """Reset the world with ``seed`` and run the plan to its end; never raises for a broken world."""
        return _Run(self, seed).go()


class _Run:
    """The state of one run: failure and execution counts, who holds what, and the events so far."""

    def __init__(self, interp: Interpreter, seed: int) -> None:
        self.i = interp
        self.plan = interp.plan
        self.world: World = interp.backend.world
        self.seed = seed
        self.structure = Structure(self.plan)
        self.failures = {s.index: 0 for s in self.plan.steps}
        self.executions = {s.index: 0 for s in self.plan.steps}
        self.holder: dict[str, int] = {}
        self.skipped: set[int] = set()
        self.reached = 0
        self.events: list[Event] = []
        self.phase: Phase | None = None
        self.t0 = 0.0

    def go(self) -> Trace:
        """Run from the first step until done, abort, the budget, or a broken world."""
        self.t0 = self.i.clock()
        if self.i.inject is not None:
            self.i.inject.reset()
        try:
            self.world.reset(self.seed)
        except WorldError as e:
            return self.finish("world", f"the world broke at reset: {e}")
        current = self.structure.first()
        budget = self.plan.budget
        while current is not None:
            if len(self.events) >= budget.attempts:
                return self.finish("budget", f"the budget of {budget.attempts} step executions is used up")
            if budget.time_s is not None and self.i.clock() - self.t0 >= budget.time_s:
                return self.finish("budget", f"the time budget of {budget.time_s:g} s is used up")
            step = self.plan.step(current)
            self.reached = max(self.reached, current)
            self.executions[current] += 1
            started = self.i.clock()
            released: str | None = None
            self.phase = None
            try:
                released = self.reconcile_hand(step)
                held_before = self.world.holding()
                outcome = self.execute(step)
                nxt = self.succeeded(step, held_before) if outcome.ok else self.failed(step)
            except WorldError as e:
                self.emit(
                    step,
                    "failure",
                    _Next("abort", None),
                    started,
                    released,
                    Outcome.fail(FailureKind.WORLD, str(e), self.phase),
                )
                return self.finish("world", f"the world broke: {e}")
            kind: EventOutcome = (
                "success" if outcome.ok else "skipped" if nxt.decision == "skip" else "failure"
            )
            self.emit(step, kind, nxt, started, released, outcome)
            if nxt.decision == "abort":
                return self.finish("exhausted", f"step {step.index} `{step.text}` is exhausted")
            if nxt.decision == "next" and nxt.goto is not None:
                self.reached = max(self.reached, nxt.goto)
            current = nxt.goto
        if self.skipped:
            listed = ", ".join(str(s) for s in sorted(self.skipped))
            return self.finish(
                "skipped", f"the run went on past skipped step{'s' if len(self.skipped) > 1 else ''} {listed}"
            )
        return self.finish(None, "")

    def reconcile_hand(self, step: PlanStep) -> str | None:
        """Release an object the step does not expect in the hand (after a backtrack, fallback, restart)."""
        held = self.world.holding()
        if held is not None and held != step.hand_before:
            self.world.release()
            return held
        return None

    def execute(self, step: PlanStep) -> Outcome:
        """Perceive → reach → interact → verify; the first failing phase answers. A success says
        what a phase did beyond its usual course (its ``note``: another approach variant)."""
        injected = self.i.inject is not None and self.i.inject.fails(step.index, self.executions[step.index])
        note = ""
        if step.reference is not None:
            self.phase = "perceive"
            pose = self.world.perceive(step.reference)
            if isinstance(pose, Outcome):
                return _in_phase(pose, "perceive")
            self.phase = "reach"
            reached = self.i.backend.reacher.reach(self.world, pose, step)
            if not reached.ok:
                return _in_phase(reached, "reach")
            note = reached.note
        self.phase = "interact"
        if injected:
            return Outcome.fail(
                FailureKind.INJECTED,
                f"injected failure of execution {self.executions[step.index]}",
                "interact",
            )
        for name in step.objects:
            self.world.mark(name)
        done = self.i.backend.executor.run(self.world, step)
        if not done.ok:
            return _in_phase(done, "interact")
        self.phase = "verify"
        for check in step.success:
            problem = verify(self.world, check)
            if problem is not None:
                return Outcome.fail(FailureKind.CHECK_FAILED, problem, "verify")
        self.phase = None
        return Outcome.success(message=note)

    def succeeded(self, step: PlanStep, held_before: str | None) -> _Next:
        """Remember the step that put an object in the hand; go on along the chain."""
        held = self.world.holding()
        if held is not None and held != held_before:
            self.holder[held] = step.index
        goto = self.structure.after(step.index)
        return _Next("next", goto) if goto is not None else _Next("done", None)

    def failed(self, step: PlanStep) -> _Next:
        """Rules 1–2 of LANGUAGE.md §5: count the failure, then exhaust or act on ``on_fail``."""
        self.failures[step.index] += 1
        if self.failures[step.index] > step.retries or step.on_fail == "fail":
            return self.exhausted(step)
        if step.on_fail == "retry":
            return _Next("retry", step.index)
        if step.on_fail == "skip":
            self.skipped.add(step.index)
            return _Next("skip", self.structure.after(step.index))
        if step.on_fail == "backtrack":
            group = self.structure.innermost_group(step.index)
            if group is not None:
                return _Next("backtrack", self.structure.first(group))
        return self.recover(step)

    def recover(self, step: PlanStep) -> _Next:
        """Back to the step that put the needed object in the hand on this run's path, else retry."""
        if step.needs_held is not None:
            target = self.holder.get(step.needs_held, step.backtrack_to)
            if target is not None:
                return _Next("backtrack", target)
        return _Next("retry", step.index)

    def exhausted(self, step: PlanStep) -> _Next:
        """Rule 4: the innermost alternative with a later choice or group with restarts left, else abort."""
        for frame in self.structure.frames(step.index):
            if isinstance(frame, AltFrame):
                goto = self.structure.fall_back(frame)
                if goto is not None:
                    return _Next("fallback", goto)
            else:
                goto = self.structure.restart(frame.node)
                if goto is not None:
                    for s in self.structure.group_steps[frame.node.id]:
                        self.failures[s] = 0
                    return _Next("restart", goto)
        return _Next("abort", None)

    def emit(
        self,
        step: PlanStep,
        kind: EventOutcome,
        nxt: _Next,
        started: float,
        released: str | None,
        outcome: Outcome,
    ) -> None:
        now = self.i.clock()
        event = Event(
            step=step.index,
            call=step.text,
            execution=self.executions[step.index],
            outcome=kind,
            decision=nxt.decision,
            goto=nxt.goto,
            file=self.plan.file,
            line=step.span.line,
            column=step.span.column,
            phase=None if outcome.ok else outcome.phase,
            failure=outcome.failure.value if outcome.failure is not None else None,
            message=outcome.message,
            released=released,
            index=len(self.events) + 1,
            started_s=started - self.t0,
            duration_s=now - started,
        )
        self.events.append(event)
        for listener in self.i.listeners:
            listener(event)

    def finish(self, reason: Reason | None, message: str) -> Trace:
        goal: bool | None = None
        if self.plan.goal is not None:
            try:
                # The goal is a statement about the world the robot leaves: nothing in the hand, at rest.
                self.world.come_to_rest()
                goal = holds(self.world, self.plan.goal)
            except WorldError:
                goal = False
        n = len(self.plan.steps)
        return Trace(
            result="success" if reason is None else "failure",
            reason=reason,
            steps=n,
            completed=completed_steps(n, reason is None, self.reached, self.skipped),
            goal=goal,
            events=tuple(self.events),
            message=message,
            file=self.plan.file,
            task=self.plan.task,
            seed=self.seed,
            duration_s=self.i.clock() - self.t0,
            world=self.i.world_name,
        )


def _in_phase(outcome: Outcome, phase: Phase) -> Outcome:
    return (
        outcome if outcome.phase is not None else Outcome(outcome.ok, outcome.failure, outcome.message, phase)
    )


def verify(world: World, check: Check) -> str | None:
    """Evaluate one success check; None when it holds, else what failed.

    ``min_rise_m`` is judged on the first argument's rise over its mark (for ``lifted`` it replaces the
    world's own threshold); ``settled`` also needs ``settled(first argument)``.
    """
    args = ", ".join(check.args)
    obj = check.args[0] if check.args else ""
    if check.min_rise_m is not None:
        rise = world.rise_m(obj)
        if rise < check.min_rise_m:
            return f"`lifted({obj})`: rose {rise * 100:.1f} cm, needs {check.min_rise_m * 100:g} cm"
    if not (check.predicate == "lifted" and check.min_rise_m is not None) and not world.evaluate(
        check.predicate, check.args
    ):
        return f"`{check.predicate}({args})` does not hold"
    if check.settled and not world.evaluate("settled", (obj,)):
        return f"`{check.predicate}({args})` holds but `{obj}` has not settled"
    return None


def holds(world: World, cond: ast.Cond) -> bool:
    """Whether a goal condition holds in ``world`` now."""
    if isinstance(cond, ast.Atom):
        return world.evaluate(cond.predicate.name, tuple(a.name for a in cond.args))
    if isinstance(cond, ast.Not):
        return not holds(world, cond.operand)
    if isinstance(cond, ast.And):
        return all(holds(world, c) for c in cond.operands)
    return any(holds(world, c) for c in cond.operands)
