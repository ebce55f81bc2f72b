/*
 * test_rheology.c - rheology, slip law, crushing threshold, flow bounds
 * (rheology.c) and channel shape / stroke (geometry.c).
 *
 * Every derivative is checked against central finite differences; values
 * against closed forms computed here from the paper's formulas (with the
 * docs/model.md conventions), never against numbers taken from our output.
 */
#include "test_util.h"

#define DEG (3.14159265358979323846 / 180.0)

/* Figures 6-13 parameters (docs/model.md fills lambda, kappa, I0). */
static cm_rheo rheo_fig(real_t eps)
{
    cm_rheo r;
    r.zeta_s = (real_t)tan(14.0 * DEG);
    r.zeta_2 = (real_t)tan(75.0 * DEG);
    r.I0 = CM_R(0.279);
    r.kappa = CM_R(0.7);
    r.eps = eps;
    return r;
}

/* ---- central finite differences -------------------------------------- */
typedef real_t (*fn1)(const void *ctx, real_t x);

/* Step ~ cbrt(machine eps) relative to |x| (absolute 1e-3 scale at
 * x = 0): truncation and rounding errors balanced. */
static double fd(fn1 f, const void *ctx, real_t x)
{
    double rel = IS_FLOAT_BUILD ? 5e-3 : 1e-5;
    real_t h = (real_t)(rel * (x != CM_R(0.0) ? fabs((double)x) : 1e-3));
    real_t xp = x + h, xm = x - h;
    return ((double)f(ctx, xp) - (double)f(ctx, xm)) /
           ((double)xp - (double)xm);
}

#define FD_TOL TOL(1e-7, 2e-2)

static void check_fd(fn1 f, const void *ctx, real_t x, real_t analytic,
                     double floor_)
{
    assert_rel_near(analytic, fd(f, ctx, x), FD_TOL, floor_);
}

/* ---- phi derivatives --------------------------------------------------- */
typedef struct {
    cm_rheo r;
    real_t g, p, lambda;
} phi_ctx;

static real_t phi_of_g(const void *c, real_t g)
{
    const phi_ctx *q = c;
    return cm_phi(&q->r, g, q->p, q->lambda);
}

static real_t phi_of_p(const void *c, real_t p)
{
    const phi_ctx *q = c;
    return cm_phi(&q->r, q->g, p, q->lambda);
}

static void test_phi_derivatives(void **state)
{
    (void)state;
    static const double eps[] = {1.0, 0.1, 0.01};
    /* not g = 0: phi depends on |gdot|, with a kink there when eps > 0 */
    static const double gs[] = {0.003, 0.05, 0.4, 2.0, 30.0};
    /* p = 1e-12 is below CM_P_FLOOR: the derivative of the clamped law */
    static const double ps[] = {1e-12, 0.02, 0.3, 1.0, 1.7};
    int n = 0;
    for (size_t e = 0; e < 3; e++) {
        for (size_t i = 0; i < sizeof gs / sizeof gs[0]; i++) {
            for (size_t j = 0; j < sizeof ps / sizeof ps[0]; j++) {
                phi_ctx c = {rheo_fig((real_t)eps[e]), (real_t)gs[i],
                             (real_t)ps[j], CM_R(0.1)};
                real_t phi, dg, dp;
                cm_phi_d(&c.r, c.g, c.p, c.lambda, &phi, &dg, &dp);
                assert_double_near(phi, cm_phi(&c.r, c.g, c.p, c.lambda), 0.0);
                /* floors: the size of the terms making up the derivative */
                check_fd(phi_of_g, &c, c.g, dg, 1e-3 * (double)phi);
                check_fd(phi_of_p, &c, c.p, dp,
                         1e-3 * (double)phi / (double)c.p);
                n++;
            }
        }
    }
    assert_int_equal(n, 75);
}

