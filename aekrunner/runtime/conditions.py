"""End conditions of a block, and the condition collection that reports which one fired.

The seed's five conditions (area, distance, time, colour, step) plus turned angle, sonar and body
pitch. Each is a small class registered in `CONDITIONS` under its kind name (the list at the end of
the module), built from its plan type (`aekrunner.plan.*End`) by `from_plan`. A new condition is one
class here, beside its declaration on the AST node and its plan type; tests/test_kinds.py checks
that every declared kind has all three.

Lifecycle: `start(state)` when the block starts (takes the reference values: start time, distance,
heading; clears windows), then `check(state) -> bool` every drive tick. Checks are level-triggered:
an area condition whose area already contains the robot at block start fires on the first tick.
`ConditionSet.check` evaluates every condition on every tick (so windows and counters stay current)
and returns the index of the first one that holds, in declaration order, or -1.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, ClassVar

from mypy_extensions import mypyc_attr

from .. import plan as P
from .geometry import Region
from .light import COLOR_CODES, sum_in_order

if TYPE_CHECKING:
    from .state import SharedState

DRIVE_PERIOD_MS = 4
"""The drive task's period: conditions are checked on its ticks, so windows count its samples."""


@mypyc_attr(allow_interpreted_subclasses=True)  # compiled, and open to Python subclasses
class Condition:
    """Base of the end conditions."""

    __slots__ = ()
    kind: ClassVar[str] = ""
    reads: ClassVar[tuple[str, ...]] = ()

    @classmethod
    def from_plan(cls, c: P.EndCondition) -> Condition:
        """The runtime condition of a plan's end condition of this kind."""
        raise NotImplementedError

    def start(self, state: SharedState) -> None:
        """Take reference values at block start."""

    def check(self, state: SharedState) -> bool:
        raise NotImplementedError


CONDITIONS: dict[str, type[Condition]] = {}


def register(cls: type[Condition]) -> type[Condition]:
    CONDITIONS[cls.kind] = cls
    return cls


class AreaCondition(Condition):
    """The estimated (x, y) lies in a rectangle or circle."""

    kind = "area"
    reads = ("x", "y")
    __slots__ = ("_region", "area")

    def __init__(self, area: P.Area) -> None:
        self.area = area
        self._region = Region(area)

    @classmethod
    def from_plan(cls, c: P.EndCondition) -> Condition:
        assert isinstance(c, P.AreaEnd)
        return cls(c.area)

    @classmethod
    def rect(cls, x1: float, y1: float, x2: float, y2: float) -> AreaCondition:
        return cls(P.RectArea(x1, y1, x2, y2))

    @classmethod
    def circle(cls, cx: float, cy: float, radius: float) -> AreaCondition:
        return cls(P.CircleArea(cx, cy, radius))

    def check(self, state: SharedState) -> bool:
        return self._region.contains(state.x, state.y)


class DistanceCondition(Condition):
    """The robot has travelled `mm` since block start (signed odometer, so backing up counts
    as negative travel; the condition takes the magnitude)."""

    kind = "distance"
    reads = ("distance",)
    __slots__ = ("_d0", "mm")

    @classmethod
    def from_plan(cls, c: P.EndCondition) -> Condition:
        assert isinstance(c, P.DistanceEnd)
        return cls(c.distance_mm)

    def __init__(self, mm: float) -> None:
        self.mm = mm
        self._d0 = 0.0

    def start(self, state: SharedState) -> None:
        self._d0 = state.distance

    def check(self, state: SharedState) -> bool:
        return abs(state.distance - self._d0) >= self.mm


class TimeCondition(Condition):
    """`ms` of simulated time have passed since block start."""

    kind = "time"
    reads = ("time_ms",)
    __slots__ = ("_t0", "ms")

    @classmethod
    def from_plan(cls, c: P.EndCondition) -> Condition:
        assert isinstance(c, P.TimeEnd)
        return cls(int(round(c.time_ms)))

    def __init__(self, ms: int) -> None:
        self.ms = ms
        self._t0 = 0

    def start(self, state: SharedState) -> None:
        self._t0 = state.time_ms

    def check(self, state: SharedState) -> bool:
        return state.time_ms - self._t0 >= self.ms


class ColorCondition(Condition):
    """The classified colour (see `light`) equals `color` for `samples` consecutive checks."""

    kind = "color"
    reads = ("color",)
    __slots__ = ("_run", "color", "samples")

    @classmethod
    def from_plan(cls, c: P.EndCondition) -> Condition:
        assert isinstance(c, P.ColorEnd)
        return cls(c.color, c.samples)

    def __init__(self, color: str | int, samples: int = 1) -> None:
        if isinstance(color, str):
            if color not in COLOR_CODES:
                raise ValueError(f"unknown colour {color!r}; known: {sorted(COLOR_CODES)}")
            color = COLOR_CODES[color]
        if samples < 1:
            raise ValueError("samples must be >= 1")
        self.color = color
        self.samples = samples
        self._run = 0

    def start(self, state: SharedState) -> None:
        self._run = 0

    def check(self, state: SharedState) -> bool:
        if state.color == self.color:
            self._run += 1
        else:
            self._run = 0
        return self._run >= self.samples


