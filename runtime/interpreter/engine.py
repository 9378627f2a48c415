"""The interpreter: runs a checked :class:`~lilo_dsl.plan.Plan` step by step over a :class:`Backend`
and owns the recovery rules of LANGUAGE.md §5 (retry, backtrack, skip, exhaustion, fallback, group
restart, budget), then the goal repair that extends them (docs/interpreter.md, *Goal repair*). Each step
execution is perceive → reach → interact → verify and emits one event.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from lilo_dsl import ast
from lilo_dsl.fmt import format_cond
from lilo_dsl.plan import Check, Plan, PlanStep

from .inject import FailureSchedule
from .protocols import Backend, FailureKind, Outcome, Phase, World, WorldError
from .structure import AltFrame, Structure
from .trace import Conjunct, Decision, Event, EventOutcome, Reason, Trace, completed_steps

Listener = Callable[[Event], None]
Clock = Callable[[], float]

REPAIR_ROUNDS = 2
"""Rounds of goal repair after a path that succeeded. The second round catches an atom that the first
round's own motions undid (a re-placed object knocking a neighbour); a third would re-run the same
steps against the same accident."""


AT_REST_FALSE = frozenset({"holding", "lifted"})
"""Predicates of the hand that no world at rest satisfies (the goal is judged with the hand open and
empty): no repair can make them hold, so none is tried."""


@dataclass(frozen=True)
class _Next:
    decision: Decision
    goto: int | None
    note: str = ""


class Interpreter:
    """Runs one plan over one backend; :meth:`run` may be called again for another seeded run.

    Args:
        plan: the checked plan.
        backend: the world, reacher and skill executor.
        inject: injected failures, if any.
        clock: seconds, monotonic; the time budget and event times read it.
        listeners: called with each event as it happens (text trace, trace file).
        world_name: the kind of world, recorded in the trace.
        repair: whether a path that succeeded with its goal false repairs the goal (docs/interpreter.md,
            *Goal repair*); the ``no-repair`` and ``no-recovery`` ablations turn it off.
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
        repair: bool = True,
    ) -> None:
        self.plan = plan
        self.backend = backend
        self.inject = inject
        self.clock = clock
        self.listeners = tuple(listeners)
        self.world_name = world_name
        self.repair = repair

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
        self.rounds = 0  # goal repair rounds begun
        self.segments: list[tuple[int, ...]] = []  # repair segments left, the running one first
        self.repaired = False  # whether a segment of this repair round ran to its end
        self.rested = False  # whether the world came to rest after the last execution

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
        while current is not None:
            why = self.over_budget()
            if why is not None:
                # A goal repair past the budget stops there; the path had already succeeded.
                if self.rounds:
                    return self.finish(None, f"goal repair stopped: {why}")
                return self.finish("budget", why)
            step = self.plan.step(current)
            self.reached = max(self.reached, current)
            self.executions[current] += 1
            started = self.i.clock()
            released: str | None = None
            repairing = self.rounds > 0
            self.phase = None
            try:
                released = self.reconcile_hand(step)
                held_before = self.world.holding()
                outcome = self.execute(step)
                if repairing:
                    nxt = self.repair_succeeded(step, held_before) if outcome.ok else self.repair_failed(step)
                else:
                    nxt = self.succeeded(step, held_before) if outcome.ok else self.failed(step)
                    if nxt.decision == "done":
                        nxt = self.next_round(nxt)
            except WorldError as e:
                self.emit(
                    step,
                    "failure",
                    _Next("abort", None),
                    started,
                    released,
                    Outcome.fail(FailureKind.WORLD, str(e), self.phase),
                    repairing,
                )
                return self.finish("world", f"the world broke: {e}")
            kind: EventOutcome = (
                "success" if outcome.ok else "skipped" if nxt.decision == "skip" else "failure"
            )
            self.emit(step, kind, nxt, started, released, outcome, repairing)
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

    def over_budget(self) -> str | None:
        """Why the next execution would go past the budget (rule 5), or None."""
        budget = self.plan.budget
        if len(self.events) >= budget.attempts:
            return f"the budget of {budget.attempts} step executions is used up"
        if budget.time_s is not None and self.i.clock() - self.t0 >= budget.time_s:
            return f"the time budget of {budget.time_s:g} s is used up"
        return None

    def reconcile_hand(self, step: PlanStep) -> str | None:
        """Release an object the step does not expect in the hand (after a backtrack, fallback, restart)."""
        held = self.world.holding()
        if held is not None and held != step.hand_before:
            self.world.release()
            return held
        return None

    def execute(self, step: PlanStep) -> Outcome:
        """Perceive → reach → interact → verify; the first failing phase answers. An outcome says
        what the reach did beyond its usual course (its ``note``: another approach variant, a retreat
        to a free start): a success as its message, a later phase's failure after its own."""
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
            return _noted(
                Outcome.fail(
                    FailureKind.INJECTED,
                    f"injected failure of execution {self.executions[step.index]}",
                    "interact",
                ),
                note,
            )
        for name in step.objects:
            self.world.mark(name)
        done = self.i.backend.executor.run(self.world, step)
        if not done.ok:
            return _noted(_in_phase(done, "interact"), note)
        self.phase = "verify"
        for check in step.success:
            problem = verify(self.world, check)
            if problem is not None:
                return _noted(Outcome.fail(FailureKind.CHECK_FAILED, problem, "verify"), note)
        self.phase = None
        return Outcome.success(message=note)

    def succeeded(self, step: PlanStep, held_before: str | None) -> _Next:
        """Remember the step that put an object in the hand; go on along the chain."""
        self.remember_holder(step, held_before)
        goto = self.structure.after(step.index)
        return _Next("next", goto) if goto is not None else _Next("done", None)

    def remember_holder(self, step: PlanStep, held_before: str | None) -> None:
        held = self.world.holding()
        if held is not None and held != held_before:
            self.holder[held] = step.index

    # goal repair (docs/interpreter.md) -------------------------------------------------------------
    def path(self) -> list[int]:
        """The steps of the chain as its alternatives now stand, in order: after a run's path
        succeeded, the steps it went through."""
        out: list[int] = []
        step = self.structure.first()
        while step is not None and len(out) < len(self.plan.steps):
            out.append(step)
            step = self.structure.after(step)
        return out

    def repair_segments(self) -> tuple[list[tuple[int, ...]], list[str]]:
        """The steps that re-establish the goal's false atoms, and those atoms.

        An atom qualifies when it is not under ``not`` nor one of :data:`AT_REST_FALSE`, the last step
        of the path whose success check is that atom succeeded, and no later step of the path changes
        any of the atom's objects (:func:`_changes`): then a side effect undid it, not the program. Its
        segment is that step, from the step that put its held object in the hand when it needs one (a
        place: from its pick). Of a false ``or``, the first atom that qualifies; segments run in path
        order.
        """
        assert self.plan.goal is not None
        path = self.path()
        parts = self.plan.goal.operands if isinstance(self.plan.goal, ast.And) else (self.plan.goal,)
        found: dict[tuple[int, ...], str] = {}
        for part in parts:
            if holds(self.world, part):
                continue
            for atom in _atoms(part, negated=False):
                if atom.predicate.name in AT_REST_FALSE:
                    continue
                seg = self.segment_for(atom, path)
                if seg is None or holds(self.world, atom):
                    continue
                found.setdefault(seg, format_cond(atom))
                if isinstance(part, ast.Or):
                    break
        order = sorted(found, key=lambda seg: path.index(seg[0]))
        return order, [found[seg] for seg in order]

    def segment_for(self, atom: ast.Atom, path: list[int]) -> tuple[int, ...] | None:
        key = (atom.predicate.name, tuple(a.name for a in atom.args))
        last = next(
            (
                pos
                for pos in range(len(path) - 1, -1, -1)
                if any((c.predicate, c.args) == key for c in self.plan.step(path[pos]).success)
            ),
            None,
        )
        if last is None:
            return None
        if any(_changes(self.plan.step(s), key[1]) for s in path[last + 1 :]):
            return None
        step = self.plan.step(path[last])
        if step.needs_held is None:
            return (step.index,)
        start = self.holder.get(step.needs_held, step.backtrack_to)
        if start is None or start not in path[:last]:
            return None
        # A target the path worked with the hand empty before the pick and again after the place (a
        # drawer opened, then closed) is worked again around them: a place into the closed drawer
        # would meet the drawer's front.
        around = [o for o in key[1][1:] if o != step.needs_held]
        first = path.index(start)
        before = next((s for s in reversed(path[:first]) if _works(self.plan.step(s), around)), None)
        after = next((s for s in path[last + 1 :] if _works(self.plan.step(s), around)), None)
        if before is not None and after is not None:
            return (before, start, step.index, after)
        return (start, step.index)

    def next_round(self, done: _Next) -> _Next:
        """After the path or a repair round: begin another round when the goal is false and some of
        it can be repaired (at most :data:`REPAIR_ROUNDS`, and none after a round whose every segment
        was skipped: it would meet the same state); else ``done``."""
        if not self.i.repair or self.plan.goal is None or self.skipped or self.rounds >= REPAIR_ROUNDS:
            return done
        if self.rounds and not self.repaired:
            return done
        self.world.come_to_rest()
        self.rested = True
        if holds(self.world, self.plan.goal):
            return done
        segments, atoms = self.repair_segments()
        if not segments:
            return done
        self.rounds += 1
        self.rested = False
        self.repaired = False
        self.segments = segments
        self.reset_failures(segments[0])
        steps = "; ".join(", ".join(str(s) for s in seg) for seg in segments)
        verb = "holds" if len(atoms) == 1 else "hold"
        listed = ", ".join(f"`{a}`" for a in atoms)
        note = f"goal repair {self.rounds}: {listed} no longer {verb}; re-running {steps}"
        return _Next(done.decision if done.decision != "done" else "next", segments[0][0], note)

    def reset_failures(self, segment: tuple[int, ...]) -> None:
        for s in segment:
            self.failures[s] = 0

    def segment_over(self, decision: Decision) -> _Next:
        """The running segment is over (its last step succeeded, or one was skipped): the next
        segment, another round, or the end of the run."""
        self.segments.pop(0)
        self.repaired = self.repaired or decision == "next"
        if self.segments:
            self.reset_failures(self.segments[0])
            return _Next(decision, self.segments[0][0])
        end = self.next_round(_Next(decision, None))
        return _Next("done", None) if end.goto is None and decision == "next" else end

    def repair_succeeded(self, step: PlanStep, held_before: str | None) -> _Next:
        self.remember_holder(step, held_before)
        segment = self.segments[0]
        pos = segment.index(step.index)
        if pos + 1 < len(segment):
            return _Next("next", segment[pos + 1])
        return self.segment_over("next")

    def repair_failed(self, step: PlanStep) -> _Next:
        """In repair, a step recovers as on the path, within its segment; one that runs out of
        retries (or whose ``on_fail`` is ``skip`` or ``fail``) is skipped: the repair goes on."""
        self.failures[step.index] += 1
        if self.failures[step.index] > step.retries or step.on_fail in ("skip", "fail"):
            return self.segment_over("skip")
        nxt = self.recover(step)
        return nxt if nxt.goto in self.segments[0] else _Next("retry", step.index)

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
        repairing: bool = False,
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
            message="; ".join(m for m in (nxt.note, outcome.message) if m),
            released=released,
            repair=repairing,
            index=len(self.events) + 1,
            started_s=started - self.t0,
            duration_s=now - started,
        )
        self.events.append(event)
        for listener in self.i.listeners:
            listener(event)

    def finish(self, reason: Reason | None, message: str) -> Trace:
        goal: bool | None = None
        conjuncts: tuple[Conjunct, ...] | None = None
        if self.plan.goal is not None:
            try:
                # The goal is a statement about the world the robot leaves: nothing in the hand, at rest.
                if not self.rested:
                    self.world.come_to_rest()
                goal = holds(self.world, self.plan.goal)
                conjuncts = goal_conjuncts(self.world, self.plan.goal)
            except WorldError:
                goal, conjuncts = False, None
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
            goal_conjuncts=conjuncts,
        )


