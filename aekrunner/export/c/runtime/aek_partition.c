/* Port of aekrunner/runtime/partition.py; see aek_partition.h. */
#include "aek_partition.h"

#include <float.h>
#include <math.h>

/* Bit-identity with Python needs each operation rounded once to double: no x87 excess precision. */
#if defined(AEK_REAL_DOUBLE) && defined(FLT_EVAL_METHOD) && FLT_EVAL_METHOD != 0
#error "the host build needs FLT_EVAL_METHOD == 0 (SSE2, not x87) to match Python bit for bit"
#endif

/* Python's abs() of a float is fabs: it clears the sign bit, NaN stays NaN. */
#ifdef AEK_REAL_DOUBLE
#define AEK_FABS(v) fabs(v)
#else
#define AEK_FABS(v) fabsf(v)
#endif

void aek_partition_search_init(aek_partition_search *s, real angle_window_deg, real range_mm)
{
    s->angle_window_deg = angle_window_deg;
    s->range_mm = range_mm;
    s->n_hits = 0;
    s->hits_lost = 0;
    s->start_heading = (real)0.0;
    s->samples = 0;
}

void aek_partition_search_begin(aek_partition_search *s, real start_heading_deg)
{
    s->start_heading = start_heading_deg;
    s->n_hits = 0;
    s->hits_lost = 0;
    s->samples = 0;
}

int aek_partition_search_sample(aek_partition_search *s, real heading_deg, real sonar_mm)
{
    real rel;
    if (s->samples < INT32_MAX) {
        s->samples++;
    }
    rel = heading_deg - s->start_heading;
    if (sonar_mm <= s->range_mm && AEK_FABS(rel) <= s->angle_window_deg) {
        if (s->n_hits >= AEK_PARTITION_HITS_MAX) {
            if (s->hits_lost < INT32_MAX) {
                s->hits_lost++;
            }
            return AEK_PARTITION_E_FULL;
        }
        s->hits[s->n_hits].rel_deg = rel;
        s->hits[s->n_hits].mm = sonar_mm;
        s->n_hits++;
        return AEK_PARTITION_HIT;
    }
    return AEK_PARTITION_MISS;
}

int aek_partition_search_observations(const aek_partition_search *s, const aek_window *windows,
                                      int n, int *out)
{
    int i, j;
    if (n < 0 || n > AEK_PARTITION_WINDOWS_MAX) {
        return AEK_PARTITION_E_WINDOWS;
    }
    for (i = 0; i < n; i++) {
        real a = windows[i].from_deg;
        real b = windows[i].to_deg;
        /* lo, hi = (a, b) if a <= b else (b, a): with a NaN end, (b, a) as in Python */
        real lo = a <= b ? a : b;
        real hi = a <= b ? b : a;
        int seen = 0;
        for (j = 0; j < s->n_hits && !seen; j++) {
            real rel = s->hits[j].rel_deg;
            seen = lo <= rel && rel <= hi;
        }
        out[i] = seen;
    }
    return AEK_PARTITION_OK;
}

size_t aek_partition_search_sizeof(void) { return sizeof(aek_partition_search); }
