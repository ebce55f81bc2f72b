/* cmd_steady.c - `crusher steady`: one quasi-steady 2D channel solve. */
#include <math.h>
#include <string.h>

#include "cli.h"
#include "extrap.h"
#include "field_svg.h"
#include "json.h"
#include "keys.h"
#include "runner.h"
#include "vtk.h"

enum { OPT_JSON, OPT_SVG, OPT_VTK, OPT_ESTIMATE, OPT_NO_ESTIMATE, N_OPTS };

static const ct_opt k_opts[N_OPTS] = {
    {"--json", NULL,
     "print one JSON line {Q_in,Q_out,Q_wall,mean_speed,outlet_mean_speed,"
     "p_min,p_min_far,tension,p_mean,newton_iters,residual,cont_lift,cont_stages,status,"
     "Q_out_half,Q_out_extrap,mean_speed_extrap,Q_out_err_est} (the last four "
     "are the estimate's; --no-estimate drops them)"},
    {"--svg", "FILE",
     "draw the channel: speed colour, velocity arrows, pressure contours"},
    {"--vtk", "FILE",
     "legacy VTK structured grid with u (vector), p, speed, lambda"},
    {"--estimate", NULL,
     "(the default) also solve on the half mesh (nx/2 x ny/2); the output "
     "gains Q_out_half, Q_out_extrap = 2 Q_out - Q_out_half (Richardson at "
     "order 1: the converged estimate, docs/reference.md \"Richardson\"), "
     "mean_speed_extrap = mean_speed Q_out_extrap / Q_out and Q_out_err_est "
     "= 100 (Q_out - Q_out_half) / Q_out"},
    {"--no-estimate", NULL,
     "the mesh's solve alone: no half-mesh solve, no estimate fields"},
};

/* --estimate: the half mesh's Q_out and mean_speed (ok 0: no solve). */
typedef struct {
    int ok;
    double Q_out, mean_speed;
} half_solve;

/* The solver object: ~32 MB at host capacity. */
static cm_flow g_flow, g_half;

static void help_text(FILE *f, const ct_params *ps)
{
    (void)fputs(
        "usage: crusher steady [scene.ini] [--set key=value]... [--json] "
        "[--svg FILE] [--vtk FILE] [--no-estimate]\n\n"
        "One quasi-steady solve of the 2D channel flow (paper sections 3-4)\n"
        "at applied pressure ph with a uniform particle size lambda: the\n"
        "continuation on G = (alpha, beta, h_out, p_step, Lambda) from the\n"
        "parallel channel (continuation_steps steps), then newton_iters\n"
        "Newton iterations at the target.  The channel runs from the outlet\n"
        "x = 0 (gap h_out) to the inlet x = L (gap 1); material flows toward\n"
        "-x.  The scene file (key = value lines, # comments) is read first,\n"
        "then every --set in order.\n\n",
        f);
    ct_opts_help(k_opts, N_OPTS, f);
    (void)fputs("\nKeys (angles in degrees; friction coefficients are "
                "zeta = tan(phi)):\n",
                f);
    ct_params_help(ps, f);
    (void)fputs(
        "\nDefaults: the reference scene (paper table 3 and docs/model.md):\n"
        "theta 65, phi_s 8, phi_w 25, phi_2 75 deg, eps 1, I0 10, kappa 0.7,\n"
        "tau_omega 1e-4, u_omega 0.1, p_step 0.4, L 3, h_out 0.1,\n"
        "alpha = beta = 0, ph 1.2 (p_high of table 3), lambda = h_out; nx, ny,\n"
        "newton_iters, continuation_steps: the firmware defaults (config.h).\n"
        "phi_w_deg sets both walls; phi_w_base_deg / phi_w_top_deg, when set\n"
        "(in the scene or with --set), override it for one wall.  lambda\n"
        "follows h_out unless it is set.  eps must be > 0 in 2D.  The 1D keys\n"
        "top and n are accepted and ignored (a note is printed).\n"
        "A non-zero alpha_deg or beta_deg conflicts with v = 0 at the ends\n"
        "and makes a corner singularity (slower mesh convergence).\n"
        "Exit status: 0 ok (status converged or max_iters), 1 diverged or\n"
        "I/O failure (outputs are still written), 2 bad option, key, value\n"
        "or scene file (nothing is written then).\n",
        f);
}

