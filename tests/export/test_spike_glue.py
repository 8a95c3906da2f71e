"""The SPIKE-RT application that `aek export` writes (aekrunner/export/c/spike/).

The tests need no SPIKE-RT: the glue is built against stub headers that declare exactly what it
uses from SPIKE-RT, with SPIKE-RT's own types and signatures (spike-rt/spike-rt:
asp3/include/kernel.h and t_stddef.h for the kernel, drivers/include/spike/pup/motor.h,
colorsensor.h, ultrasonicsensor.h, drivers/include/spike/hub/imu.h, battery.h and
drivers/spike/pup_device.h for the hub, Pybricks' pbio headers for the port and error types). It is
built with the exported folder's runtime and plan (`-DAEK_USE_CONFIG`, `real` as float), strict,
and linked with a small stand-in for the kernel and the hub: a 1 ms clock, the tasks and the
cyclic notification of app.cfg (the tick task activated every period app.cfg gives), and a simple
robot whose wheels turn with the motors' power. The run must read each sensor on its task's
period, read the colour sensor's RGB for a plan that reads colours, keep every motor command
within -100 .. 100, and stop the cyclic notification and brake both motors once the plan ends;
app.cfg must create the tasks the C defines, and Makefile.inc must build every runtime source.
No C compiler is a failure here, not a skip.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from c_helpers import STRICT, code_only, require_compiler

from aekrunner.export.bundle import PACKAGE_C
from aekrunner.export.cbuild import RUNTIME_DIR

ROOT = Path(__file__).resolve().parents[2]
GLUE = PACKAGE_C / "spike"
C99 = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic")
SHIPPED = ["Makefile.inc", "README.md", "aek_spike.c", "aek_spike.h", "app.cfg"]

# A strategy that ends on its own after 2 s, and reads colours (a `color blue` end).
SHORT = """\
strategy "SPIKE short"
course lr_practice l

profile robot extends spike_rehacks { }

light {
  white 94
  black 6
}

section main {
  block "go" straight {
    speed 30
    until {
      color blue for 3 -> finish
      time 2 s -> finish
    }
  }
}
"""

# ---- SPIKE-RT, as far as the glue uses it ---------------------------------------------------------

STUBS = {
    "kernel.h": """\
/* asp3/include/kernel.h, with t_stddef.h's types: what aek_spike.c and aek_spike.h use */
#ifndef TOPPERS_KERNEL_H
#define TOPPERS_KERNEL_H
#include <stdint.h>
typedef signed int int_t;
typedef unsigned int uint_t;
typedef int_t ER;
typedef int_t ID;
typedef uint32_t RELTIM;
typedef uint64_t SYSTIM;
typedef intptr_t EXINF;
#define E_OK 0
#define E_OBJ (-41)
#define E_QOVR (-43)
#define TMIN_TPRI 1
#define TMAX_TPRI 16
extern ER act_tsk(ID tskid);
extern ER dly_tsk(RELTIM dlytim);
extern ER ext_tsk(void);
extern ER get_tim(SYSTIM *p_systim);
extern ER sta_cyc(ID cycid);
extern ER stp_cyc(ID cycid);
#endif
""",
    "pbio/port.h": """\
/* Pybricks lib/pbio/include/pbio/port.h */
#ifndef _PBIO_PORT_H_
#define _PBIO_PORT_H_
#include <stdbool.h>
#include <stdint.h>
typedef enum {
    PBIO_PORT_ID_A = 'A', PBIO_PORT_ID_B = 'B', PBIO_PORT_ID_C = 'C',
    PBIO_PORT_ID_D = 'D', PBIO_PORT_ID_E = 'E', PBIO_PORT_ID_F = 'F',
} pbio_port_id_t;
#endif
""",
    "pbio/error.h": """\
/* Pybricks lib/pbio/include/pbio/error.h (the codes the glue names, and a few more) */
#ifndef _PBIO_ERROR_H_
#define _PBIO_ERROR_H_
typedef enum {
    PBIO_SUCCESS, PBIO_ERROR_FAILED, PBIO_ERROR_INVALID_ARG, PBIO_ERROR_INVALID_PORT,
    PBIO_ERROR_IO, PBIO_ERROR_BUSY, PBIO_ERROR_NO_DEV, PBIO_ERROR_NOT_IMPLEMENTED,
    PBIO_ERROR_NOT_SUPPORTED, PBIO_ERROR_AGAIN,
} pbio_error_t;
#endif
""",
    "pbio/servo.h": """\
