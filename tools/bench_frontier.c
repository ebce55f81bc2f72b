/*
 * bench_frontier.c - `crusher bench frontier RUNS.csv COUNTS.csv [--svg F]`:
 * the time-dependent error-cost frontier of the shipped tick (issue 7).
 *
 * tools/frontier.sh runs every candidate configuration through the five
 * frontier scenes with `crusher run --json` (RUNS.csv) and counts its
 * instructions per tick on the Cortex-M target under QEMU (COUNTS.csv).
 * This command compares each candidate's M_2 means with those of the
 * candidate labelled "ref" (the converged run) scene by scene, prints one
 * markdown row per candidate and marks the Pareto set of each target: no
 * other candidate on that target is both cheaper (worst instructions per
 * tick) and more accurate (worst relative error of Q_out, M(|u|) and the
 * flux-weighted lambda_out).
 *
 *   RUNS.csv   label,scene,Q,U,Lf,sL,degraded,not_ok,ms_per_tick
 *   COUNTS.csv label,target,init,median,worst,model_bytes[,wcet]
 *
 * worst is the worst tick without line-search halvings (every rescue
 * done, tick_tol=1e-16): the Pareto cost.  wcet, when given, is the WCET
 * probe's count (tools/qemu/count.sh -W: every halving too), printed as
 * the "worst case" column.
 */
#include "bench_frontier.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "svg.h"
#include "util.h"

#define FR_MAX_CAND 64
#define FR_MAX_SCENE 8
#define FR_LABEL 48

typedef struct {
    double q, u, lf, sl, ms;
    long degraded, not_ok;
    int have;
} fr_run;

typedef struct {
    fr_run run[FR_MAX_SCENE];
    double init, median, worst, bytes; /* instructions, bytes */
    double wcet;                       /* WCET probe, 0: none   */
    double err[4];                     /* worst over scenes, % */
    double err_max;                    /* of Q, U, Lf           */
    long not_ok;                       /* worst over scenes     */
    int have_count;
    int pareto;
    char label[FR_LABEL];
    char target[8];
} fr_cand;

static fr_cand g_cand[FR_MAX_CAND];
static char g_scene[FR_MAX_SCENE][FR_LABEL];
static int g_ncand, g_nscene;

static int cand_index(const char *label)
{
    for (int i = 0; i < g_ncand; i++) {
        if (strcmp(g_cand[i].label, label) == 0) {
            return i;
        }
    }
    if (g_ncand >= FR_MAX_CAND) {
        return -1;
    }
    (void)snprintf(g_cand[g_ncand].label, FR_LABEL, "%s", label);
    return g_ncand++;
}

static int scene_index(const char *name)
{
    for (int i = 0; i < g_nscene; i++) {
        if (strcmp(g_scene[i], name) == 0) {
            return i;
        }
    }
    if (g_nscene >= FR_MAX_SCENE) {
        return -1;
    }
    (void)snprintf(g_scene[g_nscene], FR_LABEL, "%s", name);
    return g_nscene++;
}

/* A CSV number; NaN when the field is not one. */
static double num(const char *f)
{
    char *end = NULL;
    double v = strtod(f, &end);
    return end != f && *end == '\0' ? v : NAN;
}

/* A CSV count; -1 when the field is not one. */
static long count_of(const char *f)
{
    char *end = NULL;
    long v = strtol(f, &end, 10);
    return end != f && *end == '\0' ? v : -1L;
}

/* Split line at commas into at most n fields; returns the count. */
static int split(char *line, char **f, int n)
{
    int k = 0;
    char *save = NULL;
    for (char *t = strtok_r(line, ",\n\r", &save); t && k < n;
         t = strtok_r(NULL, ",\n\r", &save)) {
        f[k++] = t;
    }
    return k;
}

static int read_runs(const ct_io *io, const char *path)
{
    FILE *fp = fopen(path, "r");
    char line[512], *f[9];
    if (fp == NULL) {
        ct_errorf(io, "cannot read '%s'", path);
        return CT_EXIT_FAIL;
    }
    while (fgets(line, sizeof line, fp)) {
        if (line[0] == '#' || split(line, f, 9) != 9) {
            continue;
        }
        int c = cand_index(f[0]);
        int s = scene_index(f[1]);
        if (c < 0 || s < 0) {
            continue;
        }
        fr_run *r = &g_cand[c].run[s];
        r->q = num(f[2]);
        r->u = num(f[3]);
        r->lf = num(f[4]);
        r->sl = num(f[5]);
        r->degraded = count_of(f[6]);
        r->not_ok = count_of(f[7]);
        r->ms = num(f[8]);
        r->have = isfinite(r->q) && r->q > 0.0;
    }
    (void)fclose(fp);
    return 0;
}

