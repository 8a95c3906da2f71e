"""Runs a compiled plan as the section state machine, on a robot reached only through the HAL.

The interpreter builds the seed's tasks (balance, light, localization,
partition search, drive) plus a trace sampler and a supervisor, starts the
first block, and on each end condition that fires follows its branch or
falls through to the next block. ``finish`` and ``abort`` stop the run; a
hard limit on simulated time stops a strategy that never ends.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from .. import plan as P
from .balancer import MIXERS, PRESETS, Balancer, BalancerParams, DirectDrive, Drive
from .conditions import CONDITIONS, DRIVE_PERIOD_MS, Condition, ConditionSet
from .controllers import CONTROLLERS, Controller, Ramped, Stop
from .hal import Robot
from .light import HueClasses, LightCalibration
from .odometry import Odometry
from .partition import PartitionSearch
from .scheduler import Scheduler, Task
from .state import SharedState
from .tasks import BalanceTask, DriveTask, LightTask, LocalizationTask, PartitionTask
from .trace import COLOUR_FIELDS, Trace, TraceTask

MAX_HOPS = 1000
"""Branches taken in a row without starting a block before the run is stopped as a loop."""
MAX_RESTARTS = 1000
"""Restarts in a row of blocks that end at their first check before the run is stopped as a loop."""


class Reached(Condition):
    """Implicit end of a block whose method ends by itself (a turn within its tolerance)."""

    kind = "reached"
    reads = ()
    __slots__ = ("controller",)

    def __init__(self, controller: Controller) -> None:
        self.controller = controller

    def check(self, state) -> bool:
        return self.controller.finished


@dataclass
class RunResult:
    """What a run produced. ``result`` is finished, aborted, timed_out, or a monitor's verdict."""

    result: str
    reason: str
    t_end_ms: int
    trace: Trace
    blocks: list[dict]
    sections_reached: list[str]
    task_stats: dict
    pwm_saturation_pct: float
    wall_time_s: float
    profile: str
    extra: dict = field(default_factory=dict)


def _eval(expr: P.Expr, obs: dict[str, bool]) -> bool:
    if isinstance(expr, P.Obs):
        return bool(obs.get(expr.name, False))
    if isinstance(expr, P.Not):
        return not _eval(expr.operand, obs)
    if isinstance(expr, P.And):
        return _eval(expr.left, obs) and _eval(expr.right, obs)
    assert isinstance(expr, P.Or)
    return _eval(expr.left, obs) or _eval(expr.right, obs)


def balancer_params(profile: P.Profile) -> BalancerParams:
    base = PRESETS[profile.gains]
    overrides = {k: getattr(profile, k) for k in ("k_f", "k_i", "k_thetadot", "k_phidot", "a_d", "a_r")
                 if getattr(profile, k) is not None}
    if not overrides:
        return base
    kw = {f: getattr(base, f) for f in base.__dataclass_fields__}
    kw.update(overrides)
    return BalancerParams(**kw)


class SupervisorTask(Task):
    """Stops the run at the time limit, and asks the backend's monitor (if any) for a verdict."""

    name = "supervisor"
    reads = ("time_ms",)
    writes = ()

    def __init__(self, run: Interpreter, *, period_ms: int = 10, priority: int = -20) -> None:
        super().__init__(period_ms, priority)
        self.run = run

    def update(self) -> None:
        run = self.run
        if run.monitor is not None:
            verdict = run.monitor(self.state)
            if verdict is not None:
                result, reason, data = verdict
                run.stop(result, reason, **data)


