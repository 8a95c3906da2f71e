"""Name tables of a strategy and the resolution of values to canonical numbers.

The validator fills these tables and reports through ``Reporter``; the
compiler reuses them, so names and units are resolved in exactly one place.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

from ..field import CircleArea, PolygonArea, RectArea, turned_rect
from . import ast as A
from .diagnostics import Reporter
from .places import Places
from .suggest import did_you_mean
from .units import DIMENSION_WORDS, LIMITS, UNITS_OF, dimension, to_canonical, within_limit


class Scalar(NamedTuple):
    """A resolved number in canonical units, and its dimension."""

    value: float
    dim: str


class Pt(NamedTuple):
    """A resolved point, in mm."""

    x: float
    y: float


Resolved = Scalar | Pt | RectArea | CircleArea | PolygonArea
KIND_WORDS = {Scalar: "a number", Pt: "a point", RectArea: "an area", CircleArea: "an area",
              PolygonArea: "an area"}
ALONG_WIDE_MM = 200.0  # `along` without `wide`: 100 mm either side of the line


@dataclass
class Symbols:
    """Everything a strategy declares, by name."""

    consts: dict[str, A.Const] = field(default_factory=dict)
    profiles: dict[str, A.Profile] = field(default_factory=dict)
    corrections: dict[str, A.Correction] = field(default_factory=dict)
    sections: dict[str, A.Section] = field(default_factory=dict)
    items: dict[str, dict[str, A.Block | A.Decision]] = field(default_factory=dict)
    observations: dict[str, A.DetectField] = field(default_factory=dict)
    light: A.Light | None = None
    const_values: dict[str, Resolved | None] = field(default_factory=dict)
    # the map's named places (dsl/places.py), or why there are none; None: not asked for
    places: Places | str | None = None


class Values:
    """Resolves AST values to canonical numbers, reporting each mistake once."""

    def __init__(self, syms: Symbols, rep: Reporter) -> None:
        self.syms = syms
        self.rep = rep
        self._resolving: set[str] = set()

    # ---- constants ------------------------------------------------------
    def const(self, ref: A.Ref) -> Resolved | None:
        """The value of the constant ``ref`` names, resolved once.

        A constant defined as another constant is followed along the chain in a loop, not by
        recursion, so that a long chain (even one written in reverse order) cannot exhaust
        Python's stack."""
        chain: list[str] = []
        cur = ref
        result: Resolved | None = None
        while True:
            name = cur.name
            if name not in self.syms.consts:
                self.rep.fail("E201", cur, f"unknown name `{name}`",
                              help=did_you_mean(name, self.syms.consts) or "declare it with `const`")
                break
            if name in self.syms.const_values:
                result = self.syms.const_values[name]
                break
            if name in self._resolving or name in chain:
                self.rep.fail("E212", cur, f"constant `{name}` is defined in terms of itself")
                self.syms.const_values[name] = None
                break
            value = self.syms.consts[name].value
            chain.append(name)
            if not isinstance(value, A.Ref):
                self._resolving.add(name)
                result = self.any(value)
                self._resolving.discard(name)
                break
            cur = value
        for name in chain:
            self.syms.const_values[name] = result
        return result

    def place(self, v: A.MapName) -> Resolved | None:
        """The map's place of that name: a point, or an area (the garage)."""
        places = self.syms.places
        if not isinstance(places, Places):
            why = places if isinstance(places, str) else "no map is known here"
            self.rep.fail("E215", v, f"`map.{v.name}` names a place of the map, but {why}",
                          help="name the map with a `course` line (`course etrobo2010 out`) "
                               "directly after `strategy`")
            return None
        if v.name in places.points:
            return Pt(*places.points[v.name])
        if v.name in places.areas:
            return places.areas[v.name]
        have = ", ".join(f"`{n}`" for n in places.names()[:12])
        self.rep.fail("E214", v, f"the map `{places.map}` has no place `{v.name}` on the "
                      f"{places.side.upper()} course",
                      help=did_you_mean(v.name, places.names()) or f"its places are {have}")
        return None

    def any(self, v: A.Value) -> Resolved | None:
        """A value of whatever kind it is (used for constants)."""
        if isinstance(v, A.Number):
            return self.number(v)
        if isinstance(v, A.Ref):
            return self.const(v)
        if isinstance(v, A.MapName):
            return self.place(v)
        if isinstance(v, A.Point):
            return self.point(v)
        return self.area(v)

    def number(self, num: A.Number) -> Scalar | None:
        """A written number in canonical units; None, reported, when it is not finite or beyond
        its dimension's limit (see ``units.LIMITS``)."""
        dim = dimension(num.unit)
        value = to_canonical(num.value, num.unit)
        if within_limit(value, dim):
            return Scalar(value, dim)
        shown = f"{num.text} {num.unit}" if num.unit else num.text
        kind = "a number" if dim == "none" else DIMENSION_WORDS[dim].split(" (")[0]
        beyond = " to be a number" if not math.isfinite(value) else ""
        self.rep.fail("E401", num, f"`{shown}` is too large{beyond}: {kind} must be within "
                      f"±{LIMITS[dim][1]}", help="check the exponent and the unit")
        return None

    # ---- typed resolution ----------------------------------------------
    def _kind_error(self, v: A.Node, want: str, got: Resolved, ref: A.Ref | None) -> None:
        what = KIND_WORDS[type(got)]
        detail = f"`{ref.name}` is {what}" if ref else ""
        self.rep.fail("E302", v, f"expected {want}, found {what}", detail=detail)

    def scalar(self, v: A.Value, dim: str, what: str) -> float | None:
        """A number of dimension ``dim`` ('length', 'angle', 'time', 'fraction', 'none')."""
        return self.scalar_of(v, (dim,), what)[0]

    def scalar_of(self, v: A.Value, dims: tuple[str, ...], what: str) -> tuple[float | None, str]:
        """A number of one of ``dims``; returns its canonical value and its dimension."""
        ref = v if isinstance(v, A.Ref) else None
        num = v if isinstance(v, A.Number) else None  # past the else below: num or ref is set
        got: Resolved | None
        if isinstance(v, A.MapName):
            got = self.place(v)
            if got is not None:
                self.rep.fail("E302", v, f"{what} must be {_dims_words(dims)}, not "
                              f"{KIND_WORDS[type(got)]}", detail=f"`map.{v.name}` is a place")
            return None, dims[0]
        if num is not None:
            got = self.number(num)
            if got is None:
                return None, dims[0]
        elif ref is not None:
            got = self.const(ref)
            if got is None:
                return None, dims[0]
        else:
            self.rep.fail("E302", v, f"{what} must be {_dims_words(dims)}, not "
                          f"{'a point' if isinstance(v, A.Point) else 'an area'}")
            return None, dims[0]
        if not isinstance(got, Scalar):
            self._kind_error(v, _dims_words(dims), got, ref)
            return None, dims[0]
        if got.dim in dims:
            return got.value, got.dim
        if got.dim == "none" and num is not None:
            units = UNITS_OF[dims[0]]
            unit = likely_unit(dims[0], got.value)
            self.rep.fail("E303", v, f"{what} needs a unit: {_or(units)}",
                          suggestion=f"{num.text} {unit}", help=f"write `{num.text} {unit}`")
        elif "none" in dims and num is not None:
            self.rep.fail("E304", v, f"{what} is a plain number; remove the unit `{num.unit}`",
                          suggestion=num.text)
        else:
            detail = f"`{ref.name}` is {DIMENSION_WORDS[got.dim]}" if ref else ""
            self.rep.fail("E301", v, f"{what} must be {_dims_words(dims)}, not "
                          f"{DIMENSION_WORDS[got.dim]}", detail=detail)
        return None, dims[0]

    def point(self, v: A.Value) -> Pt | None:
        if isinstance(v, A.Point):
            x = self.scalar(v.x, "length", "`x`")
            y = self.scalar(v.y, "length", "`y`")
            return None if x is None or y is None else Pt(x, y)
        if isinstance(v, A.Ref):
            got = self.const(v)
            if got is None or isinstance(got, Pt):
                return got
            self._kind_error(v, "a point `(x, y)`", got, v)
            return None
        if isinstance(v, A.MapName):
            got = self.place(v)
            if got is None or isinstance(got, Pt):
                return got
            self.rep.fail("E302", v, f"expected a point `(x, y)`, found {KIND_WORDS[type(got)]}",
                          detail=f"`map.{v.name}` is an area")
            return None
        self.rep.fail("E302", v, "expected a point `(x, y)`, found "
                      f"{'a number' if isinstance(v, A.Number) else 'an area'}")
        return None

    def area(self, v: A.Value) -> RectArea | CircleArea | PolygonArea | None:
        if isinstance(v, A.Rect):
            a, b = self.point(v.a), self.point(v.b)
            if a is None or b is None:
                return None
            if a.x == b.x or a.y == b.y:
                self.rep.fail("E401", v, "this rectangle has no area: its corners share an x or a y")
                return None
            if v.rotated is not None:
                angle = self.scalar(v.rotated, "angle", "the rectangle's rotation")
                return None if angle is None else turned_rect(RectArea(a.x, a.y, b.x, b.y), angle)
            return RectArea(a.x, a.y, b.x, b.y)
        if isinstance(v, A.Along):
            return self.along(v)
        if isinstance(v, A.Circle):
            c = self.point(v.center)
            r = self.scalar(v.radius, "length", "the radius")
            if c is None or r is None:
                return None
            if r <= 0:
                self.rep.fail("E401", v.radius, "the radius must be greater than 0")
                return None
            return CircleArea(c.x, c.y, r)
        if isinstance(v, A.Ref):
            got = self.const(v)
            if got is None or isinstance(got, (RectArea, CircleArea, PolygonArea)):
                return got
            self._kind_error(v, "an area (`rect ...` or `circle ...`)", got, v)
            return None
        if isinstance(v, A.MapName):
            got = self.place(v)
            if got is None or isinstance(got, (RectArea, CircleArea, PolygonArea)):
                return got
            self.rep.fail("E302", v, "expected an area: `rect (x, y) .. (x, y)` or `circle (x, y) "
                          "r R`, found a point", detail=f"`map.{v.name}` is a point: "
                          f"`circle map.{v.name} r 50 mm` is an area around it")
            return None
        self.rep.fail("E302", v, "expected an area: `rect (x, y) .. (x, y)` or `circle (x, y) r R`, found "
                      f"{'a number' if isinstance(v, A.Number) else 'a point'}")
        return None

    def along(self, v: A.Along) -> PolygonArea | None:
        """The band of the course's line that ``along A .. B wide W`` names."""
        places = self.syms.places
        line = places.line if isinstance(places, Places) else None
        if line is None:
            why = places if isinstance(places, str) else "no map is known here"
            self.rep.fail("E215", v, f"`along` follows the course's line, but {why}",
                          help="name the map with a `course` line (`course etrobo2010 out`) "
                               "directly after `strategy`")
            return None
        start, end = self._progress(line, v.start), self._progress(line, v.end)
        wide = self.scalar(v.wide, "length", "`wide`") if v.wide is not None else ALONG_WIDE_MM
        if start is None or end is None or wide is None:
            return None
        if wide <= 0:
            self.rep.fail("E401", v.wide or v, "`wide` must be above 0")
            return None
        first, last = line.points[0][0], line.points[-1][0]
        if not first <= start < end <= last:
            self.rep.fail("E401", v, f"`along` runs from {start:g} mm to {end:g} mm of the line, "
                          f"which has {first:g} mm to {last:g} mm",
                          help="give the start first, both on the line (the lap's length is "
                               f"{last - first:g} mm)")
            return None
        return line.band(start, end, wide)

    def _progress(self, line, v: A.Value) -> float | None:
        """A length along the line, or a point's nearest place on it, as progress."""
        if isinstance(v, A.Ref) and v.name not in self.syms.consts:
            self.const(v)  # reported once, here: unknown name
            return None
        if isinstance(v, (A.Point, A.MapName)) or (
                isinstance(v, A.Ref) and isinstance(self.const(v), Pt)):
            p = self.point(v)
            return None if p is None else line.progress_of(p.x, p.y)
        return self.scalar(v, "length", "a place along the line")

    def preset(self, v: A.Value, choices: tuple[str, ...], what: str) -> str | None:
        """A bare word chosen from ``choices`` (``drive balance``)."""
        if isinstance(v, A.Ref) and v.name in choices:
            return v.name
        shown = v.name if isinstance(v, A.Ref) else None
        self.rep.fail("E507", v, f"{what} must be one of {_or(choices)}",
                      help=did_you_mean(shown, choices) if shown else None)
        return None


def likely_unit(dim: str, value: float) -> str:
    """The unit a bare number most likely meant: seconds for small times, else the canonical unit."""
    if dim == "time" and abs(value) <= 60:
        return "s"
    return {"length": "mm", "angle": "deg", "time": "ms", "fraction": "%"}[dim]


def _or(words) -> str:
    words = [f"`{w}`" for w in words]
    return words[0] if len(words) == 1 else ", ".join(words[:-1]) + " or " + words[-1]


def _dims_words(dims: tuple[str, ...]) -> str:
    return " or ".join(DIMENSION_WORDS[d] for d in dims)
