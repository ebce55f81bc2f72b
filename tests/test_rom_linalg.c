/*
 * test_rom_linalg.c - the dense linear algebra of the ROM training
 * (tools/rom_linalg.h) against independent facts:
 *  - rl_sym_eig on A = Q diag(d) Q^T with Q a product of random Householder
 *    reflectors: residual, orthonormality, order, the eigenvalues vs d;
 *  - rl_nnls against a known exact nonnegative solution, against brute
 *    force over every passive set (small n), the KKT conditions, the ECSW
 *    early stop, a tall case;
 *  - rl_orthonormalize: orthonormality, span, dropping, a nearly dependent
 *    column (needs the second pass);
 *  - rl_lu: a random solve, exactly singular matrices.
 */
#include <string.h>

#include "test_util.h"
#include "rom_linalg.h"

#define NMAX 300

/* ---- deterministic PRNG (xorshift64*) --------------------------------- */

static double rng_sym(void) { return 2.0 * rng_unit() - 1.0; }

/* ---- eigenproblem ------------------------------------------------------- */
static double EA[NMAX * NMAX], EA0[NMAX * NMAX], EQ[NMAX * NMAX], EV[NMAX * NMAX];
static double Ew[NMAX], Ed[NMAX], Ework[2 * NMAX], Etmp[NMAX];

/* Q = H_1 ... H_r, r random unit-vector reflectors I - 2 v v^T. */
static void random_orthogonal(int n, int r, double *Q)
{
    memset(Q, 0, sizeof(double) * (size_t)(n * n));
    for (int i = 0; i < n; i++) {
        Q[i * n + i] = 1.0;
    }
    for (int t = 0; t < r; t++) {
        double s = 0.0;
        for (int i = 0; i < n; i++) {
            Etmp[i] = rng_sym();
            s += Etmp[i] * Etmp[i];
        }
        s = sqrt(s);
        for (int i = 0; i < n; i++) {
            Etmp[i] /= s;
        }
        for (int i = 0; i < n; i++) { /* Q <- Q (I - 2 v v^T) */
            double qv = 0.0;
            for (int j = 0; j < n; j++) {
                qv += Q[i * n + j] * Etmp[j];
            }
            for (int j = 0; j < n; j++) {
                Q[i * n + j] -= 2.0 * qv * Etmp[j];
            }
        }
    }
}

/* EA = EA0 = Q diag(d) Q^T */
static void build_sym(int n, const double *d)
{
    random_orthogonal(n, n < 6 ? n : 6, EQ);
    for (int i = 0; i < n; i++) {
        for (int j = 0; j <= i; j++) {
            double s = 0.0;
            for (int k = 0; k < n; k++) {
                s += EQ[i * n + k] * d[k] * EQ[j * n + k];
            }
            EA0[i * n + j] = EA0[j * n + i] = s;
        }
    }
    memcpy(EA, EA0, sizeof(double) * (size_t)(n * n));
}

static void sort_desc(int n, double *d)
{
    for (int i = 1; i < n; i++) {
        double v = d[i];
        int j = i - 1;
        while (j >= 0 && d[j] < v) {
            d[j + 1] = d[j];
            j--;
        }
        d[j + 1] = v;
    }
}

static double frob(int n, const double *A)
{
    double s = 0.0;
    for (int i = 0; i < n * n; i++) {
        s += A[i] * A[i];
    }
    return sqrt(s);
}

/* ||A V - V diag(w)||_F / ||A||_F and ||V^T V - I||_F */
static void eig_errors(int n, double *res, double *orth)
{
    double r2 = 0.0, o2 = 0.0;
    for (int i = 0; i < n; i++) {
        for (int k = 0; k < n; k++) {
            double av = 0.0, vv = 0.0;
            for (int j = 0; j < n; j++) {
                av += EA0[i * n + j] * EV[j * n + k];
                vv += EV[j * n + i] * EV[j * n + k];
            }
            av -= EV[i * n + k] * Ew[k];
            vv -= i == k ? 1.0 : 0.0;
            r2 += av * av;
            o2 += vv * vv;
        }
    }
    double an = frob(n, EA0);
    *res = an > 0.0 ? sqrt(r2) / an : sqrt(r2);
    *orth = sqrt(o2);
}

