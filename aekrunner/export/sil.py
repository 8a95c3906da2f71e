"""Software in the loop: the exported C runtime runs a plan on a robot reached through the HAL.

Why: `aek run --runtime c` must show what the robot's program does, so the C that `aek export`
writes is built with the host's compiler (the runtime once, each plan's tables as their own small
library, both cached by content) and driven in place of the Python `Interpreter`, through ctypes.
`CInterpreter` takes the Interpreter's arguments and returns its `RunResult`: the trace sampler
and the supervisor stay in Python as host tasks of the C scheduler, and the C's events are read
back into the same trace events, in the same order, with the plan's names. So the run's files and
summary come out as the Python runtime's do, and a test compares them byte for byte.

The Python runtime writes a correction's event when the block ends (or a chunk of the run does),
not when it fires; the C reports it when it fires, with the pose before and after, and it is held
back here until the same moment.
"""

from __future__ import annotations

import ctypes
import math
import tempfile
import time
from collections.abc import Callable, Sequence
from ctypes import POINTER, byref, c_int, c_int32, c_void_p
from functools import cache
from pathlib import Path
from typing import Any

from .. import plan as P
from ..runtime.hal import Robot
from ..runtime.interpret import MAX_HOPS, MAX_RESTARTS, RunResult, SupervisorTask
from ..runtime.tasks import BalanceTask, DriveTask, LightTask, LocalizationTask, PartitionTask
from ..runtime.trace import COLOUR_FIELDS, SAMPLE_FIELDS, Trace, TraceTask
from . import cbuild
from .csource import HEADER, PLAN_SYMBOL, SOURCE, plan_source
from .cstructs import (
    ADVANCE,
    CLOCK,
    COLOR_RGB,
    ENCODERS,
    HOST_RUN,
    READ,
    SET_PWM,
    TIME,
    CEvent,
    CHal,
    CPlan,
    CSearch,
    CState,
    CTaskStats,
    real,
)

HOST_CLOCK = Path(__file__).resolve().parent / "c" / "host" / "aek_host_clock.c"

EV_RUN_START, EV_SECTION, EV_BLOCK_START, EV_BLOCK_END, EV_BRANCH, EV_DECISION, EV_SCAN_RESULT, \
    EV_CORRECTION, EV_RESULT = range(9)
RESULT_NONE, RESULT_FINISHED, RESULT_ABORTED, RESULT_TIMED_OUT, RESULT_ERROR = range(5)
RESULT_HOST = 16
RESULTS = {RESULT_FINISHED: "finished", RESULT_ABORTED: "aborted", RESULT_TIMED_OUT: "timed_out",
           RESULT_ERROR: "error"}
REASON_FINISH, REASON_ABORT, REASON_HOPS, REASON_RESTARTS, REASON_TIMED_OUT, REASON_POSE_NAN = \
    range(-1, -7, -1)
C_ERRORS = {-7: "the C runtime's drive refused a command", -8: "the C runtime's odometry failed",
            -9: "the C runtime's controller failed", -10: "the C runtime refused an end condition",
            -11: "the C runtime refused the plan's tables",
            -12: "the robot lacks a HAL call the plan reads (color_rgb)"}
CHUNK_MS = 1000  # Interpreter.run's chunk
TASK_NAMES = (BalanceTask.name, LightTask.name, LocalizationTask.name, PartitionTask.name,
              DriveTask.name, TraceTask.name, SupervisorTask.name)  # by the C's task id


class CRuntimeError(Exception):
    """The C runtime cannot be built or loaded here: the message says why and what to do."""


def _built(sources: list[Path], name: str, includes: tuple[Path, ...] = ()) -> ctypes.CDLL:
    """cbuild.build, loaded; what can go wrong on this machine as a CRuntimeError."""
    try:
        return ctypes.CDLL(str(cbuild.build(sources, name, includes=includes)))
    except cbuild.NoCompiler as exc:
        raise CRuntimeError(f"--runtime c needs a C compiler: {exc}") from None
    except cbuild.BuildError as exc:
        raise CRuntimeError(f"the C runtime does not build with this compiler:\n{exc}") from None
    except OSError as exc:  # the cache folder cannot be written, the library cannot be loaded
        where = f" ({exc.filename})" if exc.filename else ""
        raise CRuntimeError(f"the C runtime cannot be built or loaded{where}: "
                            f"{exc.strerror or exc}") from None


