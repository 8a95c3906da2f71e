"""A plan's C tables (tables.Tables) written out as C source: one header and one source file.

Why from the ctypes tables and not from the plan: `Tables` is the one translation of a plan into
the C runtime's format, and the unit tests run the C runtime on it. Writing the same memory out
as initialisers means the exported source cannot mean anything else: tests/export compiles the
source, loads it and compares it with `Tables` byte for byte, pointers followed.

The output is meant to be read: designated initialisers with the C members' names, one array per
pointer named after where it hangs (`items_12_ends`), a comment with the block's name and section
above each item, zero members left out. A double is written as the shortest decimal that reads
back as the same double (Python's repr; C compilers round decimal constants correctly), so the
host build, where `real` is double, gets the tables bit for bit. Strings are UTF-8, written as
octal escapes so the source is plain ASCII; the comments show them as text.
"""

from __future__ import annotations

import ctypes
import math
import struct
from collections.abc import Callable
from typing import Any

from .. import plan as P
from ..runtime.light import COLOR_CODES
from . import cstructs as S
from .tables import (
    ABORT,
    END_KINDS,
    EXPR_AND,
    EXPR_NOT,
    EXPR_OBS,
    EXPR_OR,
    FINISH,
    HEADINGS,
    METHOD_KINDS,
    NEXT,
    SIDES,
    Tables,
)

PLAN_SYMBOL = "aek_strategy_plan"
HEADER = "aek_strategy.h"
SOURCE = "aek_strategy.c"

# the C type of each mirror (the layout probe checks that the names match the headers)
C_TYPES: dict[type, str] = {mirror: name for name, mirror in S.MIRRORS.items()}

_METHOD_MEMBER = {code: kind for kind, code in METHOD_KINDS.items()}


def _named(prefix: str, codes: dict[str, int]) -> dict[int, str]:
    return {code: f"{prefix}{name.upper()}" for name, code in codes.items()}


_BRANCHES = {FINISH: "AEK_BRANCH_FINISH", ABORT: "AEK_BRANCH_ABORT", NEXT: "AEK_BRANCH_NEXT"}
SYMBOLS: dict[tuple[type, str], dict[int, str]] = {
    (S.CItem, "kind"): {0: "AEK_ITEM_BLOCK", 1: "AEK_ITEM_DECISION", 2: "AEK_ITEM_EXIT"},
    (S.CMethod, "kind"): _named("AEK_METHOD_", METHOD_KINDS),
    (S.CEnd, "kind"): _named("AEK_END_", END_KINDS),
    (S.CEnd, "branch"): _BRANCHES,
    (S.CEnd, "color"): _named("AEK_LIGHT_", COLOR_CODES),
    (S.CBranch, "index"): _BRANCHES,
    (S.CBranch, "reason"): {-1: "AEK_NO_REASON"},
    (S.CArea, "shape"): {0: "AEK_AREA_RECT", 1: "AEK_AREA_CIRCLE", 2: "AEK_AREA_POLYGON"},
    (S.CPlan, "drive"): {0: "AEK_DRIVE_BALANCE", 1: "AEK_DRIVE_DIRECT"},
    (S.CPlan, "heading"): _named("AEK_HEADING_", HEADINGS),
    (S.CHue, "color"): _named("AEK_LIGHT_", COLOR_CODES),
    (S.CTraceMethod, "edge"): _named("AEK_EDGE_", SIDES),
    (S.CScanMethod, "direction"): _named("AEK_DIRECTION_", SIDES),
    (S.CRamp, "by"): {0: "AEK_RAMP_BY_DISTANCE", 1: "AEK_RAMP_BY_TIME"},
    (S.CExprNode, "op"): {EXPR_OBS: "AEK_EXPR_OBS", EXPR_NOT: "AEK_EXPR_NOT", EXPR_AND: "AEK_EXPR_AND",
                          EXPR_OR: "AEK_EXPR_OR"},
}
"""Integer members written as the headers' names: the kinds (always written) and branches."""
DISCRIMINATORS = {(S.CItem, "kind"), (S.CMethod, "kind"), (S.CEnd, "kind"), (S.CArea, "shape"),
                  (S.CPlan, "drive"), (S.CExprNode, "op")}


