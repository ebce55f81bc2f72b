/*
 * cmd_bench.c - `crusher bench [tick|flow2d|oned] [options]`: benchmarks,
 * not tests.  Results go to docs/performance.md and docs/flow2d.md.
 *
 *   tick    per-tick cost of the soft sensor on the reference scene at the
 *           firmware default mesh: median, 95th percentile and worst over
 *           the timed ticks, for full ticks and for skipped ticks (same
 *           sample, no crushing); --ticks N (default 400), --warmup N.
 *   oned    the 1D solvers: median time per solve over repeats.
 *   flow2d  the 2D error-against-cost table (tools/bench_flow2d.c).
 * Without a sub-command, tick and oned run (flow2d takes minutes).
 */
#include "bench_flow2d.h"
#include "bench_frontier.h"
#include "cli.h"
#include "hal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define BENCH_MAX_TICKS 20000

static cm_model bench_model;
static double tick_us[BENCH_MAX_TICKS];

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Median, 95th percentile and maximum of v[0..n-1] (sorts v). */
static void stats(double *v, int n, double *med, double *p95, double *mx)
{
    qsort(v, (size_t)n, sizeof v[0], cmp_double);
    *med = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
    *p95 = v[(int)(0.95 * (n - 1))];
    *mx = v[n - 1];
}

static int parse_count(const ct_io *io, const char *opt, const char *val,
                       int lo, int hi, int *out)
{
    int v = 0;
    if (ct_parse_int(val, &v) != 0 || v < lo || v > hi) {
        ct_errorf(io, "bad value for '%s' (integer in [%d, %d])", opt,
                  lo, hi);
        return 0;
    }
    *out = v;
    return 1;
}

/* Time n ticks of stroke samples (or a constant sample if ph_const >= 0). */
static int time_ticks(int n, double ph_const, double *us)
{
    cm_outputs o;
    for (int k = 0; k < n; k++) {
        double t = (double)(bench_model.out.t + bench_model.prm.dt);
        real_t ph = ph_const >= 0.0
                        ? (real_t)ph_const
                        : cm_stroke_ph((real_t)0.7, (real_t)1.2, (real_t)1.0,
                                       (real_t)t);
        uint64_t t0 = hal_time_us();
        if (cm_model_step(&bench_model, ph, &o) != CM_OK) {
            return 0;
        }
        us[k] = (double)(hal_time_us() - t0);
    }
    return 1;
}

static void print_row(const ct_io *io, const char *what, double *v, int n)
{
    double med, p95, mx;
    stats(v, n, &med, &p95, &mx);
    (void)fprintf(io->out, "| %s | %d | %.0f | %.0f | %.0f |\n", what, n, med,
                  p95, mx);
}

static int bench_tick(const ct_io *io, int ticks, int warmup)
{
    cm_model_params prm;
    cm_model_default_params(&prm);
    if (cm_model_init(&bench_model, &prm, (real_t)0.7) != CM_OK ||
        !time_ticks(warmup, -1.0, tick_us) ||
        !time_ticks(ticks, -1.0, tick_us)) {
        ct_errorf(io, "the reference model failed");
        return CT_EXIT_FAIL;
    }
    (void)fprintf(io->out,
                  "### Soft-sensor tick, reference scene, %dx%d mesh, "
                  "newton_iters = %d (%s)\n\n",
                  prm.flow.nx, prm.flow.ny, prm.flow.newton_iters,
                  sizeof(real_t) == sizeof(float) ? "float" : "double");
    (void)fprintf(io->out, "| tick kind | ticks | median [us] | p95 [us] | "
                           "worst [us] |\n|---|---|---|---|---|\n");
    print_row(io, "full (flow + lambda + outputs)", tick_us, ticks);
    prm.crush.delta = 0; /* no crushing: lambda skipped */
    if (cm_model_init(&bench_model, &prm, (real_t)0.9) != CM_OK ||
        !time_ticks(ticks, 0.9, tick_us)) {
        ct_errorf(io, "the no-crushing model failed");
        return CT_EXIT_FAIL;
    }
    print_row(io, "skipped (same sample, delta = 0)", tick_us, ticks);
    (void)fprintf(io->out, "\nsizeof(cm_model) = %zu bytes at capacity "
                           "%dx%d\n\n",
                  sizeof(cm_model), CM_MAX_NX, CM_MAX_NY);
    return 0;
}

static cm_1d_work oned_work;
static cm_1d_result oned_res;