/* Pybricks lib/pbio/include/pbio/servo.h: the servo is opaque to the glue */
#ifndef _PBIO_SERVO_H_
#define _PBIO_SERVO_H_
#include <pbio/error.h>
#include <pbio/port.h>
typedef enum { PBIO_DIRECTION_CLOCKWISE, PBIO_DIRECTION_COUNTERCLOCKWISE } pbio_direction_t;
typedef struct _pbio_servo_t pbio_servo_t;
#endif
""",
    "pbio/color.h": """\
/* Pybricks lib/pbio/include/pbio/color.h */
#ifndef _PBIO_COLOR_H_
#define _PBIO_COLOR_H_
#include <stdint.h>
typedef struct { uint16_t h; uint8_t s; uint8_t v; } pbio_color_hsv_t;
#endif
""",
    "spike/pup_device.h": """\
/* drivers/spike/pup_device.h */
#ifndef __PUP_DEVICE_H__
#define __PUP_DEVICE_H__
#include <stdint.h>
#include <pbio/color.h>
#include <pbio/error.h>
#include <pbio/port.h>
typedef struct _pup_device_t pup_device_t;
#endif
""",
    "spike/pup/motor.h": """\
/* drivers/include/spike/pup/motor.h */
#ifndef _PUP_MOTOR_H_
#define _PUP_MOTOR_H_
#include <pbio/port.h>
#include <pbio/servo.h>
typedef pbio_servo_t pup_motor_t;
typedef enum {
  PUP_DIRECTION_CLOCKWISE        = PBIO_DIRECTION_CLOCKWISE,
  PUP_DIRECTION_COUNTERCLOCKWISE = PBIO_DIRECTION_COUNTERCLOCKWISE,
} pup_direction_t;
pup_motor_t *pup_motor_get_device(pbio_port_id_t port);
pbio_error_t pup_motor_setup(pup_motor_t *motor, pup_direction_t positive_direction, bool reset_count);
int32_t pup_motor_get_count(pup_motor_t *motor);
pbio_error_t pup_motor_set_power(pup_motor_t *motor, int power);
pbio_error_t pup_motor_stop(pup_motor_t *motor);
pbio_error_t pup_motor_brake(pup_motor_t *motor);
#endif
""",
    "spike/pup/colorsensor.h": """\
/* drivers/include/spike/pup/colorsensor.h */
#ifndef _PUP_COLOR_SENSOR_H_
#define _PUP_COLOR_SENSOR_H_
#include <stdint.h>
#include <spike/pup_device.h>
#include <pbio/color.h>
pup_device_t *pup_color_sensor_get_device(pbio_port_id_t port);
typedef struct {
  uint16_t r, g, b;
} pup_color_rgb_t;
pup_color_rgb_t pup_color_sensor_rgb(pup_device_t *pdev);
int32_t pup_color_sensor_reflection(pup_device_t *pdev);
#endif
""",
    "spike/pup/ultrasonicsensor.h": """\
/* drivers/include/spike/pup/ultrasonicsensor.h */
#ifndef _PUP_ULTRASONIC_SENSOR_H_
#define _PUP_ULTRASONIC_SENSOR_H_
#include <stdint.h>
#include <spike/pup_device.h>
pup_device_t *pup_ultrasonic_sensor_get_device(pbio_port_id_t port);
int32_t pup_ultrasonic_sensor_distance(pup_device_t *pdev);
#endif
""",
    "spike/hub/imu.h": """\
/* drivers/include/spike/hub/imu.h */
#ifndef _HUB_IMU_H_
#define _HUB_IMU_H_
#include <stdint.h>
#include <pbio/error.h>
pbio_error_t hub_imu_init(void);
void hub_imu_get_acceleration(float accel[3]);
void hub_imu_get_angular_velocity(float angv[3]);
float hub_imu_get_temperature(void);
#endif
""",
    "spike/hub/battery.h": """\
