/* cli_harness.h - running ct_main with captured stdout / stderr, for the
 * CLI tests (test_cli.c, test_cli_2d.c).  Define CLI_HARNESS_NAME (the
 * temporary directory's prefix) before including it.  Test-only: static
 * helpers in a header, one copy per test program. */
#ifndef CM_CLI_HARNESS_H
#define CM_CLI_HARNESS_H

#include <dirent.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "test_util.h"

#include "cli.h"

/* ---- running ct_main with captured stdout / stderr -------------------- */
#define OUT_MAX (1 << 20)
#define MAX_ARGS 48
static char g_dir[512]; /* mkdtemp() directory of this test run */
static char g_out[OUT_MAX], g_err[OUT_MAX];

static inline void path_in_dir(char *buf, size_t size, const char *name)
{
    (void)snprintf(buf, size, "%s/%s", g_dir, name);
}

static inline void slurp(const char *path, char *buf, size_t size)
{
    FILE *f = fopen(path, "r");
    size_t n = 0;
    buf[0] = '\0';
    if (!f)
        return;
    n = fread(buf, 1, size - 1, f);
    buf[n] = '\0';
    (void)fclose(f);
}

static inline int redirect(int fd, const char *path)
{
    int saved = dup(fd);
    int nf = open(path, O_WRONLY | O_CREAT | O_TRUNC, 0600);
    assert_true(saved >= 0 && nf >= 0);
    assert_true(dup2(nf, fd) >= 0);
    (void)close(nf);
    return saved;
}

static inline void restore(int fd, int saved)
{
    assert_true(dup2(saved, fd) >= 0);
    (void)close(saved);
}

/* `run` commands get `--set rom=off` appended (the full-order tick these
 * tests were written against) unless a test clears this; the tests of the
 * default tick (rom=auto) do. */
static int g_run_rom_off = 1;

static inline int run(int argc, const char *const *args)
{
    char po[600], pe[600];
    static char store[MAX_ARGS + 1][600];
    char *argv[MAX_ARGS + 1];
    int rc = 0, s1 = 0, s2 = 0;
    assert_true(argc <= MAX_ARGS);
    (void)snprintf(store[0], sizeof store[0], "crusher");
    argv[0] = store[0];
    for (int i = 0; i < argc; i++) {
        assert_true(strlen(args[i]) < sizeof store[0]);
        (void)snprintf(store[i + 1], sizeof store[0], "%s", args[i]);
        argv[i + 1] = store[i + 1];
    }
    if (g_run_rom_off && argc > 0 && strcmp(args[0], "run") == 0) {
        assert_true(argc + 2 <= MAX_ARGS);
        (void)snprintf(store[argc + 1], sizeof store[0], "--set");
        (void)snprintf(store[argc + 2], sizeof store[0], "rom=off");
        argv[argc + 1] = store[argc + 1];
        argv[argc + 2] = store[argc + 2];
        argc += 2;
    }
    path_in_dir(po, sizeof po, "stdout.txt");
    path_in_dir(pe, sizeof pe, "stderr.txt");
    (void)fflush(stdout);
    (void)fflush(stderr);
    s1 = redirect(1, po);
    s2 = redirect(2, pe);
    rc = ct_main(argc + 1, argv);
    (void)fflush(stdout);
    (void)fflush(stderr);
    restore(1, s1);
    restore(2, s2);
    slurp(po, g_out, sizeof g_out);
    slurp(pe, g_err, sizeof g_err);
    return rc;
}

#define RUN(...)                                                           \
    run((int)(sizeof((const char *[]){__VA_ARGS__}) / sizeof(const char *)), \
        (const char *[]){__VA_ARGS__})

static inline int count_char(const char *s, char c)
{
    int n = 0;
    for (; *s; s++)
        n += *s == c;
    return n;
}

/* Copy a captured output that must fit. */
static inline void copy_text(char *dst, size_t size, const char *src)
{
    size_t n = strlen(src);
    assert_true(n < size);
    memcpy(dst, src, n + 1);
}

static inline int file_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

static inline void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    assert_true(fputs(text, f) >= 0);
    assert_int_equal(fclose(f), 0);
}

static inline int setup(void **state)
{
    const char *t = getenv("TMPDIR");
    (void)state;
    (void)snprintf(g_dir, sizeof g_dir, "%s/" CLI_HARNESS_NAME "_XXXXXX",
                   t && *t ? t : "/tmp");
    return mkdtemp(g_dir) ? 0 : -1;
}

static inline int teardown(void **state)
{
    DIR *d = opendir(g_dir);
    struct dirent *e = NULL;
    (void)state;
    while (d && (e = readdir(d)) != NULL) {
        char p[1200];
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
            continue;
        (void)snprintf(p, sizeof p, "%s/%s", g_dir, e->d_name);
        if (unlink(p) != 0) { /* a figure directory */
            DIR *sd = opendir(p);
            struct dirent *se = NULL;
            while (sd && (se = readdir(sd)) != NULL) {
                char q[1500];
                (void)snprintf(q, sizeof q, "%s/%s", p, se->d_name);
                (void)unlink(q);
            }
            if (sd)
                (void)closedir(sd);
            (void)rmdir(p);
        }
    }
    if (d)
        (void)closedir(d);
    return rmdir(g_dir);
}

/* ---- JSON: "key": values of a one-line object --------------------- */
/* Value of "key": as text up to the next , or }. */
static inline int json_field(const char *line, const char *key, char *val,
                      size_t size)
{
    char pat[64];
    const char *p = NULL;
    size_t n = 0;
    (void)snprintf(pat, sizeof pat, "\"%s\":", key);
    p = strstr(line, pat);
    if (!p)
        return -1;
    p += strlen(pat);
    n = strcspn(p, ",}");
    if (n >= size)
        return -1;
    memcpy(val, p, n);
    val[n] = '\0';
    return 0;
}

/* The number of "key" (null: NaN); fails the test when missing. */
static inline double json_number(const char *line, const char *key)
{
    char val[64];
    char *end = NULL;
    double v = 0.0;
    if (json_field(line, key, val, sizeof val) != 0) {
        print_error("no field '%s' in %s\n", key, line);
        fail();
    }
    if (strcmp(val, "null") == 0)
        return NAN;
    v = strtod(val, &end);
    assert_true(end != val && *end == '\0');
    return v;
}


#endif