static int bench_oned(const ct_io *io)
{
    static const double eps[3] = {0.0, 1e-2, 1e-4};
    double v[21];
    (void)fprintf(io->out, "### 1D solvers, figure 9 parameters, p_h = 0.25, "
                           "n = 201 (21 repeats)\n\n| solver | median [us] | "
                           "iterations |\n|---|---|---|\n");
    for (int e = 0; e < 3; e++) {
        cm_1d_params p;
        memset(&p, 0, sizeof p);
        const double deg = 3.14159265358979323846 / 180.0;
        p.theta = (real_t)(55.0 * deg);
        p.rheo.zeta_s = (real_t)tan(14.0 * deg);
        p.rheo.zeta_2 = (real_t)tan(75.0 * deg);
        p.rheo.I0 = (real_t)0.279;
        p.rheo.kappa = (real_t)0.7;
        p.rheo.eps = (real_t)eps[e];
        p.slip.zeta_w = (real_t)tan(60.0 * deg);
        p.slip.u_omega = (real_t)1e-3;
        p.slip.tau_omega = (real_t)1e-6;
        p.ph = (real_t)0.25;
        p.lambda = (real_t)0.1;
        p.n = 201;
        for (int r = 0; r < 21; r++) {
            uint64_t t0 = hal_time_us();
            (void)cm_1d_solve(&p, &oned_work, &oned_res);
            v[r] = (double)(hal_time_us() - t0);
        }
        double med, p95, mx;
        stats(v, 21, &med, &p95, &mx);
        (void)fprintf(io->out, "| %s eps = %g | %.0f | %d |\n",
                      e ? "regularised" : "unregularised", eps[e], med,
                      oned_res.iters);
    }
    (void)fputc('\n', io->out);
    return 0;
}

void ct_help_bench(FILE *f)
{
    (void)fputs(
        "usage: crusher bench [tick|oned|flow2d|frontier] [options]\n"
        "  Benchmarks (not tests); markdown tables on stdout.\n"
        "  tick   [--ticks N] [--warmup N]  per-tick cost of the soft sensor\n"
        "  oned                             1D solver timings\n"
        "  flow2d [--meshes AxB,...] [--ph a,b,c] [--repeats N] ...\n"
        "         error against cost of the 2D solver (docs/flow2d.md)\n"
        "  frontier RUNS.csv COUNTS.csv [--svg F]\n"
        "         the tick's time-dependent error-cost frontier\n"
        "         (tools/frontier.sh makes the files; docs/performance.md)\n"
        "  no sub-command: tick and oned.\n",
        f);
}

static int bench_tick_args(const ct_io *io, int argc, char **argv)
{
    int ticks = 400, warmup = 100;
    for (int i = 0; i < argc; i += 2) {
        int *dst = strcmp(argv[i], "--ticks") == 0    ? &ticks
                   : strcmp(argv[i], "--warmup") == 0 ? &warmup
                                                      : NULL;
        if (dst == NULL || i + 1 >= argc) {
            ct_errorf(io, "tick: unknown option '%.40s'", argv[i]);
            return CT_EXIT_USAGE;
        }
        if (!parse_count(io, argv[i], argv[i + 1], 1, BENCH_MAX_TICKS, dst)) {
            return CT_EXIT_USAGE;
        }
    }
    return bench_tick(io, ticks, warmup);
}

int ct_cmd_bench(const ct_io *io, int argc, char **argv)
{
    if (argc > 0 && (strcmp(argv[0], "--help") == 0 || strcmp(argv[0], "-h") == 0)) {
        ct_help_bench(io->out);
        return 0;
    }
    if (argc > 0 && strcmp(argv[0], "flow2d") == 0) {
        return ct_bench_flow2d(argc - 1, argv + 1);
    }
    if (argc > 0 && strcmp(argv[0], "frontier") == 0) {
        return ct_bench_frontier(io, argc - 1, argv + 1);
    }
    if (argc > 0 && strcmp(argv[0], "oned") == 0) {
        return bench_oned(io);
    }
    if (argc > 0 && strcmp(argv[0], "tick") == 0) {
        return bench_tick_args(io, argc - 1, argv + 1);
    }
    if (argc > 0) {
        ct_errorf(io, "unknown sub-command '%.40s' (see --help)", argv[0]);
        return CT_EXIT_USAGE;
    }
    int rc = bench_tick(io, 400, 100);
    return rc ? rc : bench_oned(io);
}
