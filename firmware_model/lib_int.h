/*
 * lib_int.h - functions shared between the library's files (prefix cm__).
 * Not part of the public API; crusher.h has that.
 */
#ifndef CM_LIB_INT_H
#define CM_LIB_INT_H

#include "crusher.h"

/* The paper's step criterion (sec. 4) at the current flow state: the
 * largest nodal speed times dt over the mean element diameter
 * (model.c; cm_model_init and cm_model_set_dt compare it with cfl_max). */
real_t cm__paper_courant(const cm_flow *f, real_t dt);

/* Sub-steps of a tick's lambda update at Courant number C: the least n
 * with C / n <= cfl_max, at most CM_SIZE_MAX_SUBSTEPS; *clipped = 1 when
 * even that many leave C / n above cfl_max (model.c). */
int cm__size_substeps(real_t courant, real_t cfl_max, int *clipped);

/* dt beyond what the sub-stepped lambda update covers at the flow state:
 * Courant number above cfl_max CM_SIZE_MAX_SUBSTEPS (init and set_dt
 * refuse it with CM_ERR_DT). */
int cm__dt_too_long(const cm_flow *f, real_t dt, real_t cfl_max);

/* Outlet functionals of the current state into o (model.c, sec. 5):
 * lambda_out, its consistency (when want_sd) and the flux-weighted size. */
void cm__outlet_stats(const cm_flow *f, cm_outputs *o, int want_sd);

/* v held within [lo, hi] (lo <= hi). */
static inline real_t cm__clip(real_t v, real_t lo, real_t hi)
{
    return v < lo ? lo : (v > hi ? hi : v);
}

/* p[0..n) = 0 with real_t-wide stores (a memset call of the newlib
 * targets stores 4 bytes at a time). */
void cm__zero(real_t *p, size_t n);

/* grading.c: the share of a class band (log-centre ln_c, log-width
 * 1/inv_dl) passing the sieve at ln_s; the progeny matrix b_ij (column j: where a
 * broken grain of class j goes, sums to 1). */
real_t cm__band_passing(real_t ln_s, real_t ln_c, real_t inv_dl);
void cm__breakage_matrix(const cm_grading *g, real_t t10,
                         real_t brk[CM_GRADING_MAX_K][CM_GRADING_MAX_K]);

/* classes.c: the model's size classes (feed.K > 0).  setup: inlet values
 * and progeny matrix from prm.feed; fill: every node at the feed, and the
 * mean size into lam; step: one tick (transport in nsub sub-steps, eq. 26 or breakage) and
 * the mean size into lam; outputs: the outlet grading into o. */
void cm__classes_setup(cm_model *m);
void cm__classes_fill(cm_model *m, real_t *lam);
void cm__classes_step(cm_model *m, int nsub, real_t *lam);
void cm__classes_outputs(const cm_model *m, cm_outputs *o);

#endif /* CM_LIB_INT_H */
