"""The map's own names for its places, as a strategy refers to them: `map.garage`, `map.O`,
`map."before the seesaw"`, and `correction O from map`.

Why the map's names: the map already knows the garage, the markers, the landmarks, the
partitions and the seed's correction table; a strategy that re-types their coordinates repeats
them, and goes wrong when the map is corrected. The language package must not read the map (the
simulator does), so the commands' layer hands it these plain facts (common.map_places, built by
run/places.py), of the course side the strategy's `course` line names, and only when the
strategy uses a map name.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from . import ast as A

if TYPE_CHECKING:  # `aek check` of a strategy that names no place never needs them
    from ..field import Area
    from .courseline import CourseLine


@dataclass(frozen=True)
class TableEntry:
    """One point of the seed's correction table: what it sets (absolute, or ``d``: a nudge)
    and where it applies."""

    within: Area
    heading: float | None = None
    x: float | None = None
    y: float | None = None
    dheading: float | None = None
    dx: float | None = None
    dy: float | None = None


@dataclass(frozen=True)
class Places:
    """The named places of one course of a map: points and areas by name, and the correction
    table."""

    map: str
    side: str
    line: CourseLine | None = None  # the course's line, for `along` areas
    points: dict[str, tuple[float, float]] = field(default_factory=dict)
    areas: dict[str, Area] = field(default_factory=dict)
    table: dict[str, TableEntry] = field(default_factory=dict)

    def names(self) -> list[str]:
        return sorted({*self.points, *self.areas})


PlaceSource = Callable[[A.Strategy, str], "Places | str"]
"""The places of the map a strategy's `course` line names (path: the strategy file), or why
there are none (no `course` line, a map that cannot be loaded)."""

# The reader of places for a load that is given none is registered in dsl/placehook.py by the
# commands' layer: the language package cannot read a map itself.


def uses_map_names(strategy: A.Strategy) -> bool:
    """Whether a strategy refers to a place of its map: only then is the map read for it."""
    for item in strategy.items:
        if isinstance(item, A.Correction) and item.from_map:
            return True
    return any(isinstance(node, (A.MapName, A.Along)) for node in strategy.walk())
