/*
 * oned.c - unidirectional flow in a parallel-sided channel (paper section 2).
 *
 * Channel y in [0,1], no slip at the base, the slip law (or a free surface)
 * at the top.  With F = (-sin th, -cos th) (docs/model.md) the momentum
 * balance (4a,b) integrates to
 *     p(y)   = p_h + cos th (1 - y)        eq. (7a)
 *     tau(y) = sin th (y - y0)             eq. (7b)
 * so the whole problem reduces to the one number y0 fixed by the top
 * condition tau(1) = tau_slip(u_h, p_h).
 *
 * Unregularised (eps = 0): u(y) in closed form from the inverse law (8),
 * y0 by bisection on the monotone top residual (bounded iterations).
 * Regularised (eps > 0): conservative finite differences for
 * d tau/dy = sin th with tau = phi(|u'|,p) u', Newton + banded LU.
 */
#include "crusher.h"

#include <stddef.h>

/* ---------------------------------------------------------------------- */
/* Shared helpers                                                         */
/* ---------------------------------------------------------------------- */

/* The ranges and rules of the parameter table (param_table.c); a bad
 * parameter is CM_ERR_ARG here, cm_1d_check names it. */
int cm_1d_validate(const cm_1d_params *prm)
{
    int rc = cm_1d_check(prm);
    return rc <= CM_ERR_PARAM_BASE ? CM_ERR_ARG : rc;
}

/* Grid, pressure (7a) and the linear stress (7b) for a given y0. */
static void fill_grid(const cm_1d_params *prm, real_t y0, cm_1d_result *out)
{
    const real_t sth = CM_SIN(prm->theta), cth = CM_COS(prm->theta);
    const real_t dy = CM_R(1.0) / (real_t)(prm->n - 1);
    out->n = prm->n;
    for (int i = 0; i < prm->n; i++) {
        real_t y = (real_t)i * dy;
        out->y[i] = y;
        out->p[i] = prm->ph + cth * (CM_R(1.0) - y); /* eq. (7a) */
        out->tau[i] = sth * (y - y0);               /* eq. (7b) */
    }
    out->y[prm->n - 1] = CM_R(1.0);
}

/* Plug edges y1, y2 of eq. (15a,b) for a given y0 (not clipped). */
static void plug_edges(const cm_1d_params *prm, real_t y0, real_t *y1,
                       real_t *y2)
{
    const real_t sth = CM_SIN(prm->theta), cth = CM_COS(prm->theta);
    const real_t zs = prm->rheo.zeta_s, pb = prm->ph + cth;
    *y1 = (sth * y0 - zs * pb) / (sth - zs * cth); /* eq. (15a) */
    *y2 = (sth * y0 + zs * pb) / (sth + zs * cth); /* eq. (15b) */
}

/* Status for parameters outside the flow bounds: eq. (19) and (20).
 * Returns CM_1D_FLOWING when a flowing solution should be sought. */
static int flow_regime(const cm_1d_params *prm)
{
    real_t lo, hi;
    if (!cm_theta_flows(prm->theta, prm->rheo.zeta_s, prm->rheo.zeta_2)) {
        /* tan th <= zeta_s: no flow at any p_h; tan th >= zeta_2: no
         * steady solution of the JFP law (sec. 2.1 after eq. 20). */
        return CM_TAN(prm->theta) <= prm->rheo.zeta_s ? CM_1D_LOCKED
                                                      : CM_1D_NO_ROOT;
    }
    cm_ph_bounds(prm->theta, prm->rheo.zeta_s, prm->rheo.zeta_2, &lo, &hi);
    return prm->ph >= hi ? CM_1D_LOCKED : CM_1D_FLOWING;
}

/* Locked material: zero velocity.  The static stress is indeterminate;
 * we report the state of incipient failure at the base, |tau(0)| =
 * zeta_s p(0), i.e. the plug edge y1 = 0. */
