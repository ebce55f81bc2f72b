/* test_oned.c - 1D unidirectional solvers (paper section 2). */
#include "test_util.h"

#include <string.h>

static cm_1d_result res_a, res_b;
static cm_1d_work work;

static double deg(double d) { return d * 3.14159265358979323846 / 180.0; }

/* Figures 6-13 parameters with docs/model.md's lambda, kappa, I0. */
static cm_1d_params fig9_params(double ph, double eps, int n)
{
    cm_1d_params p;
    memset(&p, 0, sizeof p);
    p.theta = (real_t)deg(55.0);
    p.rheo.zeta_s = (real_t)tan(deg(14.0));
    p.rheo.zeta_2 = (real_t)tan(deg(75.0));
    p.rheo.I0 = (real_t)0.279;
    p.rheo.kappa = (real_t)0.7;
    p.rheo.eps = (real_t)eps;
    p.slip.zeta_w = (real_t)tan(deg(60.0));
    p.slip.u_omega = (real_t)1e-3;
    p.slip.tau_omega = (real_t)1e-6;
    p.ph = (real_t)ph;
    p.lambda = (real_t)0.1;
    p.top = CM_TOP_SLIP;
    p.n = n;
    return p;
}

static cm_1d_params free_params(double eps, int n)
{
    cm_1d_params p = fig9_params(0.0, eps, n);
    p.top = CM_TOP_FREE;
    return p;
}

/* Bagnold profile (docs/model.md): |u| = (2/3) I_th cos^(1/2) / (lambda
 * kappa^(1/2)) (1 - (1-y)^(3/2)), computed here in double from scratch. */
static double bagnold_u(const cm_1d_params *p, double y)
{
    double th = (double)p->theta, zs = (double)p->rheo.zeta_s;
    double z2 = (double)p->rheo.zeta_2;
    double Ith = (double)p->rheo.I0 * (tan(th) - zs) / (z2 - tan(th));
    double amp = 2.0 / 3.0 * Ith * sqrt(cos(th)) /
                 ((double)p->lambda * sqrt((double)p->rheo.kappa));
    return -amp * (1.0 - pow(1.0 - y, 1.5));
}

static void test_bagnold_unregularised(void **state)
{
    (void)state;
    cm_1d_params p = free_params(0.0, 101);
    assert_int_equal(cm_1d_solve_unreg(&p, &res_a), CM_OK);
    assert_int_equal(res_a.status, CM_1D_FLOWING);
    double uh = bagnold_u(&p, 1.0);
    assert_rel_near(res_a.uh, uh, TOL(1e-8, 2e-5), 0.0);
    for (int i = 0; i < p.n; i++) {
        assert_double_near(res_a.u[i], bagnold_u(&p, (double)res_a.y[i]),
                           TOL(1e-8, 2e-5) * fabs(uh));
    }
    assert_double_near(res_a.y0, 1.0, TOL(1e-14, 1e-6));
}

/* u_h error of the regularised FD solution against Bagnold. */
static double bagnold_reg_error(double eps, int n)
{
    cm_1d_params p = free_params(eps, n);
    assert_int_equal(cm_1d_solve_reg(&p, &work, &res_b), CM_OK);
    assert_int_equal(res_b.status, CM_1D_FLOWING);
    assert_true(res_b.converged);
    double uh = bagnold_u(&p, 1.0);
    return fabs((double)res_b.uh - uh) / fabs(uh);
}

/* As n grows at tiny eps: the FD scheme is the midpoint rule on a rate
 * ~ sqrt(1-y) near the free surface, so the expected order is 3/2. */
static void test_bagnold_regularised_order_n(void **state)
{
    (void)state;
    if (IS_FLOAT_BUILD) {
        skip(); /* errors reach float resolution before the asymptote */
    }
    double e[4];
    int ns[4] = {101, 201, 401, 801};
    for (int k = 0; k < 4; k++) {
        e[k] = bagnold_reg_error(1e-9, ns[k]);
    }
    for (int k = 0; k < 3; k++) {
        double order = log(e[k] / e[k + 1]) / log(2.0);
        print_message("n=%d err=%.3e order=%.3f\n", ns[k + 1], e[k + 1], order);
        assert_true(order > 1.35 && order < 1.75);
    }
}

/* As eps -> 0 at a fine grid: the error decreases to the grid floor. */
static void test_bagnold_regularised_eps(void **state)
{
    (void)state;
    double eps[4] = {1e-1, 1e-2, 1e-3, 1e-4};
    double prev = 1e300;
    for (int k = 0; k < 4; k++) {
        double e = bagnold_reg_error(eps[k], 2001);
        print_message("eps=%.0e err=%.3e\n", eps[k], e);
        assert_true(e < prev);
        prev = e;
    }
    assert_true(prev < TOL(1e-4, 1e-3));
}

