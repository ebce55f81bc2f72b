/*
 * test_flow2d.c - the 2D quasi-steady channel-flow solver (flow2d*.c,
 * issue 3 section 5).
 *
 * Independent references only: finite differences of the element residual
 * (Jacobian), a manufactured Stokes solution on the curved mapped mesh,
 * the 1D regularised solver (a different discretisation of the same
 * unidirectional problem), the divergence theorem (mass balance) and
 * sequences of refined meshes (orders of convergence, mesh convergence).
 *
 * Run time: the meshes are kept small (the largest: 64 x 32 for the
 * linear manufactured solution, 128 x 16 for the free-slip flux) so that
 * the whole file takes a few seconds optimised and under a minute with
 * ASan.  Float builds run every test with float tolerances.
 */
#include <string.h>
#include <time.h>

#include "test_util.h"
#include "flow2d_int.h"

#define PI_D 3.14159265358979323846
#define DEG (PI_D / 180.0)

/* One solver object (about 32 MB at the host capacity): static. */
/* The solver-property tests below were set up on uniform rows with six
 * Newton iterations per solve; the shipped defaults (config.h) are chosen
 * by the frontier and may move, so these tests pin their own. */
static void pin_test_defaults(cm_flow_params *p)
{
    p->wall_grading = (real_t)0.0;
    p->newton_iters = 6;
}

static cm_flow flow;

/* ---- small helpers ---------------------------------------------------- */

/* Gauss-Legendre 3-point rule, written here independently of the solver. */
static const double gx3[3] = {-0.7745966692414834, 0.0, 0.7745966692414834};
static const double gw3[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};

/* Bilinear map of element (i, j) at (xi, eta): det J from the nodes. */
static double elem_det(const cm_flow *f, int i, int j, double xi, double eta)
{
    static const int di[4] = {0, 1, 1, 0}, dj[4] = {0, 0, 1, 1};
    static const double sx[4] = {-1, 1, 1, -1}, sy[4] = {-1, -1, 1, 1};
    double xx = 0, xe = 0, yx = 0, ye = 0;
    int ny = f->mesh.ny;
    for (int a = 0; a < 4; a++) {
        real_t x, y;
        cm_flow_node(f, CM_FLOW_NODE(ny, i + di[a], j + dj[a]), &x, &y, NULL,
                     NULL, NULL);
        double nxi = 0.25 * sx[a] * (1 + sy[a] * eta);
        double neta = 0.25 * sy[a] * (1 + sx[a] * xi);
        xx += nxi * (double)x;
        xe += neta * (double)x;
        yx += nxi * (double)y;
        ye += neta * (double)y;
    }
    return xx * ye - xe * yx;
}

/* Observed order of a sequence of errors on meshes refined by 2. */
static double order(double e_coarse, double e_fine)
{
    return log(e_coarse / e_fine) / log(2.0);
}

/* ===================================================================== */
/* Manufactured solution: constant-viscosity Stokes on the curved channel */
/* ===================================================================== */
/*
 * Stream function psi = Psi(s), s = y / h(x), Psi(s) = -Q (s + a sin(2 pi s)
 * / (2 pi)): u = psi_y, v = -psi_x is divergence free, tangent to both
 * walls (psi is constant on y = 0 and y = h) and v = 0 at the ends where
 * h' = 0 (alpha = beta = 0).  p is any smooth field.  The body force and
 * the boundary tractions are computed here from (u, p) by 4th-order
 * central differences (truncation ~1e-12, far below the FE errors).
 */
typedef struct {
    double L, hout, Q, a, mu;
    double theta, ph, p_step;
    double k; /* linear slip coefficient tau_omega / u_omega (zeta_w = 0) */
} mms_ctx;

static void mms_h(const mms_ctx *m, double x, double *h, double *hp)
{
    /* eq. (22) with alpha = beta = 0, written out independently */
    double t = x / m->L, d = 1.0 - m->hout;
    *h = m->hout + d * (3 * t * t - 2 * t * t * t);
    *hp = d * (6 * t - 6 * t * t) / m->L;
}

static void mms_uv(const mms_ctx *m, double x, double y, double uv[2])
{
    double h, hp;
    mms_h(m, x, &h, &hp);
    double s = y / h;
    double P1 = -m->Q * (1.0 + m->a * cos(2 * PI_D * s)); /* Psi'(s) */
    uv[0] = P1 / h;
    uv[1] = P1 * s * hp / h;
}

static double mms_p(const mms_ctx *m, double x, double y)
{
    return 1.0 + 0.3 * cos(PI_D * x / m->L) * (1.0 + y) + 0.2 * y * y;
}

#define FDH 1e-3

/* grad of (u, v): g[c][d] = d u_c / d x_d. */
static void mms_grad(const mms_ctx *m, double x, double y, double g[2][2])
{
    static const double w[4] = {1.0, -8.0, 8.0, -1.0};
    static const double o[4] = {-2.0, -1.0, 1.0, 2.0};
    memset(g, 0, 4 * sizeof(double));
    for (int k = 0; k < 4; k++) {
        double a[2], b[2];
        mms_uv(m, x + o[k] * FDH, y, a);
        mms_uv(m, x, y + o[k] * FDH, b);
        for (int c = 0; c < 2; c++) {
            g[c][0] += w[k] * a[c] / (12 * FDH);
            g[c][1] += w[k] * b[c] / (12 * FDH);
        }
    }
}

/* Laplacian of (u, v). */
static void mms_lap(const mms_ctx *m, double x, double y, double l[2])
{
    static const double w[5] = {-1.0, 16.0, -30.0, 16.0, -1.0};
    static const double o[5] = {-2.0, -1.0, 0.0, 1.0, 2.0};
    l[0] = l[1] = 0;
    for (int k = 0; k < 5; k++) {
        double a[2], b[2];
        mms_uv(m, x + o[k] * FDH, y, a);
        mms_uv(m, x, y + o[k] * FDH, b);
        for (int c = 0; c < 2; c++) {
            l[c] += w[k] * (a[c] + b[c]) / (12 * FDH * FDH);
        }
    }
}

static void mms_dp(const mms_ctx *m, double x, double y, double dp[2])
{
    static const double w[4] = {1.0, -8.0, 8.0, -1.0};
    static const double o[4] = {-2.0, -1.0, 1.0, 2.0};
    dp[0] = dp[1] = 0;
    for (int k = 0; k < 4; k++) {
        dp[0] += w[k] * mms_p(m, x + o[k] * FDH, y) / (12 * FDH);
        dp[1] += w[k] * mms_p(m, x, y + o[k] * FDH) / (12 * FDH);
    }
}

/* f = -F + grad p - mu lap u, so that F + f + div sigma = 0. */
static void mms_body(const void *ctx, real_t x, real_t y, real_t f[2])
{
    const mms_ctx *m = ctx;
    double l[2], dp[2];
    mms_lap(m, (double)x, (double)y, l);
    mms_dp(m, (double)x, (double)y, dp);
    f[0] = (real_t)(sin(m->theta) + dp[0] - m->mu * l[0]);
    f[1] = (real_t)(cos(m->theta) + dp[1] - m->mu * l[1]);
}

/* sigma n of the exact solution. */
static void mms_sigma_n(const mms_ctx *m, double x, double y, const real_t n[2],
                        double sn[2])
{
    double g[2][2];
    mms_grad(m, x, y, g);
    double p = mms_p(m, x, y);
    for (int c = 0; c < 2; c++) {
        sn[c] = -p * (double)n[c];
        for (int d = 0; d < 2; d++) {
            sn[c] += m->mu * (g[c][d] + g[d][c]) * (double)n[d];
        }
    }
}

/* Walls (linear slip law, tau_nt = -k u_t): the tangential exact traction
 * plus k u_t of the exact solution; the normal one is the solver's
 * consistency term.  Ends: sigma n plus p_bc n, which cancels the eq. (25)
 * data the solver applies. */
static void mms_traction(const void *ctx, int part, real_t x, real_t y,
                         const real_t n[2], real_t g[2])
{
    const mms_ctx *m = ctx;
    double sn[2];
    mms_sigma_n(m, (double)x, (double)y, n, sn);
    if (part == CM_FLOW_BASE || part == CM_FLOW_TOP) {
        double t[2] = {(double)n[1], -(double)n[0]}, uv[2];
        mms_uv(m, (double)x, (double)y, uv);
        double gt = sn[0] * t[0] + sn[1] * t[1] +
                    m->k * (uv[0] * t[0] + uv[1] * t[1]);
        g[0] = (real_t)(gt * t[0]);
        g[1] = (real_t)(gt * t[1]);
        return;
    }
    double ct = cos(m->theta), yy = (double)y;
    double pbc = part == CM_FLOW_INLET
                     ? m->ph + ct * (1.0 - yy)
                     : m->ph - m->p_step + ct * (m->hout - yy);
    g[0] = (real_t)(sn[0] + pbc * (double)n[0]);
    g[1] = (real_t)(sn[1] + pbc * (double)n[1]);
}

