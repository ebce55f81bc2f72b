/*
 * hal.h - the hardware abstraction seen by the portable core.
 *
 * The core (firmware_model/) and the firmware tick loop include only this
 * header from hal/.  The build picks one port: hal/host/ (POSIX: tests,
 * tools) or hal/cortex_m/ (DWT cycle counter, I/O stubs the integrator
 * fills in).  Tests substitute tests/mocks/hal_mock.c at link time.
 * Installed next to crusher.h ($(includedir)/crusher), so one -I serves
 * both; a port written in C++ gets C linkage from the block below.
 */
#ifndef CM_HAL_H
#define CM_HAL_H

#include <stdint.h>

#include "crusher.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Monotonic time in microseconds since an arbitrary origin. */
uint64_t hal_time_us(void);

/* Free-running cycle counter (host: nanoseconds as a stand-in). */
uint32_t hal_cycles(void);

/* Next stroke sample (the scaled applied pressure p_h of this tick).
 * Returns HAL_SAMPLE_OK and sets *ph, HAL_SAMPLE_END at the end of the
 * stream, or HAL_SAMPLE_ERROR when the reading failed. */
enum { HAL_SAMPLE_OK = 0, HAL_SAMPLE_END = 1, HAL_SAMPLE_ERROR = -1 };
int hal_read_sample(real_t *ph);

/* Publish the outputs of one tick.  Returns 0 on success. */
int hal_publish(const cm_outputs *out);

/* Log / fault hook.  level: 0 info, 1 warning, 2 fault. */
enum { HAL_LOG_INFO = 0, HAL_LOG_WARN = 1, HAL_LOG_FAULT = 2 };
void hal_log(int level, const char *msg);

#ifdef __cplusplus
}
#endif

#endif /* CM_HAL_H */
