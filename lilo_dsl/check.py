"""The checker: a program against its scene manifest and skill library, every problem in one run.

It resolves object names, types arguments and options, tracks the hand symbolically along the chain
(LANGUAGE.md §4) and, when no error remains, builds the :class:`~lilo_dsl.plan.Plan` to run.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from difflib import get_close_matches
from functools import cache, cached_property
from pathlib import Path
from typing import TypeVar

from . import ast
from .diagnostics import Diagnostic, sort_key
from .lower import UNKNOWN_HAND, CheckedCall, plan_step
from .parser import Comment, parse
from .plan import (
    AltNode,
    Budget,
    GroupNode,
    OnFail,
    ParamValue,
    Plan,
    PlanNode,
    SeqNode,
    StepNode,
)
from .refs import References
from .scene import Scene
from .skills import Hand, Keyword, SkillDef, SkillLibrary
from .textio import read_text
from .values import type_value
from .worlds import Worlds

ON_FAIL: tuple[OnFail, ...] = ("recover", "retry", "backtrack", "skip", "fail")
STEP_OPTIONS = {
    "retries": Keyword(type="int", doc="failures tolerated before the step is exhausted"),
    "on_fail": Keyword(type="choice", choices=ON_FAIL, doc="what a failure does"),
    "timeout": Keyword(type="time", doc="wall-time cap of one execution"),
}
GROUP_OPTIONS = {"retries": Keyword(type="int", doc="restarts of the group after exhaustion")}
BUDGET_ENTRIES = {
    "attempts": Keyword(type="int", doc="total step executions (default 5 × steps)"),
    "time": Keyword(type="time", doc="wall time of the run"),
    "retries": Keyword(type="int", doc="default retries of every step"),
}
HEADER_WORD = {"task": "task", "scene": "scene", "skills": "skills", "goal": "goal", "budget": "budget"}
N = TypeVar("N", int, float)


@dataclass
class CheckResult:
    """The outcome of checking one program."""

    file: str
    text: str
    source: ast.SourceMap
    program: ast.Program | None
    build_plan: Callable[[], Plan] | None
    diagnostics: list[Diagnostic]
    comments: list[Comment] = field(default_factory=list)
    scene: Scene | None = None
    library: SkillLibrary | None = None

    @property
    def ok(self) -> bool:
        """True when no diagnostic is an error."""
        return not any(d.is_error for d in self.diagnostics)

    @cached_property
    def plan(self) -> Plan | None:
        """The plan to run, or None when the program has errors. Every check has run already; the
        plan's models are only built when someone asks (``lilo check`` never does)."""
        return self.build_plan() if self.build_plan is not None else None


