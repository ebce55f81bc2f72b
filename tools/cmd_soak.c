/*
 * cmd_soak.c - `crusher soak [scene.ini] [--set key=value]... [--ticks N]
 * [--settle S] [--tol X] [--json] [--svg FILE]`: a long run of the stroke
 * (default 10^6 ticks of the reference scene, docs/reliability.md).
 *
 * Every tick: the published outputs finite, the sizes within (0, max(h_out,
 * lambda_in)], the flow state finite.  Every stroke: the means of Q_out,
 * M(|u|), M(lambda_out) and the flux-weighted size.  After the crushing
 * transient (S strokes, default 300) the first 20 stroke means are the
 * reference; drift is the largest relative deviation of a later stroke
 * mean from it, and the least-squares trend over the soak.  Pass: no
 * non-finite value, no size out of bounds, no rejected sample, drift and
 * trend below X (default 1e-6).  Exit 0 pass, 1 fail, 2 bad input.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "hal.h"
#include "json.h"
#include "reliability.h"
#include "runner.h"
#include "svg.h"

enum { OPT_TICKS, OPT_SETTLE, OPT_TOL, OPT_JSON, OPT_SVG, N_OPTS };

static const ct_opt k_opts[N_OPTS] = {
    {"--ticks", "N", "ticks to run (default 1000000; 1 to 100000000)"},
    {"--settle", "S",
     "strokes of the crushing transient before the reference (default 300)"},
    {"--tol", "X", "largest relative drift that passes (default 1e-6)"},
    {"--json", NULL, "print only one JSON line on stdout"},
    {"--svg", "FILE", "stroke-mean deviation from the reference over time"},
};

#define REF_STROKES 20
#define NPLOT 2000 /* points of the figure (bucket maxima) */

static cm_model g_model;

typedef struct {
    long ticks, strokes, stroke_ticks;
    long ok, degraded, rejected, non_finite, out_of_bounds, bad_state;
    long settle;
    double ref[CT_REL_NQ];     /* mean of the reference strokes   */
    int nref;
    double max_dev[CT_REL_NQ]; /* relative, over later strokes    */
    long max_dev_stroke[CT_REL_NQ];
    double sx, sxx, sy[CT_REL_NQ], sxy[CT_REL_NQ]; /* trend sums  */
    long ntrend;
    double trend[CT_REL_NQ];   /* relative change over the soak   */
    double tick_us_max, tick_us_sum;
    long bucket;               /* strokes per figure point        */
    int nplot;
    double plot_x[NPLOT], plot_y[CT_REL_NQ][NPLOT];
} soak_state;

static soak_state g_s;

/* ---- per stroke --------------------------------------------------------- */
static void reference_stroke(soak_state *s, const double *mean)
{
    for (int q = 0; q < CT_REL_NQ; q++)
        s->ref[q] += mean[q] / REF_STROKES;
    s->nref++;
}

static void plot_point(soak_state *s, long k, const double *dev)
{
    int i = (int)((k - s->settle - REF_STROKES) / s->bucket);
    if (i < 0 || i >= NPLOT)
        return;
    if (i >= s->nplot) {
        s->nplot = i + 1;
        s->plot_x[i] = (double)k;
        for (int q = 0; q < CT_REL_NQ; q++)
            s->plot_y[q][i] = 1e-16; /* floor of the log axis */
    }
    for (int q = 0; q < CT_REL_NQ; q++)
        if (dev[q] > s->plot_y[q][i])
            s->plot_y[q][i] = dev[q];
}

static void later_stroke(soak_state *s, long k, const double *mean)
{
    double dev[CT_REL_NQ];
    /* the sums on centred data: strokes from the first one here, means
     * as differences from the reference (no cancellation) */
    double x = (double)(k - s->settle - REF_STROKES - 1);
    s->ntrend++;
    s->sx += x;
    s->sxx += x * x;
    for (int q = 0; q < CT_REL_NQ; q++) {
        dev[q] = fabs(mean[q] - s->ref[q]) / fabs(s->ref[q]);
        if (!(dev[q] <= s->max_dev[q])) { /* NaN counts as the worst */
            s->max_dev[q] = dev[q];
            s->max_dev_stroke[q] = k;
        }
        s->sy[q] += mean[q] - s->ref[q];
        s->sxy[q] += x * (mean[q] - s->ref[q]);
    }
    plot_point(s, k, dev);
}

