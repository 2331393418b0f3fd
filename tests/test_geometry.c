/* test_geometry.c: Loop subdivision (integrands/pixel/loop_subdiv.c) and the
 * PLY reader (integrands/pixel/ply.c), alone and through Shape "loopsubdiv"
 * and "plymesh".
 *
 * Deterministic checks, no statistics (so no significance level):
 * - Loop's rules (Loop 1987, "Smooth Subdivision Surfaces Based on
 *   Triangles"; pbrt-v4's loopsubdiv) against positions derived by hand:
 *   - regular tetrahedron (every vertex of valence 3, beta = 3/16, and the
 *     four vertices sum to 0): level 1 puts the old vertices at v/4 and the
 *     edge vertices at (a + b)/4; the limit of that mesh is v/5 at the old
 *     vertices (gamma = 1/5) and 7/48 (a + b) at the edge vertices (valence
 *     6, gamma = 1/12); by symmetry the limit normals are -v/|v| and
 *     -(a + b)/|a + b| (pbrt-v4's S x T points inward for triangles that
 *     wind counter-clockwise seen from outside);
 *   - regular icosahedron (valence 5, beta = 3/40, a vertex's neighbours sum
 *     to sqrt(5) v): level 1 puts v at (5/8 + 3 sqrt(5)/40) v, the edge
 *     vertex of a = (0, 1, phi), b = (0, -1, phi) at (0, 0, (3 phi + 1)/4);
 *     the limit puts v at (1/2 + sqrt(5)/10) v with normal -v/|v|;
 *   - an open 3 x 3 grid in z = 0 with its centre raised to z = 1: level 1
 *     gives the centre (1, 1, 5/8), the corner (1/8, 1/8, 0) (boundary rule
 *     3/4, 1/8, 1/8), the edge vertex (1, 1/2, 3/8) (3/8, 3/8, 1/8, 1/8),
 *     the boundary edge vertex (1/2, 0, 0) (1/2, 1/2); the limit gives the
 *     centre (1, 1, 1/2) with normal (0, 0, -1) and keeps (1, 0, 0) (3/5,
 *     1/5, 1/5);
 *   - 4^L F triangles and, for closed meshes, 2 + 2 * 4^L F / 4 vertices
 *     (Euler's formula); a planar mesh stays in its plane with the plane's
 *     normal; a non-manifold or inconsistently oriented mesh is refused.
 * - PLY: one mesh written as ascii, binary_little_endian, binary_big_endian
 *   (with other count and index types) and gzip-compressed ascii loads to
 *   bit-identical arrays; quads split as pbrt-v4 does, other faces skipped;
 *   the uv names pbrt-v4 accepts; malformed files fail at NAME:LINE or
 *   NAME: byte OFFSET.
 * - With `--killeroo SOURCE_ROOT`: the killeroo scenes beside the project
 *   (SOURCE_ROOT/../shared/scenes/killeroos, or ../../shared; exit 77 when
 *   absent): killeroo-ply's plymesh has the triangles of the control mesh
 *   (the same indices, the same positions once rounded to float),
 *   killeroo-simple and killeroo-moving load subdivided (4 x 8316 triangles
 *   per killeroo) without a control-mesh warning.
 * Prints one line per check and `N passed, M failed`. */
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <zlib.h>

#include "integrands/pixel/loop_subdiv.h"
#include "integrands/pixel/ply.h"
#include "integrands/pixel/scene.h"
#include "tests/check.h"

static bool near3(const double *p, double x, double y, double z, double tol)
{
    return fabs(p[0] - x) <= tol && fabs(p[1] - y) <= tol && fabs(p[2] - z) <= tol;
}

/* The first vertex of m at (x, y, z), or -1. */
static long find_vertex(const mc_loop_mesh *m, double x, double y, double z)
{
    for (size_t i = 0; i < m->n_vertices; i++)
        if (near3(m->p + 3 * i, x, y, z, 1e-12))
            return (long)i;
    return -1;
}

static mc_status subdivide(const double *p, size_t nv, const uint32_t *tri, size_t nt, int levels,
                           bool limit, mc_loop_mesh *m, mc_error *err)
{
    return mc_loop_subdivide(p, nv, tri, nt, levels, limit, m, err);
}

/* ---------------------------------------------------------------- tetrahedron */

static const double tet_p[] = {1, 1, 1, 1, -1, -1, -1, 1, -1, -1, -1, 1};
static const uint32_t tet_t[] = {0, 1, 2, 0, 3, 1,
                                 0, 2, 3, 1, 3, 2}; /* counter-clockwise from outside */

