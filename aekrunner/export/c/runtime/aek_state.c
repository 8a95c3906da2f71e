/* aek_state_init: the Python SharedState constructor's values (aekrunner/runtime/state.py). */
#include <math.h>

#include "aek_state.h"

void aek_state_init(aek_state *s, real x, real y, real heading, real gyro_offset)
{
    s->time_ms = 0;
    s->forward = 0;
    s->turn = 0;
    s->pwm_offset = 0;
    s->gyro = gyro_offset;
    s->gyro_offset = gyro_offset;
    s->pitch = 0;
    s->yaw = 0;
    s->enc_left = 0;
    s->enc_right = 0;
    s->battery_mv = 0;
    s->pwm_left = 0;
    s->pwm_right = 0;
    s->x = x;
    s->y = y;
    s->heading = heading;
    s->distance = 0;
    s->min_x = x;
    s->max_x = x;
    s->min_y = y;
    s->max_y = y;
    s->light_raw = 0;
    s->light_smooth = 0;
    s->light_norm = 0;
    s->color = 0;
    s->hue = 0;
    s->saturation = 0;
    s->brightness = 0;
    s->sonar_mm = (real)HUGE_VAL;
    s->scan_active = 0;
    s->scan_seq = 0;
    s->scan_start_heading = 0;
    s->scan_hits = 0;
}
