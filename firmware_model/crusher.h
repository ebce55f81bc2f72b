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

#include <stddef.h>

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
    CM_ERR_NO_CONVERGENCE = -7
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

/* Mesh columns graded to the gap (docs/flow2d.md section 1):
 * 0 = xc[0] < xc[1] < ... < xc[nx] = L with dx/ds proportional to
 * h(x)^grading for a uniform s, so grading = 0 is uniform and grading = 1
 * keeps the element aspect ratio dx/(h/ny) nearly constant along the
 * channel.  The density is integrated on CM_GRADE_SAMPLES sub-intervals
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
} cm_size_grid;

/* Fill g for an nx x ny mesh of channel chan with column grading
 * (cm_mesh_columns); CM_OK or CM_ERR_ARG. */
int cm_size_grid_init(cm_size_grid *g, int nx, int ny,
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

/* Bilinear value of a nodal field lam at (x, y) (clipped to the mesh). */
real_t cm_size_eval(const cm_size_grid *g, const real_t *lam, real_t x,
                    real_t y);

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
    int bubbles;           /* bubbles per velocity component: 1 or 3     */
    int newton_iters;      /* per cm_flow_solve, 1..CM_FLOW_MAX_NEWTON    */
    int predictor;         /* cm_flow_solve start: 0 last solution,
                            * 1 secant in p_h through the last two       */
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
    real_t history[CM_FLOW_MAX_NEWTON + 1]; /* [0]: start, [k]: after it. k */
    int clamp_active;      /* p < CM_P_FLOOR at a quadrature point       */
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
    real_t p_mean;         /* int p dx / |Omega_h|                         */
} cm_flow_info;

/* Precomputed per mesh and continuation state G (rebuilt when G moves). */
typedef struct {
    int nx, ny, nb;        /* nb = 2 * bubbles: bubble unknowns/element */
    int nnode, nelem, ndof, kl, ku, ldab;
    cm_channel geo;        /* current shape (continuation)               */
    real_t p_step, Lambda; /* current p_step and Lambda                  */
    real_t r_scale;        /* ||gravity load||_2                         */
    real_t x[CM_FLOW_MAX_NODE], y[CM_FLOW_MAX_NODE];
    real_t xc[CM_MAX_NX + 1];    /* column positions (cm_mesh_columns)  */
    real_t eta[CM_MAX_NY + 1];   /* row fractions (cm_mesh_rows)        */
    real_t he[CM_FLOW_MAX_ELEM]; /* element diameter (longer diagonal)   */
    real_t hn[CM_FLOW_MAX_ELEM]; /* size normal to the walls, |K|/|edge| */
} cm_flow_mesh;

/* The solution: what a tick carries over (copy it to save/restore). */
typedef struct {
    real_t ph;                             /* p_h of the last solve */
    real_t q[CM_FLOW_MAX_DOF];             /* nodal (u, v, p)       */
    real_t qb[CM_FLOW_MAX_ELEM * CM_FLOW_MAX_BUB]; /* bubble values */
} cm_flow_state;

/* Per-solve scratch.  ab: the condensed Jacobian in band storage. */
typedef struct {
    real_t ab[(size_t)CM_FLOW_MAX_LDAB * (size_t)CM_FLOW_MAX_DOF];
    int ipiv[CM_FLOW_MAX_DOF];
    real_t rhs[CM_FLOW_MAX_DOF]; /* condensed -r, then the solution      */
    real_t res[CM_FLOW_MAX_DOF]; /* nodal residual                        */
    real_t dq[CM_FLOW_MAX_DOF];  /* Newton step, nodal                    */
    real_t dqb[CM_FLOW_MAX_ELEM * CM_FLOW_MAX_BUB]; /* Newton step, bubbles */
    /* per element: X = Kbb^-1 Kbn (nb x 12) and y = Kbb^-1 rb (nb) */
    real_t cond[(size_t)CM_FLOW_MAX_ELEM * CM_FLOW_MAX_BUB * 13];
    /* element matrix and its condensed nodal block (kept off the stack) */
    real_t ke[(12 + CM_FLOW_MAX_BUB) * (12 + CM_FLOW_MAX_BUB)];
    real_t kc[12 * 12];
    cm_flow_state base;          /* iterate before the line search       */
    cm_flow_state saved;         /* init: last accepted continuation
                                  * stage; solve: the state before it    */
    real_t bub_res2;             /* sum of squared bubble residuals       */
    int clamp;                   /* clamp seen in the last assembly        */
} cm_flow_work;

