"""The C runtime's drive controllers give the Python runtime's results bit for bit
(aekrunner/export/c/runtime/aek_controllers.c against aekrunner/runtime/controllers.py).

Each Python controller is built as Interpreter.start_block builds it (CONTROLLERS[kind].from_plan,
then Ramped when the block has a ramp), its C port from the same plan method through
aek_controller_from_plan, and both are driven with the same state sequences through start,
update, set_speed and stop. After every call the return code (an error code where the Python
raises), every field of the state and every field of the controller must agree, floats by their
bits (so -0.0 is not 0.0); any NaN matches any NaN (see `same`). No C compiler is a failure here,
not a skip.
"""

from __future__ import annotations

import ctypes
import itertools
import math
import random
import re
from collections.abc import Callable
from ctypes import POINTER, byref, c_int

import pytest
from c_helpers import bits, code_only, load_library, same
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from aekrunner import plan as P
from aekrunner.export.cbuild import RUNTIME_DIR
from aekrunner.export.cstructs import (
    CController,
    CLineTrace,
    CMethod,
    CNavigateMethod,
    CNavigateTo,
    CRamp,
    CRamped,
    CScan,
    CScanMethod,
    CState,
    CStraight,
    CStraightMethod,
    CTraceMethod,
    CTurn,
    CTurnMethod,
    CWindow,
    real,
)
from aekrunner.runtime.controllers import (
    CONTROLLERS,
    Controller,
    LineTrace,
    NavigateTo,
    Ramped,
    Scan,
    Stop,
    Straight,
    Turn,
)
from aekrunner.runtime.state import FIELDS, SharedState

SOURCES = [RUNTIME_DIR / n for n in ("aek_controllers.c", "aek_geometry.c", "aek_state.c")]

OK, E_KIND, E_EDGE, E_DIRECTION, E_RAMP, E_NO_SPEED, E_DOMAIN = range(7)
KINDS = {"trace": 0, "navigate": 1, "turn": 2, "straight": 3, "stop": 4, "scan": 5}
SIDES = {"left": 0, "right": 1}  # AEK_EDGE_* and AEK_DIRECTION_*
BYS = {"distance": 0, "time": 1}
OTHER = 7  # an edge, direction or `by` that is neither


def props(examples: int) -> settings:
    return settings(max_examples=examples, deadline=None, suppress_health_check=[HealthCheck.too_slow])


S, C = POINTER(CState), POINTER(CController)
SIGNATURES: dict[str, tuple[object, ...]] = {  # name: (restype, *argtypes)
    "aek_state_init": (None, S, real, real, real, real),
    "aek_method_ends_itself": (c_int, POINTER(CMethod)),
    "aek_line_trace_init": (c_int, POINTER(CLineTrace), real, real, real, real, real, c_int, c_int, real),
    "aek_line_trace_start": (None, POINTER(CLineTrace), S),
    "aek_line_trace_set_speed": (None, POINTER(CLineTrace), real),
    "aek_line_trace_update": (None, POINTER(CLineTrace), S),
    "aek_navigate_to_init": (None, POINTER(CNavigateTo), real, real, real, real, real, real),
    "aek_navigate_to_start": (None, POINTER(CNavigateTo), S),
    "aek_navigate_to_bearing_error": (c_int, POINTER(CNavigateTo), S, POINTER(real)),
    "aek_navigate_to_set_speed": (None, POINTER(CNavigateTo), real),
    "aek_navigate_to_update": (c_int, POINTER(CNavigateTo), S),
    "aek_turn_init": (None, POINTER(CTurn), real, real, c_int, real, real),
    "aek_turn_start": (None, POINTER(CTurn), S),
    "aek_turn_error": (c_int, POINTER(CTurn), S, POINTER(real)),
    "aek_turn_set_speed": (None, POINTER(CTurn), real),
    "aek_turn_update": (c_int, POINTER(CTurn), S),
    "aek_straight_init": (None, POINTER(CStraight), real, real, real, real),
    "aek_straight_start": (None, POINTER(CStraight), S),
    "aek_straight_set_speed": (None, POINTER(CStraight), real),
    "aek_straight_update": (None, POINTER(CStraight), S),
    "aek_stop_update": (None, S),
    "aek_scan_init": (c_int, POINTER(CScan), real, c_int),
    "aek_scan_start": (None, POINTER(CScan), S),
    "aek_scan_set_speed": (None, POINTER(CScan), real),
    "aek_scan_update": (None, POINTER(CScan), S),
    "aek_scan_stop": (None, POINTER(CScan), S),
    "aek_ramped_init": (c_int, POINTER(CRamped), real, real, real, c_int),
    "aek_ramped_at": (real, POINTER(CRamped), S),
    "aek_controller_init_stop": (None, C),
    "aek_controller_from_plan": (c_int, C, POINTER(CMethod), POINTER(CRamp), c_int),
    "aek_controller_start": (c_int, C, S),
    "aek_controller_update": (c_int, C, S),
    "aek_controller_stop": (None, C, S),
    "aek_controller_set_speed": (c_int, C, real),
    "aek_controller_finished": (c_int, C),
}


