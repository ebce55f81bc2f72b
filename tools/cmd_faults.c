/*
 * cmd_faults.c - `crusher faults [scene.ini] [--set key=value]...
 * [--settle S] [--after N] [--tol X] [--no-period] [--json] [--svg FILE]`:
 * fault injection in the sample stream (docs/reliability.md).
 *
 * The scene runs S strokes of its stroke (default 60, past the crushing
 * transient's steep part) with the sample guard (guard.h) fed; that state
 * is saved.  From it, the truth (the clean stroke) and, for each fault,
 * two runs of 2 + N strokes (default N = 40): "guarded" (every reading
 * through the guard, the model stepped with the sample it hands back) and
 * "raw" (readings straight to cm_model_step; a missing reading skips the
 * tick).  The faults start 7 ticks into the second stroke:
 *   dropout  10 readings missing
 *   repeat   one stroke of stale readings: every second one repeats the
 *            one before
 *   stuck    one stroke stuck at the reading of its first tick
 *   spike    3 readings of p_h + 0.8, 7 ticks apart
 *   nan      10 NaN readings
 *   step     the stroke's offset rises by 0.3 for good (a process change:
 *            its truth is the clean stroke with the same change)
 * Every tick of every run checks the state (outputs and flow state
 * finite, sizes in bounds).  A stroke is recovered when each of its means
 * (Q_out, M(|u|), M(lambda_out), flux-weighted size) is within X (default
 * 1e-3) relative of the truth's (and, in a second column, 1e-4);
 * "strokes to recover" counts the strokes from the one the fault ended in
 * to the first from which every stroke stays recovered (1: the next
 * stroke is already back).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "guard.h"
#include "json.h"
#include "reliability.h"
#include "runner.h"
#include "svg.h"

enum { OPT_SETTLE, OPT_AFTER, OPT_TOL, OPT_NO_PERIOD, OPT_JSON, OPT_SVG,
       N_OPTS };

static const ct_opt k_opts[N_OPTS] = {
    {"--settle", "S", "strokes run before the faults (default 60)"},
    {"--after", "N", "strokes run after the fault's stroke (default 40)"},
    {"--tol", "X", "relative tolerance of a recovered stroke (default 1e-3)"},
    {"--no-period", NULL,
     "guard without the stroke period: the stand-in is the last good sample, "
     "no level detector"},
    {"--json", NULL, "one JSON line per fault and mode on stdout"},
    {"--svg", "FILE", "deviation of the flux-weighted size, per fault"},
};

enum { F_DROPOUT, F_REPEAT, F_STUCK, F_SPIKE, F_NAN, F_STEP, N_FAULTS };
enum { M_GUARDED, M_RAW, N_MODES };

static const char *const k_fault_names[N_FAULTS] = {
    "dropout", "repeat", "stuck", "spike", "nan", "step"};
static const char *const k_fault_help[N_FAULTS] = {
    "10 readings missing",
    "1 stroke, every 2nd reading repeats the one before",
    "1 stroke stuck at its first reading",
    "3 readings of p_h + 0.8, 7 ticks apart",
    "10 NaN readings",
    "stroke offset +0.3 for good"};
static const char *const k_mode_names[N_MODES] = {"guarded", "raw"};

#define MAX_TICKS 20000
#define MAX_STROKES 1024
#define FAULT_OFFSET 7
#define SPIKE_SIZE 0.8
#define STEP_SIZE 0.3
#define FINE_TOL 1e-4 /* the second recovery column */

/* ---- the runs ----------------------------------------------------------- */
typedef struct {
    int nticks, nstrokes;
    double mean[MAX_STROKES][CT_REL_NQ]; /* stroke means               */
    double flux[MAX_TICKS];              /* per tick (figure)          */
    unsigned flags_seen;                 /* guarded: union of flags    */
    unsigned flag_count[CM_GUARD_NFLAGS];
    int first_flag;                      /* tick offset of the first   */
    int rejected, skipped, corrupt, degraded;
} run_log;

typedef struct {
    ct_keyset k;
    cm_model_params prm;
    int period;       /* ticks per stroke               */
    int settle, after;
    double tol;
    long k0;          /* plant tick of the saved state   */
    int f0;           /* first fault tick, from k0       */
    int no_period;    /* --no-period                      */
    cm_guard_params gp;
} faults_job;

static cm_model g_model, g_saved;
static cm_guard g_guard, g_guard_saved;
static run_log g_truth[2]; /* clean; clean with the step (raw) */
static run_log g_clean;    /* clean, guarded: the false alarms */
static run_log g_runs[N_FAULTS][N_MODES];
static int g_f0; /* the first fault tick (for log_flags) */

