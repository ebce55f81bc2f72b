/*
 * stress_summary.c - `crusher stress --summary FILE [--svg FILE]`: the
 * outcome tables of a file of `stress --scene-seed` lines (one JSON object
 * per line, in any order) and a figure of where the non-ok scenes lie.
 */
#include "stress.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "svg.h"

#define NCLASS 9
#define CLASS_TENSION 7
#define NREASON 32
#define NBIN 5
#define LINE_MAX_LEN 8192
#define NMARGIN 5       /* bins of 0.05 in p_low - p_runaway, last open */
#define MARGIN_BIN 0.05

static const char *const k_classes[NCLASS] = {
    "ok",           "degraded",    "unphysical", "non_finite",
    "refused_init", "refused_cli", "crashed",    "tension",
    "other"};

static const char *const k_class_help[NCLASS] = {
    "init converged, every tick ok",
    "some ticks (or the init) not converged; outputs finite, sizes in bounds",
    "a published size outside (0, max(h_out, lambda_in)]",
    "a published output not finite",
    "cm_model_init refused the scene (reason: its code)",
    "the CLI's checks refused the scene",
    "the process died (signal or unexpected exit status)",
    "some tick's state had p < 0 somewhere: the scene leaves the model",
    "a line the summary could not read"};

typedef struct {
    char text[160];
    int count[2];
} reason_count;

typedef struct {
    int n[2];                     /* scenes per family                 */
    int cls[NCLASS][2];           /* per class and family              */
    int nreason;
    reason_count reason[NREASON];
    long ticks, degraded_ticks;   /* over the scenes that ran          */
    long tension_ticks;           /* degraded ticks in tension         */
    long solver_ticks[2];         /* the others, in scenes without /
                                   * with tension ticks                */
    int worst_run;                /* longest run of degraded ticks     */
    double cpu_ms;                /* init + ticks, all scenes          */
    double tick_ms_max;
    double speed_max;             /* largest published mean speed ...  */
    long speed_seed;              /* ... and its scene                 */
    int bin_n[CT_STRESS_NKEYS][NBIN], bin_bad[CT_STRESS_NKEYS][NBIN];
    int bin_init[CT_STRESS_NKEYS][NBIN];
    int runaway[2];               /* refused: CM_ERR_NO_STEADY_FLOW    */
    int margin[NMARGIN + 1][2];   /* degraded, by p_low - p_runaway    */
} summary;

static summary g_sum;

/* ---- reading our own JSON lines ---------------------------------------- */
static const char *field(const char *line, const char *key)
{
    char pat[64];
    const char *p = NULL;
    (void)snprintf(pat, sizeof pat, "\"%s\":", key);
    p = strstr(line, pat);
    return p ? p + strlen(pat) : NULL;
}

static double num(const char *line, const char *key)
{
    const char *p = field(line, key);
    char *end = NULL;
    double v = p ? strtod(p, &end) : NAN;
    return p && end != p ? v : NAN;
}

/* A string field, unescaped simply (\" and \\ kept as their character). */
static void str(const char *line, const char *key, char *buf, size_t size)
{
    const char *p = field(line, key);
    size_t n = 0;
    buf[0] = '\0';
    if (!p || *p != '"')
        return;
    for (p++; *p && *p != '"' && n + 1 < size; p++) {
        if (*p == '\\' && p[1])
            p++;
        buf[n++] = *p;
    }
    buf[n] = '\0';
}

static int class_index(const char *c)
{
    for (int i = 0; i < NCLASS - 1; i++)
        if (strcmp(c, k_classes[i]) == 0)
            return i;
    return NCLASS - 1;
}

static void add_reason(summary *s, const char *text, int fam)
{
    int i = 0;
    for (; i < s->nreason; i++)
        if (strcmp(s->reason[i].text, text) == 0)
            break;
    if (i == s->nreason) {
        if (s->nreason >= NREASON)
            i = NREASON - 1; /* the last slot collects the rest */
        else
            (void)snprintf(s->reason[s->nreason++].text,
                           sizeof s->reason[0].text, "%s", text);
    }
    s->reason[i].count[fam]++;
}

