/*
 * cmd_stress.c - `crusher stress [--cases N] [--seed S] [--t-end T]`:
 * numerical stress test of the soft sensor over the paper's typical
 * parameter ranges (table 2, docs/model.md): L in [2, 4], h_out in
 * [0.04, 0.2], R in [0.64, 1.6], lambda_in in [0.02, 1] (capped at 1),
 * T_c in [6.26, 15], E_e in [1e5, 1e6], theta in [50, 70] deg, stroke
 * pressures around table 2's p_h in [0.92, 1.23].  One case in twenty
 * samples is replaced by a bad reading (NaN, inf or negative).
 *
 * Each case runs the firmware default mesh to t_end and checks the step
 * contract: every output finite, lambda in (0, max(h_out, lambda_in)],
 * bad samples rejected.  Prints one line per case and a summary; exit 1
 * if any contract check failed.  Not a timed test: see `make bench`.
 */
#include "cli.h"
#include "crusher.h"
#include "stress.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static cm_model stress_model;

/* Deterministic generator (64-bit LCG, high bits). */
static double uniform(unsigned long long *s, double lo, double hi)
{
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    return lo + (hi - lo) * (double)(*s >> 11) / 9007199254740992.0;
}

typedef struct {
    double L, h_out, R, lambda_in, T_c, E_e, theta_deg, p_low, p_high;
} stress_case;

static stress_case draw(unsigned long long *s)
{
    stress_case c;
    c.L = uniform(s, 2.0, 4.0);
    c.h_out = uniform(s, 0.04, 0.2);
    c.R = uniform(s, 0.64, 1.6);
    c.lambda_in = uniform(s, 0.02, 1.0);
    c.T_c = uniform(s, 6.26, 15.0);
    c.E_e = pow(10.0, uniform(s, 5.0, 6.0));
    c.theta_deg = uniform(s, 50.0, 70.0);
    c.p_low = uniform(s, 0.7, 0.92);
    c.p_high = uniform(s, 0.92, 1.23);
    return c;
}

static void case_params(const stress_case *c, cm_model_params *p)
{
    cm_model_default_params(p);
    p->flow.theta = (real_t)(c->theta_deg * 3.14159265358979323846 / 180.0);
    p->flow.channel.L = (real_t)c->L;
    p->flow.channel.h_out = (real_t)c->h_out;
    p->crush.lambda_in = (real_t)c->lambda_in;
    p->crush.T_c = (real_t)c->T_c;
    p->crush.E_e = (real_t)c->E_e;
    p->crush.x_crush = (real_t)(2.0 * c->L / 3.0); /* 2 of L = 3 */
    p->avg_from = 0;
    p->avg_to = (real_t)1e9; /* the whole run: the validator's upper bound */
}

static int outputs_ok(const cm_model *m, const cm_outputs *o)
{
    const real_t v[] = {o->Q_out, o->mean_speed, o->speed_consistency,
                        o->lambda_out, o->lambda_out_flux, o->residual,
                        o->slip_base, o->slip_top};
    for (size_t k = 0; k < sizeof v / sizeof v[0]; k++) {
        if (!isfinite(v[k])) {
            return 0;
        }
    }
    real_t hi = m->prm.crush.lambda_in > m->prm.flow.channel.h_out
                    ? m->prm.crush.lambda_in
                    : m->prm.flow.channel.h_out;
    for (int k = 0; k < m->flow.mesh.nnode; k++) {
        if (!(m->flow.lambda[k] > 0) || m->flow.lambda[k] > hi) {
            return 0;
        }
    }
    return 1;
}

typedef struct {
    int ticks, rejected, degraded, bad_accepted, broken;
} stress_count;

static real_t sample(unsigned long long *s, const stress_case *c, double t)
{
    double u = uniform(s, 0.0, 1.0);
    if (u < 0.05) {
        return u < 0.017 ? (real_t)NAN : (u < 0.034 ? (real_t)INFINITY : (real_t)-0.3);
    }
    return cm_stroke_ph((real_t)c->p_low, (real_t)c->p_high, (real_t)c->R,
                        (real_t)t);
}

static void run_case(unsigned long long *s, const stress_case *c,
                     double t_end, stress_count *n)
{
    cm_outputs o;
    int steps = (int)(t_end / (double)stress_model.prm.dt + 0.5);
    for (int k = 1; k <= steps; k++) {
        real_t ph = sample(s, c, (double)k * (double)stress_model.prm.dt);
        int rc = cm_model_step(&stress_model, ph, &o);
        int bad = !isfinite(ph) || ph < 0;
        n->ticks++;
        n->rejected += rc == CM_ERR_SAMPLE;
        n->bad_accepted += bad && rc == CM_OK;
        n->degraded += o.status == CM_STEP_DEGRADED;
        n->broken += !outputs_ok(&stress_model, &o);
    }
}

static int parse_opt(const ct_io *io, int argc, char **argv, int *cases,
                     unsigned long long *seed, double *t_end)
{
    for (int i = 0; i < argc; i += 2) {
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        double x = 0.0;
        if (v == NULL || ct_parse_real(v, &x) != 0) {
            ct_errorf(io, "option '%.40s' needs a decimal number", argv[i]);
            return 0;
        }
        if (strcmp(argv[i], "--cases") == 0 && x >= 1 && x <= 1000) {
            *cases = (int)x;
        } else if (strcmp(argv[i], "--seed") == 0 && x >= 0) {
            *seed = (unsigned long long)x;
        } else if (strcmp(argv[i], "--t-end") == 0 && x > 0 && x <= 1000) {
            *t_end = x;
        } else {
            ct_errorf(io, "bad option '%.40s %.40s'", argv[i], v);
            return 0;
        }
    }
    return 1;
}

