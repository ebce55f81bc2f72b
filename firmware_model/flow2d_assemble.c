/*
 * flow2d_assemble.c - the mapped mesh, global assembly with static
 * condensation of the element bubbles, and the banded Newton solve of the
 * 2D flow problem (paper sec. 3.2 and 4; docs/flow2d.md).
 *
 * Node k = i (ny+1) + j carries (u, v, p) at 3k..3k+2.  The nodes of an
 * element differ by at most ny+2 in k, so the condensed matrix has
 * kl = ku = 3 (ny+2) + 2.  The bubbles of an element couple only to that
 * element's 12 nodal unknowns; they are eliminated element by element
 * (Schur complement) before the global banded LU and recovered after it:
 *     Kbb db = -(rb + Kbn dn),  Kc = Knn - Knb Kbb^-1 Kbn,
 *     rc = rn - Knb Kbb^-1 rb.
 */
#include <stddef.h>
#include <string.h>

#include "flow2d_int.h"
#include "lib_int.h"

#define NB_MAX CM_FLOW_MAX_BUB
#define NCOL (CM__NN + 1) /* columns of X = Kbb^-1 [Kbn | rb] */

/* Gauss points of the 2-point rule (exact for int N_a det J). */
#define G2 CM_R(0.57735026918962576451)

static int node_of(const cm_flow_mesh *m, int i, int j)
{
    return CM_FLOW_NODE(m->ny, i, j);
}

/* Global node of local node a of element (i, j). */
static int elem_node(const cm_flow_mesh *m, int i, int j, int a)
{
    static const int di[4] = {0, 1, 1, 0}, dj[4] = {0, 0, 1, 1};
    return node_of(m, i + di[a], j + dj[a]);
}

/* ||int F.N_a||_2 over the nodal velocity rows = |F| sqrt(sum A_a^2),
 * A_a = int N_a dx; the scale of the convergence tolerance. */
static real_t gravity_scale(const cm_flow_mesh *m, real_t *work)
{
    for (int k = 0; k < m->nnode; k++) {
        work[k] = CM_R(0.0);
    }
    const real_t gp[2] = {-G2, G2};
    for (int i = 0; i < m->nx; i++) {
        for (int j = 0; j < m->ny; j++) {
            for (int g = 0; g < 4; g++) {
                real_t N[4], Nxi[4], Neta[4], B[3], Bxi[3], Beta[3];
                real_t xx = CM_R(0.0), xe = CM_R(0.0), yx = CM_R(0.0),
                       ye = CM_R(0.0);
                cm__shape(gp[g % 2], gp[g / 2], N, Nxi, Neta, B, Bxi, Beta);
                for (int a = 0; a < 4; a++) {
                    int k = elem_node(m, i, j, a);
                    xx += Nxi[a] * m->x[k];
                    xe += Neta[a] * m->x[k];
                    yx += Nxi[a] * m->y[k];
                    ye += Neta[a] * m->y[k];
                }
                real_t det = xx * ye - xe * yx;
                for (int a = 0; a < 4; a++) {
                    work[elem_node(m, i, j, a)] += N[a] * det;
                }
            }
        }
    }
    real_t s = CM_R(0.0);
    for (int k = 0; k < m->nnode; k++) {
        s += work[k] * work[k];
    }
    return CM_SQRT(s);
}

/* Diameter (longer diagonal) and size normal to the walls,
 * |K| / (mean length of the base and top edges), of element (i, j). */
