"""The light sensor's spot average, tabulated so that a reading costs four lookups, not sixteen.

The spot is a square of side 2a pixels (`FloorRaster.sample`), and the floor image is constant on
each pixel. The mean over the square, as a function of the spot's centre u, then bends only where
u - a or u + a crosses a pixel edge: at u = k - a and u = k + a. Between those lines (and the same
in v) it is exactly bilinear. So the mean is computed once on the nodes of that grid, two nodes per
pixel and axis, and a reading interpolates bilinearly between the four nodes around it: the same
value as the summed-area table gives, to rounding, at a quarter of the work.

Most of the floor is plain white, so the nodes are kept in tiles, and a tile whose spot footprint
holds a single shade keeps one number instead: the lightest shade on a white floor, any shade on
a map with colours (its green mat, its white band). Spots that reach the field's edge are clipped there
and are not bilinear; they, and any position within a pixel of them, fall back to the raster.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .raster import RASTER_VERSION, SQUARE_PER_DIAMETER, FloorRaster
from .rastercache import CacheStats, cache_dir, read_npz, register_memory_cache, write_npz

SPOT_VERSION = 2

SHIFT = 5                 # 2**SHIFT node intervals per tile side: 16 pixels
TILE = 1 << SHIFT
MASK = TILE - 1
WIDTH = TILE + 1          # nodes per tile row: a tile shares its last row and column with the next


class SpotTable:
    """The spot mean of `raster` for one spot diameter, read by `sample(x_mm, y_mm)`."""

    def __init__(self, raster: FloorRaster, spot_mm: float, tiles: list | None = None) -> None:
        self.raster = raster
        self.spot_mm = float(spot_mm)
        px = raster.mm_per_px
        rows, cols = raster.shape
        self.a = a = self.spot_mm * SQUARE_PER_DIAMETER / 2 / px
        # the two breakpoints in each pixel, as offsets o0 < o1 from its lower edge; when they meet
        # (2a a whole number, to rounding) the second node goes half a pixel on: a node where the
        # mean does not bend costs nothing
        q = a - math.floor(a)
        o0, o1 = sorted((q, (1.0 - q) % 1.0))
        if min(o1 - o0, 1.0 - (o1 - o0)) < 1e-9:
            o0 = o0 % 0.5 if o1 - o0 < 0.5 else o1 % 0.5
            o1 = o0 + 0.5
        self._o0, self._o1 = o0, o1
        self._iw0 = 1.0 / (o1 - o0)        # across the interval o0 .. o1
        self._iw1 = 1.0 / (1.0 - o1 + o0)  # across o1 .. 1 + o0
        self._back = 1.0 - o1
        self._inv_px = 1.0 / px
        # tables only where the spot and its nodes stay a pixel clear of the field's edge
        self._lo = a + 2.0
        self._hi_u = cols - a - 2.0
        self._hi_v = rows - a - 2.0
        self._cols_tiles = -(-2 * cols // TILE) + 1
        self._rows_tiles = -(-2 * rows // TILE) + 1
        self.tiles = tiles if tiles is not None else self._build()

    @property
    def tile_count(self) -> int:
        return self._rows_tiles * self._cols_tiles

    # ---- building ---------------------------------------------------------------------------
    def node_positions(self, count: int) -> np.ndarray:
        """Pixel coordinates of nodes 0 .. count-1 along one axis (node 2m at m + o0, 2m+1 at
        m + o1)."""
        n = np.arange(count)
        return n // 2 + np.where(n % 2 == 0, self._o0, self._o1)

    def _weights(self, pad: int, size: int) -> np.ndarray:
        """The (WIDTH, size + 1) weights that take a block's summed-area table, along one axis, to
        F(node + a) - F(node - a) for each of a tile's nodes (F interpolated linearly between
        the table's entries, as `FloorRaster.sample` does)."""
        w = np.zeros((WIDTH, size + 1))
        for n, at in enumerate(self.node_positions(WIDTH)):
            for edge, sign in ((at + self.a + pad, 1.0), (at - self.a + pad, -1.0)):
                k = int(math.floor(edge))
                f = edge - k
                w[n, k] += sign * (1.0 - f)
                w[n, k + 1] += sign * f
        return w

    def _build(self) -> list:
        raster = self.raster
        image = raster.image
        rows, cols = raster.shape
        half = TILE // 2                       # pixels per tile side
        pad = int(math.ceil(self.a)) + 1       # pixels a tile's spots reach beyond it
        size = half + 2 * pad + 1              # pixels per side of a tile's block
        nt_r, nt_c = self._rows_tiles, self._cols_tiles
        # a tile is plain when its block is all the lightest shade (every paint is darker); on a
        # map with colours, when it is all one shade, whichever (its sum of squares tells)
        sat, top = raster.sat, int(image.max())
        c0 = np.clip(np.arange(nt_c) * half - pad, 0, cols)
        c1 = np.clip(np.arange(nt_c) * half - pad + size, 0, cols)
        r0 = np.clip(np.arange(nt_r) * half - pad, 0, rows)
        r1 = np.clip(np.arange(nt_r) * half - pad + size, 0, rows)
        n = (r1 - r0)[:, None] * (c1 - c0)[None, :]
        total = sat[r1][:, c1] - sat[r0][:, c1] - sat[r1][:, c0] + sat[r0][:, c0]
        if raster.coloured:
            sq = np.zeros((rows + 1, cols + 1), dtype=np.int64)
            np.cumsum(np.cumsum(image.astype(np.int64) ** 2, axis=0), axis=1, out=sq[1:, 1:])
            total2 = sq[r1][:, c1] - sq[r0][:, c1] - sq[r1][:, c0] + sq[r0][:, c0]
            total = total.astype(np.int64)
            plain = (total * total == n * total2) & (n > 0)
            shade = np.where(plain, total // np.maximum(n, 1), 0)
            tiles: list = [v / 255.0 if flat else None
                           for flat, v in zip(plain.ravel().tolist(), shade.ravel().tolist())]
        else:
            plain = (total == n * top) & (n > 0)
            tiles = [top / 255.0 if flat else None for flat in plain.ravel().tolist()]
        # the other tiles all at once: each block's own summed-area table (small exact integers),
        # then the weights on both sides give the spot mean at every node
        js, is_ = np.nonzero(~plain)
        # the field's edge extended, so that every block can be cut out whole
        edge = np.pad(image, ((pad, size + half), (pad, size + half)), mode="edge")
        rr = js[:, None] * half + np.arange(size)[None, :]
        cc = is_[:, None] * half + np.arange(size)[None, :]
        blocks = edge[rr[:, :, None], cc[:, None, :]].astype(np.int64)
        local = np.zeros((len(js), size + 1, size + 1), dtype=np.int64)
        np.cumsum(np.cumsum(blocks, axis=1), axis=2, out=local[:, 1:, 1:])
        w = self._weights(pad, size)
        values = (w @ local.astype(np.float64) @ w.T) / (4.0 * self.a * self.a * 255.0)
        for k, (j, i) in enumerate(zip(js.tolist(), is_.tolist())):
            tiles[j * nt_c + i] = memoryview(values[k].reshape(-1))
        return tiles

    # ---- reading ------------------------------------------------------------------------------
    def sample(self, x_mm: float, y_mm: float) -> float:
        """The mean reflectance (0..1) over the spot centred on (x, y)."""
        u = x_mm * self._inv_px
        v = y_mm * self._inv_px
        lo = self._lo
        if not (lo < u < self._hi_u and lo < v < self._hi_v):
            return self.raster.sample(x_mm, y_mm, self.spot_mm)
        o0, o1 = self._o0, self._o1
        # the node below and the share of the way to the next, for u and then for v: written out
        # twice, as a helper call would cost more than the lookup it serves
        m = int(u)
        f = u - m
        if f < o0:
            nu, tu = 2 * m - 1, (f + self._back) * self._iw1
        elif f < o1:
            nu, tu = 2 * m, (f - o0) * self._iw0
        else:
            nu, tu = 2 * m + 1, (f - o1) * self._iw1
        m = int(v)
        f = v - m
        if f < o0:
            nv, tv = 2 * m - 1, (f + self._back) * self._iw1
        elif f < o1:
            nv, tv = 2 * m, (f - o0) * self._iw0
        else:
            nv, tv = 2 * m + 1, (f - o1) * self._iw1
        tile = self.tiles[(nv >> SHIFT) * self._cols_tiles + (nu >> SHIFT)]
        if tile.__class__ is float:
            return tile
        k = (nv & MASK) * WIDTH + (nu & MASK)
        a = tile[k]
        b = tile[k + 1]
        low = a + tu * (b - a)
        c = tile[k + WIDTH]
        high = c + tu * (tile[k + WIDTH + 1] - c)
        return low + tv * (high - low)


# ---- caches -------------------------------------------------------------------------------------

STATS = CacheStats()
_MEMORY: dict[tuple[str, float, float], SpotTable] = {}
register_memory_cache(_MEMORY)   # rastercache.clear_memory_cache empties it


def cache_path(raster: FloorRaster, spot_mm: float, directory: Path | None = None) -> Path:
    name = f"spot-v{SPOT_VERSION}.{RASTER_VERSION}-{raster.mm_per_px:g}mm-{spot_mm:g}mm-{raster.digest}.npz"
    return (directory or cache_dir()) / name


def _save(path: Path, table: SpotTable) -> None:
    index = [k for k, t in enumerate(table.tiles) if t.__class__ is not float]
    plain = [t for t in table.tiles if t.__class__ is float]   # in tile order
    values = np.array([np.asarray(table.tiles[k]) for k in index]).reshape(len(index), WIDTH * WIDTH)
    write_npz(path, STATS, ".spot-", version=np.array(SPOT_VERSION), digest=np.array(table.raster.digest),
              mm_per_px=np.array(table.raster.mm_per_px), spot_mm=np.array(table.spot_mm),
              shift=np.array(SHIFT), count=np.array(table.tile_count), index=np.array(index, dtype=np.int64),
              plain=np.array(plain, dtype=np.float64), values=values)


def _load(path: Path, raster: FloorRaster, spot_mm: float) -> list | None:
    z = read_npz(path, STATS)
    if z is None:
        return None
    probe = SpotTable(raster, spot_mm, tiles=[])
    try:
        index, values = z["index"], z["values"]
        ok = (int(z["version"]) == SPOT_VERSION and str(z["digest"]) == raster.digest
              and float(z["mm_per_px"]) == raster.mm_per_px and float(z["spot_mm"]) == spot_mm
              and int(z["shift"]) == SHIFT and int(z["count"]) == probe.tile_count
              and values.dtype == np.float64 and values.shape == (len(index), WIDTH * WIDTH)
              and (len(index) == 0 or 0 <= index.min() <= index.max() < probe.tile_count)
              and len(np.unique(index)) == len(index)
              and z["plain"].dtype == np.float64 and z["plain"].shape == (probe.tile_count - len(index),))
    except (KeyError, TypeError, ValueError):
        ok = False
    if not ok:
        STATS.bad_files += 1
        return None
    tiles: list = [None] * probe.tile_count
    for k, row in zip(index.tolist(), values):
        tiles[k] = memoryview(row)
    shades = iter(z["plain"].tolist())
    return [next(shades) if t is None else t for t in tiles]


def spot_table(raster: FloorRaster, spot_mm: float, *, disk: bool = True,
               directory: Path | None = None) -> SpotTable:
    """The spot table of `raster` for a spot of `spot_mm`: from memory, else from the disk cache,
    else built (and saved), like the raster itself."""
    key = (raster.digest, raster.mm_per_px, float(spot_mm))
    if key in _MEMORY:
        STATS.memory_hits += 1
        return _MEMORY[key]
    path = cache_path(raster, spot_mm, directory) if disk else None
    tiles = _load(path, raster, float(spot_mm)) if path else None
    if tiles is not None:
        STATS.disk_hits += 1
        table = SpotTable(raster, spot_mm, tiles=tiles)
    else:
        table = SpotTable(raster, spot_mm)
        STATS.renders += 1
        if path:
            _save(path, table)
    _MEMORY[key] = table
    return table

