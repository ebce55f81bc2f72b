/* test_cli_2d.c - the 2D commands of the crusher CLI: steady, run, sweep.
 *
 * Each command is run through ct_main with captured stdout / stderr and
 * checked against something it does not compute itself: the library
 * called directly with parameters built here, closed forms (the channel
 * shape eq. 22, the stroke eq. 25c), means recomputed from the per-tick
 * CSV, and equivalences between commands (a sweep with the switch at
 * t = 0 is a run with the swept value).  Small meshes and short times
 * keep the program fast. */
#include "runner.h"
#include "svg.h"

#define CLI_HARNESS_NAME "test_cli_2d"
#include "cli_harness.h"

static char g_text[OUT_MAX];

/* A small, fast scene for run and sweep: 8 x 2 mesh, t in [0, 1]. */
#define SMALL "--set", "nx=8", "--set", "ny=2", "--set", "t_end=1"

/* The fields in this order, then "status" with one of the words. */
static void check_json_line(const char *line, const char *const *fields,
                            int n, const char *const *words)
{
    const char *p = line + 1;
    char status[32];
    int ok = 0;
    assert_int_equal(line[0], '{');
    assert_int_equal(count_char(line, '\n'), 1);
    assert_string_equal(line + strlen(line) - 2, "}\n");
    assert_int_equal(count_char(line, ':'), n);
    for (int i = 0; i < n; i++) {
        char pat[64];
        (void)snprintf(pat, sizeof pat, "\"%s\":", fields[i]);
        if (strncmp(p, pat, strlen(pat)) != 0) {
            print_error("field %d: expected %s in %s\n", i, pat, line);
            fail();
        }
        p += strlen(pat) + strcspn(p + strlen(pat), ",}") + 1;
    }
    assert_int_equal(json_field(line, "status", status, sizeof status), 0);
    for (int i = 0; words[i]; i++)
        ok |= strcmp(status, words[i]) == 0;
    assert_true(ok);
}

static const char *const k_steady_fields[] = {
    "Q_in",   "Q_out",        "Q_wall",   "mean_speed", "outlet_mean_speed",
    "p_min",  "p_min_far",    "tension",  "p_mean",     "newton_iters",
    "residual", "cont_lift",  "cont_stages", "status",
    /* the estimate (the default; --no-estimate drops these four) */
    "Q_out_half", "Q_out_extrap", "mean_speed_extrap", "Q_out_err_est"};
static const char *const k_steady_words[] = {
    "\"converged\"", "\"max_iters\"", "\"diverged\"", NULL};
static const char *const k_run_fields[] = {
    "M2_lambda_out",        "M2_lambda_out_consistency", "M2_lambda_out_flux",
    "M2_mean_speed",        "M2_speed_consistency",      "M2_Q_out",
    "ticks",                "rejected",                  "degraded",
    "tension",              "not_ok_flow",               "halved_ticks",
    "halvings_max",         "tick",                      "reduced_ticks",
    "fallback_ticks",       "outside_envelope_ticks",    "lambda_tainted_ticks",
    "substeps_max",         "clipped_ticks",             "status"};
#define N_RUN_FIELDS ((int)(sizeof k_run_fields / sizeof k_run_fields[0]))
static const char *const k_run_words[] = {"\"ok\"", "\"degraded\"",
                                          "\"rejected\"", NULL};

/* ---- the library, called directly --------------------------------------- */
static cm_flow g_flow; /* ~32 MB at host capacity */

static double rad(double d) { return d * 3.14159265358979323846 / 180.0; }

/* Reference-scene solver parameters written out from docs/model.md (table 3
 * and the values the paper leaves out), not from the CLI. */
static void reference_flow(cm_flow_params *p, int nx, int ny)
{
    cm_flow_default_params(p); /* bubbles, tolerances, iteration counts */
    p->theta = (real_t)rad(65.0);
    p->rheo.zeta_s = (real_t)tan(rad(8.0));
    p->rheo.zeta_2 = (real_t)tan(rad(75.0));
    p->rheo.I0 = (real_t)10.0;
    p->rheo.kappa = (real_t)0.7;
    p->rheo.eps = (real_t)1.0;
    p->slip_base.zeta_w = (real_t)tan(rad(25.0));
    p->slip_base.tau_omega = (real_t)1e-4;
    p->slip_base.u_omega = (real_t)0.1;
    p->slip_top = p->slip_base;
    p->channel.L = (real_t)3.0;
    p->channel.h_out = (real_t)0.1;
    p->channel.tan_alpha = (real_t)0.0;
    p->channel.tan_beta = (real_t)0.0;
    p->p_step = (real_t)0.4;
    p->nx = nx;
    p->ny = ny;
}

static void solve_direct(const cm_flow_params *p, double ph,
                         cm_flow_info *info)
{
    assert_int_equal(cm_flow_init(&g_flow, p, (real_t)ph, NULL, info), CM_OK);
}

/* ---- steady ----------------------------------------------------------------- */
static void test_steady_json(void **state)
{
    double qin, qout, qwall;
    (void)state;
    assert_int_equal(RUN("steady", "--json"), 0);
    check_json_line(g_out, k_steady_fields, 18, k_steady_words);
    qin = json_number(g_out, "Q_in");
    qout = json_number(g_out, "Q_out");
    qwall = json_number(g_out, "Q_wall");
    assert_true(qin > 0.0 && qout > 0.0);
    assert_rel_near(qout + qwall, qin, TOL(1e-9, 1e-5), 0.0);
    assert_true(json_number(g_out, "newton_iters") >= 1.0);
    assert_true(json_number(g_out, "mean_speed") > 0.0);
    /* the default estimate: 2 Q_out - Q_out_half (Richardson, order 1) */
    assert_rel_near(json_number(g_out, "Q_out_extrap"),
                    2.0 * qout - json_number(g_out, "Q_out_half"), 1e-9, 0.0);
    assert_string_equal(g_err, "");
    /* --no-estimate: the mesh's solve alone, the same Q_out */
    assert_int_equal(RUN("steady", "--json", "--no-estimate"), 0);
    check_json_line(g_out, k_steady_fields, 14, k_steady_words);
    assert_true(json_number(g_out, "Q_out") == qout);
    assert_int_equal(RUN("steady", "--json", "--estimate", "--no-estimate"),
                     CT_EXIT_USAGE);
    assert_string_equal(g_out, "");
}

/* The CLI defaults are the reference scene at p_h = 1.2, lambda = h_out,
 * with the host's mesh (CM_HOST_DEFAULT_NX, NY) and the Newton defaults. */
static void test_steady_defaults_are_reference(void **state)
{
    cm_flow_params p;
    cm_flow_info in;
    (void)state;
    reference_flow(&p, CM_HOST_DEFAULT_NX, CM_HOST_DEFAULT_NY);
    solve_direct(&p, 1.2, &in);
    assert_int_equal(RUN("steady", "--json"), 0);
    assert_rel_near(json_number(g_out, "Q_out"), in.Q_out, TOL(1e-8, 1e-4),
                    0.0);
    assert_rel_near(json_number(g_out, "mean_speed"), in.mean_speed,
                    TOL(1e-8, 1e-4), 0.0);
    assert_rel_near(json_number(g_out, "p_mean"), in.p_mean, TOL(1e-8, 1e-4),
                    0.0);
    /* the default estimate's half mesh is the same solve on nx/2 x ny/2 */
    reference_flow(&p, CM_HOST_DEFAULT_NX / 2, CM_HOST_DEFAULT_NY / 2);
    solve_direct(&p, 1.2, &in);
    assert_rel_near(json_number(g_out, "Q_out_half"), in.Q_out,
                    TOL(1e-8, 1e-4), 0.0);
}

