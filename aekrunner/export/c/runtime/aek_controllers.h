/* Per-block drive controllers: a port of aekrunner/runtime/controllers.py.
 *
 * Each controller turns sensor state into the drive commands `forward` and `turn`, with the
 * Python's lifecycle: start(state) at block start, update(state) every drive tick (writes
 * state->forward and state->turn), stop(state) at block end; `finished` is set when a controller
 * has reached its own goal (only a turn has one). One struct per Python class, one function per
 * Python method, same names prefixed aek_ (LineTrace -> aek_line_trace, NavigateTo ->
 * aek_navigate_to, Turn -> aek_turn, Straight -> aek_straight, Scan -> aek_scan, Ramped ->
 * aek_ramped; Stop has no state). `aek_controller` is any of them, optionally inside a speed ramp,
 * as interpret.py's start_block builds it from a block's method and ramp (aek_controller_from_plan).
 *
 * Sign conventions as in Python: a positive turn turns LEFT (counter-clockwise); heading errors
 * are target minus current, wrapped to [-180, 180) where the Python wraps them.
 *
 * Built with AEK_REAL_DOUBLE and -ffp-contract=off (see aek_real.h), every result equals the
 * Python one bit for bit: the same floating-point operations in the same order; atan2 is CPython's
 * math.atan2 (its special cases, then libm's atan2). Where the Python raises, the functions
 * return an error code, having changed exactly what the Python code had changed before raising.
 * tests/export/test_c_controllers.py checks it. No heap, no I/O, no mutable global state.
 */
#ifndef AEK_CONTROLLERS_H
#define AEK_CONTROLLERS_H

#include "aek_partition.h"
#include "aek_real.h"
#include "aek_state.h"

/* Return codes. */
#define AEK_CONTROLLER_OK 0
#define AEK_CONTROLLER_E_KIND 1      /* unknown method kind (Python: KeyError in CONTROLLERS) */
#define AEK_CONTROLLER_E_EDGE 2      /* a trace's edge neither left nor right (ValueError) */
#define AEK_CONTROLLER_E_DIRECTION 3 /* a scan's direction neither +1 nor -1 (ValueError) */
#define AEK_CONTROLLER_E_RAMP 4      /* a ramp's `over` not above 0, NaN too (ValueError) */
#define AEK_CONTROLLER_E_NO_SPEED 5  /* set_speed on a controller without one: a stop, or the
                                      * Ramped wrapper itself (NotImplementedError) */
#define AEK_CONTROLLER_E_DOMAIN 6    /* wrap180 of an infinite or NaN angle (math.floor raises
                                      * OverflowError or ValueError) */

/* ---- the plan's drive methods, the table format of an exported plan ---------------------------
 * plan.py's Method dataclasses, field for field in plan units (mm, degrees, raw light; speeds and
 * gains as the strategy wrote them). Kinds are stored as int, not as the enum type, so that the
 * layout does not depend on a compiler's enum size (-fshort-enums). */

typedef enum {
    AEK_METHOD_TRACE = 0,
    AEK_METHOD_NAVIGATE = 1,
    AEK_METHOD_TURN = 2,
    AEK_METHOD_STRAIGHT = 3,
    AEK_METHOD_STOP = 4,
    AEK_METHOD_SCAN = 5
} aek_method_kind;

/* Trace.edge and Scan.direction ("left" | "right"); SpeedRamp.by ("distance" | "time"). */
#define AEK_EDGE_LEFT 0
#define AEK_EDGE_RIGHT 1
#define AEK_DIRECTION_LEFT 0
#define AEK_DIRECTION_RIGHT 1
#define AEK_RAMP_BY_DISTANCE 0
#define AEK_RAMP_BY_TIME 1

/* plan.Trace */
typedef struct {
    int edge; /* AEK_EDGE_*; anything else is refused by from_plan, as Python refuses it */
    real speed;
    real p;
    real i;
    real d;
    real target;
} aek_trace_method;

/* plan.Navigate (its `i` is the plan's; NavigateTo does not use it, as in Python) */
typedef struct {
    real x;
    real y;
    real speed;
    real p;
    real i;
    real d;
} aek_navigate_method;

/* plan.Turn */
typedef struct {
    int relative;
    real angle_deg;
    real speed;
    real tolerance_deg;
    real p;
} aek_turn_method;

