/*
 * ini.h - scene files: one `key = value` per line (prefix ct_ini_).
 *
 * Blank lines and `#` comments (whole-line or trailing) are skipped;
 * whitespace around keys and values is trimmed; CRLF is accepted.  Keys are
 * [A-Za-z0-9_]+.  A value cannot contain '#'.  A line holds at most
 * CT_INI_MAX_LINE - 2 characters besides its '\n'; a longer line and a
 * NUL byte anywhere are errors (the last line, without '\n', included:
 * nothing is dropped silently).  Errors are reported as "file:line: ..."
 * and make the parser return CT_EXIT_USAGE.
 */
#ifndef CT_INI_H
#define CT_INI_H

#include <stdio.h>

#include "util.h"

#define CT_INI_MAX_LINE 1024

/* Called once per `key = value` line, in file order; where is "file:line".
 * Return 0 to go on; any other value stops parsing and is returned (the
 * callback prints its own error line). */
typedef int (*ct_ini_cb)(void *ctx, const char *key, const char *value,
                         const char *where);

int ct_ini_parse_stream(const ct_io *io, FILE *f, const char *name,
                        ct_ini_cb cb, void *ctx);
int ct_ini_parse_file(const ct_io *io, const char *path, ct_ini_cb cb,
                      void *ctx);

#endif /* CT_INI_H */
