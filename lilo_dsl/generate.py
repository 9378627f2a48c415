"""Random valid programs over one scene and skill library, for the zero-shot benchmark (``lilo bench
--generated N``): new orders, objects moved twice, 4-24 steps, groups, alternatives and options, each one
checked clean before it is emitted, and the same for the same seed.

The generator knows no skill by name. It reads the library: a skill whose hand rule takes an object
(``pick``) and one that gives it back (``place``, ``stack``) make a pair, a skill that leaves the hand
empty (``turn_on``, ``open``) is a step of its own; parameters take the scene's objects of the kinds they
accept, a keyword that names the success predicate (``relation``) takes the values whose predicate the
target's kinds can hold. A symbolic state keeps the tasks sensible: nothing is picked from under
another object or from a closed drawer, a drawer is opened before things go in, a switch or a drawer is
only moved to the other state, and supports hold at most one object (containers three, drawers two).
The goal is what the steps leave behind, read from the checked plan's success checks: an alternative's
effects are an ``or``.
"""

from __future__ import annotations

import random
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

from .check import check_text
from .fmt import format_text
from .plan import Plan
from .scene import Scene
from .sides import no_room_beside
from .skills import Hand, SkillDef, SkillLibrary
from .worlds import Worlds

MIN_STEPS, MAX_STEPS = 4, 24
CAPACITY = {"container": 3, "surface": 1}
"""Objects a target holds at once by its kind (a container that is also articulated, a drawer: two)."""
DRAWER_CAPACITY = 2
MAX_TOGGLES = 2
"""Times one switch or joint changes state in one program."""
TRIES = 200
"""Draws per program before the generator gives up on a seed (a scene with too little to do)."""
NEGATED_DEFAULT = {"articulated": "closed", "switch": "turned_off"}
"""The state of an articulated object or a switch that no ``initial`` fact names (LANGUAGE.md: a drawer is
closed unless open, a switch off unless on); it is the success predicate of the skill that makes it."""


class GenerationError(ValueError):
    """The scene and library leave nothing to generate (no pick/place pair and no stateful skill)."""


@dataclass
class _Call:
    skill: str
    args: tuple[str, ...]
    keywords: dict[str, str] = field(default_factory=dict)
    options: dict[str, str] = field(default_factory=dict)

    def text(self, names: dict[str, str]) -> str:
        parts = [names.get(a, a) for a in self.args] + [f"{k}={v}" for k, v in self.keywords.items()]
        opts = ", ".join(f"{k}={v}" for k, v in self.options.items())
        return f"{self.skill}({', '.join(parts)})" + (f" [{opts}]" if opts else "")


@dataclass
class _Unit:
    """A piece of the chain: calls in order, or a choice of ``alternatives`` (each a list of calls), or a
    group of units."""

    calls: list[_Call] = field(default_factory=list)
    alternatives: list[list[_Call]] = field(default_factory=list)
    group: list[_Unit] = field(default_factory=list)
    group_retries: int = 0

    def steps(self) -> int:
        if self.group:
            return sum(u.steps() for u in self.group)
        return len(self.calls) + sum(len(a) for a in self.alternatives)

    def text(self, names: dict[str, str]) -> str:
        if self.group:
            body = " -> ".join(u.text(names) for u in self.group)
            return "{ " + body + " }" + (f" [retries={self.group_retries}]" if self.group_retries else "")
        parts = [c.text(names) for c in self.calls]
        if self.alternatives:
            alts = [" -> ".join(c.text(names) for c in a) for a in self.alternatives]
            braced = [
                a if len(alt) == 1 else "{ " + a + " }"
                for a, alt in zip(alts, self.alternatives, strict=True)
            ]
            parts.append(" | ".join(braced))
        return " -> ".join(parts)

    def flat(self) -> Iterator[_Call]:
        if self.group:
            for u in self.group:
                yield from u.flat()
        else:
            yield from self.calls
            for a in self.alternatives:
                yield from a


def _role(d: SkillDef) -> str:
    if Hand.held(d.hand.after) is not None and d.hand.before == "empty":
        return "take"
    if Hand.held(d.hand.before) is not None and d.hand.after == "empty":
        return "give"
    if Hand.held(d.hand.after) is None and Hand.held(d.hand.before) is None and d.hand.after != "unchanged":
        return "neutral"
    return "other"