/* Regularised -> unregularised (slip top, p_h = 0.25): monotone. */
static void test_reg_to_unreg_slip(void **state)
{
    (void)state;
    cm_1d_params pu = fig9_params(0.25, 0.0, 2001);
    assert_int_equal(cm_1d_solve_unreg(&pu, &res_a), CM_OK);
    assert_int_equal(res_a.status, CM_1D_FLOWING);
    double eps[4] = {1e-1, 1e-2, 1e-3, 1e-4};
    double prev = 1e300;
    for (int k = 0; k < 4; k++) {
        cm_1d_params pr = fig9_params(0.25, eps[k], 2001);
        assert_int_equal(cm_1d_solve_reg(&pr, &work, &res_b), CM_OK);
        assert_int_equal(res_b.status, CM_1D_FLOWING);
        assert_true(res_b.converged);
        double e = fabs((double)(res_b.uh - res_a.uh)) / fabs((double)res_a.uh);
        print_message("eps=%.0e uh=%.8f unreg=%.8f rel.err=%.3e iters=%d\n",
                      eps[k], (double)res_b.uh, (double)res_a.uh, e,
                      res_b.iters);
        assert_true(e < prev);
        prev = e;
    }
    assert_true(prev < 1e-2);
}

/* Independent check of the closed form: composite Gauss-Legendre
 * quadrature of the inverse law (8) through cm_inverse_rate. */