/* The truth at tick offset i of a run (the clean stroke, or with the
 * step change). */
static double truth(const faults_job *j, int i, int stepped)
{
    double ph = ct_rel_stroke(&j->k.run, j->k0 + i);
    return stepped && i >= j->f0 ? ph + STEP_SIZE : ph;
}

/* The reading of fault f at tick offset i: 0 when there is none. */
static int reading(const faults_job *j, int f, int i, double *ph)
{
    int d = i - j->f0;
    *ph = truth(j, i, f == F_STEP);
    if (d < 0 || f == F_STEP)
        return 1;
    if (f == F_DROPOUT && d < 10)
        return 0;
    if (f == F_NAN && d < 10)
        *ph = NAN;
    if (f == F_REPEAT && d < j->period && d % 2 == 1)
        *ph = truth(j, i - 1, 0);
    if (f == F_STUCK && d < j->period)
        *ph = truth(j, j->f0, 0);
    if (f == F_SPIKE && d <= 14 && d % 7 == 0)
        *ph = fmin(*ph + SPIKE_SIZE, 0.99 * (double)g_model.ph_hi);
    return 1;
}

static int fault_flags(int f)
{
    static const unsigned want[N_FAULTS] = {
        CM_GUARD_MISSING, CM_GUARD_REPEAT, CM_GUARD_STUCK, CM_GUARD_SPIKE,
        CM_GUARD_INVALID, CM_GUARD_STEP | CM_GUARD_LEVEL};
    return (int)want[f];
}

static void log_flags(run_log *r, unsigned fl, int i, int f)
{
    r->flags_seen |= fl;
    for (int b = 0; b < CM_GUARD_NFLAGS; b++)
        r->flag_count[b] += (fl >> b) & 1u;
    if (r->first_flag < 0 && f >= 0 && (fl & (unsigned)fault_flags(f)))
        r->first_flag = i - g_f0;
}

/* One tick of a run: the reading through the guard or straight in. */
static void tick(const faults_job *j, run_log *r, int f, int mode, int i,
                 ct_rel_acc *acc)
{
    cm_outputs o;
    double ph = 0.0;
    int have = f < 0 ? 1 : reading(j, f, i, &ph);
    if (f < 0)
        ph = truth(j, i, f == -2);
    if (mode == M_GUARDED) {
        real_t out = CM_R(0.0);
        log_flags(r, cm_guard_sample(&g_guard, have, (real_t)ph, &out), i, f);
        ph = (double)out;
        have = 1;
    }
    if (!have) {
        r->skipped++;
        r->flux[i] = (double)g_model.out.lambda_out_flux;
        return;
    }
    (void)cm_model_step(&g_model, (real_t)ph, &o);
    r->rejected += o.status == CM_STEP_REJECTED;
    r->degraded += o.status == CM_STEP_DEGRADED;
    r->corrupt += !ct_rel_outputs_finite(&o) ||
                  !ct_rel_sizes_ok(&g_model, &o) ||
                  !ct_rel_state_finite(&g_model);
    r->flux[i] = (double)o.lambda_out_flux;
    ct_rel_acc_add(acc, &o);
}

/* f: a fault, -1 the clean truth, -2 the truth with the step. */
static void run(const faults_job *j, run_log *r, int f, int mode)
{
    ct_rel_acc acc;
    memset(&acc, 0, sizeof acc);
    memset(r, 0, sizeof *r);
    r->first_flag = -1;
    memcpy(&g_model, &g_saved, sizeof g_model);
    g_guard = g_guard_saved;
    r->nticks = (2 + j->after) * j->period;
    for (int i = 1; i <= r->nticks; i++) {
        tick(j, r, f, mode, i, &acc);
        if (i % j->period == 0)
            (void)ct_rel_acc_take(&acc, r->mean[r->nstrokes++]);
    }
}

/* ---- metrics ------------------------------------------------------------- */
static double deviation(const run_log *r, const run_log *t, int s)
{
    double worst = 0.0;
    for (int q = 0; q < CT_REL_NQ; q++) {
        double d = fabs(r->mean[s][q] - t->mean[s][q]) / fabs(t->mean[s][q]);
        worst = (d > worst || isnan(d)) ? d : worst;
    }
    return worst;
}

/* The stroke (0-based) that holds the fault's last tick. */
static int end_stroke(const faults_job *j, int f)
{
    static const int len[N_FAULTS] = {10, -1, -1, 15, 10, 1};
    int n = len[f] > 0 ? len[f] : j->period;
    return (j->f0 + n - 1 - 1) / j->period;
}

