"""Hints for the syntax mistakes people make most, worked out from the text around the error.

Why: the recovering parse knows what the grammar expected, but a message built from that alone
can mislead (`600 mn` is a letter away from `m`, yet a distance of 600 m is not what was meant;
a full-width `：` is not fixed by writing `:`). These functions look at the words before the error
and at the characters around it, so that ``recover`` can say what the writer most likely meant.
They only read text and tokens; ``recover`` decides when each applies.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Sequence
from functools import lru_cache
from typing import TYPE_CHECKING, NamedTuple

from . import spec as S
from .kinds import CONDITIONS, METHODS
from .positions import lexed
from .suggest import edit_distance, nearest
from .units import DIMENSION_WORDS, UNITS, UNITS_OF

if TYPE_CHECKING:
    from lark import Token


class Asked(NamedTuple):
    """What the number just read measures, and how a message names the thing that asks for it."""

    dim: str  # a dimension of ``units.DIMENSION_WORDS``
    what: str  # `distance`, `sonar below`, a coordinate, ...


# the block fields, profile keys, light and correction keys: word -> the dimension of its values;
# validate.py checks the same dimensions (FIELD_CHECKS, PROFILE_KEYS, check_light, check_correction)
FIELD_DIMENSIONS = {
    "speed": S.NONE, "pd": S.NONE, "pid": S.NONE, "target": S.FRACTION, "pwm_offset": S.NONE,
    "tolerance": S.ANGLE, "range": S.LENGTH,
    "wheel_radius": S.LENGTH, "half_tread": S.LENGTH, "k_f": S.NONE, "k_i": S.NONE,
    "k_thetadot": S.NONE, "k_phidot": S.NONE, "a_d": S.NONE, "a_r": S.NONE, "gyro_offset": S.NONE,
    "battery": S.NONE, "white": S.NONE, "black": S.NONE, "gray": S.NONE, "smoothing": S.NONE,
    "heading": S.ANGLE, "x": S.LENGTH, "y": S.LENGTH,
}
_WORDED = {("detect", "from"): S.ANGLE, ("detect", "to"): S.ANGLE, ("heading", "by"): S.ANGLE,
           ("x", "by"): S.LENGTH, ("y", "by"): S.LENGTH}
_REACH = 8
"""How many tokens back from a number the word that owns it may be (`pitch above 25 deg for 2`)."""


@lru_cache(maxsize=1)
def _owners() -> dict[tuple[str, str], Asked]:
    """(keyword of a condition, method or field, the word just before its value) -> what it asks.

    Conditions and methods come from their declarations: an argument written after its own word
    is found under that word (`pitch`, `for`); one without a word follows the keyword or the word
    chosen by an earlier argument (`turn by -90 deg`).
    """
    out: dict[tuple[str, str], Asked] = {}
    declared = [(k, c.syntax.args) for k, c in CONDITIONS.items()]
    declared += [(k, m.syntax.args) for k, m in METHODS.items()]
    for kind, args in declared:
        before = [kind]
        for arg in args:
            if arg.choices:
                before += arg.choices
                continue
            if arg.dim in (S.POINT, S.AREA):
                continue  # its numbers are a point's coordinates: see asked_dimension
            dim = S.NONE if arg.dim == S.COUNT else arg.dim
            what = f"`{kind} {arg.word}`" if arg.word and not arg.optional else f"`{arg.word or kind}`"
            for word in [arg.word] if arg.word else before:
                out[(kind, word)] = Asked(dim, what)
    for word, dim in FIELD_DIMENSIONS.items():
        out[(word, word)] = Asked(dim, f"`{word}`")
    for (owner, word), dim in _WORDED.items():
        out[(owner, word)] = Asked(dim, f"`{owner} {word}`")
    return out


def asked_dimension(fed: Sequence[Token]) -> Asked | None:
    """What the number that ``fed`` ends with measures, from the words before it; None when any
    dimension will do (`const A = 5 mm`) or the words say nothing."""
    j = len(fed) - 2
    while j >= 0 and (fed[j].type == "NUMBER" or str(fed[j]) in UNITS):
        j -= 1  # the earlier values of the same field (`pd 0.8 20`, `k_f 1 2 3 4`)
    if j < 0:
        return None
    word = str(fed[j])
    if word in ("(", ",", "r"):  # a coordinate of a point, or the radius of a circle
        return Asked(S.LENGTH, "a coordinate" if word != "r" else "a radius")
    owners = _owners()
    for k in range(j, max(j - _REACH, -1), -1):
        hit = owners.get((str(fed[k]), word))
        if hit is not None:
            return hit
    return None


def unit_hint(word: str, asked: Asked | None, keywords: Iterable[str] = ()) -> str | None:
    """The hint for ``word``, written where a unit of ``asked`` may go (any unit when None), when
    it is no farther from a unit than from the other ``keywords`` the parser takes there (right
    after a number, a unit is the likelier): the nearest unit of that dimension, or that the
    value takes no unit."""
    units = list(UNITS) if asked is None or asked.dim == S.NONE else UNITS_OF[asked.dim]
    near = nearest(word, units)
    other = nearest(word, [k for k in keywords if k not in UNITS])
    if not near or (other and edit_distance(word, other[0]) < edit_distance(word, near[0])):
        return None
    if asked is None:
        return f"did you mean `{near[0]}`?"
    if asked.dim == S.NONE:
        return f"{asked.what} is a plain number: write it without a unit"
    return f"did you mean `{near[0]}`? {asked.what} is {DIMENSION_WORDS[asked.dim]}"


def other_units(asked: Asked | None) -> set[str]:
    """The units that cannot be meant where ``asked`` goes: those of other dimensions."""
    if asked is None:
        return set()
    return {u for u in UNITS if asked.dim == S.NONE or UNITS[u][0] != asked.dim}


# ---- characters ---------------------------------------------------------------------------

QUOTES = {"「": "」", "『": "』", "“": "”", "〝": "〟", "＂": "＂", "'": "'", "‘": "’"}
"""Quotation marks that are not the language's `"`, each with its closing mark."""

