"""Machine-facing exports of the language: the AST as JSON with line/column spans, and its JSON Schema."""

from __future__ import annotations

from typing import Any

from . import ast


def program_json(program: ast.Program, source: ast.SourceMap) -> dict[str, Any]:
    """The AST as JSON-ready data; every node's ``start``/``end`` offsets gain a line/column ``span``."""
    data = program.model_dump(mode="json")
    _add_spans(data, source)
    return data


def _add_spans(node: Any, source: ast.SourceMap) -> None:
    stack = [node]
    while stack:
        item = stack.pop()
        if isinstance(item, dict):
            if "start" in item and "end" in item and "kind" in item:
                item["span"] = source.span(item["start"], item["end"]).model_dump()
            stack.extend(v for v in item.values() if isinstance(v, dict | list))
        elif isinstance(item, list):
            stack.extend(v for v in item if isinstance(v, dict | list))


def ast_schema() -> dict[str, Any]:
    """The JSON Schema of :class:`~lilo_dsl.ast.Program`."""
    schema = ast.Program.model_json_schema()
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["title"] = "LiLo program"
    return schema
