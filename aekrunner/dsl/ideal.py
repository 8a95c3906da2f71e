"""The plan's ideal run: where a robot that does exactly what its blocks say would go, and which
end of each block it would meet first.

Why: a strategy can be free of every local mistake and still fail as a whole. Two blocks swapped,
a block deleted, an area copied from the block before: each block reads well, but the robot
meets the blocks in places where their ends cannot hold, and the run ends on a guard. The ideal
run finds these by walking the plan over the map with a robot that traces the line's centre,
drives straight at its aim, turns on the spot and sees the paint under its light sensor exactly
(on a colour map, the mat and the areas of paint too, by the names a `color` end gives them: a
hue only for a strategy that reads the colour sensor, else the reflection's white, gray or black).
A real run can only do worse, so a block whose ideal run already ends on its guard, runs off
the field or into a wall is a finding (rules L041..L047 read the walk).

The walk claims nothing it cannot place: an end it cannot evaluate ideally (white, gray or black
under a line trace, which rides the edge between them; a sonar reading that goes on to the next
block) stops the walk there. A hue under a trace is paint over the line, met where the line runs
into it. A guard that
branches away (a sonar, pitch or gyro alarm) is taken never to fire: in the ideal run nothing
is in the way. A `time` end is placed only by the speed the block commands, within generous
bounds, and fires first only when it must.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, field, replace
from itertools import product

from .. import plan as P
from ..field import Area, PolygonArea
from .courseline import CourseLine, distance_to_area, segment_inside, stretches

HUES = ("red", "yellow", "green", "blue")  # the colours told by hue (plan.COLOR_NAMES[3:])
REACH_MM = 50.0  # a trace reaches an area when the line comes this near it (rules' LINE_NEAR_MM)
SNAP_MM = 60.0  # a trace starting with its sensor this near the line takes the line up there
BACKWARDS_DEG = 100.0  # a trace facing further than this from the line's direction goes back
SLOW, FAST = 0.5, 1.25  # a run's speed lies between these times what its command gives
SAMPLE_MM = 4.0  # the light sensor's path is looked at every 4 mm, well under the line's width
SAMPLE_DEG = 2.0  # ... and every 2 degrees of a turn (2.4 mm at 70 mm from the axle)
RAY_MM = 8000.0  # a straight drive is followed this far at the most: across the field
MAX_STEPS = 400
MAX_RUNS = 64
CELL_MM = 100.0  # the paint's index: the line's pieces by 100 mm square cells
MAX_CELLS = 10_000  # a piece of line covering more cells than this is left out of the index


@dataclass(frozen=True)
class Colour:
    """What the light sensor reads over one paint of a colour map: ``reflection`` ("white",
    "gray" or "black": the class of the light it reflects) and ``hue`` ("red", "yellow",
    "green", "blue", or None when the paint is too grey or too dark for one), which only a
    strategy that reads the colour sensor sees."""

    reflection: str = "white"
    hue: str | None = None

    def name(self, rgb: bool) -> str:
        return self.hue if rgb and self.hue is not None else self.reflection


@dataclass(frozen=True)
class Patch:
    """An area of coloured paint (a map's `[[areas]]`) and what the sensor reads over it. Its
    shape is ``area`` (a circle, rectangle or polygon of the field) or, for a band along a
    course, the points within ``half_mm`` of ``band``, that course's line. ``over_line``:
    painted over the lines (hiding them) rather than under them."""

    name: str
    colour: Colour
    area: Area | None = None
    band: CourseLine | None = None
    half_mm: float = 0.0
    over_line: bool = True
    _cells: dict[tuple[int, int], list[tuple[float, float, float, float]]] = field(
        default_factory=dict, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.band is not None:
            _index(self._cells, (self.band,), self.half_mm)

    def contains(self, x: float, y: float) -> bool:
        if self.band is not None:
            return _near(self._cells, x, y, self.half_mm)
        return self.area is not None and self.area.contains(x, y)


@dataclass(frozen=True)
class Paint:
    """What the light sensor can see on the field: the lines (black), the rings of the mystery
    circles (black), and the gray markers painted over the lines. On a colour map, also the
    mat's colour (the bare floor; white on a map without one) and the areas of coloured paint,
    in their paint order."""

    lines: tuple[CourseLine, ...] = ()
    rings: tuple[tuple[float, float, float], ...] = ()  # (centre x, centre y, radius) mm
    markers: tuple[tuple[str, PolygonArea], ...] = ()
    width_mm: float = 20.0
    mat: Colour = Colour()
    areas: tuple[Patch, ...] = ()
    _cells: dict[tuple[int, int], list[tuple[float, float, float, float]]] = field(
        default_factory=dict, repr=False, compare=False)

    def __post_init__(self) -> None:
        _index(self._cells, self.lines, self.width_mm / 2)

    def gray(self, x: float, y: float) -> str | None:
        """The name of the gray marker under (x, y), or None."""
        return next((name for name, poly in self.markers if poly.contains(x, y)), None)

    def color(self, x: float, y: float, rgb: bool = False) -> str:
        """What the sensor reads over (x, y) of the field: the top paint there, of the gray
        markers, the areas over the lines, the lines and rings ("black"), the areas under the
        lines and the mat. "black", "gray" or "white"; a paint's hue ("red", "yellow", "green",
        "blue") only with ``rgb``, for a strategy that reads the colour sensor."""
        if self.gray(x, y) is not None:
            return "gray"
        for patch in reversed(self.areas):
            if patch.over_line and patch.contains(x, y):
                return patch.colour.name(rgb)
        half = self.width_mm / 2
        if _near(self._cells, x, y, half):
            return "black"
        for cx, cy, r in self.rings:
            if abs(math.hypot(x - cx, y - cy) - r) <= half:
                return "black"
        for patch in reversed(self.areas):
            if not patch.over_line and patch.contains(x, y):
                return patch.colour.name(rgb)
        return self.mat.name(rgb)


def _index(cells: dict[tuple[int, int], list[tuple[float, float, float, float]]],
           lines: tuple[CourseLine, ...], grow: float) -> None:
    """Files each piece of ``lines`` under the CELL_MM cells its box, grown by ``grow``, covers."""
    for line in lines:
        for _, x0, y0, _, x1, y1 in line.segments():
            box = (min(x0, x1) - grow, min(y0, y1) - grow, max(x0, x1) + grow, max(y0, y1) + grow)
            n = (box[2] - box[0]) * (box[3] - box[1]) / CELL_MM ** 2
            if not all(map(math.isfinite, box)) or n > MAX_CELLS:
                continue  # a piece no field holds (a map's hostile numbers): nothing to see
            for key in _cells_of(*box):
                cells.setdefault(key, []).append((x0, y0, x1, y1))


def _near(cells: dict[tuple[int, int], list[tuple[float, float, float, float]]], x: float, y: float,
          half: float) -> bool:
    """Whether (x, y) lies within ``half`` of one of the pieces filed under its cell."""
    for x0, y0, x1, y1 in cells.get((int(x // CELL_MM), int(y // CELL_MM)), ()):
        dx, dy = x1 - x0, y1 - y0
        t = min(max(((x - x0) * dx + (y - y0) * dy) / ((dx * dx + dy * dy) or 1.0), 0.0), 1.0)
        if math.hypot(x0 + t * dx - x, y0 + t * dy - y) <= half:
            return True
    return False


def _cells_of(x0: float, y0: float, x1: float, y1: float) -> Iterator[tuple[int, int]]:
    for i in range(int(x0 // CELL_MM), int(x1 // CELL_MM) + 1):
        for j in range(int(y0 // CELL_MM), int(y1 // CELL_MM) + 1):
            yield i, j


@dataclass(frozen=True)
class World:
    """The map as the ideal run needs it, and the robot's few figures."""

    line: CourseLine  # the strategy's course, whose direction of travel a trace follows
    paint: Paint
    width_mm: float
    height_mm: float
    start: tuple[float, float, float]  # the robot's start pose: x, y, heading
    mm_per_s_per_speed: float
    sensor_ahead_mm: float = 70.0
    rgb: bool = False  # the strategy reads the colour sensor: it sees the paint's hues (Paint.color)


