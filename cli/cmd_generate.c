/*
 * cmd_generate.c - `transeg generate DIR`: write a small synthetic labeled collection.
 *
 * The collection stands in for the benchmark on a fresh machine (the README's demo): four
 * categories of radially deformed spheres whose arms meet the body at concave creases, each
 * instance with its own random arm directions, lengths, anisotropic stretch and rotation.
 * Every shape gets two "human" segmentations (the part map at two crease thresholds, like two
 * annotators who disagree a little about where an arm starts) and a labels file with one
 * semantic label per face, in the labeled-PSB format. A manifest.tsv lists them all in the
 * manifest layout that `transeg ingest` reads.
 *
 * Layout written:
 *   DIR/manifest.tsv
 *   DIR/<Category>/<name>.off, <name>_0.seg, <name>_1.seg, <name>_labels.txt
 */
#include "cli_int.h"
#include "tseg_mesh.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#define MAX_ARMS 8

typedef struct category_spec {
    const char *name;
    int n_arms;
    double dirs[MAX_ARMS * 3];
    double length_lo, length_hi;
    const char *body_label;
    const char *arm_labels[MAX_ARMS]; /* semantic label of each arm */
    int is_dumbbell;
} category_spec;

static const category_spec categories[] = {
    {"Jack", 6, {1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1}, 1.2, 1.7, "body",
     {"spike", "spike", "spike", "spike", "spike", "spike"}, 0},
    {"Cross", 4, {1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0}, 1.4, 2.0, "body",
     {"arm", "arm", "arm", "arm"}, 0},
    {"Tripod", 4, {0.94, 0, -0.34, -0.47, 0.82, -0.34, -0.47, -0.82, -0.34, 0, 0, 1}, 1.3, 1.8,
     "torso", {"leg", "leg", "leg", "head"}, 0},
    {"Dumbbell", 0, {0}, 0, 0, "bulb", {0}, 1},
};

static int make_dir(const char *path)
{
    if (mkdir(path, 0755) == 0 || errno == EEXIST) return 0;
    return -1;
}

static int write_seg(const char *path, const int32_t *seg, int32_t n)
{
    FILE *f = fopen(path, "w");
    if (!f) return -1;
    for (int32_t i = 0; i < n; i++) fprintf(f, "%d\n", seg[i]);
    return fclose(f);
}

/* Labeled-PSB format: a label line, then the 1-based indices of its faces. */
static int write_labels(const char *path, const int32_t *label_of_face, int32_t n,
                        const char *const *names, int n_names)
{
    FILE *f = fopen(path, "w");
    if (!f) return -1;
    for (int l = 0; l < n_names; l++) {
        int any = 0;
        for (int32_t i = 0; i < n; i++) any |= label_of_face[i] == l;
        if (!any) continue;
        fprintf(f, "%s\n", names[l]);
        int first = 1;
        for (int32_t i = 0; i < n; i++)
            if (label_of_face[i] == l) {
                fprintf(f, first ? "%d" : " %d", i + 1);
                first = 0;
            }
        fputc('\n', f);
    }
    return fclose(f);
}

/* Distinct label names of a category: body first, then arm labels in order of appearance. */
static int category_label_names(const category_spec *c, const char **names)
{
    int n = 0;
    names[n++] = c->body_label;
    if (c->is_dumbbell) {
        names[n++] = "neck";
        return n;
    }
    for (int a = 0; a < c->n_arms; a++) {
        int seen = 0;
        for (int k = 0; k < n; k++) seen |= !strcmp(names[k], c->arm_labels[a]);
        if (!seen) names[n++] = c->arm_labels[a];
    }
    return n;
}

static int label_index(const char **names, int n, const char *name)
{
    for (int k = 0; k < n; k++)
        if (!strcmp(names[k], name)) return k;
    return 0;
}

