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

#endif