@dataclass(frozen=True)
class Pose:
    x: float
    y: float
    heading: float
    progress: float | None = None  # along the course's line, while the robot traces it
    slack: float = 0.0  # the robot may be this much further along its way (after a `time` end)
    # where a drive last met the course's line on black, until a trace takes it up: the block
    # and the angle between its heading and the line (0..90 degrees)
    met: tuple[str, float] | None = None

    def sensor(self, ahead: float) -> tuple[float, float]:
        h = math.radians(self.heading)
        return self.x + ahead * math.cos(h), self.y + ahead * math.sin(h)


NEVER = math.inf


@dataclass(frozen=True)
class End:
    """How far along the block's path (mm, or degrees for a turn) an end condition fires, ideally:
    ``lo``..``hi`` (equal but for `time`); NEVER when it does not."""

    condition: P.EndCondition | None  # None: the method's own goal (a turn's heading)
    lo: float
    hi: float
    why: str = ""  # in words, when it never fires or fires late: for the findings


@dataclass(frozen=True)
class Step:
    """One block of an ideal run: where it started and ended, and by which way."""

    block: P.Block
    start: Pose
    end: Pose
    way: End
    ends: tuple[End, ...]
    goes_to: int  # an item index, or P.FINISH / P.ABORT
    path: tuple[float, float] | None = None  # a trace's progress from .. to
    segment: tuple[float, float, float, float] | None = None  # a drive's axle from (x, y) to (x, y)
    joined_at_deg: float | None = None  # a trace that took the line up: its angle to the line
    failure: str | None = None  # why this step fails the run: "guard", "abort", "off the field", "never"
    met: tuple[str, float] | None = None  # a trace that took the line up: where a drive met it
    side: float | None = None  # ... and its sensor's offset from the line's centre, left positive


