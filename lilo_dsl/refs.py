"""The checker's object references: names resolved to the scene's instances (L201, L202), and the kinds
of the objects a call or a goal names checked against what its skill's parameters and predicates need,
with room beside a fixed target for a side relation (L203)."""

from __future__ import annotations

from difflib import get_close_matches

from . import ast
from .diagnostics import Diagnostic, Edit, Suggestion
from .plan import ParamValue
from .scene import Scene
from .sides import SIDES, no_room_beside
from .skills import PredicateDef, SkillDef, SkillLibrary


class References:
    """Diagnostics of one file, and the object-reference checks that emit them; the checker extends it."""

    def __init__(self, file: str, source: ast.SourceMap, scene: Scene | None, library: SkillLibrary) -> None:
        self.file = file
        self.src = source
        self.scene = scene
        self.lib = library
        self.diags: list[Diagnostic] = []
        self.categories = scene.by_category() if scene else {}
        self.names = sorted({*scene.objects, *self.categories}) if scene else []

    def emit(self, code: str, message: str, node: ast.Node, **kw: object) -> None:
        self.diags.append(Diagnostic.at(self.file, code, message, self.src.of(node), **kw))  # type: ignore[arg-type]

    def replace(self, node: ast.Node, text: str, message: str, *, safe: bool) -> Suggestion:
        return Suggestion(message=message, edits=(Edit.replace(self.src.of(node), text),), safe=safe)

    def resolve(self, ident: ast.Ident) -> str | None:
        """The instance an object reference names, or None after reporting L201/L202."""
        if self.scene is None:
            return ident.name
        if ident.name in self.scene.objects:
            return ident.name
        instances = self.categories.get(ident.name)
        if instances and len(instances) == 1:
            return instances[0]
        if instances:
            listed = ", ".join(f"`{i}`" for i in instances)
            self.emit(
                "L202",
                f"`{ident.name}` is ambiguous: the scene has {len(instances)} objects of that category",
                ident,
                suggestions=[self.replace(ident, i, f"use `{i}`", safe=False) for i in instances],
                help=f"name one instance: {listed}",
            )
            return None
        # A category and its only instance name one object: suggest it once.
        close: list[str] = []
        named: set[str] = set()
        for candidate in get_close_matches(ident.name, self.names, n=6, cutoff=0.6):
            instance = self._instance(candidate)
            if instance not in named and len(close) < 3:
                named.add(instance)
                close.append(candidate)
        self.emit(
            "L201",
            f"unknown object `{ident.name}` in scene `{self.scene.scene}`",
            ident,
            suggestions=[self.replace(ident, c, f"did you mean `{c}`?", safe=len(close) == 1) for c in close],
            help=None
            if close
            else f"the scene's objects are {', '.join(f'`{n}`' for n in self.scene.objects)}",
        )
        return None

    def _instance(self, name: str) -> str:
        """The instance ``name`` resolves to (itself when it is an instance or an ambiguous category)."""
        instances = self.categories.get(name)
        if self.scene is None or name in self.scene.objects or not instances or len(instances) > 1:
            return name
        return instances[0]

    def kinds_fit(
        self, ident: ast.Ident, instance: str, kinds: tuple[str, ...], skill: str, param: str
    ) -> bool:
        if self.scene is None:
            return True
        obj = self.scene.objects[instance]
        for k in kinds:
            if k in obj.kinds:
                return True
        have = ", ".join(obj.kinds) or "no kinds"
        need = " or ".join(kinds)
        self.emit(
            "L203",
            f"`{instance}` ({have}) cannot be `{param}` of `{skill}`, which needs {need}",
            ident,
        )
        return False

    def holds_for(
        self, predicate: str, pred: PredicateDef, i: int, instance: str, where: ast.Node, context: str
    ) -> bool:
        """Whether ``instance`` has a kind that argument ``i`` of ``predicate`` needs; else an L203."""
        need = pred.needs(i)
        if self.scene is None or not need:
            return True
        have = self.scene.objects[instance].kinds
        if any(k in have for k in need):
            return True
        fits = [
            name
            for name, other in self.lib.predicates.items()
            if name != predicate and other.arity == pred.arity and any(k in have for k in other.needs(i))
        ]
        self.emit(
            "L203",
            f"`{predicate}` cannot hold for `{instance}` ({', '.join(have) or 'no kinds'}) in {context}:"
            f" its argument {i + 1} needs {' or '.join(need)}",
            where,
            help=f"for `{instance}` use {' or '.join(f'`{f}`' for f in fits)}" if fits else None,
        )
        return False

    def relations_hold(
        self, call: ast.Call, skill: SkillDef, resolved: dict[str, str], params: dict[str, ParamValue]
    ) -> bool:
        """Whether the skill's success checks can hold for the resolved objects (``place(x, plate_1,
        relation=in)`` cannot: a plate is no container); an L203 for each that cannot."""
        ok = True
        given = {kw.name.name: kw for kw in call.args if isinstance(kw, ast.KwArg)}
        for check in skill.success:
            predicate = check.predicate.format(**{k: str(v) for k, v in params.items()})
            pred = self.lib.predicates.get(predicate)
            if pred is None:
                continue
            keyword = check.predicate.strip("{}") if check.predicate.startswith("{") else None
            for i, param in enumerate(check.args):
                inst = resolved.get(param)
                if inst is None:
                    continue
                node: ast.Node = given[keyword].value if keyword in given else call
                if not self.holds_for(predicate, pred, i, inst, node, f"`{call.skill.name}`"):
                    ok = False
            insts = [resolved.get(param) for param in check.args]
            if ok and len(insts) == 2 and None not in insts:
                node = given[keyword].value if keyword in given else call
                ok = self.room_beside(predicate, insts, node, f"`{call.skill.name}`")
        return ok

    def room_beside(self, predicate: str, instances: list[str | None], where: ast.Node, context: str) -> bool:
        """Whether a side relation to a fixed object has room on the table (:mod:`lilo_dsl.sides`); else an
        L203."""
        obj, target = instances
        if self.scene is None or obj is None or target is None:
            return True
        reason = no_room_beside(self.scene, predicate, obj, target)
        if reason is None:
            return True
        other = next((side for side in SIDES if side != predicate), None)
        room = other is not None and no_room_beside(self.scene, other, obj, target) is None
        self.emit(
            "L203",
            f"`{predicate}` cannot hold for `{target}` in {context}: {reason}",
            where,
            help=f"the table has room `{other}` of `{target}`" if room else None,
        )
        return False
