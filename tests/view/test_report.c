/*
 * test_report.c - view/report.c and svg.c: a report of hand-made results (a per-model bench
 * run, two eval runs, a retrieval run, two analysis files) has the expected charts, inline and
 * as SVG files, links models to their view pages, refers to nothing outside itself, and names
 * the file of bad input.
 */
#include "check.h"
#include "view/view_test.h"
#include "tseg_view.h"

#include <string.h>
#include <sys/stat.h>

#define DIR TSEG_TEST_TMP "/report-out"

static void write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    CHECK(f != NULL);
    if (!f) return;
    fputs(text, f);
    fclose(f);
}

static void test_report(void)
{
    mkdir(DIR, 0755);
    mkdir(DIR "/svg", 0755);
    mkdir(DIR "/views", 0755);
    write_file(DIR "/views/61.html", "<html></html>");
    write_file(DIR "/bench.json",
               "{\"algorithm\":\"transeg\",\"overall\":{\"cd\":0.1,\"ri\":0.12},"
               "\"categories\":{\"Airplane\":{\"cd\":0.1,\"ri\":0.1,\"models\":1},"
               "\"Cup\":{\"cd\":0.1,\"ri\":0.14,\"models\":1}},\"models\":2,"
               "\"per_model\":[{\"name\":\"61\",\"category\":\"Airplane\",\"cd\":0.1,\"ri\":0.1},"
               "{\"name\":\"21\",\"category\":\"Cup\",\"cd\":0.1,\"ri\":0.14,"
               "\"error\":\"x<y\"}]}");
    write_file(DIR "/human.json", "{\"algorithm\":\"human\",\"overall\":{\"cd\":null,\"ri\":0.1},"
                                  "\"categories\":{\"Cup\":{\"cd\":0.05,\"ri\":0.1,\"models\":1},"
                                  "\"Bird\":{\"cd\":0.2,\"ri\":0.1,\"models\":1}}}");
    write_file(DIR "/human2.json",
               "{\"algorithm\":\"human\",\"overall\":{\"cd\":0.2,\"ri\":0.2},\"categories\":{}}");
    write_file(DIR "/retrieval.json",
               "{\"database\":\"x.db\",\"overall\":{\"nn\":0.9,\"p_at_10\":0.5},"
               "\"categories\":{\"Cup\":{\"models\":2,\"nn\":1,\"p_at_10\":0.5}}}");
    const char *analysis =
        "{\"command\":\"analyze\",\"algorithm\":\"%s\",\"properties\":[{\"key\":\"spm\","
        "\"title\":\"Segments per model\",\"x_label\":\"segments\",\"bin_edges\":[0,1,2,3],"
        "\"overall\":[0.2,0.5,0.3],\"categories\":{\"Cup\":[1,0,0],\"Bird\":[0,1,0]}}]}";
    char text[1024];
    snprintf(text, sizeof text, analysis, "human");
    write_file(DIR "/analyze-human.json", text);
    snprintf(text, sizeof text, analysis, "transeg");
    write_file(DIR "/analyze-transeg.json", text);
    const char *paths[] = {DIR "/bench.json",         DIR "/human.json",
                           DIR "/human2.json",        DIR "/retrieval.json",
                           DIR "/analyze-human.json", DIR "/analyze-transeg.json"};
    tseg_error err;
    tseg_error_clear(&err);
    int32_t n_charts = 0;
    CHECK_EQ(tseg_view_write_report(DIR "/report.html", "R", paths, 6, DIR "/views", DIR "/svg",
                                    &n_charts, &err),
             TSEG_OK);
    if (err.msg[0]) fprintf(stderr, "  %s\n", err.msg);
    /* segmentation: 2 metrics x 2 charts; retrieval: 2 x 2; analysis: 1 + 2 categories */
    CHECK_EQ(n_charts, 4 + 4 + 3);
    char *page = read_all(DIR "/report.html");
    CHECK(page != NULL);
    if (page) {
        CHECK_EQ(count(page, "http://"), 0);
        CHECK_EQ(count(page, "https://"), 0);
        CHECK_EQ(count(page, " src="), 0);
        CHECK_EQ(count(page, "<svg "), n_charts);
        CHECK_EQ(count(page, "data-charts=\"11\""), 1);
        CHECK_EQ(count(page, "href=\"" DIR "/views/61.html\">61</a>"), 1);
        CHECK_EQ(count(page, "views/21.html"), 0); /* no such page: no link */
        CHECK_EQ(count(page, "x&lt;y"), 1);
        /* The second "human" gets its file name; a missing value has no bar but a '-'. */
        /* the heading, the table, 2 legends, 2 rankings */
        CHECK_EQ(count(page, "human (human2.json)"), 6);
        CHECK(count(page, "<td data-v=\"\">-</td>") >= 1);
        CHECK_EQ(count(page, "Segments per model: Bird"), 1);
        free(page);
    }
    char *svg = read_all(DIR "/svg/segmentation-ri-categories.svg");
    CHECK(svg && !strncmp(svg, "<?xml", 5) && strstr(svg, "xmlns=\"http://www.w3.org/2000/svg\""));
    free(svg);
    svg = read_all(DIR "/svg/analysis-spm-Cup.svg");
    CHECK(svg != NULL && count(svg, "<path ") == 2);
    free(svg);
    svg = read_all(DIR "/svg/retrieval-nn-ranking.svg");
    CHECK(svg != NULL && strstr(svg, "higher is better"));
    free(svg);
}

static void test_bad_input(void)
{
    tseg_error err;
    write_file(DIR "/broken.json", "{\"overall\": {\"ri\": 0.1,\n \"cd\": }}");
    const char *broken[] = {DIR "/broken.json"};
    CHECK_EQ(tseg_view_write_report(DIR "/bad.html", NULL, broken, 1, NULL, NULL, NULL, &err),
             TSEG_FORMAT);
    CHECK(strstr(err.msg, "broken.json:2:8: expected a value") != NULL);
    write_file(DIR "/other.json", "{\"shapes\": 3}");
    const char *other[] = {DIR "/other.json"};
    CHECK_EQ(tseg_view_write_report(DIR "/bad.html", NULL, other, 1, NULL, NULL, NULL, &err),
             TSEG_FORMAT);
    CHECK(strstr(err.msg, "other.json: not the JSON of transeg") != NULL);
    const char *missing[] = {DIR "/missing.json"};
    CHECK(tseg_view_write_report(DIR "/bad.html", NULL, missing, 1, NULL, NULL, NULL, &err) !=
          TSEG_OK);
    CHECK(strstr(err.msg, "missing.json") != NULL);
}

int main(void)
{
    RUN(test_report);
    RUN(test_bad_input);
    return check_report();
}
