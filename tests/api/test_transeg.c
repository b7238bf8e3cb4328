/*
 * Tests the public API (api/transeg.c) through the shared libtranseg and transeg.h alone, on a
 * database that `transeg generate` + `transeg ingest` build and that is then copied into a
 * folder made read-only: open errors name the file, a read-only handle writes nothing beside
 * the database, query returns k shapes nearest first, segment returns a partition, label
 * returns labels with names, and bad arguments are errors on the handle, not crashes.
 */
#include "check.h"
#include "transeg.h"

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static char work[600], ro_dir[700], ro_db[800], mesh_path[800];

static int run(const char *fmt, const char *a, const char *b)
{
    char cmd[4096];
    snprintf(cmd, sizeof cmd, fmt, TSEG_BINARY, a, b);
    return system(cmd);
}

/* Entries of dir besides "." and "..". */
static int count_entries(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d) return -1;
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)))
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) n++;
    closedir(d);
    return n;
}

/* The generated collection, its database, and a copy in a read-only folder. 0 on failure. */
static int setup(void)
{
    snprintf(work, sizeof work, "%s/api_work", TSEG_TEST_TMP);
    snprintf(ro_dir, sizeof ro_dir, "%s/readonly", work);
    snprintf(ro_db, sizeof ro_db, "%s/demo.db", ro_dir);
    snprintf(mesh_path, sizeof mesh_path, "%s/queries/Jack/Jack01.off", work);
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "chmod -R u+w '%s' 2>/dev/null; rm -rf '%s' && mkdir -p '%s'",
             work, work, ro_dir);
    if (system(cmd) != 0) return 0;
    if (run("'%s' generate '%s/collection' --per-category 4 --subdivisions 3 --seed 1 "
            ">/dev/null 2>&1",
            work, "") != 0 ||
        run("'%s' generate '%s/queries' --per-category 1 --subdivisions 3 --seed 2 "
            ">/dev/null 2>&1",
            work, "") != 0 ||
        run("'%s' ingest '%s/demo.db' '%s/collection/manifest.tsv' -q", work, work) != 0)
        return 0;
    snprintf(cmd, sizeof cmd, "cp '%s/demo.db' '%s' && chmod 555 '%s'", work, ro_db, ro_dir);
    return system(cmd) == 0;
}

static void test_version(void)
{
    CHECK(strcmp(transeg_version(), TRANSEG_VERSION) == 0);
    CHECK_EQ(transeg_version_number(), TRANSEG_VERSION_NUMBER);
    CHECK_EQ(TRANSEG_VERSION_NUMBER, TRANSEG_VERSION_MAJOR * 1000000 +
                                         TRANSEG_VERSION_MINOR * 1000 + TRANSEG_VERSION_PATCH);
    CHECK(strcmp(transeg_errstr(TRANSEG_DB), "") != 0);
    CHECK(transeg_errstr(12345) != NULL);
}