static void elem_sizes(cm_flow_mesh *m, int i, int j)
{
    int k0 = elem_node(m, i, j, 0), k1 = elem_node(m, i, j, 1);
    int k2 = elem_node(m, i, j, 2), k3 = elem_node(m, i, j, 3);
    real_t ax = m->x[k2] - m->x[k0], ay = m->y[k2] - m->y[k0];
    real_t bx = m->x[k3] - m->x[k1], by = m->y[k3] - m->y[k1];
    real_t d1 = ax * ax + ay * ay, d2 = bx * bx + by * by;
    real_t area = CM_R(0.5) * CM_FABS(ax * by - ay * bx);
    real_t lb = CM_SQRT((m->x[k1] - m->x[k0]) * (m->x[k1] - m->x[k0]) +
                        (m->y[k1] - m->y[k0]) * (m->y[k1] - m->y[k0]));
    real_t lt = CM_SQRT((m->x[k2] - m->x[k3]) * (m->x[k2] - m->x[k3]) +
                        (m->y[k2] - m->y[k3]) * (m->y[k2] - m->y[k3]));
    m->he[i * m->ny + j] = CM_SQRT(d1 > d2 ? d1 : d2);
    m->hn[i * m->ny + j] = CM_R(2.0) * area / (lb + lt);
}

/* The map at the volume Gauss points of element (i, j) (the kernel's
 * cache: the mesh is fixed between builds). */
static void elem_geo_cache(cm_flow_mesh *m, int nq, int i, int j)
{
    real_t x[4], y[4];
    for (int a = 0; a < 4; a++) {
        const int k = elem_node(m, i, j, a);
        x[a] = m->x[k];
        y[a] = m->y[k];
    }
    cm__elem_geo(nq, x, y, m->shape, m->gp[i * m->ny + j]);
}

int cm__mesh_build(cm_flow_mesh *m, const cm_channel *geo,
                   const cm_flow_params *prm, real_t *scratch)
{
    m->geo = *geo;
    if (cm_mesh_columns(geo, m->nx, prm->grading, m->xc) != CM_OK ||
        cm_mesh_rows(m->ny, prm->wall_grading, m->eta) != CM_OK) {
        return CM_ERR_ARG;
    }
    for (int i = 0; i <= m->nx; i++) {
        real_t x = m->xc[i];
        real_t h = cm_h(geo, x); /* eq. (22) */
        for (int j = 0; j <= m->ny; j++) {
            int k = node_of(m, i, j);
            m->x[k] = x;
            m->y[k] = h * m->eta[j];
            m->corner[k] = (unsigned char)cm_singular_corner(geo, x,
                                                             m->y[k]);
        }
    }
    const int cached = prm->quad * prm->quad <= CM_FLOW_GP_MAX;
    if (cached) {
        cm__elem_shape_table(prm->quad, m->shape);
    }
    for (int i = 0; i < m->nx; i++) {
        for (int j = 0; j < m->ny; j++) {
            elem_sizes(m, i, j);
            if (cached) {
                elem_geo_cache(m, prm->quad, i, j);
            }
        }
    }
    m->gp_nq = cached ? prm->quad : 0;
    m->r_scale = gravity_scale(m, scratch);
    return CM_OK;
}

void cm__ctx_make(const cm_flow *f, cm__ctx *c)
{
    c->prm = &f->prm;
    c->geo = f->mesh.geo;
    c->ph = f->st.ph;
    c->p_step = f->mesh.p_step;
    c->Lambda = f->mesh.Lambda;
    c->Fx = -CM_SIN(f->prm.theta); /* F = (-sin th, -cos th), model-notes */
    c->Fy = -CM_COS(f->prm.theta);
    c->nbub = f->prm.bubbles == 1 ? 1 : 3;
    c->nq = f->prm.quad;
    c->rot = f->prm.bubbles == 2;
    c->r_ref = 0;
}

