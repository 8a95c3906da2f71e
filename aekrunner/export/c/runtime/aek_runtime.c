/* The runtime: tasks, scheduler and interpreter. See aek_runtime.h. */
#include "aek_runtime.h"

#include <math.h>
#include <string.h>

#define PITCH_LEAK_S 1.0

/* ---- events ----------------------------------------------------------------------------------- */

static aek_event *emit(aek_runtime *rt, int32_t time_ms, int type, int a, int b, int c)
{
    int slot;
    aek_event *e;
    if (rt->ev_count == AEK_EVENTS_MAX) { /* a ring: the oldest goes */
        rt->ev_head = (rt->ev_head + 1) % AEK_EVENTS_MAX;
        rt->ev_count--;
        if (rt->events_lost < INT32_MAX) {
            rt->events_lost++;
        }
    }
    slot = (rt->ev_head + rt->ev_count) % AEK_EVENTS_MAX;
    e = &rt->events[slot];
    e->time_ms = time_ms;
    e->type = type;
    e->a = a;
    e->b = b;
    e->c = c;
    memset(e->pose, 0, sizeof e->pose);
    rt->ev_count++;
    return e;
}

static void emit_at_pose(aek_runtime *rt, int type, int a, int b, int c)
{
    aek_event *e = emit(rt, rt->state.time_ms, type, a, b, c);
    e->pose[0] = rt->state.x;
    e->pose[1] = rt->state.y;
    e->pose[2] = rt->state.heading;
}

int aek_runtime_event_pop(aek_runtime *rt, aek_event *out)
{
    if (rt->ev_count == 0) {
        return 0;
    }
    *out = rt->events[rt->ev_head];
    rt->ev_head = (rt->ev_head + 1) % AEK_EVENTS_MAX;
    rt->ev_count--;
    return 1;
}

/* ---- DriveTask -------------------------------------------------------------------------------- */

static void drive_set_stop(aek_runtime *rt)
{
    aek_drive_task *d = &rt->drive;
    if (d->started_controller) {
        aek_controller_stop(&d->controller, &rt->state);
        d->started_controller = 0;
    }
    aek_controller_init_stop(&d->controller);
    (void)aek_condition_set_init(&d->conditions, 0, 0);
    d->reached = 0;
    d->pending = 1;
}

static void drive_begin(aek_runtime *rt)
{
    aek_drive_task *d = &rt->drive;
    int rc;
    d->pending = 0;
    rc = aek_controller_start(&d->controller, &rt->state);
    aek_condition_set_start(&d->conditions, &rt->state);
    d->started_controller = 1;
    if (rc != AEK_CONTROLLER_OK) {
        aek_runtime_stop(rt, AEK_RESULT_ERROR, AEK_REASON_E_CONTROLLER);
    }
}

static void on_end(aek_runtime *rt, int fired);

static void drive_update(aek_runtime *rt)
{
    aek_drive_task *d = &rt->drive;
    aek_state *s = &rt->state;
    int fired;
    if (d->pending) {
        drive_begin(rt);
    }
    fired = aek_condition_set_check(&d->conditions, s);
    if (fired < 0 && d->reached && aek_controller_finished(&d->controller)) {
        fired = d->conditions.n; /* Reached, the last condition */
    }
    if (fired >= 0) {
        on_end(rt, fired);
        if (d->pending) {
            drive_begin(rt);
        }
    }
    if (aek_controller_update(&d->controller, s) != AEK_CONTROLLER_OK) {
        aek_runtime_stop(rt, AEK_RESULT_ERROR, AEK_REASON_E_CONTROLLER);
    }
}

static void drive_stop(aek_runtime *rt)
{
    aek_drive_task *d = &rt->drive;
    if (d->started_controller) {
        aek_controller_stop(&d->controller, &rt->state);
        d->started_controller = 0;
    }
}

/* ---- BalanceTask ------------------------------------------------------------------------------ */

static void balance_start(aek_runtime *rt)
{
    aek_balance_task *b = &rt->balance;
    if (b->drive_kind == AEK_DRIVE_BALANCE) {
        aek_balancer_reset(&b->balancer);
    } else {
        aek_direct_drive_reset(&b->direct);
    }
    rt->hal.encoders(rt->hal.ctx, &b->base_left, &b->base_right);
}

