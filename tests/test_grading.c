/* test_grading.c - feed gradings, size classes, product grading (issue 22,
 * docs/grading.md). */
#include "test_util.h"

#include "lib_int.h"

#include <string.h>

#define NXM 128
#define NYM 2
#define NN ((NXM + 1) * (NYM + 1))
#define KT 5

static cm_model model, copy, other;
static real_t uvp[3 * NN];
static real_t lam_a[KT * NN], lam_b[KT * NN], w_a[KT * NN], w_b[KT * NN];
static real_t one_a[NN], one_b[NN];


static cm_size_grid straight(int nx, int ny)
{
    cm_size_grid g;
    cm_channel ch = {(real_t)3.0, (real_t)1.0, 0, 0};
    assert_int_equal(cm_size_grid_init(&g, nx, ny, &ch, (real_t)0.0,
                                       (real_t)0.0),
                     CM_OK);
    return g;
}

static unsigned rnd_state = 12345u;
static double rnd(void)
{
    rnd_state = rnd_state * 1103515245u + 12345u;
    return (double)(rnd_state >> 8) / 16777216.0;
}

/* ---- gradings -------------------------------------------------------- */
static double frac_sum(const cm_grading *g)
{
    double s = 0.0;
    for (int k = 0; k < g->K; k++) {
        s += (double)g->frac[k];
    }
    return s;
}

static void test_builders_and_check(void **state)
{
    (void)state;
    cm_grading g;
    const real_t r2 = (real_t)sqrt(2.0);
    assert_int_equal(cm_grading_rosin_rammler(&g, 8, (real_t)0.2, r2,
                                              (real_t)0.1, (real_t)2.0),
                     CM_OK);
    assert_int_equal(g.K, 8);
    assert_double_near(frac_sum(&g), 1.0, TOL(1e-14, 1e-6));
    assert_double_near(g.sieve[8], (real_t)0.2, 0.0);
    assert_double_near(g.sieve[0], 0.2 / 16.0, TOL(1e-15, 1e-8));
    /* class 3 of Rosin-Rammler: P(d_4) - P(d_3), d_k = 0.2 2^((k-8)/2) */
    double d3 = 0.2 * pow(2.0, -2.5), d4 = 0.2 * pow(2.0, -2.0);
    assert_double_near(g.frac[3], exp(-pow(d3 / 0.1, 2)) - exp(-pow(d4 / 0.1, 2)),
                       TOL(1e-14, 1e-6));
    assert_int_equal(cm_grading_ggs(&g, 4, (real_t)0.1, (real_t)2.0,
                                    (real_t)0.1, (real_t)1.0),
                     CM_OK);
    /* GGS m = 1 on an octave series: 1/16 + 1/16, 1/8, 1/4, 1/2 */
    assert_double_near(g.frac[0], 0.125, TOL(1e-15, 1e-7));
    assert_double_near(g.frac[3], 0.5, TOL(1e-15, 1e-7));
    const real_t s[4] = {(real_t)0.01, (real_t)0.02, (real_t)0.04, (real_t)0.08};
    const real_t pct[4] = {(real_t)5, (real_t)30, (real_t)70, (real_t)100};
    assert_int_equal(cm_grading_from_table(&g, 4, s, pct), CM_OK);
    assert_int_equal(g.K, 3);
    assert_double_near(g.frac[0], 0.30, TOL(1e-15, 1e-7));
    assert_double_near(g.frac[1], 0.40, TOL(1e-15, 1e-7));
    assert_double_near(g.frac[2], 0.30, TOL(1e-15, 1e-7));
    /* refusals name the parameter */
    const real_t bad_s[4] = {(real_t)0.01, (real_t)0.04, (real_t)0.02, (real_t)0.08};
    assert_int_equal(cm_grading_from_table(&g, 4, bad_s, pct),
                     CM_ERR_PARAM_BASE - CM_PAR_FEED_SIEVE);
    const real_t bad_p[4] = {(real_t)5, (real_t)30, (real_t)20, (real_t)100};
    assert_int_equal(cm_grading_from_table(&g, 4, s, bad_p),
                     CM_ERR_PARAM_BASE - CM_PAR_FEED_FRAC);
    assert_int_equal(cm_grading_from_table(&g, 1, s, pct),
                     CM_ERR_PARAM_BASE - CM_PAR_FEED_K);
    assert_int_equal(cm_grading_from_table(&g, 4, s, pct), CM_OK);
    g.frac[1] = (real_t)0.5; /* sum 1.1 */
    int rc = cm_grading_check(&g);
    assert_int_equal(rc, CM_ERR_PARAM_BASE - CM_PAR_FEED_FRAC);
    assert_string_equal(cm_param_name(rc), "feed_frac");
    g.frac[1] = (real_t)0.4;
    g.sieve[3] = (real_t)2.0; /* beyond the inlet gap */
    assert_int_equal(cm_grading_check(&g), CM_ERR_PARAM_BASE - CM_PAR_FEED_SIEVE);
    g.K = CM_GRADING_MAX_K + 1;
    assert_int_equal(cm_grading_check(&g), CM_ERR_PARAM_BASE - CM_PAR_FEED_K);
}