@pytest.fixture(scope="module")
def lib() -> ctypes.CDLL:
    return load_library(SOURCES, "aek_controllers_test", SIGNATURES)


# ---- comparison -----------------------------------------------------------------------------------

STATE_INTS = ("time_ms", "pwm_left", "pwm_right", "color", "scan_active", "scan_seq")
STATE_REALS = tuple(f for f in FIELDS if f not in STATE_INTS and f != "scan_hits")


def same_state(py: SharedState, c: CState, where: str) -> None:
    for name in STATE_REALS:
        same(getattr(py, name), getattr(c, name), f"{where}: state.{name}")
    for name in STATE_INTS:
        assert int(getattr(py, name)) == getattr(c, name), f"{where}: state.{name}"
    assert len(py.scan_hits) == c.scan_hits


# Python class: (C union member, {Python slot: C field} of floats, ... of ints and bools)
LAYOUT: dict[type[Controller], tuple[str, dict[str, str], dict[str, str]]] = {
    LineTrace: ("trace", {"speed": "speed", "target": "target", "p": "p", "i": "i", "d": "d",
                          "edge_sign": "edge_sign", "turn_limit": "turn_limit", "_prev": "prev",
                          "_sum": "sum"}, {"polarity": "polarity", "_fresh": "fresh"}),
    NavigateTo: ("navigate", {"tx": "tx", "ty": "ty", "speed": "speed", "p": "p", "d": "d",
                              "turn_limit": "turn_limit", "_prev": "prev"}, {"_fresh": "fresh"}),
    Turn: ("turn", {"angle": "angle", "speed": "speed", "tolerance": "tolerance", "p": "p", "_goal": "goal"},
           {"relative": "relative", "finished": "finished"}),
    Straight: ("straight", {"speed": "speed", "p": "p", "d": "d", "turn_limit": "turn_limit", "hold": "hold",
                            "_prev": "prev"}, {}),
    Scan: ("scan", {"speed": "speed"}, {"direction": "direction"}),
    Stop: ("", {}, {}),
}
RAMPED_REALS = {"start_speed": "start_speed", "to": "to", "over": "over", "_at0": "at0"}
RAMPED_INTS = {"by_distance": "by_distance", "finished": "finished"}


def same_fields(py: object, c: object, reals: dict[str, str], ints: dict[str, str], where: str) -> None:
    for name, field in reals.items():
        same(getattr(py, name), getattr(c, field), f"{where}: {type(py).__name__}.{name}")
    for name, field in ints.items():
        assert int(getattr(py, name)) == getattr(c, field), f"{where}: {type(py).__name__}.{name}"


def same_controller(lib: ctypes.CDLL, py: Controller, c: CController, where: str) -> None:
    inner = py.inner if isinstance(py, Ramped) else py
    assert c.ramped == int(isinstance(py, Ramped)), where
    if isinstance(py, Ramped):
        same_fields(py, c.ramp, RAMPED_REALS, RAMPED_INTS, where)
    assert c.kind == KINDS[inner.kind], where
    member, reals, ints = LAYOUT[type(inner)]
    if member:
        same_fields(inner, getattr(getattr(c, "as"), member), reals, ints, where)
    assert int(py.finished) == lib.aek_controller_finished(byref(c)), f"{where}: finished"


# ---- plan methods for both sides ------------------------------------------------------------------

class CMethodTables:
    """A plan method and ramp as the C tables hold them (and the arrays they point to)."""

    def __init__(self, m: P.Method, ramp: P.SpeedRamp | None) -> None:
        self.m = CMethod()
        self.m.kind = KINDS.get(m.kind, 99)
        self.m.label = m.label.encode()
        u = getattr(self.m, "as")
        if isinstance(m, P.Trace):
            u.trace = CTraceMethod(SIDES.get(m.edge, OTHER), m.speed, m.p, m.i, m.d, m.target)
        elif isinstance(m, P.Navigate):
            u.navigate = CNavigateMethod(m.x, m.y, m.speed, m.p, m.i, m.d)
        elif isinstance(m, P.Turn):
            u.turn = CTurnMethod(int(m.relative), m.angle_deg, m.speed, m.tolerance_deg, m.p)
        elif isinstance(m, P.Straight):
            u.straight = CStraightMethod(m.speed, m.p, m.d)
        elif isinstance(m, P.Scan):
            self.windows = (CWindow * max(1, len(m.detect)))(*[CWindow(w.from_deg, w.to_deg)
                                                                for w in m.detect])
            u.scan = CScanMethod(SIDES.get(m.direction, OTHER), m.speed, m.range_mm, self.windows,
                                 len(m.detect))
        self.ramp = None if ramp is None else CRamp(ramp.to, ramp.over, BYS.get(ramp.by, OTHER))

    def from_plan(self, lib: ctypes.CDLL, c: CController, polarity: int) -> int:
        return lib.aek_controller_from_plan(byref(c), byref(self.m),
                                            None if self.ramp is None else byref(self.ramp), polarity)


