/* Odometry; see aek_odometry.h. Expressions keep the Python code's order of operations. */
#include "aek_odometry.h"

#include <math.h>

#ifdef AEK_REAL_DOUBLE
#define AEK_C(x) x
#define AEK_COS cos
#define AEK_SIN sin
#else
#define AEK_C(x) x##F
#define AEK_COS cosf
#define AEK_SIN sinf
#endif

#define PI AEK_C(3.14159265358979323846) /* math.pi */
/* CPython's math.radians(x) is degToRad * x with degToRad = pi / 180.0, and math.degrees(x) is
 * radToDeg * x with radToDeg = 180.0 / pi: one constant each, not x * pi / 180 */
#define DEG_TO_RAD (PI / AEK_C(180.0))
#define RAD_TO_DEG (AEK_C(180.0) / PI)
#define TWO_PI_OVER_360 ((AEK_C(2.0) * PI) / AEK_C(360.0)) /* 2.0 * math.pi / 360.0 */

int aek_odometry_init(aek_odometry *o, real wheel_radius_mm, real tread_mm,
                      real x, real y, real heading_deg)
{
    /* as in Python, NaN passes this test */
    if (wheel_radius_mm <= AEK_C(0.0) || tread_mm <= AEK_C(0.0)) {
        return AEK_ODOMETRY_EINVAL;
    }
    o->wheel_radius_mm = wheel_radius_mm;
    o->d_mm = tread_mm / AEK_C(2.0);
    o->k = TWO_PI_OVER_360 * wheel_radius_mm;
    o->e0_left = AEK_C(0.0);
    o->e0_right = AEK_C(0.0);
    o->yaw0 = AEK_C(0.0);
    o->distance = AEK_C(0.0);
    o->x = x;
    o->y = y;
    o->omega_rad = DEG_TO_RAD * heading_deg;
    o->min_x = o->max_x = x;
    o->min_y = o->max_y = y;
    return AEK_ODOMETRY_OK;
}

real aek_odometry_heading_deg(const aek_odometry *o)
{
    return RAD_TO_DEG * o->omega_rad;
}

void aek_odometry_reset_encoders(aek_odometry *o, real enc_left, real enc_right)
{
    o->e0_left = enc_left;
    o->e0_right = enc_right;
}

void aek_odometry_reset_yaw(aek_odometry *o, real yaw_deg)
{
    o->yaw0 = yaw_deg * DEG_TO_RAD; /* _RAD_PER_DEG = math.pi / 180.0 */
}

/* Odometry._move: the step by distance d and heading change omega */
static int move(aek_odometry *o, real d, real omega)
{
    const real mid = o->omega_rad + omega / AEK_C(2.0);
    real x, y;

    /* math.cos/math.sin raise ValueError on an infinite argument (libm would return NaN) */
    if (isinf(mid)) {
        return AEK_ODOMETRY_EDOM;
    }
    x = o->x + d * AEK_COS(mid);
    y = o->y + d * AEK_SIN(mid);
    o->x = x;
    o->y = y;
    o->omega_rad += omega;
    o->distance += d;
    if (x < o->min_x) {
        o->min_x = x;
    } else if (x > o->max_x) {
        o->max_x = x;
    }
    if (y < o->min_y) {
        o->min_y = y;
    } else if (y > o->max_y) {
        o->max_y = y;
    }
    return AEK_ODOMETRY_OK;
}

int aek_odometry_update(aek_odometry *o, real enc_left, real enc_right)
{
    const real theta_l = enc_left - o->e0_left;
    const real theta_r = enc_right - o->e0_right;
    real t_l, t_r, d, tread;

    o->e0_left = enc_left;
    o->e0_right = enc_right;
    t_l = theta_l * o->k;
    t_r = theta_r * o->k;
    d = (t_l + t_r) / AEK_C(2.0);
    tread = AEK_C(2.0) * o->d_mm;
    if (tread == AEK_C(0.0)) { /* a subnormal tread: Python raises after setting E0 */
        return AEK_ODOMETRY_EZERODIV;
    }
    return move(o, d, (t_r - t_l) / tread);
}

int aek_odometry_update_yaw(aek_odometry *o, real enc_left, real enc_right, real yaw_deg)
{
    const real theta_l = enc_left - o->e0_left;
    const real theta_r = enc_right - o->e0_right;
    real yaw, omega;

    o->e0_left = enc_left;
    o->e0_right = enc_right;
    yaw = yaw_deg * DEG_TO_RAD;
    omega = yaw - o->yaw0;
    o->yaw0 = yaw;
    return move(o, (theta_l * o->k + theta_r * o->k) / AEK_C(2.0), omega);
}

void aek_odometry_set_pose(aek_odometry *o, const real *x, const real *y, const real *heading_deg)
{
    /* Python's min(m, v) is v only if v < m, max(m, v) is v only if v > m (fmin/fmax differ on
     * NaN and signed zeros) */
    if (x != 0) {
        o->x = *x;
        if (*x < o->min_x) {
            o->min_x = *x;
        }
        if (*x > o->max_x) {
            o->max_x = *x;
        }
    }
    if (y != 0) {
        o->y = *y;
        if (*y < o->min_y) {
            o->min_y = *y;
        }
        if (*y > o->max_y) {
            o->max_y = *y;
        }
    }
    if (heading_deg != 0) {
        o->omega_rad = DEG_TO_RAD * *heading_deg;
    }
}
