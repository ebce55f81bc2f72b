/* cmd_figures.c - `crusher figures DIR`: the paper's 1D figures as SVG.
 *
 * All with theta 55, phi_s 14, phi_w 60, phi_2 75 deg, lambda 0.1,
 * kappa 0.7, I0 0.279 (docs/model.md):
 *   fig06_slip_uh.svg, fig07_slip_tauh.svg   u_h, tau_h against p_h for
 *        decreasing (u_omega, tau_omega/u_omega), unregularised solver;
 *   fig09_profiles.svg, fig10_stress_rate.svg  u(y) and tau against du/dy
 *        for several p_h (u_omega 1e-3, tau_omega 1e-6);
 *   fig12_reg_profiles.svg, fig13_reg_stress_rate.svg  regularised
 *        solutions for eps = 1e-1 .. 1e-4 and the unregularised one, p_h 0.25.
 */
#include <math.h>
#include <string.h>

#include "cli.h"
#include "keys.h"
#include "oned_io.h"
#include "svg.h"

#define FIG_W 720.0
#define FIG_H 520.0
#define N_PH 150        /* p_h samples in figures 6 and 7           */
#define N_PAIRS 4       /* (u_omega, tau_omega) pairs               */
#define N_PROF 6        /* curves in figures 9 and 10               */
#define N_EPS 4         /* regularised curves in figures 12 and 13  */
#define N_UNREG 401     /* grid of the unregularised profiles       */
#define N_REG 1601      /* grid of the regularised profiles         */
#define LABEL_LEN 160

static const double k_pairs[N_PAIRS][2] = {
    {1e-1, 1e-2}, {1e-2, 1e-4}, {1e-3, 1e-6}, {1e-4, 1e-8}};
static const double k_prof_ph[N_PROF] = {0.0, 0.05, 0.1, 0.25, 0.5, 1.0};
static const double k_reg_eps[N_EPS] = {1e-1, 1e-2, 1e-3, 1e-4};
#define FIG_PARAMS                                                       \
    "\u03b8=55\u00b0, \u03c6_{s}=14\u00b0, \u03c6_{w}=60\u00b0, "          \
    "\u03c6_{2}=75\u00b0, \u03bb=0.1, \u03ba=0.7, I_{0}=0.279\n"

/* One figure's worth of curves (static: the tools use no heap). */
typedef struct {
    int n[N_PROF];
    double y[N_PROF][N_REG], u[N_PROF][N_REG];
    double tau[N_PROF][N_REG], rate[N_PROF][N_REG];
    char label[N_PROF][LABEL_LEN];
    int count;
} prof_set;

typedef struct {
    double ph[N_PH];
    double uh[N_PAIRS][N_PH], tauh[N_PAIRS][N_PH];
    char label[N_PAIRS][LABEL_LEN];
    double lock_ph; /* upper bound (19) */
} slip_set;

/* ---- parameters and solves ------------------------------------------ */
static void base_params(cm_1d_params *prm)
{
    static ct_params ps;
    static ct_phys_keys phys;
    static ct_oned_keys oned;
    ct_io io = {stdout, stderr, "figures"};
    ct_params_init(&ps, &io);
    (void)ct_params_add(&ps, &ct_group_phys, &phys);
    (void)ct_params_add(&ps, &ct_group_oned, &oned);
    ct_keys_fill_1d(&phys, &oned, prm); /* the profile1d defaults */
}

static int solve(const ct_io *io, const cm_1d_params *prm, cm_1d_result *r)
{
    static cm_1d_work work;
    if (cm_1d_solve(prm, &work, r) == CM_OK)
        return 0;
    ct_errorf(io, "1D solver failed (ph %g, eps %g)", (double)prm->ph,
              (double)prm->rheo.eps);
    return CT_EXIT_FAIL;
}


static int write_fig(const ct_io *io, const ct_plot *p, const char *dir,
                     const char *name)
{
    char path[4096];
    int rc = ct_path_join(io, path, sizeof path, dir, name) ? CT_EXIT_USAGE : 0;
    if (rc == 0)
        rc = ct_plot_write(p, path, FIG_W, FIG_H, io);
    if (rc == 0)
        (void)fprintf(io->out, "wrote %s\n", path);
    return rc;
}

/* ---- figures 6 and 7: slip law convergence ------------------------------ */
static void pow10_text(char *buf, size_t size, double v)
{
    (void)snprintf(buf, size, "10^{%d}", (int)lround(log10(v)));
}