/* Per-wall keys win over phi_w_deg (also when phi_w_deg comes later on
 * the command line), lambda follows h_out, and the other keys reach the
 * solver. */
static void test_steady_keys_reach_solver(void **state)
{
    cm_flow_params p;
    cm_flow_info in;
    char scene[600];
    (void)state;
    reference_flow(&p, 8, 2);
    p.slip_base.zeta_w = (real_t)tan(rad(10.0));
    p.slip_top.zeta_w = (real_t)tan(rad(40.0));
    p.channel.h_out = (real_t)0.2;
    p.p_step = (real_t)0.3;
    p.theta = (real_t)rad(60.0);
    solve_direct(&p, 0.9, &in);
    path_in_dir(scene, sizeof scene, "walls.ini");
    write_text(scene, "phi_w_top_deg = 40\ntheta_deg = 60\n");
    assert_int_equal(RUN("steady", scene, "--json", "--set", "nx=8", "--set",
                         "ny=2", "--set", "phi_w_deg=10", "--set",
                         "h_out=0.2", "--set", "p_step=0.3", "--set",
                         "ph=0.9"),
                     0);
    assert_rel_near(json_number(g_out, "Q_out"), in.Q_out, TOL(1e-8, 1e-4),
                    0.0);
    assert_rel_near(json_number(g_out, "p_min"), in.p_min, TOL(1e-8, 1e-4),
                    0.0);
    /* without the per-wall key both walls take phi_w_deg: different flow */
    assert_int_equal(RUN("steady", "--json", "--set", "nx=8", "--set", "ny=2",
                         "--set", "phi_w_deg=10", "--set", "h_out=0.2",
                         "--set", "p_step=0.3", "--set", "ph=0.9", "--set",
                         "theta_deg=60"),
                     0);
    assert_true(fabs(json_number(g_out, "Q_out") - (double)in.Q_out) >
                1e-3 * (double)in.Q_out);
}

/* Exit 2, one error line naming the key, no output file. */
static void expect_steady_rejected(const char *kv, const char *key)
{
    char svg[600], vtk[600];
    int rc = 0;
    path_in_dir(svg, sizeof svg, "bad.svg");
    path_in_dir(vtk, sizeof vtk, "bad.vtk");
    rc = RUN("steady", "--svg", svg, "--vtk", vtk, "--set", kv);
    if (rc != CT_EXIT_USAGE || count_char(g_err, '\n') != 1 ||
        !strstr(g_err, key) || g_out[0] != '\0' || file_exists(svg) ||
        file_exists(vtk)) {
        print_error("--set '%s': rc %d, stderr '%s', stdout '%s'\n", kv, rc,
                    g_err, g_out);
        fail();
    }
}

static void test_steady_bad_input(void **state)
{
    char kv[64];
    (void)state;
    expect_steady_rejected("bogus=1", "'bogus'");
    expect_steady_rejected("nx=0", "'nx'");
    (void)snprintf(kv, sizeof kv, "ny=%d", CM_MAX_NY + 1);
    expect_steady_rejected(kv, "'ny'");
    expect_steady_rejected("eps=0", "'eps'");
    expect_steady_rejected("h_out=1.5", "'h_out'");
    expect_steady_rejected("alpha_deg=90", "'alpha_deg'");
    expect_steady_rejected("newton_iters=0", "'newton_iters'");
    expect_steady_rejected("continuation_steps=-1", "'continuation_steps'");
    expect_steady_rejected("phi_w_top_deg=95", "'phi_w_top_deg'");
    expect_steady_rejected("L=abc", "'L'");
    expect_steady_rejected("phi_2_deg=5", "'phi_2_deg'");
}

/* Scene file errors carry file:line; nothing is written. */
static void test_scene_file_errors(void **state)
{
    char scene[600], svg[600], where[700];
    (void)state;
    path_in_dir(scene, sizeof scene, "bad.ini");
    path_in_dir(svg, sizeof svg, "scene.svg");
    write_text(scene, "# scene\ntheta_deg = 65\nnx = 8x\n");
    assert_int_equal(RUN("steady", scene, "--svg", svg), CT_EXIT_USAGE);
    (void)snprintf(where, sizeof where, "%s:3:", scene);
    assert_non_null(strstr(g_err, where));
    assert_non_null(strstr(g_err, "'nx'"));
    write_text(scene, "nx = 8\n\n# c\n\nwhatever = 1\n");
    assert_int_equal(RUN("steady", scene, "--svg", svg), CT_EXIT_USAGE);
    (void)snprintf(where, sizeof where, "%s:5:", scene);
    assert_non_null(strstr(g_err, where));
    write_text(scene, "nx = 8\nno equals sign\n");
    assert_int_equal(RUN("run", scene), CT_EXIT_USAGE);
    (void)snprintf(where, sizeof where, "%s:2:", scene);
    assert_non_null(strstr(g_err, where));
    assert_int_equal(RUN("steady", "/nonexistent/scene.ini"), CT_EXIT_USAGE);
    assert_false(file_exists(svg));
}

/* ---- VTK ------------------------------------------------------------------ */
/* Next line of text starting at *p (advanced past it). */
static const char *next_line(const char **p, char *buf, size_t size)
{
    size_t n = strcspn(*p, "\n");
    if (n >= size)
        n = size - 1;
    memcpy(buf, *p, n);
    buf[n] = '\0';
    *p += n + ((*p)[n] == '\n');
    return buf;
}

/* Channel shape eq. (22) with zero end slopes: the cubic Hermite blend. */
static double h_closed(double x, double L, double hout)
{
    double s = x / L;
    return hout + (1.0 - hout) * s * s * (3.0 - 2.0 * s);
}

/* Exactly n blank-separated numbers on the line; the count parsed. */
static int parse_nums(const char *s, double *v, int n)
{
    int k = 0;
    for (; k < n; k++) {
        char *end = NULL;
        v[k] = strtod(s, &end);
        if (end == s)
            break;
        s = end;
    }
    return *s == '\0' ? k : -1;
}

static void read_points(const char **p, int n, double *x, double *y)
{
    char line[256];
    for (int k = 0; k < n; k++) {
        double v[3] = {0.0, 0.0, 1.0};
        assert_int_equal(parse_nums(next_line(p, line, sizeof line), v, 3), 3);
        x[k] = v[0];
        y[k] = v[1];
        assert_double_near(v[2], 0.0, 0.0);
    }
}

static void expect_line(const char **p, const char *want)
{
    char line[256];
    assert_string_equal(next_line(p, line, sizeof line), want);
}

static void read_scalars(const char **p, const char *name, int n, double *v)
{
    char head[128], line[256];
    (void)snprintf(head, sizeof head, "SCALARS %s double 1", name);
    expect_line(p, head);
    expect_line(p, "LOOKUP_TABLE default");
    for (int k = 0; k < n; k++)
        assert_int_equal(parse_nums(next_line(p, line, sizeof line), &v[k], 1),
                         1);
}

