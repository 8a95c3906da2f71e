/* The balance controller and PWM stages; see aek_balancer.h. Every expression keeps the Python
 * code's (and so balancer.c's) parenthesisation: floating-point addition and multiplication are not
 * associative, and bit-identity with the Python runtime depends on the same roundings. */
#include "aek_balancer.h"

/* A literal of type real: 0.5F in the float build (as nxtOSEK writes its constants), 0.5 in the
 * double build (as the Python code writes them). */
#ifdef AEK_REAL_DOUBLE
#define AEK_C(x) x
#else
#define AEK_C(x) x##F
#endif

#define CMD_MAX AEK_C(100.0)
#define DEG2RAD AEK_C(0.01745329238) /* the C constant (pi/180 rounded to float) */
#define PWM_MAX AEK_C(100.0)

void aek_balancer_params_init(aek_balancer_params *p)
{
    aek_balancer_params_nxt(p);
}

void aek_balancer_params_nxt(aek_balancer_params *p)
{
    p->a_d = AEK_C(0.8);
    p->a_r = AEK_C(0.996);
    p->k_f[0] = AEK_C(-0.834434);
    p->k_f[1] = AEK_C(-38.1749);
    p->k_f[2] = AEK_C(-1.0985);
    p->k_f[3] = AEK_C(-3.55477);
    p->k_i = AEK_C(-0.44721);
    p->k_phidot = AEK_C(25.0);
    p->k_thetadot = AEK_C(7.5);
    p->battery_gain = AEK_C(0.001089);
    p->battery_offset = AEK_C(0.625);
    p->exec_period_s = AEK_C(0.004); /* nxtOSEK's 0.00400000019F is 0.004 in float */
}

void aek_balancer_params_rcx(aek_balancer_params *p)
{
    aek_balancer_params_nxt(p);
    p->k_f[0] = AEK_C(-0.870303);
    p->k_f[1] = AEK_C(-31.9978);
    p->k_f[2] = AEK_C(-1.1566);
    p->k_f[3] = AEK_C(-2.78873);
}

void aek_balancer_init(aek_balancer *b, const aek_balancer_params *params)
{
    if (params != 0) {
        b->params = *params;
    } else {
        aek_balancer_params_init(&b->params);
    }
    aek_balancer_reset(b);
}

void aek_balancer_reset(aek_balancer *b)
{
    b->err_theta = AEK_C(0.0);
    b->psi = AEK_C(0.0);
    b->theta_lpf = AEK_C(0.0);
    b->theta_ref = AEK_C(0.0);
    b->thetadot_cmd_lpf = AEK_C(0.0);
    b->saturated = 0;
}

int aek_balancer_step(aek_balancer *b, real forward, real turn, real gyro, real gyro_offset,
                      real enc_left, real enc_right, real battery_mv,
                      int *pwm_left, int *pwm_right)
{
    const aek_balancer_params *p = &b->params;
    const real dt = p->exec_period_s;
    const real volts = (p->battery_gain * battery_mv) - p->battery_offset;
    real thetadot_cmd_lpf, psi, theta, theta_lpf, psidot, theta_ref, u, pwm_turn, left, right;

    /* Python raises ZeroDivisionError before touching any state */
    if (dt == AEK_C(0.0) || volts == AEK_C(0.0)) {
        return AEK_BALANCER_EZERODIV;
    }
    thetadot_cmd_lpf = (((forward / CMD_MAX) * p->k_thetadot) * (AEK_C(1.0) - p->a_r))
                       + (p->a_r * b->thetadot_cmd_lpf);
    psi = b->psi;
    theta = (((DEG2RAD * enc_left) + psi) + ((DEG2RAD * enc_right) + psi)) * AEK_C(0.5);
    theta_lpf = ((AEK_C(1.0) - p->a_d) * theta) + (p->a_d * b->theta_lpf);
    psidot = (gyro - gyro_offset) * DEG2RAD;
    theta_ref = b->theta_ref;
    /* state feedback; starting from 0.0 matters: 0.0 + -0.0 is +0.0 */
    u = AEK_C(0.0);
    u += (theta_ref - theta) * p->k_f[0];
    u += (AEK_C(0.0) - psi) * p->k_f[1];
    u += (thetadot_cmd_lpf - (theta_lpf - b->theta_lpf) / dt) * p->k_f[2];
    u += (AEK_C(0.0) - psidot) * p->k_f[3];
    u = (((p->k_i * b->err_theta) + u) / volts) * AEK_C(100.0);
    pwm_turn = (-turn / CMD_MAX) * p->k_phidot; /* nxtOSEK: +turn means right; ours: left */
    left = u + pwm_turn;
    right = u - pwm_turn;
    b->saturated = left > PWM_MAX || left < -PWM_MAX || right > PWM_MAX || right < -PWM_MAX;
    left = left >= PWM_MAX ? PWM_MAX : (left <= -PWM_MAX ? -PWM_MAX : left);
    right = right >= PWM_MAX ? PWM_MAX : (right <= -PWM_MAX ? -PWM_MAX : right);
    /* unit-delay updates, in the C order */
    b->theta_ref = (dt * thetadot_cmd_lpf) + theta_ref;
    b->psi = (dt * psidot) + psi;
    b->err_theta = ((theta_ref - theta) * dt) + b->err_theta;
    b->thetadot_cmd_lpf = thetadot_cmd_lpf;
    b->theta_lpf = theta_lpf;
    /* Python's int(nan) raises after the updates above; a C cast of NaN is undefined */
    if (left != left || right != right) {
        *pwm_left = 0;
        *pwm_right = 0;
        return AEK_BALANCER_ENAN;
    }
    *pwm_left = (int)left; /* truncates toward zero, like int() and nxtOSEK's (signed char) */
    *pwm_right = (int)right;
    return AEK_BALANCER_OK;
}

