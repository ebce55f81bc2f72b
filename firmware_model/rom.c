/*
 * rom.c - the reduced-order flow tick (docs/rom.md).
 *
 * The full model's stacked state z = (q, qb) is approximated as
 * z = zbar + V a, a in R^r.  The discrete flow equations of paper
 * sec. 3.2 (the residual R of flow2d_assemble.c: eq. 24-25 with the mu(I)
 * law of eq. 16 and the slip law of eq. 5) are projected onto an
 * orthonormal test basis Psi (nt >= r vectors spanning the trained J V),
 *     rho(a) = Psi^T R(zbar + V a),
 * and a tick minimises ||rho|| by Gauss-Newton: a least-squares Petrov-
 * Galerkin projection.  (The Galerkin projection V^T R = 0 of this saddle
 * point was measured to lose stability: its Newton diverged from the
 * projected solution with all elements kept, docs/rom.md.)  rho is
 * hyper-reduced by energy-conserving sampling and weighting (ECSW,
 * Farhat, Avery, Chapman & Cortial 2014; for Petrov-Galerkin, Grimberg,
 * Farhat, Tezaur & Bou-Mosleh 2021): R is the sum of element
 * contributions, and rho is replaced by sum_{e in E} w_e Psi_e^T r_e, the
 * element kernel evaluated at the sampled elements E only, with weights
 * w_e > 0 trained by non-negative least squares (tools/rom_train.c).
 * Jacobian Jr = sum_e w_e Psi_e^T K_e V_e (nt x r); the step solves
 * Jr^T Jr da = -Jr^T rho (dense LU, r x r).
 *
 * Certificate: the reconstructed state's full residual ||R(z)||_2, the
 * quantity the full-order tick is accepted on (tick_tol r_scale), so an
 * ok reduced tick meets the same bound as an ok full-order tick.
 */
#include <stddef.h>
#include <string.h>

#include "flow2d_int.h"
#include "lib_int.h"

#define ROM_NE (CM__NN + CM_ROM_MAX_BUB) /* element unknowns, at most */

/* ---------------------------------------------------------------------- */
/* Scene hash and checks                                                   */
/* ---------------------------------------------------------------------- */
static int all_finite(const real_t *v, int n)
{
    real_t s = CM_R(0.0);
    for (int k = 0; k < n; k++) {
        s += v[k] - v[k];
    }
    return s == CM_R(0.0);
}

void cm_rom_scene(const cm_flow_params *prm, real_t v[CM_ROM_SCENE_N])
{
    const real_t w[CM_ROM_SCENE_N] = {
        prm->theta, prm->rheo.zeta_s, prm->rheo.zeta_2, prm->rheo.I0,
        prm->rheo.kappa, prm->rheo.eps, prm->slip_base.zeta_w,
        prm->slip_base.tau_omega, prm->slip_base.u_omega,
        prm->slip_top.zeta_w, prm->slip_top.tau_omega,
        prm->slip_top.u_omega, prm->channel.L, prm->channel.h_out,
        prm->channel.tan_alpha, prm->channel.tan_beta, prm->p_step,
        (real_t)prm->nx, (real_t)prm->ny, prm->grading, prm->wall_grading,
        (real_t)prm->bubbles, (real_t)prm->quad};
    for (int k = 0; k < CM_ROM_SCENE_N; k++) {
        v[k] = w[k];
    }
}

void cm_rom_inputs(const cm_crush *c, const cm_grading *feed, real_t dt,
                   real_t v[CM_ROM_INPUT_N])
{
    const real_t lam = feed->K > 0 ? cm_grading_mean_size(feed) : c->lambda_in;
    const real_t w[CM_ROM_INPUT_N] = {c->delta, c->T_c,     c->upsilon,
                                      c->psi,   c->x_crush, c->c,
                                      c->E_e,   c->s_c,     lam,
                                      dt};
    for (int k = 0; k < CM_ROM_INPUT_N; k++) {
        v[k] = w[k];
    }
}

/* x in [lo, hi], each bound widened by CM_ROM_SCENE_RTOL of itself (a
 * float build's inputs differ from the double trainer's in the last
 * digits). */
static int within(real_t x, real_t lo, real_t hi)
{
    return x >= lo - CM_ROM_SCENE_RTOL * CM_FABS(lo) &&
           x <= hi + CM_ROM_SCENE_RTOL * CM_FABS(hi);
}

int cm_rom_in_envelope(const cm_rom_basis *b, real_t ph,
                       const real_t v[CM_ROM_INPUT_N])
{
    int ok = within(ph, b->ph_lo, b->ph_hi);
    for (int k = 0; k < CM_ROM_INPUT_N; k++) {
        ok &= within(v[k], b->in_lo[k], b->in_hi[k]);
    }
    return ok;
}

static int sizes_ok(const cm_rom_basis *b)
{
    const int nnode = (b->nx + 1) * (b->ny + 1);
    return b->nx >= 1 && b->nx <= CM_MAX_NX && b->ny >= 1 &&
           b->ny <= CM_MAX_NY && (b->nb == 2 || b->nb == 3) &&
           b->iters >= 1u && b->iters <= (unsigned)CM_ROM_MAX_ITERS &&
           b->nz == 3 * nnode + b->nx * b->ny * b->nb && b->r >= 1 &&
           b->r <= CM_ROM_MAX_MODES && b->nt >= b->r && b->nj >= 0 &&
           b->nj <= CM_ROM_MAX_JAC &&
           b->nt <= CM_ROM_MAX_TEST && b->ns >= 1 &&
           b->ns <= CM_ROM_MAX_SAMPLE && b->fine_nx >= 0 &&
           b->fine_nx <= CM_ROM_MAX_FINE && b->fine_ny >= 0 &&
           b->fine_ny <= CM_ROM_MAX_FINE &&
           (b->fine_nx > 0) == (b->fine_ny > 0) && b->nk >= 0 &&
           (b->fine_order == 0 || (b->fine_order == 1 && b->fine_nx > 0)) &&
           b->nk <= CM_ROM_MAX_KNN && (b->nk >= CM_ROM_KNN) == (b->fine_nx > 0);
}

