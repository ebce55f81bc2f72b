/* cmd_rom.c - `crusher rom build|info`: train, write and inspect reduced
 * models (docs/rom.md). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "json.h"
#include "keys.h"
#include "runner.h"
#include "svg.h"
#include "rom_auto.h"
#include "rom_file.h"
#include "rom_train.h"

enum { OPT_OUT, OPT_MODES, OPT_MODES_MAX, OPT_ITERS, OPT_MAX_TICKS, OPT_TEST,
       OPT_STROKES, OPT_MARGIN, OPT_R, OPT_LAM, OPT_TOL, OPT_PERTURB, OPT_JAC,
       OPT_ETEST, OPT_FINE, OPT_RICH, OPT_FINE_MAX, OPT_C, OPT_JSON, OPT_ROM,
       OPT_SVG, OPT_CSV, OPT_REF_ITERS, N_OPTS };

static const ct_opt k_opts[N_OPTS] = {
    {"-o", "FILE", "build: write the reduced model to FILE"},
    {"--modes", "N", "build: POD modes r (default 12)"},
    {"--modes-max", "N",
     "build: retrain with N modes when the reduced tick reproduces fewer "
     "than 90 % of its training ticks within 1 % (default: --modes)"},
    {"--rom-iters", "N",
     "build: chord iterations per reduced tick, calibrated at and stored as "
     "the run's default (2)"},
    {"--max-ticks", "N",
     "build: after --strokes, on stroke by stroke until the crushing "
     "transient settles, within N ticks a trajectory (0: --strokes "
     "exactly, the default)"},
    {"--test", "N", "build: test vectors nt >= r (default 2 r)"},
    {"--strokes", "N", "build: strokes per training trajectory, at least (10)"},
    {"--margin", "F", "build: stroke range widened by F at both ends (0.05)"},
    {"--R", "LIST", "build: stroke rates to train at (default: the scene's)"},
    {"--lambda-in", "LIST", "build: feed sizes to train at (the scene's)"},
    {"--ecsw-tol", "F", "build: ECSW fit tolerance (1e-2)"},
    {"--perturb", "N", "build: perturbed states per ECSW snapshot (1)"},
    {"--jacobians", "N", "build: tabulated reduced Jacobians (32; 0: none)"},
    {"--test-space", "error|residual",
     "build: test vectors spanning J V (residual, default) or J^-T W V; "
     "unless given, a weak model is trained again with error"},
    {"--fine", "NXxNY",
     "build: fit the outputs' correction to the full model on this finer "
     "mesh, run beside the trainer (docs/rom.md \"The fine trainer's "
     "correction\"; default none)"},
    {"--fine-richardson", NULL,
     "build: fit the correction to 2 F - F_half instead, the --fine mesh's "
     "outputs F extrapolated at order 1 with those of its half mesh "
     "(NX/2 x NY/2, run beside too; docs/rom.md \"Richardson\")"},
    {"--fine-max-ticks", "N",
     "build: the correction's trajectory goes on after the training's "
     "ticks, stroke by stroke, until the --fine model's crushing transient "
     "settles, within N ticks (default 0: the training's ticks; docs/rom.md "
     "\"The periodic state\")"},
    {"--c", "FILE", "build: also write the model as C source of const tables"},
    {"--json", NULL, "build: the training report, info: the header, compare: the counts, as one JSON line"},
    {"--rom", "FILE", "compare: the reduced model to run"},
    {"--svg", "FILE", "compare: Q_out of both ticks over the run as SVG"},
    {"--csv", "FILE",
     "compare: one row a tick: t, ph, Q_out of both, flagged, q_err_est"},
    {"--ref-iters", "N",
     "compare: Newton iterations of the full-order tick, 1..64 (default "
     "the scene's newton_iters, the trainer's tick; more: the converged "
     "solve the certificate estimates against)"},
};

void ct_help_rom(FILE *f)
{
    (void)fputs(
        "usage: crusher rom build [scene.ini] [--set key=value]... -o FILE\n"
        "                         [--modes N] [--strokes N] [--max-ticks N]\n"
        "                         [--rom-iters N] [--margin F]\n"
        "                         [--R r1,r2,..] [--lambda-in l1,l2,..]\n"
        "                         [--ecsw-tol F] [--c FILE.c] [--json]\n"
        "       crusher rom info FILE [--json]\n"
        "       crusher rom compare [scene.ini] [--set key=value]... --rom FILE\n"
        "                           --svg FILE.svg [--csv FILE]\n"
        "                           [--ref-iters N] [--json]\n\n"
        "build trains the reduced tick of the scene from full-order ticks\n"
        "(docs/rom.md): snapshots over the stroke widened by --margin, from\n"
        "the init through the crushing transient, at each stroke rate and\n"
        "feed size; POD modes; ECSW sampled elements and weights.  It writes\n"
        "a versioned, checksummed model that `crusher run --rom FILE` and\n"
        "cm_rom_from_bytes load.  build, compare and `run --rom` use the\n"
        "firmware's mesh (12 x 8) unless nx, ny are set.  info prints a model\n"
        "file's header.\n"
        "compare runs the scene with the full-order tick and with the reduced\n"
        "tick (no fallback) on the same samples, prints one line of counts and\n"
        "draws Q_out of both, the flagged reduced ticks marked.\n\n",
        f);
    ct_opts_help(k_opts, N_OPTS, f);
}

static int parse_list(const char *s, double *v, int cap)
{
    int n = 0;
    char *end = NULL;
    while (s && *s && n < cap) {
        v[n++] = strtod(s, &end);
        if (end == s || (*end != ',' && *end != '\0') || !(v[n - 1] > 0.0))
            return -1;
        s = *end == ',' ? end + 1 : end;
    }
    return n;
}

/* An option's value into *v when given: 0, or -1 when it is not a
 * number (ct_parse_int, ct_parse_real). */
