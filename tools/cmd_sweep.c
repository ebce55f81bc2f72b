/* cmd_sweep.c - `crusher sweep KEY v1,v2,...`: the paper's section 5.1 /
 * 5.2 protocol (continuation on one parameter at the switch time). */
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "cli.h"
#include "host/hal_host.h"
#include "keys.h"
#include "runner.h"
#include "runplots.h"

#define DEFAULT_SWITCH 50.0 /* the paper's continuation time (sec. 5) */
#define VALUE_LEN 64

enum { OPT_JSON, OPT_SVG, OPT_SWITCH, N_OPTS };

static const ct_opt k_opts[N_OPTS] = {
    {"--json", NULL, "stdout: only the JSON lines (other lines to stderr)"},
    {"--svg", "FILE", "the four M_2 measures against the value (fig. 23/24)"},
    {"--switch", "T", "continuation time (default 50, the paper's)"},
};

/* Sweepable keys: the caller-side stroke generator, and the crushing
 * constants that cm_model_set_crush changes between ticks. */
typedef struct {
    const char *name;
    int stroke;      /* 1: generator key, 0: cm_crush member */
    size_t off;      /* offset in ct_run_keys (all) and in cm_crush */
    size_t crush_off;
} sweep_key;

#define SK_STROKE(f) {#f, 1, offsetof(ct_run_keys, f), 0}
#define SK_CRUSH(f) {#f, 0, offsetof(ct_run_keys, f), offsetof(cm_crush, f)}

static const sweep_key k_sweep[] = {
    SK_STROKE(ph_low), SK_STROKE(ph_high), SK_STROKE(R),
    SK_CRUSH(delta),   SK_CRUSH(T_c),      SK_CRUSH(upsilon),
    SK_CRUSH(psi),     SK_CRUSH(x_crush),  SK_CRUSH(c),
    SK_CRUSH(E_e),     SK_CRUSH(s_c),      SK_CRUSH(lambda_in),
};
#define N_SWEEP ((int)(sizeof k_sweep / sizeof k_sweep[0]))

static void sweepable_list(char *buf, size_t size)
{
    size_t len = 0;
    buf[0] = '\0';
    for (int i = 0; i < N_SWEEP && len < size; i++)
        len += (size_t)snprintf(buf + len, size - len, "%s%s", i ? ", " : "",
                                k_sweep[i].name);
}

static void help_text(FILE *f)
{
    char list[256];
    sweepable_list(list, sizeof list);
    (void)fprintf(
        f,
        "usage: crusher sweep KEY v1,v2,... [scene.ini] [--set key=value]... "
        "[--switch T] [--json] [--svg FILE]\n\n"
        "The paper's protocol (sec. 5.1, 5.2): run the scene from t = 0 to\n"
        "the switch time T (default 50); then, for each value v, continue\n"
        "from a copy of that state with KEY = v up to t_end, and report the\n"
        "time means M_2 over [avg_from, avg_to] (default [59, 75]).\n"
        "Sweepable keys: %s.\n"
        "R changes with a continuous stroke phase; ph_low and ph_high change\n"
        "the generator (p_h(50) = ph_low for every R at the defaults); the\n"
        "crushing keys go through cm_model_set_crush.\n"
        "Output: one JSON line per value, run's --json fields with \"key\"\n"
        "and \"value\" first; ticks, rejected and degraded count the whole\n"
        "run from t = 0.\n\n",
        list);
    ct_opts_help(k_opts, N_OPTS, f);
    (void)fputs("\nKeys: those of 'crusher run' (see crusher run --help).\n",
                f);
    (void)fputs("Exit status: 0 ok, 1 I/O failure, 2 bad option, key, value "
                "list, scene file, or a key that cannot be swept.\n",
                f);
}

void ct_help_sweep(FILE *f) { help_text(f); }

/* ---- input ------------------------------------------------------------------- */
typedef struct {
    ct_keyset k;
    ct_args a;
    const sweep_key *key;
    cm_model_params prm;
    ct_sweep_result res;
    char text[CT_SWEEP_MAX][VALUE_LEN];
    double t_switch;
    int k_switch, nticks;
    FILE *info; /* header and "wrote" lines */
} sweep_job;

static double *run_field(ct_keyset *k, const sweep_key *sk)
{
    return (double *)(void *)((char *)&k->run + sk->off);
}

static int find_key(const ct_io *io, sweep_job *j, const char *name)
{
    char list[256];
    for (int i = 0; i < N_SWEEP; i++) {
        if (strcmp(k_sweep[i].name, name) == 0) {
            j->key = &k_sweep[i];
            return 0;
        }
    }
    sweepable_list(list, sizeof list);
    ct_errorf(io, "%s key '%.80s' cannot be swept (sweepable: %s)",
              ct_params_find(&j->k.ps, name) ? "the" : "unknown", name, list);
    return CT_EXIT_USAGE;
}

