"""The shared memory through which the runtime's tasks talk (the seed's tasks share memory too).

One flat slots object, so a read or a write is a plain attribute access on the hot path. Each task
declares which of these fields it reads and writes (`Task.reads` / `Task.writes`), and a test checks
the declarations against what the tasks really touch.

Units: mm, degrees, ms; commands -100..100. `pitch` is the body's lean in degrees from its recent
mean attitude, from the gyro (see `BalanceTask`). `heading` is the estimated heading in degrees,
counter-clockwise positive, kept continuous (unwrapped: two full left turns read 720). `yaw` is
the gyro's rate integrated, in degrees, on a robot whose profile takes its heading from the IMU;
`hue` (degrees), `saturation` and `brightness` (%) are the colour sensor's, when a strategy
reads it.
"""

from __future__ import annotations

import math

FIELDS: tuple[str, ...] = (
    # clock (written by the scheduler before each tick instant)
    "time_ms",
    # drive commands (drive control -> balance)
    "forward",
    "turn",
    "pwm_offset",
    # balance task outputs and the sensors it reads
    "gyro",
    "gyro_offset",
    "pitch",
    "yaw",
    "enc_left",
    "enc_right",
    "battery_mv",
    "pwm_left",
    "pwm_right",
    # self-localization
    "x",
    "y",
    "heading",
    "distance",
    "min_x",
    "max_x",
    "min_y",
    "max_y",
    # light
    "light_raw",
    "light_smooth",
    "light_norm",
    "color",
    "hue",
    "saturation",
    "brightness",
    # sonar and partition search
    "sonar_mm",
    "scan_active",
    "scan_seq",
    "scan_start_heading",
    "scan_hits",
)


class SharedState:
    """Everything the tasks exchange. Plain attributes; no behaviour."""

    __slots__ = FIELDS

    def __init__(self, *, x: float = 0.0, y: float = 0.0, heading: float = 0.0,
                 gyro_offset: float = 600.0) -> None:
        self.time_ms: int = 0
        self.forward: float = 0.0
        self.turn: float = 0.0
        self.pwm_offset: float = 0.0
        self.gyro: float = gyro_offset
        self.gyro_offset: float = gyro_offset
        self.pitch: float = 0.0
        self.yaw: float = 0.0
        self.enc_left: float = 0.0
        self.enc_right: float = 0.0
        self.battery_mv: float = 0.0
        self.pwm_left: int = 0
        self.pwm_right: int = 0
        self.x: float = x
        self.y: float = y
        self.heading: float = heading
        self.distance: float = 0.0
        self.min_x: float = x
        self.max_x: float = x
        self.min_y: float = y
        self.max_y: float = y
        self.light_raw: float = 0.0
        self.light_smooth: float = 0.0
        self.light_norm: float = 0.0
        self.color: int = 0
        self.hue: float = 0.0
        self.saturation: float = 0.0
        self.brightness: float = 0.0
        self.sonar_mm: float = math.inf
        self.scan_active: bool = False
        self.scan_seq: int = 0
        self.scan_start_heading: float = 0.0
        self.scan_hits: list[tuple[float, float]] = []

    def snapshot(self) -> dict[str, object]:
        """A copy of every field, for traces and debugging (not for the hot path)."""
        out: dict[str, object] = {}
        for name in FIELDS:
            value = getattr(self, name)
            out[name] = list(value) if isinstance(value, list) else value
        return out
