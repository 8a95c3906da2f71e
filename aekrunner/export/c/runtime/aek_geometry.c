/* Port of aekrunner/runtime/geometry.py; see aek_geometry.h. */
#include "aek_geometry.h"

#include <float.h>
#include <math.h>

/* Bit-identity with Python needs each operation rounded once to double: no x87 excess precision. */
#if defined(AEK_REAL_DOUBLE) && defined(FLT_EVAL_METHOD) && FLT_EVAL_METHOD != 0
#error "the host build needs FLT_EVAL_METHOD == 0 (SSE2, not x87) to match Python bit for bit"
#endif

#ifdef AEK_REAL_DOUBLE
#define AEK_FLOOR(v) floor(v)
#else
#define AEK_FLOOR(v) floorf(v)
#endif

/* Python's min(a, b) and max(a, b): the first argument unless the second is strictly smaller
 * (larger). Not fmin/fmax, which differ on NaN and may pick either zero of 0.0 and -0.0. */
static real py_min(real a, real b) { return b < a ? b : a; }
static real py_max(real a, real b) { return b > a ? b : a; }

real aek_wrap180(real angle_deg)
{
    /* angle - 360.0 * math.floor((angle + 180.0) / 360.0). Python's floor returns an int, turned
     * back into the same double (exactly: it is a floor of a double) for the product. An int has
     * no -0, but floor gives -0.0 only for a -0.0 quotient, which angle + 180.0 never yields. */
    real turns = AEK_FLOOR((angle_deg + (real)180.0) / (real)360.0);
    return angle_deg - (real)360.0 * turns;
}

int aek_region_init_rect(aek_region *r, real x1, real y1, real x2, real y2)
{
    r->circle = 0;
    r->a = py_min(x1, x2);
    r->b = py_max(x1, x2);
    r->c = py_min(y1, y2);
    r->d = py_max(y1, y2);
    r->n = 0;
    return AEK_GEOMETRY_OK;
}

int aek_region_init_circle(aek_region *r, real cx, real cy, real radius)
{
    if (!(radius >= (real)0.0)) {
        return AEK_GEOMETRY_E_RADIUS; /* CircleArea.__post_init__ refuses it (NaN too) */
    }
    r->circle = 1;
    r->a = cx;
    r->b = cy;
    r->c = radius * radius;
    r->d = (real)0.0;
    r->n = 0;
    return AEK_GEOMETRY_OK;
}

int aek_region_init_polygon(aek_region *r, const real *xs, const real *ys, int n)
{
    int i;
    real x_min, x_max, y_min, y_max;
    if (n < 3) {
        return AEK_GEOMETRY_E_CORNERS;
    }
    if (n > AEK_POLYGON_MAX) {
        return AEK_GEOMETRY_E_TOO_MANY;
    }
    /* PolygonArea.bounds: min()/max() over the corners, first extreme kept on ties */
    x_min = x_max = xs[0];
    y_min = y_max = ys[0];
    for (i = 0; i < n; i++) {
        r->xs[i] = xs[i];
        r->ys[i] = ys[i];
        x_min = py_min(x_min, xs[i]);
        x_max = py_max(x_max, xs[i]);
        y_min = py_min(y_min, ys[i]);
        y_max = py_max(y_max, ys[i]);
    }
    r->circle = 0;
    r->a = x_min;
    r->b = x_max;
    r->c = y_min;
    r->d = y_max;
    r->n = n;
    return AEK_GEOMETRY_OK;
}

int aek_region_contains(const aek_region *r, real x, real y)
{
    int i, inside;
    real px, py;
    if (r->circle) {
        real dx = x - r->a;
        real dy = y - r->b;
        return dx * dx + dy * dy <= r->c;
    }
    if (!(r->a <= x && x <= r->b && r->c <= y && y <= r->d)) {
        return 0;
    }
    if (r->n == 0) {
        return 1;
    }
    /* even-odd rule over the edges (last corner -> first, then in order), PolygonArea.contains */
    inside = 0;
    px = r->xs[r->n - 1];
    py = r->ys[r->n - 1];
    for (i = 0; i < r->n; i++) {
        real qx = r->xs[i];
        real qy = r->ys[i];
        /* Python evaluates px + (((y - py) * (qx - px)) / (qy - py)); so does C */
        if ((qy > y) != (py > y) && x < px + (y - py) * (qx - px) / (qy - py)) {
            inside = !inside;
        }
        px = qx;
        py = qy;
    }
    return inside;
}

size_t aek_region_sizeof(void) { return sizeof(aek_region); }