class _State:
    """What the generated steps have done so far: where each object rests, and each switch's and joint's
    state."""

    def __init__(self, scene: Scene, beside: frozenset[str]) -> None:
        self.scene = scene
        self.beside = beside
        """Relation values that put an object beside its target (their predicate needs no kind of it)."""
        self.rests: dict[str, set[tuple[str | None, str]]] = {}
        """Object → the (relation, target) it rests by now (two after an alternative: either)."""
        self.state: dict[str, str] = {}
        self.toggles: dict[str, int] = {}
        for name, obj in scene.objects.items():
            for kind, default in NEGATED_DEFAULT.items():
                if kind in obj.kinds:
                    self.state[name] = default
        for fact in scene.initial:
            if len(fact.args) == 1 and fact.args[0] in self.state:
                self.state[fact.args[0]] = fact.predicate

    def _by(self, target: str) -> list[tuple[str | None, str]]:
        return [r for rests in self.rests.values() for r in rests if r[1] == target]

    def capacity(self, target: str) -> int:
        kinds = self.scene.objects[target].kinds
        if "container" in kinds:
            return DRAWER_CAPACITY if "articulated" in kinds else CAPACITY["container"]
        return CAPACITY["surface"]

    def shut(self, target: str) -> bool:
        return self.state.get(target) == NEGATED_DEFAULT["articulated"]

    def pickable(self, obj: str) -> bool:
        """Nothing rests on, in or beside it, and it is not shut in a drawer."""
        return not self._by(obj) and not any(self.shut(t) for _, t in self.rests.get(obj, ()))

    def can_take(self, target: str, obj: str, relation: str | None) -> bool:
        """Whether ``obj`` can be put ``relation`` ``target`` now (None: the target's default)."""
        how = relation if relation in self.beside else None
        if target == obj or any(
            (r if r in self.beside else None, t) == (how, target) for r, t in self.rests.get(obj, ())
        ):
            return False  # it is there already
        under = [t for r, t in self.rests.get(target, ()) if r not in self.beside]
        if any("container" in self.scene.objects[t].kinds for t in under):
            return False  # a bowl in the basket is no target
        if any(self.rests.get(t) for t in under):
            return False  # towers are two high at most: a bowl on a bowl on a plate
        if "articulated" in self.scene.objects[target].kinds and self.shut(target):
            return False
        if relation in self.beside:
            return all(r != relation for r, _ in self._by(target))
        return sum(r not in self.beside for r, _ in self._by(target)) < self.capacity(target)

    def put(self, obj: str, where: set[tuple[str | None, str]]) -> None:
        self.rests[obj] = where


def _choose_relation(
    rng: random.Random, lib: SkillLibrary, d: SkillDef, scene: Scene, obj: str, target: str
) -> tuple[str | None, str | None]:
    """(keyword, value) of the skill's predicate keyword for ``obj`` and ``target``; the value None leaves
    the default (three times in five). A value is one whose predicate the target's kinds can hold and, for a
    side of a fixed target, that has room on the table (the checker's L203): a relation that holds the
    object (``in``, ``on``) one time in five, one beside the target else."""
    target_param = d.params[-1].name
    for check in d.success:
        name = check.predicate[1:-1] if check.predicate.startswith("{") else None
        if name is None or name not in d.keywords or target_param not in check.args:
            continue
        i = check.args.index(target_param)
        have = set(scene.objects[target].kinds)
        fits = [
            v
            for v in d.keywords[name].choices
            if (p := lib.predicates.get(v)) is not None
            and (not p.needs(i) or have & set(p.needs(i)))
            and no_room_beside(scene, v, obj, target) is None
        ]
        roll = rng.random()
        if roll < 0.6 or not fits:
            return name, None
        beside = [v for v in fits if not lib.predicates[v].needs(i)]
        holding = [v for v in fits if v not in beside]
        if roll < 0.8 and holding:
            return name, rng.choice(holding)
        return name, rng.choice(beside or fits)
    return None, None