class _Checker(References):
    """One program's check: every problem it finds is a diagnostic in ``diags``; the steps that check
    clean are collected in ``pending`` for the :class:`Plan`."""

    def __init__(self, file: str, source: ast.SourceMap, scene: Scene | None, library: SkillLibrary) -> None:
        super().__init__(file, source, scene, library)
        self.pending: list[CheckedCall | None] = []
        """Per step, what its :class:`PlanStep` is built from (None for a step with errors)."""
        self.step_errors = False
        self.alt_ids = 0
        self.group_ids = 0
        self.default_retries = library.retries

    # values --------------------------------------------------------------------------------------
    def typed(
        self, kw: ast.KwArg, decls: dict[str, Keyword], what: str, seen: set[str]
    ) -> tuple[str, ParamValue] | None:
        name = kw.name.name
        decl = decls.get(name)
        if decl is None:
            close = get_close_matches(name, list(decls), n=1, cutoff=0.6)
            known = ", ".join(f"`{d}`" for d in decls)
            self.emit(
                "L103",
                f"{what} has no `{name}`" if what.startswith("`") else f"unknown {what} `{name}`",
                kw.name,
                suggestions=[self.replace(kw.name, close[0], f"did you mean `{close[0]}`?", safe=True)]
                if close
                else [],
                help=f"it takes {known}" if known else "it takes no keyword parameters",
            )
            return None
        if name in seen:
            self.emit("L103", f"`{name}` is given twice", kw.name)
            return None
        seen.add(name)
        value, problem, fix = type_value(kw.value, decl)
        if problem is not None:
            sugg = [self.replace(kw.value, fix, f"did you mean `{fix}`?", safe=True)] if fix else []
            self.emit("L103", f"bad value for `{name}`: {problem}", kw.value, suggestions=sugg)
            return None
        if (
            name in ("retries", "attempts")
            and isinstance(value, int)
            and value < (1 if name == "attempts" else 0)
        ):
            self.emit("L103", f"`{name}` must be at least {1 if name == 'attempts' else 0}", kw.value)
            return None
        checker_owned = decls is STEP_OPTIONS or decls is BUDGET_ENTRIES  # `timeout`, budget `time`
        if decl.type == "time" and checker_owned and isinstance(value, float) and value <= 0.0:
            self.emit("L103", f"`{name}` must be a positive time, such as `30s`", kw.value)
            return None
        assert value is not None
        return name, value

    # headers -------------------------------------------------------------------------------------
    def headers(self, program: ast.Program) -> None:
        seen: dict[str, ast.Node] = {}
        for h in program.headers:
            if h.kind in seen:
                first = self.src.of(seen[h.kind])
                self.emit(
                    "L003",
                    f"the `{HEADER_WORD[h.kind]}` header is repeated (first at line {first.line})",
                    h,
                    suggestions=[self.replace(h, "", "remove this header", safe=False)],
                )
            else:
                seen[h.kind] = h

    def budget(self, program: ast.Program, n_steps: int) -> Budget:
        header = program.header("budget")
        values: dict[str, ParamValue] = {}
        if header is not None:
            seen: set[str] = set()
            for kw in header.entries:
                typed = self.typed(kw, BUDGET_ENTRIES, "budget entry", seen)
                if typed:
                    values[typed[0]] = typed[1]
        if "retries" in values:
            self.default_retries = _number(values["retries"], int)
        attempts = _number(values.get("attempts", 5 * max(n_steps, 1)), int)
        time_s = _number(values["time"], float) if "time" in values else None
        return Budget(attempts=attempts, time_s=time_s)

    def goal(self, cond: ast.Cond) -> ast.Cond:
        if isinstance(cond, ast.Atom):
            pred = self.lib.predicates.get(cond.predicate.name)
            if pred is None:
                close = get_close_matches(cond.predicate.name, list(self.lib.predicates), n=1, cutoff=0.6)
                self.emit(
                    "L104",
                    f"unknown predicate `{cond.predicate.name}`",
                    cond.predicate,
                    suggestions=[
                        self.replace(cond.predicate, close[0], f"did you mean `{close[0]}`?", safe=True)
                    ]
                    if close
                    else [],
                    help="predicates are " + ", ".join(f"`{p}`" for p in self.lib.predicates),
                )
            elif len(cond.args) != pred.arity:
                self.emit(
                    "L104",
                    f"`{cond.predicate.name}` takes {pred.arity} object{'s' if pred.arity != 1 else ''},"
                    f" not {len(cond.args)}",
                    cond.predicate,
                )
            # Nodes are copied only where a reference resolved to another name (a category).
            instances = [self.resolve(a) for a in cond.args]
            if pred is not None and len(cond.args) == pred.arity:
                fits = True
                for i, (ident, inst) in enumerate(zip(cond.args, instances, strict=True)):
                    if inst is not None:
                        fits = self.holds_for(cond.predicate.name, pred, i, inst, ident, "the goal") and fits
                if fits and len(instances) == 2:
                    self.room_beside(cond.predicate.name, instances, cond.args[1], "the goal")
            args = tuple(_renamed(a, inst) for a, inst in zip(cond.args, instances, strict=True))
            same = all(new is old for new, old in zip(args, cond.args, strict=True))
            return cond if same else cond.model_copy(update={"args": args})
        if isinstance(cond, ast.Not):
            operand = self.goal(cond.operand)
            return cond if operand is cond.operand else cond.model_copy(update={"operand": operand})
        operands = tuple(self.goal(c) for c in cond.operands)
        same = all(new is old for new, old in zip(operands, cond.operands, strict=True))
        return cond if same else cond.model_copy(update={"operands": operands})

    # steps ---------------------------------------------------------------------------------------
    def chain(
        self,
        chain: ast.Chain,
        hand: str | None,
        source: int | None,
        groups: tuple[int, ...],
        alt: tuple[int, int] | None,
    ) -> tuple[SeqNode, str | None, int | None]:
        items: list[PlanNode] = []
        for element in chain.elements:
            node, hand, source = self.element(element, hand, source, groups, alt)
            items.append(node)
        return _assemble(SeqNode, {"kind": "seq", "items": tuple(items)}), hand, source

    def element(
        self,
        el: ast.Element,
        hand: str | None,
        source: int | None,
        groups: tuple[int, ...],
        alt: tuple[int, int] | None,
    ) -> tuple[PlanNode, str | None, int | None]:
        if isinstance(el, ast.Call):
            return self.call(el, hand, source, groups, alt)
        if isinstance(el, ast.Group):
            self.group_ids += 1
            gid = self.group_ids
            retries = 0
            seen: set[str] = set()
            for kw in el.options:
                typed = self.typed(kw, GROUP_OPTIONS, "group option", seen)
                if typed:
                    retries = _number(typed[1], int)
            body, hand, source = self.chain(el.body, hand, source, (*groups, gid), alt)
            group = {"kind": "group", "id": gid, "retries": retries, "body": body, "span": self.src.of(el)}
            return _assemble(GroupNode, group), hand, source
        self.alt_ids += 1
        aid = self.alt_ids
        choices: list[PlanNode] = []
        outs: list[tuple[str | None, int | None]] = []
        reported = False
        for i, choice in enumerate(el.choices):
            node, out, src = self.element(choice, hand, source, groups, (aid, i))
            choices.append(node)
            outs.append((out, src))
            if (
                i
                and out != outs[0][0]
                and out != UNKNOWN_HAND
                and outs[0][0] != UNKNOWN_HAND
                and not reported
            ):
                reported = True
                self.emit(
                    "L303",
                    f"this alternative leaves the hand {_hand_words(out)}, the first leaves it"
                    f" {_hand_words(outs[0][0])}",
                    choice,
                    help="every alternative of `|` must end with the hand in the same state",
                )
        return (
            _assemble(AltNode, {"kind": "alt", "id": aid, "choices": tuple(choices)}),
            outs[0][0],
            outs[0][1],
        )

    def call(
        self,
        call: ast.Call,
        hand: str | None,
        source: int | None,
        groups: tuple[int, ...],
        alt: tuple[int, int] | None,
    ) -> tuple[PlanNode, str | None, int | None]:
        index = self._next_index()
        skill = self.lib.skills.get(call.skill.name)
        # One pass over the arguments: the objects, the keywords, and any object after a keyword.
        objects: list[ast.Ident] = []
        keywords: list[ast.KwArg] = []
        for arg in call.args:
            if arg.__class__ is ast.KwArg:
                keywords.append(arg)
                continue
            objects.append(arg)  # type: ignore[arg-type]
            if keywords:
                self.emit(
                    "L003",
                    f"object argument `{arg.name}` comes after a keyword argument",
                    arg,
                    help="write object arguments first, then name=value parameters",
                )
        if skill is None:
            close = get_close_matches(call.skill.name, list(self.lib.skills), n=3, cutoff=0.6)
            self.emit(
                "L101",
                f"unknown skill `{call.skill.name}` in library `{self.lib.library}`",
                call.skill,
                suggestions=[
                    self.replace(call.skill, c, f"did you mean `{c}`?", safe=len(close) == 1) for c in close
                ],
                help=None if close else "skills are " + ", ".join(f"`{s}`" for s in self.lib.skills),
            )
            for ident in objects:  # the objects are still checked: every problem in one run
                self.resolve(ident)
            self.step_errors = True
            return _step_node(index), UNKNOWN_HAND, None
        ok = True
        if len(objects) != len(skill.params):
            sig = f"{call.skill.name}({', '.join(p.name for p in skill.params)})"
            self.emit(
                "L102",
                f"`{call.skill.name}` takes {len(skill.params)} object argument"
                f"{'s' if len(skill.params) != 1 else ''}, not {len(objects)}",
                call.skill,
                help=f"the signature is `{sig}`",
            )
            ok = False
        resolved: dict[str, str] = {}
        for param, ident in zip(skill.params, objects, strict=False):
            inst = self.resolve(ident)
            if inst is None:
                ok = False
                continue
            if not self.kinds_fit(ident, inst, param.kinds, call.skill.name, param.name):
                ok = False
            twin = next((name for name, other in resolved.items() if other == inst), None)
            if twin is not None:
                self.emit(
                    "L204",
                    f"`{inst}` is both `{twin}` and `{param.name}` of `{call.skill.name}`",
                    ident,
                    help=f"`{call.skill.name}` needs a different object for each of its parameters",
                )
                ok = False
            resolved[param.name] = inst
        params: dict[str, ParamValue] = {}
        if keywords:
            seen: set[str] = set()
            for kw in keywords:
                typed = self.typed(kw, skill.keywords, f"`{call.skill.name}`", seen)
                if typed is None:
                    ok = False
                else:
                    params[typed[0]] = typed[1]
        for name, decl in skill.keywords.items():
            if name not in params:
                default = self._default(decl, resolved)
                if default is not None:
                    params[name] = default
        opts: dict[str, ParamValue] = {}
        if call.options:
            seen = set()
            for kw in call.options:
                typed = self.typed(kw, STEP_OPTIONS, "option", seen)
                if typed is None:
                    ok = False
                else:
                    opts[typed[0]] = typed[1]
        if (
            ok
            and len(resolved) == len(skill.params)
            and not self.relations_hold(call, skill, resolved, params)
        ):
            ok = False
        hand_after, source_after, needs = self.hand(call, skill, resolved, hand, source, index)
        if not ok or len(resolved) != len(skill.params):
            self.step_errors = True
            return _step_node(index), hand_after, source_after
        self.pending[index - 1] = CheckedCall(
            call, index, skill, resolved, params, opts, hand, hand_after, needs, source, groups, alt
        )
        return _step_node(index), hand_after, source_after

    def _next_index(self) -> int:
        self.pending.append(None)
        return len(self.pending)

    def _default(self, decl: Keyword, resolved: dict[str, str]) -> ParamValue | None:
        if decl.default_from is not None:
            inst = resolved.get(decl.default_from.param)
            kinds = self.scene.objects[inst].kinds if (self.scene and inst) else ()
            for kind, value in decl.default_from.by_kind.items():
                if kind in kinds:
                    return value
            return decl.default_from.otherwise
        return decl.default

    def hand(
        self,
        call: ast.Call,
        skill: SkillDef,
        resolved: dict[str, str],
        hand: str | None,
        source: int | None,
        index: int,
    ) -> tuple[str | None, int | None, str | None]:
        """Apply the skill's hand rule; returns (hand after, step that filled it, object needed)."""
        before, after = skill.hand.before, skill.hand.after
        needs_param = _held(before)
        needs = resolved.get(needs_param) if needs_param else None
        name = call.skill.name
        if hand != UNKNOWN_HAND:
            if before == "empty" and hand is not None:
                self.emit(
                    "L302",
                    f"`{name}` needs an empty hand, but the hand holds `{hand}`"
                    + (f" (picked at step {source})" if source else ""),
                    call.skill,
                    help=f"place `{hand}` somewhere first",
                )
            elif needs_param is not None and needs is not None and hand != needs:
                state = "empty" if hand is None else f"holding `{hand}`"
                first = (
                    f"pick `{needs}` first" if hand is None else f"place `{hand}` and pick `{needs}` first"
                )
                self.emit(
                    "L301",
                    f"`{name}` needs the hand holding `{needs}`, but it is {state}",
                    call.skill,
                    help=f"{first}: `pick({needs}) -> {self.src.text[call.start : call.end]}`",
                )
        held_param = _held(after)
        if held_param is not None:
            return resolved.get(held_param, UNKNOWN_HAND), index, needs
        if after == "empty":
            return None, None, needs
        return hand, source, needs


