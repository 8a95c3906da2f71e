"""Areas of the field, in mm: the one area type of the language, the plan and the runtime.

Why a module of its own, below the plan: the validator resolves every area it checks to one of
these, and `aek check` should not pay for building the plan's dataclasses to do so.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class RectArea:
    """An axis-aligned rectangle given by two opposite corners, in mm; edges count as inside."""

    x1: float
    y1: float
    x2: float
    y2: float

    def contains(self, x: float, y: float) -> bool:
        return min(self.x1, self.x2) <= x <= max(self.x1, self.x2) and \
            min(self.y1, self.y2) <= y <= max(self.y1, self.y2)


@dataclass(frozen=True, slots=True)
class CircleArea:
    """A disc given by centre and radius, in mm; the rim counts as inside."""

    cx: float
    cy: float
    r: float

    def __post_init__(self) -> None:
        if not self.r >= 0:
            raise ValueError(f"a circle's radius must be >= 0, not {self.r}")

    def contains(self, x: float, y: float) -> bool:
        dx = x - self.cx
        dy = y - self.cy
        return dx * dx + dy * dy <= self.r * self.r


@dataclass(frozen=True, slots=True)
class PolygonArea:
    """A simple polygon given by its corners in order, in mm: a rectangle turned by an angle,
    or a band along the course's line. Inside by the even-odd rule (a ray from the point crosses
    its edges an odd number of times); on an edge, a point may count either way."""

    points: tuple[tuple[float, float], ...]

    def __post_init__(self) -> None:
        if len(self.points) < 3:
            raise ValueError(f"a polygon needs 3 corners or more, not {len(self.points)}")

    def contains(self, x: float, y: float) -> bool:
        inside = False
        px, py = self.points[-1]
        for qx, qy in self.points:
            if (qy > y) != (py > y) and x < px + (y - py) * (qx - px) / (qy - py):
                inside = not inside
            px, py = qx, qy
        return inside

    def bounds(self) -> tuple[float, float, float, float]:
        """(x min, y min, x max, y max) of its corners."""
        xs = [p[0] for p in self.points]
        ys = [p[1] for p in self.points]
        return min(xs), min(ys), max(xs), max(ys)


Area = RectArea | CircleArea | PolygonArea


def turned_rect(a: RectArea, angle_deg: float) -> PolygonArea:
    """The rectangle turned by ``angle_deg`` (counter-clockwise) about its centre."""
    cx, cy = (a.x1 + a.x2) / 2, (a.y1 + a.y2) / 2
    c, s = math.cos(math.radians(angle_deg)), math.sin(math.radians(angle_deg))
    corners = ((a.x1, a.y1), (a.x2, a.y1), (a.x2, a.y2), (a.x1, a.y2))
    return PolygonArea(tuple((cx + (x - cx) * c - (y - cy) * s, cy + (x - cx) * s + (y - cy) * c)
                             for x, y in corners))


def area_within(inner: Area, outer: Area) -> bool:
    """True when every point of ``inner`` lies in ``outer`` (edges and rims count as inside).

    Rectangles and discs are convex, so a rectangle (or a polygon) lies in one exactly when its
    corners do; a disc lies in a rectangle when its extreme points along both axes do, and in
    another disc when the distance between the centres plus its radius is at most the other
    radius. Within a polygon nothing is claimed (False): a band along the line need not be
    convex, and a disc's rim is not its corners.
    """
    if isinstance(outer, PolygonArea):
        return False
    if isinstance(inner, PolygonArea):
        return all(outer.contains(x, y) for x, y in inner.points)
    if isinstance(inner, RectArea):
        return all(outer.contains(x, y) for x in (inner.x1, inner.x2) for y in (inner.y1, inner.y2))
    if isinstance(outer, RectArea):
        return min(outer.x1, outer.x2) <= inner.cx - inner.r and \
            inner.cx + inner.r <= max(outer.x1, outer.x2) and \
            min(outer.y1, outer.y2) <= inner.cy - inner.r and \
            inner.cy + inner.r <= max(outer.y1, outer.y2)
    slack = outer.r - inner.r
    dx = inner.cx - outer.cx
    dy = inner.cy - outer.cy
    return slack >= 0 and dx * dx + dy * dy <= slack * slack
