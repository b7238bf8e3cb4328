/*
 * tseg_ingest.h - the ingest driver: read a collection (tseg_source.h), describe every new
 * shape and segmentation (tseg_describe.h) and store them (tseg_index.h).
 *
 * One pass over the source. The calling thread reads the source, parses each mesh, looks it
 * up in the store and does every database write; n_threads worker threads build topology,
 * the describe context, the signature and the segment descriptors. Results are written in
 * the order the layout delivered the models, so shape ids are deterministic.
 *
 * Transactions: one per shape (its row, mesh, signature, all its new segmentations and
 * segments), so a crash or kill at any moment leaves only complete shapes, and re-running
 * picks up where it stopped.
 *
 * Concurrency: several processes may ingest into one database at once. What a shape needs is
 * decided from the store before it is described and decided again inside its write
 * transaction, so a shape or segmentation another writer stored meanwhile counts as already
 * stored (not as an error). A database locked by another writer is waited on per shape
 * (busy_wait_seconds); when the wait runs out the run fails, keeping every shape committed.
 *
 * Re-ingest: a shape already stored (same name and same tseg_mesh_hash) is not described again
 * for its signature; only the segmentations it lacks are added (their descriptors need the
 * context, so the mesh is described once more when there is something to add, and not at all
 * otherwise). This is how the labeled PSB attaches its labels to the PSB's shapes. Running the
 * same ingest twice changes nothing the second time.
 *
 * Segmentation sources are stored as entry names without the collection root, so the same
 * file reached through different archives is recognised: human .seg files from "data/seg/"
 * on (".../data/seg/Benchmark/12/12_3.seg" -> "data/seg/Benchmark/12/12_3.seg"), labels
 * files as "<folder>/<file>" ("LabeledDB_new/Human/12_labels.txt" -> "Human/12_labels.txt"),
 * manifest files as written.
 *
 * Bad entries (an unreadable mesh, a .seg file of the wrong length, a labels file that misses
 * or repeats faces, a shape name already stored with another mesh, two models with one name
 * in a source) are skipped and listed in the summary with their entry name and reason; the
 * rest is stored and tseg_ingest_run returns TSEG_OK. Only failures of the source as a whole
 * (also a source in which no model is found), of the database, of memory, or a cancel from
 * the progress callback are errors.
 *
 * Folders are walked through symbolic links (files and folders; a folder that is its own
 * ancestor is not entered again). Each mesh is stored repaired (tseg_mesh_repair: polygons
 * triangulated, faces without area and unused vertices left out); its .seg and labels files,
 * which index the file's faces, are mapped onto the stored triangles. The content hash that
 * identifies a shape is the mesh as the file has it.
 *
 * References: method paper Sec. 3 (the database of segmented shapes), Sec. 4.1 (descriptors).
 */
#ifndef TSEG_INGEST_H
#define TSEG_INGEST_H

#include "tseg_core.h"
#include "tseg_describe.h"
#include "tseg_index.h"
#include "tseg_source.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct tseg_ingest_params {
    tseg_layout_kind layout;   /* TSEG_LAYOUT_AUTO by default */
    const char *manifest_path; /* manifest file on disk (see tseg_layout_params), or NULL */
    /* Collection name; NULL (default): the source's file name without its extensions
       ("psb-full.tar.xz" -> "psb-full", folder "mycoll/" -> "mycoll"). */
    const char *collection;
    int n_threads;             /* describe worker threads, >= 1 (default 2) */
    /*
     * Meshes with more faces than this are skipped with a message naming the file, its face
     * count and the limit (tseg_mesh_load_params.max_faces, whose default this takes; 0: no
     * limit).
     */
    int32_t max_faces;
    /*
     * How long one shape waits for another writer's lock on the database before the run
     * fails (seconds, >= 0; default 600). The wait is retried in one-second steps, logged as
     * "database busy, retrying shape ..." warnings.
     */
    double busy_wait_seconds;
    tseg_describe_params describe;
    /*
     * Log (skips as warnings, per-shape notes at DEBUG) and progress: stage "reading <path>"
     * from the reader, then "ingest" with shapes finished (total unknown, -1, while the
     * reader's pass lasts; then the number of shapes queued). Called on the calling thread
     * only. May be NULL.
     */
    const tseg_reporter *reporter;
} tseg_ingest_params;

void tseg_ingest_params_init(tseg_ingest_params *params);

/* One skipped entry. */
typedef struct tseg_ingest_skip {
    char entry[256];  /* the archive entry / file name */
    char model[64];   /* the model it belongs to */
    tseg_status status;
    char reason[TSEG_ERROR_MSG_SIZE];
} tseg_ingest_skip;

typedef struct tseg_ingest_summary {
    int32_t n_models;               /* models delivered by the layout */
    int32_t n_shapes_added;         /* new shapes stored */
    int32_t n_shapes_existing;      /* models whose mesh was already stored */
    int32_t n_shapes_described;     /* meshes described (new + existing that gained data) */
    int32_t n_contexts_reused;      /* of them, stored shapes described from their stored
                                       fields (no rays, no geodesic marches; migration 004) */
    int64_t n_segmentations_added;
    int64_t n_segmentations_existing; /* already stored (same shape and source): unchanged */
    int64_t n_segments_added;
    int64_t n_boundary_stats_added; /* human segmentations given boundary statistics (new ones,
                                       and stored ones from before migration 003) */
    int32_t n_skipped;              /* bad entries skipped */
    tseg_ingest_skip *skipped;      /* [n_skipped], owned: tseg_ingest_summary_free */
    tseg_layout_summary layout;     /* what the reader saw */
    double seconds;                 /* wall-clock time of the run */
    double describe_seconds;        /* summed over workers */
} tseg_ingest_summary;

/*
 * Ingest the collection at source_path (archive or folder; a regular file ending in ".tsv" is
 * taken as a manifest whose folder is the source root) into store. params may be NULL
 * (defaults). out_summary (may be NULL) is filled even on failure with what was done; free it
 * with tseg_ingest_summary_free. Returns TSEG_OK when the pass completed (check
 * out_summary->n_skipped for partial success), else the status of the fatal failure
 * (TSEG_IO / TSEG_FORMAT / TSEG_NOTFOUND from the source, TSEG_NOTFOUND naming the source and
 * the layouts looked for when it yields no model, TSEG_DB, TSEG_NOMEM, TSEG_CANCELED). Everything committed before a failure stays committed.
 */
tseg_status tseg_ingest_run(tseg_store *store, const char *source_path,
                            const tseg_ingest_params *params, tseg_ingest_summary *out_summary,
                            tseg_error *err);

void tseg_ingest_summary_free(tseg_ingest_summary *summary);

/*
 * The source key stored for a segmentation entry (see above). Writes at most size bytes
 * (NUL-terminated) into out. kind as in tseg_store_insert_segmentation.
 */
void tseg_ingest_source_key(const char *entry_name, tseg_segmentation_kind kind, char *out,
                            size_t size);

#ifdef __cplusplus
}
#endif

#endif /* TSEG_INGEST_H */
