"""`aek calibrate light`, `aek calibrate color` and `aek calibrate odometry` on the command line.

Exit status: 0 when the calibration is sound and its snippet is printed; 1 when it was computed
but is not to be trusted (gray not between white and black, noise too high, a sample the printed
hue ranges would misread, a fit that does not converge or cannot tell the parameters apart: the
snippet is still printed, with the problems on stderr); 2 on a usage error or a log that cannot be
read (file, line and column named).
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

from ..textsafe import to_stderr

IDENT = re.compile(r"(?!\d)\w+")


def add_arguments(p: argparse.ArgumentParser) -> None:
    sub = p.add_subparsers(dest="what", metavar="WHAT", required=True)
    light = sub.add_parser("light", help="light levels, thresholds, target and smoothing window",
                           description="Light calibration from raw samples over white, black and "
                                       "gray: a `surface,raw` CSV file, or an `aek run` directory "
                                       "or trace.csv whose blocks stood over each surface.")
    light.add_argument("log", metavar="LOG")
    for s in ("white", "black", "gray"):
        light.add_argument(f"--{s}", metavar="NAME",
                           help=f"in an `aek run` trace: the block that stood over {s}, by name, "
                                f"or as SECTION.\"NAME\" when two sections have a block of that "
                                f"name (default: `{s}`)")
    color = sub.add_parser("color", help="the colour sensor's hue ranges, least saturation and "
                                          "brightness",
                           description="Colour calibration from colour-sensor samples over red, "
                                       "yellow, green, blue (any of them) and white: a "
                                       "`surface,r,g,b` or `surface,hue,saturation,brightness` CSV "
                                       "file, or an `aek run` directory or trace.csv whose blocks "
                                       "stood over each surface.")
    color.add_argument("log", metavar="LOG")
    for s in ("red", "yellow", "green", "blue", "white"):
        color.add_argument(f"--{s}", metavar="NAME",
                           help=f"in an `aek run` trace: the block that stood over {s}, by name, "
                                f"or as SECTION.\"NAME\" when two sections have a block of that "
                                f"name (default: `{s}`, if the run has such a block)")
    odo = sub.add_parser("odometry", help="fit the wheel radius and the half tread",
                         description="Fit the wheel radius and half tread by least squares from "
                                     "the encoder log of a run and the known coordinates of the "
                                     "points it passed.")
    odo.add_argument("log", metavar="LOG", help="an `aek run --out` directory, or an encoder CSV "
                                                 "file `t_ms,enc_left,enc_right`")
    odo.add_argument("--points", metavar="CSV", help="known points `t_ms,name,x,y,heading` with a "
                                                     "`start` row (required for a CSV log)")
    odo.add_argument("--strategy", metavar="FILE", help="the strategy: the coordinates of its "
                                                        "correction points, and its profile as the "
                                                        "starting guess")
    odo.add_argument("--profile", help="the profile to start from and extend (default: the one "
                                       "the run used, else the strategy's first)")
    odo.add_argument("--name", default="calibrated", help="name of the printed profile")
    odo.add_argument("--heading-weight", type=float, default=10.0, metavar="MM",
                     help="how many mm of position error one degree of heading error weighs "
                          "(default 10)")


def _fail(message: str) -> int:
    to_stderr(f"aek calibrate: {message}")
    return 2


def run(args: argparse.Namespace) -> int:
    from .logs import LogError

    try:
        return {"light": light, "color": color, "odometry": odometry}[args.what](args)
    except LogError as exc:
        return _fail(str(exc))


def light(args: argparse.Namespace) -> int:
    from .light import calibrate, read_samples, snippet

    path = Path(args.log)
    samples = read_samples(path, {"white": args.white, "black": args.black, "gray": args.gray})
    cal = calibrate(samples)
    print(snippet(cal, path.name))
    return _problems(cal.problems)


def color(args: argparse.Namespace) -> int:
    from .color import SURFACES, calibrate, read_samples, snippet

    path = Path(args.log)
    samples = read_samples(path, {s: getattr(args, s) for s in SURFACES})
    cal = calibrate(samples)
    print(snippet(cal, path.name))
    return _problems(cal.problems)


def _problems(problems: list[str]) -> int:
    for p in problems:
        to_stderr(f"aek calibrate: warning: {p}")
    return 1 if problems else 0


def odometry(args: argparse.Namespace) -> int:
    from .odometry import fit, read_encoder_log, read_points, read_run_dir

    if not _is_name(args.name):
        return _fail(f"--name `{args.name}` is not a profile name: letters, digits and _, not "
                     "starting with a digit")
    if args.heading_weight <= 0:
        return _fail("--heading-weight must be positive")
    path = Path(args.log)
    plan = None
    if args.strategy:
        plan, status = _plan(args.strategy)
        if plan is None:
            return status
    if path.is_dir():
        log, start, points, summary = read_run_dir(path, plan.corrections if plan else None)
        if plan is None and not args.points:
            return _fail("a run directory needs --strategy (the coordinates of its correction "
                         "points) or --points")
        used = summary.get("profile")
    else:
        if not args.points:
            return _fail(f"{path}: a CSV log needs --points (t_ms,name,x,y,heading)")
        log, used = read_encoder_log(path), None
    if args.points:
        start, points = read_points(Path(args.points))
    profile_name = args.profile or (used if plan and used in plan.profiles else None) or \
        (plan.default_profile if plan else None)
    if plan is not None and profile_name not in plan.profiles:
        return _fail(f"unknown profile `{profile_name}`; the strategy has " + ", ".join(plan.profiles))
    if plan is not None:
        prof = plan.profiles[profile_name]
        r0, d0 = prof.wheel_radius_mm, prof.half_tread_mm
    else:
        r0, d0 = 40.0, 81.0  # the language's defaults
    if not points:
        return _fail("no known point was passed: the run applied no absolute correction"
                     if path.is_dir() and not args.points else "the points file has no point")
    result = fit(log, start, points, r0, d0, heading_weight=args.heading_weight)
    print(render(result, profile_name, args.name))
    return _problems(result.problems)


def _is_name(name: str) -> bool:
    """Whether ``profile NAME { }`` parses: an identifier (a keyword is a name there too)."""
    from ..dsl.parse import parse_text

    if not IDENT.fullmatch(name):
        return False
    result = parse_text(f'strategy "n"\nprofile {name} {{\n}}\n', "<name>")
    return not any(d.code.startswith("E1") for d in result.diagnostics)


def _plan(path: str):
    """(plan, 0), or (None, exit code) for a strategy that cannot be used."""
    from ..common import load_strategy
    from ..dsl.compile import compile_plan
    from ..dsl.render import render_text

    item = load_strategy(path)
    if not item.ok:
        sys.stderr.write(render_text(item.diagnostics, item.sources) + "\n")
        to_stderr(f"aek calibrate: {item.path} has errors; fix them first (`aek check`)")
        return None, 2 if item.unreadable else 1
    assert item.checked is not None  # ok: it parsed
    return compile_plan(item.checked), 0


def render(f, base: str | None, name: str) -> str:
    from ..dsl.override import format_number

    r0, d0 = f.initial
    lines = [f"# odometry fit from {len(f.residuals)} known points, {f.iterations} iterations: "
             f"rms residual {f.rms_before:.1f} -> {f.rms_after:.1f} mm",
             f"# wheel radius {r0:g} -> {f.wheel_radius_mm:.3f} mm ({_change(r0, f.wheel_radius_mm)}), "
             f"half tread {d0:g} -> {f.half_tread_mm:.3f} mm ({_change(d0, f.half_tread_mm)})"]
    for p in f.residuals:
        errs = ", ".join(f"{k.split('_')[0]} {v + 0.0:+.{2 if k.endswith('deg') else 1}f} "
                         f"{'deg' if k.endswith('deg') else 'mm'}"
                         for k, v in p.items() if k not in ("name", "t_s"))
        lines.append(f"#   {p['name']} at {p['t_s']:g} s: {errs}")
    head = f"profile {name}" + (f" extends {base}" if base and base != name else "") + " {"
    lines += [head,
              f"  wheel_radius {format_number(round(f.wheel_radius_mm, 3))} mm",
              f"  half_tread   {format_number(round(f.half_tread_mm, 3))} mm",
              "}"]
    return "\n".join(lines)


def _change(a: float, b: float) -> str:
    return f"{100 * (b - a) / a:+.2f} %"
