/*
 * model.c - the soft sensor's tick: init once, step once per sample.
 *
 * Data flows one way (paper fig. 15): sample p_h -> flow Newton, warm
 * started (cm_flow_solve: assemble -> factor -> solve) -> lambda update
 * (cm_size_step, eq. 26) -> outputs (section 5 functionals).
 */
#include "lib_int.h"
#include "rom_int.h"

#include <stddef.h>
#include <string.h>

void cm_model_default_params(cm_model_params *prm)
{
    memset(prm, 0, sizeof *prm);
    cm_flow_default_params(&prm->flow);
    prm->crush.delta = CM_R(4.5); /* table 3 */
    prm->crush.T_c = CM_R(7.0);
    prm->crush.upsilon = CM_R(10.0);
    prm->crush.psi = CM_R(0.630957344480193); /* 10^-0.2 */
    prm->crush.x_crush = CM_R(2.0);           /* docs/model.md */
    prm->crush.c = CM_R(0.0278);
    prm->crush.E_e = CM_R(1e5);
    prm->crush.s_c = CM_R(1e-4);
    prm->crush.lambda_in = prm->flow.channel.h_out;
    prm->dt = CM_R(0.05);
    prm->avg_from = CM_R(59.0);
    prm->avg_to = CM_R(75.0);
    prm->cfl_max = CM_R(1.0);
    prm->ref_points = 1;
    prm->consistency = 1;
    prm->feed.K = 0;              /* one size, lambda_in (docs/grading.md) */
    prm->breakage = CM_BREAKAGE_PAPER;
    prm->t10 = CM_R(0.2);         /* docs/grading.md "Breakage" */
}

/* Every parameter against the table (param_table.c), then the sample. */
static int validate(const cm_model_params *prm, real_t ph0, real_t ph_hi)
{
    int rc = cm_model_check(prm);
    if (rc == CM_OK && !(cm_param_in_range(CM_PAR_PH0, ph0) && ph0 < ph_hi)) {
        rc = CM_ERR_PARAM_BASE - CM_PAR_PH0;
    }
    return rc;
}

/* ---------------------------------------------------------------------- */
/* Section 5 functionals                                                  */
/* ---------------------------------------------------------------------- */
/* u.n = -u at the outlet x = 0 (n = (-1, 0)), clipped at 0. */
static real_t outflow(real_t u) { return u < CM_R(0.0) ? -u : CM_R(0.0); }

/* Outlet line x = 0: M(lambda), varsigma(lambda) and the flux-weighted
 * size int lambda w / int w with w = max(u.n, 0), the outflow (docs/
 * model.md): w >= 0 makes it a convex combination of the outlet sizes, so
 * it stays within their bounds.  Exact for the piecewise linear traces. */
void cm__outlet_stats(const cm_flow *f, cm_outputs *o, int want_sd)
{
    const int ny = f->mesh.ny;
    const real_t hout = f->mesh.y[CM_FLOW_NODE(ny, 0, ny)];
    real_t il = 0, iw = 0, ilw = 0, var = 0;
    real_t lo = f->lambda[CM_FLOW_NODE(ny, 0, 0)], hi = lo;
    for (int j = 0; j < ny; j++) {
        int k0 = CM_FLOW_NODE(ny, 0, j), k1 = k0 + 1;
        real_t dy = f->mesh.y[k1] - f->mesh.y[k0];
        real_t a = f->lambda[k0], b = f->lambda[k1];
        lo = b < lo ? b : lo;
        hi = b > hi ? b : hi;
        /* the outflow u.n > 0 only: material that leaves (a backflow
         * would make the weights signed and the mean unbounded) */
        real_t c = outflow(f->st.q[(size_t)3 * (size_t)k0]);
        real_t d = outflow(f->st.q[(size_t)3 * (size_t)k1]);
        il += dy * (a + b) / CM_R(2.0);
        iw += dy * (c + d) / CM_R(2.0);
        ilw += dy * (CM_R(2.0) * a * c + a * d + b * c + CM_R(2.0) * b * d) /
               CM_R(6.0);
    }
    /* both means are convex combinations of the outlet's nodal sizes:
     * held within their range, which rounding alone can leave */
    o->lambda_out = cm__clip(il / hout, lo, hi);
    for (int j = 0; want_sd && j < ny; j++) {
        int k0 = CM_FLOW_NODE(ny, 0, j);
        real_t dy = f->mesh.y[k0 + 1] - f->mesh.y[k0];
        real_t a = f->lambda[k0] - o->lambda_out;
        real_t b = f->lambda[k0 + 1] - o->lambda_out;
        var += dy * (a * a + a * b + b * b) / CM_R(3.0);
    }
    o->lambda_out_consistency = CM_SQRT(var);
    o->lambda_out_flux = iw > CM_R(0.0) ? cm__clip(ilw / iw, lo, hi)
                                        : o->lambda_out;
}

