/* field_svg.c - speed colour map, velocity arrows and pressure contours
 * of a 2D flow state on its mapped mesh. */
#include "field_svg.h"

#include <math.h>
#include <string.h>

#include "svg.h"

#define FIG_W 1000.0
#define CBAR_SPACE 96.0    /* right of the plot: colour bar and labels */
#define SUB_MAX 6          /* sub-cells per element edge, at most      */
#define TARGET_CELLS 6000  /* about this many coloured sub-cells       */
#define N_ARROW_X 20       /* arrow columns                            */
#define N_ARROW_Y 5        /* arrow rows across the gap                */
#define MAX_LEVELS 48      /* pressure contour levels, at most         */
#define CBAR_STEPS 64      /* colour bar segments                      */

/* The solution sampled on the (s+1)^2 sub-cell corners of one element,
 * and the speed at the s^2 sub-cell centres. */
typedef struct {
    int s;
    double x[SUB_MAX + 1][SUB_MAX + 1], y[SUB_MAX + 1][SUB_MAX + 1];
    double p[SUB_MAX + 1][SUB_MAX + 1], sp[SUB_MAX + 1][SUB_MAX + 1];
    double csp[SUB_MAX][SUB_MAX];
} elem_samples;

typedef struct {
    const cm_flow *f;
    ct_frame fr;
    int s;                         /* sub-cells per element edge       */
    double smin, smax, pmin, pmax; /* sampled ranges                   */
    double slo, shi;               /* colour bar range (nice limits)   */
    ct_ticks sticks;
    int nlev;
    double lev[MAX_LEVELS], lev_step;
    double ymax;
} field_ctx;

static const ct_rgb k_black = {0, 0, 0};
static const ct_rgb k_white = {255, 255, 255};

/* ---- sampling --------------------------------------------------------- */
static double speed_of(const real_t v[5])
{
    return sqrt((double)v[2] * (double)v[2] + (double)v[3] * (double)v[3]);
}

static double ref_coord(int a, int s)
{
    return -1.0 + 2.0 * (double)a / (double)s;
}

static void sample_elem(const cm_flow *f, int i, int j, int s,
                        elem_samples *e)
{
    real_t v[5];
    e->s = s;
    for (int a = 0; a <= s; a++) {
        for (int b = 0; b <= s; b++) {
            (void)cm_flow_eval_ref(f, i, j, (real_t)ref_coord(a, s),
                                   (real_t)ref_coord(b, s), v);
            e->x[a][b] = (double)v[0];
            e->y[a][b] = (double)v[1];
            e->p[a][b] = (double)v[4];
            e->sp[a][b] = speed_of(v);
        }
    }
    for (int a = 0; a < s; a++) {
        for (int b = 0; b < s; b++) {
            double xi = ref_coord(2 * a + 1, 2 * s);
            double eta = ref_coord(2 * b + 1, 2 * s);
            (void)cm_flow_eval_ref(f, i, j, (real_t)xi, (real_t)eta, v);
            e->csp[a][b] = speed_of(v);
        }
    }
}

static void widen(double v, double *lo, double *hi, int *first)
{
    if (!isfinite(v))
        return;
    if (*first || v < *lo)
        *lo = v;
    if (*first || v > *hi)
        *hi = v;
    *first = 0;
}

static void elem_ranges(const elem_samples *e, field_ctx *c, int *fs,
                        int *fp)
{
    for (int a = 0; a <= e->s; a++) {
        for (int b = 0; b <= e->s; b++) {
            widen(e->sp[a][b], &c->smin, &c->smax, fs);
            widen(e->p[a][b], &c->pmin, &c->pmax, fp);
        }
    }
    for (int a = 0; a < e->s; a++)
        for (int b = 0; b < e->s; b++)
            widen(e->csp[a][b], &c->smin, &c->smax, fs);
}

static void field_ranges(field_ctx *c)
{
    static elem_samples e;
    const cm_flow_mesh *m = &c->f->mesh;
    int fs = 1, fp = 1;
    c->smin = c->smax = c->pmin = c->pmax = 0.0;
    for (int i = 0; i < m->nx; i++) {
        for (int j = 0; j < m->ny; j++) {
            sample_elem(c->f, i, j, c->s, &e);
            elem_ranges(&e, c, &fs, &fp);
        }
    }
}

/* ---- contour levels ------------------------------------------------------ */
static double nice_step10(double span)
{
    double raw = span / 10.0;
    double mag = pow(10.0, floor(log10(raw)));
    double f = raw / mag;
    return (f < 1.5 ? 1.0 : f < 3.0 ? 2.0 : f < 7.0 ? 5.0 : 10.0) * mag;
}

