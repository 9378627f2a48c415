"""The grammar of the programs that fit one skill library and one scene, as a grammar model.

What a decoder held to it cannot produce (docs/planners.md): an unknown skill (L101), a wrong number of
object arguments (L102), an unknown keyword, option or choice value or an ill-typed value (L103), an
unknown predicate or a wrong predicate arity (L104), an unknown or ambiguous object (L201, L202) and,
with a scene, an object whose kinds do not fit its parameter (L203). With ``hand=True`` (the default)
the chain is also built from hand-neutral segments, a pick and the place of the same object being one
segment, so the hand rules (L301, L302, L303, W301) hold by construction as well; a CFG can tie the
two objects together because the scene's objects are finite: there is one segment rule per object.
Headers appear at most once, in a fixed order (``scene``, ``skills``, ``goal``, ``budget``), and
keyword arguments and options in their declared order.
"""

from __future__ import annotations

import re
from collections.abc import Sequence

from ..check import BUDGET_ENTRIES, GROUP_OPTIONS, STEP_OPTIONS
from ..parser import RESERVED
from ..scene import Scene
from ..sides import SIDES, no_room_beside
from ..skills import Hand, Keyword, SkillDef, SkillLibrary
from .gmodel import Choice, Expr, GrammarModel, Lit, Ref, Terminal, choice, opt, seq, star

TERMINALS = {
    "INT": r"[0-9]{1,4}",
    "POSINT": r"[1-9][0-9]{0,3}",
    "DECIMAL": r"-?[0-9]{1,6}(\.[0-9]{1,6})?",
    "LENGTH": r"-?[0-9]{1,4}(\.[0-9]{1,4})?(mm|cm|m)",
    "ANGLE": r"-?[0-9]{1,4}(\.[0-9]{1,4})?(deg|rad)",
    # Positive only: the checker refuses a zero or negative `timeout` or budget `time`.
    "TIME": r"(0\.[0-9]{0,2}[1-9]|[1-9][0-9]{0,4}(\.[0-9]{1,3})?)(ms|s)",
    "STRING": r'"([^"\\\n]|\\[ntr0"\\]|\\u[0-9a-fA-F]{4}){0,200}"',
    "NAME": r"[A-Za-z_][A-Za-z0-9_]{0,63}",
}
_TYPE_TERMINAL = {"int": "INT", "number": "DECIMAL", "length": "LENGTH", "angle": "ANGLE", "time": "TIME"}


def _rule_name(text: str) -> str:
    return re.sub(r"[^a-z0-9_]", "_", text.lower()).strip("_") or "x"


