/* test_cli_input.c - input handling through the CLI (issue 8, item 3):
 * trace lines read to their end, no cap on comment lines, decimal-only
 * numbers for reals and integers alike, NUL bytes in scene and trace
 * files, over-long --set keys, one prefix per error line. */
#define CLI_HARNESS_NAME "test_cli_input"
#include "cli_harness.h"

/* A small, fast run (the init at 8 x 2 takes milliseconds). */
#define SMALL "--set", "nx=8", "--set", "ny=2", "--set", "t_end=1"

static char g_text[4 << 20]; /* trace files built here */

static void write_bytes(const char *path, const char *data, size_t n)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(data, 1, n, f), n);
    assert_int_equal(fclose(f), 0);
}

/* Exit 2, one stderr line holding every one of want[] (NULL-ended). */
static void expect_usage(int rc, const char *const *want)
{
    if (rc != CT_EXIT_USAGE || count_char(g_err, '\n') != 1) {
        print_error("rc %d, stderr '%s'\n", rc, g_err);
        fail();
    }
    for (int i = 0; want[i]; i++) {
        if (!strstr(g_err, want[i])) {
            print_error("stderr '%s' lacks '%s'\n", g_err, want[i]);
            fail();
        }
    }
}

static double run_ticks(void) { return json_number(g_out, "ticks"); }

/* ---- trace lines are read to their end -------------------------------- */
static void test_trace_long_line_tail(void **state)
{
    char trace[600], where[700];
    size_t n = 0;
    (void)state;
    path_in_dir(trace, sizeof trace, "long.csv");
    /* 0.7, 300 blanks, then abc: one field with two words */
    n = (size_t)snprintf(g_text, sizeof g_text, "p_h\n0.7%300sabc\n0.8\n",
                         "");
    write_bytes(trace, g_text, n);
    (void)snprintf(where, sizeof where, "%s:2: text after the number",
                   trace);
    {
        const char *const want[] = {where, NULL};
        expect_usage(RUN("run", SMALL, "--trace", trace, "--json"), want);
    }
    /* 0.7 and 300 blanks, and 0.9 then 600 characters of other fields:
     * both whole lines are read, both samples taken */
    n = (size_t)snprintf(g_text, sizeof g_text, "p_h\n0.7%300s\n0.9,", "");
    for (int i = 0; i < 600; i++)
        g_text[n++] = i % 10 == 9 ? ',' : 'x';
    g_text[n++] = '\n';
    write_bytes(trace, g_text, n);
    assert_int_equal(RUN("run", SMALL, "--trace", trace, "--json"), 0);
    assert_double_near(run_ticks(), 2.0, 0.0);
    assert_double_near(json_number(g_out, "rejected"), 0.0, 0.0);
    /* a first field of 300 digits is refused, not cut */
    n = (size_t)snprintf(g_text, sizeof g_text, "p_h\n0.");
    for (int i = 0; i < 300; i++)
        g_text[n++] = '7';
    g_text[n++] = '\n';
    write_bytes(trace, g_text, n);
    (void)snprintf(where, sizeof where, "%s:2: first field longer than 255",
                   trace);
    {
        const char *const want[] = {where, NULL};
        expect_usage(RUN("run", SMALL, "--trace", trace), want);
    }
}

/* More than 10^6 comment lines before, between and after samples. */
static void test_trace_many_comments(void **state)
{
    char trace[600];
    size_t n = 0;
    (void)state;
    path_in_dir(trace, sizeof trace, "comments.csv");
    n = (size_t)snprintf(g_text, sizeof g_text, "p_h\n");
    for (int i = 0; i < 1000001; i++) {
        g_text[n++] = '#';
        g_text[n++] = '\n';
    }
    n += (size_t)snprintf(g_text + n, sizeof g_text - n, "0.8\n\n0.9\n");
    assert_true(n < sizeof g_text);
    write_bytes(trace, g_text, n);
    assert_int_equal(RUN("run", SMALL, "--trace", trace, "--json"), 0);
    assert_double_near(run_ticks(), 2.0, 0.0);
    assert_non_null(strstr(g_out, "\"status\":\"ok\""));
}

