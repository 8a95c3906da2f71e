"""`aek lsp`: the Language Server Protocol over stdio, on pygls.

Why this shape:
- The editor must never wait for the analysis. A change is analysed after a short quiet time
  (the debounce), in a worker thread, and its result is thrown away if the text changed since.
  `aek check`'s diagnostics go out first; lint's findings, which take longer, follow in a second
  publication of the same version.
- A file being typed is broken most of the time, and a server that dies is worse than one that
  misses a feature: every handler answers "nothing" and logs the error when something inside it
  fails.
- Everything the server says comes from the modules the commands use (load, lint, fmt) and from
  this package's plain modules (analysis, names, navigate, actions, hover, completion); this
  module only translates between them and the protocol.
"""

from __future__ import annotations

import asyncio
import functools
import gc
import logging
import os
import traceback
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from typing import Any, TypeVar

from lsprotocol import types as T
from pygls.lsp.server import LanguageServer
from pygls.uris import from_fs_path, to_fs_path

from .. import __version__
from ..dsl import ast as A
from ..dsl.diagnostics import Diagnostic
from .actions import fixes
from .analysis import PARSE_LOCK, Analysis, Context, analyse, linted
from .names import Occurrence
from .navigate import RenameError, Symbol, definition, outline, references, rename
from .positions import Lines

DEBOUNCE_S = 0.15
"""The quiet time after a change before it is analysed (initializationOptions.debounceMs)."""

F = TypeVar("F", bound=Callable[..., Any])

SYMBOL_KINDS = {"section": T.SymbolKind.Namespace, "block": T.SymbolKind.Function,
                "decision": T.SymbolKind.Enum, "const": T.SymbolKind.Constant,
                "correction": T.SymbolKind.Object, "profile": T.SymbolKind.Struct,
                "light": T.SymbolKind.Property}


