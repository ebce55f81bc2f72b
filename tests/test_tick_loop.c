/* test_tick_loop.c - the firmware loop against a mocked HAL (link
 * substitution: tests/mocks/hal_mock.c replaces the port). */
#include "test_util.h"

#include "hal.h"

static cm_model model;

static int setup(void **state)
{
    (void)state;
    cm_model_params prm;
    cm_model_default_params(&prm);
    prm.flow.nx = 8; /* small mesh: this tests the loop, not the physics */
    prm.flow.ny = 2;
    return cm_model_init(&model, &prm, (real_t)0.7) == CM_OK ? 0 : -1;
}

static void expect_read(const double *ph)
{
    expect_function_call(hal_read_sample);
    will_return(hal_read_sample, HAL_SAMPLE_OK);
    will_return(hal_read_sample, ph);
}

static void expect_publish(int status)
{
    expect_function_call(hal_publish);
    expect_value(hal_publish, out->status, status);
    will_return(hal_publish, 0);
}

/* read -> step -> publish in order; a failed read is logged and skipped;
 * a bad sample is published as rejected; the stream end stops the loop. */
static void test_loop_order_and_failed_read(void **state)
{
    (void)state;
    static const double s1 = 0.75, s2 = 0.8, bad = -1.0;
    cm_loop_stats st;
    expect_read(&s1);
    expect_publish(CM_STEP_OK);
    expect_function_call(hal_read_sample);
    will_return(hal_read_sample, HAL_SAMPLE_ERROR);
    expect_function_call(hal_log);
    expect_value(hal_log, level, HAL_LOG_WARN);
    expect_read(&bad);
    expect_publish(CM_STEP_REJECTED);
    expect_read(&s2);
    expect_publish(CM_STEP_OK);
    expect_function_call(hal_read_sample);
    will_return(hal_read_sample, HAL_SAMPLE_END);
    assert_int_equal(cm_tick_loop(&model, 100, &st), CM_OK);
    assert_int_equal(st.ticks, 3);
    assert_int_equal(st.read_errors, 1);
    assert_int_equal(st.rejected, 1);
    assert_int_equal(model.out.ticks, 2);
}

/* max_ticks bounds the loop even if the stream never ends. */
static void test_loop_bounded(void **state)
{
    (void)state;
    static const double s = 0.7;
    cm_loop_stats st;
    for (int k = 0; k < 3; k++) {
        expect_read(&s);
        expect_publish(CM_STEP_OK);
    }
    assert_int_equal(cm_tick_loop(&model, 3, &st), CM_OK);
    assert_int_equal(st.ticks, 3);
}

/* Hold mode: a bad sample and a failed read both step the model with the
 * last accepted sample, published as HELD; the model clock keeps pace. */
static void test_loop_hold(void **state)
{
    (void)state;
    static const double s1 = 0.75, bad = (double)NAN;
    cm_loop_stats st;
    unsigned t0 = model.out.ticks;
    expect_read(&s1);
    expect_publish(CM_STEP_OK);
    expect_read(&bad);
    expect_publish(CM_STEP_HELD);
    expect_function_call(hal_read_sample);
    will_return(hal_read_sample, HAL_SAMPLE_ERROR);
    expect_function_call(hal_log);
    expect_value(hal_log, level, HAL_LOG_WARN);
    expect_publish(CM_STEP_HELD);
    expect_function_call(hal_read_sample);
    will_return(hal_read_sample, HAL_SAMPLE_END);
    assert_int_equal(cm_tick_loop_mode(&model, 100, CM_LOOP_HOLD, &st), CM_OK);
    assert_int_equal(st.ticks, 3);
    assert_int_equal(st.held, 2);
    assert_int_equal(st.rejected, 0);
    assert_int_equal(st.read_errors, 1);
    assert_int_equal(model.out.ticks, t0 + 3);
    assert_true(model.out.ph == (real_t)s1);
}

/* Not initialised: refused before any read, nothing counted as rejected. */
static void test_loop_not_ready(void **state)
{
    (void)state;
    static cm_model fresh;
    cm_loop_stats st;
    assert_int_equal(cm_tick_loop(&fresh, 10, &st), CM_ERR_NOT_READY);
    assert_int_equal(st.ticks, 0);
    assert_int_equal(st.rejected, 0);
    assert_int_equal(cm_tick_loop_mode(&model, 10, 7, &st), CM_ERR_ARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_loop_order_and_failed_read),
        cmocka_unit_test(test_loop_bounded),
        cmocka_unit_test(test_loop_hold),
        cmocka_unit_test(test_loop_not_ready),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