static int opt_int(const ct_args *a, int opt, int *v)
{
    return a->given[opt] ? ct_parse_int(a->value[opt], v) : 0;
}

static int opt_real(const ct_args *a, int opt, double *v)
{
    return a->given[opt] ? ct_parse_real(a->value[opt], v) : 0;
}

static int read_opts(const ct_io *io, const ct_args *a, ct_rom_opts *o)
{
    int bad = opt_int(a, OPT_MODES, &o->modes);
    o->test = 2 * o->modes;
    bad |= opt_int(a, OPT_TEST, &o->test);
    bad |= opt_int(a, OPT_STROKES, &o->strokes);
    bad |= opt_int(a, OPT_ITERS, &o->iters);
    bad |= opt_int(a, OPT_MAX_TICKS, &o->max_ticks);
    bad |= opt_int(a, OPT_FINE_MAX, &o->fine_max_ticks);
    bad |= a->given[OPT_FINE_MAX] && !a->given[OPT_FINE];
    bad |= opt_real(a, OPT_MARGIN, &o->ph_margin);
    bad |= opt_real(a, OPT_TOL, &o->ecsw_tol);
    bad |= opt_int(a, OPT_PERTURB, &o->perturb);
    bad |= opt_int(a, OPT_JAC, &o->jacobians);
    if (a->given[OPT_ETEST]) {
        const char *v = a->value[OPT_ETEST];
        bad |= strcmp(v, "error") != 0 && strcmp(v, "residual") != 0;
        o->error_test = strcmp(v, "error") == 0;
    }
    if (a->given[OPT_FINE])
        bad |= ct_parse_mesh(a->value[OPT_FINE], CM_MAX_NX, CM_MAX_NY,
                             &o->fine_nx, &o->fine_ny) != 0;
    o->fine_order = a->given[OPT_RICH] ? 1 : 0;
    bad |= o->fine_order == 1 &&
           (o->fine_nx % 2 != 0 || o->fine_ny % 2 != 0 || o->fine_nx < 2);
    if (a->given[OPT_R])
        o->n_R = parse_list(a->value[OPT_R], o->R, CT_ROM_MAX_TRAJ);
    if (a->given[OPT_LAM])
        o->n_lam = parse_list(a->value[OPT_LAM], o->lam, CT_ROM_MAX_TRAJ);
    if (bad || o->modes < 1 || o->modes > CM_ROM_MAX_MODES ||
        o->test < o->modes || o->test > CM_ROM_MAX_TEST || o->strokes < 1 ||
        o->iters < 1 || o->iters > CM_ROM_MAX_ITERS || o->max_ticks < 0 ||
        o->fine_max_ticks < 0 ||
        o->perturb < 0 || o->perturb > 8 || o->jacobians < 0 ||
        o->jacobians > CM_ROM_MAX_JAC ||
        !(o->ph_margin >= 0.0 && o->ph_margin <= 1.0) || o->n_R < 1 ||
        o->n_lam < 1 || !(o->ecsw_tol > 0.0 && o->ecsw_tol < 1.0)) {
        ct_errorf(io, "bad training option (modes 1..%d, test modes..%d, "
                      "strokes >= 1, max-ticks and fine-max-ticks >= 0 (the "
                      "latter with --fine), rom-iters 1..%d, "
                      "perturb 0..8, jacobians 0..%d, margin in [0, 1], "
                      "positive lists, ecsw-tol in (0, 1), fine NXxNY up to "
                      "%dx%d, even with --fine-richardson)",
                  CM_ROM_MAX_MODES, CM_ROM_MAX_TEST, CM_ROM_MAX_ITERS,
                  CM_ROM_MAX_JAC, CM_MAX_NX, CM_MAX_NY);
        return CT_EXIT_USAGE;
    }
    return 0;
}