def _counts() -> dict[tuple[type, str], Callable[[Any], int]]:
    """How many elements each pointer member points to, read from the struct that holds it."""
    return {
        (S.CPlan, "items"): lambda s: s.n_items,
        (S.CPlan, "hues"): lambda s: s.n_hues,
        (S.CPlan, "corrections"): lambda s: s.n_corrections,
        (S.CPlan, "section_names"): lambda s: s.n_sections,
        (S.CPlan, "item_names"): lambda s: s.n_item_names,
        (S.CPlan, "reasons"): lambda s: s.n_reasons,
        (S.CPlan, "obs_names"): lambda s: s.n_obs,
        (S.CPlan, "correction_names"): lambda s: s.n_corrections,
        (S.CBlock, "ramp"): lambda s: 1 if s.ramp else 0,
        (S.CBlock, "ends"): lambda s: s.n_ends,
        (S.CBlock, "end_branches"): lambda s: s.n_ends,
        (S.CBlock, "corrections"): lambda s: s.n_corrections,
        (S.CBlock, "detect_obs"): lambda s: getattr(s.method, "as").scan.n_detect
        if s.method.kind == METHOD_KINDS["scan"] else 0,
        (S.CScanMethod, "detect"): lambda s: s.n_detect,
        (S.CCase, "nodes"): lambda s: s.n_nodes,
        (S.CDecision, "cases"): lambda s: s.n_cases,
        (S.CArea, "xs"): lambda s: s.n,
        (S.CArea, "ys"): lambda s: s.n,
    }


COUNTS = _counts()


def _union_member(owner: Any, field: str) -> str | None:
    """The member of a union that is in use, from its struct's kind (None: nothing to write)."""
    if isinstance(owner, S.CItem):
        return ("block", "decision", "exit")[owner.kind]
    if isinstance(owner, S.CMethod):
        kind = _METHOD_MEMBER[owner.kind]
        return None if kind == "stop" else kind
    raise TypeError(f"no rule for the union {field} of {type(owner).__name__}")


def c_real(x: float) -> str:
    if math.isnan(x):
        raise ValueError("a NaN cannot be a table constant")
    if math.isinf(x):
        return "HUGE_VAL" if x > 0 else "-HUGE_VAL"
    text = repr(x)
    return text if any(c in text for c in ".en") else text + ".0"


def c_string(raw: bytes) -> str:
    """A C string literal of UTF-8 bytes, in ASCII: octal escapes for everything but printable
    ASCII, and for `?` too (no trigraphs). Python's bytes literals read it back the same."""
    out = []
    for b in raw:
        ch = chr(b)
        if ch in '"\\':
            out.append("\\" + ch)
        elif 0x20 <= b < 0x7F and ch != "?":
            out.append(ch)
        else:
            out.append(f"\\{b:03o}")
    return '"' + "".join(out) + '"'


def comment_text(text: str) -> str:
    """Text safe inside a C comment: no `*/`, and no line breaks."""
    return " ".join(text.replace("*/", "* /").split())


def _is_zero(value: Any, ctype: Any) -> bool:
    if isinstance(value, float):
        return struct.pack("<d", value) == b"\0" * 8  # -0.0 is not zero here
    if isinstance(value, int):
        return value == 0
    if value is None:
        return True
    if isinstance(value, ctypes.Array):
        return all(_is_zero(v, ctype._type_) for v in value)
    if isinstance(value, ctypes.Structure):
        return all(_is_zero(getattr(value, f), t) for f, t, *_ in type(value)._fields_)
    if isinstance(value, ctypes._Pointer):
        return not value
    return False