void cm__elem_gather(const cm_flow *f, const real_t *q, const real_t *qb,
                     int i, int j, cm__elem *e)
{
    const cm_flow_mesh *m = &f->mesh;
    const int nb = m->nb;
    for (int a = 0; a < 4; a++) {
        int k = elem_node(m, i, j, a);
        e->x[a] = m->x[k];
        e->y[a] = m->y[k];
        e->lam[a] = f->lambda[k];
        for (int c = 0; c < 3; c++) {
            e->q[3 * a + c] = q[3 * k + c];
        }
    }
    const int ok = m->gp_nq == f->prm.quad;
    e->gp = ok ? m->gp[i * m->ny + j] : NULL;
    e->shape = ok ? m->shape : NULL;
    const real_t *b = qb + (size_t)(i * m->ny + j) * (size_t)nb;
    if (f->prm.bubbles == 2) {
        /* the rotated pair in the kernel's 3-bubble layout: (u, v) =
         * b0 (b, 0) + b1 (0, b) + b2 (eta b, xi b) */
        e->q[CM__NN + 0] = b[0];
        e->q[CM__NN + 1] = b[1];
        e->q[CM__NN + 2] = CM_R(0.0); /* u of xi b  */
        e->q[CM__NN + 3] = b[2];      /* v of xi b  */
        e->q[CM__NN + 4] = b[2];      /* u of eta b */
        e->q[CM__NN + 5] = CM_R(0.0); /* v of eta b */
    } else {
        for (int l = 0; l < nb; l++) {
            e->q[CM__NN + l] = b[l];
        }
    }
    e->he = m->hn[i * m->ny + j];
    e->base = j == 0;
    e->top = j == m->ny - 1;
    e->outlet = i == 0;
    e->inlet = i == m->nx - 1;
}

#if CM_FULL_ORDER /* the condensation and the band (not in the loaded-model
                    * build, CM_FULL_ORDER 0) */
/* Rows r of rw (with multipliers f) minus f times the pivot row pc, in
 * the columns [l0, w): the pivot entry is loaded once for five rows. */
static void elim5(const real_t *pc, real_t *const *rw, const real_t *f,
                  int l0, int w)
{
    real_t *r0 = rw[0], *r1 = rw[1], *r2 = rw[2], *r3 = rw[3], *r4 = rw[4];
    const real_t f0 = f[0], f1 = f[1], f2 = f[2], f3 = f[3], f4 = f[4];
    for (int l = l0; l < w; l++) {
        const real_t x = pc[l];
        r0[l] -= f0 * x;
        r1[l] -= f1 * x;
        r2[l] -= f2 * x;
        r3[l] -= f3 * x;
        r4[l] -= f4 * x;
    }
}

/* Pivot search in column c (rows c..nb-1) and the row swap.  Columns
 * left of c are no longer read, so only l >= c is swapped.  The pivot
 * row, or NULL if the column is zero (singular). */
static real_t *bubble_pivot(int nb, int w, int c, real_t *A)
{
    int piv = c;
    for (int r = c + 1; r < nb; r++) {
        if (CM_FABS(A[r * w + c]) > CM_FABS(A[piv * w + c])) {
            piv = r;
        }
    }
    real_t *pc = A + (size_t)c * (size_t)w;
    real_t *pp = A + (size_t)piv * (size_t)w;
    if (pp[c] == CM_R(0.0)) {
        return NULL;
    }
    if (piv != c) {
        for (int l = c; l < w; l++) {
            real_t t = pc[l];
            pc[l] = pp[l];
            pp[l] = t;
        }
    }
    return pc;
}

/* Solve Kbb X = [Kbn | rb] (Gauss-Jordan elimination with partial
 * pivoting on the nb x (nb + 13) augmented matrix A, in place; X, nb x 13
 * with stride NCOL, from the last division).  Column c of the other rows
 * is not updated at step c: it is never read again (the later steps work
 * right of it, the end reads the diagonal and the columns >= nb).  0 or
 * -1 (singular). */
