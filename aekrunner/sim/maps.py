"""Course maps: the field, the IN and OUT lines, obstacles and correction points, read from TOML.

A map is data: frozen pydantic models, checked when loaded. Millimetres on the field, origin at
its bottom-left corner, x right, y up; angles in degrees counter-clockwise from +x, so heading 90
runs towards +y, as in the seed's odometry (X += D cos Ω). docs/map.md describes every key.
Loading and checking a map, and `line_samples` for `aek lint`, need neither numpy nor pymunk; the
simulator's queries (`course`, `nearest_on_line`, `terrain_at`, `walls`) are in linegeom.py,
terrain.py and walls.py, which use this module only for its types (so none imports the other).
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import tomllib
from functools import cache, cached_property
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Final, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

if TYPE_CHECKING:
    from .linegeom import LinePoint, Polyline
    from .terrain import Terrain
    from .walls import Wall

FORMAT: Final = 1
JOIN_TOLERANCE_MM = 0.5      # a segment must start this close to where the previous one ends
VALUE_TOLERANCE_MM = 2.0     # a correction's x / y must hold this closely at its `at` point
HEADING_TOLERANCE_DEG = 2.0  # ... and its heading this closely
Side = Literal["in", "out", "l", "r"]  # the 2010 courses; today's mirrored pair


def wrap180(a: float) -> float:
    """The equivalent angle in [-180, 180)."""
    return a - 360.0 * math.floor((a + 180.0) / 360.0)


class MapError(Exception):
    """A map that cannot be read at all (bad TOML, unknown built-in name)."""


class MapValueError(ValueError):
    """A check across keys that failed, and the key path it is about, from the table being
    checked (`("segments", 2)` in a course): pydantic keeps the exception in the error's context,
    so a map file's diagnostics can point at that key rather than at the whole table."""

    def __init__(self, message: str, *where: str | int) -> None:
        super().__init__(message)
        self.where = where


class _Model(BaseModel):
    """Frozen, no unknown keys; every table may carry a free-text `note`."""

    model_config = ConfigDict(frozen=True, extra="forbid", defer_build=True)
    note: str = ""


LIMIT_MM = 100_000.0
"""No coordinate or length of a map goes past 100 m, as no length of a strategy does."""
FIELD_LIMIT_MM = 10_000.0
"""A field is at most 10 m a side: the course raster holds a number per 2 mm, so a 10 m square
is 200 MB (a competition field is about 5.5 by 3.6 m)."""

Num = Annotated[float, Field(ge=-LIMIT_MM, le=LIMIT_MM, allow_inf_nan=False)]
Length = Annotated[float, Field(gt=0, le=LIMIT_MM, allow_inf_nan=False)]
FieldLength = Annotated[float, Field(gt=0, le=FIELD_LIMIT_MM, allow_inf_nan=False)]
Point = tuple[Num, Num]
Reflectance = Annotated[float, Field(ge=0, le=1)]
COLOUR_WORDS = 'a colour `"#rrggbb"`: sRGB hex, such as `"#4db85e"`'
Colour = Annotated[str, Field(pattern=r"^#[0-9A-Fa-f]{6}$", description=COLOUR_WORDS)]


def colour_rgb(colour: str) -> tuple[float, float, float]:
    """The reflectance of each channel of a `"#rrggbb"` colour: the hex value / 255 (linear in the
    hex value, a simplification: no sRGB gamma)."""
    return tuple(int(colour[k:k + 2], 16) / 255.0 for k in (1, 3, 5))  # type: ignore[return-value]


class Straight(_Model):
    """A straight piece of line from `from` to `to`."""

    model_config = ConfigDict(populate_by_name=True)
    kind: Literal["line"]
    start: Point = Field(alias="from")
    end: Point = Field(alias="to")

    @property
    def length(self) -> float:
        return math.dist(self.start, self.end)

    def point(self, s: float) -> tuple[float, float]:
        t = s / self.length
        (x0, y0), (x1, y1) = self.start, self.end
        return x0 + t * (x1 - x0), y0 + t * (y1 - y0)

    def heading(self, s: float = 0.0) -> float:
        return math.degrees(math.atan2(self.end[1] - self.start[1], self.end[0] - self.start[0]))

    def nearest(self, x: float, y: float) -> tuple[float, float]:
        """(distance along, distance from) of the segment's point nearest to (x, y)."""
        (x0, y0), (x1, y1), L = self.start, self.end, self.length
        s = min(max(((x - x0) * (x1 - x0) + (y - y0) * (y1 - y0)) / L, 0.0), L)
        px, py = self.point(s)
        return s, math.hypot(x - px, y - py)


