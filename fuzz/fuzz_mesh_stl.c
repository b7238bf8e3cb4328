/* fuzz_mesh_stl.c - libFuzzer target: the STL reader (tseg_mesh_load_memory, fuzz_mesh.h). */
#include "fuzz_mesh.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    return fuzz_mesh_bytes(data, size, TSEG_MESH_FORMAT_STL, "fuzz.stl");
}