static void ref_points(const cm_model *m, cm_outputs *o)
{
    const cm_channel *g = &m->prm.flow.channel;
    real_t val[5];
    for (int i = 0; i < CM_REF_POINTS; i++) {
        real_t x = g->L * (real_t)i / CM_R(6.0);
        real_t y = CM_R(0.5) * cm_h(g, x); /* figure 16 */
        (void)cm_flow_eval(&m->flow, x, y, val);
        o->p_ref[i] = val[4];
        o->lambda_ref[i] = cm_size_eval(&m->grid, m->flow.lambda, x, y);
    }
}

static void flow_outputs(const cm_model *m, const cm_flow_info *info,
                         cm_outputs *o)
{
    o->flow_status = info->status;
    o->newton_iters = info->iters;
    o->residual = info->residual;
    o->Q_out = info->Q_out;
    o->Q_in = info->Q_in;
    o->Q_wall = info->Q_wall;
    o->outlet_mean_speed = info->outlet_mean_speed;
    o->mean_speed = info->mean_speed; /* one quadrature: flow2d diagnostics */
    o->speed_consistency = m->prm.consistency ? info->speed_consistency
                                              : CM_R(0.0);
    o->slip_base = info->slip_base;
    o->slip_top = info->slip_top;
}

/* Running time means M_2 over [avg_from, avg_to] (rectangle rule). */
static void m2_update(cm_model *m, cm_outputs *o)
{
    const real_t v[10] = {o->Q_out, o->mean_speed, o->speed_consistency,
                          o->lambda_out, o->lambda_out_consistency,
                          o->lambda_out_flux, o->P10, o->P50, o->P80,
                          o->reduction_ratio};
    real_t *dst[10] = {&o->m2_Q_out, &o->m2_mean_speed,
                       &o->m2_speed_consistency, &o->m2_lambda_out,
                       &o->m2_lambda_out_consistency, &o->m2_lambda_out_flux,
                       &o->m2_P10, &o->m2_P50, &o->m2_P80,
                       &o->m2_reduction_ratio};
    real_t eps_t = CM_R(1e-3) * m->prm.dt;
    if (o->t >= m->prm.avg_from - eps_t && o->t <= m->prm.avg_to + eps_t) {
        o->m2_count++;
        for (int k = 0; k < 10; k++) {
            m->m2_sum[k] += v[k];
        }
    }
    for (int k = 0; k < 10; k++) {
        *dst[k] = o->m2_count > 0 ? m->m2_sum[k] / (real_t)o->m2_count
                                  : CM_R(0.0);
    }
}

/* The model never emits NaN: a non-finite output keeps its previous value
 * (0 if that is not finite either) and the tick is marked degraded. */
static void fix_value(real_t *v, real_t old, int *bad)
{
    if (!isfinite(*v)) {
        *v = isfinite(old) ? old : CM_R(0.0);
        *bad = 1;
    }
}

static void sanitize(const cm_outputs *prev, cm_outputs *o)
{
    int bad = 0;
    fix_value(&o->residual, prev->residual, &bad);
    fix_value(&o->Q_out, prev->Q_out, &bad);
    fix_value(&o->Q_in, prev->Q_in, &bad);
    fix_value(&o->Q_wall, prev->Q_wall, &bad);
    fix_value(&o->mean_speed, prev->mean_speed, &bad);
    fix_value(&o->speed_consistency, prev->speed_consistency, &bad);
    fix_value(&o->outlet_mean_speed, prev->outlet_mean_speed, &bad);
    fix_value(&o->lambda_out, prev->lambda_out, &bad);
    fix_value(&o->lambda_out_consistency, prev->lambda_out_consistency, &bad);
    fix_value(&o->lambda_out_flux, prev->lambda_out_flux, &bad);
    fix_value(&o->slip_base, prev->slip_base, &bad);
    fix_value(&o->slip_top, prev->slip_top, &bad);
    for (int i = 0; i < CM_REF_POINTS; i++) {
        fix_value(&o->p_ref[i], prev->p_ref[i], &bad);
        fix_value(&o->lambda_ref[i], prev->lambda_ref[i], &bad);
    }
    for (int i = 0; i < CM_GRADING_NSIEVE; i++) {
        fix_value(&o->passing_pct[i], prev->passing_pct[i], &bad);
    }
    fix_value(&o->P10, prev->P10, &bad);
    fix_value(&o->P50, prev->P50, &bad);
    fix_value(&o->P80, prev->P80, &bad);
    fix_value(&o->reduction_ratio, prev->reduction_ratio, &bad);
    if (bad) {
        o->status = CM_STEP_DEGRADED;
    }
}

