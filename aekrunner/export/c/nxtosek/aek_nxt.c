/* The strategy's application for the NXTway-GS under nxtOSEK (TOPPERS/ATK OSEK, ecrobot API).
 *
 * A thin binding: everything the robot decides is in the portable runtime (../runtime), and this
 * file only converts units and calls it.
 * - aek_hal over the ecrobot API: the wheel encoders in degrees, the light and gyro sensors' raw
 *   counts, the sonar's cm as mm (HUGE_VAL when nothing echoes), the battery in mV, the system
 *   tick in ms, and the PWM of both motors (brake mode, as nxtOSEK's nxtway_gs sample drives them).
 *   The NXT light sensor has no colour: color_rgb gives its grey level in all three channels, so a
 *   plan that reads colours sees no hue (its saturation is 0) and keeps the reflection's white,
 *   gray or black.
 * - The OSEK tasks of aek_nxt.oil: one task per runtime task, each calling
 *   aek_runtime_run_task (the default); or, built with AEK_NXT_ONE_TASK and aek_nxt_tick.oil, one
 *   task every tick (2 ms) calling aek_runtime_tick, which runs the tasks due at that instant in
 *   the order the simulator runs them.
 * - AekTaskInit (started with the OS, above every other task) binds the runtime to the plan,
 *   runs each task once at the runtime's start instant and starts their alarms.
 * - Once the runtime has a result (or its time limit has passed), the tasks stop, the runtime
 *   is shut down and the motors are stopped.
 *
 * Ports: the NXTway-GS's, as nxtOSEK's samples wire it (left motor C, right motor B), with the
 * gyro at S1, the sonar at S2 and the light sensor at S3; define AEK_NXT_MOTOR_LEFT and the
 * others (USER_DEF in the Makefile) for another robot.
 */
#include <math.h>
#include <stdint.h>

#include "kernel.h"
#include "kernel_id.h"
#include "ecrobot_interface.h"

#include "aek_runtime.h"
#include "aek_strategy.h"

#ifndef AEK_NXT_MOTOR_LEFT
#define AEK_NXT_MOTOR_LEFT NXT_PORT_C
#endif
#ifndef AEK_NXT_MOTOR_RIGHT
#define AEK_NXT_MOTOR_RIGHT NXT_PORT_B
#endif
#ifndef AEK_NXT_GYRO
#define AEK_NXT_GYRO NXT_PORT_S1
#endif
#ifndef AEK_NXT_SONAR
#define AEK_NXT_SONAR NXT_PORT_S2
#endif
#ifndef AEK_NXT_LIGHT
#define AEK_NXT_LIGHT NXT_PORT_S3
#endif

#define AEK_NXT_BRAKE 1         /* nxt_motor_set_speed: 1 brakes, 0 floats */
#define AEK_NXT_SONAR_NONE 255  /* ecrobot_get_sonar_sensor: cm, 255 when nothing echoes, -1
                                 * before the first reading or on an I2C failure */

DeclareCounter(SysTimerCnt);
DeclareTask(AekTaskInit);
#ifdef AEK_NXT_ONE_TASK
DeclareTask(AekTaskTick);
DeclareAlarm(AekAlarmTick);
#else
DeclareTask(AekTaskBalance);
DeclareTask(AekTaskLight);
DeclareTask(AekTaskLocalization);
DeclareTask(AekTaskPartition);
DeclareTask(AekTaskDrive);
DeclareAlarm(AekAlarmBalance);
DeclareAlarm(AekAlarmLight);
DeclareAlarm(AekAlarmLocalization);
DeclareAlarm(AekAlarmPartition);
DeclareAlarm(AekAlarmDrive);
#endif

static aek_runtime aek_rt;
static volatile int aek_nxt_done; /* the run is over: the tasks do nothing */

/* ---- the robot (aek_hal) ---------------------------------------------------------------------- */

static void aek_nxt_encoders(void *ctx, real *left, real *right)
{
    (void)ctx;
    *left = (real)ecrobot_get_motor_rev(AEK_NXT_MOTOR_LEFT);
    *right = (real)ecrobot_get_motor_rev(AEK_NXT_MOTOR_RIGHT);
}

static real aek_nxt_light_raw(void *ctx)
{
    (void)ctx;
    return (real)ecrobot_get_light_sensor(AEK_NXT_LIGHT);
}

static real aek_nxt_gyro_raw(void *ctx)
{
    (void)ctx;
    return (real)ecrobot_get_gyro_sensor(AEK_NXT_GYRO);
}

