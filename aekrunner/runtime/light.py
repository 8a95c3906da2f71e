"""Light-sensor processing: flicker smoothing, calibration, colour classification.

Mercury lamps make the reading oscillate, so the seed smooths it with a moving average
(`MovingAverage`, O(1) per sample). Readings shift with the battery and the hall, so white, black
and (optionally) the gray marker are calibrated on site (`LightCalibration`).

Normalised light is 0.0 on calibrated white and 1.0 on calibrated black, whichever way the sensor
runs: the NXT light sensor rises with darkness (~400 white, ~600 gray, ~800 black), the EV3 colour
sensor in reflect mode falls (~55 white .. ~0 black). It is not clamped; beyond-black reads > 1.
Classification thresholds lie midway between neighbouring calibrated levels.
"""

from __future__ import annotations

WHITE = 0
GRAY = 1
BLACK = 2
COLOR_NAMES: tuple[str, ...] = ("white", "gray", "black")
COLOR_CODES: dict[str, int] = {name: code for code, name in enumerate(COLOR_NAMES)}


def sum_in_order(values: list[float]) -> float:
    """The left-to-right sum of ``values``, one rounding per addition. Why not `sum()`: from
    Python 3.12 on, `sum()` of floats compensates its rounding, so the runtime's trace would
    depend on the Python it runs on, and would no longer be the portable C runtime's."""
    total = 0.0
    for v in values:
        total += v
    return total

class MovingAverage:
    """Mean of the last `window` samples (fewer until the window has filled).

    A ring buffer and a running sum make each sample O(1); the sum is recomputed exactly once per
    lap of the ring so rounding cannot drift.
    """

    __slots__ = ("_buf", "_i", "_n", "_sum", "window")

    def __init__(self, window: int) -> None:
        if window < 1:
            raise ValueError("window must be >= 1")
        self.window = window
        self._buf = [0.0] * window
        self._i = 0
        self._n = 0
        self._sum = 0.0

    def reset(self) -> None:
        self._i = 0
        self._n = 0
        self._sum = 0.0
        for k in range(self.window):
            self._buf[k] = 0.0

    def add(self, sample: float) -> float:
        """Add one sample and return the current mean."""
        buf = self._buf
        i = self._i
        self._sum += sample - buf[i]
        buf[i] = sample
        i += 1
        if i == self.window:
            i = 0
            self._sum = sum_in_order(buf)
        self._i = i
        if self._n < self.window:
            self._n += 1
        return self._sum / self._n

    @property
    def value(self) -> float:
        return self._sum / self._n if self._n else 0.0


class LightCalibration:
    """Calibrated white / black (and optional gray) levels, in raw sensor units."""

    __slots__ = ("_scale", "_t_high", "_t_low", "black", "gray", "has_gray", "white")

    def __init__(self, white: float, black: float, gray: float | None = None) -> None:
        if white == black:
            raise ValueError("white and black must differ")
        self.white = white
        self.black = black
        self.gray = gray
        self._scale = 1.0 / (black - white)
        self.has_gray = gray is not None
        if gray is None:
            self._t_low = self._t_high = 0.5
        else:
            g = (gray - white) * self._scale
            if not 0.0 < g < 1.0:
                raise ValueError("gray must lie between white and black")
            self._t_low = g / 2.0
            self._t_high = (g + 1.0) / 2.0

    @property
    def polarity(self) -> int:
        """+1 if the raw value rises with darkness (NXT), -1 if it falls (EV3 reflect)."""
        return 1 if self.black > self.white else -1

    @property
    def thresholds(self) -> tuple[float, float]:
        """(white|gray, gray|black) boundaries in normalised units; equal without gray."""
        return self._t_low, self._t_high

    def normalise(self, raw: float) -> float:
        return (raw - self.white) * self._scale

    def classify_norm(self, norm: float) -> int:
        """WHITE, GRAY or BLACK for a normalised value (boundaries go to the darker class)."""
        if norm < self._t_low:
            return WHITE
        if norm < self._t_high:
            return GRAY
        return BLACK

    def normalise_classify(self, raw: float) -> tuple[float, int]:
        """(normalise(raw), its class): what the light task publishes every 4 ms."""
        norm = (raw - self.white) * self._scale
        return norm, self.classify_norm(norm)

    def classify(self, raw: float) -> int:
        return self.classify_norm(self.normalise(raw))


NXT_NOMINAL = LightCalibration(white=400.0, black=800.0, gray=600.0)
