/*
 * crusher.h - public API of the cone-crusher soft sensor (prefix cm_).
 *
 * Model: Bain, Billingham, Houston & Lowndes (2015), "Flows of granular
 * material in two-dimensional channels".  Equation numbers below are the
 * paper's; ../shared/model-notes.md settles its typos (see docs/model.md).
 *
 * Everything is non-dimensional with the paper's scalings.  Channel
 * coordinates: x along the base, y across; gravity F = (-sin th, -cos th);
 * material flows toward -x, so velocities along x are <= 0.
 *
 * No function here allocates; all storage is static or caller-owned and
 * sized by the capacities in config.h.
 */
#ifndef CM_CRUSHER_H
#define CM_CRUSHER_H

#include "config.h"

/* ===================================================================== */
/* Status codes                                                          */
/* ===================================================================== */
enum {
    CM_OK = 0,
    CM_ERR_ARG = -1,      /* an argument is out of range or not finite */
    CM_ERR_CAPACITY = -2, /* a size exceeds a compile-time capacity    */
    CM_ERR_SINGULAR = -3  /* exactly zero pivot in a factorisation     */
};

/* ===================================================================== */
/* Banded LU with partial pivoting (LAPACK dgbtf2 / dgbtrs layout)       */
/* ===================================================================== */
/*
 * Column-major band storage, 0-based: A(i,j) lives at
 *     ab[(kl + ku + i - j) + j * ldab],   max(0,j-ku) <= i <= min(n-1,j+kl),
 * with ldab >= 2*kl + ku + 1.  The first kl rows take the fill-in of the
 * row interchanges and need not be set on entry.
 */
#define CM_GB_LDAB(kl, ku) (2 * (kl) + (ku) + 1)
#define CM_GB_AT(ab, ldab, kl, ku, i, j) \
    ((ab)[(size_t)((kl) + (ku) + (i) - (j)) + (size_t)(j) * (size_t)(ldab)])

/* Factor A = P L U in place.  Returns 0 on success, k > 0 if U(k,k) (1-based)
 * is exactly zero (the factorisation is completed but U is singular), or
 * CM_ERR_ARG for bad sizes.  No tiny pivot is ever substituted. */
int cm_gbtrf(int n, int kl, int ku, real_t *ab, int ldab, int *ipiv);

/* Solve A x = b with the factors from cm_gbtrf; b is overwritten by x. */
int cm_gbtrs(int n, int kl, int ku, const real_t *ab, int ldab,
             const int *ipiv, real_t *b);

/* ===================================================================== */
/* Rheology and boundary laws (pure functions)                           */
/* ===================================================================== */
typedef struct {
    real_t zeta_s; /* static friction coefficient, tan(phi_s)        */
    real_t zeta_2; /* limiting friction coefficient, tan(phi_2)      */
    real_t I0;     /* inertial number constant                        */
    real_t kappa;  /* packing fraction (rho_s in the paper's I)       */
    real_t eps;    /* Bercovier-Engelman regularisation, >= 0         */
} cm_rheo;

typedef struct {
    real_t zeta_w;    /* wall friction coefficient, tan(phi_w); 0 = free slip */
    real_t tau_omega; /* smoothing stress                                     */
    real_t u_omega;   /* smoothing speed, > 0                                 */
} cm_slip;

/* mu(I) = zeta_s + (zeta_2 - zeta_s) I / (I0 + I)   (eq. 16a). */
real_t cm_mu_of_I(const cm_rheo *r, real_t I);

/* I = |gdot| lambda sqrt(kappa / p)   (eq. 16b); p clamped at CM_P_FLOOR. */
real_t cm_inertial_number(const cm_rheo *r, real_t gdot, real_t p,
                          real_t lambda);

/* Effective viscosity phi(|gdot|, p, lambda), eq. (2) with r->eps > 0 and
 * eq. (3) with r->eps = 0 (then gdot must be > 0); the 2D phi of sec. 3.1.
 * p is clamped at CM_P_FLOOR inside sqrt(p). */
real_t cm_phi(const cm_rheo *r, real_t gdot, real_t p, real_t lambda);

/* phi and its partial derivatives d phi/d|gdot| and d phi/dp (the latter
 * is the derivative of the clamped expression: 0 in sqrt(p) below the
 * floor).  Any output pointer may be NULL. */
void cm_phi_d(const cm_rheo *r, real_t gdot, real_t p, real_t lambda,
              real_t *phi, real_t *dphi_dg, real_t *dphi_dp);

/* Inverse law, eq. (8): the signed shear rate du/dy of the unregularised
 * material under shear stress tau and pressure p.  Returns 0 and sets
 * *rate (0 in the rigid zone |tau| <= zeta_s p); returns CM_ERR_ARG when
 * |tau| >= zeta_2 p, where no finite rate exists. */
int cm_inverse_rate(const cm_rheo *r, real_t tau, real_t p, real_t lambda,
                    real_t *rate);

/* Slip coefficient k(|u_t|, p) = tau_omega/u_omega
 *                              + zeta_w p / sqrt(u_omega^2 + |u_t|^2),
 * so that the wall traction is tau_nt = -k u_t: both terms oppose slip
 * (eq. 5 with the sign of model-notes).  Derivatives optional (NULL). */
