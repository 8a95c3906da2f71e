"""The C runtime (tasks, scheduler, interpreter: aekrunner/export/c/runtime/aek_runtime.c) runs a plan
as the Python Interpreter does, bit for bit.

Each plan is compiled from strategy text, turned into the C tables (aekrunner/export/tables.py, the
exporter's part), run by the C runtime on a kinematic fake robot reached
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
from ctypes import POINTER, c_int, c_int32, c_void_p
from typing import Any

import pytest
from c_helpers import SCAN_DECISION
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from aekrunner import plan as P
from aekrunner.dsl.compile import compile_plan
from aekrunner.dsl.load import load
from aekrunner.export.cbuild import RUNTIME_DIR, build
from aekrunner.export.cstructs import (
    ADVANCE,
    COLOR_RGB,
    ENCODERS,
    HOST_RUN,
    READ,
    SET_PWM,
    TIME,
    CEvent,
    CHal,
    CItem,
    CPlan,
    CState,
    CTaskStats,
    real,
)
from aekrunner.export.tables import Tables
from aekrunner.runtime.fakes import BandFloor, KinematicRobot
from aekrunner.runtime.interpret import MAX_HOPS, MAX_RESTARTS, Interpreter
from aekrunner.runtime.scheduler import Scheduler, Task
from aekrunner.runtime.state import FIELDS

SOURCES = sorted(RUNTIME_DIR.glob("*.c"))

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


# ---- running both ---------------------------------------------------------------------------------


def comparable(v: object) -> object:
    """A state field as compared: a float by its bits (any NaN as "nan"), a bool as its int."""
    if isinstance(v, float):
        return "nan" if math.isnan(v) else struct.pack("<d", v)
    return int(v) if isinstance(v, bool) else v


def py_snapshot(s: Any) -> tuple[object, ...]:
    return tuple(comparable(len(getattr(s, f)) if f == "scan_hits" else getattr(s, f)) for f in FIELDS)


def c_snapshot(s: CState) -> tuple[object, ...]:
    return tuple(comparable(getattr(s, f)) for f in FIELDS)


class Recording(KinematicRobot):
    """The Python side's fake: records the state (and the step) at every advance, and counts the
    colour sensor's reads."""

    def __init__(self, **kw: Any) -> None:
        super().__init__(**kw)
        self.steps: list[tuple[int, tuple[object, ...]]] = []
        self.interp: Interpreter | None = None
        self.rgb_reads = 0

    def advance(self, dt_ms: int) -> None:
        assert self.interp is not None
        self.steps.append((dt_ms, py_snapshot(self.interp.state)))
        super().advance(dt_ms)

    def color_rgb(self) -> tuple[float, float, float]:
        self.rgb_reads += 1
        return super().color_rgb()


class ImuColourRobot(KinematicRobot):
    """A fake whose gyro senses its true yaw rate (a hub's IMU, with a small drift) and whose
    colour sensor sees a blue band across x 300..340 mm and a red one across y 200..260 mm (its
    grey level elsewhere, with a tint that varies along the floor)."""

    def __init__(self, **kw: Any) -> None:
        super().__init__(**kw)
        self.rate = 0.0

    def advance(self, dt_ms: int) -> None:
        h0 = self._h
        super().advance(dt_ms)
        self.rate = math.degrees(self._h - h0) / (dt_ms * 0.001)

    def gyro_raw(self) -> float:
        return super().gyro_raw() + self.rate + 0.25

    def color_rgb(self) -> tuple[float, float, float]:
        x, y = self.point_ahead(self.light_offset_mm)
        if 300.0 <= x <= 340.0:
            return 120.0, 300.0 + (x - 300.0), 800.0
        if 200.0 <= y <= 260.0:
            return 900.0, 120.0, 100.0 + (y - 200.0)
        r, g, b = super().color_rgb()
        return r, g - (x % 7.0), b + (y % 5.0) / 3.0


