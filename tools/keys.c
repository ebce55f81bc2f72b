/* keys.c - key tables and their translation into solver parameters. */
#include "keys.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>

#define REAL(field, def, lok, lo, hik, hi, help)                          \
    {#field, CT_KEY_REAL, def, lok, lo, hik, hi, NULL,                    \
     offsetof(ct_phys_keys, field), help}

#define INC CT_LIM_INCL
#define EXC CT_LIM_EXCL
#define NON CT_LIM_NONE

/* Defaults: the paper's figure 9 (theta 55, phi_s 14, phi_w 60, phi_2 75)
 * with model-notes' lambda, kappa and I0, which the paper leaves out. */
static const ct_key k_phys[] = {
    REAL(theta_deg, 55.0, EXC, 0.0, EXC, 90.0,
         "base inclination theta [deg]"),
    REAL(phi_s_deg, 14.0, INC, 0.0, EXC, 90.0,
         "static friction angle, zeta_s = tan(phi_s) [deg]"),
    REAL(phi_w_deg, 60.0, INC, 0.0, EXC, 90.0,
         "wall friction angle, zeta_w = tan(phi_w) [deg]"),
    REAL(phi_2_deg, 75.0, INC, 0.0, EXC, 90.0,
         "limiting friction angle, zeta_2 = tan(phi_2) [deg]"),
    REAL(ph, 0.25, INC, 0.0, NON, 0.0,
         "applied pressure p_h at the top wall y = 1"),
    REAL(lambda, 0.1, EXC, 0.0, NON, 0.0, "particle size lambda"),
    REAL(kappa, 0.7, EXC, 0.0, NON, 0.0,
         "packing fraction kappa in I = |gdot| lambda sqrt(kappa/p)"),
    REAL(I0, 0.279, EXC, 0.0, NON, 0.0, "inertial number constant I_0"),
    REAL(eps, 0.0, INC, 0.0, NON, 0.0,
         "regularisation epsilon of eq. (2); 0 = unregularised solver"),
    REAL(u_omega, 1e-3, EXC, 0.0, NON, 0.0,
         "slip smoothing speed u_omega"),
    REAL(tau_omega, 1e-6, INC, 0.0, NON, 0.0,
         "slip smoothing stress tau_omega"),
};

const ct_key_group ct_group_phys = {
    "Material, wall and load keys", k_phys,
    (int)(sizeof k_phys / sizeof k_phys[0])};

static const char *const k_top_names[] = {"slip", "free", NULL};

static const ct_key k_oned[] = {
    {"top", CT_KEY_CHOICE, 0.0, NON, 0.0, NON, 0.0, k_top_names,
     offsetof(ct_oned_keys, top),
     "top boundary: slip (slip law under ph) or free (free surface, ph = 0)"},
    {"n", CT_KEY_INT, 201.0, INC, 3.0, INC, (double)CM_1D_MAX_N, NULL,
     offsetof(ct_oned_keys, n), "grid points across the channel"},
};

const ct_key_group ct_group_oned = {
    "1D solver keys", k_oned, (int)(sizeof k_oned / sizeof k_oned[0])};

double ct_deg2rad(double deg)
{
    return deg * (3.14159265358979323846 / 180.0);
}

double ct_zeta_of_deg(double deg)
{
    return tan(ct_deg2rad(deg));
}

cm_rheo ct_keys_rheo(const ct_phys_keys *k)
{
    cm_rheo r;
    r.zeta_s = (real_t)ct_zeta_of_deg(k->phi_s_deg);
    r.zeta_2 = (real_t)ct_zeta_of_deg(k->phi_2_deg);
    r.I0 = (real_t)k->I0;
    r.kappa = (real_t)k->kappa;
    r.eps = (real_t)k->eps;
    return r;
}

cm_slip ct_keys_slip(const ct_phys_keys *k, double phi_w_deg)
{
    cm_slip s;
    s.zeta_w = (real_t)ct_zeta_of_deg(phi_w_deg);
    s.tau_omega = (real_t)k->tau_omega;
    s.u_omega = (real_t)k->u_omega;
    return s;
}

void ct_keys_fill_1d(const ct_phys_keys *k, const ct_oned_keys *o,
                     cm_1d_params *prm)
{
    prm->theta = (real_t)ct_deg2rad(k->theta_deg);
    prm->rheo = ct_keys_rheo(k);
    prm->slip = ct_keys_slip(k, k->phi_w_deg);
    prm->top = o->top == 1 ? CM_TOP_FREE : CM_TOP_SLIP;
    prm->ph = prm->top == CM_TOP_FREE ? (real_t)0 : (real_t)k->ph;
    prm->lambda = (real_t)k->lambda;
    prm->n = o->n;
}

int ct_keys_check_phys(const ct_params *ps, const ct_phys_keys *k)
{
    char v[40], why[80];
    if (k->phi_2_deg > k->phi_s_deg)
        return 0;
    (void)snprintf(v, sizeof v, "%.10g", k->phi_2_deg);
    (void)snprintf(why, sizeof why, "must be > phi_s_deg = %.10g",
                   k->phi_s_deg);
    return ct_params_reject(ps, "phi_2_deg", v, why);
}

int ct_keys_check_oned(const ct_params *ps, const ct_phys_keys *k,
                       const ct_oned_keys *o)
{
    char v[40];
    if (o->top != 1 || k->ph == 0.0 ||
        ct_params_origin(ps, "ph") == CT_FROM_DEFAULT)
        return 0;
    (void)snprintf(v, sizeof v, "%.10g", k->ph);
    return ct_params_reject(ps, "ph", v, "must be 0 with top=free");
}
