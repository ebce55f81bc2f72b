/* runplots.c - stacked time-series panels (figures 17-22) and the sweep
 * figure (23, 24). */
#include "runplots.h"

#include <math.h>
#include <string.h>

#include "svg.h"

#define FIG_W 1000.0   /* figure width without legends                    */
#define FIG_W_LEG 1200.0 /* with legends (they sit right of the zoom)     */
#define ZOOM_X 0.55    /* the zoom column starts at this fraction of width */
#define PANEL_H 190.0  /* frame height of one panel of several, about    */
#define PANEL_H1 300.0 /* frame height of a single panel                 */
#define MAX_PANELS 4
#define FONT 13.0
#define PATH_LEN 4096

/* Stacked panels sharing the t axis; with a zoom, a second column shows
 * the same series over the last strokes (and carries the legends). */
typedef struct {
    int n;
    double w; /* figure width */
    const char *title, *subtitle;
    int zoom;
    double zoom_from;
    ct_plot p[MAX_PANELS], z[MAX_PANELS];
    ct_frame fr[MAX_PANELS], zfr[MAX_PANELS];
    ct_ticks tx[MAX_PANELS], ty[MAX_PANELS], ztx[MAX_PANELS], zty[MAX_PANELS];
    double shade_from, shade_to; /* x range shaded in every panel, or empty */
} panel_fig;

static const ct_rgb k_shade = {236, 240, 248};

/* ---- panels ------------------------------------------------------------------ */
static ct_plot *panel_add(panel_fig *fig, const char *ylabel)
{
    ct_plot *p = &fig->p[fig->n++];
    ct_plot_init(p);
    p->ylabel = ylabel;
    p->legend = CT_LEGEND_RIGHT;
    return p;
}

static int text_lines(const char *s)
{
    int n = s ? 1 : 0;
    for (; s && *s; s++)
        n += *s == '\n';
    return n;
}

static double header_h(const panel_fig *fig)
{
    return 34.0 + 15.0 * (double)text_lines(fig->subtitle);
}

/* Viewport height for a frame of about PANEL_H (+ the x label). */
static double viewport_h(const panel_fig *fig, const ct_plot *p)
{
    return (fig->n > 1 ? PANEL_H : PANEL_H1) + 22.0 + 1.5 * FONT +
           (p->xlabel ? 1.7 * FONT : 0.0);
}

/* Fixed y range: the data range of all series plus 4 % on each side, so
 * that no curve runs along the frame. */
static void y_headroom(ct_plot *p)
{
    double lo = 0.0, hi = 0.0;
    int found = 0;
    for (int k = 0; k < p->nseries; k++) {
        const ct_series *se = &p->series[k];
        for (int i = 0; i < se->n; i++) {
            if (!isfinite(se->y[i]))
                continue;
            lo = !found || se->y[i] < lo ? se->y[i] : lo;
            hi = !found || se->y[i] > hi ? se->y[i] : hi;
            found = 1;
        }
    }
    if (!found)
        return;
    if (!(hi > lo)) {
        double d = fabs(lo) > 0.0 ? 0.1 * fabs(lo) : 1.0;
        lo -= d;
        hi += d;
    }
    p->fix_y = 1;
    p->ymin = lo - 0.04 * (hi - lo);
    p->ymax = hi + 0.04 * (hi - lo);
}

/* The same for one array (sweep panels). */
static void y_headroom_pad(ct_plot *p, const double *y, int n)
{
    ct_plot tmp;
    ct_plot_init(&tmp);
    (void)ct_plot_add(&tmp, y, y, n, NULL);
    y_headroom(&tmp);
    p->fix_y = tmp.fix_y;
    p->ymin = tmp.ymin;
    p->ymax = tmp.ymax;
}

static int has_legend(const panel_fig *fig)
{
    for (int k = 0; k < fig->n; k++)
        if (fig->p[k].nseries > 1)
            return 1;
    return 0;
}

/* First sample at or after t (the series are sorted in t). */
static int first_at(const double *t, int n, double t0)
{
    int i = 0;
    while (i < n && t[i] < t0)
        i++;
    return i;
}

