/*
 * mesh_int.h - declarations shared between the mesh/ sources (not part of the public API).
 *
 * Internal names carry the prefix tseg_mesh_int_ so that they cannot collide with other
 * modules inside the one static link.
 */
#ifndef TSEG_MESH_INT_H
#define TSEG_MESH_INT_H

#include "tseg_mesh.h"

#include <locale.h>
#include <stddef.h>
#include <stdint.h>

/*
 * The strict OFF reader (off.c). data need not be NUL-terminated. name appears in every
 * error message ("<name>: line <n>: <problem>"). out_mesh is written only on success.
 */
tseg_status tseg_mesh_int_read_off(const char *name, const char *data, size_t size,
                                   const tseg_mesh_load_params *params, tseg_mesh *out_mesh,
                                   tseg_error *err);

/*
 * Shared checks and repairs applied to every loader's flat arrays (mesh.c): finite
 * coordinates, indices in range, degenerate faces (repeated index) rejected or kept per
 * params. `what` describes where face f came from for messages (may be NULL: "face <f>").
 */
tseg_status tseg_mesh_int_check_arrays(const char *name, const tseg_mesh *mesh,
                                       const tseg_mesh_load_params *params, tseg_error *err);

/*
 * Polygon corners [k] (k >= 3, vertex indices) into k - 2 triangles out [(k-2)*3]: a fan when
 * convex, else ear clipping (triangulate.c). scratch [k] and xy [2k] are workspace. Returns
 * the number of triangles written.
 */
int32_t tseg_mesh_int_triangulate(const double *vertices, const int32_t *corners, int32_t k,
                                  int32_t *scratch, double *xy, int32_t *out);

/*
 * A mesh from a reader's polygons (triangulate.c): vertices [n_vertices*3], face f's corners
 * corners[face_start[f] .. face_start[f+1]) (each >= 3, in range). Takes ownership of
 * vertices, face_start and corners (also on failure). Triangles only: out_mesh has no origin;
 * otherwise polygons are triangulated and out_mesh->origin maps the triangles to the faces.
 */
tseg_status tseg_mesh_int_from_polygons(const char *name, int32_t n_vertices, double *vertices,
                                        int32_t n_faces, int32_t *face_start, int32_t *corners,
                                        tseg_mesh *out_mesh, tseg_error *err);

/* Area of the triangle tri [3] over vertices (repair.c). */
double tseg_mesh_int_triangle_area(const double *vertices, const int32_t *tri);

/* Free an origin and everything it owns (repair.c); NULL is a no-op. */
void tseg_mesh_int_origin_free(tseg_mesh_origin *origin);
/* Deep copy; NULL for NULL; *out_nomem = 1 when memory ran out (repair.c). */
tseg_mesh_origin *tseg_mesh_int_origin_copy(const tseg_mesh_origin *origin, int32_t n_triangles,
                                            int *out_nomem);

/* The face limit (params->max_faces, 0 = none): TSEG_FORMAT naming the file, n_faces and the
   limit when n_faces exceeds it (mesh.c). */
tseg_status tseg_mesh_int_check_face_limit(const char *name, long long n_faces,
                                           const tseg_mesh_load_params *params, tseg_error *err);

/*
 * The face limit before the mesh is built (face_limit.c): the count the bytes declare (OFF,
 * PLY headers, binary STL) or hold (OBJ "f" and ASCII STL "endfacet" statements, counted;
 * not when is_prefix, i.e. data is only the first size of file_size bytes). TSEG_FORMAT as
 * tseg_mesh_int_check_face_limit when over; TSEG_OK otherwise, also when nothing is readable.
 */
tseg_status tseg_mesh_int_check_declared_faces(const char *name, const char *data, size_t size,
                                               size_t file_size, int is_prefix,
                                               tseg_mesh_format format,
                                               const tseg_mesh_load_params *params,
                                               tseg_error *err);

/* ------------------------------------------------ text scanning (text.c) */

/* A text buffer walked line by line; line is the 1-based number of the line last returned. */
typedef struct tseg_mesh_int_text {
    const char *name;        /* file name for the messages */
    const char *p;           /* start of the next line */
    const char *end;         /* end of the buffer (need not be NUL-terminated) */
    long line;               /* 0 before the first line */
    const char *binary_hint; /* "(...)" after a bad byte; NULL: "not a text file?" */
    tseg_error *err;
} tseg_mesh_int_text;

/* A run of non-blank bytes inside a line (not NUL-terminated). */
typedef struct tseg_mesh_int_token {
    const char *s;
    size_t n;
} tseg_mesh_int_token;

/* Space, tab, CR, VT or FF (a newline ends the line instead). */
int tseg_mesh_int_is_blank(char c);

