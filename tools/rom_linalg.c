/*
 * rom_linalg.c - dense linear algebra for the ROM training (rom_linalg.h).
 *
 * Written from the algorithms' descriptions: Golub & Van Loan, Matrix
 * Computations (4th ed.) 5.1.2 (Householder vectors), 5.1.8 (Givens),
 * 8.3.1 (Householder tridiagonalisation), 8.3.3-8.3.5 (implicit symmetric
 * QR step with Wilkinson shift, here in its QL form), 5.2.8 (modified
 * Gram-Schmidt), 3.4 (LU with partial pivoting); Lawson & Hanson (1974),
 * ch. 23, algorithm NNLS.
 */
#include "rom_linalg.h"

#include <float.h>
#include <math.h>
#include <stddef.h>
#include <string.h>

/* rl_nnls: a candidate column whose part orthogonal to the passive
 * columns is below this fraction of its norm is treated as dependent. */
#define RL_NNLS_DEP_TOL 1e-13

/* ---- small vector kernels ------------------------------------------------ */

/* The kernels work in blocks of 8 with four partial sums / a fixed trip
 * count, which the project's -O2 vectorises (an open loop it does not). */
static double dot(int len, const double *x, const double *y)
{
    double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
    int i = 0;
    for (; i + 4 <= len; i += 4) {
        s0 += x[i] * y[i];
        s1 += x[i + 1] * y[i + 1];
        s2 += x[i + 2] * y[i + 2];
        s3 += x[i + 3] * y[i + 3];
    }
    for (; i < len; i++) {
        s0 += x[i] * y[i];
    }
    return (s0 + s2) + (s1 + s3);
}

static void axpy8(double a, const double *restrict x, double *restrict y)
{
    for (int i = 0; i < 8; i++) {
        y[i] += a * x[i];
    }
}

/* y <- y + a x */
static void axpy(int len, double a, const double *x, double *y)
{
    int i = 0;
    for (; i + 8 <= len; i += 8) {
        axpy8(a, x + i, y + i);
    }
    for (; i < len; i++) {
        y[i] += a * x[i];
    }
}

static ptrdiff_t at(int i, int j, int ld) { return (ptrdiff_t)i * ld + j; }

/* Overwrite x[0..len) by the unit Householder vector v with
 * (I - 2 v v^T) x = alpha e_1 and return alpha (G&VL 5.1.2, with the sign
 * of alpha opposite to x[0] so that no cancellation occurs).  x = 0 gives
 * v = 0, i.e. the identity. */
static double house_unit(int len, double *x)
{
    double sigma = sqrt(dot(len, x, x));
    if (sigma == 0.0) {
        return 0.0;
    }
    double x0 = x[0];
    double alpha = x0 > 0.0 ? -sigma : sigma;
    double vnorm = sqrt(2.0 * sigma * (sigma + fabs(x0))); /* ||x - alpha e1|| */
    x[0] = x0 - alpha;
    for (int i = 0; i < len; i++) {
        x[i] /= vnorm;
    }
    return alpha;
}

/* y <- (I - 2 v v^T) y for a unit v. */
static void house_apply(int len, const double *v, double *y)
{
    axpy(len, -2.0 * dot(len, v, y), v, y);
}

/* Givens rotation [c s; -s c] with [c s; -s c] (a, b)^T = (r, 0)^T. */
static double givens(double a, double b, double *c, double *s)
{
    double r = hypot(a, b);
    if (r == 0.0) {
        *c = 1.0;
        *s = 0.0;
    } else {
        *c = a / r;
        *s = b / r;
    }
    return r;
}

/* ---- symmetric eigenproblem ------------------------------------------------ */

/* Householder tridiagonalisation Q^T A Q = T (G&VL 8.3.1).  Step k takes
 * its reflector from row k right of the diagonal (= column k below it) and
 * stores the unit vector there; d, e get the diagonal and the
 * superdiagonal (e[k] = T(k, k+1), e[n-1] = 0). */
static const double *tri_reflector(int n, double *A, double *d, double *e, int k)
{
    d[k] = A[at(k, k, n)];
    e[k] = house_unit(n - k - 1, A + at(k, k + 1, n));
    return A + at(k, k + 1, n);
}

