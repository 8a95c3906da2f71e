"""The C runtime (tasks, scheduler, interpreter: aekrunner/export/c/runtime/aek_runtime.c) runs a plan
as the Python Interpreter does, bit for bit.

Each plan is compiled from strategy text, turned into the C tables (the exporter's part, below,
kept here until the exporter exists), run by the C runtime on a kinematic fake robot reached
through ctypes callbacks, and run by the Python Interpreter on an identical fake. Compared: the
shared state at every `advance` (after each tick instant's tasks; floats by their bits), the
advance steps, the host tasks' calls (trace and supervisor, where the Python runs them), the block
visits (which block, which end fired, when), the sections, the corrections and the result. No C
compiler is a failure here, not a skip.
"""

from __future__ import annotations

import ctypes
import math
import struct
import textwrap
from ctypes import CFUNCTYPE, POINTER, c_char_p, c_double, c_int, c_int32, c_void_p
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from aekrunner import plan as P
from aekrunner.dsl.compile import compile_plan
from aekrunner.dsl.load import load
from aekrunner.export.cbuild import RUNTIME_DIR, build
from aekrunner.runtime.fakes import BandFloor, KinematicRobot
from aekrunner.runtime.geometry import Region
from aekrunner.runtime.interpret import MAX_HOPS, MAX_RESTARTS, Interpreter, balancer_params
from aekrunner.runtime.light import COLOR_CODES
from aekrunner.runtime.state import FIELDS

real = c_double
POLYGON_MAX = 32
SOURCES = sorted(RUNTIME_DIR.glob("*.c"))

# ---- ctypes mirrors of the C structs --------------------------------------------------------------


class CState(ctypes.Structure):
    _fields_ = [("time_ms", c_int32), *[(n, real) for n in (
        "forward", "turn", "pwm_offset", "gyro", "gyro_offset", "pitch", "enc_left", "enc_right",
        "battery_mv")], ("pwm_left", c_int), ("pwm_right", c_int), *[(n, real) for n in (
            "x", "y", "heading", "distance", "min_x", "max_x", "min_y", "max_y", "light_raw",
            "light_smooth", "light_norm")], ("color", c_int), ("sonar_mm", real),
        ("scan_active", c_int), ("scan_seq", c_int32), ("scan_start_heading", real),
        ("scan_hits", c_int32)]


class CWindow(ctypes.Structure):
    _fields_ = [("from_deg", real), ("to_deg", real)]


class CTraceMethod(ctypes.Structure):
    _fields_ = [("edge", c_int), *[(n, real) for n in ("speed", "p", "i", "d", "target")]]


class CNavigateMethod(ctypes.Structure):
    _fields_ = [(n, real) for n in ("x", "y", "speed", "p", "i", "d")]


class CTurnMethod(ctypes.Structure):
    _fields_ = [("relative", c_int), *[(n, real) for n in ("angle_deg", "speed", "tolerance_deg", "p")]]


class CStraightMethod(ctypes.Structure):
    _fields_ = [(n, real) for n in ("speed", "p", "d")]


class CScanMethod(ctypes.Structure):
    _fields_ = [("direction", c_int), ("speed", real), ("range_mm", real), ("detect", POINTER(CWindow)),
                ("n_detect", c_int)]


class CMethodAs(ctypes.Union):
    _fields_ = [("trace", CTraceMethod), ("navigate", CNavigateMethod), ("turn", CTurnMethod),
                ("straight", CStraightMethod), ("scan", CScanMethod)]


class CMethod(ctypes.Structure):
    _fields_ = [("kind", c_int), ("label", c_char_p), ("as", CMethodAs)]


class CRamp(ctypes.Structure):
    _fields_ = [("to", real), ("over", real), ("by", c_int)]


class CArea(ctypes.Structure):
    _fields_ = [("shape", c_int), ("x1", real), ("y1", real), ("x2", real), ("y2", real),
                ("cx", real), ("cy", real), ("r", real), ("n", c_int), ("xs", POINTER(real)),
                ("ys", POINTER(real))]


class CEnd(ctypes.Structure):
    _fields_ = [("kind", c_int), ("branch", c_int), ("area", CArea), ("distance_mm", real),
                ("time_ms", real), ("color", c_int), ("samples", c_int), ("above", real),
                ("over_ms", real), ("angle_deg", real), ("below_mm", real), ("above_deg", real),
                ("hold_ms", real)]


