"""The floor under the light sensor: the map rendered to a reflectance raster, read by the spot.

The floor is a reflectance raster: uint8, 0..255 for reflectance 0..1, `MM_PER_PX` = 2 mm per
pixel, row 0 along the field's bottom edge (y = 0) and column 0 along x = 0. The lines and the
mystery ring are anti-aliased: a pixel takes the share of paint given by a one-pixel ramp on its
exact distance to the line's centre, so an edge falls where it is to a fraction of a pixel. A
summed-area table makes the average over the sensor's spot O(1) at any position, however small the
spot (`spot` tabulates it for the simulated sensor). Rasters are cached per process and on disk,
keyed by the map's digest and RASTER_VERSION.

A map with colours (a `floor.mat`, `[[areas]]`) is rendered as three channel images, red, green
and blue, each a reflectance raster like the one above (`floor_rgb_raster`: what a colour
sensor's three photodiodes see); its one reflectance raster (`floor_raster`) is then the mean of
the three, pixel by pixel: the reflection a colour sensor reads under its white LEDs. A map
without them keeps the white floor's rendering, unchanged.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .maps import Arc, BandArea, CircleArea, CourseMap, PolygonArea, RectArea, Straight
from .rastercache import CacheStats, cache_dir, read_npz, register_memory_cache, write_npz

RASTER_VERSION = 1
MM_PER_PX = 2.0
DEFAULT_SPOT_MM = 8.0   # diameter of the light sensor's spot on the floor: typical, not measured
SQUARE_PER_DIAMETER = math.sqrt(math.pi) / 2   # a square this wide per mm of diameter has the disc's area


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
    c0 = max(int((pts[:, 0].min() - pad) // px), 0)
    c1 = min(int(math.ceil((pts[:, 0].max() + pad) / px)), cols)
    r0 = max(int((pts[:, 1].min() - pad) // px), 0)
    r1 = min(int(math.ceil((pts[:, 1].max() + pad) / px)), rows)
    X = ((np.arange(c0, c1) + 0.5) * px)[None, :]
    Y = ((np.arange(r0, r1) + 0.5) * px)[:, None]
    return (slice(r0, r1), slice(c0, c1)), X, Y


def _line_distance(segments, shape: tuple[int, int], px: float, reach: float) -> np.ndarray:
    """The distance of each pixel centre to the nearest of `segments`, computed where it is
    within `reach` (inf beyond)."""
    dist = np.full(shape, np.inf, dtype=np.float64)
    for seg in segments:
        pts = np.array([seg.point(seg.length * k / 32) for k in range(33)])
        if isinstance(seg, Arc):   # the chord points miss the arc's bulge by at most R(1 - cos(sweep/64))
            pad_arc = seg.radius_mm * (1 - math.cos(math.radians(abs(seg.sweep_deg) / 64)))
        else:
            pad_arc = 0.0
        win, X, Y = _window(shape, px, pts, reach + pad_arc)
        np.minimum(dist[win], _segment_distance(seg, X, Y), out=dist[win])
    return dist


def _lines(cmap: CourseMap) -> list[Straight | Arc]:
    """The segments painted black: both lines and the mystery circles' rings."""
    segments: list[Straight | Arc] = [seg for c in cmap.courses.values() for seg in c.segments]
    segments += [Arc(kind="arc", center=ob.center, radius_mm=ob.radius_mm, start_deg=0.0, sweep_deg=360.0)
                 for ob in cmap.obstacles if ob.kind == "mystery_circle" and ob.ring]
    return segments


def _marker_share(mk, shape: tuple[int, int], px: float):
    """The window of a gray marker and the share of each of its pixels that the marker covers."""
    h = math.radians(mk.heading_deg)
    c, s = math.cos(h), math.sin(h)
    win, X, Y = _window(shape, px, np.array(mk.corners()), 2 * px)
    u = (X - mk.center[0]) * c + (Y - mk.center[1]) * s
    v = (Y - mk.center[1]) * c - (X - mk.center[0]) * s
    box = np.maximum(np.abs(u) - mk.length_mm / 2, np.abs(v) - mk.width_mm / 2)
    return win, np.clip(0.5 - box / px, 0.0, 1.0)


