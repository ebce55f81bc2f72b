/*
 * ref_th.c - Taylor-Hood Q2/Q1 reference solver of the 2D channel flow
 * (issue 21; design and measurements in docs/reference.md).
 *
 * The continuous problem is the shipped one (docs/flow2d.md "Weak form",
 * paper sec. 3.1, 3.2, eqs. 25a, 25b with docs/model.md), at the target
 * of the continuation (Lambda = 0).  For a velocity test w, pressure q:
 *
 *   R_w = int  tau(u):grad w - p div w - (F + f).w  dx          (28b)
 *       + int_walls (n.w)(p - tau_nn) + (t.w) k(|u_t|,p) u_t
 *                   + xi (u.n)(w.n) - g.w  ds                   [Nitsche]
 *       + int_ends (n.w) p_bc - g.w  ds                         (25a,b)
 *   R_q = -int q div u dx + int_walls q (u.n) ds                (28a)
 *
 * tau = phi gdot, gdot = grad u + grad u^T, |gdot| = sqrt(gdot:gdot/2),
 * phi = cm_phi (sec. 3.1, eq. 2), k = cm_slip_coef (eq. 5), n the exact
 * normal of y = h(x) (cm_dh, eq. 22), xi = 10 q^2 / h_n with q = 2, the
 * velocity degree (sec. 3.2), h_n = |K| / mean wall-edge length as in the
 * shipped solver; v = 0 strongly at x = 0 and x = L (eq. 25).
 *
 * Elements: 9-node biquadratic velocity, 4-node bilinear pressure, the
 * biquadratic isoparametric map through nodes y = eta h(x) (so the top
 * edge interpolates h to third order), 4 x 4 Gauss points in the element
 * and 4 on an edge.  The Jacobian is the central difference of the element
 * residual (step 1e-6 (1 + |q_j|)), assembled into the project's band LU.
 */
#include "ref_th.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#define NG CT_TH_NG
#define NLOC 22 /* local dofs: 9 x (u, v) + 4 p */

const double ct_th_gx[NG] = {-0.86113631159405257522,
                                -0.33998104358485626480,
                                0.33998104358485626480,
                                0.86113631159405257522};
const double ct_th_gw[NG] = {0.34785484513745385737,
                                0.65214515486254614263,
                                0.65214515486254614263,
                                0.34785484513745385737};

static real_t g_ab[CT_TH_MAX_AB];
static int g_ipiv[CT_TH_MAX_DOF];
static real_t g_rhs[CT_TH_MAX_DOF];
static double g_res[CT_TH_MAX_DOF];
static double g_q0[CT_TH_MAX_DOF];
static double g_dq[CT_TH_MAX_DOF];

/* ---- shapes --------------------------------------------------------- */
/* 1D quadratic Lagrange at -1, 0, 1 and derivatives. */
static void lag2(double s, double l[3], double d[3])
{
    l[0] = 0.5 * s * (s - 1.0);
    l[1] = 1.0 - s * s;
    l[2] = 0.5 * s * (s + 1.0);
    d[0] = s - 0.5;
    d[1] = -2.0 * s;
    d[2] = s + 0.5;
}

/* Everything the element residual needs at one point. */
typedef struct {
    double N[9], Nx[9], Ny[9], M[4];
    double x, y, w;       /* physical point, weight (w det or ds)       */
    double n[2], t[2];    /* boundary points: exact normal and tangent  */
    double pbc;           /* end points: p_bc                           */
} th_pt;

typedef struct {
    th_pt vol[NG * NG];
    th_pt edge[4][NG];    /* base, top, outlet, inlet (CM_FLOW_ order)  */
    int on[4];
    double xi_pen;
} th_geo;

static void shapes_at(const double X[9], const double Y[9], double xi,
                      double eta, th_pt *p, double *det, double tan_xi[2],
                      double tan_eta[2])
{
    double lx[3], dx[3], ly[3], dy[3];
    double Nxi[9], Neta[9];
    lag2(xi, lx, dx);
    lag2(eta, ly, dy);
    double xx = 0, yy = 0, x_xi = 0, x_eta = 0, y_xi = 0, y_eta = 0;
    for (int ia = 0; ia < 3; ia++) {
        for (int ja = 0; ja < 3; ja++) {
            int a = ia * 3 + ja;
            p->N[a] = lx[ia] * ly[ja];
            Nxi[a] = dx[ia] * ly[ja];
            Neta[a] = lx[ia] * dy[ja];
            xx += p->N[a] * X[a];
            yy += p->N[a] * Y[a];
            x_xi += Nxi[a] * X[a];
            x_eta += Neta[a] * X[a];
            y_xi += Nxi[a] * Y[a];
            y_eta += Neta[a] * Y[a];
        }
    }
    double d = x_xi * y_eta - x_eta * y_xi;
    for (int a = 0; a < 9; a++) {
        p->Nx[a] = (y_eta * Nxi[a] - y_xi * Neta[a]) / d;
        p->Ny[a] = (x_xi * Neta[a] - x_eta * Nxi[a]) / d;
    }
    for (int ib = 0; ib < 2; ib++) {
        for (int jb = 0; jb < 2; jb++) {
            p->M[ib * 2 + jb] = 0.25 * (1.0 + (ib ? xi : -xi)) *
                                (1.0 + (jb ? eta : -eta));
        }
    }
    p->x = xx;
    p->y = yy;
    *det = d;
    tan_xi[0] = x_xi;
    tan_xi[1] = y_xi;
    tan_eta[0] = x_eta;
    tan_eta[1] = y_eta;
}

