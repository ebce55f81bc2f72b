/* test_cli.c - the crusher command line: keys, values, INI files, JSON,
 * and the profile1d wiring checked end to end against closed forms. */
#include "ini.h"
#include "json.h"
#include "params.h"

#define CLI_HARNESS_NAME "test_cli"
#include "cli_harness.h"

/* ---- bad keys and values ------------------------------------------------- */
/* Exit 2 with exactly one stderr line that names the key. */
static void expect_rejected(const char *kv, const char *key)
{
    int rc = RUN("profile1d", "--set", kv);
    if (rc != CT_EXIT_USAGE || count_char(g_err, '\n') != 1 ||
        !strstr(g_err, key) || g_out[0] != '\0') {
        print_error("--set '%s': rc %d, stderr '%s', stdout '%s'\n", kv, rc,
                    g_err, g_out);
        fail();
    }
}

static void test_unknown_key(void **state)
{
    (void)state;
    expect_rejected("foo=1", "'foo'");
    expect_rejected("Theta_deg=55", "'Theta_deg'");
    expect_rejected("=1", "--set");
    expect_rejected("ph", "--set");
}

static void test_malformed_number(void **state)
{
    static const char *const bad[] = {"ph=1.2x", "ph=", "ph=nan", "ph=inf",
                                      "ph=-inf", "ph=1e999", "ph= 1",
                                      "ph=1 ", "ph=0x", "ph=--1", "n=201.5",
                                      "n=2e2", "n=", "n=99999999999",
                                      "top=Slip", "top="};
    (void)state;
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
        expect_rejected(bad[i], bad[i][0] == 'n' ? "'n'" :
                                bad[i][0] == 't' ? "'top'" : "'ph'");
}

static void test_out_of_range(void **state)
{
    (void)state;
    expect_rejected("ph=-1", "'ph'");
    assert_non_null(strstr(g_err, "bad value for 'ph': '-1' (must be in [0, 1e+06])"));
    expect_rejected("theta_deg=0", "'theta_deg'");
    expect_rejected("theta_deg=90", "'theta_deg'");
    expect_rejected("phi_s_deg=-0.5", "'phi_s_deg'");
    expect_rejected("phi_w_deg=90", "'phi_w_deg'");
    expect_rejected("phi_2_deg=90", "'phi_2_deg'");
    expect_rejected("lambda=0", "'lambda'");
    expect_rejected("kappa=-1", "'kappa'");
    expect_rejected("I0=0", "'I0'");
    expect_rejected("eps=-1e-3", "'eps'");
    expect_rejected("u_omega=0", "'u_omega'");
    expect_rejected("tau_omega=-1e-9", "'tau_omega'");
    expect_rejected("n=2", "'n'");
    expect_rejected("top=sideways", "'top'");
    {
        char kv[64];
        (void)snprintf(kv, sizeof kv, "n=%d", CM_1D_MAX_N + 1);
        expect_rejected(kv, "'n'");
    }
}

/* The limits themselves are accepted where the range is inclusive. */
static void test_range_limits_accepted(void **state)
{
    char kv[64];
    (void)state;
    assert_int_equal(RUN("profile1d", "--json", "--set", "n=3"), 0);
    (void)snprintf(kv, sizeof kv, "n=%d", CM_1D_MAX_N);
    assert_int_equal(RUN("profile1d", "--json", "--set", kv), 0);
    assert_int_equal(RUN("profile1d", "--json", "--set", "tau_omega=0"), 0);
    assert_int_equal(RUN("profile1d", "--json", "--set", "ph=0"), 0);
    assert_int_equal(RUN("profile1d", "--json", "--set", "phi_s_deg=0"), 0);
}

