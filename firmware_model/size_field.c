/*
 * size_field.c - particle size lambda, eq. (26) / (31).
 *
 *   D lambda / Dt = -(lambda delta / (4 T_c)) (1 + tanh(Y (p - p_crush(lambda))))
 *                                       (1 - tanh(psi (x - x_crush)))
 *
 * lambda is bilinear on the flow mesh (nodal values).  Scheme: semi-
 * Lagrangian.  For each node X the characteristic is traced back over dt
 * with a midpoint rule, lambda_old is interpolated bilinearly at the foot
 * X*, and the reaction is integrated exactly for a rate frozen at the
 * arrival node:
 *     lambda_new(X) = lambda_old(X*) exp(-r dt),   r >= 0.
 * Bilinear interpolation is a convex combination and exp(-r dt) is in
 * (0, 1], so lambda stays positive and never exceeds the largest inflow or
 * initial value (discrete maximum principle), for any dt.  Feet beyond the
 * inlet x = L take lambda_in; feet outside the walls are clamped to them.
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
    if (cm_mesh_rows(ny, wall_grading, g->eta) != CM_OK) {
        return CM_ERR_ARG;
    }
    return cm_mesh_columns(chan, nx, grading, g->xc);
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
    real_t hl = cm_h(&g->chan, x0);
    real_t hr = cm_h(&g->chan, x1);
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
    *y = cm_h(&g->chan, *x) * g->eta[j];
}

/* Foot of the characteristic through node (i, j), midpoint rule. */
static cm_loc foot(const cm_size_grid *g, const real_t *uvp, int i, int j,
                   real_t dt)
{
    real_t x, y;
    int k = i * (g->ny + 1) + j;
    cm_size_node_xy(g, i, j, &x, &y);
    real_t u = uvp[(size_t)3 * (size_t)k];
    real_t v = uvp[(size_t)3 * (size_t)k + 1];
    cm_loc m = locate(g, x - CM_R(0.5) * dt * u, y - CM_R(0.5) * dt * v);
    real_t um = interp(g, uvp, 3, m), vm = interp(g, uvp + 1, 3, m);
    return locate(g, x - dt * um, y - dt * vm);
}

int cm_size_step(const cm_size_grid *g, const cm_crush *cp,
                 const real_t *uvp, real_t dt, const real_t *lam_old,
                 real_t *lam_new)
{
    if (g == NULL || cp == NULL || uvp == NULL || lam_old == NULL ||
        lam_new == NULL || lam_old == lam_new || !(dt > CM_R(0.0))) {
        return CM_ERR_ARG;
    }
    for (int i = 0; i <= g->nx; i++) {
        for (int j = 0; j <= g->ny; j++) {
            int k = i * (g->ny + 1) + j;
            real_t x, y, lam;
            cm_size_node_xy(g, i, j, &x, &y);
            if (i == g->nx) {
                lam_new[k] = cp->lambda_in; /* inlet condition */
                continue;
            }
            cm_loc c = foot(g, uvp, i, j, dt);
            lam = c.inflow ? cp->lambda_in : interp(g, lam_old, 1, c);
            real_t r = cm_size_rate(cp, x, uvp[(size_t)3 * (size_t)k + 2], lam);
            lam_new[k] = lam * CM_EXP(-r * dt); /* exact for frozen r */
        }
    }
    return CM_OK;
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

/* Class k at node k0 from the foot c: eq. (26) with its own p_crush
 * (eq. 27) for the size; the mass fraction is carried unchanged. */
static void class_node(const cm_size_grid *g, const cm_crush *cp,
                       const cm_class_step *cs, cm_loc c, real_t sw_x,
                       real_t p, real_t dt, size_t at, int k)
{
    size_t off = (size_t)k * (size_t)cs->ld;
    real_t lam = c.inflow ? cs->lam_in[k] : interp(g, cs->lam_old + off, 1, c);
    real_t w = c.inflow ? cs->w_in[k] : interp(g, cs->w_old + off, 1, c);
    if (!cs->fixed_sizes) {
        lam *= CM_EXP(-rate_sw(cp, sw_x, p, lam) * dt); /* exact, frozen r */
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

int cm_size_step_classes(const cm_size_grid *g, const cm_crush *cp,
                         const real_t *uvp, real_t dt, const cm_class_step *cs)
{
    if (g == NULL || cp == NULL || uvp == NULL || !classes_ok(g, cs) ||
        !(dt > CM_R(0.0))) {
        return CM_ERR_ARG;
    }
    for (int i = 0; i <= g->nx; i++) {
        for (int j = 0; j <= g->ny; j++) {
            int n = i * (g->ny + 1) + j;
            real_t x, y;
            if (i == g->nx) {
                inlet_node(cs, (size_t)n);
                continue;
            }
            cm_size_node_xy(g, i, j, &x, &y);
            cm_loc c = foot(g, uvp, i, j, dt); /* one foot for all classes */
            real_t sw_x = switch_x(cp, x);
            real_t p = uvp[(size_t)3 * (size_t)n + 2];
            for (int k = 0; k < cs->K; k++) {
                class_node(g, cp, cs, c, sw_x, p, dt, (size_t)n, k);
            }
            if (cs->brk != NULL) {
                breakage_node(cp, cs, sw_x, p, dt, (size_t)n);
            }
        }
    }
    return CM_OK;
}