/* ---- mesh ------------------------------------------------------------ */
static double h_of(const ct_th *t, double x)
{
    return (double)cm_h(&t->p.prm.channel, (real_t)x);
}

/* Vertex columns: density h^-g (1 + A e^{-x/h_out}) (A only if alpha !=
 * 0), the law of cm_mesh_columns (docs/flow2d.md sec. 1); the reference
 * runs use A = 0.  8192 midpoint samples,
 * cumulative inverted piecewise linearly. */
static void build_columns(ct_th *t)
{
    enum { NS = 8192 };
    static double cum[NS + 1];
    const cm_channel *g = &t->p.prm.channel;
    const double L = (double)g->L, ho = (double)g->h_out;
    const double a = g->tan_alpha != CM_R(0.0) ? t->p.cluster : 0.0;
    cum[0] = 0.0;
    for (int s = 0; s < NS; s++) {
        double x = L * (s + 0.5) / NS;
        double d = pow(h_of(t, x), -t->p.grading) *
                   (1.0 + a * exp(-x / ho));
        cum[s + 1] = cum[s] + d * L / NS;
    }
    int s = 0;
    for (int i = 0; i <= t->p.nx; i++) {
        double target = cum[NS] * pow((double)i / t->p.nx, t->p.corner_grading);
        while (s < NS - 1 && cum[s + 1] < target) {
            s++;
        }
        double f = (target - cum[s]) / (cum[s + 1] - cum[s]);
        const int c = 2 * i;
        t->xc[c] = L * (s + f) / NS;
    }
    t->xc[0] = 0.0;
    t->xc[t->nvc - 1] = L;
    for (int c = 1; c < t->nvc; c += 2) {
        t->xc[c] = 0.5 * (t->xc[c - 1] + t->xc[c + 1]);
    }
}

static void build_rows(ct_th *t)
{
    const int ny = t->p.ny;
    const double w = t->p.wall_grading, pi = 3.14159265358979323846;
    for (int j = 0; j <= ny; j++) {
        /* toward the top wall with the corner grading gamma */
        double s = 1.0 - pow(1.0 - (double)j / ny, t->p.corner_grading);
        const int r = 2 * j;
        t->eta[r] = (1.0 - w) * s + w * 0.5 * (1.0 - cos(pi * s));
    }
    for (int r = 1; r < 2 * ny; r += 2) {
        t->eta[r] = 0.5 * (t->eta[r - 1] + t->eta[r + 1]);
    }
}

static void number_dofs(ct_th *t)
{
    int next = 0;
    for (int c = 0; c < t->nvc; c++) {
        for (int r = 0; r < t->nvr; r++) {
            t->iu[c * t->nvr + r] = next;
            next += 2;
            if (c % 2 == 0 && r % 2 == 0) {
                t->ip[(c / 2) * (t->p.ny + 1) + r / 2] = next++;
            }
        }
    }
    t->ndof = next;
}

/* Global dofs of element (ie, je) in local order. */
static void elem_dofs(const ct_th *t, int ie, int je, int dof[NLOC])
{
    for (int ia = 0; ia < 3; ia++) {
        for (int ja = 0; ja < 3; ja++) {
            int a = ia * 3 + ja;
            int k = t->iu[(2 * ie + ia) * t->nvr + 2 * je + ja];
            const int du = 2 * a;
            dof[du] = k;
            dof[du + 1] = k + 1;
        }
    }
    for (int ib = 0; ib < 2; ib++) {
        for (int jb = 0; jb < 2; jb++) {
            dof[18 + ib * 2 + jb] = t->ip[(ie + ib) * (t->p.ny + 1) + je + jb];
        }
    }
}