static void balance_update(aek_runtime *rt)
{
    aek_balance_task *b = &rt->balance;
    aek_state *s = &rt->state;
    real gyro, enc_l, enc_r, battery;
    int left = 0, right = 0, rc, saturated;
    gyro = rt->hal.gyro_raw(rt->hal.ctx);
    rt->hal.encoders(rt->hal.ctx, &enc_l, &enc_r);
    battery = rt->hal.battery_mv(rt->hal.ctx);
    if (b->drive_kind == AEK_DRIVE_BALANCE) {
        rc = aek_balancer_step(&b->balancer, s->forward, s->turn, gyro, s->gyro_offset,
                               enc_l - b->base_left, enc_r - b->base_right, battery, &left, &right);
        saturated = b->balancer.saturated;
    } else {
        rc = aek_direct_drive_step(&b->direct, s->forward, s->turn, &left, &right);
        saturated = b->direct.saturated;
    }
    if (rc == AEK_BALANCER_OK) {
        rc = aek_drive_apply(&b->drive, (real)left, (real)right, s->pwm_offset, saturated,
                             &left, &right);
    }
    if (rc != AEK_BALANCER_OK) {
        aek_runtime_stop(rt, AEK_RESULT_ERROR, AEK_REASON_E_BALANCER);
        return;
    }
    rt->hal.set_pwm(rt->hal.ctx, left, right);
    s->gyro = gyro;
    s->enc_left = enc_l;
    s->enc_right = enc_r;
    s->battery_mv = battery;
    s->pwm_left = left;
    s->pwm_right = right;
    s->pitch = s->pitch * b->pitch_keep + (gyro - s->gyro_offset) * b->dt_s;
    /* the gyro integrated without a leak: the heading of a profile that takes it from the IMU */
    s->yaw = s->yaw + (gyro - s->gyro_offset) * b->dt_s;
}

/* ---- LightTask -------------------------------------------------------------------------------- */

static void light_update(aek_runtime *rt)
{
    aek_light_task *l = &rt->light;
    aek_state *s = &rt->state;
    real raw = rt->hal.light_raw(rt->hal.ctx);
    real smooth = aek_moving_average_add(&l->filter, raw);
    real norm;
    int color;
    s->light_raw = raw;
    s->light_smooth = smooth;
    color = aek_light_calibration_normalise_classify(&l->calibration, smooth, &norm);
    s->light_norm = norm;
    s->color = color;
    if (l->rgb) {
        real r, g, b;
        int code;
        rt->hal.color_rgb(rt->hal.ctx, &r, &g, &b);
        aek_hsv(r, g, b, &s->hue, &s->saturation, &s->brightness);
        code = aek_hue_classes_classify(&l->hues, s->hue, s->saturation, s->brightness);
        if (code >= 0) {
            s->color = code;
        }
    }
}

static void light_start(aek_runtime *rt)
{
    aek_moving_average_reset(&rt->light.filter);
    if (!rt->light.rgb) { /* the colour sensor is never read: its fields stay at nothing */
        rt->state.hue = 0;
        rt->state.saturation = 0;
        rt->state.brightness = 0;
    }
}

/* ---- LocalizationTask ------------------------------------------------------------------------- */

static void localization_publish(aek_runtime *rt)
{
    aek_state *s = &rt->state;
    const aek_odometry *o = &rt->localization.odometry;
    s->x = o->x;
    s->y = o->y;
    s->heading = aek_odometry_heading_deg(o);
    s->distance = o->distance;
    s->min_x = o->min_x;
    s->max_x = o->max_x;
    s->min_y = o->min_y;
    s->max_y = o->max_y;
}

static void localization_start(aek_runtime *rt)
{
    real l, r;
    rt->hal.encoders(rt->hal.ctx, &l, &r);
    aek_odometry_reset_encoders(&rt->localization.odometry, l, r);
    aek_odometry_reset_yaw(&rt->localization.odometry, rt->state.yaw);
    localization_publish(rt);
}

/* CorrectionSet.check(odometry, time_ms), with the odometry as the pose: every read of the pose
 * goes through it (heading_deg = degrees(omega_rad) after each set_pose), as in Python. */
static void corrections_check(aek_runtime *rt, int32_t time_ms)
{
    aek_correction_set *cs = &rt->localization.corrections;
    aek_odometry *odo = &rt->localization.odometry;
    real x0 = odo->x;
    real y0 = odo->y;
    int i;
    for (i = 0; i < cs->n_armed; i++) {
        const aek_correction *spec = &cs->armed[i];
        int now_in = aek_region_contains(&spec->area, x0, y0);
        if (now_in && !cs->inside[i] && !cs->done[i]) {
            aek_pose before, after;
            cs->done[i] = 1;
            before.x = odo->x;
            before.y = odo->y;
            before.heading = aek_odometry_heading_deg(odo);
            aek_corrected(spec, before.x, before.y, before.heading, &after);
            aek_odometry_set_pose(odo, spec->x.present ? &after.x : 0,
                                  spec->y.present ? &after.y : 0,
                                  spec->heading.present ? &after.heading : 0);
            if (cs->n_events < AEK_CORRECTION_EVENTS_MAX) {
                aek_correction_event *e = &cs->events[cs->n_events++];
                e->time_ms = time_ms;
                e->id = spec->id;
                e->before = before;
                e->after = after;
            } else if (cs->events_lost < INT32_MAX) {
                cs->events_lost++;
            }
            {
                aek_event *ev = emit(rt, time_ms, AEK_EV_CORRECTION, spec->id, rt->current, 0);
                ev->pose[0] = before.x;
                ev->pose[1] = before.y;
                ev->pose[2] = before.heading;
                ev->pose[3] = after.x;
                ev->pose[4] = after.y;
                ev->pose[5] = after.heading;
            }
        }
        cs->inside[i] = (unsigned char)now_in;
    }
}