static void make_levels(field_ctx *c)
{
    double span = c->pmax - c->pmin, v = 0.0;
    c->nlev = 0;
    c->lev_step = 0.0;
    if (!(span > 1e-12 * (1.0 + fabs(c->pmax))))
        return;
    c->lev_step = nice_step10(span);
    v = ceil(c->pmin / c->lev_step) * c->lev_step;
    for (; v < c->pmax && c->nlev < MAX_LEVELS; v += c->lev_step)
        if (v > c->pmin)
            c->lev[c->nlev++] = fabs(v) < 1e-9 * c->lev_step ? 0.0 : v;
}

/* ---- layout ------------------------------------------------------------- */
static void plot_setup(ct_plot *p, const field_ctx *c, const char *title,
                       const char *subtitle)
{
    ct_plot_init(p);
    p->title = title;
    p->subtitle = subtitle;
    p->xlabel = "x   (outlet at x = 0, inlet at x = L; flow toward \u2212x)";
    p->ylabel = "y";
    p->legend = CT_LEGEND_NONE;
    p->grid = 0;
    p->fix_x = 1;
    p->xmin = 0.0;
    p->xmax = (double)c->f->mesh.geo.L;
    p->fix_y = 1;
    p->ymin = 0.0;
    p->ymax = c->ymax;
}

/* Height for equal x and y scales, kept within readable limits. */
static double layout(const ct_plot *p, field_ctx *c, ct_ticks *tx,
                     ct_ticks *ty)
{
    const double w = FIG_W - CBAR_SPACE, h0 = 400.0;
    double fh = 0.0, h = 0.0;
    ct_plot_layout(p, 0.0, 0.0, w, h0, &c->fr, tx, ty);
    fh = c->fr.width * c->ymax / p->xmax;
    fh = fh < 160.0 ? 160.0 : fh > 560.0 ? 560.0 : fh;
    h = h0 - c->fr.height + fh;
    ct_plot_layout(p, 0.0, 0.0, w, h, &c->fr, tx, ty);
    return h;
}

static double top_ymax(const cm_flow *f)
{
    const cm_flow_mesh *m = &f->mesh;
    double y = 1.0;
    for (int i = 0; i <= m->nx; i++) {
        double h = (double)m->y[CM_FLOW_NODE(m->ny, i, m->ny)];
        y = h > y ? h : y;
    }
    return y;
}

/* ---- colour --------------------------------------------------------------- */
static ct_rgb speed_colour(const field_ctx *c, double v)
{
    return ct_colormap((v - c->slo) / (c->shi - c->slo));
}

static void colour_elem(ct_svg *s, const field_ctx *c, const elem_samples *e)
{
    const ct_frame *fr = &c->fr;
    for (int a = 0; a < e->s; a++) {
        for (int b = 0; b < e->s; b++) {
            ct_rgb col = speed_colour(c, e->csp[a][b]);
            ct_stroke st = {col, 0.6, CT_DASH_SOLID};
            double px[4], py[4];
            const int ia[4] = {a, a + 1, a + 1, a};
            const int ib[4] = {b, b, b + 1, b + 1};
            for (int q = 0; q < 4; q++) {
                px[q] = ct_frame_x(fr, e->x[ia[q]][ib[q]]);
                py[q] = ct_frame_y(fr, e->y[ia[q]][ib[q]]);
            }
            ct_svg_polygon(s, px, py, 4, &st, &col);
        }
    }
}

static void draw_colour(ct_svg *s, const field_ctx *c)
{
    static elem_samples e;
    const cm_flow_mesh *m = &c->f->mesh;
    for (int i = 0; i < m->nx; i++) {
        for (int j = 0; j < m->ny; j++) {
            sample_elem(c->f, i, j, c->s, &e);
            colour_elem(s, c, &e);
        }
    }
}

