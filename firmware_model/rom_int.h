/*
 * rom_int.h - internals of the reduced tick shared by rom.c, model.c and
 * the trainer (tools/rom_train.c) (prefix cm__rom_).  Not public API.
 */
#ifndef CM_ROM_INT_H
#define CM_ROM_INT_H

#include "flow2d_int.h"

/* 1 if basis b was trained for the channel and mesh of flow f. */
int cm__rom_fits(const cm_rom_basis *b, const cm_flow_params *prm);

/* z = zbar + V a into f->st (q and qb); a = V^T W (z - zbar) from it. */
void cm__rom_expand(const cm_rom_basis *b, const real_t *a, cm_flow *f);
void cm__rom_project(const cm_rom_basis *b, cm_flow *f, real_t *a);

/* The hyper-reduced residual s->rho (and its Jacobian s->Jr, with_jac)
 * at the flow's current state; *clamp set when the sqrt(p) clamp was
 * used. */
void cm__rom_system(cm_rom *s, cm_flow *f, int with_jac, int *clamp);

/* Element e's unweighted contribution Psi_e^T r_e at the flow's current
 * state (out[nt]); uses s->rho as scratch. */
void cm__rom_elem_contrib(cm_rom *s, cm_flow *f, int e, real_t *out);

/* Element e at the flow's current state: its unknowns g (in z), residual
 * re and, with_jac, K_e V_e in s->Kv (row l at l CM_ROM_MAX_MODES; the
 * trainer's J V).  c from cm__ctx_make.  Returns the unknown count. */
int cm__rom_elem_eval(cm_rom *s, cm_flow *f, const cm__ctx *c, int e,
                      int *g, real_t *re, int with_jac, int *clamp);

/* The reduced tick at sample ph: predictor, s->iters Newton iterations,
 * the reconstructed state in f->st, its full residual and diagnostics in
 * info (info->held: no reduced solution, the last one kept).  CM_OK. */
int cm__rom_solve(cm_rom *s, cm_flow *f, real_t ph, cm_flow_info *info);

/* The full residual R of f's state (cm__assemble's rows, the bubble rows
 * of every element): ||R||_2 into *norm and psi^T R into *dot, psi over
 * z = (q, qb); *clamp set as the assembly's. */
void cm__rom_residual(cm_flow *f, const real_t *psi, real_t *norm,
                      real_t *dot, int *clamp);

/* The unknowns the sampled elements read, into s->idx (at attach). */
void cm__rom_index(cm_rom *s, const cm_flow *f);

/* The reduced steady state at ph, the start of cm_model_init_rom:
 * CM_ROM_INIT_ITERS damped exact Gauss-Newton iterations from the
 * tabulated state nearest ph (the ring emptied), its certificate's
 * residual and diagnostics in info; the state kept as cm__rom_solve
 * keeps a tick's.  CM_OK, or CM_ERR_NO_CONVERGENCE (info->held: no
 * solution, or one beyond the hold bound). */
int cm__rom_start(cm_rom *s, cm_flow *f, real_t ph, cm_flow_info *info);

/* A reduced state is published (certified, or without fallback): its
 * (p_h, Q_out) goes into the full solver's throughput trend, which a
 * later fallback tick's predictor reads. */
void cm__rom_publish(cm_rom *s, cm_flow *f, real_t ph, real_t Q_out);

/* The factor 1 - e by which a reduced tick's Q_out and mean_speed are
 * corrected, e its dual-weighted error estimate q_err clamped to
 * CM_ROM_ADJ_MAX (the adjoint correction, model.c). */
real_t cm__rom_adjoint_factor(real_t q_err);

/* The fine trainer's correction of a tick's outputs o at sample ph
 * (crusher.h CM_ROM_NCORR; nothing without one).  flow_new: the flow was
 * solved this tick (its Q_out is kept in s->q_raw, the feature of later
 * ticks whose flow is skipped, whose flow outputs stay corrected). */
void cm__rom_correct(cm_rom *s, real_t ph, int flow_new, cm_outputs *o);

/* A held reduced tick's flow outputs o (the last published ones) at
 * sample ph, from a corrected model's table: Q_out the inverse-distance
 * mean of the table's target Q_out (its coarse Q_out times its factor) at
 * the CM_ROM_KNN training ticks nearest in (p_h, the last tick's
 * uncorrected lambda_out_flux), mean_speed moved by Q_out's ratio.  1 when
 * done; 0 (o untouched) without a table, or at a size outside its range. */
int cm__rom_held_outputs(const cm_rom *s, real_t ph, cm_outputs *o);

/* The correction's features q[CM_ROM_NKF] at sample ph of uncorrected
 * outputs lam_flux, q_out (> 0), and its log factors y[CM_ROM_NCORR] at q
 * from the table of b, training tick skip left out (-1: none); 1 when
 * q's outlet size lies within the table's range. */
void cm__rom_features(const cm_rom_basis *b, real_t ph, real_t lam_flux,
                      real_t q_out, real_t *q);
int cm__rom_knn(const cm_rom_basis *b, const real_t *q, int skip, real_t *y);

/* Reduced coordinates of f's state after a full-order tick. */
void cm__rom_resync(cm_rom *s, cm_flow *f);

/* Before a full-order tick after a failed certificate: the state the
 * reduced tick started from back in f, the full solver's predictor
 * history forgotten. */
void cm__rom_fallback_prepare(const cm_rom *s, cm_flow *f);

/* Defaults of the reduced tick (cm_model_set_rom; the iterations are the
 * trainer's default, which a model keeps as b->iters: 2, the frontier's
 * choice, docs/performance.md "The reduced rows"). */
#define CM_ROM_DEFAULT_ITERS 2
#define CM_ROM_DEFAULT_FALLBACK CM_FULL_ORDER /* none without the full tick */
#define CM_ROM_DEFAULT_BROYDEN 1

#endif /* CM_ROM_INT_H */