static void size_outputs(const cm_model *m, cm_outputs *o)
{
    cm__outlet_stats(&m->flow, o, m->prm.consistency);
    if (m->prm.feed.K > 0) {
        cm__classes_outputs(m, o); /* the product grading */
    }
    if (m->prm.ref_points) {
        ref_points(m, o);
    }
}

/* ---------------------------------------------------------------------- */
/* init / step                                                            */
/* ---------------------------------------------------------------------- */

/* The paper's step criterion (sec. 4): material should not travel more
 * than a mean element diameter in one step.  The largest squared speed
 * first, then one root (the same value: sqrt is monotone and correctly
 * rounded). */
real_t cm__paper_courant(const cm_flow *f, real_t dt)
{
    real_t umax2 = 0, hmean = 0;
    for (int k = 0; k < f->mesh.nnode; k++) {
        real_t u = f->st.q[(size_t)3 * (size_t)k];
        real_t v = f->st.q[(size_t)3 * (size_t)k + 1];
        real_t s2 = u * u + v * v;
        umax2 = s2 > umax2 ? s2 : umax2;
    }
    for (int e = 0; e < f->mesh.nelem; e++) {
        hmean += f->mesh.he[e];
    }
    hmean /= (real_t)f->mesh.nelem;
    return CM_SQRT(umax2) * dt / hmean;
}

int cm__size_substeps(real_t courant, real_t cfl_max, int *clipped)
{
    int n = 1;
    while (n < CM_SIZE_MAX_SUBSTEPS && courant > cfl_max * (real_t)n) {
        n++; /* at most CM_SIZE_MAX_SUBSTEPS - 1 times */
    }
    *clipped = courant > cfl_max * (real_t)CM_SIZE_MAX_SUBSTEPS;
    return n;
}

int cm__dt_too_long(const cm_flow *f, real_t dt, real_t cfl_max)
{
    return cm__paper_courant(f, dt) > cfl_max * (real_t)CM_SIZE_MAX_SUBSTEPS;
}

/* A tick is ok when its flow solve is (flow_ok) and its state lies
 * inside the model: p >= 0 throughout (paper sec. 6: the model requires
 * non-negative pressure).  A state with p < CM_P_FLOOR somewhere, where
 * sqrt(p) had to be clamped (model-notes), is a solution of the discrete
 * equations outside the model; its outputs are published, flagged
 * (docs/model.md "Tension"). */
static int tick_status(const cm_outputs *o)
{
    return o->flow_ok && !o->tension ? CM_STEP_OK : CM_STEP_DEGRADED;
}

/* The common start of both inits, after the checks: the model reset, the
 * size grid and the feed (its nodal lambda in m->lam_new). */
static void init_begin(cm_model *m, const cm_model_params *prm, real_t hi)
{
    memset(&m->out, 0, sizeof m->out);
    memset(m->m2_sum, 0, sizeof m->m2_sum);
    m->prm = *prm;
    m->ph_hi = hi;
    (void)(cm_size_grid_init)(&m->grid, prm->flow.nx, prm->flow.ny,
                              &prm->flow.channel, prm->flow.grading,
                              prm->flow.wall_grading);
    m->ready = 0;
    memset(&m->rom, 0, sizeof m->rom); /* the full tick until set_rom */
    m->rom.fallback = CM_ROM_DEFAULT_FALLBACK;
    m->rom.qerr_tol = CM_ROM_QERR_TOL;
    if (prm->feed.K > 0) { /* the chamber starts full of feed */
        cm__classes_setup(m);
        cm__classes_fill(m, m->lam_new);
    }
}

/* The common end of both inits, from the first flow state (flow_ok: it
 * converged, or its reduced certificate passed): the dt check, the clock
 * and the first outputs. */
