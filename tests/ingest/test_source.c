/* Tests ingest/source.c: walking tar.gz, tar.xz, zip, 7z archives and folders (regular files
   only, names relative to the root, contents on demand), streaming rules, corrupt and
   truncated archives (clear errors naming archive and entry; earlier entries stay usable),
   non-archives, missing paths, and allocation failures. */
#include "archive_util.h"
#include "check.h"
#include "tseg_source.h"

#include <string.h>

#define TMP TSEG_TEST_TMP "/source_tmp"

static const test_file files[] = {
    {"root/", NULL, 0},
    {"root/b/c.txt", "contents of c\n", 0},
    {"./root/a.txt", "A", 0},
    {"root/b/d/e.seg", "0\n1\n", 0},
    {"root/empty.txt", "", 0},
};
#define N_FILES ((int)(sizeof files / sizeof files[0]))

/* Walk a source and check the regular files, their names and contents. */
static void check_walk(const char *path, int expect_sorted)
{
    tseg_source *src = NULL;
    tseg_error err;
    tseg_error_clear(&err);
    tseg_status rc = tseg_source_open(path, NULL, &src, &err);
    CHECK_EQ(rc, TSEG_OK);
    if (rc != TSEG_OK) {
        fprintf(stderr, "%s\n", err.msg);
        return;
    }
    const char *expect_names[] = {"root/a.txt", "root/b/c.txt", "root/b/d/e.seg",
                                  "root/empty.txt"};
    const char *expect_data[] = {"A", "contents of c\n", "0\n1\n", ""};
    int found[4] = {0, 0, 0, 0};
    int n = 0, order_ok = 1;
    const tseg_source_entry *e;
    while ((rc = tseg_source_next(src, &e, &err)) == TSEG_OK && e) {
        CHECK_EQ(e->index, n);
        int k = -1;
        for (int i = 0; i < 4; i++)
            if (!strcmp(e->name, expect_names[i])) k = i;
        CHECK(k >= 0);
        if (k < 0) {
            fprintf(stderr, "unexpected entry '%s'\n", e->name);
            continue;
        }
        if (k != n) order_ok = 0;
        found[k]++;
        /* Read every other entry; the unread ones must be skipped cleanly. */
        if (k != 1) {
            unsigned char *data = NULL;
            size_t size = 0;
            CHECK_EQ(tseg_source_read(src, &data, &size, &err), TSEG_OK);
            CHECK_EQ(size, strlen(expect_data[k]));
            CHECK(data && memcmp(data, expect_data[k], size) == 0 && data[size] == 0);
            CHECK_EQ(e->size, (long long)size);
            tseg_free(data);
            if (tseg_source_kind_of(src) == TSEG_SOURCE_ARCHIVE) {
                /* Archives stream: a second read of the same entry is refused. */
                CHECK_EQ(tseg_source_read(src, &data, &size, &err), TSEG_INVAL);
                CHECK(data == NULL);
            }
        }
        n++;
    }
    CHECK_EQ(rc, TSEG_OK);
    CHECK_EQ(n, 4);
    for (int i = 0; i < 4; i++) CHECK_EQ(found[i], 1);
    if (expect_sorted) CHECK(order_ok);
    /* At the end: still the end. */
    CHECK_EQ(tseg_source_next(src, &e, &err), TSEG_OK);
    CHECK(e == NULL);
    tseg_source_close(src);
}

static void test_archives(void)
{
    const struct {
        test_format fmt;
        const char *name;
    } kinds[] = {{FMT_TAR_GZ, "t.tar.gz"}, {FMT_TAR_XZ, "t.tar.xz"}, {FMT_ZIP, "t.zip"},
                 {FMT_7Z, "t.7z"}, {FMT_TAR, "t.tar"}};
    make_dirs(TMP);
    for (size_t i = 0; i < sizeof kinds / sizeof kinds[0]; i++) {
        char path[512];
        snprintf(path, sizeof path, "%s/%s", TMP, kinds[i].name);
        CHECK_EQ(write_archive(path, kinds[i].fmt, files, N_FILES), 0);
        fprintf(stderr, "   %s\n", kinds[i].name);
        check_walk(path, 0);
    }
}

