/* End conditions of a block, and the condition set that reports which one fired.
 *
 * A port of aekrunner/runtime/conditions.py, one struct per Python class and one function per
 * method (AreaCondition -> aek_area_condition, ..., ConditionSet -> aek_condition_set). With
 * AEK_REAL_DOUBLE and no floating-point contraction (see aek_real.h) every value and every answer
 * is the Python runtime's, bit for bit: the floating-point operations are the same, in the same
 * order. tests/export/test_c_conditions.py checks it.
 *
 * The plan's end conditions come as a table of `aek_end` (the exporter emits it as constant data):
 * one struct holds the fields of every kind, in plan units, and `kind` says which are meant.
 *
 * Lifecycle, as in Python: init (from the plan's table) when the block is set, `start` when the
 * block starts (takes the reference values from the state: start time, distance, heading; clears
 * windows and counters), then `check` every drive tick. Checks are level-triggered: an area that
 * already contains the robot at block start fires on the first tick. The set evaluates every
 * condition on every tick, so windows and counters stay current, and returns the index of the
 * first that holds, in declaration order, or -1.
 *
 * Not here: the interpreter's implicit `Reached` condition (interpret.py), which reads the
 * controller's `finished` flag. No heap, no I/O, no recursion, no mutable global state.
 */
#ifndef AEK_CONDITIONS_H
#define AEK_CONDITIONS_H

#include <stddef.h>
#include <stdint.h>

#include "aek_geometry.h"
#include "aek_real.h"
#include "aek_state.h"

/* DRIVE_PERIOD_MS: the drive task's period. Conditions are checked on its ticks, so windows count
 * its samples (a step condition's `over_ms` becomes a number of samples with it). */
#ifndef AEK_DRIVE_PERIOD_MS
#define AEK_DRIVE_PERIOD_MS 4
#endif

/* Most conditions of one block (one condition set). */
#ifndef AEK_CONDITIONS_MAX
#define AEK_CONDITIONS_MAX 16
#endif

/* Most samples of a step condition's window: 1250 covers the language's longest `over 5000 ms`
 * at AEK_DRIVE_PERIOD_MS. The window is inline (no heap), so every aek_condition is about this
 * many reals large; a robot build may define a smaller maximum (the exporter knows the plan's
 * longest window), and must then compile every file with the same definition. */
#ifndef AEK_STEP_WINDOW_MAX
#define AEK_STEP_WINDOW_MAX 1250
#endif

