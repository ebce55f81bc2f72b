/*
 * firmware_main.c - example firmware: the soft sensor on a Cortex-M.
 *
 * Links firmware_model/ with a HAL port (hal/cortex_m/).  The model state
 * is one static object whose size is a compile-time constant
 * (sizeof(cm_model) with the CM_FIRMWARE capacities); init runs once, then
 * the tick loop reads a sample, steps and publishes until the stream ends.
 */
#include "hal.h"

static cm_model model; /* .bss: all the storage the model uses */

int main(void)
{
    cm_model_params prm;
    cm_loop_stats st;
    cm_model_default_params(&prm); /* reference scene, firmware mesh */
    if (cm_model_init(&model, &prm, CM_R(0.7)) != CM_OK) {
        hal_log(HAL_LOG_FAULT, "model init failed");
        return 1;
    }
    /* Bounded: at most 2^32 - 1 samples, then the integrator restarts. */
    if (cm_tick_loop(&model, 0xFFFFFFFFu, &st) != CM_OK) {
        hal_log(HAL_LOG_FAULT, "tick loop stopped on an error");
        return 3;
    }
    return st.read_errors == 0u ? 0 : 2;
}
