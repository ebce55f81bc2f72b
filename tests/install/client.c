/*
 * client.c - a controller-style C client of the INSTALLED library, built
 * with pkg-config (tests/install/run.sh):
 *
 *   cc $(pkg-config --cflags crusher) client.c $(pkg-config --libs crusher)
 *
 * It feeds the reference stroke with bad samples to two interleaved
 * instances, re-initialises a running model (refused and accepted), runs
 * the tick loop through its own HAL port (reject and hold), and converts
 * to plant units.  It writes into OUTDIR the traces and one per-tick CSV
 * per run, which run.sh compares with `crusher run --trace ... --csv`.
 * Exit status 0 when every in-process check held.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "client_common.h"
#include "hal.h" /* the same include folder: one -I */

static cm_model model_a, model_b; /* sizes: the configuration's */
static int failures;

#define CHECK(cond)                                                       \
    do {                                                                  \
        if (!(cond)) {                                                    \
            (void)fprintf(stderr, "client: %s:%d: check failed: %s\n",    \
                          __FILE__, __LINE__, #cond);                     \
            failures++;                                                   \
        }                                                                 \
    } while (0)

static FILE *open_out(const char *dir, const char *name)
{
    char path[1024];
    (void)snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "w");
    if (f == NULL) {
        (void)fprintf(stderr, "client: cannot write %s\n", path);
        exit(1);
    }
    return f;
}

/* The first sample (good): what `crusher run --trace` initialises with. */
static real_t first_good(double ph_high) { return cc_sample(1, ph_high); }

/* One tick of one instance: the code agrees with the status, a row. */
static void tick(cm_model *m, real_t ph, FILE *csv)
{
    cm_outputs o;
    int rc = cm_model_step(m, ph, &o);
    CHECK(rc == CM_OK || rc == CM_ERR_SAMPLE);
    CHECK((rc == CM_ERR_SAMPLE) == (o.status == CM_STEP_REJECTED));
    CHECK(isfinite(o.Q_out) && isfinite(o.lambda_out_flux));
    cc_csv_row(csv, &o);
}

/* Two instances, interleaved tick by tick, on two different strokes. */
static void two_instances(const char *dir)
{
    cm_model_params prm;
    cc_params(&prm);
    CHECK(cm_model_init(&model_a, &prm, first_good(1.2)) == CM_OK);
    CHECK(cm_model_init(&model_b, &prm, first_good(1.4)) == CM_OK);
    FILE *fa = open_out(dir, "a.csv"), *fb = open_out(dir, "b.csv");
    cc_csv_header(fa);
    cc_csv_header(fb);
    for (int k = 1; k <= CC_TICKS; k++) {
        tick(&model_a, cc_sample(k, 1.2), fa);
        tick(&model_b, cc_sample(k, 1.4), fb);
    }
    (void)fclose(fa);
    (void)fclose(fb);
    CHECK(model_a.out.ticks == CC_TICKS - 5 && model_b.out.ticks == CC_TICKS - 5);
}

/* Re-init of a running model: a refused parameter leaves it as it was;
 * CM_ERR_DT leaves it not ready (documented); a good init restarts. */
static void reinit(const char *dir)
{
    cm_model_params prm, bad;
    cm_outputs o;
    cc_params(&prm);
    unsigned long long h = cc_hash(&model_a, sizeof model_a);
    bad = prm;
    bad.dt = (real_t)-1.0;
    int rc = cm_model_init(&model_a, &bad, (real_t)0.7);
    CHECK(rc == CM_ERR_PARAM_BASE - CM_PAR_DT);
    CHECK(strcmp(cm_param_name(rc), "dt") == 0);
    (void)printf("client: refused re-init: %s\n", cm_strerror(rc));
    bad = prm;
    bad.flow.rheo.kappa = (real_t)1e-300; /* absurd, refused by range */
    CHECK(strcmp(cm_param_name(cm_model_init(&model_a, &bad, (real_t)0.7)),
                 "kappa") == 0);
    CHECK(cc_hash(&model_a, sizeof model_a) == h);
    CHECK(cm_model_ready(&model_a));
    bad = prm;
    bad.dt = (real_t)1e3; /* beyond the Courant limit */
    CHECK(cm_model_init(&model_a, &bad, (real_t)0.7) == CM_ERR_DT);
    CHECK(!cm_model_ready(&model_a));
    CHECK(cm_model_step(&model_a, (real_t)0.7, &o) == CM_ERR_NOT_READY);
    CHECK(cm_model_init(&model_a, &prm, first_good(1.2)) == CM_OK);
    FILE *f = open_out(dir, "reinit.csv");
    cc_csv_header(f);
    for (int k = 1; k <= 20; k++) {
        tick(&model_a, cc_sample(k, 1.2), f);
    }
    (void)fclose(f);
}

/* ---- the client's own HAL port -------------------------------------------- */
static int port_k;
static FILE *port_csv;
static unsigned port_logs;

