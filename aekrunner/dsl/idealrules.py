"""Lint rules L041..L047: what the plan's ideal run (dsl/ideal.py) shows before any real run.

Each rule reads the ideal runs that the lint context works out once, and reports a block only
where every run that reaches it agrees that something goes wrong there: the ideal robot already
ends the block on its guard, runs over a gray marker, into a garage wall, meets the line square
on, or passes none of a correction's area. A real run can only do worse.
"""

from __future__ import annotations

import math
from collections.abc import Iterator

from .. import plan as P
from . import ast as A
from .courseline import CourseLine, segment_inside, stretches
from .ideal import NEVER, REACH_MM, End, Run, Step, wrap180
from .rules import Finding, LintContext, _paired, rule

SQUARE_DEG = 60.0  # a trace that takes the line up at more than this to it overshoots it
MARKER_EDGE_MM = 5.0  # a sensor that runs over all of a marker but this much at either edge crosses it


def _steps(ctx: LintContext) -> dict[int, list[Step]]:
    """Block index -> its steps in every ideal run that reaches it."""
    out: dict[int, list[Step]] = {}
    for run in ctx.ideal_runs():
        for step in run.steps:
            out.setdefault(step.block.index, []).append(step)
    return out


def _found(ctx: LintContext, step: Step, node, message: str) -> Finding:
    return Finding(node, message, upstream=ctx.ideal_upstream(step))


def _nodes(ctx: LintContext) -> Iterator[tuple[A.Block, P.Block, dict[int, A.Node]]]:
    """Each block with the text's node of each of its plan's end conditions (by id)."""
    for b, blk in _paired(ctx):
        yield b, blk, {id(pc): c for c, pc in zip(ctx.until(b), blk.conditions)}


def _at(x: float, y: float) -> str:
    return f"(x {x:.0f} mm, y {y:.0f} mm)"


def _why(e: End, way: End) -> str | None:
    """Why an end that was meant to come first did not, in words, or None."""
    c = e.condition
    if c is None or e is way or isinstance(c, P.TimeEnd):
        return None
    if e.lo == NEVER:
        return f"`{c.text}` never holds ({e.why})" if e.why else None
    if e.lo > way.lo:
        behind = f" ({e.why})" if e.why else ""
        if isinstance(way.condition, P.TimeEnd):
            seconds = way.condition.time_ms / 1000
            return (f"`{c.text}` holds only {e.lo:.0f} mm on{behind}, and in {seconds:g} s the "
                    f"robot drives at most {way.hi:.0f} mm at the block's speed")
        return f"`{c.text}` holds only {e.lo:.0f} mm on{behind}"
    return None


# ---- L041 -----------------------------------------------------------------------------------

@rule("L041", "ideal-run-fails", "a block whose ideal run (the robot exactly on its line and its "
      "aim) already ends on its guard, aborts, drives off the field or never ends",
      "check the blocks before it: an area copied from another block, two blocks swapped or one "
      "deleted leave the robot where this block cannot end as meant (docs/rules/L041.md)",
      needs_map=True)
def ideal_run_fails(ctx: LintContext) -> Iterator[Finding]:
    steps = _steps(ctx)
    for b, blk, nodes in _nodes(ctx):
        failed = [s for s in steps.get(blk.index, ()) if s.failure is not None]
        if not failed:
            continue
        step = failed[0]
        way = step.way
        where = f"in the plan's ideal run, block `{b.name}` (from {_at(step.start.x, step.start.y)})"
        reasons = [r for e in step.ends if (r := _why(e, way)) is not None]
        because = f": {'; '.join(reasons)}" if reasons else ""
        c = way.condition
        node = nodes.get(id(c), b.name_span) if c is not None else b.name_span
        if step.failure == "never":
            yield _found(ctx, step, b.name_span, f"{where} never ends{because}")
        elif step.failure == "off the field":
            yield _found(ctx, step, b.name_span, f"{where} drives off the field before any of "
                                                 f"its ends holds{because}")
        elif step.failure == "guard":
            assert c is not None
            yield _found(ctx, step, node, f"{where} ends on its guard `{c.text}{_branch(c)}`{because}")
        else:
            what = f"`{c.text}{_branch(c)}`" if c is not None else "its goal"
            then = "" if step.goes_to == P.ABORT else ", and the run goes on to abort"
            yield _found(ctx, step, node, f"{where} ends by {what}{then}{because}")


