/*
 * test_page.c - view/page_view.c, legend.c, escape.c and palette.c: a view page of a mesh made
 * in code is self-contained (no network reference of any kind), has one legend entry per
 * segment and label, and rejects bad ids; the PLY legend names each colour.
 */
#include "check.h"
#include "view/view_test.h"
#include "tseg_view.h"

#include <string.h>

static void test_escapes(void)
{
    char *buf = NULL;
    size_t size = 0;
    FILE *mem = open_memstream(&buf, &size);
    tseg_view_base64(mem, "Man", 3);
    fputc('|', mem);
    tseg_view_base64(mem, "Ma", 2);
    fputc('|', mem);
    tseg_view_base64(mem, "M", 1);
    fputc('|', mem);
    tseg_view_html_text(mem, "<a href='x'>&\"");
    fputc('|', mem);
    tseg_view_json_string(mem, "</script>\"\\\n");
    fclose(mem);
    CHECK(!strcmp(buf, "TWFu|TWE=|TQ==|&lt;a href=&#39;x&#39;&gt;&amp;&quot;|"
                       "\"\\u003c/script\\u003e\\\"\\\\\\u000a\""));
    if (strcmp(buf, "TWFu|TWE=|TQ==|&lt;a href=&#39;x&#39;&gt;&amp;&quot;|"
                    "\"\\u003c/script\\u003e\\\"\\\\\\u000a\""))
        fprintf(stderr, "  got %s\n", buf);
    free(buf);
}

static void test_palette(void)
{
    /* The first 12 ids get distinct colours. */
    uint8_t rgb[12][3];
    for (int i = 0; i < 12; i++)
        tseg_view_color(i, rgb[i]);
    int same = 0;
    for (int i = 0; i < 12; i++)
        for (int j = 0; j < i; j++)
            same += !memcmp(rgb[i], rgb[j], 3);
    CHECK_EQ(same, 0);
}

static void test_view_page(void)
{
    tseg_mesh mesh = {0};
    CHECK_EQ(tseg_shape_box(1, 2, 3, 2, &mesh), TSEG_OK);
    int32_t *segs = malloc((size_t)mesh.n_faces * sizeof *segs);
    int32_t *labels = malloc((size_t)mesh.n_faces * sizeof *labels);
    for (int32_t f = 0; f < mesh.n_faces; f++) {
        segs[f] = 10 + f * 4 / mesh.n_faces; /* ids 10..13: colour ids, not compacted */
        labels[f] = f % 2;
    }
    char *names[] = {"wing", "body<b>"};
    tseg_view_result results[2] = {{"transeg.seg", segs, NULL, 0},
                                   {"labels.txt", labels, names, 2}};
    tseg_error err;
    tseg_error_clear(&err);
    const char *path = TSEG_TEST_TMP "/test_view_page.html";
    CHECK_EQ(tseg_view_write_html(path, "box & co", &mesh, results, 2, &err), TSEG_OK);
    char *page = read_all(path);
    CHECK(page != NULL);
    if (page) {
        CHECK_EQ(count(page, "http://"), 0);
        CHECK_EQ(count(page, "https://"), 0);
        CHECK_EQ(count(page, "<link"), 0);
        CHECK_EQ(count(page, " src="), 0);
        CHECK_EQ(count(page, "<script type=\"importmap\">"), 1);
        CHECK_EQ(count(page, "data:text/javascript;base64,"), 3);
        CHECK_EQ(count(page, "<script type=\"module\">"), 1);
        CHECK_EQ(count(page, "<title>box &amp; co</title>"), 1);
        CHECK_EQ(count(page, "class=\"sw\""), 4 + 2);
        CHECK_EQ(count(page, "segment 13 <small>"), 1);
        CHECK_EQ(count(page, "body&lt;b&gt;"), 1);
        uint8_t rgb[3];
        char swatch[64];
        tseg_view_color(12, rgb);
        snprintf(swatch, sizeof swatch, "background:#%02x%02x%02x", rgb[0], rgb[1], rgb[2]);
        CHECK_EQ(count(page, swatch), 1);
        /* Labels take colours 0, 1 (order of first appearance). */
        tseg_view_color(1, rgb);
        snprintf(swatch, sizeof swatch, "\"#%02x%02x%02x\"]", rgb[0], rgb[1], rgb[2]);
        CHECK_EQ(count(page, swatch), 1); /* the palette's last entry */
        free(page);
    }
    /* A label index outside the names, and a negative segment id, name the result. */
    labels[3] = 2;
    CHECK_EQ(tseg_view_write_html(path, NULL, &mesh, results, 2, &err), TSEG_INVAL);
    CHECK(strstr(err.msg, "labels.txt: face 3") != NULL);
    labels[3] = 0;
    segs[0] = -1;
    CHECK_EQ(tseg_view_write_html(path, NULL, &mesh, results, 2, &err), TSEG_INVAL);
    CHECK(strstr(err.msg, "transeg.seg: face 0") != NULL);
    segs[0] = 10;
    CHECK_EQ(tseg_view_write_html(path, NULL, &mesh, results, 0, &err), TSEG_INVAL);
    CHECK_EQ(
        tseg_view_write_html(TSEG_TEST_TMP "/no/such/dir/x.html", NULL, &mesh, results, 1, &err),
        TSEG_IO);
    CHECK(strstr(err.msg, "no/such/dir/x.html: cannot write") != NULL);
    free(segs);
    free(labels);
    tseg_mesh_free(&mesh);
}

static void test_legend(void)
{
    int32_t ids[6] = {0, 2, 2, 1, 2, 0};
    char *names[] = {"head", "arm", "leg"};
    const char *path = TSEG_TEST_TMP "/test_view_legend.ply.json";
    tseg_error err;
    CHECK_EQ(tseg_view_write_legend(path, "x.ply", ids, 6, names, 3, &err), TSEG_OK);
    char *text = read_all(path);
    tseg_json *v = NULL;
    CHECK(text && tseg_json_parse(path, text, strlen(text), &v, &err) == TSEG_OK);
    const tseg_json *entries = tseg_json_get(v, "entries");
    CHECK(entries && entries->n == 3);
    if (entries && entries->n == 3) {
        CHECK(!strcmp(tseg_json_get(v, "kind")->string, "label"));
        CHECK(!strcmp(tseg_json_get(&entries->items[2], "name")->string, "leg"));
        CHECK_EQ(tseg_json_get(&entries->items[2], "faces")->number, 3);
        uint8_t rgb[3];
        tseg_view_color(2, rgb);
        const tseg_json *c = tseg_json_get(&entries->items[2], "rgb");
        CHECK(c && c->n == 3 && c->items[0].number == rgb[0] && c->items[2].number == rgb[2]);
    }
    tseg_json_free(v);
    free(text);
    ids[1] = 3;
    CHECK_EQ(tseg_view_write_legend(path, "x.ply", ids, 6, names, 3, &err), TSEG_INVAL);
    /* Segments: names "segment N". */
    CHECK_EQ(tseg_view_write_legend(path, "x.ply", ids, 6, NULL, 0, &err), TSEG_OK);
    text = read_all(path);
    CHECK(text && strstr(text, "\"segment 3\"") && strstr(text, "\"kind\": \"segment\""));
    free(text);
}

int main(void)
{
    RUN(test_escapes);
    RUN(test_palette);
    RUN(test_view_page);
    RUN(test_legend);
    return check_report();
}
