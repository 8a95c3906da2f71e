"""The imported map as TOML text, in the layout of the hand-written maps (docs/map.md).

Why text and not a TOML library: the standard library only reads TOML, and a map written by
hand is inline tables of segments, one per line; the importer writes the same, with comments
that say where it came from.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

from .fit import Piece


@dataclass
class Area:
    """A coloured area of the drawing, written as an `[[areas]]` table of its `kind`: circle
    (`center`, `radius`), rect (`lo`, `hi` corners), polygon (`points`) or band (`course`,
    `width`). `colour` is its colour in words, `hex` the colour itself."""

    colour: str
    hex: str
    kind: str
    center: tuple[float, float] = (0.0, 0.0)
    radius: float = 0.0
    lo: tuple[float, float] = (0.0, 0.0)
    hi: tuple[float, float] = (0.0, 0.0)
    points: list[tuple[float, float]] = field(default_factory=list)
    course: str = ""
    width: float = 0.0
    line: int = 0


@dataclass
class CourseLine:
    side: str
    pieces: list[Piece]
    closed: bool
    start: tuple[float, float, float]   # x, y, heading in degrees
    max_kink_deg: float = 1.0


@dataclass
class Imported:
    name: str
    source: str
    width_mm: float
    height_mm: float
    line_width_mm: float
    courses: list[CourseLine]
    mat: str = ""
    areas: list[Area] = field(default_factory=list)
    mat_hex: str | None = None


def num(v: float, digits: int = 3) -> str:
    text = f"{v:.{digits}f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def _point(p: tuple[float, float]) -> str:
    return f"[{num(p[0])}, {num(p[1])}]"


def segment(piece: Piece) -> str:
    if piece.center is None:
        return f'{{ kind = "line", from = {_point(piece.start)}, to = {_point(piece.end)} }}'
    start = math.degrees(math.atan2(piece.start[1] - piece.center[1], piece.start[0] - piece.center[0]))
    return (f'{{ kind = "arc", center = {_point(piece.center)}, radius_mm = {num(piece.radius)}, '
            f'start_deg = {num(start, 4)}, sweep_deg = {num(math.degrees(piece.sweep), 4)} }}')


def _string(text: str) -> str:
    return json.dumps(text, ensure_ascii=False)  # a JSON string is a TOML basic string


def map_text(m: Imported) -> str:
    out = [f"# Imported from {m.source.replace(chr(10), ' ')} by `aek map import`: the line's centre "
           "fitted with lines and arcs", "# within 0.5 mm.", f"name = {_string(m.name)}",
           f"title = {_string('imported from ' + m.source)}"]
    if m.mat:
        out.append(f"description = {_string('the mat is ' + m.mat)}")
    out += ["", "[field]", f"width_mm = {num(m.width_mm)}", f"height_mm = {num(m.height_mm)}", "",
            "[line]", f"width_mm = {num(m.line_width_mm)}"]
    if m.mat_hex:
        out += ["", "[floor]", f"mat = {_string(m.mat_hex)}  # the largest filled rectangle"]
    for c in m.courses:
        x, y, h = c.start
        out += ["", f"[courses.{c.side}]", f"closed = {'true' if c.closed else 'false'}"]
        if c.max_kink_deg > 1.0:
            out.append(f"max_kink_deg = {num(min(c.max_kink_deg, 180.0), 1)}  # corners of the drawing")
        out.append(f"start = {{ x_mm = {num(x)}, y_mm = {num(y)}, heading_deg = {num(h, 2)} }}")
        out.append("segments = [")
        out += [f"  {segment(p)}," for p in c.pieces]
        out.append("]")
    k = 0
    for a in m.areas:
        if a.kind == "band":
            name = f"{a.course} band"
        else:
            k += 1
            name = f"{a.colour} {k}"
        note = f"{a.colour}" + (f", SVG line {a.line}" if a.line else "")
        out += ["", "[[areas]]", f"name = {_string(name)}", f"kind = {_string(a.kind)}",
                f"colour = {_string(a.hex)}"]
        if a.kind == "circle":
            out += [f"center = {_point(a.center)}", f"radius_mm = {num(a.radius)}"]
        elif a.kind == "rect":
            out += [f"min = {_point(a.lo)}", f"max = {_point(a.hi)}"]
        elif a.kind == "polygon":
            out.append("points = [")
            out += ["  " + ", ".join(_point(p) for p in a.points[i:i + 6]) + ","
                    for i in range(0, len(a.points), 6)]
            out.append("]")
        else:
            out += [f"course = {_string(a.course)}", f"width_mm = {num(a.width)}"]
        out.append(f"note = {_string(note)}")
    return "\n".join(out) + "\n"