static void pair_label(char *buf, size_t size, int k)
{
    char a[24], b[24], c[24];
    pow10_text(a, sizeof a, k_pairs[k][0]);
    pow10_text(b, sizeof b, k_pairs[k][1]);
    pow10_text(c, sizeof c, k_pairs[k][1] / k_pairs[k][0]);
    (void)snprintf(buf, size,
                   "u_{\u03c9}=%s, \u03c4_{\u03c9}=%s  (\u03c4_{\u03c9}/u_{\u03c9}=%s)",
                   a, b, c);
}

/* locked: u_h = 0 (no flow) and tau_h omitted (static stress is not
 * determined); no_root: both omitted. */
static void store_slip(slip_set *s, int k, int i, const cm_1d_result *r)
{
    s->uh[k][i] = r->status == CM_1D_NO_ROOT ? NAN : (double)r->uh;
    s->tauh[k][i] = r->status == CM_1D_FLOWING ? (double)r->tau_h : NAN;
}

static int slip_sweep(const ct_io *io, slip_set *s)
{
    static cm_1d_result r;
    cm_1d_params prm;
    real_t lo = 0, hi = 0;
    base_params(&prm);
    cm_ph_bounds(prm.theta, prm.rheo.zeta_s, prm.rheo.zeta_2, &lo, &hi);
    s->lock_ph = (double)hi;
    for (int i = 0; i < N_PH; i++)
        s->ph[i] = 0.01 + (1.5 - 0.01) * (double)i / (double)(N_PH - 1);
    for (int k = 0; k < N_PAIRS; k++) {
        pair_label(s->label[k], LABEL_LEN, k);
        prm.slip.u_omega = (real_t)k_pairs[k][0];
        prm.slip.tau_omega = (real_t)k_pairs[k][1];
        for (int i = 0; i < N_PH; i++) {
            prm.ph = (real_t)s->ph[i];
            if (solve(io, &prm, &r) != 0)
                return CT_EXIT_FAIL;
            store_slip(s, k, i, &r);
        }
    }
    return 0;
}

static void lock_line(ct_plot *p, const slip_set *s, double *x2, double *y2,
                      double ylo, double yhi)
{
    static char label[LABEL_LEN];
    x2[0] = x2[1] = s->lock_ph;
    y2[0] = ylo;
    y2[1] = yhi;
    (void)snprintf(label, sizeof label, "bound (19): p_{h}=%.4f", s->lock_ph);
    (void)ct_plot_add_ref(p, x2, y2, label);
}

static int fig06(const ct_io *io, const slip_set *s, const char *dir)
{
    static double x2[2], y2[2];
    ct_plot p;
    ct_plot_init(&p);
    p.title = "Fig. 6: slip speed u_{h} against applied pressure p_{h}";
    p.subtitle = FIG_PARAMS "unregularised solver; locked points (p_{h} "
                            "above bound 19) plotted as u_{h}=0, no_root "
                            "points omitted";
    p.xlabel = "applied pressure p_{h}";
    p.ylabel = "slip speed u_{h} = u(1)   (u \u2264 0: flow toward \u2212x)";
    p.legend = CT_LEGEND_BOTTOM_RIGHT;
    p.legend_title = "(u_{\u03c9}, \u03c4_{\u03c9}) pairs";
    for (int k = 0; k < N_PAIRS; k++)
        (void)ct_plot_add(&p, s->ph, s->uh[k], N_PH, s->label[k]);
    lock_line(&p, s, x2, y2, -10.0, 10.0);
    p.fix_x = 1;
    p.xmin = 0.0;
    p.xmax = 1.5;
    return write_fig(io, &p, dir, "fig06_slip_uh.svg");
}

static int fig07(const ct_io *io, const slip_set *s, const char *dir)
{
    static double x2[2], y2[2], rx[2], ry[2];
    cm_1d_params prm;
    ct_plot p;
    base_params(&prm);
    ct_plot_init(&p);
    p.title = "Fig. 7: top shear stress \u03c4_{h} against p_{h}";
    p.subtitle = FIG_PARAMS "unregularised solver; locked (static stress "
                            "not determined) and no_root points omitted";
    p.xlabel = "applied pressure p_{h}";
    p.ylabel = "top shear stress \u03c4_{h} = \u03c4(1)";
    p.legend = CT_LEGEND_BOTTOM_RIGHT;
    for (int k = 0; k < N_PAIRS; k++)
        (void)ct_plot_add(&p, s->ph, s->tauh[k], N_PH, s->label[k]);
    rx[0] = 0.0;
    rx[1] = 1.5;
    ry[0] = 0.0;
    ry[1] = 1.5 * (double)prm.slip.zeta_w;
    (void)ct_plot_add_ref(&p, rx, ry, "\u03b6_{w} p_{h} (piecewise slip)");
    p.series[p.nseries - 1].dash = CT_DASH_DOTTED;
    lock_line(&p, s, x2, y2, -10.0, 10.0);
    p.fix_x = 1;
    p.xmin = 0.0;
    p.xmax = 1.5;
    return write_fig(io, &p, dir, "fig07_slip_tauh.svg");
}