/* The zoom twin of panel k: same series from zoom_from on, with their own
 * y range, and the legend. */
static void zoom_panel(panel_fig *fig, int k)
{
    const ct_plot *p = &fig->p[k];
    ct_plot *z = &fig->z[k];
    *z = *p;
    z->ylabel = NULL;
    z->xlabel = p->xlabel ? "time t (last strokes)" : NULL;
    z->fix_x = 1;
    z->xmin = fig->zoom_from;
    z->legend = p->nseries > 1 ? CT_LEGEND_RIGHT : CT_LEGEND_NONE;
    for (int q = 0; q < z->nseries; q++) {
        ct_series *se = &z->series[q];
        int i0 = first_at(se->x, se->n, fig->zoom_from);
        se->x += i0;
        se->y += i0;
        se->n -= i0;
    }
    y_headroom(z);
}

/* Common left and right frame edges for one column. */
static void align(ct_frame *fr, int n)
{
    double left = 0.0, right = 1e30;
    for (int k = 0; k < n; k++) {
        left = fr[k].left > left ? fr[k].left : left;
        if (fr[k].left + fr[k].width < right)
            right = fr[k].left + fr[k].width;
    }
    for (int k = 0; k < n; k++) {
        fr[k].left = left;
        fr[k].width = right - left;
        fr[k].x.p0 = left;
        fr[k].x.p1 = right;
    }
}

static double panels_layout(panel_fig *fig)
{
    double y = header_h(fig), w = 0.0;
    fig->w = has_legend(fig) ? FIG_W_LEG : FIG_W;
    w = fig->zoom ? ZOOM_X * fig->w : fig->w;
    for (int k = 0; k < fig->n; k++) {
        ct_plot *p = &fig->p[k];
        double h = viewport_h(fig, p);
        if (fig->zoom || p->nseries < 2)
            p->legend = CT_LEGEND_NONE; /* zoom column / y label has it */
        y_headroom(p);
        ct_plot_layout(p, 0.0, y, w, h, &fig->fr[k], &fig->tx[k],
                       &fig->ty[k]);
        if (fig->zoom) {
            zoom_panel(fig, k);
            ct_plot_layout(&fig->z[k], w, y, fig->w - w, h, &fig->zfr[k],
                           &fig->ztx[k], &fig->zty[k]);
        }
        y += h;
    }
    align(fig->fr, fig->n);
    if (fig->zoom)
        align(fig->zfr, fig->n);
    return y;
}

static void shade(ct_svg *s, const panel_fig *fig, const ct_frame *fr)
{
    double x0 = fig->shade_from, x1 = fig->shade_to;
    if (!(x1 > x0))
        return;
    x0 = x0 < fr->x.d0 ? fr->x.d0 : x0;
    x1 = x1 > fr->x.d1 ? fr->x.d1 : x1;
    if (!(x1 > x0))
        return;
    ct_svg_rect(s, ct_frame_x(fr, x0), fr->top,
                ct_frame_x(fr, x1) - ct_frame_x(fr, x0), fr->height, NULL,
                &k_shade);
}

static void draw_one(ct_svg *s, const panel_fig *fig, const ct_plot *p,
                     const ct_frame *fr, const ct_ticks *tx,
                     const ct_ticks *ty)
{
    shade(s, fig, fr);
    ct_plot_axes(p, s, fr, tx, ty);
    ct_plot_series(p, s, fr);
    ct_plot_legend(p, s, fr);
}

/* Title and up to four subtitle lines, centred over a figure of width w. */
static void titles(ct_svg *s, double w, const char *title,
                   const char *subtitle)
{
    ct_text_style ts = {15.0, CT_ANCHOR_MIDDLE, 0.0, 1, {0, 0, 0}};
    ct_text_style ss = {11.5, CT_ANCHOR_MIDDLE, 0.0, 0, {110, 110, 110}};
    char line[512];
    const char *c = subtitle;
    double y = 40.0;
    ct_svg_text(s, 0.5 * w, 20.0, title, &ts);
    for (int k = 0; c && *c && k < 4; k++) {
        size_t len = strcspn(c, "\n");
        if (len >= sizeof line)
            len = sizeof line - 1;
        memcpy(line, c, len);
        line[len] = '\0';
        ct_svg_text(s, 0.5 * w, y, line, &ss);
        y += 15.0;
        c += len + (c[len] == '\n');
    }
}

