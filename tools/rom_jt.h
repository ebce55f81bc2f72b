/* rom_jt.h - the full Jacobian's transpose J^T of the flow residual as a
 * band matrix, factored for the trainer's transposed solves J^T x = y
 * (the adjoint of Q_out, the error test space).  Host only (prefix ct_jt_).
 *
 * The unknowns z = (q, qb) are renumbered in the order of their first use
 * over the elements (e = i ny + j), so an element's nodal and bubble
 * unknowns lie within about (3 + nb)(ny + 2) of each other: a band LU of
 * O(nz ((3 + nb) ny)^2) work replaces a dense LU of nz^3 / 3 (at 48 x 32,
 * nz = 9459, about 1 s against about 100 s). */
#ifndef CT_ROM_JT_H
#define CT_ROM_JT_H

#include "flow2d_int.h"

typedef struct {
    int nz, kl, ldab;
    int *pos;      /* band position of unknown z_i                       */
    real_t *ab;    /* LAPACK band layout, kl = ku, factored in place      */
    int *ipiv;
    real_t *x;     /* a right-hand side in band order                     */
    char *held;    /* 1 where z_i is held by a strong condition           */
} ct_jt;

/* Assemble J^T at f's state and factor it (allocates; ct_jt_free).
 * CM_OK, CM_ERR_CAPACITY, or CM_ERR_SINGULAR. */
int ct_jt_factor(ct_jt *t, cm_flow *f, int nz);

/* y (z order, nz) overwritten by J^-T y. */
void ct_jt_solve(const ct_jt *t, double *y);

void ct_jt_free(ct_jt *t);

#endif /* CT_ROM_JT_H */
