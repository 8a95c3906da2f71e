/* Plane geometry of the runtime: angle wrapping and the regions that the plan's areas become.
 *
 * A port of aekrunner/runtime/geometry.py (`wrap180`, `Region`), one function per Python
 * function or method. With AEK_REAL_DOUBLE and no floating-point contraction (see aek_real.h)
 * every result is the Python runtime's, bit for bit: the floating-point operations are the same,
 * in the same order. tests/export/test_c_places.py checks it.
 *
 * Units: mm and degrees. No heap, no I/O, no mutable global state.
 */
#ifndef AEK_GEOMETRY_H
#define AEK_GEOMETRY_H

#include <stddef.h>

#include "aek_real.h"

/* Most corners of a polygon region (a turned rectangle has 4, a band along the line more).
 * The arrays are inline so that a region needs no heap; define it before including to change. */
#ifndef AEK_POLYGON_MAX
#define AEK_POLYGON_MAX 32
#endif

/* Return codes of the aek_region_init_* functions. */
#define AEK_GEOMETRY_OK 0
#define AEK_GEOMETRY_E_RADIUS (-1)   /* radius not >= 0 (or NaN): CircleArea raises ValueError */
#define AEK_GEOMETRY_E_CORNERS (-2)  /* fewer than 3 corners: PolygonArea raises ValueError */
#define AEK_GEOMETRY_E_TOO_MANY (-3) /* more than AEK_POLYGON_MAX corners */

/* A plan area as the per-tick code tests it (Python's `Region`, same field names):
 * - a disc (circle != 0): centre (a, b), c = radius * radius, d = 0;
 * - a rectangle (circle == 0, n == 0): a..b in x, c..d in y, edges inside;
 * - a polygon (circle == 0, n >= 3): corners xs[i], ys[i] in order, and their bounds
 *   a..b in x, c..d in y, tested first. */
typedef struct {
    int circle;
    real a;
    real b;
    real c;
    real d;
    int n; /* polygon corners; 0 for a rectangle or a disc */
    real xs[AEK_POLYGON_MAX];
    real ys[AEK_POLYGON_MAX];
} aek_region;

/* The equivalent angle in [-180, 180) (geometry.wrap180). One divergence: Python raises
 * (OverflowError, ValueError) for an infinite or NaN angle; this returns NaN. */
real aek_wrap180(real angle_deg);

/* Region(RectArea(x1, y1, x2, y2)): any two opposite corners. Always AEK_GEOMETRY_OK. */
int aek_region_init_rect(aek_region *r, real x1, real y1, real x2, real y2);

/* Region(CircleArea(cx, cy, radius)); AEK_GEOMETRY_E_RADIUS unless radius >= 0. */
int aek_region_init_circle(aek_region *r, real cx, real cy, real radius);

/* Region(PolygonArea(points)) with the n corners (xs[i], ys[i]) in order; the corners are
 * copied. AEK_GEOMETRY_E_CORNERS if n < 3, AEK_GEOMETRY_E_TOO_MANY if n > AEK_POLYGON_MAX. */
int aek_region_init_polygon(aek_region *r, const real *xs, const real *ys, int n);

/* Region.contains: 1 if (x, y) lies in the region, else 0. On a polygon's edge a point may
 * count either way, but always as Python counts it. */
int aek_region_contains(const aek_region *r, real x, real y);

/* sizeof(aek_region), for bindings (the ctypes tests) to check their mirror of the struct. */
size_t aek_region_sizeof(void);

#endif