class _Builder:
    def __init__(self, library: SkillLibrary, scene: Scene | None) -> None:
        self.lib = library
        self.scene = scene
        self.rules: dict[str, Expr] = {}
        self.used: set[str] = set()

    def term(self, name: str) -> Ref:
        self.used.add(name)
        return Ref(name)

    def rule(self, name: str, expr: Expr) -> Ref:
        self.rules.setdefault(name, expr)
        return Ref(name)

    # objects -------------------------------------------------------------------------------------
    def names_of(self, instance: str) -> list[str]:
        """The references that resolve to ``instance``: its name, and its category when unambiguous."""
        assert self.scene is not None
        names = [instance]
        category = self.scene.objects[instance].category
        if category not in self.scene.objects and len(self.scene.by_category()[category]) == 1:
            names.append(category)
        return [n for n in names if n not in RESERVED]

    def instances(self, kinds: Sequence[str] | None) -> list[str]:
        assert self.scene is not None
        return [
            name
            for name, obj in self.scene.objects.items()
            if name not in RESERVED and (kinds is None or set(obj.kinds) & set(kinds))
        ]

    def objects(self, kinds: Sequence[str] | None, but: str | None = None) -> Expr | None:
        """A reference to an object with one of ``kinds`` (any object for None), other than ``but``."""
        if self.scene is None:
            return self.term("NAME")
        insts = self.instances(kinds)
        names = [n for inst in insts if inst != but for n in self.names_of(inst)]
        if not names:
            return None
        key = "obj_" + ("_".join(sorted(kinds)) if kinds is not None else "any")
        if but is not None and but in insts:
            key += f"_not_{_rule_name(but)}"
        return self.rule(key, choice([Lit(n) for n in names]))

    # values --------------------------------------------------------------------------------------
    def value(self, decl: Keyword, name: str) -> Expr:
        if decl.type == "choice":
            return choice([Lit(c) for c in decl.choices])
        if decl.type == "bool":
            return Choice((Lit("true"), Lit("false")))
        if decl.type == "string":
            return self.term("STRING")
        if name == "attempts":
            return self.term("POSINT")
        return self.term(_TYPE_TERMINAL[decl.type])

    def keywords(self, decls: dict[str, Keyword], leading_comma: bool) -> Expr | None:
        """``name=value`` entries in declared order, each optional (at least one unless a comma leads)."""
        items = [seq(n, "=", self.value(d, n)) for n, d in decls.items()]
        if not items:
            return None
        if leading_comma:
            return seq(*[opt(seq(",", i)) for i in items])
        return choice([seq(items[i], *[opt(seq(",", j)) for j in items[i + 1 :]]) for i in range(len(items))])

    def options(self, decls: dict[str, Keyword], name: str) -> Ref:
        body = self.keywords(decls, leading_comma=False)
        assert body is not None
        return self.rule(name, seq("[", body, "]"))

    # calls ---------------------------------------------------------------------------------------
    def call(self, skill: str, held: str | None = None) -> Expr | None:
        """A call of ``skill``; with ``held``, the parameter its hand rule names is that instance.

        A keyword that names the success predicate (``relation``) splits the call into one variant per
        object of the parameter that predicate constrains, each with the values whose predicate can hold
        for it (``in`` only for a container target): the checker's L203 cannot arise.
        """
        d = self.lib.skills[skill]
        keyword = _predicate_keyword(d)
        narrowed = self._constrained(d, keyword) if keyword is not None else None
        if self.scene is None or keyword is None or narrowed is None:
            return self._call(skill, d, held, {}, d.keywords)
        param, arg_index = narrowed
        kinds = next(p.kinds for p in d.params if p.name == param)
        # The objects put by the target: the held one, else any the other parameters take.
        movers = (
            [held]
            if held is not None
            else [i for q in d.params if q.name != param for i in self.instances(q.kinds)]
        )
        calls: list[Expr] = []
        for inst in self.instances(kinds):
            if inst == held:
                continue
            have = set(self.scene.objects[inst].kinds)
            values = [
                v
                for v in d.keywords[keyword].choices
                if (
                    (pred := self.lib.predicates.get(v)) is None
                    or not pred.needs(arg_index)
                    or have & set(pred.needs(arg_index))
                )
                and all(no_room_beside(self.scene, v, m, inst) is None for m in movers if m != inst)
            ]
            fixed = {param: choice([Lit(n) for n in self.names_of(inst)])}
            c = self._call(skill, d, held, fixed, _narrowed(d.keywords, keyword, values))
            if c is not None:
                calls.append(c)
        return choice(calls) if calls else None

    def _constrained(self, d: SkillDef, keyword: str) -> tuple[str, int] | None:
        """The one parameter (and its argument position) that the ``{keyword}`` success check's predicates
        need kinds of; None when there is none or more than one."""
        found: set[tuple[str, int]] = set()
        for check in d.success:
            if check.predicate != "{" + keyword + "}":
                continue
            for value in d.keywords[keyword].choices:
                pred = self.lib.predicates.get(value)
                for i, arg in enumerate(check.args):
                    if pred is not None and pred.needs(i):
                        found.add((arg, i))
        return found.pop() if len(found) == 1 else None

    def _call(
        self, skill: str, d: SkillDef, held: str | None, fixed: dict[str, Expr], decls: dict[str, Keyword]
    ) -> Expr | None:
        """A call of ``skill`` with the parameters of ``fixed`` given, and keywords ``decls``."""
        held_param = Hand.held(d.hand.before) or Hand.held(d.hand.after)
        parts: list[Expr | str] = [skill, "("]
        for i, p in enumerate(d.params):
            if i:
                parts.append(",")
            if held is not None and p.name == held_param:
                if self.scene is not None and not set(self.scene.objects[held].kinds) & set(p.kinds):
                    return None
                arg: Expr | None = choice([Lit(n) for n in self.names_of(held)])
            elif p.name in fixed:
                arg = fixed[p.name]
            else:
                arg = self.objects(p.kinds, but=held)  # an object is never its own target
            if arg is None:
                return None
            parts.append(arg)
        kws = self.keywords(decls, leading_comma=bool(d.params))
        if kws is not None:
            parts.append(kws if d.params else opt(kws))
        parts.append(")")
        return seq(*parts)

    def unit(self, call: Expr) -> Expr:
        return seq(call, opt(self.options(STEP_OPTIONS, "step_options")))

    # goal ----------------------------------------------------------------------------------------
    def goal(self) -> Ref | None:
        atoms: list[Expr] = []
        for pred, d in self.lib.predicates.items():
            if pred in SIDES and d.arity == 2 and self.scene is not None:
                atoms += self._side_atoms(pred)
                continue
            # An argument needs one of the predicate's kinds for it (L203 otherwise), else any object.
            objects = [self.objects(d.needs(i) or None) for i in range(d.arity)]
            if any(o is None for o in objects):
                continue
            args: list[Expr | str] = []
            for i, o in enumerate(objects):
                args.extend([",", o] if i else [o])  # type: ignore[list-item]
            atoms.append(seq(pred, "(", *args, ")"))
        if not atoms:
            return None
        atom = self.rule("atom", choice(atoms))
        paren = seq("(", Ref("cond"), ")")
        self.rule("cond", seq(Ref("conj"), star(seq("or", Ref("conj")))))
        self.rule("conj", seq(Ref("lit"), star(seq("and", Ref("lit")))))
        self.rule("lit", seq(star(Lit("not")), Choice((atom, paren))))
        return Ref("cond")

    def _side_atoms(self, pred: str) -> list[Expr]:
        """``right_of``/``left_of`` atoms: any two objects, but beside a fixed target that has no room on
        the table for some objects (:mod:`lilo_dsl.sides`), only the objects that fit there."""
        assert self.scene is not None
        everything = self.instances(None)
        free: list[str] = []
        out: list[Expr] = []
        for target in everything:
            fits = [
                a for a in everything if a != target and no_room_beside(self.scene, pred, a, target) is None
            ]
            if len(fits) == len(everything) - 1:
                free.append(target)
            elif fits:
                objs = choice([Lit(n) for a in fits for n in self.names_of(a)])
                out.append(seq(pred, "(", objs, ",", choice([Lit(n) for n in self.names_of(target)]), ")"))
        if free:
            any_object = self.objects(None)
            targets = choice([Lit(n) for t in free for n in self.names_of(t)])
            if any_object is not None:
                out.insert(0, seq(pred, "(", any_object, ",", targets, ")"))
        return out

    def headers(self) -> list[Expr]:
        out: list[Expr] = []
        if self.scene is not None and self.scene.scene not in RESERVED:
            out.append(opt(seq("scene", self.scene.scene)))
        if self.lib.library not in RESERVED:
            out.append(opt(seq("skills", self.lib.library)))
        cond = self.goal()
        if cond is not None:
            out.append(opt(seq("goal", cond)))
        entries = self.keywords(BUDGET_ENTRIES, leading_comma=False)
        assert entries is not None
        out.append(opt(seq("budget", "(", entries, ")")))
        return out


