/* reliability.c - helpers of the soak, faults and scene-stress commands. */
#include "reliability.h"

#include <math.h>
#include <string.h>

const char *const ct_rel_q_names[CT_REL_NQ] = {"Q_out", "mean_speed",
                                                "lambda_out",
                                                "lambda_out_flux"};

int ct_rel_load(const ct_io *io, ct_keyset *k, const ct_args *a,
                cm_model_params *prm)
{
    int rc = ct_args_apply(&k->ps, a, a->npos > 0 ? a->pos[0] : NULL);
    if (rc == 0)
        rc = ct_keys_check_2d(k);
    if (rc != 0)
        return rc;
    ct_keys_note_ignored(k);
    ct_keys_fill_model(k, prm);
    if (cm_flow_validate(&prm->flow) != CM_OK) {
        ct_errorf(io, "parameter set rejected by the 2D solver "
                      "(cm_flow_validate): h(x) must stay > 0 along the "
                      "continuation (check alpha_deg, beta_deg, h_out)");
        return CT_EXIT_USAGE;
    }
    return 0;
}

double ct_rel_stroke(const ct_run_keys *r, long k)
{
    double cycles = (double)k * r->dt * r->R;
    double t = (cycles - floor(cycles)) / r->R;
    return (double)cm_stroke_ph((real_t)r->ph_low, (real_t)r->ph_high,
                                (real_t)r->R, (real_t)t);
}

int ct_rel_outputs_finite(const cm_outputs *o)
{
    const real_t v[] = {o->residual, o->Q_out, o->Q_in, o->Q_wall,
                        o->mean_speed, o->speed_consistency,
                        o->outlet_mean_speed, o->lambda_out,
                        o->lambda_out_consistency, o->lambda_out_flux,
                        o->slip_base, o->slip_top, o->m2_Q_out,
                        o->m2_mean_speed, o->m2_speed_consistency,
                        o->m2_lambda_out, o->m2_lambda_out_consistency,
                        o->m2_lambda_out_flux};
    for (size_t k = 0; k < sizeof v / sizeof v[0]; k++)
        if (!isfinite(v[k]))
            return 0;
    for (int i = 0; i < CM_REF_POINTS; i++)
        if (!isfinite(o->p_ref[i]) || !isfinite(o->lambda_ref[i]))
            return 0;
    return 1;
}

static int size_ok(real_t v, real_t hi) { return v > CM_R(0.0) && v <= hi; }

int ct_rel_sizes_ok(const cm_model *m, const cm_outputs *o)
{
    const cm_model_params *p = &m->prm;
    real_t hi = p->crush.lambda_in > p->flow.channel.h_out
                    ? p->crush.lambda_in
                    : p->flow.channel.h_out;
    hi += hi * CM_R(1e-6); /* round-off of the interpolations */
    if (!size_ok(o->lambda_out, hi) || !size_ok(o->lambda_out_flux, hi))
        return 0;
    for (int i = 0; i < CM_REF_POINTS; i++)
        if (!size_ok(o->lambda_ref[i], hi))
            return 0;
    for (int k = 0; k < m->flow.mesh.nnode; k++)
        if (!size_ok(m->flow.lambda[k], hi))
            return 0;
    return 1;
}

int ct_rel_state_finite(const cm_model *m)
{
    const int ndof = m->flow.mesh.ndof;
    const int nbub = m->flow.mesh.nelem * m->flow.mesh.nb;
    for (int k = 0; k < ndof; k++)
        if (!isfinite(m->flow.st.q[k]))
            return 0;
    for (int k = 0; k < nbub; k++)
        if (!isfinite(m->flow.st.qb[k]))
            return 0;
    return 1;
}

void ct_rel_acc_add(ct_rel_acc *a, const cm_outputs *o)
{
    if (o->status == CM_STEP_REJECTED)
        return;
    a->n++;
    a->sum[CT_REL_Q_OUT] += (double)o->Q_out;
    a->sum[CT_REL_SPEED] += (double)o->mean_speed;
    a->sum[CT_REL_LAM_OUT] += (double)o->lambda_out;
    a->sum[CT_REL_LAM_FLUX] += (double)o->lambda_out_flux;
}

int ct_rel_acc_take(ct_rel_acc *a, double mean[CT_REL_NQ])
{
    int n = a->n;
    for (int q = 0; q < CT_REL_NQ; q++)
        mean[q] = n > 0 ? a->sum[q] / (double)n : NAN;
    memset(a, 0, sizeof *a);
    return n > 0;
}
