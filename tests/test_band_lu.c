/*
 * test_band_lu.c - cm_gbtrf / cm_gbtrs against a dense LU with partial
 * pivoting written here (same pivot rule: first entry of largest
 * magnitude), on random band matrices, saddle-point matrices with zero
 * diagonal entries, singular matrices and bad arguments.
 */
#include <string.h>

#include "test_util.h"

#define NMAX 48
#define LDMAX (3 * NMAX) /* >= 2 kl + ku + 1 for kl, ku < NMAX */

/* ---- deterministic PRNG (xorshift64*) --------------------------------- */

static real_t rng_sym(void) { return (real_t)(2.0 * rng_unit() - 1.0); }

/* ---- one test problem: dense copy and band copy ------------------------ */
typedef struct {
    int n, kl, ku, ldab;
    real_t a[NMAX][NMAX]; /* dense A, row-major               */
    real_t ab[LDMAX * NMAX];
    int ipiv[NMAX];
} problem;

static problem P; /* static: too large for a comfortable stack frame */

static int in_band(const problem *q, int i, int j)
{
    return i - j <= q->kl && j - i <= q->ku;
}

/* Copy the dense A into band storage.  Everything that is not an element
 * of A (fill-in rows, corners) is set to NaN: gbtrf must zero the fill-in
 * rows itself and never read the corners. */
static void to_band(problem *q)
{
    for (int k = 0; k < q->ldab * q->n; k++) {
        q->ab[k] = (real_t)NAN;
    }
    for (int j = 0; j < q->n; j++) {
        for (int i = 0; i < q->n; i++) {
            if (in_band(q, i, j)) {
                CM_GB_AT(q->ab, q->ldab, q->kl, q->ku, i, j) = q->a[i][j];
            }
        }
    }
}

static void setup_sizes(problem *q, int n, int kl, int ku)
{
    memset(q, 0, sizeof *q);
    q->n = n;
    q->kl = kl;
    q->ku = ku;
    q->ldab = CM_GB_LDAB(kl, ku);
}

static void random_band(problem *q, int n, int kl, int ku)
{
    setup_sizes(q, n, kl, ku);
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++) {
            q->a[i][j] = in_band(q, i, j) ? rng_sym() : CM_R(0.0);
        }
    }
}

/* ---- dense reference: LU with partial pivoting, LAPACK-style ipiv ------ */
typedef struct {
    real_t lu[NMAX][NMAX];
    int piv[NMAX];
    int info;
} dense_lu;

static dense_lu D;

static void dense_swap_rows(dense_lu *d, int n, int r1, int r2)
{
    for (int c = 0; c < n; c++) {
        real_t t = d->lu[r1][c];
        d->lu[r1][c] = d->lu[r2][c];
        d->lu[r2][c] = t;
    }
}

/* The pivot threshold of the factorisations under test: 1 is partial
 * pivoting (cm_gbtrf), below 1 threshold pivoting (cm_gbtrf_tau). */
static double g_tau = 1.0;

static void dense_factor(const problem *q, dense_lu *d)
{
    const int n = q->n;
    memcpy(d->lu, q->a, sizeof d->lu);
    d->info = 0;
    for (int j = 0; j < n; j++) {
        int p = j;
        for (int i = j + 1; i < n; i++) {
            if (fabs((double)d->lu[i][j]) > fabs((double)d->lu[p][j])) {
                p = i;
            }
        }
        if (fabs((double)d->lu[j][j]) >=
            (double)(real_t)g_tau * fabs((double)d->lu[p][j])) {
            p = j; /* the diagonal is within the threshold */
        }
        d->piv[j] = p;
        if (d->lu[p][j] == CM_R(0.0)) {
            if (d->info == 0) {
                d->info = j + 1;
            }
            continue;
        }
        dense_swap_rows(d, n, j, p);
        for (int i = j + 1; i < n; i++) {
            real_t l = d->lu[i][j] / d->lu[j][j];
            d->lu[i][j] = l;
            for (int c = j + 1; c < n; c++) {
                d->lu[i][c] -= l * d->lu[j][c];
            }
        }
    }
}

/* Solve with the dense factors (L here has the later swaps applied). */
static void dense_solve(const dense_lu *d, int n, real_t *b)
{
    for (int j = 0; j < n; j++) {
        real_t t = b[j];
        b[j] = b[d->piv[j]];
        b[d->piv[j]] = t;
    }
    for (int i = 0; i < n; i++) {
        for (int c = 0; c < i; c++) {
            b[i] -= d->lu[i][c] * b[c];
        }
    }
    for (int i = n - 1; i >= 0; i--) {
        for (int c = i + 1; c < n; c++) {
            b[i] -= d->lu[i][c] * b[c];
        }
        b[i] /= d->lu[i][i];
    }
}

