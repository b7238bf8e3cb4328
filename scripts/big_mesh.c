/*
 * big_mesh.c - a large test mesh for the large-mesh measurements (bench/RESULTS.md): reads a
 * triangle OFF, splits every triangle into four at its edge midpoints LEVELS times (edges
 * shared, so the result stays watertight where the input was), and writes OFF, OBJ, binary
 * PLY, binary STL, or ASCII STL (extension .astl, written as STL text) by OUT's extension.
 *
 *   cc -O2 -o build/big_mesh scripts/big_mesh.c
 *   build/big_mesh IN.off LEVELS OUT.{off,obj,ply,stl,astl}
 *
 * Standalone (no transeg library), so it builds in any tree; not part of the product.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct mesh {
    long nv, nf;
    double *v;
    long *f;
} mesh;

static void *xmalloc(size_t n)
{
    void *p = malloc(n ? n : 1);
    if (!p) {
        fprintf(stderr, "big_mesh: out of memory\n");
        exit(1);
    }
    return p;
}

static void read_off(const char *path, mesh *m)
{
    FILE *fp = fopen(path, "r");
    char magic[8];
    long ne;
    if (!fp || fscanf(fp, "%7s %ld %ld %ld", magic, &m->nv, &m->nf, &ne) != 4 ||
        strcmp(magic, "OFF") != 0) {
        fprintf(stderr, "big_mesh: %s: not an OFF file\n", path);
        exit(1);
    }
    m->v = xmalloc(sizeof *m->v * 3 * (size_t)m->nv);
    m->f = xmalloc(sizeof *m->f * 3 * (size_t)m->nf);
    for (long i = 0; i < 3 * m->nv; i++)
        if (fscanf(fp, "%lf", &m->v[i]) != 1) exit(1);
    for (long i = 0; i < m->nf; i++) {
        long k;
        if (fscanf(fp, "%ld %ld %ld %ld", &k, &m->f[3 * i], &m->f[3 * i + 1], &m->f[3 * i + 2]) !=
                4 || k != 3) {
            fprintf(stderr, "big_mesh: %s: face %ld is not a triangle\n", path, i);
            exit(1);
        }
    }
    fclose(fp);
}

/* Open-addressing table from an edge (a < b) to its midpoint vertex. */
typedef struct edge_table {
    size_t cap;
    long *a, *b, *mid;
} edge_table;

static long midpoint(edge_table *t, mesh *out, long a, long b)
{
    if (a > b) {
        long s = a;
        a = b;
        b = s;
    }
    size_t h = ((size_t)a * 0x9E3779B97F4A7C15ull ^ (size_t)b * 0xC2B2AE3D27D4EB4Full) & (t->cap - 1);
    while (t->a[h] >= 0) {
        if (t->a[h] == a && t->b[h] == b) return t->mid[h];
        h = (h + 1) & (t->cap - 1);
    }
    long m = out->nv++;
    for (int c = 0; c < 3; c++)
        out->v[3 * m + c] = 0.5 * (out->v[3 * a + c] + out->v[3 * b + c]);
    t->a[h] = a;
    t->b[h] = b;
    t->mid[h] = m;
    return m;
}

static void subdivide(mesh *m)
{
    mesh o;
    long max_nv = m->nv + 3 * m->nf; /* at most one new vertex per edge side */
    o.nv = m->nv;
    o.nf = 4 * m->nf;
    o.v = xmalloc(sizeof *o.v * 3 * (size_t)max_nv);
    o.f = xmalloc(sizeof *o.f * 3 * (size_t)o.nf);
    memcpy(o.v, m->v, sizeof *o.v * 3 * (size_t)m->nv);
    edge_table t;
    t.cap = 1;
    while (t.cap < (size_t)(4 * m->nf)) t.cap <<= 1;
    t.a = xmalloc(sizeof *t.a * t.cap);
    t.b = xmalloc(sizeof *t.b * t.cap);
    t.mid = xmalloc(sizeof *t.mid * t.cap);
    memset(t.a, 0xff, sizeof *t.a * t.cap);
    for (long i = 0; i < m->nf; i++) {
        long a = m->f[3 * i], b = m->f[3 * i + 1], c = m->f[3 * i + 2];
        long ab = midpoint(&t, &o, a, b), bc = midpoint(&t, &o, b, c), ca = midpoint(&t, &o, c, a);
        long tri[12] = {a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca};
        memcpy(o.f + 12 * i, tri, sizeof tri);
    }
    free(t.a);
    free(t.b);
    free(t.mid);
    free(m->v);
    free(m->f);
    *m = o;
}

