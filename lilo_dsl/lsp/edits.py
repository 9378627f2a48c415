"""The checker's findings in LSP terms: diagnostics (the codes, spans and messages of ``lilo check``),
quick fixes from their suggestions, "fix all" from the safe fixes of ``lilo check --fix``, and the
``lilo fmt`` formatting as an edit."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from lsprotocol import types
from pygls.uris import from_fs_path
from pygls.workspace import PositionCodec

from ..diagnostics import Diagnostic
from ..fmt import format_text
from ..planner.repair import repair
from .analysis import Analyzer, Document
from .positions import Positions

SOURCE = "lilo"
FIX_ALL = "source.fixAll.lilo"
_SEVERITY = {"error": types.DiagnosticSeverity.Error, "warning": types.DiagnosticSeverity.Warning}


def to_lsp(d: Diagnostic, pos: Positions) -> types.Diagnostic:
    """One diagnostic, its 1-based end-exclusive span turned into an LSP range."""
    return types.Diagnostic(
        range=pos.span(d.line, d.column, d.end_line, d.end_column),
        message=d.message,
        severity=_SEVERITY[d.severity],
        code=d.code,
        source=SOURCE,
    )


def by_file(doc: Document, codec: PositionCodec) -> dict[str, list[types.Diagnostic]]:
    """The document's diagnostics grouped by the URI they belong to: the program's own, and those of a
    scene manifest or skill library it loads (E002, W002 and E003 point into that file)."""
    out: dict[str, list[types.Diagnostic]] = {doc.uri: []}
    texts: dict[str, Positions] = {doc.file: Positions(doc.text, codec)}
    for d in doc.result.diagnostics:
        if d.file == doc.file:
            out[doc.uri].append(to_lsp(d, texts[doc.file]))
            continue
        uri = from_fs_path(str(Path(d.file).resolve())) or d.file
        if d.file not in texts:
            try:
                texts[d.file] = Positions(Path(d.file).read_text(encoding="utf-8"), codec)
            except (OSError, UnicodeDecodeError):
                texts[d.file] = Positions("", codec)
        out.setdefault(uri, []).append(to_lsp(d, texts[d.file]))
    return out


def _overlaps(d: Diagnostic, pos: Positions, wanted: types.Range) -> bool:
    r = pos.span(d.line, d.column, d.end_line, d.end_column)
    starts_before_end = (r.start.line, r.start.character) <= (wanted.end.line, wanted.end.character)
    ends_after_start = (r.end.line, r.end.character) >= (wanted.start.line, wanted.start.character)
    return starts_before_end and ends_after_start


def code_actions(
    analyzer: Analyzer,
    doc: Document,
    wanted: types.Range,
    only: Iterable[str] | None,
    codec: PositionCodec,
) -> list[types.CodeAction]:
    """Quick fixes from the suggestions of the diagnostics in ``wanted`` (safe ones preferred), then one
    "apply every safe fix" action whose edit is what ``lilo check --fix`` would write."""
    pos = Positions(doc.text, codec)
    kinds = set(only) if only is not None else None
    actions: list[types.CodeAction] = []
    if kinds is None or types.CodeActionKind.QuickFix in kinds:
        for d in doc.result.diagnostics:
            if d.file != doc.file or not _overlaps(d, pos, wanted):
                continue
            for s in d.suggestions:
                if not s.edits:
                    continue
                edits = [types.TextEdit(range=pos.range(e.start, e.end), new_text=e.text) for e in s.edits]
                actions.append(
                    types.CodeAction(
                        title=f"{s.message} ({d.code})",
                        kind=types.CodeActionKind.QuickFix,
                        diagnostics=[to_lsp(d, pos)],
                        is_preferred=s.safe,
                        edit=types.WorkspaceEdit(changes={doc.uri: edits}),
                    )
                )
    if kinds is None or kinds & {FIX_ALL, types.CodeActionKind.SourceFixAll, types.CodeActionKind.Source}:
        fixed = fix_all(analyzer, doc)
        if fixed is not None:
            actions.append(
                types.CodeAction(
                    title="Apply every safe fix (lilo check --fix)",
                    kind=FIX_ALL,
                    edit=types.WorkspaceEdit(changes={doc.uri: [whole_document(pos, fixed)]}),
                )
            )
    return actions


def fix_all(analyzer: Analyzer, doc: Document) -> str | None:
    """The text after the safe fixes, or None when they change nothing."""
    if doc.result.ok:
        return None
    result = repair(doc.text, base_dir=doc.base, file=doc.file, worlds=analyzer.worlds)
    return result.text if result.text != doc.text else None


def whole_document(pos: Positions, text: str) -> types.TextEdit:
    """An edit that replaces the whole document with ``text``."""
    return types.TextEdit(
        range=types.Range(start=types.Position(line=0, character=0), end=pos.end()), new_text=text
    )


def formatting(doc: Document, codec: PositionCodec) -> list[types.TextEdit] | None:
    """``lilo fmt`` as one edit (none when the text is already canonical); None when it does not parse."""
    out = format_text(doc.text, doc.file)
    if out is None:
        return None
    if out == doc.text:
        return []
    return [whole_document(Positions(doc.text, codec), out)]
