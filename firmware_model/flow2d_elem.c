/*
 * flow2d_elem.c - element residual and consistent Jacobian of the 2D flow
 * problem (paper sec. 3.2, with the conventions of model-notes).
 *
 * [V] below is the final variational form of sec. 3.2: (28a), (28b)
 * completed with the Nitsche terms (unnumbered in the paper, between
 * (28) and (31)).  The residual is the negative of [V], so that the
 * viscous block of the Jacobian is positive.  For a velocity test
 * function w and a pressure test function q:
 *
 *   R_w = int_K  tau(u):grad w - p div w - (F + f).w  dx        (28b), [V]
 *       + int_walls (n.w)(p - tau_nn) + (t.w) k(|u_t|,p) u_t
 *                   + xi (u.n)(w.n) - g.w  ds                   [V]
 *       + int_in/out (n.w) p_bc - Lambda (tau n).w - g.w  ds     [V]
 *   R_q = -int_K q div u dx + int_walls q (u.n) ds               (28a), [V]
 *
 * tau = phi gdot, gdot = grad u + grad u^T, |gdot| = sqrt(gdot:gdot / 2),
 * -tau_slip = k u_t (eq. 5, model-notes sign), p_bc = p_in (25a) at x = L
 * and p_out (25b, model-notes) at x = 0, xi = 10 q^2 / h_e with q = 2.
 * n is the exact outward normal of the wall y = h(x) at the quadrature
 * point (model-notes; Babuska's paradox).  f and g are test-only sources.
 *
 * Quadrature: n x n Gauss points in the element and n on an edge, n = 3
 * or 2 (cm_flow_params.quad).  3 points integrate div u exactly, 2 points
 * int div u over the element (docs/flow2d.md: the discrete mass balance).
 */
#include <stddef.h>

#include "flow2d_int.h"
#include "lib_int.h"

#define NV_MAX 7              /* velocity shape functions: 4 + 3 bubbles */
#define VD_MAX (2 * NV_MAX)   /* velocity unknowns of an element          */
#define GAUSS_MAX 3

/* The Gauss-Legendre rules on [-1, 1], row n - 2 for n points: the one
 * quadrature of the element, its edges and the diagnostics. */
static const real_t gauss_x[2][GAUSS_MAX] = {
    {CM_R(-0.57735026918962576451), CM_R(0.57735026918962576451),
     CM_R(0.0)},
    {CM_R(-0.77459666924148337704), CM_R(0.0),
     CM_R(0.77459666924148337704)}};
static const real_t gauss_w[2][GAUSS_MAX] = {
    {CM_R(1.0), CM_R(1.0), CM_R(0.0)},
    {CM_R(0.55555555555555555556), CM_R(0.88888888888888888889),
     CM_R(0.55555555555555555556)}};

/* Points per direction of c's rule (2 or 3) and its row of the tables. */
static int rule_n(const cm__ctx *c) { return c->nq == 2 ? 2 : 3; }
static int rule_row(const cm__ctx *c) { return rule_n(c) - 2; }

/* Reference coordinates of the element nodes (counter-clockwise). */
static const real_t node_xi[4] = {CM_R(-1.0), CM_R(1.0), CM_R(1.0),
                                  CM_R(-1.0)};
static const real_t node_eta[4] = {CM_R(-1.0), CM_R(-1.0), CM_R(1.0),
                                   CM_R(1.0)};

/* Shape functions and physical derivatives at one point. */
typedef struct {
    int nv;                   /* 4 + nbub                     */
    real_t val[NV_MAX], dx[NV_MAX], dy[NV_MAX];
    real_t xq, yq;            /* physical point               */
    real_t x_xi, x_eta, y_xi, y_eta; /* map derivatives       */
    real_t det;
} pt_basis;

/* Fields at one point. */
typedef struct {
    real_t u, v, ux, uy, vx, vy, p, lam;
} pt_kin;

/* The velocity unknowns at one point, flattened (test = trial list). */
typedef struct {
    int n;                    /* 2 nv                          */
    int idx[VD_MAX];          /* local unknown index           */
    int comp[VD_MAX];         /* 0: u, 1: v                    */
    real_t val[VD_MAX], dx[VD_MAX], dy[VD_MAX];
    real_t S[VD_MAX];         /* gdot(u) : grad w              */
    real_t D[VD_MAX];         /* div w                         */
} pt_vel;

/* Viscosity and its derivatives at one point. */
typedef struct {
    real_t phi;               /* effective viscosity           */
    real_t G;                 /* |gdot| d phi / d|gdot|         */
    real_t phip;              /* d phi / dp                    */
    real_t g;                 /* |gdot|                        */
} pt_visc;

int cm__elem_ne(const cm__ctx *c) { return CM__NN + 2 * c->nbub; }

/* All 7 shape functions at (xi, eta): the bilinear N_a in [0..3], the
 * bubbles in [4..6], with their reference derivatives. */
static void shape_all(real_t xi, real_t eta, real_t val[NV_MAX],
                      real_t dxi[NV_MAX], real_t deta[NV_MAX])
{
    for (int a = 0; a < 4; a++) {
        real_t sx = CM_R(1.0) + node_xi[a] * xi;
        real_t sy = CM_R(1.0) + node_eta[a] * eta;
        val[a] = CM_R(0.25) * sx * sy;
        dxi[a] = CM_R(0.25) * node_xi[a] * sy;
        deta[a] = CM_R(0.25) * node_eta[a] * sx;
    }
    /* bubbles b = (1 - xi^2)(1 - eta^2) times 1, xi, eta (docs/flow2d.md) */
    real_t ax = CM_R(1.0) - xi * xi, ay = CM_R(1.0) - eta * eta;
    real_t b = ax * ay, bxi = CM_R(-2.0) * xi * ay,
           beta = CM_R(-2.0) * eta * ax;
    val[4] = b;
    dxi[4] = bxi;
    deta[4] = beta;
    val[5] = xi * b;
    dxi[5] = b + xi * bxi;
    deta[5] = xi * beta;
    val[6] = eta * b;
    dxi[6] = eta * bxi;
    deta[6] = b + eta * beta;
}

void cm__shape(real_t xi, real_t eta, real_t N[4], real_t Nxi[4],
               real_t Neta[4], real_t B[3], real_t Bxi[3], real_t Beta[3])
{
    real_t v[NV_MAX], dxi[NV_MAX], deta[NV_MAX];
    shape_all(xi, eta, v, dxi, deta);
    for (int a = 0; a < 4; a++) {
        N[a] = v[a];
        Nxi[a] = dxi[a];
        Neta[a] = deta[a];
    }
    for (int m = 0; m < 3; m++) {
        B[m] = v[4 + m];
        Bxi[m] = dxi[4 + m];
        Beta[m] = deta[4 + m];
    }
}

/* The isoparametric map of the element with corners x, y at a point
 * with shape values val and reference derivatives dxi, deta. */
