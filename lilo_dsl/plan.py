"""The checked plan: numbered steps with resolved objects, parameters, hand states and backtrack
targets, and the control structure (sequences, alternatives, groups) that the interpreter walks."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field

from . import ast

OnFail = Literal["recover", "retry", "backtrack", "skip", "fail"]
ParamValue = float | int | bool | str | tuple[float, ...]


class Frozen(BaseModel):
    """Base of plan models: frozen, unknown fields rejected."""

    model_config = ConfigDict(frozen=True, extra="forbid")


class Check(Frozen):
    """One resolved success check of a step: a predicate over instance names."""

    predicate: str
    args: tuple[str, ...]
    min_rise_m: float | None = None
    settled: bool = False


class PlanStep(Frozen):
    """One step: a skill call α(o, ρ) resolved against the scene and the skill library."""

    index: int = Field(description="Step number, 1..N in source order.")
    text: str = Field(description="The call as written in the source.")
    span: ast.Span
    skill: str
    objects: tuple[str, ...] = Field(description="Resolved instance names of the object arguments.")
    categories: tuple[str | None, ...] = Field(
        description="Categories of the objects (None without a scene)."
    )
    params: dict[str, ParamValue] = Field(description="Keyword parameters, defaults filled in.")
    retries: int
    on_fail: OnFail = "recover"
    timeout_s: float | None = None
    reference: str | None = Field(description="The object whose frame the skill acts in.")
    approach_offset_m: tuple[float, float, float]
    instruction: str
    success: tuple[Check, ...]
    hand_before: str | None = Field(description="The object held before the step (None: empty hand).")
    hand_after: str | None
    needs_held: str | None = Field(description="The object the step needs in the hand (a place's object).")
    backtrack_to: int | None = Field(description="The step that put needs_held in the hand on the path.")
    groups: tuple[int, ...] = Field(default=(), description="Enclosing group ids, outermost first.")
    alternative: tuple[int, int] | None = Field(
        default=None, description="(alternatives id, choice index) of the innermost enclosing choice."
    )


class StepNode(Frozen):
    """A leaf of the control structure: step ``index``."""

    kind: Literal["step"] = "step"
    index: int


class SeqNode(Frozen):
    """Items run in order."""

    kind: Literal["seq"] = "seq"
    items: tuple[PlanNode, ...]


class AltNode(Frozen):
    """Fallback alternatives: the next choice runs when the current one is exhausted."""

    kind: Literal["alt"] = "alt"
    id: int
    choices: tuple[PlanNode, ...]


class GroupNode(Frozen):
    """A group: its body restarts, failure counts reset, up to ``retries`` times."""

    kind: Literal["group"] = "group"
    id: int
    retries: int = 0
    body: SeqNode
    span: ast.Span


PlanNode = Annotated[StepNode | SeqNode | AltNode | GroupNode, Field(discriminator="kind")]


class Budget(Frozen):
    """Caps on a run: step executions and wall time (LANGUAGE.md §5 rule 5)."""

    attempts: int
    time_s: float | None = None


class Plan(Frozen):
    """A program checked against its scene and skill library, ready to run."""

    file: str
    task: str | None
    title: str | None
    scene: str | None
    library: str
    steps: tuple[PlanStep, ...]
    root: SeqNode
    goal: ast.Cond | None
    budget: Budget
    initial_hand: str | None = None

    def step(self, index: int) -> PlanStep:
        """Step ``index`` (1-based)."""
        return self.steps[index - 1]


for _m in (SeqNode, AltNode, GroupNode, Plan):
    _m.model_rebuild()
