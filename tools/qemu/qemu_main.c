/*
 * qemu_main.c - instructions per tick of the soft sensor on a Cortex-M,
 * counted under QEMU (make qemu, tools/qemu/count.sh, docs/firmware.md).
 *
 * Drives the public API only (cm_model_default_params, cm_model_init,
 * cm_model_step) with the reference stroke
 *     p_h(k dt) = ph_low + (ph_high - ph_low)(1 + sin(2 pi R k dt - pi/2)),
 * init at p_h(0) and ticks k = 1..ticks, as `crusher run` does on the host,
 * so the last tick's outputs can be compared with the host build.  Each
 * tick gets a new sample, so every tick is a full solve; a tick the model
 * skips is reported and fails the run.
 *
 * Options come from QEMU's -append string (semihosting SYS_GET_CMDLINE):
 * space-separated key=value, the keys of bind_keys() below.  Output: a human line, the
 * last tick's outputs, and one JSON line for scripts.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "crusher.h"
#include "semihost.h"
#include "startup.h"
#include "timer.h"

#ifndef QM_TARGET
#define QM_TARGET unknown
#endif
#define QM_STR2(x) #x
#define QM_STR(x) QM_STR2(x)

#ifdef CM_USE_FLOAT
#define QM_REAL "float"
#define QM_DIGITS 9 /* round-trip digits of float */
#else
#define QM_REAL "double"
#define QM_DIGITS 17
#endif

enum {
    QM_MAX_TICKS = 2000,   /* per-tick counts kept for the median       */
    QM_CMDLINE_MAX = 512,  /* -append string, with QEMU's argv[0] first */
    QM_LINE_MAX = 768,     /* one output line                           */
    QM_CHECK_ITERS = 100000,
    QM_EXIT_OK = 0,
    QM_EXIT_RUN = 1,       /* init refused, a sample rejected, a skip   */
    QM_EXIT_USAGE = 2      /* bad option                                */
};

static cm_model model; /* .bss, as in the example firmware */
static uint32_t tick_counts[QM_MAX_TICKS];
static char cmdline[QM_CMDLINE_MAX];
static char line[QM_LINE_MAX];

extern uint32_t __bss_start[], __bss_end[]; /* qemu.ld */

/* ---- options ------------------------------------------------------------ */
typedef struct {
    double ph_low, ph_high, R, dt; /* the stroke, in double as on the host */
    int ticks;
    int jump;      /* 1: the sample jumps between the stroke's ends     */
    int rom;       /* 1: the reduced tick of the trained reference model */
    int rom_iters, rom_fallback;
    int feed_classes; /* > 0: the CLI's default Rosin-Rammler feed on this
                       * many classes (docs/grading.md)               */
    int size_bench;   /* 1: after the run, count cm_size_step_sub alone
                       * at its last state for n = 1 .. capacity     */
} qm_stroke;

/* The reduced model of the reference scene, written by `crusher rom build
 * --c` (Makefile: build/rom/reference_rom.c), kept in flash. */
extern const cm_rom_basis cm_rom_trained;

typedef enum { QM_INT, QM_REAL_T, QM_DOUBLE } qm_kind;

typedef struct {
    const char *name;
    qm_kind kind;
    void *p;
    int set;
} qm_key;

enum { QM_NKEYS = 41 };

/* The keys: run length, mesh and Newton counts, the stroke (names of
 * `crusher run`), and model parameters under their firmware names
 * (cm_param_name); angles are left out to avoid a degree/radian trap. */
