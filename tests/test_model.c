/* test_model.c - the step-per-tick soft-sensor API (issue 4). */
#include "test_util.h"

#include "lib_int.h"

#include <string.h>

static cm_model model, copy, other;

static real_t stroke(real_t p_high, double t)
{
    return cm_stroke_ph((real_t)0.7, p_high, (real_t)1.0, (real_t)t);
}

static int outputs_finite(const cm_outputs *o)
{
    const real_t v[] = {o->t, o->ph, o->residual, o->Q_out, o->mean_speed,
                        o->speed_consistency, o->outlet_mean_speed,
                        o->lambda_out, o->lambda_out_consistency,
                        o->lambda_out_flux, o->slip_base, o->slip_top,
                        o->m2_Q_out, o->m2_mean_speed, o->m2_lambda_out};
    for (size_t k = 0; k < sizeof v / sizeof v[0]; k++) {
        if (!isfinite(v[k])) {
            return 0;
        }
    }
    for (int i = 0; i < CM_REF_POINTS; i++) {
        if (!isfinite(o->p_ref[i]) || !isfinite(o->lambda_ref[i])) {
            return 0;
        }
    }
    return 1;
}

static void run_ticks(cm_model *m, int n, real_t p_high)
{
    cm_outputs o;
    for (int k = 0; k < n; k++) {
        double t = (double)(m->out.t + m->prm.dt);
        assert_int_equal(cm_model_step(m, stroke(p_high, t), &o), CM_OK);
        assert_true(outputs_finite(&o));
    }
}

/* Bad samples are rejected and leave the state exactly as it was; the
 * next valid sample proceeds as if the bad ones never came. */
static void test_reject_leaves_state_untouched(void **state)
{
    (void)state;
    cm_model_params prm = small_params();
    cm_outputs o, o2;
    assert_int_equal(cm_model_init(&model, &prm, (real_t)0.7), CM_OK);
    run_ticks(&model, 5, (real_t)1.2);
    memcpy(&copy, &model, sizeof model);
    const real_t bad[] = {(real_t)NAN, (real_t)INFINITY, (real_t)-INFINITY,
                          (real_t)-0.1, model.ph_hi, model.ph_hi + 1};
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        assert_int_equal(cm_model_step(&model, bad[k], &o), CM_ERR_SAMPLE);
        assert_int_equal(o.status, CM_STEP_REJECTED);
        assert_true(outputs_finite(&o) || !isfinite(o.ph));
        assert_int_equal(memcmp(&copy, &model, sizeof model), 0);
    }
    assert_int_equal(cm_model_step(&model, (real_t)0.9, &o), CM_OK);
    assert_int_equal(cm_model_step(&copy, (real_t)0.9, &o2), CM_OK);
    assert_int_equal(o.status, CM_STEP_OK);
    assert_true(o.Q_out == o2.Q_out && o.lambda_out == o2.lambda_out);
    assert_int_equal(o.ticks, 6);
}

/* Above the 1D locking bound (19) the 2D channel still flows (p_step
 * drives it): such a sample is a reading, so the tick runs, the clock
 * and the size field advance, and Q_out falls as p_h rises.  Samples at
 * or above CM_PH_SAMPLE_FACTOR times the bound are refused (above). */
static void test_sample_above_bound_19(void **state)
{
    (void)state;
    cm_model_params prm = small_params();
    cm_outputs o1, o2;
    real_t lo, hi19, hi;
    cm_ph_bounds(prm.flow.theta, prm.flow.rheo.zeta_s, prm.flow.rheo.zeta_2,
                 &lo, &hi19);
    assert_int_equal(cm_model_init(&model, &prm, (real_t)0.7), CM_OK);
    assert_int_equal(cm_model_sample_bounds(&model, &lo, &hi), CM_OK);
    assert_true(hi == CM_PH_SAMPLE_FACTOR * hi19);
    run_ticks(&model, 5, (real_t)1.2);
    const real_t lam0 = model.out.lambda_out;
    assert_int_equal(cm_model_step(&model, (real_t)0.95 * hi19, &o1), CM_OK);
    assert_int_equal(cm_model_step(&model, (real_t)1.5 * hi19, &o2), CM_OK);
    assert_int_equal(o2.ticks, 7);
    assert_true(outputs_finite(&o2));
    assert_true(o2.Q_out > CM_R(0.0) && o2.Q_out < o1.Q_out);
    assert_true(o2.lambda_out != lam0); /* the size field moved on */
}

