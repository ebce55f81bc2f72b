/*
 * field_svg.h - SVG picture of a 2D flow state (prefix ct_field_).
 *
 * The mapped channel in x and y (equal scales when the figure allows),
 * with:
 *  - the speed |u| as colour (ct_colormap), each element split into
 *    sub-cells coloured by the finite element solution (bubbles
 *    included) at their centre, and a colour bar;
 *  - velocity arrows on a regular grid (x_c, y_r h(x_c)), length
 *    proportional to sqrt(|u|), so that slow regions stay visible (the
 *    largest |u| is stated in the legend line);
 *  - pressure contours by marching squares on the same sub-cells (p is
 *    bilinear per element, so the level crossings on sub-cell edges are
 *    exact in reference coordinates), at nice levels, labelled;
 *  - the walls y = 0 and y = h(x) as black lines, axes with ticks.
 */
#ifndef CT_FIELD_SVG_H
#define CT_FIELD_SVG_H

#include "crusher.h"
#include "util.h"

/* Write the picture of the current state of f to path.  title and
 * subtitle (may be NULL; '\n' separates subtitle lines) head the plot.
 * 0, or CT_EXIT_FAIL (error printed, no file left). */
int ct_field_svg_write(const ct_io *io, const char *path, const cm_flow *f,
                       const char *title, const char *subtitle);

#endif /* CT_FIELD_SVG_H */