static void test_tetrahedron(void)
{
    mc_loop_mesh m;
    mc_error err = {{0}};
    mc_status s = subdivide(tet_p, 4, tet_t, 4, 1, false, &m, &err);
    bool ok = s == MC_OK && m.n_vertices == 10 && m.n_triangles == 16 && !m.n;
    for (int i = 0; ok && i < 4; i++)
        ok =
            near3(m.p + 3 * i, tet_p[3 * i] / 4, tet_p[3 * i + 1] / 4, tet_p[3 * i + 2] / 4, 1e-15);
    int edges = 0;
    for (int a = 0; ok && a < 4; a++)
        for (int b = a + 1; b < 4; b++) {
            long v = find_vertex(&m, (tet_p[3 * a] + tet_p[3 * b]) / 4,
                                 (tet_p[3 * a + 1] + tet_p[3 * b + 1]) / 4,
                                 (tet_p[3 * a + 2] + tet_p[3 * b + 2]) / 4);
            edges += v >= 4;
        }
    /* the children keep the winding: each normal points away from the centre */
    size_t outward = 0;
    for (size_t t = 0; ok && t < m.n_triangles; t++) {
        const double *a = m.p + 3 * m.indices[3 * t], *b = m.p + 3 * m.indices[3 * t + 1],
                     *c = m.p + 3 * m.indices[3 * t + 2];
        double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]},
               w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        double n[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                       u[0] * w[1] - u[1] * w[0]};
        outward += n[0] * (a[0] + b[0] + c[0]) + n[1] * (a[1] + b[1] + c[1]) +
                       n[2] * (a[2] + b[2] + c[2]) >
                   0;
    }
    check(ok && edges == 6 && outward == 16,
          "tetrahedron, level 1: 10 vertices, 16 triangles, old vertices at v/4, the 6 edge "
          "vertices at (a + b)/4, winding kept (%d edges, %zu outward) %s",
          edges, outward, err.msg);
    mc_loop_mesh_free(&m);

    s = subdivide(tet_p, 4, tet_t, 4, 1, true, &m, &err);
    ok = s == MC_OK && m.n_vertices == 10 && m.n;
    double r3 = sqrt(3.0);
    for (int i = 0; ok && i < 4; i++) {
        const double *v = tet_p + 3 * i;
        ok = near3(m.p + 3 * i, v[0] / 5, v[1] / 5, v[2] / 5, 1e-15) &&
             near3(m.n + 3 * i, -v[0] / r3, -v[1] / r3, -v[2] / r3, 1e-12);
    }
    int limit_edges = 0;
    for (int a = 0; ok && a < 4; a++)
        for (int b = a + 1; b < 4; b++) {
            double s3[3];
            for (int k = 0; k < 3; k++)
                s3[k] = tet_p[3 * a + k] + tet_p[3 * b + k];
            long v = find_vertex(&m, 7 * s3[0] / 48, 7 * s3[1] / 48, 7 * s3[2] / 48);
            double len = sqrt(s3[0] * s3[0] + s3[1] * s3[1] + s3[2] * s3[2]);
            limit_edges +=
                v >= 4 && near3(m.n + 3 * v, -s3[0] / len, -s3[1] / len, -s3[2] / len, 1e-12);
        }
    check(ok && limit_edges == 6,
          "tetrahedron, level 1 limit: old vertices at v/5 with normal -v/|v|, edge vertices at "
          "7/48 (a + b) with normal -(a + b)/|a + b| (%d of 6) %s",
          limit_edges, err.msg);
    mc_loop_mesh_free(&m);

    /* 4^L F triangles, 2 + 4^L F / 2 vertices */
    bool counts = true;
    for (int L = 0; L <= 4; L++) {
        s = subdivide(tet_p, 4, tet_t, 4, L, true, &m, &err);
        size_t f = (size_t)4 << (2 * L);
        counts = counts && s == MC_OK && m.n_triangles == f && m.n_vertices == 2 + f / 2;
        mc_loop_mesh_free(&m);
    }
    check(counts, "tetrahedron, levels 0..4: 4 x 4^L triangles and 2 + 2 x 4^L vertices %s",
          err.msg);
}

/* ---------------------------------------------------------------- icosahedron */

