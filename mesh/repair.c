/*
 * repair.c - a mesh as it comes made fit for the method, and results given back per input
 * face.
 *
 * The repair drops what has no surface: faces with a repeated vertex index or an exactly
 * zero cross product (corners on one line), and vertices no remaining face uses. Such faces
 * would otherwise join edges into non-manifold ones, form connected components of their own
 * and carry no normal, which moves the signature and the descriptors although the surface is
 * the same; without them the method sees exactly the surface. Each dropped face takes the
 * result of the nearest input face (breadth first through shared vertices, ties to the lower
 * face index) that kept a triangle, so every output still has one value per input face.
 *
 * Invariant of tseg_mesh_origin: triangle_face [n_triangles] and face_triangle [n_faces] are
 * in range; triangle face_triangle[f] belongs to face f unless face f kept no triangle.
 */
#include "mesh_int.h"

#include <math.h>
#include <string.h>

static void cross_of(const double *vertices, const int32_t *tri, double *c)
{
    const double *a = vertices + 3 * (size_t)tri[0], *b = vertices + 3 * (size_t)tri[1],
                 *p = vertices + 3 * (size_t)tri[2];
    double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double v[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
    c[0] = u[1] * v[2] - u[2] * v[1];
    c[1] = u[2] * v[0] - u[0] * v[2];
    c[2] = u[0] * v[1] - u[1] * v[0];
}

double tseg_mesh_int_triangle_area(const double *vertices, const int32_t *tri)
{
    double c[3];
    cross_of(vertices, tri, c);
    return 0.5 * sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
}

static int has_area(const double *vertices, const int32_t *tri)
{
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) return 0;
    double c[3];
    cross_of(vertices, tri, c);
    return c[0] != 0 || c[1] != 0 || c[2] != 0;
}

void tseg_mesh_int_origin_free(tseg_mesh_origin *origin)
{
    if (!origin) return;
    tseg_free(origin->triangle_face);
    tseg_free(origin->face_triangle);
    tseg_free(origin->vertices);
    tseg_free(origin->face_start);
    tseg_free(origin->corners);
    tseg_free(origin);
}

static void *dup_array(const void *src, size_t n, size_t size, int *nomem)
{
    void *p = tseg_malloc_array(n ? n : 1, size);
    if (!p) {
        *nomem = 1;
        return NULL;
    }
    if (n) memcpy(p, src, n * size);
    return p;
}

tseg_mesh_origin *tseg_mesh_int_origin_copy(const tseg_mesh_origin *origin, int32_t n_triangles,
                                            int *out_nomem)
{
    *out_nomem = 0;
    if (!origin) return NULL;
    tseg_mesh_origin *o = tseg_calloc(1, sizeof *o);
    if (!o) {
        *out_nomem = 1;
        return NULL;
    }
    int nomem = 0;
    o->n_faces = origin->n_faces;
    o->n_vertices = origin->n_vertices;
    o->triangle_face =
        dup_array(origin->triangle_face, (size_t)n_triangles, sizeof(int32_t), &nomem);
    o->face_triangle =
        dup_array(origin->face_triangle, (size_t)origin->n_faces, sizeof(int32_t), &nomem);
    o->vertices =
        dup_array(origin->vertices, (size_t)origin->n_vertices * 3, sizeof(double), &nomem);
    o->face_start =
        dup_array(origin->face_start, (size_t)origin->n_faces + 1, sizeof(int32_t), &nomem);
    o->corners = dup_array(origin->corners, (size_t)origin->face_start[origin->n_faces],
                           sizeof(int32_t), &nomem);
    if (nomem) {
        tseg_mesh_int_origin_free(o);
        *out_nomem = 1;
        return NULL;
    }
    return o;
}

