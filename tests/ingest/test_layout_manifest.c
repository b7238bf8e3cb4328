/* Tests ingest/layout_manifest.c: manifests inside folders and archives (first or last),
   normalised paths, a manifest on disk, and malformed manifests naming their line. */
#define TMP TSEG_TEST_TMP "/layout_manifest_tmp"
#include "layout_util.h"

static void test_manifest(void)
{
    char folder[512], first[512], last[512];
    snprintf(folder, sizeof folder, "%s/manifest_folder", TMP);
    snprintf(first, sizeof first, "%s/manifest_first.tar.xz", TMP);
    snprintf(last, sizeof last, "%s/manifest_last.tar", TMP);
    CHECK_EQ(write_manifest_sources(folder, first, last), 0);
    const char *paths[] = {folder, first, last};
    for (int p = 0; p < 3; p++) {
        tseg_layout_params params;
        tseg_layout_params_init(&params);
        if (p == 2) params.kind = TSEG_LAYOUT_MANIFEST; /* manifest last: must be asked for */
        record r;
        memset(&r, 0, sizeof r);
        tseg_layout_summary sum;
        tseg_error err;
        tseg_error_clear(&err);
        tseg_status rc = tseg_layout_read(paths[p], &params, on_model, &r, &sum, &err);
        if (rc != TSEG_OK) fprintf(stderr, "%s: %s\n", paths[p], err.msg);
        CHECK_EQ(rc, TSEG_OK);
        CHECK_EQ(sum.kind, TSEG_LAYOUT_MANIFEST);
        CHECK_EQ(r.n, 3);
        int a = -1, b = -1, c = -1;
        for (int i = 0; i < r.n && i < 3; i++) {
            if (!strcmp(r.names[i], "a")) a = i;
            if (!strcmp(r.names[i], "b")) b = i;
            if (!strcmp(r.names[i], "c")) c = i;
        }
        CHECK(a >= 0 && b >= 0 && c >= 0);
        if (a < 0 || b < 0 || c < 0) continue;
        CHECK(!strcmp(r.categories[a], "Chair"));
        CHECK(!strcmp(r.categories[b], "(null)"));
        CHECK(!strcmp(r.categories[c], "Fourleg"));
        CHECK_EQ(r.n_segs[a], 2);
        CHECK(r.has_labels[a] && !r.has_labels[b]);
        CHECK(r.mesh_loaded[a]);
        CHECK(!strcmp(sum.root, "coll/"));
        CHECK_EQ(sum.n_skipped, 1); /* unlisted.off */
    }

    /* A manifest on disk, paths relative to the source root. */
    char disk[512];
    snprintf(disk, sizeof disk, "%s/outside.tsv", TMP);
    FILE *f = fopen(disk, "w");
    fputs("coll/meshes/c.off\tCup\n", f);
    fclose(f);
    tseg_layout_params params;
    tseg_layout_params_init(&params);
    params.manifest_path = disk;
    record r;
    memset(&r, 0, sizeof r);
    tseg_error err;
    CHECK_EQ(tseg_layout_read(first, &params, on_model, &r, NULL, &err), TSEG_OK);
    CHECK_EQ(r.n, 1);
    CHECK(!strcmp(r.names[0], "c") && !strcmp(r.categories[0], "Cup"));
}

static void test_manifest_errors(void)
{
    const char *bad[] = {
        "meshes/a.off\n",                         /* no category */
        "meshes/a.off\tCup\nmeshes/a.off\tCup\n", /* mesh twice */
        "meshes/a.off\tCup\tx.seg\tx.seg\n",      /* file twice */
        "meshes/a.off\tCup\ta.txt\tb.txt\n",      /* two labels files */
        "../a.off\tCup\n",                        /* leaves the root */
    };
    const char *expect[] = {"line 1", "line 2", "line 1", "second labels", "leaves the root"};
    for (int i = 0; i < 5; i++) {
        char folder[512];
        snprintf(folder, sizeof folder, "%s/bad_manifest_%d", TMP, i);
        remove_tree(folder);
        test_file fs[] = {{"manifest.tsv", bad[i], 0}, {"meshes/a.off", "OFF", 0}};
        CHECK_EQ(write_folder(folder, fs, 2), 0);
        record r;
        memset(&r, 0, sizeof r);
        tseg_error err;
        tseg_error_clear(&err);
        CHECK_EQ(tseg_layout_read(folder, NULL, on_model, &r, NULL, &err), TSEG_FORMAT);
        CHECK(strstr(err.msg, "manifest.tsv") != NULL);
        CHECK(strstr(err.msg, expect[i]) != NULL);
        if (!strstr(err.msg, expect[i])) fprintf(stderr, "got: %s\n", err.msg);
        CHECK_EQ(r.n, 0);
    }
    /* Nothing recognisable at all. */
    char folder[512];
    snprintf(folder, sizeof folder, "%s/nothing", TMP);
    remove_tree(folder);
    test_file fs[] = {{"notes.txt", "hello", 0}};
    CHECK_EQ(write_folder(folder, fs, 1), 0);
    record r;
    memset(&r, 0, sizeof r);
    tseg_error err;
    CHECK_EQ(tseg_layout_read(folder, NULL, on_model, &r, NULL, &err), TSEG_FORMAT);
    CHECK(strstr(err.msg, "no known collection layout") != NULL);
    tseg_layout_params params;
    tseg_layout_params_init(&params);
    params.kind = TSEG_LAYOUT_MANIFEST;
    CHECK_EQ(tseg_layout_read(folder, &params, on_model, &r, NULL, &err), TSEG_NOTFOUND);
}


int main(void)
{
    RUN(test_manifest);
    RUN(test_manifest_errors);
    return check_report();
}