static void check_eig(int n, const double *d)
{
    build_sym(n, d);
    assert_int_equal(rl_sym_eig(n, EA, Ew, EV, Ework), 0);
    double res = 0.0, orth = 0.0;
    eig_errors(n, &res, &orth);
    print_message("n = %d: ||AV - VW||/||A|| = %.2e, ||V^T V - I|| = %.2e\n", n, res, orth);
    assert_true(res < 1e-12);
    assert_true(orth < 1e-12);
    double dmax = 0.0;
    memcpy(Ed, d, sizeof(double) * (size_t)n);
    sort_desc(n, Ed);
    for (int k = 0; k < n; k++) {
        dmax = fmax(dmax, fabs(Ed[k]));
    }
    for (int k = 0; k < n; k++) {
        if (k > 0) {
            assert_true(Ew[k] <= Ew[k - 1]);
        }
        assert_double_near(Ew[k], Ed[k], 1e-12 * dmax);
    }
}

static void test_eig_small(void **state)
{
    (void)state;
    rng_seed(11);
    const double d1[1] = {3.5};
    check_eig(1, d1);
    const double d2[2] = {1e-14, -2.0};
    check_eig(2, d2);
    const double d2r[2] = {0.75, 0.75}; /* repeated: any basis */
    check_eig(2, d2r);
    const double d3[3] = {1.0, -3.0, 1.0}; /* one reflector only */
    check_eig(3, d3);
    const double d7[7] = {2.0, -1.0, 2.0, 1e-13, 0.0, 2.0, -1.0};
    check_eig(7, d7);
}

/* Random spectrum in [-1, 1] with a 10-fold eigenvalue, tiny ones and 0. */
static void check_eig_random(int n, uint64_t seed)
{
    rng_seed(seed);
    double d[NMAX];
    for (int k = 0; k < n; k++) {
        d[k] = rng_sym();
    }
    for (int k = 0; k < 10; k++) {
        d[3 * k + 1] = 0.5;
    }
    for (int k = 0; k < 5; k++) {
        d[3 * k + 2] = 1e-14 * k;
    }
    d[n - 1] = -1e-15;
    check_eig(n, d);
}

static void test_eig_60(void **state)
{
    (void)state;
    check_eig_random(60, 60);
}

static void test_eig_300(void **state)
{
    (void)state;
    check_eig_random(NMAX, 300);
}

static void test_eig_special(void **state)
{
    (void)state;
    int n = 5;
    memset(EA, 0, sizeof(double) * 25);
    assert_int_equal(rl_sym_eig(n, EA, Ew, EV, Ework), 0);
    memset(EA0, 0, sizeof(double) * 25);
    double res = 1.0, orth = 1.0;
    eig_errors(n, &res, &orth);
    assert_true(res < 1e-15 && orth < 1e-15);
    for (int k = 0; k < n; k++) {
        assert_true(Ew[k] == 0.0);
    }
    /* a diagonal matrix of huge entries: the scaling keeps it finite */
    for (int i = 0; i < n; i++) {
        EA[i * n + i] = 1e300 * (double)(i - 2);
        EA0[i * n + i] = EA[i * n + i];
    }
    assert_int_equal(rl_sym_eig(n, EA, Ew, EV, Ework), 0);
    for (int k = 0; k < n; k++) {
        assert_double_near(Ew[k], 1e300 * (double)(2 - k), 1e286);
    }
    assert_int_equal(rl_sym_eig(0, EA, Ew, EV, Ework), -2);
    assert_int_equal(rl_sym_eig(n, EA, Ew, EA, Ework), -2);
    assert_int_equal(rl_sym_eig(n, EA, Ew, EV, NULL), -2);
}

