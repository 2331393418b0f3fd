/* loop_subdiv.c: Loop subdivision surfaces (Loop 1987, "Smooth Subdivision
 * Surfaces Based on Triangles"), with the rules, limit positions and limit
 * normals of pbrt-v4's loopsubdiv (Pharr, Jakob and Humphreys, "Physically
 * Based Rendering", 3rd ed. 2016, section 3.8); the formulas are in
 * loop_subdiv.h.
 *
 * The mesh is held as arrays: triangle t has corners 3 t + k (k = 0, 1, 2),
 * corner c is also the half-edge from its vertex to the next one, and opp[c]
 * is the half-edge that runs the other way in the neighbouring triangle. Each
 * level rebuilds this from the triangles (an edge hash), so a level costs
 * O(triangles). A vertex's one-ring is walked as pbrt-v4 walks it, from one
 * triangle to the next across the edge v -> next; the walk also proves that
 * the vertex's triangles form one fan. */
#include "integrands/pixel/loop_subdiv.h"

#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

#include "core/vec.h"

#define NONE UINT32_MAX
#define NEXT(k) (((k) + 1) % 3)
#define PREV(k) (((k) + 2) % 3)

/* The connectivity of one level. */
typedef struct topo {
    size_t nv, nf, ne;
    uint32_t *opp;     /* 3 nf: the half-edge across each one, or NONE on a boundary */
    uint32_t *edge_of; /* 3 nf: the edge of each half-edge */
    uint32_t *edge_h;  /* ne: the first half-edge of each edge, in order of appearance */
    uint32_t *corner;  /* nv: a corner at each vertex */
    uint32_t *fan;     /* nv: how many corners each vertex has */
    uint32_t max_fan;
} topo;

static void topo_free(topo *t)
{
    free(t->opp);
    free(t->edge_of);
    free(t->edge_h);
    free(t->corner);
    free(t->fan);
    memset(t, 0, sizeof *t);
}

static uint64_t edge_key(uint32_t a, uint32_t b)
{
    return a < b ? (uint64_t)a << 32 | b : (uint64_t)b << 32 | a;
}

static size_t hash_key(uint64_t k)
{
    k ^= k >> 33;
    k *= 0xff51afd7ed558ccdull;
    k ^= k >> 33;
    return (size_t)k;
}

/* Vertex v's name in messages: its index in the caller's mesh. */
static uint32_t shown(const uint32_t *names, uint32_t v) { return names ? names[v] : v; }

/* Pair the half-edges of F (nf triangles over nv vertices). Errors name the
 * vertices through names (NULL: as they are). */
