/* cmd_refsteady.c - `crusher refsteady`: the steady solve of `crusher
 * steady` with the Taylor-Hood Q2/Q1 reference discretisation (tools/
 * ref_th.c, docs/reference.md), on a sequence of meshes. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "json.h"
#include "keys.h"
#include "ref_th.h"
#include "runner.h"

enum { OPT_JSON, OPT_MESH, OPT_GRADING, OPT_CLUSTER, OPT_WALL, OPT_CGRADE,
       OPT_CORNER, OPT_FREEV, OPT_SHIPPED, N_OPTS };

static const ct_opt k_opts[N_OPTS] = {
    {"--json", NULL,
     "one JSON line per mesh {mesh,Q_in,Q_out,mean_speed,"
     "outlet_mean_speed,p_min,p_min_x,p_min_y,p_min_far,p_mean,corner_dx,"
     "corner_dy,newton_iters,residual,status}; with --shipped a first "
     "line for the shipped start"},
    {"--mesh", "NXxNY,..",
     "Taylor-Hood meshes (elements), each started from the one before; "
     "default 60x12"},
    {"--grading", "G", "column grading to the gap h^-G (default: the "
                       "scene's grading)"},
    {"--cluster", "A", "column clustering 1 + A exp(-x/h_out) at a sloped "
                       "outlet (default 0, graded to the gap only; the "
                       "shipped mesh has CM_MESH_OUTLET_CLUSTER)"},
    {"--wall-grading", "W", "row clustering at the walls (default: the "
                            "scene's wall_grading)"},
    {"--corner-grading", "GAMMA",
     "columns and rows graded toward the outlet's top corner: column i at "
     "the cumulative density (i/nx)^GAMMA, row j at 1 - (1 - j/ny)^GAMMA "
     "(default 1: off)"},
    {"--corner", NULL,
     "after the last mesh, print u, v, p near the outlet's top corner"},
    {"--outlet-free-v", NULL,
     "a model variant, not the shipped problem: no v = 0 at the outlet "
     "(tau_xy = 0 there instead)"},
    {"--shipped", NULL,
     "first print the shipped start's Q_out, mean_speed, p_min and p_min_far "
     "(its nodes outside the sloped ends' corner discs, cm_singular_corner)"},
};

static cm_flow g_flow;
static ct_th g_th[2];

static void help_text(FILE *f, const ct_params *ps)
{
    (void)fputs(
        "usage: crusher refsteady [scene.ini] [--set key=value]... "
        "[--mesh NXxNY,..] [--json] [--corner]\n\n"
        "The steady solve of `crusher steady` with an independent\n"
        "discretisation: Taylor-Hood Q2/Q1 (biquadratic velocity, bilinear\n"
        "pressure) on mapped quadrilaterals, the same equations and boundary\n"
        "conditions (docs/reference.md).  The start is the shipped solver's\n"
        "solution on the scene's nx x ny, interpolated; each further mesh\n"
        "starts from the previous one.  Newton, at most 40 iterations.\n\n",
        f);
    ct_opts_help(k_opts, N_OPTS, f);
    (void)fputs("\nKeys: those of `crusher steady`:\n", f);
    ct_params_help(ps, f);
    (void)fputs("Exit status: 0 ok, 1 no start or a mesh did not converge, "
                "2 bad option or key.\n",
                f);
}

void ct_help_refsteady(FILE *f)
{
    static ct_keyset k;
    ct_io io = {f, stderr, "refsteady"};
    ct_keys_bind_2d(&k, &io, 0);
    help_text(f, &k.ps);
}

/* "60x12,120x24" -> nx[], ny[]; count or -1. */
static int parse_meshes(const char *s, int *nx, int *ny, int max)
{
    int n = 0;
    while (s != NULL && *s != '\0' && n < max) {
        char *end;
        long a = strtol(s, &end, 10);
        if (*end != 'x') {
            return -1;
        }
        long b = strtol(end + 1, &end, 10);
        if (a < 1 || b < 1 || a > CT_TH_MAX_NX || b > CT_TH_MAX_NY ||
            (*end != ',' && *end != '\0')) {
            return -1;
        }
        nx[n] = (int)a;
        ny[n] = (int)b;
        n++;
        s = *end == ',' ? end + 1 : end;
    }
    return (s != NULL && *s != '\0') ? -1 : n;
}

