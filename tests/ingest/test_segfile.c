/* Tests ingest/segfile.c: the .seg and labels parsers (good input, every error with its entry
   name and line, allocation-failure loops, a fuzz-style replay of mutated inputs), the label
   normalisation table and the category tables. */
#include "check.h"
#include "tseg_source.h"

#include <string.h>

static int contains(const char *hay, const char *needle)
{
    return strstr(hay, needle) != NULL;
}

/* ---------------------------------------------------------------- .seg */

static tseg_status parse_seg(const char *text, int32_t expected, int32_t **ids, int32_t *n,
                             tseg_error *err)
{
    return tseg_seg_parse("m/1_0.seg", text, strlen(text), expected, ids, n, err);
}

static void test_seg_good(void)
{
    int32_t *ids = NULL, n = 0;
    tseg_error err;
    CHECK_EQ(parse_seg("0\n1\n1\n2\n", 4, &ids, &n, &err), TSEG_OK);
    CHECK_EQ(n, 4);
    CHECK(ids && ids[0] == 0 && ids[1] == 1 && ids[2] == 1 && ids[3] == 2);
    tseg_free(ids);
    /* CRLF, blanks around numbers, no final newline, any count with -1. */
    CHECK_EQ(parse_seg(" 3\r\n\t7 \r\n3", -1, &ids, &n, &err), TSEG_OK);
    CHECK_EQ(n, 3);
    CHECK(ids && ids[0] == 3 && ids[1] == 7 && ids[2] == 3); /* kept as read, not compacted */
    tseg_free(ids);
    /* Empty lines at the very end are fine. */
    CHECK_EQ(parse_seg("1\n2\n\n\n", 2, &ids, &n, &err), TSEG_OK);
    CHECK_EQ(n, 2);
    tseg_free(ids);
    /* Largest id. */
    CHECK_EQ(parse_seg("2147483647\n", 1, &ids, &n, &err), TSEG_OK);
    CHECK(ids && ids[0] == 2147483647);
    tseg_free(ids);
}

static void test_seg_errors(void)
{
    int32_t *ids = (int32_t *)1, n = 99;
    tseg_error err;
    CHECK_EQ(parse_seg("0\n1\n", 3, &ids, &n, &err), TSEG_FORMAT);
    CHECK(ids == NULL && n == 0);
    CHECK(contains(err.msg, "m/1_0.seg") && contains(err.msg, "line 3") &&
          contains(err.msg, "3 faces"));
    CHECK_EQ(parse_seg("0\n1\n2\n3\n", 3, &ids, &n, &err), TSEG_FORMAT);
    CHECK(contains(err.msg, "line 4") && contains(err.msg, "more lines"));
    CHECK_EQ(parse_seg("0\n1.5\n", 2, &ids, &n, &err), TSEG_FORMAT);
    CHECK(contains(err.msg, "line 2") && contains(err.msg, "1.5"));
    CHECK_EQ(parse_seg("0\nabc\n", -1, &ids, &n, &err), TSEG_FORMAT);
    CHECK(contains(err.msg, "line 2") && contains(err.msg, "abc"));
    CHECK_EQ(parse_seg("0\n-1\n", 2, &ids, &n, &err), TSEG_FORMAT);
    CHECK(contains(err.msg, "line 2") && contains(err.msg, "negative"));
    CHECK_EQ(parse_seg("0\n\n1\n", 3, &ids, &n, &err), TSEG_FORMAT);
    CHECK(contains(err.msg, "line 2") && contains(err.msg, "empty line"));
    CHECK_EQ(parse_seg("2147483648\n", 1, &ids, &n, &err), TSEG_FORMAT);
    CHECK(contains(err.msg, "line 1") && contains(err.msg, "too large"));
    CHECK_EQ(parse_seg("1 2\n", 1, &ids, &n, &err), TSEG_FORMAT);
    CHECK(contains(err.msg, "line 1"));
    CHECK_EQ(parse_seg("", -1, &ids, &n, &err), TSEG_FORMAT);
    CHECK(contains(err.msg, "empty"));
    CHECK_EQ(parse_seg("\n\n", -1, &ids, &n, &err), TSEG_FORMAT);
    CHECK_EQ(tseg_seg_parse("x.seg", "1\n\0\n", 4, -1, &ids, &n, &err), TSEG_FORMAT);
    CHECK(contains(err.msg, "line 2"));
}