static real aek_nxt_sonar_mm(void *ctx)
{
    S32 cm = ecrobot_get_sonar_sensor(AEK_NXT_SONAR);
    (void)ctx;
    if (cm < 0 || cm >= AEK_NXT_SONAR_NONE) {
        return (real)HUGE_VAL;
    }
    return (real)cm * (real)10;
}

static real aek_nxt_battery_mv(void *ctx)
{
    (void)ctx;
    return (real)ecrobot_get_battery_voltage();
}

static int32_t aek_nxt_time_ms(void *ctx)
{
    (void)ctx;
    return (int32_t)systick_get_ms();
}

static void aek_nxt_set_pwm(void *ctx, int left, int right)
{
    (void)ctx;
    nxt_motor_set_speed(AEK_NXT_MOTOR_LEFT, left, AEK_NXT_BRAKE);
    nxt_motor_set_speed(AEK_NXT_MOTOR_RIGHT, right, AEK_NXT_BRAKE);
}

/* The light sensor's grey level as an RGB reading, the same in each channel: AEK_RGB_FULL on the
 * plan's white, 0 on its black, in between linearly, and clamped to 0 .. AEK_RGB_FULL (as the
 * simulator's grey-floor robot gives it). Its saturation is 0, so no hue class ever holds. */
static void aek_nxt_color_rgb(void *ctx, real *red, real *green, real *blue)
{
    const real raw = (real)ecrobot_get_light_sensor(AEK_NXT_LIGHT);
    const real white = aek_strategy_plan.white;
    const real black = aek_strategy_plan.black;
    real v = (real)AEK_RGB_FULL;
    (void)ctx;
    if (black != white) {
        v = (real)AEK_RGB_FULL * (black - raw) / (black - white);
    }
    if (v < (real)0) {
        v = (real)0;
    } else if (v > (real)AEK_RGB_FULL) {
        v = (real)AEK_RGB_FULL;
    }
    *red = v;
    *green = v;
    *blue = v;
}

/* the platform's timer brings the next instant: nothing to do */
static void aek_nxt_advance(void *ctx, int32_t dt_ms)
{
    (void)ctx;
    (void)dt_ms;
}

static const aek_hal aek_nxt_hal = {
    .ctx = 0,
    .encoders = aek_nxt_encoders,
    .light_raw = aek_nxt_light_raw,
    .gyro_raw = aek_nxt_gyro_raw,
    .sonar_mm = aek_nxt_sonar_mm,
    .battery_mv = aek_nxt_battery_mv,
    .time_ms = aek_nxt_time_ms,
    .set_pwm = aek_nxt_set_pwm,
    .advance = aek_nxt_advance,
    .color_rgb = aek_nxt_color_rgb,
};

/* ---- ecrobot's hooks -------------------------------------------------------------------------- */

/* Called by nxtOSEK before the OS starts (repeatedly, while it waits for the RUN button). */
void ecrobot_device_initialize(void)
{
    ecrobot_set_light_sensor_active(AEK_NXT_LIGHT);
    ecrobot_init_sonar_sensor(AEK_NXT_SONAR);
}

/* Called by nxtOSEK when the application ends (the STOP or EXIT button). */
void ecrobot_device_terminate(void)
{
    nxt_motor_set_speed(AEK_NXT_MOTOR_LEFT, 0, AEK_NXT_BRAKE);
    nxt_motor_set_speed(AEK_NXT_MOTOR_RIGHT, 0, AEK_NXT_BRAKE);
    ecrobot_set_light_sensor_inactive(AEK_NXT_LIGHT);
    ecrobot_term_sonar_sensor(AEK_NXT_SONAR);
}

/* The 1 ms type-2 ISR: the counter that drives every alarm. */
void user_1ms_isr_type2(void)
{
    (void)SignalCounter(SysTimerCnt);
}

/* ---- the end of the run ----------------------------------------------------------------------- */

static void aek_nxt_stop_motors(void)
{
    nxt_motor_set_speed(AEK_NXT_MOTOR_LEFT, 0, AEK_NXT_BRAKE);
    nxt_motor_set_speed(AEK_NXT_MOTOR_RIGHT, 0, AEK_NXT_BRAKE);
}

/* After the last task of an instant: the runtime's end of time (aek_runtime_time_out, as
 * aek_runtime_run_plan ends a run on the host), then, once there is a result, the shutdown. The
 * flag comes first, so that a task that preempts the shutdown does nothing. */
