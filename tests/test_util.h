/* test_util.h - shared helpers for the CMocka tests. */
#ifndef CM_TEST_UTIL_H
#define CM_TEST_UTIL_H

#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <cmocka.h>

#include "crusher.h"

/* Tolerance that scales with the precision of real_t: the double value,
 * or the float value in a FLOAT=1 build. */
#define TOL(dbl, flt) (sizeof(real_t) == sizeof(float) ? (double)(flt) : (double)(dbl))
#define IS_FLOAT_BUILD (sizeof(real_t) == sizeof(float))

/* CMocka 1.1's assert_float_equal compares as float: use this instead. */
#define assert_double_near(a, b, tol)                                        \
    do {                                                                     \
        double a_ = (double)(a), b_ = (double)(b), t_ = (double)(tol);       \
        if (!(fabs(a_ - b_) <= t_)) {                                        \
            print_error("%s = %.17g, %s = %.17g, |diff| = %.3g > %.3g\n",    \
                        #a, a_, #b, b_, fabs(a_ - b_), t_);                  \
            fail();                                                          \
        }                                                                    \
    } while (0)

/* The model's defaults on an 8 x 2 mesh: contract tests of the step API
 * need no finer one (test_model.c, test_api.c). */
static inline cm_model_params small_params(void)
{
    cm_model_params prm;
    cm_model_default_params(&prm);
    prm.flow.nx = 8;
    prm.flow.ny = 2;
    return prm;
}

/* Relative closeness |a-b| <= tol * max(|b|, floor). */
#define assert_rel_near(a, b, tol, floor_)                                   \
    do {                                                                     \
        double b__ = (double)(b);                                            \
        double s__ = fabs(b__) > (double)(floor_) ? fabs(b__) : (double)(floor_); \
        assert_double_near((a), b__, (double)(tol) * s__);                   \
    } while (0)

/* The crushing constants of table 3 (and docs/model.md), written out as
 * the tests' own literals rather than read from the library's defaults. */
static inline cm_crush ref_crush(void)
{
    cm_crush c;
    c.delta = (real_t)4.5;
    c.T_c = (real_t)7.0;
    c.upsilon = (real_t)10.0;
    c.psi = (real_t)pow(10.0, -0.2);
    c.x_crush = (real_t)2.0;
    c.c = (real_t)0.0278;
    c.E_e = (real_t)1e5;
    c.s_c = (real_t)1e-4;
    c.lambda_in = (real_t)0.1;
    return c;
}

/* A deterministic xorshift* generator for test data (one state per test
 * program; rng_seed(0) seeds 1). */
static uint64_t rng_state = 1u;

static inline void rng_seed(uint64_t s) { rng_state = s ? s : 1u; }

static inline double rng_unit(void) /* uniform in [0, 1) */
{
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    uint64_t r = rng_state * 0x2545F4914F6CDD1Du;
    return (double)(r >> 11) * (1.0 / 9007199254740992.0);
}

#endif
