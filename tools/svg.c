/* svg.c - SVG canvas, data-to-pixel frames, ticks and line plots. */
#include "svg.h"

#include <math.h>
#include <string.h>

/* ===================================================================== */
/* Layer 1: canvas                                                        */
/* ===================================================================== */
#define PX_LIMIT 1.0e5 /* keep coordinates of off-range data printable */

/* A pixel coordinate: finite, clamped, two decimals. */
static void px(FILE *f, double v)
{
    if (!isfinite(v))
        v = 0.0;
    if (v > PX_LIMIT)
        v = PX_LIMIT;
    if (v < -PX_LIMIT)
        v = -PX_LIMIT;
    (void)fprintf(f, "%.2f", v);
}

static void attr_px(FILE *f, const char *name, double v)
{
    (void)fprintf(f, " %s=\"", name);
    px(f, v);
    (void)fputc('"', f);
}

static void colour_attr(FILE *f, const char *name, ct_rgb c)
{
    (void)fprintf(f, " %s=\"#%02x%02x%02x\"", name, (unsigned)c.r,
                  (unsigned)c.g, (unsigned)c.b);
}

static const char *dash_pattern(int dash)
{
    static const char *const pat[CT_DASH_COUNT] = {NULL, "8,4", "2,3",
                                                   "8,3,2,3", "14,4"};
    return (dash > 0 && dash < CT_DASH_COUNT) ? pat[dash] : NULL;
}

static void stroke_attrs(FILE *f, const ct_stroke *st)
{
    const char *pat = NULL;
    if (!st) {
        (void)fputs(" stroke=\"none\"", f);
        return;
    }
    pat = dash_pattern(st->dash);
    colour_attr(f, "stroke", st->colour);
    attr_px(f, "stroke-width", st->width);
    if (pat)
        (void)fprintf(f, " stroke-dasharray=\"%s\"", pat);
}

static void fill_attr(FILE *f, const ct_rgb *fill)
{
    if (fill)
        colour_attr(f, "fill", *fill);
    else
        (void)fputs(" fill=\"none\"", f);
}

void ct_svg_begin(ct_svg *s, FILE *f, double w, double h)
{
    static const ct_rgb white = {255, 255, 255};
    memset(s, 0, sizeof *s);
    s->f = f;
    s->w = w;
    s->h = h;
    (void)fputs("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
                "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\"",
                f);
    attr_px(f, "width", w);
    attr_px(f, "height", h);
    (void)fputs(" viewBox=\"0 0 ", f);
    px(f, w);
    (void)fputc(' ', f);
    px(f, h);
    (void)fputs("\" font-family=\"DejaVu Sans, Arial, Helvetica, "
                "sans-serif\">\n",
                f);
    ct_svg_rect(s, 0.0, 0.0, w, h, NULL, &white);
}

void ct_svg_end(ct_svg *s)
{
    (void)fputs("</svg>\n", s->f);
}

void ct_svg_line(ct_svg *s, double x0, double y0, double x1, double y1,
                 const ct_stroke *st)
{
    (void)fputs("<line", s->f);
    attr_px(s->f, "x1", x0);
    attr_px(s->f, "y1", y0);
    attr_px(s->f, "x2", x1);
    attr_px(s->f, "y2", y1);
    stroke_attrs(s->f, st);
    (void)fputs("/>\n", s->f);
}

void ct_svg_rect(ct_svg *s, double x, double y, double w, double h,
                 const ct_stroke *st, const ct_rgb *fill)
{
    (void)fputs("<rect", s->f);
    attr_px(s->f, "x", x);
    attr_px(s->f, "y", y);
    attr_px(s->f, "width", w);
    attr_px(s->f, "height", h);
    stroke_attrs(s->f, st);
    fill_attr(s->f, fill);
    (void)fputs("/>\n", s->f);
}

void ct_svg_polygon(ct_svg *s, const double *pxs, const double *pys, int n,
                    const ct_stroke *st, const ct_rgb *fill)
{
    (void)fputs("<polygon points=\"", s->f);
    for (int i = 0; i < n; i++) {
        if (i)
            (void)fputc(' ', s->f);
        px(s->f, pxs[i]);
        (void)fputc(',', s->f);
        px(s->f, pys[i]);
    }
    (void)fputc('"', s->f);
    stroke_attrs(s->f, st);
    fill_attr(s->f, fill);
    (void)fputs("/>\n", s->f);
}

static void marker_cross(ct_svg *s, double x, double y, double r,
                         ct_rgb colour)
{
    ct_stroke st = {colour, 1.5, CT_DASH_SOLID};
    ct_svg_line(s, x - r, y - r, x + r, y + r, &st);
    ct_svg_line(s, x - r, y + r, x + r, y - r, &st);
}

