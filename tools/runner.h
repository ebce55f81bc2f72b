/*
 * runner.h - the time loop shared by `crusher run` and `crusher sweep`
 * (prefix ct_run_, ct_stroke_).
 *
 * One cm_model lives here (static, plus one saved copy for the sweep's
 * continuation).  A tick feeds one p_h sample to cm_model_step and does
 * the CLI's book-keeping: status counts, the per-stroke summary line,
 * the progress lines, a CSV row (hal_host_csv_row) and the time series
 * for the figures.  Tick k has the sample-clock time t_k = k dt; the
 * model's own clock (cm_outputs.t, which drives the M_2 window) counts
 * accepted samples only, so it lags t_k after a rejected sample.
 */
#ifndef CT_RUNNER_H
#define CT_RUNNER_H

#include <stdint.h>
#include <stdio.h>

#include "crusher.h"
#include "keys.h"
#include "util.h"

/* "converged", "max_iters", "diverged" (cm_flow_info.status). */
const char *ct_flow_status_name(int status);

/* ---- stroke generator, eq. (25c) ---------------------------------------- */
typedef struct {
    double ph_low, ph_high, R;
    double t_shift; /* p_h(t) = cm_stroke_ph(ph_low, ph_high, R, t + t_shift) */
} ct_stroke_gen;

double ct_stroke_at(const ct_stroke_gen *g, double t);
/* Switch to frequency R at time ts with a continuous phase
 * 2 pi R_old ts = 2 pi R (ts + t_shift). */
void ct_stroke_set_R(ct_stroke_gen *g, double R, double ts);

/* ---- time series (figures 17-22) ---------------------------------------- */
#define CT_SERIES_CAP (CT_RUN_MAX_TICKS + 1) /* the init state + ticks */

typedef struct {
    int n;
    double t[CT_SERIES_CAP];  /* k dt                                    */
    double ph[CT_SERIES_CAP]; /* the sample as given (NaN breaks lines)  */
    double q_out[CT_SERIES_CAP], q_in[CT_SERIES_CAP], q_wall[CT_SERIES_CAP];
    double speed[CT_SERIES_CAP], speed_sd[CT_SERIES_CAP];
    double lam_out[CT_SERIES_CAP], lam_sd[CT_SERIES_CAP];
    double lam_flux[CT_SERIES_CAP];
    double slip_base[CT_SERIES_CAP], slip_top[CT_SERIES_CAP];
    double p_ref[CM_REF_POINTS][CT_SERIES_CAP];
    double lam_ref[CM_REF_POINTS][CT_SERIES_CAP];
    /* p computed at the inlet (L, 1/2) and the outlet (0, h_out/2), and
     * the imposed normal stress there, eq. (25a) / (25b) (docs/model.md) */
    double p_in[CT_SERIES_CAP], p_out[CT_SERIES_CAP];
    double p_in_bc[CT_SERIES_CAP], p_out_bc[CT_SERIES_CAP];
} ct_run_series;

/* ---- the loop ---------------------------------------------------------- */
typedef struct {
    unsigned ticks, rejected, degraded; /* over the stepped ticks        */
    unsigned tension;                   /* degraded ones with p < 0       */
    unsigned halved;                    /* ticks whose line search halved */
    int halvings_max;                   /* most halvings in one tick      */
    int substeps_max;                   /* most lambda sub-steps in one   */
    unsigned clipped;                   /* ticks beyond them (size_clipped) */
    unsigned reduced, fallback;         /* reduced ticks, and those whose
                                         * certificate failed (full tick)  */
    unsigned outside;                   /* reduced ticks outside the
                                         * model's trained envelope       */
    unsigned tainted;                   /* ticks whose lambda is tainted */
    int stroke;                         /* strokes reported so far       */
    int s_ticks, s_acc;                 /* ticks / accepted in the stroke */
    unsigned s_rej, s_deg;
    double s_phmin, s_phmax, s_q, s_u, s_lam, s_flux; /* sums, accepted */
} ct_run_stats;

