/*
 * tick_loop.c - the firmware's tick loop: read a sample, step, publish.
 *
 * Portable: it sees the hardware only through hal/hal.h.  CM_LOOP_REJECT:
 * a failed read loses that tick (the model is not stepped) and is
 * logged; a rejected sample is published with status CM_STEP_REJECTED so
 * that the controller sees it.  CM_LOOP_HOLD: both step the model with
 * the last accepted sample (cm_model_step_hold), published as
 * CM_STEP_HELD, so the model clock keeps pace with the samples.  The loop
 * ends at the end of the sample stream or after max_ticks iterations; a
 * model that is not initialised is refused before anything is read.
 */
#include "hal.h"

static void stats_clear(cm_loop_stats *st)
{
    st->ticks = st->read_errors = st->rejected = st->degraded = 0;
    st->held = st->publish_errors = 0;
    st->worst_cycles = 0;
}

/* One step, timed; the code of cm_model_step / cm_model_step_hold. */
static int timed_step(cm_model *m, int hold, real_t ph, cm_outputs *out,
                      cm_loop_stats *st)
{
    uint32_t c0 = hal_cycles();
    int rc = hold ? cm_model_step_hold(m, ph, out)
                  : cm_model_step(m, ph, out);
    uint32_t dc = hal_cycles() - c0;
    st->worst_cycles = dc > st->worst_cycles ? dc : st->worst_cycles;
    return rc;
}

static void count(const cm_outputs *out, cm_loop_stats *st)
{
    st->ticks++;
    st->rejected += out->status == CM_STEP_REJECTED;
    st->held += out->status == CM_STEP_HELD;
    st->degraded += out->status == CM_STEP_DEGRADED;
    if (hal_publish(out) != 0) {
        st->publish_errors++;
        hal_log(HAL_LOG_WARN, "publish failed");
    }
}

int cm_tick_loop_mode(cm_model *m, unsigned max_ticks, int mode,
                      cm_loop_stats *st)
{
    cm_outputs out;
    const int hold = mode == CM_LOOP_HOLD;
    if (m == NULL || st == NULL || (mode != CM_LOOP_REJECT && !hold)) {
        return CM_ERR_ARG;
    }
    stats_clear(st);
    if (!cm_model_ready(m)) {
        return CM_ERR_NOT_READY;
    }
    for (unsigned k = 0; k < max_ticks; k++) {
        real_t ph = CM_R(0.0);
        int rd = hal_read_sample(&ph);
        if (rd == HAL_SAMPLE_END) {
            break;
        }
        if (rd != HAL_SAMPLE_OK) {
            st->read_errors++;
            hal_log(HAL_LOG_WARN, hold ? "sample read failed; last sample held"
                                       : "sample read failed; tick skipped");
            if (!hold) {
                continue;
            }
            ph = (real_t)NAN; /* refused, so the last sample is held */
        }
        int rc = timed_step(m, hold, ph, &out, st);
        if (rc != CM_OK && rc != CM_ERR_SAMPLE) {
            return rc; /* not a sample problem: stop and say so */
        }
        count(&out, st);
    }
    return CM_OK;
}

int cm_tick_loop(cm_model *m, unsigned max_ticks, cm_loop_stats *st)
{
    return cm_tick_loop_mode(m, max_ticks, CM_LOOP_REJECT, st);
}
