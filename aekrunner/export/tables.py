"""A plan as the C runtime's tables (aek_plan.h) in ctypes memory: `Tables(plan).c` is the aek_plan.

Why a module of its own: this is the exporter's first half and the bridge of `aek run --runtime c`:
the C runtime (aek_runtime.c) runs a `plan.Plan` from these tables, built here from the same plan
the Python Interpreter runs. Every array the tables point to is kept alive by the `Tables` object
(`keep`), so it must outlive the run. The plan's profile is read as the Interpreter reads it
(balancer_params, the gyro offset's 600.0 default), corrections as the runtime's geometry.Region
has them, and the names (sections, items, abort reasons, observations, corrections) become
string tables that the C's events index.
"""

from __future__ import annotations

import ctypes
from ctypes import POINTER, c_char_p, c_int
from typing import Any

from .. import plan as P
from ..runtime.geometry import Region
from ..runtime.interpret import balancer_params
from ..runtime.light import COLOR_CODES
from .cstructs import (
    STRS,
    CAdjust,
    CArea,
    CBalancerParams,
    CBlock,
    CBranch,
    CCase,
    CCorrection,
    CDecision,
    CEnd,
    CExit,
    CExprNode,
    CHue,
    CItem,
    CMethod,
    CNavigateMethod,
    CPlan,
    CRamp,
    CRegion,
    CScanMethod,
    CStraightMethod,
    CTraceMethod,
    CTurnMethod,
    CWindow,
    real,
)

METHOD_KINDS = {"trace": 0, "navigate": 1, "turn": 2, "straight": 3, "stop": 4, "scan": 5}
HEADINGS = {"odometry": 0, "imu": 1}  # AEK_HEADING_*
END_KINDS = {"area": 0, "distance": 1, "time": 2, "color": 3, "step": 4, "turned": 5, "sonar": 6,
             "pitch": 7}
SIDES = {"left": 0, "right": 1}
FINISH, ABORT, NEXT = -1, -2, -3  # AEK_BRANCH_*
EXPR_OBS, EXPR_NOT, EXPR_AND, EXPR_OR = range(4)