static void test_folder(void)
{
    char root[512];
    snprintf(root, sizeof root, "%s/folder", TMP);
    remove_tree(root);
    test_file plain[N_FILES];
    memcpy(plain, files, sizeof plain);
    plain[2].name = "root/a.txt";
    CHECK_EQ(write_folder(root, plain, N_FILES), 0);
    char link_path[600];
    snprintf(link_path, sizeof link_path, "%s/root/b/d/up", root);
    CHECK_EQ(symlink("../..", link_path), 0); /* a loop: followed, its folder not re-entered */
    check_walk(root, 1);
    /* A link to a file is followed: listed under its own name, with the target's bytes. */
    snprintf(link_path, sizeof link_path, "%s/root/b/d/up", root);
    CHECK_EQ(unlink(link_path), 0);
    snprintf(link_path, sizeof link_path, "%s/root/link", root);
    CHECK_EQ(symlink("a.txt", link_path), 0);
    {
        tseg_source *ls = NULL;
        tseg_error lerr;
        const tseg_source_entry *e = NULL;
        int seen_link = 0;
        CHECK_EQ(tseg_source_open(root, NULL, &ls, &lerr), TSEG_OK);
        while (ls && tseg_source_next(ls, &e, &lerr) == TSEG_OK && e)
            if (!strcmp(e->name, "root/link")) {
                unsigned char *data = NULL;
                size_t size = 0;
                CHECK_EQ(tseg_source_read(ls, &data, &size, &lerr), TSEG_OK);
                CHECK(size == 1 && data && data[0] == 'A');
                tseg_free(data);
                seen_link = 1;
            }
        CHECK(seen_link);
        tseg_source_close(ls);
    }
    CHECK_EQ(unlink(link_path), 0);

    /* Random access and rewind work on folders. */
    tseg_source *src = NULL;
    tseg_error err;
    CHECK_EQ(tseg_source_open(root, NULL, &src, &err), TSEG_OK);
    unsigned char *data = NULL;
    size_t size = 0;
    CHECK_EQ(tseg_source_read_file(src, "root/b/c.txt", &data, &size, &err), TSEG_OK);
    CHECK(data && size == 14 && !memcmp(data, "contents of c\n", 14));
    tseg_free(data);
    CHECK_EQ(tseg_source_read_file(src, "root/nope.txt", &data, &size, &err), TSEG_NOTFOUND);
    CHECK(strstr(err.msg, "nope.txt") != NULL);
    const tseg_source_entry *e;
    CHECK_EQ(tseg_source_next(src, &e, &err), TSEG_OK);
    CHECK(e && !strcmp(e->name, "root/a.txt"));
    CHECK_EQ(tseg_source_rewind(src, &err), TSEG_OK);
    CHECK_EQ(tseg_source_next(src, &e, &err), TSEG_OK);
    CHECK(e && !strcmp(e->name, "root/a.txt") && e->index == 0);
    tseg_source_close(src);
}

static void test_archive_random_access_refused(void)
{
    char path[512];
    snprintf(path, sizeof path, "%s/t.tar.gz", TMP);
    tseg_source *src = NULL;
    tseg_error err;
    CHECK_EQ(tseg_source_open(path, NULL, &src, &err), TSEG_OK);
    unsigned char *data = NULL;
    size_t size = 0;
    CHECK_EQ(tseg_source_read_file(src, "root/a.txt", &data, &size, &err), TSEG_INVAL);
    CHECK_EQ(tseg_source_read(src, &data, &size, &err), TSEG_INVAL); /* no current entry */
    /* Rewind reopens the archive. */
    const tseg_source_entry *e;
    int n = 0;
    while (tseg_source_next(src, &e, &err) == TSEG_OK && e) n++;
    CHECK_EQ(tseg_source_rewind(src, &err), TSEG_OK);
    int m = 0;
    while (tseg_source_next(src, &e, &err) == TSEG_OK && e) m++;
    CHECK_EQ(n, 4);
    CHECK_EQ(m, 4);
    tseg_source_close(src);
}

/* Pseudo-random bytes that xz/gzip cannot shrink much. */
static char *noise(size_t n, uint64_t seed)
{
    char *buf = malloc(n);
    tseg_rng rng;
    tseg_rng_seed(&rng, seed);
    for (size_t i = 0; i < n; i++) buf[i] = (char)(tseg_rng_next(&rng) & 0xff);
    return buf;
}

