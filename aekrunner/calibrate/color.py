"""Colour calibration: the colour sensor's hue ranges and its least saturation and brightness,
from samples taken over each colour (and, optionally, over the white floor or band).

Hue is an angle, so each colour's samples are summed as unit vectors: their circular mean is the
colour's centre and their deviations from it (wrapped to ±180°) its spread. The range is the span
of the samples widened on both sides by a margin, 10° or three standard deviations, whichever is
wider, and it runs through 0 where the colour does (red). Two measured ranges that would overlap
are split at the midpoint between their centres; a measured range that would reach into the
default range of a colour not measured stops at that range's edge, since the default stands. The
least saturation and the least brightness lie midway between the colour samples' least and the
white samples' greatest saturation (0 without white), and the colour samples' least brightness
and 0, as `aek calibrate light` puts its thresholds midway between levels. Last, the printed
figures are put to the runtime's own classification (`runtime.light.HueClasses`): a colour sample
that would not read as its colour, or a white one that would read as a colour, is a problem.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from ..plan import DEFAULT_HUES, Hue
from ..runtime.light import COLOR_CODES, RGB_FULL, HueClasses, hsv
from .logs import LogError, Parser, block_surfaces, check_log_file, choice, number, read_table, run_dir_files

COLOURS = ("red", "yellow", "green", "blue")
"""The colours told by their hue, in the order the runtime checks their ranges."""
SURFACES = (*COLOURS, "white")
MIN_SAMPLES = 5
HUE_MARGIN_DEG = 10.0
HUE_SDS = 3.0
MIN_GAP_PCT = 10.0
"""A colour whose least saturation is within this of white's greatest (of 0 without white), or
whose least brightness is this dark, is hardly told apart: a problem."""
DEFAULTS: dict[str, Hue] = {h.name: h for h in DEFAULT_HUES}

Sample = tuple[float, float, float]
"""(hue in degrees, saturation %, brightness %)."""


def _bounded(low: float, high: float, what: str) -> Parser:
    def parse(text: str) -> float:
        v = number(text)
        if not low <= v <= high:
            raise ValueError(text)
        return v

    return Parser(parse, what)


RGB = _bounded(0.0, RGB_FULL, f"a raw count from 0 to {RGB_FULL:g} (the colour sensor's channel)")
HUE = _bounded(0.0, 360.0, "a hue from 0 to 360 degrees")
PCT = _bounded(0.0, 100.0, "a percentage from 0 to 100")
COLOUR_COLUMNS = ("hue", "saturation", "brightness")


def _header(path: Path) -> list[str]:
    try:
        with path.open(encoding="utf-8-sig") as fh:
            return [h.strip() for h in fh.readline(64 * 1024).split(",")]
    except (OSError, UnicodeDecodeError):
        return []  # read_table reports it properly


def read_samples(path: Path, blocks: dict[str, str | None] | None = None) -> dict[str, list[Sample]]:
    """Colour-sensor samples by surface, in log order: from a `surface,r,g,b` or a
    `surface,hue,saturation,brightness` CSV file, or from the trace of `aek run` (a run directory
    or its trace.csv), where the blocks say the surface.

    ``blocks`` maps a surface to the block that stood over it (None or missing: the block named
    like the surface, if the run has one); see ``logs.block_surfaces``."""
    if path.is_dir():
        path = run_dir_files(path)[0]
    check_log_file(path)
    header = _header(path)
    out: dict[str, list[Sample]] = {}
    given = {s: b for s, b in (blocks or {}).items() if b is not None}
    where: dict[str, str] = {}
    if "surface" not in header and "block" in header:
        missing = [c for c in COLOUR_COLUMNS if c not in header]
        if missing:
            raise LogError(f"{path}: the trace has no {', '.join(f'`{c}`' for c in missing)} column: "
                           "the run did not read the colour sensor. A strategy reads it when it names "
                           "a colour in a `color` end (`until color blue`) or sets a hue range in its "
                           "`light` block")
        rows = read_table(path, ("block", *COLOUR_COLUMNS),
                          parse={"block": str, "hue": HUE, "saturation": PCT, "brightness": PCT})
        by_block, wanted, known = block_surfaces(path, rows, SURFACES, given,
                                                 optional=lambda s: s not in given)
        for row in rows:
            surface = by_block.get(row["block"])
            if surface is not None:
                out.setdefault(surface, []).append((row["hue"], row["saturation"], row["brightness"]))
        where = {s: f" (block `{given.get(s, s)}`)" for s in SURFACES}
        if not any(c in out for c in COLOURS):
            named = ", ".join(f"`{b}`" for b in wanted) or "none"
            raise LogError(f"{path}: no sample was taken over a colour: the blocks looked for are "
                           + ", ".join(f"`{given.get(s, s)}`" for s in COLOURS)
                           + f", and those with samples {named} (use --red/--yellow/--green/--blue "
                           "NAME to say which block stood over which colour; the trace's blocks: "
                           + (", ".join(f"`{n}`" for n in known) or "none") + ")")
    elif any(c in header for c in COLOUR_COLUMNS):
        parse: dict[str, Callable[[str], object]] = {"surface": choice(*SURFACES), "hue": HUE,
                                                     "saturation": PCT, "brightness": PCT}
        for row in read_table(path, ("surface", *COLOUR_COLUMNS), parse=parse):
            out.setdefault(row["surface"], []).append((row["hue"], row["saturation"], row["brightness"]))
    else:
        parse = {"surface": choice(*SURFACES), "r": RGB, "g": RGB, "b": RGB}
        for row in read_table(path, ("surface", "r", "g", "b"), parse=parse):
            out.setdefault(row["surface"], []).append(hsv(row["r"], row["g"], row["b"]))
    if not any(c in out for c in COLOURS):
        raise LogError(f"{path}: no sample over a colour; at least one of red, yellow, green and "
                       "blue is needed (white alone sets no hue range)")
    for s in SURFACES:
        n = len(out.get(s, ()))
        if 0 < n < MIN_SAMPLES or (n == 0 and s in given):
            raise LogError(f"{path}: {n} samples over {s}{where.get(s, '')}; at least {MIN_SAMPLES} "
                           "are needed over each surface given")
    return out


def wrap(deg: float) -> float:
    """``deg`` as an angle from -180 (excluded) to 180."""
    d = math.fmod(deg, 360.0)
    if d > 180.0:
        d -= 360.0
    elif d <= -180.0:
        d += 360.0
    return d


@dataclass(frozen=True)
class Spread:
    """The hue of one colour's samples: circular mean, and deviations from it."""

    centre: float
    sd: float
    low: float  # the least deviation from the centre, degrees (<= 0)
    high: float  # the greatest (>= 0)
    n: int
    saturation: tuple[float, float]  # least, greatest
    brightness: tuple[float, float]

    @property
    def margin(self) -> float:
        return max(HUE_MARGIN_DEG, HUE_SDS * self.sd)