class _Writer:
    def __init__(self, tables: Tables, plan: P.Plan) -> None:
        self.tables = tables
        self.plan = plan
        self.arrays: list[str] = []  # definitions, in the order they must come (before use)

    # ---- values --------------------------------------------------------------------------------
    def value(self, value: Any, ctype: Any, path: str, indent: int) -> str:
        if ctype in (S.real,):
            return c_real(float(value))
        if ctype is ctypes.c_char_p:
            return "0" if value is None else c_string(value)
        if isinstance(ctype, type) and issubclass(ctype, ctypes.Array):
            return "{" + ", ".join(self.value(v, ctype._type_, path, indent) for v in value) + "}"
        if isinstance(ctype, type) and issubclass(ctype, ctypes.Structure):
            return self.struct(value, path, indent)
        if isinstance(ctype, type) and issubclass(ctype, ctypes._Pointer):
            raise TypeError(f"{path}: a pointer without its count")  # struct() handles them
        return str(int(value))

    def struct(self, s: Any, path: str, indent: int) -> str:
        pad = " " * (indent + 4)
        parts = []
        for field, ctype, *_ in type(s)._fields_:
            value = getattr(s, field)
            here = f"{path}_{field}" if path else field
            if isinstance(ctype, type) and issubclass(ctype, ctypes.Union):
                member = _union_member(s, field)
                if member is None:
                    continue
                inner = getattr(value, member)
                mtype = dict((f, t) for f, t, *_ in ctype._fields_)[member]
                if _is_zero(inner, mtype):
                    continue
                parts.append(f".{field} = {{ .{member} = "
                             f"{self.value(inner, mtype, path, indent + 4)} }}")
                continue
            if isinstance(ctype, type) and issubclass(ctype, ctypes._Pointer):
                count_of = COUNTS.get((type(s), field))
                if count_of is None:
                    raise TypeError(f"no element count for {type(s).__name__}.{field}")
                if value and count_of(s) > 0:  # an empty table is a NULL pointer
                    parts.append(f".{field} = {self.pointer(s, field, value, ctype, here)}")
                continue
            symbols = SYMBOLS.get((type(s), field))
            if (type(s), field) in DISCRIMINATORS or (symbols and value in symbols and value):
                parts.append(f".{field} = {symbols[value] if symbols else value}")
                continue
            if _is_zero(value, ctype):
                continue
            parts.append(f".{field} = {self.value(value, ctype, here, indent + 4)}")
        if not parts:
            return "{0}"
        one_line = "{ " + ", ".join(parts) + " }"
        if len(one_line) + indent <= 96 and "\n" not in one_line:
            return one_line
        return "{\n" + "".join(f"{pad}{p},\n" for p in parts) + " " * indent + "}"

    def pointer(self, owner: Any, field: str, value: Any, ctype: Any, name: str) -> str:
        n = COUNTS[(type(owner), field)](owner)
        target = ctype._type_
        if target is ctypes.c_char_p:
            rows = [f"    {c_string(value[k])}, /* {comment_text(value[k].decode())} */"
                    for k in range(n)]
            self.arrays.append(f"static const char *const {name}[] = {{\n" + "\n".join(rows) + "\n};\n")
            return name
        ctype_name = C_TYPES.get(target, "real" if target is S.real else "int")
        if field == "ramp":  # one struct, not an array
            self.arrays.append(f"static const {ctype_name} {name} = "
                               f"{self.value(value[0], target, name, 0)};\n")
            return "&" + name
        rows = []
        for k in range(n):
            note = self.note(target, k)
            if note:
                rows.append(f"    /* {note} */")
            rows.append(f"    {self.value(value[k], target, f'{name}_{k}', 4)},")
        body = "\n".join(rows)
        self.arrays.append(f"static const {ctype_name} {name}[] = {{\n{body}\n}};\n")
        return name

    def note(self, target: Any, k: int) -> str:
        """The comment above element k of an array: an item's kind, name and section."""
        if target is S.CItem:
            it = self.plan.items[k]
            kind = type(it).__name__.lower()
            name = getattr(it, "name", None)
            label = f' "{comment_text(name)}"' if name else ""
            return f"{k}: {kind}{label} in section {comment_text(it.section)}"
        if target is S.CCorrection:
            return f"{k}: correction {comment_text(self.tables.correction_names[k])}"
        return ""


def plan_source(plan: P.Plan, profile: str | None = None, *, origin: str = "") -> tuple[str, str]:
    """The header and the source of the plan's tables for `profile` (the plan's default if None).
    `origin` (the strategy file, say) goes into their first comment."""
    tables = Tables(plan, profile)
    w = _Writer(tables, plan)
    body = w.struct(tables.c, "", 0)
    prof = profile or plan.default_profile
    title = comment_text(f"strategy {plan.name}, profile {prof}" + (f", from {origin}" if origin else ""))
    guard = "AEK_STRATEGY_H"
    header = (f"/* The plan of {title}: tables for the aekrunner C runtime (aek_plan.h).\n"
              f" * Written by `aek export`; edit the strategy, not this file. */\n"
              f"#ifndef {guard}\n#define {guard}\n\n#include \"aek_plan.h\"\n\n"
              f"extern const aek_plan {PLAN_SYMBOL};\n\n#endif\n")
    source = (f"/* The plan of {title}, as constant tables (see {HEADER}).\n"
              f" * Written by `aek export`; edit the strategy, not this file. */\n"
              f"#include <math.h>\n\n#include \"aek_light.h\"\n#include \"{HEADER}\"\n\n"
              + "\n".join(w.arrays) + f"\nconst aek_plan {PLAN_SYMBOL} = {body};\n")
    return header, source
