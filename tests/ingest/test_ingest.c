/*
 * test_ingest.c - ingest/ingest.c: a synthetic manifest collection (with bad entries) goes in
 * once with every bad entry reported by name, re-running changes nothing, a second collection
 * of the same meshes only attaches its labels, and `transeg ingest` killed with SIGKILL at
 * random moments always leaves only complete shapes, after which a re-run completes the
 * database. Concurrency: two `transeg ingest` of one source into one database both succeed
 * and store every shape once; a shape another writer stores while it is being described
 * counts as already stored; a write lock held by another connection is waited on and
 * retried per shape, and a wait that runs out keeps the shapes already committed; an ingest
 * started while another process holds the write lock for 40 s (slow) stores every shape.
 * max_faces refuses meshes over the limit by name.
 */
#include "check.h"
#include "tseg_describe.h"
#include "tseg_index.h"
#include "tseg_ingest.h"
#include "tseg_mesh.h"

#include <errno.h>
#include <pthread.h>
#include <sqlite3.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#define N_GOOD 16

static char dir[512];

static void path_of(char *out, size_t size, const char *name)
{
    snprintf(out, size, "%s/%s", dir, name);
}

static void remove_db(const char *db)
{
    const char *sfx[] = {"", "-wal", "-shm", ".flann", ".flann.stamp"};
    char p[700];
    for (int i = 0; i < 5; i++) {
        snprintf(p, sizeof p, "%s%s", db, sfx[i]);
        remove(p);
    }
}

static void write_seg(const char *name, const int32_t *seg, int32_t n)
{
    char p[700];
    path_of(p, sizeof p, name);
    FILE *f = fopen(p, "w");
    for (int32_t i = 0; i < n; i++) fprintf(f, "%d\n", seg[i]);
    fclose(f);
}

/* Labeled-PSB labels file: label line, then 1-based faces. skip_face >= 0 leaves one out. */
static void write_labels(const char *name, const int32_t *seg, int32_t n, int32_t skip_face)
{
    static const char *const names[3] = {"body", "arm", "leg"};
    char p[700];
    path_of(p, sizeof p, name);
    FILE *f = fopen(p, "w");
    for (int l = 0; l < 3; l++) {
        fprintf(f, "%s\n", names[l]);
        for (int32_t i = 0; i < n; i++)
            if (seg[i] == l && i != skip_face) fprintf(f, "%d ", i + 1);
        fprintf(f, "\n");
    }
    fclose(f);
}

/* Write the collection: N_GOOD stars (2 .seg + labels each) plus bad entries. Two
   manifests: "segs.tsv" (meshes + .seg files) and "labels.tsv" (the same meshes + labels),
   and "all.tsv" with everything, in TSEG_TEST_TMP/subdir. */
static void write_collection(const char *subdir)
{
    snprintf(dir, sizeof dir, "%s/%s", TSEG_TEST_TMP, subdir);
    mkdir(dir, 0755);
    char p[700];
    path_of(p, sizeof p, "segs.tsv");
    FILE *segs = fopen(p, "w");
    path_of(p, sizeof p, "labels.tsv");
    FILE *labels = fopen(p, "w");
    path_of(p, sizeof p, "all.tsv");
    FILE *all = fopen(p, "w");
    path_of(p, sizeof p, "good.tsv");
    FILE *good = fopen(p, "w");
    fprintf(all, "# synthetic collection for test_ingest\n");
    for (int i = 0; i < N_GOOD; i++) {
        tseg_mesh m = {0};
        int32_t *arm = NULL;
        double dirs[9] = {1, 0, 0, -0.5, 0.8, 0.1, -0.4, -0.7, 0.3};
        double len[3] = {0.8 + 0.05 * i, 1.0, 0.6 + 0.03 * i};
        int n_arms = 2 + i % 2;
        CHECK_EQ(tseg_shape_star(3, n_arms, dirs, len, 6.0, 0.1, &m, &arm), TSEG_OK);
        char name[64], rel[128];
        snprintf(name, sizeof name, "star%02d", i);
        snprintf(rel, sizeof rel, "%s.off", name);
        path_of(p, sizeof p, rel);
        tseg_error err;
        CHECK_EQ(tseg_mesh_save_off(&m, p, &err), TSEG_OK);
        int32_t *seg0 = malloc(sizeof *seg0 * (size_t)m.n_faces);
        int32_t *seg1 = malloc(sizeof *seg1 * (size_t)m.n_faces);
        for (int32_t f = 0; f < m.n_faces; f++) {
            seg0[f] = arm[f] + 1;          /* body 0, arms 1.. */
            seg1[f] = arm[f] < 0 ? 0 : 1;  /* body vs all arms */
        }
        char s0[96], s1[96], lab[96];
        snprintf(s0, sizeof s0, "%s_0.seg", name);
        snprintf(s1, sizeof s1, "%s_1.seg", name);
        snprintf(lab, sizeof lab, "%s_labels.txt", name);
        /* bad entries: star03_1.seg is one line short; star05's labels miss a face */
        write_seg(s0, seg0, m.n_faces);
        write_seg(s1, seg1, i == 3 ? m.n_faces - 1 : m.n_faces);
        for (int32_t f = 0; f < m.n_faces; f++) seg1[f] = arm[f] < 0 ? 0 : (arm[f] == 0 ? 1 : 2);
        write_labels(lab, seg1, m.n_faces, i == 5 ? 7 : -1);
        fprintf(segs, "%s\tStar%d\t%s\t%s\n", rel, n_arms, s0, s1);
        fprintf(labels, "%s\tStar%d\t%s\n", rel, n_arms, lab);
        fprintf(all, "%s\tStar%d\t%s\t%s\t%s\n", rel, n_arms, s0, s1, lab);
        fprintf(good, "%s\tStar%d\t%s\n", rel, n_arms, s0);
        free(seg0);
        free(seg1);
        tseg_free(arm);
        tseg_mesh_free(&m);
    }
    /* an unreadable mesh, and a second model named star01 (duplicate id) */
    path_of(p, sizeof p, "broken.off");
    FILE *f = fopen(p, "w");
    fprintf(f, "OFF\n4 2 0\n0 0 0\n1 0 0\n");
    fclose(f);
    fprintf(all, "broken.off\tStar2\n");
    mkdir((path_of(p, sizeof p, "zdup"), p), 0755);
    tseg_mesh box = {0};
    CHECK_EQ(tseg_shape_box(1, 1, 1, 2, &box), TSEG_OK);
    tseg_error err;
    path_of(p, sizeof p, "zdup/star01.off");
    CHECK_EQ(tseg_mesh_save_off(&box, p, &err), TSEG_OK);
    tseg_mesh_free(&box);
    fprintf(all, "zdup/star01.off\tBox\n");
    fclose(segs);
    fclose(labels);
    fclose(all);
    fclose(good);
}

