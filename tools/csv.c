/* csv.c - header and numeric rows. */
#include "csv.h"

#include <math.h>

void ct_csv_header(FILE *f, const char *const *names, int n)
{
    for (int i = 0; i < n; i++)
        (void)fprintf(f, "%s%s", i ? "," : "", names[i]);
    (void)fputc('\n', f);
}

void ct_csv_row(FILE *f, const double *v, int n)
{
    for (int i = 0; i < n; i++) {
        if (i)
            (void)fputc(',', f);
        if (isfinite(v[i]))
            (void)fprintf(f, "%.10g", v[i]);
        else
            (void)fputs("nan", f);
    }
    (void)fputc('\n', f);
}
