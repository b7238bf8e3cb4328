/*
 * layout_util.h - test helpers for tests/ingest/test_layout*.c: a callback that records what
 * the layout delivered, and small PSB and manifest collections written as archives and
 * folders. Define TMP (a folder of the test's own) before including it.
 */
#ifndef TSEG_TESTS_LAYOUT_UTIL_H
#define TSEG_TESTS_LAYOUT_UTIL_H

#include "archive_util.h"
#include "check.h"
#include "tseg_source.h"

#include <string.h>

/* What the callback saw. */
typedef struct record {
    int n;
    char names[32][32];
    char categories[32][32];
    int n_segs[32];
    int seg_k[32][8];
    int has_labels[32];
    int mesh_loaded[32];
    int segs_loaded[32];
    char first_mesh_text[64];
    int stop_after; /* return TSEG_CANCELED after this many models (0 = never) */
} record;

static tseg_status on_model(void *user, tseg_model *model, tseg_error *err)
{
    record *r = user;
    if (r->n < 32) {
        int i = r->n;
        snprintf(r->names[i], 32, "%s", model->name);
        snprintf(r->categories[i], 32, "%s", model->category ? model->category : "(null)");
        r->n_segs[i] = model->n_segs;
        for (int k = 0; k < model->n_segs && k < 8; k++) r->seg_k[i][k] = model->seg_k[k];
        r->has_labels[i] = model->labels.name != NULL;
        r->mesh_loaded[i] = model->mesh.data != NULL && model->mesh.data[model->mesh.size] == 0;
        r->segs_loaded[i] = model->n_segs > 0 && model->segs[0].data != NULL;
        if (i == 0 && model->mesh.data)
            snprintf(r->first_mesh_text, sizeof r->first_mesh_text, "%s",
                     (const char *)model->mesh.data);
    }
    r->n++;
    /* Steal the mesh buffer to exercise the ownership rule. */
    tseg_free(model->mesh.data);
    model->mesh.data = NULL;
    if (r->stop_after && r->n >= r->stop_after)
        return tseg_error_set(err, TSEG_CANCELED, "stopped by the test");
    return TSEG_OK;
}

static const char psb_readme[] = "./off\n380 mesh models\n"
                                 "They belong to 19 categories:\n"
                                 "     1 -  20  Human\n"
                                 "    21 -  40  Cup\n"
                                 "  (261 - 280) Spring (excluded from our study)\n";

static const test_file psb_files[] = {
    {"P/README.txt", "top-level readme, not the category table", 0},
    {"P/data/off/21.off", "OFF 21", 0},
    {"P/data/off/1.off", "OFF 1", 0},
    {"P/data/off/2.off", "OFF 2", 0},
    {"P/data/off/265.off", "OFF 265", 0},
    {"P/data/off/401.off", "OFF 401", 0},
    {"P/data/seg/Benchmark/1/1_10.seg", "0\n", 0},
    {"P/data/seg/Benchmark/1/1_2.seg", "0\n", 0},
    {"P/data/seg/Benchmark/1/1_0.seg", "0\n", 0},
    {"P/data/seg/Benchmark/1/notes.txt", "stray", 0},
    {"P/data/seg/Benchmark/1/1_1.seg", "0\n", 0},
    {"P/data/seg/Benchmark/2/2_0.seg", "0\n", 0},
    {"P/data/seg/Benchmark/3/3_0.seg", "0\n", 0},     /* no mesh: incomplete */
    {"P/data/seg/Benchmark/265/265_0.seg", "0\n", 0}, /* Spring: excluded */
    {"P/data/seg/Benchmark/21/21_0.seg", "0\n", 0},
    {"P/data/seg/Benchmark/4/5_0.seg", "0\n", 0}, /* id does not match its folder */
    {"P/data/README.txt", psb_readme, 0},
};
#define N_PSB ((int)(sizeof psb_files / sizeof psb_files[0]))

/* The manifest collection: three models (a with two .seg files and labels, b, c). */
static const char manifest_text[] =
    "# mesh\tcategory\tfiles\n"
    "\n"
    "meshes/a.off\tChair\tsegs/a_1.seg\tsegs/a_0.seg\tlabels/a.txt\n"
    "./meshes/../meshes/b.off\t-\r\n"
    "meshes/c.off\tfourleg\tsegs/c_0.seg\n";
static const test_file manifest_files[] = {
    {"coll/manifest.tsv", manifest_text, 0},
    {"coll/meshes/a.off", "OFF a", 0},
    {"coll/segs/a_0.seg", "0\n", 0},
    {"coll/segs/a_1.seg", "1\n", 0},
    {"coll/labels/a.txt", "x\n1\n", 0},
    {"coll/meshes/b.off", "OFF b", 0},
    {"coll/meshes/c.off", "OFF c", 0},
    {"coll/unlisted.off", "OFF u", 0},
};

/* TMP/psb.tar.xz and TMP/psb_folder from psb_files. 0 on success. */
static int write_psb_sources(const char *archive, const char *folder)
{
    make_dirs(TMP);
    remove_tree(folder);
    if (write_archive(archive, FMT_TAR_XZ, psb_files, N_PSB) != 0) return -1;
    return write_folder(folder, psb_files, N_PSB);
}

/* The manifest collection as a folder, an archive with the manifest first (tar.xz) and one
   with the manifest last (tar). 0 on success. */
static int write_manifest_sources(const char *folder, const char *first, const char *last)
{
    make_dirs(TMP);
    remove_tree(folder);
    if (write_folder(folder, manifest_files, 8) != 0) return -1;
    if (write_archive(first, FMT_TAR_XZ, manifest_files, 8) != 0) return -1;
    test_file reordered[8];
    for (int i = 0; i < 7; i++) reordered[i] = manifest_files[i + 1];
    reordered[7] = manifest_files[0];
    return write_archive(last, FMT_TAR, reordered, 8);
}

#endif /* TSEG_TESTS_LAYOUT_UTIL_H */
