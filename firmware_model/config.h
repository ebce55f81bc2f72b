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
#define CM_EXPM1 expm1f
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
#define CM_EXPM1 expm1
#define CM_POW pow
#define CM_SIN sin
#define CM_COS cos
#define CM_TAN tan
#define CM_REAL_EPSILON 2.220446049250313e-16
#define CM_REAL_MAX 1.7976931348623157e+308
#endif

#define CM_PI CM_R(3.14159265358979323846)

/* Pressure floor inside sqrt(p) (docs/model.md: p_floor = 1e-9). */
#ifndef CM_P_FLOOR
#define CM_P_FLOOR CM_R(1e-9)
#endif

/* Radius, in local gaps, of the stagnating top corner of a sloped end
 * that the tension verdict leaves out (cm_singular_corner, docs/model.md
 * "Tension"): 0.25 is where the smallest pressure away from the corner
 * settles to 3 digits under refinement in both discretisations
 * (docs/reference.md "Tension"). */
#ifndef CM_CORNER_R
#define CM_CORNER_R CM_R(0.25)
#endif

/* ---- capacities --------------------------------------------------------
 * CM_FIRMWARE selects the small target capacities; the host tools and the
 * tests use the large ones (reference meshes).  Override with -D.        */

/* CM_FULL_ORDER 0 builds the loaded-model library (docs/rom.md "The
 * loaded-model firmware"): the reduced tick only, started by
 * cm_model_init_rom from a trained model.  The full-order Newton, its
 * band matrix, the bubble condensation and its states are left out, so
 * cm_model_init, cm_flow_init, cm_flow_solve and the reduced tick's
 * fallback answer CM_ERR_ROM_ONLY; what the tick needs stays the same
 * code as in the full build.  1 (default): both ticks. */
#ifndef CM_FULL_ORDER
#define CM_FULL_ORDER 1
#endif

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
#define CM_MAX_NX 12
#else
#define CM_MAX_NX 128
#endif
#endif
#ifndef CM_MAX_NY
#ifdef CM_FIRMWARE
#define CM_MAX_NY 8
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
/* The mesh caches the map at the volume Gauss points of the rules with at
 * most this many points: 4 holds the shipped 2 x 2 rule (24.6 KB at
 * 12 x 8 in double); the 3 x 3 rule then computes its map at each point
 * (docs/performance.md "Geometry at the Gauss points"). */
#ifndef CM_FLOW_GP_MAX
#define CM_FLOW_GP_MAX 4
#endif
#define CM_FLOW_GP_N 8         /* cached map values per point (flow2d_elem.c)   */
#define CM_FLOW_SHAPE_N 21     /* 7 shape values and 14 reference derivatives   */
#define CM_FLOW_MAX_NEWTON 64  /* upper bound of newton_iters (history size)    */
#define CM_FLOW_MAX_RESCUE 8   /* upper bound of rescue_iters                   */
#define CM_FLOW_MAX_CONT 256   /* upper bound of continuation_steps             */
#define CM_FLOW_CONT_ATTEMPTS 4 /* stage solves per planned stage, at most      */
/* A continuation stage is accepted at ||r|| <= CM_FLOW_STAGE_TOL r_scale,
 * or at ||r|| <= CM_FLOW_STAGE_FLOOR r_scale when its Newton run cut its
 * start residual CM_FLOW_STAGE_DROP-fold (flow2d.c stage_ok).  Double:
 * both are 1e-5, so the second test adds nothing.  Float: a stage's
 * round-off floor is eps_f / eps_d (5.4e8) times the double one and grows
 * with the mesh (free-slip parallel channel at p_h 1.2: 2.3e-3 r_scale at
 * 64 x 8 against 5.1e-12 in double, 9.4e-3 at 128 x 16 against 2.1e-11),
 * so no one threshold admits the floor and refuses a stage that creeps
 * toward a runaway: with 3e-2 alone the reference channel crept to p_h
 * 0.40, its stages cutting r by 9-55 % a run and ending at 2.4e-2.
 * Newton reaches a floor fast (r / r0 <= 0.02 in those runs).  1e-3 is
 * the float solve tolerance, 10x the floor of its final solves
 * (docs/flow2d.md "Adaptive stages"). */