typedef struct {
    const ct_io *io;
    cm_model *m;
    ct_run_stats st;
    int stroke_ticks;   /* ticks per summary line                      */
    double dt;
    int total;          /* ticks planned (progress)                    */
    FILE *lines;        /* per-stroke summary lines, or NULL           */
    FILE *csv;          /* one CSV row per tick, or NULL               */
    ct_run_series *ser; /* time series, or NULL                        */
    int progress;       /* 1: progress lines on io->err (long runs)    */
    uint64_t t0_us;     /* wall clock at the end of the init          */
    uint64_t init_us;   /* duration of cm_model_init                  */
    int next_pct;
    double gap_m;       /* inlet gap h [m] for the mm outputs (0: 0.2)  */
    const cm_model *half; /* run --estimate: the companion on the half
                           * mesh, stepped with the same samples, or NULL */
} ct_runner;

/* The plant-unit outputs of o for the runner's gap (cm_to_plant; only
 * the length scale matters for the sizes in mm). */
void ct_run_plant(const ct_runner *r, const cm_outputs *o,
                  cm_plant_outputs *po);

/* Set up the runner around the static model and run cm_model_init at
 * ph0; the init state is series sample 0.  Returns the cm_model_init
 * code (CM_OK, CM_ERR_PARAM_BASE - id, CM_ERR_DT). */
int ct_run_init(ct_runner *r, const ct_io *io, const cm_model_params *prm,
                double ph0);

/* The same from the trained model b without the full-order solver
 * (cm_model_init_rom, the loaded-model firmware's start); b NULL: as
 * ct_run_init.  Its codes also CM_ERR_ROM_* and CM_ERR_NO_CONVERGENCE. */
int ct_run_init_rom(ct_runner *r, const ct_io *io,
                    const cm_model_params *prm, double ph0,
                    const cm_rom_basis *b);

/* Print the init error as "bad value for '<cli key>' ..." and return
 * CT_EXIT_USAGE.  ph0_key names the key behind ph0 in the message. */
int ct_run_init_error(const ct_io *io, int code, const cm_model_params *prm,
                      const char *ph0_key, double ph0, double ph_reached);

/* The two "no steady flow" init codes as one error line: the solver's
 * (CM_ERR_NO_CONVERGENCE) or the physics' (CM_ERR_NO_STEADY_FLOW, with the
 * lowest p_h its continuation reached). */
void ct_run_flow_error(const ct_io *io, int code, double ph,
                       double ph_reached);

/* The steady solve of prm at the keys' p_h with the uniform lambda of k
 * (cm_flow_init), silent: its cm_ code. */
int ct_steady_solve(const ct_keyset *k, const cm_flow_params *prm,
                    cm_flow *f, cm_flow_info *info);

/* A steady 2D solve for `steady` and `refsteady`: cm_flow_init at the
 * keys' p_h with the uniform lambda of the keys.  0, or the command's exit
 * status with the error line printed (no steady flow: CT_EXIT_FAIL; a
 * refused parameter set: CT_EXIT_USAGE). */
int ct_steady_init(const ct_io *io, const ct_keyset *k,
                   const cm_flow_params *prm, cm_flow *f, cm_flow_info *info);

/* Tick k (1-based) with sample ph. */
void ct_run_tick(ct_runner *r, int k, double ph);

/* Report a partly filled last stroke. */
void ct_run_finish(ct_runner *r);

/* "ok", "degraded" (a tick was degraded, none rejected) or "rejected". */
const char *ct_run_status(const ct_run_stats *st);

/* The run's JSON line (docs/cli.md); key != NULL adds "key" and "value"
 * first (sweep).  M_2 fields are null while the window is empty. */
void ct_run_json(FILE *f, const ct_runner *r, const char *key,
                 double value);

/* Save / restore the model and the counters (the sweep's copy of the
 * state at the switch time). */
void ct_run_save(const ct_runner *r);
void ct_run_restore(ct_runner *r);

#endif /* CT_RUNNER_H */
