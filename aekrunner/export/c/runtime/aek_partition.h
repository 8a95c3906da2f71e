/* Partition search (the seed's "tsuitate kensaku"): which screens stand where, from a scan in place.
 *
 * A port of aekrunner/runtime/partition.py (`PartitionSearch`), one function per Python method;
 * with AEK_REAL_DOUBLE it gives the Python results bit for bit. While a scan spins the robot,
 * each sonar sample closer than the range and within the angle window of the heading at scan
 * start is recorded as a hit (angle relative to scan start in degrees, counter-clockwise
 * positive, and distance in mm). A detection window (plan.Window without its name, which stays
 * in Python: the caller keeps windows in the plan's order) is seen if any hit lies between its
 * two angles, ends included, in either order.
 * No heap, no I/O, no mutable global state.
 */
#ifndef AEK_PARTITION_H
#define AEK_PARTITION_H

#include <stddef.h>
#include <stdint.h>

#include "aek_real.h"

/* Most hits one scan keeps: a sample every 50 ms, so 256 hits are 12.8 s of echoes in range,
 * longer than any scan of the course. Later hits are counted in `hits_lost`. */
#ifndef AEK_PARTITION_HITS_MAX
#define AEK_PARTITION_HITS_MAX 256
#endif

/* Most detection windows one observations() call takes (a scan block's `detect` list). */
#ifndef AEK_PARTITION_WINDOWS_MAX
#define AEK_PARTITION_WINDOWS_MAX 16
#endif

/* PartitionSearch's defaults: a wide angle window, a short range. */
#define AEK_PARTITION_ANGLE_WINDOW_DEG 120.0
#define AEK_PARTITION_RANGE_MM 450.0

/* Return codes. */
#define AEK_PARTITION_MISS 0        /* sample: not a hit */
#define AEK_PARTITION_HIT 1         /* sample: a hit, recorded */
#define AEK_PARTITION_OK 0          /* observations: done */
#define AEK_PARTITION_E_FULL (-1)   /* sample: a hit, but AEK_PARTITION_HITS_MAX are kept already */
#define AEK_PARTITION_E_WINDOWS (-2) /* observations: n < 0 or n > AEK_PARTITION_WINDOWS_MAX */

/* One hit: the tuple (rel, sonar_mm) of Python's `hits`. */
typedef struct {
    real rel_deg;
    real mm;
} aek_partition_hit;

/* A detection window: from_deg and to_deg relative to scan start, in any order. */
typedef struct {
    real from_deg;
    real to_deg;
} aek_window;

/* partition.PartitionSearch: the recording of one scan at a time. */
typedef struct {
    real angle_window_deg;
    real range_mm;
    aek_partition_hit hits[AEK_PARTITION_HITS_MAX];
    int n_hits;
    int32_t hits_lost; /* hits beyond AEK_PARTITION_HITS_MAX in this scan, not kept */
    real start_heading;
    int32_t samples;
} aek_partition_search;

/* PartitionSearch(angle_window_deg, range_mm); pass AEK_PARTITION_ANGLE_WINDOW_DEG and
 * AEK_PARTITION_RANGE_MM for Python's defaults. */
void aek_partition_search_init(aek_partition_search *s, real angle_window_deg, real range_mm);

/* PartitionSearch.begin: a new recording relative to this heading (no hits, no samples). */
void aek_partition_search_begin(aek_partition_search *s, real start_heading_deg);

/* PartitionSearch.sample: record one reading. AEK_PARTITION_HIT (Python's True),
 * AEK_PARTITION_MISS (False), or AEK_PARTITION_E_FULL for a hit that could not be kept. */
int aek_partition_search_sample(aek_partition_search *s, real heading_deg, real sonar_mm);

/* PartitionSearch.observations: out[i] = 1 if a hit lies in windows[i], else 0, for i < n.
 * AEK_PARTITION_OK, or AEK_PARTITION_E_WINDOWS (and out untouched) for a bad n. */
int aek_partition_search_observations(const aek_partition_search *s, const aek_window *windows,
                                      int n, int *out);

/* sizeof(aek_partition_search), for bindings (the ctypes tests) to check their mirror. */
size_t aek_partition_search_sizeof(void);

#endif
