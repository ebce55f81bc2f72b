/*
 * hal_cortex_m.c - Cortex-M port of hal.h.
 *
 * The cycle counter is the DWT CYCCNT register (ARMv7-M, Cortex-M3/M4/M7).
 * Time and logging are stubs for the integrator: hal_time_us() derives
 * microseconds from CYCCNT at CM_HAL_CPU_HZ (wraps; extend with the
 * board's RTC or SysTick for long uptimes), hal_log() does nothing.
 */
#include "hal.h"

#ifndef CM_HAL_CPU_HZ
#define CM_HAL_CPU_HZ 216000000u /* e.g. STM32F7 at 216 MHz */
#endif

#define DEMCR (*(volatile uint32_t *)0xE000EDFCu)
#define DWT_CTRL (*(volatile uint32_t *)0xE0001000u)
#define DWT_CYCCNT (*(volatile uint32_t *)0xE0001004u)
#define DEMCR_TRCENA (1u << 24)
#define DWT_CTRL_CYCCNTENA 1u

static void dwt_enable(void)
{
    if ((DWT_CTRL & DWT_CTRL_CYCCNTENA) == 0u) {
        DEMCR |= DEMCR_TRCENA;
        DWT_CYCCNT = 0u;
        DWT_CTRL |= DWT_CTRL_CYCCNTENA;
    }
}

uint32_t hal_cycles(void)
{
    dwt_enable();
    return DWT_CYCCNT;
}

uint64_t hal_time_us(void)
{
    return (uint64_t)hal_cycles() / (CM_HAL_CPU_HZ / 1000000u);
}

/* Integrator: return the scaled pressure reading of this stroke sample
 * (e.g. from an ADC DMA buffer filled at the stroke rate). */
int hal_read_sample(real_t *ph)
{
    (void)ph;
    return HAL_SAMPLE_END;
}

/* Integrator: hand the outputs to the controller (fieldbus, shared RAM). */
int hal_publish(const cm_outputs *out)
{
    (void)out;
    return 0;
}

void hal_log(int level, const char *msg)
{
    (void)level;
    (void)msg; /* integrator: route to a UART, ITM or a fault log */
}
