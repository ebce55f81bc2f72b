/* rom_train.c - the reduced tick's training from full-order ticks (host). */
#include "rom_train.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "extrap.h"
#include "host/hal_host.h"
#include "rom_int.h"
#include "rom_jt.h"
#include "rom_linalg.h"

/* The trainer's full model (tens of MB at host capacity), and the
 * snapshots' spread in each mode (perturb_state). */
static cm_model g_train;
static double g_rms[CM_ROM_MAX_MODES];

typedef struct {
    int m, cap, nz, nn; /* snapshots, capacity, state and lambda sizes */
    double *z;          /* m x nz                                     */
    double *lam;        /* m x nn                                     */
    double *ph, *Q;     /* sample and Q_out of each                    */
    double *U, *L;      /* and its mean_speed and lambda_out_flux      */
    int *kt;            /* tick of each in its trajectory, -1 after the
                         * first trajectory                             */
    int traj;           /* trajectories run                             */
    double lo0, hi0;    /* the first trajectory's widened stroke        */
    int n0;             /* and its ticks                                */
} snapset;

void ct_rom_default_opts(const cm_model_params *prm, double R,
                         ct_rom_opts *o)
{
    memset(o, 0, sizeof *o);
    o->modes = 12;
    o->iters = CM_ROM_DEFAULT_ITERS;
    o->strokes = 10;
    o->max_ticks = 0;
    o->ph_margin = 0.05;
    o->n_R = 1;
    o->R[0] = R;
    o->n_lam = 1;
    o->lam[0] = (double)prm->crush.lambda_in;
    o->ecsw_tol = 1e-2;
    o->ecsw_every = 4;
    o->perturb = 1;
    o->test = 24;
    o->error_test = 0;
    o->jacobians = CM_ROM_MAX_JAC < 32 ? CM_ROM_MAX_JAC : 32;
}

/* ---- snapshots --------------------------------------------------------- */
/* *p reallocated to n entries: 0, or -1 (then *p is unchanged). */
static int grow_d(double **p, size_t n)
{
    double *q = realloc(*p, sizeof(double) * n);
    if (q == NULL)
        return -1;
    *p = q;
    return 0;
}

static int grow_i(int **p, size_t n)
{
    int *q = realloc(*p, sizeof(int) * n);
    if (q == NULL)
        return -1;
    *p = q;
    return 0;
}

/* The arrays of s grown to cap snapshots (host memory; the trajectories'
 * length is known only when their transient has settled). */
static int snap_grow(snapset *s, int cap)
{
    const size_t c = (size_t)cap;
    if (grow_d(&s->z, c * (size_t)s->nz) != 0 ||
        grow_d(&s->lam, c * (size_t)s->nn) != 0 || grow_d(&s->ph, c) != 0 ||
        grow_d(&s->Q, c) != 0 || grow_d(&s->U, c) != 0 ||
        grow_d(&s->L, c) != 0 || grow_i(&s->kt, c) != 0)
        return CM_ERR_CAPACITY;
    s->cap = cap;
    return CM_OK;
}

static int snap_alloc(snapset *s, int cap, int nz, int nn)
{
    memset(s, 0, sizeof *s);
    s->nz = nz;
    s->nn = nn;
    return snap_grow(s, cap > 0 ? cap : 1);
}

static void snap_free(snapset *s)
{
    free(s->z);
    free(s->lam);
    free(s->ph);
    free(s->Q);
    free(s->U);
    free(s->L);
    free(s->kt);
    memset(s, 0, sizeof *s);
}

/* The model's state after tick kt of the first trajectory (kt -1 after
 * it): CM_OK, or CM_ERR_CAPACITY when the host has no memory for it. */
static int snap_add(snapset *s, const cm_model *m, int kt)
{
    const cm_flow *f = &m->flow;
    const int nd = f->mesh.ndof;
    if (s->m >= s->cap && snap_grow(s, 2 * s->cap) != CM_OK)
        return CM_ERR_CAPACITY;
    double *z = s->z + (size_t)s->m * (size_t)s->nz;
    double *l = s->lam + (size_t)s->m * (size_t)s->nn;
    for (int i = 0; i < s->nz; i++)
        z[i] = (double)(i < nd ? f->st.q[i] : f->st.qb[i - nd]);
    for (int k = 0; k < s->nn; k++)
        l[k] = (double)f->lambda[k];
    s->ph[s->m] = (double)m->out.ph;
    s->Q[s->m] = (double)m->out.Q_out;
    s->U[s->m] = (double)m->out.mean_speed;
    s->L[s->m] = (double)m->out.lambda_out_flux;
    s->kt[s->m] = kt;
    s->m++;
    return CM_OK;
}

/* The widened stroke of eq. (25c): range [lo, hi] of the scene's stroke
 * grown by margin (hi - lo) at both ends, inside the model's sample
 * bounds (cm_model_params_sample_bounds). */
static void widened(const cm_model_params *prm, double ph_low,
                    double ph_high, double margin, double *lo2, double *hi2)
{
    real_t b_lo, b_hi;
    (void)cm_model_params_sample_bounds(prm, &b_lo, &b_hi);
    const double lo = ph_low, hi = 2.0 * ph_high - ph_low;
    *lo2 = fmax(0.0, lo - margin * (hi - lo));
    *hi2 = fmin(0.999 * (double)b_hi, hi + margin * (hi - lo));
}

static int ticks_per_stroke(double R, double dt)
{
    int n = (int)lround(1.0 / (R * dt));
    return n > 0 ? n : 1;
}

/* A stroke's sums of Q_out and the flux-weighted lambda_out over its ok
 * ticks (the M_2 outputs, docs/model.md). */
typedef struct {
    double q, l;
    int n;
} stroke_sum;

/* Stroke b's means within tol (relative) of stroke a's: the crushing
 * transient has settled. */
static int settled(const stroke_sum *a, const stroke_sum *b, double tol)
{
    if (a->n < 1 || b->n < 1)
        return 0;
    const double qa = a->q / a->n, qb = b->q / b->n;
    const double la = a->l / a->n, lb = b->l / b->n;
    return fabs(qb - qa) <= tol * fabs(qa) && fabs(lb - la) <= tol * fabs(la);
}

/* A tick that ran ok and solved its flow. */
static int tick_ok(const cm_outputs *o)
{
    return o->status == CM_STEP_OK && !o->flow_skipped;
}

