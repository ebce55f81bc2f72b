/*
 * api.c - the library's surface for live use: messages for every code,
 * getters, validated live updaters, the hold-last-sample step, plant-unit
 * conversions, and the ABI tag with the checked entry points.
 *
 * Nothing here touches the tick's numerics (model.c, flow2d*.c): an
 * updater validates into a copy and writes the model only when every
 * check passed, so a refused update leaves a running model as it was.
 */
#include <stddef.h>
#include <string.h>

#include "lib_int.h"

/* ===================================================================== */
/* Messages                                                              */
/* ===================================================================== */
static const char *const generic_msg[] = {
    "ok",                                                     /*  0 */
    "bad argument: NULL, out of range or not finite",         /* -1 */
    "a size exceeds a compile-time capacity (config.h)",      /* -2 */
    "singular matrix: an exactly zero pivot",                 /* -3 */
    "sample refused: NaN, inf, negative or at/above CM_PH_SAMPLE_FACTOR "
    "times the flow bound (19); state unchanged",                                        /* -4 */
    "dt too long: Courant number above cfl_max x CM_SIZE_MAX_SUBSTEPS", /* -5 */
    "model not initialised: call cm_model_init first",        /* -6 */
    "the solver found no steady flow: the continuation from the parallel "
    "channel did not converge within its bounded budget",     /* -7 */
    "ABI mismatch: the client was compiled with another precision or "
    "other capacities than the library",                      /* -8 */
    "no steady flow at this p_h: followed down in p_h, the flow speeds up "
    "without bound (the pressure cannot hold the material)",  /* -9 */
    "not a reduced model of this library, or truncated",      /* -10 */
    "reduced model of another file version",                  /* -11 */
    "reduced model damaged: its checksum does not match",     /* -12 */
    "reduced model of another precision or beyond this build's "
    "capacities",                                             /* -13 */
    "reduced model trained for another channel, rheology or mesh "
    "than the model's",                                       /* -14 */
    "the full-order tick is not in this build (CM_FULL_ORDER 0): "
    "start it with cm_model_init_rom from a trained model",   /* -15 */
};
#define N_GENERIC ((int)(sizeof generic_msg / sizeof generic_msg[0]))

/* "bad parameter <name>: out of its range or breaking its rule" for each
 * id, as literals (no formatting, no buffer). */
#define PM(n) "bad parameter " n ": outside its range or rule (cm_param_get)"
static const char *const param_msg[CM_PAR_COUNT] = {
    "bad parameter", PM("theta"), PM("zeta_s"), PM("zeta_2"), PM("I0"),
    PM("kappa"), PM("eps"), PM("zeta_w_base"), PM("zeta_w_top"),
    PM("tau_omega_base"), PM("u_omega_base"), PM("L"), PM("h_out"),
    PM("alpha"), PM("beta"), PM("p_step"), PM("nx"), PM("ny"),
    PM("newton_iters"), PM("continuation_steps"), PM("delta"), PM("T_c"),
    PM("upsilon"), PM("psi"), PM("x_crush"), PM("c"), PM("E_e"), PM("s_c"),
    PM("lambda_in"), PM("dt"), PM("avg_to"), PM("ph0"), PM("flow"),
    PM("cfl_max"), PM("tol"), PM("bubbles"), PM("continuation_iters"),
    PM("tau_omega_top"), PM("u_omega_top"), PM("avg_from"),
    PM("ref_points"), PM("consistency"), PM("grading"), PM("wall_grading"),
    PM("predictor"), PM("tick_tol"), PM("rescue_iters"),
    PM("quad"), PM("feed_K"), PM("feed_sieve"), PM("feed_frac"),
    PM("breakage"), PM("t10")};

const char *cm_strerror(int code)
{
    int id = CM_ERR_PARAM_BASE - code;
    if (code > 0) {
        return "exactly zero pivot at the returned (1-based) column";
    }
    if (-code < N_GENERIC) {
        return generic_msg[-code];
    }
    if (id >= 1 && id < CM_PAR_COUNT) {
        return param_msg[id];
    }
    return "unknown return code";
}

const char *cm_param_name(int code)
{
    const cm_param_info *p = cm_param_get(CM_ERR_PARAM_BASE - code);
    if (p != NULL) {
        return p->name;
    }
    return code == CM_ERR_DT ? "dt" : code == CM_ERR_SAMPLE ? "ph" : "";
}

