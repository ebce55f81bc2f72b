/* ini.c - `key = value` scene-file parser with file:line errors. */
#include "ini.h"

#include <ctype.h>
#include <errno.h>
#include <string.h>

/* Cut a trailing comment, then trim blanks on both ends (in place). */
static char *strip(char *s)
{
    char *hash = strchr(s, '#');
    size_t n = 0;
    if (hash)
        *hash = '\0';
    while (isspace((unsigned char)*s))
        s++;
    n = strlen(s);
    while (n > 0 && isspace((unsigned char)s[n - 1]))
        s[--n] = '\0';
    return s;
}

static int valid_key(const char *k)
{
    if (*k == '\0')
        return 0;
    for (; *k; k++)
        if (!isalnum((unsigned char)*k) && *k != '_')
            return 0;
    return 1;
}

/* One stripped, non-empty line. */
static int parse_line(const ct_io *io, char *line, const char *where,
                      ct_ini_cb cb, void *ctx)
{
    char *eq = strchr(line, '=');
    char *key = line;
    char *value = NULL;
    if (!eq) {
        ct_errorf(io, "%s: expected 'key = value', got '%.80s'", where, line);
        return CT_EXIT_USAGE;
    }
    *eq = '\0';
    key = strip(key);
    value = strip(eq + 1);
    if (!valid_key(key)) {
        ct_errorf(io, "%s: bad key '%.80s'", where, key);
        return CT_EXIT_USAGE;
    }
    return cb(ctx, key, value, where);
}

/* Outcome of reading one line. */
enum { LINE_OK, LINE_EOF, LINE_LONG, LINE_NUL };

/* Read one line into buf (without its '\n'), byte by byte: a NUL byte or
 * a line that does not fit is reported, never cut short.  The rest of a
 * bad line is not read (parsing stops at the first error).  *col is the
 * 1-based column of a NUL byte. */
static int read_line(FILE *f, char *buf, size_t size, long *col)
{
    size_t n = 0;
    int c = getc(f);
    if (c == EOF)
        return LINE_EOF;
    for (; c != EOF && c != '\n'; c = getc(f)) {
        if (c == '\0') {
            *col = (long)n + 1;
            return LINE_NUL;
        }
        if (n + 1 >= size)
            return LINE_LONG;
        buf[n++] = (char)c;
    }
    buf[n] = '\0';
    return LINE_OK;
}

static int line_error(const ct_io *io, int kind, long col, const char *where)
{
    if (kind == LINE_NUL)
        ct_errorf(io, "%s: NUL byte at column %ld (a scene file is text)",
                  where, col);
    else
        ct_errorf(io, "%s: line longer than %d characters", where,
                  CT_INI_MAX_LINE - 2);
    return CT_EXIT_USAGE;
}

int ct_ini_parse_stream(const ct_io *io, FILE *f, const char *name,
                        ct_ini_cb cb, void *ctx)
{
    char buf[CT_INI_MAX_LINE - 1] = ""; /* a line's text and its NUL */
    char where[256];
    long line = 0, col = 0;
    int kind = LINE_OK;
    while ((kind = read_line(f, buf, sizeof buf, &col)) != LINE_EOF) {
        char *s = NULL;
        int rc = 0;
        line++;
        (void)snprintf(where, sizeof where, "%.200s:%ld", name, line);
        if (kind != LINE_OK)
            return line_error(io, kind, col, where);
        s = strip(buf);
        if (*s == '\0')
            continue;
        rc = parse_line(io, s, where, cb, ctx);
        if (rc != 0)
            return rc;
    }
    if (ferror(f)) {
        ct_errorf(io, "%s: read error", name);
        return CT_EXIT_USAGE;
    }
    return 0;
}

int ct_ini_parse_file(const ct_io *io, const char *path, ct_ini_cb cb,
                      void *ctx)
{
    int rc = 0;
    FILE *f = fopen(path, "r");
    if (!f) {
        ct_errorf(io, "cannot open scene file '%s': %s", path,
                  strerror(errno));
        return CT_EXIT_USAGE;
    }
    rc = ct_ini_parse_stream(io, f, path, cb, ctx);
    (void)fclose(f);
    return rc;
}
