/* The strategy's application for a LEGO SPIKE Prime hub under SPIKE-RT (TOPPERS/ASP3), for the
 * ET Robocon Basic-class robot (Re-HackS: two Large Angular motors, a colour sensor, an ultrasonic
 * sensor and the hub's IMU).
 *
 * A thin binding: everything the robot decides is in the portable runtime (../runtime), and this
 * file only converts units and calls it.
 * - aek_hal over SPIKE-RT's C API (spike-rt/spike-rt, the headers in drivers/include/spike/pup/
 *   and drivers/include/spike/hub/):
 *   - encoders: pup_motor_get_count, in degrees;
 *   - light_raw: pup_color_sensor_reflection, the reflection in percent;
 *   - color_rgb: pup_color_sensor_rgb, a pup_color_rgb_t of r, g, b, 0 .. 1024 each (10 bits);
 *   - gyro_raw: the hub IMU's yaw rate (hub_imu_get_angular_velocity, deg/s), counter-clockwise
 *     positive, less its bias measured at start-up, plus the plan's gyro offset, as the runtime
 *     expects it (gyro_raw = offset + deg/s);
 *   - sonar_mm: pup_ultrasonic_sensor_distance, in mm; a negative value (an error) or
 *     AEK_SPIKE_SONAR_NONE_MM and beyond (nothing echoes) is HUGE_VAL;
 *   - battery_mv: hub_battery_get_voltage, in mV;
 *   - time_ms: ASP3's system time (get_tim, in us) in ms;
 *   - set_pwm: pup_motor_set_power, -100 .. 100.
 * - The tasks of app.cfg: aek_spike_main_task (started with the kernel) sets up the devices,
 *   measures the gyro's bias with the robot at rest, binds the runtime to the plan and starts the
 *   cyclic notification; it activates aek_spike_tick_task every 2 ms (the runtime's tick), which
 *   runs one tick instant: aek_runtime_tick, every task due then in the order the simulator runs.
 * - Once the runtime has a result (or its time limit has passed), the cyclic notification stops,
 *   the runtime is shut down and both motors brake (or coast, with AEK_SPIKE_BRAKE 0).
 *
 * Ports: define AEK_SPIKE_LEFT_MOTOR and the others (APPL_CFLAGS in Makefile.inc) for another
 * robot. The defaults are the ET Robocon SPIKE robot's as public team code wires it: left wheel E,
 * right wheel B, colour sensor C, ultrasonic sensor D (port A is the arm, F the force sensor).
 *
 * The yaw axis: hub_imu_get_angular_velocity gives x, y, z in the hub's frame, z out of the light
 * matrix; with the hub lying flat, its display up, the yaw rate is angv[2] and a counter-clockwise
 * turn, seen from above, is positive (the right-hand rule). For a hub mounted otherwise, define
 * AEK_SPIKE_YAW_AXIS (0, 1 or 2) and AEK_SPIKE_YAW_SIGN (1 or -1).
 */
#include <math.h>
#include <stdbool.h>
#include <stdint.h>

#include <kernel.h>
#include "kernel_cfg.h"
#include <spike/hub/battery.h>
#include <spike/hub/imu.h>
#include <spike/pup/colorsensor.h>
#include <spike/pup/motor.h>
#include <spike/pup/ultrasonicsensor.h>

#include "aek_spike.h"
#include "aek_runtime.h"
#include "aek_strategy.h"

#ifndef AEK_SPIKE_LEFT_MOTOR
#define AEK_SPIKE_LEFT_MOTOR PBIO_PORT_ID_E
#endif
#ifndef AEK_SPIKE_RIGHT_MOTOR
#define AEK_SPIKE_RIGHT_MOTOR PBIO_PORT_ID_B
#endif
#ifndef AEK_SPIKE_COLOR_SENSOR
#define AEK_SPIKE_COLOR_SENSOR PBIO_PORT_ID_C
#endif
#ifndef AEK_SPIKE_ULTRASONIC_SENSOR
#define AEK_SPIKE_ULTRASONIC_SENSOR PBIO_PORT_ID_D
#endif
/* the direction in which each motor's count and power are positive: forward, for motors that face
 * each other across the robot */
#ifndef AEK_SPIKE_LEFT_DIRECTION
#define AEK_SPIKE_LEFT_DIRECTION PUP_DIRECTION_COUNTERCLOCKWISE
#endif
#ifndef AEK_SPIKE_RIGHT_DIRECTION
#define AEK_SPIKE_RIGHT_DIRECTION PUP_DIRECTION_CLOCKWISE
#endif

#ifndef AEK_SPIKE_YAW_AXIS
#define AEK_SPIKE_YAW_AXIS 2 /* z: out of the hub's light matrix */
#endif
#ifndef AEK_SPIKE_YAW_SIGN
#define AEK_SPIKE_YAW_SIGN 1 /* 1: the axis's rate is positive counter-clockwise */
#endif
/* the gyro's bias at start-up: the mean of this many readings, AEK_SPIKE_BIAS_GAP_US apart,
 * with the robot at rest (0: no bias is taken off) */