static void panels_draw(ct_svg *s, const panel_fig *fig)
{
    titles(s, fig->w, fig->title, fig->subtitle);
    for (int k = 0; k < fig->n; k++) {
        draw_one(s, fig, &fig->p[k], &fig->fr[k], &fig->tx[k], &fig->ty[k]);
        if (fig->zoom)
            draw_one(s, fig, &fig->z[k], &fig->zfr[k], &fig->ztx[k],
                     &fig->zty[k]);
    }
}


static int panels_write(const ct_io *io, panel_fig *fig, const char *path,
                        FILE *log)
{
    ct_svg s;
    double h = panels_layout(fig);
    FILE *f = ct_out_open(io, path);
    if (!f)
        return CT_EXIT_FAIL;
    ct_svg_begin(&s, f, fig->w, h + 6.0);
    panels_draw(&s, fig);
    ct_svg_end(&s);
    if (ct_out_close(io, f, path, 0) != 0)
        return CT_EXIT_FAIL;
    if (log)
        (void)fprintf(log, "wrote %s\n", path);
    return 0;
}

/* ---- time figures --------------------------------------------------------- */
typedef struct {
    const ct_io *io;
    const ct_run_series *s;
    const ct_runplot_info *info;
    const char *dir;
    FILE *log;
    char sub[768];
    char ref_label[CM_REF_POINTS][48];
} time_ctx;

static void time_fig_init(panel_fig *fig, const time_ctx *c, int npanels,
                          const char *title)
{
    memset(fig, 0, sizeof *fig);
    for (int k = 0; k < npanels; k++) {
        ct_plot *p = panel_add(fig, NULL);
        p->fix_x = 1;
        p->xmin = 0.0;
        p->xmax = c->s->n > 0 ? c->s->t[c->s->n - 1] : 1.0;
    }
    fig->title = title;
    fig->subtitle = c->sub;
    fig->p[npanels - 1].xlabel = "time t";
    fig->shade_from = c->info->avg_from;
    fig->shade_to = c->info->avg_to;
    fig->zoom_from = fig->p[0].xmax - c->info->zoom_span;
    fig->zoom = c->info->zoom_span > 0.0 &&
                c->info->zoom_span <= 0.5 * fig->p[0].xmax;
}

static ct_series *add(ct_plot *p, const time_ctx *c, const double *y,
                      const char *label)
{
    ct_series *se = ct_plot_add(p, c->s->t, y, c->s->n, label);
    if (se) {
        se->width = 1.5;
        se->dash = CT_DASH_SOLID; /* dashes blur on fast oscillations */
    }
    return se;
}

static int time_fig_write(time_ctx *c, panel_fig *fig, const char *name)
{
    char path[PATH_LEN];
    int rc = ct_path_join(c->io, path, sizeof path, c->dir, name) ? CT_EXIT_FAIL : 0;
    return rc == 0 ? panels_write(c->io, fig, path, c->log) : rc;
}

static int fig17(time_ctx *c)
{
    static panel_fig fig;
    time_fig_init(&fig, c, 1, "Fig. 17: particle size \u03bb at the "
                              "reference points x_{i} (fig. 16)");
    fig.p[0].ylabel = "\u03bb";
    fig.p[0].legend_title = "(iL/6, h/2)";
    for (int i = 0; i < CM_REF_POINTS; i++)
        (void)add(&fig.p[0], c, c->s->lam_ref[i], c->ref_label[i]);
    return time_fig_write(c, &fig, "fig17_lambda_ref.svg");
}

