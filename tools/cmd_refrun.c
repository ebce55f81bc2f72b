/* cmd_refrun.c - `crusher refrun`: the time-dependent scene of `crusher
 * run` with the Taylor-Hood Q2/Q1 flow (tools/ref_th.c) in place of the
 * shipped one: the converged reference of issue 21 item 4
 * (docs/reference.md "The time-dependent reference").
 *
 * A tick at the sample p_h(t) (eq. 25c): the TH flow with the current
 * size field (eq. 16 with lambda(x, y)), then the size field's
 * semi-Lagrangian step of eq. (26) (cm_size_step, the shipped scheme)
 * with the TH velocity and pressure at the nodes of a size grid finer
 * than the shipped one, then the outputs.  --substeps K runs K such steps
 * of dt/K per sample (the stroke evaluated at the sub-sample times), so
 * that the reference is converged in time as well as in space. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "host/hal_host.h"
#include "json.h"
#include "keys.h"
#include "ref_th.h"
#include "runner.h"

enum { OPT_JSON, OPT_MESH, OPT_LGRID, OPT_SUB, N_OPTS };

static const ct_opt k_opts[N_OPTS] = {
    {"--json", NULL,
     "one JSON line {mesh,lambda_grid,substeps,ticks,M2_Q_out,"
     "M2_mean_speed,M2_lambda_out_flux,failed_ticks,tension_ticks,"
     "newton_max,seconds,status}"},
    {"--mesh", "NXxNY", "Taylor-Hood elements (default 60x12)"},
    {"--lambda-grid", "NXxNY",
     "the size field's grid (default twice the Taylor-Hood elements, at "
     "most the host capacity)"},
    {"--substeps", "K", "size steps of dt/K per sample (default 2)"},
};

#define LAM_MAX ((CM_MAX_NX + 1) * (CM_MAX_NY + 1))
#define TH_ITERS 40    /* Newton steps per solve, as refsteady        */
#define TH_TOL 1e-10   /* relative step that ends a solve             */

typedef struct {
    int nx, ny, lnx, lny, sub;
} refrun_opts;

typedef struct {
    double sum[3];     /* Q_out, M(|u|), flux-weighted lambda_out      */
    int n;             /* samples in the M_2 window                    */
    int ticks, failed, tension, newton_max;
} refrun_acc;

static cm_model g_model; /* the shipped init: the start and the params */
static ct_th g_th[2];
static cm_size_grid g_lg;
static real_t g_lam[2][LAM_MAX];
static real_t g_uvp[3 * LAM_MAX];

static void help_text(FILE *f, const ct_params *ps)
{
    (void)fputs(
        "usage: crusher refrun [scene.ini] [--set key=value]... "
        "[--mesh NXxNY] [--lambda-grid NXxNY] [--substeps K] [--json]\n\n"
        "The time-dependent scene of `crusher run` with the Taylor-Hood\n"
        "Q2/Q1 flow of `crusher refsteady` (docs/reference.md): each sample\n"
        "solves the TH flow with the current size field, then transports\n"
        "the size field (eq. 26, the shipped semi-Lagrangian scheme) with\n"
        "the TH velocity on a finer grid, K sub-steps of dt/K per sample.\n"
        "The start is the shipped init's flow (its Courant check lifted).\n"
        "Prints the M_2 means of Q_out, M(|u|) and the flux-weighted\n"
        "lambda_out over the scene's window.  Host only; slow.\n\n",
        f);
    ct_opts_help(k_opts, N_OPTS, f);
    (void)fputs("\nKeys: those of `crusher run`:\n", f);
    ct_params_help(ps, f);
    (void)fputs("Exit status: 0 ok, 1 no start or a solve failed, 2 bad "
                "option or key.\n",
                f);
}

void ct_help_refrun(FILE *f)
{
    static ct_keyset k;
    ct_io io = {f, stderr, "refrun"};
    ct_keys_bind_2d(&k, &io, 1);
    help_text(f, &k.ps);
}

