/*
 * grading.c - feed gradings, sieve series, P-values and the breakage
 * function (docs/grading.md).  Pure functions: no model state.
 *
 * A grading has K classes between the sieves d_0 < ... < d_K; class k
 * holds the mass fraction w_k of the sizes in (d_k, d_{k+1}], spread
 * log-uniformly over the class, so the cumulative curve is piecewise
 * linear in log d between the sieves, which is what sieve practice's
 * log-linear interpolation assumes.
 */
#include "lib_int.h"

#include <stddef.h>

static int perr(int id) { return CM_ERR_PARAM_BASE - id; }

static int sieves_ok(const cm_grading *g)
{
    for (int k = 0; k <= g->K; k++) {
        if (!cm_param_in_range(CM_PAR_FEED_SIEVE, g->sieve[k]) ||
            (k > 0 && !(g->sieve[k] > g->sieve[k - 1]))) {
            return 0;
        }
    }
    return 1;
}

static int fracs_ok(const cm_grading *g)
{
    real_t sum = CM_R(0.0);
    for (int k = 0; k < g->K; k++) {
        if (!cm_param_in_range(CM_PAR_FEED_FRAC, g->frac[k])) {
            return 0;
        }
        sum += g->frac[k];
    }
    return CM_FABS(sum - CM_R(1.0)) <= CM_GRADING_SUM_TOL;
}

int cm_grading_check(const cm_grading *g)
{
    if (g == NULL) {
        return CM_ERR_ARG;
    }
    if (g->K < 0 || g->K > CM_GRADING_MAX_K) {
        return perr(CM_PAR_FEED_K);
    }
    if (g->K == 0) {
        return CM_OK;
    }
    if (!sieves_ok(g)) {
        return perr(CM_PAR_FEED_SIEVE);
    }
    return fracs_ok(g) ? CM_OK : perr(CM_PAR_FEED_FRAC);
}

/* Fractions from a cumulative curve P(d_k) (fractions, non-decreasing,
 * P(d_K) = 1 after the clip): class 0 takes everything below d_1, the
 * coarsest class everything above d_{K-1} (truncation to the series). */
static void fracs_from_cum(cm_grading *g, const real_t *cum)
{
    real_t lo = CM_R(0.0);
    for (int k = 0; k < g->K; k++) {
        real_t hi = k == g->K - 1 ? CM_R(1.0) : cum[k + 1];
        hi = cm__clip(hi, lo, CM_R(1.0));
        g->frac[k] = hi - lo;
        lo = hi;
    }
}

/* Cumulative fractions of a table: in [0, 1], non-decreasing, last 1. */
static int cum_ok(const real_t *cum, int n)
{
    for (int k = 0; k < n; k++) {
        if (!(cum[k] >= CM_R(0.0) && cum[k] <= CM_R(1.0)) ||
            (k > 0 && cum[k] < cum[k - 1])) {
            return 0;
        }
    }
    return cum[n - 1] == CM_R(1.0);
}

int cm_grading_from_table(cm_grading *g, int n, const real_t *sieve,
                          const real_t *passing_pct)
{
    real_t cum[CM_GRADING_MAX_K + 1];
    if (g == NULL || sieve == NULL || passing_pct == NULL) {
        return CM_ERR_ARG;
    }
    if (n < 2 || n > CM_GRADING_MAX_K + 1) {
        g->K = n < 2 ? -1 : CM_GRADING_MAX_K + 1;
        return perr(CM_PAR_FEED_K);
    }
    g->K = n - 1;
    for (int k = 0; k < n; k++) {
        g->sieve[k] = sieve[k];
        cum[k] = passing_pct[k] / CM_R(100.0);
    }
    if (!sieves_ok(g)) {
        return perr(CM_PAR_FEED_SIEVE);
    }
    if (!cum_ok(cum, n)) {
        g->frac[0] = CM_R(-1.0); /* refused as a fraction */
        return perr(CM_PAR_FEED_FRAC);
    }
    fracs_from_cum(g, cum);
    return cm_grading_check(g);
}

/* The series d_k = d_top ratio^(k - K), k = 0..K. */
static int series(cm_grading *g, int K, real_t d_top, real_t ratio)
{
    g->K = K;
    if (K < 1 || K > CM_GRADING_MAX_K) {
        g->K = K < 1 ? -1 : CM_GRADING_MAX_K + 1;
        return perr(CM_PAR_FEED_K);
    }
    if (!(ratio > CM_R(1.0) && ratio <= CM_R(16.0))) {
        return perr(CM_PAR_FEED_SIEVE);
    }
    g->sieve[K] = d_top;
    for (int k = K - 1; k >= 0; k--) {
        g->sieve[k] = g->sieve[k + 1] / ratio;
    }
    return CM_OK;
}

int cm_grading_rosin_rammler(cm_grading *g, int K, real_t d_top,
                             real_t ratio, real_t x63, real_t n_rr)
{
    real_t cum[CM_GRADING_MAX_K + 1];
    if (g == NULL) {
        return CM_ERR_ARG;
    }
    int rc = series(g, K, d_top, ratio);
    if (rc != CM_OK) {
        return rc;
    }
    if (!(x63 > CM_R(0.0) && x63 <= CM_R(1.0) && n_rr > CM_R(0.0) &&
          n_rr <= CM_R(100.0))) {
        g->frac[0] = CM_R(-1.0);
        return perr(CM_PAR_FEED_FRAC);
    }
    for (int k = 0; k <= K; k++) {
        /* Rosin-Rammler: P(d) = 1 - exp(-(d/x63)^n) */
        cum[k] = CM_R(1.0) - CM_EXP(-CM_POW(g->sieve[k] / x63, n_rr));
    }
    fracs_from_cum(g, cum);
    return cm_grading_check(g);
}

