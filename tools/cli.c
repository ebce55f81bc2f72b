/* cli.c - crusher entry point: command table, option parsing, help. */
#include "cli.h"

#include <ctype.h>
#include <string.h>

typedef struct {
    const char *name;
    int (*run)(const ct_io *io, int argc, char **argv);
    void (*help)(FILE *f);
    const char *summary;
} ct_command;

static const ct_command k_commands[] = {
    {"profile1d", ct_cmd_profile1d, ct_help_profile1d,
     "1D flow profile in a parallel channel (paper section 2)"},
    {"figures", ct_cmd_figures, ct_help_figures,
     "write the paper's 1D figures 6, 7, 9, 10, 12, 13 as SVG"},
    {"steady", ct_cmd_steady, ct_help_steady,
     "one quasi-steady 2D channel solve (paper sections 3-4)"},
    {"refsteady", ct_cmd_refsteady, ct_help_refsteady,
     "the steady solve with the Taylor-Hood Q2/Q1 reference discretisation"},
    {"refrun", ct_cmd_refrun, ct_help_refrun,
     "the time-dependent scene with the Taylor-Hood flow (slow reference)"},
    {"run", ct_cmd_run, ct_help_run,
     "the soft-sensor model over t in [0, t_end] (figures 17-22)"},
    {"sweep", ct_cmd_sweep, ct_help_sweep,
     "continuation on one stroke or crushing key at t = 50 (figs 23, 24)"},
    {"bench", ct_cmd_bench, ct_help_bench,
     "benchmarks: tick cost, 1D solvers, 2D error against cost"},
    {"stress", ct_cmd_stress, ct_help_stress,
     "random scenes over table 2's ranges: the step contract under stress"},
    {"soak", ct_cmd_soak, ct_help_soak,
     "a long run (10^6 ticks): drift of the stroke means, finite state"},
    {"faults", ct_cmd_faults, ct_help_faults,
     "fault injection in the sample stream: detection and recovery"},
    {"rom", ct_cmd_rom, ct_help_rom,
     "the reduced tick: train a model from full-order ticks, inspect one"},
};

#define N_COMMANDS ((int)(sizeof k_commands / sizeof k_commands[0]))

/* ---- option parsing ---------------------------------------------------- */
static int find_opt(const ct_opt *opts, int nopts, const char *w)
{
    for (int i = 0; i < nopts; i++)
        if (strcmp(opts[i].name, w) == 0)
            return i;
    return -1;
}

/* One option word at argv[*i]; advances *i past its argument. */
static int parse_option(const ct_io *io, const ct_opt *opts, int nopts,
                        int argc, char **argv, int *i, ct_args *a)
{
    const char *w = argv[*i];
    int k = find_opt(opts, nopts, w);
    int is_set = strcmp(w, "--set") == 0;
    if (!is_set && k < 0) {
        ct_errorf(io, "unknown option '%.80s' (see --help)", w);
        return CT_EXIT_USAGE;
    }
    if ((is_set || opts[k].arg) && *i + 1 >= argc) {
        ct_errorf(io, "option '%s' needs an argument", w);
        return CT_EXIT_USAGE;
    }
    if (is_set) {
        if (a->nsets >= CT_MAX_SETS) {
            ct_errorf(io, "too many --set options (at most %d)", CT_MAX_SETS);
            return CT_EXIT_USAGE;
        }
        a->sets[a->nsets++] = argv[++*i];
        return 0;
    }
    a->given[k] = 1;
    a->value[k] = opts[k].arg ? argv[++*i] : NULL;
    return 0;
}

static int add_positional(const ct_io *io, int max_pos, const char *w,
                          ct_args *a)
{
    if (a->npos >= max_pos || a->npos >= CT_MAX_POS) {
        ct_errorf(io, "unexpected argument '%.80s' (see --help)", w);
        return CT_EXIT_USAGE;
    }
    a->pos[a->npos++] = w;
    return 0;
}

