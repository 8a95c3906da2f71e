"""What the editor shows on hovering a word: a name's definition and value, a place of the map's
coordinates, a keyword's meaning in the reference's words.

Why a module of its own: a hover reads the name index, the checked AST and the validator's own
resolved values (facts.py) and answers in markdown, the one format every editor shows; the server
only turns the span into a range. Names are printed by the formatter's printers (fmt.py,
text.py), so a hover shows a definition as `aek fmt` writes it.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from ..dsl import ast as A
from ..dsl import fmt, scope
from ..dsl import text as T
from ..dsl.places import Places
from ..plan import Adjust
from .facts import Facts, area_text, facts, kind_words, point_text, resolved_text, where
from .keywords import KEYWORDS

if TYPE_CHECKING:
    from .analysis import Analysis
    from .names import Occurrence

_WORD = re.compile(r"\w+|%")
_LINK = re.compile(r"\[([^\]]+)\]\([^)]*\)")


@dataclass(frozen=True)
class Hover:
    """The markdown to show, and the span of the text it is about."""

    markdown: str
    span: A.Span


def hover(analysis: Analysis, line: int, column: int) -> Hover | None:
    """The hover at a 1-based line and code-point column of the analysed file, or None."""
    lines = analysis.text.split("\n")
    occ = _occurrence(analysis, lines, line, column)
    if occ is not None:
        about = _ABOUT[occ.key[0]](analysis, occ)
        if about:
            return Hover(about, occ.span)
    place = _place_at(analysis, lines, line, column)
    if place is not None:
        return Hover(_place(analysis, place), place.span)
    return _keyword(analysis, lines, line, column)


# ---- what is under the cursor ----------------------------------------------------------------


def _written(lines: list[str], span: A.Span, name: str) -> bool:
    """Whether the text still has `name` at `span` (a stale index may point elsewhere)."""
    if span.line > len(lines) or span.end_line != span.line:
        return False
    return lines[span.line - 1][span.column - 1:span.end_column - 1] == name


def _occurrence(analysis: Analysis, lines: list[str], line: int, column: int) -> Occurrence | None:
    if analysis.index is None:
        return None
    occ = analysis.index.at(analysis.path, line, column)
    if occ is None or (analysis.stale and not _written(lines, occ.span, occ.key[-1])):
        return None
    return occ


def _place_at(analysis: Analysis, lines: list[str], line: int, column: int) -> A.MapName | None:
    """The `map.NAME` written at the point, from the items that span its line."""
    if analysis.strategy is None:
        return None
    for item in analysis.strategy.items:
        s = item.span
        if s.file != analysis.path or not s.line <= line <= s.end_line:
            continue
        for node in item.walk():
            n = node.span
            if isinstance(node, A.MapName) and n.line == line and n.column <= column <= n.end_column:
                if not analysis.stale or _written(lines, A.Span(n.file, n.line, n.column, n.line,
                                                                n.column + 3), "map"):
                    return node
    return None


def _in_code(text: str, at: int) -> bool:
    """Whether the 0-based index `at` of a line is outside its strings and its comment."""
    quoted = False
    k = 0
    while k < at:
        ch = text[k]
        if quoted and ch == "\\":
            k += 1
        elif ch == '"':
            quoted = not quoted
        elif ch == "#" and not quoted:
            return False
        k += 1
    return not quoted


def _keyword(analysis: Analysis, lines: list[str], line: int, column: int) -> Hover | None:
    if not 0 < line <= len(lines):
        return None
    text = lines[line - 1]
    for m in _WORD.finditer(text):
        if m.start() < column <= m.end() + 1 and m.group() in KEYWORDS and _in_code(text, m.start()):
            entry = KEYWORDS[m.group()]
            heads = "; ".join(f"§ {h}" for h in entry.headings)
            body = _LINK.sub(r"\1", entry.text)  # the reference's links lead nowhere from a hover
            markdown = f"**`{m.group()}`** · {entry.kind}\n\n{body}\n\n*The language reference, {heads}*"
            before = sum(len(x) + 1 for x in lines[:line - 1])
            start = len(analysis.text[:before + m.start()].encode("utf-8"))
            span = A.Span(analysis.path, line, m.start() + 1, line, m.end() + 1, start,
                          start + len(m.group().encode("utf-8")))
            return Hover(markdown, span)
        if m.start() >= column:
            break
    return None


# ---- names -------------------------------------------------------------------------------------


def _code(text: str) -> str:
    return f"```aek\n{text}\n```"


def _printed(node: A.Node) -> str:
    """The node as `aek fmt` writes it."""
    return "\n".join(fmt.INDENT * u.level + u.text for u in fmt.units_of(node, 0))


def _defined(analysis: Analysis, occ: Occurrence) -> Occurrence | None:
    assert analysis.index is not None
    return analysis.index.definitions.get(occ.key)


def _const(analysis: Analysis, occ: Occurrence) -> str:
    name = occ.key[1]
    found = _defined(analysis, occ)
    if found is None or not isinstance(found.node, A.Const):
        return f"constant `{name}`: not defined"
    const = found.node
    out = [f"**const** `{name}`", _code(_printed(const))]
    known = facts(analysis)
    resolved = known.symbols.const_values.get(name) if known else None
    if resolved is not None:
        out.append(f"= `{resolved_text(resolved)}`: {kind_words(resolved)}, in canonical units")
    out.append(f"Defined at {where(const.span, analysis.path)}.")
    return "\n\n".join(out)


def _adjust(key: str, adjust: Adjust) -> str:
    amount = f"{adjust.value:+.6g}" if adjust.relative else f"{adjust.value:.6g}"
    unit = "deg" if key == "heading" else "mm"
    if adjust.relative:
        return f"- `{key}` by {amount} {unit}, added to the estimate"
    return f"- `{key}` set to {amount} {unit}"


def _correction_facts(analysis: Analysis, node: A.Correction, known: Facts | None) -> list[str]:
    """What the correction sets and where, resolved: from the plan, else from the map's table or
    the validator's values of its area."""
    planned = known.plan.corrections.get(node.name) if known and known.plan else None
    if planned is not None:
        sets = [_adjust(k, a) for k in ("heading", "x", "y") if (a := getattr(planned, k)) is not None]
        return [*sets, f"- within {area_text(planned.area)}"]
    places = analysis.places
    if node.from_map and isinstance(places, Places) and node.name in places.table:
        entry = places.table[node.name]
        sets = []
        for k in ("heading", "x", "y"):
            if getattr(entry, k) is not None:
                sets.append(_adjust(k, Adjust(getattr(entry, k))))
            elif getattr(entry, "d" + k) is not None:
                sets.append(_adjust(k, Adjust(getattr(entry, "d" + k), True)))
        return ["The map's table (before this strategy's own fields):", *sets,
                f"- within {area_text(entry.within)}"]
    if known is not None:
        from ..dsl.diagnostics import Reporter
        from ..dsl.symbols import Values

        for f in node.fields:
            if isinstance(f, A.CorrectionWithin):
                area = Values(known.symbols, Reporter()).area(f.area)
                if area is not None:
                    return [f"- within {area_text(area)}"]
    return []