static void bind_keys(qm_key k[QM_NKEYS], cm_model_params *m, qm_stroke *s)
{
    cm_flow_params *f = &m->flow;
    const qm_key t[QM_NKEYS] = {
        {"ticks", QM_INT, &s->ticks, 0},
        {"nx", QM_INT, &f->nx, 0},
        {"ny", QM_INT, &f->ny, 0},
        {"newton_iters", QM_INT, &f->newton_iters, 0},
        {"continuation_steps", QM_INT, &f->continuation_steps, 0},
        {"continuation_iters", QM_INT, &f->continuation_iters, 0},
        {"bubbles", QM_INT, &f->bubbles, 0},
        {"quad", QM_INT, &f->quad, 0},
        {"predictor", QM_INT, &f->predictor, 0},
        {"grading", QM_REAL_T, &f->grading, 0},
        {"wall_grading", QM_REAL_T, &f->wall_grading, 0},
        {"tick_tol", QM_REAL_T, &f->tick_tol, 0},
        {"rescue_iters", QM_INT, &f->rescue_iters, 0},
        {"ph_low", QM_DOUBLE, &s->ph_low, 0},
        {"ph_high", QM_DOUBLE, &s->ph_high, 0},
        {"R", QM_DOUBLE, &s->R, 0},
        {"dt", QM_DOUBLE, &s->dt, 0},
        {"tol", QM_REAL_T, &f->tol, 0},
        {"eps", QM_REAL_T, &f->rheo.eps, 0},
        {"zeta_s", QM_REAL_T, &f->rheo.zeta_s, 0},
        {"zeta_2", QM_REAL_T, &f->rheo.zeta_2, 0},
        {"I0", QM_REAL_T, &f->rheo.I0, 0},
        {"kappa", QM_REAL_T, &f->rheo.kappa, 0},
        {"zeta_w_base", QM_REAL_T, &f->slip_base.zeta_w, 0},
        {"zeta_w_top", QM_REAL_T, &f->slip_top.zeta_w, 0},
        {"tau_omega", QM_REAL_T, &f->slip_base.tau_omega, 0},
        {"u_omega", QM_REAL_T, &f->slip_base.u_omega, 0},
        {"L", QM_REAL_T, &f->channel.L, 0},
        {"h_out", QM_REAL_T, &f->channel.h_out, 0},
        {"p_step", QM_REAL_T, &f->p_step, 0},
        {"delta", QM_REAL_T, &m->crush.delta, 0},
        {"T_c", QM_REAL_T, &m->crush.T_c, 0},
        {"lambda_in", QM_REAL_T, &m->crush.lambda_in, 0},
        {"jump", QM_INT, &s->jump, 0},
        {"rom", QM_INT, &s->rom, 0},
        {"rom_iters", QM_INT, &s->rom_iters, 0},
        {"rom_fallback", QM_INT, &s->rom_fallback, 0},
        {"feed_classes", QM_INT, &s->feed_classes, 0},
        {"breakage", QM_INT, &m->breakage, 0},
        {"cfl_max", QM_REAL_T, &m->cfl_max, 0},
        {"size_bench", QM_INT, &s->size_bench, 0},
    };
    memcpy(k, t, sizeof t);
}

static int is_digit(char c) { return c >= '0' && c <= '9'; }

/* Decimal number: [sign] digits [. digits] [e [sign] digits].  Up to 18
 * significant digits and a power of ten up to 22 the result is the
 * correctly rounded double (one exact division or multiplication), which
 * covers every value a scene uses; beyond, a few ulps.  All loops run at
 * most strlen(s) < QM_CMDLINE_MAX or a fixed count. */
