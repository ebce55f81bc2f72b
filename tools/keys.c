/* keys.c - key tables and their translation into solver parameters. */
#include "keys.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#define INC CT_LIM_INCL
#define EXC CT_LIM_EXCL
#define NON CT_LIM_NONE

/* A key with its own range, and one whose range is the library
 * parameter's (cm_param_get: firmware_model/param_table.c), converted
 * from the key's units by conv. */
#define REAL(field, def, lok, lo, hik, hi, help)                          \
    {#field, CT_KEY_REAL, def, lok, lo, hik, hi, NULL,                    \
     offsetof(ct_phys_keys, field), help, 0, CT_CONV_NONE}
#define LREAL(field, def, lib, conv, help)                                \
    {#field, CT_KEY_REAL, def, NON, 0.0, NON, 0.0, NULL,                  \
     offsetof(ct_phys_keys, field), help, CM_PAR_##lib, CT_CONV_##conv}

/* Defaults: the paper's figure 9 (theta 55, phi_s 14, phi_w 60, phi_2 75)
 * with docs/model.md's lambda, kappa and I0, which the paper leaves out. */
static const ct_key k_phys[] = {
    LREAL(theta_deg, 55.0, THETA, DEG, "base inclination theta [deg]"),
    LREAL(phi_s_deg, 14.0, ZETA_S, TAN_DEG,
          "static friction angle, zeta_s = tan(phi_s) [deg]"),
    LREAL(phi_w_deg, 60.0, ZETA_W_BASE, TAN_DEG,
          "wall friction angle, zeta_w = tan(phi_w) [deg]"),
    LREAL(phi_2_deg, 75.0, ZETA_2, TAN_DEG,
          "limiting friction angle, zeta_2 = tan(phi_2) > zeta_s [deg]"),
    LREAL(ph, 0.25, PH0, NONE,
          "applied pressure p_h (1D: at the top wall y = 1; 2D: eq. 25a/b)"),
    LREAL(lambda, 0.1, LAMBDA_IN, NONE, "particle size lambda"),
    LREAL(kappa, 0.7, KAPPA, NONE,
          "packing fraction kappa in I = |gdot| lambda sqrt(kappa/p)"),
    LREAL(I0, 0.279, I0, NONE, "inertial number constant I_0"),
    LREAL(eps, 0.0, EPS, ZERO_OR,
          "regularisation epsilon of eq. (2); 0 = unregularised (1D only)"),
    LREAL(u_omega, 1e-3, U_OMEGA, NONE, "slip smoothing speed u_omega"),
    LREAL(tau_omega, 1e-6, TAU_OMEGA, NONE,
          "slip smoothing stress tau_omega"),
};

const ct_key_group ct_group_phys = {
    "Material, wall and load keys", k_phys,
    (int)(sizeof k_phys / sizeof k_phys[0])};

static const char *const k_top_names[] = {"slip", "free", NULL};

static const ct_key k_oned[] = {
    {"top", CT_KEY_CHOICE, 0.0, NON, 0.0, NON, 0.0, k_top_names,
     offsetof(ct_oned_keys, top),
     "top boundary: slip (slip law under ph) or free (free surface, ph = 0)",
     0, CT_CONV_NONE},
    {"n", CT_KEY_INT, 201.0, INC, 3.0, INC, (double)CM_1D_MAX_N, NULL,
     offsetof(ct_oned_keys, n), "grid points across the channel (capacity "
     "CM_1D_MAX_N)", 0, CT_CONV_NONE},
};

const ct_key_group ct_group_oned = {
    "1D solver keys", k_oned, (int)(sizeof k_oned / sizeof k_oned[0])};

double ct_deg2rad(double deg)
{
    return deg * (3.14159265358979323846 / 180.0);
}

double ct_zeta_of_deg(double deg)
{
    return tan(ct_deg2rad(deg));
}

cm_rheo ct_keys_rheo(const ct_phys_keys *k)
{
    cm_rheo r;
    r.zeta_s = (real_t)ct_zeta_of_deg(k->phi_s_deg);
    r.zeta_2 = (real_t)ct_zeta_of_deg(k->phi_2_deg);
    r.I0 = (real_t)k->I0;
    r.kappa = (real_t)k->kappa;
    r.eps = (real_t)k->eps;
    return r;
}

cm_slip ct_keys_slip(const ct_phys_keys *k, double phi_w_deg)
{
    cm_slip s;
    s.zeta_w = (real_t)ct_zeta_of_deg(phi_w_deg);
    s.tau_omega = (real_t)k->tau_omega;
    s.u_omega = (real_t)k->u_omega;
    return s;
}

void ct_keys_fill_1d(const ct_phys_keys *k, const ct_oned_keys *o,
                     cm_1d_params *prm)
{
    prm->theta = (real_t)ct_deg2rad(k->theta_deg);
    prm->rheo = ct_keys_rheo(k);
    prm->slip = ct_keys_slip(k, k->phi_w_deg);
    prm->top = o->top == 1 ? CM_TOP_FREE : CM_TOP_SLIP;
    prm->ph = prm->top == CM_TOP_FREE ? (real_t)0 : (real_t)k->ph;
    prm->lambda = (real_t)k->lambda;
    prm->n = o->n;
}

/* ---- library checks, reported with the CLI's key names --------------- */
/* The CLI key behind a library parameter name, per command family. */
static const char *const map_2d[][2] = {
    {"theta", "theta_deg"},          {"zeta_s", "phi_s_deg"},
    {"zeta_2", "phi_2_deg"},         {"zeta_w_base", "phi_w_base_deg"},
    {"zeta_w_top", "phi_w_top_deg"}, {"tau_omega_base", "tau_omega"},
    {"tau_omega_top", "tau_omega"},  {"u_omega_base", "u_omega"},
    {"u_omega_top", "u_omega"},      {"alpha", "alpha_deg"},
    {"beta", "beta_deg"},            {"ph0", "ph_low"},
    {NULL, NULL}};
static const char *const map_1d[][2] = {
    {"theta", "theta_deg"},       {"zeta_s", "phi_s_deg"},
    {"zeta_2", "phi_2_deg"},      {"zeta_w_top", "phi_w_deg"},
    {"tau_omega_base", "tau_omega"}, {"u_omega_base", "u_omega"},
    {"ph0", "ph"},                {"lambda_in", "lambda"},
    {NULL, NULL}};

static const char *cli_name(const char *const (*map)[2], const char *fw)
{
    for (size_t i = 0; map[i][0] != NULL; i++)
        if (strcmp(map[i][0], fw) == 0)
            return map[i][1];
    return fw;
}

/* One line for a library code CM_ERR_PARAM_BASE - id: the CLI key and
 * value, and the library's range (in key units) or rule.  CT_EXIT_USAGE. */
static int reject_code(const ct_params *ps, int code, int oned)
{
    const cm_param_info *p = cm_param_get(CM_ERR_PARAM_BASE - code);
    const char *key = NULL;
    const ct_key *k = NULL;
    char v[40], why[240];
    if (p == NULL) {
        ct_errorf(ps->io, "parameter set refused: %s", cm_strerror(code));
        return CT_EXIT_USAGE;
    }
    key = cli_name(oned ? map_1d : map_2d, p->name);
    k = ct_params_find(ps, key);
    if (k == NULL) {
        ct_errorf(ps->io, "bad parameter '%s' (%s)", p->name, cm_strerror(code));
        return CT_EXIT_USAGE;
    }
    double x = ct_params_value(ps, key);
    (void)snprintf(v, sizeof v, "%.10g", x);
    double lib = ct_key_to_lib(k, x);
    if (!(fabs(lib) <= (double)CM_REAL_MAX) ||
        !cm_param_in_range(p->id, (real_t)lib)) {
        ct_key tmp = *k;
        char range[160];
        tmp.conv = tmp.conv == CT_CONV_ZERO_OR ? CT_CONV_NONE : tmp.conv;
        ct_key_describe_range(&tmp, range, sizeof range);
        (void)snprintf(why, sizeof why, "must be %s here", range);
    } else {
        (void)snprintf(why, sizeof why, "rule: %s", p->rule);
    }
    return ct_params_reject(ps, key, v, why);
}

int ct_keys_check_1d(const ct_params *ps, const cm_1d_params *prm)
{
    int rc = cm_1d_check(prm);
    if (rc == CM_OK)
        return 0;
    if (rc <= CM_ERR_PARAM_BASE)
        return reject_code(ps, rc, 1);
    ct_errorf(ps->io, "parameter set refused by the 1D solver: %s",
              cm_strerror(rc));
    return CT_EXIT_USAGE;
}

int ct_keys_check_oned(const ct_params *ps, const ct_phys_keys *k,
                       const ct_oned_keys *o)
{
    char v[40];
    if (o->top != 1 || k->ph == 0.0 ||
        ct_params_origin(ps, "ph") == CT_FROM_DEFAULT)
        return 0;
    (void)snprintf(v, sizeof v, "%.10g", k->ph);
    return ct_params_reject(ps, "ph", v, "must be 0 with top=free");
}

/* ===================================================================== */
/* 2D commands                                                            */
/* ===================================================================== */
#define FLIB(field, kind, def, lib, conv, help)                          \
    {#field, kind, (double)(def), NON, 0.0, NON, 0.0, NULL,                \
     offsetof(ct_flow_keys, field), help, CM_PAR_##lib, CT_CONV_##conv}
#define FREAL(field, def, lib, conv, help)                                \
    FLIB(field, CT_KEY_REAL, def, lib, conv, help)
#define FINT(field, def, lib, help) FLIB(field, CT_KEY_INT, def, lib, NONE, help)
#define RREAL(field, def, lok, lo, hik, hi, help)                         \
    {#field, CT_KEY_REAL, def, lok, lo, hik, hi, NULL,                    \
     offsetof(ct_run_keys, field), help, 0, CT_CONV_NONE}
#define RLIB(field, def, lib, help)                                       \
    {#field, CT_KEY_REAL, def, NON, 0.0, NON, 0.0, NULL,                  \
     offsetof(ct_run_keys, field), help, CM_PAR_##lib, CT_CONV_NONE}

/* Defaults: the reference scene (docs/model.md: table 3 and the values
 * the paper leaves out); mesh and Newton defaults from config.h. */
static const ct_key k_flow[] = {
    FREAL(L, 3.0, L, NONE, "channel length L: outlet at x = 0, inlet at x = L"),
    FREAL(h_out, 0.1, H_OUT, NONE,
          "outlet gap h(0); the inlet gap h(L) = 1 is the length scale"),
    FREAL(alpha_deg, 0.0, ALPHA, TAN_DEG,
          "outlet wall slope, h'(0) = tan(alpha) [deg] (eq. 22)"),
    FREAL(beta_deg, 0.0, BETA, TAN_DEG,
          "inlet wall slope, h'(L) = tan(beta) [deg] (eq. 22)"),
    FREAL(p_step, 0.4, P_STEP, NONE,
          "inlet-outlet pressure drop p_step, eq. (25b)"),
    FREAL(phi_w_base_deg, 25.0, ZETA_W_BASE, TAN_DEG,
          "base wall (y = 0) friction angle [deg]; unset: phi_w_deg"),
    FREAL(phi_w_top_deg, 25.0, ZETA_W_TOP, TAN_DEG,
          "top wall (y = h(x)) friction angle [deg]; unset: phi_w_deg"),
    FINT(nx, CM_HOST_DEFAULT_NX, NX, "elements along the channel"),
    FINT(ny, CM_HOST_DEFAULT_NY, NY, "elements across the channel"),
    FREAL(grading, (double)CM_FLOW_DEFAULT_GRADING, GRADING, NONE,
          "column grading to the gap: dx ~ h(x)^grading (0 = uniform)"),
    FREAL(wall_grading, (double)CM_FLOW_DEFAULT_WALL_GRADING, WALL_GRADING,
          NONE, "row clustering at the walls (0 = uniform, 1 = cosine)"),
    FINT(bubbles, CM_FLOW_DEFAULT_BUBBLES, BUBBLES,
         "velocity enrichment: 3 (b, xi b, eta b), 2 (b, rotated), 1 (paper)"),
    FINT(quad, CM_FLOW_DEFAULT_QUAD, QUAD,
         "Gauss points per direction: 3, or 2 (bubbles 1 or 2 only)"),
    FINT(newton_iters, CM_FLOW_DEFAULT_NEWTON_ITERS, NEWTON_ITERS,
         "Newton iterations per solve (fixed count)"),
    FINT(rescue_iters, CM_FLOW_DEFAULT_RESCUE_ITERS, RESCUE_ITERS,
         "more Newton iterations while a tick is above tick_tol (at most)"),
    FINT(predictor, CM_FLOW_DEFAULT_PREDICTOR, PREDICTOR,
         "tick start: 0 last solution, 1 secant in p_h, 2 throughput trend"),
    FINT(continuation_steps, CM_FLOW_DEFAULT_CONT_STEPS, CONTINUATION_STEPS,
         "steps of the continuation on G = (alpha,beta,h_out,p_step,Lambda)"),
};

const ct_key_group ct_group_flow = {
    "Channel, wall and 2D solver keys", k_flow,
    (int)(sizeof k_flow / sizeof k_flow[0])};

static const ct_key k_run[] = {
    RLIB(ph_low, 0.7, PH0,
         "stroke p_low: p_h(t) = p_low + (p_high-p_low)(1+sin(2piRt-pi/2))"),
    RLIB(ph_high, 1.2, PH0,
         "stroke p_high (eq. 25c): NOT the maximum, p_h peaks at "
         "2 p_high - p_low"),
    RREAL(R, 1.0, EXC, 0.0, INC, 1e3, "stroke frequency R (eq. 25c)"),
    RLIB(dt, 0.05, DT, "sample period (one tick)"),
    RREAL(t_end, 75.0, EXC, 0.0, NON, 0.0,
          "end time: round(t_end/dt) ticks after the init at t = 0"),
    RLIB(avg_from, 59.0, AVG_FROM, "start of the M_2 window"),
    RLIB(avg_to, 75.0, AVG_TO, "end of the M_2 window (>= avg_from)"),
    RLIB(lambda_in, 0.1, LAMBDA_IN,
         "particle size at the inlet; unset: h_out"),
    RLIB(s_c, 1e-4, S_C, "p_crush constant s_c, eq. (27)"),
    RLIB(c, 0.0278, C, "p_crush constant c, eq. (27)"),
    RLIB(E_e, 1e5, E_E, "Young's modulus E_e, eq. (27)"),
    RLIB(delta, 4.5, DELTA, "crushing rate delta, eq. (26); 0 = no crushing"),
    RLIB(T_c, 7.0, T_C, "travel time T_c, eq. (26)"),
    RLIB(upsilon, 10.0, UPSILON,
         "pressure switch steepness Upsilon, eq. (26)"),
    RLIB(psi, 0.630957344480193, PSI,
         "position switch steepness psi = 10^-0.2, eq. (26)"),
    RLIB(x_crush, 2.0, X_CRUSH, "crushing zone x < x_crush, eq. (26)"),
    RLIB(tick_tol, (double)CM_MODEL_DEFAULT_TICK_TOL, TICK_TOL,
         "a tick is ok when the flow residual <= tick_tol * r_scale"),
    RLIB(cfl_max, 1.0, CFL_MAX,
         "largest Courant number of one lambda sub-step; the init "
         "refuses dt beyond cfl_max x CM_SIZE_MAX_SUBSTEPS"),
};

const ct_key_group ct_group_run = {
    "Stroke, crushing and time keys", k_run,
    (int)(sizeof k_run / sizeof k_run[0])};

#define FDK(field, kind, def, lo, hi, help)                               \
    {"feed_" #field, kind, (double)(def), INC, lo, INC, hi, NULL,         \
     offsetof(ct_feed_keys, field), help, 0, CT_CONV_NONE}
static const char *const k_feed_laws[] = {"none", "table", "rosin_rammler",
                                          "ggs", NULL};
static const char *const k_breakage[] = {"paper", "t10", NULL};

static const ct_key k_feed[] = {
    {"feed", CT_KEY_CHOICE, 0.0, NON, 0.0, NON, 0.0, k_feed_laws,
     offsetof(ct_feed_keys, law),
     "feed grading: none (one size lambda_in), table (feed_sieves and "
     "feed_passing), rosin_rammler or ggs on feed_classes sieves",
     0, CT_CONV_NONE},
    FDK(classes, CT_KEY_INT, 8, 1.0, (double)CM_GRADING_MAX_K,
        "size classes of a law (capacity CM_GRADING_MAX_K)"),
    FDK(top, CT_KEY_REAL, 0.2, 1e-6, 1.0,
        "top sieve of a law's series d_k = top ratio^(k - K) [h]"),
    FDK(ratio, CT_KEY_REAL, 1.4142135623730951, 1.0001, 16.0,
        "sieve ratio of a law's series (sqrt 2)"),
    FDK(x63, CT_KEY_REAL, 0.1, 1e-6, 1.0,
        "Rosin-Rammler size x63: P(d) = 1 - exp(-(d/x63)^n) [h]"),
    FDK(n_rr, CT_KEY_REAL, 2.0, 0.01, 100.0, "Rosin-Rammler uniformity n"),
    FDK(dmax, CT_KEY_REAL, 0.2, 1e-6, 1.0,
        "Gates-Gaudin-Schuhmann size: P(d) = (d/dmax)^m [h]"),
    FDK(m, CT_KEY_REAL, 1.0, 0.01, 100.0, "Gates-Gaudin-Schuhmann slope m"),
    FDK(sieves, CT_KEY_LIST, 0, 1e-6, 1.0,
        "table: increasing sieve sizes d_0..d_K [h]"),
    FDK(passing, CT_KEY_LIST, 0, 0.0, 100.0,
        "table: cumulative % passing each sieve (the last 100)"),
    {"breakage", CT_KEY_CHOICE, 0.0, NON, 0.0, NON, 0.0, k_breakage,
     offsetof(ct_feed_keys, breakage),
     "paper: each class follows eq. (26); t10: population balance", 0,
     CT_CONV_NONE},
    {"t10", CT_KEY_REAL, 0.2, NON, 0.0, NON, 0.0, NULL,
     offsetof(ct_feed_keys, t10),
     "t10 of the breakage function (breakage = t10)", CM_PAR_T10,
     CT_CONV_NONE},
    {"gap_mm", CT_KEY_REAL, 200.0, INC, 1e-3, INC, 1e5, NULL,
     offsetof(ct_feed_keys, gap_mm),
     "the inlet gap h in mm: the grading outputs in mm", 0, CT_CONV_NONE},
};

const ct_key_group ct_group_feed = {
    "Feed grading keys (docs/grading.md)", k_feed,
    (int)(sizeof k_feed / sizeof k_feed[0])};

/* Table 3 of the paper for the material keys shared with profile1d. */
static void reference_defaults(ct_params *ps)
{
    static const struct {
        const char *name;
        double v;
    } d[] = {{"theta_deg", 65.0}, {"phi_s_deg", 8.0}, {"phi_w_deg", 25.0},
             {"phi_2_deg", 75.0}, {"ph", 1.2},        {"lambda", 0.1},
             {"kappa", 0.7},      {"I0", 10.0},       {"eps", 1.0},
             {"u_omega", 1e-1},   {"tau_omega", 1e-4}};
    for (size_t i = 0; i < sizeof d / sizeof d[0]; i++)
        (void)ct_params_set_default(ps, d[i].name, d[i].v);
}

void ct_keys_firmware_mesh(ct_keyset *k)
{
    k->flow.nx = CM_FLOW_DEFAULT_NX;
    k->flow.ny = CM_FLOW_DEFAULT_NY;
}

void ct_keys_bind_2d(ct_keyset *k, const ct_io *io, int with_run)
{
    ct_params_init(&k->ps, io);
    (void)ct_params_add(&k->ps, &ct_group_phys, &k->phys);
    (void)ct_params_add(&k->ps, &ct_group_flow, &k->flow);
    if (with_run) {
        (void)ct_params_add(&k->ps, &ct_group_run, &k->run);
        (void)ct_params_add(&k->ps, &ct_group_feed, &k->feed);
    }
    (void)ct_params_add(&k->ps, &ct_group_oned, &k->oned);
    k->with_run = with_run;
    reference_defaults(&k->ps);
}

static int explicit_key(const ct_keyset *k, const char *name)
{
    return ct_params_origin(&k->ps, name) > CT_FROM_DEFAULT;
}

double ct_keys_phi_w_base(const ct_keyset *k)
{
    return explicit_key(k, "phi_w_base_deg") ? k->flow.phi_w_base_deg
                                             : k->phys.phi_w_deg;
}

double ct_keys_phi_w_top(const ct_keyset *k)
{
    return explicit_key(k, "phi_w_top_deg") ? k->flow.phi_w_top_deg
                                            : k->phys.phi_w_deg;
}

double ct_keys_lambda(const ct_keyset *k)
{
    return explicit_key(k, "lambda") ? k->phys.lambda : k->flow.h_out;
}

double ct_keys_lambda_in(const ct_keyset *k)
{
    return explicit_key(k, "lambda_in") ? k->run.lambda_in : k->flow.h_out;
}

int ct_keys_ticks(const ct_run_keys *r)
{
    double q = r->t_end / r->dt;
    if (!(q < (double)CT_RUN_MAX_TICKS + 0.5))
        return CT_RUN_MAX_TICKS + 1; /* too many: rejected by the check */
    return (int)lround(q);
}

int ct_keys_stroke_ticks(const ct_run_keys *r)
{
    double q = 1.0 / (r->R * r->dt);
    if (!(q < 1e9))
        return 1000000000;
    return q < 1.5 ? 1 : (int)lround(q);
}

static int reject_num(const ct_params *ps, const char *key, double v,
                      const char *why)
{
    char text[40];
    (void)snprintf(text, sizeof text, "%.10g", v);
    return ct_params_reject(ps, key, text, why);
}

/* What only the CLI knows: the stroke generator and the run length. */
static int check_run(const ct_keyset *k)
{
    const ct_run_keys *r = &k->run;
    char why[120];
    int n = ct_keys_ticks(r);
    if (r->ph_high < r->ph_low) {
        (void)snprintf(why, sizeof why, "must be >= ph_low = %.10g",
                       r->ph_low);
        return reject_num(&k->ps, "ph_high", r->ph_high, why);
    }
    if (n < 1 || n > CT_RUN_MAX_TICKS) {
        (void)snprintf(why, sizeof why,
                       "round(t_end/dt) must be in [1, %d], dt = %.10g",
                       CT_RUN_MAX_TICKS, r->dt);
        return reject_num(&k->ps, "t_end", r->t_end, why);
    }
    return 0;
}

int ct_keys_feed(const ct_keyset *k, cm_grading *g)
{
    const ct_feed_keys *f = &k->feed;
    real_t s[CT_LIST_MAX], p[CT_LIST_MAX];
    memset(g, 0, sizeof *g);
    switch (f->law) {
    case CT_FEED_TABLE:
        if (f->sieves.n != f->passing.n)
            return CM_ERR_PARAM_BASE - CM_PAR_FEED_K;
        for (int i = 0; i < f->sieves.n; i++) {
            s[i] = (real_t)f->sieves.v[i];
            p[i] = (real_t)f->passing.v[i];
        }
        return cm_grading_from_table(g, f->sieves.n, s, p);
    case CT_FEED_RR:
        return cm_grading_rosin_rammler(g, f->classes, (real_t)f->top,
                                        (real_t)f->ratio, (real_t)f->x63,
                                        (real_t)f->n_rr);
    case CT_FEED_GGS:
        return cm_grading_ggs(g, f->classes, (real_t)f->top, (real_t)f->ratio,
                              (real_t)f->dmax, (real_t)f->m);
    default: return CM_OK;
    }
}

/* The feed's refusal, named by the keys behind it. */
static int check_feed(const ct_keyset *k)
{
    cm_grading g;
    int rc = ct_keys_feed(k, &g);
    const int table = k->feed.law == CT_FEED_TABLE;
    const char *key = NULL;
    char v[40];
    if (rc == CM_OK)
        return 0;
    if (rc == CM_ERR_PARAM_BASE - CM_PAR_FEED_K) {
        key = table ? "feed_sieves" : "feed_classes";
        (void)snprintf(v, sizeof v, "%d values", table ? k->feed.sieves.n
                                                       : k->feed.classes);
        return ct_params_reject(&k->ps, key, v,
                                table ? "feed_sieves and feed_passing "
                                        "need 2 to 17 values each, as many"
                                      : "must be in [1, 16]");
    }
    key = rc == CM_ERR_PARAM_BASE - CM_PAR_FEED_SIEVE
              ? (table ? "feed_sieves" : "feed_top")
              : (table ? "feed_passing" : "feed");
    (void)snprintf(v, sizeof v, "%s", table ? "(list)" : "(law)");
    return ct_params_reject(&k->ps, key, v,
                            rc == CM_ERR_PARAM_BASE - CM_PAR_FEED_SIEVE
                                ? "sieves must increase, within [1e-6, 1]"
                                : "cumulative % passing must not decrease "
                                  "and must end at 100");
}

int ct_keys_check_2d(const ct_keyset *k)
{
    cm_model_params prm;
    int rc = 0;
    if (k->with_run && check_feed(k) != 0)
        return CT_EXIT_USAGE;
    if (k->with_run) {
        ct_keys_fill_model(k, &prm);
        rc = cm_model_check(&prm);
    } else {
        ct_keys_fill_flow(k, &prm.flow);
        rc = cm_flow_check(&prm.flow);
    }
    if (rc != CM_OK)
        return reject_code(&k->ps, rc, 0);
    return k->with_run ? check_run(k) : 0;
}

void ct_keys_note_ignored(const ct_keyset *k)
{
    static const char *const always[] = {"top", "n"};
    static const char *const in_run[] = {"ph", "lambda"};
    for (size_t i = 0; i < sizeof always / sizeof always[0]; i++)
        if (explicit_key(k, always[i]))
            ct_errorf(k->ps.io, "note: key '%s' has no effect in 2D "
                                "(accepted for script compatibility)",
                      always[i]);
    for (size_t i = 0; k->with_run && i < sizeof in_run / sizeof in_run[0];
         i++)
        if (explicit_key(k, in_run[i]))
            ct_errorf(k->ps.io, "note: key '%s' has no effect here (p_h "
                                "comes from the stroke or the trace, "
                                "lambda starts at h_out)",
                      in_run[i]);
}

void ct_keys_fill_flow(const ct_keyset *k, cm_flow_params *prm)
{
    const ct_flow_keys *f = &k->flow;
    cm_flow_default_params(prm);
    prm->theta = (real_t)ct_deg2rad(k->phys.theta_deg);
    prm->rheo = ct_keys_rheo(&k->phys);
    prm->slip_base = ct_keys_slip(&k->phys, ct_keys_phi_w_base(k));
    prm->slip_top = ct_keys_slip(&k->phys, ct_keys_phi_w_top(k));
    prm->channel.L = (real_t)f->L;
    prm->channel.h_out = (real_t)f->h_out;
    prm->channel.tan_alpha = (real_t)tan(ct_deg2rad(f->alpha_deg));
    prm->channel.tan_beta = (real_t)tan(ct_deg2rad(f->beta_deg));
    prm->p_step = (real_t)f->p_step;
    prm->nx = f->nx;
    prm->ny = f->ny;
    prm->grading = (real_t)f->grading;
    prm->wall_grading = (real_t)f->wall_grading;
    prm->bubbles = f->bubbles;
    prm->quad = f->quad;
    prm->newton_iters = f->newton_iters;
    prm->predictor = f->predictor;
    prm->rescue_iters = f->rescue_iters;
    prm->continuation_steps = f->continuation_steps;
}

void ct_keys_fill_model(const ct_keyset *k, cm_model_params *prm)
{
    const ct_run_keys *r = &k->run;
    cm_model_default_params(prm);
    ct_keys_fill_flow(k, &prm->flow);
    prm->crush.delta = (real_t)r->delta;
    prm->crush.T_c = (real_t)r->T_c;
    prm->crush.upsilon = (real_t)r->upsilon;
    prm->crush.psi = (real_t)r->psi;
    prm->crush.x_crush = (real_t)r->x_crush;
    prm->crush.c = (real_t)r->c;
    prm->crush.E_e = (real_t)r->E_e;
    prm->crush.s_c = (real_t)r->s_c;
    prm->crush.lambda_in = (real_t)ct_keys_lambda_in(k);
    prm->dt = (real_t)r->dt;
    prm->flow.tick_tol = (real_t)r->tick_tol;
    prm->cfl_max = (real_t)r->cfl_max;
    prm->avg_from = (real_t)r->avg_from;
    prm->avg_to = (real_t)r->avg_to;
    (void)ct_keys_feed(k, &prm->feed); /* checked by ct_keys_check_2d */
    prm->breakage = k->feed.breakage;
    prm->t10 = (real_t)k->feed.t10;
}

const char *ct_keys_cli_name(const char *fw_name)
{
    return fw_name ? cli_name(map_2d, fw_name) : "?";
}