void ct_help_steady(FILE *f)
{
    static ct_keyset k;
    ct_io io = {f, stderr, "steady"};
    ct_keys_bind_2d(&k, &io, 0);
    help_text(f, &k.ps);
}

/* ---- outputs -------------------------------------------------------------- */
static void json_estimate(ct_json *j, const cm_flow_info *in,
                          const half_solve *h)
{
    const double q = (double)in->Q_out, u = (double)in->mean_speed;
    const int ok = h->ok && q != 0.0;
    ct_json_num(j, "Q_out_half", ok ? h->Q_out : NAN);
    ct_json_num(j, "Q_out_extrap", ok ? ct_richardson(q, h->Q_out) : NAN);
    ct_json_num(j, "mean_speed_extrap",
                ok ? u * ct_richardson_ratio(q, h->Q_out) : NAN);
    ct_json_num(j, "Q_out_err_est", ok ? ct_richardson_pct(q, h->Q_out) : NAN);
}

static void write_json(FILE *f, const cm_flow_info *in, const half_solve *h)
{
    ct_json j;
    ct_json_begin(&j, f);
    ct_json_num(&j, "Q_in", (double)in->Q_in);
    ct_json_num(&j, "Q_out", (double)in->Q_out);
    ct_json_num(&j, "Q_wall", (double)in->Q_wall);
    ct_json_num(&j, "mean_speed", (double)in->mean_speed);
    ct_json_num(&j, "outlet_mean_speed", (double)in->outlet_mean_speed);
    ct_json_num(&j, "p_min", (double)in->p_min);
    ct_json_num(&j, "p_min_far", (double)in->p_min_far);
    ct_json_int(&j, "tension", in->tension);
    ct_json_num(&j, "p_mean", (double)in->p_mean);
    ct_json_int(&j, "newton_iters", in->iters);
    ct_json_num(&j, "residual", (double)in->residual);
    ct_json_num(&j, "cont_lift", (double)g_flow.cont_lift);
    ct_json_int(&j, "cont_stages", g_flow.cont_stages);
    ct_json_str(&j, "status", ct_flow_status_name(in->status));
    if (h != NULL)
        json_estimate(&j, in, h);
    ct_json_end(&j);
}

static void summary(FILE *f, const ct_keyset *k, const cm_flow_params *prm,
                    const cm_flow_info *in)
{
    (void)fprintf(f,
                  "steady: theta %.4g deg, phi_s %.4g, phi_w base %.4g / top "
                  "%.4g, phi_2 %.4g deg, eps %.4g, I0 %.4g, kappa %.4g\n",
                  k->phys.theta_deg, k->phys.phi_s_deg, ct_keys_phi_w_base(k),
                  ct_keys_phi_w_top(k), k->phys.phi_2_deg, k->phys.eps,
                  k->phys.I0, k->phys.kappa);
    (void)fprintf(f,
                  "channel: L %.4g, h_out %.4g, alpha %.4g, beta %.4g deg, "
                  "p_step %.4g; p_h %.6g, lambda %.4g; mesh %d x %d\n",
                  k->flow.L, k->flow.h_out, k->flow.alpha_deg,
                  k->flow.beta_deg, k->flow.p_step, k->phys.ph,
                  ct_keys_lambda(k), prm->nx, prm->ny);
    (void)fprintf(f,
                  "Newton: %s after %d iterations, residual %.3g (reduction "
                  "%.3g), pressure floor clamp %s, tension %s\n",
                  ct_flow_status_name(in->status), in->iters,
                  (double)in->residual, (double)in->reduction,
                  in->clamp_active ? "active" : "inactive",
                  in->tension ? "YES (p < 0 away from a sloped end's top "
                                "corner: outside the model, docs/model.md "
                                "\"Tension\")"
                              : "no");
    (void)fprintf(f,
                  "Q_in %.8g  Q_out %.8g  Q_wall %.3g  mean_speed %.6g  "
                  "outlet_mean_speed %.6g  p_min %.6g  p_min_far %.6g  "
                  "p_mean %.6g\n",
                  (double)in->Q_in, (double)in->Q_out, (double)in->Q_wall,
                  (double)in->mean_speed, (double)in->outlet_mean_speed,
                  (double)in->p_min, (double)in->p_min_far,
                  (double)in->p_mean);
}