class Arc(_Model):
    """A piece of circle: it starts at polar angle `start_deg` about `center` and turns through
    `sweep_deg`, counter-clockwise (a left turn) when positive, clockwise when negative."""

    kind: Literal["arc"]
    center: Point
    radius_mm: Length
    start_deg: Num
    sweep_deg: Annotated[float, Field(ge=-360, le=360)]

    @property
    def length(self) -> float:
        return self.radius_mm * math.radians(abs(self.sweep_deg))

    def _polar(self, s: float) -> float:
        return self.start_deg + self.sweep_deg * s / self.length

    def point(self, s: float) -> tuple[float, float]:
        a = math.radians(self._polar(s))
        return self.center[0] + self.radius_mm * math.cos(a), self.center[1] + self.radius_mm * math.sin(a)

    def heading(self, s: float = 0.0) -> float:
        return self._polar(s) + (90.0 if self.sweep_deg > 0 else -90.0)

    def nearest(self, x: float, y: float) -> tuple[float, float]:
        dx, dy = x - self.center[0], y - self.center[1]
        phi = math.degrees(math.atan2(dy, dx))
        rel = (phi - self.start_deg if self.sweep_deg > 0 else self.start_deg - phi) % 360.0
        if rel <= abs(self.sweep_deg):
            return rel / abs(self.sweep_deg) * self.length, abs(math.hypot(dx, dy) - self.radius_mm)
        return min(((s, math.dist((x, y), self.point(s))) for s in (0.0, self.length)), key=lambda t: t[1])


Segment = Annotated[Straight | Arc, Field(discriminator="kind")]


class Pose(_Model):
    x_mm: Num
    y_mm: Num
    heading_deg: Num


class Garage(_Model):
    """The parking box: `min`..`max` is its clear inside; walls stand just outside it on every
    side but `open`."""

    min: Point
    max: Point
    open: Literal["+x", "-x", "+y", "-y"]
    wall_thickness_mm: Length = 10.0
    wall_height_mm: Length = 100.0

    @model_validator(mode="after")
    def _ordered(self) -> Garage:
        if not (self.min[0] < self.max[0] and self.min[1] < self.max[1]):
            raise MapValueError("`min` must be below and left of `max`", "min")
        return self


