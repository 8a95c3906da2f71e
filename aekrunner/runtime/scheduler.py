"""A deterministic multi-rate scheduler on a simulated clock, and the task base class.

The seed runs four preemptive tasks: balance control every 4 ms (the balance API assumes 4 ms),
self-localization every 10 ms (at speed 120 the robot moves under 20 mm per update), partition
search every 50 ms (about 5 degrees per reading while turning 90 degrees in 2 s), and drive control.

Drive control here runs every **4 ms**, because:
- the balancer takes a fresh forward/turn command every 4 ms; a 10 ms drive would hold one command
  for an uneven 2 or 3 balance calls (4 and 10 do not divide);
- end conditions are checked every 4 ms, so a block overshoots its end by at most ~8 mm at speed 120
  instead of ~20 mm, and the step detector sees every gyro sample the balancer read;
- the light moving average gets 250 samples/s, enough to smooth mercury-lamp flicker (100/120 Hz).

Simulated preemption: time advances in steps of the GCD of all periods (2 ms for 4/10/50). At each
step every due task runs to completion in fixed priority order (highest first; ties keep
registration order), then the robot is advanced to the next step at which a task is due (over
empty steps in one `robot.advance` call: the backend sees the same times). A task that takes 1 ms of wall time
still takes no simulated time, which matches the seed's measured "< 1 ms per run". The due-task
lists are precomputed for one hyperperiod (the LCM of the periods), so the loop allocates nothing.

Wall time (`time.perf_counter`) is used only for the per-task statistics.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from typing import TYPE_CHECKING, ClassVar

from mypy_extensions import mypyc_attr

if TYPE_CHECKING:
    from .hal import Robot
    from .state import SharedState


@mypyc_attr(allow_interpreted_subclasses=True)  # compiled, and open to Python subclasses
class Task:
    """Base class of the periodic tasks. It owns the lifecycle; subclasses fill in the steps.

    `tick()` is fixed: on the first call it runs `start()`, then `update()` every call.
    `shutdown()` runs `stop()` once if the task was started. Subclasses implement `start`,
    `update` and `stop`, and declare the `SharedState` fields they touch in `reads` / `writes`.
    """

    name: ClassVar[str] = "task"
    reads: ClassVar[tuple[str, ...]] = ()
    writes: ClassVar[tuple[str, ...]] = ()

    def __init__(self, period_ms: float, priority: int) -> None:
        if period_ms <= 0 or int(period_ms) != period_ms:  # 4.0 is fine, 4.5 is not
            raise ValueError(f"period_ms must be a positive integer, got {period_ms!r}")
        self.period_ms = int(period_ms)
        self.priority = priority
        self.robot: Robot = None  # type: ignore[assignment]  # set by bind()
        self.state: SharedState = None  # type: ignore[assignment]
        self.running = False
        self.calls = 0
        self.wall_total_s = 0.0
        self.wall_max_s = 0.0

    def bind(self, robot: Robot, state: SharedState) -> None:
        """Attach the robot and the shared state (the scheduler does this)."""
        self.robot = robot
        self.state = state

    def tick(self) -> None:
        if not self.running:
            self.begin()
        self.update()

    def begin(self) -> None:
        """Mark the task running and run `start()` (the first tick does this)."""
        self.running = True
        self.start()

    def shutdown(self) -> None:
        if self.running:
            self.running = False  # a restart runs start() again
            self.stop()

    # -- steps for subclasses -------------------------------------------------------------
    def start(self) -> None:
        """Called once before the first update."""

    def update(self) -> None:
        """One periodic run."""
        raise NotImplementedError

    def stop(self) -> None:
        """Called once when the scheduler stops."""


class Scheduler:
    """Runs tasks on the robot's simulated clock, in the same order on every run."""

    def __init__(self, robot: Robot, state: SharedState, tasks: Sequence[Task], *,
                 timing: bool = True) -> None:
        if not tasks:
            raise ValueError("at least one task is needed")
        names = [t.name for t in tasks]
        if len(set(names)) != len(names):
            raise ValueError(f"task names must be unique, got {names}")
        self.robot = robot
        self.state = state
        self.timing = timing
        order = sorted(range(len(tasks)), key=lambda i: (-tasks[i].priority, i))
        self.tasks: tuple[Task, ...] = tuple(tasks[i] for i in order)
        periods = [t.period_ms for t in self.tasks]
        self.tick_ms = math.gcd(*periods)
        self.hyperperiod_ms = math.lcm(*periods)
        slots = []
        for k in range(self.hyperperiod_ms // self.tick_ms):
            t = k * self.tick_ms
            slots.append(tuple(task for task in self.tasks if t % task.period_ms == 0))
        self._slots: tuple[tuple[Task, ...], ...] = tuple(slots)
        # ticks from each slot to the next one with a task due: the robot is advanced over the
        # empty ones in one call (the backend sees the same time, in fewer calls)
        n = len(slots)
        self._span: tuple[int, ...] = tuple(
            next(k for k in range(1, n + 1) if slots[(i + k) % n]) for i in range(n))
        self._slot = 0
        self.start_ms = int(robot.time_ms())
        self.now_ms = self.start_ms
        self.stop_requested = False
        for task in self.tasks:
            task.bind(robot, state)

    def request_stop(self) -> None:
        """Make `run` return after the current tick instant (tasks may call this)."""
        self.stop_requested = True

    def step(self) -> None:
        """Run one tick instant: the due tasks, then advance the robot by one tick."""
        self.run(self.tick_ms)

    def run(self, duration_ms: int) -> int:
        """Run for `duration_ms` of simulated time (whole ticks: it ends at the first tick
        boundary at or after it) or until a stop request. Returns the simulated ms that passed."""
        return self.run_until(self.now_ms + duration_ms)

    def run_until(self, end_ms: int) -> int:
        """Run whole ticks while the clock is before `end_ms` and no stop was requested.
        Returns the simulated ms that passed."""
        self.stop_requested = False
        state = self.state
        advance = self.robot.advance
        slots = self._slots
        nslots = len(slots)
        dt = self.tick_ms
        i = self._slot
        now = self.now_ms
        end = end_ms
        begin = now
        span = self._span
        clock = time.perf_counter if self.timing else None
        while now < end and not self.stop_requested:
            state.time_ms = now
            if clock is not None:  # one clock read per task and one more per instant
                t0 = clock()
                for task in slots[i]:
                    if not task.running:
                        task.begin()
                    task.update()
                    t1 = clock()
                    el = t1 - t0
                    t0 = t1
                    task.calls += 1
                    task.wall_total_s += el
                    if el > task.wall_max_s:
                        task.wall_max_s = el
            else:
                for task in slots[i]:
                    if not task.running:
                        task.begin()
                    task.update()
                    task.calls += 1
            k = span[i]
            if now + k * dt > end:  # never past the end the caller asked for
                k = max(1, -(-(end - now) // dt))
            if self.stop_requested:
                k = 1
            advance(k * dt)
            now += k * dt
            i = (i + k) % nslots
            self.now_ms = now
        self._slot = i
        state.time_ms = now
        return now - begin

    def shutdown(self) -> None:
        """Stop every started task (lowest priority first, so balance stops last)."""
        for task in reversed(self.tasks):
            task.shutdown()

    def stats(self) -> dict[str, dict[str, float]]:
        """Per-task call counts and wall time per call (ms), for the run summary."""
        out: dict[str, dict[str, float]] = {}
        for task in self.tasks:
            mean = task.wall_total_s / task.calls if task.calls else 0.0
            out[task.name] = {
                "period_ms": task.period_ms,
                "priority": task.priority,
                "calls": task.calls,
                "mean_ms": mean * 1e3,
                "max_ms": task.wall_max_s * 1e3,
            }
        return out