void aek_direct_drive_init(aek_direct_drive *dd, real turn_gain)
{
    dd->turn_gain = turn_gain;
    dd->saturated = 0;
}

void aek_direct_drive_reset(aek_direct_drive *dd)
{
    dd->saturated = 0;
}

int aek_direct_drive_step(aek_direct_drive *dd, real forward, real turn,
                          int *pwm_left, int *pwm_right)
{
    const real k = turn * dd->turn_gain;
    real left = forward - k;
    real right = forward + k;

    dd->saturated = left > PWM_MAX || left < -PWM_MAX || right > PWM_MAX || right < -PWM_MAX;
    left = left >= PWM_MAX ? PWM_MAX : (left <= -PWM_MAX ? -PWM_MAX : left);
    right = right >= PWM_MAX ? PWM_MAX : (right <= -PWM_MAX ? -PWM_MAX : right);
    if (left != left || right != right) {
        *pwm_left = 0;
        *pwm_right = 0;
        return AEK_BALANCER_ENAN;
    }
    *pwm_left = (int)left;
    *pwm_right = (int)right;
    return AEK_BALANCER_OK;
}

void aek_drive_init(aek_drive *d, int limit)
{
    d->limit = limit;
    d->ticks = 0;
    d->saturated_ticks = 0;
}

int aek_drive_apply(aek_drive *d, real left, real right, real offset, int mixer_saturated,
                    int *pwm_left, int *pwm_right)
{
    const real lim = (real)d->limit;
    int sat = mixer_saturated != 0;

    /* Python's `if offset:` is false only for +-0.0 (NaN is true, as is NaN != 0 here) */
    if (offset != AEK_C(0.0)) {
        left = left + offset;
        right = right + offset;
    }
    if (left > lim) {
        left = lim;
        sat = 1;
    } else if (left < -lim) {
        left = -lim;
        sat = 1;
    }
    if (right > lim) {
        right = lim;
        sat = 1;
    } else if (right < -lim) {
        right = -lim;
        sat = 1;
    }
    d->ticks += 1;
    if (sat) {
        d->saturated_ticks += 1;
    }
    /* Python's int(nan) raises after the counting above */
    if (left != left || right != right) {
        *pwm_left = 0;
        *pwm_right = 0;
        return AEK_BALANCER_ENAN;
    }
    *pwm_left = (int)left;
    *pwm_right = (int)right;
    return AEK_BALANCER_OK;
}

real aek_drive_saturation_pct(const aek_drive *d)
{
    /* Python: 100.0 * saturated_ticks / ticks, i.e. (100.0 * float(n)) / float(ticks) */
    if (d->ticks == 0) {
        return AEK_C(0.0);
    }
    return (AEK_C(100.0) * (real)d->saturated_ticks) / (real)d->ticks;
}

void aek_drive_reset_counts(aek_drive *d)
{
    d->ticks = 0;
    d->saturated_ticks = 0;
}