/* ---- decimal only, for reals and integers ------------------------------ */
static void expect_bad_value(const char *kv, const char *key)
{
    char name[64];
    const char *const want[] = {name, "decimal", NULL};
    (void)snprintf(name, sizeof name, "bad value for '%s'", key);
    expect_usage(RUN("profile1d", "--set", kv), want);
}

static void test_decimal_only(void **state)
{
    static const char *const real_bad[] = {
        "theta_deg=0x41", "theta_deg=0X41", "theta_deg=0x1p6",
        "theta_deg=0x.8p7", "theta_deg=inf", "theta_deg=nan",
        "theta_deg=infinity", "theta_deg=-inf", "theta_deg=nan(1)"};
    static const char *const int_bad[] = {"n=0x65", "n=0X65", "n=inf",
                                          "n=nan", "n=1e2", "n=101.0"};
    (void)state;
    for (size_t i = 0; i < sizeof real_bad / sizeof real_bad[0]; i++)
        expect_bad_value(real_bad[i], "theta_deg");
    for (size_t i = 0; i < sizeof int_bad / sizeof int_bad[0]; i++)
        expect_bad_value(int_bad[i], "n");
    /* the decimal spellings of the same values are accepted */
    assert_int_equal(RUN("profile1d", "--json", "--set", "theta_deg=6.5e1",
                         "--set", "n=101", "--set", "ph=+.25"),
                     0);
    assert_int_equal(RUN("profile1d", "--json", "--set", "theta_deg=065.",
                         "--set", "n=+0101"),
                     0);
}

/* Trace samples: decimal numbers or nan / inf words, never hex. */
static void test_trace_decimal_only(void **state)
{
    char trace[600], where[700];
    (void)state;
    path_in_dir(trace, sizeof trace, "hex.csv");
    write_text(trace, "p_h\n0.8\n0x1p-1\n");
    (void)snprintf(where, sizeof where, "%s:3: not a decimal number", trace);
    {
        const char *const want[] = {where, NULL};
        expect_usage(RUN("run", SMALL, "--trace", trace), want);
    }
    /* a hex first line is not taken for a header */
    write_text(trace, "0x41\n0.8\n");
    (void)snprintf(where, sizeof where, "%s:1: not a decimal number", trace);
    {
        const char *const want[] = {where, NULL};
        expect_usage(RUN("run", SMALL, "--trace", trace), want);
    }
    write_text(trace, "p_h\n0.8\nNaN\n-inf\nINFINITY\n8e-1\n");
    assert_int_equal(RUN("run", SMALL, "--trace", trace, "--json"), 0);
    assert_double_near(run_ticks(), 5.0, 0.0);
    assert_double_near(json_number(g_out, "rejected"), 3.0, 0.0);
}

/* ---- NUL bytes ----------------------------------------------------------- */
static void expect_nul(const char *cmd, const char *path, int line,
                       const char *extra)
{
    char where[700];
    const char *const want[] = {where, "NUL byte", NULL};
    (void)snprintf(where, sizeof where, "%s:%d:", path, line);
    if (strcmp(cmd, "steady") == 0)
        expect_usage(RUN("steady", path, "--json"), want);
    else
        expect_usage(RUN("run", SMALL, "--trace", path, extra), want);
    assert_null(strstr(g_err, "longer than"));
    assert_string_equal(g_out, "");
}

static void test_scene_nul_byte(void **state)
{
    static const char mid[] = "theta_deg = 65\nL = 3\0junk\nh_out = 0.2\n";
    static const char last[] = "theta_deg = 65\nh_out = 0.2\0junk";
    static const char last_nl[] = "theta_deg = 65\nh_out = 0.2\0";
    static const char lead[] = "\0theta_deg = 65\n";
    char scene[600];
    (void)state;
    path_in_dir(scene, sizeof scene, "nul.ini");
    write_bytes(scene, mid, sizeof mid - 1);
    expect_nul("steady", scene, 2, NULL);
    assert_non_null(strstr(g_err, "column 6"));
    write_bytes(scene, last, sizeof last - 1); /* last line, no newline */
    expect_nul("steady", scene, 2, NULL);
    write_bytes(scene, last_nl, sizeof last_nl - 1);
    expect_nul("steady", scene, 2, NULL);
    write_bytes(scene, lead, sizeof lead - 1);
    expect_nul("steady", scene, 1, NULL);
    assert_non_null(strstr(g_err, "column 1"));
    /* a genuinely long line is still reported as such */
    {
        size_t n = (size_t)snprintf(g_text, sizeof g_text, "# ");
        const char *const want[] = {"longer than 1022 characters", NULL};
        for (int i = 0; i < 1100; i++)
            g_text[n++] = 'c';
        g_text[n++] = '\n';
        write_bytes(scene, g_text, n);
        expect_usage(RUN("steady", scene), want);
    }
}