static int read_opts(const ct_io *io, const ct_args *a, refrun_opts *o)
{
    o->nx = 60;
    o->ny = 12;
    o->sub = 2;
    if (a->given[OPT_MESH] &&
        ct_parse_mesh(a->value[OPT_MESH], CT_TH_MAX_NX, CT_TH_MAX_NY, &o->nx,
                   &o->ny) != 0) {
        ct_errorf(io, "bad value for '--mesh': NXxNY up to %dx%d",
                  CT_TH_MAX_NX, CT_TH_MAX_NY);
        return CT_EXIT_USAGE;
    }
    o->lnx = 2 * o->nx < CM_MAX_NX ? 2 * o->nx : CM_MAX_NX;
    o->lny = 2 * o->ny < CM_MAX_NY ? 2 * o->ny : CM_MAX_NY;
    if (a->given[OPT_LGRID] &&
        ct_parse_mesh(a->value[OPT_LGRID], CM_MAX_NX, CM_MAX_NY, &o->lnx,
                   &o->lny) != 0) {
        ct_errorf(io, "bad value for '--lambda-grid': NXxNY up to %dx%d",
                  CM_MAX_NX, CM_MAX_NY);
        return CT_EXIT_USAGE;
    }
    if (a->given[OPT_SUB] && (ct_parse_int(a->value[OPT_SUB], &o->sub) != 0 ||
                              o->sub < 1 || o->sub > 64)) {
        ct_errorf(io, "bad value for '--substeps': 1..64");
        return CT_EXIT_USAGE;
    }
    return 0;
}

/* The size grid's nodal field from the shipped model's (its start). */
static void lambda_start(const cm_model *m, real_t *lam)
{
    for (int i = 0; i <= g_lg.nx; i++) {
        for (int j = 0; j <= g_lg.ny; j++) {
            real_t x, y;
            cm_size_node_xy(&g_lg, i, j, &x, &y);
            lam[CM_FLOW_NODE(g_lg.ny, i, j)] =
                cm_size_eval(&m->grid, m->flow.lambda, x, y);
        }
    }
}

/* TH u, v, p at the size grid's nodes (the uvp layout of cm_size_step). */
static void th_to_grid(const ct_th *t)
{
    for (int i = 0; i <= g_lg.nx; i++) {
        for (int j = 0; j <= g_lg.ny; j++) {
            real_t x, y;
            double v[3];
            cm_size_node_xy(&g_lg, i, j, &x, &y);
            ct_th_eval(t, (double)x, (double)y, v);
            const int k = CM_FLOW_NODE(g_lg.ny, i, j);
            for (int c = 0; c < 3; c++)
                g_uvp[3 * k + c] = (real_t)v[c];
        }
    }
}

/* int lambda u+ dy / int u+ dy over the outlet x = 0 (u+ = max(-u, 0),
 * the outflow, as the shipped output; the reference's Gauss rule on each
 * interval of the size grid's outlet column). */
static double lambda_flux(const ct_th *t, const real_t *lam)
{
    double num = 0.0, den = 0.0;
    const double ho = (double)g_lg.chan.h_out;
    for (int j = 0; j < g_lg.ny; j++) {
        const double y0 = (double)g_lg.eta[j] * ho;
        const double y1 = (double)g_lg.eta[j + 1] * ho;
        for (int g = 0; g < CT_TH_NG; g++) {
            const double y = 0.5 * (y0 + y1) + 0.5 * (y1 - y0) * ct_th_gx[g];
            double v[3];
            ct_th_eval(t, 0.0, y, v);
            const double up = v[0] < 0.0 ? -v[0] : 0.0;
            const double w = 0.5 * (y1 - y0) * ct_th_gw[g];
            num += w * up * (double)cm_size_eval(&g_lg, lam, CM_R(0.0),
                                                  (real_t)y);
            den += w * up;
        }
    }
    return den > 0.0 ? num / den : 0.0;
}

/* The TH start from the shipped init's flow: on half the mesh first when
 * the mesh allows, then on the mesh; *cur names the solved one. */