static mc_status build_topo(const uint32_t *F, size_t nf, size_t nv, const uint32_t *names, topo *t,
                            mc_error *err)
{
    memset(t, 0, sizeof *t);
    t->nv = nv;
    t->nf = nf;
    size_t nh = 3 * nf, cap = 16;
    while (cap < 2 * nh)
        cap *= 2;
    t->opp = malloc(nh * sizeof *t->opp);
    t->edge_of = malloc(nh * sizeof *t->edge_of);
    t->edge_h = malloc(nh * sizeof *t->edge_h);
    t->corner = malloc(nv * sizeof *t->corner);
    t->fan = calloc(nv, sizeof *t->fan);
    uint32_t *slot = malloc(cap * sizeof *slot);
    uint64_t *key = malloc(nh * sizeof *key);
    mc_status s = MC_OK;
    if (!t->opp || !t->edge_of || !t->edge_h || !t->corner || !t->fan || !slot || !key) {
        s = mc_error_set(err, MC_EIO, "out of memory");
        goto done;
    }
    memset(slot, 0xff, cap * sizeof *slot);
    memset(t->corner, 0xff, nv * sizeof *t->corner);
    for (size_t h = 0; h < nh; h++) {
        uint32_t a = F[h], b = F[3 * (h / 3) + NEXT(h % 3)];
        if (a == b) {
            s = mc_error_set(err, MC_EUSAGE, "triangle %zu uses vertex %u twice", h / 3 + 1,
                             shown(names, a));
            goto done;
        }
        if (t->corner[a] == NONE)
            t->corner[a] = (uint32_t)h;
        t->fan[a]++;
        uint64_t k = edge_key(a, b);
        size_t i = hash_key(k) & (cap - 1);
        while (slot[i] != NONE && key[slot[i]] != k)
            i = (i + 1) & (cap - 1);
        if (slot[i] == NONE) {
            uint32_t e = (uint32_t)t->ne++;
            slot[i] = e;
            key[e] = k;
            t->edge_h[e] = (uint32_t)h;
            t->edge_of[h] = e;
            t->opp[h] = NONE;
            continue;
        }
        uint32_t e = slot[i], h0 = t->edge_h[e];
        if (t->opp[h0] != NONE) {
            s = mc_error_set(err, MC_EUSAGE,
                             "the edge (%u, %u) is in more than two triangles (the mesh is not "
                             "a manifold)",
                             shown(names, a), shown(names, b));
            goto done;
        }
        if (F[h0] == a) {
            s = mc_error_set(err, MC_EUSAGE,
                             "triangles %zu and %zu both run along the edge from vertex %u to "
                             "%u (inconsistent orientation)",
                             (size_t)h0 / 3 + 1, h / 3 + 1, shown(names, a), shown(names, b));
            goto done;
        }
        t->opp[h0] = (uint32_t)h;
        t->opp[h] = h0;
        t->edge_of[h] = e;
    }
    for (size_t v = 0; v < nv; v++)
        if (t->fan[v] > t->max_fan)
            t->max_fan = t->fan[v];
done:
    free(slot);
    free(key);
    if (s)
        topo_free(t);
    return s;
}

/* The corner of the same vertex in the triangle across the edge v -> next
 * (pbrt-v4's nextFace), or NONE. */
static uint32_t next_corner(const topo *t, uint32_t c)
{
    uint32_t o = t->opp[c];
    return o == NONE ? NONE : 3 * (o / 3) + NEXT(o % 3);
}

/* ... and across the edge prev -> v (prevFace). */
static uint32_t prev_corner(const topo *t, uint32_t c) { return t->opp[3 * (c / 3) + PREV(c % 3)]; }

/* The one-ring of vertex v in pbrt-v4's order (ring gets fan + 1 entries at
 * most); its length, 0 when v's triangles are not one fan. */
static uint32_t one_ring(const topo *t, const uint32_t *F, uint32_t v, uint32_t *ring,
                         bool *boundary)
{
    uint32_t start = t->corner[v], fan = t->fan[v], c = start, n = 0;
    /* from the start, forward: back to the start (interior) or off the edge */
    for (uint32_t steps = 0;; steps++) {
        uint32_t c2 = next_corner(t, c);
        if (c2 == start || c2 == NONE) {
            *boundary = c2 == NONE;
            break;
        }
        if (steps >= fan)
            return 0;
        c = c2;
    }
    if (!*boundary) {
        c = start;
        do {
            if (n >= fan)
                return 0;
            ring[n++] = F[3 * (c / 3) + NEXT(c % 3)];
            c = next_corner(t, c);
        } while (c != start);
        return n == fan ? n : 0;
    }
    ring[n++] = F[3 * (c / 3) + NEXT(c % 3)];
    uint32_t faces = 0;
    do {
        if (faces >= fan)
            return 0;
        faces++;
        ring[n++] = F[3 * (c / 3) + PREV(c % 3)];
        c = prev_corner(t, c);
    } while (c != NONE);
    return faces == fan ? n : 0;
}

static mc_vec3 point(const double *P, uint32_t i)
{
    return mc_vec3_make(P[3 * i], P[3 * i + 1], P[3 * i + 2]);
}

static void put(double *P, size_t i, mc_vec3 v)
{
    P[3 * i] = v.x, P[3 * i + 1] = v.y, P[3 * i + 2] = v.z;
}

