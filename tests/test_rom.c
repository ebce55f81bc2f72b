/* test_rom.c - the reduced tick (rom.c, rom_io.c) and its trainer
 * (tools/rom_train.c): the model file's checks, the reduced Jacobian
 * against finite differences, the reduced run against the full-order run
 * that trained it (outputs and pressure field), and the certificate on
 * inputs outside the training envelope. */
#include <string.h>

#include "rom_int.h"
#include "rom_jt.h"
#include "rom_train.h"
#include "test_util.h"

static cm_model g_m, g_full;
static cm_rom_basis g_b, g_b2;
static ct_rom_report g_rep; /* g_b's training report */
static unsigned char g_buf[1 << 22];

/* A small scene: 8 x 4, the reference stroke, 6 strokes of training. */
static cm_model_params scene(void)
{
    cm_model_params prm;
    cm_model_default_params(&prm);
    prm.flow.nx = 8;
    prm.flow.ny = 4;
    return prm;
}

static void train(const cm_model_params *prm, cm_rom_basis *b,
                  ct_rom_report *rep)
{
    ct_rom_opts o;
    ct_rom_default_opts(prm, 1.0, &o);
    o.strokes = 6;
    assert_int_equal(ct_rom_train(prm, 0.7, 1.2, &o, b, rep), CM_OK);
}

static int setup(void **state)
{
    cm_model_params prm = scene();
    (void)state;
    train(&prm, &g_b, &g_rep);
    return 0;
}

/* ---- the byte image ------------------------------------------------------- */
static void test_bytes_round_trip(void **state)
{
    (void)state;
    const long n = cm_rom_to_bytes(&g_b, NULL, 0);
    assert_true(n > 0 && n <= (long)sizeof g_buf);
    assert_int_equal(cm_rom_to_bytes(&g_b, g_buf, n), n);
    assert_int_equal(cm_rom_to_bytes(&g_b, g_buf, n - 1), CM_ERR_CAPACITY);
    memset(&g_b2, 0x5a, sizeof g_b2);
    assert_int_equal(cm_rom_from_bytes(g_buf, n, &g_b2), CM_OK);
    assert_int_equal(g_b2.r, g_b.r);
    assert_int_equal(g_b2.ns, g_b.ns);
    assert_int_equal(g_b2.nj, g_b.nj);
    assert_int_equal(g_b2.iters, g_b.iters);
    assert_memory_equal(g_b2.zbar, g_b.zbar, sizeof(real_t) * (size_t)g_b.nz);
    assert_memory_equal(g_b2.se, g_b.se, sizeof(int) * (size_t)g_b.ns);
    assert_memory_equal(g_b2.Jt[g_b.nj - 1], g_b.Jt[g_b.nj - 1],
                        sizeof g_b.Jt[0]);
    for (int i = 0; i < g_b.nz; i++) {
        assert_memory_equal(g_b2.V[i], g_b.V[i], sizeof(real_t) * (size_t)g_b.r);
        assert_memory_equal(g_b2.P[i], g_b.P[i],
                            sizeof(real_t) * (size_t)g_b.nt);
    }
}

static void test_bytes_refused(void **state)
{
    (void)state;
    const long n = cm_rom_to_bytes(&g_b, g_buf, (long)sizeof g_buf);
    assert_true(n > 0);
    /* every truncation and a byte flipped anywhere is refused */
    for (long cut = 0; cut < n; cut += n / 97 + 1) {
        assert_int_not_equal(cm_rom_from_bytes(g_buf, cut, &g_b2), CM_OK);
    }
    for (long k = 0; k < n; k += n / 89 + 1) {
        g_buf[k] ^= 0x10u;
        assert_int_not_equal(cm_rom_from_bytes(g_buf, n, &g_b2), CM_OK);
        g_buf[k] ^= 0x10u;
    }
    g_buf[n / 2] ^= 1u; /* inside the arrays: only the checksum sees it */
    assert_int_equal(cm_rom_from_bytes(g_buf, n, &g_b2), CM_ERR_ROM_CHECKSUM);
    g_buf[n / 2] ^= 1u;
    g_buf[0] ^= 1u;
    assert_int_equal(cm_rom_from_bytes(g_buf, n, &g_b2), CM_ERR_ROM_FORMAT);
    g_buf[0] ^= 1u;
    g_buf[4] = (unsigned char)(CM_ROM_VERSION + 1u); /* checked first */
    assert_int_equal(cm_rom_from_bytes(g_buf, n, &g_b2), CM_ERR_ROM_VERSION);
    g_buf[4] = (unsigned char)CM_ROM_VERSION;
    g_buf[8] = (unsigned char)(sizeof(real_t) == 8 ? 4 : 8);
    assert_int_equal(cm_rom_from_bytes(g_buf, n, &g_b2), CM_ERR_ROM_CONFIG);
    g_buf[8] = (unsigned char)sizeof(real_t);
    assert_int_equal(cm_rom_from_bytes(g_buf, n, &g_b2), CM_OK);
}

/* Another channel: refused by the model, which keeps its tick. */
static void test_other_scene_refused(void **state)
{
    (void)state;
    cm_model_params prm = scene();
    prm.flow.theta += CM_R(0.01);
    assert_int_equal(cm_model_init(&g_m, &prm, CM_R(0.7)), CM_OK);
    assert_int_equal(cm_model_set_rom(&g_m, &g_b), CM_ERR_ROM_SCENE);
    assert_null(g_m.rom.b);
    prm = scene();
    prm.flow.ny = 2;
    assert_int_equal(cm_model_init(&g_m, &prm, CM_R(0.7)), CM_OK);
    assert_int_equal(cm_model_set_rom(&g_m, &g_b), CM_ERR_ROM_SCENE);
    assert_int_equal(cm_model_set_rom(NULL, &g_b), CM_ERR_ARG);
    assert_int_equal(cm_model_set_rom_options(&g_m, 0, 1), CM_ERR_ARG);
    assert_int_equal(cm_model_set_rom_options(&g_m, 2, 2), CM_ERR_ARG);
}

/* ---- the reduced Jacobian ---------------------------------------------------- */
/* Jr (exact, hyper-reduced) against central differences of rho in each
 * reduced coordinate at the projected init state. */
static void test_jacobian_fd(void **state)
{
    static cm_rom s;
    real_t a[CM_ROM_MAX_MODES], rp[CM_ROM_MAX_TEST], J[CM_ROM_MAX_TEST];
    int clamp = 0;
    cm_model_params prm = scene();
    (void)state;
    assert_int_equal(cm_model_init(&g_m, &prm, CM_R(1.0)), CM_OK);
    memset(&s, 0, sizeof s);
    s.b = &g_b;
    cm__rom_project(&g_b, &g_m.flow, a);
    for (int k = 0; k < g_b.r; k++) {
        /* the step: truncation O(h^2) against round-off eps |r_e| / h
         * (the element contributions, O(r_scale), cancel to rho) */
        const real_t h = (real_t)TOL(1e-5, 1e-3) * (CM_R(1.0) + CM_FABS(a[k]));
        cm__rom_expand(&g_b, a, &g_m.flow);
        cm__rom_system(&s, &g_m.flow, 1, &clamp);
        for (int i = 0; i < g_b.nt; i++) {
            J[i] = s.Jr[i * CM_ROM_MAX_MODES + k];
        }
        a[k] += h;
        cm__rom_expand(&g_b, a, &g_m.flow);
        cm__rom_system(&s, &g_m.flow, 0, &clamp);
        memcpy(rp, s.rho, sizeof rp);
        a[k] -= CM_R(2.0) * h;
        cm__rom_expand(&g_b, a, &g_m.flow);
        cm__rom_system(&s, &g_m.flow, 0, &clamp);
        a[k] += h;
        double num = 0.0, den = 0.0;
        for (int i = 0; i < g_b.nt; i++) {
            const double fd = (double)(rp[i] - s.rho[i]) / (2.0 * (double)h);
            num += (fd - (double)J[i]) * (fd - (double)J[i]);
            den += (double)J[i] * (double)J[i];
        }
        if (!(sqrt(num) <= TOL(1e-5, 5e-2) * sqrt(den))) {
            print_error("column %d: |fd - J| %.3g, |J| %.3g\n", k, sqrt(num),
                        sqrt(den));
            fail();
        }
    }
}

/* The trainer's band J^T (tools/rom_jt.c) against finite differences:
 * psi = J^-T g at the init state, g = dQ_out/dz (Q_out is linear in the
 * state), then for each mode k and a nodal direction d, psi^T dR/dz d by
 * central differences of the full residual equals g^T d = dQ_out. */
static void dir_state(const real_t *z0, const real_t *d, real_t h, cm_flow *f)
{
    const int nd = f->mesh.ndof;
    for (int i = 0; i < g_b.nz; i++) {
        real_t *zi = i < nd ? &f->st.q[i] : &f->st.qb[i - nd];
        *zi = z0[i] + h * d[i];
    }
}