static int bubble_solve(int nb, real_t *A, real_t *X)
{
    const int w = nb + NCOL;
    for (int c = 0; c < nb && c < NB_MAX; c++) {
        const real_t *pc = bubble_pivot(nb, w, c, A);
        if (pc == NULL) {
            return -1;
        }
        real_t *rw[NB_MAX], f[NB_MAX];
        int n = 0;
        for (int r = 0; r < nb && r < NB_MAX; r++) {
            if (r != c) {
                rw[n] = A + (size_t)r * (size_t)w;
                f[n] = rw[n][c] / pc[c];
                n++;
            }
        }
        if (n == 5) {
            elim5(pc, rw, f, c + 1, w);
            continue;
        }
        for (int k = 0; k < n; k++) {
            for (int l = c + 1; l < w; l++) {
                rw[k][l] -= f[k] * pc[l];
            }
        }
    }
    for (int r = 0; r < nb; r++) {
        const real_t *ar = A + (size_t)r * (size_t)w;
        const real_t d = ar[r];
        for (int l = 0; l < NCOL; l++) {
            X[r * NCOL + l] = ar[nb + l] / d;
        }
    }
    return 0;
}

/* A row of Knn - Knb X (12 entries) and of rn - Knb y: t_j = knn[j],
 * then t_j -= knb[m] x_m[j] for the bubbles m in order (x_m = row m of
 * X, stride NCOL, y = its column 12), kept in registers. */
static void schur_row(const real_t *knn, const real_t *knb, const real_t *x,
                      int nb, real_t rn, real_t *out, real_t *rc)
{
    real_t t0 = knn[0], t1 = knn[1], t2 = knn[2], t3 = knn[3];
    real_t t4 = knn[4], t5 = knn[5], t6 = knn[6], t7 = knn[7];
    real_t t8 = knn[8], t9 = knn[9], t10 = knn[10], t11 = knn[11];
    real_t s = rn;
    for (int m = 0; m < nb && m < NB_MAX; m++, x += NCOL) {
        const real_t kb = knb[m];
        s -= kb * x[CM__NN];
        t0 -= kb * x[0];
        t1 -= kb * x[1];
        t2 -= kb * x[2];
        t3 -= kb * x[3];
        t4 -= kb * x[4];
        t5 -= kb * x[5];
        t6 -= kb * x[6];
        t7 -= kb * x[7];
        t8 -= kb * x[8];
        t9 -= kb * x[9];
        t10 -= kb * x[10];
        t11 -= kb * x[11];
    }
    out[0] = t0;
    out[1] = t1;
    out[2] = t2;
    out[3] = t3;
    out[4] = t4;
    out[5] = t5;
    out[6] = t6;
    out[7] = t7;
    out[8] = t8;
    out[9] = t9;
    out[10] = t10;
    out[11] = t11;
    *rc = s;
}

/* Condense element matrix K (ne x ne) and residual r: X -> cond (nb x 13),
 * Kc (12 x 12) and rc (12).  0 or -1 (singular bubble block). */
static int condense(int nb, const real_t *K, const real_t *r, real_t *cond,
                    real_t *Kc, real_t *rc)
{
    const int ne = CM__NN + nb, w = nb + NCOL;
    real_t A[NB_MAX * (NB_MAX + NCOL)];
    for (int m = 0; m < nb; m++) {
        const real_t *row = K + (size_t)(CM__NN + m) * (size_t)ne;
        for (int l = 0; l < nb; l++) {
            A[m * w + l] = row[CM__NN + l];
        }
        for (int l = 0; l < CM__NN; l++) {
            A[m * w + nb + l] = row[l];
        }
        A[m * w + nb + CM__NN] = r[CM__NN + m];
    }
    if (bubble_solve(nb, A, cond) != 0) {
        return -1;
    }
    for (int i = 0; i < CM__NN; i++) {
        const real_t *row = K + (size_t)i * (size_t)ne;
        /* row i of Knn - Knb X and rc_i, one bubble at a time (the same
         * order per entry) */
        schur_row(row, row + CM__NN, cond, nb, r[i],
                  Kc + (size_t)i * CM__NN, &rc[i]);
    }
    return 0;
}

/* Global unknown of local nodal unknown l of element (i, j). */
static int global_dof(const cm_flow_mesh *m, int i, int j, int l)
{
    return 3 * elem_node(m, i, j, l / 3) + l % 3;
}

