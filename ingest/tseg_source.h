/*
 * tseg_source.h - reading labeled mesh collections: sources (archives and folders), collection
 * layouts (PSB distribution, labeled PSB, manifest), and the .seg / labels file parsers.
 *
 * Three layers, each usable on its own:
 *
 *   1. A SOURCE (source.c) is an archive read with libarchive (tar, tar.gz, tar.xz, zip, 7z,
 *      any filter/format libarchive knows) or a folder walked recursively. It yields regular
 *      files only, one at a time, in one forward pass, with names relative to the source root.
 *      Archives are never unpacked to disk; an entry's contents are read into memory only when
 *      the caller asks for them. Archives stream: an entry can be read only while it is the
 *      current entry (xz is inherently sequential, so everything is designed for exactly one
 *      pass).
 *
 *   2. A LAYOUT (layout.c) turns that pass into MODELS: name (PSB id), category, mesh entry,
 *      human .seg entries (sorted by k numerically) and a labels entry. One pass; each model is
 *      handed to a callback once all of its entries have been seen (see "Delivery and memory").
 *
 *   3. PARSERS (segfile.c) for `.seg` files and `_labels.txt` files, with the one table that
 *      normalises label spellings per category.
 *
 * ---------------------------------------------------------------------------------------------
 * Layouts
 *
 *   TSEG_LAYOUT_PSB      the benchmark distribution (Chen et al. 2009):
 *                          <root>/data/off/<id>.off
 *                          <root>/data/seg/Benchmark/<id>/<id>_<k>.seg
 *                        categories from the id ranges of <root>/data/README.txt when present
 *                        (parsed; a range written in parentheses is excluded), else the built-in
 *                        table (tseg_psb_category_of_id). Spring (261-280) is excluded from the
 *                        benchmark and its files are not in the distributed archive (the .off
 *                        files are 1-260 and 281-400); should such files appear, those models
 *                        are skipped and counted in summary.n_excluded unless
 *                        params.include_excluded is set (then category "Spring").
 *   TSEG_LAYOUT_LABELED  the labeled PSB (Kalogerakis et al. 2010):
 *                          <root>/<Category>/<id>.off and <root>/<Category>/<id>_labels.txt
 *                        category = the folder name through tseg_category_canonical
 *                        ("FourLeg" -> "Fourleg", the benchmark's spelling).
 *   TSEG_LAYOUT_MANIFEST a tab-separated manifest (manifest.tsv inside the source, or a file on
 *                        disk given as params.manifest_path):
 *                          # comment; blank lines ignored
 *                          <mesh path> TAB <category> [TAB <file>]...
 *                        each <file> ending in ".seg" is a human segmentation (kept in the
 *                        order written), any other <file> is the labels file (at most one).
 *                        Paths are relative to the folder holding manifest.tsv inside the
 *                        source, or to the source root for params.manifest_path. Category "" or
 *                        "-" means unknown (NULL). The model name is the mesh file's stem.
 *
 *   TSEG_LAYOUT_AUTO     folders: all names are listed first; manifest.tsv (shallowest) wins,
 *                        then the PSB pattern, then the labeled pattern. Archives stream, so the
 *                        first entry that matches a pattern decides: manifest.tsv, then
 *                        .../data/off/<id>.off or .../data/seg/Benchmark/..., then
 *                        .../<Category>/<id>.off or <id>_labels.txt. Put manifest.tsv first in
 *                        an archive (or pass kind = TSEG_LAYOUT_MANIFEST).
 *
 * Entries that belong to no model of the chosen layout are skipped without being read and
 * counted in summary.n_skipped (logged at DEBUG).
 *
 * ---------------------------------------------------------------------------------------------
 * Delivery and memory
 *
 *   A model is delivered as soon as it is known to be complete:
 *     - LABELED: when both its .off and its _labels.txt have been seen;
 *     - MANIFEST: when every file the manifest lists for it has been seen (entries that come
 *       before an in-archive manifest are buffered until it is read);
 *     - PSB: only at the end of the pass, because nothing says how many .seg files a model
 *       has (and the distributed archive stores all 380 .off files before any .seg file).
 *   Models still pending at the end of the pass are delivered then, in ascending id order
 *   (models without a mesh entry are reported through the log, counted in
 *   summary.n_incomplete, and not delivered).
 *
 *   From an ARCHIVE, the needed entries of each pending model are buffered in memory as read,
 *   so peak memory is the raw size of the pending models: every .off and .seg file of the
 *   full PSB (bench/RESULTS.md has the measured peak), a few models at a time for the
 *   labeled PSB. From a FOLDER nothing is buffered during the pass: a model's files are read
 *   just before its callback, so memory is bounded by one model.
 *
 *   The callback may take ownership of any owned pointer of the model (copy it and set the
 *   field to NULL); whatever is left is freed with tseg_model_free after it returns. So a
 *   consumer can queue models to worker threads without copying (transeg eval --benchmark
 *   does), or keep them all (tseg_collection_read).
 *
 *   Errors: a corrupt or truncated archive gives TSEG_FORMAT (bad data) or TSEG_IO (read
 *   failure) with a message naming the archive and the entry. What was already read stays
 *   usable: entries returned before the failure are intact, and tseg_layout_read, unless
 *   params.deliver_on_error is 0, still delivers the models collected so far (each file a
 *   complete entry; a PSB model may then lack .seg files stored after the bad spot) before it
 *   returns the error.
 *
 * Thread safety: a tseg_source is used by one thread at a time. The parsers and the tables
 * are reentrant.
 *
 * Implementation: source.c (sources), layout.c with layout_classify.c, layout_pending.c,
 * layout_psb.c and layout_manifest.c (layouts), segfile.c (parsers), text.c (the line
 * scanner the parsers share).
 *
 * References: Chen, Golovinskiy, Funkhouser, "A benchmark for 3D mesh segmentation",
 * SIGGRAPH 2009 (the PSB layout and categories, data/README.txt); Kalogerakis, Hertzmann,
 * Singh, "Learning 3D mesh segmentation and labeling", SIGGRAPH 2010 (labeled PSB).
 */