static void test_vtk_file(void **state)
{
    enum { NX = 6, NY = 3, N = (NX + 1) * (NY + 1) };
    static double x[N], y[N], u[N], v[N], p[N], sp[N], lam[N];
    cm_flow_params prm;
    cm_flow_info in;
    char vtk[600], line[256], dims[64];
    const char *c = g_text;
    (void)state;
    path_in_dir(vtk, sizeof vtk, "f.vtk");
    assert_int_equal(RUN("steady", "--set", "nx=6", "--set", "ny=3", "--vtk",
                         vtk, "--json"),
                     0);
    slurp(vtk, g_text, sizeof g_text);
    expect_line(&c, "# vtk DataFile Version 3.0");
    (void)next_line(&c, line, sizeof line); /* title */
    expect_line(&c, "ASCII");
    expect_line(&c, "DATASET STRUCTURED_GRID");
    (void)snprintf(dims, sizeof dims, "DIMENSIONS %d %d 1", NX + 1, NY + 1);
    expect_line(&c, dims);
    (void)snprintf(dims, sizeof dims, "POINTS %d double", N);
    expect_line(&c, dims);
    read_points(&c, N, x, y);
    (void)snprintf(dims, sizeof dims, "POINT_DATA %d", N);
    expect_line(&c, dims);
    expect_line(&c, "VECTORS u double");
    for (int k = 0; k < N; k++) {
        double w[3] = {0.0, 0.0, 1.0};
        assert_int_equal(parse_nums(next_line(&c, line, sizeof line), w, 3), 3);
        u[k] = w[0];
        v[k] = w[1];
        assert_double_near(w[2], 0.0, 0.0);
    }
    read_scalars(&c, "p", N, p);
    read_scalars(&c, "speed", N, sp);
    read_scalars(&c, "lambda", N, lam);
    assert_int_equal(*c, '\0');
    /* geometry (VTK order: i fastest), fields against a direct solve */
    reference_flow(&prm, NX, NY);
    solve_direct(&prm, 1.2, &in);
    for (int j = 0; j <= NY; j++) {
        for (int i = 0; i <= NX; i++) {
            int q = i + (NX + 1) * j, k = i * (NY + 1) + j;
            real_t nx = 0, ny = 0, nu = 0, nv = 0, np = 0;
            cm_flow_node(&g_flow, k, &nx, &ny, &nu, &nv, &np);
            /* graded columns (tested in test_flow2d); rows at
             * eta_j = (1-w) j/ny + w (1 - cos(pi j/ny))/2 of the
             * closed-form gap, w the default wall grading */
            double s = (double)j / NY, w = (double)CM_FLOW_DEFAULT_WALL_GRADING;
            double eta = (1.0 - w) * s + w * 0.5 * (1.0 - cos(3.14159265358979323846 * s));
            assert_double_near(x[q], nx, 1e-9);
            assert_double_near(y[q], h_closed(x[q], 3.0, 0.1) * eta,
                               TOL(1e-8, 1e-6));
            assert_rel_near(u[q], nu, TOL(1e-8, 1e-4), 1e-6);
            assert_rel_near(v[q], nv, TOL(1e-8, 1e-4), 1e-6);
            assert_rel_near(p[q], np, TOL(1e-8, 1e-4), 1e-6);
            assert_rel_near(sp[q], sqrt(u[q] * u[q] + v[q] * v[q]), 1e-8,
                            1e-9);
            assert_double_near(lam[q], 0.1, TOL(1e-12, 1e-7));
        }
    }
}

static void expect_svg_file(const char *path)
{
    slurp(path, g_text, sizeof g_text);
    assert_true(strncmp(g_text, "<?xml", 5) == 0);
    assert_non_null(strstr(g_text, "</svg>\n"));
    assert_null(strstr(g_text, "nan"));
    assert_null(strstr(g_text, "inf"));
}

static void test_steady_svg(void **state)
{
    char svg[600];
    (void)state;
    path_in_dir(svg, sizeof svg, "field.svg");
    assert_int_equal(RUN("steady", "--svg", svg), 0);
    assert_non_null(strstr(g_out, "Newton: converged"));
    expect_svg_file(svg);
    assert_non_null(strstr(g_text, "<polygon")); /* colour cells, arrows */
    assert_non_null(strstr(g_text, "|u|"));      /* the colour bar      */
}

/* Small steps get enough digits to tell ticks apart (svg.c). */
static void test_tick_label_digits(void **state)
{
    double lo = 0.0083238, hi = 0.0083349;
    ct_ticks t;
    char a[48], b[48];
    (void)state;
    ct_ticks_make(&lo, &hi, 0, &t);
    assert_true(t.n >= 3);
    for (int i = 0; i + 1 < t.n; i++) {
        ct_tick_label_plain(&t, t.v[i], a, sizeof a);
        ct_tick_label_plain(&t, t.v[i + 1], b, sizeof b);
        assert_true(strcmp(a, b) != 0);
        assert_double_near(strtod(a, NULL), t.v[i], 0.01 * t.step);
    }
}

/* ---- run ---------------------------------------------------------------------- */
static void test_run_json_short(void **state)
{
    (void)state;
    assert_int_equal(RUN("run", SMALL, "--json"), 0);
    check_json_line(g_out, k_run_fields, N_RUN_FIELDS, k_run_words);
    assert_double_near(json_number(g_out, "ticks"), 20.0, 0.0); /* 1/0.05 */
    assert_double_near(json_number(g_out, "rejected"), 0.0, 0.0);
    assert_non_null(strstr(g_out, "\"status\":\"ok\""));
    /* the window [59, 75] is not reached: M_2 fields are null */
    assert_non_null(strstr(g_out, "\"M2_Q_out\":null"));
    /* one stroke (20 ticks at R = 1) reported on stderr */
    assert_non_null(strstr(g_err, "stroke    1  t     1.00"));
    assert_int_equal(RUN("run", SMALL, "--set", "dt=0.1", "--json"), 0);
    assert_double_near(json_number(g_out, "ticks"), 10.0, 0.0);
}

/* run --estimate: the companion on the half mesh is the same run as an
 * independent `crusher run` there (the same samples, to the bit), and
 * Q_out_err_est = 100 (M2_Q_out - M2_Q_out_half) / M2_Q_out, and the
 * _extrap fields are 2 M2 - M2_half of the two runs (M(|u|) scaled by
 * Q_out's).  On the
 * issue's sloped scene the shipped flow is low (docs/reference.md), and
 * the estimate says so: the half mesh is lower still. */
static void test_run_estimate(void **state)
{
    (void)state;
#define SLOPED_RUN                                                          \
    "--set", "theta_deg=60.8", "--set", "h_out=0.285", "--set",             \
        "alpha_deg=3.8", "--set", "beta_deg=5.6", "--set", "eps=0.36",      \
        "--set", "ph_low=0.56", "--set", "ph_high=0.7", "--set", "t_end=1", \
        "--set", "avg_from=0.5", "--set", "avg_to=1"
    assert_int_equal(RUN("run", SLOPED_RUN, "--set", "nx=12", "--set",
                         "ny=8", "--estimate", "--json"),
                     0);
    const double q = json_number(g_out, "M2_Q_out");
    const double qh = json_number(g_out, "M2_Q_out_half");
    const double est = json_number(g_out, "Q_out_err_est");
    const double qx = json_number(g_out, "M2_Q_out_extrap");
    const double ux = json_number(g_out, "M2_mean_speed_extrap");
    const double u = json_number(g_out, "M2_mean_speed");
    const double lx = json_number(g_out, "M2_lambda_out_flux_extrap");
    const double l = json_number(g_out, "M2_lambda_out_flux");
    assert_int_equal(RUN("run", SLOPED_RUN, "--set", "nx=6", "--set", "ny=4",
                         "--json"),
                     0);
    const double q6 = json_number(g_out, "M2_Q_out");
    /* the extrapolations, 2 M2 - M2_half of the run alone on the half mesh
     * (M(|u|): Q_out's relative step) */
    assert_double_near(lx, 2.0 * l - json_number(g_out, "M2_lambda_out_flux"),
                       1e-9 * l);
    assert_double_near(qx, 2.0 * q - q6, 1e-9 * q);
    assert_double_near(ux, u * (2.0 * q - q6) / q, 1e-9 * u);
    print_message("  M2 Q_out 12 x 8 %.7g, half %.7g (run alone %.7g), "
                  "estimate %+.2f %%\n", q, qh, q6, est);
    assert_double_near(qh, q6, 0.0);
    assert_double_near(est, 100.0 * (q - qh) / q, 1e-6); /* 10 digits */
    assert_true(est > 0.0);
    /* without --estimate the fields are absent */
    assert_null(strstr(g_out, "Q_out_err_est"));
#undef SLOPED_RUN
}