/* Tick o into its stroke's sums (ok ticks only). */
static void sum_add(stroke_sum *sum, const cm_outputs *of)
{
    if (!tick_ok(of))
        return;
    sum->q += (double)of->Q_out;
    sum->l += (double)of->lambda_out_flux;
    sum->n++;
}

/* One stroke of full-order ticks k0 + 1 .. k0 + n, their snapshots kept. */
static int stroke(const cm_model_params *prm, double pl, double phh,
                  double R, int k0, int n, snapset *s, stroke_sum *sum,
                  ct_rom_report *rep)
{
    cm_outputs o;
    int rc = CM_OK;
    memset(sum, 0, sizeof *sum);
    for (int k = k0 + 1; k <= k0 + n && rc == CM_OK; k++) {
        real_t ph = cm_stroke_ph((real_t)pl, (real_t)phh, (real_t)R,
                                 (real_t)((double)k * (double)prm->dt));
        (void)cm_model_step(&g_train, ph, &o);
        rep->ticks++;
        sum_add(sum, &o);
        if (tick_ok(&o))
            rc = snap_add(s, &g_train, s->traj == 0 ? k : -1);
        else
            rep->not_ok++;
    }
    return rc;
}

/* One trajectory of full-order ticks from the init: o->strokes strokes,
 * then (o->max_ticks > 0) stroke by stroke until the transient has
 * settled or the next stroke would pass o->max_ticks ticks.  A trajectory
 * whose last two strokes differ by more than CT_ROM_PERIODIC_TOL counts
 * in rep->unsettled. */
static int trajectory(const cm_model_params *prm, double lo, double hi,
                      double R, const ct_rom_opts *o, snapset *s,
                      ct_rom_report *rep)
{
    const double pl = lo, phh = 0.5 * (lo + hi);
    int rc = cm_model_init(&g_train, prm, cm_stroke_ph((real_t)pl,
                                                       (real_t)phh,
                                                       (real_t)R, 0));
    if (rc != CM_OK)
        return rc;
    const int tps = ticks_per_stroke(R, (double)prm->dt);
    const int most = o->strokes + (o->max_ticks > 0 ? o->max_ticks / tps : 0);
    stroke_sum prev, cur;
    memset(&prev, 0, sizeof prev);
    int st = 0, done = 0, calm = 0;
    for (; st < most && !done && rc == CM_OK; st++) {
        rc = stroke(prm, pl, phh, R, st * tps, tps, s, &cur, rep);
        calm = settled(&prev, &cur, CT_ROM_PERIODIC_TOL);
        prev = cur;
        done = st + 1 >= o->strokes &&
               (o->max_ticks <= 0 || calm || (st + 2) * tps > o->max_ticks);
    }
    rep->strokes = st > rep->strokes ? st : rep->strokes;
    rep->unsettled += !calm;
    if (s->traj++ == 0) {
        s->lo0 = lo;
        s->hi0 = hi;
        s->n0 = st * tps;
    }
    return rc;
}

static int collect(const cm_model_params *prm, double ph_low,
                   double ph_high, const ct_rom_opts *o, snapset *s,
                   ct_rom_report *rep)
{
    double lo, hi;
    widened(prm, ph_low, ph_high, o->ph_margin, &lo, &hi);
    for (int j = 0; j < o->n_lam; j++) {
        for (int i = 0; i < o->n_R; i++) {
            cm_model_params p = *prm;
            p.crush.lambda_in = (real_t)o->lam[j];
            int rc = trajectory(&p, lo, hi, o->R[i], o, s, rep);
            if ((rc == CM_ERR_NO_STEADY_FLOW || rc == CM_ERR_NO_CONVERGENCE) &&
                lo < ph_low) {
                /* below the scene's stroke the flow runs away: the
                 * envelope starts at the scene's own lowest sample */
                rc = trajectory(&p, ph_low, hi, o->R[i], o, s, rep);
            }
            if (rc != CM_OK)
                return rc;
        }
    }
    /* fewer ok ticks than modes: the envelope gives no basis */
    return s->m > o->modes ? CM_OK : CT_ROM_ERR_FEW_SNAPSHOTS;
}

/* ---- POD ------------------------------------------------------------------- */
static int unknown_class(int i, int ndof) { return i < ndof ? i % 3 : 3; }

/* zbar, the deviations in place, and the class weights 1 / mean square. */
static void center(snapset *s, int ndof, cm_rom_basis *b)
{
    double ss[4] = {0, 0, 0, 0};
    long cnt[4] = {0, 0, 0, 0};
    for (int i = 0; i < s->nz; i++) {
        double mean = 0.0;
        for (int k = 0; k < s->m; k++)
            mean += s->z[(size_t)k * (size_t)s->nz + (size_t)i];
        mean /= (double)s->m;
        b->zbar[i] = (real_t)mean;
        for (int k = 0; k < s->m; k++) {
            double *d = &s->z[(size_t)k * (size_t)s->nz + (size_t)i];
            *d -= mean;
            ss[unknown_class(i, ndof)] += *d * *d;
        }
        cnt[unknown_class(i, ndof)] += s->m;
    }
    for (int c = 0; c < 4; c++) {
        double ms = cnt[c] > 0 ? ss[c] / (double)cnt[c] : 0.0;
        b->wq[c] = (real_t)(ms > 0.0 ? 1.0 / ms : 1.0);
    }
}

/* C = D W D^T (m x m) of the centred snapshots. */
static void correlation(const snapset *s, const cm_rom_basis *b, int ndof,
                        double *C)
{
    const int m = s->m, nz = s->nz;
    for (int a = 0; a < m; a++) {
        const double *da = s->z + (size_t)a * (size_t)nz;
        for (int c = a; c < m; c++) {
            const double *dc = s->z + (size_t)c * (size_t)nz;
            double acc = 0.0;
            for (int i = 0; i < nz; i++)
                acc += (double)b->wq[unknown_class(i, ndof)] * da[i] * dc[i];
            C[(size_t)a * (size_t)m + (size_t)c] = acc;
            C[(size_t)c * (size_t)m + (size_t)a] = acc;
        }
    }
}

