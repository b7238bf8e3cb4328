/* Tests ingest/layout_pending.c: the string -> index map (growth, replacement, allocation
   failures) and the delivery order of pending models at the end of a pass (numeric ids
   ascending, then the other names). */
#define TMP TSEG_TEST_TMP "/layout_pending_tmp"
#include "layout_int.h"
#include "layout_util.h"

#include <stdio.h>
#include <string.h>

static void test_map(void)
{
    strmap m;
    memset(&m, 0, sizeof m);
    CHECK_EQ(tseg_layout_int_map_get(&m, "x"), -1);
    char key[32];
    for (int i = 0; i < 500; i++) {
        snprintf(key, sizeof key, "key%d", i);
        CHECK_EQ(tseg_layout_int_map_put(&m, key, i), TSEG_OK);
    }
    CHECK_EQ(m.n, 500);
    int bad = 0;
    for (int i = 0; i < 500; i++) {
        snprintf(key, sizeof key, "key%d", i);
        if (tseg_layout_int_map_get(&m, key) != i) bad++;
    }
    CHECK_EQ(bad, 0);
    CHECK_EQ(tseg_layout_int_map_put(&m, "key7", 70), TSEG_OK); /* replaces */
    CHECK_EQ(tseg_layout_int_map_get(&m, "key7"), 70);
    CHECK_EQ(m.n, 500);
    CHECK_EQ(tseg_layout_int_map_get(&m, "key500"), -1);
    tseg_alloc_fail_after(0);
    CHECK_EQ(tseg_layout_int_map_put(&m, "new", 1), TSEG_NOMEM);
    tseg_alloc_fail_after(-1);
    CHECK_EQ(tseg_layout_int_map_get(&m, "new"), -1);
    tseg_layout_int_map_free(&m);
    CHECK(m.keys == NULL);
}

/* A labeled folder whose models never complete (no labels files) is delivered at the end,
   numeric names first in ascending order, then the others by name. */
static void test_remaining_order(void)
{
    const test_file fs[] = {
        {"Cup/30.off", "OFF", 0}, {"Cup/4.off", "OFF", 0},    {"Cup/b.off", "OFF", 0},
        {"Cup/a.off", "OFF", 0},  {"Cup/100.off", "OFF", 0},
    };
    char folder[512];
    snprintf(folder, sizeof folder, "%s/remaining", TMP);
    make_dirs(TMP);
    remove_tree(folder);
    CHECK_EQ(write_folder(folder, fs, 5), 0);
    record r;
    memset(&r, 0, sizeof r);
    tseg_error err;
    tseg_layout_summary sum;
    CHECK_EQ(tseg_layout_read(folder, NULL, on_model, &r, &sum, &err), TSEG_OK);
    CHECK_EQ(sum.kind, TSEG_LAYOUT_LABELED);
    CHECK_EQ(r.n, 5);
    const char *expect[5] = {"4", "30", "100", "a", "b"};
    for (int i = 0; i < 5 && i < r.n; i++) CHECK(!strcmp(r.names[i], expect[i]));
}

int main(void)
{
    RUN(test_map);
    RUN(test_remaining_order);
    return check_report();
}