static void scatter(cm_flow *f, int i, int j, const real_t *Kc,
                    const real_t *rc)
{
    const cm_flow_mesh *m = &f->mesh;
    int g[CM__NN];
    size_t col[CM__NN]; /* CM_GB_AT(g[a], g[b]) = row_a[col[b]] */
    for (int l = 0; l < CM__NN; l++) {
        g[l] = global_dof(m, i, j, l);
        col[l] = (size_t)g[l] * (size_t)(m->ldab - 1);
    }
    for (int a = 0; a < CM__NN; a++) {
        real_t *row_a = f->w.ab + (size_t)(m->kl + m->ku + g[a]);
        const real_t *ka = Kc + (size_t)a * CM__NN;
        f->w.rhs[g[a]] -= rc[a];
        for (int b = 0; b < CM__NN; b++) {
            row_a[col[b]] += ka[b];
        }
    }
}

/* Eliminate unknown d with the known step s: column d moves to the right
 * hand side, row d becomes the identity.  An empty column keeps pivoting
 * away from it, so the step comes out exactly. */
static void fix_unknown(cm_flow *f, int d, real_t s)
{
    const cm_flow_mesh *m = &f->mesh;
    int r0 = d - m->ku > 0 ? d - m->ku : 0;
    int r1 = d + m->kl < m->ndof - 1 ? d + m->kl : m->ndof - 1;
    for (int r = r0; r <= r1; r++) {
        real_t *a = &CM_GB_AT(f->w.ab, m->ldab, m->kl, m->ku, r, d);
        f->w.rhs[r] -= *a * s;
        *a = CM_R(0.0);
    }
    int c0 = d - m->kl > 0 ? d - m->kl : 0;
    int c1 = d + m->ku < m->ndof - 1 ? d + m->ku : m->ndof - 1;
    for (int c = c0; c <= c1; c++) {
        CM_GB_AT(f->w.ab, m->ldab, m->kl, m->ku, d, c) = CM_R(0.0);
    }
    CM_GB_AT(f->w.ab, m->ldab, m->kl, m->ku, d, d) = CM_R(1.0);
    f->w.rhs[d] = s;
}

#endif /* CM_FULL_ORDER */

/* v = 0 at the inlet and outlet (strong, the end conditions of eq. 24).
 * At a sloped end's top corner the wall's u.n = -u h'(x) + v = 0 (eq. 24)
 * with v = 0 leaves u = 0 as well: the continuous flow stagnates there
 * (docs/flow2d.md "The sloped ends' corners"), and a weak (Nitsche) u.n
 * alone lets the discrete corner pass material, with no measurable order
 * of convergence (docs/reference.md). */
int cm__held_dofs(const cm_flow_mesh *m, int *d)
{
    int n = 0;
    for (int s = 0; s < 2; s++) {
        const int i = s == 0 ? 0 : m->nx;
        for (int j = 0; j <= m->ny; j++) {
            d[n++] = 3 * node_of(m, i, j) + 1;
        }
        const real_t slope = s == 0 ? m->geo.tan_alpha : m->geo.tan_beta;
        if (slope != CM_R(0.0)) {
            d[n++] = 3 * node_of(m, i, m->ny);
        }
    }
    return n;
}

#if CM_FULL_ORDER
/* The held unknowns' rows: residual q[d], step -q[d]. */
static void dirichlet(cm_flow *f, const real_t *q, int with_jac)
{
    int d[CM__HELD_MAX];
    const int n = cm__held_dofs(&f->mesh, d);
    for (int k = 0; k < n; k++) {
        f->w.res[d[k]] = q[d[k]];
        if (with_jac) {
            fix_unknown(f, d[k], -q[d[k]]);
        }
    }
}