class CRegion(ctypes.Structure):
    _fields_ = [("circle", c_int), ("a", real), ("b", real), ("c", real), ("d", real),
                ("n", c_int), ("xs", real * POLYGON_MAX), ("ys", real * POLYGON_MAX)]


class CAdjust(ctypes.Structure):
    _fields_ = [("present", c_int), ("relative", c_int), ("value", real)]


class CCorrection(ctypes.Structure):
    _fields_ = [("id", c_int), ("area", CRegion), ("heading", CAdjust), ("x", CAdjust), ("y", CAdjust)]


class CBalancerParams(ctypes.Structure):
    _fields_ = [("a_d", real), ("a_r", real), ("k_f", real * 4), ("k_i", real), ("k_phidot", real),
                ("k_thetadot", real), ("battery_gain", real), ("battery_offset", real),
                ("exec_period_s", real)]


class CBranch(ctypes.Structure):
    _fields_ = [("index", c_int), ("reason", c_int)]


class CExprNode(ctypes.Structure):
    _fields_ = [("op", c_int), ("obs", c_int)]


class CCase(ctypes.Structure):
    _fields_ = [("nodes", POINTER(CExprNode)), ("n_nodes", c_int), ("branch", CBranch)]


class CBlock(ctypes.Structure):
    _fields_ = [("method", CMethod), ("ramp", POINTER(CRamp)), ("pwm_offset", real),
                ("ends", POINTER(CEnd)), ("end_branches", POINTER(CBranch)), ("n_ends", c_int),
                ("corrections", POINTER(c_int)), ("n_corrections", c_int),
                ("detect_obs", POINTER(c_int)), ("next", CBranch)]


class CDecision(ctypes.Structure):
    _fields_ = [("cases", POINTER(CCase)), ("n_cases", c_int), ("otherwise", CBranch)]


class CExit(ctypes.Structure):
    _fields_ = [("branch", CBranch)]


class CItemAs(ctypes.Union):
    _fields_ = [("block", CBlock), ("decision", CDecision), ("exit", CExit)]


class CItem(ctypes.Structure):
    _fields_ = [("kind", c_int), ("section", c_int), ("name", c_int), ("as", CItemAs)]


STRS = POINTER(c_char_p)


class CPlan(ctypes.Structure):
    _fields_ = [("drive", c_int), ("balancer", CBalancerParams), ("wheel_radius_mm", real),
                ("half_tread_mm", real), ("gyro_offset", real), ("white", real), ("black", real),
                ("has_gray", c_int), ("gray", real), ("smoothing", c_int), ("items", POINTER(CItem)),
                ("n_items", c_int), ("corrections", POINTER(CCorrection)), ("n_corrections", c_int),
                ("start", CBranch), ("section_names", STRS), ("n_sections", c_int),
                ("item_names", STRS), ("n_item_names", c_int), ("reasons", STRS), ("n_reasons", c_int),
                ("obs_names", STRS), ("n_obs", c_int), ("correction_names", STRS)]


ENCODERS = CFUNCTYPE(None, c_void_p, POINTER(real), POINTER(real))
READ = CFUNCTYPE(real, c_void_p)
TIME = CFUNCTYPE(c_int32, c_void_p)
SET_PWM = CFUNCTYPE(None, c_void_p, c_int, c_int)
ADVANCE = CFUNCTYPE(None, c_void_p, c_int32)
HOST_RUN = CFUNCTYPE(None, c_void_p, c_void_p)


class CHal(ctypes.Structure):
    _fields_ = [("ctx", c_void_p), ("encoders", ENCODERS), ("light_raw", READ), ("gyro_raw", READ),
                ("sonar_mm", READ), ("battery_mv", READ), ("time_ms", TIME), ("set_pwm", SET_PWM),
                ("advance", ADVANCE)]


class CEvent(ctypes.Structure):
    _fields_ = [("time_ms", c_int32), ("type", c_int), ("a", c_int), ("b", c_int), ("c", c_int)]


EV_RUN_START, EV_SECTION, EV_BLOCK_START, EV_BLOCK_END, EV_BRANCH, EV_DECISION, EV_SCAN_RESULT, \
    EV_CORRECTION, EV_RESULT = range(9)