static void add_bins(summary *s, const char *line, int bad, int init)
{
    double v[CT_STRESS_NKEYS];
    for (int k = 0; k < CT_STRESS_NKEYS; k++)
        v[k] = num(line, ct_stress_key(k));
    for (int k = 0; k < CT_STRESS_NKEYS; k++) {
        double x = ct_stress_position(v, k);
        int b = (int)floor(x * NBIN);
        if (!isfinite(x))
            continue;
        b = b < 0 ? 0 : (b >= NBIN ? NBIN - 1 : b);
        s->bin_n[k][b]++;
        s->bin_bad[k][b] += bad;
        s->bin_init[k][b] += init;
    }
}

/* A degraded scene by its distance to the runaway p_h (bin NMARGIN:
 * not probed, or no runaway found). */
static void add_margin(summary *s, const char *line, int fam)
{
    double m = num(line, "ph_low") - num(line, "ph_runaway");
    int b = NMARGIN;
    if (isfinite(m) && m >= 0.0)
        b = m >= NMARGIN * MARGIN_BIN - MARGIN_BIN ? NMARGIN - 1
                                                   : (int)(m / MARGIN_BIN);
    s->margin[b][fam]++;
}

static void add_line(summary *s, const char *line)
{
    char fam_text[16], cls_text[32], reason[160];
    int fam = 0, c = 0;
    double ticks = num(line, "ticks");
    str(line, "family", fam_text, sizeof fam_text);
    str(line, "class", cls_text, sizeof cls_text);
    fam = strcmp(fam_text, "edges") == 0;
    c = class_index(cls_text);
    s->n[fam]++;
    s->cls[c][fam]++;
    if (c == 4 || c == 5) {
        str(line, "reason", reason, sizeof reason);
        add_reason(s, reason, fam);
        s->runaway[fam] += c == 4 && strncmp(reason, "runaway", 7) == 0;
    }
    if (c == 1)
        add_margin(s, line, fam);
    if (isfinite(ticks) && ticks > 0) {
        double run = num(line, "longest_degraded_run");
        double tmax = num(line, "tick_ms_max");
        s->ticks += (long)ticks;
        double deg = num(line, "degraded"), ten = num(line, "tension");
        ten = isfinite(ten) ? ten : 0.0;
        s->degraded_ticks += (long)deg;
        s->tension_ticks += (long)ten;
        s->solver_ticks[ten > 0.0] += (long)(deg - ten);
        s->worst_run = run > s->worst_run ? (int)run : s->worst_run;
        s->tick_ms_max = tmax > s->tick_ms_max ? tmax : s->tick_ms_max;
        s->cpu_ms += ticks * num(line, "tick_ms_mean");
        double umax = num(line, "max_mean_speed");
        if (isfinite(umax) && umax > s->speed_max) {
            s->speed_max = umax;
            s->speed_seed = (long)num(line, "seed");
        }
    }
    if (isfinite(num(line, "init_ms")))
        s->cpu_ms += num(line, "init_ms");
    if (fam == 0 && c != NCLASS - 1 && c != 6)
        add_bins(s, line, c != 0, c == 4);
}

static int read_file(const ct_io *io, const char *path, summary *s)
{
    static char line[LINE_MAX_LEN];
    FILE *f = fopen(path, "r");
    if (!f) {
        ct_errorf(io, "cannot open '%s'", path);
        return CT_EXIT_USAGE;
    }
    memset(s, 0, sizeof *s);
    while (fgets(line, sizeof line, f))
        if (line[0] == '{')
            add_line(s, line);
    (void)fclose(f);
    if (s->n[0] + s->n[1] == 0) {
        ct_errorf(io, "'%s' holds no scene line", path);
        return CT_EXIT_USAGE;
    }
    return 0;
}

/* ---- tables ----------------------------------------------------------------- */
static double pct(long k, long n)
{
    return n > 0 ? 100.0 * (double)k / (double)n : 0.0;
}

