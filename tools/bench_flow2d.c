/*
 * bench_flow2d.c - error against cost of the 2D flow solver (issue 3,
 * section 6).  Host tool, not a test: prints markdown for docs/flow2d.md.
 *
 * For every mesh and p_h:
 *   - the converged solution (cold start by continuation, 12 iterations at
 *     the target) gives Q_out and mean_speed; their error is taken against
 *     the last (finest) mesh of the list;
 *   - the per-tick case: the converged state at p_h -/+ dph (the largest
 *     change of p_h in one tick of the reference stroke, eq. (25c) with
 *     R = 1, dt = 0.05: (p_high - p_low) 2 pi R dt = 0.157) is the warm
 *     start; Newton is run one iteration at a time to count the iterations
 *     until ||r|| <= tol r_scale and until Q_out and mean_speed are within
 *     0.1 % of converged (worst of the two sides);
 *   - the time of one cm_flow_solve with that many iterations, median of
 *     the repeats, from the same warm start.
 */
#include "bench_flow2d.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "crusher.h"
#include "svg.h"
#include "util.h"

#define BF_MAX_MESH 24
#define BF_MAX_PH 8
#define BF_MAX_REP 101
#define BF_WARM_ITERS 12 /* per-iteration history of the warm solve */

static cm_flow bf;            /* ~32 MB at the host capacity */
static cm_flow_state bf_conv; /* converged at the p_h measured      */
static cm_flow_state bf_warm; /* converged at p_h -/+ dph: warm start */

typedef struct {
    int nx, ny;
} bf_mesh;

typedef struct {
    int nmesh, nph, repeats, bubbles, quad;
    int cont_steps, cont_iters;
    bf_mesh mesh[BF_MAX_MESH];
    double ph[BF_MAX_PH];
    double dph;
    const char *svg; /* --svg FILE: the Pareto plot, or NULL */
} bf_opts;

typedef struct {
    int status;          /* converged solve                     */
    double Q, S;         /* Q_out, mean_speed (converged)        */
    double init_s;       /* cold init (continuation) time [s]    */
    int it_tol, it_out;  /* iterations needed (tol, outputs)     */
    double solve_ms;     /* median time of one per-tick solve    */
} bf_result;

static bf_result bf_res[BF_MAX_MESH][BF_MAX_PH];

static double bf_now(void)
{
    struct timespec t;
    (void)clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int bf_cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double bf_median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof(double), bf_cmp);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* ---- options -------------------------------------------------------- */

/* One positive decimal integer at *s; advances *s.  -1 on error. */
static int bf_int(const char **s, int *v)
{
    char *end = NULL;
    long x = strtol(*s, &end, 10);
    if (end == *s || x < 1 || x > 100000) {
        return -1;
    }
    *v = (int)x;
    *s = end;
    return 0;
}

static int bf_parse_meshes(const char *s, bf_opts *o)
{
    o->nmesh = 0;
    while (*s != '\0') {
        int nx, ny;
        if (o->nmesh >= BF_MAX_MESH || bf_int(&s, &nx) != 0 || *s != 'x') {
            return -1;
        }
        s++;
        if (bf_int(&s, &ny) != 0) {
            return -1;
        }
        o->mesh[o->nmesh].nx = nx;
        o->mesh[o->nmesh].ny = ny;
        o->nmesh++;
        if (*s == ',') {
            s++;
        } else if (*s != '\0') {
            return -1;
        }
    }
    return o->nmesh > 0 ? 0 : -1;
}

static int bf_parse_ph(const char *s, bf_opts *o)
{
    char buf[256];
    if (strlen(s) >= sizeof(buf)) {
        return -1;
    }
    memcpy(buf, s, strlen(s) + 1);
    o->nph = 0;
    char *save = NULL;
    for (char *t = strtok_r(buf, ",", &save); t != NULL;
         t = strtok_r(NULL, ",", &save)) {
        if (o->nph >= BF_MAX_PH || ct_parse_real(t, &o->ph[o->nph]) != 0) {
            return -1;
        }
        o->nph++;
    }
    return o->nph > 0 ? 0 : -1;
}