def spread(samples: list[Sample]) -> Spread:
    hues = [h for h, _, _ in samples]
    sx = sum(math.cos(math.radians(h)) for h in hues)
    sy = sum(math.sin(math.radians(h)) for h in hues)
    centre = math.degrees(math.atan2(sy, sx)) % 360.0 if (sx, sy) != (0.0, 0.0) else hues[0]
    devs = [wrap(h - centre) for h in hues]
    n = len(devs)
    mean = sum(devs) / n
    sd = math.sqrt(sum((d - mean) ** 2 for d in devs) / (n - 1)) if n > 1 else 0.0
    sats = [s for _, s, _ in samples]
    vals = [v for _, _, v in samples]
    return Spread(centre, sd, min(devs), max(devs), n, (min(sats), max(sats)), (min(vals), max(vals)))


@dataclass
class ColourCalibration:
    spreads: dict[str, Spread]  # every surface given, white included
    ranges: dict[str, tuple[float, float]]  # the measured colours: (from, to) degrees
    saturation: float
    brightness: float
    notes: list[str] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)

    def hues(self) -> list[tuple[str, float, float]]:
        """Every colour's range as the strategy with this snippet has it, in the runtime's order."""
        return [(c, *self.ranges[c]) if c in self.ranges else (c, DEFAULTS[c].lo_deg, DEFAULTS[c].hi_deg)
                for c in COLOURS]

    def classes(self) -> HueClasses:
        return HueClasses(self.hues(), self.saturation, self.brightness)


@dataclass
class _Range:
    """A range as offsets from its centre: from ``centre + low`` to ``centre + high``."""

    centre: float
    low: float
    high: float


