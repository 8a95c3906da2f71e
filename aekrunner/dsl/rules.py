"""The lint rules: mistakes that parse and validate but that teams really make.

Each rule is a function registered with its code, name, one-line summary and
help; ``docs/rules/<code>.md`` explains it. Rules see a ``LintContext``: the
validated AST, its symbol tables, the compiled plan (when the strategy has no
errors) and, when the course map is known, the map's facts.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, TypeVar

from .. import plan as P
from ..field import Area, PolygonArea, area_within
from . import ast as A
from . import text as T
from .courseline import CourseLine, nearest, stretches
from .ideal import wrap180
from .kinds import CONDITIONS, METHODS, condition_syntax, method_syntax
from .progress import (
    Bound,
    Known,
    behind,
    least_way,
    progress_at_start,
    progress_most_at_start,
    traces_forward,
)
from .scope import blocks as scoped_blocks
from .scope import conditions as scoped_conditions
from .scope import effective as scoped_effective
from .scope import is_guard, scoped, shared_guards
from .suggest import fold
from .symbols import Pt, RectArea, Values
from .validate import GAINS_FIT_MM, Checked, ramp_dimension

if TYPE_CHECKING:
    from .ideal import Paint, Run, Step


@dataclass(frozen=True)
class MapFacts:
    """What lint needs to know of a course map (the CLI fills it from the simulator's map)."""

    name: str
    width_mm: float
    height_mm: float
    # per course side: points along the line as (x mm, y mm, direction of travel in degrees)
    lines: dict[str, list[tuple[float, float, float]]] = field(default_factory=dict)
    # per course side: the garage's clear inside, where a run that finishes is meant to park
    garages: dict[str, RectArea] = field(default_factory=dict)
    # per course side: the line with each point's progress from the robot's start
    courses: dict[str, CourseLine] = field(default_factory=dict)
    # per course side: the robot's start pose (x mm, y mm, heading deg), for the ideal run
    starts: dict[str, tuple[float, float, float]] = field(default_factory=dict)
    # per course side: the garage's open side, "+x", "-x", "+y" or "-y" (rule L043)
    garage_doors: dict[str, str] = field(default_factory=dict)
    paint: Paint | None = None  # what the light sensor can see on the field (dsl/ideal.py)


@dataclass(frozen=True)
class RobotFacts:
    """What lint needs to know of the robot's balance loop (the CLI fills it from the runtime's
    linear model of the loop, runtime/lqr.py, and the simulator's plant)."""

    # a profile's loop, linearised: how much its worst disturbance grows per balance period
    balance_growth: Callable[[P.Profile], float]
    delay_ms: float  # the sensing and actuation delay that figure assumes
    period_ms: float  # the balance period it is per
    wheel_radius_mm: float | None = None  # the simulated robot's own geometry (rule L040)
    half_tread_mm: float | None = None


@dataclass
class Finding:
    node: A.Node | A.Span
    message: str
    help: str | None = None  # this finding's own help, in place of the rule's
    # a finding of the ideal run (rules L041..L047): the (file, first line, last line) of the
    # blocks its run went through to get there. It is left out when another rule reports
    # something there: the ideal run assumes that those blocks are right.
    upstream: tuple[tuple[str, int, int], ...] | None = None


@dataclass
class LintContext:
    checked: Checked
    plan: P.Plan | None
    map: MapFacts | None
    values: Values
    robot: RobotFacts | None = None
    _defaults: dict[int, dict[str, A.Node]] = field(default_factory=dict, repr=False)
    _bounds: tuple[LineBounds | None] | None = field(default=None, repr=False)  # once worked out
    _ideal: tuple[list[Run]] | None = field(default=None, repr=False)

    @property
    def strategy(self) -> A.Strategy:
        return self.checked.strategy

    def blocks(self) -> Iterator[tuple[A.Section, A.Block]]:
        for item in self.strategy.items:
            if isinstance(item, A.Section):
                for sub in item.items:
                    if isinstance(sub, A.Block):
                        yield item, sub

    def until(self, b: A.Block) -> tuple[A.Condition, ...]:
        """The block's end conditions as the plan has them: its own, then its shared guard's."""
        defaults = self._defaults.get(id(b))
        if defaults is None:
            self._defaults.update({id(blk): d for _, blk, d in scoped_blocks(self.strategy)})
            defaults = self._defaults.get(id(b), {})
        return scoped_conditions(b, defaults)

    def field(self, b: A.Block, kind: str):
        return next((f for f in b.fields if f.kind == kind), None)

    def ideal_runs(self) -> list[Run]:
        """The plan's ideal runs on the map (dsl/ideal.py), worked out once for rules L041..L047;
        none without a plan, a map with the strategy's course, or its paint."""
        if self._ideal is None:
            self._ideal = (_ideal_runs(self),)
        return self._ideal[0]

    def ideal_upstream(self, step: Step) -> tuple[tuple[str, int, int], ...]:
        """The (file, first line, last line) of the blocks that the ideal run of ``step`` went
        through, its own included: a finding of the ideal run is left out when another rule
        faults one of them (Finding.upstream)."""
        spans = {blk.index: b.span for b, blk in _paired(self)}
        for run in self.ideal_runs():
            k = next((k for k, s in enumerate(run.steps) if s is step), None)
            if k is not None:
                passed = run.steps[:k + 1]
                return tuple((spans[s.block.index].file, spans[s.block.index].line,
                              spans[s.block.index].end_line) for s in passed if s.block.index in spans)
        return ()

    def line_bounds(self) -> LineBounds | None:
        """The course's line and, for each item, the least and the most progress along it when
        the item starts (dsl/progress.py): worked out once, for the rules that need them."""
        if self._bounds is None:
            self._bounds = (_line_bounds(self),)
        return self._bounds[0]


@dataclass(frozen=True)
class LineBounds:
    side: str
    line: CourseLine
    least: dict[int, Bound]
    most: dict[int, float | None]


def _line_bounds(ctx: LintContext) -> LineBounds | None:
    found, plan = _course_line(ctx), ctx.plan
    if found is None or plan is None:
        return None
    side, line = found
    least = progress_at_start(plan, line, LINE_NEAR_MM)
    return LineBounds(side, line, least, progress_most_at_start(plan, line, LINE_NEAR_MM, least))


def _ideal_runs(ctx: LintContext) -> list[Run]:
    from .ideal import World, ideal_runs

    found, plan, m = _course_line(ctx), ctx.plan, ctx.map
    if found is None or plan is None or m is None or m.paint is None or found[0] not in m.starts:
        return []
    side, line = found
    world = World(line, m.paint, m.width_mm, m.height_mm, m.starts[side], _mm_per_s_per_speed(ctx),
                  rgb=plan.light.rgb)
    return ideal_runs(plan, world)


@dataclass(frozen=True)
class Rule:
    code: str
    name: str
    summary: str
    help: str
    check: Callable[[LintContext], Iterator[Finding]]
    needs_map: bool = False
    needs_robot: bool = False


RULES: dict[str, Rule] = {}


def rule(code: str, name: str, summary: str, help: str, *, needs_map: bool = False,
         needs_robot: bool = False):
    def register(fn):
        RULES[code] = Rule(code, name, summary, help, fn, needs_map, needs_robot)
        return fn
    return register


# ---- L001: blocks that can run forever -------------------------------------

def _guards(method: str) -> set[str]:
    """The end conditions sure to fire in a block of ``method``, from the kinds' declarations;
    "reached" stands for a method that ends by itself."""
    m = method_syntax(method)
    sure = {k for k in CONDITIONS
            if condition_syntax(k).fires_when in ("always", m.motion)}
    return sure | ({"reached"} if m.ends_itself else set())


GUARDS: dict[str, set[str]] = {m: _guards(m) for m in METHODS}


@rule("L001", "can-run-forever", "a block whose end conditions may all fail to fire",
      "add a guard that always fires, e.g. `time N s -> recover`, branching to a recovery section")
def can_run_forever(ctx: LintContext) -> Iterator[Finding]:
    for _, b in ctx.blocks():
        kinds = {c.kind for c in ctx.until(b)} | (GUARDS[b.method.kind] & {"reached"})
        if kinds and not kinds & GUARDS[b.method.kind]:
            guards = " or ".join(f"`{g}`" for g in sorted(GUARDS[b.method.kind] - {"reached"}))
            yield Finding(b.name_span, f"block `{b.name}` may never end: none of its end conditions "
                                       f"is sure to fire; add {guards}")


# ---- L002 / L003: unreachable targets ----------------------------------------


@rule("L002", "area-misses-target", "an area end condition that the navigation target lies outside",
      "make the area contain the target point, or navigate to a point inside the area")
def area_misses_target(ctx: LintContext) -> Iterator[Finding]:
    for _, b in ctx.blocks():
        if not isinstance(b.method, A.NavigateMethod):
            continue
        target = ctx.values.point(b.method.to)
        if target is None:
            continue
        for c in ctx.until(b):
            if isinstance(c, A.AreaCond):
                area = ctx.values.area(c.area)
                if area is not None and not area.contains(target.x, target.y):
                    yield Finding(c, f"the target ({target.x:g}, {target.y:g}) lies outside this area: "
                                     "the robot may pass beside it and never end the block")


def _area_points(a) -> list[Pt]:
    if isinstance(a, RectArea):
        return [Pt(a.x1, a.y1), Pt(a.x2, a.y2)]
    if isinstance(a, PolygonArea):
        xmin, ymin, xmax, ymax = a.bounds()
        return [Pt(xmin, ymin), Pt(xmax, ymax)]
    return [Pt(a.cx - a.r, a.cy - a.r), Pt(a.cx + a.r, a.cy + a.r)]


@rule("L003", "outside-field", "a target point or area outside the field of the map",
      "check the coordinate against the map (docs/map.md)", needs_map=True)
def outside_field(ctx: LintContext) -> Iterator[Finding]:
    m = ctx.map
    assert m is not None  # needs_map: lint runs it only with a map

    def out(p: Pt) -> bool:
        return not (0 <= p.x <= m.width_mm and 0 <= p.y <= m.height_mm)

    size = f"{m.width_mm:g} x {m.height_mm:g} mm"
    for _, b in ctx.blocks():
        if isinstance(b.method, A.NavigateMethod):
            p = ctx.values.point(b.method.to)
            if p is not None and out(p):
                yield Finding(b.method, f"the target ({p.x:g}, {p.y:g}) is outside the {size} field "
                                        f"of `{m.name}`")
        for c in ctx.until(b):
            if isinstance(c, A.AreaCond):
                a = ctx.values.area(c.area)
                if a is not None and _off_field(a, m):
                    yield Finding(c, f"this area lies wholly outside the {size} field of `{m.name}`")
                elif a is not None and (far := _far_corner(a, m)) is not None:
                    yield Finding(c, f"this area reaches {far}, more than half the field's size "
                                     f"beyond the {size} field of `{m.name}`, where no robot "
                                     "gets: a unit, a digit or a sign wrong?")
    for item in ctx.strategy.items:
        if isinstance(item, A.Correction):
            for f in item.fields:
                if isinstance(f, A.CorrectionWithin):
                    a = ctx.values.area(f.area)
                    if a is not None and _off_field(a, m):
                        yield Finding(f, f"correction `{item.name}` applies outside the field")


def _off_field(a, m: MapFacts) -> bool:
    """True when the area's bounding box does not meet the field at all."""
    lo, hi = _area_points(a)
    x1, x2 = sorted((lo.x, hi.x))
    y1, y2 = sorted((lo.y, hi.y))
    return x2 < 0 or y2 < 0 or x1 > m.width_mm or y1 > m.height_mm


FAR_FRACTION = 0.5
"""How far past the field's edge, as a fraction of its width (or height), an area may reach."""


def _far_corner(a, m: MapFacts) -> str | None:
    """The first coordinate of the area's bounding box that lies more than half the field's width
    (or height) beyond its edge, as `x 42500 mm`; None when there is none. Why so far: an area
    that sticks out over the edge is a common way to write "anywhere past this line" (the shipped
    strategies reach 1 m past it); one that reaches metres past it is a slip of the unit (`cm`
    for `mm`), of a digit or of the sign (`-4500 mm` for `4500 mm`)."""
    lo, hi = _area_points(a)
    for axis, size, values in (("x", m.width_mm, (lo.x, hi.x)), ("y", m.height_mm, (lo.y, hi.y))):
        for v in values:
            if v < -FAR_FRACTION * size or v > (1 + FAR_FRACTION) * size:
                return f"{axis} {v:g} mm"
    return None


# ---- L004-L006: state-machine mistakes ---------------------------------------

STATEFUL = {k for k in CONDITIONS if condition_syntax(k).held}


@rule("L004", "self-branch", "a branch back to its own block on a condition that still holds",
      "branch to a recovery block instead; restarting the block re-fires the same condition at once")
def self_branch(ctx: LintContext) -> Iterator[Finding]:
    for sec, b in ctx.blocks():
        for c in ctx.until(b):
            t = c.branch
            if isinstance(t, A.BlockTarget) and t.name == b.name and t.section in (None, sec.name) \
                    and c.kind in STATEFUL:
                yield Finding(c, f"`{c.kind}` branches back to `{b.name}` itself: when it fires the "
                                 "block restarts, the condition still holds, and the robot makes "
                                 "no progress")


def _graph(plan: P.Plan) -> dict[int, set[int]]:
    edges: dict[int, set[int]] = {}
    for item in plan.items:
        out: set[int] = set()
        if isinstance(item, P.Block):
            falls = not item.conditions or any(c.branch is None for c in item.conditions) \
                or "reached" in GUARDS[item.method.kind]
            if falls:
                out.add(item.next.index)
            out |= {c.branch.index for c in item.conditions if c.branch is not None}
        elif isinstance(item, P.Decision):
            out |= {c.branch.index for c in item.cases} | {item.otherwise.index}
        else:
            out.add(item.branch.index)
        edges[item.index] = out
    return edges


def _reach(edges: dict[int, set[int]], start: int) -> set[int]:
    seen, todo = set(), [start]
    while todo:
        n = todo.pop()
        if n in seen:
            continue
        seen.add(n)
        todo.extend(edges.get(n, ()))
    return seen


def _item_node(ctx: LintContext, item) -> A.Node | A.Span:
    for it in ctx.strategy.items:
        if isinstance(it, A.Section) and it.name == item.section:
            for sub in it.items:
                if sub.span.line == item.line and getattr(sub, "name", None) == getattr(item, "name", None):
                    return getattr(sub, "name_span", sub.span)
            return it.name_span
    return ctx.strategy.span


@rule("L005", "unreachable", "blocks or sections that no path from the start reaches",
      "branch to it from somewhere, or delete it")
def unreachable(ctx: LintContext) -> Iterator[Finding]:
    plan = ctx.plan
    if plan is None or not plan.items:
        return
    edges = _graph(plan)
    seen = _reach(edges, plan.start.index)
    reported_sections = set()
    for item in plan.items:
        if item.index in seen:
            continue
        section_items = [i.index for i in plan.items if i.section == item.section]
        if not any(i in seen for i in section_items):
            if item.section not in reported_sections:
                reported_sections.add(item.section)
                sec = next(s for s in ctx.strategy.items
                           if isinstance(s, A.Section) and s.name == item.section)
                yield Finding(sec.name_span, f"section `{item.section}` is never reached")
            continue
        if isinstance(item, P.Exit):
            yield Finding(_item_node(ctx, item), "this statement is never reached")
            continue
        what = f"block `{item.name}`" if isinstance(item, P.Block) else f"decision `{item.name}`"
        yield Finding(_item_node(ctx, item), f"{what} is never reached: every way into it branches "
                                             "elsewhere first")


@rule("L006", "no-way-out", "a section that, once entered, can never finish, abort or leave",
      "give one of its blocks a branch out, or a guard that falls through to the next section")
def no_way_out(ctx: LintContext) -> Iterator[Finding]:
    plan = ctx.plan
    if plan is None:
        return
    edges = _graph(plan)
    for sec in (s for s in ctx.strategy.items if isinstance(s, A.Section)):
        entry = plan.sections.get(sec.name, P.FINISH)
        if entry < 0 or plan.items[entry].section != sec.name:
            continue
        reach = _reach(edges, entry)
        leaves = any(n < 0 or plan.items[n].section != sec.name for n in reach)
        if not leaves:
            yield Finding(sec.name_span, f"section `{sec.name}` has no way out: every path loops "
                                         "inside it")


# ---- L007-L009: values that upset the balancer -------------------------------

MAX_SPEED = 90
GAIN_LIMITS = {"trace": (2.0, 50.0), "navigate": (3.0, 60.0), "straight": (3.0, 60.0),
               "turn": (3.0, 60.0)}
MAX_PWM_OFFSET = 15
# the methods whose controller steers on P alone: runtime/controllers.py's Turn computes its turn
# command as P * error, with no D term (a test drives it with and without a D)
P_ONLY_METHODS = frozenset({"turn"})


def _effective(ctx: LintContext) -> Iterator[tuple[A.Section, A.Block, dict[str, A.Node],
                                                  dict[str, A.Node]]]:
    """Each block with its fields after defaults (section and top level), by kind."""
    for sec, b, defaults in scoped_blocks(ctx.strategy):
        own: dict[str, A.Node] = {f.kind: f for f in b.fields}
        yield sec, b, {**defaults, **own}, own


@rule("L007", "speed-too-high", "a forward speed that leaves the balancer no margin",
      f"keep |speed| at or below {MAX_SPEED}; see docs/rules/L007.md for where the limit comes from")
def speed_too_high(ctx: LintContext) -> Iterator[Finding]:
    for _, b, eff, own in _effective(ctx):
        f = eff.get("speed")
        if not isinstance(f, A.SpeedField) or b.method.kind in ("turn", "scan", "stop"):
            continue
        for node, v, what in _speeds(ctx, f):
            if abs(v) > MAX_SPEED:
                yield Finding(own.get("speed", f) if node is f.value else node,
                              f"{what} {v:g} leaves the balancer too little PWM to stay upright "
                              f"(limit {MAX_SPEED})")


def _speeds(ctx: LintContext, f: A.SpeedField) -> list[tuple[A.Node, float, str]]:
    """(where, value, what) of the speeds a field drives at: its own, and a ramp's end."""
    out: list[tuple[A.Node, float, str]] = []
    for node, what in ((f.value, "speed"), (f.to, "the ramp's end speed")):
        v = ctx.values.scalar(node, "none", "speed") if node is not None else None
        if node is not None and v is not None:
            out.append((node, v, what))
    return out


@rule("L008", "gains-out-of-range", "PD gains outside the range that keeps the robot stable, or a "
      "`turn` with P 0", "bring the gains into the documented range (docs/rules/L008.md) and tune "
      "from there")
def gains_out_of_range(ctx: LintContext) -> Iterator[Finding]:
    for _, b, eff, own in _effective(ctx):
        f = eff.get("gains")
        limits = GAIN_LIMITS.get(b.method.kind)
        if not isinstance(f, A.GainsField) or limits is None:
            continue
        p = ctx.values.scalar(f.p, "none", "P")
        d = ctx.values.scalar(f.d, "none", "D")
        where = own.get("gains", f)
        if p is not None and p > limits[0]:
            yield Finding(where, f"P = {p:g} is above {limits[0]:g} for `{b.method.kind}`: the turn "
                                 "command saturates and the robot weaves")
        if d is not None and d > limits[1]:
            yield Finding(where, f"D = {d:g} is above {limits[1]:g} for `{b.method.kind}`: sensor "
                                 "noise is amplified into the turn command")
        if p == 0 and b.method.kind in P_ONLY_METHODS:
            yield _no_p(b, f, d, "gains" in own)


def _no_p(b: A.Block, g: A.GainsField, d: float | None, own: bool) -> Finding:
    """L008's finding for a P of 0 on a method that steers on P alone: it never turns. A D that is
    not 0 beside it is most likely the P, written in the other place."""
    kind = b.method.kind
    src = "" if own else " (from `defaults`)"
    if d:
        swapped = _gains_text(g, g.d, g.p)
        fix = f"write `{swapped}`: P and D look swapped, and a `{kind}` needs its gain in P"
    else:
        fix = f"give P a value above 0, e.g. `{_gains_text(g, None, None)}`"
    return Finding(g, f"P = 0{src} in `{kind}` block `{b.name}`: a `{kind}` steers on P alone, so "
                      "its turn command stays 0 and it never turns; it ends only on its `until`, "
                      "facing where it started", fix)


def _gains_text(g: A.GainsField, p: A.Value | None, d: A.Value | None) -> str:
    """The gains line with P and D as given (None: the shipped turns' 3.0 and 0.0)."""
    pt = T.value(p) if p is not None else "3.0"
    dt = T.value(d) if d is not None else "0.0"
    return f"pd {pt} {dt}" if g.i is None else f"pid {pt} {T.value(g.i)} {dt}"


@rule("L009", "pwm-offset-unusual", "a PWM offset far outside what any obstacle needs",
      f"keep |pwm_offset| at or below {MAX_PWM_OFFSET}; the stairs need a few units")
def pwm_offset_unusual(ctx: LintContext) -> Iterator[Finding]:
    for _, _b, eff, own in _effective(ctx):
        f = eff.get("pwm_offset")
        if not isinstance(f, A.PwmOffsetField):
            continue
        v = ctx.values.scalar(f.value, "none", "pwm_offset")
        if v is not None and abs(v) > MAX_PWM_OFFSET:
            yield Finding(own.get("pwm_offset", f), f"a PWM offset of {v:g} is far beyond what any "
                                                    "obstacle needs; it leans the body and eats the "
                                                    "balancer's margin")


# ---- L010 / L011: calibration mistakes ----------------------------------------


def _light_levels(ctx: LintContext) -> dict[str, float]:
    light = ctx.checked.symbols.light
    out: dict[str, float] = {}
    for f in (light.fields if light else ()):
        v = ctx.values.scalar(f.value, "none", f.key)
        if v is not None:
            out[f.key] = v
    return out


@rule("L010", "target-outside-calibration", "a light target outside the calibrated white..black span",
      "use a raw target between white and black, or write it as a percentage (`target 50 %`)")
def target_outside_calibration(ctx: LintContext) -> Iterator[Finding]:
    levels = _light_levels(ctx)
    if "white" not in levels or "black" not in levels:
        return
    lo, hi = sorted((levels["white"], levels["black"]))
    for _, b, eff, own in _effective(ctx):
        f = eff.get("target")
        if not isinstance(f, A.TargetField) or b.method.kind != "trace":
            continue
        v, dim = ctx.values.scalar_of(f.value, ("none", "fraction"), "target")
        if v is not None and dim == "none" and not lo < v < hi:
            yield Finding(own.get("target", f), f"target {v:g} is outside the calibrated span "
                                                f"{lo:g}..{hi:g}: the tracer never finds the edge")


@rule("L011", "color-not-calibrated", "a color condition, or a % target, on levels that were not "
      "calibrated", "add the level to `light { ... }`, measured on site")
def color_not_calibrated(ctx: LintContext) -> Iterator[Finding]:
    levels = _light_levels(ctx)
    for _, b in ctx.blocks():
        for c in ctx.until(b):
            if isinstance(c, A.ColorCond):
                need = {"white", "black"} | ({"gray"} if c.color == "gray" else set())
                missing = sorted(need - levels.keys())
                if missing:
                    yield Finding(c, f"`color {c.color}` relies on {', '.join(missing)} that `light` "
                                     "does not calibrate")
    for _, b, eff, own in _effective(ctx):
        t = eff.get("target")
        if b.method.kind == "trace" and isinstance(t, A.TargetField) and isinstance(t.value, A.Number) \
                and t.value.unit == "%" and not {"white", "black"} <= levels.keys():
            yield Finding(own.get("target", t), "a % target needs `light { white ... black ... }`")


# ---- L012: corrections that contradict the map ---------------------------------


@rule("L012", "correction-contradicts-map", "a correction whose values do not hold on the line in its "
      "area", "compare with the map's line there (docs/map.md), or move the area", needs_map=True)
def correction_contradicts_map(ctx: LintContext) -> Iterator[Finding]:
    m = ctx.map
    assert m is not None  # needs_map: lint runs it only with a map
    side = ctx.strategy.course.side if ctx.strategy.course else None
    pts = m.lines.get(side or "", [])
    if not pts:
        return
    for item in ctx.strategy.items:
        if not isinstance(item, A.Correction):
            continue
        within = next((f for f in item.fields if isinstance(f, A.CorrectionWithin)), None)
        if within is None:
            continue
        area = ctx.values.area(within.area)
        if area is None:
            continue
        inside = [(x, y, h) for x, y, h in pts if area.contains(x, y)]
        if not inside:
            yield Finding(within, f"the line of the `{side}` course does not pass through the area "
                                  f"of `{item.name}`")
            continue
        for f in item.fields:
            if not isinstance(f, A.CorrectionField) or f.relative:
                continue
            want = ctx.values.scalar(f.value, "angle" if f.key == "heading" else "length", f.key)
            if want is None:
                continue
            if f.key == "heading":
                err = min(abs((h - want + 180) % 360 - 180) for _, _, h in inside)
                if err > 15:
                    h = inside[len(inside) // 2][2]
                    yield Finding(f, f"heading {want:g}° contradicts the map: the line runs at "
                                     f"{h % 360:.0f}° in this area")
            else:
                k = 0 if f.key == "x" else 1
                err = min(abs(p[k] - want) for p in inside)
                if err > 30:
                    near = inside[len(inside) // 2][k]
                    yield Finding(f, f"{f.key} {want:g} mm contradicts the map: the line is at "
                                     f"{f.key} ≈ {near:.0f} mm in this area")
    yield from _fires_where_not_meant(ctx)


def _fires_where_not_meant(ctx: LintContext) -> Iterator[Finding]:
    """L012's second look, along the course's line: a correction armed by a forward trace fires
    where that trace first enters its area. When that place is known (the robot's least and most
    progress at the block's start lead to the same first entry), the values must hold there: a
    correction whose area also takes in another part of the line, ahead of the one it was
    written for, fires there, with the values of the other place."""
    bounds, plan = ctx.line_bounds(), ctx.plan
    if bounds is None or plan is None:
        return
    side, line, least, most = bounds.side, bounds.line, bounds.least, bounds.most
    nodes = {item.name: item for item in ctx.strategy.items if isinstance(item, A.Correction)}
    reported: set[str] = set()
    for b, blk in _paired(ctx):
        lo, hi = least.get(blk.index), most.get(blk.index)
        if lo is None or hi is None or not traces_forward(blk.method):
            continue
        for name in blk.corrections:
            corr = plan.corrections.get(name)
            if corr is None or name in reported or name not in nodes:
                continue
            entries = stretches(line, corr.area)
            first, last = _first_entry(entries, lo.progress), _first_entry(entries, hi)
            if first is None or first != last:
                continue
            wrong = _contradiction(line, corr, first)
            if wrong is not None:
                reported.add(name)
                x, y = line.point_at(first)
                yield Finding(_within(nodes[name]), f"correction `{name}` fires where block "
                                                    f"`{b.name}` first enters its area, at ({x:.0f}, "
                                                    f"{y:.0f}) on the `{side}` line, where {wrong}")


def _first_entry(entries: list[tuple[float, float]], at: float) -> float | None:
    """Where a robot at progress ``at`` first is inside an area whose stretches are ``entries``."""
    return next((max(enter, at) for enter, leave in entries if leave >= at), None)


def _contradiction(line: CourseLine, corr: P.Correction, at: float) -> str | None:
    """What of the correction does not hold on the line at progress ``at``, in words; None when
    it holds (a heading within 15 deg, a coordinate within 30 mm, as L012 allows)."""
    x, y = line.point_at(at)
    ahead = line.point_at(at + 20.0)
    heading = math.degrees(math.atan2(ahead[1] - y, ahead[0] - x)) % 360.0
    if corr.heading is not None and not corr.heading.relative:
        if abs(wrap180(heading - corr.heading.value)) > 15.0:
            return f"the line runs at {heading:.0f}°, not its {corr.heading.value:g}°"
    for key, value, adjust in (("x", x, corr.x), ("y", y, corr.y)):
        if adjust is not None and not adjust.relative and abs(value - adjust.value) > 30.0:
            return f"{key} is {value:.0f} mm, not its {adjust.value:g} mm"
    return None


def _within(c: A.Correction) -> A.Node:
    return next((f for f in c.fields if isinstance(f, A.CorrectionWithin)), c)


# ---- L013 / L014: naming --------------------------------------------------------


def _labels(ctx: LintContext) -> list[tuple[str, A.Span, str]]:
    out = []
    for item in ctx.strategy.items:
        if isinstance(item, A.Section):
            out.append((item.name, item.name_span, "section"))
            for sub in item.items:
                if isinstance(sub, (A.Block, A.Decision)):
                    out.append((sub.name, sub.name_span, "block"))
    return out


@rule("L013", "confusable-labels", "labels that differ only by case or by full-width characters",
      "use one spelling; a branch to the other one goes somewhere you did not mean")
def confusable_labels(ctx: LintContext) -> Iterator[Finding]:
    seen: dict[tuple[str, str], str] = {}
    for name, span, kind in _labels(ctx):
        key = (kind, fold(name))
        first = seen.setdefault(key, name)
        if first != name:
            yield Finding(span, f"{kind} `{name}` differs from `{first}` only by case or width")


@rule("L014", "block-name-reused", "a block name used in more than one section",
      "give each block its own name, so traces and branches are unambiguous")
def block_name_reused(ctx: LintContext) -> Iterator[Finding]:
    first: dict[str, str] = {}
    for sec, b in ctx.blocks():
        owner = first.setdefault(b.name, sec.name)
        if owner != sec.name:
            yield Finding(b.name_span, f"block `{b.name}` also exists in section `{owner}`")


# ---- rules the shipped strategies showed were needed -----------------------------


@rule("L015", "duplicate-condition", "the same end condition twice in one `until`",
      "delete one; if they should branch differently, only the first ever fires")
def duplicate_condition(ctx: LintContext) -> Iterator[Finding]:
    from .text import condition

    for _, b in ctx.blocks():
        seen: set[str] = set()
        for c in ctx.until(b):
            text = condition(c, with_branch=False)
            if text in seen:
                yield Finding(c, f"`{text}` is already an end condition of this block")
            seen.add(text)


@rule("L016", "detect-name-reused", "one observation name detected by two windows or two scans",
      "give each window its own name")
def detect_name_reused(ctx: LintContext) -> Iterator[Finding]:
    seen: set[str] = set()
    for _, b in ctx.blocks():
        for f in b.fields:
            if isinstance(f, A.DetectField):
                if f.name in seen:
                    yield Finding(f, f"observation `{f.name}` is detected twice; only the last "
                                     "window decides its value")
                seen.add(f.name)


@rule("L017", "decision-falls-through", "a decision without `otherwise`",
      "add `otherwise -> ...` so that an unexpected layout goes where you chose")
def decision_falls_through(ctx: LintContext) -> Iterator[Finding]:
    for item in ctx.strategy.items:
        if isinstance(item, A.Section):
            for sub in item.items:
                if isinstance(sub, A.Decision) and sub.otherwise is None and sub.cases:
                    yield Finding(sub.name_span, f"decision `{sub.name}` falls through to the next "
                                                 "item when no case holds")


@rule("L018", "empty-section", "a section with no block", "delete it, or add its blocks")
def empty_section(ctx: LintContext) -> Iterator[Finding]:
    for item in ctx.strategy.items:
        if isinstance(item, A.Section) and not any(
                isinstance(s, (A.Block, A.Decision, A.FinishStmt, A.AbortStmt, A.NextStmt))
                for s in item.items):
            yield Finding(item.name_span, f"section `{item.name}` is empty: entering it goes straight "
                                          "on to the next section")


# ---- L019: balancer gains made for another tyre ----------------------------------

def _fit_words(preset: str) -> str:
    lo, hi = GAINS_FIT_MM[preset]
    return f"{lo:g}..{hi:g} mm"


def _own(p: A.Profile, key: str) -> A.ProfileField | None:
    return next((f for f in p.fields if f.key == key), None)


def _tyre_misfit(prof: P.Profile) -> tuple[str, float] | None:
    """(preset, wheel radius in mm) when the profile's balancer runs a preset made for another
    wheel radius; None when it fits, drives directly or has its own K_F."""
    if prof.drive != "balance" or prof.k_f is not None:
        return None
    lo, hi = GAINS_FIT_MM[prof.gains]
    r = prof.wheel_radius_mm
    return None if lo <= r <= hi else (prof.gains, r)


def _fitting(radius_mm: float) -> list[str]:
    """The presets made for a wheel of this radius."""
    return [k for k, (lo, hi) in GAINS_FIT_MM.items() if lo <= radius_mm <= hi]


class _Inherited:
    """Which profile each inherited key of a profile is written in.

    Why: the answer for every profile passed on the way is kept, so that the findings of a chain
    of thousands of profiles walk it once per key in all, not once per finding.
    """

    def __init__(self, profiles: dict[str, A.Profile]) -> None:
        self.profiles = profiles
        self.memo: dict[tuple[str, str], A.Profile | None] = {}

    def writer(self, p: A.Profile | None, key: str) -> A.Profile | None:
        """The nearest profile that writes ``key`` in the chain from ``p`` (``p`` included)."""
        passed: dict[str, None] = {}  # a set that keeps its order
        found: A.Profile | None = None
        cur = p
        while cur is not None and cur.name not in passed:
            if (cur.name, key) in self.memo:
                found = self.memo[cur.name, key]
                break
            if _own(cur, key) is not None:
                found = cur
                break
            passed[cur.name] = None
            cur = self.profiles.get(cur.base) if cur.base else None
        self.memo.update(((name, key), found) for name in passed)
        return found

    def written(self, p: A.Profile, key: str, what: str) -> str:
        """Where a profile's `key` comes from, in words: `what` from its base, or the default."""
        base = self.profiles.get(p.base) if p.base else None
        q = self.writer(base, key)
        return f"{what} from `{q.name}`" if q is not None else f"the default {what}"


@rule("L019", "gains-for-another-tyre", "a balancer gain preset made for another wheel radius than "
      "the profile's", "use the preset made for the wheel (" + ", ".join(
          f"`{k}` {_fit_words(k)}" for k in GAINS_FIT_MM) + "), or give the robot's own `k_f`")
def gains_for_another_tyre(ctx: LintContext) -> Iterator[Finding]:
    plan = ctx.plan
    if plan is None:
        return
    profiles = ctx.checked.symbols.profiles
    inherited = _Inherited(profiles)
    for name, p in profiles.items():
        compiled = plan.profiles.get(name)
        bad = _tyre_misfit(compiled) if compiled is not None else None
        if bad is None:
            continue
        preset, r = bad
        fits = _fitting(r)
        base = plan.profiles.get(p.base) if p.base else None
        base_bad = _tyre_misfit(base) if base is not None else None
        if base_bad is not None and base_bad[0] == preset and _fitting(base_bad[1]) == fits:
            continue  # the misfit of the profile it extends, with the same fix: reported there
        if fits:
            fix = f"`gains {fits[0]}` fits it"
            help = f"write `gains {fits[0]}`, the preset made for wheels of {_fit_words(fits[0])}"
        else:
            fix = "no preset fits it"
            help = ("no preset is made for this wheel: give the robot's own `k_f` "
                    "(docs/rules/L019.md shows how to compute it)")
        made = f"made for wheels of {_fit_words(preset)} radius"
        if (g := _own(p, "gains")) is not None:
            wheel = ("" if _own(p, "wheel_radius") is not None
                     else f" ({inherited.written(p, 'wheel_radius', 'wheel radius')})")
            yield Finding(g, f"`gains {preset}` is {made}, and this profile's wheel is {r:g} mm"
                             f"{wheel}; {fix}", help)
            continue
        gains = inherited.written(p, "gains", f"`gains {preset}`")
        if (w := _own(p, "wheel_radius")) is not None:
            yield Finding(w, f"a {r:g} mm wheel, but the balancer runs {gains}, {made}; {fix}", help)
            continue
        wheel = inherited.written(p, "wheel_radius", f"{r:g} mm wheel")
        where: A.Node = _own(p, "drive") or p
        yield Finding(where, f"profile `{name}` runs {gains}, {made}, on {wheel}; {fix}", help)


# ---- L020: running off the end of a section ---------------------------------------


def _falls_off(ctx: LintContext, item: P.Item) -> P.Branch | None:
    """Where the item goes when it ends without a branch that was written (None: it never does).
    An explicit `-> next` is written, so it does not count."""
    if isinstance(item, P.Block):
        if not item.conditions or item.method.ends_itself \
                or any(c.branch is None for c in item.conditions):
            return item.next
        return None
    if isinstance(item, P.Decision):
        sec = ctx.checked.symbols.sections.get(item.section)
        node = next((d for d in (sec.items if sec else ())
                     if isinstance(d, A.Decision) and d.name == item.name), None)
        return item.otherwise if node is not None and node.otherwise is None else None
    return None


def _written_branches(plan: P.Plan) -> Iterator[tuple[P.Item, P.Branch]]:
    """Every branch written as `-> target` other than `-> next`, with the item it leaves."""
    for item in plan.items:
        if isinstance(item, P.Block):
            for c in item.conditions:
                if c.branch is not None and c.branch.label != "next":
                    yield item, c.branch
        elif isinstance(item, P.Decision):
            for case in item.cases:
                if case.branch.label != "next":
                    yield item, case.branch
            if item.otherwise.label != "next":
                yield item, item.otherwise


@rule("L020", "falls-into-section", "a section that runs off its end into a section that is also "
      "a branch target, or off the end of the last section",
      "end the section with a branch that says where to go: `-> finish`, `-> abort \"...\"`, "
      "`-> SECTION`, or `-> next` where going on into the next section is meant")
def falls_into_section(ctx: LintContext) -> Iterator[Finding]:
    plan = ctx.plan
    if plan is None or not plan.items:
        return
    seen = _reach(_graph(plan), plan.start.index)
    # the sections that some written branch from another section leads into, with its line
    targeted: dict[str, int] = {}
    for src, br in _written_branches(plan):
        if br.index >= 0 and plan.items[br.index].section != src.section:
            targeted.setdefault(plan.items[br.index].section, src.line)
    lasts: dict[str, P.Item] = {}
    for item in plan.items:
        lasts[item.section] = item
    for name, item in lasts.items():
        to = _falls_off(ctx, item)
        if to is None or item.index not in seen:
            continue
        assert not isinstance(item, P.Exit)  # a statement never runs off the end
        what = f"block `{item.name}`" if isinstance(item, P.Block) else f"decision `{item.name}`"
        if to.index == P.FINISH:
            yield Finding(_item_node(ctx, item),
                          f"{what} can run off the end of `{name}`, the last section, and the "
                          "run then counts as finished",
                          "write `-> finish` (or a `finish` or `abort` statement) where the run "
                          "ends; a recovery section pasted last otherwise counts as a finished run")
            continue
        into = plan.items[to.index].section
        if into in targeted:
            yield Finding(_item_node(ctx, item),
                          f"{what} can run off the end of section `{name}` into section `{into}`, "
                          f"which line {targeted[into]} branches to; if going on into it is meant, "
                          "say so with `-> next` or a `next` statement")


# ---- L021: an area the robot is already inside -------------------------------------


def _ways_into(src: P.Block, dst: int) -> list[P.EndCondition | None]:
    """How ``src`` can end and go on into item ``dst``: its end conditions that lead there, and
    None for an end that is no condition (the method reaching its goal, or no conditions at all)."""
    ways: list[P.EndCondition | None] = []
    for c in src.conditions:
        to = src.next if c.branch is None else c.branch
        if to.index == dst:
            ways.append(c)
    if src.next.index == dst and (not src.conditions or src.method.ends_itself):
        ways.append(None)
    return ways


def _paired(ctx: LintContext) -> Iterator[tuple[A.Block, P.Block]]:
    """Each block of the text with the plan's block compiled from it (none without a plan)."""
    plan = ctx.plan
    if plan is None:
        return
    by_key = {(it.section, it.name, it.line): it for it in plan.items if isinstance(it, P.Block)}
    for sec, b in ctx.blocks():
        dst = by_key.get((sec.name, b.name, b.span.line))
        if dst is not None:
            yield b, dst


# the ends a block is given in case it misses its area: they say nothing of where the robot is
FALLBACK_ENDS = frozenset({"distance", "time"})

EndT = TypeVar("EndT", bound=P.EndCondition)


def _usual(ways: list[P.EndCondition | None], kind: type[EndT]) -> list[EndT]:
    """The ends of one kind (`area`, `color`) by which a block usually goes on, out of its ways
    into the next one: all of them when each is of that kind, and also when the others are only
    `distance` or `time` fallbacks (an odometer figure for the same place, a time guard). None
    when another way may be the usual one: the method reaching its goal, another kind of end."""
    if any(w is None or (not isinstance(w, kind) and w.kind not in FALLBACK_ENDS) for w in ways):
        return []
    return [w for w in ways if isinstance(w, kind)]


def _leading_in(plan: P.Plan, dst: P.Block, kind: type[EndT]) -> Iterator[
        tuple[P.Block, list[P.EndCondition | None], list[EndT]]]:
    """Each other block that goes on into ``dst``, with its ways in and the usual ones of ``kind``
    (none: skipped)."""
    for src in plan.items:
        if isinstance(src, P.Block) and src.index != dst.index:
            ways = _ways_into(src, dst.index)
            usual = _usual(ways, kind)
            if usual:
                yield src, ways, usual


def _already_inside(b: A.Block, src: P.Block, ways: list[P.EndCondition | None]) -> str:
    """L021's message: the robot is in the area whenever (or usually when) ``src`` leads in."""
    fallbacks = [w for w in ways if not isinstance(w, P.AreaEnd)]
    if not fallbacks:
        return (f"block `{b.name}` starts inside this area when block `{src.name}` leads into it: "
                f"`{src.name}` goes on into it only on an `area` that lies within this one, so the "
                f"condition holds on the first tick and `{b.name}` ends at once")
    other = " and ".join(f"`{w.text}`" for w in fallbacks if w is not None)
    return (f"block `{b.name}` usually starts inside this area: block `{src.name}` goes on into it "
            f"on an `area` that lies within this one, with {other} only as its fallback, "
            f"so the condition holds on the first tick and `{b.name}` ends at once")


@rule("L021", "area-already-inside", "an `area` end condition that the robot is already inside "
      "when its block starts",
      "give this block an area that it reaches only later, or drive out of the area first "
      "(a block that ends on a `distance`)")
def area_already_inside(ctx: LintContext) -> Iterator[Finding]:
    for b, dst, c, _ in _conditions_of(ctx, A.AreaCond):
        area = ctx.values.area(c.area)
        if area is None or ctx.plan is None:
            continue
        # the blocks whose usual way into this one leaves the robot in this area
        for src, ways, usual in _leading_in(ctx.plan, dst, P.AreaEnd):
            if all(area_within(w.area, area) for w in usual):
                yield Finding(c, _already_inside(b, src, ways))


CondT = TypeVar("CondT", bound=A.Node)


def _conditions_of(ctx: LintContext, kind: type[CondT]) -> Iterator[
        tuple[A.Block, P.Block, CondT, P.EndCondition]]:
    """Each end condition of one kind, with its block and what the plan made of both."""
    for b, dst in _paired(ctx):
        for c, pc in zip(ctx.until(b), dst.conditions):
            if isinstance(c, kind):
                yield b, dst, c, pc


# ---- L022: a trace or navigate block driven backwards --------------------------------


@rule("L022", "negative-speed", "a `trace` or `navigate` block with a negative speed",
      "give the block a positive speed; to back up, use a `straight` block with a negative speed "
      "(docs/rules/L022.md)")
def negative_speed(ctx: LintContext) -> Iterator[Finding]:
    for _, b, eff, own in _effective(ctx):
        f = eff.get("speed")
        if not isinstance(f, A.SpeedField) or b.method.kind not in ("trace", "navigate"):
            continue
        backwards = [(node, v, what) for node, v, what in _speeds(ctx, f) if v < 0]
        if not backwards:
            continue
        node, v, said = backwards[0]
        if b.method.kind == "trace":
            what = ("the tracer reverses along the line with its steering unchanged, which pushes "
                    "the sensor off the edge instead of back onto it")
        else:
            what = ("the robot keeps its nose on the target and backs away from it, so it never "
                    "gets there")
        src = "" if "speed" in own else " (from `defaults`)"
        yield Finding(own.get("speed", f) if node is f.value else node,
                      f"{said} {v:g}{src} drives `{b.method.kind}` block `{b.name}` backwards: "
                      f"{what}")


# ---- L023: a PID line trace whose integral winds up ---------------------------------

TURN_LIMIT = 100.0  # the turn command range is -100..100 (controllers.py clamps to it)
WINDUP_ERROR = 0.10  # the steady error assumed: 10 % of the calibrated white..black contrast
WINDUP_MARGIN = 0.5  # warn when the I term saturates within half of the block's bound
THETADOT_DEFAULT = 7.5  # rad/s of wheel rotation at forward command 100 (balancer default)
DIRECT_RAD_S_AT_100 = 18.3
"""Wheel speed at forward command 100 on a robot that drives its motors directly: PWM 100 is
about the motor's no-load speed, 175 rpm for the SPIKE Large Angular motor at 7.2 V (and about
as much for the NXT motor); docs/sim.md, section 13."""
DRIVE_TICK_MS = 4  # the drive task's period, runtime/conditions.py's DRIVE_PERIOD_MS: one I step each


def _mm_per_s_per_speed(ctx: LintContext) -> float:
    """Forward speed in mm/s per unit of speed command, for the profile the run uses."""
    radius, thetadot = 40.0, THETADOT_DEFAULT
    plan = ctx.plan
    prof = plan.profiles.get(plan.default_profile) if plan is not None else None
    if prof is not None:
        radius = prof.wheel_radius_mm
        if prof.drive == "direct":
            thetadot = DIRECT_RAD_S_AT_100
        else:
            thetadot = prof.k_thetadot if prof.k_thetadot is not None else THETADOT_DEFAULT
    return thetadot * radius / 100.0


def _bound_s(ctx: LintContext, b: A.Block, speed: float | None) -> float | None:
    """The longest the block can run, in seconds, from its `time` and `distance` conditions
    (a distance at the block's speed); None when neither bounds it."""
    out: list[float] = []
    for c in ctx.until(b):
        if isinstance(c, A.TimeCond):
            t = ctx.values.scalar(c.time, "time", "time")
            if t is not None:
                out.append(t / 1000.0)
        elif isinstance(c, A.DistanceCond) and speed:
            d = ctx.values.scalar(c.distance, "length", "distance")
            if d is not None:
                out.append(d / (abs(speed) * _mm_per_s_per_speed(ctx)))
    return min(out) if out else None


@rule("L023", "integral-windup", "a `pid` line trace whose I term alone can saturate the turn "
      "command long before the block ends",
      "lower the I gain (docs/rules/L023.md gives the figure), or use `pd`")
def integral_windup(ctx: LintContext) -> Iterator[Finding]:
    levels = _light_levels(ctx)
    if "white" not in levels or "black" not in levels:
        return
    error = WINDUP_ERROR * abs(levels["black"] - levels["white"])
    for _, b, eff, own in _effective(ctx):
        g = eff.get("gains")
        if b.method.kind != "trace" or not isinstance(g, A.GainsField) or g.i is None:
            continue
        i = ctx.values.scalar(g.i, "none", "I")
        if not i or error <= 0:
            continue
        s = eff.get("speed")
        speed = ctx.values.scalar(s.value, "none", "speed") if isinstance(s, A.SpeedField) else None
        bound = _bound_s(ctx, b, speed)
        if bound is None:
            continue
        sat = TURN_LIMIT / (i * error) * DRIVE_TICK_MS / 1000.0  # seconds of steady error to saturate
        if sat <= WINDUP_MARGIN * bound:
            yield Finding(own.get("gains", g),
                          f"I = {i:g} winds up: a steady error of {error:g} (10 % of the "
                          f"calibrated contrast) drives the I term alone to the turn limit in "
                          f"{sat:.2g} s, and block `{b.name}` can run {bound:.3g} s; the sum is "
                          "never clamped, so the turn stays saturated until it has unwound")


# ---- L024: a defaults that changes nothing ---------------------------------------------


def _empty(sec: A.Section) -> bool:
    """L018's test: a section with no block, decision or statement."""
    return not any(isinstance(s, (A.Block, A.Decision, A.FinishStmt, A.AbortStmt, A.NextStmt))
                   for s in sec.items)


@rule("L024", "defaults-unused", "a `defaults` that no later block of its scope takes a field from",
      "move the `defaults` above the blocks it is meant for, or delete it")
def defaults_unused(ctx: LintContext) -> Iterator[Finding]:
    used: set[int] = set()
    for _, b, defaults in scoped_blocks(ctx.strategy):
        used |= {id(f) for f in scoped_effective(b, defaults).values()}
        used |= {id(f) for f in shared_guards(defaults)}  # guards add up: every block takes them
    for sec, item, _ in scoped(ctx.strategy):
        if not isinstance(item, A.Defaults) or any(id(f) in used for f in item.fields):
            continue
        if sec is not None and _empty(sec):
            continue  # L018 reports the section
        later = _later_blocks(ctx, sec, item)
        where = f"section `{sec.name}`" if sec is not None else "the strategy"
        if not later:
            yield Finding(item, f"no block follows this `defaults` in {where}: it changes nothing")
        else:
            yield Finding(item, "this `defaults` changes nothing: every later block of "
                                f"{where} sets these fields itself, takes them from a nearer "
                                "`defaults`, or does not take them")


def _later_blocks(ctx: LintContext, sec: A.Section | None, d: A.Defaults) -> list[A.Block]:
    """The blocks written after ``d`` in its scope: its section, or every later section."""
    out: list[A.Block] = []
    after = False
    for s, item, _ in scoped(ctx.strategy):
        if item is d:
            after = True
        elif after and isinstance(item, A.Block) and (sec is None or s is sec):
            out.append(item)
    return out


# ---- L025: a detect window the scan never sees ----------------------------------------

# the partition search keeps a hit only within this many degrees of the heading its scan started
# from: PartitionSearch.angle_window_deg in runtime/partition.py (a test keeps the two equal)
SCAN_WINDOW_DEG = 120.0


def _scan_reach(ctx: LintContext, b: A.Block) -> tuple[float, str]:
    """How far into its turn a scan block records hits, and why, in words: the partition search's
    window, or the block's smallest `turned` end condition where that is less (the scan stops
    there, and its last reading comes up to one sonar period before it)."""
    window = f"the partition search keeps hits only within {SCAN_WINDOW_DEG:g}° of the start heading"
    first: tuple[float, A.TurnedCond] | None = None
    for c in ctx.until(b):
        if not isinstance(c, A.TurnedCond):
            continue
        a = ctx.values.scalar(c.angle, "angle", "turned")
        if a is not None and (first is None or a < first[0]):
            first = (a, c)
    if first is None or first[0] > SCAN_WINDOW_DEG:
        return SCAN_WINDOW_DEG, window
    ends = f"it ends on `{T.condition(first[1], with_branch=False)}`"
    if first[0] == SCAN_WINDOW_DEG:
        return SCAN_WINDOW_DEG, f"{ends}, and {window}"
    return first[0], ends


def _window(ctx: LintContext, f: A.DetectField) -> tuple[float, float] | None:
    """The window's angles in degrees, or None when a constant in it does not resolve."""
    lo = ctx.values.scalar(f.start, "angle", "the start angle")
    hi = ctx.values.scalar(f.end, "angle", "the end angle")
    return None if lo is None or hi is None else (lo, hi)


@rule("L025", "detect-out-of-sight", "a `detect` window outside the angles its scan records",
      "write the window within the angles that the scan turns through (docs/rules/L025.md)")
def detect_out_of_sight(ctx: LintContext) -> Iterator[Finding]:
    for _, b in ctx.blocks():
        if not isinstance(b.method, A.ScanMethod):
            continue
        reach, why = _scan_reach(ctx, b)
        for f in b.fields:
            if not isinstance(f, A.DetectField):
                continue
            w = _window(ctx, f)
            if w is not None and not (w[1] > 0 and w[0] < reach):  # no angle in sight: never true
                yield _out_of_sight(b, f, w, reach, why)


def _out_of_sight(b: A.Block, f: A.DetectField, w: tuple[float, float], reach: float,
                  why: str) -> Finding:
    """The finding for a window that lies wholly beyond the scan's reach or behind its start."""
    assert isinstance(b.method, A.ScanMethod)
    if w[0] >= reach and w[0] < SCAN_WINDOW_DEG:
        help = (f"let the scan turn further: `turned {min(w[1], SCAN_WINDOW_DEG):g} deg` brings the "
                f"window into sight (the partition search keeps hits up to {SCAN_WINDOW_DEG:g}°)")
    elif w[0] >= reach:
        help = (f"the partition search keeps hits only up to {SCAN_WINDOW_DEG:g}° from a scan's "
                "start; to look further round, add a second `scan` block after this one: its "
                "angles count from where it starts, where this one ends")
    else:
        other = "left" if b.method.direction == "right" else "right"
        help = (f"angles count from 0 at the scan's start in the direction it turns, for "
                f"`scan {b.method.direction}` as for `scan {other}`: `from 0 deg to 40 deg` is "
                "its first 40 degrees")
    return Finding(f, f"`{f.name}` ({w[0]:g}°..{w[1]:g}°) is always false: scan `{b.name}` records "
                      f"hits only from 0° to {reach:g}° of its turn ({why}); write the window "
                      f"within 0..{reach:g} deg", help)


# ---- L026: an I gain that the drive method ignores ------------------------------------

# the drive methods whose controller adds the I term: only LineTrace keeps a sum of the error
# (runtime/controllers.py; a test drives every controller with and without an I gain)
INTEGRAL_METHODS = frozenset({"trace"})


def _pd_for(g: A.GainsField) -> str:
    """The `pd` that steers exactly as this `pid` does on a method without an I term."""
    return f"pd {T.value(g.p)} {T.value(g.d)}"


@rule("L026", "integral-ignored", "a `pid` with a nonzero I gain on a drive method that has no "
      "I term", "write `pd P D`: only " + ", ".join(f"`{m}`" for m in sorted(INTEGRAL_METHODS))
      + " uses the I gain (docs/rules/L026.md)")
def integral_ignored(ctx: LintContext) -> Iterator[Finding]:
    users = " and ".join(f"`{m}`" for m in sorted(INTEGRAL_METHODS))
    for _, b, eff, own in _effective(ctx):
        g = eff.get("gains")
        kind = b.method.kind
        if kind in INTEGRAL_METHODS or not isinstance(g, A.GainsField) or g.i is None:
            continue
        i = ctx.values.scalar(g.i, "none", "I")
        if not i:
            continue
        src = "" if "gains" in own else " (from `defaults`)"
        fix = (f"write `{_pd_for(g)}`" if "gains" in own
               else f"give `{b.name}` its own `{_pd_for(g)}`")
        yield Finding(g.i, f"I = {i:g}{src} does nothing in `{kind}` block `{b.name}`: the "
                           f"`{kind}` controller has no I term, and only {users} uses the I "
                           f"gain; {fix}, which steers the same")


# ---- where the robot comes from: the plan's flow into a block, for L029-L033 ---------------

# the methods that drive forward at their `speed`, and those that leave the robot on its spot
DRIVING = frozenset({"trace", "navigate", "straight"})
ON_THE_SPOT = frozenset({"stop", "turn", "scan"})


@dataclass(frozen=True)
class Into:
    """How the run comes into an item: the blocks that go on into it, each with the end that
    leads there (None: the method reached its goal), and whether the run also starts there."""

    entries: tuple[tuple[P.Block, P.EndCondition | None], ...]
    at_start: bool


def _item_targets(item: P.Item) -> set[int]:
    """Where a decision or a statement goes: it takes no time and does not move the robot."""
    if isinstance(item, P.Decision):
        return {c.branch.index for c in item.cases} | {item.otherwise.index}
    if isinstance(item, P.Exit):
        return {item.branch.index}
    return set()


def _into(plan: P.Plan, index: int) -> Into:
    """The blocks that go on into item ``index``, looking back through the decisions and
    statements that lead there. A block's branch back to itself is left out: it says nothing of
    where the robot was before the block."""
    entries: list[tuple[P.Block, P.EndCondition | None]] = []
    seen: set[int] = set()
    todo = [index]
    while todo:
        at = todo.pop()
        if at in seen:
            continue
        seen.add(at)
        for item in plan.items:
            if isinstance(item, P.Block):
                if item.index != index:
                    entries += [(item, w) for w in _ways_into(item, at)]
            elif at in _item_targets(item):
                todo.append(item.index)
    return Into(tuple(entries), plan.start.index in seen)


def _speed(m: P.Method) -> float:
    """The forward speed command a method drives at; 0 for the methods that stay on the spot."""
    if isinstance(m, (P.Trace, P.Navigate, P.Straight)):
        return abs(m.speed)
    return 0.0


# ---- L029: a trace that switches to the other edge ------------------------------------------


# the ends that fire on trouble wherever the robot is: written with a branch (`time 8 s -> abort`,
# `pitch above 25 deg -> recover`), they say the robot may have left the line, not that it is on
# its edge
TROUBLE_ENDS = frozenset({"time", "pitch", "step", "sonar"})


def _on_the_edge(way: P.EndCondition | None) -> bool:
    """True when a trace that ends this way leaves the robot on the edge it traced: any end that
    goes on to the next block, and any other branch than a guard's on trouble."""
    if way is None or way.branch is None or way.branch.label == "next":
        return True
    return way.kind not in TROUBLE_ENDS


def _traces_into(plan: P.Plan, dst: P.Block) -> list[P.Block]:
    """The `trace` blocks the robot comes from into ``dst`` still on their edge, with nothing
    between that takes it across the line: directly, or through `stop` blocks, which stand still
    on the same edge."""
    out: list[P.Block] = []
    seen = {dst.index}
    todo = [dst.index]
    while todo:
        for src, way in _into(plan, todo.pop()).entries:
            if src.index in seen:
                continue
            if isinstance(src.method, P.Trace) and _on_the_edge(way):
                seen.add(src.index)
                out.append(src)
            elif isinstance(src.method, P.Stop):
                seen.add(src.index)
                todo.append(src.index)
    return out


@rule("L029", "edge-switch", "a `trace` of one edge straight after a `trace` of the other edge, "
      "with no block between that takes the robot across the line",
      "trace the same edge as the block before, or put a `navigate`, `turn` or `straight` block "
      "between that brings the robot onto the line from the side of the new edge "
      "(docs/rules/L029.md)")
def edge_switch(ctx: LintContext) -> Iterator[Finding]:
    plan = ctx.plan
    if plan is None:
        return
    for b, dst in _paired(ctx):
        if not isinstance(dst.method, P.Trace):
            continue
        for src in _traces_into(plan, dst):
            assert isinstance(src.method, P.Trace)
            if src.method.edge != dst.method.edge:
                yield _switched(b, dst.method.edge, src)


def _switched(b: A.Block, edge: str, src: P.Block) -> Finding:
    """L029's finding at the block's method: where it starts, and what to write instead."""
    assert isinstance(src.method, P.Trace)
    old = src.method.edge
    return Finding(b.method, f"`trace {edge}` starts where block `{src.name}` left the robot, on "
                             f"the {old} edge of the line: the {edge}-edge steering turns away from "
                             f"the line there, or swings the robot across it while `{b.name}` "
                             "runs, and the heading swing spoils its corrections and areas",
                   f"write `trace {old}` to stay on the {old} edge, or put a `navigate`, `turn` or "
                   f"`straight` block before `{b.name}` that brings the robot onto the line from "
                   f"the {edge} side (docs/rules/L029.md)")


# ---- L030: a time limit shorter than the way to the block's other end ------------------------

TIME_MARGIN = 0.5  # warn when the time is under half the least time the other end needs


def _gap_mm(a: P.Area, b: P.Area) -> float:
    """The shortest distance between two areas, 0 when they meet: the least a robot in ``a``
    travels to enter ``b``. A disc is its centre widened by its radius, so one formula serves:
    the distance between two boxes (a centre is a box of no size) less both radii."""
    ax1, ay1, ax2, ay2, ar = _box(a)
    bx1, by1, bx2, by2, br = _box(b)
    dx = max(bx1 - ax2, ax1 - bx2, 0.0)
    dy = max(by1 - ay2, ay1 - by2, 0.0)
    return max((dx * dx + dy * dy) ** 0.5 - ar - br, 0.0)


def _box(a: P.Area) -> tuple[float, float, float, float, float]:
    """(x1, y1, x2, y2, radius): a rectangle with radius 0, or a disc's centre and radius."""
    if isinstance(a, P.RectArea):
        return min(a.x1, a.x2), min(a.y1, a.y2), max(a.x1, a.x2), max(a.y1, a.y2), 0.0
    if isinstance(a, P.PolygonArea):  # its bounding box: the gap to it is then at most the true one
        return (*a.bounds(), 0.0)
    return a.cx, a.cy, a.cx, a.cy, a.r


@dataclass(frozen=True)
class Need:
    """How long a block needs at least before one of its end conditions can fire."""

    cond: A.Condition
    end: P.EndCondition
    what: str  # the least distance to drive, in words
    seconds: float
    upstream: tuple[tuple[str, int, int], ...] | None = None  # from the ideal run: Finding.upstream


def _way_mm(into: Into, c: P.EndCondition) -> tuple[float, str] | None:
    """The least distance the robot must drive before ``c`` can fire, and what it is in words: a
    `distance` itself, or for an `area` the gap from the areas that the blocks before leave it
    in. None when that is not known: the run starts here, or a way in is no `area` end."""
    if isinstance(c, P.DistanceEnd):
        return c.distance_mm, f"{c.distance_mm:g} mm"
    if not isinstance(c, P.AreaEnd) or into.at_start or not into.entries:
        return None
    starts = [(_gap_mm(w.area, c.area), src.name) for src, w in into.entries
              if isinstance(w, P.AreaEnd)]
    if len(starts) < len(into.entries):
        return None
    gap, name = min(starts)
    return gap, f"the {gap:.0f} mm from the area that `{name}` ends in to this one"


def _needs(ctx: LintContext, b: A.Block, blk: P.Block, into: Into, mm_s: float) -> list[Need]:
    """The block's `distance` and `area` conditions, with the least time each needs at ``mm_s``."""
    out: list[Need] = []
    for c, pc in zip(ctx.until(b), blk.conditions):
        way = _way_mm(into, pc)
        if way is not None and way[0] > 0:
            out.append(Need(c, pc, way[1], way[0] / mm_s))
    return out


def _time_is_the_goal(t: A.TimeCond, c: A.Condition) -> bool:
    """True when the other condition is the block's guard and the time its usual end: the other
    one aborts and the time does not, or it branches away while the time goes on to the next
    block. A short time is meant then (`time 500 ms` with `distance 1 m -> abort`)."""
    other, mine = c.branch, t.branch
    if isinstance(other, A.AbortTarget) and not isinstance(mine, A.AbortTarget):
        return True
    goes_on = mine is None or isinstance(mine, A.NextTarget)
    return other is not None and not isinstance(other, A.NextTarget) and goes_on


@rule("L030", "time-too-short", "a `time` end condition that fires long before the block can "
      "drive to its `distance` or `area` at its speed",
      "give the block more time (docs/rules/L030.md shows the estimate), or check the unit: "
      "`8 s`, not `8 ms`")
def time_too_short(ctx: LintContext) -> Iterator[Finding]:
    plan = ctx.plan
    if plan is None:
        return
    along = _AlongLine.of(ctx)
    for b, blk in _paired(ctx):
        if not _speed(blk.method) or blk.method.kind not in DRIVING:
            continue  # L031 reports a driving block at speed 0
        into = _into(plan, blk.index)
        # a robot slows down over about a second: it may come in at the speed of the block before
        speed = max([_speed(blk.method)] + [_speed(src.method) for src, _ in into.entries])
        mm_s = speed * _mm_per_s_per_speed(ctx)
        needs = _needs(ctx, b, blk, into, mm_s)
        ahead = along.needs(ctx, b, blk, speed) if along is not None else []
        for t, pt in zip(ctx.until(b), blk.conditions):
            if not (isinstance(t, A.TimeCond) and isinstance(pt, P.TimeEnd)):
                continue
            short = next((n for n in needs if pt.time_ms / 1000.0 < TIME_MARGIN * n.seconds
                          and not _time_is_the_goal(t, n.cond)), None)
            # a guard only (it branches away): a time that goes on to the next block as the area
            # does only starts that block a little early, which the close estimate along the
            # line is not sure enough to call a mistake
            late = next((n for n in ahead if pt.time_ms / 1000.0 < n.seconds and is_guard(t)
                         and not _time_is_the_goal(t, n.cond)), None)
            if short is not None:
                yield _too_short(b, t, pt, short, speed, mm_s)
            elif late is not None:
                yield _too_short_along(b, t, pt, late)
            elif _stops_a_standing_robot(t, pt, mm_s):
                yield _guard_too_short(b, t, pt, speed, mm_s)


@dataclass
class _AlongLine:
    """L030's second estimate, with the map: the way to a trace's `area` along the course's line,
    from the furthest the robot can be when the block starts (dsl/progress.py), and the time that
    takes at the block's speed. The estimate is close, not a wide bound (the shipped runs trace at
    0.9 to 1.1 of the model's mm/s), so it warns at a margin of 1, and for guards only (a `time`
    that branches away): even at that speed the guard fires first."""

    line: CourseLine
    least: dict[int, Bound]
    most: dict[int, float | None]
    mm_per_speed: float
    lag_s: float  # the time constant of the balancer's speed filter: how long an entry speed lasts

    @classmethod
    def of(cls, ctx: LintContext) -> _AlongLine | None:
        bounds = ctx.line_bounds()
        if bounds is None or ctx.plan is None:
            return None
        prof = ctx.plan.profiles.get(ctx.plan.default_profile)
        a_r = prof.a_r if prof is not None and prof.a_r is not None else SPEED_FILTER_A_R
        return cls(bounds.line, bounds.least, bounds.most, _mm_per_s_per_speed(ctx),
                   DRIVE_TICK_MS / 1000.0 / (1.0 - a_r))

    def needs(self, ctx: LintContext, b: A.Block, blk: P.Block, entry: float) -> list[Need]:
        """For a forward trace, its areas with the least time each needs along the line."""
        most = self.most.get(blk.index)
        if most is None or not (isinstance(blk.method, P.Trace) and blk.method.speed > 0):
            return []
        least = self.least.get(blk.index)
        v = blk.method.speed * self.mm_per_speed
        # the speed filter lets the speed it came in at carry it at most this much further
        carried = max(0.0, entry * self.mm_per_speed - v) * self.lag_s
        ends = {id(c): pc for c, pc in zip(ctx.until(b), blk.conditions)}
        out: list[Need] = []
        for c, area in _goal_areas(ctx, b):
            way = least_way(stretches(self.line, area, LINE_NEAR_MM),
                            least.progress if least is not None else None, most)
            after = f" after `{least.block}` ends in its area" if least is not None and least.block \
                else ""
            end = ends.get(id(c))
            if end is None:
                continue
            if way is not None and way > carried:
                out.append(Need(c, end, f"the {way:.0f} mm along the line from where the block "
                                        f"starts{after} to this area", (way - carried) / v))
            ideal = self._ideal_way(ctx, blk, area)
            if ideal is not None and ideal[0] > max(way or 0.0, carried):  # a closer estimate
                out.append(Need(c, end, f"the {ideal[0]:.0f} mm along the line from where the "
                                        f"block starts in the plan's ideal run to this area",
                                (ideal[0] - carried) / v, ctx.ideal_upstream(ideal[1])))
        return out

    def _ideal_way(self, ctx: LintContext, blk: P.Block, area: Area) -> tuple[float, Step] | None:
        """The least way along the line to ``area`` from where the block starts in the plan's
        ideal runs (dsl/ideal.py) that reach it, with that run's step, or None: a closer
        estimate than the bound when the block before ends by its distance or time, or off the
        line."""
        from .ideal import NEVER, LineTrack

        # the robot may be as much further on as the `time` that ended a block before allows
        ways = [(LineTrack(self.line, step.path[0]).area(area) - step.start.slack, step)
                for run in ctx.ideal_runs() for step in run.steps
                if step.block.index == blk.index and step.path is not None]
        best = min(ways, key=lambda w: w[0], default=None)
        if best is None or best[0] == NEVER or (self.line.closed and best[0] > self.line.length_mm / 2):
            return None  # never, or round the lap again: an area behind is rule L041's to report
        return best


SPEED_FILTER_A_R = 0.996
"""The balancer's low-pass factor of the speed command per drive tick (runtime/balancer.py): a
time constant of about a second."""


def _too_short_along(b: A.Block, t: A.TimeCond, pt: P.TimeEnd, late: Need) -> Finding:
    """L030's finding for a guard that fires before the robot can have traced to its area."""
    need = late.seconds
    return Finding(t, f"`{T.condition(t, with_branch=False)}` ends block `{b.name}` before "
                      f"`{late.end.text}` can fire: at its speed the robot needs about "
                      f"{need:.3g} s for {late.what}, and the time is {pt.time_ms / 1000.0:.3g} s",
                   "give the block more time, or check that the blocks before it still bring "
                   f"the robot near the area (write at least `time {max(1, math.ceil(1.5 * need))} s`)",
                   upstream=late.upstream)


def _in_ms(t: A.TimeCond) -> str | None:
    """The fix for a time written in milliseconds where seconds were meant, if it is."""
    if isinstance(t.time, A.Number) and t.time.unit == "ms":
        return f"write `time {t.time.text} s`: the limit is in milliseconds"
    return None


GUARD_LEAST_MM = 20.0
"""A guard that fires before the robot can drive this far (the line's width) leaves the block no
time to do anything: whatever else it waits for, the robot has not moved to it."""


def _stops_a_standing_robot(t: A.TimeCond, pt: P.TimeEnd, mm_s: float) -> bool:
    """A `time` guard (it branches: to `abort`, a recovery section) so short that even at the
    block's speed the robot has not crossed the line's width when it fires."""
    return is_guard(t) and pt.time_ms / 1000.0 * mm_s < GUARD_LEAST_MM


def _guard_too_short(b: A.Block, t: A.TimeCond, pt: P.TimeEnd, speed: float,
                     mm_s: float) -> Finding:
    """L030's finding for a guard that fires before the robot has moved."""
    seconds = pt.time_ms / 1000.0
    fix = _in_ms(t) or "give the guard the time the block needs, with a margin"
    return Finding(t, f"`{T.condition(t, with_branch=False)}` ends block `{b.name}` on its guard "
                      f"before the robot has moved: at speed {speed:g} (about {mm_s:.0f} mm/s) it "
                      f"drives {seconds * mm_s:.2g} mm in {seconds:.3g} s, less than the line's "
                      f"{GUARD_LEAST_MM:g} mm width, so the block takes this branch unless it "
                      "had nothing left to do when it started", fix)


def _too_short(b: A.Block, t: A.TimeCond, pt: P.TimeEnd, short: Need, speed: float,
               mm_s: float) -> Finding:
    """L030's finding at the time condition: the estimate, and the time or the unit to write."""
    need = short.seconds
    ms = _in_ms(t) if isinstance(t.time, A.Number) and t.time.value >= need else None
    fix = ms or f"write at least `time {max(1, math.ceil(2 * need))} s`, twice the estimate"
    return Finding(t, f"`{T.condition(t, with_branch=False)}` ends block `{b.name}` long before "
                      f"`{short.end.text}` can fire: even at speed {speed:g} (about {mm_s:.0f} "
                      f"mm/s) the robot needs about {need:.2g} s for {short.what}, and the time "
                      f"is {pt.time_ms / 1000.0:.3g} s", fix)


# ---- L031: a block that must move, at speed 0 -----------------------------------------------


def _needs_motion(ctx: LintContext, b: A.Block) -> str | None:
    """Why speed 0 stalls the block, in words; None when it need not move (a `trace` or a
    `straight` that ends on time only may mean to stand and steer)."""
    kind = b.method.kind
    if kind == "turn":
        return "a `turn` turns no faster than its speed, so it never reaches its heading"
    if kind == "scan":
        return "a `scan` turns at its speed, so it never turns and its `turned` never fires"
    ends = [c for c in ctx.until(b) if isinstance(c, (A.DistanceCond, A.AreaCond))]
    if kind not in DRIVING or not ends:
        return None
    first = T.condition(ends[0], with_branch=False)
    return f"the robot never drives off its spot, so `{first}` never fires"


def _speed_before(ctx: LintContext, b: A.Block) -> float | None:
    """The speed of the driving block that goes on into ``b``, to suggest in its place."""
    if ctx.plan is None:
        return None
    for blk, dst in _paired(ctx):
        if blk is b:
            speeds = [_speed(src.method) for src, _ in _into(ctx.plan, dst.index).entries]
            return max(speeds, default=0.0) or None
    return None


@rule("L031", "zero-speed", "a block that must drive or turn to end, at speed 0",
      "give the block a speed, or use a `stop` block to stand still (docs/rules/L031.md)")
def zero_speed(ctx: LintContext) -> Iterator[Finding]:
    for _, b, eff, own in _effective(ctx):
        f = eff.get("speed")
        if isinstance(f, A.SpeedField) and f.over is not None and b.method.kind in DRIVING:
            stuck = _stuck_ramp(ctx, f)
            if stuck is not None:
                yield Finding(f, f"`{b.method.kind}` block `{b.name}`'s ramp {stuck}",
                              "give the ramp a time (`over 2 s`), or let it start and end above 0")
                continue
        if not isinstance(f, A.SpeedField) or ctx.values.scalar(f.value, "none", "speed") != 0:
            continue
        why = _needs_motion(ctx, b)
        if why is None:
            continue
        src = "" if "speed" in own else " (from `defaults`)"
        before = _speed_before(ctx, b) if b.method.kind in DRIVING else None
        fix = (f"write `speed {before:g}`, as the block before it drives" if before
               else "write the speed the block needs; to stand still, use a `stop` block")
        yield Finding(own.get("speed", f), f"speed 0{src} in `{b.method.kind}` block `{b.name}`: "
                                           f"{why}; the block ends only on its other conditions",
                      fix)


def _stuck_ramp(ctx: LintContext, f: A.SpeedField) -> str | None:
    """Why a ramp over a length never gets through it, in words; None when it does. Its speed
    grows with the length driven: from 0 nothing is driven, and towards 0 the last of the length
    is driven ever more slowly and never."""
    if ramp_dimension(ctx.values, f) != "length":
        return None
    assert f.to is not None  # a ramp
    if ctx.values.scalar(f.value, "none", "speed") == 0:
        return ("starts at speed 0 and grows with the length driven, so the robot never moves "
                "and the block ends only on its other conditions")
    if ctx.values.scalar(f.to, "none", "speed") == 0:
        return ("slows to 0 as it nears the end of its length, so the robot never drives the "
                "last of it and stands still short of it")
    return None


# ---- L032: a light level that no sensor reads ------------------------------------------------

RAW_MAX = 1023.0  # a 10-bit reading: the NXT light sensor's raw scale is 0..1023 (docs/sim.md)


def _implausible(key: str, v: float) -> str | None:
    """Why a calibration level cannot be a reading of the floor, in words; None when it can be."""
    if v > RAW_MAX:
        return (f"{key} {v:g} is above {RAW_MAX:g}, the most a 10-bit light reading can be "
                "(the NXT light sensor's raw scale is 0..1023)")
    if key == "white" and v == 0:
        return ("white 0 is no reading of a white floor: white is the brightest level, and a raw 0 "
                "is what a shorted or unplugged input gives (on white the NXT light sensor reads "
                "about 400, the EV3 colour sensor about 55)")
    return None


@rule("L032", "light-implausible", "a `light` level that no light sensor reads on the floor: "
      "white 0, or a level above 1023",
      "write the raw reading measured on site; `aek calibrate light` computes the levels from a "
      "log (docs/calibrate.md)")
def light_implausible(ctx: LintContext) -> Iterator[Finding]:
    light = ctx.checked.symbols.light
    for f in (light.fields if light else ()):
        if f.key == "smoothing":
            continue
        v = ctx.values.scalar(f.value, "none", f.key)
        why = _implausible(f.key, v) if v is not None else None
        if why is not None:
            yield Finding(f, f"{why}; every `%` target and `color` condition is placed between "
                             "white and black, so they are all off")


# ---- L033: a run that can only finish outside the garage ------------------------------------

LastAreas = list[tuple[P.Block, P.AreaEnd]]


def _last_areas(plan: P.Plan, index: int, seen: set[int]) -> LastAreas | None:
    """The `area` ends that say where the robot is when the run comes into item ``index``: looking
    back through the blocks that stay on the spot (`stop`, `turn`, `scan`) to the last end that
    fixes the position. None when some way in does not fix it: a `distance` or `time` end of a
    block that drives, a method that reached its goal after driving, or the run's start."""
    into = _into(plan, index)
    if into.at_start:
        return None
    out: LastAreas = []
    for src, way in into.entries:
        if isinstance(way, P.AreaEnd):
            out.append((src, way))
        elif src.method.kind not in ON_THE_SPOT:
            return None
        elif src.index not in seen:
            seen.add(src.index)
            back = _last_areas(plan, src.index, seen)
            if back is None:
                return None
            out += back
    return out


def _condition_node(ctx: LintContext, blk: P.Block, way: P.EndCondition) -> A.Node | None:
    """The end condition of the text that ``way`` of ``blk`` was compiled from."""
    for b, dst in _paired(ctx):
        if dst is blk:
            return next((c for c, pc in zip(ctx.until(b), blk.conditions) if pc is way), None)
    return None


def _means_to_park(ctx: LintContext, plan: P.Plan, garage: RectArea) -> bool:
    """True when the strategy names a place in the garage: a navigation target or a point
    constant inside it, or an `area` end or an area constant within it; or when the run ends in
    an area that reaches the garage. A practice strategy that stops after a few sections does
    neither, and finishing outside the garage is its plan."""
    places: list[object] = list(ctx.checked.symbols.const_values.values())
    for item in plan.items:
        if isinstance(item, P.Block):
            if isinstance(item.method, P.Navigate):
                places.append(Pt(item.method.x, item.method.y))
            places += [c.area for c in item.conditions if isinstance(c, P.AreaEnd)]
    for v in places:
        if isinstance(v, Pt) and garage.contains(v.x, v.y):
            return True
        if isinstance(v, (P.RectArea, P.CircleArea)) and area_within(v, garage):
            return True
    # or the last area before `finish` reaches up to the garage: the run ends at its door
    last = _last_areas(plan, P.FINISH, set()) or []
    return any(_gap_mm(w.area, garage) == 0 for _, w in last)


def _into_garage(garage: RectArea) -> str:
    """A block that parks in the garage, in words: a navigate to its middle, ending inside it."""
    cx, cy = (garage.x1 + garage.x2) / 2, (garage.y1 + garage.y2) / 2
    return (f"`navigate to ({cx:.0f} mm, {cy:.0f} mm)` until `area rect ({garage.x1:g} mm, "
            f"{garage.y1:g} mm) .. ({garage.x2:g} mm, {garage.y2:g} mm)`")


@rule("L033", "finish-outside-garage", "a strategy that means to park, whose every way to `finish` "
      "ends outside the course's garage", "drive into the garage before the run finishes: a "
      "`navigate` to a point inside it, ending on an `area` within it (docs/rules/L033.md)",
      needs_map=True)
def finish_outside_garage(ctx: LintContext) -> Iterator[Finding]:
    m = ctx.map
    assert m is not None  # needs_map: lint runs it only with a map
    side = ctx.strategy.course.side if ctx.strategy.course else None
    garage = m.garages.get(side or "")
    plan = ctx.plan
    if plan is None or garage is None or not _means_to_park(ctx, plan, garage):
        return
    last = _last_areas(plan, P.FINISH, set())
    line = _course_line(ctx)
    if not last or any(_may_park(blk, w.area, garage, line) for blk, w in last):
        return
    for blk, way in dict.fromkeys(last):
        node = _condition_node(ctx, blk, way)
        if node is None:
            continue
        gap = _gap_mm(way.area, garage)
        where = (f"this area, {gap:.0f} mm or more from the garage of the `{side}` course" if gap
                 else f"this area, where the `{side}` line it traces runs outside the garage")
        yield Finding(node, f"the run finishes outside the garage: block `{blk.name}` ends in "
                            f"{where}, and no block after it drives before `finish`; no way to "
                            "`finish` ends in the garage",
                      f"add a block that parks before the run finishes, e.g. {_into_garage(garage)}")


def _may_park(blk: P.Block, area: Area, garage: RectArea, line: tuple[str, CourseLine] | None) -> bool:
    """Whether ending in ``area`` can leave the robot in the garage: the area meets the garage,
    and, for a forward line trace, the line comes into the garage where it comes near the area
    (a trace ends on the line, and a course's line runs past its garage, not into it)."""
    if _gap_mm(area, garage) > 0:
        return False
    if line is None or not traces_forward(blk.method):
        return True
    inside = stretches(line[1], garage)
    return any(enter <= g_leave and g_enter <= leave
               for enter, leave in stretches(line[1], area, LINE_NEAR_MM)
               for g_enter, g_leave in inside)
# ---- L027 / L028: an area that a line trace never reaches --------------------------------------

# How near the line an area must come for a line trace to count as reaching it. The robot traces
# an edge of the 20 mm line, 10 mm off its centre, and the position an `area` tests is its own
# estimate, which the shipped laps keep within about 30 mm of the truth (`aek run` reports it);
# 50 mm leaves some room over both together.
LINE_NEAR_MM = 50.0


def _course_line(ctx: LintContext) -> tuple[str, CourseLine] | None:
    """The strategy's side and its course's line, when the map has that line."""
    m = ctx.map
    side = ctx.strategy.course.side if ctx.strategy.course else None
    line = m.courses.get(side) if m is not None and side else None
    return None if line is None or side is None else (side, line)


def _goal_areas(ctx: LintContext, b: A.Block) -> Iterator[tuple[A.AreaCond, P.Area]]:
    """The block's `area` end conditions that mean to end it, with their areas. An area that
    aborts the run is taken for a fence, meant never to hold, and left alone."""
    for c in ctx.until(b):
        if isinstance(c, A.AreaCond) and not isinstance(c.branch, A.AbortTarget):
            area = ctx.values.area(c.area)
            if area is not None:
                yield c, area


def _others(ctx: LintContext, b: A.Block, c: A.Condition) -> str:
    """What still ends the block when condition ``c`` never fires, in words."""
    rest = [f"`{T.condition(o, with_branch=False)}`" for o in ctx.until(b) if o is not c]
    return f"ends only on {' or '.join(rest)}" if rest else "never ends"


@rule("L027", "area-off-line", "a line trace's `area` end condition that the course line never "
      "comes near", "move the area onto the line, where the trace passes (docs/rules/L027.md)",
      needs_map=True)
def area_off_line(ctx: LintContext) -> Iterator[Finding]:
    found = _course_line(ctx)
    if found is None:
        return
    side, line = found
    for _, b in ctx.blocks():
        if not isinstance(b.method, A.TraceMethod):
            continue
        for c, area in _goal_areas(ctx, b):
            if stretches(line, area, LINE_NEAR_MM):
                continue
            d, _, x, y = nearest(line, area)
            yield Finding(c, f"the `{side}` line never comes within {LINE_NEAR_MM:g} mm of this area "
                             f"(it passes {d:.0f} mm away, nearest at ({x:.0f}, {y:.0f})): block "
                             f"`{b.name}` follows the line, so this condition never fires and the "
                             f"block {_others(ctx, b, c)}",
                          f"move the area onto the line: let it hold a stretch of the line, such "
                          f"as the point ({x:.0f} mm, {y:.0f} mm)")


def _plan_blocks(ctx: LintContext) -> dict[tuple[str, str, int], P.Block]:
    plan = ctx.plan
    items = plan.items if plan is not None else ()
    return {(it.section, it.name, it.line): it for it in items if isinstance(it, P.Block)}


def _reached(line: CourseLine, at: Known) -> tuple[float, str]:
    """(progress, words): where the robot is at least, on the area itself rather than at the
    margin that the bound allows round it."""
    if at.area is None:
        x, y = line.point_at(at.progress)
        return at.progress, f"the start of the course ({x:.0f}, {y:.0f})"
    ahead = [e for e, leave in stretches(line, at.area) if leave >= at.progress]
    p = max(ahead[0], at.progress) if ahead else at.progress
    x, y = line.point_at(p)
    return p, f"the area of block `{at.block}`, at ({x:.0f}, {y:.0f})"


def _behind_finding(ctx: LintContext, b: A.Block, c: A.AreaCond, area: P.Area, side: str,
                    line: CourseLine, at: Known) -> Finding:
    """L028's finding: where the robot is at least, and how far behind that the area is."""
    p, where = _reached(line, at)
    on = stretches(line, area) or stretches(line, area, LINE_NEAR_MM)
    x, y = line.point_at(on[-1][1])
    again = (f"reaches it again only round the lap, {line.length_mm - p + on[0][0]:.0f} mm on"
             if line.closed else "never comes back to it")
    return Finding(c, f"this area lies behind block `{b.name}`: the block starts only once the "
                      f"robot has reached {where} on the `{side}` line, and the line passes this "
                      f"area {p - on[-1][1]:.0f} mm before that (last at ({x:.0f}, {y:.0f})); "
                      f"tracing on in the direction of travel, the robot {again}, so the block "
                      f"{_others(ctx, b, c)}",
                   "if the blocks are out of order, put them in the order the line passes their "
                   f"areas; otherwise give `{b.name}` an area further on than {where}")


@rule("L028", "area-behind", "a line trace's `area` end condition that lies behind the robot "
      "along the line", "give the block an area further on along the line, or put the blocks in "
      "the order the line passes their areas (docs/rules/L028.md)", needs_map=True)
def area_behind(ctx: LintContext) -> Iterator[Finding]:
    found = ctx.line_bounds()
    if found is None:
        return
    side, line, bounds = found.side, found.line, found.least
    blocks = _plan_blocks(ctx)
    for sec, b in ctx.blocks():
        dst = blocks.get((sec.name, b.name, b.span.line))
        at = bounds.get(dst.index) if dst is not None else None
        if dst is None or at is None or not isinstance(dst.method, P.Trace) or dst.method.speed <= 0:
            continue
        for c, area in _goal_areas(ctx, b):
            if behind(line, stretches(line, area, LINE_NEAR_MM), at.progress):
                yield _behind_finding(ctx, b, c, area, side, line, at)


# ---- L034: balancer gains that cannot keep the robot up ------------------------------------

GROWTH_TOLERANCE = 1e-6
"""A loop whose disturbances grow by less than this per period is taken as stable (rounding)."""


def _loop_key(prof: P.Profile) -> tuple:
    return prof.drive, prof.gains, prof.k_f, prof.k_i, prof.a_d, prof.wheel_radius_mm


@rule("L034", "unstable-balance", "a balancing robot's profile whose gains make the balance loop "
      "unstable", "write the gains of a preset made for the wheel (`gains rcx` for wheels of "
      "38.2..45.7 mm) or the robot's own, designed as docs/rules/L034.md shows",
      needs_robot=True)
def unstable_balance(ctx: LintContext) -> Iterator[Finding]:
    plan, robot = ctx.plan, ctx.robot
    if plan is None or robot is None:
        return
    growth: dict[tuple, float] = {}

    def unstable(prof: P.Profile | None) -> float | None:
        if prof is None or prof.drive != "balance":
            return None
        key = _loop_key(prof)
        if key not in growth:
            growth[key] = robot.balance_growth(prof)
        return growth[key] if growth[key] > 1.0 + GROWTH_TOLERANCE else None

    for name, p in ctx.checked.symbols.profiles.items():
        g = unstable(plan.profiles.get(name))
        if g is None:
            continue
        if p.base and unstable(plan.profiles.get(p.base)) is not None \
                and _own(p, "k_f") is None and _own(p, "gains") is None:
            continue  # the gains of the profile it extends, whose finding says so
        where: A.Node = next((f for k in ("k_f", "k_i", "a_d", "gains", "wheel_radius")
                              if (f := _own(p, k)) is not None), p)
        doubling = robot.period_ms * math.log(2.0) / math.log(g) / 1000.0
        yield Finding(where, f"profile `{name}`'s balance loop is unstable: linearised, with the "
                             f"NXT's {robot.delay_ms:g} ms of sensing and actuation delay, a "
                             f"disturbance grows {100.0 * (g - 1.0):.2g} % every "
                             f"{robot.period_ms:g} ms (twice as large in {doubling:.2g} s), so "
                             "the robot falls")


# ---- L035: no way to `finish` ----------------------------------------------------------------

def _block_targets(item: P.Block) -> set[int]:
    """Where a block can go when it ends."""
    out = {(item.next if c.branch is None else c.branch).index for c in item.conditions}
    if not item.conditions or item.method.ends_itself:
        out.add(item.next.index)
    return out


def finish_reachable(plan: P.Plan) -> bool:
    """Whether any way through the plan from its start reaches `finish` (running off the last
    section counts, as it does in a run)."""
    seen: set[int] = set()
    todo = [plan.start.index]
    while todo:
        at = todo.pop()
        if at == P.FINISH:
            return True
        if at < 0 or at in seen:
            continue
        seen.add(at)
        item = plan.items[at]
        todo += _block_targets(item) if isinstance(item, P.Block) else _item_targets(item)
    return False


@rule("L035", "never-finishes", "a strategy from whose start no way leads to `finish`",
      "end the run with `-> finish` where the robot has done its lap (the garage's `stop` block, "
      "usually)")
def never_finishes(ctx: LintContext) -> Iterator[Finding]:
    plan = ctx.plan
    if plan is None or not plan.items or finish_reachable(plan):
        return
    yield Finding(_header(ctx), f"no way through strategy `{ctx.strategy.name}` reaches `finish`: "
                  "every run ends in an `abort`, or goes round until the time limit, so not even "
                  "a perfect lap counts as a success")


def _header(ctx: LintContext) -> A.Span:
    """The `strategy` line, where a finding about the whole strategy belongs."""
    s = ctx.strategy.span
    return A.Span(file=s.file, line=s.line, column=s.column, end_line=s.line,
                  end_column=s.column + 8, start_byte=s.start_byte, end_byte=s.start_byte + 8)


# ---- L036: a block that can only abort -------------------------------------------------------

@rule("L036", "only-aborts", "a block whose every way to end aborts the run",
      "give the block the end condition it waits for (an `area`, a `distance`, a `color`), with "
      "the `-> abort` as its fallback")
def only_aborts(ctx: LintContext) -> Iterator[Finding]:
    for b, blk in _paired(ctx):
        if blk.conditions and not blk.method.ends_itself \
                and all(c.branch is not None and c.branch.index == P.ABORT for c in blk.conditions):
            ends = " or ".join(f"`{T.condition(c, with_branch=False)}`" for c in ctx.until(b))
            yield Finding(ctx.field(b, "until") or b,
                          f"every way block `{b.name}` can end aborts the run ({ends}, all "
                          "`-> abort`), so no run gets past it")



# ---- L037, L038: a turn's goal that is not what it looks like --------------------------------


@rule("L037", "heading-past-full-turn", "a `turn to` a heading of a full turn or more",
      "write the heading from 0 to 360 deg (or -360 to 0); to turn more than a full circle, use "
      "`turn by` (docs/rules/L037.md)")
def heading_past_full_turn(ctx: LintContext) -> Iterator[Finding]:
    for _, b in ctx.blocks():
        m = b.method
        if not isinstance(m, A.TurnMethod) or m.mode != "to":
            continue
        deg = ctx.values.scalar(m.angle, "angle", "the angle")
        if deg is None or abs(deg) < 360.0:
            continue
        same = math.fmod(deg, 360.0) + 0.0  # no -0
        named = f" (`{m.angle.name}`)" if isinstance(m.angle, A.Ref) else ""
        yield Finding(m.angle, f"`turn to {deg:g} deg`{named} in block `{b.name}` is the heading "
                               f"{same:g} deg: a heading has no turns in it, and the robot takes "
                               f"the short way round to {same:g} deg, not {abs(deg) / 360.0:.2g} "
                               "turns")


TOLERANCE_MOST_DEG = 45.0
"""The widest `tolerance` that still means "at the goal": the default is 2 deg, and a turn
tolerant by more than an eighth of a circle ends that far short of where it was sent."""


@rule("L038", "tolerance-too-wide", f"a `turn` whose `tolerance` is wider than "
      f"{TOLERANCE_MOST_DEG:g} deg", "write the tolerance in degrees, a few of them (the default "
      "is 2 deg): docs/rules/L038.md")
def tolerance_too_wide(ctx: LintContext) -> Iterator[Finding]:
    for _, b, eff, own in _effective(ctx):
        f = eff.get("tolerance")
        if not isinstance(f, A.ToleranceField) or b.method.kind != "turn":
            continue
        deg = ctx.values.scalar(f.value, "angle", "`tolerance`")
        if deg is None or deg <= TOLERANCE_MOST_DEG:
            continue
        hint = ""
        if isinstance(f.value, A.Number) and f.value.unit == "rad":
            hint = f"; `{f.value.text} rad` is {deg:.0f} deg: `{f.value.text} deg` meant?"
        src = "" if "tolerance" in own else " (from `defaults`)"
        yield Finding(own.get("tolerance", f), f"tolerance {deg:.3g} deg{src} ends `turn` block "
                                               f"`{b.name}` as soon as the heading is within "
                                               f"{deg:.3g} deg of its goal, so it may hardly "
                                               f"turn{hint}")


# ---- L039: a colour that already holds when the block starts ----------------------------------


@rule("L039", "color-already-holds", "a `color` end condition that already holds when its block "
      "starts, because the block before it ended on that same colour",
      "end this block on another colour (`color white` to have crossed the line), or let the "
      "block before it go on here only when it did not find the colour (docs/rules/L039.md)")
def color_already_holds(ctx: LintContext) -> Iterator[Finding]:
    for b, dst, c, pc in _conditions_of(ctx, A.ColorCond):
        if ctx.plan is None or not isinstance(pc, P.ColorEnd):
            continue
        same = ((src, ways, usual) for src, ways, usual in _leading_in(ctx.plan, dst, P.ColorEnd)
                if all(w.color == pc.color for w in usual))
        found = next(same, None)
        if found is None:
            continue
        src, ways, usual = found
        others = [w.text for w in ways if w is not None and not isinstance(w, P.ColorEnd)]
        also = f", with {' and '.join(f'`{o}`' for o in others)} only as its fallback" if others \
            else ""
        yield Finding(c, f"block `{b.name}` starts on {pc.color}: block `{src.name}` goes on into "
                         f"it on `{usual[0].text}`{also}, so `{T.condition(c, with_branch=False)}` "
                         f"holds from the first tick and `{b.name}` ends at once")


# ---- L040: a profile unlike the robot the dry run simulates -------------------------------------

GEOMETRY_FACTOR = 1.5
"""How far a profile's wheel radius or half tread may stray from the simulated robot's, as a
factor either way: the robots teams build differ by less (an EV3's 50 mm wheel and 88 mm half
tread against the NXTway-GS's 40 and 70 are 1.25 and 1.26), while a unit, a digit or a half
slipped in an edit is 2 or 10."""


def _geometry(ctx: LintContext, p: A.Profile) -> Iterator[tuple[A.Node, str, float, float]]:
    """(where, key, the profile's value, the simulated robot's) of each geometry field the
    profile writes itself (an inherited one is its base's finding)."""
    robot = ctx.robot
    assert robot is not None  # needs_robot
    for key, real in (("wheel_radius", robot.wheel_radius_mm), ("half_tread", robot.half_tread_mm)):
        f = _own(p, key)
        if f is None or real is None or not f.values:
            continue
        v = ctx.values.scalar(f.values[0], "length", f"`{key}`")
        if v is not None and v > 0:
            yield f, key, v, real


@rule("L040", "profile-unlike-robot", "a profile whose wheel radius or half tread is far from the "
      "robot the dry run simulates", "check the value and its unit against the robot (`aek "
      "calibrate odometry` measures both, docs/calibrate.md)", needs_robot=True)
def profile_unlike_robot(ctx: LintContext) -> Iterator[Finding]:
    if ctx.robot is None:
        return
    for name, p in ctx.checked.symbols.profiles.items():
        for where, key, v, real in _geometry(ctx, p):
            ratio = v / real
            if 1 / GEOMETRY_FACTOR <= ratio <= GEOMETRY_FACTOR:
                continue
            how = f"{ratio:.2g} times"
            turns = ("every distance it counts" if key == "wheel_radius"
                     else "every turn it counts")
            yield Finding(where, f"profile `{name}`'s {key} {v:g} mm is {how} the {real:g} mm of "
                                 f"the robot the dry run simulates: odometry gets {turns} wrong "
                                 "by that factor, and the areas, headings and distances that end "
                                 "the blocks with it")
