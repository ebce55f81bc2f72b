/* test_reliability.c - the reliability commands through the CLI: stress
 * --scene-seed / --summary, soak and faults, on small meshes and short
 * runs (the real runs are benchmarks: make stress, make soak). */
#define CLI_HARNESS_NAME "test_reliability"
#include "cli_harness.h"

#define SMALL "--set", "nx=8", "--set", "ny=2"

static char g_first[OUT_MAX];

static int count_lines_with(const char *text, const char *what)
{
    int n = 0;
    for (const char *p = strstr(text, what); p; p = strstr(p + 1, what))
        n++;
    return n;
}

/* One JSON line, a known class, the same scene for the same seed. */
static void test_stress_scene_seed(void **state)
{
    static const char *const classes[] = {
        "\"class\":\"ok\"", "\"class\":\"degraded\"",
        "\"class\":\"unphysical\"", "\"class\":\"non_finite\"",
        "\"class\":\"refused_init\"", "\"class\":\"refused_cli\"",
        "\"class\":\"tension\""};
    char set1[2048], set2[2048];
    int known = 0;
    (void)state;
    assert_int_equal(RUN("stress", "--scene-seed", "4", "--strokes", "1"), 0);
    assert_int_equal(count_char(g_out, '\n'), 1);
    for (size_t i = 0; i < sizeof classes / sizeof classes[0]; i++)
        known += strstr(g_out, classes[i]) != NULL;
    assert_int_equal(known, 1);
    assert_non_null(strstr(g_out, "\"family\":\"typical\""));
    assert_int_equal(json_field(g_out, "set", set1, sizeof set1), 0);
    assert_non_null(strstr(set1, "theta_deg="));
    assert_non_null(strstr(set1, "t_end="));
    copy_text(g_first, sizeof g_first, g_out);
    assert_int_equal(RUN("stress", "--scene-seed", "4", "--strokes", "1"), 0);
    assert_int_equal(json_field(g_out, "set", set2, sizeof set2), 0);
    assert_string_equal(set1, set2);
    assert_int_equal(RUN("stress", "--scene-seed", "5", "--strokes", "1"), 0);
    assert_non_null(strstr(g_out, "\"family\":\"edges\""));
    assert_int_equal(RUN("stress", "--scene-seed", "-1"), CT_EXIT_USAGE);
    assert_int_equal(RUN("stress", "--scene-seed", "0x4"), CT_EXIT_USAGE);
    assert_int_equal(RUN("stress", "--scene-seed", "4", "--strokes", "0"),
                     CT_EXIT_USAGE);
}

/* The 12-case step-contract stress of `make bench`: every case inits and
 * runs (its M_2 window once was 1e30, which the parameter table refuses,
 * and every case was "init failed"), and no contract is violated. */
static void test_stress_cases(void **state)
{
    (void)state;
    assert_int_equal(RUN("stress", "--cases", "2", "--t-end", "1"), 0);
    assert_null(strstr(g_out, "init failed"));
    assert_null(strstr(g_out, "BROKEN"));
    assert_non_null(strstr(g_out, "stress: 2 cases, 40 ticks, "));
    assert_non_null(strstr(g_out, " 0 contract violations"));
}

/* --set words apply after the scene's own and are kept in "set": seed 4
 * at nx = 4 runs on another mesh than seed 4 (its Q_out differs), a key the
 * registry does not know makes the scene refused_cli, and a --set without
 * its word is a usage error. */
static void test_stress_scene_set(void **state)
{
    char set[2048];
    (void)state;
    assert_int_equal(RUN("stress", "--scene-seed", "4", "--strokes", "1"), 0);
    const double q_default = json_number(g_out, "max_abs_Q_out");
    assert_int_equal(RUN("stress", "--scene-seed", "4", "--set", "nx=4",
                         "--strokes", "1", "--set", "ny=4"),
                     0);
    assert_int_equal(json_field(g_out, "set", set, sizeof set), 0);
    assert_non_null(strstr(set, " nx=4 ny=4\""));
    assert_true(fabs(json_number(g_out, "max_abs_Q_out") - q_default) >
                1e-6 * q_default);
    assert_int_equal(RUN("stress", "--scene-seed", "4", "--set", "nosuch=1"),
                     0);
    assert_non_null(strstr(g_out, "\"class\":\"refused_cli\""));
    assert_int_equal(RUN("stress", "--scene-seed", "4", "--set"),
                     CT_EXIT_USAGE);
}