static int values_ok(const cm_rom_basis *b)
{
    const int ne = b->nx * b->ny;
    int ok = b->ph_lo <= b->ph_hi && b->lam_lo <= b->lam_hi &&
             b->res_tol >= CM_R(0.0) && b->res_tol < CM_REAL_MAX &&
             all_finite(b->in_lo, CM_ROM_INPUT_N) &&
             all_finite(b->in_hi, CM_ROM_INPUT_N) &&
             all_finite(b->scene, CM_ROM_SCENE_N) &&
             all_finite(&b->kx[0][0], b->nk * CM_ROM_NKF) &&
             all_finite(&b->ky[0][0], b->nk * CM_ROM_NCORR);
    for (int k = 0; k < CM_ROM_INPUT_N; k++) {
        ok &= b->in_lo[k] <= b->in_hi[k];
    }
    for (int k = 0; k < CM_ROM_NKF && b->nk > 0; k++) {
        ok &= b->kscale[k] > CM_R(0.0) && b->kscale[k] < CM_REAL_MAX;
    }
    for (int k = 0; k < 4; k++) {
        ok &= b->wq[k] > CM_R(0.0) && b->wq[k] < CM_REAL_MAX;
    }
    for (int s = 0; s < b->ns && ok; s++) {
        ok &= b->se[s] >= 0 && b->se[s] < ne && b->we[s] > CM_R(0.0) &&
              b->we[s] < CM_REAL_MAX;
    }
    for (int i = 0; i < b->nz && ok; i++) {
        real_t s = b->zbar[i] - b->zbar[i];
        for (int k = 0; k < b->r; k++) {
            s += b->V[i][k] - b->V[i][k];
        }
        for (int k = 0; k < b->nt; k++) {
            s += b->P[i][k] - b->P[i][k];
        }
        ok &= s == CM_R(0.0); /* all finite */
    }
    for (int j = 0; j < b->nj && ok; j++) {
        ok &= all_finite(b->aj[j], b->r) && all_finite(b->psi[j], b->nz) &&
              b->phj[j] >= b->ph_lo && b->phj[j] <= b->ph_hi;
        for (int i = 0; i < b->nt && ok; i++) {
            ok &= all_finite(b->Jt[j] + (size_t)i * CM_ROM_MAX_MODES, b->r);
        }
    }
    return ok;
}

int cm_rom_check(const cm_rom_basis *b)
{
    if (b == NULL) {
        return CM_ERR_ARG;
    }
    if (b->magic != CM_ROM_MAGIC) {
        return CM_ERR_ROM_FORMAT;
    }
    if (b->version != CM_ROM_VERSION) {
        return CM_ERR_ROM_VERSION;
    }
    if (b->real_size != (unsigned)sizeof(real_t)) {
        return CM_ERR_ROM_CONFIG;
    }
    if (!sizes_ok(b)) {
        return CM_ERR_ROM_CONFIG;
    }
    return values_ok(b) ? CM_OK : CM_ERR_ROM_FORMAT;
}

/* The basis fits the flow parameters (trained for this channel and
 * mesh). */
int cm__rom_fits(const cm_rom_basis *b, const cm_flow_params *prm)
{
    const int nb = cm__flow_bubble_count(prm->bubbles);
    const int nnode = (prm->nx + 1) * (prm->ny + 1);
    real_t v[CM_ROM_SCENE_N];
    int ok = b->nx == prm->nx && b->ny == prm->ny && b->nb == nb &&
             b->nz == 3 * nnode + prm->nx * prm->ny * nb;
    cm_rom_scene(prm, v);
    for (int k = 0; k < CM_ROM_SCENE_N; k++) {
        const real_t d = CM_FABS(v[k] - b->scene[k]);
        ok &= d <= CM_ROM_SCENE_RTOL * (CM_R(1.0) + CM_FABS(v[k]));
    }
    return ok;
}

/* The CM_ROM_KNN training ticks of b nearest q (squared distances, each
 * feature scaled by scale[]: b->kscale, or 0 for a feature left out),
 * tick skip left out: their indices in near[], distances in d2[],
 * ascending; 1 when q's size feature q[1] lies within the table's (to
 * CM_ROM_LAM_MARGIN). */
static int nearest(const cm_rom_basis *b, const real_t *q,
                   const real_t *scale, int skip, int *near, real_t *d2)
{
    int below = 0, above = 0; /* of the size feature q[1] */
    for (int n = 0; n < CM_ROM_KNN; n++) {
        near[n] = 0;
        d2[n] = CM_REAL_MAX;
    }
    for (int t = 0; t < b->nk; t++) {
        real_t d = CM_R(0.0);
        below |= b->kx[t][1] <= q[1] + CM_ROM_LAM_MARGIN;
        above |= b->kx[t][1] >= q[1] - CM_ROM_LAM_MARGIN;
        for (int k = 0; k < CM_ROM_NKF; k++) {
            const real_t e = (q[k] - b->kx[t][k]) * scale[k];
            d += e * e;
        }
        d = t == skip ? CM_REAL_MAX : d;
        /* insertion into the sorted CM_ROM_KNN (a fixed, bounded pass) */
        for (int n = CM_ROM_KNN - 1; n >= 0 && d < d2[n]; n--) {
            if (n + 1 < CM_ROM_KNN) {
                d2[n + 1] = d2[n];
                near[n + 1] = near[n];
            }
            d2[n] = d;
            near[n] = t;
        }
    }
    return below && above;
}

/* The inverse-distance weights of nearest()'s ticks into w; their sum. */
static real_t knn_weights(const real_t *d2, real_t *w)
{
    real_t wsum = CM_R(0.0);
    for (int n = 0; n < CM_ROM_KNN; n++) {
        w[n] = CM_R(1.0) / (d2[n] + CM_R(1e-6));
        wsum += w[n];
    }
    return wsum;
}