static void marker_circle(ct_svg *s, double x, double y, double r,
                          ct_rgb colour)
{
    (void)fputs("<circle", s->f);
    attr_px(s->f, "cx", x);
    attr_px(s->f, "cy", y);
    attr_px(s->f, "r", r);
    fill_attr(s->f, &colour);
    (void)fputs("/>\n", s->f);
}

void ct_svg_marker(ct_svg *s, double x, double y, int shape, double size,
                   ct_rgb colour)
{
    double r = 0.5 * size;
    double xs[4], ys[4];
    if (shape == CT_MARK_CIRCLE) {
        marker_circle(s, x, y, r, colour);
    } else if (shape == CT_MARK_SQUARE) {
        ct_svg_rect(s, x - r, y - r, size, size, NULL, &colour);
    } else if (shape == CT_MARK_TRIANGLE) {
        xs[0] = x;     ys[0] = y - 1.15 * r;
        xs[1] = x + r; ys[1] = y + 0.85 * r;
        xs[2] = x - r; ys[2] = y + 0.85 * r;
        ct_svg_polygon(s, xs, ys, 3, NULL, &colour);
    } else if (shape == CT_MARK_DIAMOND) {
        xs[0] = x;         ys[0] = y - 1.2 * r;
        xs[1] = x + r;     ys[1] = y;
        xs[2] = x;         ys[2] = y + 1.2 * r;
        xs[3] = x - r;     ys[3] = y;
        ct_svg_polygon(s, xs, ys, 4, NULL, &colour);
    } else if (shape == CT_MARK_CROSS) {
        marker_cross(s, x, y, r, colour);
    }
}

void ct_svg_arrow(ct_svg *s, double x0, double y0, double x1, double y1,
                  double head, const ct_stroke *st)
{
    double dx = x1 - x0, dy = y1 - y0;
    double len = sqrt(dx * dx + dy * dy);
    double xs[3], ys[3];
    if (!(len > 0.0) || !isfinite(len))
        return;
    dx /= len;
    dy /= len;
    if (head > len)
        head = len;
    ct_svg_line(s, x0, y0, x1 - 0.8 * head * dx, y1 - 0.8 * head * dy, st);
    xs[0] = x1;
    ys[0] = y1;
    xs[1] = x1 - head * dx - 0.4 * head * dy;
    ys[1] = y1 - head * dy + 0.4 * head * dx;
    xs[2] = x1 - head * dx + 0.4 * head * dy;
    ys[2] = y1 - head * dy - 0.4 * head * dx;
    ct_svg_polygon(s, xs, ys, 3, NULL, &st->colour);
}

/* ---- text ------------------------------------------------------------ */
static void put_escaped(FILE *f, unsigned char c)
{
    switch (c) {
    case '&': (void)fputs("&amp;", f); break;
    case '<': (void)fputs("&lt;", f); break;
    case '>': (void)fputs("&gt;", f); break;
    case '"': (void)fputs("&quot;", f); break;
    case '\'': (void)fputs("&apos;", f); break;
    default:
        if (c >= 0x20) /* control characters are not allowed in XML */
            (void)fputc(c, f);
        break;
    }
}

static int is_script(const char *t)
{
    return (t[0] == '_' || t[0] == '^') && t[1] == '{';
}

/* Write one _{..} or ^{..} script starting at t; returns the characters
 * consumed and sets *back to the baseline shift that undoes it. */
static size_t put_script(FILE *f, const char *t, double size, double pend,
                         double *back)
{
    double dy = t[0] == '_' ? 0.25 * size : -0.4 * size;
    size_t i = 2;
    (void)fprintf(f, "<tspan dy=\"%.2f\" font-size=\"%.2f\">", dy + pend,
                  0.75 * size);
    for (; t[i] && t[i] != '}'; i++)
        put_escaped(f, (unsigned char)t[i]);
    (void)fputs("</tspan>", f);
    *back = -dy;
    return t[i] ? i + 1 : i;
}

static void put_marked_up(FILE *f, const char *t, double size)
{
    double pend = 0.0;
    int open = 0;
    while (*t) {
        if (is_script(t)) {
            if (open)
                (void)fputs("</tspan>", f);
            open = 0;
            t += put_script(f, t, size, pend, &pend);
            continue;
        }
        if (pend != 0.0) {
            (void)fprintf(f, "<tspan dy=\"%.2f\">", pend);
            open = 1;
            pend = 0.0;
        }
        put_escaped(f, (unsigned char)*t++);
    }
    if (open)
        (void)fputs("</tspan>", f);
}