@dataclass
class Run:
    """One ideal run: its steps, and how it ended ("finish", "abort", "unknown", "loop")."""

    steps: list[Step]
    outcome: str
    choices: tuple[str, ...] = ()  # the decisions' cases it took, in words
    world: World | None = None  # the map and robot it ran on


# ---- paths -----------------------------------------------------------------------------------


def _speeds(block: P.Block, world: World) -> tuple[float, float]:
    """The block's least and most speed in mm/s, from its command (and its ramp's end)."""
    speed = abs(getattr(block.method, "speed", 0.0))
    ends = [speed] + ([abs(block.ramp.to)] if block.ramp is not None else [])
    k = world.mm_per_s_per_speed
    return min(ends) * k * SLOW, max(ends) * k * FAST


def _time_end(c: P.TimeEnd, block: P.Block, world: World) -> End:
    lo_v, hi_v = _speeds(block, world)
    t = c.time_ms / 1000.0
    return End(c, t * lo_v, t * hi_v, f"at most {t * hi_v:.0f} mm at that speed")


class LineTrack:
    """The path of a forward trace: the line from progress ``p0`` on, one lap at the most."""

    def __init__(self, line: CourseLine, p0: float) -> None:
        self.line, self.p0 = line, p0
        self.length = line.length_mm if line.closed else line.points[-1][0] - p0

    def at(self, s: float) -> Pose:
        p = self.p0 + s
        if self.line.closed:
            p %= self.line.length_mm
        x, y = self.line.point_at(p)
        return Pose(x, y, direction(self.line, p), p)

    def area(self, area: Area) -> float:
        """How far on the trace first enters ``area``: 0 inside it, NEVER when it does not. Where
        the line runs through the area, where it enters it (the robot's estimate ends the block
        there, and the next block starts from there); where it only passes within REACH_MM,
        where it comes that near (the estimate's room)."""
        found = stretches(self.line, area) or stretches(self.line, area, REACH_MM)
        lap = self.line.length_mm
        best = NEVER
        for enter, leave in found:
            if enter <= self.p0 <= leave:
                return 0.0
            for shift in ((0.0, lap) if self.line.closed else (0.0,)):
                if enter + shift >= self.p0:
                    best = min(best, enter + shift - self.p0)
        return best if best <= self.length else NEVER

    def first(self, world: World, want: str) -> float:
        """How far on the trace the sensor, on the line, first reads the hue ``want`` (the paint
        over the line: Paint.color), NEVER within the lap."""
        n = int(self.length / SAMPLE_MM) + 1
        for k in range(n + 1):
            p = self.at(min(k * SAMPLE_MM, self.length))
            if world.paint.color(p.x, p.y, world.rgb) == want:
                return p.progress - self.p0 if p.progress is not None and p.progress >= self.p0 \
                    else min(k * SAMPLE_MM, self.length)
        return NEVER