/* ---- norms ------------------------------------------------------------- */
static double norm_inf_mat(const problem *q)
{
    double m = 0.0;
    for (int i = 0; i < q->n; i++) {
        double s = 0.0;
        for (int j = 0; j < q->n; j++) {
            s += fabs((double)q->a[i][j]);
        }
        m = s > m ? s : m;
    }
    return m;
}

static double norm_inf_vec(const real_t *x, int n)
{
    double m = 0.0;
    for (int i = 0; i < n; i++) {
        m = fabs((double)x[i]) > m ? fabs((double)x[i]) : m;
    }
    return m;
}

/* ||A x - b||_inf / (||A||_inf ||x||_inf), accumulated in double. */
static double rel_residual(const problem *q, const real_t *x, const real_t *b)
{
    double r = 0.0;
    for (int i = 0; i < q->n; i++) {
        double s = -(double)b[i];
        for (int j = 0; j < q->n; j++) {
            s += (double)q->a[i][j] * (double)x[j];
        }
        r = fabs(s) > r ? fabs(s) : r;
    }
    return r / (norm_inf_mat(q) * norm_inf_vec(x, q->n));
}

static void random_vec(real_t *b, int n)
{
    for (int i = 0; i < n; i++) {
        b[i] = rng_sym();
    }
}

/* ---- the core check: band factors == dense factors, small residual ----- */
static int pivots_used;     /* interchanges seen over all checks */
static double max_residual; /* largest relative residual seen     */

static void check_u_matches_dense(const problem *q, const dense_lu *d)
{
    const int kv = q->kl + q->ku;
    const double scale = norm_inf_mat(q);
    for (int j = 0; j < q->n; j++) {
        for (int i = 0; i <= j; i++) {
            if (j - i > kv) {
                /* U has upper bandwidth kl + ku: exact zero in dense */
                assert_true(d->lu[i][j] == CM_R(0.0));
                continue;
            }
            assert_rel_near(CM_GB_AT(q->ab, q->ldab, q->kl, q->ku, i, j),
                            d->lu[i][j], TOL(1e-12, 1e-4), scale);
        }
    }
}

static void check_against_dense(problem *q)
{
    real_t b[NMAX] = {0}, x[NMAX], xd[NMAX];
    dense_factor(q, &D);
    assert_int_equal(D.info, 0); /* the test matrix must be regular */
    to_band(q);
    assert_int_equal(g_tau == 1.0 ? cm_gbtrf(q->n, q->kl, q->ku, q->ab,
                                             q->ldab, q->ipiv)
                                    : cm_gbtrf_tau(q->n, q->kl, q->ku, q->ab,
                                                   q->ldab, q->ipiv,
                                                   (real_t)g_tau),
                     0);
    for (int j = 0; j < q->n; j++) {
        assert_int_equal(q->ipiv[j], D.piv[j]);
        pivots_used += q->ipiv[j] != j;
    }
    check_u_matches_dense(q, &D);
    random_vec(b, q->n);
    memcpy(x, b, sizeof x);
    memcpy(xd, b, sizeof xd);
    assert_int_equal(cm_gbtrs(q->n, q->kl, q->ku, q->ab, q->ldab, q->ipiv, x),
                     CM_OK);
    dense_solve(&D, q->n, xd);
    double res = rel_residual(q, x, b);
    max_residual = res > max_residual ? res : max_residual;
    assert_true(res <= TOL(1e-12, 1e-5));
    for (int i = 0; i < q->n; i++) {
        assert_rel_near(x[i], xd[i], TOL(1e-9, 1e-3), norm_inf_vec(xd, q->n));
    }
}

/* ---- tests ----------------------------------------------------------- */
/* Four random bands of each (n, kl, ku) of cfg from seed, each checked
 * against the dense reference; the counters restart. */
static void random_bands(unsigned seed, const int (*cfg)[3], size_t ncfg)
{
    rng_seed(seed);
    pivots_used = 0;
    max_residual = 0.0;
    for (size_t c = 0; c < ncfg; c++) {
        for (int rep = 0; rep < 4; rep++) {
            random_band(&P, cfg[c][0], cfg[c][1], cfg[c][2]);
            check_against_dense(&P);
        }
    }
}

