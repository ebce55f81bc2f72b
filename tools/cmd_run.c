/* cmd_run.c - `crusher run`: the soft-sensor model over t in [0, t_end]. */
#include <math.h>
#include <string.h>

#include "cli.h"
#include "host/hal_host.h"
#include "keys.h"
#include "rom_auto.h"
#include "rom_file.h"
#include "runner.h"
#include "runplots.h"

enum { OPT_TRACE, OPT_CSV, OPT_SVG, OPT_JSON, OPT_ROM, OPT_ROM_ITERS,
       OPT_ROM_FALLBACK, OPT_ROM_BROYDEN, OPT_ROM_INIT, OPT_ROM_CACHE,
       OPT_ESTIMATE, N_OPTS };

static const ct_opt k_opts[N_OPTS] = {
    {"--trace", "FILE",
     "p_h samples, one per tick (CSV, first field; '-' = stdin) instead of "
     "the stroke generator"},
    {"--csv", "FILE", "one row of outputs per tick (hal_host_csv_row)"},
    {"--svg", "DIR", "write figures 17-22 of the run into DIR (and "
                     "grading_curves.svg with a feed grading)"},
    {"--json", NULL,
     "print only the final JSON line on stdout (stroke lines go to stderr)"},
    {"--rom", "FILE",
     "run the reduced tick of the model FILE (crusher rom build, docs/rom.md) "
     "instead of the scene's own (key rom); the firmware's mesh unless nx, "
     "ny are set"},
    {"--rom-iters", "N", "reduced Gauss-Newton iterations per tick"},
    {"--rom-fallback", "0|1",
     "1: a tick whose certificate fails runs the full-order tick (default)"},
    {"--rom-broyden", "0|1",
     "1: reduced iterations update the last Jacobian (Broyden)"},
    {"--rom-init", NULL,
     "with --rom: start from the model's reduced steady state, without the "
     "full-order solver, as the loaded-model firmware does "
     "(cm_model_init_rom; no fallback unless --rom-fallback 1)"},
    {"--rom-cache", "DIR",
     "rom=auto: keep the scene's trained model in DIR (default "
     "$CRUSHER_ROM_CACHE, else $XDG_CACHE_HOME/crusher, else "
     "~/.cache/crusher; '' : no cache)"},
    {"--estimate", NULL,
     "also run the full tick on the half mesh (nx/2 x ny/2) with the same "
     "samples; JSON gains M2_Q_out_half and Q_out_err_est = 100 (M2_Q_out - "
     "M2_Q_out_half) / M2_Q_out, the estimated % by which M2_Q_out is below "
     "the converged one, and the Richardson extrapolations at order 1 "
     "M2_Q_out_extrap and M2_lambda_out_flux_extrap = 2 M2 - M2_half, "
     "M2_mean_speed_extrap = M2_mean_speed M2_Q_out_extrap / M2_Q_out "
     "(docs/reference.md \"Richardson\")"},
};

/* ---- the tick: key rom ------------------------------------------------------- */
enum { ROM_AUTO = 0, ROM_OFF = 1 };
static const char *const k_rom_names[] = {"auto", "off", NULL};
static const ct_key k_rom_keys[] = {
    {"rom", CT_KEY_CHOICE, 0.0, CT_LIM_NONE, 0.0, CT_LIM_NONE, 0.0,
     k_rom_names, 0,
     "the tick: auto (the reduced tick, trained for the scene at its mesh "
     "and cached, the full tick as its fallback; docs/rom.md) or off (the "
     "full-order tick)",
     0, CT_CONV_NONE},
};
static const ct_key_group k_group_rom = {
    "Tick key (docs/rom.md \"The reduced tick by default\")", k_rom_keys,
    1};