class Interpreter:
    """One run of a plan on a robot."""

    def __init__(self, plan: P.Plan, robot: Robot, *, profile: str | None = None,
                 start_pose: tuple[float, float, float] = (0.0, 0.0, 0.0),
                 time_limit_ms: int = 150_000, sample_ms: int = 10,
                 monitor: Callable[[SharedState], tuple[str, str, dict] | None] | None = None,
                 truth: Callable[[], Sequence[float]] | None = None,
                 truth_fields: Sequence[str] = (), timing: bool = True) -> None:
        if profile is None:
            profile = plan.default_profile
        if profile not in plan.profiles:
            raise KeyError(f"unknown profile {profile!r}; the strategy has: "
                           + ", ".join(plan.profiles))
        self.plan = plan
        self.robot = robot
        self.profile = plan.profiles[profile]
        self.time_limit_ms = time_limit_ms
        self.monitor = monitor
        prof = self.profile
        self.state = SharedState(x=start_pose[0], y=start_pose[1], heading=start_pose[2],
                                 gyro_offset=prof.gyro_offset if prof.gyro_offset is not None else 600.0)
        light = plan.light
        self.calibration = LightCalibration(light.white, light.black, light.gray)
        self.odometry = Odometry(prof.wheel_radius_mm, 2 * prof.half_tread_mm,
                                 x=start_pose[0], y=start_pose[1], heading_deg=start_pose[2])
        mixer = Balancer(balancer_params(prof)) if MIXERS[prof.drive] is Balancer else DirectDrive()
        self.drive_stage = Drive()
        self.search = PartitionSearch()
        colour = plan.light.rgb  # the colour sensor's readings in the trace too
        self.trace = Trace((*COLOUR_FIELDS, *truth_fields) if colour else truth_fields)
        imu = prof.heading == "imu"
        self.localization = LocalizationTask(self.odometry, imu=imu)
        self.drive = DriveTask(self._on_end, period_ms=DRIVE_PERIOD_MS)
        hues = HueClasses([(h.name, h.lo_deg, h.hi_deg) for h in light.hues], light.saturation_pct,
                          light.brightness_pct) if light.rgb else None
        tasks = [
            BalanceTask(mixer, self.drive_stage),
            LightTask(self.calibration, max(1, light.smoothing), hues=hues),
            self.localization,
            PartitionTask(self.search),
            self.drive,
            TraceTask(self.trace, lambda: self.current, truth, period_ms=sample_ms, colour=colour),
            SupervisorTask(self),
        ]
        self.scheduler = Scheduler(robot, self.state, tasks, timing=timing)
        self.corrections = plan.corrections
        self.current = -1
        self.block_started_ms = 0
        self.observations: dict[str, bool] = {}
        self.blocks: list[dict] = []
        self.sections: list[str] = []
        self.outcome: tuple[str, str] | None = None
        self._last_block: str | None = None
        self._reported_corrections = 0
        self._quick: dict[int, int] = {}  # block index -> its visits in the current quick run
        self._restarts = 0

    # ---- control flow ---------------------------------------------------
    def now(self) -> int:
        return self.state.time_ms

    def stop(self, result: str, reason: str, **data: object) -> None:
        """End the run now with ``result`` (finished, aborted, timed_out, fell, ...)."""
        if self.outcome is not None:
            return
        block = self._block_name() or self._last_block
        self._close_block(fired=None, reason=result)
        self.outcome = (result, reason)
        self.trace.event(self.now(), result, reason=reason, block=block, **data)
        self.drive.set_block(Stop())
        self.scheduler.request_stop()

    def _block_name(self) -> str | None:
        if 0 <= self.current < len(self.plan.items):
            item = self.plan.items[self.current]
            return getattr(item, "name", None)
        return None

    def goto(self, target: P.Branch) -> None:
        """Follow a target through decisions and stops until a block starts or the run ends."""
        for _ in range(MAX_HOPS):
            if target.index == P.FINISH:
                self.stop("finished", "finish")
                return
            if target.index == P.ABORT:
                self.stop("aborted", target.reason or "abort")
                return
            item = self.plan.items[target.index]
            self._enter_section(item.section)
            if isinstance(item, P.Block):
                self.start_block(item)
                return
            if isinstance(item, P.Decision):
                target = self.decide(item)
            else:
                target = item.branch
        self.stop("aborted", f"more than {MAX_HOPS} branches without a block: a loop of decisions")

    def _enter_section(self, name: str) -> None:
        if not self.sections or self.sections[-1] != name:
            self.sections.append(name)
            self.trace.event(self.now(), "section", section=name)

    def decide(self, d: P.Decision) -> P.Branch:
        for n, case in enumerate(d.cases):
            if _eval(case.when, self.observations):
                self.trace.event(self.now(), "decision", name=d.name, section=d.section, case=n,
                                 to=case.branch.label, observations=dict(self.observations))
                return case.branch
        self.trace.event(self.now(), "decision", name=d.name, section=d.section, case=None,
                         to=d.otherwise.label, observations=dict(self.observations))
        return d.otherwise

    def start_block(self, b: P.Block) -> None:
        self.current = b.index
        self.block_started_ms = self.now()
        method = b.method
        controller = CONTROLLERS[method.kind].from_plan(method, self.calibration.polarity)
        if b.ramp is not None:
            controller = Ramped(controller, getattr(method, "speed", 0.0), b.ramp.to, b.ramp.over,
                                by_distance=b.ramp.by == "distance")
        conditions = [CONDITIONS[c.kind].from_plan(c) for c in b.conditions]
        if method.ends_itself:
            conditions.append(Reached(controller))
        if isinstance(method, P.Scan):
            self.search.range_mm = method.range_mm
        self.state.pwm_offset = b.pwm_offset
        self.localization.corrections.arm([self.corrections[n] for n in b.corrections], self.odometry)
        self.drive.set_block(controller, ConditionSet(conditions))
        self.trace.event(self.now(), "block_start", block=b.name, section=b.section, method=method.kind,
                         x=self.state.x, y=self.state.y, heading=self.state.heading)

    def _close_block(self, fired: int | None, reason: str | None = None) -> None:
        if not 0 <= self.current < len(self.plan.items):
            return
        b = self.plan.items[self.current]
        if not isinstance(b, P.Block):
            return
        if fired is None:
            text = reason or "stopped"
        elif fired < len(b.conditions):
            text = b.conditions[fired].text
        else:
            text = "heading reached"
        self.trace.event(self.now(), "block_end", block=b.name, section=b.section, fired=text,
                         x=self.state.x, y=self.state.y, heading=self.state.heading)
        self.blocks.append({"name": b.name, "section": b.section, "start_ms": self.block_started_ms,
                            "end_ms": self.now(), "fired": text})
        if isinstance(b.method, P.Scan):
            sign = 1.0 if b.method.direction == "left" else -1.0
            oriented = {w.name: (min(sign * w.from_deg, sign * w.to_deg),
                                 max(sign * w.from_deg, sign * w.to_deg)) for w in b.method.detect}
            self.observations = self.search.observations(oriented)
            self.trace.event(self.now(), "scan_result", block=b.name, observations=dict(self.observations),
                             hits=[(round(a, 1), round(d, 1)) for a, d in self.search.hits])
        self.localization.corrections.disarm()
        self._last_block = b.name
        self.current = -1

    def _on_end(self, fired: int) -> None:
        b = self.plan.items[self.current]
        assert isinstance(b, P.Block)  # only a block runs until an end condition fires
        self._flush_corrections()
        looping = self._restarted_too_often(b)
        self._close_block(fired)
        if looping:
            self.stop("aborted", self._loop_reason())
            return
        cond = b.conditions[fired] if fired < len(b.conditions) else None
        if cond is not None and cond.branch is not None:
            self.trace.event(self.now(), "branch", block=b.name, section=b.section, condition=cond.text,
                             to=cond.branch.label)
            self.goto(cond.branch)
        else:
            self.goto(b.next)

    def _restarted_too_often(self, b: P.Block) -> bool:
        """Counts the visit of ``b`` that ends now: whether it is the last restart allowed of a
        loop of blocks that each end at their first check (say, a branch back to the block itself
        that is taken at once).

        Why: such a loop starts a block on every drive tick, and every visit adds events and a
        visit record until the time limit, so memory grows with the run's length for a run that
        does nothing. A visit that runs longer ends the count: a block that comes round again
        after running a while is an ordinary loop of the course.
        """
        if self.now() - self.block_started_ms > DRIVE_PERIOD_MS:
            self._quick.clear()
            self._restarts = 0
            return False
        if b.index in self._quick:
            self._restarts += 1
        self._quick[b.index] = self._quick.get(b.index, 0) + 1
        return self._restarts >= MAX_RESTARTS

    def _loop_reason(self) -> str:
        """The reason of a run stopped by ``_restarted_too_often``, naming the blocks that restart."""
        names = [self.plan.items[i] for i, visits in self._quick.items() if visits > 1]
        shown = ", ".join(repr(getattr(b, "name", "")) for b in names[:5])
        more = f" and {len(names) - 5} more" if len(names) > 5 else ""
        what = "block" if len(names) == 1 else "blocks"
        return (f"{MAX_RESTARTS} restarts in a row of blocks that end at their first check: "
                f"a loop of {what} {shown}{more}")

    def _flush_corrections(self) -> None:
        events = self.localization.corrections.events
        for ev in events[self._reported_corrections:]:
            self.trace.event(ev.time_ms, "correction", name=ev.name, block=self._block_name(),
                             before=list(ev.before), after=list(ev.after))
        self._reported_corrections = len(events)

    # ---- the run --------------------------------------------------------
    def run(self) -> RunResult:
        wall = time.perf_counter()
        start = self.now()
        self.trace.event(start, "run_start", strategy=self.plan.name, profile=self.profile.name)
        self.goto(self.plan.start)
        end = start + self.time_limit_ms
        while self.outcome is None and self.scheduler.now_ms < end:
            self.scheduler.run_until(min(end, self.scheduler.now_ms + 1000))
            self._flush_corrections()
            if not all(map(math.isfinite, (self.state.x, self.state.y, self.state.heading))):
                self.stop("error", "the pose estimate is not a number")
        if self.outcome is None:
            self.stop("timed_out", f"timed out in block {self._block_name()!r} after "
                                   f"{self.time_limit_ms / 1000:g} s")
        self._flush_corrections()
        self.scheduler.shutdown()
        assert self.outcome is not None  # the loop above always ends with one
        result, reason = self.outcome
        return RunResult(
            result=result, reason=reason, t_end_ms=self.now() - start, trace=self.trace,
            blocks=self.blocks, sections_reached=list(self.sections), task_stats=self.scheduler.stats(),
            pwm_saturation_pct=self.drive_stage.saturation_pct,
            wall_time_s=time.perf_counter() - wall, profile=self.profile.name,
        )
