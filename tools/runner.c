/* runner.c - the time loop of `run` and `sweep`: model, counts, lines. */
#include "runner.h"

#include <math.h>
#include <string.h>

#include "extrap.h"
#include "host/hal_host.h"
#include "json.h"

#define PROGRESS_MIN_TICKS 200 /* shorter runs print no progress lines */

/* The model (tens of MB at host capacity) and the sweep's saved copy. */
static cm_model g_model;
static cm_model g_saved;
static ct_run_stats g_saved_stats;

const char *ct_flow_status_name(int status)
{
    switch (status) {
    case CM_FLOW_CONVERGED: return "converged";
    case CM_FLOW_MAX_ITERS: return "max_iters";
    case CM_FLOW_DIVERGED: return "diverged";
    default: return "unknown";
    }
}

/* ---- stroke generator ----------------------------------------------------- */
double ct_stroke_at(const ct_stroke_gen *g, double t)
{
    return (double)cm_stroke_ph((real_t)g->ph_low, (real_t)g->ph_high,
                                (real_t)g->R, (real_t)(t + g->t_shift));
}

void ct_stroke_set_R(ct_stroke_gen *g, double R, double ts)
{
    /* phase 2 pi R_old (ts + shift_old) = 2 pi R (ts + shift_new) */
    g->t_shift = g->R * (ts + g->t_shift) / R - ts;
    g->R = R;
}

/* ---- series ---------------------------------------------------------------- */
static void series_add(ct_run_series *s, const cm_model *m, double t,
                       double ph, const cm_outputs *o)
{
    const cm_channel *g = &m->prm.flow.channel;
    const double cth = cos((double)m->prm.flow.theta);
    const double ph_acc = (double)m->out.ph; /* last accepted sample */
    const double hout = (double)g->h_out;
    real_t val[5];
    int n = s->n;
    if (n >= CT_SERIES_CAP)
        return;
    s->t[n] = t;
    s->ph[n] = ph;
    s->q_out[n] = (double)o->Q_out;
    s->q_in[n] = (double)o->Q_in;
    s->q_wall[n] = (double)o->Q_wall;
    s->speed[n] = (double)o->mean_speed;
    s->speed_sd[n] = (double)o->speed_consistency;
    s->lam_out[n] = (double)o->lambda_out;
    s->lam_sd[n] = (double)o->lambda_out_consistency;
    s->lam_flux[n] = (double)o->lambda_out_flux;
    s->slip_base[n] = (double)o->slip_base;
    s->slip_top[n] = (double)o->slip_top;
    for (int i = 0; i < CM_REF_POINTS; i++) {
        s->p_ref[i][n] = (double)o->p_ref[i];
        s->lam_ref[i][n] = (double)o->lambda_ref[i];
    }
    (void)cm_flow_eval(&m->flow, g->L, CM_R(0.5), val);
    s->p_in[n] = (double)val[4];
    (void)cm_flow_eval(&m->flow, CM_R(0.0), CM_R(0.5) * g->h_out, val);
    s->p_out[n] = (double)val[4];
    s->p_in_bc[n] = ph_acc + cth * 0.5;                     /* eq. (25a) */
    s->p_out_bc[n] = ph_acc - (double)m->prm.flow.p_step + /* eq. (25b) */
                     cth * (hout - 0.5 * hout);
    s->n = n + 1;
}

/* ---- init -------------------------------------------------------------------- */
int ct_run_init(ct_runner *r, const ct_io *io, const cm_model_params *prm,
                double ph0)
{
    return ct_run_init_rom(r, io, prm, ph0, NULL);
}

int ct_run_init_rom(ct_runner *r, const ct_io *io,
                    const cm_model_params *prm, double ph0,
                    const cm_rom_basis *b)
{
    int rc = 0;
    memset(r, 0, sizeof *r);
    r->io = io;
    r->m = &g_model;
    r->dt = (double)prm->dt;
    r->stroke_ticks = 1;
    r->next_pct = 10;
    r->t0_us = hal_time_us();
    rc = b != NULL ? cm_model_init_rom(&g_model, prm, (real_t)ph0, b)
                   : cm_model_init(&g_model, prm, (real_t)ph0);
    r->init_us = hal_time_us() - r->t0_us;
    r->t0_us += r->init_us; /* the clock of the ticks starts here */
    return rc;
}