_WORDS = re.compile(r"\w+(?:[ \t]+\w+)*")
_DASHED = re.compile(r"-\w+(?:-\w+)*")
_DIGITS = re.compile(r"[0-9]+")
_MORE_NUMBER = re.compile(r"\.[0-9][0-9.]*(?:[eE][+-]?[0-9]+)?")


def quoted_end(text: str, at: int) -> int | None:
    """The end of a name in the wrong quotation marks (`「停止」`) that starts at ``at``, if
    its closing mark is on the same line."""
    close = QUOTES.get(text[at])
    if close is None:
        return None
    eol = text.find("\n", at)
    end = text.find(close, at + 1, len(text) if eol < 0 else eol)
    if end < 0 or '"' in text[at + 1:end]:
        return None
    return end + 1


def comment_end(text: str, at: int) -> int | None:
    """The end of the line when a `//` comment starts at ``at``."""
    if not text.startswith("//", at):
        return None
    eol = text.find("\n", at)
    return len(text) if eol < 0 else eol


def dashed_name(text: str, prev: Token | None, at: int) -> tuple[str, int] | None:
    """A name written with `-` (`left-side`) whose `-` is at ``at``: the whole name and where it
    ends. ``prev`` is the token before the `-`, which must be a name touching it."""
    if prev is None or prev.type != "IDENT" or lexed(prev.end_pos) != at:
        return None
    m = _DASHED.match(text, at)
    return (str(prev) + m.group(), m.end()) if m else None


def decimal_comma(text: str, prev: Token | None, comma: Token) -> str | None:
    """`0,8` as the number it was meant to be (`0.8`), when ``comma`` sits between digits."""
    if prev is None or prev.type != "NUMBER" or prev.end_pos != comma.start_pos:
        return None
    m = _DIGITS.match(text, lexed(comma.end_pos))
    return f"{prev}.{m.group()}" if m else None


def malformed_number_end(text: str, num: Token) -> int | None:
    """Where a number that goes on with a second decimal point (`0.8.0`) ends, or None."""
    m = _MORE_NUMBER.match(text, lexed(num.end_pos))
    return m.end() if m else None


def abort_reason(text: str, word: Token) -> tuple[str, int]:
    """The words of an unquoted abort reason that starts with ``word``, up to the end of its line
    (or a `}` or `#` on it), and where they end."""
    m = _WORDS.match(text, lexed(word.start_pos))
    return (m.group(), m.end()) if m else (str(word), lexed(word.end_pos))