static void report(FILE *f, const ct_rom_report *r, const cm_rom_basis *b,
                   int json)
{
    if (json) {
        (void)fprintf(f,
                      "{\"modes\":%d,\"rom_iters\":%u,"
                      "\"sampled_elements\":%d,\"snapshots\":%d,"
                      "\"ticks\":%d,\"strokes\":%d,\"unsettled\":%d,"
                      "\"energy_lost\":%.4g,\"sigma_next\":%.4g,"
                      "\"ecsw_rows\":%d,\"ecsw_fit\":%.4g,"
                      "\"ecsw_holdout\":%.4g,\"proj_Q_err\":%.4g,"
                      "\"res_tol\":%.4g,\"calib_ticks\":%d,"
                      "\"calib_ok\":%d,\"stroke_err\":%.4g,"
                      "\"test_space\":\"%s\","
                      "\"fine\":\"%dx%d\",\"fine_richardson\":%d,"
                      "\"corr_rows\":%d,\"corr_ticks\":%d,"
                      "\"corr_rms_Q\":%.4g,"
                      "\"corr_fit_Q\":%.4g,\"corr_rms_mean_speed\":%.4g,"
                      "\"corr_fit_mean_speed\":%.4g,"
                      "\"corr_rms_lambda_flux\":%.4g,"
                      "\"corr_fit_lambda_flux\":%.4g,\"seconds\":%.3f}\n",
                      b->r, b->iters, b->ns, r->snapshots, r->ticks,
                      r->strokes, r->unsettled, r->energy_lost,
                      r->sigma[b->r], r->ecsw_rows, r->ecsw_fit,
                      r->ecsw_holdout, r->proj_q_err, r->res_tol,
                      r->calib_ticks, r->calib_ok, r->stroke_err,
                      r->error_test ? "error" : "residual", b->fine_nx,
                      b->fine_ny, b->fine_order,
                      r->corr_rows, r->corr_ticks, r->corr_rms[0],
                      r->corr_fit[0], r->corr_rms[1], r->corr_fit[1],
                      r->corr_rms[3],
                      r->corr_fit[3], r->seconds);
        return;
    }
    (void)fprintf(f,
                  "rom: %d modes, %d of %d elements sampled, %d snapshots of "
                  "%d ticks (%d strokes at most), p_h in [%.4f, %.4f]\n"
                  "pod: energy lost %.3g, sigma_%d/sigma_1 %.3g\n"
                  "ecsw: %d rows, fit %.3g, hold-out %.3g; projection Q_out "
                  "error %.3g; the %s test space\n"
                  "certificate: residual bound %.3g r_scale (%d of %d reduced "
                  "ticks of %u iterations within 1 %% of the trainer; stroke "
                  "means within %.2f %%); %.2f s\n",
                  b->r, b->ns, b->nx * b->ny, r->snapshots, r->ticks,
                  r->strokes, (double)b->ph_lo, (double)b->ph_hi,
                  r->energy_lost,
                  b->r + 1, r->sigma[b->r], r->ecsw_rows, r->ecsw_fit,
                  r->ecsw_holdout, r->proj_q_err,
                  r->error_test ? "error" : "residual", r->res_tol, r->calib_ok,
                  r->calib_ticks, b->iters, 100.0 * r->stroke_err,
                  r->seconds);
    if (b->fine_nx > 0)
        (void)fprintf(f,
                      "fine correction: to %d x %d%s, %d rows of %d ticks; "
                      "rms of "
                      "ln(fine/coarse) Q_out %.3g -> %.3g, M|u| %.3g -> "
                      "%.3g, lam_flux %.3g -> %.3g (each tick left out of "
                      "its own correction)\n",
                      b->fine_nx, b->fine_ny,
                      b->fine_order == 1 ? " (2 F - F_half)" : "",
                      r->corr_rows, r->corr_ticks, r->corr_rms[0],
                      r->corr_fit[0], r->corr_rms[1], r->corr_fit[1],
                      r->corr_rms[3], r->corr_fit[3]);
}

