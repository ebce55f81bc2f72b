/*
 * json.h - one-line JSON objects: {"key":value,...}\n (prefix ct_json_).
 *
 * Numbers are printed with %.10g; a non-finite number becomes null.
 * Keys and strings are escaped.  Output goes straight to a FILE.
 */
#ifndef CT_JSON_H
#define CT_JSON_H

#include <stdio.h>

typedef struct {
    FILE *f;
    int count; /* members written so far */
} ct_json;

void ct_json_begin(ct_json *j, FILE *f);
void ct_json_num(ct_json *j, const char *key, double v);
void ct_json_int(ct_json *j, const char *key, long v);
void ct_json_str(ct_json *j, const char *key, const char *s);
void ct_json_bool(ct_json *j, const char *key, int v);
/* Close the object and end the line. */
void ct_json_end(ct_json *j);

/* Write s as a quoted, escaped JSON string. */
void ct_json_write_string(FILE *f, const char *s);

#endif /* CT_JSON_H */