/* Edge scene 7475 (h_out 0.05, beta 10 deg, eps 0.3, I0 3) reaches tension,
 * where phi -> 0 and the bubble blocks lose their viscosity: its ticks
 * ended with residuals inside CM_FLOW_HOLD_TOL while the bubble amplitudes
 * grew to 6e14 times the nodal speeds, and the run published a mean speed
 * of 9.4e9 (flagged, but absurd).  Such a state is a diverged solve now
 * (CM_FLOW_BUBBLE_MAX): the tick is held and the published speeds stay
 * those of a defensible state.  The largest mean speed of any other scene
 * of the 5,000 edge scenes and the first 1,000 typical ones is 11.3, so
 * 1e3 is far above every physical one.  The scene runs with the pair that
 * reached that state (3 bubbles, 3 x 3 points).  Since the sloped ends'
 * corners are pinned (u = 0) and the outlet columns cluster at any slope,
 * the scene (p_low 0.605) runs inside the model; at p_low 0.6 both pairs
 * reach tension on the firmware's mesh (5 and 3 ticks) and stay below a
 * mean speed of 0.06.  The firmware's mesh: the host's 48 x 32 refuses
 * the scene at init. */
static void test_stress_no_absurd_speed(void **state)
{
    (void)state;
    assert_int_equal(RUN("stress", "--scene-seed", "7475", "--set",
                         "ph_low=0.6", "--set", "nx=12", "--set", "ny=8"),
                     0);
    assert_non_null(strstr(g_out, "\"class\":\"tension\""));
    assert_true(json_number(g_out, "max_mean_speed") < 1e3);
    assert_true(json_number(g_out, "non_finite") == 0.0);
    assert_int_equal(RUN("stress", "--scene-seed", "7475", "--set",
                         "bubbles=3", "--set", "quad=3", "--set",
                         "ph_low=0.6", "--set", "nx=12", "--set", "ny=8"),
                     0);
    const double umax = json_number(g_out, "max_mean_speed");
    const double qmax = json_number(g_out, "max_abs_Q_out");
    print_message("seed 7475: max mean speed %.4g, max |Q_out| %.4g\n", umax,
                  qmax);
    assert_true(umax > 0.0 && umax < 1e3);
    assert_true(qmax > 0.0 && qmax < 1e3);
    assert_true(json_number(g_out, "non_finite") == 0.0);
    assert_null(strstr(g_out, "\"class\":\"ok\""));
}

/* Edge scene 2065 (theta 70, h_out 0.05, eps 0.3, I0 3, p_low 0.3) spends
 * many ticks in tension.  A build that gave no rescue iteration to a tick
 * in tension published a mean speed of 1.25e7 there (a tick at 0.019
 * r_scale, inside the hold tolerance of 0.1); with the rescue the largest
 * was 0.11, and since a state in tension is held above tick_tol it is
 * 0.088 (docs/reliability.md 7.7).  With the pair of that run (3
 * bubbles, 3 x 3 points): the shipped rotated pair refuses the scene at
 * init (runaway below p_h 0.307, above its p_low). */
static void test_stress_tension_speed(void **state)
{
    (void)state;
    assert_int_equal(RUN("stress", "--scene-seed", "2065", "--set",
                         "bubbles=3", "--set", "quad=3"),
                     0);
    const double umax = json_number(g_out, "max_mean_speed");
    print_message("seed 2065: max mean speed %.4g\n", umax);
    assert_true(umax > 0.0 && umax < 1.0);
    assert_non_null(strstr(g_out, "\"class\":\"tension\""));
}

/* Edge scene 1939 (a stroke in tension) took 55 step halvings in one tick
 * when each Newton iteration had its own 12 (CM_FLOW_LS_TRIALS): its tick
 * cost about 57 M instructions on the M7, 2.75 times the bound without
 * halvings.  A tick's solve now shares CM_FLOW_TICK_HALVINGS among its
 * iterations (docs/flow2d.md "Line search"): the scene still halves, and
 * no tick halves more than that. */
static void test_stress_halving_budget(void **state)
{
    (void)state;
    assert_int_equal(RUN("stress", "--scene-seed", "1939"), 0);
    const double hmax = json_number(g_out, "halvings_max");
    print_message("seed 1939: %g ticks halved, at most %g halvings\n",
                  json_number(g_out, "halved_ticks"), hmax);
    assert_true(json_number(g_out, "halved_ticks") > 0.0);
    assert_true(hmax > 0.0 && hmax <= (double)CM_FLOW_TICK_HALVINGS);
    assert_true(json_number(g_out, "non_finite") == 0.0);
}

/* The firmware's mesh (config.h CM_FLOW_DEFAULT_NX, NY) as --set words. */
#define FW_STR2(x) #x
#define FW_STR(x) FW_STR2(x)
#define FW_NX "nx=" FW_STR(CM_FLOW_DEFAULT_NX)
#define FW_NY "ny=" FW_STR(CM_FLOW_DEFAULT_NY)

