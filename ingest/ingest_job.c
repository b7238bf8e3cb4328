/*
 * ingest_job.c - the describe work of one ingest job, on a worker thread: the mesh's topology
 * and describe context (from the shape's stored fields when the reader found them), the
 * signature of a new shape, and every needed .seg and labels file parsed, mapped onto the
 * repaired mesh's triangles and described (descriptors, boundary statistics).
 *
 * References: method paper Sec. 3-4.1; describe/tseg_describe.h.
 */
#include "ingest_int.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void tseg_ingest_int_job_free(tseg_ingest_job *j)
{
    if (!j) return;
    tseg_model_free(&j->model);
    tseg_mesh_free(&j->mesh);
    tseg_free(j->need_seg);
    tseg_free(j->fields);
    for (int32_t i = 0; i < j->n_results; i++) {
        tseg_free(j->results[i].face_segment);
        tseg_free(j->results[i].descriptors);
        tseg_free(j->results[i].boundary);
        tseg_labels_free(&j->results[i].labels);
    }
    tseg_free(j->results);
    tseg_vec_free(&j->skips);
    tseg_free(j);
}

void tseg_ingest_int_add_skip(tseg_vec *skips, const char *entry, const char *model,
                              tseg_status status, const char *reason)
{
    tseg_ingest_skip skip;
    memset(&skip, 0, sizeof skip);
    snprintf(skip.entry, sizeof skip.entry, "%s", entry ? entry : "");
    snprintf(skip.model, sizeof skip.model, "%s", model ? model : "");
    skip.status = status;
    snprintf(skip.reason, sizeof skip.reason, "%s", reason ? reason : "");
    (void)tseg_vec_push(skips, &skip); /* a lost skip record under NOMEM is only a report */
}

/* Values per file face *values [*n] into values per triangle of mesh (in place). */
static tseg_status to_triangles(const tseg_mesh *mesh, int32_t **values, int32_t *n)
{
    if (!mesh->origin) return TSEG_OK;
    int32_t *per_triangle = tseg_malloc_array((size_t)mesh->n_faces, sizeof *per_triangle);
    if (!per_triangle) return TSEG_NOMEM;
    tseg_mesh_from_input(mesh, *values, per_triangle);
    tseg_free(*values);
    *values = per_triangle;
    *n = mesh->n_faces;
    return TSEG_OK;
}