static inline void map_at(const real_t x[4], const real_t y[4],
                          const real_t val[NV_MAX], const real_t dxi[NV_MAX],
                          const real_t deta[NV_MAX], pt_basis *b)
{
    b->xq = b->yq = b->x_xi = b->x_eta = b->y_xi = b->y_eta = CM_R(0.0);
    for (int a = 0; a < 4; a++) {
        b->xq += val[a] * x[a];
        b->yq += val[a] * y[a];
        b->x_xi += dxi[a] * x[a];
        b->x_eta += deta[a] * x[a];
        b->y_xi += dxi[a] * y[a];
        b->y_eta += deta[a] * y[a];
    }
    b->det = b->x_xi * b->y_eta - b->x_eta * b->y_xi;
}

/* Shape values and the isoparametric map at (xi, eta), without the
 * physical derivatives: the diagnostics use it alone, basis_at adds them
 * (inline: a call here cost 0.24 M instructions a tick on the M7). */
static inline void basis_geo(const cm__ctx *c, const cm__elem *e,
                             real_t xi, real_t eta, pt_basis *b,
                             real_t dxi[NV_MAX], real_t deta[NV_MAX])
{
    shape_all(xi, eta, b->val, dxi, deta);
    b->nv = 4 + c->nbub;
    map_at(e->x, e->y, b->val, dxi, deta, b);
}

/* Physical derivatives of the nv shape functions from the map (id =
 * 1 / det) and the reference derivatives. */
static inline void phys_derivs(const real_t dxi[NV_MAX],
                               const real_t deta[NV_MAX], real_t id,
                               pt_basis *b)
{
    for (int m = 0; m < b->nv; m++) {
        b->dx[m] = (b->y_eta * dxi[m] - b->y_xi * deta[m]) * id;
        b->dy[m] = (b->x_xi * deta[m] - b->x_eta * dxi[m]) * id;
    }
}

/* Isoparametric map and physical derivatives of all shape functions. */
static void basis_at(const cm__ctx *c, const cm__elem *e, real_t xi,
                     real_t eta, pt_basis *b)
{
    real_t dxi[NV_MAX], deta[NV_MAX];
    basis_geo(c, e, xi, eta, b, dxi, deta);
    phys_derivs(dxi, deta, CM_R(1.0) / b->det, b);
}

/* The cached layout (cm_flow_mesh gp and shape, cm__elem_geo). */
enum { GP_XXI, GP_XETA, GP_YXI, GP_YETA, GP_DET, GP_ID, GP_X, GP_Y };
#define SH_DXI ((size_t)NV_MAX)        /* shape: values, then d/dxi  */
#define SH_DETA (2u * (size_t)NV_MAX)  /* and d/deta                 */
typedef char gp_layout_check[(GP_Y + 1 == CM_FLOW_GP_N &&
                               3 * NV_MAX == CM_FLOW_SHAPE_N &&
                               CM_FLOW_GP_MAX >= 4 &&
                               CM_FLOW_GP_MAX <= GAUSS_MAX * GAUSS_MAX)
                                  ? 1
                                  : -1];

/* Volume points of the rule: rule_n(c) squared. */
static int geo_points(int nq) { return nq == 2 ? 4 : 9; }

void cm__elem_shape_table(int nq, real_t *shape)
{
    const int n = nq == 2 ? 2 : 3;
    const real_t *gx = gauss_x[n - 2];
    for (int gi = 0; gi < n; gi++) {
        for (int gj = 0; gj < n; gj++) {
            real_t *sh = shape + ((size_t)gi * (size_t)n + (size_t)gj) *
                                     CM_FLOW_SHAPE_N;
            shape_all(gx[gi], gx[gj], sh, sh + SH_DXI, sh + SH_DETA);
        }
    }
}

void cm__elem_geo(int nq, const real_t x[4], const real_t y[4],
                  const real_t *shape, real_t *gp)
{
    for (int p = 0; p < geo_points(nq); p++) {
        const real_t *sh = shape + (size_t)p * CM_FLOW_SHAPE_N;
        real_t *g = gp + (size_t)p * CM_FLOW_GP_N;
        pt_basis b;
        map_at(x, y, sh, sh + SH_DXI, sh + SH_DETA, &b);
        g[GP_XXI] = b.x_xi;
        g[GP_XETA] = b.x_eta;
        g[GP_YXI] = b.y_xi;
        g[GP_YETA] = b.y_eta;
        g[GP_DET] = b.det;
        g[GP_ID] = CM_R(1.0) / b.det;
        g[GP_X] = b.xq;
        g[GP_Y] = b.yq;
    }
}

/* basis_at at volume point k of the element's rule, from the mesh's
 * cache: the same values to the bit (the same operations, done once). */
static void basis_cached(const cm__ctx *c, const cm__elem *e, int k,
                         pt_basis *b)
{
    const real_t *sh = e->shape + (size_t)k * CM_FLOW_SHAPE_N;
    const real_t *g = e->gp + (size_t)k * CM_FLOW_GP_N;
    b->nv = 4 + c->nbub;
    for (int m = 0; m < NV_MAX; m++) {
        b->val[m] = sh[m];
    }
    b->x_xi = g[GP_XXI];
    b->x_eta = g[GP_XETA];
    b->y_xi = g[GP_YXI];
    b->y_eta = g[GP_YETA];
    b->det = g[GP_DET];
    b->xq = g[GP_X];
    b->yq = g[GP_Y];
    phys_derivs(sh + SH_DXI, sh + SH_DETA, g[GP_ID], b);
}

/* Local index of the u unknown of shape function m (v is the next one):
 * 3m for a node, 12 + 2(m - 4) for a bubble. */
static const int vel_u[NV_MAX] = {0, 3, 6, 9, CM__NN, CM__NN + 2, CM__NN + 4};

static int vel_index(int m, int comp) { return vel_u[m] + comp; }

static void kin_at(const pt_basis *b, const cm__elem *e, pt_kin *k)
{
    real_t u = CM_R(0.0), v = CM_R(0.0), ux = CM_R(0.0), uy = CM_R(0.0);
    real_t vx = CM_R(0.0), vy = CM_R(0.0), p = CM_R(0.0), lam = CM_R(0.0);
    for (int m = 0; m < b->nv && m < NV_MAX; m++) {
        const real_t *qm = e->q + vel_u[m];
        const real_t um = qm[0], vm = qm[1];
        u += b->val[m] * um;
        v += b->val[m] * vm;
        ux += b->dx[m] * um;
        uy += b->dy[m] * um;
        vx += b->dx[m] * vm;
        vy += b->dy[m] * vm;
    }
    for (int a = 0; a < 4; a++) {
        p += b->val[a] * e->q[3 * a + 2];
        lam += b->val[a] * e->lam[a];
    }
    k->u = u;
    k->v = v;
    k->ux = ux;
    k->uy = uy;
    k->vx = vx;
    k->vy = vy;
    k->p = p;
    k->lam = lam;
}

/* Flatten the velocity unknowns; S = gdot(u):grad w, D = div w. */
static void vel_at(const pt_basis *b, const pt_kin *k, pt_vel *pv)
{
    real_t e11 = CM_R(2.0) * k->ux, e22 = CM_R(2.0) * k->vy;
    real_t e12 = k->uy + k->vx;
    pv->n = 0;
    for (int m = 0; m < b->nv && m < NV_MAX; m++) {
        for (int cc = 0; cc < 2; cc++) {
            int a = pv->n++;
            pv->idx[a] = vel_index(m, cc);
            pv->comp[a] = cc;
            pv->val[a] = b->val[m];
            pv->dx[a] = b->dx[m];
            pv->dy[a] = b->dy[m];
            pv->S[a] = cc == 0 ? e11 * b->dx[m] + e12 * b->dy[m]
                               : e12 * b->dx[m] + e22 * b->dy[m];
            pv->D[a] = cc == 0 ? b->dx[m] : b->dy[m];
        }
    }
}

