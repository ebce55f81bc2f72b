/* test_svg.c - the SVG plotting module: ticks, transforms, escaping, and
 * well-formed, finite output for awkward data. */
#include "test_util.h"

#include <string.h>

#include "svg.h"

#define DOC_MAX (1 << 20)
static char g_doc[DOC_MAX];

/* Read back everything written to f. */
static const char *read_back(FILE *f)
{
    size_t n = 0;
    rewind(f);
    n = fread(g_doc, 1, DOC_MAX - 1, f);
    g_doc[n] = '\0';
    (void)fclose(f);
    return g_doc;
}

static const char *draw_plot(const ct_plot *p)
{
    ct_svg s;
    FILE *f = tmpfile();
    assert_non_null(f);
    ct_svg_begin(&s, f, 640.0, 480.0);
    ct_plot_draw(p, &s, 0.0, 0.0, 640.0, 480.0);
    ct_svg_end(&s);
    return read_back(f);
}

/* ---- a small XML well-formedness check (tags and entities) ----------- */
static int tag_name(const char *p, char *name, size_t size)
{
    size_t n = strcspn(p, " \t\n/>");
    if (n == 0 || n >= size)
        return -1;
    memcpy(name, p, n);
    name[n] = '\0';
    return 0;
}

static int entity_ok(const char *p)
{
    static const char *const ok[] = {"&amp;", "&lt;", "&gt;", "&quot;",
                                     "&apos;"};
    for (size_t i = 0; i < sizeof ok / sizeof ok[0]; i++)
        if (strncmp(p, ok[i], strlen(ok[i])) == 0)
            return 1;
    return 0;
}

static void assert_well_formed(const char *doc)
{
    static char stack[64][32];
    int depth = 0, roots = 0;
    for (const char *p = doc; *p; p++) {
        const char *end = NULL;
        char name[32];
        if (*p == '&')
            assert_true(entity_ok(p));
        if (*p != '<')
            continue;
        end = strchr(p, '>');
        assert_non_null(end);
        if (p[1] == '?') {
            p = end;
            continue;
        }
        if (p[1] == '/') {
            assert_int_equal(tag_name(p + 2, name, sizeof name), 0);
            assert_true(depth > 0);
            assert_string_equal(stack[--depth], name);
        } else {
            assert_int_equal(tag_name(p + 1, name, sizeof name), 0);
            assert_true(strchr(name, '<') == NULL);
            if (end[-1] != '/') {
                assert_true(depth < 64);
                roots += depth == 0;
                (void)snprintf(stack[depth++], 32, "%s", name);
            }
        }
        p = end;
    }
    assert_int_equal(depth, 0);
    assert_int_equal(roots, 1);
}

static int count_str(const char *hay, const char *needle)
{
    int n = 0;
    for (const char *p = strstr(hay, needle); p; p = strstr(p + 1, needle))
        n++;
    return n;
}

/* ---- ticks ---------------------------------------------------------------- */
static int is_nice(double step)
{
    double m = step / pow(10.0, floor(log10(step) + 1e-12));
    return fabs(m - 1.0) < 1e-9 || fabs(m - 2.0) < 1e-9 ||
           fabs(m - 5.0) < 1e-9;
}

static void check_linear(double lo0, double hi0)
{
    double lo = lo0, hi = hi0;
    ct_ticks t;
    ct_ticks_make(&lo, &hi, 0, &t);
    assert_true(lo <= lo0 && hi >= hi0);
    assert_true(t.n >= 3 && t.n <= 12);
    assert_true(is_nice(t.step));
    assert_double_near(t.v[0], lo, 1e-12 * (hi - lo));
    assert_double_near(t.v[t.n - 1], hi, 1e-9 * (hi - lo));
    for (int i = 1; i < t.n; i++)
        assert_double_near(t.v[i] - t.v[i - 1], t.step, 1e-9 * t.step);
    /* the nice range is not much wider than the data */
    assert_true(hi - lo <= 2.0 * (hi0 - lo0) + 2.0 * t.step);
}

static void test_linear_ticks(void **state)
{
    (void)state;
    check_linear(0.013, 0.97);
    check_linear(-0.0761, 0.0);
    check_linear(-1.29, 0.78);
    check_linear(1234.0, 98765.0);
    check_linear(1e-7, 3e-6);
    check_linear(-5.0, -4.99);
}

static void test_degenerate_range(void **state)
{
    double lo = 2.0, hi = 2.0, zl = 0.0, zh = 0.0;
    ct_ticks t;
    (void)state;
    ct_ticks_make(&lo, &hi, 0, &t);
    assert_true(lo < 2.0 && hi > 2.0 && t.n >= 2);
    ct_ticks_make(&zl, &zh, 0, &t);
    assert_true(zl < 0.0 && zh > 0.0 && t.n >= 2);
}

