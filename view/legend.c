/*
 * legend.c - the colour legend of a coloured PLY: which segment or label each colour is,
 * written as a JSON sidecar file.
 */
#include "tseg_view.h"

#include <errno.h>
#include <string.h>

tseg_status tseg_view_write_legend(const char *path, const char *ply_name, const int32_t *face_ids,
                                   int32_t n_faces, char *const *label_names, int32_t n_labels,
                                   tseg_error *err)
{
    int32_t max_id = -1;
    for (int32_t f = 0; f < n_faces; f++) {
        if (face_ids[f] < 0 || (label_names && face_ids[f] >= n_labels))
            return tseg_error_set(err, TSEG_INVAL, "%s: face %d has id %d, outside the %s", path,
                                  (int)f, (int)face_ids[f], label_names ? "labels" : "segments");
        if (face_ids[f] > max_id) max_id = face_ids[f];
    }
    int32_t *counts = tseg_calloc((size_t)max_id + 1, sizeof *counts);
    if (!counts) return tseg_error_set(err, TSEG_NOMEM, "%s: out of memory", path);
    for (int32_t f = 0; f < n_faces; f++)
        counts[face_ids[f]]++;
    FILE *out = fopen(path, "w");
    if (!out) {
        tseg_free(counts);
        return tseg_error_set(err, TSEG_IO, "%s: cannot write: %s", path, strerror(errno));
    }
    fputs("{\"ply\": ", out);
    tseg_view_json_string(out, ply_name);
    fprintf(out, ", \"kind\": \"%s\", \"entries\": [", label_names ? "label" : "segment");
    int first = 1;
    for (int32_t id = 0; id <= max_id; id++) {
        if (!counts[id]) continue;
        uint8_t rgb[3];
        tseg_view_color(id, rgb);
        fprintf(out, "%s\n  {\"id\": %d, \"name\": ", first ? "" : ",", (int)id);
        if (label_names) {
            tseg_view_json_string(out, label_names[id]);
        } else {
            fprintf(out, "\"segment %d\"", (int)id);
        }
        fprintf(out, ", \"color\": \"#%02x%02x%02x\", \"rgb\": [%d, %d, %d], \"faces\": %d}",
                rgb[0], rgb[1], rgb[2], rgb[0], rgb[1], rgb[2], (int)counts[id]);
        first = 0;
    }
    fputs("\n]}\n", out);
    tseg_free(counts);
    if (fclose(out) != 0)
        return tseg_error_set(err, TSEG_IO, "%s: write failed: %s", path, strerror(errno));
    return TSEG_OK;
}