def _changes(step: PlanStep, objects: tuple[str, ...]) -> bool:
    """Whether a step changes an atom over ``objects`` by intent: it moves one of them in the hand (a
    pick or a place of it), or, with the hand empty throughout, works the atom's first object (an
    open or close of the drawer in ``closed(drawer)``; not of the drawer in ``left_of(x, drawer)``,
    whose place a close does not move)."""
    held = {o for o in (step.hand_before, step.hand_after) if o is not None}
    if held:
        return bool(held & set(objects))
    return _works(step, list(objects[:1]))


def _works(step: PlanStep, objects: list[str]) -> bool:
    """Whether a step works one of ``objects`` with the hand empty throughout (an open or a close)."""
    return step.hand_before is None and step.hand_after is None and any(o in step.objects for o in objects)


def _in_phase(outcome: Outcome, phase: Phase) -> Outcome:
    return (
        outcome if outcome.phase is not None else Outcome(outcome.ok, outcome.failure, outcome.message, phase)
    )


def _noted(outcome: Outcome, note: str) -> Outcome:
    """``outcome`` with the reach's ``note`` (when there is one) after its message."""
    if not note:
        return outcome
    return Outcome(outcome.ok, outcome.failure, f"{outcome.message} (after {note})", outcome.phase)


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