/* phi(|gdot|, p, lambda) of sec. 3.1 (or the test's constant). */
static void visc_at(const cm__ctx *c, const pt_kin *k, pt_visc *vs,
                    int *clamp)
{
    real_t e12 = k->uy + k->vx;
    /* |gdot| = sqrt(gdot:gdot / 2) (model-notes) */
    vs->g = CM_SQRT(CM_R(2.0) * k->ux * k->ux + CM_R(2.0) * k->vy * k->vy +
                    e12 * e12);
    if (k->p < CM_P_FLOOR) {
        *clamp = 1;
    }
    const cm_flow_hook *h = c->prm->hook;
    if (h != NULL && h->mu_const > CM_R(0.0)) {
        vs->phi = h->mu_const;
        vs->G = CM_R(0.0);
        vs->phip = CM_R(0.0);
        return;
    }
    real_t dg;
    cm_phi_d(&c->prm->rheo, vs->g, k->p, k->lam, &vs->phi, &dg, &vs->phip);
    vs->G = dg * vs->g;
}

/* S / |gdot| (bounded), 0 at |gdot| = 0. */
static void scaled_S(const pt_vel *pv, real_t g, real_t *sg)
{
    real_t ig = g > CM_R(0.0) ? CM_R(1.0) / g : CM_R(0.0);
    for (int a = 0; a < pv->n; a++) {
        sg[a] = pv->S[a] * ig;
    }
}

/* gdot(u) : grad w for w = (N_m, 0) (Su) and w = (0, N_m) (Sv). */
static void strain_terms(const pt_basis *b, const pt_kin *k, real_t *Su,
                         real_t *Sv)
{
    const real_t e11 = CM_R(2.0) * k->ux, e22 = CM_R(2.0) * k->vy;
    const real_t e12 = k->uy + k->vx;
    for (int m = 0; m < b->nv && m < NV_MAX; m++) {
        Su[m] = e11 * b->dx[m] + e12 * b->dy[m];
        Sv[m] = e12 * b->dx[m] + e22 * b->dy[m];
    }
}

/* Velocity-velocity volume tangent, weight w (sec. 3.1, docs/flow2d.md):
 *   phi (1/2) gdot(du):gdot(w) + G (S(du)/|gdot|) (S(w)/|gdot|),
 * sgu, sgv = S / |gdot| of the u and v test functions.  The loops run
 * over 2x2 component blocks of shape-function pairs (a, bb).  The form is
 * symmetric: only the blocks with bb >= a are accumulated here; the
 * element's volume loop ends with mirror_vv, which copies them to the
 * blocks (bb, a).  Nothing else adds to those entries in the volume loop,
 * so the mirrored sums equal the ones accumulated block by block. */
static void vol_tangent_vv(const pt_basis *b, const real_t *sgu,
                           const real_t *sgv, const pt_visc *vs, real_t w,
                           int nv, int ne, real_t *K)
{
    const real_t wphi = w * vs->phi, wG = w * vs->G;
    nv = nv < NV_MAX ? nv : NV_MAX;
    for (int a = 0; a < nv; a++) {
        const real_t dxa = b->dx[a], dya = b->dy[a];
        const real_t gu = wG * sgu[a], gv = wG * sgv[a];
        real_t *ru = K + (size_t)vel_u[a] * (size_t)ne;
        real_t *rv = ru + ne;
        for (int bb = a; bb < nv; bb++) {
            const real_t dxb = b->dx[bb], dyb = b->dy[bb];
            const real_t xx = dxa * dxb, yy = dya * dyb;
            const real_t su = sgu[bb], sv = sgv[bb];
            const int jb = vel_u[bb];
            ru[jb] += wphi * (CM_R(2.0) * xx + yy) + gu * su;
            ru[jb + 1] += wphi * (dya * dxb) + gu * sv;
            rv[jb] += wphi * (dxa * dyb) + gv * su;
            rv[jb + 1] += wphi * (xx + CM_R(2.0) * yy) + gv * sv;
        }
    }
}

/* The rotated pair (c->rot): shapes 5 (xi b) and 6 (eta b) carry one
 * component each, v of 5 and u of 6 (the assembly holds the other two at 0
 * and drops them, flow2d_assemble.c).  Their entries of the blocks of
 * vol_tangent_vv, with the same arithmetic, against the full shapes
 * a < 5 and each other; the entries of the dropped components stay 0.
 * sv5 = sgv[5], su6 = sgu[6]. */
static void vol_tangent_vv_rot(const pt_basis *b, const real_t *sgu,
                               const real_t *sgv, real_t sv5, real_t su6,
                               const pt_visc *vs, real_t w, int ne,
                               real_t *K)
{
    const real_t wphi = w * vs->phi, wG = w * vs->G;
    const int j5 = vel_u[5], j6 = vel_u[6];
    const real_t dx5 = b->dx[5], dy5 = b->dy[5], dx6 = b->dx[6];
    const real_t dy6 = b->dy[6];
    for (int a = 0; a < 5; a++) {
        const real_t dxa = b->dx[a], dya = b->dy[a];
        const real_t gu = wG * sgu[a], gv = wG * sgv[a];
        real_t *ru = K + (size_t)vel_u[a] * (size_t)ne;
        real_t *rv = ru + ne;
        const real_t yy5 = dya * dy5, xx6 = dxa * dx6, yy6 = dya * dy6;
        ru[j5 + 1] += wphi * (dya * dx5) + gu * sv5;
        rv[j5 + 1] += wphi * (dxa * dx5 + CM_R(2.0) * yy5) + gv * sv5;
        ru[j6] += wphi * (CM_R(2.0) * xx6 + yy6) + gu * su6;
        rv[j6] += wphi * (dxa * dy6) + gv * su6;
    }
    real_t *rv5 = K + (size_t)(j5 + 1) * (size_t)ne;
    real_t *ru6 = K + (size_t)j6 * (size_t)ne;
    const real_t gv5 = wG * sv5, gu6 = wG * su6;
    rv5[j5 + 1] += wphi * (dx5 * dx5 + CM_R(2.0) * (dy5 * dy5)) + gv5 * sv5;
    rv5[j6] += wphi * (dx5 * dy6) + gv5 * su6;
    ru6[j6] += wphi * (CM_R(2.0) * (dx6 * dx6) + dy6 * dy6) + gu6 * su6;
}

/* Blocks (bb, a), bb > a, of the velocity-velocity tangent: the
 * transposes of the blocks (a, bb) of vol_tangent_vv. */
