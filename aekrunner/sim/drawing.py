"""The map as a drawing: a list of primitive shapes in field millimetres, in drawing order.

Why: the map is drawn in three places, the run's trajectory.png (run/plots.py), the map picture
of docs/img (run/plots.map_png) and the viewer's SVG (viewer/mapsvg.py). They all draw these
shapes, each in its own style, so the field looks the same everywhere and its geometry (marker
corners, obstacle footprints, partitions, garages) is computed once (Marker.corners and
Partitions.ends in maps.py). The floor raster behind the light sensor (raster.py) is not a
drawing: it keeps its own anti-aliased rendering, on the same marker corners.

Plain Python: no numpy, no matplotlib.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .maps import CourseMap

Point = tuple[float, float]

# shape kinds: how to draw it
POLYLINE, POLYGON, CIRCLE, SEGMENT = "polyline", "polygon", "circle", "segment"


@dataclass(frozen=True, slots=True)
class Shape:
    """One primitive of the map.

    kind   POLYLINE (points, width_mm; `closed` when it returns to its start), POLYGON (points,
           filled), CIRCLE (points = (centre,), radius_mm) or SEGMENT (points = (a, b), width_mm)
    role   what it shows: "field" (`colour` the mat's, "" for a white floor), "area" (coloured
           paint, in its `colour`; `detail` its kind: circle, rect, polygon, or band, a POLYLINE
           `width_mm` wide), "garage", "obstacle" (with `detail` its kind: slope, seesaw,
           stairs), "mystery" (`detail` "ring" when painted on the floor), "line", "marker",
           "partition" (`detail` "present" or "empty" in the layout), "gate" (one post of a
           gate, a square)
    course the course it belongs to ("in", "out"), if any; `chosen` when it is the drawn course's
    colour "#rrggbb" of the paint, for "field" and "area"; `over_line` for an area painted over
           the lines
    """

    kind: str
    role: str
    points: tuple[Point, ...]
    width_mm: float = 0.0
    radius_mm: float = 0.0
    closed: bool = False
    course: str | None = None
    chosen: bool = False
    name: str = ""
    detail: str = ""
    colour: str = ""
    over_line: bool = False


def map_shapes(cmap: CourseMap, side: str | None = None, layout: int | str | None = None,
               step_mm: float = 10.0) -> list[Shape]:
    """The field's shapes, bottom first: the field (in the mat's colour), the areas painted under
    the lines, garages, obstacles, the lines (the other course first, the `side` course on top,
    sampled every `step_mm`), the areas painted over them, markers, the partition slots of
    `layout` (None: the map's default) and the gates' posts."""
    w, h = cmap.field.width_mm, cmap.field.height_mm
    out = [Shape(POLYGON, "field", ((0.0, 0.0), (w, 0.0), (w, h), (0.0, h)), colour=cmap.floor.mat or "")]
    out += [_area(cmap, a, step_mm) for a in cmap.areas if not a.over_line]
    for s, course in cmap.courses.items():
        if (g := course.garage) is not None:
            (x0, y0), (x1, y1) = g.min, g.max
            out.append(Shape(POLYGON, "garage", ((x0, y0), (x1, y0), (x1, y1), (x0, y1)), course=s,
                             chosen=s == side, name=f"{s} garage"))
    for ob in cmap.obstacles:
        if ob.kind == "gate":
            continue
        if ob.kind == "mystery_circle":
            out.append(Shape(CIRCLE, "mystery", (ob.center,), radius_mm=ob.radius_mm,
                             width_mm=cmap.line.width_mm, course=ob.course, name=ob.name,
                             detail="ring" if ob.ring else ""))
        else:
            out.append(Shape(POLYGON, "obstacle", tuple(ob.footprint()), course=ob.course,
                             name=ob.name, detail=ob.kind))
    order = [s for s in cmap.courses if s != side] + [s for s in cmap.courses if s == side]
    for s in order:
        course = cmap.line_of(s)
        out.append(Shape(POLYLINE, "line", tuple((x, y) for _, x, y, _ in course.samples(step_mm)),
                         width_mm=cmap.line.width_mm, closed=course.closed, course=s,
                         chosen=s == side))
    out += [_area(cmap, a, step_mm) for a in cmap.areas if a.over_line]
    for mk in cmap.markers:
        out.append(Shape(POLYGON, "marker", tuple(mk.corners()), course=mk.course, name=mk.name))
    if (p := cmap.partitions) is not None:
        present = set(p.layout(layout).present)
        for slot in p.positions:
            a, b = p.ends(slot)
            out.append(Shape(SEGMENT, "partition", (a, b), width_mm=p.thickness_mm, course=p.course,
                             name=slot.name, detail="present" if slot.name in present else "empty"))
    for ob in cmap.obstacles:
        if ob.kind == "gate":
            for which, corners in zip(("left", "right"), ob.posts()):
                out.append(Shape(POLYGON, "gate", tuple(corners), course=ob.course,
                                 name=f"{ob.name} {which} post", detail=ob.name))
    return out


def _area(cmap: CourseMap, area, step_mm: float) -> Shape:
    """An area of paint as a shape: a circle, a polygon, or a band along its course's line."""
    name, detail, colour, over = area.name, area.kind, area.colour, area.over_line
    if area.kind == "circle":
        return Shape(CIRCLE, "area", (area.center,), radius_mm=area.radius_mm, name=name, detail=detail,
                     colour=colour, over_line=over)
    if area.kind == "rect":
        (x0, y0), (x1, y1) = area.min, area.max
        return Shape(POLYGON, "area", ((x0, y0), (x1, y0), (x1, y1), (x0, y1)), name=name, detail=detail,
                     colour=colour, over_line=over)
    if area.kind == "polygon":
        return Shape(POLYGON, "area", tuple(area.points), name=name, detail=detail, colour=colour,
                     over_line=over)
    course = cmap.line_of(area.course)
    return Shape(POLYLINE, "area", tuple((x, y) for _, x, y, _ in course.samples(step_mm)),
                 width_mm=area.width_mm, closed=course.closed, course=area.course, name=name,
                 detail=detail, colour=colour, over_line=over)