static void test_log_ticks(void **state)
{
    double lo = 3e-4, hi = 2e2;
    ct_ticks t;
    (void)state;
    ct_ticks_make(&lo, &hi, 1, &t);
    assert_double_near(log10(lo), -4.0, 1e-12);
    assert_double_near(log10(hi), 3.0, 1e-12);
    assert_int_equal(t.n, 8);
    for (int i = 0; i < t.n; i++)
        assert_double_near(log10(t.v[i]), (double)(i - 4), 1e-12);
    assert_int_equal(t.nminor, 0); /* more than 6 decades: no minors */
    lo = 2e-3;
    hi = 5.0;
    ct_ticks_make(&lo, &hi, 1, &t);
    assert_int_equal(t.n, 5);
    assert_int_equal(t.nminor, 4 * 8); /* 2..9 in each of 4 decades */
    for (int i = 0; i < t.nminor; i++) {
        double m = t.minor[i] / pow(10.0, floor(log10(t.minor[i]) + 1e-12));
        assert_double_near(m, (double)(2 + i % 8), 1e-9);
    }
}

static void test_tick_labels(void **state)
{
    double lo = -0.52, hi = 0.33, llo = 1e-3, lhi = 1.0;
    ct_ticks t, tl;
    char buf[48];
    (void)state;
    ct_ticks_make(&lo, &hi, 0, &t);
    assert_double_near(t.step, 0.2, 1e-15);
    ct_tick_label_plain(&t, -0.4, buf, sizeof buf);
    assert_string_equal(buf, "-0.4");
    ct_tick_label(&t, -0.4, buf, sizeof buf);
    assert_string_equal(buf, "\xe2\x88\x92" "0.4");
    ct_tick_label(&t, t.v[3], buf, sizeof buf); /* -0.6 + 3 * 0.2 */
    assert_string_equal(buf, "0.0");
    ct_ticks_make(&llo, &lhi, 1, &tl);
    ct_tick_label(&tl, 1e-3, buf, sizeof buf);
    assert_string_equal(buf, "10^{-3}");
}

/* ---- transform --------------------------------------------------------- */
static void test_axis_map(void **state)
{
    ct_axis_map lin = {-2.0, 6.0, 100.0, 500.0, 0};
    ct_axis_map lg = {1e-3, 1e1, 400.0, 0.0, 1};
    (void)state;
    assert_double_near(ct_axis_px(&lin, -2.0), 100.0, 1e-12);
    assert_double_near(ct_axis_px(&lin, 6.0), 500.0, 1e-12);
    assert_double_near(ct_axis_px(&lin, 0.0), 200.0, 1e-12);
    assert_double_near(ct_axis_px(&lg, 1e-3), 400.0, 1e-9);
    assert_double_near(ct_axis_px(&lg, 1e1), 0.0, 1e-9);
    assert_double_near(ct_axis_px(&lg, 1e-1), 200.0, 1e-9); /* geometric mean */
}

/* ---- text ---------------------------------------------------------------- */
static void test_text_escaping(void **state)
{
    ct_svg s;
    ct_text_style ts = {12.0, CT_ANCHOR_START, 0.0, 0, {0, 0, 0}};
    FILE *f = tmpfile();
    const char *doc = NULL;
    (void)state;
    assert_non_null(f);
    ct_svg_begin(&s, f, 100.0, 100.0);
    ct_svg_text(&s, 1.0, 2.0, "a<b & \"c\" 'd' > e\x01_x ^y", &ts);
    ct_svg_text(&s, 1.0, 2.0, "p_{h} and 10^{-3}", &ts);
    ct_svg_end(&s);
    doc = read_back(f);
    assert_non_null(strstr(doc, "a&lt;b &amp; &quot;c&quot; &apos;d&apos; "
                                "&gt; e_x ^y</text>"));
    assert_null(strchr(doc, '\x01'));
    assert_non_null(strstr(doc, "p<tspan"));
    assert_non_null(strstr(doc, ">h</tspan>"));
    assert_non_null(strstr(doc, ">-3</tspan>"));
    assert_well_formed(doc);
}