class Ray:
    """The path of a drive on the floor: from a pose straight along ``heading``, up to
    ``length`` mm (a navigate's aim: there it stays)."""

    def __init__(self, x: float, y: float, heading: float, length: float, sign: float = 1.0) -> None:
        self.x, self.y, self.heading, self.length, self.sign = x, y, heading, length, sign
        h = math.radians(heading)
        self.ux, self.uy = sign * math.cos(h), sign * math.sin(h)

    def at(self, s: float) -> Pose:
        s = min(s, self.length)
        return Pose(self.x + s * self.ux, self.y + s * self.uy, self.heading)

    def area(self, area: Area, stays_at_end: bool) -> float:
        ex, ey = self.x + self.length * self.ux, self.y + self.length * self.uy
        part = segment_inside(self.x, self.y, ex, ey, area)
        if part is not None:
            return part[0] * self.length
        return self.length if stays_at_end and distance_to_area(ex, ey, area) <= 30.0 else NEVER

    def first(self, world: World, want: str, within: float) -> float:
        """The first distance at which the sensor reads ``want`` (a colour name: Paint.color)."""
        within = min(within, self.length, RAY_MM)
        n = int(within / SAMPLE_MM) + 1
        for k in range(n + 1):
            s = min(k * SAMPLE_MM, within)
            pose = self.at(s)
            if _reads(world, pose, want):
                return s
        return NEVER

    def leaves_field(self, world: World) -> float:
        """The distance at which the axle leaves the field, NEVER within the ray."""
        best = NEVER
        for u, lo, hi, at in ((self.ux, 0.0, world.width_mm, self.x),
                              (self.uy, 0.0, world.height_mm, self.y)):
            if u > 1e-12:
                best = min(best, (hi - at) / u)
            elif u < -1e-12:
                best = min(best, (lo - at) / u)
        return best if 0.0 <= best < self.length else NEVER


def _reads(world: World, pose: Pose, want: str) -> bool:
    seen = world.paint.color(*pose.sensor(world.sensor_ahead_mm), world.rgb)
    return seen in ("white", "gray") if want == "white" else seen == want


def direction(line: CourseLine, p: float) -> float:
    """The line's direction of travel at progress ``p``, in degrees [0, 360)."""
    a, b = line.point_at(p - 5.0), line.point_at(p + 5.0)
    if line.closed:
        lap = line.length_mm
        a, b = line.point_at((p - 5.0) % lap), line.point_at((p + 5.0) % lap)
        if math.hypot(b[0] - a[0], b[1] - a[1]) < 1.0:
            a, b = line.point_at(p % lap), line.point_at((p + 5.0) % lap)
    return math.degrees(math.atan2(b[1] - a[1], b[0] - a[0])) % 360.0


def wrap180(a: float) -> float:
    return (a + 180.0) % 360.0 - 180.0


# ---- one block -------------------------------------------------------------------------------


def _is_guard(c: P.EndCondition) -> bool:
    """An end that branches away from the run's course (`abort`, another section or block)."""
    return c.branch is not None and c.branch.label != "next"


def _aborts(c: P.EndCondition) -> bool:
    return c.branch is not None and c.branch.index == P.ABORT