static int th_start(const ct_th_params *tp, const refrun_opts *o, int *cur)
{
    ct_th_params p = *tp;
    ct_th_info info;
    const int two = o->nx >= 8 && o->ny >= 4;
    *cur = 0;
    if (two) {
        p.nx = o->nx / 2;
        p.ny = o->ny / 2;
        if (ct_th_setup(&g_th[0], &p) != 0)
            return 2;
        ct_th_guess_flow(&g_th[0], &g_model.flow);
        if (ct_th_solve(&g_th[0], TH_ITERS, TH_TOL, &info) == 2)
            return 2;
        *cur = 1;
    }
    p.nx = o->nx;
    p.ny = o->ny;
    if (ct_th_setup(&g_th[*cur], &p) != 0)
        return 2;
    if (two)
        ct_th_guess_th(&g_th[1], &g_th[0]);
    else
        ct_th_guess_flow(&g_th[0], &g_model.flow);
    return ct_th_solve(&g_th[*cur], TH_ITERS, TH_TOL, &info);
}

/* One sample: K sub-steps of TH flow then size step; the outputs after
 * the last. */
static void tick(ct_th *t, const cm_model_params *prm, const ct_stroke_gen *g,
                 const refrun_opts *o, int k, int *cur, refrun_acc *acc)
{
    const double dt = (double)prm->dt, h = dt / (double)o->sub;
    ct_th_info info;
    memset(&info, 0, sizeof info);
    int failed = 0;
    for (int s = 1; s <= o->sub; s++) {
        const double ts = (double)(k - 1) * dt + (double)s * h;
        t->p.ph = ct_stroke_at(g, ts);
        t->p.lam = g_lam[*cur];
        int rc = ct_th_solve(t, TH_ITERS, TH_TOL, &info);
        failed |= rc == 2;
        acc->newton_max = info.iters > acc->newton_max ? info.iters
                                                       : acc->newton_max;
        th_to_grid(t);
        (void)cm_size_step(&g_lg, &prm->crush, g_uvp, (real_t)h,
                           g_lam[*cur], g_lam[1 - *cur]);
        *cur = 1 - *cur;
    }
    const double flux = lambda_flux(t, g_lam[*cur]);
    acc->failed += failed;
    acc->ticks++;
    acc->tension += info.p_min_far < (double)CM_P_FLOOR;
    const double tk = (double)k * dt, eps_t = 1e-3 * dt;
    if (tk >= (double)prm->avg_from - eps_t &&
        tk <= (double)prm->avg_to + eps_t) {
        acc->sum[0] += info.Q_out;
        acc->sum[1] += info.mean_speed;
        acc->sum[2] += flux;
        acc->n++;
    }
}

static void report(FILE *f, int json, const refrun_opts *o,
                   const refrun_acc *acc, double sec)
{
    const double n = acc->n > 0 ? (double)acc->n : 1.0;
    char mesh[32], lg[32];
    (void)snprintf(mesh, sizeof mesh, "%dx%d", o->nx, o->ny);
    (void)snprintf(lg, sizeof lg, "%dx%d", o->lnx, o->lny);
    const char *st = acc->failed > 0 ? "failed" : "ok";
    if (!json) {
        (void)fprintf(f,
                      "refrun: TH %s, size grid %s, %d substeps: %d ticks, "
                      "M2 Q_out %.8g  M2 M|u| %.8g  M2 lambda_flux %.8g; "
                      "%d failed, %d in tension (%.1f s)\n",
                      mesh, lg, o->sub, acc->ticks, acc->sum[0] / n,
                      acc->sum[1] / n, acc->sum[2] / n, acc->failed,
                      acc->tension, sec);
        return;
    }
    ct_json j;
    ct_json_begin(&j, f);
    ct_json_str(&j, "mesh", mesh);
    ct_json_str(&j, "lambda_grid", lg);
    ct_json_int(&j, "substeps", o->sub);
    ct_json_int(&j, "ticks", acc->ticks);
    ct_json_num(&j, "M2_Q_out", acc->sum[0] / n);
    ct_json_num(&j, "M2_mean_speed", acc->sum[1] / n);
    ct_json_num(&j, "M2_lambda_out_flux", acc->sum[2] / n);
    ct_json_int(&j, "failed_ticks", acc->failed);
    ct_json_int(&j, "tension_ticks", acc->tension);
    ct_json_int(&j, "newton_max", acc->newton_max);
    ct_json_num(&j, "seconds", sec);
    ct_json_str(&j, "status", st);
    ct_json_end(&j);
}