static void localization_update(aek_runtime *rt)
{
    aek_localization_task *t = &rt->localization;
    real l, r;
    int rc;
    rt->hal.encoders(rt->hal.ctx, &l, &r);
    if (t->imu) {
        rc = aek_odometry_update_yaw(&t->odometry, l, r, rt->state.yaw);
    } else {
        rc = aek_odometry_update(&t->odometry, l, r);
    }
    if (rc != AEK_ODOMETRY_OK) {
        aek_runtime_stop(rt, AEK_RESULT_ERROR, AEK_REASON_E_ODOMETRY);
        return;
    }
    if (t->corrections.n_armed > 0) {
        corrections_check(rt, rt->state.time_ms);
    }
    localization_publish(rt);
}

/* ---- PartitionTask ---------------------------------------------------------------------------- */

static void partition_update(aek_runtime *rt)
{
    aek_partition_task *p = &rt->partition;
    aek_state *s = &rt->state;
    real mm = rt->hal.sonar_mm(rt->hal.ctx);
    int32_t seq;
    s->sonar_mm = mm;
    seq = s->scan_seq;
    if (seq != p->seq) {
        p->seq = seq;
        aek_partition_search_begin(&p->search, s->scan_start_heading);
        p->shared = 1; /* s.scan_hits = self.search.hits: the state holds the search's list */
        s->scan_hits = p->search.n_hits;
    }
    if (s->scan_active) {
        (void)aek_partition_search_sample(&p->search, s->heading, mm);
        if (p->shared) {
            s->scan_hits = p->search.n_hits;
        }
    }
}

/* ---- the scheduler ---------------------------------------------------------------------------- */

static int *task_running(aek_runtime *rt, int id)
{
    switch (id) {
    case AEK_TASK_BALANCE: return &rt->balance.running;
    case AEK_TASK_LIGHT: return &rt->light.running;
    case AEK_TASK_LOCALIZATION: return &rt->localization.running;
    case AEK_TASK_PARTITION: return &rt->partition.running;
    case AEK_TASK_DRIVE: return &rt->drive.running;
    default: return &rt->host[id - AEK_TASK_HOST].running;
    }
}

static int task_period(const aek_runtime *rt, int id)
{
    switch (id) {
    case AEK_TASK_BALANCE: return rt->balance.period_ms;
    case AEK_TASK_LIGHT: return rt->light.period_ms;
    case AEK_TASK_LOCALIZATION: return rt->localization.period_ms;
    case AEK_TASK_PARTITION: return rt->partition.period_ms;
    case AEK_TASK_DRIVE: return rt->drive.period_ms;
    default: return rt->host[id - AEK_TASK_HOST].period_ms;
    }
}

static int task_priority(const aek_runtime *rt, int id)
{
    switch (id) {
    case AEK_TASK_BALANCE: return rt->balance.priority;
    case AEK_TASK_LIGHT: return rt->light.priority;
    case AEK_TASK_LOCALIZATION: return rt->localization.priority;
    case AEK_TASK_PARTITION: return rt->partition.priority;
    case AEK_TASK_DRIVE: return rt->drive.priority;
    default: return rt->host[id - AEK_TASK_HOST].priority;
    }
}

/* Task.begin: mark running, start() */
static void task_begin(aek_runtime *rt, int id)
{
    *task_running(rt, id) = 1;
    switch (id) {
    case AEK_TASK_BALANCE: balance_start(rt); break;
    case AEK_TASK_LIGHT: light_start(rt); break;
    case AEK_TASK_LOCALIZATION: localization_start(rt); break;
    case AEK_TASK_PARTITION: rt->partition.seq = rt->state.scan_seq; break;
    default: break; /* drive and host tasks have no start */
    }
}

static void task_update(aek_runtime *rt, int id)
{
    switch (id) {
    case AEK_TASK_BALANCE: balance_update(rt); break;
    case AEK_TASK_LIGHT: light_update(rt); break;
    case AEK_TASK_LOCALIZATION: localization_update(rt); break;
    case AEK_TASK_PARTITION: partition_update(rt); break;
    case AEK_TASK_DRIVE: drive_update(rt); break;
    default: {
        aek_host_task *h = &rt->host[id - AEK_TASK_HOST];
        if (h->run != 0) {
            h->run(h->ctx, rt);
        }
        break;
    }
    }
}

static void task_stop(aek_runtime *rt, int id)
{
    switch (id) {
    case AEK_TASK_BALANCE: rt->hal.set_pwm(rt->hal.ctx, 0, 0); break;
    case AEK_TASK_DRIVE: drive_stop(rt); break;
    case AEK_TASK_LIGHT:
    case AEK_TASK_LOCALIZATION:
    case AEK_TASK_PARTITION: break;
    default: {
        aek_host_task *h = &rt->host[id - AEK_TASK_HOST];
        if (h->stop != 0) {
            h->stop(h->ctx, rt);
        }
        break;
    }
    }
}

static int64_t gcd64(int64_t a, int64_t b)
{
    while (b != 0) {
        int64_t t = a % b;
        a = b;
        b = t;
    }
    return a;
}