static int band_width(const ct_th *t)
{
    int kl = 0;
    for (int ie = 0; ie < t->p.nx; ie++) {
        for (int je = 0; je < t->p.ny; je++) {
            int dof[NLOC];
            elem_dofs(t, ie, je, dof);
            int lo = dof[0], hi = dof[0];
            for (int a = 1; a < NLOC; a++) {
                lo = dof[a] < lo ? dof[a] : lo;
                hi = dof[a] > hi ? dof[a] : hi;
            }
            kl = hi - lo > kl ? hi - lo : kl;
        }
    }
    return kl;
}

int ct_th_setup(ct_th *t, const ct_th_params *p)
{
    if (p->nx < 1 || p->ny < 1 || p->nx > CT_TH_MAX_NX ||
        p->ny > CT_TH_MAX_NY) {
        return CM_ERR_CAPACITY;
    }
    if (!(p->grading >= 0.0 && p->grading <= 1.0 && p->cluster >= 0.0 &&
          p->wall_grading >= 0.0 && p->wall_grading <= 1.0 &&
          p->corner_grading >= 1.0 && p->corner_grading <= 8.0 &&
          p->lambda > 0.0)) {
        return CM_ERR_ARG;
    }
    t->p = *p;
    t->nvc = 2 * p->nx + 1;
    t->nvr = 2 * p->ny + 1;
    build_columns(t);
    build_rows(t);
    for (int c = 0; c < t->nvc; c++) {
        t->hx[c] = h_of(t, t->xc[c]);
        if (!(t->hx[c] > 0.0)) {
            return CM_ERR_ARG;
        }
    }
    number_dofs(t);
    t->kl = band_width(t);
    size_t ldab = 3u * (size_t)t->kl + 1u;
    if (ldab * (size_t)t->ndof > CT_TH_MAX_AB) {
        return CM_ERR_CAPACITY;
    }
    memset(t->q, 0, sizeof t->q);
    return 0;
}

/* ---- element geometry ------------------------------------------------- */
/* Node coordinates of element (ie, je) in local order. */
static void elem_xy(const ct_th *t, int ie, int je, double X[9],
                    double Y[9])
{
    for (int ia = 0; ia < 3; ia++) {
        for (int ja = 0; ja < 3; ja++) {
            int c = 2 * ie + ia, r = 2 * je + ja;
            X[ia * 3 + ja] = t->xc[c];
            Y[ia * 3 + ja] = t->eta[r] * t->hx[c];
        }
    }
}

/* Reference point of edge coordinate s on edge `part`. */
static void edge_ref(int part, double s, double *xi, double *eta)
{
    *xi = part == CM_FLOW_OUTLET ? -1.0 : part == CM_FLOW_INLET ? 1.0 : s;
    *eta = part == CM_FLOW_BASE ? -1.0 : part == CM_FLOW_TOP ? 1.0 : s;
}

/* Exact outward normal (docs/flow2d.md "Exact normals"). */
static void exact_normal(const ct_th *t, int part, double x, double n[2])
{
    n[0] = n[1] = 0.0;
    if (part == CM_FLOW_BASE) {
        n[1] = -1.0;
    } else if (part == CM_FLOW_TOP) {
        double dh = (double)cm_dh(&t->p.prm.channel, (real_t)x);
        double s = 1.0 / sqrt(1.0 + dh * dh);
        n[0] = -dh * s;
        n[1] = s;
    } else {
        n[0] = part == CM_FLOW_OUTLET ? -1.0 : 1.0;
    }
}

/* p_bc of eq. (25a) at the inlet and (25b, docs/model.md) at the outlet;
 * 0 under a test hook. */
static double p_bc(const ct_th *t, int part, double y)
{
    const double ct = cos((double)t->p.prm.theta);
    if (t->p.hook != NULL) {
        return 0.0;
    }
    if (part == CM_FLOW_INLET) {
        return t->p.ph + ct * (1.0 - y); /* eq. (25a) */
    }
    return t->p.ph - (double)t->p.prm.p_step +
           ct * ((double)t->p.prm.channel.h_out - y); /* eq. (25b) */
}