@cache
def runtime_library() -> ctypes.CDLL:
    """The C runtime (with the host's clock) as a shared library, built once per content."""
    lib = _built([*sorted(cbuild.RUNTIME_DIR.glob("*.c")), HOST_CLOCK], "aek_runtime")
    for name, restype, argtypes in (
        ("aek_runtime_sizeof", ctypes.c_size_t, []),
        ("aek_runtime_init_at", c_int, [c_void_p, POINTER(CPlan), POINTER(CHal), real, real, real,
                                        c_int32]),
        ("aek_runtime_add_host_task", c_int, [c_void_p, c_int, c_int, HOST_RUN, HOST_RUN, c_void_p]),
        ("aek_runtime_set_clock", None, [c_void_p, CLOCK, c_void_p]),
        ("aek_runtime_begin", None, [c_void_p]),
        ("aek_runtime_run", c_int32, [c_void_p, c_int32]),
        ("aek_runtime_stop", None, [c_void_p, c_int, c_int]),
        ("aek_runtime_time_out", None, [c_void_p]),
        ("aek_runtime_shutdown", None, [c_void_p]),
        ("aek_runtime_event_pop", c_int, [c_void_p, POINTER(CEvent)]),
        ("aek_runtime_loop_blocks", c_int, [c_void_p, POINTER(c_int), c_int]),
        ("aek_runtime_task_stats", POINTER(CTaskStats), [c_void_p, c_int, POINTER(c_int)]),
        ("aek_runtime_now_ms", c_int32, [c_void_p]),
        ("aek_runtime_result", c_int, [c_void_p]),
        ("aek_runtime_current", c_int, [c_void_p]),
        ("aek_runtime_saturation_pct", real, [c_void_p]),
        ("aek_runtime_partition", POINTER(CSearch), [c_void_p]),
    ):
        fn = getattr(lib, name)
        fn.restype, fn.argtypes = restype, argtypes
    return lib


def plan_library(plan: P.Plan, profile: str | None = None) -> tuple[ctypes.CDLL, CPlan]:
    """The plan's exported tables, built as a library of their own, and their aek_plan in it."""
    header, source = plan_source(plan, profile)
    try:
        with tempfile.TemporaryDirectory(prefix="aek-plan-") as tmp:
            folder = Path(tmp)
            (folder / HEADER).write_text(header, encoding="utf-8")
            (folder / SOURCE).write_text(source, encoding="utf-8")
            lib = _built([folder / SOURCE], "aek_plan", includes=(folder,))
    except OSError as exc:  # the temporary folder
        raise CRuntimeError(f"the plan's C tables cannot be written: {exc.strerror or exc}") from None
    return lib, CPlan.in_dll(lib, PLAN_SYMBOL)


def _names(table: Any, n: int) -> list[str]:
    return [table[k].decode("utf-8") for k in range(n)]


