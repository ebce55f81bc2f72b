/*
 * stress.h - the scene-level stress benchmark (prefix ct_stress_):
 * `crusher stress --scene-seed K` runs one random scene and prints one
 * JSON line (stress_scene.c); `crusher stress --summary FILE` reads such
 * lines and prints the outcome tables and an SVG (stress_summary.c).
 * `make stress` fans the scenes out over processes (docs/reliability.md).
 */
#ifndef CT_STRESS_H
#define CT_STRESS_H

#include "util.h"

/* theta_deg, phi_s_deg, phi_w_deg, phi_2_deg, L, h_out, alpha_deg,
 * beta_deg, p_step, eps, I0, lambda_in, R, ph_low, ph_high */
#define CT_STRESS_NKEYS 15

typedef struct {
    long seed;
    int edges;                     /* 0 typical (even seed), 1 edges (odd) */
    double value[CT_STRESS_NKEYS]; /* the values of the --set words        */
} ct_stress_scene;

/* Draw the scene of a seed (deterministic). */
void ct_stress_draw(long seed, ct_stress_scene *sc);

/* Key i's name, and its position in [0, 1] within its typical range for
 * the values v[] of a scene (ph_high: (ph_high - ph_low) / 0.5). */
const char *ct_stress_key(int i);
double ct_stress_position(const double *v, int i);

/* At most this many extra `--set key=value` words after a scene's own. */
#define CT_STRESS_MAX_EXTRA 8

/* Run one scene for `strokes` strokes, with the nextra words extra[]
 * applied after the scene's own (they win); one JSON line on io->out,
 * whose "set" holds every word.  0. */
int ct_stress_scene_run(const ct_io *io, long seed, int strokes,
                        const char *const *extra, int nextra);

/* Tabulate a file of scene lines; markdown on io->out, the figure into
 * svg (NULL: none).  0, or CT_EXIT_USAGE / CT_EXIT_FAIL. */
int ct_stress_summary(const ct_io *io, const char *path, const char *svg);

#endif /* CT_STRESS_H */
