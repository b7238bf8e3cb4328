/*
 * geometry.c - per-face geometry: areas, unit normals, centroids, total area, the benchmark's
 * average radius and the bounding-box diagonal.
 *
 * Normals follow the counter-clockwise convention of tseg_mesh: n = (b - a) x (c - a), pointing
 * outwards on an outward-oriented mesh. Degenerate faces (zero cross product) get a zero normal.
 *
 * References: ../shared/docs/METRICS.md, "Cut discrepancy" (R = sum a_f |c_f - c| / sum a_f).
 */
#include "tseg_mesh.h"

#include <math.h>

static void face_cross(const tseg_mesh *mesh, int32_t f, double *out)
{
    const int32_t *t = mesh->faces + 3 * (size_t)f;
    const double *a = mesh->vertices + 3 * (size_t)t[0];
    const double *b = mesh->vertices + 3 * (size_t)t[1];
    const double *c = mesh->vertices + 3 * (size_t)t[2];
    double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    out[0] = u[1] * v[2] - u[2] * v[1];
    out[1] = u[2] * v[0] - u[0] * v[2];
    out[2] = u[0] * v[1] - u[1] * v[0];
}

void tseg_mesh_face_areas(const tseg_mesh *mesh, double *out_areas)
{
    for (int32_t f = 0; f < mesh->n_faces; f++) {
        double n[3];
        face_cross(mesh, f, n);
        out_areas[f] = 0.5 * sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    }
}

void tseg_mesh_face_normals(const tseg_mesh *mesh, double *out_normals)
{
    for (int32_t f = 0; f < mesh->n_faces; f++) {
        double n[3];
        face_cross(mesh, f, n);
        double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        double *o = out_normals + 3 * (size_t)f;
        if (len > 0 && isfinite(len)) {
            o[0] = n[0] / len;
            o[1] = n[1] / len;
            o[2] = n[2] / len;
        } else {
            o[0] = o[1] = o[2] = 0.0;
        }
    }
}

static void face_centroid(const tseg_mesh *mesh, int32_t f, double *c)
{
    const int32_t *t = mesh->faces + 3 * (size_t)f;
    for (int k = 0; k < 3; k++)
        c[k] = (mesh->vertices[3 * (size_t)t[0] + (size_t)k] +
                mesh->vertices[3 * (size_t)t[1] + (size_t)k] +
                mesh->vertices[3 * (size_t)t[2] + (size_t)k]) /
               3.0;
}

void tseg_mesh_face_centroids(const tseg_mesh *mesh, double *out_centroids)
{
    for (int32_t f = 0; f < mesh->n_faces; f++)
        face_centroid(mesh, f, out_centroids + 3 * (size_t)f);
}

double tseg_mesh_total_area(const tseg_mesh *mesh)
{
    double total = 0.0;
    for (int32_t f = 0; f < mesh->n_faces; f++) {
        double n[3];
        face_cross(mesh, f, n);
        total += 0.5 * sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    }
    return total;
}

/* Two passes without allocation: the surface centroid, then the mean distance to it. When the
   total area is zero every face counts equally, so the result stays finite. */
double tseg_mesh_average_radius(const tseg_mesh *mesh)
{
    double total = 0.0, centre[3] = {0, 0, 0};
    if (mesh->n_faces <= 0) return 0.0;
    for (int32_t f = 0; f < mesh->n_faces; f++) {
        double n[3], c[3];
        face_cross(mesh, f, n);
        face_centroid(mesh, f, c);
        double a = 0.5 * sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        total += a;
        for (int k = 0; k < 3; k++) centre[k] += a * c[k];
    }
    int uniform = !(total > 0);
    if (uniform) {
        centre[0] = centre[1] = centre[2] = 0.0;
        for (int32_t f = 0; f < mesh->n_faces; f++) {
            double c[3];
            face_centroid(mesh, f, c);
            for (int k = 0; k < 3; k++) centre[k] += c[k];
        }
        total = (double)mesh->n_faces;
    }
    for (int k = 0; k < 3; k++) centre[k] /= total;
    double sum = 0.0;
    for (int32_t f = 0; f < mesh->n_faces; f++) {
        double n[3], c[3];
        face_centroid(mesh, f, c);
        double a = 1.0;
        if (!uniform) {
            face_cross(mesh, f, n);
            a = 0.5 * sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        }
        double dx = c[0] - centre[0], dy = c[1] - centre[1], dz = c[2] - centre[2];
        sum += a * sqrt(dx * dx + dy * dy + dz * dz);
    }
    return sum / total;
}

double tseg_mesh_bbox_diagonal(const tseg_mesh *mesh)
{
    if (mesh->n_vertices <= 0) return 0.0;
    double lo[3], hi[3];
    for (int k = 0; k < 3; k++) lo[k] = hi[k] = mesh->vertices[k];
    for (int32_t v = 1; v < mesh->n_vertices; v++) {
        const double *p = mesh->vertices + 3 * (size_t)v;
        for (int k = 0; k < 3; k++) {
            if (p[k] < lo[k]) lo[k] = p[k];
            if (p[k] > hi[k]) hi[k] = p[k];
        }
    }
    double dx = hi[0] - lo[0], dy = hi[1] - lo[1], dz = hi[2] - lo[2];
    return sqrt(dx * dx + dy * dy + dz * dz);
}

int tseg_mesh_face_lead_corner(const tseg_mesh *mesh, int32_t f)
{
    const int32_t *t = mesh->faces + 3 * (size_t)f;
    double len[3], longest = 0;
    for (int i = 0; i < 3; i++) { /* len[i]: the edge opposite corner i */
        const double *p = mesh->vertices + 3 * (size_t)t[(i + 1) % 3];
        const double *q = mesh->vertices + 3 * (size_t)t[(i + 2) % 3];
        double dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
        len[i] = sqrt(dx * dx + dy * dy + dz * dz);
        if (len[i] > longest) longest = len[i];
    }
    if (!(longest > 0) || !isfinite(longest)) return 0;
    double q[3], best = -1;
    for (int i = 0; i < 3; i++) {
        q[i] = nearbyint(len[i] / longest * 1048576.0); /* 2^20 */
        if (q[i] > best) best = q[i];
    }
    int tied[3], n_tied = 0;
    for (int i = 0; i < 3; i++)
        if (q[i] == best) tied[n_tied++] = i;
    if (n_tied == 1) return tied[0];
    if (n_tied == 2) {
        /* Isosceles: of the two corners, the one whose counter-clockwise successor is the
           other (the orientation, not the numbering, decides). */
        return (tied[0] + 1) % 3 == tied[1] ? tied[0] : tied[1];
    }
    /* Equilateral up to the grid: nothing intrinsic is left; the lowest vertex index. */
    int corner = 0;
    for (int i = 1; i < 3; i++)
        if (t[i] < t[corner]) corner = i;
    return corner;
}