static void set_locked(const cm_1d_params *prm, cm_1d_result *out)
{
    const real_t sth = CM_SIN(prm->theta), cth = CM_COS(prm->theta);
    real_t y0 = prm->rheo.zeta_s * (prm->ph + cth) / sth;
    fill_grid(prm, y0, out);
    for (int i = 0; i < prm->n; i++) {
        out->u[i] = CM_R(0.0);
    }
    out->y0 = y0;
    out->y1 = CM_R(0.0);
    out->y2 = CM_R(1.0);
    out->uh = CM_R(0.0);
    out->tau_h = sth * (CM_R(1.0) - y0);
    out->status = CM_1D_LOCKED;
    out->iters = 0;
    out->residual = CM_R(0.0);
    out->converged = 1;
}

static void set_no_root(const cm_1d_params *prm, cm_1d_result *out)
{
    fill_grid(prm, CM_R(1.0), out);
    for (int i = 0; i < prm->n; i++) {
        out->u[i] = CM_R(0.0);
    }
    out->y0 = CM_R(1.0);
    out->y1 = CM_R(0.0);
    out->y2 = CM_R(1.0);
    out->uh = CM_R(0.0);
    out->tau_h = CM_R(0.0);
    out->status = CM_1D_NO_ROOT;
    out->iters = 0;
    out->residual = CM_R(0.0);
    out->converged = 0;
}

/* ---------------------------------------------------------------------- */
/* Unregularised solution in closed form (sec. 2.1)                       */
/* ---------------------------------------------------------------------- */
/*
 * In a shear layer of sign s (s = sign du/dy = sign tau) eq. (8) reads
 *   du/dy = s (I0/a) sqrt(p) (s tau - zs p)/(z2 p - s tau),  a = lambda sqrt(kappa).
 * Writing tau = T0 - tan(th) p (from 7a,b) and t = sqrt(p) (the paper's
 * substitution 9a,b; dy = -2t dt / cos th) gives, with Bs = s tan th + zs,
 * B2 = s tan th + z2, K = s T0 / B2 and D = z2 - zs,
 *   u(t_b) - u(t_a) = -(2 s I0 / (a cos th B2))
 *                     [ -Bs t^3/3 + K D t + K^2 D J(t) ]_{t_a}^{t_b},
 *   J(t) = integral dt / (t^2 - K).
 * This is the paper's closed form (the unnumbered expressions after 9b)
 * regrouped; m = |tau|/p < z2 in a layer means t^2 > K there.
 */
typedef struct {
    real_t sth, cth, tn, zs, z2, coef; /* coef = I0 / (lambda sqrt kappa) */
    real_t T0;                         /* tau at p = 0 (extrapolated)      */
} layer_ctx;

static void layer_init(const cm_1d_params *prm, real_t y0, layer_ctx *c)
{
    c->sth = CM_SIN(prm->theta);
    c->cth = CM_COS(prm->theta);
    c->tn = c->sth / c->cth;
    c->zs = prm->rheo.zeta_s;
    c->z2 = prm->rheo.zeta_2;
    c->coef = prm->rheo.I0 / (prm->lambda * CM_SQRT(prm->rheo.kappa));
    c->T0 = c->sth * (CM_R(1.0) - y0) + c->tn * prm->ph;
}

/* J(t_b) - J(t_a) for J = integral dt/(t^2 - K), t^2 > K on [t_b, t_a]. */
static real_t j_diff(real_t K, real_t ta, real_t tb)
{
    if (K > CM_R(0.0)) {
        real_t r = CM_SQRT(K);
        /* (1/2r) ln[(tb - r)(ta + r) / ((tb + r)(ta - r))] */
        return CM_LOG(((tb - r) * (ta + r)) / ((tb + r) * (ta - r))) /
               (CM_R(2.0) * r);
    }
    if (K < CM_R(0.0)) {
        real_t r = CM_SQRT(-K);
        return (CM_ATAN(tb / r) - CM_ATAN(ta / r)) / r;
    }
    return CM_R(0.0); /* multiplied by K^2 = 0 */
}

