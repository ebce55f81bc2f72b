/*
 * guard.c - the sample guard (guard.h): dropouts, invalid readings,
 * spikes, step changes, repeated and stuck readings, stroke level changes;
 * an unusable reading is replaced by the sample one stroke period earlier.
 * Fixed storage, O(period) work per tick, no allocation, no recursion.
 */
#include "guard.h"

#include <string.h>

static const char *const flag_names[CM_GUARD_NFLAGS] = {
    "missing", "invalid", "spike", "step", "repeat", "stuck", "level",
    "substituted"};

const char *cm_guard_flag_name(int i)
{
    return (i >= 0 && i < CM_GUARD_NFLAGS) ? flag_names[i] : "?";
}

void cm_guard_params_for_stroke(cm_guard_params *p, real_t ph_low,
                                real_t ph_high, real_t R, real_t dt,
                                real_t ph_max)
{
    real_t amp = ph_high > ph_low ? ph_high - ph_low : CM_R(0.0);
    real_t slope = CM_R(2.0) * CM_PI * R * dt * amp; /* per tick, eq. 25c */
    real_t per = CM_R(1.0) / (R * dt);
    p->ph_max = ph_max;
    p->max_jump = CM_R(1.5) * slope + CM_R(0.05);
    p->confirm_ticks = 3;
    p->stuck_ticks = amp > CM_R(0.0) ? 4 : 0;
    p->period_ticks = 0;
    if (isfinite(per) && per >= CM_R(1.5) &&
        per < (real_t)CM_GUARD_MAX_PERIOD + CM_R(0.5)) {
        p->period_ticks = (int)(per + CM_R(0.5));
    }
    p->level_tol = CM_R(0.05) * amp + CM_R(0.02);
}

static int params_ok(const cm_guard_params *p)
{
    return p->ph_max > CM_R(0.0) && isfinite(p->max_jump) &&
           p->max_jump > CM_R(0.0) && p->confirm_ticks >= 1 &&
           (p->stuck_ticks == 0 || p->stuck_ticks >= 2) &&
           p->period_ticks >= 0 && p->period_ticks <= CM_GUARD_MAX_PERIOD &&
           isfinite(p->level_tol) && p->level_tol > CM_R(0.0);
}

static int valid(const cm_guard *g, real_t ph)
{
    return isfinite(ph) && ph >= CM_R(0.0) && ph < g->prm.ph_max;
}

/* ---- level detector ------------------------------------------------------ */
static void push(cm_guard *g, real_t x)
{
    const int cap = 2 * g->prm.period_ticks;
    if (cap == 0) {
        return;
    }
    g->ring[g->ring_pos] = x;
    g->ring_pos = (g->ring_pos + 1) % cap;
    g->ring_n = g->ring_n < cap ? g->ring_n + 1 : cap;
}

/* Mean of the newest period against the period before it. */
static unsigned level(const cm_guard *g)
{
    const int p = g->prm.period_ticks, cap = 2 * p;
    real_t older = CM_R(0.0), newer = CM_R(0.0);
    if (p == 0 || g->ring_n < cap) {
        return 0;
    }
    for (int i = 0; i < p; i++) {
        older += g->ring[(g->ring_pos + i) % cap];
        newer += g->ring[(g->ring_pos + p + i) % cap];
    }
    return CM_FABS(newer - older) / (real_t)p > g->prm.level_tol
               ? CM_GUARD_LEVEL
               : 0u;
}

/* The stand-in for a reading that cannot be used: the sample handed back
 * one stroke period ago (the stroke is periodic), or the last good one
 * while less than a period is known. */
static real_t stand_in(const cm_guard *g)
{
    const int p = g->prm.period_ticks, cap = 2 * p;
    if (p == 0 || g->ring_n < p) {
        return g->last_good;
    }
    return g->ring[(g->ring_pos - p + cap) % cap];
}

/* ---- per reading ------------------------------------------------------------ */
static unsigned repeat_flags(cm_guard *g, real_t ph)
{
    g->repeat_run = (g->have_prev && ph == g->prev_raw) ? g->repeat_run + 1
                                                          : 1;
    g->prev_raw = ph;
    g->have_prev = 1;
    if (g->prm.stuck_ticks == 0 || g->repeat_run < 2) {
        return 0;
    }
    return CM_GUARD_REPEAT |
           (g->repeat_run >= g->prm.stuck_ticks ? CM_GUARD_STUCK : 0u);
}

/* A reading that continues a jump: within max_jump of the last replaced
 * one and closer to it than to the last good sample. */
static int continues_jump(const cm_guard *g, real_t ph)
{
    real_t to_suspect = CM_FABS(ph - g->suspect);
    return g->suspect_run > 0 && to_suspect <= g->prm.max_jump &&
           to_suspect < CM_FABS(ph - g->last_good);
}

/* A reading too far from the last good sample: a spike (replaced) until
 * confirm_ticks agreeing ones make it a step (accepted). */
static unsigned jump(cm_guard *g, real_t ph, unsigned f)
{
    g->suspect_run = continues_jump(g, ph) ? g->suspect_run + 1 : 1;
    g->suspect = ph;
    /* equal readings never confirm a step: a sensor stuck far away */
    if (g->suspect_run >= g->prm.confirm_ticks && !(f & CM_GUARD_REPEAT)) {
        g->last_good = ph;
        g->gap = 1;
        g->suspect_run = 0;
        return f | CM_GUARD_STEP;
    }
    g->gap++;
    return f | CM_GUARD_SPIKE;
}

static unsigned classify(cm_guard *g, real_t ph)
{
    unsigned f = repeat_flags(g, ph);
    real_t reach = g->prm.max_jump * (real_t)g->gap;
    if (continues_jump(g, ph) || CM_FABS(ph - g->last_good) > reach) {
        return jump(g, ph, f);
    }
    g->suspect_run = 0;
    if (f & CM_GUARD_REPEAT) {
        g->gap++; /* passed on, but not fresh */
    } else {
        g->last_good = ph;
        g->gap = 1;
    }
    return f;
}

static void count(cm_guard *g, unsigned f)
{
    g->ticks++;
    for (int i = 0; i < CM_GUARD_NFLAGS; i++) {
        g->count[i] += (f >> i) & 1u;
    }
}

int cm_guard_init(cm_guard *g, const cm_guard_params *p, real_t ph0)
{
    if (g == NULL || p == NULL || !params_ok(p)) {
        return CM_ERR_ARG;
    }
    memset(g, 0, sizeof *g);
    g->prm = *p;
    if (!valid(g, ph0)) {
        return CM_ERR_ARG;
    }
    g->last_good = ph0;
    g->gap = 1;
    g->prev_raw = ph0;
    g->have_prev = 1;
    g->repeat_run = 1;
    push(g, ph0);
    return CM_OK;
}

unsigned cm_guard_sample(cm_guard *g, int have, real_t ph, real_t *ph_out)
{
    unsigned f = 0;
    if (!have) {
        f = CM_GUARD_MISSING;
    } else if (!valid(g, ph)) {
        f = CM_GUARD_INVALID;
    } else {
        f = classify(g, ph);
    }
    if (f & (CM_GUARD_MISSING | CM_GUARD_INVALID)) {
        g->gap++;
    }
    if (f & (CM_GUARD_MISSING | CM_GUARD_INVALID | CM_GUARD_SPIKE)) {
        f |= CM_GUARD_SUBST;
        *ph_out = stand_in(g);
    } else {
        *ph_out = ph;
    }
    push(g, *ph_out);
    f |= level(g);
    count(g, f);
    return f;
}