/* ---- figures 9, 10, 12, 13: profiles --------------------------------- */
static void store_profile(prof_set *ps, const cm_1d_params *prm,
                          const cm_1d_result *r)
{
    int k = ps->count++;
    ps->n[k] = r->n;
    ct_1d_to_double(r->y, r->n, ps->y[k]);
    ct_1d_to_double(r->u, r->n, ps->u[k]);
    ct_1d_to_double(r->tau, r->n, ps->tau[k]);
    ct_1d_rate(prm, r, ps->rate[k]);
}

static int ph_profiles(const ct_io *io, prof_set *ps)
{
    static cm_1d_result r;
    cm_1d_params prm;
    ps->count = 0;
    for (int k = 0; k < N_PROF; k++) {
        base_params(&prm);
        prm.n = N_UNREG;
        prm.ph = (real_t)k_prof_ph[k];
        prm.top = k == 0 ? CM_TOP_FREE : CM_TOP_SLIP;
        if (solve(io, &prm, &r) != 0)
            return CT_EXIT_FAIL;
        store_profile(ps, &prm, &r);
        if (k == 0)
            (void)snprintf(ps->label[k], LABEL_LEN, "free surface, p_{h}=0");
        else
            (void)snprintf(ps->label[k], LABEL_LEN, "p_{h}=%g%s%s",
                           k_prof_ph[k],
                           r.status == CM_1D_FLOWING ? "" : " ",
                           r.status == CM_1D_FLOWING
                               ? ""
                               : ct_1d_status_name(r.status));
    }
    return 0;
}

static int reg_profiles(const ct_io *io, prof_set *ps)
{
    static cm_1d_result r;
    cm_1d_params prm;
    ps->count = 0;
    for (int k = 0; k < N_EPS; k++) {
        char e[24];
        base_params(&prm);
        prm.n = N_REG;
        prm.rheo.eps = (real_t)k_reg_eps[k];
        if (solve(io, &prm, &r) != 0)
            return CT_EXIT_FAIL;
        store_profile(ps, &prm, &r);
        pow10_text(e, sizeof e, k_reg_eps[k]);
        (void)snprintf(ps->label[k], LABEL_LEN, "\u03b5=%s%s", e,
                       r.converged ? "" : " (not converged)");
    }
    base_params(&prm);
    prm.n = N_UNREG;
    if (solve(io, &prm, &r) != 0)
        return CT_EXIT_FAIL;
    store_profile(ps, &prm, &r);
    (void)snprintf(ps->label[N_EPS], LABEL_LEN, "unregularised (\u03b5=0)");
    return 0;
}

/* reg: the last curve is the unregularised reference, drawn thin black. */
static void add_curves(ct_plot *p, const prof_set *ps, int rate_x, int reg)
{
    for (int k = 0; k < ps->count; k++) {
        const double *x = rate_x ? ps->rate[k] : ps->u[k];
        const double *y = rate_x ? ps->tau[k] : ps->y[k];
        ct_series *se = ct_plot_add(p, x, y, ps->n[k], ps->label[k]);
        if (se && reg && k == ps->count - 1) {
            se->style = 6; /* black */
            se->dash = CT_DASH_SOLID;
            se->width = 1.3;
        }
    }
}

static int fig_profiles(const ct_io *io, const prof_set *ps, const char *dir,
                        int reg)
{
    ct_plot p;
    ct_plot_init(&p);
    p.title = reg ? "Fig. 12: regularised profiles u(y), p_{h}=0.25"
                  : "Fig. 9: velocity profiles u(y) for several p_{h}";
    p.subtitle = reg ? FIG_PARAMS "slip top, u_{\u03c9}=10^{-3}, "
                                  "\u03c4_{\u03c9}=10^{-6}; finite "
                                  "differences, n=1601"
                     : FIG_PARAMS "slip top, u_{\u03c9}=10^{-3}, "
                                  "\u03c4_{\u03c9}=10^{-6}; unregularised "
                                  "closed form";
    p.xlabel = "velocity u(y)   (u \u2264 0: flow toward \u2212x)";
    p.ylabel = "height across the channel y";
    p.legend = CT_LEGEND_RIGHT;
    p.legend_title = reg ? "\u03b5" : "p_{h}";
    add_curves(&p, ps, 0, reg);
    p.fix_y = 1;
    p.ymin = 0.0;
    p.ymax = 1.0;
    return write_fig(io, &p, dir,
                     reg ? "fig12_reg_profiles.svg" : "fig09_profiles.svg");
}