static void test_random_band(void **state)
{
    (void)state;
    static const int cfg[][3] = {
        {1, 0, 0},  {1, 2, 3},  {2, 1, 1},  {5, 0, 0},   {10, 0, 3},
        {10, 3, 0}, {20, 2, 5}, {20, 5, 2}, {40, 1, 1},  {30, 4, 4},
        {7, 6, 6},  {9, 12, 1}, {25, 1, 7}, {48, 3, 2},  {33, 7, 3}};
    random_bands(12345u, cfg, sizeof cfg / sizeof cfg[0]);
    assert_true(pivots_used > 100); /* partial pivoting really exercised */
    print_message("random band: %d interchanges, max residual %.3g\n",
                  pivots_used, max_residual);
}

/* Interleaved Stokes-like system: unknown 2k is a "velocity", 2k+1 a
 * "pressure" with a zero diagonal entry; K tridiagonal in the velocities,
 * B couples pressure k to velocities k, k+1.  kl = ku = 2. */
static void set_sym(problem *q, int i, int j, real_t v)
{
    q->a[i][j] = v;
    q->a[j][i] = v;
}

static void saddle_point(problem *q, int m)
{
    setup_sizes(q, 2 * m, 2, 2);
    for (int k = 0; k < m; k++) {
        const int v = 2 * k;
        q->a[v][v] = CM_R(4.0) + rng_sym();
        set_sym(q, v + 1, v, CM_R(1.0) + CM_R(0.5) * rng_sym());
    }
    for (int k = 0; k + 1 < m; k++) {
        const int v = 2 * k;
        set_sym(q, v, v + 2, CM_R(-1.0) + CM_R(0.2) * rng_sym());
        set_sym(q, v + 1, v + 2, CM_R(-1.0) + CM_R(0.5) * rng_sym());
    }
}

static void test_saddle_point(void **state)
{
    (void)state;
    rng_seed(777u);
    pivots_used = 0;
    max_residual = 0.0;
    for (int m = 1; m <= 24; m++) {
        saddle_point(&P, m);
        for (int k = 0; k < m; k++) {
            assert_true(P.a[2 * k + 1][2 * k + 1] == CM_R(0.0));
        }
        check_against_dense(&P);
    }
    assert_true(pivots_used > 0);
    print_message("saddle point: %d interchanges, max residual %.3g\n",
                  pivots_used, max_residual);
}

/* Threshold pivoting (cm_gbtrf_tau): the random bands and saddle points
 * above against the dense reference with the same rule (pivots, U and the
 * solution), with fewer interchanges the lower tau, and tau outside
 * (0, 1] refused. */
static int threshold_run(double tau)
{
    static const int cfg[][3] = {{20, 2, 5}, {20, 5, 2}, {30, 4, 4},
                                 {33, 7, 3}, {48, 3, 2}, {9, 12, 1}};
    g_tau = tau;
    random_bands(99u, cfg, sizeof cfg / sizeof cfg[0]);
    for (int m = 2; m <= 24; m += 2) {
        saddle_point(&P, m);
        check_against_dense(&P);
    }
    print_message("tau %g: %d interchanges, max residual %.3g\n", tau,
                  pivots_used, max_residual);
    g_tau = 1.0;
    return pivots_used;
}

static void test_threshold_pivoting(void **state)
{
    (void)state;
    const int full = threshold_run(1.0);
    const int t1 = threshold_run(0.1);
    const int t2 = threshold_run(0.01);
    assert_true(full > 0 && t1 < full && t2 <= t1);
    real_t ab[16];
    int ipiv[4];
    assert_int_equal(cm_gbtrf_tau(4, 1, 1, ab, 4, ipiv, CM_R(0.0)),
                     CM_ERR_ARG);
    assert_int_equal(cm_gbtrf_tau(4, 1, 1, ab, 4, ipiv, CM_R(1.5)),
                     CM_ERR_ARG);
    assert_int_equal(cm_gbtrf_tau(4, 1, 1, ab, 4, ipiv, (real_t)NAN),
                     CM_ERR_ARG);
}

/* Zero diagonal everywhere (kl = 1, ku = 2, even n): pivoting from the
 * first column on. */
static void test_zero_diagonal(void **state)
{
    (void)state;
    rng_seed(4242u);
    for (int n = 2; n <= 40; n += 2) {
        random_band(&P, n, 1, 2);
        for (int i = 0; i < n; i++) {
            P.a[i][i] = CM_R(0.0);
        }
        check_against_dense(&P);
        assert_int_equal(P.ipiv[0], 1);
    }
}