static int cmd_build(const ct_io *io, const ct_args *a, ct_keyset *k)
{
    static cm_rom_basis b;
    cm_model_params prm;
    ct_rom_opts o;
    ct_rom_report rep;
    if (!a->given[OPT_OUT]) {
        ct_errorf(io, "rom build needs -o FILE");
        return CT_EXIT_USAGE;
    }
    ct_keys_fill_model(k, &prm);
    ct_rom_default_opts(&prm, k->run.R, &o);
    int rc = read_opts(io, a, &o);
    if (rc != 0)
        return rc;
    if (a->given[OPT_LAM] && prm.feed.K > 0) {
        ct_errorf(io, "--lambda-in has no effect with a feed grading: the "
                      "inlet size is the feed's mean (train one model per "
                      "feed)");
        return CT_EXIT_USAGE;
    }
    int mmax = o.modes;
    if (opt_int(a, OPT_MODES_MAX, &mmax) != 0 || mmax < o.modes ||
        mmax > CM_ROM_MAX_MODES ||
        (!a->given[OPT_TEST] && 2 * mmax > CM_ROM_MAX_TEST)) {
        ct_errorf(io, "bad --modes-max (--modes..%d)", CM_ROM_MAX_MODES);
        return CT_EXIT_USAGE;
    }
    const unsigned given = (a->given[OPT_TEST] ? CT_GIVEN_TEST : 0u) |
                           (a->given[OPT_ETEST] ? CT_GIVEN_SPACE : 0u);
    rc = ct_rom_train_scene(io, &prm, &k->run, &o, mmax, given, &b, &rep);
    if (rc != 0)
        return rc;
    report(io->out, &rep, &b, a->given[OPT_JSON]);
    if (ct_rom_weak(&rep))
        ct_errorf(io, "warning: the reduced tick is within 1 %% of its "
                      "trainer on only %d of its %d training ticks, and "
                      "without fallback its stroke means were up to %.1f %% "
                      "off the trainer's: expect flagged ticks (more "
                      "--modes, or run with the fallback)",
                  rep.calib_ok, rep.calib_ticks, 100.0 * rep.stroke_err);
    if (rep.unsettled > 0)
        ct_errorf(io, "warning: the crushing transient of %d training "
                      "trajectories had not settled after %d strokes: a "
                      "longer run may leave the trained envelope, and its "
                      "ticks are then flagged (more --strokes or "
                      "--max-ticks, and --modes)",
                  rep.unsettled, rep.strokes);
    if (b.nk > 0 && rep.corr_fit[0] > CT_ROM_CORR_WARN)
        ct_errorf(io, "warning: the fine correction predicts its own ticks "
                      "(each left out) only to %.1f %% rms in Q_out: the fine "
                      "and the coarse trajectories part, expect single "
                      "ticks' errors of that size",
                  100.0 * rep.corr_fit[0]);
    rc = ct_rom_write(io, a->value[OPT_OUT], &b);
    if (rc == 0 && a->given[OPT_C])
        rc = ct_rom_write_c(io, a->value[OPT_C], &b);
    return rc;
}

