/* hal_host.c - POSIX port of hal.h for the host tools and tests. */
#include "hal.h"

#include <stdio.h>
#include <time.h>

uint64_t hal_time_us(void)
{
    struct timespec ts;
    if (clock_gettime(CLOCK_MONOTONIC, &ts) != 0) {
        return 0;
    }
    return (uint64_t)ts.tv_sec * 1000000u + (uint64_t)ts.tv_nsec / 1000u;
}

uint32_t hal_cycles(void)
{
    struct timespec ts;
    if (clock_gettime(CLOCK_MONOTONIC, &ts) != 0) {
        return 0;
    }
    return (uint32_t)((uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec);
}

void hal_log(int level, const char *msg)
{
    static const char *const names[3] = {"info", "warning", "fault"};
    const char *name = (level >= 0 && level <= 2) ? names[level] : "log";
    (void)fprintf(stderr, "crusher: %s: %s\n", name, msg);
}