static void help_text(FILE *f, const ct_params *ps)
{
    (void)fputs(
        "usage: crusher run [scene.ini] [--set key=value]... [--trace FILE] "
        "[--csv FILE] [--svg DIR] [--json]\n\n"
        "Runs the soft-sensor model (cm_model_init, then cm_model_step once\n"
        "per sample) over t in [0, t_end]: init at t = 0 with p_h(0), then\n"
        "ticks k = 1..round(t_end/dt) with the stroke sample\n"
        "p_h(k dt) = ph_low + (ph_high - ph_low)(1 + sin(2 pi R k dt - pi/2))\n"
        "(eq. 25c as printed), or with the samples of --trace (one per tick;\n"
        "a non-numeric first line is a header, blank lines and # comments are\n"
        "skipped, nan/inf/negative values are samples the model rejects; at\n"
        "most round(t_end/dt) samples are used; the init uses the first\n"
        "sample in [0, bound (19)), else ph_low).\n"
        "Output: one line per stroke (every round(1/(R dt)) ticks) and a\n"
        "summary; progress lines on stderr for runs of 200 ticks or more.\n\n",
        f);
    ct_opts_help(k_opts, N_OPTS, f);
    (void)fputs("\nKeys (angles in degrees):\n", f);
    ct_params_help(ps, f);
    (void)fputs(
        "\nDefaults: docs/scenes/reference.ini (paper table 3 and\n"
        "docs/model.md).  lambda_in follows h_out unless set.  The keys ph and\n"
        "lambda (steady's) and top, n (profile1d's) are accepted and ignored.\n"
        "JSON: {M2_lambda_out, M2_lambda_out_consistency, M2_lambda_out_flux,\n"
        "M2_mean_speed, M2_speed_consistency, M2_Q_out, [grading_classes,\n"
        "M2_P10, M2_P50, M2_P80, F80 (mm), M2_reduction_ratio: with a feed\n"
        "grading], ticks, rejected,\n"
        "degraded, tension, not_ok_flow, status}; M2_* are time means over\n"
        "[avg_from, avg_to]\n"
        "(null when no tick fell in the window); status is \"rejected\" if a\n"
        "sample was rejected, else \"degraded\" if a tick was degraded, else\n"
        "\"ok\".  tension counts the degraded ticks whose state has p < 0\n"
        "somewhere (outside the model, docs/model.md \"Tension\").\n"
        "Exit status: 0 ok (whatever the status), 1 I/O failure, 2 bad\n"
        "option, key, value, scene or trace file, or a parameter refused at\n"
        "init (nothing is written then).\n",
        f);
}

void ct_help_run(FILE *f)
{
    static ct_keyset k;
    static int rom;
    ct_io io = {f, stderr, "run"};
    ct_keys_bind_2d(&k, &io, 1);
    (void)ct_params_add(&k.ps, &k_group_rom, &rom);
    help_text(f, &k.ps);
}

/* ---- trace --------------------------------------------------------------- */
typedef struct {
    int n;
    real_t ph[CT_RUN_MAX_TICKS];
    int extra; /* samples beyond round(t_end/dt) were left */
} trace_buf;

static int read_trace(const ct_io *io, const char *path, int nmax,
                      trace_buf *t)
{
    int use_stdin = strcmp(path, "-") == 0;
    FILE *f = use_stdin ? stdin : fopen(path, "r");
    int line = 0, rc = HAL_SAMPLE_OK;
    real_t v = CM_R(0.0);
    const char *why = "not a decimal number";
    if (!f) {
        ct_errorf(io, "cannot open trace '%s'", path);
        return CT_EXIT_USAGE;
    }
    t->n = 0;
    t->extra = 0;
    while (t->n < nmax &&
           (rc = hal_host_read_trace_why(f, &line, &t->ph[t->n], &why)) ==
               HAL_SAMPLE_OK)
        t->n++;
    if (rc == HAL_SAMPLE_OK && hal_host_read_trace(f, &line, &v) ==
                                   HAL_SAMPLE_OK)
        t->extra = 1;
    if (!use_stdin)
        (void)fclose(f);
    if (rc == HAL_SAMPLE_ERROR) {
        ct_errorf(io, "%s:%d: %s (trace: one p_h sample per line)", path,
                  line, why);
        return CT_EXIT_USAGE;
    }
    if (t->n == 0) {
        ct_errorf(io, "trace '%s' has no samples", path);
        return CT_EXIT_USAGE;
    }
    return 0;
}

/* The first sample the model accepts at init, or ph_low. */
static double trace_ph0(const trace_buf *t, const cm_model_params *prm,
                        double ph_low)
{
    real_t lo = CM_R(0.0), hi = CM_R(0.0);
    (void)cm_model_params_sample_bounds(prm, &lo, &hi);
    for (int i = 0; i < t->n; i++)
        if (isfinite(t->ph[i]) && t->ph[i] >= CM_R(0.0) && t->ph[i] < hi)
            return (double)t->ph[i];
    return ph_low;
}

