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

/* nsteps sub-stepped steps of the nodal field lam_a in the flow uvp. */
static void run_steps(const cm_size_grid *g, const cm_crush *c, double dt,
                      int nsub, int nsteps)
{
    const int nn = (g->nx + 1) * (g->ny + 1);
    for (int s = 0; s < nsteps; s++) {
        assert_int_equal(cm_size_step_sub(g, c, uvp, (real_t)dt, nsub, lam_a,
                                          lam_b),
                         CM_OK);
        memcpy(lam_a, lam_b, sizeof(real_t) * (size_t)nn);
    }
}

/* Run to a steady state with nsub sub-steps per step and return the max
 * nodal error along the base. */
static double steady_error_sub(int nx, double cfl, int nsub)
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
    run_steps(&g, &c, dt, nsub, nsteps);
    double err = 0.0;
    for (int i = 0; i <= g.nx; i++) {
        double x = 3.0 * i / g.nx;
        double e = fabs((double)lam_a[i * (g.ny + 1)] - ode_lambda(&c, U, p, 3.0, x));
        err = e > err ? e : err;
    }
    return err;
}

static double steady_error(int nx, double cfl)
{
    return steady_error_sub(nx, cfl, 1);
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

/* The reaction along a streamline at Courant number 3.2 against the same
 * streamline ODE: one step per tick freezes the rate at the arrival node
 * over 3.2 cells; 4 sub-steps of Courant 0.8 keep the error of the
 * Courant 0.8 run (the same mesh). */
static void test_substeps_reaction_streamline(void **state)
{
    (void)state;
    double e_small = steady_error_sub(64, 0.8, 1);
    double e_one = steady_error_sub(64, 3.2, 1);
    double e_sub = steady_error_sub(64, 3.2, 4);
    print_message("steady streamline nx=64: C 0.8 %.3e, C 3.2 one step "
                  "%.3e, C 3.2 4 sub-steps %.3e\n",
                  e_small, e_one, e_sub);
    assert_true(e_one > 2.0 * e_small); /* a single step degrades */
    assert_true(e_sub < 1.5 * e_small); /* the sub-steps do not */
}

/* Accelerating flow u = -(u0 + k (L - x)), v = 0 (a speed s = -u growing
 * toward the outlet, ds/dt = k s along a path): the exact foot after time
 * T has s* = s exp(-k T), so a size linear in x stays linear, and the
 * bilinear interpolation of u and lambda is exact.  What is left is the
 * error of the characteristics alone: the midpoint rule gives
 * s (1 - z + z^2/2) per step, z = k dt, against s exp(-z). */
static double accel_error(int nsteps, double dt, int nsub, int nx)
{
    cm_size_grid g = straight(nx, 2);
    cm_crush c = ref_crush();
    const double u0 = 0.2, k = 4.0, L = 3.0, a = 0.05, b = 0.02;
    const double T = nsteps * dt;
    c.delta = 0; /* pure transport */
    c.lambda_in = (real_t)(a + b * L);
    for (int i = 0; i <= g.nx; i++) {
        for (int j = 0; j <= g.ny; j++) {
            double x = L * i / g.nx;
            int n = i * (g.ny + 1) + j;
            uvp[3 * n] = (real_t)(-(u0 + k * (L - x)));
            uvp[3 * n + 1] = 0;
            uvp[3 * n + 2] = 1;
            lam_a[n] = (real_t)(a + b * x);
        }
    }
    run_steps(&g, &c, dt, nsub, nsteps);
    double err = 0.0;
    for (int i = 0; i <= g.nx; i++) {
        double x = L * i / g.nx;
        double s_star = (u0 + k * (L - x)) * exp(-k * T);
        double x_star = L - (s_star - u0) / k;
        if (x > 2.0) {
            continue; /* these feet (and their stencils) reach the inlet */
        }
        for (int j = 0; j <= g.ny; j++) {
            double e = fabs((double)lam_a[i * (g.ny + 1) + j] - (a + b * x_star));
            err = e > err ? e : err;
        }
    }
    return err;
}

static void test_substeps_accelerating_characteristics(void **state)
{
    (void)state;
    /* nx = 32: cells of 3/32; speed 12.2 at the outlet, dt = 0.025:
     * Courant 3.25 there; z = k dt = 0.1; T = 0.25 */
    double e_one = accel_error(10, 0.025, 1, 32);
    double e_sub = accel_error(10, 0.025, 4, 32);
    double e_fine = accel_error(40, 0.025 / 4.0, 1, 32); /* Courant 0.81 */
    double e_half = accel_error(20, 0.025 / 2.0, 1, 32); /* Courant 1.63 */
    print_message("accelerating flow, max error: C 3.25 one step %.3e, "
                  "4 sub-steps %.3e; dt/4 one step %.3e; dt/2 one step "
                  "%.3e\n", e_one, e_sub, e_fine, e_half);
    /* the midpoint rule's global error z^2/6 k T s per unit: n sub-steps
     * of z/n divide it by n^2 (4: 16), as the run at dt/4 does */
    assert_true(e_one > 10.0 * e_sub);
    assert_double_near(e_sub, e_fine, 1e-3 * e_fine + TOL(1e-15, 1e-6));
    assert_double_near(e_half / e_sub, 4.0, 0.2); /* second order: (2)^2 */
}

/* n = 1 is the one-step scheme to the bit; n outside 1..capacity is an
 * argument error. */
static void test_substeps_one_is_the_step(void **state)
{
    (void)state;
    cm_size_grid g = straight(24, 4);
    g.chan.h_out = (real_t)0.1;
    cm_crush c = ref_crush();
    int nn = (g.nx + 1) * (g.ny + 1);
    static real_t lam_c[NN];
    unsigned seed = 777u;
    for (int k = 0; k < nn; k++) {
        seed = seed * 1103515245u + 12345u;
        double r = (double)(seed >> 8) / 16777216.0;
        uvp[3 * k] = (real_t)(-1.5 + 2.0 * (r - 0.5));
        uvp[3 * k + 1] = (real_t)(0.8 * (r - 0.3));
        uvp[3 * k + 2] = (real_t)(3.0 * r);
        lam_a[k] = (real_t)(0.02 + 0.3 * r);
    }
    assert_int_equal(cm_size_step(&g, &c, uvp, (real_t)0.2, lam_a, lam_b), CM_OK);
    assert_int_equal(cm_size_step_sub(&g, &c, uvp, (real_t)0.2, 1, lam_a, lam_c),
                     CM_OK);
    assert_memory_equal(lam_b, lam_c, sizeof(real_t) * (size_t)nn);
    assert_int_equal(cm_size_step_sub(&g, &c, uvp, (real_t)0.2, 0, lam_a, lam_c),
                     CM_ERR_ARG);
    assert_int_equal(cm_size_step_sub(&g, &c, uvp, (real_t)0.2,
                                      CM_SIZE_MAX_SUBSTEPS + 1, lam_a, lam_c),
                     CM_ERR_ARG);
    /* every count keeps the discrete maximum principle */
    double lmax = (double)c.lambda_in;
    for (int k = 0; k < nn; k++) {
        lmax = (double)lam_a[k] > lmax ? (double)lam_a[k] : lmax;
    }
    for (int n = 1; n <= CM_SIZE_MAX_SUBSTEPS; n++) {
        assert_int_equal(cm_size_step_sub(&g, &c, uvp, (real_t)0.2, n, lam_a,
                                          lam_c),
                         CM_OK);
        for (int k = 0; k < nn; k++) {
            assert_true(lam_c[k] > 0 && (double)lam_c[k] <= lmax);
        }
    }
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
        cmocka_unit_test(test_substeps_reaction_streamline),
        cmocka_unit_test(test_substeps_accelerating_characteristics),
        cmocka_unit_test(test_substeps_one_is_the_step),
        cmocka_unit_test(test_positivity_and_bounds),
        cmocka_unit_test(test_no_crushing_is_pure_transport),
        cmocka_unit_test(test_rate_formula),
        cmocka_unit_test(test_bad_args),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
