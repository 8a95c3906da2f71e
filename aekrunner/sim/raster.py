"""The map as the simulated robot meets it: the floor under the light sensor, the obstacles under
the wheels, the walls for the physics, and a picture of it all.

The floor is a reflectance raster: uint8, 0..255 for reflectance 0..1, `MM_PER_PX` = 2 mm per
pixel, row 0 along the field's bottom edge (y = 0) and column 0 along x = 0. The lines and the
mystery ring are anti-aliased: a pixel takes the share of paint given by a one-pixel ramp on its
exact distance to the line's centre, so an edge falls where it is to a fraction of a pixel. A
summed-area table makes the average over the sensor's spot O(1) at any position, however small the
spot (`spot` tabulates it for the simulated sensor). Rasters are cached per process and on disk,
keyed by the map's digest and RASTER_VERSION.
"""

from __future__ import annotations

import math
import os
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .heights import seesaw_height, slope_height, stairs_height
from .maps import Arc, CourseMap, Straight

RASTER_VERSION = 1
MM_PER_PX = 2.0
DEFAULT_SPOT_MM = 8.0   # diameter of the light sensor's spot on the floor: typical, not measured
SQUARE_PER_DIAMETER = math.sqrt(math.pi) / 2   # a square this wide per mm of diameter has the disc's area


# ---- lines, terrain and walls -------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class LinePoint:
    """The point of a line nearest to a query point."""

    side: str
    s_mm: float          # distance along the line from the start of its first segment
    x_mm: float
    y_mm: float
    heading_deg: float   # direction of travel there
    distance_mm: float   # from the query point


@dataclass(frozen=True)
class Polyline:
    """A line sampled along its length: x, y, distance along it, direction of travel (degrees).
    On a closed line the last point repeats the first, at s = the lap length."""

    side: str
    x: np.ndarray
    y: np.ndarray
    s: np.ndarray
    heading_deg: np.ndarray
    closed: bool

    @property
    def length_mm(self) -> float:
        return float(self.s[-1])

    @property
    def points(self) -> np.ndarray:
        return np.column_stack((self.x, self.y))


_POLYLINES: dict[tuple[str, str, float], Polyline] = {}


def polyline(cmap: CourseMap, side: str, step_mm: float = 5.0) -> Polyline:
    """The `side` line sampled about every `step_mm`; cached per map digest."""
    key = (cmap.digest(), side, float(step_mm))
    if key not in _POLYLINES:
        c = cmap.line_of(side)
        a = np.array(c.samples(step_mm), dtype=float)
        a.flags.writeable = False
        _POLYLINES[key] = Polyline(side, a[:, 1], a[:, 2], a[:, 0], a[:, 3], c.closed)
    return _POLYLINES[key]


def nearest_on_line(cmap: CourseMap, x: float, y: float, side: str | None = None) -> LinePoint:
    """The exact nearest point of the `side` line (of either line when None) to (x, y)."""
    found = []
    for name in [side] if side else list(cmap.courses):
        c = cmap.line_of(name)
        found.append((*c.nearest(x, y), name, c))
    s, d, name, c = min(found, key=lambda f: f[1])
    return LinePoint(name, s, *c.at(s), d)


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


# the bare height functions live in `heights` (compiled: the physics asks for dozens a step)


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


def terrain_at(cmap: CourseMap, x: float, y: float, seesaw_tilt_deg: dict[str, float] | None = None) -> Terrain:
    """The obstacle under (x, y) with its surface height and inclination; FLAT on the bare floor.
    `seesaw_tilt_deg` gives the seesaws' current tilt by name; the default is the rest position,
    rising by +tip_deg along the seesaw's heading."""
    tilts = seesaw_tilt_deg or {}
    for ob in cmap.obstacles:
        surface = TERRAIN.get(ob.kind)
        if surface is None:
            continue
        (ox, oy), *_ = ob.box()
        c, s = math.cos(math.radians(ob.heading_deg)), math.sin(math.radians(ob.heading_deg))
        t = surface(ob, (x - ox) * c + (y - oy) * s, (y - oy) * c - (x - ox) * s, tilts.get(ob.name))
        if t is not None:
            return t
    return FLAT


@dataclass(frozen=True, slots=True)
class Wall:
    """A straight static wall for the physics: centre line a-b, thickness and height, mm."""

    a: tuple[float, float]
    b: tuple[float, float]
    thickness_mm: float
    height_mm: float
    kind: str   # "partition", "garage" or "edge"
    name: str