/* ===================================================================== */
/* Getters                                                               */
/* ===================================================================== */
int cm_model_params_sample_bounds(const cm_model_params *prm, real_t *lo,
                                  real_t *hi)
{
    real_t lo18 = CM_R(0.0), hi18 = CM_R(0.0);
    if (prm == NULL || lo == NULL || hi == NULL) {
        return CM_ERR_ARG;
    }
    cm_ph_bounds(prm->flow.theta, prm->flow.rheo.zeta_s,
                 prm->flow.rheo.zeta_2, &lo18, &hi18);
    *lo = CM_R(0.0);
    *hi = CM_PH_SAMPLE_FACTOR * hi18; /* config.h: a plausibility bound */
    return CM_OK;
}

int cm_model_sample_bounds(const cm_model *m, real_t *lo, real_t *hi)
{
    if (m == NULL || lo == NULL || hi == NULL) {
        return CM_ERR_ARG;
    }
    if (!m->ready) {
        return CM_ERR_NOT_READY;
    }
    *lo = CM_R(0.0);
    *hi = m->ph_hi;
    return CM_OK;
}

int cm_model_get_params(const cm_model *m, cm_model_params *prm)
{
    if (m == NULL || prm == NULL) {
        return CM_ERR_ARG;
    }
    if (!m->ready) {
        return CM_ERR_NOT_READY;
    }
    *prm = m->prm;
    return CM_OK;
}

int cm_model_last_outputs(const cm_model *m, cm_outputs *out)
{
    if (m == NULL || out == NULL) {
        return CM_ERR_ARG;
    }
    if (!m->ready) {
        return CM_ERR_NOT_READY;
    }
    *out = m->out;
    return CM_OK;
}

int cm_model_ready(const cm_model *m) { return m != NULL && m->ready == 1; }

/* ===================================================================== */
/* Live updaters: check a trial copy of the parameters, then commit      */
/* ===================================================================== */
static int usable(const cm_model *m)
{
    if (m == NULL) {
        return CM_ERR_ARG;
    }
    return m->ready ? CM_OK : CM_ERR_NOT_READY;
}

int cm_model_set_crush(cm_model *m, const cm_crush *crush)
{
    int rc = crush == NULL ? CM_ERR_ARG : usable(m);
    if (rc != CM_OK) {
        return rc;
    }
    cm_model_params trial = m->prm;
    trial.crush = *crush;
    rc = cm_model_check(&trial);
    if (rc == CM_OK) {
        m->prm.crush = *crush;
    }
    return rc;
}

int cm_model_set_feed(cm_model *m, const cm_grading *feed)
{
    int rc = feed == NULL ? CM_ERR_ARG : usable(m);
    if (rc != CM_OK) {
        return rc;
    }
    cm_model_params trial = m->prm;
    trial.feed = *feed;
    rc = cm_model_check(&trial);
    if (rc == CM_OK && feed->K != m->prm.feed.K) {
        rc = CM_ERR_PARAM_BASE - CM_PAR_FEED_K; /* the fields' layout */
    }
    if (rc == CM_OK) {
        m->prm.feed = *feed;
        cm__classes_setup(m); /* inlet values, progeny, F80 */
    }
    return rc;
}

int cm_model_set_lambda_in(cm_model *m, real_t lambda_in)
{
    int rc = usable(m);
    if (rc != CM_OK) {
        return rc;
    }
    cm_crush c = m->prm.crush;
    c.lambda_in = lambda_in;
    return cm_model_set_crush(m, &c);
}

int cm_model_set_dt(cm_model *m, real_t dt)
{
    int rc = usable(m);
    if (rc != CM_OK) {
        return rc;
    }
    cm_model_params trial = m->prm;
    trial.dt = dt;
    rc = cm_model_check(&trial);
    if (rc == CM_OK && cm__dt_too_long(&m->flow, dt, m->prm.cfl_max)) {
        rc = CM_ERR_DT;
    }
    if (rc == CM_OK) {
        m->t_origin = m->out.t; /* the clock continues from here */
        m->tick_origin = m->out.ticks;
        m->prm.dt = dt;
    }
    return rc;
}

int cm_model_set_window(cm_model *m, real_t avg_from, real_t avg_to)
{
    int rc = usable(m);
    if (rc != CM_OK) {
        return rc;
    }
    cm_model_params trial = m->prm;
    trial.avg_from = avg_from;
    trial.avg_to = avg_to;
    rc = cm_model_check(&trial);
    if (rc != CM_OK) {
        return rc;
    }
    m->prm.avg_from = avg_from;
    m->prm.avg_to = avg_to;
    memset(m->m2_sum, 0, sizeof m->m2_sum);
    m->out.m2_count = 0;
    m->out.m2_Q_out = m->out.m2_mean_speed = CM_R(0.0);
    m->out.m2_speed_consistency = m->out.m2_lambda_out = CM_R(0.0);
    m->out.m2_lambda_out_consistency = m->out.m2_lambda_out_flux = CM_R(0.0);
    m->out.m2_P10 = m->out.m2_P50 = m->out.m2_P80 = CM_R(0.0);
    m->out.m2_reduction_ratio = CM_R(0.0);
    return CM_OK;
}

