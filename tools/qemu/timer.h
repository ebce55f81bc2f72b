/*
 * timer.h - the instruction counter of the QEMU image (prefix qm_timer_).
 *
 * DWT CYCCNT (hal/cortex_m/) reads 0 under QEMU, so the image counts with
 * the CMSDK APB timer 0 of the MPS2 boards: a 32-bit down counter clocked
 * at 25 MHz of virtual time.  With -icount shift=0 QEMU retires exactly one
 * instruction per nanosecond of virtual time, so one timer count is 40
 * instructions.  Differences are taken modulo 2^32, which is right for any
 * interval below 2^32 counts (about 171 G instructions).
 */
#ifndef QM_TIMER_H
#define QM_TIMER_H

#include <stdint.h>

#define QM_TIMER_BASE 0x40000000u
#define QM_TIMER_CTRL (*(volatile uint32_t *)(QM_TIMER_BASE + 0x0u))
#define QM_TIMER_VALUE (*(volatile uint32_t *)(QM_TIMER_BASE + 0x4u))
#define QM_TIMER_RELOAD (*(volatile uint32_t *)(QM_TIMER_BASE + 0x8u))
#define QM_TIMER_ENABLE 1u

/* Instructions per timer count at -icount shift=0 and 25 MHz. */
#define QM_INSN_PER_COUNT 40u

/* Free running from the largest value, no interrupt. */
static inline void qm_timer_start(void)
{
    QM_TIMER_CTRL = 0u;
    QM_TIMER_RELOAD = 0xFFFFFFFFu;
    QM_TIMER_VALUE = 0xFFFFFFFFu;
    QM_TIMER_CTRL = QM_TIMER_ENABLE;
}

/* An increasing count (the down counter complemented). */
static inline uint32_t qm_timer_now(void)
{
    return ~QM_TIMER_VALUE;
}

/* Instructions between two readings. */
static inline uint64_t qm_timer_insn(uint32_t from, uint32_t to)
{
    return (uint64_t)(uint32_t)(to - from) * QM_INSN_PER_COUNT;
}

#endif /* QM_TIMER_H */