def _branch(c: P.EndCondition) -> str:
    if c.branch is None:
        return ""
    if c.branch.index == P.ABORT:
        return f' -> abort "{c.branch.reason}"' if c.branch.reason else " -> abort"
    return f" -> {c.branch.label}"


# ---- L042 -----------------------------------------------------------------------------------


@rule("L042", "trace-over-marker", "a line trace whose sensor runs over a gray marker from edge "
      "to edge, where the light reads neither the line nor the floor",
      "cross the marker with a `navigate` or `straight` and trace again after it, or end the "
      "trace before it (docs/rules/L042.md)", needs_map=True)
def trace_over_marker(ctx: LintContext) -> Iterator[Finding]:
    m = ctx.map
    runs = ctx.ideal_runs()
    if m is None or m.paint is None or not runs:
        return
    steps = _steps(ctx)
    line = _line(runs)
    if line is None:
        return
    marks = [(name, found) for name, poly in m.paint.markers if (found := stretches(line, poly))]
    ahead = runs[0].world.sensor_ahead_mm if runs[0].world is not None else 0.0
    for b, blk, _ in _nodes(ctx):
        for step in steps.get(blk.index, ()):
            if step.path is None or step.failure is not None:  # L041 reports a failed step
                continue
            p0, p1 = step.path[0] + ahead, step.path[1] + ahead
            hit = next((name for name, found in marks for enter, leave in found
                        if _covers(p0, p1, enter + MARKER_EDGE_MM, leave - MARKER_EDGE_MM,
                                   line.length_mm if line.closed else None)), None)
            if hit is not None:
                yield _found(ctx, step, b.name_span, f"block `{b.name}` traces over the gray marker "
                                           f"\"{hit}\": on gray the light reads about the middle "
                                           f"of white and black, and the trace steers by that "
                                           f"steady error instead of the line's edge")
                break


def _line(runs: list[Run]) -> CourseLine | None:
    return runs[0].world.line if runs and runs[0].world is not None else None


def _covers(a0: float, a1: float, b0: float, b1: float, lap: float | None) -> bool:
    """Whether the way a0..a1 runs over all of b0..b1 (on a lap, b shifted by a lap either way)."""
    shifts = (0.0, lap, -lap) if lap else (0.0,)
    return b0 <= b1 and any(a0 <= b0 + s and b1 + s <= a1 for s in shifts)


def _overlap(a0: float, a1: float, b0: float, b1: float, lap: float | None) -> bool:
    if b1 < b0:
        return False
    shifts = (0.0, lap, -lap) if lap else (0.0,)
    return any(a0 <= b1 + s and b0 + s <= a1 for s in shifts)


# ---- L043 -----------------------------------------------------------------------------------


def _walls(m, side: str) -> list[tuple[str, float, float, float, float]]:
    """The garage's walls of the course ``side``: (which, x0, y0, x1, y1), all but its door."""
    g, door = m.garages.get(side), m.garage_doors.get(side)
    if g is None or door is None:
        return []
    x0, x1 = min(g.x1, g.x2), max(g.x1, g.x2)
    y0, y1 = min(g.y1, g.y2), max(g.y1, g.y2)
    sides = {"-x": (x0, y0, x0, y1), "+x": (x1, y0, x1, y1), "-y": (x0, y0, x1, y0),
             "+y": (x0, y1, x1, y1)}
    return [(f"{k} wall", *seg) for k, seg in sides.items() if k != door]


