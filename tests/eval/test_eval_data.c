/* Tests eval/ on the real benchmark (label: data): psb-mini.tar.xz (76 models, 4 per category)
   read in one pass; per model the human, none and every scores; then the three-level means
   must fall in sane ranges around the full benchmark's published values (human 0.103,
   none 0.655, every 0.345 for 1-RI). Also runs `transeg eval --benchmark` on it when the
   binary is built and checks the JSON. Skips when the archive is absent. */
#include "check.h"
#include "tseg_eval.h"
#include "tseg_mesh.h"
#include "tseg_source.h"

#include <math.h>
#include <string.h>
#include <sys/stat.h>

typedef struct state {
    tseg_eval_agg *agg[3]; /* human, none, every */
    int n_models;
    int failures;
    int n_even_faces;
} state;

static tseg_status on_model(void *user, tseg_model *model, tseg_error *err)
{
    state *st = user;
    tseg_mesh mesh = {0};
    tseg_eval_mesh *em = NULL;
    int32_t *humans[64] = {0}, *trivial = NULL;
    int32_t n = 0;
    tseg_status rc = tseg_mesh_load_memory(model->mesh.name, model->mesh.data, model->mesh.size,
                                           NULL, &mesh, err);
    if (rc == TSEG_OK) rc = tseg_eval_mesh_create(&mesh, &em, err);
    for (int32_t i = 0; rc == TSEG_OK && i < model->n_segs && i < 64; i++) {
        int32_t count;
        rc = tseg_seg_parse(model->segs[i].name, (const char *)model->segs[i].data,
                            model->segs[i].size, mesh.n_faces, &humans[n], &count, err);
        if (rc == TSEG_OK) n++;
    }
    if (rc == TSEG_OK) {
        trivial = tseg_malloc_array((size_t)mesh.n_faces, sizeof *trivial);
        st->n_even_faces += mesh.n_faces % 2 == 0;
        tseg_eval_scores sc;
        rc = tseg_eval_model(em, n, (const int32_t *const *)humans, NULL, &sc, NULL, err);
        if (rc == TSEG_OK) rc = tseg_eval_agg_add(st->agg[0], model->category, sc.v);
        tseg_eval_fill_none(mesh.n_faces, trivial);
        if (rc == TSEG_OK)
            rc = tseg_eval_model(em, n, (const int32_t *const *)humans, trivial, &sc, NULL, err);
        if (rc == TSEG_OK) rc = tseg_eval_agg_add(st->agg[1], model->category, sc.v);
        tseg_eval_fill_every(mesh.n_faces, trivial);
        if (rc == TSEG_OK)
            rc = tseg_eval_model(em, n, (const int32_t *const *)humans, trivial, &sc, NULL, err);
        if (rc == TSEG_OK) rc = tseg_eval_agg_add(st->agg[2], model->category, sc.v);
    }
    if (rc != TSEG_OK) {
        st->failures++;
        fprintf(stderr, "model %s: %s\n", model->name, err->msg);
        rc = TSEG_OK;
    }
    st->n_models++;
    for (int32_t i = 0; i < n; i++)
        tseg_free(humans[i]);
    tseg_free(trivial);
    tseg_eval_mesh_destroy(em);
    tseg_mesh_free(&mesh);
    return rc;
}