static int init_end(cm_model *m, const cm_flow_info *info, int flow_ok,
                    real_t ph0)
{
    const cm_model_params *prm = &m->prm;
    if (cm__dt_too_long(&m->flow, prm->dt, prm->cfl_max)) {
        return CM_ERR_DT;
    }
    m->last_ph = ph0;
    m->t_origin = CM_R(0.0);
    m->tick_origin = 0;
    m->lam_changed = 0;
    m->out.ph = ph0;
    m->out.flow_ok = flow_ok;
    m->out.tension = info->tension;
    m->out.status = tick_status(&m->out);
    flow_outputs(m, info, &m->out);
    size_outputs(m, &m->out);
    m->rom.area = info->area;
    m->rom.q_ok = flow_ok ? m->out.Q_out : CM_R(0.0);
    m->ready = 1;
    return CM_OK;
}

/* The checks of both inits (nothing written): CM_OK or the code. */
static int init_check(const cm_model *m, const cm_model_params *prm,
                      real_t ph0, real_t *hi)
{
    real_t lo;
    if (m == NULL || prm == NULL) {
        return CM_ERR_ARG;
    }
    (void)cm_model_params_sample_bounds(prm, &lo, hi);
    return validate(prm, ph0, *hi);
}

/* The flow's lambda at init: the feed's classes, or NULL (h_out). */
static const real_t *init_lambda(const cm_model *m)
{
    return m->prm.feed.K > 0 ? m->lam_new : NULL;
}

int (cm_model_init)(cm_model *m, const cm_model_params *prm, real_t ph0)
{
    real_t hi;
    cm_flow_info info;
    int rc = init_check(m, prm, ph0, &hi);
    if (rc != CM_OK) {
        return rc;
    }
    if (!CM_FULL_ORDER) {
        return CM_ERR_ROM_ONLY; /* cm_model_init_rom is this build's init */
    }
    init_begin(m, prm, hi);
    rc = (cm_flow_init)(&m->flow, &prm->flow, ph0, init_lambda(m), &info);
    if (rc == CM_ERR_NO_CONVERGENCE || rc == CM_ERR_NO_STEADY_FLOW) {
        return rc; /* no steady flow reached: not a parameter error */
    }
    if (rc != CM_OK) {
        return CM_ERR_PARAM_BASE - CM_PAR_FLOW;
    }
    return init_end(m, &info, info.status == CM_FLOW_CONVERGED, ph0);
}

/* ---------------------------------------------------------------------- */
/* The reduced tick's attachment                                          */
/* ---------------------------------------------------------------------- */
/* Basis b checked and fitted to the flow parameters (nothing written). */
static int rom_usable(const cm_rom_basis *b, const cm_flow_params *prm)
{
    const int rc = cm_rom_check(b);
    if (rc != CM_OK) {
        return rc;
    }
    return cm__rom_fits(b, prm) ? CM_OK : CM_ERR_ROM_SCENE;
}

/* b becomes the tick's basis (checked by rom_usable). */
static void rom_attach(cm_model *m, const cm_rom_basis *b)
{
    m->rom.iters = m->rom.iters_set > 0 ? m->rom.iters_set : (int)b->iters;
    m->rom.broyden = b->nj > 0 ? CM_ROM_DEFAULT_BROYDEN : 0;
    m->rom.b = b;
    m->rom.certified = 1; /* no uncertified reduced tick before */
    m->rom.hist_n = 0; /* coordinates of another basis */
    m->rom.hist_at = 0;
    cm__rom_index(&m->rom, &m->flow);
}

int cm_model_set_rom(cm_model *m, const cm_rom_basis *b)
{
    if (m == NULL) {
        return CM_ERR_ARG;
    }
    if (!m->ready) {
        return CM_ERR_NOT_READY;
    }
    if (b == NULL) { /* the full-order tick from now, where it is built */
        if (!CM_FULL_ORDER) {
            return CM_ERR_ROM_ONLY;
        }
        m->rom.b = NULL;
        return CM_OK;
    }
    const int rc = rom_usable(b, &m->prm.flow);
    if (rc != CM_OK) {
        return rc;
    }
    rom_attach(m, b);
    m->rom.certified = m->out.flow_ok; /* the state it starts from */
    cm__rom_resync(&m->rom, &m->flow);
    return CM_OK;
}