static void test_seg_compact(void)
{
    int32_t ids[6] = {50, 7, 50, 1000000, 7, 3};
    int32_t out[6], m = 0;
    CHECK_EQ(tseg_seg_compact(ids, 6, out, &m), TSEG_OK);
    CHECK_EQ(m, 4);
    CHECK(out[0] == 2 && out[1] == 1 && out[2] == 2 && out[3] == 3 && out[4] == 1 &&
          out[5] == 0);
    CHECK_EQ(tseg_seg_compact(ids, 6, ids, &m), TSEG_OK); /* in place */
    CHECK(ids[0] == 2 && ids[3] == 3 && ids[5] == 0);
}

/* ---------------------------------------------------------------- labels */

static tseg_status parse_labels(const char *text, const char *category, int32_t n_faces,
                                tseg_labels *out, tseg_error *err)
{
    return tseg_labels_parse("Cat/9_labels.txt", text, strlen(text), category, n_faces, out,
                             err);
}

static void test_labels_good(void)
{
    tseg_labels lab;
    memset(&lab, 0, sizeof lab);
    tseg_error err;
    const char *text = "head\n1 2 \nlowerArm\r\n3 5\r\nlowerarm\n4\n\n";
    CHECK_EQ(parse_labels(text, "Armadillo", 5, &lab, &err), TSEG_OK);
    CHECK_EQ(lab.n_faces, 5);
    CHECK_EQ(lab.n_labels, 2); /* lowerArm and lowerarm are one label in Armadillo */
    CHECK(!strcmp(lab.names[0], "head") && !strcmp(lab.names[1], "lowerarm"));
    CHECK(!strcmp(lab.raw_names[1], "lowerArm"));
    CHECK(lab.face_label[0] == 0 && lab.face_label[1] == 0 && lab.face_label[2] == 1 &&
          lab.face_label[3] == 1 && lab.face_label[4] == 1);
    tseg_labels_free(&lab);
    /* Face count taken from the largest index; another category keeps the spelling. */
    CHECK_EQ(parse_labels("a\n2 1\nlowerArm\n3", "Human", -1, &lab, &err), TSEG_OK);
    CHECK_EQ(lab.n_faces, 3);
    CHECK_EQ(lab.n_labels, 2);
    CHECK(!strcmp(lab.names[1], "lowerArm"));
    tseg_labels_free(&lab);
    /* An empty index line is allowed (a label without faces). */
    CHECK_EQ(parse_labels("a\n1 2\nb\n\n", NULL, 2, &lab, &err), TSEG_OK);
    CHECK_EQ(lab.n_labels, 2);
    tseg_labels_free(&lab);
}

static void test_labels_errors(void)
{
    tseg_labels lab;
    memset(&lab, 0, sizeof lab);
    tseg_error err;
    /* Face count from the largest index: one huge index is refused before anything of its
       size is allocated (fuzz_labels found the 2 GB allocation). */
    CHECK_EQ(parse_labels("leg\n1 494967297\ntorso\n2\n", NULL, -1, &lab, &err), TSEG_FORMAT);
    CHECK(contains(err.msg, "face 494967297 is listed but only 3 face indices are"));
    CHECK(lab.face_label == NULL && lab.n_labels == 0);
    CHECK_EQ(parse_labels("leg\n1 2\narm\n2 3\n", NULL, 3, &lab, &err), TSEG_FORMAT);
    CHECK(lab.face_label == NULL && lab.n_labels == 0);
    CHECK(contains(err.msg, "Cat/9_labels.txt") && contains(err.msg, "face 2") &&
          contains(err.msg, "'arm'") && contains(err.msg, "'leg'") && contains(err.msg, "line 4"));
    CHECK_EQ(parse_labels("leg\n1 2\narm\n4\n", NULL, 3, &lab, &err), TSEG_FORMAT);
    CHECK(contains(err.msg, "'arm'") && contains(err.msg, "face 4") && contains(err.msg, "1..3"));
    CHECK_EQ(parse_labels("leg\n0 1\n", NULL, 3, &lab, &err), TSEG_FORMAT);
    CHECK(contains(err.msg, "'leg'") && contains(err.msg, "face 0"));
    CHECK_EQ(parse_labels("leg\n1 3\n", NULL, 3, &lab, &err), TSEG_FORMAT);
    CHECK(contains(err.msg, "face 2") && contains(err.msg, "no label"));
    CHECK_EQ(parse_labels("leg\n1 x2\n", NULL, 3, &lab, &err), TSEG_FORMAT);
    CHECK(contains(err.msg, "'leg'") && contains(err.msg, "x2") && contains(err.msg, "line 2"));
    CHECK_EQ(parse_labels("leg\n1 2 3\narm\n", NULL, 3, &lab, &err), TSEG_FORMAT);
    CHECK(contains(err.msg, "'arm'") && contains(err.msg, "line 3"));
    CHECK_EQ(parse_labels("leg\n1 2 3\n\narm\n4\n", NULL, 4, &lab, &err), TSEG_FORMAT);
    CHECK(contains(err.msg, "line 3") && contains(err.msg, "empty label"));
    CHECK_EQ(parse_labels("", NULL, 3, &lab, &err), TSEG_FORMAT);
    CHECK_EQ(parse_labels("leg\n1 2-3\n", NULL, 3, &lab, &err), TSEG_FORMAT);
    CHECK_EQ(parse_labels("leg\n99999999999\n", NULL, -1, &lab, &err), TSEG_FORMAT);
    CHECK_EQ(parse_labels("leg\n1\n", NULL, 0, &lab, &err), TSEG_INVAL);
}