/* the Scheduler's constructor: order by (-priority, registration), tick = GCD, hyperperiod = LCM */
static int schedule(aek_runtime *rt)
{
    int n = AEK_TASK_HOST + rt->n_host;
    int i, j;
    int64_t tick, hyper;
    for (i = 0; i < n; i++) {
        int id = i;
        /* insertion sort, stable: ties keep registration order */
        for (j = i; j > 0 && task_priority(rt, rt->order[j - 1]) < task_priority(rt, id); j--) {
            rt->order[j] = rt->order[j - 1];
        }
        rt->order[j] = id;
    }
    rt->n_tasks = n;
    for (i = 0; i < n; i++) {
        rt->stats[i].period_ms = task_period(rt, i);
        rt->stats[i].priority = task_priority(rt, i);
    }
    tick = task_period(rt, rt->order[0]);
    hyper = tick;
    for (i = 1; i < n; i++) {
        int64_t p = task_period(rt, rt->order[i]);
        tick = gcd64(tick, p);
        hyper = hyper / gcd64(hyper, p) * p;
        if (hyper > INT32_MAX) {
            return -1;
        }
    }
    rt->tick_ms = (int32_t)tick;
    rt->hyperperiod_ms = (int32_t)hyper;
    return 0;
}

static int task_due(const aek_runtime *rt, int id, int32_t slot)
{
    return ((int64_t)slot * rt->tick_ms) % task_period(rt, id) == 0;
}

static int slot_busy(const aek_runtime *rt, int32_t slot)
{
    int i;
    for (i = 0; i < rt->n_tasks; i++) {
        if (task_due(rt, rt->order[i], slot)) {
            return 1;
        }
    }
    return 0;
}

/* _span[i]: ticks from slot i to the next slot with a task due */
static int32_t span(const aek_runtime *rt, int32_t i)
{
    int32_t n = rt->hyperperiod_ms / rt->tick_ms;
    int32_t k;
    for (k = 1; k <= n; k++) {
        if (slot_busy(rt, (i + k) % n)) {
            return k;
        }
    }
    return n; /* not reached: slot 0 has every task due */
}

/* One task's run at this instant: begin (the first time) and update, timed and counted as
 * Scheduler.run_until times and counts them. */
static void run_one(aek_runtime *rt, int id)
{
    if (rt->clock_ns != 0) {
        int64_t t0 = rt->clock_ns(rt->clock_ctx), el;
        if (!*task_running(rt, id)) {
            task_begin(rt, id);
        }
        task_update(rt, id);
        el = rt->clock_ns(rt->clock_ctx) - t0;
        rt->stats[id].total_ns += el;
        if (el > rt->stats[id].max_ns) {
            rt->stats[id].max_ns = el;
        }
    } else {
        if (!*task_running(rt, id)) {
            task_begin(rt, id);
        }
        task_update(rt, id);
    }
    if (rt->stats[id].calls < INT32_MAX) {
        rt->stats[id].calls++;
    }
}

int32_t aek_runtime_run(aek_runtime *rt, int32_t until_ms)
{
    int32_t nslots, dt, i, now, begin, k;
    int t;
    aek_runtime_begin(rt);
    rt->stop_requested = 0;
    nslots = rt->hyperperiod_ms / rt->tick_ms;
    dt = rt->tick_ms;
    i = rt->slot;
    now = rt->now_ms;
    begin = now;
    while (now < until_ms && !rt->stop_requested) {
        rt->state.time_ms = now;
        for (t = 0; t < rt->n_tasks; t++) {
            int id = rt->order[t];
            if (!task_due(rt, id, i)) {
                continue;
            }
            run_one(rt, id);
        }
        k = span(rt, i);
        if ((int64_t)now + (int64_t)k * dt > until_ms) { /* never past the end asked for */
            int32_t c = (int32_t)(((int64_t)until_ms - now + dt - 1) / dt);
            k = c > 1 ? c : 1;
        }
        if (rt->stop_requested) {
            k = 1;
        }
        rt->hal.advance(rt->hal.ctx, k * dt);
        now += k * dt;
        i = (i + k) % nslots;
        rt->now_ms = now;
    }
    rt->slot = i;
    rt->state.time_ms = now;
    return now - begin;
}

void aek_runtime_tick(aek_runtime *rt, int32_t now_ms)
{
    int t;
    aek_runtime_begin(rt);
    rt->state.time_ms = now_ms;
    rt->now_ms = now_ms;
    for (t = 0; t < rt->n_tasks; t++) {
        int id = rt->order[t];
        if (((int64_t)now_ms - rt->start_ms) % task_period(rt, id) == 0) {
            run_one(rt, id);
        }
    }
}

void aek_runtime_run_task(aek_runtime *rt, int id, int32_t now_ms)
{
    if (id < 0 || id >= AEK_TASK_HOST + rt->n_host) {
        return;
    }
    aek_runtime_begin(rt);
    rt->state.time_ms = now_ms;
    run_one(rt, id);
}

void aek_runtime_step(aek_runtime *rt)
{
    aek_runtime_begin(rt);
    (void)aek_runtime_run(rt, rt->now_ms + rt->tick_ms);
}

void aek_runtime_shutdown(aek_runtime *rt)
{
    int t;
    for (t = rt->n_tasks - 1; t >= 0; t--) {
        int id = rt->order[t];
        int *running = task_running(rt, id);
        if (*running) {
            *running = 0;
            task_stop(rt, id);
        }
    }
}

