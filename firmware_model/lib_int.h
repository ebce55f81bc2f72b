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

#endif /* CM_LIB_INT_H */