static double loop_beta(uint32_t n) { return n == 3 ? 3.0 / 16.0 : 3.0 / (8.0 * n); }

/* (1 - n w) v + w sum(ring), or for a boundary vertex (1 - 2 w) v + w (r_0 + r_{n-1}). */
static mc_vec3 weigh_ring(const double *P, uint32_t v, const uint32_t *ring, uint32_t n,
                          bool boundary, double w)
{
    if (boundary)
        return mc_vec3_add(mc_vec3_scale(point(P, v), 1 - 2 * w),
                           mc_vec3_scale(mc_vec3_add(point(P, ring[0]), point(P, ring[n - 1])), w));
    mc_vec3 sum = mc_vec3_make(0, 0, 0);
    for (uint32_t j = 0; j < n; j++)
        sum = mc_vec3_add(sum, point(P, ring[j]));
    return mc_vec3_add(mc_vec3_scale(point(P, v), 1 - n * w), mc_vec3_scale(sum, w));
}

static mc_status not_a_fan(mc_error *err, const uint32_t *names, uint32_t v)
{
    return mc_error_set(err, MC_EUSAGE,
                        "the triangles at vertex %u do not form one fan (the mesh is not a "
                        "manifold there)",
                        shown(names, v));
}

/* One level: P (nv) and F (nf) to *P2 (nv + ne) and *F2 (4 nf). */
static mc_status refine(const double *P, const uint32_t *F, const topo *t, uint32_t *ring,
                        double **P2, uint32_t **F2, mc_error *err)
{
    size_t nv2 = t->nv + t->ne;
    *P2 = malloc(3 * nv2 * sizeof **P2);
    *F2 = malloc(12 * t->nf * sizeof **F2);
    if (!*P2 || !*F2)
        return mc_error_set(err, MC_EIO, "out of memory");
    /* even vertices */
    for (uint32_t v = 0; v < t->nv; v++) {
        bool boundary;
        uint32_t n = one_ring(t, F, v, ring, &boundary);
        if (!n)
            return not_a_fan(err, NULL, v);
        put(*P2, v, weigh_ring(P, v, ring, n, boundary, boundary ? 1.0 / 8.0 : loop_beta(n)));
    }
    /* odd vertices, one per edge */
    for (size_t e = 0; e < t->ne; e++) {
        uint32_t h = t->edge_h[e], o = t->opp[h];
        uint32_t a = F[h], b = F[3 * (h / 3) + NEXT(h % 3)];
        mc_vec3 m =
            mc_vec3_scale(mc_vec3_add(point(P, a), point(P, b)), o == NONE ? 0.5 : 3.0 / 8.0);
        if (o != NONE) {
            uint32_t c = F[3 * (h / 3) + PREV(h % 3)], d = F[3 * (o / 3) + PREV(o % 3)];
            m = mc_vec3_add(m, mc_vec3_scale(mc_vec3_add(point(P, c), point(P, d)), 1.0 / 8.0));
        }
        put(*P2, t->nv + e, m);
    }
    /* four children per triangle */
    for (size_t f = 0; f < t->nf; f++) {
        const uint32_t *v = F + 3 * f;
        uint32_t m[3];
        for (int k = 0; k < 3; k++)
            m[k] = (uint32_t)(t->nv + t->edge_of[3 * f + k]);
        uint32_t c[12] = {v[0], m[0], m[2], m[0], v[1], m[1], m[2], m[1], v[2], m[0], m[1], m[2]};
        memcpy(*F2 + 12 * f, c, sizeof c);
    }
    return MC_OK;
}

/* pbrt-v4's tangents of the limit surface at a vertex from the limit
 * positions L of its ring; their cross product is the normal. */
