/*
 * segment_mesh.c - segment a mesh by transfer from a transeg database, using only the
 * installed transeg.h and libtranseg:
 *
 *     segment_mesh DB MESH OUT.seg
 *
 * writes OUT.seg, one line per face of MESH with its segment id (the Princeton Segmentation
 * Benchmark's .seg format). Build it against an installed transeg with pkg-config,
 *
 *     cc segment_mesh.c $(pkg-config --cflags --libs transeg) -o segment_mesh
 *
 * or with CMake (examples/CMakeLists.txt: find_package(transeg)).
 */
#include <transeg.h>

#include <stdio.h>
#include <stdlib.h>

int main(int argc, char **argv)
{
    if (argc != 4) {
        fprintf(stderr, "usage: segment_mesh DB MESH OUT.seg\n");
        return 2;
    }
    int status = 1;
    transeg_db *db = NULL;
    double *vertices = NULL;
    int32_t *faces = NULL, *face_segment = NULL;
    int32_t n_vertices = 0, n_faces = 0, n_segments = 0;
    transeg_options options;
    transeg_options_init(&options); /* seed 1, automatic segment count */

    /* Read-only: nothing is written beside the database. */
    if (transeg_open(argv[1], TRANSEG_OPEN_READONLY, &db) != TRANSEG_OK ||
        transeg_load_mesh(db, argv[2], &vertices, &n_vertices, &faces, &n_faces) != TRANSEG_OK)
        goto fail;
    face_segment = malloc((size_t)n_faces * sizeof *face_segment);
    if (!face_segment) {
        fprintf(stderr, "segment_mesh: out of memory\n");
        goto done;
    }
    if (transeg_segment(db, vertices, n_vertices, faces, n_faces, &options, face_segment,
                        &n_segments) != TRANSEG_OK)
        goto fail;
    for (int i = 0; i < transeg_warning_count(db); i++)
        fprintf(stderr, "segment_mesh: warning: %s\n", transeg_warning(db, i));

    FILE *out = fopen(argv[3], "w");
    if (!out) {
        perror(argv[3]);
        goto done;
    }
    for (int32_t f = 0; f < n_faces; f++) fprintf(out, "%d\n", (int)face_segment[f]);
    if (fclose(out) != 0) {
        perror(argv[3]);
        goto done;
    }
    printf("%s: %d segments of %d faces (transeg %s)\n", argv[2], (int)n_segments,
           (int)n_faces, transeg_version());
    status = 0;
    goto done;
fail:
    fprintf(stderr, "segment_mesh: %s\n", transeg_errmsg(db));
done:
    free(face_segment);
    transeg_free(vertices);
    transeg_free(faces);
    transeg_close(db);
    return status;
}
