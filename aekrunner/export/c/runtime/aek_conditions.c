/* Port of aekrunner/runtime/conditions.py; see aek_conditions.h. Expressions keep the Python
 * code's order of operations. */
#include "aek_conditions.h"

#include <float.h>
#include <math.h>

#include "aek_light.h"

/* Bit-identity with Python needs each operation rounded once to double: no x87 excess precision. */
#if defined(AEK_REAL_DOUBLE) && defined(FLT_EVAL_METHOD) && FLT_EVAL_METHOD != 0
#error "the host build needs FLT_EVAL_METHOD == 0 (SSE2, not x87) to match Python bit for bit"
#endif

#ifdef AEK_REAL_DOUBLE
#define AEK_C(x) x
#define AEK_FABS(v) fabs(v)
#define AEK_SQRT(v) sqrt(v)
#define AEK_ROUND(v) round(v)
#else
#define AEK_C(x) x##F
#define AEK_FABS(v) fabsf(v)
#define AEK_SQRT(v) sqrtf(v)
#define AEK_ROUND(v) roundf(v)
#endif

/* |TimeCondition.ms| is clamped to this (2^40 ms): see aek_conditions.h. */
#define TIME_MS_LIMIT AEK_C(1099511627776.0)

/* Python's round(x) of a float (CPython's float.__round__ without ndigits): C's round(), which
 * rounds halves away from zero, then a halfway case to even. Infinity and NaN come back as they
 * are; Python's int conversion raises for them, the callers return AEK_CONDITIONS_E_ROUND. */
static real py_round(real x)
{
    real rounded = AEK_ROUND(x);
    if (AEK_FABS(x - rounded) == AEK_C(0.5)) {
        rounded = AEK_C(2.0) * AEK_ROUND(x / AEK_C(2.0));
    }
    return rounded;
}

/* light.sum_in_order(values[0..n-1]): left to right from 0.0, one rounding per addition. */
static real sum_in_order(const real *values, int n)
{
    real total = AEK_C(0.0);
    int k;
    for (k = 0; k < n; k++) {
        total += values[k];
    }
    return total;
}

/* sum_in_order([b * b for b in values]): each square rounded, then added left to right. */
static real sum_of_squares_in_order(const real *values, int n)
{
    real total = AEK_C(0.0);
    int k;
    for (k = 0; k < n; k++) {
        total += values[k] * values[k];
    }
    return total;
}

/* ---- AreaCondition ---------------------------------------------------------------------------- */

int aek_area_condition_init(aek_area_condition *c, const aek_area *area)
{
    int rc;
    switch (area->shape) {
    case AEK_AREA_RECT:
        rc = aek_region_init_rect(&c->region, area->x1, area->y1, area->x2, area->y2);
        break;
    case AEK_AREA_CIRCLE:
        rc = aek_region_init_circle(&c->region, area->cx, area->cy, area->r);
        break;
    case AEK_AREA_POLYGON:
        if (area->n > 0 && (area->xs == NULL || area->ys == NULL)) {
            return AEK_CONDITIONS_E_AREA;
        }
        rc = aek_region_init_polygon(&c->region, area->xs, area->ys, area->n);
        break;
    default:
        return AEK_CONDITIONS_E_AREA;
    }
    return rc == AEK_GEOMETRY_OK ? AEK_CONDITIONS_OK : AEK_CONDITIONS_E_AREA;
}

int aek_area_condition_rect(aek_area_condition *c, real x1, real y1, real x2, real y2)
{
    (void)aek_region_init_rect(&c->region, x1, y1, x2, y2);
    return AEK_CONDITIONS_OK;
}

int aek_area_condition_circle(aek_area_condition *c, real cx, real cy, real radius)
{
    return aek_region_init_circle(&c->region, cx, cy, radius) == AEK_GEOMETRY_OK
        ? AEK_CONDITIONS_OK : AEK_CONDITIONS_E_AREA;
}

int aek_area_condition_from_plan(aek_area_condition *c, const aek_end *e)
{
    return aek_area_condition_init(c, &e->area);
}

int aek_area_condition_check(const aek_area_condition *c, const aek_state *s)
{
    return aek_region_contains(&c->region, s->x, s->y);
}

/* ---- DistanceCondition ------------------------------------------------------------------------ */

void aek_distance_condition_init(aek_distance_condition *c, real mm)
{
    c->mm = mm;
    c->d0 = AEK_C(0.0);
}

int aek_distance_condition_from_plan(aek_distance_condition *c, const aek_end *e)
{
    aek_distance_condition_init(c, e->distance_mm);
    return AEK_CONDITIONS_OK;
}

