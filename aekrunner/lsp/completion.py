"""What may be written at the cursor: the keywords the grammar takes there, the units a number
takes, and the strategy's names where the grammar takes a name.

Why a module of its own: completion runs on the editor's text as it is being typed, which the
analysis may not have parsed (its names may be a few keystrokes old, or missing). The grammar's
side comes from the text itself (expect.py); the names come from the last AST that parsed, and
which of them fit comes from the tokens before the cursor: sections and blocks after `->`,
correction points after `correct`, profiles after `extends`, observations in a decision's `when`,
constants and the map's places where a value goes.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from functools import lru_cache
from typing import TYPE_CHECKING

from ..dsl import ast as A
from ..dsl import fmt
from ..dsl import text as T
from ..dsl.grammar import keyword_terminals
from ..dsl.hints import asked_dimension
from ..dsl.places import Places
from ..dsl.suggest import fold
from ..dsl.units import DIMENSION_WORDS, UNITS, UNITS_OF
from ..dsl.validate import PRESETS
from ..plan import BUILTIN_PROFILES
from .expect import Expected, expected
from .facts import area_text, facts, point_text, resolved_text
from .keywords import KEYWORDS

if TYPE_CHECKING:
    from .analysis import Analysis

KINDS = ("keyword", "unit", "section", "block", "const", "correction", "profile", "observation", "place",
         "preset")

_IDENT = re.compile(r"(?!\d)\w+")
_WORD_END = re.compile(r"\w*$")
_DIGITS = re.compile(r"\d*")
_SECTION = re.compile(r"[ \t\u3000]*section[ \t\u3000]+((?!\d)\w+)")


@dataclass(frozen=True)
class Item:
    """One completion: the text shown, its kind (one of KINDS), a short description, and the text
    that replaces the word being typed (from `word_start`)."""

    label: str
    kind: str
    detail: str
    insert_text: str


# ---- the word being typed ----------------------------------------------------------------------


def word_start(line: str, column: int) -> int | None:
    """The 1-based column where the word being typed before `column` starts: a name or keyword,
    or a quoted name from its `"`. None in a comment or in a number, where nothing is offered."""
    at = min(max(column, 1), len(line) + 1) - 1
    quote = None
    k = 0
    while k < at:
        ch = line[k]
        if quote is not None:
            if ch == "\\":
                k += 1
            elif ch == '"':
                quote = None
        elif ch == '"':
            quote = k
        elif ch == "#":
            return None
        k += 1
    if quote is not None:
        return quote + 1
    m = _WORD_END.search(line, 0, at)
    start = m.start() if m else at
    digits = _DIGITS.match(line, start, at)
    past = digits.end() if digits else start
    if past == at and past > start:
        return None  # a number being typed
    return past + 1


def _matches(label: str, prefix: str) -> bool:
    """Whether `label` completes `prefix`, compared folded; a quoted name also by its name alone,
    and a qualified one (`sec."name"`) by its block's name."""
    if prefix.startswith('"'):
        if '"' not in label:
            return False
        forms, prefix = [label.split('"', 1)[1]], prefix[1:]
    else:
        forms = [label, label.split('"', 1)[1]] if '"' in label else [label]
    want = fold(prefix)
    return any(fold(f).startswith(want) for f in forms)


# ---- the strategy's names ---------------------------------------------------------------------


@dataclass
class _Names:
    """The names a strategy defines, each with its detail, in the order they are written."""

    sections: list[str] = field(default_factory=list)
    blocks: dict[str, list[tuple[str, str]]] = field(default_factory=dict)
    consts: list[tuple[str, str]] = field(default_factory=list)
    corrections: list[tuple[str, str]] = field(default_factory=list)
    profiles: list[tuple[str, str]] = field(default_factory=list)
    observations: dict[str, str] = field(default_factory=dict)
    places: list[tuple[str, str]] = field(default_factory=list)


def _correction_detail(c: A.Correction) -> str:
    sets = [f"{f.key} {'by ' if f.relative else ''}{T.value(f.value)}" for f in c.fields
            if isinstance(f, A.CorrectionField)]
    return ", ".join((["from map"] if c.from_map else []) + sets) or "correction"


def _section_names(names: _Names, sec: A.Section) -> None:
    names.sections.append(sec.name)
    own = names.blocks.setdefault(sec.name, [])
    for b in sec.items:
        if isinstance(b, A.Decision):
            own.append((b.name, "decide"))
        elif isinstance(b, A.Block):
            own.append((b.name, fmt.method_text(b.method)))
            for f in b.fields:
                if isinstance(f, A.DetectField):
                    names.observations.setdefault(
                        f.name, f"detect {fmt.field_parts(f)[1]} in {T.quote(b.name)}")


def _collect(analysis: Analysis) -> _Names:
    names = _Names()
    strategy = analysis.strategy
    assert strategy is not None
    known = facts(analysis)
    for it in strategy.items:
        if isinstance(it, A.Section):
            _section_names(names, it)
        elif isinstance(it, A.Const):
            value = resolved_text(known.symbols.const_values.get(it.name)) if known else None
            names.consts.append((it.name, value or T.value(it.value)))
        elif isinstance(it, A.Correction):
            names.corrections.append((it.name, _correction_detail(it)))
        elif isinstance(it, A.Profile):
            names.profiles.append((it.name, f"extends {it.base}" if it.base else "profile"))
    if isinstance(analysis.places, Places):
        names.places += [(n, point_text(*p)) for n, p in analysis.places.points.items()]
        names.places += [(n, area_text(a)) for n, a in analysis.places.areas.items()]
    return names


