/*
 * classes.c - the model's size classes (cm_model_params.feed.K > 0):
 * set-up from the feed, the tick's class step, the size the rheology
 * sees, and the product grading at the outlet (docs/grading.md).
 *
 * The rheology (eq. 16b) takes one size per point: the mass-weighted
 * mean lambda_bar = sum_k w_k lambda_k of the local classes (the
 * volume-fraction-weighted mean diameter of polydisperse mu(I) flows).
 * With one class it is lambda_1 itself, to the bit (w_1 = 1).
 */
#include "lib_int.h"

#include <stddef.h>

void cm__classes_setup(cm_model *m)
{
    const cm_grading *g = &m->prm.feed;
    cm_classes *c = &m->cls;
    real_t sum = CM_R(0.0), pct[CM_GRADING_MAX_K + 1];
    for (int k = 0; k < g->K; k++) {
        sum += g->frac[k];
    }
    for (int k = 0; k < g->K; k++) {
        c->lam_in[k] = cm_grading_size(g, k);
        c->w_in[k] = g->frac[k] / sum; /* checked: sum within 1e-6 of 1 */
    }
    cm__breakage_matrix(g, m->prm.t10, c->brk);
    cm_grading_sieves(g, c->sieve); /* once per feed, not per tick */
    for (int i = 0; i < CM_GRADING_NSIEVE; i++) {
        c->ln_sieve[i] = CM_LOG(c->sieve[i]);
    }
    for (int k = 0; k < g->K; k++) {
        c->inv_dl[k] = CM_R(1.0) / CM_LOG(g->sieve[k + 1] / g->sieve[k]);
    }
    cm_grading_feed_passing(g, g->sieve, g->K + 1, pct);
    c->F80 = cm_grading_pvalue(g->sieve, pct, g->K + 1, CM_R(80.0));
}

/* lambda_bar = sum_k w_k lambda_k at every node of the current half. */
static void mean_size(const cm_model *m, real_t *lam)
{
    const cm_classes *c = &m->cls;
    const int K = m->prm.feed.K, n = m->flow.mesh.nnode;
    for (int i = 0; i < n; i++) {
        real_t s = CM_R(0.0);
        for (int k = 0; k < K; k++) {
            s += c->w[c->cur][k][i] * c->lam[c->cur][k][i];
        }
        lam[i] = s;
    }
}

void cm__classes_fill(cm_model *m, real_t *lam)
{
    cm_classes *c = &m->cls;
    const int n = (m->prm.flow.nx + 1) * (m->prm.flow.ny + 1);
    c->cur = 0;
    for (int k = 0; k < m->prm.feed.K; k++) {
        for (int i = 0; i < n; i++) {
            c->lam[0][k][i] = c->lam_in[k];
            c->w[0][k][i] = c->w_in[k];
        }
    }
    const real_t s = cm_grading_mean_size(&m->prm.feed);
    for (int i = 0; i < n; i++) {
        lam[i] = s;
    }
}

void cm__classes_step(cm_model *m, int nsub, real_t *lam)
{
    cm_classes *c = &m->cls;
    const int t10 = m->prm.breakage == CM_BREAKAGE_T10;
    const int nxt = 1 - c->cur;
    cm_class_step cs = {m->prm.feed.K, CM_FLOW_MAX_NODE, t10,
                        c->lam_in,     c->w_in,
                        t10 ? &c->brk[0][0] : NULL,
                        &c->lam[c->cur][0][0], &c->w[c->cur][0][0],
                        &c->lam[nxt][0][0],    &c->w[nxt][0][0]};
    (void)cm_size_step_classes_sub(&m->grid, &m->prm.crush, m->flow.st.q,
                                   m->prm.dt, nsub, &cs);
    c->cur = nxt;
    mean_size(m, lam);
}

/* ---- the product grading at the outlet line x = 0 ------------------- */
/* Trapezoid weights dy of the outlet nodes times the outflow max(u.n, 0)
 * (the flux weighting of cm__outlet_stats); the plain line weights when
 * nothing flows out.  Returns the total. */
static real_t outlet_weights(const cm_flow *f, real_t *W)
{
    const int ny = f->mesh.ny;
    real_t tot = CM_R(0.0), line = CM_R(0.0), dl[CM_MAX_NY + 1];
    for (int j = 0; j <= ny; j++) {
        real_t ym = f->mesh.y[j > 0 ? j - 1 : 0], yp = f->mesh.y[j < ny ? j + 1 : ny];
        real_t u = f->st.q[(size_t)3 * (size_t)j]; /* node (0, j) = j */
        dl[j] = CM_R(0.5) * (yp - ym);
        W[j] = dl[j] * (u < CM_R(0.0) ? -u : CM_R(0.0));
        tot += W[j];
        line += dl[j];
    }
    for (int j = 0; tot <= CM_R(0.0) && j <= ny; j++) {
        W[j] = dl[j];
    }
    return tot > CM_R(0.0) ? tot : line;
}

/* Cumulative % passing at the product sieves: each node's classes as
 * log-uniform bands of the feed class's width around their current size,
 * flux-weighted along the outlet.  A sum of non-decreasing terms in a
 * fixed order: non-decreasing in the sieve size, in floating point too. */
static void product_curve(const cm_model *m, const real_t *W, real_t tot,
                          cm_outputs *o)
{
    const cm_classes *c = &m->cls;
    const int ny = m->flow.mesh.ny, K = m->prm.feed.K;
    real_t ln_l[CM_GRADING_MAX_K][CM_MAX_NY + 1];
    for (int k = 0; k < K; k++) {
        for (int j = 0; j <= ny; j++) {
            ln_l[k][j] = CM_LOG(c->lam[c->cur][k][j]);
        }
    }
    for (int i = 0; i < CM_GRADING_NSIEVE; i++) {
        real_t ln_s = c->ln_sieve[i], sum = CM_R(0.0);
        for (int j = 0; j <= ny; j++) {
            real_t pj = CM_R(0.0);
            for (int k = 0; k < K; k++) {
                pj += c->w[c->cur][k][j] *
                      cm__band_passing(ln_s, ln_l[k][j], c->inv_dl[k]);
            }
            sum += W[j] * pj;
        }
        o->passing_pct[i] = cm__clip(CM_R(100.0) * sum / tot, CM_R(0.0),
                                     CM_R(100.0));
    }
}

void cm__classes_outputs(const cm_model *m, cm_outputs *o)
{
    real_t W[CM_MAX_NY + 1];
    o->grading_k = m->prm.feed.K;
    for (int i = 0; i < CM_GRADING_NSIEVE; i++) {
        o->sieve[i] = m->cls.sieve[i];
    }
    real_t tot = outlet_weights(&m->flow, W);
    product_curve(m, W, tot, o);
    o->P10 = cm_grading_pvalue(o->sieve, o->passing_pct, CM_GRADING_NSIEVE,
                               CM_R(10.0));
    o->P50 = cm_grading_pvalue(o->sieve, o->passing_pct, CM_GRADING_NSIEVE,
                               CM_R(50.0));
    o->P80 = cm_grading_pvalue(o->sieve, o->passing_pct, CM_GRADING_NSIEVE,
                               CM_R(80.0));
    o->F80 = m->cls.F80;
    o->reduction_ratio = o->F80 / o->P80; /* P80 >= s_0 > 0 */
}