/* Record "<name>: line <line>: <message>" in t->err and return TSEG_FORMAT. */
tseg_status tseg_mesh_int_text_fail(const tseg_mesh_int_text *t, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/*
 * The next line [*ls, *le) without its newline, comments included. Returns 1, 0 at the end of
 * the buffer, or -1 (error set, TSEG_FORMAT) on a byte other than printable ASCII or blank
 * before a '#'.
 */
int tseg_mesh_int_text_raw_line(tseg_mesh_int_text *t, const char **ls, const char **le);

/* The next token of [*cur, end) into *out, advancing *cur; 0 when only blanks are left. */
int tseg_mesh_int_next_token(const char **cur, const char *end, tseg_mesh_int_token *out);

/* Finite real (strtod, whole token): 0, -1 malformed, -2 non-finite. out may be NULL. */
int tseg_mesh_int_token_real(const tseg_mesh_int_token *t, double *out);

/* Decimal integer with an optional sign and |v| <= limit: 0, -1 malformed, -2 too large. */
int tseg_mesh_int_token_int(const tseg_mesh_int_token *t, long long limit, long long *out);

/* The token as a NUL-terminated string for messages, cut to size - 1 bytes. */
void tseg_mesh_int_token_show(const tseg_mesh_int_token *t, char *buf, size_t size);

/*
 * Switch this thread to the "C" numeric locale (strtod, printf); returns the locale to pass
 * to tseg_mesh_int_c_locale_leave with *old (0 when it could not be made: the thread's
 * locale then stays).
 */
locale_t tseg_mesh_int_c_locale_enter(locale_t *old);
void tseg_mesh_int_c_locale_leave(locale_t c_locale, locale_t old);

/* Number of faces of the mesh the raycaster was built from (raycast.c). */
int32_t tseg_mesh_int_raycaster_n_faces(const tseg_raycaster *rc);

/* ------------------------------------------------ indexed binary min-heap (geodesic.c) */

/*
 * A min-heap over node ids 0..n-1 keyed by dist[node], with decrease-key through a position
 * table. Ties are broken by the smaller node id so that every Dijkstra run is deterministic.
 */
typedef struct tseg_mesh_int_heap {
    int32_t *nodes; /* [capacity] heap order */
    int32_t *pos;   /* [n] position of node in nodes, -1 when absent */
    int32_t size;
    int32_t n;
} tseg_mesh_int_heap;

tseg_status tseg_mesh_int_heap_init(tseg_mesh_int_heap *heap, int32_t n);
void tseg_mesh_int_heap_free(tseg_mesh_int_heap *heap);
/* Insert node or lower its key; dist[node] must already hold the new (smaller) key. */
void tseg_mesh_int_heap_push_or_decrease(tseg_mesh_int_heap *heap, const double *dist,
                                         int32_t node);
/* Remove and return the node with the smallest key; -1 when empty. */
int32_t tseg_mesh_int_heap_pop(tseg_mesh_int_heap *heap, const double *dist);

/*
 * Fast-marching workspace (geodesic.c), reusable across runs on one mesh. A run costs
 * O(size of the sources' components), not O(mesh), so many single-source runs are cheap.
 */
/* One cache line per face: what a fast-marching step reads about it. */
typedef struct tseg_mesh_int_fmm_face {
    int32_t v[3];
    int32_t component; /* -1 for degenerate faces (repeated corner): edge updates only */
    double len[3];     /* len[e] = |v[e] v[e+1]| */
    double cd[3];      /* |v[k] - centroid| */
} tseg_mesh_int_fmm_face;

typedef struct tseg_mesh_int_fmm {
    const tseg_mesh *mesh;
    const tseg_topology *topology;
    tseg_mesh_int_fmm_face *faces; /* [n_faces] */
    int32_t *vf_start;             /* [n_vertices+1] vertex -> incident faces (CSR) */
    int32_t *vf;                   /* [3*n_faces] 4*face + local corner index */
    double *t;                     /* [n_vertices] arrival times, INFINITY when untouched */
    int32_t *label;                /* [n_vertices] which source the time came from */
    uint8_t *alive;                /* [n_vertices] */
    uint8_t *allowed;              /* [n_components] components the current run may cross */
    uint8_t *is_source;            /* [n_faces] source faces of the current run */
    int32_t *source_label;         /* [n_faces] cluster of edge-adjacent sources, -1 elsewhere */
    int32_t *queue;                /* [n_faces] scratch for the clustering */
    int32_t *touched;              /* [n_vertices] vertices whose t was set in this run */
    int32_t n_touched;
    tseg_mesh_int_heap heap; /* over vertices */
} tseg_mesh_int_fmm;

/* Up to this many sources tseg_geodesic_from_faces takes the minimum of single runs. */
#define TSEG_MESH_INT_FMM_EXACT_SOURCES 16

tseg_status tseg_mesh_int_fmm_init(tseg_mesh_int_fmm *fmm, const tseg_mesh *mesh,
                                   const tseg_topology *topology);
void tseg_mesh_int_fmm_free(tseg_mesh_int_fmm *fmm);

/*
 * March from the source faces (valid indices) through their components. Afterwards
 * tseg_mesh_int_fmm_face_distance gives the distance of any face of those components; call
 * tseg_mesh_int_fmm_reset before the next run.
 */
void tseg_mesh_int_fmm_run(tseg_mesh_int_fmm *fmm, const int32_t *sources, int32_t n_sources);
double tseg_mesh_int_fmm_face_distance(const tseg_mesh_int_fmm *fmm, int32_t face);
void tseg_mesh_int_fmm_reset(tseg_mesh_int_fmm *fmm, const int32_t *sources, int32_t n_sources);

#endif /* TSEG_MESH_INT_H */