/* Modes V_k = D^T U_k / sqrt(mu_k) (W-orthonormal). */
static int modes(const snapset *s, int r, const double *w, const double *U,
                 cm_rom_basis *b, ct_rom_report *rep)
{
    const int m = s->m;
    double total = 0.0, kept = 0.0;
    for (int k = 0; k < m; k++)
        total += w[k] > 0.0 ? w[k] : 0.0;
    /* the snapshots' numerical rank caps the modes: a scene whose flow
     * barely moves over its envelope has fewer than asked */
    int rank = 0;
    while (rank < r && w[rank] > 1e-12 * w[0])
        rank++;
    if (rank < 1)
        return CM_ERR_SINGULAR;
    r = rank;
    b->r = rank;
    for (int k = 0; k < r; k++) {
        kept += w[k];
        rep->sigma[k] = sqrt(w[k] / w[0]);
        g_rms[k] = sqrt(w[k] / (double)m);
    }
    rep->sigma[r] = r < m && w[r] > 0.0 ? sqrt(w[r] / w[0]) : 0.0;
    rep->energy_lost = total > 0.0 ? 1.0 - kept / total : 0.0;
    for (int i = 0; i < s->nz; i++) {
        for (int k = 0; k < r; k++) {
            double acc = 0.0;
            for (int a = 0; a < m; a++)
                acc += s->z[(size_t)a * (size_t)s->nz + (size_t)i] *
                       U[(size_t)a * (size_t)m + (size_t)k];
            b->V[i][k] = (real_t)(acc / sqrt(w[k]));
        }
    }
    return CM_OK;
}

static int pod(snapset *s, int r, int ndof, cm_rom_basis *b,
               ct_rom_report *rep)
{
    const int m = s->m;
    double *C = malloc(sizeof(double) * (size_t)m * (size_t)m);
    double *U = malloc(sizeof(double) * (size_t)m * (size_t)m);
    double *w = malloc(sizeof(double) * (size_t)m * 3u);
    int rc = C && U && w ? CM_OK : CM_ERR_CAPACITY;
    if (rc == CM_OK) {
        center(s, ndof, b);
        correlation(s, b, ndof, C);
        rc = rl_sym_eig(m, C, w, U, w + m) == 0 ? CM_OK : CM_ERR_SINGULAR;
    }
    if (rc == CM_OK)
        rc = modes(s, r < m ? r : m - 1, w, U, b, rep);
    free(C);
    free(U);
    free(w);
    return rc;
}

/* ---- the basis' header ------------------------------------------------------ */
static void basis_header(const cm_flow *f, const snapset *s, int r,
                         int iters, cm_rom_basis *b)
{
    b->magic = CM_ROM_MAGIC;
    b->version = CM_ROM_VERSION;
    b->real_size = (unsigned)sizeof(real_t);
    b->iters = (unsigned)iters;
    cm_rom_scene(&f->prm, b->scene);
    b->nx = f->mesh.nx;
    b->ny = f->mesh.ny;
    b->nb = f->mesh.nb;
    b->nz = s->nz;
    b->r = r;
    double plo = s->ph[0], phi = s->ph[0], llo = s->lam[0], lhi = s->lam[0];
    for (int k = 0; k < s->m; k++) {
        plo = fmin(plo, s->ph[k]);
        phi = fmax(phi, s->ph[k]);
    }
    for (size_t k = 0; k < (size_t)s->m * (size_t)s->nn; k++) {
        llo = fmin(llo, s->lam[k]);
        lhi = fmax(lhi, s->lam[k]);
    }
    b->ph_lo = (real_t)plo;
    b->ph_hi = (real_t)phi;
    b->lam_lo = (real_t)llo;
    b->lam_hi = (real_t)lhi;
}

/* The live inputs' trained envelope (cm_rom_inputs): the scene's
 * crushing parameters and dt, and the inlet size: lambda_in over the
 * trajectories' feed sizes (collect), or a feed grading's mean size. */
static void input_envelope(const cm_model_params *prm, const ct_rom_opts *o,
                           cm_rom_basis *b)
{
    for (int j = 0; j < o->n_lam; j++) {
        cm_crush c = prm->crush;
        c.lambda_in = (real_t)o->lam[j];
        real_t v[CM_ROM_INPUT_N];
        cm_rom_inputs(&c, &prm->feed, prm->dt, v);
        for (int k = 0; k < CM_ROM_INPUT_N; k++) {
            b->in_lo[k] = j == 0 || v[k] < b->in_lo[k] ? v[k] : b->in_lo[k];
            b->in_hi[k] = j == 0 || v[k] > b->in_hi[k] ? v[k] : b->in_hi[k];
        }
    }
}

static void load_snapshot(const snapset *s, int k, const cm_rom_basis *b,
                          cm_flow *f, real_t *a);

/* ---- the test basis -------------------------------------------------------- */
/* An unknown held by a strong condition (cm__held_dofs: v at the inlet
 * and outlet, u at a sloped end's top corner): its row is not an
 * equation of the projection (V and Psi are 0 there). */
static int is_fixed(const cm_flow_mesh *m, int d)
{
    int held[CM__HELD_MAX];
    const int n = cm__held_dofs(m, held);
    for (int k = 0; k < n; k++) {
        if (held[k] == d) {
            return 1;
        }
    }
    return 0;
}

/* Y[:, c0 .. c0 + r) = J V at the flow's state (nz x ncol, column-major). */
static void jv_columns(cm_rom *st, cm_flow *f, int c0, int ncol, double *Y)
{
    cm__ctx c;
    int clamp = 0, g[CM__NN + CM_ROM_MAX_BUB];
    real_t re[CM__NE];
    const int nz = st->b->nz, r = st->b->r;
    cm__ctx_make(f, &c);
    for (int e = 0; e < f->mesh.nelem; e++) {
        const int ne = cm__rom_elem_eval(st, f, &c, e, g, re, 1, &clamp);
        for (int l = 0; l < ne; l++) {
            if (is_fixed(&f->mesh, g[l]))
                continue;
            for (int k = 0; k < r; k++)
                Y[(size_t)(c0 + k) * (size_t)nz + (size_t)g[l]] +=
                    (double)st->Kv[l * CM_ROM_MAX_MODES + k];
        }
    }
    (void)ncol;
}