/* Strokes from the fault's end stroke to the first from which all stay
 * within tol; -1 when the run ends first. */
static int recovery(const faults_job *j, const run_log *r, const run_log *t,
                    int f, double tol)
{
    int e = end_stroke(j, f), from = -1;
    for (int s = e + 1; s < r->nstrokes; s++) {
        if (deviation(r, t, s) <= tol) {
            from = from < 0 ? s : from;
        } else {
            from = -1;
        }
    }
    return from < 0 ? -1 : from - e;
}

static double max_deviation(const run_log *r, const run_log *t)
{
    double worst = 0.0;
    for (int s = 0; s < r->nstrokes; s++) {
        double d = deviation(r, t, s);
        worst = (d > worst || isnan(d)) ? d : worst;
    }
    return worst;
}

/* Strokes until a run stays within tol of its own last stroke. */
static int settle_strokes(const faults_job *j, const run_log *r, int e)
{
    int from = -1;
    for (int s = e + 1; s < r->nstrokes; s++) {
        double worst = 0.0;
        for (int q = 0; q < CT_REL_NQ; q++) {
            double last = r->mean[r->nstrokes - 1][q];
            double d = fabs(r->mean[s][q] - last) / fabs(last);
            worst = d > worst ? d : worst;
        }
        from = worst <= j->tol ? (from < 0 ? s : from) : -1;
    }
    return from < 0 ? -1 : from - e;
}

/* ---- report --------------------------------------------------------------- */
static void flag_text(const run_log *r, char *buf, size_t size)
{
    size_t len = 0;
    buf[0] = '\0';
    for (int b = 0; b < CM_GUARD_NFLAGS && len < size; b++)
        if (r->flag_count[b] > 0)
            len += (size_t)snprintf(buf + len, size - len, "%s%s %u",
                                    len ? ", " : "", cm_guard_flag_name(b),
                                    r->flag_count[b]);
    if (len == 0)
        (void)snprintf(buf, size, "none");
}

static void recovery_text(int rec, char *buf, size_t size)
{
    if (rec < 0)
        (void)snprintf(buf, size, "not within the run");
    else
        (void)snprintf(buf, size, "%d", rec);
}

static const run_log *truth_of(int f) { return &g_truth[f == F_STEP]; }

static void table_row(FILE *out, const faults_job *j, int f)
{
    const run_log *g = &g_runs[f][M_GUARDED], *r = &g_runs[f][M_RAW];
    const run_log *t = truth_of(f);
    char flags[200], rg[32], rr[32], fg[32], fr[32];
    flag_text(g, flags, sizeof flags);
    recovery_text(recovery(j, g, t, f, j->tol), rg, sizeof rg);
    recovery_text(recovery(j, r, t, f, j->tol), rr, sizeof rr);
    recovery_text(recovery(j, g, t, f, FINE_TOL), fg, sizeof fg);
    recovery_text(recovery(j, r, t, f, FINE_TOL), fr, sizeof fr);
    (void)fprintf(out,
                  "| %s | %s | %s | %d | %d / %d | %d / %d | %d / %d | %.2g / "
                  "%.2g | %s / %s | %s / %s |\n",
                  k_fault_names[f], k_fault_help[f], flags, g->first_flag,
                  g->corrupt, r->corrupt, g->degraded, r->degraded,
                  r->rejected, r->skipped,
                  max_deviation(g, t), max_deviation(r, t), rg, rr, fg, fr);
}

static void report(FILE *out, const faults_job *j)
{
    char clean[200];
    flag_text(&g_clean, clean, sizeof clean);
    (void)fprintf(out,
                  "faults: %d strokes of %d ticks settled; each run %d "
                  "strokes, faults from tick %d of stroke 2; tolerance "
                  "%.3g\nclean stroke through the guard: flags %s, largest "
                  "stroke-mean deviation %.2g\n\n",
                  j->settle, j->period, 2 + j->after, FAULT_OFFSET, j->tol,
                  clean, max_deviation(&g_clean, &g_truth[0]));
    (void)fprintf(out,
                  "| fault | injected | guard flags (ticks) | first flag "
                  "[ticks after start] | corrupt ticks guarded / raw | "
                  "degraded ticks guarded / raw | raw: refused / skipped | "
                  "largest stroke-mean deviation "
                  "guarded / raw | strokes to recover (tol) guarded / raw | "
                  "strokes to recover (1e-4) guarded / raw |\n"
                  "|---|---|---|---|---|---|---|---|---|---|\n");
    for (int f = 0; f < N_FAULTS; f++)
        table_row(out, j, f);
    {
        char s[32];
        recovery_text(settle_strokes(j, &g_truth[1], end_stroke(j, F_STEP)),
                      s, sizeof s);
        (void)fprintf(out, "\nstep: the clean stroke with the same change "
                           "settles into its new cycle in %s strokes.\n",
                      s);
    }
}

