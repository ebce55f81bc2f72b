/* cmd_profile1d.c - `crusher profile1d`: one 1D channel profile. */
#include <string.h>

#include "cli.h"
#include "keys.h"
#include "oned_io.h"
#include "svg.h"

enum { OPT_CSV, OPT_SVG, OPT_JSON, N_OPTS };

static const ct_opt k_opts[N_OPTS] = {
    {"--csv", "FILE", "write columns y,u,tau,p,dudy (with a header)"},
    {"--svg", "FILE", "draw u(y) as SVG"},
    {"--json", NULL,
     "print one JSON line {y0,y1,y2,uh,umin,tau_h,status} instead of the "
     "summary"},
};

typedef struct {
    ct_params ps;
    ct_phys_keys phys;
    ct_oned_keys oned;
} prof_keys;

static void bind_keys(prof_keys *k, const ct_io *io)
{
    ct_params_init(&k->ps, io);
    (void)ct_params_add(&k->ps, &ct_group_phys, &k->phys);
    (void)ct_params_add(&k->ps, &ct_group_oned, &k->oned);
}

static void help_text(FILE *f, const ct_params *ps)
{
    (void)fputs(
        "usage: crusher profile1d [--set key=value]... [--csv FILE] "
        "[--svg FILE] [--json]\n\n"
        "Steady unidirectional flow down a parallel-sided channel y in [0,1]\n"
        "inclined at theta (paper section 2): no slip at the base, the slip\n"
        "law under applied pressure ph at the top (or a free surface).\n"
        "Velocities are signed: flow is toward -x, so u <= 0.\n\n",
        f);
    ct_opts_help(k_opts, N_OPTS, f);
    (void)fputs("\nKeys (angles in degrees; friction coefficients are "
                "zeta = tan(phi)):\n",
                f);
    ct_params_help(ps, f);
    (void)fputs(
        "\nDefaults: the paper's figure 9 (theta 55, phi_s 14, phi_w 60,\n"
        "phi_2 75 deg) with lambda 0.1, kappa 0.7 and I0 0.279 from\n"
        "docs/model.md (the paper does not state them); ph 0.25, u_omega 1e-3,\n"
        "tau_omega 1e-6 (the figure-6 pair with tau_omega/u_omega = 1e-3),\n"
        "eps 0 (unregularised closed-form solver), n 201.\n"
        "top=free is a free surface: ph is forced to 0, and setting ph to a\n"
        "non-zero value together with top=free is an error.\n"
        "Exit status: 0 ok, 1 solver or I/O failure, 2 bad option, key or\n"
        "value (nothing is written then).\n",
        f);
}

void ct_help_profile1d(FILE *f)
{
    static prof_keys k;
    ct_io io = {f, stderr, "profile1d"};
    bind_keys(&k, &io);
    help_text(f, &k.ps);
}

/* ---- outputs ---------------------------------------------------------- */
static void summary(FILE *f, const ct_phys_keys *k, const cm_1d_params *prm,
                    const cm_1d_result *r)
{
    (void)fprintf(f,
                  "profile1d: theta %.4g deg, phi_s %.4g, phi_w %.4g, phi_2 "
                  "%.4g deg, top %s, ph %.6g, eps %.4g%s, n %d\n",
                  k->theta_deg, k->phi_s_deg, k->phi_w_deg, k->phi_2_deg,
                  prm->top == CM_TOP_FREE ? "free" : "slip", (double)prm->ph,
                  k->eps, k->eps == 0.0 ? " (unregularised)" : "", prm->n);
    (void)fprintf(f, "status %s after %d iterations (residual %.3g, %s)\n",
                  ct_1d_status_name(r->status), r->iters,
                  (double)r->residual,
                  r->converged ? "converged" : "NOT converged");
    (void)fprintf(f, "y0 = %.10g, plug [y1, y2] = [%.10g, %.10g]\n",
                  (double)r->y0, (double)r->y1, (double)r->y2);
    (void)fprintf(f, "u_h = u(1) = %.10g, u_min = %.10g, tau_h = %.10g\n",
                  (double)r->uh, ct_1d_umin(r), (double)r->tau_h);
}

