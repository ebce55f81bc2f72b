/*
 * flow2d.c - public API of the 2D quasi-steady channel flow solver:
 * parameters, the continuation of paper sec. 4, the bounded Newton
 * iteration, diagnostics and accessors (docs/flow2d.md).
 *
 * Newton: each iteration assembles the condensed consistent Jacobian at
 * the current iterate, solves with the banded LU and tries the step with
 * at most CM_FLOW_LS_TRIALS halvings (in a tick's solve, at most
 * CM_FLOW_TICK_HALVINGS over all its iterations); a trial is accepted when
 * ||r|| decreases by the factor (1 - 1e-4 alpha) or is already below the
 * tolerance.  The residual of an accepted trial is computed with the
 * Jacobian of the next iteration, so a plain Newton step costs one
 * assembly and one factorisation.  When no trial is accepted the last
 * iterate is kept and the iteration stops.
 */
#include <stddef.h>
#include <string.h>

#include "flow2d_int.h"
#include "lib_int.h"

#define DEG CM_R(0.017453292519943295769) /* pi / 180 */
#define ARMIJO CM_R(1e-4)
/* The halving budget of the init's solves: CM_FLOW_LS_TRIALS in each
 * iteration, none shared (init is not on the tick's clock). */
#define LS_UNCAPPED ((CM_FLOW_MAX_NEWTON + CM_FLOW_MAX_RESCUE) * CM_FLOW_LS_TRIALS)

static int is_finite(real_t x) { return x - x == CM_R(0.0); }

void cm_flow_default_params(cm_flow_params *prm)
{
    memset(prm, 0, sizeof(*prm));
    prm->theta = CM_R(65.0) * DEG; /* table 3 */
    prm->rheo.zeta_s = CM_TAN(CM_R(8.0) * DEG);
    prm->rheo.zeta_2 = CM_TAN(CM_R(75.0) * DEG);
    prm->rheo.I0 = CM_R(10.0);
    prm->rheo.kappa = CM_R(0.7);
    prm->rheo.eps = CM_R(1.0);
    prm->slip_base.zeta_w = CM_TAN(CM_R(25.0) * DEG);
    prm->slip_base.tau_omega = CM_R(1e-4);
    prm->slip_base.u_omega = CM_R(1e-1);
    prm->slip_top = prm->slip_base;
    prm->channel.L = CM_R(3.0); /* model-notes defaults */
    prm->channel.h_out = CM_R(0.1);
    prm->channel.tan_alpha = CM_R(0.0);
    prm->channel.tan_beta = CM_R(0.0);
    prm->p_step = CM_R(0.4);
    prm->nx = CM_FLOW_DEFAULT_NX;
    prm->ny = CM_FLOW_DEFAULT_NY;
    prm->grading = CM_FLOW_DEFAULT_GRADING;
    prm->wall_grading = CM_FLOW_DEFAULT_WALL_GRADING;
    prm->bubbles = CM_FLOW_DEFAULT_BUBBLES;
    prm->quad = CM_FLOW_DEFAULT_QUAD;
    prm->newton_iters = CM_FLOW_DEFAULT_NEWTON_ITERS;
    prm->rescue_iters = CM_FLOW_DEFAULT_RESCUE_ITERS;
    prm->tick_tol = CM_MODEL_DEFAULT_TICK_TOL;
    prm->predictor = CM_FLOW_DEFAULT_PREDICTOR;
    prm->continuation_steps = CM_FLOW_DEFAULT_CONT_STEPS;
    prm->continuation_iters = CM_FLOW_DEFAULT_CONT_ITERS;
    prm->tol = CM_FLOW_DEFAULT_TOL;
    prm->hook = NULL;
}

/* Continuation state G(t), eq. (33), from the parallel channel G_0
 * (h_out = 1, alpha = beta = 0, p_step = 0, Lambda = 1) at t = 0 to the
 * target at t = 1: tan alpha, tan beta, p_step and Lambda linear in t,
 * h_out geometric (h_out^t), so that every step changes the outlet gap by
 * the same ratio (docs/flow2d.md).  This is the shape part. */
static void stage_channel(const cm_flow_params *p, real_t t, cm_channel *g)
{
    g->L = p->channel.L;
    g->h_out = t >= CM_R(1.0) ? p->channel.h_out
                              : CM_EXP(t * CM_LOG(p->channel.h_out));
    g->tan_alpha = t * p->channel.tan_alpha;
    g->tan_beta = t * p->channel.tan_beta;
}

static real_t stage_t(int s, int S)
{
    return S > 0 ? (real_t)s / (real_t)S : CM_R(1.0);
}

/* The graded columns exist (h > 0 on [0, L]) at every continuation
 * stage: the shape rule of the parameter table (param_table.c). */
