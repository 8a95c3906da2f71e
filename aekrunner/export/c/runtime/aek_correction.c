/* Port of aekrunner/runtime/correction.py; see aek_correction.h. */
#include "aek_correction.h"

#include <float.h>

/* Bit-identity with Python needs each operation rounded once to double: no x87 excess precision. */
#if defined(AEK_REAL_DOUBLE) && defined(FLT_EVAL_METHOD) && FLT_EVAL_METHOD != 0
#error "the host build needs FLT_EVAL_METHOD == 0 (SSE2, not x87) to match Python bit for bit"
#endif

real aek_adjust_apply(const aek_adjust *a, real current)
{
    return a->relative ? current + a->value : a->value;
}

void aek_corrected(const aek_correction *spec, real x, real y, real heading_deg, aek_pose *out)
{
    if (spec->x.present) {
        x = aek_adjust_apply(&spec->x, x);
    }
    if (spec->y.present) {
        y = aek_adjust_apply(&spec->y, y);
    }
    if (spec->heading.present) {
        if (spec->heading.relative) {
            heading_deg = heading_deg + spec->heading.value;
        } else {
            /* the nearest equivalent angle: the estimate stays continuous */
            heading_deg = heading_deg + aek_wrap180(spec->heading.value - heading_deg);
        }
    }
    out->x = x;
    out->y = y;
    out->heading = heading_deg;
}

void aek_correction_set_init(aek_correction_set *s)
{
    aek_correction_set_disarm(s);
    s->n_events = 0;
    s->events_lost = 0;
}

int aek_correction_set_armed_count(const aek_correction_set *s) { return s->n_armed; }

int aek_correction_set_arm(aek_correction_set *s, const aek_correction *specs, int n,
                           const aek_pose *pose)
{
    int i;
    if (n < 0 || n > AEK_CORRECTIONS_MAX) {
        aek_correction_set_disarm(s);
        return AEK_CORRECTION_E_TOO_MANY;
    }
    s->armed = n > 0 ? specs : NULL;
    s->n_armed = n;
    for (i = 0; i < n; i++) {
        s->inside[i] = (unsigned char)aek_region_contains(&specs[i].area, pose->x, pose->y);
        s->done[i] = 0;
    }
    return AEK_CORRECTION_OK;
}

void aek_correction_set_disarm(aek_correction_set *s)
{
    s->armed = NULL;
    s->n_armed = 0;
}

int aek_correction_set_check(aek_correction_set *s, aek_pose *pose, int32_t time_ms,
                             unsigned *written)
{
    int i, fired = 0;
    unsigned mask = 0u;
    /* areas are tested on the position of this update, before any correction */
    real x0 = pose->x;
    real y0 = pose->y;
    for (i = 0; i < s->n_armed; i++) {
        const aek_correction *spec = &s->armed[i];
        int now_in = aek_region_contains(&spec->area, x0, y0);
        if (now_in && !s->inside[i] && !s->done[i]) {
            aek_pose before = *pose;
            aek_pose after;
            s->done[i] = 1;
            aek_corrected(spec, before.x, before.y, before.heading, &after);
            /* pose.set_pose(x or None, y or None, heading or None): only the fields it sets */
            if (spec->x.present) {
                pose->x = after.x;
                mask |= AEK_POSE_X;
            }
            if (spec->y.present) {
                pose->y = after.y;
                mask |= AEK_POSE_Y;
            }
            if (spec->heading.present) {
                pose->heading = after.heading;
                mask |= AEK_POSE_HEADING;
            }
            if (s->n_events < AEK_CORRECTION_EVENTS_MAX) {
                aek_correction_event *e = &s->events[s->n_events++];
                e->time_ms = time_ms;
                e->id = spec->id;
                e->before = before;
                e->after = after;
            } else if (s->events_lost < INT32_MAX) {
                s->events_lost++;
            }
            fired++;
        }
        s->inside[i] = (unsigned char)now_in;
    }
    if (written != NULL) {
        *written = mask;
    }
    return fired;
}

size_t aek_pose_sizeof(void) { return sizeof(aek_pose); }
size_t aek_correction_sizeof(void) { return sizeof(aek_correction); }
size_t aek_correction_set_sizeof(void) { return sizeof(aek_correction_set); }
