/*
 * rom_io.c - the reduced model's byte image (docs/rom.md "File").
 *
 * Layout, every word little-endian (the byte order of every target this
 * library builds for; a big-endian reader fails the magic):
 *   u32 magic, version, real_size, iters, nx, ny, nb, nz, r, nt, ns, nj,
 *       fine_nx, fine_ny, fine_order, nk
 *   real wq[4], scene[CM_ROM_SCENE_N], ph_lo, ph_hi, lam_lo, lam_hi,
 *        in_lo[CM_ROM_INPUT_N], in_hi[CM_ROM_INPUT_N], res_tol,
 *        kscale[CM_ROM_NKF]                      (real_size bytes each)
 *   real zbar[nz], V[nz][r], P[nz][nt] (row by row), we[ns],
 *        per tabulated state: aj[r], phj, Jt[nt][r], psi[nz],
 *        per correction tick: kx[CM_ROM_NKF], ky[CM_ROM_NCORR]
 *   u32 se[ns]
 *   u32 FNV-1a of every byte before it
 * A reader checks the size from the header before it reads any array, so
 * a truncated or forged header cannot make it read out of bounds.
 */
#include <stddef.h>
#include <string.h>

#include "crusher.h"

#define HDR_WORDS 16
#define HDR_REALS (9 + CM_ROM_SCENE_N + 2 * CM_ROM_INPUT_N + CM_ROM_NKF)

typedef struct {
    unsigned char *p;
    long n, cap;
} wbuf;

typedef struct {
    const unsigned char *p;
    long n, len;
} rbuf;

static unsigned fnv(const unsigned char *p, long n)
{
    unsigned h = 2166136261u;
    for (long k = 0; k < n; k++) {
        h = (h ^ p[k]) * 16777619u;
    }
    return h;
}

static void put(wbuf *w, const void *v, long n)
{
    if (w->p != NULL && w->n + n <= w->cap) {
        memcpy(w->p + w->n, v, (size_t)n);
    }
    w->n += n;
}

static void put_u32(wbuf *w, unsigned v)
{
    unsigned char b[4] = {(unsigned char)(v & 0xffu),
                          (unsigned char)((v >> 8) & 0xffu),
                          (unsigned char)((v >> 16) & 0xffu),
                          (unsigned char)((v >> 24) & 0xffu)};
    put(w, b, 4);
}

static void put_real(wbuf *w, real_t v) { put(w, &v, (long)sizeof v); }

static int get(rbuf *r, void *v, long n)
{
    if (r->len - r->n < n) {
        return -1;
    }
    memcpy(v, r->p + r->n, (size_t)n);
    r->n += n;
    return 0;
}

static int get_u32(rbuf *r, unsigned *v)
{
    unsigned char b[4];
    if (get(r, b, 4) != 0) {
        return -1;
    }
    *v = (unsigned)b[0] | ((unsigned)b[1] << 8) | ((unsigned)b[2] << 16) |
         ((unsigned)b[3] << 24);
    return 0;
}

static int get_real(rbuf *r, real_t *v) { return get(r, v, (long)sizeof *v); }

static long image_size(const cm_rom_basis *b)
{
    const long rs = (long)sizeof(real_t), nz = b->nz, r = b->r, nt = b->nt;
    const long ns = b->ns, nj = b->nj, nk = b->nk;
    return 4L * HDR_WORDS +
           rs * ((long)HDR_REALS + nz + nz * (r + nt) + ns +
                 nj * (r * (1 + nt) + 1) + nj * nz +
                 nk * (CM_ROM_NKF + CM_ROM_NCORR)) +
           4L * ns + 4L;
}