static void bf_defaults(bf_opts *o)
{
    static const bf_mesh m[] = {{8, 2},   {12, 3},  {16, 4},  {24, 4},
                                {24, 6},  {32, 6},  {32, 8},  {48, 12},
                                {64, 16}, {96, 24}, {128, 32}};
    o->nmesh = (int)(sizeof(m) / sizeof(m[0]));
    memcpy(o->mesh, m, sizeof(m));
    o->nph = 3;
    o->ph[0] = 0.7;
    o->ph[1] = 1.2;
    o->ph[2] = 1.7;
    o->repeats = 7;
    o->dph = 0.157;
    o->bubbles = CM_FLOW_DEFAULT_BUBBLES;
    o->quad = 0; /* 0: the default rule, 3 with bubbles = 3 */
    o->cont_steps = CM_FLOW_DEFAULT_CONT_STEPS;
    o->cont_iters = CM_FLOW_DEFAULT_CONT_ITERS;
    o->svg = NULL;
}

static int bf_option(bf_opts *o, const char *key, const char *val)
{
    int iv;
    if (strcmp(key, "--meshes") == 0) {
        return bf_parse_meshes(val, o);
    }
    if (strcmp(key, "--ph") == 0) {
        return bf_parse_ph(val, o);
    }
    if (strcmp(key, "--svg") == 0) {
        o->svg = val;
        return 0;
    }
    if (strcmp(key, "--dph") == 0) {
        return ct_parse_real(val, &o->dph);
    }
    if (strcmp(key, "--repeats") == 0) {
        if (ct_parse_int(val, &iv) != 0 || iv < 1 || iv > BF_MAX_REP) {
            return -1;
        }
        o->repeats = iv;
        return 0;
    }
    if (strcmp(key, "--cont-steps") == 0) {
        if (ct_parse_int(val, &iv) != 0 || iv < 0 || iv > CM_FLOW_MAX_CONT) {
            return -1;
        }
        o->cont_steps = iv;
        return 0;
    }
    if (strcmp(key, "--cont-iters") == 0) {
        if (ct_parse_int(val, &iv) != 0 || iv < 1 || iv > CM_FLOW_MAX_NEWTON) {
            return -1;
        }
        o->cont_iters = iv;
        return 0;
    }
    if (strcmp(key, "--bubbles") == 0) {
        if (ct_parse_int(val, &iv) != 0 || iv < 1 || iv > 3) {
            return -1;
        }
        o->bubbles = iv;
        return 0;
    }
    if (strcmp(key, "--quad") == 0) {
        if (ct_parse_int(val, &iv) != 0 || iv < 2 || iv > 3) {
            return -1;
        }
        o->quad = iv;
        return 0;
    }
    return -1;
}

static int bf_args(int argc, char **argv, bf_opts *o)
{
    bf_defaults(o);
    for (int a = 0; a < argc; a += 2) {
        if (a + 1 >= argc || bf_option(o, argv[a], argv[a + 1]) != 0) {
            (void)fprintf(stderr, "crusher: bench flow2d: bad option '%s'\n",
                          argv[a]);
            return -1;
        }
    }
    for (int m = 0; m < o->nmesh; m++) {
        if (o->mesh[m].nx > CM_MAX_NX || o->mesh[m].ny > CM_MAX_NY) {
            (void)fprintf(stderr,
                          "crusher: bench flow2d: mesh %dx%d above the "
                          "capacity %dx%d\n",
                          o->mesh[m].nx, o->mesh[m].ny, CM_MAX_NX, CM_MAX_NY);
            return -1;
        }
    }
    return 0;
}

/* ---- measurements ----------------------------------------------------- */

