/* Self-localization from the wheel encoders: a port of aekrunner/runtime/odometry.py.
 *
 * Per update, for each wheel: theta = E1 - E0 (degrees since the last update) and
 * T = 2*pi*(theta/360)*r. Then D = (TL + TR)/2, omega = (TR - TL)/(2d) with d HALF the distance
 * between the wheels, X1 = X0 + D*cos(W0 + omega/2), Y1 = Y0 + D*sin(W0 + omega/2), W1 = W0 + omega.
 * It also keeps the running min/max of X and Y and the cumulative signed distance (sum of D).
 * With the heading from an IMU (aek_odometry_update_yaw), omega is the change of the IMU's yaw
 * since the last update and D = (thetaL*k + thetaR*k)/2; the rest is the same step.
 *
 * Built with AEK_REAL_DOUBLE and -ffp-contract=off, every result equals the Python one bit for bit
 * (cos and sin are libm's, as Python's math.cos and math.sin are). Where Python raises, the
 * functions return an error code, having changed exactly what the Python code had changed.
 */
#ifndef AEK_ODOMETRY_H
#define AEK_ODOMETRY_H

#include "aek_real.h"

#define AEK_ODOMETRY_OK 0
#define AEK_ODOMETRY_EINVAL 1   /* wheel radius or tread not positive (Python: ValueError) */
#define AEK_ODOMETRY_EZERODIV 2 /* 2*d rounded to zero (Python: ZeroDivisionError) */
#define AEK_ODOMETRY_EDOM 3     /* cos/sin of an infinite angle (Python: ValueError) */

typedef struct {
    real wheel_radius_mm;
    real d_mm;             /* half the tread */
    real k;                /* mm per encoder degree */
    real e0_left;          /* encoder readings of the last update, degrees */
    real e0_right;
    real yaw0;             /* the IMU's yaw at the last update_yaw (or reset_yaw), radians */
    real distance;         /* cumulative signed distance, mm */
    real x;                /* mm */
    real y;
    real omega_rad;        /* heading, counter-clockwise positive, continuous */
    real min_x;
    real max_x;
    real min_y;
    real max_y;
} aek_odometry;

/* Odometry(wheel_radius_mm, tread_mm, x=, y=, heading_deg=); tread_mm is the full wheel distance.
 * Returns AEK_ODOMETRY_EINVAL (leaving *o unset) unless both are positive. */
int aek_odometry_init(aek_odometry *o, real wheel_radius_mm, real tread_mm,
                      real x, real y, real heading_deg);
/* Odometry.heading_deg */
real aek_odometry_heading_deg(const aek_odometry *o);
/* Odometry.reset_encoders: take these readings as E0 (call once before the first update) */
void aek_odometry_reset_encoders(aek_odometry *o, real enc_left, real enc_right);
/* Odometry.reset_yaw: take this IMU yaw (degrees) as the one the next update_yaw turns from */
void aek_odometry_reset_yaw(aek_odometry *o, real yaw_deg);
/* Odometry.update: one localization step from the current cumulative encoder degrees */
int aek_odometry_update(aek_odometry *o, real enc_left, real enc_right);
/* Odometry.update_yaw: one step with the heading's change from the IMU's cumulative yaw (degrees)
 * and the distance from the encoders */
int aek_odometry_update_yaw(aek_odometry *o, real enc_left, real enc_right, real yaw_deg);
/* Odometry.set_pose: overwrite any of X, Y, heading; a NULL pointer is Python's None */
void aek_odometry_set_pose(aek_odometry *o, const real *x, const real *y, const real *heading_deg);

#endif
