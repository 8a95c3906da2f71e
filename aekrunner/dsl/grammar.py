"""The grammar's text and its two parsers, each made once per process.

``fast_parser()`` is the one a correct text needs (``fastparse``); ``parser()``
is Lark's own, with the contextual lexer, for texts the fast one refuses.
Building the LALR tables takes a quarter of a second; both parsers keep them
in the user's cache folder, keyed by the grammar. Lark is imported only when
``parser()`` is first called: a check of a correct file never imports it.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
import types
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING

from .. import __version__

if TYPE_CHECKING:
    from lark import Lark

    from .fastparse import FastParser


class _Deferred(types.ModuleType):
    """Stands in sys.modules for a module not imported yet; imports it at the first use."""

    def __getattr__(self, name: str):
        if sys.modules.get(self.__name__) is self:
            del sys.modules[self.__name__]
        real = importlib.import_module(self.__name__)
        self.__dict__.update(real.__dict__)  # later uses find everything here directly
        return getattr(real, name)


def _defer_interegular() -> None:
    """Makes lark's `import interegular` (for the collision check of strict mode) cost nothing
    until it is used: building the tables runs that check, loading them from the cache does not,
    and the import costs a check that needs Lark about 10 ms. Must run before lark is first
    imported."""
    if "interegular" in sys.modules or "lark" in sys.modules:
        return
    spec = importlib.util.find_spec("interegular")
    if spec is None:
        return  # not installed: Lark says so when strict mode needs it
    placeholder = _Deferred("interegular")
    placeholder.__spec__ = spec  # what `import` looks at for a module already in sys.modules
    sys.modules["interegular"] = placeholder


_defer_interegular()  # at import: parse.py imports this module before it first imports lark


GRAMMAR_FILE = "aek.lark"


@lru_cache(maxsize=1)
def grammar_text() -> str:
    """aek.lark with the rules of the declared condition and method kinds appended."""
    from .kinds import grammar_rules

    # a plain path, not importlib.resources: that import alone costs `aek check` 12 ms
    text = Path(__file__).with_name(GRAMMAR_FILE).read_text(encoding="utf-8")
    return text + "\n// ---- generated from the kinds in ast.py --------------------------\n" \
        + grammar_rules()


def _cache_dir() -> Path:
    """The user's cache folder (`fsutil.user_cache_dir`): the tables are a pickle, so never a
    folder that others can write."""
    from ..fsutil import user_cache_dir

    return user_cache_dir()


_comments: list = []
"""The comment tokens of the text being parsed: Lark ignores them, the formatter needs them."""


def _names_everywhere():
    """A postlexer that lets every state's lexer match a name, so a word is never split into a
    keyword and a rest.

    The contextual lexer only knows the terminals the parser accepts in its
    state; without a name among them, `speedx` would lex as `speed` then `x`.
    With it, a word that is a keyword the state accepts is that keyword and
    any other word is a name (which the parser then accepts or rejects whole).
    """
    from lark.lark import PostLex

    class NamesEverywhere(PostLex):
        always_accept = ("IDENT",)

        def process(self, stream):
            return stream

    return NamesEverywhere()


def drain_comments() -> list:
    """The comment tokens lexed since the last call (Lark ignores them; the formatter needs them)."""
    out = list(_comments)
    _comments.clear()
    return out


LARK_OPTIONS = {"parser": "lalr", "strict": True, "propagate_positions": True,
                "maybe_placeholders": False}
"""What both parsers are built with: LALR, no silent conflict resolution, positions on nodes."""


def build_lark(lexer: str, **options) -> Lark:
    """A Lark parser of the grammar with this lexer (imports Lark)."""
    from lark import Lark

    return Lark(grammar_text(), lexer=lexer, **LARK_OPTIONS, **options)


@lru_cache(maxsize=1)
def parser() -> Lark:
    """The LALR parser, with positions, in strict mode (no silent conflict resolution).

    The lexer is the contextual one, so keywords are not reserved: a word is
    lexed as a keyword only where the parser accepts that keyword, and as a
    name (IDENT) everywhere else, so ``const time = 5`` or ``section stop``
    parse. Where both a name and the keyword fit, the keyword wins: ``-> finish``
    is the end of the run, not a section named ``finish``. The error-recovering
    path in ``recover`` drives this same parser, and lexes as this lexer does.
    """
    import hashlib

    digest = hashlib.sha256((grammar_text() + __version__ + "contextual").encode()).hexdigest()
    return build_lark("contextual", postlex=_names_everywhere(),
                      cache=str(_cache_dir() / f"grammar-{digest[:16]}.cache"),
                      lexer_callbacks={"COMMENT": _comments.append})


@lru_cache(maxsize=1)
def fast_parser() -> FastParser:
    """The fast path: the same grammar read with every keyword as a keyword (``fastparse``).

    The contextual lexer compiles a scanner for each of some forty parser
    states on its first use (about 20 ms of `aek check`), and Lark's import
    costs as much again. A text the fast parser parses, the contextual one
    parses the same way (a keyword is read as a name only where the keyword
    would not fit), so only a text it refuses, one that uses a keyword as a
    name or has an error, goes on to ``parser()``.
    """
    from .fastparse import load_fast_parser

    return load_fast_parser(repr((sorted(LARK_OPTIONS.items()), grammar_text())),
                            lambda: build_lark("basic"), _comments.append)


def terminal_words() -> dict[str, str]:
    """Terminal name -> how to say it to a person (`speed`, a number, ...)."""
    named = {
        "NUMBER": "a number",
        "IDENT": "a name",
        "STRING": 'a quoted name ("...")',
        "$END": "the end of the file",
    }
    words: dict[str, str] = {}
    for term in parser().terminals:
        if term.name in named:
            words[term.name] = named[term.name]
        elif term.pattern.type == "str":
            words[term.name] = f"`{term.pattern.value}`"
        else:
            words[term.name] = term.name.lower()
    words["$END"] = named["$END"]
    return words


def keyword_terminals() -> dict[str, str]:
    """Literal text -> terminal name, for every keyword and punctuation mark."""
    return {t.pattern.value: t.name for t in parser().terminals if t.pattern.type == "str"}
