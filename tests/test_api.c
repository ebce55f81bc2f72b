/* test_api.c - the live-use API (issue 9): messages, the parameter table
 * and its validators, re-init safety, getters and updaters, the hold
 * step, plant units, and the run-time ABI check. */
#include "test_util.h"

#include <string.h>

static cm_model model, copy, other;

static int param_id(int code) { return CM_ERR_PARAM_BASE - code; }

/* ---- messages ------------------------------------------------------------ */
static void test_every_code_has_a_message(void **state)
{
    (void)state;
    const int codes[] = {CM_OK,           CM_ERR_ARG,       CM_ERR_CAPACITY,
                         CM_ERR_SINGULAR, CM_ERR_SAMPLE,    CM_ERR_DT,
                         CM_ERR_NOT_READY, CM_ERR_NO_CONVERGENCE, CM_ERR_ABI,
                         CM_ERR_NO_STEADY_FLOW, 3};
    for (size_t k = 0; k < sizeof codes / sizeof codes[0]; k++) {
        const char *s = cm_strerror(codes[k]);
        assert_non_null(s);
        assert_true(strlen(s) > 1);
        assert_null(strstr(s, "unknown"));
        assert_non_null(cm_param_name(codes[k]));
    }
    for (int id = 1; id < CM_PAR_COUNT; id++) {
        const int code = CM_ERR_PARAM_BASE - id;
        const cm_param_info *p = cm_param_get(id);
        assert_non_null(p);
        assert_int_equal(p->id, id); /* rows in id order */
        assert_string_equal(cm_param_name(code), p->name);
        assert_non_null(strstr(cm_strerror(code), p->name));
        assert_true(p->lo <= p->hi);
    }
    assert_string_equal(cm_param_name(CM_ERR_DT), "dt");
    assert_string_equal(cm_param_name(CM_ERR_SAMPLE), "ph");
    assert_string_equal(cm_param_name(CM_ERR_ARG), "");
    assert_string_equal(cm_param_name(CM_OK), "");
    assert_non_null(strstr(cm_strerror(-55), "unknown"));
    assert_null(cm_param_get(0));
    assert_null(cm_param_get(CM_PAR_COUNT));
}

/* ---- the table ----------------------------------------------------------- */
/* Every real-valued struct field of the table refuses NaN, inf and
 * finite-but-absurd values; the default set passes. */
static void set_real(cm_model_params *p, int id, real_t v)
{
    switch (id) {
    case CM_PAR_THETA: p->flow.theta = v; break;
    case CM_PAR_ZETA_S: p->flow.rheo.zeta_s = v; break;
    case CM_PAR_I0: p->flow.rheo.I0 = v; break;
    case CM_PAR_KAPPA: p->flow.rheo.kappa = v; break;
    case CM_PAR_EPS: p->flow.rheo.eps = v; break;
    case CM_PAR_ZETA_W_TOP: p->flow.slip_top.zeta_w = v; break;
    case CM_PAR_U_OMEGA_TOP: p->flow.slip_top.u_omega = v; break;
    case CM_PAR_TAU_OMEGA: p->flow.slip_base.tau_omega = v; break;
    case CM_PAR_L: p->flow.channel.L = v; break;
    case CM_PAR_H_OUT: p->flow.channel.h_out = v; break;
    case CM_PAR_P_STEP: p->flow.p_step = v; break;
    case CM_PAR_TOL: p->flow.tol = v; break;
    case CM_PAR_T_C: p->crush.T_c = v; break;
    case CM_PAR_E_E: p->crush.E_e = v; break;
    case CM_PAR_LAMBDA_IN: p->crush.lambda_in = v; break;
    case CM_PAR_DT: p->dt = v; break;
    case CM_PAR_CFL_MAX: p->cfl_max = v; break;
    default: fail();
    }
}

