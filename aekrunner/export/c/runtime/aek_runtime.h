/* The runtime: the periodic tasks, their scheduler and the plan interpreter, over an aek_plan.
 *
 * A port of aekrunner/runtime/tasks.py (BalanceTask, LightTask, LocalizationTask, PartitionTask,
 * DriveTask), of the slot logic of scheduler.py and of the control flow of interpret.py
 * (Interpreter). With AEK_REAL_DOUBLE and no contraction it gives the Python runtime's state, bit
 * for bit, after every tick instant (tests/export/test_c_runtime.py checks it).
 *
 * The robot is reached only through aek_hal (hal.Robot's methods, with a context pointer). Tasks
 * that stay on the host (the Python TraceTask and SupervisorTask) are added as host tasks with
 * their period and priority: they run at the place in the order the Python scheduler gives them
 * (priority -10 and -20: after drive), and their periods take part in the tick and the spans.
 *
 * Events (block start/end, branches, decisions, sections, corrections, the result) go to a ring
 * buffer the host drains with aek_runtime_event_pop; the strings they name are the plan's tables.
 * No heap, no I/O, no recursion, no mutable global state.
 */
#ifndef AEK_RUNTIME_H
#define AEK_RUNTIME_H

#include <stddef.h>
#include <stdint.h>

#include "aek_balancer.h"
#include "aek_conditions.h"
#include "aek_controllers.h"
#include "aek_correction.h"
#include "aek_light.h"
#include "aek_odometry.h"
#include "aek_partition.h"
#include "aek_plan.h"
#include "aek_real.h"
#include "aek_state.h"

#ifndef AEK_EVENTS_MAX
#define AEK_EVENTS_MAX 256
#endif
#ifndef AEK_HOST_TASKS_MAX
#define AEK_HOST_TASKS_MAX 4
#endif
#ifndef AEK_RUNTIME_ITEMS_MAX
#define AEK_RUNTIME_ITEMS_MAX 256 /* most plan items (the restart guard counts visits per item) */
#endif
#ifndef AEK_OBS_MAX
#define AEK_OBS_MAX 64 /* most observation names of a plan */
#endif

/* interpret.py's limits */
#define AEK_MAX_HOPS 1000
#define AEK_MAX_RESTARTS 1000
#define AEK_CHUNK_MS 1000 /* Interpreter.run runs the scheduler in chunks of this (at most) */

/* The robot (hal.Robot). Every function gets `ctx`. `color_rgb` comes last, so that a robot
 * written before it (a positional initialiser) leaves it NULL: it is called only for a plan that
 * reads the colour sensor (plan->rgb), and such a plan is refused without it. */
typedef struct {
    void *ctx;
    void (*encoders)(void *ctx, real *left, real *right);
    real (*light_raw)(void *ctx);
    real (*gyro_raw)(void *ctx);
    real (*sonar_mm)(void *ctx); /* HUGE_VAL when nothing echoes */
    real (*battery_mv)(void *ctx);
    int32_t (*time_ms)(void *ctx);
    void (*set_pwm)(void *ctx, int left, int right);
    void (*advance)(void *ctx, int32_t dt_ms);
    /* the colour sensor's raw counts, 0 .. AEK_RGB_FULL a channel (a sensor without colour
     * gives its grey level in all three); may be NULL when plan->rgb is 0 */
    void (*color_rgb)(void *ctx, real *red, real *green, real *blue);
} aek_hal;

struct aek_runtime;

/* A task that stays on the host: run (and stop at shutdown, may be NULL) with its own context. */
typedef struct {
    int period_ms;
    int priority;
    void (*run)(void *ctx, struct aek_runtime *rt);
    void (*stop)(void *ctx, struct aek_runtime *rt);
    void *ctx;
    int running;
} aek_host_task;

/* results (RunResult.result): AEK_RESULT_NONE while running; a host verdict uses its own codes
 * from AEK_RESULT_HOST up */