static int opt_double(const ct_io *io, const ct_args *a, int k, double lo,
                      double hi, double *v)
{
    if (!a->given[k]) {
        return 0;
    }
    char *end;
    double x = strtod(a->value[k], &end);
    if (*end != '\0' || !(x >= lo && x <= hi)) {
        ct_errorf(io, "bad value for '%s': %.40s", k_opts[k].name,
                  a->value[k]);
        return CT_EXIT_USAGE;
    }
    *v = x;
    return 0;
}

static void write_result(FILE *f, int json, const ct_th *t,
                         const ct_th_info *in)
{
    static const char *names[3] = {"converged", "max_iters", "failed"};
    const char *st = names[in->status < 0 || in->status > 2 ? 2 : in->status];
    char mesh[32];
    (void)snprintf(mesh, sizeof mesh, "%dx%d", t->p.nx, t->p.ny);
    if (!json) {
        (void)fprintf(f,
                      "refsteady TH %s (%d unknowns, kl %d): %s after %d "
                      "iterations, residual %.3g; Q_in %.8g  Q_out %.8g  "
                      "mean_speed %.6g  p_min %.6g  p_mean %.6g\n",
                      mesh, t->ndof, t->kl, st, in->iters, in->residual,
                      in->Q_in, in->Q_out, in->mean_speed, in->p_min,
                      in->p_mean);
        return;
    }
    ct_json j;
    ct_json_begin(&j, f);
    ct_json_str(&j, "mesh", mesh);
    ct_json_num(&j, "Q_in", in->Q_in);
    ct_json_num(&j, "Q_out", in->Q_out);
    ct_json_num(&j, "mean_speed", in->mean_speed);
    ct_json_num(&j, "outlet_mean_speed",
                in->Q_out / (double)t->p.prm.channel.h_out);
    ct_json_num(&j, "p_min", in->p_min);
    ct_json_num(&j, "p_min_x", in->p_min_x);
    ct_json_num(&j, "p_min_y", in->p_min_y);
    ct_json_num(&j, "p_min_far", in->p_min_far);
    ct_json_num(&j, "p_mean", in->p_mean);
    ct_json_num(&j, "corner_dx", in->corner_dx);
    ct_json_num(&j, "corner_dy", in->corner_dy);
    ct_json_int(&j, "newton_iters", in->iters);
    ct_json_num(&j, "residual", in->residual);
    ct_json_str(&j, "status", st);
    ct_json_end(&j);
}

/* u, v, p on the outlet (x = 0, y = h_out - r), along the top wall
 * (x = r) and inside on the diagonal (r/sqrt2 from the corner) for
 * r = h_out 2^-k. */
static void corner_probe(FILE *f, const ct_th *t)
{
    const double ho = (double)t->p.prm.channel.h_out;
    (void)fprintf(f, "corner: r, outlet (u v p) at (0, h_out - r), top "
                     "wall (u v p) at (r, h(r)), diagonal (u v p)\n");
    for (int k = 1; k <= 10; k++) {
        double r = ho * pow(2.0, -k), a[3], b[3], c[3];
        double d = r / sqrt(2.0);
        ct_th_eval(t, 0.0, ho - r, a);
        ct_th_eval(t, r, (double)cm_h(&t->p.prm.channel, (real_t)r), b);
        ct_th_eval(t, d, (double)cm_h(&t->p.prm.channel, (real_t)d) - d, c);
        (void)fprintf(f,
                      "corner %.4e  %.6e %.6e %.6e  %.6e %.6e %.6e  %.6e "
                      "%.6e %.6e\n",
                      r, a[0], a[1], a[2], b[0], b[1], b[2], c[0], c[1], c[2]);
    }
}

typedef struct {
    int n, nx[16], ny[16];
    double grading, cluster, wall, cgrade;
} mesh_opts;