class Course(_Model):
    """One course: its line as a chain of segments, its robot's start, the goal and the garage."""

    segments: tuple[Segment, ...] = Field(min_length=1)
    closed: bool = True
    max_kink_deg: Annotated[float, Field(ge=0, le=180)] = 1.0
    start: Pose
    goal: Point | None = None
    garage: Garage | None = None

    @model_validator(mode="after")
    def _continuous(self) -> Course:
        segs = self.segments
        for i, seg in enumerate(segs):
            if seg.length < 1e-6:
                raise MapValueError(f"segments[{i}] has zero length", "segments", i)
        pairs = [(i, i + 1) for i in range(len(segs) - 1)] + ([(len(segs) - 1, 0)] if self.closed else [])
        for i, j in pairs:
            (ex, ey), (sx, sy) = segs[i].point(segs[i].length), segs[j].point(0.0)
            what = f"segments[{j}] starts" if j else "the line is closed, so segments[0] must start"
            if (gap := math.hypot(sx - ex, sy - ey)) > JOIN_TOLERANCE_MM:
                raise MapValueError(f"{what} at ({sx:.1f}, {sy:.1f}), {gap:.1f} mm from where "
                                    f"segments[{i}] ends ({ex:.1f}, {ey:.1f}); the tolerance is "
                                    f"{JOIN_TOLERANCE_MM} mm", "segments", j)
            kink = abs(wrap180(segs[j].heading(0.0) - segs[i].heading(segs[i].length)))
            if kink > self.max_kink_deg:
                raise MapValueError(f"the line turns {kink:.1f}° between segments[{i}] and "
                                    f"segments[{j}] (max_kink_deg is {self.max_kink_deg:g})",
                                    "segments", j)
        return self

    @cached_property
    def _offsets(self) -> tuple[float, ...]:
        return tuple(itertools.accumulate((seg.length for seg in self.segments), initial=0.0))

    @property
    def length_mm(self) -> float:
        """The length of the line: a lap, for a closed course."""
        return self._offsets[-1]

    def at(self, s: float) -> tuple[float, float, float]:
        """(x, y, direction of travel in [0, 360)) `s` mm along the line from its first segment's start."""
        s = s % self.length_mm if self.closed else min(max(s, 0.0), self.length_mm)
        k = next((k for k, s1 in enumerate(self._offsets[1:]) if s <= s1), len(self.segments) - 1)
        seg = self.segments[k]
        t = min(s - self._offsets[k], seg.length)
        return *seg.point(t), seg.heading(t) % 360.0

    def nearest(self, x: float, y: float) -> tuple[float, float]:
        """(s, distance) of the line's point nearest to (x, y)."""
        return min(((s0 + s, d) for seg, s0 in zip(self.segments, self._offsets)
                    for s, d in [seg.nearest(x, y)]), key=lambda t: t[1])

    def samples(self, step_mm: float) -> list[tuple[float, float, float, float]]:
        """(s, x, y, heading) about every `step_mm`, from each segment's start; the last is the line's end."""
        out = []
        for seg, s0 in zip(self.segments, self._offsets):
            n = max(1, math.ceil(seg.length / step_mm))
            ts = [seg.length * k / n for k in range(n)]
            out += [(s0 + t, *seg.point(t), seg.heading(t) % 360.0) for t in ts]
        last = self.segments[-1]
        return out + [(self.length_mm, *last.point(last.length), last.heading(last.length) % 360.0)]


class Marker(_Model):
    """A gray rectangle painted over the line (hiding it) to announce an obstacle."""

    course: Side
    center: Point
    heading_deg: Num
    length_mm: Length = 100.0   # along the line
    width_mm: Length = 150.0    # across it
    name: str = ""

    def corners(self) -> list[tuple[float, float]]:
        """The corners of the rectangle, counter-clockwise (the one place they are computed:
        the floor raster and every drawing of the map use these)."""
        h = math.radians(self.heading_deg)
        c, s = math.cos(h), math.sin(h)
        hl, hw = self.length_mm / 2, self.width_mm / 2
        return [(self.center[0] + u * c - v * s, self.center[1] + u * s + v * c)
                for u, v in ((-hl, -hw), (hl, -hw), (hl, hw), (-hl, hw))]


class _Placed(_Model):
    """An obstacle laid along `heading_deg` from an origin: u runs along it, v across."""

    name: str
    course: Side
    heading_deg: Num
    width_mm: Length

    def box(self) -> tuple[Point, float, float, float]:  # origin, u_min, u_max, half width
        raise NotImplementedError

    def footprint(self) -> list[tuple[float, float]]:
        """The corners of the rectangle it covers, counter-clockwise."""
        (ox, oy), u0, u1, hw = self.box()
        c, s = math.cos(math.radians(self.heading_deg)), math.sin(math.radians(self.heading_deg))
        return [(ox + u * c - v * s, oy + u * s + v * c)
                for u, v in ((u0, -hw), (u1, -hw), (u1, hw), (u0, hw))]


class Slope(_Placed):
    """A hill: an up ramp from `start` along `heading_deg`, a flat top, a down ramp."""

    kind: Literal["slope"]
    start: Point              # middle of the foot of the up ramp; heading_deg runs uphill
    rise_mm: Length
    ramp_mm: Length           # horizontal run of each ramp
    top_mm: Annotated[float, Field(ge=0)] = 0.0

    @property
    def angle_deg(self) -> float:
        return math.degrees(math.atan2(self.rise_mm, self.ramp_mm))

    @property
    def length_mm(self) -> float:
        return 2 * self.ramp_mm + self.top_mm

    def box(self):
        return self.start, 0.0, self.length_mm, self.width_mm / 2