static void test_cross_key_checks(void **state)
{
    (void)state;
    expect_rejected("phi_2_deg=10", "'phi_2_deg'");
    assert_int_equal(RUN("profile1d", "--set", "top=free", "--set", "ph=0.3"),
                     CT_EXIT_USAGE);
    assert_non_null(strstr(g_err, "'ph'"));
    assert_int_equal(RUN("profile1d", "--json", "--set", "top=free"), 0);
    assert_int_equal(
        RUN("profile1d", "--json", "--set", "top=free", "--set", "ph=0"), 0);
}

static void test_bad_command_line(void **state)
{
    (void)state;
    assert_int_equal(RUN("profile1d", "--frobnicate"), CT_EXIT_USAGE);
    assert_int_equal(RUN("profile1d", "extra"), CT_EXIT_USAGE);
    assert_int_equal(RUN("profile1d", "--set"), CT_EXIT_USAGE);
    assert_int_equal(RUN("profile1d", "--csv"), CT_EXIT_USAGE);
    assert_int_equal(RUN("nosuchcommand"), CT_EXIT_USAGE);
    assert_int_equal(run(0, NULL), CT_EXIT_USAGE);
    assert_int_equal(RUN("figures"), CT_EXIT_USAGE);
}

/* No file may appear when any key or value is bad, even if it comes
 * after the file options. */
static void test_no_file_on_error(void **state)
{
    char csv[600], svg[600];
    (void)state;
    path_in_dir(csv, sizeof csv, "bad.csv");
    path_in_dir(svg, sizeof svg, "bad.svg");
    assert_int_equal(RUN("profile1d", "--csv", csv, "--svg", svg, "--set",
                         "ph=0.5", "--set", "bogus=3"),
                     CT_EXIT_USAGE);
    assert_false(file_exists(csv));
    assert_false(file_exists(svg));
    assert_int_equal(RUN("profile1d", "--set", "n=1x", "--csv", csv), 2);
    assert_false(file_exists(csv));
    assert_int_equal(RUN("profile1d", "--set", "top=free", "--set", "ph=1",
                         "--csv", csv),
                     2);
    assert_false(file_exists(csv));
}

/* ---- help ------------------------------------------------------------- */
static const char *const k_keys[] = {
    "theta_deg", "phi_s_deg", "phi_w_deg", "phi_2_deg", "ph",
    "lambda",    "kappa",     "I0",        "eps",       "u_omega",
    "tau_omega", "top",       "n"};

static void expect_all_keys(const char *text)
{
    for (size_t i = 0; i < sizeof k_keys / sizeof k_keys[0]; i++) {
        char word[40];
        (void)snprintf(word, sizeof word, "  %s ", k_keys[i]);
        if (!strstr(text, word)) {
            print_error("help lacks key '%s'\n", k_keys[i]);
            fail();
        }
    }
}

static void test_help(void **state)
{
    (void)state;
    assert_int_equal(RUN("--help"), 0);
    expect_all_keys(g_out);
    assert_non_null(strstr(g_out, "profile1d"));
    assert_non_null(strstr(g_out, "figures"));
    assert_int_equal(RUN("profile1d", "--help"), 0);
    expect_all_keys(g_out);
    assert_non_null(strstr(g_out, "default 55"));
    assert_non_null(strstr(g_out, "default 0.279"));
    assert_non_null(strstr(g_out, "default slip"));
    assert_non_null(strstr(g_out, "--csv FILE"));
    assert_string_equal(g_err, "");
    assert_int_equal(RUN("figures", "--help"), 0);
    assert_non_null(strstr(g_out, "fig13_reg_stress_rate.svg"));
}

