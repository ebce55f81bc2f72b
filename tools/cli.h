/*
 * cli.h - the crusher command-line program (prefix ct_).
 *
 *   crusher profile1d [--set key=value]... [--csv FILE] [--svg FILE] [--json]
 *   crusher figures DIR
 *   crusher steady [scene.ini] [--set key=value]... [--json] [--svg FILE]
 *                  [--vtk FILE]
 *   crusher run [scene.ini] [--set key=value]... [--trace FILE]
 *               [--csv FILE] [--svg DIR] [--json]
 *   crusher sweep KEY v1,v2,... [scene.ini] [--set key=value]...
 *                 [--switch T] [--json] [--svg FILE]
 *
 * ct_main is main(); ct_main_io is the same with explicit streams, so that
 * tests can capture the output.  Exit status: CT_EXIT_OK, CT_EXIT_FAIL
 * (solver or I/O failure) or CT_EXIT_USAGE (bad command line, key, value
 * or scene file: one error line on stderr, no output file written).
 */
#ifndef CT_CLI_H
#define CT_CLI_H

#include <stdio.h>

#include "params.h"
#include "util.h"

int ct_main(int argc, char **argv);
int ct_main_io(int argc, char **argv, FILE *out, FILE *err);

/* ---- option parsing shared by the commands -------------------------- */
typedef struct {
    const char *name; /* "--csv"                          */
    const char *arg;  /* "FILE", or NULL for a flag        */
    const char *help;
} ct_opt;

#define CT_MAX_OPTS 24
#define CT_MAX_SETS 128
#define CT_MAX_POS 4

typedef struct {
    int help;                      /* --help or -h seen            */
    int nsets;
    const char *sets[CT_MAX_SETS]; /* "key=value" of each --set     */
    int npos;
    const char *pos[CT_MAX_POS];   /* positional arguments          */
    int given[CT_MAX_OPTS];        /* per opts[] entry              */
    const char *value[CT_MAX_OPTS];
} ct_args;

/* Parse argv[0..argc-1] (the words after the command name).  --set and
 * --help are built in; max_pos positionals are allowed (a word starting
 * with '-' and a digit or '.', a negative number, is positional).  0 or
 * CT_EXIT_USAGE (one error line printed). */
int ct_args_parse(const ct_io *io, const ct_opt *opts, int nopts,
                  int max_pos, int argc, char **argv, ct_args *a);

/* Apply an optional scene file, then every --set in order (later wins). */
int ct_args_apply(ct_params *ps, const ct_args *a, const char *scene);

/* Print the options table of a command. */
void ct_opts_help(const ct_opt *opts, int nopts, FILE *f);

/* ---- commands ---------------------------------------------------------- */
int ct_cmd_profile1d(const ct_io *io, int argc, char **argv);
void ct_help_profile1d(FILE *f);
int ct_cmd_figures(const ct_io *io, int argc, char **argv);
void ct_help_figures(FILE *f);
int ct_cmd_steady(const ct_io *io, int argc, char **argv);
void ct_help_steady(FILE *f);
int ct_cmd_refsteady(const ct_io *io, int argc, char **argv);
void ct_help_refsteady(FILE *f);
int ct_cmd_refrun(const ct_io *io, int argc, char **argv);
void ct_help_refrun(FILE *f);
int ct_cmd_run(const ct_io *io, int argc, char **argv);
void ct_help_run(FILE *f);
int ct_cmd_sweep(const ct_io *io, int argc, char **argv);
void ct_help_sweep(FILE *f);
int ct_cmd_bench(const ct_io *io, int argc, char **argv);
void ct_help_bench(FILE *f);
int ct_cmd_stress(const ct_io *io, int argc, char **argv);
void ct_help_stress(FILE *f);
int ct_cmd_soak(const ct_io *io, int argc, char **argv);
void ct_help_soak(FILE *f);
int ct_cmd_faults(const ct_io *io, int argc, char **argv);
void ct_help_faults(FILE *f);
int ct_cmd_rom(const ct_io *io, int argc, char **argv);
void ct_help_rom(FILE *f);

#endif /* CT_CLI_H */
