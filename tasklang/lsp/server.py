"""`smart lsp`: the language server of ``.task`` files, over stdio, for any LSP client (pygls).

Every change is parsed and checked again at once (what inverse kinematics found is kept, so
a change elsewhere does not solve it again) and its diagnostics published; hover, definition,
references, completion, outline, rename and formatting answer from that analysis."""

from __future__ import annotations

import asyncio
import keyword
import time
from pathlib import Path

from lsprotocol import types as lsp
from pygls.lsp.server import LanguageServer
from pygls.uris import from_fs_path, to_fs_path

from smart.cells import CELLS
from tasklang.errors import TaskError
from tasklang.format import format_source
from tasklang.lsp.complete import ItemKind, completions, keywords
from tasklang.lsp.document import Analysis, analyse
from tasklang.lsp.hover import hover_text
from tasklang.reach import ReachCache
from tasklang.symbols import Occurrence, Outline, Span, SymbolKind

VERSION = "0.1.0"
QUICK_S = 0.05  # a file checked this fast is checked on every keystroke
MAX_WAIT_S = 0.25  # the longest a change to a slower one waits for the next keystroke
RENAMEABLE = frozenset(
    {
        SymbolKind.STATE,
        SymbolKind.REGION,
        SymbolKind.POSE,
        SymbolKind.OBJECT,
        SymbolKind.GRIP,
        SymbolKind.RESOURCE,
    }
)
_SYMBOL = {
    SymbolKind.STATE: lsp.SymbolKind.Class,
    SymbolKind.REGION: lsp.SymbolKind.Namespace,
    SymbolKind.OBJECT: lsp.SymbolKind.Struct,
    SymbolKind.GRIP: lsp.SymbolKind.Field,
    SymbolKind.POSE: lsp.SymbolKind.Constant,
    SymbolKind.RESOURCE: lsp.SymbolKind.Variable,
}
_ITEM = {
    ItemKind.KEYWORD: lsp.CompletionItemKind.Keyword,
    ItemKind.ROBOT: lsp.CompletionItemKind.Module,
    ItemKind.STATE: lsp.CompletionItemKind.Class,
    ItemKind.POSE: lsp.CompletionItemKind.Constant,
    ItemKind.OBJECT: lsp.CompletionItemKind.Struct,
    ItemKind.GRIP: lsp.CompletionItemKind.Field,
    ItemKind.RESOURCE: lsp.CompletionItemKind.Variable,
    ItemKind.REGION: lsp.CompletionItemKind.Module,
    ItemKind.UNIT: lsp.CompletionItemKind.Unit,
    ItemKind.CELL: lsp.CompletionItemKind.Module,
}


class TaskServer(LanguageServer):
    """The server and what it knows of each open document."""

    def __init__(self) -> None:
        super().__init__("smart-tasks", VERSION, text_document_sync_kind=lsp.TextDocumentSyncKind.Full)
        self.analyses: dict[str, Analysis] = {}
        self.reaches = ReachCache()
        self.latest: dict[str, int] = {}  # each document's newest version
        self.took_s: dict[str, float] = {}  # how long its last analysis took

    async def changed(self, uri: str, version: int) -> None:
        """Check the change at once, or, for a file that takes long to check, once typing
        pauses: it waits as long as its last check took (at most `MAX_WAIT_S`) for the next
        keystroke, which then replaces this one."""
        self.latest[uri] = version
        took = self.took_s.get(uri, 0.0)
        if took > QUICK_S:
            await asyncio.sleep(min(took, MAX_WAIT_S))
        if self.latest.get(uri) == version:
            self.refresh(uri)

    def refresh(self, uri: str) -> None:
        doc = self.workspace.get_text_document(uri)
        path = to_fs_path(uri) or uri
        start = time.perf_counter()
        a = self.analyses[uri] = analyse(path, doc.source, self.reaches, self.analyses.get(uri))
        self.took_s[uri] = time.perf_counter() - start
        found = [
            lsp.Diagnostic(_range(s), m, lsp.DiagnosticSeverity.Error, source="smart")
            for s, m in a.diagnostics
        ]
        self.text_document_publish_diagnostics(
            lsp.PublishDiagnosticsParams(uri=uri, diagnostics=found, version=doc.version)
        )

    def at(self, uri: str, position: lsp.Position) -> tuple[Analysis | None, Occurrence | None]:
        a = self.analyses.get(uri)
        if a is None:
            return None, None
        return a, a.symbols.at(position.line + 1, position.character + 1)


