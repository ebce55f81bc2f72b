/*
 * firmware_rom_main.c - example loaded-model firmware: the reduced tick
 * only, on a Cortex-M with 128 KiB of RAM (docs/rom.md "The loaded-model
 * firmware").
 *
 * The library is built with -DCM_FULL_ORDER=0 (no full-order solver) and
 * linked with a trained model written as C source by
 * `crusher rom build SCENE.ini --c FILE.c` (the const tables stay in
 * flash).  The scene's parameters must be the ones the model was trained
 * for: cm_model_init_rom refuses any other (CM_ERR_ROM_SCENE).  Init runs
 * once from the model's reduced steady state, then the tick loop reads a
 * sample, steps and publishes until the stream ends.
 */
#include "hal.h"

extern const cm_rom_basis cm_rom_trained; /* `crusher rom build --c` */

static cm_model model; /* .bss: all the storage the model uses */

int main(void)
{
    cm_model_params prm;
    cm_loop_stats st;
    cm_model_default_params(&prm); /* reference scene, firmware mesh */
    if (cm_model_init_rom(&model, &prm, CM_R(0.7), &cm_rom_trained) !=
        CM_OK) {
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