static void test_ranges_refuse_absurd_values(void **state)
{
    (void)state;
    const int ids[] = {CM_PAR_THETA,  CM_PAR_ZETA_S,      CM_PAR_I0,
                       CM_PAR_KAPPA,  CM_PAR_EPS,         CM_PAR_ZETA_W_TOP,
                       CM_PAR_U_OMEGA_TOP, CM_PAR_TAU_OMEGA, CM_PAR_L,
                       CM_PAR_H_OUT,  CM_PAR_P_STEP,      CM_PAR_TOL,
                       CM_PAR_T_C,    CM_PAR_E_E,         CM_PAR_LAMBDA_IN,
                       CM_PAR_DT,     CM_PAR_CFL_MAX};
    const double bad[] = {NAN, INFINITY, -INFINITY, -1.0, 1e30,
                          IS_FLOAT_BUILD ? 1e-40 : 1e-310};
    cm_model_params ok = small_params();
    assert_int_equal(cm_model_check(&ok), CM_OK);
    for (size_t i = 0; i < sizeof ids / sizeof ids[0]; i++) {
        const cm_param_info *row = cm_param_get(ids[i]);
        for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
            cm_model_params p = ok;
            real_t v = (real_t)bad[k];
            if (row->lo <= v && v <= row->hi) {
                continue; /* 0 is valid for some (tau_omega, p_step) */
            }
            set_real(&p, ids[i], v);
            int rc = cm_model_check(&p);
            if (rc != CM_ERR_PARAM_BASE - ids[i]) {
                print_error("%s = %g: code %d\n", row->name, bad[k], rc);
                fail();
            }
        }
    }
    /* the ints */
    cm_model_params p = ok;
    p.flow.bubbles = 4;
    assert_int_equal(param_id(cm_model_check(&p)), CM_PAR_BUBBLES);
    p = ok;
    p.flow.quad = 1;
    assert_int_equal(param_id(cm_model_check(&p)), CM_PAR_QUAD);
    p = ok; /* 2 x 2 points leave a bubble mode of bubbles = 3 free */
    p.flow.bubbles = 3;
    p.flow.quad = 2;
    assert_int_equal(param_id(cm_model_check(&p)), CM_PAR_QUAD);
    p = ok;
    p.flow.continuation_iters = 0;
    assert_int_equal(param_id(cm_model_check(&p)), CM_PAR_CONTINUATION_ITERS);
    p = ok;
    p.ref_points = 2;
    assert_int_equal(param_id(cm_model_check(&p)), CM_PAR_REF_POINTS);
}

/* One rule per pair, one name for each failure; the same rules in every
 * validator (cm_flow_validate, cm_1d_validate, the model). */
static void test_rules_name_the_parameter(void **state)
{
    (void)state;
    cm_model_params ok = small_params(), p;
    p = ok;
    p.flow.rheo.zeta_2 = p.flow.rheo.zeta_s; /* equal: refused everywhere */
    assert_int_equal(param_id(cm_model_check(&p)), CM_PAR_ZETA_2);
    assert_int_equal(cm_flow_validate(&p.flow), CM_ERR_ARG);
    p = ok;
    p.flow.channel.tan_alpha = CM_R(-20.0); /* h(x) < 0 near the outlet */
    assert_int_equal(param_id(cm_flow_check(&p.flow)), CM_PAR_ALPHA);
    p = ok;
    p.flow.channel.tan_beta = CM_R(60.0);
    assert_int_equal(param_id(cm_flow_check(&p.flow)), CM_PAR_BETA);
    p = ok;
    p.avg_to = p.avg_from - CM_R(1.0);
    assert_int_equal(param_id(cm_model_check(&p)), CM_PAR_AVG_TO);
    p = ok;
    p.cfl_max = CM_R(0.0); /* no longer reported as "dt" */
    assert_string_equal(cm_param_name(cm_model_check(&p)), "cfl_max");
    p = ok;
    p.flow.tol = CM_R(0.0); /* no longer reported as "flow" */
    assert_string_equal(cm_param_name(cm_model_check(&p)), "tol");
    p = ok;
    p.flow.nx = CM_MAX_NX + 1;
    assert_int_equal(cm_flow_validate(&p.flow), CM_ERR_CAPACITY);
    assert_int_equal(param_id(cm_flow_check(&p.flow)), CM_PAR_NX);
    /* 1D: the table's rows, eps = 0 allowed */
    cm_1d_params q;
    memset(&q, 0, sizeof q);
    q.theta = ok.flow.theta;
    q.rheo = ok.flow.rheo;
    q.rheo.eps = CM_R(0.0);
    q.slip = ok.flow.slip_top;
    q.ph = CM_R(0.5);
    q.lambda = CM_R(0.1);
    q.n = 11;
    assert_int_equal(cm_1d_validate(&q), CM_OK);
    q.rheo.zeta_2 = q.rheo.zeta_s;
    assert_int_equal(cm_1d_validate(&q), CM_ERR_ARG);
    q.rheo = ok.flow.rheo;
    q.lambda = (real_t)(IS_FLOAT_BUILD ? 1e-40 : 1e-310);
    assert_int_equal(cm_1d_validate(&q), CM_ERR_ARG);
}

