"""What repair reads from a checked program: its calls, the hand before each, the goal's atoms, and
which instance the rest of the program says belongs at an argument."""

from __future__ import annotations

from .. import ast
from ..check import CheckResult
from ..scene import Scene
from ..skills import Hand, SkillLibrary

__all__ = ["ProgramContext"]


class ProgramContext:
    """The parsed program of a check result, its scene and library, and the questions fixes ask of them."""

    def __init__(self, result: CheckResult, scene: Scene | None, library: SkillLibrary | None) -> None:
        self.r = result
        self.program = result.program
        self.scene = result.scene or scene
        self.lib = result.library or library
        self.calls = self.program.calls() if self.program else []

    def resolve(self, name: str) -> str | None:
        """The instance ``name`` refers to (itself, or a category's one instance), or None."""
        if self.scene is None:
            return name
        if name in self.scene.objects:
            return name
        found = self.scene.by_category().get(name, [])
        return found[0] if len(found) == 1 else None

    def call_at(self, offset: int) -> ast.Call | None:
        """The call whose skill name starts at ``offset``."""
        return next((c for c in self.calls if c.skill.start == offset), None)

    def arg_at(self, offset: int) -> tuple[ast.Call, int] | None:
        """(the call, the argument's index) of the object argument that starts at ``offset``."""
        for c in self.calls:
            for i, a in enumerate(c.objects):
                if a.start == offset:
                    return c, i
        return None

    def hand_before(self, call: ast.Call) -> tuple[str | None, bool]:
        """(what the hand holds before ``call`` walking the calls in order, whether that is certain)."""
        if self.lib is None:
            return None, False
        hand: str | None = None
        for c in self.calls:
            if c is call:
                return hand, True
            skill = self.lib.skills.get(c.skill.name)
            if skill is None:
                return None, False
            names = {p.name: a.name for p, a in zip(skill.params, c.objects, strict=False)}
            held = Hand.held(skill.hand.after)
            if held is not None:
                hand = names.get(held)
            elif skill.hand.after == "empty":
                hand = None
        return None, False

    def names(self) -> list[str]:
        """Every reference the scene resolves: instance names and unambiguous categories."""
        if self.scene is None:
            return []
        cats = self.scene.by_category()
        return [*self.scene.objects, *(c for c, insts in cats.items() if len(insts) == 1)]

    def atoms(self) -> list[ast.Atom]:
        """The goal's atoms outside any ``not``."""
        goal = self.program.header("goal") if self.program else None
        out: list[ast.Atom] = []
        stack: list[ast.Cond] = [goal.cond] if goal else []
        while stack:
            c = stack.pop()
            if isinstance(c, ast.Atom):
                out.append(c)
            elif isinstance(c, ast.Not):
                continue
            else:
                stack.extend(c.operands)
        return out

    def roles(self, call: ast.Call) -> tuple[str | None, str | None, dict[str, str]]:
        """(held-before param, held-after param, param → argument as written) of a call."""
        assert self.lib is not None
        skill = self.lib.skills[call.skill.name]
        names = {p.name: a.name for p, a in zip(skill.params, call.objects, strict=False)}
        return Hand.held(skill.hand.before), Hand.held(skill.hand.after), names

    def expected_at(self, offset: int) -> str | None:
        """The instance the rest of the program says belongs at ``offset`` (an argument), if it says one."""
        if self.lib is None:
            return None
        where = self.arg_at(offset)
        if where is not None:
            call, i = where
            if call.skill.name not in self.lib.skills:
                return None
            return self.expected_arg(call, i)
        for atom in self.atoms():
            for i, a in enumerate(atom.args):
                if a.start == offset:
                    return self.expected_in_goal(atom, i)
        return None

    def expected_arg(self, call: ast.Call, i: int) -> str | None:
        """What parameter ``i`` of ``call`` must be, judging by the hand, the next steps and the goal."""
        assert self.lib is not None
        skill = self.lib.skills[call.skill.name]
        if i >= len(skill.params):
            return None
        param = skill.params[i].name
        before, after, names = self.roles(call)
        if param == before:
            hand, certain = self.hand_before(call)
            return self.resolve(hand) if certain and hand else None
        if param == after:
            later = self.calls[self.calls.index(call) + 1 :]
            for c in later:
                if c.skill.name not in self.lib.skills:
                    return None
                b, _, n = self.roles(c)
                if b is not None:
                    return self.resolve(n[b]) if b in n else None
            return None
        if before is not None and before in names and len(skill.params) == 2:
            targets = {
                self.resolve(a.args[1].name)
                for a in self.atoms()
                if len(a.args) == 2 and self.resolve(a.args[0].name) == self.resolve(names[before])
            }
            return targets.pop() if len(targets) == 1 else None
        if len(skill.params) == 1:
            preds = {c.predicate for c in skill.success}
            found = {
                self.resolve(a.args[0].name) for a in self.atoms() if a.predicate.name in preds and a.args
            }
            return found.pop() if len(found) == 1 else None
        return None

    def expected_in_goal(self, atom: ast.Atom, i: int) -> str | None:
        assert self.lib is not None
        found: set[str | None] = set()
        for c in self.calls:
            skill = self.lib.skills.get(c.skill.name)
            if skill is None or len(c.objects) != len(skill.params):
                continue
            before, _, names = self.roles(c)
            if len(atom.args) == 2 and before is not None and len(skill.params) == 2:
                other = next(p.name for p in skill.params if p.name != before)
                held, target = names[before], names[other]
                if i == 1 and self.resolve(held) == self.resolve(atom.args[0].name):
                    found.add(self.resolve(target))
                if i == 0 and self.resolve(target) == self.resolve(atom.args[1].name):
                    found.add(self.resolve(held))
            unary = len(atom.args) == 1 and len(skill.params) == 1
            if unary and atom.predicate.name in {s.predicate for s in skill.success}:
                found.add(self.resolve(c.objects[0].name))
        return found.pop() if len(found) == 1 else None

    def in_plain_group(self, call: ast.Call) -> bool:
        stack: list[ast.Chain] = [self.program.chain] if self.program and self.program.chain else []
        while stack:
            chain = stack.pop()
            for el in chain.elements:
                if el is call:
                    return True
                if isinstance(el, ast.Group):
                    stack.append(el.body)
        return False

    def spelling(self, instance: str) -> str:
        """How the program already spells references to ``instance`` (the instance name by default)."""
        for c in self.calls:
            for a in c.objects:
                if self.resolve(a.name) == instance:
                    return a.name
        return instance

    def goal_target(self, obj: str) -> str | None:
        goal = self.program.header("goal") if self.program else None
        if goal is None:
            return None
        inst = self.resolve(obj)
        targets: set[str] = set()
        stack: list[ast.Cond] = [goal.cond]
        while stack:
            c = stack.pop()
            if isinstance(c, ast.Atom):
                if len(c.args) == 2 and self.resolve(c.args[0].name) == inst:
                    targets.add(c.args[1].name)
            elif isinstance(c, ast.Not):
                continue
            else:
                stack.extend(c.operands)
        return targets.pop() if len(targets) == 1 else None