static void mirror_vv(int nv, int ne, real_t *K)
{
    const size_t n = (size_t)ne;
    for (int a = 0; a < nv && a < NV_MAX; a++) {
        const real_t *ru = K + (size_t)vel_u[a] * n;
        const real_t *rv = ru + n;
        for (int bb = a + 1; bb < nv && bb < NV_MAX; bb++) {
            const int ia = vel_u[a], jb = vel_u[bb];
            real_t *su = K + (size_t)jb * n;
            real_t *sv = su + n;
            su[ia] = ru[jb];
            su[ia + 1] = rv[jb];
            sv[ia] = ru[jb + 1];
            sv[ia + 1] = rv[jb + 1];
        }
    }
}

/* The pressure entries of one velocity unknown, weight w: its row (test
 * w = N_m e_c: d/dp of tau:grad w - p div w, t = phip S - d with d = div w)
 * and its column of the q rows (-q div u, div = d).  wN: w N_a of the four
 * pressure shapes; q: the four q rows (3a + 2); col: the unknown. */
static void p_entries(real_t *row, real_t t, real_t d, const real_t wN[4],
                      real_t *const q[4], int col)
{
    row[2] += wN[0] * t;
    row[5] += wN[1] * t;
    row[8] += wN[2] * t;
    row[11] += wN[3] * t;
    q[0][col] -= wN[0] * d;
    q[1][col] -= wN[1] * d;
    q[2][col] -= wN[2] * d;
    q[3][col] -= wN[3] * d;
}

/* Velocity-pressure volume tangent, weight w: d/dp of tau:grad w - p div w
 * (rows of w, columns of p) and of -q div u (rows of q), for shapes
 * m < nv in both components, and with rot (= {Sv[5], Su[6]}, or NULL)
 * the rotated pair's v of shape 5 and u of shape 6 (vol_tangent_vv_rot). */
static void vol_tangent_p(const pt_basis *b, const real_t *Su,
                          const real_t *Sv, const real_t *rot, const pt_visc *vs,
                          real_t w, int nv, int ne, real_t *K)
{
    const real_t wN[4] = {w * b->val[0], w * b->val[1], w * b->val[2],
                          w * b->val[3]};
    nv = nv < NV_MAX ? nv : NV_MAX;
    const size_t q3ne = (size_t)3 * (size_t)ne; /* rows of q: 3n + 2 */
    real_t *const q0 = K + (size_t)2 * (size_t)ne;
    real_t *const q[4] = {q0, q0 + q3ne, q0 + 2 * q3ne, q0 + 3 * q3ne};
    for (int m = 0; m < nv; m++) {
        const int jm = vel_u[m];
        real_t *ru = K + (size_t)jm * (size_t)ne;
        const real_t dx = b->dx[m], dy = b->dy[m];
        p_entries(ru, vs->phip * Su[m] - dx, dx, wN, q, jm);
        p_entries(ru + ne, vs->phip * Sv[m] - dy, dy, wN, q, jm + 1);
    }
    if (rot != NULL) {
        const int j5 = vel_u[5] + 1, j6 = vel_u[6];
        p_entries(K + (size_t)j5 * (size_t)ne, vs->phip * rot[0] - b->dy[5],
                  b->dy[5], wN, q, j5);
        p_entries(K + (size_t)j6 * (size_t)ne, vs->phip * rot[1] - b->dx[6],
                  b->dx[6], wN, q, j6);
    }
}

/* Volume terms of (28a), (28b) / [V] at one quadrature point, weight w. */
static void vol_point(const cm__ctx *c, const pt_basis *b, const pt_kin *k,
                      real_t w, int ne, real_t *r, real_t *K, int *clamp)
{
    pt_visc vs;
    real_t Su[NV_MAX], Sv[NV_MAX];
    real_t f[2] = {CM_R(0.0), CM_R(0.0)};
    const cm_flow_hook *h = c->prm->hook;
    if (h != NULL && h->body != NULL) {
        h->body(h->ctx, b->xq, b->yq, f);
    }
    strain_terms(b, k, Su, Sv);
    visc_at(c, k, &vs, clamp);
    const real_t fu = c->Fx + f[0], fv = c->Fy + f[1];
    const real_t divu = k->ux + k->vy;
    const int nv = b->nv < NV_MAX ? b->nv : NV_MAX;
    const int rot = c->rot && nv == NV_MAX;
    const int nfull = rot ? 5 : nv; /* shapes with both components */
    for (int m = 0; m < nfull; m++) {
        real_t *rm = r + vel_u[m];
        /* [V]: tau:grad w - p div w - F.w, tau = phi gdot (sec. 3.1) */
        rm[0] += w * (vs.phi * Su[m] - k->p * b->dx[m] - fu * b->val[m]);
        rm[1] += w * (vs.phi * Sv[m] - k->p * b->dy[m] - fv * b->val[m]);
    }
    if (rot) { /* v of xi b, u of eta b (vol_tangent_vv_rot) */
        r[vel_u[5] + 1] +=
            w * (vs.phi * Sv[5] - k->p * b->dy[5] - fv * b->val[5]);
        r[vel_u[6]] += w * (vs.phi * Su[6] - k->p * b->dx[6] - fu * b->val[6]);
    }
    for (int a = 0; a < 4; a++) {
        r[3 * a + 2] -= w * b->val[a] * divu; /* -q div u, (28a) */
    }
    if (K == NULL) {
        return;
    }
    real_t sgu[NV_MAX], sgv[NV_MAX];
    const real_t ig = vs.g > CM_R(0.0) ? CM_R(1.0) / vs.g : CM_R(0.0);
    for (int m = 0; m < nv; m++) {
        sgu[m] = Su[m] * ig;
        sgv[m] = Sv[m] * ig;
    }
    vol_tangent_vv(b, sgu, sgv, &vs, w, nfull, ne, K);
    if (rot) {
        const real_t rs[2] = {Sv[5], Su[6]};
        vol_tangent_vv_rot(b, sgu, sgv, sgv[5], sgu[6], &vs, w, ne, K);
        vol_tangent_p(b, Su, Sv, rs, &vs, w, nfull, ne, K);
    } else {
        vol_tangent_p(b, Su, Sv, NULL, &vs, w, nfull, ne, K);
    }
}

/* Shape values and reference derivatives at one point, and the map's
 * derivatives and 1/det there: what kin_ref needs (cached or computed). */
typedef struct {
    const real_t *val, *dxi, *deta;
    real_t x_xi, x_eta, y_xi, y_eta, id;
} pt_ref;

/* Shape m's terms of u, v and their reference gradients, its (u, v)
 * unknowns at q + off (vel_u[m]): inlined with constant m and off. */
static inline void kin_ref_add(const pt_ref *pr, const real_t *q, int m,
                               int off, real_t t[6])
{
    const real_t um = q[off], vm = q[off + 1];
    const real_t n = pr->val[m], nx = pr->dxi[m], ne = pr->deta[m];
    t[0] += n * um;
    t[1] += n * vm;
    t[2] += nx * um;
    t[3] += ne * um;
    t[4] += nx * vm;
    t[5] += ne * vm;
}

/* The fields at a point from the reference derivatives: u, v, p, lambda
 * and d(u, v)/d(xi, eta) summed over the shapes (unrolled: the four
 * nodes, the bubble, and the two higher bubbles when the element has
 * them), then the map's inverse applied to the four gradients only
 * (kin_at applies it to every shape function first). */