/* Column c (0-based) of a CSV row. */
static double csv_col(const char *row, int c)
{
    const char *p = row;
    for (int i = 0; i < c; i++) {
        p = strchr(p, ',');
        assert_non_null(p);
        p++;
    }
    return strtod(p, NULL);
}

/* Stroke samples follow eq. (25c) at t = k dt, one CSV row per tick, and
 * the M_2 fields are the time means of the per-tick outputs over the
 * window (recomputed here from the CSV). */
static void test_run_csv_and_means(void **state)
{
    static const int cols[6] = {7, 8, 9, 11, 12, 13}; /* hal_host_csv_row */
    static const char *const m2[6] = {
        "M2_Q_out",      "M2_mean_speed",            "M2_speed_consistency",
        "M2_lambda_out", "M2_lambda_out_consistency", "M2_lambda_out_flux"};
    double sum[6] = {0}, lo = 0.7, hi = 1.3, R = 1.5;
    char csv[600], line[4096];
    const char *c = g_text;
    int rows = 0, inwin = 0;
    (void)state;
    path_in_dir(csv, sizeof csv, "run.csv");
    assert_int_equal(RUN("run", SMALL, "--set", "avg_from=0.5", "--set",
                         "avg_to=1", "--set", "ph_high=1.3", "--set",
                         "R=1.5", "--csv", csv, "--json"),
                     0);
    slurp(csv, g_text, sizeof g_text);
    assert_true(strncmp(next_line(&c, line, sizeof line), "tick,t,ph,", 10) ==
                0);
    while (*c) {
        double t = 0.0, ph = 0.0;
        (void)next_line(&c, line, sizeof line);
        rows++;
        t = 0.05 * rows;
        assert_double_near(csv_col(line, 1), t, TOL(1e-9, 1e-5));
        ph = lo + (hi - lo) * (1.0 + sin(2.0 * 3.14159265358979323846 * R * t -
                                          0.5 * 3.14159265358979323846));
        assert_double_near(csv_col(line, 2), ph, TOL(1e-9, 1e-5));
        assert_double_near(csv_col(line, 3), 0.0, 0.0); /* status ok */
        if (t >= 0.5 - 1e-9 && t <= 1.0 + 1e-9) {
            inwin++;
            for (int k = 0; k < 6; k++)
                sum[k] += csv_col(line, cols[k]);
        }
    }
    assert_int_equal(rows, 20);
    assert_int_equal(inwin, 11);
    for (int k = 0; k < 6; k++)
        assert_rel_near(json_number(g_out, m2[k]), sum[k] / inwin,
                        TOL(1e-8, 1e-5), 1e-12);
}

/* A feed grading: the JSON's M2_P10/P50/P80 are the window means of the
 * CSV's per-tick P-values (model units) times the gap in mm, the
 * reduction ratio the mean of F80/P80; without a feed there are none; a
 * bad table is refused naming its key (docs/grading.md). */
static void test_run_feed_grading(void **state)
{
    static const char *const m2[4] = {"M2_P10", "M2_P50", "M2_P80",
                                      "M2_reduction_ratio"};
    double sum[4] = {0};
    char csv[600], line[8192];
    const char *c = g_text;
    int inwin = 0;
    (void)state;
    path_in_dir(csv, sizeof csv, "feed.csv");
    assert_int_equal(RUN("run", SMALL, "--set", "avg_from=0.5", "--set",
                         "avg_to=1", "--set", "feed=rosin_rammler", "--set",
                         "gap_mm=150", "--csv", csv, "--json"),
                     0);
    slurp(csv, g_text, sizeof g_text);
    assert_non_null(strstr(next_line(&c, line, sizeof line),
                           ",tension,tick_kind,q_err_est,outside_envelope,lambda_tainted,P10,P50,P80,F80,reduction_ratio,sieve0,"));
    for (int rows = 1; *c; rows++) {
        (void)next_line(&c, line, sizeof line);
        double t = 0.05 * rows, prev = -1.0;
        for (int i = 0; i < CM_GRADING_NSIEVE; i++) { /* monotone curve */
            double v = csv_col(line, 40 + CM_GRADING_NSIEVE + i);
            assert_true(v >= prev);
            prev = v;
        }
        if (t >= 0.5 - 1e-9 && t <= 1.0 + 1e-9) {
            inwin++;
            for (int k = 0; k < 4; k++)
                sum[k] += csv_col(line, 35 + (k < 3 ? k : 4));
        }
    }
    assert_int_equal(inwin, 11);
    assert_int_equal((int)json_number(g_out, "grading_classes"), 8);
    for (int k = 0; k < 4; k++)
        assert_rel_near(json_number(g_out, m2[k]),
                        (k < 3 ? 150.0 : 1.0) * sum[k] / inwin,
                        TOL(1e-8, 1e-5), 1e-12);
    assert_true(json_number(g_out, "M2_P80") < json_number(g_out, "F80"));
    char dir[600], svg[700];
    path_in_dir(dir, sizeof dir, "feedsvg");
    (void)snprintf(svg, sizeof svg, "%s/grading_curves.svg", dir);
    assert_int_equal(RUN("run", SMALL, "--set", "feed=ggs", "--set",
                         "breakage=t10", "--set", "avg_from=0.5", "--svg",
                         dir),
                     0);
    slurp(svg, g_text, sizeof g_text);
    assert_non_null(strstr(g_text, "<svg"));
    assert_non_null(strstr(g_text, "product at the outlet"));
    assert_non_null(strstr(g_out, "M_2 product grading (8 classes, t10"));
    assert_int_equal(RUN("run", SMALL, "--json"), 0);
    assert_null(strstr(g_out, "M2_P80"));
    assert_int_equal(RUN("run", SMALL, "--set", "feed=table", "--set",
                         "feed_sieves=0.01,0.02,0.04", "--set",
                         "feed_passing=10,5,100"),
                     CT_EXIT_USAGE);
    assert_non_null(strstr(g_err, "'feed_passing'"));
    assert_int_equal(count_char(g_err, '\n'), 1);
    assert_int_equal(RUN("run", SMALL, "--set", "feed_sieves=0.01,x"),
                     CT_EXIT_USAGE);
    assert_non_null(strstr(g_err, "'feed_sieves'"));
}

/* The defaults are the reference scene: the same run with the table-3
 * values written out here gives the same JSON; so does the repository's
 * docs/scenes/reference.ini when the test can find it. */