static int fig18(time_ctx *c)
{
    static panel_fig fig;
    time_fig_init(&fig, c, 3, "Fig. 18: applied pressure p_{h}, outflow "
                              "Q_{out} and mean speed M(|u|)");
    fig.p[0].ylabel = "p_{h}";
    (void)add(&fig.p[0], c, c->s->ph, "p_{h}(t)");
    fig.p[1].ylabel = "Q_{out}";
    (void)add(&fig.p[1], c, c->s->q_out, "Q_{out}");
    fig.p[2].ylabel = "M(|u|)";
    (void)add(&fig.p[2], c, c->s->speed, "M(|u|)");
    for (int k = 1; k < 3; k++)
        fig.p[k].series[0].style = k;
    return time_fig_write(c, &fig, "fig18_ph_Q_speed.svg");
}

static int fig19(time_ctx *c)
{
    static panel_fig fig;
    time_fig_init(&fig, c, 2, "Fig. 19: mean speed M(|u|) and its "
                              "consistency \u03c2(|u|) over \u03a9");
    fig.p[0].ylabel = "M(|u|)";
    (void)add(&fig.p[0], c, c->s->speed, "M(|u|)");
    fig.p[1].ylabel = "\u03c2(|u|)";
    (void)add(&fig.p[1], c, c->s->speed_sd, "\u03c2(|u|)");
    fig.p[1].series[0].style = 1;
    return time_fig_write(c, &fig, "fig19_speed.svg");
}

static int fig20(time_ctx *c)
{
    static panel_fig fig;
    time_fig_init(&fig, c, 1, "Fig. 20: pressure p at the reference "
                              "points x_{i} (fig. 16)");
    fig.p[0].ylabel = "p";
    fig.p[0].legend_title = "(iL/6, h/2)";
    for (int i = 0; i < CM_REF_POINTS; i++)
        (void)add(&fig.p[0], c, c->s->p_ref[i], c->ref_label[i]);
    return time_fig_write(c, &fig, "fig20_p_ref.svg");
}

static int fig21(time_ctx *c)
{
    static panel_fig fig;
    ct_series *se = NULL;
    time_fig_init(&fig, c, 2, "Fig. 21: inlet and outlet pressure, and the "
                              "flux measures");
    fig.p[0].ylabel = "p";
    (void)add(&fig.p[0], c, c->s->p_in, "p(L, 1/2) computed");
    se = add(&fig.p[0], c, c->s->p_in_bc, "p_{in}, eq. (25a)");
    if (se) {
        se->style = 6;
        se->dash = CT_DASH_DASHED;
        se->width = 1.2;
    }
    se = add(&fig.p[0], c, c->s->p_out, "p(0, h_{out}/2) computed");
    if (se)
        se->style = 1;
    se = add(&fig.p[0], c, c->s->p_out_bc, "p_{out}, eq. (25b)");
    if (se) {
        se->style = 6;
        se->dash = CT_DASH_DOTTED;
        se->width = 1.2;
    }
    fig.p[1].ylabel = "flux";
    (void)add(&fig.p[1], c, c->s->q_in, "Q_{in}");
    (void)add(&fig.p[1], c, c->s->q_out, "Q_{out}");
    (void)add(&fig.p[1], c, c->s->q_wall, "Q_{wall}");
    return time_fig_write(c, &fig, "fig21_p_in_out_flux.svg");
}

static int fig22(time_ctx *c)
{
    static panel_fig fig;
    time_fig_init(&fig, c, 2, "Fig. 22: slip measures (mean tangential "
                              "speed) at y = 0 and y = h(x)");
    fig.p[0].ylabel = "mean |u\u00b7t| on the wall";
    (void)add(&fig.p[0], c, c->s->slip_base, "base y = 0");
    (void)add(&fig.p[0], c, c->s->slip_top, "top y = h(x)");
    fig.p[1].ylabel = "p_{h}";
    (void)add(&fig.p[1], c, c->s->ph, "p_{h}(t)");
    fig.p[1].series[0].style = 6;
    return time_fig_write(c, &fig, "fig22_slip.svg");
}