/* ---- JSON ------------------------------------------------------------- */
/* Exactly the seven fields, in order, numbers finite, status a known word. */
static void check_json_line(const char *line)
{
    static const char *const fields[] = {"y0", "y1",    "y2",    "uh",
                                         "umin", "tau_h", "status"};
    const char *p = line + 1;
    char status[32];
    assert_int_equal(line[0], '{');
    assert_int_equal(count_char(line, '\n'), 1);
    assert_string_equal(line + strlen(line) - 2, "}\n");
    assert_int_equal(count_char(line, ':'), 7);
    for (int i = 0; i < 7; i++) {
        char pat[32];
        (void)snprintf(pat, sizeof pat, "\"%s\":", fields[i]);
        assert_true(strncmp(p, pat, strlen(pat)) == 0);
        p += strlen(pat) + strcspn(p + strlen(pat), ",}") + 1;
        if (i < 6)
            assert_true(isfinite(json_number(line, fields[i])));
    }
    assert_int_equal(json_field(line, "status", status, sizeof status), 0);
    assert_true(strcmp(status, "\"flowing\"") == 0 ||
                strcmp(status, "\"locked\"") == 0 ||
                strcmp(status, "\"no_root\"") == 0);
}

static void test_json_fields(void **state)
{
    (void)state;
    assert_int_equal(RUN("profile1d", "--json"), 0);
    check_json_line(g_out);
    assert_non_null(strstr(g_out, "\"status\":\"flowing\""));
    assert_true(json_number(g_out, "umin") <= json_number(g_out, "uh") + 0.0);
}

static void test_json_writer(void **state)
{
    char buf[256];
    FILE *f = tmpfile();
    ct_json j;
    (void)state;
    assert_non_null(f);
    ct_json_begin(&j, f);
    ct_json_num(&j, "a", 0.1);
    ct_json_num(&j, "nan", NAN);
    ct_json_num(&j, "inf", -INFINITY);
    ct_json_int(&j, "i", -3);
    ct_json_str(&j, "s", "q\"\\\n\x01");
    ct_json_end(&j);
    rewind(f);
    assert_non_null(fgets(buf, sizeof buf, f));
    (void)fclose(f);
    assert_string_equal(
        buf, "{\"a\":0.1,\"nan\":null,\"inf\":null,\"i\":-3,"
             "\"s\":\"q\\\"\\\\\\n\\u0001\"}\n");
}

/* ---- end-to-end physics through the CLI ------------------------------ */
static double rad(double d) { return d * 3.14159265358979323846 / 180.0; }

/* Free surface: Bagnold closed form of docs/model.md with the CLI's
 * default angles and constants (theta 55, phi_s 14, phi_2 75, lambda 0.1,
 * kappa 0.7, I0 0.279), and once with every one of them changed. */
static double bagnold_uh(double th_deg, double phs, double ph2, double lam,
                         double kap, double I0)
{
    double th = rad(th_deg), zs = tan(rad(phs)), z2 = tan(rad(ph2));
    double Ith = I0 * (tan(th) - zs) / (z2 - tan(th));
    return 2.0 / 3.0 * Ith * sqrt(cos(th)) / (lam * sqrt(kap));
}

static void test_bagnold_via_cli(void **state)
{
    double uh = 0.0;
    (void)state;
    assert_int_equal(RUN("profile1d", "--set", "top=free", "--json"), 0);
    check_json_line(g_out);
    uh = json_number(g_out, "uh");
    assert_rel_near(fabs(uh), bagnold_uh(55, 14, 75, 0.1, 0.7, 0.279),
                    TOL(1e-6, 2e-5), 0.0);
    assert_true(uh < 0.0); /* flow toward -x */
    assert_rel_near(json_number(g_out, "umin"), uh, TOL(1e-9, 1e-6), 0.0);
    assert_int_equal(RUN("profile1d", "--json", "--set", "top=free", "--set",
                         "theta_deg=40", "--set", "phi_s_deg=20", "--set",
                         "phi_2_deg=60", "--set", "lambda=0.3", "--set",
                         "kappa=0.5", "--set", "I0=0.5"),
                     0);
    assert_rel_near(fabs(json_number(g_out, "uh")),
                    bagnold_uh(40, 20, 60, 0.3, 0.5, 0.5), TOL(1e-6, 2e-5),
                    0.0);
}