static void test_adjoint_fd(void **state)
{
    static real_t z0[CM_ROM_MAX_Z], d[CM_ROM_MAX_Z], psi[CM_ROM_MAX_Z];
    static double g[CM_ROM_MAX_Z];
    real_t rn, dp, dm;
    cm_flow_info info;
    ct_jt jt;
    int clamp = 0;
    cm_model_params prm = scene();
    (void)state;
    assert_int_equal(cm_model_init(&g_m, &prm, CM_R(1.0)), CM_OK);
    cm_flow *f = &g_m.flow;
    const int nz = g_b.nz, nd = f->mesh.ndof;
    memset(d, 0, sizeof d);
    for (int i = 0; i < nz; i++)
        z0[i] = i < nd ? f->st.q[i] : f->st.qb[i - nd];
    dir_state(z0, d, CM_R(0.0), f);
    cm_flow_diagnostics(f, &info);
    const double q0 = (double)info.Q_out;
    for (int i = 0; i < nz; i++) {
        d[i] = CM_R(1.0);
        dir_state(z0, d, CM_R(1.0), f);
        cm_flow_diagnostics(f, &info);
        g[i] = (double)info.Q_out - q0;
        d[i] = CM_R(0.0);
    }
    dir_state(z0, d, CM_R(0.0), f);
    memset(&jt, 0, sizeof jt);
    assert_int_equal(ct_jt_factor(&jt, f, nz), CM_OK);
    ct_jt_solve(&jt, g);
    ct_jt_free(&jt);
    for (int i = 0; i < nz; i++)
        psi[i] = (real_t)g[i];
    for (int k = 0; k <= g_b.r; k++) {
        for (int i = 0; i < nz; i++) /* mode k, or a nodal u-v-p pattern */
            d[i] = k < g_b.r ? g_b.V[i][k]
                             : (i < nd ? CM_R(1e-3) * (real_t)(i % 7) : 0);
        const real_t h = (real_t)TOL(1e-5, 1e-2);
        dir_state(z0, d, h, f);
        cm_flow_diagnostics(f, &info);
        const double dq = ((double)info.Q_out - q0) / (double)h;
        cm__rom_residual(f, psi, &rn, &dp, &clamp);
        dir_state(z0, d, -h, f);
        cm__rom_residual(f, psi, &rn, &dm, &clamp);
        const double lhs = (double)(dp - dm) / (2.0 * (double)h);
        if (!(fabs(lhs - dq) <= TOL(1e-6, 5e-2) * fabs(dq) + 1e-12)) {
            print_error("direction %d: psi^T J d %.8g, dQ %.8g\n", k, lhs, dq);
            fail();
        }
    }
}

/* ---- the reduced run against its trainer ---------------------------------- */
/* The reduced model of basis b (3 iterations, no fallback) and the full
 * one, both from the same init at p_h 0.7. */
static void start_pair_with(const cm_model_params *prm,
                            const cm_rom_basis *b)
{
    assert_int_equal(cm_model_init(&g_m, prm, CM_R(0.7)), CM_OK);
    assert_int_equal(cm_model_init(&g_full, prm, CM_R(0.7)), CM_OK);
    assert_int_equal(cm_model_set_rom(&g_m, b), CM_OK);
    assert_int_equal(cm_model_set_rom_options(&g_m, 3, 0), CM_OK);
}

static void start_pair(const cm_model_params *prm)
{
    start_pair_with(prm, &g_b);
}

/* ticks of the reference stroke on both; the largest relative Q_out and
 * nodal pressure differences, and the reduced ticks not ok. */
static void run_both(const cm_model_params *prm, const cm_rom_basis *b,
                     int ticks, double *err_q, double *err_p, int *not_ok)
{
    cm_outputs o, of;
    start_pair_with(prm, b);
    *err_q = 0.0;
    *err_p = 0.0;
    *not_ok = 0;
    for (int k = 1; k <= ticks; k++) {
        const real_t ph = cm_stroke_ph(CM_R(0.7), CM_R(1.2), CM_R(1.0),
                                       (real_t)(0.05 * k));
        assert_int_equal(cm_model_step(&g_m, ph, &o), CM_OK);
        assert_int_equal(cm_model_step(&g_full, ph, &of), CM_OK);
        assert_int_equal(o.tick_kind, CM_TICK_REDUCED);
        *not_ok += o.status != CM_STEP_OK;
        *err_q = fmax(*err_q, fabs((double)(o.Q_out / of.Q_out) - 1.0));
        /* the reduced pressure at every node, not only the flux */
        for (int n = 0; n < g_m.flow.mesh.nnode; n++) {
            const double p = (double)g_m.flow.st.q[3 * n + 2];
            const double pf = (double)g_full.flow.st.q[3 * n + 2];
            *err_p = fmax(*err_p, fabs(p - pf) / (double)of.ph);
        }
    }
}

/* Stroke sums of Q_out, mean_speed and lambda_out_flux of the reduced
 * (r) and the full-order (f) tick over the ticks the full one solved. */
typedef struct {
    double r[3], f[3];
} replay_sum;

static void replay_add(replay_sum *s, const cm_outputs *o,
                       const cm_outputs *of)
{
    const double r[3] = {(double)o->Q_out, (double)o->mean_speed,
                         (double)o->lambda_out_flux};
    const double f[3] = {(double)of->Q_out, (double)of->mean_speed,
                         (double)of->lambda_out_flux};
    for (int k = 0; k < 3; k++) {
        s->r[k] += r[k];
        s->f[k] += f[k];
    }
}

static double replay_err(const replay_sum *s)
{
    double e = 0.0;
    for (int k = 0; k < 3; k++)
        e = fmax(e, fabs(s->r[k] / s->f[k] - 1.0));
    return e;
}

/* The certificate's residual bound and the stroke means' error of the
 * trainer's report (rom_train.c calibrate): replayed through the public
 * API with the model's own iteration count, the training trajectory's
 * reduced ticks within 1 % of the full-order ones have their largest
 * residual at res_tol / CT_ROM_RES_MARGIN, and the worst stroke mean of
 * the published outputs is stroke_err off the full ticks' (in float to
 * 5e-5: the two runs part in the last bits, and stroke_err is a small
 * difference; measured 1.50e-4 against 1.58e-4). */
static void replay_calibration(const cm_rom_basis *b, double stroke_err)
{
    cm_model_params prm = scene();
    cm_outputs o, of;
    replay_sum sum;
    double rmax = 0.0, emax = 0.0;
    int within = 0;
    /* the trainer's widened stroke of 0.7 .. 1.2 (margin 0.05): 0.65 ..
     * 1.75, computed as rom_train.c does (the predictor's choice of a
     * same-phase state may turn on the last bit of a sample) */
    const double lo_d = 0.7 - 0.05 * (1.7 - 0.7);
    const double hi_d = 1.7 + 0.05 * (1.7 - 0.7);
    const real_t lo = (real_t)lo_d, mid = (real_t)(0.5 * (lo_d + hi_d));
    assert_int_equal(cm_model_init(&g_m, &prm, cm_stroke_ph(lo, mid, 1, 0)),
                     CM_OK);
    assert_int_equal(cm_model_init(&g_full, &prm, cm_stroke_ph(lo, mid, 1, 0)),
                     CM_OK);
    assert_int_equal(cm_model_set_rom(&g_m, b), CM_OK);
    assert_int_equal(g_m.rom.iters, (int)b->iters);
    assert_int_equal(cm_model_set_rom_options(&g_m, g_m.rom.iters, 0), CM_OK);
    memset(&sum, 0, sizeof sum);
    for (int k = 1; k <= 6 * 20; k++) {
        const real_t ph = cm_stroke_ph(lo, mid, CM_R(1.0), (real_t)(0.05 * k));
        assert_int_equal(cm_model_step(&g_m, ph, &o), CM_OK);
        assert_int_equal(cm_model_step(&g_full, ph, &of), CM_OK);
        const int solved = of.status == CM_STEP_OK && !of.flow_skipped;
        if (solved)
            replay_add(&sum, &o, &of);
        if (k % 20 == 0) {
            emax = fmax(emax, replay_err(&sum));
            memset(&sum, 0, sizeof sum);
        }
        /* the reduction's own error, before the adjoint correction */
        const real_t q = o.Q_out / cm__rom_adjoint_factor(o.q_err_est);
        if (solved && !o.flow_held &&
            fabs((double)(q / of.Q_out) - 1.0) <= CT_ROM_CALIB_TOL) {
            within++;
            rmax = fmax(rmax, (double)o.residual /
                                  (double)g_m.flow.mesh.r_scale);
        }
    }
    assert_true(within > 60);
    const double want = CT_ROM_RES_MARGIN * rmax;
    if (!(fabs((double)b->res_tol - want) <= TOL(1e-9, 1e-4) * want) ||
        !(fabs(stroke_err - emax) <= TOL(1e-9 * emax, 5e-5))) {
        print_error("res_tol %.9g, replayed %.9g (%d ticks of %u "
                    "iterations); stroke_err %.9g, replayed %.9g\n",
                    (double)b->res_tol, want, within, b->iters, stroke_err,
                    emax);
        fail();
    }
}