/* Step k's rank-2 update A22 -= v w^T + w v^T (rows and columns k+1..),
 * fused with the next step so that A streams through memory once per
 * step: row k+1 is updated first and gives the next reflector v', then
 * each further row is updated and dotted with v' while it is in cache,
 * giving the next p' = 2 A22' v' in q (n-k-2 doubles).  Returns v', or
 * NULL after the last step. */
static const double *tri_update(int n, double *A, double *d, double *e, int k,
                                const double *v, const double *w, double *q)
{
    int len = n - k - 1;
    double *row = A + at(k + 1, k + 1, n);
    axpy(len, -v[0], w, row);
    axpy(len, -w[0], v, row);
    const double *vn = k + 3 < n ? tri_reflector(n, A, d, e, k + 1) : NULL;
    for (int i = 1; i < len; i++) {
        row = A + at(k + 1 + i, k + 1, n);
        axpy(len, -v[i], w, row);
        axpy(len, -w[i], v, row);
        if (vn) {
            q[i - 1] = 2.0 * dot(len - 1, row + 1, vn);
        }
    }
    return vn;
}

/* p: n doubles; d[k+2..n) holds the next p' during step k. */
static void tridiagonalise(int n, double *A, double *d, double *e, double *p)
{
    const double *v = NULL;
    if (n >= 3) {
        v = tri_reflector(n, A, d, e, 0);
        for (int i = 0; i + 1 < n; i++) { /* p = 2 A22 v */
            p[i] = 2.0 * dot(n - 1, A + at(1 + i, 1, n), v);
        }
    }
    for (int k = 0; v != NULL && k + 2 < n; k++) {
        int len = n - k - 1;
        axpy(len, -dot(len, p, v), v, p); /* w = p - (p^T v) v */
        double *q = d + k + 2;
        v = tri_update(n, A, d, e, k, v, p, q);
        if (v) {
            memcpy(p, q, sizeof(double) * (size_t)(len - 1));
        }
    }
    if (n >= 2) {
        d[n - 2] = A[at(n - 2, n - 2, n)];
        e[n - 2] = A[at(n - 2, n - 1, n)];
    }
    d[n - 1] = A[at(n - 1, n - 1, n)];
    e[n - 1] = 0.0;
}

/* Zt = Q^T = H_{n-3} ... H_0 from the reflectors stored by
 * tridiagonalise: Zt = I, then Zt <- Zt H_k for k = n-3 .. 0; only rows
 * k+1.. of the columns k+1.. are nonzero at that point. */
static void accumulate_qt(int n, const double *A, double *Zt)
{
    memset(Zt, 0, sizeof(double) * (size_t)n * (size_t)n);
    for (int i = 0; i < n; i++) {
        Zt[at(i, i, n)] = 1.0;
    }
    for (int k = n - 3; k >= 0; k--) {
        int len = n - k - 1;
        const double *v = A + at(k, k + 1, n);
        for (int r = k + 1; r < n; r++) {
            house_apply(len, v, Zt + at(r, k + 1, n));
        }
    }
}

/* The QL rotations are not applied to Zt one by one (each QL step would
 * stream all of Zt through memory once): they are recorded as triples
 * (i, c, s) in the free space of A, and a batch of them is replayed on
 * column chunks of Zt of RL_EIG_CHUNK columns that stay in cache. */
#define RL_EIG_CHUNK 32
#define RL_EIG_BATCH 16384 /* rotations per batch */

typedef struct {
    double *list; /* 3 cap doubles */
    int count, cap, n;
    double *Zt;
} rot_batch;

/* Rows i, i+1 of Zt, columns [c0, c0 + len) <- the rotation (c, s). */
static void rotate_rows(int len, double *restrict x, double *restrict y, double c, double s)
{
    for (int k = 0; k < len; k++) {
        double f = y[k];
        y[k] = s * x[k] + c * f;
        x[k] = c * x[k] - s * f;
    }
}

