/*
 * tick_loop.c - the firmware's tick loop: read a sample, step, publish.
 *
 * Portable: it sees the hardware only through hal/hal.h.  A failed read
 * loses that tick (the model is not stepped) and is logged; a rejected
 * sample is published with status CM_STEP_REJECTED so that the controller
 * sees it.  The loop ends at the end of the sample stream or after
 * max_ticks iterations.
 */
#include "hal.h"

int cm_tick_loop(cm_model *m, unsigned max_ticks, cm_loop_stats *st)
{
    cm_outputs out;
    if (m == NULL || st == NULL) {
        return CM_ERR_ARG;
    }
    st->ticks = st->read_errors = st->rejected = st->degraded = 0;
    st->publish_errors = 0;
    st->worst_cycles = 0;
    for (unsigned k = 0; k < max_ticks; k++) {
        real_t ph = CM_R(0.0);
        int rd = hal_read_sample(&ph);
        if (rd == HAL_SAMPLE_END) {
            break;
        }
        if (rd != HAL_SAMPLE_OK) {
            st->read_errors++;
            hal_log(HAL_LOG_WARN, "sample read failed; tick skipped");
            continue;
        }
        uint32_t c0 = hal_cycles();
        int rc = cm_model_step(m, ph, &out);
        uint32_t dc = hal_cycles() - c0;
        st->worst_cycles = dc > st->worst_cycles ? dc : st->worst_cycles;
        st->ticks++;
        st->rejected += rc != CM_OK;
        st->degraded += out.status == CM_STEP_DEGRADED;
        if (hal_publish(&out) != 0) {
            st->publish_errors++;
            hal_log(HAL_LOG_WARN, "publish failed");
        }
    }
    return CM_OK;
}