static void mms_params(const mms_ctx *m, const cm_flow_hook *hook, int nx,
                       int ny, cm_flow_params *p)
{
    cm_flow_default_params(p);
    pin_test_defaults(p);
    p->theta = (real_t)m->theta;
    p->channel.L = (real_t)m->L;
    p->channel.h_out = (real_t)m->hout;
    p->p_step = (real_t)m->p_step;
    p->slip_base.zeta_w = CM_R(0.0);
    p->slip_base.u_omega = CM_R(0.1);
    p->slip_base.tau_omega = (real_t)(0.1 * m->k);
    p->slip_top = p->slip_base;
    p->nx = nx;
    p->ny = ny;
    p->continuation_steps = 0; /* linear problem: solve at the target */
    p->newton_iters = 2;
    p->hook = hook;
}

/* L2 errors of velocity and pressure over the mesh domain. */
static void mms_errors(const mms_ctx *m, const cm_flow *f, double *eu,
                       double *ep)
{
    double su = 0, sp = 0;
    for (int i = 0; i < f->mesh.nx; i++) {
        for (int j = 0; j < f->mesh.ny; j++) {
            for (int a = 0; a < 9; a++) {
                double xi = gx3[a % 3], eta = gx3[a / 3];
                real_t o[5];
                assert_int_equal(cm_flow_eval_ref(f, i, j, (real_t)xi,
                                                  (real_t)eta, o),
                                 CM_OK);
                double w = gw3[a % 3] * gw3[a / 3] * elem_det(f, i, j, xi, eta);
                double uv[2];
                mms_uv(m, (double)o[0], (double)o[1], uv);
                double du = (double)o[2] - uv[0], dv = (double)o[3] - uv[1];
                double dp = (double)o[4] - mms_p(m, (double)o[0], (double)o[1]);
                su += w * (du * du + dv * dv);
                sp += w * dp * dp;
            }
        }
    }
    *eu = sqrt(su);
    *ep = sqrt(sp);
}

static mms_ctx mms_default(void)
{
    mms_ctx m = {2.0, 0.5, 0.3, 0.4, 1.0, 65.0 * DEG, 0.8, 0.2, 1.0};
    return m;
}

static void mms_run(int bubbles, int quad, int levels, double eu[],
                    double ep[])
{
    mms_ctx m = mms_default();
    cm_flow_hook hook;
    memset(&hook, 0, sizeof(hook));
    hook.mu_const = (real_t)m.mu;
    hook.body = mms_body;
    hook.traction = mms_traction;
    hook.ctx = &m;
    for (int l = 0; l < levels; l++) {
        cm_flow_params p;
        cm_flow_info info;
        mms_params(&m, &hook, 8 << l, 4 << l, &p);
        p.bubbles = bubbles;
        p.quad = quad;
        assert_int_equal(cm_flow_init(&flow, &p, (real_t)m.ph, NULL, &info),
                         CM_OK);
        assert_int_equal(info.status, CM_FLOW_CONVERGED);
        mms_errors(&m, &flow, &eu[l], &ep[l]);
        print_message("MMS bubbles=%d quad=%d %3dx%-3d  |u-u_h| = %.3e  "
                      "|p-p_h| = %.3e\n",
                      bubbles, quad, p.nx, p.ny, eu[l], ep[l]);
    }
}

/* Velocity L2 order ~2 and pressure order ~1 over three refinements, for
 * the enriched pair, the paper's single-bubble pair and the rotated pair
 * with 2 x 2 points (on smooth data all converge; test_infsup shows where
 * they differ).  The errors are integrated with the test's own 3 x 3
 * rule. */
static void test_mms_orders(void **state)
{
    (void)state;
    static const int pairs[3][2] = {{3, 3}, {1, 3}, {2, 2}};
    for (int b = 0; b < 3; b++) {
        double eu[4], ep[4];
        mms_run(pairs[b][0], pairs[b][1], 4, eu, ep);
        for (int l = 1; l < 4; l++) {
            double ou = order(eu[l - 1], eu[l]), op = order(ep[l - 1], ep[l]);
            print_message("  orders: velocity %.2f pressure %.2f\n", ou, op);
            assert_true(ou > 1.8);
            assert_true(op > 0.9);
        }
    }
}

/* ===================================================================== */
/* Parallel channel against the 1D regularised solver                    */
/* ===================================================================== */
/*
 * alpha = beta = 0, h_out = 1, p_step = 0: the unidirectional profile of
 * section 2 solves the 2D problem exactly.  Base friction phi_w = 89.5 deg
 * (the wall sticks: slip speed ~ u_omega tau / (zeta_w p) ~ 1e-3 of the
 * profile), top zeta_w = 0 (the slip law keeps tau_omega/u_omega, exactly
 * as the 1D solver's slip top at zeta_w = 0), p_h = 0.2 > 0 so that the
 * top stays off the pressure floor.
 */
static cm_1d_work w1d;
static cm_1d_result r1d;

static void test_parallel_vs_1d(void **state)
{
    (void)state;
    cm_flow_params p;
    cm_flow_info info;
    cm_flow_default_params(&p);
    pin_test_defaults(&p);
    p.channel.L = CM_R(1.0);
    p.channel.h_out = CM_R(1.0);
    p.p_step = CM_R(0.0);
    p.slip_base.zeta_w = (real_t)tan(89.5 * DEG);
    p.slip_top.zeta_w = CM_R(0.0);
    p.nx = 4;
    p.ny = 32;
    p.continuation_steps = 4;
    p.newton_iters = 12;
    const real_t ph = CM_R(0.2), lambda = CM_R(1.0);
    assert_int_equal(cm_flow_init(&flow, &p, ph, NULL, &info), CM_OK);
    print_message("parallel channel: Newton %d, |r| = %.2e (scale %.2e)\n",
                  info.status, (double)info.residual, (double)info.r_scale);
    assert_int_equal(info.status, CM_FLOW_CONVERGED);

    cm_1d_params q;
    memset(&q, 0, sizeof(q));
    q.theta = p.theta;
    q.rheo = p.rheo;
    q.slip = p.slip_top;
    q.ph = ph;
    q.lambda = lambda;
    q.top = CM_TOP_SLIP;
    q.n = 32 * 64 + 1; /* y_j = j/32 are grid points */
    assert_int_equal(cm_1d_solve(&q, &w1d, &r1d), CM_OK);
    assert_int_equal(r1d.status, CM_1D_FLOWING);

    double umax = 0, dmax = 0;
    for (int j = 0; j <= p.ny; j++) {
        real_t y, u, v;
        cm_flow_node(&flow, CM_FLOW_NODE(p.ny, p.nx / 2, j), NULL, &y, &u, &v,
                     NULL);
        double u1 = (double)r1d.u[j * 64];
        assert_double_near(y, r1d.y[j * 64], 1e-6);
        umax = fmax(umax, fabs(u1));
        dmax = fmax(dmax, fabs((double)u - u1));
    }
    print_message("parallel channel: max|u_1D| = %.5f, max|u_2D - u_1D| = "
                  "%.3e (%.3f%%)\n",
                  umax, dmax, 100 * dmax / umax);
    assert_true(umax > 0.1);
    assert_true(dmax <= 0.01 * umax);
}

/* ===================================================================== */
/* Element Jacobian against central differences of the element residual   */
/* ===================================================================== */

/* A distorted element with all four edges flagged as boundary parts, so
 * that every term (volume, both walls with friction and Nitsche, inlet and
 * outlet with Lambda != 0) enters; a random flowing state with p > 0. */
static void fd_element(int nbub, int nq, cm_flow_params *p, cm__ctx *c,
                       cm__elem *e)
{
    cm_flow_default_params(p);
    pin_test_defaults(p);
    p->bubbles = nbub;
    p->quad = nq;
    memset(c, 0, sizeof(*c));
    c->prm = p;
    c->geo = p->channel;
    c->ph = CM_R(0.9);
    c->p_step = CM_R(0.4);
    c->Lambda = CM_R(0.4);
    c->Fx = (real_t)-sin(65.0 * DEG);
    c->Fy = (real_t)-cos(65.0 * DEG);
    c->nbub = nbub;
    c->nq = nq;
    memset(e, 0, sizeof(*e));
    const double x0 = 1.1, x1 = 1.45;
    double h0 = (double)cm_h(&p->channel, (real_t)x0);
    double h1 = (double)cm_h(&p->channel, (real_t)x1);
    e->x[0] = e->x[3] = (real_t)x0;
    e->x[1] = e->x[2] = (real_t)x1;
    e->y[0] = (real_t)(0.55 * h0);
    e->y[1] = (real_t)(0.45 * h1);
    e->y[2] = (real_t)h1;
    e->y[3] = (real_t)h0;
    unsigned seed = 12345u;
    for (int i = 0; i < CM__NE; i++) {
        seed = seed * 1103515245u + 12345u;
        e->q[i] = (real_t)(((seed >> 8) % 2001u) / 1000.0 - 1.0) * CM_R(0.3);
    }
    for (int a = 0; a < 4; a++) {
        e->q[3 * a + 2] = (real_t)(0.8 + 0.15 * a); /* p well above floor */
        e->lam[a] = (real_t)(0.1 + 0.02 * a);
    }
    e->he = CM_R(0.5);
    e->base = e->top = e->outlet = e->inlet = 1;
}

