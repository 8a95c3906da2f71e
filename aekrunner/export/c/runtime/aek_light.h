/* Light-sensor processing: a port of aekrunner/runtime/light.py.
 *
 * Flicker smoothing (aek_moving_average), calibration to white = 0.0 .. black = 1.0 and colour
 * classification (aek_light_calibration); for a plan that reads the colour sensor, its RGB counts
 * as hue, saturation and brightness (aek_hsv) and their colour class (aek_hue_classes). Built with AEK_REAL_DOUBLE and -ffp-contract=off, every
 * result equals the Python one bit for bit (for the Python 3.11 the project targets: see
 * aek_moving_average_add about sum()).
 */
#ifndef AEK_LIGHT_H
#define AEK_LIGHT_H

#include "aek_real.h"

#define AEK_LIGHT_WHITE 0
#define AEK_LIGHT_GRAY 1
#define AEK_LIGHT_BLACK 2
/* told by the colour sensor's hue (plan.COLOR_NAMES: the codes are their index there) */
#define AEK_LIGHT_RED 3
#define AEK_LIGHT_YELLOW 4
#define AEK_LIGHT_GREEN 5
#define AEK_LIGHT_BLUE 6
#define AEK_LIGHT_COLORS 7 /* how many codes there are */

/* RGB_FULL: the colour sensor's raw count on a perfect white, each channel */
#define AEK_RGB_FULL 1024.0

#define AEK_LIGHT_OK 0
#define AEK_LIGHT_EWINDOW 1 /* window < 1 or > AEK_MOVING_AVERAGE_MAX_WINDOW */
#define AEK_LIGHT_EEQUAL 2  /* white == black (Python: ValueError) */
#define AEK_LIGHT_EGRAY 3   /* gray not strictly between white and black (Python: ValueError) */
#define AEK_LIGHT_EHUE 4    /* a hue table the Python could not hold (Python: KeyError) */

/* The ring buffer is a fixed array (no heap): 64 samples are 256 ms at 4 ms a sample, far more
 * than a flicker period of 10 ms (100 Hz lamps). */
#ifndef AEK_MOVING_AVERAGE_MAX_WINDOW
#define AEK_MOVING_AVERAGE_MAX_WINDOW 64
#endif

/* Mean of the last `window` samples (fewer until the window has filled). */
typedef struct {
    int window;
    int i;   /* next slot of the ring */
    int n;   /* samples so far, at most window */
    real sum;
    real buf[AEK_MOVING_AVERAGE_MAX_WINDOW];
} aek_moving_average;

/* MovingAverage(window): AEK_LIGHT_EWINDOW (leaving *m unset) if window is out of 1..MAX */
int aek_moving_average_init(aek_moving_average *m, int window);
void aek_moving_average_reset(aek_moving_average *m);
/* MovingAverage.add: add one sample and return the current mean */
real aek_moving_average_add(aek_moving_average *m, real sample);
/* MovingAverage.value: the current mean, 0.0 before the first sample */
real aek_moving_average_value(const aek_moving_average *m);

/* Calibrated white / black (and optional gray) levels, in raw sensor units. */
typedef struct {
    real white;
    real black;
    real gray;      /* meaningful only if has_gray */
    int has_gray;
    real scale;     /* 1 / (black - white) */
    real t_low;     /* white|gray boundary, normalised */
    real t_high;    /* gray|black boundary, normalised */
} aek_light_calibration;

/* LightCalibration(white, black, gray): has_gray 0 is Python's gray=None (gray then ignored).
 * Returns AEK_LIGHT_EEQUAL or AEK_LIGHT_EGRAY where Python raises (leaving *c partly set). */
int aek_light_calibration_init(aek_light_calibration *c, real white, real black,
                               int has_gray, real gray);
/* NXT_NOMINAL: white 400, black 800, gray 600 */
void aek_light_calibration_nxt_nominal(aek_light_calibration *c);
/* +1 if the raw value rises with darkness (NXT), -1 if it falls (EV3 reflect) */
int aek_light_calibration_polarity(const aek_light_calibration *c);
/* (white|gray, gray|black) boundaries in normalised units; equal without gray */
void aek_light_calibration_thresholds(const aek_light_calibration *c, real *t_low, real *t_high);
real aek_light_calibration_normalise(const aek_light_calibration *c, real raw);
/* AEK_LIGHT_WHITE, _GRAY or _BLACK for a normalised value (boundaries go to the darker class) */
int aek_light_calibration_classify_norm(const aek_light_calibration *c, real norm);
/* normalise_classify: writes normalise(raw) to *norm and returns its class */
int aek_light_calibration_normalise_classify(const aek_light_calibration *c, real raw, real *norm);
int aek_light_calibration_classify(const aek_light_calibration *c, real raw);
/* COLOR_NAMES[code]: "white", "gray", "black", "red", "yellow", "green", "blue"; NULL for any
 * other code */
const char *aek_light_color_name(int code);

/* hsv(r, g, b): the hue in degrees (0 <= hue < 360), the saturation and the brightness (HSV's
 * value) in % of raw RGB counts (0 .. AEK_RGB_FULL), operation by operation as the Python. */
void aek_hsv(real r, real g, real b, real *hue, real *saturation, real *brightness);

/* plan.Hue: a colour class, hues from lo_deg to hi_deg (through 0 when lo_deg > hi_deg) */
typedef struct {
    int color; /* AEK_LIGHT_RED .. AEK_LIGHT_BLUE (any code from 0 to AEK_LIGHT_COLORS - 1) */
    real lo_deg;
    real hi_deg;
} aek_hue;

/* HueClasses: the plan's hue ranges (not copied: `hues` must outlive it), checked in order */
typedef struct {
    const aek_hue *hues;
    int n;
    real saturation; /* the least saturation of a hue's colour, % */
    real brightness; /* the least brightness, % */
} aek_hue_classes;

/* HueClasses(ranges, saturation_pct, brightness_pct): AEK_LIGHT_EHUE (leaving *c unset) for a
 * negative n, no table with n > 0, or a colour code out of 0 .. AEK_LIGHT_COLORS - 1 */
int aek_hue_classes_init(aek_hue_classes *c, const aek_hue *hues, int n, real saturation_pct,
                         real brightness_pct);
/* HueClasses.classify: the colour code of the first range that holds `hue`, or -1 when none does
 * or the colour is too grey (saturation) or too dark (brightness) */
int aek_hue_classes_classify(const aek_hue_classes *c, real hue, real saturation, real brightness);

#endif
