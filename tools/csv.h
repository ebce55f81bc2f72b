/*
 * csv.h - comma-separated output (prefix ct_csv_): a header row, then
 * rows of numbers printed with %.10g ("nan" for a non-finite value).
 */
#ifndef CT_CSV_H
#define CT_CSV_H

#include <stdio.h>

void ct_csv_header(FILE *f, const char *const *names, int n);
void ct_csv_row(FILE *f, const double *v, int n);

#endif /* CT_CSV_H */
