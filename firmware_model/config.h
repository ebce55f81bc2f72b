/*
 * config.h - the one configuration header of the crusher soft sensor.
 *
 * Precision (real_t), the libm layer and every compile-time capacity live
 * here, so that a port changes one file.  Nothing in firmware_model/ sizes
 * an array any other way.
 */
#ifndef CM_CONFIG_H
#define CM_CONFIG_H

#include <math.h>

/* ---- precision ---------------------------------------------------------
 * double by default; `make FLOAT=1` defines CM_USE_FLOAT.  All literals in
 * the library go through CM_R() so that -Wconversion stays quiet in both. */
#ifdef CM_USE_FLOAT
typedef float real_t;
#define CM_R(x) ((real_t)(x))
#define CM_SQRT sqrtf
#define CM_FABS fabsf
#define CM_TANH tanhf
#define CM_ATANH atanhf
#define CM_ATAN atanf
#define CM_LOG logf
#define CM_LOG1P log1pf
#define CM_EXP expf
#define CM_POW powf
#define CM_SIN sinf
#define CM_COS cosf
#define CM_TAN tanf
#define CM_REAL_EPSILON 1.1920929e-07f
#define CM_REAL_MAX 3.402823466e+38f
#else
typedef double real_t;
#define CM_R(x) ((real_t)(x))
#define CM_SQRT sqrt
#define CM_FABS fabs
#define CM_TANH tanh
#define CM_ATANH atanh
#define CM_ATAN atan
#define CM_LOG log
#define CM_LOG1P log1p
#define CM_EXP exp
#define CM_POW pow
#define CM_SIN sin
#define CM_COS cos
#define CM_TAN tan
#define CM_REAL_EPSILON 2.220446049250313e-16
#define CM_REAL_MAX 1.7976931348623157e+308
#endif

#define CM_PI CM_R(3.14159265358979323846)

/* Pressure floor inside sqrt(p) (model-notes: p_floor = 1e-9). */
#ifndef CM_P_FLOOR
#define CM_P_FLOOR CM_R(1e-9)
#endif

/* ---- capacities --------------------------------------------------------
 * CM_FIRMWARE selects the small target capacities; the host tools and the
 * tests use the large ones (reference meshes).  Override with -D.        */

/* 1D unidirectional solvers: grid points across the channel. */
#ifndef CM_1D_MAX_N
#ifdef CM_FIRMWARE
#define CM_1D_MAX_N 257
#else
#define CM_1D_MAX_N 4097
#endif
#endif

/* Iteration bounds of the 1D solvers (fixed, so the worst case is known). */
#define CM_1D_ROOT_ITERS 200   /* bracketed root finder for y_0          */
#define CM_1D_NEWTON_ITERS 60  /* Newton, regularised finite differences */
#define CM_1D_LS_TRIALS 30     /* backtracking trials per Newton step    */
/* Newton stops when the residual (stress units) falls below this times
 * the pressure scale p_h + cos(theta): above the round-off floor set by
 * the stiff plug, phi ~ zeta_s p / eps. */
#ifdef CM_USE_FLOAT
#define CM_1D_NEWTON_RTOL CM_R(1e-6)
#else
#define CM_1D_NEWTON_RTOL CM_R(1e-10)
#endif

/* 2D channel mesh: elements along x and across y.  The firmware
 * capacity is the firmware default mesh (CM_FLOW_DEFAULT_NX/NY below,
 * chosen from the error-against-cost table of docs/flow2d.md). */
#ifndef CM_MAX_NX
#ifdef CM_FIRMWARE
#define CM_MAX_NX 16
#else
#define CM_MAX_NX 128
#endif
#endif
#ifndef CM_MAX_NY
#ifdef CM_FIRMWARE
#define CM_MAX_NY 4
#else
#define CM_MAX_NY 32
#endif
#endif

/* ---- 2D flow solver storage (derived; see docs/flow2d.md) --------------
 * Node k = i (ny+1) + j, unknowns (u, v, p) at 3k..3k+2: the band of the
 * condensed system is kl = ku = 3 (ny + 2) + 2, LAPACK ldab = 3 kl + 1. */