/* Velocity increment across a shear layer of sign s from pressure pa to pb. */
static real_t layer_du(const layer_ctx *c, real_t s, real_t pa, real_t pb)
{
    real_t ta = CM_SQRT(pa > CM_R(0.0) ? pa : CM_R(0.0));
    real_t tb = CM_SQRT(pb > CM_R(0.0) ? pb : CM_R(0.0));
    real_t Bs = s * c->tn + c->zs, B2 = s * c->tn + c->z2;
    real_t K = s * c->T0 / B2, D = c->z2 - c->zs;
    real_t poly = -Bs * (tb * tb * tb - ta * ta * ta) / CM_R(3.0) +
                  K * D * (tb - ta);
    real_t jterm = K * K * D * j_diff(K, ta, tb);
    return -CM_R(2.0) * s * c->coef / (c->cth * B2) * (poly + jterm);
}

static real_t clamp01(real_t v)
{
    return v < CM_R(0.0) ? CM_R(0.0) : (v > CM_R(1.0) ? CM_R(1.0) : v);
}

/* Closed-form u at height y for a given y0 (three regions, fig. 8). */
static real_t u_closed(const cm_1d_params *prm, const layer_ctx *c,
                       real_t y1c, real_t y2c, real_t y)
{
    const real_t ph = prm->ph;
    real_t p0 = ph + c->cth;
    real_t ylow = y < y1c ? y : y1c;
    real_t u = CM_R(0.0);
    if (ylow > CM_R(0.0)) { /* lower shear layer, s = -1 */
        u = layer_du(c, CM_R(-1.0), p0, ph + c->cth * (CM_R(1.0) - ylow));
    }
    if (y > y2c) { /* upper shear layer, s = +1 */
        u += layer_du(c, CM_R(1.0), ph + c->cth * (CM_R(1.0) - y2c),
                      ph + c->cth * (CM_R(1.0) - y));
    }
    return u;
}

static real_t unreg_uh(const cm_1d_params *prm, real_t y0)
{
    layer_ctx c;
    real_t y1, y2;
    layer_init(prm, y0, &c);
    plug_edges(prm, y0, &y1, &y2);
    return u_closed(prm, &c, clamp01(y1), clamp01(y2), CM_R(1.0));
}

/* Top residual b(y0) = tau(1) - tau_slip(u_h(y0), p_h); strictly
 * decreasing in y0 (tau(1) falls, u_h falls, tau_slip rises). */
static real_t top_residual(const cm_1d_params *prm, real_t y0)
{
    real_t tau1 = CM_SIN(prm->theta) * (CM_R(1.0) - y0);
    return tau1 - cm_slip_tau(&prm->slip, unreg_uh(prm, y0), prm->ph);
}

/* Bisection for y0 inside the admissible interval |tau(1)| < z2 p_h. */
static int find_y0(const cm_1d_params *prm, real_t *y0, int *iters,
                   real_t *res)
{
    const real_t w = prm->rheo.zeta_2 * prm->ph / CM_SIN(prm->theta);
    const real_t shrink = CM_R(1.0) - CM_R(64.0) * CM_REAL_EPSILON;
    real_t a = CM_R(1.0) - shrink * w, b = CM_R(1.0) + shrink * w;
    real_t fa = top_residual(prm, a), fb = top_residual(prm, b);
    *iters = 0;
    if (!(fa > CM_R(0.0) && fb < CM_R(0.0))) {
        return 0;
    }
    for (int k = 0; k < CM_1D_ROOT_ITERS; k++) {
        real_t m = CM_R(0.5) * (a + b);
        *iters = k + 1;
        if (m <= a || m >= b) {
            break; /* interval at machine resolution */
        }
        real_t fm = top_residual(prm, m);
        if (fm > CM_R(0.0)) {
            a = m;
        } else {
            b = m;
        }
    }
    *y0 = CM_R(0.5) * (a + b);
    *res = CM_FABS(top_residual(prm, *y0));
    return 1;
}