class AekServer(LanguageServer):
    """The server: its open documents' latest analyses and the worker that makes them."""

    def __init__(self) -> None:
        super().__init__("aek-lsp", __version__, text_document_sync_kind=T.TextDocumentSyncKind.Incremental)
        self.context = Context()
        self.analyses: dict[str, Analysis] = {}
        self.pending: dict[str, asyncio.Task] = {}
        self.worker = ThreadPoolExecutor(max_workers=1, thread_name_prefix="aek-analysis")
        self.debounce_s = DEBOUNCE_S

    # ---- helpers ----------------------------------------------------------------------------------
    def log(self, message: str, kind: T.MessageType = T.MessageType.Log) -> None:
        self.window_log_message(T.LogMessageParams(type=kind, message=message))

    def path_of(self, uri: str) -> str:
        path = to_fs_path(uri)
        return os.path.abspath(path) if path else uri

    def lines_of(self, path: str, analysis: Analysis | None) -> Lines | None:
        """The lines of a file the analysis knows (the document, or a library it imports)."""
        if analysis is not None and path == analysis.path:
            return Lines(analysis.text)
        if analysis is not None and path in analysis.sources:
            return Lines(analysis.sources[path])
        for other in self.analyses.values():
            if path in other.sources:
                return Lines(other.sources[path])
        try:
            with open(path, encoding="utf-8") as f:
                return Lines(f.read())
        except OSError:
            return None

    def location(self, span: A.Span, analysis: Analysis) -> T.Location | None:
        lines = self.lines_of(span.file, analysis)
        if lines is None:
            return None
        return T.Location(uri=from_fs_path(span.file) or span.file, range=lines.range(span))

    def open_texts(self) -> dict[str, str]:
        """The editor's text of every open document, by path: what imports read first."""
        out = {}
        for uri, doc in list(self.workspace.text_documents.items()):
            out[self.path_of(uri)] = doc.source
        return out

    # ---- analysis -------------------------------------------------------------------------------
    def schedule(self, uri: str, delay: float) -> None:
        task = self.pending.pop(uri, None)
        if task is not None:
            task.cancel()
        self.pending[uri] = asyncio.get_running_loop().create_task(self._analyse(uri, delay))

    async def _analyse(self, uri: str, delay: float) -> None:
        try:
            await asyncio.sleep(delay)
            doc = self.workspace.get_text_document(uri)
            text, version = doc.source, doc.version
            path = self.path_of(uri)
            loop = asyncio.get_running_loop()
            files = {p: t for p, t in self.open_texts().items() if p != path}
            previous = self.analyses.get(uri)
            analysis = await loop.run_in_executor(
                self.worker, functools.partial(analyse, path, text, self.context, files=files,
                                               previous=previous))
            if doc.version != version or uri not in self.workspace.text_documents:
                return  # changed or closed since: a newer analysis is on its way
            self.analyses[uri] = analysis
            self.publish(uri, analysis, analysis.diagnostics, version)
            if analysis.loaded.ok:
                found = await loop.run_in_executor(self.worker, linted, analysis, self.context)
                if doc.version == version and self.analyses.get(uri) is analysis:
                    self.publish(uri, analysis, found, version)
                    analysis.diagnostics = found
            for other, done in list(self.analyses.items()):  # strategies that import this file
                if other != uri and path in done.sources and other not in self.pending:
                    self.schedule(other, 0.0)
        except asyncio.CancelledError:
            raise
        except Exception:
            self.log(f"aek lsp: the analysis of {uri} failed:\n{traceback.format_exc()}",
                     T.MessageType.Error)
        finally:
            if self.pending.get(uri) is asyncio.current_task():
                del self.pending[uri]

    def publish(self, uri: str, analysis: Analysis, diagnostics: list[Diagnostic],
                version: int | None) -> None:
        items = [d for d in (self.to_lsp(d, analysis) for d in diagnostics) if d is not None]
        self.text_document_publish_diagnostics(
            T.PublishDiagnosticsParams(uri=uri, diagnostics=items, version=version))

    def to_lsp(self, d: Diagnostic, analysis: Analysis) -> T.Diagnostic | None:
        lines = Lines(analysis.text)
        message = d.summary + (f"\n{d.detail}" if d.detail else "") + (f"\nhelp: {d.help}" if d.help else "")
        related: list[T.DiagnosticRelatedInformation] = []
        span = d.span
        if span is not None and span.file != analysis.path:  # in a library: shown at its import
            there = self.location(span, analysis)
            if there is not None:
                related.append(T.DiagnosticRelatedInformation(location=there, message=d.summary))
            message = f"{os.path.basename(span.file)}:{span.line}: {message}"
            span = self._import_of(analysis, span.file)
        for r in getattr(d, "related", ()):
            where = self.location(r.span, analysis)
            if where is not None:
                related.append(T.DiagnosticRelatedInformation(location=where, message=r.message))
        rng = lines.range(span) if span is not None else T.Range(start=T.Position(line=0, character=0),
                                                                  end=T.Position(line=0, character=0))
        return T.Diagnostic(
            range=rng, message=message, code=d.code, source="aek",
            severity=T.DiagnosticSeverity.Error if d.is_error else T.DiagnosticSeverity.Warning,
            related_information=related or None,
            data={"code": d.code, "line": d.span.line if d.span else 0})

    def _import_of(self, analysis: Analysis, file: str) -> A.Span | None:
        """The span of the import line that brings `file` in (the first one, else none)."""
        parsed = analysis.loaded.strategy
        if parsed is None:
            return None
        for it in parsed.items:
            if isinstance(it, A.Import) and it.span.file == analysis.path:
                target = os.path.normpath(os.path.join(os.path.dirname(analysis.path), it.path))
                if os.path.realpath(target) == os.path.realpath(file):
                    return it.span
        first = next((it for it in parsed.items if isinstance(it, A.Import)), None)
        return first.span if first is not None else None

    def occurrence(self, uri: str, pos: T.Position) -> tuple[Analysis, Occurrence] | None:
        analysis = self.analyses.get(uri)
        if analysis is None or analysis.index is None:
            return None
        line, column = Lines(self.workspace.get_text_document(uri).source).point(pos)
        occ = analysis.index.at(analysis.path, line, column)
        return (analysis, occ) if occ is not None else None


def safe(fn: F) -> F:
    """A handler that logs what goes wrong inside it and answers None instead of dying."""
    @functools.wraps(fn)
    def call(ls: AekServer, params: Any) -> Any:
        try:
            return fn(ls, params)
        except RenameError:
            raise
        except Exception:
            ls.log(f"aek lsp: {fn.__name__} failed:\n{traceback.format_exc()}", T.MessageType.Error)
            return None
    return call  # type: ignore[return-value]


server = AekServer()


@server.feature(T.INITIALIZED)
def _initialized(ls: AekServer, params: T.InitializedParams) -> None:
    options = getattr(ls, "init_options", None) or {}
    if isinstance(options, dict) and isinstance(options.get("debounceMs"), int | float):
        ls.debounce_s = max(0.0, float(options["debounceMs"]) / 1000)
    ls.worker.submit(_warm, ls)  # the parser's tables and the robot's model, before the first key


def _warm(ls: AekServer) -> None:
    try:
        from .expect import warm

        warm()
        ls.context.robot()
        gc.freeze()  # what start-up built lives as long as the server: no collection walks it
    except Exception:
        ls.log(f"aek lsp: warming up failed:\n{traceback.format_exc()}", T.MessageType.Warning)


@server.feature(T.INITIALIZE)
def _initialize(ls: AekServer, params: T.InitializeParams) -> None:
    ls.init_options = params.initialization_options  # type: ignore[attr-defined]