/* ---- the interpreter -------------------------------------------------------------------------- */

static int is_block(const aek_runtime *rt, int index)
{
    return index >= 0 && index < rt->plan->n_items && rt->plan->items[index].kind == AEK_ITEM_BLOCK;
}

static void enter_section(aek_runtime *rt, int section)
{
    if (rt->last_section != section) {
        rt->last_section = section;
        emit(rt, rt->state.time_ms, AEK_EV_SECTION, section, 0, 0);
    }
}

/* _eval over the postfix nodes: a name not observed reads false; a malformed expression too */
static int eval_expr(const aek_runtime *rt, const aek_expr_node *nodes, int n)
{
    unsigned char stack[AEK_EXPR_STACK_MAX];
    int depth = 0, i;
    for (i = 0; i < n; i++) {
        const aek_expr_node *e = &nodes[i];
        if (e->op == AEK_EXPR_OBS) {
            if (depth >= AEK_EXPR_STACK_MAX) {
                return 0;
            }
            stack[depth++] = (unsigned char)(e->obs >= 0 && e->obs < rt->plan->n_obs
                                             && rt->observations[e->obs]);
        } else if (e->op == AEK_EXPR_NOT) {
            if (depth < 1) {
                return 0;
            }
            stack[depth - 1] = (unsigned char)!stack[depth - 1];
        } else {
            if (depth < 2) {
                return 0;
            }
            depth--;
            if (e->op == AEK_EXPR_AND) {
                stack[depth - 1] = (unsigned char)(stack[depth - 1] && stack[depth]);
            } else {
                stack[depth - 1] = (unsigned char)(stack[depth - 1] || stack[depth]);
            }
        }
    }
    return depth == 1 ? stack[0] : 0;
}

static aek_branch decide(aek_runtime *rt, int index)
{
    const aek_decision *d = &rt->plan->items[index].as.decision;
    int n;
    for (n = 0; n < d->n_cases; n++) {
        if (eval_expr(rt, d->cases[n].nodes, d->cases[n].n_nodes)) {
            emit(rt, rt->state.time_ms, AEK_EV_DECISION, index, n, 0);
            return d->cases[n].branch;
        }
    }
    emit(rt, rt->state.time_ms, AEK_EV_DECISION, index, -1, 0);
    return d->otherwise;
}

static void start_block(aek_runtime *rt, int index)
{
    const aek_block *b = &rt->plan->items[index].as.block;
    aek_localization_task *loc = &rt->localization;
    aek_controller controller;
    aek_pose pose;
    int i, rc;
    rt->current = index;
    rt->block_started_ms = rt->state.time_ms;
    /* validated by init: neither fails */
    (void)aek_controller_from_plan(&controller, &b->method, b->ramp,
                                   aek_light_calibration_polarity(&rt->light.calibration));
    if (b->method.kind == AEK_METHOD_SCAN) {
        rt->partition.search.range_mm = b->method.as.scan.range_mm;
    }
    rt->state.pwm_offset = b->pwm_offset;
    for (i = 0; i < b->n_corrections; i++) {
        loc->armed[i] = rt->plan->corrections[b->corrections[i]];
    }
    pose.x = loc->odometry.x;
    pose.y = loc->odometry.y;
    pose.heading = aek_odometry_heading_deg(&loc->odometry);
    (void)aek_correction_set_arm(&loc->corrections, loc->armed, b->n_corrections, &pose);
    /* drive.set_block(controller, ConditionSet(conditions)) */
    drive_set_stop(rt);
    rt->drive.controller = controller;
    rc = aek_condition_set_init(&rt->drive.conditions, b->ends, b->n_ends);
    (void)rc;
    rt->drive.reached = aek_method_ends_itself(&b->method);
    emit_at_pose(rt, AEK_EV_BLOCK_START, index, 0, 0);
}

static void close_block(aek_runtime *rt, int fired, int result)
{
    const aek_block *b;
    int index = rt->current;
    if (!is_block(rt, index)) {
        return;
    }
    b = &rt->plan->items[index].as.block;
    emit_at_pose(rt, AEK_EV_BLOCK_END, index, fired, result);
    if (b->method.kind == AEK_METHOD_SCAN) {
        const aek_scan_method *sm = &b->method.as.scan;
        aek_window windows[AEK_PARTITION_WINDOWS_MAX];
        int seen[AEK_PARTITION_WINDOWS_MAX];
        real sign = sm->direction == AEK_DIRECTION_LEFT ? 1.0 : -1.0;
        int i, mask;
        for (i = 0; i < sm->n_detect; i++) {
            real a = sign * sm->detect[i].from_deg;
            real c = sign * sm->detect[i].to_deg;
            windows[i].from_deg = c < a ? c : a; /* min(a, c) */
            windows[i].to_deg = c > a ? c : a;   /* max(a, c) */
        }
        (void)aek_partition_search_observations(&rt->partition.search, windows, sm->n_detect, seen);
        memset(rt->observations, 0, sizeof rt->observations);
        mask = 0;
        for (i = 0; i < sm->n_detect; i++) {
            rt->observations[b->detect_obs[i]] = (unsigned char)seen[i];
            mask |= seen[i] ? 1 << i : 0;
        }
        emit(rt, rt->state.time_ms, AEK_EV_SCAN_RESULT, index, mask, 0);
    }
    aek_correction_set_disarm(&rt->localization.corrections);
    rt->last_block = index;
    rt->current = -1;
}