static int write_csv(const ct_io *io, const char *path,
                     const cm_1d_params *prm, const cm_1d_result *r)
{
    FILE *f = ct_out_open(io, path);
    if (!f)
        return CT_EXIT_FAIL;
    ct_1d_write_csv(f, prm, r);
    return ct_out_close(io, f, path, 0) == 0 ? 0 : CT_EXIT_FAIL;
}

static int write_svg(const ct_io *io, const char *path,
                     const ct_phys_keys *k, const cm_1d_params *prm,
                     const cm_1d_result *r)
{
    static double y[CM_1D_MAX_N], u[CM_1D_MAX_N];
    static char sub[200];
    ct_plot p;
    ct_1d_to_double(r->y, r->n, y);
    ct_1d_to_double(r->u, r->n, u);
    (void)snprintf(sub, sizeof sub,
                   "\u03b8=%.4g\u00b0, \u03c6_{s}=%.4g\u00b0, "
                   "\u03c6_{w}=%.4g\u00b0, \u03c6_{2}=%.4g\u00b0, top %s, "
                   "p_{h}=%.4g, \u03b5=%.3g, status %s",
                   k->theta_deg, k->phi_s_deg, k->phi_w_deg, k->phi_2_deg,
                   prm->top == CM_TOP_FREE ? "free" : "slip", (double)prm->ph,
                   k->eps, ct_1d_status_name(r->status));
    ct_plot_init(&p);
    p.title = "1D velocity profile u(y)";
    p.subtitle = sub;
    p.xlabel = "u (flow toward \u2212x: u \u2264 0)";
    p.ylabel = "y (0 = base, 1 = top)";
    p.legend = CT_LEGEND_NONE;
    (void)ct_plot_add(&p, u, y, r->n, "u(y)");
    return ct_plot_write(&p, path, 640.0, 480.0, io);
}

static int write_outputs(const ct_io *io, const ct_args *a,
                         const ct_phys_keys *k, const cm_1d_params *prm,
                         const cm_1d_result *r)
{
    if (a->given[OPT_CSV] && write_csv(io, a->value[OPT_CSV], prm, r) != 0)
        return CT_EXIT_FAIL;
    if (a->given[OPT_SVG] &&
        write_svg(io, a->value[OPT_SVG], k, prm, r) != 0)
        return CT_EXIT_FAIL;
    if (a->given[OPT_JSON])
        ct_1d_write_json(io->out, r);
    else
        summary(io->out, k, prm, r);
    return CT_EXIT_OK;
}

/* ---- command ----------------------------------------------------------- */
/* Everything that can be wrong with the input is found here, before any
 * solve or file. */
static int read_params(prof_keys *k, const ct_args *a,
                       cm_1d_params *prm)
{
    int rc = ct_args_apply(&k->ps, a, NULL);
    if (rc == 0)
        rc = ct_keys_check_oned(&k->ps, &k->phys, &k->oned);
    if (rc != 0)
        return rc;
    ct_keys_fill_1d(&k->phys, &k->oned, prm);
    return ct_keys_check_1d(&k->ps, prm);
}

int ct_cmd_profile1d(const ct_io *io, int argc, char **argv)
{
    static prof_keys k;
    static cm_1d_work work;
    static cm_1d_result res;
    static ct_args a;
    cm_1d_params prm;
    int rc = 0;
    bind_keys(&k, io);
    rc = ct_args_parse(io, k_opts, N_OPTS, 0, argc, argv, &a);
    if (rc != 0)
        return rc;
    if (a.help) {
        help_text(io->out, &k.ps);
        return CT_EXIT_OK;
    }
    rc = read_params(&k, &a, &prm);
    if (rc != 0)
        return rc;
    memset(&res, 0, sizeof res);
    if (cm_1d_solve(&prm, &work, &res) != CM_OK) {
        ct_errorf(io, "1D solver failed");
        return CT_EXIT_FAIL;
    }
    return write_outputs(io, &a, &k.phys, &prm, &res);
}
