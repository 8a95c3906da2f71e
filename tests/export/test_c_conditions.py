"""The C runtime's end conditions give the Python runtime's results bit for bit
(aekrunner/export/c/runtime/aek_conditions.c against aekrunner/runtime/conditions.py).

The same plan end conditions are built in Python (`CONDITIONS[kind].from_plan`) and in C (a table
of `aek_end`), started from the same state and fed the same 300 ticks of state; the same condition
must fire at the same tick and every internal value must be the same. Floats are compared by their
bits (so -0.0 is not 0.0), except that any NaN matches any NaN: a NaN's payload after an addition
of two NaNs is the compiler's choice of operand order. No C compiler is a failure, not a skip.
"""

from __future__ import annotations

import ctypes
import math
import random
import re
import struct
from ctypes import POINTER, byref, c_char_p, c_int, c_int64, c_size_t, c_uint32
from pathlib import Path

import pytest
from c_helpers import bits, code_only, load_library, same
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from aekrunner import plan as P
from aekrunner.export.cbuild import RUNTIME_DIR
from aekrunner.export.cstructs import (
    CONDITIONS_MAX,
    POLYGON_MAX,
    REAL_P,
    STEP_WINDOW_MAX,
    CArea,
    CAreaCond,
    CColorCond,
    CCondition,
    CConditionSet,
    CDistanceCond,
    CEnd,
    CPitchCond,
    CRegion,
    CSonarCond,
    CState,
    CStepCond,
    CTimeCond,
    CTurnedCond,
    real,
)
from aekrunner.field import turned_rect
from aekrunner.runtime.conditions import (
    CONDITIONS,
    DRIVE_PERIOD_MS,
    AreaCondition,
    ColorCondition,
    Condition,
    ConditionSet,
    DistanceCondition,
    PitchCondition,
    SonarCondition,
    StepCondition,
    TimeCondition,
    TurnedCondition,
)
from aekrunner.runtime.geometry import Region
from aekrunner.runtime.light import BLACK, COLOR_CODES, COLOR_NAMES, GRAY, WHITE
from aekrunner.runtime.state import FIELDS, SharedState

SOURCES = [RUNTIME_DIR / "aek_conditions.c", RUNTIME_DIR / "aek_geometry.c"]
OWN = [RUNTIME_DIR / "aek_conditions.c", RUNTIME_DIR / "aek_conditions.h"]

OK, E_KIND, E_AREA, E_COLOR, E_SAMPLES, E_WINDOW, E_ROUND, E_TOO_MANY = 0, -1, -2, -3, -4, -5, -6, -7
FINISH, ABORT, NEXT = -1, -2, -3
RECT, CIRCLE, POLYGON = 0, 1, 2
KINDS = list(CONDITIONS)  # aek_end_kind's order
TIME_LIMIT = 2**40
INT32_MIN, INT32_MAX = -(2**31), 2**31 - 1


