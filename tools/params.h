/*
 * params.h - table-driven parameter keys for the crusher commands (ct_).
 *
 * A key has a name, a kind (real / int / choice), a default, a valid range
 * and a help line, and says where its value lives: a byte offset into the
 * struct of its group.  A command composes its key set from groups
 * (profile1d: physics + oned; later steady/run add their own groups on
 * top), binds each group to a struct instance, and then feeds values from
 * scene files (ini.h) and `--set key=value`.  Every value is checked when
 * it is assigned; an error prints one line naming the key and returns
 * CT_EXIT_USAGE.
 */
#ifndef CT_PARAMS_H
#define CT_PARAMS_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "util.h"

typedef enum { CT_KEY_REAL, CT_KEY_INT, CT_KEY_CHOICE, CT_KEY_LIST } ct_key_kind;

/* The value of a LIST key: up to CT_LIST_MAX numbers, each in the key's
 * own range (lo/hi), separated by commas or blanks; default empty. */
#define CT_LIST_MAX 17
typedef struct {
    int n;
    double v[CT_LIST_MAX];
} ct_list;
typedef enum { CT_LIM_NONE, CT_LIM_INCL, CT_LIM_EXCL } ct_lim;

/* A key backed by a library parameter takes its range from the library's
 * table (cm_param_get), in the library's units: the value is converted,
 * then checked by cm_param_in_range, so no range is written twice. */
typedef enum {
    CT_CONV_NONE,    /* same units                                   */
    CT_CONV_DEG,     /* key in degrees, library in radians           */
    CT_CONV_TAN_DEG, /* key an angle in degrees, library its tangent */
    CT_CONV_ZERO_OR  /* same units; 0 is also valid (eps: 1D law)    */
} ct_conv;

/* Where a value came from (later sources override earlier ones). */
enum { CT_FROM_DEFAULT = 0, CT_FROM_FILE = 1, CT_FROM_CMDLINE = 2 };

typedef struct {
    const char *name;
    ct_key_kind kind;
    double def;                 /* default (CHOICE: index into choices) */
    ct_lim lo_kind;
    double lo;
    ct_lim hi_kind;
    double hi;
    const char *const *choices; /* CHOICE: NULL-terminated names        */
    size_t offset;              /* REAL: double, INT/CHOICE: int, LIST:
                                   ct_list, here                        */
    const char *help;
    int lib;                    /* CM_PAR_* giving the range (lo/hi and
                                   their kinds unused), or 0            */
    ct_conv conv;               /* key units -> library units           */
} ct_key;

typedef struct {
    const char *title; /* heading in --help */
    const ct_key *keys;
    int nkeys;
} ct_key_group;

#define CT_MAX_GROUPS 8
#define CT_MAX_KEYS 128

typedef struct {
    const ct_io *io;
    int ngroups;
    const ct_key_group *group[CT_MAX_GROUPS];
    void *base[CT_MAX_GROUPS];
    int first[CT_MAX_GROUPS];           /* flat index of a group's key 0 */
    int nkeys;
    double def[CT_MAX_KEYS];            /* defaults, per command          */
    unsigned char origin[CT_MAX_KEYS];  /* CT_FROM_*                      */
} ct_params;

void ct_params_init(ct_params *ps, const ct_io *io);

/* Bind a group to the struct at base and store its defaults there.
 * Returns 0, or -1 (capacity exceeded or a key name already bound). */
int ct_params_add(ct_params *ps, const ct_key_group *g, void *base);

/* Replace the default of a key for this command (and store it).
 * Returns 0, or -1 for an unknown key or a default outside the range. */
int ct_params_set_default(ct_params *ps, const char *name, double v);

/* Assign key = value (text).  where is "file:line" or NULL.  Returns 0 or
 * CT_EXIT_USAGE after printing one error line. */
int ct_params_assign(ct_params *ps, const char *key, const char *value,
                     const char *where, int origin);

/* `--set key=value`: split at the first '=' and assign. */
int ct_params_set_arg(ct_params *ps, const char *kv);

/* Read a scene file (ini.h syntax) into the keys; 0 or CT_EXIT_USAGE. */
int ct_params_load_ini(ct_params *ps, const char *path);

/* CT_FROM_* of a key, or -1 if it is unknown. */
int ct_params_origin(const ct_params *ps, const char *name);

/* The key named name, or NULL. */
const ct_key *ct_params_find(const ct_params *ps, const char *name);

/* Name of choice index i of key k ("?" if out of range). */
const char *ct_key_choice_name(const ct_key *k, int i);

/* The key value v in the units of its library parameter (k->lib). */
double ct_key_to_lib(const ct_key *k, double v);

/* 1 if v is a valid value of key k (its own range or the library's). */
int ct_key_in_range(const ct_key *k, double v);

/* "in [0, 89.9]", "> 0", "0 or in [1e-12, 1000]", "one of: ...": the range
 * of key k in its own units, for messages and --help. */
void ct_key_describe_range(const ct_key *k, char *buf, size_t size);

/* The current value of a REAL or INT key, a LIST key's count (0 if
 * unknown). */
double ct_params_value(const ct_params *ps, const char *name);

/* List every key: name, kind and range, default, help. */
void ct_params_help(const ct_params *ps, FILE *f);

/* h advanced (ct_fnv1a) over "name=value;" of every key but those named
 * in skip (NULL-terminated), in registry order: the same for the same
 * values, whatever their source. */
uint64_t ct_params_hash(const ct_params *ps, const char *const *skip,
                        uint64_t h);

/* Print the one-line range error for key k and text value (for checks
 * across keys made by a command), and return CT_EXIT_USAGE. */
int ct_params_reject(const ct_params *ps, const char *key, const char *value,
                     const char *why);

#endif /* CT_PARAMS_H */
