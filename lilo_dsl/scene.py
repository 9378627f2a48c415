"""Scene manifests: the objects of one scene, their categories and kinds, and facts true at the start."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, field_validator

from .kinds import KINDS, Kind
from .layout import Layout, check_layout, short_distractors
from .yamlio import ConfigError, Located, read_yaml, validate

__all__ = ["KINDS", "Fact", "Kind", "Scene", "SceneObject", "load_scene", "scene_from"]
_FACT = re.compile(r"\s*([A-Za-z_][A-Za-z0-9_]*)\s*\(\s*([A-Za-z0-9_,\s]*)\)\s*")
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


class SceneObject(BaseModel):
    """One object instance: its category (``black_bowl``), kinds, and the words that name it."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    category: str
    kinds: tuple[Kind, ...]
    label: str | None = Field(default=None, description="Words for instructions; default: the category.")

    @property
    def words(self) -> str:
        """How instructions name the object (``black bowl``)."""
        return self.label or self.category.replace("_", " ")


class Fact(BaseModel):
    """A predicate over objects, true at the start of the scene (``open(bottom_drawer)``)."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    predicate: str
    args: tuple[str, ...]

    def __str__(self) -> str:
        return f"{self.predicate}({', '.join(self.args)})"


class Scene(BaseModel):
    """A scene manifest. Other top-level keys are kept (``extras``) and ignored here.

    A scene with a ``layout:`` is one the simulator can build: :func:`scene_from` checks that it can.
    """

    model_config = ConfigDict(frozen=True, extra="allow")

    scene: str
    description: str | None = None
    objects: dict[str, SceneObject]
    initial: tuple[Fact, ...] = ()
    layout: Layout | None = Field(default=None, description="Where the simulator puts everything.")
    _source: Located | None = PrivateAttr(default=None)
    _warnings: tuple[tuple[int, int, str], ...] = PrivateAttr(default=())

    @field_validator("objects")
    @classmethod
    def _names(cls, v: dict[str, SceneObject]) -> dict[str, SceneObject]:
        for name in v:
            if not _NAME.fullmatch(name):
                raise ValueError(f"object name `{name}` is not a NAME ([A-Za-z_][A-Za-z0-9_]*)")
        return v

    @field_validator("initial", mode="before")
    @classmethod
    def _facts(cls, v: Any) -> Any:
        if not isinstance(v, list):
            return v
        out: list[Any] = []
        for item in v:
            if isinstance(item, str):
                m = _FACT.fullmatch(item)
                if m is None:
                    raise ValueError(f"`{item}` is not a fact like `open(bottom_drawer)`")
                args = tuple(a.strip() for a in m.group(2).split(",") if a.strip())
                out.append({"predicate": m.group(1), "args": args})
            else:
                out.append(item)
        return out

    def by_category(self) -> dict[str, list[str]]:
        """Category → instance names, in manifest order."""
        cats: dict[str, list[str]] = {}
        for name, obj in self.objects.items():
            cats.setdefault(obj.category, []).append(name)
        return cats

    @property
    def extras(self) -> dict[str, Any]:
        """Top-level keys the checker ignores."""
        return dict(self.__pydantic_extra__ or {})

    @property
    def source(self) -> Located | None:
        """The located YAML document the scene was loaded from (file and key positions), if any."""
        return self._source

    @property
    def warnings(self) -> tuple[tuple[int, int, str], ...]:
        """What the loader found that does not stop the scene from loading, as (line, column, message)
        of its YAML key: a layout that places fewer distractors than ``count``'s low end
        (:func:`lilo_dsl.layout.short_distractors`)."""
        return self._warnings

    def where(self, loc: tuple[str | int, ...]) -> tuple[str, int, int]:
        """(file, line, column) of the manifest key at ``loc`` (``("layout", "place", "plate_1")``)."""
        if self._source is None:
            return f"<scene {self.scene}>", 1, 1
        return (self._source.file, *self._source.where(loc))


def load_scene(path: Path) -> Scene:
    """Load and validate a scene manifest; problems raise :class:`ConfigError` with lines and keys."""
    doc = read_yaml(path)
    return scene_from(doc)


def scene_from(doc: Located) -> Scene:
    """Validate an already loaded document as a scene, checking facts against its objects."""
    scene = validate(Scene, doc)
    problems = []
    for i, fact in enumerate(scene.initial):
        for arg in fact.args:
            if arg not in scene.objects:
                line, col = doc.where(("initial", i))
                problems.append((line, col, f"`initial.{i}`: unknown object `{arg}` in `{fact}`"))
    if scene.layout is not None:
        for loc, message in check_layout(scene.scene, scene.objects, scene.layout):
            problems.append((*doc.where(loc), message))
    if problems:
        raise ConfigError(doc.file, sorted(problems))
    scene._source = doc
    if scene.layout is not None:
        short = short_distractors(scene.scene, scene.objects, scene.layout)
        scene._warnings = tuple(sorted((*doc.where(loc), message) for loc, message in short))
    return scene