/* ---- whole plots ------------------------------------------------------ */
static void test_plot_awkward_data(void **state)
{
    static const double x[6] = {0.0, 1.0, 2.0, 3.0, 4.0, 5.0};
    double y[6] = {1.0, 2.0, NAN, 4.0, INFINITY, 6.0};
    double yneg[6] = {-1.0, 0.0, 1e-3, 1e-2, 1e-1, 1.0};
    ct_series *se = NULL;
    ct_plot p;
    const char *doc = NULL;
    (void)state;
    ct_plot_init(&p);
    p.title = "T <1> & \"two\"";
    p.xlabel = "x_{1}";
    p.ylabel = "y";
    (void)ct_plot_add(&p, x, y, 6, "gappy & co");
    se = ct_plot_add(&p, x, yneg, 6, "second");
    assert_non_null(se);
    se->marker = CT_MARK_CIRCLE;
    doc = draw_plot(&p);
    assert_well_formed(doc);
    assert_null(strstr(doc, "nan"));
    assert_null(strstr(doc, "inf"));
    assert_non_null(strstr(doc, "gappy &amp; co"));
    assert_non_null(strstr(doc, "T &lt;1&gt; &amp; &quot;two&quot;"));
    /* the NaN and the Inf each break the first line: 3 pieces */
    {
        char first[4096];
        const char *a = strstr(doc, "<path");
        size_t n = strcspn(a, "/");
        assert_true(n < sizeof first);
        memcpy(first, a, n);
        first[n] = '\0';
        assert_int_equal(count_str(first, "M"), 3);
    }
    assert_int_equal(count_str(doc, "<circle"), 6 + 1); /* + legend */
    p.logy = 1; /* non-positive values are skipped on a log axis */
    doc = draw_plot(&p);
    assert_well_formed(doc);
    assert_null(strstr(doc, "nan"));
    assert_null(strstr(doc, "inf"));
    assert_int_equal(count_str(doc, "<circle"), 4 + 1);
}

static void test_plot_empty_and_fixed(void **state)
{
    static const double x[2] = {0.0, 1.0}, y[2] = {5.0, 5.0};
    ct_plot p;
    const char *doc = NULL;
    (void)state;
    ct_plot_init(&p);
    doc = draw_plot(&p); /* no series at all */
    assert_well_formed(doc);
    (void)ct_plot_add(&p, x, y, 0, "empty");
    (void)ct_plot_add(&p, x, y, 2, NULL); /* constant, unlabelled */
    p.fix_x = 1;
    p.xmin = 0.01;
    p.xmax = 1.5;
    p.legend = CT_LEGEND_RIGHT;
    p.subtitle = "line one\nline two";
    doc = draw_plot(&p);
    assert_well_formed(doc);
    assert_null(strstr(doc, "nan"));
    assert_non_null(strstr(doc, ">line one</text>"));
    assert_non_null(strstr(doc, ">line two</text>"));
}

static void test_reference_line_not_in_range(void **state)
{
    static const double x[3] = {0.0, 0.5, 1.0}, y[3] = {0.0, 0.5, 1.0};
    static const double rx[2] = {0.5, 0.5}, ry[2] = {-100.0, 100.0};
    ct_plot p;
    ct_frame fr;
    ct_ticks tx, ty;
    (void)state;
    ct_plot_init(&p);
    (void)ct_plot_add(&p, x, y, 3, "data");
    (void)ct_plot_add_ref(&p, rx, ry, "bound");
    ct_plot_layout(&p, 0.0, 0.0, 640.0, 480.0, &fr, &tx, &ty);
    assert_double_near(fr.y.d0, 0.0, 1e-12);
    assert_double_near(fr.y.d1, 1.0, 1e-12);
}

static void test_colormap(void **state)
{
    ct_rgb a = ct_colormap(0.0), b = ct_colormap(1.0), c = ct_colormap(NAN);
    ct_rgb d = ct_colormap(7.0);
    (void)state;
    assert_true(a.r == 68 && a.g == 1 && a.b == 84);
    assert_true(b.r == 253 && b.g == 231 && b.b == 37);
    assert_true(c.r == a.r && c.g == a.g && c.b == a.b);
    assert_true(d.r == b.r && d.g == b.g && d.b == b.b);
    for (int i = 0; i < 8; i++)
        for (int j = 0; j < i; j++) {
            ct_rgb u = ct_palette(i), v = ct_palette(j);
            assert_false(u.r == v.r && u.g == v.g && u.b == v.b);
        }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_linear_ticks),
        cmocka_unit_test(test_degenerate_range),
        cmocka_unit_test(test_log_ticks),
        cmocka_unit_test(test_tick_labels),
        cmocka_unit_test(test_axis_map),
        cmocka_unit_test(test_text_escaping),
        cmocka_unit_test(test_plot_awkward_data),
        cmocka_unit_test(test_plot_empty_and_fixed),
        cmocka_unit_test(test_reference_line_not_in_range),
        cmocka_unit_test(test_colormap),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
