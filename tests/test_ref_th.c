/*
 * test_ref_th.c - the Taylor-Hood Q2/Q1 reference solver (tools/ref_th.c,
 * docs/reference.md) on manufactured solutions: its L2 orders of
 * convergence on three meshes, for constant-viscosity Stokes with linear
 * slip and for the regularised mu(I) law with the shipped slip law.
 *
 * Exact field, written here independently of both solvers: stream function
 * psi = Psi(s), s = y / h(x), Psi'(s) = -Q (0.6 + 2.4 s (1 - s)), so u is
 * tangent to both walls, slips on both, and v = 0 at the ends (h' = 0
 * there with alpha = beta = 0); p = 1.5 + 0.4 cos(pi x / L)(1 + y) - 0.3 y.
 * Body force f = -div tau + grad p and the tractions g (walls: t (tau_nt +
 * k u_t); ends: sigma n) from 4th-order central differences.
 */
#include <string.h>

#define CLI_HARNESS_NAME "test_ref_th"
#include "cli_harness.h"
#include "ref_th.h"
#include "extrap.h"

#define PI_D 3.14159265358979323846

typedef struct {
    double L, hout, Q;
    int law;           /* 0: mu = 1, k = 1; 1: cm_phi and cm_slip_coef */
    cm_flow_params prm;
    double lambda;
} mms;

static void mms_h(const mms *m, double x, double *h, double *hp)
{
    /* eq. (22) with alpha = beta = 0, written out */
    double t = x / m->L, d = 1.0 - m->hout;
    *h = m->hout + d * (3 * t * t - 2 * t * t * t);
    *hp = d * (6 * t - 6 * t * t) / m->L;
}

static void mms_uvp(const void *ctx, double x, double y, double o[3])
{
    const mms *m = ctx;
    double h, hp;
    mms_h(m, x, &h, &hp);
    double s = y / h;
    double P1 = -m->Q * (0.6 + 2.4 * s * (1.0 - s)); /* Psi'(s) */
    o[0] = P1 / h;
    o[1] = P1 * s * hp / h;
    o[2] = 1.5 + 0.4 * cos(PI_D * x / m->L) * (1.0 + y) - 0.3 * y;
}

static const double k_w4[4] = {1.0, -8.0, 8.0, -1.0};
static const double k_o4[4] = {-2.0, -1.0, 1.0, 2.0};

/* g[c][d] = d u_c / d x_d, step 1e-4. */
static void mms_grad(const mms *m, double x, double y, double g[2][2])
{
    const double H = 1e-4;
    memset(g, 0, 4 * sizeof(double));
    for (int k = 0; k < 4; k++) {
        double a[3], b[3];
        mms_uvp(m, x + k_o4[k] * H, y, a);
        mms_uvp(m, x, y + k_o4[k] * H, b);
        for (int c = 0; c < 2; c++) {
            g[c][0] += k_w4[k] * a[c] / (12 * H);
            g[c][1] += k_w4[k] * b[c] / (12 * H);
        }
    }
}

static double mms_phi(const mms *m, double x, double y)
{
    if (!m->law) {
        return 1.0;
    }
    double g[2][2], o[3];
    mms_grad(m, x, y, g);
    mms_uvp(m, x, y, o);
    double e12 = g[0][1] + g[1][0];
    double gd = sqrt(2 * g[0][0] * g[0][0] + 2 * g[1][1] * g[1][1] + e12 * e12);
    return (double)cm_phi(&m->prm.rheo, (real_t)gd, (real_t)o[2],
                          (real_t)m->lambda);
}

/* tau = phi gdot at (x, y): t[0] = tau_xx, t[1] = tau_xy, t[2] = tau_yy. */
static void mms_tau(const mms *m, double x, double y, double t[3])
{
    double g[2][2];
    mms_grad(m, x, y, g);
    double phi = mms_phi(m, x, y);
    t[0] = phi * 2 * g[0][0];
    t[1] = phi * (g[0][1] + g[1][0]);
    t[2] = phi * 2 * g[1][1];
}