#ifdef CM_USE_FLOAT
#define CM_FLOW_STAGE_TOL CM_R(1e-3)
#define CM_FLOW_STAGE_FLOOR CM_R(3e-2)
#else
#define CM_FLOW_STAGE_TOL CM_R(1e-5)
#define CM_FLOW_STAGE_FLOOR CM_R(1e-5)
#endif
#define CM_FLOW_STAGE_DROP CM_R(0.1)
/* Lifts of p_h at the start of the continuation paths that init tries in
 * turn (flow2d.c reach_target; measured in docs/flow2d.md). */
#define CM_FLOW_PH_LIFTS {CM_R(0.0), CM_R(1.0), CM_R(4.0)}
/* A p_h continuation that stalls after the mean speed grew this much is
 * a runaway flow (CM_ERR_NO_STEADY_FLOW), else a solver failure. */
#define CM_FLOW_RUNAWAY CM_R(2.0)
#define CM_FLOW_LS_TRIALS 12   /* step halvings per Newton iteration, at most   */
/* Step halvings of a tick's solve in all its iterations, at most: the work
 * of a tick is bounded by its iterations and this (docs/flow2d.md "Line
 * search"; 12 lost 1 of 1,522 stress scenes, 8 two, 4 twelve). */
#ifndef CM_FLOW_TICK_HALVINGS
#define CM_FLOW_TICK_HALVINGS 12
#endif
/* 1: the WCET probe of the QEMU image (tools/qemu/count.sh -W): a tick's
 * line search refuses its trials while its halvings last, so every tick
 * takes the longest path (docs/firmware.md).  Never 1 in a product. */
#ifndef CM_FLOW_WCET_PROBE
#define CM_FLOW_WCET_PROBE 0
#endif
#define CM_FLOW_BLOWUP CM_R(1e6) /* ||r|| > this * r_scale: status diverged  */
/* A state whose bubble amplitudes exceed this times its largest nodal
 * speed |u| + |v| has elements whose interiors came loose from their nodes
 * (the bubble block loses its viscosity where phi -> 0, in tension): status
 * diverged, whatever its residual.  Over 2,000 stress scenes the largest
 * ratio of an ok tick was 10 and of any other tick 177; the state that
 * published a mean speed of 9.4e9 had 6e14 (docs/flow2d.md "Status"). */
#define CM_FLOW_BUBBLE_MAX CM_R(1e3)
/* A warm solve that ends diverged or above this * r_scale keeps the state
 * it started from (cm_flow_solve: info.held); one that ends in tension
 * (p < 0 somewhere) does so above tick_tol r_scale (docs/flow2d.md). */
#define CM_FLOW_HOLD_TOL CM_R(1e-1)

/* Defaults of the 2D solver and the tick (firmware and the CLI), chosen
 * from the time-dependent error-cost frontier (docs/performance.md,
 * `make frontier`): the cheapest candidate on the Cortex-M7 whose M_2 means
 * of Q_out, M(|u|) and the flux-weighted lambda_out stay within 2 % of the
 * converged run in all five frontier scenes, and whose model fits 512 KiB:
 * 12 x 8, columns graded to the gap, rows half-clustered at the walls, 3
 * Newton iterations from the last solution (worst 1.31 %, Q_out). */
#define CM_FLOW_DEFAULT_NX 12
#define CM_FLOW_DEFAULT_NY 8
/* The largest p_h sample the model takes, as a multiple of the parallel
 * channel's locking pressure, the upper bound of eq. (19).  That bound is
 * the 1D problem's: the 2D channel, driven by p_step as well, still flows
 * above it (reference scene at p_h = 12, four times the bound: Q_out
 * 0.0010, Newton converged), so a stroke's peak there is a reading, not
 * bad input.  Beyond 4 times it a reading is taken as implausible (for
 * example a sample in plant units, docs/model.md "Scalings"). */