static void colour_bar(ct_svg *s, const field_ctx *c)
{
    const ct_frame *fr = &c->fr;
    const double x0 = fr->left + fr->width + 24.0, w = 16.0;
    const double h = fr->height;
    ct_stroke box = {k_black, 1.0, CT_DASH_SOLID};
    ct_text_style ts = {12.0, CT_ANCHOR_START, 0.0, 0, k_black};
    char buf[48];
    for (int k = 0; k < CBAR_STEPS; k++) {
        double t = ((double)k + 0.5) / (double)CBAR_STEPS;
        ct_rgb col = ct_colormap(t);
        ct_svg_rect(s, x0, fr->top + h * (1.0 - (double)(k + 1) / CBAR_STEPS),
                    w, h / CBAR_STEPS + 0.5, NULL, &col);
    }
    ct_svg_rect(s, x0, fr->top, w, h, &box, NULL);
    for (int k = 0; k < c->sticks.n; k++) {
        double v = c->sticks.v[k];
        double y = fr->top + h * (1.0 - (v - c->slo) / (c->shi - c->slo));
        ct_svg_line(s, x0 + w, y, x0 + w + 4.0, y, &box);
        ct_tick_label(&c->sticks, v, buf, sizeof buf);
        ct_svg_text(s, x0 + w + 6.0, y + 4.0, buf, &ts);
    }
    ts.anchor = CT_ANCHOR_MIDDLE;
    ts.bold = 1;
    ct_svg_text(s, x0 + 0.5 * w, fr->top - 8.0, "|u|", &ts);
}

/* ---- pressure contours: marching squares on sub-cells --------------------- */
typedef struct {
    double best;       /* label placement score (smaller is better) */
    double lx, ly;     /* label position, data coordinates           */
    double target_eta; /* preferred y / h(x)                         */
} label_pick;

/* Point where level c crosses the edge between corners m and n. */
static void edge_point(const double *x, const double *y, const double *p,
                       int m, int n, double c, double *ox, double *oy)
{
    double t = (c - p[m]) / (p[n] - p[m]);
    *ox = x[m] + t * (x[n] - x[m]);
    *oy = y[m] + t * (y[n] - y[m]);
}

static void emit_segment(ct_svg *s, const field_ctx *c, double x0, double y0,
                         double x1, double y1, label_pick *lp)
{
    double mx = 0.5 * (x0 + x1), my = 0.5 * (y0 + y1);
    double h = (double)cm_h(&c->f->mesh.geo, (real_t)mx);
    double score = fabs(my / h - lp->target_eta);
    ct_svg_path_point(s, ct_frame_x(&c->fr, x0), ct_frame_y(&c->fr, y0), 1);
    ct_svg_path_point(s, ct_frame_x(&c->fr, x1), ct_frame_y(&c->fr, y1), 0);
    if (score < lp->best) {
        lp->best = score;
        lp->lx = mx;
        lp->ly = my;
    }
}

/* Corners 0..3 counter-clockwise; edge k joins corner k and k+1. */
static void cell_contour(ct_svg *s, const field_ctx *c, const double *x,
                         const double *y, const double *p, double lev,
                         label_pick *lp)
{
    double ex[4] = {0}, ey[4] = {0};
    int cut[4] = {0}, first = 0, second = 0, n = 0;
    for (int k = 0; k < 4; k++) {
        int q = (k + 1) % 4;
        cut[k] = (p[k] >= lev) != (p[q] >= lev);
        if (!cut[k])
            continue;
        edge_point(x, y, p, k, q, lev, &ex[k], &ey[k]);
        if (n++ == 0)
            first = k;
        else
            second = k;
    }
    if (n == 2) {
        emit_segment(s, c, ex[first], ey[first], ex[second], ey[second], lp);
    } else if (n == 4) {
        /* saddle: the centre value decides which corners are cut off */
        double centre = 0.25 * (p[0] + p[1] + p[2] + p[3]);
        int e0 = ((centre >= lev) == (p[0] >= lev)) ? 0 : 3;
        emit_segment(s, c, ex[e0], ey[e0], ex[(e0 + 1) % 4],
                     ey[(e0 + 1) % 4], lp);
        emit_segment(s, c, ex[(e0 + 2) % 4], ey[(e0 + 2) % 4],
                     ex[(e0 + 3) % 4], ey[(e0 + 3) % 4], lp);
    }
}

static void elem_contour(ct_svg *s, const field_ctx *c, const elem_samples *e,
                         double lev, label_pick *lp)
{
    for (int a = 0; a < e->s; a++) {
        for (int b = 0; b < e->s; b++) {
            const int ia[4] = {a, a + 1, a + 1, a};
            const int ib[4] = {b, b, b + 1, b + 1};
            double x[4], y[4], p[4];
            for (int q = 0; q < 4; q++) {
                x[q] = e->x[ia[q]][ib[q]];
                y[q] = e->y[ia[q]][ib[q]];
                p[q] = e->p[ia[q]][ib[q]];
            }
            cell_contour(s, c, x, y, p, lev, lp);
        }
    }
}

/* Placed label boxes, so that labels never overlap. */
typedef struct {
    int n;
    double x0[MAX_LEVELS], y0[MAX_LEVELS], x1[MAX_LEVELS], y1[MAX_LEVELS];
} label_boxes;

