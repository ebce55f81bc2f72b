/* test_guard.c - the sample guard (firmware_model/guard.h) on the
 * reference stroke: no flag on a clean stroke, each fault flagged, the
 * sample handed back always valid. */
#include "test_util.h"

#include "guard.h"

#define PH_MAX 3.0
#define DT 0.05

static real_t stroke(int k)
{
    return cm_stroke_ph(CM_R(0.7), CM_R(1.2), CM_R(1.0), (real_t)(k * DT));
}

static void start(cm_guard *g)
{
    cm_guard_params p;
    cm_guard_params_for_stroke(&p, CM_R(0.7), CM_R(1.2), CM_R(1.0),
                               CM_R(DT), CM_R(PH_MAX));
    assert_int_equal(p.period_ticks, 20);
    assert_int_equal(cm_guard_init(g, &p, stroke(0)), CM_OK);
}

/* Feed the clean stroke for ticks [k0, k1); every flag must be 0. */
static void clean(cm_guard *g, int k0, int k1)
{
    for (int k = k0; k < k1; k++) {
        real_t out = CM_R(-1.0);
        unsigned f = cm_guard_sample(g, 1, stroke(k), &out);
        if (f != 0) {
            print_error("tick %d: flags 0x%x\n", k, f);
            fail();
        }
        assert_true(out == stroke(k));
    }
}

static cm_guard g_g;

static void test_clean_stroke_no_flags(void **state)
{
    (void)state;
    start(&g_g);
    clean(&g_g, 1, 20 * 200);
    assert_int_equal(g_g.ticks, 20 * 200 - 1);
    for (int i = 0; i < CM_GUARD_NFLAGS; i++)
        assert_int_equal(g_g.count[i], 0);
}

/* The stand-in is the sample one period (20 ticks) earlier: the stroke
 * itself, to round-off. */
static void expect_stand_in(real_t out, int k)
{
    assert_double_near(out, stroke(k - 20), 0.0);
    assert_double_near(out, stroke(k), TOL(1e-12, 1e-5));
}

static void test_dropout_and_nan_substituted(void **state)
{
    real_t out = CM_R(0.0);
    const real_t bad[4] = {(real_t)NAN, (real_t)INFINITY, CM_R(-0.1),
                           CM_R(PH_MAX)};
    (void)state;
    start(&g_g);
    clean(&g_g, 1, 60);
    for (int k = 60; k < 70; k++) {
        unsigned f = cm_guard_sample(&g_g, 0, CM_R(0.0), &out);
        assert_int_equal(f & (CM_GUARD_MISSING | CM_GUARD_SUBST),
                         CM_GUARD_MISSING | CM_GUARD_SUBST);
        expect_stand_in(out, k);
    }
    for (int k = 70; k < 74; k++) {
        unsigned f = cm_guard_sample(&g_g, 1, bad[k - 70], &out);
        assert_int_equal(f & (CM_GUARD_INVALID | CM_GUARD_SUBST),
                         CM_GUARD_INVALID | CM_GUARD_SUBST);
        expect_stand_in(out, k);
    }
    /* the stroke resumes 15 ticks later: within reach, no step */
    assert_int_equal(cm_guard_sample(&g_g, 1, stroke(74), &out) &
                         (CM_GUARD_SPIKE | CM_GUARD_STEP | CM_GUARD_SUBST),
                     0);
    assert_true(out == stroke(74));
}

static void test_spike_substituted_then_resumes(void **state)
{
    real_t out = CM_R(0.0);
    (void)state;
    start(&g_g);
    clean(&g_g, 1, 45);
    assert_int_equal(cm_guard_sample(&g_g, 1, stroke(45) + CM_R(0.8), &out),
                     CM_GUARD_SPIKE | CM_GUARD_SUBST);
    expect_stand_in(out, 45);
    assert_int_equal(cm_guard_sample(&g_g, 1, stroke(46), &out) &
                         ~(unsigned)CM_GUARD_LEVEL,
                     0);
    assert_true(out == stroke(46));
}

static void test_step_change_confirmed(void **state)
{
    real_t out = CM_R(0.0);
    unsigned seen = 0;
    int step_at = -1;
    (void)state;
    start(&g_g);
    clean(&g_g, 1, 40);
    for (int k = 40; k < 100; k++) {
        unsigned f = cm_guard_sample(&g_g, 1, stroke(k) + CM_R(0.4), &out);
        seen |= f;
        if ((f & CM_GUARD_STEP) && step_at < 0)
            step_at = k;
        if (k < 42)
            assert_int_equal(f & CM_GUARD_SUBST, CM_GUARD_SUBST);
    }
    assert_int_equal(step_at, 42); /* the third agreeing reading */
    assert_true(seen & CM_GUARD_LEVEL);
    assert_true(out == stroke(99) + CM_R(0.4));
}

static void test_small_step_seen_by_level(void **state)
{
    real_t out = CM_R(0.0);
    unsigned seen = 0;
    (void)state;
    start(&g_g);
    clean(&g_g, 1, 40);
    for (int k = 40; k < 80; k++)
        seen |= cm_guard_sample(&g_g, 1, stroke(k) + CM_R(0.1), &out);
    assert_int_equal(seen, CM_GUARD_LEVEL); /* nothing replaced */
}