/* The input's faces as corner lists (the triangles themselves when there is no origin). */
static tseg_status input_faces(const tseg_mesh *mesh, tseg_mesh_origin *o)
{
    const tseg_mesh_origin *src = mesh->origin;
    int nomem = 0;
    if (src) {
        tseg_mesh_origin *copy = tseg_mesh_int_origin_copy(src, mesh->n_faces, &nomem);
        if (!copy) return TSEG_NOMEM;
        *o = *copy;
        tseg_free(copy);
        tseg_free(o->triangle_face);
        tseg_free(o->face_triangle);
        o->triangle_face = o->face_triangle = NULL;
        return TSEG_OK;
    }
    o->n_faces = mesh->n_faces;
    o->n_vertices = mesh->n_vertices;
    o->vertices = dup_array(mesh->vertices, (size_t)mesh->n_vertices * 3, sizeof(double), &nomem);
    o->corners = dup_array(mesh->faces, (size_t)mesh->n_faces * 3, sizeof(int32_t), &nomem);
    o->face_start = tseg_malloc_array((size_t)mesh->n_faces + 1, sizeof(int32_t));
    if (nomem || !o->face_start) return TSEG_NOMEM;
    for (int32_t f = 0; f <= mesh->n_faces; f++)
        o->face_start[f] = 3 * f;
    return TSEG_OK;
}

/*
 * Faces without a triangle (face_triangle -1) take the triangle of the nearest face that has
 * one, breadth first over faces sharing an input vertex; faces reached from none take 0.
 */
static tseg_status spread_to_dropped(tseg_mesh_origin *o)
{
    int32_t nf = o->n_faces, nv = o->n_vertices, nc = o->face_start[nf];
    int32_t *start = tseg_calloc((size_t)nv + 1, sizeof *start);
    int32_t *incident = tseg_malloc_array((size_t)(nc ? nc : 1), sizeof *incident);
    int32_t *queue = tseg_malloc_array((size_t)nf, sizeof *queue);
    if (!start || !incident || !queue) {
        tseg_free(start);
        tseg_free(incident);
        tseg_free(queue);
        return TSEG_NOMEM;
    }
    for (int32_t c = 0; c < nc; c++)
        start[o->corners[c] + 1]++;
    for (int32_t v = 0; v < nv; v++)
        start[v + 1] += start[v];
    for (int32_t f = 0; f < nf; f++)
        for (int32_t c = o->face_start[f]; c < o->face_start[f + 1]; c++) {
            int32_t v = o->corners[c];
            incident[start[v]++] = f;
        }
    for (int32_t v = nv; v > 0; v--)
        start[v] = start[v - 1];
    start[0] = 0;
    int32_t head = 0, tail = 0;
    for (int32_t f = 0; f < nf; f++)
        if (o->face_triangle[f] >= 0) queue[tail++] = f;
    while (head < tail) {
        int32_t g = queue[head++];
        for (int32_t c = o->face_start[g]; c < o->face_start[g + 1]; c++) {
            int32_t v = o->corners[c];
            for (int32_t i = start[v]; i < start[v + 1]; i++) {
                int32_t h = incident[i];
                if (o->face_triangle[h] >= 0) continue;
                o->face_triangle[h] = o->face_triangle[g];
                queue[tail++] = h;
            }
        }
    }
    for (int32_t f = 0; f < nf; f++)
        if (o->face_triangle[f] < 0) o->face_triangle[f] = 0;
    tseg_free(start);
    tseg_free(incident);
    tseg_free(queue);
    return TSEG_OK;
}