int cm__rom_knn(const cm_rom_basis *b, const real_t *q, int skip, real_t *y)
{
    int near[CM_ROM_KNN];
    real_t d2[CM_ROM_KNN], w[CM_ROM_KNN];
    const int inside = nearest(b, q, b->kscale, skip, near, d2);
    const real_t wsum = knn_weights(d2, w);
    for (int k = 0; k < CM_ROM_NCORR; k++) {
        y[k] = CM_R(0.0);
    }
    for (int n = 0; n < CM_ROM_KNN; n++) {
        for (int k = 0; k < CM_ROM_NCORR; k++) {
            y[k] += w[n] * b->ky[near[n]][k];
        }
    }
    for (int k = 0; k < CM_ROM_NCORR; k++) {
        const real_t e = y[k] / wsum;
        y[k] = e > CM_ROM_CORR_MAX    ? CM_ROM_CORR_MAX
               : e < -CM_ROM_CORR_MAX ? -CM_ROM_CORR_MAX
                                      : e;
    }
    return inside;
}

void cm__rom_features(const cm_rom_basis *b, real_t ph, real_t lam_flux,
                      real_t q_out, real_t *q)
{
    const real_t span = b->ph_hi - b->ph_lo;
    q[0] = span > CM_R(0.0) ? (ph - b->ph_lo) / span : CM_R(0.0);
    q[1] = CM_LOG(lam_flux);
    q[2] = CM_LOG(q_out);
}

real_t cm__rom_adjoint_factor(real_t q_err)
{
    const real_t e = q_err > CM_ROM_ADJ_MAX    ? CM_ROM_ADJ_MAX
                     : q_err < -CM_ROM_ADJ_MAX ? -CM_ROM_ADJ_MAX
                                               : q_err;
    return CM_R(1.0) - e;
}

void cm__rom_correct(cm_rom *s, real_t ph, int flow_new, cm_outputs *o)
{
    const cm_rom_basis *b = s->b;
    if (flow_new) {
        s->q_raw = o->Q_out;
    }
    s->lf_raw = o->lambda_out_flux;
    if (b == NULL || b->nk < CM_ROM_KNN || !(o->lambda_out_flux > CM_R(0.0)) ||
        !(s->q_raw > CM_R(0.0))) {
        return;
    }
    real_t q[CM_ROM_NKF], y[CM_ROM_NCORR];
    cm__rom_features(b, ph, o->lambda_out_flux, s->q_raw, q);
    const int inside = cm__rom_knn(b, q, -1, y);
    /* a skipped flow kept the flow outputs corrected from the tick before;
     * the size outputs are new every tick, and corrected only at an outlet
     * size within the table's (a run longer than the training's reaches
     * sizes it never saw, where the transient's ratio does not hold) */
    if (flow_new) {
        o->Q_out *= CM_EXP(y[0]);
        o->mean_speed *= CM_EXP(y[1]);
    }
    if (inside) {
        o->lambda_out *= CM_EXP(y[2]);
        o->lambda_out_flux *= CM_EXP(y[3]);
    }
}

int cm__rom_held_outputs(const cm_rom *s, real_t ph, cm_outputs *o)
{
    const cm_rom_basis *b = s->b;
    if (b == NULL || b->nk < CM_ROM_KNN || !(s->lf_raw > CM_R(0.0)) ||
        !(o->Q_out > CM_R(0.0))) {
        return 0;
    }
    int near[CM_ROM_KNN];
    real_t q[CM_ROM_NKF], d2[CM_ROM_KNN], w[CM_ROM_KNN];
    /* p_h and the size: the flow's own Q_out is what is looked up */
    const real_t scale[CM_ROM_NKF] = {b->kscale[0], b->kscale[1], CM_R(0.0)};
    cm__rom_features(b, ph, s->lf_raw, CM_R(1.0), q);
    if (!nearest(b, q, scale, -1, near, d2)) {
        return 0; /* a size the table never saw */
    }
    const real_t wsum = knn_weights(d2, w);
    real_t lq = CM_R(0.0); /* ln of the target: the coarse Q_out's + ky */
    for (int n = 0; n < CM_ROM_KNN; n++) {
        lq += w[n] * (b->kx[near[n]][2] + b->ky[near[n]][0]);
    }
    const real_t q_est = CM_EXP(lq / wsum);
    o->mean_speed *= q_est / o->Q_out;
    o->Q_out = q_est;
    return 1;
}

/* ---------------------------------------------------------------------- */
/* State <-> reduced coordinates                                           */
/* ---------------------------------------------------------------------- */
static real_t *z_at(cm_flow *f, int i)
{
    const int nd = f->mesh.ndof;
    return i < nd ? &f->st.q[i] : &f->st.qb[i - nd];
}

/* The POD weight of unknown i: u, v, p by i mod 3 below ndof, then the
 * bubbles (docs/rom.md "Inner product"). */
static real_t weight_of(const cm_rom_basis *b, int i, int ndof)
{
    return i < ndof ? b->wq[i % 3] : b->wq[3];
}

/* The unknown at position t of the list idx (NULL: t itself). */
static int list_at(const int *idx, int t) { return idx != NULL ? idx[t] : t; }

/* z_i = zbar_i + V_i a for the unknowns i of the list idx (n of them;
 * NULL: 0..n-1), four unknowns at a time so that each a_k is loaded once
 * for four rows of V (one at a time, the loads were most of the cost on
 * the M7). */
static void expand_list(const cm_rom_basis *b, const real_t *a, cm_flow *f,
                        const int *idx, int n)
{
    const int r = b->r;
    int t = 0;
    for (; t + 4 <= n; t += 4) {
        const int i0 = list_at(idx, t), i1 = list_at(idx, t + 1);
        const int i2 = list_at(idx, t + 2), i3 = list_at(idx, t + 3);
        const real_t *v0 = b->V[i0], *v1 = b->V[i1], *v2 = b->V[i2];
        const real_t *v3 = b->V[i3];
        real_t s0 = b->zbar[i0], s1 = b->zbar[i1], s2 = b->zbar[i2];
        real_t s3 = b->zbar[i3];
        for (int k = 0; k < r; k++) {
            const real_t ak = a[k];
            s0 += v0[k] * ak;
            s1 += v1[k] * ak;
            s2 += v2[k] * ak;
            s3 += v3[k] * ak;
        }
        *z_at(f, i0) = s0;
        *z_at(f, i1) = s1;
        *z_at(f, i2) = s2;
        *z_at(f, i3) = s3;
    }
    for (; t < n; t++) {
        const int i = list_at(idx, t);
        real_t v = b->zbar[i];
        for (int k = 0; k < r; k++) {
            v += b->V[i][k] * a[k];
        }
        *z_at(f, i) = v;
    }
}