class Seesaw(_Placed):
    """A board on a pivot. At rest it rises by `tip_deg` along `heading_deg` with its near end on
    the floor; when the robot passes the pivot it tips to -`tip_deg`."""

    kind: Literal["seesaw"]
    pivot: Point
    length_mm: Length
    thickness_mm: Length = 15.0
    tip_deg: Annotated[float, Field(gt=0, lt=45)]

    @property
    def pivot_height_mm(self) -> float:
        """The height of the board's underside at the pivot."""
        return self.length_mm / 2 * math.sin(math.radians(self.tip_deg))

    def box(self):
        return self.pivot, -self.length_mm / 2, self.length_mm / 2, self.width_mm / 2


class Step(_Model):
    height_mm: Length   # above the floor
    depth_mm: Length    # along the direction of travel


class Stairs(_Placed):
    """Steps climbed along `heading_deg` from `start`; after the last the robot drops to the floor."""

    kind: Literal["stairs"]
    start: Point              # middle of the first riser
    steps: tuple[Step, ...] = Field(min_length=1)

    @property
    def length_mm(self) -> float:
        return sum(s.depth_mm for s in self.steps)

    def box(self):
        return self.start, 0.0, self.length_mm, self.width_mm / 2


class MysteryCircle(_Model):
    """A circle on the floor (painted as a ring of line width when `ring`); flat."""

    kind: Literal["mystery_circle"]
    name: str
    course: Side
    center: Point
    radius_mm: Length
    ring: bool = True

    def footprint(self) -> list[tuple[float, float]]:
        (cx, cy), r = self.center, self.radius_mm
        return [(cx - r, cy - r), (cx + r, cy - r), (cx + r, cy + r), (cx - r, cy + r)]





class Gate(_Model):
    """A gate across the line: two square posts, `width_mm` apart (the clear width between them),
    either side of `center` across `heading_deg` (the direction a robot drives through it)."""

    kind: Literal["gate"]
    name: str
    course: Side
    center: Point
    heading_deg: Num
    width_mm: Length
    post_mm: Length = 20.0

    def posts(self) -> list[list[tuple[float, float]]]:
        """The corners of each post (left of the direction of travel first), counter-clockwise."""
        h = math.radians(self.heading_deg)
        c, s = math.cos(h), math.sin(h)
        half, off = self.post_mm / 2, (self.width_mm + self.post_mm) / 2
        out = []
        for side in (1.0, -1.0):
            out.append([(self.center[0] + u * c - (side * off + v) * s,
                         self.center[1] + u * s + (side * off + v) * c)
                        for u, v in ((-half, -half), (half, -half), (half, half), (-half, half))])
        return out

    def post_segments(self) -> list[tuple[tuple[float, float], tuple[float, float]]]:
        """Each post as a wall's centre line for the physics: a stub along the direction of travel
        at the post's centre, so that a wall as thick as the post is a round post of the square's
        width (the physics' approximation of the square)."""
        h = math.radians(self.heading_deg)
        c, s = math.cos(h), math.sin(h)
        off, q = (self.width_mm + self.post_mm) / 2, 1e-3 * self.post_mm
        out = []
        for side in (1.0, -1.0):
            px, py = self.center[0] - side * off * s, self.center[1] + side * off * c
            out.append(((px - q * c, py - q * s), (px + q * c, py + q * s)))
        return out

    def footprint(self) -> list[tuple[float, float]]:
        """The corners of the rectangle covering both posts, counter-clockwise."""
        h = math.radians(self.heading_deg)
        c, s = math.cos(h), math.sin(h)
        hu, hv = self.post_mm / 2, self.width_mm / 2 + self.post_mm
        return [(self.center[0] + u * c - v * s, self.center[1] + u * s + v * c)
                for u, v in ((-hu, -hv), (hu, -hv), (hu, hv), (-hu, hv))]


Obstacle = Annotated[Slope | Seesaw | Stairs | MysteryCircle | Gate, Field(discriminator="kind")]


class PartitionSlot(_Model):
    name: str
    center: Point
    heading_deg: Num   # direction of the board's long side


