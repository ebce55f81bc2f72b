/*
 * ref_th.h - a host-only reference discretisation of the 2D channel flow
 * (issue 21): Taylor-Hood Q2/Q1 (biquadratic velocity, bilinear pressure)
 * on mapped quadrilaterals, prefix ct_th_.  It solves the continuous
 * problem of firmware_model/flow2d*.c (paper sec. 3.1, 3.2, docs/flow2d.md
 * "Weak form") with its own elements, quadrature, Jacobian (central
 * differences of the element residual) and Newton, and shares only the
 * physics: cm_phi (rheology.c), cm_slip_coef, cm_h / cm_dh (geometry.c),
 * and the banded LU (cm_gbtrf / cm_gbtrs).  Design: docs/reference.md.
 *
 * One static instance per process for the band; ct_th objects (mesh +
 * solution) are caller-owned and large: make them static.
 */
#ifndef CT_REF_TH_H
#define CT_REF_TH_H

#include "crusher.h"

#define CT_TH_MAX_NX 256
#define CT_TH_MAX_NY 64
#define CT_TH_MAX_VN ((2 * CT_TH_MAX_NX + 1) * (2 * CT_TH_MAX_NY + 1))
#define CT_TH_MAX_PN ((CT_TH_MAX_NX + 1) * (CT_TH_MAX_NY + 1))
#define CT_TH_MAX_DOF (2 * CT_TH_MAX_VN + CT_TH_MAX_PN)
/* band storage (ldab x n reals): 512 MB in double, enough for 180 x 36 */
#define CT_TH_MAX_AB ((size_t)64 * 1024 * 1024)

/* Test-only sources (manufactured solutions): mu_const > 0 replaces phi,
 * slip k = k_lin on both walls, gravity and the end pressures p_bc are
 * switched off; body() adds f to the momentum source, traction() adds
 * int g.w ds on boundary part `part` (CM_FLOW_BASE .. CM_FLOW_INLET). */
typedef struct {
    double mu_const;
    double k_lin;
    int use_law;      /* 1: the real phi and slip law, sources still on */
    void (*body)(const void *ctx, double x, double y, double f[2]);
    void (*traction)(const void *ctx, int part, double x, double y,
                     const double n[2], double g[2]);
    const void *ctx;
} ct_th_hook;

typedef struct {
    cm_flow_params prm;   /* physics: theta, rheo, slips, channel, p_step */
    double ph;            /* applied pressure p_h (eq. 25a, b)            */
    double lambda;        /* uniform particle size                        */
    const cm_size_grid *lam_grid; /* with lam: a nodal size field on this */
    const real_t *lam;    /* grid (bilinear), instead of lambda; NULL: off */
    int nx, ny;           /* elements                                     */
    double grading;       /* columns: density h^-g (cm_mesh_columns' law) */
    double cluster;       /* x 1 + A exp(-x/h_out) if alpha != 0          */
    double corner_grading; /* gamma >= 1: columns and rows graded toward
                            * the outlet's top corner (docs/reference.md) */
    double wall_grading;  /* rows, cm_mesh_rows' law                      */
    int outlet_free_v;    /* 1: a model variant, NOT the shipped problem:
                           * no v = 0 at the outlet, tau_xy = 0 there
                           * instead (docs/reference.md, the corner)     */
    const ct_th_hook *hook;
} ct_th_params;

typedef struct {
    ct_th_params p;
    int nvc, nvr;         /* velocity node columns 2nx+1, rows 2ny+1      */
    int ndof, kl;
    double xc[2 * CT_TH_MAX_NX + 1];  /* node column x                   */
    double eta[2 * CT_TH_MAX_NY + 1]; /* node row fraction y / h          */
    double hx[2 * CT_TH_MAX_NX + 1];  /* h at the node columns            */
    int iu[CT_TH_MAX_VN];             /* dof of u at node (c, r); v: +1   */
    int ip[CT_TH_MAX_PN];             /* dof of p at vertex (i, j)        */
    double q[CT_TH_MAX_DOF];
} ct_th;

/* The Gauss-Legendre rule of the reference's elements (per direction,
 * on [-1, 1]); cmd_refrun.c integrates the outlet's size flux with it. */
#define CT_TH_NG 4
extern const double ct_th_gx[CT_TH_NG], ct_th_gw[CT_TH_NG];

typedef struct {
    int status;           /* 0 converged, 1 max iterations, 2 failed      */
    int iters;
    double residual, residual0, step;
    double Q_in, Q_out, mean_speed, p_min, p_mean, area;
    double p_min_x, p_min_y; /* where p_min is (a vertex)              */
    double corner_dx, corner_dy; /* the element at the outlet's top corner */
    double p_min_far;     /* p_min over the vertices outside the sloped
                           * ends' corner discs (cm_singular_corner)  */
} ct_th_info;

/* Build the mesh and numbering; q = 0.  0 or CM_ERR_ARG / CAPACITY. */
int ct_th_setup(ct_th *t, const ct_th_params *p);

/* Set q from a function of (x, y) -> {u, v, p} at the nodes (v = 0 is
 * then imposed at the ends). */
void ct_th_set_guess(ct_th *t,
                     void (*fn)(const void *ctx, double x, double y,
                                double out[3]),
                     const void *ctx);

/* Guess from a shipped solution (cm_flow_eval) or another ct_th. */
void ct_th_guess_flow(ct_th *t, const cm_flow *f);
void ct_th_guess_th(ct_th *t, const ct_th *from);

/* Newton with a backtracking line search, at most max_iters steps, until
 * the step is below tol (inf-norm, relative to the state). */
int ct_th_solve(ct_th *t, int max_iters, double tol, ct_th_info *info);

/* Diagnostics of the current state (the fields of cm_flow_info). */
void ct_th_diagnostics(const ct_th *t, ct_th_info *info);

/* The solution at (x, y), clipped to the mesh domain: {u, v, p}. */
void ct_th_eval(const ct_th *t, double x, double y, double out[3]);

/* L2 errors over the mesh domain against exact {u, v, p}. */
void ct_th_errors(const ct_th *t,
                  void (*exact)(const void *ctx, double x, double y,
                                double out[3]),
                  const void *ctx, double *eu, double *ep);

#endif