static void elem_geo(const ct_th *t, int ie, int je, th_geo *g)
{
    double X[9], Y[9], det, txi[2], teta[2], area = 0.0, lwall = 0.0;
    elem_xy(t, ie, je, X, Y);
    for (int gi = 0; gi < NG; gi++) {
        for (int gj = 0; gj < NG; gj++) {
            th_pt *p = &g->vol[gi * NG + gj];
            shapes_at(X, Y, ct_th_gx[gi], ct_th_gx[gj], p, &det, txi, teta);
            p->w = ct_th_gw[gi] * ct_th_gw[gj] * det;
            area += p->w;
        }
    }
    g->on[CM_FLOW_BASE] = je == 0;
    g->on[CM_FLOW_TOP] = je == t->p.ny - 1;
    g->on[CM_FLOW_OUTLET] = ie == 0;
    g->on[CM_FLOW_INLET] = ie == t->p.nx - 1;
    for (int part = 0; part < 4; part++) {
        for (int k = 0; k < NG; k++) {
            double xi, eta;
            th_pt *p = &g->edge[part][k];
            edge_ref(part, ct_th_gx[k], &xi, &eta);
            shapes_at(X, Y, xi, eta, p, &det, txi, teta);
            const double *tg = part <= CM_FLOW_TOP ? txi : teta;
            p->w = ct_th_gw[k] * sqrt(tg[0] * tg[0] + tg[1] * tg[1]);
            exact_normal(t, part, p->x, p->n);
            p->t[0] = p->n[1];
            p->t[1] = -p->n[0];
            p->pbc = part >= CM_FLOW_OUTLET ? p_bc(t, part, p->y) : 0.0;
            if (part <= CM_FLOW_TOP) {
                lwall += 0.5 * p->w;
            }
        }
    }
    /* sec. 3.2: xi = 10 q^2 / h_e, q = 2, h_e the size normal to the wall
     * (the shipped choice, docs/flow2d.md sec. 1) */
    g->xi_pen = 40.0 / (area / lwall);
}

/* ---- element residual ------------------------------------------------- */
typedef struct {
    double u, v, ux, uy, vx, vy, p;
} th_kin;

static void kin(const th_pt *p, const double q[NLOC], th_kin *k)
{
    memset(k, 0, sizeof *k);
    for (int a = 0; a < 9; a++) {
        const double qu = q[a + a], qv = q[a + a + 1];
        k->u += p->N[a] * qu;
        k->v += p->N[a] * qv;
        k->ux += p->Nx[a] * qu;
        k->uy += p->Ny[a] * qu;
        k->vx += p->Nx[a] * qv;
        k->vy += p->Ny[a] * qv;
    }
    for (int b = 0; b < 4; b++) {
        k->p += p->M[b] * q[18 + b];
    }
}

/* The particle size at a point: the nodal field of the time-dependent
 * reference (cmd_refrun.c), bilinear on its grid, or the uniform value. */
static double size_at(const ct_th *t, const th_pt *pt)
{
    if (t->p.lam == NULL) {
        return t->p.lambda;
    }
    return (double)cm_size_eval(t->p.lam_grid, t->p.lam, (real_t)pt->x,
                                (real_t)pt->y);
}

/* phi(|gdot|, p, lambda) of sec. 3.1 (cm_phi), or the test's constant. */
static double visc(const ct_th *t, const th_pt *pt, const th_kin *k)
{
    double e12 = k->uy + k->vx;
    /* |gdot| = sqrt(gdot:gdot / 2) (model-notes) */
    double g = sqrt(2.0 * k->ux * k->ux + 2.0 * k->vy * k->vy + e12 * e12);
    const ct_th_hook *h = t->p.hook;
    if (h != NULL && !h->use_law) {
        return h->mu_const;
    }
    return (double)cm_phi(&t->p.prm.rheo, (real_t)g, (real_t)k->p,
                          (real_t)size_at(t, pt));
}

static void vol_res(const ct_th *t, const th_pt *p, const double q[NLOC],
                    double r[NLOC])
{
    th_kin k;
    kin(p, q, &k);
    const double phi = visc(t, p, &k), th = (double)t->p.prm.theta;
    double f[2] = {0.0, 0.0};
    const ct_th_hook *h = t->p.hook;
    if (h == NULL) {
        f[0] = -sin(th); /* gravity F = (-sin theta, -cos theta) */
        f[1] = -cos(th);
    } else if (h->body != NULL) {
        h->body(h->ctx, p->x, p->y, f);
    }
    const double e11 = 2.0 * k.ux, e22 = 2.0 * k.vy, e12 = k.uy + k.vx;
    const double w = p->w, divu = k.ux + k.vy;
    for (int a = 0; a < 9; a++) {
        /* (28b): tau:grad w - p div w - F.w, tau = phi gdot */
        r[a + a] += w * (phi * (e11 * p->Nx[a] + e12 * p->Ny[a]) -
                         k.p * p->Nx[a] - f[0] * p->N[a]);
        r[a + a + 1] += w * (phi * (e12 * p->Nx[a] + e22 * p->Ny[a]) -
                             k.p * p->Ny[a] - f[1] * p->N[a]);
    }
    for (int b = 0; b < 4; b++) {
        r[18 + b] -= w * p->M[b] * divu; /* (28a) */
    }
}