/* rom info --json: the header as one JSON line. */
static void info_json(FILE *f, const cm_rom_basis *b)
{
    ct_json j;
    ct_json_begin(&j, f);
    ct_json_int(&j, "version", (long)b->version);
    ct_json_str(&j, "real", b->real_size == 8 ? "double" : "float");
    ct_json_int(&j, "nx", b->nx);
    ct_json_int(&j, "ny", b->ny);
    ct_json_int(&j, "unknowns", b->nz);
    ct_json_int(&j, "modes", b->r);
    ct_json_int(&j, "sampled_elements", b->ns);
    ct_json_int(&j, "rom_iters", (long)b->iters);
    ct_json_num(&j, "ph_lo", (double)b->ph_lo);
    ct_json_num(&j, "ph_hi", (double)b->ph_hi);
    ct_json_num(&j, "lambda_lo", (double)b->lam_lo);
    ct_json_num(&j, "lambda_hi", (double)b->lam_hi);
    ct_json_num(&j, "lambda_in_lo", (double)b->in_lo[CM_ROM_IN_LAMBDA_IN]);
    ct_json_num(&j, "lambda_in_hi", (double)b->in_hi[CM_ROM_IN_LAMBDA_IN]);
    ct_json_num(&j, "delta", (double)b->in_lo[CM_ROM_IN_DELTA]);
    ct_json_num(&j, "dt", (double)b->in_lo[CM_ROM_IN_DT]);
    ct_json_int(&j, "fine_nx", b->fine_nx);
    ct_json_int(&j, "fine_ny", b->fine_ny);
    ct_json_int(&j, "fine_richardson", b->fine_order);
    ct_json_int(&j, "corr_rows", b->fine_nx > 0 ? b->nk : 0);
    ct_json_end(&j);
}

static int cmd_info(const ct_io *io, const ct_args *a)
{
    static cm_rom_basis b;
    if (a->npos < 2) {
        ct_errorf(io, "rom info needs FILE");
        return CT_EXIT_USAGE;
    }
    int rc = ct_rom_read(io, a->pos[1], &b);
    if (rc != 0)
        return rc;
    if (a->given[OPT_JSON]) {
        info_json(io->out, &b);
        return 0;
    }
    (void)fprintf(io->out,
                  "%s: version %u, %s, mesh %d x %d (nb %d), %d unknowns, "
                  "%d modes, %d sampled elements, %u chord iterations, "
                  "p_h in [%.4g, %.4g], lambda in [%.4g, %.4g], trained at "
                  "inlet size [%.4g, %.4g], delta %.4g, dt %.4g, ",
                  a->pos[1], b.version, b.real_size == 8 ? "double" : "float",
                  b.nx, b.ny, b.nb, b.nz, b.r, b.ns, b.iters, (double)b.ph_lo,
                  (double)b.ph_hi, (double)b.lam_lo, (double)b.lam_hi,
                  (double)b.in_lo[CM_ROM_IN_LAMBDA_IN],
                  (double)b.in_hi[CM_ROM_IN_LAMBDA_IN],
                  (double)b.in_lo[CM_ROM_IN_DELTA],
                  (double)b.in_lo[CM_ROM_IN_DT]);
    if (b.fine_nx > 0)
        (void)fprintf(io->out,
                      "outputs corrected to %d x %d%s by a table of %d rows\n",
                      b.fine_nx, b.fine_ny,
                      b.fine_order == 1 ? " extrapolated with its half mesh"
                                        : "",
                      b.nk);
    else
        (void)fputs("outputs uncorrected\n", io->out);
    return 0;
}

/* ---- compare: both ticks on the same samples ------------------------------ */
static cm_model g_full, g_red;

typedef struct {
    int n, flagged, big, big_flagged;
    double t[CT_RUN_MAX_TICKS], qf[CT_RUN_MAX_TICKS], qr[CT_RUN_MAX_TICKS];
    double tf[CT_RUN_MAX_TICKS], qflag[CT_RUN_MAX_TICKS];
    double ph[CT_RUN_MAX_TICKS], qerr[CT_RUN_MAX_TICKS];
    int bad[CT_RUN_MAX_TICKS]; /* the reduced tick flagged */
    double worst, worst_unflagged;
} cmp_series;