def _correction(analysis: Analysis, occ: Occurrence) -> str:
    name = occ.key[1]
    found = _defined(analysis, occ)
    if found is None or not isinstance(found.node, A.Correction):
        return f"correction point `{name}`: not defined"
    node = found.node
    head = f"**correction** `{name}`" + (", from the map's correction table" if node.from_map else "")
    out = [head, _code(_printed(node))]
    resolved = _correction_facts(analysis, node, facts(analysis))
    if resolved:
        out.append("\n".join(resolved))
    out.append(f"Defined at {where(node.span, analysis.path)}.")
    return "\n\n".join(out)


def _item_line(item: A.Node) -> str | None:
    if isinstance(item, A.Block):
        return f"`block {T.quote(item.name)} {fmt.method_text(item.method)}`"
    if isinstance(item, A.Decision):
        return f"`decide {T.quote(item.name)}`"
    if isinstance(item, A.Defaults):
        return None
    return f"`{_printed(item)}`"


def _section(analysis: Analysis, occ: Occurrence) -> str:
    name = occ.key[1]
    found = _defined(analysis, occ)
    if found is None or not isinstance(found.node, A.Section):
        return f"section `{name}`: not defined"
    sec = found.node
    items = [line for it in sec.items if (line := _item_line(it)) is not None]
    listed = "\n".join(f"{k}. {line}" for k, line in enumerate(items, 1)) or "(no blocks)"
    return "\n\n".join([f"**section** `{name}`", listed,
                        f"Defined at {where(sec.span, analysis.path)}."])


def _speed(analysis: Analysis, speed: A.Node, own: bool) -> str:
    assert isinstance(speed, A.SpeedField)
    out = f"speed `{fmt.field_parts(speed)[1]}`"
    known = facts(analysis)
    if isinstance(speed.value, A.Ref) and known is not None:
        value = resolved_text(known.symbols.const_values.get(speed.value.name))
        if value is not None:
            out += f" (`{speed.value.name}` = {value})"
    if not own:
        out += f", from the `defaults` at {where(speed.span, analysis.path)}"
    return out


def _ends(analysis: Analysis, block: A.Block, defaults: dict[str, A.Node]) -> list[str]:
    own = {id(c) for f in block.fields if isinstance(f, A.UntilField) for c in f.conditions}
    out = []
    for c in scope.conditions(block, defaults):
        then = "" if c.branch is not None else " (then the next item)"
        shared = "" if id(c) in own else f", shared guard at {where(c.span, analysis.path)}"
        out.append(f"- `{T.condition(c)}`{then}{shared}")
    return out