_known: list[tuple[A.Strategy, object, _Names]] = []


def _names(analysis: Analysis | None) -> _Names:
    """The names of the analysis's AST, gathered once per AST."""
    if analysis is None or analysis.strategy is None:
        return _Names()
    for strategy, places, names in _known:
        if strategy is analysis.strategy and places is analysis.places:
            return names
    names = _collect(analysis)
    _known.insert(0, (analysis.strategy, analysis.places, names))
    del _known[4:]
    return names


# ---- what fits at the cursor ------------------------------------------------------------------


def _section_before(text: str, end: int) -> str | None:
    """The section whose `section NAME {` line comes last before the offset `end`."""
    start = text.rfind("\n", 0, end) + 1
    while True:
        m = _SECTION.match(text, start, end)
        if m is not None:
            return m.group(1)
        if start == 0:
            return None
        start = text.rfind("\n", 0, start - 1) + 1


def _place_name(name: str) -> str:
    return name if T.IDENTIFIER.fullmatch(name) else T.quote(name)


def _targets(names: _Names, exp: Expected, own: str | None) -> list[Item]:
    out = []
    if "IDENT" in exp.accepts:
        out += [Item(s, "section", "section", s) for s in names.sections]
    if "STRING" in exp.accepts:
        for sec in names.sections:
            for block, detail in names.blocks.get(sec, []):
                label = T.quote(block) if sec == own else f"{sec}.{T.quote(block)}"
                out.append(Item(label, "block", f"{detail} (section {sec})", label))
    return out


def _named(names: _Names, exp: Expected, text: str, end: int) -> list[Item]:
    """The strategy's names that the grammar and the tokens before the cursor call for."""
    recent, accepts = exp.recent, exp.accepts
    last = recent[-1].type if recent else None
    if last == "_ARROW":
        return _targets(names, exp, _section_before(text, end))
    if last == "DOT" and len(recent) >= 2 and recent[-2].type == "MAP":
        return [Item(_place_name(n), "place", d, _place_name(n)) for n, d in names.places]
    if last == "DOT" and len(recent) >= 3 and recent[-2].type == "IDENT" and recent[-3].type == "_ARROW":
        sec = recent[-2].value
        return [Item(T.quote(b), "block", f"{d} (section {sec})", T.quote(b))
                for b, d in names.blocks.get(sec, [])]
    if "IDENT" not in accepts:
        return []
    if last == "CORRECT" or (last == "COMMA" and "NUMBER" not in accepts):  # `correct A, B`
        return [Item(n, "correction", d, n) for n, d in names.corrections]
    if last == "EXTENDS":
        own = [Item(n, "profile", d, n) for n, d in names.profiles]
        return own + [Item(n, "profile", "built in", n) for n in BUILTIN_PROFILES
                      if n not in {p for p, _ in names.profiles}]
    preset = _words().get(last or "")
    if preset in PRESETS and keyword_terminals()["by"] not in accepts:  # `drive direct`; not a
        return [Item(w, "preset", f"`{preset}`", w) for w in PRESETS[preset]]  # correction's heading
    if "NOT" in accepts:  # a decision's condition
        return [Item(n, "observation", d, n) for n, d in names.observations.items()]
    if "NUMBER" in accepts or "MAP" in accepts:  # a value
        out = [Item(n, "const", d, n) for n, d in names.consts]
        return out + [Item(f"map.{_place_name(n)}", "place", d, f"map.{_place_name(n)}")
                      for n, d in names.places]
    return []


@lru_cache(maxsize=1)
def _words() -> dict[str, str]:
    """Terminal -> keyword, for the keywords that are words."""
    return {t: w for w, t in keyword_terminals().items() if _IDENT.fullmatch(w) or w in UNITS}


def _units(exp: Expected) -> list[Item]:
    """The units the parser takes after the number just read, of the dimension it asks for."""
    if not exp.recent or exp.recent[-1].type != "NUMBER":
        return []
    asked = asked_dimension(list(exp.recent))
    fitting = list(UNITS) if asked is None else UNITS_OF.get(asked.dim, [])
    terminals = keyword_terminals()
    return [Item(u, "unit", DIMENSION_WORDS[UNITS[u][0]], u) for u in fitting
            if terminals.get(u) in exp.accepts]


def _keywords(exp: Expected) -> list[Item]:
    words = _words()
    found = sorted(words[t] for t in exp.accepts if t in words and words[t] not in UNITS)
    return [Item(w, "keyword", KEYWORDS[w].kind if w in KEYWORDS else "keyword", w) for w in found]


def complete(analysis: Analysis | None, text: str, line: int, column: int) -> list[Item]:
    """What may be written at a 1-based line and code-point column of `text`, the editor's text
    (which may not parse; `analysis` may be of an older text, or None): the items that complete
    the word being typed there, names first, then units, then keywords."""
    lines = text.split("\n")
    if not 0 < line <= len(lines):
        return []
    current = lines[line - 1]
    start = word_start(current, column)
    if start is None:
        return []
    prefix = current[start - 1:min(max(column, 1), len(current) + 1) - 1]
    end = sum(len(x) + 1 for x in lines[:line - 1]) + start - 1
    exp = expected(text, end)
    items = _named(_names(analysis), exp, text, end) + _units(exp) + _keywords(exp)
    seen: set[str] = set()
    out = []
    for it in items:
        if it.label not in seen and _matches(it.label, prefix):
            seen.add(it.label)
            out.append(it)
    return out