int cm__flow_channel_ok(const cm_flow_params *prm)
{
    const cm_channel *g = &prm->channel;
    if (!is_finite(g->L) || !(g->L > CM_R(0.0)) || !is_finite(g->h_out) ||
        !(g->h_out > CM_R(0.0)) || !is_finite(g->tan_alpha) ||
        !is_finite(g->tan_beta)) {
        return 0;
    }
    for (int s = 0; s <= prm->continuation_steps; s++) {
        cm_channel gs;
        real_t xc[CM_MAX_NX + 1];
        stage_channel(prm, stage_t(s, prm->continuation_steps), &gs);
        real_t eta[CM_MAX_NY + 1];
        if (cm_mesh_columns(&gs, prm->nx, prm->grading, xc) != CM_OK ||
            cm_mesh_rows(prm->ny, prm->wall_grading, eta) != CM_OK) {
            return 0;
        }
    }
    return 1;
}

/* The parameter table decides (param_table.c); nx, ny above the
 * capacity are CM_ERR_CAPACITY, every other refusal CM_ERR_ARG. */
int cm_flow_validate(const cm_flow_params *prm)
{
    int rc = cm_flow_check(prm);
    if (rc == CM_OK || rc == CM_ERR_ARG) {
        return rc;
    }
    int id = CM_ERR_PARAM_BASE - rc;
    int big = (id == CM_PAR_NX && prm->nx > CM_MAX_NX) ||
              (id == CM_PAR_NY && prm->ny > CM_MAX_NY);
    return big ? CM_ERR_CAPACITY : CM_ERR_ARG;
}

/* A continuation path, t in [0, 1].  shape = 1: the shape of
 * stage_channel at p_h = ph + lift (sec. 4).  shape = 0: the target shape,
 * p_h coming down from ph + lift to ph. */
typedef struct {
    real_t ph, lift;
    int shape;
} cont_path;

/* Move the mesh and the boundary data to stage t of path c (the state's
 * p_h enters the assembly through eq. 25a-b). */
static void set_stage(cm_flow *f, const cont_path *c, real_t t)
{
    const real_t ts = c->shape ? t : CM_R(1.0);
    cm_channel g;
    stage_channel(&f->prm, ts, &g);
    f->st.ph = c->ph + (c->shape ? CM_R(1.0) : CM_R(1.0) - t) * c->lift;
    f->mesh.p_step = ts * f->prm.p_step;
    f->mesh.Lambda = CM_R(1.0) - ts;
    (void)cm__mesh_build(&f->mesh, &g, &f->prm, f->w.res);
    /* cannot fail: cm_flow_validate built these columns (channel_ok) */
}

void cm__flow_copy_state(const cm_flow *f, const cm_flow_state *from,
                         cm_flow_state *to)
{
    const size_t nq = (size_t)f->mesh.ndof;
    const size_t nb = (size_t)f->mesh.nelem * (size_t)f->mesh.nb;
    to->ph = from->ph;
    memcpy(to->q, from->q, nq * sizeof(real_t));
    memcpy(to->qb, from->qb, nb * sizeof(real_t));
}

#if CM_FULL_ORDER /* the full-order Newton (CM_FULL_ORDER 0: not built) */
/* state = base + alpha * step (nodal step in w.dq, bubbles in w.dqb). */
static void take_step(cm_flow *f, real_t alpha)
{
    const cm_flow_state *b = &f->w.base;
    const int nq = f->mesh.ndof, nb = f->mesh.nelem * f->mesh.nb;
    for (int d = 0; d < nq; d++) {
        f->st.q[d] = b->q[d] + alpha * f->w.dq[d];
    }
    for (int d = 0; d < nb; d++) {
        f->st.qb[d] = b->qb[d] + alpha * f->w.dqb[d];
    }
}

/* The WCET probe (config.h) runs in a tick's solve only. */
static void probe_begin(cm_flow *f, int on)
{
#if CM_FLOW_WCET_PROBE
    f->w.probe = on;
#else
    (void)f;
    (void)on;
#endif
}

/* Armijo's test on trial t: ||r|| fell by the factor (1 - 1e-4 alpha),
 * or is already below the tolerance.  The WCET probe of the QEMU image
 * (config.h CM_FLOW_WCET_PROBE, docs/firmware.md) refuses the trials of a
 * tick's solve while its halvings last, up to the iteration's last trial,
 * so that it takes the longest path the budget allows. */
static int ls_accept(const cm_flow *f, real_t rt, real_t rn, real_t alpha,
                     real_t tolabs, int budget, int t)
{
#if CM_FLOW_WCET_PROBE
    if (f->w.probe) {
        return budget <= f->w.probe_reserve || t == CM_FLOW_LS_TRIALS - 1;
    }
#else
    (void)f;
    (void)budget;
    (void)t;
#endif
    return rt <= (CM_R(1.0) - ARMIJO * alpha) * rn || rt <= tolabs;
}

/* Line search on the Newton step: the accepted residual, or -1 when no
 * trial was accepted (the base state is then restored).  The full step
 * assembles the next Jacobian with its residual (it is accepted almost
 * always); halved trials assemble the residual only, and the accepted one
 * then its Jacobian, so a long search costs residuals, not Jacobians.
 * At most CM_FLOW_LS_TRIALS trials, and a halving only while *budget > 0
 * (the solve's halvings left, which it lowers). */