void aek_distance_condition_start(aek_distance_condition *c, const aek_state *s)
{
    c->d0 = s->distance;
}

int aek_distance_condition_check(const aek_distance_condition *c, const aek_state *s)
{
    return AEK_FABS(s->distance - c->d0) >= c->mm;
}

/* ---- TimeCondition ---------------------------------------------------------------------------- */

void aek_time_condition_init(aek_time_condition *c, int64_t ms)
{
    c->ms = ms;
    c->t0 = 0;
}

int aek_time_condition_from_plan(aek_time_condition *c, const aek_end *e)
{
    real ms = py_round(e->time_ms); /* int(round(c.time_ms)) */
    if (!isfinite(ms)) {
        return AEK_CONDITIONS_E_ROUND;
    }
    if (ms > TIME_MS_LIMIT) {
        ms = TIME_MS_LIMIT;
    } else if (ms < -TIME_MS_LIMIT) {
        ms = -TIME_MS_LIMIT;
    }
    aek_time_condition_init(c, (int64_t)ms);
    return AEK_CONDITIONS_OK;
}

void aek_time_condition_start(aek_time_condition *c, const aek_state *s)
{
    c->t0 = s->time_ms;
}

int aek_time_condition_check(const aek_time_condition *c, const aek_state *s)
{
    /* Python's ints do not overflow: the difference is taken in 64 bits */
    return (int64_t)s->time_ms - (int64_t)c->t0 >= c->ms;
}

/* ---- ColorCondition --------------------------------------------------------------------------- */

int aek_color_condition_init(aek_color_condition *c, int color, int samples)
{
    if (samples < 1) {
        return AEK_CONDITIONS_E_SAMPLES;
    }
    c->color = color;
    c->samples = samples;
    c->run = 0;
    return AEK_CONDITIONS_OK;
}

int aek_color_condition_from_plan(aek_color_condition *c, const aek_end *e)
{
    if (e->color < 0 || e->color >= AEK_LIGHT_COLORS) { /* a code of plan.COLOR_NAMES */
        return AEK_CONDITIONS_E_COLOR;
    }
    return aek_color_condition_init(c, e->color, e->samples);
}

void aek_color_condition_start(aek_color_condition *c, const aek_state *s)
{
    (void)s;
    c->run = 0;
}

int aek_color_condition_check(aek_color_condition *c, const aek_state *s)
{
    if (s->color == c->color) {
        if (c->run < INT32_MAX) {
            c->run += 1;
        }
    } else {
        c->run = 0;
    }
    return c->run >= c->samples;
}

/* ---- StepCondition ---------------------------------------------------------------------------- */

int aek_step_condition_init(aek_step_condition *c, real threshold, int window)
{
    int k;
    if (window < 2 || window > AEK_STEP_WINDOW_MAX) {
        return AEK_CONDITIONS_E_WINDOW;
    }
    c->threshold = threshold;
    c->window = window;
    c->last_std = AEK_C(0.0);
    for (k = 0; k < AEK_STEP_WINDOW_MAX; k++) {
        c->buf[k] = AEK_C(0.0);
    }
    c->i = 0;
    c->n = 0;
    c->s = AEK_C(0.0);
    c->ss = AEK_C(0.0);
    c->shift = AEK_C(0.0);
    return AEK_CONDITIONS_OK;
}

int aek_step_condition_from_plan(aek_step_condition *c, const aek_end *e)
{
    /* max(2, int(round(c.over_ms / DRIVE_PERIOD_MS))) */
    const real window = py_round(e->over_ms / (real)AEK_DRIVE_PERIOD_MS);
    if (!isfinite(window)) {
        return AEK_CONDITIONS_E_ROUND;
    }
    if (window > (real)AEK_STEP_WINDOW_MAX) {
        return AEK_CONDITIONS_E_WINDOW; /* Python would build it */
    }
    return aek_step_condition_init(c, e->above, window > AEK_C(2.0) ? (int)window : 2);
}

void aek_step_condition_start(aek_step_condition *c, const aek_state *s)
{
    int k;
    (void)s;
    c->i = 0;
    c->n = 0;
    c->s = AEK_C(0.0);
    c->ss = AEK_C(0.0);
    c->last_std = AEK_C(0.0);
    for (k = 0; k < c->window; k++) {
        c->buf[k] = AEK_C(0.0);
    }
}