/* The reduced tick against the full one it reduces: a model's fine
 * correction (docs/rom.md "The fine trainer's correction") is left out. */
static int compare_init(const ct_io *io, const cm_model_params *prm,
                        double ph0, int ref_iters, cm_rom_basis *b)
{
    b->nk = 0;
    b->fine_nx = b->fine_ny = b->fine_order = 0;
    int rc = cm_model_init(&g_full, prm, (real_t)ph0);
    if (rc == CM_OK && ref_iters > 0)
        rc = cm_model_set_newton_iters(&g_full, ref_iters);
    if (rc == CM_OK)
        rc = cm_model_init(&g_red, prm, (real_t)ph0);
    if (rc == CM_OK)
        rc = cm_model_set_rom(&g_red, b);
    if (rc == CM_OK)
        rc = cm_model_set_rom_options(&g_red, g_red.rom.iters, 0);
    if (rc != CM_OK)
        ct_errorf(io, "compare: %s", cm_strerror(rc));
    return rc == CM_OK ? 0 : CT_EXIT_USAGE;
}

static void compare_run(const ct_keyset *k, cmp_series *c)
{
    const int n = ct_keys_ticks(&k->run);
    const ct_stroke_gen gen = {k->run.ph_low, k->run.ph_high, k->run.R, 0.0};
    cm_outputs of, orr;
    memset(c, 0, sizeof *c);
    for (int i = 1; i <= n && i <= CT_RUN_MAX_TICKS; i++) {
        const double t = (double)i * k->run.dt;
        const real_t ph = (real_t)ct_stroke_at(&gen, t);
        (void)cm_model_step(&g_full, ph, &of);
        (void)cm_model_step(&g_red, ph, &orr);
        const double e = fabs((double)(orr.Q_out / of.Q_out) - 1.0);
        c->t[c->n] = t;
        c->qf[c->n] = (double)of.Q_out;
        c->qr[c->n] = (double)orr.Q_out;
        c->ph[c->n] = (double)ph;
        c->qerr[c->n] = (double)orr.q_err_est;
        c->bad[c->n] = orr.status != CM_STEP_OK;
        if (orr.status != CM_STEP_OK) {
            c->tf[c->flagged] = t;
            c->qflag[c->flagged++] = (double)orr.Q_out;
        }
        c->big += e > 0.02;
        c->big_flagged += e > 0.02 && orr.status != CM_STEP_OK;
        c->worst = e > c->worst ? e : c->worst;
        if (orr.status == CM_STEP_OK && e > c->worst_unflagged)
            c->worst_unflagged = e;
        c->n++;
    }
}

static int compare_plot(const ct_io *io, const char *path, const cmp_series *c)
{
    static ct_plot p;
    ct_plot_init(&p);
    p.title = "Q_out: the full-order and the reduced tick on the same samples";
    p.subtitle = "reduced tick without fallback; markers: ticks its certificate "
                 "flags (docs/rom.md)";
    p.xlabel = "t";
    p.ylabel = "Q_out";
    p.legend = CT_LEGEND_TOP_LEFT;
    p.grid = 1;
    (void)ct_plot_add(&p, c->t, c->qf, c->n, "full-order tick");
    ct_series *r = ct_plot_add(&p, c->t, c->qr, c->n, "reduced tick");
    if (r != NULL)
        r->dash = CT_DASH_DASHED;
    ct_series *m = ct_plot_add(&p, c->tf, c->qflag, c->flagged,
                               "flagged (uncertified)");
    if (m != NULL) {
        m->marker = CT_MARK_CIRCLE;
        m->no_line = 1;
    }
    return ct_plot_write(&p, path, 900.0, 480.0, io);
}

/* compare --csv: the ticks of c. */
static int compare_csv(const ct_io *io, const char *path, const cmp_series *c)
{
    FILE *f = fopen(path, "w");
    if (f == NULL) {
        ct_errorf(io, "cannot write '%s'", path);
        return CT_EXIT_FAIL;
    }
    (void)fputs("t,ph,Q_out_full,Q_out_reduced,flagged,q_err_est\n", f);
    for (int i = 0; i < c->n; i++)
        (void)fprintf(f, "%.10g,%.10g,%.10g,%.10g,%d,%.6g\n", c->t[i],
                      c->ph[i], c->qf[i], c->qr[i], c->bad[i], c->qerr[i]);
    if (fclose(f) != 0) {
        ct_errorf(io, "cannot write '%s'", path);
        return CT_EXIT_FAIL;
    }
    return 0;
}