/* Every stored shape is complete: its segmentations are exactly the good ones of the
   manifest, each with all its segments and descriptors. Returns the number of shapes. */
static int64_t check_complete(const char *db, int expect_labels)
{
    tseg_error err;
    tseg_store *store = NULL;
    if (tseg_store_open(db, 0, &store, &err) != TSEG_OK) return 0; /* killed before creating */
    tseg_shape_list list;
    CHECK_EQ(tseg_store_list_shapes(store, &list, &err), TSEG_OK);
    for (int64_t i = 0; i < list.n; i++) {
        const tseg_shape_info *s = &list.shapes[i];
        int index = atoi(s->name + 4);
        int expected = (index == 3 ? 1 : 2) + (expect_labels && index != 5 ? 1 : 0);
        tseg_segmentation_info *segs = NULL;
        int32_t n_segs = 0;
        CHECK_EQ(tseg_store_list_segmentations(store, s->id, &segs, &n_segs, &err), TSEG_OK);
        if (n_segs != expected)
            fprintf(stderr, "shape %s has %d segmentations, expected %d\n", s->name, n_segs,
                    expected);
        CHECK_EQ(n_segs, expected);
        int64_t total_segments = 0;
        for (int32_t g = 0; g < n_segs; g++) {
            int32_t *fs = NULL, nf = 0;
            CHECK_EQ(tseg_store_load_face_segments(store, segs[g].id, &fs, &nf, &err), TSEG_OK);
            CHECK_EQ(nf, s->n_faces);
            tseg_free(fs);
            total_segments += segs[g].n_segments;
        }
        tseg_segment_set set;
        CHECK_EQ(tseg_store_load_segments(store, &s->id, 1, 0, &set, &err), TSEG_OK);
        CHECK_EQ(set.n, total_segments);
        tseg_segment_set_free(&set);
        tseg_free(segs);
        int64_t *ids = NULL;
        (void)ids;
    }
    int64_t *ids = NULL;
    double *sigs = NULL;
    int64_t n_sigs = 0;
    int32_t dims = 0;
    CHECK_EQ(tseg_store_load_signatures(store, &ids, &sigs, &n_sigs, &dims, &err), TSEG_OK);
    CHECK_EQ(n_sigs, list.n);
    tseg_free(ids);
    tseg_free(sigs);
    int64_t n = list.n;
    tseg_shape_list_free(&list);
    tseg_store_close(store);
    return n;
}