def render_floor(cmap: CourseMap, mm_per_px: float = MM_PER_PX) -> np.ndarray:
    """The floor's reflectance as uint8 (255 = reflectance 1): white floor, black lines and
    mystery ring, gray markers painted over the line. A map with colours: the mean of its three
    channels (`render_floor_rgb`), rounded."""
    px = float(mm_per_px)
    if cmap.coloured:
        return _mono(_render_rgb(cmap, px))
    shape = (math.ceil(cmap.field.height_mm / px), math.ceil(cmap.field.width_mm / px))
    half = cmap.line.width_mm / 2
    dist = _line_distance(_lines(cmap), shape, px, half + 2 * px)
    f = cmap.floor
    refl = f.white + (f.black - f.white) * np.clip((half - dist) / px + 0.5, 0.0, 1.0)
    for mk in cmap.markers:
        win, share = _marker_share(mk, shape, px)
        refl[win] += (f.gray - refl[win]) * share
    return np.rint(refl * 255.0).astype(np.uint8)


def render_floor_rgb(cmap: CourseMap, mm_per_px: float = MM_PER_PX) -> np.ndarray:
    """The floor's red, green and blue reflectance as uint8, shape (3, rows, cols), painted in
    order: the mat, the areas under the lines, the lines (and mystery rings), the areas over
    them, the gray markers. Every edge is anti-aliased by the lines' one-pixel ramp."""
    return _channels(_render_rgb(cmap, float(mm_per_px)))


def _channels(rgb: np.ndarray) -> np.ndarray:
    return np.rint(rgb * 255.0).astype(np.uint8)


def _mono(rgb: np.ndarray) -> np.ndarray:
    """The reflection under white light: the mean of the three channels' reflectance."""
    return np.rint((rgb[0] + rgb[1] + rgb[2]) / 3.0 * 255.0).astype(np.uint8)


def _area_share(cmap: CourseMap, area, shape: tuple[int, int], px: float):
    """The window of an area and the share of each of its pixels that the paint covers: the
    one-pixel ramp on the pixel centre's signed distance to the area's edge."""
    if isinstance(area, BandArea):
        segments = cmap.line_of(area.course).segments
        half = area.width_mm / 2
        dist = _line_distance(segments, shape, px, half + 2 * px)
        rows = np.nonzero(np.isfinite(dist).any(axis=1))[0]
        cols = np.nonzero(np.isfinite(dist).any(axis=0))[0]
        win = (slice(int(rows[0]), int(rows[-1]) + 1), slice(int(cols[0]), int(cols[-1]) + 1))
        return win, np.clip((half - dist[win]) / px + 0.5, 0.0, 1.0)
    win, X, Y = _window(shape, px, np.array(area.outline()), 2 * px)
    if isinstance(area, CircleArea):
        signed = np.hypot(X - area.center[0], Y - area.center[1]) - area.radius_mm
    elif isinstance(area, RectArea):
        (x0, y0), (x1, y1) = area.min, area.max
        signed = np.maximum(np.maximum(x0 - X, X - x1), np.maximum(y0 - Y, Y - y1))
    else:
        assert isinstance(area, PolygonArea)
        signed = _polygon_signed(np.array(area.points, dtype=float), X, Y)
    return win, np.clip(0.5 - signed / px, 0.0, 1.0)