/* Psi: the leading left singular vectors of Y (method of snapshots). */
static int left_vectors(const double *Y, int nz, int ncol, int nt,
                        cm_rom_basis *b)
{
    double *C = malloc(sizeof(double) * (size_t)ncol * (size_t)ncol);
    double *U = malloc(sizeof(double) * (size_t)ncol * (size_t)ncol);
    double *w = malloc(sizeof(double) * (size_t)ncol * 3u);
    int rc = C && U && w ? CM_OK : CM_ERR_CAPACITY;
    for (int a = 0; rc == CM_OK && a < ncol; a++) {
        for (int c = a; c < ncol; c++) {
            double acc = 0.0;
            for (int i = 0; i < nz; i++)
                acc += Y[(size_t)a * (size_t)nz + (size_t)i] *
                       Y[(size_t)c * (size_t)nz + (size_t)i];
            C[(size_t)a * (size_t)ncol + (size_t)c] = acc;
            C[(size_t)c * (size_t)ncol + (size_t)a] = acc;
        }
    }
    if (rc == CM_OK && rl_sym_eig(ncol, C, w, U, w + ncol) != 0)
        rc = CM_ERR_SINGULAR;
    for (int k = 0; rc == CM_OK && k < nt; k++) {
        if (!(w[k] > 1e-20 * w[0])) {
            rc = CM_ERR_SINGULAR;
            break;
        }
        for (int i = 0; i < nz; i++) {
            double acc = 0.0;
            for (int a = 0; a < ncol; a++)
                acc += Y[(size_t)a * (size_t)nz + (size_t)i] *
                       U[(size_t)a * (size_t)ncol + (size_t)k];
            b->P[i][k] = (real_t)(acc / sqrt(w[k]));
        }
    }
    free(C);
    free(U);
    free(w);
    return rc;
}

/* Y[:, c0 .. c0 + r) = J^-T W V at the flow's state (the fixed v rows
 * zeroed: their equation is v = 0, which every basis state meets): the
 * test space whose projection Psi^T R ~ V^T W J^-1 R ~ V^T W (z - z*)
 * makes the reduced solution the W-projection of the full one. */
static int error_columns(const cm_rom_basis *b, cm_flow *f, int c0,
                         double *Y, ct_jt *jt)
{
    const int nz = b->nz, nd = f->mesh.ndof;
    if (ct_jt_factor(jt, f, nz) != CM_OK)
        return CM_ERR_SINGULAR;
    for (int k = 0; k < b->r; k++) {
        double *y = Y + (size_t)(c0 + k) * (size_t)nz;
        for (int i = 0; i < nz; i++)
            y[i] = (double)b->wq[unknown_class(i, nd)] * (double)b->V[i][k];
        ct_jt_solve(jt, y);
        for (int i = 0; i < nd; i++)
            if (jt->held[i])
                y[i] = 0.0;
    }
    return CM_OK;
}

/* Every how many snapshots the test basis and the ECSW fit take a state:
 * ecsw_every, or sparser so that at most CT_ROM_ECSW_STATES are taken. */
static int sample_step(const snapset *s, const ct_rom_opts *o)
{
    const int sparse = (s->m + CT_ROM_ECSW_STATES - 1) / CT_ROM_ECSW_STATES;
    const int every = o->ecsw_every > sparse ? o->ecsw_every : sparse;
    return every > 0 ? every : 1;
}

static int test_basis(const snapset *s, const ct_rom_opts *o,
                      cm_rom_basis *b, cm_flow *f)
{
    static cm_rom st;
    real_t a[CM_ROM_MAX_MODES];
    const int every = sample_step(s, o);
    int nsub = 0;
    for (int k = 0; k < s->m; k += every)
        nsub++;
    const int ncol = nsub * b->r;
    if (ncol < 1 || b->nz < 1)
        return CM_ERR_SINGULAR;
    double *Y = calloc((size_t)ncol * (size_t)b->nz, sizeof(double));
    if (Y == NULL)
        return CM_ERR_CAPACITY;
    memset(&st, 0, sizeof st);
    st.b = b;
    ct_jt jt;
    int c0 = 0, rc = CM_OK;
    memset(&jt, 0, sizeof jt);
    for (int k = 0; k < s->m && rc == CM_OK; k += every, c0 += b->r) {
        load_snapshot(s, k, b, f, a);
        cm__rom_expand(b, a, f);
        if (o->error_test)
            rc = error_columns(b, f, c0, Y, &jt);
        else
            jv_columns(&st, f, c0, ncol, Y);
    }
    b->nt = o->test < ncol ? o->test : ncol;
    if (rc == CM_OK)
        rc = left_vectors(Y, b->nz, ncol, b->nt, b);
    free(Y);
    ct_jt_free(&jt);
    return rc;
}

/* ---- ECSW ---------------------------------------------------------------- */
/* Snapshot k's lambda and sample into the flow and its projected reduced
 * coordinates (the centred snapshot plus zbar is the state). */
static void load_snapshot(const snapset *s, int k, const cm_rom_basis *b,
                          cm_flow *f, real_t *a)
{
    const int nd = f->mesh.ndof;
    const double *z = s->z + (size_t)k * (size_t)s->nz;
    for (int i = 0; i < s->nz; i++) {
        real_t v = (real_t)z[i] + b->zbar[i];
        if (i < nd)
            f->st.q[i] = v;
        else
            f->st.qb[i - nd] = v;
    }
    for (int n = 0; n < s->nn; n++)
        f->lambda[n] = (real_t)s->lam[(size_t)k * (size_t)s->nn + (size_t)n];
    f->st.ph = (real_t)s->ph[k];
    cm__rom_project(b, f, a);
}

/* A deterministic perturbation of the reduced coordinates: mode k moved
 * by u PERTURB rms_k, u in [-1, 1] from a hash of (t, k), rms_k =
 * sqrt(mu_k / m) the snapshots' spread in that mode: states off the
 * solution manifold, as Newton's iterates are, so that the weights also
 * reproduce the residual's variation (its Jacobian) there. */
#define PERTURB 0.1

static void perturb_state(int t, int r, real_t *a)
{
    unsigned h = 2166136261u ^ (unsigned)t;
    for (int k = 0; k < r; k++) {
        h = (h ^ (unsigned)k) * 16777619u;
        h ^= h >> 13;
        const double u = (double)(h % 2001u) / 1000.0 - 1.0;
        a[k] += (real_t)(PERTURB * u * g_rms[k]);
    }
}

/* Rows t r .. t r + r - 1 of G (column-major, ld rows) at the flow's
 * state: the contribution of every element. */
static void contrib_rows(cm_rom *st, cm_flow *f, int row0, int ld,
                         double *G)
{
    real_t out[CM_ROM_MAX_TEST];
    const int r = st->b->nt;
    for (int e = 0; e < f->mesh.nelem; e++) {
        cm__rom_elem_contrib(st, f, e, out);
        for (int k = 0; k < r; k++)
            G[(size_t)e * (size_t)ld + (size_t)(row0 + k)] = (double)out[k];
    }
}