def robot_class(base: type[KinematicRobot], recording: bool) -> type[KinematicRobot]:
    if not recording:
        return base
    return base if issubclass(base, Recording) else type(f"Recording{base.__name__}", (Recording, base), {})


class Recorded(Task):
    """A task that records (its name, the time) each time it runs, then runs the task it wraps."""

    def __init__(self, inner: Task, calls: list[tuple[str, int]], state: Any) -> None:
        super().__init__(inner.period_ms, inner.priority)
        self.inner, self.log, self._state = inner, calls, state  # (Task.calls is its counter)
        self.label = inner.name

    def start(self) -> None:
        self.inner.begin()

    def update(self) -> None:
        self.log.append((self.label, self._state.time_ms))
        self.inner.update()

    def stop(self) -> None:
        self.inner.shutdown()


def recorded(inner: Task, calls: list[tuple[str, int]], state: Any) -> Task:
    """``inner`` in a `Recorded` of its own name (a task's name belongs to its class)."""
    cls = type(f"Recorded_{inner.name}", (Recorded,), {"name": inner.name})
    return cls(inner, calls, state)


def run_python(plan: P.Plan, robot_kw: dict[str, Any], limit_ms: int,
               robot_cls: type[KinematicRobot] = KinematicRobot) -> dict[str, Any]:
    robot = robot_class(robot_cls, True)(**robot_kw)
    assert isinstance(robot, Recording)
    interp = Interpreter(plan, robot, time_limit_ms=limit_ms, timing=False)
    robot.interp = interp
    calls: list[tuple[str, int]] = []
    # the host's tasks, each in a recording wrapper that takes its place in the same order (the
    # compiled build's tasks are native objects whose methods cannot be replaced)
    tasks = [recorded(t, calls, interp.state) if t.name in ("trace", "supervisor") else t
             for t in interp.scheduler.tasks]
    interp.scheduler = Scheduler(robot, interp.state, tasks, timing=False)
    result = interp.run()
    corrections = [(e["t_ms"], e["name"]) for e in result.trace.events if e["type"] == "correction"]
    return {"steps": robot.steps, "blocks": result.blocks, "sections": result.sections_reached,
            "result": (result.result, result.reason, result.t_end_ms), "calls": calls,
            "corrections": sorted(corrections), "pwm": (robot.pwm_left, robot.pwm_right),
            "rgb_reads": robot.rgb_reads}


def rgb_callback(robot: KinematicRobot, reads: list[int]) -> Any:
    """hal.color_rgb over the fake's, counting its calls in reads[0]."""
    def color_rgb(_ctx: Any, red: Any, green: Any, blue: Any) -> None:
        reads[0] += 1
        red[0], green[0], blue[0] = robot.color_rgb()
    return COLOR_RGB(color_rgb)


def run_c(lib: ctypes.CDLL, plan: P.Plan, robot_kw: dict[str, Any], limit_ms: int,
          robot_cls: type[KinematicRobot] = KinematicRobot) -> dict[str, Any]:
    robot = robot_cls(**robot_kw)
    rgb_reads = [0]
    tables = Tables(plan)
    buf = ctypes.create_string_buffer(lib.aek_runtime_sizeof())
    state = CState.from_buffer(buf)
    steps: list[tuple[int, tuple[object, ...]]] = []
    events: list[CEvent] = []
    calls: list[tuple[str, int]] = []

    def drain() -> None:
        ev = CEvent()
        while lib.aek_runtime_event_pop(buf, ctypes.byref(ev)):
            events.append(CEvent(ev.time_ms, ev.type, ev.a, ev.b, ev.c, ev.pose))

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
               SET_PWM(set_pwm), ADVANCE(advance), rgb_callback(robot, rgb_reads))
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
            "pwm": (robot.pwm_left, robot.pwm_right), "rgb_reads": rgb_reads[0]}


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


