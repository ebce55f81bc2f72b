/* params.c - key registry: defaults, checked assignment, help listing. */
#include "params.h"

#include <math.h>
#include <string.h>

#include "crusher.h"
#include "ini.h"

#define DEG_PER_RAD (180.0 / 3.14159265358979323846)

void ct_params_init(ct_params *ps, const ct_io *io)
{
    memset(ps, 0, sizeof *ps);
    ps->io = io;
}

/* Flat index and key for a name, or -1. */
static int find_index(const ct_params *ps, const char *name, int *gi_out)
{
    for (int g = 0; g < ps->ngroups; g++) {
        const ct_key_group *grp = ps->group[g];
        for (int k = 0; k < grp->nkeys; k++) {
            if (strcmp(grp->keys[k].name, name) == 0) {
                *gi_out = g;
                return ps->first[g] + k;
            }
        }
    }
    return -1;
}

const ct_key *ct_params_find(const ct_params *ps, const char *name)
{
    int g = 0;
    int i = find_index(ps, name, &g);
    return i < 0 ? NULL : &ps->group[g]->keys[i - ps->first[g]];
}

int ct_params_origin(const ct_params *ps, const char *name)
{
    int g = 0;
    int i = find_index(ps, name, &g);
    return i < 0 ? -1 : (int)ps->origin[i];
}

const char *ct_key_choice_name(const ct_key *k, int i)
{
    for (int c = 0; k->choices && k->choices[c]; c++)
        if (c == i)
            return k->choices[c];
    return "?";
}

/* Store v (already checked) into the bound struct. */
static void store(void *base, const ct_key *k, double v)
{
    char *p = (char *)base + k->offset;
    if (k->kind == CT_KEY_LIST) {
        memset(p, 0, sizeof(ct_list)); /* the default: empty */
    } else if (k->kind == CT_KEY_REAL) {
        memcpy(p, &v, sizeof v);
    } else {
        int iv = (int)v;
        memcpy(p, &iv, sizeof iv);
    }
}

static int name_bound(const ct_params *ps, const ct_key_group *g)
{
    for (int k = 0; k < g->nkeys; k++)
        if (ct_params_find(ps, g->keys[k].name))
            return 1;
    return 0;
}

int ct_params_add(ct_params *ps, const ct_key_group *g, void *base)
{
    int gi = ps->ngroups;
    if (gi >= CT_MAX_GROUPS || ps->nkeys + g->nkeys > CT_MAX_KEYS ||
        name_bound(ps, g))
        return -1;
    ps->group[gi] = g;
    ps->base[gi] = base;
    ps->first[gi] = ps->nkeys;
    for (int k = 0; k < g->nkeys; k++) {
        ps->def[ps->nkeys + k] = g->keys[k].def;
        ps->origin[ps->nkeys + k] = CT_FROM_DEFAULT;
        store(base, &g->keys[k], g->keys[k].def);
    }
    ps->nkeys += g->nkeys;
    ps->ngroups++;
    return 0;
}

/* ---- range checks --------------------------------------------------- */
double ct_key_to_lib(const ct_key *k, double v)
{
    switch (k->conv) {
    case CT_CONV_DEG: return v / DEG_PER_RAD;
    case CT_CONV_TAN_DEG: return tan(v / DEG_PER_RAD);
    default: return v;
    }
}

/* A library bound back in key units (angles rounded to 1e-9 degree). */
static double lib_to_key(const ct_key *k, double v)
{
    switch (k->conv) {
    case CT_CONV_DEG: return round(v * DEG_PER_RAD * 1e9) / 1e9;
    case CT_CONV_TAN_DEG: return round(atan(v) * DEG_PER_RAD * 1e9) / 1e9;
    default: return v;
    }
}

static int lim_ok(ct_lim kind, double lim, double v, int upper)
{
    if (kind == CT_LIM_NONE)
        return 1;
    if (kind == CT_LIM_INCL)
        return upper ? v <= lim : v >= lim;
    return upper ? v < lim : v > lim;
}

int ct_key_in_range(const ct_key *k, double v)
{
    if (k->lib > 0) {
        double x = ct_key_to_lib(k, v);
        if (k->conv == CT_CONV_ZERO_OR && v == 0.0)
            return 1;
        /* beyond real_t (float builds) is out of range, and no cast */
        return fabs(x) <= (double)CM_REAL_MAX &&
               cm_param_in_range(k->lib, (real_t)x);
    }
    return lim_ok(k->lo_kind, k->lo, v, 0) && lim_ok(k->hi_kind, k->hi, v, 1);
}