static void hook_g(const ct_th *t, int part, const th_pt *p, double g[2])
{
    const ct_th_hook *h = t->p.hook;
    g[0] = g[1] = 0.0;
    if (h != NULL && h->traction != NULL) {
        h->traction(h->ctx, part, p->x, p->y, p->n, g);
    }
}

static void wall_res(const ct_th *t, int part, const th_pt *p, double xi,
                     const double q[NLOC], double r[NLOC])
{
    th_kin k;
    double g[2], kk;
    kin(p, q, &k);
    hook_g(t, part, p, g);
    const double phi = visc(t, p, &k);
    const double *n = p->n, *tt = p->t;
    const double e11 = 2.0 * k.ux, e22 = 2.0 * k.vy, e12 = k.uy + k.vx;
    const double gnn = n[0] * (e11 * n[0] + e12 * n[1]) +
                       n[1] * (e12 * n[0] + e22 * n[1]);
    const double un = k.u * n[0] + k.v * n[1], ut = k.u * tt[0] + k.v * tt[1];
    const ct_th_hook *h = t->p.hook;
    if (h != NULL && !h->use_law) {
        kk = h->k_lin;
    } else {
        real_t kr;
        const cm_slip *s = part == CM_FLOW_BASE ? &t->p.prm.slip_base
                                                : &t->p.prm.slip_top;
        cm_slip_coef(s, (real_t)fabs(ut), (real_t)k.p, &kr, NULL, NULL);
        kk = (double)kr; /* -tau_slip = k u_t (eq. 5, model-notes sign) */
    }
    const double cn = k.p - phi * gnn + xi * un, ctn = kk * ut;
    for (int a = 0; a < 9; a++) {
        for (int c = 0; c < 2; c++) {
            /* (n.w)(p - tau_nn) + (t.w) k u_t + xi (u.n)(w.n) - g.w */
            r[2 * a + c] += p->w * p->N[a] * (n[c] * cn + tt[c] * ctn - g[c]);
        }
    }
    for (int b = 0; b < 4; b++) {
        r[18 + b] += p->w * p->M[b] * un; /* + q (u.n) */
    }
}

static void end_res(const ct_th *t, int part, const th_pt *p,
                    double r[NLOC])
{
    double g[2];
    hook_g(t, part, p, g);
    for (int a = 0; a < 9; a++) {
        for (int c = 0; c < 2; c++) {
            /* (n.w) p_bc - g.w, eq. (25a, b); Lambda = 0 at the target */
            r[2 * a + c] += p->w * p->N[a] * (p->n[c] * p->pbc - g[c]);
        }
    }
}

static void elem_res(const ct_th *t, const th_geo *g, const double q[NLOC],
                     double r[NLOC])
{
    memset(r, 0, sizeof(double) * NLOC);
    for (int k = 0; k < NG * NG; k++) {
        vol_res(t, &g->vol[k], q, r);
    }
    for (int part = 0; part < 4; part++) {
        if (!g->on[part]) {
            continue;
        }
        for (int k = 0; k < NG; k++) {
            if (part <= CM_FLOW_TOP) {
                wall_res(t, part, &g->edge[part][k], g->xi_pen, q, r);
            } else {
                end_res(t, part, &g->edge[part][k], r);
            }
        }
    }
}

/* ---- assembly ---------------------------------------------------------- */
/* u at a sloped end's top corner, where v = 0 (end) and u.n = 0 (wall)
 * leave u = 0 (eq. 24; the shipped dirichlet() in flow2d_assemble.c).
 * Not at the outlet of the outlet_free_v variant. */
static int corner_u(const ct_th *t, int ie, int je, int a_loc)
{
    if (a_loc >= 18 || a_loc % 2 != 0 || je != t->p.ny - 1 ||
        (a_loc / 2) % 3 != 2) {
        return 0;
    }
    const int ia = (a_loc / 2) / 3;
    const cm_channel *g = &t->p.prm.channel;
    return (ie == 0 && ia == 0 && g->tan_alpha != CM_R(0.0) &&
            !t->p.outlet_free_v) ||
           (ie == t->p.nx - 1 && ia == 2 && g->tan_beta != CM_R(0.0));
}

/* The dof of u at the top corner of end s (0 outlet, 1 inlet) if that end
 * slopes, else -1. */
static int corner_dof(const ct_th *t, int s)
{
    const cm_channel *g = &t->p.prm.channel;
    const real_t slope = s == 0 ? g->tan_alpha : g->tan_beta;
    if (slope == CM_R(0.0) || (s == 0 && t->p.outlet_free_v)) {
        return -1;
    }
    return t->iu[(s == 0 ? 0 : t->nvc - 1) * t->nvr + t->nvr - 1];
}