static void unreg_fill(const cm_1d_params *prm, real_t y0, cm_1d_result *out)
{
    layer_ctx c;
    real_t y1, y2;
    layer_init(prm, y0, &c);
    plug_edges(prm, y0, &y1, &y2);
    fill_grid(prm, y0, out);
    real_t y1c = clamp01(y1), y2c = clamp01(y2);
    for (int i = 0; i < prm->n; i++) {
        out->u[i] = u_closed(prm, &c, y1c, y2c, out->y[i]);
    }
    out->y0 = y0;
    out->y1 = y1c;
    out->y2 = y2c;
    out->uh = out->u[prm->n - 1];
    out->tau_h = out->tau[prm->n - 1];
    out->status = CM_1D_FLOWING;
}

int (cm_1d_solve_unreg)(const cm_1d_params *prm, cm_1d_result *out)
{
    int rc = cm_1d_validate(prm);
    if (rc != CM_OK || out == NULL) {
        return rc != CM_OK ? rc : CM_ERR_ARG;
    }
    int regime = flow_regime(prm);
    if (regime == CM_1D_LOCKED) {
        set_locked(prm, out);
        return CM_OK;
    }
    if (regime == CM_1D_NO_ROOT) {
        set_no_root(prm, out);
        return CM_OK;
    }
    real_t y0 = CM_R(1.0), res = CM_R(0.0);
    int iters = 0;
    /* Free surface: tau(1) = 0 fixes y0 = 1 (the Bagnold profile). */
    if (prm->top == CM_TOP_SLIP && !find_y0(prm, &y0, &iters, &res)) {
        set_no_root(prm, out);
        return CM_OK;
    }
    unreg_fill(prm, y0, out);
    out->iters = iters;
    out->residual = res;
    out->converged = 1; /* bisection to machine resolution */
    return CM_OK;
}

/* ---------------------------------------------------------------------- */
/* Regularised solution by finite differences + Newton (sec. 2.2)         */
/* ---------------------------------------------------------------------- */
/*
 * Nodes y_i = i dy.  Unknowns u_0..u_{n-1}.  Fluxes at the midpoints
 *   g_{i+1/2} = (u_{i+1} - u_i)/dy,  tau_{i+1/2} = phi(|g|, p_{i+1/2}) g.
 * Rows (all in stress units):
 *   0:        u_0 = 0                                       (no slip)
 *   1..n-2:   tau_{i+1/2} - tau_{i-1/2} - sin th dy = 0      (eq. 4a)
 *   n-1:      tau_{n-3/2} + sin th dy/2 - tau_slip(u_{n-1}, p_h) = 0
 *             (tau is exactly linear, so tau(1) = tau_{n-3/2} + sin th dy/2;
 *              free surface: tau_slip replaced by 0).
 * This replaces the paper's staggered (u, tau) scheme of sec. 2.2 by an
 * equivalent conservative one in u alone; the matrix is tridiagonal.
 */
typedef struct {
    const cm_1d_params *prm;
    cm_rheo rheo; /* rheo with the current continuation epsilon */
    real_t dy, sth, cth;
} fd_ctx;

/* Midpoint flux tau_{i+1/2} and d tau / d g. */
static void fd_flux(const fd_ctx *c, const real_t *u, int i, real_t *tau,
                    real_t *dtau)
{
    real_t g = (u[i + 1] - u[i]) / c->dy;
    real_t ym = (CM_R(i) + CM_R(0.5)) * c->dy;
    real_t p = c->prm->ph + c->cth * (CM_R(1.0) - ym);
    real_t phi, dphi;
    cm_phi_d(&c->rheo, CM_FABS(g), p, c->prm->lambda, &phi, &dphi, NULL);
    *tau = phi * g;
    *dtau = phi + CM_FABS(g) * dphi; /* d(phi(|g|) g)/dg */
}

/* Residual into w->res; returns its max norm.  If jac, also assembles the
 * tridiagonal Jacobian into w->ab (band storage, kl = ku = 1). */
