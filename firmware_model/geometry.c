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

real_t cm_stroke_ph(real_t p_low, real_t p_high, real_t R, real_t t)
{
    /* eq. (25c) as printed: range [p_low, 2 p_high - p_low], period 1/R */
    real_t arg = CM_R(2.0) * CM_PI * R * t - CM_R(0.5) * CM_PI;
    return p_low + (p_high - p_low) * (CM_R(1.0) + CM_SIN(arg));
}