/* "-1", "-.5,2": a negative number is a positional word, not an option. */
static int looks_numeric(const char *w)
{
    return w[0] == '-' && (isdigit((unsigned char)w[1]) || w[1] == '.');
}

int ct_args_parse(const ct_io *io, const ct_opt *opts, int nopts,
                  int max_pos, int argc, char **argv, ct_args *a)
{
    memset(a, 0, sizeof *a);
    if (nopts > CT_MAX_OPTS)
        return CT_EXIT_USAGE;
    for (int i = 0; i < argc; i++) {
        const char *w = argv[i];
        int rc = 0;
        if (strcmp(w, "--help") == 0 || strcmp(w, "-h") == 0)
            a->help = 1;
        else if (w[0] == '-' && w[1] != '\0' && !looks_numeric(w))
            rc = parse_option(io, opts, nopts, argc, argv, &i, a);
        else
            rc = add_positional(io, max_pos, w, a);
        if (rc != 0)
            return rc;
    }
    return 0;
}

int ct_args_apply(ct_params *ps, const ct_args *a, const char *scene)
{
    if (scene) {
        int rc = ct_params_load_ini(ps, scene);
        if (rc != 0)
            return rc;
    }
    for (int i = 0; i < a->nsets; i++) {
        int rc = ct_params_set_arg(ps, a->sets[i]);
        if (rc != 0)
            return rc;
    }
    return 0;
}

void ct_opts_help(const ct_opt *opts, int nopts, FILE *f)
{
    (void)fprintf(f, "Options:\n  %-18s %s\n", "--set key=value",
                  "set a key (repeatable; the last one wins)");
    for (int i = 0; i < nopts; i++) {
        char word[64];
        (void)snprintf(word, sizeof word, "%s%s%s", opts[i].name,
                       opts[i].arg ? " " : "",
                       opts[i].arg ? opts[i].arg : "");
        (void)fprintf(f, "  %-18s %s\n", word, opts[i].help);
    }
    (void)fprintf(f, "  %-18s %s\n", "--help, -h", "this help");
}

/* ---- top level ---------------------------------------------------------- */
static void top_help(FILE *f)
{
    (void)fputs("crusher - cone-crusher soft sensor, host tools\n"
                "(model: Bain, Billingham, Houston & Lowndes 2015)\n\n"
                "usage: crusher COMMAND [options]\n\nCommands:\n",
                f);
    for (int i = 0; i < N_COMMANDS; i++)
        (void)fprintf(f, "  %-10s %s\n", k_commands[i].name,
                      k_commands[i].summary);
    (void)fputs("\nExit status: 0 ok, 1 solver or I/O failure, 2 bad "
                "command line, key or value.\n",
                f);
    for (int i = 0; i < N_COMMANDS; i++) {
        (void)fprintf(f, "\n==== crusher %s ====\n", k_commands[i].name);
        k_commands[i].help(f);
    }
}

int ct_main_io(int argc, char **argv, FILE *out, FILE *err)
{
    ct_io io = {out, err, NULL};
    const char *cmd = argc > 1 ? argv[1] : NULL;
    if (!cmd) {
        ct_errorf(&io, "no command given (try 'crusher --help')");
        return CT_EXIT_USAGE;
    }
    if (strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0 ||
        strcmp(cmd, "help") == 0) {
        top_help(out);
        return CT_EXIT_OK;
    }
    for (int i = 0; i < N_COMMANDS; i++) {
        if (strcmp(cmd, k_commands[i].name) == 0) {
            io.cmd = k_commands[i].name;
            return k_commands[i].run(&io, argc - 2, argv + 2);
        }
    }
    ct_errorf(&io, "unknown command '%.80s' (try 'crusher --help')", cmd);
    return CT_EXIT_USAGE;
}

int ct_main(int argc, char **argv)
{
    int rc = ct_main_io(argc, argv, stdout, stderr);
    if (fflush(stdout) != 0 && rc == CT_EXIT_OK)
        rc = CT_EXIT_FAIL;
    return rc;
}
