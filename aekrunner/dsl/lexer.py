"""The fast path's lexer: Lark's basic lexer, in one regular expression and one loop.

Lark's basic lexer is general (several scanners, callbacks per token, a line
counter object); for `aek check` it was a tenth of the run, and building its
scanners on every start cost as much again. This one reads the same
terminals of the same grammar and gives the same tokens, with the same types
and positions: the terminals in Lark's order (priority, then the longest
possible match, then the longest text, then the name), the first alternative
that matches wins, and a keyword that a name pattern also matches is found
by looking the name up, as Lark's "unless" callbacks do. tests/dsl/
test_lexer.py compares the two on every strategy of the repository and on
generated texts.

It makes tokens of the class it is given (the fast path's parser has its own
``Token`` class) and imports nothing of Lark.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable, Iterator
from typing import Any


class NoTokenAt(Exception):
    """No terminal matches at this place of the text."""

    def __init__(self, pos: int, line: int, column: int) -> None:
        super().__init__(f"no token at line {line}, column {column}")
        self.pos, self.line, self.column = pos, line, column


def _order(term) -> tuple:
    """Lark's order of trying terminals (the sort key of its basic lexer)."""
    return (-term.priority, -term.pattern.max_width, -len(term.pattern.value), term.name)


class OneRegexLexer:
    """Tokens of a whole text; ignored terminals are dropped after their callbacks run."""

    def __init__(self, terminals: Iterable, ignore: Iterable[str],
                 callbacks: dict[str, Callable[[Any], object]], token: type,
                 flags: int = 0) -> None:
        terms = sorted(terminals, key=_order)
        regexps = [t for t in terms if t.pattern.type != "str"]
        compiled = {t.name: re.compile(t.pattern.to_regexp(), flags) for t in regexps}
        # a string that a pattern of the same priority matches whole is that pattern's token,
        # retyped; it leaves the alternatives when its flags are no more than the pattern's
        self._retype: dict[str, dict[str, str]] = {}
        embedded: set[str] = set()
        for r in regexps:
            for s in terms:
                if s.pattern.type != "str" or s.priority != r.priority:
                    continue
                m = compiled[r.name].match(s.pattern.value)
                if m is not None and m.group(0) == s.pattern.value:
                    self._retype.setdefault(r.name, {})[s.pattern.value] = s.name
                    if s.pattern.flags <= r.pattern.flags:
                        embedded.add(s.name)
        self._regex = re.compile("|".join(
            f"(?P<{t.name}>{t.pattern.to_regexp()})" for t in terms if t.name not in embedded), flags)
        self._ignore = frozenset(ignore)
        self._callbacks = dict(callbacks)
        self._token = token

    def lex(self, text: str) -> Iterator[Any]:
        match, retype, token = self._regex.match, self._retype, self._token
        ignore, callbacks = self._ignore, self._callbacks
        pos, line, line_start, size = 0, 1, 0, len(text)
        while pos < size:
            m = match(text, pos)
            if m is None:
                raise NoTokenAt(pos, line, pos - line_start + 1)
            name: str = m.lastgroup  # type: ignore[assignment]  # every alternative is a group
            value = m.group(0)
            end = m.end()
            if name in retype:
                name = retype[name].get(value, name)
            start_line, column = line, pos - line_start + 1
            breaks = value.count("\n")
            if breaks:
                line += breaks
                line_start = pos + value.rindex("\n") + 1
            if name not in ignore:
                yield token(name, value, pos, start_line, column, line, end - line_start + 1, end)
            elif name in callbacks:
                callbacks[name](token(name, value, pos, start_line, column, line,
                                      end - line_start + 1, end))
            pos = end