/* Return codes. Where Python raises, the C returns the code and leaves the object unset. */
#define AEK_CONDITIONS_OK 0
#define AEK_CONDITIONS_E_KIND (-1)     /* kind not one of aek_end_kind */
#define AEK_CONDITIONS_E_AREA (-2)     /* the area is refused: unknown shape, radius not >= 0,
                                        * fewer than 3 or more than AEK_POLYGON_MAX corners (the
                                        * plan's CircleArea / PolygonArea raise ValueError) */
#define AEK_CONDITIONS_E_COLOR (-3)    /* colour code not one of aek_light.h's (ValueError) */
#define AEK_CONDITIONS_E_SAMPLES (-4)  /* samples < 1 (ValueError) */
#define AEK_CONDITIONS_E_WINDOW (-5)   /* window < 2 (ValueError) or > AEK_STEP_WINDOW_MAX (C only) */
#define AEK_CONDITIONS_E_ROUND (-6)    /* time_ms or over_ms / 4 infinite or NaN: Python's round()
                                        * raises OverflowError / ValueError */
#define AEK_CONDITIONS_E_TOO_MANY (-7) /* more than AEK_CONDITIONS_MAX conditions, or n < 0 */

/* The kinds, in the order of conditions.py's CONDITIONS (and plan.END_CONDITIONS). */
typedef enum {
    AEK_END_AREA = 0,
    AEK_END_DISTANCE = 1,
    AEK_END_TIME = 2,
    AEK_END_COLOR = 3,
    AEK_END_STEP = 4,
    AEK_END_TURNED = 5,
    AEK_END_SONAR = 6,
    AEK_END_PITCH = 7
} aek_end_kind;
#define AEK_END_KINDS 8

/* Branch.index: an item index of the plan, or one of these (FINISH and ABORT as in plan.py). */
#define AEK_BRANCH_FINISH (-1)
#define AEK_BRANCH_ABORT (-2)
#define AEK_BRANCH_NEXT (-3) /* no branch (Python None): go on to the block's next item */

/* The shapes of a plan area (field.py's RectArea, CircleArea, PolygonArea). */
typedef enum {
    AEK_AREA_RECT = 0,
    AEK_AREA_CIRCLE = 1,
    AEK_AREA_POLYGON = 2
} aek_area_shape;

/* A plan area as the parameters that aek_region is built from (mm). Only the fields of `shape`
 * are read. A polygon's corners are read only by init (aek_region copies them), so they may be
 * constant data or the caller's temporary arrays. */
typedef struct {
    int shape;     /* an aek_area_shape */
    real x1;       /* rectangle: two opposite corners (x1, y1), (x2, y2) */
    real y1;
    real x2;
    real y2;
    real cx;       /* circle: centre and radius */
    real cy;
    real r;
    int n;         /* polygon: n corners (xs[i], ys[i]) in order */
    const real *xs;
    const real *ys;
} aek_area;

/* One end condition of the plan (plan.py's AreaEnd .. PitchEnd), as the exporter emits it. One
 * struct for every kind: `kind` says which fields are meant, the others are ignored. The plan's
 * `text` and `line` stay in Python (the index of the end in its block names it). */
typedef struct {
    int kind;         /* an aek_end_kind */
    int branch;       /* Branch.index: an item index, AEK_BRANCH_FINISH / _ABORT / _NEXT */
    aek_area area;    /* AreaEnd.area */
    real distance_mm; /* DistanceEnd.distance_mm */
    real time_ms;     /* TimeEnd.time_ms (rounded half to even to whole ms at init) */
    int color;        /* ColorEnd.color as its code: AEK_LIGHT_WHITE .. AEK_LIGHT_BLUE (aek_light.h) */
    int samples;      /* ColorEnd.samples */
    real above;       /* StepEnd.above: gyro standard deviation, raw gyro units */
    real over_ms;     /* StepEnd.over_ms */
    real angle_deg;   /* TurnedEnd.angle_deg */
    real below_mm;    /* SonarEnd.below_mm */
    real above_deg;   /* PitchEnd.above_deg */
    real hold_ms;     /* PitchEnd.hold_ms */
} aek_end;

/* Bits of a `reads` mask: the shared-state fields a condition reads. Bit k is the k-th field of
 * state.py's FIELDS (aek_state's order); a mask has no order, Python's tuple has. */
#define AEK_READS_TIME_MS (UINT32_C(1) << 0)
#define AEK_READS_GYRO (UINT32_C(1) << 4)
#define AEK_READS_PITCH (UINT32_C(1) << 6)
#define AEK_READS_X (UINT32_C(1) << 13)
#define AEK_READS_Y (UINT32_C(1) << 14)
#define AEK_READS_HEADING (UINT32_C(1) << 15)
#define AEK_READS_DISTANCE (UINT32_C(1) << 16)
#define AEK_READS_COLOR (UINT32_C(1) << 24)
#define AEK_READS_SONAR_MM (UINT32_C(1) << 28)

/* AreaCondition: the estimated (x, y) lies in the area. (Python also keeps the plan's `area`;
 * the C keeps only its region.) */
typedef struct {
    aek_region region; /* _region */
} aek_area_condition;

/* DistanceCondition: travelled `mm` since block start, either way (signed odometer). */
typedef struct {
    real mm;
    real d0; /* _d0: the odometer at block start */
} aek_distance_condition;

/* TimeCondition: `ms` of time since block start. Python's `ms` is an unbounded int; here it is
 * clamped to +-2^40 at init, which changes no answer: two int32 clocks differ by less than 2^33. */
typedef struct {
    int64_t ms;
    int32_t t0; /* _t0: time_ms at block start */
} aek_time_condition;

/* ColorCondition: the classified colour equals `color` for `samples` checks in a row. `run`
 * (Python's unbounded `_run`) stops at INT32_MAX, which changes no answer. */
typedef struct {
    int color;
    int samples;
    int32_t run; /* _run */
} aek_color_condition;

/* StepCondition: the population standard deviation of the gyro over the last `window` samples
 * exceeds `threshold`. A ring of samples shifted by the first one seen after start, with a
 * running sum and sum of squares, recomputed left to right once per lap of the ring. */
typedef struct {
    real threshold;
    int window;
    real last_std;
    int i;      /* _i: next slot of the ring */
    int n;      /* _n: samples since start, at most window */
    real s;     /* _s: sum of the shifted samples in the ring */
    real ss;    /* _ss: sum of their squares */
    real shift; /* _shift: the first sample after start (not reset by start, as in Python) */
    real buf[AEK_STEP_WINDOW_MAX]; /* _buf: its first `window` entries are the ring */
} aek_step_condition;

/* TurnedCondition: the heading changed by at least `deg` (either way) since block start. */
typedef struct {
    real deg; /* abs() of the plan's angle */
    real h0;  /* _h0 */
} aek_turned_condition;

/* SonarCondition: the sonar reads less than `mm` (no echo is infinity: never). */
typedef struct {
    real mm;
} aek_sonar_condition;

/* PitchCondition: |pitch| > above_deg, held for at least hold_ms. */
typedef struct {
    real above_deg; /* abs() of the plan's angle */
    real hold_ms;
    int32_t since;  /* _since: time_ms when the lean began, -1 when not leaning */
} aek_pitch_condition;

/* Condition: one of the kinds above, `kind` saying which member of `u` it is. */
typedef struct {
    int kind; /* an aek_end_kind */
    union {
        aek_area_condition area;
        aek_distance_condition distance;
        aek_time_condition time;
        aek_color_condition color;
        aek_step_condition step;
        aek_turned_condition turned;
        aek_sonar_condition sonar;
        aek_pitch_condition pitch;
    } u;
} aek_condition;

/* ConditionSet: a block's conditions, in declaration order; any one ends the block. */
typedef struct {
    int n; /* conditions in use */
    aek_condition conditions[AEK_CONDITIONS_MAX];
} aek_condition_set;

/* ---- AreaCondition ---- */
/* AreaCondition(area): AEK_CONDITIONS_E_AREA if the area is refused. */
int aek_area_condition_init(aek_area_condition *c, const aek_area *area);
/* AreaCondition.rect(x1, y1, x2, y2): always AEK_CONDITIONS_OK. */
int aek_area_condition_rect(aek_area_condition *c, real x1, real y1, real x2, real y2);
/* AreaCondition.circle(cx, cy, radius): AEK_CONDITIONS_E_AREA unless radius >= 0. */
int aek_area_condition_circle(aek_area_condition *c, real cx, real cy, real radius);
int aek_area_condition_from_plan(aek_area_condition *c, const aek_end *e);
int aek_area_condition_check(const aek_area_condition *c, const aek_state *s);

/* ---- DistanceCondition ---- */
void aek_distance_condition_init(aek_distance_condition *c, real mm);
int aek_distance_condition_from_plan(aek_distance_condition *c, const aek_end *e);
void aek_distance_condition_start(aek_distance_condition *c, const aek_state *s);
int aek_distance_condition_check(const aek_distance_condition *c, const aek_state *s);

/* ---- TimeCondition ---- */
void aek_time_condition_init(aek_time_condition *c, int64_t ms);
/* from_plan: ms = round(time_ms), half to even; AEK_CONDITIONS_E_ROUND if not finite. */
int aek_time_condition_from_plan(aek_time_condition *c, const aek_end *e);
void aek_time_condition_start(aek_time_condition *c, const aek_state *s);
int aek_time_condition_check(const aek_time_condition *c, const aek_state *s);

/* ---- ColorCondition ---- */
/* ColorCondition(color, samples) with a colour code (Python does not check an int colour
 * either): AEK_CONDITIONS_E_SAMPLES if samples < 1. */
int aek_color_condition_init(aek_color_condition *c, int color, int samples);
/* from_plan: the colour must be a known code (Python: a known name), else E_COLOR. */
int aek_color_condition_from_plan(aek_color_condition *c, const aek_end *e);
void aek_color_condition_start(aek_color_condition *c, const aek_state *s);
int aek_color_condition_check(aek_color_condition *c, const aek_state *s);

/* ---- StepCondition ---- */
/* StepCondition(threshold, window): AEK_CONDITIONS_E_WINDOW unless 2 <= window <= MAX. */
int aek_step_condition_init(aek_step_condition *c, real threshold, int window);
/* from_plan: window = max(2, round(over_ms / AEK_DRIVE_PERIOD_MS)), half to even. */
int aek_step_condition_from_plan(aek_step_condition *c, const aek_end *e);
void aek_step_condition_start(aek_step_condition *c, const aek_state *s);
/* StepCondition.add: push one gyro sample; the window's standard deviation (0 until full). */
real aek_step_condition_add(aek_step_condition *c, real sample);
int aek_step_condition_check(aek_step_condition *c, const aek_state *s);

/* ---- TurnedCondition ---- */
void aek_turned_condition_init(aek_turned_condition *c, real deg);
int aek_turned_condition_from_plan(aek_turned_condition *c, const aek_end *e);
void aek_turned_condition_start(aek_turned_condition *c, const aek_state *s);
int aek_turned_condition_check(const aek_turned_condition *c, const aek_state *s);

/* ---- SonarCondition (no start: Condition.start does nothing) ---- */
void aek_sonar_condition_init(aek_sonar_condition *c, real mm);
int aek_sonar_condition_from_plan(aek_sonar_condition *c, const aek_end *e);
int aek_sonar_condition_check(const aek_sonar_condition *c, const aek_state *s);

/* ---- PitchCondition ---- */
void aek_pitch_condition_init(aek_pitch_condition *c, real above_deg, real hold_ms);
int aek_pitch_condition_from_plan(aek_pitch_condition *c, const aek_end *e);
void aek_pitch_condition_start(aek_pitch_condition *c, const aek_state *s);
int aek_pitch_condition_check(aek_pitch_condition *c, const aek_state *s);

/* ---- Condition: dispatch on kind ---- */
/* CONDITIONS[e.kind].from_plan(e): AEK_CONDITIONS_E_KIND for an unknown kind, else the kind's
 * from_plan code. */
int aek_condition_from_plan(aek_condition *c, const aek_end *e);
void aek_condition_start(aek_condition *c, const aek_state *s);
/* check: 1 if the condition holds, else 0 (0 for an unknown kind). */
int aek_condition_check(aek_condition *c, const aek_state *s);
/* Condition.reads of a kind, as AEK_READS_* bits (0 for an unknown kind). */
uint32_t aek_condition_kind_reads(int kind);
uint32_t aek_condition_reads(const aek_condition *c);
/* Condition.kind: "area", "distance", ...; NULL for an unknown kind. */
const char *aek_end_kind_name(int kind);

/* ---- ConditionSet ---- */
/* ConditionSet([from_plan(e) for e in ends[0..n-1]]); ends may be NULL when n == 0. On an error
 * (the first refused end's code, or AEK_CONDITIONS_E_TOO_MANY) the set is left empty. */
int aek_condition_set_init(aek_condition_set *set, const aek_end *ends, int n);
/* ConditionSet.reads, as AEK_READS_* bits. */
uint32_t aek_condition_set_reads(const aek_condition_set *set);
void aek_condition_set_start(aek_condition_set *set, const aek_state *s);
/* The index of the first condition that holds, or -1. Every condition is evaluated. */
int aek_condition_set_check(aek_condition_set *set, const aek_state *s);

/* Struct sizes, for bindings (the ctypes tests) to check their mirrors. */
size_t aek_end_sizeof(void);
size_t aek_condition_sizeof(void);
size_t aek_condition_set_sizeof(void);

#endif
