/* Drive controllers; see aek_controllers.h. Expressions keep the Python code's order of operations. */
#include "aek_controllers.h"

#include <float.h>
#include <math.h>

#include "aek_geometry.h"

/* Bit-identity with Python needs each operation rounded once to double: no x87 excess precision. */
#if defined(AEK_REAL_DOUBLE) && defined(FLT_EVAL_METHOD) && FLT_EVAL_METHOD != 0
#error "the host build needs FLT_EVAL_METHOD == 0 (SSE2, not x87) to match Python bit for bit"
#endif

#ifdef AEK_REAL_DOUBLE
#define AEK_C(x) x
#define AEK_FABS fabs
#define AEK_ATAN2 atan2
#define AEK_COPYSIGN copysign
#else
#define AEK_C(x) x##F
#define AEK_FABS fabsf
#define AEK_ATAN2 atan2f
#define AEK_COPYSIGN copysignf
#endif

#define PI AEK_C(3.14159265358979323846) /* math.pi, CPython's Py_MATH_PI */
/* CPython's math.degrees(x) is x * radToDeg with radToDeg = 180.0 / pi: one constant */
#define RAD_TO_DEG (AEK_C(180.0) / PI)

/* Python's min(a, b): the first argument unless the second is strictly smaller (not fminf). */
static real py_min(real a, real b) { return b < a ? b : a; }

/* controllers._clamp */
static real clamp(real value, real limit)
{
    return value > limit ? limit : (value < -limit ? -limit : value);
}

/* CPython's math.atan2 (m_atan2 in Modules/mathmodule.c): its own answers for NaNs, infinities
 * and zeros, libm's atan2 for the rest, so that a libm's special cases cannot differ. */
static real py_atan2(real y, real x)
{
    if (isnan(x) || isnan(y)) {
        return x + y; /* Py_NAN; which NaN is not compared */
    }
    if (isinf(y)) {
        if (isinf(x)) {
            if (AEK_COPYSIGN(AEK_C(1.0), x) == AEK_C(1.0)) {
                return AEK_COPYSIGN(AEK_C(0.25) * PI, y); /* atan2(+-inf, +inf) == +-pi/4 */
            }
            return AEK_COPYSIGN(AEK_C(0.75) * PI, y); /* atan2(+-inf, -inf) == +-pi*3/4 */
        }
        return AEK_COPYSIGN(AEK_C(0.5) * PI, y); /* atan2(+-inf, x) == +-pi/2 for finite x */
    }
    if (isinf(x) || y == AEK_C(0.0)) {
        if (AEK_COPYSIGN(AEK_C(1.0), x) == AEK_C(1.0)) {
            return AEK_COPYSIGN(AEK_C(0.0), y); /* atan2(+-y, +inf) = atan2(+-0, +x) = +-0 */
        }
        return AEK_COPYSIGN(PI, y); /* atan2(+-y, -inf) = atan2(+-0, -x) = +-pi */
    }
    return AEK_ATAN2(y, x);
}

/* geometry.wrap180 as Python runs it: math.floor raises for an infinite or NaN quotient, which a
 * finite angle never gives (angle + 180.0 cannot overflow), so for exactly a non-finite angle. */
static int wrap180(real angle_deg, real *out)
{
    if (!isfinite(angle_deg)) {
        return AEK_CONTROLLER_E_DOMAIN;
    }
    *out = aek_wrap180(angle_deg);
    return AEK_CONTROLLER_OK;
}

int aek_method_ends_itself(const aek_method *m) { return m->kind == AEK_METHOD_TURN; }

/* ---- LineTrace ---------------------------------------------------------------------------------- */

int aek_line_trace_init(aek_line_trace *t, real speed, real target, real p, real d, real i, int edge,
                        int polarity, real turn_limit)
{
    if (edge != AEK_EDGE_LEFT && edge != AEK_EDGE_RIGHT) {
        return AEK_CONTROLLER_E_EDGE;
    }
    t->speed = speed;
    t->target = target;
    t->p = p;
    t->i = i;
    t->d = d;
    t->edge_sign = edge == AEK_EDGE_LEFT ? AEK_C(1.0) : AEK_C(-1.0);
    t->polarity = polarity;
    t->turn_limit = turn_limit;
    t->prev = AEK_C(0.0);
    t->sum = AEK_C(0.0);
    t->fresh = 1;
    return AEK_CONTROLLER_OK;
}

void aek_line_trace_start(aek_line_trace *t, const aek_state *s)
{
    (void)s;
    t->sum = AEK_C(0.0);
    t->fresh = 1;
}