static void test_icosahedron(void)
{
    const double phi = (1 + sqrt(5.0)) / 2;
    double p[36];
    int n = 0;
    for (int s1 = -1; s1 <= 1; s1 += 2)
        for (int s2 = -1; s2 <= 1; s2 += 2) {
            double c[3][3] = {{0, s1, s2 * phi}, {s1, s2 * phi, 0}, {s2 * phi, 0, s1}};
            for (int k = 0; k < 3; k++, n++)
                memcpy(p + 3 * n, c[k], sizeof c[k]);
        }
    /* the faces: the triples at mutual distance 2, wound counter-clockwise from outside */
    uint32_t tri[60];
    int nt = 0;
    for (int a = 0; a < 12; a++)
        for (int b = a + 1; b < 12; b++)
            for (int c = b + 1; c < 12; c++) {
                const int ix[3] = {a, b, c};
                bool edge = true;
                for (int i = 0; i < 3; i++) {
                    const double *u = p + 3 * ix[i], *v = p + 3 * ix[(i + 1) % 3];
                    double d2 = (u[0] - v[0]) * (u[0] - v[0]) + (u[1] - v[1]) * (u[1] - v[1]) +
                                (u[2] - v[2]) * (u[2] - v[2]);
                    edge = edge && fabs(d2 - 4) < 1e-9;
                }
                if (!edge)
                    continue;
                const double *A = p + 3 * a, *B = p + 3 * b, *C = p + 3 * c;
                double u[3] = {B[0] - A[0], B[1] - A[1], B[2] - A[2]},
                       w[3] = {C[0] - A[0], C[1] - A[1], C[2] - A[2]};
                double out = (u[1] * w[2] - u[2] * w[1]) * A[0] +
                             (u[2] * w[0] - u[0] * w[2]) * A[1] +
                             (u[0] * w[1] - u[1] * w[0]) * A[2];
                uint32_t t3[3] = {(uint32_t)a, (uint32_t)(out > 0 ? b : c),
                                  (uint32_t)(out > 0 ? c : b)};
                memcpy(tri + 3 * nt++, t3, sizeof t3);
            }
    check(nt == 20, "icosahedron: 20 faces found (%d)", nt);
    mc_loop_mesh m;
    mc_error err = {{0}};
    mc_status s = subdivide(p, 12, tri, 20, 1, false, &m, &err);
    double even = 5.0 / 8 + 3 * sqrt(5.0) / 40;
    bool ok = s == MC_OK && m.n_vertices == 42 && m.n_triangles == 80;
    for (int i = 0; ok && i < 12; i++)
        ok = near3(m.p + 3 * i, even * p[3 * i], even * p[3 * i + 1], even * p[3 * i + 2], 1e-14);
    long odd = ok ? find_vertex(&m, 0, 0, (3 * phi + 1) / 4) : -1;
    check(ok && odd >= 12,
          "icosahedron, level 1: vertices at (5/8 + 3 sqrt(5)/40) v, the edge vertex of "
          "(0, +-1, phi) at (0, 0, (3 phi + 1)/4) %s",
          err.msg);
    mc_loop_mesh_free(&m);
    s = subdivide(p, 12, tri, 20, 1, true, &m, &err);
    double lim = 0.5 + sqrt(5.0) / 10, r = sqrt(1 + phi * phi);
    ok = s == MC_OK && m.n_vertices == 42;
    for (int i = 0; ok && i < 12; i++) {
        const double *v = p + 3 * i;
        ok = near3(m.p + 3 * i, lim * v[0], lim * v[1], lim * v[2], 1e-14) &&
             near3(m.n + 3 * i, -v[0] / r, -v[1] / r, -v[2] / r, 1e-12);
    }
    check(ok, "icosahedron, level 1 limit: vertices at (1/2 + sqrt(5)/10) v with normal -v/|v| %s",
          err.msg);
    mc_loop_mesh_free(&m);
    bool counts = true;
    for (int L = 0; L <= 3; L++) {
        s = subdivide(p, 12, tri, 20, L, true, &m, &err);
        size_t f = (size_t)20 << (2 * L);
        counts = counts && s == MC_OK && m.n_triangles == f && m.n_vertices == 2 + f / 2;
        mc_loop_mesh_free(&m);
    }
    check(counts, "icosahedron, levels 0..3: 20 x 4^L triangles and 2 + 10 x 4^L vertices %s",
          err.msg);
}

/* ---------------------------------------------------------------- open grids */

/* An n x n grid of vertices (i, j, 0); square (i, j) as (i, j) (i+1, j)
 * (i+1, j+1) and (i, j) (i+1, j+1) (i, j+1), counter-clockwise about +z. */
static size_t grid(int n, double *p, uint32_t *tri)
{
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) {
            double *v = p + 3 * (j * n + i);
            v[0] = i, v[1] = j, v[2] = 0;
        }
    size_t nt = 0;
    for (int j = 0; j + 1 < n; j++)
        for (int i = 0; i + 1 < n; i++) {
            uint32_t a = (uint32_t)(j * n + i), b = a + 1, c = a + (uint32_t)n + 1,
                     d = a + (uint32_t)n;
            uint32_t t6[6] = {a, b, c, a, c, d};
            memcpy(tri + 3 * nt, t6, sizeof t6);
            nt += 2;
        }
    return nt;
}

static void test_open_grid(void)
{
    double p[27];
    uint32_t tri[24];
    size_t nt = grid(3, p, tri);
    p[3 * 4 + 2] = 1; /* the centre raised */
    mc_loop_mesh m;
    mc_error err = {{0}};
    mc_status s = subdivide(p, 9, tri, nt, 1, false, &m, &err);
    bool ok = s == MC_OK && m.n_triangles == 32 && m.n_vertices == 25 &&
              near3(m.p + 3 * 4, 1, 1, 5.0 / 8, 1e-15) && near3(m.p, 1.0 / 8, 1.0 / 8, 0, 1e-15) &&
              near3(m.p + 3, 1, 0, 0, 1e-15) && find_vertex(&m, 1, 0.5, 3.0 / 8) >= 9 &&
              find_vertex(&m, 0.5, 0.5, 3.0 / 8) >= 9 && find_vertex(&m, 0.5, 0, 0) >= 9;
    check(ok,
          "open grid, level 1: centre (1, 1, 5/8), corner (1/8, 1/8, 0), boundary vertex "
          "(1, 0, 0), edge vertices (1, 1/2, 3/8), (1/2, 1/2, 3/8), boundary edge vertex "
          "(1/2, 0, 0) %s",
          err.msg);
    mc_loop_mesh_free(&m);
    s = subdivide(p, 9, tri, nt, 1, true, &m, &err);
    ok = s == MC_OK && near3(m.p + 3 * 4, 1, 1, 0.5, 1e-15) &&
         near3(m.n + 3 * 4, 0, 0, -1, 1e-12) && near3(m.p + 3, 1, 0, 0, 1e-15);
    /* every normal on the side of -z, the boundary's too (pbrt-v4's rules agree) */
    size_t below = 0;
    for (size_t i = 0; ok && i < m.n_vertices; i++)
        below += m.n[3 * i + 2] < 0;
    check(ok && below == m.n_vertices,
          "open grid, level 1 limit: centre (1, 1, 1/2) with normal (0, 0, -1), (1, 0, 0) kept; "
          "%zu of %zu normals toward -z %s",
          below, m.n_vertices, err.msg);
    mc_loop_mesh_free(&m);
    bool counts = true;
    for (int L = 0; L <= 4; L++) {
        s = subdivide(p, 9, tri, nt, L, true, &m, &err);
        counts = counts && s == MC_OK && m.n_triangles == (nt << (2 * L));
        mc_loop_mesh_free(&m);
    }
    check(counts, "open grid, levels 0..4: 8 x 4^L triangles %s", err.msg);
}

