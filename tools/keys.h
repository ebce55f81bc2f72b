/*
 * keys.h - the parameter key groups of the crusher commands (prefix ct_).
 *
 * ct_group_phys: material, wall and load keys shared by profile1d and the
 * later steady/run/sweep commands (which change defaults with
 * ct_params_set_default and add groups of their own).
 * ct_group_oned: keys of the 1D solver only (top, n).
 * ct_group_flow / ct_group_run: the 2D solver's channel, wall and mesh
 * keys (steady) and the stroke, crushing and time keys (run, sweep);
 * ct_keyset binds them all with the reference-scene defaults.
 * Angles are in degrees; friction coefficients are zeta = tan(phi).
 */
#ifndef CT_KEYS_H
#define CT_KEYS_H

#include <stddef.h>

#include "crusher.h"
#include "params.h"

typedef struct {
    double theta_deg; /* base inclination                  */
    double phi_s_deg; /* static friction angle             */
    double phi_w_deg; /* wall friction angle               */
    double phi_2_deg; /* limiting friction angle           */
    double ph;        /* applied pressure at the top wall  */
    double lambda;    /* particle size                     */
    double kappa;     /* packing fraction in I             */
    double I0;        /* inertial number constant          */
    double eps;       /* regularisation, 0 = unregularised */
    double u_omega;   /* slip smoothing speed              */
    double tau_omega; /* slip smoothing stress             */
} ct_phys_keys;

typedef struct {
    int top; /* CM_TOP_SLIP or CM_TOP_FREE (choice index) */
    int n;   /* grid points                               */
} ct_oned_keys;

extern const ct_key_group ct_group_phys;
extern const ct_key_group ct_group_oned;

double ct_deg2rad(double deg);
/* zeta = tan(phi) for phi in degrees. */
double ct_zeta_of_deg(double deg);

/* Rheology / wall law from the keys (zeta = tan phi, wall: phi_w_deg). */
cm_rheo ct_keys_rheo(const ct_phys_keys *k);
cm_slip ct_keys_slip(const ct_phys_keys *k, double phi_w_deg);

/* cm_1d_params from the keys; top = free forces ph = 0. */
void ct_keys_fill_1d(const ct_phys_keys *k, const ct_oned_keys *o,
                     cm_1d_params *prm);

/* With top = free an explicitly set ph must be 0; then the library's
 * checks of the 1D set (cm_1d_check: the parameter table's ranges and
 * phi_2 > phi_s), reported with the key's name.  0 or CT_EXIT_USAGE (one
 * line printed). */
int ct_keys_check_oned(const ct_params *ps, const ct_phys_keys *k,
                       const ct_oned_keys *o);
int ct_keys_check_1d(const ct_params *ps, const cm_1d_params *prm);

/* ===================================================================== */
/* 2D commands: steady, run, sweep                                        */
/* ===================================================================== */
/* Channel, wall and solver keys of the 2D solver (steady and up). */
typedef struct {
    double L;              /* channel length                           */
    double h_out;          /* outlet gap h(0) (inlet gap h(L) = 1)     */
    double alpha_deg;      /* h'(0) = tan(alpha)                        */
    double beta_deg;       /* h'(L) = tan(beta)                         */
    double p_step;         /* inlet-outlet pressure drop, eq. (25b)     */
    double phi_w_base_deg; /* base wall friction (default: phi_w_deg)   */
    double phi_w_top_deg;  /* top wall friction (default: phi_w_deg)    */
    int nx, ny;            /* elements along x and across y             */
    double grading;        /* column grading to the gap, 0..1           */
    double wall_grading;   /* row clustering at the walls, 0..1         */
    int bubbles;           /* velocity enrichment: 1, 2 or 3            */
    int quad;              /* Gauss points per direction: 2 or 3        */
    int newton_iters;      /* Newton iterations per solve               */
    int rescue_iters;      /* more while a tick is above tick_tol       */
    int predictor;         /* warm start: 1 secant in p_h, 0 last state */
    int continuation_steps;/* steps of the continuation on G, eq. (33)  */
} ct_flow_keys;

/* Stroke, crushing and time keys of the time-dependent model (run). */
typedef struct {
    double ph_low, ph_high, R;   /* stroke generator, eq. (25c)        */
    double dt, t_end;            /* sample period, run length          */
    double avg_from, avg_to;     /* M_2 window                         */
    double lambda_in;            /* inlet size (default: h_out)        */
    double s_c, c, E_e;          /* p_crush, eq. (27)                  */
    double delta, T_c, upsilon, psi, x_crush; /* eq. (26)              */
    double tick_tol;             /* tick ok at ||r|| <= tick_tol r_scale */
    double cfl_max;              /* Courant limit of the init's dt check */
} ct_run_keys;