#define CM_PH_SAMPLE_FACTOR CM_R(4.0)
/* The host tools' default mesh (`crusher run`, `steady`, ...; the key
 * defaults of tools/keys.c): the firmware's accuracy is bounded by its
 * 512 KiB, the host's is not.  48 x 32 was chosen from typical
 * time-dependent scenes against the converged Taylor-Hood estimate
 * 2 TH60 - TH30 (docs/reference.md): the worst M_2 error within 2 % in 41
 * of 44 and within 5 % in all, where 36 x 24 had 37 and 24 x 16 29 (80 of
 * 86 over the first 100 scenes). */
#define CM_HOST_DEFAULT_NX 48
#define CM_HOST_DEFAULT_NY 32
/* Column grading to the gap, 0 (uniform) .. 1 (cm_mesh_columns). */
#define CM_FLOW_DEFAULT_GRADING CM_R(1.0)
/* Column clustering at a sloped outlet (cm_mesh_columns, docs/flow2d.md
 * "Mesh"): with grading > 0 and alpha != 0 the column density h^-grading
 * is multiplied by 1 + A exp(-x / h_out), A = this.  Where the outlet
 * wall slopes, v = 0 at the outlet and u.n = 0 on the wall (eq. 24) pin
 * u = 0 at the top corner, however small the slope, and the flow recovers
 * within about h_out of the outlet.  A = 12 was chosen on 44 steady solves
 * of 22 typical scenes against the Taylor-Hood reference (docs/flow2d.md).
 * alpha = 0 leaves the mesh unchanged to the bit. */
#define CM_MESH_OUTLET_CLUSTER CM_R(12.0)
/* Row clustering at the walls, 0 (uniform) .. 1 (cm_mesh_rows). */
#define CM_FLOW_DEFAULT_WALL_GRADING CM_R(0.5)
/* Warm-start predictor of cm_flow_solve: 0 = the last solution, 1 = the
 * secant in p_h, 2 = the throughput trend (the last solution scaled by
 * the last step's Q_out ratio, pressures shifted by the change in p_h;
 * a lowering takes the smallest nodal pressure down by half at most).
 * 2: it turned most of the stress scenes whose ticks fell short into ok
 * ones and changed no M_2 mean of the frontier scenes by more than
 * 0.06 %; the secant overshoots on the up-stroke at R = 2 (flow2d.md). */
#define CM_FLOW_DEFAULT_PREDICTOR 2
#define CM_FLOW_DEFAULT_CONT_STEPS 16
#define CM_FLOW_DEFAULT_CONT_ITERS 4
/* Newton iterations per tick, and the rescue iterations: a warm solve (a
 * tick) still above tick_tol r_scale after its newton_iters gets up to
 * rescue_iters more.  2 + 2, chosen on the frontier with the stress test
 * (docs/performance.md "Two iterations and two rescues"): against the
 * former 3 + 1 the same worst tick (4 iterations, 29.97 M instructions on
 * the M7 with partial pivoting), the median tick 31 % cheaper (15.19 M
 * against 22.00 M), the
 * worst M_2 error 1.36 % against 1.31 % (2 % is the target), and over the
 * 5,000 typical stress scenes 4,049 of the 4,074 inside the model ok
 * against 4,051.  Without rescues 2 iterations miss the 2 % target (2.7 %
 * without the trend predictor) and are less robust; a tick that is within
 * after 2 does no more work. */
#define CM_FLOW_DEFAULT_NEWTON_ITERS 2
/* The velocity-pressure pair and its quadrature (docs/flow2d.md "Velocity-
 * pressure pair"; docs/performance.md "The rotated pair"): the rotated
 * pair (bubbles 2: b per component and (eta b, xi b)) with 2 x 2 Gauss
 * points.  Against bubbles 3 with 3 x 3 points (the default before) it is
 * inf-sup stable as well (beta_h 0.50 against 0.45, test_infsup), its
 * worst M_2 error in the five frontier scenes is 1.00 % against 1.36 %, and
 * its M7 tick is about a third cheaper. */