/* Two runs from the same inputs are bit-identical. */
static void test_determinism(void **state)
{
    (void)state;
    cm_model_params prm = small_params();
    assert_int_equal(cm_model_init(&model, &prm, (real_t)0.7), CM_OK);
    assert_int_equal(cm_model_init(&other, &prm, (real_t)0.7), CM_OK);
    run_ticks(&model, 40, (real_t)1.2);
    run_ticks(&other, 40, (real_t)1.2);
    int n = model.flow.mesh.nnode;
    assert_int_equal(memcmp(model.flow.st.q, other.flow.st.q,
                            sizeof(real_t) * 3 * (size_t)n), 0);
    assert_int_equal(memcmp(model.flow.lambda, other.flow.lambda,
                            sizeof(real_t) * (size_t)n), 0);
    assert_true(model.out.Q_out == other.out.Q_out);
    assert_true(model.out.lambda_out_flux == other.out.lambda_out_flux);
    assert_true(model.out.speed_consistency == other.out.speed_consistency);
}

/* A Newton budget too small to converge: degraded, never NaN. */
static void test_degraded_is_finite(void **state)
{
    (void)state;
    cm_model_params prm = small_params();
    prm.flow.newton_iters = 1;
    prm.flow.tol = (real_t)1e-16;  /* the table's smallest tolerances: */
    prm.flow.tick_tol = (real_t)1e-16;  /* no tick can be ok */
    assert_int_equal(cm_model_init(&model, &prm, (real_t)0.7), CM_OK);
    cm_outputs o;
    for (int k = 1; k <= 20; k++) {
        assert_int_equal(cm_model_step(&model, stroke((real_t)1.4, 0.05 * k), &o), CM_OK);
        assert_int_equal(o.status, CM_STEP_DEGRADED);
        assert_true(outputs_finite(&o));
    }
}

/* A solve that diverges (here a test-hook body force that turns NaN)
 * keeps the last good flow state to the byte, publishes the last good flow
 * outputs, flags the tick and counts the failure run; the next good
 * sample recovers. */
static int g_poison;
static void poison_body(const void *ctx, real_t x, real_t y, real_t f[2])
{
    (void)ctx;
    (void)x;
    (void)y;
    f[0] = g_poison ? (real_t)NAN : (real_t)0.0;
    f[1] = (real_t)0.0;
}

static void test_diverged_tick_holds_last_good_state(void **state)
{
    (void)state;
    static const cm_flow_hook hook = {0, 0, poison_body, NULL, NULL};
    cm_model_params prm = small_params();
    cm_outputs o;
    g_poison = 0;
    prm.flow.hook = &hook;
    assert_int_equal(cm_model_init(&model, &prm, (real_t)0.7), CM_OK);
    run_ticks(&model, 5, (real_t)1.2);
    const cm_flow_state good = model.flow.st;
    const cm_outputs last = model.out;
    g_poison = 1;
    for (unsigned k = 1; k <= 3; k++) {
        real_t ph = stroke((real_t)1.2, (double)(model.out.t + model.prm.dt));
        assert_int_equal(cm_model_step(&model, ph, &o), CM_OK);
        assert_int_equal(o.status, CM_STEP_DEGRADED);
        assert_int_equal(o.flow_held, 1);
        assert_int_equal(o.fail_run, k);
        assert_true(outputs_finite(&o));
        assert_true(o.Q_out == last.Q_out && o.mean_speed == last.mean_speed);
        assert_int_equal(memcmp(&good, &model.flow.st, sizeof good), 0);
    }
    g_poison = 0;
    run_ticks(&model, 1, (real_t)1.2);
    assert_int_equal(model.out.status, CM_STEP_OK);
    assert_int_equal(model.out.fail_run, 0);
    assert_int_equal(model.out.fail_total, 3);
}

/* A run of held ticks resumes its Newton iteration: one iteration per
 * tick cannot reach p_h = 1.7 from 0.7 in one tick, and every held tick
 * that restarted from the last good state would fail the same way at
 * the same sample; resumed, the ticks converge to a cold init there.  A
 * single spike is not followed. */