/* A count of the flow parameters (its offset in cm_flow_params) set live:
 * checked on a copy, then written to the model's and the solver's. */
static int set_flow_count(cm_model *m, size_t off, int v)
{
    int rc = usable(m);
    if (rc != CM_OK) {
        return rc;
    }
    cm_model_params trial = m->prm;
    memcpy((char *)&trial.flow + off, &v, sizeof v);
    rc = cm_model_check(&trial);
    if (rc == CM_OK) {
        memcpy((char *)&m->prm.flow + off, &v, sizeof v);
        memcpy((char *)&m->flow.prm + off, &v, sizeof v); /* solver's copy */
    }
    return rc;
}

int cm_model_set_newton_iters(cm_model *m, int newton_iters)
{
    return set_flow_count(m, offsetof(cm_flow_params, newton_iters),
                          newton_iters);
}

int cm_model_set_rescue_iters(cm_model *m, int rescue_iters)
{
    return set_flow_count(m, offsetof(cm_flow_params, rescue_iters),
                          rescue_iters);
}

/* ===================================================================== */
/* Hold the last good sample                                             */
/* ===================================================================== */
int cm_model_step_hold(cm_model *m, real_t ph, cm_outputs *out)
{
    int rc = cm_model_step(m, ph, out);
    if (rc != CM_ERR_SAMPLE) {
        return rc;
    }
    rc = cm_model_step(m, m->out.ph, out); /* accepted before: in range */
    if (rc == CM_OK) {
        out->status = CM_STEP_HELD;
        m->out.status = CM_STEP_HELD;
    }
    return rc;
}

/* ===================================================================== */
/* Plant units                                                           */
/* ===================================================================== */
static int pos(real_t v) { return v > CM_R(0.0) && v <= CM_REAL_MAX; }

static int plant_ok(const cm_plant *pl)
{
    return pl != NULL && pos(pl->h) && pos(pl->rho_bulk) && pos(pl->width) &&
           pos(pl->g);
}

int cm_to_plant(const cm_plant *pl, const cm_outputs *o, cm_plant_outputs *po)
{
    if (!plant_ok(pl) || o == NULL || po == NULL) {
        return CM_ERR_ARG;
    }
    const real_t vel = CM_SQRT(pl->g * pl->h);   /* velocity scale       */
    const real_t q2d = pl->h * vel;              /* flux per metre width */
    const real_t tph = q2d * pl->width * pl->rho_bulk * CM_R(3.6); /* kg/s
                                                    to t/h per unit Q   */
    const real_t mm = pl->h * CM_R(1000.0);
    const int m2 = o->m2_count > 0;
    po->throughput_tph = o->Q_out * tph;
    po->size_mm = o->lambda_out_flux * mm;
    po->size_mean_mm = o->lambda_out * mm;
    po->speed_mps = o->mean_speed * vel;
    po->outlet_speed_mps = o->outlet_mean_speed * vel;
    po->t_s = o->t * CM_SQRT(pl->h / pl->g);
    po->m2_throughput_tph = m2 ? o->m2_Q_out * tph : CM_R(0.0);
    po->m2_size_mm = m2 ? o->m2_lambda_out_flux * mm : CM_R(0.0);
    po->p10_mm = o->P10 * mm;
    po->p50_mm = o->P50 * mm;
    po->p80_mm = o->P80 * mm;
    po->f80_mm = o->F80 * mm;
    po->reduction_ratio = o->reduction_ratio;
    po->m2_p10_mm = m2 ? o->m2_P10 * mm : CM_R(0.0);
    po->m2_p50_mm = m2 ? o->m2_P50 * mm : CM_R(0.0);
    po->m2_p80_mm = m2 ? o->m2_P80 * mm : CM_R(0.0);
    po->m2_reduction_ratio = m2 ? o->m2_reduction_ratio : CM_R(0.0);
    return CM_OK;
}

int cm_plant_sample(const cm_plant *pl, real_t pressure_pa, real_t *ph)
{
    if (!plant_ok(pl) || ph == NULL) {
        return CM_ERR_ARG;
    }
    *ph = pressure_pa / (pl->rho_bulk * pl->g * pl->h);
    return CM_OK;
}