class Unplaceable(Exception):
    """An end that the ideal run cannot place: the walk stops before the block."""


def _trace_ends(block: P.Block, track: LineTrack, world: World) -> list[End]:
    out = []
    for c in block.conditions:
        if isinstance(c, P.AreaEnd):
            s = track.area(c.area)
            why = "its area is not on the line ahead" if s == NEVER else (
                "it lies behind where the block starts" if s > track.line.length_mm / 2 else "")
            out.append(End(c, s, s, why))
        elif isinstance(c, P.DistanceEnd):
            out.append(End(c, c.distance_mm, c.distance_mm))
        elif isinstance(c, P.TimeEnd):
            out.append(_time_end(c, block, world))
        elif isinstance(c, P.ColorEnd) and world.rgb and c.color in HUES:
            # a hue is paint over the line (a circle), read where the trace crosses it; white,
            # gray and black are the edge's own and stay unplaceable
            s = track.first(world, c.color)
            out.append(End(c, s, s, f"no {c.color} on the line ahead" if s == NEVER else ""))
        elif _is_guard(c) and not isinstance(c, P.ColorEnd | P.TurnedEnd):
            out.append(End(c, NEVER, NEVER))  # an alarm: nothing is in the way of the ideal run
        else:
            raise Unplaceable(c.text)
    return out


def _drive_ends(block: P.Block, ray: Ray, world: World, stays: bool) -> list[End]:
    out = []
    for c in block.conditions:
        if isinstance(c, P.AreaEnd):
            s = ray.area(c.area, stays)
            out.append(End(c, s, s, "its area is not on the way" if s == NEVER else ""))
        elif isinstance(c, P.DistanceEnd):
            out.append(End(c, c.distance_mm, c.distance_mm))
        elif isinstance(c, P.TimeEnd):
            out.append(_time_end(c, block, world))
        elif isinstance(c, P.ColorEnd):
            s = ray.first(world, c.color, RAY_MM if not stays else ray.length)
            out.append(End(c, s, s, f"no {c.color} on the way" if s == NEVER else ""))
        elif _is_guard(c) and not isinstance(c, P.TurnedEnd):
            out.append(End(c, NEVER, NEVER))
        else:
            raise Unplaceable(c.text)
    return out


def _first(ends: list[End], slack: float) -> End | None:
    """The end that fires first: a `time` that surely fires before every exact one (the robot
    may be ``slack`` mm further on than its pose says), else the first exact one, else the
    first `time` (the walk does not claim that a guard fires when it need not)."""
    exact = [e for e in ends if not isinstance(e.condition, P.TimeEnd)]
    timed = [e for e in ends if isinstance(e.condition, P.TimeEnd)]
    soonest = min(exact, key=lambda e: e.lo, default=None)
    sure = [t for t in timed if soonest is None or t.hi < soonest.lo - slack]
    if sure:
        return min(sure, key=lambda e: e.hi)
    if soonest is not None and soonest.lo < NEVER:
        return soonest
    return min(timed, key=lambda e: e.hi, default=None)


def _slack(pose: Pose, way: End) -> float:
    """How much further on the robot may be after ``way``: nothing after an area or a colour,
    which are places on the field; after a distance, what it may have been ahead at the start."""
    if isinstance(way.condition, P.AreaEnd | P.ColorEnd):
        return 0.0
    return pose.slack + way.hi - way.lo


@dataclass
class _Moved:
    end: Pose
    way: End | None
    ends: list[End]
    path: tuple[float, float] | None = None
    segment: tuple[float, float, float, float] | None = None
    joined_at_deg: float | None = None
    off_field: bool = False
    met: tuple[str, float] | None = None
    side: float | None = None


