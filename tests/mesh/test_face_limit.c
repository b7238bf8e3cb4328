/*
 * Tests mesh/face_limit.c: with max_faces = 10, a file over the limit is refused naming the
 * file and the limit in every format, from its header (OFF, PLY: headers declaring two
 * billion faces, which a reader would try to allocate), its count (binary STL) or its counted
 * statements (OBJ, ASCII STL), from memory and from a file, also from a file larger than the
 * first block the loader checks before reading the rest. A mesh at the limit is not refused
 * for its size; max_faces = 0 lifts the limit.
 */
#include "check.h"
#include "tseg_mesh.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define LIMIT 10

typedef struct buf {
    char *data;
    size_t size, cap;
} buf;

static void put(buf *b, const void *bytes, size_t n)
{
    if (b->size + n > b->cap) {
        b->cap = (b->size + n) * 2;
        b->data = realloc(b->data, b->cap);
    }
    memcpy(b->data + b->size, bytes, n);
    b->size += n;
}

static void puts_buf(buf *b, const char *s)
{
    put(b, s, strlen(s));
}

/* Text padding up to at least 'total' bytes with lines the format ignores. */
static void pad(buf *b, const char *comment_line, size_t total)
{
    while (b->size < total) puts_buf(b, comment_line);
}

static void obj(buf *b, int n_faces, size_t padding)
{
    puts_buf(b, "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n");
    pad(b, "# padding padding padding padding padding padding padding padding\n", padding);
    for (int f = 0; f < n_faces; f++) puts_buf(b, f % 2 ? "f 1 2 3\n" : "  f 1 3 4\n");
}

static void ascii_stl(buf *b, int n_faces, size_t padding)
{
    puts_buf(b, "solid t\n");
    for (int f = 0; f < n_faces; f++) {
        char facet[256];
        snprintf(facet, sizeof facet,
                 "facet normal 0 0 1\n outer loop\n  vertex %d 0 0\n  vertex %d 1 0\n"
                 "  vertex %d 0 1\n endloop\nendfacet\n", f, f, f);
        puts_buf(b, facet);
    }
    puts_buf(b, "endsolid t\n");
    pad(b, "                                                               \n", padding);
}

static void binary_stl(buf *b, uint32_t n_faces)
{
    char header[80] = "binary stl";
    put(b, header, 80);
    put(b, &n_faces, 4);
    float tri[12] = {0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0};
    uint16_t attr = 0;
    for (uint32_t f = 0; f < n_faces; f++) {
        tri[3] = (float)f;
        put(b, tri, sizeof tri);
        put(b, &attr, 2);
    }
}

/* Load b (as name) from memory and from a file; both refused for the limit or not. */
static void expect(const char *name, const buf *b, int refused)
{
    tseg_mesh_load_params lp;
    tseg_mesh_load_params_init(&lp);
    lp.max_faces = LIMIT;
    tseg_mesh m = {0};
    tseg_error err;
    tseg_status rc = tseg_mesh_load_memory(name, b->data, b->size, &lp, &m, &err);
    int said = rc == TSEG_FORMAT && strstr(err.msg, "limit of 10 faces") && strstr(err.msg, name);
    if (said != refused) fprintf(stderr, "%s (memory): %s\n", name, err.msg);
    CHECK_EQ(said, refused);
    tseg_mesh_free(&m);

    char path[1024];
    snprintf(path, sizeof path, "%s/%s", TSEG_TEST_TMP, name);
    FILE *fp = fopen(path, "wb");
    CHECK(fp != NULL);
    if (!fp) return;
    fwrite(b->data, 1, b->size, fp);
    fclose(fp);
    rc = tseg_mesh_load_file(path, &lp, &m, &err);
    said = rc == TSEG_FORMAT && strstr(err.msg, "limit of 10 faces") && strstr(err.msg, path);
    if (said != refused) fprintf(stderr, "%s (file): %s\n", name, err.msg);
    CHECK_EQ(said, refused);
    if (refused) fprintf(stderr, "%s\n", err.msg);
    tseg_mesh_free(&m);
    /* no limit: never refused for the size */
    lp.max_faces = 0;
    rc = tseg_mesh_load_file(path, &lp, &m, &err);
    CHECK(rc == TSEG_OK || strstr(err.msg, "limit of") == NULL);
    tseg_mesh_free(&m);
    remove(path);
}

static void test_headers(void)
{
    /* OFF and PLY headers declaring two billion faces: refused before any allocation */
    const char *off = "OFF\n# a comment\n3 2000000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    buf b = {0};
    puts_buf(&b, off);
    expect("huge.off", &b, 1);
    b.size = 0;
    puts_buf(&b, "OFF 3 2000000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
    expect("huge_oneline.off", &b, 1);
    b.size = 0;
    puts_buf(&b, off);
    pad(&b, "0 0 0\n", 100000); /* larger than the loader's first block */
    expect("huge_padded.off", &b, 1);
    b.size = 0;
    puts_buf(&b, "OFF\n3 10 0\n0 0 0\n1 0 0\n0 1 0\n");
    for (int f = 0; f < 10; f++) puts_buf(&b, "3 0 1 2\n");
    expect("at_limit.off", &b, 0);

    const char *ply = "ply\nformat ascii 1.0\ncomment two billion faces\nelement vertex 3\n"
                      "property float x\nproperty float y\nproperty float z\n"
                      "element face 2000000000\nproperty list uchar int vertex_indices\n"
                      "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    b.size = 0;
    puts_buf(&b, ply);
    expect("huge.ply", &b, 1);
    b.size = 0;
    puts_buf(&b, ply);
    pad(&b, "3 0 1 2\n", 100000);
    expect("huge_padded.ply", &b, 1);
    free(b.data);
}

static void test_counted(void)
{
    buf b = {0};
    binary_stl(&b, LIMIT + 1);
    expect("over.stl", &b, 1);
    b.size = 0;
    binary_stl(&b, 2000); /* larger than the first block: the count against the file size */
    expect("over_big.stl", &b, 1);
    b.size = 0;
    binary_stl(&b, LIMIT);
    expect("at_limit.stl", &b, 0);

    b.size = 0;
    ascii_stl(&b, LIMIT + 1, 0);
    expect("over_ascii.stl", &b, 1);
    b.size = 0;
    ascii_stl(&b, LIMIT + 1, 100000);
    expect("over_ascii_big.stl", &b, 1);
    b.size = 0;
    ascii_stl(&b, LIMIT, 100000);
    expect("at_limit_ascii.stl", &b, 0);

    b.size = 0;
    obj(&b, LIMIT + 1, 0);
    expect("over.obj", &b, 1);
    b.size = 0;
    obj(&b, LIMIT + 1, 100000);
    expect("over_big.obj", &b, 1);
    b.size = 0;
    obj(&b, LIMIT, 100000);
    expect("at_limit.obj", &b, 0);
    free(b.data);
}

int main(void)
{
    RUN(test_headers);
    RUN(test_counted);
    return check_report();
}