#define CM_FLOW_DEFAULT_BUBBLES 2
#define CM_FLOW_DEFAULT_QUAD 2
/* 3 rescue iterations with the rotated pair (2 before): at 2 + 2 the 10^4
 * stress scenes ran 4,124 of the 4,167 typical scenes inside the model ok,
 * 98.97 %, below issue 8's 99 %; a third rescue turned 17 of its 32
 * degraded typical scenes ok (docs/reliability.md).  The bound is then 5
 * iterations; the median tick is unchanged. */
#define CM_FLOW_DEFAULT_RESCUE_ITERS 3
/* Pivot threshold of the flow's band LU (cm_gbtrf_tau): the diagonal stays
 * the pivot while it is within this factor of its column's largest entry.
 * Partial pivoting (1) swaps rows at about 265 of the 351 columns of a
 * 12 x 8 tick and widens U's rows from 32 to about 49 entries
 * (docs/performance.md "Threshold pivoting"). */
#define CM_FLOW_PIVOT_TAU CM_R(0.01)
/* Convergence of init and steady solves: ||r||_2 <= tol * r_scale; float
 * stops at its round-off floor (measured up to ~1e-4 r_scale). */
#ifdef CM_USE_FLOAT
#define CM_FLOW_DEFAULT_TOL CM_R(1e-3)
#else
#define CM_FLOW_DEFAULT_TOL CM_R(1e-10)
#endif
/* Tick acceptance: the tick is ok at ||r|| <= this * r_scale.  Measured
 * on the reference stroke, a tick's relative error in Q_out and M(|u|)
 * against a fully converged solve is about its relative residual (1.29e-2
 * at 1.37e-2, the worst of 300 two-iteration ticks; docs/flow2d.md), so an
 * ok tick is within about 1 %, half the product's 2 % target. */
#define CM_MODEL_DEFAULT_TICK_TOL CM_R(1e-2)

/* ---- particle size transport (size_field.c, docs/model.md) ------------
 * The lambda update of a tick traces each characteristic in n sub-steps of
 * dt/n, n = ceil(Courant / cfl_max) at the tick's flow state, so a sub-step
 * moves material at most cfl_max mean element diameters; n is at most this.
 * cm_model_init and cm_model_set_dt refuse (CM_ERR_DT) a dt whose Courant
 * number exceeds cfl_max times it; a later tick beyond it runs this many
 * and is flagged (cm_outputs.size_clipped, status DEGRADED).  Each extra
 * sub-step costs one more midpoint step and rate per node.  The bound is
 * the same distance a sample on both builds: 8 element diameters of the
 * firmware's 12 x 8, 32 of the host's 48 x 32, whose elements are 4 times
 * smaller (a fast typical or edge scene that 12 x 8 runs must not be
 * refused for dt by the finer mesh). */
#ifndef CM_SIZE_MAX_SUBSTEPS
#ifdef CM_FIRMWARE
#define CM_SIZE_MAX_SUBSTEPS 8
#else
#define CM_SIZE_MAX_SUBSTEPS 32
#endif
#endif

/* ---- feed and product grading (grading.c, docs/grading.md) ------------
 * Size classes of a feed grading, at most (cm_grading.K); the product
 * grading is reported on CM_GRADING_NSIEVE sieves of the sqrt(2) series
 * that ends at the feed's top sieve (a size range of 2^15.5 = 46341). */
#ifndef CM_GRADING_MAX_K
#if CM_FULL_ORDER
#define CM_GRADING_MAX_K 16
#else /* the loaded-model firmware's 128 KiB (docs/rom.md): 31 kB less */
#define CM_GRADING_MAX_K 8
#endif
#endif
#define CM_GRADING_NSIEVE 32
/* Class fractions must sum to 1 within this (they are then normalised). */
#ifdef CM_USE_FLOAT
#define CM_GRADING_SUM_TOL CM_R(1e-5)
#else
#define CM_GRADING_SUM_TOL CM_R(1e-6)
#endif

/* ---- sample guard (guard.h) -------------------------------------------
 * Longest stroke period, in ticks, that the guard's level detector keeps
 * (two periods of samples are stored: 2 * 256 reals). */
#ifndef CM_GUARD_MAX_PERIOD
#define CM_GUARD_MAX_PERIOD 256
#endif

#endif /* CM_CONFIG_H */