real aek_step_condition_add(aek_step_condition *c, real sample)
{
    const int n_win = c->window;
    int i;
    real v, old, mean, var;
    if (c->n == 0) {
        c->shift = sample;
    }
    v = sample - c->shift;
    i = c->i;
    old = c->buf[i];
    c->buf[i] = v;
    c->s += v - old;
    c->ss += v * v - old * old;
    i += 1;
    if (i == n_win) {
        i = 0;
        c->s = sum_in_order(c->buf, n_win);
        c->ss = sum_of_squares_in_order(c->buf, n_win);
    }
    c->i = i;
    if (c->n < n_win) {
        c->n += 1;
        if (c->n < n_win) {
            return AEK_C(0.0);
        }
    }
    mean = c->s / (real)n_win;
    var = c->ss / (real)n_win - mean * mean;
    c->last_std = var > AEK_C(0.0) ? AEK_SQRT(var) : AEK_C(0.0);
    return c->last_std;
}

int aek_step_condition_check(aek_step_condition *c, const aek_state *s)
{
    return aek_step_condition_add(c, s->gyro) > c->threshold;
}

/* ---- TurnedCondition -------------------------------------------------------------------------- */

void aek_turned_condition_init(aek_turned_condition *c, real deg)
{
    c->deg = AEK_FABS(deg);
    c->h0 = AEK_C(0.0);
}

int aek_turned_condition_from_plan(aek_turned_condition *c, const aek_end *e)
{
    aek_turned_condition_init(c, e->angle_deg);
    return AEK_CONDITIONS_OK;
}

void aek_turned_condition_start(aek_turned_condition *c, const aek_state *s)
{
    c->h0 = s->heading;
}

int aek_turned_condition_check(const aek_turned_condition *c, const aek_state *s)
{
    return AEK_FABS(s->heading - c->h0) >= c->deg;
}

/* ---- SonarCondition --------------------------------------------------------------------------- */

void aek_sonar_condition_init(aek_sonar_condition *c, real mm)
{
    c->mm = mm;
}

int aek_sonar_condition_from_plan(aek_sonar_condition *c, const aek_end *e)
{
    aek_sonar_condition_init(c, e->below_mm);
    return AEK_CONDITIONS_OK;
}

int aek_sonar_condition_check(const aek_sonar_condition *c, const aek_state *s)
{
    return s->sonar_mm < c->mm;
}

/* ---- PitchCondition --------------------------------------------------------------------------- */

void aek_pitch_condition_init(aek_pitch_condition *c, real above_deg, real hold_ms)
{
    c->above_deg = AEK_FABS(above_deg);
    c->hold_ms = hold_ms;
    c->since = -1;
}

int aek_pitch_condition_from_plan(aek_pitch_condition *c, const aek_end *e)
{
    aek_pitch_condition_init(c, e->above_deg, e->hold_ms);
    return AEK_CONDITIONS_OK;
}

void aek_pitch_condition_start(aek_pitch_condition *c, const aek_state *s)
{
    (void)s;
    c->since = -1;
}

int aek_pitch_condition_check(aek_pitch_condition *c, const aek_state *s)
{
    if (AEK_FABS(s->pitch) <= c->above_deg) { /* not `>`: a NaN pitch goes on, as in Python */
        c->since = -1;
        return 0;
    }
    if (c->since < 0) {
        c->since = s->time_ms;
    }
    /* Python compares the int difference with the float exactly; with real = double the
     * conversion is exact (the difference of two int32 is below 2^33) */
    return (real)((int64_t)s->time_ms - (int64_t)c->since) >= c->hold_ms;
}

/* ---- Condition -------------------------------------------------------------------------------- */

int aek_condition_from_plan(aek_condition *c, const aek_end *e)
{
    int rc;
    switch (e->kind) {
    case AEK_END_AREA:
        rc = aek_area_condition_from_plan(&c->u.area, e);
        break;
    case AEK_END_DISTANCE:
        rc = aek_distance_condition_from_plan(&c->u.distance, e);
        break;
    case AEK_END_TIME:
        rc = aek_time_condition_from_plan(&c->u.time, e);
        break;
    case AEK_END_COLOR:
        rc = aek_color_condition_from_plan(&c->u.color, e);
        break;
    case AEK_END_STEP:
        rc = aek_step_condition_from_plan(&c->u.step, e);
        break;
    case AEK_END_TURNED:
        rc = aek_turned_condition_from_plan(&c->u.turned, e);
        break;
    case AEK_END_SONAR:
        rc = aek_sonar_condition_from_plan(&c->u.sonar, e);
        break;
    case AEK_END_PITCH:
        rc = aek_pitch_condition_from_plan(&c->u.pitch, e);
        break;
    default:
        return AEK_CONDITIONS_E_KIND;
    }
    if (rc == AEK_CONDITIONS_OK) {
        c->kind = e->kind;
    }
    return rc;
}