/* v = 0 strongly at the ends (eq. 24): the v dofs of columns 0, 2nx;
 * and the sloped ends' corner u. */
static int is_dirichlet(const ct_th *t, int ie, int je, int a_loc)
{
    if (corner_u(t, ie, je, a_loc)) {
        return 1;
    }
    if (a_loc >= 18 || a_loc % 2 == 0) {
        return 0;
    }
    int ia = (a_loc / 2) / 3;
    return (ie == 0 && ia == 0 && !t->p.outlet_free_v) ||
           (ie == t->p.nx - 1 && ia == 2);
}

static void band_add(const ct_th *t, int i, int j, double v)
{
    const int kl = t->kl, ldab = 3 * kl + 1;
    CM_GB_AT(g_ab, ldab, kl, kl, i, j) += (real_t)v;
}

static void elem_jac(const ct_th *t, int ie, int je, const th_geo *g,
                     const int dof[NLOC], double ql[NLOC])
{
    double rp[NLOC], rm[NLOC];
    for (int j = 0; j < NLOC; j++) {
        if (is_dirichlet(t, ie, je, j)) {
            continue;
        }
        const double q0 = ql[j], hs = 1e-6 * (1.0 + fabs(q0));
        ql[j] = q0 + hs;
        elem_res(t, g, ql, rp);
        ql[j] = q0 - hs;
        elem_res(t, g, ql, rm);
        ql[j] = q0;
        for (int i = 0; i < NLOC; i++) {
            if (!is_dirichlet(t, ie, je, i)) {
                band_add(t, dof[i], dof[j], (rp[i] - rm[i]) / (2.0 * hs));
            }
        }
    }
}

/* Residual into g_res (Dirichlet rows 0) and, with jac, the band. */
static void assemble(const ct_th *t, const double *q, int jac)
{
    const int ldab = 3 * t->kl + 1;
    memset(g_res, 0, sizeof(double) * (size_t)t->ndof);
    if (jac) {
        memset(g_ab, 0, sizeof(real_t) * (size_t)ldab * (size_t)t->ndof);
    }
    static th_geo g;
    for (int ie = 0; ie < t->p.nx; ie++) {
        for (int je = 0; je < t->p.ny; je++) {
            int dof[NLOC];
            double ql[NLOC], r[NLOC];
            elem_dofs(t, ie, je, dof);
            elem_geo(t, ie, je, &g);
            for (int a = 0; a < NLOC; a++) {
                ql[a] = q[dof[a]];
            }
            elem_res(t, &g, ql, r);
            for (int a = 0; a < NLOC; a++) {
                if (!is_dirichlet(t, ie, je, a)) {
                    g_res[dof[a]] += r[a];
                }
            }
            if (jac) {
                elem_jac(t, ie, je, &g, dof, ql);
            }
        }
    }
    if (jac) {
        for (int r = 0; r < t->nvr; r++) {
            if (!t->p.outlet_free_v) {
                band_add(t, t->iu[r] + 1, t->iu[r] + 1, 1.0);
            }
            int k = t->iu[(t->nvc - 1) * t->nvr + r] + 1;
            band_add(t, k, k, 1.0);
        }
        for (int s = 0; s < 2; s++) {
            const int k = corner_dof(t, s);
            if (k >= 0) {
                band_add(t, k, k, 1.0);
            }
        }
    }
}

static double norm2(const double *v, int n)
{
    double s = 0.0;
    for (int i = 0; i < n; i++) {
        s += v[i] * v[i];
    }
    return sqrt(s);
}

static double norm_inf(const double *v, int n)
{
    double s = 0.0;
    for (int i = 0; i < n; i++) {
        s = fabs(v[i]) > s ? fabs(v[i]) : s;
    }
    return s;
}

static void zero_end_v(ct_th *t)
{
    for (int r = 0; r < t->nvr; r++) {
        if (!t->p.outlet_free_v) {
            t->q[t->iu[r] + 1] = 0.0;
        }
        t->q[t->iu[(t->nvc - 1) * t->nvr + r] + 1] = 0.0;
    }
    for (int s = 0; s < 2; s++) {
        const int k = corner_dof(t, s);
        if (k >= 0) {
            t->q[k] = 0.0;
        }
    }
}

