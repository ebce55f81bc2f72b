/*
 * fuzz_scene.c - libFuzzer harness: scene files and --set through the key
 * registry (tools/ini.c, tools/params.c, tools/keys.c), `make fuzz`.
 *
 * The first byte picks the entry point: even, the rest is a scene file
 * (ct_ini_parse_stream into the run command's registry); odd, every line
 * of the rest is one `--set` argument.  After an accepted input, the
 * cross-key checks and the translation into solver parameters run
 * (ct_keys_check_2d, ct_keys_fill_model, cm_flow_validate).
 *
 * Oracle besides the sanitizers: every key holds a finite value inside
 * its declared range, whatever was accepted or refused on the way.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ini.h"
#include "keys.h"
#include "params.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static ct_keyset g_keys;
static FILE *g_null;

static int assign_cb(void *ctx, const char *key, const char *value,
                     const char *where)
{
    return ct_params_assign((ct_params *)ctx, key, value, where,
                            CT_FROM_FILE);
}

static int lim_ok(ct_lim kind, double lim, double v, int upper)
{
    if (kind == CT_LIM_NONE)
        return 1;
    if (kind == CT_LIM_INCL)
        return upper ? v <= lim : v >= lim;
    return upper ? v < lim : v > lim;
}

static void fail(const char *what, const char *key, double v)
{
    (void)fprintf(stderr, "fuzz_scene: %s: key '%s' = %.17g\n", what, key, v);
    abort();
}

/* A list key: at most CT_LIST_MAX numbers, each finite and inside the
 * key's range. */
static void check_list(const ct_key *key, const ct_list *l)
{
    if (l->n < 0 || l->n > CT_LIST_MAX)
        fail("list length out of bounds", key->name, (double)l->n);
    for (int i = 0; i < l->n; i++) {
        if (!isfinite(l->v[i]))
            fail("non-finite list value", key->name, l->v[i]);
        if (!(lim_ok(key->lo_kind, key->lo, l->v[i], 0) &&
              lim_ok(key->hi_kind, key->hi, l->v[i], 1)))
            fail("list value outside its range", key->name, l->v[i]);
    }
}

/* Every bound key is finite and inside its range. */
static void check_keys(const ct_params *ps)
{
    for (int g = 0; g < ps->ngroups; g++) {
        const ct_key_group *grp = ps->group[g];
        for (int k = 0; k < grp->nkeys; k++) {
            const ct_key *key = &grp->keys[k];
            const char *p = (const char *)ps->base[g] + key->offset;
            double v = 0.0;
            int iv = 0;
            if (key->kind == CT_KEY_LIST) { /* each number in the range */
                check_list(key, (const ct_list *)(const void *)p);
                continue;
            }
            if (key->kind == CT_KEY_REAL) {
                memcpy(&v, p, sizeof v);
            } else {
                memcpy(&iv, p, sizeof iv);
                v = (double)iv;
            }
            if (!isfinite(v))
                fail("non-finite value", key->name, v);
            if (key->kind != CT_KEY_CHOICE &&
                !(lim_ok(key->lo_kind, key->lo, v, 0) &&
                  lim_ok(key->hi_kind, key->hi, v, 1)))
                fail("value outside its range", key->name, v);
        }
    }
}

/* Each line of text (NUL-terminated copy) as one --set argument. */
static int set_lines(ct_params *ps, char *text)
{
    char *save = NULL;
    for (char *t = strtok_r(text, "\n", &save); t != NULL;
         t = strtok_r(NULL, "\n", &save)) {
        int rc = ct_params_set_arg(ps, t);
        if (rc != 0)
            return rc;
    }
    return 0;
}

static int scene(ct_params *ps, const uint8_t *data, size_t size)
{
    int rc = 0;
    FILE *f = fmemopen((void *)(uintptr_t)data, size, "r");
    if (f == NULL)
        return -1;
    rc = ct_ini_parse_stream(ps->io, f, "fuzz.ini", assign_cb, ps);
    (void)fclose(f);
    return rc;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static ct_io io;
    cm_model_params prm;
    int rc = 0;
    if (size < 2)
        return 0;
    if (g_null == NULL)
        g_null = fopen("/dev/null", "w");
    io = (ct_io){g_null, g_null, "fuzz"};
    ct_keys_bind_2d(&g_keys, &io, 1);
    if (data[0] % 2 == 0) {
        rc = scene(&g_keys.ps, data + 1, size - 1);
    } else {
        char *text = malloc(size);
        if (text == NULL)
            return 0;
        memcpy(text, data + 1, size - 1);
        text[size - 1] = '\0';
        rc = set_lines(&g_keys.ps, text);
        free(text);
    }
    check_keys(&g_keys.ps);
    if (rc == 0 && ct_keys_check_2d(&g_keys) == 0) {
        ct_keys_fill_model(&g_keys, &prm);
        (void)cm_flow_validate(&prm.flow);
    }
    return 0;
}
