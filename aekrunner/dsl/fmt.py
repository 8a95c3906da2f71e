"""The canonical layout, generated from the AST and its comments: the parser's inverse.

Printing happens in two passes. Printers (one per node kind, found in a
table) turn nodes into *units*: output lines that remember the source line
they came from. Then comments are placed by those source lines: a comment
alone on its line leads the next unit, a comment after code trails the last
unit printed from that line, and blank lines between statements are kept
(collapsed to one).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from . import ast as A
from . import text as T

INDENT = "  "


@dataclass
class Unit:
    """One output line: its indent level and text, and the source line it stands for."""

    level: int
    text: str
    line: int  # source line this unit anchors to (0 for generated nodes without positions)
    closes: bool = False


def _line(node: A.Node) -> int:
    return node.span.line


def _end(node: A.Node) -> int:
    return node.span.end_line


# ---- fields ---------------------------------------------------------------


def field_parts(f: A.Node) -> tuple[str, str]:
    """(keyword, rest) of a one-line field, so keywords can be aligned."""
    return FIELD_PARTS[f.kind](f)


# field kind -> its printer; each takes the field class of its kind
FIELD_PARTS: dict[str, Callable[[Any], tuple[str, str]]] = {
    "speed": lambda f: ("speed", T.value(f.value) + (
        f" to {T.value(f.to)} over {T.value(f.over)}" if f.to is not None and f.over is not None else "")),
    "gains": lambda f: ("pd", f"{T.value(f.p)} {T.value(f.d)}") if f.i is None
    else ("pid", f"{T.value(f.p)} {T.value(f.i)} {T.value(f.d)}"),
    "target": lambda f: ("target", T.value(f.value)),
    "pwm_offset": lambda f: ("pwm_offset", T.value(f.value)),
    "tolerance": lambda f: ("tolerance", T.value(f.value)),
    "range": lambda f: ("range", T.value(f.value)),
    "detect": lambda f: ("detect", f"{f.name} from {T.value(f.start)} to {T.value(f.end)}"),
    "correct": lambda f: ("correct", ", ".join(f.names)),
    "profile_field": lambda f: (f.key, " ".join(T.value(v) for v in f.values)),
    "light_field": lambda f: (f.key, T.value(f.value) + (f" .. {T.value(f.to)}" if f.to is not None else "")),
}


def _aligned(fields, level: int) -> list[Unit]:
    """One unit per field; keywords padded to the longest of the run, `until` printed as is."""
    out: list[Unit] = []
    plain = [f for f in fields if f.kind != "until"]
    width = max((len(field_parts(f)[0]) for f in plain), default=0)
    for f in fields:
        if f.kind == "until":
            out.extend(until_units(f, level))
        else:
            key, rest = field_parts(f)
            out.append(Unit(level, f"{key.ljust(width)} {rest}".rstrip(), _line(f)))
    return out


def until_units(f: A.UntilField, level: int) -> list[Unit]:
    if len(f.conditions) == 1:
        return [Unit(level, f"until {T.condition(f.conditions[0])}", _line(f))]
    units = [Unit(level, "until {", _line(f))]
    units += [Unit(level + 1, T.condition(c), _line(c)) for c in f.conditions]
    units.append(Unit(level, "}", _end(f), closes=True))
    return units


def _braced(head: str, node: A.Node, body: list[Unit], level: int) -> list[Unit]:
    if not body:
        return [Unit(level, f"{head} {{ }}", _line(node))]
    return [Unit(level, f"{head} {{", _line(node)), *body, Unit(level, "}", _end(node), closes=True)]


# ---- items ----------------------------------------------------------------


def block_units(b: A.Block, level: int) -> list[Unit]:
    return _braced(f"block {T.quote(b.name)} {method_text(b.method)}", b,
                   _aligned(b.fields, level + 1), level)


def method_text(m: A.MethodNode) -> str:
    return T.written(m)


def decision_units(d: A.Decision, level: int) -> list[Unit]:
    body = [Unit(level + 1, f"when {T.expr(c.when)} -> {T.target(c.branch)}", _line(c)) for c in d.cases]
    if d.otherwise is not None:
        body.append(Unit(level + 1, f"otherwise -> {T.target(d.otherwise)}", _line(d.otherwise)))
    return _braced(f"decide {T.quote(d.name)}", d, body, level)


def section_units(s: A.Section, level: int) -> list[Unit]:
    body: list[Unit] = []
    for item in s.items:
        body += units_of(item, level + 1)
    return _braced(f"section {s.name}", s, body, level)


def correction_units(c: A.Correction, level: int) -> list[Unit]:
    parts = []
    for f in c.fields:
        if isinstance(f, A.CorrectionWithin):
            parts.append(f"within {T.value(f.area)}")
        else:
            parts.append(f"{f.key} {'by ' if f.relative else ''}{T.value(f.value)}")
    inner = "  ".join(parts)
    head = f"correction {c.name} from map" if c.from_map else f"correction {c.name}"
    if c.from_map and not parts:
        return [Unit(level, head, _line(c))]
    return [Unit(level, f"{head} {{ {inner} }}" if parts else f"{head} {{ }}", _line(c))]


def profile_units(p: A.Profile, level: int) -> list[Unit]:
    head = f"profile {p.name}" + (f" extends {p.base}" if p.base else "")
    return _braced(head, p, _aligned(p.fields, level + 1), level)


# node kind -> its printer; each takes the node class of its kind
PRINTERS: dict[str, Callable[[Any, int], list[Unit]]] = {
    "import": lambda n, lv: [Unit(lv, f"import {T.quote(n.path)}", _line(n))],
    "const": lambda c, lv: [Unit(lv, f"const {c.name} = {T.value(c.value)}", _line(c))],
    "profile": profile_units,
    "light": lambda n, lv: _braced("light", n, _aligned(n.fields, lv + 1), lv),
    "correction": correction_units,
    "defaults": lambda n, lv: _braced("defaults", n, _aligned(n.fields, lv + 1), lv),
    "section": section_units,
    "block": block_units,
    "decision": decision_units,
    "finish_stmt": lambda n, lv: [Unit(lv, "finish", _line(n))],
    "next_stmt": lambda n, lv: [Unit(lv, "next", _line(n))],
    "abort_stmt": lambda n, lv: [Unit(lv, "abort" + (f" {T.quote(n.reason)}" if n.reason is not None else ""),
                                      _line(n))],
}


def units_of(node: A.Node, level: int) -> list[Unit]:
    return PRINTERS[node.kind](node, level)


def _align_consts(units: list[Unit]) -> None:
    """Consecutive one-line constants line up on their `=`."""
    run: list[Unit] = []

    def flush() -> None:
        if len(run) > 1:
            width = max(u.text.index(" = ") for u in run)
            for u in run:
                name, rest = u.text.split(" = ", 1)
                u.text = f"{name.ljust(width)} = {rest}"
        run.clear()

    prev_line = None
    for u in units:
        if u.level == 0 and u.text.startswith("const ") and (prev_line is None or u.line <= prev_line + 1):
            run.append(u)
            prev_line = u.line
        else:
            flush()
            prev_line = u.line if u.level == 0 and u.text.startswith("const ") else None
            if prev_line is not None:
                run.append(u)
    flush()


# ---- comments and blank lines ---------------------------------------------


def _place(units: list[Unit], comments: tuple[A.Comment, ...]) -> list[str]:
    """Interleaves comments with the units by source line, and keeps blank lines."""
    leading: dict[int, list[A.Comment]] = {}
    trailing: dict[int, list[A.Comment]] = {}
    tail: list[A.Comment] = []
    anchors = [u.line for u in units]
    for c in sorted(comments, key=lambda c: (c.span.line, c.span.column)):
        line = c.span.line
        if c.own_line:
            k = next((i for i, a in enumerate(anchors) if a > line), None)
            (leading.setdefault(k, []) if k is not None else tail).append(c)
        else:
            same = [i for i, a in enumerate(anchors) if a == line]
            before = [i for i, a in enumerate(anchors) if a < line]
            k = same[-1] if same else (before[-1] if before else None)
            if k is None:
                leading.setdefault(0, []).append(c)
            else:
                trailing.setdefault(k, []).append(c)

    out: list[str] = []
    trails: dict[int, str] = {}  # output line -> its trailing comment, aligned at the end
    last_src = None  # source line of the last thing written

    def blank_before(src: int) -> None:
        if last_src is not None and src > last_src + 1 and out and not out[-1].endswith("{") and out[-1]:
            out.append("")

    for i, u in enumerate(units):
        inner = u.level + 1 if u.closes else u.level
        for c in leading.get(i, []):
            blank_before(c.span.line)
            out.append(INDENT * inner + c.text)
            last_src = c.span.line
        if not u.closes:
            blank_before(u.line)
        extra = trailing.get(i, [])
        if extra:
            trails[len(out)] = extra[0].text
        out.append(INDENT * u.level + u.text)
        for c in extra[1:]:
            out.append(INDENT * u.level + c.text)
        last_src = max(u.line, *(c.span.line for c in extra)) if extra else u.line
    for c in tail:
        blank_before(c.span.line)
        out.append(c.text)
        last_src = c.span.line
    _align_trailing(out, trails)
    return out


def _align_trailing(out: list[str], trails: dict[int, str]) -> None:
    """Trailing comments on consecutive lines start in one column."""
    rows = sorted(trails)
    k = 0
    while k < len(rows):
        run = [rows[k]]
        while k + 1 < len(rows) and rows[k + 1] == run[-1] + 1:
            k += 1
            run.append(rows[k])
        width = max(len(out[r]) for r in run)
        for r in run:
            out[r] = f"{out[r].ljust(width)}  {trails[r]}"
        k += 1


def format_strategy(s: A.Strategy) -> str:
    """The canonical text of a strategy, with every comment kept."""
    header = "library" if s.library else "strategy"
    units = [Unit(0, f"{header} {T.quote(s.name)}", _line(s) if s.span else 0)]
    if s.course is not None:
        m = T.quote(s.course.map) if s.course.is_path else s.course.map
        units.append(Unit(0, f"course {m} {s.course.side}", _line(s.course)))
    for item in s.items:
        units += units_of(item, 0)
    _align_consts(units)
    return "\n".join(_place(units, s.comments)) + "\n"