static void assemble_clear(cm_flow *f, int with_jac)
{
    const cm_flow_mesh *m = &f->mesh;
    for (int d = 0; d < m->ndof; d++) {
        f->w.res[d] = CM_R(0.0);
        f->w.rhs[d] = CM_R(0.0);
    }
    if (with_jac) {
        /* Only the rows of A: cm_gbtrf zeroes its kl fill-in rows itself. */
        const size_t ld = (size_t)m->ldab, top = (size_t)m->kl;
        for (int d = 0; d < m->ndof; d++) {
            cm__zero(f->w.ab + (size_t)d * ld + top, ld - top);
        }
    }
    f->w.bub_res2 = CM_R(0.0);
    f->w.clamp = 0;
}

#endif /* CM_FULL_ORDER */

/* The rotated pair (bubbles 2): the kernel's 3-bubble residual and
 * Jacobian (18 unknowns) reduced to the unknowns 0..11, b0, b1, b2 of
 * cm__elem_gather, in place (K then has stride 15).  b2 is the unknown of
 * the kernel's unknowns 15 and 16, so its row and column are their sums;
 * the unknowns 14 and 17 are held at 0 and drop out.  Rows are compacted
 * in increasing order: every entry is read before it is overwritten.
 * rb is the residual's bubble part (r + 12): its entries 0..2 become
 * those of b0, b1, b2. */
#define ROT_W (CM__NN + 6)  /* the kernel's unknowns (3 bubbles)       */
#define ROT_N (CM__NN + 3)  /* the rotated pair's                      */
#define ROT_D1 (CM__NN + 3) /* v of xi b: one half of b2               */
#define ROT_D2 (CM__NN + 4) /* u of eta b: the other                   */

static void reduce_rotated(real_t *rb, real_t *K)
{
    rb[2] = rb[ROT_D1 - CM__NN] + rb[ROT_D2 - CM__NN];
    if (K == NULL) {
        return;
    }
    real_t col[ROT_N], row[ROT_N];
    for (int i = 0; i < ROT_N - 1; i++) {
        col[i] = K[i * ROT_W + ROT_D1] + K[i * ROT_W + ROT_D2];
        row[i] = K[ROT_D1 * ROT_W + i] + K[ROT_D2 * ROT_W + i];
    }
    col[ROT_N - 1] = K[ROT_D1 * ROT_W + ROT_D1] + K[ROT_D1 * ROT_W + ROT_D2] +
                     K[ROT_D2 * ROT_W + ROT_D1] + K[ROT_D2 * ROT_W + ROT_D2];
    for (int i = 0; i < ROT_N - 1; i++) {
        for (int j = 0; j < ROT_N - 1; j++) {
            K[i * ROT_N + j] = K[i * ROT_W + j];
        }
        K[i * ROT_N + ROT_N - 1] = col[i];
    }
    for (int j = 0; j < ROT_N - 1; j++) {
        K[(ROT_N - 1) * ROT_N + j] = row[j];
    }
    K[(ROT_N - 1) * ROT_N + ROT_N - 1] = col[ROT_N - 1];
}

void cm__elem_local(const cm_flow *f, const cm__ctx *c, const real_t *q,
                    const real_t *qb, int i, int j, real_t *r, real_t *K,
                    int *clamp)
{
    cm__elem el;
    cm__elem_gather(f, q, qb, i, j, &el);
    cm__elem_eval(c, &el, r, K, clamp);
    if (f->prm.bubbles == 2) {
        reduce_rotated(r + CM__NN, K);
    }
}

void cm__elem_dofs(const cm_flow_mesh *m, int i, int j, int *g)
{
    const int nb = m->nb, e = i * m->ny + j;
    for (int a = 0; a < 4; a++) { /* global_dof of l = 3a, 3a+1, 3a+2 */
        const int k = 3 * elem_node(m, i, j, a);
        int *ga = g + (size_t)a * 3u;
        ga[0] = k;
        ga[1] = k + 1;
        ga[2] = k + 2;
    }
    for (int l = 0; l < nb && l < NB_MAX; l++) {
        g[CM__NN + l] = m->ndof + e * nb + l;
    }
}

