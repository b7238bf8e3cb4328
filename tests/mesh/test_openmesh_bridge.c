/* Tests mesh/openmesh_bridge.cpp through tseg_mesh_load_*: OBJ, PLY (ascii, binary little and
   big endian), STL (ascii, binary) from memory and from files; face order; the wrapped
   checks for truncation, polygons, bad indices, dropped faces and garbage. */
#include "check.h"
#include "tseg_mesh.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct buf {
    char *data;
    size_t size, cap;
} buf;

static void put(buf *b, const void *p, size_t n)
{
    if (b->size + n > b->cap) {
        b->cap = (b->size + n) * 2 + 256;
        b->data = realloc(b->data, b->cap);
    }
    memcpy(b->data + b->size, p, n);
    b->size += n;
}

static void putf(buf *b, const char *fmt, ...)
{
    char line[512];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    put(b, line, (size_t)n);
}

static void put_u32(buf *b, uint32_t x, int big)
{
    unsigned char c[4];
    for (int i = 0; i < 4; i++)
        c[big ? 3 - i : i] = (unsigned char)(x >> (8 * i));
    put(b, c, 4);
}

static void put_f32(buf *b, float x, int big)
{
    uint32_t u;
    memcpy(&u, &x, 4);
    put_u32(b, u, big);
}

static void make_obj(const tseg_mesh *m, buf *b)
{
    putf(b, "# written by the test\no thing\n");
    for (int v = 0; v < m->n_vertices; v++)
        putf(b, "v %.9g %.9g %.9g\n", m->vertices[3 * v], m->vertices[3 * v + 1],
             m->vertices[3 * v + 2]);
    for (int f = 0; f < m->n_faces; f++)
        putf(b, "f %d %d %d\n", m->faces[3 * f] + 1, m->faces[3 * f + 1] + 1,
             m->faces[3 * f + 2] + 1);
}

static void make_ply(const tseg_mesh *m, buf *b, int binary, int big)
{
    putf(b,
         "ply\nformat %s 1.0\ncomment test\nelement vertex %d\nproperty float x\n"
         "property float y\nproperty float z\nelement face %d\n"
         "property list uchar int vertex_indices\nend_header\n",
         binary ? (big ? "binary_big_endian" : "binary_little_endian") : "ascii", m->n_vertices,
         m->n_faces);
    for (int v = 0; v < m->n_vertices; v++) {
        if (binary)
            for (int k = 0; k < 3; k++)
                put_f32(b, (float)m->vertices[3 * v + k], big);
        else
            putf(b, "%.9g %.9g %.9g\n", m->vertices[3 * v], m->vertices[3 * v + 1],
                 m->vertices[3 * v + 2]);
    }
    for (int f = 0; f < m->n_faces; f++) {
        if (binary) {
            unsigned char three = 3;
            put(b, &three, 1);
            for (int k = 0; k < 3; k++)
                put_u32(b, (uint32_t)m->faces[3 * f + k], big);
        } else {
            putf(b, "3 %d %d %d\n", m->faces[3 * f], m->faces[3 * f + 1], m->faces[3 * f + 2]);
        }
    }
}

static void make_stl(const tseg_mesh *m, buf *b, int binary)
{
    if (binary) {
        char header[80];
        memset(header, ' ', sizeof header);
        memcpy(header, "solid but binary", 16); /* a binary header may start with "solid" */
        put(b, header, 80);
        put_u32(b, (uint32_t)m->n_faces, 0);
    } else {
        putf(b, "solid test\n");
    }
    for (int f = 0; f < m->n_faces; f++) {
        if (binary) {
            for (int k = 0; k < 3; k++)
                put_f32(b, 0.0f, 0);
            for (int c = 0; c < 3; c++)
                for (int k = 0; k < 3; k++)
                    put_f32(b, (float)m->vertices[3 * m->faces[3 * f + c] + k], 0);
            put(b, "\0\0", 2);
        } else {
            putf(b, "facet normal 0 0 0\n outer loop\n");
            for (int c = 0; c < 3; c++) {
                const double *p = m->vertices + 3 * m->faces[3 * f + c];
                putf(b, "  vertex %.9g %.9g %.9g\n", p[0], p[1], p[2]);
            }
            putf(b, " endloop\nendfacet\n");
        }
    }
    if (!binary) putf(b, "endsolid test\n");
}