static void test_open_errors(void)
{
    char path[900];
    snprintf(path, sizeof path, "%s/no-such.db", work);
    transeg_db *db = NULL;
    CHECK_EQ(transeg_open(path, TRANSEG_OPEN_READONLY, &db), TRANSEG_IO);
    CHECK(db != NULL);
    CHECK_EQ(transeg_errcode(db), TRANSEG_IO);
    CHECK(strstr(transeg_errmsg(db), "no-such.db") != NULL);
    CHECK(strstr(transeg_errmsg(db), "No such file") != NULL);
    /* a handle that failed to open refuses work with a message */
    double v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    int32_t f[3] = {0, 1, 2}, seg[1];
    int32_t n = 0;
    CHECK_EQ(transeg_segment(db, v, 3, f, 1, NULL, seg, &n), TRANSEG_INVAL);
    CHECK(strstr(transeg_errmsg(db), "open") != NULL);
    transeg_close(db);
    CHECK(access(path, F_OK) != 0); /* not created */

    CHECK_EQ(transeg_open(path, TRANSEG_OPEN_READWRITE, &db), TRANSEG_IO);
    transeg_close(db);
    CHECK_EQ(transeg_open(ro_db, 0, &db), TRANSEG_INVAL);
    CHECK(strstr(transeg_errmsg(db), "flags") != NULL);
    transeg_close(db);
    CHECK_EQ(transeg_open(ro_db, TRANSEG_OPEN_READONLY | TRANSEG_OPEN_CREATE, &db),
             TRANSEG_INVAL);
    transeg_close(db);
    CHECK_EQ(transeg_open(NULL, TRANSEG_OPEN_READONLY, &db), TRANSEG_INVAL);
    transeg_close(db);
    CHECK_EQ(transeg_open(ro_db, TRANSEG_OPEN_READONLY, NULL), TRANSEG_INVAL);

    /* a file that is not a database */
    snprintf(path, sizeof path, "%s/not-a.db", work);
    FILE *fp = fopen(path, "w");
    for (int i = 0; i < 100; i++) fputs("not a database at all ", fp);
    fclose(fp);
    CHECK_EQ(transeg_open(path, TRANSEG_OPEN_READONLY, &db), TRANSEG_DB);
    CHECK(strstr(transeg_errmsg(db), "not-a.db") != NULL);
    transeg_close(db);

    /* a handle on no database: loads meshes, refuses the database calls */
    CHECK_EQ(transeg_open_none(&db), TRANSEG_OK);
    CHECK(db != NULL);
    CHECK_EQ(transeg_errcode(db), TRANSEG_OK);
    double *lv = NULL;
    int32_t *lf = NULL, lnv = 0, lnf = 0;
    CHECK_EQ(transeg_load_mesh(db, mesh_path, &lv, &lnv, &lf, &lnf), TRANSEG_OK);
    CHECK(lv != NULL && lnf > 0);
    transeg_match none_matches[1];
    CHECK_EQ(transeg_query(db, lv, lnv, lf, lnf, 1, none_matches, &n), TRANSEG_INVAL);
    CHECK(strstr(transeg_errmsg(db), "no open database") != NULL);
    transeg_free(lv);
    transeg_free(lf);
    CHECK_EQ(transeg_load_mesh(db, "missing-mesh.off", &lv, &lnv, &lf, &lnf), TRANSEG_NOTFOUND);
    CHECK(strstr(transeg_errmsg(db), "missing-mesh.off") != NULL);
    transeg_close(db);
    CHECK_EQ(transeg_open_none(NULL), TRANSEG_INVAL);

    /* NULL handles */
    CHECK_EQ(transeg_errcode(NULL), TRANSEG_NOMEM);
    CHECK(transeg_errmsg(NULL) != NULL);
    CHECK_EQ(transeg_segment(NULL, v, 3, f, 1, NULL, seg, &n), TRANSEG_INVAL);
    transeg_close(NULL);
    transeg_free(NULL);
}

typedef struct query_mesh {
    double *vertices;
    int32_t n_vertices;
    int32_t *faces;
    int32_t n_faces;
} query_mesh;

