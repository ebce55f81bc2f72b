/*
 * startup.h - what the QEMU image's start-up code (startup.c) measures
 * for main (prefix qm_).
 */
#ifndef QM_STARTUP_H
#define QM_STARTUP_H

#include <stdint.h>

/* The deepest the stack has reached since reset, in bytes: the reset
 * handler paints the stack reserve (qemu.ld __stack_size) below its own
 * frame, and this finds the lowest word that is no longer paint. */
uint32_t qm_stack_peak(void);

#endif /* QM_STARTUP_H */
