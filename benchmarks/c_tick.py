"""Time and memory of the exported C runtime, for judging it against the NXT (48 MHz ARM7, 64 KB RAM).

    python benchmarks/c_tick.py [--repeats N] [--json FILE] [STRATEGY ...]

For each strategy (default: the shipped courses/out_2010.aek and courses/in_2010.aek):

1. Time per tick. One simulated run by the C runtime (`aek run --runtime c`) records every value
   the robot's HAL returned (encoders, light, gyro, sonar, battery, clock, and the colour sensor
   for a strategy that reads it), in order. A standalone
   C harness, built with `cc -std=c99 -O2 -DAEK_USE_CONFIG` from what `aek export` writes (the
   runtime, the plan's tables, aek_config.h), feeds those values back through its aek_hal and
   calls `aek_runtime_tick` at every 2 ms instant, timed with clock_gettime(CLOCK_MONOTONIC). So
   the simulator costs nothing in the figures. It is built twice: `real` as float (the robot's
   build) and as double (the host's, which gives the recorded run bit for bit and so proves the
   replay). The replay runs --repeats times; each instant's figure is its fastest replay (what
   the code costs, without the host's interrupts), from which come the worst, 99.9th percentile
   and mean per 2 ms instant and per 4 ms (the two instants of each 4 ms added).
   Baseline, measured in the same harness: a fixed reference loop of 1000 dependent float
   multiply-adds; each time is also given as a multiple of it.
2. RAM and flash: sizeof(aek_runtime) with the fitted aek_config.h and with the host defaults,
   the tables' and the runtime's sections (`size -A` of the objects).
3. Stack: the deepest call path of aek_runtime_tick and aek_runtime_init, from gcc's
   -fstack-usage and -fcallgraph-info=su (the HAL's functions, called through pointers, are the
   harness's own, counted with their frames).

What is not measured: the NXT itself. This is an x86-64 host with an FPU and caches; the ARM7
has neither, and emulates float in software, at a cost per operation that depends on the
operation, while the number of float operations per tick is not counted here. So the host's
time is not scaled to 48 MHz; it is given with its ratio to the reference loop. Pointers are 8
bytes here and 4 on the ARM7, so the sizes are an upper bound of the robot's; the stack frames
are x86-64's (the ARM7's differ, and its soft-float helpers add frames of their own).
Takes about 10 s.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from aekrunner import plan as P
from aekrunner.common import DEFAULT_PLANT
from aekrunner.dsl.load import load
from aekrunner.export import cbuild
from aekrunner.export.bundle import bundle, sizes, write_bundle
from aekrunner.export.csource import HEADER, PLAN_SYMBOL
from aekrunner.export.sil import TASK_NAMES, CInterpreter
from aekrunner.run.dryrun import prepare_run
from aekrunner.sim.robot import SimRobot

ROOT = Path(__file__).resolve().parents[1]
COURSES = (ROOT / "courses" / "out_2010.aek", ROOT / "courses" / "in_2010.aek")
TIME_LIMIT_MS = 150_000
STREAMS = ("encoders", "light", "gyro", "sonar", "battery", "time", "color")  # the harness's order
WIDTH = {"encoders": 2, "color": 3}
FLAGS = ("-std=c99", "-O2", "-DAEK_USE_CONFIG")
REALS = {"float": (), "double": ("-DAEK_REAL_DOUBLE",)}
MAGIC = b"AEKREC1\0"
ROOTS = ("aek_runtime_tick", "aek_runtime_init")
MEMBERS = ("state", "balance", "light", "localization", "partition", "drive", "host", "stats",
           "quick_items", "quick_visits", "events")

HARNESS = r"""
/* Replays a run's recorded HAL readings into the runtime and times each tick instant. */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "aek_runtime.h"
#include "@HEADER@"

#define N_STREAMS 7
enum { S_ENCODERS, S_LIGHT, S_GYRO, S_SONAR, S_BATTERY, S_TIME, S_COLOR };
static const int WIDTH[N_STREAMS] = {2, 1, 1, 1, 1, 1, 3};

typedef struct {
    double *v;
    int64_t n;    /* rows recorded */
    int64_t next; /* the next row to read */
    int64_t past; /* reads past the end: the last row again */
} stream;

typedef struct {
    stream s[N_STREAMS];
    int pwm_left, pwm_right;
} replay;

static const double NONE[3] = {0.0, 0.0, 0.0};

static const double *row(replay *r, int k)
{
    stream *s = &r->s[k];
    if (s->next < s->n) {
        return s->v + WIDTH[k] * s->next++;
    }
    s->past++;
    return s->n > 0 ? s->v + WIDTH[k] * (s->n - 1) : NONE;
}