static void test_held_ticks_resume(void **state)
{
    (void)state;
    cm_model_params prm = small_params();
    prm.flow.newton_iters = 1;
    prm.flow.rescue_iters = 0; /* one iteration per tick, whatever it ends */
    prm.crush.delta = (real_t)0.0; /* lambda stays h_out: one flow state */
    prm.flow.tick_tol = (real_t)TOL(1e-9, 1e-4); /* ok = converged, not just close */
    assert_int_equal(cm_model_init(&other, &prm, (real_t)1.7), CM_OK);
    assert_int_equal(cm_model_init(&model, &prm, (real_t)0.7), CM_OK);
    cm_outputs o;
    /* a one-tick spike is not followed: back at 0.7, the next tick starts
     * from the last good state (nearer in p_h than the held iterate) */
    const real_t q0 = model.out.Q_out;
    assert_int_equal(cm_model_step(&model, (real_t)1.7, &o), CM_OK);
    assert_int_equal(o.flow_held, 1);
    assert_int_equal(cm_model_step(&model, (real_t)0.7, &o), CM_OK);
    assert_int_equal(o.status, CM_STEP_OK);
    assert_rel_near(o.Q_out, q0, TOL(1e-9, 1e-4), 0);
    int held = 0;
    int k = 0;
    do {
        assert_int_equal(cm_model_step(&model, (real_t)1.7, &o), CM_OK);
        assert_true(outputs_finite(&o));
        held += o.flow_held;
        k++;
    } while (o.status != CM_STEP_OK && k < 20);
    print_message("0.7 -> 1.7 at one iteration a tick: %d held, ok at tick "
                  "%d\n", held, k);
    assert_true(held >= 1);
    assert_int_equal(o.status, CM_STEP_OK);
    assert_rel_near(o.Q_out, other.out.Q_out, TOL(1e-6, 1e-3), 0);
}

/* Smallest nodal pressure of the model's flow state (read directly). */
static real_t state_p_min(const cm_model *m)
{
    real_t pm = (real_t)1e30;
    for (int k = 0; k < m->flow.mesh.nnode; k++) {
        real_t p = m->flow.st.q[3 * k + 2];
        pm = p < pm ? p : pm;
    }
    return pm;
}

/* A state with p < 0 somewhere lies outside the model (paper sec. 6; the
 * floor of sqrt(p) was active): the tick is flagged `tension`, is not ok
 * although its solve converged, and counts into the failure run.  The
 * reference channel at p_h = 0.44 (just above its runaway near 0.42) has
 * p < 0 near the outlet on the firmware mesh; at 0.7 it has none. */
static void test_tension_flagged(void **state)
{
    (void)state;
    cm_model_params prm;
    cm_model_default_params(&prm);
    prm.crush.delta = (real_t)0.0; /* one flow state per p_h */
    cm_outputs o;
    assert_int_equal(cm_model_init(&model, &prm, (real_t)0.44), CM_OK);
    print_message("p_h 0.44: nodal p_min %.4g, tension %d\n",
                  (double)state_p_min(&model), model.out.tension);
    assert_true(state_p_min(&model) < (real_t)0.0);
    assert_int_equal(model.out.tension, 1);
    assert_int_equal(model.out.flow_ok, 1);
    assert_int_equal(model.out.status, CM_STEP_DEGRADED);
    /* up to 0.7 in steps, then at 0.7 until the model leaves tension: the
     * first ticks are held (the state they start from is in tension), and
     * with the tick's halving budget (CM_FLOW_TICK_HALVINGS) it takes 7
     * ticks, 3 before the budget; a run of 12 is a model that is stuck */
    int held = 0;
    for (int k = 0; k < 12 && (k < 6 || o.tension || !o.flow_ok); k++) {
        real_t ph = (real_t)(0.44 + 0.05 * (k + 1));
        assert_int_equal(cm_model_step(&model, ph > 0.7 ? (real_t)0.7 : ph, &o),
                         CM_OK);
        held += o.flow_held;
        assert_true(o.halvings <= CM_FLOW_TICK_HALVINGS);
    }
    print_message("p_h 0.7: nodal p_min %.4g, tension %d, %d held ticks\n",
                  (double)state_p_min(&model), o.tension, held);
    assert_true(held > 0 && held < 12);
    assert_true(state_p_min(&model) > (real_t)0.0);
    assert_int_equal(o.tension, 0);
    assert_int_equal(o.status, CM_STEP_OK);
    assert_int_equal(o.fail_run, 0);
    const unsigned before = o.fail_total;
    for (int k = 0; k < 6; k++) { /* and back down to 0.44 */
        real_t ph = (real_t)(0.7 - 0.05 * (k + 1));
        assert_int_equal(cm_model_step(&model, ph < 0.44 ? (real_t)0.44 : ph, &o),
                         CM_OK);
    }
    for (int k = 0; k < 10 && !o.flow_ok; k++) { /* the sample repeats */
        assert_int_equal(cm_model_step(&model, (real_t)0.44, &o), CM_OK);
    }
    print_message("back at p_h %.3g: p_min %.4g, tension %d, flow_ok %d, "
                  "held %d, residual %.3g\n", (double)o.ph,
                  (double)state_p_min(&model), o.tension, o.flow_ok,
                  o.flow_held, (double)o.residual);
    assert_int_equal(o.tension, 1);
    assert_int_equal(o.flow_ok, 1);
    assert_int_equal(o.status, CM_STEP_DEGRADED);
    assert_true(o.fail_run >= 1 && o.fail_total > before);
    assert_true(outputs_finite(&o));
}

