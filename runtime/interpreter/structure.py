"""Navigation over a plan's control structure: the first step of a construct, the step after a step,
and the alternatives and groups around a step, innermost first.

The alternatives' current choices live here: a fallback moves an alternative to its next choice for
the rest of the run (or until a group around it restarts), so running into it again runs that choice.
"""

from __future__ import annotations

from dataclasses import dataclass

from lilo_dsl.plan import AltNode, GroupNode, Plan, PlanNode, SeqNode, StepNode

Node = StepNode | SeqNode | AltNode | GroupNode


@dataclass(frozen=True)
class AltFrame:
    """Step lies in choice ``choice`` of alternatives ``node``."""

    node: AltNode
    choice: int


@dataclass(frozen=True)
class GroupFrame:
    """Step lies in group ``node``."""

    node: GroupNode


Frame = AltFrame | GroupFrame


class Structure:
    """The control structure of one plan, with the run-time state of its alternatives and groups."""

    def __init__(self, plan: Plan) -> None:
        self.root = plan.root
        self._parent: dict[int, tuple[Node, int]] = {}
        self._steps: dict[int, StepNode] = {}
        self.group_steps: dict[int, list[int]] = {}
        self._inner_alts: dict[int, list[int]] = {}
        self._inner_groups: dict[int, list[int]] = {}
        self.current: dict[int, int] = {}
        self.restarts: dict[int, int] = {}
        self._index(self.root, [])

    def _index(self, node: Node, groups: list[int]) -> None:
        if isinstance(node, StepNode):
            self._steps[node.index] = node
            for gid in groups:
                self.group_steps[gid].append(node.index)
            return
        children: tuple[PlanNode, ...]
        if isinstance(node, SeqNode):
            children = node.items
        elif isinstance(node, AltNode):
            self.current[node.id] = 0
            for gid in groups:
                self._inner_alts[gid].append(node.id)
            children = node.choices
        else:
            self.restarts[node.id] = 0
            for gid in groups:
                self._inner_groups[gid].append(node.id)
            self.group_steps[node.id], self._inner_alts[node.id], self._inner_groups[node.id] = [], [], []
            groups = [*groups, node.id]
            children = (node.body,)
        for pos, child in enumerate(children):
            self._parent[id(child)] = (node, pos)
            self._index(child, groups)

    def first(self, node: Node | None = None) -> int | None:
        """The first step run when control enters ``node`` (default: the program); None if it is empty."""
        node = self.root if node is None else node
        while not isinstance(node, StepNode):
            if isinstance(node, SeqNode):
                if not node.items:
                    return None
                node = node.items[0]
            elif isinstance(node, AltNode):
                node = node.choices[self.current[node.id]]
            else:
                node = node.body
        return node.index

    def after(self, step: int) -> int | None:
        """The step that runs when ``step`` succeeds, or None when the chain is done."""
        node: Node = self._steps[step]
        while id(node) in self._parent:
            parent, pos = self._parent[id(node)]
            if isinstance(parent, SeqNode) and pos + 1 < len(parent.items):
                return self.first(parent.items[pos + 1])
            node = parent
        return None

    def frames(self, step: int) -> list[Frame]:
        """The alternatives and groups around ``step``, innermost first."""
        out: list[Frame] = []
        node: Node = self._steps[step]
        while id(node) in self._parent:
            parent, pos = self._parent[id(node)]
            if isinstance(parent, AltNode):
                out.append(AltFrame(parent, pos))
            elif isinstance(parent, GroupNode):
                out.append(GroupFrame(parent))
            node = parent
        return out

    def innermost_group(self, step: int) -> GroupNode | None:
        """The innermost group around ``step``, if any."""
        return next((f.node for f in self.frames(step) if isinstance(f, GroupFrame)), None)

    def fall_back(self, frame: AltFrame) -> int | None:
        """Move ``frame``'s alternatives to the choice after the one the step was in; its first step.

        None (and no change) when that was the last choice.
        """
        aid = frame.node.id
        nxt = max(frame.choice, self.current[aid]) + 1
        if nxt >= len(frame.node.choices):
            return None
        self.current[aid] = nxt
        return self.first(frame.node.choices[nxt])

    def restart(self, group: GroupNode) -> int | None:
        """Count a restart of ``group`` if it has restarts left, resetting what lies inside; its first step.

        The alternatives inside go back to their first choice and the groups inside to no restarts;
        the caller resets the failure counts of :attr:`group_steps`. None when no restart is left.
        """
        if self.restarts[group.id] >= group.retries:
            return None
        self.restarts[group.id] += 1
        for aid in self._inner_alts[group.id]:
            self.current[aid] = 0
        for gid in self._inner_groups[group.id]:
            self.restarts[gid] = 0
        return self.first(group)
