/*
 * rheology.c - JFP mu(I) rheology, the wall slip law, the crushing
 * threshold and the flow bounds of section 2 (pure functions).
 *
 * Conventions (docs/model.md, which settles the paper's typos):
 *   - phi = p ( zeta_s / sqrt(eps^2 + g^2)
 *             + lambda sqrt(kappa) (zeta_2 - zeta_s)
 *               / (I0 sqrt(p) + lambda sqrt(kappa) g) ),   g = |gdot|;
 *   - slip: tau_nt = -( tau_w/u_w + zeta_w p / sqrt(u_w^2 + |u_t|^2) ) u_t,
 *     both terms opposing slip (eq. (5) prints + on the first: a typo);
 *   - gravity F = (-sin th, -cos th) in the bounds (18)-(20).
 *
 * Pressure floor.  p enters the rheology in two places: the overall
 * factor p of phi (and of tau_slip) and the sqrt(p) of I (eq. 16b) and of
 * phi's second term.  ONLY the square roots use pc = max(p, CM_P_FLOOR);
 * the overall factor uses p itself, so phi (and tau) stay proportional to
 * p and vanish at p = 0.  Below the floor d sqrt(pc)/dp = 0.
 */
#include <stddef.h>

#include "crusher.h"

/* Smallest denominator used for sqrt(eps^2 + g^2) when eps = 0 and g = 0
 * (eq. (3) is singular there): phi stays large and finite. */
#define RH_RATE_FLOOR (CM_REAL_EPSILON * CM_REAL_EPSILON)

/* sqrt(max(p, CM_P_FLOOR)): the one place the pressure floor applies. */
static real_t rh_sqrt_p(real_t p)
{
    return CM_SQRT(p > CM_P_FLOOR ? p : CM_P_FLOOR);
}

real_t cm_mu_of_I(const cm_rheo *r, real_t I)
{
    if (!(I > CM_R(0.0))) {
        return r->zeta_s; /* I = 0 (and invalid I < 0 or NaN) */
    }
    /* eq. (16a), as zeta_s + dz / (1 + I0/I): finite for I = +inf */
    return r->zeta_s + (r->zeta_2 - r->zeta_s) / (CM_R(1.0) + r->I0 / I);
}

real_t cm_inertial_number(const cm_rheo *r, real_t gdot, real_t p,
                          real_t lambda)
{
    /* eq. (16b) with rho_s -> kappa (docs/model.md); sqrt(p) floored */
    return CM_FABS(gdot) * lambda * CM_SQRT(r->kappa) / rh_sqrt_p(p);
}

/* The two brackets of phi/p and their derivatives in g (sec. 3.1):
 * a = zeta_s / sqrt(eps^2 + g^2), b = B / D with B = L dz,
 * D = I0 sqrt(pc) + L g, L = lambda sqrt(kappa). */
typedef struct {
    real_t a, da_dg;        /* Bercovier-Engelman term          */
    real_t b, db_dg, db_ds; /* mu(I) term; db_ds = db/d sqrt(pc) */
} rh_terms;

static void rh_static_term(const cm_rheo *r, real_t g, rh_terms *t)
{
    real_t q = CM_SQRT(r->eps * r->eps + g * g);
    if (q < RH_RATE_FLOOR) {
        /* eps = 0, g = 0: clamped, so the derivative is 0 */
        t->a = r->zeta_s / RH_RATE_FLOOR;
        t->da_dg = CM_R(0.0);
        return;
    }
    t->a = r->zeta_s / q; /* eq. (2); eq. (3) if eps = 0 */
    t->da_dg = -t->a * (g / q) / q; /* -zeta_s g / q^3, no q^3 underflow */
}

static void rh_dynamic_term(const cm_rheo *r, real_t g, real_t sp,
                            real_t lambda, rh_terms *t)
{
    real_t L = lambda * CM_SQRT(r->kappa);
    real_t B = L * (r->zeta_2 - r->zeta_s);
    real_t D = r->I0 * sp + L * g;
    if (!(D > CM_R(0.0))) {
        /* only with I0 = 0 and L g = 0 (invalid I0): term taken as 0 */
        t->b = CM_R(0.0);
        t->db_dg = CM_R(0.0);
        t->db_ds = CM_R(0.0);
        return;
    }
    t->b = B / D; /* eq. (2), second term */
    t->db_dg = -B * L / (D * D);
    t->db_ds = -B * r->I0 / (D * D);
}

void cm_phi_d(const cm_rheo *r, real_t gdot, real_t p, real_t lambda,
              real_t *phi, real_t *dphi_dg, real_t *dphi_dp)
{
    const real_t g = CM_FABS(gdot);
    const real_t sp = rh_sqrt_p(p);
    rh_terms t;
    rh_static_term(r, g, &t);
    rh_dynamic_term(r, g, sp, lambda, &t);
    if (phi != NULL) {
        *phi = p * (t.a + t.b); /* sec. 3.1 / eq. (2) */
    }
    if (dphi_dg != NULL) {
        *dphi_dg = p * (t.da_dg + t.db_dg);
    }
    if (dphi_dp != NULL) {
        /* d sqrt(pc)/dp = 1/(2 sqrt(p)) above the floor, 0 below */
        real_t ds_dp = p > CM_P_FLOOR ? CM_R(0.5) / sp : CM_R(0.0);
        *dphi_dp = t.a + t.b + p * t.db_ds * ds_dp;
    }
}

real_t cm_phi(const cm_rheo *r, real_t gdot, real_t p, real_t lambda)
{
    real_t phi;
    cm_phi_d(r, gdot, p, lambda, &phi, NULL, NULL);
    return phi;
}

