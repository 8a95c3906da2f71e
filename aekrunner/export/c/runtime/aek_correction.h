/* Coordinate correction points: reset heading / X / Y where the course allows it.
 *
 * A port of aekrunner/runtime/correction.py (`corrected`, `CorrectionSet`), one function per
 * Python function or method; with AEK_REAL_DOUBLE it gives the Python results bit for bit.
 * A correction fires when the estimated position goes from outside to inside its area, at most
 * once per arming; being inside already when armed does not count as entering. An absolute
 * heading sets the nearest equivalent angle (current + wrap180(target - current)), so the
 * heading estimate stays continuous.
 *
 * Names stay out of C: a correction carries `id`, the index of its name in the plan's table of
 * corrections (the exporter's job), and the trace's events carry that id.
 * No heap, no I/O, no mutable global state.
 */
#ifndef AEK_CORRECTION_H
#define AEK_CORRECTION_H

#include <stddef.h>
#include <stdint.h>

#include "aek_geometry.h"
#include "aek_real.h"

/* Most corrections armed at once (one block's `correct` list). */
#ifndef AEK_CORRECTIONS_MAX
#define AEK_CORRECTIONS_MAX 64
#endif

/* Most events the set keeps for the trace; later ones are counted in `events_lost`. */
#ifndef AEK_CORRECTION_EVENTS_MAX
#define AEK_CORRECTION_EVENTS_MAX 64
#endif

/* Return codes. */
#define AEK_CORRECTION_OK 0
#define AEK_CORRECTION_E_TOO_MANY (-1) /* arming more than AEK_CORRECTIONS_MAX (or n < 0) */

/* Bits of the `written` mask of aek_correction_set_check: which pose fields a correction set. */
#define AEK_POSE_X 1u
#define AEK_POSE_Y 2u
#define AEK_POSE_HEADING 4u

/* The estimate that corrections read and write (Python's `Pose` protocol, which `Odometry`
 * fits; in the shared state these are `x`, `y` and `heading`): position in mm and the
 * continuous (unwrapped) heading in degrees, counter-clockwise positive. A later step merges it
 * with the odometry's and the shared state's structs. */
typedef struct {
    real x;
    real y;
    real heading; /* heading_deg */
} aek_pose;

/* plan.Adjust, or None: a value that is absolute (value) or relative (current + value). */
typedef struct {
    int present;  /* 0: None, the field is left alone */
    int relative; /* 0: set to value; else add value */
    real value;
} aek_adjust;

/* plan.Correction: where (its area, as a region) and what to set. */
typedef struct {
    int id; /* index of the correction's name in the plan's table (the name stays in Python) */
    aek_region area;
    aek_adjust heading;
    aek_adjust x;
    aek_adjust y;
} aek_correction;

/* correction.CorrectionEvent: a correction applied, for the trace. */
typedef struct {
    int32_t time_ms;
    int id; /* the correction's id */
    aek_pose before;
    aek_pose after;
} aek_correction_event;

/* correction.CorrectionSet: the armed corrections and their edge detectors. `armed` points at
 * the caller's array (the plan's corrections, often constant data), which must outlive the
 * arming: arming copies nothing but the pointer, so a set stays small on the robot. */
typedef struct {
    const aek_correction *armed;
    int n_armed;
    unsigned char inside[AEK_CORRECTIONS_MAX]; /* _inside: the position was in area i */
    unsigned char done[AEK_CORRECTIONS_MAX];   /* _done: correction i fired since armed */
    aek_correction_event events[AEK_CORRECTION_EVENTS_MAX];
    int n_events;
    int32_t events_lost; /* events beyond AEK_CORRECTION_EVENTS_MAX, not kept */
} aek_correction_set;

/* Adjust.apply: current + value if relative, else value (`present` is not looked at). */
real aek_adjust_apply(const aek_adjust *a, real current);

/* corrected(spec, x, y, heading_deg): the pose after applying spec, into *out. */
void aek_corrected(const aek_correction *spec, real x, real y, real heading_deg, aek_pose *out);

/* CorrectionSet(): nothing armed, no events. */
void aek_correction_set_init(aek_correction_set *s);

/* CorrectionSet.armed, as a count: how many corrections are armed. */
int aek_correction_set_armed_count(const aek_correction_set *s);

/* CorrectionSet.arm(specs, pose): arm specs[0..n-1] (kept by pointer, in this order). An area
 * that already contains the pose waits until the robot has left it and entered again. Beyond
 * AEK_CORRECTIONS_MAX (or for n < 0) the set is disarmed, so that no stale correction fires, and
 * AEK_CORRECTION_E_TOO_MANY is returned. */
int aek_correction_set_arm(aek_correction_set *s, const aek_correction *specs, int n,
                           const aek_pose *pose);

/* CorrectionSet.disarm(). The events stay. */
void aek_correction_set_disarm(aek_correction_set *s);

/* CorrectionSet.check(pose, time_ms): apply, in arming order, every armed correction whose area
 * was just entered for the first time since it was armed; return how many fired. All areas are
 * tested on the position before this update's corrections. If `written` is not NULL it receives
 * the AEK_POSE_* bits of the pose fields that were set (so that the caller can pass them on to
 * the odometry, as Python's pose.set_pose does). */
int aek_correction_set_check(aek_correction_set *s, aek_pose *pose, int32_t time_ms,
                             unsigned *written);

/* Struct sizes, for bindings (the ctypes tests) to check their mirrors. */
size_t aek_pose_sizeof(void);
size_t aek_correction_sizeof(void);
size_t aek_correction_set_sizeof(void);

#endif