/* ---- NNLS --------------------------------------------------------------- */
#define MMAX 2000
#define NNMAX 120
static double NA[MMAX * NNMAX], Nb[MMAX], Nx[NNMAX], Nxs[NNMAX], Nw[NNMAX], Nr[MMAX];
static double Nwork[RL_NNLS_WORK(MMAX, NNMAX)];
static int Niwork[RL_NNLS_IWORK(NNMAX)];

static void fill_random(int len, double *a, double lo, double hi)
{
    for (int i = 0; i < len; i++) {
        a[i] = lo + (hi - lo) * rng_unit();
    }
}

/* Nr = b - A x, Nw = A^T Nr; returns ||Nr|| */
static double kkt_vectors(int m, int n, const double *x)
{
    for (int i = 0; i < m; i++) {
        Nr[i] = Nb[i];
    }
    for (int j = 0; j < n; j++) {
        for (int i = 0; i < m; i++) {
            Nr[i] -= NA[j * m + i] * x[j];
        }
    }
    double rr = 0.0;
    for (int i = 0; i < m; i++) {
        rr += Nr[i] * Nr[i];
    }
    for (int j = 0; j < n; j++) {
        double s = 0.0;
        for (int i = 0; i < m; i++) {
            s += NA[j * m + i] * Nr[i];
        }
        Nw[j] = s;
    }
    return sqrt(rr);
}

static double atb_inf(int m, int n)
{
    double mx = 0.0;
    for (int j = 0; j < n; j++) {
        double s = 0.0;
        for (int i = 0; i < m; i++) {
            s += NA[j * m + i] * Nb[i];
        }
        mx = fmax(mx, fabs(s));
    }
    return mx;
}

/* The KKT conditions at x: x >= 0, w_j <= tol where x_j = 0, |w_j| <= tol
 * where x_j > 0; the return value counts the positive entries. */
static void check_kkt(int m, int n, int ret, double tol)
{
    (void)kkt_vectors(m, n, Nx);
    int pos = 0;
    for (int j = 0; j < n; j++) {
        assert_true(Nx[j] >= 0.0);
        if (Nx[j] > 0.0) {
            pos++;
            assert_true(fabs(Nw[j]) <= tol);
        } else {
            assert_true(Nw[j] <= tol);
        }
    }
    assert_int_equal(ret, pos);
}

static void test_nnls_exact(void **state)
{
    (void)state;
    rng_seed(1);
    int m = 40, n = 12;
    fill_random(m * n, NA, -1.0, 1.0);
    for (int j = 0; j < n; j++) {
        Nxs[j] = j % 2 ? 0.0 : 0.5 + rng_unit();
    }
    memset(Nb, 0, sizeof(Nb));
    for (int j = 0; j < n; j++) {
        for (int i = 0; i < m; i++) {
            Nb[i] += NA[j * m + i] * Nxs[j];
        }
    }
    double tol = 1e-10 * atb_inf(m, n);
    int ret = rl_nnls(m, n, NA, Nb, Nx, 0.0, tol, 100, Nwork, Niwork);
    assert_int_equal(ret, n / 2);
    for (int j = 0; j < n; j++) {
        assert_double_near(Nx[j], Nxs[j], 1e-12);
    }
    check_kkt(m, n, ret, tol);
}

/* Least squares on the columns of mask by the normal equations (rl_lu):
 * returns 1 and xs if the solution is nonnegative, 0 otherwise. */