/* Slip top: the reported tau_h must obey the slip law (docs/model.md sign)
 * for the CLI's phi_w_deg, u_omega, tau_omega and ph, and the linear
 * stress tau(1) = sin(theta) (1 - y0). */
static void test_slip_law_via_cli(void **state)
{
    double uh, tauh, y0, zw = tan(rad(50.0)), uw = 2e-3, tw = 1e-5;
    double ph = 0.2, expect;
    (void)state;
    assert_int_equal(RUN("profile1d", "--json", "--set", "phi_w_deg=50",
                         "--set", "u_omega=2e-3", "--set", "tau_omega=1e-5",
                         "--set", "ph=0.2"),
                     0);
    check_json_line(g_out);
    uh = json_number(g_out, "uh");
    tauh = json_number(g_out, "tau_h");
    y0 = json_number(g_out, "y0");
    expect = -(tw / uw) * uh - zw * ph * uh / sqrt(uw * uw + uh * uh);
    assert_true(uh < 0.0);
    assert_double_near(tauh, expect, TOL(1e-7, 1e-4));
    assert_double_near(tauh, sin(rad(55.0)) * (1.0 - y0), TOL(1e-8, 1e-5));
}

/* Above the bound (19) the material is locked; the bound is computed here
 * from the paper's formula, so the key wiring of ph and angles is checked. */
static void test_locked_via_cli(void **state)
{
    double th = rad(55.0), zs = tan(rad(14.0));
    double hi = (sin(th) - zs * cos(th)) / (2.0 * zs); /* eq. (19) */
    char kv[64];
    (void)state;
    (void)snprintf(kv, sizeof kv, "ph=%.6f", hi * 1.02);
    assert_int_equal(RUN("profile1d", "--json", "--set", kv), 0);
    assert_non_null(strstr(g_out, "\"status\":\"locked\""));
    assert_double_near(json_number(g_out, "uh"), 0.0, 0.0);
    (void)snprintf(kv, sizeof kv, "ph=%.6f", hi * 0.98);
    assert_int_equal(RUN("profile1d", "--json", "--set", kv), 0);
    assert_non_null(strstr(g_out, "\"status\":\"flowing\""));
}

/* eps > 0 selects the regularised solver: close to, not equal to, eps=0
 * (eps = 0.5 moves u_h by a few per cent, well above the float build's
 * Newton tolerance). */
static void test_eps_selects_regularised(void **state)
{
    double u0, u1;
    (void)state;
    assert_int_equal(RUN("profile1d", "--json", "--set", "top=free"), 0);
    u0 = json_number(g_out, "uh");
    assert_int_equal(RUN("profile1d", "--json", "--set", "top=free", "--set",
                         "eps=0.5", "--set", "n=401"),
                     0);
    u1 = json_number(g_out, "uh");
    assert_true(fabs(u1 - u0) > 1e-2 * fabs(u0));
    assert_true(fabs(u1 - u0) < 0.3 * fabs(u0));
}

/* --csv: header, n rows of 5 numbers, u(0) = 0; --svg: a closed SVG. */
static void test_csv_and_svg_files(void **state)
{
    static char text[OUT_MAX * 4];
    char csv[600], svg[600];
    (void)state;
    path_in_dir(csv, sizeof csv, "p.csv");
    path_in_dir(svg, sizeof svg, "p.svg");
    assert_int_equal(RUN("profile1d", "--set", "n=51", "--csv", csv, "--svg",
                         svg),
                     0);
    assert_non_null(strstr(g_out, "status flowing"));
    slurp(csv, text, sizeof text);
    assert_true(strncmp(text, "y,u,tau,p,dudy\n", 15) == 0);
    assert_int_equal(count_char(text, '\n'), 52);
    assert_int_equal(count_char(text, ','), 4 * 52);
    assert_true(strncmp(text + 15, "0,0,", 4) == 0);
    slurp(svg, text, sizeof text);
    assert_true(strncmp(text, "<?xml", 5) == 0);
    assert_non_null(strstr(text, "</svg>"));
    assert_null(strstr(text, "nan"));
    assert_null(strstr(text, "inf"));
}