static real_t line_search(cm_flow *f, real_t rn, real_t tolabs, int last,
                          cm_flow_info *info, int *nonfinite, int *budget)
{
    real_t alpha = CM_R(1.0);
    *nonfinite = 1;
    cm__flow_copy_state(f, &f->st, &f->w.base);
    for (int t = 0; t < CM_FLOW_LS_TRIALS; t++) {
        take_step(f, alpha);
        real_t rt = cm__assemble(f, f->st.q, f->st.qb, !last && t == 0);
        if (is_finite(rt)) {
            *nonfinite = 0;
            if (ls_accept(f, rt, rn, alpha, tolabs, *budget, t)) {
                if (t > 0 && !last) {
                    (void)cm__assemble(f, f->st.q, f->st.qb, 1);
                }
                return rt;
            }
        }
        if (*budget <= 0) {
            break;
        }
        (*budget)--;
        info->halvings++;
        alpha *= CM_R(0.5);
    }
    cm__flow_copy_state(f, &f->w.base, &f->st);
    return CM_R(-1.0);
}

static void newton_begin(cm_flow_info *info, real_t rn, real_t r_scale)
{
    info->iters = 0;
    info->halvings = 0;
    info->residual0 = rn;
    info->residual = rn;
    info->r_scale = r_scale;
    for (int k = 0; k <= CM_FLOW_MAX_NEWTON + CM_FLOW_MAX_RESCUE; k++) {
        info->history[k] = CM_R(0.0);
    }
    info->history[0] = rn;
}

/* The bubble amplitudes beyond CM_FLOW_BUBBLE_MAX times the largest nodal
 * speed (config.h): element interiors loose from their nodes. */
static int bubbles_loose(const cm_flow *f)
{
    const cm_flow_mesh *m = &f->mesh;
    real_t un = CM_R(0.0), ub = CM_R(0.0);
    for (int k = 0; k < m->nnode; k++) {
        const real_t *q = f->st.q + (size_t)k * 3u;
        const real_t s = CM_FABS(q[0]) + CM_FABS(q[1]);
        un = s > un ? s : un;
    }
    for (int d = 0; d < m->nelem * m->nb; d++) {
        const real_t b = CM_FABS(f->st.qb[d]);
        ub = b > ub ? b : ub;
    }
    return ub > CM_FLOW_BUBBLE_MAX * un;
}

#endif /* CM_FULL_ORDER */

/* The smallest nodal pressure: the minimum of the bilinear p field. */
static real_t p_nodal_min(const cm_flow *f)
{
    real_t pmin = f->st.q[2];
    for (int k = 1; k < f->mesh.nnode; k++) {
        pmin = f->st.q[3 * k + 2] < pmin ? f->st.q[3 * k + 2] : pmin;
    }
    return pmin;
}

/* The smallest nodal pressure away from the stagnating top corners of
 * sloped ends (cm_singular_corner): the tension verdict's field.  Every
 * mesh has nodes outside the corner discs (the base row), so the
 * minimum is a node's value. */
static real_t p_far_min(const cm_flow *f)
{
    real_t pmin = CM_R(0.0);
    int any = 0;
    for (int k = 0; k < f->mesh.nnode; k++) {
        const real_t p = f->st.q[3 * k + 2];
        if (!f->mesh.corner[k] && (!any || p < pmin)) {
            pmin = p;
            any = 1;
        }
    }
    return pmin;
}

#if CM_FULL_ORDER
static void newton_end(cm_flow *f, cm_flow_info *info, real_t rn,
                       int diverged)
{
    const real_t tolabs = f->prm.tol * f->mesh.r_scale;
    info->residual = rn;
    info->reduction = info->residual0 > CM_R(0.0) ? rn / info->residual0
                                                  : CM_R(0.0);
    if (diverged || !is_finite(rn) || rn > CM_FLOW_BLOWUP * f->mesh.r_scale ||
        bubbles_loose(f)) {
        info->status = CM_FLOW_DIVERGED;
    } else {
        info->status = rn <= tolabs ? CM_FLOW_CONVERGED : CM_FLOW_MAX_ITERS;
    }
    /* tension: the sqrt(p) clamp was used at a quadrature point, or the
     * pressure field is below the floor somewhere (at a node: p is
     * bilinear), which a quadrature rule alone can miss */
    info->clamp_active = f->w.clamp || p_nodal_min(f) < CM_P_FLOOR;
}

/* WCET probe (config.h): the halvings iteration `it` leaves to the later
 * iterations whose accepted halved step assembles a Jacobian (those not
 * last), so that the probe's tick does the most work the budget allows:
 * every halving and a Jacobian for each such iteration. */
static void probe_reserve(cm_flow *f, int it, int iters, int rescue)
{
#if CM_FLOW_WCET_PROBE
    int n = 0;
    for (int k = it + 1; k < iters + rescue; k++) {
        n += k != iters;
    }
    f->w.probe_reserve = n;
#else
    (void)f;
    (void)it;
    (void)iters;
    (void)rescue;
#endif
}

