"""The map's named places, kept in the user cache, so that `aek check` of a strategy that names
`map.loop` does not load the simulator's map model (the map's own checks, its line geometry:
a tenth of a second, while the whole of `aek check` is to take under 0.15 s).

The places of one course of a map (dsl/places.py: the points, the areas, the correction table
and the course's line) are written as JSON, under a name keyed by the map file's size and
modification time, the tool's version and this format: a changed map, or another version of the
tool, reads its own entry. A missing, damaged or unwritable cache only costs the time it saves.
"""

from __future__ import annotations

import json
import zlib
from collections.abc import Callable
from pathlib import Path

from . import __version__
from .dsl.courseline import CourseLine
from .dsl.places import Places, TableEntry
from .field import Area, CircleArea, PolygonArea, RectArea

FORMAT = 2


def cached_places(map_file: Path | None, side: str, build: Callable[[], Places]) -> Places:
    """The places of ``side`` of the map in ``map_file`` from the cache, or ``build()``'s, then
    kept (``map_file`` None: not cached)."""
    if map_file is None:
        return build()
    from .fsutil import user_cache_dir

    try:
        st = map_file.stat()
        key = f"{FORMAT}/{__version__}/{map_file.resolve()}/{st.st_size}/{st.st_mtime_ns}/{side}"
        entry = user_cache_dir() / f"aek_places_{zlib.crc32(key.encode()):08x}.json"
    except OSError:
        return build()
    try:
        data = json.loads(entry.read_text(encoding="utf-8"))
        if data.get("key") == key:
            return places_from(data["places"])
    except (OSError, ValueError, KeyError, TypeError):
        pass  # absent or damaged: made again
    places = build()
    try:
        from .fsutil import atomic_write

        atomic_write(entry, json.dumps({"key": key, "places": places_to(places)}))
    except OSError:
        pass  # an unwritable cache: the next check builds them again
    return places


def _area_to(a: Area) -> dict:
    if isinstance(a, RectArea):
        return {"rect": [a.x1, a.y1, a.x2, a.y2]}
    if isinstance(a, CircleArea):
        return {"circle": [a.cx, a.cy, a.r]}
    return {"polygon": [list(p) for p in a.points]}


def _area_from(d: dict) -> Area:
    if "rect" in d:
        return RectArea(*d["rect"])
    if "circle" in d:
        return CircleArea(*d["circle"])
    return PolygonArea(tuple((float(x), float(y)) for x, y in d["polygon"]))


def places_to(p: Places) -> dict:
    """Places as plain JSON data (floats keep their value through JSON)."""
    return {
        "map": p.map, "side": p.side,
        "line": None if p.line is None else {"points": [list(q) for q in p.line.points],
                                             "closed": p.line.closed},
        "points": {k: list(v) for k, v in p.points.items()},
        "areas": {k: _area_to(v) for k, v in p.areas.items()},
        "table": {k: {"within": _area_to(e.within),
                      **{f: getattr(e, f) for f in ("heading", "x", "y", "dheading", "dx", "dy")}}
                  for k, e in p.table.items()},
    }


def places_from(d: dict) -> Places:
    line = d["line"]
    return Places(
        map=d["map"], side=d["side"],
        line=None if line is None else CourseLine(tuple(tuple(q) for q in line["points"]),
                                                  closed=line["closed"]),
        points={k: (v[0], v[1]) for k, v in d["points"].items()},
        areas={k: _area_from(v) for k, v in d["areas"].items()},
        table={k: TableEntry(within=_area_from(e["within"]),
                             **{f: e[f] for f in ("heading", "x", "y", "dheading", "dx", "dy")})
               for k, e in d["table"].items()},
    )
