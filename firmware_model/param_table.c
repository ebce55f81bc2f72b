/*
 * param_table.c - the one table of every parameter the library checks:
 * id, name, unit, meaning, valid range and the rule between parameters.
 *
 * cm_flow_check / cm_model_check validate against it (and so do
 * cm_flow_validate, cm_1d_validate, cm_model_init and the live updaters);
 * the CLI reads its key ranges from it (tools/keys.c).  Ranges are closed
 * intervals in model units (docs/model.md): wide enough for every
 * physical case (the paper's table 2), narrow enough to refuse the
 * absurd (denormals, 1e300), which would pass a mere "finite and > 0".
 */
#include <stddef.h>
#include <string.h>

#include "flow2d_int.h"

#define ZMAX CM_R(572.9572133543032)      /* tan(89.9 deg) */
#define TH_LO CM_R(0.0017453292519943295769) /* 0.1 deg */
#define TH_HI CM_R(1.5690509975429023)       /* 89.9 deg */

enum { SC_NONE = 0, SC_FLOW = 1, SC_MODEL = 2 };

typedef struct {
    cm_param_info info;
    int scope;  /* SC_FLOW: a field of cm_flow_params, SC_MODEL: of
                   cm_model_params, SC_NONE: not a struct field     */
    size_t off; /* offset of the field in that struct               */
} row;