/* Nodal fields in VTK order (i fastest). */
static int write_vtk(const ct_io *io, const char *path, const cm_flow *f)
{
    static double x[CM_FLOW_MAX_NODE], y[CM_FLOW_MAX_NODE];
    static double u[CM_FLOW_MAX_NODE], v[CM_FLOW_MAX_NODE];
    static double p[CM_FLOW_MAX_NODE], sp[CM_FLOW_MAX_NODE];
    static double lam[CM_FLOW_MAX_NODE];
    const int nx = f->mesh.nx, ny = f->mesh.ny;
    ct_vtk vt;
    FILE *out = NULL;
    for (int j = 0; j <= ny; j++) {
        for (int i = 0; i <= nx; i++) {
            int k = CM_FLOW_NODE(ny, i, j), q = i + (nx + 1) * j;
            real_t a, b, c, d, e;
            cm_flow_node(f, k, &a, &b, &c, &d, &e);
            x[q] = (double)a;
            y[q] = (double)b;
            u[q] = (double)c;
            v[q] = (double)d;
            p[q] = (double)e;
            sp[q] = sqrt(u[q] * u[q] + v[q] * v[q]);
            lam[q] = (double)f->lambda[k];
        }
    }
    out = ct_out_open(io, path);
    if (!out)
        return CT_EXIT_FAIL;
    ct_vtk_begin(&vt, out, "crusher steady: 2D channel flow (u, p, speed, "
                           "lambda at the mesh nodes)",
                 nx + 1, ny + 1, x, y);
    ct_vtk_vectors(&vt, "u", u, v);
    ct_vtk_scalars(&vt, "p", p);
    ct_vtk_scalars(&vt, "speed", sp);
    ct_vtk_scalars(&vt, "lambda", lam);
    return ct_out_close(io, out, path, 0) == 0 ? 0 : CT_EXIT_FAIL;
}

static int write_svg(const ct_io *io, const char *path, const ct_keyset *k,
                     const cm_flow *f, const cm_flow_info *in)
{
    static char sub[512];
    (void)snprintf(sub, sizeof sub,
                   "\u03b8=%.4g\u00b0, \u03c6_{s}=%.4g\u00b0, \u03c6_{w}=%.4g"
                   "\u00b0/%.4g\u00b0 (base/top), \u03c6_{2}=%.4g\u00b0, "
                   "\u03b5=%.3g, I_{0}=%.3g, p_{h}=%.4g, p_{step}=%.4g, "
                   "\u03bb=%.3g, h_{out}=%.3g, mesh %dx%d; Newton %s, "
                   "Q_{out}=%.4g",
                   k->phys.theta_deg, k->phys.phi_s_deg, ct_keys_phi_w_base(k),
                   ct_keys_phi_w_top(k), k->phys.phi_2_deg, k->phys.eps,
                   k->phys.I0, k->phys.ph, k->flow.p_step, ct_keys_lambda(k),
                   k->flow.h_out, f->mesh.nx, f->mesh.ny,
                   ct_flow_status_name(in->status), (double)in->Q_out);
    return ct_field_svg_write(io, path, f,
                              "Steady 2D channel flow: speed, velocity and "
                              "pressure",
                              sub);
}