def _range(s: Span) -> lsp.Range:
    return lsp.Range(
        start=lsp.Position(line=s.line - 1, character=s.column - 1),
        end=lsp.Position(line=s.end_line - 1, character=s.end_column - 1),
    )


def _outline(o: Outline) -> lsp.DocumentSymbol:
    return lsp.DocumentSymbol(
        name=o.name,
        kind=_SYMBOL.get(o.kind, lsp.SymbolKind.Object),
        range=_range(o.span),
        selection_range=_range(o.name_span),
        detail=o.kind.value,
        children=[_outline(c) for c in o.children],
    )


server = TaskServer()


@server.feature(lsp.TEXT_DOCUMENT_DID_OPEN)
def did_open(ls: TaskServer, params: lsp.DidOpenTextDocumentParams) -> None:
    ls.refresh(params.text_document.uri)


@server.feature(lsp.TEXT_DOCUMENT_DID_CHANGE)
async def did_change(ls: TaskServer, params: lsp.DidChangeTextDocumentParams) -> None:
    await ls.changed(params.text_document.uri, params.text_document.version)


@server.feature(lsp.TEXT_DOCUMENT_DID_SAVE)
def did_save(ls: TaskServer, params: lsp.DidSaveTextDocumentParams) -> None:
    ls.refresh(params.text_document.uri)  # an included file may have changed


@server.feature(lsp.TEXT_DOCUMENT_DID_CLOSE)
def did_close(ls: TaskServer, params: lsp.DidCloseTextDocumentParams) -> None:
    for kept in (ls.analyses, ls.latest, ls.took_s):
        kept.pop(params.text_document.uri, None)
    ls.text_document_publish_diagnostics(
        lsp.PublishDiagnosticsParams(uri=params.text_document.uri, diagnostics=[])
    )


@server.feature(lsp.TEXT_DOCUMENT_HOVER)
def hover(ls: TaskServer, params: lsp.HoverParams) -> lsp.Hover | None:
    a, o = ls.at(params.text_document.uri, params.position)
    text = hover_text(a, o) if a is not None and o is not None else None
    if text is None:
        return None
    return lsp.Hover(lsp.MarkupContent(lsp.MarkupKind.Markdown, text), range=_range(o.span))


@server.feature(lsp.TEXT_DOCUMENT_DEFINITION)
def definition(ls: TaskServer, params: lsp.DefinitionParams) -> lsp.Location | None:
    uri = params.text_document.uri
    a, o = ls.at(uri, params.position)
    if a is None or o is None:
        return None
    if o.kind in (SymbolKind.INCLUDE, SymbolKind.CELL):  # the file it names (a shipped cell's own)
        target = CELLS[o.key] if o.kind is SymbolKind.CELL and o.key in CELLS else Path(a.path).parent / o.key
        start = lsp.Range(start=lsp.Position(line=0, character=0), end=lsp.Position(line=0, character=0))
        return (
            lsp.Location(uri=from_fs_path(str(target)) or str(target), range=start)
            if target.is_file()
            else None
        )
    d = a.symbols.definition(o)
    return lsp.Location(uri=uri, range=_range(d.span)) if d is not None else None