#define CM_FLOW_MAX_NODE ((CM_MAX_NX + 1) * (CM_MAX_NY + 1))
#define CM_FLOW_MAX_ELEM (CM_MAX_NX * CM_MAX_NY)
#define CM_FLOW_MAX_DOF (3 * CM_FLOW_MAX_NODE)
#define CM_FLOW_MAX_KL (3 * (CM_MAX_NY + 2) + 2)
#define CM_FLOW_MAX_LDAB (3 * CM_FLOW_MAX_KL + 1)
#define CM_FLOW_MAX_BUB 6      /* bubble unknowns per element (3 per component) */
#define CM_FLOW_MAX_NEWTON 64  /* upper bound of newton_iters (history size)    */
#define CM_FLOW_MAX_CONT 256   /* upper bound of continuation_steps             */
#define CM_FLOW_CONT_ATTEMPTS 4 /* stage solves per planned stage, at most      */
/* A continuation stage is accepted at ||r|| <= this * r_scale. */
#ifdef CM_USE_FLOAT
#define CM_FLOW_STAGE_TOL CM_R(3e-2)
#else
#define CM_FLOW_STAGE_TOL CM_R(1e-5)
#endif
#define CM_FLOW_LS_TRIALS 8    /* step halvings per Newton iteration, at most   */
#define CM_FLOW_BLOWUP CM_R(1e6) /* ||r|| > this * r_scale: status diverged  */
/* A warm solve that ends diverged or above this * r_scale keeps the state
 * it started from (cm_flow_solve: info.held). */
#define CM_FLOW_HOLD_TOL CM_R(1e-1)

/* Defaults of the 2D solver (firmware and `steady`): the cheapest mesh
 * whose Q_out and mean speed stay within 2 % of 128 x 32 at p_h = 0.7, 1.2,
 * 1.7, and the Newton iterations it needs from a one-tick warm start
 * (docs/flow2d.md, section "Error against cost"). */
#define CM_FLOW_DEFAULT_NX 16
#define CM_FLOW_DEFAULT_NY 4
/* Column grading to the gap, 0 (uniform) .. 1 (cm_mesh_columns). */
#define CM_FLOW_DEFAULT_GRADING CM_R(1.0)
/* Row clustering at the walls, 0 (uniform) .. 1 (cm_mesh_rows). */
#define CM_FLOW_DEFAULT_WALL_GRADING CM_R(0.0)
/* Warm-start predictor of cm_flow_solve: 1 = secant in p_h, 0 = the last
 * solution.  0: on the frontier the secant did not pay, and at R = 2
 * (10 samples per stroke) it overshoots on the up-stroke (performance.md). */
#define CM_FLOW_DEFAULT_PREDICTOR 0
#define CM_FLOW_DEFAULT_CONT_STEPS 16
/* Tick acceptance: ||r|| <= this * r_scale.  Measured on the reference
 * stroke, the per-tick relative error of Q_out and M(|u|) against a fully
 * converged solve stays below about twice this value (docs/flow2d.md). */
#ifdef CM_USE_FLOAT
#define CM_MODEL_DEFAULT_TICK_TOL CM_R(3e-3)
#else
#define CM_MODEL_DEFAULT_TICK_TOL CM_R(1e-3)
#endif
#define CM_FLOW_DEFAULT_CONT_ITERS 4
/* Convergence: ||r||_2 <= tol * r_scale; float stops at its round-off
 * floor (measured up to ~1e-4 r_scale), two Newton iterations earlier. */
#ifdef CM_USE_FLOAT
#define CM_FLOW_DEFAULT_NEWTON_ITERS 3
#define CM_FLOW_DEFAULT_TOL CM_R(1e-3)
#else
/* 5 suffice for the reference stroke; 6 cover the paper's p_high sweep
 * up to 1.4 (docs/flow2d.md section 6). */
#define CM_FLOW_DEFAULT_NEWTON_ITERS 6
#define CM_FLOW_DEFAULT_TOL CM_R(1e-10)
#endif

#endif /* CM_CONFIG_H */