@server.feature(T.TEXT_DOCUMENT_DID_OPEN)
def _did_open(ls: AekServer, params: T.DidOpenTextDocumentParams) -> None:
    ls.schedule(params.text_document.uri, 0.0)


@server.feature(T.TEXT_DOCUMENT_DID_CHANGE)
def _did_change(ls: AekServer, params: T.DidChangeTextDocumentParams) -> None:
    ls.schedule(params.text_document.uri, ls.debounce_s)


@server.feature(T.TEXT_DOCUMENT_DID_SAVE)
def _did_save(ls: AekServer, params: T.DidSaveTextDocumentParams) -> None:
    ls.schedule(params.text_document.uri, 0.0)


@server.feature(T.TEXT_DOCUMENT_DID_CLOSE)
def _did_close(ls: AekServer, params: T.DidCloseTextDocumentParams) -> None:
    uri = params.text_document.uri
    task = ls.pending.pop(uri, None)
    if task is not None:
        task.cancel()
    ls.analyses.pop(uri, None)
    ls.text_document_publish_diagnostics(T.PublishDiagnosticsParams(uri=uri, diagnostics=[]))


@server.feature(T.TEXT_DOCUMENT_DEFINITION)
@safe
def _definition(ls: AekServer, params: T.DefinitionParams) -> T.Location | None:
    found = ls.occurrence(params.text_document.uri, params.position)
    if found is None:
        return None
    analysis, occ = found
    target = definition(analysis.index, occ)  # type: ignore[arg-type]
    return ls.location(target.span, analysis) if target is not None else None


@server.feature(T.TEXT_DOCUMENT_REFERENCES)
@safe
def _references(ls: AekServer, params: T.ReferenceParams) -> list[T.Location] | None:
    found = ls.occurrence(params.text_document.uri, params.position)
    if found is None:
        return None
    analysis, occ = found
    uses = references(analysis.index, occ,  # type: ignore[arg-type]
                      include_definition=params.context.include_declaration)
    return [loc for o in uses if (loc := ls.location(o.span, analysis)) is not None]


@server.feature(T.TEXT_DOCUMENT_PREPARE_RENAME)
@safe
def _prepare_rename(ls: AekServer, params: T.PrepareRenameParams) -> T.PrepareRenamePlaceholder | None:
    found = ls.occurrence(params.text_document.uri, params.position)
    if found is None:
        return None
    analysis, occ = found
    if occ.key not in analysis.index.definitions:  # type: ignore[union-attr]
        return None
    lines = Lines(analysis.text)
    return T.PrepareRenamePlaceholder(range=lines.range(occ.span), placeholder=occ.key[-1])


@server.feature(T.TEXT_DOCUMENT_RENAME)
@safe
def _rename(ls: AekServer, params: T.RenameParams) -> T.WorkspaceEdit | None:
    found = ls.occurrence(params.text_document.uri, params.position)
    if found is None:
        return None
    analysis, occ = found
    if analysis.stale:
        raise RenameError("the file does not parse now: fix its syntax first, then rename")
    edits = rename(analysis.index, occ, params.new_name)  # type: ignore[arg-type]
    changes: dict[str, list[T.TextEdit]] = {}
    for e in edits:
        lines = ls.lines_of(e.span.file, analysis)
        if lines is not None:
            uri = from_fs_path(e.span.file) or e.span.file
            changes.setdefault(uri, []).append(T.TextEdit(range=lines.range(e.span), new_text=e.text))
    return T.WorkspaceEdit(changes=changes)


def _symbol(s: Symbol, lines: Lines) -> T.DocumentSymbol:
    return T.DocumentSymbol(name=s.name or "(unnamed)", detail=s.detail, kind=SYMBOL_KINDS[s.kind],
                            range=lines.range(s.span), selection_range=lines.range(s.name_span),
                            children=[_symbol(c, lines) for c in s.children] or None)


@server.feature(T.TEXT_DOCUMENT_DOCUMENT_SYMBOL)
@safe
def _document_symbol(ls: AekServer, params: T.DocumentSymbolParams) -> list[T.DocumentSymbol] | None:
    analysis = ls.analyses.get(params.text_document.uri)
    if analysis is None or analysis.strategy is None:
        return None
    lines = Lines(analysis.sources.get(analysis.path, analysis.text) if analysis.stale else analysis.text)
    return [_symbol(s, lines) for s in outline(analysis.strategy, analysis.index, analysis.path)]


