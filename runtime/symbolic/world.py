"""A world without physics for dry runs and spec tests: it tracks the hand, object heights and the
facts the skills establish (``in``, ``on``, ``open``, ``turned_on`` …), so success checks and goals
evaluate symbolically. Every skill succeeds when its hand precondition holds.

Its :class:`SymbolicExecutor` applies a skill's effect from the skill library: the hand rule (``pick``
holds, ``place`` empties) and the skill's success-check facts (``place`` asserts the relation).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np

from lilo_dsl.plan import Plan, PlanStep
from lilo_dsl.scene import Scene
from lilo_dsl.skills import Hand, SkillLibrary
from runtime.interpreter.protocols import Backend, FailureKind, FloatArray, Outcome, World

LIFT_M = 0.10
"""How far a picked object rises above its resting height, metres."""
SPATIAL = frozenset({"in", "on", "right_of", "left_of"})
COMPLEMENT = {"closed": "open", "turned_off": "turned_on"}
"""Predicates stored as the negation of another: a drawer is closed unless open, a switch off unless on."""
_GRID_M = 0.12


class ManualClock:
    """A clock that moves only when told: simulated seconds for budget tests and dry runs."""

    def __init__(self, start_s: float = 0.0) -> None:
        self.now_s = start_s

    def __call__(self) -> float:
        return self.now_s

    def advance(self, dt_s: float) -> None:
        """Move the clock on by ``dt_s`` seconds."""
        self.now_s += dt_s


class SymbolicWorld:
    """Objects on a grid on the table, a hand, and a set of facts.

    Args:
        objects: the object names (the scene's, or the program's when it has no scene).
        initial: facts true at reset, as ``(predicate, args)``.
    """

    def __init__(self, objects: Iterable[str], initial: Iterable[tuple[str, tuple[str, ...]]] = ()) -> None:
        self.objects = tuple(dict.fromkeys(objects))
        self.initial = tuple(initial)
        self.hand: str | None = None
        self.facts: set[tuple[str, tuple[str, ...]]] = set()
        self.xyz_m: dict[str, FloatArray] = {}
        self.marks_m: dict[str, float] = {}
        self.reset(0)

    def reset(self, seed: int) -> None:
        """Empty hand, every object resting at its grid cell, the initial facts (``seed`` is unused)."""
        self.hand = None
        self.facts = set()
        for predicate, args in self.initial:
            self.assert_fact(predicate, args)
        side = max(1, int(np.ceil(np.sqrt(len(self.objects)))))
        self.xyz_m = {
            name: np.array([0.35 + _GRID_M * (k // side), -0.3 + _GRID_M * (k % side), 0.0])
            for k, name in enumerate(self.objects)
        }
        self.marks_m = {name: 0.0 for name in self.objects}

    def perceive(self, name: str) -> FloatArray | Outcome:
        """The object's pose: its position, no rotation; unknown names are not perceived."""
        if name not in self.xyz_m:
            return Outcome.fail(
                FailureKind.NOT_PERCEIVED, f"no object `{name}` in the symbolic world", "perceive"
            )
        T = np.eye(4)
        T[:3, 3] = self.xyz_m[name]
        return T

    def holding(self) -> str | None:
        """The object in the hand."""
        return self.hand

    def release(self) -> None:
        """Drop the held object back to the table where it is."""
        if self.hand is not None:
            self.xyz_m[self.hand][2] = 0.0
            self.hand = None

    def come_to_rest(self) -> None:
        """Drop the held object back to the table (nothing else moves here)."""
        self.release()

    def mark(self, name: str) -> None:
        """Remember the object's height."""
        if name in self.xyz_m:
            self.marks_m[name] = float(self.xyz_m[name][2])

    def rise_m(self, name: str) -> float:
        """Height over the mark, metres."""
        return float(self.xyz_m[name][2]) - self.marks_m.get(name, 0.0)

    def evaluate(self, predicate: str, args: Sequence[str]) -> bool:
        """``holding``, ``lifted`` and ``settled`` from the hand and heights; the rest from the facts."""
        args = tuple(args)
        if predicate == "holding":
            return self.hand == args[0]
        if predicate == "lifted":
            return args[0] in self.xyz_m and float(self.xyz_m[args[0]][2]) > 0.0
        if predicate == "settled":
            return self.hand != args[0]
        if predicate in COMPLEMENT:
            return (COMPLEMENT[predicate], args) not in self.facts
        return (predicate, args) in self.facts

    def assert_fact(self, predicate: str, args: Sequence[str]) -> None:
        """Make a fact true: an object's relation replaces its other relations; ``closed`` clears ``open``."""
        args = tuple(args)
        if predicate in COMPLEMENT:
            self.facts.discard((COMPLEMENT[predicate], args))
            return
        for p, a in COMPLEMENT.items():
            if predicate == a:
                self.facts.discard((p, args))
        if predicate in SPATIAL:
            self.facts = {f for f in self.facts if not (f[0] in SPATIAL and f[1][:1] == args[:1])}
        self.facts.add((predicate, args))

    def grasp(self, name: str) -> None:
        """Put ``name`` in the hand, lifted off whatever it stood in or on."""
        self.facts = {f for f in self.facts if not (f[0] in SPATIAL and f[1][:1] == (name,))}
        self.hand = name
        self.xyz_m[name][2] = float(self.xyz_m[name][2]) + LIFT_M

    def put(self, name: str, target: str | None) -> None:
        """Let go of ``name`` at ``target``'s position (or where it is)."""
        if target is not None and target in self.xyz_m:
            self.xyz_m[name][:2] = self.xyz_m[target][:2]
        self.xyz_m[name][2] = 0.0
        if self.hand == name:
            self.hand = None


