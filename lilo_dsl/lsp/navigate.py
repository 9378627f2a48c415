"""Go-to-definition (an object to its line in the scene manifest, a skill to its library entry) and the
document's symbols (its steps, numbered as the checker numbers them, inside their groups and
alternatives)."""

from __future__ import annotations

from pathlib import Path

from lsprotocol import types
from pygls.uris import from_fs_path
from pygls.workspace import PositionCodec

from .. import ast
from ..fmt import format_call
from .analysis import Analyzer, Document
from .assist import role_at
from .positions import Positions


def definition(analyzer: Analyzer, doc: Document, offset: int, codec: PositionCodec) -> types.Location | None:
    """Where the name at ``offset`` is defined: an object's key under ``objects:`` of the scene manifest,
    a skill's key under ``skills:`` of its library, or the first line of a header's file."""
    r = role_at(doc.text, offset)
    if r is None:
        return None
    if r.role == "object" and doc.scene is not None and doc.scene_file is not None:
        name = r.word
        if name not in doc.scene.objects:
            instances = doc.scene.by_category().get(name, [])
            if len(instances) != 1:
                return None
            name = instances[0]
        return _key_location(analyzer, doc.scene_file, ("objects", name), name, codec)
    lib, lib_file = doc.library, doc.library_file
    if lib is not None and lib_file is not None:
        if r.role == "skill" and r.word in lib.skills:
            return _key_location(analyzer, lib_file, ("skills", r.word), r.word, codec)
        if r.role == "predicate" and r.word in lib.predicates:
            return _key_location(analyzer, lib_file, ("predicates", r.word), r.word, codec)
    path = {"scene": doc.scene_file, "skills": lib_file}.get(r.role)
    if path is None:
        return None
    start = types.Position(line=0, character=0)
    return types.Location(uri=_uri(path), range=types.Range(start=start, end=start))


def _uri(path: Path) -> str:
    return from_fs_path(str(path.resolve())) or str(path)


def _key_location(
    analyzer: Analyzer, path: Path, key: tuple[str, ...], name: str, codec: PositionCodec
) -> types.Location | None:
    located = analyzer.located(path)
    if located is None or key not in located.marks:
        return None
    line, column = located.marks[key]
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return None
    pos = Positions(text, codec)
    start = pos.at(line - 1, column - 1)
    end = pos.at(line - 1, column - 1 + len(name))
    return types.Location(uri=_uri(path), range=types.Range(start=start, end=end))


def symbols(doc: Document, pos: Positions) -> list[types.DocumentSymbol]:
    """The steps of the program (``3 pick(x)``), nested in their groups and alternatives."""
    program = doc.result.program
    if program is None or program.chain is None:
        return []
    numbers = {id(c): i for i, c in enumerate(program.calls(), start=1)}
    return [_symbol(el, numbers, pos) for el in program.chain.elements]


def _symbol(el: ast.Element, numbers: dict[int, int], pos: Positions) -> types.DocumentSymbol:
    whole = pos.range(el.start, el.end)
    if isinstance(el, ast.Call):
        return types.DocumentSymbol(
            name=f"{numbers[id(el)]} {format_call(el)}",
            kind=types.SymbolKind.Function,
            range=whole,
            selection_range=pos.range(el.skill.start, el.skill.end),
            detail=f"step {numbers[id(el)]}",
        )
    if isinstance(el, ast.Group):
        steps = [numbers[id(c)] for c in ast.Program(chain=el.body).calls()]
        opts = ", ".join(f"{k.name.name}={pos.text[k.value.start : k.value.end]}" for k in el.options)
        return types.DocumentSymbol(
            name=f"group {{{steps[0]}–{steps[-1]}}}" + (f" [{opts}]" if opts else ""),
            kind=types.SymbolKind.Namespace,
            range=whole,
            selection_range=pos.range(el.start, el.start + 1),
            detail=f"steps {steps[0]} to {steps[-1]}",
            children=[_symbol(e, numbers, pos) for e in el.body.elements],
        )
    return types.DocumentSymbol(
        name=f"alternatives ({len(el.choices)})",
        kind=types.SymbolKind.Enum,
        range=whole,
        selection_range=pos.range(el.start, el.start),
        detail="a | b: the next is tried when one is exhausted",
        children=[_symbol(c, numbers, pos) for c in el.choices],
    )