/* Caller-owned solver object (make it static: 35.8 MB at 128 x 32 in
 * double, 191 kB at the firmware 16 x 4). */
typedef struct {
    cm_flow_params prm;
    cm_flow_mesh mesh;
    real_t lambda[CM_FLOW_MAX_NODE]; /* nodal particle size             */
    cm_flow_state st;
    cm_flow_state prev;              /* the solution before st (predictor) */
    int have_prev;                   /* prev holds a solution            */
    int held;                        /* the last solve was held          */
    cm_flow_work w;
    int ready;                       /* 1 after a successful init       */
    int cont_stages;                 /* stage solves of the last init    */
} cm_flow;

/* The reference scene (model-notes table 3) and the firmware defaults. */
void cm_flow_default_params(cm_flow_params *prm);

/* Check a parameter set: CM_OK, CM_ERR_ARG or CM_ERR_CAPACITY. */
int cm_flow_validate(const cm_flow_params *prm);

/* Validate, build the mesh, set lambda (nodal, (nx+1)(ny+1) values in node
 * order; NULL = uniform h_out) and run the continuation of section 4 from
 * the parallel channel to the target at p_h = ph: stages of
 * continuation_iters Newton iterations with a step of at most
 * 1/continuation_steps, halved after a rejected stage (at most
 * CM_FLOW_CONT_ATTEMPTS (continuation_steps + 1) stages), then
 * newton_iters more at the target (Lambda = 0).  The outcome of that last
 * Newton run is in info (may be NULL).  CM_OK, an argument error, or
 * CM_ERR_NO_CONVERGENCE when no steady flow was reached (not ready). */