/* The flux-weighted outlet size weights by the outflow max(u.n, 0), so it
 * is a convex combination of the outlet sizes even where part of the
 * outlet flows back in (a state a stalled solve can leave: it published
 * -0.016 in `make stress` seed 269 before).  Here the reference run's
 * state gets a backflow on the upper half of the outlet; the signed
 * weight u.n, recomputed on the same state, leaves the bounds.  The state
 * is that of the 3-bubble pair with 3 x 3 points, on which the negative
 * control was built (with the rotated pair the signed mean of this
 * perturbation happens to stay inside the bounds). */
static cm_flow g_flow_copy;

static void test_flux_weighted_size_bounded(void **state)
{
    (void)state;
    cm_model_params prm = small_params();
    prm.flow.ny = 4;
    prm.flow.bubbles = 3;
    prm.flow.quad = 3;
    assert_int_equal(cm_model_init(&model, &prm, (real_t)0.7), CM_OK);
    run_ticks(&model, 40, (real_t)1.2); /* crushing: lambda varies */
    g_flow_copy = model.flow;
    cm_flow *f = &g_flow_copy;
    const int ny = f->mesh.ny;
    double lo = 1e300, hi = -1e300, il = 0.0, iw = 0.0;
    for (int j = 0; j <= ny; j++) {
        const int k = CM_FLOW_NODE(ny, 0, j);
        if (2 * j > ny) {
            f->st.q[3 * k] *= (real_t)-0.9; /* u.n = -u: flowing back in */
        }
        const double l = (double)f->lambda[k];
        lo = l < lo ? l : lo;
        hi = l > hi ? l : hi;
    }
    for (int j = 0; j < ny; j++) { /* signed weights, trapezoid rule */
        const int k = CM_FLOW_NODE(ny, 0, j);
        const double dy = (double)(f->mesh.y[k + 1] - f->mesh.y[k]);
        const double w0 = -(double)f->st.q[3 * k];
        const double w1 = -(double)f->st.q[3 * (k + 1)];
        il += dy * ((double)f->lambda[k] * w0 + (double)f->lambda[k + 1] * w1) / 2;
        iw += dy * (w0 + w1) / 2;
    }
    cm_outputs o;
    cm__outlet_stats(f, &o, 1);
    const double fl = (double)o.lambda_out_flux, sm = il / iw;
    print_message("outlet sizes [%.9f, %.9f]: flux-weighted %.9f, signed "
                  "weights %.9f\n", lo, hi, fl, sm);
    assert_true(lo < hi);
    assert_true(fl >= lo * (1 - 1e-12) && fl <= hi * (1 + 1e-12));
    assert_true(sm < lo || sm > hi); /* the control leaves the bounds */
    /* a uniform outlet size is its own mean, to the bit: the means are
     * held within the nodal range, which rounding alone leaves (stress
     * seed 676 in float published 1.7e-7 above h_out) */
    static const double sizes[] = {0.0880085, 0.1, 0.0593906, 0.3, 1e-3};
    for (size_t s = 0; s < sizeof sizes / sizeof sizes[0]; s++) {
        for (int k = 0; k < cm_flow_node_count(f); k++) {
            f->lambda[k] = (real_t)sizes[s];
        }
        cm__outlet_stats(f, &o, 1);
        assert_true(o.lambda_out == (real_t)sizes[s]);
        assert_true(o.lambda_out_flux == (real_t)sizes[s]);
    }
}