void aek_line_trace_set_speed(aek_line_trace *t, real speed) { t->speed = speed; }

void aek_line_trace_update(aek_line_trace *t, aek_state *s)
{
    /* polarity * (light_smooth - target): Python turns the int into a double for the product */
    real e = (real)t->polarity * (s->light_smooth - t->target);
    real u;
    if (t->fresh) {
        t->prev = e;
        t->fresh = 0;
    }
    t->sum = t->sum + e;
    /* ((p * e) + (i * sum)) + (d * (e - prev)), left to right as Python adds */
    u = t->p * e + t->i * t->sum + t->d * (e - t->prev);
    t->prev = e;
    s->forward = t->speed;
    s->turn = t->edge_sign * clamp(u, t->turn_limit);
}

/* ---- NavigateTo --------------------------------------------------------------------------------- */

void aek_navigate_to_init(aek_navigate_to *n, real x, real y, real speed, real p, real d,
                          real turn_limit)
{
    n->tx = x;
    n->ty = y;
    n->speed = speed;
    n->p = p;
    n->d = d;
    n->turn_limit = turn_limit;
    n->prev = AEK_C(0.0);
    n->fresh = 1;
}

void aek_navigate_to_start(aek_navigate_to *n, const aek_state *s)
{
    (void)s;
    n->fresh = 1;
}

int aek_navigate_to_bearing_error(const aek_navigate_to *n, const aek_state *s, real *out)
{
    real bearing = py_atan2(n->ty - s->y, n->tx - s->x) * RAD_TO_DEG;
    return wrap180(bearing - s->heading, out);
}

void aek_navigate_to_set_speed(aek_navigate_to *n, real speed) { n->speed = speed; }

int aek_navigate_to_update(aek_navigate_to *n, aek_state *s)
{
    real e, de, u;
    int code = aek_navigate_to_bearing_error(n, s, &e);
    if (code != AEK_CONTROLLER_OK) {
        return code;
    }
    if (n->fresh) {
        n->prev = e;
        n->fresh = 0;
    }
    code = wrap180(e - n->prev, &de); /* e and prev are wrapped, finite: never an error */
    if (code != AEK_CONTROLLER_OK) {
        return code;
    }
    u = n->p * e + n->d * de;
    n->prev = e;
    s->forward = n->speed;
    s->turn = clamp(u, n->turn_limit);
    return AEK_CONTROLLER_OK;
}

/* ---- Turn --------------------------------------------------------------------------------------- */

void aek_turn_init(aek_turn *t, real angle, real speed, int relative, real tolerance, real p)
{
    t->angle = angle;
    t->relative = relative != 0;
    t->speed = AEK_FABS(speed);
    t->tolerance = tolerance;
    t->p = p;
    t->finished = 0;
    t->goal = angle;
}

void aek_turn_start(aek_turn *t, const aek_state *s)
{
    t->finished = 0;
    t->goal = t->relative ? s->heading + t->angle : t->angle;
}

int aek_turn_error(const aek_turn *t, const aek_state *s, real *out)
{
    if (t->relative) {
        *out = t->goal - s->heading;
        return AEK_CONTROLLER_OK;
    }
    return wrap180(t->goal - s->heading, out);
}

void aek_turn_set_speed(aek_turn *t, real speed) { t->speed = AEK_FABS(speed); }

int aek_turn_update(aek_turn *t, aek_state *s)
{
    real e;
    int code = aek_turn_error(t, s, &e);
    if (code != AEK_CONTROLLER_OK) {
        return code;
    }
    s->forward = AEK_C(0.0);
    if (AEK_FABS(e) <= t->tolerance) {
        t->finished = 1;
        s->turn = AEK_C(0.0);
    } else {
        t->finished = 0;
        s->turn = clamp(t->p * e, t->speed);
    }
    return AEK_CONTROLLER_OK;
}

/* ---- Straight ----------------------------------------------------------------------------------- */

void aek_straight_init(aek_straight *st, real speed, real p, real d, real turn_limit)
{
    st->speed = speed;
    st->p = p;
    st->d = d;
    st->turn_limit = turn_limit;
    st->hold = AEK_C(0.0);
    st->prev = AEK_C(0.0);
}

void aek_straight_start(aek_straight *st, const aek_state *s)
{
    st->hold = s->heading;
    st->prev = AEK_C(0.0);
}

void aek_straight_set_speed(aek_straight *st, real speed) { st->speed = speed; }

void aek_straight_update(aek_straight *st, aek_state *s)
{
    real e = st->hold - s->heading;
    real u = st->p * e + st->d * (e - st->prev);
    st->prev = e;
    s->forward = st->speed;
    s->turn = clamp(u, st->turn_limit);
}

