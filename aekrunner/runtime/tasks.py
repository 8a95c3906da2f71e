"""The runtime's periodic tasks, after the seed's four, plus light sampling.

Default periods and priorities (a higher priority runs first at an instant where several are due):

| task         | period | priority | does                                                  |
|--------------|--------|----------|-------------------------------------------------------|
| balance      | 4 ms   | 40       | gyro, encoders, battery -> mixer -> offset -> motors  |
| light        | 4 ms   | 30       | raw light -> moving average -> normalise -> colour    |
| localization | 10 ms  | 20       | encoders -> odometry -> armed corrections -> pose     |
| partition    | 50 ms  | 10       | sonar -> state; during a scan, record hits            |
| drive        | 4 ms   | 0        | end conditions, block switch, controller -> commands  |

Drive runs last so it sees this instant's pose and light; balance runs first and uses the commands
of the previous drive tick, as the highest-priority task would on the robot. See `scheduler` for
why drive runs every 4 ms. Each task declares the `SharedState` fields it reads and writes.
"""

from __future__ import annotations

from collections.abc import Callable

from .balancer import Balancer, DirectDrive, Drive
from .conditions import CONDITIONS, ConditionSet
from .controllers import CONTROLLERS, Controller, Stop
from .correction import CorrectionSet
from .light import NXT_NOMINAL, HueClasses, LightCalibration, MovingAverage, hsv
from .odometry import Odometry
from .partition import PartitionSearch
from .scheduler import Task

PITCH_LEAK_S = 1.0
"""Time constant of the pitch estimate's leak: leans that build up faster than this show."""


class BalanceTask(Task):
    """Reads gyro, encoders and battery, runs the mixer (balancer or direct), applies the
    PWM offset and saturation, and commands the motors."""

    name = "balance"
    reads = ("forward", "turn", "pwm_offset", "gyro_offset", "pitch", "yaw")
    writes = ("gyro", "enc_left", "enc_right", "battery_mv", "pwm_left", "pwm_right", "pitch",
              "yaw")

    def __init__(self, mixer: Balancer | DirectDrive | None = None, drive: Drive | None = None,
                 *, period_ms: int = 4, priority: int = 40) -> None:
        super().__init__(period_ms, priority)
        self.mixer = mixer if mixer is not None else Balancer()
        self.drive = drive if drive is not None else Drive()
        self._base_left = 0.0
        self._base_right = 0.0
        self._dt_s = period_ms / 1000.0
        self._pitch_keep = 1.0 - self._dt_s / PITCH_LEAK_S

    def start(self) -> None:
        # balance_init() assumes zeroed encoders; measure from here instead
        self.mixer.reset()
        self._base_left, self._base_right = self.robot.encoders()

    def update(self) -> None:
        robot = self.robot
        s = self.state
        gyro = robot.gyro_raw()
        enc_l, enc_r = robot.encoders()
        battery = robot.battery_mv()
        mixer = self.mixer
        left, right = mixer.step(s.forward, s.turn, gyro, s.gyro_offset,
                                 enc_l - self._base_left, enc_r - self._base_right, battery)
        left, right = self.drive.apply(left, right, s.pwm_offset, mixer.saturated)
        robot.set_pwm(left, right)
        s.gyro = gyro
        s.enc_left = enc_l
        s.enc_right = enc_r
        s.battery_mv = battery
        s.pwm_left = left
        s.pwm_right = right
        # the lean from the body's recent mean attitude: the gyro integrated with a leak, so that
        # an error e (deg/s) of the gyro offset biases it by no more than e * PITCH_LEAK_S
        s.pitch = s.pitch * self._pitch_keep + (gyro - s.gyro_offset) * self._dt_s
        # the gyro integrated without a leak: on a robot whose gyro senses yaw (the hub's IMU)
        # this is its heading, for a profile that takes the heading from it
        s.yaw = s.yaw + (gyro - s.gyro_offset) * self._dt_s

    def stop(self) -> None:
        self.robot.set_pwm(0, 0)


class LightTask(Task):
    """Samples the light sensor, smooths it against flicker, normalises and classifies it; with
    hue classes, also reads the colour sensor's RGB and classifies it by hue first."""

    name = "light"
    reads = ()
    writes = ("light_raw", "light_smooth", "light_norm", "color", "hue", "saturation",
              "brightness")

    def __init__(self, calibration: LightCalibration = NXT_NOMINAL, window: int = 5, *,
                 period_ms: int = 4, priority: int = 30, hues: HueClasses | None = None) -> None:
        super().__init__(period_ms, priority)
        self.calibration = calibration
        self.filter = MovingAverage(window)
        self.hues = hues

    def start(self) -> None:
        self.filter.reset()
        if self.hues is None:  # the colour sensor is never read: its fields stay at nothing
            s = self.state
            s.hue = 0.0
            s.saturation = 0.0
            s.brightness = 0.0

    def update(self) -> None:
        s = self.state
        raw = self.robot.light_raw()
        smooth = self.filter.add(raw)
        s.light_raw = raw
        s.light_smooth = smooth
        s.light_norm, s.color = self.calibration.normalise_classify(smooth)
        hues = self.hues
        if hues is not None:
            r, g, b = self.robot.color_rgb()
            h, sat, v = hsv(r, g, b)
            s.hue = h
            s.saturation = sat
            s.brightness = v
            code = hues.classify(h, sat, v)
            if code >= 0:
                s.color = code