/* ---- set-up ---------------------------------------------------------------- */
typedef struct {
    ct_keyset k;
    ct_args a;
    cm_model_params prm;
    ct_stroke_gen gen;
    trace_buf trace;
    int use_trace;
    int nticks;
    double ph0;
    int rom;     /* ROM_AUTO or ROM_OFF (key rom)            */
    ct_rom_auto_info auto_rom; /* rom=auto without --rom: what it did */
    FILE *lines; /* stroke and summary lines */
} run_job;

static int read_inputs(const ct_io *io, run_job *j, int argc, char **argv)
{
    int rc = ct_args_parse(io, k_opts, N_OPTS, 1, argc, argv, &j->a);
    if (rc != 0 || j->a.help)
        return rc;
    if (j->a.given[OPT_ROM])
        ct_keys_firmware_mesh(&j->k);
    rc = ct_args_apply(&j->k.ps, &j->a, j->a.npos > 0 ? j->a.pos[0] : NULL);
    if (rc == 0)
        rc = ct_keys_check_2d(&j->k);
    if (rc != 0)
        return rc;
    ct_keys_note_ignored(&j->k);
    ct_keys_fill_model(&j->k, &j->prm);
    j->nticks = ct_keys_ticks(&j->k.run);
    j->gen = (ct_stroke_gen){j->k.run.ph_low, j->k.run.ph_high, j->k.run.R,
                             0.0};
    j->use_trace = j->a.given[OPT_TRACE];
    j->ph0 = ct_stroke_at(&j->gen, 0.0);
    if (!j->use_trace)
        return 0;
    rc = read_trace(io, j->a.value[OPT_TRACE], j->nticks, &j->trace);
    if (rc != 0)
        return rc;
    j->nticks = j->trace.n;
    j->ph0 = trace_ph0(&j->trace, &j->prm, j->k.run.ph_low);
    return 0;
}

static void header_lines(const run_job *j, const ct_runner *r)
{
    const cm_outputs *o = &r->m->out;
    const ct_run_keys *rk = &j->k.run;
    (void)fprintf(j->lines,
                  "run: %s, mesh %d x %d, dt %g, %d ticks to t = %g, ",
                  j->a.npos > 0 ? j->a.pos[0] : "default scene",
                  j->prm.flow.nx, j->prm.flow.ny, rk->dt, j->nticks,
                  (double)j->nticks * rk->dt);
    if (j->use_trace)
        (void)fprintf(j->lines, "trace %s\n", j->a.value[OPT_TRACE]);
    else
        (void)fprintf(j->lines,
                      "stroke p_h in [%g, %g] at R %g (%d ticks per stroke)\n",
                      rk->ph_low, 2.0 * rk->ph_high - rk->ph_low, rk->R,
                      r->stroke_ticks);
    const int reduced = o->tick_kind == CM_TICK_REDUCED; /* --rom-init */
    (void)fprintf(j->lines,
                  "init: t = 0, p_h %.4f, %s %s (%d iterations), Q_out "
                  "%.6f, M|u| %.5f, M(lam_out) %.6f (%.2f s)\n",
                  (double)o->ph, reduced ? "reduced model" : "Newton",
                  reduced ? (o->flow_ok ? "certified" : "not certified")
                          : ct_flow_status_name(o->flow_status),
                  o->newton_iters, (double)o->Q_out, (double)o->mean_speed,
                  (double)o->lambda_out, (double)r->init_us * 1e-6);
}