/* z = zbar + V a into the flow's state. */
void cm__rom_expand(const cm_rom_basis *b, const real_t *a, cm_flow *f)
{
    expand_list(b, a, f, NULL, b->nz);
}

/* z = zbar + V a at the unknowns of the sampled elements only (the
 * iterations read nothing else). */
static void expand_sampled(const cm_rom *s, const real_t *a, cm_flow *f)
{
    expand_list(s->b, a, f, s->idx, s->nidx);
}

static int listed(const cm_rom *s, int i)
{
    for (int t = 0; t < s->nidx; t++) {
        if (s->idx[t] == i) {
            return 1;
        }
    }
    return 0;
}

/* The sampled elements' unknowns, each once (cm_model_set_rom; a search
 * of the list so far, at attach only: no scratch beyond the model). */
void cm__rom_index(cm_rom *s, const cm_flow *f)
{
    int g[ROM_NE];
    const int ne = CM__NN + f->mesh.nb;
    s->nidx = 0;
    for (int t = 0; t < s->b->ns; t++) {
        const int e = s->b->se[t];
        cm__elem_dofs(&f->mesh, e / f->mesh.ny, e % f->mesh.ny, g);
        for (int l = 0; l < ne && l < ROM_NE; l++) {
            if (!listed(s, g[l])) {
                s->idx[s->nidx++] = g[l];
            }
        }
    }
}

/* a = V^T W (z - zbar): the W-orthogonal projection of the state. */
void cm__rom_project(const cm_rom_basis *b, cm_flow *f, real_t *a)
{
    const int nd = f->mesh.ndof;
    for (int k = 0; k < b->r; k++) {
        a[k] = CM_R(0.0);
    }
    for (int i = 0; i < b->nz; i++) {
        const real_t d = weight_of(b, i, nd) * (*z_at(f, i) - b->zbar[i]);
        for (int k = 0; k < b->r; k++) {
            a[k] += b->V[i][k] * d;
        }
    }
}

/* ---------------------------------------------------------------------- */
/* Hyper-reduced Petrov-Galerkin system                                    */
/* ---------------------------------------------------------------------- */
int cm__rom_elem_eval(cm_rom *s, cm_flow *f, const cm__ctx *c, int e,
                      int *g, real_t *re, int with_jac, int *clamp)
{
    const cm_rom_basis *b = s->b;
    const int ny = f->mesh.ny, ne = CM__NN + f->mesh.nb, r = b->r;
    cm__elem_dofs(&f->mesh, e / ny, e % ny, g);
    cm__elem_local(f, c, f->st.q, f->st.qb, e / ny, e % ny, re,
                   with_jac ? s->Ke : NULL, clamp);
    for (int l = 0; with_jac && l < ne && l < ROM_NE; l++) {
        const real_t *kl = s->Ke + (size_t)l * (size_t)ne;
        real_t *t = s->Kv + (size_t)l * CM_ROM_MAX_MODES;
        for (int k = 0; k < r; k++) {
            t[k] = CM_R(0.0);
        }
        for (int m = 0; m < ne && m < ROM_NE; m++) {
            const real_t *vm = b->V[g[m]];
            const real_t km = kl[m];
            for (int k = 0; k < r; k++) {
                t[k] += km * vm[k];
            }
        }
    }
    return ne;
}

/* rho += w Psi_e^T r_e: eight test rows at a time, each P row of the
 * element read once per eight rows (the projection was a third of a
 * chord iteration's cost on the M7 with one row at a time). */
static void project_elem(const cm_rom_basis *b, const int *g,
                         const real_t *re, int ne, real_t w, real_t *rho)
{
    const real_t *pl[ROM_NE];
    real_t wr[ROM_NE];
    const int nt = b->nt;
    ne = ne < ROM_NE ? ne : ROM_NE;
    for (int l = 0; l < ne; l++) {
        pl[l] = b->P[g[l]];
        wr[l] = w * re[l];
    }
    int i = 0;
    for (; i + 8 <= nt; i += 8) {
        real_t t[8] = {CM_R(0.0), CM_R(0.0), CM_R(0.0), CM_R(0.0),
                       CM_R(0.0), CM_R(0.0), CM_R(0.0), CM_R(0.0)};
        for (int l = 0; l < ne; l++) {
            const real_t x = wr[l], *p = pl[l] + i;
            t[0] += x * p[0];
            t[1] += x * p[1];
            t[2] += x * p[2];
            t[3] += x * p[3];
            t[4] += x * p[4];
            t[5] += x * p[5];
            t[6] += x * p[6];
            t[7] += x * p[7];
        }
        for (int q = 0; q < 8; q++) {
            rho[i + q] += t[q];
        }
    }
    for (; i < nt; i++) {
        real_t s0 = CM_R(0.0);
        for (int l = 0; l < ne; l++) {
            s0 += wr[l] * pl[l][i];
        }
        rho[i] += s0;
    }
}

/* rho += w Psi_e^T r_e and, with the Jacobian, Jr += w Psi_e^T K_e V_e
 * for element e at the flow's current state. */
static void add_elem(cm_rom *s, cm_flow *f, const cm__ctx *c, int e,
                     real_t w, int with_jac, int *clamp)
{
    const cm_rom_basis *b = s->b;
    const int r = b->r, nt = b->nt;
    int g[ROM_NE];
    real_t re[CM__NE];
    const int ne = cm__rom_elem_eval(s, f, c, e, g, re, with_jac, clamp);
    project_elem(b, g, re, ne, w, s->rho);
    for (int l = 0; with_jac && l < ne && l < ROM_NE; l++) {
        const real_t *pl = b->P[g[l]];
        const real_t *t = s->Kv + (size_t)l * CM_ROM_MAX_MODES;
        for (int i = 0; i < nt; i++) {
            real_t *ji = s->Jr + (size_t)i * CM_ROM_MAX_MODES;
            const real_t wp = w * pl[i];
            for (int k = 0; k < r; k++) {
                ji[k] += wp * t[k];
            }
        }
    }
}

/* The hyper-reduced rho (and Jr) at the flow's current state: the sum of
 * the weighted contributions of the sampled elements. */