/* Independent eq. (2)/(3) and NULL outputs accepted. */
static void test_phi_closed_form(void **state)
{
    (void)state;
    static const double gs[] = {0.01, 0.5, 4.0};
    static const double ps[] = {0.1, 1.0, 1.5};
    for (int reg = 0; reg < 2; reg++) {
        cm_rheo r = rheo_fig(reg ? CM_R(0.3) : CM_R(0.0));
        for (size_t i = 0; i < 3; i++) {
            for (size_t j = 0; j < 3; j++) {
                double g = gs[i], p = ps[j], lam = 0.1;
                double L = lam * sqrt((double)r.kappa);
                double dz = (double)r.zeta_2 - (double)r.zeta_s;
                double e = (double)r.eps;
                double ref = (double)r.zeta_s * p / sqrt(g * g + e * e) +
                             p * L * dz / (sqrt(p) * (double)r.I0 + g * L);
                real_t got = cm_phi(&r, (real_t)g, (real_t)p, (real_t)lam);
                assert_rel_near(got, ref, TOL(1e-13, 1e-5), 0.0);
                /* sign of gdot irrelevant: phi is a function of |gdot| */
                assert_double_near(
                    cm_phi(&r, (real_t)-g, (real_t)p, (real_t)lam), got, 0.0);
            }
        }
    }
    cm_rheo r = rheo_fig(CM_R(0.1));
    cm_phi_d(&r, CM_R(0.2), CM_R(1.0), CM_R(0.1), NULL, NULL, NULL);
}

/* eq. (3) is mu(I) p / |gdot|: ties phi, mu(I) and I together. */
static void test_phi_is_mu_over_rate(void **state)
{
    (void)state;
    cm_rheo r = rheo_fig(CM_R(0.0));
    static const double gs[] = {1e-3, 0.1, 1.0, 25.0};
    static const double ps[] = {0.05, 0.7, 1.6};
    for (size_t i = 0; i < 4; i++) {
        for (size_t j = 0; j < 3; j++) {
            real_t g = (real_t)gs[i], p = (real_t)ps[j];
            real_t I = cm_inertial_number(&r, g, p, CM_R(0.1));
            double Iref = gs[i] * 0.1 * sqrt(0.7 / ps[j]); /* eq. (16b) */
            assert_rel_near(I, Iref, TOL(1e-14, 1e-6), 0.0);
            assert_rel_near(cm_phi(&r, g, p, CM_R(0.1)) * g,
                            cm_mu_of_I(&r, I) * p, TOL(1e-13, 1e-5), 0.0);
        }
    }
}

/* Degenerate inputs: no NaN. */
static void test_phi_degenerate(void **state)
{
    (void)state;
    cm_rheo r = rheo_fig(CM_R(0.0));
    real_t phi, dg, dp;
    cm_phi_d(&r, CM_R(0.0), CM_R(1.0), CM_R(0.1), &phi, &dg, &dp);
    assert_true(isfinite(phi) && isfinite(dg) && isfinite(dp));
    assert_true(phi > CM_R(1e10)); /* eq. (3) blows up at gdot = 0 */
    cm_phi_d(&r, CM_R(0.5), CM_R(0.0), CM_R(0.1), &phi, &dg, &dp);
    assert_double_near(phi, 0.0, 0.0); /* phi proportional to p */
    assert_true(isfinite(dg) && isfinite(dp));
    cm_phi_d(&r, CM_R(0.5), CM_R(-1.0), CM_R(0.1), &phi, &dg, &dp);
    assert_true(isfinite(phi) && isfinite(dg) && isfinite(dp));
    /* p below the floor: I uses sqrt(CM_P_FLOOR) */
    double Iref = 0.5 * 0.1 * sqrt(0.7) / sqrt((double)CM_P_FLOOR);
    assert_rel_near(cm_inertial_number(&r, CM_R(0.5), CM_R(-2.0), CM_R(0.1)),
                    Iref, TOL(1e-14, 1e-6), 0.0);
    /* I0 = 0 and gdot = 0 would be 0/0 in the second term */
    r.I0 = CM_R(0.0);
    r.eps = CM_R(0.1);
    assert_true(isfinite(cm_phi(&r, CM_R(0.0), CM_R(1.0), CM_R(0.1))));
}

