"""Reads a strategy file and runs parse and validate on it: the facade that chains the stages.

Files that cannot be read (missing, a directory, not UTF-8, binary, too
large) give a diagnostic too, so the CLI reports every problem one way.
"""

from __future__ import annotations

import sys
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from ..fsutil import NotRegularFile, read_regular
from . import ast as A
from .diagnostics import Diagnostic, Reporter, distinct, sort_key
from .parse import MAX_BYTES, parse_text
from .placehook import registered
from .places import Places, PlaceSource, uses_map_names

if TYPE_CHECKING:
    from .validate import Checked

READ_ERROR_CODES = {"E001", "E002", "E003", "E004", "E005", "E006"}


@dataclass
class Loaded:
    """One file after parse and validate."""

    path: str
    text: str | None
    strategy: A.Strategy | None = None
    checked: Checked | None = None  # when the file parsed; its strategy has the imports in place
    diagnostics: list[Diagnostic] = field(default_factory=list)
    imported: dict[str, str] = field(default_factory=dict)  # each imported file's path -> text
    places: Places | str | None = None  # the map's named places, when the strategy uses them

    @property
    def sources(self) -> dict[str, str]:
        """The text of this file and of every file it imports, by path: for the snippets."""
        own = {self.path: self.text} if self.text is not None else {}
        return {**own, **self.imported}

    @property
    def imports_digest(self) -> str | None:
        """One SHA-256 over the imported files' paths and texts (None without imports): a run
        records it, so that `aek view` can tell when a library has changed since."""
        if not self.imported:
            return None
        import hashlib
        import os

        h = hashlib.sha256()
        home = os.path.dirname(os.path.abspath(self.path))  # the same wherever it is run from
        for path, text in sorted((os.path.relpath(os.path.abspath(p), home), t)
                                 for p, t in self.imported.items()):
            h.update(f"{len(path)}:{path}{len(text)}:".encode() + text.encode("utf-8"))
        return h.hexdigest()

    @property
    def library(self) -> bool:
        return self.strategy is not None and self.strategy.library

    @property
    def unreadable(self) -> bool:
        return any(d.code in READ_ERROR_CODES for d in self.diagnostics)

    @property
    def ok(self) -> bool:
        return self.strategy is not None and not any(d.is_error for d in self.diagnostics)


def read_source(path: str) -> tuple[str | None, Diagnostic | None]:
    """The file's text, or the reason it cannot be read."""
    rep = Reporter()
    try:
        if path == "-":
            data = sys.stdin.buffer.read(MAX_BYTES + 1)
        else:
            data = read_regular(path, MAX_BYTES)
    except IsADirectoryError:
        rep.fail("E002", None, f"{path}: is a directory, not a strategy file",
                 help="name the .aek files, e.g. `aek check courses/*.aek`")
        return None, rep.diagnostics[0]
    except NotRegularFile:
        rep.fail("E002", None, f"{path}: not a regular file (a device or a pipe), not a strategy "
                 "file", help="to read a pipe, give `-` and send it to standard input")
        return None, rep.diagnostics[0]
    except FileNotFoundError:
        rep.fail("E001", None, f"{path}: no such file")
        return None, rep.diagnostics[0]
    except PermissionError:
        rep.fail("E006", None, f"{path}: permission denied")
        return None, rep.diagnostics[0]
    except OSError as exc:
        rep.fail("E006", None, f"{path}: cannot be read ({exc.strerror or exc})")
        return None, rep.diagnostics[0]
    if len(data) > MAX_BYTES:
        rep.fail("E005", None, f"{path}: larger than {MAX_BYTES // (1024 * 1024)} MiB; "
                 "this is not a strategy file")
        return None, rep.diagnostics[0]
    if b"\0" in data:
        rep.fail("E004", None, f"{path}: looks like a binary file (it contains NUL bytes)")
        return None, rep.diagnostics[0]
    try:
        return data.decode("utf-8"), None
    except UnicodeDecodeError as exc:
        span = undecodable_span(path, data, exc.start)
        rep.fail("E003", span, f"{path}: not valid UTF-8 (byte 0x{data[exc.start]:02x} at line "
                 f"{span.line}, column {span.column})", help="save the file as UTF-8")
        return None, rep.diagnostics[0]


def undecodable_span(path: str, data: bytes, start: int) -> A.Span:
    """The span of the first byte at which ``data`` stops being UTF-8 (strategies and maps)."""
    before = data[:start]
    line = before.count(b"\n") + 1
    column = len(before[before.rfind(b"\n") + 1:].decode("utf-8", "replace")) + 1
    return A.Span(file=path, line=line, column=column, end_line=line, end_column=column + 1,
                  start_byte=start, end_byte=start + 1)


def load(path: str, text: str | None = None, files: Mapping[str, str] | None = None,
         places: PlaceSource | None = None) -> Loaded:
    """Reads (unless ``text`` is given), parses and validates one strategy, with the libraries
    it imports (read from ``files``, path -> text, where it has them: a sweep's workers run what
    the user had), and the places of its map from ``places`` when it names them (else from the
    reader the commands' layer registered, dsl/placehook.py: the language does not read maps)."""
    from .validate import validate

    name = "<stdin>" if path == "-" else path
    if text is None:
        text, err = read_source(path)
        if err is not None:
            return Loaded(name, None, diagnostics=[err])
        assert text is not None  # read_source gives the text or the reason it cannot
    result = parse_text(text, name)
    loaded = Loaded(name, text, result.strategy, diagnostics=list(result.diagnostics))
    if result.strategy is not None:
        strategy = result.strategy
        if any(isinstance(item, A.Import) for item in strategy.items):
            from .imports import merge

            merged = merge(strategy, name, _reader(files))
            strategy, loaded.imported = merged.strategy, merged.sources
            loaded.diagnostics.extend(merged.diagnostics)
        if result.names_map or (loaded.imported and uses_map_names(strategy)):
            source = places or registered()
            loaded.places = source(strategy, name) if source is not None else None
        checked = validate(strategy, loaded.places)
        loaded.checked = checked
        loaded.diagnostics.extend(checked.diagnostics)
        if loaded.imported:  # a library's own problems come from its own check and the merged one
            loaded.diagnostics = distinct(loaded.diagnostics)
    loaded.diagnostics.sort(key=sort_key)
    return loaded


def _reader(files: Mapping[str, str] | None):
    def read(path: str) -> tuple[str | None, Diagnostic | None]:
        if files is not None and path in files:
            return files[path], None
        return read_source(path)
    return read