/* The same on a full chunk: the fixed trip count lets -O2 vectorise it. */
static void rotate_chunk(double *restrict x, double *restrict y, double c, double s)
{
    for (int k = 0; k < RL_EIG_CHUNK; k++) {
        double f = y[k];
        y[k] = s * x[k] + c * f;
        x[k] = c * x[k] - s * f;
    }
}

/* Apply the recorded rotations, in order, chunk by chunk; empty the batch. */
static void rot_flush(rot_batch *rb)
{
    int n = rb->n;
    for (int c0 = 0; c0 < n; c0 += RL_EIG_CHUNK) {
        int len = n - c0 < RL_EIG_CHUNK ? n - c0 : RL_EIG_CHUNK;
        for (int q = 0; q < rb->count; q++) {
            const double *r = rb->list + (ptrdiff_t)3 * q;
            double *x = rb->Zt + at((int)r[0], c0, n);
            if (len == RL_EIG_CHUNK) {
                rotate_chunk(x, x + n, r[1], r[2]);
            } else {
                rotate_rows(len, x, x + n, r[1], r[2]);
            }
        }
    }
    rb->count = 0;
}

static void rot_push(rot_batch *rb, int i, double c, double s)
{
    double *r = rb->list + (ptrdiff_t)3 * rb->count;
    r[0] = (double)i;
    r[1] = c;
    r[2] = s;
    rb->count++;
}

/* The first m >= l where T splits: e[m] negligible against its diagonal
 * neighbours (or m = n-1). tiny: absolute negligibility level. */
static int split_index(int n, const double *d, const double *e, int l, double tiny)
{
    int m = l;
    while (m < n - 1) {
        double dd = fabs(d[m]) + fabs(d[m + 1]);
        if (fabs(e[m]) <= DBL_EPSILON * dd || fabs(e[m]) <= tiny) {
            break;
        }
        m++;
    }
    return m;
}

/* One implicit QL step with Wilkinson shift on the block l..m of T
 * (G&VL 8.3.3 in QL form: the shift is the eigenvalue of the leading 2 x 2
 * closer to d[l], and the bulge is chased from the bottom up). */
static void ql_step(double *d, double *e, rot_batch *rb, int l, int m)
{
    double g = (d[l + 1] - d[l]) / (2.0 * e[l]);
    double r = hypot(g, 1.0);
    g = d[m] - d[l] + e[l] / (g + copysign(r, g));
    double s = 1.0, c = 1.0, p = 0.0;
    for (int i = m - 1; i >= l; i--) {
        double f = s * e[i], b = c * e[i];
        r = hypot(f, g);
        e[i + 1] = r;
        if (r == 0.0) { /* underflow: T splits at i+1, restart the search */
            d[i + 1] -= p;
            e[m] = 0.0;
            return;
        }
        s = f / r;
        c = g / r;
        g = d[i + 1] - p;
        r = (d[i] - g) * s + 2.0 * c * b;
        p = s * r;
        d[i + 1] = g + p;
        g = c * r - b;
        rot_push(rb, i, c, s);
    }
    d[l] -= p;
    e[l] = g;
    e[m] = 0.0;
}

static int ql_implicit(int n, double *d, double *e, rot_batch *rb, double tiny)
{
    for (int l = 0; l < n; l++) {
        for (int it = 0; it <= RL_EIG_MAX_ITER; it++) {
            int m = split_index(n, d, e, l, tiny);
            if (m == l) {
                break;
            }
            if (it == RL_EIG_MAX_ITER) {
                return -1;
            }
            if (rb->count + (m - l) > rb->cap) {
                rot_flush(rb);
            }
            ql_step(d, e, rb, l, m);
        }
    }
    rot_flush(rb);
    return 0;
}

/* Selection sort of d into descending order, swapping the rows of Zt. */
static void sort_descending(int n, double *d, double *Zt)
{
    for (int i = 0; i + 1 < n; i++) {
        int kmax = i;
        for (int k = i + 1; k < n; k++) {
            if (d[k] > d[kmax]) {
                kmax = k;
            }
        }
        if (kmax == i) {
            continue;
        }
        double t = d[i];
        d[i] = d[kmax];
        d[kmax] = t;
        double *x = Zt + at(i, 0, n), *y = Zt + at(kmax, 0, n);
        for (int k = 0; k < n; k++) {
            t = x[k];
            x[k] = y[k];
            y[k] = t;
        }
    }
}

