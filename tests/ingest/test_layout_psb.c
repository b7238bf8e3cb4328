/* Tests ingest/layout_psb.c: the PSB and labeled layouts from folders and archives
   (autodetection, categories from README or the built-in table, Spring exclusion, .seg order
   by k, early delivery of labeled models). */
#define TMP TSEG_TEST_TMP "/layout_psb_tmp"
#include "layout_util.h"

static void check_psb_record(const record *r, const tseg_layout_summary *sum)
{
    CHECK_EQ(r->n, 4);
    CHECK(!strcmp(r->names[0], "1") && !strcmp(r->names[1], "2") && !strcmp(r->names[2], "21") &&
          !strcmp(r->names[3], "401"));
    CHECK(!strcmp(r->categories[0], "Human") && !strcmp(r->categories[2], "Cup"));
    CHECK(!strcmp(r->categories[3], "(null)"));
    CHECK_EQ(r->n_segs[0], 4);
    CHECK(r->seg_k[0][0] == 0 && r->seg_k[0][1] == 1 && r->seg_k[0][2] == 2 &&
          r->seg_k[0][3] == 10);
    CHECK_EQ(r->n_segs[1], 1);
    CHECK_EQ(r->n_segs[3], 0);
    CHECK(r->mesh_loaded[0]);
    CHECK(!strcmp(r->first_mesh_text, "OFF 1"));
    CHECK_EQ(sum->kind, TSEG_LAYOUT_PSB);
    CHECK(!strcmp(sum->root, "P/"));
    CHECK_EQ(sum->n_models, 4);
    CHECK_EQ(sum->n_incomplete, 1);
    CHECK_EQ(sum->n_excluded, 1);
    CHECK_EQ(sum->n_uncategorized, 1);
    CHECK_EQ(sum->categories_from_readme, 1);
    CHECK_EQ(sum->n_entries, N_PSB);
    CHECK_EQ(sum->n_skipped, 3); /* P/README.txt, notes.txt, 4/5_0.seg */
}

static void test_psb(void)
{
    char archive[512], folder[512];
    snprintf(archive, sizeof archive, "%s/psb.tar.xz", TMP);
    snprintf(folder, sizeof folder, "%s/psb_folder", TMP);
    make_dirs(TMP);
    remove_tree(folder);
    CHECK_EQ(write_archive(archive, FMT_TAR_XZ, psb_files, N_PSB), 0);
    CHECK_EQ(write_folder(folder, psb_files, N_PSB), 0);
    const char *paths[] = {archive, folder};
    for (int p = 0; p < 2; p++) {
        record r;
        memset(&r, 0, sizeof r);
        tseg_layout_summary sum;
        tseg_error err;
        tseg_error_clear(&err);
        tseg_status rc = tseg_layout_read(paths[p], NULL, on_model, &r, &sum, &err);
        if (rc != TSEG_OK) fprintf(stderr, "%s\n", err.msg);
        CHECK_EQ(rc, TSEG_OK);
        check_psb_record(&r, &sum);
    }

    /* Spring kept on request; segs named but not loaded. */
    tseg_layout_params params;
    tseg_layout_params_init(&params);
    params.include_excluded = 1;
    params.load_segs = 0;
    params.kind = TSEG_LAYOUT_PSB;
    record r;
    memset(&r, 0, sizeof r);
    tseg_error err;
    CHECK_EQ(tseg_layout_read(archive, &params, on_model, &r, NULL, &err), TSEG_OK);
    CHECK_EQ(r.n, 5);
    CHECK(!strcmp(r.names[3], "265") && !strcmp(r.categories[3], "Spring"));
    CHECK(r.n_segs[0] == 4 && !r.segs_loaded[0]);
    CHECK(r.mesh_loaded[0]);

    /* Without data/README.txt the built-in table applies (21 is Cup there too; 2 Human). */
    char no_readme[512];
    snprintf(no_readme, sizeof no_readme, "%s/psb_noreadme.tar.gz", TMP);
    CHECK_EQ(write_archive(no_readme, FMT_TAR_GZ, psb_files, N_PSB - 1), 0);
    memset(&r, 0, sizeof r);
    tseg_layout_summary sum;
    CHECK_EQ(tseg_layout_read(no_readme, NULL, on_model, &r, &sum, &err), TSEG_OK);
    CHECK_EQ(sum.categories_from_readme, 0);
    CHECK_EQ(r.n, 4);
    CHECK(!strcmp(r.categories[1], "Human") && !strcmp(r.categories[2], "Cup"));
}