/* f = -div tau + grad p, step 1e-3. */
static void mms_body(const void *ctx, double x, double y, double f[2])
{
    const mms *m = ctx;
    const double H = 1e-3;
    f[0] = f[1] = 0.0;
    for (int k = 0; k < 4; k++) {
        double ta[3], tb[3], pa[3], pb[3];
        mms_tau(m, x + k_o4[k] * H, y, ta);
        mms_tau(m, x, y + k_o4[k] * H, tb);
        mms_uvp(m, x + k_o4[k] * H, y, pa);
        mms_uvp(m, x, y + k_o4[k] * H, pb);
        double c = k_w4[k] / (12 * H);
        f[0] += c * (-(ta[0] + tb[1]) + pa[2]);
        f[1] += c * (-(ta[1] + tb[2]) + pb[2]);
    }
}

static void mms_traction(const void *ctx, int part, double x, double y,
                         const double n[2], double g[2])
{
    const mms *m = ctx;
    double t[3], o[3];
    mms_tau(m, x, y, t);
    mms_uvp(m, x, y, o);
    double tn[2] = {t[0] * n[0] + t[1] * n[1], t[1] * n[0] + t[2] * n[1]};
    if (part == CM_FLOW_OUTLET || part == CM_FLOW_INLET) {
        g[0] = tn[0] - o[2] * n[0]; /* sigma n */
        g[1] = tn[1] - o[2] * n[1];
        return;
    }
    double tt[2] = {n[1], -n[0]};
    double ut = o[0] * tt[0] + o[1] * tt[1], k = 1.0;
    if (m->law) {
        real_t kr;
        const cm_slip *s = part == CM_FLOW_BASE ? &m->prm.slip_base
                                                : &m->prm.slip_top;
        cm_slip_coef(s, (real_t)fabs(ut), (real_t)o[2], &kr, NULL, NULL);
        k = (double)kr;
    }
    double tnt = tn[0] * tt[0] + tn[1] * tt[1];
    g[0] = tt[0] * (tnt + k * ut);
    g[1] = tt[1] * (tnt + k * ut);
}

static ct_th g_th;

/* Solve on nx x ny from the exact interpolant (plus a perturbation of the
 * velocity, so that Newton has work to do); L2 errors. */
static void solve_mms(mms *m, int nx, int ny, double *eu, double *ep)
{
    ct_th_hook hook = {1.0, 1.0, m->law, mms_body, mms_traction, m};
    ct_th_params p;
    memset(&p, 0, sizeof p);
    cm_flow_default_params(&p.prm);
    p.prm.channel.L = (real_t)m->L;
    p.prm.channel.h_out = (real_t)m->hout;
    p.prm.channel.tan_alpha = 0;
    p.prm.channel.tan_beta = 0;
    m->prm = p.prm;
    p.lambda = m->lambda;
    p.nx = nx;
    p.ny = ny;
    p.grading = 0.5;
    p.wall_grading = 0.3;
    p.corner_grading = 1.0;
    p.hook = &hook;
    assert_int_equal(ct_th_setup(&g_th, &p), 0);
    ct_th_set_guess(&g_th, mms_uvp, m);
    for (int i = 0; i < g_th.ndof; i++) {
        g_th.q[i] *= 0.9;
    }
    ct_th_info info;
    int rc = ct_th_solve(&g_th, 20, 1e-11, &info);
    print_message("  %s %3d x %2d: status %d after %d iterations, |r| %.2e "
                  "-> %.2e\n",
                  m->law ? "mu(I)" : "Stokes", nx, ny, rc, info.iters,
                  info.residual0, info.residual);
    assert_int_equal(rc, 0);
    ct_th_errors(&g_th, mms_uvp, m, eu, ep);
}

static void run_orders(int law)
{
    static mms m;
    memset(&m, 0, sizeof m);
    m.L = 2.0;
    m.hout = 0.5;
    m.Q = 0.5;
    m.law = law;
    m.lambda = 0.1;
    const int nx[3] = {4, 8, 16}, ny[3] = {2, 4, 8};
    double eu[3], ep[3];
    for (int k = 0; k < 3; k++) {
        solve_mms(&m, nx[k], ny[k], &eu[k], &ep[k]);
    }
    double ou1 = log(eu[0] / eu[1]) / log(2.0);
    double ou2 = log(eu[1] / eu[2]) / log(2.0);
    double op1 = log(ep[0] / ep[1]) / log(2.0);
    double op2 = log(ep[1] / ep[2]) / log(2.0);
    print_message("  |u - u_h|: %.3e %.3e %.3e (orders %.2f %.2f)\n", eu[0],
                  eu[1], eu[2], ou1, ou2);
    print_message("  |p - p_h|: %.3e %.3e %.3e (orders %.2f %.2f)\n", ep[0],
                  ep[1], ep[2], op1, op2);
    assert_true(ou2 > 2.7);
    assert_true(op2 > 1.7);
}

