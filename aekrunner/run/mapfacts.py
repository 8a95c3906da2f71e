"""Turns the simulator's course map into the few facts `aek lint` needs (cli.py wires the two).

It lives with the run stage because, like a run, it reads the strategy's map through the one map
resolver (common.MapRef); the language package knows only the MapFacts it is handed.
"""

from __future__ import annotations

from ..common import MapLoadError, map_ref
from ..dsl import ast as A
from ..dsl.courseline import CourseLine
from ..dsl.places import Places, TableEntry
from ..dsl.rules import MapFacts
from ..field import CircleArea, RectArea

LINE_STEP_MM = 20.0  # a chord of 20 mm strays under 0.5 mm from an arc of the smallest radius, 100 mm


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
    from ..sim import maps

    lines, garages = {}, {}
    courses = {}
    for side in ("in", "out"):
        try:
            lines[side] = [(x, y, h) for x, y, h in maps.line_samples(cmap, side, step_mm=LINE_STEP_MM)]
        except KeyError:
            continue
        garage = cmap.line_of(side).garage
        if garage is not None:
            (x1, y1), (x2, y2) = garage.min, garage.max
            garages[side] = RectArea(x1, y1, x2, y2)
        courses[side] = course_line(cmap.line_of(side))
    return MapFacts(name=cmap.name, width_mm=cmap.field.width_mm, height_mm=cmap.field.height_mm,
                    lines=lines, garages=garages, courses=courses)


def course_line(course) -> CourseLine:
    """A course's line with each point's progress from the robot's start: a lap is cut open at
    the start (where the map's chain of segments may not begin), an open line keeps the part
    behind the start at negative progress."""
    s0, _ = course.nearest(course.start.x_mm, course.start.y_mm)
    samples = [(s, x, y) for s, x, y, _ in course.samples(LINE_STEP_MM)]
    if not course.closed:
        return CourseLine(tuple((s - s0, x, y) for s, x, y in samples), closed=False)
    lap = course.length_mm
    x0, y0, _ = course.at(s0)
    moved = sorted(((s - s0) % lap, x, y) for s, x, y in samples[:-1])
    inner = [p for p in moved if 0.0 < p[0] < lap]
    return CourseLine(((0.0, x0, y0), *inner, (lap, x0, y0)), closed=True)


def places_of(strategy: A.Strategy, strategy_path: str) -> Places | str:
    """The named places of the course the strategy runs, for `map.NAME` and `correction NAME
    from map` (dsl/places.py), or why there are none. A map that cannot be loaded is reported
    by check itself (E601..E609); here it only says that the names cannot be looked up."""
    if strategy.course is None:
        return "the strategy names no map: no `course` line"
    ref = map_ref(strategy, strategy_path)
    if ref is None:
        return "the strategy names no map: no `course` line"
    try:
        cmap = ref.load()
    except MapLoadError:
        return f"the map `{strategy.course.map}` cannot be loaded (see its errors)"
    return places_in(cmap, strategy.course.side)


def places_in(cmap, side: str) -> Places:
    """One course's places of a loaded map: the garage (an area), the start and the goal, the
    markers, the landmarks, the partitions' slots and the correction table's points (each its
    `at`), and the correction table."""
    from ..sim.maps import MapCircle

    points: dict[str, tuple[float, float]] = {}
    areas: dict = {}
    what: dict[str, str] = {}

    def add(name: str, at, kind: str) -> None:
        if name and name not in points and name not in areas:
            points[name] = (float(at[0]), float(at[1]))
            what[name] = kind

    course = cmap.courses.get(side)
    if course is not None:
        if course.garage is not None:
            (x1, y1), (x2, y2) = course.garage.min, course.garage.max
            areas["garage"], what["garage"] = RectArea(x1, y1, x2, y2), "the garage's clear inside"
        add("start", (course.start.x_mm, course.start.y_mm), "the robot's start")
        if course.goal is not None:
            add("goal", course.goal, "the goal line's middle")
    for m in cmap.markers:
        if m.course == side:
            add(m.name, m.center, "a gray marker's centre")
    for lm in cmap.landmarks:
        if lm.course in (None, side):
            add(lm.name, lm.at, "a landmark")
    if cmap.partitions is not None and cmap.partitions.course == side:
        for slot in cmap.partitions.positions:
            add(slot.name, slot.center, "a partition's slot")
    table = {}
    for c in cmap.corrections:
        if c.course != side:
            continue
        add(c.name, c.at, "a correction point of the seed's table")
        w = c.within
        within = (CircleArea(w.center[0], w.center[1], w.radius_mm) if isinstance(w, MapCircle)
                  else RectArea(w.min[0], w.min[1], w.max[0], w.max[1]))
        table[c.name] = TableEntry(within=within, heading=c.heading_deg, x=c.x_mm, y=c.y_mm,
                                   dheading=c.dheading_deg, dx=c.dx_mm, dy=c.dy_mm)
    line = course_line(course) if course is not None else None
    return Places(map=cmap.name, side=side, line=line, points=points, areas=areas, what=what,
                  table=table)