static void json_rows(FILE *out, const faults_job *j)
{
    for (int f = 0; f < N_FAULTS; f++) {
        for (int m = 0; m < N_MODES; m++) {
            const run_log *r = &g_runs[f][m];
            ct_json js;
            ct_json_begin(&js, out);
            ct_json_str(&js, "fault", k_fault_names[f]);
            ct_json_str(&js, "mode", k_mode_names[m]);
            ct_json_int(&js, "flags", (long)r->flags_seen);
            ct_json_int(&js, "first_flag", r->first_flag);
            ct_json_int(&js, "corrupt", r->corrupt);
            ct_json_int(&js, "degraded", r->degraded);
            ct_json_int(&js, "refused", r->rejected);
            ct_json_int(&js, "skipped", r->skipped);
            ct_json_num(&js, "max_deviation",
                        max_deviation(r, truth_of(f)));
            ct_json_int(&js, "recovery_strokes",
                        recovery(j, r, truth_of(f), f, j->tol));
            ct_json_int(&js, "recovery_strokes_1e-4",
                        recovery(j, r, truth_of(f), f, FINE_TOL));
            ct_json_end(&js);
        }
    }
}

/* ---- figure: one panel per fault ------------------------------------------ */
static int figure(const ct_io *io, const faults_job *j, const char *path)
{
    static double x[MAX_TICKS], dev[N_MODES][MAX_TICKS];
    ct_svg sv;
    FILE *fp = ct_out_open(io, path);
    const double pw = 420.0, ph = 260.0;
    if (!fp)
        return CT_EXIT_FAIL;
    ct_svg_begin(&sv, fp, 3 * pw, 2 * ph);
    for (int f = 0; f < N_FAULTS; f++) {
        const run_log *t = truth_of(f);
        ct_plot p;
        int n = g_runs[f][0].nticks;
        ct_plot_init(&p);
        for (int i = 0; i < n; i++) {
            x[i] = (double)(i + 1) / j->period;
            for (int m = 0; m < N_MODES; m++)
                dev[m][i] = 100.0 * (g_runs[f][m].flux[i + 1] -
                                     t->flux[i + 1]) / t->flux[i + 1];
        }
        (void)ct_plot_add(&p, x, dev[M_RAW], n, "raw");
        (void)ct_plot_add(&p, x, dev[M_GUARDED], n, "guarded");
        p.title = k_fault_names[f];
        p.subtitle = k_fault_help[f];
        p.xlabel = "stroke";
        p.ylabel = "size vs truth [%]";
        p.legend = f == 0 ? CT_LEGEND_TOP_RIGHT : CT_LEGEND_NONE;
        p.font = 11.0;
        p.grid = 1;
        /* drawn now: the next panel refills x and dev */
        int row = f / 3;
        ct_plot_draw(&p, &sv, (f % 3) * pw, row * ph, pw, ph);
    }
    ct_svg_end(&sv);
    return ct_out_close(io, fp, path, 0) == 0 ? 0 : CT_EXIT_FAIL;
}

/* ---- command ---------------------------------------------------------------- */
static void help_text(FILE *f)
{
    (void)fputs(
        "usage: crusher faults [scene.ini] [--set key=value]... [--settle S] "
        "[--after N] [--tol X] [--no-period] [--json] [--svg FILE]\n\n"
        "Fault injection in the sample stream: dropout, repeated and stuck\n"
        "readings, spikes, a NaN burst and a step change of the stroke, each\n"
        "run through the sample guard (guard.h) and straight into the model.\n"
        "Reports the guard's flags, state checks, the largest deviation of\n"
        "the stroke means from the truth and the strokes to recover.\n\n",
        f);
    ct_opts_help(k_opts, N_OPTS, f);
    (void)fputs("\nKeys: those of `crusher run` (t_end is ignored).\n", f);
}

void ct_help_faults(FILE *f) { help_text(f); }