def compare(lib: ctypes.CDLL, text: str, limit_ms: int = 20_000,
            robot_cls: type[KinematicRobot] = KinematicRobot, **robot_kw: Any) -> dict[str, Any]:
    loaded = load("t.aek", textwrap.dedent(text))
    assert loaded.ok and loaded.checked is not None, loaded.diagnostics
    plan = compile_plan(loaded.checked)
    py = run_python(plan, robot_kw, limit_ms, robot_cls)
    c = run_c(lib, plan, robot_kw, limit_ms, robot_cls)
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
    # the colour sensor is read as often (never, for a plan that names no hue's colour)
    assert c["rgb_reads"] == py["rgb_reads"]
    assert (py["rgb_reads"] > 0) == plan.light.rgb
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
    text = SCAN_DECISION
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


COLOUR = '''
strategy "colour"
light { white 400 black 800 gray 600 smoothing 3 }
profile fake { drive direct wheel_radius 40 mm half_tread 70 mm heading imu }
section s {
  block "to blue" straight { speed 50 until { color blue for 2 -> "spin"
                                              distance 800 mm -> abort "no blue" } }
  block "spin" turn by 90 deg { speed 30 }
  block "to red" straight { speed 40 until { color red -> finish
                                             time 3 s -> abort "no red" } }
}
'''


def test_the_imu_heading_and_colours_told_by_hue(lib: ctypes.CDLL) -> None:
    py = compare(lib, COLOUR, robot_cls=ImuColourRobot, tread_mm=140)
    assert py["result"][:2] == ("finished", "finish")
    assert [b["fired"] for b in py["blocks"]] == ["color blue for 2", "heading reached", "color red"]
    yaw, hue = FIELDS.index("yaw"), FIELDS.index("hue")
    assert any(state[yaw] != comparable(0.0) for _, state in py["steps"])
    assert any(state[hue] != comparable(0.0) for _, state in py["steps"])


def test_the_wheels_heading_with_colours_and_the_imu_heading_without(lib: ctypes.CDLL) -> None:
    compare(lib, COLOUR.replace(" heading imu", ""), robot_cls=ImuColourRobot, tread_mm=140)
    compare(lib, HEAD.replace("half_tread 70 mm", "half_tread 70 mm heading imu") + '''
        section s {
          block "go" straight { speed 50 until distance 300 mm }
          block "spin" turn by -120 deg { speed 30 }
          finish
        }
    ''', robot_cls=ImuColourRobot, tread_mm=150)  # the wheels' tread is not the profile's


def test_a_plan_that_reads_colours_needs_the_hals_color_rgb(lib: ctypes.CDLL) -> None:
    loaded = load("t.aek", textwrap.dedent(COLOUR))
    assert loaded.checked is not None
    tables = Tables(compile_plan(loaded.checked))
    assert tables.c.rgb == 1 and tables.c.heading == 1 and tables.c.n_hues == 4
    robot = KinematicRobot()
    buf = ctypes.create_string_buffer(lib.aek_runtime_sizeof())
    read = READ(lambda _c: 0.0)
    hal = CHal(None, ENCODERS(lambda _c, left, right: None), read, read, read, read,
               TIME(lambda _c: robot.time_ms()), SET_PWM(lambda _c, left, right: None),
               ADVANCE(lambda _c, dt: None))  # no color_rgb: NULL
    assert lib.aek_runtime_init_at(buf, ctypes.byref(tables.c), ctypes.byref(hal), 0.0, 0.0, 0.0,
                                   1000) == -12  # AEK_REASON_E_HAL


# ---- on the robot: one tick instant at a time, or one task body at a time -------------------------

