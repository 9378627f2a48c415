"""Skill libraries: each skill's parameters and kinds, its hand rule, success check, approach offset,
instruction template and default retries (LANGUAGE.md §3)."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from .scene import Kind
from .yamlio import read_yaml, validate

ValueType = Literal["length", "angle", "time", "number", "int", "bool", "string", "choice"]
_ALIAS = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_HAND = re.compile(r"(empty|any|unchanged)|holding\((\w+)\)")


class Strict(BaseModel):
    """Base of the library models: frozen, unknown keys rejected."""

    model_config = ConfigDict(frozen=True, extra="forbid")


class Param(Strict):
    """A positional object parameter; the object must have at least one of ``kinds``."""

    name: str
    kinds: tuple[Kind, ...]
    doc: str | None = None


class KindDefault(Strict):
    """A keyword default chosen by the kinds of an object argument (``place``'s ``relation``)."""

    param: str
    by_kind: dict[Kind, str]
    otherwise: str


class Keyword(Strict):
    """A keyword parameter of a skill: its type, its choices and its default."""

    type: ValueType
    choices: tuple[str, ...] = ()
    default: float | int | bool | str | None = None
    default_from: KindDefault | None = None
    doc: str | None = None


class Hand(Strict):
    """The symbolic hand rule: ``empty``, ``any`` or ``holding(param)`` before; after, also ``unchanged``."""

    before: str = "any"
    after: str = "unchanged"

    @model_validator(mode="after")
    def _syntax(self) -> Hand:
        for value, allowed in ((self.before, ("empty", "any")), (self.after, ("empty", "unchanged"))):
            m = _HAND.fullmatch(value)
            if m is None or (m.group(1) is not None and m.group(1) not in allowed):
                raise ValueError(f"`{value}` is not one of {', '.join(allowed)} or holding(PARAM)")
        return self

    @staticmethod
    def held(rule: str) -> str | None:
        """The parameter named by ``holding(param)``, else None."""
        m = _HAND.fullmatch(rule)
        return m.group(2) if m else None


class Success(Strict):
    """The geometric success check: a predicate over parameters (``{relation}`` names a keyword)."""

    predicate: str
    args: tuple[str, ...]
    min_rise_m: float | None = Field(default=None, description="For lifted: rise over the start height.")
    settled: bool = Field(default=False, description="Also require the object at rest, gripper open.")


class Approach(Strict):
    """Where the reach ends: ``T_approach = T_obj(yaw only) · T_offset``, the gripper face-down.

    ``offset_m`` is the translation in the reference object's frame, in metres; ``by_keyword`` gives
    other offsets for some keyword values (``relation: {right_of: [...]}``); ``categories`` per
    reference-object category.
    """

    frame: str
    offset_m: tuple[float, float, float]
    by_keyword: dict[str, dict[str, tuple[float, float, float]]] = {}
    categories: dict[str, tuple[float, float, float]] = {}

    def offset(self, category: str, keywords: dict[str, object]) -> tuple[float, float, float]:
        """The offset for a reference object of ``category`` and the call's keyword values."""
        for name, table in self.by_keyword.items():
            value = keywords.get(name)
            if isinstance(value, str) and value in table:
                return table[value]
        return self.categories.get(category, self.offset_m)


class SkillDef(Strict):
    """One skill of the library."""

    doc: str
    params: tuple[Param, ...]
    keywords: dict[str, Keyword] = {}
    hand: Hand = Hand()
    success: tuple[Success, ...]
    approach: Approach
    instruction: str = Field(description="Template: {param} is the object's words, {keyword} its value's.")
    retries: int | None = Field(default=None, ge=0)
    aliases: tuple[str, ...] = Field(
        default=(),
        description="Other names planners use for the skill (grab, pick_up); repair maps them to it. "
        "The checker does not accept them: a program names the skill.",
    )

    @model_validator(mode="after")
    def _references(self) -> SkillDef:
        names = {p.name for p in self.params}
        for rule in (self.hand.before, self.hand.after):
            held = Hand.held(rule)
            if held is not None and held not in names:
                raise ValueError(f"hand rule `{rule}` names no parameter")
        if self.approach.frame not in names:
            raise ValueError(f"approach frame `{self.approach.frame}` is not a parameter")
        for check in self.success:
            for arg in check.args:
                if arg not in names:
                    raise ValueError(f"success argument `{arg}` is not a parameter")
        for name in self.approach.by_keyword:
            if name not in self.keywords:
                raise ValueError(f"approach.by_keyword names `{name}`, which is not a keyword")
        return self


class PredicateDef(Strict):
    """A predicate usable in ``goal``: its arity and what it means."""

    arity: int = Field(ge=0)
    doc: str


class CatalogueEntry(Strict):
    """A benchmark skill (S1…S22): the call that names it, in a scene, after an optional set-up chain."""

    title: str
    scene: str
    call: str
    setup: str | None = None


class SkillLibrary(Strict):
    """A whole skill library (``skills/NAME.yaml``)."""

    library: str
    version: int = 1
    description: str | None = None
    retries: int = Field(default=3, ge=0, description="Default retries of every step.")
    skills: dict[str, SkillDef]
    predicates: dict[str, PredicateDef]
    relation_words: dict[str, str] = Field(
        default={}, description="How instructions say a relation value (right_of: to the right of)."
    )
    catalogue: dict[str, CatalogueEntry] = Field(default={}, description="Benchmark skills by id (S1…).")

    @model_validator(mode="after")
    def _aliases(self) -> SkillLibrary:
        owner: dict[str, str] = {name.lower(): name for name in self.skills}
        for name, skill in self.skills.items():
            for alias in skill.aliases:
                if not _ALIAS.fullmatch(alias):
                    raise ValueError(f"alias `{alias}` of `{name}` is not a NAME ([A-Za-z_][A-Za-z0-9_]*)")
                other = owner.setdefault(alias.lower(), name)
                if other != name:
                    raise ValueError(f"alias `{alias}` of `{name}` is also the name or an alias of `{other}`")
        return self

    def by_alias(self, name: str) -> str | None:
        """The skill that ``name`` names in any case, or that declares it as an alias; None for neither."""
        low = name.lower()
        for skill, d in self.skills.items():
            if skill.lower() == low or any(a.lower() == low for a in d.aliases):
                return skill
        return None


def load_library(path: Path) -> SkillLibrary:
    """Load and validate a skill library; problems raise ConfigError with lines and keys."""
    return validate(SkillLibrary, read_yaml(path))