static void kin_ref(const cm__ctx *c, const cm__elem *e, const pt_ref *pr,
                    pt_kin *k)
{
    const real_t *q = e->q, *sh = pr->val;
    real_t t[6] = {CM_R(0.0), CM_R(0.0), CM_R(0.0),
                   CM_R(0.0), CM_R(0.0), CM_R(0.0)};
    kin_ref_add(pr, q, 0, 0, t);
    kin_ref_add(pr, q, 1, 3, t);
    kin_ref_add(pr, q, 2, 6, t);
    kin_ref_add(pr, q, 3, 9, t);
    kin_ref_add(pr, q, 4, CM__NN, t);
    if (c->nbub == 3) {
        kin_ref_add(pr, q, 5, CM__NN + 2, t);
        kin_ref_add(pr, q, 6, CM__NN + 4, t);
    }
    const real_t p = sh[0] * q[2] + sh[1] * q[5] + sh[2] * q[8] +
                     sh[3] * q[11];
    const real_t lam = sh[0] * e->lam[0] + sh[1] * e->lam[1] +
                       sh[2] * e->lam[2] + sh[3] * e->lam[3];
    const real_t id = pr->id;
    k->u = t[0];
    k->v = t[1];
    /* d/dx = (y_eta d/dxi - y_xi d/deta) / det, d/dy = (x_xi d/deta -
     * x_eta d/dxi) / det (the isoparametric map) */
    k->ux = (pr->y_eta * t[2] - pr->y_xi * t[3]) * id;
    k->uy = (pr->x_xi * t[3] - pr->x_eta * t[2]) * id;
    k->vx = (pr->y_eta * t[4] - pr->y_xi * t[5]) * id;
    k->vy = (pr->x_xi * t[5] - pr->x_eta * t[4]) * id;
    k->p = p;
    k->lam = lam;
}

/* kin_ref's inputs at cached volume point (sh, g). */
static void ref_cached(const real_t *sh, const real_t *g, pt_ref *pr)
{
    pr->val = sh;
    pr->dxi = sh + SH_DXI;
    pr->deta = sh + SH_DETA;
    pr->x_xi = g[GP_XXI];
    pr->x_eta = g[GP_XETA];
    pr->y_xi = g[GP_YXI];
    pr->y_eta = g[GP_YETA];
    pr->id = g[GP_ID];
}

/* A dN_m/dxi + B dN_m/deta - f N_m at a cached point, c = (A, B, f). */
static inline real_t test_ref(const real_t *sh, int m, const real_t c[3])
{
    return c[0] * sh[SH_DXI + (size_t)m] + c[1] * sh[SH_DETA + (size_t)m] -
           c[2] * sh[m];
}

/* The residual of the volume terms of (28a), (28b) / [V] at cached volume
 * point k, weight w, without the Jacobian: vol_point's sums with the test
 * gradients in reference coordinates.  For the u test of shape m,
 * tau:grad w - p div w = s0 N_m,x + s1 N_m,y with (s0, s1) = (phi e11 - p,
 * phi e12), which is A N_m,xi + B N_m,eta with A = (s0 y_eta - s1 x_eta)
 * / det, B = (s1 x_xi - s0 y_xi) / det (likewise for v with (phi e12,
 * phi e22 - p)). */
static void vol_residual_ref(const cm__ctx *c, const cm__elem *e, int k,
                             real_t w, real_t *r, int *clamp)
{
    const real_t *sh = e->shape + (size_t)k * CM_FLOW_SHAPE_N;
    const real_t *g = e->gp + (size_t)k * CM_FLOW_GP_N;
    pt_kin kn;
    pt_visc vs;
    real_t f[2] = {CM_R(0.0), CM_R(0.0)};
    const cm_flow_hook *h = c->prm->hook;
    if (h != NULL && h->body != NULL) {
        h->body(h->ctx, g[GP_X], g[GP_Y], f);
    }
    pt_ref pr;
    ref_cached(sh, g, &pr);
    kin_ref(c, e, &pr, &kn);
    visc_at(c, &kn, &vs, clamp);
    const real_t e12 = kn.uy + kn.vx, id = g[GP_ID];
    const real_t su0 = vs.phi * CM_R(2.0) * kn.ux - kn.p, s12 = vs.phi * e12;
    const real_t sv1 = vs.phi * CM_R(2.0) * kn.vy - kn.p;
    const real_t Au = w * (su0 * g[GP_YETA] - s12 * g[GP_XETA]) * id;
    const real_t Bu = w * (s12 * g[GP_XXI] - su0 * g[GP_YXI]) * id;
    const real_t Av = w * (s12 * g[GP_YETA] - sv1 * g[GP_XETA]) * id;
    const real_t Bv = w * (sv1 * g[GP_XXI] - s12 * g[GP_YXI]) * id;
    const real_t wfu = w * (c->Fx + f[0]), wfv = w * (c->Fy + f[1]);
    const real_t wdiv = w * (kn.ux + kn.vy);
    const real_t cu[3] = {Au, Bu, wfu}, cv[3] = {Av, Bv, wfv};
    /* [V]: tau:grad w - p div w - F.w, tau = phi gdot (sec. 3.1); -q div
     * u, (28a) */
    for (int a = 0; a < 4; a++) {
        real_t *ra = r + (size_t)a * 3u;
        ra[0] += test_ref(sh, a, cu);
        ra[1] += test_ref(sh, a, cv);
        ra[2] -= wdiv * sh[a];
    }
    r[CM__NN] += test_ref(sh, 4, cu);
    r[CM__NN + 1] += test_ref(sh, 4, cv);
    if (c->nbub == 3 && !c->rot) {
        r[vel_u[5]] += test_ref(sh, 5, cu);
        r[vel_u[6] + 1] += test_ref(sh, 6, cv);
    }
    if (c->nbub == 3) { /* the rotated pair: v of xi b, u of eta b only */
        r[vel_u[5] + 1] += test_ref(sh, 5, cv);
        r[vel_u[6]] += test_ref(sh, 6, cu);
    }
}

/* gdot n (2-vector) and n.gdot n. */
static void gdot_n(const pt_kin *k, const real_t n[2], real_t gn[2],
                   real_t *gnn)
{
    real_t e11 = CM_R(2.0) * k->ux, e22 = CM_R(2.0) * k->vy;
    real_t e12 = k->uy + k->vx;
    gn[0] = e11 * n[0] + e12 * n[1];
    gn[1] = e12 * n[0] + e22 * n[1];
    *gnn = n[0] * gn[0] + n[1] * gn[1];
}

/* Exact wall data at one edge point. */
typedef struct {
    real_t n[2], t[2];        /* exact outward normal, tangent */
    real_t xi_pen;            /* Nitsche penalty 10 q^2 / h_e   */
    const cm_slip *slip;
    real_t ds;                /* quadrature weight times |dx/ds| */
} wall_pt;

/* Column factors of the wall tangent for the trial unknowns bb:
 * dtnn = d tau_nn, dt = t.dw, xdn = xi (n.dw). */