static const char *anchor_name(int a)
{
    return a == CT_ANCHOR_MIDDLE ? "middle"
           : a == CT_ANCHOR_END  ? "end"
                                 : "start";
}

void ct_svg_text(ct_svg *s, double x, double y, const char *text,
                 const ct_text_style *ts)
{
    FILE *f = s->f;
    (void)fputs("<text xml:space=\"preserve\"", f);
    attr_px(f, "x", x);
    attr_px(f, "y", y);
    attr_px(f, "font-size", ts->size);
    (void)fprintf(f, " text-anchor=\"%s\"", anchor_name(ts->anchor));
    colour_attr(f, "fill", ts->colour);
    if (ts->bold)
        (void)fputs(" font-weight=\"bold\"", f);
    if (ts->rotate != 0.0) {
        (void)fprintf(f, " transform=\"rotate(%.2f ", ts->rotate);
        px(f, x);
        (void)fputc(' ', f);
        px(f, y);
        (void)fputs(")\"", f);
    }
    (void)fputc('>', f);
    put_marked_up(f, text, ts->size);
    (void)fputs("</text>\n", f);
}

double ct_svg_text_width(const char *text, double size)
{
    double w = 0.0, scale = 1.0;
    for (const char *t = text; *t; t++) {
        unsigned char c = (unsigned char)*t;
        if (is_script(t)) {
            scale = 0.75;
            t++;
        } else if (c == '}' && scale < 1.0) {
            scale = 1.0;
        } else if ((c & 0xC0) != 0x80) { /* count UTF-8 lead bytes */
            w += 0.6 * size * scale;
        }
    }
    return w;
}

/* ---- paths and groups ------------------------------------------------ */
void ct_svg_path_begin(ct_svg *s, const ct_stroke *st)
{
    (void)fputs("<path fill=\"none\" stroke-linejoin=\"round\"", s->f);
    stroke_attrs(s->f, st);
    (void)fputs(" d=\"", s->f);
    s->in_path = 1;
    s->path_pen = 0;
}

void ct_svg_path_point(ct_svg *s, double x, double y, int move_to)
{
    if (!s->in_path)
        return;
    if (s->path_pen && s->path_pen % 8 == 0)
        (void)fputc('\n', s->f);
    (void)fputs(move_to || !s->path_pen ? "M" : " L", s->f);
    px(s->f, x);
    (void)fputc(' ', s->f);
    px(s->f, y);
    s->path_pen++;
}

void ct_svg_path_end(ct_svg *s)
{
    if (!s->in_path)
        return;
    if (!s->path_pen)
        (void)fputs("M0 0", s->f);
    (void)fputs("\"/>\n", s->f);
    s->in_path = 0;
}

void ct_svg_clip_begin(ct_svg *s, double x, double y, double w, double h)
{
    int id = ++s->nclip;
    (void)fprintf(s->f, "<defs><clipPath id=\"clip%d\">", id);
    (void)fputs("<rect", s->f);
    attr_px(s->f, "x", x);
    attr_px(s->f, "y", y);
    attr_px(s->f, "width", w);
    attr_px(s->f, "height", h);
    (void)fprintf(s->f, "/></clipPath></defs>\n<g clip-path=\"url(#clip%d)\">\n",
                  id);
}

void ct_svg_group_end(ct_svg *s)
{
    (void)fputs("</g>\n", s->f);
}

/* ---- colours ----------------------------------------------------------- */
ct_rgb ct_palette(int i)
{
    /* Okabe-Ito colour-blind-safe set, yellow darkened for white paper. */
    static const ct_rgb pal[8] = {
        {0, 114, 178}, {213, 94, 0},  {0, 158, 115}, {204, 121, 167},
        {230, 159, 0}, {86, 180, 233}, {0, 0, 0},    {150, 130, 0}};
    if (i < 0)
        i = -i;
    return pal[i % 8];
}

static unsigned char lerp_byte(unsigned char a, unsigned char b, double t)
{
    double v = (double)a + ((double)b - (double)a) * t;
    return (unsigned char)(v < 0.0 ? 0.0 : v > 255.0 ? 255.0 : v + 0.5);
}