void cm__rom_system(cm_rom *s, cm_flow *f, int with_jac, int *clamp)
{
    const cm_rom_basis *b = s->b;
    cm__ctx c;
    cm__ctx_make(f, &c);
    c.r_ref = 1; /* residual-only kernel (flow2d_elem.c) */
    for (int i = 0; i < b->nt; i++) {
        s->rho[i] = CM_R(0.0);
        for (int k = 0; with_jac && k < b->r; k++) {
            s->Jr[i * CM_ROM_MAX_MODES + k] = CM_R(0.0);
        }
    }
    for (int t = 0; t < b->ns; t++) {
        add_elem(s, f, &c, b->se[t], b->we[t], with_jac, clamp);
    }
}

/* Element e's unweighted contribution Psi_e^T r_e at the flow's current
 * state into out[nt] (the columns of the ECSW training matrix). */
void cm__rom_elem_contrib(cm_rom *s, cm_flow *f, int e, real_t *out)
{
    cm__ctx c;
    int clamp = 0;
    cm__ctx_make(f, &c);
    c.r_ref = 1; /* residual-only kernel (flow2d_elem.c) */
    for (int i = 0; i < s->b->nt; i++) {
        s->rho[i] = CM_R(0.0);
    }
    add_elem(s, f, &c, e, CM_R(1.0), 0, &clamp);
    for (int i = 0; i < s->b->nt; i++) {
        out[i] = s->rho[i];
    }
}

/* Entries (k, k2) and (k2, k) of J = Jr^T Jr. */
static void normal_set(cm_rom *s, int k, int k2, real_t a)
{
    s->J[k * CM_ROM_MAX_MODES + k2] = a;
    s->J[k2 * CM_ROM_MAX_MODES + k] = a;
}

/* The Gauss-Newton system J = Jr^T Jr, g = Jr^T rho (r x r): column k
 * of Jr against columns k2 and k2 + 1 at once (Jr[i][k] loaded once for
 * both). */
static void normal_equations(cm_rom *s)
{
    const int r = s->b->r, nt = s->b->nt;
    for (int k = 0; k < r; k++) {
        real_t gk = CM_R(0.0);
        for (int i = 0; i < nt; i++) {
            gk += s->Jr[i * CM_ROM_MAX_MODES + k] * s->rho[i];
        }
        s->g[k] = gk;
        int k2 = 0;
        for (; k2 + 1 <= k; k2 += 2) {
            real_t a0 = CM_R(0.0), a1 = CM_R(0.0);
            for (int i = 0; i < nt; i++) {
                const real_t *ji = s->Jr + (size_t)i * CM_ROM_MAX_MODES;
                a0 += ji[k] * ji[k2];
                a1 += ji[k] * ji[k2 + 1];
            }
            normal_set(s, k, k2, a0);
            normal_set(s, k, k2 + 1, a1);
        }
        for (; k2 <= k; k2++) {
            real_t a = CM_R(0.0);
            for (int i = 0; i < nt; i++) {
                const real_t *ji = s->Jr + (size_t)i * CM_ROM_MAX_MODES;
                a += ji[k] * ji[k2];
            }
            normal_set(s, k, k2, a);
        }
    }
}

/* ---------------------------------------------------------------------- */
/* Dense LU of the r x r reduced Jacobian (partial pivoting)              */
/* ---------------------------------------------------------------------- */
static int pivot_row(const real_t *A, int n, int c)
{
    int p = c;
    for (int i = c + 1; i < n; i++) {
        if (CM_FABS(A[i * CM_ROM_MAX_MODES + c]) >
            CM_FABS(A[p * CM_ROM_MAX_MODES + c])) {
            p = i;
        }
    }
    return p;
}

static void swap_rows(real_t *A, int n, int i, int p)
{
    for (int l = 0; l < n; l++) {
        real_t t = A[i * CM_ROM_MAX_MODES + l];
        A[i * CM_ROM_MAX_MODES + l] = A[p * CM_ROM_MAX_MODES + l];
        A[p * CM_ROM_MAX_MODES + l] = t;
    }
}

/* A = P L U in place, row stride CM_ROM_MAX_MODES; 0 or -1 (zero pivot). */
static int lu_factor(real_t *A, int n, int *piv)
{
    for (int c = 0; c < n; c++) {
        const int p = pivot_row(A, n, c);
        piv[c] = p;
        if (p != c) {
            swap_rows(A, n, c, p);
        }
        const real_t d = A[c * CM_ROM_MAX_MODES + c];
        if (d == CM_R(0.0)) {
            return -1;
        }
        for (int i = c + 1; i < n; i++) {
            real_t *ri = A + (size_t)i * CM_ROM_MAX_MODES;
            const real_t *rc = A + (size_t)c * CM_ROM_MAX_MODES;
            const real_t l = ri[c] / d;
            ri[c] = l;
            for (int j = c + 1; j < n; j++) {
                ri[j] -= l * rc[j];
            }
        }
    }
    return 0;
}

/* x = A^-1 x with the factors of lu_factor: the interchanges first (the
 * whole rows were swapped, so L is in the final row order), then L and
 * U. */
static void lu_solve(const real_t *A, int n, const int *piv, real_t *x)
{
    for (int c = 0; c < n; c++) {
        real_t t = x[c];
        x[c] = x[piv[c]];
        x[piv[c]] = t;
    }
    for (int c = 0; c < n; c++) {
        for (int i = c + 1; i < n; i++) {
            x[i] -= A[i * CM_ROM_MAX_MODES + c] * x[c];
        }
    }
    for (int i = n - 1; i >= 0; i--) {
        const real_t *ri = A + (size_t)i * CM_ROM_MAX_MODES;
        real_t t = x[i];
        for (int j = i + 1; j < n; j++) {
            t -= ri[j] * x[j];
        }
        x[i] = t / ri[i];
    }
}

/* ---------------------------------------------------------------------- */
/* The reduced tick                                                        */
/* ---------------------------------------------------------------------- */
/* The kept solution of an earlier stroke at the sample nearest ph on the
 * same side of the stroke (p_h rising into it when up, falling else):
 * its ring index, or -1.  Bounded: CM_ROM_HIST comparisons. */