/* The calibration replayed; the scene's bounded run within 1 % of the
 * full one in every stroke mean (measured 0.07 %), and a 1-mode model of
 * it tens of times further off (35.7 %). */
static void test_res_tol_calibration(void **state)
{
    static cm_rom_basis b1;
    cm_model_params prm = scene();
    ct_rom_opts o;
    ct_rom_report rep;
    (void)state;
    assert_int_equal(g_b.iters, (unsigned)CM_ROM_DEFAULT_ITERS);
    replay_calibration(&g_b, g_rep.stroke_err);
    assert_true(g_rep.stroke_err > 0.0 && g_rep.stroke_err < 0.01);
    ct_rom_default_opts(&prm, 1.0, &o);
    o.strokes = 6;
    o.modes = 1;
    assert_int_equal(ct_rom_train(&prm, 0.7, 1.2, &o, &b1, &rep), CM_OK);
    assert_true(rep.stroke_err > 10.0 * g_rep.stroke_err);
    assert_true(rep.stroke_err > 0.1);
}

/* A model trained at 5 chord iterations calibrates at 5 and runs 5 by
 * default; cm_model_set_rom_options' count outlasts another attach, and a
 * re-init returns to the model's own. */
static void test_iters_from_model(void **state)
{
    static cm_rom_basis b5;
    cm_model_params prm = scene();
    ct_rom_opts o;
    ct_rom_report rep;
    (void)state;
    ct_rom_default_opts(&prm, 1.0, &o);
    o.strokes = 6;
    o.iters = 5;
    assert_int_equal(ct_rom_train(&prm, 0.7, 1.2, &o, &b5, &rep), CM_OK);
    assert_int_equal(b5.iters, 5u);
    replay_calibration(&b5, rep.stroke_err);
    assert_int_equal(cm_model_set_rom_options(&g_m, 2, 1), CM_OK);
    assert_int_equal(cm_model_set_rom(&g_m, &g_b), CM_OK);
    assert_int_equal(g_m.rom.iters, 2);
    assert_int_equal(g_m.rom.fallback, 1);
    assert_int_equal(cm_model_init(&g_m, &prm, CM_R(0.7)), CM_OK);
    assert_int_equal(cm_model_set_rom(&g_m, &b5), CM_OK);
    assert_int_equal(g_m.rom.iters, 5);
    assert_true(g_m.rom.qerr_tol == CM_ROM_QERR_TOL);
    o.iters = CM_ROM_MAX_ITERS + 1;
    assert_int_equal(ct_rom_train(&prm, 0.7, 1.2, &o, &b5, &rep), CM_ERR_ARG);
}

/* The first stroke (from the min_strokes-th on) whose means of Q_out and
 * the flux-weighted lambda_out are within CT_ROM_PERIODIC_TOL of the
 * stroke before, replayed with the full model on the trainer's widened
 * stroke; 0 when none within max_strokes. */
static int settled_stroke(int min_strokes, int max_strokes)
{
    cm_model_params prm = scene();
    cm_outputs o;
    const real_t lo = CM_R(0.65), mid = CM_R(1.2);
    double pq = 0.0, pl = 0.0;
    assert_int_equal(cm_model_init(&g_full, &prm, cm_stroke_ph(lo, mid, 1, 0)),
                     CM_OK);
    for (int st = 1; st <= max_strokes; st++) {
        double q = 0.0, l = 0.0;
        int n = 0;
        for (int k = (st - 1) * 20 + 1; k <= st * 20; k++) {
            const real_t ph = cm_stroke_ph(lo, mid, CM_R(1.0),
                                           (real_t)(0.05 * k));
            assert_int_equal(cm_model_step(&g_full, ph, &o), CM_OK);
            if (o.status == CM_STEP_OK && !o.flow_skipped) {
                q += (double)o.Q_out;
                l += (double)o.lambda_out_flux;
                n++;
            }
        }
        q /= n;
        l /= n;
        if (st >= min_strokes && st > 1 &&
            fabs(q - pq) <= CT_ROM_PERIODIC_TOL * pq &&
            fabs(l - pl) <= CT_ROM_PERIODIC_TOL * pl)
            return st;
        pq = q;
        pl = l;
    }
    return 0;
}

/* Training goes on stroke by stroke until the crushing transient has
 * settled (max_ticks), and says when it has not (max_ticks 0). */
static void test_training_follows_transient(void **state)
{
    static cm_rom_basis b;
    cm_model_params prm = scene();
    ct_rom_opts o;
    ct_rom_report rep;
    (void)state;
    const int want = settled_stroke(2, 40);
    assert_true(want > 2);
    ct_rom_default_opts(&prm, 1.0, &o);
    o.strokes = 2;
    o.max_ticks = 40 * 20;
    assert_int_equal(ct_rom_train(&prm, 0.7, 1.2, &o, &b, &rep), CM_OK);
    assert_int_equal(rep.strokes, want);
    assert_int_equal(rep.unsettled, 0);
    assert_int_equal(rep.ticks, want * 20);
    o.max_ticks = 0;
    assert_int_equal(ct_rom_train(&prm, 0.7, 1.2, &o, &b, &rep), CM_OK);
    assert_int_equal(rep.strokes, 2);
    assert_int_equal(rep.unsettled, 1);
    o.strokes = want;
    assert_int_equal(ct_rom_train(&prm, 0.7, 1.2, &o, &b, &rep), CM_OK);
    assert_int_equal(rep.unsettled, 0);
}

static void test_tracks_trainer(void **state)
{
    double eq, ep;
    int bad;
    (void)state;
    const cm_model_params prm = scene();
    run_both(&prm, &g_b, 120, &eq, &ep, &bad);
    /* six strokes of the trained stroke: every tick certified, Q_out and
     * the nodal pressures within 2 % of the full-order ticks */
    assert_int_equal(bad, 0);
    assert_true(eq < 0.02);
    assert_true(ep < 0.02);
}

/* Sloped ends (alpha 5, beta 2 deg): the top corners' u is held at 0
 * (cm__held_dofs), so its row is no equation of the projection, as v's at
 * the ends.  When the trainer took that row for one, every reduced tick
 * here failed its certificate, up to 72 % off in Q_out (and typical seed 0
 * fell back on every tick).  Four strokes of the trained stroke, no
 * fallback: every tick certified and within 2 % of the full-order tick
 * (measured 0.42 %). */
static void test_sloped_ends(void **state)
{
    cm_model_params prm = scene();
    ct_rom_report rep;
    double eq, ep;
    int bad;
    (void)state;
    prm.flow.channel.tan_alpha = (real_t)tan(5.0 * CM_PI / 180.0);
    prm.flow.channel.tan_beta = (real_t)tan(2.0 * CM_PI / 180.0);
    train(&prm, &g_b2, &rep);
    run_both(&prm, &g_b2, 80, &eq, &ep, &bad);
    print_message("sloped ends: %d of 80 ticks not ok, Q_out within %.3f %%\n",
                  bad, 100.0 * eq);
    assert_int_equal(bad, 0);
    assert_true(eq < 0.02);
}

/* ---- the fallback ----------------------------------------------------------- */
/* A certificate that passes no tick: with the fallback every tick is the
 * full-order tick, from the same state with the same predictor history,
 * so the outputs are the full model's to the bit. */
static void test_fallback_is_full_tick(void **state)
{
    cm_model_params prm = scene();
    cm_outputs o, of;
    (void)state;
    assert_int_equal(cm_model_init(&g_m, &prm, CM_R(0.7)), CM_OK);
    assert_int_equal(cm_model_init(&g_full, &prm, CM_R(0.7)), CM_OK);
    assert_int_equal(cm_model_set_rom(&g_m, &g_b), CM_OK);
    assert_int_equal(cm_model_set_rom_qerr(&g_m, CM_R(0.0)), CM_OK);
    assert_int_equal(cm_model_set_rom_qerr(&g_m, CM_R(-1.0)), CM_ERR_ARG);
    for (int k = 1; k <= 60; k++) {
        const real_t ph = cm_stroke_ph(CM_R(0.7), CM_R(1.2), CM_R(1.0),
                                       (real_t)(0.05 * k));
        assert_int_equal(cm_model_step(&g_m, ph, &o), CM_OK);
        assert_int_equal(cm_model_step(&g_full, ph, &of), CM_OK);
        assert_int_equal(o.tick_kind, CM_TICK_FALLBACK);
        assert_memory_equal(&o.Q_out, &of.Q_out, sizeof o.Q_out);
        assert_memory_equal(&o.mean_speed, &of.mean_speed, sizeof o.Q_out);
        assert_memory_equal(&o.lambda_out_flux, &of.lambda_out_flux,
                            sizeof o.Q_out);
        assert_int_equal(o.status, of.status);
    }
}

/* ---- the certificate -------------------------------------------------------- */
/* Tick k of the stroke twice as fast as the trained one (R = 2) on g_m
 * (the reduced tick, no fallback) and g_full. */
