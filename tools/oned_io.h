/*
 * oned_io.h - output helpers for 1D solutions (prefix ct_1d_): status
 * names, the shear rate du/dy, the most negative velocity, CSV and JSON.
 */
#ifndef CT_ONED_IO_H
#define CT_ONED_IO_H

#include <stdio.h>

#include <stddef.h>

#include "crusher.h"

/* "flowing", "locked", "no_root" (or "unknown"). */
const char *ct_1d_status_name(int status);

/* Most negative u (u <= 0 is flow toward -x). */
double ct_1d_umin(const cm_1d_result *r);

/* du/dy at every grid point into rate[0..r->n-1]:
 * eps = 0: the inverse law, eq. (8), from tau and p (exact for the
 *          unregularised solution; 0 in the plug);
 * eps > 0: finite differences of u, second order (central inside,
 *          one-sided at the ends), also where eq. (8) has no finite rate. */
void ct_1d_rate(const cm_1d_params *prm, const cm_1d_result *r,
                double *rate);

/* Columns y,u,tau,p,dudy with a header. */
void ct_1d_write_csv(FILE *f, const cm_1d_params *prm,
                     const cm_1d_result *r);

/* {"y0":..,"y1":..,"y2":..,"uh":..,"umin":..,"tau_h":..,"status":".."} */
void ct_1d_write_json(FILE *f, const cm_1d_result *r);

/* Copy a real_t array into doubles. */
void ct_1d_to_double(const real_t *src, int n, double *dst);

#endif /* CT_ONED_IO_H */