static int same_phase(const cm_rom *s, real_t ph, int up)
{
    int best = -1;
    for (int k = 0; k < s->hist_n && k < CM_ROM_HIST; k++) {
        if (s->hist_up[k] == up &&
            (best < 0 ||
             CM_FABS(s->hist_ph[k] - ph) < CM_FABS(s->hist_ph[best] - ph))) {
            best = k;
        }
    }
    return best;
}

/* The step an earlier stroke took into the same phase: ring index j of
 * the same-phase state and i of the state before it, when their samples
 * are within half this step of ph and of the last solution's; else 0. */
static int stroke_step(const cm_rom *s, real_t ph, int *j, int *i)
{
    const real_t half = CM_R(0.5) * CM_FABS(ph - s->ph_a);
    const int oldest = s->hist_n < CM_ROM_HIST ? 0 : s->hist_at;
    *j = same_phase(s, ph, ph > s->ph_a);
    if (*j < 0 || *j == oldest) { /* no state before it in the ring */
        return 0;
    }
    *i = (*j + CM_ROM_HIST - 1) % CM_ROM_HIST;
    return CM_FABS(s->hist_ph[*j] - ph) < half &&
           CM_FABS(s->hist_ph[*i] - s->ph_a) < half;
}

/* The predictor: the last solution plus the step an earlier stroke took
 * into the same phase (stroke_step: the stroke's own shape, the current
 * lambda's state), else the secant in p_h through the last two reduced
 * solutions, its step ratio clipped to [-1, 1] as the full tick's
 * predictor (flow2d.c). */
static void rom_predict(cm_rom *s, real_t ph, real_t *a)
{
    const int r = s->b->r;
    int j, i;
    memcpy(a, s->a, sizeof(real_t) * (size_t)r);
    if (stroke_step(s, ph, &j, &i)) {
        for (int k = 0; k < r; k++) {
            a[k] += s->hist_a[j][k] - s->hist_a[i][k];
        }
        return;
    }
    if (!s->have_prev || s->ph_a == s->ph_prev) {
        return;
    }
    const real_t t = cm__clip((ph - s->ph_a) / (s->ph_a - s->ph_prev),
                              CM_R(-1.0), CM_R(1.0));
    for (int k = 0; k < r; k++) {
        a[k] += t * (s->a[k] - s->a_prev[k]);
    }
}

/* The start after a held tick (the held state is one the reduced solve
 * could not leave): the kept solution of an earlier stroke at the same
 * phase (same_phase), unless the tabulated state whose sample is nearest
 * ph is nearer (a trained solution of the scene).  Bounded: nj and
 * CM_ROM_HIST comparisons. */
static void rom_restart(const cm_rom *s, real_t ph, real_t *a)
{
    const cm_rom_basis *b = s->b;
    int best = 0;
    for (int j = 1; j < b->nj; j++) {
        best = CM_FABS(b->phj[j] - ph) < CM_FABS(b->phj[best] - ph) ? j
                                                                    : best;
    }
    const int h = same_phase(s, ph, ph > s->ph_a);
    if (h >= 0 && CM_FABS(s->hist_ph[h] - ph) <= CM_FABS(b->phj[best] - ph)) {
        memcpy(a, s->hist_a[h], sizeof(real_t) * (size_t)b->r);
        return;
    }
    memcpy(a, b->aj[best], sizeof(real_t) * (size_t)b->r);
}

/* Broyden's update of the reduced Jacobian from the last step: Jr +=
 * (drho - Jr da) da^T / (da^T da), so that Jr da = drho (the secant
 * condition, at the same sample and lambda).  s->rho holds the new
 * residual, rho0 the old one. */
static void broyden(cm_rom *s, const real_t *da, const real_t *rho0)
{
    const int r = s->b->r, nt = s->b->nt;
    real_t dd = CM_R(0.0);
    for (int k = 0; k < r; k++) {
        dd += da[k] * da[k];
    }
    if (!(dd > CM_R(0.0))) {
        return;
    }
    for (int i = 0; i < nt; i++) {
        real_t *ji = s->Jr + (size_t)i * CM_ROM_MAX_MODES;
        real_t y = s->rho[i] - rho0[i];
        for (int k = 0; k < r; k++) {
            y -= ji[k] * da[k];
        }
        const real_t c = y / dd;
        for (int k = 0; k < r; k++) {
            ji[k] += c * da[k];
        }
    }
}

/* The tabulated state nearest a (Euclidean in the reduced coordinates,
 * which are W-orthonormal): its Jacobian and adjoint serve the tick. */
static int nearest_state(const cm_rom_basis *b, const real_t *a)
{
    int best = 0;
    real_t dbest = CM_REAL_MAX;
    for (int j = 0; j < b->nj; j++) {
        real_t d = CM_R(0.0);
        for (int k = 0; k < b->r; k++) {
            const real_t t = a[k] - b->aj[j][k];
            d += t * t;
        }
        if (d < dbest) {
            dbest = d;
            best = j;
        }
    }
    return best;
}

/* The tabulated Jacobian of state j into s->Jr. */
static void table_jacobian(cm_rom *s, int j)
{
    const cm_rom_basis *b = s->b;
    for (int i = 0; i < b->nt; i++) {
        memcpy(s->Jr + (size_t)i * CM_ROM_MAX_MODES,
               b->Jt[j] + (size_t)i * CM_ROM_MAX_MODES,
               sizeof(real_t) * (size_t)b->r);
    }
}

/* The residual at a and the Jacobian of the iteration: exact (broyden
 * 0), or the nearest tabulated one at the first iteration and Broyden's
 * update of it after that (the same sample and lambda in one tick). */
static void rom_eval(cm_rom *s, cm_flow *f, const real_t *a, int it,
                     const real_t *da, real_t *rho0)
{
    int clamp = 0;
    const int exact = !s->broyden;
    expand_sampled(s, a, f);
    memcpy(rho0, s->rho, sizeof(real_t) * (size_t)s->b->nt);
    cm__rom_system(s, f, exact, &clamp);
    if (it == 0) {
        s->jsel = nearest_state(s->b, a);
    }
    if (exact) {
        return;
    }
    if (it == 0) {
        table_jacobian(s, s->jsel);
    } else {
        broyden(s, da, rho0);
    }
}

