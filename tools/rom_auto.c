/* rom_auto.c - a scene's reduced model for the command line: training
 * with the host configuration and the cache of `crusher run`
 * (docs/rom.md "The reduced tick by default"). */
#include "rom_auto.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "rom_file.h"

void ct_rom_host_opts(const cm_model_params *prm, double R, ct_rom_opts *o,
                      int *modes_max)
{
    ct_rom_default_opts(prm, R, o);
    o->modes = 16;
    o->test = 2 * o->modes;
    o->error_test = 1;
    o->iters = 5;
    *modes_max = 32;
}

int ct_rom_weak(const ct_rom_report *r)
{
    return (double)r->calib_ok < CT_ROM_VERIFIED * (double)r->calib_ticks;
}

static int train_error(const ct_io *io, int rc, const ct_rom_opts *o,
                       const ct_rom_report *rep)
{
    if (rc == CT_ROM_ERR_FEW_SNAPSHOTS)
        ct_errorf(io, "training failed: %d of %d full-order ticks were ok, "
                      "no more than the %d modes (more --strokes, or fewer "
                      "--modes)",
                  rep->snapshots, rep->ticks, o->modes);
    else if (rc == CT_ROM_ERR_FEW_CORR)
        ct_errorf(io, "training failed in its fine correction: the %d x %d "
                      "full-order tick and the trainer were both ok on only "
                      "%d ticks of the scene's stroke, fewer than the %d it "
                      "needs (train without --fine for an uncorrected model)",
                  o->fine_nx, o->fine_ny, rep->corr_rows, 4 * CM_ROM_KNN);
    else
        ct_errorf(io, "training failed in its %s step: %s",
                  rep->stage ? rep->stage : "first", cm_strerror(rc));
    return CT_EXIT_FAIL;
}

/* The fraction of the calibration ticks within 1 % of the trainer. */
static double verified(const ct_rom_report *r)
{
    return r->calib_ticks > 0 ? (double)r->calib_ok / r->calib_ticks : 0.0;
}

static cm_rom_basis g_first; /* the first model, while another is tried */

/* A weak residual-test-space model once more with the error test space;
 * the one that verifies more of its ticks is kept (docs/rom.md
 * "Training"). */
static int retry_space(const ct_io *io, const cm_model_params *prm,
                       const ct_run_keys *rk, ct_rom_opts *o,
                       cm_rom_basis *b, ct_rom_report *rep)
{
    const ct_rom_report first = *rep;
    g_first = *b;
    ct_errorf(io, "%d of %d training ticks within 1 %% with the residual "
                  "test space: retraining with the error test space",
              rep->calib_ok, rep->calib_ticks);
    o->error_test = 1;
    const int rc = ct_rom_train(prm, rk->ph_low, rk->ph_high, o, b, rep);
    const double seconds = first.seconds + rep->seconds;
    if (rc == CM_OK && verified(rep) > verified(&first)) {
        rep->seconds = seconds;
        return CM_OK;
    }
    if (rc == CM_OK)
        ct_errorf(io, "the error test space verified %d of %d: the first "
                      "model is kept", rep->calib_ok, rep->calib_ticks);
    else
        ct_errorf(io, "the error test space failed in its %s step (%s): "
                      "the first model is kept",
                  rep->stage ? rep->stage : "first", cm_strerror(rc));
    *b = g_first;
    *rep = first;
    rep->seconds = seconds;
    o->error_test = 0;
    return CM_OK;
}

int ct_rom_train_scene(const ct_io *io, const cm_model_params *prm,
                       const ct_run_keys *rk, ct_rom_opts *o, int modes_max,
                       unsigned given, cm_rom_basis *b, ct_rom_report *rep)
{
    int rc = ct_rom_train(prm, rk->ph_low, rk->ph_high, o, b, rep);
    if (rc == CM_OK && ct_rom_weak(rep) && modes_max > o->modes) {
        const double first = rep->seconds;
        ct_errorf(io, "%d of %d training ticks within 1 %% at %d modes: "
                      "retraining with %d",
                  rep->calib_ok, rep->calib_ticks, o->modes, modes_max);
        o->modes = modes_max;
        o->test = (given & CT_GIVEN_TEST) ? o->test : 2 * modes_max;
        rc = ct_rom_train(prm, rk->ph_low, rk->ph_high, o, b, rep);
        rep->seconds += first;
    }
    if (rc == CM_OK && ct_rom_weak(rep) && !o->error_test &&
        !(given & CT_GIVEN_SPACE))
        rc = retry_space(io, prm, rk, o, b, rep);
    return rc == CM_OK ? 0 : train_error(io, rc, o, rep);
}

/* ---- the cache ------------------------------------------------------------ */
/* The build of this program: its executable's bytes. */
static uint64_t build_hash(uint64_t h)
{
    static unsigned char buf[1 << 16];
    FILE *f = fopen("/proc/self/exe", "rb");
    size_t n = 0;
    if (f == NULL)
        return ct_fnv1a(h, __DATE__ " " __TIME__, sizeof __DATE__ " " __TIME__);
    while ((n = fread(buf, 1, sizeof buf, f)) > 0)
        h = ct_fnv1a(h, buf, n);
    (void)fclose(f);
    return h;
}

