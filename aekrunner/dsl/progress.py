"""How far along the course's line the robot is, at least and at most, when each block starts.

Lint rule L028 needs to know that an `area` lies behind the robot, and L030 how far ahead of it
an area is at the least. It knows it only where it can
be sure of where the robot is, from what holds on the field and one assumption, that a `trace`
block follows the line in the course's direction of travel (a course is run one way; a strategy
that turns the robot round to trace back along the line is not foreseen):

- the robot starts at the course's start, progress 0, facing along the line;
- a `trace` block with a positive speed never ends behind where it started; when it ends on an
  `area`, the robot has reached the first place, at or after its start, where the line comes near
  that area (from an unknown place: one of the places where it does);
- a `stop` block, and a `straight` one with a positive speed, keep the robot where it was or move
  it on along the way it faces (along the line, after a trace);
- anything else (a `navigate`, a `turn`, a `scan`, a reversing `straight`) leaves the line or
  turns the robot, and after it the robot's place is unknown, until a `trace` ends in an area.

The bound is the least over every way into a block, so a block entered from a recovery or from
one of several routes is known only when all of them agree. An unknown bound claims nothing.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass

from .. import plan as P
from ..field import Area
from .courseline import CourseLine, Stretch, stretches


@dataclass(frozen=True)
class Known:
    """The robot is at least ``progress`` mm along the line; ``block`` is the block whose area
    says so, and ``area`` that area (None: the start)."""

    progress: float
    block: str | None = None
    area: Area | None = None


Bound = Known | None  # None: unknown


def ways_on(item: P.Item) -> Iterator[tuple[int, P.EndCondition | None]]:
    """(index of the item it goes on to, the end condition that leads there or None) for each
    way an item can end: its conditions, its method reaching its goal, a decision's cases."""
    if isinstance(item, P.Block):
        for c in item.conditions:
            yield (item.next if c.branch is None else c.branch).index, c
        if not item.conditions or item.method.ends_itself:
            yield item.next.index, None
    elif isinstance(item, P.Decision):
        for case in item.cases:
            yield case.branch.index, None
        yield item.otherwise.index, None
    else:
        yield item.branch.index, None


def traces_forward(method: P.Method) -> bool:
    """A method that follows the line in the direction of travel."""
    return isinstance(method, P.Trace) and method.speed > 0


def keeps_place(method: P.Method) -> bool:
    """A method after which the robot is no further back along the line than before."""
    return traces_forward(method) or isinstance(method, P.Stop) or (
        isinstance(method, P.Straight) and method.speed > 0)


def behind(line: CourseLine, found: list[tuple[float, float]], at: float) -> bool:
    """True when every stretch of an area lies behind progress ``at`` and, on a lap, the way on
    round it to the first one is longer than half the lap (no block of a one-lap run goes that
    far; a shorter way round is a second lap's business, and not claimed)."""
    if not found or any(leave >= at for _, leave in found):
        return False
    return not line.closed or line.length_mm - at + found[0][0] > line.length_mm / 2


Near = Callable[[Area], list[Stretch]]  # the stretches of the line near an area


def into_area(block: P.Block, area: Area, at: Bound, line: CourseLine, near: Near) -> tuple[bool, Bound]:
    """(whether the way happens, the bound after it) for a forward trace ending on an area."""
    found = near(area)
    if not found:
        return False, None  # the line never comes near: the area never holds (rule L027)
    if at is None:
        return True, Known(found[0][0], block.name, area)  # in a stretch: past the first entry
    ahead = [(enter, leave) for enter, leave in found if leave >= at.progress]
    if ahead:
        return True, Known(max(ahead[0][0], at.progress), block.name, area)
    if behind(line, found, at.progress):
        return False, None  # the area lies behind the robot (rule L028)
    return True, None  # reached only round the lap again: claim nothing


def after(item: P.Item, way: P.EndCondition | None, at: Bound, line: CourseLine,
          near: Near) -> tuple[bool, Bound]:
    """(whether the way happens, the bound on the robot's progress after the item ends by it)."""
    if not isinstance(item, P.Block):
        return True, at
    if traces_forward(item.method) and isinstance(way, P.AreaEnd):
        return into_area(item, way.area, at, line, near)
    return True, (at if keeps_place(item.method) else None)


def _meet(a: Bound, b: Bound) -> Bound:
    if a is None or b is None:
        return None
    return a if a.progress <= b.progress else b