static void describe_lib(const ct_key *k, char *buf, size_t size)
{
    const cm_param_info *p = cm_param_get(k->lib);
    double lo = p ? lib_to_key(k, (double)p->lo) : 0.0;
    double hi = p ? lib_to_key(k, (double)p->hi) : 0.0;
    (void)snprintf(buf, size, "%sin [%.6g, %.6g]",
                   k->conv == CT_CONV_ZERO_OR ? "0 or " : "", lo, hi);
}

/* "in (0, 90)", ">= 0", "< 90", "one of: slip, free", "any". */
void ct_key_describe_range(const ct_key *k, char *buf, size_t size)
{
    size_t len = 0;
    if (k->lib > 0) {
        describe_lib(k, buf, size);
    } else if (k->kind == CT_KEY_LIST) {
        (void)snprintf(buf, size, "up to %d numbers in [%.6g, %.6g]",
                       CT_LIST_MAX, k->lo, k->hi);
    } else if (k->kind == CT_KEY_CHOICE) {
        len = (size_t)snprintf(buf, size, "one of:");
        for (int c = 0; k->choices[c] && len < size; c++)
            len += (size_t)snprintf(buf + len, size - len, "%s %s",
                                    c ? "," : "", k->choices[c]);
    } else if (k->lo_kind != CT_LIM_NONE && k->hi_kind != CT_LIM_NONE) {
        (void)snprintf(buf, size, "in %c%.10g, %.10g%c",
                       k->lo_kind == CT_LIM_INCL ? '[' : '(', k->lo, k->hi,
                       k->hi_kind == CT_LIM_INCL ? ']' : ')');
    } else if (k->lo_kind != CT_LIM_NONE) {
        (void)snprintf(buf, size, "%s %.10g",
                       k->lo_kind == CT_LIM_INCL ? ">=" : ">", k->lo);
    } else if (k->hi_kind != CT_LIM_NONE) {
        (void)snprintf(buf, size, "%s %.10g",
                       k->hi_kind == CT_LIM_INCL ? "<=" : "<", k->hi);
    } else {
        (void)snprintf(buf, size, "any %s",
                       k->kind == CT_KEY_INT ? "integer" : "number");
    }
}

double ct_params_value(const ct_params *ps, const char *name)
{
    int g = 0;
    int i = find_index(ps, name, &g);
    const ct_key *k = NULL;
    const char *p = NULL;
    if (i < 0)
        return 0.0;
    k = &ps->group[g]->keys[i - ps->first[g]];
    p = (const char *)ps->base[g] + k->offset;
    if (k->kind == CT_KEY_REAL) {
        double v = 0.0;
        memcpy(&v, p, sizeof v);
        return v;
    }
    if (k->kind == CT_KEY_LIST) {
        ct_list l;
        memcpy(&l, p, sizeof l);
        return (double)l.n;
    }
    int iv = 0;
    memcpy(&iv, p, sizeof iv);
    return (double)iv;
}

int ct_params_set_default(ct_params *ps, const char *name, double v)
{
    int g = 0;
    int i = find_index(ps, name, &g);
    const ct_key *k = NULL;
    if (i < 0)
        return -1;
    k = &ps->group[g]->keys[i - ps->first[g]];
    if (!ct_key_in_range(k, v))
        return -1;
    ps->def[i] = v;
    store(ps->base[g], k, v);
    return 0;
}

/* ---- assignment ------------------------------------------------------- */
static void error_at(const ct_params *ps, const char *where, const char *key,
                     const char *value, const char *why)
{
    if (value)
        ct_errorf(ps->io, "%s%sbad value for '%s': '%.80s' (%s)",
                  where ? where : "", where ? ": " : "", key, value, why);
    else
        ct_errorf(ps->io, "%s%sunknown key '%.80s' (%s)", where ? where : "",
                  where ? ": " : "", key, why);
}

int ct_params_reject(const ct_params *ps, const char *key, const char *value,
                     const char *why)
{
    error_at(ps, NULL, key, value, why);
    return CT_EXIT_USAGE;
}