/* iters Newton iterations from f->st (bounded work, see file comment),
 * then up to `rescue` more while ||r|| > tick_tol r_scale, with at most
 * `halvings` step halvings in all.  The last
 * scheduled step assembles its residual only (most ticks stop there), so
 * the first rescue assembles the Jacobian there; a rescue that may be
 * followed by another assembles the next Jacobian in its line search, as
 * the scheduled steps do, and the last possible one its residual only.
 * A singular Jacobian or a step whose every trial is non-finite ends the
 * iteration as diverged, with the last finite iterate kept. */
static void newton(cm_flow *f, int iters, int rescue, int halvings,
                   cm_flow_info *info)
{
    const real_t tolabs = f->prm.tol * f->mesh.r_scale;
    const real_t tickabs = f->prm.tick_tol * f->mesh.r_scale;
    real_t rn = cm__assemble(f, f->st.q, f->st.qb, 1);
    int diverged = !is_finite(rn);
    int budget = halvings;
    newton_begin(info, rn, f->mesh.r_scale);
    for (int it = 1; it <= iters + rescue && !diverged; it++) {
        if (it > iters) {
            if (rn <= tickabs) {
                break;
            }
            if (it == iters + 1) {
                (void)cm__assemble(f, f->st.q, f->st.qb, 1); /* Jacobian */
            }
        }
        if (cm__solve_step(f) != CM_OK) {
            diverged = 1;
            break;
        }
        int nonfinite;
        const int last = it == iters || it == iters + rescue;
        probe_reserve(f, it, iters, rescue);
        real_t rt = line_search(f, rn, tolabs, last, info, &nonfinite,
                                &budget);
        if (rt < CM_R(0.0)) {
            diverged = nonfinite;
            (void)cm__assemble(f, f->st.q, f->st.qb, 0); /* clamp flag */
            break;
        }
        rn = rt;
        info->iters = it;
        info->history[it] = rn;
    }
    newton_end(f, info, rn, diverged);
}

#endif /* CM_FULL_ORDER */

int cm__flow_bubble_count(int bubbles)
{
    return bubbles == 2 ? 3 : 2 * bubbles;
}

static void set_sizes(cm_flow *f)
{
    cm_flow_mesh *m = &f->mesh;
    m->nx = f->prm.nx;
    m->ny = f->prm.ny;
    m->nb = cm__flow_bubble_count(f->prm.bubbles);
    m->nnode = (m->nx + 1) * (m->ny + 1);
    m->nelem = m->nx * m->ny;
    m->ndof = 3 * m->nnode;
    m->kl = CM_FLOW_KL(m->ny);
    m->ku = m->kl;
    m->ldab = 2 * m->kl + m->ku + 1;
}

static int set_lambda(cm_flow *f, const real_t *lambda)
{
    const int n = f->mesh.nnode;
    for (int k = 0; k < n; k++) {
        real_t l = lambda != NULL ? lambda[k] : f->prm.channel.h_out;
        if (!is_finite(l) || !(l > CM_R(0.0))) {
            return CM_ERR_ARG;
        }
    }
    for (int k = 0; k < n; k++) {
        f->lambda[k] = lambda != NULL ? lambda[k] : f->prm.channel.h_out;
    }
    return CM_OK;
}

/* u = v = 0 and the hydrostatic p = p_h + cos th (1 - y) of the parallel
 * channel (eq. 25a), bubbles 0. */
static void initial_state(cm_flow *f, real_t ph)
{
    const cm_flow_mesh *m = &f->mesh;
    f->st.ph = ph;
    for (int k = 0; k < m->nnode; k++) {
        real_t *q = f->st.q + (size_t)k * 3u;
        q[0] = CM_R(0.0);
        q[1] = CM_R(0.0);
        q[2] = ph + CM_COS(f->prm.theta) * (CM_R(1.0) - m->y[k]);
    }
    for (int d = 0; d < m->nelem * m->nb; d++) {
        f->st.qb[d] = CM_R(0.0);
    }
}

#if CM_FULL_ORDER /* the continuation of sec. 4 */
/* A continuation stage is accepted when its Newton run ends finite with
 * ||r|| <= CM_FLOW_STAGE_TOL r_scale: well inside the basin of the next
 * stage, whatever the final tolerance; or, above it, at a round-off floor
 * up to CM_FLOW_STAGE_FLOOR r_scale that the run reached by cutting its
 * start residual CM_FLOW_STAGE_DROP-fold (float only, config.h). */
static int stage_ok(const cm_flow *f, const cm_flow_info *inf)
{
    const real_t r = inf->residual, rs = f->mesh.r_scale;
    return inf->status != CM_FLOW_DIVERGED &&
           (r <= CM_FLOW_STAGE_TOL * rs ||
            (r <= CM_FLOW_STAGE_FLOOR * rs &&
             r <= CM_FLOW_STAGE_DROP * inf->residual0));
}

/* The first stage of a shape path, from rest: the parallel channel may
 * slide fast, so up to CM_FLOW_CONT_ATTEMPTS runs of Newton settle it. */