static void test_run_defaults_are_reference(void **state)
{
    static char plain[4096];
    static const char *const cand[] = {"docs/scenes/reference.ini",
                                       "../docs/scenes/reference.ini",
                                       "../../docs/scenes/reference.ini",
                                       "../../../docs/scenes/reference.ini"};
    char scene[600];
    (void)state;
    path_in_dir(scene, sizeof scene, "table3.ini");
    write_text(scene,
               "theta_deg = 65\nphi_s_deg = 8\nphi_2_deg = 75\nphi_w_deg = 25\n"
               "eps = 1\nI0 = 10\nkappa = 0.7\ntau_omega = 1e-4\n"
               "u_omega = 0.1\nL = 3\nh_out = 0.1\nalpha_deg = 0\n"
               "beta_deg = 0\np_step = 0.4\nph_low = 0.7\nph_high = 1.2\n"
               "R = 1\ndelta = 4.5\nT_c = 7\nupsilon = 10\n"
               "psi = 0.630957344480193\nx_crush = 2\ns_c = 1e-4\n"
               "c = 0.0278\nE_e = 1e5\nlambda_in = 0.1\ndt = 0.05\n"
               "avg_from = 0.5\navg_to = 1\n");
    assert_int_equal(RUN("run", SMALL, "--set", "avg_from=0.5", "--set",
                         "avg_to=1", "--json"),
                     0);
    copy_text(plain, sizeof plain, g_out);
    assert_int_equal(RUN("run", scene, SMALL, "--json"), 0);
    assert_string_equal(g_out, plain);
    for (size_t i = 0; i < sizeof cand / sizeof cand[0]; i++) {
        if (!file_exists(cand[i]))
            continue;
        assert_int_equal(RUN("run", cand[i], SMALL, "--set", "avg_from=0.5",
                             "--set", "avg_to=1", "--json"),
                         0);
        assert_string_equal(g_out, plain);
        break;
    }
}

/* A trace with a header, comments, blank lines, a nan and a negative
 * sample: two rejected, the others stepped with their own value. */
static void test_run_trace(void **state)
{
    static const double want[6] = {0.8, 0.9, NAN, 1.0, -0.5, 1.1};
    char trace[600], csv[600], line[4096];
    const char *c = g_text;
    (void)state;
    path_in_dir(trace, sizeof trace, "trace.csv");
    path_in_dir(csv, sizeof csv, "trace_out.csv");
    write_text(trace, "p_h\n# recorded\n0.8\n\n0.9\nnan\n  1.0 \n-0.5\n"
                      "1.1 # last\n");
    assert_int_equal(RUN("run", SMALL, "--trace", trace, "--csv", csv,
                         "--json"),
                     0);
    check_json_line(g_out, k_run_fields, N_RUN_FIELDS, k_run_words);
    assert_double_near(json_number(g_out, "ticks"), 6.0, 0.0);
    assert_double_near(json_number(g_out, "rejected"), 2.0, 0.0);
    assert_double_near(json_number(g_out, "degraded"), 0.0, 0.0);
    assert_non_null(strstr(g_out, "\"status\":\"rejected\""));
    slurp(csv, g_text, sizeof g_text);
    (void)next_line(&c, line, sizeof line);
    for (int i = 0; i < 6; i++) {
        int rejected = !(want[i] >= 0.0);
        (void)next_line(&c, line, sizeof line);
        assert_double_near(csv_col(line, 3), rejected ? 2.0 : 0.0, 0.0);
        if (!rejected)
            assert_double_near(csv_col(line, 2), want[i], TOL(1e-12, 1e-6));
    }
    assert_int_equal(*c, '\0');
}

static void test_run_trace_errors(void **state)
{
    char trace[600], csv[600], where[700];
    (void)state;
    path_in_dir(trace, sizeof trace, "bad_trace.csv");
    path_in_dir(csv, sizeof csv, "never.csv");
    write_text(trace, "ph\n0.8\n# c\nzero point nine\n1.0\n");
    assert_int_equal(RUN("run", SMALL, "--trace", trace, "--csv", csv),
                     CT_EXIT_USAGE);
    (void)snprintf(where, sizeof where, "%s:4:", trace);
    assert_non_null(strstr(g_err, where));
    write_text(trace, "ph\n# nothing\n");
    assert_int_equal(RUN("run", SMALL, "--trace", trace, "--csv", csv),
                     CT_EXIT_USAGE);
    assert_int_equal(RUN("run", SMALL, "--trace", "/nonexistent/t.csv"),
                     CT_EXIT_USAGE);
    assert_false(file_exists(csv));
}

/* Parameters refused at init or by the cross-key checks: exit 2, the
 * CLI key named, nothing written. */
static void test_run_bad_parameters(void **state)
{
    char csv[600];
    (void)state;
    path_in_dir(csv, sizeof csv, "never2.csv");
    assert_int_equal(RUN("run", SMALL, "--set", "dt=200", "--set", "t_end=400",
                         "--csv", csv),
                     CT_EXIT_USAGE);
    assert_non_null(strstr(g_err, "'dt'"));
    /* above the sample bound, CM_PH_SAMPLE_FACTOR x the bound (19) for
     * theta 65, phi_s 8 (about 3.01) */
    assert_int_equal(RUN("run", SMALL, "--set", "ph_low=12.2", "--set",
                         "ph_high=12.2", "--csv", csv),
                     CT_EXIT_USAGE);
    assert_non_null(strstr(g_err, "'ph_low'"));
    assert_int_equal(RUN("run", SMALL, "--set", "avg_from=5", "--set",
                         "avg_to=4", "--csv", csv),
                     CT_EXIT_USAGE);
    assert_non_null(strstr(g_err, "'avg_to'"));
    assert_int_equal(RUN("run", SMALL, "--set", "ph_high=0.5", "--csv", csv),
                     CT_EXIT_USAGE);
    assert_non_null(strstr(g_err, "'ph_high'"));
    assert_int_equal(RUN("run", "--set", "t_end=1e6", "--csv", csv),
                     CT_EXIT_USAGE);
    assert_non_null(strstr(g_err, "'t_end'"));
    assert_int_equal(RUN("run", SMALL, "--set", "T_c=0", "--csv", csv),
                     CT_EXIT_USAGE);
    assert_non_null(strstr(g_err, "'T_c'"));
    /* below the runaway (about 0.41 here): no steady flow, exit 1, the
     * physics named, never a parameter or dt */
    assert_int_equal(RUN("run", "--set", "ph_low=0.3", "--set", "t_end=0.1",
                         "--csv", csv),
                     CT_EXIT_FAIL);
    assert_non_null(strstr(g_err, "no steady flow at p_h 0.3"));
    assert_non_null(strstr(g_err, "speeds up without bound"));
    assert_null(strstr(g_err, "'dt'"));
    assert_false(file_exists(csv));
}

static void test_run_figures(void **state)
{
    static const char *const names[6] = {
        "fig17_lambda_ref.svg", "fig18_ph_Q_speed.svg", "fig19_speed.svg",
        "fig20_p_ref.svg",      "fig21_p_in_out_flux.svg", "fig22_slip.svg"};
    char dir[600], path[700];
    (void)state;
    path_in_dir(dir, sizeof dir, "figs");
    assert_int_equal(RUN("run", SMALL, "--set", "t_end=8", "--svg", dir), 0);
    assert_non_null(strstr(g_out, "end: 160 ticks"));
    for (int i = 0; i < 6; i++) {
        (void)snprintf(path, sizeof path, "%s/%s", dir, names[i]);
        expect_svg_file(path);
        assert_non_null(strstr(g_out, names[i]));
    }
}

/* The sweep's R switch keeps the stroke phase: after a switch at ts from
 * R0 to R1 the samples follow the phase 2 pi (R0 ts + R1 (t - ts)). */
static void test_stroke_phase_continuity(void **state)
{
    const double pi = 3.14159265358979323846, lo = 0.7, hi = 1.2;
    const double R0 = 1.3, R1 = 0.37, ts = 2.55;
    ct_stroke_gen g = {lo, hi, R0, 0.0};
    (void)state;
    assert_double_near(ct_stroke_at(&g, 0.0), lo, TOL(1e-15, 1e-7));
    ct_stroke_set_R(&g, R1, ts);
    for (int k = 0; k <= 40; k++) {
        double t = ts + 0.1 * k;
        double ph = lo + (hi - lo) * (1.0 + sin(2.0 * pi * (R0 * ts + R1 * (t - ts)) -
                                              0.5 * pi));
        assert_double_near(ct_stroke_at(&g, t), ph, TOL(1e-12, 1e-5));
    }
}