static int box_free(const label_boxes *b, double x0, double y0, double x1,
                    double y1)
{
    for (int k = 0; k < b->n; k++)
        if (x0 < b->x1[k] && b->x0[k] < x1 && y0 < b->y1[k] &&
            b->y0[k] < y1)
            return 0;
    return 1;
}

static void contour_label(ct_svg *s, const field_ctx *c, double lev,
                          const label_pick *lp, label_boxes *b)
{
    ct_ticks t;
    ct_text_style ts = {11.0, CT_ANCHOR_MIDDLE, 0.0, 0, k_black};
    char buf[48];
    double px = ct_frame_x(&c->fr, lp->lx), py = ct_frame_y(&c->fr, lp->ly);
    double w = 0.0;
    memset(&t, 0, sizeof t);
    t.step = c->lev_step;
    ct_tick_label(&t, lev, buf, sizeof buf);
    w = ct_svg_text_width(buf, ts.size) + 4.0;
    if (b->n >= MAX_LEVELS || px - 0.5 * w < c->fr.left ||
        px + 0.5 * w > c->fr.left + c->fr.width ||
        !box_free(b, px - 0.5 * w, py - 7.0, px + 0.5 * w, py + 6.0))
        return; /* no room: this level stays unlabelled */
    b->x0[b->n] = px - 0.5 * w;
    b->y0[b->n] = py - 7.0;
    b->x1[b->n] = px + 0.5 * w;
    b->y1[b->n] = py + 6.0;
    b->n++;
    ct_svg_rect(s, px - 0.5 * w, py - 7.0, w, 13.0, NULL, &k_white);
    ct_svg_text(s, px, py + 4.0, buf, &ts);
}

/* The level lines; the label positions are returned in picks. */
static void draw_contours(ct_svg *s, const field_ctx *c, label_pick *picks)
{
    static elem_samples e;
    const cm_flow_mesh *m = &c->f->mesh;
    ct_stroke st = {{255, 255, 255}, 1.0, CT_DASH_SOLID};
    for (int l = 0; l < c->nlev; l++) {
        picks[l].best = HUGE_VAL;
        picks[l].target_eta = l % 2 ? 0.68 : 0.32;
        ct_svg_path_begin(s, &st);
        for (int i = 0; i < m->nx; i++) {
            for (int j = 0; j < m->ny; j++) {
                sample_elem(c->f, i, j, c->s, &e);
                elem_contour(s, c, &e, c->lev[l], &picks[l]);
            }
        }
        ct_svg_path_end(s);
    }
}

static void draw_labels(ct_svg *s, const field_ctx *c,
                        const label_pick *picks)
{
    static label_boxes b;
    b.n = 0;
    for (int l = 0; l < c->nlev; l++)
        if (picks[l].best < HUGE_VAL)
            contour_label(s, c, c->lev[l], &picks[l], &b);
}

/* ---- arrows --------------------------------------------------------------- */
static void arrow_sample(const field_ctx *c, int col, int row, real_t v[5])
{
    const cm_channel *g = &c->f->mesh.geo;
    double x = (double)g->L * ((double)col + 0.5) / N_ARROW_X;
    double y = ((double)row + 0.5) / N_ARROW_Y * (double)cm_h(g, (real_t)x);
    (void)cm_flow_eval(c->f, (real_t)x, (real_t)y, v);
}

static double arrow_umax(const field_ctx *c)
{
    real_t v[5];
    double umax = 0.0;
    for (int col = 0; col < N_ARROW_X; col++) {
        for (int row = 0; row < N_ARROW_Y; row++) {
            arrow_sample(c, col, row, v);
            umax = speed_of(v) > umax ? speed_of(v) : umax;
        }
    }
    return umax;
}

static void draw_arrow(ct_svg *s, double x, double y, double dx, double dy)
{
    double len = sqrt(dx * dx + dy * dy);
    double head = len * 0.4 < 8.0 ? len * 0.4 : 8.0;
    ct_stroke under = {k_black, 3.0, CT_DASH_SOLID};
    ct_stroke over = {k_white, 1.3, CT_DASH_SOLID};
    if (len < 2.0)
        return;
    ct_svg_arrow(s, x - 0.5 * dx, y - 0.5 * dy, x + 0.5 * dx, y + 0.5 * dy,
                 head + 1.5, &under);
    ct_svg_arrow(s, x - 0.5 * dx, y - 0.5 * dy, x + 0.5 * dx, y + 0.5 * dy,
                 head, &over);
}

