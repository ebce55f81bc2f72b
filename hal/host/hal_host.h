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

/* Trace parsing: one p_h per line, the first CSV field (fields end at
 * ',' or ';', a '#' starts a comment); blank lines, comment lines and
 * lines with an empty first field are skipped; a first line whose first
 * field does not start like a number (sign, digit, '.') is a header.  A
 * sample is a decimal number (no hex) or a nan / inf word: nan, inf and
 * negative numbers are samples the model rejects.  Every line is read to
 * its end (no length or count limit; the work is linear in the input):
 * a NUL byte anywhere, a first field longer than 255 characters or a
 * second word in it ("0.7  abc") is an error, never cut off.  *line
 * counts the lines read (saturating at INT_MAX).  Returns HAL_SAMPLE_OK,
 * HAL_SAMPLE_END or HAL_SAMPLE_ERROR (malformed; *why, if why is not
 * NULL, then says what is wrong). */
int hal_host_read_trace(FILE *in, int *line, real_t *ph);
int hal_host_read_trace_why(FILE *in, int *line, real_t *ph,
                            const char **why);

/* The output CSV: header and one row per tick. */
void hal_host_csv_header(FILE *out);
void hal_host_csv_row(FILE *out, const cm_outputs *o);
/* The same, with the product grading's columns after `tension` when
 * grading_k (o->grading_k) > 0: P10, P50, P80, F80, reduction_ratio (model
 * units), sieve0..31 and passing_pct0..31 (docs/grading.md). */
void hal_host_csv_header_grading(FILE *out, int grading_k);
void hal_host_csv_row_grading(FILE *out, const cm_outputs *o);

#endif /* CM_HAL_HOST_H */