/* Build one instance: mesh + two part maps (segment ids) + per-face label index. */
static tseg_status make_instance(const category_spec *c, tseg_rng *rng, int subdivisions,
                                 tseg_mesh *mesh, int32_t *seg[2], int32_t **labels,
                                 const char **names, int n_names)
{
    tseg_status rc;
    if (c->is_dumbbell) {
        int32_t *part = NULL;
        rc = tseg_shape_dumbbell(subdivisions, mesh, &part);
        if (rc != TSEG_OK) return rc;
        seg[0] = part;
        seg[1] = tseg_malloc_array((size_t)mesh->n_faces, sizeof(int32_t));
        *labels = tseg_malloc_array((size_t)mesh->n_faces, sizeof(int32_t));
        if (!seg[1] || !*labels) return TSEG_NOMEM;
        for (int32_t f = 0; f < mesh->n_faces; f++) {
            /* second annotator: both bulbs one segment, the neck another */
            seg[1][f] = part[f] == 1 ? 1 : 0;
            (*labels)[f] = part[f] == 1 ? 1 : 0; /* bulb / neck */
        }
        /* stretch along x and thicken a little: instance variation */
        double sx = 0.85 + 0.3 * tseg_rng_uniform(rng), syz = 0.9 + 0.2 * tseg_rng_uniform(rng);
        for (int32_t i = 0; i < mesh->n_vertices; i++) {
            mesh->vertices[3 * (size_t)i] *= sx;
            mesh->vertices[3 * (size_t)i + 1] *= syz;
            mesh->vertices[3 * (size_t)i + 2] *= syz;
        }
    } else {
        double dirs[MAX_ARMS * 3], lens[MAX_ARMS];
        for (int a = 0; a < c->n_arms; a++) {
            for (int k = 0; k < 3; k++)
                dirs[3 * a + k] = c->dirs[3 * a + k] + 0.12 * tseg_rng_normal(rng);
            lens[a] = c->length_lo + (c->length_hi - c->length_lo) * tseg_rng_uniform(rng);
        }
        double sharpness = 10.0 + 6.0 * tseg_rng_uniform(rng);
        int32_t *arm0 = NULL, *arm1 = NULL;
        rc = tseg_shape_star(subdivisions, c->n_arms, dirs, lens, sharpness, 0.06, mesh, &arm0);
        if (rc != TSEG_OK) return rc;
        tseg_mesh second;
        rc = tseg_shape_star(subdivisions, c->n_arms, dirs, lens, sharpness, 0.12, &second, &arm1);
        tseg_mesh_free(&second);
        if (rc != TSEG_OK) {
            tseg_free(arm0);
            return rc;
        }
        *labels = tseg_malloc_array((size_t)mesh->n_faces, sizeof(int32_t));
        if (!*labels) {
            tseg_free(arm0);
            tseg_free(arm1);
            return TSEG_NOMEM;
        }
        for (int32_t f = 0; f < mesh->n_faces; f++) {
            (*labels)[f] = arm0[f] < 0 ? 0 : label_index(names, n_names, c->arm_labels[arm0[f]]);
            arm0[f] += 1; /* body 0, arm k -> k+1 */
            arm1[f] += 1;
        }
        seg[0] = arm0;
        seg[1] = arm1;
    }
    double R[9];
    tseg_rng_rotation(rng, R);
    double t[3] = {tseg_rng_normal(rng), tseg_rng_normal(rng), tseg_rng_normal(rng)};
    tseg_mesh_transform(mesh, R, 0.5 + tseg_rng_uniform(rng), t);
    return TSEG_OK;
}

/* ---------------------------------------------------------------- cross-category shapes */

/* Labels of the composed shape: the Dumbbell's body labels and the Jack's limb label. */
static const char *const composed_labels[] = {"bulb", "neck", "spike"};

/*
 * One cross-category shape (method paper Fig. 6): the Dumbbell's bulbs and neck carrying the
 * Jack's spikes, three on each bulb pointing away from the neck, with the Jack's spike
 * lengths and the same per-instance variation. seg: one segment per part (bulbs, neck, each
 * spike); labels: bulb / neck / spike (indices into composed_labels).
 */
static tseg_status make_composed(tseg_rng *rng, int subdivisions, tseg_mesh *mesh,
                                 int32_t **seg, int32_t **labels)
{
    const category_spec *jack = &categories[0];
    static const int bulb[6] = {0, 0, 0, 1, 1, 1};
    static const double base[18] = {-1, 0, 0, 0, 1, 0, 0, -1, 0, 1, 0, 0, 0, 0, 1, 0, 0, -1};
    double dirs[18], lens[6];
    for (int a = 0; a < 6; a++) {
        for (int k = 0; k < 3; k++)
            dirs[3 * a + k] = base[3 * a + k] + 0.12 * tseg_rng_normal(rng);
        lens[a] = jack->length_lo + (jack->length_hi - jack->length_lo) * tseg_rng_uniform(rng);
    }
    double sharpness = 10.0 + 6.0 * tseg_rng_uniform(rng);
    tseg_status rc = tseg_shape_spiked_dumbbell(subdivisions, 6, bulb, dirs, lens, sharpness,
                                                0.06, mesh, seg);
    if (rc != TSEG_OK) return rc;
    *labels = tseg_malloc_array((size_t)mesh->n_faces, sizeof(int32_t));
    if (!*labels) return TSEG_NOMEM;
    for (int32_t f = 0; f < mesh->n_faces; f++) {
        int32_t part = (*seg)[f];
        (*labels)[f] = part == 1 ? 1 : part >= 3 ? 2 : 0;
    }
    double R[9];
    tseg_rng_rotation(rng, R);
    double t[3] = {tseg_rng_normal(rng), tseg_rng_normal(rng), tseg_rng_normal(rng)};
    tseg_mesh_transform(mesh, R, 0.5 + tseg_rng_uniform(rng), t);
    return TSEG_OK;
}

