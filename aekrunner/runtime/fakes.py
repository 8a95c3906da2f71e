"""Deterministic test doubles that implement the `Robot` protocol, shipped with the library.

`KinematicRobot` is an ideal differential-drive robot with no body dynamics: each wheel turns at
`deg_per_s_per_pwm` degrees per second per PWM unit (default 10, i.e. ~1000 deg/s at PWM 100,
about an NXT motor's no-load speed), with no lag, slip or noise. Between calls to `advance` the
wheel speeds are constant, so the pose is integrated exactly along the arc. It does not balance:
drive it with `DirectDrive`, not `Balancer`.

Sensors:
- light: `light(x, y)` of the true position of a point `light_offset_mm` ahead of the axle;
  default `BandFloor()`, a white floor (400) with optional black bands (800); `color_rgb` gives
  its grey level in all three channels, 1024 on its white and 0 on its black (no noise);
- gyro: a fixed offset plus `gyro_script(time_ms)` if given;
- sonar: a ray from a point `sonar_offset_mm` ahead of the axle along the heading, against
  axis-aligned wall segments, or any `sonar(x, y, heading_deg) -> mm` callable; `math.inf` beyond
  `sonar_max_mm` or when nothing is hit;
- battery: constant.
Randomness only if a `numpy.random.Generator` is passed (Gaussian noise on light and gyro).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import numpy as np

Segment = tuple[tuple[float, float], tuple[float, float]]


class BandFloor:
    """A white floor with black bands: `y_bands` are stripes running along X (lo <= y <= hi),
    `x_bands` stripes running along Y."""

    __slots__ = ("black", "white", "x_bands", "y_bands")

    def __init__(self, white: float = 400.0, black: float = 800.0, *,
                 y_bands: Sequence[tuple[float, float]] = (),
                 x_bands: Sequence[tuple[float, float]] = ()) -> None:
        self.white = white
        self.black = black
        self.y_bands = tuple((min(a, b), max(a, b)) for a, b in y_bands)
        self.x_bands = tuple((min(a, b), max(a, b)) for a, b in x_bands)

    def __call__(self, x: float, y: float) -> float:
        for lo, hi in self.y_bands:
            if lo <= y <= hi:
                return self.black
        for lo, hi in self.x_bands:
            if lo <= x <= hi:
                return self.black
        return self.white


def ray_to_segments(x: float, y: float, heading_deg: float, walls: Sequence[Segment]) -> float:
    """Distance along the ray from (x, y) at `heading_deg` to the nearest axis-aligned wall,
    or `math.inf`. Each wall is ((x1, y1), (x2, y2)) with x1 == x2 or y1 == y2."""
    h = math.radians(heading_deg)
    c = math.cos(h)
    s = math.sin(h)
    best = math.inf
    for (x1, y1), (x2, y2) in walls:
        if x1 == x2:  # vertical wall
            if abs(c) < 1e-12:
                continue
            t = (x1 - x) / c
            if 0.0 <= t < best and min(y1, y2) <= y + t * s <= max(y1, y2):
                best = t
        elif y1 == y2:  # horizontal wall
            if abs(s) < 1e-12:
                continue
            t = (y1 - y) / s
            if 0.0 <= t < best and min(x1, x2) <= x + t * c <= max(x1, x2):
                best = t
        else:
            raise ValueError(f"wall {((x1, y1), (x2, y2))} is not axis-aligned")
    return best


class KinematicRobot:
    """An ideal kinematic differential-drive robot; exposes its true pose for tests."""

    def __init__(self, *, x_mm: float = 0.0, y_mm: float = 0.0, heading_deg: float = 0.0,
                 wheel_radius_mm: float = 40.0, tread_mm: float = 140.0,
                 deg_per_s_per_pwm: float = 10.0, light_offset_mm: float = 60.0,
                 light: Callable[[float, float], float] | None = None,
                 gyro_offset: float = 600.0, gyro_script: Callable[[int], float] | None = None,
                 battery_mv: float = 8000.0, walls: Sequence[Segment] = (),
                 sonar: Callable[[float, float, float], float] | None = None,
                 sonar_offset_mm: float = 40.0, sonar_max_mm: float = 2550.0,
                 time_ms: int = 0, rng: np.random.Generator | None = None,
                 light_noise: float = 0.0, gyro_noise: float = 0.0) -> None:
        self.x_mm = x_mm
        self.y_mm = y_mm
        self._h = math.radians(heading_deg)
        self.wheel_radius_mm = wheel_radius_mm
        self.tread_mm = tread_mm
        self.deg_per_s_per_pwm = deg_per_s_per_pwm
        self.light_offset_mm = light_offset_mm
        self.light = light if light is not None else BandFloor()
        self.gyro_offset = gyro_offset
        self.gyro_script = gyro_script
        self._battery = battery_mv
        self.walls = tuple(walls)
        self.sonar = sonar
        self.sonar_offset_mm = sonar_offset_mm
        self.sonar_max_mm = sonar_max_mm
        self._time = int(time_ms)
        self.rng = rng
        self.light_noise = light_noise
        self.gyro_noise = gyro_noise
        self.enc_left = 0.0
        self.enc_right = 0.0
        self.pwm_left = 0
        self.pwm_right = 0
        self.pwm_commands = 0
        self._mm_per_deg = 2.0 * math.pi * wheel_radius_mm / 360.0

    # -- true pose ----------------------------------------------------------------------
    @property
    def heading_deg(self) -> float:
        return math.degrees(self._h)

    def point_ahead(self, offset_mm: float) -> tuple[float, float]:
        return (self.x_mm + offset_mm * math.cos(self._h),
                self.y_mm + offset_mm * math.sin(self._h))

    # -- Robot protocol -----------------------------------------------------------------
    def encoders(self) -> tuple[float, float]:
        return self.enc_left, self.enc_right

    def light_raw(self) -> float:
        off = self.light_offset_mm
        h = self._h
        value = self.light(self.x_mm + off * math.cos(h), self.y_mm + off * math.sin(h))
        if self.rng is not None and self.light_noise:
            value += float(self.rng.normal(0.0, self.light_noise))
        return value

    def color_rgb(self) -> tuple[float, float, float]:
        """The light function's grey level as (r, g, b): scaled so that its white (400 unless it
        has a `white`, as BandFloor does) reads 1024 and its black (`black`, else 800) 0."""
        off = self.light_offset_mm
        h = self._h
        value = self.light(self.x_mm + off * math.cos(h), self.y_mm + off * math.sin(h))
        white = float(getattr(self.light, "white", 400.0))
        black = float(getattr(self.light, "black", 800.0))
        v = 1024.0 * (black - value) / (black - white) if black != white else 1024.0
        v = min(max(v, 0.0), 1024.0)
        return v, v, v

    def gyro_raw(self) -> float:
        value = self.gyro_offset
        if self.gyro_script is not None:
            value += self.gyro_script(self._time)
        if self.rng is not None and self.gyro_noise:
            value += float(self.rng.normal(0.0, self.gyro_noise))
        return value

    def sonar_mm(self) -> float:
        sx, sy = self.point_ahead(self.sonar_offset_mm)
        if self.sonar is not None:
            d = self.sonar(sx, sy, self.heading_deg)
        else:
            d = ray_to_segments(sx, sy, self.heading_deg, self.walls)
        return d if d <= self.sonar_max_mm else math.inf

    def battery_mv(self) -> float:
        return self._battery

    def time_ms(self) -> int:
        return self._time

    def set_pwm(self, left: int, right: int) -> None:
        self.pwm_left = left
        self.pwm_right = right
        self.pwm_commands += 1

    def advance(self, dt_ms: int) -> None:
        dt = dt_ms * 0.001
        k = self.deg_per_s_per_pwm * dt
        dl = self.pwm_left * k  # wheel degrees this step
        dr = self.pwm_right * k
        self.enc_left += dl
        self.enc_right += dr
        self._time += dt_ms
        if dl == 0.0 and dr == 0.0:
            return
        sl = dl * self._mm_per_deg
        sr = dr * self._mm_per_deg
        ds = (sl + sr) * 0.5
        dh = (sr - sl) / self.tread_mm
        h = self._h
        if dh == 0.0:
            self.x_mm += ds * math.cos(h)
            self.y_mm += ds * math.sin(h)
        else:
            r = ds / dh  # exact arc of constant curvature
            self.x_mm += r * (math.sin(h + dh) - math.sin(h))
            self.y_mm -= r * (math.cos(h + dh) - math.cos(h))
            self._h = h + dh