ct_rgb ct_colormap(double t)
{
    /* Anchors close to viridis. */
    static const ct_rgb a[5] = {{68, 1, 84},    {59, 82, 139}, {33, 145, 140},
                                {94, 201, 98}, {253, 231, 37}};
    ct_rgb c;
    double u = 0.0;
    int k = 0;
    if (!(t > 0.0))
        t = 0.0;
    if (t > 1.0)
        t = 1.0;
    u = t * 4.0;
    k = (int)u;
    if (k > 3)
        k = 3;
    u -= (double)k;
    c.r = lerp_byte(a[k].r, a[k + 1].r, u);
    c.g = lerp_byte(a[k].g, a[k + 1].g, u);
    c.b = lerp_byte(a[k].b, a[k + 1].b, u);
    return c;
}

/* ===================================================================== */
/* Layer 2: frame and ticks                                               */
/* ===================================================================== */
static double axis_coord(int log, double v)
{
    return log ? log10(v) : v;
}

double ct_axis_px(const ct_axis_map *m, double v)
{
    double a = axis_coord(m->log, m->d0), b = axis_coord(m->log, m->d1);
    double t = (axis_coord(m->log, v) - a) / (b - a);
    return m->p0 + t * (m->p1 - m->p0);
}

double ct_frame_x(const ct_frame *fr, double v)
{
    return ct_axis_px(&fr->x, v);
}

double ct_frame_y(const ct_frame *fr, double v)
{
    return ct_axis_px(&fr->y, v);
}

int ct_frame_ok(const ct_frame *fr, double x, double y)
{
    if (!isfinite(x) || !isfinite(y))
        return 0;
    if ((fr->x.log && !(x > 0.0)) || (fr->y.log && !(y > 0.0)))
        return 0;
    return 1;
}

static double nice_step(double span, int target)
{
    double raw = span / (double)target;
    double mag = pow(10.0, floor(log10(raw)));
    double f = raw / mag;
    double nice = f < 1.5 ? 1.0 : f < 3.0 ? 2.0 : f < 7.0 ? 5.0 : 10.0;
    return nice * mag;
}

static void widen_degenerate(double *lo, double *hi, int log)
{
    if (*hi > *lo)
        return;
    if (log) {
        *lo /= 10.0;
        *hi *= 10.0;
    } else {
        double d = fabs(*lo) > 0.0 ? 0.1 * fabs(*lo) : 1.0;
        *lo -= d;
        *hi += d;
    }
}

static void ticks_linear(double *lo, double *hi, int widen, ct_ticks *t)
{
    double step = nice_step(*hi - *lo, 5);
    double first = ceil(*lo / step - 1e-9) * step;
    if (widen) {
        *lo = floor(*lo / step + 1e-9) * step;
        *hi = ceil(*hi / step - 1e-9) * step;
        first = *lo;
    }
    t->step = step;
    for (int i = 0; i < CT_MAX_TICKS; i++) {
        double v = first + (double)i * step;
        if (v > *hi + 1e-9 * step)
            break;
        t->v[t->n++] = fabs(v) < 1e-9 * step ? 0.0 : v;
    }
}

static void log_minor(double lo, double hi, int e0, int e1, ct_ticks *t)
{
    if (e1 - e0 > 6)
        return;
    for (int e = e0; e < e1; e++) {
        for (int m = 2; m <= 9 && t->nminor < CT_MAX_TICKS; m++) {
            double v = (double)m * pow(10.0, (double)e);
            if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9))
                t->minor[t->nminor++] = v;
        }
    }
}

static void ticks_log(double *lo, double *hi, int widen, ct_ticks *t)
{
    int e0 = (int)floor(log10(*lo) + 1e-9);
    int e1 = (int)ceil(log10(*hi) - 1e-9);
    int stride = 1;
    if (e1 <= e0)
        e1 = e0 + 1;
    if (widen) {
        *lo = pow(10.0, (double)e0);
        *hi = pow(10.0, (double)e1);
    }
    stride = (e1 - e0 + 7) / 8;
    t->step = (double)stride;
    for (int e = e0; e <= e1 && t->n < CT_MAX_TICKS; e += stride) {
        double v = pow(10.0, (double)e);
        if (v >= *lo * (1 - 1e-9) && v <= *hi * (1 + 1e-9))
            t->v[t->n++] = v;
    }
    log_minor(*lo, *hi, e0, e1, t);
}

void ct_ticks_make(double *lo, double *hi, int log, ct_ticks *t)
{
    memset(t, 0, sizeof *t);
    t->log = log;
    widen_degenerate(lo, hi, log);
    if (log)
        ticks_log(lo, hi, 1, t);
    else
        ticks_linear(lo, hi, 1, t);
}

/* Ticks inside a fixed range (no widening). */
static void ticks_fixed(double lo, double hi, int log, ct_ticks *t)
{
    memset(t, 0, sizeof *t);
    t->log = log;
    if (log)
        ticks_log(&lo, &hi, 0, t);
    else
        ticks_linear(&lo, &hi, 0, t);
}

