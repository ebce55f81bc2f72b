/*
 * band_lu.c - LU factorisation with partial pivoting of a general band
 * matrix, and the matching solve (the algorithm of LAPACK dgbtf2/dgbtrs,
 * written from its description; 0-based C, caller-owned storage).
 *
 * Storage (crusher.h): A(i,j) = ab[(kv + i - j) + j*ldab], kv = kl + ku,
 * ldab >= 2*kl + ku + 1.  Rows 0..kl-1 of ab receive the fill-in: after
 * the row interchanges U has upper bandwidth kl + ku.  On exit
 *   - U(i,j), j-kv <= i <= j, is in rows 0..kv of column j;
 *   - the multipliers of step j (L without the later interchanges, as in
 *     LAPACK) are in rows kv+1..kv+km of column j, km = min(kl, n-1-j);
 *   - ipiv[j] (0-based) is the row interchanged with row j at step j,
 *     j <= ipiv[j] <= min(n-1, j+kl).
 * Elements of ab that lie outside the matrix (the corners) are never read.
 *
 * This is linear algebra, not a formula of the paper: no equation number.
 */
#include <stddef.h>

#include "crusher.h"
#include "lib_int.h"

/* Address of A(i,j) in band storage (kv = kl + ku). */
static size_t gb_idx(int kv, int ldab, int i, int j)
{
    return (size_t)(kv + i - j) + (size_t)j * (size_t)ldab;
}

static int gb_min(int a, int b) { return a < b ? a : b; }
static int gb_max(int a, int b) { return a > b ? a : b; }

static int gb_args_ok(int n, int kl, int ku, int ldab)
{
    return n >= 0 && kl >= 0 && ku >= 0 && ldab >= 2 * kl + ku + 1;
}

/* lib_int.h */
void cm__zero(real_t *p, size_t n)
{
    /* read from a volatile: the compiler cannot turn the loop into a
     * memset call, and keeps the 8-byte stores of double */
    static const volatile real_t zero = CM_R(0.0);
    const real_t z = zero;
    size_t i = 0;
    for (; i + 8u <= n; i += 8u) {
        p[i] = z;
        p[i + 1u] = z;
        p[i + 2u] = z;
        p[i + 3u] = z;
        p[i + 4u] = z;
        p[i + 5u] = z;
        p[i + 6u] = z;
        p[i + 7u] = z;
    }
    for (; i < n; i++) {
        p[i] = z;
    }
}

/* The top kl rows hold no element of A on entry; they take fill-in. */
static void gb_zero_fill_rows(int n, int kl, real_t *ab, int ldab)
{
    for (int j = 0; j < n; j++) {
        cm__zero(ab + (size_t)j * (size_t)ldab, (size_t)kl);
    }
}

/* Pivot offset (0..km) in column j, rows j..j+km: 0 while the diagonal
 * is within tau of the column's largest entry, else the offset of the
 * first entry of largest magnitude (tau = 1: partial pivoting). */
static int gb_pivot_offset(const real_t *ab, int kv, int ldab, int j, int km,
                           real_t tau)
{
    int best = 0;
    const real_t d = CM_FABS(ab[gb_idx(kv, ldab, j, j)]);
    real_t amax = d;
    for (int i = 1; i <= km; i++) {
        real_t a = CM_FABS(ab[gb_idx(kv, ldab, j + i, j)]);
        if (a > amax) {
            amax = a;
            best = i;
        }
    }
    return d >= tau * amax ? 0 : best;
}

/* Interchange rows r1 and r2 in columns j..ju. */
static void gb_swap_rows(real_t *ab, int kv, int ldab, int r1, int r2, int j,
                         int ju)
{
    for (int c = j; c <= ju; c++) {
        size_t a = gb_idx(kv, ldab, r1, c);
        size_t b = gb_idx(kv, ldab, r2, c);
        real_t t = ab[a];
        ab[a] = ab[b];
        ab[b] = t;
    }
}

/* Rows i0..i0+GB_RB-1 of the rank-1 update, columns j+1..ju: the GB_RB
 * multipliers l[i0..] stay in registers while the columns are swept.
 * ucol points to U(j, j+1), ccol to A(j+1, j+1); both advance by ldab - 1
 * (next column, same row).  Each entry still gets exactly one
 * a -= l * u, as in the column-by-column order. */