static void test_mms_stokes(void **state)
{
    (void)state;
    run_orders(0);
}

static void test_mms_mu_i(void **state)
{
    (void)state;
    run_orders(1);
}

/* The reference with a size field (the path of `crusher refrun`) against
 * the shipped solver with the same nodal field, lambda = 0.05 + 0.05 x/L
 * on the shipped 48 x 16 nodes, reference scene at p_h 0.7: the two
 * discretisations agree on Q_out, and on how much the smaller grains
 * near the outlet raise it against the uniform lambda = h_out = 0.1. */
static cm_flow g_sf;
static cm_size_grid g_sg;
static real_t g_lam[(CM_MAX_NX + 1) * (CM_MAX_NY + 1)];

/* The reference's parameters for prm's physics and mesh laws, columns
 * graded to the gap only (no outlet clustering), no corner grading. */
static void th_params(ct_th_params *tp, const cm_flow_params *prm, double ph,
                      double lambda, int nx, int ny)
{
    memset(tp, 0, sizeof *tp);
    tp->prm = *prm;
    tp->ph = ph;
    tp->lambda = lambda;
    tp->nx = nx;
    tp->ny = ny;
    tp->grading = (double)prm->grading;
    tp->wall_grading = (double)prm->wall_grading;
    tp->corner_grading = 1.0;
}

static void test_th_size_field(void **state)
{
    (void)state;
    cm_flow_params prm;
    cm_flow_info fi;
    cm_flow_default_params(&prm);
    prm.nx = 48;
    prm.ny = 16;
    assert_int_equal(cm_flow_init(&g_sf, &prm, (real_t)0.7, NULL, &fi), CM_OK);
    const double q_ship0 = (double)fi.Q_out;
    assert_int_equal(cm_size_grid_init(&g_sg, prm.nx, prm.ny, &prm.channel,
                                       prm.grading, prm.wall_grading),
                     CM_OK);
    for (int i = 0; i <= prm.nx; i++) {
        for (int j = 0; j <= prm.ny; j++) {
            real_t x, y;
            cm_size_node_xy(&g_sg, i, j, &x, &y);
            g_lam[CM_FLOW_NODE(prm.ny, i, j)] =
                (real_t)(0.05 + 0.05 * (double)x / (double)prm.channel.L);
        }
    }
    const int n = (prm.nx + 1) * (prm.ny + 1);
    assert_int_equal(cm_flow_set_lambda(&g_sf, g_lam, n), CM_OK);
    for (int k = 0; k < 4; k++) {
        assert_int_equal(cm_flow_solve(&g_sf, (real_t)0.7, &fi), CM_OK);
    }
    assert_int_equal(fi.status, CM_FLOW_CONVERGED);
    const double q_ship = (double)fi.Q_out;
    ct_th_params tp;
    th_params(&tp, &prm, 0.7, 0.1, 30, 6); /* alpha = 0: no clustering */
    ct_th_info info;
    assert_int_equal(ct_th_setup(&g_th, &tp), 0);
    ct_th_guess_flow(&g_th, &g_sf);
    assert_int_equal(ct_th_solve(&g_th, 40, 1e-10, &info), 0);
    const double q_th0 = info.Q_out;
    g_th.p.lam_grid = &g_sg;
    g_th.p.lam = g_lam;
    assert_int_equal(ct_th_solve(&g_th, 40, 1e-10, &info), 0);
    const double q_th = info.Q_out;
    print_message("  Q_out, lambda = 0.1 / the field: shipped 48 x 16 %.7g / "
                  "%.7g, Taylor-Hood 30 x 6 %.7g / %.7g\n",
                  q_ship0, q_ship, q_th0, q_th);
    assert_true(q_ship > 1.1 * q_ship0); /* the field matters: +19 % */
    assert_rel_near(q_th, q_ship, 3e-3, 1e-9);
    assert_rel_near(q_th - q_th0, q_ship - q_ship0, 2e-2, 1e-12);
}