/* ---- mu(I) ------------------------------------------------------------- */
static void test_mu_limits(void **state)
{
    (void)state;
    cm_rheo r = rheo_fig(CM_R(0.0));
    assert_double_near(cm_mu_of_I(&r, CM_R(0.0)), r.zeta_s, 0.0);
    assert_double_near(cm_mu_of_I(&r, (real_t)INFINITY), r.zeta_2,
                       TOL(1e-15, 1e-6));
    /* mu(I0) = (zeta_s + zeta_2)/2 */
    assert_rel_near(cm_mu_of_I(&r, r.I0),
                    0.5 * ((double)r.zeta_s + (double)r.zeta_2),
                    TOL(1e-15, 1e-6), 0.0);
    /* mu(inf) - mu(I) = dz I0 / (I0 + I) -> 0 */
    double prev = (double)cm_mu_of_I(&r, CM_R(0.0));
    for (int k = -8; k <= 12; k++) {
        real_t I = (real_t)pow(10.0, k);
        double mu = (double)cm_mu_of_I(&r, I);
        assert_true(mu > prev || (IS_FLOAT_BUILD && mu >= prev)); /* monotone */
        double gap = ((double)r.zeta_2 - (double)r.zeta_s) * (double)r.I0 /
                     ((double)r.I0 + (double)I);
        assert_double_near((double)r.zeta_2 - mu, gap, TOL(1e-14, 1e-6));
        prev = mu;
    }
}

/* ---- inverse law (eq. 8) ------------------------------------------- */
/* Unregularised stress of eq. (6), written out here independently. */
static double tau_un(const cm_rheo *r, double rate, double p, double lam)
{
    double L = lam * sqrt((double)r->kappa);
    double g = fabs(rate), s = rate > 0 ? 1.0 : -1.0;
    double dz = (double)r->zeta_2 - (double)r->zeta_s;
    return s * p *
           ((double)r->zeta_s + g * L * dz / (sqrt(p) * (double)r->I0 + g * L));
}

static void test_inverse_rate_roundtrip(void **state)
{
    (void)state;
    cm_rheo r = rheo_fig(CM_R(0.0));
    static const double rates[] = {1e-3, 0.02, 0.3, 1.0, 4.0, 10.0};
    static const double ps[] = {0.05, 0.5, 1.0, 1.7};
    for (int sgn = -1; sgn <= 1; sgn += 2) {
        for (size_t i = 0; i < 6; i++) {
            for (size_t j = 0; j < 4; j++) {
                double rate = sgn * rates[i];
                real_t tau = (real_t)tau_un(&r, rate, ps[j], 0.1);
                real_t got = CM_R(0.0);
                assert_int_equal(
                    cm_inverse_rate(&r, tau, (real_t)ps[j], CM_R(0.1), &got),
                    CM_OK);
                assert_rel_near(got, rate, TOL(1e-10, 2e-3), 0.0);
                /* and through our own phi with eps = 0 */
                real_t t2 = cm_phi(&r, got, (real_t)ps[j], CM_R(0.1)) * got;
                assert_rel_near(t2, tau, TOL(1e-12, 1e-5), 0.0);
            }
        }
    }
}

static void test_inverse_rate_plug_and_errors(void **state)
{
    (void)state;
    cm_rheo r = rheo_fig(CM_R(0.0));
    const real_t p = CM_R(0.8);
    real_t rate = CM_R(99.0);
    static const double frac[] = {0.0, 0.3, 0.999, 1.0}; /* of zeta_s p */
    for (size_t i = 0; i < 4; i++) {
        for (int sgn = -1; sgn <= 1; sgn += 2) {
            real_t tau = (real_t)(sgn * frac[i]) * r.zeta_s * p;
            rate = CM_R(99.0);
            assert_int_equal(cm_inverse_rate(&r, tau, p, CM_R(0.1), &rate),
                             CM_OK);
            assert_double_near(rate, 0.0, 0.0);
        }
    }
    assert_int_equal(cm_inverse_rate(&r, r.zeta_2 * p, p, CM_R(0.1), &rate),
                     CM_ERR_ARG);
    assert_int_equal(cm_inverse_rate(&r, -r.zeta_2 * p, p, CM_R(0.1), &rate),
                     CM_ERR_ARG);
    assert_int_equal(
        cm_inverse_rate(&r, CM_R(2.0) * r.zeta_2 * p, p, CM_R(0.1), &rate),
        CM_ERR_ARG);
    assert_int_equal(
        cm_inverse_rate(&r, CM_R(0.1), CM_R(-1.0), CM_R(0.1), &rate),
        CM_ERR_ARG);
    assert_int_equal(cm_inverse_rate(&r, CM_R(0.5), p, CM_R(0.0), &rate),
                     CM_ERR_ARG);
    assert_int_equal(cm_inverse_rate(&r, (real_t)NAN, p, CM_R(0.1), &rate),
                     CM_ERR_ARG);
    assert_int_equal(cm_inverse_rate(&r, CM_R(0.5), p, CM_R(0.1), NULL),
                     CM_ERR_ARG);
    /* just inside zeta_2 p: finite, positive, large */
    real_t tau = r.zeta_2 * p * CM_R(0.999);
    assert_int_equal(cm_inverse_rate(&r, tau, p, CM_R(0.1), &rate), CM_OK);
    assert_true(rate > CM_R(100.0) && isfinite(rate));
}

