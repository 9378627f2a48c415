"""``lilo lsp``: the language server (pygls, stdio). Every change re-checks the program and publishes
the diagnostics of ``lilo check``; the other features answer from that check (see ``docs/editors.md``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from lsprotocol import types
from pygls.lsp.server import LanguageServer
from pygls.uris import to_fs_path

from . import assist, edits, navigate
from .analysis import Analyzer, Document
from .positions import Positions

VERSION = "0.1.0"
TRIGGERS = ["(", ",", "[", "=", " ", ">", "|", "{"]


class LiloServer(LanguageServer):
    """The pygls server with the documents' analyses."""

    def __init__(self) -> None:
        super().__init__("lilo", VERSION)
        self.analyzer = Analyzer()

    def refresh(self, uri: str) -> Document:
        """Check the workspace's current text of ``uri`` and publish its diagnostics."""
        document = self.workspace.get_text_document(uri)
        text = document.source
        fs = to_fs_path(uri) if uri.startswith("file:") else None
        doc = self.analyzer.update(uri, Path(fs) if fs else None, text)
        grouped = edits.by_file(doc, self.workspace.position_codec)
        for stale in doc.published - grouped.keys():
            grouped[stale] = []
        doc.published = {u for u, ds in grouped.items() if ds and u != uri}
        for target, diagnostics in grouped.items():
            version = document.version if target == uri else None
            self.text_document_publish_diagnostics(
                types.PublishDiagnosticsParams(uri=target, diagnostics=diagnostics, version=version)
            )
        return doc

    def document(self, uri: str) -> Document:
        """The analysis of ``uri``, made now if the document was not seen yet."""
        doc = self.analyzer.documents.get(uri)
        if doc is None or doc.text != self.workspace.get_text_document(uri).source:
            doc = self.refresh(uri)
        return doc

    def positions(self, doc: Document) -> Positions:
        """Offset ↔ position conversion for ``doc`` in the negotiated encoding."""
        return Positions(doc.text, self.workspace.position_codec)


def build_server() -> LiloServer:
    """A server with every feature registered."""
    server = LiloServer()

    @server.feature(types.TEXT_DOCUMENT_DID_OPEN)
    def did_open(ls: LiloServer, params: types.DidOpenTextDocumentParams) -> None:
        ls.refresh(params.text_document.uri)

    @server.feature(types.TEXT_DOCUMENT_DID_CHANGE)
    def did_change(ls: LiloServer, params: types.DidChangeTextDocumentParams) -> None:
        ls.refresh(params.text_document.uri)

    @server.feature(types.TEXT_DOCUMENT_DID_SAVE)
    def did_save(ls: LiloServer, params: types.DidSaveTextDocumentParams) -> None:
        ls.refresh(params.text_document.uri)  # the scene or library may have changed on disk

    @server.feature(types.TEXT_DOCUMENT_DID_CLOSE)
    def did_close(ls: LiloServer, params: types.DidCloseTextDocumentParams) -> None:
        doc = ls.analyzer.close(params.text_document.uri)
        for uri in {params.text_document.uri, *(doc.published if doc else ())}:
            ls.text_document_publish_diagnostics(types.PublishDiagnosticsParams(uri=uri, diagnostics=[]))

    @server.feature(types.TEXT_DOCUMENT_COMPLETION, types.CompletionOptions(trigger_characters=TRIGGERS))
    def completion(ls: LiloServer, params: types.CompletionParams) -> types.CompletionList:
        doc = ls.document(params.text_document.uri)
        offset = ls.positions(doc).offset(params.position)
        return types.CompletionList(is_incomplete=False, items=assist.completion(doc, offset))

    @server.feature(types.TEXT_DOCUMENT_HOVER)
    def hover(ls: LiloServer, params: types.HoverParams) -> types.Hover | None:
        doc = ls.document(params.text_document.uri)
        pos = ls.positions(doc)
        offset = pos.offset(params.position)
        text = assist.hover(doc, offset)
        if text is None:
            return None
        role = assist.role_at(doc.text, offset)
        where = pos.range(role.start, role.end) if role else None
        return types.Hover(
            contents=types.MarkupContent(kind=types.MarkupKind.Markdown, value=text), range=where
        )

    @server.feature(types.TEXT_DOCUMENT_DEFINITION)
    def definition(ls: LiloServer, params: types.DefinitionParams) -> types.Location | None:
        doc = ls.document(params.text_document.uri)
        offset = ls.positions(doc).offset(params.position)
        return navigate.definition(ls.analyzer, doc, offset, ls.workspace.position_codec)

    @server.feature(types.TEXT_DOCUMENT_DOCUMENT_SYMBOL)
    def document_symbol(ls: LiloServer, params: types.DocumentSymbolParams) -> list[types.DocumentSymbol]:
        doc = ls.document(params.text_document.uri)
        return navigate.symbols(doc, ls.positions(doc))

    @server.feature(types.TEXT_DOCUMENT_FORMATTING)
    def formatting(ls: LiloServer, params: types.DocumentFormattingParams) -> list[types.TextEdit] | None:
        doc = ls.document(params.text_document.uri)
        return edits.formatting(doc, ls.workspace.position_codec)

    @server.feature(
        types.TEXT_DOCUMENT_CODE_ACTION,
        types.CodeActionOptions(
            code_action_kinds=[types.CodeActionKind.QuickFix, edits.FIX_ALL],
        ),
    )
    def code_action(ls: LiloServer, params: types.CodeActionParams) -> list[types.CodeAction]:
        doc = ls.document(params.text_document.uri)
        only: Any = params.context.only
        return edits.code_actions(ls.analyzer, doc, params.range, only, ls.workspace.position_codec)

    return server


def serve() -> None:
    """Serve one client on stdin/stdout until it exits."""
    build_server().start_io()