static void check_element_jacobian(int nbub, int nq)
{
    cm_flow_params p;
    cm__ctx c;
    cm__elem e;
    fd_element(nbub, nq, &p, &c, &e);
    const int ne = cm__elem_ne(&c);
    real_t r[CM__NE], K[CM__NE * CM__NE], rp[CM__NE], rm[CM__NE];
    int clamp = 0;
    cm__elem_eval(&c, &e, r, K, &clamp);
    assert_int_equal(clamp, 0);
    double kmax = 0, emax = 0;
    for (int i = 0; i < ne * ne; i++) {
        kmax = fmax(kmax, fabs((double)K[i]));
    }
    const double h = IS_FLOAT_BUILD ? 1e-2 : 1e-6;
    for (int j = 0; j < ne; j++) {
        cm__elem ep = e, em = e;
        ep.q[j] += (real_t)h;
        em.q[j] -= (real_t)h;
        double dh = (double)ep.q[j] - (double)em.q[j];
        cm__elem_eval(&c, &ep, rp, NULL, &clamp);
        cm__elem_eval(&c, &em, rm, NULL, &clamp);
        for (int i = 0; i < ne; i++) {
            double fd = ((double)rp[i] - (double)rm[i]) / dh;
            emax = fmax(emax, fabs(fd - (double)K[i * ne + j]));
        }
    }
    print_message("element Jacobian (%d bubble(s), %d x %d points): "
                  "max|K - FD| = %.2e, max|K| = %.2e\n",
                  nbub, nq, nq, emax, kmax);
    assert_true(emax <= TOL(1e-7, 2e-2) * kmax);
}

static void test_element_jacobian(void **state)
{
    (void)state;
    check_element_jacobian(1, 3);
    check_element_jacobian(3, 3);
    check_element_jacobian(1, 2);
    check_element_jacobian(3, 2); /* the kernel of the rotated pair */
}

/* The mesh's cache of the map at the volume Gauss points (cm__elem_geo)
 * gives the kernel the values it would compute, to the bit: every element
 * of a flowing state on a graded 12 x 4 mesh, residual and Jacobian with
 * the cache and without it (gp = NULL), for the rotated pair at 2 x 2
 * points.  The 3 x 3 rule has more points than the cache holds
 * (CM_FLOW_GP_MAX) and is gathered without it. */
/* The reduced tick's residual-only volume terms (c.r_ref: the test
 * gradients in reference coordinates, flow2d_elem.c) are the kernel's own
 * residual to round-off: every element of a flowing state on a graded
 * 12 x 4 mesh at 2 x 2 points (the cached rule), with one bubble and
 * with the rotated pair. */
static void check_residual_ref(int bubbles)
{
    cm_flow_params p;
    cm_flow_info info;
    cm_flow_default_params(&p);
    pin_test_defaults(&p);
    p.nx = 12;
    p.ny = 4;
    p.bubbles = bubbles;
    p.quad = 2;
    assert_int_equal(cm_flow_init(&flow, &p, CM_R(1.2), NULL, &info), CM_OK);
    cm__ctx c;
    cm__ctx_make(&flow, &c);
    const int ne = cm__elem_ne(&c);
    double emax = 0.0, rmax = 0.0;
    for (int i = 0; i < p.nx; i++) {
        for (int j = 0; j < p.ny; j++) {
            cm__elem e;
            real_t r[2][CM__NE];
            int clamp = 0;
            cm__elem_gather(&flow, flow.st.q, flow.st.qb, i, j, &e);
            assert_non_null(e.gp);
            c.r_ref = 0;
            cm__elem_eval(&c, &e, r[0], NULL, &clamp);
            c.r_ref = 1;
            cm__elem_eval(&c, &e, r[1], NULL, &clamp);
            for (int l = 0; l < ne; l++) {
                emax = fmax(emax, fabs((double)r[1][l] - (double)r[0][l]));
                rmax = fmax(rmax, fabs((double)r[0][l]));
            }
        }
    }
    print_message("residual from reference derivatives (bubbles %d): "
                  "max diff %.2e, max|r| %.2e\n", bubbles, emax, rmax);
    assert_true(rmax > 0.0);
    assert_true(emax <= TOL(1e-12, 1e-4) * rmax);
}

static void test_residual_ref(void **state)
{
    (void)state;
    check_residual_ref(1);
    check_residual_ref(2);
}

static real_t k_geo[2][CM__NE * CM__NE];
static void test_geo_cache(void **state)
{
    cm_flow_params p;
    cm_flow_info info;
    (void)state;
    cm_flow_default_params(&p);
    pin_test_defaults(&p);
    p.nx = 12;
    p.ny = 4;
    p.bubbles = 2;
    p.quad = 2;
    assert_int_equal(cm_flow_init(&flow, &p, CM_R(1.2), NULL, &info), CM_OK);
    assert_int_equal(flow.mesh.gp_nq, 2);
    cm__ctx c;
    cm__ctx_make(&flow, &c);
    const int ne = cm__elem_ne(&c);
    int differ = 0;
    for (int i = 0; i < p.nx; i++) {
        for (int j = 0; j < p.ny; j++) {
            cm__elem e;
            real_t r[2][CM__NE];
            int clamp = 0;
            cm__elem_gather(&flow, flow.st.q, flow.st.qb, i, j, &e);
            assert_non_null(e.gp);
            cm__elem_eval(&c, &e, r[0], k_geo[0], &clamp);
            e.gp = NULL;
            e.shape = NULL;
            cm__elem_eval(&c, &e, r[1], k_geo[1], &clamp);
            differ += memcmp(r[0], r[1], sizeof(real_t) * (size_t)ne) != 0;
            differ += memcmp(k_geo[0], k_geo[1],
                             sizeof(real_t) * (size_t)(ne * ne)) != 0;
        }
    }
    assert_int_equal(differ, 0);
    p.bubbles = 3;
    p.quad = 3;
    assert_int_equal(cm_flow_init(&flow, &p, CM_R(1.2), NULL, &info), CM_OK);
    assert_int_equal(flow.mesh.gp_nq, 9 <= CM_FLOW_GP_MAX ? 3 : 0);
}

/* ===================================================================== */
/* Global Newton step: condensation, band assembly, Dirichlet rows and    */
/* bubble recovery together.  For the step d of J d = -r,                 */
/* r(x + e d) = (1 - e) r(x) + O(e^2).                                    */
/* ===================================================================== */
static real_t q_save[CM_FLOW_MAX_DOF], qb_save[CM_FLOW_MAX_ELEM * 6];
static real_t r_save[CM_FLOW_MAX_DOF], q_try[CM_FLOW_MAX_DOF],
    qb_try[CM_FLOW_MAX_ELEM * 6];

static void check_global_step(int bubbles, int quad)
{
    cm_flow_params p;
    cm_flow_info info;
    cm_flow_default_params(&p);
    pin_test_defaults(&p);
    p.nx = 12;
    p.ny = 3;
    p.bubbles = bubbles;
    p.quad = quad;
    assert_int_equal(cm_flow_init(&flow, &p, CM_R(1.2), NULL, &info), CM_OK);
    /* move away from the solution: new p_h, perturbed state */
    flow.st.ph = CM_R(0.9);
    const int nq = flow.mesh.ndof, nb = flow.mesh.nelem * flow.mesh.nb;
    for (int d = 0; d < nq; d++) {
        q_save[d] = flow.st.q[d] * (real_t)(1.0 + 0.05 * sin(1.0 + d));
    }
    for (int d = 0; d < nb; d++) {
        qb_save[d] = flow.st.qb[d];
    }
    double r0 = (double)cm__assemble(&flow, q_save, qb_save, 1);
    double b0 = sqrt((double)flow.w.bub_res2);
    memcpy(r_save, flow.w.res, sizeof(real_t) * (size_t)nq);
    assert_int_equal(cm__solve_step(&flow), CM_OK);
    double dev[2], bdev[2];
    const double eps[2] = {IS_FLOAT_BUILD ? 4e-2 : 1e-3,
                           IS_FLOAT_BUILD ? 2e-2 : 5e-4};
    for (int k = 0; k < 2; k++) {
        for (int d = 0; d < nq; d++) {
            q_try[d] = q_save[d] + (real_t)eps[k] * flow.w.dq[d];
        }
        for (int d = 0; d < nb; d++) {
            qb_try[d] = qb_save[d] + (real_t)eps[k] * flow.w.dqb[d];
        }
        (void)cm__assemble(&flow, q_try, qb_try, 0);
        double s = 0;
        for (int d = 0; d < nq; d++) {
            double e = (double)flow.w.res[d] - (1 - eps[k]) * (double)r_save[d];
            s += e * e;
        }
        dev[k] = sqrt(s);
        /* the bubble equations: only their norm is kept */
        bdev[k] = fabs(sqrt((double)flow.w.bub_res2) - (1 - eps[k]) * b0);
    }
    print_message("Newton step (bubbles %d, %d x %d points): r0 = %.3e, "
                  "|r(x+e d) - (1-e) r(x)| = %.3e, %.3e (halving e); bubble "
                  "rows %.3e, %.3e\n",
                  bubbles, quad, quad, r0, dev[0], dev[1], bdev[0], bdev[1]);
    /* a second-order remainder: small, and / ~4 when e is halved */
    assert_true(dev[0] <= 0.02 * eps[0] * r0);
    assert_true(bdev[0] <= 0.02 * eps[0] * r0);
    if (!IS_FLOAT_BUILD) {
        assert_true(dev[1] < 0.35 * dev[0]);
    }
}