static void bf_params(const bf_opts *o, const bf_mesh *m, cm_flow_params *p)
{
    cm_flow_default_params(p);
    p->nx = m->nx;
    p->ny = m->ny;
    p->bubbles = o->bubbles;
    p->quad = o->quad != 0 ? o->quad : o->bubbles == 3 ? 3 : CM_FLOW_DEFAULT_QUAD;
    p->continuation_steps = o->cont_steps;
    p->continuation_iters = o->cont_iters;
    p->newton_iters = BF_WARM_ITERS;
}

static void bf_copy_state(const cm_flow_state *from, cm_flow_state *to)
{
    memcpy(to, from, sizeof(*to));
}

/* Iterations from the warm state to the tolerance and to outputs within
 * 0.1 % of converged, one Newton iteration per cm_flow_solve call. */
static void bf_count(const bf_result *r, double ph, int *it_tol, int *it_out)
{
    cm_flow_info info;
    const int keep = bf.prm.newton_iters;
    *it_tol = *it_out = BF_WARM_ITERS + 1;
    bf.prm.newton_iters = 1;
    bf_copy_state(&bf_warm, &bf.st);
    for (int k = 1; k <= BF_WARM_ITERS; k++) {
        if (cm_flow_solve(&bf, (real_t)ph, &info) != CM_OK) {
            break;
        }
        double eq = fabs((double)info.Q_out - r->Q) / r->Q;
        double es = fabs((double)info.mean_speed - r->S) / r->S;
        if (*it_tol > BF_WARM_ITERS && info.status == CM_FLOW_CONVERGED) {
            *it_tol = k;
        }
        if (*it_out > BF_WARM_ITERS && eq < 1e-3 && es < 1e-3) {
            *it_out = k;
        }
    }
    bf.prm.newton_iters = keep;
}

/* Median time of cm_flow_solve(ph) with iters iterations from the warm
 * state. */
static double bf_time(const bf_opts *o, double ph, int iters)
{
    double t[BF_MAX_REP] = {0.0};
    cm_flow_info info;
    const int keep = bf.prm.newton_iters;
    bf.prm.newton_iters = iters;
    for (int r = 0; r < o->repeats; r++) {
        bf_copy_state(&bf_warm, &bf.st);
        double t0 = bf_now();
        (void)cm_flow_solve(&bf, (real_t)ph, &info);
        t[r] = bf_now() - t0;
    }
    bf.prm.newton_iters = keep;
    return 1e3 * bf_median(t, o->repeats);
}

/* One side of the warm start: the converged state at ph + d. */
static void bf_warm_side(const bf_opts *o, const bf_result *r, double ph,
                         double d, int *it_tol, int *it_out, double *ms)
{
    cm_flow_info info;
    bf_copy_state(&bf_conv, &bf.st);
    (void)cm_flow_solve(&bf, (real_t)(ph + d), &info);
    bf_copy_state(&bf.st, &bf_warm);
    bf_count(r, ph, it_tol, it_out);
    int n = *it_tol <= BF_WARM_ITERS ? *it_tol : BF_WARM_ITERS;
    *ms = bf_time(o, ph, n);
}

static void bf_measure(const bf_opts *o, int m, int k)
{
    bf_result *r = &bf_res[m][k];
    cm_flow_params p;
    cm_flow_info info;
    const double ph = o->ph[k];
    bf_params(o, &o->mesh[m], &p);
    double t0 = bf_now();
    if (cm_flow_init(&bf, &p, (real_t)ph, NULL, &info) != CM_OK) {
        r->status = -1;
        return;
    }
    r->init_s = bf_now() - t0;
    r->status = info.status;
    r->Q = (double)info.Q_out;
    r->S = (double)info.mean_speed;
    bf_copy_state(&bf.st, &bf_conv);
    int tl, ol, tr, orr;
    double ml, mr;
    bf_warm_side(o, r, ph, -o->dph, &tl, &ol, &ml);
    bf_warm_side(o, r, ph, o->dph, &tr, &orr, &mr);
    r->it_tol = tl > tr ? tl : tr;
    r->it_out = ol > orr ? ol : orr;
    r->solve_ms = ml > mr ? ml : mr;
}