static real_t fd_residual(const fd_ctx *c, const real_t *u, cm_1d_work *w,
                          int jac)
{
    const int n = c->prm->n, kl = 1, ku = 1, ld = CM_GB_LDAB(1, 1);
    real_t tl = CM_R(0.0), dl = CM_R(0.0), nrm;
    w->res[0] = u[0];
    if (jac) {
        for (int k = 0; k < ld * n; k++) {
            w->ab[k] = CM_R(0.0);
        }
        CM_GB_AT(w->ab, ld, kl, ku, 0, 0) = CM_R(1.0);
    }
    for (int i = 1; i < n; i++) {
        real_t tr = CM_R(0.0), dr = CM_R(0.0);
        fd_flux(c, u, i - 1, &tl, &dl); /* tau_{i-1/2} */
        if (i < n - 1) {
            fd_flux(c, u, i, &tr, &dr); /* tau_{i+1/2} */
            w->res[i] = tr - tl - c->sth * c->dy;
        } else {
            real_t ts = CM_R(0.0), dts = CM_R(0.0);
            if (c->prm->top == CM_TOP_SLIP) {
                ts = cm_slip_tau(&c->prm->slip, u[i], c->prm->ph);
                cm_slip_tau_d(&c->prm->slip, u[i], c->prm->ph, &dts, NULL);
            }
            w->res[i] = tl + CM_R(0.5) * c->sth * c->dy - ts;
            dr = dts; /* d tau_slip / d u_{n-1} */
        }
        if (jac) {
            /* d res_i / d u_{i-1}, u_i, u_{i+1} with dg/du = -+1/dy */
            if (i < n - 1) {
                CM_GB_AT(w->ab, ld, kl, ku, i, i - 1) = dl / c->dy;
                CM_GB_AT(w->ab, ld, kl, ku, i, i) = -(dr + dl) / c->dy;
                CM_GB_AT(w->ab, ld, kl, ku, i, i + 1) = dr / c->dy;
            } else {
                CM_GB_AT(w->ab, ld, kl, ku, i, i - 1) = -dl / c->dy;
                CM_GB_AT(w->ab, ld, kl, ku, i, i) = dl / c->dy - dr;
            }
        }
    }
    nrm = CM_R(0.0);
    for (int i = 0; i < n; i++) {
        real_t a = CM_FABS(w->res[i]);
        nrm = (a > nrm || !isfinite(a)) ? a : nrm;
    }
    return nrm;
}

/* One damped Newton step; returns the new residual norm (w->res holds the
 * residual at the accepted point) or a negative value on failure. */
static real_t newton_step(const fd_ctx *c, real_t *u, cm_1d_work *w,
                          real_t r0)
{
    const int n = c->prm->n, ld = CM_GB_LDAB(1, 1);
    (void)fd_residual(c, u, w, 1);
    for (int i = 0; i < n; i++) {
        w->du[i] = -w->res[i];
    }
    if (cm_gbtrf(n, 1, 1, w->ab, ld, w->ipiv) != 0 ||
        cm_gbtrs(n, 1, 1, w->ab, ld, w->ipiv, w->du) != 0) {
        return CM_R(-1.0);
    }
    real_t alpha = CM_R(1.0);
    for (int t = 0; t < CM_1D_LS_TRIALS; t++) {
        for (int i = 0; i < n; i++) {
            w->utrial[i] = u[i] + alpha * w->du[i];
        }
        real_t r = fd_residual(c, w->utrial, w, 0);
        if (isfinite(r) && r < (CM_R(1.0) - CM_R(1e-4) * alpha) * r0) {
            for (int i = 0; i < n; i++) {
                u[i] = w->utrial[i];
            }
            return r;
        }
        alpha *= CM_R(0.5);
    }
    return CM_R(-1.0);
}

/* Newton to tolerance at the current epsilon; returns iterations used. */
static int newton_solve(const fd_ctx *c, real_t *u, cm_1d_work *w,
                        real_t tol, real_t *res)
{
    real_t r = fd_residual(c, u, w, 0);
    int it = 0;
    for (it = 0; it < CM_1D_NEWTON_ITERS && r > tol; it++) {
        real_t rn = newton_step(c, u, w, r);
        if (rn < CM_R(0.0)) {
            break; /* no descent: keep the last finite iterate */
        }
        r = rn;
    }
    *res = r;
    return it;
}

