/*
 * size_field.c - particle size lambda, eq. (26) / (31).
 *
 *   D lambda / Dt = -(lambda delta / (4 T_c)) (1 + tanh(Y (p - p_crush(lambda))))
 *                                       (1 - tanh(psi (x - x_crush)))
 *
 * lambda is bilinear on the flow mesh (nodal values).  Scheme: semi-
 * Lagrangian.  For each node X the characteristic is traced back over dt
 * in n sub-steps of dt/n, each with a midpoint rule (n = 1: one step),
 * lambda_old is interpolated bilinearly once, at the foot X*, and the
 * reaction is integrated forward along the path, exactly for the rate
 * frozen over each sub-step at its arrival point:
 *     lambda_new(X) = lambda_old(X*) prod_k exp(-r_k dt/n),   r_k >= 0.
 * The model chooses n per tick from the Courant number (model.c,
 * docs/model.md), so each sub-step moves material at most about a cell.
 * Bilinear interpolation is a convex combination and each exp(-r dt/n) is
 * in (0, 1], so lambda stays positive and never exceeds the largest inflow
 * or initial value (discrete maximum principle), for any dt and n.  Feet
 * beyond the inlet x = L take lambda_in (the path starts at the sub-step
 * that crossed it); feet outside the walls are clamped to them.
 * Order: first in time (frozen reaction), first to second in space
 * (interpolation error O(h^2/dt)); see docs/model.md.
 */
#include "crusher.h"

#include <stddef.h>

/* The position switch 1 - tanh(psi (x - x_crush)) of eq. (26). */
static real_t switch_x(const cm_crush *cp, real_t x)
{
    return CM_R(1.0) - CM_TANH(cp->psi * (x - cp->x_crush));
}

/* Eq. (26)'s rate with the position switch sw_x given (one per node,
 * shared by the classes); the same operations, in the same order, as the
 * one-size rate. */
static real_t rate_sw(const cm_crush *cp, real_t sw_x, real_t p,
                      real_t lambda)
{
    real_t pc = cm_p_crush(cp->c, cp->E_e, cp->s_c, lambda); /* eq. (27) */
    real_t sw_p = CM_R(1.0) + CM_TANH(cp->upsilon * (p - pc));
    return cp->delta / (CM_R(4.0) * cp->T_c) * sw_p * sw_x;
}

/* Reaction rate r of eq. (26): D lambda/Dt = -r lambda. */
real_t cm_size_rate(const cm_crush *cp, real_t x, real_t p, real_t lambda)
{
    return rate_sw(cp, switch_x(cp, x), p, lambda);
}

int (cm_size_grid_init)(cm_size_grid *g, int nx, int ny,
                        const cm_channel *chan, real_t grading,
                        real_t wall_grading)
{
    if (g == NULL || chan == NULL || ny < 1 || ny > CM_MAX_NY) {
        return CM_ERR_ARG;
    }
    g->nx = nx;
    g->ny = ny;
    g->chan = *chan;
    if (cm_mesh_rows(ny, wall_grading, g->eta) != CM_OK ||
        cm_mesh_columns(chan, nx, grading, g->xc) != CM_OK) {
        return CM_ERR_ARG;
    }
    for (int i = 0; i <= nx; i++) { /* the column gaps, read every step */
        g->hc[i] = cm_h(chan, g->xc[i]);
    }
    return CM_OK;
}

/* Locate (x, y) in the mapped mesh: cell (i, j) and local (s, t) in [0,1].
 * Inside a cell the bilinear map is x = x_i + s (x_{i+1} - x_i),
 * y = (j + t)/ny * ((1-s) h_i + s h_{i+1}), so the inverse is exact. */
typedef struct {
    int i, j;
    real_t s, t;
    int inflow; /* foot beyond the inlet */
} cm_loc;