static int fig_stress_rate(const ct_io *io, const prof_set *ps,
                           const char *dir, int reg)
{
    ct_plot p;
    ct_plot_init(&p);
    p.title = reg ? "Fig. 13: \u03c4 against du/dy, regularised, p_{h}=0.25"
                  : "Fig. 10: shear stress \u03c4 against du/dy";
    p.subtitle = reg ? FIG_PARAMS "slip top; du/dy: finite differences of "
                                  "u (\u03b5>0), eq. (8) for \u03b5=0"
                     : FIG_PARAMS "du/dy from the inverse law, eq. (8); "
                                  "vertical segments at du/dy=0 are plugs";
    p.xlabel = "shear rate du/dy";
    p.ylabel = "shear stress \u03c4_{yx}(y)";
    p.legend = CT_LEGEND_RIGHT;
    p.legend_title = reg ? "\u03b5" : "p_{h}";
    add_curves(&p, ps, 1, reg);
    return write_fig(io, &p, dir,
                     reg ? "fig13_reg_stress_rate.svg"
                         : "fig10_stress_rate.svg");
}

/* ---- command ------------------------------------------------------------ */
void ct_help_figures(FILE *f)
{
    (void)fputs(
        "usage: crusher figures DIR\n\n"
        "Writes SVG reproductions of the paper's 1D figures into DIR (made if\n"
        "missing), all with theta 55, phi_s 14, phi_w 60, phi_2 75 deg,\n"
        "lambda 0.1, kappa 0.7, I0 0.279:\n"
        "  fig06_slip_uh.svg          u_h against p_h in [0.01, 1.5] for\n"
        "                             (u_omega, tau_omega) = (1e-1,1e-2),\n"
        "                             (1e-2,1e-4), (1e-3,1e-6), (1e-4,1e-8);\n"
        "                             locked points drawn as u_h = 0\n"
        "  fig07_slip_tauh.svg        tau_h against p_h, same pairs; locked\n"
        "                             points omitted\n"
        "  fig09_profiles.svg         u(y), free surface and p_h = 0.05, 0.1,\n"
        "                             0.25, 0.5, 1 (u_omega 1e-3, tau_omega 1e-6)\n"
        "  fig10_stress_rate.svg      tau against du/dy for the same\n"
        "  fig12_reg_profiles.svg     regularised u(y), eps = 1e-1..1e-4 and\n"
        "                             eps = 0, p_h = 0.25\n"
        "  fig13_reg_stress_rate.svg  tau against du/dy for the same\n"
        "The 2D figures come from the other commands: 17-22 from\n"
        "'run --svg DIR', 23 and 24 from 'sweep R ...' / 'sweep ph_high ...'\n"
        "with --svg FILE, a field plot from 'steady --svg FILE'; 'make figures'\n"
        "writes them all into docs/figures (docs/cli.md).\n",
        f);
}

static int all_figures(const ct_io *io, const char *dir)
{
    static slip_set slip;
    static prof_set prof;
    int rc = slip_sweep(io, &slip);
    if (rc == 0)
        rc = fig06(io, &slip, dir);
    if (rc == 0)
        rc = fig07(io, &slip, dir);
    if (rc == 0)
        rc = ph_profiles(io, &prof);
    if (rc == 0)
        rc = fig_profiles(io, &prof, dir, 0);
    if (rc == 0)
        rc = fig_stress_rate(io, &prof, dir, 0);
    if (rc == 0)
        rc = reg_profiles(io, &prof);
    if (rc == 0)
        rc = fig_profiles(io, &prof, dir, 1);
    if (rc == 0)
        rc = fig_stress_rate(io, &prof, dir, 1);
    return rc;
}

int ct_cmd_figures(const ct_io *io, int argc, char **argv)
{
    static ct_args a;
    int rc = ct_args_parse(io, NULL, 0, 1, argc, argv, &a);
    if (rc != 0)
        return rc;
    if (a.help) {
        ct_help_figures(io->out);
        return CT_EXIT_OK;
    }
    if (a.npos != 1 || a.nsets != 0) {
        ct_errorf(io, "usage: crusher figures DIR");
        return CT_EXIT_USAGE;
    }
    rc = ct_make_dir(io, a.pos[0]);
    return rc == 0 ? all_figures(io, a.pos[0]) : rc;
}