/* ---- report ---------------------------------------------------------- */

/* Bytes of the cm_flow arrays at capacity nx x ny (the band dominates). */
static double bf_bytes(int nx, int ny)
{
    double nodes = (double)((nx + 1) * (ny + 1)), el = (double)(nx * ny);
    double ndof = 3 * nodes, kl = (double)CM_FLOW_KL(ny);
    double reals = (3 * kl + 1) * ndof      /* band                 */
                   + 3 * ndof + 6 * el       /* rhs, res, dq; dqb    */
                   + 78 * el                 /* condensation         */
                   + 18 * 18 + 12 * 12       /* element matrices     */
                   + 2 * (3 * nodes + 6 * el) /* state and its copy  */
                   + 4 * nodes + el;         /* x, y, lambda; h_e    */
    return reals * (double)sizeof(real_t) + ndof * (double)sizeof(int);
}

static double bf_err(double v, double ref) { return 100.0 * fabs(v - ref) / fabs(ref); }

static void bf_table(const bf_opts *o)
{
    const int f = o->nmesh - 1;
    printf("| mesh | kl = ku | unknowns | p_h | Q_out | err Q_out | "
           "mean_speed | err mean_speed | iters (tol) | iters (0.1%%) | "
           "solve [ms] | init [s] |\n");
    printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (int m = 0; m < o->nmesh; m++) {
        for (int k = 0; k < o->nph; k++) {
            const bf_result *r = &bf_res[m][k];
            printf("| %dx%d | %d | %d | %.2f | %.6f | %.3f%% | %.6f | %.3f%% | "
                   "%d | %d | %.2f | %.2f |%s\n",
                   o->mesh[m].nx, o->mesh[m].ny, CM_FLOW_KL(o->mesh[m].ny),
                   3 * (o->mesh[m].nx + 1) * (o->mesh[m].ny + 1), o->ph[k],
                   r->Q, bf_err(r->Q, bf_res[f][k].Q), r->S,
                   bf_err(r->S, bf_res[f][k].S), r->it_tol, r->it_out,
                   r->solve_ms, r->init_s,
                   r->status == CM_FLOW_CONVERGED ? "" : " (not converged)");
        }
    }
}

/* Cheapest mesh (largest solve time over p_h) whose errors stay within
 * 2 % of the finest mesh at every p_h. */
static void bf_pick(const bf_opts *o)
{
    const int f = o->nmesh - 1;
    int best = -1;
    double best_ms = 0;
    for (int m = 0; m < f; m++) {
        double worst = 0, ms = 0;
        int its = 0;
        for (int k = 0; k < o->nph; k++) {
            const bf_result *r = &bf_res[m][k];
            double e = fmax(bf_err(r->Q, bf_res[f][k].Q),
                            bf_err(r->S, bf_res[f][k].S));
            worst = fmax(worst, r->status == CM_FLOW_CONVERGED ? e : 1e9);
            ms = fmax(ms, r->solve_ms);
            its = r->it_tol > its ? r->it_tol : its;
        }
        if (worst <= 2.0 && (best < 0 || ms < best_ms)) {
            best = m;
            best_ms = ms;
        }
    }
    if (best < 0) {
        printf("\nNo mesh below the finest stays within 2%% at every p_h.\n");
        return;
    }
    int its = 0;
    for (int k = 0; k < o->nph; k++) {
        its = bf_res[best][k].it_tol > its ? bf_res[best][k].it_tol : its;
    }
    const bf_mesh *b = &o->mesh[best];
    printf("\nCheapest mesh within 2%% of %dx%d at every p_h: %dx%d, "
           "newton_iters = %d (worst per-tick solve %.2f ms); kl = ku = %d, "
           "ldab = %d, %d unknowns, flow arrays %.0f bytes at that "
           "capacity (real_t = %d bytes).\n\n",
           o->mesh[f].nx, o->mesh[f].ny, b->nx, b->ny, its, best_ms,
           CM_FLOW_KL(b->ny), 3 * CM_FLOW_KL(b->ny) + 1,
           3 * (b->nx + 1) * (b->ny + 1), bf_bytes(b->nx, b->ny),
           (int)sizeof(real_t));
}

