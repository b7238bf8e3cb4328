/* Tests ingest/layout_classify.c: the entry-name patterns of the PSB, the labeled PSB and
   manifests (roots, keys, the k of .seg files, mismatched ids), and which entry decides the
   layout of an archive. */
#include "check.h"
#include "layout_int.h"

#include <string.h>

static void test_psb_patterns(void)
{
    match m;
    CHECK(tseg_layout_int_classify_psb("P/data/off/12.off", &m));
    CHECK_EQ(m.role, ROLE_MESH);
    CHECK_EQ(m.root_len, 2); /* "P/" */
    CHECK_EQ(m.key_len, 2);
    CHECK(!strncmp(m.key, "12", 2));
    CHECK(tseg_layout_int_classify_psb("data/seg/Benchmark/12/12_10.seg", &m));
    CHECK_EQ(m.role, ROLE_SEG);
    CHECK_EQ(m.root_len, 0);
    CHECK_EQ(m.k, 10);
    CHECK(!strncmp(m.key, "12", m.key_len));
    CHECK(tseg_layout_int_classify_psb("x/y/data/README.txt", &m));
    CHECK_EQ(m.role, ROLE_README);
    CHECK_EQ(m.root_len, 4);
    CHECK(!tseg_layout_int_classify_psb("data/seg/Benchmark/4/5_0.seg", &m)); /* wrong folder */
    CHECK(!tseg_layout_int_classify_psb("data/seg/Benchmark/4/4_x.seg", &m));
    CHECK(!tseg_layout_int_classify_psb("data/seg/Benchmark/4/notes.txt", &m));
    CHECK(!tseg_layout_int_classify_psb("P/README.txt", &m));
}

static void test_labeled_patterns(void)
{
    match m;
    CHECK(tseg_layout_int_classify_labeled("L/Human/3_labels.txt", &m));
    CHECK_EQ(m.role, ROLE_LABELS);
    CHECK_EQ(m.root_len, 2);
    CHECK_EQ(m.key_len, strlen("L/Human/3"));
    CHECK_EQ(m.category_len, 5);
    CHECK(!strncmp(m.category, "Human", 5));
    CHECK(tseg_layout_int_classify_labeled("L/Human/3.OFF", &m));
    CHECK_EQ(m.role, ROLE_MESH);
    CHECK_EQ(m.key_len, strlen("L/Human/3"));
    CHECK(!tseg_layout_int_classify_labeled("3.off", &m)); /* no category folder */
    CHECK(!tseg_layout_int_classify_labeled("Human/3.txt", &m));
}

static void test_detect(void)
{
    tseg_layout_kind k = TSEG_LAYOUT_AUTO;
    CHECK(tseg_layout_int_is_manifest("coll/manifest.tsv"));
    CHECK(!tseg_layout_int_is_manifest("coll/manifest.tsv.bak"));
    CHECK(tseg_layout_int_detect_entry("coll/manifest.tsv", &k));
    CHECK_EQ(k, TSEG_LAYOUT_MANIFEST);
    CHECK(tseg_layout_int_detect_entry("P/data/off/1.off", &k));
    CHECK_EQ(k, TSEG_LAYOUT_PSB);
    CHECK(tseg_layout_int_detect_entry("Chair/101.off", &k));
    CHECK_EQ(k, TSEG_LAYOUT_LABELED);
    CHECK(!tseg_layout_int_detect_entry("P/data/README.txt", &k)); /* does not decide */
    CHECK(!tseg_layout_int_detect_entry("notes.txt", &k));
}

static void test_pieces(void)
{
    CHECK_EQ(tseg_layout_int_id_of("0042", 4), 42);
    CHECK_EQ(tseg_layout_int_id_of("12a", 3), -1);
    CHECK_EQ(tseg_layout_int_id_of("1234567890", 10), -1); /* more than 9 digits */
    CHECK_EQ(tseg_layout_int_id_of("", 0), -1);
    CHECK(tseg_layout_int_ends_with_ci("a/B.SEG", 7, ".seg"));
    CHECK(!tseg_layout_int_ends_with_ci(".seg", 4, ".seg")); /* nothing before the suffix */
    CHECK(!strcmp(tseg_layout_int_base_name("a/b/c.off"), "c.off"));
    CHECK(!strcmp(tseg_layout_int_base_name("c.off"), "c.off"));
    const char *p = "//a//bc/", *c = NULL;
    size_t len = 0;
    CHECK(tseg_layout_int_next_component(&p, &c, &len));
    CHECK(len == 1 && c[0] == 'a');
    CHECK(tseg_layout_int_next_component(&p, &c, &len));
    CHECK(len == 2 && !strncmp(c, "bc", 2));
    CHECK(!tseg_layout_int_next_component(&p, &c, &len));
}

int main(void)
{
    RUN(test_psb_patterns);
    RUN(test_labeled_patterns);
    RUN(test_detect);
    RUN(test_pieces);
    return check_report();
}