/* ---- init and re-init ----------------------------------------------------- */
static void run_ticks(cm_model *m, int n)
{
    cm_outputs o;
    for (int k = 0; k < n; k++) {
        real_t t = m->out.t + m->prm.dt;
        assert_int_equal(cm_model_step(m, cm_stroke_ph(CM_R(0.7), CM_R(1.2),
                                                       CM_R(1.0), t), &o),
                         CM_OK);
    }
}

/* A refused re-init (bad parameter, bad sample, bad ABI) leaves a running
 * model byte for byte; CM_ERR_DT resets it to not ready (documented). */
static void test_failed_reinit_leaves_model(void **state)
{
    (void)state;
    cm_model_params prm = small_params(), bad;
    assert_int_equal(cm_model_init(&model, &prm, CM_R(0.7)), CM_OK);
    run_ticks(&model, 5);
    memcpy(&copy, &model, sizeof model);
    bad = prm;
    bad.dt = CM_R(-1.0);
    assert_int_equal(cm_model_init(&model, &bad, CM_R(0.7)),
                     CM_ERR_PARAM_BASE - CM_PAR_DT);
    bad = prm;
    bad.flow.tol = (real_t)NAN;
    assert_string_equal(cm_param_name(cm_model_init(&model, &bad, CM_R(0.7))),
                        "tol");
    assert_int_equal(cm_model_init(&model, &prm, CM_R(1e9)),
                     CM_ERR_PARAM_BASE - CM_PAR_PH0);
    assert_int_equal(cm_model_init_abi(&model, &prm, CM_R(0.7),
                                       cm_abi_library(), sizeof model - 8),
                     CM_ERR_ABI);
    assert_int_equal(memcmp(&copy, &model, sizeof model), 0);
    run_ticks(&model, 1);
    assert_int_equal(model.out.ticks, 6);
    /* dt beyond the Courant limit: refused after the solve, not ready */
    bad = prm;
    bad.dt = CM_R(1e3);
    assert_int_equal(cm_model_init(&model, &bad, CM_R(0.7)), CM_ERR_DT);
    assert_false(cm_model_ready(&model));
    cm_outputs o;
    assert_int_equal(cm_model_step(&model, CM_R(0.7), &o), CM_ERR_NOT_READY);
    assert_int_equal(cm_model_step_hold(&model, CM_R(0.7), &o),
                     CM_ERR_NOT_READY);
    /* a good init starts afresh: t = 0, lambda = h_out */
    assert_int_equal(cm_model_init(&model, &prm, CM_R(0.7)), CM_OK);
    assert_int_equal(model.out.ticks, 0);
    assert_true(model.out.t == CM_R(0.0));
    assert_true(model.flow.lambda[0] == prm.flow.channel.h_out);
}