/* One value: range-checked by the key table, cross-checked like a --set,
 * then the key is put back to its scene value. */
static int check_value(sweep_job *j, const char *text, double *v)
{
    double *field = run_field(&j->k, j->key);
    double base = *field;
    int rc = ct_params_assign(&j->k.ps, j->key->name, text, "value list",
                              CT_FROM_CMDLINE);
    if (rc == 0)
        rc = ct_keys_check_2d(&j->k);
    *v = *field;
    *field = base;
    return rc;
}

static int parse_values(const ct_io *io, sweep_job *j, const char *list)
{
    const char *c = list;
    j->res.n = 0;
    for (;;) {
        size_t len = strcspn(c, ",");
        if (j->res.n >= CT_SWEEP_MAX || len == 0 || len >= VALUE_LEN) {
            ct_errorf(io, "bad value list '%.80s' (1 to %d comma-separated "
                          "numbers)",
                      list, CT_SWEEP_MAX);
            return CT_EXIT_USAGE;
        }
        memcpy(j->text[j->res.n], c, len);
        j->text[j->res.n][len] = '\0';
        if (check_value(j, j->text[j->res.n], &j->res.v[j->res.n]) != 0)
            return CT_EXIT_USAGE;
        j->res.n++;
        if (c[len] == '\0')
            return 0;
        c += len + 1;
    }
}

static int read_switch(const ct_io *io, sweep_job *j)
{
    const ct_run_keys *r = &j->k.run;
    double t = DEFAULT_SWITCH;
    if (j->a.given[OPT_SWITCH] &&
        ct_parse_real(j->a.value[OPT_SWITCH], &t) != 0)
        t = -1.0;
    j->nticks = ct_keys_ticks(r);
    j->k_switch = t >= 0.0 ? (int)lround(t / r->dt) : -1;
    if (j->k_switch < 0 || j->k_switch > j->nticks) {
        ct_errorf(io, "bad value for '--switch': '%s' (must be in [0, t_end "
                      "= %g])",
                  j->a.given[OPT_SWITCH] ? j->a.value[OPT_SWITCH] : "50",
                  r->t_end);
        return CT_EXIT_USAGE;
    }
    j->t_switch = (double)j->k_switch * r->dt;
    return 0;
}

static int read_inputs(const ct_io *io, sweep_job *j, int argc, char **argv)
{
    int rc = ct_args_parse(io, k_opts, N_OPTS, 3, argc, argv, &j->a);
    if (rc != 0 || j->a.help)
        return rc;
    if (j->a.npos < 2) {
        ct_errorf(io, "usage: crusher sweep KEY v1,v2,... [scene.ini]");
        return CT_EXIT_USAGE;
    }
    rc = find_key(io, j, j->a.pos[0]);
    if (rc == 0)
        rc = ct_args_apply(&j->k.ps, &j->a, j->a.npos > 2 ? j->a.pos[2] : NULL);
    if (rc == 0)
        rc = ct_keys_check_2d(&j->k);
    if (rc != 0)
        return rc;
    ct_keys_note_ignored(&j->k);
    ct_keys_fill_model(&j->k, &j->prm);
    rc = parse_values(io, j, j->a.pos[1]);
    return rc == 0 ? read_switch(io, j) : rc;
}

/* ---- the sweep ------------------------------------------------------------- */
static void run_ticks(ct_runner *r, const ct_stroke_gen *g, int k0, int k1)
{
    for (int k = k0; k <= k1; k++)
        ct_run_tick(r, k, ct_stroke_at(g, (double)k * r->dt));
}

static int apply_value(const ct_io *io, const sweep_job *j, ct_runner *r,
                       ct_stroke_gen *g, double v)
{
    cm_crush cr;
    int rc = 0;
    if (strcmp(j->key->name, "ph_low") == 0)
        g->ph_low = v;
    else if (strcmp(j->key->name, "ph_high") == 0)
        g->ph_high = v;
    else if (strcmp(j->key->name, "R") == 0)
        ct_stroke_set_R(g, v, j->t_switch);
    if (j->key->stroke)
        return 0;
    cr = r->m->prm.crush;
    *(real_t *)(void *)((char *)&cr + j->key->crush_off) = (real_t)v;
    rc = cm_model_set_crush(r->m, &cr);
    if (rc == CM_OK)
        return 0;
    ct_errorf(io, "bad value for '%s': '%.10g' (refused by "
                  "cm_model_set_crush: %s)",
              j->key->name, v, ct_keys_cli_name(cm_param_name(rc)));
    return CT_EXIT_USAGE;
}

