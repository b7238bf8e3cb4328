/*
 * fuzz_mesh.h - the body shared by the libFuzzer targets fuzz_mesh_<format>.c: load the bytes
 * with the format forced, and check the contract: either TSEG_OK with a mesh that validates
 * and builds a topology, or a failure with an empty mesh and a message naming the input.
 * Any breach aborts, which libFuzzer (and the replay test) reports.
 */
#ifndef TSEG_FUZZ_MESH_H
#define TSEG_FUZZ_MESH_H

#include "tseg_mesh.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static int fuzz_mesh_bytes(const uint8_t *data, size_t size, tseg_mesh_format format,
                           const char *name)
{
    tseg_mesh_load_params params;
    tseg_mesh_load_params_init(&params);
    params.format = format;
    for (int triangulate = 0; triangulate <= 1; triangulate++) {
        params.triangulate = triangulate;
        tseg_mesh mesh = {0};
        tseg_error err;
        tseg_error_clear(&err);
        tseg_status rc = tseg_mesh_load_memory(name, data, size, &params, &mesh, &err);
        if (rc == TSEG_OK) {
            if (tseg_mesh_validate(&mesh, name, &err) != TSEG_OK) abort();
            tseg_topology topology;
            if (tseg_topology_build(&mesh, &topology, &err) != TSEG_OK) abort();
            tseg_topology_free(&topology);
            tseg_mesh_free(&mesh);
        } else {
            if (rc != TSEG_FORMAT && rc != TSEG_NOMEM) abort();
            if (mesh.faces || mesh.vertices || mesh.n_faces || mesh.n_vertices) abort();
            if (!strstr(err.msg, name)) abort();
        }
    }
    return 0;
}

#endif
