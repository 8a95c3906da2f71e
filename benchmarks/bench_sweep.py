"""Speed-up of `aek sweep` with two worker processes over one, on the same 20 runs.

Times the same 20 seeded runs of the shipped OUT strategy (disturbances `default`) with J=1 (in
this process) and J=2 (a pool of two processes), in the same process. Each executor is started
and warmed first (strategy parsed, map loaded and rasterised in every worker), so the figures
are the cost of the runs themselves; the start-up is printed apart. Target: at least 1.8x.
The results of both are checked to be identical. Run on an idle machine: on a loaded one the
speed-up is the share of two cores that the sweep got.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

from aekrunner.sweep.core import plan_jobs, run_sweep
from aekrunner.sweep.executors import ProcessExecutor, SerialExecutor
from aekrunner.sweep.jobs import Spec
from aekrunner.sweep.report import sweep_csv

ROOT = Path(__file__).resolve().parents[1]
RUNS = 20


def timed(executor) -> tuple[float, float, str, list[float]]:
    t0 = time.perf_counter()
    executor.start()
    t1 = time.perf_counter()
    rows = run_sweep(executor, plan_jobs([], RUNS, 1))
    t2 = time.perf_counter()
    executor.close()
    return t1 - t0, t2 - t1, sweep_csv(rows, []), [r["wall_time_s"] for r in rows]


def makespan(walls: list[float], workers: int) -> float:
    """When the last of these runs ends on ``workers`` workers that each take the next run as
    soon as they are free, in this order: the best J=2 can do with these runs, given that
    they come in seed order and are not all equally long."""
    free = [0.0] * workers
    for wall in walls:
        k = free.index(min(free))
        free[k] += wall
    return max(free)


def main() -> None:
    path = ROOT / "courses" / "out_2010.aek"
    spec = Spec(path=str(path), text=path.read_text(encoding="utf-8"), disturbance="default")
    start1, one, csv1, walls = timed(SerialExecutor(spec))
    start2, two, csv2, _ = timed(ProcessExecutor(spec, 2))
    assert csv1 == csv2, "J=1 and J=2 gave different results"
    print(f"{RUNS} runs, J=1: {one:.2f} s ({one / RUNS * 1000:.0f} ms per run, start-up {start1:.2f} s)")
    print(f"{RUNS} runs, J=2: {two:.2f} s (start-up {start2:.2f} s)")
    print(f"speed-up J=2 over J=1: {one / two:.2f}x (target 1.8x); load average "
          f"{os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    # where the rest of 2x goes: the runs' unequal lengths (the last one runs alone), and the
    # rest (handing out jobs, sending rows back, the sweep's own process sharing the cores)
    tail = makespan(walls, 2) - sum(walls) / 2
    print(f"of the {two - one / 2:.2f} s above half of J=1: {tail:.2f} s because the runs are not "
          f"equally long, {two - one / 2 - tail:.2f} s the rest")


if __name__ == "__main__":
    main()