#ifndef TSEG_SOURCE_H
#define TSEG_SOURCE_H

#include "tseg_core.h"

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ================================================================ sources */

typedef struct tseg_source tseg_source; /* opaque: a libarchive reader or a folder listing */

typedef enum tseg_source_kind {
    TSEG_SOURCE_ARCHIVE = 1,
    TSEG_SOURCE_FOLDER = 2
} tseg_source_kind;

typedef struct tseg_source_params {
    /* Refuse (TSEG_FORMAT) to read an entry larger than this many bytes. Default 1 GiB. */
    int64_t max_entry_bytes;
    /*
     * Progress (stage "reading <path>"): archives report compressed bytes consumed out of the
     * archive's size, folders report files out of the number of files. May be NULL.
     */
    const tseg_reporter *reporter;
} tseg_source_params;

void tseg_source_params_init(tseg_source_params *params);

/* One regular file of a source. Valid until the next tseg_source_next or tseg_source_close. */
typedef struct tseg_source_entry {
    const char *name; /* relative to the source root, '/'-separated, no leading "./" or "/" */
    int64_t size;     /* bytes, or -1 when the archive does not record it */
    int64_t index;    /* 0-based position among the regular files of this walk */
} tseg_source_entry;

/*
 * Open a source. path is a folder (walked recursively, relative names sorted bytewise (strcmp)
 * so the order is deterministic; symlinks are not followed) or an archive file of any format and
 * compression libarchive supports. params may be NULL (defaults). TSEG_NOTFOUND when path does
 * not exist, TSEG_FORMAT when a file is not a readable archive, TSEG_IO on read errors.
 */
tseg_status tseg_source_open(const char *path, const tseg_source_params *params,
                             tseg_source **out_source, tseg_error *err);

/* Close and free. Accepts NULL. */
void tseg_source_close(tseg_source *source);

tseg_source_kind tseg_source_kind_of(const tseg_source *source);
/* The path given to tseg_source_open. */
const char *tseg_source_path(const tseg_source *source);

/*
 * Advance to the next regular file (directories, links and special files are skipped). Sets
 * *out_entry to the entry, or to NULL at the end of the source (status TSEG_OK). After a
 * failure the source stays failed and every later call returns the same status.
 */
tseg_status tseg_source_next(tseg_source *source, const tseg_source_entry **out_entry,
                             tseg_error *err);

/*
 * Read the whole current entry into a new buffer (caller frees with tseg_free). The buffer
 * holds *out_size bytes followed by one NUL byte, so text parsers may treat it as a string.
 * From an archive, each entry can be read at most once (TSEG_INVAL on a second attempt);
 * an entry that is not read is skipped cheaply by the next tseg_source_next.
 */
tseg_status tseg_source_read(tseg_source *source, unsigned char **out_data, size_t *out_size,
                             tseg_error *err);

/*
 * Folders only: read the file `name` (relative to the root) at any time. Archives return
 * TSEG_INVAL (they stream; read entries while they are current). TSEG_NOTFOUND when absent.
 */
tseg_status tseg_source_read_file(tseg_source *source, const char *name,
                                  unsigned char **out_data, size_t *out_size, tseg_error *err);

/*
 * Folders: restart the walk from the first file. Archives: reopen the archive (which decodes
 * it again from the start: avoid for big compressed archives).
 */