/* ---- parameter registry ----------------------------------------------- */
typedef struct {
    double a;
    int b;
} two_keys;

static const ct_key k_extra[] = {
    {"alpha", CT_KEY_REAL, 1.5, CT_LIM_EXCL, 0.0, CT_LIM_INCL, 2.0, NULL,
     offsetof(two_keys, a), "a real", 0, CT_CONV_NONE},
    {"beta", CT_KEY_INT, 4.0, CT_LIM_INCL, 1.0, CT_LIM_NONE, 0.0, NULL,
     offsetof(two_keys, b), "an int", 0, CT_CONV_NONE},
};
static const ct_key_group k_extra_group = {"Extra", k_extra, 2};
static const ct_key_group k_dup_group = {"Dup", k_extra, 1};

static void test_params_groups(void **state)
{
    ct_io io = {stdout, NULL, "test"};
    ct_params ps;
    two_keys v, w;
    FILE *err = tmpfile();
    (void)state;
    assert_non_null(err);
    io.err = err;
    ct_params_init(&ps, &io);
    assert_int_equal(ct_params_add(&ps, &k_extra_group, &v), 0);
    assert_double_near(v.a, 1.5, 0.0);
    assert_int_equal(v.b, 4);
    assert_int_equal(ct_params_add(&ps, &k_dup_group, &w), -1);
    assert_int_equal(ct_params_set_default(&ps, "alpha", 0.25), 0);
    assert_double_near(v.a, 0.25, 0.0);
    assert_int_equal(ct_params_set_default(&ps, "alpha", 3.0), -1);
    assert_int_equal(ct_params_set_arg(&ps, "beta=7"), 0);
    assert_int_equal(ct_params_set_arg(&ps, "beta=9"), 0);
    assert_int_equal(v.b, 9);
    assert_int_equal(ct_params_origin(&ps, "beta"), CT_FROM_CMDLINE);
    assert_int_equal(ct_params_origin(&ps, "alpha"), CT_FROM_DEFAULT);
    assert_int_equal(ct_params_set_arg(&ps, "alpha=2"), 0);
    assert_int_equal(ct_params_set_arg(&ps, "alpha=2.0000001"), 2);
    assert_int_equal(ct_params_set_arg(&ps, "alpha=0"), 2);
    assert_double_near(v.a, 2.0, 0.0);
    (void)fclose(err);
}

/* ---- INI files ---------------------------------------------------------- */
typedef struct {
    int n;
    char key[8][32], value[8][64], where[8][64];
} ini_log;

static int log_cb(void *ctx, const char *key, const char *value,
                  const char *where)
{
    ini_log *l = ctx;
    if (l->n >= 8)
        return 9;
    (void)snprintf(l->key[l->n], 32, "%s", key);
    (void)snprintf(l->value[l->n], 64, "%s", value);
    (void)snprintf(l->where[l->n], 64, "%s", where);
    l->n++;
    return 0;
}

static int parse_ini_text(const char *text, ini_log *l, char *err,
                          size_t esize, char *path, size_t psize)
{
    ct_io io = {stdout, NULL, "steady"};
    FILE *ef = tmpfile();
    int rc = 0;
    assert_non_null(ef);
    io.err = ef;
    path_in_dir(path, psize, "scene.ini");
    write_text(path, text);
    memset(l, 0, sizeof *l);
    rc = ct_ini_parse_file(&io, path, log_cb, l);
    rewind(ef);
    err[0] = '\0';
    if (!fgets(err, (int)esize, ef))
        err[0] = '\0';
    (void)fclose(ef);
    return rc;
}

