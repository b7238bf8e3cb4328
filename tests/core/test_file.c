/* Tests core/file.c: whole-file reads, the trailing NUL, the size limit, missing files,
   directories, devices and allocation failures. */
#include "check.h"
#include "tseg_core.h"

#include <stdio.h>
#include <string.h>

#define TMP TSEG_TEST_TMP

static void write_file(const char *path, const char *text, size_t size)
{
    FILE *f = fopen(path, "wb");
    CHECK(f != NULL);
    if (!f) return;
    CHECK_EQ(fwrite(text, 1, size, f), size);
    fclose(f);
}

static void test_read(void)
{
    tseg_error err;
    unsigned char *data = NULL;
    size_t size = 0;
    const char text[] = "line one\nline\0two\n"; /* an embedded NUL is kept */
    write_file(TMP "/file_read.txt", text, sizeof text - 1);
    CHECK_EQ(tseg_file_read(TMP "/file_read.txt", 0, &data, &size, &err), TSEG_OK);
    CHECK_EQ(size, sizeof text - 1);
    if (data) {
        CHECK(!memcmp(data, text, sizeof text - 1));
        CHECK_EQ(data[size], 0);
    }
    tseg_free(data);
    /* A limit equal to the size is fine. */
    CHECK_EQ(tseg_file_read(TMP "/file_read.txt", (int64_t)(sizeof text - 1), &data, &size, &err),
             TSEG_OK);
    tseg_free(data);

    write_file(TMP "/file_empty.txt", "", 0);
    CHECK_EQ(tseg_file_read(TMP "/file_empty.txt", 10, &data, &size, &err), TSEG_OK);
    CHECK_EQ(size, 0);
    CHECK(data != NULL);
    if (data) CHECK_EQ(data[0], 0);
    tseg_free(data);

    /* A character device has no size: read to its end. */
    CHECK_EQ(tseg_file_read("/dev/null", 0, &data, &size, &err), TSEG_OK);
    CHECK_EQ(size, 0);
    tseg_free(data);
}

static void test_refused(void)
{
    tseg_error err;
    unsigned char *data = (unsigned char *)"x";
    size_t size = 7;
    write_file(TMP "/file_big.txt", "0123456789", 10);
    CHECK_EQ(tseg_file_read(TMP "/file_big.txt", 9, &data, &size, &err), TSEG_FORMAT);
    CHECK(strstr(err.msg, "file_big.txt") != NULL);
    CHECK(strstr(err.msg, "limit") != NULL);
    CHECK(data == NULL);
    CHECK_EQ(size, 0);

    CHECK_EQ(tseg_file_read(TMP "/file_none.txt", 0, &data, &size, &err), TSEG_NOTFOUND);
    CHECK(strstr(err.msg, "file_none.txt") != NULL);
    CHECK_EQ(tseg_file_read(TMP, 0, &data, &size, &err), TSEG_IO);
    CHECK(strstr(err.msg, TMP) != NULL);
    CHECK_EQ(tseg_file_read(NULL, 0, &data, &size, &err), TSEG_INVAL);
}

/* Fail each allocation in turn: a clean TSEG_NOMEM naming the file, then success. */
static void test_alloc_failures(void)
{
    tseg_error err;
    write_file(TMP "/file_alloc.txt", "abc", 3);
    int succeeded = 0, failures = 0;
    for (long n = 0; n < 10 && !succeeded; n++) {
        unsigned char *data = NULL;
        size_t size = 0;
        tseg_alloc_fail_after(n);
        tseg_status st = tseg_file_read(TMP "/file_alloc.txt", 0, &data, &size, &err);
        tseg_alloc_fail_after(-1);
        if (st == TSEG_OK) {
            succeeded = 1;
            CHECK_EQ(size, 3);
        } else {
            CHECK_EQ(st, TSEG_NOMEM);
            CHECK(strstr(err.msg, "file_alloc.txt") != NULL);
            CHECK(data == NULL);
            failures++;
        }
        tseg_free(data);
    }
    CHECK(succeeded);
    CHECK(failures > 0);
}

int main(void)
{
    RUN(test_read);
    RUN(test_refused);
    RUN(test_alloc_failures);
    return check_report();
}
