/*
 * util.h - small host-side helpers shared by the crusher tools (prefix ct_).
 *
 * Strict number parsing, one-line error reports and output files that are
 * removed again when writing them fails.
 */
#ifndef CT_UTIL_H
#define CT_UTIL_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

/* Exit statuses of the command-line program. */
enum {
    CT_EXIT_OK = 0,
    CT_EXIT_FAIL = 1,  /* a run-time failure: solver error, I/O error */
    CT_EXIT_USAGE = 2  /* bad command line, key, value or scene file  */
};

/* Where a command writes: normal output, error lines, and its name. */
typedef struct {
    FILE *out;
    FILE *err;
    const char *cmd; /* "profile1d", ...; NULL for the top level */
} ct_io;

/* Print one error line "crusher: <cmd>: <message>\n" on io->err (stderr
 * if NULL).  ct_errorf(io, fmt, ...) formats the message with snprintf, so
 * the compiler checks the format.  It is a macro, not a variadic function:
 * clang-tidy 14's valist checker reports false positives on variadic
 * functions when several files are analysed in one run. */
#define CT_ERR_MAX 512
#define ct_errorf(io, ...)                                               \
    do {                                                                 \
        char ct_errbuf_[CT_ERR_MAX];                                     \
        (void)snprintf(ct_errbuf_, sizeof ct_errbuf_, __VA_ARGS__);      \
        ct_error_line((io), ct_errbuf_);                                 \
    } while (0)
void ct_error_line(const ct_io *io, const char *msg);

/* Parse a finite real: the whole string must be a decimal number (no
 * leading or trailing blanks, no hex such as 0x41 or 0x1p3, no "nan" /
 * "inf", no overflow; underflow to 0 or a denormal is accepted).  The
 * same rule as ct_parse_int, which takes decimal integers only.  0 on
 * success, -1 else. */
int ct_parse_real(const char *s, double *v);

/* Parse a decimal integer in [INT_MIN, INT_MAX], whole string.  0 / -1. */
int ct_parse_int(const char *s, int *v);

/* Parse a mesh "NXxNY" within [1, mx] x [1, my], whole string.  0 / -1. */
int ct_parse_mesh(const char *s, int mx, int my, int *nx, int *ny);

/* Output files: ct_out_open creates (truncates) path; ct_out_close flushes
 * and closes it and returns 0, or removes the file and returns -1 if any
 * write failed (failed != 0 forces that outcome). */
FILE *ct_out_open(const ct_io *io, const char *path);
int ct_out_close(const ct_io *io, FILE *f, const char *path, int failed);

/* Format v as "%.10g", or "null" when it is not finite (JSON style). */
void ct_fmt_num(char *buf, size_t size, double v);

/* buf = "dir/name"; -1 (error line printed) if it does not fit. */
int ct_path_join(const ct_io *io, char *buf, size_t size, const char *dir,
                 const char *name);

/* Create directory dir if needed; 0, or CT_EXIT_FAIL (error printed). */
int ct_make_dir(const ct_io *io, const char *dir);

/* FNV-1a 64 of n bytes at p, continuing from h (start: CT_FNV_BASIS). */
#define CT_FNV_BASIS UINT64_C(0xcbf29ce484222325)
uint64_t ct_fnv1a(uint64_t h, const void *p, size_t n);

#endif /* CT_UTIL_H */