#define AEK_RESULT_NONE 0
#define AEK_RESULT_FINISHED 1
#define AEK_RESULT_ABORTED 2
#define AEK_RESULT_TIMED_OUT 3
#define AEK_RESULT_ERROR 4
#define AEK_RESULT_HOST 16

/* reasons: an index into plan->reasons (>= 0), or one of these (the host formats the text) */
#define AEK_REASON_FINISH (-1)        /* "finish" */
#define AEK_REASON_ABORT (-2)         /* "abort" (an abort without a reason) */
#define AEK_REASON_HOPS (-3)          /* f"more than {MAX_HOPS} branches without a block: ..." */
#define AEK_REASON_RESTARTS (-4)      /* _loop_reason(): the blocks are rt->quick_items with
                                       * rt->quick_visits > 1, in that order */
#define AEK_REASON_TIMED_OUT (-5)     /* f"timed out in block {name!r} after {limit:g} s": the
                                       * block is the event's b, the limit rt->time_limit_ms */
#define AEK_REASON_POSE_NAN (-6)      /* "the pose estimate is not a number" */
#define AEK_REASON_E_BALANCER (-7)    /* C only: a mixer/drive error (Python raises) */
#define AEK_REASON_E_ODOMETRY (-8)    /* C only: an odometry error (Python raises) */
#define AEK_REASON_E_CONTROLLER (-9)  /* C only: a controller error (Python raises) */
#define AEK_REASON_E_CONDITIONS (-10) /* C only: a plan end refused (Python raises) */
#define AEK_REASON_E_PLAN (-11)       /* C only: a malformed table (bad index, too many) */
#define AEK_REASON_E_HAL (-12)        /* C only: the plan reads a HAL call the robot lacks
                                       * (color_rgb NULL for a plan with rgb) */

/* event types; a, b, c as listed */
#define AEK_EV_RUN_START 0   /* - */
#define AEK_EV_SECTION 1     /* a section index */
#define AEK_EV_BLOCK_START 2 /* a item index; pose: the state's x, y, heading */
#define AEK_EV_BLOCK_END 3   /* a item index, b fired end (n_ends: heading reached; -1: stopped,
                              * c the result code); pose: the state's x, y, heading */
#define AEK_EV_BRANCH 4      /* a item index, b end index */
#define AEK_EV_DECISION 5    /* a item index, b case index (-1: otherwise) */
#define AEK_EV_SCAN_RESULT 6 /* a item index, b the windows seen (bit k: detect window k) */
#define AEK_EV_CORRECTION 7  /* a correction id, b current item (-1: none); time its own; pose:
                              * the odometry's x, y, heading before, then after */
#define AEK_EV_RESULT 8      /* a result, b reason, c the block (current or last, -1: none) */

typedef struct {
    int32_t time_ms;
    int type;
    int a;
    int b;
    int c;
    real pose[6]; /* as the type says; else zero */
} aek_event;

/* A monotonic clock in ns for the tasks' statistics (the host's clock_gettime, a robot's
 * systick); without one, only the calls are counted. */
typedef int64_t (*aek_clock_fn)(void *ctx);

/* Scheduler.stats' figures of one task: runs, and the clock's total and longest run */
typedef struct {
    int period_ms;
    int priority;
    int32_t calls;
    int64_t total_ns;
    int64_t max_ns;
} aek_task_stats;

/* BalanceTask */
typedef struct {
    int period_ms;
    int priority;
    int running;
    int drive_kind; /* AEK_DRIVE_* */
    aek_balancer balancer;
    aek_direct_drive direct;
    aek_drive drive;
    real base_left;
    real base_right;
    real dt_s;
    real pitch_keep;
} aek_balance_task;

/* LightTask; with `rgb` (its hue classes not None) it reads the colour sensor too */
typedef struct {
    int period_ms;
    int priority;
    int running;
    aek_light_calibration calibration;
    aek_moving_average filter;
    int rgb;
    aek_hue_classes hues;
} aek_light_task;