/* The state of training row block t: snapshot k, perturbed when p > 0. */
static void train_state(const snapset *s, int k, int p, int t, cm_rom *st,
                        cm_flow *f)
{
    real_t a[CM_ROM_MAX_MODES];
    load_snapshot(s, k, st->b, f, a);
    if (p > 0)
        perturb_state(t, st->b->r, a);
    cm__rom_expand(st->b, a, f);
}

static double fit_error(const double *G, int m, int n, const double *w)
{
    double e2 = 0.0, b2 = 0.0;
    for (int i = 0; i < m; i++) {
        double bi = 0.0, gi = 0.0;
        for (int e = 0; e < n; e++) {
            bi += G[(size_t)e * (size_t)m + (size_t)i];
            gi += w[e] * G[(size_t)e * (size_t)m + (size_t)i];
        }
        e2 += (gi - bi) * (gi - bi);
        b2 += bi * bi;
    }
    return b2 > 0.0 ? sqrt(e2 / b2) : 0.0;
}

typedef struct {
    int rows, n;
    double *G, *bvec, *x, *work;
    int *iwork;
} ecsw_sys;

static int ecsw_alloc(ecsw_sys *e, int rows, int n)
{
    memset(e, 0, sizeof *e);
    if (rows < 1 || n < 1)
        return -1;
    e->rows = rows;
    e->n = n;
    e->G = calloc((size_t)rows * (size_t)n, sizeof(double));
    e->bvec = calloc((size_t)rows, sizeof(double));
    e->x = calloc((size_t)n, sizeof(double));
    e->work = calloc((size_t)RL_NNLS_WORK(rows, n), sizeof(double));
    e->iwork = calloc((size_t)RL_NNLS_IWORK(n), sizeof(int));
    return e->G && e->bvec && e->x && e->work && e->iwork ? 0 : -1;
}

static void ecsw_free(ecsw_sys *e)
{
    free(e->G);
    free(e->bvec);
    free(e->x);
    free(e->work);
    free(e->iwork);
}

/* G of the training (hold = 0) or hold-out (hold = 1) snapshots. */
static int ecsw_build(const snapset *s, const ct_rom_opts *o, int hold,
                      cm_rom *st, cm_flow *f, ecsw_sys *e)
{
    const int every = sample_step(s, o);
    const int r = st->b->nt, per = 1 + (hold ? 0 : o->perturb);
    const int off = hold ? every / 2 : 0;
    int nt = 0;
    for (int k = off; k < s->m; k += every)
        nt++;
    if (ecsw_alloc(e, nt * per * r, f->mesh.nelem) != 0)
        return CM_ERR_CAPACITY;
    int t = 0;
    for (int k = off; k < s->m; k += every) {
        for (int p = 0; p < per; p++, t++) {
            train_state(s, k, p, t, st, f);
            contrib_rows(st, f, t * r, e->rows, e->G);
        }
    }
    for (int i = 0; i < e->rows; i++)
        for (int c = 0; c < e->n; c++)
            e->bvec[i] += e->G[(size_t)c * (size_t)e->rows + (size_t)i];
    return CM_OK;
}

static int ecsw(const snapset *s, const ct_rom_opts *o, cm_rom_basis *b,
                cm_flow *f, ct_rom_report *rep)
{
    static cm_rom st;
    ecsw_sys tr, ho;
    memset(&st, 0, sizeof st);
    st.b = b;
    memset(&ho, 0, sizeof ho);
    int rc = ecsw_build(s, o, 0, &st, f, &tr);
    int nnz = -1;
    if (rc == CM_OK)
        nnz = rl_nnls(tr.rows, tr.n, tr.G, tr.bvec, tr.x, o->ecsw_tol, 0.0,
                      4 * tr.n, tr.work, tr.iwork);
    if (rc == CM_OK && (nnz <= 0 || nnz > CM_ROM_MAX_SAMPLE))
        rc = nnz > CM_ROM_MAX_SAMPLE ? CM_ERR_CAPACITY : CM_ERR_SINGULAR;
    if (rc == CM_OK) {
        rep->ecsw_rows = tr.rows;
        rep->ecsw_fit = fit_error(tr.G, tr.rows, tr.n, tr.x);
        b->ns = 0;
        for (int c = 0; c < tr.n; c++) {
            if (tr.x[c] > 0.0) {
                b->se[b->ns] = c;
                b->we[b->ns++] = (real_t)tr.x[c];
            }
        }
        rc = ecsw_build(s, o, 1, &st, f, &ho);
    }
    if (rc == CM_OK)
        rep->ecsw_holdout = fit_error(ho.G, ho.rows, ho.n, tr.x);
    ecsw_free(&tr);
    ecsw_free(&ho);
    return rc;
}

/* dQ_out/dz: Q_out is linear in the state (the outlet integral of u.n,
 * cm_flow_diagnostics), so g_i = Q(e_i) - Q(0), once per basis. */
static void q_gradient(cm_flow *f, int nz, double *g)
{
    static cm_flow_state keep;
    cm_flow_info info;
    const int nd = f->mesh.ndof;
    keep = f->st;
    memset(f->st.q, 0, sizeof(real_t) * (size_t)nd);
    memset(f->st.qb, 0, sizeof(real_t) * (size_t)(nz - nd));
    cm_flow_diagnostics(f, &info);
    const double q0 = (double)info.Q_out;
    for (int i = 0; i < nz; i++) {
        real_t *zi = i < nd ? &f->st.q[i] : &f->st.qb[i - nd];
        *zi = CM_R(1.0);
        cm_flow_diagnostics(f, &info);
        g[i] = (double)info.Q_out - q0;
        *zi = CM_R(0.0);
    }
    f->st = keep;
}

/* psi = J^-T g at the flow's state (the band J^T of rom_jt.c). */
static int adjoint(cm_flow *f, int nz, const double *g, ct_jt *jt,
                   double *x, real_t *psi)
{
    const int rc = ct_jt_factor(jt, f, nz);
    if (rc != CM_OK)
        return rc;
    memcpy(x, g, sizeof(double) * (size_t)nz);
    ct_jt_solve(jt, x);
    for (int i = 0; i < nz; i++)
        psi[i] = (real_t)x[i];
    return CM_OK;
}

/* The Jacobian table: the hyper-reduced Jr (the online one, sampled
 * elements and weights) at nj projected snapshots spread evenly over the
 * set, so that every trajectory and stroke phase has entries. */