static double draw_arrows(ct_svg *s, const field_ctx *c)
{
    const ct_frame *fr = &c->fr;
    const double kx = fr->width / (double)c->f->mesh.geo.L;
    const double ky = fr->height / c->ymax;
    const double lmax = 0.9 * fr->width / N_ARROW_X;
    double umax = arrow_umax(c);
    real_t v[5];
    if (!(umax > 0.0))
        return 0.0;
    for (int col = 0; col < N_ARROW_X; col++) {
        for (int row = 0; row < N_ARROW_Y; row++) {
            double sp = 0.0, g = 0.0;
            arrow_sample(c, col, row, v);
            sp = speed_of(v);
            if (!(sp > 0.0))
                continue;
            /* length lmax sqrt(|u|/umax): slow regions stay visible */
            g = lmax * sqrt(sp / umax) / (sp * kx);
            draw_arrow(s, ct_frame_x(fr, (double)v[0]),
                       ct_frame_y(fr, (double)v[1]),
                       g * kx * (double)v[2], -g * ky * (double)v[3]);
        }
    }
    return umax;
}

/* ---- walls ------------------------------------------------------------------ */
static void draw_walls(ct_svg *s, const field_ctx *c)
{
    const cm_flow_mesh *m = &c->f->mesh;
    ct_stroke st = {k_black, 1.8, CT_DASH_SOLID};
    ct_svg_path_begin(s, &st);
    for (int i = 0; i <= m->nx; i++) {
        int k = CM_FLOW_NODE(m->ny, i, m->ny);
        ct_svg_path_point(s, ct_frame_x(&c->fr, (double)m->x[k]),
                          ct_frame_y(&c->fr, (double)m->y[k]), i == 0);
    }
    ct_svg_path_point(s, ct_frame_x(&c->fr, 0.0), ct_frame_y(&c->fr, 0.0), 1);
    ct_svg_path_point(s, ct_frame_x(&c->fr, (double)m->geo.L),
                      ct_frame_y(&c->fr, 0.0), 0);
    ct_svg_path_end(s);
}

/* ---- the picture ------------------------------------------------------------ */
static void setup_ctx(field_ctx *c, const cm_flow *f)
{
    int nelem = f->mesh.nx * f->mesh.ny;
    memset(c, 0, sizeof *c);
    c->f = f;
    c->s = (int)floor(sqrt((double)TARGET_CELLS / (double)nelem));
    c->s = c->s < 1 ? 1 : c->s > SUB_MAX ? SUB_MAX : c->s;
    c->ymax = top_ymax(f);
    field_ranges(c);
    c->slo = c->smin;
    c->shi = c->smax;
    ct_ticks_make(&c->slo, &c->shi, 0, &c->sticks);
    make_levels(c);
}

static void legend_line(char *buf, size_t size, const char *subtitle,
                        const field_ctx *c, double umax)
{
    (void)snprintf(buf, size,
                   "%s%scolour: speed |u| (bar, right); white arrows: velocity "
                   "direction, length \u221d \u221a|u| (longest: |u| = "
                   "%.3g); white lines: pressure p every %.3g",
                   subtitle ? subtitle : "", subtitle ? "\n" : "", umax,
                   c->lev_step);
}

int ct_field_svg_write(const ct_io *io, const char *path, const cm_flow *f,
                       const char *title, const char *subtitle)
{
    static field_ctx c;
    static label_pick picks[MAX_LEVELS];
    static char sub[1024];
    ct_plot p;
    ct_ticks tx, ty;
    ct_svg s;
    double h = 0.0;
    FILE *out = NULL;
    setup_ctx(&c, f);
    legend_line(sub, sizeof sub, subtitle, &c, arrow_umax(&c));
    plot_setup(&p, &c, title, sub);
    h = layout(&p, &c, &tx, &ty);
    out = ct_out_open(io, path);
    if (!out)
        return CT_EXIT_FAIL;
    ct_svg_begin(&s, out, FIG_W, h);
    ct_svg_clip_begin(&s, c.fr.left, c.fr.top, c.fr.width, c.fr.height);
    draw_colour(&s, &c);
    draw_contours(&s, &c, picks);
    (void)draw_arrows(&s, &c);
    draw_labels(&s, &c, picks);
    draw_walls(&s, &c);
    ct_svg_group_end(&s);
    ct_plot_axes(&p, &s, &c.fr, &tx, &ty);
    colour_bar(&s, &c);
    ct_svg_end(&s);
    return ct_out_close(io, out, path, 0) == 0 ? 0 : CT_EXIT_FAIL;
}