class LocalizationTask(Task):
    """Odometry from the encoders, then the armed coordinate corrections; publishes the pose."""

    name = "localization"
    reads = ("time_ms", "yaw")
    writes = ("x", "y", "heading", "distance", "min_x", "max_x", "min_y", "max_y")

    def __init__(self, odometry: Odometry, corrections: CorrectionSet | None = None, *,
                 period_ms: int = 10, priority: int = 20, imu: bool = False) -> None:
        super().__init__(period_ms, priority)
        self.odometry = odometry
        self.corrections = corrections if corrections is not None else CorrectionSet()
        self.imu = imu  # the heading's changes from the IMU's `yaw`, not the wheels

    def start(self) -> None:
        self.odometry.reset_encoders(*self.robot.encoders())
        self.odometry.reset_yaw(self.state.yaw)
        self._publish()

    def update(self) -> None:
        odo = self.odometry
        enc_l, enc_r = self.robot.encoders()
        if self.imu:
            odo.update_yaw(enc_l, enc_r, self.state.yaw)
        else:
            odo.update(enc_l, enc_r)
        if self.corrections.armed:
            self.corrections.check(odo, self.state.time_ms)
        self._publish()

    def _publish(self) -> None:
        s = self.state
        odo = self.odometry
        s.x = odo.x
        s.y = odo.y
        s.heading = odo.heading_deg
        s.distance = odo.distance
        s.min_x = odo.min_x
        s.max_x = odo.max_x
        s.min_y = odo.min_y
        s.max_y = odo.max_y


class PartitionTask(Task):
    """Reads the sonar into the state; while a scan is active, records partition hits."""

    name = "partition"
    reads = ("scan_seq", "scan_start_heading", "scan_active", "heading")
    writes = ("sonar_mm", "scan_hits")

    def __init__(self, search: PartitionSearch | None = None, *, period_ms: int = 50,
                 priority: int = 10) -> None:
        super().__init__(period_ms, priority)
        self.search = search if search is not None else PartitionSearch()
        self._seq = 0

    def start(self) -> None:
        self._seq = self.state.scan_seq

    def update(self) -> None:
        s = self.state
        mm = self.robot.sonar_mm()
        s.sonar_mm = mm
        seq = s.scan_seq
        if seq != self._seq:
            self._seq = seq
            self.search.begin(s.scan_start_heading)
            s.scan_hits = self.search.hits
        if s.scan_active:
            self.search.sample(s.heading, mm)


def _union(groups: list[tuple[str, ...]]) -> tuple[str, ...]:
    seen: dict[str, None] = {}
    for g in groups:
        seen.update(dict.fromkeys(g))
    return tuple(seen)


class DriveTask(Task):
    """Runs the current block: checks its end conditions, switches block when one fires, then
    lets the block's controller set forward/turn.

    `on_end(index)` is called with the index of the condition that fired; it typically calls
    `set_block` with the next block. Without a callback the robot stops. A block set from the
    callback starts at once, so no tick runs with stale commands; its conditions are first checked
    on the next tick.
    """

    name = "drive"

    def __init__(self, on_end: Callable[[int], None] | None = None, *, period_ms: int = 4,
                 priority: int = 0) -> None:
        super().__init__(period_ms, priority)
        self.on_end = on_end
        self.controller: Controller = Stop()
        self.conditions = ConditionSet()
        self.events: list[tuple[int, int]] = []  # (time_ms, fired index)
        self._pending = True
        self._started_controller = False

    @property
    def reads(self) -> tuple[str, ...]:  # type: ignore[override]
        groups = [c.reads for c in CONTROLLERS.values()] + [c.reads for c in CONDITIONS.values()]
        return _union(groups + [("time_ms",)])

    @property
    def writes(self) -> tuple[str, ...]:  # type: ignore[override]
        return _union([c.writes for c in CONTROLLERS.values()])

    def set_block(self, controller: Controller, conditions: ConditionSet | None = None) -> None:
        """Make this the current block; it starts at the next drive update (or at once when
        called from `on_end`)."""
        if self._started_controller:
            self.controller.stop(self.state)
            self._started_controller = False
        self.controller = controller
        self.conditions = conditions if conditions is not None else ConditionSet()
        self._pending = True

    def _begin(self) -> None:
        self._pending = False
        self.controller.start(self.state)
        self.conditions.start(self.state)
        self._started_controller = True

    def update(self) -> None:
        s = self.state
        if self._pending:
            self._begin()
        fired = self.conditions.check(s)
        if fired >= 0:
            self.events.append((s.time_ms, fired))
            if self.on_end is not None:
                self.on_end(fired)
            else:
                self.set_block(Stop())
            if self._pending:
                self._begin()
        self.controller.update(s)

    def stop(self) -> None:
        if self._started_controller:
            self.controller.stop(self.state)
            self._started_controller = False