class SymbolicReacher:
    """Every approach pose is reachable; the perceived pose is checked for shape and finiteness."""

    def reach(self, world: World, T_world_obj: FloatArray, step: PlanStep) -> Outcome:
        """Succeed at once (a non-finite or mis-shaped pose is a bug and raises ``ValueError``)."""
        if T_world_obj.shape != (4, 4) or not np.all(np.isfinite(T_world_obj)):
            raise ValueError(
                f"step {step.index}: the pose of `{step.reference}` is not a finite (4, 4) matrix"
            )
        return Outcome.success("reach")


class SymbolicExecutor:
    """Applies each skill's effect from the library when its hand precondition holds.

    Args:
        library: the skill library (hand rules).
        clock: a :class:`ManualClock` advanced by ``seconds_per_step`` per skill, if given.
        seconds_per_step: simulated duration of one skill; past a step's ``timeout`` it times out.
    """

    def __init__(
        self, library: SkillLibrary, clock: ManualClock | None = None, seconds_per_step: float = 0.0
    ) -> None:
        self.library = library
        self.clock = clock
        self.seconds_per_step = seconds_per_step

    def run(self, world: World, step: PlanStep) -> Outcome:
        """Check the hand rule, then hold / empty the hand and assert the success-check facts."""
        if not isinstance(world, SymbolicWorld):
            raise TypeError(f"SymbolicExecutor needs a SymbolicWorld, not {type(world).__name__}")
        if step.timeout_s is not None and self.seconds_per_step > step.timeout_s:
            self._advance(step.timeout_s)
            return Outcome.fail(
                FailureKind.TIMED_OUT,
                f"the skill takes {self.seconds_per_step:g} s, over its {step.timeout_s:g} s",
                "interact",
            )
        self._advance(self.seconds_per_step)
        skill = self.library.skills[step.skill]
        params = {p.name: o for p, o in zip(skill.params, step.objects, strict=True)}
        needs = Hand.held(skill.hand.before)
        if skill.hand.before == "empty" and world.hand is not None:
            return Outcome.fail(
                FailureKind.SKILL_FAILED,
                f"`{step.skill}` needs an empty hand, the hand holds `{world.hand}`",
                "interact",
            )
        if needs is not None and world.hand != params[needs]:
            state = "empty" if world.hand is None else f"holding `{world.hand}`"
            return Outcome.fail(
                FailureKind.SKILL_FAILED,
                f"`{step.skill}` needs `{params[needs]}` in the hand, it is {state}",
                "interact",
            )
        takes = Hand.held(skill.hand.after)
        if takes is not None:
            world.grasp(params[takes])
        elif skill.hand.after == "empty" and world.hand is not None:
            target = step.reference if step.reference != world.hand else None
            world.put(world.hand, target)
        for check in step.success:
            if check.predicate not in ("holding", "lifted", "settled"):
                world.assert_fact(check.predicate, check.args)
        return Outcome.success("interact")

    def _advance(self, dt_s: float) -> None:
        if self.clock is not None:
            self.clock.advance(dt_s)


def symbolic_backend(
    plan: Plan,
    scene: Scene | None,
    library: SkillLibrary,
    clock: ManualClock | None = None,
    seconds_per_step: float = 0.0,
) -> Backend:
    """The symbolic world for ``plan``: the scene's objects and initial facts, or the program's names."""
    if scene is not None:
        objects: list[str] = list(scene.objects)
        initial = [(f.predicate, tuple(f.args)) for f in scene.initial]
    else:
        objects = [o for s in plan.steps for o in s.objects]
        initial = []
    world = SymbolicWorld(objects, initial)
    return Backend(world, SymbolicReacher(), SymbolicExecutor(library, clock, seconds_per_step))