/* The sloped scene (theta 60.8, h_out 0.285, alpha 3.8, beta 5.6,
 * eps 0.36, p_h 0.564).  At a sloped end's top corner v = 0 (end) and
 * u.n = 0 (wall) leave u = 0 (eq. 24); both discretisations pin it.  Then
 * the TH sequence 15 x 3, 30 x 6, 60 x 12 (columns graded to the gap only)
 * converges, each halving's increment below half the one before (measured
 * 0.00408, 0.00137).  The host's default mesh (CM_HOST_DEFAULT_NX x NY,
 * 48 x 32) lies within 1 % of TH 60 x 12 (measured -0.69 %) and within 2 %
 * of the order-1 extrapolation 2 TH60 - TH30, the accuracy target it was
 * chosen for (measured -1.69 %; docs/reference.md).  Without the pin the TH sequence fell by 4-7 % a
 * halving from above and the shipped one rose, not monotonically, from
 * below (docs/reference.md). */
static ct_th g_th2;

static void sloped_scene(cm_flow_params *prm)
{
    cm_flow_default_params(prm);
    prm->theta = (real_t)(60.8 * CM_PI / 180.0);
    prm->rheo.eps = (real_t)0.36;
    prm->channel.h_out = (real_t)0.285;
    prm->channel.tan_alpha = (real_t)tan(3.8 * CM_PI / 180.0);
    prm->channel.tan_beta = (real_t)tan(5.6 * CM_PI / 180.0);
}

static double th_solve_at(ct_th *t, const ct_th *from, const cm_flow *f,
                          const cm_flow_params *prm, int nx)
{
    ct_th_params tp;
    th_params(&tp, prm, 0.564, (double)prm->channel.h_out, nx, nx / 5);
    ct_th_info info;
    assert_int_equal(ct_th_setup(t, &tp), 0);
    if (from != NULL) {
        ct_th_guess_th(t, from);
    } else {
        ct_th_guess_flow(t, f);
    }
    assert_int_equal(ct_th_solve(t, 40, 1e-10, &info), 0);
    double out[3];
    ct_th_eval(t, 0.0, (double)prm->channel.h_out, out);
    assert_true(out[0] == 0.0 && out[1] == 0.0);
    return info.Q_out;
}

static void test_sloped_outlet_converges(void **state)
{
    (void)state;
    cm_flow_params prm;
    cm_flow_info fi;
    sloped_scene(&prm);
    prm.nx = CM_HOST_DEFAULT_NX;
    prm.ny = CM_HOST_DEFAULT_NY;
    assert_int_equal(cm_flow_init(&g_sf, &prm, (real_t)0.564, NULL, &fi),
                     CM_OK);
    assert_int_equal(fi.status, CM_FLOW_CONVERGED);
    real_t x, y, u, v, p;
    cm_flow_node(&g_sf, CM_FLOW_NODE(prm.ny, 0, prm.ny), &x, &y, &u, &v, &p);
    assert_true(x == CM_R(0.0) && u == CM_R(0.0) && v == CM_R(0.0));
    cm_flow_node(&g_sf, CM_FLOW_NODE(prm.ny, prm.nx, prm.ny), &x, &y, &u, &v,
                 &p);
    assert_true(u == CM_R(0.0) && v == CM_R(0.0)); /* the sloped inlet */
    const double q15 = th_solve_at(&g_th, NULL, &g_sf, &prm, 15);
    const double q30 = th_solve_at(&g_th2, &g_th, NULL, &prm, 30);
    const double q60 = th_solve_at(&g_th, &g_th2, NULL, &prm, 60);
    print_message("  Q_out: TH 15 x 3 %.6f, 30 x 6 %.6f, 60 x 12 %.6f; "
                  "shipped %d x %d %.6f\n",
                  q15, q30, q60, prm.nx, prm.ny, (double)fi.Q_out);
    assert_true(fabs(q60 - q30) < 0.5 * fabs(q30 - q15));
    assert_double_near((double)fi.Q_out, q60, 0.01 * q60);
    const double qx = 2.0 * q60 - q30;
    assert_double_near((double)fi.Q_out, qx, 0.02 * qx);
    /* the shipped mesh and its half, extrapolated at order 1 (crusher
     * steady --estimate, docs/reference.md "Richardson"): nearer TH's own
     * extrapolation than the mesh itself, and within 0.5 % of it */
    const double q48 = (double)fi.Q_out;
    prm.nx /= 2;
    prm.ny /= 2;
    assert_int_equal(cm_flow_init(&g_sf, &prm, (real_t)0.564, NULL, &fi),
                     CM_OK);
    const double qr = ct_richardson(q48, (double)fi.Q_out);
    print_message("  shipped %d x %d %.6f, extrapolated %.6f; 2 TH60 - TH30 "
                  "%.6f\n",
                  prm.nx, prm.ny, (double)fi.Q_out, qr, qx);
    assert_true(fabs(qr - qx) < fabs(q48 - qx));
    assert_double_near(qr, qx, 0.005 * qx);
}