/* A jittered 6 x 6 grid on a tilted plane through o with unit axes e1, e2:
 * every limit vertex stays on the plane, every normal is -(e1 x e2). */
static void test_planar(void)
{
    double p[108], q[108];
    uint32_t tri[150];
    size_t nt = grid(6, p, tri);
    const double o[3] = {0.3, -1.2, 2.5};
    const double e1[3] = {2.0 / 3, 2.0 / 3, 1.0 / 3}, e2[3] = {-2.0 / 3, 1.0 / 3, 2.0 / 3};
    const double nrm[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                           e1[0] * e2[1] - e1[1] * e2[0]};
    uint64_t state = 12345;
    for (int i = 0; i < 36; i++) {
        double j[2];
        for (int k = 0; k < 2; k++) {
            state = state * 6364136223846793005ull + 1442695040888963407ull;
            j[k] = 0.4 * ((double)(state >> 11) / 9007199254740992.0 - 0.5);
        }
        double u = p[3 * i] + j[0], v = p[3 * i + 1] + j[1];
        for (int k = 0; k < 3; k++)
            q[3 * i + k] = o[k] + u * e1[k] + v * e2[k];
    }
    mc_loop_mesh m;
    mc_error err = {{0}};
    mc_status s = subdivide(q, 36, tri, nt, 3, true, &m, &err);
    double worst = 0, worst_n = 0;
    for (size_t i = 0; s == MC_OK && i < m.n_vertices; i++) {
        double d = 0, dn = 0;
        for (int k = 0; k < 3; k++) {
            d += nrm[k] * (m.p[3 * i + k] - o[k]);
            dn += (m.n[3 * i + k] + nrm[k]) * (m.n[3 * i + k] + nrm[k]);
        }
        worst = fmax(worst, fabs(d));
        worst_n = fmax(worst_n, sqrt(dn));
    }
    check(s == MC_OK && m.n_triangles == nt * 64 && worst < 1e-12 && worst_n < 1e-12,
          "a planar mesh stays planar (3 levels, %zu vertices: distance to the plane %.2g, "
          "normal error %.2g) %s",
          m.n_vertices, worst, worst_n, err.msg);
    mc_loop_mesh_free(&m);
}