/* drivers/include/spike/hub/battery.h: it includes nothing, as SPIKE-RT's does */
#ifndef _HUB_BATTERY_H_
#define _HUB_BATTERY_H_
uint16_t hub_battery_get_voltage(void);
uint16_t hub_battery_get_current(void);
#endif
""",
}

# The stand-in for the kernel and the hub. A task runs to its end once dispatched (no preemption:
# the glue's tasks are short), the highest priority (the smallest number) first. The cyclic
# notification activates its task at sta_cyc's instant plus the phase, then every period; the
# clock moves 1 ms a step, and dly_tsk moves it at once. The robot: each wheel turns with its
# motor's power (1050 deg/s at 100, a Large Angular motor's no-load speed), the hub's IMU gives
# the yaw rate from the two wheels plus a bias on axis 2 and nonsense on the others, the colour
# sensor sees grey, nothing echoes.
SIM_C = r"""
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <kernel.h>
#include "kernel_cfg.h"
#include <spike/hub/battery.h>
#include <spike/hub/imu.h>
#include <spike/pup/colorsensor.h>
#include <spike/pup/motor.h>
#include <spike/pup/ultrasonicsensor.h>
#include "aek_spike.h"

@OBJECTS@

struct _pbio_servo_t { int port, setup, again, dir, power, braked, coasting; double deg; };
struct _pup_device_t { int port; };
static struct _pbio_servo_t motors[6];
static struct _pup_device_t color_dev = { 'C' }, sonar_dev = { 'D' };

static SYSTIM now_us = 3000000; /* the hub has been on for 3 s */
static int pending[N_TASKS], in_task = -1, cyc_on, wrong, imu_on;
static SYSTIM cyc_next;
static long lost, cyc_started_ms = -1, bias_reads, bad_power, motor_calls, after_end;
static long dly_in_run;
#define KINDS 6 /* E encoders, G gyro, L reflection, C rgb, S sonar, B battery */
static const char kind_tag[KINDS] = { 'E', 'G', 'L', 'C', 'S', 'B' };
static long count[KINDS], instants[KINDS], first[KINDS], last[KINDS], bad_gap[KINDS];
static const long period[KINDS] = { 0, 4, 4, 4, 50, 4 };
static char first_instant[16];

static long now_ms(void) { return (long)(now_us / 1000U); }

ER act_tsk(ID t)
{
    int k = t - 1;
    if (k < 0 || k >= N_TASKS) { wrong = 1; return E_OBJ; }
    if (pending[k]) { lost++; return E_QOVR; }
    pending[k] = 1;
    return E_OK;
}
ER ext_tsk(void) { wrong = 1; return E_OK; } /* the glue's tasks return instead */
ER dly_tsk(RELTIM us) { if (cyc_on) { dly_in_run++; } now_us += us; return E_OK; }
ER get_tim(SYSTIM *p) { *p = now_us; return E_OK; }
ER sta_cyc(ID c)
{
    if (c != CYC_ID) { wrong = 1; return E_OBJ; }
    cyc_on = 1;
    cyc_next = now_us + (SYSTIM)cyc_phase_us;
    cyc_started_ms = now_ms();
    return E_OK;
}
ER stp_cyc(ID c) { if (c != CYC_ID) { wrong = 1; } cyc_on = 0; return E_OK; }

static void fire_due(void)
{
    while (cyc_on && cyc_next <= now_us) {
        (void)act_tsk(cyc_task);
        cyc_next += (SYSTIM)cyc_period_us;
    }
}
static void dispatch(void)
{
    for (;;) {
        int t, best = -1;
        for (t = 0; t < N_TASKS; t++) {
            if (pending[t] && (best < 0 || task_priority[t] < task_priority[best])) { best = t; }
        }
        if (best < 0) { return; }
        pending[best] = 0;
        in_task = best;
        task_body[best](task_exinf[best]);
        in_task = -1;
        fire_due();
    }
}

/* the plan has ended once the glue braked both wheels */
static int ended(void) { return motors['E' - 'A'].braked && motors['B' - 'A'].braked; }

static void note_read(int kind)
{
    long t = now_ms();
    size_t n = 0;
    if (cyc_started_ms < 0) { return; } /* the set-up's reads */
    if (ended()) { after_end++; }
    count[kind]++;
    if (instants[kind] == 0 || t != last[kind]) {
        if (instants[kind] == 0) { first[kind] = t; }
        else if (period[kind] && t - last[kind] != period[kind]) { bad_gap[kind]++; }
        instants[kind]++;
        last[kind] = t;
    }
    while (first_instant[n]) { n++; }
    if (t == cyc_started_ms && kind != 0 && n + 1 < sizeof first_instant) {
        first_instant[n] = kind_tag[kind];
    }
}