/* Replace a leading '-' by the typographic minus U+2212. */
static void typographic_minus(char *buf, size_t size)
{
    char tmp[64];
    if (buf[0] != '-' || strlen(buf) + 3 > sizeof tmp)
        return;
    (void)snprintf(tmp, sizeof tmp, "\xe2\x88\x92%s", buf + 1);
    (void)snprintf(buf, size, "%s", tmp);
}

void ct_tick_label(const ct_ticks *t, double v, char *buf, size_t size)
{
    ct_tick_label_plain(t, v, buf, size);
    typographic_minus(buf, size);
}

static void tick_label_log(double v, char *buf, size_t size)
{
    int e = (int)lround(log10(v));
    if (e == 0)
        (void)snprintf(buf, size, "1");
    else if (e == 1)
        (void)snprintf(buf, size, "10");
    else
        (void)snprintf(buf, size, "10^{%d}", e);
}

/* Significant digits that tell ticks step apart at v (3 to 12). */
static int tick_digits(double v, double step)
{
    int d = 3;
    if (fabs(v) > 0.0 && step > 0.0 && isfinite(v) && isfinite(step))
        d = (int)(floor(log10(fabs(v))) - floor(log10(step))) + 1;
    return d < 3 ? 3 : d > 12 ? 12 : d;
}

void ct_tick_label_plain(const ct_ticks *t, double v, char *buf, size_t size)
{
    if (t->log) {
        tick_label_log(v, buf, size);
    } else if (t->step < 1e-4 || fabs(v) >= 1e5) {
        (void)snprintf(buf, size, "%.*g", tick_digits(v, t->step), v);
    } else {
        int dec = t->step >= 1.0 ? 0 : (int)(-floor(log10(t->step) + 1e-9));
        (void)snprintf(buf, size, "%.*f", dec, v);
    }
}

/* ===================================================================== */
/* Layer 3: line plots                                                    */
/* ===================================================================== */
static const ct_rgb k_black = {0, 0, 0};
static const ct_rgb k_grey = {110, 110, 110};
static const ct_rgb k_light = {225, 225, 225};

void ct_plot_init(ct_plot *p)
{
    memset(p, 0, sizeof *p);
    p->legend = CT_LEGEND_TOP_RIGHT;
    p->grid = 1;
}

ct_series *ct_plot_add(ct_plot *p, const double *x, const double *y, int n,
                       const char *label)
{
    ct_series *s = NULL;
    if (p->nseries >= CT_PLOT_MAX_SERIES)
        return NULL;
    s = &p->series[p->nseries];
    memset(s, 0, sizeof *s);
    s->x = x;
    s->y = y;
    s->n = n;
    s->label = label;
    s->style = p->nseries;
    s->dash = -1;
    p->nseries++;
    return s;
}

ct_series *ct_plot_add_ref(ct_plot *p, const double *x2, const double *y2,
                           const char *label)
{
    ct_series *s = ct_plot_add(p, x2, y2, 2, label);
    if (s) {
        s->style = -1; /* grey */
        s->dash = CT_DASH_DASHED;
        s->width = 1.2;
        s->no_autorange = 1;
    }
    return s;
}

static double font_size(const ct_plot *p)
{
    return p->font > 0.0 ? p->font : 13.0;
}

static ct_stroke series_stroke(const ct_series *s)
{
    ct_stroke st;
    st.colour = s->style < 0 ? k_grey : ct_palette(s->style);
    st.width = s->width > 0.0 ? s->width : 2.0;
    st.dash = s->dash >= 0 ? s->dash : (s->style < 0 ? 0 : s->style) % CT_DASH_COUNT;
    return st;
}

/* Data range of one axis over all series (finite; > 0 on a log axis). */
static int data_range(const ct_plot *p, int yaxis, int log, double *lo,
                      double *hi)
{
    int found = 0;
    for (int k = 0; k < p->nseries; k++) {
        const ct_series *s = &p->series[k];
        const double *v = yaxis ? s->y : s->x;
        if (s->no_autorange)
            continue;
        for (int i = 0; i < s->n; i++) {
            if (!isfinite(v[i]) || (log && !(v[i] > 0.0)))
                continue;
            if (!found || v[i] < *lo)
                *lo = v[i];
            if (!found || v[i] > *hi)
                *hi = v[i];
            found = 1;
        }
    }
    return found;
}

