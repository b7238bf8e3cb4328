/* fuzz_mesh_obj.c - libFuzzer target: the OBJ reader (tseg_mesh_load_memory, fuzz_mesh.h). */
#include "fuzz_mesh.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    return fuzz_mesh_bytes(data, size, TSEG_MESH_FORMAT_OBJ, "fuzz.obj");
}