/* P80 of a known distribution.  Log-uniform on [a, b]: P(d) = ln(d/a) /
 * ln(b/a) is linear in log d, so log-linear interpolation is exact and
 * P80 = a (b/a)^0.8.  Rosin-Rammler on the sqrt(2) series: P80 =
 * x63 (-ln 0.2)^(1/n), within the interpolation error of the series. */
static void test_p80_known(void **state)
{
    (void)state;
    real_t s[9], pct[9];
    const double a = 0.01, b = 0.3;
    for (int i = 0; i < 9; i++) {
        s[i] = (real_t)(a * pow(b / a, i / 8.0));
        pct[i] = (real_t)(100.0 * log((double)s[i] / a) / log(b / a));
    }
    double p80 = a * pow(b / a, 0.8), p10 = a * pow(b / a, 0.1);
    assert_rel_near(cm_grading_pvalue(s, pct, 9, (real_t)80), p80,
                    TOL(1e-12, 1e-5), 0);
    assert_rel_near(cm_grading_pvalue(s, pct, 9, (real_t)10), p10,
                    TOL(1e-12, 1e-5), 0);
    /* through the feed: the table's own curve, evaluated on its sieves */
    cm_grading g;
    pct[0] = 0;
    pct[8] = 100;
    assert_int_equal(cm_grading_from_table(&g, 9, s, pct), CM_OK);
    real_t back[9];
    cm_grading_feed_passing(&g, s, 9, back);
    for (int i = 0; i < 9; i++) {
        assert_double_near(back[i], pct[i], TOL(1e-11, 1e-4));
    }
    assert_rel_near(cm_grading_pvalue(s, back, 9, (real_t)80), p80,
                    TOL(1e-12, 1e-5), 0);
    /* Rosin-Rammler, 16 classes */
    const double x63 = 0.1, n = 1.5;
    assert_int_equal(cm_grading_rosin_rammler(&g, 16, (real_t)0.4,
                                              (real_t)sqrt(2.0), (real_t)x63,
                                              (real_t)n),
                     CM_OK);
    real_t ps[17];
    cm_grading_feed_passing(&g, g.sieve, 17, ps);
    double rr80 = x63 * pow(-log(0.2), 1.0 / n);
    double got = (double)cm_grading_pvalue(g.sieve, ps, 17, (real_t)80);
    print_message("Rosin-Rammler P80 %.6f, exact %.6f (%.3f %%)\n", got, rr80,
                  100.0 * (got / rr80 - 1.0));
    assert_rel_near(got, rr80, 0.01, 0);
    /* clipped at the series' ends */
    assert_double_near(cm_grading_pvalue(s, pct, 9, (real_t)0), s[0], 0);
    assert_double_near(cm_grading_pvalue(s, pct, 9, (real_t)101), s[8], 0);
}