/* One Newton step with backtracking; 0 accepted, 1 no descent, 2 LU. */
static int newton_step(ct_th *t, double *rn, double *step)
{
    const int n = t->ndof, kl = t->kl, ldab = 3 * kl + 1;
    assemble(t, t->q, 1);
    *rn = norm2(g_res, n);
    for (int i = 0; i < n; i++) {
        g_rhs[i] = (real_t)(-g_res[i]);
    }
    if (cm_gbtrf(n, kl, kl, g_ab, ldab, g_ipiv) != 0 ||
        cm_gbtrs(n, kl, kl, g_ab, ldab, g_ipiv, g_rhs) != 0) {
        return 2;
    }
    for (int i = 0; i < n; i++) {
        g_dq[i] = (double)g_rhs[i];
        g_q0[i] = t->q[i];
    }
    *step = norm_inf(g_dq, n);
    double alpha = 1.0;
    for (int trial = 0; trial < 20; trial++) {
        for (int i = 0; i < n; i++) {
            t->q[i] = g_q0[i] + alpha * g_dq[i];
        }
        assemble(t, t->q, 0);
        double r1 = norm2(g_res, n);
        /* sufficient decrease, or already at round-off (no decrease is
         * possible there) */
        if (isfinite(r1) && (r1 <= (1.0 - 1e-4 * alpha) * *rn || r1 <= 1e-13)) {
            *step *= alpha;
            return 0;
        }
        alpha *= 0.5;
    }
    memcpy(t->q, g_q0, sizeof(double) * (size_t)n);
    return 1;
}

int ct_th_solve(ct_th *t, int max_iters, double tol, ct_th_info *info)
{
    double rn = 0.0, step = 0.0, r0 = -1.0;
    int it = 0, rc = 1;
    zero_end_v(t);
    for (; it < max_iters; it++) {
        int s = newton_step(t, &rn, &step);
        if (r0 < 0.0) {
            r0 = rn;
        }
        if (s != 0) {
            rc = 2;
            break;
        }
        double qs = norm_inf(t->q, t->ndof);
        if (step <= tol * (1.0 + qs)) {
            rc = 0;
            it++;
            break;
        }
    }
    assemble(t, t->q, 0);
    ct_th_diagnostics(t, info);
    info->status = rc;
    info->iters = it;
    info->residual = norm2(g_res, t->ndof);
    info->residual0 = r0;
    info->step = step;
    return rc;
}

/* ---- guesses and evaluation -------------------------------------------- */
void ct_th_set_guess(ct_th *t,
                     void (*fn)(const void *ctx, double x, double y,
                                double out[3]),
                     const void *ctx)
{
    for (int c = 0; c < t->nvc; c++) {
        for (int r = 0; r < t->nvr; r++) {
            double o[3], x = t->xc[c], y = t->eta[r] * t->hx[c];
            fn(ctx, x, y, o);
            int k = t->iu[c * t->nvr + r];
            t->q[k] = o[0];
            t->q[k + 1] = o[1];
            if (c % 2 == 0 && r % 2 == 0) {
                t->q[t->ip[(c / 2) * (t->p.ny + 1) + r / 2]] = o[2];
            }
        }
    }
    zero_end_v(t);
}

static void from_flow(const void *ctx, double x, double y, double out[3])
{
    real_t o[5];
    (void)cm_flow_eval((const cm_flow *)ctx, (real_t)x, (real_t)y, o);
    out[0] = (double)o[2];
    out[1] = (double)o[3];
    out[2] = (double)o[4];
}

static void from_th(const void *ctx, double x, double y, double out[3])
{
    ct_th_eval((const ct_th *)ctx, x, y, out);
}

void ct_th_guess_flow(ct_th *t, const cm_flow *f)
{
    ct_th_set_guess(t, from_flow, f);
}

void ct_th_guess_th(ct_th *t, const ct_th *from)
{
    ct_th_set_guess(t, from_th, from);
}

/* Interval i of the increasing z[0], z[2], .., z[2n] holding v. */
static int interval_even(const double *z, int n, double v)
{
    int lo = 0, hi = n;
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (z[mid + mid] <= v) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    return lo;
}