static cm_loc locate(const cm_size_grid *g, real_t x, real_t y)
{
    cm_loc c = {0, 0, CM_R(0.0), CM_R(0.0), 0};
    c.inflow = x >= g->chan.L;
    c.i = cm_interval_of(g->xc, g->nx, x);
    real_t x0 = g->xc[c.i], x1 = g->xc[c.i + 1];
    c.s = c.inflow ? CM_R(1.0) : (x - x0) / (x1 - x0);
    c.s = c.s < CM_R(0.0) ? CM_R(0.0) : (c.s > CM_R(1.0) ? CM_R(1.0) : c.s);
    real_t hl = g->hc[c.i];
    real_t hr = g->hc[c.i + 1];
    real_t H = (CM_R(1.0) - c.s) * hl + c.s * hr;
    real_t sy = y / H;
    sy = sy < CM_R(0.0) ? CM_R(0.0) : (sy > CM_R(1.0) ? CM_R(1.0) : sy);
    c.j = cm_interval_of(g->eta, g->ny, sy);
    c.t = (sy - g->eta[c.j]) / (g->eta[c.j + 1] - g->eta[c.j]);
    return c;
}

static real_t lerp(real_t a, real_t b, real_t t) { return a + t * (b - a); }

static real_t min4(real_t a, real_t b, real_t c, real_t d)
{
    real_t m = a < b ? a : b;
    m = m < c ? m : c;
    return m < d ? m : d;
}

static real_t max4(real_t a, real_t b, real_t c, real_t d)
{
    real_t m = a > b ? a : b;
    m = m > c ? m : c;
    return m > d ? m : d;
}

/* Bilinear interpolation of a nodal field with stride and offset.  The
 * lerp form reproduces a constant exactly, and the clamp to the corner
 * range makes the discrete maximum principle exact in floating point
 * (a convex combination can otherwise overshoot by an ulp). */
static real_t interp(const cm_size_grid *g, const real_t *f, int stride,
                     cm_loc c)
{
    int n0 = c.i * (g->ny + 1) + c.j, n1 = n0 + g->ny + 1;
    real_t a = f[(size_t)n0 * (size_t)stride];
    real_t b = f[(size_t)(n0 + 1) * (size_t)stride];
    real_t d = f[(size_t)n1 * (size_t)stride];
    real_t e = f[(size_t)(n1 + 1) * (size_t)stride];
    real_t v = lerp(lerp(a, b, c.t), lerp(d, e, c.t), c.s);
    real_t lo = min4(a, b, d, e), hi = max4(a, b, d, e);
    return v < lo ? lo : (v > hi ? hi : v);
}

real_t cm_size_eval(const cm_size_grid *g, const real_t *lam, real_t x,
                    real_t y)
{
    return interp(g, lam, 1, locate(g, x, y));
}

void cm_size_node_xy(const cm_size_grid *g, int i, int j, real_t *x,
                     real_t *y)
{
    *x = g->xc[i];
    *y = g->hc[i] * g->eta[j];
}

/* Physical point of a location (the inverse of locate inside the mesh). */
static void loc_xy(const cm_size_grid *g, cm_loc c, real_t *x, real_t *y)
{
    real_t x0 = g->xc[c.i], x1 = g->xc[c.i + 1];
    real_t H = (CM_R(1.0) - c.s) * g->hc[c.i] + c.s * g->hc[c.i + 1];
    *x = x0 + c.s * (x1 - x0);
    *y = lerp(g->eta[c.j], g->eta[c.j + 1], c.t) * H;
}

/* One midpoint step of the characteristic back over dt from (x, y) with
 * velocity (u, v) there (eq. 26's D/Dt: dX/dt = u(X)):
 * X_half = X - dt/2 u(X), X* = X - dt u(X_half); *xs = x of X* before
 * it is located (beyond the inlet when the path leaves through it). */
static cm_loc back_step(const cm_size_grid *g, const real_t *uvp, real_t x,
                        real_t y, real_t u, real_t v, real_t dt, real_t *xs)
{
    cm_loc m = locate(g, x - CM_R(0.5) * dt * u, y - CM_R(0.5) * dt * v);
    real_t um = interp(g, uvp, 3, m), vm = interp(g, uvp + 1, 3, m);
    *xs = x - dt * um;
    return locate(g, *xs, y - dt * vm);
}

/* The share of the step from x (inside) to xs (beyond the inlet x = L)
 * that lies inside: the time inflow material has spent in the chamber. */
static real_t inside_share(const cm_size_grid *g, real_t x, real_t xs)
{
    real_t th = xs > x ? (g->chan.L - x) / (xs - x) : CM_R(1.0);
    return th < CM_R(0.0) ? CM_R(0.0) : (th > CM_R(1.0) ? CM_R(1.0) : th);
}

