/* fuzz_ply.c: libFuzzer target for the PLY reader of Shape "plymesh"
 * (integrands/pixel/ply.c): any bytes, ascii, binary or gzip, give a mesh
 * whose indices are all below its vertex count and whose positions are
 * finite, or a NAME:LINE / NAME: byte OFFSET error; never a crash, a hang,
 * a leak or a sanitizer report. */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "integrands/pixel/ply.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    mc_ply_mesh mesh;
    mc_error err;
    if (mc_ply_read_memory("fuzz.ply", data, size, &mesh, &err) == MC_OK) {
        for (size_t i = 0; i < 3 * mesh.n_triangles; i++)
            if (mesh.indices[i] >= mesh.n_vertices)
                abort();
        for (size_t i = 0; i < 3 * mesh.n_vertices; i++)
            if (!isfinite(mesh.p[i]))
                abort();
    }
    mc_ply_mesh_free(&mesh);
    return 0;
}