/* Stress scene `seed` is ok at the defaults on the firmware's mesh (whose
 * tick these paths are for); its words run through `crusher run` on that
 * mesh with the --set words w1 and w2 (NULL: none) added give this many
 * degraded ticks. */
static double stress_seed_degraded(const char *seed, const char *w1,
                                   const char *w2)
{
    static char words[2048];
    const char *args[MAX_ARGS];
    int n = 0;
    assert_int_equal(RUN("stress", "--scene-seed", seed, "--set", FW_NX,
                         "--set", FW_NY),
                     0);
    assert_non_null(strstr(g_out, "\"class\":\"ok\""));
    assert_int_equal(json_field(g_out, "set", words, sizeof words), 0);
    size_t len = strlen(words);
    assert_true(len >= 2 && words[0] == '"' && words[len - 1] == '"');
    words[len - 1] = '\0'; /* the JSON string's quotes */
    args[n++] = "run";
    args[n++] = "--json";
    for (char *w = strtok(words + 1, " "); w != NULL && n < MAX_ARGS - 8;
         w = strtok(NULL, " ")) {
        args[n++] = "--set";
        args[n++] = w;
    }
    args[n++] = "--set";
    args[n++] = FW_NX;
    args[n++] = "--set";
    args[n++] = FW_NY;
    args[n++] = "--set";
    args[n++] = w1;
    if (w2 != NULL) {
        args[n++] = "--set";
        args[n++] = w2;
    }
    assert_true(n <= MAX_ARGS);
    assert_int_equal(run(n, args), 0);
    const double deg = json_number(g_out, "degraded");
    print_message("seed %s with %s %s: %g degraded ticks\n", seed, w1,
                  w2 != NULL ? w2 : "", deg);
    return deg;
}

/* Typical scene 206 (h_out 0.16, p_low - p_step = 0.054): its outlet is
 * barely compressed, and Q_out grows by up to 1.9 times between samples
 * of the down-stroke.  From the last state (predictor 0) three iterations
 * fall short in some ticks; the throughput trend (predictor 2, the
 * default; docs/flow2d.md "Warm solves") starts near enough that every
 * tick is ok.  Without the rescue iteration, which alone also saves it. */
static void test_stress_trend_predictor(void **state)
{
    (void)state;
    assert_true(stress_seed_degraded("206", "predictor=0", "rescue_iters=0") > 0.0);
}

/* Typical scene 676 (R 1.6, alpha 8.2 deg): one tick of its up-stroke
 * ends above tick_tol after three iterations; the rescue iteration (the
 * default, docs/flow2d.md "Rescue") takes it within, so the scene is ok. */
static void test_stress_rescue(void **state)
{
    (void)state;
    assert_true(stress_seed_degraded("676", "rescue_iters=0", NULL) > 0.0);
}

static void test_stress_summary(void **state)
{
    char path[600], svg[600], text[4096];
    (void)state;
    path_in_dir(path, sizeof path, "scenes.jsonl");
    path_in_dir(svg, sizeof svg, "stress.svg");
    write_text(path,
               "{\"seed\":0,\"family\":\"typical\",\"class\":\"ok\",\"ticks\":"
               "20,\"degraded\":0,\"theta_deg\":60,\"ph_low\":0.5,"
               "\"ph_high\":0.7,\"max_mean_speed\":0.25}\n"
               "{\"seed\":2,\"family\":\"typical\",\"class\":\"degraded\","
               "\"ticks\":20,\"degraded\":3,\"longest_degraded_run\":2}\n"
               "{\"seed\":1,\"family\":\"edges\",\"class\":\"refused_init\","
               "\"reason\":\"dt\"}\n"
               "{\"seed\":3,\"family\":\"edges\",\"class\":\"crashed\","
               "\"exit\":139}\n");
    assert_int_equal(RUN("stress", "--summary", path, "--svg", svg), 0);
    assert_non_null(strstr(g_out, "| ok | "));
    assert_non_null(strstr(g_out, "| 1 (50.0 %) | 0 (0.0 %) | 1 (25.0 %) |"));
    assert_non_null(strstr(g_out, "| dt | 0 | 1 |"));
    assert_non_null(strstr(g_out, "| crashed |"));
    assert_non_null(strstr(g_out, "degraded 3 (7.50 %)"));
    assert_non_null(strstr(g_out, "Largest published mean speed: 0.25 (seed 0)."));
    slurp(svg, text, sizeof text);
    assert_true(strncmp(text, "<?xml", 5) == 0);
    write_text(path, "not json\n");
    assert_int_equal(RUN("stress", "--summary", path), CT_EXIT_USAGE);
}