/* Gauss-Newton on the hyper-reduced system from a: CM_OK, or -1 when a
 * step is not finite or the normal matrix singular (a then undefined). */
static int rom_newton(cm_rom *s, cm_flow *f, real_t *a, int *iters)
{
    const int r = s->b->r;
    real_t da[CM_ROM_MAX_MODES], rho0[CM_ROM_MAX_TEST];
    cm__zero(da, (size_t)CM_ROM_MAX_MODES);
    cm__zero(rho0, (size_t)CM_ROM_MAX_TEST);
    *iters = 0;
    for (int it = 0; it < s->iters && it < CM_ROM_MAX_ITERS; it++) {
        rom_eval(s, f, a, it, da, rho0);
        normal_equations(s);
        if (lu_factor(s->J, r, s->piv) != 0) {
            return -1;
        }
        lu_solve(s->J, r, s->piv, s->g);
        for (int k = 0; k < r; k++) {
            da[k] = -s->g[k];
            a[k] += da[k];
        }
        *iters = it + 1;
        if (!all_finite(a, r)) {
            return -1;
        }
    }
    return CM_OK;
}

/* The full residual R of the flow's state, as cm__assemble defines it
 * (the nodal rows assembled, the held unknowns' rows, cm__held_dofs,
 * replaced by their values, each element's bubble rows), reduced to
 * ||R||_2 and psi^T R. */
void cm__rom_residual(cm_flow *f, const real_t *psi, real_t *norm,
                      real_t *dot, int *clamp)
{
    const cm_flow_mesh *m = &f->mesh;
    real_t *res = f->w.res; /* nodal scratch */
    real_t sb = CM_R(0.0), d = CM_R(0.0);
    int g[ROM_NE];
    cm__ctx c;
    cm__ctx_make(f, &c);
    c.r_ref = 1; /* residual-only kernel (flow2d_elem.c) */
    cm__zero(res, (size_t)m->ndof);
    for (int e = 0; e < m->nelem; e++) {
        real_t re[CM__NE];
        cm__elem_dofs(m, e / m->ny, e % m->ny, g);
        cm__elem_local(f, &c, f->st.q, f->st.qb, e / m->ny, e % m->ny, re,
                       NULL, clamp);
        for (int l = 0; l < CM__NN; l++) {
            res[g[l]] += re[l];
        }
        for (int l = CM__NN; l < CM__NN + m->nb && l < ROM_NE; l++) {
            sb += re[l] * re[l];
            d += psi[g[l]] * re[l];
        }
    }
    int held[CM__HELD_MAX];
    const int nh = cm__held_dofs(m, held);
    for (int k = 0; k < nh; k++) {
        res[held[k]] = f->st.q[held[k]];
    }
    for (int k = 0; k < m->ndof; k++) {
        sb += res[k] * res[k];
        d += psi[k] * res[k];
    }
    *norm = CM_SQRT(sb);
    *dot = d;
}

/* The certificate and the diagnostics of the reconstructed state: the
 * full residual, and its dual weight with the adjoint of the tick's
 * tabulated state (the first-order Q_out error, s->q_err relative). */
static void rom_finish(cm_rom *s, cm_flow *f, cm_flow_info *info,
                       int iters)
{
    real_t rn = CM_R(0.0), dq = CM_R(0.0);
    int clamp = 0;
    cm__rom_residual(f, s->b->psi[s->b->nj > 0 ? s->jsel : 0], &rn, &dq,
                     &clamp);
    dq = s->b->nj > 0 ? dq : CM_R(0.0); /* no table: no adjoint */
    f->w.clamp = clamp;
    real_t pmin = f->st.q[2];
    for (int k = 1; k < f->mesh.nnode; k++) {
        pmin = f->st.q[3 * k + 2] < pmin ? f->st.q[3 * k + 2] : pmin;
    }
    info->iters = iters;
    info->residual = rn;
    info->r_scale = f->mesh.r_scale;
    info->clamp_active = f->w.clamp || pmin < CM_P_FLOOR;
    info->status = rn <= f->prm.tol * f->mesh.r_scale ? CM_FLOW_CONVERGED
                                                       : CM_FLOW_MAX_ITERS;
    cm_flow_diagnostics(f, info);
    s->q_err = info->Q_out > CM_R(0.0) ? dq / info->Q_out : CM_R(0.0);
}

/* No defensible reduced state (no solution, or a residual beyond
 * rom_hold_tol r_scale, where a full solve would hold too): the state
 * the tick started from is kept, the tick held (its outputs are the last
 * ones, model.c). */
static void rom_hold(cm_flow *f, cm_flow_info *info)
{
    cm__flow_copy_state(f, &f->w.base, &f->st);
    info->held = 1;
    info->status = CM_FLOW_DIVERGED;
}

/* The hold bound over r_scale: the full solve's CM_FLOW_HOLD_TOL, or the
 * model's calibrated residual bound when that is larger (a finer trainer's
 * accurate reduced states have residuals up to it, docs/rom.md
 * "Certificate"): a state the certificate could pass is never held. */
static real_t rom_hold_tol(const cm_rom_basis *b)
{
    return b->res_tol > CM_FLOW_HOLD_TOL ? b->res_tol : CM_FLOW_HOLD_TOL;
}

/* Keep the solution a at sample ph in the predictor's ring (before s->a
 * and s->ph_a move on to it). */
static void hist_push(cm_rom *s, const real_t *a, real_t ph)
{
    const int k = s->hist_at >= 0 && s->hist_at < CM_ROM_HIST ? s->hist_at : 0;
    memcpy(s->hist_a[k], a, sizeof(real_t) * (size_t)s->b->r);
    s->hist_ph[k] = ph;
    s->hist_up[k] = ph > s->ph_a;
    s->hist_at = (k + 1) % CM_ROM_HIST;
    s->hist_n += s->hist_n < CM_ROM_HIST;
}

/* The reduced solution a at ph after `iters` iterations: the state
 * reconstructed, its certificate's residual and diagnostics in info, and
 * kept (the predictor's ring, the secant's ends) unless beyond the hold
 * bound, where the tick's start is restored and held (returns 0). */