static struct _pbio_servo_t *motor_of(pup_motor_t *m)
{
    if (m != &motors['E' - 'A'] && m != &motors['B' - 'A']) { wrong = 1; }
    return m;
}
pup_motor_t *pup_motor_get_device(pbio_port_id_t port)
{
    if (port < PBIO_PORT_ID_A || port > PBIO_PORT_ID_F) { wrong = 1; return NULL; }
    motors[port - 'A'].port = (int)port;
    return &motors[port - 'A'];
}
pbio_error_t pup_motor_setup(pup_motor_t *m, pup_direction_t d, bool reset)
{
    struct _pbio_servo_t *s = motor_of(m);
    if (!s->again) { s->again = 1; return PBIO_ERROR_AGAIN; } /* too soon, the first time */
    s->setup = 1;
    s->dir = (int)d;
    if (reset) { s->deg = 0.0; }
    return PBIO_SUCCESS;
}
int32_t pup_motor_get_count(pup_motor_t *m)
{
    struct _pbio_servo_t *s = motor_of(m);
    if (!s->setup) { wrong = 1; }
    note_read(0);
    return (int32_t)floor(s->deg);
}
pbio_error_t pup_motor_set_power(pup_motor_t *m, int power)
{
    struct _pbio_servo_t *s = motor_of(m);
    if (power < -100 || power > 100) { bad_power++; }
    s->power = power;
    s->braked = 0;
    s->coasting = 0;
    motor_calls++;
    return PBIO_SUCCESS;
}
pbio_error_t pup_motor_brake(pup_motor_t *m) { motor_of(m)->braked = 1; return PBIO_SUCCESS; }
pbio_error_t pup_motor_stop(pup_motor_t *m) { motor_of(m)->coasting = 1; return PBIO_SUCCESS; }

pup_device_t *pup_color_sensor_get_device(pbio_port_id_t port)
{
    return port == PBIO_PORT_ID_C ? &color_dev : NULL;
}
pup_device_t *pup_ultrasonic_sensor_get_device(pbio_port_id_t port)
{
    return port == PBIO_PORT_ID_D ? &sonar_dev : NULL;
}
int32_t pup_color_sensor_reflection(pup_device_t *p)
{
    if (p != &color_dev) { wrong = 1; }
    note_read(2);
    return 50;
}
pup_color_rgb_t pup_color_sensor_rgb(pup_device_t *p)
{
    pup_color_rgb_t grey = { 400, 410, 395 };
    if (p != &color_dev) { wrong = 1; }
    note_read(3);
    return grey;
}
int32_t pup_ultrasonic_sensor_distance(pup_device_t *p)
{
    if (p != &sonar_dev) { wrong = 1; }
    note_read(4);
    return 2000;
}
uint16_t hub_battery_get_voltage(void) { note_read(5); return 8000; }
pbio_error_t hub_imu_init(void) { imu_on = 1; return PBIO_SUCCESS; }
void hub_imu_get_acceleration(float accel[3]) { accel[0] = accel[1] = 0.0f; accel[2] = 9806.0f; }
float hub_imu_get_temperature(void) { return 25.0f; }

#define WHEEL_MM 28.5
#define TREAD_MM 112.0
#define BIAS_DPS 0.25
static double yaw_dps(void)
{
    double vl = motors['E' - 'A'].power * 10.5, vr = motors['B' - 'A'].power * 10.5; /* deg/s */
    return (vr - vl) * WHEEL_MM / TREAD_MM;
}
void hub_imu_get_angular_velocity(float angv[3])
{
    if (!imu_on) { wrong = 1; }
    if (cyc_started_ms < 0) { bias_reads++; } else { note_read(1); }
    angv[0] = 77.0f;
    angv[1] = -55.0f;
    angv[2] = (float)(yaw_dps() + BIAS_DPS);
}