/* Every pair, and the rotated pair's reduction of the kernel's element
 * (flow2d_assemble.c, reduce_rotated) in particular. */
static void test_global_step(void **state)
{
    (void)state;
    check_global_step(3, 3);
    check_global_step(2, 2);
    check_global_step(2, 3);
    check_global_step(1, 2);
}

/* ===================================================================== */
/* Discrete inf-sup constant of the velocity-pressure pair                */
/* ===================================================================== */
/*
 * beta_h^2 = smallest eigenvalue of (S, M_p) where S = B A^-1 B^T is the
 * pressure Schur complement (with the bubbles; the pressure block of the
 * inverse of the condensed matrix is -S^-1) and M_p the pressure mass
 * matrix.  Estimated by power iteration on sym(S^-1) M_p.  Linear Stokes
 * (mu = 1) on the curved channel, linear slip k = 1.
 */
#define IS_NP_MAX 160
static double is_Z[IS_NP_MAX][IS_NP_MAX], is_M[IS_NP_MAX][IS_NP_MAX];
static real_t is_col[CM_FLOW_MAX_DOF];

static void infsup_mass(const cm_flow *f, int np)
{
    const cm_flow_mesh *m = &f->mesh;
    memset(is_M, 0, sizeof(is_M));
    (void)np;
    for (int i = 0; i < m->nx; i++) {
        for (int j = 0; j < m->ny; j++) {
            const int kk[4] = {CM_FLOW_NODE(m->ny, i, j),
                               CM_FLOW_NODE(m->ny, i + 1, j),
                               CM_FLOW_NODE(m->ny, i + 1, j + 1),
                               CM_FLOW_NODE(m->ny, i, j + 1)};
            for (int g = 0; g < 9; g++) {
                real_t N[4], Nx[4], Ne[4], B[3], Bx[3], Be[3];
                double xi = gx3[g % 3], eta = gx3[g / 3];
                cm__shape((real_t)xi, (real_t)eta, N, Nx, Ne, B, Bx, Be);
                double w = gw3[g % 3] * gw3[g / 3] * elem_det(f, i, j, xi, eta);
                for (int a = 0; a < 4; a++) {
                    for (int b = 0; b < 4; b++) {
                        is_M[kk[a]][kk[b]] += w * (double)N[a] * (double)N[b];
                    }
                }
            }
        }
    }
}

static double infsup_power(int np)
{
    static double x[IS_NP_MAX], y[IS_NP_MAX], t[IS_NP_MAX];
    for (int a = 0; a < np; a++) {
        x[a] = 1.0 + 0.1 * (double)((a * 7919) % 13);
    }
    double lam = 0;
    for (int it = 0; it < 1500; it++) {
        double num = 0, den = 0, nn = 0;
        for (int a = 0; a < np; a++) {
            t[a] = 0;
            for (int b = 0; b < np; b++) {
                t[a] += is_M[a][b] * x[b];
            }
            den += x[a] * t[a];
        }
        for (int a = 0; a < np; a++) {
            y[a] = 0;
            for (int b = 0; b < np; b++) {
                y[a] += 0.5 * (is_Z[a][b] + is_Z[b][a]) * t[b];
            }
            num += y[a] * t[a];
            nn += y[a] * y[a];
        }
        lam = num / den;
        for (int a = 0; a < np; a++) {
            x[a] = y[a] / sqrt(nn);
        }
    }
    return 1.0 / sqrt(lam);
}

static double infsup_beta(int bubbles, int quad, int nx, int ny)
{
    cm_flow_params p;
    cm_flow_hook hook;
    cm_flow_info info;
    memset(&hook, 0, sizeof(hook));
    hook.mu_const = CM_R(1.0);
    cm_flow_default_params(&p);
    pin_test_defaults(&p);
    p.hook = &hook;
    p.channel.L = CM_R(2.0);
    p.channel.h_out = CM_R(0.5);
    p.nx = nx;
    p.ny = ny;
    p.bubbles = bubbles;
    p.quad = quad;
    p.continuation_steps = 0;
    p.continuation_iters = 1;
    p.newton_iters = 1;
    p.slip_base.zeta_w = CM_R(0.0);
    p.slip_base.tau_omega = CM_R(0.1);
    p.slip_top = p.slip_base;
    assert_int_equal(cm_flow_init(&flow, &p, CM_R(1.0), NULL, &info), CM_OK);
    (void)cm__assemble(&flow, flow.st.q, flow.st.qb, 1);
    const cm_flow_mesh *m = &flow.mesh;
    const int n = m->ndof, np = m->nnode;
    assert_true(np <= IS_NP_MAX);
    assert_int_equal(cm_gbtrf(n, m->kl, m->ku, flow.w.ab, m->ldab, flow.w.ipiv),
                     0);
    for (int a = 0; a < np; a++) {
        memset(is_col, 0, sizeof(real_t) * (size_t)n);
        is_col[3 * a + 2] = CM_R(1.0);
        assert_int_equal(cm_gbtrs(n, m->kl, m->ku, flow.w.ab, m->ldab,
                                  flow.w.ipiv, is_col),
                         0);
        for (int b = 0; b < np; b++) {
            is_Z[b][a] = -(double)is_col[3 * b + 2];
        }
    }
    infsup_mass(&flow, np);
    return infsup_power(np);
}

/* The paper's pair (one bubble (1-xi^2)(1-eta^2) per component) loses
 * inf-sup stability as the mesh is refined (the checkerboard pressure
 * escapes the symmetric bubble), with 3 x 3 points and with 2 x 2; the
 * enriched pair (bubbles times 1, xi, eta) and the rotated pair (b per
 * component and (eta b, xi b), which sees the checkerboard) keep beta_h
 * bounded below (docs/flow2d.md). */
static void test_infsup(void **state)
{
    (void)state;
    double b1[3], b3[3], r2[3], r3[3], b12[3];
    for (int l = 0; l < 3; l++) {
        int nx = 4 << l, ny = 2 << l;
        b1[l] = infsup_beta(1, 3, nx, ny);
        b3[l] = infsup_beta(3, 3, nx, ny);
        r2[l] = infsup_beta(2, 2, nx, ny);
        r3[l] = infsup_beta(2, 3, nx, ny);
        b12[l] = infsup_beta(1, 2, nx, ny);
        print_message("inf-sup estimate %2dx%-2d: 1 bubble %.4f (2x2: %.4f), "
                      "3 bubbles %.4f, rotated %.4f (3x3: %.4f)\n",
                      nx, ny, b1[l], b12[l], b3[l], r2[l], r3[l]);
    }
    for (int l = 0; l < 3; l++) {
        assert_true(b3[l] > 0.3);
        assert_true(r2[l] > 0.2);
        assert_true(r3[l] > 0.2);
    }
    assert_true(b3[2] > 0.85 * b3[0]); /* uniform in h */
    assert_true(r2[2] > 0.85 * r2[0]);
    assert_true(r3[2] > 0.85 * r3[0]);
    assert_true(b1[2] < 0.7 * b1[0]);  /* decays with h */
    assert_true(b12[2] < 0.7 * b12[0]);
}

/* ===================================================================== */
/* The reference case: mass balance, Newton, warm start, failures         */
/* ===================================================================== */

static void reference_params(cm_flow_params *p, int nx, int ny)
{
    cm_flow_default_params(p);
    pin_test_defaults(p);
    p->nx = nx;
    p->ny = ny;
}

/*
 * Q_in = Q_out + Q_wall, Q_wall = int_walls u.(n_edge - n_exact) ds, is an
 * identity of the discrete equations: summing the continuity rows (the
 * test function q = 1) gives int div u_h = int_walls u_h.n_exact, and the
 * divergence theorem on the polygonal mesh domain (exact for the FE fields
 * and the quadrature used) gives int div u_h = Q_out - Q_in +
 * int_walls u_h.n_edge.  It fails when the continuity equations are not
 * satisfied globally (q = 1 sees only the boundary fluxes), as the
 * perturbed outlet velocity below shows, or when a flux is integrated
 * with a wrong sign, normal or length element.  With 2 x 2 points the
 * identity still holds: int div u_h det J is a polynomial of degree <= 3
 * in each reference variable for every shape, bubbles included.
 */