int cm_inverse_rate(const cm_rheo *r, real_t tau, real_t p, real_t lambda,
                    real_t *rate)
{
    const real_t L = lambda * CM_SQRT(r->kappa);
    const real_t at = CM_FABS(tau);
    if (rate == NULL || !(L > CM_R(0.0)) || !(r->I0 > CM_R(0.0)) ||
        !(at <= CM_REAL_MAX) || !(p <= CM_REAL_MAX)) {
        return CM_ERR_ARG; /* also rejects NaN and inf */
    }
    if (at <= r->zeta_s * p) {
        *rate = CM_R(0.0); /* rigid zone */
        return CM_OK;
    }
    if (at >= r->zeta_2 * p) {
        return CM_ERR_ARG; /* mu(I) < zeta_2: no finite rate */
    }
    /* eq. (8) with s = sign(tau):
     * du/dy = s I0 sqrt(p) (|tau| - zeta_s p) / (L (zeta_2 p - |tau|)) */
    real_t mag = r->I0 * rh_sqrt_p(p) * (at - r->zeta_s * p) /
                 (L * (r->zeta_2 * p - at));
    *rate = tau > CM_R(0.0) ? mag : -mag;
    return CM_OK;
}

/* ---- wall slip (eq. 5, signs of docs/model.md) ---------------------------- */

/* sqrt(u_w^2 + u^2), kept away from 0 (u_w = 0 and u = 0 is degenerate). */
static real_t rh_slip_q(const cm_slip *s, real_t u)
{
    real_t q = CM_SQRT(s->u_omega * s->u_omega + u * u);
    return q > RH_RATE_FLOOR ? q : RH_RATE_FLOOR;
}

/* tau_w/u_w; the linear term is dropped for an invalid u_w <= 0. */
static real_t rh_slip_lin(const cm_slip *s)
{
    return s->u_omega > CM_R(0.0) ? s->tau_omega / s->u_omega : CM_R(0.0);
}

void cm_slip_coef(const cm_slip *s, real_t ut_mag, real_t p, real_t *k,
                  real_t *dk_dut, real_t *dk_dp)
{
    const real_t u = CM_FABS(ut_mag);
    const real_t q = rh_slip_q(s, u);
    if (k != NULL) {
        *k = rh_slip_lin(s) + s->zeta_w * p / q; /* eq. (5) */
    }
    if (dk_dut != NULL) {
        *dk_dut = -(s->zeta_w * p / q) * (u / q) / q; /* -zeta_w p u / q^3 */
    }
    if (dk_dp != NULL) {
        *dk_dp = s->zeta_w / q;
    }
}

real_t cm_slip_tau(const cm_slip *s, real_t ut, real_t p)
{
    real_t k;
    cm_slip_coef(s, ut, p, &k, NULL, NULL);
    return -k * ut; /* sec. 2, scalar form of eq. (5) */
}

void cm_slip_tau_d(const cm_slip *s, real_t ut, real_t p, real_t *dtau_du,
                   real_t *dtau_dp)
{
    const real_t q = rh_slip_q(s, ut);
    if (dtau_du != NULL) {
        /* d/du (-k(|u|) u) = -tau_w/u_w - zeta_w p u_w^2 / q^3 */
        real_t w = s->u_omega / q;
        *dtau_du = -rh_slip_lin(s) - (s->zeta_w * p / q) * w * w;
    }
    if (dtau_dp != NULL) {
        *dtau_dp = -s->zeta_w * ut / q;
    }
}

/* ---- crushing threshold (eq. 27) -------------------------------------- */

/* lambda must be > 0; for lambda <= 0 (or NaN) p_crush = CM_REAL_MAX
 * (the threshold of an infinitely small grain) and its derivative 0. */
real_t cm_p_crush(real_t c, real_t E_e, real_t s_c, real_t lambda)
{
    if (!(lambda > CM_R(0.0))) {
        return CM_REAL_MAX;
    }
    real_t x = CM_R(2.0) * s_c / lambda;
    return c * (E_e / CM_PI) * x * CM_SQRT(x); /* eq. (27) */
}

real_t cm_p_crush_dlambda(real_t c, real_t E_e, real_t s_c, real_t lambda)
{
    if (!(lambda > CM_R(0.0))) {
        return CM_R(0.0);
    }
    /* d/dlambda of eq. (27): -(3/2) p_crush / lambda */
    return CM_R(-1.5) * cm_p_crush(c, E_e, s_c, lambda) / lambda;
}

/* ---- flow bounds (eqs. 18-20) ----------------------------------------- */

/* (zeta F_y - F_x) / (2 zeta) with F = (-sin th, -cos th)   (eq. 18).
 * zeta <= 0 has no bound: CM_REAL_MAX (the zeta -> 0+ limit for
 * 0 < theta < pi). */
static real_t rh_bound18(real_t theta, real_t zeta)
{
    if (!(zeta > CM_R(0.0))) {
        return CM_REAL_MAX;
    }
    real_t Fx = -CM_SIN(theta);
    real_t Fy = -CM_COS(theta);
    return (zeta * Fy - Fx) / (CM_R(2.0) * zeta);
}

void cm_ph_bounds(real_t theta, real_t zeta_s, real_t zeta_2, real_t *lo18,
                  real_t *hi18)
{
    if (lo18 != NULL) {
        *lo18 = rh_bound18(theta, zeta_2); /* eq. (18), left */
    }
    if (hi18 != NULL) {
        *hi18 = rh_bound18(theta, zeta_s); /* eq. (18), right */
    }
}

int cm_theta_flows(real_t theta, real_t zeta_s, real_t zeta_2)
{
    real_t t = CM_TAN(theta);
    return zeta_s < t && t < zeta_2; /* eq. (20) */
}