/* Same faces in the same order, compared by corner positions (STL renumbers vertices). */
static void check_same(const tseg_mesh *ref, const tseg_mesh *m, int same_indices)
{
    CHECK_EQ(m->n_faces, ref->n_faces);
    if (m->n_faces != ref->n_faces) return;
    if (same_indices) CHECK_EQ(m->n_vertices, ref->n_vertices);
    int bad = 0;
    for (int f = 0; f < m->n_faces; f++)
        for (int c = 0; c < 3; c++) {
            if (same_indices && m->faces[3 * f + c] != ref->faces[3 * f + c]) bad++;
            const double *p = m->vertices + 3 * m->faces[3 * f + c];
            const double *q = ref->vertices + 3 * ref->faces[3 * f + c];
            for (int k = 0; k < 3; k++)
                if (fabs(p[k] - q[k]) > 1e-6) bad++;
        }
    CHECK_EQ(bad, 0);
}

static tseg_status load(const char *name, const buf *b, tseg_mesh *m, tseg_error *err,
                        int triangulate)
{
    tseg_mesh_load_params p;
    tseg_mesh_load_params_init(&p);
    p.triangulate = triangulate;
    tseg_error_clear(err);
    return tseg_mesh_load_memory(name, b->data, b->size, &p, m, err);
}

static void test_round_trips(void)
{
    tseg_mesh ref = {0}, m = {0};
    tseg_error err;
    CHECK_EQ(tseg_shape_sphere(2, &ref), TSEG_OK);
    struct {
        const char *name;
        int kind, binary, big, same_indices;
    } cases[] = {
        {"s.obj", 0, 0, 0, 1},
        {"s.ply", 1, 0, 0, 1},
        {"s_le.ply", 1, 1, 0, 1},
        {"s_be.ply", 1, 1, 1, 1},
        {"s.stl", 2, 0, 0, 0},
        {"s_bin.stl", 2, 1, 0, 0},
        {"no-extension-obj", 0, 0, 0, 1},
        {"no-extension-ply", 1, 1, 0, 1},
        {"no-extension-stl", 2, 1, 0, 0},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        buf b = {0};
        if (cases[i].kind == 0) make_obj(&ref, &b);
        if (cases[i].kind == 1) make_ply(&ref, &b, cases[i].binary, cases[i].big);
        if (cases[i].kind == 2) make_stl(&ref, &b, cases[i].binary);
        tseg_status rc = load(cases[i].name, &b, &m, &err, 0);
        if (rc != TSEG_OK) fprintf(stderr, "   %s: %s\n", cases[i].name, err.msg);
        CHECK_EQ(rc, TSEG_OK);
        check_same(&ref, &m, cases[i].same_indices);
        uint64_t h = tseg_mesh_hash(&m);
        tseg_mesh_free(&m);
        /* The same bytes from a file. */
        if (strchr(cases[i].name, '.')) {
            char path[512];
            snprintf(path, sizeof path, "%s/test_bridge_%s", TSEG_TEST_TMP, cases[i].name);
            FILE *fp = fopen(path, "wb");
            CHECK(fp != NULL);
            if (fp) {
                fwrite(b.data, 1, b.size, fp);
                fclose(fp);
            }
            CHECK_EQ(tseg_mesh_load_file(path, NULL, &m, &err), TSEG_OK);
            CHECK(tseg_mesh_hash(&m) == h);
            tseg_mesh_free(&m);
            remove(path);
        }
        free(b.data);
    }
    /* An explicit format overrides the name. */
    buf b = {0};
    make_ply(&ref, &b, 0, 0);
    tseg_mesh_load_params p;
    tseg_mesh_load_params_init(&p);
    p.format = TSEG_MESH_FORMAT_PLY;
    CHECK_EQ(tseg_mesh_load_memory("misnamed.obj", b.data, b.size, &p, &m, &err), TSEG_OK);
    CHECK_EQ(m.n_faces, ref.n_faces);
    tseg_mesh_free(&m);
    free(b.data);
    tseg_mesh_free(&ref);
}

