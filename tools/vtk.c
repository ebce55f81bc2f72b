/* vtk.c - legacy ASCII VTK STRUCTURED_GRID writer. */
#include "vtk.h"

#include <math.h>
#include <string.h>

static void num(ct_vtk *v, double x)
{
    if (!isfinite(x)) {
        x = 0.0;
        v->nonfinite++;
    }
    (void)fprintf(v->f, "%.10g", x);
}

void ct_vtk_begin(ct_vtk *v, FILE *f, const char *title, int ni, int nj,
                  const double *x, const double *y)
{
    char line[256];
    size_t n = 0;
    memset(v, 0, sizeof *v);
    v->f = f;
    v->npts = ni * nj;
    (void)snprintf(line, sizeof line, "%s", title ? title : "crusher");
    for (n = 0; line[n]; n++)
        if (line[n] == '\n' || line[n] == '\r')
            line[n] = ' ';
    (void)fprintf(f, "# vtk DataFile Version 3.0\n%s\nASCII\n"
                     "DATASET STRUCTURED_GRID\nDIMENSIONS %d %d 1\n"
                     "POINTS %d double\n",
                  line, ni, nj, v->npts);
    for (int k = 0; k < v->npts; k++) {
        num(v, x[k]);
        (void)fputc(' ', f);
        num(v, y[k]);
        (void)fputs(" 0\n", f);
    }
}

static void data_header(ct_vtk *v)
{
    if (!v->data)
        (void)fprintf(v->f, "POINT_DATA %d\n", v->npts);
    v->data = 1;
}

void ct_vtk_scalars(ct_vtk *v, const char *name, const double *s)
{
    data_header(v);
    (void)fprintf(v->f, "SCALARS %s double 1\nLOOKUP_TABLE default\n", name);
    for (int k = 0; k < v->npts; k++) {
        num(v, s[k]);
        (void)fputc('\n', v->f);
    }
}

void ct_vtk_vectors(ct_vtk *v, const char *name, const double *vx,
                    const double *vy)
{
    data_header(v);
    (void)fprintf(v->f, "VECTORS %s double\n", name);
    for (int k = 0; k < v->npts; k++) {
        num(v, vx[k]);
        (void)fputc(' ', v->f);
        num(v, vy[k]);
        (void)fputs(" 0\n", v->f);
    }
}