static void test_ini_syntax(void **state)
{
    char err[512], path[600], where[1024];
    ini_log l;
    (void)state;
    assert_int_equal(parse_ini_text("# scene\n\n  theta_deg = 65  \n"
                                     "\t\n# x = 1\nph=0.7# trailing\n"
                                     "top = free   # free surface\r\n"
                                     "eps =\nlast = 3",
                                     &l, err, sizeof err, path, sizeof path),
                     0);
    assert_string_equal(err, "");
    assert_int_equal(l.n, 5);
    assert_string_equal(l.key[0], "theta_deg");
    assert_string_equal(l.value[0], "65");
    assert_string_equal(l.key[1], "ph");
    assert_string_equal(l.value[1], "0.7");
    assert_string_equal(l.value[2], "free");
    assert_string_equal(l.value[3], "");
    assert_string_equal(l.key[4], "last");
    assert_string_equal(l.value[4], "3");
    (void)snprintf(where, sizeof where, "%s:6", path);
    assert_string_equal(l.where[1], where);
}

static void test_ini_bad_line(void **state)
{
    char err[512], path[600], where[1024];
    ini_log l;
    (void)state;
    assert_int_equal(parse_ini_text("a = 1\n# c\n\nnot a pair\nb = 2\n", &l,
                                    err, sizeof err, path, sizeof path),
                     CT_EXIT_USAGE);
    (void)snprintf(where, sizeof where, "%s:4:", path);
    assert_non_null(strstr(err, where));
    assert_int_equal(l.n, 1);
    assert_int_equal(parse_ini_text("a = 1\nb c = 2\n", &l, err, sizeof err,
                                    path, sizeof path),
                     CT_EXIT_USAGE);
    (void)snprintf(where, sizeof where, "%s:2:", path);
    assert_non_null(strstr(err, where));
    assert_int_equal(parse_ini_text("= 2\n", &l, err, sizeof err, path,
                                    sizeof path),
                     CT_EXIT_USAGE);
}

/* Scene file into the registry: file values, --set overriding, file:line
 * on a bad value, duplicate keys in a file rejected. */
static void test_ini_into_params(void **state)
{
    ct_io io = {stdout, NULL, "steady"};
    ct_params ps;
    two_keys v;
    char path[600], err[512], where[1024];
    FILE *ef = tmpfile();
    (void)state;
    assert_non_null(ef);
    io.err = ef;
    path_in_dir(path, sizeof path, "keys.ini");
    ct_params_init(&ps, &io);
    assert_int_equal(ct_params_add(&ps, &k_extra_group, &v), 0);
    write_text(path, "alpha = 0.5 # half\nbeta = 2\n");
    assert_int_equal(ct_params_load_ini(&ps, path), 0);
    assert_double_near(v.a, 0.5, 0.0);
    assert_int_equal(ct_params_set_arg(&ps, "alpha=1.25"), 0);
    assert_double_near(v.a, 1.25, 0.0);
    write_text(path, "# bad\nbeta = 2\nalpha = 7\n");
    ct_params_init(&ps, &io);
    assert_int_equal(ct_params_add(&ps, &k_extra_group, &v), 0);
    assert_int_equal(ct_params_load_ini(&ps, path), CT_EXIT_USAGE);
    write_text(path, "beta = 2\nbeta = 3\n");
    ct_params_init(&ps, &io);
    assert_int_equal(ct_params_add(&ps, &k_extra_group, &v), 0);
    assert_int_equal(ct_params_load_ini(&ps, path), CT_EXIT_USAGE);
    rewind(ef);
    assert_non_null(fgets(err, sizeof err, ef));
    (void)snprintf(where, sizeof where, "crusher: steady: %s:3: bad value "
                                        "for 'alpha': '7'", path);
    assert_non_null(strstr(err, where));
    assert_non_null(fgets(err, sizeof err, ef));
    (void)snprintf(where, sizeof where, "%s:2: duplicate key 'beta'", path);
    assert_non_null(strstr(err, where));
    (void)fclose(ef);
}