class Layout(_Model):
    name: str
    present: tuple[str, ...]   # the slots that hold a partition


class Partitions(_Model):
    """The enigma: boards stand on some of the candidate `positions`; `layouts` lists the
    possible arrangements, the first one being the default."""

    course: Side = "in"
    length_mm: Length = 300.0
    thickness_mm: Length = 20.0
    height_mm: Length = 250.0
    positions: tuple[PartitionSlot, ...] = Field(min_length=1)
    layouts: tuple[Layout, ...] = Field(min_length=1)

    @model_validator(mode="after")
    def _names(self) -> Partitions:
        slots = [p.name for p in self.positions]
        _unique(slots, "positions")
        _unique([lay.name for lay in self.layouts], "layouts")
        for i, lay in enumerate(self.layouts):
            for k, name in enumerate(lay.present):
                if name not in slots:
                    raise MapValueError(f"layouts[{i}] (`{lay.name}`) names `{name}`, not among the "
                                        "positions", "layouts", i, "present", k)
        return self

    def layout(self, which: int | str | None = None) -> Layout:
        """A layout by index or name; None is the default (the first)."""
        if which is None or isinstance(which, int):
            return self.layouts[which or 0]
        return _named(self.layouts, which, "no partition layout")

    def ends(self, slot: PartitionSlot) -> tuple[tuple[float, float], tuple[float, float]]:
        """The ends of the centre line of a board standing in `slot` (walls and drawings)."""
        (cx, cy), h = slot.center, math.radians(slot.heading_deg)
        dx, dy = self.length_mm / 2 * math.cos(h), self.length_mm / 2 * math.sin(h)
        return (cx - dx, cy - dy), (cx + dx, cy + dy)


class MapRect(_Model):
    """A rectangle of a map file (min and max corners), e.g. the area of a correction point."""

    kind: Literal["rect"]
    min: Point
    max: Point

    def contains(self, x: float, y: float) -> bool:
        return self.min[0] <= x <= self.max[0] and self.min[1] <= y <= self.max[1]


class MapCircle(_Model):
    """A circle of a map file."""

    kind: Literal["circle"]
    center: Point
    radius_mm: Length

    def contains(self, x: float, y: float) -> bool:
        return math.dist((x, y), self.center) <= self.radius_mm


MapArea = Annotated[MapRect | MapCircle, Field(discriminator="kind")]


class _Paint(_Model):
    """Coloured paint on the floor (`[[areas]]`), painted in file order; `over_line` paints it
    over the lines (interrupting them, as a gray marker does) rather than under them."""

    name: str
    colour: Colour = Field(description=COLOUR_WORDS)
    over_line: bool = True

    def outline(self) -> list[tuple[float, float]]:
        """Points that bound it (its corners; a circle's bounding box), for the field check."""
        raise NotImplementedError


class CircleArea(_Paint):
    kind: Literal["circle"]
    center: Point
    radius_mm: Length

    def outline(self) -> list[tuple[float, float]]:
        (cx, cy), r = self.center, self.radius_mm
        return [(cx - r, cy - r), (cx + r, cy - r), (cx + r, cy + r), (cx - r, cy + r)]


class RectArea(_Paint):
    kind: Literal["rect"]
    min: Point
    max: Point

    @model_validator(mode="after")
    def _ordered(self) -> RectArea:
        if not (self.min[0] < self.max[0] and self.min[1] < self.max[1]):
            raise MapValueError("`min` must be below and left of `max`", "min")
        return self

    def outline(self) -> list[tuple[float, float]]:
        (x0, y0), (x1, y1) = self.min, self.max
        return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]


class PolygonArea(_Paint):
    kind: Literal["polygon"]
    points: tuple[Point, ...] = Field(min_length=3)

    def outline(self) -> list[tuple[float, float]]:
        return [tuple(p) for p in self.points]  # type: ignore[misc]


class BandArea(_Paint):
    """A strip `width_mm` wide centred on `course`'s line, all along it (the white band)."""

    kind: Literal["band"]
    course: Side
    width_mm: Length
    over_line: bool = False

    def outline(self) -> list[tuple[float, float]]:
        return []   # checked against its line (_check_map)