static int run_reference(const ct_io *io, const ct_args *a,
                         const ct_keyset *k, const cm_model_params *prm,
                         const refrun_opts *o)
{
    ct_th_params tp;
    memset(&tp, 0, sizeof tp);
    tp.prm = prm->flow;
    tp.ph = (double)g_model.out.ph;
    tp.lambda = (double)prm->flow.channel.h_out;
    tp.grading = (double)prm->flow.grading;
    /* columns graded to the gap only: with the outlet clustering of the
     * shipped mesh a 60 x 12 TH mesh has p < 0 next to a pinned corner
     * and more than one converged solution (docs/reference.md) */
    tp.cluster = 0.0;
    tp.wall_grading = (double)prm->flow.wall_grading;
    tp.corner_grading = 1.0;
    tp.lam_grid = &g_lg;
    tp.lam = g_lam[0];
    const uint64_t t0 = hal_time_us();
    int cur = 0, lc = 0;
    if (th_start(&tp, o, &cur) == 2) {
        ct_errorf(io, "the Taylor-Hood start did not converge");
        return CT_EXIT_FAIL;
    }
    const ct_stroke_gen g = {k->run.ph_low, k->run.ph_high, k->run.R, 0.0};
    refrun_acc acc;
    memset(&acc, 0, sizeof acc);
    const int n = ct_keys_ticks(&k->run);
    for (int i = 1; i <= n; i++)
        tick(&g_th[cur], prm, &g, o, i, &lc, &acc);
    report(io->out, a->given[OPT_JSON], o, &acc,
           (double)(hal_time_us() - t0) * 1e-6);
    return acc.failed > 0 ? CT_EXIT_FAIL : CT_EXIT_OK;
}

int ct_cmd_refrun(const ct_io *io, int argc, char **argv)
{
    static ct_keyset k;
    static ct_args a;
    cm_model_params prm;
    refrun_opts o;
    ct_keys_bind_2d(&k, io, 1);
    int rc = ct_args_parse(io, k_opts, N_OPTS, 1, argc, argv, &a);
    if (rc != 0)
        return rc;
    if (a.help) {
        help_text(io->out, &k.ps);
        return CT_EXIT_OK;
    }
    rc = ct_args_apply(&k.ps, &a, a.npos > 0 ? a.pos[0] : NULL);
    if (rc == 0)
        rc = ct_keys_check_2d(&k);
    if (rc == 0)
        rc = read_opts(io, &a, &o);
    if (rc != 0)
        return rc;
    ct_keys_note_ignored(&k);
    ct_keys_fill_model(&k, &prm);
    prm.cfl_max = CM_R(1e3); /* its largest: the reference sub-steps */
    const double ph0 = (double)cm_stroke_ph((real_t)k.run.ph_low,
                                            (real_t)k.run.ph_high,
                                            (real_t)k.run.R, CM_R(0.0));
    rc = cm_model_init(&g_model, &prm, (real_t)ph0);
    if (rc != CM_OK)
        return ct_run_init_error(io, rc, &prm, "ph_low", ph0,
                                 (double)g_model.flow.ph_reached);
    if (cm_size_grid_init(&g_lg, o.lnx, o.lny, &prm.flow.channel,
                          prm.flow.grading, prm.flow.wall_grading) != CM_OK) {
        ct_errorf(io, "bad value for '--lambda-grid'");
        return CT_EXIT_USAGE;
    }
    lambda_start(&g_model, g_lam[0]);
    return run_reference(io, &a, &k, &prm, &o);
}