/* The breakage function of the t10 family: B(1/10) = t10, B(1) = 1, and
 * the progeny matrix's columns sum to 1. */
static void test_breakage_function(void **state)
{
    (void)state;
    assert_double_near(cm_breakage_B((real_t)0.1, (real_t)0.2), 0.2,
                       TOL(1e-15, 1e-7));
    assert_double_near(cm_breakage_B((real_t)1.0, (real_t)0.2), 1.0, 0);
    assert_double_near(cm_breakage_B((real_t)0.5, (real_t)0.2),
                       pow(0.5, -log10(0.2)), TOL(1e-15, 1e-7));
    cm_grading g;
    static real_t brk[CM_GRADING_MAX_K][CM_GRADING_MAX_K];
    assert_int_equal(cm_grading_rosin_rammler(&g, 10, (real_t)0.2,
                                              (real_t)sqrt(2.0), (real_t)0.1,
                                              (real_t)2.0),
                     CM_OK);
    cm__breakage_matrix(&g, (real_t)0.3, brk);
    for (int j = 0; j < g.K; j++) {
        double s = 0.0;
        for (int i = 0; i < g.K; i++) {
            assert_true(brk[i][j] >= 0);
            if (i > j) {
                assert_true(brk[i][j] == 0); /* no grain grows */
            }
            s += (double)brk[i][j];
        }
        assert_double_near(s, 1.0, TOL(1e-15, 1e-6));
    }
}

/* ---- per-class transport --------------------------------------------- */
static cm_class_step classes(int K, const real_t *lin, const real_t *win)
{
    cm_class_step cs = {K, NN, 0, lin, win, NULL, lam_a, w_a, lam_b, w_b};
    return cs;
}

static void swirl(const cm_size_grid *g)
{
    for (int k = 0; k < (g->nx + 1) * (g->ny + 1); k++) {
        double r = rnd();
        uvp[3 * k] = (real_t)(-0.5 + 2.0 * (r - 0.5));
        uvp[3 * k + 1] = (real_t)(0.8 * (r - 0.3));
        uvp[3 * k + 2] = (real_t)(3.0 * r);
    }
}

/* One class is the one-size step, to the bit, on a random flow. */
static void test_one_class_is_one_size(void **state)
{
    (void)state;
    cm_size_grid g = straight(24, 2);
    g.chan.h_out = (real_t)0.3;
    cm_crush c = ref_crush();
    const int nn = 25 * 3;
    const real_t lin[1] = {c.lambda_in}, win[1] = {1};
    swirl(&g);
    for (int k = 0; k < nn; k++) {
        one_a[k] = lam_a[k] = (real_t)(0.02 + 0.2 * rnd());
        w_a[k] = 1;
    }
    cm_class_step cs = classes(1, lin, win);
    for (int s = 0; s < 40; s++) {
        assert_int_equal(cm_size_step(&g, &c, uvp, (real_t)0.05, one_a, one_b),
                         CM_OK);
        assert_int_equal(cm_size_step_classes(&g, &c, uvp, (real_t)0.05, &cs),
                         CM_OK);
        assert_int_equal(memcmp(one_b, lam_b, sizeof(real_t) * (size_t)nn), 0);
        memcpy(one_a, one_b, sizeof(real_t) * (size_t)nn);
        memcpy(lam_a, lam_b, sizeof lam_a);
        memcpy(w_a, w_b, sizeof w_a);
    }
}

/* Sum of the mass fractions at every node after many steps on a random
 * flow: 1 to round-off, in both modes (transport alone and with one
 * breakage step per tick). */