/* [[0 1],[1 0]] x = b by hand: x = (b1, b0), one interchange. */
static void test_permutation_by_hand(void **state)
{
    (void)state;
    real_t ab[CM_GB_LDAB(1, 1) * 2];
    int ipiv[2];
    real_t b[2] = {CM_R(3.0), CM_R(-5.0)};
    memset(ab, 0, sizeof ab);
    CM_GB_AT(ab, 4, 1, 1, 0, 1) = CM_R(1.0);
    CM_GB_AT(ab, 4, 1, 1, 1, 0) = CM_R(1.0);
    assert_int_equal(cm_gbtrf(2, 1, 1, ab, 4, ipiv), 0);
    assert_int_equal(ipiv[0], 1);
    assert_int_equal(cm_gbtrs(2, 1, 1, ab, 4, ipiv, b), CM_OK);
    assert_double_near(b[0], -5.0, 0.0);
    assert_double_near(b[1], 3.0, 0.0);
}

static void test_factor_reuse(void **state)
{
    (void)state;
    real_t b1[NMAX] = {0}, b2[NMAX] = {0};
    real_t x1[NMAX], x2[NMAX], x1again[NMAX];
    rng_seed(99u);
    random_band(&P, 30, 3, 2);
    to_band(&P);
    assert_int_equal(cm_gbtrf(P.n, P.kl, P.ku, P.ab, P.ldab, P.ipiv), 0);
    random_vec(b1, P.n);
    random_vec(b2, P.n);
    memcpy(x1, b1, sizeof x1);
    memcpy(x2, b2, sizeof x2);
    memcpy(x1again, b1, sizeof x1again);
    assert_int_equal(cm_gbtrs(P.n, P.kl, P.ku, P.ab, P.ldab, P.ipiv, x1), 0);
    assert_int_equal(cm_gbtrs(P.n, P.kl, P.ku, P.ab, P.ldab, P.ipiv, x2), 0);
    assert_int_equal(
        cm_gbtrs(P.n, P.kl, P.ku, P.ab, P.ldab, P.ipiv, x1again), 0);
    assert_true(rel_residual(&P, x1, b1) <= TOL(1e-12, 1e-5));
    assert_true(rel_residual(&P, x2, b2) <= TOL(1e-12, 1e-5));
    for (int i = 0; i < P.n; i++) {
        assert_true(x1again[i] == x1[i]); /* factors untouched by a solve */
    }
}

/* Factor a singular matrix; check info against the expected index and the
 * dense reference, a zero U(info,info), and the solve refusing. */
static void check_singular(problem *q, int expect)
{
    real_t b[NMAX] = {0}, b0[NMAX];
    dense_factor(q, &D);
    to_band(q);
    int info = cm_gbtrf(q->n, q->kl, q->ku, q->ab, q->ldab, q->ipiv);
    assert_int_equal(info, expect);
    assert_int_equal(info, D.info);
    assert_true(CM_GB_AT(q->ab, q->ldab, q->kl, q->ku, info - 1, info - 1) ==
                CM_R(0.0));
    for (int j = 0; j < q->n; j++) {
        assert_int_equal(q->ipiv[j], D.piv[j]); /* factorisation completed */
    }
    random_vec(b, q->n);
    memcpy(b0, b, sizeof b0);
    assert_int_equal(cm_gbtrs(q->n, q->kl, q->ku, q->ab, q->ldab, q->ipiv, b),
                     CM_ERR_SINGULAR);
    assert_memory_equal(b, b0, sizeof b); /* b untouched on error */
}

static void test_singular_zero_column(void **state)
{
    (void)state;
    static const int cfg[][4] = {/* n, kl, ku, zero column */
                                 {6, 1, 1, 2}, {10, 2, 3, 0}, {10, 3, 0, 9},
                                 {15, 0, 2, 7}, {1, 0, 0, 0},  {20, 4, 4, 11}};
    rng_seed(31u);
    for (size_t c = 0; c < sizeof cfg / sizeof cfg[0]; c++) {
        random_band(&P, cfg[c][0], cfg[c][1], cfg[c][2]);
        for (int i = 0; i < P.n; i++) {
            P.a[i][cfg[c][3]] = CM_R(0.0);
        }
        check_singular(&P, cfg[c][3] + 1);
    }
}

/* Rows r and r+1 equal (on the columns both rows may use).  The pivot row
 * of the pair eliminates the other exactly (multiplier 1), leaving a zero
 * row that partial pivoting pushes to the end: U(n,n) = 0, info = n. */