static void expect(const char *name, const char *text, size_t size, const char *needle)
{
    tseg_mesh m = {0};
    tseg_error err;
    tseg_error_clear(&err);
    tseg_status rc = tseg_mesh_load_memory(name, text, size, NULL, &m, &err);
    CHECK_EQ(rc, TSEG_FORMAT);
    CHECK(m.faces == NULL && m.vertices == NULL && m.n_faces == 0);
    CHECK(strstr(err.msg, name) != NULL);
    if (!strstr(err.msg, needle)) {
        fprintf(stderr, "   %s: message '%s' lacks '%s'\n", name, err.msg, needle);
        CHECK(0);
    }
}

#define EXPECT(name, text, needle) expect(name, text, strlen(text), needle)

static void test_errors(void)
{
    /* A quad is triangulated by default, refused when triangulation is off. */
    static const char quad[] = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
    tseg_mesh m = {0};
    tseg_error err;
    CHECK_EQ(tseg_mesh_load_memory("quad.obj", quad, strlen(quad), NULL, &m, &err), TSEG_OK);
    CHECK(m.n_faces == 2 && m.origin && tseg_mesh_input_faces(&m) == 1);
    tseg_mesh_free(&m);
    tseg_mesh_load_params p;
    tseg_mesh_load_params_init(&p);
    p.triangulate = 0;
    CHECK_EQ(tseg_mesh_load_memory("quad.obj", quad, strlen(quad), &p, &m, &err), TSEG_FORMAT);
    CHECK(strstr(err.msg, "polygon") != NULL);
    EXPECT("range.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 9\n", "out of range");
    EXPECT("nan.obj", "v 0 0 nan\nv 1 0 0\nv 1 1 0\nf 1 2 3\n", "line 1: non-finite");
    EXPECT("deg.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 1 3\n", "face order");
    EXPECT("empty.obj", "# nothing here\n", "empty");
    EXPECT("assert.obj", "v 0 1 0\nv 0 0 1\nf f /1 2 4\n", "line 3: face 0: malformed corner");
    EXPECT("short.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n", "line 3: face 0 has 2 corner(s)");
    EXPECT("rel.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n", "line 4: face 0: vertex index");
    EXPECT("tex.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1 2/1 3/1\n", "texture coordinate");
    EXPECT("kw.obj", "v 0 0 0\nbogus 1 2\n", "line 2: unknown OBJ statement 'bogus'");
    EXPECT("cont.obj", "v 0 0 \\\n0\n", "line 1: line continuation");
    EXPECT("version.ply", "ply\nformat ascii ertex1.0\nend_header\n", "line 2: expected 'format");
    EXPECT("elem.ply", "ply\nformat ascii 1.0\nelement edge 3\nend_header\n",
           "line 3: unsupported element 'edge'");
    EXPECT("garbage.obj", "\x7f\x45\x4c\x46\x02\x01\x01", "unexpected byte");
    expect("zero.ply", "", 0, "empty");
    EXPECT("noend.ply", "ply\nformat ascii 1.0\nelement vertex 3\n", "end_header");
    EXPECT("noformat.ply", "ply\nelement vertex 0\nelement face 0\nend_header\n", "format");
    EXPECT("kw.ply", "ply\nformat ascii 1.0\nbogus\nend_header\n", "bogus");
    const char *head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                       "property float y\nproperty float z\nelement face 1\n"
                       "property list uchar int vertex_indices\nend_header\n";
    char text[1024];
    snprintf(text, sizeof text, "%s0 0 0\n1 0 0\n0 1 0\n3 0 1", head);
    EXPECT("trunc.ply", text, "expected 3 vertex indices");
    snprintf(text, sizeof text, "%s0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n7 7\n", head);
    EXPECT("extra.ply", text, "after the last face");
    snprintf(text, sizeof text, "%s0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n", head);
    EXPECT("range.ply", text, "out of range");
    snprintf(text, sizeof text, "%s0 0 0\n1 0 inf\n0 1 0\n3 0 1 2\n", head);
    EXPECT("inf.ply", text, "non-finite");
    /* Truncated binary PLY and STL. */
    tseg_mesh s = {0};
    CHECK_EQ(tseg_shape_sphere(1, &s), TSEG_OK);
    buf b = {0};
    make_ply(&s, &b, 1, 0);
    expect("trunc_bin.ply", b.data, b.size - 5, "truncated");
    free(b.data);
    memset(&b, 0, sizeof b);
    make_stl(&s, &b, 1);
    expect("trunc.stl", b.data, b.size - 7, "truncated");
    expect("tiny.stl", b.data, 40, "truncated");
    EXPECT("words.stl",
           "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
           "vertex 0 1 0\nendloop\nendfacet\nfacet\nendsolid x\n",
           "line 10: expected 'normal'");
    EXPECT("nanstl.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 nan\n",
           "line 4: non-finite");
    free(b.data);
    /* A degenerate STL triangle (OpenMesh drops it): refused, face order cannot be kept. */
    s.faces[2] = s.faces[1];
    memset(&b, 0, sizeof b);
    make_stl(&s, &b, 1);
    expect("deg.stl", b.data, b.size, "face order");
    free(b.data);
    memset(&b, 0, sizeof b);
    make_stl(&s, &b, 0);
    expect("deg_ascii.stl", b.data, b.size, "face order");
    free(b.data);
    tseg_mesh_free(&s);
}

