/*
 * reliability.h - helpers shared by the reliability commands (prefix
 * ct_rel_): `crusher soak`, `crusher faults` and `crusher stress
 * --scene-seed` (docs/reliability.md).
 */
#ifndef CT_RELIABILITY_H
#define CT_RELIABILITY_H

#include "cli.h"
#include "crusher.h"
#include "keys.h"

/* The optional scene file and every --set into k (bound with the run
 * group by the caller), the checks across keys, the model parameters and
 * cm_flow_validate.  0 or CT_EXIT_USAGE (one error line printed). */
int ct_rel_load(const ct_io *io, ct_keyset *k, const ct_args *a,
                cm_model_params *prm);

/* Stroke sample of eq. (25c) at tick k (t = k dt), with the phase reduced
 * to one period in double first, so that a run of 10^6 ticks and more
 * samples the same stroke as the first period (also with real_t float). */
double ct_rel_stroke(const ct_run_keys *r, long k);

/* Every published output finite. */
int ct_rel_outputs_finite(const cm_outputs *o);

/* Published sizes (lambda_out, the flux-weighted size, the reference
 * points) and the nodal lambda field in (0, max(h_out, lambda_in)]. */
int ct_rel_sizes_ok(const cm_model *m, const cm_outputs *o);

/* The flow state (nodal and bubble unknowns) finite. */
int ct_rel_state_finite(const cm_model *m);

/* Stroke means of the soft sensor's outputs. */
enum { CT_REL_Q_OUT, CT_REL_SPEED, CT_REL_LAM_OUT, CT_REL_LAM_FLUX,
       CT_REL_NQ };
extern const char *const ct_rel_q_names[CT_REL_NQ];

typedef struct {
    int n;                  /* accepted ticks in the stroke */
    double sum[CT_REL_NQ];
} ct_rel_acc;

void ct_rel_acc_add(ct_rel_acc *a, const cm_outputs *o);
/* Means into mean[] and reset; 0 when the stroke had no accepted tick. */
int ct_rel_acc_take(ct_rel_acc *a, double mean[CT_REL_NQ]);

#endif /* CT_RELIABILITY_H */