#ifndef AEK_SPIKE_BIAS_SAMPLES
#define AEK_SPIKE_BIAS_SAMPLES 250
#endif
#define AEK_SPIKE_BIAS_GAP_US 4000

#ifndef AEK_SPIKE_BRAKE
#define AEK_SPIKE_BRAKE 1 /* at the end: 1 brakes both motors (pup_motor_brake), 0 lets them
                           * coast (pup_motor_stop) */
#endif

/* pup_ultrasonic_sensor_distance: mm, 2000 when nothing echoes (the sensor's range, as
 * Pybricks gives it), the negated error code when the reading failed */
#define AEK_SPIKE_SONAR_NONE_MM 2000
/* pup_motor_setup may answer PBIO_ERROR_AGAIN while the hub still detects the motor: try again,
 * this many times, this far apart */
#define AEK_SPIKE_SETUP_TRIES 50
#define AEK_SPIKE_SETUP_GAP_US 100000

static aek_runtime aek_rt;
static pup_motor_t *aek_spike_left;
static pup_motor_t *aek_spike_right;
static pup_device_t *aek_spike_color;
static pup_device_t *aek_spike_sonar;
static float aek_spike_bias;          /* the gyro's bias, deg/s */
static volatile int aek_spike_done;   /* the run is over: the tick task does nothing */
static int32_t aek_spike_next;        /* the next tick instant to run, ms */

/* ---- the robot (aek_hal) ---------------------------------------------------------------------- */

static void aek_spike_encoders(void *ctx, real *left, real *right)
{
    (void)ctx;
    *left = (real)pup_motor_get_count(aek_spike_left);
    *right = (real)pup_motor_get_count(aek_spike_right);
}

static real aek_spike_light_raw(void *ctx)
{
    (void)ctx;
    return (real)pup_color_sensor_reflection(aek_spike_color);
}

static void aek_spike_color_rgb(void *ctx, real *red, real *green, real *blue)
{
    const pup_color_rgb_t rgb = pup_color_sensor_rgb(aek_spike_color);
    (void)ctx;
    *red = (real)rgb.r;
    *green = (real)rgb.g;
    *blue = (real)rgb.b;
}

static float aek_spike_yaw_rate(void)
{
    float angv[3] = { 0.0f, 0.0f, 0.0f };
    hub_imu_get_angular_velocity(angv);
    return (float)AEK_SPIKE_YAW_SIGN * angv[AEK_SPIKE_YAW_AXIS];
}

static real aek_spike_gyro_raw(void *ctx)
{
    (void)ctx;
    return aek_strategy_plan.gyro_offset + (real)(aek_spike_yaw_rate() - aek_spike_bias);
}

static real aek_spike_sonar_mm(void *ctx)
{
    const int32_t mm = pup_ultrasonic_sensor_distance(aek_spike_sonar);
    (void)ctx;
    if (mm < 0 || mm >= AEK_SPIKE_SONAR_NONE_MM) {
        return (real)HUGE_VAL;
    }
    return (real)mm;
}

static real aek_spike_battery_mv(void *ctx)
{
    (void)ctx;
    return (real)hub_battery_get_voltage();
}

static int32_t aek_spike_clock_ms(void)
{
    SYSTIM us = 0;
    (void)get_tim(&us);
    return (int32_t)(us / 1000U);
}

static int32_t aek_spike_time_ms(void *ctx)
{
    (void)ctx;
    return aek_spike_clock_ms();
}

static void aek_spike_set_pwm(void *ctx, int left, int right)
{
    (void)ctx;
    (void)pup_motor_set_power(aek_spike_left, left);
    (void)pup_motor_set_power(aek_spike_right, right);
}

/* the kernel's cyclic notification brings the next instant: nothing to do */
static void aek_spike_advance(void *ctx, int32_t dt_ms)
{
    (void)ctx;
    (void)dt_ms;
}

static const aek_hal aek_spike_hal = {
    .ctx = 0,
    .encoders = aek_spike_encoders,
    .light_raw = aek_spike_light_raw,
    .gyro_raw = aek_spike_gyro_raw,
    .sonar_mm = aek_spike_sonar_mm,
    .battery_mv = aek_spike_battery_mv,
    .time_ms = aek_spike_time_ms,
    .set_pwm = aek_spike_set_pwm,
    .advance = aek_spike_advance,
    .color_rgb = aek_spike_color_rgb,
};

/* ---- the devices ------------------------------------------------------------------------------ */