static void test_readonly_transfer(void)
{
    transeg_db *db = NULL;
    CHECK_EQ(transeg_open(ro_db, TRANSEG_OPEN_READONLY, &db), TRANSEG_OK);
    CHECK_EQ(transeg_errcode(db), TRANSEG_OK);
    CHECK(strcmp(transeg_errmsg(db), "") == 0);
    query_mesh m = {0};
    CHECK_EQ(transeg_load_mesh(db, mesh_path, &m.vertices, &m.n_vertices, &m.faces, &m.n_faces),
             TRANSEG_OK);
    if (!m.vertices) {
        transeg_close(db);
        return;
    }
    CHECK(m.n_faces > 100);

    /* query: k results, nearest first, names and categories from the database */
    transeg_match matches[100];
    int32_t n = 0;
    CHECK_EQ(transeg_query(db, m.vertices, m.n_vertices, m.faces, m.n_faces, 5, matches, &n),
             TRANSEG_OK);
    CHECK_EQ(n, 5);
    for (int32_t i = 0; i < n; i++) {
        CHECK(matches[i].name && matches[i].name[0]);
        CHECK(matches[i].category != NULL);
        CHECK(matches[i].shape_id > 0);
        if (i > 0) CHECK(matches[i].distance >= matches[i - 1].distance);
    }
    CHECK(strcmp(matches[0].category, "Jack") == 0);
    CHECK_EQ(transeg_query(db, m.vertices, m.n_vertices, m.faces, m.n_faces, 100, matches, &n),
             TRANSEG_OK);
    CHECK_EQ(n, 16); /* the whole database */

    /* segment: a partition of the faces into 0..n-1, every id used; the same seed repeats */
    int32_t *seg = calloc((size_t)m.n_faces, sizeof *seg);
    int32_t *seg2 = calloc((size_t)m.n_faces, sizeof *seg2);
    int32_t *labels = calloc((size_t)m.n_faces, sizeof *labels);
    int32_t n_seg = 0, n_seg2 = 0;
    CHECK_EQ(transeg_segment(db, m.vertices, m.n_vertices, m.faces, m.n_faces, NULL, seg, &n_seg),
             TRANSEG_OK);
    CHECK(n_seg >= 2);
    int used[64] = {0};
    int in_range = 1;
    for (int32_t f = 0; f < m.n_faces; f++) {
        if (seg[f] < 0 || seg[f] >= n_seg || seg[f] >= 64)
            in_range = 0;
        else
            used[seg[f]] = 1;
    }
    CHECK(in_range);
    for (int32_t s = 0; s < n_seg && s < 64; s++) CHECK(used[s]);
    transeg_options opts;
    transeg_options_init(&opts);
    CHECK_EQ(opts.seed, 1);
    CHECK_EQ(transeg_segment(db, m.vertices, m.n_vertices, m.faces, m.n_faces, &opts, seg2,
                             &n_seg2),
             TRANSEG_OK);
    CHECK_EQ(n_seg2, n_seg);
    CHECK(memcmp(seg, seg2, (size_t)m.n_faces * sizeof *seg) == 0);
    /* a fixed segment count and a parameter */
    const char *params[] = {"sparse.lambda=0.02"};
    opts.n_segments = 5;
    opts.params = params;
    opts.n_params = 1;
    CHECK_EQ(transeg_segment(db, m.vertices, m.n_vertices, m.faces, m.n_faces, &opts, seg2,
                             &n_seg2),
             TRANSEG_OK);
    CHECK_EQ(n_seg2, 5);
    CHECK(transeg_warning_count(db) >= 0);
    CHECK(transeg_warning(db, -1) == NULL);

    /* label: of the segmentation found above, and of its own */
    int32_t n_labels = 0;
    const char *const *names = NULL;
    CHECK_EQ(transeg_label(db, m.vertices, m.n_vertices, m.faces, m.n_faces, seg, NULL, labels,
                           &n_labels, &names),
             TRANSEG_OK);
    CHECK(n_labels >= 2);
    CHECK(names != NULL);
    int spike = 0, body = 0;
    for (int32_t l = 0; names && l < n_labels; l++) {
        spike |= strcmp(names[l], "spike") == 0;
        body |= strcmp(names[l], "body") == 0;
    }
    CHECK(spike && body);
    int labels_ok = 1, per_segment = 1;
    for (int32_t f = 0; f < m.n_faces; f++) {
        if (labels[f] < 0 || labels[f] >= n_labels) labels_ok = 0;
        /* a given segmentation is labeled segment by segment */
        for (int32_t g = 0; g < f && per_segment; g++)
            if (seg[g] == seg[f] && labels[g] != labels[f]) per_segment = 0;
    }
    CHECK(labels_ok);
    CHECK(per_segment);
    CHECK_EQ(transeg_label(db, m.vertices, m.n_vertices, m.faces, m.n_faces, NULL, NULL, labels,
                           &n_labels, &names),
             TRANSEG_OK);
    CHECK(n_labels >= 2);
    CHECK_EQ(transeg_label(db, m.vertices, m.n_vertices, m.faces, m.n_faces, NULL, NULL, labels,
                           NULL, NULL),
             TRANSEG_OK);

    /* nothing was written beside the database */
    CHECK_EQ(count_entries(ro_dir), 1);
    free(seg);
    free(seg2);
    free(labels);
    transeg_free(m.vertices);
    transeg_free(m.faces);
    transeg_close(db);
    CHECK_EQ(count_entries(ro_dir), 1);
}

