"""Turns the simulator's course map into the few facts `aek lint` needs (cli.py wires the two).

It lives with the run stage because, like a run, it reads the strategy's map through the one map
resolver (common.MapRef); the language package knows only the MapFacts it is handed.
"""

from __future__ import annotations

from ..common import MapLoadError, map_ref
from ..dsl import ast as A
from ..dsl.ideal import Colour, Patch
from ..dsl.rules import MapFacts
from ..field import RectArea
from .places import LINE_STEP_MM, course_line


def map_facts(strategy: A.Strategy, strategy_path: str) -> tuple[MapFacts | None, str | None]:
    """The facts of the strategy's map, or (None, why not)."""
    ref = map_ref(strategy, strategy_path)
    if ref is None:
        return None, "no `course` line names a map"
    try:
        cmap = ref.load()
    except MapLoadError as exc:  # a missing or invalid map is reported, not raised
        return None, str(exc)
    return facts_of(cmap), None


def facts_of(cmap) -> MapFacts:
    """What the lint rules know of a loaded map: its name, the field, the lines' samples and the
    garages."""
    from ..dsl.ideal import Paint
    from ..field import PolygonArea
    from ..sim import maps
    from ..sim.maps import MysteryCircle

    lines, garages = {}, {}
    courses, starts, doors = {}, {}, {}
    for side in cmap.courses:
        try:
            lines[side] = [(x, y, h) for x, y, h in maps.line_samples(cmap, side, step_mm=LINE_STEP_MM)]
        except KeyError:
            continue
        garage = cmap.line_of(side).garage
        if garage is not None:
            (x1, y1), (x2, y2) = garage.min, garage.max
            garages[side] = RectArea(x1, y1, x2, y2)
            doors[side] = garage.open
        course = cmap.line_of(side)
        courses[side] = course_line(course)
        starts[side] = (course.start.x_mm, course.start.y_mm, course.start.heading_deg)
    rings = tuple((o.center[0], o.center[1], o.radius_mm) for o in cmap.obstacles
                  if isinstance(o, MysteryCircle) and o.ring)
    markers = tuple((m.name, PolygonArea(tuple(m.corners()))) for m in cmap.markers)
    if cmap.coloured:
        mat, patches = _colours(cmap, courses)
        paint = Paint(tuple(courses.values()), rings, markers, cmap.line.width_mm, mat, patches)
    else:  # a white floor: black lines, gray markers, white elsewhere
        paint = Paint(tuple(courses.values()), rings, markers, cmap.line.width_mm)
    return MapFacts(name=cmap.name, width_mm=cmap.field.width_mm, height_mm=cmap.field.height_mm,
                    lines=lines, garages=garages, courses=courses, starts=starts,
                    garage_doors=doors, paint=paint)


def colour_of(colour: str, white: float, black: float, gray: float | None = None) -> Colour:
    """What a `color` end reads over paint of ``colour`` ("#rrggbb"), for the ideal run: its hue,
    by the colour sensor's RGB (each channel's reflectance as 0..1024 counts) and the `light`
    block's default hue ranges, saturation and brightness; and its reflection's class, the mean
    of the channels as the reflectance a light sensor reads, against the floor's ``white`` and
    ``black`` (the thresholds halfway between them, or halfway to ``gray`` when there is one),
    as the runtime classifies a calibrated reading."""
    from ..plan import Light
    from ..runtime.light import COLOR_CODES, RGB_FULL, HueClasses, LightCalibration, hsv
    from ..sim.maps import colour_rgb

    r, g, b = colour_rgb(colour)
    default = Light()
    hues = HueClasses([(h.name, h.lo_deg, h.hi_deg) for h in default.hues], default.saturation_pct,
                      default.brightness_pct)
    code = hues.classify(*hsv(r * RGB_FULL, g * RGB_FULL, b * RGB_FULL))
    try:
        cal = LightCalibration(white, black, gray)
    except ValueError:  # a gray that does not lie between white and black: no gray class
        cal = LightCalibration(white, black)
    names = {c: name for name, c in COLOR_CODES.items()}
    reflection = names[cal.classify((r + g + b) / 3.0)]
    return Colour(reflection, names[code] if code >= 0 else None)


def _colours(cmap, courses: dict) -> tuple[Colour, tuple[Patch, ...]]:
    """The mat's colour and each area of paint, in paint order, of a colour map. The gray class
    exists when the map has gray markers (a strategy for it calibrates gray)."""
    from ..field import Area, CircleArea, PolygonArea
    from ..field import RectArea as Rect
    from ..sim.maps import BandArea
    from ..sim.maps import CircleArea as MapCircle
    from ..sim.maps import RectArea as MapRect

    f = cmap.floor
    gray = f.gray if cmap.markers else None
    mat = colour_of(f.mat, f.white, f.black, gray) if f.mat is not None else Colour()
    patches = []
    for a in cmap.areas:
        seen = colour_of(a.colour, f.white, f.black, gray)
        if isinstance(a, BandArea):
            if a.course not in courses:
                continue
            patches.append(Patch(a.name, seen, band=courses[a.course], half_mm=a.width_mm / 2,
                                 over_line=a.over_line))
            continue
        area: Area
        if isinstance(a, MapCircle):
            area = CircleArea(a.center[0], a.center[1], a.radius_mm)
        elif isinstance(a, MapRect):
            area = Rect(a.min[0], a.min[1], a.max[0], a.max[1])
        else:
            area = PolygonArea(tuple((x, y) for x, y in a.points))
        patches.append(Patch(a.name, seen, area=area, over_line=a.over_line))
    return mat, tuple(patches)
