"""Finding and loading the scene manifests and skill libraries a program names, with a cache."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

from .ast import Span
from .diagnostics import Diagnostic
from .resources import resource_dir
from .scene import Scene, scene_from
from .skills import SkillLibrary
from .yamlio import ConfigError, Located, read_yaml, validate

DEFAULT_LIBRARY = "libero"
T = TypeVar("T", Scene, SkillLibrary)
_START = Span(line=1, column=1, end_line=1, end_column=2, start=0, end=0)


def shipped_scene(name: str) -> Path:
    """The path of a scene manifest the package ships (it may not exist)."""
    return resource_dir("tasks") / "scenes" / f"{name}.yaml"


def shipped_library(name: str) -> Path:
    """The path of a skill library the package ships (it may not exist)."""
    return resource_dir("skills") / f"{name}.yaml"


class Worlds:
    """Loads scenes and skill libraries by path or by name, once each per (path, mtime)."""

    def __init__(self) -> None:
        self._scenes: dict[tuple[Path, float], Scene | ConfigError] = {}
        self._libraries: dict[tuple[Path, float], SkillLibrary | ConfigError] = {}
        self._found: dict[tuple[str, Path | None, str | None, Path], Path] = {}
        """Where a (kind, path, name, program directory) look-up found its file (it stays valid while
        the file exists: :meth:`_load` stats it on every use)."""

    def scene(
        self, path: Path | None, name: str | None, base: Path, file: str, where: Span | None
    ) -> tuple[Scene | None, list[Diagnostic]]:
        """The scene for ``--scene PATH`` or a ``scene NAME`` header (beside the program, then shipped)."""
        if path is None and name is None:
            return None, []
        known = self._found.get(("scene", path, name, base))
        if known is not None:
            return _with_warnings(self._load(self._scenes, known, scene_from, "E002"))
        candidates = (
            [path] if path is not None else [base / "scenes" / f"{name}.yaml", shipped_scene(name or "")]
        )
        what = f"scene manifest `{path}`" if path else f"scene `{name}`"
        found, missing = _find(candidates, what, file, where)
        if found is None:
            return None, missing
        self._found[("scene", path, name, base)] = found
        return _with_warnings(self._load(self._scenes, found, scene_from, "E002"))

    def library(
        self, path: Path | None, name: str | None, base: Path, file: str, where: Span | None
    ) -> tuple[SkillLibrary | None, list[Diagnostic]]:
        """The library for ``--skills PATH``, a ``skills NAME`` header, or the default ``libero``."""
        known = self._found.get(("skills", path, name, base))
        if known is not None:
            return self._load(self._libraries, known, _library_from, "E003")
        if path is not None:
            candidates = [path]
        else:
            lib = name or DEFAULT_LIBRARY
            candidates = [base / "skills" / f"{lib}.yaml", shipped_library(lib)]
            if name is None:
                candidates = candidates[1:]
        what = f"skill library `{path}`" if path else f"skill library `{name or DEFAULT_LIBRARY}`"
        found, missing = _find(candidates, what, file, where)
        if found is None:
            return None, missing
        self._found[("skills", path, name, base)] = found
        return self._load(self._libraries, found, _library_from, "E003")

    def found(self, kind: str, path: Path | None, name: str | None, base: Path) -> Path | None:
        """The file an earlier :meth:`scene` (``kind="scene"``) or :meth:`library` (``"skills"``) look-up
        with the same arguments loaded, or None (editors use it to jump to an object's line)."""
        return self._found.get((kind, path, name, base))

    @staticmethod
    def _load(
        cache: dict[tuple[Path, float], T | ConfigError],
        found: Path,
        build: Callable[[Located], T],
        code: str,
    ) -> tuple[T | None, list[Diagnostic]]:
        try:
            key = (found, found.stat().st_mtime)
        except OSError as e:
            return None, [Diagnostic.at(str(found), "E001", f"cannot read `{found}`: {e.strerror}", _START)]
        item = cache.get(key)
        if item is None:
            try:
                item = build(read_yaml(found))
            except ConfigError as e:
                item = e
            cache[key] = item
        if isinstance(item, ConfigError):
            return None, config_diagnostics(item, code)
        return item, []


def config_diagnostics(error: ConfigError, code: str = "E002") -> list[Diagnostic]:
    """The problems of a YAML file as error diagnostics at their lines (``E002`` scene, ``E003`` library)."""
    return [
        Diagnostic(
            file=error.file,
            code=code,
            severity="error",
            message=msg,
            line=line,
            column=col,
            end_line=line,
            end_column=col + 1,
        )
        for line, col, msg in error.problems
    ]


def _with_warnings(loaded: tuple[Scene | None, list[Diagnostic]]) -> tuple[Scene | None, list[Diagnostic]]:
    """A loaded scene with its :attr:`Scene.warnings` added to the diagnostics, as ``W002`` at their
    lines of the manifest."""
    scene, diagnostics = loaded
    if scene is None:
        return loaded
    file = scene.source.file if scene.source else f"<scene {scene.scene}>"
    return scene, [
        *diagnostics,
        *(
            Diagnostic(
                file=file,
                code="W002",
                severity="warning",
                message=message,
                line=line,
                column=col,
                end_line=line,
                end_column=col + 1,
            )
            for line, col, message in scene.warnings
        ),
    ]


def _library_from(doc: Located) -> SkillLibrary:
    return validate(SkillLibrary, doc)


def _distinct(paths: list[Path]) -> list[Path]:
    """``paths`` without repeats of the same file (``tasks/scenes`` is both beside and shipped)."""
    seen: set[Path] = set()
    out: list[Path] = []
    for path in paths:
        key = path.resolve()
        if key not in seen:
            seen.add(key)
            out.append(path)
    return out


def _find(
    candidates: list[Path], what: str, file: str, where: Span | None
) -> tuple[Path | None, list[Diagnostic]]:
    """The first existing file of ``candidates``, or an E001 diagnostic naming every place looked in."""
    candidates = _distinct(candidates)
    found = next((c for c in candidates if c.is_file()), None)
    if found is not None:
        return found, []
    looked = ", ".join(f"`{c}`" for c in candidates)
    return None, [
        Diagnostic.at(file, "E001", f"cannot find the {what} (looked for {looked})", where or _START)
    ]