static void store_result(sweep_job *j, int i, const ct_runner *r)
{
    const cm_outputs *o = &r->m->out;
    int empty = o->m2_count <= 0;
    j->res.lam[i] = empty ? NAN : (double)o->m2_lambda_out;
    j->res.lam_sd[i] = empty ? NAN : (double)o->m2_lambda_out_consistency;
    j->res.speed[i] = empty ? NAN : (double)o->m2_mean_speed;
    j->res.speed_sd[i] = empty ? NAN : (double)o->m2_speed_consistency;
    j->res.not_ok[i] = r->st.degraded > 0 || r->st.rejected > 0;
}

static int one_value(const ct_io *io, sweep_job *j, ct_runner *r, int i,
                     const ct_stroke_gen *base)
{
    ct_stroke_gen g = *base;
    int rc = 0;
    ct_run_restore(r);
    rc = apply_value(io, j, r, &g, j->res.v[i]);
    if (rc != 0)
        return rc;
    run_ticks(r, &g, j->k_switch + 1, j->nticks);
    ct_run_json(io->out, r, j->key->name, j->res.v[i]);
    (void)fflush(io->out);
    store_result(j, i, r);
    (void)fprintf(io->err ? io->err : stderr,
                  "crusher: sweep: %s = %s done (%d of %d, %.1f s)\n",
                  j->key->name, j->text[i], i + 1, j->res.n,
                  (double)(hal_time_us() - r->t0_us) * 1e-6);
    return 0;
}

static int any_not_ok(const ct_sweep_result *r)
{
    for (int i = 0; i < r->n; i++)
        if (r->not_ok[i])
            return 1;
    return 0;
}

static int write_figure(const ct_io *io, const sweep_job *j)
{
    static char title[200], sub[400];
    const char *fig = strcmp(j->key->name, "R") == 0         ? " (cf. paper fig. 23)"
                      : strcmp(j->key->name, "ph_high") == 0 ? " (cf. paper fig. 24)"
                                                             : "";
    const ct_run_keys *rk = &j->k.run;
    (void)snprintf(title, sizeof title, "M_{2} measures against %s%s",
                   j->key->name, fig);
    (void)snprintf(sub, sizeof sub,
                   "reference scene run to t = %g, then %s = v to t = %g; "
                   "M_{2}: time means over t \u2208 [%g, %g]\n"
                   "mesh %dx%d, dt = %g; \u03bb_{out}: the outlet line x = 0; "
                   "|u| over \u03a9%s",
                   j->t_switch, j->key->name, (double)j->nticks * rk->dt,
                   rk->avg_from, rk->avg_to, j->prm.flow.nx, j->prm.flow.ny,
                   rk->dt, any_not_ok(&j->res)
                               ? "; \u00d7: the run had degraded or "
                                 "rejected ticks"
                               : "");
    if (ct_sweep_figure(io, j->a.value[OPT_SVG], j->key->name, &j->res, title,
                        sub) != 0)
        return CT_EXIT_FAIL;
    (void)fprintf(j->info, "wrote %s\n", j->a.value[OPT_SVG]);
    return 0;
}

static int sweep(const ct_io *io, sweep_job *j)
{
    static ct_runner r;
    const ct_run_keys *rk = &j->k.run;
    const ct_stroke_gen base = {rk->ph_low, rk->ph_high, rk->R, 0.0};
    int rc = ct_run_init(&r, io, &j->prm, ct_stroke_at(&base, 0.0));
    if (rc != CM_OK)
        return ct_run_init_error(io, rc, &j->prm, "ph_low", rk->ph_low,
                                 (double)r.m->flow.ph_reached);
    r.gap_m = j->k.feed.gap_mm * 1e-3; /* the grading outputs in mm */
    (void)fprintf(j->info,
                  "sweep: %s over %d values; t = 0..%g with the scene, "
                  "then each value to t = %g; M_2 over [%g, %g]\n",
                  j->key->name, j->res.n, j->t_switch,
                  (double)j->nticks * rk->dt, rk->avg_from, rk->avg_to);
    run_ticks(&r, &base, 1, j->k_switch);
    ct_run_save(&r);
    for (int i = 0; i < j->res.n && rc == 0; i++)
        rc = one_value(io, j, &r, i, &base);
    if (rc == 0 && j->a.given[OPT_SVG])
        rc = write_figure(io, j);
    return rc;
}

int ct_cmd_sweep(const ct_io *io, int argc, char **argv)
{
    static sweep_job j;
    int rc = 0;
    memset(&j, 0, sizeof j);
    ct_keys_bind_2d(&j.k, io, 1);
    rc = read_inputs(io, &j, argc, argv);
    if (rc != 0 || j.a.help) {
        if (j.a.help)
            help_text(io->out);
        return rc;
    }
    j.info = j.a.given[OPT_JSON] ? (io->err ? io->err : stderr) : io->out;
    return sweep(io, &j);
}