/* Pareto plot: per-tick solve time against the worst error over p_h of
 * Q_out and mean_speed, one point per mesh (the finest is the reference). */
static int bf_pareto(const bf_opts *o)
{
    static double x[BF_MAX_MESH], y[BF_MAX_MESH], lim_x[2], lim_y[2];
    static char sub[256];
    const int f = o->nmesh - 1;
    const ct_io io = {stdout, stderr, "bench flow2d"};
    ct_plot p;
    for (int m = 0; m < f; m++) {
        x[m] = y[m] = 0;
        for (int k = 0; k < o->nph; k++) {
            const bf_result *r = &bf_res[m][k];
            x[m] = fmax(x[m], r->solve_ms);
            y[m] = fmax(y[m], fmax(bf_err(r->Q, bf_res[f][k].Q),
                                   bf_err(r->S, bf_res[f][k].S)));
        }
    }
    ct_plot_init(&p);
    p.title = "2D flow solver: error against cost (Pareto)";
    (void)snprintf(sub, sizeof sub,
                   "reference scene; error vs the %dx%d mesh, worst of Q_out "
                   "and mean_speed over %d values of p_h\ntime: one per-tick "
                   "solve from a warm start (median of %d repeats)",
                   o->mesh[f].nx, o->mesh[f].ny, o->nph, o->repeats);
    p.subtitle = sub;
    p.xlabel = "time per solve [ms]";
    p.ylabel = "worst relative error [%]";
    p.logx = p.logy = 1;
    p.grid = 1;
    ct_series *sr = ct_plot_add(&p, x, y, f, "meshes 8x2 ... (cost order)");
    if (sr != NULL) {
        sr->marker = CT_MARK_CIRCLE;
    }
    lim_x[0] = x[0];
    lim_x[1] = x[f > 1 ? f - 1 : 0];
    lim_y[0] = lim_y[1] = 2.0;
    (void)ct_plot_add_ref(&p, lim_x, lim_y, "2 % budget");
    return ct_plot_write(&p, o->svg, 760, 480, &io);
}

int ct_bench_flow2d(int argc, char **argv)
{
    bf_opts o;
    if (bf_args(argc, argv, &o) != 0) {
        return 2;
    }
    cm_flow_params p0;
    bf_params(&o, &o.mesh[0], &p0);
    if (cm_flow_check(&p0) != CM_OK) {
        (void)fprintf(stderr, "crusher: bench flow2d: bubbles %d with quad %d "
                              "is not a pair the solver accepts (quad 3 "
                              "with bubbles 3)\n",
                      p0.bubbles, p0.quad);
        return 2;
    }
    printf("2D flow error against cost: reference scene (table 3), "
           "bubbles = %d, %d x %d Gauss points, continuation %d x %d "
           "iterations, warm-start jump %.3f, %d repeats, real_t = %s\n\n",
           o.bubbles, p0.quad, p0.quad, o.cont_steps, o.cont_iters, o.dph,
           o.repeats, sizeof(real_t) == sizeof(double) ? "double" : "float");
    for (int m = 0; m < o.nmesh; m++) {
        for (int k = 0; k < o.nph; k++) {
            bf_measure(&o, m, k);
        }
        (void)fprintf(stderr, "bench flow2d: %dx%d done\n", o.mesh[m].nx,
                      o.mesh[m].ny);
    }
    bf_table(&o);
    bf_pick(&o);
    return o.svg != NULL && o.nmesh > 1 ? bf_pareto(&o) : 0;
}
