/*
 * client_common.h - what the installed-tree clients share (test code, C
 * and C++): the reference scene set the way `crusher run` sets it, the
 * test traces, and the per-tick CSV row in the format of `crusher run
 * --csv` (hal/host/hal_host.c), so that the outputs compare byte for byte.
 */
#ifndef CLIENT_COMMON_H
#define CLIENT_COMMON_H

#include <math.h>
#include <stdio.h>

#include "crusher.h"

#define CC_TICKS 100 /* five strokes at dt = 0.05, R = 1 */
#define CC_PI 3.14159265358979323846

/* An angle in degrees as the CLI converts it (in double, then real_t). */
static inline real_t cc_rad(double deg) { return (real_t)(deg * (CC_PI / 180.0)); }
static inline real_t cc_zeta(double deg) { return (real_t)tan(deg * (CC_PI / 180.0)); }

/* docs/scenes/reference.ini = the library defaults, with the angles
 * converted like the CLI does (identical in double; in float the CLI's
 * double tan() may differ from the library's tanf() in the last bit). */
static inline void cc_params(cm_model_params *p)
{
    cm_model_default_params(p);
    p->flow.theta = cc_rad(65.0);
    p->flow.rheo.zeta_s = cc_zeta(8.0);
    p->flow.rheo.zeta_2 = cc_zeta(75.0);
    p->flow.slip_base.zeta_w = cc_zeta(25.0);
    p->flow.slip_top.zeta_w = cc_zeta(25.0);
}

/* Tick k (1-based) of the stroke (25c), p_high ph_high, with bad samples:
 * NaN, negative, inf, above the sample bound (4 x the flow bound (19)), and
 * a stuck sensor that
 * repeats its reading for three ticks. */
static inline real_t cc_sample(int k, double ph_high)
{
    const double t = 0.05 * (double)k;
    switch (k) {
    case 7: return (real_t)NAN;
    case 8: return (real_t)-0.5;
    case 23: return (real_t)INFINITY;
    case 41: return (real_t)20.0; /* above the sample bound, 4 x 3.01 */
    case 42: return (real_t)-INFINITY;
    case 60: case 61: case 62: return cc_sample(59, ph_high); /* stuck */
    default: break;
    }
    return (real_t)(0.7 + (ph_high - 0.7) * (1.0 + sin(2.0 * CC_PI * t - 0.5 * CC_PI)));
}

/* Ticks of the client's HAL port: a failed read at CC_READ_FAIL. */
#define CC_READ_FAIL 30

/* The trace of the stroke for `crusher run --trace`, one sample a line.
 * mode 0: as is; 1: without tick CC_READ_FAIL (what the tick loop steps
 * in reject mode); 2: every refused sample and the failed read replaced
 * by the last accepted sample (what the hold mode steps). */
static inline int cc_write_trace(const char *path, double ph_high, int mode)
{
    FILE *f = fopen(path, "w");
    real_t last = cc_sample(1, ph_high);
    if (f == NULL) {
        return -1;
    }
    (void)fputs("ph\n", f);
    for (int k = 1; k <= CC_TICKS; k++) {
        real_t ph = cc_sample(k, ph_high);
        int bad = !(ph >= 0 && ph < (real_t)12.0) || k == CC_READ_FAIL;
        if (mode == 1 && k == CC_READ_FAIL) {
            continue;
        }
        if (mode == 2 && bad) {
            ph = last;
        }
        last = bad ? last : ph;
        (void)fprintf(f, "%.17g\n", (double)ph);
    }
    return fclose(f);
}

/* The header and one row, exactly as hal_host_csv_header / _row. */
static inline void cc_csv_header(FILE *out)
{
    (void)fputs("tick,t,ph,status,flow_status,newton_iters,residual,Q_out,"
                "mean_speed,speed_consistency,outlet_mean_speed,lambda_out,"
                "lambda_out_consistency,lambda_out_flux,slip_base,slip_top",
                out);
    for (int i = 0; i < CM_REF_POINTS; i++) {
        (void)fprintf(out, ",p_ref%d", i);
    }
    for (int i = 0; i < CM_REF_POINTS; i++) {
        (void)fprintf(out, ",lambda_ref%d", i);
    }
    (void)fputs(",tension,tick_kind,q_err_est,outside_envelope,lambda_tainted\n",
                out);
}

static inline void cc_csv_row(FILE *out, const cm_outputs *o)
{
    const double v[] = {(double)o->residual, (double)o->Q_out,
                        (double)o->mean_speed, (double)o->speed_consistency,
                        (double)o->outlet_mean_speed, (double)o->lambda_out,
                        (double)o->lambda_out_consistency,
                        (double)o->lambda_out_flux, (double)o->slip_base,
                        (double)o->slip_top};
    (void)fprintf(out, "%u,%.10g,%.10g,%d,%d,%d", o->ticks, (double)o->t,
                  (double)o->ph, o->status, o->flow_status, o->newton_iters);
    for (size_t k = 0; k < sizeof v / sizeof v[0]; k++) {
        (void)fprintf(out, ",%.10g", v[k]);
    }
    for (int i = 0; i < CM_REF_POINTS; i++) {
        (void)fprintf(out, ",%.10g", (double)o->p_ref[i]);
    }
    for (int i = 0; i < CM_REF_POINTS; i++) {
        (void)fprintf(out, ",%.10g", (double)o->lambda_ref[i]);
    }
    (void)fprintf(out, ",%d,%d,%.6g,%d,%d\n", o->tension, o->tick_kind,
                  (double)o->q_err_est, o->outside_envelope, o->lambda_tainted);
}

/* FNV-1a over an object: "untouched" without a second copy of it. */
static inline unsigned long long cc_hash(const void *p, size_t n)
{
    const unsigned char *b = (const unsigned char *)p;
    unsigned long long h = 1469598103934665603ull;
    for (size_t i = 0; i < n; i++) {
        h = (h ^ b[i]) * 1099511628211ull;
    }
    return h;
}

#endif