static void test_stuck(void **state)
{
    real_t out = CM_R(0.0);
    unsigned f = 0;
    (void)state;
    start(&g_g);
    clean(&g_g, 1, 30);
    for (int k = 30; k < 50; k++) {
        f = cm_guard_sample(&g_g, 1, stroke(29), &out);
        assert_true(out == stroke(29)); /* passed on, never replaced */
        if (k == 30)
            assert_int_equal(f & CM_GUARD_REPEAT, CM_GUARD_REPEAT);
        if (k >= 32)
            assert_int_equal(f & CM_GUARD_STUCK, CM_GUARD_STUCK);
    }
    /* unstuck: the stroke is in reach of the last fresh sample again */
    f = cm_guard_sample(&g_g, 1, stroke(50), &out);
    assert_int_equal(f & (CM_GUARD_SPIKE | CM_GUARD_STEP | CM_GUARD_SUBST), 0);
}

/* Stuck far from the stroke: replaced as a spike, never a step. */
static void test_stuck_far_is_replaced(void **state)
{
    real_t out = CM_R(0.0);
    (void)state;
    start(&g_g);
    clean(&g_g, 1, 30);
    for (int k = 30; k < 45; k++) {
        unsigned f = cm_guard_sample(&g_g, 1, CM_R(2.5), &out);
        assert_int_equal(f & (CM_GUARD_SPIKE | CM_GUARD_SUBST | CM_GUARD_STEP),
                         CM_GUARD_SPIKE | CM_GUARD_SUBST);
        expect_stand_in(out, k);
    }
}

/* Without a period (or before one is known) the stand-in is the last
 * good sample. */
static void test_no_period_holds_last_good(void **state)
{
    cm_guard_params p;
    real_t out = CM_R(0.0);
    (void)state;
    cm_guard_params_for_stroke(&p, CM_R(0.7), CM_R(1.2), CM_R(1.0),
                               CM_R(DT), CM_R(PH_MAX));
    p.period_ticks = 0;
    assert_int_equal(cm_guard_init(&g_g, &p, stroke(0)), CM_OK);
    clean(&g_g, 1, 30);
    assert_int_equal(cm_guard_sample(&g_g, 0, CM_R(0.0), &out),
                     CM_GUARD_MISSING | CM_GUARD_SUBST);
    assert_true(out == stroke(29));
    start(&g_g); /* a period, but only 5 samples known */
    clean(&g_g, 1, 5);
    assert_int_equal(cm_guard_sample(&g_g, 1, (real_t)NAN, &out),
                     CM_GUARD_INVALID | CM_GUARD_SUBST);
    assert_true(out == stroke(4));
}

static void test_constant_stroke_no_repeat_flag(void **state)
{
    cm_guard_params p;
    real_t out = CM_R(0.0);
    (void)state;
    cm_guard_params_for_stroke(&p, CM_R(0.9), CM_R(0.9), CM_R(1.0),
                               CM_R(DT), CM_R(PH_MAX));
    assert_int_equal(p.stuck_ticks, 0);
    assert_int_equal(cm_guard_init(&g_g, &p, CM_R(0.9)), CM_OK);
    for (int k = 0; k < 100; k++)
        assert_int_equal(cm_guard_sample(&g_g, 1, CM_R(0.9), &out), 0);
}

static void test_bad_params(void **state)
{
    cm_guard_params p;
    (void)state;
    cm_guard_params_for_stroke(&p, CM_R(0.7), CM_R(1.2), CM_R(1.0),
                               CM_R(DT), CM_R(PH_MAX));
    assert_int_equal(cm_guard_init(&g_g, &p, (real_t)NAN), CM_ERR_ARG);
    assert_int_equal(cm_guard_init(&g_g, &p, CM_R(PH_MAX)), CM_ERR_ARG);
    assert_int_equal(cm_guard_init(NULL, &p, CM_R(1.0)), CM_ERR_ARG);
    p.max_jump = CM_R(0.0);
    assert_int_equal(cm_guard_init(&g_g, &p, CM_R(1.0)), CM_ERR_ARG);
    cm_guard_params_for_stroke(&p, CM_R(0.7), CM_R(1.2), CM_R(0.001),
                               CM_R(DT), CM_R(PH_MAX));
    assert_int_equal(p.period_ticks, 0); /* longer than the capacity */
    assert_int_equal(cm_guard_init(&g_g, &p, CM_R(1.0)), CM_OK);
    assert_string_equal(cm_guard_flag_name(3), "step");
    assert_string_equal(cm_guard_flag_name(9), "?");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_clean_stroke_no_flags),
        cmocka_unit_test(test_dropout_and_nan_substituted),
        cmocka_unit_test(test_spike_substituted_then_resumes),
        cmocka_unit_test(test_step_change_confirmed),
        cmocka_unit_test(test_small_step_seen_by_level),
        cmocka_unit_test(test_stuck),
        cmocka_unit_test(test_stuck_far_is_replaced),
        cmocka_unit_test(test_no_period_holds_last_good),
        cmocka_unit_test(test_constant_stroke_no_repeat_flag),
        cmocka_unit_test(test_bad_params),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
