/*
 * keys.h - the parameter key groups of the crusher commands (prefix ct_).
 *
 * ct_group_phys: material, wall and load keys shared by profile1d and the
 * later steady/run/sweep commands (which change defaults with
 * ct_params_set_default and add groups of their own).
 * ct_group_oned: keys of the 1D solver only (top, n).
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

/* Checks across keys: phi_2_deg > phi_s_deg, and with top = free an
 * explicitly set ph must be 0.  0 or CT_EXIT_USAGE (one line printed). */
int ct_keys_check_phys(const ct_params *ps, const ct_phys_keys *k);
int ct_keys_check_oned(const ct_params *ps, const ct_phys_keys *k,
                       const ct_oned_keys *o);

#endif /* CT_KEYS_H */