def _crosses(a: tuple[float, float, float, float], b: tuple[float, float, float, float]) -> bool:
    """Whether two segments meet."""
    (ax, ay, bx, by), (cx, cy, dx, dy) = a, b

    def side(px, py, qx, qy, rx, ry) -> float:
        return (qx - px) * (ry - py) - (qy - py) * (rx - px)

    d1, d2 = side(cx, cy, dx, dy, ax, ay), side(cx, cy, dx, dy, bx, by)
    d3, d4 = side(ax, ay, bx, by, cx, cy), side(ax, ay, bx, by, dx, dy)
    return d1 * d2 < 0 and d3 * d4 < 0


@rule("L043", "drives-into-wall", "a `navigate` or `straight` whose ideal way runs through a "
      "garage wall", "come in through the garage's open side: end the block before it on the "
      "line further from the wall, or aim at the door's middle (docs/rules/L043.md)",
      needs_map=True)
def drives_into_wall(ctx: LintContext) -> Iterator[Finding]:
    m = ctx.map
    side = ctx.strategy.course.side if ctx.strategy.course else None
    if m is None or side is None:
        return
    walls = _walls(m, side)
    steps = _steps(ctx)
    for b, blk, _ in _nodes(ctx):
        for step in steps.get(blk.index, ()):
            if step.segment is None:
                continue
            hit = next((w for w in walls if _crosses(step.segment, w[1:])), None)
            if hit is not None:
                x0, y0, x1, y1 = step.segment
                yield _found(ctx, step, b.name_span,
                             f"block `{b.name}` drives into the garage's {hit[0]}: in the plan's "
                             f"ideal run its way from {_at(x0, y0)} to {_at(x1, y1)} runs through it")
                break


# ---- L044 -----------------------------------------------------------------------------------


@rule("L044", "joins-line-square", "a line trace that takes the line up at more than 60 degrees "
      "to it in the plan's ideal run, or where a drive met the line that square on",
      "come in at 45 degrees or less: turn before the drive that looks for the line "
      "(docs/rules/L044.md)", needs_map=True)
def joins_line_square(ctx: LintContext) -> Iterator[Finding]:
    steps = _steps(ctx)
    for b, blk, _ in _nodes(ctx):
        for s in steps.get(blk.index, ()):
            if s.joined_at_deg is None:
                continue
            at = _at(s.start.x, s.start.y)
            if s.met is not None and s.met[1] > SQUARE_DEG and s.met[0] != b.name:
                yield _found(ctx, s, b.name_span,
                             f"block `{b.name}` takes up the line where block `{s.met[0]}` met it at "
                             f"{s.met[1]:.0f} degrees to it in the plan's ideal run, and the robot "
                             f"turned on the spot there (to {s.start.heading:.0f} deg at {at}): a "
                             f"balancing robot that meets the line square on runs over it, and a "
                             f"turn on the line leaves it unsettled and often on the wrong side")
                break
            if s.joined_at_deg > SQUARE_DEG:
                yield _found(ctx, s, b.name_span,
                             f"block `{b.name}` takes up the line at {s.joined_at_deg:.0f} degrees "
                             f"to it in the plan's ideal run: the robot heads "
                             f"{s.start.heading:.0f} deg at {at}; a balancing robot that meets the "
                             f"line that square on runs over it before the trace can turn")
                break


# ---- L046 -----------------------------------------------------------------------------------


@rule("L046", "trace-from-far-side", "a line trace that starts with its sensor on the white of "
      "the line's other side than the edge it traces", "trace the edge on the side the robot comes "
      "from, or aim the drive before it at that side (docs/rules/L046.md)", needs_map=True)
def trace_from_far_side(ctx: LintContext) -> Iterator[Finding]:
    """A left-edge trace keeps white on its left: started on the right of the line it sees white,
    steers right to find black, away from the line."""
    m = ctx.map
    half = m.paint.width_mm / 2 if m is not None and m.paint is not None else 10.0
    steps = _steps(ctx)
    for b, blk, _ in _nodes(ctx):
        if not isinstance(blk.method, P.Trace):
            continue
        edge = blk.method.edge
        for s in steps.get(blk.index, ()):
            if s.side is None or abs(s.side) <= half or (s.side > 0) == (edge == "left"):
                continue
            where = "left" if s.side > 0 else "right"
            yield _found(ctx, s, b.name_span,
                         f"block `{b.name}` traces the line's {edge} edge, but in the plan's ideal "
                         f"run its sensor starts {abs(s.side):.0f} mm to the {where} of the line's "
                         f"centre, on the white of its {where} side: the trace steers away from "
                         f"the line to find black")
            break


