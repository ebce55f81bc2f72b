/* test_rom_only.c - the loaded-model library (config.h CM_FULL_ORDER 0,
 * the firmware capacity; docs/rom.md "The loaded-model firmware"),
 * linked against that library only.
 *
 * Its fixture comes from the full build's CLI (Makefile): an 8 x 4 model
 * of the reference stroke (`crusher rom build`, rom/rom_only.rom under
 * CM_BUILD) and the per-tick outputs of `crusher run --rom-init` with it
 * (rom/rom_only.csv).  This build must compute the same ticks: it runs the
 * same reduced-tick code without the full-order solver.  And what needs
 * that solver is refused with CM_ERR_ROM_ONLY, the model untouched. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "test_util.h"

#define TICKS 40 /* t_end = 2 at dt 0.05 (Makefile's fixture) */

static cm_model g_m, g_copy;
static cm_rom_basis g_b;
static unsigned char g_buf[1 << 20];
static double g_csv[TICKS + 1][3]; /* Q_out, mean_speed, lambda_out_flux */

static const char *build_path(char *buf, size_t n, const char *rel)
{
    const char *dir = getenv("CM_BUILD");
    (void)snprintf(buf, n, "%s/%s", dir != NULL ? dir : ".", rel);
    return buf;
}

static long read_file(const char *rel, unsigned char *buf, long cap)
{
    char path[512];
    FILE *f = fopen(build_path(path, sizeof path, rel), "rb");
    if (f == NULL) {
        return -1;
    }
    const size_t n = fread(buf, 1, (size_t)cap, f);
    (void)fclose(f);
    return (long)n;
}

/* The CSV's columns 8, 9 and 14 (Q_out, mean_speed, lambda_out_flux) of
 * each tick line. */
static int read_csv(void)
{
    static unsigned char text[1 << 16];
    const long n = read_file("rom/rom_only.csv", text, (long)sizeof text - 1);
    int rows = 0;
    if (n <= 0) {
        return 0;
    }
    text[n] = '\0';
    char *line = strchr((char *)text, '\n'); /* after the header */
    while (line != NULL && rows < TICKS) {
        int tick = 0;
        double v[15];
        char *p = line + 1;
        for (int c = 0; c < 15 && *p != '\0'; c++) {
            v[c] = strtod(p, &p);
            p += *p == ',';
        }
        tick = (int)v[0];
        if (tick >= 1 && tick <= TICKS) {
            g_csv[tick][0] = v[7];
            g_csv[tick][1] = v[8];
            g_csv[tick][2] = v[13];
            rows++;
        }
        line = strchr(line + 1, '\n');
    }
    return rows;
}

static int setup(void **state)
{
    (void)state;
    const long n = read_file("rom/rom_only.rom", g_buf, (long)sizeof g_buf);
    if (n <= 0 || cm_rom_from_bytes(g_buf, n, &g_b) != CM_OK) {
        return -1;
    }
    return read_csv() == TICKS ? 0 : -1;
}

static cm_model_params scene(void)
{
    cm_model_params prm;
    cm_model_default_params(&prm);
    prm.flow.nx = 8;
    prm.flow.ny = 4;
    return prm;
}

static double rel(double a, double b) { return fabs(a - b) / fabs(b); }

/* The same ticks as the full build's `run --rom-init`: each output within
 * the CSV's 10 digits (float: 1e-4, the float CLI's own run). */
static void test_same_ticks_as_full_build(void **state)
{
    const cm_model_params prm = scene();
    const double tol = TOL(1e-8, 1e-4);
    double worst = 0.0;
    cm_outputs o;
    (void)state;
    assert_int_equal(cm_model_init_rom(&g_m, &prm, CM_R(0.7), &g_b), CM_OK);
    for (int k = 1; k <= TICKS; k++) {
        const real_t ph = cm_stroke_ph(CM_R(0.7), CM_R(1.2), CM_R(1.0),
                                       (real_t)(0.05 * k));
        assert_int_equal(cm_model_step(&g_m, ph, &o), CM_OK);
        assert_int_equal(o.tick_kind, CM_TICK_REDUCED);
        worst = fmax(worst, rel((double)o.Q_out, g_csv[k][0]));
        worst = fmax(worst, rel((double)o.mean_speed, g_csv[k][1]));
        worst = fmax(worst, rel((double)o.lambda_out_flux, g_csv[k][2]));
    }
    print_message("loaded-model build: %d ticks within %.2e of the full "
                  "build's\n", TICKS, worst);
    assert_true(worst < tol);
}

/* What needs the full-order solver: refused, the model untouched. */
static void test_full_order_refused(void **state)
{
    const cm_model_params prm = scene();
    static cm_flow f;
    cm_flow_info info;
    (void)state;
    assert_int_equal(cm_model_init_rom(&g_m, &prm, CM_R(0.7), &g_b), CM_OK);
    memcpy(&g_copy, &g_m, sizeof g_m);
    assert_int_equal(cm_model_init(&g_m, &prm, CM_R(0.7)), CM_ERR_ROM_ONLY);
    assert_int_equal(cm_model_set_rom_options(&g_m, 2, 1), CM_ERR_ROM_ONLY);
    assert_int_equal(cm_model_set_rom(&g_m, NULL), CM_ERR_ROM_ONLY);
    assert_memory_equal(&g_m, &g_copy, sizeof g_m);
    assert_int_equal(cm_flow_init(&f, &prm.flow, CM_R(0.7), NULL, &info),
                     CM_ERR_ROM_ONLY);
    assert_int_equal(cm_flow_solve(&g_m.flow, CM_R(0.8), &info),
                     CM_ERR_ROM_ONLY);
    assert_non_null(strstr(cm_strerror(CM_ERR_ROM_ONLY), "cm_model_init_rom"));
    /* the bounded path is allowed, and the model still runs */
    assert_int_equal(cm_model_set_rom_options(&g_m, 2, 0), CM_OK);
    cm_outputs o;
    assert_int_equal(cm_model_step(&g_m, CM_R(0.75), &o), CM_OK);
    assert_int_equal(o.tick_kind, CM_TICK_REDUCED);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_same_ticks_as_full_build),
        cmocka_unit_test(test_full_order_refused),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
