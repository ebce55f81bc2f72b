/*
 * geometry.c - channel shape h(x) (eq. 22) and the test stroke p_h(t)
 * (eq. 25c as printed).
 *
 * The cubic is written h(x) = h_out + c1 x + c2 x^2 + c3 x^3 and evaluated
 * in Horner form.  x is not clipped to [0, L].  L must be > 0; for an
 * invalid L <= 0 the quadratic and cubic coefficients are taken as 0
 * (h = h_out + x tan(alpha)), so no division by zero occurs.
 */
#include "crusher.h"

typedef struct {
    real_t c0, c1, c2, c3;
} geo_cubic;

/* Coefficients of eq. (22) with h(L) = 1 (the inlet gap is the length
 * scale). */
static geo_cubic geo_coeffs(const cm_channel *g)
{
    geo_cubic c;
    c.c0 = g->h_out;
    c.c1 = g->tan_alpha;
    c.c2 = CM_R(0.0);
    c.c3 = CM_R(0.0);
    if (g->L > CM_R(0.0)) {
        real_t L = g->L;
        real_t dh = CM_R(1.0) - g->h_out;
        /* eq. (22) */
        c.c2 = CM_R(3.0) * dh / (L * L) -
               (CM_R(2.0) * g->tan_alpha + g->tan_beta) / L;
        c.c3 = CM_R(-2.0) * dh / (L * L * L) +
               (g->tan_alpha + g->tan_beta) / (L * L);
    }
    return c;
}

real_t cm_h(const cm_channel *g, real_t x)
{
    geo_cubic c = geo_coeffs(g);
    return c.c0 + x * (c.c1 + x * (c.c2 + x * c.c3)); /* eq. (22) */
}

real_t cm_dh(const cm_channel *g, real_t x)
{
    geo_cubic c = geo_coeffs(g);
    /* d/dx of eq. (22) */
    return c.c1 + x * (CM_R(2.0) * c.c2 + x * CM_R(3.0) * c.c3);
}

/* A point within CM_CORNER_R gaps of a top corner whose end wall is
 * sloped.  There v = 0 on the end (eq. 25) and u.n = 0 on the wall
 * (sec. 3.1, model-notes) leave u = 0: a stagnation point where |u| ~ r^0.3 and the
 * continuous pressure is compressive and singular (docs/reference.md
 * "The outlet corner").  A negative discrete p there is the bilinear
 * field's overshoot next to it, not tension (docs/model.md "Tension").
 * A flat end (tan alpha or tan beta = 0) has no such corner. */
int cm_singular_corner(const cm_channel *g, real_t x, real_t y)
{
    const real_t ho = g->h_out, hl = cm_h(g, g->L);
    const real_t d0 = CM_SQRT(x * x + (y - ho) * (y - ho));
    const real_t d1 = CM_SQRT((x - g->L) * (x - g->L) + (y - hl) * (y - hl));
    return (g->tan_alpha != CM_R(0.0) && d0 < CM_CORNER_R * ho) ||
           (g->tan_beta != CM_R(0.0) && d1 < CM_CORNER_R * hl);
}

real_t cm_stroke_ph(real_t p_low, real_t p_high, real_t R, real_t t)
{
    /* eq. (25c) as printed: range [p_low, 2 p_high - p_low], period 1/R */
    real_t arg = CM_R(2.0) * CM_PI * R * t - CM_R(0.5) * CM_PI;
    return p_low + (p_high - p_low) * (CM_R(1.0) + CM_SIN(arg));
}

/* 1 + A exp(-x / h_out) at a sloped outlet: the columns cluster within
 * about h_out of its pinned corner (config.h CM_MESH_OUTLET_CLUSTER);
 * exactly 1 for alpha = 0.  h_out > 0: cm_mesh_columns checked h(0). */
static real_t outlet_cluster(const cm_channel *g, real_t x)
{
    if (g->tan_alpha == CM_R(0.0)) {
        return CM_R(1.0);
    }
    return CM_R(1.0) + CM_MESH_OUTLET_CLUSTER * CM_EXP(-x / g->h_out);
}

/* Density h(x)^-grading of the column parameter s at the midpoint of
 * sub-interval k of [0, L], times the outlet clustering when graded; 0
 * when h <= 0 there (refused by the caller). */
static real_t grade_density(const cm_channel *g, real_t grading, int k)
{
    real_t w = g->L / (real_t)CM_GRADE_SAMPLES;
    real_t x = ((real_t)k + CM_R(0.5)) * w;
    real_t h = cm_h(g, x);
    if (!(h > CM_R(0.0))) {
        return CM_R(0.0);
    }
    if (grading == CM_R(0.0)) {
        return CM_R(1.0);
    }
    return CM_POW(h, -grading) * outlet_cluster(g, x);
}

int cm_mesh_columns(const cm_channel *g, int nx, real_t grading, real_t *xc)
{
    if (g == NULL || xc == NULL || nx < 1 || nx > CM_MAX_NX ||
        !(g->L > CM_R(0.0)) || !(grading >= CM_R(0.0)) ||
        !(grading <= CM_R(1.0)) || !(cm_h(g, CM_R(0.0)) > CM_R(0.0)) ||
        !(cm_h(g, g->L) > CM_R(0.0))) {
        return CM_ERR_ARG;
    }
    real_t total = CM_R(0.0);
    for (int k = 0; k < CM_GRADE_SAMPLES; k++) {
        real_t d = grade_density(g, grading, k);
        if (!(d > CM_R(0.0)) || !(d < CM_REAL_MAX)) {
            return CM_ERR_ARG;
        }
        total += d;
    }
    /* walk the cumulative once; column i sits where it reaches i/nx */
    const real_t w = g->L / (real_t)CM_GRADE_SAMPLES;
    real_t cum = CM_R(0.0);
    int i = 1;
    xc[0] = CM_R(0.0);
    for (int k = 0; k < CM_GRADE_SAMPLES && i < nx; k++) {
        real_t d = grade_density(g, grading, k);
        while (i < nx && cum + d >= total * (real_t)i / (real_t)nx) {
            real_t frac = (total * (real_t)i / (real_t)nx - cum) / d;
            xc[i] = ((real_t)k + frac) * w;
            i++;
        }
        cum += d;
    }
    for (; i <= nx; i++) {
        xc[i] = g->L; /* round-off can leave the last targets unreached */
    }
    xc[nx] = g->L;
    return CM_OK;
}

int cm_interval_of(const real_t *z, int n, real_t x)
{
    int lo = 0, hi = n; /* invariant: z[lo] <= x < z[hi] (after clip) */
    for (int it = 0; it < 32 && hi - lo > 1; it++) {
        int mid = (lo + hi) / 2;
        if (x >= z[mid]) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    return lo;
}

int cm_mesh_rows(int ny, real_t wall_grading, real_t *eta)
{
    if (eta == NULL || ny < 1 || ny > CM_MAX_NY ||
        !(wall_grading >= CM_R(0.0)) || !(wall_grading <= CM_R(1.0))) {
        return CM_ERR_ARG;
    }
    for (int j = 0; j <= ny; j++) {
        real_t s = (real_t)j / (real_t)ny;
        real_t c = CM_R(0.5) * (CM_R(1.0) - CM_COS(CM_PI * s));
        eta[j] = (CM_R(1.0) - wall_grading) * s + wall_grading * c;
    }
    eta[0] = CM_R(0.0);
    eta[ny] = CM_R(1.0);
    return CM_OK;
}