static void test_tables(void)
{
    int excluded = -1;
    CHECK(!strcmp(tseg_psb_category_of_id(1, &excluded), "Human"));
    CHECK_EQ(excluded, 0);
    CHECK(!strcmp(tseg_psb_category_of_id(400, NULL), "Fourleg"));
    CHECK(!strcmp(tseg_psb_category_of_id(270, &excluded), "Spring"));
    CHECK_EQ(excluded, 1);
    CHECK(tseg_psb_category_of_id(401, NULL) == NULL);
    CHECK(tseg_psb_category_of_id(0, NULL) == NULL);
    int n = 0;
    while (tseg_psb_category_name(n)) n++;
    CHECK_EQ(n, TSEG_PSB_N_CATEGORIES);
    CHECK(!strcmp(tseg_psb_category_name(13), "Armadillo")); /* Spring is skipped */
    CHECK(!strcmp(tseg_category_canonical("FourLeg"), "Fourleg"));
    CHECK(!strcmp(tseg_category_canonical("human"), "Human"));
    CHECK(!strcmp(tseg_category_canonical("Sphinx"), "Sphinx"));
    CHECK(!strcmp(tseg_label_canonical("Armadillo", "upperLeg"), "upperleg"));
    CHECK(!strcmp(tseg_label_canonical("armadillo", "lowerLeg"), "lowerleg"));
    CHECK(!strcmp(tseg_label_canonical("Teddy", "upperLeg"), "upperLeg"));
    CHECK(!strcmp(tseg_label_canonical(NULL, "upperLeg"), "upperLeg"));
    CHECK(!strcmp(tseg_label_canonical("Armadillo", "head"), "head"));
}

/* ---------------------------------------------------------------- fault injection */

static void test_alloc_failures(void)
{
    const char *seg = "0\n1\n1\n2\n";
    const char *labels = "head\n1 2\nlowerArm\n3\nlowerarm\n4\nfoot\n5 6\n";
    int seg_ok = 0, lab_ok = 0;
    for (long n = 0; n < 200 && !seg_ok; n++) {
        int32_t *ids = NULL, count = 0;
        tseg_error err;
        tseg_alloc_fail_after(n);
        tseg_status rc = tseg_seg_parse("f.seg", seg, strlen(seg), 4, &ids, &count, &err);
        tseg_alloc_fail_after(-1);
        if (rc == TSEG_OK) {
            seg_ok = 1;
            CHECK_EQ(count, 4);
        } else {
            CHECK_EQ(rc, TSEG_NOMEM);
            CHECK(ids == NULL);
        }
        tseg_free(ids);
    }
    CHECK(seg_ok);
    for (long n = 0; n < 500 && !lab_ok; n++) {
        tseg_labels lab;
        memset(&lab, 0, sizeof lab);
        tseg_error err;
        tseg_alloc_fail_after(n);
        tseg_status rc = tseg_labels_parse("f_labels.txt", labels, strlen(labels), "Armadillo",
                                           6, &lab, &err);
        tseg_alloc_fail_after(-1);
        if (rc == TSEG_OK) {
            lab_ok = 1;
            CHECK_EQ(lab.n_labels, 3);
        } else {
            CHECK_EQ(rc, TSEG_NOMEM);
            CHECK(lab.names == NULL && lab.face_label == NULL);
        }
        tseg_labels_free(&lab);
    }
    CHECK(lab_ok);
    int32_t ids[4] = {9, 3, 9, 1}, out[4], m;
    tseg_alloc_fail_after(0);
    CHECK_EQ(tseg_seg_compact(ids, 4, out, &m), TSEG_NOMEM);
    tseg_alloc_fail_after(-1);
}