static void test_ingest_and_reingest(void)
{
    char db[700], src[700];
    snprintf(db, sizeof db, "%s/ingest_api.db", TSEG_TEST_TMP);
    remove_db(db);
    tseg_error err;
    tseg_store *store = NULL;
    CHECK_EQ(tseg_store_open(db, 1, &store, &err), TSEG_OK);
    if (!store) return;
    tseg_ingest_params params;
    tseg_ingest_params_init(&params);
    tseg_ingest_summary sum;

    /* First the .seg files only. */
    path_of(src, sizeof src, "segs.tsv");
    CHECK_EQ(tseg_ingest_run(store, src, &params, &sum, &err), TSEG_OK);
    CHECK_EQ(sum.n_models, N_GOOD);
    CHECK_EQ(sum.n_shapes_added, N_GOOD);
    CHECK_EQ(sum.n_segmentations_added, 2 * N_GOOD - 1);
    CHECK_EQ(sum.n_boundary_stats_added, 2 * N_GOOD - 1);
    CHECK_EQ(sum.n_skipped, 1);
    if (sum.n_skipped == 1) {
        CHECK(strstr(sum.skipped[0].entry, "star03_1.seg") != NULL);
        CHECK_EQ(sum.skipped[0].status, TSEG_FORMAT);
    }
    tseg_ingest_summary_free(&sum);

    /* The same again: nothing changes, nothing is described. */
    CHECK_EQ(tseg_ingest_run(store, src, &params, &sum, &err), TSEG_OK);
    CHECK_EQ(sum.n_shapes_added, 0);
    CHECK_EQ(sum.n_shapes_existing, N_GOOD);
    CHECK_EQ(sum.n_segmentations_added, 0);
    CHECK_EQ(sum.n_segmentations_existing, 2 * N_GOOD - 1);
    CHECK_EQ(sum.n_shapes_described, 1); /* only star03, whose bad .seg is retried */
    CHECK_EQ(sum.n_contexts_reused, 1);  /* from the fields the first run stored */
    CHECK_EQ(sum.n_boundary_stats_added, 0);
    tseg_ingest_summary_free(&sum);

    /* A database from before migration 003 has no boundary statistics: the same source
       again adds them to the stored segmentations without adding segmentations. */
    {
        sqlite3 *raw = NULL;
        CHECK_EQ(sqlite3_open(db, &raw), SQLITE_OK);
        CHECK_EQ(sqlite3_exec(raw, "DELETE FROM boundary_stats", NULL, NULL, NULL), SQLITE_OK);
        sqlite3_close(raw);
        CHECK_EQ(tseg_ingest_run(store, src, &params, &sum, &err), TSEG_OK);
        CHECK_EQ(sum.n_segmentations_added, 0);
        CHECK_EQ(sum.n_segments_added, 0);
        CHECK_EQ(sum.n_boundary_stats_added, 2 * N_GOOD - 1);
        CHECK_EQ(sum.n_contexts_reused, N_GOOD);
        tseg_ingest_summary_free(&sum);
        CHECK_EQ(tseg_ingest_run(store, src, &params, &sum, &err), TSEG_OK);
        CHECK_EQ(sum.n_boundary_stats_added, 0);
        tseg_ingest_summary_free(&sum);
    }

    /* The labels of the same meshes attach to the stored shapes. */
    path_of(src, sizeof src, "labels.tsv");
    CHECK_EQ(tseg_ingest_run(store, src, &params, &sum, &err), TSEG_OK);
    CHECK_EQ(sum.n_shapes_added, 0);
    CHECK_EQ(sum.n_shapes_existing, N_GOOD);
    CHECK_EQ(sum.n_segmentations_added, N_GOOD - 1);
    CHECK_EQ(sum.n_contexts_reused, N_GOOD);
    CHECK_EQ(sum.n_skipped, 1);
    if (sum.n_skipped == 1) CHECK(strstr(sum.skipped[0].entry, "star05_labels.txt") != NULL);
    tseg_ingest_summary_free(&sum);

    /* Everything at once on top: the broken mesh and the duplicate name are skipped. */
    path_of(src, sizeof src, "all.tsv");
    CHECK_EQ(tseg_ingest_run(store, src, &params, &sum, &err), TSEG_OK);
    CHECK_EQ(sum.n_shapes_added, 0);
    CHECK_EQ(sum.n_segmentations_added, 0);
    CHECK_EQ(sum.n_skipped, 4);
    int saw_broken = 0, saw_dup = 0;
    for (int32_t i = 0; i < sum.n_skipped; i++) {
        saw_broken += strstr(sum.skipped[i].entry, "broken.off") != NULL;
        saw_dup += strstr(sum.skipped[i].entry, "zdup/star01.off") != NULL &&
                   strstr(sum.skipped[i].reason, "duplicate") != NULL;
    }
    CHECK_EQ(saw_broken, 1);
    CHECK_EQ(saw_dup, 1);
    tseg_ingest_summary_free(&sum);

    tseg_store_summary info;
    CHECK_EQ(tseg_store_summarize(store, &info, &err), TSEG_OK);
    CHECK_EQ(info.n_shapes, N_GOOD);
    CHECK_EQ(info.n_segmentations, 3 * N_GOOD - 2);
    CHECK_EQ(info.n_labels, 3);
    tseg_store_summary_free(&info);
    tseg_store_close(store);
    CHECK_EQ(check_complete(db, 1), N_GOOD);

    /* Missing source: an error, not a skip. */
    CHECK_EQ(tseg_store_open(db, 1, &store, &err), TSEG_OK);
    path_of(src, sizeof src, "no-such-dir");
    CHECK(tseg_ingest_run(store, src, &params, &sum, &err) != TSEG_OK);
    tseg_ingest_summary_free(&sum);
    tseg_store_close(store);
}

static pid_t spawn_ingest(const char *db, const char *src)
{
    pid_t pid = fork();
    if (pid == 0) {
        if (!freopen("/dev/null", "w", stdout) || !freopen("/dev/null", "w", stderr)) _exit(126);
        execl(TSEG_BINARY, TSEG_BINARY, "ingest", "-q", db, src, (char *)NULL);
        _exit(127);
    }
    return pid;
}

