/*
 * test_store_shapes.c - index/store_shapes.c: collections, shape lookup by name and hash
 * (twins share a hash), the unique name, mesh and signature round trips.
 */
#include "check.h"
#include "store_fixture.h"
#include "tseg_index.h"
#include "tseg_mesh.h"

#include <string.h>

static void test_shapes(void)
{
    tseg_error err;
    fixture fx;
    tseg_mesh back = {0};
    if (!fixture_shapes(&fx, "store_shapes.db")) {
        fixture_close(&fx);
        return;
    }
    tseg_store *store = fx.store;
    const tseg_mesh mesh = fx.mesh;
    const tseg_shape_info info = fx.info;
    int64_t id = fx.id, twin_id = fx.twin_id, coll = fx.coll, coll2 = 0, found = 0;
    CHECK_EQ(tseg_store_collection(store, "psb", "other", &coll2, &err), TSEG_OK);
    CHECK_EQ(coll, coll2);

    CHECK_EQ(tseg_store_find_shape_by_hash(store, info.content_hash, &found, &err), TSEG_OK);
    CHECK_EQ(found, id); /* the lowest id: "12-twin" has the same mesh */
    CHECK_EQ(tseg_store_find_shape_by_name(store, "12", &found, &err), TSEG_OK);
    CHECK_EQ(found, id);
    CHECK_EQ(tseg_store_find_shape_by_name(store, "13", &found, &err), TSEG_NOTFOUND);
    CHECK_EQ(tseg_store_find_shape_by_hash(store, info.content_hash + 1, &found, &err),
             TSEG_NOTFOUND);

    /* Same name again: refused, and the failed call leaves nothing behind. */
    tseg_shape_info dup = info;
    dup.content_hash = info.content_hash + 7;
    CHECK_EQ(tseg_store_insert_shape(store, &dup, &mesh, fx.sig, 256, NULL, &err), TSEG_DB);
    CHECK(strstr(err.msg, "UNIQUE") != NULL);
    CHECK_EQ(tseg_store_find_shape_by_hash(store, dup.content_hash, &found, &err),
             TSEG_NOTFOUND);
    /* The same mesh under another name is another shape (the PSB has such pairs). */
    CHECK_EQ(tseg_store_find_shape(store, "12-twin", info.content_hash, &found, &err), TSEG_OK);
    CHECK_EQ(found, twin_id);
    CHECK_EQ(tseg_store_find_shape(store, "12", info.content_hash + 1, &found, &err),
             TSEG_NOTFOUND);

    CHECK_EQ(tseg_store_load_mesh(store, id, &back, &err), TSEG_OK);
    CHECK_EQ(back.n_vertices, mesh.n_vertices);
    CHECK_EQ(back.n_faces, mesh.n_faces);
    CHECK(!memcmp(back.vertices, mesh.vertices, sizeof(double) * 3 * (size_t)mesh.n_vertices));
    CHECK(!memcmp(back.faces, mesh.faces, sizeof(int32_t) * 3 * (size_t)mesh.n_faces));
    CHECK_EQ(tseg_mesh_hash(&back), info.content_hash);
    tseg_mesh_free(&back);
    CHECK_EQ(tseg_store_load_mesh(store, id + 100, &back, &err), TSEG_NOTFOUND);

    tseg_shape_list list;
    CHECK_EQ(tseg_store_list_shapes(store, &list, &err), TSEG_OK);
    CHECK_EQ(list.n, 2);
    if (list.n == 2) {
        CHECK(!strcmp(list.shapes[0].name, "12"));
        CHECK(!strcmp(list.shapes[0].category, "Human"));
        CHECK(!strcmp(list.shapes[0].source_entry, "data/off/12.off"));
        CHECK(list.shapes[0].content_hash == info.content_hash);
        CHECK_EQ(list.shapes[0].n_faces, mesh.n_faces);
        CHECK_EQ(list.shapes[0].collection_id, coll);
    }
    tseg_shape_list_free(&list);
    fixture_close(&fx);
}

static void test_signatures(void)
{
    tseg_error err;
    fixture fx;
    if (!fixture_shapes(&fx, "store_signatures.db")) {
        fixture_close(&fx);
        return;
    }
    tseg_store *store = fx.store;
    int64_t *ids = NULL;
    double *sigs = NULL;
    int64_t n = 0;
    int32_t dims = 0;
    CHECK_EQ(tseg_store_load_signatures(store, &ids, &sigs, &n, &dims, &err), TSEG_OK);
    CHECK_EQ(n, 2);
    CHECK_EQ(dims, 256);
    if (n == 2) {
        CHECK_EQ(ids[0], fx.id);
        CHECK(!memcmp(sigs, fx.sig, sizeof fx.sig));
    }
    tseg_free(ids);
    tseg_free(sigs);

    /* Every stored signature has 256 values: a build computing another length is refused. */
    CHECK_EQ(tseg_store_signature_dims(store, &dims, &n, &err), TSEG_OK);
    CHECK_EQ(dims, 256);
    CHECK_EQ(n, 2);
    CHECK_EQ(tseg_store_require_signature_dims(store, 256, &err), TSEG_OK);
    CHECK_EQ(tseg_store_require_signature_dims(store, 324, &err), TSEG_DB);
    CHECK(strstr(err.msg, db_path) != NULL);
    fixture_close(&fx);
}

int main(void)
{
    RUN(test_shapes);
    RUN(test_signatures);
    return check_report();
}