void aek_runtime_stop(aek_runtime *rt, int result, int reason)
{
    int block;
    if (rt->result != AEK_RESULT_NONE) {
        return;
    }
    block = is_block(rt, rt->current) ? rt->current : rt->last_block;
    close_block(rt, -1, result);
    rt->result = result;
    rt->reason = reason;
    emit(rt, rt->state.time_ms, AEK_EV_RESULT, result, reason, block);
    drive_set_stop(rt);
    rt->stop_requested = 1;
}

static void go_to(aek_runtime *rt, aek_branch target)
{
    int hop;
    for (hop = 0; hop < AEK_MAX_HOPS; hop++) {
        const aek_item *item;
        if (target.index == AEK_BRANCH_FINISH) {
            aek_runtime_stop(rt, AEK_RESULT_FINISHED, AEK_REASON_FINISH);
            return;
        }
        if (target.index == AEK_BRANCH_ABORT) {
            aek_runtime_stop(rt, AEK_RESULT_ABORTED,
                             target.reason >= 0 ? target.reason : AEK_REASON_ABORT);
            return;
        }
        item = &rt->plan->items[target.index]; /* validated by init */
        enter_section(rt, item->section);
        if (item->kind == AEK_ITEM_BLOCK) {
            start_block(rt, target.index);
            return;
        }
        if (item->kind == AEK_ITEM_DECISION) {
            target = decide(rt, target.index);
        } else {
            target = item->as.exit.branch;
        }
    }
    aek_runtime_stop(rt, AEK_RESULT_ABORTED, AEK_REASON_HOPS);
}

/* _restarted_too_often(b) */
static int restarted_too_often(aek_runtime *rt, int index)
{
    int i;
    if (rt->state.time_ms - rt->block_started_ms > AEK_DRIVE_PERIOD_MS) {
        rt->n_quick = 0;
        rt->restarts = 0;
        return 0;
    }
    for (i = 0; i < rt->n_quick; i++) {
        if (rt->quick_items[i] == index) {
            break;
        }
    }
    if (i < rt->n_quick) {
        rt->restarts++;
        rt->quick_visits[i]++;
    } else {
        rt->quick_items[rt->n_quick] = index;
        rt->quick_visits[rt->n_quick] = 1;
        rt->n_quick++;
    }
    return rt->restarts >= AEK_MAX_RESTARTS;
}

static void on_end(aek_runtime *rt, int fired)
{
    int index = rt->current;
    const aek_block *b = &rt->plan->items[index].as.block;
    int looping = restarted_too_often(rt, index);
    close_block(rt, fired, AEK_RESULT_NONE);
    if (looping) {
        aek_runtime_stop(rt, AEK_RESULT_ABORTED, AEK_REASON_RESTARTS);
        return;
    }
    if (fired < b->n_ends && b->end_branches[fired].index != AEK_BRANCH_NEXT) {
        emit(rt, rt->state.time_ms, AEK_EV_BRANCH, index, fired, 0);
        go_to(rt, b->end_branches[fired]);
    } else {
        go_to(rt, b->next);
    }
}

void aek_runtime_begin(aek_runtime *rt)
{
    if (rt->started) {
        return;
    }
    rt->started = 1;
    emit(rt, rt->state.time_ms, AEK_EV_RUN_START, 0, 0, 0);
    go_to(rt, rt->plan->start);
}

int aek_runtime_run_plan(aek_runtime *rt)
{
    int32_t start, end;
    aek_runtime_begin(rt);
    start = rt->state.time_ms;
    end = start + rt->time_limit_ms;
    while (rt->result == AEK_RESULT_NONE && rt->now_ms < end) {
        int32_t chunk = rt->now_ms + AEK_CHUNK_MS;
        (void)aek_runtime_run(rt, chunk < end ? chunk : end);
        if (!(isfinite(rt->state.x) && isfinite(rt->state.y) && isfinite(rt->state.heading))) {
            aek_runtime_stop(rt, AEK_RESULT_ERROR, AEK_REASON_POSE_NAN);
        }
    }
    aek_runtime_time_out(rt);
    aek_runtime_shutdown(rt);
    return rt->result;
}

void aek_runtime_time_out(aek_runtime *rt)
{
    if (rt->result == AEK_RESULT_NONE) {
        rt->reason_block = rt->current;
        aek_runtime_stop(rt, AEK_RESULT_TIMED_OUT, AEK_REASON_TIMED_OUT);
    }
}

void aek_runtime_set_clock(aek_runtime *rt, aek_clock_fn clock, void *ctx)
{
    rt->clock_ns = clock;
    rt->clock_ctx = ctx;
}

const aek_task_stats *aek_runtime_task_stats(const aek_runtime *rt, int k, int *id)
{
    if (k < 0 || k >= rt->n_tasks) {
        return 0;
    }
    *id = rt->order[k];
    return &rt->stats[*id];
}

