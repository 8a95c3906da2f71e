"""Small plane-geometry helpers shared by end conditions and coordinate corrections.

Areas (the plan's `RectArea`, `CircleArea` and `PolygonArea`) answer one question, `contains(x, y)`, on the
self-estimated position (mm). Angles are in degrees; `wrap180` maps any angle into [-180, 180).
"""

from __future__ import annotations

import math
from typing import Protocol

from ..field import CircleArea, PolygonArea, RectArea


def wrap180(angle_deg: float) -> float:
    """Return the equivalent angle in [-180, 180)."""
    return angle_deg - 360.0 * math.floor((angle_deg + 180.0) / 360.0)


class Area(Protocol):
    """A region of the field, tested on estimated coordinates (the plan's RectArea and CircleArea)."""

    def contains(self, x: float, y: float) -> bool: ...


class Region:
    """A plan area as the per-tick code tests it: its bounds held in this compiled class's own
    fields, so that an `area` condition or an armed correction costs no call into the plan's
    (plain Python) dataclasses on every tick. Same tests, same floats as `RectArea.contains` and
    `CircleArea.contains` (tests/runtime/test_geometry.py checks it)."""

    __slots__ = ("a", "b", "c", "circle", "d", "xs", "ys")

    def __init__(self, area: RectArea | CircleArea | PolygonArea) -> None:
        self.circle: bool = isinstance(area, CircleArea)
        self.a: float
        self.b: float
        self.c: float
        self.d: float
        self.xs: list[float] = []  # a polygon's corners; empty for a rectangle or a disc
        self.ys: list[float] = []
        if isinstance(area, CircleArea):
            self.a, self.b, self.c, self.d = area.cx, area.cy, area.r * area.r, 0.0
        elif isinstance(area, PolygonArea):
            self.xs = [p[0] for p in area.points]
            self.ys = [p[1] for p in area.points]
            self.a, self.c, self.b, self.d = area.bounds()
        else:
            self.a, self.b = min(area.x1, area.x2), max(area.x1, area.x2)
            self.c, self.d = min(area.y1, area.y2), max(area.y1, area.y2)

    def contains(self, x: float, y: float) -> bool:
        if self.circle:
            dx = x - self.a
            dy = y - self.b
            return dx * dx + dy * dy <= self.c
        if not (self.a <= x <= self.b and self.c <= y <= self.d):
            return False
        if not self.xs:
            return True
        xs, ys = self.xs, self.ys  # PolygonArea.contains, the same floats
        inside = False
        n = len(xs)
        px, py = xs[n - 1], ys[n - 1]
        for i in range(n):
            qx, qy = xs[i], ys[i]
            if (qy > y) != (py > y) and x < px + (y - py) * (qx - px) / (qy - py):
                inside = not inside
            px, py = qx, qy
        return inside