static void axis_ticks(const ct_plot *p, int yaxis, double *lo, double *hi,
                       ct_ticks *t)
{
    int log = yaxis ? p->logy : p->logx;
    int fix = yaxis ? p->fix_y : p->fix_x;
    if (fix) {
        *lo = yaxis ? p->ymin : p->xmin;
        *hi = yaxis ? p->ymax : p->xmax;
        widen_degenerate(lo, hi, log);
        ticks_fixed(*lo, *hi, log, t);
        return;
    }
    *lo = log ? 1.0 : 0.0;
    *hi = log ? 10.0 : 1.0;
    (void)data_range(p, yaxis, log, lo, hi);
    ct_ticks_make(lo, hi, log, t);
}

static double max_label_width(const ct_ticks *t, double size)
{
    char buf[48];
    double w = 0.0;
    for (int i = 0; i < t->n; i++) {
        double lw = 0.0;
        ct_tick_label(t, t->v[i], buf, sizeof buf);
        lw = ct_svg_text_width(buf, size);
        if (lw > w)
            w = lw;
    }
    return w;
}

static int legend_entries(const ct_plot *p)
{
    int n = 0;
    for (int k = 0; k < p->nseries; k++)
        if (p->series[k].label)
            n++;
    return n;
}

static void legend_size(const ct_plot *p, double *w, double *h)
{
    double f = font_size(p), lw = 0.0;
    int n = legend_entries(p);
    for (int k = 0; k < p->nseries; k++) {
        double tw = 0.0;
        if (!p->series[k].label)
            continue;
        tw = ct_svg_text_width(p->series[k].label, f);
        if (tw > lw)
            lw = tw;
    }
    if (p->legend_title) {
        double tw = ct_svg_text_width(p->legend_title, f);
        if (tw > lw + 38.0)
            lw = tw - 38.0;
        n++;
    }
    *w = lw + 56.0;
    *h = (double)n * 1.5 * f + 10.0;
}

/* Lines of a subtitle ('\n' separates them). */
static int subtitle_lines(const ct_plot *p)
{
    int n = 0;
    if (!p->subtitle)
        return 0;
    for (const char *c = p->subtitle; *c; c++)
        n += *c == '\n';
    return n + 1;
}

void ct_plot_layout(const ct_plot *p, double x, double y, double w, double h,
                    ct_frame *fr, ct_ticks *tx, ct_ticks *ty)
{
    double f = font_size(p), lw = 0.0, lh = 0.0;
    double xlo = 0, xhi = 1, ylo = 0, yhi = 1;
    double left = 0, right = 20.0, top = 12.0, bottom = 0;
    axis_ticks(p, 0, &xlo, &xhi, tx);
    axis_ticks(p, 1, &ylo, &yhi, ty);
    left = 14.0 + (p->ylabel ? 1.6 * f : 0.0) + max_label_width(ty, f) + 8.0;
    bottom = 10.0 + 1.5 * f + (p->xlabel ? 1.7 * f : 0.0);
    top += (p->title ? 1.6 * f : 0.0) + 1.3 * f * (double)subtitle_lines(p);
    if (p->legend == CT_LEGEND_RIGHT) {
        legend_size(p, &lw, &lh);
        right += lw + 10.0;
    }
    fr->left = x + left;
    fr->top = y + top;
    fr->width = w - left - right;
    fr->height = h - top - bottom;
    fr->x = (ct_axis_map){xlo, xhi, fr->left, fr->left + fr->width, p->logx};
    fr->y = (ct_axis_map){ylo, yhi, fr->top + fr->height, fr->top, p->logy};
}

/* ---- axes ------------------------------------------------------------ */
static ct_text_style text_style(double size, int anchor)
{
    ct_text_style ts;
    ts.size = size;
    ts.anchor = anchor;
    ts.rotate = 0.0;
    ts.bold = 0;
    ts.colour = k_black;
    return ts;
}

static void x_ticks(const ct_plot *p, ct_svg *s, const ct_frame *fr,
                    const ct_ticks *t)
{
    ct_stroke tick = {k_black, 1.0, CT_DASH_SOLID};
    ct_stroke grid = {k_light, 1.0, CT_DASH_SOLID};
    ct_text_style ts = text_style(font_size(p), CT_ANCHOR_MIDDLE);
    double yb = fr->top + fr->height;
    char buf[48];
    for (int i = 0; i < t->nminor; i++) {
        double xp = ct_frame_x(fr, t->minor[i]);
        ct_svg_line(s, xp, yb, xp, yb + 3.0, &tick);
    }
    for (int i = 0; i < t->n; i++) {
        double xp = ct_frame_x(fr, t->v[i]);
        if (p->grid)
            ct_svg_line(s, xp, fr->top, xp, yb, &grid);
        ct_svg_line(s, xp, yb, xp, yb + 5.0, &tick);
        ct_tick_label(t, t->v[i], buf, sizeof buf);
        ct_svg_text(s, xp, yb + 7.0 + ts.size, buf, &ts);
    }
}

