/*
 * vtk.h - legacy ASCII VTK writer for structured 2D grids (prefix ct_vtk_).
 *
 * Writes "# vtk DataFile Version 3.0", DATASET STRUCTURED_GRID with
 * DIMENSIONS ni nj 1 (z = 0), then POINT_DATA arrays.  Points and values
 * are in VTK order: index i + ni * j, i fastest.  Non-finite values are
 * written as 0 (legacy readers do not accept nan) and counted.  ParaView
 * opens the file with its legacy VTK reader (.vtk).
 */
#ifndef CT_VTK_H
#define CT_VTK_H

#include <stdio.h>

typedef struct {
    FILE *f;
    int npts;
    int nonfinite; /* values written as 0 */
    int data;      /* POINT_DATA header written */
} ct_vtk;

/* Header, points.  title: one line (newlines are replaced). */
void ct_vtk_begin(ct_vtk *v, FILE *f, const char *title, int ni, int nj,
                  const double *x, const double *y);
/* name: [A-Za-z0-9_]+ (no blanks). */
void ct_vtk_scalars(ct_vtk *v, const char *name, const double *s);
void ct_vtk_vectors(ct_vtk *v, const char *name, const double *vx,
                    const double *vy);

#endif /* CT_VTK_H */