#if CM_FULL_ORDER
/* One element: evaluate, add the nodal residual, condense and scatter. */
static int assemble_elem(cm_flow *f, const cm__ctx *c, const real_t *q,
                         const real_t *qb, int i, int j, int with_jac)
{
    const cm_flow_mesh *m = &f->mesh;
    const int nb = m->nb, e = i * m->ny + j;
    real_t r[CM__NE], rc[CM__NN];
    real_t *K = f->w.ke, *Kc = f->w.kc;
    cm__elem_local(f, c, q, qb, i, j, r, with_jac ? K : NULL, &f->w.clamp);
    for (int l = 0; l < CM__NN; l++) {
        f->w.res[global_dof(m, i, j, l)] += r[l];
    }
    for (int l = 0; l < nb; l++) {
        f->w.bub_res2 += r[CM__NN + l] * r[CM__NN + l];
    }
    if (!with_jac) {
        return 0;
    }
    real_t *cond = f->w.cond + (size_t)e * (size_t)(NB_MAX * NCOL);
    if (condense(nb, K, r, cond, Kc, rc) != 0) {
        return -1;
    }
    scatter(f, i, j, Kc, rc);
    return 0;
}

real_t cm__assemble(cm_flow *f, const real_t *q, const real_t *qb,
                    int with_jac)
{
    const cm_flow_mesh *m = &f->mesh;
    cm__ctx c;
    cm__ctx_make(f, &c);
    assemble_clear(f, with_jac);
    int bad = 0;
    for (int i = 0; i < m->nx; i++) {
        for (int j = 0; j < m->ny; j++) {
            bad |= assemble_elem(f, &c, q, qb, i, j, with_jac);
        }
    }
    dirichlet(f, q, with_jac);
    real_t s = f->w.bub_res2;
    for (int d = 0; d < m->ndof; d++) {
        s += f->w.res[d] * f->w.res[d];
    }
    if (bad) {
        return CM_REAL_MAX * CM_R(2.0); /* inf: singular bubble block */
    }
    return CM_SQRT(s);
}

/* Bubble step of each element from its nodal step: db = -(y + X dn). */
static void recover_bubbles(cm_flow *f)
{
    const cm_flow_mesh *m = &f->mesh;
    const int nb = m->nb;
    for (int i = 0; i < m->nx; i++) {
        for (int j = 0; j < m->ny; j++) {
            const int e = i * m->ny + j;
            const real_t *X = f->w.cond + (size_t)e * (size_t)(NB_MAX * NCOL);
            real_t dn[CM__NN];
            for (int l = 0; l < CM__NN; l++) {
                dn[l] = f->w.rhs[global_dof(m, i, j, l)];
            }
            for (int b = 0; b < nb; b++) {
                real_t s = X[b * NCOL + CM__NN];
                for (int l = 0; l < CM__NN; l++) {
                    s += X[b * NCOL + l] * dn[l];
                }
                f->w.dqb[(size_t)e * (size_t)nb + (size_t)b] = -s;
            }
        }
    }
}

int cm__solve_step(cm_flow *f)
{
    const cm_flow_mesh *m = &f->mesh;
    int rc = cm_gbtrf_tau(m->ndof, m->kl, m->ku, f->w.ab, m->ldab, f->w.ipiv,
                          CM_FLOW_PIVOT_TAU);
    if (rc != 0) {
        return CM_ERR_SINGULAR;
    }
    rc = cm_gbtrs(m->ndof, m->kl, m->ku, f->w.ab, m->ldab, f->w.ipiv,
                  f->w.rhs);
    if (rc != 0) {
        return CM_ERR_SINGULAR;
    }
    memcpy(f->w.dq, f->w.rhs, sizeof(real_t) * (size_t)m->ndof);
    recover_bubbles(f);
    return CM_OK;
}
#endif /* CM_FULL_ORDER */