static double mass_drift(int breakage)
{
    cm_size_grid g = straight(24, 2);
    g.chan.h_out = (real_t)0.3;
    cm_crush c = ref_crush();
    cm_grading gr;
    static real_t brk[CM_GRADING_MAX_K][CM_GRADING_MAX_K];
    const int nn = 25 * 3;
    real_t lin[KT], win[KT];
    assert_int_equal(cm_grading_rosin_rammler(&gr, KT, (real_t)0.2,
                                              (real_t)sqrt(2.0), (real_t)0.1,
                                              (real_t)2.0),
                     CM_OK);
    cm__breakage_matrix(&gr, (real_t)0.2, brk);
    for (int k = 0; k < KT; k++) {
        lin[k] = cm_grading_size(&gr, k);
        win[k] = gr.frac[k];
    }
    swirl(&g);
    for (int i = 0; i < nn; i++) { /* random fractions summing to 1 */
        double s = 0.0, r[KT];
        for (int k = 0; k < KT; k++) {
            r[k] = rnd();
            s += r[k];
        }
        for (int k = 0; k < KT; k++) {
            w_a[k * NN + i] = (real_t)(r[k] / s);
            lam_a[k * NN + i] = lin[k];
        }
    }
    cm_class_step cs = classes(KT, lin, win);
    cs.fixed_sizes = breakage;
    cs.brk = breakage ? &brk[0][0] : NULL;
    double worst = 0.0;
    for (int s = 0; s < 200; s++) {
        assert_int_equal(cm_size_step_classes(&g, &c, uvp, (real_t)0.05, &cs),
                         CM_OK);
        memcpy(lam_a, lam_b, sizeof lam_a);
        memcpy(w_a, w_b, sizeof w_a);
    }
    for (int i = 0; i < nn; i++) {
        double sum = 0.0;
        for (int k = 0; k < KT; k++) {
            assert_true(w_a[k * NN + i] >= 0);
            sum += (double)w_a[k * NN + i];
        }
        worst = fabs(sum - 1.0) > worst ? fabs(sum - 1.0) : worst;
    }
    return worst;
}

static void test_mass_conservation(void **state)
{
    (void)state;
    double e0 = mass_drift(0), e1 = mass_drift(1);
    print_message("sum of fractions - 1 after 200 steps: paper %.3g, t10 %.3g\n",
                  e0, e1);
    assert_true(e0 <= TOL(1e-12, 1e-5));
    assert_true(e1 <= TOL(1e-12, 1e-5));
}

/* Reference: the steady size along the straight streamline of a steady
 * flow u = -U, v = 0, p = p0 + p1 x: U d lambda/dx = r(x, p(x), lambda)
 * lambda from lambda(L) = lambda_k (eq. 26), RK4 in double. */
static double rate_ref(const cm_crush *c, double x, double p, double lam)
{
    double pc = (double)c->c * (double)c->E_e / 3.14159265358979323846 *
                pow(2.0 * (double)c->s_c / lam, 1.5); /* eq. (27) */
    return (double)c->delta / (4.0 * (double)c->T_c) *
           (1.0 + tanh((double)c->upsilon * (p - pc))) *
           (1.0 - tanh((double)c->psi * (x - (double)c->x_crush)));
}

static double ode(const cm_crush *c, double U, double p0, double p1,
                  double lam, double xe)
{
    const int m = 20000;
    double h = (xe - 3.0) / m, x = 3.0;
    for (int k = 0; k < m; k++) {
        double xm = x + 0.5 * h, xn = x + h;
        double k1 = rate_ref(c, x, p0 + p1 * x, lam) * lam / U;
        double l2 = lam + 0.5 * h * k1;
        double k2 = rate_ref(c, xm, p0 + p1 * xm, l2) * l2 / U;
        double l3 = lam + 0.5 * h * k2;
        double k3 = rate_ref(c, xm, p0 + p1 * xm, l3) * l3 / U;
        double l4 = lam + h * k3;
        double k4 = rate_ref(c, xn, p0 + p1 * xn, l4) * l4 / U;
        lam += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
        x = xn;
    }
    return lam;
}