static void test_triangulate_and_nonmanifold(void)
{
    tseg_mesh m = {0};
    tseg_error err;
    buf b = {0};
    putf(&b, "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nf 1 2 3 4\nf 1 2 5\n");
    CHECK_EQ(load("quad.obj", &b, &m, &err, 1), TSEG_OK);
    CHECK_EQ(m.n_faces, 3);
    CHECK_EQ(m.faces[6], 0);
    CHECK_EQ(m.faces[8], 4);
    tseg_mesh_free(&m);
    free(b.data);
    /* Three faces on one edge and a duplicate: all kept, in order. */
    memset(&b, 0, sizeof b);
    putf(&b, "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\nf 1 2 3\n");
    CHECK_EQ(load("nm.obj", &b, &m, &err, 0), TSEG_OK);
    CHECK_EQ(m.n_faces, 4);
    CHECK_EQ(m.faces[5], 3);
    CHECK_EQ(m.faces[8], 4);
    tseg_mesh_free(&m);
    free(b.data);
}

static void test_alloc_failures(void)
{
    /* Our allocations around OpenMesh (the check's copy, the output arrays) fail cleanly;
       OpenMesh's own allocations cannot be injected. */
    tseg_mesh ref = {0};
    CHECK_EQ(tseg_shape_sphere(1, &ref), TSEG_OK);
    for (int kind = 0; kind < 3; kind++) {
        buf b = {0};
        const char *name = kind == 0 ? "a.obj" : kind == 1 ? "a.ply" : "a.stl";
        if (kind == 0) make_obj(&ref, &b);
        if (kind == 1) make_ply(&ref, &b, 1, 0);
        if (kind == 2) make_stl(&ref, &b, 1);
        int ok = 0;
        for (long n = 0; n < 20 && !ok; n++) {
            tseg_mesh m = {0};
            tseg_error err;
            tseg_alloc_fail_after(n);
            tseg_status rc = tseg_mesh_load_memory(name, b.data, b.size, NULL, &m, &err);
            tseg_alloc_fail_after(-1);
            if (rc == TSEG_OK) {
                ok = 1;
                CHECK_EQ(m.n_faces, ref.n_faces);
            } else {
                CHECK_EQ(rc, TSEG_NOMEM);
                CHECK(m.faces == NULL && m.vertices == NULL);
            }
            tseg_mesh_free(&m);
        }
        CHECK(ok);
        free(b.data);
    }
    tseg_mesh_free(&ref);
}

int main(void)
{
    RUN(test_round_trips);
    RUN(test_errors);
    RUN(test_triangulate_and_nonmanifold);
    RUN(test_alloc_failures);
    return check_report();
}