tseg_status tseg_source_rewind(tseg_source *source, tseg_error *err);

/* ================================================================ layouts */

typedef enum tseg_layout_kind {
    TSEG_LAYOUT_AUTO = 0,
    TSEG_LAYOUT_PSB = 1,
    TSEG_LAYOUT_LABELED = 2,
    TSEG_LAYOUT_MANIFEST = 3
} tseg_layout_kind;

/* "auto", "psb", "labeled", "manifest". Never NULL. */
const char *tseg_layout_kind_name(tseg_layout_kind kind);
/* Inverse of tseg_layout_kind_name; TSEG_INVAL for an unknown name. */
tseg_status tseg_layout_kind_parse(const char *text, tseg_layout_kind *out_kind);

/* One file of a model. */
typedef struct tseg_file {
    char *name;          /* entry name relative to the source root; NULL: the model has none */
    unsigned char *data; /* contents + one NUL byte; NULL when not loaded (see load_* params) */
    size_t size;         /* bytes, not counting the NUL */
} tseg_file;

/* One model of a collection. All pointers are owned by the model (tseg_model_free). */
typedef struct tseg_model {
    char *name;       /* PSB id as written ("12"); manifest: the mesh file's stem */
    long id;          /* numeric id, or -1 when name is not a decimal number */
    char *category;   /* canonical category ("Human", "Fourleg"), NULL when unknown */
    tseg_file mesh;   /* the .off (or any mesh file named by a manifest) */
    int32_t n_segs;   /* human segmentations */
    tseg_file *segs;  /* [n_segs], sorted by k numerically (PSB), manifest order otherwise */
    int32_t *seg_k;   /* [n_segs] the k of <id>_<k>.seg (PSB); 0..n_segs-1 otherwise */
    tseg_file labels; /* labels.name == NULL when the model has no labels file */
} tseg_model;

/* Free everything the model owns and zero it. Accepts NULL. */
void tseg_model_free(tseg_model *model);

typedef struct tseg_layout_params {
    tseg_layout_kind kind;     /* TSEG_LAYOUT_AUTO by default */
    const char *manifest_path; /* a manifest file on disk (paths relative to the source root);
                                  NULL (default): manifest.tsv inside the source */
    int load_mesh;             /* read the mesh entries (default 1) */
    int load_segs;             /* read the .seg entries (default 1) */
    int load_labels;           /* read the labels entries (default 1) */
    int include_excluded;      /* PSB: keep models in excluded id ranges (Spring); default 0 */
    int deliver_on_error;      /* deliver what was collected before a source error; default 1 */
    tseg_source_params source; /* passed to tseg_source_open */
    const tseg_reporter *reporter; /* warnings (log) and progress; may be NULL */
} tseg_layout_params;

void tseg_layout_params_init(tseg_layout_params *params);

/* What one pass saw. */
typedef struct tseg_layout_summary {
    tseg_layout_kind kind;  /* the layout used (detected when AUTO) */
    char root[256];         /* PSB/labeled: the prefix before data/ or <Category>/ ("" = root) */
    int64_t n_entries;      /* regular files seen */
    int64_t n_skipped;      /* entries that belong to no model */
    int32_t n_models;       /* models delivered */
    int32_t n_incomplete;   /* models dropped for lack of a mesh entry */
    int32_t n_excluded;     /* PSB models in excluded ranges (Spring), not delivered */
    int32_t n_uncategorized;/* delivered models with category NULL */
    int32_t n_duplicates;   /* entries ignored because the same file was seen before */
    int categories_from_readme; /* PSB: 1 when data/README.txt supplied the id ranges */
} tseg_layout_summary;

/*
 * Called once per complete model, on the thread that called tseg_layout_read. The callback
 * may steal owned pointers (set them to NULL). Return TSEG_OK to go on; any other status
 * stops the pass, frees the remaining models, and is returned by tseg_layout_read (set err).
 */
typedef tseg_status (*tseg_model_fn)(void *user, tseg_model *model, tseg_error *err);

/*
 * One pass over the source at path (archive or folder), delivering each model to fn (see
 * "Delivery and memory" above). params may be NULL (defaults). out_summary may be NULL.
 * TSEG_FORMAT when the layout cannot be determined (nothing matched) or a manifest is
 * malformed (naming its line), TSEG_NOTFOUND when kind is MANIFEST and no manifest exists.
 */
tseg_status tseg_layout_read(const char *path, const tseg_layout_params *params,
                             tseg_model_fn fn, void *user, tseg_layout_summary *out_summary,
                             tseg_error *err);

/* All models of a source in memory, in delivery order. */
typedef struct tseg_collection {
    int32_t n_models;
    tseg_model *models; /* [n_models] */
    tseg_layout_summary summary;
} tseg_collection;