/* Skips: delta = 0 skips lambda (exactly: the update would return the
 * inflow value everywhere); a repeated sample with lambda unchanged skips
 * the flow solve, and re-solving gives the same result. */
static void test_skips_leave_results_unchanged(void **state)
{
    (void)state;
    cm_model_params prm = small_params();
    prm.crush.delta = 0;
    /* 3 iterations take the tick to round-off, so that the forced re-solve
     * below has nothing left to change (2 leave ~1e-5 in Q_out) */
    prm.flow.newton_iters = 3;
    cm_outputs o1, o2;
    cm_flow_info info;
    assert_int_equal(cm_model_init(&model, &prm, (real_t)0.9), CM_OK);
    assert_int_equal(cm_model_step(&model, (real_t)0.95, &o1), CM_OK);
    assert_int_equal(o1.size_skipped, 1);
    assert_int_equal(o1.flow_skipped, 0);
    /* what the skipped lambda update would have produced */
    assert_int_equal(cm_size_step(&model.grid, &model.prm.crush,
                                  model.flow.st.q, model.prm.dt,
                                  model.flow.lambda, model.lam_new), CM_OK);
    for (int k = 0; k < model.flow.mesh.nnode; k++) {
        assert_true(model.lam_new[k] == model.flow.lambda[k]);
    }
    memcpy(&copy, &model, sizeof model);
    assert_int_equal(cm_model_step(&model, (real_t)0.95, &o2), CM_OK);
    assert_int_equal(o2.flow_skipped, 1);
    assert_true(o2.Q_out == o1.Q_out && o2.mean_speed == o1.mean_speed);
    /* forcing the solve on the copy changes nothing beyond round-off */
    assert_int_equal(cm_flow_solve(&copy.flow, (real_t)0.95, &info), CM_OK);
    assert_rel_near(info.Q_out, o1.Q_out, TOL(1e-10, 1e-4), 0.0);
    /* diagnostics switched off: the other outputs are unchanged */
    cm_model_params lean = prm;
    lean.ref_points = 0;
    lean.consistency = 0;
    assert_int_equal(cm_model_init(&other, &lean, (real_t)0.9), CM_OK);
    assert_int_equal(cm_model_step(&other, (real_t)0.95, &o2), CM_OK);
    assert_true(o2.Q_out == o1.Q_out && o2.mean_speed == o1.mean_speed &&
                o2.lambda_out == o1.lambda_out);
    assert_true(o2.speed_consistency == 0 && o2.lambda_out_consistency == 0);
}

/* The lambda update's sub-steps: n = ceil(C / cfl_max) from the Courant
 * number C of the tick's own flow state, recomputed here from the nodal
 * speeds; beyond CM_SIZE_MAX_SUBSTEPS the init refuses (CM_ERR_DT) and a
 * tick runs the capacity, flagged and not ok. */
static double courant_of(const cm_model *m)
{
    double umax = 0.0, hm = 0.0;
    for (int k = 0; k < m->flow.mesh.nnode; k++) {
        double u = (double)m->flow.st.q[3 * k], v = (double)m->flow.st.q[3 * k + 1];
        umax = fmax(umax, sqrt(u * u + v * v));
    }
    for (int e = 0; e < m->flow.mesh.nelem; e++) {
        hm += (double)m->flow.mesh.he[e];
    }
    return umax * (double)m->prm.dt / (hm / m->flow.mesh.nelem);
}