/* ---- getters and updaters ------------------------------------------------ */
static void test_getters(void **state)
{
    (void)state;
    cm_model_params prm = small_params(), got;
    real_t lo = -1, hi = -1, lo2 = -1, hi2 = -1;
    cm_outputs o;
    memset(&other, 0, sizeof other);
    assert_int_equal(cm_model_get_params(&other, &got), CM_ERR_NOT_READY);
    assert_int_equal(cm_model_sample_bounds(&other, &lo, &hi),
                     CM_ERR_NOT_READY);
    assert_int_equal(cm_model_init(&model, &prm, CM_R(0.7)), CM_OK);
    assert_int_equal(cm_model_get_params(&model, &got), CM_OK);
    assert_int_equal(memcmp(&got, &prm, sizeof prm), 0);
    assert_int_equal(cm_model_sample_bounds(&model, &lo, &hi), CM_OK);
    assert_int_equal(cm_model_params_sample_bounds(&prm, &lo2, &hi2), CM_OK);
    assert_true(lo == CM_R(0.0) && lo2 == CM_R(0.0) && hi == hi2);
    assert_true(hi == model.ph_hi);
    /* the bound is exclusive: hi is refused, just below it is not */
    assert_int_equal(cm_model_step(&model, hi, &o), CM_ERR_SAMPLE);
    assert_int_equal(cm_model_last_outputs(&model, &o), CM_OK);
    assert_int_equal(o.ticks, 0);
    assert_int_equal(cm_model_ready(NULL), 0);
}

static void test_updaters_validate_and_commit(void **state)
{
    (void)state;
    cm_model_params prm = small_params();
    cm_outputs o;
    assert_int_equal(cm_model_init(&model, &prm, CM_R(0.7)), CM_OK);
    run_ticks(&model, 3);
    memcpy(&copy, &model, sizeof model);
    /* refused: nothing changes */
    assert_int_equal(cm_model_set_dt(&model, CM_R(0.0)),
                     CM_ERR_PARAM_BASE - CM_PAR_DT);
    assert_int_equal(cm_model_set_dt(&model, CM_R(1e3)), CM_ERR_DT);
    assert_int_equal(cm_model_set_lambda_in(&model, CM_R(2.0)),
                     CM_ERR_PARAM_BASE - CM_PAR_LAMBDA_IN);
    assert_int_equal(cm_model_set_window(&model, CM_R(5.0), CM_R(4.0)),
                     CM_ERR_PARAM_BASE - CM_PAR_AVG_TO);
    assert_int_equal(cm_model_set_newton_iters(&model, 0),
                     CM_ERR_PARAM_BASE - CM_PAR_NEWTON_ITERS);
    assert_int_equal(cm_model_set_rescue_iters(&model, CM_FLOW_MAX_RESCUE + 1),
                     CM_ERR_PARAM_BASE - CM_PAR_RESCUE_ITERS);
    assert_int_equal(memcmp(&copy, &model, sizeof model), 0);
    /* accepted */
    assert_int_equal(cm_model_set_dt(&model, CM_R(0.025)), CM_OK);
    assert_int_equal(cm_model_step(&model, CM_R(0.9), &o), CM_OK);
    assert_double_near(o.t, 3 * 0.05 + 0.025, 0.0 + TOL(1e-12, 1e-5));
    assert_int_equal(cm_model_set_lambda_in(&model, CM_R(0.05)), CM_OK);
    assert_true(model.prm.crush.lambda_in == CM_R(0.05));
    assert_int_equal(cm_model_set_newton_iters(&model, 2), CM_OK);
    assert_int_equal(cm_model_set_rescue_iters(&model, 0), CM_OK);
    assert_int_equal(model.flow.prm.rescue_iters, 0); /* the solver's copy */
    assert_int_equal(cm_model_step(&model, CM_R(1.0), &o), CM_OK);
    assert_true(o.newton_iters <= 2);
    assert_int_equal(cm_model_set_window(&model, CM_R(0.0), CM_R(100.0)),
                     CM_OK);
    assert_int_equal(model.out.m2_count, 0);
    assert_int_equal(cm_model_step(&model, CM_R(1.0), &o), CM_OK);
    assert_int_equal(o.m2_count, 1);
    assert_true(o.m2_Q_out == o.Q_out);
    memset(&other, 0, sizeof other);
    assert_int_equal(cm_model_set_dt(&other, CM_R(0.05)), CM_ERR_NOT_READY);
    assert_int_equal(cm_model_set_crush(NULL, &prm.crush), CM_ERR_ARG);
}