int cm_flow_init(cm_flow *f, const cm_flow_params *prm, real_t ph,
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
/* The soft sensor: init once, step once per stroke sample             */
/* ===================================================================== */
#define CM_REF_POINTS 7 /* figure 16: (iL/6, h(iL/6)/2), i = 0..6 */

/* Step status (cm_outputs.status). */
enum { CM_STEP_OK = 0, CM_STEP_DEGRADED = 1, CM_STEP_REJECTED = 2 };

/* Errors of cm_model_init / cm_model_step beyond the generic ones. */
enum {
    CM_ERR_SAMPLE = -4,     /* p_h sample NaN, inf, negative or above (19) */
    CM_ERR_DT = -5,         /* dt beyond the advective limit               */
    CM_ERR_NOT_READY = -6,  /* step before a successful init               */
    CM_ERR_PARAM_BASE = -100 /* -100 - id: parameter `id` is bad (below)   */
};

/* Parameter ids named by an init error CM_ERR_PARAM_BASE - id. */
enum {
    CM_PAR_THETA = 1, CM_PAR_ZETA_S, CM_PAR_ZETA_2, CM_PAR_I0, CM_PAR_KAPPA,
    CM_PAR_EPS, CM_PAR_ZETA_W_BASE, CM_PAR_ZETA_W_TOP, CM_PAR_TAU_OMEGA,
    CM_PAR_U_OMEGA, CM_PAR_L, CM_PAR_H_OUT, CM_PAR_ALPHA, CM_PAR_BETA,
    CM_PAR_P_STEP, CM_PAR_NX, CM_PAR_NY, CM_PAR_NEWTON_ITERS,
    CM_PAR_CONTINUATION_STEPS, CM_PAR_DELTA, CM_PAR_T_C, CM_PAR_UPSILON,
    CM_PAR_PSI, CM_PAR_X_CRUSH, CM_PAR_C, CM_PAR_E_E, CM_PAR_S_C,
    CM_PAR_LAMBDA_IN, CM_PAR_DT, CM_PAR_AVG_WINDOW, CM_PAR_PH0,
    CM_PAR_FLOW, /* the 2D solver refused the set (cm_flow_validate) */
    CM_PAR_COUNT
};

typedef struct {
    cm_flow_params flow; /* geometry, rheology, walls, mesh, Newton     */
    cm_crush crush;      /* eq. (26), (27); delta = 0 disables crushing */
    real_t dt;           /* sample period, non-dimensional              */
    real_t avg_from;     /* running means M_2 over t in [avg_from,      */
    real_t avg_to;       /*                            avg_to]           */
    real_t cfl_max;      /* reject dt with Courant number above this    */
    real_t tick_tol;     /* a tick is ok at ||r|| <= tick_tol r_scale   */
    int ref_points;      /* 1: p and lambda at the 7 reference points   */
    int consistency;     /* 1: the consistencies (standard deviations)  */
} cm_model_params;

/* Outputs after each step (non-dimensional; see cm_to_plant). */
typedef struct {
    int status;              /* CM_STEP_OK / DEGRADED / REJECTED         */
    int flow_status;         /* CM_FLOW_CONVERGED / MAX_ITERS / DIVERGED */
    int newton_iters;
    int flow_skipped;        /* 1: same sample, same lambda: no re-solve */
    int size_skipped;        /* 1: delta = 0: no lambda update           */
    int flow_ok;             /* flow residual within tick_tol            */
    int flow_held;           /* 1: the solve failed, last good flow kept */
    unsigned fail_run;       /* consecutive ticks whose flow was not ok  */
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
    int m2_count;
    real_t m2_Q_out, m2_mean_speed, m2_speed_consistency;
    real_t m2_lambda_out, m2_lambda_out_consistency, m2_lambda_out_flux;
} cm_outputs;

typedef struct {
    cm_model_params prm;
    cm_flow flow;                     /* 2D solver, current flow state  */
    cm_size_grid grid;
    real_t lam_new[CM_FLOW_MAX_NODE]; /* lambda scratch                  */
    real_t last_ph;
    real_t ph_hi;                     /* upper flow bound, eq. (19)      */
    int lam_changed;                  /* lambda moved in the last step   */
    int ready;
    cm_outputs out;                   /* last accepted outputs           */
    real_t m2_sum[6];                 /* window sums of the M_2 fields  */
} cm_model;

/* Reference scene defaults (model-notes, table 3). */
void cm_model_default_params(cm_model_params *prm);

/* Validate every parameter (the error names the first bad one:
 * CM_ERR_PARAM_BASE - id, see cm_param_name), build the mesh and run the
 * continuation to the first steady state at sample ph0.  Work bounded by
 * the continuation and Newton counts.  CM_ERR_DT if dt exceeds the
 * advective limit cfl_max at that state. */
int cm_model_init(cm_model *m, const cm_model_params *prm, real_t ph0);

/* Advance one tick with the stroke sample ph.  A bad sample (NaN, inf,
 * negative, at or above the bound (19)) returns CM_ERR_SAMPLE with
 * out->status = CM_STEP_REJECTED and the model state untouched. */
int cm_model_step(cm_model *m, real_t ph, cm_outputs *out);

/* Change the crushing parameters between ticks (a sweep's continuation
 * at t = 50, sec. 5).  Validated like init; the model is untouched on
 * error (CM_ERR_PARAM_BASE - id). */
int cm_model_set_crush(cm_model *m, const cm_crush *crush);

/* Name of the parameter in an init error code, or NULL. */
const char *cm_param_name(int code);

/* Plant units. */
typedef struct {
    real_t h;     /* inlet gap [m]                                   */
    real_t rho_s; /* solid density [kg/m^3]                          */
    real_t width; /* 2D-to-throughput width [m]                      */
    real_t g;     /* gravity [m/s^2]                                 */
} cm_plant;
typedef struct {
    real_t throughput_tph;  /* Q_out rho_s sqrt(g h^3) width, in t/h   */
    real_t size_mm;         /* flux-weighted outlet size, mm           */
    real_t size_mean_mm;    /* M(lambda_out), mm                       */
    real_t speed_mps;       /* M(|u|) sqrt(g h), m/s                   */
    real_t outlet_speed_mps;/* outlet mean speed, m/s                  */
    real_t t_s;             /* model time, s                           */
} cm_plant_outputs;
int cm_to_plant(const cm_plant *pl, const cm_outputs *o, cm_plant_outputs *po);

/* The firmware tick loop (tick_loop.c; needs a HAL port at link time):
 * read a sample, step, publish, until the stream ends or max_ticks. */
typedef struct {
    unsigned ticks;          /* samples stepped (accepted or rejected) */
    unsigned read_errors;    /* failed reads: those ticks were skipped */
    unsigned rejected;       /* samples the model refused              */
    unsigned degraded;       /* ticks with a degraded status           */
    unsigned publish_errors;
    unsigned worst_cycles;   /* longest step in hal_cycles() units     */
} cm_loop_stats;
int cm_tick_loop(cm_model *m, unsigned max_ticks, cm_loop_stats *st);

#endif /* CM_CRUSHER_H */