static void transpose_in_place(int n, double *V)
{
    for (int i = 0; i < n; i++) {
        for (int j = i + 1; j < n; j++) {
            double t = V[at(i, j, n)];
            V[at(i, j, n)] = V[at(j, i, n)];
            V[at(j, i, n)] = t;
        }
    }
}

/* Scale A by a power of two (exact) so that max |a_ij| is in [0.5, 1);
 * returns the factor to multiply the eigenvalues by, 0 for A = 0. */
static double scale_pow2(int n, double *A)
{
    double amax = 0.0;
    ptrdiff_t nn = (ptrdiff_t)n * n;
    for (ptrdiff_t i = 0; i < nn; i++) {
        amax = fmax(amax, fabs(A[i]));
    }
    if (amax == 0.0 || !isfinite(amax)) {
        return amax;
    }
    int ex = 0;
    (void)frexp(amax, &ex);
    for (ptrdiff_t i = 0; i < nn; i++) {
        A[i] = ldexp(A[i], -ex);
    }
    return ldexp(1.0, ex);
}

int rl_sym_eig(int n, double *A, double *w, double *V, double *work)
{
    if (n < 1 || !A || !w || !V || !work || V == A) {
        return -2;
    }
    double scale = scale_pow2(n, A);
    if (!isfinite(scale)) {
        return -2;
    }
    double *e = work, *p = work + n;
    tridiagonalise(n, A, w, e, p);
    accumulate_qt(n, A, V);
    /* A is free now: it holds the batches of rotations (3 doubles each) */
    int cap = n * (n / 3);
    rot_batch rb = {A, 0, cap < RL_EIG_BATCH ? cap : RL_EIG_BATCH, n, V};
    if (rb.cap < n) { /* n < 3: n^2 / 3 >= n - 1 rotations still fit */
        rb.cap = n * n / 3;
    }
    /* e below eps ||A|| (A scaled to ~1) is negligible: dropping it moves
     * an eigenvalue by no more than the round-off of the reduction itself
     * (backward stable).  A relative test alone never ends on a cluster of
     * eigenvalues at the round-off level (a rank-deficient snapshot set:
     * measured, no convergence in RL_EIG_MAX_ITER on seed 48's POD). */
    if (ql_implicit(n, w, e, &rb, DBL_EPSILON) != 0) {
        return -1;
    }
    sort_descending(n, w, V);
    transpose_in_place(n, V);
    for (int k = 0; k < n; k++) {
        w[k] *= scale;
    }
    return 0;
}

/* ---- non-negative least squares ------------------------------------------- */

/* The state of rl_nnls.  T = Q^T A (column-major, all n columns) and
 * c = Q^T b, where Q is the product of the reflections and rotations so
 * far; the passive columns idx[0..np) form an upper triangular R in rows
 * 0..np-1 of T, the zero set is idx[np..n). */
typedef struct {
    int m, n, np;
    const double *A, *b;
    double *x;
    double *T, *c, *r, *u, *w, *z; /* m n, m, m, m, n, n */
    int *idx, *in_p;               /* n, n */
} nnls_state;

/* r = b - A x over the passive set; returns ||r||. */
static double nnls_residual(const nnls_state *s)
{
    memcpy(s->r, s->b, sizeof(double) * (size_t)s->m);
    for (int k = 0; k < s->np; k++) {
        int j = s->idx[k];
        axpy(s->m, -s->x[j], s->A + at(j, 0, s->m), s->r);
    }
    return sqrt(dot(s->m, s->r, s->r));
}

/* w = A^T r, and the zero-set index of the largest w_j > kkt_tol (-1 if
 * none: the KKT conditions hold). */