int cm_model_set_rom_qerr(cm_model *m, real_t tol)
{
    if (m == NULL || !(tol >= CM_R(0.0) && tol <= CM_R(1.0))) {
        return CM_ERR_ARG;
    }
    m->rom.qerr_tol = tol;
    return CM_OK;
}

int cm_model_set_rom_broyden(cm_model *m, int broyden)
{
    if (m == NULL || (broyden != 0 && broyden != 1) ||
        (broyden && (m->rom.b == NULL || m->rom.b->nj < 1))) {
        return CM_ERR_ARG;
    }
    m->rom.broyden = broyden;
    return CM_OK;
}

int cm_model_set_rom_options(cm_model *m, int iters, int fallback)
{
    if (m == NULL || iters < 1 || iters > CM_ROM_MAX_ITERS ||
        (fallback != 0 && fallback != 1)) {
        return CM_ERR_ARG;
    }
    if (fallback && !CM_FULL_ORDER) {
        return CM_ERR_ROM_ONLY;
    }
    m->rom.iters = iters;
    m->rom.iters_set = iters;
    m->rom.fallback = fallback;
    return CM_OK;
}

static int sample_ok(const cm_model *m, real_t ph)
{
    return isfinite(ph) && ph >= CM_R(0.0) && ph < m->ph_hi;
}

/* lambda needs no update when nothing crushes and the field already is
 * the inflow value everywhere (pure transport of a constant). */
static int size_is_static(const cm_model *m)
{
    if (m->prm.crush.delta != CM_R(0.0)) {
        return 0;
    }
    for (int k = 0; k < m->flow.mesh.nnode; k++) {
        if (m->flow.lambda[k] != m->prm.crush.lambda_in) {
            return 0;
        }
    }
    return 1;
}

/* The lambda update of a tick, its characteristics in n sub-steps chosen
 * from the Courant number of the tick's flow state (docs/model.md); a
 * tick beyond CM_SIZE_MAX_SUBSTEPS is flagged and not ok. */
static void size_update(cm_model *m, cm_outputs *o)
{
    const int n = m->flow.mesh.nnode;
    o->size_skipped = m->prm.feed.K == 0 && size_is_static(m);
    o->size_substeps = 0;
    o->size_clipped = 0;
    m->lam_changed = 0;
    if (o->size_skipped) {
        return;
    }
    const int ns = cm__size_substeps(cm__paper_courant(&m->flow, m->prm.dt),
                                     m->prm.cfl_max, &o->size_clipped);
    o->size_substeps = ns;
    if (o->size_clipped) {
        o->status = CM_STEP_DEGRADED;
    }
    if (m->prm.feed.K > 0) { /* the classes, and their mean size */
        cm__classes_step(m, ns, m->lam_new);
    } else {
        (void)cm_size_step_sub(&m->grid, &m->prm.crush, m->flow.st.q,
                               m->prm.dt, ns, m->flow.lambda, m->lam_new);
    }
    m->lam_changed = memcmp(m->lam_new, m->flow.lambda,
                            sizeof(real_t) * (size_t)n) != 0;
    (void)cm_flow_set_lambda(&m->flow, m->lam_new, n);
}

/* The reduced state's residual test: not held, not in tension, the full
 * residual within tick_tol, as a full tick, or within the trainer's
 * calibrated bound. */
static int rom_residual_ok(const cm_model *m, const cm_flow_info *info)
{
    const real_t rtol = CM_ROM_RES_FACTOR * m->prm.flow.tick_tol;
    const real_t btol = m->rom.b->res_tol > rtol ? m->rom.b->res_tol : rtol;
    return !info->held && !info->tension &&
           info->residual <= btol * info->r_scale;
}

/* The reduced tick's certificate: the residual test, and the dual-
 * weighted estimate of the Q_out error within qerr_tol, or within
 * CM_ROM_QERR_CLEAR of it after an uncertified tick (the flag's deadband:
 * the tick after a flagged one carries its lambda and its predictor's
 * start, and an estimate just under the bound there saw a quarter of its
 * error, docs/rom.md "The certificate against the trainer"). */
static int rom_certified(const cm_model *m, const cm_flow_info *info)
{
    const cm_rom *s = &m->rom;
    const real_t tol =
        s->certified ? s->qerr_tol : CM_ROM_QERR_CLEAR * s->qerr_tol;
    return rom_residual_ok(m, info) && CM_FABS(s->q_err) <= tol &&
           s->qerr_tol > CM_R(0.0);
}