static int jacobian_table(const snapset *s, int nj, cm_rom_basis *b,
                          cm_flow *f)
{
    static cm_rom st;
    real_t a[CM_ROM_MAX_MODES];
    int clamp = 0, rc = CM_OK;
    ct_jt jt;
    double *g = malloc(sizeof(double) * 2u * (size_t)b->nz);
    if (g == NULL)
        return CM_ERR_CAPACITY;
    memset(&jt, 0, sizeof jt);
    memset(&st, 0, sizeof st);
    st.b = b;
    q_gradient(f, b->nz, g);
    b->nj = nj < s->m ? nj : s->m;
    for (int j = 0; j < b->nj && rc == CM_OK; j++) {
        const int k = (int)(((long)j * (long)s->m) / (long)b->nj);
        load_snapshot(s, k, b, f, a);
        cm__rom_expand(b, a, f);
        cm__rom_system(&st, f, 1, &clamp);
        memcpy(b->aj[j], a, sizeof(real_t) * (size_t)b->r);
        b->phj[j] = (real_t)s->ph[k];
        memcpy(b->Jt[j], st.Jr, sizeof st.Jr);
        rc = adjoint(f, b->nz, g, &jt, g + b->nz, b->psi[j]);
    }
    free(g);
    ct_jt_free(&jt);
    return rc;
}

/* The basis' own error: Q_out of each projected snapshot. */
static void projection_error(const snapset *s, const cm_rom_basis *b,
                             cm_flow *f, ct_rom_report *rep)
{
    real_t a[CM_ROM_MAX_MODES];
    cm_flow_info info;
    rep->proj_q_err = 0.0;
    for (int k = 0; k < s->m; k++) {
        load_snapshot(s, k, b, f, a);
        cm__rom_expand(b, a, f);
        cm_flow_diagnostics(f, &info);
        const double e = fabs((double)info.Q_out - s->Q[k]) / fabs(s->Q[k]);
        rep->proj_q_err = fmax(rep->proj_q_err, e);
    }
}

/* A stroke's sums of Q_out, mean_speed and lambda_out_flux of the full
 * (f) and of the reduced tick as a run publishes them (r, held and
 * flagged ticks too), over the ticks the full one solved ok. */
typedef struct {
    double f[3], r[3];
    int n;
} pair_sum;

static void pair_add(pair_sum *p, const snapset *s, int at,
                     const cm_outputs *o)
{
    const double f[3] = {s->Q[at], s->U[at], s->L[at]};
    const double r[3] = {(double)o->Q_out, (double)o->mean_speed,
                         (double)o->lambda_out_flux};
    for (int k = 0; k < 3; k++) {
        p->f[k] += f[k];
        p->r[k] += r[k];
    }
    p->n++;
}

/* The largest relative error of p's reduced means, and p cleared. */
static double pair_take(pair_sum *p)
{
    double e = 0.0;
    for (int k = 0; k < 3 && p->n > 0; k++)
        e = fmax(e, p->f[k] != 0.0 ? fabs(p->r[k] / p->f[k] - 1.0) : 0.0);
    memset(p, 0, sizeof *p);
    return e;
}

/* Reduced tick o at the first trajectory's tick of snapshot at into the
 * certificate's count: within CT_ROM_CALIB_TOL of the full one, its
 * residual over r_scale into *rmax. */
static void calib_tick(const cm_outputs *o, const snapset *s, int at,
                       double r_scale, ct_rom_report *rep, double *rmax)
{
    if (o->flow_held || o->tick_kind != CM_TICK_REDUCED)
        return;
    /* the reduction's own error: its output before the adjoint
     * correction (the certificate's meaning, docs/rom.md) */
    const double q =
        (double)o->Q_out / (double)cm__rom_adjoint_factor(o->q_err_est);
    rep->calib_ticks++;
    if (fabs(q / s->Q[at] - 1.0) <= CT_ROM_CALIB_TOL) {
        rep->calib_ok++;
        *rmax = fmax(*rmax, (double)o->residual / r_scale);
    }
}

/* The certificate's residual bound (b->res_tol): the reduced tick, without
 * fallback and with the b->iters chord iterations a run uses by default,
 * reruns the first trajectory's samples; over its ticks within
 * CT_ROM_CALIB_TOL of the full-order tick's Q_out (the snapshot of the same
 * tick), the largest residual over r_scale, times CT_ROM_RES_MARGIN.  A
 * finer mesh's residual of an accurate reduced state is larger: its
 * fine-scale projection error weighs more in ||R||, not in the outputs.
 * The same run's stroke means against the full tick's give
 * rep->stroke_err (the bounded path's error in what a run reports). */
static int calibrate(const cm_model_params *prm, const ct_rom_opts *o,
                     const snapset *s, cm_rom_basis *b, ct_rom_report *rep)
{
    cm_model_params p = *prm;
    cm_outputs out;
    pair_sum ps;
    const double R = o->R[0], phh = 0.5 * (s->lo0 + s->hi0);
    const int tps = ticks_per_stroke(R, (double)prm->dt);
    p.crush.lambda_in = (real_t)o->lam[0];
    int rc = cm_model_init(&g_train, &p, cm_stroke_ph((real_t)s->lo0,
                                                      (real_t)phh,
                                                      (real_t)R, 0));
    if (rc == CM_OK)
        rc = cm_model_set_rom(&g_train, b);
    if (rc == CM_OK)
        rc = cm_model_set_rom_options(&g_train, (int)b->iters, 0);
    const int n = s->n0;
    double rmax = 0.0;
    memset(&ps, 0, sizeof ps);
    rep->stroke_err = 0.0;
    for (int k = 1, at = 0; k <= n && rc == CM_OK; k++) {
        const real_t ph = cm_stroke_ph((real_t)s->lo0, (real_t)phh,
                                       (real_t)R,
                                       (real_t)((double)k * (double)p.dt));
        (void)cm_model_step(&g_train, ph, &out);
        while (at < s->m && s->kt[at] >= 0 && s->kt[at] < k)
            at++;
        if (at < s->m && s->kt[at] == k) {
            pair_add(&ps, s, at, &out);
            calib_tick(&out, s, at, (double)g_train.flow.mesh.r_scale, rep,
                       &rmax);
        }
        if (k % tps == 0 || k == n)
            rep->stroke_err = fmax(rep->stroke_err, pair_take(&ps));
    }
    b->res_tol = (real_t)(CT_ROM_RES_MARGIN * rmax);
    rep->res_tol = (double)b->res_tol;
    return rc;
}