static void time_ctx_init(time_ctx *c, const ct_io *io,
                          const ct_run_series *s,
                          const ct_runplot_info *info, const char *dir,
                          FILE *log)
{
    c->io = io;
    c->s = s;
    c->info = info;
    c->dir = dir;
    c->log = log;
    (void)snprintf(c->sub, sizeof c->sub,
                   "%s%sshaded: the M_{2} window t \u2208 [%g, %g]%s",
                   info->subtitle ? info->subtitle : "",
                   info->subtitle ? "\n" : "", info->avg_from, info->avg_to,
                   info->zoom_span > 0.0 ? "; right: the last strokes" : "");
    for (int i = 0; i < CM_REF_POINTS; i++)
        (void)snprintf(c->ref_label[i], sizeof c->ref_label[i],
                       "x_{%d} = %.3g%s", i, info->L * (double)i / 6.0,
                       i == 0 ? " (outlet)" : i == 6 ? " (inlet)" : "");
}

int ct_runplot_all(const ct_io *io, const ct_run_series *s,
                   const ct_runplot_info *info, const char *dir, FILE *log)
{
    static time_ctx c;
    int (*const figs[])(time_ctx *) = {fig17, fig18, fig19,
                                       fig20, fig21, fig22};
    time_ctx_init(&c, io, s, info, dir, log);
    for (size_t k = 0; k < sizeof figs / sizeof figs[0]; k++)
        if (figs[k](&c) != 0)
            return CT_EXIT_FAIL;
    return 0;
}

/* ---- sweep figure ----------------------------------------------------------- */
static int use_log_x(const ct_sweep_result *r)
{
    double lo = 0.0, hi = 0.0;
    for (int i = 0; i < r->n; i++) {
        if (!(r->v[i] > 0.0))
            return 0;
        lo = i == 0 || r->v[i] < lo ? r->v[i] : lo;
        hi = i == 0 || r->v[i] > hi ? r->v[i] : hi;
    }
    return r->n > 1 && hi >= 8.0 * lo;
}

/* Linear axes get 5 % padding so that end markers are not cut. */
static void sweep_x_range(ct_plot *p, const ct_sweep_result *r)
{
    double lo = r->v[0], hi = r->v[0];
    for (int i = 1; i < r->n; i++) {
        lo = r->v[i] < lo ? r->v[i] : lo;
        hi = r->v[i] > hi ? r->v[i] : hi;
    }
    if (p->logx || !(hi > lo))
        return;
    p->fix_x = 1;
    p->xmin = lo - 0.05 * (hi - lo);
    p->xmax = hi + 0.05 * (hi - lo);
}

static void spread_text(char *buf, size_t size, const double *y, int n)
{
    double lo = 0.0, hi = 0.0;
    int found = 0;
    for (int i = 0; i < n; i++) {
        if (!isfinite(y[i]))
            continue;
        lo = !found || y[i] < lo ? y[i] : lo;
        hi = !found || y[i] > hi ? y[i] : hi;
        found = 1;
    }
    if (found && lo > 0.0)
        (void)snprintf(buf, size, "spread max/min \u2212 1 = %.3g %%",
                       100.0 * (hi / lo - 1.0));
    else
        buf[0] = '\0';
}

static void sweep_panel(ct_plot *p, const ct_sweep_result *r,
                        const double *y, const char *ylabel,
                        const char *xlabel, int style, double *xbad,
                        double *ybad, char *sub, size_t sub_size)
{
    ct_series *se = NULL;
    int nbad = 0;
    ct_plot_init(p);
    p->ylabel = ylabel;
    p->xlabel = xlabel;
    p->legend = CT_LEGEND_NONE;
    p->logx = use_log_x(r);
    sweep_x_range(p, r);
    y_headroom_pad(p, y, r->n);
    spread_text(sub, sub_size, y, r->n);
    p->subtitle = sub;
    se = ct_plot_add(p, r->v, y, r->n, ylabel);
    if (se) {
        se->style = style;
        se->dash = CT_DASH_SOLID;
        se->marker = CT_MARK_CIRCLE;
    }
    for (int i = 0; i < r->n; i++) {
        if (r->not_ok[i]) {
            xbad[nbad] = r->v[i];
            ybad[nbad++] = y[i];
        }
    }
    se = nbad > 0 ? ct_plot_add(p, xbad, ybad, nbad, NULL) : NULL;
    if (se) {
        se->style = 6;
        se->marker = CT_MARK_CROSS;
        se->no_line = 1;
    }
}

