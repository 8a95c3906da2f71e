"""The fast path of parsing: a stand-alone LALR parser that Lark generates from the grammar.

Why: importing Lark costs `aek check` about 25 ms, a sixth of its time, for
a grammar compiler and two other parsing algorithms that a correct text never
needs. Lark's stand-alone generator (``lark.tools.standalone``) writes a
module with only its LALR runtime and the grammar's tables. It is generated
once per grammar and Lark installation into the user's cache folder, compiled
to bytecode there, and imported from there by every later start; without a
writable cache it is compiled in memory.

The module's parser is driven through its interactive interface
(``parse_interactive``, ``feed_token``, ``feed_eof``) and fed by
``OneRegexLexer``, so the tree is the one Lark's ``parse`` would build with
its basic lexer. It reads every keyword as a keyword: a text it refuses (a
keyword used as a name, or an error) raises ``Refused``, and goes on to the
contextual parser of ``grammar.parser()``, which also makes this one (the grammar
is given to ``load_fast_parser``). tests/dsl/test_fastparse.py checks
that the two agree.
"""

from __future__ import annotations

import importlib.util
import os
import sys
import zlib
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import Any

from .. import __version__
from .lexer import NoTokenAt, OneRegexLexer

GENERATOR = "lark-standalone-1"
"""Part of the key: a change of what is generated, or how, makes the cached module stale."""


class Refused(Exception):
    """The fast path does not parse this text; the contextual parser must."""


class FastParser:
    """The generated module's LALR parser with ``OneRegexLexer`` in front of it."""

    def __init__(self, module: ModuleType, on_comment: Callable[[Any], object]) -> None:
        self._module = module
        self._lark = module.Lark_StandAlone()
        conf = self._lark.lexer_conf
        self._lexer = OneRegexLexer(conf.terminals, conf.ignore, {"COMMENT": on_comment},
                                    module.Token, conf.g_regex_flags)

    def lex(self, text: str):
        """The tokens of ``text`` (comments go to the callback)."""
        return self._lexer.lex(text)

    def parse(self, text: str):
        """The parse tree of ``text``, as Lark's ``parse`` makes it; ``Refused`` if there is none."""
        try:
            state = self._lark.parse_interactive("")
            last = None
            for last in self._lexer.lex(text):
                state.feed_token(last)
            return state.feed_eof(last)
        except (NoTokenAt, self._module.UnexpectedInput) as exc:
            raise Refused(str(exc)) from exc


def load_fast_parser(grammar: str, build: Callable[[], Any],
                     on_comment: Callable[[Any], object]) -> FastParser:
    """The fast parser of a grammar (its text and options, as one string), whose Lark parser
    with the basic lexer ``build`` makes when the cache has no module for it."""
    return FastParser(_module(grammar, build), on_comment)


def _key(grammar: str) -> str:
    """Everything the generated module depends on: the grammar, this release and the installed
    Lark (its ``__init__.py``'s size and time, which an upgrade changes; reading its version
    would mean importing it)."""
    spec = importlib.util.find_spec("lark")
    stamp: tuple = ()
    if spec is not None and spec.origin:
        info = os.stat(spec.origin)
        stamp = (spec.origin, info.st_size, info.st_mtime_ns)
    return repr((GENERATOR, __version__, stamp, grammar))


def _module(grammar: str, build: Callable[[], Any]) -> ModuleType:
    """The generated module, from the cache when it holds one made from the same key."""
    key = _key(grammar)
    name = f"aek_fastparse_{zlib.crc32(key.encode()):08x}"  # apart from other versions' modules
    path = _cache_path(f"{name}.py")
    if path is not None and path.is_file():
        try:
            module = _import(name, path)
            if getattr(module, "AEK_KEY", None) == key:  # the whole key: no collision can fool it
                return module
        except Exception:  # a damaged or foreign file (any error its code raises): made again
            pass
        sys.modules.pop(name, None)
    source = _generate(key, build)
    if path is not None:
        try:
            _write(path, source)
            return _import(name, path)
        except OSError:
            pass  # a full disk, a folder made read-only: the module is made in memory instead
    module = ModuleType(name)
    sys.modules[name] = module  # as `_import` does: the generated dataclasses need it
    exec(compile(source, f"<{name}>", "exec"), module.__dict__)
    return module


def _cache_path(filename: str) -> Path | None:
    from ..fsutil import user_cache_dir

    try:
        return user_cache_dir() / filename
    except OSError:
        return None


def _generate(key: str, build: Callable[[], Any]) -> str:
    """The stand-alone module's source, made by Lark's generator, with the key at its end."""
    import io

    from lark.tools.standalone import gen_standalone

    out = io.StringIO()
    gen_standalone(build(), out=out)
    return out.getvalue() + f"\nAEK_KEY = {key!r}\n"


def _write(path: Path, source: str) -> None:
    """The source and its bytecode, each written whole or not at all (processes may race)."""
    from ..fsutil import atomic_write

    atomic_write(path, source)
    _compile(path)  # always: an older file's bytecode may be there, stale


def _compile(path: Path) -> None:
    """The module's bytecode, written even under PYTHONDONTWRITEBYTECODE, which would otherwise
    make every start compile the module again; without it, the module is imported from its
    source, which is slower but the same."""
    import py_compile

    try:
        py_compile.compile(str(path), doraise=True)
    except (OSError, py_compile.PyCompileError):
        pass


def _import(name: str, path: Path) -> ModuleType:
    if not os.path.exists(importlib.util.cache_from_source(str(path))):  # removed, or never made
        _compile(path)
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # the generated code's dataclasses look their module up there
    spec.loader.exec_module(module)
    return module