/* `crusher refsteady` against `crusher steady` where both converge: the
 * reference scene (alpha = beta = 0) at p_h = 0.7.  Measured: TH 30 x 6
 * Q_out 0.0140027, shipped 48 x 16 0.0140013 (docs/reference.md). */
static void test_cli_refsteady(void **state)
{
    (void)state;
    assert_int_equal(RUN("steady", "--set", "ph=0.7", "--set", "nx=48",
                         "--set", "ny=16", "--json", "--estimate"),
                     0);
    double q_shipped = json_number(g_out, "Q_out");
    const double q_half = json_number(g_out, "Q_out_half");
    assert_rel_near(json_number(g_out, "Q_out_extrap"),
                    2.0 * q_shipped - q_half, 1e-9, 1e-12);
    assert_rel_near(json_number(g_out, "Q_out_err_est"),
                    100.0 * (q_shipped - q_half) / q_shipped, 1e-6, 1e-9);
    assert_int_equal(RUN("refsteady", "--set", "ph=0.7", "--mesh",
                         "15x3,30x6", "--json"),
                     0);
    assert_int_equal(count_char(g_out, '\n'), 2);
    const char *second = strchr(g_out, '\n') + 1;
    assert_non_null(strstr(second, "\"mesh\":\"30x6\""));
    assert_non_null(strstr(second, "\"status\":\"converged\""));
    double q_th = json_number(second, "Q_out");
    print_message("  Q_out: shipped 48 x 16 %.7g, Taylor-Hood 30 x 6 %.7g\n",
                  q_shipped, q_th);
    assert_rel_near(q_th, q_shipped, 2e-3, 1e-9);
    /* bad meshes are refused before any solve */
    assert_int_equal(RUN("refsteady", "--mesh", "30x"), 2);
    assert_int_equal(RUN("refsteady", "--mesh", "300x6"), 2);
    assert_int_equal(RUN("refsteady", "--corner-grading", "0.5"), 2);
}

/* `crusher refrun`: the reference scene's first second (the crushing
 * transient) with TH 16 x 4 against `crusher run` at 48 x 16: the M_2
 * means agree where both discretisations converge; bad options exit 2. */
static void test_cli_refrun(void **state)
{
    (void)state;
    assert_int_equal(RUN("run", "--set", "t_end=1", "--set", "avg_from=0.5",
                         "--set", "nx=48", "--set", "ny=16", "--json"),
                     0);
    const double q = json_number(g_out, "M2_Q_out");
    const double lf = json_number(g_out, "M2_lambda_out_flux");
    assert_int_equal(RUN("refrun", "--set", "t_end=1", "--set", "avg_from=0.5",
                         "--mesh", "16x4", "--json"),
                     0);
    assert_non_null(strstr(g_out, "\"status\":\"ok\""));
    const double q_th = json_number(g_out, "M2_Q_out");
    const double lf_th = json_number(g_out, "M2_lambda_out_flux");
    print_message("  M2 Q_out: shipped 48 x 16 %.7g, TH 16 x 4 %.7g; "
                  "lambda_flux %.7g, %.7g\n", q, q_th, lf, lf_th);
    assert_rel_near(q_th, q, 5e-3, 1e-9);
    assert_rel_near(lf_th, lf, 5e-3, 1e-9);
    assert_int_equal(RUN("refrun", "--mesh", "0x4"), 2);
    assert_int_equal(RUN("refrun", "--lambda-grid", "999x4"), 2);
    assert_int_equal(RUN("refrun", "--substeps", "0"), 2);
}

int main(void)
{
    if (IS_FLOAT_BUILD) {
        print_message("test_ref_th: skipped in the float build (the "
                      "reference solver is a double-precision host tool)\n");
        return 0;
    }
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mms_stokes),
        cmocka_unit_test(test_mms_mu_i),
        cmocka_unit_test(test_th_size_field),
        cmocka_unit_test(test_sloped_outlet_converges),
        cmocka_unit_test(test_cli_refsteady),
        cmocka_unit_test(test_cli_refrun),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