static void step_pair_r2(int k, cm_outputs *o, cm_outputs *of)
{
    const real_t ph = cm_stroke_ph(CM_R(0.7), CM_R(1.2), CM_R(2.0),
                                   (real_t)(0.05 * k));
    assert_int_equal(cm_model_step(&g_m, ph, o), CM_OK);
    assert_int_equal(cm_model_step(&g_full, ph, of), CM_OK);
}

/* A stroke twice as fast as the trained one, without fallback: every
 * tick whose reduced Q_out is more than 2 % off the full-order tick's on
 * the same samples is flagged (the dual-weighted residual), and the
 * estimate has the sign of the error where it is large. */
static void test_certificate_flags_errors(void **state)
{
    cm_model_params prm = scene();
    cm_outputs o, of;
    int big = 0, missed = 0, sign_ok = 0, large = 0;
    (void)state;
    start_pair(&prm);
    for (int k = 1; k <= 200; k++) {
        step_pair_r2(k, &o, &of);
        const double e = (double)(o.Q_out / of.Q_out) - 1.0;
        big += fabs(e) > 0.02;
        missed += fabs(e) > 0.02 && o.status == CM_STEP_OK;
        if (fabs(e) > 0.01) {
            large++;
            sign_ok += e * (double)o.q_err_est > 0.0;
        }
    }
    print_message("R = 2: %d ticks > 2 %% off, %d not flagged; sign of the "
                  "estimate right in %d of %d ticks > 1 %% off\n",
                  big, missed, sign_ok, large);
    assert_int_equal(missed, 0);
    assert_true(sign_ok * 10 >= large * 8);
}


/* The certificate's deadband (model.c rom_certified): on the R = 2 stroke
 * without fallback, with a bound t on |q_err_est|, every reduced tick is
 * certified exactly when its residual passes and |q_err_est| <= t, or
 * <= CM_ROM_QERR_CLEAR t on the tick after an uncertified one.  t is the
 * smallest of a sequence for which some tick is decided by the deadband
 * (|q_err_est| between the two bounds after a flagged tick: 13 at
 * t = 5e-4, 9 in float), so the rule is exercised, not only restated (11
 * ticks disagree without it), and no output moves with t. */
#define DEADBAND_TICKS 200
static int deadband_pass(real_t t, const real_t *q, int *decided)
{
    cm_model_params prm = scene();
    cm_outputs o;
    int wrong = 0, prev_ok = 1;
    const real_t rtol = CM_ROM_RES_FACTOR * prm.flow.tick_tol;
    const real_t btol = g_b.res_tol > rtol ? g_b.res_tol : rtol;
    *decided = 0;
    start_pair(&prm);
    assert_int_equal(cm_model_set_rom_qerr(&g_m, t), CM_OK);
    for (int k = 1; k <= DEADBAND_TICKS; k++) {
        const real_t ph = cm_stroke_ph(CM_R(0.7), CM_R(1.2), CM_R(2.0),
                                       (real_t)(0.05 * k));
        assert_int_equal(cm_model_step(&g_m, ph, &o), CM_OK);
        const real_t a = CM_FABS(o.q_err_est);
        const int res_ok = !o.flow_held && !o.tension &&
                           o.residual <= btol * g_m.flow.mesh.r_scale;
        const real_t bound = prev_ok ? t : CM_ROM_QERR_CLEAR * t;
        wrong += o.flow_ok != (res_ok && a <= bound);
        *decided += res_ok && !prev_ok && a > CM_ROM_QERR_CLEAR * t && a <= t;
        if (q != NULL)
            assert_true(o.q_err_est == q[k - 1]); /* t moves no output */
        prev_ok = o.flow_ok;
    }
    return wrong;
}

static void test_certificate_deadband(void **state)
{
    real_t q[DEADBAND_TICKS];
    cm_model_params prm = scene();
    cm_outputs o;
    int decided = 0, wrong = 0;
    real_t t = CM_R(0.0);
    (void)state;
    start_pair(&prm);
    for (int k = 1; k <= DEADBAND_TICKS; k++) {
        assert_int_equal(cm_model_step(&g_m, cm_stroke_ph(CM_R(0.7), CM_R(1.2),
                                                          CM_R(2.0),
                                                          (real_t)(0.05 * k)),
                                       &o),
                         CM_OK);
        q[k - 1] = o.q_err_est;
    }
    for (int i = 0; i < 16 && decided == 0; i++) {
        t = CM_R(5e-4) * (real_t)pow(1.25, i);
        wrong = deadband_pass(t, q, &decided);
        assert_int_equal(wrong, 0);
    }
    print_message("deadband: bound %.4f, %d ticks decided by it\n", (double)t,
                  decided);
    assert_true(decided > 0);
}

/* The adjoint correction (model.c rom_adjoint_correct): a reduced tick's
 * Q_out less its dual-weighted error estimate.  Over 200 ticks of the
 * R = 2 stroke, the mean |Q_out error| against the full tick with the
 * correction is below 0.7 times that without it (the output divided
 * back by cm__rom_adjoint_factor), and the largest is not larger
 * (measured 0.082 against 0.145 %, 1.70 against 2.94 %; in float 0.085
 * against 0.144 %, 1.70 against 1.82 %). */
static void test_adjoint_correction(void **state)
{
    cm_model_params prm = scene();
    cm_outputs o, of;
    double with = 0.0, without = 0.0, wmax = 0.0, womax = 0.0;
    (void)state;
    start_pair(&prm);
    for (int k = 1; k <= 200; k++) {
        step_pair_r2(k, &o, &of);
        const double q0 = (double)(o.Q_out / cm__rom_adjoint_factor(o.q_err_est));
        const double e1 = fabs((double)(o.Q_out / of.Q_out) - 1.0);
        const double e0 = fabs(q0 / (double)of.Q_out - 1.0);
        with += e1 / 200;
        without += e0 / 200;
        wmax = fmax(wmax, e1);
        womax = fmax(womax, e0);
    }
    print_message("  R = 2, 200 ticks: mean |Q_out error| %.3f %% with the "
                  "correction, %.3f %% without; largest %.3f %%, %.3f %%\n",
                  100 * with, 100 * without, 100 * wmax, 100 * womax);
    assert_true(with < 0.7 * without);
    assert_true(wmax <= womax);
}

/* A sample far beyond the trained stroke: outside the envelope every
 * tick is flagged, whatever its residual, and says so; with the fallback
 * the full-order tick replaces it (its flow ok; the lambda that the
 * bounded ticks before it transported stays tainted). */
static void test_certificate_outside_envelope(void **state)
{
    cm_model_params prm = scene();
    cm_outputs o;
    real_t lo, hi;
    (void)state;
    assert_int_equal(cm_model_init(&g_m, &prm, CM_R(0.7)), CM_OK);
    assert_int_equal(cm_model_set_rom(&g_m, &g_b), CM_OK);
    assert_int_equal(cm_model_set_rom_options(&g_m, 3, 0), CM_OK);
    assert_int_equal(cm_model_sample_bounds(&g_m, &lo, &hi), CM_OK);
    /* 0.95 x the bound (19), 2.86; trained up to 1.75 */
    const real_t far = CM_R(0.95) * hi / CM_PH_SAMPLE_FACTOR;
    assert_true(far > CM_R(1.25) * g_b.ph_hi);
    for (int k = 1; k <= 10; k++) {
        assert_int_equal(cm_model_step(&g_m, far, &o), CM_OK);
        assert_int_equal(o.status, CM_STEP_DEGRADED);
        assert_int_equal(o.outside_envelope, 1);
        assert_true(isfinite((double)o.Q_out));
    }
    assert_int_equal(cm_model_set_rom_options(&g_m, 3, 1), CM_OK);
    for (int k = 1; k <= 5; k++) {
        assert_int_equal(cm_model_step(&g_m, far, &o), CM_OK);
        assert_int_equal(o.tick_kind, CM_TICK_FALLBACK);
        assert_int_equal(o.outside_envelope, 1);
    }
    assert_int_equal(o.flow_ok, 1);
    /* lambda still carries the bounded ticks' transport (its taint) */
    assert_int_equal(o.lambda_tainted, 1);
}

/* Tick k of the trained stroke on g_m after `far` ticks of the sample
 * far beyond it (held or estimated far off): lambda's taint.  Returns the
 * ticks the taint flagged, with the time of the last untrusted tick and
 * the residence time |Omega| / Q it started, Q the smaller of that tick's
 * Q_out and the last ok one's. */