static void put_f32(FILE *fp, double x)
{
    float f = (float)x;
    fwrite(&f, 4, 1, fp);
}

static void write_mesh(const char *path, const mesh *m)
{
    const char *ext = strrchr(path, '.');
    FILE *fp = fopen(path, "wb");
    if (!fp || !ext) {
        fprintf(stderr, "big_mesh: cannot write %s\n", path);
        exit(1);
    }
    if (!strcmp(ext, ".off")) {
        fprintf(fp, "OFF\n%ld %ld 0\n", m->nv, m->nf);
        for (long i = 0; i < m->nv; i++)
            fprintf(fp, "%.9g %.9g %.9g\n", m->v[3 * i], m->v[3 * i + 1], m->v[3 * i + 2]);
        for (long i = 0; i < m->nf; i++)
            fprintf(fp, "3 %ld %ld %ld\n", m->f[3 * i], m->f[3 * i + 1], m->f[3 * i + 2]);
    } else if (!strcmp(ext, ".obj")) {
        for (long i = 0; i < m->nv; i++)
            fprintf(fp, "v %.9g %.9g %.9g\n", m->v[3 * i], m->v[3 * i + 1], m->v[3 * i + 2]);
        for (long i = 0; i < m->nf; i++)
            fprintf(fp, "f %ld %ld %ld\n", m->f[3 * i] + 1, m->f[3 * i + 1] + 1, m->f[3 * i + 2] + 1);
    } else if (!strcmp(ext, ".ply")) {
        fprintf(fp, "ply\nformat binary_little_endian 1.0\nelement vertex %ld\nproperty float x\n"
                    "property float y\nproperty float z\nelement face %ld\n"
                    "property list uchar int vertex_indices\nend_header\n", m->nv, m->nf);
        for (long i = 0; i < 3 * m->nv; i++) put_f32(fp, m->v[i]);
        for (long i = 0; i < m->nf; i++) {
            unsigned char three = 3;
            int32_t idx[3] = {(int32_t)m->f[3 * i], (int32_t)m->f[3 * i + 1], (int32_t)m->f[3 * i + 2]};
            fwrite(&three, 1, 1, fp);
            fwrite(idx, 4, 3, fp);
        }
    } else if (!strcmp(ext, ".stl") || !strcmp(ext, ".astl")) {
        int ascii = !strcmp(ext, ".astl");
        if (ascii) {
            fprintf(fp, "solid big\n");
        } else {
            char header[80] = "big_mesh binary STL";
            uint32_t n = (uint32_t)m->nf;
            fwrite(header, 1, 80, fp);
            fwrite(&n, 4, 1, fp);
        }
        for (long i = 0; i < m->nf; i++) {
            const double *p[3];
            for (int c = 0; c < 3; c++) p[c] = m->v + 3 * m->f[3 * i + c];
            if (ascii) {
                fprintf(fp, "facet normal 0 0 0\nouter loop\n");
                for (int c = 0; c < 3; c++)
                    fprintf(fp, "vertex %.9g %.9g %.9g\n", p[c][0], p[c][1], p[c][2]);
                fprintf(fp, "endloop\nendfacet\n");
            } else {
                for (int c = 0; c < 3; c++) put_f32(fp, 0);
                for (int c = 0; c < 3; c++)
                    for (int k = 0; k < 3; k++) put_f32(fp, p[c][k]);
                uint16_t attr = 0;
                fwrite(&attr, 2, 1, fp);
            }
        }
        if (ascii) fprintf(fp, "endsolid big\n");
    } else {
        fprintf(stderr, "big_mesh: %s: unknown extension\n", path);
        exit(1);
    }
    if (fclose(fp) != 0) {
        fprintf(stderr, "big_mesh: error writing %s\n", path);
        exit(1);
    }
}

int main(int argc, char **argv)
{
    if (argc != 4) {
        fprintf(stderr, "usage: big_mesh IN.off LEVELS OUT.{off,obj,ply,stl,astl}\n");
        return 2;
    }
    mesh m;
    read_off(argv[1], &m);
    int levels = atoi(argv[2]);
    for (int l = 0; l < levels; l++) subdivide(&m);
    write_mesh(argv[3], &m);
    printf("%s: %ld vertices, %ld faces\n", argv[3], m.nv, m.nf);
    return 0;
}