static int settle_start(cm_flow *f, const cont_path *c, cm_flow_info *inf)
{
    set_stage(f, c, f->prm.continuation_steps > 0 ? CM_R(0.0) : CM_R(1.0));
    initial_state(f, f->st.ph);
    newton(f, f->prm.continuation_iters, 0, LS_UNCAPPED, inf);
    for (int r = 1; r < CM_FLOW_CONT_ATTEMPTS && !stage_ok(f, inf) &&
                    inf->status != CM_FLOW_DIVERGED;
         r++) {
        newton(f, f->prm.continuation_iters, 0, LS_UNCAPPED, inf);
    }
    f->cont_stages++;
    return stage_ok(f, inf);
}

/* Adaptive continuation along path c from an accepted state at t = 0 to
 * t = 1: the step starts at 1/S, halves when a stage is rejected (state
 * and mesh go back to the last accepted stage) and doubles, up to 1/S,
 * after two accepted stages in a row.  At most CM_FLOW_CONT_ATTEMPTS
 * (S + 1) stage solves: bounded.  t: the start; returns the t reached. */
static real_t follow(cm_flow *f, const cont_path *c, real_t t,
                     cm_flow_info *inf)
{
    const int S = f->prm.continuation_steps;
    const real_t dmax = S > 0 ? CM_R(1.0) / (real_t)S : CM_R(1.0);
    const int budget = CM_FLOW_CONT_ATTEMPTS * (S + 1);
    real_t d = dmax;
    int streak = 0;
    for (int a = 1; a < budget && t < CM_R(1.0); a++) {
        real_t tn = t + d > CM_R(1.0) - CM_R(1e-6) * dmax ? CM_R(1.0) : t + d;
        cm__flow_copy_state(f, &f->st, &f->w.saved);
        set_stage(f, c, tn);
        newton(f, f->prm.continuation_iters, 0, LS_UNCAPPED, inf);
        f->cont_stages++;
        if (stage_ok(f, inf)) {
            t = tn;
            streak++;
            d = streak >= 2 && d < dmax ? CM_R(2.0) * d : d;
            d = d > dmax ? dmax : d;
            streak = streak >= 2 ? 0 : streak;
        } else {
            cm__flow_copy_state(f, &f->w.saved, &f->st);
            set_stage(f, c, t);
            d *= CM_R(0.5);
            streak = 0;
        }
    }
    return t;
}

/* Down in p_h from ph + lift to ph on the target shape.  A path that
 * stalls while the mean speed grows CM_FLOW_RUNAWAY-fold or more is a
 * flow that speeds up without bound as p_h falls: no steady flow at ph
 * (CM_ERR_NO_STEADY_FLOW, the p_h reached in f->ph_reached). */
static int lower_ph(cm_flow *f, real_t ph, real_t lift, cm_flow_info *inf)
{
    const cont_path down = {ph, lift, 0};
    cm_flow_diagnostics(f, inf);
    const real_t u0 = inf->mean_speed;
    real_t t = follow(f, &down, CM_R(0.0), inf);
    f->ph_reached = f->st.ph;
    if (t >= CM_R(1.0)) {
        return CM_OK;
    }
    cm_flow_diagnostics(f, inf);
    const int runaway =
        u0 > CM_R(0.0) && inf->mean_speed >= CM_FLOW_RUNAWAY * u0;
    return runaway ? CM_ERR_NO_STEADY_FLOW : CM_ERR_NO_CONVERGENCE;
}

/* Reach the target shape at p_h = ph.  The paths are tried in turn, each
 * from rest, with p_h held CM_FLOW_PH_LIFTS[k] above ph while the shape
 * forms and then lowered to ph: at a low p_h the parallel start can slide
 * without bound (the wall friction zeta_w p, eq. 5, cannot hold it) where
 * the tapered target has a steady flow (docs/flow2d.md). */
static int reach_target(cm_flow *f, real_t ph, cm_flow_info *inf)
{
    static const real_t lifts[] = CM_FLOW_PH_LIFTS;
    const int n = (int)(sizeof(lifts) / sizeof(lifts[0]));
    f->cont_stages = 0;
    f->ph_reached = ph;
    /* S = 0: the settled start is already the target stage */
    const real_t t0 = f->prm.continuation_steps > 0 ? CM_R(0.0) : CM_R(1.0);
    for (int k = 0; k < n; k++) {
        const cont_path up = {ph, lifts[k], 1};
        f->cont_lift = lifts[k];
        if (!settle_start(f, &up, inf) ||
            follow(f, &up, t0, inf) < CM_R(1.0)) {
            continue;
        }
        return lifts[k] > CM_R(0.0) ? lower_ph(f, ph, lifts[k], inf) : CM_OK;
    }
    return CM_ERR_NO_CONVERGENCE;
}

#endif /* CM_FULL_ORDER */

/* A good solution at ph with throughput Q joins the trend (predictor 2). */
static void trend_push(cm_flow *f, real_t ph, real_t Q)
{
    f->trend_ph[0] = f->trend_ph[1];
    f->trend_Q[0] = f->trend_Q[1];
    f->trend_ph[1] = ph;
    f->trend_Q[1] = Q;
    f->trend_n = f->trend_n < 2 ? f->trend_n + 1 : 2;
}

void cm__flow_trend_push(cm_flow *f, real_t ph, real_t Q)
{
    trend_push(f, ph, Q);
}