/* ---- hold ------------------------------------------------------------------ */
/* A refused sample steps with the last accepted one: the clock keeps
 * pace, the status says HELD, and the result is that of repeating the
 * sample. */
static void test_hold_keeps_time(void **state)
{
    (void)state;
    cm_model_params prm = small_params();
    cm_outputs o, o2;
    assert_int_equal(cm_model_init(&model, &prm, CM_R(0.7)), CM_OK);
    run_ticks(&model, 4);
    memcpy(&other, &model, sizeof model);
    const real_t last = model.out.ph;
    const real_t bad[] = {(real_t)NAN, CM_R(-1.0), model.ph_hi};
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        assert_int_equal(cm_model_step_hold(&model, bad[k], &o), CM_OK);
        assert_int_equal(o.status, CM_STEP_HELD);
        assert_true(o.ph == last);
        assert_int_equal(cm_model_step(&other, last, &o2), CM_OK);
        assert_true(o.Q_out == o2.Q_out && o.t == o2.t &&
                    o.lambda_out_flux == o2.lambda_out_flux);
    }
    assert_int_equal(o.ticks, 7);
    assert_int_equal(cm_model_step_hold(&model, CM_R(0.9), &o), CM_OK);
    assert_int_equal(o.status, CM_STEP_OK);
    assert_true(o.ph == CM_R(0.9));
}

/* ---- plant units ----------------------------------------------------------- */
/* Bulk density throughout: mass flow = rho_bulk * volume flow; a sample
 * in Pa over rho_bulk g h; dt and R over the time scale sqrt(h/g). */
static void test_plant_conversions(void **state)
{
    (void)state;
    const double h = 0.25, g = 9.81, rho = 0.7 * 2700.0, w = 2.0;
    cm_plant pl = {(real_t)h, (real_t)rho, (real_t)w, (real_t)g};
    cm_outputs o;
    cm_plant_outputs po;
    real_t v = 0;
    memset(&o, 0, sizeof o);
    o.Q_out = CM_R(0.02);
    o.m2_Q_out = CM_R(0.01);
    o.m2_lambda_out_flux = CM_R(0.05);
    o.m2_count = 3;
    assert_int_equal(cm_to_plant(&pl, &o, &po), CM_OK);
    double kgs = 0.02 * sqrt(g * h * h * h) * w * rho;
    assert_rel_near(po.throughput_tph, kgs * 3.6, TOL(1e-12, 1e-5), 0.0);
    assert_rel_near(po.m2_throughput_tph, kgs * 1.8, TOL(1e-12, 1e-5), 0.0);
    assert_rel_near(po.m2_size_mm, 0.05 * h * 1e3, TOL(1e-12, 1e-5), 0.0);
    assert_int_equal(cm_plant_sample(&pl, (real_t)(1.2 * rho * g * h), &v),
                     CM_OK);
    assert_rel_near(v, 1.2, TOL(1e-12, 1e-5), 0.0);
    assert_int_equal(cm_plant_sample(&pl, (real_t)NAN, &v), CM_OK);
    assert_true(isnan(v)); /* passed through: the step refuses it */
    assert_int_equal(cm_plant_dt(&pl, CM_R(0.01), &v), CM_OK);
    assert_rel_near(v, 0.01 / sqrt(h / g), TOL(1e-12, 1e-5), 0.0);
    assert_int_equal(cm_plant_stroke_rate(&pl, CM_R(5.0), &v), CM_OK);
    assert_rel_near(v, 5.0 * sqrt(h / g), TOL(1e-12, 1e-5), 0.0);
    assert_int_equal(cm_plant_dt(&pl, CM_R(0.0), &v), CM_ERR_ARG);
    assert_int_equal(cm_plant_stroke_rate(&pl, (real_t)INFINITY, &v),
                     CM_ERR_ARG);
    pl.rho_bulk = CM_R(0.0);
    assert_int_equal(cm_plant_sample(&pl, CM_R(1e6), &v), CM_ERR_ARG);
    assert_int_equal(cm_to_plant(&pl, &o, &po), CM_ERR_ARG);
}