/* ---- slip law -------------------------------------------------------- */
static cm_slip slip_fig(real_t tau_w, real_t u_w)
{
    cm_slip s;
    s.zeta_w = (real_t)tan(60.0 * DEG);
    s.tau_omega = tau_w;
    s.u_omega = u_w;
    return s;
}

typedef struct {
    cm_slip s;
    real_t u, p;
} slip_ctx;

static real_t k_of_u(const void *c, real_t u)
{
    const slip_ctx *q = c;
    real_t k;
    cm_slip_coef(&q->s, u, q->p, &k, NULL, NULL);
    return k;
}

static real_t k_of_p(const void *c, real_t p)
{
    const slip_ctx *q = c;
    real_t k;
    cm_slip_coef(&q->s, q->u, p, &k, NULL, NULL);
    return k;
}

static real_t tau_of_u(const void *c, real_t u)
{
    const slip_ctx *q = c;
    return cm_slip_tau(&q->s, u, q->p);
}

static real_t tau_of_p(const void *c, real_t p)
{
    const slip_ctx *q = c;
    return cm_slip_tau(&q->s, q->u, p);
}

static void test_slip_derivatives(void **state)
{
    (void)state;
    static const double us[] = {-1.5, -0.2, -0.01, 0.0, 0.004, 0.3, 2.0};
    static const double ps[] = {0.0, 0.4, 1.2};
    cm_slip s = slip_fig(CM_R(1e-4), CM_R(1e-1));
    for (size_t i = 0; i < 7; i++) {
        for (size_t j = 0; j < 3; j++) {
            slip_ctx c = {s, (real_t)us[i], (real_t)ps[j]};
            real_t k, dk_du, dk_dp, dt_du, dt_dp;
            cm_slip_coef(&s, CM_FABS(c.u), c.p, &k, &dk_du, &dk_dp);
            cm_slip_tau_d(&s, c.u, c.p, &dt_du, &dt_dp);
            double sc = (double)k;  /* size of the terms of each derivative */
            if (c.u >= CM_R(0.0)) { /* k is a function of |u_t| >= 0 */
                check_fd(k_of_u, &c, c.u, dk_du, 1e-3 * sc);
            }
            check_fd(k_of_p, &c, c.p, dk_dp, 1e-3 * sc);
            check_fd(tau_of_u, &c, c.u, dt_du, 1e-3 * sc);
            check_fd(tau_of_p, &c, c.p, dt_dp, 1e-3 * sc);
            /* dtau/du < 0: the stress/slip relation is one-to-one */
            assert_true(dt_du < CM_R(0.0));
        }
    }
}