void aek_condition_start(aek_condition *c, const aek_state *s)
{
    switch (c->kind) {
    case AEK_END_DISTANCE:
        aek_distance_condition_start(&c->u.distance, s);
        break;
    case AEK_END_TIME:
        aek_time_condition_start(&c->u.time, s);
        break;
    case AEK_END_COLOR:
        aek_color_condition_start(&c->u.color, s);
        break;
    case AEK_END_STEP:
        aek_step_condition_start(&c->u.step, s);
        break;
    case AEK_END_TURNED:
        aek_turned_condition_start(&c->u.turned, s);
        break;
    case AEK_END_PITCH:
        aek_pitch_condition_start(&c->u.pitch, s);
        break;
    default: /* area, sonar: Condition.start takes nothing */
        break;
    }
}

int aek_condition_check(aek_condition *c, const aek_state *s)
{
    switch (c->kind) {
    case AEK_END_AREA:
        return aek_area_condition_check(&c->u.area, s);
    case AEK_END_DISTANCE:
        return aek_distance_condition_check(&c->u.distance, s);
    case AEK_END_TIME:
        return aek_time_condition_check(&c->u.time, s);
    case AEK_END_COLOR:
        return aek_color_condition_check(&c->u.color, s);
    case AEK_END_STEP:
        return aek_step_condition_check(&c->u.step, s);
    case AEK_END_TURNED:
        return aek_turned_condition_check(&c->u.turned, s);
    case AEK_END_SONAR:
        return aek_sonar_condition_check(&c->u.sonar, s);
    case AEK_END_PITCH:
        return aek_pitch_condition_check(&c->u.pitch, s);
    default:
        return 0;
    }
}

uint32_t aek_condition_kind_reads(int kind)
{
    switch (kind) {
    case AEK_END_AREA:
        return AEK_READS_X | AEK_READS_Y;
    case AEK_END_DISTANCE:
        return AEK_READS_DISTANCE;
    case AEK_END_TIME:
        return AEK_READS_TIME_MS;
    case AEK_END_COLOR:
        return AEK_READS_COLOR;
    case AEK_END_STEP:
        return AEK_READS_GYRO;
    case AEK_END_TURNED:
        return AEK_READS_HEADING;
    case AEK_END_SONAR:
        return AEK_READS_SONAR_MM;
    case AEK_END_PITCH:
        return AEK_READS_PITCH | AEK_READS_TIME_MS;
    default:
        return 0;
    }
}

uint32_t aek_condition_reads(const aek_condition *c)
{
    return aek_condition_kind_reads(c->kind);
}

const char *aek_end_kind_name(int kind)
{
    switch (kind) {
    case AEK_END_AREA:
        return "area";
    case AEK_END_DISTANCE:
        return "distance";
    case AEK_END_TIME:
        return "time";
    case AEK_END_COLOR:
        return "color";
    case AEK_END_STEP:
        return "step";
    case AEK_END_TURNED:
        return "turned";
    case AEK_END_SONAR:
        return "sonar";
    case AEK_END_PITCH:
        return "pitch";
    default:
        return NULL;
    }
}

/* ---- ConditionSet ----------------------------------------------------------------------------- */

int aek_condition_set_init(aek_condition_set *set, const aek_end *ends, int n)
{
    int i, rc;
    set->n = 0;
    if (n < 0 || n > AEK_CONDITIONS_MAX) {
        return AEK_CONDITIONS_E_TOO_MANY;
    }
    for (i = 0; i < n; i++) {
        rc = aek_condition_from_plan(&set->conditions[i], &ends[i]);
        if (rc != AEK_CONDITIONS_OK) {
            return rc;
        }
    }
    set->n = n;
    return AEK_CONDITIONS_OK;
}

uint32_t aek_condition_set_reads(const aek_condition_set *set)
{
    uint32_t seen = 0;
    int i;
    for (i = 0; i < set->n; i++) {
        seen |= aek_condition_reads(&set->conditions[i]);
    }
    return seen;
}

void aek_condition_set_start(aek_condition_set *set, const aek_state *s)
{
    int i;
    for (i = 0; i < set->n; i++) {
        aek_condition_start(&set->conditions[i], s);
    }
}

int aek_condition_set_check(aek_condition_set *set, const aek_state *s)
{
    int fired = -1;
    int i;
    for (i = 0; i < set->n; i++) {
        /* the check first: every condition is evaluated, even after one has fired */
        if (aek_condition_check(&set->conditions[i], s) && fired < 0) {
            fired = i;
        }
    }
    return fired;
}

size_t aek_end_sizeof(void) { return sizeof(aek_end); }
size_t aek_condition_sizeof(void) { return sizeof(aek_condition); }
size_t aek_condition_set_sizeof(void) { return sizeof(aek_condition_set); }