static void stroke_done(soak_state *s, ct_rel_acc *acc)
{
    double mean[CT_REL_NQ];
    long k = ++s->strokes;
    if (!ct_rel_acc_take(acc, mean) || k <= s->settle)
        return;
    if (s->nref < REF_STROKES)
        reference_stroke(s, mean);
    else
        later_stroke(s, k, mean);
}

/* Least-squares slope of the stroke means, times the strokes spanned,
 * relative to the reference. */
static void finish_trend(soak_state *s)
{
    double n = (double)s->ntrend;
    double den = n * s->sxx - s->sx * s->sx;
    for (int q = 0; q < CT_REL_NQ; q++) {
        double slope = den > 0.0 ? (n * s->sxy[q] - s->sx * s->sy[q]) / den
                                 : 0.0;
        s->trend[q] = fabs(slope) * n / fabs(s->ref[q]);
    }
}

/* ---- per tick ------------------------------------------------------------- */
static void check_tick(soak_state *s, const cm_outputs *o)
{
    s->ok += o->status == CM_STEP_OK;
    s->degraded += o->status == CM_STEP_DEGRADED;
    s->rejected += o->status == CM_STEP_REJECTED;
    s->non_finite += !ct_rel_outputs_finite(o);
    s->out_of_bounds += !ct_rel_sizes_ok(&g_model, o);
    s->bad_state += !ct_rel_state_finite(&g_model);
}

static void progress(const ct_io *io, long k, long n, uint64_t t0)
{
    if (n < 1000 || (k * 10) / n == ((k - 1) * 10) / n)
        return;
    (void)fprintf(io->err ? io->err : stderr,
                  "crusher: soak: %3ld%% (tick %ld of %ld, %.0f s)\n",
                  (k * 100) / n, k, n,
                  (double)(hal_time_us() - t0) * 1e-6);
}

static void run_soak(const ct_io *io, const ct_run_keys *rk, soak_state *s)
{
    ct_rel_acc acc;
    uint64_t t_start = hal_time_us();
    memset(&acc, 0, sizeof acc);
    for (long k = 1; k <= s->ticks; k++) {
        cm_outputs o;
        real_t ph = (real_t)ct_rel_stroke(rk, k);
        uint64_t t0 = hal_time_us();
        (void)cm_model_step(&g_model, ph, &o);
        double us = (double)(hal_time_us() - t0);
        s->tick_us_sum += us;
        s->tick_us_max = us > s->tick_us_max ? us : s->tick_us_max;
        check_tick(s, &o);
        ct_rel_acc_add(&acc, &o);
        if (k % s->stroke_ticks == 0)
            stroke_done(s, &acc);
        progress(io, k, s->ticks, t_start);
    }
    finish_trend(s);
}

/* ---- report ------------------------------------------------------------------ */
static int passed(const soak_state *s, double tol)
{
    int ok = s->non_finite == 0 && s->out_of_bounds == 0 &&
             s->bad_state == 0 && s->rejected == 0 &&
             s->nref == REF_STROKES;
    for (int q = 0; q < CT_REL_NQ; q++)
        ok = ok && s->max_dev[q] <= tol && s->trend[q] <= tol;
    return ok;
}