static int subset_ls(int m, int n, unsigned mask, double *xs)
{
    double G[100], g[10];
    int cols[10], piv[10], k = 0;
    for (int j = 0; j < n; j++) {
        xs[j] = 0.0;
        if (mask & (1u << j)) {
            cols[k++] = j;
        }
    }
    for (int p = 0; p < k; p++) {
        g[p] = 0.0;
        for (int i = 0; i < m; i++) {
            g[p] += NA[cols[p] * m + i] * Nb[i];
        }
        for (int q = 0; q < k; q++) {
            double s = 0.0;
            for (int i = 0; i < m; i++) {
                s += NA[cols[p] * m + i] * NA[cols[q] * m + i];
            }
            G[p * k + q] = s;
        }
    }
    if (k > 0) {
        assert_int_equal(rl_lu(k, G, piv), 0);
        rl_lu_solve(k, G, piv, g);
    }
    for (int p = 0; p < k; p++) {
        if (g[p] < 0.0) {
            return 0;
        }
        xs[cols[p]] = g[p];
    }
    return 1;
}

static void test_nnls_negative_unconstrained(void **state)
{
    (void)state;
    rng_seed(2);
    int m = 30, n = 10;
    fill_random(m * n, NA, -1.0, 1.0);
    fill_random(m, Nb, -1.0, 1.0);
    double xu[10];
    int all_pos = subset_ls(m, n, (1u << n) - 1u, xu);
    assert_int_equal(all_pos, 0); /* the unconstrained solution has x_j < 0 */
    double tol = 1e-10 * atb_inf(m, n);
    int ret = rl_nnls(m, n, NA, Nb, Nx, 0.0, tol, 100, Nwork, Niwork);
    assert_true(ret > 0 && ret < n);
    check_kkt(m, n, ret, tol);
    /* brute force: the best residual over every feasible passive set */
    double best = HUGE_VAL, xb[10];
    for (unsigned mask = 0; mask < (1u << n); mask++) {
        if (subset_ls(m, n, mask, xu)) {
            double rn = kkt_vectors(m, n, xu);
            if (rn < best) {
                best = rn;
                memcpy(xb, xu, sizeof(xb));
            }
        }
    }
    double rn = kkt_vectors(m, n, Nx);
    print_message("nnls residual %.15g, brute force %.15g, %d positive\n", rn, best, ret);
    assert_double_near(rn, best, 1e-12);
    for (int j = 0; j < n; j++) {
        assert_double_near(Nx[j], xb[j], 1e-10);
    }
}

/* ECSW-like: nonnegative A, b = A 1.  The early stop gives a sparse x
 * within rel_tol; the full solve recovers x = 1. */
static void test_nnls_rel_tol(void **state)
{
    (void)state;
    rng_seed(3);
    int m = 200, n = 120;
    fill_random(m * n, NA, 0.0, 1.0);
    memset(Nb, 0, sizeof(Nb));
    for (int j = 0; j < n; j++) {
        for (int i = 0; i < m; i++) {
            Nb[i] += NA[j * m + i];
        }
    }
    double bn = 0.0;
    for (int i = 0; i < m; i++) {
        bn += Nb[i] * Nb[i];
    }
    bn = sqrt(bn);
    double tol = 1e-10 * atb_inf(m, n);
    int ret = rl_nnls(m, n, NA, Nb, Nx, 0.05, tol, 500, Nwork, Niwork);
    double rn = kkt_vectors(m, n, Nx);
    print_message("rel_tol 0.05: %d of %d positive, ||Ax-b||/||b|| = %.4f\n", ret, n, rn / bn);
    assert_true(ret > 0 && ret < n / 2);
    assert_true(rn <= 0.05 * bn);
    int pos = 0;
    for (int j = 0; j < n; j++) {
        assert_true(Nx[j] >= 0.0);
        pos += Nx[j] > 0.0;
    }
    assert_int_equal(ret, pos);
    ret = rl_nnls(m, n, NA, Nb, Nx, 0.0, tol, 500, Nwork, Niwork);
    assert_int_equal(ret, n);
    for (int j = 0; j < n; j++) {
        assert_double_near(Nx[j], 1.0, 1e-10);
    }
    /* too few outer iterations */
    assert_int_equal(rl_nnls(m, n, NA, Nb, Nx, 0.0, tol, 3, Nwork, Niwork), -1);
}

