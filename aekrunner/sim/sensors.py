"""Sensor models: what the robot's light sensor, gyro, encoders, sonar and battery report.

Each reads the true state and adds the run's disturbances, drawing noise
only from the run's generator. The light sensor follows the NXT's raw scale
(about 400 on white, 800 on black with the LED on); ``LightModel.ev3()``
gives the EV3 reflect scale (about 55 on white, 0 on black).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .disturb import Drawn


@dataclass(frozen=True)
class LightModel:
    """The light sensor: its readings on white and black, where it sits, and what moves them.

    With `height_mm` 0 the reading ignores the body's pitch (the ideal model). Otherwise the
    reading is the LED's light reflected by the floor, falling off with the sensor's height as
    1/(height + optics)^2, plus the room's light, which does not; pitching forward lowers the
    sensor (it sits ahead of the axle and below it) and pulls its spot back. The raw scale rises
    with darkness, from `dark_raw` with no light at all."""

    white_raw: float = 400.0  # on white, upright
    black_raw: float = 800.0  # on black, upright
    spot_mm: float = 10.0
    mount_ahead_mm: float = 70.0   # the sensor sits ahead of the axle
    battery_drift_per_v: float = 6.0  # raw units per volt below 8 V (the LED dims)
    height_mm: float = 0.0    # above the floor, upright; 0: pitch and height do not matter
    optics_mm: float = 40.0   # no source: the fall-off's offset (the lens and the LED's spread)
    ambient_share: float = 0.0  # of the light on white, the share that is the room's
    dark_raw: float = 1023.0  # no light at all

    @classmethod
    def ev3(cls) -> LightModel:
        return cls(white_raw=55.0, black_raw=0.0, battery_drift_per_v=-1.0)

    @classmethod
    def nxt(cls) -> LightModel:
        """The NXT light sensor of an NXTway-GS as ET Robocon teams see it: about 500 on white
        and 700 on black (their sample code), half of the light on white the room's (leJOS
        readings with the LED on and off), 10 mm above the floor (no source)."""
        return cls(white_raw=500.0, black_raw=700.0, height_mm=10.0, ambient_share=0.5, optics_mm=40.0)

    def geometry(self, pitch_rad: float, axle_mm: float) -> tuple[float, float]:
        """(LED light relative to upright, spot ahead of the axle [mm]) at this body pitch, the
        axle `axle_mm` above the floor."""
        below = axle_mm - self.height_mm  # the sensor sits this far below the axle
        s = math.sin(pitch_rad)
        c = math.cos(pitch_rad)
        height = axle_mm - self.mount_ahead_mm * s - below * c
        if height < 0.0:
            height = 0.0
        k = (self.height_mm + self.optics_mm) / (height + self.optics_mm)
        return k * k, self.mount_ahead_mm * c - below * s


class Sensors:
    """The disturbed sensors of one simulated robot."""

    def __init__(self, faults: Drawn, rng: np.random.Generator, light: LightModel | None = None,
                 gyro_offset: float = 600.0, sonar_max_mm: float = 2550.0,
                 sonar_beam_deg: float = 20.0, mains_scale: float = 1.0,
                 gyro_range: tuple[float, float] = (-math.inf, math.inf),
                 gyro_noise: float = 0.0, gyro_walk: float = 0.0) -> None:
        self.f = faults
        self.rng = rng
        self.light_model = light or LightModel()
        self.gyro_offset = gyro_offset + faults.gyro_offset_error
        self.sonar_max_mm = sonar_max_mm
        self.sonar_beam_deg = sonar_beam_deg
        self._normal = rng.standard_normal
        m, f = self.light_model, faults  # read every 4 ms: the terms of `light`, looked up once
        self._light_terms = (m.white_raw, m.black_raw - m.white_raw, f.light_gain, f.light_offset,
                             m.battery_drift_per_v, f.flicker_amplitude, f.flicker_hz * mains_scale,
                             f.flicker_phase, f.light_noise)
        lit = m.dark_raw - m.white_raw  # the light on white
        self._dark_raw = m.dark_raw
        self._led = lit * (1.0 - m.ambient_share)
        self._ambient = lit * m.ambient_share
        self._black_ratio = (m.dark_raw - m.black_raw) / lit  # black reflects this much of white
        # the sensor's own noise and the day's, independent
        self._gyro_noise = math.hypot(gyro_noise, faults.gyro_noise)
        self._walk = gyro_walk  # counts per sqrt(second) of the offset's random walk
        self._wandered = 0.0
        self._walk_t = 0.0
        self._gyro_lo = self.gyro_offset + gyro_range[0]
        self._gyro_hi = self.gyro_offset + gyro_range[1]
        # draw noise in blocks: one call per 4096 samples keeps the hot path cheap
        self._buf = np.empty(0)
        self._k = 0

    def _noise(self) -> float:
        if self._k >= len(self._buf):
            self._buf = self._normal(4096)
            self._k = 0
        v = self._buf[self._k]
        self._k += 1
        return float(v)

    def normal(self) -> float:
        """One standard normal of the run's generator, from the block drawn ahead (another
        sensor's own noise, such as the SPIKE hub's IMU)."""
        return self._noise()

    def battery_mv(self, t_s: float) -> float:
        return self.f.battery_start_mv - self.f.battery_sag_mv_per_s * t_s

    def light(self, darkness: float, t_s: float, battery_mv: float, led: float = 1.0) -> float:
        """Raw light value for a floor ``darkness`` (0 white .. 1 black) under the spot, with the
        LED's light ``led`` times what it is upright (`LightModel.geometry`)."""
        white, span, gain, offset, drift, flicker, hz, phase, noise = self._light_terms
        if led == 1.0:
            raw = white + darkness * span
        else:
            reflect = 1.0 - darkness * (1.0 - self._black_ratio)
            raw = self._dark_raw - (self._led * led + self._ambient) * reflect
        raw = raw * gain + offset
        raw += drift * (8.0 - battery_mv / 1000.0)
        if flicker:
            raw += flicker * math.sin(2 * math.pi * hz * t_s + phase)
        if noise:
            raw += noise * self._noise()
        if raw > 1023.0:  # a 10-bit reading
            raw = 1023.0
        elif not raw >= 0.0:  # below 0, or not a number
            raw = 0.0
        return float(round(raw))

    def gyro(self, pitch_rate_rad_s: float, t_s: float) -> float:
        """HiTechnic-style gyro: offset plus about one raw unit per deg/s, drifting, rounded."""
        value = self.gyro_offset + self.f.gyro_drift_per_s * t_s + math.degrees(pitch_rate_rad_s)
        if self._walk:
            dt = t_s - self._walk_t
            if dt > 0.0:
                self._wandered += self._walk * math.sqrt(dt) * self._noise()
                self._walk_t = t_s
            value += self._wandered
        if self._gyro_noise:
            value += self._gyro_noise * self._noise()
        if value > self._gyro_hi:  # the sensor's range (HiTechnic: -540 .. +400 deg/s)
            value = self._gyro_hi
        elif value < self._gyro_lo:
            value = self._gyro_lo
        return float(round(value))

    def sonar(self, distance_mm: float) -> float:
        if not math.isfinite(distance_mm) or distance_mm > self.sonar_max_mm:
            return math.inf
        if self.f.sonar_noise_mm:
            distance_mm += self.f.sonar_noise_mm * self._noise()
        return max(30.0, float(round(distance_mm / 10.0) * 10.0))  # the NXT sonar reports whole cm