/* the HAL: each reading is the next recorded one */
static void hal_encoders(void *ctx, real *left, real *right)
{
    const double *v = row(ctx, S_ENCODERS);
    *left = (real)v[0];
    *right = (real)v[1];
}
static real hal_light(void *ctx) { return (real)row(ctx, S_LIGHT)[0]; }
static real hal_gyro(void *ctx) { return (real)row(ctx, S_GYRO)[0]; }
static real hal_sonar(void *ctx)
{
    replay *r = ctx;
    return r->s[S_SONAR].n > 0 ? (real)row(r, S_SONAR)[0] : (real)HUGE_VAL;
}
static real hal_battery(void *ctx) { return (real)row(ctx, S_BATTERY)[0]; }
static int32_t hal_time(void *ctx) { return (int32_t)row(ctx, S_TIME)[0]; }
static void hal_set_pwm(void *ctx, int left, int right)
{
    replay *r = ctx;
    r->pwm_left = left;
    r->pwm_right = right;
}
static void hal_advance(void *ctx, int32_t dt_ms) { (void)ctx; (void)dt_ms; }
static void hal_color_rgb(void *ctx, real *red, real *green, real *blue)
{
    const double *v = row(ctx, S_COLOR);
    *red = (real)v[0];
    *green = (real)v[1];
    *blue = (real)v[2];
}

static int64_t now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}
static int64_t hal_clock(void *ctx) { (void)ctx; return now_ns(); }

/* the baseline: 1000 dependent float multiply-adds, whatever `real` is */
static volatile float ref_in[2] = {1.0001f, 0.25f};
static volatile float ref_out;
static void reference_loop(void)
{
    float a = ref_in[0], b = ref_in[1], acc = 0.0f;
    int i;
    for (i = 0; i < 1000; i++) {
        acc = acc * a + b;
    }
    ref_out = acc;
}