/*
 * tseg_layout_read into a list. On a source error the models read so far stay in *out (when
 * params->deliver_on_error) and the error is returned; free with tseg_collection_free.
 */
tseg_status tseg_collection_read(const char *path, const tseg_layout_params *params,
                                 tseg_collection *out, tseg_error *err);
void tseg_collection_free(tseg_collection *collection);

/* ---------------------------------------------------------------- categories */

/*
 * The PSB's built-in category table (data/README.txt): Human 1-20, Cup 21-40, Glasses 41-60,
 * Airplane 61-80, Ant 81-100, Chair 101-120, Octopus 121-140, Table 141-160, Teddy 161-180,
 * Hand 181-200, Plier 201-220, Fish 221-240, Bird 241-260, (Spring 261-280, excluded),
 * Armadillo 281-300, Bust 301-320, Mech 321-340, Bearing 341-360, Vase 361-380,
 * Fourleg 381-400. Returns the name, or NULL outside every range; *out_excluded (may be NULL)
 * is set to 1 for Spring.
 */
const char *tseg_psb_category_of_id(long id, int *out_excluded);

/* The 19 benchmark categories in the README's order (index 0..18), NULL past the end. */
const char *tseg_psb_category_name(int index);
#define TSEG_PSB_N_CATEGORIES 19

/*
 * Canonical spelling of a category name: case-insensitive match against the 19 PSB names
 * (and "Spring"), e.g. "FourLeg" -> "Fourleg". Unknown names are returned unchanged.
 */
const char *tseg_category_canonical(const char *name);

/* ================================================================ parsers */

/*
 * Parse a .seg file: one non-negative decimal integer per line (surrounding blanks and a CR
 * before the LF allowed, a final newline optional), one line per face in .off face order.
 * Ids are kept as read (they need not be compact; see tseg_seg_compact). expected_faces >= 0
 * requires exactly that many lines; -1 accepts any positive count. *out_ids (caller frees
 * with tseg_free) receives [*out_n_faces] ids. TSEG_FORMAT names `name`, the line and the
 * problem (not an integer, negative, too large, empty line, wrong number of lines);
 * TSEG_NOMEM on allocation failure. Nothing is returned on failure.
 */
tseg_status tseg_seg_parse(const char *name, const char *data, size_t size,
                           int32_t expected_faces, int32_t **out_ids, int32_t *out_n_faces,
                           tseg_error *err);

/*
 * Renumber ids to 0..n_segments-1 keeping their order (smallest id -> 0). out_compact
 * [n_faces] may alias ids. TSEG_NOMEM on allocation failure.
 */
tseg_status tseg_seg_compact(const int32_t *ids, int32_t n_faces, int32_t *out_compact,
                             int32_t *out_n_segments);

/* A parsed labels file. */
typedef struct tseg_labels {
    int32_t n_faces;
    int32_t n_labels;
    char **names;        /* [n_labels] canonical names (tseg_label_canonical), file order;
                            two spellings of one canonical name become one label */
    char **raw_names;    /* [n_labels] the first spelling as written in the file */
    int32_t *face_label; /* [n_faces] 0..n_labels-1 */
} tseg_labels;

/*
 * Parse a labels file (_labels.txt): pairs of lines, a label name, then the space-separated
 * 1-based indices of its faces (a CR before the LF and trailing blanks allowed; the index
 * line may be empty). Every face must carry exactly one label: a face listed twice, an index
 * outside 1..n_faces, a face left out, a non-number or a name line without its index line
 * give TSEG_FORMAT naming `name`, the line and the label. n_faces > 0 is the mesh's face
 * count; -1 takes it as the largest index listed. category (may be NULL) selects the
 * normalisation entries (see tseg_label_canonical). out must be zeroed or freed before;
 * on failure it is left empty. Free with tseg_labels_free.
 */
tseg_status tseg_labels_parse(const char *name, const char *data, size_t size,
                              const char *category, int32_t n_faces, tseg_labels *out,
                              tseg_error *err);
void tseg_labels_free(tseg_labels *labels);

/*
 * Canonical spelling of a label within a category, from the one normalisation table in
 * segfile.c (built from the 59 names of the labeled PSB: Armadillo's lowerArm, lowerLeg,
 * upperArm, upperLeg become Human's lowerarm, lowerleg, upperarm, upperleg). category may be
 * NULL (only the entries for every category apply). Names not in the table are returned as
 * given. The result is raw itself or a static string.
 */
const char *tseg_label_canonical(const char *category, const char *raw);

#ifdef __cplusplus
}
#endif

#endif /* TSEG_SOURCE_H */