def py_from_plan(m: P.Method, ramp: P.SpeedRamp | None, polarity: int) -> tuple[int, Controller | None]:
    """What Interpreter.start_block builds, with Python's exceptions as the C's codes."""
    try:
        controller = CONTROLLERS[m.kind].from_plan(m, polarity)
    except KeyError:
        return E_KIND, None
    except ValueError:
        return E_EDGE, None
    if ramp is not None:
        try:
            controller = Ramped(controller, getattr(m, "speed", 0.0), ramp.to, ramp.over,
                                by_distance=ramp.by == "distance")
        except ValueError:
            return E_RAMP, None
    return OK, controller


def py_call(fn: Callable[..., object], *args: object) -> int:
    try:
        fn(*args)
    except NotImplementedError:
        return E_NO_SPEED
    except (OverflowError, ValueError):  # math.floor of an infinite or NaN angle in wrap180
        return E_DOMAIN
    return OK


class Pair:
    """A Python controller and its C port with a state each, driven alike and compared."""

    def __init__(self, lib: ctypes.CDLL, m: P.Method, ramp: P.SpeedRamp | None, polarity: int,
                 pose: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> None:
        self.lib = lib
        self.code, py = py_from_plan(m, ramp, polarity)
        self.plan = CMethodTables(m, ramp)
        self.c = CController()
        assert self.plan.from_plan(lib, self.c, polarity) == self.code
        if py is None:  # a plain stop is left behind
            assert (self.c.kind, self.c.ramped) == (KINDS["stop"], 0)
            py = Stop()
        self.py = py
        self.ps = SharedState(x=pose[0], y=pose[1], heading=pose[2])
        self.cs = CState()
        lib.aek_state_init(byref(self.cs), pose[0], pose[1], pose[2], 600.0)
        self.check("built")

    def check(self, where: str) -> None:
        same_state(self.ps, self.cs, where)
        same_controller(self.lib, self.py, self.c, where)

    def set(self, **values: float) -> None:
        for name, value in values.items():
            setattr(self.ps, name, value)
            setattr(self.cs, name, value)

    def start(self) -> int:
        code = py_call(self.py.start, self.ps)
        assert self.lib.aek_controller_start(byref(self.c), byref(self.cs)) == code, "start"
        self.check("start")
        return code

    def update(self, where: str = "update") -> int:
        code = py_call(self.py.update, self.ps)
        assert self.lib.aek_controller_update(byref(self.c), byref(self.cs)) == code, where
        self.check(where)
        return code

    def set_speed(self, speed: float) -> int:
        code = py_call(self.py.set_speed, speed)
        assert self.lib.aek_controller_set_speed(byref(self.c), speed) == code, "set_speed"
        self.check("set_speed")
        return code

    def stop(self) -> None:
        self.py.stop(self.ps)
        self.lib.aek_controller_stop(byref(self.c), byref(self.cs))
        self.check("stop")

    @property
    def out(self) -> tuple[float, float]:
        return self.cs.forward, self.cs.turn


# ---- strategies -----------------------------------------------------------------------------------

speeds = st.floats(-100, 100) | st.sampled_from([0.0, -0.0, 30.0, -30.0, 100.0, -100.0])
gains = st.floats(-50, 50) | st.sampled_from([0.0, -0.0, 0.8, 1.0, 20.0])
small_gains = st.floats(-0.1, 0.1) | st.sampled_from([0.0, 0.001])
lights = st.floats(0, 1023) | st.sampled_from([400.0, 600.0, 800.0])
coords = st.floats(-5000, 5000) | st.sampled_from([0.0, -0.0, 1000.0])
angles = st.floats(-1000, 1000) | st.sampled_from(
    [0.0, -0.0, 90.0, -90.0, 180.0, -180.0, 360.0, 540.0, -720.0])
tolerances = st.floats(0, 30) | st.sampled_from([0.0, 2.0])
sides = st.sampled_from(["left", "right"])
windows = st.lists(st.builds(P.Window, st.just("w"), angles, angles), max_size=3).map(tuple)


def methods_of(f: st.SearchStrategy[float], small: st.SearchStrategy[float],
               side: st.SearchStrategy[str] = sides) -> st.SearchStrategy[P.Method]:
    return st.one_of(
        st.builds(P.Trace, label=st.just("trace"), edge=side, speed=f, p=f, i=small, d=f, target=f),
        st.builds(P.Navigate, label=st.just("navigate"), x=f, y=f, speed=f, p=f, i=small, d=f),
        st.builds(P.Turn, label=st.just("turn"), relative=st.booleans(), angle_deg=f, speed=f,
                  tolerance_deg=f, p=f),
        st.builds(P.Straight, label=st.just("straight"), speed=f, p=f, d=f),
        st.builds(P.Stop, label=st.just("stop")),
        st.builds(P.Scan, label=st.just("scan"), direction=side, speed=f, range_mm=f, detect=windows),
    )


METHODS: dict[str, st.SearchStrategy[P.Method]] = {
    "trace": st.builds(P.Trace, label=st.just("trace"), edge=sides, speed=speeds, p=gains, i=small_gains,
                       d=gains, target=lights),
    "navigate": st.builds(P.Navigate, label=st.just("navigate"), x=coords, y=coords, speed=speeds, p=gains,
                          i=small_gains, d=gains),
    "turn": st.builds(P.Turn, label=st.just("turn"), relative=st.booleans(), angle_deg=angles, speed=speeds,
                      tolerance_deg=tolerances, p=gains),
    "straight": st.builds(P.Straight, label=st.just("straight"), speed=speeds, p=gains, d=gains),
    "stop": st.builds(P.Stop, label=st.just("stop")),
    "scan": st.builds(P.Scan, label=st.just("scan"), direction=sides, speed=speeds, range_mm=st.just(450.0),
                      detect=windows),
}
methods = st.one_of(*METHODS.values())
ramps = st.none() | st.builds(P.SpeedRamp, to=speeds,
                              over=st.floats(1e-3, 5000) | st.sampled_from([1.0, 500.0, 2000.0]),
                              by=st.sampled_from(["distance", "time"]))
polarities = st.sampled_from([1, -1]) | st.integers(-3, 3)
seeds = st.integers(0, 2**64 - 1)

wild = st.floats() | st.sampled_from([math.inf, -math.inf, math.nan, 0.0, -0.0])
wild_methods = methods_of(wild, wild, st.sampled_from(["left", "right", "middle"]))
wild_ramps = st.none() | st.builds(P.SpeedRamp, to=wild, over=wild,
                                   by=st.sampled_from(["distance", "time", "odometer"]))


def pick(r: random.Random, lo: float, hi: float, specials: tuple[float, ...] = ()) -> float:
    if specials and r.random() < 0.08:
        return r.choice(specials)
    return r.uniform(lo, hi)


def random_session(pair: Pair, m: P.Method, seed: int, n: int = 300) -> None:
    """n drive ticks of random pose, light, odometer and clock; now and then a restart, a new
    speed or a stop, as a ramp, the drive task or a test would call them."""
    r = random.Random(seed)
    aim_x, aim_y = (m.x, m.y) if isinstance(m, P.Navigate) else (0.0, 0.0)
    target = m.target if isinstance(m, P.Trace) else 600.0
    goal = m.angle_deg if isinstance(m, P.Turn) else 0.0
    x, y, heading, distance, t = pick(r, -3000, 3000), pick(r, -3000, 3000), pick(r, -400, 400), 0.0, 0
    pair.set(x=x, y=y, heading=heading, light_smooth=target)
    pair.start()
    for k in range(n):
        x += pick(r, -15.0, 15.0, (0.0, 400.0, -400.0))
        y += pick(r, -15.0, 15.0, (0.0, 400.0, -400.0))
        if r.random() < 0.03:
            x, y = aim_x, aim_y  # on the aim: atan2 of zeros
        heading += pick(r, -10.0, 10.0, (0.0, 180.0, -180.0, 360.0, 90.0))
        if r.random() < 0.03:
            heading = r.choice([goal, goal + 360.0, goal - 180.0, math.nextafter(goal, math.inf)])
        distance += pick(r, -5.0, 30.0, (0.0, -0.0, 1000.0))
        t += r.choice((4, 4, 4, 4, 0, 1, 250))
        light = pick(r, 300.0, 900.0, (target, 0.0, 1023.0, -0.0))
        pair.set(x=x, y=y, heading=heading, distance=distance, light_smooth=light,
                 light_norm=pick(r, -0.2, 1.2), light_raw=light)
        pair.ps.time_ms = pair.cs.time_ms = t
        op = r.random()
        if op < 0.02:
            pair.start()
        elif op < 0.05:
            pair.set_speed(pick(r, -100.0, 100.0, (0.0, -0.0)))
        elif op < 0.06:
            pair.stop()
        else:
            pair.update(f"tick {k}")


# ---- properties -----------------------------------------------------------------------------------

@given(methods, ramps, polarities, seeds)
@props(300)
def test_every_controller_matches_python_over_300_ticks(lib, m, ramp, polarity, seed):
    pair = Pair(lib, m, ramp, polarity)
    assert pair.code == OK
    random_session(pair, m, seed)


@pytest.mark.parametrize("by", ["distance", "time"])
@pytest.mark.parametrize("kind", list(KINDS))
@given(data=st.data())
@props(40)
def test_each_kind_ramped_by_distance_and_by_time(lib, kind, by, data):
    m = data.draw(METHODS[kind], "method")
    ramp = P.SpeedRamp(data.draw(speeds, "to"), data.draw(st.floats(1.0, 3000.0), "over"), by)
    pair = Pair(lib, m, ramp, data.draw(polarities, "polarity"))
    random_session(pair, m, data.draw(seeds, "seed"))


@given(wild_methods, wild_ramps, polarities,
       st.lists(st.tuples(wild, wild, wild, wild, wild, st.integers(-2**31, 2**31 - 1)), max_size=25),
       st.lists(wild, min_size=2, max_size=2))
@props(400)
def test_any_floats_match_python_and_its_errors(lib, m, ramp, polarity, ticks, speeds_):
    """NaN and infinities anywhere: the C returns an error code exactly where the Python raises,
    having changed what the Python had changed."""
    pair = Pair(lib, m, ramp, polarity)
    if pair.code != OK:
        return
    if ticks:
        light, x, y, heading, distance, t = ticks[0]
        pair.set(light_smooth=light, x=x, y=y, heading=heading, distance=distance)
        pair.ps.time_ms = pair.cs.time_ms = t
    pair.start()
    for k, (light, x, y, heading, distance, t) in enumerate(ticks):
        pair.set(light_smooth=light, x=x, y=y, heading=heading, distance=distance)
        pair.ps.time_ms = pair.cs.time_ms = t
        pair.update(f"tick {k}")
        if k == len(ticks) // 2:
            pair.set_speed(speeds_[0])
    pair.stop()
    pair.set_speed(speeds_[1])


@given(wild_methods, wild_ramps, polarities)
@props(300)
def test_from_plan_refuses_what_python_refuses(lib, m, ramp, polarity):
    code, _ = py_from_plan(m, ramp, polarity)
    c = CController()
    assert CMethodTables(m, ramp).from_plan(lib, c, polarity) == code
    expect_edge = isinstance(m, P.Trace) and m.edge not in SIDES
    expect_ramp = ramp is not None and not ramp.over > 0
    assert code == (E_EDGE if expect_edge else E_RAMP if expect_ramp else OK)


def test_python_degrees_is_one_product(lib):
    """NavigateTo's bearing is math.degrees(math.atan2(...)); the C multiplies by 180/pi, as CPython
    does: the same double on many angles."""
    r = random.Random(11)
    for _ in range(20000):
        v = r.uniform(-math.pi, math.pi) if r.random() < 0.9 else r.uniform(-1e6, 1e6)
        assert bits(math.degrees(v)) == bits(v * (180.0 / math.pi)), v


SPECIAL = (0.0, -0.0, 1.0, -1.0, 1e-300, math.inf, -math.inf, math.nan)


def test_atan2_special_cases_are_cpythons(lib):
    """Bearings on and beside the aim, at infinite distance, from NaN: CPython's math.atan2
    (m_atan2) has its own special cases; the C ports them rather than trusting the libm."""
    for tx, ty, x, y in itertools.product(SPECIAL, repeat=4):
        m = P.Navigate("n", tx, ty, 30.0, 1.0, 0.0, 0.0)
        pair = Pair(lib, m, None, 1)
        pair.set(x=x, y=y, heading=0.0)
        pair.start()
        pair.update(f"aim ({tx}, {ty}) from ({x}, {y})")
        got = real()
        code = lib.aek_navigate_to_bearing_error(byref(getattr(pair.c, "as").navigate), byref(pair.cs),
                                                 byref(got))
        assert isinstance(pair.py, NavigateTo)
        assert code == py_call(pair.py.bearing_error, pair.ps)
        if code == OK:
            same(pair.py.bearing_error(pair.ps), got.value, "bearing_error")


def test_wrap180_boundaries_in_turns_and_navigation(lib):
    for heading in (180.0, -180.0, 540.0, 179.99999999999997, -0.0, 1e300, -1e300, 5e-324):
        for relative in (False, True):
            pair = Pair(lib, P.Turn("t", relative, 0.0, 30.0, 2.0, 1.0), None, 1)
            pair.start()
            pair.set(heading=heading)
            pair.update(f"turn at {heading}")
            err = real()
            assert lib.aek_turn_error(byref(getattr(pair.c, "as").turn), byref(pair.cs), byref(err)) == OK
            assert isinstance(pair.py, Turn)
            same(pair.py.error(pair.ps), err.value, "error")
        nav = Pair(lib, P.Navigate("n", -1000.0, 1e-9, 30.0, 1.0, 0.0, 5.0), None, 1)
        nav.set(heading=heading)
        nav.start()
        nav.update(f"navigate at {heading}")
        nav.set(heading=-heading)
        nav.update(f"navigate at {-heading}")


# ---- examples -------------------------------------------------------------------------------------

def test_trace_pid_response_to_a_step(lib):
    m = P.Trace("trace", "left", 40.0, 0.8, 0.01, 0.5, 600.0)
    pair = Pair(lib, m, None, 1)
    pair.set(light_smooth=600.0)
    pair.start()
    pair.update()
    assert pair.out == (40.0, 0.0)  # on target: no turn
    pair.set(light_smooth=650.0)  # a step of 50 darker: P 40, I 0.5, D 25
    pair.update()
    assert pair.cs.turn == pytest.approx(0.8 * 50 + 0.01 * 50 + 0.5 * 50)
    pair.update()  # no change: the D term is gone, the I term grows
    assert pair.cs.turn == pytest.approx(0.8 * 50 + 0.01 * 100)
    pair.set(light_smooth=1000.0)  # far off: clamped at the turn limit
    pair.update()
    assert pair.cs.turn == 100.0
    # the right edge turns the other way, and so does a sensor of the other polarity
    for edge, polarity, sign in (("right", 1, -1.0), ("left", -1, -1.0), ("right", -1, 1.0)):
        other = Pair(lib, P.Trace("trace", edge, 40.0, 0.8, 0.0, 0.0, 600.0), None, polarity)
        other.set(light_smooth=650.0)
        other.start()
        other.update()
        assert other.cs.turn == pytest.approx(sign * 40.0)
    # a restart clears the I sum and takes the first error as the last (no D kick)
    pair.set(light_smooth=650.0)
    pair.start()
    assert getattr(pair.c, "as").trace.sum == 0.0 and getattr(pair.c, "as").trace.fresh == 1
    pair.update()
    assert pair.cs.turn == pytest.approx(0.8 * 50 + 0.01 * 50)


def test_navigate_steers_toward_its_aim(lib):
    for (tx, ty), sign in (((1000.0, 1000.0), 1.0), ((1000.0, -1000.0), -1.0)):
        pair = Pair(lib, P.Navigate("n", tx, ty, 50.0, 1.0, 0.0, 0.0), None, 1)
        pair.start()
        pair.update()
        assert pair.out == (50.0, pytest.approx(sign * 45.0))  # bearing +-45 from heading 0
    # an aim behind, across the +-180 seam: the short way round, and the D term on the wrapped
    # change of the error stays small (unwrapped it would be -360 and saturate the turn)
    pair = Pair(lib, P.Navigate("n", -1000.0, 0.0, 50.0, 0.1, 0.0, 10.0), None, 1, pose=(0.0, -1.0, 0.0))
    pair.start()
    pair.update()
    e0 = math.degrees(math.atan2(1.0, -1000.0))
    assert pair.cs.turn == pytest.approx(0.1 * e0) and e0 > 179.9
    pair.set(y=1.0)
    pair.update()
    e1 = math.degrees(math.atan2(-1.0, -1000.0))
    assert pair.cs.turn == pytest.approx(0.1 * e1 + 10.0 * (e1 - e0 + 360.0)) and -20.0 < pair.cs.turn < -15.0


def test_turn_reaches_its_tolerance(lib):
    pair = Pair(lib, P.Turn("t", False, 90.0, -30.0, 2.0, 1.0), None, 1)
    pair.start()
    pair.update()
    assert pair.out == (0.0, 30.0) and not lib.aek_controller_finished(byref(pair.c))  # |speed|
    pair.set(heading=85.0)
    pair.update()
    assert pair.out == (0.0, 5.0)
    pair.set(heading=88.5)
    pair.update()
    assert pair.out == (0.0, 0.0) and lib.aek_controller_finished(byref(pair.c))
    pair.set(heading=95.0)  # overshot: back the other way, not finished any more
    pair.update()
    assert pair.out == (0.0, -5.0) and not lib.aek_controller_finished(byref(pair.c))
    # absolute targets take the short way; relative ones count whole turns
    short = Pair(lib, P.Turn("t", False, -170.0, 30.0, 2.0, 1.0), None, 1, pose=(0.0, 0.0, 170.0))
    short.start()
    short.update()
    assert short.cs.turn == 20.0
    full = Pair(lib, P.Turn("t", True, 360.0, 30.0, 2.0, 1.0), None, 1, pose=(0.0, 0.0, 10.0))
    full.start()
    assert getattr(full.c, "as").turn.goal == 370.0
    full.update()
    assert full.cs.turn == 30.0
    m = CMethodTables(P.Turn("t", True, 360.0, 30.0, 2.0, 1.0), None).m
    assert lib.aek_method_ends_itself(byref(m)) == 1
    assert lib.aek_method_ends_itself(byref(CMethodTables(P.Stop("s"), None).m)) == 0


def test_a_ramps_speed_halfway(lib):
    trace = P.Trace("trace", "left", 20.0, 0.8, 0.0, 0.0, 600.0)
    by_distance = Pair(lib, trace, P.SpeedRamp(60.0, 1000.0, "distance"), 1)
    by_distance.set(distance=250.0, light_smooth=600.0)
    by_distance.start()
    assert getattr(by_distance.c, "as").trace.speed == 20.0
    for distance, speed in ((250.0, 20.0), (750.0, 40.0), (-250.0, 40.0), (1250.0, 60.0), (5000.0, 60.0)):
        by_distance.set(distance=distance)  # measured from the start, either way
        by_distance.update()
        assert by_distance.cs.forward == speed
    by_time = Pair(lib, P.Straight("s", 80.0, 1.0, 0.0), P.SpeedRamp(0.0, 2000.0, "time"), 1)
    by_time.ps.time_ms = by_time.cs.time_ms = 1000
    by_time.start()
    for t, speed in ((1000, 80.0), (2000, 40.0), (3000, 0.0), (9000, 0.0)):
        by_time.ps.time_ms = by_time.cs.time_ms = t
        by_time.update()
        assert by_time.cs.forward == speed
    # a ramped turn ramps its saturation, and its end is the inner turn's
    turn = Pair(lib, P.Turn("t", False, 90.0, 10.0, 2.0, 1.0), P.SpeedRamp(50.0, 100.0, "distance"), 1)
    turn.start()
    turn.set(distance=50.0)
    turn.update()
    assert turn.cs.turn == 30.0
    turn.set(heading=89.0)
    turn.update()
    assert lib.aek_controller_finished(byref(turn.c)) == 1 == turn.c.ramp.finished


def test_a_ramp_on_a_nan_odometer_is_nan(lib):
    """min(nan, 1.0) is nan in Python (not fmin's 1.0): the speed is nan, as in Python."""
    pair = Pair(lib, P.Straight("s", 10.0, 1.0, 0.0), P.SpeedRamp(50.0, 100.0, "distance"), 1)
    pair.start()
    pair.set(distance=math.nan)
    pair.update()
    assert math.isnan(pair.cs.forward)
    pair.set(distance=math.inf)  # inf / 100 is inf: done is 1.0, the ramp's end
    pair.update()
    assert pair.cs.forward == 50.0


def test_straight_holds_the_start_heading(lib):
    pair = Pair(lib, P.Straight("s", 50.0, 2.0, 3.0), None, 1, pose=(0.0, 0.0, 30.0))
    pair.start()
    pair.update()
    assert pair.out == (50.0, 0.0)
    pair.set(heading=35.0)  # drifted left: steer right, P -10 and D -15
    pair.update()
    assert pair.out == (50.0, -25.0)


def test_scan_marks_a_new_scan_and_spins(lib):
    pair = Pair(lib, P.Scan("scan", "right", -25.0, 450.0, (P.Window("a", 10.0, 50.0),)), None, 1,
                pose=(0.0, 0.0, 123.0))
    assert pair.cs.scan_seq == 0 and pair.cs.scan_active == 0
    pair.start()
    assert (pair.cs.scan_seq, pair.cs.scan_active, pair.cs.scan_start_heading) == (1, 1, 123.0)
    pair.update()
    assert pair.out == (0.0, -25.0)
    pair.stop()
    assert pair.cs.scan_active == 0 and pair.cs.scan_seq == 1
    pair.start()
    assert pair.cs.scan_seq == 2


def test_stop_and_errors(lib):
    pair = Pair(lib, P.Stop("stop"), None, 1)
    pair.set(forward=33.0, turn=-4.0)
    pair.start()
    pair.update()
    assert pair.out == (0.0, 0.0)
    assert pair.set_speed(10.0) == E_NO_SPEED  # a stop has no speed
    ramped_stop = Pair(lib, P.Stop("stop"), P.SpeedRamp(10.0, 100.0, "time"), 1)
    ramped_stop.ps.time_ms = ramped_stop.cs.time_ms = 40
    assert ramped_stop.start() == E_NO_SPEED and ramped_stop.c.ramp.at0 == 40.0
    assert ramped_stop.update() == E_NO_SPEED
    ramped = Pair(lib, P.Straight("s", 50.0, 1.0, 0.0), P.SpeedRamp(10.0, 100.0, "time"), 1)
    assert ramped.set_speed(10.0) == E_NO_SPEED  # Ramped has no set_speed of its own
    assert Pair(lib, P.Trace("t", "middle", 1.0, 1.0, 0.0, 0.0, 1.0), None, 1).code == E_EDGE
    for over in (0.0, -1.0, math.nan):
        assert Pair(lib, P.Stop("s"), P.SpeedRamp(1.0, over, "time"), 1).code == E_RAMP
    assert Pair(lib, P.Trace("t", "middle", 1.0, 1.0, 0.0, 0.0, 1.0), P.SpeedRamp(1.0, 0.0, "time"),
                1).code == E_EDGE  # Python fails on the edge first
    unknown = CMethodTables(P.Stop("s"), None)
    unknown.m.kind = 42
    c = CController()
    assert unknown.from_plan(lib, c, 1) == E_KIND and (c.kind, c.ramped) == (KINDS["stop"], 0)
    nav = Pair(lib, P.Navigate("n", 1.0, 1.0, 50.0, 1.0, 0.0, 0.0), None, 1)
    nav.start()
    nav.set(forward=7.0, heading=math.inf)
    assert nav.update() == E_DOMAIN and nav.cs.forward == 7.0  # raised before writing
    absolute = Pair(lib, P.Turn("t", False, 90.0, 30.0, 2.0, 1.0), None, 1)
    absolute.start()
    absolute.set(heading=math.nan)
    assert absolute.update() == E_DOMAIN
    relative = Pair(lib, P.Turn("t", True, 90.0, 30.0, 2.0, 1.0), None, 1)
    relative.start()
    relative.set(heading=math.nan)
    assert relative.update() == OK and math.isnan(relative.cs.turn)  # no wrap, no raise


def test_per_class_functions_match_python(lib):
    """The constructors with their own arguments (a turn limit, a scan direction), as the plan's
    from_plan does not pass them."""
    t = CLineTrace()
    assert lib.aek_line_trace_init(byref(t), 30.0, 600.0, 1.0, 0.0, 0.0, 5, 1, 100.0) == E_EDGE
    assert lib.aek_line_trace_init(byref(t), 30.0, 600.0, 2.0, 0.0, 0.0, 1, -1, 25.0) == OK
    py = LineTrace(30.0, 600.0, 2.0, edge="right", polarity=-1, turn_limit=25.0)
    ps, cs = SharedState(), CState()
    lib.aek_state_init(byref(cs), 0.0, 0.0, 0.0, 600.0)
    for light in (600.0, 700.0, 500.0, 610.0):
        ps.light_smooth = cs.light_smooth = light
        py.update(ps)
        lib.aek_line_trace_update(byref(t), byref(cs))
        same_state(ps, cs, f"light {light}")
        same_fields(py, t, *LAYOUT[LineTrace][1:], where=f"light {light}")
    sc = CScan()
    assert lib.aek_scan_init(byref(sc), 10.0, 0) == E_DIRECTION
    with pytest.raises(ValueError):
        Scan(10.0, 0)
    assert lib.aek_scan_init(byref(sc), -10.0, -1) == OK and (sc.speed, sc.direction) == (10.0, -1)
    r = CRamped()
    assert lib.aek_ramped_init(byref(r), 1.0, 2.0, 0.0, 1) == E_RAMP
    assert lib.aek_ramped_init(byref(r), 1.0, 2.0, 3.0, 5) == OK and r.by_distance == 1
    cs.distance, cs.time_ms = ps.distance, ps.time_ms = 12.5, 77
    assert lib.aek_ramped_at(byref(r), byref(cs)) == 12.5
    r.by_distance = 0
    assert lib.aek_ramped_at(byref(r), byref(cs)) == 77.0
    nav, navy = CNavigateTo(), NavigateTo(100.0, 0.0, 40.0, 1.5, 2.0, turn_limit=10.0)
    lib.aek_navigate_to_init(byref(nav), 100.0, 0.0, 40.0, 1.5, 2.0, 10.0)
    st_, sty = CStraight(), Straight(40.0, 1.5, 2.0, turn_limit=10.0)
    lib.aek_straight_init(byref(st_), 40.0, 1.5, 2.0, 10.0)
    for heading in (0.0, 3.0, -20.0, 400.0):
        ps.heading = cs.heading = heading
        navy.update(ps)
        assert lib.aek_navigate_to_update(byref(nav), byref(cs)) == OK
        same_state(ps, cs, f"navigate {heading}")
        same_fields(navy, nav, *LAYOUT[NavigateTo][1:], where=f"navigate {heading}")
        sty.update(ps)
        lib.aek_straight_update(byref(st_), byref(cs))
        same_state(ps, cs, f"straight {heading}")
        same_fields(sty, st_, *LAYOUT[Straight][1:], where=f"straight {heading}")


# ---- the C itself (the probe, the hygiene and the strict builds: test_c_hygiene.py) ----------

def test_no_recursion():
    """The call graph of the module's functions has no cycle (a ramp's inner is never a ramp)."""
    code = code_only((RUNTIME_DIR / "aek_controllers.c").read_text(encoding="utf-8"))
    heads = list(re.finditer(r"^(?:static\s+)?(?:const\s+)?\w+\s+\**(\w+)\(([^;{}]*)\)\s*\{", code, re.M))
    assert len(heads) > 30
    names = [h.group(1) for h in heads]
    calls = {}
    for k, h in enumerate(heads):
        body = code[h.end():heads[k + 1].start() if k + 1 < len(heads) else len(code)]
        calls[h.group(1)] = {n for n in names if re.search(rf"\b{n}\s*\(", body)}
    done: set[str] = set()

    def visit(name: str, path: tuple[str, ...]) -> None:
        assert name not in path, f"recursion: {' -> '.join((*path, name))}"
        if name in done:
            return
        for callee in calls[name]:
            visit(callee, (*path, name))
        done.add(name)

    for name in names:
        visit(name, ())
    assert "inner_update" in calls["aek_controller_update"]