static void test_soak_short(void **state)
{
    char svg[600], text[4096];
    int rc = 0;
    (void)state;
    path_in_dir(svg, sizeof svg, "soak.svg");
    rc = RUN("soak", SMALL, "--ticks", "400", "--settle", "2", "--json",
             "--svg", svg);
    assert_true(rc == 0 || rc == CT_EXIT_FAIL);
    assert_int_equal(count_char(g_out, '\n'), 1);
    assert_double_near(json_number(g_out, "ticks"), 400.0, 0.0);
    assert_double_near(json_number(g_out, "strokes"), 20.0, 0.0);
    assert_double_near(json_number(g_out, "non_finite"), 0.0, 0.0);
    assert_double_near(json_number(g_out, "out_of_bounds"), 0.0, 0.0);
    assert_double_near(json_number(g_out, "rejected"), 0.0, 0.0);
    assert_true(json_number(g_out, "drift_Q_out") >= 0.0);
    assert_non_null(strstr(g_out, rc == 0 ? "\"result\":\"pass\""
                                          : "\"result\":\"fail\""));
    assert_non_null(strstr(g_err, "soak: 400 ticks (20 strokes of 20 ticks)"));
    slurp(svg, text, sizeof text);
    assert_true(strncmp(text, "<?xml", 5) == 0);
    /* a loose tolerance passes the same run */
    assert_int_equal(RUN("soak", SMALL, "--ticks", "800", "--settle", "2",
                         "--tol", "1"),
                     0);
    assert_int_equal(RUN("soak", "--ticks", "0"), CT_EXIT_USAGE);
    assert_int_equal(RUN("soak", "--tol", "-1"), CT_EXIT_USAGE);
}

/* Each fault is flagged by the guard, no guarded tick is corrupt, the raw
 * runs refuse the NaNs and skip the dropout. */
static void test_faults_short(void **state)
{
    static const char *const faults[] = {"dropout", "repeat", "stuck",
                                         "spike",   "nan",    "step"};
    char line[512], svg[600];
    (void)state;
    path_in_dir(svg, sizeof svg, "faults.svg");
    assert_int_equal(RUN("faults", SMALL, "--settle", "2", "--after", "3",
                         "--json", "--svg", svg),
                     0);
    assert_int_equal(count_char(g_out, '\n'), 12);
    assert_int_equal(count_lines_with(g_out, "\"mode\":\"guarded\""), 6);
    assert_non_null(strstr(g_err, "clean stroke through the guard: flags "
                                  "none"));
    for (size_t i = 0; i < sizeof faults / sizeof faults[0]; i++) {
        char pat[64];
        const char *p = NULL;
        (void)snprintf(pat, sizeof pat, "{\"fault\":\"%s\",\"mode\":"
                                        "\"guarded\"", faults[i]);
        p = strstr(g_out, pat);
        assert_non_null(p);
        (void)snprintf(line, sizeof line, "%.*s", (int)strcspn(p, "\n"), p);
        assert_true(json_number(line, "flags") > 0.0);
        assert_true(json_number(line, "first_flag") >= 0.0);
        assert_double_near(json_number(line, "corrupt"), 0.0, 0.0);
        assert_double_near(json_number(line, "refused"), 0.0, 0.0);
    }
    assert_non_null(strstr(g_out, "{\"fault\":\"nan\",\"mode\":\"raw\","));
    {
        const char *p = strstr(g_out, "{\"fault\":\"nan\",\"mode\":\"raw\"");
        (void)snprintf(line, sizeof line, "%.*s", (int)strcspn(p, "\n"), p);
        assert_double_near(json_number(line, "refused"), 10.0, 0.0);
        p = strstr(g_out, "{\"fault\":\"dropout\",\"mode\":\"raw\"");
        (void)snprintf(line, sizeof line, "%.*s", (int)strcspn(p, "\n"), p);
        assert_double_near(json_number(line, "skipped"), 10.0, 0.0);
    }
    assert_true(file_exists(svg));
    assert_int_equal(RUN("faults", "--after", "0"), CT_EXIT_USAGE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_stress_scene_seed),
        cmocka_unit_test(test_stress_scene_set),
        cmocka_unit_test(test_stress_cases),
        cmocka_unit_test(test_stress_no_absurd_speed),
        cmocka_unit_test(test_stress_tension_speed),
        cmocka_unit_test(test_stress_halving_budget),
        cmocka_unit_test(test_stress_trend_predictor),
        cmocka_unit_test(test_stress_rescue),
        cmocka_unit_test(test_stress_summary),
        cmocka_unit_test(test_soak_short),
        cmocka_unit_test(test_faults_short),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