int ct_sweep_figure(const ct_io *io, const char *path, const char *key,
                    const ct_sweep_result *r, const char *title,
                    const char *subtitle)
{
    static ct_plot p[4];
    static double xbad[4][CT_SWEEP_MAX], ybad[4][CT_SWEEP_MAX];
    static char sub[4][96];
    const double pw = 0.5 * FIG_W, ph = 290.0, top = 80.0;
    const double *y[4] = {r->lam, r->lam_sd, r->speed, r->speed_sd};
    const char *yl[4] = {"M_{2}(M(\u03bb_{out}))", "M_{2}(\u03c2(\u03bb_{out}))",
                         "M_{2}(M(|u|))", "M_{2}(\u03c2(|u|))"};
    ct_svg s;
    FILE *f = ct_out_open(io, path);
    if (!f)
        return CT_EXIT_FAIL;
    ct_svg_begin(&s, f, FIG_W, top + 2.0 * ph);
    titles(&s, FIG_W, title, subtitle);
    for (int k = 0; k < 4; k++) {
        sweep_panel(&p[k], r, y[k], yl[k], key, k, xbad[k], ybad[k], sub[k],
                    sizeof sub[k]);
        ct_plot_draw(&p[k], &s, pw * (double)(k % 2),
                     top + ph * (k < 2 ? 0.0 : 1.0), pw, ph);
    }
    ct_svg_end(&s);
    return ct_out_close(io, f, path, 0) == 0 ? 0 : CT_EXIT_FAIL;
}

/* ---- grading curves (docs/grading.md) ------------------------------------ */
int ct_runplot_grading(const ct_io *io, const cm_model *m, double gap_mm,
                       const char *dir, FILE *log)
{
    static ct_plot p;
    static double x[CM_GRADING_NSIEVE], feed[CM_GRADING_NSIEVE],
        prod[CM_GRADING_NSIEVE], p80x[2], p80y[2];
    static char sub[200];
    real_t fp[CM_GRADING_NSIEVE];
    char path[PATH_LEN];
    const cm_outputs *o = &m->out;
    cm_grading_feed_passing(&m->prm.feed, o->sieve, CM_GRADING_NSIEVE, fp);
    for (int i = 0; i < CM_GRADING_NSIEVE; i++) {
        x[i] = (double)o->sieve[i] * gap_mm;
        feed[i] = (double)fp[i];
        prod[i] = (double)o->passing_pct[i];
    }
    ct_plot_init(&p);
    p.title = "Feed and product grading (cumulative % passing)";
    p.xlabel = "sieve size [mm]";
    p.ylabel = "passing [%]";
    p.logx = 1;
    p.fix_y = 1;
    p.ymin = 0.0;
    p.ymax = 100.0;
    p.grid = 1;
    p.legend = CT_LEGEND_BOTTOM_RIGHT;
    (void)snprintf(sub, sizeof sub,
                   "%d classes, t = %.4g; F80 %.3g mm, P80 %.3g mm, "
                   "F80/P80 %.3g (last tick)",
                   o->grading_k, (double)o->t, (double)o->F80 * gap_mm,
                   (double)o->P80 * gap_mm, (double)o->reduction_ratio);
    p.subtitle = sub;
    (void)ct_plot_add(&p, x, feed, CM_GRADING_NSIEVE, "feed");
    (void)ct_plot_add(&p, x, prod, CM_GRADING_NSIEVE, "product at the outlet");
    p80x[0] = x[0];
    p80x[1] = x[CM_GRADING_NSIEVE - 1];
    p80y[0] = p80y[1] = 80.0;
    (void)ct_plot_add_ref(&p, p80x, p80y, "80 % passing");
    if (ct_path_join(io, path, sizeof path, dir, "grading_curves.svg"))
        return CT_EXIT_FAIL;
    if (ct_plot_write(&p, path, 720.0, 480.0, io) != 0)
        return CT_EXIT_FAIL;
    if (log)
        (void)fprintf(log, "wrote %s\n", path);
    return 0;
}
