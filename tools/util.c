/* util.c - strict parsing, error lines and checked output files. */
#include "util.h"

#include <ctype.h>
#include <errno.h>
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

void ct_error_line(const ct_io *io, const char *msg)
{
    /* one fprintf per line, so that the line is never split */
    (void)fprintf(io->err ? io->err : stderr, "crusher: %s%s%s\n",
                  io->cmd ? io->cmd : "", io->cmd ? ": " : "", msg);
}

/* A number must start with a sign, a digit or a '.', which rules out
 * leading blanks as well as the words nan/inf that strtod accepts. */
static int starts_like_number(const char *s)
{
    unsigned char c = (unsigned char)s[0];
    if (c == '+' || c == '-')
        c = (unsigned char)s[1];
    return isdigit(c) || c == '.';
}

/* Only the characters of a decimal constant: no hex (0x41, 0x1p3), no
 * nan / inf words, no blanks.  strtod must then consume all of them. */
static int decimal_chars_only(const char *s)
{
    return s[strspn(s, "0123456789+-.eE")] == '\0';
}

int ct_parse_real(const char *s, double *v)
{
    char *end = NULL;
    double x;
    if (!s || !starts_like_number(s) || !decimal_chars_only(s))
        return -1;
    errno = 0;
    x = strtod(s, &end);
    if (end == s || *end != '\0' || !isfinite(x))
        return -1;
    if (errno == ERANGE && fabs(x) > 1.0) /* overflow; underflow is fine */
        return -1;
    *v = x;
    return 0;
}

int ct_parse_int(const char *s, int *v)
{
    char *end = NULL;
    long x;
    if (!s || !starts_like_number(s))
        return -1;
    errno = 0;
    x = strtol(s, &end, 10);
    if (end == s || *end != '\0' || errno == ERANGE || x < INT_MIN ||
        x > INT_MAX)
        return -1;
    *v = (int)x;
    return 0;
}

FILE *ct_out_open(const ct_io *io, const char *path)
{
    FILE *f = fopen(path, "w");
    if (!f)
        ct_errorf(io, "cannot open '%s' for writing: %s", path,
                  strerror(errno));
    return f;
}

int ct_out_close(const ct_io *io, FILE *f, const char *path, int failed)
{
    int bad = failed || ferror(f);
    if (fclose(f) != 0)
        bad = 1;
    if (!bad)
        return 0;
    ct_errorf(io, "writing '%s' failed", path);
    (void)remove(path);
    return -1;
}

void ct_fmt_num(char *buf, size_t size, double v)
{
    if (isfinite(v))
        (void)snprintf(buf, size, "%.10g", v);
    else
        (void)snprintf(buf, size, "null");
}

int ct_path_join(const ct_io *io, char *buf, size_t size, const char *dir,
                 const char *name)
{
    int len = snprintf(buf, size, "%s/%s", dir, name);
    if (len < 0 || (size_t)len >= size) {
        ct_errorf(io, "path too long: '%.80s/%s'", dir, name);
        return -1;
    }
    return 0;
}

int ct_make_dir(const ct_io *io, const char *dir)
{
    struct stat st;
    if (mkdir(dir, 0777) == 0 || errno == EEXIST) {
        if (stat(dir, &st) == 0 && S_ISDIR(st.st_mode))
            return 0;
    }
    ct_errorf(io, "cannot use '%s' as output directory", dir);
    return CT_EXIT_FAIL;
}

uint64_t ct_fnv1a(uint64_t h, const void *p, size_t n)
{
    const unsigned char *b = (const unsigned char *)p;
    for (size_t i = 0; i < n; i++) {
        h ^= (uint64_t)b[i];
        h *= UINT64_C(0x100000001b3);
    }
    return h;
}

int ct_parse_mesh(const char *s, int mx, int my, int *nx, int *ny)
{
    char *end;
    const long a = strtol(s, &end, 10);
    if (end == s || *end != 'x')
        return -1;
    const char *t = end + 1;
    const long b = strtol(t, &end, 10);
    if (end == t || *end != '\0' || a < 1 || b < 1 || a > mx || b > my)
        return -1;
    *nx = (int)a;
    *ny = (int)b;
    return 0;
}