static bool aek_spike_setup_motor(pup_motor_t *motor, pup_direction_t direction)
{
    int tries;
    if (motor == NULL) {
        return false;
    }
    for (tries = 0; tries < AEK_SPIKE_SETUP_TRIES; tries++) {
        pbio_error_t err = pup_motor_setup(motor, direction, true);
        if (err == PBIO_SUCCESS) {
            return true;
        }
        if (err != PBIO_ERROR_AGAIN) {
            return false;
        }
        (void)dly_tsk(AEK_SPIKE_SETUP_GAP_US);
    }
    return false;
}

static bool aek_spike_setup_devices(void)
{
    bool ok;
    aek_spike_left = pup_motor_get_device(AEK_SPIKE_LEFT_MOTOR);
    aek_spike_right = pup_motor_get_device(AEK_SPIKE_RIGHT_MOTOR);
    aek_spike_color = pup_color_sensor_get_device(AEK_SPIKE_COLOR_SENSOR);
    aek_spike_sonar = pup_ultrasonic_sensor_get_device(AEK_SPIKE_ULTRASONIC_SENSOR);
    ok = aek_spike_setup_motor(aek_spike_left, AEK_SPIKE_LEFT_DIRECTION);
    ok = aek_spike_setup_motor(aek_spike_right, AEK_SPIKE_RIGHT_DIRECTION) && ok;
    return ok && aek_spike_color != NULL && aek_spike_sonar != NULL
        && hub_imu_init() == PBIO_SUCCESS;
}

/* the mean yaw rate over AEK_SPIKE_BIAS_SAMPLES readings, the robot at rest */
static float aek_spike_measure_bias(void)
{
    float sum = 0.0f;
    int k;
    if (AEK_SPIKE_BIAS_SAMPLES <= 0) {
        return 0.0f;
    }
    for (k = 0; k < AEK_SPIKE_BIAS_SAMPLES; k++) {
        sum += aek_spike_yaw_rate();
        (void)dly_tsk(AEK_SPIKE_BIAS_GAP_US);
    }
    return sum / (float)AEK_SPIKE_BIAS_SAMPLES;
}

static void aek_spike_stop_motors(void)
{
    if (aek_spike_left == NULL || aek_spike_right == NULL) {
        return;
    }
    (void)pup_motor_set_power(aek_spike_left, 0);
    (void)pup_motor_set_power(aek_spike_right, 0);
#if AEK_SPIKE_BRAKE
    (void)pup_motor_brake(aek_spike_left);
    (void)pup_motor_brake(aek_spike_right);
#else
    (void)pup_motor_stop(aek_spike_left);
    (void)pup_motor_stop(aek_spike_right);
#endif
}

/* ---- the end of the run ----------------------------------------------------------------------- */

/* After an instant: the runtime's end of time (aek_runtime_time_out, as aek_runtime_run_plan ends
 * a run on the host), then, once there is a result, the shutdown and the motors' stop. */
static void aek_spike_end_of_instant(int32_t now_ms)
{
    if (aek_runtime_result(&aek_rt) == AEK_RESULT_NONE
        && now_ms - aek_rt.start_ms >= aek_rt.time_limit_ms) {
        aek_runtime_time_out(&aek_rt);
    }
    if (aek_runtime_result(&aek_rt) != AEK_RESULT_NONE) {
        aek_spike_done = 1;
        (void)stp_cyc(AEK_SPIKE_TICK_CYC);
        aek_runtime_shutdown(&aek_rt);
        aek_spike_stop_motors();
    }
}

/* ---- the tasks -------------------------------------------------------------------------------- */

void aek_spike_main_task(intptr_t exinf)
{
    (void)exinf;
    aek_spike_done = 1; /* until the runtime is bound */
    if (!aek_spike_setup_devices()) {
        aek_spike_stop_motors(); /* a device is missing: nothing runs */
        return;
    }
    aek_spike_bias = aek_spike_measure_bias();
    if (aek_runtime_init(&aek_rt, &aek_strategy_plan, &aek_spike_hal) != 0
        || (int32_t)AEK_SPIKE_TICK_US != aek_rt.tick_ms * 1000) {
        aek_spike_stop_motors(); /* a plan the runtime refuses, or another tick: nothing runs */
        return;
    }
    aek_spike_next = aek_rt.start_ms;
    aek_spike_done = 0;
    (void)sta_cyc(AEK_SPIKE_TICK_CYC);
}

/* One tick instant: the clock on the runtime's grid (start plus a whole number of ticks), so that
 * an activation a little late still runs its instant, and each instant at most once. */
void aek_spike_tick_task(intptr_t exinf)
{
    int32_t since;
    int32_t now;
    (void)exinf;
    if (aek_spike_done || aek_runtime_result(&aek_rt) != AEK_RESULT_NONE) {
        return;
    }
    since = aek_spike_clock_ms() - aek_rt.start_ms;
    now = aek_rt.start_ms + since - since % aek_rt.tick_ms;
    if (now < aek_spike_next) {
        return;
    }
    aek_runtime_tick(&aek_rt, now);
    aek_spike_next = now + aek_rt.tick_ms;
    aek_spike_end_of_instant(now);
}
