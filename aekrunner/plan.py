"""The plan: the runtime's input contract, which the language compiles to.

Why a module of its own: the language (aekrunner.dsl) produces a plan and the control runtime
(aekrunner.runtime) consumes it, and neither may import the other. So the plan sits below both, and
imports nothing of aekrunner but the field's areas (`field.py`), no pydantic and no Lark.

Every type is a frozen dataclass with typed fields, one per kind: a drive method, an end
condition, a plan item. Units are resolved and named in the field (``distance_mm``, ``time_ms``,
``angle_deg``); light values are raw sensor readings; speeds and gains are the numbers the
strategy wrote. Names are bound: a `Branch` holds the index of the item to go to in
``Plan.items``, or FINISH / ABORT.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar

# the plan's areas are the field's (explicit re-exports)
from .field import Area as Area
from .field import CircleArea as CircleArea
from .field import PolygonArea as PolygonArea
from .field import RectArea as RectArea

FINISH = -1
ABORT = -2


@dataclass(frozen=True, slots=True)
class Branch:
    """Where control goes: an item index, FINISH or ABORT (with a reason)."""

    index: int
    reason: str | None = None
    label: str = ""  # as written, e.g. `recover` or `finish`; "next" for falling through


# ---- end conditions -----------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class EndCondition:
    """Base of the end conditions: where it branches (None: fall through), its text and line."""

    kind: ClassVar[str] = ""
    branch: Branch | None
    text: str  # how it reads in the strategy, e.g. "distance 2400 mm"
    line: int


@dataclass(frozen=True, slots=True)
class AreaEnd(EndCondition):
    kind: ClassVar[str] = "area"
    area: Area


@dataclass(frozen=True, slots=True)
class DistanceEnd(EndCondition):
    kind: ClassVar[str] = "distance"
    distance_mm: float


@dataclass(frozen=True, slots=True)
class TimeEnd(EndCondition):
    kind: ClassVar[str] = "time"
    time_ms: float


@dataclass(frozen=True, slots=True)
class ColorEnd(EndCondition):
    kind: ClassVar[str] = "color"
    color: str
    samples: int


@dataclass(frozen=True, slots=True)
class StepEnd(EndCondition):
    kind: ClassVar[str] = "step"
    above: float  # gyro standard deviation, raw gyro units
    over_ms: float


@dataclass(frozen=True, slots=True)
class TurnedEnd(EndCondition):
    kind: ClassVar[str] = "turned"
    angle_deg: float


@dataclass(frozen=True, slots=True)
class SonarEnd(EndCondition):
    kind: ClassVar[str] = "sonar"
    below_mm: float


@dataclass(frozen=True, slots=True)
class PitchEnd(EndCondition):
    kind: ClassVar[str] = "pitch"
    above_deg: float
    hold_ms: float


END_CONDITIONS: tuple[type[EndCondition], ...] = (
    AreaEnd, DistanceEnd, TimeEnd, ColorEnd, StepEnd, TurnedEnd, SonarEnd, PitchEnd)


# ---- drive methods ------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Method:
    """Base of the drive methods; ``label`` is how the viewer and the graph name it.
    ``ends_itself`` marks a method that ends its block on reaching its goal."""

    kind: ClassVar[str] = ""
    ends_itself: ClassVar[bool] = False
    label: str


@dataclass(frozen=True, slots=True)
class Trace(Method):
    """PD (or PID) line trace on one edge of the line, towards a light ``target``."""

    kind: ClassVar[str] = "trace"
    edge: str  # "left" | "right"
    speed: float
    p: float
    i: float
    d: float
    target: float


@dataclass(frozen=True, slots=True)
class Navigate(Method):
    """Drive to a coordinate on the estimated pose, steering on the bearing error."""

    kind: ClassVar[str] = "navigate"
    x: float
    y: float
    speed: float
    p: float
    i: float
    d: float


@dataclass(frozen=True, slots=True)
class Turn(Method):
    """Spin to an absolute heading, or by a relative angle; ends by itself within ``tolerance``."""

    kind: ClassVar[str] = "turn"
    ends_itself: ClassVar[bool] = True
    relative: bool
    angle_deg: float
    speed: float
    tolerance_deg: float
    p: float


@dataclass(frozen=True, slots=True)
class Straight(Method):
    """Hold the heading the block started with."""

    kind: ClassVar[str] = "straight"
    speed: float
    p: float
    d: float


@dataclass(frozen=True, slots=True)
class Stop(Method):
    """Stand still, balancing."""

    kind: ClassVar[str] = "stop"


@dataclass(frozen=True, slots=True)
class Window:
    """A named observation of a scan: a partition seen between two angles from the scan start."""

    name: str
    from_deg: float
    to_deg: float


@dataclass(frozen=True, slots=True)
class Scan(Method):
    """Spin in place while the partition search records sonar hits."""

    kind: ClassVar[str] = "scan"
    direction: str  # "left" | "right"
    speed: float
    range_mm: float
    detect: tuple[Window, ...]


METHODS: tuple[type[Method], ...] = (Trace, Navigate, Turn, Straight, Stop, Scan)


# ---- decision expressions -----------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Obs:
    name: str


@dataclass(frozen=True, slots=True)
class Not:
    operand: Expr


@dataclass(frozen=True, slots=True)
class And:
    left: Expr
    right: Expr


@dataclass(frozen=True, slots=True)
class Or:
    left: Expr
    right: Expr


Expr = Obs | Not | And | Or


# ---- plan items ---------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Block:
    index: int
    section: str
    name: str
    method: Method
    pwm_offset: float
    corrections: tuple[str, ...]
    conditions: tuple[EndCondition, ...]
    next: Branch
    line: int
    ramp: SpeedRamp | None = None  # the method's speed changes along the block


@dataclass(frozen=True, slots=True)
class SpeedRamp:
    """The method's speed goes linearly from its own ``speed`` at the block's start to ``to``
    after ``over`` mm driven (``by`` "distance") or ``over`` ms (``by`` "time"), then holds."""

    to: float
    over: float
    by: str  # "distance" | "time"


@dataclass(frozen=True, slots=True)
class Case:
    when: Expr
    branch: Branch


@dataclass(frozen=True, slots=True)
class Decision:
    """Branches on scan observations: the first case that holds is taken, else ``otherwise``."""

    index: int
    section: str
    name: str
    cases: tuple[Case, ...]
    otherwise: Branch
    line: int


@dataclass(frozen=True, slots=True)
class Exit:
    """An explicit ``finish``, ``abort`` or ``next`` statement in a section (``next``: its branch
    goes to the next section's first item)."""

    index: int
    section: str
    branch: Branch
    line: int


Item = Block | Decision | Exit


# ---- declarations -------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Profile:
    """A robot profile: the runtime's parameters of one robot (the balancer's gains among them)."""

    name: str
    wheel_radius_mm: float = 40.0
    half_tread_mm: float = 81.0
    drive: str = "balance"
    gains: str = "rcx"  # made for the default 40 mm wheel (lint rule L019)
    k_f: tuple[float, float, float, float] | None = None
    k_i: float | None = None
    k_thetadot: float | None = None
    k_phidot: float | None = None
    a_d: float | None = None
    a_r: float | None = None
    gyro_offset: float | None = None
    battery_mv: float | None = None
    heading: str = "odometry"  # or "imu": the heading from the gyro's yaw rate, the hub's IMU


BUILTIN_PROFILES: dict[str, Profile] = {
    "nxt": Profile(name="nxt"),
    # The ET Robocon Basic-class SPIKE Prime robot "Re-HackS" (docs/sim.md, section 13): 57 mm
    # wheels (measured; 56 nominal), a 112 mm tread, no balancing, the hub's IMU for the heading.
    "spike_rehacks": Profile(name="spike_rehacks", wheel_radius_mm=28.5, half_tread_mm=56.0,
                             drive="direct", heading="imu"),
}
"""Profiles every strategy may extend (`profile mine extends spike_rehacks {}`); a strategy that
declares none runs on `nxt`."""


@dataclass(frozen=True, slots=True)
class Hue:
    """A colour class: hues from `lo_deg` to `hi_deg` (through 0 when `lo_deg` > `hi_deg`)."""

    name: str
    lo_deg: float
    hi_deg: float


COLOR_NAMES: tuple[str, ...] = ("white", "gray", "black", "red", "yellow", "green", "blue")
"""Every colour a `color` end condition can name, in the order of their codes (0, 1, 2, ...):
the first three come from the reflection, the others from the colour sensor's hue."""

DEFAULT_HUES: tuple[Hue, ...] = (Hue("red", 330.0, 20.0), Hue("yellow", 35.0, 75.0),
                                 Hue("green", 80.0, 170.0), Hue("blue", 180.0, 260.0))


@dataclass(frozen=True, slots=True)
class Light:
    white: float = 400.0
    black: float = 800.0
    gray: float | None = None
    smoothing: int = 1
    hues: tuple[Hue, ...] = DEFAULT_HUES  # checked in this order; the first that holds wins
    saturation_pct: float = 35.0  # the least saturation of a hue's colour
    brightness_pct: float = 10.0  # the least brightness (HSV value) of a hue's colour
    rgb: bool = False  # read the colour sensor: the strategy names a hue's colour or sets one


@dataclass(frozen=True, slots=True)
class Adjust:
    """A corrected value: absolute (``value``) or relative (``current + value``)."""

    value: float
    relative: bool = False

    def apply(self, current: float) -> float:
        return current + self.value if self.relative else self.value


@dataclass(frozen=True, slots=True)
class Correction:
    """A coordinate correction point: what to set (heading in degrees, x and y in mm), and where."""

    name: str
    area: Area
    heading: Adjust | None = None
    x: Adjust | None = None
    y: Adjust | None = None


CORRECTION_KEYS: tuple[str, ...] = ("heading", "x", "y")


@dataclass(frozen=True)
class Plan:
    name: str
    map: str | None
    side: str | None
    profiles: dict[str, Profile]
    default_profile: str
    light: Light
    corrections: dict[str, Correction]
    items: tuple[Item, ...]
    sections: dict[str, int] = field(default_factory=dict)  # section -> index where it is entered
    start: Branch = Branch(FINISH)