static int parse_number(const char *s, double *out)
{
    static const double p10[23] = {
        1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
        1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
    uint64_t mant = 0u;
    int ndig = 0, e10 = 0, neg = 0;
    size_t i = 0;
    if (s[i] == '+' || s[i] == '-') {
        neg = s[i++] == '-';
    }
    for (int frac = 0; frac < 2; frac++) {
        for (; is_digit(s[i]); i++, ndig++) {
            if (mant < 100000000000000000u) {
                mant = mant * 10u + (uint64_t)(s[i] - '0');
                e10 -= frac;
            } else {
                e10 += 1 - frac; /* digit beyond the 18th: dropped */
            }
        }
        if (frac == 0 && s[i] == '.') {
            i++;
        } else {
            break;
        }
    }
    if (ndig == 0) {
        return -1;
    }
    if (s[i] == 'e' || s[i] == 'E') {
        int eneg = 0, ev = 0, edig = 0;
        i++;
        if (s[i] == '+' || s[i] == '-') {
            eneg = s[i++] == '-';
        }
        for (; is_digit(s[i]) && edig < 4; i++, edig++) {
            ev = ev * 10 + (s[i] - '0');
        }
        if (edig == 0) {
            return -1;
        }
        e10 += eneg ? -ev : ev;
    }
    if (s[i] != '\0') {
        return -1;
    }
    double v = (double)mant;
    for (int k = 0; k < 500 && e10 > 22; k++, e10 -= 22) {
        v *= p10[22];
    }
    for (int k = 0; k < 500 && e10 < -22; k++, e10 += 22) {
        v /= p10[22];
    }
    v = e10 < 0 ? v / p10[-e10] : v * p10[e10];
    *out = neg ? -v : v;
    return 0;
}

static int set_key(qm_key *k, const char *val)
{
    double v = 0.0;
    if (parse_number(val, &v) != 0) {
        return -1;
    }
    if (k->kind == QM_INT) {
        /* an integer in a range no count of the model exceeds */
        if (!(v >= -1e6 && v <= 1e6) || v != (double)(int)v) {
            return -1;
        }
        *(int *)k->p = (int)v;
    } else if (k->kind == QM_REAL_T) {
        *(real_t *)k->p = (real_t)v;
    } else {
        *(double *)k->p = v;
    }
    k->set = 1;
    return 0;
}

static int key_given(const qm_key *keys, const char *name)
{
    for (int j = 0; j < QM_NKEYS; j++) {
        if (strcmp(keys[j].name, name) == 0) {
            return keys[j].set;
        }
    }
    return 0;
}

static void say(const char *s) { qm_sh_write0(s); }

/* Tokens split at spaces, each key=value.  QEMU passes the image name
 * first (its argv[0]); a first token without '=' is taken as that. */
static int parse_cmdline(char *s, qm_key *keys)
{
    size_t i = 0;
    for (int tok = 0; i < QM_CMDLINE_MAX && s[i] != '\0'; tok++) {
        for (; i < QM_CMDLINE_MAX - 1u && s[i] == ' '; i++) {
        }
        const size_t start = i;
        for (; i < QM_CMDLINE_MAX - 1u && s[i] != ' ' && s[i] != '\0'; i++) {
        }
        if (i == start) {
            break;
        }
        const int more = s[i] == ' ';
        s[i] = '\0';
        char *name = &s[start];
        char *eq = strchr(name, '=');
        if (eq == NULL && tok == 0) {
            i += (size_t)more;
            continue;
        }
        qm_key *k = NULL;
        if (eq != NULL) {
            *eq = '\0';
            for (int j = 0; j < QM_NKEYS; j++) {
                if (strcmp(keys[j].name, name) == 0) {
                    k = &keys[j];
                }
            }
        }
        if (k == NULL || set_key(k, eq + 1) != 0) {
            if (eq != NULL) {
                *eq = '=';
            }
            (void)snprintf(line, sizeof line,
                           "QEMU " QM_STR(QM_TARGET) ": bad option '%s' "
                           "(key=value, keys:", name);
            say(line);
            for (int j = 0; j < QM_NKEYS; j++) {
                say(" ");
                say(keys[j].name);
            }
            say(")\n");
            return -1;
        }
        i += (size_t)more;
    }
    return 0;
}

/* ---- counting ------------------------------------------------------------ */
/* A 2-instruction loop run QM_CHECK_ITERS times: the counter must read
 * twice that (to one count), or the 40 instructions per count do not
 * hold (wrong -icount, wrong board). */
static uint64_t timer_check(void)
{
    uint32_t n = QM_CHECK_ITERS;
    const uint32_t t0 = qm_timer_now();
    __asm__ volatile("1:\n\tsubs %0, %0, #1\n\tbne 1b" : "+r"(n) : : "cc");
    const uint32_t t1 = qm_timer_now();
    return qm_timer_insn(t0, t1);
}

/* Insertion sort in place (n <= QM_MAX_TICKS, after the measurement:
 * the order of the ticks is not needed any more). */
static void order_counts(int n, uint32_t *min, uint64_t *med2, uint32_t *max)
{
    uint32_t *sorted = tick_counts;
    for (int i = 1; i < n; i++) {
        const uint32_t v = sorted[i];
        int j = i;
        for (; j > 0 && sorted[j - 1] > v; j--) {
            sorted[j] = sorted[j - 1];
        }
        sorted[j] = v;
    }
    *min = sorted[0];
    *max = sorted[n - 1];
    /* twice the median in counts: the two middle values summed */
    *med2 = (uint64_t)sorted[(n - 1) / 2] + sorted[n / 2];
}

/* newlib-nano's printf has no %llu. */
static const char *u64(char buf[24], uint64_t v)
{
    char *p = &buf[23];
    *p = '\0';
    do {
        *--p = (char)('0' + (int)(v % 10u));
        v /= 10u;
    } while (v != 0u && p > buf);
    return p;
}

static double mega(uint64_t insn) { return (double)insn * 1e-6; }

typedef struct {
    int rc;                   /* cm_model_init                         */
    uint64_t init, med, min, max, check;
    int ok, degraded, rejected, skipped, size_skipped, ticks;
    int hmin, hmax;           /* line-search halvings per tick          */
    int smin, smax;           /* lambda sub-steps per tick              */
    int rom_rc;               /* cm_model_set_rom (0 without rom=1)     */
    int reduced, fallback;    /* reduced ticks, fallbacks among them    */
    uint32_t stack;           /* the stack's peak over init and ticks   */
    cm_outputs out;
} qm_result;

static const char *status_name(const qm_result *r)
{
    if (r->rc != CM_OK || r->rom_rc != CM_OK || r->rejected > 0 ||
        r->skipped > 0) {
        return "error";
    }
    return r->degraded > 0 ? "degraded" : "ok";
}

static void run(const cm_model_params *prm, const qm_stroke *s, qm_result *r)
{
    const real_t lo = (real_t)s->ph_low, hi = (real_t)s->ph_high;
    const real_t R = (real_t)s->R;
    const real_t ph0 = cm_stroke_ph(lo, hi, R, CM_R(0.0));
    uint32_t t0 = qm_timer_now();
#if CM_FULL_ORDER
    r->rc = cm_model_init(&model, prm, ph0);
#else /* the loaded-model image: the init from the trained model */
    r->rc = cm_model_init_rom(&model, prm, ph0, &cm_rom_trained);
#endif
    uint32_t t1 = qm_timer_now();
    r->init = qm_timer_insn(t0, t1);
    r->out = model.out;
    if (r->rc == CM_OK && (s->rom || !CM_FULL_ORDER)) {
        r->rom_rc = CM_FULL_ORDER ? cm_model_set_rom(&model, &cm_rom_trained)
                                  : CM_OK;
        if (r->rom_rc == CM_OK) {
            r->rom_rc = cm_model_set_rom_options(
                &model, s->rom_iters > 0 ? s->rom_iters : model.rom.iters,
                s->rom_fallback);
        }
    }
    if (r->rc != CM_OK || r->rom_rc != CM_OK) {
        return;
    }
    for (int k = 1; k <= s->ticks; k++) {
        /* t in double then rounded, as the host's generator does; with
         * jump the stroke's two ends in turn */
        const real_t ph =
            s->jump ? (k % 2 ? hi + hi - lo : lo)
                    : cm_stroke_ph(lo, hi, R, (real_t)((double)k * s->dt));
        cm_outputs o;
        t0 = qm_timer_now();
        (void)cm_model_step(&model, ph, &o);
        t1 = qm_timer_now();
        tick_counts[k - 1] = t1 - t0;
        r->ticks = k;
        r->ok += o.status == CM_STEP_OK;
        r->degraded += o.status == CM_STEP_DEGRADED;
        r->rejected += o.status == CM_STEP_REJECTED;
        r->skipped += o.flow_skipped != 0;
        r->size_skipped += o.size_skipped != 0;
        r->hmin = k == 1 || o.halvings < r->hmin ? o.halvings : r->hmin;
        r->hmax = o.halvings > r->hmax ? o.halvings : r->hmax;
        r->smin = k == 1 || o.size_substeps < r->smin ? o.size_substeps
                                                      : r->smin;
        r->smax = o.size_substeps > r->smax ? o.size_substeps : r->smax;
        r->reduced += o.tick_kind != CM_TICK_FULL;
        r->fallback += o.tick_kind == CM_TICK_FALLBACK;
        r->out = o;
    }
    uint32_t mn = 0u, mx = 0u;
    uint64_t med2 = 0u;
    order_counts(s->ticks, &mn, &med2, &mx);
    r->min = (uint64_t)mn * QM_INSN_PER_COUNT;
    r->max = (uint64_t)mx * QM_INSN_PER_COUNT;
    r->med = med2 * QM_INSN_PER_COUNT / 2u;
}

/* The lambda update alone at the model's last state, n sub-steps for
 * n = 1 .. CM_SIZE_MAX_SUBSTEPS (one size; the cost of a sub-step). */
static void size_bench(void)
{
    static real_t lam[CM_FLOW_MAX_NODE];
    char a[24];
    for (int n = 1; n <= CM_SIZE_MAX_SUBSTEPS; n++) {
        uint32_t t0 = qm_timer_now();
        (void)cm_size_step_sub(&model.grid, &model.prm.crush, model.flow.st.q,
                               model.prm.dt, n, model.flow.lambda, lam);
        uint32_t t1 = qm_timer_now();
        (void)snprintf(line, sizeof line,
                       "QEMU %s size_step n=%d: %s instructions\n",
                       QM_STR(QM_TARGET), n, u64(a, qm_timer_insn(t0, t1)));
        say(line);
    }
}

/* ---- report ------------------------------------------------------------- */
static void report(const cm_model_params *prm, const qm_stroke *s,
                   const qm_result *r)
{
    const uintptr_t bss = (uintptr_t)__bss_end - (uintptr_t)__bss_start;
    const cm_flow_params *f = &prm->flow;
    const cm_outputs *o = &r->out;
    char a[24], b[24], c[24], d[24], e[24];

    (void)snprintf(line, sizeof line,
                   "QEMU %s %s nx=%d ny=%d newton_iters=%d ticks=%d: ",
                   QM_STR(QM_TARGET), QM_REAL, f->nx, f->ny, f->newton_iters,
                   s->ticks);
    say(line);
    if (r->rc != CM_OK) {
        const char *pn = cm_param_name(r->rc);
        (void)snprintf(line, sizeof line, "init failed, rc %d (%s)\n", r->rc,
                       pn != NULL ? pn : "-");
    } else {
        (void)snprintf(line, sizeof line,
                       "init %.1f M, tick median %.2f M, worst %.2f M, "
                       "cm_model %lu B (image bss %lu B), status ok=%d "
                       "degraded=%d rejected=%d skipped=%d\n",
                       mega(r->init), mega(r->med), mega(r->max),
                       (unsigned long)sizeof model, (unsigned long)bss, r->ok,
                       r->degraded, r->rejected, r->skipped);
    }
    say(line);
    if (r->rc == CM_OK) {
        (void)snprintf(line, sizeof line,
                       "QEMU %s tick %u: t %.10g p_h %.10g Q_out %.10g "
                       "mean_speed %.10g lambda_out_flux %.10g residual "
                       "%.10g newton_iters %d (timer check %s of %d)\n",
                       QM_STR(QM_TARGET), o->ticks, (double)o->t,
                       (double)o->ph, (double)o->Q_out, (double)o->mean_speed,
                       (double)o->lambda_out_flux, (double)o->residual,
                       o->newton_iters, u64(a, r->check),
                       2 * QM_CHECK_ITERS);
        say(line);
    }
    (void)snprintf(line, sizeof line,
                   "{\"target\":\"%s\",\"real\":\"%s\",\"nx\":%d,\"ny\":%d,"
                   "\"cap_nx\":%d,\"cap_ny\":%d,\"newton_iters\":%d,"
                   "\"ticks\":%d,\"init_rc\":%d,\"init_insn\":%s,"
                   "\"tick_median_insn\":%s,\"tick_min_insn\":%s,"
                   "\"tick_worst_insn\":%s,\"insn_per_count\":%u,"
                   "\"timer_check_insn\":%s,",
                   QM_STR(QM_TARGET), QM_REAL, f->nx, f->ny, CM_MAX_NX,
                   CM_MAX_NY, f->newton_iters, s->ticks, r->rc,
                   u64(a, r->init), u64(b, r->med), u64(c, r->min),
                   u64(d, r->max), QM_INSN_PER_COUNT, u64(e, r->check));
    say(line);
    (void)snprintf(line, sizeof line,
                   "\"model_bytes\":%lu,\"bss\":%lu,"
                   "\"ok\":%d,\"degraded\":%d,\"rejected\":%d,"
                   "\"flow_skipped\":%d,\"size_skipped\":%d,"
                   "\"halvings_min\":%d,\"halvings_max\":%d,\"wcet_probe\":%d,"
                   "\"substeps_min\":%d,\"substeps_max\":%d,"
                   "\"rom\":%d,\"rom_rc\":%d,\"reduced\":%d,\"fallback\":%d,"
                   "\"jump\":%d,\"full_order\":%d,\"stack_peak\":%lu,"
                   "\"Q_out\":%.*g,\"mean_speed\":%.*g,"
                   "\"lambda_out_flux\":%.*g,\"status\":\"%s\"}\n",
                   (unsigned long)sizeof model, (unsigned long)bss, r->ok,
                   r->degraded, r->rejected, r->skipped, r->size_skipped,
                   r->hmin, r->hmax, CM_FLOW_WCET_PROBE, r->smin, r->smax,
                   s->rom || !CM_FULL_ORDER, r->rom_rc,
                   r->reduced, r->fallback, s->jump, CM_FULL_ORDER,
                   (unsigned long)r->stack, QM_DIGITS,
                   (double)o->Q_out, QM_DIGITS,
                   (double)o->mean_speed, QM_DIGITS,
                   (double)o->lambda_out_flux, status_name(r));
    say(line);
}

int main(void)
{
    static cm_model_params prm;
    static qm_key keys[QM_NKEYS];
    static qm_result res;
    /* the reference stroke; the fallback on where the full tick is built */
    qm_stroke s = {0.7, 1.2, 1.0, 0.05, 40, 0, 0, 0, CM_FULL_ORDER, 0, 0};

    qm_timer_start();
    cm_model_default_params(&prm);
    bind_keys(keys, &prm, &s);
    if (qm_sh_cmdline(cmdline, sizeof cmdline) != 0 ||
        parse_cmdline(cmdline, keys) != 0) {
        return QM_EXIT_USAGE;
    }
    if (s.ticks < 1 || s.ticks > QM_MAX_TICKS) {
        (void)snprintf(line, sizeof line, "QEMU: ticks must be in [1, %d]\n",
                       QM_MAX_TICKS);
        say(line);
        return QM_EXIT_USAGE;
    }
    /* the host's rules: lambda_in follows h_out unless set; one set of
     * smoothing constants for both walls */
    if (!key_given(keys, "lambda_in")) {
        prm.crush.lambda_in = prm.flow.channel.h_out;
    }
    prm.flow.slip_top.tau_omega = prm.flow.slip_base.tau_omega;
    prm.flow.slip_top.u_omega = prm.flow.slip_base.u_omega;
    prm.dt = (real_t)s.dt;
    if (s.feed_classes != 0 &&
        cm_grading_rosin_rammler(&prm.feed, s.feed_classes, CM_R(0.2),
                                 CM_SQRT(CM_R(2.0)), CM_R(0.1),
                                 CM_R(2.0)) != CM_OK) {
        say("QEMU: feed_classes must be in [1, 16]\n");
        return QM_EXIT_USAGE;
    }

    res.check = timer_check();
    run(&prm, &s, &res);
    res.stack = qm_stack_peak(); /* before the report's printf */
    report(&prm, &s, &res);
    if (s.size_bench && res.rc == CM_OK) {
        size_bench();
    }
    /* within one count of the loop's instructions (plus its set-up) */
    const uint64_t want = 2u * (uint64_t)QM_CHECK_ITERS;
    if (res.check + 2u * (uint64_t)QM_INSN_PER_COUNT < want ||
        res.check > want + 2u * (uint64_t)QM_INSN_PER_COUNT) {
        say("QEMU: timer check failed: not 40 instructions per count "
            "(run with -icount shift=0 on an MPS2 board)\n");
        return QM_EXIT_RUN;
    }
    return strcmp(status_name(&res), "error") == 0 ? QM_EXIT_RUN : QM_EXIT_OK;
}
