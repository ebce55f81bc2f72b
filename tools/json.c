/* json.c - one-line JSON object writer. */
#include "json.h"

#include "util.h"

void ct_json_write_string(FILE *f, const char *s)
{
    const unsigned char *c = (const unsigned char *)s;
    (void)fputc('"', f);
    for (; *c; c++) {
        if (*c == '"' || *c == '\\')
            (void)fprintf(f, "\\%c", *c);
        else if (*c == '\n')
            (void)fputs("\\n", f);
        else if (*c == '\t')
            (void)fputs("\\t", f);
        else if (*c < 0x20)
            (void)fprintf(f, "\\u%04x", (unsigned)*c);
        else
            (void)fputc(*c, f);
    }
    (void)fputc('"', f);
}

static void member(ct_json *j, const char *key)
{
    if (j->count++ > 0)
        (void)fputc(',', j->f);
    ct_json_write_string(j->f, key);
    (void)fputc(':', j->f);
}

void ct_json_begin(ct_json *j, FILE *f)
{
    j->f = f;
    j->count = 0;
    (void)fputc('{', f);
}

void ct_json_num(ct_json *j, const char *key, double v)
{
    char buf[40];
    ct_fmt_num(buf, sizeof buf, v);
    member(j, key);
    (void)fputs(buf, j->f);
}

void ct_json_int(ct_json *j, const char *key, long v)
{
    member(j, key);
    (void)fprintf(j->f, "%ld", v);
}

void ct_json_str(ct_json *j, const char *key, const char *s)
{
    member(j, key);
    ct_json_write_string(j->f, s);
}

void ct_json_bool(ct_json *j, const char *key, int v)
{
    member(j, key);
    (void)fputs(v ? "true" : "false", j->f);
}

void ct_json_end(ct_json *j)
{
    (void)fputs("}\n", j->f);
}
