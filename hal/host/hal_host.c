/* hal_host.c - POSIX port of hal.h for the host tools and tests. */
#include "hal_host.h"

#include <ctype.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <time.h>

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

/* ---- trace reader ----------------------------------------------------
 * One line at a time, byte by byte, to its end: the first CSV field is
 * kept (at most TRACE_FIELD_MAX characters), the rest of the line (other
 * fields, a comment) is scanned only for NUL bytes.  No line length or
 * line count limit: the work is linear in the size of the input. */
#define TRACE_FIELD_MAX 255

enum { SCAN_LEAD, SCAN_FIELD, SCAN_TRAIL, SCAN_REST };
enum { BAD_NONE, BAD_NUL, BAD_LONG, BAD_TEXT };

typedef struct {
    char field[TRACE_FIELD_MAX + 1];
    size_t n;
    int state; /* SCAN_* */
    int bad;   /* BAD_*: the first defect of the line */
} trace_line;

static int is_separator(int c) { return c == ',' || c == ';' || c == '#'; }

static void mark(trace_line *t, int bad)
{
    if (t->bad == BAD_NONE) {
        t->bad = bad;
    }
}

/* Feed one byte of the line (not its '\n'). */
static void scan_byte(trace_line *t, int c)
{
    const int blank = isspace((unsigned char)c);
    if (c == '\0') {
        mark(t, BAD_NUL);
    } else if (t->state == SCAN_REST) {
        return;
    } else if (is_separator(c)) {
        t->state = SCAN_REST;
    } else if (blank) {
        t->state = t->state == SCAN_FIELD ? SCAN_TRAIL : t->state;
    } else if (t->state == SCAN_TRAIL) {
        mark(t, BAD_TEXT); /* "0.7   abc": one field, two words */
    } else if (t->n >= TRACE_FIELD_MAX) {
        mark(t, BAD_LONG);
    } else {
        t->field[t->n++] = (char)c;
        t->state = SCAN_FIELD;
    }
}

/* Read one whole line; 0 at the end of the input (nothing read). */
static int scan_line(FILE *in, trace_line *t)
{
    int c = getc(in);
    memset(t, 0, sizeof *t);
    if (c == EOF) {
        return 0;
    }
    for (; c != EOF && c != '\n'; c = getc(in)) {
        scan_byte(t, c);
    }
    t->field[t->n] = '\0';
    return 1;
}

/* A sign, then a digit or a '.'. */
static int starts_like_number(const char *s)
{
    unsigned char c = (unsigned char)(*s == '+' || *s == '-' ? s[1] : s[0]);
    return isdigit(c) || c == '.';
}

/* nan, inf, infinity in any case, with an optional sign. */
static int is_nonfinite_word(const char *s)
{
    const char *w = (*s == '+' || *s == '-') ? s + 1 : s;
    return strcasecmp(w, "nan") == 0 || strcasecmp(w, "inf") == 0 ||
           strcasecmp(w, "infinity") == 0;
}

/* A decimal number (no hex), or a nan / inf word: those are samples the
 * model rejects.  A decimal that overflows reads as inf. */
static int parse_sample(const char *s, real_t *ph)
{
    char *end = NULL;
    int decimal = starts_like_number(s) &&
                  s[strspn(s, "0123456789+-.eE")] == '\0';
    if (!decimal && !is_nonfinite_word(s)) {
        return 0;
    }
    double v = strtod(s, &end);
    if (end == s || *end != '\0') {
        return 0;
    }
    *ph = (real_t)v;
    return 1;
}

static const char *bad_text(int bad)
{
    switch (bad) {
    case BAD_NUL: return "NUL byte in the line (a trace is text)";
    case BAD_LONG: return "first field longer than 255 characters";
    case BAD_TEXT: return "text after the number in the first field";
    default: return "not a decimal number";
    }
}

int hal_host_read_trace_why(FILE *in, int *line, real_t *ph,
                            const char **why)
{
    trace_line t;
    while (in != NULL && scan_line(in, &t)) {
        *line = *line < INT_MAX ? *line + 1 : INT_MAX;
        if (t.bad == BAD_NONE && t.n == 0) {
            continue; /* blank, comment or empty first field */
        }
        if (t.bad == BAD_NONE && parse_sample(t.field, ph)) {
            return HAL_SAMPLE_OK;
        }
        if (*line == 1 && t.bad != BAD_NUL &&
            !starts_like_number(t.field)) {
            continue; /* header */
        }
        if (why != NULL) {
            *why = bad_text(t.bad);
        }
        return HAL_SAMPLE_ERROR;
    }
    return HAL_SAMPLE_END;
}

int hal_host_read_trace(FILE *in, int *line, real_t *ph)
{
    return hal_host_read_trace_why(in, line, ph, NULL);
}

int hal_read_sample(real_t *ph)
{
    if (host_in == NULL) {
        host_in = stdin;
    }
    return hal_host_read_trace(host_in, &host_line, ph);
}

static void csv_header_common(FILE *out)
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
    (void)fputs(",tension,tick_kind,q_err_est,outside_envelope,lambda_tainted",
                out);
}

void hal_host_csv_header(FILE *out)
{
    hal_host_csv_header_grading(out, 0);
}

void hal_host_csv_header_grading(FILE *out, int grading_k)
{
    csv_header_common(out);
    if (grading_k > 0) {
        (void)fputs(",P10,P50,P80,F80,reduction_ratio", out);
        for (int i = 0; i < CM_GRADING_NSIEVE; i++) {
            (void)fprintf(out, ",sieve%d", i);
        }
        for (int i = 0; i < CM_GRADING_NSIEVE; i++) {
            (void)fprintf(out, ",passing_pct%d", i);
        }
    }
    (void)fputc('\n', out);
}

static void csv_row_common(FILE *out, const cm_outputs *o)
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
    (void)fprintf(out, ",%d,%d,%.6g,%d,%d", o->tension, o->tick_kind,
                  (double)o->q_err_est, o->outside_envelope, o->lambda_tainted);
}

void hal_host_csv_row(FILE *out, const cm_outputs *o)
{
    csv_row_common(out, o);
    (void)fputc('\n', out);
}

void hal_host_csv_row_grading(FILE *out, const cm_outputs *o)
{
    const double v[] = {(double)o->P10, (double)o->P50, (double)o->P80,
                        (double)o->F80, (double)o->reduction_ratio};
    csv_row_common(out, o);
    for (int i = 0; o->grading_k > 0 && i < 5; i++) {
        (void)fprintf(out, ",%.10g", v[i]);
    }
    for (int i = 0; o->grading_k > 0 && i < CM_GRADING_NSIEVE; i++) {
        (void)fprintf(out, ",%.10g", (double)o->sieve[i]);
    }
    for (int i = 0; o->grading_k > 0 && i < CM_GRADING_NSIEVE; i++) {
        (void)fprintf(out, ",%.10g", (double)o->passing_pct[i]);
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
