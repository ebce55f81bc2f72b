/*
 * flow2d_int.h - internals of the 2D flow solver shared by flow2d*.c and
 * the white-box tests (prefix cm__).  Not part of the public API.
 *
 * Element unknowns (local numbering): node a = 0..3 counter-clockwise from
 * (xi, eta) = (-1,-1), unknowns u, v, p of node a at 3a, 3a+1, 3a+2; then
 * the bubble coefficients, bubble m component c at 12 + 2m + c.  The
 * rotated pair (bubbles 2) stores 3 unknowns per element (st.qb: b0, b1,
 * b2); cm__elem_gather spreads them into this 3-bubble layout, which is
 * the kernel's.
 */
#ifndef CM_FLOW2D_INT_H
#define CM_FLOW2D_INT_H

#include "crusher.h"

#define CM__NN 12                     /* nodal unknowns per element  */
#define CM__NE (CM__NN + CM_FLOW_MAX_BUB) /* all unknowns, at most   */

/* What the element kernel needs beyond the element's own data. */
typedef struct {
    const cm_flow_params *prm;
    cm_channel geo;        /* current shape (exact wall normals)    */
    real_t ph, p_step;     /* eq. (25a), (25b)                      */
    real_t Lambda;         /* inlet/outlet viscous traction factor  */
    real_t Fx, Fy;         /* gravity (-sin th, -cos th)            */
    int nbub;              /* kernel bubbles per component: 1 or 3
                            * (3 also for the rotated pair, bubbles 2,
                            * which the assembly reduces)             */
    int nq;                /* Gauss points per direction: 2 or 3     */
    int rot;               /* 1: the rotated pair, whose u of xi b and
                            * v of eta b the kernel skips (held at 0)  */
    int r_ref;             /* 1: residual-only volume terms from the
                            * reference derivatives (the reduced
                            * tick, rom.c); 0: from the physical ones */
} cm__ctx;

/* One element: geometry, unknowns and which edges are boundary parts. */
typedef struct {
    real_t x[4], y[4];     /* node coordinates                      */
    real_t lam[4];         /* nodal lambda                          */
    real_t q[CM__NE];      /* local unknowns                        */
    real_t he;             /* size normal to the walls, for xi      */
    int base, top, outlet, inlet; /* edge eta=-1, eta=1, xi=-1, xi=1 */
    const real_t *gp;      /* the mesh's map at the volume points, with
                            * shape the mesh's shape table; NULL: the
                            * kernel computes both from x, y         */
    const real_t *shape;
} cm__elem;

/* The shape table of the nq x nq rule at its volume Gauss points
 * (shape[21 k], k = gi nq + gj: values, d/dxi, d/deta), and from it the
 * map of the element with corners x, y there (gp[8 k]), as the kernel
 * computes them: the cache of cm_flow_mesh. */
void cm__elem_shape_table(int nq, real_t *shape);
void cm__elem_geo(int nq, const real_t x[4], const real_t y[4],
                  const real_t *shape, real_t *gp);

/* Element residual r[ne] and, if K != NULL, the consistent Jacobian
 * K[i*ne + j] = d r_i / d q_j, ne = 12 + 2 nbub.  *clamp is set to 1 if
 * p < CM_P_FLOOR at a quadrature point (left alone otherwise). */
void cm__elem_eval(const cm__ctx *c, const cm__elem *e, real_t *r,
                   real_t *K, int *clamp);

/* The solution at reference point (xi, eta): out = {x, y, u, v, p}. */
void cm__elem_point(const cm__ctx *c, const cm__elem *e, real_t xi,
                    real_t eta, real_t out[5]);

/* Integrals of one element for the diagnostics, added to acc[]: */
enum {
    CM__D_AREA = 0,   /* int 1 dx                           */
    CM__D_SPEED,      /* int |u| dx                         */
    CM__D_P,          /* int p dx                           */
    CM__D_QOUT,       /* int_outlet u.n ds                  */
    CM__D_QIN,        /* -int_inlet u.n ds                  */
    CM__D_QW_EXACT,   /* int_walls u.n ds, the wall-term normal */
    CM__D_QW_EDGE,    /* int_walls u.n_edge ds              */
    CM__D_SPEED2,     /* int |u|^2 dx                       */
    CM__D_SLIP_BASE,  /* int_base |u.t| ds                  */
    CM__D_LEN_BASE,   /* int_base ds                        */
    CM__D_SLIP_TOP,   /* int_top |u.t| ds                   */
    CM__D_LEN_TOP,    /* int_top ds                         */
    CM__D_COUNT
};
void cm__elem_diag(const cm__ctx *c, const cm__elem *e, real_t *acc);