static void test_readme_overrides_table(void)
{
    /* A README that puts 2 into "Vase" proves it is parsed rather than ignored. */
    const test_file fs[] = {
        {"data/off/2.off", "OFF", 0},
        {"data/seg/Benchmark/2/2_0.seg", "0\n", 0},
        {"data/README.txt", "   1 -  1  Human\n   2 -  3  vase\n", 0},
    };
    char path[512];
    snprintf(path, sizeof path, "%s/readme.zip", TMP);
    CHECK_EQ(write_archive(path, FMT_ZIP, fs, 3), 0);
    record r;
    memset(&r, 0, sizeof r);
    tseg_layout_summary sum;
    tseg_error err;
    CHECK_EQ(tseg_layout_read(path, NULL, on_model, &r, &sum, &err), TSEG_OK);
    CHECK_EQ(r.n, 1);
    CHECK(!strcmp(r.categories[0], "Vase")); /* canonical spelling */
    CHECK(!strcmp(sum.root, ""));
}

static void test_labeled(void)
{
    const test_file fs[] = {
        {"L/Hand/181.off", "OFF 181", 0},
        {"L/FourLeg/381_labels.txt", "leg\n1\n", 0},
        {"L/Hand/181_labels.txt", "hand\n1\n", 0},
        {"L/FourLeg/381.off", "OFF 381", 0},
        {"L/Hand/182.off", "OFF 182", 0},
        {"L/Hand/183_labels.txt", "hand\n1\n", 0},
        {"L/readme.md", "skip me", 0},
    };
    char archive[512], folder[512];
    snprintf(archive, sizeof archive, "%s/labeled.tar.gz", TMP);
    snprintf(folder, sizeof folder, "%s/labeled_folder", TMP);
    remove_tree(folder);
    CHECK_EQ(write_archive(archive, FMT_TAR_GZ, fs, 7), 0);
    CHECK_EQ(write_folder(folder, fs, 7), 0);
    for (int p = 0; p < 2; p++) {
        record r;
        memset(&r, 0, sizeof r);
        tseg_layout_summary sum;
        tseg_error err;
        CHECK_EQ(tseg_layout_read(p ? folder : archive, NULL, on_model, &r, &sum, &err),
                 TSEG_OK);
        CHECK_EQ(sum.kind, TSEG_LAYOUT_LABELED);
        CHECK_EQ(r.n, 3);
        if (p == 0) {
            /* Archive: delivered as soon as a pair is complete, the unpaired mesh at the end. */
            CHECK(!strcmp(r.names[0], "181") && !strcmp(r.names[1], "381") &&
                  !strcmp(r.names[2], "182"));
            CHECK(!strcmp(r.categories[1], "Fourleg"));
            CHECK(r.has_labels[0] && r.has_labels[1] && !r.has_labels[2]);
        } else {
            /* Folder walk is sorted: FourLeg/381 completes first. */
            CHECK(!strcmp(r.names[0], "381") && !strcmp(r.categories[0], "Fourleg"));
        }
        CHECK(r.mesh_loaded[0]);
        CHECK_EQ(sum.n_incomplete, 1); /* 183 has labels but no mesh */
        CHECK(!strcmp(sum.root, "L/"));
    }
}


int main(void)
{
    RUN(test_psb);
    RUN(test_readme_overrides_table);
    RUN(test_labeled);
    return check_report();
}