/* plan.Straight */
typedef struct {
    real speed;
    real p;
    real d;
} aek_straight_method;

/* plan.Scan; the windows' names stay with the exporter, in the same order as `detect` */
typedef struct {
    int direction; /* AEK_DIRECTION_LEFT, else right (Python: 1 if "left" else -1) */
    real speed;
    real range_mm;
    const aek_window *detect;
    int n_detect;
} aek_scan_method;

/* plan.Method: its kind, its label (may be NULL; no controller reads it) and the fields of its
 * kind (plan.Stop has none). */
typedef struct {
    int kind; /* aek_method_kind */
    const char *label;
    union {
        aek_trace_method trace;
        aek_navigate_method navigate;
        aek_turn_method turn;
        aek_straight_method straight;
        aek_scan_method scan;
    } as;
} aek_method;

/* plan.SpeedRamp */
typedef struct {
    real to;
    real over; /* mm or ms */
    int by;    /* AEK_RAMP_BY_DISTANCE, else by time (Python: by_distance = by == "distance") */
} aek_ramp;

/* Method.ends_itself: 1 for a turn (the interpreter adds its `Reached` end), else 0. */
int aek_method_ends_itself(const aek_method *m);

/* ---- the controllers, field for field as the Python classes' slots ---------------------------- */

/* LineTrace: PD (optionally PID) line trace on one edge of the line, at a fixed forward speed. */
typedef struct {
    real speed;
    real target;
    real p;
    real i;
    real d;
    real edge_sign; /* +1.0 on the left edge, -1.0 on the right */
    int polarity;   /* the light sensor's: +1 when darker reads higher */
    real turn_limit;
    real prev;      /* _prev: the error of the last update */
    real sum;       /* _sum: the I term's running sum of errors */
    int fresh;      /* _fresh: no update since start */
} aek_line_trace;

/* NavigateTo: drive toward a point, PD on the bearing error to it. */
typedef struct {
    real tx;
    real ty;
    real speed;
    real p;
    real d;
    real turn_limit;
    real prev;
    int fresh;
} aek_navigate_to;

/* Turn: spin in place to an absolute heading, or by a relative angle, within a tolerance. */
typedef struct {
    real angle;
    int relative;
    real speed; /* abs() of the speed given */
    real tolerance;
    real p;
    int finished;
    real goal;  /* _goal */
} aek_turn;

/* Straight: hold the heading the block started with. */
typedef struct {
    real speed;
    real p;
    real d;
    real turn_limit;
    real hold;
    real prev;
} aek_straight;

/* Scan: spin in place while the partition search records sonar hits. */
typedef struct {
    real speed; /* abs() of the speed given */
    int direction; /* +1 left (CCW), -1 right (CW) */
} aek_scan;

/* Ramped's own fields: the speed goes from start_speed at the block's start to `to` after `over`
 * mm on the odometer (by_distance) or `over` ms, linearly, then holds. Its inner controller is the
 * aek_controller's (a ramp never wraps a ramp). */
typedef struct {
    real start_speed;
    real to;
    real over;
    int by_distance;
    int finished;
    real at0; /* _at0: the odometer or the clock at start */
} aek_ramped;

/* A block's controller: the controller of the method's kind, inside a ramp when `ramped`. */
typedef struct {
    int kind;   /* aek_method_kind of the inner controller */
    int ramped; /* 1: Ramped(inner, ...), whose `finished` is ramp.finished */
    aek_ramped ramp;
    union {
        aek_line_trace trace;
        aek_navigate_to navigate;
        aek_turn turn;
        aek_straight straight;
        aek_scan scan;
    } as;
} aek_controller;

/* ---- one function per Python method ----------------------------------------------------------- */

/* The default turn limit of LineTrace, NavigateTo and Straight (from_plan uses it). */
#define AEK_TURN_LIMIT 100.0

/* LineTrace(speed, target, p, d, i=, edge=, polarity=, turn_limit=); edge AEK_EDGE_*.
 * AEK_CONTROLLER_E_EDGE (and *t untouched) for another edge. */
int aek_line_trace_init(aek_line_trace *t, real speed, real target, real p, real d, real i, int edge,
                        int polarity, real turn_limit);
void aek_line_trace_start(aek_line_trace *t, const aek_state *s);
void aek_line_trace_set_speed(aek_line_trace *t, real speed);
void aek_line_trace_update(aek_line_trace *t, aek_state *s);