static void test_psb_mini(const char *path)
{
    state st;
    memset(&st, 0, sizeof st);
    for (int i = 0; i < 3; i++)
        CHECK_EQ(tseg_eval_agg_create(TSEG_EVAL_N_METRICS, &st.agg[i]), TSEG_OK);
    tseg_error err;
    tseg_error_clear(&err);
    tseg_layout_params params;
    tseg_layout_params_init(&params);
    params.load_labels = 0;
    CHECK_EQ(tseg_layout_read(path, &params, on_model, &st, NULL, &err), TSEG_OK);
    CHECK_EQ(st.n_models, 76);
    CHECK_EQ(st.failures, 0);
    double v[3][TSEG_EVAL_N_METRICS];
    for (int i = 0; i < 3; i++) {
        CHECK_EQ(tseg_eval_agg_n_categories(st.agg[i]), 19);
        tseg_eval_agg_overall(st.agg[i], v[i]);
        fprintf(stderr, "%-5s", i == 0 ? "human" : i == 1 ? "none" : "every");
        for (int k = 0; k < TSEG_EVAL_N_METRICS; k++)
            fprintf(stderr, " %s=%.4f", tseg_eval_metric_name(k), v[i][k]);
        fprintf(stderr, "\n");
    }
    /* Human: people agree well (the full-PSB figures are in bench/RESULTS.md). */
    CHECK(v[0][TSEG_EVAL_RI] > 0.06 && v[0][TSEG_EVAL_RI] < 0.15);
    CHECK(v[0][TSEG_EVAL_CD] > 0.05 && v[0][TSEG_EVAL_CD] < 0.4);
    CHECK(v[0][TSEG_EVAL_HD] > 0.03 && v[0][TSEG_EVAL_HD] < 0.2);
    CHECK_NEAR(v[0][TSEG_EVAL_RM], v[0][TSEG_EVAL_RF], 1e-9); /* symmetric over ordered pairs */
    CHECK(v[0][TSEG_EVAL_GCE] > 0.02 && v[0][TSEG_EVAL_GCE] < 0.15);
    CHECK(v[0][TSEG_EVAL_LCE] > 0.01 && v[0][TSEG_EVAL_LCE] <= v[0][TSEG_EVAL_GCE]);
    /* None and every: near-complementary, the sum exceeds 1 by the
       (F-1) div 2 quirk on even-F meshes. */
    CHECK(v[1][TSEG_EVAL_RI] > 0.6 && v[1][TSEG_EVAL_RI] < 0.72);
    CHECK(v[2][TSEG_EVAL_RI] > 0.28 && v[2][TSEG_EVAL_RI] < 0.4);
    double sum = v[1][TSEG_EVAL_RI] + v[2][TSEG_EVAL_RI];
    CHECK(sum >= 1.0 && sum < 1.001);
    CHECK(isnan(v[1][TSEG_EVAL_CD]));
    CHECK(v[2][TSEG_EVAL_CD] > 0.2);
    CHECK_NEAR(v[1][TSEG_EVAL_RM], 0.0, 1e-12);
    CHECK_NEAR(v[2][TSEG_EVAL_RF], 0.0, 1e-12);
    CHECK(v[2][TSEG_EVAL_RM] > 0.99);
    for (int i = 1; i < 3; i++)
        for (int k = TSEG_EVAL_GCE; k <= TSEG_EVAL_LCEA; k++)
            CHECK_NEAR(v[i][k], 0.0, 0);
    for (int i = 0; i < 3; i++)
        tseg_eval_agg_destroy(st.agg[i]);
}

static void test_cli(const char *path)
{
    struct stat sb;
    if (stat(TSEG_BINARY, &sb) != 0) {
        fprintf(stderr, "transeg not built; CLI check skipped\n");
        return;
    }
    char cmd[1024];
    snprintf(cmd, sizeof cmd, "%s eval --benchmark %s --algorithm human --json -q", TSEG_BINARY,
             path);
    FILE *p = popen(cmd, "r");
    CHECK(p != NULL);
    if (!p) return;
    static char out[1 << 16];
    size_t n = fread(out, 1, sizeof out - 1, p);
    out[n] = 0;
    CHECK_EQ(pclose(p), 0);
    const char *keys[] = {"\"overall\":{\"cd\":",
                          "\"hd\":",
                          "\"rm\":",
                          "\"rf\":",
                          "\"ri\":",
                          "\"gce\":",
                          "\"lce\":",
                          "\"gcea\":",
                          "\"lcea\":",
                          "\"categories\":{",
                          "\"Human\":{",
                          "\"Fourleg\":{",
                          "\"models\":76",
                          "\"seconds\":"};
    for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++) {
        CHECK(strstr(out, keys[i]) != NULL);
        if (!strstr(out, keys[i])) fprintf(stderr, "missing %s in %s\n", keys[i], out);
    }
    const char *ri = strstr(out, "\"ri\":");
    double value = ri ? atof(ri + 5) : -1;
    CHECK(value > 0.06 && value < 0.15);
}

int main(void)
{
    const char *path = TSEG_DATA_DIR "/psb-mini.tar.xz";
    struct stat sb;
    if (stat(path, &sb) != 0) SKIP("psb-mini.tar.xz not found in " TSEG_DATA_DIR);
    test_psb_mini(path);
    test_cli(path);
    return check_report();
}
