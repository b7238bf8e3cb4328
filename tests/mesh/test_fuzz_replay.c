/*
 * Replays the mesh fuzz targets (fuzz/fuzz_mesh_<format>.c) in the normal suite: each gets a
 * few hundred buffers made here from valid seeds (an icosphere written in every format and
 * variant) by truncation, byte flips, insertions, deletions, number swaps and count
 * corruption, plus random garbage and the empty buffer. A contract breach aborts the test.
 */
#define LLVMFuzzerTestOneInput fuzz_off_entry
#include "fuzz_mesh_off.c"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzz_obj_entry
#include "fuzz_mesh_obj.c"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzz_ply_entry
#include "fuzz_mesh_ply.c"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput fuzz_stl_entry
#include "fuzz_mesh_stl.c"
#undef LLVMFuzzerTestOneInput

#include "check.h"

#include <stdarg.h>
#include <stdio.h>

typedef struct bytes {
    uint8_t *data;
    size_t size, cap;
} bytes;

static void put(bytes *b, const void *p, size_t n)
{
    if (b->size + n > b->cap) {
        b->cap = (b->size + n) * 2 + 64;
        b->data = realloc(b->data, b->cap);
    }
    if (n) memcpy(b->data + b->size, p, n);
    b->size += n;
}

static void putf(bytes *b, const char *fmt, ...)
{
    char line[256];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    put(b, line, (size_t)n);
}

static void put_u32(bytes *b, uint32_t x, int big)
{
    uint8_t c[4];
    for (int i = 0; i < 4; i++)
        c[big ? 3 - i : i] = (uint8_t)(x >> (8 * i));
    put(b, c, 4);
}

static void put_f32(bytes *b, double x, int big)
{
    float f = (float)x;
    uint32_t u;
    memcpy(&u, &f, 4);
    put_u32(b, u, big);
}

/* Seeds: kind 0 OFF, 1 OBJ, 2 PLY ascii, 3 PLY binary LE, 4 PLY binary BE, 5 STL ascii,
   6 STL binary. */
static void make_seed(const tseg_mesh *m, int kind, bytes *b)
{
    const int nv = m->n_vertices, nf = m->n_faces;
    const double *v = m->vertices;
    const int32_t *f = m->faces;
    if (kind == 0) {
        putf(b, "OFF\n# seed\n%d %d 0\n", nv, nf);
        for (int i = 0; i < nv; i++)
            putf(b, "%.6g %.6g %.6g\n", v[3 * i], v[3 * i + 1], v[3 * i + 2]);
        for (int i = 0; i < nf; i++)
            putf(b, "3 %d %d %d\n", f[3 * i], f[3 * i + 1], f[3 * i + 2]);
    } else if (kind == 1) {
        for (int i = 0; i < nv; i++)
            putf(b, "v %.6g %.6g %.6g\n", v[3 * i], v[3 * i + 1], v[3 * i + 2]);
        for (int i = 0; i < nf; i++)
            putf(b, "f %d %d %d\n", f[3 * i] + 1, f[3 * i + 1] + 1, f[3 * i + 2] + 1);
    } else if (kind <= 4) {
        int binary = kind > 2, big = kind == 4;
        putf(b,
             "ply\nformat %s 1.0\nelement vertex %d\nproperty float x\nproperty float y\n"
             "property float z\nelement face %d\nproperty list uchar int vertex_indices\n"
             "end_header\n",
             !binary ? "ascii"
             : big   ? "binary_big_endian"
                     : "binary_little_endian",
             nv, nf);
        for (int i = 0; i < nv; i++) {
            if (binary)
                for (int k = 0; k < 3; k++)
                    put_f32(b, v[3 * i + k], big);
            else
                putf(b, "%.6g %.6g %.6g\n", v[3 * i], v[3 * i + 1], v[3 * i + 2]);
        }
        for (int i = 0; i < nf; i++) {
            if (binary) {
                uint8_t three = 3;
                put(b, &three, 1);
                for (int k = 0; k < 3; k++)
                    put_u32(b, (uint32_t)f[3 * i + k], big);
            } else {
                putf(b, "3 %d %d %d\n", f[3 * i], f[3 * i + 1], f[3 * i + 2]);
            }
        }
    } else if (kind == 5) {
        putf(b, "solid seed\n");
        for (int i = 0; i < nf; i++) {
            putf(b, "facet normal 0 0 1\nouter loop\n");
            for (int c = 0; c < 3; c++) {
                const double *p = v + 3 * f[3 * i + c];
                putf(b, "vertex %.6g %.6g %.6g\n", p[0], p[1], p[2]);
            }
            putf(b, "endloop\nendfacet\n");
        }
        putf(b, "endsolid seed\n");
    } else {
        uint8_t header[80] = {0};
        put(b, header, 80);
        put_u32(b, (uint32_t)nf, 0);
        for (int i = 0; i < nf; i++) {
            for (int k = 0; k < 3; k++)
                put_f32(b, 0, 0);
            for (int c = 0; c < 3; c++)
                for (int k = 0; k < 3; k++)
                    put_f32(b, v[3 * f[3 * i + c] + k], 0);
            put(b, "\0\0", 2);
        }
    }
}

