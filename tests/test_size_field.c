/* test_size_field.c - particle size transport, eq. (26). */
#include "test_util.h"

#include <string.h>

#define NXM 160
#define NYM 4
#define NN ((NXM + 1) * (NYM + 1))

static real_t uvp[3 * NN], lam_a[NN], lam_b[NN];


static cm_size_grid straight(int nx, int ny)
{
    cm_size_grid g;
    cm_channel ch;
    ch.L = (real_t)3.0;
    ch.h_out = (real_t)1.0; /* h = 1: a straight channel */
    ch.tan_alpha = 0;
    ch.tan_beta = 0;
    assert_int_equal(cm_size_grid_init(&g, nx, ny, &ch, (real_t)0.0, (real_t)0.0), CM_OK);
    return g;
}

static void uniform_flow(const cm_size_grid *g, double U, double p)
{
    for (int k = 0; k < (g->nx + 1) * (g->ny + 1); k++) {
        uvp[3 * k] = (real_t)(-U);
        uvp[3 * k + 1] = 0;
        uvp[3 * k + 2] = (real_t)p;
    }
}

/* Reference: steady lambda(x) from U dlambda/dx = r(x, p, lambda) lambda,
 * lambda(L) = lambda_in, by RK4 in double with fine steps. */
static double r_ref(const cm_crush *c, double x, double p, double lam)
{
    double pc = (double)c->c * (double)c->E_e / 3.14159265358979323846 *
                pow(2.0 * (double)c->s_c / lam, 1.5);
    return (double)c->delta / (4.0 * (double)c->T_c) *
           (1.0 + tanh((double)c->upsilon * (p - pc))) *
           (1.0 - tanh((double)c->psi * (x - (double)c->x_crush)));
}

static double ode_lambda(const cm_crush *c, double U, double p, double L,
                         double xe)
{
    const int m = 20000;
    double h = (xe - L) / m, x = L, lam = (double)c->lambda_in;
    for (int k = 0; k < m; k++) {
        double k1 = r_ref(c, x, p, lam) * lam / U;
        double l2 = lam + 0.5 * h * k1;
        double k2 = r_ref(c, x + 0.5 * h, p, l2) * l2 / U;
        double l3 = lam + 0.5 * h * k2;
        double k3 = r_ref(c, x + 0.5 * h, p, l3) * l3 / U;
        double l4 = lam + h * k3;
        double k4 = r_ref(c, x + h, p, l4) * l4 / U;
        lam += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
        x += h;
    }
    return lam;
}

/* Run to a steady state and return the max nodal error along the base. */
static double steady_error(int nx, double cfl)
{
    cm_size_grid g = straight(nx, 2);
    cm_crush c = ref_crush();
    const double U = 0.3, p = 1.0;
    double dt = cfl * (3.0 / nx) / U;
    int nsteps = (int)(2.0 * 3.0 / U / dt) + 10;
    uniform_flow(&g, U, p);
    int nn = (g.nx + 1) * (g.ny + 1);
    for (int k = 0; k < nn; k++) {
        lam_a[k] = c.lambda_in;
    }
    for (int s = 0; s < nsteps; s++) {
        assert_int_equal(cm_size_step(&g, &c, uvp, (real_t)dt, lam_a, lam_b), CM_OK);
        memcpy(lam_a, lam_b, sizeof(real_t) * (size_t)nn);
    }
    double err = 0.0;
    for (int i = 0; i <= g.nx; i++) {
        double x = 3.0 * i / g.nx;
        double e = fabs((double)lam_a[i * (g.ny + 1)] - ode_lambda(&c, U, p, 3.0, x));
        err = e > err ? e : err;
    }
    return err;
}

static void test_steady_streamline_ode(void **state)
{
    (void)state;
    double e1 = steady_error(32, 0.8), e2 = steady_error(64, 0.8);
    double e3 = steady_error(128, 0.8); /* CM_MAX_NX */
    print_message("max err nx=32 %.3e, 64 %.3e, 128 %.3e; orders %.2f %.2f\n",
                  e1, e2, e3, log(e1 / e2) / log(2.0), log(e2 / e3) / log(2.0));
    assert_true(e3 < 2e-3);
    assert_true(e2 < e1 && e3 < e2);
    assert_true(log(e2 / e3) / log(2.0) > 0.8); /* at least first order */
}