static void summary_lines(const run_job *j, const ct_runner *r)
{
    const cm_outputs *o = &r->m->out;
    double sec = (double)(hal_time_us() - r->t0_us) * 1e-6;
    (void)fprintf(j->lines,
                  "end: %u ticks: %u ok, %u degraded (%u in tension), %u "
                  "rejected -> status %s (%.1f s, %.2f ms per tick)\n",
                  r->st.ticks, r->st.ticks - r->st.degraded - r->st.rejected,
                  r->st.degraded, r->st.tension, r->st.rejected,
                  ct_run_status(&r->st), sec,
                  1e3 * sec / (double)(r->st.ticks > 0 ? r->st.ticks : 1));
    if (o->m2_count <= 0) {
        (void)fprintf(j->lines, "M_2: no tick in the window [%g, %g]\n",
                      j->k.run.avg_from, j->k.run.avg_to);
        return;
    }
    (void)fprintf(j->lines,
                  "M_2 over t in [%g, %g] (%d ticks): M(lambda_out) %.6f  "
                  "varsigma(lambda_out) %.6f  flux-weighted size %.6f  "
                  "M(|u|) %.5f  varsigma(|u|) %.5f  Q_out %.6f\n",
                  j->k.run.avg_from, j->k.run.avg_to, o->m2_count,
                  (double)o->m2_lambda_out,
                  (double)o->m2_lambda_out_consistency,
                  (double)o->m2_lambda_out_flux, (double)o->m2_mean_speed,
                  (double)o->m2_speed_consistency, (double)o->m2_Q_out);
    if (o->grading_k > 0) {
        cm_plant_outputs po;
        ct_run_plant(r, o, &po);
        (void)fprintf(j->lines,
                      "M_2 product grading (%d classes, %s, h = %g mm): P80 "
                      "%.2f mm  P50 %.2f mm  P10 %.2f mm  F80 %.2f mm  "
                      "reduction ratio F80/P80 %.2f\n",
                      o->grading_k,
                      j->prm.breakage == CM_BREAKAGE_T10 ? "t10 breakage"
                                                         : "eq. (26) per class",
                      j->k.feed.gap_mm, (double)po.m2_p80_mm,
                      (double)po.m2_p50_mm, (double)po.m2_p10_mm,
                      (double)po.f80_mm, (double)po.m2_reduction_ratio);
    }
}

/* ---- the run ------------------------------------------------------------------ */
/* The companion of --estimate: the same scene on the half mesh. */
static cm_model g_half;

static void run_loop(run_job *j, ct_runner *r)
{
    for (int k = 1; k <= j->nticks; k++) {
        double ph = j->use_trace ? (double)j->trace.ph[k - 1]
                                 : ct_stroke_at(&j->gen, (double)k * r->dt);
        ct_run_tick(r, k, ph);
        if (r->half != NULL) {
            cm_outputs o;
            (void)cm_model_step(&g_half, (real_t)ph, &o);
        }
    }
    ct_run_finish(r);
}

/* --estimate: init the companion at ph0 on nx/2 x ny/2 (at least 1 x 1);
 * a companion the init refuses leaves the estimate out (a note). */
static void start_half(const ct_io *io, const run_job *j, ct_runner *r)
{
    cm_model_params hp = j->prm;
    hp.flow.nx = hp.flow.nx / 2 > 0 ? hp.flow.nx / 2 : 1;
    hp.flow.ny = hp.flow.ny / 2 > 0 ? hp.flow.ny / 2 : 1;
    int rc = cm_model_init(&g_half, &hp, (real_t)j->ph0);
    if (rc != CM_OK) {
        ct_errorf(io, "note: --estimate: the half mesh %d x %d refused the "
                      "scene (%s): no estimate",
                  hp.flow.nx, hp.flow.ny, cm_strerror(rc));
        return;
    }
    r->half = &g_half;
}

static int figures(const ct_io *io, const run_job *j, const ct_runner *r)
{
    static char sub[512];
    const ct_keyset *k = &j->k;
    ct_runplot_info info;
    (void)snprintf(sub, sizeof sub,
                   "%s; \u03b8=%.4g\u00b0, \u03c6_{s}=%.4g\u00b0, "
                   "\u03c6_{w}=%.4g\u00b0/%.4g\u00b0, \u03c6_{2}=%.4g\u00b0, "
                   "I_{0}=%.3g, L=%.3g, h_{out}=%.3g, p_{step}=%.3g, "
                   "\u03b4=%.3g, T_{c}=%.3g, mesh %dx%d, dt=%.3g",
                   j->use_trace ? "trace" : "stroke eq. (25c)",
                   k->phys.theta_deg, k->phys.phi_s_deg,
                   ct_keys_phi_w_base(k), ct_keys_phi_w_top(k),
                   k->phys.phi_2_deg, k->phys.I0, k->flow.L, k->flow.h_out,
                   k->flow.p_step, k->run.delta, k->run.T_c, j->prm.flow.nx,
                   j->prm.flow.ny, k->run.dt);
    info.L = k->flow.L;
    info.h_out = k->flow.h_out;
    info.avg_from = k->run.avg_from;
    info.avg_to = k->run.avg_to;
    info.zoom_span = 3.0 * (double)r->stroke_ticks * k->run.dt; /* 3 strokes */
    info.subtitle = sub;
    FILE *log = j->a.given[OPT_JSON] ? io->err : io->out;
    int rc = ct_runplot_all(io, r->ser, &info, j->a.value[OPT_SVG], log);
    if (rc == 0 && j->prm.feed.K > 0)
        rc = ct_runplot_grading(io, r->m, k->feed.gap_mm, j->a.value[OPT_SVG],
                                log);
    return rc;
}