int32_t aek_runtime_now_ms(const aek_runtime *rt)
{
    return rt->now_ms;
}

int aek_runtime_result(const aek_runtime *rt)
{
    return rt->result;
}

const aek_partition_search *aek_runtime_partition(const aek_runtime *rt)
{
    return &rt->partition.search;
}

int aek_runtime_current(const aek_runtime *rt)
{
    return rt->current;
}

real aek_runtime_saturation_pct(const aek_runtime *rt)
{
    return aek_drive_saturation_pct(&rt->balance.drive);
}

/* ---- construction ----------------------------------------------------------------------------- */

static int branch_ok(const aek_plan *p, aek_branch b, int next_ok)
{
    if (b.index == AEK_BRANCH_FINISH) {
        return 1;
    }
    if (b.index == AEK_BRANCH_ABORT) {
        return b.reason == AEK_NO_REASON || (b.reason >= 0 && b.reason < p->n_reasons);
    }
    if (b.index == AEK_BRANCH_NEXT) {
        return next_ok;
    }
    return b.index >= 0 && b.index < p->n_items;
}

static int expr_ok(const aek_plan *p, const aek_expr_node *nodes, int n)
{
    int depth = 0, i;
    for (i = 0; i < n; i++) {
        switch (nodes[i].op) {
        case AEK_EXPR_OBS:
            if (nodes[i].obs < 0 || nodes[i].obs >= p->n_obs || ++depth > AEK_EXPR_STACK_MAX) {
                return 0;
            }
            break;
        case AEK_EXPR_NOT:
            if (depth < 1) {
                return 0;
            }
            break;
        case AEK_EXPR_AND:
        case AEK_EXPR_OR:
            if (depth < 2) {
                return 0;
            }
            depth--;
            break;
        default:
            return 0;
        }
    }
    return depth == 1;
}

/* Everything start_block and goto rely on; uses rt->drive.conditions as scratch. */
static int validate(aek_runtime *rt, const aek_plan *p)
{
    int i, j;
    if (p->n_items < 0 || p->n_items > AEK_RUNTIME_ITEMS_MAX || p->n_obs < 0 || p->n_obs > AEK_OBS_MAX
        || p->n_corrections < 0 || !branch_ok(p, p->start, 0)
        || (p->heading != AEK_HEADING_ODOMETRY && p->heading != AEK_HEADING_IMU)) {
        return AEK_REASON_E_PLAN;
    }
    for (i = 0; i < p->n_items; i++) {
        const aek_item *it = &p->items[i];
        if (it->section < 0 || it->section >= p->n_sections) {
            return AEK_REASON_E_PLAN;
        }
        if (it->kind == AEK_ITEM_BLOCK) {
            const aek_block *b = &it->as.block;
            aek_controller c;
            if (aek_controller_from_plan(&c, &b->method, b->ramp, 1) != AEK_CONTROLLER_OK) {
                return AEK_REASON_E_CONTROLLER;
            }
            if (b->n_ends < 0 || b->n_ends > AEK_CONDITIONS_MAX
                || aek_condition_set_init(&rt->drive.conditions, b->ends, b->n_ends)
                != AEK_CONDITIONS_OK) {
                return AEK_REASON_E_CONDITIONS;
            }
            for (j = 0; j < b->n_ends; j++) {
                if (!branch_ok(p, b->end_branches[j], 1)) {
                    return AEK_REASON_E_PLAN;
                }
            }
            if (b->n_corrections < 0 || b->n_corrections > AEK_CORRECTIONS_MAX
                || !branch_ok(p, b->next, 0)) {
                return AEK_REASON_E_PLAN;
            }
            for (j = 0; j < b->n_corrections; j++) {
                if (b->corrections[j] < 0 || b->corrections[j] >= p->n_corrections) {
                    return AEK_REASON_E_PLAN;
                }
            }
            if (b->method.kind == AEK_METHOD_SCAN) {
                const aek_scan_method *sm = &b->method.as.scan;
                if (sm->n_detect < 0 || sm->n_detect > AEK_PARTITION_WINDOWS_MAX) {
                    return AEK_REASON_E_PLAN;
                }
                for (j = 0; j < sm->n_detect; j++) {
                    if (b->detect_obs[j] < 0 || b->detect_obs[j] >= p->n_obs) {
                        return AEK_REASON_E_PLAN;
                    }
                }
            }
        } else if (it->kind == AEK_ITEM_DECISION) {
            const aek_decision *d = &it->as.decision;
            if (d->n_cases < 0 || !branch_ok(p, d->otherwise, 0)) {
                return AEK_REASON_E_PLAN;
            }
            for (j = 0; j < d->n_cases; j++) {
                if (!expr_ok(p, d->cases[j].nodes, d->cases[j].n_nodes)
                    || !branch_ok(p, d->cases[j].branch, 0)) {
                    return AEK_REASON_E_PLAN;
                }
            }
        } else if (it->kind == AEK_ITEM_EXIT) {
            if (!branch_ok(p, it->as.exit.branch, 0)) {
                return AEK_REASON_E_PLAN;
            }
        } else {
            return AEK_REASON_E_PLAN;
        }
    }
    (void)aek_condition_set_init(&rt->drive.conditions, 0, 0);
    return 0;
}