/* Discrete maximum principle on a curved channel with a swirling flow. */
static void test_positivity_and_bounds(void **state)
{
    (void)state;
    cm_size_grid g = straight(24, 4);
    g.chan.h_out = (real_t)0.1;
    cm_crush c = ref_crush();
    int nn = (g.nx + 1) * (g.ny + 1);
    unsigned seed = 12345u;
    double lmax = 0.0;
    for (int k = 0; k < nn; k++) {
        seed = seed * 1103515245u + 12345u;
        double r = (double)(seed >> 8) / 16777216.0;
        uvp[3 * k] = (real_t)(-0.5 + 2.0 * (r - 0.5));
        uvp[3 * k + 1] = (real_t)(0.8 * (r - 0.3));
        uvp[3 * k + 2] = (real_t)(3.0 * r);
        lam_a[k] = (real_t)(0.02 + 0.3 * r);
        lmax = (double)lam_a[k] > lmax ? (double)lam_a[k] : lmax;
    }
    lmax = lmax > (double)c.lambda_in ? lmax : (double)c.lambda_in;
    for (int s = 0; s < 50; s++) {
        assert_int_equal(cm_size_step(&g, &c, uvp, (real_t)0.05, lam_a, lam_b), CM_OK);
        for (int k = 0; k < nn; k++) {
            assert_true(lam_b[k] > 0);
            assert_true((double)lam_b[k] <= lmax);
        }
        memcpy(lam_a, lam_b, sizeof(real_t) * (size_t)nn);
    }
}

/* No crushing (delta = 0): pure advection of the inlet value. */
static void test_no_crushing_is_pure_transport(void **state)
{
    (void)state;
    cm_size_grid g = straight(30, 3);
    cm_crush c = ref_crush();
    c.delta = 0;
    assert_double_near(cm_size_rate(&c, (real_t)1.0, (real_t)2.0, (real_t)0.05), 0.0, 0.0);
    uniform_flow(&g, 0.5, 1.0);
    int nn = (g.nx + 1) * (g.ny + 1);
    for (int k = 0; k < nn; k++) {
        lam_a[k] = (real_t)0.05;
    }
    for (int s = 0; s < 800; s++) {
        assert_int_equal(cm_size_step(&g, &c, uvp, (real_t)0.05, lam_a, lam_b), CM_OK);
        for (int k = 0; k < nn; k++) { /* between initial and inflow value */
            assert_true(lam_b[k] >= (real_t)0.05 && lam_b[k] <= c.lambda_in);
        }
        memcpy(lam_a, lam_b, sizeof(real_t) * (size_t)nn);
    }
    /* after 40 time units (transit L/U = 6; the numerically diffused
     * front decays) everything is inflow material */
    for (int k = 0; k < nn; k++) {
        assert_double_near(lam_a[k], c.lambda_in, TOL(1e-10, 1e-6));
    }
}

static void test_rate_formula(void **state)
{
    (void)state;
    cm_crush c = ref_crush();
    double x = 1.3, p = 0.9, lam = 0.04;
    assert_double_near(cm_size_rate(&c, (real_t)x, (real_t)p, (real_t)lam),
                       r_ref(&c, x, p, lam), TOL(1e-14, 1e-6));
}

static void test_bad_args(void **state)
{
    (void)state;
    cm_size_grid g = straight(30, 3);
    cm_crush c = ref_crush();
    uniform_flow(&g, 0.5, 1.0);
    assert_int_equal(cm_size_step(&g, &c, uvp, 0, lam_a, lam_b), CM_ERR_ARG);
    assert_int_equal(cm_size_step(&g, &c, uvp, (real_t)0.1, lam_a, lam_a), CM_ERR_ARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_steady_streamline_ode),
        cmocka_unit_test(test_positivity_and_bounds),
        cmocka_unit_test(test_no_crushing_is_pure_transport),
        cmocka_unit_test(test_rate_formula),
        cmocka_unit_test(test_bad_args),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