static mc_vec3 limit_normal(const double *L, uint32_t v, const uint32_t *ring, uint32_t n,
                            bool boundary)
{
    mc_vec3 S = mc_vec3_make(0, 0, 0), T = mc_vec3_make(0, 0, 0), p = point(L, v);
    if (!boundary) {
        for (uint32_t j = 0; j < n; j++) {
            double a = 2 * M_PI * j / n;
            S = mc_vec3_add(S, mc_vec3_scale(point(L, ring[j]), cos(a)));
            T = mc_vec3_add(T, mc_vec3_scale(point(L, ring[j]), sin(a)));
        }
        return mc_vec3_cross(S, T);
    }
    mc_vec3 r0 = point(L, ring[0]), rl = point(L, ring[n - 1]);
    S = mc_vec3_sub(rl, r0);
    if (n == 2) {
        T = mc_vec3_sub(mc_vec3_add(r0, rl), mc_vec3_scale(p, 2));
    } else if (n == 3) {
        T = mc_vec3_sub(point(L, ring[1]), p);
    } else if (n == 4) {
        mc_vec3 r1 = point(L, ring[1]), r2 = point(L, ring[2]);
        T = mc_vec3_sub(mc_vec3_scale(mc_vec3_add(r1, r2), 2),
                        mc_vec3_add(mc_vec3_add(r0, rl), mc_vec3_scale(p, 2)));
    } else {
        double theta = M_PI / (n - 1);
        T = mc_vec3_scale(mc_vec3_add(r0, rl), sin(theta));
        for (uint32_t k = 1; k + 1 < n; k++)
            T = mc_vec3_add(
                T, mc_vec3_scale(point(L, ring[k]), (2 * cos(theta) - 2) * sin(k * theta)));
        T = mc_vec3_neg(T);
    }
    return mc_vec3_cross(S, T);
}

/* Where S x T vanishes (a degenerate ring): the sum of the normals of the
 * vertex's triangles, with the sign of pbrt-v4's rule. The interior ring runs
 * clockwise about the triangles' counter-clockwise normals, the boundary ring
 * counter-clockwise (it is walked back from the boundary edge), and S x T is
 * minus the counter-clockwise normal in both. */
static mc_vec3 fan_normal(const double *L, uint32_t v, const uint32_t *ring, uint32_t n,
                          bool boundary)
{
    mc_vec3 sum = mc_vec3_make(0, 0, 0), p = point(L, v);
    for (uint32_t j = 0; j + (boundary ? 1 : 0) < n; j++)
        sum = mc_vec3_add(sum, mc_vec3_cross(mc_vec3_sub(point(L, ring[j]), p),
                                             mc_vec3_sub(point(L, ring[(j + 1) % n]), p)));
    return boundary ? mc_vec3_neg(sum) : sum;
}

/* Replace *P by the limit positions of the mesh (F, t) and give it the limit
 * normals *N. */
static mc_status push_to_limit(const topo *t, const uint32_t *F, uint32_t *ring, double **P,
                               double **N, mc_error *err)
{
    double *L = malloc(3 * t->nv * sizeof *L), *n3 = malloc(3 * t->nv * sizeof *n3);
    if (!L || !n3) {
        free(L);
        free(n3);
        return mc_error_set(err, MC_EIO, "out of memory");
    }
    for (uint32_t v = 0; v < t->nv; v++) {
        bool boundary;
        uint32_t n = one_ring(t, F, v, ring, &boundary);
        double gamma = 1.0 / (n + 3.0 / (8.0 * loop_beta(n)));
        put(L, v, weigh_ring(*P, v, ring, n, boundary, boundary ? 1.0 / 5.0 : gamma));
    }
    /* the normals from the limit positions, as pbrt-v4 */
    for (uint32_t v = 0; v < t->nv; v++) {
        bool boundary;
        uint32_t n = one_ring(t, F, v, ring, &boundary);
        mc_vec3 d = limit_normal(L, v, ring, n, boundary);
        double len = mc_vec3_length(d);
        if (!(len > 0) || !isfinite(len)) {
            d = fan_normal(L, v, ring, n, boundary);
            len = mc_vec3_length(d);
        }
        put(n3, v, len > 0 && isfinite(len) ? mc_vec3_scale(d, 1 / len) : mc_vec3_make(0, 0, 0));
    }
    free(*P);
    *P = L;
    *N = n3;
    return MC_OK;
}