static int taint_run(int fallback, int ticks, double *t_bad, double *t_res,
                     double *t_clear)
{
    cm_model_params prm = scene();
    cm_outputs o;
    real_t lo, hi;
    int tainted = 0;
    double q_ok = 0.0;
    assert_int_equal(cm_model_init(&g_m, &prm, CM_R(0.7)), CM_OK);
    assert_int_equal(cm_model_set_rom(&g_m, &g_b), CM_OK);
    assert_int_equal(cm_model_set_rom_options(&g_m, 2, fallback), CM_OK);
    assert_int_equal(cm_model_sample_bounds(&g_m, &lo, &hi), CM_OK);
    const real_t far = CM_R(0.95) * hi / CM_PH_SAMPLE_FACTOR;
    *t_bad = *t_res = *t_clear = -1.0;
    for (int k = 1; k <= ticks; k++) {
        const real_t ph = k <= 3 ? far
                                 : cm_stroke_ph(CM_R(0.7), CM_R(1.2), CM_R(1.0),
                                                (real_t)(0.05 * k));
        assert_int_equal(cm_model_step(&g_m, ph, &o), CM_OK);
        if (o.tick_kind == CM_TICK_REDUCED && !o.flow_ok &&
            (o.flow_held || fabs((double)o.q_err_est) > CM_ROM_ADJ_MAX)) {
            const double q = q_ok > 0.0 && q_ok < (double)o.Q_out
                                 ? q_ok
                                 : (double)o.Q_out;
            *t_bad = (double)o.t;
            *t_res = (double)g_m.rom.area / q;
        }
        tainted += o.lambda_tainted;
        if (o.lambda_tainted) {
            assert_int_equal(o.status, CM_STEP_DEGRADED);
        } else if (o.status == CM_STEP_OK) {
            q_ok = (double)o.Q_out;
        }
        if (*t_bad > 0.0 && *t_clear < 0.0 && !o.lambda_tainted) {
            *t_clear = (double)o.t;
        }
    }
    return tainted;
}

/* lambda's taint: on the bounded path, a held or far-off reduced tick's
 * flow transported lambda, and every tick within a residence time
 * |Omega| / Q_out of it is flagged, then certified again; with the
 * fallback the full tick transported lambda and nothing is tainted. */
static void test_lambda_taint(void **state)
{
    double t_bad, t_res, t_clear;
    (void)state;
    const int n = taint_run(0, 5000, &t_bad, &t_res, &t_clear);
    print_message("taint: last untrusted tick t = %.2f, residence %.2f, "
                  "cleared at t = %.2f, %d ticks flagged by it\n",
                  t_bad, t_res, t_clear, n);
    assert_true(t_bad > 0.0 && t_res > 0.0);
    assert_true(t_clear > 0.0); /* the run reaches past it */
    assert_true(t_clear > t_bad + t_res - TOL(1e-9, 1e-3));
    assert_true(t_clear <= t_bad + t_res + 0.05 + TOL(1e-9, 1e-3));
    assert_int_equal(taint_run(1, 200, &t_bad, &t_res, &t_clear), 0);
}

/* Live input `which` of the test scene changed on m: 0 lambda_in x 1.25,
 * 1 delta x 1.5, 2 dt x 0.9. */
static void change_input(cm_model *m, int which)
{
    cm_crush c = m->prm.crush;
    if (which == 0) {
        assert_int_equal(cm_model_set_lambda_in(m, CM_R(1.25) * c.lambda_in),
                         CM_OK);
    } else if (which == 1) {
        c.delta *= CM_R(1.5);
        assert_int_equal(cm_model_set_crush(m, &c), CM_OK);
    } else {
        assert_int_equal(cm_model_set_dt(m, CM_R(0.9) * m->prm.dt), CM_OK);
    }
}

/* 40 ticks of the trained stroke on two models of prm: g_m with the model
 * g_b, g_full with its copy g_b2, both without fallback, after live input
 * `which` (change_input; -1: none) changed on both.  Every tick of g_m is
 * outside the envelope and degraded, none of g_full's, and their outputs
 * are the same to the bit: the envelope moves flags only.  Returns the
 * ticks g_full certified. */
static int outside_pair_run(const cm_model_params *prm, int which)
{
    cm_outputs o, o2;
    int certified = 0;
    assert_int_equal(cm_model_init(&g_m, prm, CM_R(0.7)), CM_OK);
    assert_int_equal(cm_model_init(&g_full, prm, CM_R(0.7)), CM_OK);
    assert_int_equal(cm_model_set_rom(&g_m, &g_b), CM_OK);
    assert_int_equal(cm_model_set_rom(&g_full, &g_b2), CM_OK);
    assert_int_equal(cm_model_set_rom_options(&g_m, 2, 0), CM_OK);
    assert_int_equal(cm_model_set_rom_options(&g_full, 2, 0), CM_OK);
    if (which >= 0) {
        change_input(&g_m, which);
        change_input(&g_full, which);
    }
    for (int k = 1; k <= 40; k++) {
        const real_t ph = cm_stroke_ph(CM_R(0.7), CM_R(1.2), CM_R(1.0),
                                       (real_t)(0.05 * k));
        assert_int_equal(cm_model_step(&g_m, ph, &o), CM_OK);
        assert_int_equal(cm_model_step(&g_full, ph, &o2), CM_OK);
        assert_int_equal(o.outside_envelope, 1);
        assert_int_equal(o.status, CM_STEP_DEGRADED);
        assert_int_equal(o2.outside_envelope, 0);
        certified += o2.status == CM_STEP_OK;
        assert_memory_equal(&o.Q_out, &o2.Q_out, sizeof o.Q_out);
        assert_memory_equal(&o.lambda_out_flux, &o2.lambda_out_flux,
                            sizeof o.Q_out);
    }
    return certified;
}

/* Live inputs the model was not trained at (a new lambda_in, new crushing,
 * another sample period): every reduced tick is flagged outside the
 * envelope.  The envelope moves flags only: a copy of the model whose
 * envelope admits every input gives the same outputs to the bit, and
 * certifies ticks. */
static void test_live_inputs_outside_envelope(void **state)
{
    cm_model_params prm = scene();
    real_t v[CM_ROM_INPUT_N];
    (void)state;
    cm_rom_inputs(&prm.crush, &prm.feed, prm.dt, v); /* the scene's inputs */
    assert_memory_equal(g_b.in_lo, v, sizeof v);
    assert_memory_equal(g_b.in_hi, v, sizeof v);
    g_b2 = g_b;
    for (int k = 0; k < CM_ROM_INPUT_N; k++) {
        g_b2.in_lo[k] = CM_R(-1e30);
        g_b2.in_hi[k] = CM_R(1e30);
    }
    for (int which = 0; which < 3; which++) {
        const int certified = outside_pair_run(&prm, which);
        print_message("input %d: %d of 40 ticks certified by the widened "
                      "envelope\n", which, certified);
        assert_true(certified > 20);
    }
}

/* A feed grading the model was not trained with: the flow sees the feed's
 * mean size at the inlet (classes.c), so the envelope's inlet size is that
 * mean, and every reduced tick of a one-size model is flagged.  A copy
 * whose inlet size is the feed's mean certifies ticks with the same
 * outputs to the bit. */
static void test_feed_outside_envelope(void **state)
{
    cm_model_params prm = scene();
    const real_t sv[3] = {CM_R(0.08), CM_R(0.1), CM_R(0.125)};
    const real_t pct[3] = {CM_R(0.0), CM_R(50.0), CM_R(100.0)};
    real_t v[CM_ROM_INPUT_N];
    (void)state;
    assert_int_equal(cm_grading_from_table(&prm.feed, 3, sv, pct), CM_OK);
    const real_t mean = CM_R(0.5) * (CM_SQRT(sv[0] * sv[1]) +
                                     CM_SQRT(sv[1] * sv[2]));
    assert_true(fabs((double)(cm_grading_mean_size(&prm.feed) - mean)) <
                TOL(1e-15, 1e-6));
    cm_rom_inputs(&prm.crush, &prm.feed, prm.dt, v);
    assert_true(v[CM_ROM_IN_LAMBDA_IN] == cm_grading_mean_size(&prm.feed));
    g_b2 = g_b;
    g_b2.in_lo[CM_ROM_IN_LAMBDA_IN] = v[CM_ROM_IN_LAMBDA_IN];
    g_b2.in_hi[CM_ROM_IN_LAMBDA_IN] = v[CM_ROM_IN_LAMBDA_IN];
    const int certified = outside_pair_run(&prm, -1);
    print_message("feed of mean %.4f: %d of 40 ticks certified at its mean\n",
                  (double)v[CM_ROM_IN_LAMBDA_IN], certified);
    assert_true(certified > 20);
}

/* ---- the restart after a held tick ------------------------------------------ */
/* A reduced state the solve cannot leave (here: forged far outside the
 * basis' trained states) is held, flagged; the next tick starts from the
 * tabulated state nearest its sample in p_h (rom.c rom_restart) and is
 * certified and on the full-order tick again, without the fallback. */
/* The largest relative Q_out difference to the full tick over strokes
 * 2..6 of the trained stroke, at 2 chord iterations without fallback;
 * secant_only empties the predictor's ring before every tick. */
static double stroke_err(int secant_only)
{
    cm_model_params prm = scene();
    cm_outputs o, of;
    double e = 0.0;
    start_pair(&prm);
    assert_int_equal(cm_model_set_rom_options(&g_m, 2, 0), CM_OK);
    for (int k = 1; k <= 120; k++) {
        const real_t ph = cm_stroke_ph(CM_R(0.7), CM_R(1.2), CM_R(1.0),
                                       (real_t)(0.05 * k));
        if (secant_only) {
            g_m.rom.hist_n = 0;
        }
        assert_int_equal(cm_model_step(&g_m, ph, &o), CM_OK);
        assert_int_equal(cm_model_step(&g_full, ph, &of), CM_OK);
        if (k > 20) {
            e = fmax(e, fabs((double)(o.Q_out / of.Q_out) - 1.0));
        }
    }
    return e;
}