class CInterpreter:
    """One run of a plan by the C runtime on a robot; the Interpreter's arguments and result."""

    def __init__(self, plan: P.Plan, robot: Robot, *, profile: str | None = None,
                 start_pose: tuple[float, float, float] = (0.0, 0.0, 0.0),
                 time_limit_ms: int = 150_000, sample_ms: int = 10,
                 monitor: Callable[[Any], tuple[str, str, dict] | None] | None = None,
                 truth: Callable[[], Sequence[float]] | None = None,
                 truth_fields: Sequence[str] = (), timing: bool = True) -> None:
        if profile is None:
            profile = plan.default_profile
        if profile not in plan.profiles:
            raise KeyError(f"unknown profile {profile!r}; the strategy has: " + ", ".join(plan.profiles))
        self.plan, self.robot, self.profile = plan, robot, plan.profiles[profile]
        self.lib = runtime_library()
        self.plan_lib, self.cplan = plan_library(plan, profile)
        c = self.cplan
        self.section_names = _names(c.section_names, c.n_sections)
        self.reasons = _names(c.reasons, c.n_reasons)
        self.correction_names = _names(c.correction_names, c.n_corrections)
        self.time_limit_ms, self.sample_ms, self.timing = time_limit_ms, sample_ms, timing
        self.monitor, self.truth = monitor, truth
        colour = plan.light.rgb  # the colour sensor's readings in the trace, as Interpreter's
        self.trace = Trace((*COLOUR_FIELDS, *truth_fields) if colour else truth_fields)
        self.start_pose = start_pose
        self.buf = ctypes.create_string_buffer(self.lib.aek_runtime_sizeof())
        self.state = CState.from_buffer(self.buf)  # aek_runtime starts with its aek_state
        self.blocks: list[dict] = []
        self.sections: list[str] = []
        self.current = -1
        self.block_started_ms = 0
        self.observations: dict[str, bool] = {}
        self.pending: list[tuple[int, int, list[float], list[float]]] = []  # corrections held back
        self.verdict: tuple[str, str, dict] | None = None
        self.outcome: tuple[str, str] | None = None
        self.failure: BaseException | None = None
        self._callbacks: list[Any] = []

    # ---- the robot and the host tasks, as C callbacks -----------------------------------------
    def _guard(self, fn: Callable[..., Any], default: Any = None) -> Callable[..., Any]:
        """`fn` for C: an exception stops the run (and is raised again after it) instead of
        being printed and swallowed by ctypes."""
        def call(*args: Any) -> Any:
            if self.failure is not None:
                return default
            try:
                return fn(*args)
            except BaseException as exc:
                self.failure = exc
                self.lib.aek_runtime_stop(self.buf, RESULT_ERROR, REASON_ABORT)
                return default
        return call

    def _hal(self) -> CHal:
        robot = self.robot

        def encoders(_ctx: Any, left: Any, right: Any) -> None:
            left[0], right[0] = robot.encoders()

        def advance(_ctx: Any, dt: int) -> None:
            self._drain()
            robot.advance(dt)

        def color_rgb(_ctx: Any, red: Any, green: Any, blue: Any) -> None:
            red[0], green[0], blue[0] = robot.color_rgb()

        callbacks = [
            ENCODERS(self._guard(encoders)),
            READ(self._guard(lambda _c: robot.light_raw(), 0.0)),
            READ(self._guard(lambda _c: robot.gyro_raw(), 0.0)),
            READ(self._guard(lambda _c: robot.sonar_mm(), math.inf)),
            READ(self._guard(lambda _c: robot.battery_mv(), 0.0)),
            TIME(self._guard(lambda _c: int(robot.time_ms()), 0)),
            SET_PWM(self._guard(lambda _c, left, right: robot.set_pwm(left, right))),
            ADVANCE(self._guard(advance)),
            # only for a plan that reads the colour sensor: the simulator's color_rgb draws its
            # noise from the run's random numbers, so a call the Python runtime does not make
            # would change the run (without it, the C calls nothing: a NULL pointer)
            COLOR_RGB(self._guard(color_rgb)) if self.plan.light.rgb else COLOR_RGB(),
        ]
        self._callbacks += callbacks
        return CHal(None, *callbacks)

    def _add_host_tasks(self) -> None:
        state, add = self.state, self.trace.rows.append
        colour = self.plan.light.rgb
        fields = SAMPLE_FIELDS[2:] + (COLOUR_FIELDS if colour else ())
        truth, lib, buf = self.truth, self.lib, self.buf
        extra = len(self.trace.fields) - len(SAMPLE_FIELDS) - (len(COLOUR_FIELDS) if colour else 0)
        if truth is None and extra:
            raise ValueError("the trace has ground-truth fields but no truth source")
        if truth is not None and len(tuple(truth())) != extra:
            raise ValueError(f"the truth source gives {len(tuple(truth()))} values for {extra} "
                             "ground-truth fields")

        def sample(_ctx: Any, _rt: Any) -> None:  # TraceTask.update
            row = (state.time_ms, lib.aek_runtime_current(buf), *(getattr(state, f) for f in fields))
            add(row if truth is None else (*row, *truth()))

        def supervise(_ctx: Any, _rt: Any) -> None:  # SupervisorTask.update
            if self.monitor is not None and (verdict := self.monitor(state)) is not None:
                self.verdict = verdict
                lib.aek_runtime_stop(buf, RESULT_HOST, 0)

        no_stop = HOST_RUN()
        for run, priority in ((sample, -10), (supervise, -20)):
            cb = HOST_RUN(self._guard(run))
            self._callbacks.append(cb)
            period = self.sample_ms if run is sample else 10
            if lib.aek_runtime_add_host_task(buf, period, priority, cb, no_stop, None) != 0:
                raise CRuntimeError("the C runtime has no room for the host's tasks")

    # ---- the C's events, as the trace's ---------------------------------------------------------
    def _name(self, index: int) -> str | None:
        item = self.plan.items[index] if 0 <= index < len(self.plan.items) else None
        return getattr(item, "name", None)

    def _drain(self) -> None:
        ev = CEvent()
        while self.lib.aek_runtime_event_pop(self.buf, byref(ev)):
            self._event(ev)

    def _flush(self) -> None:
        for t, ident, before, after in self.pending:
            self.trace.event(t, "correction", name=self.correction_names[ident],
                             block=self._name(self.current), before=before, after=after)
        self.pending.clear()

    def _event(self, ev: CEvent) -> None:
        t, kind, trace, items = ev.time_ms, ev.type, self.trace, self.plan.items
        if kind == EV_RUN_START:
            trace.event(t, "run_start", strategy=self.plan.name, profile=self.profile.name)
        elif kind == EV_SECTION:
            name = self.section_names[ev.a]
            self.sections.append(name)
            trace.event(t, "section", section=name)
        elif kind == EV_BLOCK_START:
            b = items[ev.a]
            assert isinstance(b, P.Block)
            self.current, self.block_started_ms = ev.a, t
            trace.event(t, "block_start", block=b.name, section=b.section, method=b.method.kind,
                        x=ev.pose[0], y=ev.pose[1], heading=ev.pose[2])
        elif kind == EV_BLOCK_END:
            b = items[ev.a]
            assert isinstance(b, P.Block)
            if ev.b >= 0:  # an end fired: Interpreter._on_end writes the corrections first
                self._flush()
                text = b.conditions[ev.b].text if ev.b < len(b.conditions) else "heading reached"
            else:
                text = self._result_name(ev.c)
            trace.event(t, "block_end", block=b.name, section=b.section, fired=text,
                        x=ev.pose[0], y=ev.pose[1], heading=ev.pose[2])
            self.blocks.append({"name": b.name, "section": b.section,
                                "start_ms": self.block_started_ms, "end_ms": t, "fired": text})
            self.current = -1
        elif kind == EV_BRANCH:
            b = items[ev.a]
            assert isinstance(b, P.Block)
            cond = b.conditions[ev.b]
            assert cond.branch is not None
            trace.event(t, "branch", block=b.name, section=b.section, condition=cond.text,
                        to=cond.branch.label)
        elif kind == EV_DECISION:
            d = items[ev.a]
            assert isinstance(d, P.Decision)
            to = d.cases[ev.b].branch.label if ev.b >= 0 else d.otherwise.label
            trace.event(t, "decision", name=d.name, section=d.section,
                        case=ev.b if ev.b >= 0 else None, to=to, observations=dict(self.observations))
        elif kind == EV_SCAN_RESULT:
            b = items[ev.a]
            assert isinstance(b, P.Block) and isinstance(b.method, P.Scan)
            self.observations = {w.name: bool(ev.b >> k & 1) for k, w in enumerate(b.method.detect)}
            search = self.lib.aek_runtime_partition(self.buf).contents
            if search.hits_lost:  # the Python search keeps them all: the runs would part here
                raise CRuntimeError(
                    f"the scan of block {b.name!r} saw {search.n_hits + search.hits_lost} echoes, "
                    f"more than the C runtime keeps ({search.n_hits}, AEK_PARTITION_HITS_MAX): "
                    "shorten the scan or build the runtime with a larger maximum")
            hits = [(round(search.hits[k].rel_deg, 1), round(search.hits[k].mm, 1))
                    for k in range(search.n_hits)]
            trace.event(t, "scan_result", block=b.name, observations=dict(self.observations), hits=hits)
        elif kind == EV_CORRECTION:
            self.pending.append((t, ev.a, list(ev.pose[0:3]), list(ev.pose[3:6])))
        elif kind == EV_RESULT:
            result, data = self._result_name(ev.a), {}
            if ev.a == RESULT_HOST and self.verdict is not None:
                reason, data = self.verdict[1], self.verdict[2]
            else:
                reason = self._reason(ev.b, ev.c)
            self.outcome = (result, reason)
            trace.event(t, result, reason=reason, block=self._name(ev.c), **data)

    def _result_name(self, code: int) -> str:
        if code == RESULT_HOST and self.verdict is not None:
            return self.verdict[0]
        return RESULTS.get(code, f"C result {code}")

    def _reason(self, code: int, block: int) -> str:
        """Interpreter's reason texts, from the C's reason code."""
        if code >= 0:
            return self.reasons[code]
        if code == REASON_FINISH:
            return "finish"
        if code == REASON_ABORT:
            return "abort"
        if code == REASON_HOPS:
            return f"more than {MAX_HOPS} branches without a block: a loop of decisions"
        if code == REASON_TIMED_OUT:
            return (f"timed out in block {self._name(block)!r} after "
                    f"{self.time_limit_ms / 1000:g} s")
        if code == REASON_RESTARTS:  # Interpreter._loop_reason
            shown_max = 5
            loop = (c_int * shown_max)()
            n = self.lib.aek_runtime_loop_blocks(self.buf, loop, shown_max)
            shown = ", ".join(repr(self._name(loop[k]) or "") for k in range(min(n, shown_max)))
            more = f" and {n - shown_max} more" if n > shown_max else ""
            what = "block" if n == 1 else "blocks"
            return (f"{MAX_RESTARTS} restarts in a row of blocks that end at their first check: "
                    f"a loop of {what} {shown}{more}")
        if code == REASON_POSE_NAN:
            return "the pose estimate is not a number"
        return C_ERRORS.get(code, f"the C runtime stopped with reason {code}")

    # ---- the run ---------------------------------------------------------------------------------
    def run(self) -> RunResult:
        lib, buf = self.lib, self.buf
        hal = self._hal()
        x, y, heading = self.start_pose
        status = lib.aek_runtime_init_at(buf, byref(self.cplan), byref(hal), x, y, heading,
                                         self.time_limit_ms)
        if status != 0:
            raise CRuntimeError(f"the C runtime refused the plan's tables ({self._reason(status, -1)})")
        self._add_host_tasks()
        if self.timing:
            clock = CLOCK(("aek_host_clock_ns", lib))
            self._callbacks.append(clock)
            lib.aek_runtime_set_clock(buf, clock, None)
        wall = time.perf_counter()
        lib.aek_runtime_begin(buf)
        self._drain()
        start = self.state.time_ms
        end = start + self.time_limit_ms
        while lib.aek_runtime_result(buf) == RESULT_NONE and lib.aek_runtime_now_ms(buf) < end:
            lib.aek_runtime_run(buf, min(end, lib.aek_runtime_now_ms(buf) + CHUNK_MS))
            self._drain()
            self._flush()
            s = self.state
            if not all(map(math.isfinite, (s.x, s.y, s.heading))):
                lib.aek_runtime_stop(buf, RESULT_ERROR, REASON_POSE_NAN)
                self._drain()
        lib.aek_runtime_time_out(buf)
        self._drain()
        self._flush()
        lib.aek_runtime_shutdown(buf)
        self._drain()
        if self.failure is not None:
            raise self.failure
        assert self.outcome is not None  # the C always ends with a result event
        result, reason = self.outcome
        return RunResult(
            result=result, reason=reason, t_end_ms=self.state.time_ms - start, trace=self.trace,
            blocks=self.blocks, sections_reached=list(self.sections), task_stats=self._stats(),
            pwm_saturation_pct=lib.aek_runtime_saturation_pct(buf),
            wall_time_s=time.perf_counter() - wall, profile=self.profile.name)

    def _stats(self) -> dict[str, dict[str, float]]:
        """Scheduler.stats from the C's figures (the wall times are the C tasks' own)."""
        out: dict[str, dict[str, float]] = {}
        ident = c_int()
        k = 0
        while stats := self.lib.aek_runtime_task_stats(self.buf, k, byref(ident)):
            s = stats.contents
            out[TASK_NAMES[ident.value]] = {
                "period_ms": s.period_ms, "priority": s.priority, "calls": s.calls,
                "mean_ms": s.total_ns / s.calls / 1e6 if s.calls else 0.0, "max_ms": s.max_ns / 1e6}
            k += 1
        return out