void ct_th_eval(const ct_th *t, double x, double y, double out[3])
{
    const double L = t->xc[t->nvc - 1];
    x = x < 0.0 ? 0.0 : (x > L ? L : x);
    int ie = interval_even(t->xc, t->p.nx, x);
    const int c0 = 2 * ie, r0 = 0;
    double x0 = t->xc[c0], x2 = t->xc[c0 + 2];
    double xi = 2.0 * (x - x0) / (x2 - x0) - 1.0, l[3], d[3];
    lag2(xi, l, d);
    /* the map is x(xi), y = H(xi) E(eta) (ref_th.c header) */
    double H = l[0] * t->hx[c0] + l[1] * t->hx[c0 + 1] +
               l[2] * t->hx[c0 + 2];
    double s = y / H;
    s = s < 0.0 ? 0.0 : (s > 1.0 ? 1.0 : s);
    int je = interval_even(t->eta, t->p.ny, s);
    const int rj = 2 * je + r0;
    double e0 = t->eta[rj], e2 = t->eta[rj + 2];
    double eta = 2.0 * (s - e0) / (e2 - e0) - 1.0;
    th_pt p;
    double X[9], Y[9], det, a1[2], a2[2], ql[NLOC];
    int dof[NLOC];
    th_kin k;
    elem_xy(t, ie, je, X, Y);
    shapes_at(X, Y, xi, eta, &p, &det, a1, a2);
    elem_dofs(t, ie, je, dof);
    for (int a = 0; a < NLOC; a++) {
        ql[a] = t->q[dof[a]];
    }
    kin(&p, ql, &k);
    out[0] = k.u;
    out[1] = k.v;
    out[2] = k.p;
}

/* ---- diagnostics ------------------------------------------------------- */
void ct_th_diagnostics(const ct_th *t, ct_th_info *info)
{
    static th_geo g;
    double area = 0.0, sp = 0.0, pm = 0.0, qo = 0.0, qi = 0.0;
    memset(info, 0, sizeof *info);
    info->p_min = 1e300;
    info->p_min_far = 1e300;
    for (int ie = 0; ie < t->p.nx; ie++) {
        for (int je = 0; je < t->p.ny; je++) {
            int dof[NLOC];
            double ql[NLOC];
            th_kin k;
            elem_dofs(t, ie, je, dof);
            elem_geo(t, ie, je, &g);
            for (int a = 0; a < NLOC; a++) {
                ql[a] = t->q[dof[a]];
            }
            for (int m = 0; m < NG * NG; m++) {
                kin(&g.vol[m], ql, &k);
                area += g.vol[m].w;
                sp += g.vol[m].w * sqrt(k.u * k.u + k.v * k.v);
                pm += g.vol[m].w * k.p;
            }
            for (int m = 0; m < NG && (g.on[CM_FLOW_OUTLET] ||
                                       g.on[CM_FLOW_INLET]); m++) {
                if (g.on[CM_FLOW_OUTLET]) {
                    kin(&g.edge[CM_FLOW_OUTLET][m], ql, &k);
                    qo -= g.edge[CM_FLOW_OUTLET][m].w * k.u; /* n = (-1, 0) */
                }
                if (g.on[CM_FLOW_INLET]) {
                    kin(&g.edge[CM_FLOW_INLET][m], ql, &k);
                    qi -= g.edge[CM_FLOW_INLET][m].w * k.u;
                }
            }
            for (int b = 0; b < 4; b++) {
                const int c = 2 * (ie + b / 2), r = 2 * (je + b % 2);
                const double xv = t->xc[c], yv = t->eta[r] * t->hx[c];
                if (ql[18 + b] < info->p_min_far &&
                    !cm_singular_corner(&t->p.prm.channel, (real_t)xv,
                                        (real_t)yv)) {
                    info->p_min_far = ql[18 + b];
                }
                if (ql[18 + b] < info->p_min) {
                    info->p_min = ql[18 + b];
                    info->p_min_x = xv;
                    info->p_min_y = yv;
                }
            }
        }
    }
    info->corner_dx = t->xc[2] - t->xc[0];
    info->corner_dy = (1.0 - t->eta[t->nvr - 3]) * t->hx[0];
    info->area = area;
    info->mean_speed = sp / area;
    info->p_mean = pm / area;
    info->Q_out = qo;
    info->Q_in = qi;
}

void ct_th_errors(const ct_th *t,
                  void (*exact)(const void *ctx, double x, double y,
                                double out[3]),
                  const void *ctx, double *eu, double *ep)
{
    static th_geo g;
    double su = 0.0, spp = 0.0;
    for (int ie = 0; ie < t->p.nx; ie++) {
        for (int je = 0; je < t->p.ny; je++) {
            int dof[NLOC];
            double ql[NLOC], ex[3];
            th_kin k;
            elem_dofs(t, ie, je, dof);
            elem_geo(t, ie, je, &g);
            for (int a = 0; a < NLOC; a++) {
                ql[a] = t->q[dof[a]];
            }
            for (int m = 0; m < NG * NG; m++) {
                kin(&g.vol[m], ql, &k);
                exact(ctx, g.vol[m].x, g.vol[m].y, ex);
                double du = k.u - ex[0], dv = k.v - ex[1], dp = k.p - ex[2];
                su += g.vol[m].w * (du * du + dv * dv);
                spp += g.vol[m].w * dp * dp;
            }
        }
    }
    *eu = sqrt(su);
    *ep = sqrt(spp);
}