static int nnls_gradient(const nnls_state *s, double kkt_tol)
{
    int best = -1;
    for (int j = 0; j < s->n; j++) {
        s->w[j] = dot(s->m, s->A + at(j, 0, s->m), s->r);
        if (!s->in_p[j] && s->w[j] > kkt_tol && (best < 0 || s->w[j] > s->w[best])) {
            best = j;
        }
    }
    return best;
}

/* Next candidate of the zero set after rejections (w_j set to -inf). */
static int nnls_next(const nnls_state *s, double kkt_tol)
{
    int best = -1;
    for (int j = 0; j < s->n; j++) {
        if (!s->in_p[j] && s->w[j] > kkt_tol && (best < 0 || s->w[j] > s->w[best])) {
            best = j;
        }
    }
    return best;
}

/* Try to move column t into the passive set (Lawson & Hanson 23.3, steps
 * 5-6): the reflection that zeroes rows np+1.. of T's column t; rejected
 * (returns 0) when that column is numerically in the span of the passive
 * columns or the new variable would not be positive.  Accepted: the
 * reflection is applied to c and to the zero-set columns. */
static int nnls_try_add(nnls_state *s, int t)
{
    int m = s->m, np = s->np, len = m - np;
    double *col = s->T + at(t, 0, m);
    if (len < 1) {
        return 0;
    }
    memcpy(s->u, col + np, sizeof(double) * (size_t)len);
    double cnorm = sqrt(dot(m, col, col));
    double alpha = house_unit(len, s->u);
    if (!(fabs(alpha) > RL_NNLS_DEP_TOL * cnorm)) {
        return 0;
    }
    double c_np = s->c[np] - 2.0 * s->u[0] * dot(len, s->u, s->c + np);
    if (!(c_np / alpha > 0.0)) {
        return 0;
    }
    int pos = np;
    while (pos < s->n && s->idx[pos] != t) { /* t is in idx[np..n) */
        pos++;
    }
    if (pos == s->n) {
        return 0;
    }
    s->idx[pos] = s->idx[np];
    s->idx[np] = t;
    house_apply(len, s->u, s->c + np);
    for (int k = np + 1; k < s->n; k++) {
        house_apply(len, s->u, s->T + at(s->idx[k], np, m));
    }
    col[np] = alpha;
    memset(col + np + 1, 0, sizeof(double) * (size_t)(len - 1));
    s->in_p[t] = 1;
    s->np = np + 1;
    return 1;
}

/* z[0..np) = R^{-1} c[0..np): the least squares solution on the passive
 * set, by back substitution. */
static void nnls_solve_passive(const nnls_state *s)
{
    int m = s->m;
    for (int k = s->np - 1; k >= 0; k--) {
        double v = s->c[k];
        for (int q = k + 1; q < s->np; q++) {
            v -= s->T[at(s->idx[q], k, m)] * s->z[q];
        }
        s->z[k] = v / s->T[at(s->idx[k], k, m)];
    }
}

/* Rows q, q+1 of every column of T and of c <- the rotation (cs, sn). */
static void nnls_rotate(const nnls_state *s, int q, double cs, double sn)
{
    for (int j = 0; j < s->n; j++) {
        double *y = s->T + at(j, q, s->m);
        double a = y[0], b = y[1];
        y[0] = cs * a + sn * b;
        y[1] = -sn * a + cs * b;
    }
    double a = s->c[q], b = s->c[q + 1];
    s->c[q] = cs * a + sn * b;
    s->c[q + 1] = -sn * a + cs * b;
}

/* Move the passive column at position k to the zero set (x_j = 0): the
 * columns right of it shift left, leaving R upper Hessenberg from column
 * k on, and Givens rotations restore the triangle (L&H 23.3 step 11). */
static void nnls_remove(nnls_state *s, int k)
{
    int j = s->idx[k], np = s->np;
    for (int q = k; q + 1 < np; q++) {
        s->idx[q] = s->idx[q + 1];
        s->z[q] = s->z[q + 1];
    }
    s->idx[np - 1] = j;
    for (int q = k; q + 1 < np; q++) {
        double *col = s->T + at(s->idx[q], 0, s->m);
        double cs = 1.0, sn = 0.0;
        (void)givens(col[q], col[q + 1], &cs, &sn);
        nnls_rotate(s, q, cs, sn);
        col[q + 1] = 0.0;
    }
    s->x[j] = 0.0;
    s->in_p[j] = 0;
    s->np = np - 1;
}

