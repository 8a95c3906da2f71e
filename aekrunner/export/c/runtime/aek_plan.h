/* A compiled plan as constant C tables: the format the exporter emits (a port of aekrunner/plan.py).
 *
 * Everything here is read-only data; the runtime (aek_runtime.h) never writes it. Names bound in
 * the plan stay bound: a branch holds the index of the item to go to in `items`, or
 * AEK_BRANCH_FINISH / AEK_BRANCH_ABORT (aek_conditions.h), and names are indexes into the string
 * tables at the end, which only the events refer to (UTF-8, NUL-terminated).
 *
 * - A block: its section, its drive method (aek_method) and optional ramp (aek_ramp), PWM offset,
 *   its end conditions (`ends[0..n_ends-1]`, with their branches in `end_branches`, same order:
 *   aek_end.branch has no room for an abort reason), its corrections as indexes into
 *   `corrections`, the observation index of each of a scan's `detect` windows, and `next`.
 * - A decision: cases of (postfix expression, branch), then `otherwise`.
 * - An exit (finish, abort or next): its branch.
 *
 * A decision's expression is a flat postfix array: an AEK_EXPR_OBS node pushes observation `obs`,
 * AEK_EXPR_NOT pops one value and pushes its negation, AEK_EXPR_AND / AEK_EXPR_OR pop two and push
 * the result. Python's And(l, r) is [l..., r..., AND]. At most AEK_EXPR_STACK_MAX values are on
 * the stack at once (the exporter checks it).
 */
#ifndef AEK_PLAN_H
#define AEK_PLAN_H

#include "aek_balancer.h"
#include "aek_conditions.h"
#include "aek_controllers.h"
#include "aek_correction.h"
#include "aek_light.h"
#include "aek_real.h"

/* Depth of the decision evaluator's stack. */
#ifndef AEK_EXPR_STACK_MAX
#define AEK_EXPR_STACK_MAX 32
#endif

/* No reason (Branch.reason None); also "no name". */
#define AEK_NO_REASON (-1)

/* plan.Branch: `index` an item index, AEK_BRANCH_FINISH or AEK_BRANCH_ABORT (AEK_BRANCH_NEXT only
 * in end_branches: the end has no branch, the block goes on to `next`); `reason` the index of the
 * abort reason in plan->reasons, or AEK_NO_REASON (Python: None, read as "abort"). */
typedef struct {
    int index;
    int reason;
} aek_branch;

/* expression node operators */
#define AEK_EXPR_OBS 0
#define AEK_EXPR_NOT 1
#define AEK_EXPR_AND 2
#define AEK_EXPR_OR 3

typedef struct {
    int op;  /* AEK_EXPR_* */
    int obs; /* AEK_EXPR_OBS: index in plan->obs_names */
} aek_expr_node;

/* plan.Case */
typedef struct {
    const aek_expr_node *nodes;
    int n_nodes;
    aek_branch branch;
} aek_case;

/* plan.Block (its name and section are the item's) */
typedef struct {
    aek_method method;
    const aek_ramp *ramp; /* NULL: none */
    real pwm_offset;
    const aek_end *ends;
    const aek_branch *end_branches; /* n_ends entries */
    int n_ends;
    const int *corrections; /* indexes into plan->corrections, n_corrections entries */
    int n_corrections;
    const int *detect_obs; /* a scan: the observation index of each detect window, else NULL */
    aek_branch next;
} aek_block;

/* plan.Decision */
typedef struct {
    const aek_case *cases;
    int n_cases;
    aek_branch otherwise;
} aek_decision;

/* plan.Exit */
typedef struct {
    aek_branch branch;
} aek_exit;

#define AEK_ITEM_BLOCK 0
#define AEK_ITEM_DECISION 1
#define AEK_ITEM_EXIT 2

/* plan.Item: kind, section (index in section_names), name (index in item_names, AEK_NO_REASON
 * for an exit, which has none) and the fields of its kind. */
typedef struct {
    int kind; /* AEK_ITEM_* */
    int section;
    int name;
    union {
        aek_block block;
        aek_decision decision;
        aek_exit exit;
    } as;
} aek_item;

/* Profile.drive */
#define AEK_DRIVE_BALANCE 0 /* Balancer(balancer) */
#define AEK_DRIVE_DIRECT 1  /* DirectDrive() */

/* Profile.heading: where the odometry's heading changes come from */
#define AEK_HEADING_ODOMETRY 0 /* "odometry": the two wheels' encoders */
#define AEK_HEADING_IMU 1      /* "imu": the state's yaw, the gyro's rate integrated */

typedef struct {
    /* the profile (Interpreter's `profile`) */
    int drive;                     /* AEK_DRIVE_* */
    aek_balancer_params balancer;  /* balancer_params(profile), as Python computes it */
    real wheel_radius_mm;
    real half_tread_mm;
    real gyro_offset;              /* profile.gyro_offset, or 600.0 when None */
    int heading;                   /* AEK_HEADING_* */
    /* plan.Light */
    real white;
    real black;
    int has_gray;
    real gray;
    int smoothing;                 /* the window is max(1, smoothing) */
    const aek_hue *hues;           /* the hue ranges, checked in this order (n_hues entries) */
    int n_hues;
    real saturation_pct;           /* the least saturation of a hue's colour */
    real brightness_pct;           /* the least brightness of a hue's colour */
    int rgb;                       /* read the colour sensor (hal.color_rgb) and classify its hue */
    /* plan.Plan */
    const aek_item *items;
    int n_items;
    const aek_correction *corrections; /* in the plan's order; their `id` is their index */
    int n_corrections;
    aek_branch start;
    /* names, for events (UTF-8) */
    const char *const *section_names;
    int n_sections;
    const char *const *item_names;
    int n_item_names;
    const char *const *reasons;
    int n_reasons;
    const char *const *obs_names;
    int n_obs;
    const char *const *correction_names;
} aek_plan;

#endif
