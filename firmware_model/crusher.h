/*
 * crusher.h - public API of the cone-crusher soft sensor (prefix cm_).
 *
 * Model: Bain, Billingham, Houston & Lowndes (2015), "Flows of granular
 * material in two-dimensional channels".  Equation numbers below are the
 * paper's; docs/model.md settles its typos and the values it leaves out
 * (the "model-notes" conventions cited in comments).
 *
 * Everything is non-dimensional with the paper's scalings.  Channel
 * coordinates: x along the base, y across; gravity F = (-sin th, -cos th);
 * material flows toward -x, so velocities along x are <= 0.
 *
 * No function here allocates; all storage is static or caller-owned and
 * sized by the capacities in config.h.  A client must be compiled with the
 * precision and capacities of the library it links (the defines of its
 * crusher.pc or crusher::crusher): the init and solve entry points below
 * reference a symbol named after that configuration, so a mismatch fails
 * to link (section "ABI" at the end, docs/integration.md).
 */
#ifndef CM_CRUSHER_H
#define CM_CRUSHER_H

#include "config.h"

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ===================================================================== */
/* Status codes                                                          */
/* ===================================================================== */
enum {
    CM_OK = 0,
    CM_ERR_ARG = -1,      /* an argument is out of range or not finite */
    CM_ERR_CAPACITY = -2, /* a size exceeds a compile-time capacity    */
    CM_ERR_SINGULAR = -3, /* exactly zero pivot in a factorisation     */
    /* the 2D init found no steady flow: the continuation from the parallel
     * channel failed within its bounded budget (cm_flow_init) */
    CM_ERR_NO_CONVERGENCE = -7,
    /* no steady flow at this p_h: followed down in p_h from a steady
     * flow, the flow sped up without bound before p_h was reached (the
     * pressure cannot hold the material; cm_flow.ph_reached) */
    CM_ERR_NO_STEADY_FLOW = -9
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

/* Factor A = P L U in place; ipiv[j] (0-based) is the row interchanged
 * with row j at step j.  Returns 0 on success, k > 0 if U(k,k) (1-based)
 * is exactly zero (the factorisation is completed but U is singular), or
 * CM_ERR_ARG for bad sizes.  No tiny pivot is ever substituted. */
int cm_gbtrf(int n, int kl, int ku, real_t *ab, int ldab, int *ipiv);

/* cm_gbtrf with threshold partial pivoting: at step j the diagonal entry
 * stays the pivot when |a_jj| >= tau max_i |a_ij| over the column below
 * it, else the largest entry is taken.  0 < tau <= 1 (else CM_ERR_ARG);
 * tau = 1 is cm_gbtrf.  A smaller tau swaps fewer rows, so U fills less
 * of its kl extra diagonals and the elimination does less work; each step
 * can grow the entries by at most 1 + 1/tau. */
int cm_gbtrf_tau(int n, int kl, int ku, real_t *ab, int ldab, int *ipiv,
                 real_t tau);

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
 * (eq. 5 with the sign of docs/model.md).  Derivatives optional (NULL). */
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
/* 1: (x, y) lies within CM_CORNER_R local gaps of the top corner of a
 * sloped end, where the continuous flow stagnates (docs/model.md
 * "Tension"); 0 otherwise. */
int cm_singular_corner(const cm_channel *g, real_t x, real_t y);

/* Mesh columns graded to the gap (docs/flow2d.md section 1):
 * 0 = xc[0] < xc[1] < ... < xc[nx] = L with dx/ds proportional to
 * h(x)^grading for a uniform s, so grading = 0 is uniform and grading = 1
 * keeps the element aspect ratio dx/(h/ny) nearly constant along the
 * channel.  With grading > 0 and a sloped outlet (tan_alpha != 0) the
 * density is multiplied by 1 + A |tan alpha| exp(-x/h_out), A =
 * CM_MESH_OUTLET_CLUSTER (config.h).  The density is integrated on CM_GRADE_SAMPLES sub-intervals
 * (midpoint rule) and the cumulative is inverted piecewise linearly.
 * CM_OK, or CM_ERR_ARG when nx is out of 1..CM_MAX_NX, grading is outside
 * [0, 1] or h <= 0 somewhere on [0, L]. */
#define CM_GRADE_SAMPLES 512
int cm_mesh_columns(const cm_channel *g, int nx, real_t grading,
                    real_t *xc);

/* Mesh rows across the gap: y_ij = eta[j] h(x_i), 0 = eta[0] < ... <
 * eta[ny] = 1, eta_j = (1 - w) j/ny + w (1 - cos(pi j/ny))/2: w = 0 is
 * uniform, w = 1 the cosine spacing that clusters rows at both walls,
 * where the shear localises (docs/flow2d.md section 1).  CM_OK, or
 * CM_ERR_ARG for ny outside 1..CM_MAX_NY or w outside [0, 1]. */
int cm_mesh_rows(int ny, real_t wall_grading, real_t *eta);

/* Interval i (0..n-1) with z[i] <= x < z[i+1] of the increasing nodes
 * z[0..n], x clipped to [z[0], z[n]] (bisection, at most 32 steps). */
int cm_interval_of(const real_t *z, int n, real_t x);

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

/* Check a parameter set against the parameter table (cm_param_get): the
 * rows theta, zeta_s, zeta_2 (> zeta_s), I0, kappa, eps (0 selects the
 * unregularised solver, otherwise the table's range), and for a slip top
 * zeta_w_top, tau_omega_base and u_omega_base; ph in ph0's range (0 for a
 * free surface), lambda in lambda_in's.  cm_1d_check returns CM_OK,
 * CM_ERR_ARG (NULL, bad top), CM_ERR_CAPACITY (n outside [3,
 * CM_1D_MAX_N]) or CM_ERR_PARAM_BASE - id naming the row (ph: CM_PAR_PH0,
 * lambda: CM_PAR_LAMBDA_IN); cm_1d_validate the same with CM_ERR_ARG for
 * a bad parameter. */
int cm_1d_check(const cm_1d_params *prm);
int cm_1d_validate(const cm_1d_params *prm);

/* The three solvers are checked entry points: the header maps each name
 * to its _abi variant (section "ABI" at the end); the parentheses keep the
 * macro off the declarations. */

/* Unregularised (eps = 0) solver: rigid plug between shear layers, y0 from
 * a bracketed root finder, closed-form u(y).  Returns CM_OK (the physical
 * outcome is in out->status) or an error code for bad parameters. */
int (cm_1d_solve_unreg)(const cm_1d_params *prm, cm_1d_result *out);

/* Regularised (eps > 0) solver: conservative finite differences, Newton
 * with a bounded number of iterations, banded LU. */
int (cm_1d_solve_reg)(const cm_1d_params *prm, cm_1d_work *w,
                      cm_1d_result *out);

/* Dispatch on prm->rheo.eps (0: unregularised). */
int (cm_1d_solve)(const cm_1d_params *prm, cm_1d_work *w, cm_1d_result *out);

/* ===================================================================== */
/* Particle size lambda: eq. (26), (27), (31)                            */
/* ===================================================================== */
typedef struct {
    real_t delta;     /* crushing rate control                         */
    real_t T_c;       /* representative travel time                    */
    real_t upsilon;   /* pressure switch steepness (Upsilon)           */
    real_t psi;       /* position switch steepness                     */
    real_t x_crush;   /* start of the crushing zone (x < x_crush)      */
    real_t c, E_e, s_c; /* p_crush constants, eq. (27)                 */
    real_t lambda_in; /* inlet size                                    */
} cm_crush;

/* The structured mapped mesh: nodes at the columns x_i = xc[i] (graded,
 * cm_mesh_columns), y_ij = eta[j] h(x_i) (cm_mesh_rows), node k = i (ny+1) + j; nodal
 * flow fields interleaved (u, v, p) at 3k. */
typedef struct {
    int nx, ny;
    cm_channel chan;
    real_t xc[CM_MAX_NX + 1];
    real_t eta[CM_MAX_NY + 1];
    real_t hc[CM_MAX_NX + 1]; /* h(xc[i]), eq. (22), once at init */
} cm_size_grid;

/* Fill g for an nx x ny mesh of channel chan with column grading
 * (cm_mesh_columns); CM_OK or CM_ERR_ARG.  A checked entry point
 * (section "ABI"). */
int (cm_size_grid_init)(cm_size_grid *g, int nx, int ny,
                        const cm_channel *chan, real_t grading,
                        real_t wall_grading);

/* Reaction rate r >= 0 of eq. (26), D lambda/Dt = -r lambda. */
real_t cm_size_rate(const cm_crush *cp, real_t x, real_t p, real_t lambda);

/* Node coordinates of the mapped mesh. */
void cm_size_node_xy(const cm_size_grid *g, int i, int j, real_t *x,
                     real_t *y);

/* One semi-Lagrangian step of eq. (26) over dt with the nodal flow uvp;
 * lam_old and lam_new (distinct arrays) hold (nx+1)(ny+1) nodal values. */
int cm_size_step(const cm_size_grid *g, const cm_crush *cp,
                 const real_t *uvp, real_t dt, const real_t *lam_old,
                 real_t *lam_new);

/* The same step with the characteristics traced in n sub-steps of dt/n
 * (1 <= n <= CM_SIZE_MAX_SUBSTEPS, else CM_ERR_ARG), the reaction of
 * eq. (26) integrated along the path with the rate frozen over each
 * sub-step at its arrival point; n = 1 is cm_size_step to the bit. */
int cm_size_step_sub(const cm_size_grid *g, const cm_crush *cp,
                     const real_t *uvp, real_t dt, int n,
                     const real_t *lam_old, real_t *lam_new);

/* Bilinear value of a nodal field lam at (x, y) (clipped to the mesh). */
real_t cm_size_eval(const cm_size_grid *g, const real_t *lam, real_t x,
                    real_t y);

/* ===================================================================== */
/* Size classes: a feed grading carried along the flow (grading.c,       */
/* size_field.c; docs/grading.md)                                        */
/* ===================================================================== */
/* A feed grading: K classes between the sieves d_0 < d_1 < ... < d_K
 * (model units, lengths by h); class k holds the mass fraction frac[k] of
 * the sizes in (d_k, d_{k+1}], spread log-uniformly, with representative
 * size lambda_k = sqrt(d_k d_{k+1}) (cm_grading_size).  K = 0: no grading
 * (the paper's one size lambda_in). */
typedef struct {
    int K;
    real_t sieve[CM_GRADING_MAX_K + 1];
    real_t frac[CM_GRADING_MAX_K];
} cm_grading;

/* cm_model_params.breakage: how a class crushes. */
enum {
    CM_BREAKAGE_PAPER = 0, /* each class's size follows eq. (26) with its
                            * own p_crush(lambda_k) (eq. 27), its mass
                            * fraction is carried unchanged              */
    CM_BREAKAGE_T10 = 1    /* population balance: fixed class sizes, the
                            * crushing switch of eq. (26) is the selection
                            * rate, the progeny follows the t10 breakage
                            * function (cm_breakage_B)                  */
};

/* CM_OK, or CM_ERR_PARAM_BASE - CM_PAR_FEED_K (K outside
 * 0..CM_GRADING_MAX_K), - CM_PAR_FEED_SIEVE (a sieve outside
 * lambda_in's range or not increasing), - CM_PAR_FEED_FRAC (a fraction
 * outside [0, 1], or their sum off 1 by more than CM_GRADING_SUM_TOL). */
int cm_grading_check(const cm_grading *g);

/* Build a grading; each returns cm_grading_check of the result (g is
 * written in every case).
 *   from_table: n sieves (2 <= n <= CM_GRADING_MAX_K + 1, increasing) and
 *     their cumulative % passing (non-decreasing, the last 100); the mass
 *     passing the smallest sieve joins the finest class.
 *   rosin_rammler: P(d) = 1 - exp(-(d/x63)^n_rr), on K classes of the
 *     series d_k = d_top ratio^(k-K); the mass below d_0 joins the finest
 *     class, the mass above d_top the coarsest.
 *   ggs (Gates-Gaudin-Schuhmann): P(d) = min(1, (d/d_max)^m), likewise. */
int cm_grading_from_table(cm_grading *g, int n, const real_t *sieve,
                          const real_t *passing_pct);
int cm_grading_rosin_rammler(cm_grading *g, int K, real_t d_top,
                             real_t ratio, real_t x63, real_t n_rr);
int cm_grading_ggs(cm_grading *g, int K, real_t d_top, real_t ratio,
                   real_t d_max, real_t m);

/* lambda_k = sqrt(d_k d_{k+1}), the representative size of class k. */
real_t cm_grading_size(const cm_grading *g, int k);

/* The feed's mean size sum_k w_k lambda_k, w_k = frac[k] / sum frac: the
 * size the rheology sees at the inlet (classes.c); 0 when K = 0. */
real_t cm_grading_mean_size(const cm_grading *g);

/* The product sieves: s_i = d_K 2^(-(CM_GRADING_NSIEVE - 1 - i)/2). */
void cm_grading_sieves(const cm_grading *g, real_t s[CM_GRADING_NSIEVE]);

/* The feed's cumulative % passing at n sieves s (log-uniform in each
 * class, so exact at the feed's own sieves). */
void cm_grading_feed_passing(const cm_grading *g, const real_t *s, int n,
                             real_t *pct);

/* The size that q % passes, log-linear between the sieves s[0..n) of the
 * non-decreasing cumulative curve pct (sieve practice); clipped to s[0]
 * below the curve and to s[n-1] above it. */
real_t cm_grading_pvalue(const real_t *s, const real_t *pct, int n,
                         real_t q);

/* Cumulative breakage function of the t10 family: the mass fraction of
 * the progeny of a broken grain that passes xi times its size,
 * B(xi) = xi^gamma with gamma = -log10(t10), so B(1/10) = t10
 * (docs/grading.md); 0 <= xi <= 1, 0 < t10 < 1. */
real_t cm_breakage_B(real_t xi, real_t t10);

/* One semi-Lagrangian step of the K classes (eq. 26 per class) sharing
 * one foot per node: the arrays hold class k's nodal values at k * ld.
 * fixed_sizes = 1 transports the fractions only (the sizes stay at
 * lam_in: the population balance). */
typedef struct {
    int K, ld, fixed_sizes;
    const real_t *lam_in, *w_in;   /* K inlet sizes and mass fractions */
    /* NULL, or the progeny matrix b_ij at brk[i * CM_GRADING_MAX_K + j]
     * (with fixed_sizes): after the transport a node's class j loses
     * beta_j = w_j (1 - exp(-S_j dt)), S_j the rate of eq. (26) at
     * lambda_j, and class i gains b_ij beta_j: one breakage step */
    const real_t *brk;
    const real_t *lam_old, *w_old; /* K x ld nodal values              */
    real_t *lam_new, *w_new;       /* K x ld, distinct from the old    */
} cm_class_step;
int cm_size_step_classes(const cm_size_grid *g, const cm_crush *cp,
                         const real_t *uvp, real_t dt, const cm_class_step *cs);
/* The same with n sub-steps (as cm_size_step_sub); the breakage step runs
 * once per sub-step with dt/n at the sub-step's arrival point. */
int cm_size_step_classes_sub(const cm_size_grid *g, const cm_crush *cp,
                             const real_t *uvp, real_t dt, int n,
                             const cm_class_step *cs);

/* ===================================================================== */
/* 2D quasi-steady channel flow (paper sections 3.1, 3.2 and 4)        */
/* ===================================================================== */
/*
 * Paper sections 3.1, 3.2 and 4; design and measurements in docs/flow2d.md.
 * Mesh: columns x_i graded to the gap (cm_mesh_columns), y_ij = (j/ny)
 * h(x_i), bilinear isoparametric quads;
 * node k = CM_FLOW_NODE(ny, i, j) = i (ny+1) + j, nodal unknowns
 * (u, v, p) at 3k, 3k+1, 3k+2 (the `uvp` layout of cm_size_step).  u, v are
 * bilinear plus element bubbles (condensed), p is bilinear.
 */
#define CM_FLOW_NODE(ny, i, j) ((i) * ((ny) + 1) + (j))
#define CM_FLOW_KL(ny) (3 * ((ny) + 2) + 2) /* = ku */

/* Newton outcome (cm_flow_info.status). */
enum {
    CM_FLOW_CONVERGED = 0, /* residual <= tol * r_scale                     */
    CM_FLOW_MAX_ITERS = 1, /* finite, above the tolerance                   */
    CM_FLOW_DIVERGED = 2   /* non-finite or blow-up: last finite state kept */
};

/* Boundary parts (for the test hook). */
enum { CM_FLOW_BASE = 0, CM_FLOW_TOP = 1, CM_FLOW_OUTLET = 2, CM_FLOW_INLET = 3 };

/* Test-only hooks (method of manufactured solutions, Babuska demo).  The
 * production code passes hook = NULL.  body() adds a force per unit volume
 * to F; traction() adds a traction g on a boundary part (momentum gets
 * + int g.w ds), given the exact outward normal n there. */
typedef struct {
    real_t mu_const;  /* > 0: constant viscosity phi = mu_const (Stokes)  */
    int edge_normals; /* 1: walls use the straight edge normal (wrong!)   */
    void (*body)(const void *ctx, real_t x, real_t y, real_t f[2]);
    void (*traction)(const void *ctx, int part, real_t x, real_t y,
                     const real_t n[2], real_t g[2]);
    const void *ctx;
} cm_flow_hook;

typedef struct {
    real_t theta;          /* base inclination [rad]                     */
    cm_rheo rheo;          /* eps > 0 required (regularised law)         */
    cm_slip slip_base;     /* wall law on y = 0                          */
    cm_slip slip_top;      /* wall law on y = h(x)                       */
    cm_channel channel;    /* target shape, eq. (22)                     */
    real_t p_step;         /* inlet-outlet pressure drop, eq. (25b)      */
    int nx, ny;            /* 1 <= nx <= CM_MAX_NX, 1 <= ny <= CM_MAX_NY  */
    real_t grading;        /* column grading to the gap, 0..1 (geometry) */
    real_t wall_grading;   /* row clustering at the walls, 0..1          */
    int bubbles;           /* velocity enrichment: 1 (paper: b per
                            * component), 3 (b, xi b, eta b per
                            * component), 2 (b per component and the
                            * rotated (eta b, xi b)); docs/flow2d.md    */
    int quad;              /* Gauss points per direction: 2 or 3         */
    int newton_iters;      /* per cm_flow_solve, 1..CM_FLOW_MAX_NEWTON    */
    int rescue_iters;      /* more, 0..CM_FLOW_MAX_RESCUE, while a warm
                            * solve ends above tick_tol r_scale         */
    real_t tick_tol;       /* a warm solve is ok at ||r|| <= tick_tol
                            * r_scale (cm_model: the tick is ok)        */
    int predictor;         /* cm_flow_solve start: 0 last solution,
                            * 1 secant in p_h through the last two,
                            * 2 last solution scaled by the throughput
                            * trend, pressures shifted (flow2d.md)      */
    int continuation_steps;/* steps of G, 0..CM_FLOW_MAX_CONT (sec. 4)    */
    int continuation_iters;/* Newton iterations per step, 1..MAX_NEWTON  */
    real_t tol;            /* converged when ||r||_2 <= tol * r_scale     */
    const cm_flow_hook *hook; /* NULL except in tests                     */
} cm_flow_params;

/* Solver outcome and diagnostics of the current state. */
typedef struct {
    int status;            /* CM_FLOW_CONVERGED / MAX_ITERS / DIVERGED   */
    int iters;             /* Newton iterations done                     */
    int halvings;          /* step halvings of the line search, total     */
    real_t residual;       /* final ||r||_2 (nodal + bubble equations)   */
    real_t residual0;      /* ||r||_2 at the start of the solve          */
    real_t reduction;      /* residual / residual0                       */
    real_t r_scale;        /* ||gravity load||_2, scale of tol           */
    real_t history[CM_FLOW_MAX_NEWTON + CM_FLOW_MAX_RESCUE + 1]; /* [0]: start,
                                     [k]: after iteration k */
    int clamp_active;      /* the solver's clamp: p < CM_P_FLOOR at a
                            * node (the bilinear field's minimum) or at
                            * a quadrature point                       */
    int tension;           /* outside the model: p < CM_P_FLOOR at a node
                            * away from a sloped end's top corner
                            * (cm_singular_corner, docs/model.md)      */
    int held;              /* solve failed: the state before it was kept */
    real_t Q_in;           /* inflow at x = L, -int u.n ds (> 0)           */
    real_t Q_out;          /* outflow at x = 0, int u.n ds (> 0)           */
    real_t Q_wall;         /* closes Q_in = Q_out + Q_wall (docs/flow2d.md) */
    real_t Q_wall_exact;   /* int_walls u.n_exact ds (Nitsche leak)        */
    real_t Q_wall_edge;    /* int_walls u.n_edge ds (polygon boundary)     */
    real_t area;           /* |Omega_h|                                    */
    real_t mean_speed;     /* int |u| dx / |Omega_h|                       */
    real_t speed_consistency; /* varsigma(|u|) = (int (|u|-M)^2 dx)^(1/2)   */
    real_t slip_base, slip_top; /* mean |u.t| on each wall (edge integral) */
    real_t outlet_mean_speed; /* Q_out / h_out                             */
    real_t p_min;          /* smallest nodal pressure                      */
    real_t p_min_far;      /* the same away from sloped ends' top corners  */
    real_t p_mean;         /* int p dx / |Omega_h|                         */
} cm_flow_info;

/* Precomputed per mesh and continuation state G (rebuilt when G moves). */
typedef struct {
    int nx, ny, nb;        /* bubble unknowns per element: 2, 3 or 6    */
    int nnode, nelem, ndof, kl, ku, ldab;
    cm_channel geo;        /* current shape (continuation)               */
    real_t p_step, Lambda; /* current p_step and Lambda                  */
    real_t r_scale;        /* ||gravity load||_2                         */
    real_t x[CM_FLOW_MAX_NODE], y[CM_FLOW_MAX_NODE];
    unsigned char corner[CM_FLOW_MAX_NODE]; /* 1: cm_singular_corner */
    real_t xc[CM_MAX_NX + 1];    /* column positions (cm_mesh_columns)  */
    real_t eta[CM_MAX_NY + 1];   /* row fractions (cm_mesh_rows)        */
    real_t he[CM_FLOW_MAX_ELEM]; /* element diameter (longer diagonal)   */
    real_t hn[CM_FLOW_MAX_ELEM]; /* size normal to the walls, |K|/|edge| */
    /* the map at each element's volume Gauss points, built with the mesh
     * when the rule has at most CM_FLOW_GP_MAX points (flow2d_elem.c
     * cm__elem_geo): x_xi, x_eta, y_xi, y_eta, det, 1/det, x, y; and the
     * shape values and reference derivatives there */
    real_t gp[CM_FLOW_MAX_ELEM][CM_FLOW_GP_MAX * CM_FLOW_GP_N];
    real_t shape[CM_FLOW_GP_MAX * CM_FLOW_SHAPE_N];
    int gp_nq;             /* the rule the cache holds (prm.quad), 0: none */
} cm_flow_mesh;

/* The solution: what a tick carries over (copy it to save/restore). */
typedef struct {
    real_t ph;                             /* p_h of the last solve */
    real_t q[CM_FLOW_MAX_DOF];             /* nodal (u, v, p)       */
    real_t qb[CM_FLOW_MAX_ELEM * CM_FLOW_MAX_BUB]; /* bubble values */
} cm_flow_state;

/* Per-solve scratch.  ab: the condensed Jacobian in band storage.  The
 * loaded-model build (CM_FULL_ORDER 0) keeps only what the reduced tick
 * uses: res and base. */
typedef struct {
#if CM_FULL_ORDER
    real_t ab[(size_t)CM_FLOW_MAX_LDAB * (size_t)CM_FLOW_MAX_DOF];
    int ipiv[CM_FLOW_MAX_DOF];
    real_t rhs[CM_FLOW_MAX_DOF]; /* condensed -r, then the solution      */
    real_t dq[CM_FLOW_MAX_DOF];  /* Newton step, nodal                    */
    real_t dqb[CM_FLOW_MAX_ELEM * CM_FLOW_MAX_BUB]; /* Newton step, bubbles */
    /* per element: X = Kbb^-1 Kbn (nb x 12) and y = Kbb^-1 rb (nb) */
    real_t cond[(size_t)CM_FLOW_MAX_ELEM * CM_FLOW_MAX_BUB * 13];
    /* element matrix and its condensed nodal block (kept off the stack) */
    real_t ke[(12 + CM_FLOW_MAX_BUB) * (12 + CM_FLOW_MAX_BUB)];
    real_t kc[12 * 12];
    cm_flow_state saved;         /* init: last accepted continuation
                                  * stage; solve: the state before it    */
#endif
    real_t res[CM_FLOW_MAX_DOF]; /* nodal residual                        */
    cm_flow_state base;          /* iterate before the line search; the
                                  * reduced tick's start                 */
    real_t bub_res2;             /* sum of squared bubble residuals       */
    int clamp;                   /* clamp seen in the last assembly        */
#if CM_FLOW_WCET_PROBE
    int probe, probe_reserve;    /* the QEMU image's WCET probe (config.h) */
#endif
} cm_flow_work;

/* Caller-owned solver object (make it static: 35.8 MB at 128 x 32 in
 * double, 191 kB at the firmware 16 x 4). */
typedef struct {
    cm_flow_params prm;
    cm_flow_mesh mesh;
    real_t lambda[CM_FLOW_MAX_NODE]; /* nodal particle size             */
    cm_flow_state st;
#if CM_FULL_ORDER
    cm_flow_state prev;              /* the solution before st (predictor) */
#endif
    int have_prev;                   /* prev holds a solution            */
    int held;                        /* the last solve was held          */
    real_t trend_ph[2], trend_Q[2];  /* p_h and Q_out of the last two good
                                      * solutions, [1] the latest
                                      * (predictor 2)                    */
    int trend_n;                     /* how many of them are set (0..2)  */
#if CM_FULL_ORDER
    cm_flow_state resume;            /* a held solve's last iterate      */
#endif
    int have_resume;                 /* the next solve starts from it    */
    cm_flow_work w;
    int ready;                       /* 1 after a successful init       */
    int cont_stages;                 /* stage solves of the last init    */
    real_t ph_reached;               /* lowest p_h its continuation reached */
    real_t cont_lift;                /* p_h lift of the path that reached it */
} cm_flow;

/* The reference scene (table 3, docs/model.md) and the firmware defaults. */
void cm_flow_default_params(cm_flow_params *prm);

/* Check a parameter set against the parameter table: CM_OK,
 * CM_ERR_CAPACITY (nx or ny above the capacity) or CM_ERR_ARG;
 * cm_flow_check (below) names the parameter. */
int cm_flow_validate(const cm_flow_params *prm);

/* Validate, build the mesh, set lambda (nodal, (nx+1)(ny+1) values in node
 * order; NULL = uniform h_out) and run the continuation of section 4 from
 * the parallel channel to the target at p_h = ph: stages of
 * continuation_iters Newton iterations with a step of at most
 * 1/continuation_steps, halved after a rejected stage (at most
 * CM_FLOW_CONT_ATTEMPTS (continuation_steps + 1) stages), then
 * newton_iters more at the target (Lambda = 0).  The outcome of that last
 * Newton run is in info (may be NULL).  CM_OK, an argument error, or
 * CM_ERR_NO_CONVERGENCE when no steady flow was reached (not ready).
 * A checked entry point (section "ABI"). */
int (cm_flow_init)(cm_flow *f, const cm_flow_params *prm, real_t ph,
                   const real_t *lambda, cm_flow_info *info);

/* newton_iters Newton iterations from the current state at a new p_h
 * (warm start), then the diagnostics.  Work: at most newton_iters banded
 * factorisations and 1 + newton_iters * CM_FLOW_LS_TRIALS assemblies
 * (1 + newton_iters when no step is halved).  CM_OK, or CM_ERR_ARG (not
 * initialised, ph not finite: the state is then untouched). */
int cm_flow_solve(cm_flow *f, real_t ph, cm_flow_info *info);

/* Replace the nodal lambda field (n = (nx+1)(ny+1) values, all > 0). */
int cm_flow_set_lambda(cm_flow *f, const real_t *lambda, int n);

/* Fluxes, mean speed and pressure statistics of the current state. */
void cm_flow_diagnostics(const cm_flow *f, cm_flow_info *info);

/* Accessors: node count, coordinates and nodal (u, v, p) of node k. */
int cm_flow_node_count(const cm_flow *f);
void cm_flow_node(const cm_flow *f, int k, real_t *x, real_t *y, real_t *u,
                  real_t *v, real_t *p);

/* The finite element solution (with bubbles) in element (i, j) at
 * reference point (xi, eta) in [-1,1]^2: out = {x, y, u, v, p}. */
int cm_flow_eval_ref(const cm_flow *f, int i, int j, real_t xi, real_t eta,
                     real_t out[5]);

/* The solution at a physical point (x, y) of the mesh domain (clipped to
 * it): out = {x, y, u, v, p}. */
int cm_flow_eval(const cm_flow *f, real_t x, real_t y, real_t out[5]);


/* ===================================================================== */
/* Reduced-order flow tick (rom.c; docs/rom.md)                         */
/* ===================================================================== */
/*
 * The stacked state z = (q, qb) of the full model (nz = ndof + nelem nb)
 * is approximated as z = zbar + V a with r POD modes V trained from
 * full-order ticks (tools/rom_train.c, `crusher rom build`).  A reduced
 * tick minimises ||Psi^T R(zbar + V a)|| (Gauss-Newton), Psi an
 * orthonormal test basis of nt >= r vectors that spans the trained
 * J V (least-squares Petrov-Galerkin), with Psi^T R hyper-reduced by
 * energy-conserving sampling and weighting (ECSW, Farhat et al.; for
 * Petrov-Galerkin, Grimberg et al. 2021): the sum over the sampled
 * elements e of w_e Psi_e^T r_e.
 * The basis is caller-owned (a const table in flash, or loaded from a
 * file with cm_rom_from_bytes) and only read.
 */
#ifndef CM_ROM_MAX_MODES
#ifdef CM_FIRMWARE
#define CM_ROM_MAX_MODES 16
#else
#define CM_ROM_MAX_MODES 32
#endif
#endif
/* Sampled elements, at most: all of the firmware's 12 x 8; on the host
 * the ECSW set of a 48 x 32 trainer (docs/rom.md "A host-mesh trainer"). */
#ifndef CM_ROM_MAX_SAMPLE
#ifdef CM_FIRMWARE
#define CM_ROM_MAX_SAMPLE 96
#else
#define CM_ROM_MAX_SAMPLE 1024
#endif
#endif
/* Reduced Jacobians tabulated at trained states, at most (the chord
 * iterations start from the nearest one; rom.c). */
#ifndef CM_ROM_MAX_JAC
#ifdef CM_FIRMWARE
#define CM_ROM_MAX_JAC 32
#else
#define CM_ROM_MAX_JAC 64
#endif
#endif
/* Test vectors of the Petrov-Galerkin projection, at most. */
#ifndef CM_ROM_MAX_TEST
#define CM_ROM_MAX_TEST (2 * CM_ROM_MAX_MODES)
#endif
#define CM_ROM_MAX_BUB 3     /* bubbles 1 (nb 2) and 2 (nb 3) only        */
#define CM_ROM_MAX_Z (CM_FLOW_MAX_DOF + CM_FLOW_MAX_ELEM * CM_ROM_MAX_BUB)
#define CM_ROM_MAX_ITERS 8   /* upper bound of rom_iters                 */
#define CM_ROM_INIT_ITERS 8  /* exact iterations of cm_model_init_rom    */
#define CM_ROM_INIT_HALVINGS 6 /* ... each step halved at most this often */
#ifndef CM_ROM_HIST
#define CM_ROM_HIST 48       /* kept reduced solutions the predictor
                              * searches: a stroke of up to 48 samples   */
#endif
#define CM_ROM_VERSION 8u
#define CM_ROM_SCENE_N 23    /* flow parameters a basis is trained for   */
#define CM_ROM_INPUT_N 10    /* live inputs it is trained over
                              * (cm_rom_inputs)                        */
enum { CM_ROM_IN_DELTA = 0, CM_ROM_IN_LAMBDA_IN = 8, CM_ROM_IN_DT = 9 };
/* A basis fits a model whose cm_rom_scene values all agree with its own
 * within this relative tolerance (a float build's parameters differ from
 * the double trainer's in the last digits). */
#define CM_ROM_SCENE_RTOL CM_R(1e-5)
/* A reduced tick is certified when its full residual is within
 * max(tick_tol, res_tol) r_scale and its estimated relative Q_out error
 * |psi^T R| / Q_out within this (docs/rom.md "Certificate": calibrated so
 * that the ticks more than 2 % off their trainer's are flagged). */
#ifndef CM_ROM_QERR_TOL
#define CM_ROM_QERR_TOL CM_R(0.01)
#endif
/* ... and, on the tick after an uncertified one, within this fraction of
 * it: the flag is raised beyond the bound and cleared only within this
 * part of it, an alarm's deadband (measured in docs/rom.md "The
 * certificate against the trainer"). */
#define CM_ROM_QERR_CLEAR CM_R(0.75)
/* A reduced tick's Q_out and mean_speed are corrected by that estimate,
 * at most by this much (docs/rom.md "The adjoint correction"). */
#define CM_ROM_ADJ_MAX CM_R(0.05)
/* ... and its full residual within this times tick_tol r_scale. */
#ifndef CM_ROM_RES_FACTOR
#define CM_ROM_RES_FACTOR CM_R(1.0)
#endif
#define CM_ROM_MAGIC 0x4d4f5243u /* "CROM" */
/* The fine trainer's output correction (docs/rom.md "The fine trainer's
 * correction"): the outputs Q_out, mean_speed, lambda_out and
 * lambda_out_flux of a tick are multiplied by exp(y), y the
 * inverse-distance mean of ln(fine / coarse) over the CM_ROM_KNN training
 * ticks nearest in the features (s, ln lambda_out_flux, ln Q_out) of the
 * uncorrected outputs, s = (p_h - ph_lo) / (ph_hi - ph_lo), each scaled by
 * its training range; |y| at most CM_ROM_CORR_MAX.  The size outputs only
 * where ln lambda_out_flux lies within the table's range widened by
 * CM_ROM_LAM_MARGIN at each end (a run's periodic state a little below a
 * settled table's smallest size, docs/rom.md "The periodic state"). */
#define CM_ROM_NCORR 4
#define CM_ROM_NKF 3
#define CM_ROM_KNN 4
#ifndef CM_ROM_MAX_KNN
#define CM_ROM_MAX_KNN 512   /* training ticks of the correction, at most */
#endif
#define CM_ROM_CORR_MAX CM_R(0.5)
#define CM_ROM_LAM_MARGIN CM_R(0.01) /* in ln lambda_out_flux: 1 % */
#define CM_ROM_MAX_FINE 4096 /* the fine trainer's nx, ny, at most       */

/* Errors of the reduced model (cm_rom_check, cm_rom_from_bytes,
 * cm_model_set_rom): the model is left untouched. */
enum {
    CM_ERR_ROM_FORMAT = -10,   /* not a reduced model, or truncated      */
    CM_ERR_ROM_VERSION = -11,  /* another file version                   */
    CM_ERR_ROM_CHECKSUM = -12, /* the checksum does not match            */
    CM_ERR_ROM_CONFIG = -13,   /* another precision or capacity          */
    CM_ERR_ROM_SCENE = -14,    /* trained for another channel or mesh    */
    CM_ERR_ROM_ONLY = -15      /* the full-order tick is not in this
                                * build (CM_FULL_ORDER 0)               */
};

typedef struct {
    unsigned magic, version;   /* CM_ROM_MAGIC, CM_ROM_VERSION           */
    unsigned real_size;        /* sizeof(real_t) of the trainer          */
    unsigned iters;            /* chord iterations per tick that res_tol
                                * was calibrated at (1..CM_ROM_MAX_ITERS):
                                * the tick's default                    */
    int nx, ny, nb, nz;        /* mesh, bubble unknowns per element, nz  */
    int r, nt, ns, nj;         /* modes, test vectors, sampled elements,
                                * tabulated Jacobians                   */
    real_t wq[4];              /* inner-product weights of u, v, p, bubble
                                * unknowns (the POD's; a = V^T W (z - zbar)) */
    real_t scene[CM_ROM_SCENE_N]; /* cm_rom_scene of the trainer         */
    real_t ph_lo, ph_hi;       /* trained p_h envelope                   */
    real_t lam_lo, lam_hi;     /* trained range of the nodal lambda      */
    real_t in_lo[CM_ROM_INPUT_N], in_hi[CM_ROM_INPUT_N]; /* trained range
                                * of each live input (cm_rom_inputs): a
                                * tick outside them, or with p_h outside
                                * ph_lo..ph_hi, is not certified        */
    real_t res_tol;            /* the certificate's residual bound over
                                * r_scale, calibrated by the trainer on
                                * its own reduced ticks (docs/rom.md
                                * "Certificate"; at least tick_tol)     */
    int fine_nx, fine_ny;      /* the mesh of the fine trainer the
                                * correction maps to; 0 0: none        */
    int fine_order;            /* 0: to that mesh's outputs; 1: to their
                                * Richardson extrapolation at order 1
                                * with its half mesh, 2 F - F_half     */
    int nk;                    /* its training ticks (0 with none)     */
    real_t kscale[CM_ROM_NKF]; /* 1 / the range of each feature         */
    real_t kx[CM_ROM_MAX_KNN][CM_ROM_NKF]; /* their features, unscaled  */
    real_t ky[CM_ROM_MAX_KNN][CM_ROM_NCORR]; /* ln(fine / coarse)        */
    real_t zbar[CM_ROM_MAX_Z]; /* the snapshots' mean                    */
    real_t V[CM_ROM_MAX_Z][CM_ROM_MAX_MODES]; /* modes, W-orthonormal    */
    real_t P[CM_ROM_MAX_Z][CM_ROM_MAX_TEST];  /* test basis Psi, orthonormal */
    real_t aj[CM_ROM_MAX_JAC][CM_ROM_MAX_MODES]; /* the tabulated states */
    real_t phj[CM_ROM_MAX_JAC]; /* the sample p_h of each (a restart's
                                * start after a held tick, rom.c)      */
    real_t Jt[CM_ROM_MAX_JAC][CM_ROM_MAX_TEST * CM_ROM_MAX_MODES]; /* their
                                * hyper-reduced Jr (nt x r, stride
                                * CM_ROM_MAX_MODES)                     */
    real_t psi[CM_ROM_MAX_JAC][CM_ROM_MAX_Z]; /* at each tabulated state
                                * the adjoint J^T psi = dQ_out/dz: the
                                * first-order Q_out error of a state is
                                * psi^T R (the certificate)             */
    int se[CM_ROM_MAX_SAMPLE]; /* sampled elements, e = i ny + j         */
    real_t we[CM_ROM_MAX_SAMPLE]; /* their weights, > 0                  */
} cm_rom_basis;

/* The reduced tick's state (inside cm_model). */
typedef struct {
    const cm_rom_basis *b;     /* NULL: the full-order tick              */
    int iters;                 /* reduced Newton iterations per tick     */
    int iters_set;             /* those of cm_model_set_rom_options; 0:
                                * the attached basis' own (b->iters)    */
    int fallback;              /* 1: an uncertified tick runs the full-
                                * order tick from the reduced state      */
    int broyden;               /* 1: chord iterations from the nearest
                                * tabulated Jacobian with Broyden's
                                * update (no element Jacobians on the
                                * tick's path); 0: exact Gauss-Newton   */
    real_t cert_tol;           /* certified at ||R(z)|| <= this r_scale  */
    real_t a[CM_ROM_MAX_MODES];      /* reduced coordinates of the state */
    real_t a_prev[CM_ROM_MAX_MODES]; /* those of the solution before     */
    real_t ph_a, ph_prev;
    int have_prev;
    int jsel;                  /* the tabulated state of this tick       */
    real_t q_err;              /* psi^T R / Q_out of the published state:
                                * its estimated relative Q_out error     */
    int certified;             /* the last reduced tick's certificate (a
                                * full init's convergence, cm_model_set_rom) */
    int last_full;             /* the last tick was a full-order one     */
    int restart;               /* the last reduced solve was held: the next
                                * starts from the tabulated state nearest
                                * in p_h, not from the held one         */
    real_t qerr_tol;           /* the certificate's |psi^T R| / Q_out bound */
    real_t q_raw;              /* Q_out of the last solved flow before the
                                * fine correction (its feature)          */
    real_t lf_raw;             /* lambda_out_flux of the last tick before
                                * the fine correction (a held tick's
                                * feature, cm__rom_held_outputs)        */
    real_t area;               /* |Omega_h| (the init's diagnostics)     */
    real_t q_ok;               /* Q_out of the last ok tick              */
    real_t taint_until;        /* model time up to which lambda carries
                                * the transport of an untrusted reduced
                                * flow (model.c rom_taint)              */
    /* the last CM_ROM_HIST kept solutions, a ring (hist_at the next slot):
     * their coordinates, samples and whether p_h rose into them; the
     * predictor's same-phase states of the strokes before (rom.c) */
    real_t hist_a[CM_ROM_HIST][CM_ROM_MAX_MODES];
    real_t hist_ph[CM_ROM_HIST];
    int hist_up[CM_ROM_HIST];
    int hist_n, hist_at;
    real_t rho[CM_ROM_MAX_TEST];     /* Psi^T R, hyper-reduced            */
    real_t Jr[CM_ROM_MAX_TEST * CM_ROM_MAX_MODES]; /* its Jacobian, nt x r */
    real_t J[CM_ROM_MAX_MODES * CM_ROM_MAX_MODES]; /* Jr^T Jr            */
    real_t g[CM_ROM_MAX_MODES];      /* Jr^T rho, then the step          */
    int piv[CM_ROM_MAX_MODES];
    int nidx;                        /* unknowns of the sampled elements */
    int idx[CM_ROM_MAX_SAMPLE * (12 + CM_ROM_MAX_BUB)]; /* (z indices)   */
    real_t Kv[(12 + 6) * CM_ROM_MAX_MODES]; /* K_e V_e of one element    */
    real_t Ke[(12 + 6) * (12 + 6)];        /* the element kernel's K     */
} cm_rom;

/* The flow parameters a basis depends on, in a fixed order: theta, the
 * rheology, both walls, the channel, p_step, the mesh (nx, ny, grading,
 * wall_grading), the pair and the rule. */
void cm_rom_scene(const cm_flow_params *prm, real_t v[CM_ROM_SCENE_N]);

/* The live inputs a basis is trained over besides the sample, in a fixed
 * order: the crushing parameters of eqs. (26), (27) (delta, T_c, upsilon,
 * psi, x_crush, c, E_e, s_c), the inlet size the rheology sees and the
 * sample period dt.  The inlet size is lambda_in, or with a feed grading
 * (feed->K > 0) its mean size (cm_grading_mean_size). */
void cm_rom_inputs(const cm_crush *c, const cm_grading *feed, real_t dt,
                   real_t v[CM_ROM_INPUT_N]);

/* 1 when p_h and the live inputs v (cm_rom_inputs) lie inside the basis'
 * trained envelope, each bound widened by CM_ROM_SCENE_RTOL of itself. */
int cm_rom_in_envelope(const cm_rom_basis *b, real_t ph,
                       const real_t v[CM_ROM_INPUT_N]);

/* Check a basis against its own sizes and the library's configuration
 * (CM_OK, CM_ERR_ROM_*, CM_ERR_ARG). */
int cm_rom_check(const cm_rom_basis *b);

/* Serialised basis: a little-endian byte image (header, arrays, FNV-1a
 * checksum; docs/rom.md "File").  cm_rom_bytes(b, NULL, 0) is the size;
 * cm_rom_to_bytes writes it (returns the size, or CM_ERR_CAPACITY when
 * cap is too small); cm_rom_from_bytes parses and checks it into *b
 * (CM_OK or CM_ERR_ROM_*; *b undefined on error: parse into a scratch
 * copy when a basis is in use). */
long cm_rom_to_bytes(const cm_rom_basis *b, unsigned char *buf, long cap);
int cm_rom_from_bytes(const unsigned char *buf, long len, cm_rom_basis *b);

/* ===================================================================== */
/* The soft sensor: init once, step once per stroke sample             */
/* ===================================================================== */
#define CM_REF_POINTS 7 /* figure 16: (iL/6, h(iL/6)/2), i = 0..6 */

/* Step status (cm_outputs.status).  HELD: the sample was refused and
 * cm_model_step_hold advanced the model with the last accepted sample
 * instead (out->ph is that sample). */
enum {
    CM_STEP_OK = 0,
    CM_STEP_DEGRADED = 1,
    CM_STEP_REJECTED = 2,
    CM_STEP_HELD = 3
};

/* Which flow tick produced an output (cm_outputs.tick_kind): the full-
 * order Newton, the reduced one (its flow_ok is its certificate: the full
 * residual of the reduced state within tick_tol), or the reduced one whose
 * certificate failed and the full-order tick that then ran from its state
 * (rom fallback, not real time: docs/rom.md). */
enum { CM_TICK_FULL = 0, CM_TICK_REDUCED = 1, CM_TICK_FALLBACK = 2 };

/* Errors of cm_model_init / cm_model_step beyond the generic ones;
 * cm_strerror() gives a message for every code. */
enum {
    CM_ERR_SAMPLE = -4,     /* p_h NaN, inf, negative, >= the sample bound */
    CM_ERR_DT = -5,         /* dt beyond the advective limit: Courant number
                             * above cfl_max x CM_SIZE_MAX_SUBSTEPS        */
    CM_ERR_NOT_READY = -6,  /* step before a successful init               */
    CM_ERR_ABI = -8,        /* client built with another configuration     */
    CM_ERR_PARAM_BASE = -100 /* -100 - id: parameter `id` is bad (below)   */
};

/* Parameter ids named by an error CM_ERR_PARAM_BASE - id.  One row per id
 * in the parameter table (param_table.c, cm_param_get); the ids are
 * stable: new ones are appended. */
enum {
    CM_PAR_THETA = 1, CM_PAR_ZETA_S, CM_PAR_ZETA_2, CM_PAR_I0, CM_PAR_KAPPA,
    CM_PAR_EPS, CM_PAR_ZETA_W_BASE, CM_PAR_ZETA_W_TOP,
    CM_PAR_TAU_OMEGA,       /* base wall ("tau_omega_base")               */
    CM_PAR_U_OMEGA,         /* base wall ("u_omega_base")                 */
    CM_PAR_L, CM_PAR_H_OUT, CM_PAR_ALPHA, CM_PAR_BETA,
    CM_PAR_P_STEP, CM_PAR_NX, CM_PAR_NY, CM_PAR_NEWTON_ITERS,
    CM_PAR_CONTINUATION_STEPS, CM_PAR_DELTA, CM_PAR_T_C, CM_PAR_UPSILON,
    CM_PAR_PSI, CM_PAR_X_CRUSH, CM_PAR_C, CM_PAR_E_E, CM_PAR_S_C,
    CM_PAR_LAMBDA_IN, CM_PAR_DT,
    CM_PAR_AVG_WINDOW,      /* "avg_to": the end of the M_2 window        */
    CM_PAR_PH0,             /* the first sample given to cm_model_init    */
    CM_PAR_FLOW,            /* the 2D solver refused the set (fallback)   */
    CM_PAR_CFL_MAX, CM_PAR_TOL, CM_PAR_BUBBLES, CM_PAR_CONTINUATION_ITERS,
    CM_PAR_TAU_OMEGA_TOP, CM_PAR_U_OMEGA_TOP, CM_PAR_AVG_FROM,
    CM_PAR_REF_POINTS, CM_PAR_CONSISTENCY, CM_PAR_GRADING,
    CM_PAR_WALL_GRADING, CM_PAR_PREDICTOR, CM_PAR_TICK_TOL, CM_PAR_RESCUE_ITERS,
    CM_PAR_QUAD, CM_PAR_FEED_K, CM_PAR_FEED_SIEVE, CM_PAR_FEED_FRAC,
    CM_PAR_BREAKAGE, CM_PAR_T10, CM_PAR_COUNT
};
#define CM_PAR_TAU_OMEGA_BASE CM_PAR_TAU_OMEGA
#define CM_PAR_U_OMEGA_BASE CM_PAR_U_OMEGA
#define CM_PAR_AVG_TO CM_PAR_AVG_WINDOW

typedef struct {
    cm_flow_params flow; /* geometry, rheology, walls, mesh, Newton     */
    cm_crush crush;      /* eq. (26), (27); delta = 0 disables crushing */
    real_t dt;           /* sample period, non-dimensional              */
    real_t avg_from;     /* running means M_2 over t in [avg_from,      */
    real_t avg_to;       /*                            avg_to]           */
    real_t cfl_max;      /* largest Courant number of one lambda sub-step:
                          * a tick takes ceil(Courant / cfl_max) sub-steps,
                          * at most CM_SIZE_MAX_SUBSTEPS               */
    int ref_points;      /* 1: p and lambda at the 7 reference points   */
    int consistency;     /* 1: the consistencies (standard deviations)  */
    cm_grading feed;     /* feed grading; K = 0: one size, lambda_in    */
    int breakage;        /* CM_BREAKAGE_PAPER or CM_BREAKAGE_T10        */
    real_t t10;          /* t10 of the breakage function (T10 mode)     */
} cm_model_params;

/* Outputs after each step (non-dimensional; see cm_to_plant). */
typedef struct {
    int status;              /* CM_STEP_OK / DEGRADED / REJECTED / HELD  */
    int flow_status;         /* CM_FLOW_CONVERGED / MAX_ITERS / DIVERGED */
    int newton_iters;
    int halvings;            /* line-search step halvings of this tick's
                              * solve, 0..CM_FLOW_TICK_HALVINGS           */
    int flow_skipped;        /* 1: same sample, same lambda: no re-solve */
    int size_skipped;        /* 1: delta = 0: no lambda update           */
    int size_substeps;       /* sub-steps of the lambda update, 1..
                              * CM_SIZE_MAX_SUBSTEPS (0: none ran)       */
    int size_clipped;        /* 1: the Courant number needed more than
                              * CM_SIZE_MAX_SUBSTEPS: the tick is not ok */
    int flow_ok;             /* flow residual within flow.tick_tol       */
    int flow_held;           /* 1: the solve failed, last good flow kept
                              * (a corrected reduced model: Q_out and
                              * mean_speed from its table, rom.c)       */
    int tension;             /* 1: p < CM_P_FLOOR somewhere in the state:
                              * outside the model, which needs p >= 0
                              * (paper sec. 6); the tick is not ok       */
    unsigned fail_run;       /* consecutive ticks that were not ok       */
    unsigned fail_total;     /* such ticks since init                    */
    unsigned ticks;          /* steps accepted since init                */
    real_t t;                /* model time of this output                */
    real_t ph;               /* the sample that produced it              */
    real_t residual;         /* Newton residual (2-norm)                 */
    real_t Q_out;            /* throughput through the outlet            */
    real_t Q_in;             /* inflow through the inlet                 */
    real_t Q_wall;           /* wall leak closing Q_in = Q_out + Q_wall  */
    real_t mean_speed;       /* M(|u|) over Omega                        */
    real_t speed_consistency;/* varsigma(|u|) over Omega                 */
    real_t outlet_mean_speed;/* Q_out / h_out                            */
    real_t lambda_out;       /* M(lambda_out) on the outlet line         */
    real_t lambda_out_consistency; /* varsigma(lambda_out)              */
    real_t lambda_out_flux;  /* flux-weighted outlet size                */
    real_t p_ref[CM_REF_POINTS], lambda_ref[CM_REF_POINTS];
    real_t slip_base, slip_top; /* mean tangential speed on each wall   */
    /* running time means M_2 over the window (0 before it starts) */
    int tick_kind;           /* CM_TICK_FULL / REDUCED / FALLBACK        */
    real_t q_err_est;        /* reduced tick: its estimated relative Q_out
                              * error psi^T R / Q_out (dual-weighted
                              * residual, docs/rom.md); 0 for a full tick */
    int lambda_tainted;      /* 1: lambda still carries the transport of
                              * a reduced flow published held or
                              * estimated beyond CM_ROM_ADJ_MAX (no
                              * fallback), within a residence time
                              * |Omega| / Q_out of it: the tick is not
                              * ok (docs/rom.md "The envelope and
                              * lambda's taint")                      */
    int outside_envelope;    /* 1: a reduced tick whose sample or live
                              * inputs lie outside its model's trained
                              * envelope (cm_rom_in_envelope): not
                              * certified, whatever its residual; 0 for a
                              * full tick (docs/rom.md "The envelope
                              * and lambda's taint")                  */
    int m2_count;
    real_t m2_Q_out, m2_mean_speed, m2_speed_consistency;
    real_t m2_lambda_out, m2_lambda_out_consistency, m2_lambda_out_flux;
    /* the product grading at the outlet (feed.K > 0, else all 0):
     * flux-weighted cumulative % passing at the product sieves, P-values
     * (log-linear), F80 of the feed and the reduction ratio F80/P80 */
    int grading_k;
    real_t sieve[CM_GRADING_NSIEVE];
    real_t passing_pct[CM_GRADING_NSIEVE];
    real_t P10, P50, P80, F80, reduction_ratio;
    real_t m2_P10, m2_P50, m2_P80, m2_reduction_ratio;
} cm_outputs;

/* The class fields (feed.K > 0): sizes and mass fractions of each class
 * at each node, double-buffered (cur is the current half). */
typedef struct {
    real_t lam[2][CM_GRADING_MAX_K][CM_FLOW_MAX_NODE];
    real_t w[2][CM_GRADING_MAX_K][CM_FLOW_MAX_NODE];
    real_t lam_in[CM_GRADING_MAX_K], w_in[CM_GRADING_MAX_K];
    real_t brk[CM_GRADING_MAX_K][CM_GRADING_MAX_K]; /* b_ij, i <= j       */
    real_t F80;                       /* of the feed, on its own sieves    */
    real_t sieve[CM_GRADING_NSIEVE];  /* the product sieves and their logs */
    real_t ln_sieve[CM_GRADING_NSIEVE];
    real_t inv_dl[CM_GRADING_MAX_K];  /* 1 / ln(d_{k+1} / d_k)             */
    int cur;
} cm_classes;

typedef struct {
    cm_model_params prm;
    cm_flow flow;                     /* 2D solver, current flow state  */
    cm_size_grid grid;
    real_t lam_new[CM_FLOW_MAX_NODE]; /* lambda scratch                  */
    real_t last_ph;
    real_t ph_hi;                     /* sample bound: 4 x eq. (19)      */
    int lam_changed;                  /* lambda moved in the last step   */
    int ready;
    cm_rom rom;                       /* the reduced tick (rom.b NULL:
                                       * the full-order tick)            */
    cm_outputs out;                   /* last accepted outputs           */
    real_t m2_sum[10];                /* window sums of the M_2 fields  */
    cm_classes cls;                   /* the size classes (feed.K > 0)   */
    real_t t_origin;                  /* t = t_origin + (ticks -         */
    unsigned tick_origin;             /*     tick_origin) dt             */
} cm_model;

/* Reference scene defaults (table 3 and docs/model.md). */
void cm_model_default_params(cm_model_params *prm);

/* Validate every parameter (cm_model_check), build the mesh and run the
 * continuation to the first steady state at sample ph0 (give it the first
 * real sample: a ph0 from another stroke phase costs one degraded tick).
 * Work bounded by the continuation and Newton counts.
 *   CM_ERR_ARG (NULL), CM_ERR_ABI, CM_ERR_PARAM_BASE - id (cm_param_name
 *   names it; ph0 outside the sample bounds is CM_PAR_PH0): *m is not
 *   written, so a running model keeps running.
 *   CM_ERR_DT (dt beyond cfl_max x CM_SIZE_MAX_SUBSTEPS at the new
 *   first state) and
 *   CM_ERR_NO_CONVERGENCE (the continuation found no steady flow): *m
 *   now holds the new, refused state and is not ready (steps return
 *   CM_ERR_NOT_READY until an init succeeds); the previous state is lost.
 * A successful init resets everything: lambda = h_out everywhere, the
 * clock (t = 0, ticks = 0), the M_2 sums and the outputs. */
int (cm_model_init)(cm_model *m, const cm_model_params *prm, real_t ph0);

/* Advance one tick with the stroke sample ph.  A bad sample (NaN, inf,
 * negative, at or above the sample bound) returns CM_ERR_SAMPLE with
 * out->status = CM_STEP_REJECTED and the model state untouched (the model
 * clock does not advance: see cm_model_step_hold). */
int cm_model_step(cm_model *m, real_t ph, cm_outputs *out);

/* Change the crushing parameters between ticks (a sweep's continuation
 * at t = 50, sec. 5).  Validated like init; the model is untouched on
 * error (CM_ERR_PARAM_BASE - id). */
int cm_model_set_crush(cm_model *m, const cm_crush *crush);

/* A new feed grading between ticks (a belt camera): checked like init
 * (cm_grading_check; its K must be the model's, the class fields' layout
 * is fixed at init: CM_PAR_FEED_K), stored with its fractions normalised
 * to sum 1; it enters at the inlet from the next tick.  The model is
 * untouched on error (CM_ERR_PARAM_BASE - id). */
int cm_model_set_feed(cm_model *m, const cm_grading *feed);

/* ===================================================================== */
/* Reduced tick of a model (rom.c)                                      */
/* ===================================================================== */
/* Attach a trained basis (caller-owned, read only, must outlive its use)
 * or detach it (b = NULL: the full-order tick).  The basis is checked
 * against the model: cm_rom_check, then its scene hash and sizes against
 * the model's flow (CM_ERR_ROM_SCENE); on error the model is untouched.
 * The current state is projected onto the basis.  CM_ERR_NOT_READY
 * before a successful init; every init detaches the basis (attach it
 * again after a re-init). */
int cm_model_set_rom(cm_model *m, const cm_rom_basis *b);

/* Init from a trained model, without the full-order solver (the start of
 * the loaded-model firmware, CM_FULL_ORDER 0; the same in the full build):
 * validate as cm_model_init, check b as cm_model_set_rom, build the mesh
 * with lambda = h_out (or the feed), and solve the reduced steady state
 * at ph0 with CM_ROM_INIT_ITERS exact Gauss-Newton iterations from the
 * tabulated state nearest ph0, each step halved until the hyper-reduced
 * residual falls (at most CM_ROM_INIT_HALVINGS times).  The basis is
 * attached as by cm_model_set_rom.  The first outputs' flow_ok is the
 * state's certificate, as a reduced tick's.  Work: bounded by
 * CM_ROM_INIT_ITERS (CM_ROM_INIT_HALVINGS + 1) + 1 hyper-reduced
 * evaluations and one full residual.  Codes as cm_model_init (the
 * model not written on an argument or parameter error), plus
 * CM_ERR_ROM_* for the basis (not written either), and
 * CM_ERR_NO_CONVERGENCE when there is no reduced state at ph0 within the
 * hold bound that a reduced tick uses (ph0 far outside what the model was
 * trained for): not ready. */
int (cm_model_init_rom)(cm_model *m, const cm_model_params *prm, real_t ph0,
                        const cm_rom_basis *b);

/* Reduced Newton iterations per tick (1..CM_ROM_MAX_ITERS; until this is
 * called, the count the attached basis was calibrated at) and whether a
 * tick whose certificate fails runs the full-order tick from the reduced
 * state (fallback 1, the default) or publishes it flagged (0: bounded
 * work).  CM_ERR_ARG for a bad value. */
int cm_model_set_rom_options(cm_model *m, int iters, int fallback);

/* 1: the reduced iterations start from the basis' tabulated Jacobian
 * nearest the predicted state and update it with Broyden's rank-one
 * formula within the tick, instead of the element Jacobians (the default
 * when the basis has a table); 0: the exact Gauss-Newton Jacobian in
 * every iteration.  CM_ERR_ARG for another value, or 1 without a table. */
int cm_model_set_rom_broyden(cm_model *m, int broyden);

/* The certificate's bound on the estimated relative Q_out error
 * |psi^T R| / Q_out (default CM_ROM_QERR_TOL; CM_ROM_QERR_CLEAR times it
 * on the tick after an uncertified one; 0 certifies no tick, so that with
 * the fallback every tick is a full-order one).  CM_ERR_ARG unless
 * 0 <= tol <= 1. */
int cm_model_set_rom_qerr(cm_model *m, real_t tol);

/* ===================================================================== */
/* Live use: messages, parameter table, getters, updaters (api.c)       */
/* ===================================================================== */

/* A message for every return code of this API (never NULL): the generic
 * and model codes, CM_ERR_PARAM_BASE - id ("bad parameter <name> ..."),
 * and the positive pivot index of cm_gbtrf. */
const char *cm_strerror(int code);

/* The parameter a code refers to (never NULL): the table name for
 * CM_ERR_PARAM_BASE - id, "dt" for CM_ERR_DT, "ph" for CM_ERR_SAMPLE,
 * "" for every code that refers to no parameter. */
const char *cm_param_name(int code);

/* One row of the parameter table: every parameter the library checks,
 * with its closed valid range [lo, hi] in model units.  Values outside
 * the range (NaN, inf, but also denormals or 1e300) are refused; `rule`
 * states the condition between parameters checked after the ranges. */
typedef struct {
    int id;            /* CM_PAR_*                                       */
    const char *name;  /* as cm_param_name                               */
    const char *unit;  /* the scale of the value (docs/model.md)         */
    const char *what;  /* meaning, one line                              */
    const char *rule;  /* condition beyond the range, "" if none         */
    int is_int;        /* 1: an int field                                */
    real_t lo, hi;     /* valid range, inclusive                         */
} cm_param_info;

/* The row of parameter id (1 <= id < CM_PAR_COUNT), or NULL. */
const cm_param_info *cm_param_get(int id);

/* 1 if v lies in the range of parameter id, else 0 (NaN: 0). */
int cm_param_in_range(int id, real_t v);

/* Table-driven checks: CM_OK, CM_ERR_ARG (NULL) or CM_ERR_PARAM_BASE - id
 * of the first range failure in id order, else of the first rule that
 * fails.  cm_flow_check covers cm_flow_params; cm_model_check all of
 * cm_model_params (the sample ph0 and dt's Courant rule need the model:
 * cm_model_init checks them). */
int cm_flow_check(const cm_flow_params *prm);
int cm_model_check(const cm_model_params *prm);

/* The samples cm_model_step accepts: lo <= ph < hi, lo = 0 and hi
 * CM_PH_SAMPLE_FACTOR times the bound (19) of theta, zeta_s (eq. 18, 19;
 * the 1D channel locks there, the 2D one still flows).  From parameters (before an
 * init) or from a model (CM_ERR_NOT_READY before its init). */
int cm_model_params_sample_bounds(const cm_model_params *prm, real_t *lo,
                                  real_t *hi);
int cm_model_sample_bounds(const cm_model *m, real_t *lo, real_t *hi);

/* Getters: a copy of the parameters in use, the last accepted outputs
 * (the state the next step starts from), and readiness (1 after a
 * successful init). */
int cm_model_get_params(const cm_model *m, cm_model_params *prm);
int cm_model_last_outputs(const cm_model *m, cm_outputs *out);
int cm_model_ready(const cm_model *m);

/* Validated live updaters, between ticks.  Each returns CM_OK, CM_ERR_ARG
 * (NULL), CM_ERR_NOT_READY, or CM_ERR_PARAM_BASE - id / CM_ERR_DT with
 * the model untouched.
 *   set_dt: a new sample period, checked against cfl_max x
 *     CM_SIZE_MAX_SUBSTEPS at the current state (the init's rule); the
 *     clock continues from t.
 *   set_lambda_in: the feed size (crush.lambda_in) from the next tick.
 *   set_window: a new M_2 window; the running means restart (sums and
 *     count 0), the next ticks inside the window are averaged.
 *   set_newton_iters: the Newton budget per tick (timing versus
 *     accuracy, docs/performance.md).
 *   set_rescue_iters: the rescue iterations of a tick still above
 *     tick_tol after newton_iters (robustness versus the worst tick;
 *     0: every tick does exactly newton_iters, docs/flow2d.md). */
int cm_model_set_dt(cm_model *m, real_t dt);
int cm_model_set_lambda_in(cm_model *m, real_t lambda_in);
int cm_model_set_window(cm_model *m, real_t avg_from, real_t avg_to);
int cm_model_set_newton_iters(cm_model *m, int newton_iters);
int cm_model_set_rescue_iters(cm_model *m, int rescue_iters);

/* Keep model time with plant time: like cm_model_step, but a refused
 * sample advances the model one tick with the last accepted sample
 * (out->ph); it returns CM_OK with out->status = CM_STEP_HELD.  The clock,
 * lambda and the M_2 means advance as if that sample had come again.
 * CM_ERR_ARG / CM_ERR_NOT_READY as cm_model_step. */
int cm_model_step_hold(cm_model *m, real_t ph, cm_outputs *out);

/* ===================================================================== */
/* Plant units (api.c; docs/integration.md, docs/model.md "Scalings")   */
/* ===================================================================== */
/*
 * Stress and pressure are scaled by rho_bulk g h, with rho_bulk the BULK
 * density of the granular material in the chamber (kappa times the solid
 * density: the weight per volume that F = (-sin th, -cos th) carries);
 * lengths by h, velocities by sqrt(g h), time by sqrt(h/g), the 2D flux
 * by sqrt(g h^3) per metre of width.  Mass flow is rho_bulk times the
 * volume flow of the continuum, never the rock's solid density alone.
 */
typedef struct {
    real_t h;        /* inlet gap, the length scale [m]                  */
    real_t rho_bulk; /* bulk density, kappa * rho_solid [kg/m^3]         */
    real_t width;    /* width the 2D section stands for [m]: for a whole
                        annular chamber 2 pi r at the outlet, with the
                        stroke means (m2_*), see docs/integration.md     */
    real_t g;        /* gravity [m/s^2]                                  */
} cm_plant;

typedef struct {
    real_t throughput_tph;  /* Q_out rho_bulk sqrt(g h^3) width, t/h      */
    real_t size_mm;         /* flux-weighted outlet size, mm              */
    real_t size_mean_mm;    /* M(lambda_out), mm                          */
    real_t speed_mps;       /* M(|u|) sqrt(g h), m/s                      */
    real_t outlet_speed_mps;/* outlet mean speed, m/s                     */
    real_t t_s;             /* model time, s                              */
    real_t m2_throughput_tph; /* the M_2 mean of Q_out, t/h (0: empty)    */
    real_t m2_size_mm;      /* the M_2 flux-weighted size, mm (0: empty)  */
    /* product grading (0 without a feed grading or before the window) */
    real_t p10_mm, p50_mm, p80_mm, f80_mm, reduction_ratio;
    real_t m2_p10_mm, m2_p50_mm, m2_p80_mm, m2_reduction_ratio;
} cm_plant_outputs;

/* Outputs to plant units.  CM_ERR_ARG for NULL or a plant value that is
 * not finite and > 0. */
int cm_to_plant(const cm_plant *pl, const cm_outputs *o, cm_plant_outputs *po);

/* Inputs from plant units (CM_ERR_ARG for NULL or a bad plant):
 *   cm_plant_sample: the normal stress on the material at the inlet,
 *     pressure_pa [Pa] -> p_h = pressure_pa / (rho_bulk g h).  A
 *     non-finite reading passes through (the step then refuses it).
 *   cm_plant_dt: a sample period [s] -> dt = period_s / sqrt(h/g)
 *     (period_s finite and > 0).
 *   cm_plant_stroke_rate: a stroke rate [Hz] -> R = rate_hz sqrt(h/g)
 *     (rate_hz finite and > 0), the R of eq. (25c). */
int cm_plant_sample(const cm_plant *pl, real_t pressure_pa, real_t *ph);
int cm_plant_dt(const cm_plant *pl, real_t period_s, real_t *dt);
int cm_plant_stroke_rate(const cm_plant *pl, real_t rate_hz, real_t *R);

/* ===================================================================== */
/* The firmware tick loop (tick_loop.c; needs a HAL port at link time)  */
/* ===================================================================== */
/* Read a sample, step, publish, until the stream ends or max_ticks.
 * CM_LOOP_REJECT: a refused sample is published as CM_STEP_REJECTED and
 * the model clock stands still; a failed read skips the tick.
 * CM_LOOP_HOLD: a refused sample or a failed read steps with the last
 * accepted sample (cm_model_step_hold) and is published as CM_STEP_HELD,
 * so the model clock keeps pace with the sample clock.
 * Returns CM_OK at the end of the stream or after max_ticks,
 * CM_ERR_NOT_READY (nothing read) before a successful init, CM_ERR_ARG. */
enum { CM_LOOP_REJECT = 0, CM_LOOP_HOLD = 1 };
typedef struct {
    unsigned ticks;          /* samples stepped (accepted, rejected, held) */
    unsigned read_errors;    /* failed reads                               */
    unsigned rejected;       /* samples the model refused (CM_LOOP_REJECT) */
    unsigned held;           /* ticks stepped with the held sample (HOLD)  */
    unsigned degraded;       /* ticks with a degraded status               */
    unsigned publish_errors;
    unsigned worst_cycles;   /* longest step in hal_cycles() units         */
} cm_loop_stats;
int cm_tick_loop_mode(cm_model *m, unsigned max_ticks, int mode,
                      cm_loop_stats *st);
/* cm_tick_loop_mode with CM_LOOP_REJECT. */
int cm_tick_loop(cm_model *m, unsigned max_ticks, cm_loop_stats *st);

/* ===================================================================== */
/* ABI: a client of another configuration must not link                 */
/* ===================================================================== */
/*
 * The library defines one object, named after its precision and
 * capacities, e.g. cm_abi_double_128x32_n4097_v3.  The entry points that
 * take a capacity-sized object (cm_model_init, cm_flow_init, the 1D
 * solvers, cm_size_grid_init) are macros that pass its address and the
 * client's sizeof, so a client compiled with other CM_USE_FLOAT /
 * CM_MAX_NX / CM_MAX_NY / CM_1D_MAX_N gets an undefined reference to its
 * own configuration's name at link time; if it links anyway (a forged symbol, a copied header),
 * the size check returns CM_ERR_ABI before anything is written.
 * Capacities given with -D must be plain integer literals.
 */
#define CM_ABI_VERSION 7
#if defined(CM_USE_FLOAT) && CM_FULL_ORDER
#define CM__ABI_PREC float
#elif defined(CM_USE_FLOAT)
#define CM__ABI_PREC float_rom   /* the loaded-model build (CM_FULL_ORDER 0) */
#elif CM_FULL_ORDER
#define CM__ABI_PREC double
#else
#define CM__ABI_PREC double_rom
#endif
#define CM__ABI_CAT(p, nx, ny, n1, v) cm_abi_##p##_##nx##x##ny##_n##n1##_v##v
#define CM__ABI_NAME(p, nx, ny, n1, v) CM__ABI_CAT(p, nx, ny, n1, v)
#define CM_ABI_SYMBOL                                                    \
    CM__ABI_NAME(CM__ABI_PREC, CM_MAX_NX, CM_MAX_NY, CM_1D_MAX_N,         \
                 CM_ABI_VERSION)

/* What the library was built with (the object behind CM_ABI_SYMBOL). */
typedef struct {
    unsigned version;       /* CM_ABI_VERSION                     */
    unsigned real_size;     /* sizeof(real_t)                     */
    unsigned max_nx, max_ny, max_1d_n;
    unsigned long model_size, flow_size, result_1d_size, work_1d_size;
} cm_abi;
extern const cm_abi CM_ABI_SYMBOL;

/* The library's configuration, whatever the client was built with. */
const cm_abi *cm_abi_library(void);

/* CM_OK if this client and the library agree (call it once at start-up
 * when only the pure functions are used), else CM_ERR_ABI. */
int cm_abi_check_(const cm_abi *tag, size_t model_size);
#define cm_abi_check() cm_abi_check_(&CM_ABI_SYMBOL, sizeof(cm_model))

int cm_model_init_abi(cm_model *m, const cm_model_params *prm, real_t ph0,
                      const cm_abi *tag, size_t model_size);
int cm_model_init_rom_abi(cm_model *m, const cm_model_params *prm,
                          real_t ph0, const cm_rom_basis *b,
                          const cm_abi *tag, size_t model_size);
int cm_flow_init_abi(cm_flow *f, const cm_flow_params *prm, real_t ph,
                     const real_t *lambda, cm_flow_info *info,
                     const cm_abi *tag, size_t flow_size);
int cm_1d_solve_abi(const cm_1d_params *prm, cm_1d_work *w,
                    cm_1d_result *out, const cm_abi *tag, size_t work_size,
                    size_t result_size);
int cm_1d_solve_unreg_abi(const cm_1d_params *prm, cm_1d_result *out,
                          const cm_abi *tag, size_t result_size);
int cm_1d_solve_reg_abi(const cm_1d_params *prm, cm_1d_work *w,
                        cm_1d_result *out, const cm_abi *tag,
                        size_t work_size, size_t result_size);
int cm_size_grid_init_abi(cm_size_grid *g, int nx, int ny,
                          const cm_channel *chan, real_t grading,
                          real_t wall_grading, const cm_abi *tag,
                          size_t grid_size);

#define cm_model_init(m, prm, ph0)                                        \
    cm_model_init_abi((m), (prm), (ph0), &CM_ABI_SYMBOL, sizeof(cm_model))
#define cm_model_init_rom(m, prm, ph0, b)                                 \
    cm_model_init_rom_abi((m), (prm), (ph0), (b), &CM_ABI_SYMBOL,         \
                          sizeof(cm_model))
#define cm_flow_init(f, prm, ph, lambda, info)                            \
    cm_flow_init_abi((f), (prm), (ph), (lambda), (info), &CM_ABI_SYMBOL,  \
                     sizeof(cm_flow))
#define cm_1d_solve(prm, w, out)                                          \
    cm_1d_solve_abi((prm), (w), (out), &CM_ABI_SYMBOL, sizeof(cm_1d_work), \
                    sizeof(cm_1d_result))
#define cm_1d_solve_unreg(prm, out)                                       \
    cm_1d_solve_unreg_abi((prm), (out), &CM_ABI_SYMBOL,                   \
                          sizeof(cm_1d_result))
#define cm_1d_solve_reg(prm, w, out)                                      \
    cm_1d_solve_reg_abi((prm), (w), (out), &CM_ABI_SYMBOL,                \
                        sizeof(cm_1d_work), sizeof(cm_1d_result))
#define cm_size_grid_init(g, nx, ny, chan, grading, wall_grading)        \
    cm_size_grid_init_abi((g), (nx), (ny), (chan), (grading),            \
                          (wall_grading), &CM_ABI_SYMBOL,                \
                          sizeof(cm_size_grid))

#ifdef __cplusplus
}
#endif

#endif /* CM_CRUSHER_H */