/* Max relative nodal error of each class along the base, steady state. */
static double streamline_error(int nx)
{
    cm_size_grid g = straight(nx, NYM);
    cm_crush c = ref_crush();
    const double U = 0.3, p0 = 0.2, p1 = 0.5, dt = 0.8 * (3.0 / nx) / U;
    const real_t lin[3] = {(real_t)0.3, (real_t)0.1, (real_t)0.02};
    const real_t win[3] = {(real_t)0.2, (real_t)0.5, (real_t)0.3};
    const int nn = (nx + 1) * (NYM + 1);
    for (int k = 0; k < nn; k++) {
        real_t x, y;
        cm_size_node_xy(&g, k / (NYM + 1), k % (NYM + 1), &x, &y);
        uvp[3 * k] = (real_t)-U;
        uvp[3 * k + 1] = 0;
        uvp[3 * k + 2] = (real_t)(p0 + p1 * (double)x);
        for (int j = 0; j < 3; j++) {
            lam_a[j * NN + k] = lin[j];
            w_a[j * NN + k] = win[j];
        }
    }
    cm_class_step cs = classes(3, lin, win);
    int nsteps = (int)(2.0 * 3.0 / U / dt) + 10;
    for (int s = 0; s < nsteps; s++) {
        assert_int_equal(cm_size_step_classes(&g, &c, uvp, (real_t)dt, &cs),
                         CM_OK);
        memcpy(lam_a, lam_b, sizeof lam_a);
        memcpy(w_a, w_b, sizeof w_a);
    }
    double err = 0.0;
    for (int j = 0; j < 3; j++) {
        for (int i = 0; i <= nx; i++) {
            double ref = ode(&c, U, p0, p1, (double)lin[j], 3.0 * i / nx);
            double e = fabs((double)lam_a[j * NN + i * (NYM + 1)] / ref - 1.0);
            err = e > err ? e : err;
            /* the fraction is carried unchanged */
            assert_double_near(w_a[j * NN + i * (NYM + 1)], win[j], 0);
        }
    }
    return err;
}

static void test_classes_follow_eq26(void **state)
{
    (void)state;
    double e1 = streamline_error(32), e2 = streamline_error(64);
    double e3 = streamline_error(NXM);
    print_message("classes along a streamline: max rel err nx=32 %.3e, 64 "
                  "%.3e, 128 %.3e\n", e1, e2, e3);
    assert_true(e3 < 1e-2);
    assert_true(e2 < e1 && e3 < e2);
}

/* Constant selection rate (Upsilon = psi = 0: S = delta/(4 T_c)), feed and
 * field all in the top class, one breakage step: class i < top holds
 * b_i,top (1 - exp(-S dt)), the top 1 - (1 - b_top,top)(1 - exp(-S dt)),
 * with b from B(xi) = xi^(-log10 t10) computed here. */
static void test_one_breakage_step(void **state)
{
    (void)state;
    cm_size_grid g = straight(12, 2);
    cm_crush c = ref_crush();
    c.upsilon = 0;
    c.psi = 0;
    cm_grading gr;
    static real_t brk[CM_GRADING_MAX_K][CM_GRADING_MAX_K];
    const double t10 = 0.25, dt = 0.4;
    assert_int_equal(cm_grading_rosin_rammler(&gr, KT, (real_t)0.2,
                                              (real_t)sqrt(2.0), (real_t)0.1,
                                              (real_t)2.0),
                     CM_OK);
    cm__breakage_matrix(&gr, (real_t)t10, brk);
    real_t lin[KT], win[KT] = {0, 0, 0, 0, 1};
    const int nn = 13 * 3;
    for (int k = 0; k < KT; k++) {
        lin[k] = cm_grading_size(&gr, k);
    }
    for (int i = 0; i < nn; i++) {
        uvp[3 * i] = (real_t)-0.3;
        uvp[3 * i + 1] = 0;
        uvp[3 * i + 2] = (real_t)rnd();
        for (int k = 0; k < KT; k++) {
            w_a[k * NN + i] = win[k];
            lam_a[k * NN + i] = lin[k];
        }
    }
    cm_class_step cs = classes(KT, lin, win);
    cs.fixed_sizes = 1;
    cs.brk = &brk[0][0];
    assert_int_equal(cm_size_step_classes(&g, &c, uvp, (real_t)dt, &cs), CM_OK);
    const double S = 4.5 / (4.0 * 7.0), broken = 1.0 - exp(-S * dt);
    const double gam = -log10(t10), top = sqrt((double)gr.sieve[4] * (double)gr.sieve[5]);
    for (int i = 0; i < 12 * 3; i++) { /* the inlet column is the feed */
        double below = 0.0;
        for (int k = 0; k < KT - 1; k++) {
            double hi = pow((double)gr.sieve[k + 1] / top, gam);
            double lo = k == 0 ? 0.0 : pow((double)gr.sieve[k] / top, gam);
            assert_double_near(w_b[k * NN + i], (hi - lo) * broken,
                               TOL(1e-14, 1e-6));
            below += hi - lo;
        }
        assert_double_near(w_b[(KT - 1) * NN + i], 1.0 - below * broken,
                           TOL(1e-14, 1e-6));
    }
}