class StepCondition(Condition):
    """A step hit: the standard deviation of the gyro over the last `window` samples exceeds
    `threshold` (gyro units). Population standard deviation; nothing fires until the window has
    filled after block start.

    A ring buffer with a running sum and sum of squares keeps each sample O(1). Samples are shifted
    by the first one seen, which keeps the sums small, and the sums are recomputed exactly once per
    lap of the ring.
    """

    kind = "step"
    reads = ("gyro",)
    __slots__ = ("_buf", "_i", "_n", "_s", "_shift", "_ss", "last_std", "threshold", "window")

    @classmethod
    def from_plan(cls, c: P.EndCondition) -> Condition:
        assert isinstance(c, P.StepEnd)
        return cls(c.above, max(2, int(round(c.over_ms / DRIVE_PERIOD_MS))))

    def __init__(self, threshold: float, window: int = 25) -> None:
        if window < 2:
            raise ValueError("window must be >= 2")
        self.threshold = threshold
        self.window = window
        self.last_std = 0.0
        self._buf = [0.0] * window
        self._i = 0
        self._n = 0
        self._s = 0.0
        self._ss = 0.0
        self._shift = 0.0

    def start(self, state: SharedState) -> None:
        self._i = 0
        self._n = 0
        self._s = 0.0
        self._ss = 0.0
        self.last_std = 0.0
        for k in range(self.window):
            self._buf[k] = 0.0

    def add(self, sample: float) -> float:
        """Push one gyro sample; return the window's standard deviation (0 until full)."""
        n_win = self.window
        if self._n == 0:
            self._shift = sample
        v = sample - self._shift
        buf = self._buf
        i = self._i
        old = buf[i]
        buf[i] = v
        self._s += v - old
        self._ss += v * v - old * old
        i += 1
        if i == n_win:
            i = 0
            self._s = sum_in_order(buf)
            self._ss = sum_in_order([b * b for b in buf])
        self._i = i
        if self._n < n_win:
            self._n += 1
            if self._n < n_win:
                return 0.0
        mean = self._s / n_win
        var = self._ss / n_win - mean * mean
        self.last_std = math.sqrt(var) if var > 0.0 else 0.0
        return self.last_std

    def check(self, state: SharedState) -> bool:
        return self.add(state.gyro) > self.threshold


class TurnedCondition(Condition):
    """The heading has changed by at least `deg` (either way) since block start."""

    kind = "turned"
    reads = ("heading",)
    __slots__ = ("_h0", "deg")

    @classmethod
    def from_plan(cls, c: P.EndCondition) -> Condition:
        assert isinstance(c, P.TurnedEnd)
        return cls(c.angle_deg)

    def __init__(self, deg: float) -> None:
        self.deg = abs(deg)
        self._h0 = 0.0

    def start(self, state: SharedState) -> None:
        self._h0 = state.heading

    def check(self, state: SharedState) -> bool:
        return abs(state.heading - self._h0) >= self.deg


class SonarCondition(Condition):
    """The ultrasonic sensor reads less than `mm` (no echo reads as infinity, never fires)."""

    kind = "sonar"
    reads = ("sonar_mm",)
    __slots__ = ("mm",)

    @classmethod
    def from_plan(cls, c: P.EndCondition) -> Condition:
        assert isinstance(c, P.SonarEnd)
        return cls(c.below_mm)

    def __init__(self, mm: float) -> None:
        self.mm = mm

    def check(self, state: SharedState) -> bool:
        return state.sonar_mm < self.mm


class PitchCondition(Condition):
    """The body leans more than `above_deg` from upright (forward or back) and has done so for at
    least `hold_ms`: a seesaw tipping, or the robot leaning against a step. The pitch is the
    balancer's own estimate, integrated from the gyro since the run started."""

    kind = "pitch"
    reads = ("pitch", "time_ms")
    __slots__ = ("_since", "above_deg", "hold_ms")

    @classmethod
    def from_plan(cls, c: P.EndCondition) -> Condition:
        assert isinstance(c, P.PitchEnd)
        return cls(c.above_deg, c.hold_ms)

    def __init__(self, above_deg: float, hold_ms: float = 0.0) -> None:
        self.above_deg = abs(above_deg)
        self.hold_ms = hold_ms
        self._since = -1

    def start(self, state: SharedState) -> None:
        self._since = -1

    def check(self, state: SharedState) -> bool:
        if abs(state.pitch) <= self.above_deg:
            self._since = -1
            return False
        if self._since < 0:
            self._since = state.time_ms
        return state.time_ms - self._since >= self.hold_ms


class ConditionSet:
    """The seed's condition collection: any one condition ends the block."""

    __slots__ = ("_range", "conditions")

    def __init__(self, conditions: Sequence[Condition] = ()) -> None:
        self.conditions: tuple[Condition, ...] = tuple(conditions)
        self._range = range(len(self.conditions))

    @property
    def reads(self) -> tuple[str, ...]:
        seen: dict[str, None] = {}
        for c in self.conditions:
            seen.update(dict.fromkeys(c.reads))
        return tuple(seen)

    def start(self, state: SharedState) -> None:
        for c in self.conditions:
            c.start(state)

    def check(self, state: SharedState) -> int:
        """Index of the first condition that holds, or -1. Every condition is evaluated."""
        fired = -1
        conds = self.conditions
        for i in self._range:
            if conds[i].check(state) and fired < 0:
                fired = i
        return fired


# registered here, not by a class decorator, which would keep the class from being compiled
# (see aekrunner/native.py)
for _cls in (AreaCondition, DistanceCondition, TimeCondition, ColorCondition, StepCondition,
             TurnedCondition, SonarCondition, PitchCondition):
    register(_cls)