static int read_opts(const ct_io *io, const ct_args *a,
                     const cm_flow_params *prm, mesh_opts *m)
{
    m->nx[0] = 60;
    m->ny[0] = 12;
    m->n = 1;
    m->grading = (double)prm->grading;
    m->wall = (double)prm->wall_grading;
    m->cluster = 0.0; /* independent of the shipped column law */
    m->cgrade = 1.0;
    if (a->given[OPT_MESH]) {
        m->n = parse_meshes(a->value[OPT_MESH], m->nx, m->ny, 16);
        if (m->n < 1) {
            ct_errorf(io, "bad value for '--mesh': %.60s (NXxNY,.. with "
                          "NX <= %d, NY <= %d)",
                      a->value[OPT_MESH], CT_TH_MAX_NX, CT_TH_MAX_NY);
            return CT_EXIT_USAGE;
        }
    }
    int rc = opt_double(io, a, OPT_GRADING, 0.0, 1.0, &m->grading);
    if (rc == 0)
        rc = opt_double(io, a, OPT_CLUSTER, 0.0, 1e4, &m->cluster);
    if (rc == 0)
        rc = opt_double(io, a, OPT_WALL, 0.0, 1.0, &m->wall);
    if (rc == 0)
        rc = opt_double(io, a, OPT_CGRADE, 1.0, 8.0, &m->cgrade);
    return rc;
}

/* The shipped start (cm_flow_init on the scene's mesh): its outputs and
 * the smallest nodal pressure away from the sloped ends' top corners. */
static void write_shipped(FILE *f, int json, const cm_flow_info *in)
{
    const double pfar = (double)in->p_min_far;
    char mesh[48];
    (void)snprintf(mesh, sizeof mesh, "shipped %dx%d", g_flow.mesh.nx,
                   g_flow.mesh.ny);
    if (!json) {
        (void)fprintf(f,
                      "refsteady start, %s: Q_out %.8g  mean_speed %.6g  "
                      "p_min %.6g  p_min_far %.6g\n",
                      mesh, (double)in->Q_out, (double)in->mean_speed,
                      (double)in->p_min, pfar);
        return;
    }
    ct_json j;
    ct_json_begin(&j, f);
    ct_json_str(&j, "mesh", mesh);
    ct_json_num(&j, "Q_out", (double)in->Q_out);
    ct_json_num(&j, "mean_speed", (double)in->mean_speed);
    ct_json_num(&j, "p_min", (double)in->p_min);
    ct_json_num(&j, "p_min_far", pfar);
    ct_json_str(&j, "status", ct_flow_status_name(in->status));
    ct_json_end(&j);
}

static int run_meshes(const ct_io *io, const ct_args *a, const ct_keyset *k,
                      const cm_flow_params *prm, const mesh_opts *m)
{
    ct_th_params tp;
    memset(&tp, 0, sizeof tp);
    tp.prm = *prm;
    tp.ph = k->phys.ph;
    tp.lambda = ct_keys_lambda(k);
    tp.grading = m->grading;
    tp.cluster = m->cluster;
    tp.wall_grading = m->wall;
    tp.corner_grading = m->cgrade;
    tp.outlet_free_v = a->given[OPT_FREEV];
    int cur = 0, fail = 0;
    for (int s = 0; s < m->n; s++) {
        ct_th_info info;
        tp.nx = m->nx[s];
        tp.ny = m->ny[s];
        if (ct_th_setup(&g_th[cur], &tp) != 0) {
            ct_errorf(io, "mesh %dx%d: above the reference capacity",
                      tp.nx, tp.ny);
            return CT_EXIT_USAGE;
        }
        if (s == 0) {
            ct_th_guess_flow(&g_th[cur], &g_flow);
        } else {
            ct_th_guess_th(&g_th[cur], &g_th[1 - cur]);
        }
        int rc = ct_th_solve(&g_th[cur], 40, 1e-10, &info);
        write_result(io->out, a->given[OPT_JSON], &g_th[cur], &info);
        (void)fflush(io->out);
        fail |= rc == 2;
        cur = 1 - cur;
    }
    if (a->given[OPT_CORNER]) {
        corner_probe(io->out, &g_th[1 - cur]);
    }
    return fail ? CT_EXIT_FAIL : CT_EXIT_OK;
}

int ct_cmd_refsteady(const ct_io *io, int argc, char **argv)
{
    static ct_keyset k;
    static ct_args a;
    cm_flow_params prm;
    cm_flow_info info;
    mesh_opts m;
    ct_keys_bind_2d(&k, io, 0);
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
    if (rc != 0)
        return rc;
    ct_keys_note_ignored(&k);
    ct_keys_fill_flow(&k, &prm);
    rc = read_opts(io, &a, &prm, &m);
    if (rc != 0)
        return rc;
    rc = ct_steady_init(io, &k, &prm, &g_flow, &info);
    if (rc != 0)
        return rc;
    if (a.given[OPT_SHIPPED])
        write_shipped(io->out, a.given[OPT_JSON], &info);
    return run_meshes(io, &a, &k, &prm, &m);
}