/* Faces without area and unused vertices given through the API move nothing; a polygon file
   loads as triangles with the map back to its faces; one triangle is refused. */
static void test_meshes_as_they_come(void)
{
    transeg_db *db = NULL;
    CHECK_EQ(transeg_open(ro_db, TRANSEG_OPEN_READONLY, &db), TRANSEG_OK);
    query_mesh m = {0};
    CHECK_EQ(transeg_load_mesh(db, mesh_path, &m.vertices, &m.n_vertices, &m.faces, &m.n_faces),
             TRANSEG_OK);
    if (!m.vertices) {
        transeg_close(db);
        return;
    }
    /* The same mesh with "0 0 1" at the end and an unused vertex. */
    int32_t nv = m.n_vertices + 1, nf = m.n_faces + 1;
    double *v = malloc((size_t)nv * 3 * sizeof *v);
    int32_t *f = malloc((size_t)nf * 3 * sizeof *f);
    memcpy(v, m.vertices, (size_t)m.n_vertices * 3 * sizeof *v);
    v[3 * m.n_vertices] = v[3 * m.n_vertices + 1] = v[3 * m.n_vertices + 2] = 9.0;
    memcpy(f, m.faces, (size_t)m.n_faces * 3 * sizeof *f);
    f[3 * m.n_faces] = 0, f[3 * m.n_faces + 1] = 0, f[3 * m.n_faces + 2] = 1;
    transeg_match a[8], b[8];
    int32_t na = 0, nb = 0;
    CHECK_EQ(transeg_query(db, m.vertices, m.n_vertices, m.faces, m.n_faces, 8, a, &na),
             TRANSEG_OK);
    CHECK_EQ(transeg_query(db, v, nv, f, nf, 8, b, &nb), TRANSEG_OK);
    CHECK_EQ(na, nb);
    for (int32_t i = 0; i < na && i < nb; i++) {
        CHECK_EQ(a[i].shape_id, b[i].shape_id);
        CHECK(a[i].distance == b[i].distance);
    }
    int32_t *seg = calloc((size_t)nf, sizeof *seg), *seg_plain = calloc((size_t)nf, sizeof *seg);
    int32_t n_seg = 0, n_plain = 0;
    CHECK_EQ(transeg_segment(db, m.vertices, m.n_vertices, m.faces, m.n_faces, NULL, seg_plain,
                             &n_plain),
             TRANSEG_OK);
    CHECK_EQ(transeg_segment(db, v, nv, f, nf, NULL, seg, &n_seg), TRANSEG_OK);
    CHECK_EQ(n_seg, n_plain);
    CHECK(memcmp(seg, seg_plain, (size_t)m.n_faces * sizeof *seg) == 0);
    CHECK(seg[nf - 1] >= 0 && seg[nf - 1] < n_seg); /* the extra face has a segment too */
    int32_t *labels = calloc((size_t)nf, sizeof *labels);
    CHECK_EQ(transeg_label(db, v, nv, f, nf, seg, NULL, labels, NULL, NULL), TRANSEG_OK);
    /* One triangle: refused by the method, with the reason. */
    double tv[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    int32_t tf[3] = {0, 1, 2};
    CHECK_EQ(transeg_query(db, tv, 3, tf, 1, 8, a, &na), TRANSEG_FORMAT);
    CHECK(strstr(transeg_errmsg(db), "at least 4") != NULL);
    free(labels);
    free(seg);
    free(seg_plain);
    free(v);
    free(f);
    transeg_free(m.vertices);
    transeg_free(m.faces);

    /* A quad and a triangle: three triangles, faces 0 0 1. */
    char quad[1100];
    snprintf(quad, sizeof quad, "%s/quad.off", work);
    FILE *fp = fopen(quad, "w");
    if (fp) {
        fputs("OFF\n5 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n4 0 1 2 3\n3 0 3 4\n", fp);
        fclose(fp);
    }
    double *qv = NULL;
    int32_t *qf = NULL, *tri_face = NULL, qnv = 0, qnf = 0, n_file = 0;
    CHECK_EQ(transeg_load_mesh_polygons(db, quad, &qv, &qnv, &qf, &qnf, &tri_face, &n_file),
             TRANSEG_OK);
    CHECK(qnf == 3 && n_file == 2 && tri_face && tri_face[0] == 0 && tri_face[1] == 0 &&
          tri_face[2] == 1);
    transeg_free(qv);
    transeg_free(qf);
    transeg_free(tri_face);
    transeg_close(db);
}

static void test_bad_arguments(void)
{
    transeg_db *db = NULL;
    CHECK_EQ(transeg_open(ro_db, TRANSEG_OPEN_READONLY, &db), TRANSEG_OK);
    query_mesh m = {0};
    CHECK_EQ(transeg_load_mesh(db, mesh_path, &m.vertices, &m.n_vertices, &m.faces, &m.n_faces),
             TRANSEG_OK);
    if (!m.vertices) {
        transeg_close(db);
        return;
    }
    int32_t *out = calloc((size_t)m.n_faces, sizeof *out);
    int32_t n = 0;
    transeg_match matches[4];

    /* missing mesh file */
    double *v = NULL;
    int32_t *f = NULL, nv = 0, nf = 0;
    CHECK_EQ(transeg_load_mesh(db, "/nonexistent/x.off", &v, &nv, &f, &nf), TRANSEG_NOTFOUND);
    CHECK(strstr(transeg_errmsg(db), "x.off") != NULL);
    CHECK(v == NULL && f == NULL);
    CHECK_EQ(transeg_load_mesh(db, NULL, &v, &nv, &f, &nf), TRANSEG_INVAL);

    /* query */
    CHECK_EQ(transeg_query(db, m.vertices, m.n_vertices, m.faces, m.n_faces, 0, matches, &n),
             TRANSEG_INVAL);
    CHECK(strstr(transeg_errmsg(db), "k = 0") != NULL);
    CHECK_EQ(transeg_query(db, m.vertices, m.n_vertices, m.faces, m.n_faces, 4, NULL, &n),
             TRANSEG_INVAL);
    CHECK_EQ(transeg_query(db, NULL, m.n_vertices, m.faces, m.n_faces, 4, matches, &n),
             TRANSEG_INVAL);
    /* a face index out of range, no faces, a NaN coordinate */
    int32_t saved = m.faces[7];
    m.faces[7] = m.n_vertices;
    CHECK_EQ(transeg_segment(db, m.vertices, m.n_vertices, m.faces, m.n_faces, NULL, out, &n),
             TRANSEG_FORMAT);
    CHECK(strstr(transeg_errmsg(db), "face") != NULL);
    m.faces[7] = saved;
    CHECK_EQ(transeg_segment(db, m.vertices, m.n_vertices, m.faces, 0, NULL, out, &n),
             TRANSEG_FORMAT);
    double saved_v = m.vertices[4];
    m.vertices[4] = NAN;
    CHECK_EQ(transeg_query(db, m.vertices, m.n_vertices, m.faces, m.n_faces, 4, matches, &n),
             TRANSEG_FORMAT);
    m.vertices[4] = saved_v;

    /* options */
    transeg_options opts;
    transeg_options_init(&opts);
    const char *bad_key[] = {"no.such.key=1"};
    opts.params = bad_key;
    opts.n_params = 1;
    CHECK_EQ(transeg_segment(db, m.vertices, m.n_vertices, m.faces, m.n_faces, &opts, out, &n),
             TRANSEG_INVAL);
    CHECK(strstr(transeg_errmsg(db), "no.such.key") != NULL);
    const char *bad_value[] = {"sparse.lambda=-3"};
    opts.params = bad_value;
    CHECK_EQ(transeg_segment(db, m.vertices, m.n_vertices, m.faces, m.n_faces, &opts, out, &n),
             TRANSEG_INVAL);
    CHECK(strstr(transeg_errmsg(db), "sparse.lambda") != NULL);
    opts.params = NULL;
    CHECK_EQ(transeg_segment(db, m.vertices, m.n_vertices, m.faces, m.n_faces, &opts, out, &n),
             TRANSEG_INVAL);
    transeg_options_init(&opts);
    opts.n_segments = -2;
    CHECK_EQ(transeg_segment(db, m.vertices, m.n_vertices, m.faces, m.n_faces, &opts, out, &n),
             TRANSEG_INVAL);
    CHECK(strstr(transeg_errmsg(db), "n_segments") != NULL);
    CHECK_EQ(transeg_segment(db, m.vertices, m.n_vertices, m.faces, m.n_faces, NULL, NULL, &n),
             TRANSEG_INVAL);

    /* label: a segmentation with an id out of range */
    int32_t *seg = calloc((size_t)m.n_faces, sizeof *seg);
    seg[3] = -1;
    CHECK_EQ(transeg_label(db, m.vertices, m.n_vertices, m.faces, m.n_faces, seg, NULL, out, NULL,
                           NULL),
             TRANSEG_FORMAT);
    CHECK(strstr(transeg_errmsg(db), "face 3") != NULL);
    CHECK_EQ(transeg_label(db, m.vertices, m.n_vertices, m.faces, m.n_faces, seg, NULL, NULL,
                           NULL, NULL),
             TRANSEG_INVAL);

    /* the handle still works, and the error is cleared by the next success */
    CHECK_EQ(transeg_query(db, m.vertices, m.n_vertices, m.faces, m.n_faces, 4, matches, &n),
             TRANSEG_OK);
    CHECK_EQ(transeg_errcode(db), TRANSEG_OK);
    CHECK_EQ(n, 4);
    free(seg);
    free(out);
    transeg_free(m.vertices);
    transeg_free(m.faces);
    transeg_close(db);
    CHECK_EQ(count_entries(ro_dir), 1);
}

/* A read-write handle on a writable copy saves the index beside it; a second handle loads it. */
static void test_readwrite(void)
{
    char db_path[900];
    snprintf(db_path, sizeof db_path, "%s/demo.db", work);
    transeg_db *db = NULL;
    CHECK_EQ(transeg_open(db_path, TRANSEG_OPEN_READWRITE, &db), TRANSEG_OK);
    query_mesh m = {0};
    CHECK_EQ(transeg_load_mesh(db, mesh_path, &m.vertices, &m.n_vertices, &m.faces, &m.n_faces),
             TRANSEG_OK);
    transeg_match matches[3];
    int32_t n = 0;
    CHECK_EQ(transeg_query(db, m.vertices, m.n_vertices, m.faces, m.n_faces, 3, matches, &n),
             TRANSEG_OK);
    CHECK_EQ(n, 3);
    char flann[1000];
    snprintf(flann, sizeof flann, "%s.flann", db_path);
    CHECK(access(flann, F_OK) == 0);
    transeg_free(m.vertices);
    transeg_free(m.faces);
    transeg_close(db);
    /* CREATE makes a new, empty database that holds nothing to transfer from */
    snprintf(db_path, sizeof db_path, "%s/new.db", work);
    CHECK_EQ(transeg_open(db_path, TRANSEG_OPEN_READWRITE | TRANSEG_OPEN_CREATE, &db),
             TRANSEG_OK);
    double v[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    int32_t f[12] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3}, seg[4];
    CHECK_EQ(transeg_query(db, v, 4, f, 4, 3, matches, &n), TRANSEG_OK);
    CHECK_EQ(n, 0);
    CHECK(transeg_segment(db, v, 4, f, 4, NULL, seg, &n) != TRANSEG_OK);
    CHECK(transeg_errmsg(db)[0] != '\0');
    transeg_close(db);
}

int main(void)
{
    if (!setup()) {
        fprintf(stderr, "could not build the test database in %s\n", work);
        return 1;
    }
    RUN(test_version);
    RUN(test_open_errors);
    RUN(test_readonly_transfer);
    RUN(test_meshes_as_they_come);
    RUN(test_bad_arguments);
    RUN(test_readwrite);
    return check_report();
}