static void y_ticks(const ct_plot *p, ct_svg *s, const ct_frame *fr,
                    const ct_ticks *t)
{
    ct_stroke tick = {k_black, 1.0, CT_DASH_SOLID};
    ct_stroke grid = {k_light, 1.0, CT_DASH_SOLID};
    ct_text_style ts = text_style(font_size(p), CT_ANCHOR_END);
    double xl = fr->left;
    char buf[48];
    for (int i = 0; i < t->nminor; i++) {
        double yp = ct_frame_y(fr, t->minor[i]);
        ct_svg_line(s, xl - 3.0, yp, xl, yp, &tick);
    }
    for (int i = 0; i < t->n; i++) {
        double yp = ct_frame_y(fr, t->v[i]);
        if (p->grid)
            ct_svg_line(s, xl, yp, xl + fr->width, yp, &grid);
        ct_svg_line(s, xl - 5.0, yp, xl, yp, &tick);
        ct_tick_label(t, t->v[i], buf, sizeof buf);
        ct_svg_text(s, xl - 8.0, yp + 0.35 * ts.size, buf, &ts);
    }
}

static void axis_labels(const ct_plot *p, ct_svg *s, const ct_frame *fr,
                        const ct_ticks *ty)
{
    double f = font_size(p);
    ct_text_style ts = text_style(f, CT_ANCHOR_MIDDLE);
    if (p->xlabel)
        ct_svg_text(s, fr->left + 0.5 * fr->width,
                    fr->top + fr->height + 8.0 + 2.7 * f, p->xlabel, &ts);
    if (p->ylabel) {
        double xl = fr->left - 14.0 - max_label_width(ty, f) - 0.4 * f;
        ts.rotate = -90.0;
        ct_svg_text(s, xl, fr->top + 0.5 * fr->height, p->ylabel, &ts);
    }
}

static void subtitle_line(const char *text, int k, char *buf, size_t size)
{
    const char *c = text;
    size_t len = 0;
    for (int i = 0; i < k && c; i++) {
        c = strchr(c, '\n');
        c = c ? c + 1 : NULL;
    }
    buf[0] = '\0';
    if (!c)
        return;
    len = strcspn(c, "\n");
    if (len >= size)
        len = size - 1;
    memcpy(buf, c, len);
    buf[len] = '\0';
}

static void titles(const ct_plot *p, ct_svg *s, const ct_frame *fr)
{
    double f = font_size(p);
    int nsub = subtitle_lines(p);
    double yb = fr->top - 10.0 - 1.3 * f * (double)nsub;
    double xc = fr->left + 0.5 * fr->width;
    ct_text_style ts = text_style(1.15 * f, CT_ANCHOR_MIDDLE);
    char line[256];
    if (p->title) {
        ts.bold = 1;
        ct_svg_text(s, xc, yb, p->title, &ts);
    }
    ts = text_style(0.9 * f, CT_ANCHOR_MIDDLE);
    ts.colour = k_grey;
    for (int k = 0; k < nsub; k++) {
        subtitle_line(p->subtitle, k, line, sizeof line);
        ct_svg_text(s, xc, fr->top - 8.0 - 1.3 * f * (double)(nsub - 1 - k),
                    line, &ts);
    }
}

void ct_plot_axes(const ct_plot *p, ct_svg *s, const ct_frame *fr,
                  const ct_ticks *tx, const ct_ticks *ty)
{
    ct_stroke frame = {k_black, 1.0, CT_DASH_SOLID};
    x_ticks(p, s, fr, tx);
    y_ticks(p, s, fr, ty);
    ct_svg_rect(s, fr->left, fr->top, fr->width, fr->height, &frame, NULL);
    axis_labels(p, s, fr, ty);
    titles(p, s, fr);
}

/* ---- series ----------------------------------------------------------- */
static void series_line(ct_svg *s, const ct_frame *fr, const ct_series *se)
{
    ct_stroke st = series_stroke(se);
    int gap = 1;
    ct_svg_path_begin(s, &st);
    for (int i = 0; i < se->n; i++) {
        if (!ct_frame_ok(fr, se->x[i], se->y[i])) {
            gap = 1;
            continue;
        }
        ct_svg_path_point(s, ct_frame_x(fr, se->x[i]),
                          ct_frame_y(fr, se->y[i]), gap);
        gap = 0;
    }
    ct_svg_path_end(s);
}