/* Initial guess: the unregularised profile where it exists, else the
 * free-surface Bagnold shape. */
static void fd_initial_guess(const cm_1d_params *prm, cm_1d_result *out)
{
    cm_1d_params p0 = *prm;
    p0.rheo.eps = CM_R(0.0);
    if ((cm_1d_solve_unreg)(&p0, out) == CM_OK &&
        out->status == CM_1D_FLOWING) {
        return;
    }
    p0.top = CM_TOP_FREE;
    p0.ph = CM_R(0.0);
    (void)(cm_1d_solve_unreg)(&p0, out);
}

static void reg_fill(const fd_ctx *c, cm_1d_result *out)
{
    const cm_1d_params *prm = c->prm;
    const int n = prm->n;
    real_t tl, dl;
    fd_flux(c, out->u, n - 2, &tl, &dl);
    /* tau is linear: tau(y) = sin th (y - y0) through the last midpoint */
    real_t y0 = CM_R(1.0) - CM_R(0.5) * c->dy - tl / c->sth;
    real_t y1, y2;
    fill_grid(prm, y0, out); /* y, p, tau; u is the Newton solution */
    plug_edges(prm, y0, &y1, &y2);
    out->y0 = y0;
    out->y1 = clamp01(y1);
    out->y2 = clamp01(y2);
    out->uh = out->u[n - 1];
    out->tau_h = out->tau[n - 1];
    out->status = CM_1D_FLOWING;
}

/* Acceptance level of the final residual: CM_1D_NEWTON_RTOL times the
 * pressure scale, or the round-off floor of a midpoint flux,
 * eps_mach * phi * |u|/dy, whichever is larger; phi <= zeta_s p / eps is
 * largest in the (near-)rigid plug.  Newton itself iterates towards the
 * strict level and stops only there, on stagnation or at the bound. */
static real_t accept_level(const fd_ctx *c, const real_t *u)
{
    const cm_1d_params *prm = c->prm;
    real_t pscale = prm->ph + c->cth, umax = CM_R(0.0);
    for (int i = 0; i < prm->n; i++) {
        real_t a = CM_FABS(u[i]);
        umax = a > umax ? a : umax;
    }
    real_t phimax = prm->rheo.zeta_s * pscale / prm->rheo.eps;
    real_t floor_ = CM_R(16.0) * CM_REAL_EPSILON * phimax * umax / c->dy;
    real_t tol = CM_1D_NEWTON_RTOL * pscale;
    return tol > floor_ ? tol : floor_;
}

int (cm_1d_solve_reg)(const cm_1d_params *prm, cm_1d_work *w,
                    cm_1d_result *out)
{
    int rc = cm_1d_validate(prm);
    if (rc != CM_OK || out == NULL || w == NULL || !(prm->rheo.eps > 0)) {
        return rc != CM_OK ? rc : CM_ERR_ARG;
    }
    int regime = flow_regime(prm);
    if (regime != CM_1D_FLOWING) {
        if (regime == CM_1D_LOCKED) {
            set_locked(prm, out);
        } else {
            set_no_root(prm, out);
        }
        return CM_OK;
    }
    fd_ctx c = {prm, prm->rheo, CM_R(1.0) / (real_t)(prm->n - 1),
                CM_SIN(prm->theta), CM_COS(prm->theta)};
    fd_initial_guess(prm, out);
    real_t tol = CM_1D_NEWTON_RTOL * (prm->ph + c.cth);
    real_t res = CM_R(0.0);
    int iters = newton_solve(&c, out->u, w, tol, &res);
    reg_fill(&c, out);
    out->iters = iters;
    out->residual = res;
    out->converged = res <= accept_level(&c, out->u);
    return CM_OK;
}

int (cm_1d_solve)(const cm_1d_params *prm, cm_1d_work *w, cm_1d_result *out)
{
    if (prm == NULL) {
        return CM_ERR_ARG;
    }
    if (prm->rheo.eps > CM_R(0.0)) {
        return (cm_1d_solve_reg)(prm, w, out);
    }
    return (cm_1d_solve_unreg)(prm, out);
}
