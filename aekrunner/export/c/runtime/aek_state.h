/* The shared memory through which the runtime's tasks talk: a port of aekrunner/runtime/state.py.
 *
 * One flat struct, field for field in the Python's order and units: mm, degrees, ms; commands
 * -100..100; `heading` counter-clockwise positive and unwrapped; `yaw` the gyro's rate integrated
 * (degrees), the heading of a profile that takes it from the IMU; `color` 0 white, 1 gray,
 * 2 black, 3 red, 4 yellow, 5 green, 6 blue (aek_light.h); `hue` (degrees), `saturation` and
 * `brightness` (%) the colour sensor's, when the plan reads it (else 0). The partition search's
 * hits are kept by the search itself (aek_partition.h), so the state holds only their count.
 */
#ifndef AEK_STATE_H
#define AEK_STATE_H

#include <stdint.h>

#include "aek_real.h"

typedef struct {
    /* clock (written by the scheduler before each tick instant) */
    int32_t time_ms;
    /* drive commands (drive control -> balance) */
    real forward;
    real turn;
    real pwm_offset;
    /* balance task outputs and the sensors it reads */
    real gyro;
    real gyro_offset;
    real pitch;
    real yaw;
    real enc_left;
    real enc_right;
    real battery_mv;
    int pwm_left;
    int pwm_right;
    /* self-localization */
    real x;
    real y;
    real heading;
    real distance;
    real min_x;
    real max_x;
    real min_y;
    real max_y;
    /* light */
    real light_raw;
    real light_smooth;
    real light_norm;
    int color;
    real hue;
    real saturation;
    real brightness;
    /* sonar and partition search (sonar_mm is HUGE_VAL when nothing echoes) */
    real sonar_mm;
    int scan_active;
    int32_t scan_seq;
    real scan_start_heading;
    int32_t scan_hits;
} aek_state;

/* SharedState(x=, y=, heading=, gyro_offset=): every field as the Python constructor sets it */
void aek_state_init(aek_state *s, real x, real y, real heading, real gyro_offset);

#endif
