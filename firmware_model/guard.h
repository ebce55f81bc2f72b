/*
 * guard.h - the sample guard: fault detection on the stroke samples before
 * they reach cm_model_step (prefix cm_guard_; docs/reliability.md).
 *
 * The model itself refuses a NaN, inf, negative or above-bound sample and
 * leaves its state untouched, but it cannot know that a valid-looking
 * sample is wrong, and a refused or missing sample makes its clock lag the
 * plant.  The guard sits between the sensor and the model: each tick it is
 * given the reading (or told there is none), raises flags, and hands back
 * the sample to step with.  That is the reading or, when the reading is
 * missing, invalid or a spike, a stand-in (flag CM_GUARD_SUBST): the
 * sample handed back one stroke period earlier (the stroke is periodic),
 * or the last good sample while less than a period is known or no period
 * is set.  After a good ph0 every tick therefore steps the model with a
 * valid sample: the model's clock stays the plant's.  A caller that would
 * rather not step on a stand-in skips cm_model_step when CM_GUARD_SUBST is
 * set (the model then lags, as after a refused sample).
 *
 * Detectors (each tick, O(period) work, no allocation):
 *  - missing: no reading this tick (a dropout);
 *  - invalid: not finite, negative, or at or above ph_max (the model's
 *    bound (19), cm_model.ph_hi);
 *  - spike / step: the reading is more than max_jump per tick away from
 *    the last good sample (the stroke cannot move faster): it is replaced
 *    as a spike, unless confirm_ticks readings in a row agree with each other
 *    (within max_jump, and closer to each other than to the last good
 *    sample; not all equal), which makes it a step change, accepted;
 *  - repeat / stuck: the reading equals the previous one (repeat), for
 *    stuck_ticks readings in a row (stuck); passed on (the value is all
 *    there is) but not taken as fresh for the jump test;
 *  - level: the mean of the samples passed on over the last stroke period
 *    differs from the mean over the period before by more than level_tol
 *    (the stroke's offset or amplitude changed; a periodic stroke keeps
 *    the mean of any whole period).
 * The guard never touches the model; its own state is separate.
 */
#ifndef CM_GUARD_H
#define CM_GUARD_H

#include "crusher.h"

/* Flags of one tick (a bit set). */
enum {
    CM_GUARD_MISSING = 1u << 0,
    CM_GUARD_INVALID = 1u << 1,
    CM_GUARD_SPIKE = 1u << 2,
    CM_GUARD_STEP = 1u << 3,
    CM_GUARD_REPEAT = 1u << 4,
    CM_GUARD_STUCK = 1u << 5,
    CM_GUARD_LEVEL = 1u << 6,
    CM_GUARD_SUBST = 1u << 7, /* the sample handed back is a stand-in   */
    CM_GUARD_NFLAGS = 8
};

typedef struct {
    real_t ph_max;     /* readings at or above are invalid            */
    real_t max_jump;   /* largest move per tick of the stroke, > 0     */
    int confirm_ticks; /* agreeing jumps that make a step, >= 1        */
    int stuck_ticks;   /* equal readings that make "stuck"; 0: off     */
    int period_ticks;  /* stroke period; 0: no level detector          */
    real_t level_tol;  /* level detector threshold, > 0                */
} cm_guard_params;

typedef struct {
    cm_guard_params prm;
    real_t last_good;  /* the last sample accepted as good              */
    int gap;           /* ticks since last_good was fresh (>= 1)        */
    real_t prev_raw;   /* the previous valid reading                    */
    int have_prev;
    int repeat_run;    /* equal valid readings in a row                 */
    real_t suspect;    /* the last reading replaced as a jump           */
    int suspect_run;   /* agreeing jumps in a row                       */
    real_t ring[2 * CM_GUARD_MAX_PERIOD]; /* samples passed on          */
    int ring_n, ring_pos;
    unsigned ticks;
    unsigned count[CM_GUARD_NFLAGS]; /* ticks that raised each flag      */
} cm_guard;

/* Defaults for the stroke generator eq. (25c) with these keys, sampled
 * every dt: max_jump = 1.5 (2 pi R dt)(p_high - p_low) + 0.05 (1.5 times
 * the steepest move of the stroke, plus sensor noise), confirm 3 ticks,
 * stuck after 4 equal readings (off for a constant stroke), period
 * round(1 / (R dt)) (0 when above CM_GUARD_MAX_PERIOD), level_tol
 * 0.05 (p_high - p_low) + 0.02. */
void cm_guard_params_for_stroke(cm_guard_params *p, real_t ph_low,
                                real_t ph_high, real_t R, real_t dt,
                                real_t ph_max);

/* Start with the good sample ph0 (the one the model was initialised
 * with).  CM_OK, or CM_ERR_ARG for bad parameters or a bad ph0. */
int cm_guard_init(cm_guard *g, const cm_guard_params *p, real_t ph0);

/* One tick: have = 0 when no reading came (ph ignored).  Sets *ph_out to
 * the sample to step the model with and returns the flags (0: a good
 * reading, passed on). */
unsigned cm_guard_sample(cm_guard *g, int have, real_t ph, real_t *ph_out);

/* "missing", "invalid", "spike", "step", "repeat", "stuck", "level",
 * "substituted" for flag bit i (0..CM_GUARD_NFLAGS-1); "?" otherwise. */
const char *cm_guard_flag_name(int i);

#endif /* CM_GUARD_H */