static void test_refused(void)
{
    static const double p[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 1, 1, 1, 2, 0, 0};
    static const struct {
        uint32_t tri[9];
        size_t nt;
        int levels;
        const char *want;
    } cases[] = {
        {{0, 1, 2, 1, 0, 3, 0, 1, 4}, 3, 1, "the edge (0, 1) is in more than two triangles"},
        {{0, 1, 2, 0, 1, 3}, 2, 1, "inconsistent orientation"},
        {{0, 1, 2, 0, 5, 6}, 2, 1, "the triangles at vertex 0 do not form one fan"},
        {{0, 1, 1}, 1, 1, "triangle 1 uses vertex 1 twice"},
        {{0, 1, 2}, 1, 12, "12 levels make more than 4194304 triangles"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        mc_loop_mesh m;
        mc_error err = {{0}};
        mc_status s = subdivide(p, 7, cases[i].tri, cases[i].nt, cases[i].levels, true, &m, &err);
        check(s == MC_EUSAGE && strstr(err.msg, cases[i].want) && !m.p, "refused: %s (%s)",
              cases[i].want, err.msg);
        mc_loop_mesh_free(&m);
    }
}

/* ---------------------------------------------------------------- PLY */

/* The test mesh: 5 vertices with normals and uv (values exact in float), a
 * quad, a triangle and a pentagon (skipped). */
static const float ply_v[5][8] = {
    {0, 0, 0, 0, 0, 1, 0, 0},
    {1, 0, 0, 0, 0, 1, 1, 0},
    {1, 1, 0, 0, 0.5f, 1, 1, 1},
    {0, 1, 0, 0.25f, 0, 1, 0, 1},
    {2, 0.5f, -1.5f, 0, 0, -1, 2, 0.5f},
};
static const int ply_f[3][6] = {{4, 0, 1, 2, 3}, {3, 1, 4, 2}, {5, 0, 1, 4, 2, 3}};
static const char *const ply_props[8] = {"x", "y", "z", "nx", "ny", "nz", "u", "v"};

static size_t ply_ascii(char *buf, size_t cap, const char *const names[8])
{
    size_t n =
        (size_t)snprintf(buf, cap, "ply\nformat ascii 1.0\ncomment test\nelement vertex 5\n");
    for (int k = 0; k < 8; k++)
        n += (size_t)snprintf(buf + n, cap - n, "property float %s\n", names[k]);
    n += (size_t)snprintf(buf + n, cap - n,
                          "element face 3\nproperty list uchar int vertex_indices\nend_header\n");
    for (int i = 0; i < 5; i++)
        for (int k = 0; k < 8; k++)
            n += (size_t)snprintf(buf + n, cap - n, "%g%c", ply_v[i][k], k == 7 ? '\n' : ' ');
    for (int f = 0; f < 3; f++)
        for (int k = 0; k <= ply_f[f][0]; k++)
            n += (size_t)snprintf(buf + n, cap - n, "%d%c", ply_f[f][k],
                                  k == ply_f[f][0] ? '\n' : ' ');
    return n;
}

static void put_bytes(unsigned char *b, size_t *n, const void *v, size_t size, bool big)
{
    for (size_t i = 0; i < size; i++)
        b[*n + i] = ((const unsigned char *)v)[big ? size - 1 - i : i];
    *n += size;
}

/* Binary: little endian with double positions, uchar counts and int
 * indices; big endian with float positions, ushort counts and uint indices
 * named vertex_index (the host is taken to be little endian). */
static size_t ply_binary(unsigned char *b, size_t cap, bool big)
{
    int h = snprintf((char *)b, cap,
                     "ply\r\nformat %s 1.0\r\nelement vertex 5\r\n"
                     "property %s x\r\nproperty %s y\r\nproperty %s z\r\n"
                     "property float nx\r\nproperty float ny\r\nproperty float nz\r\n"
                     "property float u\r\nproperty float v\r\n"
                     "element face 3\r\nproperty list %s %s\r\nend_header\r\n",
                     big ? "binary_big_endian" : "binary_little_endian", big ? "float" : "double",
                     big ? "float" : "double", big ? "float" : "double",
                     big ? "ushort uint" : "uchar int", big ? "vertex_index" : "vertex_indices");
    size_t n = (size_t)h;
    for (int i = 0; i < 5; i++)
        for (int k = 0; k < 8; k++) {
            if (k < 3 && !big) {
                double d = ply_v[i][k];
                put_bytes(b, &n, &d, 8, big);
            } else {
                put_bytes(b, &n, &ply_v[i][k], 4, big);
            }
        }
    for (int f = 0; f < 3; f++) {
        if (big) {
            uint16_t c = (uint16_t)ply_f[f][0];
            put_bytes(b, &n, &c, 2, big);
        } else {
            uint8_t c = (uint8_t)ply_f[f][0];
            put_bytes(b, &n, &c, 1, big);
        }
        for (int k = 1; k <= ply_f[f][0]; k++) {
            uint32_t x = (uint32_t)ply_f[f][k];
            put_bytes(b, &n, &x, 4, big);
        }
    }
    return n;
}

static size_t gzip_bytes(const void *in, size_t n, unsigned char *out, size_t cap)
{
    z_stream z;
    memset(&z, 0, sizeof z);
    if (deflateInit2(&z, 9, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK)
        return 0;
    z.next_in = (unsigned char *)in;
    z.avail_in = (uInt)n;
    z.next_out = out;
    z.avail_out = (uInt)cap;
    int rc = deflate(&z, Z_FINISH);
    size_t size = rc == Z_STREAM_END ? z.total_out : 0;
    deflateEnd(&z);
    return size;
}

static bool same_mesh(const mc_ply_mesh *a, const mc_ply_mesh *b)
{
    return a->n_vertices == b->n_vertices && a->n_triangles == b->n_triangles && a->n && b->n &&
           a->uv && b->uv && !memcmp(a->p, b->p, 3 * a->n_vertices * sizeof *a->p) &&
           !memcmp(a->n, b->n, 3 * a->n_vertices * sizeof *a->n) &&
           !memcmp(a->uv, b->uv, 2 * a->n_vertices * sizeof *a->uv) &&
           !memcmp(a->indices, b->indices, 3 * a->n_triangles * sizeof *a->indices) &&
           a->n_quads == b->n_quads && a->n_skipped == b->n_skipped;
}

static void test_ply_variants(void)
{
    static char text[4096];
    static unsigned char le[4096], be[4096], gz[4096];
    size_t nt = ply_ascii(text, sizeof text, ply_props);
    size_t nle = ply_binary(le, sizeof le, false), nbe = ply_binary(be, sizeof be, true);
    size_t ngz = gzip_bytes(text, nt, gz, sizeof gz);
    mc_ply_mesh m[4];
    mc_error err = {{0}};
    const void *data[4] = {text, le, be, gz};
    size_t size[4] = {nt, nle, nbe, ngz};
    const char *names[4] = {"ascii.ply", "le.ply", "be.ply", "ascii.ply.gz"};
    bool loaded = true;
    for (int i = 0; i < 4; i++) {
        mc_status s = mc_ply_read_memory(names[i], data[i], size[i], &m[i], &err);
        loaded = loaded && s == MC_OK;
        if (s)
            printf("  %s: %s\n", names[i], err.msg);
    }
    /* triangles first, then each quad (f0 f1 f2 f3) as (f0 f1 f2) (f0 f2 f3) */
    static const uint32_t want[9] = {1, 4, 2, 0, 1, 2, 0, 2, 3};
    bool ok = loaded && m[0].n_vertices == 5 && m[0].n_triangles == 3 && m[0].n_quads == 1 &&
              m[0].n_skipped == 1 && !memcmp(m[0].indices, want, sizeof want) &&
              m[0].p[3 * 4 + 2] == -1.5 && m[0].n[3 * 2 + 1] == 0.5 && m[0].uv[2 * 4 + 1] == 0.5;
    check(ok, "PLY ascii: 5 vertices with normals and uv, the triangle, then the quad as two "
              "triangles, the pentagon skipped");
    check(loaded && same_mesh(&m[0], &m[1]) && same_mesh(&m[0], &m[2]) && same_mesh(&m[0], &m[3]),
          "PLY ascii, binary_little_endian (double x y z, uchar/int), binary_big_endian "
          "(ushort/uint vertex_index) and gzip: bit-identical meshes");
    for (int i = 0; i < 4; i++)
        mc_ply_mesh_free(&m[i]);

    /* the names of texture coordinates pbrt-v4 accepts, in its order */
    static const char *const st[8] = {"x", "y", "z", "nx", "ny", "nz", "s", "t"};
    static const char *const tuv[8] = {"x", "y", "z", "nx", "ny", "nz", "texture_u", "texture_v"};
    static const char *const tst[8] = {"x", "y", "z", "nx", "ny", "nz", "texture_s", "texture_t"};
    static const char *const only_u[8] = {"x", "y", "z", "nx", "ny", "q", "u", "w"};
    const char *const *sets[4] = {st, tuv, tst, only_u};
    bool uv_ok = true;
    for (int i = 0; i < 4; i++) {
        mc_ply_mesh q;
        size_t n = ply_ascii(text, sizeof text, sets[i]);
        mc_status s = mc_ply_read_memory("uv.ply", text, n, &q, &err);
        uv_ok = uv_ok && s == MC_OK && (i < 3 ? q.uv && q.uv[2 * 4] == 2 && q.n : !q.uv && !q.n);
        mc_ply_mesh_free(&q);
    }
    check(uv_ok,
          "PLY uv as s t, texture_u texture_v, texture_s texture_t; none from u alone, no "
          "normals without nz %s",
          err.msg);
}

static void test_ply_malformed(void)
{
    static const struct {
        const char *text;
        size_t size; /* 0: strlen */
        const char *want;
    } cases[] = {
        {"plx\n", 0, "m.ply:1: not a PLY file"},
        {"ply\nformat ascii 2.0\n", 0, "m.ply:2: the format line"},
        {"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n", 0,
         "m.ply:5: the file ends in its header"},
        {"ply\nformat ascii 1.0\nelement vertex 1000000000\nproperty float x\nproperty float y\n"
         "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
         "0 0 0\n",
         0, "m.ply:3: element 'vertex' has 1000000000 rows"},
        {"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
         "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
         "0 0 0\n1 0 0\n0 x1 0\n3 0 1 2\n",
         0, "m.ply:12: 'x1' is not a number (element 'vertex', row 3 of 3)"},
        {"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
         "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
         "0 0 0\n1 0 0\n0 1 nan\n3 0 1 2\n",
         0, "m.ply:12: vertex property 'z' is not finite"},
        {"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
         "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
         "0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n",
         0, "m.ply:13: vertex index 3 is outside [0, 3)"},
        {"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
         "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
         "0 0 0\n1 0 0\n0 1 0\n256 0 1 2\n",
         0, "m.ply:13: 256 is out of the range of its type"},
        {"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
         "element face 1\nproperty list uchar int vertex_indices\nend_header\n",
         0, "m.ply:3: element 'vertex' has no property 'z'"},
        {"ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\n"
         "property float y\nproperty float z\nelement face 1\n"
         "property list uchar int vertex_indices\nend_header\n"
         "\0\0\0\0\0\0\0\0\0\0\0\0\3\0\0",
         184, "m.ply: byte 182: the file ends inside a value (element 'face', row 1 of 1)"},
        {"ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\n"
         "property float y\nproperty float z\nelement face 1\n"
         "property list uchar int vertex_indices\nend_header\n\0\0\0\0\0\0\0\0\0\0",
         179, "m.ply:3: element 'vertex' has 1 rows, more than the 10 bytes"},
        {"ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\n"
         "property float y\nproperty float z\nelement face 1\n"
         "property list uchar int vertex_indices\nend_header\n"
         "\0\0\0\0\0\0\0\0\0\0\0\0\3\0\0\0\0\0\0\0\0\7\0\0\0",
         194, "m.ply: byte 190: vertex index 7 is outside [0, 1)"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        mc_ply_mesh m;
        mc_error err = {{0}};
        size_t n = cases[i].size ? cases[i].size : strlen(cases[i].text);
        mc_status s = mc_ply_read_memory("m.ply", cases[i].text, n, &m, &err);
        check(s == MC_EUSAGE && !strncmp(err.msg, cases[i].want, strlen(cases[i].want)) && !m.p,
              "malformed PLY %zu: '%s' (%s)", i + 1, cases[i].want, err.msg);
        mc_ply_mesh_free(&m);
    }
    /* a gzip stream cut short */
    static char text[4096];
    static unsigned char gz[4096];
    size_t n = ply_ascii(text, sizeof text, ply_props), ngz = gzip_bytes(text, n, gz, sizeof gz);
    mc_ply_mesh m;
    mc_error err = {{0}};
    mc_status s = mc_ply_read_memory("m.ply.gz", gz, ngz / 2, &m, &err);
    check(s == MC_EUSAGE && strstr(err.msg, "m.ply.gz: byte ") && strstr(err.msg, "gzip"),
          "a truncated gzip file: %s", err.msg);
    mc_ply_mesh_free(&m);
}

/* ---------------------------------------------------------------- through the parser */

static void test_scenes(void)
{
    char dir[] = "/tmp/mcvar-geometry-XXXXXX";
    if (!mkdtemp(dir)) {
        check(false, "cannot make a temporary folder");
        return;
    }
    static char text[4096];
    char path[256];
    size_t n = ply_ascii(text, sizeof text, ply_props);
    snprintf(path, sizeof path, "%s/mesh.ply", dir);
    FILE *f = fopen(path, "wb");
    fwrite(text, 1, n, f);
    fclose(f);
    mc_scene sc;
    mc_error err = {{0}};
    check_warnings w = {0};
    mc_status s = mc_scene_load_string(
        "t.pbrt",
        "WorldBegin\nTranslate 0 0 1\nShape \"plymesh\" \"string filename\" \"mesh.ply\"\n"
        "Shape \"loopsubdiv\" \"integer levels\" 2 \"point3 P\" [ 1 1 1 1 -1 -1 -1 1 -1 -1 -1 1 ]\n"
        "  \"integer indices\" [ 0 1 2 0 3 1 0 2 3 1 3 2 ]\n",
        dir, &sc, check_collect_warning, &w, &err);
    bool ok =
        s == MC_OK && sc.n_shapes == 2 && !strcmp(sc.shapes[0].source, "plymesh") &&
        sc.shapes[0].n_triangles == 3 && sc.shapes[0].n0 && sc.shapes[0].uv &&
        sc.shapes[0].p0[3 * 4 + 2] == -0.5 && sc.shapes[1].n_triangles == 64 && sc.shapes[1].n0 &&
        !strstr(w.text, "control mesh") &&
        strstr(w.text, "t.pbrt:3:7: warning: Shape \"plymesh\": faces with other than 3 or 4");
    check(ok,
          "Shape \"plymesh\" (translated, normals and uv kept, the pentagon skipped with a "
          "warning) and \"loopsubdiv\" (2 levels: 64 triangles with normals) %s",
          err.msg);
    mc_scene_free(&sc);
    /* a missing PLY file is an error at its name; a malformed one at its own line */
    s = mc_scene_load_string("t.pbrt",
                             "WorldBegin\nShape \"plymesh\" \"string filename\" \"no.ply\"\n", dir,
                             &sc, check_collect_warning, &w, &err);
    check(s == MC_EUSAGE && !strncmp(err.msg, "t.pbrt:2:35: cannot open", 24),
          "a missing PLY file: %s", err.msg);
    mc_scene_free(&sc);
    f = fopen(path, "wb");
    fputs("ply\nformat ascii 1.0\nelement vertex x\n", f);
    fclose(f);
    s = mc_scene_load_string("t.pbrt",
                             "WorldBegin\nShape \"plymesh\" \"string filename\" \"mesh.ply\"\n",
                             dir, &sc, check_collect_warning, &w, &err);
    char want[512];
    snprintf(want, sizeof want,
             "%s:3: element 'vertex': 'x' is not a count (read by Shape "
             "\"plymesh\" at t.pbrt:2:7)",
             path);
    check(s == MC_EUSAGE && !strcmp(err.msg, want), "a malformed PLY file: %s", err.msg);
    mc_scene_free(&sc);
    s = mc_scene_load_string(
        "t.pbrt",
        "WorldBegin\nShape \"loopsubdiv\" \"point3 P\" [ 0 0 0 1 0 0 0 1 0 0 0 1 ]\n"
        "  \"integer indices\" [ 0 1 2 0 1 3 ]\n",
        NULL, &sc, check_collect_warning, &w, &err);
    check(s == MC_EUSAGE && strstr(err.msg, "t.pbrt:2:1: Shape \"loopsubdiv\": triangles 1 and 2"),
          "an inconsistently oriented loopsubdiv mesh: %s", err.msg);
    mc_scene_free(&sc);
    unlink(path);
    rmdir(dir);
}

/* ---------------------------------------------------------------- killeroos */

/* The folder of the killeroo scenes beside the project, or NULL. */
static const char *killeroo_dir(const char *root, char *buf, size_t size)
{
    const char *const rel[] = {"../shared/scenes/killeroos", "../../shared/scenes/killeroos"};
    for (int i = 0; i < 2; i++) {
        snprintf(buf, size, "%s/%s/killeroo-simple.pbrt", root, rel[i]);
        if (access(buf, R_OK) == 0) {
            snprintf(buf, size, "%s/%s", root, rel[i]);
            return buf;
        }
    }
    return NULL;
}

static char *read_text(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *t = malloc((size_t)n + 16); /* room to lengthen a word */
    if (t && fread(t, 1, (size_t)n, f) != (size_t)n) {
        free(t);
        t = NULL;
    }
    if (t)
        t[n] = 0;
    fclose(f);
    return t;
}

static int test_killeroos(const char *root)
{
    char dir[4096], path[4200];
    if (!killeroo_dir(root, dir, sizeof dir)) {
        printf("skip: no killeroo scenes beside %s (../shared/scenes/killeroos)\n", root);
        return 77;
    }
    /* the control mesh as a trianglemesh: the loopsubdiv shape without levels */
    snprintf(path, sizeof path, "%s/geometry/killeroo.pbrt", dir);
    char *geo = read_text(path), *at;
    if (!geo || !(at = strstr(geo, "\"loopsubdiv\"")) || !strstr(geo, "\"integer levels\" [1 ]")) {
        check(false, "%s: not the expected loopsubdiv control mesh", path);
        free(geo);
        return check_summary();
    }
    memmove(at + 14, at + 12, strlen(at + 12) + 1);
    memcpy(at, "\"trianglemesh\"", 14);
    char *lv = strstr(geo, "\"integer levels\" [1 ]");
    memset(lv, ' ', strlen("\"integer levels\" [1 ]"));
    size_t len = strlen(geo);
    char *scene = malloc(len + 16);
    snprintf(scene, len + 16, "WorldBegin\n%s", geo);
    free(geo);
    mc_scene tm, ply;
    mc_error err = {{0}};
    mc_status s1 = mc_scene_load_string("control.pbrt", scene, dir, &tm, NULL, NULL, &err);
    free(scene);
    mc_status s2 = mc_scene_load_string(
        "ply.pbrt", "WorldBegin\nShape \"plymesh\" \"string filename\" \"geometry/killeroo.ply\"\n",
        dir, &ply, NULL, NULL, &err);
    bool ok = s1 == MC_OK && s2 == MC_OK && tm.n_shapes == 1 && ply.n_shapes == 1;
    const mc_shape *a = ok ? &tm.shapes[0] : NULL, *b = ok ? &ply.shapes[0] : NULL;
    double worst = 0;
    ok = ok && a->n_vertices == b->n_vertices && a->n_triangles == b->n_triangles &&
         !memcmp(a->indices, b->indices, 3 * a->n_triangles * sizeof *a->indices);
    size_t float_differ = 0;
    for (size_t i = 0; ok && i < 3 * a->n_vertices; i++) {
        worst = fmax(worst, fabs(a->p0[i] - b->p0[i]) / fmax(1, fabs(a->p0[i])));
        float_differ += (float)a->p0[i] != (float)b->p0[i];
    }
    check(ok && worst <= 1e-6 && float_differ == 0,
          "killeroo.ply has the control mesh's %zu triangles: the same indices, positions equal "
          "once rounded to float (the PLY's type; %zu differ, %.2g relative as doubles) %s",
          a ? a->n_triangles : 0, float_differ, worst, err.msg);
    size_t control = ok ? a->n_triangles : 0;
    mc_scene_free(&tm);
    mc_scene_free(&ply);

    const char *const names[] = {"killeroo-simple.pbrt", "killeroo-moving.pbrt",
                                 "killeroo-ply.pbrt"};
    for (int i = 0; i < 3; i++) {
        snprintf(path, sizeof path, "%s/%s", dir, names[i]);
        mc_scene sc;
        check_warnings w = {0};
        mc_status s = mc_scene_load_file(path, &sc, check_collect_warning, &w, &err);
        size_t subdivided = 0, plys = 0;
        for (size_t k = 0; s == MC_OK && k < sc.n_shapes; k++) {
            const mc_shape *sh = &sc.shapes[k];
            subdivided +=
                !strcmp(sh->source, "loopsubdiv") && sh->n_triangles == 4 * control && sh->n0;
            plys += !strcmp(sh->source, "plymesh") && sh->n_triangles == control;
        }
        check(s == MC_OK && (i < 2 ? subdivided : plys) == 2 && !strstr(w.text, "control mesh"),
              "%s: two killeroos of %zu triangles (%s), no control-mesh warning %s", names[i],
              i < 2 ? 4 * control : control, i < 2 ? "subdivided once, with normals" : "plymesh",
              err.msg);
        mc_scene_free(&sc);
    }
    return check_summary();
}

int main(int argc, char **argv)
{
    if (argc > 2 && !strcmp(argv[1], "--killeroo"))
        return test_killeroos(argv[2]);
    test_tetrahedron();
    test_icosahedron();
    test_open_grid();
    test_planar();
    test_refused();
    test_ply_variants();
    test_ply_malformed();
    test_scenes();
    return check_summary();
}
