"""Safe YAML loading that remembers where every key sits, so validation errors name file, line and key."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

import yaml
from pydantic import BaseModel, ValidationError

from .errors import LiloError
from .textio import read_text

Loc = tuple[str | int, ...]
M = TypeVar("M", bound=BaseModel)
# libyaml's loader where it is built in (about 8x faster); both keep the marks of every node.
_LOADER: Any = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class ConfigError(LiloError):
    """A YAML file is unreadable or does not fit its schema; ``problems`` holds (line, column, message)."""

    def __init__(self, file: str, problems: list[tuple[int, int, str]]) -> None:
        self.file = file
        self.problems = problems
        lines = [f"{file}:{line}:{col}: {msg}" for line, col, msg in problems]
        super().__init__("\n".join(lines))


@dataclass
class Located:
    """A YAML document as Python data, with the (line, column) of every mapping key and item."""

    data: Any
    file: str
    marks: dict[Loc, tuple[int, int]] = field(default_factory=dict)

    def where(self, loc: Loc) -> tuple[int, int]:
        """The closest recorded (line, column) for ``loc``, walking up to its parents."""
        while loc:
            if loc in self.marks:
                return self.marks[loc]
            loc = loc[:-1]
        return self.marks.get((), (1, 1))


MAX_NODES = 100_000
"""More YAML nodes than this in one file is refused (no scene or library comes close)."""


def _walk(root: yaml.Node, marks: dict[Loc, tuple[int, int]], problems: list[tuple[int, int, str]]) -> None:
    """Record the position of every key and item; aliases (a node reached twice) and duplicate keys
    are problems. Iterative, so deep documents cannot exhaust the stack."""
    seen: set[int] = set()
    stack: list[tuple[yaml.Node, Loc]] = [(root, ())]
    while stack:
        node, loc = stack.pop()
        if id(node) in seen:
            mark = node.start_mark
            problems.append(
                (mark.line + 1, mark.column + 1, "YAML anchors and aliases are not supported here")
            )
            return
        seen.add(id(node))
        if len(seen) > MAX_NODES:
            problems.append((1, 1, f"the document has more than {MAX_NODES:,} nodes"))
            return
        marks.setdefault(loc, (node.start_mark.line + 1, node.start_mark.column + 1))
        if isinstance(node, yaml.MappingNode):
            names: set[str] = set()
            for key, value in node.value:
                name = str(key.value)
                if name in names:
                    problems.append(
                        (key.start_mark.line + 1, key.start_mark.column + 1, f"duplicate key `{name}`")
                    )
                names.add(name)
                marks[(*loc, name)] = (key.start_mark.line + 1, key.start_mark.column + 1)
                stack.append((value, (*loc, name)))
        elif isinstance(node, yaml.SequenceNode):
            stack.extend((item, (*loc, i)) for i, item in enumerate(node.value))


def load_yaml(text: str, file: str) -> Located:
    """Parse YAML text with the safe loader (no tags that build objects) and record key positions."""
    try:
        loader = _LOADER(text)
        try:
            node = loader.get_single_node()
            marks: dict[Loc, tuple[int, int]] = {}
            problems: list[tuple[int, int, str]] = []
            if node is not None:
                _walk(node, marks, problems)
            if problems:
                raise ConfigError(file, problems)
            data = loader.construct_document(node) if node is not None else None
        finally:
            loader.dispose()
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        line, col = (mark.line + 1, mark.column + 1) if mark is not None else (1, 1)
        raise ConfigError(file, [(line, col, f"invalid YAML: {e.problem or e.context}")]) from None
    except yaml.YAMLError as e:
        raise ConfigError(file, [(1, 1, f"invalid YAML: {e}")]) from None
    return Located(data, file, marks)


def read_yaml(path: Path) -> Located:
    """Read and parse a YAML file; an unreadable file is a :class:`ConfigError` too."""
    try:
        text = read_text(path)
    except OSError as e:
        raise ConfigError(str(path), [(1, 1, f"cannot read the file: {e.strerror or e}")]) from None
    except UnicodeDecodeError as e:
        raise ConfigError(str(path), [(1, 1, f"cannot read the file: {e}")]) from None
    return load_yaml(text, str(path))


def validate(model: type[M], doc: Located) -> M:
    """Validate a located document against ``model``; every error names its line and key path."""
    if not isinstance(doc.data, dict):
        raise ConfigError(doc.file, [(1, 1, "expected a mapping at the top level")])
    try:
        return model.model_validate(doc.data)
    except ValidationError as e:
        problems = []
        for err in e.errors():
            loc = tuple(err["loc"])
            line, col = doc.where(loc)
            key = ".".join(str(p) for p in loc) or "(top level)"
            msg = err["msg"]
            if err["type"] == "extra_forbidden":
                msg = "unknown key"
            problems.append((line, col, f"`{key}`: {msg}"))
        raise ConfigError(doc.file, sorted(problems)) from None