static int parse_choice(const ct_key *k, const char *s, double *v)
{
    for (int c = 0; k->choices[c]; c++) {
        if (strcmp(k->choices[c], s) == 0) {
            *v = (double)c;
            return 0;
        }
    }
    return -1;
}

/* Text to number for key k; 0 or -1 (with *why set). */
static int parse_value(const ct_key *k, const char *s, double *v,
                       const char **why)
{
    int iv = 0;
    if (k->kind == CT_KEY_CHOICE)
        return parse_choice(k, s, v);
    if (k->kind == CT_KEY_INT) {
        *why = "not a decimal integer";
        if (ct_parse_int(s, &iv) != 0)
            return -1;
        *v = (double)iv;
        return 0;
    }
    *why = "not a finite decimal number";
    return ct_parse_real(s, v);
}

static int check_origin(const ct_params *ps, int i, int origin,
                        const char *where, const char *key)
{
    if (origin == CT_FROM_FILE && ps->origin[i] == CT_FROM_FILE) {
        ct_errorf(ps->io, "%s%sduplicate key '%s'", where ? where : "",
                  where ? ": " : "", key);
        return CT_EXIT_USAGE;
    }
    return 0;
}

/* "0.01, 0.02 0.04" into l: 0, or -1 with *why set. */
static int parse_list(const ct_key *k, const char *s, ct_list *l,
                      const char **why)
{
    char item[64];
    l->n = 0;
    while (*s) {
        size_t len = strcspn(s, ", \t");
        if (len == 0) {
            s++;
            continue;
        }
        *why = "too many numbers or one too long";
        if (l->n >= CT_LIST_MAX || len >= sizeof item)
            return -1;
        memcpy(item, s, len);
        item[len] = '\0';
        *why = "not a list of finite decimal numbers";
        if (ct_parse_real(item, &l->v[l->n]) != 0)
            return -1;
        *why = "a number outside the range";
        if (!(l->v[l->n] >= k->lo && l->v[l->n] <= k->hi))
            return -1;
        l->n++;
        s += len;
    }
    *why = "empty list";
    return l->n > 0 ? 0 : -1;
}

static int assign_list(ct_params *ps, int g, int i, const char *value,
                       const char *where, int origin)
{
    const ct_key *k = &ps->group[g]->keys[i - ps->first[g]];
    const char *why = NULL;
    char range[160], msg[240];
    ct_list l;
    if (parse_list(k, value, &l, &why) != 0) {
        ct_key_describe_range(k, range, sizeof range);
        (void)snprintf(msg, sizeof msg, "%s, must be %s", why, range);
        error_at(ps, where, k->name, value, msg);
        return CT_EXIT_USAGE;
    }
    if (check_origin(ps, i, origin, where, k->name) != 0)
        return CT_EXIT_USAGE;
    memcpy((char *)ps->base[g] + k->offset, &l, sizeof l);
    ps->origin[i] = (unsigned char)origin;
    return 0;
}

int ct_params_assign(ct_params *ps, const char *key, const char *value,
                     const char *where, int origin)
{
    char range[160];
    const char *why = NULL;
    double v = 0.0;
    int g = 0;
    int i = find_index(ps, key, &g);
    const ct_key *k = NULL;
    if (i < 0) {
        error_at(ps, where, key, NULL, "see --help for the keys");
        return CT_EXIT_USAGE;
    }
    k = &ps->group[g]->keys[i - ps->first[g]];
    if (k->kind == CT_KEY_LIST)
        return assign_list(ps, g, i, value, where, origin);
    ct_key_describe_range(k, range, sizeof range);
    if (parse_value(k, value, &v, &why) != 0) {
        char msg[200];
        (void)snprintf(msg, sizeof msg, "%s%s%s", why ? why : "",
                       why ? ", must be " : "must be ", range);
        error_at(ps, where, key, value, msg);
        return CT_EXIT_USAGE;
    }
    if (!ct_key_in_range(k, v)) {
        char msg[200];
        (void)snprintf(msg, sizeof msg, "must be %s", range);
        error_at(ps, where, key, value, msg);
        return CT_EXIT_USAGE;
    }
    if (check_origin(ps, i, origin, where, key) != 0)
        return CT_EXIT_USAGE;
    store(ps->base[g], k, v);
    ps->origin[i] = (unsigned char)origin;
    return 0;
}