static void wall_cols(const pt_vel *pv, const pt_visc *vs, const wall_pt *wp,
                      real_t gnn, real_t *dtnn, real_t *dt, real_t *xdn)
{
    real_t sg[VD_MAX];
    scaled_S(pv, vs->g, sg);
    real_t ig = vs->g > CM_R(0.0) ? CM_R(1.0) / vs->g : CM_R(0.0);
    for (int bb = 0; bb < pv->n && bb < VD_MAX; bb++) {
        int d = pv->comp[bb];
        real_t dn = pv->val[bb] * wp->n[d];
        dt[bb] = pv->val[bb] * wp->t[d];
        real_t dgnn = CM_R(2.0) * wp->n[d] *
                      (pv->dx[bb] * wp->n[0] + pv->dy[bb] * wp->n[1]);
        /* d tau_nn = phi d(n.gdot n) + (d phi/d|gdot|) d|gdot| n.gdot n */
        dtnn[bb] = vs->phi * dgnn + vs->G * sg[bb] * gnn * ig;
        xdn[bb] = wp->xi_pen * dn;
    }
}

/* Tangent of the wall terms: rows of the velocity tests (the bubbles
 * vanish on the edge), then the rows of q (n.u). */
static void wall_tangent(const pt_basis *b, const pt_vel *pv,
                         const pt_visc *vs, const wall_pt *wp, real_t gnn,
                         real_t kt, real_t ut, real_t kp, int ne, real_t *K)
{
    real_t dtnn[VD_MAX], dt[VD_MAX], xdn[VD_MAX], dsN[4];
    wall_cols(pv, vs, wp, gnn, dtnn, dt, xdn);
    const real_t ds = wp->ds, q1 = CM_R(1.0) - vs->phip * gnn;
    for (int n = 0; n < 4; n++) {
        dsN[n] = ds * b->val[n];
    }
    for (int a = 0; a < pv->n && a < VD_MAX; a++) {
        const real_t wn = pv->val[a] * wp->n[pv->comp[a]];
        const real_t wt = pv->val[a] * wp->t[pv->comp[a]];
        if (wn == CM_R(0.0) && wt == CM_R(0.0)) {
            continue; /* bubbles vanish on the edge */
        }
        real_t *row = K + (size_t)pv->idx[a] * (size_t)ne;
        const real_t nwn = -wn, wtk = wt * kt;
        for (int bb = 0; bb < pv->n && bb < VD_MAX; bb++) {
            row[pv->idx[bb]] += ds * (nwn * dtnn[bb] + wtk * dt[bb] +
                                      xdn[bb] * wn);
        }
        const real_t cp = wn * q1 + wt * ut * kp;
        for (int n = 0; n < 4; n++) {
            row[3 * n + 2] += dsN[n] * cp;
        }
    }
    for (int n = 0; n < 4; n++) {
        real_t *row = K + (size_t)(3 * n + 2) * (size_t)ne;
        for (int bb = 0; bb < pv->n && bb < VD_MAX; bb++) {
            row[pv->idx[bb]] += dsN[n] * pv->val[bb] * wp->n[pv->comp[bb]];
        }
    }
}

/* Wall terms of [V] at one point: consistency (n.w)(p - tau_nn),
 * slip (t.w) k u_t, penalty xi (u.n)(w.n), continuity q (u.n). */
static void wall_point(const cm__ctx *c, const pt_basis *b, const pt_kin *k,
                       const wall_pt *wp, int ne, real_t *r, real_t *K,
                       int *clamp)
{
    pt_vel pv;
    pt_visc vs;
    real_t gn[2], gnn, kk, kut, kp;
    visc_at(c, k, &vs, clamp);
    gdot_n(k, wp->n, gn, &gnn);
    real_t un = k->u * wp->n[0] + k->v * wp->n[1];
    real_t ut = k->u * wp->t[0] + k->v * wp->t[1];
    cm_slip_coef(wp->slip, CM_FABS(ut), k->p, &kk, &kut, &kp);
    real_t ds = wp->ds;
    /* the nodal tests only: the bubbles vanish on the edge (their terms
     * are exact zeros), in vel_at's order */
    for (int a = 0; a < 4; a++) {
        for (int cc = 0; cc < 2; cc++) {
            real_t wn = b->val[a] * wp->n[cc];
            real_t wt = b->val[a] * wp->t[cc];
            /* [V]: -(n.w)(-p + tau_nn) - (t.w) tau_slip + xi (u.n)(w.n),
             * tau_slip = -k u_t (eq. 5, model-notes sign) */
            r[3 * a + cc] += ds * (wn * (k->p - vs.phi * gnn) +
                                   wt * kk * ut + wp->xi_pen * un * wn);
        }
    }
    for (int a = 0; a < 4; a++) {
        r[3 * a + 2] += ds * b->val[a] * un; /* [V]: + q (n.u) */
    }
    if (K == NULL) {
        return;
    }
    vel_at(b, k, &pv);
    real_t kt = kk + kut * CM_FABS(ut); /* d(k u_t)/d u_t */
    wall_tangent(b, &pv, &vs, wp, gnn, kt, ut, kp, ne, K);
}

/* Column factors of the end tangent for test component cc and trial
 * unknown bb: phi d(gdot n)_cc + (d phi/d|gdot|) d|gdot| (gdot n)_cc. */
static void end_cols(const pt_vel *pv, const pt_visc *vs, const real_t n[2],
                     const real_t gn[2], real_t col[2][VD_MAX])
{
    real_t sg[VD_MAX];
    scaled_S(pv, vs->g, sg);
    real_t ig = vs->g > CM_R(0.0) ? CM_R(1.0) / vs->g : CM_R(0.0);
    for (int cc = 0; cc < 2; cc++) {
        for (int bb = 0; bb < pv->n && bb < VD_MAX; bb++) {
            int d = pv->comp[bb];
            real_t dnchi = pv->dx[bb] * n[0] + pv->dy[bb] * n[1];
            real_t dchic = cc == 0 ? pv->dx[bb] : pv->dy[bb];
            /* d(gdot n)_c = delta_cd dchi/dn + dchi/dx_c n_d */
            real_t dgn = (cc == d ? dnchi : CM_R(0.0)) + dchic * n[d];
            col[cc][bb] = vs->phi * dgn + vs->G * sg[bb] * gn[cc] * ig;
        }
    }
}

/* Tangent of -Lambda (tau n).w, dsl = ds Lambda; the bubble rows vanish
 * on the edge. */
static void end_tangent(const pt_basis *b, const pt_vel *pv,
                        const pt_visc *vs, const real_t n[2],
                        const real_t gn[2], real_t dsl, int ne, real_t *K)
{
    real_t col[2][VD_MAX];
    end_cols(pv, vs, n, gn, col);
    for (int a = 0; a < pv->n && a < VD_MAX; a++) {
        int cc = pv->comp[a];
        if (pv->val[a] == CM_R(0.0)) {
            continue;
        }
        real_t *row = K + (size_t)pv->idx[a] * (size_t)ne;
        const real_t dv = dsl * pv->val[a], dvp = dv * vs->phip;
        const real_t *cl = col[cc];
        for (int bb = 0; bb < pv->n && bb < VD_MAX; bb++) {
            row[pv->idx[bb]] -= dv * cl[bb];
        }
        for (int m = 0; m < 4; m++) {
            row[3 * m + 2] -= dvp * b->val[m] * gn[cc];
        }
    }
}