static void summary_estimate(FILE *f, const cm_flow_info *in,
                             const half_solve *h)
{
    if (!h->ok) {
        (void)fputs("estimate: the half mesh found no flow\n", f);
        return;
    }
    const double q = (double)in->Q_out;
    (void)fprintf(f,
                  "estimate: Q_out on the half mesh %.8g; extrapolated "
                  "(order 1) Q_out %.8g, mean_speed %.6g; the limit %+.3g %% "
                  "from Q_out\n",
                  h->Q_out, ct_richardson(q, h->Q_out),
                  (double)in->mean_speed * ct_richardson_ratio(q, h->Q_out),
                  ct_richardson_pct(q, h->Q_out));
}

/* The estimate is the default (docs/cli.md "steady"); --no-estimate
 * drops it. */
static int estimate_on(const ct_args *a) { return !a->given[OPT_NO_ESTIMATE]; }

static int write_outputs(const ct_io *io, const ct_args *a,
                         const ct_keyset *k, const cm_flow_params *prm,
                         const cm_flow_info *in, const half_solve *h)
{
    if (a->given[OPT_SVG] &&
        write_svg(io, a->value[OPT_SVG], k, &g_flow, in) != 0)
        return CT_EXIT_FAIL;
    if (a->given[OPT_VTK] && write_vtk(io, a->value[OPT_VTK], &g_flow) != 0)
        return CT_EXIT_FAIL;
    if (a->given[OPT_JSON]) {
        write_json(io->out, in, estimate_on(a) ? h : NULL);
    } else {
        summary(io->out, k, prm, in);
        if (estimate_on(a))
            summary_estimate(io->out, in, h);
    }
    return in->status == CM_FLOW_DIVERGED ? CT_EXIT_FAIL : CT_EXIT_OK;
}

/* --estimate: the same solve on nx/2 x ny/2 (at least 1 x 1), silent; a
 * half mesh without a flow leaves h->ok 0. */
static void solve_half(const ct_keyset *k, const cm_flow_params *prm,
                       half_solve *h)
{
    cm_flow_params hp = *prm;
    cm_flow_info hi;
    hp.nx = prm->nx / 2 > 0 ? prm->nx / 2 : 1;
    hp.ny = prm->ny / 2 > 0 ? prm->ny / 2 : 1;
    h->ok = ct_steady_solve(k, &hp, &g_half, &hi) == CM_OK &&
            hi.status != CM_FLOW_DIVERGED;
    h->Q_out = (double)hi.Q_out;
    h->mean_speed = (double)hi.mean_speed;
}

/* ---- command ------------------------------------------------------------- */
/* Every input error is found here, before any solve or file. */
static int read_params(const ct_io *io, ct_keyset *k, const ct_args *a,
                       cm_flow_params *prm)
{
    if (a->given[OPT_ESTIMATE] && a->given[OPT_NO_ESTIMATE]) {
        ct_errorf(io, "--estimate and --no-estimate conflict");
        return CT_EXIT_USAGE;
    }
    int rc = ct_args_apply(&k->ps, a, a->npos > 0 ? a->pos[0] : NULL);
    if (rc == 0)
        rc = ct_keys_check_2d(k);
    if (rc != 0)
        return rc;
    ct_keys_note_ignored(k);
    ct_keys_fill_flow(k, prm);
    return 0;
}

int ct_cmd_steady(const ct_io *io, int argc, char **argv)
{
    static ct_keyset k;
    static ct_args a;
    cm_flow_params prm;
    cm_flow_info info;
    int rc = 0;
    ct_keys_bind_2d(&k, io, 0);
    rc = ct_args_parse(io, k_opts, N_OPTS, 1, argc, argv, &a);
    if (rc != 0)
        return rc;
    if (a.help) {
        help_text(io->out, &k.ps);
        return CT_EXIT_OK;
    }
    rc = read_params(io, &k, &a, &prm);
    if (rc != 0)
        return rc;
    rc = ct_steady_init(io, &k, &prm, &g_flow, &info);
    if (rc != 0)
        return rc;
    half_solve h = {0, 0.0, 0.0};
    if (estimate_on(&a))
        solve_half(&k, &prm, &h);
    return write_outputs(io, &a, &k, &prm, &info, &h);
}