static void series_markers(ct_svg *s, const ct_frame *fr, const ct_series *se)
{
    int every = se->marker_every > 0 ? se->marker_every : 1;
    ct_rgb c = series_stroke(se).colour;
    for (int i = 0; i < se->n; i += every)
        if (ct_frame_ok(fr, se->x[i], se->y[i]))
            ct_svg_marker(s, ct_frame_x(fr, se->x[i]),
                          ct_frame_y(fr, se->y[i]), se->marker, 7.0, c);
}

void ct_plot_series(const ct_plot *p, ct_svg *s, const ct_frame *fr)
{
    ct_svg_clip_begin(s, fr->left - 4.0, fr->top - 4.0, fr->width + 8.0,
                      fr->height + 8.0);
    for (int k = 0; k < p->nseries; k++) {
        const ct_series *se = &p->series[k];
        if (!se->no_line)
            series_line(s, fr, se);
        if (se->marker != CT_MARK_NONE)
            series_markers(s, fr, se);
    }
    ct_svg_group_end(s);
}

/* ---- legend ----------------------------------------------------------- */
static void legend_origin(const ct_plot *p, const ct_frame *fr, double w,
                          double h, double *x, double *y)
{
    const double m = 10.0;
    int right = p->legend == CT_LEGEND_TOP_RIGHT ||
                p->legend == CT_LEGEND_BOTTOM_RIGHT;
    int bottom = p->legend == CT_LEGEND_BOTTOM_RIGHT ||
                 p->legend == CT_LEGEND_BOTTOM_LEFT;
    *x = right ? fr->left + fr->width - m - w : fr->left + m;
    *y = bottom ? fr->top + fr->height - m - h : fr->top + m;
    if (p->legend == CT_LEGEND_RIGHT) {
        *x = fr->left + fr->width + 12.0;
        *y = fr->top;
    }
}

static void legend_entry(const ct_plot *p, ct_svg *s, const ct_series *se,
                         double x, double y)
{
    ct_stroke st = series_stroke(se);
    ct_text_style ts = text_style(font_size(p), CT_ANCHOR_START);
    if (!se->no_line)
        ct_svg_line(s, x, y, x + 30.0, y, &st);
    if (se->marker != CT_MARK_NONE)
        ct_svg_marker(s, x + 15.0, y, se->marker, 7.0, st.colour);
    ct_svg_text(s, x + 38.0, y + 0.35 * ts.size, se->label, &ts);
}

void ct_plot_legend(const ct_plot *p, ct_svg *s, const ct_frame *fr)
{
    static const ct_rgb white = {255, 255, 255};
    ct_stroke box = {{160, 160, 160}, 1.0, CT_DASH_SOLID};
    double f = font_size(p), w = 0, h = 0, x = 0, y = 0, row = 0;
    if (p->legend == CT_LEGEND_NONE || legend_entries(p) == 0)
        return;
    legend_size(p, &w, &h);
    legend_origin(p, fr, w, h, &x, &y);
    ct_svg_rect(s, x, y, w, h, &box, &white);
    row = y + 5.0 + 0.75 * f;
    if (p->legend_title) {
        ct_text_style ts = text_style(f, CT_ANCHOR_START);
        ts.bold = 1;
        ct_svg_text(s, x + 8.0, row + 0.35 * f, p->legend_title, &ts);
        row += 1.5 * f;
    }
    for (int k = 0; k < p->nseries; k++) {
        if (!p->series[k].label)
            continue;
        legend_entry(p, s, &p->series[k], x + 8.0, row);
        row += 1.5 * f;
    }
}

void ct_plot_draw(const ct_plot *p, ct_svg *s, double x, double y, double w,
                  double h)
{
    ct_frame fr;
    ct_ticks tx, ty;
    ct_plot_layout(p, x, y, w, h, &fr, &tx, &ty);
    ct_plot_axes(p, s, &fr, &tx, &ty);
    ct_plot_series(p, s, &fr);
    ct_plot_legend(p, s, &fr);
}

int ct_plot_write(const ct_plot *p, const char *path, double w, double h,
                  const ct_io *io)
{
    ct_svg s;
    FILE *f = ct_out_open(io, path);
    if (!f)
        return CT_EXIT_FAIL;
    ct_svg_begin(&s, f, w, h);
    ct_plot_draw(p, &s, 0.0, 0.0, w, h);
    ct_svg_end(&s);
    return ct_out_close(io, f, path, 0) == 0 ? 0 : CT_EXIT_FAIL;
}