def _split(a: _Range, b: _Range, fixed_b: bool) -> list[float]:
    """Make ``a`` and ``b`` not overlap, either way round the circle: at the midpoint between their
    centres, or, when ``b`` is ``fixed_b`` (a default that stands), at ``b``'s edge. The hues
    (degrees, 0 to 360) where they were split."""
    d = wrap(b.centre - a.centre)
    cuts = []
    for dd in (d, d - 360.0 if d > 0 else d + 360.0):  # b ahead of a this way round, by dd
        if dd > 0 and a.high > dd + b.low:
            a.high = dd + b.low if fixed_b else min(a.high, dd / 2)
            if not fixed_b:
                b.low = max(b.low, -dd / 2)
            cuts.append((a.centre + a.high) % 360.0)
        elif dd < 0 and a.low < dd + b.high:
            a.low = dd + b.high if fixed_b else max(a.low, dd / 2)
            if not fixed_b:
                b.high = min(b.high, -dd / 2)
            cuts.append((a.centre + a.low) % 360.0)
    return cuts


def _default_range(name: str) -> _Range:
    h = DEFAULTS[name]
    width = (h.hi_deg - h.lo_deg) % 360.0
    return _Range((h.lo_deg + width / 2) % 360.0, -width / 2, width / 2)


def _deg(x: float) -> str:
    from ..dsl.override import format_number

    return format_number(round(x, 1) + 0.0)


def _printed(deg: float) -> float:
    """A range's end as printed, to 0.1°, from 0 to 360 (360 as the end of a range through 0)."""
    return round(deg % 360.0, 1) + 0.0


def _threshold(least: float, floor: float) -> float:
    """Midway between ``floor`` and ``least``, rounded down to the 0.1 that is printed."""
    return max(0.0, math.floor((floor + least) / 2 * 10) / 10)


def calibrate(samples: dict[str, list[Sample]]) -> ColourCalibration:
    spreads = {s: spread(samples[s]) for s in SURFACES if s in samples}
    measured = [c for c in COLOURS if c in spreads]
    problems: list[str] = []
    notes: list[str] = []
    ranges: dict[str, _Range] = {}
    for c in measured:
        sp = spreads[c]
        low, high = sp.low - sp.margin, sp.high + sp.margin
        if high - low >= 359.0:
            problems.append(f"the {c} samples' hues scatter over {sp.high - sp.low:.0f} deg: the sensor "
                            f"cannot tell {c} by its hue")
            low, high = -179.0, 179.0
        ranges[c] = _Range(sp.centre, low, high)
    for i, a in enumerate(measured):
        for b in measured[i + 1:]:
            if abs(wrap(spreads[a].centre - spreads[b].centre)) < 1e-9:
                problems.append(f"{a} and {b} read the same hue ({_deg(spreads[a].centre)} deg)")
            else:
                for cut in _split(ranges[a], ranges[b], fixed_b=False):
                    notes.append(f"{a}|{b}: the widened ranges overlapped; split at {_deg(cut)} deg, "
                                 "midway between their centres")
    for a in measured:
        for b in COLOURS:
            if b in measured:
                continue
            fixed = _default_range(b)
            if fixed.low <= wrap(spreads[a].centre - fixed.centre) <= fixed.high:
                problems.append(f"the {a} samples' hue ({_deg(spreads[a].centre)} deg) lies in the "
                                f"default {b} range; measure {b} too (--{b}) to split the two")
            elif _split(ranges[a], fixed, fixed_b=True):
                h = DEFAULTS[b]
                notes.append(f"{a} stops at the default {b} range ({_deg(h.lo_deg)} deg .. "
                             f"{_deg(h.hi_deg)} deg)")
    printed = {c: (_printed(r.centre + r.low) % 360.0, _printed(r.centre + r.high))
               for c, r in ranges.items()}

    least_sat = min(spreads[c].saturation[0] for c in measured)
    least_val = min(spreads[c].brightness[0] for c in measured)
    white = spreads.get("white")
    most_white = white.saturation[1] if white else 0.0
    if white and most_white >= least_sat:
        problems.append(f"the white samples are as saturated as the colours' (up to {most_white:.1f} % "
                        f"over white, down to {least_sat:.1f} % over a colour): no saturation tells "
                        "them apart")
    elif least_sat - most_white < MIN_GAP_PCT:
        problems.append(f"the colours' least saturation, {least_sat:.1f} %, is within "
                        f"{MIN_GAP_PCT:g} % of " + (f"the white samples' greatest, {most_white:.1f} %"
                                                     if white else "grey")
                        + ": a reading of it can hardly be told from white")
    if least_val < MIN_GAP_PCT:
        problems.append(f"the colours' least brightness, {least_val:.1f} %, is under {MIN_GAP_PCT:g} %: "
                        "too dark to tell its hue")
    cal = ColourCalibration(spreads, printed, _threshold(least_sat, most_white),
                            _threshold(least_val, 0.0), notes, problems)
    problems.extend(_misread(cal, samples))
    return cal