static void test_size_substeps(void **state)
{
    (void)state;
    cm_model_params prm = small_params();
    cm_outputs o;
    assert_int_equal(cm_model_init(&model, &prm, (real_t)0.7), CM_OK);
    const double c0 = courant_of(&model);
    assert_true(c0 > 0.0 && c0 < 1.0);
    assert_int_equal(cm_model_step(&model, (real_t)0.7, &o), CM_OK);
    assert_int_equal(o.size_substeps, 1); /* the default scene: one step */
    /* cfl_max = C0 / 2.5: three sub-steps of Courant C0 / 3 */
    prm.cfl_max = (real_t)(c0 / 2.5);
    assert_int_equal(cm_model_init(&model, &prm, (real_t)0.7), CM_OK);
    assert_int_equal(cm_model_step(&model, (real_t)0.7, &o), CM_OK);
    double c1 = courant_of(&model);
    assert_int_equal(o.size_substeps, (int)ceil(c1 / (double)prm.cfl_max));
    assert_int_equal(o.size_clipped, 0);
    assert_int_equal(o.status, CM_STEP_OK);
    /* beyond the capacity at the initial state: refused.  dt is scaled
     * (the init's state does not depend on it, its Courant number is
     * proportional to it), so cfl_max stays inside its range */
    prm = small_params();
    const double dt0 = (double)prm.dt, cfl = (double)prm.cfl_max;
    prm.dt = (real_t)(dt0 * cfl * (CM_SIZE_MAX_SUBSTEPS + 0.5) / c0);
    assert_int_equal(cm_model_init(&model, &prm, (real_t)0.7), CM_ERR_DT);
    /* just within it at init, beyond it once p_h falls (faster flow) */
    prm.dt = (real_t)(dt0 * cfl * (CM_SIZE_MAX_SUBSTEPS - 0.25) / c0);
    assert_int_equal(cm_model_init(&model, &prm, (real_t)0.7), CM_OK);
    assert_int_equal(cm_model_step(&model, (real_t)0.5, &o), CM_OK);
    c1 = courant_of(&model);
    assert_true(c1 > CM_SIZE_MAX_SUBSTEPS * (double)prm.cfl_max);
    assert_int_equal(o.size_substeps, CM_SIZE_MAX_SUBSTEPS);
    assert_int_equal(o.size_clipped, 1);
    assert_int_equal(o.status, CM_STEP_DEGRADED);
    assert_true(o.fail_run == 1u);
    /* and set_dt checks the same bound at the current state */
    assert_int_equal(cm_model_set_dt(&model, (real_t)(2.0 * (double)prm.dt)),
                     CM_ERR_DT);
}

static void test_bad_init_names_parameter(void **state)
{
    (void)state;
    cm_model_params prm = small_params();
    prm.crush.T_c = -1;
    int rc = cm_model_init(&model, &prm, (real_t)0.7);
    assert_int_equal(rc, CM_ERR_PARAM_BASE - CM_PAR_T_C);
    assert_string_equal(cm_param_name(rc), "T_c");
    prm = small_params();
    prm.flow.nx = CM_MAX_NX + 1;
    rc = cm_model_init(&model, &prm, (real_t)0.7);
    assert_string_equal(cm_param_name(rc), "nx");
    prm = small_params();
    prm.dt = (real_t)1e3; /* material would cross many cells per step */
    assert_int_equal(cm_model_init(&model, &prm, (real_t)0.7), CM_ERR_DT);
    prm = small_params();
    assert_int_equal(cm_model_init(&model, &prm, (real_t)NAN),
                     CM_ERR_PARAM_BASE - CM_PAR_PH0);
    cm_outputs o;
    model.ready = 0;
    assert_int_equal(cm_model_step(&model, (real_t)0.7, &o), CM_ERR_NOT_READY);
}

/* Plant units: Q_out sqrt(g h^3) width rho_bulk, in t/h; lambda h in mm
 * (rho_bulk = kappa rho_solid: 0.7 * 2660; tests/test_api.c has more). */
static void test_plant_units(void **state)
{
    (void)state;
    cm_outputs o;
    memset(&o, 0, sizeof o);
    o.Q_out = (real_t)0.2;
    o.lambda_out_flux = (real_t)0.04;
    o.mean_speed = (real_t)0.3;
    o.t = (real_t)10;
    cm_plant pl = {(real_t)0.25, (real_t)(0.7 * 2660), (real_t)0.25,
                   (real_t)9.8};
    cm_plant_outputs po;
    assert_int_equal(cm_to_plant(&pl, &o, &po), CM_OK);
    double q = 0.2 * sqrt(9.8 * pow(0.25, 5.0)); /* m^3/s, width = h */
    assert_rel_near(po.throughput_tph, q * 0.7 * 2660 * 3.6, TOL(1e-12, 1e-5),
                    0.0);
    assert_rel_near(po.size_mm, 10.0, TOL(1e-12, 1e-5), 0.0);
    assert_rel_near(po.speed_mps, 0.3 * sqrt(9.8 * 0.25), TOL(1e-12, 1e-5), 0.0);
    assert_rel_near(po.t_s, 10 * sqrt(0.25 / 9.8), TOL(1e-12, 1e-5), 0.0);
    pl.h = 0;
    assert_int_equal(cm_to_plant(&pl, &o, &po), CM_ERR_ARG);
}