/* ---- Stop --------------------------------------------------------------------------------------- */

void aek_stop_update(aek_state *s)
{
    s->forward = AEK_C(0.0);
    s->turn = AEK_C(0.0);
}

/* ---- Scan --------------------------------------------------------------------------------------- */

int aek_scan_init(aek_scan *sc, real speed, int direction)
{
    if (direction != 1 && direction != -1) {
        return AEK_CONTROLLER_E_DIRECTION;
    }
    sc->speed = AEK_FABS(speed);
    sc->direction = direction;
    return AEK_CONTROLLER_OK;
}

void aek_scan_start(aek_scan *sc, aek_state *s)
{
    (void)sc;
    s->scan_start_heading = s->heading;
    /* += 1 without signed overflow: past INT32_MAX it wraps round (implementation-defined, not
     * undefined); the partition task only asks whether the number changed */
    s->scan_seq = (int32_t)((uint32_t)s->scan_seq + 1u);
    s->scan_active = 1;
}

void aek_scan_set_speed(aek_scan *sc, real speed) { sc->speed = AEK_FABS(speed); }

void aek_scan_update(const aek_scan *sc, aek_state *s)
{
    s->forward = AEK_C(0.0);
    s->turn = (real)sc->direction * sc->speed;
}

void aek_scan_stop(const aek_scan *sc, aek_state *s)
{
    (void)sc;
    s->scan_active = 0;
}

/* ---- Ramped ------------------------------------------------------------------------------------- */

int aek_ramped_init(aek_ramped *r, real start, real to, real over, int by_distance)
{
    if (!(over > AEK_C(0.0))) {
        return AEK_CONTROLLER_E_RAMP;
    }
    r->start_speed = start;
    r->to = to;
    r->over = over;
    r->by_distance = by_distance != 0;
    r->finished = 0;
    r->at0 = AEK_C(0.0);
    return AEK_CONTROLLER_OK;
}

real aek_ramped_at(const aek_ramped *r, const aek_state *s)
{
    return r->by_distance ? s->distance : (real)s->time_ms;
}

/* ---- the inner controller, by kind (a ramp's inner is never a ramp: no recursion) ---------------- */

static int inner_start(aek_controller *c, aek_state *s)
{
    switch (c->kind) {
    case AEK_METHOD_TRACE: aek_line_trace_start(&c->as.trace, s); break;
    case AEK_METHOD_NAVIGATE: aek_navigate_to_start(&c->as.navigate, s); break;
    case AEK_METHOD_TURN: aek_turn_start(&c->as.turn, s); break;
    case AEK_METHOD_STRAIGHT: aek_straight_start(&c->as.straight, s); break;
    case AEK_METHOD_SCAN: aek_scan_start(&c->as.scan, s); break;
    default: break; /* a stop: Controller.start does nothing */
    }
    return AEK_CONTROLLER_OK;
}

static int inner_update(aek_controller *c, aek_state *s)
{
    switch (c->kind) {
    case AEK_METHOD_TRACE: aek_line_trace_update(&c->as.trace, s); return AEK_CONTROLLER_OK;
    case AEK_METHOD_NAVIGATE: return aek_navigate_to_update(&c->as.navigate, s);
    case AEK_METHOD_TURN: return aek_turn_update(&c->as.turn, s);
    case AEK_METHOD_STRAIGHT: aek_straight_update(&c->as.straight, s); return AEK_CONTROLLER_OK;
    case AEK_METHOD_SCAN: aek_scan_update(&c->as.scan, s); return AEK_CONTROLLER_OK;
    default: aek_stop_update(s); return AEK_CONTROLLER_OK;
    }
}

static void inner_stop(aek_controller *c, aek_state *s)
{
    if (c->kind == AEK_METHOD_SCAN) {
        aek_scan_stop(&c->as.scan, s);
    } /* the others: Controller.stop does nothing */
}

static int inner_set_speed(aek_controller *c, real speed)
{
    switch (c->kind) {
    case AEK_METHOD_TRACE: aek_line_trace_set_speed(&c->as.trace, speed); break;
    case AEK_METHOD_NAVIGATE: aek_navigate_to_set_speed(&c->as.navigate, speed); break;
    case AEK_METHOD_TURN: aek_turn_set_speed(&c->as.turn, speed); break;
    case AEK_METHOD_STRAIGHT: aek_straight_set_speed(&c->as.straight, speed); break;
    case AEK_METHOD_SCAN: aek_scan_set_speed(&c->as.scan, speed); break;
    default: return AEK_CONTROLLER_E_NO_SPEED; /* a stop */
    }
    return AEK_CONTROLLER_OK;
}