/* Call after ct_run_init when the series is wanted: sample 0. */
static void init_sample(ct_runner *r)
{
    if (r->ser && r->ser->n == 0)
        series_add(r->ser, r->m, 0.0, (double)r->m->out.ph, &r->m->out);
}

void ct_run_flow_error(const ct_io *io, int code, double ph,
                       double ph_reached)
{
    if (code == CM_ERR_NO_STEADY_FLOW) {
        ct_errorf(io, "no steady flow at p_h %.10g: followed down in p_h, "
                      "the flow speeds up without bound (p_h %.6g reached); "
                      "the pressure is too low to hold the material "
                      "(raise p_h or lower p_step)",
                  ph, ph_reached);
    } else {
        ct_errorf(io, "no steady flow found at p_h %.10g: the solver's "
                      "continuation did not converge within its bounded "
                      "budget",
                  ph);
    }
}

int ct_steady_solve(const ct_keyset *k, const cm_flow_params *prm,
                    cm_flow *f, cm_flow_info *info)
{
    static real_t lam[CM_FLOW_MAX_NODE];
    for (int i = 0; i < CM_FLOW_MAX_NODE; i++)
        lam[i] = (real_t)ct_keys_lambda(k);
    memset(info, 0, sizeof *info);
    return cm_flow_init(f, prm, (real_t)k->phys.ph, lam, info);
}

int ct_steady_init(const ct_io *io, const ct_keyset *k,
                   const cm_flow_params *prm, cm_flow *f, cm_flow_info *info)
{
    const int rc = ct_steady_solve(k, prm, f, info);
    if (rc == CM_ERR_NO_CONVERGENCE || rc == CM_ERR_NO_STEADY_FLOW) {
        ct_run_flow_error(io, rc, k->phys.ph, (double)f->ph_reached);
        return CT_EXIT_FAIL;
    }
    if (rc != CM_OK) {
        ct_errorf(io, "2D solver refused the parameter set");
        return CT_EXIT_USAGE;
    }
    return 0;
}

int ct_run_init_error(const ct_io *io, int code, const cm_model_params *prm,
                      const char *ph0_key, double ph0, double ph_reached)
{
    const char *fw = cm_param_name(code);
    if (code == CM_ERR_NO_CONVERGENCE || code == CM_ERR_NO_STEADY_FLOW) {
        ct_run_flow_error(io, code, ph0, ph_reached);
        return CT_EXIT_FAIL;
    }
    if (code == CM_ERR_DT) {
        ct_errorf(io, "bad value for 'dt': '%.10g' (beyond the advective "
                      "limit: Courant number above %.3g = cfl_max x %d "
                      "sub-steps of the size update at the initial state)",
                  (double)prm->dt,
                  (double)prm->cfl_max * CM_SIZE_MAX_SUBSTEPS,
                  CM_SIZE_MAX_SUBSTEPS);
    } else if (strcmp(fw, "ph0") == 0) {
        ct_errorf(io, "bad value for '%s': '%.10g' (initial p_h must be in "
                      "[0, bound (19)) for these angles)",
                  ph0_key, ph0);
    } else if (*fw != '\0') {
        ct_errorf(io, "bad parameter '%s' (model init refused it: %s)",
                  ct_keys_cli_name(fw), cm_strerror(code));
    } else {
        ct_errorf(io, "model init failed: %s (code %d)", cm_strerror(code),
                  code);
    }
    return CT_EXIT_USAGE;
}

/* ---- per-stroke lines and progress ------------------------------------------- */
static void stroke_reset(ct_run_stats *st)
{
    st->s_ticks = st->s_acc = 0;
    st->s_rej = st->s_deg = 0;
    st->s_phmin = st->s_phmax = 0.0;
    st->s_q = st->s_u = st->s_lam = st->s_flux = 0.0;
}

static void stroke_add(ct_run_stats *st, const cm_outputs *o)
{
    double ph = (double)o->ph;
    st->s_ticks++;
    if (o->status == CM_STEP_REJECTED) {
        st->s_rej++;
        return;
    }
    st->s_deg += o->status == CM_STEP_DEGRADED;
    if (st->s_acc == 0 || ph < st->s_phmin)
        st->s_phmin = ph;
    if (st->s_acc == 0 || ph > st->s_phmax)
        st->s_phmax = ph;
    st->s_acc++;
    st->s_q += (double)o->Q_out;
    st->s_u += (double)o->mean_speed;
    st->s_lam += (double)o->lambda_out;
    st->s_flux += (double)o->lambda_out_flux;
}

