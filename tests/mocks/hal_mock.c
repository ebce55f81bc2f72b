/*
 * hal_mock.c - link-time substitute for a HAL port (CMocka mocks).
 * hal_read_sample: will_return(rc), and for HAL_SAMPLE_OK a pointer to a
 * double with the sample; hal_publish: will_return(rc); the order of
 * read / publish / log calls is checked with expect_function_call().
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "hal.h"

static uint32_t mock_clock;

uint64_t hal_time_us(void) { return mock_clock; }

uint32_t hal_cycles(void) { return mock_clock += 1000u; }

int hal_read_sample(real_t *ph)
{
    function_called();
    int rc = mock_type(int);
    if (rc == HAL_SAMPLE_OK) {
        const double *v = mock_ptr_type(const double *);
        *ph = (real_t)*v;
    }
    return rc;
}

int hal_publish(const cm_outputs *out)
{
    function_called();
    check_expected(out->status);
    return mock_type(int);
}

void hal_log(int level, const char *msg)
{
    (void)msg;
    function_called();
    check_expected(level);
}