int aek_runtime_init_at(aek_runtime *rt, const aek_plan *plan, const aek_hal *hal,
                        real x, real y, real heading_deg, int32_t time_limit_ms)
{
    int rc;
    memset(rt, 0, sizeof *rt);
    rt->plan = plan;
    rt->hal = *hal;
    rc = validate(rt, plan);
    if (rc != 0) {
        return rc;
    }
    if (plan->rgb && hal->color_rgb == 0) {
        return AEK_REASON_E_HAL;
    }
    aek_state_init(&rt->state, x, y, heading_deg, plan->gyro_offset);
    if (aek_light_calibration_init(&rt->light.calibration, plan->white, plan->black, plan->has_gray,
                                   plan->gray) != AEK_LIGHT_OK
        || aek_moving_average_init(&rt->light.filter, plan->smoothing > 1 ? plan->smoothing : 1)
        != AEK_LIGHT_OK
        || aek_odometry_init(&rt->localization.odometry, plan->wheel_radius_mm,
                             2.0 * plan->half_tread_mm, x, y, heading_deg) != AEK_ODOMETRY_OK) {
        return AEK_REASON_E_PLAN;
    }
    /* the hue classes only with rgb, as the Interpreter builds them (their table unread else) */
    rt->light.rgb = plan->rgb != 0;
    if (rt->light.rgb && aek_hue_classes_init(&rt->light.hues, plan->hues, plan->n_hues,
                                              plan->saturation_pct, plan->brightness_pct)
                         != AEK_LIGHT_OK) {
        return AEK_REASON_E_PLAN;
    }
    rt->localization.imu = plan->heading == AEK_HEADING_IMU;
    rt->balance.drive_kind = plan->drive;
    if (plan->drive == AEK_DRIVE_BALANCE) {
        aek_balancer_init(&rt->balance.balancer, &plan->balancer);
    } else {
        aek_direct_drive_init(&rt->balance.direct, 1.0);
    }
    aek_drive_init(&rt->balance.drive, 100);
    aek_partition_search_init(&rt->partition.search, AEK_PARTITION_ANGLE_WINDOW_DEG,
                              AEK_PARTITION_RANGE_MM);
    aek_correction_set_init(&rt->localization.corrections);
    aek_controller_init_stop(&rt->drive.controller);
    rt->drive.pending = 1;
    rt->balance.period_ms = 4;
    rt->balance.priority = 40;
    rt->balance.dt_s = rt->balance.period_ms / 1000.0;
    rt->balance.pitch_keep = 1.0 - rt->balance.dt_s / PITCH_LEAK_S;
    rt->light.period_ms = 4;
    rt->light.priority = 30;
    rt->localization.period_ms = 10;
    rt->localization.priority = 20;
    rt->partition.period_ms = 50;
    rt->partition.priority = 10;
    rt->drive.period_ms = AEK_DRIVE_PERIOD_MS;
    rt->drive.priority = 0;
    if (schedule(rt) != 0) {
        return AEK_REASON_E_PLAN;
    }
    rt->start_ms = hal->time_ms(hal->ctx);
    rt->now_ms = rt->start_ms;
    rt->time_limit_ms = time_limit_ms;
    rt->current = -1;
    rt->last_block = -1;
    rt->last_section = -1;
    rt->reason_block = -1;
    rt->result = AEK_RESULT_NONE;
    return 0;
}

int aek_runtime_init(aek_runtime *rt, const aek_plan *plan, const aek_hal *hal)
{
    return aek_runtime_init_at(rt, plan, hal, 0.0, 0.0, 0.0, 150000);
}

int aek_runtime_add_host_task(aek_runtime *rt, int period_ms, int priority,
                              void (*run)(void *ctx, aek_runtime *rt),
                              void (*stop)(void *ctx, aek_runtime *rt), void *ctx)
{
    aek_host_task *h;
    if (rt->n_host >= AEK_HOST_TASKS_MAX || period_ms <= 0 || rt->started) {
        return -1;
    }
    h = &rt->host[rt->n_host++];
    h->period_ms = period_ms;
    h->priority = priority;
    h->run = run;
    h->stop = stop;
    h->ctx = ctx;
    h->running = 0;
    if (schedule(rt) != 0) {
        rt->n_host--;
        (void)schedule(rt);
        return -1;
    }
    return 0;
}

int aek_runtime_loop_blocks(const aek_runtime *rt, int *out, int max)
{
    int i, n = 0;
    for (i = 0; i < rt->n_quick; i++) {
        if (rt->quick_visits[i] > 1) {
            if (n < max) {
                out[n] = rt->quick_items[i];
            }
            n++;
        }
    }
    return n;
}

size_t aek_runtime_sizeof(void) { return sizeof(aek_runtime); }
size_t aek_event_sizeof(void) { return sizeof(aek_event); }
size_t aek_plan_sizeof(void) { return sizeof(aek_plan); }
size_t aek_item_sizeof(void) { return sizeof(aek_item); }