static int open_outputs(const ct_io *io, run_job *j, ct_runner *r,
                        ct_run_series *ser)
{
    if (j->a.given[OPT_SVG]) {
        if (ct_make_dir(io, j->a.value[OPT_SVG]) != 0)
            return CT_EXIT_FAIL;
        ser->n = 0;
        r->ser = ser;
    }
    if (j->a.given[OPT_CSV]) {
        r->csv = ct_out_open(io, j->a.value[OPT_CSV]);
        if (!r->csv)
            return CT_EXIT_FAIL;
        hal_host_csv_header_grading(r->csv, j->prm.feed.K);
    }
    return 0;
}

static int finish(const ct_io *io, run_job *j, ct_runner *r)
{
    int rc = 0;
    if (r->csv && ct_out_close(io, r->csv, j->a.value[OPT_CSV], 0) != 0)
        rc = CT_EXIT_FAIL;
    r->csv = NULL;
    summary_lines(j, r);
    if (rc == 0 && r->ser)
        rc = figures(io, j, r);
    if (j->a.given[OPT_JSON])
        ct_run_json(io->out, r, NULL, 0.0);
    return rc;
}

static cm_rom_basis g_rom; /* the model of --rom */

/* The reduced model of --rom: attached after the init, or (--rom-init)
 * already the init's (docs/rom.md); then its options. */
static int attach_rom(const ct_io *io, const ct_args *a, const char *path,
                      cm_model *m)
{
    int rc = a->given[OPT_ROM_INIT] ? CM_OK : cm_model_set_rom(m, &g_rom);
    if (rc != CM_OK) {
        ct_errorf(io, "reduced model '%s' refused: %s", path,
                  cm_strerror(rc));
        return CT_EXIT_USAGE;
    }
    /* the loaded-model firmware has no full tick to fall back to */
    int it = m->rom.iters, br = m->rom.broyden;
    int fb = a->given[OPT_ROM_INIT] ? 0 : m->rom.fallback;
    int bad = 0;
    if (a->given[OPT_ROM_ITERS])
        bad |= ct_parse_int(a->value[OPT_ROM_ITERS], &it);
    if (a->given[OPT_ROM_FALLBACK])
        bad |= ct_parse_int(a->value[OPT_ROM_FALLBACK], &fb);
    if (a->given[OPT_ROM_BROYDEN])
        bad |= ct_parse_int(a->value[OPT_ROM_BROYDEN], &br);
    if (bad || cm_model_set_rom_options(m, it, fb) != CM_OK ||
        cm_model_set_rom_broyden(m, br) != CM_OK) {
        ct_errorf(io, "bad value for '--rom-iters', '--rom-fallback' or "
                      "'--rom-broyden' (1..%d, 0 or 1)",
                  CM_ROM_MAX_ITERS);
        return CT_EXIT_USAGE;
    }
    return 0;
}

/* rom=auto without --rom: the scene's model from the cache or trained now
 * (rom_auto.h); a training that fails leaves the full-order tick, noted. */
static int auto_rom(const ct_io *io, run_job *j, cm_model *m)
{
    const char *dir = j->a.given[OPT_ROM_CACHE] ? j->a.value[OPT_ROM_CACHE]
                                                : NULL;
    if (ct_rom_auto(io, &j->k, &j->prm, dir, &g_rom, &j->auto_rom) != 0) {
        ct_errorf(io, "note: no reduced model for this scene: the "
                      "full-order tick runs");
        j->rom = ROM_OFF;
        return 0;
    }
    return attach_rom(io, &j->a, j->auto_rom.path[0] != '\0'
                                     ? j->auto_rom.path
                                     : "(trained, not cached)",
                      m);
}