def _trace(block: P.Block, pose: Pose, world: World) -> _Moved:
    m = block.method
    assert isinstance(m, P.Trace)
    if m.speed <= 0:
        raise Unplaceable("a trace that is not forward")
    joined = side = None
    p0 = pose.progress
    if p0 is None:
        sx, sy = pose.sensor(world.sensor_ahead_mm)
        p0 = world.line.progress_of(sx, sy)
        lx, ly = world.line.point_at(p0)
        if math.hypot(lx - sx, ly - sy) > SNAP_MM:
            raise Unplaceable("a trace off the line")
        along = direction(world.line, p0)
        joined = abs(wrap180(pose.heading - along))
        if joined > BACKWARDS_DEG:
            raise Unplaceable("a trace facing back along the line")
        h = math.radians(along)
        side = math.cos(h) * (sy - ly) - math.sin(h) * (sx - lx)  # > 0: left of the way
    track = LineTrack(world.line, p0)
    if track.length <= 0.0:
        raise Unplaceable("a trace past the line's end")
    ends = _trace_ends(block, track, world)
    way = _first(ends, pose.slack)
    met = pose.met if joined is not None else None
    if way is None or way.lo == NEVER:
        return _Moved(pose, None, ends, joined_at_deg=joined, met=met, side=side)
    s = min(way.lo, track.length)
    end = replace(track.at(s), slack=_slack(pose, way))
    return _Moved(end, way, ends, (p0, p0 + s), joined_at_deg=joined, met=met, side=side)


def _drive(block: P.Block, pose: Pose, world: World) -> _Moved:
    m = block.method
    if isinstance(m, P.Navigate):
        heading = math.degrees(math.atan2(m.y - pose.y, m.x - pose.x)) % 360.0
        ray = Ray(pose.x, pose.y, heading, math.hypot(m.x - pose.x, m.y - pose.y))
        stays = True
        if m.speed <= 0:
            raise Unplaceable("a navigate that is not forward")
    else:
        assert isinstance(m, P.Straight)
        if m.speed == 0:
            raise Unplaceable("a straight that stands")
        ray = Ray(pose.x, pose.y, pose.heading, RAY_MM, 1.0 if m.speed > 0 else -1.0)
        stays = False
    ends = _drive_ends(block, ray, world, stays)
    way = _first(ends, pose.slack)
    if way is None or way.lo == NEVER:
        return _Moved(pose, None, ends)
    s = way.lo
    off = ray.leaves_field(world)
    end = ray.at(min(s, off))
    slack = _slack(pose, way) if not stays or s < ray.length else 0.0
    met = None
    if isinstance(way.condition, P.ColorEnd) and way.condition.color == "black":
        met = _meets(block, end, ray.heading if ray.sign > 0 else ray.heading + 180.0, world)
    return _Moved(Pose(end.x, end.y, ray.heading, slack=slack, met=met), way, ends,
                  segment=(pose.x, pose.y, end.x, end.y), off_field=off < s)


def _meets(block: P.Block, at: Pose, moving: float, world: World) -> tuple[str, float] | None:
    """(the block, the angle between the way it moves and the line, 0..90 degrees) where a
    drive's sensor finds the course's line, or None when what it found is not that line."""
    sx, sy = at.sensor(world.sensor_ahead_mm)
    p = world.line.progress_of(sx, sy)
    lx, ly = world.line.point_at(p)
    if math.hypot(lx - sx, ly - sy) > world.paint.width_mm:
        return None  # another course's line, or a ring
    a = abs(wrap180(moving - direction(world.line, p)))
    return block.name, min(a, 180.0 - a)