static void check_mass_balance(int bubbles, int quad)
{
    cm_flow_params p;
    cm_flow_info info;
    reference_params(&p, 24, 6);
    p.bubbles = bubbles;
    p.quad = quad;
    assert_int_equal(cm_flow_init(&flow, &p, CM_R(1.2), NULL, &info), CM_OK);
    assert_int_equal(info.status, CM_FLOW_CONVERGED);
    double bal = (double)info.Q_in - (double)info.Q_out - (double)info.Q_wall;
    print_message("mass balance (bubbles %d, %d x %d points): Q_in = %.10f "
                  "Q_out = %.10f Q_wall = %.3e (exact-normal leak %.3e), "
                  "defect %.2e\n",
                  bubbles, quad, quad, (double)info.Q_in, (double)info.Q_out, (double)info.Q_wall,
                  (double)info.Q_wall_exact, bal);
    assert_true(info.Q_in > 0 && info.Q_out > 0);
    assert_true(fabs(bal) <= TOL(1e-10, 1e-5) * (double)info.Q_in);
    /* the Nitsche leak is small against the throughput */
    assert_true(fabs((double)info.Q_wall_exact) < 0.02 * (double)info.Q_in);
    /* negative control: violate continuity at one outlet node */
    int k = CM_FLOW_NODE(p.ny, 0, p.ny / 2);
    flow.st.q[3 * k] += CM_R(0.1) * info.outlet_mean_speed;
    cm_flow_info bad;
    cm_flow_diagnostics(&flow, &bad);
    double bal2 = (double)bad.Q_in - (double)bad.Q_out - (double)bad.Q_wall;
    print_message("  perturbed outlet node: defect %.2e\n", bal2);
    assert_true(fabs(bal2) > 1e-3 * (double)info.Q_in);
}

static void test_mass_balance(void **state)
{
    (void)state;
    check_mass_balance(3, 3);
    check_mass_balance(2, 2);
}

/* Observed convergence order of Newton's residuals at iteration k. */
static double newton_order(const real_t *h, int k)
{
    return log((double)h[k + 1] / (double)h[k]) /
           log((double)h[k] / (double)h[k - 1]);
}

/* Quadratic convergence in the last iterations (above round-off), on the
 * reference case, from the p_h = 1.2 state to p_h = 0.7 (the largest jump
 * of the stroke). */
static void test_newton_quadratic(void **state)
{
    (void)state;
    cm_flow_params p;
    cm_flow_info info;
    reference_params(&p, 24, 6);
    p.newton_iters = 10;
    assert_int_equal(cm_flow_init(&flow, &p, CM_R(1.2), NULL, &info), CM_OK);
    assert_int_equal(cm_flow_solve(&flow, CM_R(0.7), &info), CM_OK);
    assert_int_equal(info.status, CM_FLOW_CONVERGED);
    /* round-off floor of the residual: ~1e-15 (double), ~3e-7 (float) */
    const double floor_ = TOL(1e-13, 1e-5) * (double)info.r_scale;
    int last = 0;
    for (int k = 0; k <= info.iters; k++) {
        print_message("  Newton |r_%d| = %.3e\n", k, (double)info.history[k]);
        if ((double)info.history[k] > floor_) {
            last = k;
        }
    }
    /* orders at the last two iterations that end above round-off (float:
     * the last one only, the one before is still pre-asymptotic) */
    assert_true(last >= 3);
    for (int k = last - 1; k >= last - (IS_FLOAT_BUILD ? 1 : 2); k--) {
        double q = newton_order(info.history, k);
        print_message("  order at iteration %d: %.2f\n", k, q);
        assert_true(q >= 1.8);
    }
    assert_true(info.reduction < TOL(1e-10, 1e-4));
}

/* Per-tick solve: warm start at a new p_h matches a cold init there, the
 * same p_h again changes nothing, and a hopeless sample never gives NaN. */
static void test_warm_start(void **state)
{
    (void)state;
    cm_flow_params p;
    cm_flow_info a, b;
    reference_params(&p, 16, 4);
    assert_int_equal(cm_flow_init(&flow, &p, CM_R(1.5), NULL, &a), CM_OK);
    double Q15 = (double)a.Q_out;
    assert_int_equal(cm_flow_init(&flow, &p, CM_R(1.2), NULL, &a), CM_OK);
    assert_int_equal(cm_flow_solve(&flow, CM_R(1.5), &b), CM_OK);
    assert_int_equal(b.status, CM_FLOW_CONVERGED);
    assert_rel_near(b.Q_out, Q15, TOL(1e-9, 1e-3), 0);
    assert_true(b.Q_out < a.Q_out); /* more pressure, less flow (sec. 5) */
    memcpy(q_save, flow.st.q, sizeof(real_t) * (size_t)flow.mesh.ndof);
    assert_int_equal(cm_flow_solve(&flow, CM_R(1.5), &b), CM_OK);
    assert_int_equal(b.status, CM_FLOW_CONVERGED);
    for (int d = 0; d < flow.mesh.ndof; d++) {
        assert_double_near(flow.st.q[d], q_save[d], TOL(1e-12, 1e-5));
    }
    /* p_h = -5: pressures far below zero, negative viscosity: whatever the
     * outcome, the state and the outputs stay finite */
    p.newton_iters = 8;
    assert_int_equal(cm_flow_init(&flow, &p, CM_R(1.2), NULL, &a), CM_OK);
    assert_int_equal(cm_flow_solve(&flow, CM_R(-5.0), &b), CM_OK);
    assert_true(b.status != CM_FLOW_CONVERGED);
    assert_true(isfinite((double)b.residual));
    assert_true(isfinite((double)b.Q_out) && isfinite((double)b.mean_speed));
    for (int d = 0; d < flow.mesh.ndof; d++) {
        assert_true(isfinite((double)flow.st.q[d]));
    }
    assert_int_equal(b.clamp_active, 1);
    /* and it recovers at a valid sample */
    assert_int_equal(cm_flow_init(&flow, &p, CM_R(1.2), NULL, &a), CM_OK);
    assert_int_equal(a.clamp_active, 0);
}

/* Predictor 2, the throughput trend (docs/flow2d.md "Warm solves"): on a
 * down-stroke of the reference channel, p_h 1.2, 1.0, 0.85, 0.7, where
 * Q_out grows by a factor per sample, it starts the last solve nearer the
 * solution than the last state does, and it changes where Newton starts,
 * not where it ends: both runs converge to the same state. */
static void trend_run(cm_flow_params *p, int predictor, cm_flow_info *last)
{
    static const double ph[3] = {1.0, 0.85, 0.7};
    cm_flow_info a;
    p->predictor = predictor;
    assert_int_equal(cm_flow_init(&flow, p, CM_R(1.2), NULL, &a), CM_OK);
    for (int k = 0; k < 3; k++) {
        assert_int_equal(cm_flow_solve(&flow, (real_t)ph[k], last), CM_OK);
        assert_int_equal(last->status, CM_FLOW_CONVERGED);
    }
}

static void test_trend_predictor(void **state)
{
    (void)state;
    cm_flow_params p;
    cm_flow_info last0, last2;
    reference_params(&p, 12, 8);
    p.newton_iters = 8;
    trend_run(&p, 0, &last0);
    memcpy(q_save, flow.st.q, sizeof(real_t) * (size_t)flow.mesh.ndof);
    trend_run(&p, 2, &last2);
    print_message("  start residual at p_h 0.7: last state %.3e, trend %.3e "
                  "(r_scale %.3e)\n",
                  (double)last0.residual0, (double)last2.residual0,
                  (double)last2.r_scale);
    assert_true(last2.residual0 < CM_R(0.5) * last0.residual0);
    assert_rel_near(last2.Q_out, last0.Q_out, TOL(1e-9, 1e-3), 0);
    double dmax = 0.0;
    for (int d = 0; d < flow.mesh.ndof; d++) {
        dmax = fmax(dmax, fabs((double)flow.st.q[d] - (double)q_save[d]));
    }
    assert_true(dmax < TOL(1e-9, 1e-3));
}

/* Rescue iterations (config.h CM_FLOW_DEFAULT_RESCUE_ITERS): a warm solve
 * still above tick_tol r_scale after its newton_iters goes on, up to
 * rescue_iters more, and stops at the first iterate within.  When every
 * rescue runs, its iterates are those of the longer fixed run to round-off
 * (the last scheduled step's Jacobian is assembled apart, at the same
 * state, and the residual-only assembly sums in another order); a
 * solve within after its schedule does no more work.  The jump from p_h
 * 1.2 to 0.7 of the reference channel needs more than one iteration. */
static void rescue_run(cm_flow_params *p, int iters, int rescue,
                       double tick_tol, cm_flow_info *b)
{
    cm_flow_info a;
    p->newton_iters = iters;
    p->rescue_iters = rescue;
    p->tick_tol = (real_t)tick_tol;
    assert_int_equal(cm_flow_init(&flow, p, CM_R(1.2), NULL, &a), CM_OK);
    assert_int_equal(cm_flow_solve(&flow, CM_R(0.7), b), CM_OK);
    print_message("  newton_iters %d, rescue_iters %d, tick_tol %.0e: %d "
                  "iterations, ||r|| %.3e r_scale\n",
                  iters, rescue, tick_tol, b->iters,
                  (double)(b->residual / b->r_scale));
}