uint64_t hal_time_us(void) { return (uint64_t)port_k * 50000u; }
uint32_t hal_cycles(void) { return (uint32_t)port_k * 1000u; }

int hal_read_sample(real_t *ph)
{
    if (port_k >= CC_TICKS) {
        return HAL_SAMPLE_END;
    }
    port_k++;
    if (port_k == CC_READ_FAIL) {
        return HAL_SAMPLE_ERROR; /* a failed ADC read */
    }
    *ph = cc_sample(port_k, 1.2);
    return HAL_SAMPLE_OK;
}

int hal_publish(const cm_outputs *out)
{
    cc_csv_row(port_csv, out);
    return 0;
}

void hal_log(int level, const char *msg)
{
    (void)level;
    (void)msg;
    port_logs++;
}

static void tick_loops(const char *dir)
{
    cm_model_params prm;
    cm_loop_stats st;
    cc_params(&prm);
    /* reject mode: the failed read at tick 30 loses that tick */
    CHECK(cm_model_init(&model_a, &prm, first_good(1.2)) == CM_OK);
    port_k = 0;
    port_csv = open_out(dir, "loop.csv");
    cc_csv_header(port_csv);
    CHECK(cm_tick_loop(&model_a, 1000, &st) == CM_OK);
    (void)fclose(port_csv);
    CHECK(st.ticks == CC_TICKS - 1 && st.read_errors == 1 && st.rejected == 5);
    /* hold mode: the model clock keeps pace with the samples */
    CHECK(cm_model_init(&model_a, &prm, first_good(1.2)) == CM_OK);
    port_k = 0;
    port_csv = open_out(dir, "hold.csv");
    cc_csv_header(port_csv);
    CHECK(cm_tick_loop_mode(&model_a, 1000, CM_LOOP_HOLD, &st) == CM_OK);
    (void)fclose(port_csv);
    CHECK(st.ticks == CC_TICKS && st.held == 6 && st.rejected == 0);
    CHECK(model_a.out.ticks == CC_TICKS);
    CHECK(fabs((double)model_a.out.t - 0.05 * CC_TICKS) < 1e-4);
    CHECK(port_logs == 2);
    /* a model that was never initialised is refused, nothing counted */
    static cm_model fresh;
    CHECK(cm_tick_loop(&fresh, 10, &st) == CM_ERR_NOT_READY);
    CHECK(st.rejected == 0 && st.ticks == 0);
}

/* Plant units: a 0.25 m inlet gap, bulk density 0.7 * 2700 kg/m^3. */
static void plant(void)
{
    const cm_plant pl = {(real_t)0.25, (real_t)(0.7 * 2700.0), (real_t)1.0,
                         (real_t)9.81};
    cm_plant_outputs po;
    real_t ph = 0, dt = 0, R = 0;
    CHECK(cm_plant_sample(&pl, (real_t)5000.0, &ph) == CM_OK);
    CHECK(cm_plant_dt(&pl, (real_t)0.008, &dt) == CM_OK);
    CHECK(cm_plant_stroke_rate(&pl, (real_t)6.25, &R) == CM_OK);
    CHECK(cm_to_plant(&pl, &model_b.out, &po) == CM_OK);
    (void)printf("client: 5000 Pa -> p_h %.4f, 8 ms -> dt %.4f, 6.25 Hz -> R "
                 "%.4f; instance b: %.1f t/h per metre, %.2f mm\n",
                 (double)ph, (double)dt, (double)R,
                 (double)po.throughput_tph, (double)po.size_mm);
}

int main(int argc, char **argv)
{
    char path[1024];
    if (argc != 2) {
        (void)fprintf(stderr, "usage: client OUTDIR\n");
        return 2;
    }
    const cm_abi *lib = cm_abi_library();
    CHECK(cm_abi_check() == CM_OK);
    (void)printf("client: library %s, capacity %ux%u, sizeof(cm_model) %lu\n",
                 lib->real_size == 4 ? "float" : "double", lib->max_nx,
                 lib->max_ny, (unsigned long)sizeof(cm_model));
    const struct {
        const char *name;
        double ph_high;
        int mode;
    } traces[] = {{"trace_a.csv", 1.2, 0}, {"trace_b.csv", 1.4, 0},
                  {"trace_loop.csv", 1.2, 1}, {"trace_hold.csv", 1.2, 2}};
    for (size_t i = 0; i < sizeof traces / sizeof traces[0]; i++) {
        (void)snprintf(path, sizeof path, "%s/%s", argv[1], traces[i].name);
        CHECK(cc_write_trace(path, traces[i].ph_high, traces[i].mode) == 0);
    }
    two_instances(argv[1]);
    plant();
    reinit(argv[1]);
    tick_loops(argv[1]);
    (void)printf("client: %s\n", failures ? "FAILED" : "ok");
    return failures ? 1 : 0;
}
