/*
 * fuzz_step.c - libFuzzer harness: cm_model_init then cm_model_step, the
 * step contract of crusher.h, `make fuzz`.  Built with -DCM_FIRMWARE (the
 * firmware capacity CM_MAX_NX x CM_MAX_NY), the mesh and the continuation
 * taken small from the input so that an execution takes milliseconds.
 *
 * Input: one byte per parameter (decode_params: most values fall in a
 * range around the reference scene, the top byte values give the edges:
 * 0, negative, NaN, inf, a denormal, 1e300, ...), then up to MAX_STEPS
 * samples of two bytes (decode_sample: a value in [0, 2.5], NaN, +-inf,
 * negative, a repeat, the bound (19) itself).
 *
 * Asserted, besides the sanitizers:
 *  - init returned CM_OK  =>  every output is finite;
 *  - every step: CM_ERR_SAMPLE exactly for a bad sample (NaN, inf,
 *    negative, at or above the bound) after a good init, CM_ERR_NOT_READY
 *    before one; a refused sample leaves every byte of the model as it
 *    was (memcmp against a copy) and reports status REJECTED;
 *  - an accepted step's outputs are all finite.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "crusher.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define MAX_STEPS 8

static cm_model g_m, g_copy;

static void fail(const char *what, int k, double v)
{
    (void)fprintf(stderr, "fuzz_step: %s (step %d, value %.17g)\n", what, k,
                  v);
    abort();
}

/* ---- input decoding ----------------------------------------------------- */
typedef struct {
    const uint8_t *p;
    size_t n;
} reader;

static unsigned next_byte(reader *r)
{
    if (r->n == 0)
        return 0;
    r->n--;
    return *r->p++;
}

/* b < 240: lo + (hi - lo) b / 239; above: an edge value. */
static real_t decode(unsigned b, double lo, double hi)
{
    static const double edge[16] = {0.0,    -1.0,   NAN,   INFINITY,
                                    -INFINITY, 1e-310, 1e300, 1e-30,
                                    1e30,   -1e-9,  0.0,   0.0,
                                    0.0,    0.0,    0.0,   0.0};
    if (b < 240)
        return (real_t)(lo + (hi - lo) * (double)b / 239.0);
    if (b >= 250)
        return (real_t)(b % 2 ? hi : lo);
    return (real_t)edge[b - 240];
}

static real_t deg(unsigned b, double lo, double hi)
{
    return (real_t)((double)decode(b, lo, hi) * 3.14159265358979323846 /
                    180.0);
}

static real_t tan_deg(unsigned b, double lo, double hi)
{
    return (real_t)tan((double)deg(b, lo, hi));
}

static void decode_flow(reader *r, cm_flow_params *f)
{
    f->theta = deg(next_byte(r), 50.0, 75.0);
    f->rheo.zeta_s = tan_deg(next_byte(r), 0.0, 20.0);
    f->rheo.zeta_2 = tan_deg(next_byte(r), 65.0, 85.0);
    f->rheo.I0 = decode(next_byte(r), 1.0, 40.0);
    f->rheo.kappa = decode(next_byte(r), 0.4, 1.0);
    f->rheo.eps = decode(next_byte(r), 0.2, 3.0);
    f->slip_base.zeta_w = tan_deg(next_byte(r), 10.0, 40.0);
    f->slip_top.zeta_w = tan_deg(next_byte(r), 10.0, 40.0);
    f->channel.L = decode(next_byte(r), 1.5, 5.0);
    f->channel.h_out = decode(next_byte(r), 0.03, 0.5);
    f->channel.tan_alpha = tan_deg(next_byte(r), -12.0, 12.0);
    f->channel.tan_beta = tan_deg(next_byte(r), -12.0, 12.0);
    f->p_step = decode(next_byte(r), 0.0, 1.0);
    /* small meshes and few iterations keep an execution near 10 ms; one
     * input in 16 gets the full firmware capacity */
    f->nx = 1 + (int)(next_byte(r) % 8);
    f->ny = 1 + (int)(next_byte(r) % 2);
    if (next_byte(r) % 16 == 15) {
        f->nx = CM_MAX_NX;
        f->ny = CM_MAX_NY;
    }
    f->newton_iters = 1 + (int)(next_byte(r) % 6);
    f->continuation_steps = (int)(next_byte(r) % 5);
    f->continuation_iters = 1 + (int)(next_byte(r) % 4);
}

static real_t decode_params(reader *r, cm_model_params *p)
{
    cm_model_default_params(p);
    decode_flow(r, &p->flow);
    p->crush.delta = decode(next_byte(r), 0.0, 10.0);
    p->crush.T_c = decode(next_byte(r), 4.0, 15.0);
    p->crush.lambda_in = decode(next_byte(r), 0.02, 0.5);
    p->crush.x_crush = decode(next_byte(r), 0.0, 4.0);
    p->dt = decode(next_byte(r), 0.005, 0.2);
    p->avg_from = CM_R(0.0);
    p->avg_to = decode(next_byte(r), 0.0, 1.0);
    return decode(next_byte(r), 0.0, 2.0); /* ph0 */
}

static real_t decode_sample(reader *r, real_t prev)
{
    unsigned sel = next_byte(r), b = next_byte(r);
    if (sel < 200)
        return (real_t)(2.5 * (double)b / 255.0);
    if (sel < 210)
        return (real_t)NAN;
    if (sel < 220)
        return (real_t)INFINITY;
    if (sel < 225)
        return (real_t)-INFINITY;
    if (sel < 235)
        return (real_t)(-(double)b / 255.0 - 1e-12);
    if (sel < 250)
        return prev;
    return g_m.ph_hi; /* the bound itself is refused */
}