/* NavigateTo(x, y, speed, p, d, turn_limit=) */
void aek_navigate_to_init(aek_navigate_to *n, real x, real y, real speed, real p, real d,
                          real turn_limit);
void aek_navigate_to_start(aek_navigate_to *n, const aek_state *s);
/* NavigateTo.bearing_error into *out; AEK_CONTROLLER_E_DOMAIN (*out untouched) where Python raises */
int aek_navigate_to_bearing_error(const aek_navigate_to *n, const aek_state *s, real *out);
void aek_navigate_to_set_speed(aek_navigate_to *n, real speed);
int aek_navigate_to_update(aek_navigate_to *n, aek_state *s);

/* Turn(angle, speed, relative=, tolerance=, p=) */
void aek_turn_init(aek_turn *t, real angle, real speed, int relative, real tolerance, real p);
void aek_turn_start(aek_turn *t, const aek_state *s);
/* Turn.error into *out; AEK_CONTROLLER_E_DOMAIN (*out untouched) where Python raises */
int aek_turn_error(const aek_turn *t, const aek_state *s, real *out);
void aek_turn_set_speed(aek_turn *t, real speed);
int aek_turn_update(aek_turn *t, aek_state *s);

/* Straight(speed, p, d, turn_limit=) */
void aek_straight_init(aek_straight *st, real speed, real p, real d, real turn_limit);
void aek_straight_start(aek_straight *st, const aek_state *s);
void aek_straight_set_speed(aek_straight *st, real speed);
void aek_straight_update(aek_straight *st, aek_state *s);

/* Stop.update (Stop has no state and no speed) */
void aek_stop_update(aek_state *s);

/* Scan(speed, direction); AEK_CONTROLLER_E_DIRECTION (and *sc untouched) unless direction is +-1.
 * scan_seq counts on past INT32_MAX by wrapping round (Python's int has no end). */
int aek_scan_init(aek_scan *sc, real speed, int direction);
void aek_scan_start(aek_scan *sc, aek_state *s);
void aek_scan_set_speed(aek_scan *sc, real speed);
void aek_scan_update(const aek_scan *sc, aek_state *s);
void aek_scan_stop(const aek_scan *sc, aek_state *s);

/* Ramped(inner, start, to, over, by_distance)'s own fields; AEK_CONTROLLER_E_RAMP (and *r
 * untouched) unless over > 0. Its start and update are aek_controller_start/_update. */
int aek_ramped_init(aek_ramped *r, real start, real to, real over, int by_distance);
/* Ramped._at: the odometer (mm) or the clock (ms) */
real aek_ramped_at(const aek_ramped *r, const aek_state *s);

/* ---- a block's controller: the Controller interface ------------------------------------------- */

/* Stop(): the drive task's controller before the first block. */
void aek_controller_init_stop(aek_controller *c);

/* CONTROLLERS[m.kind].from_plan(m, polarity), wrapped in Ramped(controller, m.speed (0 for a
 * stop), ramp.to, ramp.over, by_distance=ramp.by == distance) when ramp is not NULL, as
 * Interpreter.start_block does. On an error (E_KIND, E_EDGE, E_RAMP, in Python's order) *c is a
 * plain stop. */
int aek_controller_from_plan(aek_controller *c, const aek_method *m, const aek_ramp *ramp,
                             int polarity);

/* Controller.start. Not const: a scan marks a new scan in the state. A ramped stop returns
 * AEK_CONTROLLER_E_NO_SPEED (Ramped.start raises in set_speed, after taking at0). */
int aek_controller_start(aek_controller *c, aek_state *s);

/* Controller.update: writes s->forward and s->turn (or returns an error before writing them). */
int aek_controller_update(aek_controller *c, aek_state *s);

/* Controller.stop */
void aek_controller_stop(aek_controller *c, aek_state *s);

/* Controller.set_speed; AEK_CONTROLLER_E_NO_SPEED for a stop and for a ramped controller
 * (Ramped has no set_speed of its own, as in Python). */
int aek_controller_set_speed(aek_controller *c, real speed);

/* Controller.finished: 1 when it has reached its own goal (only a turn has one); what the
 * interpreter's `Reached` end condition checks. */
int aek_controller_finished(const aek_controller *c);

#endif
