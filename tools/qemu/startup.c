/*
 * startup.c - reset handler and vector table of the QEMU image.
 *
 * Own start-up code (linked with -nostartfiles): newlib's semihosting
 * crt0 (rdimon) hung under QEMU here, and the image needs little: enable
 * the FPU, copy .data, clear .bss, run main, report its status through
 * semihosting.  Faults also end the run with a status instead of a hang.
 */
#include <stddef.h>
#include <stdint.h>

#include "semihost.h"
#include "startup.h"

int main(void);
void qm_reset(void);

/* Linker-script symbols (qemu.ld). */
extern uint32_t __stack_top[], __stack_limit[];
extern uint32_t __data_start[], __data_end[], __data_load[];
extern uint32_t __bss_start[], __bss_end[];

#define CPACR (*(volatile uint32_t *)0xE000ED88u)
#define CPACR_CP10_CP11_FULL (0xFu << 20)

enum { QM_EXIT_FAULT = 3 };

#define QM_STACK_PAINT 0xa5c3e1f7u
#define QM_STACK_SLACK 64u /* bytes left unpainted below the reset frame */

/* Paint the stack reserve from its limit up to just below the caller's
 * frame (the stack pointer now, minus a margin). */
static void paint_stack(void)
{
    uintptr_t sp;
    __asm__ volatile("mov %0, sp" : "=r"(sp));
    const size_t n = (sp - QM_STACK_SLACK - (uintptr_t)__stack_limit) /
                     sizeof(uint32_t);
    for (size_t i = 0; i < n; i++) {
        __stack_limit[i] = QM_STACK_PAINT;
    }
}

uint32_t qm_stack_peak(void)
{
    const size_t n = ((uintptr_t)__stack_top - (uintptr_t)__stack_limit) /
                     sizeof(uint32_t);
    size_t i = 0;
    while (i < n && __stack_limit[i] == QM_STACK_PAINT) {
        i++;
    }
    return (uint32_t)((n - i) * sizeof(uint32_t));
}

static void qm_fault(void)
{
    qm_sh_write0("QEMU image: fault exception, run aborted\n");
    qm_sh_exit(QM_EXIT_FAULT);
}

void qm_reset(void)
{
    /* Full access to CP10/CP11 before the first floating-point
     * instruction, or the core faults (locks up under QEMU); the barriers
     * make the new access rights visible to what follows. */
    CPACR |= CPACR_CP10_CP11_FULL;
    __asm__ volatile("dsb\n\tisb" ::: "memory");

    /* Word counts from the linker symbols (qemu.ld aligns both sections
     * to 4 bytes): the bounds are fixed at link time. */
    const size_t ndata =
        ((uintptr_t)__data_end - (uintptr_t)__data_start) / sizeof(uint32_t);
    const size_t nbss =
        ((uintptr_t)__bss_end - (uintptr_t)__bss_start) / sizeof(uint32_t);
    for (size_t i = 0; i < ndata; i++) {
        __data_start[i] = __data_load[i];
    }
    for (size_t i = 0; i < nbss; i++) {
        __bss_start[i] = 0u;
    }
    paint_stack();
    qm_sh_exit(main());
}

/* ARMv7-M: the initial stack pointer, then the exception handlers
 * (reset, NMI, HardFault, MemManage, BusFault, UsageFault).  The image
 * enables no interrupt, so the table ends there. */
typedef struct {
    const void *stack_top;
    void (*handler[6])(void);
} qm_vectors;

__attribute__((section(".vectors"), used)) static const qm_vectors vectors = {
    __stack_top,
    {qm_reset, qm_fault, qm_fault, qm_fault, qm_fault, qm_fault}};