def goal_conjuncts(world: World, cond: ast.Cond) -> tuple[Conjunct, ...]:
    """The top-level conjuncts of ``cond`` (itself when it is no conjunction), each with its value and
    the value of every atom in it."""
    parts = cond.operands if isinstance(cond, ast.And) else (cond,)
    return tuple(
        Conjunct(
            format_cond(part),
            holds(world, part),
            tuple((format_cond(a), holds(world, a)) for a in _atoms(part)),
        )
        for part in parts
    )


def _atoms(cond: ast.Cond, *, negated: bool = True) -> list[ast.Atom]:
    """The atoms of ``cond`` in order; without those under a ``not`` when ``negated`` is false."""
    if isinstance(cond, ast.Atom):
        return [cond]
    if isinstance(cond, ast.Not):
        return _atoms(cond.operand, negated=negated) if negated else []
    return [a for c in cond.operands for a in _atoms(c, negated=negated)]


def holds(world: World, cond: ast.Cond) -> bool:
    """Whether a goal condition holds in ``world`` now."""
    if isinstance(cond, ast.Atom):
        return world.evaluate(cond.predicate.name, tuple(a.name for a in cond.args))
    if isinstance(cond, ast.Not):
        return not holds(world, cond.operand)
    if isinstance(cond, ast.And):
        return all(holds(world, c) for c in cond.operands)
    return any(holds(world, c) for c in cond.operands)
