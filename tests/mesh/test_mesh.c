/* Tests mesh/mesh.c: file vs memory loading, copy, free, validate, hash, format dispatch. */
#include "check.h"
#include "tseg_mesh.h"

#include <stdio.h>
#include <string.h>

static void test_file_equals_memory(void)
{
    tseg_mesh sphere = {0}, from_file = {0}, from_mem = {0};
    tseg_error err;
    CHECK_EQ(tseg_shape_sphere(3, &sphere), TSEG_OK);
    const char *path = TSEG_TEST_TMP "/test_mesh_sphere.off";
    CHECK_EQ(tseg_mesh_save_off(&sphere, path, &err), TSEG_OK);
    CHECK_EQ(tseg_mesh_load_file(path, NULL, &from_file, &err), TSEG_OK);
    /* Read the bytes back and load from memory under a name without an extension. */
    FILE *fp = fopen(path, "rb");
    CHECK(fp != NULL);
    static char buf[1 << 20];
    size_t n = fp ? fread(buf, 1, sizeof buf, fp) : 0;
    if (fp) fclose(fp);
    CHECK(n > 0 && n < sizeof buf);
    CHECK_EQ(tseg_mesh_load_memory("entry-without-extension", buf, n, NULL, &from_mem, &err),
             TSEG_OK);
    CHECK_EQ(from_file.n_faces, sphere.n_faces);
    CHECK_EQ(from_mem.n_faces, sphere.n_faces);
    CHECK(tseg_mesh_hash(&from_file) == tseg_mesh_hash(&sphere));
    CHECK(tseg_mesh_hash(&from_mem) == tseg_mesh_hash(&sphere));
    CHECK(memcmp(from_file.vertices, sphere.vertices,
                 (size_t)sphere.n_vertices * 3 * sizeof(double)) == 0);
    CHECK(memcmp(from_mem.faces, sphere.faces, (size_t)sphere.n_faces * 3 * sizeof(int32_t)) == 0);
    remove(path);
    tseg_mesh_free(&sphere);
    tseg_mesh_free(&from_file);
    tseg_mesh_free(&from_mem);
}

static void test_missing_file(void)
{
    tseg_mesh m = {0};
    tseg_error err;
    tseg_status rc = tseg_mesh_load_file(TSEG_TEST_TMP "/does/not/exist.off", NULL, &m, &err);
    CHECK_EQ(rc, TSEG_NOTFOUND);
    CHECK(strstr(err.msg, "exist.off") != NULL);
    CHECK_EQ(tseg_mesh_load_memory("x.off", "", 0, NULL, &m, &err), TSEG_FORMAT);
    CHECK(strstr(err.msg, "x.off") != NULL);
    CHECK_EQ(tseg_mesh_load_memory("noext", "hello world", 11, NULL, &m, &err), TSEG_FORMAT);
    CHECK(strstr(err.msg, "unknown mesh format") != NULL);
}

static void test_copy_hash_validate(void)
{
    tseg_mesh box = {0}, copy = {0};
    tseg_error err;
    CHECK_EQ(tseg_shape_box(1, 2, 3, 2, &box), TSEG_OK);
    CHECK_EQ(tseg_mesh_copy(&box, &copy), TSEG_OK);
    CHECK(copy.vertices != box.vertices);
    CHECK(tseg_mesh_hash(&copy) == tseg_mesh_hash(&box));
    CHECK_EQ(tseg_mesh_validate(&copy, "copy", &err), TSEG_OK);
    /* Any change shows in the hash; -0.0 and 0.0 hash the same. */
    uint64_t h = tseg_mesh_hash(&copy);
    int32_t t = copy.faces[0];
    copy.faces[0] = copy.faces[1];
    copy.faces[1] = t;
    CHECK(tseg_mesh_hash(&copy) != h);
    copy.faces[1] = copy.faces[0];
    copy.faces[0] = t;
    CHECK(tseg_mesh_hash(&copy) == h);
    for (int i = 0; i < copy.n_vertices * 3; i++)
        if (copy.vertices[i] == 0.0) copy.vertices[i] = -0.0;
    CHECK(tseg_mesh_hash(&copy) == h);
    copy.vertices[4] += 1e-12;
    CHECK(tseg_mesh_hash(&copy) != h);
    /* Validation names the bad element. */
    copy.vertices[7] = NAN;
    CHECK_EQ(tseg_mesh_validate(&copy, "copy", &err), TSEG_FORMAT);
    CHECK(strstr(err.msg, "vertex 2") != NULL);
    copy.vertices[7] = 0;
    copy.faces[5] = copy.n_vertices;
    CHECK_EQ(tseg_mesh_validate(&copy, "copy", &err), TSEG_FORMAT);
    CHECK(strstr(err.msg, "face 1") != NULL);
    tseg_mesh_free(&copy);
    tseg_mesh_free(&copy); /* double free is a no-op */
    tseg_mesh_free(NULL);
    CHECK_EQ(tseg_mesh_validate(&copy, "empty", &err), TSEG_FORMAT);
    /* Copy under allocation failure. */
    for (long n = 0; n < 3; n++) {
        tseg_alloc_fail_after(n);
        tseg_status rc = tseg_mesh_copy(&box, &copy);
        tseg_alloc_fail_after(-1);
        CHECK_EQ(rc, n < 2 ? TSEG_NOMEM : TSEG_OK);
        tseg_mesh_free(&copy);
    }
    tseg_mesh_free(&box);
}