static void report(FILE *f, const soak_state *s, double tol, int pass)
{
    (void)fprintf(f,
                  "soak: %ld ticks (%ld strokes of %ld ticks): %ld ok, %ld "
                  "degraded, %ld rejected; non-finite outputs %ld, sizes out "
                  "of bounds %ld, non-finite states %ld; tick mean %.3f ms, "
                  "worst %.3f ms\n",
                  s->ticks, s->strokes, s->stroke_ticks, s->ok, s->degraded,
                  s->rejected, s->non_finite, s->out_of_bounds, s->bad_state,
                  s->tick_us_sum * 1e-3 / (double)s->ticks,
                  s->tick_us_max * 1e-3);
    (void)fprintf(f, "reference: strokes %ld..%ld; drift over strokes %ld.."
                     "%ld:\n\n| stroke mean | reference | largest relative "
                     "deviation | at stroke | trend over the soak |\n"
                     "|---|---|---|---|---|\n",
                  s->settle + 1, s->settle + REF_STROKES,
                  s->settle + REF_STROKES + 1, s->strokes);
    for (int q = 0; q < CT_REL_NQ; q++)
        (void)fprintf(f, "| %s | %.10g | %.3g | %ld | %.3g |\n",
                      ct_rel_q_names[q], s->ref[q], s->max_dev[q],
                      s->max_dev_stroke[q], s->trend[q]);
    (void)fprintf(f, "\nsoak: %s (tolerance %.3g)\n", pass ? "PASS" : "FAIL",
                  tol);
}

static void report_json(FILE *f, const soak_state *s, int pass)
{
    ct_json j;
    char key[64];
    ct_json_begin(&j, f);
    ct_json_int(&j, "ticks", s->ticks);
    ct_json_int(&j, "strokes", s->strokes);
    ct_json_int(&j, "ok", s->ok);
    ct_json_int(&j, "degraded", s->degraded);
    ct_json_int(&j, "rejected", s->rejected);
    ct_json_int(&j, "non_finite", s->non_finite);
    ct_json_int(&j, "out_of_bounds", s->out_of_bounds);
    ct_json_int(&j, "bad_state", s->bad_state);
    for (int q = 0; q < CT_REL_NQ; q++) {
        (void)snprintf(key, sizeof key, "drift_%s", ct_rel_q_names[q]);
        ct_json_num(&j, key, s->max_dev[q]);
        (void)snprintf(key, sizeof key, "trend_%s", ct_rel_q_names[q]);
        ct_json_num(&j, key, s->trend[q]);
    }
    ct_json_num(&j, "tick_ms_mean", s->tick_us_sum * 1e-3 / (double)s->ticks);
    ct_json_num(&j, "tick_ms_max", s->tick_us_max * 1e-3);
    ct_json_str(&j, "result", pass ? "pass" : "fail");
    ct_json_end(&j);
}

static int figure(const ct_io *io, const soak_state *s, const char *path)
{
    static char sub[200];
    ct_plot p;
    ct_plot_init(&p);
    for (int q = 0; q < CT_REL_NQ; q++)
        (void)ct_plot_add(&p, s->plot_x, s->plot_y[q], s->nplot,
                          ct_rel_q_names[q]);
    (void)snprintf(sub, sizeof sub, "%ld ticks; largest deviation of each "
                                    "stroke mean from strokes %ld-%ld, per "
                                    "%ld strokes (floor 1e-16)",
                   s->ticks, s->settle + 1, s->settle + REF_STROKES,
                   s->bucket);
    p.title = "Soak: stroke means against the reference strokes";
    p.subtitle = sub;
    p.xlabel = "stroke";
    p.ylabel = "relative deviation";
    p.logy = 1;
    p.grid = 1;
    p.legend = CT_LEGEND_TOP_RIGHT;
    return ct_plot_write(&p, path, 800, 420, io);
}