void tseg_ingest_int_run_job(tseg_ingest_job *j, const tseg_describe_params *dparams)
{
    double t0 = tseg_time_now();
    tseg_topology topo;
    tseg_describe_context *ctx = NULL;
    memset(&topo, 0, sizeof topo);
    tseg_error err;
    tseg_error_clear(&err);
    const tseg_model *m = &j->model;
    /* .seg and labels files index the file's faces; the repaired mesh's triangles take the
       value of the face they came from (tseg_mesh_from_input). */
    int32_t n_input = tseg_mesh_input_faces(&j->mesh);

    tseg_status st = tseg_topology_build(&j->mesh, &topo, &err);
    if (st == TSEG_OK && j->fields_reused)
        st = tseg_describe_context_create_from_fields(&j->mesh, &topo, dparams, j->fields,
                                                      j->fields + j->mesh.n_faces,
                                                      j->fields_max_geodesic, &ctx, &err);
    else if (st == TSEG_OK)
        st = tseg_describe_context_create(&j->mesh, &topo, dparams, NULL, &ctx, &err);
    if (st == TSEG_OK && !j->fields_reused) {
        /* Kept for the writer to store; without memory for them the shape is only not
           reusable later. */
        size_t nf = (size_t)j->mesh.n_faces;
        j->fields = tseg_malloc_array(2 * nf, sizeof *j->fields);
        if (j->fields) {
            memcpy(j->fields, ctx->sdf, nf * sizeof *j->fields);
            memcpy(j->fields + nf, ctx->centricity, nf * sizeof *j->fields);
            j->fields_max_geodesic = ctx->max_geodesic;
        }
    }
    if (st != TSEG_OK) {
        j->status = st;
        tseg_error_wrap(&err, st, "%s", m->mesh.name ? m->mesh.name : m->name);
        j->error = err;
        goto done;
    }
    if (!j->existing_id) {
        st = tseg_describe_signature(ctx, j->signature);
        if (st != TSEG_OK) {
            j->status = st;
            tseg_error_set(&j->error, st, "%s: the signature is undefined (%s)", m->mesh.name,
                           tseg_status_str(st));
            goto done;
        }
    }
    int32_t capacity = m->n_segs + 1;
    j->results = tseg_calloc((size_t)capacity, sizeof *j->results);
    if (!j->results) {
        j->status = tseg_error_set(&j->error, TSEG_NOMEM, "out of memory describing %s", m->name);
        goto done;
    }
    for (int32_t s = 0; s < m->n_segs; s++) {
        if (!j->need_seg[s]) continue;
        const tseg_file *file = &m->segs[s];
        tseg_ingest_result *r = &j->results[j->n_results];
        int32_t *ids = NULL, n_read = 0;
        tseg_error_clear(&err);
        if (!file->data) {
            tseg_ingest_int_add_skip(&j->skips, file->name, m->name, TSEG_IO, "the entry could not be read");
            continue;
        }
        st = tseg_seg_parse(file->name, (const char *)file->data, file->size, n_input, &ids,
                            &n_read, &err);
        if (st == TSEG_OK) st = to_triangles(&j->mesh, &ids, &n_read);
        if (st == TSEG_OK) st = tseg_seg_compact(ids, n_read, ids, &r->n_segments);
        if (st == TSEG_NOMEM) {
            tseg_free(ids);
            j->status = tseg_error_set(&j->error, TSEG_NOMEM, "out of memory reading %s",
                                       file->name);
            goto done;
        }
        if (st != TSEG_OK) {
            tseg_free(ids);
            tseg_ingest_int_add_skip(&j->skips, file->name, m->name, st, err.msg);
            continue;
        }
        r->descriptors = tseg_malloc_array((size_t)r->n_segments * TSEG_DESCRIBE_DIMS,
                                           sizeof(double));
        if (!r->descriptors) {
            tseg_free(ids);
            j->status = tseg_error_set(&j->error, TSEG_NOMEM, "out of memory describing %s",
                                       file->name);
            goto done;
        }
        st = tseg_describe_segmentation(ctx, ids, r->n_segments, r->descriptors);
        if (st != TSEG_OK) {
            tseg_free(ids);
            tseg_free(r->descriptors);
            r->descriptors = NULL;
            if (st == TSEG_NOMEM) {
                j->status = tseg_error_set(&j->error, st, "out of memory describing %s",
                                           file->name);
                goto done;
            }
            tseg_ingest_int_add_skip(&j->skips, file->name, m->name, st, "its segments cannot be described");
            continue;
        }
        r->kind = TSEG_SEGMENTATION_HUMAN;
        r->face_segment = ids;
        r->stored = j->need_seg[s] == 2;
        /* Where this human cut (the transfer's boundary prior). Only NOMEM is possible once
           the ids are valid; the segmentation is stored without statistics then. */
        r->boundary = tseg_malloc_array((size_t)2 * TSEG_BOUNDARY_CELLS, sizeof(double));
        if (r->boundary &&
            tseg_describe_boundary_stats(ctx, ids, r->boundary,
                                         r->boundary + TSEG_BOUNDARY_CELLS) != TSEG_OK) {
            tseg_free(r->boundary);
            r->boundary = NULL;
        }
        tseg_ingest_source_key(file->name, r->kind, r->source, sizeof r->source);
        j->n_results++;
    }
    if (j->need_labels) {
        const tseg_file *file = &m->labels;
        tseg_ingest_result *r = &j->results[j->n_results];
        tseg_error_clear(&err);
        if (!file->data) {
            tseg_ingest_int_add_skip(&j->skips, file->name, m->name, TSEG_IO, "the entry could not be read");
        } else {
            st = tseg_labels_parse(file->name, (const char *)file->data, file->size, m->category,
                                   n_input, &r->labels, &err);
            if (st == TSEG_OK &&
                to_triangles(&j->mesh, &r->labels.face_label, &r->labels.n_faces) != TSEG_OK) {
                tseg_labels_free(&r->labels);
                st = TSEG_NOMEM;
            }
            if (st == TSEG_NOMEM) {
                j->status = tseg_error_set(&j->error, st, "out of memory reading %s", file->name);
                goto done;
            }
            if (st != TSEG_OK) {
                tseg_ingest_int_add_skip(&j->skips, file->name, m->name, st, err.msg);
            } else {
                r->n_segments = r->labels.n_labels;
                r->descriptors = tseg_malloc_array((size_t)r->n_segments * TSEG_DESCRIBE_DIMS,
                                                   sizeof(double));
                st = r->descriptors ? tseg_describe_segmentation(ctx, r->labels.face_label,
                                                                 r->n_segments, r->descriptors)
                                    : TSEG_NOMEM;
                if (st == TSEG_NOMEM) {
                    j->status = tseg_error_set(&j->error, st, "out of memory describing %s",
                                               file->name);
                    tseg_labels_free(&r->labels);
                    tseg_free(r->descriptors);
                    r->descriptors = NULL;
                    goto done;
                }
                if (st != TSEG_OK) {
                    tseg_ingest_int_add_skip(&j->skips, file->name, m->name, st,
                             "its segments cannot be described");
                    tseg_labels_free(&r->labels);
                    tseg_free(r->descriptors);
                    r->descriptors = NULL;
                } else {
                    r->kind = TSEG_SEGMENTATION_LABELS;
                    /* The parser owns face_label; keep it there and point at it. */
                    r->face_segment = NULL;
                    tseg_ingest_source_key(file->name, r->kind, r->source, sizeof r->source);
                    j->n_results++;
                }
            }
        }
    }
done:
    tseg_describe_context_destroy(ctx);
    tseg_topology_free(&topo);
    j->seconds = tseg_time_now() - t0;
}