/* ---- the model ------------------------------------------------------- */
static cm_model_params graded_params(int K)
{
    cm_model_params prm = small_params();
    assert_int_equal(cm_grading_rosin_rammler(&prm.feed, K, (real_t)0.2,
                                              (real_t)sqrt(2.0), (real_t)0.1,
                                              (real_t)2.0),
                     CM_OK);
    return prm;
}

static void run(cm_model *m, int n, cm_outputs *o)
{
    for (int k = 1; k <= n; k++) {
        real_t ph = cm_stroke_ph((real_t)0.7, (real_t)1.2, (real_t)1.0,
                                 m->out.t + m->prm.dt);
        assert_int_equal(cm_model_step(m, ph, o), CM_OK);
    }
}

/* A model with one class runs today's one-size model to the bit. */
static void test_model_one_class(void **state)
{
    (void)state;
    cm_model_params p0 = small_params(), p1 = small_params();
    cm_outputs o0, o1;
    p1.feed.K = 1;
    p1.feed.sieve[0] = (real_t)0.08;
    p1.feed.sieve[1] = (real_t)0.125;
    p1.feed.frac[0] = 1;
    p0.crush.lambda_in = p1.crush.lambda_in = cm_grading_size(&p1.feed, 0);
    p0.flow.channel.h_out = p1.flow.channel.h_out = p0.crush.lambda_in;
    assert_int_equal(cm_model_init(&model, &p0, (real_t)0.7), CM_OK);
    assert_int_equal(cm_model_init(&other, &p1, (real_t)0.7), CM_OK);
    run(&model, 60, &o0);
    run(&other, 60, &o1);
    int n = model.flow.mesh.nnode;
    assert_int_equal(memcmp(model.flow.lambda, other.flow.lambda,
                            sizeof(real_t) * (size_t)n), 0);
    assert_true(o0.Q_out == o1.Q_out && o0.lambda_out_flux == o1.lambda_out_flux);
    assert_int_equal(o0.grading_k, 0);
    assert_int_equal(o1.grading_k, 1);
    assert_true(o0.P80 == 0 && o1.P80 > 0);
}

static void assert_curve_ok(const cm_outputs *o)
{
    for (int i = 0; i < CM_GRADING_NSIEVE; i++) {
        assert_true(o->passing_pct[i] >= 0 && o->passing_pct[i] <= 100);
        assert_true(i == 0 || o->passing_pct[i] >= o->passing_pct[i - 1]);
        assert_true(i == 0 || o->sieve[i] > o->sieve[i - 1]);
    }
    assert_double_near(o->passing_pct[CM_GRADING_NSIEVE - 1], 100.0,
                       TOL(1e-10, 1e-3));
    assert_true(o->P10 <= o->P50 && o->P50 <= o->P80);
}

/* Product curves are monotone, the classes crush the product below the
 * feed, and without crushing the product is the feed. */
