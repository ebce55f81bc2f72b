/*
 * svg.h - our own small SVG plotting module (prefix ct_svg_, ct_plot_).
 *
 * Three layers, each usable on its own:
 *  1. canvas: an SVG document written to a FILE, with primitives in pixel
 *     coordinates (lines, paths, rectangles, polygons, markers, arrows,
 *     text with _{sub} and ^{super} markup, clip groups);
 *  2. frame: a data-to-pixel transform (linear or log10 per axis) for a
 *     rectangular plot area, plus nice tick generation;
 *  3. plot: line plots with several series, axes, ticks, tick labels,
 *     axis labels, title, legend, optional log axes and markers.
 * A later field plot (colour map on a quad mesh, arrows, contours) uses
 * ct_plot_layout + ct_plot_axes to get a frame with axes, draws its
 * polygons through ct_frame_x/ct_frame_y, and adds ct_colormap colours.
 *
 * Every number written is finite (non-finite data are skipped: a NaN in a
 * series breaks its line).  No allocation: series point at caller arrays.
 */
#ifndef CT_SVG_H
#define CT_SVG_H

#include <stdio.h>

#include "util.h"

/* ===================================================================== */
/* Layer 1: canvas and primitives (pixels, y downwards)                  */
/* ===================================================================== */
typedef struct {
    unsigned char r, g, b;
} ct_rgb;

enum { CT_DASH_SOLID, CT_DASH_DASHED, CT_DASH_DOTTED, CT_DASH_DASHDOT,
       CT_DASH_LONG, CT_DASH_COUNT };

enum { CT_MARK_NONE, CT_MARK_CIRCLE, CT_MARK_SQUARE, CT_MARK_TRIANGLE,
       CT_MARK_DIAMOND, CT_MARK_CROSS, CT_MARK_COUNT };

typedef struct {
    ct_rgb colour;
    double width; /* px */
    int dash;     /* CT_DASH_* */
} ct_stroke;

enum { CT_ANCHOR_START, CT_ANCHOR_MIDDLE, CT_ANCHOR_END };

typedef struct {
    double size;   /* font size, px */
    int anchor;    /* CT_ANCHOR_* */
    double rotate; /* degrees, about the anchor point */
    int bold;
    ct_rgb colour;
} ct_text_style;

typedef struct {
    FILE *f;
    double w, h;
    int nclip;    /* clip paths issued (ids) */
    int in_path;  /* inside ct_svg_path_* */
    int path_pen; /* a point has been written to the current path */
} ct_svg;

/* Start a w x h document on f (white background).  ct_svg_end closes it. */
void ct_svg_begin(ct_svg *s, FILE *f, double w, double h);
void ct_svg_end(ct_svg *s);

void ct_svg_line(ct_svg *s, double x0, double y0, double x1, double y1,
                 const ct_stroke *st);
/* Rectangle / polygon; st or fill may be NULL (none). */
void ct_svg_rect(ct_svg *s, double x, double y, double w, double h,
                 const ct_stroke *st, const ct_rgb *fill);
void ct_svg_polygon(ct_svg *s, const double *px, const double *py, int n,
                    const ct_stroke *st, const ct_rgb *fill);
void ct_svg_marker(ct_svg *s, double x, double y, int shape, double size,
                   ct_rgb colour);
/* Line from (x0,y0) to (x1,y1) with a filled head of length head px. */
void ct_svg_arrow(ct_svg *s, double x0, double y0, double x1, double y1,
                  double head, const ct_stroke *st);
/* Text at (x, y) (baseline).  `_{..}` and `^{..}` set sub/superscripts;
 * everything else is escaped for XML. */
void ct_svg_text(ct_svg *s, double x, double y, const char *text,
                 const ct_text_style *ts);
/* Estimated rendered width of text in px (for layout). */
double ct_svg_text_width(const char *text, double size);

/* Streaming path: move_to starts a new piece, line_to extends it. */
void ct_svg_path_begin(ct_svg *s, const ct_stroke *st);
void ct_svg_path_point(ct_svg *s, double x, double y, int move_to);
void ct_svg_path_end(ct_svg *s);

/* Group clipped to a rectangle; ct_svg_group_end closes it. */
void ct_svg_clip_begin(ct_svg *s, double x, double y, double w, double h);
void ct_svg_group_end(ct_svg *s);

/* Palette colour i (distinct, colour-blind safe), and a colour map for
 * t in [0, 1] (dark blue - green - yellow), for field plots. */
ct_rgb ct_palette(int i);
ct_rgb ct_colormap(double t);