/* Inlet/outlet terms of [V]: (n.w) p_bc - Lambda (tau n).w. */
static void end_point(const cm__ctx *c, const pt_basis *b, const pt_kin *k,
                      const real_t n[2], real_t pbc, real_t ds, int ne,
                      real_t *r, real_t *K, int *clamp)
{
    pt_vel pv;
    pt_visc vs;
    real_t gn[2], gnn;
    visc_at(c, k, &vs, clamp);
    gdot_n(k, n, gn, &gnn);
    const real_t L = c->Lambda;
    /* the nodal tests only (the bubbles vanish on the edge) */
    for (int a = 0; a < 4; a++) {
        for (int cc = 0; cc < 2; cc++) {
            /* [V]: (n.w) p_bc - Lambda (tau n).w, p_bc of eq. (25a,b) */
            r[3 * a + cc] += ds * b->val[a] *
                             (n[cc] * pbc - L * vs.phi * gn[cc]);
        }
    }
    if (K == NULL || L == CM_R(0.0)) {
        return;
    }
    vel_at(b, k, &pv);
    end_tangent(b, &pv, &vs, n, gn, ds * L, ne, K);
}

/* Test-only traction g on boundary part `part`: R_w -= int g.w ds. */
static void hook_traction(const cm__ctx *c, const pt_basis *b, int part,
                          const real_t n[2], real_t ds, real_t *r)
{
    const cm_flow_hook *h = c->prm->hook;
    if (h == NULL || h->traction == NULL) {
        return;
    }
    real_t g[2] = {CM_R(0.0), CM_R(0.0)};
    h->traction(h->ctx, part, b->xq, b->yq, n, g);
    for (int m = 0; m < 4; m++) {
        real_t *rm = r + (size_t)m * 3u;
        rm[0] -= ds * b->val[m] * g[0];
        rm[1] -= ds * b->val[m] * g[1];
    }
}

/* Reference point of edge coordinate s (a Gauss point) on edge `part`. */
static void edge_ref(int part, real_t s, real_t *xi, real_t *eta)
{
    switch (part) {
    case CM_FLOW_BASE:
        *xi = s;
        *eta = CM_R(-1.0);
        break;
    case CM_FLOW_TOP:
        *xi = s;
        *eta = CM_R(1.0);
        break;
    case CM_FLOW_OUTLET:
        *xi = CM_R(-1.0);
        *eta = s;
        break;
    default:
        *xi = CM_R(1.0);
        *eta = s;
        break;
    }
}

/* Edge length element |dx/ds_ref| and the straight edge's outward normal. */
static real_t edge_geom(int part, const pt_basis *b, real_t ne_out[2])
{
    int along_xi = part == CM_FLOW_BASE || part == CM_FLOW_TOP;
    real_t tx = along_xi ? b->x_xi : b->x_eta;
    real_t ty = along_xi ? b->y_xi : b->y_eta;
    real_t len = CM_SQRT(tx * tx + ty * ty);
    /* base and inlet: (ty, -tx); top and outlet: (-ty, tx) */
    real_t s = (part == CM_FLOW_BASE || part == CM_FLOW_INLET) ? CM_R(1.0)
                                                               : CM_R(-1.0);
    ne_out[0] = s * ty / len;
    ne_out[1] = -s * tx / len;
    return len;
}

/* Exact outward normal of part at x: base (0,-1), top (-h',1)/|.|, ends
 * (-1,0) and (1,0). */
static void exact_normal(const cm__ctx *c, int part, real_t x, real_t n[2])
{
    n[0] = CM_R(0.0);
    n[1] = CM_R(0.0);
    if (part == CM_FLOW_BASE) {
        n[1] = CM_R(-1.0);
    } else if (part == CM_FLOW_TOP) {
        real_t dh = cm_dh(&c->geo, x);
        real_t s = CM_R(1.0) / CM_SQRT(CM_R(1.0) + dh * dh);
        n[0] = -dh * s;
        n[1] = s;
    } else {
        n[0] = part == CM_FLOW_OUTLET ? CM_R(-1.0) : CM_R(1.0);
    }
}

/* Pressure data eq. (25a) at the inlet, eq. (25b) (model-notes) at the
 * outlet. */
static real_t p_bc(const cm__ctx *c, int part, real_t y)
{
    if (part == CM_FLOW_INLET) {
        return c->ph - c->Fy * (CM_R(1.0) - y); /* eq. (25a) */
    }
    return c->ph - c->p_step - c->Fy * (c->geo.h_out - y); /* eq. (25b) */
}

/* The basis and the fields at edge point (xi, eta): with ref (the
 * residual-only reduced tick) from the reference derivatives, without
 * the shapes' physical derivatives (b->dx, dy undefined); else
 * basis_at and kin_at. */
static void edge_kin(const cm__ctx *c, const cm__elem *e, real_t xi,
                     real_t eta, int ref, pt_basis *b, pt_kin *k)
{
    if (!ref) {
        basis_at(c, e, xi, eta, b);
        kin_at(b, e, k);
        return;
    }
    real_t dxi[NV_MAX], deta[NV_MAX];
    pt_ref pr;
    basis_geo(c, e, xi, eta, b, dxi, deta);
    pr.val = b->val;
    pr.dxi = dxi;
    pr.deta = deta;
    pr.x_xi = b->x_xi;
    pr.x_eta = b->x_eta;
    pr.y_xi = b->y_xi;
    pr.y_eta = b->y_eta;
    pr.id = CM_R(1.0) / b->det;
    kin_ref(c, e, &pr, k);
}

static void edge_terms(const cm__ctx *c, const cm__elem *e, int part,
                       int ne, real_t *r, real_t *K, int *clamp)
{
    const real_t *gx = gauss_x[rule_row(c)], *gw = gauss_w[rule_row(c)];
    for (int g = 0; g < rule_n(c); g++) {
        real_t xi, eta, n[2], nedge[2];
        pt_basis b;
        pt_kin k;
        edge_ref(part, gx[g], &xi, &eta);
        edge_kin(c, e, xi, eta, K == NULL && c->r_ref, &b, &k);
        real_t ds = gw[g] * edge_geom(part, &b, nedge);
        exact_normal(c, part, b.xq, n);
        if (part == CM_FLOW_BASE || part == CM_FLOW_TOP) {
            const cm_flow_hook *h = c->prm->hook;
            wall_pt wp;
            if (h != NULL && h->edge_normals) {
                n[0] = nedge[0];
                n[1] = nedge[1];
            }
            wp.n[0] = n[0];
            wp.n[1] = n[1];
            wp.t[0] = n[1];
            wp.t[1] = -n[0];
            /* sec. 3.2: 10 q^2/h_e, q = 2, with h_e the element's size
             * normal to the wall (robust on stretched elements) */
            wp.xi_pen = CM_R(40.0) / e->he;
            wp.slip = part == CM_FLOW_BASE ? &c->prm->slip_base
                                           : &c->prm->slip_top;
            wp.ds = ds;
            wall_point(c, &b, &k, &wp, ne, r, K, clamp);
        } else {
            end_point(c, &b, &k, n, p_bc(c, part, b.yq), ds, ne, r, K,
                      clamp);
        }
        hook_traction(c, &b, part, n, ds, r);
    }
}