def props(examples: int) -> settings:
    return settings(max_examples=examples, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


S = POINTER(CState)
SIGNATURES: dict[str, tuple[object, ...]] = {  # name: (restype, *argtypes)
    "aek_area_condition_init": (c_int, POINTER(CAreaCond), POINTER(CArea)),
    "aek_area_condition_rect": (c_int, POINTER(CAreaCond), real, real, real, real),
    "aek_area_condition_circle": (c_int, POINTER(CAreaCond), real, real, real),
    "aek_area_condition_from_plan": (c_int, POINTER(CAreaCond), POINTER(CEnd)),
    "aek_area_condition_check": (c_int, POINTER(CAreaCond), S),
    "aek_distance_condition_init": (None, POINTER(CDistanceCond), real),
    "aek_distance_condition_from_plan": (c_int, POINTER(CDistanceCond), POINTER(CEnd)),
    "aek_distance_condition_start": (None, POINTER(CDistanceCond), S),
    "aek_distance_condition_check": (c_int, POINTER(CDistanceCond), S),
    "aek_time_condition_init": (None, POINTER(CTimeCond), c_int64),
    "aek_time_condition_from_plan": (c_int, POINTER(CTimeCond), POINTER(CEnd)),
    "aek_time_condition_start": (None, POINTER(CTimeCond), S),
    "aek_time_condition_check": (c_int, POINTER(CTimeCond), S),
    "aek_color_condition_init": (c_int, POINTER(CColorCond), c_int, c_int),
    "aek_color_condition_from_plan": (c_int, POINTER(CColorCond), POINTER(CEnd)),
    "aek_color_condition_start": (None, POINTER(CColorCond), S),
    "aek_color_condition_check": (c_int, POINTER(CColorCond), S),
    "aek_step_condition_init": (c_int, POINTER(CStepCond), real, c_int),
    "aek_step_condition_from_plan": (c_int, POINTER(CStepCond), POINTER(CEnd)),
    "aek_step_condition_start": (None, POINTER(CStepCond), S),
    "aek_step_condition_add": (real, POINTER(CStepCond), real),
    "aek_step_condition_check": (c_int, POINTER(CStepCond), S),
    "aek_turned_condition_init": (None, POINTER(CTurnedCond), real),
    "aek_turned_condition_from_plan": (c_int, POINTER(CTurnedCond), POINTER(CEnd)),
    "aek_turned_condition_start": (None, POINTER(CTurnedCond), S),
    "aek_turned_condition_check": (c_int, POINTER(CTurnedCond), S),
    "aek_sonar_condition_init": (None, POINTER(CSonarCond), real),
    "aek_sonar_condition_from_plan": (c_int, POINTER(CSonarCond), POINTER(CEnd)),
    "aek_sonar_condition_check": (c_int, POINTER(CSonarCond), S),
    "aek_pitch_condition_init": (None, POINTER(CPitchCond), real, real),
    "aek_pitch_condition_from_plan": (c_int, POINTER(CPitchCond), POINTER(CEnd)),
    "aek_pitch_condition_start": (None, POINTER(CPitchCond), S),
    "aek_pitch_condition_check": (c_int, POINTER(CPitchCond), S),
    "aek_condition_from_plan": (c_int, POINTER(CCondition), POINTER(CEnd)),
    "aek_condition_start": (None, POINTER(CCondition), S),
    "aek_condition_check": (c_int, POINTER(CCondition), S),
    "aek_condition_kind_reads": (c_uint32, c_int),
    "aek_condition_reads": (c_uint32, POINTER(CCondition)),
    "aek_end_kind_name": (c_char_p, c_int),
    "aek_condition_set_init": (c_int, POINTER(CConditionSet), POINTER(CEnd), c_int),
    "aek_condition_set_reads": (c_uint32, POINTER(CConditionSet)),
    "aek_condition_set_start": (None, POINTER(CConditionSet), S),
    "aek_condition_set_check": (c_int, POINTER(CConditionSet), S),
    "aek_end_sizeof": (c_size_t,),
    "aek_condition_sizeof": (c_size_t,),
    "aek_condition_set_sizeof": (c_size_t,),
}


@pytest.fixture(scope="module")
def lib() -> ctypes.CDLL:
    return load_library(SOURCES, "aek_conditions_test", SIGNATURES)


# ---- helpers --------------------------------------------------------------------------------------


class CPlanEnd:
    """An aek_end made from a plan end condition, with the arrays its polygon points at."""

    def __init__(self, e: P.EndCondition) -> None:
        self.keep: list[object] = []
        self.end = CEnd(kind=KINDS.index(e.kind), branch=NEXT if e.branch is None else e.branch.index)
        if isinstance(e, P.AreaEnd):
            self.end.area = self.area(e.area)
        elif isinstance(e, P.DistanceEnd):
            self.end.distance_mm = e.distance_mm
        elif isinstance(e, P.TimeEnd):
            self.end.time_ms = e.time_ms
        elif isinstance(e, P.ColorEnd):
            self.end.color = COLOR_CODES.get(e.color, 99)
            self.end.samples = e.samples
        elif isinstance(e, P.StepEnd):
            self.end.above, self.end.over_ms = e.above, e.over_ms
        elif isinstance(e, P.TurnedEnd):
            self.end.angle_deg = e.angle_deg
        elif isinstance(e, P.SonarEnd):
            self.end.below_mm = e.below_mm
        else:
            assert isinstance(e, P.PitchEnd)
            self.end.above_deg, self.end.hold_ms = e.above_deg, e.hold_ms

    def area(self, a: P.Area) -> CArea:
        if isinstance(a, P.RectArea):
            return CArea(shape=RECT, x1=a.x1, y1=a.y1, x2=a.x2, y2=a.y2)
        if isinstance(a, P.CircleArea):
            return CArea(shape=CIRCLE, cx=a.cx, cy=a.cy, r=a.r)
        n = len(a.points)
        xs = (real * n)(*(p[0] for p in a.points))
        ys = (real * n)(*(p[1] for p in a.points))
        self.keep += [xs, ys]
        return CArea(shape=POLYGON, n=n, xs=ctypes.cast(xs, REAL_P), ys=ctypes.cast(ys, REAL_P))


def c_ends(ends: list[P.EndCondition]) -> tuple[ctypes.Array[CEnd], list[CPlanEnd]]:
    made = [CPlanEnd(e) for e in ends]
    return (CEnd * max(len(made), 1))(*(m.end for m in made)), made


def to_c(py: SharedState, c: CState) -> None:
    for name, ctype in CState._fields_:
        value = getattr(py, name)
        if name == "scan_hits":
            value = len(value)
        setattr(c, name, int(value) if ctype is not real else value)


def assert_region(c: CRegion, py: Region) -> None:
    assert bool(c.circle) == py.circle
    for name in "abcd":
        same(getattr(py, name), getattr(c, name), f"region.{name}")
    assert c.n == len(py.xs) == len(py.ys)
    for i in range(c.n):
        same(py.xs[i], c.xs[i], f"xs[{i}]")
        same(py.ys[i], c.ys[i], f"ys[{i}]")


def assert_step(c: CStepCond, py: StepCondition) -> None:
    same(py.threshold, c.threshold, "threshold")
    assert c.window == py.window and c.i == py._i and c.n == py._n
    same(py.last_std, c.last_std, "last_std")
    same(py._s, c.s, "_s")
    same(py._ss, c.ss, "_ss")
    same(py._shift, c.shift, "_shift")
    w = py.window
    raw = ctypes.string_at(ctypes.addressof(c.buf), 8 * w)
    if raw != struct.pack(f"<{w}d", *py._buf):  # the fast path; else which one, NaNs aside
        for k in range(w):
            same(py._buf[k], c.buf[k], f"_buf[{k}]")


def assert_condition(c: CCondition, py: Condition, region: bool = True) -> None:
    """Every field of the C condition is the Python condition's (the region's only if asked:
    it never changes after init)."""
    assert KINDS[c.kind] == py.kind
    u = c.u
    if isinstance(py, AreaCondition):
        if region:
            assert_region(u.area.region, py._region)
    elif isinstance(py, DistanceCondition):
        same(py.mm, u.distance.mm, "mm")
        same(py._d0, u.distance.d0, "_d0")
    elif isinstance(py, TimeCondition):
        assert u.time.ms == max(-TIME_LIMIT, min(TIME_LIMIT, py.ms)) and u.time.t0 == py._t0
    elif isinstance(py, ColorCondition):
        assert (u.color.color, u.color.samples, u.color.run) == (py.color, py.samples, py._run)
    elif isinstance(py, StepCondition):
        assert_step(u.step, py)
    elif isinstance(py, TurnedCondition):
        same(py.deg, u.turned.deg, "deg")
        same(py._h0, u.turned.h0, "_h0")
    elif isinstance(py, SonarCondition):
        same(py.mm, u.sonar.mm, "mm")
    else:
        assert isinstance(py, PitchCondition)
        same(py.above_deg, u.pitch.above_deg, "above_deg")
        same(py.hold_ms, u.pitch.hold_ms, "hold_ms")
        assert u.pitch.since == py._since


def py_conditions(ends: list[P.EndCondition]) -> list[Condition]:
    return [CONDITIONS[e.kind].from_plan(e) for e in ends]


def end(kind: type[P.EndCondition], **fields: object) -> P.EndCondition:
    branch = fields.pop("branch", None)
    return kind(branch=branch, text="", line=0, **fields)  # type: ignore[arg-type]


# ---- strategies -----------------------------------------------------------------------------------

branches = st.none() | st.builds(P.Branch, st.integers(-2, 60))
coord = st.floats(-3000, 3000) | st.integers(-3000, 3000).map(float) | st.sampled_from([0.0, -0.0])
rects = st.builds(P.RectArea, coord, coord, coord, coord)
circles = st.builds(P.CircleArea, coord, coord, st.floats(0, 2000) | st.sampled_from([0.0, 100.0]))
polygons = st.lists(st.tuples(coord, coord), min_size=3, max_size=POLYGON_MAX).map(
    lambda ps: P.PolygonArea(tuple(ps)))
areas = rects | circles | polygons | st.builds(turned_rect, rects, st.floats(-360, 360))
odd = st.sampled_from([math.inf, -math.inf, math.nan, 0.0, -0.0])

ends = st.one_of(
    st.builds(end, st.just(P.AreaEnd), branch=branches, area=areas),
    st.builds(end, st.just(P.DistanceEnd), branch=branches,
              distance_mm=st.floats(-10, 3000) | odd | st.sampled_from([100.0, 500.0])),
    st.builds(end, st.just(P.TimeEnd), branch=branches,
              time_ms=st.floats(-100, 1500) | st.integers(-10, 1500).map(lambda v: v + 0.5)
              | st.sampled_from([0.0, -0.0, 1e15, -1e15, 4.0, 100.0])),
    st.builds(end, st.just(P.ColorEnd), branch=branches, color=st.sampled_from(COLOR_NAMES),
              samples=st.integers(1, 12)),
    st.builds(end, st.just(P.StepEnd), branch=branches,
              above=st.floats(0, 40) | odd | st.sampled_from([-1.0, 1.0, 5.0]),
              over_ms=st.floats(-10, 300) | st.integers(0, 80).map(lambda k: 2.0 + 4.0 * k)
              | st.floats(300, 5000) | st.sampled_from([6.0, 10.0, 14.0, 8.0, 4999.0, 5000.0])),
    st.builds(end, st.just(P.TurnedEnd), branch=branches,
              angle_deg=st.floats(-400, 400) | odd | st.sampled_from([90.0, -90.0, 360.0])),
    st.builds(end, st.just(P.SonarEnd), branch=branches,
              below_mm=st.floats(0, 1000) | odd | st.sampled_from([255.0, 300.0])),
    st.builds(end, st.just(P.PitchEnd), branch=branches,
              above_deg=st.floats(-40, 40) | odd | st.sampled_from([10.0, -10.0]),
              hold_ms=st.floats(-10, 300) | odd | st.sampled_from([0.0, 4.0, 100.0])),
)


def initial_state(x: float, y: float, heading: float, gyro_offset: float, time_ms: int, distance: float,
                  pitch: float, color: int, sonar: float) -> SharedState:
    s = SharedState(x=x, y=y, heading=heading, gyro_offset=gyro_offset)
    s.time_ms, s.distance, s.pitch, s.color, s.sonar_mm = time_ms, distance, pitch, color, sonar
    return s


states = st.builds(initial_state, coord, coord, st.floats(-720, 720), st.floats(0, 1000) | st.just(600.0),
                   st.integers(0, 100_000) | st.sampled_from([0, INT32_MIN, INT32_MAX - 2000]),
                   st.floats(-5000, 5000), st.floats(-40, 40), st.integers(0, 2),
                   st.floats(0, 2000) | st.just(math.inf))


# ---- the state sequences --------------------------------------------------------------------------
# generated from a seed (300 ticks of hypothesis floats would not fit its example buffer), aimed at
# the conditions' edges: each value now and then lands on a threshold or one double beside it


def nudge(rng: random.Random, v: float) -> float:
    k = rng.random()
    if not math.isfinite(v) or k < 0.4:
        return v
    return math.nextafter(v, math.inf if k < 0.7 else -math.inf)


def drift(rng: random.Random, v: float, scale: float, targets: list[float], wild: bool) -> float:
    r = rng.random()
    if wild and r < 0.01:
        return rng.choice([math.inf, -math.inf, math.nan, -0.0, 0.0, 1e300, -1e300])
    if r < 0.45:
        return v
    if r < 0.75 or not targets:
        out = v + rng.uniform(-scale, scale)
        return out if math.isfinite(out) else rng.uniform(-scale, scale)
    if r < 0.95:
        return nudge(rng, rng.choice(targets))
    return rng.uniform(-20 * scale, 20 * scale)


class Ticks:
    """A random walk of the state the conditions read, with targets taken from the conditions."""

    def __init__(self, seed: int, conds: list[Condition], wild: bool) -> None:
        self.rng = random.Random(seed)
        self.conds = conds
        self.wild = wild
        self.sigma = 0.0
        self.xs: list[float] = []
        self.ys: list[float] = []
        for c in conds:
            if isinstance(c, AreaCondition):
                r = c._region
                if r.circle:
                    rad = math.sqrt(r.c)
                    self.xs += [r.a - rad, r.a, r.a + rad]
                    self.ys += [r.b - rad, r.b, r.b + rad]
                else:
                    self.xs += [r.a, r.b, *r.xs]
                    self.ys += [r.c, r.d, *r.ys]

    def targets(self, kind: type[Condition], ref: str, size: str) -> list[float]:
        out: list[float] = []
        for c in self.conds:
            if isinstance(c, kind):
                base, d = getattr(c, ref) if ref else 0.0, getattr(c, size)
                out += [base + d, base - d]
        return out

    def step(self, s: SharedState) -> None:
        rng, wild = self.rng, self.wild
        dt = rng.choice([4, 4, 4, 4, 4, 0, 1, 8, 40])
        if wild and rng.random() < 0.01:
            s.time_ms = rng.choice([INT32_MIN, INT32_MAX, -1, 0, rng.randint(INT32_MIN, INT32_MAX)])
        else:
            s.time_ms = max(INT32_MIN, min(INT32_MAX, s.time_ms + dt))
        s.x = drift(rng, s.x, 30.0, self.xs, wild)
        s.y = drift(rng, s.y, 30.0, self.ys, wild)
        s.distance = drift(rng, s.distance, 40.0, self.targets(DistanceCondition, "_d0", "mm"), wild)
        s.heading = drift(rng, s.heading, 10.0, self.targets(TurnedCondition, "_h0", "deg"), wild)
        s.sonar_mm = drift(rng, s.sonar_mm, 50.0, self.targets(SonarCondition, "", "mm") + [math.inf], wild)
        s.pitch = drift(rng, s.pitch, 3.0, self.targets(PitchCondition, "", "above_deg"), wild)
        if rng.random() < 0.2:
            s.color = rng.choice([WHITE, GRAY, BLACK, *([7, -1] if wild else [])])
        if rng.random() < 0.05:  # the gyro's noise changes: still, rocking, a step hit
            steps = [c.threshold for c in self.conds if isinstance(c, StepCondition)
                     and math.isfinite(c.threshold)]
            self.sigma = rng.choice([0.0, 0.5, 3.0, *(k * t for t in steps for k in (0.5, 1.0, 2.0))])
        g = s.gyro_offset + rng.gauss(0.0, self.sigma)
        if rng.random() < 0.5:
            g = float(round(g))  # the sensor's whole numbers, as the simulator gives them
        if wild and rng.random() < 0.005:
            g = rng.choice([math.inf, -math.inf, math.nan])
        s.gyro = g


TICKS = 300


def run_both(lib: ctypes.CDLL, plan_ends: list[P.EndCondition], state: SharedState, seed: int, wild: bool,
             *, as_set: bool) -> list[int]:
    """Builds the conditions in Python and C, starts them and feeds both 300 ticks; returns the
    fired index of every tick (one by one: the first true check's index, as the set would)."""
    conds = py_conditions(plan_ends)
    table, keep = c_ends(plan_ends)
    cset = CConditionSet()
    assert lib.aek_condition_set_init(byref(cset), table, len(plan_ends)) == OK
    del keep  # the table is read at init only: the polygon corners may go now
    assert cset.n == len(conds)
    pyset = ConditionSet(conds)
    cs = CState()
    to_c(state, cs)
    for i, c in enumerate(conds):
        assert_condition(cset.conditions[i], c)
    pyset.start(state)
    if as_set:
        lib.aek_condition_set_start(byref(cset), byref(cs))
    else:
        for i in range(cset.n):
            lib.aek_condition_start(byref(cset.conditions[i]), byref(cs))
    for i, c in enumerate(conds):
        assert_condition(cset.conditions[i], c, region=False)
    ticks = Ticks(seed, conds, wild)
    fired_at = []
    for tick in range(TICKS):
        ticks.step(state)
        to_c(state, cs)
        if ticks.rng.random() < 0.01:  # the block starts again (a branch back to itself)
            pyset.start(state)
            lib.aek_condition_set_start(byref(cset), byref(cs))
            for i, c in enumerate(conds):
                assert_condition(cset.conditions[i], c, region=False)
        if as_set:
            fired = pyset.check(state)
            assert lib.aek_condition_set_check(byref(cset), byref(cs)) == fired, tick
        else:
            got = [lib.aek_condition_check(byref(cset.conditions[i]), byref(cs)) for i in range(cset.n)]
            assert all(g in (0, 1) for g in got)
            want = [c.check(state) for c in conds]
            assert [bool(g) for g in got] == want, tick
            fired = want.index(True) if True in want else -1
        fired_at.append(fired)
        for i, c in enumerate(conds):
            assert_condition(cset.conditions[i], c, region=tick == TICKS - 1)
    return fired_at


# ---- property tests -------------------------------------------------------------------------------


@props(150)
@given(st.lists(ends, min_size=1, max_size=CONDITIONS_MAX), states, st.integers(0, 2**32 - 1), st.booleans())
def test_a_condition_set_is_pythons(lib, plan_ends, state, seed, wild):
    run_both(lib, plan_ends, state, seed, wild, as_set=True)


@props(150)
@given(st.lists(ends, min_size=1, max_size=6), states, st.integers(0, 2**32 - 1), st.booleans())
def test_each_condition_is_pythons(lib, plan_ends, state, seed, wild):
    run_both(lib, plan_ends, state, seed, wild, as_set=False)


wild_float = st.floats() | odd
wild_ticks = st.lists(st.tuples(st.integers(INT32_MIN, INT32_MAX) | st.integers(0, 400), wild_float,
                                wild_float, wild_float, wild_float, st.integers(-1, 3), wild_float,
                                wild_float, wild_float), min_size=1, max_size=40)


@props(200)
@given(st.lists(ends, min_size=1, max_size=CONDITIONS_MAX), states, wild_ticks)
def test_any_floats_in_the_state_are_pythons(lib, plan_ends, state, rows):
    conds = py_conditions(plan_ends)
    table, _keep = c_ends(plan_ends)
    cset = CConditionSet()
    assert lib.aek_condition_set_init(byref(cset), table, len(plan_ends)) == OK
    pyset = ConditionSet(conds)
    cs = CState()
    to_c(state, cs)
    pyset.start(state)
    lib.aek_condition_set_start(byref(cset), byref(cs))
    for tick, row in enumerate(rows):
        (state.time_ms, state.x, state.y, state.distance, state.heading, state.color, state.gyro,
         state.sonar_mm, state.pitch) = row
        to_c(state, cs)
        assert lib.aek_condition_set_check(byref(cset), byref(cs)) == pyset.check(state), tick
        for i, c in enumerate(conds):
            assert_condition(cset.conditions[i], c, region=False)


@props(300)
@given(st.floats(0, 40) | odd, st.integers(2, 12) | st.integers(2, 300) | st.sampled_from([STEP_WINDOW_MAX]),
       st.lists(wild_float | st.floats(550, 650) | st.integers(590, 610).map(float), max_size=400)
       | st.lists(st.sampled_from([0.0, -0.0]), max_size=60))
def test_the_step_windows_arithmetic_is_pythons(lib, threshold, window, samples):
    py = StepCondition(threshold, window)
    c = CStepCond()
    assert lib.aek_step_condition_init(byref(c), threshold, window) == OK
    assert_step(c, py)
    for k, v in enumerate(samples):
        if k % 97 == 96:
            py.start(SharedState())
            lib.aek_step_condition_start(byref(c), byref(CState()))
            assert_step(c, py)  # the shift stays until the next sample, as in Python
        same(py.add(v), lib.aek_step_condition_add(byref(c), v), f"add #{k}")
        assert_step(c, py)


@props(300)
@given(st.floats() | st.integers(-10**6, 10**6).map(lambda v: v / 2) | st.integers(-10**6, 10**6).map(float))
def test_rounding_of_plan_times_and_windows_is_pythons(lib, value):
    """int(round(time_ms)) and max(2, int(round(over_ms / 4))): halves to even, as Python does."""
    table, _keep = c_ends([end(P.TimeEnd, time_ms=value), end(P.StepEnd, above=1.0, over_ms=value)])
    c = CCondition()
    got = lib.aek_condition_from_plan(byref(c), byref(table[0]))
    try:
        want = TimeCondition.from_plan(end(P.TimeEnd, time_ms=value))
    except (OverflowError, ValueError):
        assert got == E_ROUND
    else:
        assert got == OK
        assert isinstance(want, TimeCondition)
        assert c.u.time.ms == max(-TIME_LIMIT, min(TIME_LIMIT, want.ms))
    got = lib.aek_condition_from_plan(byref(c), byref(table[1]))
    try:
        window = max(2, int(round(value / DRIVE_PERIOD_MS)))  # StepCondition.from_plan's, unbuilt
    except (OverflowError, ValueError):
        assert got == E_ROUND
        with pytest.raises((OverflowError, ValueError)):
            StepCondition.from_plan(end(P.StepEnd, above=1.0, over_ms=value))
        return
    if window > 4 * STEP_WINDOW_MAX:  # Python would build it (or run out of memory); C cannot
        assert got == E_WINDOW
        return
    step = StepCondition.from_plan(end(P.StepEnd, above=1.0, over_ms=value))
    assert isinstance(step, StepCondition) and step.window == window
    assert got == (OK if window <= STEP_WINDOW_MAX else E_WINDOW)
    if got == OK:
        assert_step(c.u.step, step)


# ---- plain examples -------------------------------------------------------------------------------


def c_state(**fields: object) -> CState:
    s = CState()
    to_c(SharedState(), s)
    for k, v in fields.items():
        setattr(s, k, v)
    return s


def made(lib: ctypes.CDLL, e: P.EndCondition) -> CCondition:
    table, _keep = c_ends([e])
    c = CCondition()
    assert lib.aek_condition_from_plan(byref(c), byref(table[0])) == OK
    return c


def feed(lib: ctypes.CDLL, c: CCondition, rows: list[dict[str, object]],
         start: dict | None = None) -> list[bool]:
    """Starts the C condition on the state `start` and checks it row by row (the C alone)."""
    s = c_state(**(start or {}))
    lib.aek_condition_start(byref(c), byref(s))
    out = []
    for row in rows:
        for k, v in row.items():
            setattr(s, k, v)
        out.append(bool(lib.aek_condition_check(byref(c), byref(s))))
    return out


def both(lib: ctypes.CDLL, e: P.EndCondition, rows: list[dict[str, object]],
         start: dict | None = None) -> list[bool]:
    """The C answers of feeding `rows`, after checking that they and every state are Python's."""
    c = made(lib, e)
    py = CONDITIONS[e.kind].from_plan(e)
    ps, cs = SharedState(), c_state()
    for k, v in (start or {}).items():
        setattr(ps, k, v)
        setattr(cs, k, v)
    py.start(ps)
    lib.aek_condition_start(byref(c), byref(cs))
    out = []
    for row in rows:
        for k, v in row.items():
            setattr(ps, k, v)
            setattr(cs, k, v)
        got = bool(lib.aek_condition_check(byref(c), byref(cs)))
        assert got == py.check(ps), row
        assert_condition(c, py)
        out.append(got)
    return out


def test_a_colour_needs_its_samples_in_a_row(lib):
    e = end(P.ColorEnd, color="black", samples=3)
    rows = [{"color": v} for v in (BLACK, BLACK, WHITE, BLACK, BLACK, BLACK, BLACK, GRAY)]
    assert both(lib, e, rows) == [False, False, False, False, False, True, True, False]
    c = made(lib, e)
    assert feed(lib, c, rows[:2]) == [False, False] and c.u.color.run == 2
    assert feed(lib, c, rows[:1]) == [False] and c.u.color.run == 1  # start cleared the run
    c.u.color.run = INT32_MAX - 1  # Python's run has no end; C's stops at INT32_MAX, still true
    s = c_state(color=BLACK)
    assert [lib.aek_condition_check(byref(c), byref(s)) for _ in range(3)] == [1, 1, 1]
    assert c.u.color.run == INT32_MAX


def test_a_pitch_must_hold_for_its_time(lib):
    e = end(P.PitchEnd, above_deg=-10.0, hold_ms=100.0)  # abs(): either way
    rows = [{"time_ms": t, "pitch": p} for t, p in
            [(0, 12.0), (50, -12.0), (96, 11.0), (100, 10.5), (104, 10.0), (108, 12.0), (204, 12.0),
             (208, 12.0), (212, -30.0)]]
    assert both(lib, e, rows, {"time_ms": 0}) == [False, False, False, True, False, False, False, True, True]
    c = made(lib, e)
    assert feed(lib, c, rows[:2]) == [False, False] and c.u.pitch.since == 0
    assert both(lib, end(P.PitchEnd, above_deg=5.0, hold_ms=0.0), [{"pitch": 5.0}, {"pitch": 5.5}]) == \
        [False, True]


def test_a_step_over_its_window(lib):
    e = end(P.StepEnd, above=3.9, over_ms=20.0)  # 20 / 4: a window of 5 samples
    assert made(lib, e).u.step.window == 5
    # shifted by the first sample: 0, 0, 0, 0, 10 -> mean 2, variance 100 / 5 - 4 = 16 -> 4.0
    rows = [{"gyro": g} for g in (600.0, 600.0, 600.0, 600.0, 610.0, 610.0, 610.0, 610.0, 610.0, 610.0)]
    assert both(lib, e, rows) == [False, False, False, False, True, True, True, True, False, False]
    c = made(lib, e)
    feed(lib, c, rows[:5])
    assert c.u.step.last_std == 4.0 and c.u.step.shift == 600.0
    assert both(lib, end(P.StepEnd, above=4.0, over_ms=20.0), rows[:5]) == [False] * 5  # strictly above
    # nothing fires before the window has filled after (re)start
    assert both(lib, e, [{"gyro": g} for g in (0.0, 1000.0, 0.0, 1000.0)]) == [False] * 4
    # the lap's sums start from +0.0, as sum_in_order does: a ring of -0.0 sums to +0.0
    zeros = [{"gyro": 0.0}] + [{"gyro": -0.0}] * 9  # two laps: the second all -0.0
    assert both(lib, e, zeros) == [False] * 10
    c = made(lib, e)
    feed(lib, c, zeros)
    assert [bits(v) for v in c.u.step.buf[:5]] == [bits(-0.0)] * 5 and bits(c.u.step.s) == bits(0.0)
    assert made(lib, end(P.StepEnd, above=1.0, over_ms=6.0)).u.step.window == 2  # 1.5 -> 2
    assert made(lib, end(P.StepEnd, above=1.0, over_ms=10.0)).u.step.window == 2  # 2.5 -> 2, to even
    assert made(lib, end(P.StepEnd, above=1.0, over_ms=14.0)).u.step.window == 4  # 3.5 -> 4
    assert made(lib, end(P.StepEnd, above=1.0, over_ms=-50.0)).u.step.window == 2  # max(2, ...)


def test_an_area_entered(lib):
    e = end(P.AreaEnd, area=P.RectArea(1250.0, 2750.0, 1150.0, 2650.0))
    rows = [{"x": 1100.0, "y": 2700.0}, {"x": 1150.0, "y": 2700.0}, {"x": 1251.0, "y": 2700.0},
            {"x": 1200.0, "y": 2650.0}]
    assert both(lib, e, rows) == [False, True, False, True]
    circle = end(P.AreaEnd, area=P.CircleArea(1200.0, 2700.0, 50.0))
    assert both(lib, circle, [{"x": 1240.0, "y": 2731.0}, {"x": 1240.0, "y": 2730.0}]) == [False, True]
    turned = end(P.AreaEnd, area=turned_rect(P.RectArea(0.0, 0.0, 100.0, 20.0), 90.0))
    assert both(lib, turned, [{"x": 50.0, "y": 55.0}, {"x": 65.0, "y": 10.0}]) == [True, False]
    # level-triggered: inside at block start fires on the first check
    assert both(lib, e, [{}], {"x": 1200.0, "y": 2700.0}) == [True]
    c = CAreaCond()
    assert lib.aek_area_condition_rect(byref(c), 1250.0, 2750.0, 1150.0, 2650.0) == OK
    assert_region(c.region, AreaCondition.rect(1250.0, 2750.0, 1150.0, 2650.0)._region)
    assert lib.aek_area_condition_circle(byref(c), 1.0, 2.0, 3.0) == OK
    assert_region(c.region, AreaCondition.circle(1.0, 2.0, 3.0)._region)
    assert lib.aek_area_condition_check(byref(c), byref(c_state(x=1.0, y=5.0))) == 1


def test_a_distance_from_the_blocks_start(lib):
    e = end(P.DistanceEnd, distance_mm=200.0)
    rows = [{"distance": d} for d in (1100.0, 1199.9, 1200.0)]
    assert both(lib, e, rows, {"distance": 1000.0}) == [False, False, True]
    assert both(lib, e, [{"distance": 1050.0}, {"distance": 1000.0}], {"distance": 1200.0}) == [False, True]
    c = made(lib, e)
    feed(lib, c, [], {"distance": 1234.5})
    assert c.u.distance.d0 == 1234.5


def test_time_turned_and_sonar(lib):
    assert made(lib, end(P.TimeEnd, time_ms=100.5)).u.time.ms == 100  # to even
    assert made(lib, end(P.TimeEnd, time_ms=101.5)).u.time.ms == 102
    assert made(lib, end(P.TimeEnd, time_ms=-0.5)).u.time.ms == 0
    rows = [{"time_ms": t} for t in (1000, 1099, 1100, 5000)]
    assert both(lib, end(P.TimeEnd, time_ms=100.0), rows, {"time_ms": 1000}) == [False, False, True, True]
    # the clamp to 2^40 ms changes nothing: int32 clocks never differ by that much
    far = end(P.TimeEnd, time_ms=1e15)
    assert made(lib, far).u.time.ms == TIME_LIMIT
    assert both(lib, far, [{"time_ms": INT32_MAX}], {"time_ms": INT32_MIN}) == [False]
    negative = end(P.TimeEnd, time_ms=-1e15)
    assert both(lib, negative, [{"time_ms": INT32_MIN}], {"time_ms": INT32_MAX}) == [True]
    turned = end(P.TurnedEnd, angle_deg=-90.0)
    headings = [{"heading": h} for h in (101.0, 279.9, 280.0, 100.0, 99.0)]
    assert both(lib, turned, headings, {"heading": 190.0}) \
        == [False, False, True, True, True]
    sonar = end(P.SonarEnd, below_mm=300.0)
    assert both(lib, sonar, [{"sonar_mm": v} for v in (math.inf, 300.0, 299.0, math.nan)]) == \
        [False, False, True, False]


def test_the_set_reports_the_first_in_declaration_order_and_evaluates_all(lib):
    plan_ends = [end(P.DistanceEnd, distance_mm=100.0, branch=P.Branch(4)),
                 end(P.ColorEnd, color="gray", samples=2),
                 end(P.TimeEnd, time_ms=8.0, branch=P.Branch(P.FINISH))]
    table, _keep = c_ends(plan_ends)
    assert [t.branch for t in table] == [4, NEXT, FINISH]
    cset = CConditionSet()
    assert lib.aek_condition_set_init(byref(cset), table, 3) == OK
    s = c_state(time_ms=0, color=GRAY)
    lib.aek_condition_set_start(byref(cset), byref(s))
    got = []
    for t, d in [(4, 0.0), (8, 0.0), (12, 100.0), (16, 0.0)]:
        s.time_ms, s.distance = t, d
        got.append(lib.aek_condition_set_check(byref(cset), byref(s)))
    assert got == [-1, 1, 0, 1]
    assert cset.conditions[1].u.color.run == 4  # counted on every tick, also when distance fired
    empty = CConditionSet()
    assert lib.aek_condition_set_init(byref(empty), None, 0) == OK
    assert lib.aek_condition_set_check(byref(empty), byref(s)) == ConditionSet().check(SharedState()) == -1


def test_kinds_reads_and_names_are_pythons(lib):
    assert [k.kind for k in P.END_CONDITIONS] == KINDS
    for i, kind in enumerate(KINDS):
        assert lib.aek_end_kind_name(i).decode() == kind
        want = sum(1 << FIELDS.index(f) for f in CONDITIONS[kind].reads)
        assert lib.aek_condition_kind_reads(i) == want, kind
    assert lib.aek_end_kind_name(len(KINDS)) is None and lib.aek_end_kind_name(-1) is None
    assert lib.aek_condition_kind_reads(len(KINDS)) == 0
    plan_ends = [end(P.PitchEnd, above_deg=1.0, hold_ms=1.0), end(P.AreaEnd, area=P.CircleArea(0, 0, 1)),
                 end(P.StepEnd, above=1.0, over_ms=100.0)]
    table, _keep = c_ends(plan_ends)
    cset = CConditionSet()
    assert lib.aek_condition_set_init(byref(cset), table, len(plan_ends)) == OK
    reads = ConditionSet(py_conditions(plan_ends)).reads
    assert lib.aek_condition_set_reads(byref(cset)) == sum(1 << FIELDS.index(f) for f in reads)
    assert lib.aek_condition_reads(byref(cset.conditions[0])) == (1 << FIELDS.index("pitch")) | 1
    assert DRIVE_PERIOD_MS == 4


def test_what_python_refuses_c_refuses(lib):
    def code(e: CEnd) -> int:
        return lib.aek_condition_from_plan(byref(CCondition()), byref(e))

    assert code(CEnd(kind=len(KINDS))) == E_KIND and code(CEnd(kind=-1)) == E_KIND
    # areas: the plan's types raise; C refuses the same parameters, and what it cannot hold
    with pytest.raises(ValueError):
        P.CircleArea(0.0, 0.0, -1.0)
    assert code(CEnd(kind=0, area=CArea(shape=CIRCLE, r=-1.0))) == E_AREA
    assert code(CEnd(kind=0, area=CArea(shape=CIRCLE, r=math.nan))) == E_AREA
    assert code(CEnd(kind=0, area=CArea(shape=3))) == E_AREA
    with pytest.raises(ValueError):
        P.PolygonArea(((0.0, 0.0), (1.0, 1.0)))
    xs = (real * (POLYGON_MAX + 1))(*range(POLYGON_MAX + 1))
    poly = CArea(shape=POLYGON, n=2, xs=ctypes.cast(xs, REAL_P), ys=ctypes.cast(xs, REAL_P))
    assert code(CEnd(kind=0, area=poly)) == E_AREA
    poly.n = POLYGON_MAX + 1
    assert code(CEnd(kind=0, area=poly)) == E_AREA
    poly.n = POLYGON_MAX
    assert code(CEnd(kind=0, area=poly)) == OK
    assert code(CEnd(kind=0, area=CArea(shape=POLYGON, n=3))) == E_AREA  # no corners given
    # colours: an unknown name raises; so does samples < 1
    with pytest.raises(ValueError):
        ColorCondition.from_plan(end(P.ColorEnd, color="purple", samples=1))
    assert code(CPlanEnd(end(P.ColorEnd, color="purple", samples=1)).end) == E_COLOR
    with pytest.raises(ValueError):
        ColorCondition.from_plan(end(P.ColorEnd, color="gray", samples=0))
    assert code(CPlanEnd(end(P.ColorEnd, color="gray", samples=0)).end) == E_SAMPLES
    assert lib.aek_color_condition_init(byref(CColorCond()), 9, 1) == OK  # an int colour: unchecked
    ColorCondition(9, 1)
    # step windows: Python refuses < 2; C also what its fixed window cannot hold
    with pytest.raises(ValueError):
        StepCondition(1.0, 1)
    assert lib.aek_step_condition_init(byref(CStepCond()), 1.0, 1) == E_WINDOW
    assert lib.aek_step_condition_init(byref(CStepCond()), 1.0, STEP_WINDOW_MAX + 1) == E_WINDOW
    assert lib.aek_step_condition_init(byref(CStepCond()), 1.0, STEP_WINDOW_MAX) == OK
    assert code(CPlanEnd(end(P.StepEnd, above=1.0, over_ms=5002.0)).end) == OK  # 1250.5 -> 1250
    wide = StepCondition.from_plan(end(P.StepEnd, above=1.0, over_ms=5006.0))
    assert isinstance(wide, StepCondition) and wide.window == 1252
    assert code(CPlanEnd(end(P.StepEnd, above=1.0, over_ms=5006.0)).end) == E_WINDOW
    for bad, error in [(math.nan, ValueError), (math.inf, OverflowError), (-math.inf, OverflowError)]:
        with pytest.raises(error):
            StepCondition.from_plan(end(P.StepEnd, above=1.0, over_ms=bad))
        with pytest.raises(error):
            TimeCondition.from_plan(end(P.TimeEnd, time_ms=bad))
        assert code(CPlanEnd(end(P.StepEnd, above=1.0, over_ms=bad)).end) == E_ROUND
        assert code(CPlanEnd(end(P.TimeEnd, time_ms=bad)).end) == E_ROUND


def test_a_set_refuses_too_many_or_a_bad_end_and_stays_empty(lib):
    good = CPlanEnd(end(P.SonarEnd, below_mm=100.0)).end
    table = (CEnd * (CONDITIONS_MAX + 1))(*[good] * (CONDITIONS_MAX + 1))
    cset = CConditionSet()
    assert lib.aek_condition_set_init(byref(cset), table, CONDITIONS_MAX) == OK and cset.n == CONDITIONS_MAX
    assert lib.aek_condition_set_init(byref(cset), table, CONDITIONS_MAX + 1) == E_TOO_MANY and cset.n == 0
    assert lib.aek_condition_set_init(byref(cset), table, -1) == E_TOO_MANY and cset.n == 0
    table[3] = CPlanEnd(end(P.ColorEnd, color="gray", samples=0)).end
    assert lib.aek_condition_set_init(byref(cset), table, 5) == E_SAMPLES and cset.n == 0
    assert lib.aek_condition_set_check(byref(cset), byref(c_state(sonar_mm=1.0))) == -1


def test_each_kinds_own_functions(lib):
    """The per-class functions, beside the dispatching ones the other tests use."""
    s = c_state(time_ms=40, distance=10.0, heading=5.0, pitch=20.0, gyro=3.0, sonar_mm=50.0, color=GRAY)
    d = CDistanceCond()
    lib.aek_distance_condition_init(byref(d), 5.0)
    lib.aek_distance_condition_start(byref(d), byref(c_state(distance=4.0)))
    assert (d.d0, lib.aek_distance_condition_check(byref(d), byref(s))) == (4.0, 1)
    t = CTimeCond()
    lib.aek_time_condition_init(byref(t), 30)
    lib.aek_time_condition_start(byref(t), byref(c_state(time_ms=10)))
    assert (t.t0, lib.aek_time_condition_check(byref(t), byref(s))) == (10, 1)
    col = CColorCond()
    assert lib.aek_color_condition_init(byref(col), GRAY, 2) == OK
    lib.aek_color_condition_start(byref(col), byref(s))
    assert [lib.aek_color_condition_check(byref(col), byref(s)) for _ in range(2)] == [0, 1]
    st_ = CStepCond()
    assert lib.aek_step_condition_init(byref(st_), 0.1, 2) == OK
    lib.aek_step_condition_start(byref(st_), byref(s))
    assert lib.aek_step_condition_check(byref(st_), byref(s)) == 0
    s.gyro = 5.0
    assert lib.aek_step_condition_check(byref(st_), byref(s)) == 1 and st_.last_std == 1.0
    tu = CTurnedCond()
    lib.aek_turned_condition_init(byref(tu), -3.0)
    lib.aek_turned_condition_start(byref(tu), byref(c_state(heading=1.0)))
    assert (tu.deg, lib.aek_turned_condition_check(byref(tu), byref(s))) == (3.0, 1)
    so = CSonarCond()
    lib.aek_sonar_condition_init(byref(so), 50.0)
    assert lib.aek_sonar_condition_check(byref(so), byref(s)) == 0
    pi = CPitchCond()
    lib.aek_pitch_condition_init(byref(pi), -15.0, 0.0)
    lib.aek_pitch_condition_start(byref(pi), byref(s))
    assert (pi.above_deg, lib.aek_pitch_condition_check(byref(pi), byref(s)), pi.since) == (15.0, 1, 40)
    e = CPlanEnd(end(P.PitchEnd, above_deg=2.0, hold_ms=3.0)).end
    assert lib.aek_pitch_condition_from_plan(byref(pi), byref(e)) == OK
    assert (pi.hold_ms, pi.since) == (3.0, -1)
    for name, ctype, pe in [
            ("area", CAreaCond, end(P.AreaEnd, area=P.RectArea(0, 0, 1, 1))),
            ("distance", CDistanceCond, end(P.DistanceEnd, distance_mm=1.0)),
            ("time", CTimeCond, end(P.TimeEnd, time_ms=1.0)),
            ("color", CColorCond, end(P.ColorEnd, color="white", samples=1)),
            ("step", CStepCond, end(P.StepEnd, above=1.0, over_ms=8.0)),
            ("turned", CTurnedCond, end(P.TurnedEnd, angle_deg=1.0)),
            ("sonar", CSonarCond, end(P.SonarEnd, below_mm=1.0))]:
        obj = ctype()
        assert getattr(lib, f"aek_{name}_condition_from_plan")(byref(obj), byref(CPlanEnd(pe).end)) == OK


# ---- the C itself (the probe, the hygiene and the strict builds: test_c_hygiene.py) ----------


def test_the_sizes_c_reports_are_the_mirrors(lib):
    assert lib.aek_end_sizeof() == ctypes.sizeof(CEnd)
    assert lib.aek_condition_sizeof() == ctypes.sizeof(CCondition)
    assert lib.aek_condition_set_sizeof() == ctypes.sizeof(CConditionSet)


@pytest.mark.parametrize("path", OWN, ids=lambda p: p.name)
def test_no_recursion(path: Path):
    """No function calls itself (the call graph's only cycles would be direct: checked by hand)."""
    code = code_only(path.read_text(encoding="utf-8"))
    for m in re.finditer(r"^[a-z][\w \*]*?\b(\w+)\s*\([^;{)]*\)\s*\{", code, flags=re.M):
        depth, i = 1, m.end()
        while depth:
            depth += {"{": 1, "}": -1}.get(code[i], 0)
            i += 1
        assert not re.search(rf"\b{m.group(1)}\s*\(", code[m.end():i]), f"{m.group(1)} recurses"


def test_every_typed_function_is_the_modules_own():
    """Every function of SIGNATURES is defined in aek_conditions.c (the fixture's library has them
    all as external symbols, or it fails to type them)."""
    code = code_only((RUNTIME_DIR / "aek_conditions.c").read_text(encoding="utf-8"))
    defined = set(re.findall(r"^[a-z][\w \*]*?\b(\w+)\s*\([^;{)]*\)\s*\{", code, flags=re.M))
    assert defined >= set(SIGNATURES), sorted(set(SIGNATURES) - defined)