static int cmp64(const void *a, const void *b)
{
    int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

static aek_runtime RT;

int main(int argc, char **argv)
{
    static replay rp;
    aek_hal hal;
    aek_event ev;
    FILE *f;
    char magic[8];
    int64_t instants, k, *ns, events = 0, ref[2001], overhead = INT64_MAX;
    int32_t *current;
    int repeats, rep, i, id, ran = 0, rc;
    const aek_task_stats *st;
    double x, y, heading;
    if (argc != 8) {
        fprintf(stderr, "usage: harness INPUTS OUT INSTANTS REPEATS X Y HEADING\n");
        return 2;
    }
    instants = atoll(argv[3]);
    repeats = atoi(argv[4]);
    x = atof(argv[5]);
    y = atof(argv[6]);
    heading = atof(argv[7]);
    f = fopen(argv[1], "rb");
    if (f == NULL || fread(magic, 1, 8, f) != 8 || memcmp(magic, "AEKREC1", 8) != 0) {
        fprintf(stderr, "harness: %s is not a recording\n", argv[1]);
        return 2;
    }
    for (i = 0; i < N_STREAMS; i++) {
        if (fread(&rp.s[i].n, sizeof(int64_t), 1, f) != 1) {
            return 2;
        }
    }
    for (i = 0; i < N_STREAMS; i++) {
        size_t n = (size_t)(rp.s[i].n * WIDTH[i]);
        rp.s[i].v = malloc((n ? n : 1) * sizeof(double));
        if (rp.s[i].v == NULL || fread(rp.s[i].v, sizeof(double), n, f) != n) {
            return 2;
        }
    }
    fclose(f);
    ns = malloc((size_t)(repeats * instants) * sizeof(int64_t));
    current = malloc((size_t)instants * sizeof(int32_t));
    if (ns == NULL || current == NULL) {
        return 2;
    }
    hal.ctx = &rp;
    hal.encoders = hal_encoders;
    hal.light_raw = hal_light;
    hal.gyro_raw = hal_gyro;
    hal.sonar_mm = hal_sonar;
    hal.battery_mv = hal_battery;
    hal.time_ms = hal_time;
    hal.set_pwm = hal_set_pwm;
    hal.advance = hal_advance;
    hal.color_rgb = hal_color_rgb;

    for (i = 0; i < 100000; i++) { /* the clock's own cost, in every figure below */
        int64_t t0 = now_ns(), t1 = now_ns();
        if (t1 - t0 < overhead) {
            overhead = t1 - t0;
        }
    }
    for (i = 0; i < 2001; i++) {
        int64_t t0 = now_ns();
        reference_loop();
        ref[i] = now_ns() - t0;
    }
    qsort(ref, 2001, sizeof(int64_t), cmp64);

    /* the replays, then one more with the runtime's own clock on each task (not in the figures) */
    for (rep = 0; rep <= repeats; rep++) {
        for (i = 0; i < N_STREAMS; i++) {
            rp.s[i].next = 0;
            rp.s[i].past = 0;
        }
        rc = aek_runtime_init_at(&RT, &@PLAN@, &hal, (real)x, (real)y, (real)heading, @LIMIT@);
        if (rc != 0) {
            fprintf(stderr, "harness: aek_runtime_init refused the plan (%d)\n", rc);
            return 3;
        }
        if (rep == repeats) {
            aek_runtime_set_clock(&RT, hal_clock, NULL);
        }
        for (k = 0; k < instants; k++) {
            int32_t now = RT.start_ms + (int32_t)k * RT.tick_ms;
            int64_t t0, t1;
            if (aek_runtime_result(&RT) != AEK_RESULT_NONE) {
                break;
            }
            t0 = now_ns();
            aek_runtime_tick(&RT, now);
            t1 = now_ns();
            if (rep < repeats) {
                ns[rep * instants + k] = t1 - t0;
                current[k] = aek_runtime_current(&RT);
            }
            while (aek_runtime_event_pop(&RT, &ev)) {
                events++;
            }
        }
        if (rep < repeats) {
            ran = (int)k;
        }
        for (; k < instants && rep < repeats; k++) {
            ns[rep * instants + k] = -1;
        }
        if (rep == repeats) {
            break;
        }
        if (aek_runtime_result(&RT) == AEK_RESULT_NONE && instants * RT.tick_ms >= @LIMIT@) {
            aek_runtime_time_out(&RT);
        }
        aek_runtime_shutdown(&RT);
        while (aek_runtime_event_pop(&RT, &ev)) {
            events++;
        }
    }

    printf("sizeof_runtime %lu\n", (unsigned long)sizeof(aek_runtime));
    printf("sizeof_plan %lu\n", (unsigned long)sizeof(aek_plan));
@MEMBERS@
    printf("tick_ms %ld\n", (long)RT.tick_ms);
    printf("instants_run %d\n", ran);
    printf("clock_overhead_ns %lld\n", (long long)overhead);
    printf("reference_ns %lld %lld\n", (long long)ref[0], (long long)ref[1000]);
    printf("result %d %d\n", RT.result, RT.reason);
    printf("pose %.17g %.17g %.17g\n", (double)RT.state.x, (double)RT.state.y,
           (double)RT.state.heading);
    printf("events %lld lost %ld\n", (long long)events, (long)RT.events_lost);
    for (i = 0; i < N_STREAMS; i++) { /* as the last replay read them */
        printf("stream %d %lld %lld %lld\n", i, (long long)rp.s[i].n, (long long)rp.s[i].next,
               (long long)rp.s[i].past);
    }
    for (i = 0; (st = aek_runtime_task_stats(&RT, i, &id)) != NULL; i++) {
        printf("task %d %d %ld %lld %lld\n", id, st->period_ms, (long)st->calls,
               (long long)st->total_ns, (long long)st->max_ns);
    }
    f = fopen(argv[2], "wb");
    if (f == NULL || fwrite(ns, sizeof(int64_t), (size_t)(repeats * instants), f)
                     != (size_t)(repeats * instants)
        || fwrite(current, sizeof(int32_t), (size_t)instants, f) != (size_t)instants) {
        fprintf(stderr, "harness: cannot write %s\n", argv[2]);
        return 2;
    }
    fclose(f);
    return 0;
}
"""

SIZES = r"""
#include <stdio.h>
#include "aek_runtime.h"
int main(void)
{
    printf("%lu\n", (unsigned long)sizeof(aek_runtime));
    return 0;
}
"""


class Fail(Exception):
    """The benchmark cannot go on: the message says why."""


# ---- 1. the recorded run ------------------------------------------------------------------------
class Recorder:
    """A robot that passes every call to the simulated one and keeps what each reading returned."""

    def __init__(self, robot: SimRobot) -> None:
        self.robot = robot
        self.values: dict[str, list[float]] = {name: [] for name in STREAMS}

    def encoders(self) -> tuple[float, float]:
        left, right = self.robot.encoders()
        self.values["encoders"] += (float(left), float(right))
        return left, right

    def _keep(self, name: str, value: Any) -> Any:
        self.values[name].append(float(value))
        return value

    def light_raw(self) -> float:
        return self._keep("light", self.robot.light_raw())

    def gyro_raw(self) -> float:
        return self._keep("gyro", self.robot.gyro_raw())

    def sonar_mm(self) -> float:
        return self._keep("sonar", self.robot.sonar_mm())

    def battery_mv(self) -> float:
        return self._keep("battery", self.robot.battery_mv())

    def time_ms(self) -> int:
        return self._keep("time", self.robot.time_ms())

    def color_rgb(self) -> tuple[float, float, float]:
        r, g, b = self.robot.color_rgb()
        self.values["color"] += (float(r), float(g), float(b))
        return r, g, b

    def set_pwm(self, left: int, right: int) -> None:
        self.robot.set_pwm(left, right)

    def advance(self, dt_ms: int) -> None:
        self.robot.advance(dt_ms)


@dataclass
class Recording:
    path: Path
    plan: P.Plan
    side: str
    start: tuple[float, float, float]
    values: dict[str, list[float]]
    result: str
    reason: str
    t_end_ms: int
    pose: tuple[float, float, float]
    wall_s: float

    def rows(self, name: str) -> int:
        return len(self.values[name]) // WIDTH.get(name, 1)


def record(path: Path) -> Recording:
    loaded = load(str(path))
    if not loaded.ok:
        raise Fail(f"{path}: the strategy has errors; `aek check {path}` shows them")
    plan, cmap, side = prepare_run(loaded)
    sim = SimRobot(cmap, side, seed=1, real=DEFAULT_PLANT)
    rec = Recorder(sim)
    s = cmap.line_of(side).start
    start = (s.x_mm, s.y_mm, s.heading_deg)
    t = time.perf_counter()
    interp = CInterpreter(plan, rec, start_pose=start, time_limit_ms=TIME_LIMIT_MS,
                          monitor=sim.monitor, timing=False)
    result = interp.run()
    st = interp.state
    return Recording(path, plan, side, start, rec.values, result.result, result.reason,
                     result.t_end_ms, (st.x, st.y, st.heading), time.perf_counter() - t)


def write_inputs(rec: Recording, out: Path) -> None:
    with out.open("wb") as f:
        f.write(MAGIC)
        f.write(struct.pack(f"={len(STREAMS)}q", *(rec.rows(name) for name in STREAMS)))
        for name in STREAMS:
            np.asarray(rec.values[name], dtype="=f8").tofile(f)


# ---- the builds ---------------------------------------------------------------------------------
def run(cmd: list[str], what: str) -> str:
    try:
        done = subprocess.run(cmd, capture_output=True, text=True)
    except OSError as exc:
        raise Fail(f"{what}: {cmd[0]} cannot be run ({exc.strerror or exc})") from None
    if done.returncode != 0:
        raise Fail(f"{what} failed:\n{' '.join(cmd)}\n{done.stdout}{done.stderr}")
    return done.stdout


def supports(cc: str, flag: str, folder: Path) -> bool:
    src = folder / "probe.c"
    src.write_text("int probe(void) { return 0; }\n")
    done = subprocess.run([cc, flag, "-c", str(src), "-o", str(folder / "probe.o")],
                          capture_output=True, cwd=folder)
    return done.returncode == 0


@dataclass
class Build:
    real: str
    folder: Path
    runtime_objs: list[Path]
    strategy_obj: Path
    harness_obj: Path
    exe: Path


def build(cc: str, export: Path, folder: Path, real: str, stack_flags: tuple[str, ...],
          pool: ThreadPoolExecutor) -> Build:
    folder.mkdir(parents=True)
    includes = ("-I", str(export / "strategy"), "-I", str(export / "runtime"))
    flags = (*FLAGS, *REALS[real], *stack_flags, *includes)
    sources = sorted((export / "runtime").glob("*.c")) + [export / "strategy" / "aek_strategy.c",
                                                           folder / "harness.c"]
    (folder / "harness.c").write_text(harness_source(), encoding="utf-8")
    objs = [folder / (src.stem + ".o") for src in sources]
    jobs = [pool.submit(run, [cc, *flags, "-c", str(src), "-o", str(obj)], f"compiling {src.name}")
            for src, obj in zip(sources, objs)]
    for job in jobs:
        job.result()
    exe = folder / "harness"
    run([cc, "-o", str(exe), *map(str, objs), "-lm"], "linking the harness")
    return Build(real, folder, objs[:-2], objs[-2], objs[-1], exe)


def harness_source() -> str:
    members = "\n".join(f'    printf("member {m} %lu\\n", (unsigned long)sizeof RT.{m});' for m in MEMBERS)
    return (HARNESS.replace("@HEADER@", HEADER).replace("@PLAN@", PLAN_SYMBOL)
            .replace("@LIMIT@", str(TIME_LIMIT_MS)).replace("@MEMBERS@", members))


def host_default_sizeof(cc: str, folder: Path, real: str) -> int:
    """sizeof(aek_runtime) with the runtime headers' own maxima (no aek_config.h)."""
    folder.mkdir(parents=True, exist_ok=True)
    src, exe = folder / "sizes.c", folder / f"sizes_{real}"
    src.write_text(SIZES, encoding="utf-8")
    run([cc, "-std=c99", *REALS[real], "-I", str(cbuild.RUNTIME_DIR), str(src), "-o", str(exe)],
        "building the sizeof probe")
    return int(run([str(exe)], "the sizeof probe"))


# ---- 2. sections --------------------------------------------------------------------------------
def sections(objs: Iterable[Path]) -> dict[str, int] | None:
    """Bytes of code, read-only data and writable data of the objects (`size -A`), or None
    without binutils' size."""
    tool = shutil.which("size")
    if tool is None:
        return None
    out = {"text": 0, "rodata": 0, "data": 0}
    for obj in objs:
        for line in run([tool, "-A", str(obj)], "size").splitlines():
            parts = line.split()
            if len(parts) < 2 or not parts[1].isdigit():
                continue
            name, n = parts[0], int(parts[1])
            if name.startswith(".text"):
                out["text"] += n
            elif name.startswith((".rodata", ".data.rel.ro")):
                out["rodata"] += n  # const tables (with pointers, a PIE build puts them in .data.rel.ro)
            elif name.startswith((".data", ".bss", ".sdata", ".sbss")):
                out["data"] += n
    return out


# ---- 3. stack -----------------------------------------------------------------------------------
NODE = re.compile(r'node: \{ title: "([^"]*)" label: "([^"]*)"')
EDGE = re.compile(r'edge: \{ sourcename: "([^"]*)" targetname: "([^"]*)"')
FRAME = re.compile(r"(\d+) bytes \(([a-z,]+)\)")
INDIRECT = "__indirect_call"


@dataclass
class CallGraph:
    frames: dict[str, int] = field(default_factory=dict)
    kinds: dict[str, str] = field(default_factory=dict)
    calls: dict[str, set[str]] = field(default_factory=dict)

    @classmethod
    def read(cls, files: Iterable[Path]) -> CallGraph:
        g = cls()
        for path in files:
            for line in path.read_text(encoding="utf-8", errors="replace").splitlines():
                if m := NODE.match(line):
                    if f := FRAME.search(m.group(2)):
                        g.frames[m.group(1)] = int(f.group(1))
                        g.kinds[m.group(1)] = f.group(2)
                elif m := EDGE.match(line):
                    g.calls.setdefault(m.group(1), set()).add(m.group(2))
        return g

    def deepest(self, root: str, indirect: list[str]) -> tuple[int, list[str], set[str], set[str]]:
        """The deepest path from `root`: its bytes, the functions on it, the callees without a
        frame figure (the C library's), the frames that are not static (dynamic, bounded)."""
        memo: dict[str, tuple[int, list[str]]] = {}
        unknown: set[str] = set()
        on_path: set[str] = set()

        def walk(fn: str) -> tuple[int, list[str]]:
            if fn in memo:
                return memo[fn]
            if fn in on_path:
                raise Fail(f"the call graph has a cycle through {short(fn)}: no bound")
            targets = indirect if fn == INDIRECT else sorted(self.calls.get(fn, ()))
            if fn != INDIRECT and fn not in self.frames:
                unknown.add(fn)
                return 0, [fn]
            on_path.add(fn)
            best: tuple[int, list[str]] = (0, [])
            for t in targets:
                best = max(best, walk(t), key=lambda b: b[0])
            on_path.discard(fn)
            memo[fn] = (self.frames.get(fn, 0) + best[0], [fn, *best[1]])
            return memo[fn]

        total, path = walk(root)
        odd = {short(f) + f" ({self.kinds[f]})" for f in memo if self.kinds.get(f, "static") != "static"}
        return total, path, unknown, odd


def short(title: str) -> str:
    return title.rsplit(":", 1)[-1] if title != INDIRECT else "(HAL call)"


def stack(b: Build, mode: str) -> dict[str, Any]:
    """Worst-case stack depth of the roots, by `mode`: "callgraph" (gcc's .ci), "frames"
    (the largest frames of .su only) or "none"."""
    if mode == "none":
        return {"method": "not measured: the compiler has no -fstack-usage"}
    if mode == "frames":
        frames = []
        for su in b.folder.glob("*.su"):
            if su.stem == "harness":
                continue
            for line in su.read_text(encoding="utf-8").splitlines():
                parts = line.split("\t")
                if len(parts) >= 2 and parts[1].isdigit():
                    frames.append((int(parts[1]), parts[0].rsplit(":", 1)[-1]))
        frames.sort(reverse=True)
        return {"method": "no -fcallgraph-info: the largest frames only (the depth is at most the "
                          "sum of all frames on a path, not computed)",
                "largest_frames": [{"function": n, "bytes": s} for s, n in frames[:5]]}
    g = CallGraph.read(b.folder.glob("*.ci"))
    hal = [t for t in g.frames if short(t).startswith("hal_")]
    out: dict[str, Any] = {"method": "deepest call path, gcc -fstack-usage -fcallgraph-info=su",
                           "hal_frame_max": max((g.frames[t] for t in hal), default=0)}
    for root in ROOTS:
        if root not in g.frames:
            out[root] = None
            continue
        total, path, unknown, odd = g.deepest(root, hal)
        out[root] = {"bytes": total, "path": [short(f) for f in path],
                     "not_counted": sorted(short(u) for u in unknown), "not_static": sorted(odd)}
    return out


# ---- the figures --------------------------------------------------------------------------------
def parse_harness(text: str) -> dict[str, Any]:
    out: dict[str, Any] = {"members": {}, "streams": {}, "tasks": []}
    for line in text.splitlines():
        key, *rest = line.split()
        if key == "member":
            out["members"][rest[0]] = int(rest[1])
        elif key == "stream":
            n, used, past = map(int, rest[1:])
            out["streams"][STREAMS[int(rest[0])]] = {"recorded": n, "read": used, "past_end": past}
        elif key == "task":
            ident, period, calls, total, worst = map(int, rest)
            out["tasks"].append({"task": TASK_NAMES[ident], "period_ms": period, "calls": calls,
                                 "mean_us": total / calls / 1e3 if calls else 0.0,
                                 "max_us": worst / 1e3})
        elif key == "pose":
            out["pose"] = tuple(map(float, rest))
        elif key == "reference_ns":
            out["reference_ns"] = {"min": int(rest[0]), "median": int(rest[1])}
        elif key == "result":
            out["result"], out["reason"] = int(rest[0]), int(rest[1])
        elif key == "events":
            out["events"], out["events_lost"] = int(rest[0]), int(rest[2])
        else:
            out[key] = int(rest[0])
    return out


def figures(us: np.ndarray, ref_us: float) -> dict[str, float]:
    return {"worst_us": float(us.max()), "p999_us": float(np.percentile(us, 99.9)),
            "mean_us": float(us.mean()), "worst_ref": float(us.max()) / ref_us,
            "p999_ref": float(np.percentile(us, 99.9)) / ref_us, "mean_ref": float(us.mean()) / ref_us}


RESULT_CODES = {"finished": 1, "aborted": 2, "timed_out": 3, "error": 4}


def replay(rec: Recording, b: Build, inputs: Path, repeats: int) -> dict[str, Any]:
    instants = rec.t_end_ms // 2
    out_file = b.folder / "times.bin"
    text = run([str(b.exe), str(inputs), str(out_file), str(instants), str(repeats),
                *map(repr, rec.start)], f"the {b.real} harness")
    h = parse_harness(text)
    if h["tick_ms"] != 2:
        raise Fail(f"the runtime's tick is {h['tick_ms']} ms, the benchmark assumes 2 ms")
    raw = np.fromfile(out_file, dtype="=i8", count=repeats * instants).reshape(repeats, instants)
    current = np.fromfile(out_file, dtype="=i4", offset=raw.nbytes, count=instants)
    ran = h["instants_run"]
    raw, current = raw[:, :ran], current[:ran]
    best = raw.min(axis=0) / 1e3  # µs, each instant's fastest replay
    pairs = best[: ran // 2 * 2].reshape(-1, 2).sum(axis=1)
    ref_us = h["reference_ns"]["min"] / 1e3
    worst = int(best.argmax())
    worst4 = int(pairs.argmax()) * 2
    later4 = int(pairs[1:].argmax() + 1) * 2 if len(pairs) > 1 else 0  # after the first 4 ms
    items = rec.plan.items

    def block(k: int) -> str | None:
        i = int(current[k])
        return getattr(items[i], "name", None) if 0 <= i < len(items) else None

    streams = h["streams"]
    exact_inputs = all(s["read"] == s["recorded"] and s["past_end"] == 0 for s in streams.values())
    same_end = ran == instants and (rec.result not in RESULT_CODES
                                    or h["result"] == RESULT_CODES[rec.result])
    same_pose = tuple(h["pose"]) == tuple(rec.pose)
    apart_mm = math.dist(h["pose"][:2], rec.pose[:2])
    return {
        "instants": ran, "instants_recorded": instants, "repeats": repeats,
        "reference_loop_us": ref_us, "reference_loop_median_us": h["reference_ns"]["median"] / 1e3,
        "clock_overhead_us": h["clock_overhead_ns"] / 1e3,
        "per_instant": figures(best, ref_us), "per_4ms": figures(pairs, ref_us),
        "raw_worst_us": float(raw.max() / 1e3),
        "worst_instant": {"t_ms": worst * 2, "block": block(worst)},
        "worst_4ms": {"t_ms": worst4 * 2, "block": block(worst4), "us": float(pairs[worst4 // 2])},
        "worst_4ms_after_start": {"t_ms": later4 * 2, "block": block(later4),
                                  "us": float(pairs[later4 // 2])},
        "cpu_share_4ms": float(pairs.mean()) / 4000.0,
        "replay": {"exact": exact_inputs and same_end, "same_pose": same_pose, "end_apart_mm": apart_mm,
                   "streams": streams},
        "tasks": h["tasks"], "events": h["events"], "events_lost": h["events_lost"],
        "sizeof_runtime": h["sizeof_runtime"], "sizeof_plan": h["sizeof_plan"],
        "members": h["members"],
    }


def measure(rec: Recording, cc: str, stack_mode: str, work: Path, repeats: int,
            pool: ThreadPoolExecutor) -> dict[str, Any]:
    export = work / "export"
    write_bundle(export, bundle(rec.plan, origin=rec.path.name))
    inputs = work / "inputs.bin"
    write_inputs(rec, inputs)
    stack_flags = {"callgraph": ("-fstack-usage", "-fcallgraph-info=su"),
                   "frames": ("-fstack-usage",), "none": ()}[stack_mode]
    out: dict[str, Any] = {
        "strategy": str(rec.path.relative_to(ROOT) if rec.path.is_relative_to(ROOT) else rec.path),
        "side": rec.side, "recorded": {"result": rec.result, "reason": rec.reason,
                                       "simulated_s": rec.t_end_ms / 1000, "wall_s": rec.wall_s,
                                       "readings": {n: rec.rows(n) for n in STREAMS}},
        "config": sizes(rec.plan)}
    for real in REALS:
        b = build(cc, export, work / real, real, stack_flags, pool)
        fig = replay(rec, b, inputs, repeats)
        fig["sizeof_runtime_host_defaults"] = host_default_sizeof(cc, work / "defaults", real)
        fig["runtime_sections"] = sections(b.runtime_objs)
        fig["table_sections"] = sections([b.strategy_obj])
        fig["stack"] = stack(b, stack_mode)
        out[real] = fig
    return out


# ---- the report ---------------------------------------------------------------------------------
def show(r: dict[str, Any]) -> None:
    rec, f, d = r["recorded"], r["float"], r["double"]
    both = (f, d)
    print(f"\n== {r['strategy']} ({r['side'].upper()}): {rec['simulated_s']:.1f} s simulated, "
          f"{rec['result']} ({rec['reason']}); {f['instants']} tick instants of 2 ms, "
          f"each timed as its fastest of {f['repeats']} replays")

    def row(label: str, *cells: str) -> None:
        print(f"  {label:<30}{cells[0]:>26}{cells[1]:>26}")

    def replayed(x: dict[str, Any]) -> str:
        rp = x["replay"]
        if not rp["exact"]:
            past = sum(s["past_end"] for s in rp["streams"].values())
            return f"diverged, {past} repeated"
        if rp["same_pose"]:
            return "exact, pose bit for bit"
        return f"in step, ends {rp['end_apart_mm']:.2g} mm apart"

    row("", "float (robot build)", "double (host build)")
    row("replay of the readings", *(replayed(x) for x in both))
    row("reference loop (baseline)", *(f"{x['reference_loop_us']:.2f} µs" for x in both))
    for span, key in (("2 ms instant", "per_instant"), ("4 ms", "per_4ms")):
        for label, k in (("worst", "worst"), ("99.9th pct", "p999"), ("mean", "mean")):
            row(f"per {span}: {label}",
                *(f"{x[key][k + '_us']:.3f} µs = {x[key][k + '_ref']:.3f} ref" for x in both))
    row("CPU share (mean per 4 ms)", *(f"{x['cpu_share_4ms']:.4%}" for x in both))
    row("worst 4 ms after the start", *(f"{x['worst_4ms_after_start']['us']:.3f} µs at "
                                        f"{x['worst_4ms_after_start']['t_ms'] / 1000:.3f} s"
                                        for x in both))
    row("worst of any replay (raw)", *(f"{x['raw_worst_us']:.2f} µs" for x in both))
    row("sizeof(aek_runtime), fitted", *(f"{x['sizeof_runtime']:,} B" for x in both))
    row("  with the host defaults", *(f"{x['sizeof_runtime_host_defaults']:,} B" for x in both))
    if f["table_sections"] is not None:
        row("tables (strategy object)", *(f"{x['table_sections']['rodata']:,} B const"
                                          + (f" + {x['table_sections']['data']} B rw"
                                             if x["table_sections"]["data"] else "") for x in both))
        row("runtime code (.text)", *(f"{x['runtime_sections']['text']:,} B" for x in both))
        row("runtime const / writable data", *(f"{x['runtime_sections']['rodata']:,} B / "
                                               f"{x['runtime_sections']['data']} B" for x in both))
    for root in ROOTS:
        cells = []
        for x in both:
            st = x["stack"].get(root)
            cells.append(f"{st['bytes']:,} B" if isinstance(st, dict) else "n/a")
        row(f"stack: {root}", *cells)
    w0, w1 = f["worst_4ms"], f["worst_4ms_after_start"]
    print(f"  float: worst 4 ms at {w0['t_ms'] / 1000:.3f} s (block {w0['block'] or '-'}), after "
          f"the start at {w1['t_ms'] / 1000:.3f} s (block {w1['block'] or '-'})")
    print("  float, mean per task run (one more replay, the runtime's own task clock): "
          + ", ".join(f"{t['task']} {t['mean_us']:.3f} µs" for t in f["tasks"]))
    big = sorted(f["members"].items(), key=lambda kv: -kv[1])[:4]
    print("  float, aek_runtime's largest members: " + ", ".join(f"{k} {v:,} B" for k, v in big))
    st = f["stack"].get(ROOTS[0])
    if isinstance(st, dict):
        print(f"  float, deepest path of the tick: {' > '.join(st['path'])}")
        extra = sorted(set(st["not_counted"]) | set(st["not_static"]))
        if extra:
            print(f"    calls below it without a frame figure (C library, not counted): "
                  f"{', '.join(extra)}")
    elif "method" in f["stack"]:
        print(f"  stack: {f['stack']['method']}")


def notes(results: list[dict[str, Any]]) -> None:
    diverged = [r["strategy"] for r in results for real in REALS if not r[real]["replay"]["exact"]]
    f0 = results[0]["float"]
    hal = f0["stack"].get("hal_frame_max", 0)
    print(f"""
Notes:
  Times are this host's, of aek_runtime_tick alone, the clock's own cost
  ({f0['clock_overhead_us']:.3f} µs) included. Each instant's figure is its fastest replay, which
  leaves out the host's interrupts (the raw worst shows them), with warm caches. "ref" = the
  reference loop, 1000 dependent float multiply-adds in the same harness.
  Not measured: the NXT. Its ARM7 has no FPU (float is emulated in software, tens of cycles per
  operation) and no cache, and the number of float operations per tick is not counted here, so
  the host's time is not scaled to 48 MHz; judge by the ratio to the reference loop.
  Sizes are x86-64 (8-byte pointers; the ARM7's are 4), an upper bound of the robot's. The
  stack is the deepest path of the static call graph (it may be no path a run takes), in x86-64
  frames; the HAL's functions, called through pointers, count as the harness's own (at most
  {hal} B); the C library's (libm; on the ARM7 also the soft-float helpers) are not counted.""")
    if diverged:
        print("  A replay that diverged did not read the recorded values in step with the recorded "
              "run (the\n  float build rounds otherwise and may take other branches): it read them "
              "in order all the same,\n  a read past the end repeating the last value, and the "
              "times stay valid. Diverged: " + ", ".join(sorted(set(diverged))))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("strategies", nargs="*", type=Path, default=list(COURSES), metavar="STRATEGY")
    ap.add_argument("--repeats", type=int, default=10, help="replays per build (default: 10)")
    ap.add_argument("--json", type=Path, metavar="FILE", help="also write the figures to FILE")
    args = ap.parse_args(argv)
    if args.repeats < 1:
        ap.error("--repeats must be at least 1")
    try:
        cc = cbuild.compiler()
    except cbuild.NoCompiler as exc:
        print(f"c_tick: {exc}", file=sys.stderr)
        return 2
    version = run([cc, "--version"], "the compiler").splitlines()[0]
    wall = time.perf_counter()
    results = []
    try:
        with tempfile.TemporaryDirectory(prefix="aek-c-tick-") as tmp, \
                ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as pool:
            folder = Path(tmp)
            if supports(cc, "-fcallgraph-info=su", folder):
                stack_mode = "callgraph"
            else:
                stack_mode = "frames" if supports(cc, "-fstack-usage", folder) else "none"
            cpu = next((line.split(":", 1)[1].strip() for line in
                        Path("/proc/cpuinfo").read_text().splitlines() if line.startswith("model name")),
                       "unknown") if Path("/proc/cpuinfo").is_file() else "unknown"
            print(f"host: {cpu}, {os.cpu_count()} cores; compiler: {version}; "
                  f"flags {' '.join(FLAGS)}")
            if stack_mode != "callgraph":
                print(f"note: {cc} has no -fcallgraph-info (gcc >= 10): the stack figures are "
                      + ("the largest frames only" if stack_mode == "frames" else "not measured"))
            for k, path in enumerate(args.strategies):
                rec = record(path.resolve())
                result = measure(rec, cc, stack_mode, folder / f"s{k}", args.repeats, pool)
                results.append(result)
                show(result)
    except Fail as exc:
        print(f"c_tick: {exc}", file=sys.stderr)
        return 1
    notes(results)
    print(f"\n(took {time.perf_counter() - wall:.1f} s)")
    if args.json is not None:
        doc = {"host": {"cpu": cpu, "cores": os.cpu_count(), "compiler": version,
                        "flags": list(FLAGS), "stack_method": stack_mode},
               "strategies": results}
        args.json.write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
