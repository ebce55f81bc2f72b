/*
 * rom_train.h - training of the reduced tick from full-order ticks (host;
 * prefix ct_rom_; docs/rom.md "Training").
 *
 * Snapshots: the full model's state z = (q, qb), its nodal lambda and its
 * sample after every ok tick of a set of trajectories that cover the
 * envelope of the live inputs: the scene's stroke widened by ph_margin at
 * both ends, from the init (lambda = h_out, the crushing transient) for
 * `strokes` strokes, at each of the stroke rates and feed sizes given.
 * Basis: POD of the snapshots minus their mean, in the inner product that
 * weights u, v, p and the bubble unknowns by the inverse of their mean
 * square fluctuation (method of snapshots, rl_sym_eig).
 * Hyper-reduction: ECSW weights by NNLS (rl_nnls) on the element
 * contributions V_e^T r_e at the projected training snapshots and at
 * perturbations of them.
 */
#ifndef CT_ROM_TRAIN_H
#define CT_ROM_TRAIN_H

#include "crusher.h"

#define CT_ROM_MAX_TRAJ 16
/* The stroke-to-stroke change of the stroke means below which a
 * trajectory's crushing transient counts as settled (docs/rom.md
 * "Training"). */
#define CT_ROM_PERIODIC_TOL 0.005
/* The same for the correction's trajectory (--fine-max-ticks), tighter:
 * its table must reach the periodic state's outlet sizes, which the
 * 0.5 % rule leaves 1-2 % above (the reference scene settles at 1e-4 by
 * stroke 33, within 0.02 % of its stroke-75 lambda_flux at 48 x 32;
 * docs/rom.md "The periodic state"). */
#define CT_ROM_TABLE_TOL 1e-4
/* The ECSW fit takes at most this many training states (every
 * ecsw_every-th snapshot, sparser for a long set; the NNLS matrix is
 * states x (1 + perturb) x nt rows by the elements). */
#define CT_ROM_ECSW_STATES 64
/* ct_rom_train: no more ok full-order ticks in the envelope than modes. */
#define CT_ROM_ERR_FEW_SNAPSHOTS (-201)
/* ct_rom_train --fine: fewer than 4 CM_ROM_KNN ticks where both meshes
 * ran ok (rep->corr_rows of them). */
#define CT_ROM_ERR_FEW_CORR (-202)

typedef struct {
    int modes;          /* r, 1..CM_ROM_MAX_MODES                        */
    int iters;          /* chord iterations per reduced tick, the run's
                         * default and the calibration's (b->iters)      */
    int strokes;        /* strokes per trajectory, at least              */
    int max_ticks;      /* > 0: then stroke by stroke until the stroke
                         * means of Q_out and the flux-weighted lambda_out
                         * change by at most CT_ROM_PERIODIC_TOL (the
                         * crushing transient has settled), within this
                         * many ticks a trajectory; 0: `strokes` exactly */
    double ph_margin;   /* the stroke range widened by this fraction     */
    int n_R;            /* stroke rates (R[0] is the scene's)            */
    double R[CT_ROM_MAX_TRAJ];
    int n_lam;          /* feed sizes lambda_in (lam[0] the scene's)      */
    double lam[CT_ROM_MAX_TRAJ];
    double ecsw_tol;    /* NNLS stops at ||G w - b|| <= this ||b||        */
    int ecsw_every;     /* every k-th snapshot trains the weights         */
    int perturb;        /* perturbed states per training snapshot          */
    int test;           /* test vectors nt (>= modes, <= CM_ROM_MAX_TEST)   */
    int jacobians;      /* tabulated reduced Jacobians (<= CM_ROM_MAX_JAC)  */
    int error_test;     /* 1: test space spanned by J^-T W V (the reduced
                         * solution ~ the W-projection), 0: by J V (LSPG) */
    int fine_nx, fine_ny; /* > 0: fit the outputs' correction to the full
                         * model on this mesh (b->corr); 0: none          */
    int fine_order;     /* 1: to 2 F - F_half, the fine mesh's outputs F
                         * Richardson-extrapolated at order 1 with those
                         * of its half mesh (nx/2 x ny/2); 0: to F        */
    int fine_max_ticks; /* > 0: the correction's trajectory goes on after
                         * the first trajectory's ticks, stroke by stroke,
                         * until the fine model's crushing transient has
                         * settled (CT_ROM_TABLE_TOL), within this many ticks;
                         * 0: the first trajectory's ticks exactly       */
} ct_rom_opts;