RESULTS = {1: "finished", 2: "aborted", 3: "timed_out", 4: "error"}
REASON_FINISH, REASON_ABORT, REASON_HOPS, REASON_RESTARTS, REASON_TIMED_OUT, REASON_POSE_NAN = \
    range(-1, -7, -1)


@pytest.fixture(scope="module")
def lib() -> ctypes.CDLL:
    # NoCompiler propagates: no compiler is a failure, not a skip
    so = ctypes.CDLL(str(build(SOURCES, "aek_runtime_test")))
    for name in ("aek_runtime_sizeof", "aek_plan_sizeof", "aek_item_sizeof"):
        getattr(so, name).restype = ctypes.c_size_t
    so.aek_runtime_init_at.argtypes = [c_void_p, POINTER(CPlan), POINTER(CHal), real, real, real, c_int32]
    so.aek_runtime_add_host_task.argtypes = [c_void_p, c_int, c_int, HOST_RUN, HOST_RUN, c_void_p]
    so.aek_runtime_run_plan.argtypes = [c_void_p]
    so.aek_runtime_loop_blocks.argtypes = [c_void_p, POINTER(c_int), c_int]
    so.aek_runtime_event_pop.argtypes = [c_void_p, POINTER(CEvent)]
    assert so.aek_plan_sizeof() == ctypes.sizeof(CPlan)
    assert so.aek_item_sizeof() == ctypes.sizeof(CItem)
    return so


# ---- the exporter's part: plan.Plan -> C tables ---------------------------------------------------

METHOD_KINDS = {"trace": 0, "navigate": 1, "turn": 2, "straight": 3, "stop": 4, "scan": 5}
END_KINDS = {"area": 0, "distance": 1, "time": 2, "color": 3, "step": 4, "turned": 5, "sonar": 6,
             "pitch": 7}
SIDES = {"left": 0, "right": 1}
FINISH, ABORT, NEXT = -1, -2, -3
EXPR_OBS, EXPR_NOT, EXPR_AND, EXPR_OR = range(4)


