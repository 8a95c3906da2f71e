"""What is under a point of the field: the obstacle there, its surface height and inclination.

The bare height functions live in `heights` (compiled: the physics asks for dozens a step); this
module wraps them in Terrain records for CourseMap.terrain_at and the tests.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from .heights import seesaw_height, slope_height, stairs_height

if TYPE_CHECKING:
    from .maps import CourseMap


@dataclass(frozen=True, slots=True)
class Terrain:
    """What is under a point: the obstacle's name and kind (None on the floor), the height of its
    surface, and its inclination `pitch_deg` along `axis_deg` (positive: rising that way)."""

    obstacle: str | None = None
    kind: str | None = None
    height_mm: float = 0.0
    pitch_deg: float = 0.0
    axis_deg: float = 0.0

    def incline_deg(self, heading_deg: float) -> float:
        """The inclination met by a robot driving at `heading_deg` (positive: uphill)."""
        g = math.tan(math.radians(self.pitch_deg)) * math.cos(math.radians(heading_deg - self.axis_deg))
        return math.degrees(math.atan(g))


FLAT = Terrain()



def _slope(ob, u: float, v: float, tilt: float | None) -> Terrain | None:
    h = slope_height(ob)(u, v, tilt)
    if h is None:
        return None
    p = ob.angle_deg if u < ob.ramp_mm else (0.0 if u <= ob.ramp_mm + ob.top_mm else -ob.angle_deg)
    return Terrain(ob.name, ob.kind, h, p, ob.heading_deg % 360.0)


def _seesaw(ob, u: float, v: float, tilt: float | None) -> Terrain | None:
    h = seesaw_height(ob)(u, v, tilt)
    if h is None:
        return None
    return Terrain(ob.name, ob.kind, h, ob.tip_deg if tilt is None else tilt, ob.heading_deg % 360.0)


def _stairs(ob, u: float, v: float, tilt: float | None) -> Terrain | None:
    h = stairs_height(ob)(u, v, tilt)
    return None if h is None else Terrain(ob.name, ob.kind, h, 0.0, ob.heading_deg % 360.0)


# obstacle kind -> its surface as a Terrain (height and inclination), for `terrain_at`
TERRAIN = {"slope": _slope, "seesaw": _seesaw, "stairs": _stairs}


def terrain_at(cmap: CourseMap, x: float, y: float,
               seesaw_tilt_deg: dict[str, float] | None = None) -> Terrain:
    """The obstacle under (x, y) with its surface height and inclination; FLAT on the bare floor.
    `seesaw_tilt_deg` gives the seesaws' current tilt by name; the default is the rest position,
    rising by +tip_deg along the seesaw's heading."""
    tilts = seesaw_tilt_deg or {}
    for ob in cmap.obstacles:
        if ob.kind == "mystery_circle":  # flat
            continue
        if ob.kind == "gate":  # its posts are walls
            continue
        surface = TERRAIN[ob.kind]
        (ox, oy), *_ = ob.box()
        c, s = math.cos(math.radians(ob.heading_deg)), math.sin(math.radians(ob.heading_deg))
        t = surface(ob, (x - ox) * c + (y - oy) * s, (y - oy) * c - (x - ox) * s, tilts.get(ob.name))
        if t is not None:
            return t
    return FLAT
