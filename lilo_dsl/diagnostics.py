"""Diagnostics: the checker's findings as values, and their text (rustc style) and JSON renderings."""

from __future__ import annotations

import json
from collections.abc import Iterable, Sequence
from typing import Literal

from pydantic import BaseModel, ConfigDict

from .ast import Span

Severity = Literal["error", "warning"]

CODES: dict[str, str] = {
    "L001": "syntax error",
    "L002": "limit exceeded",
    "L003": "repeated header or misplaced argument",
    "L101": "unknown skill",
    "L102": "wrong number of object arguments",
    "L103": "unknown or ill-typed parameter or option",
    "L104": "unknown predicate or wrong number of predicate arguments",
    "L201": "unknown object",
    "L202": "ambiguous object reference",
    "L203": "object kinds do not fit the parameter",
    "L204": "the same object for two parameters of a call",
    "L301": "the hand does not hold the object the skill needs",
    "L302": "the skill needs an empty hand",
    "L303": "alternatives leave the hand in different states",
    "W301": "the program ends holding an object",
    "E001": "cannot read a file",
    "E002": "invalid scene manifest",
    "W002": "the scene's layout places fewer distractors than asked for",
    "E003": "invalid skill library",
}


class Edit(Span):
    """Replace the text of the span (line/column, end exclusive; offsets) with ``text``."""

    text: str

    @classmethod
    def replace(cls, span: Span, text: str) -> Edit:
        """An edit that replaces ``span`` with ``text``."""
        return cls(**span.model_dump(), text=text)


class Suggestion(BaseModel):
    """A proposed fix: what to do, the edits that do it, and whether applying them unreviewed is safe."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    message: str
    edits: tuple[Edit, ...] = ()
    safe: bool = False


class Diagnostic(BaseModel):
    """One problem found in a program or in a file it depends on."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    file: str
    code: str
    severity: Severity
    message: str
    line: int
    column: int
    end_line: int
    end_column: int
    suggestions: tuple[Suggestion, ...] = ()
    help: str | None = None
    expected: tuple[str, ...] = ()

    @classmethod
    def at(
        cls,
        file: str,
        code: str,
        message: str,
        span: Span,
        *,
        severity: Severity | None = None,
        suggestions: Iterable[Suggestion] = (),
        help: str | None = None,
        expected: Iterable[str] = (),
    ) -> Diagnostic:
        """A diagnostic pointing at ``span``; the severity follows the code (``W…`` are warnings)."""
        return cls(
            file=file,
            code=code,
            severity=severity or ("warning" if code.startswith("W") else "error"),
            message=message,
            line=span.line,
            column=span.column,
            end_line=span.end_line,
            end_column=span.end_column,
            suggestions=tuple(suggestions),
            help=help,
            expected=tuple(expected),
        )

    @property
    def is_error(self) -> bool:
        """True for errors, false for warnings."""
        return self.severity == "error"


def sort_key(d: Diagnostic) -> tuple[str, int, int, str]:
    """Order diagnostics by file, position, then code."""
    return (d.file, d.line, d.column, d.code)


def render_text(diagnostics: Sequence[Diagnostic], sources: dict[str, str]) -> str:
    """Render diagnostics rustc style: header, ``--> file:line:col``, the source line, carets, help.

    Args:
        diagnostics: what to render, in order.
        sources: file name → its text, for the source excerpts.
    """
    blocks = [_render_one(d, sources.get(d.file)) for d in diagnostics]
    return "\n".join(blocks)


def _render_one(d: Diagnostic, source: str | None) -> str:
    out = [f"{d.severity}[{d.code}]: {d.message}", f"  --> {d.file}:{d.line}:{d.column}"]
    lines = source.split("\n") if source else []
    if 1 <= d.line <= len(lines):
        text = lines[d.line - 1].rstrip("\r").expandtabs(1)
        # A long line is shown as a 200-character window around the column, carets shifted with it.
        start = max(0, d.column - 60) if len(text) > 200 else 0
        text = text[start : start + 200]
        col = d.column - start
        gutter = str(d.line)
        pad = " " * len(gutter)
        end = d.end_column - start if d.end_line == d.line else len(text) + 1
        width = max(1, min(end, len(text) + 2) - col)
        out.append(f"{pad} |")
        out.append(f"{gutter} | {text}")
        out.append(f"{pad} | {' ' * (col - 1)}{'^' * width}")
    # `=` lines up under the gutter's `|`, as rustc does.
    note = " " * (len(str(d.line)) + 1) if 1 <= d.line <= len(lines) else "  "
    for s in d.suggestions:
        out.append(f"{note}= help: {s.message}")
    if d.help:
        out.append(f"{note}= help: {d.help}")
    return "\n".join(out) + "\n"


def summary_line(diagnostics: Sequence[Diagnostic]) -> str:
    """``2 errors, 1 warning`` style totals."""
    errors = sum(1 for d in diagnostics if d.is_error)
    warnings = len(diagnostics) - errors
    parts = []
    if errors:
        parts.append(f"{errors} error{'s' if errors != 1 else ''}")
    if warnings:
        parts.append(f"{warnings} warning{'s' if warnings != 1 else ''}")
    return ", ".join(parts) if parts else "no problems"


def to_json_obj(d: Diagnostic) -> dict[str, object]:
    """The JSON object of one diagnostic: LANGUAGE.md §6's keys, then ``help`` (a string or null) and
    ``expected`` (what a syntax error expected; empty otherwise), so every diagnostic has one shape."""
    return {
        "file": d.file,
        "code": d.code,
        "severity": d.severity,
        "message": d.message,
        "line": d.line,
        "column": d.column,
        "end_line": d.end_line,
        "end_column": d.end_column,
        "suggestions": [s.model_dump() for s in d.suggestions],
        "help": d.help or None,
        "expected": list(d.expected),
    }


def render_json(diagnostics: Sequence[Diagnostic]) -> str:
    """``{"ok": bool, "diagnostics": [...]}`` with ``ok`` false when any error is present."""
    payload = {
        "ok": not any(d.is_error for d in diagnostics),
        "diagnostics": [to_json_obj(d) for d in diagnostics],
    }
    return json.dumps(payload, indent=2, ensure_ascii=False)