/* The calibrated residual bound is this times the largest residual of an
 * accurate reduced tick of the training trajectory (rom_train.c). */
#define CT_ROM_RES_MARGIN 2.0
/* An accurate reduced tick of that calibration: its Q_out, before the
 * adjoint correction, within this relative distance of the trainer's (the
 * issue's "within 1 % of the trainer").  Not the certificate's run-time
 * bound CM_ROM_QERR_TOL, which flags a tick by its estimate, not by the
 * trainer's value. */
#define CT_ROM_CALIB_TOL 0.01
/* rom build warns when fewer than this fraction of those ticks are
 * within CT_ROM_CALIB_TOL of the trainer (docs/rom.md "A host-mesh
 * trainer": below it, the scenes' runs without fallback are flagged on
 * 3-49 of 46-75 ticks). */
#define CT_ROM_VERIFIED 0.9
/* rom build warns when the fine correction's leave-one-out rms of
 * ln(fine / coarse) Q_out is above this (docs/rom.md "The fine trainer's
 * correction": 5 of 168 typical scenes, 0.034-0.052, whose M2 means with
 * the fallback stay within 2.51 % of the converged reference). */
#define CT_ROM_CORR_WARN 0.03

typedef struct {
    int snapshots;       /* kept                                          */
    int error_test;      /* the test space trained with (o->error_test)   */
    int ticks, not_ok;   /* full-order ticks run, and those not kept      */
    int strokes;         /* the longest trajectory's strokes               */
    int unsettled;       /* trajectories whose transient had not settled   */
    double sigma[CM_ROM_MAX_MODES + 1]; /* singular values / the first   */
    double energy_lost;  /* 1 - sum of the kept eigenvalues / total        */
    int ecsw_rows;       /* rows of the NNLS system                        */
    double ecsw_fit;     /* ||G w - b|| / ||b|| on the training rows        */
    double ecsw_holdout; /* the same on snapshots not used for training    */
    double proj_q_err;   /* largest relative error of Q_out of the
                          * projected snapshots (the basis' own error)     */
    int calib_ticks;     /* reduced ticks of the certificate's calibration  */
    int calib_ok;        /* of them within CT_ROM_CALIB_TOL of the trainer  */
    double res_tol;      /* the calibrated residual bound (b->res_tol)      */
    double stroke_err;   /* largest relative error of a stroke mean of
                          * Q_out, mean_speed or lambda_out_flux of that
                          * run (no fallback) against the trainer's       */
    int corr_rows;       /* ticks of the fine correction's table             */
    int corr_ticks;      /* ticks of its trajectory (rows: every k-th ok one) */
    double corr_rms[CM_ROM_NCORR]; /* rms of ln(fine / coarse) before and */
    double corr_fit[CM_ROM_NCORR]; /* after the correction (left out one
                                    * tick at a time), per output        */
    double seconds;      /* wall time of the training                      */
    const char *stage;   /* the step that failed (or the last one run)       */
} ct_rom_report;

/* The scene's options (ph_margin 0.05, 10 strokes, max_ticks 0, its own
 * R and lambda_in, 12 modes, 3 chord iterations, ecsw_tol 1e-2, every 4th
 * snapshot, 1 perturbation, 24 test vectors, 32 tabulated states). */
void ct_rom_default_opts(const cm_model_params *prm, double R,
                         ct_rom_opts *o);

/* Train basis b for scene prm with the stroke (ph_low, ph_high, R): 0, or
 * a cm_ error code (the full model's init refused the scene, CM_ERR_
 * CAPACITY when the snapshots do not fit, CM_ERR_SINGULAR when POD or
 * NNLS fails). */
int ct_rom_train(const cm_model_params *prm, double ph_low, double ph_high,
                 const ct_rom_opts *o, cm_rom_basis *b, ct_rom_report *rep);

#endif /* CT_ROM_TRAIN_H */