#define GB_RB 8
static void gb_update_block(const real_t *l, const real_t *ucol,
                            real_t *ccol, size_t step, int ncol)
{
    const real_t l0 = l[0], l1 = l[1], l2 = l[2], l3 = l[3];
    const real_t l4 = l[4], l5 = l[5], l6 = l[6], l7 = l[7];
    for (int c = 0; c < ncol; c++, ucol += step, ccol += step) {
        const real_t u = *ucol;
        if (u == CM_R(0.0)) {
            continue;
        }
        ccol[0] -= l0 * u;
        ccol[1] -= l1 * u;
        ccol[2] -= l2 * u;
        ccol[3] -= l3 * u;
        ccol[4] -= l4 * u;
        ccol[5] -= l5 * u;
        ccol[6] -= l6 * u;
        ccol[7] -= l7 * u;
    }
}

/* The same for a block of 12 rows (GB_RB12 = 12 multipliers held). */
#define GB_RB12 12
static void gb_update_block12(const real_t *l, const real_t *ucol,
                              real_t *ccol, size_t step, int ncol)
{
    const real_t l0 = l[0], l1 = l[1], l2 = l[2], l3 = l[3];
    const real_t l4 = l[4], l5 = l[5], l6 = l[6], l7 = l[7];
    const real_t l8 = l[8], l9 = l[9], l10 = l[10], l11 = l[11];
    for (int c = 0; c < ncol; c++, ucol += step, ccol += step) {
        const real_t u = *ucol;
        if (u == CM_R(0.0)) {
            continue;
        }
        ccol[0] -= l0 * u;
        ccol[1] -= l1 * u;
        ccol[2] -= l2 * u;
        ccol[3] -= l3 * u;
        ccol[4] -= l4 * u;
        ccol[5] -= l5 * u;
        ccol[6] -= l6 * u;
        ccol[7] -= l7 * u;
        ccol[8] -= l8 * u;
        ccol[9] -= l9 * u;
        ccol[10] -= l10 * u;
        ccol[11] -= l11 * u;
    }
}

/* Rows i0..km-1 (fewer than GB_RB) of the rank-1 update. */
static void gb_update_rest(const real_t *l, const real_t *ucol,
                           real_t *ccol, size_t step, int ncol, int nr)
{
    for (int c = 0; c < ncol; c++, ucol += step, ccol += step) {
        const real_t u = *ucol;
        if (u == CM_R(0.0)) {
            continue;
        }
        for (int i = 0; i < nr; i++) {
            ccol[i] -= l[i] * u;
        }
    }
}

/* Multipliers of column j, then the rank-1 update of rows j+1..j+km,
 * columns j+1..ju (ujc == 0 columns skipped), in blocks of GB_RB rows. */
static void gb_eliminate(real_t *ab, int kv, int ldab, int j, int km, int ju)
{
    real_t *l = ab + gb_idx(kv, ldab, j + 1, j);
    const real_t piv = l[-1];
    for (int i = 0; i < km; i++) {
        l[i] /= piv;
    }
    const int ncol = ju - j;
    if (ncol <= 0) {
        return;
    }
    const size_t step = (size_t)ldab - 1u;
    const real_t *ucol = ab + gb_idx(kv, ldab, j, j + 1);
    real_t *ccol = ab + gb_idx(kv, ldab, j + 1, j + 1);
    int i0 = 0;
    for (; i0 + GB_RB12 <= km; i0 += GB_RB12) {
        gb_update_block12(l + i0, ucol, ccol + i0, step, ncol);
    }
    for (; i0 + GB_RB <= km; i0 += GB_RB) {
        gb_update_block(l + i0, ucol, ccol + i0, step, ncol);
    }
    if (i0 < km) {
        gb_update_rest(l + i0, ucol, ccol + i0, step, ncol, km - i0);
    }
}

int cm_gbtrf(int n, int kl, int ku, real_t *ab, int ldab, int *ipiv)
{
    return cm_gbtrf_tau(n, kl, ku, ab, ldab, ipiv, CM_R(1.0));
}