/* The common start of both inits: validate, size the mesh, set lambda. */
static int flow_begin(cm_flow *f, const cm_flow_params *prm, real_t ph,
                      const real_t *lambda)
{
    if (f == NULL || !is_finite(ph)) {
        return CM_ERR_ARG;
    }
    int rc = cm_flow_validate(prm);
    if (rc != CM_OK) {
        return rc;
    }
    f->ready = 0;
    f->prm = *prm;
    set_sizes(f);
    f->have_prev = 0;
    f->have_resume = 0;
    f->held = 0;
    f->trend_n = 0;
    f->cont_stages = 0;
    f->ph_reached = ph;
    f->cont_lift = CM_R(0.0);
    return set_lambda(f, lambda) != CM_OK ? CM_ERR_ARG : CM_OK;
}

int cm__flow_setup(cm_flow *f, const cm_flow_params *prm, real_t ph,
                   const real_t *lambda)
{
    const cont_path target = {ph, CM_R(0.0), 0};
    const int rc = flow_begin(f, prm, ph, lambda);
    if (rc != CM_OK) {
        return rc;
    }
    initial_state(f, ph);
    set_stage(f, &target, CM_R(1.0));
    f->ready = 1;
    return CM_OK;
}

#if CM_FULL_ORDER
int (cm_flow_init)(cm_flow *f, const cm_flow_params *prm, real_t ph,
                   const real_t *lambda, cm_flow_info *info)
{
    cm_flow_info local;
    memset(&local, 0, sizeof(local));
    int rc = flow_begin(f, prm, ph, lambda);
    if (rc != CM_OK) {
        return rc;
    }
    cm_flow_info *inf = info != NULL ? info : &local;
    /* sec. 4: adaptive stages from the parallel channel, each
     * continuation_iters iterations, then newton_iters at the target */
    rc = reach_target(f, ph, inf);
    if (rc != CM_OK) {
        inf->status = CM_FLOW_DIVERGED;
        return rc;
    }
    newton(f, prm->newton_iters, 0, LS_UNCAPPED, inf);
    cm_flow_diagnostics(f, inf);
    if (inf->status == CM_FLOW_DIVERGED ||
        !(inf->residual <= CM_FLOW_HOLD_TOL * f->mesh.r_scale)) {
        return CM_ERR_NO_CONVERGENCE;
    }
    trend_push(f, ph, inf->Q_out);
    f->ready = 1;
    return CM_OK;
}

/* The predictors' step ratio s = (ph - p_k)/(p_k - p_k-1), clipped to
 * [-1, 1]: never beyond one step of the last two solutions. */
static real_t step_ratio(real_t ph, real_t pk, real_t pk1)
{
    return cm__clip((ph - pk) / (pk - pk1), CM_R(-1.0), CM_R(1.0));
}

/* Start of a warm solve at p_h = ph: the last solution, or with the
 * predictor the secant through the last two solutions in p_h,
 * q = q_k + s (q_k - q_k-1), s = (ph - p_k)/(p_k - p_k-1) clipped to
 * [-1, 1], which is exact when the state depends on p_h alone (lambda
 * frozen) and linearly, and never extrapolates further than one step. */
static void predict(cm_flow *f, real_t ph)
{
    const cm_flow_state *a = &f->prev, *b = &f->st;
    const real_t dp = b->ph - a->ph;
    if (f->prm.predictor != 1 || !f->have_prev || f->held ||
        dp == CM_R(0.0)) {
        return;
    }
    const real_t s = step_ratio(ph, b->ph, a->ph);
    const int nq = f->mesh.ndof, nb = f->mesh.nelem * f->mesh.nb;
    for (int d = 0; d < nq; d++) {
        f->st.q[d] += s * (b->q[d] - a->q[d]);
    }
    for (int d = 0; d < nb; d++) {
        f->st.qb[d] += s * (b->qb[d] - a->qb[d]);
    }
}

/* The pressure shift of the trend: ph - p_k, the zeroth-order response
 * of eq. 25a, b, but lowering the smallest nodal pressure by at most half
 * of it, so that the start never leaves the model (p >= 0) by the shift
 * alone; none when some nodal pressure is already <= 0. */
static real_t trend_shift(const cm_flow *f, real_t ph)
{
    const real_t dp = ph - f->st.ph;
    if (dp >= CM_R(0.0)) {
        return dp;
    }
    real_t pmin = f->st.q[2];
    for (int k = 1; k < f->mesh.nnode; k++) {
        const real_t p = f->st.q[(size_t)k * 3u + 2u];
        pmin = p < pmin ? p : pmin;
    }
    const real_t lim = CM_R(-0.5) * pmin;
    return pmin <= CM_R(0.0) ? CM_R(0.0) : (dp > lim ? dp : lim);
}

/* Predictor 2, the throughput trend: the last solution with its
 * velocities and bubbles scaled by c = (Q_k / Q_k-1)^s and its nodal
 * pressures shifted by trend_shift, s = (ph - p_k)/(p_k - p_k-1) clipped
 * to [-1, 1] as in the secant.  Near a barely compressed outlet Q_out
 * changes by a factor per sample rather than by a step, and the shape of
 * the flow much less than its size.  Skipped without two good solutions
 * with Q_out > 0 at different p_h, and after a held tick. */