static int rom_keep(cm_rom *s, cm_flow *f, const real_t *a, real_t ph,
                    int iters, cm_flow_info *info)
{
    const size_t n = sizeof(real_t) * (size_t)s->b->r;
    cm__rom_expand(s->b, a, f);
    rom_finish(s, f, info, iters);
    if (!(info->residual <= rom_hold_tol(s->b) * info->r_scale)) {
        rom_hold(f, info);
        return 0;
    }
    s->restart = 0;
    hist_push(s, a, ph);
    memcpy(s->a_prev, s->a, n);
    s->ph_prev = s->ph_a;
    memcpy(s->a, a, n);
    s->ph_a = ph;
    return 1;
}

int cm__rom_solve(cm_rom *s, cm_flow *f, real_t ph, cm_flow_info *info)
{
    real_t a[CM_ROM_MAX_MODES];
    int iters = 0;
    memset(info, 0, sizeof *info);
    /* the tick's start: kept for a hold and for the fallback */
    cm__flow_copy_state(f, &f->st, &f->w.base);
    const int restarted = s->restart && s->b->nj > 0;
    if (restarted) {
        rom_restart(s, ph, a);
    } else {
        rom_predict(s, ph, a);
    }
    f->st.ph = ph; /* eq. (25a), (25b): the kernel's applied pressure */
    s->restart = 1; /* until the solve below is kept */
    if (rom_newton(s, f, a, &iters) != CM_OK) {
        info->iters = iters;
        rom_hold(f, info);
        return CM_OK;
    }
    if (rom_keep(s, f, a, ph, iters, info)) {
        s->have_prev = !restarted; /* the held state is no secant's end */
    }
    return CM_OK;
}

/* ||Psi^T R|| (hyper-reduced) at a, and its Jacobian in s->Jr. */
static real_t rho_norm_at(cm_rom *s, cm_flow *f, const real_t *a)
{
    int clamp = 0;
    real_t n2 = CM_R(0.0);
    expand_sampled(s, a, f);
    cm__rom_system(s, f, 1, &clamp);
    for (int i = 0; i < s->b->nt; i++) {
        n2 += s->rho[i] * s->rho[i];
    }
    return CM_SQRT(n2);
}

/* The init's Gauss-Newton from a (a steady solve from a far start, off
 * the real-time path): CM_ROM_INIT_ITERS exact iterations, each step
 * halved until ||Psi^T R|| falls, at most CM_ROM_INIT_HALVINGS times
 * (the last trial is kept: the iteration goes on from it).  Bounded:
 * CM_ROM_INIT_ITERS (CM_ROM_INIT_HALVINGS + 1) + 1 evaluations.  CM_OK,
 * or -1 as rom_newton. */
static int rom_newton_init(cm_rom *s, cm_flow *f, real_t *a)
{
    const int r = s->b->r;
    real_t t[CM_ROM_MAX_MODES];
    real_t rn = rho_norm_at(s, f, a);
    for (int it = 0; it < CM_ROM_INIT_ITERS; it++) {
        normal_equations(s);
        if (lu_factor(s->J, r, s->piv) != 0) {
            return -1;
        }
        lu_solve(s->J, r, s->piv, s->g);
        real_t step = CM_R(1.0), rt = rn;
        for (int h = 0; h <= CM_ROM_INIT_HALVINGS; h++, step *= CM_R(0.5)) {
            for (int k = 0; k < r; k++) {
                t[k] = a[k] - step * s->g[k];
            }
            rt = all_finite(t, r) ? rho_norm_at(s, f, t) : CM_REAL_MAX;
            if (rt < rn) {
                break;
            }
        }
        if (!all_finite(t, r) || !(rt < CM_REAL_MAX)) {
            return -1;
        }
        memcpy(a, t, sizeof(real_t) * (size_t)r);
        rn = rt; /* s->rho and s->Jr are those at a */
    }
    return CM_OK;
}

int cm__rom_start(cm_rom *s, cm_flow *f, real_t ph, cm_flow_info *info)
{
    real_t a[CM_ROM_MAX_MODES];
    memset(info, 0, sizeof *info);
    s->have_prev = 0;
    s->hist_n = 0;
    s->hist_at = 0;
    s->ph_a = ph;
    cm__flow_copy_state(f, &f->st, &f->w.base); /* the state at rest */
    rom_restart(s, ph, a); /* the tabulated state nearest ph */
    if (s->b->nj < 1) {
        memset(a, 0, sizeof a); /* the snapshots' mean */
    }
    f->st.ph = ph;
    s->restart = 1;
    if (rom_newton_init(s, f, a) != CM_OK) {
        rom_hold(f, info);
        return CM_ERR_NO_CONVERGENCE;
    }
    s->jsel = nearest_state(s->b, a);
    return rom_keep(s, f, a, ph, CM_ROM_INIT_ITERS, info)
               ? CM_OK
               : CM_ERR_NO_CONVERGENCE; /* have_prev stays 0: no secant */
}

void cm__rom_publish(cm_rom *s, cm_flow *f, real_t ph, real_t Q_out)
{
    cm__flow_trend_push(f, ph, Q_out); /* a later fallback's predictor */
    s->last_full = 0;
}

/* After a full-order tick from the reduced state: its state in reduced
 * coordinates, the predictor's history restarted. */
void cm__rom_resync(cm_rom *s, cm_flow *f)
{
    real_t a[CM_ROM_MAX_MODES];
    s->last_full = 1;
    s->restart = 0; /* the full state is the next start */
    cm__rom_project(s->b, f, a);
    hist_push(s, a, f->st.ph);
    memcpy(s->a, a, sizeof(real_t) * (size_t)s->b->r);
    s->ph_a = f->st.ph;
    s->have_prev = 0;
}

/* Before the full-order tick of a failed certificate: the state the
 * tick started from (the last published one, kept in f->w.base by
 * cm__rom_solve: after a fallback it is the full tick's, which the basis
 * may not hold) back in f.  The full solver's throughput trend is kept
 * current by the reduced ticks; its secant and resume states are its own
 * only after a full tick, and are dropped after a reduced one. */
void cm__rom_fallback_prepare(const cm_rom *s, cm_flow *f)
{
    cm__flow_copy_state(f, &f->w.base, &f->st);
    if (!s->last_full) { /* after a reduced tick: stale */
        f->have_prev = 0;
        f->have_resume = 0;
        f->held = 0;
    }
}