/* The tick that runs: the model of --rom, else the key rom's. */
static int choose_tick(const ct_io *io, run_job *j, cm_model *m)
{
    if (j->a.given[OPT_ROM])
        return attach_rom(io, &j->a, j->a.value[OPT_ROM], m);
    return j->rom == ROM_AUTO ? auto_rom(io, j, m) : 0;
}

static void tick_line(const run_job *j)
{
    const ct_rom_auto_info *ai = &j->auto_rom;
    if (j->a.given[OPT_ROM])
        (void)fprintf(j->lines, "tick: reduced, the model %s\n",
                      j->a.value[OPT_ROM]);
    else if (j->rom == ROM_OFF)
        (void)fprintf(j->lines, "tick: full order (rom=off)\n");
    else if (ai->from_cache)
        (void)fprintf(j->lines, "tick: reduced, the scene's model from the "
                                "cache %s\n",
                      ai->path);
    else
        (void)fprintf(j->lines,
                      "tick: reduced, the scene's model trained at %d x %d "
                      "in %.1f s (%d of %d training ticks within 1 %% of "
                      "the full tick)%s%s\n",
                      j->prm.flow.nx, j->prm.flow.ny, ai->seconds,
                      ai->calib_ok, ai->calib_ticks,
                      ai->cached ? ", cached as " : ", not cached",
                      ai->cached ? ai->path : "");
}

int ct_cmd_run(const ct_io *io, int argc, char **argv)
{
    static run_job j;
    static ct_runner r;
    static ct_run_series ser;
    int rc = 0;
    memset(&j, 0, sizeof j);
    ct_keys_bind_2d(&j.k, io, 1);
    (void)ct_params_add(&j.k.ps, &k_group_rom, &j.rom);
    rc = read_inputs(io, &j, argc, argv);
    if (rc != 0 || j.a.help) {
        if (j.a.help)
            help_text(io->out, &j.k.ps);
        return rc;
    }
    if (j.a.given[OPT_ROM]) {
        rc = ct_rom_read(io, j.a.value[OPT_ROM], &g_rom);
        if (rc != 0)
            return rc;
    }
    rc = ct_run_init_rom(&r, io, &j.prm, j.ph0,
                         j.a.given[OPT_ROM] && j.a.given[OPT_ROM_INIT]
                             ? &g_rom : NULL);
    if (rc <= CM_ERR_ROM_FORMAT && rc >= CM_ERR_ROM_ONLY) {
        ct_errorf(io, "reduced model '%s' refused: %s", j.a.value[OPT_ROM],
                  cm_strerror(rc));
        return CT_EXIT_USAGE;
    }
    if (rc == CM_ERR_NO_CONVERGENCE && j.a.given[OPT_ROM_INIT]) {
        ct_errorf(io, "reduced model '%s' has no state at p_h %.6g within "
                      "its hold bound: the first sample is outside what it "
                      "was trained for",
                  j.a.value[OPT_ROM], j.ph0);
        return CT_EXIT_FAIL;
    }
    if (rc != CM_OK)
        return ct_run_init_error(io, rc, &j.prm,
                                 j.use_trace ? "--trace" : "ph_low", j.ph0,
                                 (double)r.m->flow.ph_reached);
    if (j.use_trace && j.trace.extra)
        ct_errorf(io, "note: trace longer than t_end = %g: the first %d "
                      "samples are used",
                  j.k.run.t_end, j.nticks);
    rc = choose_tick(io, &j, r.m);
    if (rc != 0)
        return rc;
    r.t0_us = hal_time_us(); /* the ticks' clock leaves the training out */
    j.lines = j.a.given[OPT_JSON] ? io->err : io->out;
    r.lines = j.lines;
    r.gap_m = j.k.feed.gap_mm * 1e-3;
    r.stroke_ticks = ct_keys_stroke_ticks(&j.k.run);
    r.total = j.nticks;
    r.progress = 1;
    r.half = NULL;
    if (j.a.given[OPT_ESTIMATE])
        start_half(io, &j, &r);
    rc = open_outputs(io, &j, &r, &ser);
    if (rc != 0)
        return rc;
    header_lines(&j, &r);
    tick_line(&j);
    run_loop(&j, &r);
    return finish(io, &j, &r);
}