static void stroke_line(ct_runner *r, double t)
{
    ct_run_stats *st = &r->st;
    double a = st->s_acc > 0 ? 1.0 / (double)st->s_acc : NAN;
    st->stroke++;
    if (r->lines)
        (void)fprintf(r->lines,
                      "stroke %4d  t %8.2f  p_h %.4f..%.4f  Q_out %.6f  "
                      "M|u| %.5f  M(lam_out) %.6f  lam_flux %.6f  "
                      "ok %d degraded %u rejected %u\n",
                      st->stroke, t, st->s_phmin, st->s_phmax, st->s_q * a,
                      st->s_u * a, st->s_lam * a, st->s_flux * a,
                      st->s_acc - (int)st->s_deg, st->s_deg, st->s_rej);
    stroke_reset(st);
}

static void progress(ct_runner *r, int k)
{
    int pct = 0;
    if (!r->progress || r->total < PROGRESS_MIN_TICKS)
        return;
    pct = (int)((100L * k) / r->total);
    if (pct < r->next_pct)
        return;
    (void)fprintf(r->io->err ? r->io->err : stderr,
                  "crusher: %s: %3d%% (tick %d of %d, t = %.2f, %.1f s)\n",
                  r->io->cmd ? r->io->cmd : "run", pct, k, r->total,
                  (double)k * r->dt,
                  (double)(hal_time_us() - r->t0_us) * 1e-6);
    r->next_pct = (pct / 10 + 1) * 10;
}

/* ---- tick ------------------------------------------------------------------- */
void ct_run_tick(ct_runner *r, int k, double ph)
{
    cm_outputs o;
    if (k == 1)
        init_sample(r);
    (void)cm_model_step(r->m, (real_t)ph, &o);
    r->st.ticks++;
    r->st.rejected += o.status == CM_STEP_REJECTED;
    r->st.degraded += o.status == CM_STEP_DEGRADED;
    r->st.tension += o.status == CM_STEP_DEGRADED && o.tension;
    r->st.halved += o.halvings > 0;
    r->st.reduced += o.tick_kind != CM_TICK_FULL && !o.flow_skipped &&
                     o.status != CM_STEP_REJECTED;
    r->st.fallback += o.tick_kind == CM_TICK_FALLBACK && !o.flow_skipped &&
                      o.status != CM_STEP_REJECTED;
    r->st.outside += o.outside_envelope && !o.flow_skipped &&
                     o.status != CM_STEP_REJECTED;
    r->st.tainted += o.lambda_tainted && o.status != CM_STEP_REJECTED;
    if (o.halvings > r->st.halvings_max)
        r->st.halvings_max = o.halvings;
    if (o.size_substeps > r->st.substeps_max)
        r->st.substeps_max = o.size_substeps;
    r->st.clipped += o.size_clipped != 0;
    stroke_add(&r->st, &o);
    if (r->csv)
        hal_host_csv_row_grading(r->csv, &o);
    if (r->ser)
        series_add(r->ser, r->m, (double)k * r->dt, ph, &o);
    if (r->stroke_ticks > 0 && k % r->stroke_ticks == 0)
        stroke_line(r, (double)k * r->dt);
    progress(r, k);
}

void ct_run_finish(ct_runner *r)
{
    if (r->st.s_ticks > 0)
        stroke_line(r, (double)r->st.ticks * r->dt);
}

const char *ct_run_status(const ct_run_stats *st)
{
    if (st->rejected > 0)
        return "rejected";
    return st->degraded > 0 ? "degraded" : "ok";
}

void ct_run_plant(const ct_runner *r, const cm_outputs *o,
                  cm_plant_outputs *po)
{
    const cm_plant pl = {(real_t)(r->gap_m > 0.0 ? r->gap_m : 0.2),
                         (real_t)1600.0, (real_t)1.0, (real_t)9.81};
    memset(po, 0, sizeof *po);
    (void)cm_to_plant(&pl, o, po);
}

/* run --estimate's fields: the half mesh's M2 means, Q_out's estimated
 * error in % of M2_Q_out, and the extrapolated M2 means (null without a
 * window or a companion). */