static void predict_trend(cm_flow *f, real_t ph)
{
    const real_t *P = f->trend_ph, *Q = f->trend_Q;
    if (f->trend_n < 2 || f->held || P[1] == P[0] || !(Q[0] > CM_R(0.0)) ||
        !(Q[1] > CM_R(0.0))) {
        return;
    }
    const real_t s = step_ratio(ph, P[1], P[0]);
    const real_t c = CM_EXP(s * CM_LOG(Q[1] / Q[0]));
    const real_t dp = trend_shift(f, ph);
    for (int k = 0; k < f->mesh.nnode; k++) {
        real_t *q = f->st.q + (size_t)k * 3u;
        q[0] *= c;
        q[1] *= c;
        q[2] += dp;
    }
    for (int d = 0; d < f->mesh.nelem * f->mesh.nb; d++) {
        f->st.qb[d] *= c;
    }
}

/* Where a warm solve starts: the iterate a held solve left, when it was
 * aimed at a p_h nearer this one than the last good state's (its Newton
 * run goes on from there; a one-tick spike is not followed), else the
 * last solution with the predictor. */
static void solve_start(cm_flow *f, real_t ph)
{
    const real_t dr = CM_FABS(ph - f->resume.ph), dg = CM_FABS(ph - f->st.ph);
    if (f->have_resume && dr <= dg) {
        cm__flow_copy_state(f, &f->resume, &f->st);
    } else if (f->prm.predictor == 2) {
        predict_trend(f, ph);
    } else {
        predict(f, ph);
    }
    f->st.ph = ph;
}

/* After a held solve: keep its last iterate to resume from when it is
 * finite and the run made progress (an accepted step that lowered the
 * residual), else start over from the last good state next time. */
static void keep_resume(cm_flow *f, const cm_flow_info *inf)
{
    f->have_resume = inf->status != CM_FLOW_DIVERGED && inf->iters > 0 &&
                     inf->residual < inf->residual0;
    if (f->have_resume) {
        cm__flow_copy_state(f, &f->st, &f->resume);
    }
}

int cm_flow_solve(cm_flow *f, real_t ph, cm_flow_info *info)
{
    cm_flow_info local;
    memset(&local, 0, sizeof(local));
    if (f == NULL || !f->ready || !is_finite(ph)) {
        return CM_ERR_ARG;
    }
    cm_flow_info *inf = info != NULL ? info : &local;
    cm__flow_copy_state(f, &f->st, &f->w.saved);
    solve_start(f, ph);
    probe_begin(f, 1);
    newton(f, f->prm.newton_iters, f->prm.rescue_iters,
           CM_FLOW_TICK_HALVINGS, inf);
    probe_begin(f, 0);
    /* a state in tension (outside the model) is published only when it
     * is within tick_tol: unconverged there, it can carry any speed */
    const real_t hold = inf->clamp_active ? f->prm.tick_tol : CM_FLOW_HOLD_TOL;
    inf->held = inf->status == CM_FLOW_DIVERGED ||
                !(inf->residual <= hold * f->mesh.r_scale);
    f->held = inf->held; /* the next start is then the plain last state */
    if (inf->held) {
        /* no defensible state: keep the last good one (issue: honest
         * failure); the status says so.  The next tick resumes the
         * iteration, so that a run of held ticks still converges. */
        keep_resume(f, inf);
        cm__flow_copy_state(f, &f->w.saved, &f->st);
        inf->status = CM_FLOW_DIVERGED;
    } else {
        f->have_resume = 0;
        if (f->prm.predictor == 1) {
            cm__flow_copy_state(f, &f->w.saved, &f->prev); /* only the secant */
            f->have_prev = 1;
        }
    }
    cm_flow_diagnostics(f, inf);
    if (!inf->held) {
        trend_push(f, ph, inf->Q_out);
    }
    return CM_OK;
}
#else /* the loaded-model build: no full-order solve */
int (cm_flow_init)(cm_flow *f, const cm_flow_params *prm, real_t ph,
                   const real_t *lambda, cm_flow_info *info)
{
    (void)f, (void)prm, (void)ph, (void)lambda, (void)info;
    return CM_ERR_ROM_ONLY;
}

int cm_flow_solve(cm_flow *f, real_t ph, cm_flow_info *info)
{
    (void)f, (void)ph;
    if (info != NULL) { /* no solve: a held one, should a caller read it */
        memset(info, 0, sizeof *info);
        info->held = 1;
        info->status = CM_FLOW_DIVERGED;
    }
    return CM_ERR_ROM_ONLY;
}
#endif /* CM_FULL_ORDER */

int cm_flow_set_lambda(cm_flow *f, const real_t *lambda, int n)
{
    if (f == NULL || lambda == NULL || !f->ready || n != f->mesh.nnode) {
        return CM_ERR_ARG;
    }
    return set_lambda(f, lambda);
}