static tseg_status repair_mesh(const tseg_mesh *mesh, const char *name,
                               const tseg_reporter *reporter, int32_t n_kept, const uint8_t *keep,
                               int32_t *vertex_map, tseg_mesh *out, tseg_error *err)
{
    tseg_mesh m = {0};
    tseg_mesh_origin *o = tseg_calloc(1, sizeof *o);
    m.origin = o;
    if (!o || input_faces(mesh, o) != TSEG_OK) goto nomem;
    int32_t nv = 0;
    for (int32_t v = 0; v < mesh->n_vertices; v++)
        vertex_map[v] = vertex_map[v] ? nv++ : -1;
    m.n_vertices = nv;
    m.n_faces = n_kept;
    m.vertices = tseg_malloc_array((size_t)nv * 3, sizeof *m.vertices);
    m.faces = tseg_malloc_array((size_t)n_kept * 3, sizeof *m.faces);
    o->triangle_face = tseg_malloc_array((size_t)n_kept, sizeof *o->triangle_face);
    o->face_triangle = tseg_malloc_array((size_t)o->n_faces, sizeof *o->face_triangle);
    double *best_area = tseg_malloc_array((size_t)o->n_faces, sizeof *best_area);
    if (!m.vertices || !m.faces || !o->triangle_face || !o->face_triangle || !best_area) {
        tseg_free(best_area);
        goto nomem;
    }
    for (int32_t v = 0; v < mesh->n_vertices; v++)
        if (vertex_map[v] >= 0)
            memcpy(m.vertices + 3 * (size_t)vertex_map[v], mesh->vertices + 3 * (size_t)v,
                   3 * sizeof(double));
    for (int32_t f = 0; f < o->n_faces; f++)
        o->face_triangle[f] = -1;
    int32_t t2 = 0, first_dropped = -1, n_dropped_tri = 0;
    for (int32_t t = 0; t < mesh->n_faces; t++) {
        int32_t g = mesh->origin ? mesh->origin->triangle_face[t] : t;
        if (!keep[t]) {
            if (n_dropped_tri++ == 0) first_dropped = g;
            continue;
        }
        const int32_t *src = mesh->faces + 3 * (size_t)t;
        for (size_t k = 0; k < 3; k++)
            m.faces[3 * (size_t)t2 + k] = vertex_map[src[k]];
        o->triangle_face[t2] = g;
        double area = tseg_mesh_int_triangle_area(mesh->vertices, src);
        if (o->face_triangle[g] < 0 || area > best_area[g]) {
            o->face_triangle[g] = t2;
            best_area[g] = area;
        }
        t2++;
    }
    tseg_free(best_area);
    int32_t n_dropped_faces = 0;
    for (int32_t f = 0; f < o->n_faces; f++)
        n_dropped_faces += o->face_triangle[f] < 0;
    if (spread_to_dropped(o) != TSEG_OK) goto nomem;
    if (n_dropped_tri > 0)
        tseg_report_log(reporter, TSEG_LOG_WARN,
                        "%s: left out %d triangle(s) without area (the first of face %d); %d "
                        "face(s) of the file take the result of a neighbouring face",
                        name, (int)n_dropped_tri, (int)first_dropped, (int)n_dropped_faces);
    if (nv < mesh->n_vertices)
        tseg_report_log(reporter, TSEG_LOG_INFO, "%s: left out %d vertex(es) no face uses", name,
                        (int)(mesh->n_vertices - nv));
    *out = m;
    return TSEG_OK;
nomem:
    tseg_mesh_free(&m);
    return tseg_error_set(err, TSEG_NOMEM, "%s: out of memory repairing the mesh", name);
}

tseg_status tseg_mesh_repair(const tseg_mesh *mesh, const char *name, const tseg_reporter *reporter,
                             tseg_mesh *out_mesh, tseg_error *err)
{
    if (!name) name = "mesh";
    if (!mesh || !out_mesh || mesh == out_mesh)
        return tseg_error_set(err, TSEG_INVAL, "%s: repair: bad arguments", name);
    memset(out_mesh, 0, sizeof *out_mesh);
    tseg_status rc = tseg_mesh_validate(mesh, name, err);
    if (rc != TSEG_OK) return rc;
    uint8_t *keep = tseg_malloc_array((size_t)mesh->n_faces, 1);
    int32_t *vertex_map = tseg_calloc((size_t)mesh->n_vertices, sizeof *vertex_map);
    if (!keep || !vertex_map) {
        rc = tseg_error_set(err, TSEG_NOMEM, "%s: out of memory repairing the mesh", name);
        goto done;
    }
    int32_t n_kept = 0, n_used = 0;
    for (int32_t t = 0; t < mesh->n_faces; t++) {
        const int32_t *tri = mesh->faces + 3 * (size_t)t;
        keep[t] = (uint8_t)has_area(mesh->vertices, tri);
        if (!keep[t]) continue;
        n_kept++;
        for (int k = 0; k < 3; k++)
            if (!vertex_map[tri[k]]) vertex_map[tri[k]] = 1, n_used++;
    }
    if (n_kept < TSEG_MESH_MIN_FACES) {
        rc = tseg_error_set(err, TSEG_FORMAT,
                            "%s: %d face(s) with area (of %d); the method needs a surface of "
                            "at least %d faces with area",
                            name, (int)n_kept, (int)tseg_mesh_input_faces(mesh),
                            TSEG_MESH_MIN_FACES);
        goto done;
    }
    if (n_kept == mesh->n_faces && n_used == mesh->n_vertices) {
        rc = tseg_mesh_copy(mesh, out_mesh);
        if (rc != TSEG_OK) rc = tseg_error_set(err, rc, "%s: out of memory", name);
        goto done;
    }
    rc = repair_mesh(mesh, name, reporter, n_kept, keep, vertex_map, out_mesh, err);
done:
    tseg_free(keep);
    tseg_free(vertex_map);
    return rc;
}