static void test_rescue_iterations(void **state)
{
    (void)state;
    cm_flow_params p;
    cm_flow_info b;
    reference_params(&p, 12, 8);
    p.predictor = 0;
    rescue_run(&p, 1, 0, 1e-2, &b);
    assert_int_equal(b.iters, 1);
    assert_true(b.residual > CM_R(1e-2) * b.r_scale);
    rescue_run(&p, 1, 6, 1e-2, &b);
    assert_true(b.iters > 1 && b.iters <= 7);
    assert_true(b.residual <= CM_R(1e-2) * b.r_scale);
    assert_true(b.history[b.iters - 1] > CM_R(1e-2) * b.r_scale);
    assert_int_equal(b.held, 0);
    rescue_run(&p, 1, 2, 1e-16, &b); /* every rescue runs */
    assert_int_equal(b.iters, 3);
    memcpy(q_save, flow.st.q, sizeof(real_t) * (size_t)flow.mesh.ndof);
    rescue_run(&p, 3, 0, 1e-16, &b);
    assert_int_equal(b.iters, 3);
    for (int d = 0; d < flow.mesh.ndof; d++) { /* round-off: the residual */
        assert_double_near(flow.st.q[d], q_save[d], TOL(1e-12, 1e-4));
    }
    rescue_run(&p, 8, 4, 1e-2, &b); /* within after its schedule */
    assert_int_equal(b.iters, 8);
    assert_true(b.residual <= CM_R(1e-2) * b.r_scale);
    p.rescue_iters = CM_FLOW_MAX_RESCUE + 1;
    assert_int_equal(cm_flow_validate(&p), CM_ERR_ARG);
    p.rescue_iters = 0;
    p.tick_tol = CM_R(0.0);
    assert_int_equal(cm_flow_validate(&p), CM_ERR_ARG);
}

/* A warm solve that ends in tension (p < 0 somewhere, outside the model)
 * above tick_tol is held like a failed one: unconverged there, a state
 * can carry any speed (edge stress seed 2065 published a mean speed of
 * 1.25e7 at 0.019 r_scale; docs/reliability.md 7.7).  The reference
 * channel at p_h 0.44 is in tension; one iteration towards 0.42 ends
 * above 1e-2 and still in tension: held at tick_tol 1e-2, published when
 * tick_tol is the hold tolerance. */
static void tension_step(cm_flow_params *p, double tick_tol, cm_flow_info *b)
{
    cm_flow_info a;
    p->newton_iters = 8;
    assert_int_equal(cm_flow_init(&flow, p, CM_R(0.44), NULL, &a), CM_OK);
    assert_int_equal(a.clamp_active, 1);
    flow.prm.newton_iters = 1;
    flow.prm.rescue_iters = 0;
    flow.prm.tick_tol = (real_t)tick_tol;
    memcpy(q_save, flow.st.q, sizeof(real_t) * (size_t)flow.mesh.ndof);
    assert_int_equal(cm_flow_solve(&flow, CM_R(0.42), b), CM_OK);
    print_message("  tick_tol %.0e: ||r|| %.3e r_scale, tension %d, held %d\n",
                  tick_tol, (double)(b->residual / b->r_scale),
                  b->clamp_active, b->held);
}

static void test_tension_held(void **state)
{
    (void)state;
    cm_flow_params p;
    cm_flow_info b;
    reference_params(&p, 12, 8);
    p.predictor = 0;
    tension_step(&p, 1e-1, &b);
    assert_int_equal(b.held, 0);
    assert_int_equal(b.clamp_active, 1);
    assert_true(b.residual > CM_R(1e-2) * b.r_scale);
    tension_step(&p, 1e-2, &b);
    assert_int_equal(b.held, 1);
    assert_memory_equal(q_save, flow.st.q,
                        sizeof(real_t) * (size_t)flow.mesh.ndof);
}

/* A low p_h on a slippery channel (phi_w = 16 deg, beta = 10 deg,
 * eps = 2): the direct path from the parallel channel slides away, so
 * the init lifts p_h while the shape forms and lowers it after.  Its
 * answer is the one a different route gives: warm solves walking down in
 * p_h from a direct init at 1.5 (at 1.2 the direct path slides away too
 * since the sloped inlet's corner is pinned, u = 0).  On the reference channel below its
 * runaway (Q_out grows without bound as p_h falls toward ~0.41), the init
 * says CM_ERR_NO_STEADY_FLOW whatever the target, and is not ready. */
static void test_low_ph_paths(void **state)
{
    (void)state;
    cm_flow_params p;
    cm_flow_info a, b;
    reference_params(&p, 12, 8);
    p.newton_iters = 12;
    p.slip_base.zeta_w = p.slip_top.zeta_w = (real_t)tan(16.0 * CM_PI / 180.0);
    p.channel.tan_beta = (real_t)tan(10.0 * CM_PI / 180.0);
    p.rheo.eps = CM_R(2.0);
    assert_int_equal(cm_flow_init(&flow, &p, CM_R(0.7), NULL, &a), CM_OK);
    assert_true(flow.cont_lift > CM_R(0.0)); /* the direct path failed */
    assert_int_equal(cm_flow_init(&flow, &p, CM_R(1.5), NULL, &b), CM_OK);
    assert_true(flow.cont_lift == CM_R(0.0));
    for (int k = 1; k <= 16; k++) {
        real_t ph = CM_R(1.5) - CM_R(0.05) * (real_t)k;
        assert_int_equal(cm_flow_solve(&flow, ph, &b), CM_OK);
        assert_int_equal(b.held, 0);
    }
    assert_int_equal(b.status, CM_FLOW_CONVERGED);
    print_message("p_h 0.7: Q_out %.9f (lifted init), %.9f (walked down)\n",
                  (double)a.Q_out, (double)b.Q_out);
    assert_rel_near(a.Q_out, b.Q_out, TOL(1e-8, 2e-3), 0);
    reference_params(&p, 12, 8);
    assert_int_equal(cm_flow_init(&flow, &p, CM_R(1.2), NULL, &b), CM_OK);
    const real_t targets[] = {CM_R(0.4), CM_R(0.2), CM_R(0.0)};
    for (int k = 0; k < 3; k++) {
        int rc = cm_flow_init(&flow, &p, targets[k], NULL, &a);
        print_message("p_h %.2f: code %d, p_h reached %.5f\n",
                      (double)targets[k], rc, (double)flow.ph_reached);
        assert_int_equal(rc, CM_ERR_NO_STEADY_FLOW);
        assert_true(flow.ph_reached > CM_R(0.4) &&
                    flow.ph_reached < CM_R(0.45));
        assert_int_equal(cm_flow_solve(&flow, CM_R(1.0), &b), CM_ERR_ARG);
    }
    /* just above it the flow is steady and far faster than at 1.2 */
    assert_int_equal(cm_flow_init(&flow, &p, CM_R(0.45), NULL, &a), CM_OK);
    assert_true(a.Q_out > 4.0 * b.Q_out);
}

/* ===================================================================== */
/* Curved free-slip walls: Q_out at second order with exact normals       */
/* ===================================================================== */

static double free_slip_qout(int nx, int ny, int edge_normals)
{
    static cm_flow_hook hook;
    cm_flow_params p;
    cm_flow_info info;
    reference_params(&p, nx, ny);
    p.slip_base.zeta_w = CM_R(0.0);
    p.slip_top.zeta_w = CM_R(0.0);
    p.newton_iters = 10;
    memset(&hook, 0, sizeof(hook));
    hook.edge_normals = edge_normals;
    p.hook = edge_normals ? &hook : NULL;
    assert_int_equal(cm_flow_init(&flow, &p, CM_R(1.2), NULL, &info), CM_OK);
    assert_int_equal(info.status, CM_FLOW_CONVERGED);
    return (double)info.Q_out;
}

/* Meshes 16x2 .. 128x16: the free-slip plug flow needs x resolution along
 * the curved wall much more than y resolution, and a thin band (ny <= 16)
 * keeps the 128-column mesh cheap. */
static void test_curved_free_slip(void **state)
{
    (void)state;
    double q[4], qe[3];
    for (int l = 0; l < 4; l++) {
        q[l] = free_slip_qout(16 << l, 2 << l, 0);
        if (l < 3) {
            qe[l] = free_slip_qout(16 << l, 2 << l, 1);
        }
        print_message("free slip %3dx%-2d: Q_out exact normals %.6f%s", 16 << l,
                      2 << l, q[l], l < 3 ? "" : "\n");
        if (l < 3) {
            print_message(", edge normals %.6f\n", qe[l]);
        }
    }
    for (int l = 0; l < 2; l++) {
        double o = order(fabs(q[l + 1] - q[l]), fabs(q[l + 2] - q[l + 1]));
        print_message("  observed order %.2f\n", o);
        assert_true(o > 1.7);
    }
    /* Babuska: with edge normals the flux is far off and not settling */
    assert_true(qe[2] < 0.8 * q[2]);
    assert_true(fabs(qe[2] - qe[1]) > 0.5 * fabs(qe[1] - qe[0]));
}

