/* hal_host.h - configuration of the POSIX port (host tools and tests). */
#ifndef CM_HAL_HOST_H
#define CM_HAL_HOST_H

#include <stdio.h>

#include "hal.h"

/* Samples come from `in` (a CSV trace, or stdin); outputs go to `out` as
 * CSV (NULL: not written).  Either may be changed between runs. */
void hal_host_configure(FILE *in, FILE *out);

/* Line number of the last line read from the trace (for messages). */
int hal_host_line(void);

/* Trace parsing: one p_h per line (first CSV field); a first line that is
 * not a number is a header; blank lines and '#' comments are skipped;
 * nan, inf and negative numbers are samples (the model rejects them).
 * Returns HAL_SAMPLE_OK, HAL_SAMPLE_END or HAL_SAMPLE_ERROR (malformed). */
int hal_host_read_trace(FILE *in, int *line, real_t *ph);

/* The output CSV: header and one row per tick. */
void hal_host_csv_header(FILE *out);
void hal_host_csv_row(FILE *out, const cm_outputs *o);

#endif /* CM_HAL_HOST_H */