static int int_opt(const ct_io *io, const ct_args *a, int o, int lo, int hi,
                   int *v)
{
    if (!a->given[o])
        return 0;
    if (ct_parse_int(a->value[o], v) != 0 || *v < lo || *v > hi) {
        ct_errorf(io, "bad value for '%s': '%s' (integer in [%d, %d])",
                  k_opts[o].name, a->value[o], lo, hi);
        return CT_EXIT_USAGE;
    }
    return 0;
}

static int parse_options(const ct_io *io, const ct_args *a, faults_job *j)
{
    j->settle = 60;
    j->after = 40;
    j->tol = 1e-3;
    j->no_period = a->given[OPT_NO_PERIOD];
    if (int_opt(io, a, OPT_SETTLE, 0, 100000, &j->settle) != 0 ||
        int_opt(io, a, OPT_AFTER, 1, MAX_STROKES - 2, &j->after) != 0)
        return CT_EXIT_USAGE;
    if (a->given[OPT_TOL] &&
        (ct_parse_real(a->value[OPT_TOL], &j->tol) != 0 || !(j->tol > 0.0))) {
        ct_errorf(io, "bad value for '--tol': '%s' (number > 0)",
                  a->value[OPT_TOL]);
        return CT_EXIT_USAGE;
    }
    return 0;
}

/* Init, settle with the guard, save. */
static int prepare(const ct_io *io, faults_job *j)
{
    real_t ph0 = (real_t)ct_rel_stroke(&j->k.run, 0);
    int rc = cm_model_init(&g_model, &j->prm, ph0);
    if (rc != CM_OK)
        return ct_run_init_error(io, rc, &j->prm, "ph_low", (double)ph0,
                                 (double)g_model.flow.ph_reached);
    j->period = ct_keys_stroke_ticks(&j->k.run);
    if ((2 + j->after) * j->period >= MAX_TICKS) {
        ct_errorf(io, "runs of %d ticks exceed %d: fewer --after strokes",
                  (2 + j->after) * j->period, MAX_TICKS);
        return CT_EXIT_USAGE;
    }
    cm_guard_params_for_stroke(&j->gp, (real_t)j->k.run.ph_low,
                               (real_t)j->k.run.ph_high, (real_t)j->k.run.R,
                               (real_t)j->k.run.dt, g_model.ph_hi);
    if (j->no_period)
        j->gp.period_ticks = 0;
    if (cm_guard_init(&g_guard, &j->gp, ph0) != CM_OK) {
        ct_errorf(io, "the sample guard refused its parameters");
        return CT_EXIT_USAGE;
    }
    j->k0 = (long)j->settle * j->period;
    for (long k = 1; k <= j->k0; k++) {
        cm_outputs o;
        real_t out = CM_R(0.0);
        (void)cm_guard_sample(&g_guard, 1,
                              (real_t)ct_rel_stroke(&j->k.run, k), &out);
        (void)cm_model_step(&g_model, out, &o);
    }
    memcpy(&g_saved, &g_model, sizeof g_saved);
    g_guard_saved = g_guard;
    j->f0 = j->period + FAULT_OFFSET;
    g_f0 = j->f0;
    return 0;
}

static void run_all(const ct_io *io, const faults_job *j)
{
    run(j, &g_truth[0], -1, M_RAW);
    run(j, &g_truth[1], -2, M_RAW);
    run(j, &g_clean, -1, M_GUARDED);
    for (int f = 0; f < N_FAULTS; f++) {
        (void)fprintf(io->err ? io->err : stderr, "crusher: faults: %s\n",
                      k_fault_names[f]);
        for (int m = 0; m < N_MODES; m++)
            run(j, &g_runs[f][m], f, m);
    }
}

int ct_cmd_faults(const ct_io *io, int argc, char **argv)
{
    static faults_job j;
    static ct_args a;
    int rc = 0;
    memset(&j, 0, sizeof j);
    ct_keys_bind_2d(&j.k, io, 1);
    rc = ct_args_parse(io, k_opts, N_OPTS, 1, argc, argv, &a);
    if (rc != 0 || a.help) {
        if (a.help)
            help_text(io->out);
        return rc;
    }
    rc = parse_options(io, &a, &j);
    rc = rc ? rc : ct_rel_load(io, &j.k, &a, &j.prm);
    rc = rc ? rc : prepare(io, &j);
    if (rc != 0)
        return rc;
    run_all(io, &j);
    report(a.given[OPT_JSON] ? io->err : io->out, &j);
    if (a.given[OPT_JSON])
        json_rows(io->out, &j);
    if (a.given[OPT_SVG] && figure(io, &j, a.value[OPT_SVG]) != 0)
        return CT_EXIT_FAIL;
    return 0;
}
