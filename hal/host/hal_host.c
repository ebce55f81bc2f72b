/* hal_host.c - POSIX port of hal.h for the host tools and tests. */
#include "hal_host.h"

#include <ctype.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define HAL_HOST_MAX_SKIP 1000000L

static FILE *host_in;
static FILE *host_out;
static int host_line;
static int host_rows;

void hal_host_configure(FILE *in, FILE *out)
{
    host_in = in;
    host_out = out;
    host_line = 0;
    host_rows = 0;
}

int hal_host_line(void) { return host_line; }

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

/* Trim the line to its first CSV field, without surrounding blanks. */
static char *first_field(char *s)
{
    while (isspace((unsigned char)*s)) {
        s++;
    }
    char *end = s + strcspn(s, ",;\r\n#");
    while (end > s && isspace((unsigned char)end[-1])) {
        end--;
    }
    *end = '\0';
    return s;
}

/* Skip to the end of an over-long line (bounded by HAL_HOST_MAX_SKIP). */
static void discard_rest(FILE *in)
{
    for (long n = 0; n < HAL_HOST_MAX_SKIP; n++) {
        int c = fgetc(in);
        if (c == '\n' || c == EOF) {
            return;
        }
    }
}

/* strtod accepts nan and inf spellings: those are samples to reject. */
static int parse_sample(const char *s, real_t *ph)
{
    char *end = NULL;
    double v = strtod(s, &end);
    if (end == s || *end != '\0') {
        return 0;
    }
    *ph = (real_t)v;
    return 1;
}

int hal_host_read_trace(FILE *in, int *line, real_t *ph)
{
    char buf[256];
    /* Each pass consumes a line; at most HAL_HOST_MAX_SKIP blank, comment
     * or header lines in a row are skipped before a sample. */
    for (long n = 0; n < HAL_HOST_MAX_SKIP; n++) {
        if (in == NULL || fgets(buf, (int)sizeof buf, in) == NULL) {
            return HAL_SAMPLE_END;
        }
        (*line)++;
        if (strchr(buf, '\n') == NULL) {
            discard_rest(in); /* a long line: its first field is in buf */
        }
        char *f = first_field(buf);
        if (*f == '\0') {
            continue; /* blank or comment */
        }
        if (parse_sample(f, ph)) {
            return HAL_SAMPLE_OK;
        }
        if (*line == 1) {
            continue; /* header */
        }
        return HAL_SAMPLE_ERROR;
    }
    return HAL_SAMPLE_ERROR;
}

int hal_read_sample(real_t *ph)
{
    if (host_in == NULL) {
        host_in = stdin;
    }
    return hal_host_read_trace(host_in, &host_line, ph);
}

void hal_host_csv_header(FILE *out)
{
    (void)fputs("tick,t,ph,status,flow_status,newton_iters,residual,Q_out,"
                "mean_speed,speed_consistency,outlet_mean_speed,lambda_out,"
                "lambda_out_consistency,lambda_out_flux,slip_base,slip_top",
                out);
    for (int i = 0; i < CM_REF_POINTS; i++) {
        (void)fprintf(out, ",p_ref%d", i);
    }
    for (int i = 0; i < CM_REF_POINTS; i++) {
        (void)fprintf(out, ",lambda_ref%d", i);
    }
    (void)fputc('\n', out);
}

void hal_host_csv_row(FILE *out, const cm_outputs *o)
{
    const double v[] = {(double)o->residual, (double)o->Q_out,
                        (double)o->mean_speed, (double)o->speed_consistency,
                        (double)o->outlet_mean_speed, (double)o->lambda_out,
                        (double)o->lambda_out_consistency,
                        (double)o->lambda_out_flux, (double)o->slip_base,
                        (double)o->slip_top};
    (void)fprintf(out, "%u,%.10g,%.10g,%d,%d,%d", o->ticks, (double)o->t,
                  (double)o->ph, o->status, o->flow_status, o->newton_iters);
    for (size_t k = 0; k < sizeof v / sizeof v[0]; k++) {
        (void)fprintf(out, ",%.10g", v[k]);
    }
    for (int i = 0; i < CM_REF_POINTS; i++) {
        (void)fprintf(out, ",%.10g", (double)o->p_ref[i]);
    }
    for (int i = 0; i < CM_REF_POINTS; i++) {
        (void)fprintf(out, ",%.10g", (double)o->lambda_ref[i]);
    }
    (void)fputc('\n', out);
}

int hal_publish(const cm_outputs *out)
{
    if (host_out == NULL) {
        return 0;
    }
    if (host_rows++ == 0) {
        hal_host_csv_header(host_out);
    }
    hal_host_csv_row(host_out, out);
    return ferror(host_out) ? -1 : 0;
}
