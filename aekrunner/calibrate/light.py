"""Light calibration: levels, thresholds, line-trace target and smoothing window from samples.

The levels are the means of the raw samples taken over each surface (a lamp's flicker averages
out). The thresholds sit midway between neighbouring levels and the line-trace target midway
between white and black, exactly as the runtime derives them from a `light { }` block
(runtime/light.py). The smoothing window is the shortest moving average whose noise, measured
on the samples themselves, is at most a tenth of the smallest gap between two levels, so that a
smoothed reading is five standard deviations away from the threshold it must not cross.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from .logs import LogError, Parser, block_surfaces, check_log_file, choice, number, read_table, run_dir_files

SURFACES = ("white", "gray", "black")
MIN_SAMPLES = 5


def _raw(text: str) -> float:
    v = number(text)
    if not 0 <= v <= 1023:
        raise ValueError(text)
    return v


RAW = Parser(_raw, "a raw reading from 0 to 1023 (the NXT's 10-bit converter)")
MAX_WINDOW = 100  # the language's limit for `smoothing`
NOISE_FRACTION = 0.1


@dataclass(frozen=True)
class Level:
    mean: float
    sd: float
    n: int
    low: float
    high: float


@dataclass
class LightCalibration:
    levels: dict[str, Level]
    window: int
    smoothed_sd: float
    problems: list[str] = field(default_factory=list)

    @property
    def white(self) -> float:
        return self.levels["white"].mean

    @property
    def black(self) -> float:
        return self.levels["black"].mean

    @property
    def gray(self) -> float | None:
        return self.levels["gray"].mean if "gray" in self.levels else None

    @property
    def thresholds(self) -> dict[str, float]:
        """Raw boundaries between the classes: white|gray and gray|black, or white|black."""
        if self.gray is None:
            return {"white|black": (self.white + self.black) / 2}
        return {"white|gray": (self.white + self.gray) / 2, "gray|black": (self.gray + self.black) / 2}

    @property
    def target(self) -> float:
        """The line-trace target: the edge of the line reads midway between white and black."""
        return (self.white + self.black) / 2


def read_samples(path: Path, blocks: dict[str, str | None] | None = None) -> dict[str, list[float]]:
    """Raw samples by surface, in log order, from a `surface,raw` CSV file, or from the trace of
    `aek run` (a run directory or its trace.csv), where blocks say the surface.

    ``blocks`` maps a surface to the block that stood over it (None or missing: the block named
    like the surface, and for gray none at all if the run has no such block). In a trace written
    by `aek run` the `block` column is the plan index of the block; the names are resolved to
    indices through the run's `block_start` events. A trace whose `block` column holds names (a
    log made by hand) is matched by name."""
    if path.is_dir():
        path = run_dir_files(path)[0]
    check_log_file(path)
    try:
        with path.open(encoding="utf-8-sig") as fh:
            header = fh.readline(64 * 1024)
    except (OSError, UnicodeDecodeError):
        header = ""  # read_table reports it properly
    out: dict[str, list[float]] = {}
    if "light_raw" in [h.strip() for h in header.split(",")]:
        given = {s: b for s, b in (blocks or {}).items() if b is not None}
        rows = read_table(path, ("block", "light_raw"), parse={"block": str, "light_raw": RAW})
        by_block, wanted, _ = block_surfaces(path, rows, SURFACES, given,
                                          optional=lambda s: s not in given and s == "gray")
        for row in rows:
            surface = by_block.get(row["block"])
            if surface is not None:
                out.setdefault(surface, []).append(row["light_raw"])
        if not out:
            names = ", ".join(f"`{b}`" for b in wanted)
            raise LogError(f"{path}: no sample was taken in a block named {names} (use "
                           "--white/--black/--gray BLOCK to say which block stood over which "
                           "surface)")
    else:
        for row in read_table(path, ("surface", "raw"), parse={"surface": choice(*SURFACES), "raw": RAW}):
            out.setdefault(row["surface"], []).append(row["raw"])
    for s in ("white", "black"):
        if len(out.get(s, ())) < MIN_SAMPLES:
            raise LogError(f"{path}: {len(out.get(s, ()))} samples over {s}; at least {MIN_SAMPLES} "
                           "are needed over white and over black")
    if "gray" in out and len(out["gray"]) < MIN_SAMPLES:
        raise LogError(f"{path}: {len(out['gray'])} samples over gray; at least {MIN_SAMPLES} are "
                       "needed (or none, for no gray marker)")
    return out


def _level(xs: list[float]) -> Level:
    n = len(xs)
    mean = sum(xs) / n
    sd = math.sqrt(sum((x - mean) ** 2 for x in xs) / (n - 1)) if n > 1 else 0.0
    return Level(mean, sd, n, min(xs), max(xs))


def _smoothed_sd(samples: dict[str, list[float]], window: int) -> float | None:
    """Pooled standard deviation of the moving average of ``window`` samples, per surface around
    its own mean; None when a surface has too few samples for two full windows."""
    total, count = 0.0, 0
    for xs in samples.values():
        if len(xs) < window + 1:
            return None
        acc = sum(xs[:window])
        avgs = [acc / window]
        for i in range(window, len(xs)):
            acc += xs[i] - xs[i - window]
            avgs.append(acc / window)
        m = sum(avgs) / len(avgs)
        total += sum((a - m) ** 2 for a in avgs)
        count += len(avgs) - 1
    return math.sqrt(total / count) if count > 0 else 0.0


def calibrate(samples: dict[str, list[float]]) -> LightCalibration:
    levels = {s: _level(samples[s]) for s in SURFACES if s in samples}
    order = sorted(levels.values(), key=lambda lv: lv.mean)
    gap = min(b.mean - a.mean for a, b in zip(order, order[1:]))
    problems = []
    w, b = levels["white"].mean, levels["black"].mean
    if w == b:
        problems.append("white and black read the same: the sensor cannot tell the line")
    if "gray" in levels and not min(w, b) < levels["gray"].mean < max(w, b):
        problems.append("gray does not read between white and black")
    window, sd = 1, _smoothed_sd(samples, 1) or 0.0
    limit = NOISE_FRACTION * gap
    for n in range(1, MAX_WINDOW + 1):
        got = _smoothed_sd(samples, n)
        if got is None:
            problems.append(f"the noise needs a window longer than the {n - 1} samples the log has "
                            "per surface: log longer")
            break
        window, sd = n, got
        if got <= limit:
            break
    else:
        problems.append(f"even a window of {MAX_WINDOW} samples leaves noise of {sd:.1f} raw units, "
                        f"more than a tenth of the gap between levels ({gap:.1f})")
    return LightCalibration(levels, window, sd, problems)


def _num(x: float) -> str:
    from ..dsl.override import format_number

    return format_number(round(x, 1))


def snippet(cal: LightCalibration, source: str) -> str:
    """The `light { }` block to paste into the strategy, with the figures as comments."""
    lv = cal.levels
    stats = ", ".join(f"{s} {_num(lv[s].mean)} (n {lv[s].n}, sd {lv[s].sd:.1f})"
                      for s in SURFACES if s in lv)
    bounds = ", ".join(f"{k} at {_num(v)}" for k, v in cal.thresholds.items())
    lines = [f"# light calibration from {source}: {stats}",
             f"# thresholds: {bounds}; line-trace target {_num(cal.target)} (`target 50 %`)",
             "light {",
             f"  white     {_num(cal.white)}",
             f"  black     {_num(cal.black)}"]
    if cal.gray is not None:
        lines.append(f"  gray      {_num(cal.gray)}")
    lines.append(f"  smoothing {cal.window}  # moving-average noise {cal.smoothed_sd:.1f} raw units")
    lines.append("}")
    return "\n".join(lines)