def run_c_by_ticks(lib: ctypes.CDLL, plan: P.Plan, robot_kw: dict[str, Any], limit_ms: int,
                   by_task: bool) -> list[tuple[int, tuple[object, ...]]]:
    """The plan run as a robot's platform runs it: its timer brings each instant where a task is
    due and calls aek_runtime_tick (or each due task's body, highest priority first); the
    robot moves on between instants. The state after each instant, as run_c records it."""
    lib.aek_runtime_tick.argtypes = [c_void_p, c_int32]
    lib.aek_runtime_run_task.argtypes = [c_void_p, c_int, c_int32]
    lib.aek_runtime_result.argtypes = [c_void_p]
    robot = KinematicRobot(**robot_kw)
    tables = Tables(plan)
    buf = ctypes.create_string_buffer(lib.aek_runtime_sizeof())
    state = CState.from_buffer(buf)

    def encoders(_ctx: Any, left: Any, right: Any) -> None:
        left[0], right[0] = robot.encoders()

    def never(_ctx: Any, _dt: int) -> None:
        raise AssertionError("a robot's runtime never advances the clock itself")

    hal = CHal(None, ENCODERS(encoders), READ(lambda _c: robot.light_raw()),
               READ(lambda _c: robot.gyro_raw()), READ(lambda _c: robot.sonar_mm()),
               READ(lambda _c: robot.battery_mv()), TIME(lambda _c: robot.time_ms()),
               SET_PWM(lambda _c, left, right: robot.set_pwm(left, right)), ADVANCE(never),
               rgb_callback(robot, [0]))
    nothing = HOST_RUN(lambda _c, _rt: None)
    assert lib.aek_runtime_init_at(buf, ctypes.byref(tables.c), ctypes.byref(hal), 0.0, 0.0, 0.0,
                                   limit_ms) == 0
    for priority in (-10, -20):  # run_c's two host tasks, doing nothing here
        assert lib.aek_runtime_add_host_task(buf, 10, priority, nothing, HOST_RUN(), None) == 0
    # the tasks by priority, highest first, with their periods: what the C scheduler says
    lib.aek_runtime_task_stats.restype = POINTER(CTaskStats)
    lib.aek_runtime_task_stats.argtypes = [c_void_p, c_int, POINTER(c_int)]
    lib.aek_runtime_begin.argtypes = [c_void_p]
    lib.aek_runtime_begin(buf)
    order, periods, ident = [], {}, c_int()
    while stats := lib.aek_runtime_task_stats(buf, len(order), ctypes.byref(ident)):
        order.append(ident.value)
        periods[ident.value] = stats.contents.period_ms
    assert sorted(order) == list(range(7)) and periods[3] == 50
    steps = []
    now = 0
    while lib.aek_runtime_result(buf) == 0 and now < limit_ms:
        if by_task:
            for task in order:
                if now % periods[task] == 0:
                    lib.aek_runtime_run_task(buf, task, now)
        else:
            lib.aek_runtime_tick(buf, now)
        following = next(t for t in range(now + 2, now + 12, 2) if t % 4 == 0 or t % 10 == 0)
        if lib.aek_runtime_result(buf) != 0:
            following = now + 2  # Scheduler.run_until: one tick after a stop
        steps.append((following - now, c_snapshot(state)))
        robot.advance(following - now)
        now = following
    return steps


@pytest.mark.parametrize("by_task", [False, True])
def test_a_robots_ticks_and_task_bodies_give_the_simulators_run(lib: ctypes.CDLL, by_task: bool) -> None:
    text = HEAD + '''
        section s {
          block "go" straight { speed 50 until distance 300 mm }
          block "line" trace left { speed 30 pd 0.8 2 target 600 until time 400 ms }
          block "spin" turn by 90 deg { speed 30 }
          finish
        }
    '''
    loaded = load("t.aek", textwrap.dedent(text))
    assert loaded.checked is not None
    plan = compile_plan(loaded.checked)
    simulated = run_c(lib, plan, ROBOT, 20_000)["steps"]
    ticked = run_c_by_ticks(lib, plan, ROBOT, 20_000, by_task)
    assert len(ticked) == len(simulated) > 300
    assert ticked == simulated