/* The malformed-input corpus, for every reader: each case must fail with TSEG_FORMAT and a
   message naming the file (and the line, for text formats), or load when the defect is a
   documented repair. */
typedef struct corpus_case {
    const char *name, *text;
    tseg_status expect;
    const char *needle;
} corpus_case;

static void test_corpus(void)
{
    static const corpus_case cases[] = {
        /* truncated */
        {"t.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1", TSEG_FORMAT, "truncated"},
        {"t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2", TSEG_FORMAT, "line 4"},
        {"t.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n", TSEG_FORMAT,
         "end_header"},
        {"t.stl", "solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n", TSEG_FORMAT,
         "truncated"},
        /* wrong counts */
        {"c.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n#   padding   padding\n", TSEG_FORMAT,
         "expected 2 faces"},
        {"c.ply",
         "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
         "property float z\nelement face 2\nproperty list uchar int vertex_indices\n"
         "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
         TSEG_FORMAT, "truncated"},
        /* NaN / inf */
        {"n.off", "OFF\n3 1 0\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n", TSEG_FORMAT, "line 4"},
        {"n.obj", "v 0 0 0\nv 1 inf 0\nv 0 1 0\nf 1 2 3\n", TSEG_FORMAT, "line 2"},
        {"n.stl",
         "solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 -inf 0\n"
         "endloop\nendfacet\nendsolid a\n",
         TSEG_FORMAT, "line 6"},
        /* out-of-range indices */
        {"r.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", TSEG_FORMAT, "line 6"},
        {"r.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", TSEG_FORMAT, "line 4"},
        {"r.ply",
         "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
         "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
         "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n",
         TSEG_FORMAT, "line 13"},
        /* repeated indices: OFF and PLY keep them (documented repair), OBJ and STL refuse
           (OpenMesh would drop them) */
        {"d.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 0 2\n", TSEG_OK, NULL},
        {"d.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 1 3\n", TSEG_FORMAT, "line 4"},
        {"d.ply",
         "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
         "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
         "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 0 2\n",
         TSEG_OK, NULL},
        {"d.stl",
         "solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 0 0 0\nvertex 0 1 0\n"
         "endloop\nendfacet\nendsolid a\n",
         TSEG_FORMAT, "repeats a corner"},
        /* degenerate (collinear) faces and non-manifold edges load; topology handles them */
        {"g.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n2 0 0\n3 0 1 2\n", TSEG_OK, NULL},
        {"m.off", "OFF\n5 3 0\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n3 0 1 2\n3 1 0 3\n3 0 1 4\n",
         TSEG_OK, NULL},
        {"m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n",
         TSEG_OK, NULL},
        /* empty meshes */
        {"e.off", "OFF\n0 0 0\n", TSEG_FORMAT, "empty"},
        {"e.obj", "# no geometry\n", TSEG_FORMAT, "empty"},
        {"e.ply",
         "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
         "property float z\nelement face 0\nproperty list uchar int vertex_indices\n"
         "end_header\n",
         TSEG_FORMAT, "empty"},
        {"e.stl", "solid a\nendsolid a\n", TSEG_FORMAT, "empty"},
        /* binary garbage */
        {"b.off", "OFF\n\x01\x02\xff", TSEG_FORMAT, "line 2"},
        {"b.obj", "\xff\xfe\x00\x01", TSEG_FORMAT, "line 1"},
        {"b.ply", "\x89PNG\r\n", TSEG_FORMAT, "ply"},
        {"b.stl", "\x13\x37", TSEG_FORMAT, "truncated"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const corpus_case *c = &cases[i];
        tseg_mesh m = {0};
        tseg_error err;
        tseg_error_clear(&err);
        size_t n = strlen(c->text);
        if (strcmp(c->name, "b.obj") == 0) n = 4; /* keep its embedded NUL */
        tseg_status rc = tseg_mesh_load_memory(c->name, c->text, n, NULL, &m, &err);
        if (rc != c->expect ||
            (c->needle && (!strstr(err.msg, c->needle) || !strstr(err.msg, c->name)))) {
            fprintf(stderr, "   %s: status %d, message '%s'\n", c->name, (int)rc, err.msg);
            CHECK(0);
        }
        if (rc == TSEG_OK) {
            tseg_topology t;
            CHECK_EQ(tseg_topology_build(&m, &t, &err), TSEG_OK);
            tseg_topology_free(&t);
        } else {
            CHECK(m.faces == NULL && m.vertices == NULL);
        }
        tseg_mesh_free(&m);
        /* Zero-length buffer under the same name. */
        CHECK_EQ(tseg_mesh_load_memory(c->name, c->text, 0, NULL, &m, &err), TSEG_FORMAT);
        CHECK(strstr(err.msg, c->name) != NULL);
    }
}

/*
 * The face limit (max_faces): a mesh over it is refused naming the file, its face count and
 * the limit, in every format; OFF from its header, before the faces are read (bad face lines
 * behind the header do not matter then); 0 lifts it.
 */
static void test_face_limit(void)
{
    static const char quad_off[] = "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n";
    static const char quad_obj[] = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n";
    static const char bad_faces_off[] =
        "OFF\n3 3 0\n0 0 0\n1 0 0\n0 1 0\nnot a face line\nnot a face line\nnot a face\n";
    tseg_mesh_load_params params;
    tseg_mesh_load_params_init(&params);
    CHECK_EQ(params.max_faces, TSEG_MESH_MAX_FACES);
    tseg_mesh m = {0};
    tseg_error err;
    params.max_faces = 2;
    CHECK_EQ(tseg_mesh_load_memory("big.off", bad_faces_off, sizeof bad_faces_off - 1, &params,
                                   &m, &err),
             TSEG_FORMAT);
    CHECK(strstr(err.msg, "big.off: 3 faces, more than the limit of 2 faces") != NULL);
    CHECK(m.faces == NULL && m.n_faces == 0);

    params.max_faces = 1;
    CHECK_EQ(tseg_mesh_load_memory("quad.off", quad_off, sizeof quad_off - 1, &params, &m, &err),
             TSEG_FORMAT);
    CHECK(strstr(err.msg, "quad.off: 2 faces, more than the limit of 1 faces") != NULL);
    CHECK_EQ(tseg_mesh_load_memory("quad.obj", quad_obj, sizeof quad_obj - 1, &params, &m, &err),
             TSEG_FORMAT);
    /* OBJ: refused from its counted 'f' statements (mesh/face_limit.c) */
    CHECK(strstr(err.msg, "quad.obj: more than the limit of 1 faces") != NULL);
    CHECK(m.faces == NULL && m.n_faces == 0);

    params.max_faces = 2;
    CHECK_EQ(tseg_mesh_load_memory("quad.off", quad_off, sizeof quad_off - 1, &params, &m, &err),
             TSEG_OK);
    CHECK_EQ(m.n_faces, 2);
    tseg_mesh_free(&m);
    params.max_faces = 0;
    CHECK_EQ(tseg_mesh_load_memory("quad.obj", quad_obj, sizeof quad_obj - 1, &params, &m, &err),
             TSEG_OK);
    CHECK_EQ(m.n_faces, 2);
    tseg_mesh_free(&m);
}

int main(void)
{
    RUN(test_file_equals_memory);
    RUN(test_missing_file);
    RUN(test_copy_hash_validate);
    RUN(test_corpus);
    RUN(test_face_limit);
    return check_report();
}