static void test_slip_closed_form_and_sign(void **state)
{
    (void)state;
    cm_slip s = slip_fig(CM_R(1e-4), CM_R(1e-1));
    static const double us[] = {-0.8, -0.05, 0.02, 0.6};
    for (size_t i = 0; i < 4; i++) {
        double u = us[i], p = 0.9;
        double uw = (double)s.u_omega;
        double ref = -((double)s.tau_omega / uw +
                       (double)s.zeta_w * p / sqrt(uw * uw + u * u)) *
                     u;
        real_t tau = cm_slip_tau(&s, (real_t)u, (real_t)p);
        assert_rel_near(tau, ref, TOL(1e-14, 1e-6), 0.0);
        assert_true(tau * (real_t)u < CM_R(0.0)); /* opposes slip */
    }
    assert_double_near(cm_slip_tau(&s, CM_R(0.0), CM_R(1.0)), 0.0, 0.0);
    /* free slip (zeta_w = 0, tau_omega = 0): no traction */
    cm_slip f = {CM_R(0.0), CM_R(0.0), CM_R(0.1)};
    assert_double_near(cm_slip_tau(&f, CM_R(0.7), CM_R(1.0)), 0.0, 0.0);
    /* degenerate u_omega = 0, u = 0: finite */
    cm_slip z = {CM_R(1.0), CM_R(0.0), CM_R(0.0)};
    real_t k, dk, dkp, dtu, dtp;
    cm_slip_coef(&z, CM_R(0.0), CM_R(1.0), &k, &dk, &dkp);
    cm_slip_tau_d(&z, CM_R(0.0), CM_R(1.0), &dtu, &dtp);
    assert_true(isfinite(k) && isfinite(dk) && isfinite(dkp));
    assert_true(isfinite(dtu) && isfinite(dtp));
    cm_slip_coef(&z, CM_R(0.0), CM_R(1.0), NULL, NULL, NULL);
    cm_slip_tau_d(&z, CM_R(0.0), CM_R(1.0), NULL, NULL);
}

/* u_omega -> 0, tau_omega/u_omega -> 0: tau_slip -> -zeta_w p sign(u).
 * With tau_omega = u_omega^2 the error is u_omega |u| + O(u_omega^2), so it
 * falls about tenfold per decade of u_omega. */
static void test_slip_piecewise_limit(void **state)
{
    (void)state;
    static const double us[] = {-0.5, -0.03, 0.2};
    const double p = 1.1;
    const double noise = TOL(1e-13, 3e-6); /* rounding level of tau */
    for (size_t i = 0; i < 3; i++) {
        double prev = INFINITY, err = 0.0;
        print_message("u = %5.2f: |tau_slip + zeta_w p sign(u)| =", us[i]);
        for (int k = 1; k <= 7; k++) {
            double uw = pow(10.0, -k);
            cm_slip s = slip_fig((real_t)(uw * uw), (real_t)uw);
            double lim = -(double)s.zeta_w * p * (us[i] > 0 ? 1.0 : -1.0);
            err = fabs((double)cm_slip_tau(&s, (real_t)us[i], (real_t)p) - lim);
            print_message(" %.1e", err);
            assert_true(err < prev || err <= noise);
            prev = err;
        }
        print_message("\n");
        assert_true(err <= TOL(1e-6, 1e-5));
    }
}

/* ---- crushing threshold (eq. 27) -------------------------------------- */
typedef struct {
    real_t c, E, s;
} crush_ctx;

static real_t pc_of_lambda(const void *c, real_t lam)
{
    const crush_ctx *q = c;
    return cm_p_crush(q->c, q->E, q->s, lam);
}

static void test_p_crush(void **state)
{
    (void)state;
    /* table 3: c = 0.0278, E_e = 1e5, s_c = 1e-4; lambda = 0.1 */
    double ref = 0.0278 * (1e5 / 3.14159265358979323846) * pow(2e-4 / 0.1, 1.5);
    assert_rel_near(cm_p_crush(CM_R(0.0278), CM_R(1e5), CM_R(1e-4), CM_R(0.1)),
                    ref, TOL(1e-14, 1e-6), 0.0);
    crush_ctx c = {CM_R(0.0278), CM_R(1e5), CM_R(1e-4)};
    static const double lams[] = {0.005, 0.02, 0.1, 0.4, 1.0};
    for (size_t i = 0; i < 5; i++) {
        real_t lam = (real_t)lams[i];
        real_t d = cm_p_crush_dlambda(c.c, c.E, c.s, lam);
        check_fd(pc_of_lambda, &c, lam, d, 0.0);
        double r =
            0.0278 * (1e5 / 3.14159265358979323846) * pow(2e-4 / lams[i], 1.5);
        assert_rel_near(cm_p_crush(c.c, c.E, c.s, lam), r, TOL(1e-14, 1e-6),
                        0.0);
    }
    assert_true(isfinite(cm_p_crush(c.c, c.E, c.s, CM_R(0.0))));
    assert_true(isfinite(cm_p_crush_dlambda(c.c, c.E, c.s, CM_R(-1.0))));
}