/* The characteristic through a node in n sub-steps of dt/n: its foot and,
 * for each sub-step k = first .. n-1, the position switch and the pressure
 * at the sub-step's arrival point (the node for k = n-1), where eq. (26)'s
 * rate is frozen over that sub-step.  A path that leaves through the inlet
 * x = L starts there with lambda_in, at sub-step `first`, which then lasts
 * dt_first, its share inside the chamber (else dt_first = dts). */
typedef struct {
    cm_loc foot;
    int n, first;
    real_t dts, dt_first;
    real_t sw[CM_SIZE_MAX_SUBSTEPS], p[CM_SIZE_MAX_SUBSTEPS];
} cm_path;

static void trace(const cm_size_grid *g, const cm_crush *cp,
                  const real_t *uvp, int i, int j, real_t dt, int n,
                  cm_path *pa)
{
    real_t x, y, xs;
    int node = i * (g->ny + 1) + j;
    size_t k3 = (size_t)3 * (size_t)node;
    real_t u = uvp[k3], v = uvp[k3 + 1];
    cm_size_node_xy(g, i, j, &x, &y);
    pa->n = n;
    pa->first = 0;
    pa->dts = dt / (real_t)n;
    pa->dt_first = pa->dts;
    pa->sw[n - 1] = switch_x(cp, x);
    pa->p[n - 1] = uvp[k3 + 2];
    for (int k = n - 1; k >= 0; k--) { /* at most CM_SIZE_MAX_SUBSTEPS */
        pa->foot = back_step(g, uvp, x, y, u, v, pa->dts, &xs);
        if (pa->foot.inflow) {
            pa->dt_first = inside_share(g, x, xs) * pa->dts;
        }
        if (pa->foot.inflow || k == 0) {
            pa->first = k;
            break;
        }
        loc_xy(g, pa->foot, &x, &y);
        u = interp(g, uvp, 3, pa->foot);
        v = interp(g, uvp + 1, 3, pa->foot);
        pa->sw[k - 1] = switch_x(cp, x);
        pa->p[k - 1] = interp(g, uvp + 2, 3, pa->foot);
    }
}

/* The duration of sub-step k of the path. */
static real_t sub_dt(const cm_path *pa, int k)
{
    return k == pa->first ? pa->dt_first : pa->dts;
}

/* Eq. (26) along the path from the foot value lam: over each sub-step
 * lambda *= exp(-r dts), exact for r frozen at the sub-step's arrival
 * point with the size it starts with (n = 1: the node, the foot's size). */
static real_t react(const cm_crush *cp, const cm_path *pa, real_t lam)
{
    for (int k = pa->first; k < pa->n; k++) {
        lam *= CM_EXP(-rate_sw(cp, pa->sw[k], pa->p[k], lam) * sub_dt(pa, k));
    }
    return lam;
}

static int substeps_ok(int n)
{
    return n >= 1 && n <= CM_SIZE_MAX_SUBSTEPS;
}

int cm_size_step_sub(const cm_size_grid *g, const cm_crush *cp,
                     const real_t *uvp, real_t dt, int n,
                     const real_t *lam_old, real_t *lam_new)
{
    if (g == NULL || cp == NULL || uvp == NULL || lam_old == NULL ||
        lam_new == NULL || lam_old == lam_new || !(dt > CM_R(0.0)) ||
        !substeps_ok(n)) {
        return CM_ERR_ARG;
    }
    for (int i = 0; i <= g->nx; i++) {
        for (int j = 0; j <= g->ny; j++) {
            int k = i * (g->ny + 1) + j;
            cm_path pa;
            if (i == g->nx) {
                lam_new[k] = cp->lambda_in; /* inlet condition */
                continue;
            }
            trace(g, cp, uvp, i, j, dt, n, &pa);
            real_t lam = pa.foot.inflow ? cp->lambda_in
                                        : interp(g, lam_old, 1, pa.foot);
            lam_new[k] = react(cp, &pa, lam);
        }
    }
    return CM_OK;
}

int cm_size_step(const cm_size_grid *g, const cm_crush *cp,
                 const real_t *uvp, real_t dt, const real_t *lam_old,
                 real_t *lam_new)
{
    return cm_size_step_sub(g, cp, uvp, dt, 1, lam_old, lam_new);
}