def _predicate_keyword(d: SkillDef) -> str | None:
    """The choice keyword whose value is the predicate of one of the skill's success checks (``relation``)."""
    for check in d.success:
        name = check.predicate[1:-1] if check.predicate.startswith("{") else None
        if name is not None and name in d.keywords and d.keywords[name].type == "choice":
            return name
    return None


def _narrowed(decls: dict[str, Keyword], name: str, values: list[str]) -> dict[str, Keyword]:
    """``decls`` with keyword ``name`` taking only ``values``."""
    return {**decls, name: decls[name].model_copy(update={"choices": tuple(values)})}


def _role(d: SkillDef) -> str:
    before, after = d.hand.before, d.hand.after
    if Hand.held(after) is not None and before == "empty":
        return "take"
    if Hand.held(before) is not None:
        return {"empty": "give", "unchanged": "keep"}.get(after, "other")
    if Hand.held(after) is None and before in ("empty", "any"):
        return "neutral"
    return "other"


def specialise(library: SkillLibrary, scene: Scene | None, *, hand: bool = True) -> GrammarModel:
    """The grammar of programs over ``library`` and ``scene`` (module docstring says what it rules out).

    Args:
        library: the skill library.
        scene: the scene; None enumerates skills, arities and keywords only (objects are any name).
        hand: also build the chain from hand-neutral segments (needs a scene; ignored without one).
    """
    b = _Builder(library, scene)
    hand = hand and scene is not None
    group_opts = b.options(GROUP_OPTIONS, "group_options")
    group = seq("{", Ref("chain"), "}", opt(group_opts))
    if not hand:
        calls = [b.rule(f"call_{_rule_name(s)}", c) for s in library.skills if (c := b.call(s)) is not None]
        b.rules["chain"] = seq(Ref("alt"), star(seq("->", Ref("alt"))))
        b.rules["alt"] = seq(Ref("unit"), star(seq("|", Ref("unit"))))
        units: list[Expr] = [b.unit(b.rule("call", choice(calls)))] if calls else []
        b.rules["unit"] = choice([*units, group])
    else:
        assert scene is not None
        roles = {s: _role(d) for s, d in library.skills.items()}
        neutral = [c for s, r in roles.items() if r == "neutral" and (c := b.call(s)) is not None]
        segments: list[Expr] = []
        free: list[Expr] = [b.unit(b.rule("neutral_call", choice(neutral)))] if neutral else []
        b.rules["free_unit"] = choice([*free, group])
        segments.append(b.rule("free_alt", seq(Ref("free_unit"), star(seq("|", Ref("free_unit"))))))
        for inst in b.instances(None):
            takes = [c for s, r in roles.items() if r == "take" and (c := b.call(s, inst)) is not None]
            gives = [c for s, r in roles.items() if r == "give" and (c := b.call(s, inst)) is not None]
            if not takes or not gives:
                continue
            keeps = [c for s, r in roles.items() if r == "keep" and (c := b.call(s, inst)) is not None]
            key = _rule_name(inst)
            # Named rules keep lark from multiplying out the alternatives of each pair.
            give = b.rule(f"give_{key}", b.unit(b.rule(f"give_call_{key}", choice(gives))))
            body: list[Expr | str] = [b.rule(f"take_{key}", b.unit(choice(takes))), "->"]
            if keeps:
                body.append(star(seq(b.rule(f"keep_{key}", b.unit(choice(keeps))), "->")))
            body.append(seq(give, star(seq("|", give))))
            segments.append(b.rule(f"pair_{key}", seq(*body)))
        b.rules["chain"] = seq(Ref("segment"), star(seq("->", Ref("segment"))))
        b.rules["segment"] = choice(segments)
    start = seq(*b.headers(), opt(Ref("chain")))
    rules: dict[str, Expr] = {"start": start, **b.rules}
    terminals = {n: Terminal(n, TERMINALS[n]) for n in TERMINALS if n in b.used}
    terminals["WS"] = Terminal("WS", r"[ \t\f\r\n]+")
    terminals["COMMENT"] = Terminal("COMMENT", r"#[^\n]*")
    what = f"library `{library.library}`" + (f", scene `{scene.scene}`" if scene else "")
    comment = [f"The LiLo task language specialised to {what}."]
    if hand:
        comment.append("Hand discipline encoded: every segment leaves the hand empty (pick -> place pairs).")
    return GrammarModel("start", rules, terminals, ("WS", "COMMENT"), comment)