/* ---- sweep ------------------------------------------------------------------- */
static void test_sweep_bad_keys(void **state)
{
    (void)state;
    assert_int_equal(RUN("sweep", "nx", "8,12"), CT_EXIT_USAGE);
    assert_non_null(strstr(g_err, "'nx' cannot be swept"));
    assert_int_equal(RUN("sweep", "theta_deg", "60,65"), CT_EXIT_USAGE);
    assert_int_equal(RUN("sweep", "nosuch", "1"), CT_EXIT_USAGE);
    assert_int_equal(RUN("sweep", "R", "1,,2"), CT_EXIT_USAGE);
    assert_int_equal(RUN("sweep", "R", "1,x"), CT_EXIT_USAGE);
    assert_int_equal(RUN("sweep", "R", "0"), CT_EXIT_USAGE);
    assert_int_equal(RUN("sweep", "R"), CT_EXIT_USAGE);
    assert_int_equal(RUN("sweep", "R", "1", SMALL, "--switch", "2"),
                     CT_EXIT_USAGE);
    assert_int_equal(RUN("sweep", "delta", "-1"), CT_EXIT_USAGE);
    assert_non_null(strstr(g_err, "'delta'"));
    assert_string_equal(g_out, "");
}

/* The M_2 part of a JSON line (from the first M2 field on). */
static const char *m2_part(const char *line)
{
    const char *p = strstr(line, "\"M2_lambda_out\"");
    assert_non_null(p);
    return p;
}

/* With the switch at t = 0 a sweep value is a plain run with that value
 * (stroke and crushing keys); a value equal to the scene's, continued
 * from the saved state at t = 0.5, is the plain run too. */
static void test_sweep_equals_run(void **state)
{
    static char lines[8192], one[4096];
    const char *c = lines;
    (void)state;
    assert_int_equal(RUN("sweep", "ph_high", "1.0,1.4", SMALL, "--switch", "0",
                         "--set", "avg_from=0.5", "--set", "avg_to=1",
                         "--json"),
                     0);
    copy_text(lines, sizeof lines, g_out);
    assert_int_equal(count_char(lines, '\n'), 2);
    for (int i = 0; i < 2; i++) {
        const char *v = i == 0 ? "ph_high=1.0" : "ph_high=1.4";
        (void)next_line(&c, one, sizeof one);
        assert_non_null(strstr(one, "\"key\":\"ph_high\""));
        assert_double_near(json_number(one, "value"), i == 0 ? 1.0 : 1.4,
                           1e-12);
        assert_int_equal(RUN("run", SMALL, "--set", "avg_from=0.5", "--set",
                             "avg_to=1", "--set", v, "--json"),
                         0);
        g_out[strlen(g_out) - 1] = '\0';
        assert_string_equal(m2_part(one), m2_part(g_out));
    }
    assert_int_equal(RUN("sweep", "delta", "2", SMALL, "--switch", "0",
                         "--set", "avg_from=0.5", "--set", "avg_to=1",
                         "--json"),
                     0);
    copy_text(one, sizeof one, g_out);
    assert_int_equal(RUN("run", SMALL, "--set", "avg_from=0.5", "--set",
                         "avg_to=1", "--set", "delta=2", "--json"),
                     0);
    assert_string_equal(m2_part(one), m2_part(g_out));
    assert_int_equal(RUN("sweep", "R", "1", SMALL, "--switch", "0.5", "--set",
                         "avg_from=0.5", "--set", "avg_to=1", "--json"),
                     0);
    copy_text(one, sizeof one, g_out);
    assert_int_equal(RUN("run", SMALL, "--set", "avg_from=0.5", "--set",
                         "avg_to=1", "--json"),
                     0);
    assert_string_equal(m2_part(one), m2_part(g_out));
}

/* The section 5.2 trend through the sweep: a stronger stroke after the
 * switch lowers the outflow; the figure is written. */
static void test_sweep_trend_and_figure(void **state)
{
    static char lines[8192], one[4096];
    const char *c = lines;
    char svg[600];
    double q[2];
    (void)state;
    path_in_dir(svg, sizeof svg, "sweep.svg");
    assert_int_equal(RUN("sweep", "ph_high", "1.0,1.4", SMALL, "--set",
                         "t_end=2", "--switch", "1", "--set", "avg_from=1.5",
                         "--set", "avg_to=2", "--svg", svg),
                     0);
    copy_text(lines, sizeof lines, g_out);
    assert_true(strncmp(next_line(&c, one, sizeof one), "sweep: ph_high", 14) ==
                0);
    for (int i = 0; i < 2; i++) {
        (void)next_line(&c, one, sizeof one);
        q[i] = json_number(one, "M2_Q_out");
        assert_double_near(json_number(one, "ticks"), 40.0, 0.0);
    }
    assert_true(q[1] < q[0]);
    expect_svg_file(svg);
}

static void test_help_2d(void **state)
{
    static const char *const keys[] = {
        "L",       "h_out",  "alpha_deg",      "beta_deg",      "p_step",
        "phi_w_base_deg", "phi_w_top_deg", "nx", "ny", "newton_iters",
        "continuation_steps", "theta_deg", "eps"};
    static const char *const run_keys[] = {
        "ph_low", "ph_high", "R",   "dt",    "t_end",   "avg_from",
        "avg_to", "lambda_in", "s_c", "c",   "E_e",     "delta",
        "T_c",    "upsilon", "psi", "x_crush"};
    char word[64];
    (void)state;
    assert_int_equal(RUN("steady", "--help"), 0);
    for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++) {
        (void)snprintf(word, sizeof word, "  %s ", keys[i]);
        assert_non_null(strstr(g_out, word));
    }
    assert_non_null(strstr(g_out, "default 65"));
    assert_int_equal(RUN("run", "--help"), 0);
    for (size_t i = 0; i < sizeof run_keys / sizeof run_keys[0]; i++) {
        (void)snprintf(word, sizeof word, "  %s ", run_keys[i]);
        assert_non_null(strstr(g_out, word));
    }
    assert_int_equal(RUN("sweep", "--help"), 0);
    assert_non_null(strstr(g_out, "ph_high"));
    assert_int_equal(RUN("--help"), 0);
    assert_non_null(strstr(g_out, "steady"));
    assert_non_null(strstr(g_out, "sweep"));
}

/* Ignored 1D keys: accepted, with a note. */
static void test_ignored_keys(void **state)
{
    (void)state;
    assert_int_equal(RUN("steady", "--json", "--set", "nx=8", "--set", "ny=2",
                         "--set", "top=free", "--set", "n=51"),
                     0);
    assert_non_null(strstr(g_err, "'top' has no effect"));
    assert_non_null(strstr(g_err, "'n' has no effect"));
    assert_int_equal(RUN("run", SMALL, "--set", "ph=0.3", "--json"), 0);
    assert_non_null(strstr(g_err, "'ph' has no effect"));
    assert_int_equal(count_char(g_out, '\n'), 1);
}

/* compare's line: the ticks more than 2 % off the full tick that it did
 * not flag (at least one such tick when `some`). */
static int compare_unflagged(int some)
{
    int n = 0, fl = 0, big = 0, bigf = -1;
    const char *at = strstr(g_out, "compare:");
    assert_non_null(at);
    assert_int_equal(sscanf(at,
                            "compare: %d ticks, %d flagged, %d more than 2 %% "
                            "off the full tick (%d of them flagged)",
                            &n, &fl, &big, &bigf),
                     4);
    assert_true(!some || big > 0);
    return big - bigf;
}

#define ROMSCENE "--set", "nx=8", "--set", "ny=4", "--set", "t_end=2"