static void test_nnls_tall(void **state)
{
    (void)state;
    rng_seed(4);
    int m = MMAX, n = 100;
    fill_random(m * n, NA, -1.0, 1.0);
    for (int j = 0; j < n; j++) {
        Nxs[j] = j % 2 ? 0.0 : rng_unit();
    }
    for (int i = 0; i < m; i++) {
        Nb[i] = 0.1 * rng_sym();
    }
    for (int j = 0; j < n; j++) {
        for (int i = 0; i < m; i++) {
            Nb[i] += NA[j * m + i] * Nxs[j];
        }
    }
    double tol = 1e-10 * atb_inf(m, n);
    int ret = rl_nnls(m, n, NA, Nb, Nx, 0.0, tol, 1000, Nwork, Niwork);
    print_message("2000 x 100: %d positive\n", ret);
    assert_true(ret > 0);
    check_kkt(m, n, ret, tol);
}

static void test_nnls_args(void **state)
{
    (void)state;
    assert_int_equal(rl_nnls(0, 3, NA, Nb, Nx, 0.0, 0.0, 10, Nwork, Niwork), -2);
    assert_int_equal(rl_nnls(3, 3, NULL, Nb, Nx, 0.0, 0.0, 10, Nwork, Niwork), -2);
    assert_int_equal(rl_nnls(3, 3, NA, Nb, Nx, -1.0, 0.0, 10, Nwork, Niwork), -2);
    assert_int_equal(rl_nnls(3, 3, NA, Nb, Nx, 0.0, NAN, 10, Nwork, Niwork), -2);
    assert_int_equal(rl_nnls(3, 3, NA, Nb, Nx, 0.0, 0.0, -1, Nwork, Niwork), -2);
    /* b = 0: x = 0 at once */
    memset(Nb, 0, sizeof(double) * 3);
    fill_random(9, NA, -1.0, 1.0);
    assert_int_equal(rl_nnls(3, 3, NA, Nb, Nx, 0.0, 0.0, 10, Nwork, Niwork), 0);
    for (int j = 0; j < 3; j++) {
        assert_true(Nx[j] == 0.0);
    }
}

/* ---- Gram-Schmidt ------------------------------------------------------- */
#define GM 50
#define GK 6

static double Q0[GM * GK], Q[GM * GK];

/* max |Q^T Q - I| over the first kept columns */
static double orth_err(int kept)
{
    double e = 0.0;
    for (int i = 0; i < kept; i++) {
        for (int j = 0; j < kept; j++) {
            double s = 0.0;
            for (int r = 0; r < GM; r++) {
                s += Q[r * GK + i] * Q[r * GK + j];
            }
            e = fmax(e, fabs(s - (i == j ? 1.0 : 0.0)));
        }
    }
    return e;
}

/* relative residual of column j of Q0 projected onto the kept columns */
static double span_err(int kept, int j)
{
    double c[GK] = {0}, r2 = 0.0, n2 = 0.0;
    for (int i = 0; i < kept; i++) {
        for (int r = 0; r < GM; r++) {
            c[i] += Q[r * GK + i] * Q0[r * GK + j];
        }
    }
    for (int r = 0; r < GM; r++) {
        double v = Q0[r * GK + j];
        n2 += v * v;
        for (int i = 0; i < kept; i++) {
            v -= c[i] * Q[r * GK + i];
        }
        r2 += v * v;
    }
    return n2 > 0.0 ? sqrt(r2 / n2) : sqrt(r2);
}

static void test_gs_drop(void **state)
{
    (void)state;
    rng_seed(5);
    fill_random(GM * GK, Q0, -1.0, 1.0);
    for (int r = 0; r < GM; r++) {
        Q0[r * GK + 3] = 2.0 * Q0[r * GK + 0] - Q0[r * GK + 1]; /* dependent */
        Q0[r * GK + 5] = 0.0;                                    /* zero */
    }
    memcpy(Q, Q0, sizeof(Q));
    int kept = rl_orthonormalize(GM, GK, Q, 1e-10);
    assert_int_equal(kept, 4);
    assert_true(orth_err(kept) < 1e-14);
    for (int j = 0; j < GK; j++) {
        assert_true(span_err(kept, j) < 1e-13);
    }
    for (int r = 0; r < GM; r++) {
        assert_true(Q[r * GK + 4] == 0.0 && Q[r * GK + 5] == 0.0);
    }
    assert_int_equal(rl_orthonormalize(0, GK, Q, 0.0), -2);
    assert_int_equal(rl_orthonormalize(GM, 0, Q, 0.0), 0);
}