/* Everything the training reads: the build, the file's version and
 * precision, the keys (not the run's length, its M_2 window, the keys a
 * run ignores or the choice of tick). */
static uint64_t scene_key(const ct_keyset *k)
{
    static const char *const skip[] = {"t_end", "avg_from", "avg_to", "rom",
                                       "ph",    "lambda",   "top",    "n",
                                       NULL};
    const unsigned v[2] = {CM_ROM_VERSION, (unsigned)sizeof(real_t)};
    uint64_t h = ct_fnv1a(CT_FNV_BASIS, "crusher rom cache 1", 19);
    h = ct_fnv1a(h, v, sizeof v);
    h = build_hash(h);
    return ct_params_hash(&k->ps, skip, h);
}

/* The cache directory into buf ("" for none). */
static void cache_dir(const char *dir, char *buf, size_t size)
{
    const char *env = getenv("CRUSHER_ROM_CACHE");
    const char *xdg = getenv("XDG_CACHE_HOME");
    const char *home = getenv("HOME");
    buf[0] = '\0';
    if (dir != NULL)
        (void)snprintf(buf, size, "%s", dir);
    else if (env != NULL)
        (void)snprintf(buf, size, "%s", env);
    else if (xdg != NULL && xdg[0] != '\0')
        (void)snprintf(buf, size, "%s/crusher", xdg);
    else if (home != NULL && home[0] != '\0')
        (void)snprintf(buf, size, "%s/.cache/crusher", home);
}

/* mkdir -p: 0, or -1. */
static int make_dirs(const char *dir)
{
    char p[1024];
    struct stat st;
    const size_t n = strlen(dir);
    if (n == 0 || n >= sizeof p)
        return -1;
    memcpy(p, dir, n + 1);
    for (size_t i = 1; i <= n; i++) {
        if (p[i] != '/' && p[i] != '\0')
            continue;
        const char c = p[i];
        p[i] = '\0';
        if (mkdir(p, 0777) != 0 && errno != EEXIST)
            return -1;
        p[i] = c;
    }
    return stat(dir, &st) == 0 && S_ISDIR(st.st_mode) ? 0 : -1;
}

/* The model written to a temporary file, then renamed to path: a run
 * beside it reads the old file or the new one, never half of one. */
static int store(const ct_io *io, const char *path, const cm_rom_basis *b)
{
    char tmp[1100];
    (void)snprintf(tmp, sizeof tmp, "%s.%ld.tmp", path, (long)getpid());
    if (ct_rom_write(io, tmp, b) != 0)
        return -1;
    if (rename(tmp, path) != 0) {
        (void)remove(tmp);
        return -1;
    }
    return 0;
}

/* A cached model that fits the scene: 1, else 0 (a note when the file is
 * there but refused). */
static int from_cache(const ct_io *io, const char *path,
                      const cm_model_params *prm, cm_rom_basis *b)
{
    const int rc = ct_rom_load(path, b);
    if (rc == CT_ROM_UNREADABLE)
        return 0;
    if (rc == CM_OK && b->nx == prm->flow.nx && b->ny == prm->flow.ny)
        return 1;
    ct_errorf(io, "note: cached reduced model '%.400s' refused (%s): "
                  "training again",
              path, rc == CM_OK ? "another mesh" : cm_strerror(rc));
    return 0;
}

int ct_rom_auto(const ct_io *io, const ct_keyset *k,
                const cm_model_params *prm, const char *dir, cm_rom_basis *b,
                ct_rom_auto_info *info)
{
    char d[900];
    ct_rom_opts o;
    ct_rom_report rep;
    int mmax = 0;
    memset(info, 0, sizeof *info);
    cache_dir(dir, d, sizeof d);
    if (d[0] != '\0')
        (void)snprintf(info->path, sizeof info->path, "%s/rom-%016llx.rom",
                       d, (unsigned long long)scene_key(k));
    if (info->path[0] != '\0' && from_cache(io, info->path, prm, b)) {
        info->from_cache = info->cached = 1;
        return 0;
    }
    ct_rom_host_opts(prm, k->run.R, &o, &mmax);
    if (ct_rom_train_scene(io, prm, &k->run, &o, mmax, 0u, b, &rep) != 0)
        return CT_EXIT_FAIL;
    info->seconds = rep.seconds;
    info->calib_ok = rep.calib_ok;
    info->calib_ticks = rep.calib_ticks;
    if (info->path[0] == '\0')
        return 0;
    if (make_dirs(d) == 0 && store(io, info->path, b) == 0)
        info->cached = 1;
    else
        ct_errorf(io, "note: cannot keep the reduced model in the cache "
                      "'%.400s': the next run trains again",
                  d);
    return 0;
}