int main(int argc, char **argv)
{
    long run = argc > 1 ? atol(argv[1]) : 1000, i, boot = now_ms();
    int t, k;
    for (t = 0; t < N_TASKS; t++) { pending[t] = task_autostart[t]; }
    dispatch(); /* the kernel starts: the main task, then what it started */
    for (i = 0; i < run; i++) {
        for (k = 0; k < 6; k++) { motors[k].deg += motors[k].power * 0.0105; } /* deg in 1 ms */
        now_us += 1000U;
        fire_due();
        dispatch();
    }
    printf("setup_ms=%ld\nbias_reads=%ld\nlost=%ld\nwrong=%d\ndly_in_run=%ld\n",
           cyc_started_ms - boot, bias_reads, lost, wrong, dly_in_run);
    printf("cyc_on=%d\nmotor_calls=%ld\nbad_power=%ld\nafter_end=%ld\nfirst_instant=%s\n",
           cyc_on, motor_calls, bad_power, after_end, first_instant);
    for (k = 0; k < KINDS; k++) {
        printf("%c=%ld,%ld,%ld,%ld,%ld\n", kind_tag[k], count[k], instants[k],
               first[k] - cyc_started_ms, last[k] - cyc_started_ms, bad_gap[k]);
    }
    for (k = 0; k < 2; k++) {
        const struct _pbio_servo_t *m = &motors[k == 0 ? 'E' - 'A' : 'B' - 'A'];
        printf("%s=%d,%d,%d,%d\n", k == 0 ? "left" : "right", m->dir, m->power, m->braked, m->coasting);
    }
    printf("other_ports=%d\n", motors[0].setup + motors[2].setup + motors[3].setup + motors[5].setup);
    return 0;
}
"""


# ---- app.cfg --------------------------------------------------------------------------------------

def cfg_objects(path: Path) -> tuple[list[dict[str, str]], list[dict[str, str]]]:
    """app.cfg's CRE_TSK (name, attribute, exinf, entry, priority, stack) and CRE_CYC (name,
    attribute, notification, task, period, phase), in their order."""
    text = re.sub(r"/\*.*?\*/", " ", path.read_text(encoding="utf-8"), flags=re.S)
    tasks = [dict(zip(("name", "attr", "exinf", "entry", "priority", "stack"), m))
             for m in re.findall(r"CRE_TSK\(\s*(\w+)\s*,\s*\{\s*(\w+)\s*,\s*(\w+)\s*,\s*(\w+)\s*,"
                                 r"\s*(\w+)\s*,\s*(\w+)\s*,\s*NULL\s*\}\s*\)\s*;", text)]
    cycs = [dict(zip(("name", "attr", "mode", "task", "period", "phase"), m))
            for m in re.findall(r"CRE_CYC\(\s*(\w+)\s*,\s*\{\s*(\w+)\s*,\s*\{\s*(\w+)\s*,\s*(\w+)\s*\}"
                                r"\s*,\s*(\w+)\s*,\s*(\w+)\s*\}\s*\)\s*;", text)]
    return tasks, cycs


def kernel_cfg_h() -> str:
    """What the configurator generates from app.cfg: each object's ID, numbered from 1 in the
    order of its kind's static API."""
    tasks, cycs = cfg_objects(GLUE / "app.cfg")
    lines = ["#ifndef TOPPERS_KERNEL_CFG_H", "#define TOPPERS_KERNEL_CFG_H",
             f"#define TNUM_TSKID {len(tasks)}", f"#define TNUM_CYCID {len(cycs)}"]
    lines += [f"#define {t['name']} {k + 1}" for k, t in enumerate(tasks)]
    lines += [f"#define {c['name']} {k + 1}" for k, c in enumerate(cycs)]
    return "\n".join([*lines, "#endif", ""])


def test_app_cfg_creates_the_tasks_the_c_defines() -> None:
    text = (GLUE / "app.cfg").read_text(encoding="utf-8")
    assert 'INCLUDE("tecsgen.cfg");' in text and '#include "aek_spike.h"' in text
    tasks, cycs = cfg_objects(GLUE / "app.cfg")
    assert [t["entry"] for t in tasks] == ["aek_spike_main_task", "aek_spike_tick_task"]
    assert [t["attr"] for t in tasks] == ["TA_ACT", "TA_NULL"]  # only the main task starts alone
    # one cyclic notification, stopped until the main task starts it, activating the tick task
    assert len(cycs) == 1
    assert cycs[0]["attr"] == "TA_NULL" and cycs[0]["mode"] == "TNFY_ACTTSK"
    assert cycs[0]["task"] == tasks[1]["name"] and cycs[0]["period"] == "AEK_SPIKE_TICK_US"
    header = (GLUE / "aek_spike.h").read_text(encoding="utf-8")
    code = code_only((GLUE / "aek_spike.c").read_text(encoding="utf-8"))
    for t in tasks:
        assert re.search(rf"\bvoid\s+{t['entry']}\s*\(\s*intptr_t\s+exinf\s*\)\s*\{{", code), t
        assert re.search(rf"extern\s+void\s+{t['entry']}\s*\(\s*intptr_t\s+exinf\s*\)\s*;", header), t
    assert "sta_cyc(AEK_SPIKE_TICK_CYC)" in code and "stp_cyc(AEK_SPIKE_TICK_CYC)" in code
    # the configurator reads the header with TOPPERS_MACRO_ONLY: no declaration outside the guard
    macro_only = header.split("#ifndef TOPPERS_MACRO_ONLY")[0]
    assert "extern" not in code_only(macro_only)


