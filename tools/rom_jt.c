/* rom_jt.c - J^T of the flow residual in band form (rom_jt.h). */
#include "rom_jt.h"

#include <stdlib.h>
#include <string.h>

/* The unknowns in the order the elements first read them; returns the
 * half bandwidth (the largest spread of one element's positions). */
static int number(const cm_flow_mesh *m, int nz, int *pos)
{
    int g[CM__NE], next = 0, kb = 0;
    const int ne = CM__NN + m->nb;
    for (int i = 0; i < nz; i++)
        pos[i] = -1;
    for (int e = 0; e < m->nelem; e++) {
        cm__elem_dofs(m, e / m->ny, e % m->ny, g);
        int lo = nz, hi = 0;
        for (int l = 0; l < ne; l++) {
            if (pos[g[l]] < 0)
                pos[g[l]] = next++;
            lo = pos[g[l]] < lo ? pos[g[l]] : lo;
            hi = pos[g[l]] > hi ? pos[g[l]] : hi;
        }
        kb = hi - lo > kb ? hi - lo : kb;
    }
    return next == nz ? kb : -1;
}

static int alloc(ct_jt *t, const cm_flow *f, int nz)
{
    int held[CM__HELD_MAX];
    memset(t, 0, sizeof *t);
    t->nz = nz;
    t->pos = malloc(sizeof(int) * (size_t)nz);
    t->ipiv = malloc(sizeof(int) * (size_t)nz);
    t->x = malloc(sizeof(real_t) * (size_t)nz);
    t->held = calloc((size_t)nz, 1);
    if (!(t->pos && t->ipiv && t->x && t->held))
        return CM_ERR_CAPACITY;
    t->kl = number(&f->mesh, nz, t->pos);
    if (t->kl < 0)
        return CM_ERR_CAPACITY;
    t->ldab = CM_GB_LDAB(t->kl, t->kl);
    t->ab = malloc(sizeof(real_t) * (size_t)t->ldab * (size_t)nz);
    const int nh = cm__held_dofs(&f->mesh, held);
    for (int k = 0; k < nh; k++)
        t->held[held[k]] = 1;
    return t->ab ? CM_OK : CM_ERR_CAPACITY;
}

/* J^T(r, c) += v, r and c unknowns in z order. */
static void add(ct_jt *t, int r, int c, real_t v)
{
    CM_GB_AT(t->ab, t->ldab, t->kl, t->kl, t->pos[r], t->pos[c]) += v;
}

/* The element Jacobians (row g[l] of J is element e's equation unless a
 * strong condition holds it; then it is the identity's). */
static void assemble(ct_jt *t, cm_flow *f)
{
    static real_t Ke[CM__NE * CM__NE];
    cm__ctx c;
    int g[CM__NE], clamp = 0;
    real_t re[CM__NE];
    const cm_flow_mesh *m = &f->mesh;
    const int ne = CM__NN + m->nb;
    memset(t->ab, 0, sizeof(real_t) * (size_t)t->ldab * (size_t)t->nz);
    cm__ctx_make(f, &c);
    for (int e = 0; e < m->nelem; e++) {
        const int i = e / m->ny, j = e % m->ny;
        cm__elem_dofs(m, i, j, g);
        cm__elem_local(f, &c, f->st.q, f->st.qb, i, j, re, Ke, &clamp);
        for (int l = 0; l < ne; l++) {
            if (t->held[g[l]])
                continue;
            for (int k = 0; k < ne; k++)
                add(t, g[k], g[l], Ke[l * ne + k]);
        }
    }
    for (int d = 0; d < t->nz; d++)
        if (t->held[d])
            add(t, d, d, CM_R(1.0));
}

int ct_jt_factor(ct_jt *t, cm_flow *f, int nz)
{
    int rc = t->ab != NULL && t->nz == nz ? CM_OK : alloc(t, f, nz);
    if (rc != CM_OK)
        return rc;
    assemble(t, f);
    rc = cm_gbtrf(nz, t->kl, t->kl, t->ab, t->ldab, t->ipiv);
    return rc == 0 ? CM_OK : CM_ERR_SINGULAR;
}

void ct_jt_solve(const ct_jt *t, double *y)
{
    for (int i = 0; i < t->nz; i++)
        t->x[t->pos[i]] = (real_t)y[i];
    (void)cm_gbtrs(t->nz, t->kl, t->kl, t->ab, t->ldab, t->ipiv, t->x);
    for (int i = 0; i < t->nz; i++)
        y[i] = (double)t->x[t->pos[i]];
}

void ct_jt_free(ct_jt *t)
{
    free(t->pos);
    free(t->ipiv);
    free(t->x);
    free(t->held);
    free(t->ab);
    memset(t, 0, sizeof *t);
}