/* ---- command ------------------------------------------------------------------ */
static void help_text(FILE *f, const ct_params *ps)
{
    (void)fputs(
        "usage: crusher soak [scene.ini] [--set key=value]... [--ticks N] "
        "[--settle S] [--tol X] [--json] [--svg FILE]\n\n"
        "A long run of the stroke generator (eq. 25c): every tick checks the\n"
        "published outputs (finite), the sizes (within (0, max(h_out,\n"
        "lambda_in)]) and the flow state (finite); every stroke's means of\n"
        "Q_out, M(|u|), M(lambda_out) and the flux-weighted size are\n"
        "compared with the 20 strokes after the transient (drift) and fitted\n"
        "by a line (trend).  t_end is ignored.  Exit 0 pass, 1 fail.\n\n",
        f);
    ct_opts_help(k_opts, N_OPTS, f);
    (void)fputs("\nKeys: those of `crusher run`.\n", f);
    (void)ps;
}

void ct_help_soak(FILE *f)
{
    static ct_keyset k;
    ct_io io = {f, stderr, "soak"};
    ct_keys_bind_2d(&k, &io, 1);
    help_text(f, &k.ps);
}

static int parse_options(const ct_io *io, const ct_args *a, soak_state *s,
                         double *tol)
{
    int v = 0;
    s->ticks = 1000000;
    s->settle = 300;
    *tol = 1e-6;
    if (a->given[OPT_TICKS] &&
        (ct_parse_int(a->value[OPT_TICKS], &v) != 0 || v < 1 ||
         v > 100000000)) {
        ct_errorf(io, "bad value for '--ticks': '%s' (integer in [1, 1e8])",
                  a->value[OPT_TICKS]);
        return CT_EXIT_USAGE;
    }
    s->ticks = a->given[OPT_TICKS] ? v : s->ticks;
    if (a->given[OPT_SETTLE] &&
        (ct_parse_int(a->value[OPT_SETTLE], &v) != 0 || v < 0)) {
        ct_errorf(io, "bad value for '--settle': '%s' (integer >= 0)",
                  a->value[OPT_SETTLE]);
        return CT_EXIT_USAGE;
    }
    s->settle = a->given[OPT_SETTLE] ? v : s->settle;
    if (a->given[OPT_TOL] &&
        (ct_parse_real(a->value[OPT_TOL], tol) != 0 || !(*tol > 0.0))) {
        ct_errorf(io, "bad value for '--tol': '%s' (number > 0)",
                  a->value[OPT_TOL]);
        return CT_EXIT_USAGE;
    }
    return 0;
}

int ct_cmd_soak(const ct_io *io, int argc, char **argv)
{
    static ct_keyset k;
    static ct_args a;
    cm_model_params prm;
    double tol = 0.0;
    soak_state *s = &g_s;
    int rc = 0;
    FILE *lines = NULL;
    memset(s, 0, sizeof *s);
    ct_keys_bind_2d(&k, io, 1);
    rc = ct_args_parse(io, k_opts, N_OPTS, 1, argc, argv, &a);
    if (rc != 0 || a.help) {
        if (a.help)
            help_text(io->out, &k.ps);
        return rc;
    }
    rc = parse_options(io, &a, s, &tol);
    rc = rc ? rc : ct_rel_load(io, &k, &a, &prm);
    if (rc != 0)
        return rc;
    rc = cm_model_init(&g_model, &prm, (real_t)ct_rel_stroke(&k.run, 0));
    if (rc != CM_OK)
        return ct_run_init_error(io, rc, &prm, "ph_low", k.run.ph_low,
                                 (double)g_model.flow.ph_reached);
    s->stroke_ticks = ct_keys_stroke_ticks(&k.run);
    s->bucket = s->ticks / s->stroke_ticks / NPLOT + 1;
    check_tick(s, &g_model.out); /* the init state is published too */
    s->ok = s->degraded = 0;
    run_soak(io, &k.run, s);
    {
        int pass = passed(s, tol);
        lines = a.given[OPT_JSON] ? io->err : io->out;
        report(lines, s, tol, pass);
        if (a.given[OPT_JSON])
            report_json(io->out, s, pass);
        if (a.given[OPT_SVG] && figure(io, s, a.value[OPT_SVG]) != 0)
            return CT_EXIT_FAIL;
        return pass ? 0 : CT_EXIT_FAIL;
    }
}