/* Write DIR/Composed/Composed<k>.off, _0.seg, _labels.txt for k = 1..n and their manifest
   DIR/manifest.tsv (category Composed). Returns the exit status. */
static int write_composed(const char *dir, long n, int subdivisions, tseg_rng *rng)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/Composed", dir);
    if (make_dir(path) != 0) {
        cli_errorf("generate: cannot create '%s': %s", path, strerror(errno));
        return TSEG_EXIT_FAIL;
    }
    snprintf(path, sizeof path, "%s/manifest.tsv", dir);
    FILE *manifest = fopen(path, "w");
    if (!manifest) {
        cli_errorf("generate: cannot write '%s': %s", path, strerror(errno));
        return TSEG_EXIT_FAIL;
    }
    fprintf(manifest, "# transeg manifest: mesh\tcategory\tfiles (.seg segmentations, "
                      "_labels.txt labels), paths relative to this file\n");
    int status = TSEG_EXIT_OK;
    for (long k = 0; k < n && status == TSEG_EXIT_OK; k++) {
        tseg_mesh mesh = {0};
        int32_t *seg = NULL, *labels = NULL;
        char name[64];
        snprintf(name, sizeof name, "Composed%02ld", k + 1);
        tseg_error err;
        tseg_error_clear(&err);
        tseg_status rc = make_composed(rng, subdivisions, &mesh, &seg, &labels);
        if (rc == TSEG_OK) {
            snprintf(path, sizeof path, "%s/Composed/%s.off", dir, name);
            rc = tseg_mesh_save_off(&mesh, path, &err);
        }
        if (rc == TSEG_OK) {
            snprintf(path, sizeof path, "%s/Composed/%s_0.seg", dir, name);
            if (write_seg(path, seg, mesh.n_faces) != 0) rc = TSEG_IO;
        }
        if (rc == TSEG_OK) {
            snprintf(path, sizeof path, "%s/Composed/%s_labels.txt", dir, name);
            if (write_labels(path, labels, mesh.n_faces, composed_labels, 3) != 0) rc = TSEG_IO;
        }
        if (rc != TSEG_OK) {
            cli_errorf("generate: %s: %s", name, err.msg[0] ? err.msg : tseg_status_str(rc));
            status = TSEG_EXIT_FAIL;
        } else {
            fprintf(manifest, "Composed/%s.off\tComposed\tComposed/%s_0.seg\t"
                              "Composed/%s_labels.txt\n", name, name, name);
        }
        tseg_free(seg);
        tseg_free(labels);
        tseg_mesh_free(&mesh);
    }
    if (fclose(manifest) != 0 && status == TSEG_EXIT_OK) {
        cli_errorf("generate: writing manifest failed");
        status = TSEG_EXIT_FAIL;
    }
    if (status == TSEG_EXIT_OK)
        fprintf(stderr, "transeg: generate: wrote %ld cross-category shapes (Dumbbell body, "
                "Jack spikes) to %s/Composed\n", n, dir);
    return status;
}

static void usage(FILE *out)
{
    fprintf(out,
            "usage: transeg generate DIR [--per-category N] [--subdivisions S] [--seed S]\n"
            "                            [--compose]\n\n"
            "Write a small synthetic labeled collection (4 categories of part-structured\n"
            "closed meshes, two segmentations and a labels file per shape, manifest.tsv) to\n"
            "DIR, for trying transeg without the benchmark data.\n\n"
            "  --per-category N   shapes per category (default 6)\n"
            "  --subdivisions S   icosphere subdivisions, 20*4^S faces (default 4)\n"
            "  --seed S           random seed (default 1)\n"
            "  --compose          instead, write N cross-category shapes (the Dumbbell's bulbs\n"
            "                     and neck with the Jack's spikes; labels bulb, neck, spike)\n"
            "                     to DIR/Composed and their manifest.tsv, as queries for a\n"
            "                     database holding both categories\n");
}

