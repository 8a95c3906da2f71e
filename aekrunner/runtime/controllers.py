"""Per-block drive controllers: each turns sensor state into (forward, turn) commands.

Every controller has the same lifecycle, `start(state)` at block start, `update(state)` every drive
tick (writes `state.forward` and `state.turn`), `stop(state)` at block end, and declares the state
fields it touches. `finished` is True when a controller has reached its own goal (only `Turn` has
one); the interpreter decides what that means for the block.

Sign conventions: a positive turn command turns LEFT (counter-clockwise, heading increases).
Heading errors are target minus current, wrapped to [-180, 180), so a positive error means "turn
left". Light-trace error is `polarity * (smoothed light - target)` in raw units, so with the NXT
sensor (polarity +1) a positive error means darker than the target:
- on the LEFT edge of the line (line to the sensor's right) darker means the sensor drifted onto
  the line, so the robot turns left: turn = +PID(error);
- on the RIGHT edge it turns right: turn = -PID(error).
The D term uses the change per update (not per second), as in the seed's gains (P 0.8, D 20).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, ClassVar

from mypy_extensions import mypyc_attr

from .. import plan as P
from .geometry import wrap180

if TYPE_CHECKING:
    from .state import SharedState


def _clamp(value: float, limit: float) -> float:
    return limit if value > limit else (-limit if value < -limit else value)


@mypyc_attr(allow_interpreted_subclasses=True)  # compiled, and open to Python subclasses
class Controller:
    """Base of the drive controllers."""

    __slots__ = ()
    kind: ClassVar[str] = ""
    reads: ClassVar[tuple[str, ...]] = ()
    writes: ClassVar[tuple[str, ...]] = ("forward", "turn")
    finished: bool = False

    @classmethod
    def from_plan(cls, m: P.Method, polarity: int) -> Controller:
        """The controller of a plan's drive method of this kind (`polarity`: the light sensor's,
        +1 when darker reads higher)."""
        raise NotImplementedError

    def start(self, state: SharedState) -> None:
        """Called once when the block starts."""

    def update(self, state: SharedState) -> None:
        raise NotImplementedError

    def stop(self, state: SharedState) -> None:
        """Called once when the block ends."""

    def set_speed(self, speed: float) -> None:
        """Changes the speed the controller drives or turns at (a ramp, `Ramped`)."""
        raise NotImplementedError(f"a `{self.kind}` controller has no speed")


class Ramped(Controller):
    """Another controller whose speed follows a ramp: from ``start`` at the block's start to
    ``to`` after ``over`` mm on the odometer (``by_distance``) or ``over`` ms, linearly, then
    ``to``. Why a wrapper: every method with a speed ramps the same way, and each controller
    keeps its own law."""

    kind = "ramped"  # not a method of its own: never in CONTROLLERS
    reads = ("distance", "time_ms")
    __slots__ = ("_at0", "by_distance", "finished", "inner", "over", "start_speed", "to")

    def __init__(self, inner: Controller, start: float, to: float, over: float,
                 by_distance: bool) -> None:
        if not over > 0:
            raise ValueError(f"a ramp's length or time must be above 0, not {over}")
        self.inner = inner
        self.start_speed = start
        self.to = to
        self.over = over
        self.by_distance = by_distance
        self.finished = False
        self._at0 = 0.0

    def _at(self, state: SharedState) -> float:
        return state.distance if self.by_distance else float(state.time_ms)

    def start(self, state: SharedState) -> None:
        self._at0 = self._at(state)
        self.inner.set_speed(self.start_speed)
        self.inner.start(state)

    def update(self, state: SharedState) -> None:
        done = min(abs(self._at(state) - self._at0) / self.over, 1.0)
        self.inner.set_speed(self.start_speed + (self.to - self.start_speed) * done)
        self.inner.update(state)
        self.finished = self.inner.finished

    def stop(self, state: SharedState) -> None:
        self.inner.stop(state)


CONTROLLERS: dict[str, type[Controller]] = {}


def register(cls: type[Controller]) -> type[Controller]:
    CONTROLLERS[cls.kind] = cls
    return cls


class LineTrace(Controller):
    """PD (optionally PID) line trace on one edge of the line, at a fixed forward speed."""

    kind = "trace"
    reads = ("light_smooth",)
    __slots__ = (
        "_fresh",
        "_prev",
        "_sum",
        "d",
        "edge_sign",
        "i",
        "p",
        "polarity",
        "speed",
        "target",
        "turn_limit",
    )

    @classmethod
    def from_plan(cls, m: P.Method, polarity: int) -> Controller:
        assert isinstance(m, P.Trace)
        return cls(m.speed, m.target, m.p, m.d, i=m.i, edge=m.edge, polarity=polarity)

    def __init__(self, speed: float, target: float, p: float, d: float = 0.0, *,
                 i: float = 0.0, edge: str = "left", polarity: int = 1,
                 turn_limit: float = 100.0) -> None:
        if edge not in ("left", "right"):
            raise ValueError(f"edge must be 'left' or 'right', got {edge!r}")
        self.speed = speed
        self.target = target
        self.p = p
        self.i = i
        self.d = d
        self.edge_sign = 1.0 if edge == "left" else -1.0
        self.polarity = polarity
        self.turn_limit = turn_limit
        self._prev = 0.0
        self._sum = 0.0
        self._fresh = True

    def start(self, state: SharedState) -> None:
        self._sum = 0.0
        self._fresh = True

    def set_speed(self, speed: float) -> None:
        self.speed = speed

    def update(self, state: SharedState) -> None:
        e = self.polarity * (state.light_smooth - self.target)
        if self._fresh:
            self._prev = e
            self._fresh = False
        self._sum += e
        u = self.p * e + self.i * self._sum + self.d * (e - self._prev)
        self._prev = e
        state.forward = self.speed
        state.turn = self.edge_sign * _clamp(u, self.turn_limit)


class NavigateTo(Controller):
    """Drive toward a point: PD on the bearing error to it, at a fixed forward speed."""

    kind = "navigate"
    reads = ("x", "y", "heading")
    __slots__ = ("_fresh", "_prev", "d", "p", "speed", "turn_limit", "tx", "ty")

    @classmethod
    def from_plan(cls, m: P.Method, polarity: int) -> Controller:
        assert isinstance(m, P.Navigate)
        return cls(m.x, m.y, m.speed, m.p, m.d)

    def __init__(self, x: float, y: float, speed: float, p: float, d: float = 0.0, *,
                 turn_limit: float = 100.0) -> None:
        self.tx = x
        self.ty = y
        self.speed = speed
        self.p = p
        self.d = d
        self.turn_limit = turn_limit
        self._prev = 0.0
        self._fresh = True

    def start(self, state: SharedState) -> None:
        self._fresh = True

    def bearing_error(self, state: SharedState) -> float:
        bearing = math.degrees(math.atan2(self.ty - state.y, self.tx - state.x))
        return wrap180(bearing - state.heading)

    def set_speed(self, speed: float) -> None:
        self.speed = speed

    def update(self, state: SharedState) -> None:
        e = self.bearing_error(state)
        if self._fresh:
            self._prev = e
            self._fresh = False
        # the bearing error itself is wrapped; its change is wrapped too, so passing +-180 is smooth
        u = self.p * e + self.d * wrap180(e - self._prev)
        self._prev = e
        state.forward = self.speed
        state.turn = _clamp(u, self.turn_limit)


class Turn(Controller):
    """Spin in place to an absolute heading, or by a relative angle, within a tolerance.

    Absolute targets take the short way round (wrapped error); relative ones are measured on the
    continuous heading from the block start, so +360 makes a full turn. The turn command is
    p * error, saturated at the block's speed; it is 0 and `finished` is True inside the tolerance.
    """

    kind = "turn"
    reads = ("heading",)
    __slots__ = ("_goal", "angle", "finished", "p", "relative", "speed", "tolerance")

    @classmethod
    def from_plan(cls, m: P.Method, polarity: int) -> Controller:
        assert isinstance(m, P.Turn)
        return cls(m.angle_deg, m.speed, relative=m.relative, tolerance=m.tolerance_deg, p=m.p)

    def __init__(self, angle: float, speed: float, *, relative: bool = False,
                 tolerance: float = 2.0, p: float = 1.0) -> None:
        self.angle = angle
        self.relative = relative
        self.speed = abs(speed)
        self.tolerance = tolerance
        self.p = p
        self.finished = False
        self._goal = angle

    def start(self, state: SharedState) -> None:
        self.finished = False
        self._goal = state.heading + self.angle if self.relative else self.angle

    def error(self, state: SharedState) -> float:
        if self.relative:
            return self._goal - state.heading
        return wrap180(self._goal - state.heading)

    def set_speed(self, speed: float) -> None:
        self.speed = abs(speed)

    def update(self, state: SharedState) -> None:
        e = self.error(state)
        state.forward = 0.0
        if abs(e) <= self.tolerance:
            self.finished = True
            state.turn = 0.0
        else:
            self.finished = False
            state.turn = _clamp(self.p * e, self.speed)


class Straight(Controller):
    """Drive straight, holding the heading the block started with (PD on the heading error)."""

    kind = "straight"
    reads = ("heading",)
    __slots__ = ("_prev", "d", "hold", "p", "speed", "turn_limit")

    @classmethod
    def from_plan(cls, m: P.Method, polarity: int) -> Controller:
        assert isinstance(m, P.Straight)
        return cls(m.speed, m.p, m.d)

    def __init__(self, speed: float, p: float = 1.0, d: float = 0.0, *,
                 turn_limit: float = 100.0) -> None:
        self.speed = speed
        self.p = p
        self.d = d
        self.turn_limit = turn_limit
        self.hold = 0.0
        self._prev = 0.0

    def start(self, state: SharedState) -> None:
        self.hold = state.heading
        self._prev = 0.0

    def set_speed(self, speed: float) -> None:
        self.speed = speed

    def update(self, state: SharedState) -> None:
        e = self.hold - state.heading
        u = self.p * e + self.d * (e - self._prev)
        self._prev = e
        state.forward = self.speed
        state.turn = _clamp(u, self.turn_limit)


class Stop(Controller):
    """Stand still: forward 0, turn 0 (a balancing robot keeps balancing)."""

    kind = "stop"
    __slots__ = ()

    @classmethod
    def from_plan(cls, m: P.Method, polarity: int) -> Controller:
        assert isinstance(m, P.Stop)
        return cls()

    def update(self, state: SharedState) -> None:
        state.forward = 0.0
        state.turn = 0.0


class Scan(Controller):
    """Spin in place at the block's speed (direction +1 = left / CCW, -1 = right / CW) while the
    partition-search task records sonar hits. Marks a new scan in the shared state."""

    kind = "scan"
    reads = ("heading", "scan_seq")
    writes = ("forward", "turn", "scan_active", "scan_seq", "scan_start_heading")
    __slots__ = ("direction", "speed")

    @classmethod
    def from_plan(cls, m: P.Method, polarity: int) -> Controller:
        assert isinstance(m, P.Scan)
        return cls(m.speed, 1 if m.direction == "left" else -1)

    def __init__(self, speed: float, direction: int = 1) -> None:
        if direction not in (1, -1):
            raise ValueError("direction must be +1 (left) or -1 (right)")
        self.speed = abs(speed)
        self.direction = direction

    def start(self, state: SharedState) -> None:
        state.scan_start_heading = state.heading
        state.scan_seq += 1
        state.scan_active = True

    def set_speed(self, speed: float) -> None:
        self.speed = abs(speed)

    def update(self, state: SharedState) -> None:
        state.forward = 0.0
        state.turn = self.direction * self.speed

    def stop(self, state: SharedState) -> None:
        state.scan_active = False


# registered here, not by a class decorator, which would keep the class from being compiled
# (see aekrunner/native.py)
for _cls in (LineTrace, NavigateTo, Turn, Straight, Stop, Scan):
    register(_cls)