void cm_flow_diagnostics(const cm_flow *f, cm_flow_info *info)
{
    const cm_flow_mesh *m = &f->mesh;
    real_t acc[CM__D_COUNT];
    cm__ctx c;
    cm__ctx_make(f, &c);
    for (int k = 0; k < CM__D_COUNT; k++) {
        acc[k] = CM_R(0.0);
    }
    for (int i = 0; i < m->nx; i++) {
        for (int j = 0; j < m->ny; j++) {
            cm__elem e;
            cm__elem_gather(f, f->st.q, f->st.qb, i, j, &e);
            cm__elem_diag(&c, &e, acc);
        }
    }
    const real_t pmin = p_nodal_min(f);
    info->area = acc[CM__D_AREA];
    info->mean_speed = acc[CM__D_SPEED] / acc[CM__D_AREA];
    /* varsigma(|u|) = (int (|u| - M)^2)^(1/2), unnormalised (sec. 5) */
    real_t var = acc[CM__D_SPEED2] -
                 acc[CM__D_SPEED] * acc[CM__D_SPEED] / acc[CM__D_AREA];
    info->speed_consistency = CM_SQRT(var > CM_R(0.0) ? var : CM_R(0.0));
    info->slip_base = acc[CM__D_SLIP_BASE] / acc[CM__D_LEN_BASE];
    info->slip_top = acc[CM__D_SLIP_TOP] / acc[CM__D_LEN_TOP];
    info->p_mean = acc[CM__D_P] / acc[CM__D_AREA];
    info->p_min = pmin;
    info->p_min_far = p_far_min(f);
    info->tension = info->p_min_far < CM_P_FLOOR; /* docs/model.md */
    info->Q_out = acc[CM__D_QOUT];
    info->Q_in = acc[CM__D_QIN];
    info->Q_wall_exact = acc[CM__D_QW_EXACT];
    info->Q_wall_edge = acc[CM__D_QW_EDGE];
    /* discrete mass balance Q_in = Q_out + Q_wall (docs/flow2d.md) */
    info->Q_wall = acc[CM__D_QW_EDGE] - acc[CM__D_QW_EXACT];
    info->outlet_mean_speed = acc[CM__D_QOUT] / m->geo.h_out;
}

int cm_flow_node_count(const cm_flow *f) { return f->mesh.nnode; }

void cm_flow_node(const cm_flow *f, int k, real_t *x, real_t *y, real_t *u,
                  real_t *v, real_t *p)
{
    if (k < 0 || k >= f->mesh.nnode) {
        return;
    }
    const real_t *q = f->st.q + (size_t)k * 3u;
    if (x != NULL) {
        *x = f->mesh.x[k];
    }
    if (y != NULL) {
        *y = f->mesh.y[k];
    }
    if (u != NULL) {
        *u = q[0];
    }
    if (v != NULL) {
        *v = q[1];
    }
    if (p != NULL) {
        *p = q[2];
    }
}

int cm_flow_eval_ref(const cm_flow *f, int i, int j, real_t xi, real_t eta,
                     real_t out[5])
{
    const cm_flow_mesh *m = &f->mesh;
    if (i < 0 || i >= m->nx || j < 0 || j >= m->ny || !(xi >= CM_R(-1.0)) ||
        !(xi <= CM_R(1.0)) || !(eta >= CM_R(-1.0)) || !(eta <= CM_R(1.0))) {
        return CM_ERR_ARG;
    }
    cm__ctx c;
    cm__elem e;
    cm__ctx_make(f, &c);
    cm__elem_gather(f, f->st.q, f->st.qb, i, j, &e);
    cm__elem_point(&c, &e, xi, eta, out);
    return CM_OK;
}

int cm_flow_eval(const cm_flow *f, real_t x, real_t y, real_t out[5])
{
    const cm_flow_mesh *m = &f->mesh;
    if (!is_finite(x) || !is_finite(y)) {
        return CM_ERR_ARG;
    }
    /* columns are vertical: xi is linear in x inside column i */
    int i = cm_interval_of(m->xc, m->nx, x);
    real_t sx = (x - m->xc[i]) / (m->xc[i + 1] - m->xc[i]);
    real_t xi = CM_R(2.0) * cm__clip(sx, CM_R(0.0), CM_R(1.0)) - CM_R(1.0);
    /* at fixed xi, y is linear in eta between rows eta_j h_lin and
     * eta_{j+1} h_lin */
    real_t h0 = m->y[CM_FLOW_NODE(m->ny, i, m->ny)];
    real_t h1 = m->y[CM_FLOW_NODE(m->ny, i + 1, m->ny)];
    real_t hl = CM_R(0.5) * ((CM_R(1.0) - xi) * h0 + (CM_R(1.0) + xi) * h1);
    real_t sy = cm__clip(y / hl, CM_R(0.0), CM_R(1.0));
    int j = cm_interval_of(m->eta, m->ny, sy);
    real_t ty = (sy - m->eta[j]) / (m->eta[j + 1] - m->eta[j]);
    real_t eta = CM_R(2.0) * ty - CM_R(1.0);
    return cm_flow_eval_ref(f, i, j, cm__clip(xi, CM_R(-1.0), CM_R(1.0)),
                            cm__clip(eta, CM_R(-1.0), CM_R(1.0)), out);
}
