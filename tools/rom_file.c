/* rom_file.c - reduced models on disk and as C source (host). */
#include "rom_file.h"

#include <stdio.h>
#include <stdlib.h>

#define ROM_FILE_MAX (64L << 20) /* larger than any model of this build */

int ct_rom_write(const ct_io *io, const char *path, const cm_rom_basis *b)
{
    const long n = cm_rom_to_bytes(b, NULL, 0);
    unsigned char *buf = n > 0 ? malloc((size_t)n) : NULL;
    int rc = buf != NULL && cm_rom_to_bytes(b, buf, n) == n ? 0 : CT_EXIT_FAIL;
    FILE *f = rc == 0 ? fopen(path, "wb") : NULL;
    if (f == NULL || fwrite(buf, 1, (size_t)n, f) != (size_t)n)
        rc = CT_EXIT_FAIL;
    if (f != NULL && fclose(f) != 0)
        rc = CT_EXIT_FAIL;
    free(buf);
    if (rc != 0)
        ct_errorf(io, "cannot write reduced model '%s'", path);
    return rc;
}

static long read_all(const char *path, unsigned char **out)
{
    FILE *f = fopen(path, "rb");
    unsigned char *buf = malloc((size_t)ROM_FILE_MAX + 1u);
    long n = -1;
    if (f != NULL && buf != NULL) {
        n = (long)fread(buf, 1, (size_t)ROM_FILE_MAX + 1u, f);
        if (ferror(f) || n > ROM_FILE_MAX)
            n = -1;
    }
    if (f != NULL)
        (void)fclose(f);
    if (n < 0) {
        free(buf);
        buf = NULL;
    }
    *out = buf;
    return n;
}

int ct_rom_load(const char *path, cm_rom_basis *b)
{
    unsigned char *buf = NULL;
    const long n = read_all(path, &buf);
    if (n < 0)
        return CT_ROM_UNREADABLE;
    const int rc = cm_rom_from_bytes(buf, n, b);
    free(buf);
    return rc;
}

int ct_rom_read(const ct_io *io, const char *path, cm_rom_basis *b)
{
    const int rc = ct_rom_load(path, b);
    if (rc == CT_ROM_UNREADABLE) {
        ct_errorf(io, "cannot read reduced model '%s'", path);
        return CT_EXIT_FAIL;
    }
    if (rc != CM_OK) {
        ct_errorf(io, "reduced model '%s' refused: %s", path,
                  cm_strerror(rc));
        return CT_EXIT_USAGE;
    }
    return 0;
}

static void c_reals(FILE *f, const real_t *v, int n)
{
    for (int i = 0; i < n; i++)
        (void)fprintf(f, "%s%sCM_R(%.17g)", i > 0 ? "," : "",
                      i % 4 == 0 ? "\n    " : " ", (double)v[i]);
}

/* Row i of a flattened table (stride CM_ROM_MAX_MODES, which differs
 * between the host and the firmware): designated entries, so that the
 * source compiles at any capacity that holds the model. */
static void c_row(FILE *f, const real_t *v, int i, int r)
{
    for (int k = 0; k < r; k++)
        (void)fprintf(f, "%s[%d * CM_ROM_MAX_MODES + %d] = CM_R(%.17g)",
                      k > 0 ? ", " : "", i, k, (double)v[k]);
}

/* n rows of m reals (row-major at v) as {..}, {..}; one zero row when n
 * is 0 (C11 has no empty initializer). */
static void c_table(FILE *f, const real_t *v, int n, int m)
{
    if (n == 0)
        (void)fputs("{CM_R(0)}", f);
    for (int t = 0; t < n; t++) {
        (void)fputs(t > 0 ? ",\n   {" : "\n   {", f);
        c_reals(f, v + (size_t)t * (size_t)m, m);
        (void)fputs("}", f);
    }
}

