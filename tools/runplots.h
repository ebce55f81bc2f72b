/*
 * runplots.h - figures of a time-dependent run (paper figures 17-22) and
 * of a sweep (figures 23, 24), as SVG (prefix ct_runplot_, ct_sweep_).
 *
 * Time figures are stacked panels sharing the t axis, with the M_2
 * window shaded and, for long runs, a second column that zooms on the
 * last strokes (it carries the legends).  Files written into DIR by ct_runplot_all:
 *   fig17_lambda_ref.svg     lambda at the 7 reference points (fig. 16)
 *   fig18_ph_Q_speed.svg     p_h, Q_out and M(|u|)
 *   fig19_speed.svg          M(|u|) and varsigma(|u|)
 *   fig20_p_ref.svg          p at the 7 reference points
 *   fig21_p_in_out_flux.svg  p at the inlet (L, 1/2) and outlet
 *                            (0, h_out/2), computed and imposed (eq. 25a,
 *                            25b), and the fluxes Q_in, Q_out, Q_wall
 *   fig22_slip.svg           mean slip speed on y = 0 and y = h(x), p_h
 */
#ifndef CT_RUNPLOTS_H
#define CT_RUNPLOTS_H

#include <stdio.h>

#include "runner.h"
#include "util.h"

typedef struct {
    double L, h_out;           /* channel: reference points x_i = i L/6 */
    double avg_from, avg_to;   /* M_2 window (shaded)                   */
    double zoom_span;          /* > 0: a right column shows the last
                                  zoom_span time units (if <= half the run) */
    const char *subtitle;      /* scene line, may be NULL               */
} ct_runplot_info;

/* Write the six figures; "wrote PATH" lines go to log (NULL: none).
 * 0 or CT_EXIT_FAIL (error printed). */
int ct_runplot_all(const ct_io *io, const ct_run_series *s,
                   const ct_runplot_info *info, const char *dir, FILE *log);

/* grading_curves.svg in dir: the feed's and the last tick's product
 * cumulative % passing against the sieve size in mm (log axis), with the
 * 80 % line (feed.K > 0; docs/grading.md).  0 or CT_EXIT_FAIL. */
int ct_runplot_grading(const ct_io *io, const cm_model *m, double gap_mm,
                       const char *dir, FILE *log);

#define CT_SWEEP_MAX 32 /* values per sweep */

typedef struct {
    int n;
    double v[CT_SWEEP_MAX];
    double lam[CT_SWEEP_MAX], lam_sd[CT_SWEEP_MAX];     /* M_2 of M, varsigma (lambda_out) */
    double speed[CT_SWEEP_MAX], speed_sd[CT_SWEEP_MAX]; /* M_2 of M, varsigma (|u|)        */
    int not_ok[CT_SWEEP_MAX]; /* 1: the run had degraded or rejected ticks */
} ct_sweep_result;

/* Four panels: the M_2 measures against the swept value (log x when all
 * values are positive and span a factor of 8 or more), each with its
 * relative spread max/min - 1; values whose run was not all ok are
 * marked with a cross. */
int ct_sweep_figure(const ct_io *io, const char *path, const char *key,
                    const ct_sweep_result *r, const char *title,
                    const char *subtitle);

#endif /* CT_RUNPLOTS_H */