static void class_table(FILE *f, const summary *s)
{
    int tot = s->n[0] + s->n[1];
    (void)fprintf(f, "| outcome | meaning | typical (%d) | edges (%d) | "
                     "all (%d) |\n|---|---|---|---|---|\n",
                  s->n[0], s->n[1], tot);
    for (int c = 0; c < NCLASS; c++) {
        int a = s->cls[c][0], b = s->cls[c][1];
        if (a + b == 0 && c > 5)
            continue;
        (void)fprintf(f, "| %s | %s | %d (%.1f %%) | %d (%.1f %%) | %d "
                         "(%.1f %%) |\n",
                      k_classes[c], k_class_help[c], a, pct(a, s->n[0]), b,
                      pct(b, s->n[1]), a + b, pct(a + b, tot));
    }
}

static void reason_table(FILE *f, const summary *s)
{
    if (s->nreason == 0)
        return;
    (void)fprintf(f, "\n| refused: reason | typical | edges |\n|---|---|---|"
                     "\n");
    for (int i = 0; i < s->nreason; i++)
        (void)fprintf(f, "| %s | %d | %d |\n", s->reason[i].text,
                      s->reason[i].count[0], s->reason[i].count[1]);
}

static void bin_table(FILE *f, const summary *s)
{
    (void)fprintf(f, "\nTypical family: share of scenes not `ok`, by fifth of "
                     "each key's range\n\n| key |");
    for (int b = 0; b < NBIN; b++)
        (void)fprintf(f, " %d/5 |", b + 1);
    (void)fprintf(f, "\n|---|");
    for (int b = 0; b < NBIN; b++)
        (void)fprintf(f, "---|");
    (void)fputc('\n', f);
    for (int k = 0; k < CT_STRESS_NKEYS; k++) {
        (void)fprintf(f, "| %s |", ct_stress_key(k));
        for (int b = 0; b < NBIN; b++)
            (void)fprintf(f, " %.1f %% |",
                          pct(s->bin_bad[k][b], s->bin_n[k][b]));
        (void)fputc('\n', f);
    }
}

/* ---- figure: one small panel per key ------------------------------------ */
#define PANEL_W 250.0
#define PANEL_H 190.0
#define PANEL_COLS 5

static void panel(ct_svg *sv, const summary *s, int k, double x0, double y0)
{
    static double x[NBIN], bad[NBIN], init[NBIN];
    ct_plot p;
    ct_series *se = NULL;
    ct_plot_init(&p);
    for (int b = 0; b < NBIN; b++) {
        x[b] = ((double)b + 0.5) / NBIN;
        bad[b] = pct(s->bin_bad[k][b], s->bin_n[k][b]);
        init[b] = pct(s->bin_init[k][b], s->bin_n[k][b]);
    }
    se = ct_plot_add(&p, x, bad, NBIN, k == 0 ? "not ok" : NULL);
    if (se)
        se->marker = CT_MARK_CIRCLE;
    se = ct_plot_add(&p, x, init, NBIN, k == 0 ? "refused at init" : NULL);
    if (se)
        se->marker = CT_MARK_SQUARE;
    p.title = ct_stress_key(k);
    p.xlabel = k >= 2 * PANEL_COLS ? "position in range" : NULL;
    p.ylabel = k % PANEL_COLS == 0 ? "% of scenes" : NULL;
    p.legend = k == 0 ? CT_LEGEND_TOP_LEFT : CT_LEGEND_NONE;
    p.font = 11.0;
    p.grid = 1;
    p.fix_x = p.fix_y = 1;
    p.xmin = 0.0;
    p.xmax = 1.0;
    p.ymin = 0.0;
    p.ymax = 100.0;
    ct_plot_draw(&p, sv, x0, y0, PANEL_W, PANEL_H);
}