# ---- the C ----------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def export(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """`aek export` of the shipped SPIKE strategy, run as a user runs it."""
    return run_export("courses/spike_sample.aek", tmp_path_factory.mktemp("export") / "spike_sample")


@pytest.fixture(scope="module")
def short_export(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("short")
    (folder / "short.aek").write_text(SHORT, encoding="utf-8")
    return run_export(str(folder / "short.aek"), folder / "out")


def run_export(strategy: str, out: Path) -> Path:
    done = subprocess.run([sys.executable, "-m", "aekrunner.cli", "export", strategy, "--target", "c",
                           "-o", str(out)], capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert done.returncode == 0, done.stderr
    return out


@pytest.fixture
def stubs(tmp_path: Path) -> Path:
    folder = tmp_path / "spike_rt_sdk"
    for name, text in {**STUBS, "kernel_cfg.h": kernel_cfg_h()}.items():
        (folder / name).parent.mkdir(parents=True, exist_ok=True)
        (folder / name).write_text(text, encoding="utf-8")
    return folder


def includes(export: Path, stubs: Path) -> list[str]:
    return ["-I", str(stubs), "-I", str(export / "spike"), "-I", str(export / "runtime"),
            "-I", str(export / "strategy")]


def compile_c(args: list[str]) -> None:
    done = subprocess.run([require_compiler(), *args], capture_output=True, text=True)
    assert done.returncode == 0, " ".join(args) + "\n" + done.stdout + done.stderr


def test_the_export_carries_the_glue_verbatim(export: Path) -> None:
    shipped = sorted(p.name for p in GLUE.iterdir() if p.is_file())
    assert shipped == SHIPPED
    assert sorted(p.name for p in (export / "spike").iterdir()) == shipped
    for name in shipped:
        assert (export / "spike" / name).read_bytes() == (GLUE / name).read_bytes(), name


def test_the_glue_has_no_heap_and_no_stdio() -> None:
    text = (GLUE / "aek_spike.c").read_text(encoding="utf-8")
    for name in ("malloc", "calloc", "realloc", "free", "printf", "fprintf", "sprintf", "puts"):
        assert not re.search(rf"\b{name}\b", text), name
    uncommented = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    found = set(re.findall(r"#\s*include\s*[<\"]([^>\"]+)[>\"]", uncommented))
    assert found == {"math.h", "stdbool.h", "stdint.h", "kernel.h", "kernel_cfg.h",
                     "spike/hub/battery.h", "spike/hub/imu.h", "spike/pup/colorsensor.h",
                     "spike/pup/motor.h", "spike/pup/ultrasonicsensor.h", "aek_spike.h",
                     "aek_runtime.h", "aek_strategy.h"}
    # every decision goes through the runtime: one tick instant at a time, no controller here
    code = code_only(text)
    assert "aek_runtime_tick(&aek_rt, now)" in code and "aek_runtime_run_task" not in code
    assert "aek_balancer_step" not in code and "aek_controller" not in code


@pytest.mark.parametrize("step", ["-fsyntax-only", "-c"])
def test_the_glue_compiles_strict(step: str, stubs: Path, export: Path, tmp_path: Path) -> None:
    out = ["-o", str(tmp_path / "aek_spike.o")] if step == "-c" else []
    compile_c([*C99, *STRICT, step, "-DAEK_USE_CONFIG", *includes(export, stubs), *out,
               str(export / "spike" / "aek_spike.c")])


def simulator_source() -> str:
    """SIM_C with app.cfg's tasks and cyclic notification as the configurator would number them."""
    tasks, cycs = cfg_objects(GLUE / "app.cfg")
    (cyc,) = cycs
    names = [t["name"] for t in tasks]
    lines = [f"#define N_TASKS {len(tasks)}", f"#define CYC_ID {cyc['name']}",
             "static void (*const task_body[N_TASKS])(intptr_t) = { "
             + ", ".join(t["entry"] for t in tasks) + " };",
             "static const intptr_t task_exinf[N_TASKS] = { " + ", ".join(t["exinf"] for t in tasks) + " };",
             "static const int task_priority[N_TASKS] = { " + ", ".join(t["priority"] for t in tasks) + " };",
             "static const int task_autostart[N_TASKS] = { "
             + ", ".join("1" if "TA_ACT" in t["attr"] else "0" for t in tasks) + " };",
             f"static const ID cyc_task = {cyc['task']};",
             f"static const long cyc_period_us = {cyc['period']};",
             f"static const long cyc_phase_us = {cyc['phase']};"]
    assert cyc["task"] in names
    return SIM_C.replace("@OBJECTS@", "\n".join(lines))


def build_and_run(export: Path, stubs: Path, tmp_path: Path, run_ms: int) -> dict[str, str]:
    sim = tmp_path / "spike_sim.c"
    sim.write_text(simulator_source(), encoding="utf-8")
    objects = []
    sources = [*sorted((export / "runtime").glob("*.c")), export / "strategy" / "aek_strategy.c",
               export / "spike" / "aek_spike.c"]
    for src in sources:
        obj = tmp_path / (src.stem + ".o")
        compile_c([*C99, "-O1", "-c", "-DAEK_USE_CONFIG", *includes(export, stubs), "-o", str(obj), str(src)])
        objects.append(str(obj))
    exe = tmp_path / "spike_sim"
    compile_c(["-std=c99", "-O1", "-Wall", "-Werror", "-DAEK_USE_CONFIG", *includes(export, stubs),
               "-o", str(exe), str(sim), *objects, "-lm"])
    done = subprocess.run([str(exe), str(run_ms)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return dict(line.split("=", 1) for line in done.stdout.splitlines())


def reads(got: dict[str, str], tag: str) -> tuple[int, int, int, int, int]:
    """(calls, instants, first instant, last instant, gaps off the period) of one sensor, the
    instants in ms from the cyclic notification's start."""
    calls, instants, first, last, bad = (int(v) for v in got[tag].split(","))
    return calls, instants, first, last, bad


def check_run(got: dict[str, str]) -> int:
    """What every run must show; returns the plan's last instant (ms from the start)."""
    assert got["wrong"] == "0" and got["lost"] == "0" and got["dly_in_run"] == "0"
    # set-up: one retry of each motor's set-up (100 ms each), then 250 gyro readings 4 ms apart
    assert got["bias_reads"] == "250" and int(got["setup_ms"]) == 2 * 100 + 250 * 4
    # the start instant: every task, highest priority first (balance reads the gyro, light the
    # reflection and then the RGB, partition the sonar)
    order = got["first_instant"]
    assert set(order) == set("GBLCS")
    assert order.index("G") < order.index("L") < order.index("C") < order.index("S")
    _, _, first, end, _ = reads(got, "G")
    assert first == 0
    for tag, period in (("G", 4), ("B", 4), ("L", 4), ("C", 4), ("S", 50)):
        calls, instants, first, last, bad = reads(got, tag)
        assert (first, bad) == (0, 0), tag
        assert instants == calls == last // period + 1, tag  # one read an instant, every period
        assert last > end - period, tag
    # both wheels are driven (balance and localization read the encoders), within -100 .. 100
    assert int(got["motor_calls"]) >= 2 * (end // 4 + 1) and got["bad_power"] == "0"
    assert got["other_ports"] == "0"
    # the encoders' instants: balance's every 4 ms and localization's every 10 ms, so the tick
    # task runs every 2 ms, not every 4
    _, instants, first, last, _ = reads(got, "E")
    assert (first, last) == (0, end)
    assert instants == len([t for t in range(0, end + 1, 2) if t % 4 == 0 or t % 10 == 0])
    # the left motor counts forward counter-clockwise, the right one clockwise (pbio's enum)
    assert got["left"].split(",")[0] == "1" and got["right"].split(",")[0] == "0"
    return end


def test_the_shipped_sample_runs_on_the_cyclic_notification(stubs: Path, export: Path,
                                                           tmp_path: Path) -> None:
    """courses/spike_sample.aek for 8 s: every sensor on its task's period from the start instant,
    the colour sensor's RGB read with its reflection (the plan tells colours), the motors driven
    within -100 .. 100; the robot rolls on and its first block ends on its distance end (an abort),
    after which nothing reads and both wheels brake."""
    run_ms = 8_000
    got = build_and_run(export, stubs, tmp_path, run_ms)
    end = check_run(got)
    assert 1_000 < end < run_ms - 2_000 - 1_100
    assert got["after_end"] == "0" and got["cyc_on"] == "0"
    assert got["left"].split(",")[1:] == ["0", "1", "0"] and got["right"].split(",")[1:] == ["0", "1", "0"]


def test_everything_stops_once_the_plan_ends(stubs: Path, short_export: Path, tmp_path: Path) -> None:
    """A plan that finishes after 2 s: the runtime's last instant is its end, then the cyclic
    notification is stopped, nothing is read any more and both motors are at 0 and braked."""
    got = build_and_run(short_export, stubs, tmp_path, 6_000)
    end = check_run(got)
    assert end == 2_000
    assert got["after_end"] == "0" and got["cyc_on"] == "0"
    assert got["left"].split(",")[1:] == ["0", "1", "0"] and got["right"].split(",")[1:] == ["0", "1", "0"]


# ---- Makefile.inc ---------------------------------------------------------------------------------

def test_makefile_inc_lists_every_runtime_source() -> None:
    text = (GLUE / "Makefile.inc").read_text(encoding="utf-8")
    listed = re.findall(r"\b(aek_\w+)\.o\b", re.sub(r"#[^\n]*", "", text))
    runtime = sorted(p.stem for p in RUNTIME_DIR.glob("*.c"))
    assert sorted(set(listed)) == sorted([*runtime, "aek_strategy", "aek_spike"])
    assert "-DAEK_USE_CONFIG" in text and "AEK_REAL_DOUBLE" not in re.sub(r"#[^\n]*", "", text)


# A stand-in for SPIKE-RT's common/app.mk, as far as Makefile.inc meets it: APPLNAME and the
# application's objects as configure.rb gives them, the include of Makefile.inc, APPL_DIRS as
# vpath and -I, and its rule for the application's C sources.
FAKE_APP_MK = """\
APPLNAME = app
APPLDIRS = {appdir}
OBJDIR = obj
APPL_DIRS := $(APPLDIRS)
APPL_COBJS := app.o log_output.o
APPL_CFLAGS :=
LIBS :=
include $(APPLDIRS)/Makefile.inc
INCLUDES := -I{stubs} $(foreach dir,$(APPL_DIRS),-I$(dir))
vpath %.c $(APPL_DIRS)
OBJS := $(addprefix $(OBJDIR)/,$(filter-out log_output.o,$(APPL_COBJS)))
all: $(OBJS)
\t@echo "objects=$(APPL_COBJS)"
\t@echo "libs=$(LIBS)"
$(OBJDIR)/%.o: %.c
\t@mkdir -p $(@D)
\t$(CC) -std=c99 -Wall -Wextra -Werror -pedantic -c $(INCLUDES) $(APPL_CFLAGS) -o $@ $<
"""


def test_makefile_inc_builds_every_source(stubs: Path, export: Path, tmp_path: Path) -> None:
    make = shutil.which("make")
    assert make is not None, "make is needed to build an export (CI installs it)"
    folder = tmp_path / "robot"
    shutil.copytree(export, folder)
    build = tmp_path / "build"
    build.mkdir()
    (build / "Makefile").write_text(FAKE_APP_MK.replace("{appdir}", str(folder / "spike"))
                                    .replace("{stubs}", str(stubs)), encoding="utf-8")
    done = subprocess.run([make, "-C", str(build), f"CC={require_compiler()}"], capture_output=True,
                          text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    objects = re.search(r"^objects=(.*)$", done.stdout, flags=re.M).group(1).split()
    assert "app.o" not in objects and "log_output.o" in objects  # app.c is not this application's
    assert "-DAEK_USE_CONFIG" in done.stdout and "libs=-lm" in done.stdout
    built = sorted(p.name for p in (build / "obj").glob("*.o"))
    expected = sorted([p.stem + ".o" for p in RUNTIME_DIR.glob("*.c")] + ["aek_strategy.o", "aek_spike.o"])
    assert built == expected
    assert not list((folder / "spike").glob("*.o"))