void cm_slip_coef(const cm_slip *s, real_t ut_mag, real_t p, real_t *k,
                  real_t *dk_dut, real_t *dk_dp);

/* Scalar 1D slip stress tau_slip(u_h, p) = -k(|u_h|, p) u_h   (sec. 2). */
real_t cm_slip_tau(const cm_slip *s, real_t ut, real_t p);

/* d tau_slip / d u_t and d tau_slip / d p for the scalar law. */
void cm_slip_tau_d(const cm_slip *s, real_t ut, real_t p, real_t *dtau_du,
                   real_t *dtau_dp);

/* Crushing threshold p_crush = c (E_e/pi) (2 s_c / lambda)^(3/2)  (eq. 27),
 * and its derivative with respect to lambda. */
real_t cm_p_crush(real_t c, real_t E_e, real_t s_c, real_t lambda);
real_t cm_p_crush_dlambda(real_t c, real_t E_e, real_t s_c, real_t lambda);

/* Channel shape, eq. (22): h(0) = h_out, h(L) = 1, h'(0) = tan(alpha),
 * h'(L) = tan(beta). */
typedef struct {
    real_t L, h_out, tan_alpha, tan_beta;
} cm_channel;
real_t cm_h(const cm_channel *g, real_t x);
real_t cm_dh(const cm_channel *g, real_t x);

/* Test stroke, eq. (25c) as printed:
 * p_h(t) = p_low + (p_high - p_low) [1 + sin(2 pi R t - pi/2)]. */
real_t cm_stroke_ph(real_t p_low, real_t p_high, real_t R, real_t t);

/* Flow bounds.  theta in radians.  eq. (18): lower/upper bound on p_h;
 * eq. (19) clips the lower one at 0.  cm_theta_flows is eq. (20):
 * zeta_s < tan(theta) < zeta_2. */
void cm_ph_bounds(real_t theta, real_t zeta_s, real_t zeta_2, real_t *lo18,
                  real_t *hi18);
int cm_theta_flows(real_t theta, real_t zeta_s, real_t zeta_2);

/* ===================================================================== */
/* 1D unidirectional flow in a parallel channel (paper section 2)        */
/* ===================================================================== */
enum { CM_TOP_SLIP = 0, CM_TOP_FREE = 1 };
enum { CM_1D_FLOWING = 0, CM_1D_LOCKED = 1, CM_1D_NO_ROOT = 2 };

typedef struct {
    real_t theta;  /* base inclination [rad]                        */
    cm_rheo rheo;  /* rheo.eps = 0 selects the unregularised solver */
    cm_slip slip;  /* top wall law (top = CM_TOP_SLIP)              */
    real_t ph;     /* applied pressure at y = 1 (0 for free surface) */
    real_t lambda; /* particle size                                 */
    int top;       /* CM_TOP_SLIP or CM_TOP_FREE                    */
    int n;         /* grid points, 3 <= n <= CM_1D_MAX_N            */
} cm_1d_params;

typedef struct {
    int n;
    real_t y[CM_1D_MAX_N];   /* y_i = i/(n-1)                       */
    real_t u[CM_1D_MAX_N];   /* velocity (<= 0: flow toward -x)      */
    real_t tau[CM_1D_MAX_N]; /* shear stress tau_yx = sin th (y - y0) */
    real_t p[CM_1D_MAX_N];   /* pressure p_h + cos th (1 - y)        */
    real_t y0, y1, y2;       /* stress zero, plug edges (eq. 15)     */
    real_t uh;               /* u(1)                                 */
    real_t tau_h;            /* tau(1)                               */
    int status;              /* CM_1D_FLOWING / LOCKED / NO_ROOT     */
    int iters;               /* root-finder or Newton iterations     */
    real_t residual;         /* final residual (max norm)            */
    int converged;           /* 1 if residual met the solver's tolerance */
} cm_1d_result;

/* Caller-owned scratch for the regularised solver. */
typedef struct {
    real_t ab[CM_GB_LDAB(1, 1) * CM_1D_MAX_N];
    int ipiv[CM_1D_MAX_N];
    real_t res[CM_1D_MAX_N];
    real_t du[CM_1D_MAX_N];
    real_t utrial[CM_1D_MAX_N];
} cm_1d_work;

/* Check a parameter set; returns CM_OK or CM_ERR_ARG / CM_ERR_CAPACITY. */
int cm_1d_validate(const cm_1d_params *prm);

/* Unregularised (eps = 0) solver: rigid plug between shear layers, y0 from
 * a bracketed root finder, closed-form u(y).  Returns CM_OK (the physical
 * outcome is in out->status) or an error code for bad parameters. */
int cm_1d_solve_unreg(const cm_1d_params *prm, cm_1d_result *out);

/* Regularised (eps > 0) solver: conservative finite differences, Newton
 * with a bounded number of iterations, banded LU. */
int cm_1d_solve_reg(const cm_1d_params *prm, cm_1d_work *w,
                    cm_1d_result *out);

/* Dispatch on prm->rheo.eps (0: unregularised). */
int cm_1d_solve(const cm_1d_params *prm, cm_1d_work *w, cm_1d_result *out);

/* ===================================================================== */
/* 2D quasi-steady channel flow (issue 3) - to be added below            */
/* ===================================================================== */

#endif /* CM_CRUSHER_H */