/* Feed grading, breakage and plant length keys (run, sweep;
 * docs/grading.md). */
enum { CT_FEED_NONE = 0, CT_FEED_TABLE, CT_FEED_RR, CT_FEED_GGS };
typedef struct {
    int law;                 /* CT_FEED_*                                */
    int classes;             /* K of a law                               */
    double top, ratio;       /* the law's series d_k = top ratio^(k-K)   */
    double x63, n_rr;        /* Rosin-Rammler                            */
    double dmax, m;          /* Gates-Gaudin-Schuhmann                   */
    ct_list sieves, passing; /* a table: sieves and cumulative % passing */
    int breakage;            /* 0 paper (eq. 26 per class), 1 t10        */
    double t10;              /* t10 of the breakage function             */
    double gap_mm;           /* the inlet gap h in mm (plant units)      */
} ct_feed_keys;

extern const ct_key_group ct_group_flow;
extern const ct_key_group ct_group_run;
extern const ct_key_group ct_group_feed;

/* Longest run the CLI keeps in memory (time series of `run --svg`, trace
 * samples): round(t_end / dt) must not exceed it. */
#define CT_RUN_MAX_TICKS 20000

/* All keys of a 2D command, bound to one registry.  Make it static. */
typedef struct {
    ct_params ps;
    ct_phys_keys phys;
    ct_oned_keys oned; /* accepted for script compatibility, ignored */
    ct_flow_keys flow;
    ct_run_keys run;
    ct_feed_keys feed;
    int with_run;      /* 1: the run group is bound (run, sweep)      */
} ct_keyset;

/* Bind phys + oned + flow (+ run) and install the reference-scene
 * defaults (table 3 and docs/model.md; docs/cli.md). */
void ct_keys_bind_2d(ct_keyset *k, const ct_io *io, int with_run);

/* The mesh defaults of a bound keyset set to the firmware's (config.h
 * CM_FLOW_DEFAULT_NX x NY) instead of the host's, before the scene and the
 * --set words apply: a reduced model is for the real-time path, and the
 * host's 48 x 32 (24 x 16 already) exceeds its sampled-element capacity
 * (CM_ROM_MAX_SAMPLE).
 * rom build / compare and run --rom call it. */
void ct_keys_firmware_mesh(ct_keyset *k);

/* Checks across keys, after the scene and --set were applied: the
 * library's (cm_flow_check for steady, cm_model_check for run and sweep:
 * the parameter table's ranges and rules, e.g. phi_2 > phi_s, eps > 0,
 * h(x) > 0, avg_to >= avg_from), reported with the CLI key's name, then
 * for run: ph_high >= ph_low, 1 <= round(t_end/dt) <= CT_RUN_MAX_TICKS.
 * 0 or CT_EXIT_USAGE (one line printed). */
int ct_keys_check_2d(const ct_keyset *k);

/* One stderr note per explicitly set key that a 2D command ignores
 * (top, n; for run and sweep also ph and lambda). */
void ct_keys_note_ignored(const ct_keyset *k);

/* Resolved values: the wall angles (an explicitly set per-wall key wins
 * over phi_w_deg), lambda and lambda_in (default: h_out). */
double ct_keys_phi_w_base(const ct_keyset *k);
double ct_keys_phi_w_top(const ct_keyset *k);
double ct_keys_lambda(const ct_keyset *k);
double ct_keys_lambda_in(const ct_keyset *k);

/* Solver / model parameters from the keys (firmware defaults for what
 * has no key: bubbles, continuation_iters, tol, cfl_max, switches). */
void ct_keys_fill_flow(const ct_keyset *k, cm_flow_params *prm);
void ct_keys_fill_model(const ct_keyset *k, cm_model_params *prm);

/* The feed grading of the feed keys into g (K = 0 for feed = none):
 * CM_OK or the library's code (cm_grading_*). */
int ct_keys_feed(const ct_keyset *k, cm_grading *g);

/* The CLI key behind a library parameter name (cm_param_name) in the 2D
 * commands, e.g. "zeta_s" -> "phi_s_deg"; the name itself when there is
 * no other key. */
const char *ct_keys_cli_name(const char *fw_name);

/* Number of steps round(t_end / dt) and of ticks per stroke
 * round(1 / (R dt)) (at least 1). */
int ct_keys_ticks(const ct_run_keys *r);
int ct_keys_stroke_ticks(const ct_run_keys *r);

#endif /* CT_KEYS_H */