/* ===================================================================== */
/* Mesh convergence of the reference case                                 */
/* ===================================================================== */

static void check_mesh_convergence(int bubbles, int quad)
{
    double Q[4], S[4];
    for (int l = 0; l < 4; l++) {
        cm_flow_params p;
        cm_flow_info info;
        reference_params(&p, 8 << l, 2 << l);
        p.newton_iters = 8;
        p.bubbles = bubbles;
        p.quad = quad;
        assert_int_equal(cm_flow_init(&flow, &p, CM_R(1.2), NULL, &info),
                         CM_OK);
        assert_int_equal(info.status, CM_FLOW_CONVERGED);
        Q[l] = (double)info.Q_out;
        S[l] = (double)info.mean_speed;
        print_message("reference %3dx%-2d (bubbles %d, %d x %d points): Q_out "
                      "%.7f mean_speed %.7f\n",
                      8 << l, 2 << l, bubbles, quad, quad, Q[l], S[l]);
    }
    assert_true(fabs(Q[3] - Q[2]) < 0.01 * Q[3]);
    assert_true(fabs(S[3] - S[2]) < 0.01 * S[3]);
    /* and the changes shrink over the sequence: the last refinement moves
     * less than half as much as the one before (the coarsest step is left
     * out: the mean speed of the 8 x 2 mesh can land close to 16 x 4's by
     * chance) */
    assert_true(fabs(Q[3] - Q[2]) < 0.5 * fabs(Q[2] - Q[1]));
    assert_true(fabs(S[3] - S[2]) < 0.5 * fabs(S[2] - S[1]));
}

static void test_mesh_convergence(void **state)
{
    (void)state;
    check_mesh_convergence(3, 3);
    check_mesh_convergence(2, 2);
}

/* ===================================================================== */
/* API: validation, lambda, accessors                                     */
/* ===================================================================== */

static void test_validation(void **state)
{
    (void)state;
    cm_flow_params p, b;
    cm_flow_info info;
    reference_params(&p, 8, 2);
    assert_int_equal(cm_flow_validate(&p), CM_OK);
    b = p;
    b.nx = CM_MAX_NX + 1;
    assert_int_equal(cm_flow_validate(&b), CM_ERR_CAPACITY);
    b = p;
    b.ny = 0;
    assert_int_equal(cm_flow_validate(&b), CM_ERR_ARG);
    b = p;
    b.bubbles = 0;
    assert_int_equal(cm_flow_validate(&b), CM_ERR_ARG);
    b = p;
    b.bubbles = 3;
    b.quad = 2;
    assert_int_equal(cm_flow_validate(&b), CM_ERR_ARG);
    b = p;
    b.newton_iters = CM_FLOW_MAX_NEWTON + 1;
    assert_int_equal(cm_flow_validate(&b), CM_ERR_ARG);
    b = p;
    b.rheo.eps = CM_R(0.0);
    assert_int_equal(cm_flow_validate(&b), CM_ERR_ARG);
    b = p;
    b.slip_top.u_omega = CM_R(0.0);
    assert_int_equal(cm_flow_validate(&b), CM_ERR_ARG);
    b = p;
    b.channel.h_out = CM_R(-0.1);
    assert_int_equal(cm_flow_validate(&b), CM_ERR_ARG);
    b = p;
    b.channel.tan_alpha = CM_R(-20.0); /* h(x) < 0 inside the channel */
    assert_int_equal(cm_flow_validate(&b), CM_ERR_ARG);
    b = p;
    b.tol = CM_R(0.0);
    assert_int_equal(cm_flow_validate(&b), CM_ERR_ARG);
    b = p;
    b.theta = (real_t)(90.0 * DEG);
    assert_int_equal(cm_flow_validate(&b), CM_ERR_ARG);
    /* not initialised / bad samples */
    memset(&flow, 0, sizeof(flow));
    assert_int_equal(cm_flow_solve(&flow, CM_R(1.0), &info), CM_ERR_ARG);
    assert_int_equal(cm_flow_init(&flow, &p, (real_t)NAN, NULL, &info),
                     CM_ERR_ARG);
    assert_int_equal(cm_flow_init(&flow, &p, CM_R(1.2), NULL, &info), CM_OK);
    assert_int_equal(cm_flow_solve(&flow, (real_t)INFINITY, &info), CM_ERR_ARG);
    real_t lam[CM_FLOW_MAX_NODE];
    for (int k = 0; k < cm_flow_node_count(&flow); k++) {
        lam[k] = CM_R(0.1);
    }
    lam[3] = CM_R(0.0);
    assert_int_equal(cm_flow_set_lambda(&flow, lam, cm_flow_node_count(&flow)),
                     CM_ERR_ARG);
    assert_int_equal(cm_flow_set_lambda(&flow, lam, 5), CM_ERR_ARG);
}

/* Mesh refinement on the graded, wall-clustered mesh (issue 7): refining
 * ny at fixed nx and nx at fixed ny, every solve converges (also at
 * 16 x 16 and 32 x 32, where the uniform-x mesh used to fail) and Q_out
 * and the mean speed approach the finest mesh, 32 x 32 (steady, uniform
 * lambda, p_h = 0.7). */
static cm_flow_info refine_solve(int nx, int ny)
{
    cm_flow_params p;
    cm_flow_info info;
    reference_params(&p, nx, ny);
    p.grading = (real_t)1.0;
    p.wall_grading = (real_t)0.5;
    assert_int_equal(cm_flow_init(&flow, &p, CM_R(0.7), NULL, &info), CM_OK);
    assert_int_equal(info.status, CM_FLOW_CONVERGED);
    return info;
}

static void test_mesh_refinement(void **state)
{
    (void)state;
    static const int ny_seq[3][2] = {{16, 4}, {16, 8}, {16, 16}};
    static const int nx_seq[3][2] = {{4, 8}, {8, 8}, {16, 8}};
    const cm_flow_info ref = refine_solve(32, 32);
    for (int s = 0; s < 2; s++) {
        const int (*seq)[2] = s == 0 ? ny_seq : nx_seq;
        double first_q = 0.0, first_u = 0.0, eq = 1.0, eu = 1.0;
        for (int k = 0; k < 3; k++) {
            cm_flow_info in = refine_solve(seq[k][0], seq[k][1]);
            eq = fabs((double)(in.Q_out - ref.Q_out)) / (double)ref.Q_out;
            eu = fabs((double)(in.mean_speed - ref.mean_speed)) /
                 (double)ref.mean_speed;
            print_message("%2d x %2d: Q_out %.6f (%.3f%%), M|u| %.6f (%.3f%%)\n",
                          seq[k][0], seq[k][1], (double)in.Q_out, 100 * eq,
                          (double)in.mean_speed, 100 * eu);
            first_q = k == 0 ? eq : first_q;
            first_u = k == 0 ? eu : first_u;
        }
        /* the finest of each sequence is closer than the coarsest and
         * within 1 % (intermediate errors may cancel) */
        assert_true(eq < first_q && eu < first_u);
        assert_true(eq < 0.01 && eu < 0.01);
    }
}

/* int_0^x h(s)^-g (1 + a exp(-s/h_out)) ds by composite Simpson (3000
 * panels), with h from the cubic's end conditions, not from cm_h; a = A
 * |tan alpha| is the outlet clustering of cm_mesh_columns (0: none). */
static double int_h_pow_cl(const cm_channel *c, double x, double g, double a)
{
    const double L = (double)c->L, h0 = (double)c->h_out;
    const double ta = (double)c->tan_alpha, tb = (double)c->tan_beta;
    const double c2 = 3.0 * (1.0 - h0) / (L * L) - (2.0 * ta + tb) / L;
    const double c3 = -2.0 * (1.0 - h0) / (L * L * L) + (ta + tb) / (L * L);
    const int n = 3000;
    double s = 0.0, w = x / n;
    for (int k = 0; k <= n; k++) {
        double z = k * w, h = h0 + z * (ta + z * (c2 + z * c3));
        double f = pow(h, -g) * (1.0 + a * exp(-z / h0));
        s += (k == 0 || k == n) ? f : (k % 2 ? 4.0 * f : 2.0 * f);
    }
    return s * w / 3.0;
}

static double int_h_pow(const cm_channel *c, double x, double g)
{
    return int_h_pow_cl(c, x, g, 0.0);
}

/* A sloped outlet (alpha = 8 deg on the reference channel): the columns
 * follow the clustered density (independent quadrature of it), and the
 * firmware's 12 x 8 is within 3 % of 48 x 16 in Q_out.  Without the
 * clustering 12 x 8 is 9 % below its own 48 x 16 and 12 % below the
 * clustered one (docs/performance.md). */