int cm_plant_dt(const cm_plant *pl, real_t period_s, real_t *dt)
{
    if (!plant_ok(pl) || dt == NULL || !pos(period_s)) {
        return CM_ERR_ARG;
    }
    *dt = period_s / CM_SQRT(pl->h / pl->g);
    return CM_OK;
}

int cm_plant_stroke_rate(const cm_plant *pl, real_t rate_hz, real_t *R)
{
    if (!plant_ok(pl) || R == NULL || !pos(rate_hz)) {
        return CM_ERR_ARG;
    }
    *R = rate_hz * CM_SQRT(pl->h / pl->g);
    return CM_OK;
}

/* ===================================================================== */
/* ABI                                                                   */
/* ===================================================================== */
const cm_abi CM_ABI_SYMBOL = {
    CM_ABI_VERSION,      (unsigned)sizeof(real_t),
    CM_MAX_NX,           CM_MAX_NY,
    CM_1D_MAX_N,         (unsigned long)sizeof(cm_model),
    (unsigned long)sizeof(cm_flow), (unsigned long)sizeof(cm_1d_result),
    (unsigned long)sizeof(cm_1d_work)};

const cm_abi *cm_abi_library(void) { return &CM_ABI_SYMBOL; }

/* The client's tag must be this library's object, and its sizeof of the
 * checked type must agree (a forged or copied tag fails the size). */
static int abi_ok(const cm_abi *tag, size_t client, size_t lib)
{
    return tag == &CM_ABI_SYMBOL && client == lib;
}

int cm_abi_check_(const cm_abi *tag, size_t model_size)
{
    return abi_ok(tag, model_size, sizeof(cm_model)) ? CM_OK : CM_ERR_ABI;
}

int cm_model_init_abi(cm_model *m, const cm_model_params *prm, real_t ph0,
                      const cm_abi *tag, size_t model_size)
{
    if (!abi_ok(tag, model_size, sizeof(cm_model))) {
        return CM_ERR_ABI;
    }
    return (cm_model_init)(m, prm, ph0);
}

int cm_model_init_rom_abi(cm_model *m, const cm_model_params *prm,
                          real_t ph0, const cm_rom_basis *b,
                          const cm_abi *tag, size_t model_size)
{
    if (!abi_ok(tag, model_size, sizeof(cm_model))) {
        return CM_ERR_ABI;
    }
    return (cm_model_init_rom)(m, prm, ph0, b);
}

int cm_flow_init_abi(cm_flow *f, const cm_flow_params *prm, real_t ph,
                     const real_t *lambda, cm_flow_info *info,
                     const cm_abi *tag, size_t flow_size)
{
    if (!abi_ok(tag, flow_size, sizeof(cm_flow))) {
        return CM_ERR_ABI;
    }
    return (cm_flow_init)(f, prm, ph, lambda, info);
}

static int abi_1d_ok(const cm_abi *tag, size_t work_size, size_t result_size)
{
    return abi_ok(tag, work_size, sizeof(cm_1d_work)) &&
           result_size == sizeof(cm_1d_result);
}

int cm_1d_solve_abi(const cm_1d_params *prm, cm_1d_work *w,
                    cm_1d_result *out, const cm_abi *tag, size_t work_size,
                    size_t result_size)
{
    if (!abi_1d_ok(tag, work_size, result_size)) {
        return CM_ERR_ABI;
    }
    return (cm_1d_solve)(prm, w, out);
}

int cm_1d_solve_unreg_abi(const cm_1d_params *prm, cm_1d_result *out,
                          const cm_abi *tag, size_t result_size)
{
    if (!abi_ok(tag, result_size, sizeof(cm_1d_result))) {
        return CM_ERR_ABI;
    }
    return (cm_1d_solve_unreg)(prm, out);
}

int cm_1d_solve_reg_abi(const cm_1d_params *prm, cm_1d_work *w,
                        cm_1d_result *out, const cm_abi *tag,
                        size_t work_size, size_t result_size)
{
    if (!abi_1d_ok(tag, work_size, result_size)) {
        return CM_ERR_ABI;
    }
    return (cm_1d_solve_reg)(prm, w, out);
}

int cm_size_grid_init_abi(cm_size_grid *g, int nx, int ny,
                          const cm_channel *chan, real_t grading,
                          real_t wall_grading, const cm_abi *tag,
                          size_t grid_size)
{
    if (!abi_ok(tag, grid_size, sizeof(cm_size_grid))) {
        return CM_ERR_ABI;
    }
    return (cm_size_grid_init)(g, nx, ny, chan, grading, wall_grading);
}