void cm__elem_eval(const cm__ctx *c, const cm__elem *e, real_t *r,
                   real_t *K, int *clamp)
{
    const int ne = cm__elem_ne(c);
    for (int i = 0; i < ne; i++) {
        r[i] = CM_R(0.0);
    }
    if (K != NULL) {
        cm__zero(K, (size_t)ne * (size_t)ne);
    }
    const real_t *gx = gauss_x[rule_row(c)], *gw = gauss_w[rule_row(c)];
    for (int gi = 0; gi < rule_n(c); gi++) {
        for (int gj = 0; gj < rule_n(c); gj++) {
            pt_basis b;
            pt_kin k;
            if (e->gp != NULL && K == NULL && c->r_ref) {
                const int kp = gi * rule_n(c) + gj;
                vol_residual_ref(c, e, kp, gw[gi] * gw[gj] *
                                 e->gp[(size_t)kp * CM_FLOW_GP_N + GP_DET],
                                 r, clamp);
                continue;
            }
            if (e->gp != NULL) {
                basis_cached(c, e, gi * rule_n(c) + gj, &b);
            } else {
                basis_at(c, e, gx[gi], gx[gj], &b);
            }
            kin_at(&b, e, &k);
            vol_point(c, &b, &k, gw[gi] * gw[gj] * b.det, ne, r, K, clamp);
        }
    }
    if (K != NULL) {
        mirror_vv(4 + c->nbub, ne, K);
    }
    const int on[4] = {e->base, e->top, e->outlet, e->inlet};
    for (int part = 0; part < 4; part++) {
        if (on[part]) {
            edge_terms(c, e, part, ne, r, K, clamp);
        }
    }
}

void cm__elem_point(const cm__ctx *c, const cm__elem *e, real_t xi,
                    real_t eta, real_t out[5])
{
    pt_basis b;
    pt_kin k;
    basis_at(c, e, xi, eta, &b);
    kin_at(&b, e, &k);
    out[0] = b.xq;
    out[1] = b.yq;
    out[2] = k.u;
    out[3] = k.v;
    out[4] = k.p;
}

/* u, v and p at a point with shape values val, as kin_at sums them (no
 * derivatives; unrolled, in kin_at's order: the same values to the bit):
 * the nodes, the bubble, and the higher bubbles when nv is 7. */
static void kin_values(const real_t *val, int nv, const cm__elem *e,
                       real_t *uo, real_t *vo, real_t *po)
{
    const real_t *q = e->q;
    real_t u = val[0] * q[0], v = val[0] * q[1];
    u += val[1] * q[3];
    v += val[1] * q[4];
    u += val[2] * q[6];
    v += val[2] * q[7];
    u += val[3] * q[9];
    v += val[3] * q[10];
    if (nv > 4) {
        u += val[4] * q[CM__NN];
        v += val[4] * q[CM__NN + 1];
    }
    if (nv > 5) {
        u += val[5] * q[CM__NN + 2];
        v += val[5] * q[CM__NN + 3];
        u += val[6] * q[CM__NN + 4];
        v += val[6] * q[CM__NN + 5];
    }
    real_t p = val[0] * q[2];
    p += val[1] * q[5];
    p += val[2] * q[8];
    p += val[3] * q[11];
    *uo = u;
    *vo = v;
    *po = p;
}

/* Boundary fluxes of one edge with the normals of the assembly. */
static void edge_diag(const cm__ctx *c, const cm__elem *e, int part,
                      real_t *acc)
{
    const real_t *gx = gauss_x[rule_row(c)], *gw = gauss_w[rule_row(c)];
    for (int g = 0; g < rule_n(c); g++) {
        real_t xi, eta, n[2], nedge[2];
        pt_basis b;
        pt_kin k;
        real_t dxi[NV_MAX], deta[NV_MAX];
        edge_ref(part, gx[g], &xi, &eta);
        basis_geo(c, e, xi, eta, &b, dxi, deta);
        kin_values(b.val, b.nv, e, &k.u, &k.v, &k.p);
        real_t ds = gw[g] * edge_geom(part, &b, nedge);
        exact_normal(c, part, b.xq, n);
        const cm_flow_hook *h = c->prm->hook;
        if (h != NULL && h->edge_normals) {
            n[0] = nedge[0];
            n[1] = nedge[1];
        }
        real_t un = k.u * n[0] + k.v * n[1];
        real_t une = k.u * nedge[0] + k.v * nedge[1];
        if (part == CM_FLOW_OUTLET) {
            acc[CM__D_QOUT] += ds * un;
        } else if (part == CM_FLOW_INLET) {
            acc[CM__D_QIN] -= ds * un;
        } else {
            /* t = (n_y, -n_x), the tangent of the wall terms */
            real_t ut = CM_FABS(k.u * n[1] - k.v * n[0]);
            int top = part == CM_FLOW_TOP;
            acc[CM__D_QW_EXACT] += ds * un;
            acc[CM__D_QW_EDGE] += ds * une;
            acc[top ? CM__D_SLIP_TOP : CM__D_SLIP_BASE] += ds * ut;
            acc[top ? CM__D_LEN_TOP : CM__D_LEN_BASE] += ds;
        }
    }
}

/* Shape values and det at volume point (gi, gj) of the element's rule:
 * from the mesh's cache when it holds this rule (the same values,
 * computed once at the build), else as basis_geo computes them. */
static void diag_basis(const cm__ctx *c, const cm__elem *e, int gi, int gj,
                       pt_basis *b)
{
    const real_t *gx = gauss_x[rule_row(c)];
    if (e->gp == NULL) {
        real_t dxi[NV_MAX], deta[NV_MAX];
        basis_geo(c, e, gx[gi], gx[gj], b, dxi, deta);
        return;
    }
    const int k = gi * rule_n(c) + gj;
    const real_t *sh = e->shape + (size_t)k * CM_FLOW_SHAPE_N;
    b->nv = 4 + c->nbub;
    for (int m = 0; m < NV_MAX; m++) {
        b->val[m] = sh[m];
    }
    b->det = e->gp[(size_t)k * CM_FLOW_GP_N + GP_DET];
}

void cm__elem_diag(const cm__ctx *c, const cm__elem *e, real_t *acc)
{
    const real_t *gw = gauss_w[rule_row(c)];
    for (int gi = 0; gi < rule_n(c); gi++) {
        for (int gj = 0; gj < rule_n(c); gj++) {
            pt_basis b;
            real_t u, v, p;
            diag_basis(c, e, gi, gj, &b);
            kin_values(b.val, b.nv, e, &u, &v, &p);
            real_t w = gw[gi] * gw[gj] * b.det;
            acc[CM__D_AREA] += w;
            real_t s2 = u * u + v * v;
            acc[CM__D_SPEED] += w * CM_SQRT(s2);
            acc[CM__D_SPEED2] += w * s2;
            acc[CM__D_P] += w * p;
        }
    }
    const int on[4] = {e->base, e->top, e->outlet, e->inlet};
    for (int part = 0; part < 4; part++) {
        if (on[part]) {
            edge_diag(c, e, part, acc);
        }
    }
}