static void test_outlet_cluster(void **state)
{
    (void)state;
    cm_flow_params p;
    cm_flow_info coarse, fine;
    reference_params(&p, 48, 16);
    p.wall_grading = (real_t)0.5;
    p.channel.tan_alpha = (real_t)tan(8.0 * DEG);
    assert_int_equal(cm_flow_init(&flow, &p, CM_R(0.8), NULL, &fine), CM_OK);
    assert_int_equal(fine.status, CM_FLOW_CONVERGED);
    const double a = (double)CM_MESH_OUTLET_CLUSTER; /* any alpha != 0 */
    const double total = int_h_pow_cl(&p.channel, 3.0, 1.0, a);
    for (int i = 0; i <= p.nx; i++) {
        real_t x, y, u, v, pp;
        cm_flow_node(&flow, CM_FLOW_NODE(p.ny, i, 0), &x, &y, &u, &v, &pp);
        assert_double_near(int_h_pow_cl(&p.channel, (double)x, 1.0, a) / total,
                           (double)i / p.nx, TOL(1e-3, 2e-3));
    }
    p.nx = 12;
    p.ny = 8;
    assert_int_equal(cm_flow_init(&flow, &p, CM_R(0.8), NULL, &coarse), CM_OK);
    assert_int_equal(coarse.status, CM_FLOW_CONVERGED);
    double e = fabs((double)(coarse.Q_out - fine.Q_out)) / (double)fine.Q_out;
    print_message("alpha 8 deg, p_h 0.8: Q_out 12x8 %.6f, 48x16 %.6f (%.2f %%)\n",
                  (double)coarse.Q_out, (double)fine.Q_out, 100.0 * e);
    assert_true(e < 0.03);
}

/* The stagnating top corner of a sloped outlet (cm_singular_corner):
 * the disc is CM_CORNER_R gaps around (0, h_out) and (L, h(L)), only at
 * a sloped end. */
static void test_singular_corner_disc(void **state)
{
    (void)state;
    cm_channel g = {(real_t)3.0, (real_t)0.2, (real_t)0.1, (real_t)0.0};
    const double r = (double)CM_CORNER_R * 0.2;
    assert_int_equal(cm_singular_corner(&g, (real_t)(0.6 * r), (real_t)(0.2 - 0.6 * r)), 1);
    assert_int_equal(cm_singular_corner(&g, (real_t)0.0, (real_t)(0.2 - 0.99 * r)), 1);
    assert_int_equal(cm_singular_corner(&g, (real_t)0.0, (real_t)(0.2 - 1.01 * r)), 0);
    assert_int_equal(cm_singular_corner(&g, (real_t)0.0, (real_t)0.0), 0);
    /* a flat inlet has no singular corner; a sloped one has, in its gap 1 */
    assert_int_equal(cm_singular_corner(&g, (real_t)2.99, (real_t)0.99), 0);
    g.tan_beta = (real_t)0.1;
    assert_int_equal(cm_singular_corner(&g, (real_t)2.99, (real_t)0.99), 1);
    assert_int_equal(cm_singular_corner(&g, (real_t)(3.0 - 0.26), (real_t)1.0), 0);
    g.tan_alpha = (real_t)0.0;
    assert_int_equal(cm_singular_corner(&g, (real_t)0.0, (real_t)0.2), 0);
}

/* Tension is the physics' verdict, not the mesh's (issue 21 item 3).  At
 * a sloped outlet the continuous pressure is compressive and singular at
 * the top corner (docs/reference.md); the bilinear pressure next to it
 * overshoots below 0 on a fine enough mesh.  That is not tension: the
 * smallest pressure away from the corner is positive and the same on two
 * meshes, while the corner value changes sign between them. */
static void test_corner_not_tension(void **state)
{
    (void)state;
    cm_flow_params p;
    cm_flow_info coarse, fine;
    cm_flow_default_params(&p);
    p.theta = (real_t)(60.8 * DEG);
    p.rheo.eps = (real_t)0.36;
    p.channel.h_out = (real_t)0.285;
    p.channel.tan_alpha = (real_t)tan(8.0 * DEG);
    p.channel.tan_beta = (real_t)tan(5.6 * DEG);
    p.nx = 24;
    p.ny = 16;
    assert_int_equal(cm_flow_init(&flow, &p, (real_t)0.564, NULL, &coarse), CM_OK);
    p.nx = 48;
    assert_int_equal(cm_flow_init(&flow, &p, (real_t)0.564, NULL, &fine), CM_OK);
    print_message("alpha 8 deg: p_min %.4f / %.4f, p_min_far %.4f / %.4f "
                  "(24x16 / 48x16)\n", (double)coarse.p_min, (double)fine.p_min,
                  (double)coarse.p_min_far, (double)fine.p_min_far);
    assert_int_equal(fine.status, CM_FLOW_CONVERGED);
    assert_true(coarse.p_min > (real_t)0.0 && fine.p_min < (real_t)0.0);
    assert_int_equal(fine.clamp_active, 1); /* the solver did clamp */
    assert_int_equal(coarse.tension, 0);
    assert_int_equal(fine.tension, 0);
    assert_true(fine.p_min_far > (real_t)0.1);
    assert_double_near((double)fine.p_min_far, (double)coarse.p_min_far,
                       0.03 * (double)fine.p_min_far);
}

/* Larger grains are more viscous in the mu(I) term: less flow.  The mesh
 * geometry and the field accessors agree with the node formula. */
static void test_lambda_and_accessors(void **state)
{
    (void)state;
    cm_flow_params p;
    cm_flow_info a, b;
    reference_params(&p, 12, 3);
    assert_int_equal(cm_flow_init(&flow, &p, CM_R(1.2), NULL, &a), CM_OK);
    const int n = cm_flow_node_count(&flow);
    assert_int_equal(n, 13 * 4);
    static real_t lam[CM_FLOW_MAX_NODE];
    for (int k = 0; k < n; k++) {
        lam[k] = CM_R(0.3);
    }
    assert_int_equal(cm_flow_set_lambda(&flow, lam, n), CM_OK);
    assert_int_equal(cm_flow_solve(&flow, CM_R(1.2), &b), CM_OK);
    assert_int_equal(b.status, CM_FLOW_CONVERGED);
    assert_true(b.Q_out < a.Q_out);
    /* nodes: graded columns, int_0^x_i h^-g dx = (i/nx) int_0^L h^-g dx
     * (Simpson on 3000 panels here), y_ij = (j/ny) h(x_i) (eq. 22) */
    const double total = int_h_pow(&p.channel, 3.0, (double)p.grading);
    for (int i = 0; i <= p.nx; i++) {
        for (int j = 0; j <= p.ny; j++) {
            real_t x, y, u, v, pp, out[5];
            int k = CM_FLOW_NODE(p.ny, i, j);
            cm_flow_node(&flow, k, &x, &y, &u, &v, &pp);
            double frac = int_h_pow(&p.channel, (double)x, (double)p.grading);
            assert_double_near(frac / total, (double)i / p.nx,
                               TOL(2e-5, 1e-4));
            assert_double_near(y, (double)cm_h(&p.channel, x) * j / p.ny,
                               1e-6);
            /* the point evaluator reproduces nodal values at the nodes */
            assert_int_equal(cm_flow_eval(&flow, x, y, out), CM_OK);
            assert_double_near(out[2], u, TOL(1e-12, 1e-6));
            assert_double_near(out[3], v, TOL(1e-12, 1e-6));
            assert_double_near(out[4], pp, TOL(1e-12, 1e-5));
            if (i == 0 || i == p.nx) {
                assert_double_near(v, 0.0, 1e-14); /* v = 0 strongly */
            }
        }
    }
    assert_int_equal(flow.mesh.kl, 3 * (p.ny + 2) + 2);
    assert_double_near(flow.mesh.Lambda, 0.0, 0.0); /* final solve at 0 */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_element_jacobian),
        cmocka_unit_test(test_geo_cache),
        cmocka_unit_test(test_residual_ref),
        cmocka_unit_test(test_global_step),
        cmocka_unit_test(test_mms_orders),
        cmocka_unit_test(test_infsup),
        cmocka_unit_test(test_parallel_vs_1d),
        cmocka_unit_test(test_mass_balance),
        cmocka_unit_test(test_newton_quadratic),
        cmocka_unit_test(test_warm_start),
        cmocka_unit_test(test_trend_predictor),
        cmocka_unit_test(test_rescue_iterations),
        cmocka_unit_test(test_tension_held),
        cmocka_unit_test(test_low_ph_paths),
        cmocka_unit_test(test_curved_free_slip),
        cmocka_unit_test(test_mesh_convergence),
        cmocka_unit_test(test_validation),
        cmocka_unit_test(test_lambda_and_accessors),
        cmocka_unit_test(test_mesh_refinement),
        cmocka_unit_test(test_outlet_cluster),
        cmocka_unit_test(test_singular_corner_disc),
        cmocka_unit_test(test_corner_not_tension),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
