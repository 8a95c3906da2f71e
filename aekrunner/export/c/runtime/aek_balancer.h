/* nxtOSEK's balance_control and the PWM stages around it: a port of aekrunner/runtime/balancer.py.
 *
 * Three stages, as in the Python runtime:
 * - aek_balancer: the balance controller (five unit-delay states, `saturated` flag);
 * - aek_direct_drive: the mixer for robots that do not balance;
 * - aek_drive: the stage after either mixer (PWM offset, clip, saturation counting).
 *
 * Built with AEK_REAL_DOUBLE and -ffp-contract=off, every result equals the Python one bit for bit.
 * Where Python raises (ZeroDivisionError, or ValueError from int(nan)), the C functions return an
 * error code instead, having changed exactly the state the Python code had changed before raising.
 */
#ifndef AEK_BALANCER_H
#define AEK_BALANCER_H

#include "aek_real.h"

/* status codes of the step/apply functions */
#define AEK_BALANCER_OK 0
#define AEK_BALANCER_EZERODIV 1 /* a divisor was zero (Python: ZeroDivisionError); nothing changed */
#define AEK_BALANCER_ENAN 2     /* a PWM came out NaN (Python: ValueError from int()); PWMs set to 0 */

/* Gains of balance_control; aek_balancer_params_init gives balancer_param.c built with NXT_STD_TIRE
 * (Python: BalancerParams()). */
typedef struct {
    real a_d;            /* low-pass factor of the mean wheel angle */
    real a_r;            /* low-pass factor of the target wheel speed */
    real k_f[4];         /* state feedback gains on [theta, psi, thetadot, psidot] */
    real k_i;            /* integral gain on the theta error */
    real k_phidot;       /* turn command -> PWM difference */
    real k_thetadot;     /* forward command -> target wheel speed (rad/s at command 100) */
    real battery_gain;
    real battery_offset;
    real exec_period_s;
} aek_balancer_params;

/* BalancerParams(): the defaults, equal to the nxt preset */
void aek_balancer_params_init(aek_balancer_params *p);
/* BalancerParams.nxt(): standard NXT tyre gains */
void aek_balancer_params_nxt(aek_balancer_params *p);
/* BalancerParams.rcx(): RCX motorcycle tyre gains */
void aek_balancer_params_rcx(aek_balancer_params *p);

typedef struct {
    aek_balancer_params params;
    real err_theta;        /* integral of (theta_ref - theta), rad*s */
    real psi;              /* body pitch, rad, integrated from the gyro */
    real theta_lpf;        /* low-passed mean wheel angle, rad */
    real theta_ref;        /* target mean wheel angle, rad */
    real thetadot_cmd_lpf; /* low-passed target wheel speed, rad/s */
    int saturated;         /* 1 when the last step had to clip a PWM */
} aek_balancer;

/* Balancer(params): params NULL means the defaults; copies *params and resets */
void aek_balancer_init(aek_balancer *b, const aek_balancer_params *params);
/* Balancer.reset(), i.e. balance_init(): zero the internal states */
void aek_balancer_reset(aek_balancer *b);
/* Balancer.step: one balance_control call, every 4 ms. turn > 0 turns left; encoders in degrees
 * since reset. Writes the PWMs (-100..100) and returns AEK_BALANCER_OK or an error code. */
int aek_balancer_step(aek_balancer *b, real forward, real turn, real gyro, real gyro_offset,
                      real enc_left, real enc_right, real battery_mv,
                      int *pwm_left, int *pwm_right);

/* DirectDrive: left = forward - k*turn, right = forward + k*turn, clipped to -100..100.
 * (The Python step also takes the balancer's sensor arguments and ignores them; here they are left
 * out.) */
typedef struct {
    real turn_gain;
    int saturated;
} aek_direct_drive;

void aek_direct_drive_init(aek_direct_drive *dd, real turn_gain);
void aek_direct_drive_reset(aek_direct_drive *dd);
int aek_direct_drive_step(aek_direct_drive *dd, real forward, real turn,
                          int *pwm_left, int *pwm_right);

/* Drive: add the PWM offset, clip to -limit..limit, count saturated ticks. `limit` must be at most
 * INT_MAX in magnitude (so that the clipped PWM fits an int). The counters are unsigned long: at one
 * tick per 4 ms a 32-bit counter lasts 198 days. */
typedef struct {
    int limit;
    unsigned long ticks;
    unsigned long saturated_ticks;
} aek_drive;

void aek_drive_init(aek_drive *d, int limit);
/* Drive.apply: mixer_saturated is the mixer's `saturated` flag (0 or 1) */
int aek_drive_apply(aek_drive *d, real left, real right, real offset, int mixer_saturated,
                    int *pwm_left, int *pwm_right);
/* Drive.saturation_pct: the share of saturated ticks in percent, 0 before the first tick */
real aek_drive_saturation_pct(const aek_drive *d);
void aek_drive_reset_counts(aek_drive *d);

#endif