def progress_at_start(plan: P.Plan, line: CourseLine, grow_mm: float) -> dict[int, Bound]:
    """Item index -> the least progress the robot can have when the item starts (None: unknown);
    items that no way reaches are left out. The bounds only fall from round to round and take
    few values (the start and the areas' entries), so the rounds settle; should they not, the
    result claims nothing."""
    found: dict[Area, list[Stretch]] = {}

    def near(area: Area) -> list[Stretch]:
        if area not in found:
            found[area] = stretches(line, area, grow_mm)
        return found[area]

    state: dict[int, Bound] = {}
    for _ in range(4 * len(plan.items) + 8):
        new: dict[int, Bound] = {}
        if plan.start.index >= 0:
            new[plan.start.index] = Known(0.0)
        for i, at in state.items():
            for j, way in ways_on(plan.items[i]):
                happens, bound = after(plan.items[i], way, at, line, near)
                if j >= 0 and happens:
                    new[j] = _meet(new[j], bound) if j in new else bound
        if new == state:
            return state
        state = new
    return dict.fromkeys(state)


def _first_ahead(found: list[Stretch], at: float) -> Stretch | None:
    return next(((enter, leave) for enter, leave in found if leave >= at), None)


def _most_after(item: P.Item, way: P.EndCondition | None, most: float | None, least: Bound,
                near: Near, grow_mm: float) -> tuple[bool, float | None]:
    """(whether the way happens, the most progress the robot can have after the item ends by
    it; None: unknown). A forward trace stops, by whichever of its ends, no later than where it
    first comes to any of its areas (the first of them ends it); from an unknown start, it
    stops inside a stretch of the area that ends it. The stretches are grown by ``grow_mm`` for
    the robot's own error; it may stop that much past one's true edge, twice ``grow_mm`` past
    the grown one."""
    if not isinstance(item, P.Block):
        return True, most
    if traces_forward(item.method):
        known: list[float] = []
        if most is not None:
            for c in item.conditions:
                first = _first_ahead(near(c.area), most) if isinstance(c, P.AreaEnd) else None
                if first is not None:
                    known.append(max(first[0] + 2 * grow_mm, most))
        if not isinstance(way, P.AreaEnd):
            return True, min(known, default=None)
        found = near(way.area)
        if most is not None and _first_ahead(found, most) is not None:
            return True, min(known)
        start = least.progress if least is not None else None
        leaves = [leave for _, leave in found if start is None or leave >= start]
        return bool(leaves), min([max(leaves), *known]) if leaves else None
    if isinstance(item.method, P.Stop):
        return True, most
    return True, None  # driven on by time or distance, or off the line: unknown


def progress_most_at_start(plan: P.Plan, line: CourseLine, grow_mm: float,
                           least: dict[int, Bound]) -> dict[int, float | None]:
    """Item index -> the most progress the robot can have when the item starts (None: unknown),
    given the least of ``progress_at_start``. Lint rule L030 needs it: how far an area is at the
    least, along the line, from where a block starts."""
    found: dict[Area, list[Stretch]] = {}

    def near(area: Area) -> list[Stretch]:
        if area not in found:
            found[area] = stretches(line, area, grow_mm)
        return found[area]

    state: dict[int, float | None] = {}
    for _ in range(4 * len(plan.items) + 8):
        new: dict[int, float | None] = {}
        if plan.start.index >= 0:
            new[plan.start.index] = 0.0
        for i, most in state.items():
            for j, way in ways_on(plan.items[i]):
                happens, after_most = _most_after(plan.items[i], way, most, least.get(i), near, grow_mm)
                if j < 0 or not happens:
                    continue
                if j in new:
                    old = new[j]
                    new[j] = None if old is None or after_most is None else max(old, after_most)
                else:
                    new[j] = after_most
        if new == state:
            return state
        state = new
    return dict.fromkeys(state)


def least_way(found: list[Stretch], least: float | None, most: float) -> float | None:
    """The least distance along the line from a robot somewhere from ``least`` to ``most`` to the
    first place near an area (its stretches ``found``): 0 when a stretch meets that span; None
    when the line never comes near it ahead (an area behind is rule L028's; the way round a lap
    to it is not claimed)."""
    lo = -math.inf if least is None else least
    if any(enter <= most and leave >= lo for enter, leave in found):
        return 0.0
    ahead = [enter for enter, _ in found if enter > most]
    return min(ahead) - most if ahead else None