def walls(cmap: CourseMap, layout: int | str | None = None, *, partitions: bool = True) -> tuple[Wall, ...]:
    """Static walls: the partitions of `layout` (index or name; None for the map's default), the
    garage walls (just outside the garage's clear inside), and the field edges (inner face on the
    edge of the field)."""
    out: list[Wall] = []
    p = cmap.partitions
    if p is not None and partitions:
        slots = {s.name: s for s in p.positions}
        for name in p.layout(layout).present:
            (cx, cy), h = slots[name].center, math.radians(slots[name].heading_deg)
            dx, dy = p.length_mm / 2 * math.cos(h), p.length_mm / 2 * math.sin(h)
            out.append(Wall((cx - dx, cy - dy), (cx + dx, cy + dy), p.thickness_mm, p.height_mm,
                            "partition", name))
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


# ---- rendering the floor ----------------------------------------------------------------------


def _segment_distance(seg: Straight | Arc, X: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """Exact distance from pixel centres (X a row, Y a column: they broadcast) to a segment."""
    if isinstance(seg, Straight):
        (x0, y0), (x1, y1) = seg.start, seg.end
        dx, dy = x1 - x0, y1 - y0
        t = np.clip(((X - x0) * dx + (Y - y0) * dy) / (dx * dx + dy * dy), 0.0, 1.0)
        return np.hypot(X - (x0 + t * dx), Y - (y0 + t * dy))
    DX, DY = X - seg.center[0], Y - seg.center[1]
    d = np.abs(np.hypot(DX, DY) - seg.radius_mm)
    phi = np.degrees(np.arctan2(DY, DX))
    rel = (phi - seg.start_deg if seg.sweep_deg > 0 else seg.start_deg - phi) % 360.0
    on = rel <= abs(seg.sweep_deg) + 1e-9
    if not on.all():
        (ax, ay), (bx, by) = seg.point(0.0), seg.point(seg.length)
        d = np.where(on, d, np.minimum(np.hypot(X - ax, Y - ay), np.hypot(X - bx, Y - by)))
    return d


def _window(shape: tuple[int, int], px: float, pts: np.ndarray, pad: float):
    """The pixel block around `pts` (mm) grown by `pad`, with its pixel-centre coordinates."""
    rows, cols = shape
    c0, c1 = max(int((pts[:, 0].min() - pad) // px), 0), min(int(math.ceil((pts[:, 0].max() + pad) / px)), cols)
    r0, r1 = max(int((pts[:, 1].min() - pad) // px), 0), min(int(math.ceil((pts[:, 1].max() + pad) / px)), rows)
    X = ((np.arange(c0, c1) + 0.5) * px)[None, :]
    Y = ((np.arange(r0, r1) + 0.5) * px)[:, None]
    return (slice(r0, r1), slice(c0, c1)), X, Y


def render_floor(cmap: CourseMap, mm_per_px: float = MM_PER_PX) -> np.ndarray:
    """The floor's reflectance as uint8 (255 = reflectance 1): white floor, black lines and
    mystery ring, gray markers painted over the line."""
    px = float(mm_per_px)
    shape = (math.ceil(cmap.field.height_mm / px), math.ceil(cmap.field.width_mm / px))
    half = cmap.line.width_mm / 2
    dist = np.full(shape, np.inf, dtype=np.float64)
    segments = [seg for c in cmap.courses.values() for seg in c.segments]
    segments += [Arc(kind="arc", center=ob.center, radius_mm=ob.radius_mm, start_deg=0.0, sweep_deg=360.0)
                 for ob in cmap.obstacles if ob.kind == "mystery_circle" and ob.ring]
    for seg in segments:
        pts = np.array([seg.point(seg.length * k / 32) for k in range(33)])
        if isinstance(seg, Arc):   # the chord points miss the arc's bulge by at most R(1 - cos(sweep/64))
            pad_arc = seg.radius_mm * (1 - math.cos(math.radians(abs(seg.sweep_deg) / 64)))
        else:
            pad_arc = 0.0
        win, X, Y = _window(shape, px, pts, half + 2 * px + pad_arc)
        np.minimum(dist[win], _segment_distance(seg, X, Y), out=dist[win])
    f = cmap.floor
    refl = f.white + (f.black - f.white) * np.clip((half - dist) / px + 0.5, 0.0, 1.0)
    for mk in cmap.markers:
        h = math.radians(mk.heading_deg)
        c, s = math.cos(h), math.sin(h)
        hl, hw = mk.length_mm / 2, mk.width_mm / 2
        corners = np.array([(mk.center[0] + u * c - v * s, mk.center[1] + u * s + v * c)
                            for u in (-hl, hl) for v in (-hw, hw)])
        win, X, Y = _window(shape, px, corners, 2 * px)
        u, v = (X - mk.center[0]) * c + (Y - mk.center[1]) * s, (Y - mk.center[1]) * c - (X - mk.center[0]) * s
        box = np.maximum(np.abs(u) - mk.length_mm / 2, np.abs(v) - mk.width_mm / 2)
        share = np.clip(0.5 - box / px, 0.0, 1.0)
        refl[win] += (f.gray - refl[win]) * share
    return np.rint(refl * 255.0).astype(np.uint8)


class FloorRaster:
    """The floor's reflectance, read as the light sensor reads it: `sample` averages over the
    spot (an axis-aligned square with the area of a disc of `spot_mm` diameter)."""

    def __init__(self, image: np.ndarray, mm_per_px: float, digest: str, outside: float = 1.0) -> None:
        self.image = image
        self.image.flags.writeable = False
        self.mm_per_px = float(mm_per_px)
        self.digest = digest
        self.outside = outside   # what a spot wholly off the field reads
        rows, cols = image.shape
        dtype = np.int32 if 255 * image.size < 2**31 else np.int64
        self.sat = np.zeros((rows + 1, cols + 1), dtype=dtype)
        np.cumsum(np.cumsum(image, axis=0, dtype=dtype), axis=1, out=self.sat[1:, 1:])
        self._flat = memoryview(self.sat.reshape(-1))  # Python ints, faster than ndarray.item
        self._rows, self._cols, self._stride = rows, cols, cols + 1

    @property
    def shape(self) -> tuple[int, int]:
        return self.image.shape

    def reflectance(self, x_mm: float, y_mm: float) -> float:
        """The reflectance of the one pixel under (x, y); `outside` off the field."""
        r, c = int(y_mm // self.mm_per_px), int(x_mm // self.mm_per_px)
        if 0 <= r < self.shape[0] and 0 <= c < self.shape[1]:
            return float(self.image[r, c]) / 255.0
        return self.outside

    def sample(self, x_mm: float, y_mm: float, spot_mm: float = DEFAULT_SPOT_MM) -> float:
        """The mean reflectance (0..1) over the spot centred on (x, y); the part of the spot off
        the field is left out, and a spot wholly off it reads `outside`."""
        if spot_mm <= 0:
            return self.reflectance(x_mm, y_mm)
        rows, cols = self._rows, self._cols
        px = self.mm_per_px
        a, u, v = spot_mm * SQUARE_PER_DIAMETER / 2 / px, x_mm / px, y_mm / px
        x0, x1, y0, y1 = u - a, u + a, v - a, v + a
        i0, i1, j0, j1 = int(x0), int(x1), int(y0), int(y1)
        if not (x0 > 0.0 and y0 > 0.0 and x1 < cols and y1 < rows):
            # clipped to the field (the common case, wholly inside, skips all of this)
            x0 = u - a if u > a else 0.0
            y0 = v - a if v > a else 0.0
            x1 = u + a if u + a < cols else float(cols)
            y1 = v + a if v + a < rows else float(rows)
            if x1 <= x0 or y1 <= y0:
                return self.outside
            i0, i1, j0, j1 = (min(int(x0), cols - 1), min(int(x1), cols - 1),
                              min(int(y0), rows - 1), min(int(y1), rows - 1))
        # the summed-area table bilinearly interpolated at the four corners (exact for an image
        # constant on each pixel), written out and read through a flat view
        S = self._flat
        f0, f1, g0, g1 = x0 - i0, x1 - i1, y0 - j0, y1 - j1
        w = self._stride
        r0, r1 = j0 * w, j1 * w
        s0, s1 = r0 + w, r1 + w
        a00, a01, a10, a11 = S[r0 + i0], S[r0 + i0 + 1], S[s0 + i0], S[s0 + i0 + 1]
        b00, b01, b10, b11 = S[r0 + i1], S[r0 + i1 + 1], S[s0 + i1], S[s0 + i1 + 1]
        c00, c01, c10, c11 = S[r1 + i0], S[r1 + i0 + 1], S[s1 + i0], S[s1 + i0 + 1]
        d00, d01, d10, d11 = S[r1 + i1], S[r1 + i1 + 1], S[s1 + i1], S[s1 + i1 + 1]
        e0, e1 = 1 - f0, 1 - f1
        F00 = (1 - g0) * (e0 * a00 + f0 * a01) + g0 * (e0 * a10 + f0 * a11)   # F(x0, y0)
        F10 = (1 - g0) * (e1 * b00 + f1 * b01) + g0 * (e1 * b10 + f1 * b11)   # F(x1, y0)
        F01 = (1 - g1) * (e0 * c00 + f0 * c01) + g1 * (e0 * c10 + f0 * c11)   # F(x0, y1)
        F11 = (1 - g1) * (e1 * d00 + f1 * d01) + g1 * (e1 * d10 + f1 * d11)   # F(x1, y1)
        return (F11 - F01 - F10 + F00) / ((x1 - x0) * (y1 - y0) * 255.0)

    def sample_many(self, xs, ys, spot_mm: float = DEFAULT_SPOT_MM) -> np.ndarray:
        """`sample` for arrays of positions (spot_mm > 0), vectorised."""
        rows, cols = self.shape
        px, S = self.mm_per_px, self.sat
        a = spot_mm * SQUARE_PER_DIAMETER / 2 / px
        u, v = np.asarray(xs, dtype=float) / px, np.asarray(ys, dtype=float) / px
        x0, x1 = np.clip(u - a, 0.0, cols), np.clip(u + a, 0.0, cols)
        y0, y1 = np.clip(v - a, 0.0, rows), np.clip(v + a, 0.0, rows)

        def F(x, y):
            i, j = np.minimum(x.astype(int), cols - 1), np.minimum(y.astype(int), rows - 1)
            fx, fy = x - i, y - j
            low = (1 - fx) * S[j, i] + fx * S[j, i + 1]
            return (1 - fy) * low + fy * ((1 - fx) * S[j + 1, i] + fx * S[j + 1, i + 1])

        area = (x1 - x0) * (y1 - y0)
        total = F(x1, y1) - F(x0, y1) - F(x1, y0) + F(x0, y0)
        return np.where(area > 0, total / np.where(area > 0, area, 1.0) / 255.0, self.outside)


# ---- caches -------------------------------------------------------------------------------------


@dataclass
class CacheStats:
    """Counters, so tests and benchmarks can see which cache answered."""

    renders: int = 0
    memory_hits: int = 0
    disk_hits: int = 0
    disk_writes: int = 0
    bad_files: int = 0     # unreadable or stale cache files that were rebuilt


STATS = CacheStats()
_MEMORY: dict[tuple[str, float], FloorRaster] = {}


def cache_dir() -> Path:
    """$XDG_CACHE_HOME/aekrunner, else ~/.cache/aekrunner; a temporary directory when neither
    can be created."""
    base = os.environ.get("XDG_CACHE_HOME", "")
    try:
        root = Path(base) if os.path.isabs(base) else Path.home() / ".cache"
        path = root / "aekrunner"
        path.mkdir(parents=True, exist_ok=True)
        if os.access(path, os.W_OK):
            return path
    except (OSError, RuntimeError):
        pass
    path = Path(tempfile.gettempdir()) / f"aekrunner-{os.getuid() if hasattr(os, 'getuid') else 'cache'}"
    path.mkdir(exist_ok=True)
    return path


def cache_path(cmap: CourseMap, mm_per_px: float = MM_PER_PX, directory: Path | None = None) -> Path:
    return (directory or cache_dir()) / f"floor-v{RASTER_VERSION}-{mm_per_px:g}mm-{cmap.digest()}.npz"


def read_npz(path: Path, stats: CacheStats) -> dict[str, np.ndarray] | None:
    """The arrays of a cache file, or None when it is missing or cannot be read (counted as a bad
    file: it is rebuilt, never a crash)."""
    if not path.exists():
        return None
    try:
        with np.load(path, allow_pickle=False) as z:
            return {name: z[name] for name in z.files}
    except Exception:  # a damaged cache file of any kind
        stats.bad_files += 1
        return None


def write_npz(path: Path, stats: CacheStats, prefix: str, **arrays: np.ndarray) -> None:
    """Save a cache file atomically (readers see the old file or the whole new one); a cache that
    cannot be written only costs the next run a rebuild."""
    tmp = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=prefix, suffix=".tmp")
        with os.fdopen(fd, "wb") as f:
            np.savez_compressed(f, **arrays)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
        stats.disk_writes += 1
    except OSError:
        if tmp is not None and os.path.exists(tmp):
            os.unlink(tmp)


def _read(path: Path, digest: str, px: float, shape: tuple[int, int]) -> np.ndarray | None:
    z = read_npz(path, STATS)
    if z is None:
        return None
    try:
        image = z["image"]
        ok = (str(z["digest"]) == digest and int(z["version"]) == RASTER_VERSION
              and float(z["mm_per_px"]) == px and image.dtype == np.uint8 and image.shape == shape)
    except (KeyError, TypeError, ValueError):
        ok = False
    if not ok:
        STATS.bad_files += 1
        return None
    return image


def _write(path: Path, image: np.ndarray, digest: str, px: float) -> None:
    write_npz(path, STATS, ".floor-", image=image, digest=np.array(digest),
              version=np.array(RASTER_VERSION), mm_per_px=np.array(px))


def floor_raster(cmap: CourseMap, mm_per_px: float = MM_PER_PX, *, disk: bool = True,
                 directory: Path | None = None) -> FloorRaster:
    """The map's floor raster: from memory, else from the disk cache, else rendered (and saved)."""
    px = float(mm_per_px)
    key = (cmap.digest(), px)
    if key in _MEMORY:
        STATS.memory_hits += 1
        return _MEMORY[key]
    shape = (math.ceil(cmap.field.height_mm / px), math.ceil(cmap.field.width_mm / px))
    path = cache_path(cmap, px, directory) if disk else None
    image = _read(path, key[0], px, shape) if path else None
    if image is not None:
        STATS.disk_hits += 1
    else:
        image = render_floor(cmap, px)
        STATS.renders += 1
        if path:
            _write(path, image, key[0], px)
    raster = _MEMORY[key] = FloorRaster(image, px, key[0], outside=cmap.floor.white)
    return raster


def clear_memory_cache() -> None:
    """Forget the rasters, spot tables and polylines held by this process (the disk cache stays)."""
    from .spot import clear_memory_cache as clear_spots

    _MEMORY.clear()
    _POLYLINES.clear()
    clear_spots()


# ---- the picture ----------------------------------------------------------------------------------

COLORS = {"out": "#1f4e9c", "in": "#b8322a"}


def render_png(cmap: CourseMap, path: str | Path, *, layout: int | str | None = None, dpi: int = 110) -> Path:
    """Draw the map to a PNG: both lines with their direction, markers, obstacles, partitions
    (those of `layout` solid, the other candidates dashed), garages, starts and goals, correction
    points with their values, landmarks, and a 100 mm grid. docs/img/etrobo2010.png comes from here."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle, Polygon, Rectangle

    W, H = cmap.field.width_mm, cmap.field.height_mm
    fig = Figure(figsize=(17, 11.4))
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0.04, 0.05, 0.77, 0.9))
    ax.set_xlim(-260, W + 260)
    ax.set_ylim(-260, H + 260)
    ax.set_aspect("equal")
    ax.set_facecolor("#e9e9e9")
    ax.add_patch(Rectangle((0, 0), W, H, facecolor="white", edgecolor="black", lw=1.2, zorder=0))
    ax.set_xticks(np.arange(0, W + 1, 500))
    ax.set_yticks(np.arange(0, H + 1, 500))
    ax.set_xticks(np.arange(0, W + 1, 100), minor=True)
    ax.set_yticks(np.arange(0, H + 1, 100), minor=True)
    ax.grid(which="major", color="#b0b0b0", lw=0.6, zorder=0.5)
    ax.grid(which="minor", color="#e4e4e4", lw=0.4, zorder=0.4)
    ax.tick_params(labelsize=8)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(f"{cmap.title or cmap.name}: field {W:g} x {H:g} mm, line {cmap.line.width_mm:g} mm wide",
                 fontsize=12)
    text = {"fontsize": 7.5, "zorder": 8}
    for side, c in cmap.courses.items():
        pl = polyline(cmap, side, 5.0)
        ax.plot(pl.x, pl.y, color=COLORS[side], lw=2.2, zorder=3,
                label=f"{side.upper()} line, {pl.length_mm / 1000:.2f} m")
        for s in np.arange(600.0, pl.length_mm, 1500.0):
            x0, y0, h = c.at(s)
            ax.annotate("", xy=(x0 + 60 * math.cos(math.radians(h)), y0 + 60 * math.sin(math.radians(h))),
                        xytext=(x0, y0), zorder=4,
                        arrowprops={"arrowstyle": "-|>", "color": COLORS[side], "lw": 1.2,
                                    "mutation_scale": 14})
        st = c.start
        hx, hy = math.cos(math.radians(st.heading_deg)), math.sin(math.radians(st.heading_deg))
        ax.annotate(f"{side.upper()} start", xy=(st.x_mm, st.y_mm),
                    xytext=(st.x_mm - 160 * hy, st.y_mm + 160 * hx),
                    ha="center", va="center", color=COLORS[side], fontweight="bold", fontsize=8, zorder=8,
                    arrowprops={"arrowstyle": "-", "color": COLORS[side], "lw": 0.8})
        ax.plot([st.x_mm], [st.y_mm], marker=(3, 0, st.heading_deg - 90), ms=13, color=COLORS[side], zorder=6)
        if c.goal is not None:
            ax.plot(*c.goal, marker="s", ms=7, mfc="white", mec=COLORS[side], mew=2, zorder=6)
            ax.text(c.goal[0], c.goal[1] - 55, f"{side.upper()} goal", ha="center", va="top",
                    color=COLORS[side], **text)
        if (g := c.garage) is not None:
            ax.add_patch(Rectangle(g.min, g.max[0] - g.min[0], g.max[1] - g.min[1], facecolor="#fff3c4",
                                   edgecolor="none", zorder=1))
            ax.text((g.min[0] + g.max[0]) / 2, (g.min[1] + g.max[1]) / 2, f"{side.upper()}\ngarage",
                    ha="center", va="center", **text)
    for w in walls(cmap, layout):
        if w.kind == "garage":
            ax.plot(*zip(w.a, w.b), color="#7a5c00", lw=2.5, solid_capstyle="butt", zorder=5)
    for mk in cmap.markers:
        h = math.radians(mk.heading_deg)
        c, s = math.cos(h), math.sin(h)
        hl, hw = mk.length_mm / 2, mk.width_mm / 2
        pts = [(mk.center[0] + u * c - v * s, mk.center[1] + u * s + v * c)
               for u, v in ((-hl, -hw), (hl, -hw), (hl, hw), (-hl, hw))]
        ax.add_patch(Polygon(pts, closed=True, facecolor="#9a9a9a", edgecolor="#555555", lw=0.6, zorder=4.5))
    style = {"slope": ("#c9e3c0", "//"), "seesaw": ("#f1c9a5", "xx"), "stairs": ("#d6c7ee", "..")}
    for ob in cmap.obstacles:
        if ob.kind == "mystery_circle":
            ax.add_patch(Circle(ob.center, ob.radius_mm, fill=False, edgecolor="black",
                                lw=1.6 if ob.ring else 0.8, ls="-" if ob.ring else "--", zorder=3))
            ax.text(*ob.center, f"{ob.name}\nr {ob.radius_mm:g}", ha="center", va="center", **text)
            continue
        face, hatch = style[ob.kind]
        ax.add_patch(Polygon(ob.footprint(), closed=True, facecolor=face, edgecolor="#555555", hatch=hatch,
                             lw=0.8, alpha=0.85, zorder=2))
        label = {"slope": lambda o: f"{o.name}\nrise {o.rise_mm:g}, {o.angle_deg:.1f}°",
                 "seesaw": lambda o: f"{o.name}\n{o.length_mm:g} mm, tips {o.tip_deg:g}°",
                 "stairs": lambda o: f"{o.name}\n" + " / ".join(f"{s.height_mm:g}" for s in o.steps) + " mm"}
        cx, cy = np.mean(ob.footprint(), axis=0)
        ax.text(cx, cy, label[ob.kind](ob), ha="center", va="center", **text,
                bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "none", "alpha": 0.75})
    if (p := cmap.partitions) is not None:
        present = set(p.layout(layout).present)
        for slot in p.positions:
            h = math.radians(slot.heading_deg)
            dx, dy = p.length_mm / 2 * math.cos(h), p.length_mm / 2 * math.sin(h)
            ax.plot([slot.center[0] - dx, slot.center[0] + dx], [slot.center[1] - dy, slot.center[1] + dy],
                    color="#333333", solid_capstyle="butt", zorder=5,
                    **({"lw": 4, "ls": "-"} if slot.name in present else {"lw": 1.5, "ls": "--"}))
            ax.text(slot.center[0] + 40 * math.sin(h) + 25, slot.center[1] + 40, slot.name, **text)
    for k in cmap.corrections:
        c = cmap.line_of(k.course)
        s, _ = c.nearest(*k.at)
        h = math.radians(c.at(s)[2])
        side = -1 if k.course == "out" else 1            # OUT labels outside the loop, IN labels inside
        nx, ny = -math.sin(h) * side, math.cos(h) * side
        values = [f"{k.heading_deg:g}°"] if k.heading_deg is not None else []
        values += [f"{a} {v:g}" for a, v in (("x", k.x_mm), ("y", k.y_mm)) if v is not None]
        values += [f"{a} {v:+g}" for a, v in (("x", k.dx_mm), ("y", k.dy_mm), ("heading", k.dheading_deg))
                   if v is not None]
        if k.within.kind == "rect":
            (x0, y0), (x1, y1) = k.within.min, k.within.max
            area = Rectangle((x0, y0), x1 - x0, y1 - y0)
        else:
            area = Circle(k.within.center, k.within.radius_mm)
        area.set(fill=False, ec="#2e8b57", ls=":", lw=1, zorder=6)
        ax.add_patch(area)
        ax.plot(*k.at, "o", ms=5, color="#2e8b57", zorder=7)
        ax.text(k.at[0] + 85 * nx, k.at[1] + 85 * ny, f"{k.name}: " + ", ".join(values),
                ha="left" if nx > 0.3 else "right" if nx < -0.3 else "center",
                va="bottom" if ny > 0.3 else "top" if ny < -0.3 else "center",
                color="#1d6b3f", fontweight="bold", fontsize=8, zorder=8,
                bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.8})
    avoid = np.vstack([polyline(cmap, side, 20.0).points for side in cmap.courses]
                      + [np.array(ob.footprint()) for ob in cmap.obstacles]
                      + [np.array(w.a) + f * (np.array(w.b) - np.array(w.a)) for w in walls(cmap, layout)
                         if w.kind != "edge" for f in np.linspace(0, 1, 9)[:, None]])
    for lm in cmap.landmarks:
        ax.plot(*lm.at, "x", ms=7, mew=2, color="#8b008b", zorder=7)
        _free_text(ax, lm.at, f"{lm.name}\n({lm.at[0]:g}, {lm.at[1]:g})", avoid, color="#8b008b", **text)
    handles = [Rectangle((0, 0), 1, 1, fc="#9a9a9a", ec="#555555"), Rectangle((0, 0), 1, 1, fc="#fff3c4"),
               Rectangle((0, 0), 1, 1, fill=False, ec="#2e8b57", ls=":")]
    labels = ["gray marker", "garage (walls in brown)", "correction point: where its values hold"]
    h0, l0 = ax.get_legend_handles_labels()
    ax.legend(h0 + handles, l0 + labels, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=9,
              frameon=False)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi, bbox_inches="tight", pad_inches=0.15)
    return path


def _free_text(ax, xy, s: str, avoid: np.ndarray, **kw) -> None:
    """Put a label next to `xy` on the first side where it covers none of the `avoid` points."""
    renderer = ax.figure.canvas.get_renderer()
    first = None
    for dx, dy, ha, va in ((45, -40, "left", "top"), (45, 40, "left", "bottom"),
                           (-45, -40, "right", "top"), (-45, 40, "right", "bottom"),
                           (0, -60, "center", "top"), (0, 60, "center", "bottom")):
        label = ax.text(xy[0] + dx, xy[1] + dy, s, ha=ha, va=va, **kw)
        box = label.get_window_extent(renderer).transformed(ax.transData.inverted())
        x, y = avoid[:, 0], avoid[:, 1]
        if not np.any((x >= box.x0) & (x <= box.x1) & (y >= box.y0) & (y <= box.y1)):
            if first is not None:
                first.remove()
            return
        if first is None:
            first = label
        else:
            label.remove()