static int read_counts(const ct_io *io, const char *path)
{
    FILE *fp = fopen(path, "r");
    char line[512], *f[7];
    if (fp == NULL) {
        ct_errorf(io, "cannot read '%s'", path);
        return CT_EXIT_FAIL;
    }
    while (fgets(line, sizeof line, fp)) {
        const int nf = line[0] == '#' ? 0 : split(line, f, 7);
        if (nf != 6 && nf != 7) {
            continue;
        }
        int c = cand_index(f[0]);
        if (c < 0) {
            continue;
        }
        fr_cand *k = &g_cand[c];
        (void)snprintf(k->target, sizeof k->target, "%s", f[1]);
        k->init = num(f[2]);
        k->median = num(f[3]);
        k->worst = num(f[4]);
        k->bytes = num(f[5]);
        k->wcet = nf == 7 ? num(f[6]) : 0.0;
        k->have_count = k->worst > 0.0;
    }
    (void)fclose(fp);
    return 0;
}

static double rel_pct(double v, double ref)
{
    return 100.0 * fabs(v - ref) / fabs(ref);
}

/* Worst errors over the scenes against the reference; a scene that did
 * not run (failed init) counts as an infinite error. */
static void errors(fr_cand *k, const fr_cand *ref)
{
    k->err[0] = k->err[1] = k->err[2] = k->err[3] = 0.0;
    k->not_ok = 0;
    for (int s = 0; s < g_nscene; s++) {
        const fr_run *r = &k->run[s], *o = &ref->run[s];
        if (!o->have) {
            continue;
        }
        if (!r->have) {
            k->err[0] = k->err[1] = k->err[2] = k->err[3] = INFINITY;
            continue;
        }
        k->err[0] = fmax(k->err[0], rel_pct(r->q, o->q));
        k->err[1] = fmax(k->err[1], rel_pct(r->u, o->u));
        k->err[2] = fmax(k->err[2], rel_pct(r->lf, o->lf));
        k->err[3] = fmax(k->err[3], rel_pct(r->sl, o->sl));
        k->not_ok = r->not_ok > k->not_ok ? r->not_ok : k->not_ok;
    }
    k->err_max = fmax(k->err[0], fmax(k->err[1], k->err[2]));
}

static void mark_pareto(int ref)
{
    for (int i = 0; i < g_ncand; i++) {
        fr_cand *a = &g_cand[i];
        a->pareto = i != ref && a->have_count && isfinite(a->err_max);
        for (int j = 0; j < g_ncand && a->pareto; j++) {
            const fr_cand *b = &g_cand[j];
            if (j == i || j == ref || !b->have_count ||
                strcmp(a->target, b->target) != 0) {
                continue; /* a frontier per target */
            }
            if (b->worst <= a->worst && b->err_max <= a->err_max &&
                (b->worst < a->worst || b->err_max < a->err_max)) {
                a->pareto = 0;
            }
        }
    }
}

/* The WCET probe's count in M, or "-" when the candidate has none. */
static const char *wcet_text(const fr_cand *k, char *buf, size_t n)
{
    if (k->wcet > 0.0) {
        (void)snprintf(buf, n, "%.2f M", k->wcet * 1e-6);
    } else {
        (void)snprintf(buf, n, "-");
    }
    return buf;
}

static void print_table(FILE *out, int ref)
{
    char wc[32];
    (void)fprintf(out,
                  "| candidate | target | worst err Q_out | M(\\|u\\|) | "
                  "flux lambda_out | varsigma(lambda_out) | ticks not ok, "
                  "worst scene | instr/tick median | worst | worst case "
                  "(probe) | init | model RAM [KiB] | host ms/tick | "
                  "Pareto |\n"
                  "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
                  "\n");
    for (int i = 0; i < g_ncand; i++) {
        const fr_cand *k = &g_cand[i];
        if (i == ref) {
            continue;
        }
        (void)fprintf(out,
                      "| %s | %s | %.2f %% | %.2f %% | %.2f %% | %.1f %% | "
                      "%ld | %.2f M | %.2f M | %s | %.0f M | %.0f | %.2f | "
                      "%s |\n",
                      k->label, k->have_count ? k->target : "-", k->err[0],
                      k->err[1], k->err[2], k->err[3], k->not_ok,
                      k->median * 1e-6, k->worst * 1e-6,
                      wcet_text(k, wc, sizeof wc), k->init * 1e-6,
                      k->bytes / 1024.0, k->run[0].ms,
                      k->pareto ? "**yes**" : "");
    }
}

/* A reduced-tick candidate: its label starts with "rom" (tools/frontier.sh
 * rom=1, docs/frontier_candidates.txt). */
static int is_reduced(const fr_cand *k)
{
    return strncmp(k->label, "rom", 3) == 0;
}

/* Candidates of target tgt (all, or only the Pareto set in cost order;
 * reduced -1 both ticks, 0 the full-order, 1 the reduced ones) as plot
 * points (worst instructions [M], worst error [%]). */