/* The predictor (rom.c rom_predict): the last solution plus the step the
 * stroke before took into the same phase beats the secant through the
 * last two solutions, in the crushing transient too. */
static void test_stroke_step_predictor(void **state)
{
    (void)state;
    const double e_step = stroke_err(0), e_secant = stroke_err(1);
    print_message("2 iterations, strokes 2-6: Q_out within %.3f %% (secant "
                  "%.3f %%)\n", 100.0 * e_step, 100.0 * e_secant);
    assert_true(e_step < 0.5 * e_secant);
    assert_true(e_step < 0.01);
}

/* Tick 21 of the reference stroke from a forged reduced state (tick 20's
 * coordinates 50 (a_0 + 1)); its flow_held. */
static int forged_tick_held(const cm_rom_basis *b)
{
    cm_model_params prm = scene();
    cm_outputs o;
    start_pair_with(&prm, b);
    for (int k = 1; k <= 21; k++) {
        const real_t ph = cm_stroke_ph(CM_R(0.7), CM_R(1.2), CM_R(1.0),
                                       (real_t)(0.05 * k));
        assert_int_equal(cm_model_step(&g_m, ph, &o), CM_OK);
        if (k == 20) {
            for (int i = 0; i < b->r; i++) {
                g_m.rom.a[i] = CM_R(50.0) * (b->aj[0][i] + CM_R(1.0));
            }
            g_m.rom.have_prev = 0;
            g_m.rom.hist_n = 0; /* no same-phase start either */
        }
    }
    return o.flow_held;
}

/* The reduced tick holds above max(CM_FLOW_HOLD_TOL, res_tol) r_scale
 * (rom.c rom_hold_tol), never below the certificate's bound: the forged
 * tick that the default model holds is published, flagged, by a model
 * whose calibrated bound is beyond its residual. */
static void test_hold_bound_follows_res_tol(void **state)
{
    (void)state;
    assert_int_equal(forged_tick_held(&g_b), 1);
    g_b2 = g_b;
    g_b2.res_tol = CM_R(1e6);
    assert_int_equal(forged_tick_held(&g_b2), 0);
    assert_int_not_equal(g_m.out.status, CM_STEP_OK);
}

static void test_restart_after_hold(void **state)
{
    cm_model_params prm = scene();
    cm_outputs o, of;
    (void)state;
    start_pair(&prm);
    for (int k = 1; k <= 23; k++) {
        const real_t ph = cm_stroke_ph(CM_R(0.7), CM_R(1.2), CM_R(1.0),
                                       (real_t)(0.05 * k));
        assert_int_equal(cm_model_step(&g_m, ph, &o), CM_OK);
        assert_int_equal(cm_model_step(&g_full, ph, &of), CM_OK);
        if (k == 20) { /* the forged state */
            for (int i = 0; i < g_b.r; i++) {
                g_m.rom.a[i] = CM_R(50.0) * (g_b.aj[0][i] + CM_R(1.0));
            }
            g_m.rom.have_prev = 0;
            g_m.rom.hist_n = 0; /* no same-phase start either */
        }
        if (k == 21) {
            assert_int_equal(o.flow_held, 1);
            assert_int_equal(o.status, CM_STEP_DEGRADED);
        }
    }
    print_message("after the hold: Q_out %.6g, full %.6g\n", (double)o.Q_out,
                  (double)of.Q_out);
    assert_int_equal(o.flow_held, 0);
    assert_int_equal(o.flow_ok, 1); /* its flow certified, */
    assert_int_equal(o.lambda_tainted, 1); /* its lambda the held flow's */
    assert_true(fabs((double)(o.Q_out / of.Q_out) - 1.0) < 0.02);
}

/* ---- the init from a trained model (the loaded-model firmware's start) --- */
/* cm_model_init_rom solves the reduced steady state at ph0 without the
 * full-order solver: its first outputs within 1 % of the full init's;
 * then 2 strokes of the trained stroke at 2 iterations without fallback,
 * every tick certified and within 2 % of the full-order tick in Q_out. */
static void test_init_rom(void **state)
{
    const cm_model_params prm = scene();
    cm_outputs o, of;
    (void)state;
    assert_int_equal(cm_model_init(&g_full, &prm, CM_R(0.7)), CM_OK);
    assert_int_equal(cm_model_init_rom(&g_m, &prm, CM_R(0.7), &g_b), CM_OK);
    assert_ptr_equal(g_m.rom.b, &g_b);
    assert_int_equal(cm_model_last_outputs(&g_m, &o), CM_OK);
    assert_int_equal(cm_model_last_outputs(&g_full, &of), CM_OK);
    assert_int_equal(o.status, CM_STEP_OK);
    const double e0 = fabs((double)(o.Q_out / of.Q_out) - 1.0);
    double emax = 0.0;
    assert_true(e0 < 0.01);
    assert_true(fabs((double)(o.mean_speed / of.mean_speed) - 1.0) < 0.01);
    assert_int_equal(cm_model_set_rom_options(&g_m, 2, 0), CM_OK);
    for (int k = 1; k <= 40; k++) {
        const real_t ph = cm_stroke_ph(CM_R(0.7), CM_R(1.2), CM_R(1.0),
                                       (real_t)(0.05 * k));
        assert_int_equal(cm_model_step(&g_m, ph, &o), CM_OK);
        assert_int_equal(cm_model_step(&g_full, ph, &of), CM_OK);
        assert_int_equal(o.tick_kind, CM_TICK_REDUCED);
        assert_int_equal(o.status, CM_STEP_OK);
        emax = fmax(emax, fabs((double)(o.Q_out / of.Q_out) - 1.0));
    }
    print_message("init from the model: Q_out %.3f %% off the full init, "
                  "ticks within %.3f %%\n", 100.0 * e0, 100.0 * emax);
    assert_true(emax < 0.02);
}

/* Refused: no basis, a damaged one, one of another channel (the running
 * model untouched), and a model whose mean is forged off every flow, so
 * that no reduced state at ph0 comes within the hold bound (not ready).
 * A first sample far beyond the trained stroke is never answered as
 * certified: refused, or flagged. */
static void test_init_rom_refused(void **state)
{
    cm_model_params prm = scene();
    real_t lo, hi;
    (void)state;
    assert_int_equal(cm_model_init(&g_m, &prm, CM_R(0.7)), CM_OK);
    memcpy(&g_full, &g_m, sizeof g_m);
    assert_int_equal(cm_model_init_rom(&g_m, &prm, CM_R(0.7), NULL),
                     CM_ERR_ARG);
    memcpy(&g_b2, &g_b, sizeof g_b);
    g_b2.magic ^= 1u;
    assert_int_equal(cm_model_init_rom(&g_m, &prm, CM_R(0.7), &g_b2),
                     CM_ERR_ROM_FORMAT);
    prm.flow.theta += CM_R(0.01);
    assert_int_equal(cm_model_init_rom(&g_m, &prm, CM_R(0.7), &g_b),
                     CM_ERR_ROM_SCENE);
    assert_memory_equal(&g_m, &g_full, sizeof g_m);
    prm = scene();
    assert_int_equal(cm_model_sample_bounds(&g_m, &lo, &hi), CM_OK);
    const real_t far = CM_R(0.95) * hi / CM_PH_SAMPLE_FACTOR;
    assert_true(far > CM_R(1.25) * g_b.ph_hi);
    const int rc = cm_model_init_rom(&g_m, &prm, far, &g_b);
    assert_true(rc == CM_ERR_NO_CONVERGENCE ||
                (rc == CM_OK && g_m.out.status == CM_STEP_DEGRADED));
    /* a mean shifted off every flow: no coordinates reach a residual
     * within the hold bound */
    memcpy(&g_b2, &g_b, sizeof g_b);
    for (int k = 0; k < g_b2.nz; k++) {
        g_b2.zbar[k] += CM_R(5.0);
    }
    assert_int_equal(cm_model_init_rom(&g_m, &prm, CM_R(0.7), &g_b2),
                     CM_ERR_NO_CONVERGENCE);
    assert_false(cm_model_ready(&g_m));
}

/* ---- the fine trainer's output correction ----------------------------------- */
static cm_model g_fine;
static cm_rom_basis g_bf, g_bx;

/* Mean Q_out, mean_speed and lambda_out_flux (mean[0..2]) of ticks k0 + 1
 * .. k1 of the reference stroke on m (k counted from the init). */
static void stroke_means(cm_model *m, int k1, int k0, double mean[3])
{
    cm_outputs o;
    mean[0] = mean[1] = mean[2] = 0.0;
    for (int k = 1; k <= k1; k++) {
        const real_t ph = cm_stroke_ph(CM_R(0.7), CM_R(1.2), CM_R(1.0),
                                       (real_t)(0.05 * k));
        assert_int_equal(cm_model_step(m, ph, &o), CM_OK);
        if (k > k0) {
            mean[0] += (double)o.Q_out / (k1 - k0);
            mean[1] += (double)o.mean_speed / (k1 - k0);
            mean[2] += (double)o.lambda_out_flux / (k1 - k0);
        }
    }
}