def _block_text(analysis: Analysis, sec: str, node: A.Block | A.Decision) -> str:
    head = f"**{'block' if isinstance(node, A.Block) else 'decide'}** {T.quote(node.name)} " \
           f"of section `{sec}`"
    if isinstance(node, A.Decision):
        return "\n\n".join([head, _code(_printed(node)), f"Defined at {where(node.span, analysis.path)}."])
    assert analysis.strategy is not None
    defaults = next((d for _, b, d in scope.blocks(analysis.strategy) if b is node), {})
    fields = scope.effective(node, defaults)
    out = [head, _code(f"block {T.quote(node.name)} {fmt.method_text(node.method)}")]
    if "speed" in fields:
        out.append(_speed(analysis, fields["speed"], any(f is fields["speed"] for f in node.fields)))
    ends = _ends(analysis, node, defaults)
    if ends:
        out.append("Ends when:\n" + "\n".join(ends))
    if node.method.syntax.ends_itself:
        out.append("It also ends by itself when it reaches its heading.")
    out.append(f"Defined at {where(node.span, analysis.path)}.")
    return "\n\n".join(out)


def _block(analysis: Analysis, occ: Occurrence) -> str:
    _, sec, name = occ.key
    found = _defined(analysis, occ)
    if found is not None and isinstance(found.node, A.Block | A.Decision):
        return _block_text(analysis, sec, found.node)
    assert analysis.strategy is not None
    having = [s.name for s in analysis.strategy.items if isinstance(s, A.Section)
              and any(isinstance(b, A.Block | A.Decision) and b.name == name for b in s.items)]
    if len(having) > 1:
        listed = ", ".join(f"`{s}`" for s in having)
        return (f"block {T.quote(name)} is in several sections ({listed}): name the one meant, "
                f"as in `{having[0]}.{T.quote(name)}`")
    return f"block {T.quote(name)}: not defined"


def _builtin_profile(name: str) -> str | None:
    """What a built-in profile holds, in the profile's own words."""
    from ..plan import BUILTIN_PROFILES

    p = BUILTIN_PROFILES.get(name)
    if p is None:
        return None
    return (f"the built-in profile `{name}`: `wheel_radius {p.wheel_radius_mm:g} mm`, "
            f"`half_tread {p.half_tread_mm:g} mm`, `drive {p.drive}`, `gains {p.gains}`, "
            f"`heading {p.heading}` (docs/language.md, 4.4 profile)")


def _profile(analysis: Analysis, occ: Occurrence) -> str:
    name = occ.key[1]
    found = _defined(analysis, occ)
    if found is None or not isinstance(found.node, A.Profile):
        builtin = _builtin_profile(name)
        return f"**profile** `{name}`: {builtin}" if builtin else f"profile `{name}`: not defined"
    assert analysis.strategy is not None
    profiles = {p.name: p for p in analysis.strategy.items if isinstance(p, A.Profile)}
    node: A.Profile | None = found.node
    out = [f"**profile** `{name}`"]
    seen: set[str] = set()
    while node is not None and node.name not in seen:
        seen.add(node.name)
        if node is not found.node:
            out.append(f"which extends `{node.name}` ({where(node.span, analysis.path)}):")
        out.append(_code(_printed(node)))
        base = node.base
        node = profiles.get(base) if base is not None else None
        if node is None and base is not None and (builtin := _builtin_profile(base)):
            out.append(f"which extends {builtin}.")
    out.append(f"Defined at {where(found.node.span, analysis.path)}.")
    return "\n\n".join(out)


def _observation(analysis: Analysis, occ: Occurrence) -> str:
    name = occ.key[1]
    assert analysis.strategy is not None
    windows = []
    for sec in analysis.strategy.items:
        if not isinstance(sec, A.Section):
            continue
        for b in sec.items:
            if not isinstance(b, A.Block):
                continue
            for f in b.fields:
                if isinstance(f, A.DetectField) and f.name == name:
                    windows.append(f"- `detect {fmt.field_parts(f)[1]}` in block {T.quote(b.name)} "
                                   f"(`{fmt.method_text(b.method)}`) of section `{sec.name}`, "
                                   f"{where(f.span, analysis.path)}")
    if not windows:
        return f"observation `{name}`: no scan block detects it"
    return "\n\n".join([f"**observation** `{name}`: true when a partition was seen in",
                        "\n".join(windows)])


_ABOUT: dict[str, Callable[[Analysis, Occurrence], str]] = {
    "const": _const, "correction": _correction, "section": _section, "block": _block,
    "profile": _profile, "observation": _observation,
}


def _place(analysis: Analysis, node: A.MapName) -> str:
    shown = T.value(node)
    places = analysis.places
    if not isinstance(places, Places):
        why = places if isinstance(places, str) else "no map is known here"
        return f"`{shown}` names a place of the map, but {why}"
    course = f"the map `{places.map}`, {places.side.upper()} course"
    if node.name in places.points:
        return f"**{shown}**: a point of {course}\n\n`{point_text(*places.points[node.name])}`"
    if node.name in places.areas:
        return f"**{shown}**: an area of {course}\n\n`{area_text(places.areas[node.name])}`"
    return f"`{shown}`: {course} has no place of that name"