def _turn(block: P.Block, pose: Pose, world: World) -> _Moved:
    m = block.method
    if isinstance(m, P.Turn):
        total = m.angle_deg if m.relative else wrap180(m.angle_deg - pose.heading)
    else:
        assert isinstance(m, P.Scan)
        turned = [c for c in block.conditions if isinstance(c, P.TurnedEnd)]
        if not turned:
            raise Unplaceable("a scan without a `turned` end")
        total = min(c.angle_deg for c in turned) * (-1.0 if m.direction == "right" else 1.0)
    ends: list[End] = []
    sign = 1.0 if total >= 0 else -1.0
    for c in block.conditions:
        if isinstance(c, P.TurnedEnd):
            ends.append(End(c, abs(c.angle_deg), abs(c.angle_deg)))
        elif isinstance(c, P.ColorEnd):
            ends.append(_swept(c, pose, total, world))
        elif isinstance(c, P.TimeEnd) or (_is_guard(c) and not isinstance(c, P.AreaEnd | P.DistanceEnd)):
            continue  # the turn's own end comes first: a turn's `time` is its guard
        else:
            raise Unplaceable(c.text)
    goal = End(None, abs(total), abs(total))
    way = min([*ends, goal] if isinstance(m, P.Turn) else ends or [goal], key=lambda e: e.lo)
    if way.lo == NEVER:
        way = goal
    if way.condition is not None and any(isinstance(e.condition, P.ColorEnd) and e.lo == NEVER
                                         for e in ends):
        # a search that gives up: a balancing robot wanders 20 to 170 mm while it turns on the
        # spot (the IN strategy's notes), so what its sensor misses from the ideal spot it may
        # still find
        raise Unplaceable("a search whose sensor sweeps no colour from the ideal spot")
    return _Moved(replace(pose, heading=(pose.heading + sign * min(way.lo, abs(total))) % 360.0,
                          progress=None), way, ends)  # where a drive met the line: kept


def _swept(c: P.ColorEnd, pose: Pose, total: float, world: World) -> End:
    sign = 1.0 if total >= 0 else -1.0
    sweep = min(abs(total), 360.0)  # past a full turn the sensor sees nothing new
    n = int(sweep / SAMPLE_DEG) + 1
    for k in range(n + 1):
        a = min(k * SAMPLE_DEG, sweep)
        if _reads(world, replace(pose, heading=pose.heading + sign * a), c.color):
            return End(c, a, a)
    return End(c, NEVER, NEVER, f"the sensor sweeps no {c.color}")


def _stop(block: P.Block, pose: Pose, world: World) -> _Moved:
    ends: list[End] = []
    for c in block.conditions:
        if isinstance(c, P.TimeEnd):
            ends.append(End(c, c.time_ms, c.time_ms))  # the path of a stop is its time
        elif isinstance(c, P.AreaEnd):
            ends.append(End(c, 0.0 if c.area.contains(pose.x, pose.y) else NEVER, NEVER))
        elif isinstance(c, P.ColorEnd):
            ends.append(End(c, 0.0 if _reads(world, pose, c.color) else NEVER, NEVER))
        elif isinstance(c, P.DistanceEnd) or _is_guard(c):
            ends.append(End(c, NEVER, NEVER))
        else:
            raise Unplaceable(c.text)
    way = min(ends, key=lambda e: e.lo, default=None)
    return _Moved(replace(pose, progress=pose.progress), way if way and way.lo < NEVER else None, ends)


def move(block: P.Block, pose: Pose, world: World) -> _Moved:
    """The block's ideal path from ``pose``: where it ends and by which way (None: never)."""
    m = block.method
    if isinstance(m, P.Trace):
        return _trace(block, pose, world)
    if isinstance(m, P.Navigate | P.Straight):
        return _drive(block, pose, world)
    if isinstance(m, P.Turn | P.Scan):
        return _turn(block, pose, world)
    return _stop(block, pose, world)


# ---- the whole plan --------------------------------------------------------------------------


def _holds(e: P.Expr, seen: dict[str, bool]) -> bool:
    if isinstance(e, P.Obs):
        return seen[e.name]
    if isinstance(e, P.Not):
        return not _holds(e.operand, seen)
    if isinstance(e, P.And):
        return _holds(e.left, seen) and _holds(e.right, seen)
    return _holds(e.left, seen) or _holds(e.right, seen)


def _names(e: P.Expr) -> set[str]:
    if isinstance(e, P.Obs):
        return {e.name}
    if isinstance(e, P.Not):
        return _names(e.operand)
    return _names(e.left) | _names(e.right)