Area = Annotated[CircleArea | RectArea | PolygonArea | BandArea, Field(discriminator="kind")]


class Correction(_Model):
    """A reference correction point: the values that hold on the line at `at` (and all through
    `within` on a straight). `dx_mm`, `dy_mm` and `dheading_deg` are nudges."""

    name: str
    course: Side
    at: Point
    within: MapArea
    heading_deg: Num | None = None
    x_mm: Num | None = None
    y_mm: Num | None = None
    dheading_deg: Num | None = None
    dx_mm: Num | None = None
    dy_mm: Num | None = None

    @model_validator(mode="after")
    def _values(self) -> Correction:
        pairs = (("heading_deg", "dheading_deg"), ("x_mm", "dx_mm"), ("y_mm", "dy_mm"))
        if all(getattr(self, a) is None and getattr(self, b) is None for a, b in pairs):
            raise MapValueError(f"correction `{self.name}` sets nothing: give x_mm, y_mm, "
                                "heading_deg or a nudge")
        for a, b in pairs:
            if getattr(self, a) is not None and getattr(self, b) is not None:
                raise MapValueError(f"correction `{self.name}` gives both `{a}` and `{b}`", b)
        if not self.within.contains(*self.at):
            raise MapValueError(f"correction `{self.name}`: `at` {self.at} is outside `within`", "at")
        return self


class Landmark(_Model):
    """A named reference point, such as a navigation target the seed uses."""

    name: str
    at: Point
    course: Side | None = None


class FieldSize(_Model):
    width_mm: FieldLength
    height_mm: FieldLength


class Floor(_Model):
    """Reflectance (0 black .. 1 perfect white) of the floor, the lines and the gray markers, and
    the colour of a coloured mat (`mat`; without it the floor is white of reflectance `white`)."""

    white: Reflectance = 0.90
    black: Reflectance = 0.06
    gray: Reflectance = 0.48
    mat: Colour | None = Field(default=None, description=COLOUR_WORDS)

    @model_validator(mode="after")
    def _order(self) -> Floor:
        if not self.black < self.white:
            raise MapValueError("`black` must be darker (lower) than `white`", "black")
        return self


class LineStyle(_Model):
    width_mm: Length = 20.0