_assemble = ast.assemble
"""The plan's control nodes are assembled from values the checker made (see :func:`ast.assemble`); a
test checks that they validate to themselves."""


def _step_node(index: int) -> StepNode:
    return _assemble(StepNode, {"kind": "step", "index": index})


_held = cache(Hand.held)  # the hand rules of a library are a handful of strings, each parsed once


def _number(value: ParamValue, kind: type[N]) -> N:
    """A typed value that :func:`~lilo_dsl.values.type_value` checked to be a number of ``kind``."""
    assert isinstance(value, int | float) and not isinstance(value, bool), value
    return kind(value)


def _renamed(ident: ast.Ident, name: str | None) -> ast.Ident:
    """``ident`` naming ``name`` instead (itself when that changes nothing or ``name`` is None)."""
    return ident if name is None or name == ident.name else ident.model_copy(update={"name": name})


def _hand_words(state: str | None) -> str:
    return "empty" if state is None else f"holding `{state}`"


def check_text(
    text: str,
    file: str = "<input>",
    *,
    worlds: Worlds | None = None,
    base_dir: Path | None = None,
    scene_path: Path | None = None,
    skills_path: Path | None = None,
) -> CheckResult:
    """Parse and check program text; every problem comes back as a diagnostic.

    Args:
        text: the program.
        file: the name diagnostics carry.
        worlds: where scenes and libraries are loaded from (cached); a new one by default.
        base_dir: the program's directory, for ``scene``/``skills`` headers (default: the cwd).
        scene_path: a scene manifest that wins over the ``scene`` header.
        skills_path: a skill library that wins over the ``skills`` header.
    """
    worlds = worlds or Worlds()
    parsed = parse(text, file)
    result = CheckResult(
        file, text, parsed.source, parsed.program, None, list(parsed.diagnostics), parsed.comments
    )
    program = parsed.program
    if program is None:
        return result
    diags = result.diagnostics
    scene_header = program.header("scene")
    skills_header = program.header("skills")
    base = base_dir or Path.cwd()
    library, lib_diags = worlds.library(
        skills_path,
        skills_header.name.name if skills_header else None,
        base,
        file,
        parsed.source.of(skills_header.name) if skills_header else None,
    )
    diags.extend(lib_diags)
    scene, scene_diags = worlds.scene(
        scene_path,
        scene_header.name.name if scene_header else None,
        base,
        file,
        parsed.source.of(scene_header.name) if scene_header else None,
    )
    diags.extend(scene_diags)
    result.scene, result.library = scene, library
    if library is None:
        diags.sort(key=sort_key)
        return result
    ck = _Checker(file, parsed.source, scene, library)
    ck.headers(program)
    calls = program.calls()
    budget = ck.budget(program, len(calls))
    goal_header = program.header("goal")
    goal = ck.goal(goal_header.cond) if goal_header else None
    root = _assemble(SeqNode, {"kind": "seq", "items": ()})
    final: str | None = None
    if program.chain is not None:
        root, final, _ = ck.chain(program.chain, None, None, (), None)
    if final is not None and final != UNKNOWN_HAND and calls:
        ck.emit(
            "W301",
            f"the program ends with the hand holding `{final}`",
            calls[-1].skill,
            help=f"end with a `place({final}, …)`",
        )
    diags.extend(ck.diags)
    diags.sort(key=sort_key)
    if result.ok and not ck.step_errors:
        task = program.header("task")

        def build() -> Plan:
            return Plan(
                file=file,
                task=task.id.name if task else None,
                title=task.title if task else None,
                scene=scene.scene if scene else None,
                library=library.library,
                steps=tuple(
                    plan_step(c, parsed.source, scene, library, ck.default_retries)
                    for c in ck.pending
                    if c is not None
                ),
                root=root,
                goal=goal,
                budget=budget,
            )

        result.build_plan = build
    return result


def check_file(
    path: Path,
    *,
    worlds: Worlds | None = None,
    scene_path: Path | None = None,
    skills_path: Path | None = None,
) -> CheckResult:
    """Read and check a program file; an unreadable file is an E001 diagnostic."""
    try:
        text = read_text(path)
    except (OSError, UnicodeDecodeError) as e:
        reason = e.strerror if isinstance(e, OSError) and e.strerror else str(e)
        src = ast.SourceMap("")
        diag = Diagnostic.at(str(path), "E001", f"cannot read `{path}`: {reason}", src.span(0, 0))
        return CheckResult(str(path), "", src, None, None, [diag])
    return check_text(
        text, str(path), worlds=worlds, base_dir=path.parent, scene_path=scene_path, skills_path=skills_path
    )