/* ---------------------------------------------------------------- fuzz-style replay */

/* Mutate a valid input (flip, insert, delete, truncate, duplicate a line) with a fixed seed
   and check the parsers' contracts: OK with consistent output, or FORMAT with the entry name
   in the message; never anything else, never a crash (run under ASan in the sanitizer build). */
static size_t mutate(tseg_rng *rng, const char *src, size_t len, char *out, size_t cap)
{
    static const char alphabet[] = "0123456789 \t\r\n-+x.";
    size_t n = len < cap ? len : cap;
    memcpy(out, src, n);
    int edits = 1 + (int)tseg_rng_below(rng, 4);
    for (int e = 0; e < edits; e++) {
        uint64_t kind = tseg_rng_below(rng, 5);
        size_t pos = n ? (size_t)tseg_rng_below(rng, n) : 0;
        char c = alphabet[tseg_rng_below(rng, sizeof alphabet - 1)];
        if (kind == 0 && n) {
            out[pos] = c;
        } else if (kind == 1 && n + 1 < cap) {
            memmove(out + pos + 1, out + pos, n - pos);
            out[pos] = c;
            n++;
        } else if (kind == 2 && n) {
            memmove(out + pos, out + pos + 1, n - pos - 1);
            n--;
        } else if (kind == 3) {
            n = pos;
        } else if (kind == 4 && n && n * 2 < cap) {
            memcpy(out + n, out, n); /* duplicate everything */
            n *= 2;
        }
    }
    return n;
}

static void test_fuzz_replay(void)
{
    const char *seg = "0\n1\n1\n2\n0\n3\n3\n3\n";
    const char *labels = "body\n1 2 3\nleg\n4 5\nhead\n6 7 8\n";
    char buf[512];
    tseg_rng rng;
    tseg_rng_seed(&rng, 20240607);
    int n_ok = 0, n_format = 0, bad = 0;
    for (int it = 0; it < 4000; it++) {
        int is_seg = it % 2 == 0;
        const char *src = is_seg ? seg : labels;
        size_t n = mutate(&rng, src, strlen(src), buf, sizeof buf - 1);
        buf[n] = 0;
        tseg_error err;
        tseg_error_clear(&err);
        if (is_seg) {
            int32_t *ids = NULL, count = 0;
            int32_t expected = it % 4 == 0 ? 8 : -1;
            tseg_status rc = tseg_seg_parse("fz.seg", buf, n, expected, &ids, &count, &err);
            if (rc == TSEG_OK) {
                n_ok++;
                if (count <= 0 || (expected >= 0 && count != expected)) bad++;
                for (int32_t i = 0; i < count; i++)
                    if (ids[i] < 0) bad++;
            } else if (rc == TSEG_FORMAT) {
                n_format++;
                if (!contains(err.msg, "fz.seg") || ids) bad++;
            } else {
                bad++;
            }
            tseg_free(ids);
        } else {
            tseg_labels lab;
            memset(&lab, 0, sizeof lab);
            int32_t nf = it % 4 == 1 ? 8 : -1;
            tseg_status rc = tseg_labels_parse("fz_labels.txt", buf, n, NULL, nf, &lab, &err);
            if (rc == TSEG_OK) {
                n_ok++;
                if (lab.n_faces <= 0 || (nf > 0 && lab.n_faces != nf)) bad++;
                for (int32_t f = 0; f < lab.n_faces; f++)
                    if (lab.face_label[f] < 0 || lab.face_label[f] >= lab.n_labels) bad++;
            } else if (rc == TSEG_FORMAT) {
                n_format++;
                if (!contains(err.msg, "fz_labels.txt") || lab.face_label) bad++;
            } else {
                bad++;
            }
            tseg_labels_free(&lab);
        }
    }
    CHECK_EQ(bad, 0);
    CHECK(n_ok > 100);     /* some mutations stay valid (e.g. a changed digit) */
    CHECK(n_format > 1000); /* most do not */
    fprintf(stderr, "fuzz replay: %d accepted, %d rejected\n", n_ok, n_format);
}

int main(void)
{
    RUN(test_seg_good);
    RUN(test_seg_errors);
    RUN(test_seg_compact);
    RUN(test_labels_good);
    RUN(test_labels_errors);
    RUN(test_tables);
    RUN(test_alloc_failures);
    RUN(test_fuzz_replay);
    return check_report();
}
