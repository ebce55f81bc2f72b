/*
 * stress_scene.c - `crusher stress --scene-seed K`: one random scene, run
 * for a few strokes, classified, printed as one JSON line (docs/
 * reliability.md).  `make stress` fans 10^4 of these out over processes
 * with xargs -P and `crusher stress --summary` tabulates them.
 *
 * The scene is drawn from seed K alone: family "typical" (even K: every
 * key uniform over the typical ranges of issue 8's table) or "edges" (odd
 * K: every key at the low end, the high end or uniform, a third each).
 * The values go through the key registry as `--set key=value` words, so
 * the CLI's range and cross-key checks apply as to a user; the JSON line
 * holds the words, so `crusher run --set ...` reproduces the scene.
 */
#include "stress.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hal.h"
#include "json.h"
#include "keys.h"
#include "reliability.h"
#include "runner.h"

static cm_model g_model;
static cm_flow g_probe;
static real_t g_lam_tick[CM_FLOW_MAX_NODE];  /* lambda the tick solves with */
static real_t g_lam_first[CM_FLOW_MAX_NODE]; /* that of the 1st degraded   */
static ct_keyset g_keys;

/* ---- the ranges ---------------------------------------------------------- */
typedef struct {
    const char *key;
    double lo, hi;
} range;

/* Issue 8's table of typical values; ph_high is drawn as ph_low + d with
 * d in [0, 0.5] (the last row). */
static const range k_ranges[CT_STRESS_NKEYS] = {
    {"theta_deg", 55.0, 70.0}, {"phi_s_deg", 5.0, 14.0},
    {"phi_w_deg", 15.0, 35.0}, {"phi_2_deg", 70.0, 80.0},
    {"L", 2.0, 4.0},           {"h_out", 0.05, 0.3},
    {"alpha_deg", 0.0, 10.0},  {"beta_deg", 0.0, 10.0},
    {"p_step", 0.2, 0.6},      {"eps", 0.3, 2.0},
    {"I0", 3.0, 30.0},         {"lambda_in", 0.05, 0.3},
    {"R", 0.64, 1.6},          {"ph_low", 0.3, 1.0},
    {"ph_high", 0.0, 0.5},
};

const char *ct_stress_key(int i)
{
    return i >= 0 && i < CT_STRESS_NKEYS ? k_ranges[i].key : "?";
}

double ct_stress_position(const double *v, int i)
{
    const range *r = &k_ranges[i];
    double x = i == CT_STRESS_NKEYS - 1 ? v[i] - v[i - 1] : v[i];
    return (x - r->lo) / (r->hi - r->lo);
}