/* The full and reduced columns of a compare CSV (its 3rd and 4th
 * fields) into qf, qr: the rows. */
static int csv_q(const char *path, double *qf, double *qr, int cap)
{
    static char csv[1 << 14];
    int n = 0;
    slurp(path, csv, sizeof csv);
    for (const char *l = strchr(csv, '\n'); l != NULL && l[1] != '\0' && n < cap;
         l = strchr(l + 1, '\n')) {
        double t, ph;
        assert_int_equal(
            sscanf(l + 1, "%lf,%lf,%lf,%lf", &t, &ph, &qf[n], &qr[n]), 4);
        n++;
    }
    return n;
}

/* compare --ref-iters N: the full-order reference runs N Newton
 * iterations a tick, which moves its Q_out on the steep ticks of this
 * stroke (2 iterations leave a residual there); the reduced run it is
 * compared with is the same tick for tick, and N outside 1..64 is
 * refused. */
static void compare_ref_iters(const char *rom, const char *svg,
                              const char *csvp)
{
    static double f1[64], q1[64], f2[64], q2[64];
    int moved = 0;
    const int n1 = csv_q(csvp, f1, q1, 64);
    assert_int_equal(RUN("rom", "compare", ROMSCENE, "--set", "ph_high=2.5",
                         "--rom", rom, "--svg", svg, "--csv", csvp,
                         "--ref-iters", "12"),
                     0);
    assert_int_equal(csv_q(csvp, f2, q2, 64), n1);
    assert_true(n1 == 40);
    for (int i = 0; i < n1; i++) {
        assert_true(q1[i] == q2[i]);
        moved += fabs(f2[i] / f1[i] - 1.0) > 1e-6;
    }
    assert_true(moved > 0);
    assert_int_equal(RUN("rom", "compare", ROMSCENE, "--rom", rom, "--svg",
                         svg, "--ref-iters", "0"),
                     2);
    assert_non_null(strstr(g_err, "--ref-iters wants 1..64"));
    assert_int_equal(RUN("rom", "compare", ROMSCENE, "--rom", rom, "--svg",
                         svg, "--ref-iters", "65"),
                     2);
}

/* crusher rom build, info, run --rom and compare (docs/rom.md), on an
 * 8 x 4 scene; a damaged file and a model of another mesh are refused. */
static void test_rom_commands(void **state)
{
    char rom[600], svg[600], bad[600], csvp[600];
    (void)state;
    path_in_dir(csvp, sizeof csvp, "cmp.csv");
    path_in_dir(rom, sizeof rom, "m.rom");
    path_in_dir(svg, sizeof svg, "cmp.svg");
    path_in_dir(bad, sizeof bad, "bad.rom");
    assert_int_equal(RUN("rom", "build", ROMSCENE, "-o", rom, "--strokes",
                         "3", "--json"),
                     0);
    assert_non_null(strstr(g_out, "\"sampled_elements\":"));
    assert_int_equal(RUN("rom", "info", rom), 0);
    assert_non_null(strstr(g_out, "mesh 8 x 4"));
    assert_non_null(strstr(g_out, "outputs uncorrected"));
    assert_int_equal(RUN("rom", "info", rom, "--json"), 0);
    assert_int_equal(g_out[0], '{');
    assert_true(json_number(g_out, "nx") == 8.0 &&
                json_number(g_out, "ny") == 4.0);
    assert_true(json_number(g_out, "modes") >= 1.0 &&
                json_number(g_out, "corr_rows") == 0.0);
    assert_int_equal(RUN("run", ROMSCENE, "--rom", rom, "--json"), 0);
    assert_non_null(strstr(g_out, "\"tick\":\"reduced\""));
    /* the loaded-model firmware's start: every tick reduced, none falls
     * back; a model of another mesh is refused by the init itself */
    assert_int_equal(RUN("run", ROMSCENE, "--rom", rom, "--rom-init"), 0);
    assert_non_null(strstr(g_out, "init: t = 0, p_h 0.7000, reduced model"));
    assert_int_equal(RUN("run", ROMSCENE, "--rom", rom, "--rom-init",
                         "--json"),
                     0);
    assert_non_null(strstr(g_out, "\"reduced_ticks\":40,"));
    assert_non_null(strstr(g_out, "\"fallback_ticks\":0,"));
    assert_int_equal(RUN("run", "--set", "nx=8", "--set", "ny=2", "--set",
                         "t_end=2", "--rom", rom, "--rom-init", "--json"),
                     2);
    assert_non_null(strstr(g_err, "trained for another channel"));
    assert_int_equal(RUN("rom", "compare", ROMSCENE, "--rom", rom, "--svg",
                         svg),
                     0);
    assert_true(file_exists(svg));
    assert_non_null(strstr(g_out, "compare: 40 ticks"));
    assert_int_equal(compare_unflagged(0), 0);
    /* a stroke to p_h 4.3, far past the trained 1.75: 4 of 40 ticks more
     * than 2 % off (largest 3.56 %), all flagged (18 in all) */
    assert_int_equal(RUN("rom", "compare", ROMSCENE, "--set", "ph_high=2.5",
                         "--rom", rom, "--svg", svg),
                     0);
    assert_int_equal(compare_unflagged(1), 0);
    assert_int_equal(RUN("rom", "compare", ROMSCENE, "--set", "ph_high=2.5",
                         "--rom", rom, "--svg", svg, "--json", "--csv", csvp),
                     0);
    {
        /* the CSV: a header and a row a tick, its flagged column summing
         * to the line's count */
        static char csv[1 << 14];
        int rows = 0, flagged = 0;
        slurp(csvp, csv, sizeof csv);
        assert_non_null(strstr(csv, "t,ph,Q_out_full,Q_out_reduced,flagged"));
        for (const char *l = strchr(csv, '\n'); l != NULL && l[1] != '\0';
             l = strchr(l + 1, '\n')) {
            double t, ph, qf, qr;
            int fl = -1;
            assert_int_equal(sscanf(l + 1, "%lf,%lf,%lf,%lf,%d", &t, &ph, &qf,
                                    &qr, &fl),
                             5);
            rows++;
            flagged += fl;
        }
        assert_int_equal(rows, (int)json_number(g_out, "ticks"));
        assert_int_equal(flagged, (int)json_number(g_out, "flagged"));
    }
    assert_true(json_number(g_out, "off_2pct") > 0.0 &&
                json_number(g_out, "off_2pct_flagged") ==
                    json_number(g_out, "off_2pct") &&
                json_number(g_out, "largest_Q_out_diff") > 0.02 &&
                json_number(g_out, "largest_Q_out_diff_unflagged") <= 0.02);
    compare_ref_iters(rom, svg, csvp);
    /* another mesh: refused before anything runs */
    assert_int_equal(RUN("run", "--set", "nx=8", "--set", "ny=2", "--set",
                         "t_end=2", "--rom", rom, "--json"),
                     2);
    assert_non_null(strstr(g_err, "refused"));
    /* a damaged file */
    write_text(bad, "CROM but not a model\n");
    assert_int_equal(RUN("run", ROMSCENE, "--rom", bad), 2);
    assert_non_null(strstr(g_err, "refused"));
    assert_int_equal(RUN("rom", "build", ROMSCENE, "-o", rom, "--modes", "0"),
                     2);
    assert_int_equal(RUN("rom", "build", ROMSCENE, "-o", rom, "--fine", "16"),
                     2);
    assert_non_null(strstr(g_err, "fine NXxNY"));
    assert_int_equal(RUN("rom", "build", ROMSCENE, "-o", rom, "--fine", "15x8",
                         "--fine-richardson"),
                     2);
    assert_non_null(strstr(g_err, "even with --fine-richardson"));
    assert_int_equal(RUN("rom", "build", ROMSCENE, "-o", rom,
                         "--fine-max-ticks", "400"),
                     2);
    assert_non_null(strstr(g_err, "(the latter with --fine)"));
    assert_int_equal(RUN("rom", "build", ROMSCENE, "-o", rom, "--fine",
                         "16x8", "--fine-max-ticks", "-1"),
                     2);
    /* one mode does not reproduce the training ticks: the trainer warns,
     * and with --modes-max it retrains (docs/rom.md "A host-mesh trainer") */
    assert_int_equal(RUN("rom", "build", ROMSCENE, "-o", rom, "--strokes",
                         "3", "--modes", "1", "--test-space", "residual",
                         "--json"),
                     0);
    assert_non_null(strstr(g_err, "warning: the reduced tick is within 1 %"));
    assert_null(strstr(g_err, "retraining"));
    const double f_res = json_number(g_out, "calib_ok") /
                         json_number(g_out, "calib_ticks");
    /* without --test-space a weak model is tried with the error test space
     * too, and the one that verifies more ticks is kept (docs/rom.md
     * "Training") */
    assert_int_equal(RUN("rom", "build", ROMSCENE, "-o", rom, "--strokes",
                         "3", "--modes", "1", "--json"),
                     0);
    assert_non_null(strstr(g_err, "retraining with the error test space"));
    const double f_kept = json_number(g_out, "calib_ok") /
                          json_number(g_out, "calib_ticks");
    print_message("  1 mode: %.3f of the training ticks verified with the "
                  "residual test space, %.3f kept (%s)\n", f_res, f_kept,
                  strstr(g_out, "\"test_space\":\"error\"") ? "error"
                                                            : "residual");
    assert_true(f_kept >= f_res);
    assert_true(strstr(g_out, "\"test_space\":\"error\"") != NULL ||
                f_kept == f_res);
    assert_int_equal(RUN("rom", "build", ROMSCENE, "-o", rom, "--strokes",
                         "3", "--modes", "1", "--modes-max", "6", "--json"),
                     0);
    assert_non_null(strstr(g_err, "retraining with 6"));
    assert_non_null(strstr(g_out, "\"modes\":6,"));
    assert_int_equal(RUN("rom", "build", ROMSCENE, "-o", rom, "--modes", "4",
                         "--modes-max", "2"),
                     2);
}