/* Number of element unknowns for ctx c. */
int cm__elem_ne(const cm__ctx *c);

/* Build the kernel context from the solver's current continuation state. */
void cm__ctx_make(const cm_flow *f, cm__ctx *c);

/* Gather element (i, j) of the current state (q, qb given). */
void cm__elem_gather(const cm_flow *f, const real_t *q, const real_t *qb,
                     int i, int j, cm__elem *e);

/* Element (i, j) at state (q, qb) in the stored layout of cm_flow_state
 * (12 nodal unknowns, then the element's nb bubble unknowns): residual
 * r[12 + nb] and, if K != NULL, the consistent Jacobian with stride
 * 12 + nb (the rotated pair reduced from the kernel's 3-bubble layout).
 * K must hold CM__NE * CM__NE reals (the kernel's layout first). */
void cm__elem_local(const cm_flow *f, const cm__ctx *c, const real_t *q,
                    const real_t *qb, int i, int j, real_t *r, real_t *K,
                    int *clamp);

/* The unknowns of element (i, j) in the stacked state z = (q, qb):
 * g[0..12) the nodal ones 3k + c, g[12..12 + nb) ndof + e nb + l. */
void cm__elem_dofs(const cm_flow_mesh *m, int i, int j, int *g);

/* The unknowns held strongly (eq. 24): v at every node of the inlet and
 * outlet, and u at a sloped end's top corner.  Writes them to d (room
 * for CM__HELD_MAX) and returns their count. */
#define CM__HELD_MAX (2 * (CM_MAX_NY + 1) + 2)
int cm__held_dofs(const cm_flow_mesh *m, int *d);

/* Mesh: graded columns and rows, node coordinates, element sizes and r_scale for
 * shape geo (m->nx, m->ny set); scratch holds m->nnode reals.  CM_OK, or
 * CM_ERR_ARG when the columns cannot be built (h <= 0 somewhere). */
int cm__mesh_build(cm_flow_mesh *m, const cm_channel *geo,
                   const cm_flow_params *prm, real_t *scratch);

/* Shape functions at (xi, eta): bilinear N[4] and the bubbles B[3]
 * ((1-xi^2)(1-eta^2) times 1, xi, eta), with reference derivatives. */
void cm__shape(real_t xi, real_t eta, real_t N[4], real_t Nxi[4],
               real_t Neta[4], real_t B[3], real_t Bxi[3], real_t Beta[3]);

/* Assembly of the condensed Newton system (with_jac) or the residual only
 * at state (q, qb) into f->w; returns ||r||_2 (NaN/inf when non-finite). */
real_t cm__assemble(cm_flow *f, const real_t *q, const real_t *qb,
                    int with_jac);

/* Solve the assembled system, leaving the nodal step in f->w.dq and the
 * bubble step in f->w.dqb.  CM_OK or CM_ERR_SINGULAR. */
int cm__solve_step(cm_flow *f);

/* The used part of a flow state from -> to: p_h, the nodal unknowns and
 * the bubbles of the mesh. */
void cm__flow_copy_state(const cm_flow *f, const cm_flow_state *from,
                         cm_flow_state *to);

/* Bubble unknowns per element of the enrichment `bubbles`
 * (cm_flow_params): 2 for bubbles 1, 3 for 2 (the rotated pair), 6 for
 * 3. */
int cm__flow_bubble_count(int bubbles);

/* The flow at rest in the target channel at p_h = ph (no solve): the
 * mesh and lambda as cm_flow_init sets them, the parallel channel's
 * hydrostatic state; ready.  The start of cm_model_init_rom.  CM_OK or
 * cm_flow_init's argument codes. */
int cm__flow_setup(cm_flow *f, const cm_flow_params *prm, real_t ph,
                   const real_t *lambda);

/* Record a good solution (p_h, Q_out) for the throughput-trend predictor
 * (predictor 2) of the next warm solve: a reduced tick keeps the full
 * solver's trend current for its fallback (rom.c). */
void cm__flow_trend_push(cm_flow *f, real_t ph, real_t Q);

/* h(x) > 0 at every mesh column of every continuation stage (flow2d.c;
 * the shape rule of param_table.c).  nx and continuation_steps must
 * already be within their ranges. */
int cm__flow_channel_ok(const cm_flow_params *prm);

#endif /* CM_FLOW2D_INT_H */