/* ===================================================================== */
/* Layer 2: data-to-pixel transform and ticks                            */
/* ===================================================================== */
typedef struct {
    double d0, d1; /* data range (log axes: positive)     */
    double p0, p1; /* pixel positions of d0 and d1        */
    int log;       /* 1: log10 axis                       */
} ct_axis_map;

typedef struct {
    double left, top, width, height; /* plot area in px */
    ct_axis_map x, y;
} ct_frame;

double ct_axis_px(const ct_axis_map *m, double v);
double ct_frame_x(const ct_frame *fr, double v);
double ct_frame_y(const ct_frame *fr, double v);
/* 1 if (x, y) can be drawn (finite, positive on log axes). */
int ct_frame_ok(const ct_frame *fr, double x, double y);

#define CT_MAX_TICKS 64
typedef struct {
    int n;
    double v[CT_MAX_TICKS];     /* major tick values               */
    int nminor;
    double minor[CT_MAX_TICKS]; /* log axes of <= 6 decades: 2..9  */
    double step;                /* linear: spacing; log: decades    */
    int log;
} ct_ticks;

/* Widen [*lo, *hi] to nice tick limits and fill the ticks. */
void ct_ticks_make(double *lo, double *hi, int log, ct_ticks *t);
/* Tick label text ("0.25", "10^{-3}"); ct_tick_label writes a negative
 * sign as U+2212, ct_tick_label_plain as ASCII '-'. */
void ct_tick_label(const ct_ticks *t, double v, char *buf, size_t size);
void ct_tick_label_plain(const ct_ticks *t, double v, char *buf, size_t size);

/* ===================================================================== */
/* Layer 3: line plots                                                   */
/* ===================================================================== */
#define CT_PLOT_MAX_SERIES 16

typedef struct {
    const double *x, *y;
    int n;
    const char *label; /* NULL: not in the legend                 */
    int style;         /* palette index (colour, dash)            */
    int dash;          /* CT_DASH_*, or -1: from style            */
    double width;      /* px; 0: 2                                */
    int marker;        /* CT_MARK_*                               */
    int marker_every;  /* draw every k-th marker; 0: 1            */
    int no_line;       /* markers only                            */
    int no_autorange;  /* 1: ignored when ranges come from data   */
} ct_series;

enum { CT_LEGEND_NONE, CT_LEGEND_TOP_RIGHT, CT_LEGEND_TOP_LEFT,
       CT_LEGEND_BOTTOM_RIGHT, CT_LEGEND_BOTTOM_LEFT, CT_LEGEND_RIGHT };

typedef struct {
    const char *title, *xlabel, *ylabel;
    const char *subtitle; /* smaller, grey; '\n' separates lines */
    const char *legend_title;
    int logx, logy;
    int fix_x, fix_y; /* 1: use the range below instead of the data's */
    double xmin, xmax, ymin, ymax;
    int legend;       /* CT_LEGEND_* */
    int grid;         /* light grid lines at major ticks */
    double font;      /* base font size px; 0: 13 */
    int nseries;
    ct_series series[CT_PLOT_MAX_SERIES];
} ct_plot;

void ct_plot_init(ct_plot *p);
/* Add a series (style = its index); returns it, or NULL when full. */
ct_series *ct_plot_add(ct_plot *p, const double *x, const double *y, int n,
                       const char *label);
/* Add a reference line (thin, grey, dashed) through two points; it does
 * not widen automatic ranges. */
ct_series *ct_plot_add_ref(ct_plot *p, const double *x2, const double *y2,
                           const char *label);

/* Compute ranges, ticks and the frame for a viewport (x, y, w, h). */
void ct_plot_layout(const ct_plot *p, double x, double y, double w, double h,
                    ct_frame *fr, ct_ticks *tx, ct_ticks *ty);
/* Axes box, grid, ticks, tick labels, axis labels, title. */
void ct_plot_axes(const ct_plot *p, ct_svg *s, const ct_frame *fr,
                  const ct_ticks *tx, const ct_ticks *ty);
void ct_plot_series(const ct_plot *p, ct_svg *s, const ct_frame *fr);
void ct_plot_legend(const ct_plot *p, ct_svg *s, const ct_frame *fr);
/* All of the above into the viewport. */
void ct_plot_draw(const ct_plot *p, ct_svg *s, double x, double y, double w,
                  double h);
/* One plot as a w x h SVG file.  0, or CT_EXIT_FAIL (error printed). */
int ct_plot_write(const ct_plot *p, const char *path, double w, double h,
                  const ct_io *io);

#endif /* CT_SVG_H */