/* Run `transeg ingest` to completion; returns its exit status. */
static int run_ingest(const char *db, const char *src)
{
    pid_t pid = spawn_ingest(db, src);
    int status = 0;
    waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

static void test_kill(void)
{
    if (access(TSEG_BINARY, X_OK) != 0) {
        fprintf(stderr, "SKIPPED kill test: %s is not built\n", TSEG_BINARY);
        return;
    }
    char db[700], src[700];
    snprintf(db, sizeof db, "%s/ingest_kill.db", TSEG_TEST_TMP);
    path_of(src, sizeof src, "all.tsv");
    /* How long does a whole run take? Kills land anywhere inside it. */
    remove_db(db);
    double t0 = tseg_time_now();
    CHECK_EQ(run_ingest(db, src), 3); /* partial: the bad entries */
    double full = tseg_time_now() - t0;
    CHECK_EQ(check_complete(db, 1), N_GOOD);
    fprintf(stderr, "full ingest %.2f s\n", full);

    tseg_rng rng;
    tseg_rng_seed(&rng, (uint64_t)time(NULL));
    int64_t last = 0;
    for (int k = 0; k < 10; k++) {
        /* Even kills start from an empty database (any moment of a first ingest), odd ones
           resume the previous killed run (any moment of a re-run). */
        if (k % 2 == 0) {
            remove_db(db);
            last = 0;
        }
        pid_t pid = spawn_ingest(db, src);
        double delay = full * tseg_rng_uniform(&rng) * 0.9;
        struct timespec ts = {(time_t)delay, (long)((delay - (double)(time_t)delay) * 1e9)};
        nanosleep(&ts, NULL);
        kill(pid, SIGKILL);
        int status = 0;
        waitpid(pid, &status, 0);
        int64_t n = check_complete(db, 1);
        fprintf(stderr, "kill %d after %.3f s: %lld complete shapes\n", k, delay,
                (long long)n);
        CHECK(n >= last); /* each run resumes; nothing committed is lost */
        last = n;
    }
    CHECK_EQ(run_ingest(db, src), 3);
    CHECK_EQ(check_complete(db, 1), N_GOOD);
    /* And once more: nothing to add, still partial for the same bad entries. */
    CHECK_EQ(run_ingest(db, src), 3);
    CHECK_EQ(check_complete(db, 1), N_GOOD);
}

/* Fail the Nth allocation of the calling thread (the reader, mesh parsing, the store writes
   and the job bookkeeping; workers allocate on their own threads): every failure is a clean
   TSEG_NOMEM that leaves only complete shapes, and eventually the run succeeds. */
static void test_alloc_failures(void)
{
    char small[512], db[700], p[1024];
    snprintf(small, sizeof small, "%s/ingest_small", TSEG_TEST_TMP);
    mkdir(small, 0755);
    snprintf(p, sizeof p, "%s/manifest.tsv", small);
    FILE *mf = fopen(p, "w");
    for (int i = 0; i < 2; i++) {
        tseg_mesh m = {0};
        tseg_error err;
        int32_t *arm = NULL;
        double dirs[3] = {1, 0, 0}, len[1] = {1.0};
        CHECK_EQ(tseg_shape_star(2, 1, dirs, len, 4.0, 0.1, &m, &arm), TSEG_OK);
        snprintf(p, sizeof p, "%s/s%d.off", small, i);
        if (i) m.vertices[0] += 0.01;
        CHECK_EQ(tseg_mesh_save_off(&m, p, &err), TSEG_OK);
        snprintf(p, sizeof p, "%s/s%d_0.seg", small, i);
        FILE *f = fopen(p, "w");
        for (int32_t k = 0; k < m.n_faces; k++) fprintf(f, "%d\n", arm[k] + 1);
        fclose(f);
        fprintf(mf, "s%d.off\tStar\ts%d_0.seg\n", i, i);
        tseg_free(arm);
        tseg_mesh_free(&m);
    }
    fclose(mf);
    snprintf(p, sizeof p, "%s/manifest.tsv", small);
    snprintf(db, sizeof db, "%s/ingest_alloc.db", TSEG_TEST_TMP);
    tseg_ingest_params params;
    tseg_ingest_params_init(&params);
    params.n_threads = 1;
    int failures = 0, succeeded = 0, bad_status = 0;
    for (long n = 0; n < 5000 && !succeeded; n++) {
        tseg_error err;
        tseg_store *store = NULL;
        remove_db(db);
        CHECK_EQ(tseg_store_open(db, 1, &store, &err), TSEG_OK);
        if (!store) return;
        tseg_ingest_summary sum;
        tseg_alloc_fail_after(n);
        tseg_status st = tseg_ingest_run(store, p, &params, &sum, &err);
        tseg_alloc_fail_after(-1);
        tseg_ingest_summary_free(&sum);
        tseg_store_close(store);
        if (st == TSEG_OK) {
            succeeded = 1;
        } else {
            if (st != TSEG_NOMEM) {
                if (!bad_status) fprintf(stderr, "fail-after %ld: %s: %s\n", n,
                                         tseg_status_str(st), err.msg);
                bad_status++;
            }
            failures++;
        }
        /* whatever was committed is complete: one segmentation per stored shape */
        CHECK_EQ(tseg_store_open(db, 0, &store, &err), TSEG_OK);
        if (store) {
            tseg_store_summary info;
            CHECK_EQ(tseg_store_summarize(store, &info, &err), TSEG_OK);
            CHECK_EQ(info.n_segmentations, info.n_shapes);
            if (succeeded) CHECK_EQ(info.n_shapes, 2);
            tseg_store_summary_free(&info);
            tseg_store_close(store);
        }
    }
    fprintf(stderr, "alloc failures: %d runs failed cleanly before success\n", failures);
    CHECK(succeeded);
    CHECK(failures > 10);
    CHECK_EQ(bad_status, 0);
}

/* A database written by a build with another signature format: ingest refuses it before
   writing anything, and the index names the mismatch (a query would otherwise compare
   signatures of different layouts). */
static void test_signature_format_mismatch(void)
{
    char db[700], src[700];
    snprintf(db, sizeof db, "%s/ingest_oldsig.db", TSEG_TEST_TMP);
    remove_db(db);
    tseg_error err;
    tseg_store *store = NULL;
    CHECK_EQ(tseg_store_open(db, 1, &store, &err), TSEG_OK);
    if (!store) return;
    int64_t coll = 0;
    CHECK_EQ(tseg_store_collection(store, "old", NULL, &coll, &err), TSEG_OK);
    tseg_mesh m = {0};
    CHECK_EQ(tseg_shape_sphere(1, &m), TSEG_OK);
    enum { OLD_DIMS = 256 };
    double sig[OLD_DIMS];
    for (int i = 0; i < OLD_DIMS; i++) sig[i] = 1.0 / OLD_DIMS;
    tseg_shape_info info = {0};
    info.collection_id = coll;
    info.name = "old-shape";
    info.content_hash = tseg_mesh_hash(&m);
    CHECK_EQ(tseg_store_insert_shape(store, &info, &m, sig, OLD_DIMS, NULL, &err), TSEG_OK);
    tseg_mesh_free(&m);
    int32_t dims = 0;
    int64_t n = 0;
    CHECK_EQ(tseg_store_signature_dims(store, &dims, &n, &err), TSEG_OK);
    CHECK_EQ(dims, OLD_DIMS);
    CHECK_EQ(n, 1);

    tseg_ingest_params params;
    tseg_ingest_params_init(&params);
    tseg_ingest_summary sum;
    path_of(src, sizeof src, "segs.tsv");
    CHECK_EQ(tseg_ingest_run(store, src, &params, &sum, &err), TSEG_DB);
    CHECK(strstr(err.msg, "256 dimensions") != NULL);
    CHECK(strstr(err.msg, db) != NULL);
    CHECK_EQ(sum.n_shapes_added, 0);
    tseg_ingest_summary_free(&sum);

    tseg_nn_index *index = NULL;
    CHECK_EQ(tseg_nn_index_open(store, NULL, &index, &err), TSEG_OK);
    if (index) {
        CHECK_EQ(tseg_nn_index_require_dims(index, db, OLD_DIMS, &err), TSEG_OK);
        CHECK_EQ(tseg_nn_index_require_dims(index, db, TSEG_SIGNATURE_DIMS, &err), TSEG_DB);
        CHECK(strstr(err.msg, "new database") != NULL);
        tseg_nn_index_destroy(index);
    }
    tseg_store_summary summary;
    CHECK_EQ(tseg_store_summarize(store, &summary, &err), TSEG_OK);
    CHECK_EQ(summary.n_shapes, 1);
    tseg_store_summary_free(&summary);
    tseg_store_close(store);
}


/* ---------------------------------------------------------------- concurrency */

/* n_shapes shapes with exactly one segmentation each (the good manifest's _0.seg). */
static void check_good_n(const char *db, int64_t n_shapes)
{
    tseg_error err;
    tseg_store *store = NULL;
    CHECK_EQ(tseg_store_open(db, 0, &store, &err), TSEG_OK);
    if (!store) return;
    tseg_store_summary info;
    CHECK_EQ(tseg_store_summarize(store, &info, &err), TSEG_OK);
    CHECK_EQ(info.n_shapes, n_shapes);
    CHECK_EQ(info.n_segmentations, n_shapes);
    tseg_store_summary_free(&info);
    tseg_store_close(store);
}

static void check_good(const char *db)
{
    check_good_n(db, N_GOOD);
}

/* Two processes ingest one source into one new database at the same moment: both exit 0
   (whatever the other stored first counts as already stored) and every shape is stored
   once. */
static void test_two_processes(void)
{
    if (access(TSEG_BINARY, X_OK) != 0) {
        fprintf(stderr, "SKIPPED two-process test: %s is not built\n", TSEG_BINARY);
        return;
    }
    char db[700], src[700];
    snprintf(db, sizeof db, "%s/ingest_two.db", TSEG_TEST_TMP);
    path_of(src, sizeof src, "good.tsv");
    for (int round = 0; round < 3; round++) {
        remove_db(db);
        pid_t a = spawn_ingest(db, src);
        pid_t b = spawn_ingest(db, src);
        int status_a = 0, status_b = 0;
        waitpid(a, &status_a, 0);
        waitpid(b, &status_b, 0);
        CHECK(WIFEXITED(status_a) && WEXITSTATUS(status_a) == 0);
        CHECK(WIFEXITED(status_b) && WEXITSTATUS(status_b) == 0);
        check_good(db);
    }
}

/* Log and progress capture for the API tests below. */
typedef struct capture {
    int n_busy_lines;     /* "database busy, retrying shape" warnings */
    int n_other_writer;   /* shapes found stored by another writer inside the transaction */
    int n_progress;
    void (*on_first_write)(struct capture *c);
    const char *db;
    const char *src;
    tseg_ingest_summary inner;
    tseg_status inner_status;
    sqlite3 *raw;          /* a second connection holding the write lock */
    pthread_t holder;
    int holder_started;
    double hold_seconds;
    pthread_mutex_t lock;
    pthread_cond_t locked;
    int is_locked;
} capture;

static void capture_log(void *user, tseg_log_level level, const char *msg)
{
    capture *c = user;
    (void)level;
    if (strstr(msg, "database busy, retrying shape")) c->n_busy_lines++;
    if (strstr(msg, "stored by another writer")) c->n_other_writer++;
}

static int capture_progress(void *user, const char *stage, long done, long total)
{
    capture *c = user;
    (void)total;
    if (!strcmp(stage, "ingest") && done == 1 && c->n_progress++ == 0 && c->on_first_write)
        c->on_first_write(c);
    return 0;
}

/* After the first shape is written (every later shape is described or queued already):
   a second store handle ingests the whole source. */
static void ingest_meanwhile(capture *c)
{
    tseg_error err;
    tseg_store *other = NULL;
    CHECK_EQ(tseg_store_open(c->db, 1, &other, &err), TSEG_OK);
    if (!other) return;
    tseg_ingest_params params;
    tseg_ingest_params_init(&params);
    c->inner_status = tseg_ingest_run(other, c->src, &params, &c->inner, &err);
    tseg_store_close(other);
}

/*
 * The shapes queued before another writer stored them count as already stored. Which shapes
 * are queued when the first one is written depends on thread timing, so the in-transaction
 * path is required in one of three tries (all of them check the totals).
 */
static void test_stored_meanwhile(void)
{
    char db[700], src[700];
    snprintf(db, sizeof db, "%s/ingest_meanwhile.db", TSEG_TEST_TMP);
    path_of(src, sizeof src, "good.tsv");
    int found_inside = 0;
    for (int attempt = 0; attempt < 3 && !found_inside; attempt++) {
        remove_db(db);
        capture c;
        memset(&c, 0, sizeof c);
        c.db = db;
        c.src = src;
        c.on_first_write = ingest_meanwhile;
        tseg_reporter rep = {capture_log, capture_progress, &c};
        tseg_error err;
        tseg_store *store = NULL;
        CHECK_EQ(tseg_store_open(db, 1, &store, &err), TSEG_OK);
        if (!store) return;
        tseg_ingest_params params;
        tseg_ingest_params_init(&params);
        params.reporter = &rep;
        tseg_ingest_summary sum;
        CHECK_EQ(tseg_ingest_run(store, src, &params, &sum, &err), TSEG_OK);
        CHECK_EQ(c.inner_status, TSEG_OK);
        CHECK_EQ(sum.n_skipped, 0);
        CHECK_EQ(sum.n_shapes_added + c.inner.n_shapes_added, N_GOOD);
        CHECK_EQ(sum.n_shapes_added + sum.n_shapes_existing, N_GOOD);
        CHECK_EQ(sum.n_segmentations_added + c.inner.n_segmentations_added, N_GOOD);
        CHECK_EQ(sum.n_segmentations_added + sum.n_segmentations_existing, N_GOOD);
        fprintf(stderr, "meanwhile: %d added here, %d by the other writer, %d found inside the "
                "transaction\n", sum.n_shapes_added, c.inner.n_shapes_added, c.n_other_writer);
        found_inside = c.n_other_writer >= 1;
        tseg_ingest_summary_free(&sum);
        tseg_ingest_summary_free(&c.inner);
        tseg_store_close(store);
        check_good(db);
    }
    CHECK(found_inside);
}

/* Holds the write lock on a connection of its own for hold_seconds. */
static void *hold_lock(void *arg)
{
    capture *c = arg;
    CHECK_EQ(sqlite3_open(c->db, &c->raw), SQLITE_OK);
    CHECK_EQ(sqlite3_exec(c->raw, "BEGIN IMMEDIATE", NULL, NULL, NULL), SQLITE_OK);
    pthread_mutex_lock(&c->lock);
    c->is_locked = 1;
    pthread_cond_signal(&c->locked);
    pthread_mutex_unlock(&c->lock);
    if (c->hold_seconds > 0) {
        struct timespec ts = {(time_t)c->hold_seconds, 0};
        nanosleep(&ts, NULL);
        CHECK_EQ(sqlite3_exec(c->raw, "COMMIT", NULL, NULL, NULL), SQLITE_OK);
        sqlite3_close(c->raw);
        c->raw = NULL;
    }
    return NULL;
}

static void lock_after_first_write(capture *c)
{
    pthread_mutex_init(&c->lock, NULL);
    pthread_cond_init(&c->locked, NULL);
    CHECK_EQ(pthread_create(&c->holder, NULL, hold_lock, c), 0);
    c->holder_started = 1;
    pthread_mutex_lock(&c->lock);
    while (!c->is_locked) pthread_cond_wait(&c->locked, &c->lock);
    pthread_mutex_unlock(&c->lock);
}

/* Another connection holds the write lock for 3 s after the first shape: the ingest waits,
   says so, and stores every shape. With a 1 s budget instead, the run fails naming the
   database once, and keeps the shapes it committed. */
static void test_busy(void)
{
    char db[700], src[700];
    snprintf(db, sizeof db, "%s/ingest_busy.db", TSEG_TEST_TMP);
    path_of(src, sizeof src, "good.tsv");
    for (int budget = 0; budget < 2; budget++) {
        remove_db(db);
        capture c;
        memset(&c, 0, sizeof c);
        c.db = db;
        c.on_first_write = lock_after_first_write;
        c.hold_seconds = budget == 0 ? 3.0 : 0.0; /* 0: until the run has failed */
        tseg_reporter rep = {capture_log, capture_progress, &c};
        tseg_error err;
        tseg_store *store = NULL;
        CHECK_EQ(tseg_store_open(db, 1, &store, &err), TSEG_OK);
        if (!store) return;
        tseg_ingest_params params;
        tseg_ingest_params_init(&params);
        params.reporter = &rep;
        if (budget == 1) params.busy_wait_seconds = 1.0;
        tseg_ingest_summary sum;
        tseg_status st = tseg_ingest_run(store, src, &params, &sum, &err);
        if (budget == 0) {
            CHECK_EQ(st, TSEG_OK);
            CHECK_EQ(sum.n_shapes_added, N_GOOD);
            CHECK(c.n_busy_lines >= 1);
        } else {
            CHECK_EQ(st, TSEG_DB);
            CHECK(strstr(err.msg, "locked by another writer") != NULL);
            const char *first = strstr(err.msg, db);
            CHECK(first != NULL);
            if (first) CHECK(strstr(first + 1, db) == NULL); /* said once */
            CHECK(sum.n_shapes_added >= 1);
            fprintf(stderr, "busy: %s\n", err.msg);
        }
        if (c.holder_started) pthread_join(c.holder, NULL);
        if (c.raw) {
            sqlite3_exec(c.raw, "ROLLBACK", NULL, NULL, NULL);
            sqlite3_close(c.raw);
        }
        if (c.holder_started) {
            pthread_mutex_destroy(&c.lock);
            pthread_cond_destroy(&c.locked);
        }
        int32_t added = sum.n_shapes_added;
        tseg_ingest_summary_free(&sum);
        tseg_store_close(store);
        /* what the run reported as committed is in the database, each shape complete */
        check_good_n(db, added);
    }
}

/*
 * `transeg ingest` started while another process holds the write lock for hold_seconds
 * (the slow test test_ingest_held_lock runs this with 40 s, longer than SQLite's own busy
 * timeout): the ingest waits, says so on stderr, and stores every shape.
 */
static void test_held_lock(int hold_seconds)
{
    if (access(TSEG_BINARY, X_OK) != 0) {
        fprintf(stderr, "SKIPPED held-lock test: %s is not built\n", TSEG_BINARY);
        return;
    }
    char db[700], src[700], log[700];
    snprintf(db, sizeof db, "%s/ingest_held.db", TSEG_TEST_TMP);
    snprintf(log, sizeof log, "%s/ingest_held.log", TSEG_TEST_TMP);
    path_of(src, sizeof src, "good.tsv");
    remove_db(db);
    tseg_error err;
    tseg_store *store = NULL;
    CHECK_EQ(tseg_store_open(db, TSEG_STORE_CREATE, &store, &err), TSEG_OK);
    if (!store) return;
    tseg_store_close(store);

    int ready[2];
    CHECK_EQ(pipe(ready), 0);
    pid_t holder = fork();
    if (holder == 0) {
        sqlite3 *raw = NULL;
        close(ready[0]);
        if (sqlite3_open(db, &raw) != SQLITE_OK ||
            sqlite3_exec(raw, "BEGIN IMMEDIATE", NULL, NULL, NULL) != SQLITE_OK)
            _exit(2);
        if (write(ready[1], "L", 1) != 1) _exit(3);
        struct timespec ts = {(time_t)hold_seconds, 0};
        nanosleep(&ts, NULL);
        int ok = sqlite3_exec(raw, "COMMIT", NULL, NULL, NULL) == SQLITE_OK;
        sqlite3_close(raw);
        _exit(ok ? 0 : 4);
    }
    close(ready[1]);
    char byte = 0;
    CHECK_EQ(read(ready[0], &byte, 1), 1); /* the lock is held from here on */
    close(ready[0]);

    pid_t ingest = fork();
    if (ingest == 0) {
        if (!freopen("/dev/null", "w", stdout) || !freopen(log, "w", stderr)) _exit(126);
        execl(TSEG_BINARY, TSEG_BINARY, "ingest", db, src, (char *)NULL);
        _exit(127);
    }
    int status_ingest = 0, status_holder = 0;
    waitpid(ingest, &status_ingest, 0);
    waitpid(holder, &status_holder, 0);
    CHECK(WIFEXITED(status_holder) && WEXITSTATUS(status_holder) == 0);
    CHECK(WIFEXITED(status_ingest) && WEXITSTATUS(status_ingest) == 0);

    /* the ingest met the lock and said so, naming the shape it waits to store */
    FILE *f = fopen(log, "r");
    CHECK(f != NULL);
    int n_busy = 0;
    char line[1024];
    while (f && fgets(line, sizeof line, f)) {
        if (strstr(line, "database busy, retrying shape")) {
            if (n_busy++ < 3) fprintf(stderr, "held lock: %s", line);
        }
    }
    if (f) fclose(f);
    CHECK(n_busy >= 1);
    check_good(db);
}

/* max_faces: every mesh over the limit is skipped, naming the file, its faces and the
   limit; 0 lifts the limit. */
static void test_max_faces(void)
{
    char db[700], src[700];
    snprintf(db, sizeof db, "%s/ingest_max_faces.db", TSEG_TEST_TMP);
    path_of(src, sizeof src, "good.tsv");
    remove_db(db);
    tseg_error err;
    tseg_store *store = NULL;
    CHECK_EQ(tseg_store_open(db, 1, &store, &err), TSEG_OK);
    if (!store) return;
    tseg_ingest_params params;
    tseg_ingest_params_init(&params);
    CHECK_EQ(params.max_faces, TSEG_MESH_MAX_FACES);
    params.max_faces = 10;
    tseg_ingest_summary sum;
    CHECK_EQ(tseg_ingest_run(store, src, &params, &sum, &err), TSEG_OK);
    CHECK_EQ(sum.n_shapes_added, 0);
    CHECK_EQ(sum.n_skipped, N_GOOD);
    if (sum.n_skipped > 0) {
        CHECK(strstr(sum.skipped[0].entry, "star00.off") != NULL);
        CHECK(strstr(sum.skipped[0].reason, "star00.off") != NULL);
        CHECK(strstr(sum.skipped[0].reason, "limit of 10 faces") != NULL);
        fprintf(stderr, "max_faces: %s\n", sum.skipped[0].reason);
    }
    tseg_ingest_summary_free(&sum);
    params.max_faces = -1;
    CHECK_EQ(tseg_ingest_run(store, src, &params, &sum, &err), TSEG_INVAL);
    tseg_ingest_summary_free(&sum);
    params.max_faces = 0;
    CHECK_EQ(tseg_ingest_run(store, src, &params, &sum, &err), TSEG_OK);
    CHECK_EQ(sum.n_shapes_added, N_GOOD);
    tseg_ingest_summary_free(&sum);
    tseg_store_close(store);
}

/* Count the rows of a query's single integer column (the first row's value). */
static int64_t query_int(sqlite3 *db, const char *sql)
{
    sqlite3_stmt *stmt = NULL;
    int64_t v = -1;
    if (sqlite3_prepare_v2(db, sql, -1, &stmt, NULL) == SQLITE_OK && sqlite3_step(stmt) == SQLITE_ROW)
        v = sqlite3_column_int64(stmt, 0);
    else
        fprintf(stderr, "query failed: %s: %s\n", sql, sqlite3_errmsg(db));
    sqlite3_finalize(stmt);
    return v;
}

/* Segmentations and labels added to stored shapes are described from the fields stored with
   the shapes (migration 004): exactly the descriptors and boundary statistics a full context
   gives; a row that does not fit (corrupt, another key) is recomputed and replaced. */
static void test_fields_reused(void)
{
    char one[700], two[700], src[700];
    snprintf(one, sizeof one, "%s/ingest_fields_one.db", TSEG_TEST_TMP);
    snprintf(two, sizeof two, "%s/ingest_fields_two.db", TSEG_TEST_TMP);
    remove_db(one);
    remove_db(two);
    tseg_error err;
    tseg_ingest_params params;
    tseg_ingest_params_init(&params);
    tseg_ingest_summary sum;
    tseg_store *store = NULL;

    /* one: every file of a mesh in one job (full contexts); two: the segmentations, then the
       labels from the stored fields. */
    CHECK_EQ(tseg_store_open(one, 1, &store, &err), TSEG_OK);
    if (!store) return;
    path_of(src, sizeof src, "all.tsv");
    CHECK_EQ(tseg_ingest_run(store, src, &params, &sum, &err), TSEG_OK);
    CHECK_EQ(sum.n_contexts_reused, 0);
    tseg_ingest_summary_free(&sum);
    tseg_store_close(store);
    CHECK_EQ(tseg_store_open(two, 1, &store, &err), TSEG_OK);
    if (!store) return;
    path_of(src, sizeof src, "segs.tsv");
    CHECK_EQ(tseg_ingest_run(store, src, &params, &sum, &err), TSEG_OK);
    tseg_ingest_summary_free(&sum);
    path_of(src, sizeof src, "labels.tsv");
    CHECK_EQ(tseg_ingest_run(store, src, &params, &sum, &err), TSEG_OK);
    CHECK_EQ(sum.n_contexts_reused, N_GOOD);
    CHECK_EQ(sum.n_segmentations_added, N_GOOD - 1);
    tseg_ingest_summary_free(&sum);

    sqlite3 *raw = NULL;
    CHECK_EQ(sqlite3_open(two, &raw), SQLITE_OK);
    char sql[1600];
    snprintf(sql, sizeof sql, "ATTACH DATABASE '%s' AS one", one);
    CHECK_EQ(sqlite3_exec(raw, sql, NULL, NULL, NULL), SQLITE_OK);
    static const char *const join =
        "FROM segmentations g JOIN segments s ON s.segmentation_id = g.id "
        "JOIN shapes h ON h.id = g.shape_id "
        "JOIN one.shapes h1 ON h1.name = h.name "
        "JOIN one.segmentations g1 ON g1.shape_id = h1.id AND g1.source = g.source "
        "JOIN one.segments s1 ON s1.segmentation_id = g1.id AND s1.segment_index = s.segment_index ";
    snprintf(sql, sizeof sql, "SELECT count(*) %s WHERE g.kind = 2", join);
    int64_t n_label_segments = query_int(raw, sql);
    CHECK(n_label_segments >= 2 * (N_GOOD - 1));
    snprintf(sql, sizeof sql, "SELECT count(*) %s WHERE g.kind = 2 AND s.descriptor = s1.descriptor",
             join);
    CHECK_EQ(query_int(raw, sql), n_label_segments);
    CHECK_EQ(query_int(raw, "SELECT count(*) FROM shape_fields"), N_GOOD);
    CHECK_EQ(query_int(raw, "SELECT count(*) FROM shape_fields f JOIN shapes s ON s.id = f.shape_id "
                            "WHERE length(f.data) = 16 * s.n_faces"), N_GOOD);

    /* A row cut short, one of another key, and no row: recomputed, stored again, and the
       descriptors are the same. */
    CHECK_EQ(sqlite3_exec(raw,
                          "UPDATE shape_fields SET data = substr(data, 1, 40) WHERE shape_id = "
                          "(SELECT id FROM shapes WHERE name = 'star01');"
                          "UPDATE shape_fields SET params_key = params_key + 1 WHERE shape_id = "
                          "(SELECT id FROM shapes WHERE name = 'star02');"
                          "DELETE FROM shape_fields WHERE shape_id = "
                          "(SELECT id FROM shapes WHERE name = 'star04');"
                          "PRAGMA foreign_keys = ON;"
                          "DELETE FROM segmentations WHERE kind = 2",
                          NULL, NULL, NULL),
             SQLITE_OK);
    CHECK_EQ(tseg_ingest_run(store, src, &params, &sum, &err), TSEG_OK);
    CHECK_EQ(sum.n_segmentations_added, N_GOOD - 1);
    CHECK_EQ(sum.n_contexts_reused, N_GOOD - 3);
    tseg_ingest_summary_free(&sum);
    snprintf(sql, sizeof sql, "SELECT count(*) %s WHERE g.kind = 2 AND s.descriptor = s1.descriptor",
             join);
    CHECK_EQ(query_int(raw, sql), n_label_segments);
    CHECK_EQ(query_int(raw, "SELECT count(*) FROM shape_fields f JOIN shapes s ON s.id = f.shape_id "
                            "WHERE length(f.data) = 16 * s.n_faces"), N_GOOD);
    sqlite3_close(raw);
    tseg_store_close(store);
}

/* Without arguments: the fast tests. "--hold-lock S": only the held-lock test, for S seconds
   (the slow test). The two modes run at the same time under ctest -j, so each writes its
   collection into its own directory. */
int main(int argc, char **argv)
{
    if (argc == 3 && !strcmp(argv[1], "--hold-lock")) {
        write_collection("ingest_collection_held");
        test_held_lock(atoi(argv[2]));
        return check_report();
    }
    write_collection("ingest_collection");
    RUN(test_ingest_and_reingest);
    RUN(test_fields_reused);
    RUN(test_alloc_failures);
    RUN(test_kill);
    RUN(test_signature_format_mismatch);
    RUN(test_two_processes);
    RUN(test_stored_meanwhile);
    RUN(test_busy);
    RUN(test_max_faces);
    return check_report();
}