/* The reduced tick by default (docs/rom.md "The reduced tick by default"):
 * `crusher run` trains the scene's model at its mesh, keeps it in the
 * cache and reads it back the next time; its M_2 means are within 0.5 %
 * of the full-order tick's (rom=off); another stroke is another model; a
 * damaged cache file is trained over; rom takes auto or off only. */
#define AUTOSCENE ROMSCENE, "--set", "avg_from=1", "--set", "avg_to=2"
static void copy_cached_path(char *dst, size_t size)
{
    const char *p = strstr(g_err, "cached as ");
    assert_non_null(p);
    p += strlen("cached as ");
    size_t n = strcspn(p, "\n");
    assert_true(n < size);
    memcpy(dst, p, n);
    dst[n] = '\0';
}

/* The files in dir, removed when remove_them (then dir itself). */
static int count_files(const char *dir, int remove_them)
{
    char p[1300];
    DIR *d = opendir(dir);
    int n = 0;
    assert_non_null(d);
    for (struct dirent *e = readdir(d); e != NULL; e = readdir(d)) {
        if (e->d_name[0] == '.')
            continue;
        n++;
        (void)snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
        if (remove_them)
            assert_int_equal(unlink(p), 0);
    }
    (void)closedir(d);
    if (remove_them)
        assert_int_equal(rmdir(dir), 0);
    return n;
}

static void test_run_default_tick(void **state)
{
    char cache[600], model[600];
    (void)state;
    path_in_dir(cache, sizeof cache, "cache/sub");
    g_run_rom_off = 0;
    assert_int_equal(RUN("run", AUTOSCENE, "--rom-cache", cache, "--json"), 0);
    assert_non_null(strstr(g_out, "\"tick\":\"reduced\""));
    assert_non_null(strstr(g_err, "model trained at 8 x 4"));
    copy_cached_path(model, sizeof model);
    const double q = json_number(g_out, "M2_Q_out");
    const double u = json_number(g_out, "M2_mean_speed");
    assert_int_equal(RUN("run", AUTOSCENE, "--rom-cache", cache, "--json"), 0);
    assert_non_null(strstr(g_err, "model from the cache"));
    assert_true(json_number(g_out, "M2_Q_out") == q);
    assert_int_equal(RUN("run", AUTOSCENE, "--set", "rom=off", "--json"), 0);
    assert_non_null(strstr(g_out, "\"tick\":\"full\""));
    const double qf = json_number(g_out, "M2_Q_out");
    const double uf = json_number(g_out, "M2_mean_speed");
    print_message("  M2 Q_out reduced %.7g, full %.7g; M|u| %.7g, %.7g\n", q,
                  qf, u, uf);
    assert_true(fabs(q / qf - 1.0) < 5e-3 && fabs(u / uf - 1.0) < 5e-3);
    /* another stroke, another model beside the first */
    assert_int_equal(RUN("run", AUTOSCENE, "--set", "ph_high=0.9",
                         "--rom-cache", cache, "--json"),
                     0);
    assert_non_null(strstr(g_err, "model trained at 8 x 4"));
    assert_int_equal(count_files(cache, 0), 2);
    /* a damaged cache file: noted, trained over, the same model again */
    write_text(model, "CROM but not a model\n");
    assert_int_equal(RUN("run", AUTOSCENE, "--rom-cache", cache, "--json"), 0);
    assert_non_null(strstr(g_err, "refused"));
    assert_non_null(strstr(g_err, "model trained at 8 x 4"));
    assert_true(json_number(g_out, "M2_Q_out") == q);
    assert_int_equal(RUN("run", AUTOSCENE, "--rom-cache", "", "--json"), 0);
    assert_non_null(strstr(g_err, "not cached"));
    assert_int_equal(RUN("run", AUTOSCENE, "--set", "rom=on"), 2);
    assert_non_null(strstr(g_err, "'rom'"));
    g_run_rom_off = 1;
    assert_int_equal(count_files(cache, 1), 2); /* cache/sub: mkdir -p */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_steady_json),
        cmocka_unit_test(test_steady_defaults_are_reference),
        cmocka_unit_test(test_steady_keys_reach_solver),
        cmocka_unit_test(test_steady_bad_input),
        cmocka_unit_test(test_scene_file_errors),
        cmocka_unit_test(test_vtk_file),
        cmocka_unit_test(test_steady_svg),
        cmocka_unit_test(test_tick_label_digits),
        cmocka_unit_test(test_run_json_short),
        cmocka_unit_test(test_run_estimate),
        cmocka_unit_test(test_run_csv_and_means),
        cmocka_unit_test(test_run_defaults_are_reference),
        cmocka_unit_test(test_run_feed_grading),
        cmocka_unit_test(test_rom_commands),
        cmocka_unit_test(test_run_default_tick),
        cmocka_unit_test(test_run_trace),
        cmocka_unit_test(test_run_trace_errors),
        cmocka_unit_test(test_run_bad_parameters),
        cmocka_unit_test(test_run_figures),
        cmocka_unit_test(test_stroke_phase_continuity),
        cmocka_unit_test(test_sweep_bad_keys),
        cmocka_unit_test(test_sweep_equals_run),
        cmocka_unit_test(test_sweep_trend_and_figure),
        cmocka_unit_test(test_help_2d),
        cmocka_unit_test(test_ignored_keys),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
