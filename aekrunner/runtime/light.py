"""Light-sensor processing: flicker smoothing, calibration, colour classification.

Mercury lamps make the reading oscillate, so the seed smooths it with a moving average
(`MovingAverage`, O(1) per sample). Readings shift with the battery and the hall, so white, black
and (optionally) the gray marker are calibrated on site (`LightCalibration`).

Normalised light is 0.0 on calibrated white and 1.0 on calibrated black, whichever way the sensor
runs: the NXT light sensor rises with darkness (~400 white, ~600 gray, ~800 black), the EV3 colour
sensor in reflect mode falls (~55 white .. ~0 black). It is not clamped; beyond-black reads > 1.
Classification thresholds lie midway between neighbouring calibrated levels.

A strategy that names a colour (red, yellow, green, blue) also reads the colour sensor's RGB:
`HueClasses` turns it into hue, saturation and brightness and picks the first hue range that
holds; a reading too grey or too dark for any falls back to the reflection's white, gray or black.
"""

from __future__ import annotations

from ..plan import COLOR_NAMES

WHITE = 0
GRAY = 1
BLACK = 2
COLOR_CODES: dict[str, int] = {name: code for code, name in enumerate(COLOR_NAMES)}
RGB_FULL = 1024.0
"""The colour sensor's raw count on a perfect white, each channel."""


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


def hsv(r: float, g: float, b: float) -> tuple[float, float, float]:
    """(hue in degrees 0 <= h < 360, saturation %, brightness %) of raw RGB counts. Written out
    operation by operation, as the C runtime's `aek_hsv` is, so both round alike."""
    mx = r if r >= g else g
    if b > mx:
        mx = b
    mn = r if r <= g else g
    if b < mn:
        mn = b
    if mx <= 0.0:
        return 0.0, 0.0, 0.0
    span = mx - mn
    value = mx * 100.0 / RGB_FULL
    sat = span * 100.0 / mx
    if span <= 0.0:
        return 0.0, sat, value
    if mx == r:
        hue = 60.0 * (g - b) / span
        if hue < 0.0:
            hue += 360.0
    elif mx == g:
        hue = 60.0 * (b - r) / span + 120.0
    else:
        hue = 60.0 * (r - g) / span + 240.0
    return hue, sat, value


class HueClasses:
    """The colour classes of the `light` block's hue ranges, with their colour codes."""

    __slots__ = ("brightness", "codes", "his", "los", "saturation")

    def __init__(self, ranges: list[tuple[str, float, float]], saturation_pct: float,
                 brightness_pct: float) -> None:
        self.codes = [COLOR_CODES[name] for name, _, _ in ranges]
        self.los = [lo for _, lo, _ in ranges]
        self.his = [hi for _, _, hi in ranges]
        self.saturation = saturation_pct
        self.brightness = brightness_pct

    def classify(self, hue: float, sat: float, value: float) -> int:
        """The code of the first hue range holding `hue`, or -1 when none does or the colour is
        too grey (`saturation`) or too dark (`brightness`)."""
        if sat < self.saturation or value < self.brightness:
            return -1
        for k in range(len(self.codes)):
            lo = self.los[k]
            hi = self.his[k]
            if lo <= hi:
                if lo <= hue <= hi:
                    return self.codes[k]
            elif hue >= lo or hue <= hi:
                return self.codes[k]
        return -1