static void aek_nxt_end_of_instant(int32_t now_ms)
{
    if (aek_runtime_result(&aek_rt) == AEK_RESULT_NONE
        && now_ms - aek_rt.start_ms >= aek_rt.time_limit_ms) {
        aek_runtime_time_out(&aek_rt);
    }
    if (aek_runtime_result(&aek_rt) != AEK_RESULT_NONE) {
        aek_nxt_done = 1;
        aek_runtime_shutdown(&aek_rt);
        aek_nxt_stop_motors();
    }
}

static int aek_nxt_running(void)
{
    return !aek_nxt_done && aek_runtime_result(&aek_rt) == AEK_RESULT_NONE;
}

/* ---- the tasks -------------------------------------------------------------------------------- */

/* The first instant and the alarms. AekTaskInit is above every other task, so the tasks
 * activated here run once it ends, in priority order, at the runtime's start instant; their
 * alarms bring the later instants, one period apart. */
static void aek_nxt_start(void)
{
#ifdef AEK_NXT_ONE_TASK
    (void)ActivateTask(AekTaskTick);
    (void)SetRelAlarm(AekAlarmTick, (TickType)aek_rt.tick_ms, (TickType)aek_rt.tick_ms);
#else
    (void)ActivateTask(AekTaskBalance);
    (void)ActivateTask(AekTaskLight);
    (void)ActivateTask(AekTaskLocalization);
    (void)ActivateTask(AekTaskPartition);
    (void)ActivateTask(AekTaskDrive);
    (void)SetRelAlarm(AekAlarmBalance, (TickType)aek_rt.balance.period_ms,
                      (TickType)aek_rt.balance.period_ms);
    (void)SetRelAlarm(AekAlarmLight, (TickType)aek_rt.light.period_ms,
                      (TickType)aek_rt.light.period_ms);
    (void)SetRelAlarm(AekAlarmLocalization, (TickType)aek_rt.localization.period_ms,
                      (TickType)aek_rt.localization.period_ms);
    (void)SetRelAlarm(AekAlarmPartition, (TickType)aek_rt.partition.period_ms,
                      (TickType)aek_rt.partition.period_ms);
    (void)SetRelAlarm(AekAlarmDrive, (TickType)aek_rt.drive.period_ms,
                      (TickType)aek_rt.drive.period_ms);
#endif
}

TASK(AekTaskInit)
{
    if (aek_runtime_init(&aek_rt, &aek_strategy_plan, &aek_nxt_hal) == 0) {
        aek_nxt_start();
    } else {
        aek_nxt_done = 1; /* a plan the runtime refuses: nothing runs */
        aek_nxt_stop_motors();
    }
    TerminateTask();
}

#ifdef AEK_NXT_ONE_TASK

/* The tick instant this activation belongs to: the system tick on the runtime's grid (start plus
 * a whole number of ticks), so that a task started late by an interrupt still runs its instant. */
static int32_t aek_nxt_instant(void)
{
    int32_t since = (int32_t)systick_get_ms() - aek_rt.start_ms;
    return aek_rt.start_ms + since - since % aek_rt.tick_ms;
}

TASK(AekTaskTick)
{
    if (aek_nxt_running()) {
        int32_t now = aek_nxt_instant();
        aek_runtime_tick(&aek_rt, now);
        aek_nxt_end_of_instant(now);
    }
    TerminateTask();
}

#else

static void aek_nxt_run(int id)
{
    if (aek_nxt_running()) {
        aek_runtime_run_task(&aek_rt, id, (int32_t)systick_get_ms());
    }
}

TASK(AekTaskBalance)
{
    aek_nxt_run(AEK_TASK_BALANCE);
    TerminateTask();
}

TASK(AekTaskLight)
{
    aek_nxt_run(AEK_TASK_LIGHT);
    TerminateTask();
}

TASK(AekTaskLocalization)
{
    aek_nxt_run(AEK_TASK_LOCALIZATION);
    TerminateTask();
}

TASK(AekTaskPartition)
{
    aek_nxt_run(AEK_TASK_PARTITION);
    TerminateTask();
}

/* drive has the lowest priority: it runs last at an instant, and ends the run */
TASK(AekTaskDrive)
{
    if (!aek_nxt_done) {
        int32_t now = (int32_t)systick_get_ms();
        if (aek_runtime_result(&aek_rt) == AEK_RESULT_NONE) {
            aek_runtime_run_task(&aek_rt, AEK_TASK_DRIVE, now);
        }
        aek_nxt_end_of_instant(now);
    }
    TerminateTask();
}

#endif