def _misread(cal: ColourCalibration, samples: dict[str, list[Sample]]) -> list[str]:
    """What the runtime, with the printed figures, would read wrong among the samples."""
    classes = cal.classes()
    names = {code: name for name, code in COLOR_CODES.items()}
    out = []
    for s in SURFACES:
        if s not in samples:
            continue
        want = COLOR_CODES[s] if s in COLOURS else -1
        wrong: dict[str, int] = {}
        for h, sat, v in samples[s]:
            got = classes.classify(h, sat, v)
            if got != want:
                what = names[got] if got >= 0 else "no colour"
                wrong[what] = wrong.get(what, 0) + 1
        if wrong:
            how = ", ".join(f"{n} as {w}" for w, n in sorted(wrong.items(), key=lambda kv: -kv[1]))
            out.append(f"{sum(wrong.values())} of the {len(samples[s])} {s} samples would not read as "
                       + (s if s in COLOURS else "no colour (white)") + f" with these figures: {how}")
    return out


def snippet(cal: ColourCalibration, source: str) -> str:
    """The keys of the `light { }` block to paste into the strategy, with the figures as comments."""
    sp = cal.spreads
    stats = []
    for s in SURFACES:
        if s not in sp:
            continue
        x = sp[s]
        hue = (f"hue {_deg(x.centre)} deg (n {x.n}, sd {x.sd:.1f}, "
               f"{_deg((x.centre + x.low) % 360)} .. {_deg((x.centre + x.high) % 360)} deg), ")
        stats.append(f"{s} {hue if s != 'white' else f'(n {x.n}) '}saturation "
                     f"{x.saturation[0]:.1f} .. {x.saturation[1]:.1f} %, brightness "
                     f"{x.brightness[0]:.1f} .. {x.brightness[1]:.1f} %")
    lines = [f"# colour calibration from {source}: " + "; ".join(stats)]
    kept = [c for c in COLOURS if c not in cal.ranges]
    if kept:
        names = kept[0] if len(kept) == 1 else ", ".join(kept[:-1]) + " and " + kept[-1]
        lines.append("# " + names + (" keeps its" if len(kept) == 1 else " keep their")
                     + " default" + ("" if len(kept) == 1 else "s") + ": "
                     + ", ".join(f"{c} {_deg(DEFAULTS[c].lo_deg)} deg .. {_deg(DEFAULTS[c].hi_deg)} deg"
                                 for c in kept))
    lines += [f"# {n}" for n in cal.notes]
    white = sp.get("white")
    least_sat = min(sp[c].saturation[0] for c in cal.ranges)
    least_val = min(sp[c].brightness[0] for c in cal.ranges)
    body = []
    for c in COLOURS:
        if c in cal.ranges:
            lo, hi = cal.ranges[c]
            x = sp[c]
            body.append((c, f"{_deg(lo)} deg .. {_deg(hi)} deg",
                         f"the samples' span widened by {x.margin:.1f} deg"
                         + (", through 0" if lo > hi else "")))
    body.append(("saturation", f"{_deg(cal.saturation)} %",
                 f"midway between {least_sat:.1f} % (the colours' least) and "
                 + (f"{white.saturation[1]:.1f} % (white's greatest)" if white else "0")))
    body.append(("brightness", f"{_deg(cal.brightness)} %",
                 f"midway between {least_val:.1f} % (the colours' least) and 0"))
    width = max(len(k) for k, _, _ in body)
    texts = [f"  {k.ljust(width)} {v}" for k, v, _ in body]
    col = max(len(t) for t in texts)
    lines.append("light {")
    lines += [f"{t.ljust(col)}  # {note}" for t, (_, _, note) in zip(texts, body)]
    lines.append("}")
    return "\n".join(lines)