class Generator:
    """Random valid programs over ``scene`` and ``library``; :meth:`program` is deterministic per key.

    Args:
        scene: the scene manifest the programs are checked against and run in.
        library: the skill library.
        scene_path: the manifest's file, which the checker loads (``--scene``).
    """

    def __init__(self, scene: Scene, library: SkillLibrary, scene_path: Path) -> None:
        self.scene = scene
        self.lib = library
        self.scene_path = scene_path
        self.worlds = Worlds()
        roles = {name: _role(d) for name, d in library.skills.items()}
        self.takes = [s for s, r in roles.items() if r == "take"]
        self.gives = [s for s, r in roles.items() if r == "give"]
        self.neutral = [s for s, r in roles.items() if r == "neutral"]
        self.beside = frozenset(
            v
            for s in self.gives
            for check in library.skills[s].success
            if check.predicate.startswith("{") and check.predicate[1:-1] in library.skills[s].keywords
            for v in library.skills[s].keywords[check.predicate[1:-1]].choices
            if v in library.predicates and not any(library.predicates[v].kinds)
        )
        cats = scene.by_category()
        self.names = {
            o: c for c, insts in cats.items() if len(insts) == 1 for o in insts if c not in scene.objects
        }

    def _fits(self, skill: str, i: int, obj: str) -> bool:
        return bool(set(self.scene.objects[obj].kinds) & set(self.lib.skills[skill].params[i].kinds))

    # one step or pair ---------------------------------------------------------------------------
    def _neutral(self, rng: random.Random, st: _State) -> _Call | None:
        options = []
        for skill in self.neutral:
            d = self.lib.skills[skill]
            if len(d.params) != 1:
                continue
            pred = d.success[0].predicate if d.success else None
            for obj in self.scene.objects:
                if (
                    self._fits(skill, 0, obj)
                    and obj in st.state
                    and st.state[obj] != pred
                    and st.toggles.get(obj, 0) < MAX_TOGGLES
                ):
                    options.append((skill, obj, pred))
        if not options:
            return None
        skill, obj, pred = rng.choice(options)
        st.state[obj] = str(pred)
        st.toggles[obj] = st.toggles.get(obj, 0) + 1
        return _Call(skill, (obj,), options=self._options(rng, "neutral"))

    def _pair(self, rng: random.Random, st: _State, alternative: bool) -> list[_Call] | _Unit | None:
        objects = [o for o in self.scene.objects if st.pickable(o)]
        rng.shuffle(objects)
        for obj in objects:
            takes = [s for s in self.takes if self._fits(s, 0, obj)]
            if not takes:
                continue
            gives = []
            for skill in self._give_order(rng):
                d = self.lib.skills[skill]
                if len(d.params) != 2 or not self._fits(skill, 0, obj):
                    continue
                for target in self.scene.objects:
                    if target == obj or not self._fits(skill, 1, target):
                        continue
                    keyword, value = _choose_relation(rng, self.lib, d, self.scene, obj, target)
                    if st.can_take(target, obj, value):
                        gives.append((skill, target, keyword, value))
                if gives:
                    break
            if not gives:
                continue
            take = _Call(rng.choice(takes), (obj,), options=self._options(rng, "take"))
            rng.shuffle(gives)
            two = alternative and len(gives) > 1 and gives[0][1] != gives[1][1]
            chosen = gives[: 2 if two else 1]
            calls = [
                _Call(
                    skill,
                    (obj, target),
                    {keyword: value} if keyword and value else {},
                    self._options(rng, "give"),
                )
                for skill, target, keyword, value in chosen
            ]
            st.put(obj, {(value, target) for _, target, _, value in chosen})
            if len(calls) == 2:
                return _Unit(calls=[take], alternatives=[[calls[0]], [calls[1]]])
            return [take, calls[0]]
        return None

    def _give_order(self, rng: random.Random) -> list[str]:
        """The give skills in the order tried: the library's first (``place``) four times in five first,
        the others shuffled."""
        first, rest = self.gives[:1], self.gives[1:]
        rng.shuffle(rest)
        return first + rest if rng.random() < 0.8 else rest + first

    def _options(self, rng: random.Random, role: str) -> dict[str, str]:
        if rng.random() >= 0.2:
            return {}
        if role == "give" and rng.random() < 0.3:
            return {"on_fail": "retry", "retries": str(rng.randint(2, 4))}
        return {"retries": str(rng.randint(2, 5))}

    # a program ----------------------------------------------------------------------------------
    def _chain(self, rng: random.Random) -> list[_Unit] | None:
        st = _State(self.scene, self.beside)
        want = rng.randint(MIN_STEPS, MAX_STEPS)
        units: list[_Unit] = []
        steps = 0
        while steps < want:
            room = MAX_STEPS - steps
            roll = rng.random()
            unit: _Unit | None = None
            if roll < 0.15 and self.neutral:
                call = self._neutral(rng, st)
                unit = _Unit(calls=[call]) if call else None
            if unit is None:
                made = self._pair(rng, st, alternative=room >= 3 and rng.random() < 0.2)
                if made is None:
                    call = self._neutral(rng, st)
                    unit = _Unit(calls=[call]) if call else None
                else:
                    unit = made if isinstance(made, _Unit) else _Unit(calls=made)
            if unit is None or unit.steps() > room:
                break
            units.append(unit)
            steps += unit.steps()
        if steps < MIN_STEPS:
            return None
        return self._grouped(rng, units)

    def _grouped(self, rng: random.Random, units: list[_Unit]) -> list[_Unit]:
        """Wrap a run of one or two units in a group (with restarts) now and then."""
        out: list[_Unit] = []
        i = 0
        while i < len(units):
            if rng.random() < 0.15:
                n = min(len(units) - i, rng.randint(1, 2))
                out.append(_Unit(group=units[i : i + n], group_retries=rng.randint(0, 2)))
                i += n
            else:
                out.append(units[i])
                i += 1
        return out

    def _goal(self, units: list[_Unit], plan: Plan) -> str:
        """The effects the steps leave behind: per object its last relation, per switch and joint its
        last state; an alternative's effects are an ``or``, in source order of the plan's steps."""
        steps = iter(plan.steps)
        relation: dict[str, str] = {}
        state: dict[str, str] = {}

        def effect(call: _Call) -> tuple[str, str] | None:
            step = next(steps)
            assert step.skill == call.skill
            role = _role(self.lib.skills[call.skill])
            checks = [c for c in step.success if c.predicate not in ("lifted", "holding", "settled")]
            if role == "take" or not checks:
                return None
            c = checks[0]
            return c.args[0], f"{c.predicate}({', '.join(c.args)})"

        def walk(unit: _Unit) -> None:
            if unit.group:
                for u in unit.group:
                    walk(u)
                return
            for call in unit.calls:
                done = effect(call)
                if done is not None:
                    (relation if _role(self.lib.skills[call.skill]) == "give" else state)[done[0]] = done[1]
            if unit.alternatives:
                found = [effect(a[0]) for a in unit.alternatives]
                obj = next(f[0] for f in found if f is not None)
                relation[obj] = "(" + " or ".join(f[1] for f in found if f is not None) + ")"

        for u in units:
            walk(u)
        atoms = [*relation.values(), *state.values()]
        return " and ".join(atoms)

    def program(self, key: str) -> str:
        """The program drawn for ``key`` (its text, formatted, checked clean).

        Raises:
            GenerationError: no clean program in :data:`TRIES` draws.
        """
        rng = random.Random(f"lilo-generate:{self.scene.scene}:{key}")
        for _ in range(TRIES):
            units = self._chain(rng)
            if units is None:
                continue
            names = {o: c for o, c in self.names.items() if rng.random() < 0.3}
            chain = " -> ".join(u.text(names) for u in units)
            head = f"scene {self.scene.scene}\n"
            first = check_text(head + chain, worlds=self.worlds, scene_path=self.scene_path)
            if first.diagnostics or first.plan is None:
                continue
            goal = self._goal(units, first.plan)
            n = len(first.plan.steps)
            text = (
                f"# Generated program {key} over `{self.scene.scene}` ({n} steps)\n"
                f'task generated "Generated {key}"\n{head}'
                + (f"goal {goal}\n" if goal else "")
                + f"\n{chain}\n"
            )
            formatted = format_text(text)
            if formatted is None:
                continue
            final = check_text(formatted, worlds=self.worlds, scene_path=self.scene_path)
            if not final.diagnostics and final.plan is not None:
                return formatted
        raise GenerationError(f"no clean program over scene `{self.scene.scene}` in {TRIES} draws")
