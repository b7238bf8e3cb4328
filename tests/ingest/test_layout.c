/* Tests ingest/layout.c: the pass as a whole: error delivery on corrupt archives, callback
   errors, tseg_collection_read, layout kind names, and an allocation-failure loop over the
   PSB (archive and folder) and manifest layouts. */
#define TMP TSEG_TEST_TMP "/layout_tmp"
#include "layout_util.h"

/* The sources the tests below read. */
static void test_make_sources(void)
{
    CHECK_EQ(write_psb_sources(TMP "/psb.tar.xz", TMP "/psb_folder"), 0);
    CHECK_EQ(write_manifest_sources(TMP "/manifest_folder", TMP "/manifest_first.tar.xz",
                                    TMP "/manifest_last.tar"),
             0);
}

/* A PSB archive cut in the middle of a big entry: models read before stay deliverable. */
static void test_corrupt_archive(void)
{
    size_t big_n = 400000;
    char *big = malloc(big_n);
    tseg_rng rng;
    tseg_rng_seed(&rng, 3);
    for (size_t i = 0; i < big_n; i++) big[i] = (char)('0' + (tseg_rng_next(&rng) % 10));
    test_file fs[] = {
        {"data/off/1.off", "OFF 1", 0},
        {"data/seg/Benchmark/1/1_0.seg", "0\n", 0},
        {"data/off/2.off", "OFF 2", 0},
        {"data/seg/Benchmark/2/2_0.seg", big, big_n},
        {"data/off/3.off", "OFF 3", 0},
    };
    char path[512];
    snprintf(path, sizeof path, "%s/corrupt.tar.xz", TMP);
    CHECK_EQ(write_archive(path, FMT_TAR_XZ, fs, 5), 0);
    CHECK_EQ(truncate_file(path, file_size(path) * 2 / 3), 0);
    for (int deliver = 0; deliver < 2; deliver++) {
        tseg_layout_params params;
        tseg_layout_params_init(&params);
        params.deliver_on_error = deliver;
        record r;
        memset(&r, 0, sizeof r);
        tseg_error err;
        tseg_error_clear(&err);
        tseg_status rc = tseg_layout_read(path, &params, on_model, &r, NULL, &err);
        CHECK(rc == TSEG_FORMAT || rc == TSEG_IO);
        CHECK(strstr(err.msg, "corrupt.tar.xz") != NULL);
        CHECK(strstr(err.msg, "2_0.seg") != NULL);
        if (deliver) {
            CHECK_EQ(r.n, 2); /* model 1 complete, model 2 with its mesh but without the seg */
            CHECK(!strcmp(r.names[0], "1") && r.n_segs[0] == 1);
            CHECK(!strcmp(r.names[1], "2") && r.n_segs[1] == 0);
        } else {
            CHECK_EQ(r.n, 0);
        }
    }
    /* The collection keeps what was read. */
    tseg_collection col;
    tseg_error err;
    tseg_status rc = tseg_collection_read(path, NULL, &col, &err);
    CHECK(rc == TSEG_FORMAT || rc == TSEG_IO);
    CHECK_EQ(col.n_models, 2);
    tseg_collection_free(&col);
    free(big);
}

static void test_callback_stop_and_collection(void)
{
    char archive[512];
    snprintf(archive, sizeof archive, "%s/psb.tar.xz", TMP);
    record r;
    memset(&r, 0, sizeof r);
    r.stop_after = 2;
    tseg_error err;
    CHECK_EQ(tseg_layout_read(archive, NULL, on_model, &r, NULL, &err), TSEG_CANCELED);
    CHECK_EQ(r.n, 2);
    CHECK(strstr(err.msg, "stopped by the test") != NULL);

    tseg_collection col;
    CHECK_EQ(tseg_collection_read(archive, NULL, &col, &err), TSEG_OK);
    CHECK_EQ(col.n_models, 4);
    CHECK_EQ(col.summary.n_models, 4);
    if (col.n_models == 4) {
        CHECK(!strcmp(col.models[0].name, "1"));
        CHECK_EQ(col.models[0].id, 1);
        CHECK_EQ(col.models[0].n_segs, 4);
        CHECK(col.models[0].mesh.data && !strcmp((const char *)col.models[0].mesh.data, "OFF 1"));
        CHECK(strstr(col.models[0].segs[3].name, "1_10.seg") != NULL);
    }
    tseg_collection_free(&col);
    CHECK_EQ(col.n_models, 0);
}

static void test_kind_names(void)
{
    tseg_layout_kind k;
    CHECK_EQ(tseg_layout_kind_parse("labeled", &k), TSEG_OK);
    CHECK_EQ(k, TSEG_LAYOUT_LABELED);
    CHECK_EQ(tseg_layout_kind_parse("psb", &k), TSEG_OK);
    CHECK_EQ(k, TSEG_LAYOUT_PSB);
    CHECK_EQ(tseg_layout_kind_parse("zip", &k), TSEG_INVAL);
    CHECK(!strcmp(tseg_layout_kind_name(TSEG_LAYOUT_MANIFEST), "manifest"));
}

static void test_alloc_failures(void)
{
    char archive[512], folder[512], manifest[512];
    snprintf(archive, sizeof archive, "%s/psb.tar.xz", TMP);
    snprintf(folder, sizeof folder, "%s/psb_folder", TMP);
    snprintf(manifest, sizeof manifest, "%s/manifest_last.tar", TMP);
    const char *paths[] = {archive, folder, manifest};
    for (int p = 0; p < 3; p++) {
        int ok = 0;
        long n;
        for (n = 0; n < 3000 && !ok; n++) {
            tseg_layout_params params;
            tseg_layout_params_init(&params);
            if (p == 2) params.kind = TSEG_LAYOUT_MANIFEST;
            record r;
            memset(&r, 0, sizeof r);
            tseg_error err;
            tseg_error_clear(&err);
            tseg_alloc_fail_after(n);
            tseg_status rc = tseg_layout_read(paths[p], &params, on_model, &r, NULL, &err);
            tseg_alloc_fail_after(-1);
            if (rc == TSEG_OK) {
                ok = 1;
                CHECK_EQ(r.n, p == 2 ? 3 : 4);
            } else if (rc != TSEG_NOMEM) {
                CHECK_EQ(rc, TSEG_NOMEM);
                fprintf(stderr, "fail-after %ld: %s\n", n, err.msg);
            }
        }
        CHECK(ok);
        fprintf(stderr, "   %s: succeeded after %ld injected failures\n", paths[p], n - 1);
    }
}


int main(void)
{
    RUN(test_make_sources);
    RUN(test_corrupt_archive);
    RUN(test_callback_stop_and_collection);
    RUN(test_kind_names);
    RUN(test_alloc_failures);
    return check_report();
}