/* Largest nodal lambda must not exceed the initial/inflow value, and
 * lambda stays positive, at every tick. */
static void check_lambda_bounds(const cm_model *m)
{
    real_t hi = m->prm.crush.lambda_in > m->prm.flow.channel.h_out
                    ? m->prm.crush.lambda_in
                    : m->prm.flow.channel.h_out;
    for (int k = 0; k < m->flow.mesh.nnode; k++) {
        assert_true(m->flow.lambda[k] > 0 && m->flow.lambda[k] <= hi);
    }
}

static void run_checked(cm_model *m, double t_end, real_t p_high)
{
    cm_outputs o;
    while ((double)m->out.t + 0.5 * (double)m->prm.dt < t_end) {
        double t = (double)(m->out.t + m->prm.dt);
        assert_int_equal(cm_model_step(m, stroke(p_high, t), &o), CM_OK);
        assert_true(outputs_finite(&o));
        check_lambda_bounds(m);
    }
}

/* The reference scene (docs/scenes/reference.ini defaults), the paper's
 * sweep protocol for p_high (sec. 5.2): reference to t = 50, continue
 * with p_high to 75, M_2 over [59, 75]. */
static void test_reference_run_and_ph_high_trend(void **state)
{
    (void)state;
    cm_model_params prm;
    cm_model_default_params(&prm);
    assert_int_equal(cm_model_init(&model, &prm, stroke((real_t)1.2, 0.0)), CM_OK);
    run_checked(&model, 50.0, (real_t)1.2);
    memcpy(&copy, &model, sizeof model);
    run_checked(&model, 75.0, (real_t)1.2);
    const cm_outputs *o = &model.out;
    print_message("reference: M2 M(lambda_out)=%.5f flux=%.5f sd=%.6f "
                  "M(|u|)=%.4f sd=%.4f Q_out=%.4f (n=%d)\n",
                  (double)o->m2_lambda_out, (double)o->m2_lambda_out_flux,
                  (double)o->m2_lambda_out_consistency,
                  (double)o->m2_mean_speed, (double)o->m2_speed_consistency,
                  (double)o->m2_Q_out, o->m2_count);
    /* documented physical ranges (docs/results.md) */
    assert_int_equal(o->m2_count, 321);
    assert_true(o->m2_lambda_out > 0.001 && o->m2_lambda_out < 0.1);
    assert_true(o->m2_mean_speed > 0.005 && o->m2_mean_speed < 1.0);
    assert_true(o->m2_Q_out > 0.001 && o->m2_Q_out < 1.0);
    assert_true(o->m2_lambda_out_consistency >= 0 &&
                o->m2_lambda_out_consistency < o->m2_lambda_out);
    double prev = 1e300;
    for (int k = 0; k < 5; k++) {
        real_t ph = (real_t)(1.0 + 0.1 * k);
        memcpy(&other, &copy, sizeof copy);
        run_checked(&other, 75.0, ph);
        print_message("p_high=%.1f: M2 M(lambda_out)=%.6f M(|u|)=%.5f\n",
                      (double)ph, (double)other.out.m2_lambda_out,
                      (double)other.out.m2_mean_speed);
        assert_true((double)other.out.m2_lambda_out < prev);
        prev = (double)other.out.m2_lambda_out;
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_reject_leaves_state_untouched),
        cmocka_unit_test(test_sample_above_bound_19),
        cmocka_unit_test(test_determinism),
        cmocka_unit_test(test_degraded_is_finite),
        cmocka_unit_test(test_skips_leave_results_unchanged),
        cmocka_unit_test(test_diverged_tick_holds_last_good_state),
        cmocka_unit_test(test_held_ticks_resume),
        cmocka_unit_test(test_flux_weighted_size_bounded),
        cmocka_unit_test(test_tension_flagged),
        cmocka_unit_test(test_size_substeps),
        cmocka_unit_test(test_bad_init_names_parameter),
        cmocka_unit_test(test_plant_units),
        cmocka_unit_test(test_reference_run_and_ph_high_trend),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