/* ---- checks ---------------------------------------------------------------- */
/* FUZZ_STEP_TRIAGE=1 in the environment skips the init check only, to
 * look for other findings while a known init defect is open (never in
 * CI: `make fuzz` does not set it). */
static int triage_init(void)
{
    static int v = -1;
    if (v < 0) {
        const char *e = getenv("FUZZ_STEP_TRIAGE");
        v = e != NULL && strcmp(e, "1") == 0;
    }
    return v;
}

static int outputs_finite(const cm_outputs *o)
{
    const real_t v[] = {o->t, o->residual, o->Q_out, o->Q_in, o->Q_wall,
                        o->mean_speed, o->speed_consistency,
                        o->outlet_mean_speed, o->lambda_out,
                        o->lambda_out_consistency, o->lambda_out_flux,
                        o->slip_base, o->slip_top, o->m2_Q_out,
                        o->m2_mean_speed, o->m2_speed_consistency,
                        o->m2_lambda_out, o->m2_lambda_out_consistency,
                        o->m2_lambda_out_flux};
    for (size_t k = 0; k < sizeof v / sizeof v[0]; k++)
        if (!isfinite(v[k]))
            return 0;
    for (int i = 0; i < CM_REF_POINTS; i++)
        if (!isfinite(o->p_ref[i]) || !isfinite(o->lambda_ref[i]))
            return 0;
    return 1;
}

static int bad_sample(real_t ph)
{
    return !isfinite(ph) || ph < CM_R(0.0) || ph >= g_m.ph_hi;
}

/* FUZZ_STEP_VERBOSE=1: print the decoded input (replaying a finding). */
static int verbose(void)
{
    static int v = -1;
    if (v < 0) {
        const char *e = getenv("FUZZ_STEP_VERBOSE");
        v = e != NULL && strcmp(e, "1") == 0;
    }
    return v;
}

static void print_params(const cm_model_params *p, real_t ph0, int rc)
{
    const cm_flow_params *f = &p->flow;
    (void)fprintf(stderr,
                  "theta %.9g zeta_s %.9g zeta_2 %.9g I0 %.9g kappa %.9g "
                  "eps %.9g zeta_w %.9g/%.9g L %.9g h_out %.9g tan_alpha "
                  "%.9g tan_beta %.9g p_step %.9g mesh %dx%d newton %d "
                  "cont %dx%d delta %.9g T_c %.9g lambda_in %.9g x_crush "
                  "%.9g dt %.9g ph0 %.17g -> init %d (ph_hi %.9g)\n",
                  (double)f->theta, (double)f->rheo.zeta_s,
                  (double)f->rheo.zeta_2, (double)f->rheo.I0,
                  (double)f->rheo.kappa, (double)f->rheo.eps,
                  (double)f->slip_base.zeta_w, (double)f->slip_top.zeta_w,
                  (double)f->channel.L, (double)f->channel.h_out,
                  (double)f->channel.tan_alpha, (double)f->channel.tan_beta,
                  (double)f->p_step, f->nx, f->ny, f->newton_iters,
                  f->continuation_steps, f->continuation_iters,
                  (double)p->crush.delta, (double)p->crush.T_c,
                  (double)p->crush.lambda_in, (double)p->crush.x_crush,
                  (double)p->dt, (double)ph0, rc, (double)g_m.ph_hi);
}

static void step_once(int k, real_t ph, int ready)
{
    cm_outputs o;
    int rc = 0;
    memcpy(&g_copy, &g_m, sizeof g_m);
    rc = cm_model_step(&g_m, ph, &o);
    if (verbose())
        (void)fprintf(stderr, "step %d: ph %.17g -> %d (status %d, Q_out "
                              "%.9g, lambda_out_flux %.9g)\n",
                      k, (double)ph, rc, o.status, (double)o.Q_out,
                      (double)o.lambda_out_flux);
    if (!ready && rc != CM_ERR_NOT_READY)
        fail("a step before a good init was not refused", k, (double)ph);
    if (ready && (rc == CM_ERR_SAMPLE) != bad_sample(ph))
        fail("sample refused iff bad", k, (double)ph);
    if (rc != CM_OK) {
        if (memcmp(&g_copy, &g_m, sizeof g_m) != 0)
            fail("a refused sample changed the model", k, (double)ph);
        if (o.status != CM_STEP_REJECTED)
            fail("a refused sample not reported REJECTED", k, (double)ph);
        return;
    }
    if (!outputs_finite(&o) || !outputs_finite(&g_m.out))
        fail("non-finite output after an accepted step", k, (double)ph);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    reader r = {data, size};
    cm_model_params prm;
    real_t ph0 = CM_R(0.0), ph = CM_R(0.0);
    int ready = 0, rc = 0;
    memset(&g_m, 0, sizeof g_m); /* a fresh model every input */
    ph0 = decode_params(&r, &prm);
    rc = cm_model_init(&g_m, &prm, ph0);
    ready = rc == CM_OK;
    if (verbose())
        print_params(&prm, ph0, rc);
    if (ready && !outputs_finite(&g_m.out) && !triage_init())
        fail("init returned CM_OK with a non-finite output", 0, (double)ph0);
    ph = ph0;
    for (int k = 1; k <= MAX_STEPS && r.n >= 2; k++) {
        ph = decode_sample(&r, ph);
        step_once(k, ph, ready);
    }
    return 0;
}
