/* oned_io.c - 1D solution output: rate, CSV, JSON. */
#include "oned_io.h"

#include "csv.h"
#include "json.h"

const char *ct_1d_status_name(int status)
{
    switch (status) {
    case CM_1D_FLOWING: return "flowing";
    case CM_1D_LOCKED: return "locked";
    case CM_1D_NO_ROOT: return "no_root";
    default: return "unknown";
    }
}

double ct_1d_umin(const cm_1d_result *r)
{
    double m = 0.0;
    for (int i = 0; i < r->n; i++)
        if ((double)r->u[i] < m)
            m = (double)r->u[i];
    return m;
}

/* Second-order finite difference of u at point i (uniform grid). */
static double fd_rate(const cm_1d_result *r, int i)
{
    int n = r->n;
    double h = (double)(r->y[1] - r->y[0]);
    const real_t *u = r->u;
    if (i == 0)
        return (-3.0 * (double)u[0] + 4.0 * (double)u[1] - (double)u[2]) /
               (2.0 * h);
    if (i == n - 1)
        return (3.0 * (double)u[n - 1] - 4.0 * (double)u[n - 2] +
                (double)u[n - 3]) /
               (2.0 * h);
    return ((double)u[i + 1] - (double)u[i - 1]) / (2.0 * h);
}

void ct_1d_rate(const cm_1d_params *prm, const cm_1d_result *r,
                double *rate)
{
    int exact = prm->rheo.eps == (real_t)0 && r->status == CM_1D_FLOWING;
    for (int i = 0; i < r->n; i++) {
        real_t g = (real_t)0;
        if (exact && cm_inverse_rate(&prm->rheo, r->tau[i], r->p[i],
                                     prm->lambda, &g) == CM_OK)
            rate[i] = (double)g;
        else
            rate[i] = r->n >= 3 ? fd_rate(r, i) : 0.0;
    }
}

void ct_1d_write_csv(FILE *f, const cm_1d_params *prm,
                     const cm_1d_result *r)
{
    static const char *const names[5] = {"y", "u", "tau", "p", "dudy"};
    static double rate[CM_1D_MAX_N];
    ct_1d_rate(prm, r, rate);
    ct_csv_header(f, names, 5);
    for (int i = 0; i < r->n; i++) {
        double row[5];
        row[0] = (double)r->y[i];
        row[1] = (double)r->u[i];
        row[2] = (double)r->tau[i];
        row[3] = (double)r->p[i];
        row[4] = rate[i];
        ct_csv_row(f, row, 5);
    }
}

void ct_1d_write_json(FILE *f, const cm_1d_result *r)
{
    ct_json j;
    ct_json_begin(&j, f);
    ct_json_num(&j, "y0", (double)r->y0);
    ct_json_num(&j, "y1", (double)r->y1);
    ct_json_num(&j, "y2", (double)r->y2);
    ct_json_num(&j, "uh", (double)r->uh);
    ct_json_num(&j, "umin", ct_1d_umin(r));
    ct_json_num(&j, "tau_h", (double)r->tau_h);
    ct_json_str(&j, "status", ct_1d_status_name(r->status));
    ct_json_end(&j);
}

void ct_1d_to_double(const real_t *src, int n, double *dst)
{
    for (int i = 0; i < n; i++)
        dst[i] = (double)src[i];
}