static void test_model_product_grading(void **state)
{
    (void)state;
    cm_model_params prm = graded_params(8);
    cm_outputs o;
    for (int mode = 0; mode <= 1; mode++) {
        prm.breakage = mode;
        assert_int_equal(cm_model_init(&model, &prm, (real_t)0.7), CM_OK);
        run(&model, 80, &o);
        assert_curve_ok(&o);
        print_message("mode %d: P10 %.5f P50 %.5f P80 %.5f F80 %.5f RR %.3f\n",
                      mode, (double)o.P10, (double)o.P50, (double)o.P80,
                      (double)o.F80, (double)o.reduction_ratio);
        assert_true(o.reduction_ratio > 1.0);
        assert_true(o.status == CM_STEP_OK);
    }
    prm.breakage = 0;
    prm.crush.delta = 0;
    assert_int_equal(cm_model_init(&model, &prm, (real_t)0.7), CM_OK);
    run(&model, 10, &o);
    assert_curve_ok(&o);
    real_t feed[CM_GRADING_NSIEVE];
    cm_grading_feed_passing(&prm.feed, o.sieve, CM_GRADING_NSIEVE, feed);
    for (int i = 0; i < CM_GRADING_NSIEVE; i++) {
        assert_double_near(o.passing_pct[i], feed[i], TOL(1e-10, 1e-3));
    }
    assert_double_near(o.reduction_ratio, 1.0, TOL(1e-10, 1e-4));
}

/* A bad feed update is refused, naming the parameter, and leaves the
 * model untouched; a good one enters at the inlet. */
static void test_set_feed(void **state)
{
    (void)state;
    cm_model_params prm = graded_params(4);
    cm_outputs o;
    assert_int_equal(cm_model_init(&model, &prm, (real_t)0.7), CM_OK);
    run(&model, 5, &o);
    memcpy(&copy, &model, sizeof model);
    cm_grading g = prm.feed;
    g.frac[2] = (real_t)-0.1;
    int rc = cm_model_set_feed(&model, &g);
    assert_int_equal(rc, CM_ERR_PARAM_BASE - CM_PAR_FEED_FRAC);
    assert_string_equal(cm_param_name(rc), "feed_frac");
    assert_int_equal(memcmp(&copy, &model, sizeof model), 0);
    g = prm.feed;
    g.sieve[2] = g.sieve[1];
    rc = cm_model_set_feed(&model, &g);
    assert_string_equal(cm_param_name(rc), "feed_sieve");
    assert_int_equal(memcmp(&copy, &model, sizeof model), 0);
    assert_int_equal(cm_grading_rosin_rammler(&g, 5, (real_t)0.2,
                                              (real_t)sqrt(2.0), (real_t)0.1,
                                              (real_t)2.0),
                     CM_OK);
    rc = cm_model_set_feed(&model, &g);
    assert_string_equal(cm_param_name(rc), "feed_K");
    assert_int_equal(memcmp(&copy, &model, sizeof model), 0);
    assert_int_equal(cm_model_set_feed(&model, NULL), CM_ERR_ARG);
    /* a coarser feed: accepted, F80 follows */
    assert_int_equal(cm_grading_rosin_rammler(&g, 4, (real_t)0.3,
                                              (real_t)sqrt(2.0), (real_t)0.15,
                                              (real_t)2.0),
                     CM_OK);
    assert_int_equal(cm_model_set_feed(&model, &g), CM_OK);
    run(&model, 1, &o);
    assert_true(o.F80 > copy.out.F80);
    assert_true(model.cls.lam_in[3] > copy.cls.lam_in[3]);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_builders_and_check),
        cmocka_unit_test(test_p80_known),
        cmocka_unit_test(test_breakage_function),
        cmocka_unit_test(test_one_class_is_one_size),
        cmocka_unit_test(test_mass_conservation),
        cmocka_unit_test(test_classes_follow_eq26),
        cmocka_unit_test(test_one_breakage_step),
        cmocka_unit_test(test_model_one_class),
        cmocka_unit_test(test_model_product_grading),
        cmocka_unit_test(test_set_feed),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