/* The step length towards z that keeps x >= 0 (L&H 23.3 steps 8-9), and
 * its blocking position in *kmin (-1 when z itself is feasible). */
static double nnls_step_length(const nnls_state *s, int *kmin)
{
    double alpha = 1.0;
    *kmin = -1;
    for (int k = 0; k < s->np; k++) {
        if (s->z[k] > 0.0) {
            continue;
        }
        double xk = s->x[s->idx[k]], den = xk - s->z[k];
        double a = den > 0.0 ? xk / den : 0.0;
        if (*kmin < 0 || a < alpha) {
            alpha = a;
            *kmin = k;
        }
    }
    return alpha;
}

/* Inner loop (L&H 23.3 steps 6-11): solve on the passive set, step back
 * to feasibility and drop the variables that reach zero, until the
 * passive solution is positive.  Each pass drops one variable at least;
 * returns 0, or -1 if the cap (n + 1 passes) is hit. */
static int nnls_inner(nnls_state *s)
{
    for (int pass = 0; pass <= s->n; pass++) {
        nnls_solve_passive(s);
        int kmin = -1;
        double alpha = nnls_step_length(s, &kmin);
        if (kmin < 0) {
            for (int k = 0; k < s->np; k++) {
                s->x[s->idx[k]] = s->z[k];
            }
            return 0;
        }
        for (int k = 0; k < s->np; k++) {
            double *xj = s->x + s->idx[k];
            *xj += alpha * (s->z[k] - *xj);
        }
        s->x[s->idx[kmin]] = 0.0;
        for (int k = s->np - 1; k >= 0; k--) {
            if (!(s->x[s->idx[k]] > 0.0)) {
                nnls_remove(s, k);
            }
        }
    }
    return -1;
}

static int nnls_count_positive(int n, const double *x)
{
    int cnt = 0;
    for (int j = 0; j < n; j++) {
        cnt += x[j] > 0.0;
    }
    return cnt;
}

static void nnls_init(nnls_state *s, int m, int n, const double *A, const double *b,
                      double *x, double *work, int *iwork)
{
    ptrdiff_t mn = (ptrdiff_t)m * n;
    s->m = m;
    s->n = n;
    s->np = 0;
    s->A = A;
    s->b = b;
    s->x = x;
    s->T = work;
    s->c = work + mn;
    s->r = s->c + m;
    s->u = s->r + m;
    s->w = s->u + m;
    s->z = s->w + n;
    s->idx = iwork;
    s->in_p = iwork + n;
    memcpy(s->T, A, sizeof(double) * (size_t)mn);
    memcpy(s->c, b, sizeof(double) * (size_t)m);
    for (int j = 0; j < n; j++) {
        x[j] = 0.0;
        s->idx[j] = j;
        s->in_p[j] = 0;
    }
}

/* Add the best admissible candidate t (and the next ones if rejected):
 * returns 1 when a column entered, 0 when none is admissible. */
static int nnls_add_best(nnls_state *s, int t, double kkt_tol)
{
    for (int tries = 0; tries < s->n && t >= 0; tries++) {
        if (nnls_try_add(s, t)) {
            return 1;
        }
        s->w[t] = -HUGE_VAL;
        t = nnls_next(s, kkt_tol);
    }
    return 0;
}

int rl_nnls(int m, int n, const double *A, const double *b, double *x,
            double rel_tol, double kkt_tol, int max_outer, double *work, int *iwork)
{
    if (m < 1 || n < 1 || !A || !b || !x || !work || !iwork || max_outer < 0 ||
        !(rel_tol >= 0.0) || !(kkt_tol >= 0.0)) {
        return -2;
    }
    nnls_state s;
    nnls_init(&s, m, n, A, b, x, work, iwork);
    double bnorm = sqrt(dot(m, b, b));
    for (int outer = 0; outer <= max_outer; outer++) {
        double rnorm = nnls_residual(&s);
        if (rel_tol > 0.0 && rnorm <= rel_tol * bnorm) {
            break;
        }
        int t = nnls_gradient(&s, kkt_tol);
        if (t < 0) {
            break;
        }
        if (outer == max_outer) {
            return -1;
        }
        if (!nnls_add_best(&s, t, kkt_tol)) {
            break;
        }
        if (nnls_inner(&s) != 0) {
            return -1;
        }
    }
    return nnls_count_positive(n, x);
}