void ct_help_stress(FILE *f)
{
    (void)fputs(
        "usage: crusher stress [--cases N] [--seed S] [--t-end T]\n"
        "       crusher stress --scene-seed K [--strokes N] [--set K=V]...\n"
        "       crusher stress --summary FILE [--svg FILE]\n"
        "  Random scenes over the paper's table 2 ranges with 5% bad "
        "samples;\n  checks the step contract (finite outputs, lambda "
        "bounds, rejections).\n  Defaults: 12 cases, seed 1, t_end 5.\n"
        "  --scene-seed K: one scene drawn from seed K over issue 8's "
        "typical\n  ranges (even K) or their edges (odd K), run for N "
        "strokes (default 3)\n  through the key registry; one JSON line "
        "with its outcome class;\n  --set KEY=VALUE (up to 8) applies "
        "after the scene's own keys.\n"
        "  --summary FILE: outcome tables (markdown) of a file of such "
        "lines;\n  --svg FILE adds the figure.  `make stress` runs 10^4 "
        "scenes\n  (docs/reliability.md).\n",
        f);
}

/* The options after --scene-seed K: --strokes N and up to
 * CT_STRESS_MAX_EXTRA --set KEY=VALUE, in any order.  0, or -1. */
static int scene_opts(int argc, char **argv, int *strokes,
                      const char **extra, int *nextra)
{
    for (int i = 2; i < argc; i += 2) {
        if (i + 1 >= argc)
            return -1;
        if (strcmp(argv[i], "--strokes") == 0) {
            if (ct_parse_int(argv[i + 1], strokes) != 0 || *strokes < 1 ||
                *strokes > 100)
                return -1;
        } else if (strcmp(argv[i], "--set") == 0 &&
                   *nextra < CT_STRESS_MAX_EXTRA &&
                   strlen(argv[i + 1]) <= 60) {
            extra[(*nextra)++] = argv[i + 1];
        } else {
            return -1;
        }
    }
    return 0;
}

/* --scene-seed K [--strokes N] [--set KEY=VALUE]... |
 * --summary FILE [--svg FILE] */
static int scene_modes(const ct_io *io, int argc, char **argv)
{
    int seed = 0, strokes = 3, nextra = 0;
    const char *extra[CT_STRESS_MAX_EXTRA];
    const char *svg = NULL;
    if (strcmp(argv[0], "--summary") == 0) {
        if (argc == 2 || (argc == 4 && strcmp(argv[2], "--svg") == 0)) {
            svg = argc == 4 ? argv[3] : NULL;
            return ct_stress_summary(io, argv[1], svg);
        }
        ct_errorf(io, "usage: crusher stress --summary FILE [--svg FILE]");
        return CT_EXIT_USAGE;
    }
    if (argc < 2 || ct_parse_int(argv[1], &seed) != 0 || seed < 0 ||
        scene_opts(argc, argv, &strokes, extra, &nextra) != 0) {
        ct_errorf(io, "usage: crusher stress --scene-seed K (integer >= 0) "
                      "[--strokes N (1 to 100)] [--set KEY=VALUE (at most "
                      "%d, 60 chars each)]...",
                  CT_STRESS_MAX_EXTRA);
        return CT_EXIT_USAGE;
    }
    return ct_stress_scene_run(io, seed, strokes, extra, nextra);
}

int ct_cmd_stress(const ct_io *io, int argc, char **argv)
{
    int cases = 12;
    unsigned long long seed = 1;
    double t_end = 5.0;
    stress_count tot = {0, 0, 0, 0, 0};
    if (argc > 0 && strcmp(argv[0], "--help") == 0) {
        ct_help_stress(io->out);
        return 0;
    }
    if (argc > 0 && (strcmp(argv[0], "--scene-seed") == 0 ||
                     strcmp(argv[0], "--summary") == 0)) {
        return scene_modes(io, argc, argv);
    }
    if (!parse_opt(io, argc, argv, &cases, &seed, &t_end)) {
        return CT_EXIT_USAGE;
    }
    (void)fprintf(io->out, "| case | L | h_out | R | lambda_in | T_c | E_e | "
                           "theta | stroke | ticks | rejected | degraded | "
                           "contract |\n|---|---|---|---|---|---|---|---|---|"
                           "---|---|---|---|\n");
    for (int k = 0; k < cases; k++) {
        stress_case c = draw(&seed);
        cm_model_params p;
        stress_count n = {0, 0, 0, 0, 0};
        case_params(&c, &p);
        int rc = cm_model_init(&stress_model, &p, (real_t)c.p_low);
        if (rc == CM_OK) {
            run_case(&seed, &c, t_end, &n);
        } else {
            n.broken = 1;
        }
        (void)fprintf(io->out, "| %d | %.2f | %.3f | %.2f | %.3f | %.1f | "
                               "%.2g | %.1f | %.2f-%.2f | %d | %d | %d | %s |\n",
                      k, c.L, c.h_out, c.R, c.lambda_in, c.T_c, c.E_e,
                      c.theta_deg, c.p_low, 2 * c.p_high - c.p_low, n.ticks,
                      n.rejected, n.degraded,
                      rc != CM_OK ? "init failed"
                                  : (n.broken || n.bad_accepted ? "BROKEN" : "ok"));
        tot.ticks += n.ticks;
        tot.rejected += n.rejected;
        tot.degraded += n.degraded;
        tot.broken += n.broken + n.bad_accepted;
    }
    (void)fprintf(io->out, "\nstress: %d cases, %d ticks, %d rejected, %d "
                           "degraded, %d contract violations\n",
                  cases, tot.ticks, tot.rejected, tot.degraded, tot.broken);
    return tot.broken ? CT_EXIT_FAIL : 0;
}