void mc_loop_mesh_free(mc_loop_mesh *m)
{
    if (!m)
        return;
    free(m->p);
    free(m->n);
    free(m->indices);
    memset(m, 0, sizeof *m);
}

mc_status mc_loop_subdivide(const double *p, size_t nv, const uint32_t *tri, size_t nt, int levels,
                            bool limit, mc_loop_mesh *out, mc_error *err)
{
    memset(out, 0, sizeof *out);
    if (nt == 0)
        return mc_error_set(err, MC_EUSAGE, "no triangles to subdivide");
    size_t total = nt;
    for (int l = 0; l < levels; l++) {
        if (total > MC_LOOP_MAX_TRIANGLES / 4)
            return mc_error_set(err, MC_EUSAGE, "%d levels make more than %zu triangles from %zu",
                                levels, MC_LOOP_MAX_TRIANGLES, nt);
        total *= 4;
    }
    if (nt > MC_LOOP_MAX_TRIANGLES || nv > NONE)
        return mc_error_set(err, MC_EUSAGE, "the mesh is too large (%zu triangles)", nt);
    /* drop the vertices no triangle uses, remembering the names of the rest */
    uint32_t *remap = malloc((nv ? nv : 1) * sizeof *remap);
    uint32_t *names = malloc((nv ? nv : 1) * sizeof *names);
    uint32_t *F = malloc(3 * nt * sizeof *F);
    double *P = NULL;
    uint32_t *ring = NULL;
    topo t = {0};
    mc_status s = MC_OK;
    if (!remap || !names || !F) {
        s = mc_error_set(err, MC_EIO, "out of memory");
        goto done;
    }
    memset(remap, 0xff, nv * sizeof *remap);
    for (size_t i = 0; i < 3 * nt; i++) {
        if (tri[i] >= nv) {
            s = mc_error_set(err, MC_EUSAGE, "index %u is past the %zu vertices", tri[i], nv);
            goto done;
        }
        remap[tri[i]] = 0;
    }
    /* the used vertices keep their order */
    size_t used = 0;
    for (size_t v = 0; v < nv; v++)
        if (remap[v] != NONE) {
            names[used] = (uint32_t)v;
            remap[v] = (uint32_t)used++;
        }
    for (size_t i = 0; i < 3 * nt; i++)
        F[i] = remap[tri[i]];
    if (!(P = malloc(3 * used * sizeof *P))) {
        s = mc_error_set(err, MC_EIO, "out of memory");
        goto done;
    }
    for (size_t i = 0; i < used; i++)
        put(P, i, point(p, names[i]));
    size_t n_vertices = used, n_faces = nt;
    for (int level = 0;; level++) {
        if ((s = build_topo(F, n_faces, n_vertices, level ? NULL : names, &t, err)))
            goto done;
        free(ring);
        if (!(ring = malloc(((size_t)t.max_fan + 1) * sizeof *ring))) {
            s = mc_error_set(err, MC_EIO, "out of memory");
            goto done;
        }
        if (level == 0)
            for (uint32_t v = 0; v < n_vertices; v++) {
                bool boundary;
                if (!one_ring(&t, F, v, ring, &boundary)) {
                    s = not_a_fan(err, names, v);
                    goto done;
                }
            }
        if (level == levels)
            break;
        double *P2;
        uint32_t *F2;
        s = refine(P, F, &t, ring, &P2, &F2, err);
        free(P);
        free(F);
        P = P2;
        F = F2;
        if (s)
            goto done;
        n_vertices += t.ne;
        n_faces *= 4;
        topo_free(&t);
    }
    if (limit && (s = push_to_limit(&t, F, ring, &P, &out->n, err)))
        goto done;
    out->p = P;
    out->indices = F;
    out->n_vertices = n_vertices;
    out->n_triangles = n_faces;
    P = NULL;
    F = NULL;
done:
    topo_free(&t);
    free(ring);
    free(remap);
    free(names);
    free(F);
    free(P);
    return s;
}