/* ---- ABI --------------------------------------------------------------------- */
/* A matched client passes; a wrong size or a tag that is not the
 * library's gets CM_ERR_ABI before anything is written. */
static void test_abi_runtime_check(void **state)
{
    (void)state;
    static const cm_abi forged = {CM_ABI_VERSION, 8, 64, 32, 4097, 1, 1, 1, 1};
    cm_model_params prm = small_params();
    const cm_abi *lib = cm_abi_library();
    assert_int_equal(cm_abi_check(), CM_OK);
    assert_int_equal(lib->version, CM_ABI_VERSION);
    assert_int_equal(lib->real_size, sizeof(real_t));
    assert_int_equal(lib->max_nx, CM_MAX_NX);
    assert_int_equal(lib->max_ny, CM_MAX_NY);
    assert_int_equal(lib->max_1d_n, CM_1D_MAX_N);
    assert_true(lib->model_size == sizeof(cm_model));
    assert_true(lib == &CM_ABI_SYMBOL);
    assert_int_equal(cm_abi_check_(&forged, sizeof(cm_model)), CM_ERR_ABI);
    memset(&other, 0x5a, sizeof other);
    memcpy(&copy, &other, sizeof other);
    assert_int_equal(cm_model_init_abi(&other, &prm, CM_R(0.7), &forged,
                                       sizeof(cm_model)),
                     CM_ERR_ABI);
    assert_int_equal(cm_model_init_abi(&other, &prm, CM_R(0.7), lib,
                                       sizeof(cm_model) / 2),
                     CM_ERR_ABI);
    assert_int_equal(memcmp(&copy, &other, sizeof other), 0);
    assert_int_equal(cm_flow_init_abi(&other.flow, &prm.flow, CM_R(0.7), NULL,
                                      NULL, lib, sizeof(cm_flow) + 1),
                     CM_ERR_ABI);
    assert_int_equal(cm_1d_solve_unreg_abi(NULL, NULL, &forged,
                                           sizeof(cm_1d_result)),
                     CM_ERR_ABI);
    assert_int_equal(cm_1d_solve_abi(NULL, NULL, NULL, lib, sizeof(cm_1d_work),
                                     sizeof(cm_1d_result) - 1),
                     CM_ERR_ABI);
    assert_int_equal(cm_1d_solve_reg_abi(NULL, NULL, NULL, lib, 1,
                                         sizeof(cm_1d_result)),
                     CM_ERR_ABI);
    cm_size_grid g;
    assert_int_equal(cm_size_grid_init_abi(&g, 8, 2, &prm.flow.channel,
                                           CM_R(0.0), CM_R(0.0), lib,
                                           sizeof g - 4),
                     CM_ERR_ABI);
    assert_int_equal(cm_size_grid_init(&g, 8, 2, &prm.flow.channel, CM_R(0.0),
                                       CM_R(0.0)),
                     CM_OK);
    assert_string_equal(cm_param_name(CM_ERR_ABI), "");
    /* matched: the macro passes the right tag and sizes */
    assert_int_equal(cm_model_init(&other, &prm, CM_R(0.7)), CM_OK);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_every_code_has_a_message),
        cmocka_unit_test(test_ranges_refuse_absurd_values),
        cmocka_unit_test(test_rules_name_the_parameter),
        cmocka_unit_test(test_failed_reinit_leaves_model),
        cmocka_unit_test(test_getters),
        cmocka_unit_test(test_updaters_validate_and_commit),
        cmocka_unit_test(test_hold_keeps_time),
        cmocka_unit_test(test_plant_conversions),
        cmocka_unit_test(test_abi_runtime_check),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