class Tables:
    """The C tables of one plan (`c`, an aek_plan for `profile`, else the plan's default profile)
    and everything they point to (kept alive here); the name lists are what the C's events index."""

    def __init__(self, plan: P.Plan, profile: str | None = None) -> None:
        self.plan = plan
        self.keep: list[Any] = []
        self.sections = list(dict.fromkeys(it.section for it in plan.items))
        self.names = [getattr(it, "name", "") for it in plan.items]
        self.reasons: list[str] = []
        self.obs: list[str] = []
        self.correction_names = list(plan.corrections)
        prof = plan.profiles[profile or plan.default_profile]
        items = (CItem * max(1, len(plan.items)))()
        for n, it in enumerate(plan.items):
            items[n] = self.item(it)
        corrs = (CCorrection * max(1, len(plan.corrections)))()
        for n, c in enumerate(plan.corrections.values()):
            corrs[n] = self.correction(n, c)
        bp = balancer_params(prof)
        light = plan.light
        hues = [CHue(COLOR_CODES[h.name], h.lo_deg, h.hi_deg) for h in light.hues]
        self.c = CPlan(
            drive=0 if prof.drive == "balance" else 1,
            balancer=CBalancerParams(bp.a_d, bp.a_r, (real * 4)(*bp.k_f), bp.k_i, bp.k_phidot,
                                     bp.k_thetadot, bp.battery_gain, bp.battery_offset, bp.exec_period_s),
            wheel_radius_mm=prof.wheel_radius_mm, half_tread_mm=prof.half_tread_mm,
            gyro_offset=prof.gyro_offset if prof.gyro_offset is not None else 600.0,
            heading=HEADINGS[prof.heading],  # the Interpreter's imu: heading == "imu"
            white=light.white, black=light.black, has_gray=light.gray is not None,
            gray=light.gray if light.gray is not None else 0.0, smoothing=light.smoothing,
            hues=self.array(CHue, hues) if hues else None, n_hues=len(hues),
            saturation_pct=light.saturation_pct, brightness_pct=light.brightness_pct,
            rgb=light.rgb, items=items, n_items=len(plan.items), corrections=corrs,
            n_corrections=len(plan.corrections),
            start=self.branch(plan.start))
        self.keep += [items, corrs]
        for field, names in (("section_names", self.sections), ("item_names", self.names),
                             ("reasons", self.reasons), ("obs_names", self.obs),
                             ("correction_names", self.correction_names)):
            arr = (c_char_p * max(1, len(names)))(*[s.encode() for s in names])
            self.keep.append(arr)
            setattr(self.c, field, ctypes.cast(arr, STRS))
        self.c.n_sections = len(self.sections)
        self.c.n_item_names = len(self.names)
        self.c.n_reasons = len(self.reasons)
        self.c.n_obs = len(self.obs)

    def array(self, ctype: Any, values: list[Any]) -> Any:
        arr = (ctype * max(1, len(values)))(*values)
        self.keep.append(arr)
        return ctypes.cast(arr, POINTER(ctype))

    def obs_index(self, name: str) -> int:
        if name not in self.obs:
            self.obs.append(name)
        return self.obs.index(name)

    def branch(self, b: P.Branch | None) -> CBranch:
        if b is None:
            return CBranch(NEXT, -1)
        reason = -1
        if b.index == P.ABORT and b.reason:
            if b.reason not in self.reasons:
                self.reasons.append(b.reason)
            reason = self.reasons.index(b.reason)
        return CBranch(b.index, reason)

    def area(self, a: P.Area) -> CArea:
        if isinstance(a, P.RectArea):
            return CArea(shape=0, x1=a.x1, y1=a.y1, x2=a.x2, y2=a.y2)
        if isinstance(a, P.CircleArea):
            return CArea(shape=1, cx=a.cx, cy=a.cy, r=a.r)
        assert isinstance(a, P.PolygonArea)
        return CArea(shape=2, n=len(a.points), xs=self.array(real, [p[0] for p in a.points]),
                     ys=self.array(real, [p[1] for p in a.points]))

    def end(self, e: P.EndCondition) -> CEnd:
        c = CEnd(kind=END_KINDS[e.kind], branch=self.branch(e.branch).index)
        if isinstance(e, P.AreaEnd):
            c.area = self.area(e.area)
        elif isinstance(e, P.DistanceEnd):
            c.distance_mm = e.distance_mm
        elif isinstance(e, P.TimeEnd):
            c.time_ms = e.time_ms
        elif isinstance(e, P.ColorEnd):
            c.color, c.samples = COLOR_CODES[e.color], e.samples
        elif isinstance(e, P.StepEnd):
            c.above, c.over_ms = e.above, e.over_ms
        elif isinstance(e, P.TurnedEnd):
            c.angle_deg = e.angle_deg
        elif isinstance(e, P.SonarEnd):
            c.below_mm = e.below_mm
        else:
            assert isinstance(e, P.PitchEnd)
            c.above_deg, c.hold_ms = e.above_deg, e.hold_ms
        return c

    def method(self, m: P.Method) -> CMethod:
        c = CMethod(kind=METHOD_KINDS[m.kind], label=m.label.encode())
        if isinstance(m, P.Trace):
            getattr(c, "as").trace = CTraceMethod(SIDES[m.edge], m.speed, m.p, m.i, m.d, m.target)
        elif isinstance(m, P.Navigate):
            getattr(c, "as").navigate = CNavigateMethod(m.x, m.y, m.speed, m.p, m.i, m.d)
        elif isinstance(m, P.Turn):
            getattr(c, "as").turn = CTurnMethod(m.relative, m.angle_deg, m.speed, m.tolerance_deg, m.p)
        elif isinstance(m, P.Straight):
            getattr(c, "as").straight = CStraightMethod(m.speed, m.p, m.d)
        elif isinstance(m, P.Scan):
            wins = [CWindow(w.from_deg, w.to_deg) for w in m.detect]
            getattr(c, "as").scan = CScanMethod(SIDES[m.direction], m.speed, m.range_mm,
                                                self.array(CWindow, wins), len(wins))
        return c

    def expr(self, e: P.Expr) -> list[CExprNode]:
        out: list[CExprNode] = []
        todo: list[Any] = [e]  # postfix by an explicit stack: (node) or ("op", code)
        while todo:
            x = todo.pop()
            if isinstance(x, tuple):
                out.append(CExprNode(x[1], 0))
            elif isinstance(x, P.Obs):
                out.append(CExprNode(EXPR_OBS, self.obs_index(x.name)))
            elif isinstance(x, P.Not):
                todo += [("op", EXPR_NOT), x.operand]
            else:
                todo += [("op", EXPR_AND if isinstance(x, P.And) else EXPR_OR), x.right, x.left]
        return out

    def item(self, it: P.Item) -> CItem:
        c = CItem(section=self.sections.index(it.section),
                  name=it.index if not isinstance(it, P.Exit) else -1)
        body = getattr(c, "as")
        if isinstance(it, P.Block):
            c.kind = 0
            ramp = None
            if it.ramp is not None:
                r = CRamp(it.ramp.to, it.ramp.over, 0 if it.ramp.by == "distance" else 1)
                self.keep.append(r)
                ramp = ctypes.pointer(r)
            corr = list(self.plan.corrections)
            detect = [self.obs_index(w.name) for w in it.method.detect] \
                if isinstance(it.method, P.Scan) else []
            body.block = CBlock(
                method=self.method(it.method), ramp=ramp, pwm_offset=it.pwm_offset,
                ends=self.array(CEnd, [self.end(e) for e in it.conditions]),
                end_branches=self.array(CBranch, [self.branch(e.branch) for e in it.conditions]),
                n_ends=len(it.conditions),
                corrections=self.array(c_int, [corr.index(n) for n in it.corrections]),
                n_corrections=len(it.corrections),
                detect_obs=self.array(c_int, detect) if detect else None, next=self.branch(it.next))
        elif isinstance(it, P.Decision):
            c.kind = 1
            cases = []
            for case in it.cases:
                nodes = self.expr(case.when)
                cases.append(CCase(self.array(CExprNode, nodes), len(nodes), self.branch(case.branch)))
            body.decision = CDecision(self.array(CCase, cases), len(cases), self.branch(it.otherwise))
        else:
            c.kind = 2
            body.exit = CExit(self.branch(it.branch))
        return c

    def correction(self, n: int, c: P.Correction) -> CCorrection:
        r = Region(c.area)
        region = CRegion(circle=r.circle, a=r.a, b=r.b, c=r.c, d=r.d, n=len(r.xs))
        for k, (x, y) in enumerate(zip(r.xs, r.ys, strict=True)):
            region.xs[k], region.ys[k] = x, y

        def adj(a: P.Adjust | None) -> CAdjust:
            return CAdjust(0, 0, 0.0) if a is None else CAdjust(1, a.relative, a.value)

        return CCorrection(n, region, adj(c.heading), adj(c.x), adj(c.y))
