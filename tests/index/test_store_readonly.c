/*
 * Tests the read-only open of index/store.c (TSEG_STORE_READONLY) and nn.c's index in that
 * mode: a database copied into a folder made read-only (chmod 555) reads, and nothing appears
 * beside it (no -wal, -shm, .flann, .flann.stamp), which holds even when the tests run as root
 * (chmod does not stop root); writes are refused; a saved index is loaded; a database with a
 * write-ahead log still shows the log's rows; paths that need URI escaping work.
 */
#include "check.h"
#include "store_fixture.h"
#include "tseg_index.h"
#include "tseg_mesh.h"

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* Copy file src to dst. 0 on success. */
static int copy_file(const char *src, const char *dst)
{
    FILE *in = fopen(src, "rb"), *out = in ? fopen(dst, "wb") : NULL;
    if (!in || !out) {
        if (in) fclose(in);
        return -1;
    }
    char buf[65536];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, in)) > 0) fwrite(buf, 1, n, out);
    fclose(in);
    return fclose(out) == 0 ? 0 : -1;
}

/* Number of entries in dir besides "." and "..". */
static int count_entries(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d) return -1;
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)))
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) n++;
    closedir(d);
    return n;
}

/* Make dir (fresh) holding a copy of the fixture database as dir/name. */
static void make_readonly_copy(const char *dir, const char *name, char *out_path, size_t size)
{
    char cmd[1400];
    snprintf(cmd, sizeof cmd, "chmod -R u+w '%s' 2>/dev/null; rm -rf '%s'", dir, dir);
    CHECK_EQ(system(cmd), 0);
    CHECK_EQ(mkdir(dir, 0755), 0);
    snprintf(out_path, size, "%s/%s", dir, name);
    CHECK_EQ(copy_file(db_path, out_path), 0);
    CHECK_EQ(chmod(dir, 0555), 0);
}

static void test_readonly_folder(void)
{
    fixture fx;
    if (!fixture_shapes(&fx, "store_ro_src.db")) return;
    fixture_segmentations(&fx);
    fixture_close(&fx); /* the last connection: SQLite checkpoints and removes -wal, -shm */

    const char *dirs[] = {"store_ro_dir", "store ro dir?#%x"};
    for (int d = 0; d < 2; d++) {
        char dir[600], path[1200];
        snprintf(dir, sizeof dir, "%s/%s", TSEG_TEST_TMP, dirs[d]);
        make_readonly_copy(dir, "copy.db", path, sizeof path);
        tseg_error err;
        tseg_error_clear(&err);
        tseg_store *store = NULL;
        CHECK_EQ(tseg_store_open(path, TSEG_STORE_READONLY, &store, &err), TSEG_OK);
        if (!store) {
            fprintf(stderr, "%s\n", err.msg);
            continue;
        }
        CHECK_EQ(tseg_store_is_readonly(store), 1);
        tseg_shape_list list = {0, NULL};
        CHECK_EQ(tseg_store_list_shapes(store, &list, &err), TSEG_OK);
        CHECK_EQ(list.n, 2);
        tseg_shape_list_free(&list);
        tseg_store_summary sum;
        CHECK_EQ(tseg_store_summarize(store, &sum, &err), TSEG_OK);
        CHECK_EQ(sum.n_segmentations, 2);
        tseg_store_summary_free(&sum);
        tseg_nn_index *index = NULL;
        CHECK_EQ(tseg_nn_index_open(store, NULL, &index, &err), TSEG_OK);
        CHECK_EQ(tseg_nn_index_size(index), 2);
        CHECK_EQ(tseg_nn_index_was_loaded(index), 0);
        double sig[256];
        for (int i = 0; i < 256; i++) sig[i] = i / 32640.0;
        int64_t ids[2];
        double dists[2];
        int32_t n = 0;
        CHECK_EQ(tseg_nn_index_query(index, sig, 2, 0, ids, dists, &n, &err), TSEG_OK);
        CHECK_EQ(n, 2);
        CHECK_NEAR(dists[0], 0, 1e-12);
        /* Writes are refused with SQLite's reason. */
        int64_t coll = 0;
        CHECK_EQ(tseg_store_collection(store, "new", NULL, &coll, &err), TSEG_DB);
        CHECK(strstr(err.msg, "readonly") != NULL);
        /* Nothing beside the database, also while it is open. */
        CHECK_EQ(count_entries(dir), 1);
        tseg_nn_index_destroy(index);
        tseg_store_close(store);
        CHECK_EQ(count_entries(dir), 1);
        chmod(dir, 0755);
    }
}

/* A read-only store loads a matching index file saved by a read-write one. */
static void test_loads_saved_index(void)
{
    fixture fx;
    if (!fixture_shapes(&fx, "store_ro_index.db")) return;
    tseg_error err;
    tseg_nn_index *index = NULL;
    CHECK_EQ(tseg_nn_index_open(fx.store, NULL, &index, &err), TSEG_OK); /* builds, saves */
    tseg_nn_index_destroy(index);
    fixture_close(&fx);
    tseg_store *store = NULL;
    CHECK_EQ(tseg_store_open(db_path, TSEG_STORE_READONLY, &store, &err), TSEG_OK);
    index = NULL;
    CHECK_EQ(tseg_nn_index_open(store, NULL, &index, &err), TSEG_OK);
    CHECK_EQ(tseg_nn_index_was_loaded(index), 1);
    tseg_nn_index_destroy(index);
    tseg_store_close(store);
}

/* With a write-ahead log beside it (a writer is open), a read-only store reads through it. */
static void test_reads_the_log(void)
{
    fixture fx;
    if (!fixture_shapes(&fx, "store_ro_wal.db")) return;
    tseg_error err;
    tseg_store *ro = NULL;
    /* The writer still holds the database open: its rows are in the log. */
    char wal[600];
    snprintf(wal, sizeof wal, "%s-wal", db_path);
    CHECK(access(wal, F_OK) == 0);
    CHECK_EQ(tseg_store_open(db_path, TSEG_STORE_READONLY, &ro, &err), TSEG_OK);
    tseg_shape_list list = {0, NULL};
    CHECK_EQ(tseg_store_list_shapes(ro, &list, &err), TSEG_OK);
    CHECK_EQ(list.n, 2);
    tseg_shape_list_free(&list);
    tseg_store_close(ro);
    fixture_close(&fx);
}

static void test_missing(void)
{
    tseg_error err;
    tseg_store *store = NULL;
    char path[600];
    snprintf(path, sizeof path, "%s/store_ro_missing.db", TSEG_TEST_TMP);
    remove(path);
    CHECK_EQ(tseg_store_open(path, TSEG_STORE_READONLY, &store, &err), TSEG_IO);
    CHECK(store == NULL);
    CHECK(strstr(err.msg, "store_ro_missing.db") != NULL);
    CHECK(strstr(err.msg, "No such file") != NULL);
    CHECK(access(path, F_OK) != 0);
    CHECK_EQ(tseg_store_open(path, (tseg_store_mode)7, &store, &err), TSEG_INVAL);
}

int main(void)
{
    RUN(test_readonly_folder);
    RUN(test_loads_saved_index);
    RUN(test_reads_the_log);
    RUN(test_missing);
    return check_report();
}