/* The same window from fresh inits on the fine full model (pf), the
 * corrected reduced tick of basis b with its fallback, and the coarse full
 * tick (prm): rows f, c, r of means. */
static void three_runs(const cm_model_params *prm, const cm_model_params *pf,
                       const cm_rom_basis *b, int k1, int k0, double f[3],
                       double c[3], double r[3])
{
    assert_int_equal(cm_model_init(&g_fine, pf, CM_R(0.7)), CM_OK);
    stroke_means(&g_fine, k1, k0, f);
    start_pair_with(prm, b);
    assert_int_equal(cm_model_set_rom_options(&g_m, 2, 1), CM_OK);
    stroke_means(&g_m, k1, k0, c);
    stroke_means(&g_full, k1, k0, r);
}

/* The table's samples, each within the scene's own stroke [lo, hi] (the
 * basis trains on one widened by 5 %; the correction must not). */
static void table_in_stroke(const cm_rom_basis *b, double lo, double hi)
{
    const double span = (double)(b->ph_hi - b->ph_lo);
    assert_true((double)b->ph_lo < lo - 1e-3 && (double)b->ph_hi > hi + 1e-3);
    for (int t = 0; t < b->nk; t++) {
        const double ph = (double)b->ph_lo + (double)b->kx[t][0] * span;
        assert_true(ph >= lo - 1e-5 && ph <= hi + 1e-5); /* float rounding */
    }
}

/* The fine-correction tests' training: 6 strokes of the 8 x 4 scene,
 * the table's fine mesh 16 x 8. */
static void fine_opts(const cm_model_params *prm, ct_rom_opts *o)
{
    ct_rom_default_opts(prm, 1.0, o);
    o->strokes = 6;
    o->fine_nx = 16;
    o->fine_ny = 8;
}

/* Trained beside the full model on 16 x 8 (rom_train.c fine_correction),
 * on the scene's own stroke, the 8 x 4 reduced tick's flow outputs move to
 * the 16 x 8 model's: over strokes 7 and 8, beyond the 6 the training ran,
 * its mean Q_out and mean_speed are within 1 % of the 16 x 8 run (-0.63 %
 * and -0.64 % measured), and the 8 x 4 full tick is more than 2 times as
 * far (-5.14 %, -2.64 %).  Over strokes 2 and 3, whose outlet sizes the
 * table holds, lambda_out_flux moves to less than half the 8 x 4 tick's
 * difference (-0.38 % -> +0.01 %); over 7 and 8, beyond them, it is not
 * moved farther.  The file keeps the correction; a forged one is held to
 * exp(CM_ROM_CORR_MAX) or refused. */
static void test_fine_correction(void **state)
{
    ct_rom_opts o;
    ct_rom_report rep;
    cm_model_params prm = scene(), pf = scene();
    double f[3], c[3], r[3];
    (void)state;
    fine_opts(&prm, &o);
    assert_int_equal(ct_rom_train(&prm, 0.7, 1.2, &o, &g_bf, &rep), CM_OK);
    assert_int_equal(g_bf.fine_nx, 16);
    assert_true(rep.corr_rows > 100 && rep.corr_fit[0] < rep.corr_rms[0]);
    table_in_stroke(&g_bf, 0.7, 1.7);
    pf.flow.nx = 16;
    pf.flow.ny = 8;
    three_runs(&prm, &pf, &g_bf, 160, 120, f, c, r);
    const double qf = f[0], uf = f[1], lf = f[2];
    const double qc = c[0], uc = c[1], lc = c[2];
    const double qr = r[0], ur = r[1], lr = r[2];
    print_message("  mean lambda_out_flux over strokes 7-8: 8 x 4 full "
                  "%+.2f %%, corrected %+.2f %% from 16 x 8\n",
                  100 * (lr / lf - 1), 100 * (lc / lf - 1));
    assert_true(fabs(lc / lf - 1.0) <= fabs(lr / lf - 1.0) + 1e-3);
    print_message("  mean Q_out over strokes 7-8: 16 x 8 %.7g, 8 x 4 full "
                  "%.7g (%+.2f %%), corrected reduced %.7g (%+.2f %%); "
                  "mean_speed %+.2f %% -> %+.2f %%\n",
                  qf, qr, 100 * (qr / qf - 1), qc, 100 * (qc / qf - 1),
                  100 * (ur / uf - 1), 100 * (uc / uf - 1));
    assert_true(fabs(qc / qf - 1.0) < 1e-2 && fabs(uc / uf - 1.0) < 1e-2);
    assert_true(fabs(qr / qf - 1.0) > 2.0 * fabs(qc / qf - 1.0));
    assert_true(fabs(ur / uf - 1.0) > 2.0 * fabs(uc / uf - 1.0));
    /* strokes 2-3, inside the table's outlet sizes: lambda_out_flux too */
    three_runs(&prm, &pf, &g_bf, 60, 20, f, c, r);
    const double lf2 = f[2], lc2 = c[2], lr2 = r[2];
    print_message("  mean lambda_out_flux over strokes 2-3: 8 x 4 full "
                  "%+.2f %%, corrected %+.2f %% from 16 x 8\n",
                  100 * (lr2 / lf2 - 1), 100 * (lc2 / lf2 - 1));
    assert_true(fabs(lc2 / lf2 - 1.0) < 0.5 * fabs(lr2 / lf2 - 1.0));
    /* the byte image keeps it */
    const long n = cm_rom_to_bytes(&g_bf, g_buf, (long)sizeof g_buf);
    assert_true(n > 0);
    assert_int_equal(cm_rom_from_bytes(g_buf, n, &g_bx), CM_OK);
    assert_int_equal(g_bx.fine_ny, 8);
    assert_int_equal(g_bx.nk, g_bf.nk);
    assert_memory_equal(g_bx.ky, g_bf.ky, sizeof g_bf.ky[0] * (size_t)g_bf.nk);
    /* forged: the factor held at exp(CM_ROM_CORR_MAX), then refused values */
    cm_outputs a, b;
    for (int t = 0; t < g_bx.nk; t++) {
        g_bx.ky[t][0] = g_bx.ky[t][1] = CM_R(0.0);
    }
    start_pair_with(&prm, &g_bx);
    assert_int_equal(cm_model_step(&g_m, CM_R(0.8), &a), CM_OK);
    for (int t = 0; t < g_bx.nk; t++) {
        g_bx.ky[t][0] = CM_R(40.0);
    }
    start_pair_with(&prm, &g_bx);
    assert_int_equal(cm_model_step(&g_m, CM_R(0.8), &b), CM_OK);
    assert_true(fabs((double)(b.Q_out / a.Q_out) -
                     exp((double)CM_ROM_CORR_MAX)) < 1e-5);
    assert_true(b.mean_speed == a.mean_speed);
    g_bx.kx[1][2] = (real_t)NAN;
    assert_int_equal(cm_rom_check(&g_bx), CM_ERR_ROM_FORMAT);
    g_bx.kx[1][2] = CM_R(0.0);
    g_bx.fine_ny = 0;
    assert_int_equal(cm_rom_check(&g_bx), CM_ERR_ROM_CONFIG);
    g_bx.fine_ny = 8;
    g_bx.nk = CM_ROM_KNN - 1;
    assert_int_equal(cm_rom_check(&g_bx), CM_ERR_ROM_CONFIG);
}

/* Ticks 1..k of the reference stroke on g_m (reduced, the corrected model
 * b) and g_fine (the full tick on b's 16 x 8 table mesh); before tick k
 * the reduced state is forged far off (a = 50 (a_0 + 1), as
 * test_restart_after_hold), so that tick k is held.  lf: when > 0, the
 * last uncorrected lambda_out_flux, forged too.  Tick k-1's outputs in
 * *prev, tick k's in *o and the 16 x 8 tick's Q_out in *q16. */
static void held_run(const cm_rom_basis *b, int k, real_t lf, cm_outputs *prev,
                     cm_outputs *o, double *q16)
{
    cm_model_params prm = scene(), pf = scene();
    cm_outputs of;
    pf.flow.nx = 16;
    pf.flow.ny = 8;
    assert_int_equal(cm_model_init(&g_fine, &pf, CM_R(0.7)), CM_OK);
    start_pair_with(&prm, b);
    for (int t = 1; t <= k; t++) {
        const real_t ph = cm_stroke_ph(CM_R(0.7), CM_R(1.2), CM_R(1.0),
                                       (real_t)(0.05 * t));
        if (t == k) {
            for (int i = 0; i < b->r; i++) {
                g_m.rom.a[i] = CM_R(50.0) * (b->aj[0][i] + CM_R(1.0));
            }
            g_m.rom.have_prev = 0;
            g_m.rom.hist_n = 0;
            g_m.rom.lf_raw = lf > CM_R(0.0) ? lf : g_m.rom.lf_raw;
        }
        assert_int_equal(cm_model_step(&g_m, ph, o), CM_OK);
        assert_int_equal(cm_model_step(&g_fine, ph, &of), CM_OK);
        if (t == k - 1) {
            *prev = *o;
        }
    }
    *q16 = (double)of.Q_out;
}