/* ---- the fine trainer's output correction ------------------------------- */
static cm_model g_fine, g_half;

/* The corrected outputs of o, in the table's order. */
static void corr_outputs(const cm_outputs *o, real_t v[CM_ROM_NCORR])
{
    v[0] = o->Q_out;
    v[1] = o->mean_speed;
    v[2] = o->lambda_out;
    v[3] = o->lambda_out_flux;
}

/* The correction's target of the fine outputs f (Q_out, mean_speed,
 * lambda_out, lambda_out_flux) into y: f itself, or with h, the half
 * mesh's, their order-1 extrapolation (docs/rom.md "Richardson"). */
static void corr_target(const real_t *f, const real_t *h, double *y)
{
    for (int k = 0; k < CM_ROM_NCORR; k++)
        y[k] = h != NULL ? ct_richardson((double)f[k], (double)h[k])
                         : (double)f[k];
    if (h != NULL) /* M(|u|) takes Q_out's relative step */
        y[1] = (double)f[1] * ct_richardson_ratio((double)f[0], (double)h[0]);
}

/* Tick t of b's correction table: the features of the coarse outputs oc
 * at sample ph and ln(target / coarse) of Q_out, mean_speed, lambda_out
 * and lambda_out_flux, the target corr_target makes of the fine outputs
 * of and, when oh is given, of its half mesh's; 0, or -1 when an output
 * or its target is not positive. */
static int corr_row(cm_rom_basis *b, int t, real_t ph, const cm_outputs *oc,
                    const cm_outputs *of, const cm_outputs *oh)
{
    real_t c[CM_ROM_NCORR], f[CM_ROM_NCORR], h[CM_ROM_NCORR];
    double y[CM_ROM_NCORR];
    corr_outputs(oc, c);
    corr_outputs(of, f);
    if (oh != NULL)
        corr_outputs(oh, h);
    corr_target(f, oh != NULL ? h : NULL, y);
    for (int k = 0; k < CM_ROM_NCORR; k++)
        if (!(c[k] > 0) || !(y[k] > 0.0))
            return -1;
    cm__rom_features(b, ph, oc->lambda_out_flux, oc->Q_out, b->kx[t]);
    for (int k = 0; k < CM_ROM_NCORR; k++)
        b->ky[t][k] = (real_t)log(y[k] / (double)c[k]);
    return 0;
}

/* corr_rows' models at ph0: the trainer's mesh (g_train), the fine one
 * (g_fine) and, for fine_order 1, the fine one's half (g_half). */
static int corr_init(const cm_model_params *p, const ct_rom_opts *o,
                     real_t ph0)
{
    cm_model_params pf = *p;
    pf.flow.nx = o->fine_nx;
    pf.flow.ny = o->fine_ny;
    int rc = cm_model_init(&g_train, p, ph0);
    if (rc == CM_OK)
        rc = cm_model_init(&g_fine, &pf, ph0);
    pf.flow.nx = o->fine_nx / 2;
    pf.flow.ny = o->fine_ny / 2;
    if (rc == CM_OK && o->fine_order == 1)
        rc = cm_model_init(&g_half, &pf, ph0);
    return rc;
}

/* The fine model's stroke sums (for when its transient has settled);
 * at a stroke's last tick k (of tps), 1 when the correction's trajectory
 * is done: past the first trajectory's n0 ticks, and with
 * o->fine_max_ticks > 0 also settled or out of ticks (a next stroke
 * would pass fine_max_ticks). */
static int corr_done(const ct_rom_opts *o, int k, int tps, int n0,
                     stroke_sum *prev, stroke_sum *cur)
{
    const int calm = settled(prev, cur, CT_ROM_TABLE_TOL);
    *prev = *cur;
    memset(cur, 0, sizeof *cur);
    return k >= n0 && (o->fine_max_ticks <= 0 || calm ||
                       k + tps > o->fine_max_ticks);
}

/* A full table, past the first trajectory: of the rows from n1 on (the
 * extension's), every other one dropped, and its rows taken every 2
 * every-th tick from now on (the first trajectory's rows n1 and before
 * are kept: the transient a run starts with).  The rows left. */
static int corr_thin(cm_rom_basis *b, int n1, int n, int *every)
{
    int m = n1;
    for (int t = n1; t < n; t += 2, m++) {
        memcpy(b->kx[m], b->kx[t], sizeof b->kx[0]);
        memcpy(b->ky[m], b->ky[t], sizeof b->ky[0]);
    }
    *every *= 2;
    return m;
}

/* The coarse (g_train), the fine (g_fine) and, for fine_order 1, the
 * fine's half-mesh (g_half) full-order models side by side, on the
 * scene's own stroke (eq. 25c from lo about phh), for as many ticks as
 * the first trajectory, and with o->fine_max_ticks stroke by stroke on
 * until the fine model has settled (corr_done); a row for every
 * (every-th, to fit CM_ROM_MAX_KNN, half of it with an extension;
 * corr_thin thins the extension's rows when they fill the rest) tick all
 * ran ok and solved.  The rows, or a negative cm_ error. */
static int corr_rows(const cm_model_params *prm, const ct_rom_opts *o,
                     const snapset *s, double lo, double phh, cm_rom_basis *b,
                     ct_rom_report *rep)
{
    cm_model_params p = *prm;
    cm_outputs oc, of, oh;
    stroke_sum prev, cur;
    const double R = o->R[0];
    p.crush.lambda_in = (real_t)o->lam[0];
    const real_t ph0 = cm_stroke_ph((real_t)lo, (real_t)phh, (real_t)R, 0);
    const int rc = corr_init(&p, o, ph0);
    if (rc != CM_OK)
        return rc;
    const int most = o->fine_max_ticks > s->n0 ? o->fine_max_ticks : s->n0;
    /* the first trajectory's ticks fill the table, or with an extension
     * half of it */
    const int cap = most > s->n0 ? CM_ROM_MAX_KNN / 2 : CM_ROM_MAX_KNN;
    int every = (s->n0 + cap - 1) / cap, n1 = 0;
    const int tps = ticks_per_stroke(R, (double)p.dt);
    const int extrap = o->fine_order == 1;
    int n = 0;
    memset(&prev, 0, sizeof prev);
    memset(&cur, 0, sizeof cur);
    for (int k = 1; k <= most; k++) {
        const real_t ph = cm_stroke_ph((real_t)lo, (real_t)phh, (real_t)R,
                                       (real_t)((double)k * (double)p.dt));
        (void)cm_model_step(&g_train, ph, &oc);
        (void)cm_model_step(&g_fine, ph, &of);
        if (extrap)
            (void)cm_model_step(&g_half, ph, &oh);
        sum_add(&cur, &of);
        if (k == s->n0 + 1) { /* the extension's rows from here */
            n1 = n;
            every = 1;
        }
        if (n == CM_ROM_MAX_KNN && k % every == 0)
            n = corr_thin(b, n1, n, &every); /* only for a row to come */
        if (k % every == 0 && tick_ok(&oc) && tick_ok(&of) &&
            (!extrap || tick_ok(&oh)))
            n += corr_row(b, n, ph, &oc, &of, extrap ? &oh : NULL) == 0;
        rep->corr_ticks = k;
        if (k % tps == 0 && corr_done(o, k, tps, s->n0, &prev, &cur))
            break;
    }
    return n;
}