/* ---- K size classes sharing the feet -------------------------------- */
static int classes_ok(const cm_size_grid *g, const cm_class_step *cs)
{
    return cs != NULL && cs->K >= 1 && cs->K <= CM_GRADING_MAX_K &&
           cs->ld >= (g->nx + 1) * (g->ny + 1) && cs->lam_in != NULL &&
           cs->w_in != NULL && cs->lam_old != NULL && cs->w_old != NULL &&
           cs->lam_new != NULL && cs->w_new != NULL &&
           cs->lam_old != cs->lam_new && cs->w_old != cs->w_new;
}

/* Class k at node `at` from the path's foot: eq. (26) with its own
 * p_crush (eq. 27) for the size along the path; the mass fraction is
 * carried unchanged. */
static void class_node(const cm_size_grid *g, const cm_crush *cp,
                       const cm_class_step *cs, const cm_path *pa, size_t at,
                       int k)
{
    size_t off = (size_t)k * (size_t)cs->ld;
    cm_loc c = pa->foot;
    real_t lam = c.inflow ? cs->lam_in[k] : interp(g, cs->lam_old + off, 1, c);
    real_t w = c.inflow ? cs->w_in[k] : interp(g, cs->w_old + off, 1, c);
    if (!cs->fixed_sizes) {
        lam = react(cp, pa, lam); /* exact for r frozen per sub-step */
    }
    cs->lam_new[off + at] = cs->fixed_sizes ? cs->lam_in[k] : lam;
    cs->w_new[off + at] = w;
}

/* One breakage step at a node (population balance, docs/grading.md):
 * class j loses beta_j = w_j (1 - exp(-S_j dt)) with the selection rate
 * S_j = r(lambda_j) of eq. (26), class i <= j gains b_ij beta_j; the
 * columns of b sum to 1, so sum_i w_i is kept to round-off. */
static void breakage_node(const cm_crush *cp, const cm_class_step *cs,
                          real_t sw_x, real_t p, real_t dt, size_t at)
{
    real_t beta[CM_GRADING_MAX_K];
    for (int j = 0; j < cs->K; j++) {
        real_t S = rate_sw(cp, sw_x, p, cs->lam_in[j]);
        beta[j] = cs->w_new[(size_t)j * (size_t)cs->ld + at] *
                  -CM_EXPM1(-S * dt);
    }
    for (int i = 0; i < cs->K; i++) {
        real_t gain = CM_R(0.0);
        for (int j = i; j < cs->K; j++) {
            gain += cs->brk[(size_t)i * CM_GRADING_MAX_K + (size_t)j] * beta[j];
        }
        cs->w_new[(size_t)i * (size_t)cs->ld + at] += gain - beta[i];
    }
}

static void inlet_node(const cm_class_step *cs, size_t at)
{
    for (int k = 0; k < cs->K; k++) {
        size_t off = (size_t)k * (size_t)cs->ld;
        cs->lam_new[off + at] = cs->lam_in[k]; /* inlet condition */
        cs->w_new[off + at] = cs->w_in[k];
    }
}

int cm_size_step_classes_sub(const cm_size_grid *g, const cm_crush *cp,
                             const real_t *uvp, real_t dt, int n,
                             const cm_class_step *cs)
{
    if (g == NULL || cp == NULL || uvp == NULL || !classes_ok(g, cs) ||
        !(dt > CM_R(0.0)) || !substeps_ok(n)) {
        return CM_ERR_ARG;
    }
    for (int i = 0; i <= g->nx; i++) {
        for (int j = 0; j <= g->ny; j++) {
            int n_at = i * (g->ny + 1) + j;
            size_t at = (size_t)n_at;
            cm_path pa;
            if (i == g->nx) {
                inlet_node(cs, at);
                continue;
            }
            trace(g, cp, uvp, i, j, dt, n, &pa); /* one path for all classes */
            for (int k = 0; k < cs->K; k++) {
                class_node(g, cp, cs, &pa, at, k);
            }
            for (int k = pa.first; cs->brk != NULL && k < pa.n; k++) {
                breakage_node(cp, cs, pa.sw[k], pa.p[k], sub_dt(&pa, k), at);
            }
        }
    }
    return CM_OK;
}

int cm_size_step_classes(const cm_size_grid *g, const cm_crush *cp,
                         const real_t *uvp, real_t dt, const cm_class_step *cs)
{
    return cm_size_step_classes_sub(g, cp, uvp, dt, 1, cs);
}