/* splitmix64: a well-mixed stream from any seed. */
static unsigned long long next_u64(unsigned long long *s)
{
    unsigned long long z = (*s += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

static double unit(unsigned long long *s)
{
    return (double)(next_u64(s) >> 11) / 9007199254740992.0;
}

/* Position in [0, 1] of key i: uniform, or for edges 0 / 1 / uniform. */
static double position(unsigned long long *s, int edges)
{
    double u = unit(s), v = unit(s);
    if (!edges || u >= 2.0 / 3.0)
        return v;
    return u < 1.0 / 3.0 ? 0.0 : 1.0;
}

void ct_stress_draw(long seed, ct_stress_scene *sc)
{
    unsigned long long s = (unsigned long long)seed * 2654435761ULL + 17;
    sc->seed = seed;
    sc->edges = (int)(seed % 2);
    for (int i = 0; i < CT_STRESS_NKEYS; i++) {
        const range *r = &k_ranges[i];
        double x = r->lo + (r->hi - r->lo) * position(&s, sc->edges);
        char text[32];
        (void)snprintf(text, sizeof text, "%.6g", x);
        sc->value[i] = strtod(text, NULL); /* what the word says */
    }
    sc->value[CT_STRESS_NKEYS - 1] += sc->value[CT_STRESS_NKEYS - 2];
    {
        char text[32];
        (void)snprintf(text, sizeof text, "%.6g",
                       sc->value[CT_STRESS_NKEYS - 1]);
        sc->value[CT_STRESS_NKEYS - 1] = strtod(text, NULL);
    }
}

/* ---- the run ---------------------------------------------------------------- */
typedef struct {
    int ticks, ok, degraded, rejected;
    int run, longest_run, first_degraded;
    int non_finite, out_of_bounds;
    double max_speed, max_abs_q, lam_lo, lam_hi;
    double tick_us_max, tick_us_sum;
    double ph_first; /* p_h of the first degraded tick */
    int halved, halvings_max; /* ticks that halved; most in one */
    int tension;     /* degraded ticks whose state has p < 0 (outside
                      * the model, docs/model.md "Tension")             */
} tally;

static void widen(tally *t, double v)
{
    t->lam_lo = v < t->lam_lo ? v : t->lam_lo;
    t->lam_hi = v > t->lam_hi ? v : t->lam_hi;
}

/* Published sizes in (0, max(h_out, lambda_in)] (the size can only
 * fall from its inflow or initial value). */
static int sizes_in_bounds(const cm_model *m, const cm_outputs *o, tally *t)
{
    const cm_model_params *p = &m->prm;
    double hi = (double)(p->crush.lambda_in > p->flow.channel.h_out
                             ? p->crush.lambda_in
                             : p->flow.channel.h_out) * (1.0 + 1e-9);
    double v[2 + CM_REF_POINTS];
    int ok = 1;
    v[0] = (double)o->lambda_out;
    v[1] = (double)o->lambda_out_flux;
    for (int i = 0; i < CM_REF_POINTS; i++)
        v[2 + i] = (double)o->lambda_ref[i];
    for (size_t k = 0; k < sizeof v / sizeof v[0]; k++) {
        widen(t, v[k]);
        ok = ok && v[k] > 0.0 && v[k] <= hi;
    }
    return ok;
}

static void check_outputs(const cm_model *m, const cm_outputs *o, tally *t)
{
    if (!ct_rel_outputs_finite(o)) {
        t->non_finite++;
        return;
    }
    t->out_of_bounds += !sizes_in_bounds(m, o, t);
    if (fabs((double)o->mean_speed) > t->max_speed)
        t->max_speed = fabs((double)o->mean_speed);
    if (fabs((double)o->Q_out) > t->max_abs_q)
        t->max_abs_q = fabs((double)o->Q_out);
}

static void count_status(tally *t, const cm_outputs *o, int k)
{
    const int status = o->status;
    t->ticks++;
    t->halved += o->halvings > 0;
    t->halvings_max = o->halvings > t->halvings_max ? o->halvings
                                                    : t->halvings_max;
    t->tension += status == CM_STEP_DEGRADED && o->tension;
    t->ok += status == CM_STEP_OK;
    t->rejected += status == CM_STEP_REJECTED;
    if (status != CM_STEP_DEGRADED) {
        t->run = 0;
        return;
    }
    t->degraded++;
    t->run++;
    t->longest_run = t->run > t->longest_run ? t->run : t->longest_run;
    if (t->first_degraded == 0)
        t->first_degraded = k;
}

static void run_ticks(const ct_run_keys *rk, int n, tally *t)
{
    for (int k = 1; k <= n; k++) {
        cm_outputs o;
        real_t ph = cm_stroke_ph((real_t)rk->ph_low, (real_t)rk->ph_high,
                                 (real_t)rk->R, (real_t)((double)k * rk->dt));
        const size_t nn = (size_t)g_model.flow.mesh.nnode;
        memcpy(g_lam_tick, g_model.flow.lambda, nn * sizeof(real_t));
        uint64_t t0 = hal_time_us();
        (void)cm_model_step(&g_model, ph, &o);
        double us = (double)(hal_time_us() - t0);
        t->tick_us_sum += us;
        t->tick_us_max = us > t->tick_us_max ? us : t->tick_us_max;
        if (o.status == CM_STEP_DEGRADED && t->first_degraded == 0) {
            t->ph_first = (double)ph;
            memcpy(g_lam_first, g_lam_tick, sizeof g_lam_first);
        }
        count_status(t, &o, k);
        check_outputs(&g_model, &o, t);
    }
}

/* ---- classification and output ------------------------------------------- */
static const char *class_of(int stage, const tally *t, int init_status)
{
    if (stage == 1)
        return "refused_cli";
    if (stage == 2)
        return "refused_init";
    if (t->non_finite > 0)
        return "non_finite";
    if (t->out_of_bounds > 0)
        return "unphysical";
    if (t->tension > 0)
        return "tension"; /* the scene leaves the model at some tick */
    if (init_status != CM_FLOW_CONVERGED || t->degraded > 0)
        return "degraded"; /* a solver shortfall inside the model */
    return "ok";
}

static void init_reason(int code, char *buf, size_t size)
{
    const char *name = cm_param_name(code);
    if (code == CM_ERR_DT)
        (void)snprintf(buf, size, "dt");
    else if (code == CM_ERR_NO_CONVERGENCE)
        (void)snprintf(buf, size, "no steady flow reached");
    else if (code == CM_ERR_NO_STEADY_FLOW)
        (void)snprintf(buf, size, "runaway flow: p_h too low");
    else if (name != NULL)
        (void)snprintf(buf, size, "%s", ct_keys_cli_name(name));
    else
        (void)snprintf(buf, size, "code %d", code);
}

typedef struct {
    const ct_stress_scene *sc;
    int stage;        /* 0 ran, 1 refused by the CLI, 2 refused at init */
    int init_code, init_status, init_iters, nticks;
    double init_res, init_us, t_end;
    double ph_runaway; /* where the flow runs away (NAN: not probed) */
    double ph_runaway_first; /* the same with the first degraded tick's
                              * lambda field (crushed: it runs away sooner) */
    const char *const *extra; /* words applied after the scene's own */
    int nextra;
    char reason[160];
} scene_result;

static void json_line(FILE *f, const scene_result *r, const tally *t)
{
    ct_json j;
    char words[CT_STRESS_NKEYS * 40 + CT_STRESS_MAX_EXTRA * 64] = "";
    size_t len = 0;
    for (int i = 0; i < CT_STRESS_NKEYS; i++)
        len += (size_t)snprintf(words + len, sizeof words - len, "%s=%.6g ",
                                k_ranges[i].key, r->sc->value[i]);
    len += (size_t)snprintf(words + len, sizeof words - len, "t_end=%.10g",
                            r->t_end);
    for (int i = 0; i < r->nextra && len < sizeof words; i++)
        len += (size_t)snprintf(words + len, sizeof words - len, " %.60s",
                                r->extra[i]);
    ct_json_begin(&j, f);
    ct_json_int(&j, "seed", r->sc->seed);
    ct_json_str(&j, "family", r->sc->edges ? "edges" : "typical");
    ct_json_str(&j, "class", class_of(r->stage, t, r->init_status));
    ct_json_str(&j, "reason", r->reason);
    ct_json_int(&j, "init_code", r->init_code);
    ct_json_str(&j, "init_newton", r->stage ? "none"
                                            : ct_flow_status_name(r->init_status));
    ct_json_int(&j, "init_iters", r->init_iters);
    ct_json_num(&j, "init_residual", r->init_res);
    ct_json_num(&j, "init_ms", r->init_us * 1e-3);
    ct_json_num(&j, "ph_runaway", r->ph_runaway);
    ct_json_num(&j, "ph_runaway_first", r->ph_runaway_first);
    ct_json_num(&j, "ph_first_degraded", t->ph_first);
    ct_json_int(&j, "ticks", t->ticks);
    ct_json_int(&j, "ok", t->ok);
    ct_json_int(&j, "degraded", t->degraded);
    ct_json_int(&j, "tension", t->tension);
    ct_json_int(&j, "rejected", t->rejected);
    ct_json_int(&j, "longest_degraded_run", t->longest_run);
    ct_json_int(&j, "halved_ticks", t->halved);
    ct_json_int(&j, "halvings_max", t->halvings_max);
    ct_json_int(&j, "first_degraded_tick", t->first_degraded);
    ct_json_int(&j, "non_finite", t->non_finite);
    ct_json_int(&j, "out_of_bounds", t->out_of_bounds);
    ct_json_num(&j, "max_mean_speed", t->max_speed);
    ct_json_num(&j, "max_abs_Q_out", t->max_abs_q);
    ct_json_num(&j, "lambda_min", t->ticks ? t->lam_lo : NAN);
    ct_json_num(&j, "lambda_max", t->ticks ? t->lam_hi : NAN);
    ct_json_num(&j, "tick_ms_mean",
                t->ticks ? t->tick_us_sum * 1e-3 / t->ticks : NAN);
    ct_json_num(&j, "tick_ms_max", t->tick_us_max * 1e-3);
    for (int i = 0; i < CT_STRESS_NKEYS; i++)
        ct_json_num(&j, k_ranges[i].key, r->sc->value[i]);
    ct_json_str(&j, "set", words);
    ct_json_end(&j);
}

/* The scene's --set words into the registry; the first error line (if
 * any) is kept in r->reason. */
static int apply_scene(const ct_stress_scene *sc, int strokes,
                       scene_result *r)
{
    char *msg = NULL;
    size_t msg_len = 0;
    FILE *err = open_memstream(&msg, &msg_len);
    ct_io io = {NULL, err, "stress"};
    int rc = err ? 0 : CT_EXIT_FAIL;
    ct_keys_bind_2d(&g_keys, &io, 1);
    for (int i = 0; rc == 0 && i < CT_STRESS_NKEYS; i++) {
        char kv[64];
        (void)snprintf(kv, sizeof kv, "%s=%.6g", k_ranges[i].key,
                       sc->value[i]);
        rc = ct_params_set_arg(&g_keys.ps, kv);
    }
    if (rc == 0) {
        char kv[64];
        double dt = g_keys.run.dt;
        double n = (double)strokes / (g_keys.run.R * dt);
        (void)snprintf(kv, sizeof kv, "t_end=%.10g",
                       (n < 1.5 ? 1.0 : (double)lround(n)) * dt);
        rc = ct_params_set_arg(&g_keys.ps, kv);
    }
    for (int i = 0; rc == 0 && i < r->nextra; i++)
        rc = ct_params_set_arg(&g_keys.ps, r->extra[i]);
    r->t_end = g_keys.run.t_end;
    rc = rc ? rc : ct_keys_check_2d(&g_keys);
    if (err) {
        (void)fclose(err);
        (void)snprintf(r->reason, sizeof r->reason, "%s",
                       msg ? msg : "");
        r->reason[strcspn(r->reason, "\n")] = '\0';
        free(msg);
    }
    return rc;
}

/* The p_h below which the scene's flow (lambda = h_out) runs away: the
 * p_h its init's descent reached when aimed at p_h = 0, NAN if that init
 * ended otherwise.  Probed for degraded scenes only (it costs inits). */
static double runaway_ph(const cm_model_params *prm, const real_t *lambda)
{
    int rc = cm_flow_init(&g_probe, &prm->flow, (real_t)0.0, lambda, NULL);
    return rc == CM_ERR_NO_STEADY_FLOW ? (double)g_probe.ph_reached : NAN;
}

int ct_stress_scene_run(const ct_io *io, long seed, int strokes,
                        const char *const *extra, int nextra)
{
    static ct_stress_scene sc;
    static scene_result r;
    tally t = {0,   0,   0,      0,       0,   0,  0,
               0,   0,   0.0,    0.0,     1e300, -1e300, 0.0,
               0.0, NAN, 0,   0,      0};
    cm_model_params prm;
    memset(&r, 0, sizeof r);
    r.ph_runaway = r.ph_runaway_first = NAN;
    r.extra = extra;
    r.nextra = nextra;
    ct_stress_draw(seed, &sc);
    r.sc = &sc;
    r.init_status = CM_FLOW_CONVERGED;
    if (apply_scene(&sc, strokes, &r) != 0) {
        r.stage = 1;
    } else {
        ct_keys_fill_model(&g_keys, &prm);
        if (cm_flow_validate(&prm.flow) != CM_OK) {
            r.stage = 1;
            (void)snprintf(r.reason, sizeof r.reason,
                           "cm_flow_validate refused the shape");
        }
    }
    if (r.stage == 0) {
        uint64_t t0 = hal_time_us();
        r.init_code = cm_model_init(&g_model, &prm,
                                    (real_t)g_keys.run.ph_low);
        r.init_us = (double)(hal_time_us() - t0);
        r.nticks = ct_keys_ticks(&g_keys.run);
    }
    if (r.stage == 0 && r.init_code != CM_OK) {
        r.stage = 2;
        init_reason(r.init_code, r.reason, sizeof r.reason);
        if (r.init_code == CM_ERR_NO_STEADY_FLOW)
            r.ph_runaway = (double)g_model.flow.ph_reached;
    } else if (r.stage == 0) {
        r.init_status = g_model.out.flow_status;
        r.init_iters = g_model.out.newton_iters;
        r.init_res = (double)g_model.out.residual;
        check_outputs(&g_model, &g_model.out, &t);
        run_ticks(&g_keys.run, r.nticks, &t);
        if (strcmp(class_of(0, &t, r.init_status), "degraded") == 0) {
            r.ph_runaway = runaway_ph(&prm, NULL);
            if (t.first_degraded > 0)
                r.ph_runaway_first = runaway_ph(&prm, g_lam_first);
        }
    }
    json_line(io->out, &r, &t);
    return 0;
}