static void json_estimate(ct_json *j, const cm_outputs *o,
                          const cm_outputs *h, int windowed)
{
    const int ok = windowed && h->m2_count > 0 && o->m2_Q_out != 0;
    const double q = (double)o->m2_Q_out, qh = (double)h->m2_Q_out;
    ct_json_num(j, "M2_Q_out_half", ok ? qh : NAN);
    ct_json_num(j, "Q_out_err_est", ok ? ct_richardson_pct(q, qh) : NAN);
    ct_json_num(j, "M2_Q_out_extrap", ok ? ct_richardson(q, qh) : NAN);
    ct_json_num(j, "M2_mean_speed_extrap",
                ok ? (double)o->m2_mean_speed * ct_richardson_ratio(q, qh)
                   : NAN);
    ct_json_num(j, "M2_lambda_out_flux_extrap",
                ok ? ct_richardson((double)o->m2_lambda_out_flux,
                                   (double)h->m2_lambda_out_flux)
                   : NAN);
}

void ct_run_json(FILE *f, const ct_runner *r, const char *key, double value)
{
    const cm_outputs *o = &r->m->out;
    const int empty = o->m2_count <= 0;
    cm_plant_outputs po;
    ct_json j;
    ct_run_plant(r, o, &po);
    ct_json_begin(&j, f);
    if (key) {
        ct_json_str(&j, "key", key);
        ct_json_num(&j, "value", value);
    }
    ct_json_num(&j, "M2_lambda_out", empty ? NAN : (double)o->m2_lambda_out);
    ct_json_num(&j, "M2_lambda_out_consistency",
                empty ? NAN : (double)o->m2_lambda_out_consistency);
    ct_json_num(&j, "M2_lambda_out_flux",
                empty ? NAN : (double)o->m2_lambda_out_flux);
    ct_json_num(&j, "M2_mean_speed", empty ? NAN : (double)o->m2_mean_speed);
    ct_json_num(&j, "M2_speed_consistency",
                empty ? NAN : (double)o->m2_speed_consistency);
    ct_json_num(&j, "M2_Q_out", empty ? NAN : (double)o->m2_Q_out);
    if (o->grading_k > 0) { /* the product grading, in mm (docs/grading.md) */
        ct_json_int(&j, "grading_classes", (long)o->grading_k);
        ct_json_num(&j, "M2_P10", empty ? NAN : (double)po.m2_p10_mm);
        ct_json_num(&j, "M2_P50", empty ? NAN : (double)po.m2_p50_mm);
        ct_json_num(&j, "M2_P80", empty ? NAN : (double)po.m2_p80_mm);
        ct_json_num(&j, "F80", (double)po.f80_mm);
        ct_json_num(&j, "M2_reduction_ratio",
                    empty ? NAN : (double)po.m2_reduction_ratio);
    }
    ct_json_int(&j, "ticks", (long)r->st.ticks);
    ct_json_int(&j, "rejected", (long)r->st.rejected);
    ct_json_int(&j, "degraded", (long)r->st.degraded);
    ct_json_int(&j, "tension", (long)r->st.tension);
    ct_json_int(&j, "not_ok_flow", (long)o->fail_total);
    ct_json_int(&j, "halved_ticks", (long)r->st.halved);
    ct_json_int(&j, "halvings_max", (long)r->st.halvings_max);
    ct_json_str(&j, "tick", r->m->rom.b != NULL ? "reduced" : "full");
    ct_json_int(&j, "reduced_ticks", (long)r->st.reduced);
    ct_json_int(&j, "fallback_ticks", (long)r->st.fallback);
    ct_json_int(&j, "outside_envelope_ticks", (long)r->st.outside);
    ct_json_int(&j, "lambda_tainted_ticks", (long)r->st.tainted);
    if (r->half != NULL) /* run --estimate (docs/reference.md) */
        json_estimate(&j, o, &r->half->out, !empty);
    ct_json_int(&j, "substeps_max", (long)r->st.substeps_max);
    ct_json_int(&j, "clipped_ticks", (long)r->st.clipped);
    ct_json_str(&j, "status", ct_run_status(&r->st));
    ct_json_end(&j);
}

/* ---- save / restore --------------------------------------------------------- */
void ct_run_save(const ct_runner *r)
{
    memcpy(&g_saved, r->m, sizeof g_saved);
    g_saved_stats = r->st;
}

void ct_run_restore(ct_runner *r)
{
    memcpy(r->m, &g_saved, sizeof g_saved);
    r->st = g_saved_stats;
}