static int figure(const ct_io *io, const summary *s, const char *path)
{
    static char title[200];
    const int rows = (CT_STRESS_NKEYS + PANEL_COLS - 1) / PANEL_COLS;
    const double w = PANEL_COLS * PANEL_W, h = 40.0 + rows * PANEL_H;
    ct_text_style ts = {15.0, CT_ANCHOR_MIDDLE, 0.0, 1, {0, 0, 0}};
    ct_svg sv;
    FILE *f = ct_out_open(io, path);
    if (!f)
        return CT_EXIT_FAIL;
    ct_svg_begin(&sv, f, w, h);
    (void)snprintf(title, sizeof title,
                   "Typical family: %d scenes, %d not ok, by fifth of each "
                   "key's range",
                   s->n[0], s->n[0] - s->cls[0][0]);
    ct_svg_text(&sv, w / 2.0, 24.0, title, &ts);
    for (int k = 0; k < CT_STRESS_NKEYS; k++) {
        int row = k / PANEL_COLS;
        panel(&sv, s, k, (k % PANEL_COLS) * PANEL_W, 40.0 + row * PANEL_H);
    }
    ct_svg_end(&sv);
    return ct_out_close(io, f, path, 0) == 0 ? 0 : CT_EXIT_FAIL;
}

/* The share that matters: ok among the scenes that have a steady flow at
 * p_low (not refused by the CLI, nor by the physics: the runaway), and
 * among those that also stay inside the model (p >= 0, no tension). */
static void flow_table(FILE *f, const summary *s)
{
    (void)fprintf(f, "\n| family | scenes | refused by the CLI | no steady "
                     "flow (runaway, -9) | with a steady flow | ok of those "
                     "| in tension at some tick | ok of the rest (inside the "
                     "model) |\n"
                     "|---|---|---|---|---|---|---|---|\n");
    for (int fam = 0; fam < 2; fam++) {
        int flow = s->n[fam] - s->cls[5][fam] - s->runaway[fam];
        int ten = s->cls[CLASS_TENSION][fam];
        (void)fprintf(f, "| %s | %d | %d | %d | %d | %d (%.1f %%) | %d | "
                         "%d (%.1f %%) |\n",
                      fam ? "edges" : "typical", s->n[fam], s->cls[5][fam],
                      s->runaway[fam], flow, s->cls[0][fam],
                      pct(s->cls[0][fam], flow), ten, s->cls[0][fam],
                      pct(s->cls[0][fam], flow - ten));
    }
    (void)fprintf(f, "\nDegraded scenes by p_low - p_runaway (the p_h below "
                     "which the flow runs away, probed per degraded scene):"
                     "\n\n| family |");
    for (int b = 0; b < NMARGIN; b++) {
        if (b < NMARGIN - 1)
            (void)fprintf(f, " %.2f-%.2f |", b * MARGIN_BIN,
                          (b + 1) * MARGIN_BIN);
        else
            (void)fprintf(f, " >= %.2f |", b * MARGIN_BIN);
    }
    (void)fprintf(f, " no runaway |\n|---|");
    for (int b = 0; b <= NMARGIN; b++)
        (void)fprintf(f, "---|");
    for (int fam = 0; fam < 2; fam++) {
        (void)fprintf(f, "\n| %s |", fam ? "edges" : "typical");
        for (int b = 0; b <= NMARGIN; b++)
            (void)fprintf(f, " %d |", s->margin[b][fam]);
    }
    (void)fprintf(f, "\n");
}

int ct_stress_summary(const ct_io *io, const char *path, const char *svg)
{
    summary *s = &g_sum;
    int rc = read_file(io, path, s);
    if (rc != 0)
        return rc;
    class_table(io->out, s);
    reason_table(io->out, s);
    flow_table(io->out, s);
    (void)fprintf(io->out,
                  "\nTicks run: %ld, degraded %ld (%.2f %%), longest run of "
                  "degraded ticks %d; slowest tick %.1f ms; CPU time of the "
                  "scenes %.0f s.\n",
                  s->ticks, s->degraded_ticks, pct(s->degraded_ticks, s->ticks),
                  s->worst_run, s->tick_ms_max, s->cpu_ms * 1e-3);
    (void)fprintf(io->out,
                  "Largest published mean speed: %.4g (seed %ld).\n",
                  s->speed_max, s->speed_seed);
    (void)fprintf(io->out,
                  "Of the degraded ticks: %ld in tension; %ld solver "
                  "shortfalls in scenes that never reach tension, %ld in "
                  "scenes that do.\n",
                  s->tension_ticks, s->solver_ticks[0], s->solver_ticks[1]);
    bin_table(io->out, s);
    return svg ? figure(io, s, svg) : 0;
}