/* 1 / the range of each feature over the table (1 for a constant one). */
static void corr_scale(cm_rom_basis *b)
{
    for (int k = 0; k < CM_ROM_NKF; k++) {
        double lo = (double)b->kx[0][k], hi = lo;
        for (int t = 1; t < b->nk; t++) {
            lo = fmin(lo, (double)b->kx[t][k]);
            hi = fmax(hi, (double)b->kx[t][k]);
        }
        b->kscale[k] = (real_t)(hi > lo ? 1.0 / (hi - lo) : 1.0);
    }
}

/* rms of ln(fine / coarse) over the table, and of its leave-one-out
 * error: what the correction leaves of the fine model's difference. */
static void corr_quality(const cm_rom_basis *b, ct_rom_report *rep)
{
    double e0[CM_ROM_NCORR] = {0}, e1[CM_ROM_NCORR] = {0};
    for (int t = 0; t < b->nk; t++) {
        real_t y[CM_ROM_NCORR];
        cm__rom_knn(b, b->kx[t], t, y);
        for (int k = 0; k < CM_ROM_NCORR; k++) {
            const double a = (double)b->ky[t][k], d = a - (double)y[k];
            e0[k] += a * a;
            e1[k] += d * d;
        }
    }
    for (int k = 0; k < CM_ROM_NCORR; k++) {
        rep->corr_rms[k] = sqrt(e0[k] / b->nk);
        rep->corr_fit[k] = sqrt(e1[k] / b->nk);
    }
}

/* b's correction table from the full model on the fine mesh (o->fine_nx x
 * o->fine_ny, docs/rom.md "The fine trainer's correction").  Its
 * trajectory runs the scene's stroke, not the basis's widened one: beyond
 * the stroke the flow nears runaway, the two meshes' crushing parts, and
 * those ticks' ratios are of two different states (seed 106). */
static int fine_correction(const cm_model_params *prm, double ph_low,
                           double ph_high, const ct_rom_opts *o,
                           const snapset *s, cm_rom_basis *b,
                           ct_rom_report *rep)
{
    const int n = corr_rows(prm, o, s, ph_low, ph_high, b, rep);
    if (n < 0)
        return n;
    rep->corr_rows = n;
    if (n < 4 * CM_ROM_KNN)
        return CT_ROM_ERR_FEW_CORR;
    b->nk = n;
    b->fine_nx = o->fine_nx;
    b->fine_ny = o->fine_ny;
    b->fine_order = o->fine_order;
    corr_scale(b);
    corr_quality(b, rep);
    return CM_OK;
}

int ct_rom_train(const cm_model_params *prm, double ph_low, double ph_high,
                 const ct_rom_opts *o, cm_rom_basis *b, ct_rom_report *rep)
{
    snapset s;
    const uint64_t t0 = hal_time_us();
    memset(rep, 0, sizeof *rep);
    rep->error_test = o->error_test;
    if (o->modes < 1 || o->modes > CM_ROM_MAX_MODES || o->n_R < 1 ||
        o->iters < 1 || o->iters > CM_ROM_MAX_ITERS ||
        o->n_lam < 1 || o->n_R > CT_ROM_MAX_TRAJ ||
        o->n_lam > CT_ROM_MAX_TRAJ || o->strokes < 1 || o->max_ticks < 0)
        return CM_ERR_ARG;
    int per = 0;
    for (int i = 0; i < o->n_R; i++)
        per += o->strokes * ticks_per_stroke(o->R[i], (double)prm->dt);
    const int nx = prm->flow.nx, ny = prm->flow.ny;
    const int nb = prm->flow.bubbles == 2 ? 3 : 2 * prm->flow.bubbles;
    const int nn = (nx + 1) * (ny + 1), nz = 3 * nn + nx * ny * nb;
    if (nb > CM_ROM_MAX_BUB)
        return CM_ERR_ARG;
    int rc = snap_alloc(&s, per * o->n_lam, nz, nn);
    if (rc == CM_OK)
        rc = collect(prm, ph_low, ph_high, o, &s, rep);
    rep->snapshots = s.m;
    cm_flow *f = &g_train.flow;
    rep->stage = "snapshots";
    if (rc == CM_OK) {
        memset(b, 0, sizeof *b);
        basis_header(f, &s, o->modes < s.m ? o->modes : s.m - 1, o->iters, b);
        input_envelope(prm, o, b);
        rep->stage = "POD";
        rc = pod(&s, b->r, f->mesh.ndof, b, rep);
    }
    if (rc == CM_OK) {
        rep->stage = "test basis";
        rc = test_basis(&s, o, b, f);
    }
    if (rc == CM_OK) {
        rep->stage = "ECSW";
        rc = ecsw(&s, o, b, f, rep);
    }
    if (rc == CM_OK) {
        rep->stage = "Jacobian table";
        rc = jacobian_table(&s, o->jacobians, b, f);
    }
    if (rc == CM_OK)
        projection_error(&s, b, f, rep);
    if (rc == CM_OK) {
        rep->stage = "certificate"; /* cm_model_set_rom checks b first */
        rc = calibrate(prm, o, &s, b, rep);
    }
    if (rc == CM_OK && o->fine_nx > 0) {
        rep->stage = "fine correction";
        rc = fine_correction(prm, ph_low, ph_high, o, &s, b, rep);
    }
    snap_free(&s);
    rep->seconds = (double)(hal_time_us() - t0) * 1e-6;
    return rc == CM_OK ? cm_rom_check(b) : rc;
}