/* ---- geometry (eq. 22) ---------------------------------------------- */
static uint64_t rng = 88172645463325252u;
static double rnd(double lo, double hi)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return lo + (hi - lo) * (double)(rng >> 11) * (1.0 / 9007199254740992.0);
}

static real_t h_of_x(const void *c, real_t x) { return cm_h(c, x); }

static void test_h_endpoints_random(void **state)
{
    (void)state;
    for (int k = 0; k < 200; k++) {
        double a = rnd(-15.0, 15.0) * DEG, b = rnd(-15.0, 15.0) * DEG;
        cm_channel g = {(real_t)rnd(2.0, 4.0), (real_t)rnd(0.04, 0.2),
                        (real_t)tan(a), (real_t)tan(b)};
        assert_double_near(cm_h(&g, CM_R(0.0)), g.h_out, TOL(1e-15, 1e-7));
        assert_double_near(cm_h(&g, g.L), 1.0, TOL(1e-13, 1e-5));
        assert_double_near(cm_dh(&g, CM_R(0.0)), tan(a), TOL(1e-15, 1e-7));
        assert_double_near(cm_dh(&g, g.L), tan(b), TOL(1e-13, 1e-5));
        real_t x = (real_t)rnd(0.0, (double)g.L);
        check_fd(h_of_x, &g, x, cm_dh(&g, x), 1.0);
    }
}

/* Default channel (docs/model.md): alpha = beta = 0, L = 3, h_out = 0.1.
 * By hand h = 0.1 + 0.3 x^2 - x^3/15, h' = 0.6 x - 0.2 x^2, steepest at
 * x = 1.5 with h' = 0.45, atan(0.45) = 24.2 deg. */
static void test_h_default_shape(void **state)
{
    (void)state;
    cm_channel g = {CM_R(3.0), CM_R(0.1), CM_R(0.0), CM_R(0.0)};
    double prev = -1.0, smax = 0.0, xmax = 0.0;
    for (int i = 0; i <= 3000; i++) {
        real_t x = (real_t)(3.0 * i / 3000.0);
        double h = (double)cm_h(&g, x), s = (double)cm_dh(&g, x);
        double xd = (double)x;
        assert_double_near(h, 0.1 + 0.3 * xd * xd - xd * xd * xd / 15.0,
                           TOL(1e-14, 1e-6));
        /* monotone (float: h' -> 0 at x = L is below rounding there) */
        assert_true(h > prev || (IS_FLOAT_BUILD && h > prev - 3e-7));
        assert_true(s >= -TOL(1e-14, 1e-6));
        if (s > smax) {
            smax = s;
            xmax = xd;
        }
        prev = h;
    }
    double deg = atan(smax) / DEG;
    print_message("default channel: steepest slope %.4f deg at x = %.4f\n", deg,
                  xmax);
    assert_true(deg >= 20.0 && deg <= 28.0);
    assert_double_near(deg, atan(0.45) / DEG, 1e-4);
    assert_double_near(xmax, 1.5, 2e-3);
}

/* ---- stroke (eq. 25c as printed) ------------------------------------- */
static void test_stroke(void **state)
{
    (void)state;
    const double lo = 0.7, hi = 1.2, R = 1.3;
    double vmin = INFINITY, vmax = -INFINITY;
    for (int i = 0; i <= 3900; i++) {
        real_t t = (real_t)(3.0 / R * i / 3900.0);
        double v = (double)cm_stroke_ph((real_t)lo, (real_t)hi, (real_t)R, t);
        double v1 = (double)cm_stroke_ph((real_t)lo, (real_t)hi, (real_t)R,
                                         t + (real_t)(1.0 / R));
        assert_double_near(v1, v, TOL(1e-12, 2e-5)); /* period 1/R */
        vmin = v < vmin ? v : vmin;
        vmax = v > vmax ? v : vmax;
    }
    /* range [p_low, 2 p_high - p_low] = [0.7, 1.7] */
    assert_double_near(vmin, lo, TOL(1e-12, 1e-6));
    assert_double_near(vmax, 2.0 * hi - lo, TOL(1e-12, 1e-6));
    assert_double_near(
        cm_stroke_ph((real_t)lo, (real_t)hi, (real_t)R, CM_R(0.0)), lo,
        TOL(1e-15, 1e-7));
    assert_double_near(
        cm_stroke_ph((real_t)lo, (real_t)hi, (real_t)R, (real_t)(0.5 / R)),
        2.0 * hi - lo, TOL(1e-14, 1e-6));
    assert_double_near(
        cm_stroke_ph((real_t)lo, (real_t)hi, (real_t)R, (real_t)(0.25 / R)), hi,
        TOL(1e-14, 1e-6));
}