int cm_grading_ggs(cm_grading *g, int K, real_t d_top, real_t ratio,
                   real_t d_max, real_t m)
{
    real_t cum[CM_GRADING_MAX_K + 1];
    if (g == NULL) {
        return CM_ERR_ARG;
    }
    int rc = series(g, K, d_top, ratio);
    if (rc != CM_OK) {
        return rc;
    }
    if (!(d_max > CM_R(0.0) && d_max <= CM_R(1.0) && m > CM_R(0.0) &&
          m <= CM_R(100.0))) {
        g->frac[0] = CM_R(-1.0);
        return perr(CM_PAR_FEED_FRAC);
    }
    for (int k = 0; k <= K; k++) {
        /* Gates-Gaudin-Schuhmann: P(d) = (d/d_max)^m, d <= d_max */
        real_t r = g->sieve[k] / d_max;
        cum[k] = r >= CM_R(1.0) ? CM_R(1.0) : CM_POW(r, m);
    }
    fracs_from_cum(g, cum);
    return cm_grading_check(g);
}

real_t cm_grading_size(const cm_grading *g, int k)
{
    return CM_SQRT(g->sieve[k] * g->sieve[k + 1]);
}

real_t cm_grading_mean_size(const cm_grading *g)
{
    real_t sum = CM_R(0.0), s = CM_R(0.0);
    for (int k = 0; k < g->K; k++) {
        sum += g->frac[k];
    }
    for (int k = 0; k < g->K; k++) {
        s += (g->frac[k] / sum) * cm_grading_size(g, k);
    }
    return s;
}

void cm_grading_sieves(const cm_grading *g, real_t s[CM_GRADING_NSIEVE])
{
    const real_t top = g->K > 0 ? g->sieve[g->K] : CM_R(1.0);
    for (int i = 0; i < CM_GRADING_NSIEVE; i++) {
        /* the sqrt(2) series down from the top sieve */
        s[i] = top * CM_POW(CM_R(2.0), -CM_R(0.5) *
                                           (real_t)(CM_GRADING_NSIEVE - 1 - i));
    }
    s[CM_GRADING_NSIEVE - 1] = top;
}

/* Share of a class band whose log-centre is ln_c and log-width 1/inv_dl
 * that passes a sieve at ln_s: log-uniform in the band. */
real_t cm__band_passing(real_t ln_s, real_t ln_c, real_t inv_dl)
{
    return cm__clip((ln_s - ln_c) * inv_dl + CM_R(0.5), CM_R(0.0),
                    CM_R(1.0));
}

void cm_grading_feed_passing(const cm_grading *g, const real_t *s, int n,
                             real_t *pct)
{
    for (int i = 0; i < n; i++) {
        real_t ln_s = CM_LOG(s[i]), sum = CM_R(0.0);
        for (int k = 0; k < g->K; k++) {
            real_t dl = CM_LOG(g->sieve[k + 1] / g->sieve[k]);
            sum += g->frac[k] * cm__band_passing(
                                    ln_s, CM_LOG(cm_grading_size(g, k)),
                                    CM_R(1.0) / dl);
        }
        pct[i] = CM_R(100.0) * sum;
    }
}

real_t cm_grading_pvalue(const real_t *s, const real_t *pct, int n, real_t q)
{
    if (n < 1 || pct[0] >= q) {
        return n < 1 ? CM_R(0.0) : s[0];
    }
    for (int i = 1; i < n; i++) {
        if (pct[i] >= q) {
            real_t f = (q - pct[i - 1]) / (pct[i] - pct[i - 1]);
            /* log-linear: ln P = ln s_{i-1} + f ln(s_i / s_{i-1}) */
            return s[i - 1] * CM_EXP(f * CM_LOG(s[i] / s[i - 1]));
        }
    }
    return s[n - 1];
}

real_t cm_breakage_B(real_t xi, real_t t10)
{
    if (!(xi > CM_R(0.0))) {
        return CM_R(0.0);
    }
    if (xi >= CM_R(1.0)) {
        return CM_R(1.0);
    }
    /* t_n = (1/n)^gamma, gamma = -log10 t10: B(1/10) = t10 */
    return CM_POW(xi, -CM_LOG(t10) / CM_LOG(CM_R(10.0)));
}

void cm__breakage_matrix(const cm_grading *g, real_t t10,
                         real_t brk[CM_GRADING_MAX_K][CM_GRADING_MAX_K])
{
    for (int j = 0; j < g->K; j++) {
        real_t lj = cm_grading_size(g, j), sum = CM_R(0.0);
        for (int i = 0; i < g->K; i++) {
            brk[i][j] = CM_R(0.0);
        }
        /* progeny of class j into class i < j: B(d_{i+1}/l_j) - B(d_i/l_j),
         * everything below d_1 into the finest class */
        for (int i = 0; i < j; i++) {
            real_t lo = i == 0 ? CM_R(0.0)
                               : cm_breakage_B(g->sieve[i] / lj, t10);
            brk[i][j] = cm_breakage_B(g->sieve[i + 1] / lj, t10) - lo;
            sum += brk[i][j];
        }
        brk[j][j] = CM_R(1.0) - sum; /* what stays: columns sum to 1 */
    }
}