static double quad_piece(const cm_1d_params *p, double y0, double ya,
                         double yb)
{
    static const double gx[3] = {-0.7745966692414834, 0.0, 0.7745966692414834};
    static const double gw[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
    const int m = 4000;
    double sum = 0.0, th = (double)p->theta, h = (yb - ya) / m;
    for (int k = 0; k < m; k++) {
        for (int q = 0; q < 3; q++) {
            double y = ya + h * ((double)k + 0.5 * (1.0 + gx[q]));
            real_t rate;
            real_t tau = (real_t)(sin(th) * (y - y0));
            real_t pr = (real_t)((double)p->ph + cos(th) * (1.0 - y));
            assert_int_equal(cm_inverse_rate(&p->rheo, tau, pr, p->lambda, &rate), 0);
            sum += 0.5 * h * gw[q] * (double)rate;
        }
    }
    return sum;
}

/* Quadrature with the plug edges as break points (the rate has kinks). */
static double quad_uh(const cm_1d_params *p, const cm_1d_result *r)
{
    double y0 = (double)r->y0, y1 = (double)r->y1, y2 = (double)r->y2;
    return quad_piece(p, y0, 0.0, y1) + quad_piece(p, y0, y1, y2) +
           quad_piece(p, y0, y2, 1.0);
}

static void test_closed_form_vs_quadrature(void **state)
{
    (void)state;
    double phs[3] = {0.1, 0.25, 0.6};
    for (int k = 0; k < 3; k++) {
        cm_1d_params p = fig9_params(phs[k], 0.0, 11);
        assert_int_equal(cm_1d_solve_unreg(&p, &res_a), CM_OK);
        assert_int_equal(res_a.status, CM_1D_FLOWING);
        double uq = quad_uh(&p, &res_a);
        print_message("ph=%.2f uh=%.12f quad=%.12f y1=%.4f y2=%.4f\n",
                      phs[k], (double)res_a.uh, uq, (double)res_a.y1,
                      (double)res_a.y2);
        assert_rel_near(res_a.uh, uq, TOL(1e-8, 2e-3), 0.0);
        /* the top condition tau(1) = tau_slip(u_h, p_h) holds */
        assert_double_near(res_a.tau_h, cm_slip_tau(&p.slip, res_a.uh, p.ph),
                           TOL(1e-10, 2e-3));
    }
}

/* Plug edges: |tau| = zeta_s p at y1 and y2 (eq. 15) when inside (0,1). */
static void test_plug_edges(void **state)
{
    (void)state;
    cm_1d_params p = fig9_params(0.6, 0.0, 11);
    assert_int_equal(cm_1d_solve_unreg(&p, &res_a), CM_OK);
    double th = (double)p.theta, zs = (double)p.rheo.zeta_s;
    double ys[2] = {(double)res_a.y1, (double)res_a.y2};
    for (int k = 0; k < 2; k++) {
        double y = ys[k];
        if (y > 0.0 && y < 1.0) {
            double tau = sin(th) * (y - (double)res_a.y0);
            double pr = (double)p.ph + cos(th) * (1.0 - y);
            assert_double_near(fabs(tau), zs * pr, TOL(1e-12, 1e-5));
        }
    }
    assert_true(res_a.y1 <= res_a.y2);
}

/* The smoothed slip law tends to the piecewise condition: with
 * u_omega -> 0 and tau_omega/u_omega -> 0, a slipping top carries
 * tau_h -> zeta_w p_h. */
static void test_slip_to_piecewise(void **state)
{
    (void)state;
    double uw[4] = {1e-1, 1e-2, 1e-3, 1e-4};
    double prev = 1e300;
    for (int k = 0; k < 4; k++) {
        cm_1d_params p = fig9_params(0.1, 0.0, 11);
        p.slip.u_omega = (real_t)uw[k];
        p.slip.tau_omega = (real_t)(uw[k] * uw[k]);
        assert_int_equal(cm_1d_solve_unreg(&p, &res_a), CM_OK);
        assert_int_equal(res_a.status, CM_1D_FLOWING);
        assert_true(res_a.uh < 0);
        double e = fabs((double)res_a.tau_h - (double)(p.slip.zeta_w * p.ph));
        print_message("u_w=%.0e tau_h=%.8f zeta_w p_h=%.8f\n", uw[k],
                      (double)res_a.tau_h, (double)(p.slip.zeta_w * p.ph));
        assert_true(e < prev);
        prev = e;
    }
    assert_true(prev < TOL(1e-3, 2e-3));
}

/* Above the bound (19) the material is locked; just below, it flows. */
static void test_locked_above_bound(void **state)
{
    (void)state;
    cm_1d_params p = fig9_params(0.0, 0.0, 11);
    double th = (double)p.theta, zs = (double)p.rheo.zeta_s;
    double hi = (sin(th) - zs * cos(th)) / (2.0 * zs);
    for (int reg = 0; reg < 2; reg++) {
        p = fig9_params(hi * 1.01, reg ? 1e-2 : 0.0, 51);
        assert_int_equal(cm_1d_solve(&p, &work, &res_a), CM_OK);
        assert_int_equal(res_a.status, CM_1D_LOCKED);
        for (int i = 0; i < p.n; i++) {
            assert_true(res_a.u[i] == 0);
        }
        p = fig9_params(hi * 0.9, reg ? 1e-2 : 0.0, 51);
        assert_int_equal(cm_1d_solve(&p, &work, &res_a), CM_OK);
        assert_int_equal(res_a.status, CM_1D_FLOWING);
    }
}

static void test_bad_params(void **state)
{
    (void)state;
    cm_1d_params p = fig9_params(0.25, 0.0, 2);
    assert_int_equal(cm_1d_solve(&p, &work, &res_a), CM_ERR_CAPACITY);
    p = fig9_params(-0.1, 0.0, 11);
    assert_int_equal(cm_1d_solve(&p, &work, &res_a), CM_ERR_ARG);
    p = fig9_params(0.25, 0.0, 11);
    p.lambda = (real_t)NAN;
    assert_int_equal(cm_1d_solve(&p, &work, &res_a), CM_ERR_ARG);
    p = free_params(0.0, 11);
    p.ph = (real_t)0.1; /* a free surface carries no applied pressure */
    assert_int_equal(cm_1d_solve(&p, &work, &res_a), CM_ERR_ARG);
}

/* The regularised discrete stress is exactly linear (eq. 4a), and
 * velocities are signed: flow toward -x. */
static void test_reg_conservation_and_sign(void **state)
{
    (void)state;
    cm_1d_params p = fig9_params(0.25, 1e-2, 201);
    assert_int_equal(cm_1d_solve_reg(&p, &work, &res_b), CM_OK);
    assert_true(res_b.converged);
    assert_true(res_b.residual < TOL(1e-10, 1e-3));
    for (int i = 1; i < p.n; i++) {
        assert_true(res_b.u[i] <= 0);
        assert_true(isfinite(res_b.u[i]));
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bagnold_unregularised),
        cmocka_unit_test(test_bagnold_regularised_order_n),
        cmocka_unit_test(test_bagnold_regularised_eps),
        cmocka_unit_test(test_reg_to_unreg_slip),
        cmocka_unit_test(test_closed_form_vs_quadrature),
        cmocka_unit_test(test_plug_edges),
        cmocka_unit_test(test_slip_to_piecewise),
        cmocka_unit_test(test_locked_above_bound),
        cmocka_unit_test(test_bad_params),
        cmocka_unit_test(test_reg_conservation_and_sign),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
