/*
 * hal.h - the hardware abstraction seen by the portable core.
 *
 * The core (firmware_model/) and the firmware example include only this
 * header.  The build picks one port: hal/host/ (POSIX, tests, tools) or
 * hal/cortex_m/ (DWT cycle counter, I/O stubs for the integrator).
 */
#ifndef CM_HAL_H
#define CM_HAL_H

#include <stdint.h>

/* Monotonic time in microseconds since an arbitrary origin. */
uint64_t hal_time_us(void);

/* Free-running cycle counter (host: nanoseconds as a stand-in). */
uint32_t hal_cycles(void);

/* Log / fault hook.  level: 0 info, 1 warning, 2 fault. */
enum { HAL_LOG_INFO = 0, HAL_LOG_WARN = 1, HAL_LOG_FAULT = 2 };
void hal_log(int level, const char *msg);

#endif /* CM_HAL_H */
