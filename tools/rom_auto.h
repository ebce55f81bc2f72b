/*
 * rom_auto.h - training a scene's reduced model for the command line
 * (host; prefix ct_rom_; docs/rom.md "The reduced tick by default").
 *
 * `crusher rom build` trains with the options it is given; `crusher run`
 * trains with the host configuration below, at the run's own mesh, and
 * keeps the model in a cache keyed by everything the training reads: the
 * build of crusher, the model file's version and precision, and every key
 * of the scene but the run's length and M_2 window.
 */
#ifndef CT_ROM_AUTO_H
#define CT_ROM_AUTO_H

#include "crusher.h"
#include "keys.h"
#include "rom_train.h"
#include "util.h"

/* The host configuration, measured over 200 typical scenes at 48 x 32
 * (docs/rom.md "A host-mesh trainer"): 16 modes, 32 when the 16-mode model
 * is weak (*modes_max), the error test space, 5 chord iterations; the
 * other options as ct_rom_default_opts. */
void ct_rom_host_opts(const cm_model_params *prm, double R, ct_rom_opts *o,
                      int *modes_max);

/* What the user set of the options ct_rom_train_scene may change. */
#define CT_GIVEN_TEST 1u  /* the test vectors' count (--test)          */
#define CT_GIVEN_SPACE 2u /* the test space (--test-space)              */

/* Train b for scene prm with the stroke of rk and options o.  When the
 * model is weak (fewer than CT_ROM_VERIFIED of its calibration ticks
 * within 1 %): once more with modes_max modes (and 2 modes_max test
 * vectors unless given has CT_GIVEN_TEST); then, still weak with the
 * residual test space and CT_GIVEN_SPACE not given, once more with the
 * error test space, keeping the model that verifies more ticks (o says
 * which).  0, or CT_EXIT_FAIL after one error line naming the step that
 * failed.  rep->seconds is the total. */
int ct_rom_train_scene(const ct_io *io, const cm_model_params *prm,
                       const ct_run_keys *rk, ct_rom_opts *o, int modes_max,
                       unsigned given, cm_rom_basis *b, ct_rom_report *rep);

/* 1 when fewer than CT_ROM_VERIFIED of the calibration ticks were within
 * 1 % of the trainer. */
int ct_rom_weak(const ct_rom_report *r);

/* What ct_rom_auto did. */
typedef struct {
    int from_cache;      /* 1: read from path; 0: trained now           */
    int cached;          /* 1: path holds the model after the call      */
    double seconds;      /* training time (0 from the cache)            */
    int calib_ok, calib_ticks; /* the trainer's report (0 from the cache) */
    char path[1024];     /* the cache file, "" when there is no cache   */
} ct_rom_auto_info;

/* The reduced model of scene k (prm filled from it): from the cache when
 * it holds one, else trained with ct_rom_host_opts and stored there.  The
 * cache directory is dir when not NULL, else $CRUSHER_ROM_CACHE, else
 * $XDG_CACHE_HOME/crusher, else $HOME/.cache/crusher (created when
 * missing); "" (an empty dir or no HOME) trains without a cache.  A cache
 * file that cannot be read or written is noted on io and trained over.
 * 0, or CT_EXIT_FAIL when the training failed (one error line). */
int ct_rom_auto(const ct_io *io, const ct_keyset *k,
                const cm_model_params *prm, const char *dir, cm_rom_basis *b,
                ct_rom_auto_info *info);

#endif /* CT_ROM_AUTO_H */
