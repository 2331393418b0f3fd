/* loop_subdiv.h: Loop subdivision of a triangle mesh, as pbrt-v4's
 * Shape "loopsubdiv" does it (Loop 1987, "Smooth Subdivision Surfaces Based
 * on Triangles"; Pharr, Jakob and Humphreys, "Physically Based Rendering",
 * 3rd ed. 2016, section 3.8, and pbrt-v4's util/loopsubdiv.cpp).
 *
 * Each level splits every triangle into four. A vertex of the coarser mesh
 * ("even") moves to
 *     interior, valence n:  (1 - n beta) v + beta sum(ring),
 *                           beta = 3/16 for n = 3, else 3 / (8 n);
 *     boundary:             3/4 v + 1/8 (b0 + b1)  (its two boundary neighbours);
 * a new vertex on the edge (a, b) ("odd") is at
 *     interior edge:        3/8 (a + b) + 1/8 (c + d)  (the opposite vertices),
 *     boundary edge:        1/2 (a + b).
 * After the last level every vertex is pushed to its limit position,
 *     interior:  (1 - n gamma) v + gamma sum(ring), gamma = 1 / (n + 3 / (8 beta)),
 *     boundary:  3/5 v + 1/5 (b0 + b1),
 * and given the limit-surface normal S x T of pbrt-v4, from the limit
 * positions of its ordered one-ring r_0 .. r_{n-1}:
 *     interior:  S = sum cos(2 pi j / n) r_j,  T = sum sin(2 pi j / n) r_j;
 *     boundary:  S = r_{n-1} - r_0 and T by the valence (2, 3, 4, or the
 *                general sin/cos weights of pbrt-v4).
 * The ring runs as pbrt-v4 walks it (from a triangle to the one across its
 * edge v -> next), which is clockwise about a triangle's counter-clockwise
 * normal: for a mesh whose triangles wind counter-clockwise seen from outside,
 * the normals point inward, as in pbrt-v4 (whose shading frame and front side
 * follow them).
 *
 * The vertices and triangles come in pbrt-v4's order: the even vertices in
 * their old order, then one new vertex per edge in the order the triangles
 * first meet them; triangle t's children are 4t .. 4t + 3, (v0, m01, m20),
 * (m01, v1, m12), (m20, m12, v2), (m01, m12, m20). Vertices no triangle uses
 * are dropped first.
 *
 * The mesh must be a manifold, consistently oriented: each edge in one or two
 * triangles, traversed in opposite directions by the two, each vertex's
 * triangles one fan. Anything else is an error that names the edge or vertex
 * (pbrt-v4 does not check, and would crash or loop). */
#ifndef MC_LOOP_SUBDIV_H
#define MC_LOOP_SUBDIV_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "core/error.h"

/* The most triangles a subdivision may make (4^levels times the input's). */
#define MC_LOOP_MAX_TRIANGLES ((size_t)1 << 22)

typedef struct mc_loop_mesh {
    size_t n_vertices, n_triangles;
    double *p;         /* 3 n_vertices limit positions */
    double *n;         /* 3 n_vertices unit limit normals (0 0 0 where the surface has
                        * none), or NULL without the limit */
    uint32_t *indices; /* 3 n_triangles */
} mc_loop_mesh;

/* Subdivide the mesh (p: 3 nv numbers; tri: 3 nt indices below nv) levels
 * times (levels >= 0). With limit (what pbrt-v4 does, and Shape "loopsubdiv"
 * here) the vertices are then pushed to the limit surface and given its
 * normals; without, out->p are the positions after the last level and out->n
 * is NULL. On failure err says what (MC_EUSAGE for the mesh, MC_EIO for
 * memory) and *out is empty. Caller frees *out with mc_loop_mesh_free, also
 * after a failure. */
mc_status mc_loop_subdivide(const double *p, size_t nv, const uint32_t *tri, size_t nt,
                            int levels, bool limit, mc_loop_mesh *out, mc_error *err);
void mc_loop_mesh_free(mc_loop_mesh *m);

#endif
