/*
 * fuzz_trace.c - libFuzzer harness: the trace reader of the host HAL
 * (hal_host_read_trace_why, used by `crusher run --trace`), `make fuzz`.
 *
 * Oracles besides the sanitizers: the reader ends (END or ERROR) after at
 * most one sample per input byte; the line count never exceeds the lines
 * of the input; an error always says why; and the samples read survive a
 * round trip: written back with %.17g, one per line, they read back
 * bit for bit (NaN as NaN).
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "host/hal_host.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define MAX_SAMPLES 4096

static real_t g_ph[MAX_SAMPLES];
static char g_text[MAX_SAMPLES * 32];

static void fail(const char *what, long a, long b)
{
    (void)fprintf(stderr, "fuzz_trace: %s (%ld, %ld)\n", what, a, b);
    abort();
}

static long count_lines(const uint8_t *data, size_t size)
{
    long n = size > 0 && data[size - 1] != '\n';
    for (size_t i = 0; i < size; i++)
        n += data[i] == '\n';
    return n;
}

/* Read everything; returns the number of samples kept in ph[]. */
static int read_all(const void *buf, size_t size, real_t *ph, int *rc,
                    int *line)
{
    const char *why = NULL;
    int n = 0;
    real_t v = CM_R(0.0);
    FILE *f = fmemopen((void *)(uintptr_t)buf, size, "r");
    *line = 0;
    *rc = HAL_SAMPLE_END;
    if (f == NULL)
        return -1;
    while ((*rc = hal_host_read_trace_why(f, line, &v, &why)) ==
           HAL_SAMPLE_OK) {
        if (n >= (long)size)
            fail("more samples than bytes", n, (long)size);
        if (n < MAX_SAMPLES)
            ph[n] = v;
        n++;
    }
    if (*rc == HAL_SAMPLE_ERROR && (why == NULL || *why == '\0'))
        fail("an error without a reason", *line, 0);
    (void)fclose(f);
    return n;
}

static int same(real_t a, real_t b)
{
    return (isnan(a) && isnan(b)) || memcmp(&a, &b, sizeof a) == 0;
}

/* Write the samples back, one per line, and read them again. */
static void round_trip(int n)
{
    size_t len = 0;
    int rc = 0, line = 0;
    for (int i = 0; i < n; i++)
        len += (size_t)snprintf(g_text + len, sizeof g_text - len,
                                "%.17g\n", (double)g_ph[i]);
    {
        static real_t back[MAX_SAMPLES];
        int m = read_all(g_text, len, back, &rc, &line);
        if (m != n || rc != HAL_SAMPLE_END)
            fail("round trip count", n, m);
        for (int i = 0; i < n; i++)
            if (!same(back[i], g_ph[i]))
                fail("round trip value", i, 0);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    int rc = 0, line = 0, n = 0;
    if (size == 0)
        return 0;
    n = read_all(data, size, g_ph, &rc, &line);
    if (n < 0)
        return 0;
    if (line > count_lines(data, size))
        fail("more lines counted than present", line,
             count_lines(data, size));
    if (n > 0 && n <= MAX_SAMPLES)
        round_trip(n);
    return 0;
}