static void test_singular_equal_rows(void **state)
{
    (void)state;
    static const int cfg[][4] = {/* n, kl, ku, r */
                                 {3, 1, 1, 0}, {8, 1, 1, 3}, {12, 2, 3, 5},
                                 {10, 3, 1, 0}, {16, 2, 2, 14}, {2, 1, 1, 0}};
    rng_seed(2718u);
    for (size_t c = 0; c < sizeof cfg / sizeof cfg[0]; c++) {
        const int r = cfg[c][3];
        random_band(&P, cfg[c][0], cfg[c][1], cfg[c][2]);
        for (int j = 0; j < P.n; j++) {
            int both = in_band(&P, r, j) && in_band(&P, r + 1, j);
            P.a[r][j] = both ? P.a[r + 1][j] : CM_R(0.0);
            P.a[r + 1][j] = P.a[r][j];
        }
        check_singular(&P, P.n);
    }
}

/* A zero pivot that appears only during elimination, by hand:
 * A = [[1 1 0],[1 1 0],[0 0 1]] (kl = ku = 1).  Step 1 pivots on row 1
 * (tie, first row), multiplier 1 clears row 2; column 2 then has zeros in
 * rows 2 and 3, so U(2,2) = 0 and info = 2; step 3 still gives U(3,3) = 1.
 */
static void test_singular_by_hand(void **state)
{
    (void)state;
    setup_sizes(&P, 3, 1, 1);
    P.a[0][0] = P.a[0][1] = P.a[1][0] = P.a[1][1] = CM_R(1.0);
    P.a[2][2] = CM_R(1.0);
    to_band(&P);
    assert_int_equal(cm_gbtrf(3, 1, 1, P.ab, P.ldab, P.ipiv), 2);
    /* the factorisation went on: U(3,3) = 1 */
    assert_double_near(CM_GB_AT(P.ab, P.ldab, 1, 1, 2, 2), 1.0, 0.0);
}

static void test_bad_args(void **state)
{
    (void)state;
    real_t ab[16] = {0};
    int ipiv[4] = {0, 1, 2, 3};
    real_t b[4] = {0};
    assert_int_equal(cm_gbtrf(-1, 1, 1, ab, 4, ipiv), CM_ERR_ARG);
    assert_int_equal(cm_gbtrf(4, -1, 1, ab, 4, ipiv), CM_ERR_ARG);
    assert_int_equal(cm_gbtrf(4, 1, -1, ab, 4, ipiv), CM_ERR_ARG);
    assert_int_equal(cm_gbtrf(4, 1, 1, ab, 3, ipiv), CM_ERR_ARG);
    assert_int_equal(cm_gbtrf(4, 1, 1, NULL, 4, ipiv), CM_ERR_ARG);
    assert_int_equal(cm_gbtrf(4, 1, 1, ab, 4, NULL), CM_ERR_ARG);
    assert_int_equal(cm_gbtrf(0, 1, 1, ab, 4, ipiv), 0); /* empty: fine */
    assert_int_equal(cm_gbtrs(-1, 1, 1, ab, 4, ipiv, b), CM_ERR_ARG);
    assert_int_equal(cm_gbtrs(4, -1, 1, ab, 4, ipiv, b), CM_ERR_ARG);
    assert_int_equal(cm_gbtrs(4, 1, -1, ab, 4, ipiv, b), CM_ERR_ARG);
    assert_int_equal(cm_gbtrs(4, 1, 1, ab, 3, ipiv, b), CM_ERR_ARG);
    assert_int_equal(cm_gbtrs(4, 1, 1, NULL, 4, ipiv, b), CM_ERR_ARG);
    assert_int_equal(cm_gbtrs(4, 1, 1, ab, 4, NULL, b), CM_ERR_ARG);
    assert_int_equal(cm_gbtrs(4, 1, 1, ab, 4, ipiv, NULL), CM_ERR_ARG);
    ipiv[1] = 3; /* beyond j + kl: not from cm_gbtrf */
    assert_int_equal(cm_gbtrs(4, 1, 1, ab, 4, ipiv, b), CM_ERR_ARG);
    ipiv[1] = 0; /* before j */
    assert_int_equal(cm_gbtrs(4, 1, 1, ab, 4, ipiv, b), CM_ERR_ARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_random_band),
        cmocka_unit_test(test_saddle_point),
        cmocka_unit_test(test_threshold_pivoting),
        cmocka_unit_test(test_zero_diagonal),
        cmocka_unit_test(test_permutation_by_hand),
        cmocka_unit_test(test_factor_reuse),
        cmocka_unit_test(test_singular_zero_column),
        cmocka_unit_test(test_singular_equal_rows),
        cmocka_unit_test(test_singular_by_hand),
        cmocka_unit_test(test_bad_args),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