static void put_header(wbuf *w, const cm_rom_basis *b)
{
    const unsigned hdr[HDR_WORDS] = {
        b->magic, b->version, b->real_size, b->iters,
        (unsigned)b->nx, (unsigned)b->ny, (unsigned)b->nb,
        (unsigned)b->nz, (unsigned)b->r, (unsigned)b->nt, (unsigned)b->ns,
        (unsigned)b->nj, (unsigned)b->fine_nx, (unsigned)b->fine_ny,
        (unsigned)b->fine_order, (unsigned)b->nk};
    for (int k = 0; k < HDR_WORDS; k++) {
        put_u32(w, hdr[k]);
    }
    for (int k = 0; k < 4; k++) {
        put_real(w, b->wq[k]);
    }
    for (int k = 0; k < CM_ROM_SCENE_N; k++) {
        put_real(w, b->scene[k]);
    }
    put_real(w, b->ph_lo);
    put_real(w, b->ph_hi);
    put_real(w, b->lam_lo);
    put_real(w, b->lam_hi);
    for (int k = 0; k < CM_ROM_INPUT_N; k++) {
        put_real(w, b->in_lo[k]);
    }
    for (int k = 0; k < CM_ROM_INPUT_N; k++) {
        put_real(w, b->in_hi[k]);
    }
    put_real(w, b->res_tol);
    for (int k = 0; k < CM_ROM_NKF; k++) {
        put_real(w, b->kscale[k]);
    }
}

static void put_table(wbuf *w, const cm_rom_basis *b)
{
    for (int j = 0; j < b->nj; j++) {
        for (int k = 0; k < b->r; k++) {
            put_real(w, b->aj[j][k]);
        }
        put_real(w, b->phj[j]);
        for (int i = 0; i < b->nt; i++) {
            for (int k = 0; k < b->r; k++) {
                put_real(w, b->Jt[j][i * CM_ROM_MAX_MODES + k]);
            }
        }
        for (int i = 0; i < b->nz; i++) {
            put_real(w, b->psi[j][i]);
        }
    }
    for (int t = 0; t < b->nk; t++) {
        for (int k = 0; k < CM_ROM_NKF; k++) {
            put_real(w, b->kx[t][k]);
        }
        for (int k = 0; k < CM_ROM_NCORR; k++) {
            put_real(w, b->ky[t][k]);
        }
    }
}

long cm_rom_to_bytes(const cm_rom_basis *b, unsigned char *buf, long cap)
{
    if (b == NULL || cm_rom_check(b) != CM_OK) {
        return CM_ERR_ARG;
    }
    const long need = image_size(b);
    if (buf == NULL) {
        return need;
    }
    if (cap < need) {
        return CM_ERR_CAPACITY;
    }
    wbuf w = {buf, 0, cap};
    put_header(&w, b);
    for (int i = 0; i < b->nz; i++) {
        put_real(&w, b->zbar[i]);
    }
    for (int i = 0; i < b->nz; i++) {
        for (int k = 0; k < b->r; k++) {
            put_real(&w, b->V[i][k]);
        }
    }
    for (int i = 0; i < b->nz; i++) {
        for (int k = 0; k < b->nt; k++) {
            put_real(&w, b->P[i][k]);
        }
    }
    for (int s = 0; s < b->ns; s++) {
        put_real(&w, b->we[s]);
    }
    put_table(&w, b);
    for (int s = 0; s < b->ns; s++) {
        put_u32(&w, (unsigned)b->se[s]);
    }
    put_u32(&w, fnv(buf, w.n));
    return w.n;
}

/* The header words into b; CM_OK or CM_ERR_ROM_* (checked in the order
 * a user can act on: not ours, another version, another build). */
static int read_header(rbuf *r, cm_rom_basis *b)
{
    unsigned h[HDR_WORDS];
    for (int k = 0; k < HDR_WORDS; k++) {
        if (get_u32(r, &h[k]) != 0) {
            return CM_ERR_ROM_FORMAT;
        }
    }
    if (h[0] != CM_ROM_MAGIC) {
        return CM_ERR_ROM_FORMAT;
    }
    if (h[1] != CM_ROM_VERSION) {
        return CM_ERR_ROM_VERSION;
    }
    if (h[2] != (unsigned)sizeof(real_t) || h[4] > CM_MAX_NX ||
        h[5] > CM_MAX_NY || h[7] > CM_ROM_MAX_Z || h[8] > CM_ROM_MAX_MODES ||
        h[9] > CM_ROM_MAX_TEST || h[10] > CM_ROM_MAX_SAMPLE ||
        h[11] > CM_ROM_MAX_JAC) {
        return CM_ERR_ROM_CONFIG;
    }
    b->magic = h[0];
    b->version = h[1];
    b->real_size = h[2];
    b->iters = h[3];
    b->nx = (int)h[4];
    b->ny = (int)h[5];
    b->nb = (int)h[6];
    b->nz = (int)h[7];
    b->r = (int)h[8];
    b->nt = (int)h[9];
    b->ns = (int)h[10];
    b->nj = (int)h[11];
    b->fine_nx = h[12] <= (unsigned)CM_ROM_MAX_FINE ? (int)h[12] : -1;
    b->fine_ny = h[13] <= (unsigned)CM_ROM_MAX_FINE ? (int)h[13] : -1;
    b->fine_order = h[14] <= 1u ? (int)h[14] : -1;
    if (h[15] > CM_ROM_MAX_KNN) {
        return CM_ERR_ROM_CONFIG;
    }
    b->nk = (int)h[15];
    return CM_OK;
}