/* ---- modified Gram-Schmidt -------------------------------------------------- */

/* Column j of the m x k row-major Q: dot with column i, norm, updates. */
static double col_dot(int m, int k, const double *Q, int i, int j)
{
    double s = 0.0;
    for (int r = 0; r < m; r++) {
        s += Q[at(r, i, k)] * Q[at(r, j, k)];
    }
    return s;
}

/* column j <- a column j + b column i */
static void col_update(int m, int k, double *Q, int j, double a, int i, double b)
{
    for (int r = 0; r < m; r++) {
        Q[at(r, j, k)] = a * Q[at(r, j, k)] + b * Q[at(r, i, k)];
    }
}

int rl_orthonormalize(int m, int k, double *Q, double drop_tol)
{
    if (m < 1 || k < 0 || (k > 0 && !Q) || !(drop_tol >= 0.0)) {
        return -2;
    }
    int kept = 0;
    for (int j = 0; j < k; j++) {
        double norm0 = sqrt(col_dot(m, k, Q, j, j));
        for (int pass = 0; pass < 2; pass++) { /* "twice is enough" */
            for (int i = 0; i < kept; i++) {
                col_update(m, k, Q, j, 1.0, i, -col_dot(m, k, Q, i, j));
            }
        }
        double nrm = sqrt(col_dot(m, k, Q, j, j));
        if (!(norm0 > 0.0) || !(nrm > drop_tol * norm0)) {
            continue;
        }
        col_update(m, k, Q, j, 1.0 / nrm, j, 0.0);
        if (kept != j) {
            col_update(m, k, Q, kept, 0.0, j, 1.0);
        }
        kept++;
    }
    for (int j = kept; j < k; j++) {
        for (int r = 0; r < m; r++) {
            Q[at(r, j, k)] = 0.0;
        }
    }
    return kept;
}

/* ---- LU with partial pivoting ------------------------------------------------ */

static void swap_rows(int n, double *A, int i, int p)
{
    for (int j = 0; j < n; j++) {
        double t = A[at(i, j, n)];
        A[at(i, j, n)] = A[at(p, j, n)];
        A[at(p, j, n)] = t;
    }
}

int rl_lu(int n, double *A, int *piv)
{
    if (n < 1 || !A || !piv) {
        return -2;
    }
    int info = 0;
    for (int k = 0; k < n; k++) {
        int p = k;
        for (int i = k + 1; i < n; i++) {
            if (fabs(A[at(i, k, n)]) > fabs(A[at(p, k, n)])) {
                p = i;
            }
        }
        piv[k] = p;
        if (p != k) {
            swap_rows(n, A, k, p);
        }
        double pivot = A[at(k, k, n)];
        if (pivot == 0.0) {
            info = info ? info : k + 1;
            continue;
        }
        for (int i = k + 1; i < n; i++) {
            double l = A[at(i, k, n)] / pivot;
            A[at(i, k, n)] = l;
            axpy(n - k - 1, -l, A + at(k, k + 1, n), A + at(i, k + 1, n));
        }
    }
    return info;
}

void rl_lu_solve(int n, const double *LU, const int *piv, double *b)
{
    for (int k = 0; k < n; k++) {
        double t = b[k];
        b[k] = b[piv[k]];
        b[piv[k]] = t;
    }
    for (int i = 1; i < n; i++) {
        b[i] -= dot(i, LU + at(i, 0, n), b);
    }
    for (int i = n - 1; i >= 0; i--) {
        double s = b[i] - dot(n - i - 1, LU + at(i, i + 1, n), b + i + 1);
        b[i] = s / LU[at(i, i, n)];
    }
}