def _polygon_signed(pts: np.ndarray, X: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """Signed distance of pixel centres to a polygon's outline: negative inside (even-odd)."""
    dist = np.full(np.broadcast_shapes(X.shape, Y.shape), np.inf)
    inside = np.zeros(dist.shape, dtype=bool)
    for (x0, y0), (x1, y1) in zip(pts, np.roll(pts, -1, axis=0)):
        dx, dy = x1 - x0, y1 - y0
        L2 = dx * dx + dy * dy
        t = np.clip(((X - x0) * dx + (Y - y0) * dy) / L2, 0.0, 1.0) if L2 > 0 else np.zeros_like(dist)
        np.minimum(dist, np.hypot(X - (x0 + t * dx), Y - (y0 + t * dy)), out=dist)
        if y0 != y1:
            crosses = (min(y0, y1) <= Y) & (max(y0, y1) > Y)
            at = x0 + (Y - y0) * dx / dy
            inside ^= crosses & (at > X)
    return np.where(inside, -dist, dist)


def _render_rgb(cmap: CourseMap, px: float) -> np.ndarray:
    """The three channels' reflectance, float, shape (3, rows, cols)."""
    shape = (math.ceil(cmap.field.height_mm / px), math.ceil(cmap.field.width_mm / px))
    f = cmap.floor
    rgb = np.empty((3, *shape), dtype=np.float64)
    for k, v in enumerate(cmap.mat_rgb()):
        rgb[k] = v

    def paint(win, share, colour) -> None:
        for k, v in enumerate(colour):
            rgb[k][win] += (v - rgb[k][win]) * share

    from .maps import colour_rgb

    for area in (a for a in cmap.areas if not a.over_line):
        win, cover = _area_share(cmap, area, shape, px)
        paint(win, cover, colour_rgb(area.colour))
    half = cmap.line.width_mm / 2
    dist = _line_distance(_lines(cmap), shape, px, half + 2 * px)
    share = np.clip((half - dist) / px + 0.5, 0.0, 1.0)
    rgb += (f.black - rgb) * share
    for area in (a for a in cmap.areas if a.over_line):
        win, cover = _area_share(cmap, area, shape, px)
        paint(win, cover, colour_rgb(area.colour))
    for mk in cmap.markers:
        win, cover = _marker_share(mk, shape, px)
        paint(win, cover, (f.gray,) * 3)
    return rgb


class FloorRaster:
    """The floor's reflectance, read as the light sensor reads it: `sample` averages over the
    spot (an axis-aligned square with the area of a disc of `spot_mm` diameter)."""

    def __init__(self, image: np.ndarray, mm_per_px: float, digest: str, outside: float = 1.0,
                 coloured: bool = False) -> None:
        self.image = image
        self.coloured = coloured   # a raster of a map with colours: its floor is no single white
        self.image.flags.writeable = False
        self.mm_per_px = float(mm_per_px)
        self.digest = digest
        self.outside = outside   # what a spot wholly off the field reads
        rows, cols = image.shape
        dtype = np.int32 if 255 * image.size < 2**31 else np.int64
        self.sat = np.zeros((rows + 1, cols + 1), dtype=dtype)
        np.cumsum(np.cumsum(image, axis=0, dtype=dtype), axis=1, out=self.sat[1:, 1:])
        # Python ints, faster than ndarray.item. The ignore: numpy's stubs declare ndarray's
        # __buffer__ for Python 3.12+ only, but every ndarray exports the buffer protocol.
        self._flat = memoryview(self.sat.reshape(-1))  # type: ignore[arg-type]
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


STATS = CacheStats()
_MEMORY: dict[tuple[str, float], FloorRaster] = {}
_RGB_MEMORY: dict[tuple[str, float], tuple[FloorRaster, FloorRaster, FloorRaster]] = {}
register_memory_cache(_MEMORY)
register_memory_cache(_RGB_MEMORY)
CHANNELS = ("r", "g", "b")


def cache_path(cmap: CourseMap, mm_per_px: float = MM_PER_PX, directory: Path | None = None,
               kind: str = "floor") -> Path:
    """The disk cache file of the map's raster: `kind` "floor" (reflectance) or "floor-rgb"."""
    return (directory or cache_dir()) / f"{kind}-v{RASTER_VERSION}-{mm_per_px:g}mm-{cmap.digest()}.npz"


def _read(path: Path, digest: str, px: float, shape: tuple[int, ...]) -> np.ndarray | None:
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


def _shape(cmap: CourseMap, px: float) -> tuple[int, int]:
    return math.ceil(cmap.field.height_mm / px), math.ceil(cmap.field.width_mm / px)


def floor_raster(cmap: CourseMap, mm_per_px: float = MM_PER_PX, *, disk: bool = True,
                 directory: Path | None = None) -> FloorRaster:
    """The map's floor raster: from memory, else from the disk cache, else rendered (and saved).
    Rendering a map with colours fills the channel rasters' caches too (`floor_rgb_raster`)."""
    px = float(mm_per_px)
    key = (cmap.digest(), px)
    if key in _MEMORY:
        STATS.memory_hits += 1
        return _MEMORY[key]
    path = cache_path(cmap, px, directory) if disk else None
    image = _read(path, key[0], px, _shape(cmap, px)) if path else None
    if image is not None:
        STATS.disk_hits += 1
    elif cmap.coloured:
        image = _render_both(cmap, px, disk=disk, directory=directory)
    else:
        image = render_floor(cmap, px)
        STATS.renders += 1
        if path:
            _write(path, image, key[0], px)
    return _keep(cmap, image, px)


def _keep(cmap: CourseMap, image: np.ndarray, px: float) -> FloorRaster:
    """The reflectance raster of `image`, kept in memory."""
    digest = cmap.digest()
    if cmap.coloured:
        raster = FloorRaster(image, px, digest, outside=sum(cmap.mat_rgb()) / 3.0, coloured=True)
    else:
        raster = FloorRaster(image, px, digest, outside=cmap.floor.white)
    _MEMORY[(digest, px)] = raster
    return raster


def _render_both(cmap: CourseMap, px: float, *, disk: bool, directory: Path | None) -> np.ndarray:
    """Renders a map with colours once: its channel rasters go to their caches, and its
    reflectance image (saved too) is returned (and kept in memory, when the channels were asked
    for)."""
    rgb = _render_rgb(cmap, px)
    STATS.renders += 1
    image, channels = _mono(rgb), _channels(rgb)
    digest = cmap.digest()
    if disk:
        _write(cache_path(cmap, px, directory), image, digest, px)
        _write(cache_path(cmap, px, directory, "floor-rgb"), channels, digest, px)
    _RGB_MEMORY[(digest, px)] = _rgb_rasters(cmap, channels, px)
    return image


def _rgb_rasters(cmap: CourseMap, channels: np.ndarray, px: float):
    digest = cmap.digest()
    return tuple(FloorRaster(channels[k], px, f"{digest}-{name}", outside=v, coloured=True)
                 for k, (name, v) in enumerate(zip(CHANNELS, cmap.mat_rgb())))


def floor_rgb_raster(cmap: CourseMap, mm_per_px: float = MM_PER_PX, *, disk: bool = True,
                     directory: Path | None = None) -> tuple[FloorRaster, FloorRaster, FloorRaster]:
    """The map's red, green and blue rasters (each like `floor_raster`'s, its digest the map's
    with `-r`, `-g`, `-b`), cached in memory and on disk like it. A map without colours has
    three equal channels, its reflectance raster's image."""
    px = float(mm_per_px)
    key = (cmap.digest(), px)
    if key in _RGB_MEMORY:
        STATS.memory_hits += 1
        return _RGB_MEMORY[key]
    if not cmap.coloured:
        mono = floor_raster(cmap, px, disk=disk, directory=directory)
        rasters = tuple(FloorRaster(mono.image, px, f"{key[0]}-{name}", outside=cmap.floor.white)
                        for name in CHANNELS)
        _RGB_MEMORY[key] = rasters  # type: ignore[assignment]
        return _RGB_MEMORY[key]
    path = cache_path(cmap, px, directory, "floor-rgb") if disk else None
    channels = _read(path, key[0], px, (3, *_shape(cmap, px))) if path else None
    if channels is None:
        image = _render_both(cmap, px, disk=disk, directory=directory)
        if key not in _MEMORY:
            _keep(cmap, image, px)
        return _RGB_MEMORY[key]
    STATS.disk_hits += 1
    _RGB_MEMORY[key] = _rgb_rasters(cmap, channels, px)
    return _RGB_MEMORY[key]