/* 1 when the sample and the live inputs (crushing, the inlet size, dt) lie
 * outside the trained envelope of the reduced model: its tick is then not
 * certified, whatever its residual (docs/rom.md "The envelope and lambda's
 * taint"). */
static int rom_outside(const cm_model *m, real_t ph)
{
    real_t v[CM_ROM_INPUT_N];
    cm_rom_inputs(&m->prm.crush, &m->prm.feed, m->prm.dt, v);
    return !cm_rom_in_envelope(m->rom.b, ph, v);
}

/* The flow solve of a tick: the full-order Newton, or the reduced one
 * with its certificate (rom.c); an uncertified reduced tick runs the
 * full-order one from its state when the fallback is on. */
static void flow_solve(cm_model *m, real_t ph, cm_flow_info *info,
                       cm_outputs *o)
{
    cm_rom *s = &m->rom;
    o->tick_kind = CM_TICK_FULL;
    o->q_err_est = CM_R(0.0);
    o->outside_envelope = 0;
    if (s->b == NULL) {
        (void)cm_flow_solve(&m->flow, ph, info);
        return;
    }
    (void)cm__rom_solve(s, &m->flow, ph, info);
    o->tick_kind = CM_TICK_REDUCED;
    o->q_err_est = s->q_err;
    o->outside_envelope = rom_outside(m, ph);
    const int ok = !o->outside_envelope && rom_certified(m, info);
    s->certified = ok;
    if (ok || !s->fallback) {
        if (!info->held) {
            cm__rom_publish(s, &m->flow, ph, info->Q_out);
        }
        return;
    }
    /* from the last published state: an uncertified reduced state can be
     * far off (it failed its certificate) */
    cm__rom_fallback_prepare(s, &m->flow);
    (void)cm_flow_solve(&m->flow, ph, info);
    cm__rom_resync(s, &m->flow);
    o->tick_kind = CM_TICK_FALLBACK;
    o->q_err_est = CM_R(0.0);
}

/* A reduced tick's Q_out and mean_speed less its dual-weighted error
 * estimate, the adjoint correction Q(u) ~ Q(u_r) - psi^T R(u_r) (q_err_est
 * = psi^T R / Q, rom.c; mean_speed by Q_out's ratio, as the Richardson
 * rule): clamped to CM_ROM_ADJ_MAX, beyond which the first-order estimate
 * is not trusted (such a tick fails its certificate anyway). */
static void rom_adjoint_correct(cm_outputs *o)
{
    const real_t c = cm__rom_adjoint_factor(o->q_err_est);
    o->Q_out *= c;
    o->mean_speed *= c;
}

/* The flow part of a tick.  A held solve (cm_flow_solve kept the last
 * good state) keeps the last good flow outputs, and their tension flag,
 * which o already holds; a held reduced tick of a corrected model takes
 * its Q_out and mean_speed from the table instead (cm__rom_held_outputs:
 * the trainer's at the nearest training ticks, not the last tick's,
 * which a flow peak leaves far behind).  The flow is ok when the residual
 * is within tick_tol r_scale. */
static void flow_tick(cm_model *m, real_t ph, cm_outputs *o)
{
    cm_flow_info info;
    flow_solve(m, ph, &info, o);
    o->flow_held = info.held;
    o->halvings = info.halvings;
    if (info.held) {
        o->flow_status = CM_FLOW_DIVERGED;
        o->newton_iters = info.iters;
        if (o->tick_kind == CM_TICK_REDUCED)
            (void)cm__rom_held_outputs(&m->rom, ph, o);
    } else {
        flow_outputs(m, &info, o);
        if (o->tick_kind == CM_TICK_REDUCED)
            rom_adjoint_correct(o);
        o->tension = info.tension;
    }
    o->flow_ok = !info.held &&
                 (o->tick_kind == CM_TICK_REDUCED
                      ? m->rom.certified
                      : info.residual <= m->prm.flow.tick_tol * info.r_scale);
}

/* lambda's taint.  A reduced tick published without fallback that was
 * held, or whose estimate is beyond CM_ROM_ADJ_MAX (where the first-order
 * estimate is not trusted), transported lambda with a flow nobody vouches
 * for.  The certificate of a later tick judges its flow for the lambda it
 * has, not that lambda; the material leaves in about a residence time
 * |Omega| / Q_out (the smaller of the tick's and the last ok tick's
 * Q_out), and every tick up to then is not ok (docs/rom.md "The envelope
 * and lambda's taint").
 * Q_out <= 0: nothing leaves, the taint lasts. */