static void test_trace_nul_byte(void **state)
{
    static const char mid[] = "p_h\n0.8\n0.9\0\n1.0\n";
    static const char last[] = "p_h\n0.8\n0.9\0";
    static const char in_comment[] = "p_h\n0.8 # c\0mment\n0.9\n";
    char trace[600];
    (void)state;
    path_in_dir(trace, sizeof trace, "nul.csv");
    write_bytes(trace, mid, sizeof mid - 1);
    expect_nul("run", trace, 3, "--json");
    write_bytes(trace, last, sizeof last - 1);
    expect_nul("run", trace, 3, "--json");
    write_bytes(trace, in_comment, sizeof in_comment - 1);
    expect_nul("run", trace, 2, "--json");
}

/* ---- --set keys of any length -------------------------------------------- */
static void test_long_set_key(void **state)
{
    static const int lens[] = {94, 95, 96, 97, 200, 500};
    char kv[600];
    (void)state;
    for (size_t i = 0; i < sizeof lens / sizeof lens[0]; i++) {
        const char *const want[] = {"unknown key 'kkkk", NULL};
        memset(kv, 'k', (size_t)lens[i]);
        (void)snprintf(kv + lens[i], sizeof kv - (size_t)lens[i], "=1");
        expect_usage(RUN("profile1d", "--set", kv), want);
        assert_null(strstr(g_err, "expects key=value"));
    }
    {
        const char *const want[] = {"--set expects key=value", NULL};
        expect_usage(RUN("profile1d", "--set", "=1"), want);
    }
}

/* ---- one command prefix per error line ------------------------------------ */
static void expect_single_prefix(const char *prefix)
{
    const char *p = strstr(g_err, prefix);
    if (strncmp(g_err, prefix, strlen(prefix)) != 0 ||
        strstr(p + strlen(prefix), prefix + strlen("crusher: "))) {
        print_error("stderr '%s' (expected one '%s')\n", g_err, prefix);
        fail();
    }
}

static void test_error_prefix(void **state)
{
    (void)state;
    assert_int_equal(RUN("bench", "frobnicate"), CT_EXIT_USAGE);
    expect_single_prefix("crusher: bench: ");
    assert_non_null(strstr(g_err, "unknown sub-command 'frobnicate'"));
    assert_int_equal(RUN("bench", "tick", "--ticks", "0x10"), CT_EXIT_USAGE);
    expect_single_prefix("crusher: bench: ");
    assert_int_equal(RUN("bench", "tick", "--frob", "1"), CT_EXIT_USAGE);
    expect_single_prefix("crusher: bench: ");
    assert_int_equal(RUN("stress", "--cases", "0x10"), CT_EXIT_USAGE);
    expect_single_prefix("crusher: stress: ");
    assert_int_equal(RUN("stress", "--frob", "1"), CT_EXIT_USAGE);
    expect_single_prefix("crusher: stress: ");
    /* a pair the solver refuses (2 x 2 points leave a bubble mode of the
     * 3-bubble pair free) is refused before any solve */
    assert_int_equal(RUN("bench", "flow2d", "--bubbles", "3", "--quad", "2",
                         "--meshes", "8x2"),
                     CT_EXIT_USAGE);
    assert_non_null(strstr(g_err, "not a pair the solver accepts"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_trace_long_line_tail),
        cmocka_unit_test(test_trace_many_comments),
        cmocka_unit_test(test_decimal_only),
        cmocka_unit_test(test_trace_decimal_only),
        cmocka_unit_test(test_scene_nul_byte),
        cmocka_unit_test(test_trace_nul_byte),
        cmocka_unit_test(test_long_set_key),
        cmocka_unit_test(test_error_prefix),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
