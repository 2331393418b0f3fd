/* ply.h: a reader for the PLY polygon files of pbrt-v4's Shape "plymesh"
 * (Turk 1994, "The PLY Polygon File Format"; what pbrt-v4 reads, through
 * RPly, in its util/mesh.cpp TriQuadMesh::ReadPLY).
 *
 * Formats ascii, binary_little_endian and binary_big_endian, gzip-compressed
 * or not (zlib, told by the gzip magic bytes). Element "vertex": x y z, and
 * when present nx ny nz and texture coordinates under the first of the names
 * pbrt-v4 tries, u v, s t, texture_u texture_v, texture_s texture_t. Element
 * "face": the list "vertex_indices" (or "vertex_index") of any integer count
 * and index types. Triangles come first, in file order; then each quad
 * (f0, f1, f2, f3) as the triangles (f0, f1, f2) and (f0, f2, f3), the two
 * pbrt-v4 makes of it (its bilinear patch (f0, f1, f3, f2), split as pbrt-v4's
 * ConvertToOnlyTriangles does; pbrt-v4 also makes the triangles, then the
 * patches). Faces of other sizes are skipped and counted, as pbrt-v4 skips
 * them with a warning. Other elements and properties are read and ignored.
 *
 * Errors (MC_EUSAGE; MC_EIO when memory runs out) name the place: in the
 * header and in an ascii body "NAME:LINE: what", in a binary body
 * "NAME: byte OFFSET: what" (OFFSET from 0; in a gzip file, of the
 * decompressed data). Every value is checked: numbers for their type's range,
 * positions, normals and uv finite, indices below the vertex count, the file
 * long enough for the counts its header gives (before anything is
 * allocated). */
#ifndef MC_PLY_H
#define MC_PLY_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "core/error.h"

/* The most bytes a file may hold, decompressed. */
#define MC_PLY_MAX_BYTES ((size_t)1 << 30)

typedef struct mc_ply_mesh {
    size_t n_vertices, n_triangles;
    double *p;           /* 3 n_vertices positions */
    double *n;           /* 3 n_vertices normals, or NULL */
    double *uv;          /* 2 n_vertices texture coordinates, or NULL */
    uint32_t *indices;   /* 3 n_triangles, each below n_vertices */
    size_t n_quads;      /* faces that were quads (two triangles each) */
    size_t n_skipped;    /* faces of other sizes, skipped */
    bool face_indices;   /* the faces carry "face_indices" (read, not kept) */
} mc_ply_mesh;

/* Read the size bytes at data (a PLY file, or one compressed with gzip) called
 * name in messages. Caller frees *mesh with mc_ply_mesh_free, also after a
 * failure. */
mc_status mc_ply_read_memory(const char *name, const void *data, size_t size, mc_ply_mesh *mesh,
                             mc_error *err);
void mc_ply_mesh_free(mc_ply_mesh *mesh);

#endif