@server.feature(lsp.TEXT_DOCUMENT_REFERENCES)
def references(ls: TaskServer, params: lsp.ReferenceParams) -> list[lsp.Location]:
    uri = params.text_document.uri
    a, o = ls.at(uri, params.position)
    if a is None or o is None or o.kind is SymbolKind.QUANTITY:
        return []
    found = a.symbols.references(o, with_definition=params.context.include_declaration)
    return [lsp.Location(uri=uri, range=_range(r.span)) for r in found]


@server.feature(lsp.TEXT_DOCUMENT_COMPLETION, lsp.CompletionOptions(trigger_characters=[".", ">", " "]))
def complete(ls: TaskServer, params: lsp.CompletionParams) -> lsp.CompletionList:
    a = ls.analyses.get(params.text_document.uri)
    if a is None:
        return lsp.CompletionList(is_incomplete=False, items=[])
    items = completions(a, params.position.line + 1, params.position.character + 1)
    return lsp.CompletionList(
        is_incomplete=False,
        items=[lsp.CompletionItem(label=i.label, kind=_ITEM[i.kind], detail=i.detail or None) for i in items],
    )


@server.feature(lsp.TEXT_DOCUMENT_DOCUMENT_SYMBOL)
def symbols(ls: TaskServer, params: lsp.DocumentSymbolParams) -> list[lsp.DocumentSymbol]:
    a = ls.analyses.get(params.text_document.uri)
    return [_outline(o) for o in a.symbols.outline] if a is not None else []


@server.feature(lsp.TEXT_DOCUMENT_PREPARE_RENAME)
def prepare_rename(ls: TaskServer, params: lsp.PrepareRenameParams) -> lsp.Range | None:
    _, o = ls.at(params.text_document.uri, params.position)
    return _range(o.span) if o is not None and o.kind in RENAMEABLE else None


@server.feature(lsp.TEXT_DOCUMENT_RENAME)
def rename(ls: TaskServer, params: lsp.RenameParams) -> lsp.WorkspaceEdit | None:
    uri = params.text_document.uri
    a, o = ls.at(uri, params.position)
    if a is None or o is None or o.kind not in RENAMEABLE:
        return None
    new = params.new_name
    if not new.isidentifier() or keyword.iskeyword(new) or new in keywords():
        raise ValueError(f"'{new}' cannot name a {o.kind.value}: use letters, digits and '_', not a keyword")
    taken = {d.name for d in a.symbols.defined(o.kind) if _scope(d) == _scope(o)}
    if o.kind in (SymbolKind.POSE, SymbolKind.OBJECT):  # one namespace
        taken |= {d.name for k in (SymbolKind.POSE, SymbolKind.OBJECT) for d in a.symbols.defined(k)}
    if new in taken:
        raise ValueError(f"there is already a {o.kind.value} named '{new}'")
    edits = [lsp.TextEdit(range=_range(r.span), new_text=new) for r in a.symbols.references(o)]
    return lsp.WorkspaceEdit(changes={uri: edits})


@server.feature(lsp.TEXT_DOCUMENT_FORMATTING)
def formatting(ls: TaskServer, params: lsp.DocumentFormattingParams) -> list[lsp.TextEdit] | None:
    doc = ls.workspace.get_text_document(params.text_document.uri)
    try:
        out = format_source(doc.source, to_fs_path(params.text_document.uri) or "<task>")
    except TaskError:
        return None  # the diagnostics already say why
    if out == doc.source:
        return []
    lines = doc.source.splitlines()
    end = lsp.Position(line=len(lines), character=0)
    return [lsp.TextEdit(range=lsp.Range(start=lsp.Position(line=0, character=0), end=end), new_text=out)]


def _scope(o: Occurrence) -> str:
    """Where a name must be unique: a grip on its object, a region's state in its region."""
    return o.key.partition(".")[0] if o.kind is SymbolKind.GRIP else o.key.rpartition("/")[0]


def serve() -> None:
    """Answer an LSP client on standard input and output until it exits."""
    server.start_io()
