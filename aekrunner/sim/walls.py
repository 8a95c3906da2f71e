"""The static walls of a map for the physics: partitions of a layout, gates' posts, garage walls,
field edges."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .maps import CourseMap

GATE_POST_HEIGHT_MM = 150.0   # the height of a gate's posts, for the physics and the sonar


@dataclass(frozen=True, slots=True)
class Wall:
    """A straight static wall for the physics: centre line a-b, thickness and height, mm."""

    a: tuple[float, float]
    b: tuple[float, float]
    thickness_mm: float
    height_mm: float
    kind: str   # "partition", "gate" (a gate's post), "garage" or "edge"
    name: str


def walls(cmap: CourseMap, layout: int | str | None = None, *, partitions: bool = True) -> tuple[Wall, ...]:
    """Static walls: the partitions of `layout` (index or name; None for the map's default), the
    gates' posts (each a stub as thick as the post: a round post), the garage walls (just outside
    the garage's clear inside), and the field edges (inner face on the edge of the field)."""
    out: list[Wall] = []
    p = cmap.partitions
    if p is not None and partitions:
        slots = {s.name: s for s in p.positions}
        for name in p.layout(layout).present:
            a, b = p.ends(slots[name])
            out.append(Wall(a, b, p.thickness_mm, p.height_mm, "partition", name))
    for ob in cmap.obstacles:
        if ob.kind == "gate":
            out += [Wall(a, b, ob.post_mm, GATE_POST_HEIGHT_MM, "gate", f"{ob.name} {which} post")
                    for which, (a, b) in zip(("left", "right"), ob.post_segments())]
    for side, c in cmap.courses.items():
        if (g := c.garage) is None:
            continue
        t, (x0, y0), (x1, y1) = g.wall_thickness_mm / 2, g.min, g.max
        edges = {"-y": ((x0 - 2 * t, y0 - t), (x1 + 2 * t, y0 - t)),
                 "+y": ((x0 - 2 * t, y1 + t), (x1 + 2 * t, y1 + t)),
                 "-x": ((x0 - t, y0), (x0 - t, y1)), "+x": ((x1 + t, y0), (x1 + t, y1))}
        out += [Wall(a, b, 2 * t, g.wall_height_mm, "garage", f"{side} garage {k}")
                for k, (a, b) in edges.items() if k != g.open]
    w, h, t = cmap.field.width_mm, cmap.field.height_mm, 10.0
    corners = [(-t, -t), (w + t, -t), (w + t, h + t), (-t, h + t)]
    out += [Wall(corners[i], corners[(i + 1) % 4], 2 * t, 50.0, "edge", f"field {n}")
            for i, n in enumerate(("bottom", "right", "top", "left"))]
    return tuple(out)