int ct_params_set_arg(ct_params *ps, const char *kv)
{
    char key[96];
    const char *eq = strchr(kv, '=');
    size_t len = eq ? (size_t)(eq - kv) : 0;
    if (!eq || len == 0) {
        ct_errorf(ps->io, "--set expects key=value, got '%.80s'", kv);
        return CT_EXIT_USAGE;
    }
    if (len >= sizeof key) { /* longer than any key: cannot be one */
        ct_errorf(ps->io, "unknown key '%.60s...' (%zu characters; see "
                          "--help for the keys)", kv, len);
        return CT_EXIT_USAGE;
    }
    memcpy(key, kv, len);
    key[len] = '\0';
    return ct_params_assign(ps, key, eq + 1, NULL, CT_FROM_CMDLINE);
}

/* ---- scene files ------------------------------------------------------ */
static int ini_cb(void *ctx, const char *key, const char *value,
                  const char *where)
{
    return ct_params_assign((ct_params *)ctx, key, value, where,
                            CT_FROM_FILE);
}

int ct_params_load_ini(ct_params *ps, const char *path)
{
    return ct_ini_parse_file(ps->io, path, ini_cb, ps);
}

/* ---- help ------------------------------------------------------------- */
static void default_text(const ct_key *k, double def, char *buf, size_t size)
{
    if (k->kind == CT_KEY_CHOICE)
        (void)snprintf(buf, size, "%s", ct_key_choice_name(k, (int)def));
    else if (k->kind == CT_KEY_LIST)
        (void)snprintf(buf, size, "empty");
    else
        (void)snprintf(buf, size, "%.10g", def);
}

static void help_key(const ct_key *k, double def, FILE *f)
{
    char range[160];
    char dtext[64];
    ct_key_describe_range(k, range, sizeof range);
    default_text(k, def, dtext, sizeof dtext);
    (void)fprintf(f, "  %-15s %s\n  %-15s   %s %s, default %s\n", k->name,
                  k->help, "",
                  k->kind == CT_KEY_REAL    ? "real"
                  : k->kind == CT_KEY_INT   ? "integer"
                  : k->kind == CT_KEY_LIST  ? "list"
                                            : "choice",
                  range, dtext);
}

void ct_params_help(const ct_params *ps, FILE *f)
{
    for (int g = 0; g < ps->ngroups; g++) {
        const ct_key_group *grp = ps->group[g];
        (void)fprintf(f, "%s:\n", grp->title);
        for (int k = 0; k < grp->nkeys; k++)
            help_key(&grp->keys[k], ps->def[ps->first[g] + k], f);
    }
}

/* "name=value;" of key k (bound at base) into buf. */
static void key_text(const ct_key *k, const char *base, char *buf, size_t size)
{
    const char *p = base + k->offset;
    int n = snprintf(buf, size, "%s=", k->name);
    if (k->kind == CT_KEY_REAL) {
        double v = 0.0;
        memcpy(&v, p, sizeof v);
        (void)snprintf(buf + n, size - (size_t)n, "%.17g;", v);
    } else if (k->kind == CT_KEY_LIST) {
        ct_list l;
        memcpy(&l, p, sizeof l);
        for (int i = 0; i < l.n && i < CT_LIST_MAX; i++)
            n += snprintf(buf + n, size - (size_t)n, "%.17g,", l.v[i]);
        (void)snprintf(buf + n, size - (size_t)n, ";");
    } else {
        int iv = 0;
        memcpy(&iv, p, sizeof iv);
        (void)snprintf(buf + n, size - (size_t)n, "%d;", iv);
    }
}

static int skipped(const char *name, const char *const *skip)
{
    for (int i = 0; skip != NULL && skip[i] != NULL; i++)
        if (strcmp(skip[i], name) == 0)
            return 1;
    return 0;
}

uint64_t ct_params_hash(const ct_params *ps, const char *const *skip,
                        uint64_t h)
{
    char buf[64 + 24 * CT_LIST_MAX];
    for (int g = 0; g < ps->ngroups; g++) {
        const ct_key_group *grp = ps->group[g];
        for (int i = 0; i < grp->nkeys; i++) {
            if (skipped(grp->keys[i].name, skip))
                continue;
            key_text(&grp->keys[i], (const char *)ps->base[g], buf,
                     sizeof buf);
            h = ct_fnv1a(h, buf, strlen(buf));
        }
    }
    return h;
}