static int get_table(rbuf *r, cm_rom_basis *b)
{
    int bad = 0;
    for (int j = 0; j < b->nj; j++) {
        memset(b->Jt[j], 0, sizeof b->Jt[j]); /* the stride's padding */
        for (int k = 0; k < b->r; k++) {
            bad |= get_real(r, &b->aj[j][k]);
        }
        bad |= get_real(r, &b->phj[j]);
        for (int i = 0; i < b->nt; i++) {
            for (int k = 0; k < b->r; k++) {
                bad |= get_real(r, &b->Jt[j][i * CM_ROM_MAX_MODES + k]);
            }
        }
        for (int i = 0; i < b->nz; i++) {
            bad |= get_real(r, &b->psi[j][i]);
        }
    }
    for (int t = 0; t < b->nk; t++) {
        for (int k = 0; k < CM_ROM_NKF; k++) {
            bad |= get_real(r, &b->kx[t][k]);
        }
        for (int k = 0; k < CM_ROM_NCORR; k++) {
            bad |= get_real(r, &b->ky[t][k]);
        }
    }
    return bad;
}

static int read_arrays(rbuf *r, cm_rom_basis *b)
{
    int bad = 0;
    for (int k = 0; k < 4; k++) {
        bad |= get_real(r, &b->wq[k]);
    }
    for (int k = 0; k < CM_ROM_SCENE_N; k++) {
        bad |= get_real(r, &b->scene[k]);
    }
    bad |= get_real(r, &b->ph_lo);
    bad |= get_real(r, &b->ph_hi);
    bad |= get_real(r, &b->lam_lo);
    bad |= get_real(r, &b->lam_hi);
    for (int k = 0; k < CM_ROM_INPUT_N; k++) {
        bad |= get_real(r, &b->in_lo[k]);
    }
    for (int k = 0; k < CM_ROM_INPUT_N; k++) {
        bad |= get_real(r, &b->in_hi[k]);
    }
    bad |= get_real(r, &b->res_tol);
    for (int k = 0; k < CM_ROM_NKF; k++) {
        bad |= get_real(r, &b->kscale[k]);
    }
    for (int i = 0; i < b->nz; i++) {
        bad |= get_real(r, &b->zbar[i]);
    }
    for (int i = 0; i < b->nz; i++) {
        for (int k = 0; k < b->r; k++) {
            bad |= get_real(r, &b->V[i][k]);
        }
    }
    for (int i = 0; i < b->nz; i++) {
        for (int k = 0; k < b->nt; k++) {
            bad |= get_real(r, &b->P[i][k]);
        }
    }
    for (int s = 0; s < b->ns; s++) {
        bad |= get_real(r, &b->we[s]);
    }
    bad |= get_table(r, b);
    for (int s = 0; s < b->ns; s++) {
        unsigned v = 0;
        bad |= get_u32(r, &v);
        b->se[s] = v <= (unsigned)CM_FLOW_MAX_ELEM ? (int)v : -1;
    }
    return bad ? CM_ERR_ROM_FORMAT : CM_OK;
}

int cm_rom_from_bytes(const unsigned char *buf, long len, cm_rom_basis *b)
{
    if (buf == NULL || b == NULL || len < 0) {
        return CM_ERR_ARG;
    }
    rbuf r = {buf, 0, len};
    int rc = read_header(&r, b);
    if (rc != CM_OK) {
        return rc;
    }
    if (len != image_size(b)) {
        return CM_ERR_ROM_FORMAT;
    }
    rc = read_arrays(&r, b);
    unsigned sum = 0;
    if (rc != CM_OK || get_u32(&r, &sum) != 0) {
        return CM_ERR_ROM_FORMAT;
    }
    if (sum != fnv(buf, len - 4)) {
        return CM_ERR_ROM_CHECKSUM;
    }
    return cm_rom_check(b);
}