static void c_header(FILE *f, const cm_rom_basis *b)
{
    (void)fprintf(f,
                  "/* A reduced model written by `crusher rom build --c`\n"
                  " * (docs/rom.md): %d x %d mesh, %d modes, %d sampled "
                  "elements. */\n#include \"crusher.h\"\n\n"
                  "#if CM_ROM_MAX_MODES < %d || CM_ROM_MAX_SAMPLE < %d || "
                  "CM_ROM_MAX_Z < %d || CM_ROM_MAX_TEST < %d || "
                  "CM_ROM_MAX_JAC < %d\n#error \"capacity below this model\"\n"
                  "#endif\n\nconst cm_rom_basis cm_rom_trained = {\n"
                  "  %uu, %uu, (unsigned)sizeof(real_t), %uu, %d, %d, %d, %d, "
                  "%d, %d, %d, %d,\n  {",
                  b->nx, b->ny, b->r, b->ns, b->r, b->ns, b->nz, b->nt,
                  b->nj, b->magic, b->version, b->iters, b->nx, b->ny, b->nb,
                  b->nz, b->r, b->nt, b->ns, b->nj);
    c_reals(f, b->wq, 4);
    (void)fputs("},\n  {", f);
    c_reals(f, b->scene, CM_ROM_SCENE_N);
    (void)fprintf(f, "},\n  CM_R(%.17g), CM_R(%.17g), CM_R(%.17g), "
                     "CM_R(%.17g),\n  {",
                  (double)b->ph_lo, (double)b->ph_hi, (double)b->lam_lo,
                  (double)b->lam_hi);
    c_reals(f, b->in_lo, CM_ROM_INPUT_N);
    (void)fputs("},\n  {", f);
    c_reals(f, b->in_hi, CM_ROM_INPUT_N);
    (void)fprintf(f, "},\n  CM_R(%.17g),\n  %d, %d, %d, %d,\n  {",
                  (double)b->res_tol, b->fine_nx, b->fine_ny, b->fine_order,
                  b->nk);
    c_reals(f, b->kscale, CM_ROM_NKF);
    (void)fputs("},\n  {", f);
    c_table(f, &b->kx[0][0], b->nk, CM_ROM_NKF);
    (void)fputs("},\n  {", f);
    c_table(f, &b->ky[0][0], b->nk, CM_ROM_NCORR);
    (void)fputs("},\n  {", f);
}

int ct_rom_write_c(const ct_io *io, const char *path, const cm_rom_basis *b)
{
    FILE *f = fopen(path, "w");
    if (f == NULL) {
        ct_errorf(io, "cannot write '%s'", path);
        return CT_EXIT_FAIL;
    }
    c_header(f, b);
    c_reals(f, b->zbar, b->nz);
    (void)fputs("},\n  {", f);
    for (int i = 0; i < b->nz; i++) {
        (void)fputs(i > 0 ? ",\n   {" : "\n   {", f);
        c_reals(f, b->V[i], b->r);
        (void)fputs("}", f);
    }
    (void)fputs("},\n  {", f);
    for (int i = 0; i < b->nz; i++) {
        (void)fputs(i > 0 ? ",\n   {" : "\n   {", f);
        c_reals(f, b->P[i], b->nt);
        (void)fputs("}", f);
    }
    (void)fputs("},\n  {", f);
    for (int j = 0; j < b->nj; j++) {
        (void)fputs(j > 0 ? ",\n   {" : "\n   {", f);
        c_reals(f, b->aj[j], b->r);
        (void)fputs("}", f);
    }
    (void)fputs("},\n  {", f);
    c_reals(f, b->phj, b->nj);
    (void)fputs("},\n  {", f);
    for (int j = 0; j < b->nj; j++) {
        (void)fputs(j > 0 ? ",\n   {" : "\n   {", f);
        for (int i = 0; i < b->nt; i++) {
            (void)fputs(i > 0 ? ",\n    " : "", f);
            c_row(f, b->Jt[j] + (size_t)i * CM_ROM_MAX_MODES, i, b->r);
        }
        (void)fputs("}", f);
    }
    (void)fputs("},\n  {", f);
    for (int j = 0; j < b->nj; j++) {
        (void)fputs(j > 0 ? ",\n   {" : "\n   {", f);
        c_reals(f, b->psi[j], b->nz);
        (void)fputs("}", f);
    }
    (void)fputs("},\n  {", f);
    for (int s = 0; s < b->ns; s++)
        (void)fprintf(f, "%s%d", s > 0 ? ", " : "", b->se[s]);
    (void)fputs("},\n  {", f);
    c_reals(f, b->we, b->ns);
    (void)fputs("}\n};\n", f);
    if (fclose(f) != 0) {
        ct_errorf(io, "cannot write '%s'", path);
        return CT_EXIT_FAIL;
    }
    return 0;
}