/* LocalizationTask (its odometry and corrections; `armed` holds the armed corrections' copies);
 * `imu`: the heading's changes from the state's yaw, not the wheels */
typedef struct {
    int period_ms;
    int priority;
    int running;
    int imu;
    aek_odometry odometry;
    aek_correction_set corrections;
    aek_correction armed[AEK_CORRECTIONS_MAX];
} aek_localization_task;

/* PartitionTask */
typedef struct {
    int period_ms;
    int priority;
    int running;
    aek_partition_search search;
    int32_t seq;
    int shared; /* the state's scan_hits is the search's (after the first begin) */
} aek_partition_task;

/* DriveTask: the current block's controller and conditions; `reached` is the interpreter's
 * Reached condition, at index conditions.n */
typedef struct {
    int period_ms;
    int priority;
    int running;
    aek_controller controller;
    aek_condition_set conditions;
    int reached;
    int pending;
    int started_controller;
} aek_drive_task;

#define AEK_TASK_BALANCE 0
#define AEK_TASK_LIGHT 1
#define AEK_TASK_LOCALIZATION 2
#define AEK_TASK_PARTITION 3
#define AEK_TASK_DRIVE 4
#define AEK_TASK_HOST 5 /* host task k is AEK_TASK_HOST + k */
#define AEK_TASKS_MAX (AEK_TASK_HOST + AEK_HOST_TASKS_MAX)

typedef struct aek_runtime {
    aek_state state; /* first, so that a binding may read it at the struct's address */
    const aek_plan *plan;
    aek_hal hal;
    aek_balance_task balance;
    aek_light_task light;
    aek_localization_task localization;
    aek_partition_task partition;
    aek_drive_task drive;
    aek_host_task host[AEK_HOST_TASKS_MAX];
    int n_host;
    /* the scheduler */
    int order[AEK_TASKS_MAX]; /* task ids, highest priority first, ties in registration order */
    int n_tasks;
    int32_t tick_ms;
    int32_t hyperperiod_ms;
    int32_t slot;   /* index of the next instant in the hyperperiod */
    int32_t start_ms;
    int32_t now_ms;
    aek_task_stats stats[AEK_TASKS_MAX]; /* by task id */
    aek_clock_fn clock_ns;
    void *clock_ctx;
    int stop_requested;
    int started;    /* the plan's start was entered (Interpreter.run's goto) */
    /* the interpreter */
    int32_t time_limit_ms;
    int current;    /* item index of the running block, -1 */
    int last_block; /* _last_block, -1 */
    int32_t block_started_ms;
    int result;     /* AEK_RESULT_* (outcome) */
    int reason;
    int reason_block; /* AEK_REASON_TIMED_OUT: the block it timed out in (-1: none) */
    int last_section; /* sections[-1], -1 before the first */
    unsigned char observations[AEK_OBS_MAX];
    int quick_items[AEK_RUNTIME_ITEMS_MAX];  /* _quick's keys in insertion order */
    int32_t quick_visits[AEK_RUNTIME_ITEMS_MAX];
    int n_quick;
    int32_t restarts;
    int reported_corrections;
    /* the events */
    aek_event events[AEK_EVENTS_MAX];
    int ev_head;
    int ev_count;
    int32_t events_lost;
} aek_runtime;

/* Interpreter(plan, robot) with start_pose (0, 0, 0), time_limit_ms 150000; the tasks are bound,
 * nothing runs. AEK_REASON_E_* (< 0) on a refused plan (then nothing may be run), else 0. */
int aek_runtime_init(aek_runtime *rt, const aek_plan *plan, const aek_hal *hal);
int aek_runtime_init_at(aek_runtime *rt, const aek_plan *plan, const aek_hal *hal,
                        real x, real y, real heading_deg, int32_t time_limit_ms);
