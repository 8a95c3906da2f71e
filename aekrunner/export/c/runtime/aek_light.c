/* Light-sensor processing; see aek_light.h. Expressions keep the Python code's order of
 * operations. */
#include "aek_light.h"

#ifdef AEK_REAL_DOUBLE
#define AEK_C(x) x
#else
#define AEK_C(x) x##F
#endif

int aek_moving_average_init(aek_moving_average *m, int window)
{
    if (window < 1 || window > AEK_MOVING_AVERAGE_MAX_WINDOW) {
        return AEK_LIGHT_EWINDOW;
    }
    m->window = window;
    aek_moving_average_reset(m);
    return AEK_LIGHT_OK;
}

void aek_moving_average_reset(aek_moving_average *m)
{
    int k;

    m->i = 0;
    m->n = 0;
    m->sum = AEK_C(0.0);
    for (k = 0; k < AEK_MOVING_AVERAGE_MAX_WINDOW; k++) {
        m->buf[k] = AEK_C(0.0);
    }
}

real aek_moving_average_add(aek_moving_average *m, real sample)
{
    int i = m->i;
    int k;

    m->sum += sample - m->buf[i];
    m->buf[i] = sample;
    i += 1;
    if (i == m->window) {
        /* Once per lap the sum is recomputed so rounding cannot drift. Python 3.11's sum() of
         * floats is this plain left-to-right loop from 0 (Python 3.12 and later compensate: there
         * the Python results differ from these in the last bits). */
        real s = AEK_C(0.0);
        i = 0;
        for (k = 0; k < m->window; k++) {
            s += m->buf[k];
        }
        m->sum = s;
    }
    m->i = i;
    if (m->n < m->window) {
        m->n += 1;
    }
    return m->sum / (real)m->n;
}

real aek_moving_average_value(const aek_moving_average *m)
{
    return m->n ? m->sum / (real)m->n : AEK_C(0.0);
}

int aek_light_calibration_init(aek_light_calibration *c, real white, real black,
                               int has_gray, real gray)
{
    real diff;

    if (white == black) {
        return AEK_LIGHT_EEQUAL;
    }
    /* never zero in IEEE doubles (gradual underflow); guards a flush-to-zero float build */
    diff = black - white;
    if (diff == AEK_C(0.0)) {
        return AEK_LIGHT_EEQUAL;
    }
    c->white = white;
    c->black = black;
    c->gray = has_gray ? gray : AEK_C(0.0);
    c->scale = AEK_C(1.0) / diff;
    c->has_gray = has_gray != 0;
    if (!has_gray) {
        c->t_low = c->t_high = AEK_C(0.5);
    } else {
        const real g = (gray - white) * c->scale;
        if (!(AEK_C(0.0) < g && g < AEK_C(1.0))) { /* NaN fails too, as in Python */
            return AEK_LIGHT_EGRAY;
        }
        c->t_low = g / AEK_C(2.0);
        c->t_high = (g + AEK_C(1.0)) / AEK_C(2.0);
    }
    return AEK_LIGHT_OK;
}

void aek_light_calibration_nxt_nominal(aek_light_calibration *c)
{
    (void)aek_light_calibration_init(c, AEK_C(400.0), AEK_C(800.0), 1, AEK_C(600.0));
}

int aek_light_calibration_polarity(const aek_light_calibration *c)
{
    return c->black > c->white ? 1 : -1;
}

void aek_light_calibration_thresholds(const aek_light_calibration *c, real *t_low, real *t_high)
{
    *t_low = c->t_low;
    *t_high = c->t_high;
}

real aek_light_calibration_normalise(const aek_light_calibration *c, real raw)
{
    return (raw - c->white) * c->scale;
}

int aek_light_calibration_classify_norm(const aek_light_calibration *c, real norm)
{
    if (norm < c->t_low) {
        return AEK_LIGHT_WHITE;
    }
    if (norm < c->t_high) {
        return AEK_LIGHT_GRAY;
    }
    return AEK_LIGHT_BLACK;
}

int aek_light_calibration_normalise_classify(const aek_light_calibration *c, real raw, real *norm)
{
    const real v = (raw - c->white) * c->scale;

    *norm = v;
    return aek_light_calibration_classify_norm(c, v);
}

int aek_light_calibration_classify(const aek_light_calibration *c, real raw)
{
    return aek_light_calibration_classify_norm(c, aek_light_calibration_normalise(c, raw));
}

const char *aek_light_color_name(int code)
{
    switch (code) {
    case AEK_LIGHT_WHITE:
        return "white";
    case AEK_LIGHT_GRAY:
        return "gray";
    case AEK_LIGHT_BLACK:
        return "black";
    case AEK_LIGHT_RED:
        return "red";
    case AEK_LIGHT_YELLOW:
        return "yellow";
    case AEK_LIGHT_GREEN:
        return "green";
    case AEK_LIGHT_BLUE:
        return "blue";
    default:
        return 0;
    }
}

void aek_hsv(real r, real g, real b, real *hue, real *saturation, real *brightness)
{
    real mx = r >= g ? r : g;
    real mn = r <= g ? r : g;
    real span, value, sat, h;

    if (b > mx) {
        mx = b;
    }
    if (b < mn) {
        mn = b;
    }
    if (mx <= AEK_C(0.0)) {
        *hue = *saturation = *brightness = AEK_C(0.0);
        return;
    }
    span = mx - mn;
    value = mx * AEK_C(100.0) / (real)AEK_RGB_FULL;
    sat = span * AEK_C(100.0) / mx;
    *saturation = sat;
    *brightness = value;
    if (span <= AEK_C(0.0)) {
        *hue = AEK_C(0.0);
        return;
    }
    if (mx == r) {
        h = AEK_C(60.0) * (g - b) / span;
        if (h < AEK_C(0.0)) {
            h += AEK_C(360.0);
        }
    } else if (mx == g) {
        h = AEK_C(60.0) * (b - r) / span + AEK_C(120.0);
    } else {
        h = AEK_C(60.0) * (r - g) / span + AEK_C(240.0);
    }
    *hue = h;
}

int aek_hue_classes_init(aek_hue_classes *c, const aek_hue *hues, int n, real saturation_pct,
                         real brightness_pct)
{
    int k;

    if (n < 0 || (n > 0 && hues == 0)) {
        return AEK_LIGHT_EHUE;
    }
    for (k = 0; k < n; k++) {
        if (hues[k].color < 0 || hues[k].color >= AEK_LIGHT_COLORS) {
            return AEK_LIGHT_EHUE;
        }
    }
    c->hues = hues;
    c->n = n;
    c->saturation = saturation_pct;
    c->brightness = brightness_pct;
    return AEK_LIGHT_OK;
}

int aek_hue_classes_classify(const aek_hue_classes *c, real hue, real saturation, real brightness)
{
    int k;

    if (saturation < c->saturation || brightness < c->brightness) {
        return -1;
    }
    for (k = 0; k < c->n; k++) {
        const real lo = c->hues[k].lo_deg;
        const real hi = c->hues[k].hi_deg;
        if (lo <= hi) {
            if (lo <= hue && hue <= hi) {
                return c->hues[k].color;
            }
        } else if (hue >= lo || hue <= hi) { /* a range through 0 */
            return c->hues[k].color;
        }
    }
    return -1;
}