#define ROW(id, name, unit, what, rule, is_int, lo, hi, scope, off)        \
    {{CM_PAR_##id, name, unit, what, rule, is_int, lo, hi}, scope, off}
#define FR(id, name, field, unit, lo, hi, what, rule)                      \
    ROW(id, name, unit, what, rule, 0, lo, hi, SC_FLOW,                    \
        offsetof(cm_flow_params, field))
#define FI(id, name, field, lo, hi, what, rule)                            \
    ROW(id, name, "count", what, rule, 1, CM_R(lo), CM_R(hi), SC_FLOW,     \
        offsetof(cm_flow_params, field))
#define MR(id, name, field, unit, lo, hi, what, rule)                      \
    ROW(id, name, unit, what, rule, 0, lo, hi, SC_MODEL,                   \
        offsetof(cm_model_params, field))
#define MI(id, name, field, lo, hi, what)                                  \
    ROW(id, name, "switch", what, "", 1, CM_R(lo), CM_R(hi), SC_MODEL,     \
        offsetof(cm_model_params, field))

/* The shape rule names alpha when beta = 0 does not cure the channel,
 * beta otherwise (shape_fault). */
static const char *const shape_rule =
    "h(x) > 0 at every mesh column of every continuation stage (eq. 22, "
    "sec. 4)";

/* In id order: row k has id k + 1 (tests/test_api.c checks it). */
static const row rows[CM_PAR_COUNT - 1] = {
    FR(THETA, "theta", theta, "rad", TH_LO, TH_HI,
       "base inclination, 0.1 to 89.9 deg", ""),
    FR(ZETA_S, "zeta_s", rheo.zeta_s, "1", CM_R(0.0), ZMAX,
       "static friction coefficient tan(phi_s)", ""),
    FR(ZETA_2, "zeta_2", rheo.zeta_2, "1", CM_R(0.0), ZMAX,
       "limiting friction coefficient tan(phi_2)",
       "zeta_2 > zeta_s (phi_2 > phi_s)"),
    FR(I0, "I0", rheo.I0, "1", CM_R(1e-6), CM_R(1e6),
       "inertial number constant I_0 (eq. 16a)", ""),
    FR(KAPPA, "kappa", rheo.kappa, "1", CM_R(1e-3), CM_R(1.0),
       "packing fraction, solid volume / bulk volume (eq. 16b)", ""),
    FR(EPS, "eps", rheo.eps, "sqrt(g/h)", CM_R(1e-12), CM_R(1e3),
       "regularisation epsilon of eq. (2), a shear rate",
       "the 1D solver also takes 0 (unregularised)"),
    FR(ZETA_W_BASE, "zeta_w_base", slip_base.zeta_w, "1", CM_R(0.0), ZMAX,
       "base wall friction tan(phi_w); 0 = free slip", ""),
    FR(ZETA_W_TOP, "zeta_w_top", slip_top.zeta_w, "1", CM_R(0.0), ZMAX,
       "top wall friction tan(phi_w); 0 = free slip", ""),
    FR(TAU_OMEGA, "tau_omega_base", slip_base.tau_omega, "rho_b g h",
       CM_R(0.0), CM_R(1e3), "base wall slip smoothing stress", ""),
    FR(U_OMEGA, "u_omega_base", slip_base.u_omega, "sqrt(g h)", CM_R(1e-9),
       CM_R(1e3), "base wall slip smoothing speed", ""),
    FR(L, "L", channel.L, "h", CM_R(1e-2), CM_R(1e3),
       "channel length (outlet x = 0, inlet x = L)", ""),
    FR(H_OUT, "h_out", channel.h_out, "h", CM_R(1e-3), CM_R(1.0),
       "outlet gap h(0); the inlet gap h(L) = 1", ""),
    FR(ALPHA, "alpha", channel.tan_alpha, "1", -ZMAX, ZMAX,
       "outlet wall slope tan(alpha) = h'(0), within +-89.9 deg", shape_rule),
    FR(BETA, "beta", channel.tan_beta, "1", -ZMAX, ZMAX,
       "inlet wall slope tan(beta) = h'(L), within +-89.9 deg", shape_rule),
    FR(P_STEP, "p_step", p_step, "rho_b g h", CM_R(0.0), CM_R(1e4),
       "inlet-outlet pressure drop, eq. (25b)", ""),
    FI(NX, "nx", nx, 1, CM_MAX_NX, "elements along the channel", ""),
    FI(NY, "ny", ny, 1, CM_MAX_NY, "elements across the channel", ""),
    FI(NEWTON_ITERS, "newton_iters", newton_iters, 1, CM_FLOW_MAX_NEWTON,
       "Newton iterations per tick (fixed count)", ""),
    FI(CONTINUATION_STEPS, "continuation_steps", continuation_steps, 0,
       CM_FLOW_MAX_CONT, "steps of the continuation on G (sec. 4)", ""),
    MR(DELTA, "delta", crush.delta, "1", CM_R(0.0), CM_R(1e3),
       "crushing rate, eq. (26); 0 = no crushing", ""),
    MR(T_C, "T_c", crush.T_c, "sqrt(h/g)", CM_R(1e-3), CM_R(1e6),
       "representative travel time, eq. (26)", ""),
    MR(UPSILON, "upsilon", crush.upsilon, "1/(rho_b g h)", CM_R(0.0),
       CM_R(1e6), "pressure switch steepness, eq. (26)", ""),
    MR(PSI, "psi", crush.psi, "1/h", CM_R(0.0), CM_R(1e6),
       "position switch steepness, eq. (26)", ""),
    MR(X_CRUSH, "x_crush", crush.x_crush, "h", CM_R(-1e3), CM_R(1e3),
       "start of the crushing zone x < x_crush, eq. (26)", ""),
    MR(C, "c", crush.c, "1", CM_R(0.0), CM_R(1e6),
       "p_crush constant c, eq. (27)", ""),
    MR(E_E, "E_e", crush.E_e, "rho_b g h", CM_R(0.0), CM_R(1e10),
       "Young's modulus, eq. (27)", ""),
    MR(S_C, "s_c", crush.s_c, "h", CM_R(0.0), CM_R(1e3),
       "p_crush constant s_c, eq. (27)", ""),
    MR(LAMBDA_IN, "lambda_in", crush.lambda_in, "h", CM_R(1e-6), CM_R(1.0),
       "particle size at the inlet (grain diameter / inlet gap)", ""),
    MR(DT, "dt", dt, "sqrt(h/g)", CM_R(1e-6), CM_R(1e3),
       "sample period, one tick",
       "Courant number <= cfl_max x CM_SIZE_MAX_SUBSTEPS at the state "
       "(init, set_dt: CM_ERR_DT)"),
    MR(AVG_WINDOW, "avg_to", avg_to, "sqrt(h/g)", CM_R(-1e9), CM_R(1e9),
       "end of the M_2 window", "avg_to >= avg_from"),
    ROW(PH0, "ph0", "rho_b g h",
        "first sample, the p_h of the initial steady state",
        "0 <= ph0 < bound (19) of theta, zeta_s", 0, CM_R(0.0), CM_R(1e6),
        SC_NONE, 0),
    ROW(FLOW, "flow", "", "the 2D parameter set as a whole",
        "accepted by the 2D solver", 0, CM_R(0.0), CM_R(0.0), SC_NONE, 0),
    MR(CFL_MAX, "cfl_max", cfl_max, "1", CM_R(1e-3), CM_R(1e3),
       "largest Courant number of one lambda sub-step (mean element "
       "diameters; a tick takes ceil(Courant / cfl_max) sub-steps)", ""),
    FR(TOL, "tol", tol, "1", CM_R(1e-16), CM_R(1.0),
       "Newton tolerance relative to the gravity load", ""),
    FI(BUBBLES, "bubbles", bubbles, 1, 3,
       "velocity enrichment: 1 b, 2 b and the rotated bubble, 3 b, xi b, "
       "eta b",
       ""),
    FI(CONTINUATION_ITERS, "continuation_iters", continuation_iters, 1,
       CM_FLOW_MAX_NEWTON, "Newton iterations per continuation step", ""),
    FR(TAU_OMEGA_TOP, "tau_omega_top", slip_top.tau_omega, "rho_b g h",
       CM_R(0.0), CM_R(1e3), "top wall slip smoothing stress", ""),
    FR(U_OMEGA_TOP, "u_omega_top", slip_top.u_omega, "sqrt(g h)",
       CM_R(1e-9), CM_R(1e3), "top wall slip smoothing speed", ""),
    MR(AVG_FROM, "avg_from", avg_from, "sqrt(h/g)", CM_R(-1e9), CM_R(1e9),
       "start of the M_2 window", ""),
    MI(REF_POINTS, "ref_points", ref_points, 0, 1,
       "1: p and lambda at the 7 reference points"),
    MI(CONSISTENCY, "consistency", consistency, 0, 1,
       "1: the consistencies (standard deviations)"),
    FR(GRADING, "grading", grading, "1", CM_R(0.0), CM_R(1.0),
       "column grading to the gap, dx ~ h(x)^grading (0 = uniform)", ""),
    FR(WALL_GRADING, "wall_grading", wall_grading, "1", CM_R(0.0), CM_R(1.0),
       "row clustering at the walls (0 = uniform, 1 = cosine)", ""),
    ROW(PREDICTOR, "predictor", "switch",
        "warm start of a tick: 0 last solution, 1 secant in p_h, "
        "2 throughput trend", "", 1,
        CM_R(0.0), CM_R(2.0), SC_FLOW, offsetof(cm_flow_params, predictor)),
    FR(TICK_TOL, "tick_tol", tick_tol, "1", CM_R(1e-16), CM_R(1.0),
       "a tick is ok at ||r|| <= tick_tol r_scale (else degraded)", ""),
    FI(RESCUE_ITERS, "rescue_iters", rescue_iters, 0, CM_FLOW_MAX_RESCUE,
       "more Newton iterations while a tick is above tick_tol", ""),
    FI(QUAD, "quad", quad, 2, 3,
       "Gauss points per direction in an element and on an edge",
       "3 with bubbles = 3"),
    ROW(FEED_K, "feed_K", "count",
        "classes of the feed grading (0: one size, lambda_in)", "", 1,
        CM_R(0.0), CM_R(CM_GRADING_MAX_K), SC_MODEL,
        offsetof(cm_model_params, feed.K)),
    ROW(FEED_SIEVE, "feed_sieve", "h", "a sieve size of the feed grading",
        "d_0 < d_1 < ... < d_K", 0, CM_R(1e-6), CM_R(1.0), SC_NONE, 0),
    ROW(FEED_FRAC, "feed_frac", "1", "a class's mass fraction in the feed",
        "the K fractions sum to 1 within CM_GRADING_SUM_TOL", 0, CM_R(0.0),
        CM_R(1.0), SC_NONE, 0),
    MI(BREAKAGE, "breakage", breakage, 0, 1,
       "0: eq. (26) per class, 1: t10 population balance"),
    MR(T10, "t10", t10, "1", CM_R(0.01), CM_R(0.99),
       "t10 of the breakage function (mode 1): progeny share passing "
       "1/10 of the parent size", ""),
};

const cm_param_info *cm_param_get(int id)
{
    return (id >= 1 && id < CM_PAR_COUNT) ? &rows[id - 1].info : NULL;
}

static int in_range(const cm_param_info *p, real_t v)
{
    return v >= p->lo && v <= p->hi; /* false for NaN */
}

int cm_param_in_range(int id, real_t v)
{
    const cm_param_info *p = cm_param_get(id);
    return p != NULL && in_range(p, v);
}

/* The value of a row's field in the struct at base. */
static real_t row_value(const row *r, const void *base)
{
    const char *at = (const char *)base + r->off;
    if (r->info.is_int) {
        int v;
        memcpy(&v, at, sizeof v);
        return (real_t)v;
    }
    real_t v;
    memcpy(&v, at, sizeof v);
    return v;
}

static int err(int id) { return CM_ERR_PARAM_BASE - id; }

/* The test hook's constant viscosity replaces the rheology rows. */
static int stokes_hook(const cm_flow_params *f)
{
    return f->hook != NULL && f->hook->mu_const > CM_R(0.0);
}

static int rheo_row(int id) { return id >= CM_PAR_ZETA_S && id <= CM_PAR_EPS; }

/* The first row out of range, in id order, of the flow parameters f and,
 * when m is not NULL, the model parameters m; 0 if none. */
static int first_out_of_range(const cm_flow_params *f,
                              const cm_model_params *m)
{
    const int stokes = stokes_hook(f);
    for (int k = 0; k < CM_PAR_COUNT - 1; k++) {
        const row *r = &rows[k];
        const void *base = r->scope == SC_FLOW    ? (const void *)f
                           : r->scope == SC_MODEL ? (const void *)m
                                                  : NULL;
        if (base == NULL || (stokes && rheo_row(r->info.id))) {
            continue;
        }
        if (!in_range(&r->info, row_value(r, base))) {
            return r->info.id;
        }
    }
    return 0;
}

/* The shape rule, attributed to alpha when beta = 0 does not cure it. */
static int shape_fault(const cm_flow_params *f)
{
    if (cm__flow_channel_ok(f)) {
        return 0;
    }
    cm_flow_params b = *f;
    b.channel.tan_beta = CM_R(0.0);
    return cm__flow_channel_ok(&b) ? CM_PAR_BETA : CM_PAR_ALPHA;
}

/* Rules between flow parameters, once every range holds. */
static int flow_rules(const cm_flow_params *f)
{
    if (stokes_hook(f)) {
        if (!(f->hook->mu_const <= CM_REAL_MAX)) {
            return CM_PAR_FLOW;
        }
    } else if (!(f->rheo.zeta_2 > f->rheo.zeta_s)) {
        return CM_PAR_ZETA_2;
    }
    if (f->bubbles == 3 && f->quad != 3) {
        return CM_PAR_QUAD; /* 2 x 2 points leave (xi b, -eta b) free */
    }
    return shape_fault(f);
}

int cm_flow_check(const cm_flow_params *prm)
{
    if (prm == NULL) {
        return CM_ERR_ARG;
    }
    int id = first_out_of_range(prm, NULL);
    id = id ? id : flow_rules(prm);
    return id ? err(id) : CM_OK;
}

int cm_model_check(const cm_model_params *prm)
{
    if (prm == NULL) {
        return CM_ERR_ARG;
    }
    int id = first_out_of_range(&prm->flow, prm);
    id = id ? id : flow_rules(&prm->flow);
    if (!id && !(prm->avg_to >= prm->avg_from)) {
        id = CM_PAR_AVG_TO;
    }
    if (!id && cm_grading_check(&prm->feed) != CM_OK) {
        id = CM_ERR_PARAM_BASE - cm_grading_check(&prm->feed);
    }
    return id ? err(id) : CM_OK;
}

/* ---- the 1D solver's parameters (cm_1d_validate) ---------------------- */
/* Ranges shared with the 2D model, in id order; 0 if all hold. */
static int first_1d_out_of_range(const cm_1d_params *p)
{
    const struct {
        int id;
        real_t v;
    } v[] = {{CM_PAR_THETA, p->theta},         {CM_PAR_ZETA_S, p->rheo.zeta_s},
             {CM_PAR_ZETA_2, p->rheo.zeta_2},   {CM_PAR_I0, p->rheo.I0},
             {CM_PAR_KAPPA, p->rheo.kappa},     {CM_PAR_LAMBDA_IN, p->lambda},
             {CM_PAR_PH0, p->ph}};
    for (size_t k = 0; k < sizeof v / sizeof v[0]; k++) {
        if (!cm_param_in_range(v[k].id, v[k].v)) {
            return v[k].id;
        }
    }
    if (p->rheo.eps != CM_R(0.0) && !cm_param_in_range(CM_PAR_EPS, p->rheo.eps)) {
        return CM_PAR_EPS;
    }
    return 0;
}

/* The slip top uses the top wall's friction and the base rows of the
 * smoothing constants (one wall law); a free surface needs ph = 0. */
static int top_1d_fault(const cm_1d_params *p)
{
    const cm_slip *s = &p->slip;
    if (p->top == CM_TOP_FREE) {
        return p->ph == CM_R(0.0) ? 0 : CM_PAR_PH0;
    }
    if (!cm_param_in_range(CM_PAR_ZETA_W_TOP, s->zeta_w)) {
        return CM_PAR_ZETA_W_TOP;
    }
    if (!cm_param_in_range(CM_PAR_TAU_OMEGA, s->tau_omega)) {
        return CM_PAR_TAU_OMEGA;
    }
    return cm_param_in_range(CM_PAR_U_OMEGA, s->u_omega) ? 0 : CM_PAR_U_OMEGA;
}

int cm_1d_check(const cm_1d_params *prm)
{
    if (prm == NULL || (prm->top != CM_TOP_SLIP && prm->top != CM_TOP_FREE)) {
        return CM_ERR_ARG;
    }
    if (prm->n < 3 || prm->n > CM_1D_MAX_N) {
        return CM_ERR_CAPACITY;
    }
    int id = first_1d_out_of_range(prm);
    id = id ? id : top_1d_fault(prm);
    if (!id && !(prm->rheo.zeta_2 > prm->rheo.zeta_s)) {
        id = CM_PAR_ZETA_2;
    }
    return id ? err(id) : CM_OK;
}