@server.feature(T.TEXT_DOCUMENT_FORMATTING)
@safe
def _formatting(ls: AekServer, params: T.DocumentFormattingParams) -> list[T.TextEdit] | None:
    from ..dsl.fmt import format_strategy
    from ..dsl.parse import parse_text

    doc = ls.workspace.get_text_document(params.text_document.uri)
    with PARSE_LOCK:
        parsed = parse_text(doc.source, ls.path_of(doc.uri))
    if parsed.strategy is None:  # as `aek fmt`: a file that does not parse is left as it is
        return None
    new = format_strategy(parsed.strategy)
    if new == doc.source:
        return []
    lines = Lines(doc.source)
    return [T.TextEdit(range=T.Range(start=T.Position(line=0, character=0), end=lines.end()), new_text=new)]


@server.feature(T.TEXT_DOCUMENT_CODE_ACTION,
                T.CodeActionOptions(code_action_kinds=[T.CodeActionKind.QuickFix]))
@safe
def _code_action(ls: AekServer, params: T.CodeActionParams) -> list[T.CodeAction] | None:
    uri = params.text_document.uri
    analysis = ls.analyses.get(uri)
    if analysis is None:
        return None
    doc = ls.workspace.get_text_document(uri)
    if doc.source != analysis.text:
        return None  # the analysis is of an older text: its spans are not this text's
    lines = Lines(analysis.text)
    wanted = params.range
    out = []
    for d in analysis.diagnostics:
        if d.span is None or d.span.file != analysis.path:
            continue
        rng = lines.range(d.span)
        if (rng.end.line, rng.end.character) < (wanted.start.line, wanted.start.character) or \
                (rng.start.line, rng.start.character) > (wanted.end.line, wanted.end.character):
            continue
        shown = ls.to_lsp(d, analysis)
        for fix in fixes(d, analysis.text):
            edit = T.TextEdit(range=lines.range(fix.span), new_text=fix.text)
            out.append(T.CodeAction(title=fix.title, kind=T.CodeActionKind.QuickFix,
                                    diagnostics=[shown] if shown else None, is_preferred=True,
                                    edit=T.WorkspaceEdit(changes={uri: [edit]})))
    return out


@server.feature(T.TEXT_DOCUMENT_HOVER)
@safe
def _hover(ls: AekServer, params: T.HoverParams) -> T.Hover | None:
    from .hover import hover

    uri = params.text_document.uri
    analysis = ls.analyses.get(uri)
    if analysis is None:
        return None
    line, column = Lines(ls.workspace.get_text_document(uri).source).point(params.position)
    found = hover(analysis, line, column)  # reads the analysis; parses nothing
    if found is None:
        return None
    return T.Hover(contents=T.MarkupContent(kind=T.MarkupKind.Markdown, value=found.markdown),
                   range=Lines(analysis.text).range(found.span) if found.span is not None else None)


COMPLETION_KINDS = {"keyword": T.CompletionItemKind.Keyword, "unit": T.CompletionItemKind.Unit,
                    "section": T.CompletionItemKind.Module, "block": T.CompletionItemKind.Function,
                    "const": T.CompletionItemKind.Constant, "correction": T.CompletionItemKind.Value,
                    "profile": T.CompletionItemKind.Struct, "observation": T.CompletionItemKind.EnumMember,
                    "place": T.CompletionItemKind.Reference, "preset": T.CompletionItemKind.EnumMember}


@server.feature(T.TEXT_DOCUMENT_COMPLETION,
                T.CompletionOptions(trigger_characters=[" ", ".", '"', ">"]))
@safe
def _completion(ls: AekServer, params: T.CompletionParams) -> T.CompletionList | None:
    from .completion import complete, word_start

    uri = params.text_document.uri
    doc = ls.workspace.get_text_document(uri)
    lines = Lines(doc.source)
    line, column = lines.point(params.position)
    items = complete(ls.analyses.get(uri), doc.source, line, column)  # lexes on its own: no lock
    start = word_start(lines.line(line), column)
    replace = T.Range(start=lines.position(line, start if start is not None else column),
                      end=params.position)  # the word typed so far, a quoted name from its `"`
    return T.CompletionList(is_incomplete=False, items=[
        T.CompletionItem(label=i.label, kind=COMPLETION_KINDS.get(i.kind), detail=i.detail or None,
                         filter_text=i.insert_text or i.label,
                         text_edit=T.TextEdit(range=replace, new_text=i.insert_text or i.label))
        for i in items])


class _OneLine(logging.Formatter):
    """The protocol library's own complaints (a malformed message from the client) as one line on
    stderr, which editors show in the server's log: no traceback for the client's mistake."""

    def formatException(self, ei) -> str:
        return ""

    def format(self, record: logging.LogRecord) -> str:
        record.exc_info, record.exc_text, record.stack_info = None, None, None
        return super().format(record)


def main() -> int:
    """Serve over stdin and stdout until the client disconnects."""
    handler = logging.StreamHandler()
    handler.setFormatter(_OneLine("aek lsp: %(message)s"))
    root = logging.getLogger()
    root.addHandler(handler)
    root.setLevel(logging.WARNING)
    server.start_io()
    return 0