/* ---- flow bounds (eqs. 18-20) ----------------------------------------- */
static void test_ph_bounds(void **state)
{
    (void)state;
    const double th = 55.0 * DEG, zs = tan(14.0 * DEG), z2 = tan(75.0 * DEG);
    real_t lo, hi;
    cm_ph_bounds((real_t)th, (real_t)zs, (real_t)z2, &lo, &hi);
    double hi_ref = (sin(th) - zs * cos(th)) / (2.0 * zs);
    double lo_ref = (sin(th) - z2 * cos(th)) / (2.0 * z2);
    assert_rel_near(hi, hi_ref, TOL(1e-14, 1e-6), 0.0);
    assert_rel_near(lo, lo_ref, TOL(1e-14, 1e-6), 0.0);
    assert_true(lo < CM_R(0.0)); /* so eq. (19) gives max(0, lo) = 0 */
    /* derivation of (18): at p_h = hi the two y0 intervals just touch,
     * -zeta_s (p_h - F_y)/F_x = 1 + zeta_s p_h / F_x, F = (-sin, -cos) */
    double Fx = -sin(th), Fy = -cos(th), ph = (double)hi;
    assert_double_near(-zs * (ph - Fy) / Fx, 1.0 + zs * ph / Fx,
                       TOL(1e-13, 1e-5));
    ph = (double)lo;
    assert_double_near(-z2 * (ph - Fy) / Fx, 1.0 + z2 * ph / Fx,
                       TOL(1e-13, 1e-5));
    cm_ph_bounds((real_t)th, (real_t)zs, (real_t)z2, NULL, NULL);
    cm_ph_bounds((real_t)th, CM_R(0.0), (real_t)z2, NULL, &hi);
    assert_true(isfinite(hi));
}

static void test_theta_flows(void **state)
{
    (void)state;
    const real_t zs14 = (real_t)tan(14.0 * DEG), z2 = (real_t)tan(75.0 * DEG);
    assert_true(cm_theta_flows((real_t)(55.0 * DEG), zs14, z2));
    assert_false(cm_theta_flows((real_t)(10.0 * DEG), zs14, z2)); /* < phi_s */
    assert_false(cm_theta_flows((real_t)(80.0 * DEG), zs14, z2)); /* > phi_2 */
    /* table 3 */
    assert_true(
        cm_theta_flows((real_t)(65.0 * DEG), (real_t)tan(8.0 * DEG), z2));
    assert_false(
        cm_theta_flows((real_t)(5.0 * DEG), (real_t)tan(8.0 * DEG), z2));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_phi_derivatives),
        cmocka_unit_test(test_phi_closed_form),
        cmocka_unit_test(test_phi_is_mu_over_rate),
        cmocka_unit_test(test_phi_degenerate),
        cmocka_unit_test(test_mu_limits),
        cmocka_unit_test(test_inverse_rate_roundtrip),
        cmocka_unit_test(test_inverse_rate_plug_and_errors),
        cmocka_unit_test(test_slip_derivatives),
        cmocka_unit_test(test_slip_closed_form_and_sign),
        cmocka_unit_test(test_slip_piecewise_limit),
        cmocka_unit_test(test_p_crush),
        cmocka_unit_test(test_h_endpoints_random),
        cmocka_unit_test(test_h_default_shape),
        cmocka_unit_test(test_stroke),
        cmocka_unit_test(test_ph_bounds),
        cmocka_unit_test(test_theta_flows),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