/* One mutation of seed into out. */
static void mutate(const bytes *seed, tseg_rng *rng, bytes *out)
{
    out->size = 0;
    put(out, seed->data, seed->size);
    int n_ops = 1 + (int)tseg_rng_below(rng, 3);
    for (int op = 0; op < n_ops; op++) {
        size_t n = out->size;
        size_t at = n ? (size_t)tseg_rng_below(rng, n) : 0;
        switch (tseg_rng_below(rng, 8)) {
        case 0: /* truncate */ out->size = at; break;
        case 1: /* flip bytes */
            for (int k = 0; k < 4 && n; k++)
                out->data[tseg_rng_below(rng, n)] ^= (uint8_t)(1u << tseg_rng_below(rng, 8));
            break;
        case 2: { /* insert random bytes */
            uint8_t junk[16];
            size_t len = 1 + (size_t)tseg_rng_below(rng, sizeof junk);
            for (size_t k = 0; k < len; k++)
                junk[k] = (uint8_t)tseg_rng_next(rng);
            bytes tmp = {0};
            put(&tmp, out->data, at);
            put(&tmp, junk, len);
            put(&tmp, out->data + at, n - at);
            free(out->data);
            *out = tmp;
            break;
        }
        case 3: { /* delete a range */
            size_t len = n - at ? 1 + (size_t)tseg_rng_below(rng, n - at) : 0;
            if (len > 64) len = 64;
            memmove(out->data + at, out->data + at + len, n - at - len);
            out->size -= len;
            break;
        }
        case 4: { /* replace a token-ish spot with an interesting word */
            static const char *words[] = {"nan",  "-inf", "1e999", "-1",         "99999999999", "4",
                                          "0x10", "#",    "\n",    "2147483647", "3 0 0 0"};
            const char *w = words[tseg_rng_below(rng, sizeof words / sizeof words[0])];
            size_t len = strlen(w);
            if (at + len <= n) memcpy(out->data + at, w, len);
            break;
        }
        case 5: /* swap a digit */
            for (size_t k = at; k < n; k++)
                if (out->data[k] >= '0' && out->data[k] <= '9') {
                    out->data[k] = (uint8_t)('0' + tseg_rng_below(rng, 10));
                    break;
                }
            break;
        case 6: /* corrupt a binary count (STL triangle count / any 4 bytes) */
            if (n >= 84 && tseg_rng_below(rng, 2)) at = 80;
            if (at + 4 <= n) {
                uint32_t x = (uint32_t)tseg_rng_next(rng);
                if (tseg_rng_below(rng, 2)) x &= 0xFF;
                memcpy(out->data + at, &x, 4);
            }
            break;
        default: { /* duplicate a slice */
            size_t len = n - at ? 1 + (size_t)tseg_rng_below(rng, n - at) : 0;
            if (len > 200) len = 200;
            bytes tmp = {0};
            put(&tmp, out->data, at + len);
            put(&tmp, out->data + at, n - at);
            free(out->data);
            *out = tmp;
            break;
        }
        }
    }
}

typedef int (*entry_fn)(const uint8_t *, size_t);

static void replay(const char *what, entry_fn entry, const int *kinds, int n_kinds, uint64_t seed)
{
    tseg_mesh sphere = {0};
    CHECK_EQ(tseg_shape_sphere(1, &sphere), TSEG_OK);
    tseg_rng rng;
    tseg_rng_seed(&rng, seed);
    bytes seeds[4] = {{0}};
    for (int k = 0; k < n_kinds; k++)
        make_seed(&sphere, kinds[k], &seeds[k]);
    int runs = 0;
    /* The seeds themselves load. */
    for (int k = 0; k < n_kinds; k++) {
        tseg_mesh m = {0};
        tseg_error err;
        CHECK_EQ(tseg_mesh_load_memory(what, seeds[k].data, seeds[k].size, NULL, &m, &err),
                 TSEG_OK);
        CHECK_EQ(m.n_faces, sphere.n_faces);
        tseg_mesh_free(&m);
    }
    entry((const uint8_t *)"", 0);
    bytes out = {0};
    for (int i = 0; i < 300; i++) {
        const bytes *s = &seeds[i % n_kinds];
        mutate(s, &rng, &out);
        entry(out.data, out.size);
        runs++;
    }
    for (int i = 0; i < 40; i++) { /* garbage */
        out.size = 0;
        size_t len = (size_t)tseg_rng_below(&rng, 600);
        for (size_t k = 0; k < len; k++) {
            uint8_t c = (uint8_t)tseg_rng_next(&rng);
            put(&out, &c, 1);
        }
        entry(out.data, out.size);
        runs++;
    }
    fprintf(stderr, "   %s: %d buffers\n", what, runs);
    free(out.data);
    for (int k = 0; k < n_kinds; k++)
        free(seeds[k].data);
    tseg_mesh_free(&sphere);
}

static void test_off(void)
{
    int kinds[] = {0};
    replay("seed.off", fuzz_off_entry, kinds, 1, 1);
}

static void test_obj(void)
{
    int kinds[] = {1};
    replay("seed.obj", fuzz_obj_entry, kinds, 1, 2);
}

static void test_ply(void)
{
    int kinds[] = {2, 3, 4};
    replay("seed.ply", fuzz_ply_entry, kinds, 3, 3);
}

static void test_stl(void)
{
    int kinds[] = {5, 6};
    replay("seed.stl", fuzz_stl_entry, kinds, 2, 4);
}

int main(void)
{
    RUN(test_off);
    RUN(test_obj);
    RUN(test_ply);
    RUN(test_stl);
    return check_report();
}