static int inner_finished(const aek_controller *c)
{
    return c->kind == AEK_METHOD_TURN ? c->as.turn.finished : 0; /* the class attribute False */
}

/* ---- aek_controller ----------------------------------------------------------------------------- */

void aek_controller_init_stop(aek_controller *c)
{
    aek_controller blank = {0};
    *c = blank;
    c->kind = AEK_METHOD_STOP;
    c->ramped = 0;
}

int aek_controller_from_plan(aek_controller *c, const aek_method *m, const aek_ramp *ramp,
                             int polarity)
{
    int code = AEK_CONTROLLER_OK;
    real speed; /* getattr(method, "speed", 0.0) */
    aek_controller_init_stop(c);
    switch (m->kind) {
    case AEK_METHOD_TRACE: {
        const aek_trace_method *t = &m->as.trace;
        code = aek_line_trace_init(&c->as.trace, t->speed, t->target, t->p, t->d, t->i, t->edge,
                                   polarity, (real)AEK_TURN_LIMIT);
        speed = t->speed;
        break;
    }
    case AEK_METHOD_NAVIGATE: {
        const aek_navigate_method *n = &m->as.navigate;
        aek_navigate_to_init(&c->as.navigate, n->x, n->y, n->speed, n->p, n->d, (real)AEK_TURN_LIMIT);
        speed = n->speed;
        break;
    }
    case AEK_METHOD_TURN: {
        const aek_turn_method *t = &m->as.turn;
        aek_turn_init(&c->as.turn, t->angle_deg, t->speed, t->relative, t->tolerance_deg, t->p);
        speed = t->speed;
        break;
    }
    case AEK_METHOD_STRAIGHT: {
        const aek_straight_method *st = &m->as.straight;
        aek_straight_init(&c->as.straight, st->speed, st->p, st->d, (real)AEK_TURN_LIMIT);
        speed = st->speed;
        break;
    }
    case AEK_METHOD_STOP:
        speed = AEK_C(0.0);
        break;
    case AEK_METHOD_SCAN: {
        const aek_scan_method *sc = &m->as.scan;
        code = aek_scan_init(&c->as.scan, sc->speed, sc->direction == AEK_DIRECTION_LEFT ? 1 : -1);
        speed = sc->speed;
        break;
    }
    default:
        return AEK_CONTROLLER_E_KIND;
    }
    if (code == AEK_CONTROLLER_OK && ramp != NULL) {
        code = aek_ramped_init(&c->ramp, speed, ramp->to, ramp->over, ramp->by == AEK_RAMP_BY_DISTANCE);
    }
    if (code != AEK_CONTROLLER_OK) {
        aek_controller_init_stop(c);
        return code;
    }
    c->kind = m->kind;
    c->ramped = ramp != NULL;
    return AEK_CONTROLLER_OK;
}

int aek_controller_start(aek_controller *c, aek_state *s)
{
    if (c->ramped) { /* Ramped.start */
        int code;
        c->ramp.at0 = aek_ramped_at(&c->ramp, s);
        code = inner_set_speed(c, c->ramp.start_speed);
        if (code != AEK_CONTROLLER_OK) {
            return code;
        }
    }
    return inner_start(c, s);
}

int aek_controller_update(aek_controller *c, aek_state *s)
{
    if (c->ramped) { /* Ramped.update */
        aek_ramped *r = &c->ramp;
        real done = py_min(AEK_FABS(aek_ramped_at(r, s) - r->at0) / r->over, AEK_C(1.0));
        int code = inner_set_speed(c, r->start_speed + (r->to - r->start_speed) * done);
        if (code != AEK_CONTROLLER_OK) {
            return code;
        }
        code = inner_update(c, s);
        if (code != AEK_CONTROLLER_OK) {
            return code;
        }
        r->finished = inner_finished(c);
        return AEK_CONTROLLER_OK;
    }
    return inner_update(c, s);
}

void aek_controller_stop(aek_controller *c, aek_state *s) { inner_stop(c, s); }

int aek_controller_set_speed(aek_controller *c, real speed)
{
    if (c->ramped) {
        return AEK_CONTROLLER_E_NO_SPEED; /* Controller.set_speed raises for Ramped */
    }
    return inner_set_speed(c, speed);
}

int aek_controller_finished(const aek_controller *c)
{
    return c->ramped ? c->ramp.finished : inner_finished(c);
}