static void test_truncated(void)
{
    const test_format fmts[] = {FMT_TAR_XZ, FMT_TAR_GZ, FMT_TAR};
    const char *names[] = {"cut.tar.xz", "cut.tar.gz", "cut.tar"};
    char *big = noise(300000, 7);
    for (int k = 0; k < 3; k++) {
        test_file fs[] = {{"x/first.txt", "first", 0}, {"x/second.txt", "second", 0},
                          {"x/big.bin", big, 300000}, {"x/after.txt", "after", 0}};
        char path[512];
        snprintf(path, sizeof path, "%s/%s", TMP, names[k]);
        CHECK_EQ(write_archive(path, fmts[k], fs, 4), 0);
        long size = file_size(path);
        CHECK_EQ(truncate_file(path, size / 2), 0);
        tseg_source *src = NULL;
        tseg_error err;
        tseg_error_clear(&err);
        CHECK_EQ(tseg_source_open(path, NULL, &src, &err), TSEG_OK);
        unsigned char *first = NULL, *second = NULL, *data = NULL;
        size_t n1 = 0, n2 = 0, n3 = 0;
        const tseg_source_entry *e;
        CHECK_EQ(tseg_source_next(src, &e, &err), TSEG_OK);
        CHECK_EQ(tseg_source_read(src, &first, &n1, &err), TSEG_OK);
        CHECK_EQ(tseg_source_next(src, &e, &err), TSEG_OK);
        CHECK_EQ(tseg_source_read(src, &second, &n2, &err), TSEG_OK);
        tseg_status rc = tseg_source_next(src, &e, &err);
        if (rc == TSEG_OK && e) rc = tseg_source_read(src, &data, &n3, &err);
        CHECK(rc == TSEG_FORMAT || rc == TSEG_IO);
        CHECK(strstr(err.msg, names[k]) != NULL);
        CHECK(strstr(err.msg, "big.bin") != NULL); /* the entry being read (or after which) */
        fprintf(stderr, "   %s: %s\n", names[k], err.msg);
        CHECK(data == NULL);
        /* The failure sticks. */
        tseg_error err2;
        CHECK_EQ(tseg_source_next(src, &e, &err2), rc);
        /* What was read before stays usable. */
        CHECK(first && n1 == 5 && !memcmp(first, "first", 5));
        CHECK(second && n2 == 6 && !memcmp(second, "second", 6));
        tseg_free(first);
        tseg_free(second);
        tseg_source_close(src);
    }
    free(big);
}

static void test_not_archives(void)
{
    tseg_source *src = NULL;
    tseg_error err;
    CHECK_EQ(tseg_source_open(TMP "/does-not-exist.tar", NULL, &src, &err), TSEG_NOTFOUND);
    CHECK(src == NULL);
    char path[512];
    snprintf(path, sizeof path, "%s/plain.txt", TMP);
    FILE *f = fopen(path, "w");
    fputs("this is not an archive, just some text\nwith lines\n", f);
    fclose(f);
    tseg_status rc = tseg_source_open(path, NULL, &src, &err);
    if (rc == TSEG_OK) {
        const tseg_source_entry *e;
        rc = tseg_source_next(src, &e, &err);
        tseg_source_close(src);
    }
    CHECK_EQ(rc, TSEG_FORMAT);
    CHECK(strstr(err.msg, "plain.txt") != NULL);
}

static void test_entry_limit(void)
{
    char path[512];
    snprintf(path, sizeof path, "%s/t.tar.gz", TMP);
    tseg_source_params sp;
    tseg_source_params_init(&sp);
    sp.max_entry_bytes = 3;
    tseg_source *src = NULL;
    tseg_error err;
    CHECK_EQ(tseg_source_open(path, &sp, &src, &err), TSEG_OK);
    const tseg_source_entry *e;
    int refused = 0, n = 0;
    while (tseg_source_next(src, &e, &err) == TSEG_OK && e) {
        unsigned char *data = NULL;
        size_t size;
        tseg_status rc = tseg_source_read(src, &data, &size, &err);
        if (rc == TSEG_FORMAT) {
            refused++;
            CHECK(strstr(err.msg, "limit") != NULL);
        }
        tseg_free(data);
        n++;
    }
    CHECK_EQ(n, 4); /* an over-limit entry does not break the walk */
    CHECK_EQ(refused, 2);
    tseg_source_close(src);
}

static void test_alloc_failures(void)
{
    char archive[512], folder[512];
    snprintf(archive, sizeof archive, "%s/t.tar.xz", TMP);
    snprintf(folder, sizeof folder, "%s/folder", TMP);
    const char *paths[] = {archive, folder};
    for (int p = 0; p < 2; p++) {
        int ok = 0;
        for (long n = 0; n < 400 && !ok; n++) {
            tseg_source *src = NULL;
            tseg_error err;
            int count = 0;
            tseg_alloc_fail_after(n);
            tseg_status rc = tseg_source_open(paths[p], NULL, &src, &err);
            const tseg_source_entry *e = NULL;
            while (rc == TSEG_OK && (rc = tseg_source_next(src, &e, &err)) == TSEG_OK && e) {
                unsigned char *data = NULL;
                size_t size;
                rc = tseg_source_read(src, &data, &size, &err);
                tseg_free(data);
                count++;
            }
            tseg_alloc_fail_after(-1);
            tseg_source_close(src);
            if (rc == TSEG_OK) {
                ok = 1;
                CHECK_EQ(count, 4);
            } else {
                CHECK_EQ(rc, TSEG_NOMEM);
            }
        }
        CHECK(ok);
    }
}

int main(void)
{
    RUN(test_archives);
    RUN(test_folder);
    RUN(test_archive_random_access_refused);
    RUN(test_truncated);
    RUN(test_not_archives);
    RUN(test_entry_limit);
    RUN(test_alloc_failures);
    return check_report();
}