/* compare --json: the counts of the text line, relative differences. */
static void compare_json(FILE *f, const cmp_series *c)
{
    ct_json j;
    ct_json_begin(&j, f);
    ct_json_int(&j, "ticks", c->n);
    ct_json_int(&j, "flagged", c->flagged);
    ct_json_int(&j, "off_2pct", c->big);
    ct_json_int(&j, "off_2pct_flagged", c->big_flagged);
    ct_json_num(&j, "largest_Q_out_diff", c->worst);
    ct_json_num(&j, "largest_Q_out_diff_unflagged", c->worst_unflagged);
    ct_json_end(&j);
}

static int cmd_compare(const ct_io *io, const ct_args *a, ct_keyset *k)
{
    static cm_rom_basis b;
    static cmp_series c;
    cm_model_params prm;
    if (!a->given[OPT_ROM] || !a->given[OPT_SVG]) {
        ct_errorf(io, "rom compare needs --rom FILE and --svg FILE");
        return CT_EXIT_USAGE;
    }
    int ref_iters = 0;
    if (opt_int(a, OPT_REF_ITERS, &ref_iters) != 0 ||
        (a->given[OPT_REF_ITERS] &&
         (ref_iters < 1 || ref_iters > CM_FLOW_MAX_NEWTON))) {
        ct_errorf(io, "rom compare: --ref-iters wants 1..%d",
                  CM_FLOW_MAX_NEWTON);
        return CT_EXIT_USAGE;
    }
    int rc = ct_rom_read(io, a->value[OPT_ROM], &b);
    if (rc != 0)
        return rc;
    ct_keys_fill_model(k, &prm);
    const ct_stroke_gen gen = {k->run.ph_low, k->run.ph_high, k->run.R, 0.0};
    rc = compare_init(io, &prm, ct_stroke_at(&gen, 0.0), ref_iters, &b);
    if (rc != 0)
        return rc;
    compare_run(k, &c);
    if (a->given[OPT_JSON])
        compare_json(io->out, &c);
    else
        (void)fprintf(io->out,
                      "compare: %d ticks, %d flagged, %d more than 2 %% off "
                      "the full tick (%d of them flagged), largest Q_out "
                      "difference %.3g %% (%.3g %% at a tick not flagged)\n",
                      c.n, c.flagged, c.big, c.big_flagged, 100.0 * c.worst,
                      100.0 * c.worst_unflagged);
    if (a->given[OPT_CSV] && compare_csv(io, a->value[OPT_CSV], &c) != 0)
        return CT_EXIT_FAIL;
    return compare_plot(io, a->value[OPT_SVG], &c);
}

int ct_cmd_rom(const ct_io *io, int argc, char **argv)
{
    static ct_keyset k;
    ct_args a;
    ct_keys_bind_2d(&k, io, 1);
    ct_keys_firmware_mesh(&k);
    int rc = ct_args_parse(io, k_opts, N_OPTS, 2, argc, argv, &a);
    if (rc != 0 || a.help) {
        if (a.help)
            ct_help_rom(io->out);
        return rc;
    }
    const char *sub = a.npos > 0 ? a.pos[0] : "";
    if (strcmp(sub, "info") == 0)
        return cmd_info(io, &a);
    if (strcmp(sub, "build") != 0 && strcmp(sub, "compare") != 0) {
        ct_errorf(io, "rom: expected 'build', 'info' or 'compare'");
        return CT_EXIT_USAGE;
    }
    rc = ct_args_apply(&k.ps, &a, a.npos > 1 ? a.pos[1] : NULL);
    if (rc == 0)
        rc = ct_keys_check_2d(&k);
    if (rc != 0)
        return rc;
    ct_keys_note_ignored(&k);
    return strcmp(sub, "compare") == 0 ? cmd_compare(io, &a, &k)
                                       : cmd_build(io, &a, &k);
}