static void rom_taint(cm_model *m, cm_outputs *o)
{
    cm_rom *s = &m->rom;
    const int far_off = o->flow_held || CM_FABS(o->q_err_est) > CM_ROM_ADJ_MAX;
    const int untrusted = o->tick_kind == CM_TICK_REDUCED && far_off &&
                          !o->flow_ok && !o->flow_skipped && !o->size_skipped;
    if (untrusted) {
        const real_t q = s->q_ok > CM_R(0.0) && s->q_ok < o->Q_out ? s->q_ok
                                                                  : o->Q_out;
        const real_t until = q > CM_R(0.0) ? o->t + s->area / q : CM_REAL_MAX;
        s->taint_until = until > s->taint_until ? until : s->taint_until;
    }
    o->lambda_tainted = o->t <= s->taint_until;
    if (o->lambda_tainted) {
        o->status = CM_STEP_DEGRADED;
    } else if (o->status == CM_STEP_OK) {
        s->q_ok = o->Q_out;
    }
}

int (cm_model_init_rom)(cm_model *m, const cm_model_params *prm, real_t ph0,
                        const cm_rom_basis *b)
{
    real_t hi;
    cm_flow_info info;
    int rc = init_check(m, prm, ph0, &hi);
    if (rc == CM_OK) {
        rc = b != NULL ? rom_usable(b, &prm->flow) : CM_ERR_ARG;
    }
    if (rc != CM_OK) {
        return rc;
    }
    init_begin(m, prm, hi);
    if (cm__flow_setup(&m->flow, &prm->flow, ph0, init_lambda(m)) != CM_OK) {
        return CM_ERR_PARAM_BASE - CM_PAR_FLOW;
    }
    rom_attach(m, b);
    /* as a tick: a state beyond the hold bound is none (far outside what
     * the model was trained for); one within it is published, and its
     * certificate is the first outputs' flow_ok, as the full init's
     * convergence is */
    if (cm__rom_start(&m->rom, &m->flow, ph0, &info) != CM_OK) {
        return CM_ERR_NO_CONVERGENCE;
    }
    cm__rom_publish(&m->rom, &m->flow, ph0, info.Q_out);
    const int outside = rom_outside(m, ph0);
    m->rom.certified = !outside && rom_certified(m, &info);
    m->out.tick_kind = CM_TICK_REDUCED;
    m->out.q_err_est = m->rom.q_err;
    m->out.outside_envelope = outside;
    return init_end(m, &info, m->rom.certified, ph0);
}

int cm_model_step(cm_model *m, real_t ph, cm_outputs *out)
{
    if (m == NULL || out == NULL) {
        return CM_ERR_ARG;
    }
    if (!m->ready || !sample_ok(m, ph)) {
        *out = m->out; /* the state is not touched */
        out->status = CM_STEP_REJECTED;
        out->ph = ph;
        return m->ready ? CM_ERR_SAMPLE : CM_ERR_NOT_READY;
    }
    cm_outputs o = m->out;
    o.ph = ph;
    o.ticks++;
    /* no drift from repeated sums; cm_model_set_dt moves the origin */
    o.t = m->t_origin + (real_t)(o.ticks - m->tick_origin) * m->prm.dt;
    /* an unchanged input re-solves only while the last tick was not ok */
    o.flow_skipped = (ph == m->last_ph && !m->lam_changed && m->out.flow_ok);
    o.halvings = 0;
    if (!o.flow_skipped) {
        flow_tick(m, ph, &o);
    }
    o.status = tick_status(&o);
    size_update(m, &o);
    rom_taint(m, &o);
    size_outputs(m, &o);
    /* a held flow kept the last (corrected) flow outputs: not again */
    cm__rom_correct(&m->rom, ph, !o.flow_skipped && !o.flow_held, &o);
    sanitize(&m->out, &o);
    /* every tick that is not ok counts into the run a controller acts on */
    o.fail_run = o.status == CM_STEP_OK ? 0u : o.fail_run + 1u;
    o.fail_total += o.status == CM_STEP_OK ? 0u : 1u;
    m2_update(m, &o);
    m->last_ph = ph;
    m->out = o;
    *out = o;
    return CM_OK;
}