class Tables:
    """The C tables of one plan and everything they point to (kept alive here)."""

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
        self.c = CPlan(
            drive=0 if prof.drive == "balance" else 1,
            balancer=CBalancerParams(bp.a_d, bp.a_r, (real * 4)(*bp.k_f), bp.k_i, bp.k_phidot,
                                     bp.k_thetadot, bp.battery_gain, bp.battery_offset, bp.exec_period_s),
            wheel_radius_mm=prof.wheel_radius_mm, half_tread_mm=prof.half_tread_mm,
            gyro_offset=prof.gyro_offset if prof.gyro_offset is not None else 600.0,
            white=light.white, black=light.black, has_gray=light.gray is not None,
            gray=light.gray if light.gray is not None else 0.0, smoothing=light.smoothing,
            items=items, n_items=len(plan.items), corrections=corrs, n_corrections=len(plan.corrections),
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


# ---- running both ---------------------------------------------------------------------------------


def bits(v: object) -> object:
    if isinstance(v, float):
        return "nan" if math.isnan(v) else struct.pack("<d", v)
    return int(v) if isinstance(v, bool) else v


def py_snapshot(s: Any) -> tuple[object, ...]:
    return tuple(bits(len(getattr(s, f)) if f == "scan_hits" else getattr(s, f)) for f in FIELDS)


def c_snapshot(s: CState) -> tuple[object, ...]:
    return tuple(bits(getattr(s, f)) for f in FIELDS)


class Recording(KinematicRobot):
    """The Python side's fake: records the state (and the step) at every advance."""

    def __init__(self, **kw: Any) -> None:
        super().__init__(**kw)
        self.steps: list[tuple[int, tuple[object, ...]]] = []
        self.interp: Interpreter | None = None

    def advance(self, dt_ms: int) -> None:
        assert self.interp is not None
        self.steps.append((dt_ms, py_snapshot(self.interp.state)))
        super().advance(dt_ms)


def run_python(plan: P.Plan, robot_kw: dict[str, Any], limit_ms: int) -> dict[str, Any]:
    robot = Recording(**robot_kw)
    interp = Interpreter(plan, robot, time_limit_ms=limit_ms, timing=False)
    robot.interp = interp
    calls: list[tuple[str, int]] = []
    trace_task = next(t for t in interp.scheduler.tasks if t.name == "trace")
    sup_task = next(t for t in interp.scheduler.tasks if t.name == "supervisor")
    for task in (trace_task, sup_task):
        def wrap(task: Any = task, orig: Any = task.update) -> None:
            calls.append((task.name, interp.state.time_ms))
            orig()
        task.update = wrap  # type: ignore[method-assign]
    result = interp.run()
    corrections = [(e["t_ms"], e["name"]) for e in result.trace.events if e["type"] == "correction"]
    return {"steps": robot.steps, "blocks": result.blocks, "sections": result.sections_reached,
            "result": (result.result, result.reason, result.t_end_ms), "calls": calls,
            "corrections": sorted(corrections), "pwm": (robot.pwm_left, robot.pwm_right)}


def run_c(lib: ctypes.CDLL, plan: P.Plan, robot_kw: dict[str, Any], limit_ms: int) -> dict[str, Any]:
    robot = KinematicRobot(**robot_kw)
    tables = Tables(plan)
    buf = ctypes.create_string_buffer(lib.aek_runtime_sizeof())
    state = CState.from_buffer(buf)
    steps: list[tuple[int, tuple[object, ...]]] = []
    events: list[CEvent] = []
    calls: list[tuple[str, int]] = []

    def drain() -> None:
        ev = CEvent()
        while lib.aek_runtime_event_pop(buf, ctypes.byref(ev)):
            events.append(CEvent(ev.time_ms, ev.type, ev.a, ev.b, ev.c))

    def encoders(_ctx: Any, left: Any, right: Any) -> None:
        left[0], right[0] = robot.encoders()

    def advance(_ctx: Any, dt: int) -> None:
        steps.append((dt, c_snapshot(state)))
        drain()
        robot.advance(dt)

    def set_pwm(_ctx: Any, left: int, right: int) -> None:
        robot.set_pwm(left, right)

    hal = CHal(None, ENCODERS(encoders), READ(lambda _c: robot.light_raw()),
               READ(lambda _c: robot.gyro_raw()), READ(lambda _c: robot.sonar_mm()),
               READ(lambda _c: robot.battery_mv()), TIME(lambda _c: robot.time_ms()),
               SET_PWM(set_pwm), ADVANCE(advance))
    hosts = [HOST_RUN(lambda _c, _rt, name=name: calls.append((name, state.time_ms)))
             for name in ("trace", "supervisor")]
    no_stop = HOST_RUN()  # NULL: no stop hook
    assert lib.aek_runtime_init_at(buf, ctypes.byref(tables.c), ctypes.byref(hal), 0.0, 0.0, 0.0,
                                   limit_ms) == 0
    assert lib.aek_runtime_add_host_task(buf, 10, -10, hosts[0], no_stop, None) == 0
    assert lib.aek_runtime_add_host_task(buf, 10, -20, hosts[1], no_stop, None) == 0
    lib.aek_runtime_run_plan(buf)
    drain()
    loop = (c_int * 8)()
    n_loop = lib.aek_runtime_loop_blocks(buf, loop, 8)
    return {"steps": steps, "events": events, "tables": tables, "calls": calls, "t_end": state.time_ms,
            "loop": (n_loop, list(loop[:min(n_loop, 8)])),
            "pwm": (robot.pwm_left, robot.pwm_right)}


def c_outcome(c: dict[str, Any], plan: P.Plan, limit_ms: int) -> dict[str, Any]:
    """The C events read back as the Python RunResult's blocks, sections and result."""
    t: Tables = c["tables"]
    blocks, sections, corrections = [], [], []
    started: dict[int, int] = {}
    result = None
    for ev in c["events"]:
        if ev.type == EV_SECTION:
            sections.append(t.sections[ev.a])
        elif ev.type == EV_BLOCK_START:
            started[ev.a] = ev.time_ms
        elif ev.type == EV_BLOCK_END:
            b = plan.items[ev.a]
            assert isinstance(b, P.Block)
            if ev.b < 0:
                fired = RESULTS[ev.c]
            elif ev.b < len(b.conditions):
                fired = b.conditions[ev.b].text
            else:
                fired = "heading reached"
            blocks.append({"name": b.name, "section": b.section, "start_ms": started[ev.a],
                           "end_ms": ev.time_ms, "fired": fired})
        elif ev.type == EV_CORRECTION:
            corrections.append((ev.time_ms, t.correction_names[ev.a]))
        elif ev.type == EV_RESULT:
            result = (RESULTS[ev.a], reason_text(t, plan, ev, limit_ms, c["loop"]), c["t_end"])
    return {"blocks": blocks, "sections": sections, "result": result, "corrections": sorted(corrections)}


def reason_text(t: Tables, plan: P.Plan, ev: CEvent, limit_ms: int,
                loop: tuple[int, list[int]]) -> str:
    if ev.b >= 0:
        return t.reasons[ev.b]
    if ev.b == REASON_FINISH:
        return "finish"
    if ev.b == REASON_ABORT:
        return "abort"
    if ev.b == REASON_HOPS:
        return f"more than {MAX_HOPS} branches without a block: a loop of decisions"
    if ev.b == REASON_TIMED_OUT:
        name = getattr(plan.items[ev.c], "name", None) if ev.c >= 0 else None
        return f"timed out in block {name!r} after {limit_ms / 1000:g} s"
    if ev.b == REASON_RESTARTS:  # Interpreter._loop_reason
        n, items = loop
        shown = ", ".join(repr(getattr(plan.items[i], "name", "")) for i in items[:5])
        more = f" and {n - 5} more" if n > 5 else ""
        what = "block" if n == 1 else "blocks"
        return (f"{MAX_RESTARTS} restarts in a row of blocks that end at their first check: "
                f"a loop of {what} {shown}{more}")
    if ev.b == REASON_POSE_NAN:
        return "the pose estimate is not a number"
    return f"C reason {ev.b}"


def compare(lib: ctypes.CDLL, text: str, limit_ms: int = 20_000, **robot_kw: Any) -> dict[str, Any]:
    loaded = load("t.aek", textwrap.dedent(text))
    assert loaded.ok and loaded.checked is not None, loaded.diagnostics
    plan = compile_plan(loaded.checked)
    py = run_python(plan, robot_kw, limit_ms)
    c = run_c(lib, plan, robot_kw, limit_ms)
    out = c_outcome(c, plan, limit_ms)
    assert len(c["steps"]) == len(py["steps"])
    for n, (cs, ps) in enumerate(zip(c["steps"], py["steps"], strict=True)):
        if cs != ps:
            diff = [f for f, a, b in zip(FIELDS, cs[1], ps[1], strict=True) if a != b]
            pytest.fail(f"advance {n} (t={ps[1][0]}): dt {cs[0]} vs {ps[0]}, fields differ: {diff}")
    assert c["calls"] == py["calls"]
    assert out["blocks"] == py["blocks"]
    assert out["sections"] == py["sections"]
    assert out["corrections"] == py["corrections"]
    assert out["result"] == py["result"]
    assert c["pwm"] == py["pwm"]
    return py


# ---- plans ----------------------------------------------------------------------------------------

HEAD = '''
strategy "c"
light { white 400 black 800 gray 600 smoothing 3 }
profile fake { drive direct wheel_radius 40 mm half_tread 70 mm }
'''

ROBOT: dict[str, Any] = {"tread_mm": 140, "light": BandFloor(x_bands=((600, 640),))}


def test_sections_branches_color_time_and_turn(lib: ctypes.CDLL) -> None:
    py = compare(lib, HEAD + '''
        section start {
          block "forward" straight { speed 50 until distance 300 mm }
          block "wait" stop { until { color black -> never
                                      time 500 ms -> second } }
        }
        section never { block "unused" stop { until time 1 s -> abort "wrong branch" } }
        section second {
          block "to the line" straight { speed 40 until { color black -> third
                                                          time 5 s -> abort "no line" } }
        }
        section third { block "spin" turn by 90 deg { speed 30 } finish }
    ''', **ROBOT)
    assert py["result"][:2] == ("finished", "finish")
    assert [b["fired"] for b in py["blocks"]][-1] == "heading reached"


def test_abort_with_reason(lib: ctypes.CDLL) -> None:
    py = compare(lib, HEAD + '''
        section start {
          block "look" straight { speed 40 until { color black -> abort "found it"
                                                   time 5 s } }
        }
    ''', **ROBOT)
    assert py["result"][:2] == ("aborted", "found it")


def test_trace_and_navigate(lib: ctypes.CDLL) -> None:
    compare(lib, HEAD + '''
        section start {
          block "go" navigate to (500 mm, 200 mm) { speed 40 pd 1 0.5 until distance 400 mm }
          block "line" trace left { speed 30 pd 0.8 2 target 600 until time 800 ms }
          block "line2" trace right { speed 30 pid 1 0.1 2 target 600 until time 500 ms }
          finish
        }
    ''', tread_mm=140, light=BandFloor(y_bands=((150, 260),)))


def test_scan_and_decision(lib: ctypes.CDLL) -> None:
    text = '''
        strategy "scan"
        profile fake { drive direct }
        section look {
          block "scan" scan left {
            speed 40
            range 45 cm
            detect front from 0 deg to 30 deg
            detect side from 60 deg to 120 deg
            until turned 120 deg
          }
          decide "route" {
            when front and not side -> front_only
            when side or not front -> side_seen
            otherwise -> finish
          }
        }
        section front_only { block "a" stop { until time 10 ms -> finish } }
        section side_seen { block "b" stop { until time 10 ms -> finish } }
    '''
    py = compare(lib, text, tread_mm=162, walls=[((300.0, -500.0), (300.0, 500.0))])
    assert py["sections"] == ["look", "front_only"]
    py = compare(lib, text, tread_mm=162, walls=[((-500.0, 300.0), (500.0, 300.0))])
    assert py["sections"] == ["look", "side_seen"]


def test_correction(lib: ctypes.CDLL) -> None:
    py = compare(lib, '''
        strategy "corr"
        profile fake { drive direct }
        correction X { x 1000 mm  heading 0 deg  within rect (190 mm, -50 mm) .. (260 mm, 50 mm) }
        correction Y { y 5 mm  within circle (400 mm, 0 mm) r 60 mm }
        section main {
          block "go" straight { speed 40 correct X until distance 500 mm }
          block "back" turn to 180 deg { speed 30 }
          block "return" straight { speed 40 correct Y until distance 900 mm }
        }
    ''', tread_mm=162)
    assert len(py["corrections"]) >= 1


def test_timed_out(lib: ctypes.CDLL) -> None:
    py = compare(lib, HEAD + 'section s { block "wait" stop { until time 10 s } }', limit_ms=3_000,
                 **ROBOT)
    assert py["result"][0] == "timed_out"


def test_balancing_profile(lib: ctypes.CDLL) -> None:
    compare(lib, '''
        strategy "bal"
        profile p { drive balance gyro_offset 610 }
        section s { block "go" straight { speed 30 until time 700 ms } finish }
    ''', tread_mm=162, gyro_offset=600.0)


def test_restart_loop(lib: ctypes.CDLL) -> None:
    py = compare(lib, '''
        strategy "loop"
        profile fake { drive direct }
        section main {
          block "a" stop { until time 1 ms -> "b" }
          block "b" stop { until time 1 ms -> "a" }
        }
    ''', limit_ms=1_500_000, tread_mm=162)
    assert py["result"][0] == "aborted" and str(MAX_RESTARTS) in py["result"][1]


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                 HealthCheck.function_scoped_fixture])
@given(speed=st.integers(10, 90), dist=st.integers(50, 600), p=st.floats(0.1, 3.0),
       d=st.floats(0.0, 3.0), angle=st.integers(-170, 170))
def test_hypothesis_straight_turn(lib: ctypes.CDLL, speed: int, dist: int, p: float, d: float,
                                  angle: int) -> None:
    compare(lib, HEAD + f'''
        section s {{
          block "go" straight {{ speed {speed} pd {p!r} {d!r} until distance {dist} mm }}
          block "spin" turn by {angle} deg {{ speed {speed} }}
          block "line" trace left {{ speed {speed} pd {p!r} {d!r} target 600 until time 300 ms }}
          finish
        }}
    ''', limit_ms=20_000, **ROBOT)


def test_speed_ramps_by_distance_and_time(lib: ctypes.CDLL) -> None:
    compare(lib, HEAD + '''
        section s {
          block "up" straight { speed 20 to 70 over 300 mm until distance 500 mm }
          block "down" trace left { speed 60 to 20 over 400 ms pd 1 1 target 600 until time 700 ms }
          finish
        }
    ''', **ROBOT)