/* ---------------------------------------------------------------- results per input face */

int32_t tseg_mesh_input_faces(const tseg_mesh *mesh)
{
    return mesh->origin ? mesh->origin->n_faces : mesh->n_faces;
}

void tseg_mesh_to_input(const tseg_mesh *mesh, const int32_t *values, int32_t *out)
{
    if (!mesh->origin) {
        memcpy(out, values, (size_t)mesh->n_faces * sizeof *out);
        return;
    }
    for (int32_t f = 0; f < mesh->origin->n_faces; f++)
        out[f] = values[mesh->origin->face_triangle[f]];
}

int32_t tseg_mesh_to_input_segments(const tseg_mesh *mesh, const int32_t *face_segment,
                                    int32_t *out)
{
    int32_t n = tseg_mesh_input_faces(mesh), n_ids = 0, max_id = -1;
    tseg_mesh_to_input(mesh, face_segment, out);
    for (int32_t f = 0; f < n; f++)
        if (out[f] > max_id) max_id = out[f];
    int32_t *renumber = tseg_malloc_array((size_t)max_id + 1, sizeof *renumber);
    if (!renumber) { /* keep the ids as they are: still a valid segmentation */
        for (int32_t f = 0; f < n; f++)
            if (out[f] + 1 > n_ids) n_ids = out[f] + 1;
        return n_ids;
    }
    for (int32_t i = 0; i <= max_id; i++)
        renumber[i] = -1;
    for (int32_t f = 0; f < n; f++) {
        if (renumber[out[f]] < 0) renumber[out[f]] = n_ids++;
        out[f] = renumber[out[f]];
    }
    tseg_free(renumber);
    return n_ids;
}

void tseg_mesh_from_input(const tseg_mesh *mesh, const int32_t *values, int32_t *out)
{
    if (!mesh->origin) {
        memcpy(out, values, (size_t)mesh->n_faces * sizeof *out);
        return;
    }
    for (int32_t t = 0; t < mesh->n_faces; t++)
        out[t] = values[mesh->origin->triangle_face[t]];
}

int32_t *tseg_mesh_input_values(const tseg_mesh *mesh, const int32_t *values, int is_segmentation)
{
    int32_t *out = tseg_malloc_array((size_t)tseg_mesh_input_faces(mesh), sizeof *out);
    if (!out) return NULL;
    if (is_segmentation)
        tseg_mesh_to_input_segments(mesh, values, out);
    else
        tseg_mesh_to_input(mesh, values, out);
    return out;
}

tseg_status tseg_mesh_load_repaired(const char *path, const tseg_mesh_load_params *params,
                                    tseg_mesh *out_mesh, tseg_error *err)
{
    tseg_mesh loaded = {0};
    if (out_mesh) memset(out_mesh, 0, sizeof *out_mesh);
    tseg_status rc = tseg_mesh_load_file(path, params, &loaded, err);
    if (rc == TSEG_OK)
        rc = tseg_mesh_repair(&loaded, path, params ? params->reporter : NULL, out_mesh, err);
    tseg_mesh_free(&loaded);
    return rc;
}