def outcomes(d: P.Decision) -> list[tuple[int, str]]:
    """(item index, in words) of each way a decision can go: the cases that some detection
    makes hold first, and `otherwise` only when some detection leaves every case false."""
    names = sorted(set().union(*(_names(c.when) for c in d.cases)))
    out: dict[int, str] = {}
    if len(names) > 10:
        return [(c.branch.index, c.branch.label) for c in d.cases] + [(d.otherwise.index, "otherwise")]
    for values in product((False, True), repeat=len(names)):
        seen = dict(zip(names, values))
        case = next((c for c in d.cases if _holds(c.when, seen)), None)
        index, words = (case.branch.index, case.branch.label) if case else (d.otherwise.index, "otherwise")
        out.setdefault(index, f"{d.name}: {words}")
    return list(out.items())


MEANT = (P.AreaEnd, P.DistanceEnd, P.ColorEnd, P.TurnedEnd)  # ends that say where a block ends


def _failure(block: P.Block, moved: _Moved, goes_to: int) -> str | None:
    """Why the step fails the run, or None: it drives off the field, never ends, aborts, or
    ends on a `time` guard that branches away while an end that says where it ends (one that
    does not abort) was meant to come first."""
    way = moved.way
    if moved.off_field:
        return "off the field"
    if way is None:
        return "never"
    if goes_to == P.ABORT:
        return "abort"
    c = way.condition
    meant = any(isinstance(e.condition, MEANT) and not _aborts(e.condition) for e in moved.ends)
    if isinstance(c, P.TimeEnd) and _is_guard(c) and (meant or block.method.ends_itself):
        return "guard"
    return None


def _target(block: P.Block, way: End | None) -> int:
    c = way.condition if way is not None else None
    if c is not None and c.branch is not None:
        return c.branch.index
    return block.next.index


def _blame(steps: list[Step]) -> None:
    """A run that reaches an `abort` statement fails at the last step that branched away (into
    a recovery, say), or at its last step."""
    for k in range(len(steps) - 1, -1, -1):
        c = steps[k].way.condition
        if c is not None and _is_guard(c):
            steps[k] = replace(steps[k], failure="abort")
            return
    if steps:
        steps[-1] = replace(steps[-1], failure="abort")


def ideal_runs(plan: P.Plan, world: World) -> list[Run]:
    """Every ideal run of the plan: one per way its decisions can go (at most MAX_RUNS)."""
    runs: list[Run] = []
    todo: list[tuple[int, Pose, list[Step], tuple[str, ...], frozenset]] = [
        (plan.start.index, Pose(*world.start, progress=0.0), [], (), frozenset())]
    while todo and len(runs) < MAX_RUNS:
        index, pose, steps, choices, seen = todo.pop(0)
        outcome = "unknown"
        while len(steps) < MAX_STEPS:
            if index == P.FINISH:
                outcome = "finish"
                break
            if index == P.ABORT:
                outcome = "abort"
                _blame(steps)
                break
            key = (index, round(pose.x), round(pose.y), round(pose.heading))
            if index < 0 or key in seen:
                outcome = "loop" if index >= 0 else "unknown"
                break
            seen = seen | {key}
            item = plan.items[index]
            if isinstance(item, P.Exit):
                index = item.branch.index
                continue
            if isinstance(item, P.Decision):
                ways = outcomes(item)
                for other, words in ways[1:]:
                    todo.append((other, pose, list(steps), (*choices, words), seen))
                index, words = ways[0]
                choices = (*choices, words)
                continue
            try:
                moved = move(item, pose, world)
            except Unplaceable:
                break
            goes_to = _target(item, moved.way)
            failure = _failure(item, moved, goes_to)
            way = moved.way if moved.way is not None else End(None, NEVER, NEVER)
            steps.append(Step(item, pose, moved.end, way, tuple(moved.ends), goes_to, moved.path,
                              moved.segment, moved.joined_at_deg, failure, moved.met, moved.side))
            if failure is not None:
                outcome = "failure"
                break
            index, pose = goes_to, moved.end
        runs.append(Run(steps, outcome, choices, world))
    return runs
