"""Real-time factor of the SPIKE sample's dry run, against the NXTway-GS lap on the same machine.

Prints, best of five runs each (this machine's speed drifts from minute to minute), caches warmed
first: the real-time factor (simulated seconds per wall second of the run loop, as `aek run`
prints it) of `courses/spike_sample.aek` on the L and the R course, the same for the 2010 OUT
strategy on the balancing robot, and their ratio. Target (the SPIKE issue): at least 300x real
time; the differential-drive robot needs no 4 ms pendulum integration, so it should also beat the
NXTway-GS lap. Last, the build in use (aekrunner/native.py).

    python benchmarks/bench_spike.py
"""

from __future__ import annotations

import time
from pathlib import Path

from aekrunner import native
from aekrunner.dsl.load import load
from aekrunner.run.dryrun import dry_run

ROOT = Path(__file__).resolve().parents[1]
TARGET = 300.0


def best_factor(name: str, side: str | None, repeats: int = 5) -> tuple[float, float, str]:
    """(best real-time factor of the run loop, best whole dry run in seconds, the result)."""
    loaded = load(str(ROOT / "courses" / name))
    dry_run(loaded, side=side, seed=1, time_limit_s=2.0)  # caches warm: rasters, spot tables
    best = whole = 0.0
    result = ""
    for _ in range(repeats):
        t = time.perf_counter()
        run = dry_run(loaded, side=side, seed=1)
        took = time.perf_counter() - t
        r = run.result
        factor = r.t_end_ms / 1000.0 / r.wall_time_s
        if factor > best:
            best, whole, result = factor, took, r.result
    return best, whole, result


def main() -> None:
    rows = [("spike_sample.aek", "l"), ("spike_sample.aek", "r"), ("out_2010.aek", None)]
    factors = {}
    for name, side in rows:
        f, whole, result = best_factor(name, side)
        factors[(name, side)] = f
        label = f"{name} {side or 'out'}"
        print(f"{label:22s} {f:7.1f}x real time (whole dry run {whole * 1000:.0f} ms, {result})")
    nxt = factors[("out_2010.aek", None)]
    for side in ("l", "r"):
        f = factors[("spike_sample.aek", side)]
        verdict = "meets" if f >= TARGET else "MISSES"
        print(f"spike {side}: {f / nxt:.2f}x the NXTway-GS lap's factor; {verdict} the {TARGET:.0f}x target")
    print(f"build: {native.status()}")


if __name__ == "__main__":
    main()