static int points(int ref, const char *tgt, int pareto_only, int reduced,
                  double *x, double *y)
{
    int n = 0;
    for (int pass = 0; pass < g_ncand; pass++) {
        int best = -1;
        for (int i = 0; i < g_ncand; i++) {
            const fr_cand *k = &g_cand[i];
            int fresh = n == 0 || k->worst * 1e-6 > x[n - 1];
            if (i == ref || !k->have_count || !isfinite(k->err_max) ||
                strcmp(k->target, tgt) != 0 || (pareto_only && !k->pareto) ||
                (reduced >= 0 && is_reduced(k) != reduced) || !fresh) {
                continue;
            }
            if (best < 0 || k->worst < g_cand[best].worst) {
                best = i;
            }
        }
        if (best < 0) {
            break;
        }
        x[n] = g_cand[best].worst * 1e-6;
        y[n++] = fmax(g_cand[best].err_max, 1e-3);
    }
    return n;
}

/* One scatter series of target tgt and tick kind (points). */
static void scatter(ct_plot *p, int ref, const char *tgt, int reduced,
                    int marker, const char *name)
{
    static double x[4][FR_MAX_CAND], y[4][FR_MAX_CAND];
    const int slot = (strcmp(tgt, "m7") == 0 ? 0 : 2) + reduced;
    const int n = points(ref, tgt, 0, reduced, x[slot], y[slot]);
    ct_series *s = ct_plot_add(p, x[slot], y[slot], n, name);
    if (s != NULL) {
        s->marker = marker;
        s->no_line = 1;
    }
}

/* Error against worst instructions per tick: the candidates of each
 * target and tick, the M7 Pareto set joined, the 2 % target and the 2 M
 * budget. */
static int plot(const ct_io *io, const char *path, int ref)
{
    static double px[FR_MAX_CAND], py[FR_MAX_CAND];
    static const double tx[2] = {1.0, 100.0}, ty[2] = {2.0, 2.0};
    static const double bx[2] = {2.0, 2.0}, by[2] = {0.1, 100.0};
    ct_plot p;
    ct_plot_init(&p);
    p.title = "The tick: time-dependent error against cost on the target";
    p.subtitle = "worst over 5 scenes of the M_2 errors of Q_out, M(|u|) and "
                 "the flux-weighted lambda_out, against the converged run\n"
                 "cost: worst instructions per tick under QEMU, 40 ticks "
                 "(rescues: all rescued; reduced: also a jumping sample)";
    p.xlabel = "instructions per tick, worst [M]";
    p.ylabel = "worst relative error [%]";
    p.logx = p.logy = 1;
    p.fix_x = p.fix_y = 1;
    p.xmin = 1.0;
    p.xmax = 100.0;
    p.ymin = 0.1;
    p.ymax = 100.0;
    p.grid = 1;
    /* the Pareto set first, so that its candidates' own markers show */
    const int np = points(ref, "m7", 1, -1, px, py);
    ct_series *s = ct_plot_add(&p, px, py, np, "M7 Pareto set");
    if (s != NULL) {
        s->marker = CT_MARK_SQUARE;
    }
    scatter(&p, ref, "m7", 0, CT_MARK_CIRCLE, "Cortex-M7, double, full tick");
    scatter(&p, ref, "m7", 1, CT_MARK_DIAMOND,
            "Cortex-M7, double, reduced tick");
    scatter(&p, ref, "m4f", 0, CT_MARK_TRIANGLE,
            "Cortex-M4F, float, full tick");
    scatter(&p, ref, "m4f", 1, CT_MARK_CROSS,
            "Cortex-M4F, float, reduced tick");
    (void)ct_plot_add_ref(&p, tx, ty, "2 % target");
    (void)ct_plot_add_ref(&p, bx, by, "2 M instructions budget");
    return ct_plot_write(&p, path, 820, 520, io);
}

int ct_bench_frontier(const ct_io *io, int argc, char **argv)
{
    const char *svg = NULL;
    if (argc < 2) {
        ct_errorf(io, "bench frontier: usage: RUNS.csv COUNTS.csv [--svg F]");
        return CT_EXIT_USAGE;
    }
    if (argc == 4 && strcmp(argv[2], "--svg") == 0) {
        svg = argv[3];
    } else if (argc != 2) {
        ct_errorf(io, "bench frontier: unknown option '%.40s'", argv[2]);
        return CT_EXIT_USAGE;
    }
    g_ncand = g_nscene = 0;
    memset(g_cand, 0, sizeof g_cand);
    if (read_runs(io, argv[0]) != 0 || read_counts(io, argv[1]) != 0) {
        return CT_EXIT_FAIL;
    }
    int ref = cand_index("ref");
    if (ref < 0 || !g_cand[ref].run[0].have) {
        ct_errorf(io, "bench frontier: no 'ref' rows in '%s'", argv[0]);
        return CT_EXIT_FAIL;
    }
    for (int i = 0; i < g_ncand; i++) {
        errors(&g_cand[i], &g_cand[ref]);
    }
    mark_pareto(ref);
    (void)fprintf(io->out, "Scenes:");
    for (int s = 0; s < g_nscene; s++) {
        (void)fprintf(io->out, " %s", g_scene[s]);
    }
    (void)fprintf(io->out, "; reference: 'ref'.\n\n");
    print_table(io->out, ref);
    return svg != NULL ? plot(io, svg, ref) : 0;
}