class CourseMap(_Model):
    """A whole field; see docs/map.md for its TOML layout."""

    format: Literal[1] = FORMAT
    name: str = Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]*$",
                      description="a name of letters, digits, `_`, `.` and `-`, that starts with a "
                                  "letter or a digit")
    title: str = ""
    description: str = ""
    field: FieldSize
    floor: Floor = Floor()
    line: LineStyle = LineStyle()
    courses: dict[Side, Course] = Field(min_length=1)
    markers: tuple[Marker, ...] = ()
    obstacles: tuple[Obstacle, ...] = ()
    partitions: Partitions | None = None
    corrections: tuple[Correction, ...] = ()
    landmarks: tuple[Landmark, ...] = ()
    areas: tuple[Area, ...] = ()

    @property
    def coloured(self) -> bool:
        """Whether the floor has colours (a `floor.mat` or `[[areas]]`): then the simulator
        renders its three channels, and a white-floor map keeps its one."""
        return self.floor.mat is not None or bool(self.areas)

    def mat_rgb(self) -> tuple[float, float, float]:
        """The bare floor's reflectance per channel: the mat's colour, else `floor.white`."""
        if self.floor.mat is None:
            return (self.floor.white,) * 3
        return colour_rgb(self.floor.mat)

    @model_validator(mode="after")
    def _consistent(self) -> CourseMap:
        _check_map(self)
        return self

    def digest(self) -> str:
        """A SHA-256 of the map's content: equal for equal maps, in every process."""
        return self._digest

    @cached_property
    def _digest(self) -> str:
        data = self.model_dump(mode="json", by_alias=True)
        # keys added to the format later are left out while they hold their defaults, so that a
        # map that does not use them keeps its digest (and its cached rasters)
        if not data["areas"]:
            del data["areas"]
        if data["floor"]["mat"] is None:
            del data["floor"]["mat"]
        text = json.dumps(data, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(f"aekrunner-map/{FORMAT}\n{text}".encode()).hexdigest()

    def line_of(self, side: str) -> Course:
        """The `side` course; KeyError when the map has none."""
        if side not in self.courses:
            raise KeyError(f"map `{self.name}` has no `{side}` course")
        return self.courses[side]

    def course(self, side: str, step_mm: float = 5.0) -> Polyline:
        """The `side` line sampled about every `step_mm`, as numpy arrays (see linegeom.polyline)."""
        from .linegeom import polyline
        return polyline(self, side, step_mm)

    def nearest_on_line(self, x: float, y: float, side: str | None = None) -> LinePoint:
        """The point of the `side` line (of either line when None) nearest to (x, y)."""
        from .linegeom import nearest_on_line
        return nearest_on_line(self, x, y, side)

    def terrain_at(self, x: float, y: float, seesaw_tilt_deg: dict[str, float] | None = None) -> Terrain:
        """The obstacle under (x, y) with its surface height and inclination (see terrain.terrain_at)."""
        from .terrain import terrain_at
        return terrain_at(self, x, y, seesaw_tilt_deg)

    def walls(self, layout: int | str | None = None, *, partitions: bool = True) -> tuple[Wall, ...]:
        """Static walls for the physics (see walls.walls)."""
        from .walls import walls
        return walls(self, layout, partitions=partitions)

    def correction(self, name: str) -> Correction:
        """The reference correction point `name` (KeyError when there is none)."""
        return _named(self.corrections, name, f"map `{self.name}` has no correction point")


def _named(items, name: str, missing: str):
    found = next((x for x in items if x.name == name), None)
    if found is None:
        raise KeyError(f"{missing} `{name}`; it has {', '.join(x.name for x in items) or 'none'}")
    return found


def _unique(names: list[str], what: str) -> None:
    """Each name once; `what` is the key of the array that holds them."""
    if dup := sorted({n for n in names if names.count(n) > 1}):
        second = [i for i, n in enumerate(names) if n == dup[0]][1]
        raise MapValueError(f"{what}: the name `{dup[0]}` is used twice", what, second, "name")


def _check_map(m: CourseMap) -> None:
    """What no single model can check: references, placement on the lines, staying on the field.
    Each failure names the key path it is about (MapValueError)."""
    W, H, half = m.field.width_mm, m.field.height_mm, m.line.width_mm / 2

    def inside(pts, what: str, where: tuple, margin: float = 0.0) -> None:
        for x, y in pts:
            if not (margin <= x <= W - margin and margin <= y <= H - margin):
                raise MapValueError(f"{what} leaves the {W:g} x {H:g} mm field at ({x:.0f}, {y:.0f})",
                                    *where)

    def known(side: str | None, what: str, where: tuple) -> Course | None:
        if side is None:
            return None
        if side not in m.courses:
            raise MapValueError(f"{what} names course `{side}`, which the map does not define", *where)
        return m.courses[side]

    def on_line(side: str, pt, what: str, where: tuple, course_key: tuple) -> tuple[float, float, float]:
        c = known(side, what, course_key)
        assert c is not None  # known() raises for a course the map lacks
        s, d = c.nearest(*pt)
        if d > half + 1e-6:
            raise MapValueError(f"{what} at ({pt[0]:g}, {pt[1]:g}) must be on the {side} line, but is "
                                f"{d:.1f} mm from it (the line is {2 * half:g} mm wide)", *where)
        return c.at(s)

    for side, c in m.courses.items():
        here = ("courses", side)
        inside([(x, y) for _, x, y, _ in c.samples(10.0)], f"courses.{side} line", (*here, "segments"),
               half)
        h = on_line(side, (c.start.x_mm, c.start.y_mm), f"courses.{side}.start", (*here, "start"),
                    here)[2]
        if (off := abs(wrap180(c.start.heading_deg - h))) > 10:
            raise MapValueError(f"courses.{side}.start: heading {c.start.heading_deg:g}° is {off:.0f}° "
                                f"off the line's direction there ({h:.0f}°)",
                                *here, "start", "heading_deg")
        if c.goal is not None:
            on_line(side, c.goal, f"courses.{side}.goal", (*here, "goal"), here)
        if c.garage is not None:
            inside([c.garage.min, c.garage.max], f"courses.{side}.garage", (*here, "garage"))
    for i, mk in enumerate(m.markers):
        on_line(mk.course, mk.center, f"markers[{i}]", ("markers", i, "center"), ("markers", i, "course"))
    for what, items in (("obstacles", m.obstacles), ("corrections", m.corrections),
                        ("landmarks", m.landmarks), ("areas", m.areas)):
        _unique([x.name for x in items], what)
    for i, ob in enumerate(m.obstacles):
        known(ob.course, f"obstacles[{i}] (`{ob.name}`)", ("obstacles", i, "course"))
        inside(ob.footprint(), f"obstacles[{i}] (`{ob.name}`)", ("obstacles", i))
    if m.partitions is not None:
        known(m.partitions.course, "partitions", ("partitions", "course"))
        for n, slot in enumerate(m.partitions.positions):
            inside([slot.center], "partitions.positions", ("partitions", "positions", n, "center"))
    for i, k in enumerate(m.corrections):
        what, at = f"corrections[{i}] (`{k.name}`)", ("corrections", i)
        px, py, h = on_line(k.course, k.at, what, (*at, "at"), (*at, "course"))
        for value, actual, label in ((k.x_mm, px, "x"), (k.y_mm, py, "y")):
            if value is not None and abs(value - actual) > VALUE_TOLERANCE_MM:
                raise MapValueError(f"{what}: {label} {value:g} does not hold: the {k.course} line is "
                                    f"at {label} {actual:.1f} at `at`", *at, f"{label}_mm")
        if k.heading_deg is not None and abs(wrap180(k.heading_deg - h)) > HEADING_TOLERANCE_DEG:
            raise MapValueError(f"{what}: heading {k.heading_deg:g}° does not hold: the {k.course} "
                                f"line runs at {h:.1f}° at `at`", *at, "heading_deg")
    for i, lm in enumerate(m.landmarks):
        known(lm.course, f"landmarks[{i}] (`{lm.name}`)", ("landmarks", i, "course"))
        inside([lm.at], f"landmarks[{i}] (`{lm.name}`)", ("landmarks", i, "at"))
    for i, area in enumerate(m.areas):
        what = f"areas[{i}] (`{area.name}`)"
        if isinstance(area, BandArea):
            band = known(area.course, what, ("areas", i, "course"))
            assert band is not None
            inside([(x, y) for _, x, y, _ in band.samples(10.0)], f"{what}, {area.width_mm:g} mm wide,",
                   ("areas", i, "width_mm"), area.width_mm / 2)
        else:
            inside(area.outline(), what, ("areas", i))


def parse_map(text: str, source: str = "<string>") -> CourseMap:
    """A map from TOML text: bad TOML is a MapError, bad content a pydantic ValidationError."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise MapError(f"{source}: not valid TOML: {exc}") from exc
    return CourseMap.model_validate(data)


def load_map(path: str | Path) -> CourseMap:
    """A map from a TOML file."""
    return parse_map(Path(path).read_text(encoding="utf-8"), str(path))


def _builtin_dir():
    return resources.files("aekrunner.sim").joinpath("maps")


def available_maps() -> list[str]:
    """The names of the built-in maps."""
    return sorted(p.name[: -len(".toml")] for p in _builtin_dir().iterdir() if p.name.endswith(".toml"))


@cache
def builtin_map(name: str) -> CourseMap:
    """A built-in map by name, parsed once per process."""
    res = _builtin_dir().joinpath(f"{name}.toml")
    if not name or "/" in name or "\\" in name or not res.is_file():
        raise MapError(f"no built-in map `{name}`; the built-in maps are: {', '.join(available_maps())}")
    return parse_map(res.read_text(encoding="utf-8"), f"built-in map {name}")


def line_samples(cmap: CourseMap, side: str, step_mm: float = 20.0) -> list[tuple[float, float, float]]:
    """(x, y, heading) about every `step_mm` along the `side` line, without numpy; KeyError when
    the map has no such course. `aek lint` compares correction points with these."""
    c = cmap.line_of(side)
    pts = c.samples(step_mm)
    return [(x, y, h) for _, x, y, h in (pts[:-1] if c.closed else pts)]