/* `bench frontier`: errors against the "ref" rows scene by scene, the
 * Pareto set on the worst tick without halvings, and the WCET probe's
 * column where COUNTS.csv has its seventh field ("-" where not).  A is
 * 1 % off and costs 10 M (20 M with halvings), B is 5 % off at 2 M, C is
 * 6 % off at 12 M: dominated by both. */
static void test_bench_frontier(void **state)
{
    char runs[600], counts[600], row[256];
    (void)state;
    path_in_dir(runs, sizeof runs, "runs.csv");
    path_in_dir(counts, sizeof counts, "counts.csv");
    write_text(runs, "# label,scene,Q,U,Lf,sL,degraded,not_ok,ms\n"
                     "ref,s1,1.0,1.0,1.0,1.0,0,0,1\n"
                     "ref,s2,2.0,2.0,2.0,2.0,0,0,1\n"
                     "A,s1,1.01,1.0,1.0,1.0,0,0,1\n"
                     "A,s2,2.0,2.0,2.0,2.0,0,0,1\n"
                     "B,s1,1.0,1.0,1.0,1.0,0,0,1\n"
                     "B,s2,1.9,2.0,2.0,2.0,0,3,1\n"
                     "C,s1,0.94,1.0,1.0,1.0,0,0,1\n"
                     "C,s2,2.0,2.0,2.0,2.0,0,0,1\n");
    write_text(counts, "# label,target,init,median,worst,model_bytes,wcet\n"
                       "A,m7,1e8,5e6,10e6,2048,20e6\n"
                       "B,m7,1e8,1e6,2e6,1024\n"
                       "C,m7,1e8,6e6,12e6,1024\n");
    assert_int_equal(RUN("bench", "frontier", runs, counts), 0);
    const struct {
        const char *label, *text;
    } want[] = {
        {"| A |", "| 1.00 % | 0.00 % | 0.00 % | 0.0 % | 0 | 5.00 M | 10.00 M "
                  "| 20.00 M | 100 M | 2 | 1.00 | **yes** |"},
        {"| B |", "| 5.00 % | 0.00 % | 0.00 % | 0.0 % | 3 | 1.00 M | 2.00 M "
                  "| - | 100 M | 1 | 1.00 | **yes** |"},
        {"| C |", "| 6.00 % | 0.00 % | 0.00 % | 0.0 % | 0 | 6.00 M | 12.00 M "
                  "| - | 100 M | 1 | 1.00 |  |"},
    };
    for (size_t i = 0; i < sizeof want / sizeof want[0]; i++) {
        const char *r = strstr(g_out, want[i].label);
        assert_non_null(r);
        const size_t n = strcspn(r, "\n");
        assert_true(n < sizeof row);
        memcpy(row, r, n);
        row[n] = '\0';
        if (strstr(row, want[i].text) == NULL) {
            print_error("row %s, expected %s\n", row, want[i].text);
            fail();
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_unknown_key),
        cmocka_unit_test(test_malformed_number),
        cmocka_unit_test(test_out_of_range),
        cmocka_unit_test(test_range_limits_accepted),
        cmocka_unit_test(test_cross_key_checks),
        cmocka_unit_test(test_bad_command_line),
        cmocka_unit_test(test_no_file_on_error),
        cmocka_unit_test(test_help),
        cmocka_unit_test(test_json_fields),
        cmocka_unit_test(test_json_writer),
        cmocka_unit_test(test_bagnold_via_cli),
        cmocka_unit_test(test_slip_law_via_cli),
        cmocka_unit_test(test_locked_via_cli),
        cmocka_unit_test(test_eps_selects_regularised),
        cmocka_unit_test(test_csv_and_svg_files),
        cmocka_unit_test(test_params_groups),
        cmocka_unit_test(test_ini_syntax),
        cmocka_unit_test(test_ini_bad_line),
        cmocka_unit_test(test_ini_into_params),
        cmocka_unit_test(test_bench_frontier),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