# ---- L047 -----------------------------------------------------------------------------------

AIM_BEHIND_DEG = 120.0  # a navigate whose aim is further round than this must turn about first


@rule("L047", "aim-behind", "a `navigate` whose aim lies behind the robot when the block starts "
      "in the plan's ideal run", "turn to face the aim first, or check the order of the blocks "
      "(docs/rules/L047.md)", needs_map=True)
def aim_behind(ctx: LintContext) -> Iterator[Finding]:
    """A navigate steers on its bearing error while it drives at its speed: an aim behind the
    robot makes it drive a loop, wider the faster it goes, through whatever is beside it."""
    steps = _steps(ctx)
    for b, blk, _ in _nodes(ctx):
        m = blk.method
        if not isinstance(m, P.Navigate):
            continue
        for s in steps.get(blk.index, ()):
            bearing = math.degrees(math.atan2(m.y - s.start.y, m.x - s.start.x))
            off = abs(wrap180(bearing - s.start.heading))
            if off > AIM_BEHIND_DEG and math.hypot(m.x - s.start.x, m.y - s.start.y) > REACH_MM:
                yield _found(ctx, s, b.name_span,
                             f"block `{b.name}` aims {off:.0f} degrees away from where the robot "
                             f"faces in the plan's ideal run (it heads {s.start.heading:.0f} deg at "
                             f"{_at(s.start.x, s.start.y)}, the aim is at {_at(m.x, m.y)}): it "
                             f"must turn about while it drives, in a loop")
                break


# ---- L045 -----------------------------------------------------------------------------------


@rule("L045", "correction-out-of-reach", "a block whose `correct` points all lie off the way of "
      "its ideal run, so that none of them can fire in it",
      "list the corrections in the block that drives through their areas (docs/rules/L045.md)",
      needs_map=True)
def correction_out_of_reach(ctx: LintContext) -> Iterator[Finding]:
    """A block may list more points than one run passes (a join that varies from run to run); a
    block none of whose points any of its ideal runs passes lists another block's points."""
    plan = ctx.plan
    runs = ctx.ideal_runs()
    if plan is None or not runs:
        return
    line = _line(runs)
    steps = _steps(ctx)
    for b, blk, _ in _nodes(ctx):
        mine = [s for s in steps.get(blk.index, ()) if s.failure is None]
        areas = [plan.corrections[n].area for n in blk.corrections if n in plan.corrections]
        if not mine or not areas or any(_passes(s, a, line) for s in mine for a in areas):
            continue
        field = next((f for f in b.fields if isinstance(f, A.CorrectField)), None)
        s = mine[0]
        names = ", ".join(blk.corrections)
        areas_are = f"the area of {names} is" if len(blk.corrections) == 1 else f"the areas of {names} are"
        yield _found(ctx, s, field if field is not None else b.name_span,
                     f"no correction of block `{b.name}` can fire in it: in the plan's ideal run "
                     f"the block runs from {_at(s.start.x, s.start.y)} to {_at(s.end.x, s.end.y)}, "
                     f"and {areas_are} not on that way")


def _passes(step: Step, area, line) -> bool:
    if step.path is not None and line is not None:
        p0, p1 = step.path[0], step.path[1] + step.end.slack  # a `time` end: it may run further
        lap = line.length_mm if line.closed else None
        return any(_overlap(p0, p1, enter, leave, lap) for enter, leave in stretches(line, area, REACH_MM))
    if step.segment is not None:
        x0, y0, x1, y1 = step.segment
        return segment_inside(x0, y0, x1, y1, area, REACH_MM) is not None
    return True  # a turn or a stop: it passes where it stands, which the rule does not judge


def _named(field: A.CorrectField, name: str) -> A.Node | A.Span:
    return next((span for n, span in zip(field.names, field.name_spans) if n == name), field)
