"""A course map's line and named places as the language package takes them (dsl/courseline.py,
dsl/places.py): plain data built from the simulator's map, for lint's map rules and for the
strategies that name the map's places.

It lives with the run stage because it joins the simulator's map to the language's plain data;
it imports nothing of the commands' layer (aekrunner.common), which calls it.
"""

from __future__ import annotations

from ..dsl.courseline import CourseLine
from ..dsl.places import Places, TableEntry
from ..field import CircleArea, RectArea

LINE_STEP_MM = 20.0  # a chord of 20 mm strays under 0.5 mm from an arc of the smallest radius, 100 mm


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


def places_in(cmap, side: str) -> Places:
    """One course's places of a loaded map: the garage (an area), the start and the goal, the
    markers, the landmarks, the partitions' slots and the correction table's points (each its
    `at`), and the correction table."""
    from ..sim.maps import MapCircle

    points: dict[str, tuple[float, float]] = {}
    areas: dict = {}

    def add(name: str, at) -> None:  # the first of two places with one name is the one named
        if name and name not in points and name not in areas:
            points[name] = (float(at[0]), float(at[1]))

    course = cmap.courses.get(side)
    if course is not None:
        if course.garage is not None:
            (x1, y1), (x2, y2) = course.garage.min, course.garage.max
            areas["garage"] = RectArea(x1, y1, x2, y2)  # its clear inside
        add("start", (course.start.x_mm, course.start.y_mm))
        if course.goal is not None:
            add("goal", course.goal)  # the goal line's middle
    for m in cmap.markers:
        if m.course == side:
            add(m.name, m.center)
    for lm in cmap.landmarks:
        if lm.course in (None, side):
            add(lm.name, lm.at)
    if cmap.partitions is not None and cmap.partitions.course == side:
        for slot in cmap.partitions.positions:
            add(slot.name, slot.center)
    table = {}
    for c in cmap.corrections:
        if c.course != side:
            continue
        add(c.name, c.at)
        w = c.within
        within = (CircleArea(w.center[0], w.center[1], w.radius_mm) if isinstance(w, MapCircle)
                  else RectArea(w.min[0], w.min[1], w.max[0], w.max[1]))
        table[c.name] = TableEntry(within=within, heading=c.heading_deg, x=c.x_mm, y=c.y_mm,
                                   dheading=c.dheading_deg, dx=c.dx_mm, dy=c.dy_mm)
    line = course_line(course) if course is not None else None
    return Places(map=cmap.name, side=side, line=line, points=points, areas=areas, table=table)