int cm_gbtrf_tau(int n, int kl, int ku, real_t *ab, int ldab, int *ipiv,
                 real_t tau)
{
    if (!gb_args_ok(n, kl, ku, ldab) || ab == NULL || ipiv == NULL ||
        !(tau > CM_R(0.0) && tau <= CM_R(1.0))) {
        return CM_ERR_ARG;
    }
    const int kv = kl + ku;
    int info = 0;
    int ju = 0; /* last column reached by U so far */
    gb_zero_fill_rows(n, kl, ab, ldab);
    for (int j = 0; j < n; j++) {
        const int km = gb_min(kl, n - 1 - j);
        const int jp = gb_pivot_offset(ab, kv, ldab, j, km, tau);
        ipiv[j] = j + jp;
        if (ab[gb_idx(kv, ldab, j + jp, j)] == CM_R(0.0)) {
            /* Whole column is zero: nothing to eliminate, U(j,j) = 0. */
            if (info == 0) {
                info = j + 1;
            }
            continue;
        }
        ju = gb_max(ju, gb_min(j + ku + jp, n - 1));
        if (jp != 0) {
            gb_swap_rows(ab, kv, ldab, j, j + jp, j, ju);
        }
        if (km > 0) {
            gb_eliminate(ab, kv, ldab, j, km, ju);
        }
    }
    return info;
}

/* ipiv must come from cm_gbtrf: j <= ipiv[j] <= min(n-1, j+kl). */
static int gb_ipiv_ok(int n, int kl, const int *ipiv)
{
    for (int j = 0; j < n; j++) {
        if (ipiv[j] < j || ipiv[j] > gb_min(n - 1, j + kl)) {
            return 0;
        }
    }
    return 1;
}

static int gb_diag_nonzero(int n, int kv, const real_t *ab, int ldab)
{
    for (int j = 0; j < n; j++) {
        if (ab[gb_idx(kv, ldab, j, j)] == CM_R(0.0)) {
            return 0;
        }
    }
    return 1;
}

/* b <- L^{-1} P b, interchanges interleaved with the elimination steps. */
static void gb_solve_l(int n, int kl, int kv, const real_t *ab, int ldab,
                       const int *ipiv, real_t *b)
{
    for (int j = 0; j < n - 1; j++) {
        const int km = gb_min(kl, n - 1 - j);
        const int l = ipiv[j];
        if (l != j) {
            real_t t = b[l];
            b[l] = b[j];
            b[j] = t;
        }
        for (int i = 1; i <= km; i++) {
            b[j + i] -= ab[gb_idx(kv, ldab, j + i, j)] * b[j];
        }
    }
}

/* b <- U^{-1} b, U upper triangular with bandwidth kv (column sweep). */
static void gb_solve_u(int n, int kv, const real_t *ab, int ldab, real_t *b)
{
    for (int j = n - 1; j >= 0; j--) {
        b[j] /= ab[gb_idx(kv, ldab, j, j)];
        const real_t xj = b[j];
        const int top = gb_min(kv, j);
        for (int i = 1; i <= top; i++) {
            b[j - i] -= ab[gb_idx(kv, ldab, j - i, j)] * xj;
        }
    }
}

/* Returns CM_OK, CM_ERR_ARG (bad sizes, NULL, ipiv out of range) or
 * CM_ERR_SINGULAR (some U(j,j) == 0); b is untouched on error. */
int cm_gbtrs(int n, int kl, int ku, const real_t *ab, int ldab,
             const int *ipiv, real_t *b)
{
    if (!gb_args_ok(n, kl, ku, ldab) || ab == NULL || ipiv == NULL ||
        b == NULL) {
        return CM_ERR_ARG;
    }
    if (!gb_ipiv_ok(n, kl, ipiv)) {
        return CM_ERR_ARG;
    }
    const int kv = kl + ku;
    if (!gb_diag_nonzero(n, kv, ab, ldab)) {
        return CM_ERR_SINGULAR;
    }
    gb_solve_l(n, kl, kv, ab, ldab, ipiv, b);
    gb_solve_u(n, kv, ab, ldab, b);
    return CM_OK;
}