int tseg_cli_generate(int argc, char **argv)
{
    if (cli_wants_help(argc, argv)) {
        usage(stdout);
        return TSEG_EXIT_OK;
    }
    const char *dir = NULL;
    long per_category = 6, subdivisions = 4, seed = 1;
    int compose = 0;
    for (int i = 1; i < argc; i++) {
        long *target = NULL;
        if (!strcmp(argv[i], "--compose")) {
            compose = 1;
            continue;
        }
        if (!strcmp(argv[i], "--per-category")) target = &per_category;
        else if (!strcmp(argv[i], "--subdivisions")) target = &subdivisions;
        else if (!strcmp(argv[i], "--seed")) target = &seed;
        else if (argv[i][0] == '-') {
            cli_errorf("generate: unknown option '%s'", argv[i]);
            usage(stderr);
            return TSEG_EXIT_USAGE;
        } else if (!dir) {
            dir = argv[i];
            continue;
        } else {
            cli_errorf("generate: unexpected argument '%s'", argv[i]);
            return TSEG_EXIT_USAGE;
        }
        if (i + 1 >= argc || cli_parse_long(argv[i + 1], target) != 0) {
            cli_errorf("generate: %s needs an integer", argv[i]);
            return TSEG_EXIT_USAGE;
        }
        i++;
    }
    if (!dir) {
        usage(stderr);
        return TSEG_EXIT_USAGE;
    }
    if (per_category < 1 || per_category > 1000 || subdivisions < 1 || subdivisions > 6) {
        cli_errorf("generate: --per-category must be 1..1000 and --subdivisions 1..6");
        return TSEG_EXIT_USAGE;
    }
    if (make_dir(dir) != 0) {
        cli_errorf("generate: cannot create '%s': %s", dir, strerror(errno));
        return TSEG_EXIT_FAIL;
    }
    tseg_rng rng;
    tseg_rng_seed(&rng, (uint64_t)seed);
    if (compose) return write_composed(dir, per_category, (int)subdivisions, &rng);
    char path[4096];
    snprintf(path, sizeof path, "%s/manifest.tsv", dir);
    FILE *manifest = fopen(path, "w");
    if (!manifest) {
        cli_errorf("generate: cannot write '%s': %s", path, strerror(errno));
        return TSEG_EXIT_FAIL;
    }
    fprintf(manifest, "# transeg manifest: mesh\tcategory\tfiles (.seg segmentations, "
                      "_labels.txt labels), paths relative to this file\n");
    int status = TSEG_EXIT_OK, n_written = 0;
    size_t n_cat = sizeof categories / sizeof categories[0];
    for (size_t ci = 0; ci < n_cat && status == TSEG_EXIT_OK; ci++) {
        const category_spec *c = &categories[ci];
        snprintf(path, sizeof path, "%s/%s", dir, c->name);
        if (make_dir(path) != 0) {
            cli_errorf("generate: cannot create '%s': %s", path, strerror(errno));
            status = TSEG_EXIT_FAIL;
            break;
        }
        const char *names[MAX_ARMS + 1];
        int n_names = category_label_names(c, names);
        for (long k = 0; k < per_category; k++) {
            tseg_mesh mesh = {0};
            int32_t *seg[2] = {NULL, NULL}, *labels = NULL;
            char name[64];
            snprintf(name, sizeof name, "%s%02ld", c->name, k + 1);
            tseg_status rc = make_instance(c, &rng, (int)subdivisions, &mesh, seg, &labels,
                                           names, n_names);
            tseg_error err;
            tseg_error_clear(&err);
            if (rc == TSEG_OK) {
                snprintf(path, sizeof path, "%s/%s/%s.off", dir, c->name, name);
                rc = tseg_mesh_save_off(&mesh, path, &err);
            }
            for (int s = 0; s < 2 && rc == TSEG_OK; s++) {
                snprintf(path, sizeof path, "%s/%s/%s_%d.seg", dir, c->name, name, s);
                if (write_seg(path, seg[s], mesh.n_faces) != 0) rc = TSEG_IO;
            }
            if (rc == TSEG_OK) {
                snprintf(path, sizeof path, "%s/%s/%s_labels.txt", dir, c->name, name);
                if (write_labels(path, labels, mesh.n_faces, names, n_names) != 0) rc = TSEG_IO;
            }
            if (rc != TSEG_OK) {
                cli_errorf("generate: %s: %s", name, err.msg[0] ? err.msg : tseg_status_str(rc));
                status = TSEG_EXIT_FAIL;
            } else {
                fprintf(manifest, "%s/%s.off\t%s\t%s/%s_0.seg\t%s/%s_1.seg\t%s/%s_labels.txt\n",
                        c->name, name, c->name, c->name, name, c->name, name, c->name, name);
                n_written++;
            }
            tseg_free(seg[0]);
            tseg_free(seg[1]);
            tseg_free(labels);
            tseg_mesh_free(&mesh);
            if (status != TSEG_EXIT_OK) break;
        }
    }
    if (fclose(manifest) != 0 && status == TSEG_EXIT_OK) {
        cli_errorf("generate: writing manifest failed");
        status = TSEG_EXIT_FAIL;
    }
    if (status == TSEG_EXIT_OK)
        fprintf(stderr, "transeg: generate: wrote %d shapes in %zu categories to %s\n", n_written,
                n_cat, dir);
    return status;
}