/* Add a host task (before the first step): -1 when full or the period is not positive. */
int aek_runtime_add_host_task(aek_runtime *rt, int period_ms, int priority,
                              void (*run)(void *ctx, aek_runtime *rt),
                              void (*stop)(void *ctx, aek_runtime *rt), void *ctx);
/* Interpreter.run's start: the run_start event and goto(plan.start); once (step and run do it). */
void aek_runtime_begin(aek_runtime *rt);
/* On the robot, where the platform's timer brings the next instant (hal.advance is not called):
 * - aek_runtime_tick: one tick instant at now_ms, every task due then (now_ms - start a multiple
 *   of its period), highest priority first: the order the simulator runs and the tests prove.
 *   Call it every tick_ms (the GCD of the periods: 2 ms) from one periodic task.
 * - aek_runtime_run_task: one task's body (AEK_TASK_*), for a platform that gives each task its
 *   own periodic task (the seed's 4/10/50 ms tasks and the drive task). Preemption then decides
 *   the order within an instant, which the simulator does not model. */
void aek_runtime_tick(aek_runtime *rt, int32_t now_ms);
void aek_runtime_run_task(aek_runtime *rt, int id, int32_t now_ms);
/* Scheduler.step: one tick instant (the due tasks, in order), then advance the robot one tick. */
void aek_runtime_step(aek_runtime *rt);
/* Scheduler.run_until(until_ms): whole ticks while the clock is before until_ms and no stop was
 * requested; the robot is advanced over empty instants in one call. Returns the ms that passed. */
int32_t aek_runtime_run(aek_runtime *rt, int32_t until_ms);
/* Interpreter.run: begin, run in chunks to the time limit (pose check after each), timed_out,
 * shutdown. Returns the result. */
int aek_runtime_run_plan(aek_runtime *rt);
/* Interpreter.stop(result, reason): ends the run at this instant (a host verdict, say). */
void aek_runtime_stop(aek_runtime *rt, int result, int reason);
/* Interpreter.run's end of time: stop with AEK_RESULT_TIMED_OUT in the current block. */
void aek_runtime_time_out(aek_runtime *rt);
/* Time each task with `clock` (NULL: count the calls only). */
void aek_runtime_set_clock(aek_runtime *rt, aek_clock_fn clock, void *ctx);
/* The k-th task in the scheduler's order (highest priority first): its statistics, and its id
 * (AEK_TASK_*) in *id; NULL past the last task. */
const aek_task_stats *aek_runtime_task_stats(const aek_runtime *rt, int k, int *id);
/* What a host that runs the chunks itself reads: the clock, the result (AEK_RESULT_NONE while
 * running), the running block's item index (-1: none). */
int32_t aek_runtime_now_ms(const aek_runtime *rt);
int aek_runtime_result(const aek_runtime *rt);
int aek_runtime_current(const aek_runtime *rt);
/* The partition search, whose hits a scan's result names. */
const aek_partition_search *aek_runtime_partition(const aek_runtime *rt);
/* Drive.saturation_pct: the share of balance ticks whose PWM was clipped, in percent. */
real aek_runtime_saturation_pct(const aek_runtime *rt);
/* Scheduler.shutdown: stop every started task, lowest priority first. */
void aek_runtime_shutdown(aek_runtime *rt);
/* _loop_reason's blocks: the items that restarted (visits > 1), in first-visit order, into
 * out[0..max-1]; returns how many there are (may exceed max). */
int aek_runtime_loop_blocks(const aek_runtime *rt, int *out, int max);
/* Take the oldest event: 1, or 0 when there is none. */
int aek_runtime_event_pop(aek_runtime *rt, aek_event *out);

size_t aek_runtime_sizeof(void);
size_t aek_event_sizeof(void);
size_t aek_plan_sizeof(void);
size_t aek_item_sizeof(void);

#endif