/* A column 1e-9 away from the span of the others: one Gram-Schmidt pass
 * leaves it orthogonal only to ~1e-7; the second pass to round-off. */
static void test_gs_nearly_dependent(void **state)
{
    (void)state;
    rng_seed(6);
    fill_random(GM * GK, Q0, -1.0, 1.0);
    for (int r = 0; r < GM; r++) {
        Q0[r * GK + 2] = Q0[r * GK + 0] + Q0[r * GK + 1] + 1e-9 * rng_sym();
    }
    memcpy(Q, Q0, sizeof(Q));
    int kept = rl_orthonormalize(GM, GK, Q, 1e-12);
    assert_int_equal(kept, GK);
    print_message("nearly dependent column: max |Q^T Q - I| = %.2e\n", orth_err(kept));
    assert_true(orth_err(kept) < 1e-14);
    memcpy(Q, Q0, sizeof(Q));
    assert_int_equal(rl_orthonormalize(GM, GK, Q, 1e-6), GK - 1); /* dropped */
    assert_true(orth_err(GK - 1) < 1e-14);
}

/* ---- LU ------------------------------------------------------------------- */
static void test_lu_solve(void **state)
{
    (void)state;
    rng_seed(7);
    int n = 10, piv[10];
    double A[100], LU[100], xs[10], b[10];
    fill_random(100, A, -1.0, 1.0);
    fill_random(n, xs, -1.0, 1.0);
    for (int i = 0; i < n; i++) {
        b[i] = 0.0;
        for (int j = 0; j < n; j++) {
            b[i] += A[i * n + j] * xs[j];
        }
    }
    memcpy(LU, A, sizeof(A));
    assert_int_equal(rl_lu(n, LU, piv), 0);
    for (int k = 0; k < n; k++) { /* partial pivoting: |l_ik| <= 1 */
        for (int i = k + 1; i < n; i++) {
            assert_true(fabs(LU[i * n + k]) <= 1.0);
        }
    }
    rl_lu_solve(n, LU, piv, b);
    for (int i = 0; i < n; i++) {
        assert_double_near(b[i], xs[i], 1e-12);
    }
}

static void test_lu_singular(void **state)
{
    (void)state;
    int piv[3];
    double A2[4] = {1.0, 2.0, 2.0, 4.0}; /* rank 1 */
    assert_int_equal(rl_lu(2, A2, piv), 2);
    double A3[9] = {1.0, 0.0, 3.0, 2.0, 0.0, 1.0, 5.0, 0.0, 2.0}; /* zero column 1 */
    assert_int_equal(rl_lu(3, A3, piv), 2);
    double Z[4] = {0.0, 0.0, 0.0, 0.0};
    assert_int_equal(rl_lu(2, Z, piv), 1);
    assert_int_equal(rl_lu(0, Z, piv), -2);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_eig_small),
        cmocka_unit_test(test_eig_60),
        cmocka_unit_test(test_eig_300),
        cmocka_unit_test(test_eig_special),
        cmocka_unit_test(test_nnls_exact),
        cmocka_unit_test(test_nnls_negative_unconstrained),
        cmocka_unit_test(test_nnls_rel_tol),
        cmocka_unit_test(test_nnls_tall),
        cmocka_unit_test(test_nnls_args),
        cmocka_unit_test(test_gs_drop),
        cmocka_unit_test(test_gs_nearly_dependent),
        cmocka_unit_test(test_lu_solve),
        cmocka_unit_test(test_lu_singular),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