/* A held reduced tick of a corrected model publishes the table's target
 * Q_out at its phase and size (cm__rom_held_outputs), not the last tick's:
 * at tick 25, mid-stroke where Q_out moves fastest, it is within 0.5 % of
 * the 16 x 8 tick, and nearer it than tick 24's by more than 10 times.  It
 * is not corrected again (a second factor would put it about 5 % off).
 * Its mean_speed follows Q_out's ratio; the tick is flagged.  At a size
 * outside the table's, the last outputs are kept to the bit. */
static void test_held_tick_from_table(void **state)
{
    cm_outputs o, o24;
    double q16;
    (void)state;
    assert_true(g_bf.nk >= CM_ROM_KNN); /* test_fine_correction's model */
    held_run(&g_bf, 25, CM_R(0.0), &o24, &o, &q16);
    assert_int_equal(o.flow_held, 1);
    assert_int_equal(o24.flow_held, 0);
    assert_int_not_equal(o.status, CM_STEP_OK);
    const double e = (double)o.Q_out / q16 - 1.0;
    const double e24 = (double)o24.Q_out / q16 - 1.0;
    print_message("  held tick 25: Q_out %+.3f %% from 16 x 8 (tick 24's "
                  "outputs %+.3f %%)\n",
                  100.0 * e, 100.0 * e24);
    assert_true(fabs(e) < 5e-3 && 10.0 * fabs(e) < fabs(e24));
    assert_true(fabs((double)(o.mean_speed / o24.mean_speed) -
                     (double)(o.Q_out / o24.Q_out)) < TOL(1e-9, 1e-5));
    /* a size ten times the table's largest: nothing to look up */
    real_t lf_max = CM_R(0.0);
    for (int t = 0; t < g_bf.nk; t++) {
        lf_max = CM_EXP(g_bf.kx[t][1]) > lf_max ? CM_EXP(g_bf.kx[t][1]) : lf_max;
    }
    held_run(&g_bf, 25, CM_R(10.0) * lf_max, &o24, &o, &q16);
    assert_int_equal(o.flow_held, 1);
    assert_true(o.Q_out == o24.Q_out && o.mean_speed == o24.mean_speed);
}

/* fine_max_ticks (rom build --fine-max-ticks): the correction's
 * trajectory goes on after the 6 trained strokes until the 16 x 8 model's
 * stroke means change by at most CT_ROM_TABLE_TOL, within the bound, so
 * that its table reaches the periodic state.  Over strokes 49-50, beyond
 * both the training and the table, the corrected mean Q_out and
 * lambda_out_flux are within 0.5 % of the 16 x 8 run's (measured -0.04 %
 * and -0.42 %), and Q_out nearer it than with the 6-stroke table
 * (test_fine_correction's model, -1.55 %), whose sizes there lie below
 * its range (lambda_out_flux uncorrected, +0.27 %; what the settled table
 * leaves of it is the reduced tick's own size error, which the
 * correction of the full tick's bias uncovers). */
static void test_fine_table_settles(void **state)
{
    ct_rom_opts o;
    ct_rom_report rep;
    cm_model_params prm = scene(), pf = scene();
    double f[3], c[3], c6[3], r[3];
    (void)state;
    fine_opts(&prm, &o);
    o.fine_max_ticks = 3000;
    assert_int_equal(ct_rom_train(&prm, 0.7, 1.2, &o, &g_bx, &rep), CM_OK);
    print_message("  the table's trajectory: %d ticks, %d rows\n",
                  rep.corr_ticks, rep.corr_rows);
    assert_true(rep.corr_ticks > 6 * 20 && rep.corr_ticks < 3000);
    assert_true(rep.corr_ticks % 20 == 0); /* at a stroke's end */
    pf.flow.nx = 16;
    pf.flow.ny = 8;
    three_runs(&prm, &pf, &g_bf, 1000, 960, f, c6, r);
    three_runs(&prm, &pf, &g_bx, 1000, 960, f, c, r);
    for (int k = 0; k < 3; k += 2) {
        print_message("  %s over strokes 49-50 against 16 x 8: 8 x 4 full "
                      "%+.2f %%, 6-stroke table %+.2f %%, settled %+.2f %%\n",
                      k == 0 ? "Q_out" : "lambda_out_flux",
                      100 * (r[k] / f[k] - 1), 100 * (c6[k] / f[k] - 1),
                      100 * (c[k] / f[k] - 1));
        assert_true(fabs(c[k] / f[k] - 1.0) < 5e-3);
    }
    assert_true(fabs(c[0] / f[0] - 1.0) < 0.5 * fabs(c6[0] / f[0] - 1.0));
}

/* fine_order 1 (rom build --fine-richardson): the table maps the 8 x 4
 * tick to T = 2 F - F_half, the 16 x 8 model's outputs extrapolated at
 * order 1 with those of its half mesh (8 x 4, here the trainer's own;
 * mean_speed by Q_out's ratio T / F).  Over strokes 7 and 8, beyond the 6
 * trained, the corrected mean Q_out and mean_speed are within 2 % of the
 * target made of the two full runs' means (-1.08 % and -1.10 % measured),
 * and the 16 x 8 run (-4.89 % both) is farther, by more than 1 / 0.6: the table carries the
 * extrapolation, not the fine mesh.  (Whether order 1 is the right order
 * is the typical scenes' measurement at 24 x 16 -> 48 x 32, docs/rom.md
 * "Richardson"; at these coarse meshes the order is higher, and 2 F16 - F8
 * overshoots the 32 x 16 run by 2.9 %.)  The file keeps the order. */
static void test_fine_richardson(void **state)
{
    ct_rom_opts o;
    ct_rom_report rep;
    cm_model_params prm = scene(), p16 = scene();
    double f[3], c[3], r[3], t[3];
    (void)state;
    fine_opts(&prm, &o);
    o.fine_order = 1;
    assert_int_equal(ct_rom_train(&prm, 0.7, 1.2, &o, &g_bf, &rep), CM_OK);
    assert_int_equal(g_bf.fine_order, 1);
    p16.flow.nx = 16;
    p16.flow.ny = 8;
    three_runs(&prm, &p16, &g_bf, 160, 120, f, c, r);
    t[0] = 2.0 * f[0] - r[0];
    t[1] = f[1] * t[0] / f[0]; /* M(|u|): Q_out's relative step */
    for (int k = 0; k < 2; k++) {
        print_message("  %s over strokes 7-8 against its target (%.7g): "
                      "16 x 8 %+.2f %%, corrected %+.2f %%\n",
                      k == 0 ? "mean Q_out" : "mean_speed", t[k],
                      100 * (f[k] / t[k] - 1), 100 * (c[k] / t[k] - 1));
        assert_true(fabs(c[k] / t[k] - 1.0) < 2e-2);
        assert_true(0.6 * fabs(f[k] / t[k] - 1.0) > fabs(c[k] / t[k] - 1.0));
    }
    const long n = cm_rom_to_bytes(&g_bf, g_buf, (long)sizeof g_buf);
    assert_true(n > 0);
    assert_int_equal(cm_rom_from_bytes(g_buf, n, &g_bx), CM_OK);
    assert_int_equal(g_bx.fine_order, 1);
    g_bx.fine_order = 2;
    assert_int_equal(cm_rom_check(&g_bx), CM_ERR_ROM_CONFIG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bytes_round_trip),
        cmocka_unit_test(test_bytes_refused),
        cmocka_unit_test(test_other_scene_refused),
        cmocka_unit_test(test_jacobian_fd),
        cmocka_unit_test(test_adjoint_fd),
        cmocka_unit_test(test_res_tol_calibration),
        cmocka_unit_test(test_iters_from_model),
        cmocka_unit_test(test_training_follows_transient),
        cmocka_unit_test(test_hold_bound_follows_res_tol),
        cmocka_unit_test(test_stroke_step_predictor),
        cmocka_unit_test(test_tracks_trainer),
        cmocka_unit_test(test_sloped_ends),
        cmocka_unit_test(test_fallback_is_full_tick),
        cmocka_unit_test(test_certificate_flags_errors),
        cmocka_unit_test(test_certificate_deadband),
        cmocka_unit_test(test_adjoint_correction),
        cmocka_unit_test(test_certificate_outside_envelope),
        cmocka_unit_test(test_live_inputs_outside_envelope),
        cmocka_unit_test(test_feed_outside_envelope),
        cmocka_unit_test(test_lambda_taint),
        cmocka_unit_test(test_restart_after_hold),
        cmocka_unit_test(test_init_rom),
        cmocka_unit_test(test_init_rom_refused),
        cmocka_unit_test(test_fine_correction),
        cmocka_unit_test(test_held_tick_from_table),
        cmocka_unit_test(test_fine_table_settles),
        cmocka_unit_test(test_fine_richardson),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
