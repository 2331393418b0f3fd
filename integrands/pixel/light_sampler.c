/* light_sampler.c: the uniform, power and bvh light samplers (light_sampler.h;
 * Conty Estevez and Kulla, "Importance Sampling of Many Lights with Adaptive
 * Tree Splitting", 2018; Pharr, Jakob and Humphreys, "Physically Based
 * Rendering", 4th ed., 2023, sec. 12.6). */
#include "integrands/pixel/light_sampler.h"

#include <float.h>
#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

static const double pi = 3.14159265358979323846;

const char *const mc_light_sampler_names[MC_N_LIGHT_SAMPLERS + 1] = {"uniform", "power", "bvh",
                                                                     NULL};

/* pbrt-v4's LightBounds. */
typedef struct light_bounds {
    double lo[3], hi[3];
    double phi;
    mc_vec3 w;           /* the normal cone's axis */
    double cos_o, cos_e; /* its half-angle, and how far past it light leaves */
    double theta_o;      /* acos(cos_o), kept for the unions of the build */
    bool twosided;
} light_bounds;

/* A node: what the importance needs of its LightBounds, derived once. */
typedef struct bvh_node {
    mc_vec3 centre, w;     /* the box's centre; the normal cone's axis */
    double radius2, radius; /* of the box's bounding sphere */
    double phi, cos_o, sin_o, cos_e;
    uint32_t index; /* a leaf's emitter, an inner node's second child (the first is next) */
    bool leaf, twosided;
} bvh_node;

struct mc_light_bvh {
    bvh_node *nodes;
    size_t n_nodes, cap;
    uint64_t *trail; /* per emitter: its path's bits from the root, NOT_IN_TREE if none */
    size_t n_emitters;
    int depth;
};

enum { BUCKETS = 12 };
/* Past this depth splits are at the median, so a path fits 64 bits: at most
 * 32 + log2(2^30 emitters) levels. */
enum { SAH_DEPTH = 32 };
static const uint64_t NOT_IN_TREE = UINT64_MAX;

/* ---- bounds ---------------------------------------------------------------- */

static mc_vec3 centre(const light_bounds *b)
{
    return mc_vec3_make(0.5 * (b->lo[0] + b->hi[0]), 0.5 * (b->lo[1] + b->hi[1]),
                        0.5 * (b->lo[2] + b->hi[2]));
}

static mc_vec3 diagonal(const light_bounds *b)
{
    return mc_vec3_make(b->hi[0] - b->lo[0], b->hi[1] - b->lo[1], b->hi[2] - b->lo[2]);
}

static void grow(light_bounds *b, mc_vec3 p)
{
    const double v[3] = {p.x, p.y, p.z};
    for (int k = 0; k < 3; k++) {
        b->lo[k] = fmin(b->lo[k], v[k]);
        b->hi[k] = fmax(b->hi[k], v[k]);
    }
}

static light_bounds emitter_bounds(const mc_emitter *e, double phi)
{
    light_bounds b = {.lo = {INFINITY, INFINITY, INFINITY}, .hi = {-INFINITY, -INFINITY, -INFINITY},
                      .phi = phi, .w = e->n, .cos_o = 1.0, .cos_e = 0.0, .theta_o = 0.0,
                      .twosided = e->twosided};
    switch (e->kind) {
    case MC_SHAPE_MESH:
        for (int k = 0; k < 3; k++)
            grow(&b, e->v[k]);
        break;
    case MC_SHAPE_DISK: {
        /* The disk's extent along axis k: r sqrt(1 - n_k^2). */
        const double n[3] = {e->n.x, e->n.y, e->n.z}, c[3] = {e->center.x, e->center.y,
                                                               e->center.z};
        for (int k = 0; k < 3; k++) {
            double reach = e->radius * mc_safe_sqrt(1.0 - n[k] * n[k]);
            b.lo[k] = c[k] - reach;
            b.hi[k] = c[k] + reach;
        }
        break;
    }
    case MC_SHAPE_SPHERE:
        grow(&b, mc_vec3_sub(e->center, mc_vec3_make(e->radius, e->radius, e->radius)));
        grow(&b, mc_vec3_add(e->center, mc_vec3_make(e->radius, e->radius, e->radius)));
        b.w = mc_vec3_make(0, 0, 1);
        b.cos_o = -1.0; /* normals in every direction */
        b.theta_o = pi;
        break;
    }
    return b;
}

/* v rotated by angle theta about the unit axis k (Rodrigues). */
static mc_vec3 rotate(mc_vec3 v, mc_vec3 k, double theta)
{
    double c = cos(theta), s = sin(theta);
    return mc_vec3_add(mc_vec3_add(mc_vec3_scale(v, c), mc_vec3_scale(mc_vec3_cross(k, v), s)),
                       mc_vec3_scale(k, mc_vec3_dot(k, v) * (1.0 - c)));
}

/* The smallest normal cone holding those of a and b, into u (pbrt-v4's
 * DirectionCone Union). */
static void cone_union(const light_bounds *a, const light_bounds *b, light_bounds *u)
{
    const light_bounds *wide = a->theta_o >= b->theta_o ? a : b;
    const light_bounds *narrow = wide == a ? b : a;
    double d = mc_vec3_dot(a->w, b->w);
    double theta_d = wide->theta_o >= pi ? 0.0 : d >= 1.0 ? 0.0 : mc_safe_acos(d);
    if (fmin(theta_d + narrow->theta_o, pi) <= wide->theta_o) {
        u->w = wide->w, u->cos_o = wide->cos_o, u->theta_o = wide->theta_o;
        return;
    }
    double theta_o = 0.5 * (a->theta_o + theta_d + b->theta_o);
    mc_vec3 axis = mc_vec3_cross(a->w, b->w);
    if (theta_o >= pi || mc_vec3_dot(axis, axis) == 0) {
        u->w = a->w, u->cos_o = -1.0, u->theta_o = pi; /* the whole sphere */
        return;
    }
    u->w = mc_vec3_normalize(rotate(a->w, mc_vec3_normalize(axis), theta_o - a->theta_o));
    u->cos_o = cos(theta_o);
    u->theta_o = theta_o;
}

static light_bounds bounds_union(const light_bounds *a, const light_bounds *b)
{
    if (a->phi == 0)
        return *b;
    if (b->phi == 0)
        return *a;
    light_bounds u = {.phi = a->phi + b->phi, .cos_e = fmin(a->cos_e, b->cos_e),
                      .twosided = a->twosided || b->twosided};
    for (int k = 0; k < 3; k++) {
        u.lo[k] = fmin(a->lo[k], b->lo[k]);
        u.hi[k] = fmax(a->hi[k], b->hi[k]);
    }
    cone_union(a, b, &u);
    return u;
}

/* cos(max(0, theta_a - theta_b)) and sin(max(0, theta_a - theta_b)). */
static double cos_sub_clamped(double sin_a, double cos_a, double sin_b, double cos_b)
{
    return cos_a > cos_b ? 1.0 : cos_a * cos_b + sin_a * sin_b;
}

static double sin_sub_clamped(double sin_a, double cos_a, double sin_b, double cos_b)
{
    return cos_a > cos_b ? 0.0 : sin_a * cos_b - cos_a * sin_b;
}

static bvh_node make_node(const light_bounds *b, uint32_t index, bool leaf)
{
    mc_vec3 diag = diagonal(b);
    double radius2 = 0.25 * mc_vec3_dot(diag, diag);
    return (bvh_node){.centre = centre(b), .w = b->w, .radius2 = radius2,
                      .radius = sqrt(radius2), .phi = b->phi, .cos_o = b->cos_o,
                      .sin_o = mc_safe_sqrt(1.0 - b->cos_o * b->cos_o), .cos_e = b->cos_e,
                      .index = index, .leaf = leaf, .twosided = b->twosided};
}

/* The importance of node b at (p, n), the header's bound; the distance
 * clamped below at half the box's diagonal, as pbrt-v4 does. */
static double importance(const bvh_node *b, mc_vec3 p, mc_vec3 n)
{
    mc_vec3 to_p = mc_vec3_sub(p, b->centre);
    double dist2 = mc_vec3_dot(to_p, to_p), radius2 = b->radius2;
    double d2 = fmax(fmax(dist2, b->radius), DBL_MIN);
    mc_vec3 wi = mc_vec3_normalize(to_p);
    /* theta_w: from the normal cone's axis to p. */
    double cos_w = mc_vec3_dot(b->w, wi);
    if (b->twosided)
        cos_w = fabs(cos_w);
    double sin_w = mc_safe_sqrt(1.0 - cos_w * cos_w);
    /* theta_b: the half-angle of the box's bounding sphere seen from p. */
    double cos_b = dist2 < radius2 ? -1.0 : mc_safe_sqrt(1.0 - radius2 / dist2);
    double sin_b = mc_safe_sqrt(1.0 - cos_b * cos_b);
    /* theta' = max(0, theta_w - theta_o - theta_b), tested against theta_e. */
    double cos_x = cos_sub_clamped(sin_w, cos_w, b->sin_o, b->cos_o);
    double sin_x = sin_sub_clamped(sin_w, cos_w, b->sin_o, b->cos_o);
    double cos_p = cos_sub_clamped(sin_x, cos_x, sin_b, cos_b);
    if (cos_p <= b->cos_e)
        return 0.0;
    /* theta'_i = max(0, theta_i - theta_b), theta_i from n to the box's centre. */
    double cos_i = -mc_vec3_dot(wi, n);
    double sin_i = mc_safe_sqrt(1.0 - cos_i * cos_i);
    double cos_pi = cos_sub_clamped(sin_i, cos_i, sin_b, cos_b);
    double value = b->phi * cos_p / d2 * cos_pi;
    return value > 0 ? value : 0.0;
}

/* ---- building -------------------------------------------------------------- */

typedef struct build_item {
    uint32_t emitter;
    light_bounds b;
    double c[3]; /* the box's centre */
} build_item;

/* pbrt-v4's EvaluateCost: power times the orientation measure M_Omega times
 * the box's area, times Kr for the split axis. */
static double split_cost(const light_bounds *b, const double extent[3], int dim)
{
    double theta_o = b->theta_o, theta_e = mc_safe_acos(b->cos_e);
    double theta_w = fmin(theta_o + theta_e, pi);
    double sin_o = mc_safe_sqrt(1.0 - b->cos_o * b->cos_o);
    double m_omega = 2.0 * pi * (1.0 - b->cos_o) +
                     pi / 2.0 * (2.0 * theta_w * sin_o - cos(theta_o - 2.0 * theta_w) -
                                 2.0 * theta_o * sin_o + b->cos_o);
    double kr = fmax(extent[0], fmax(extent[1], extent[2])) / extent[dim];
    mc_vec3 d = diagonal(b);
    double area = 2.0 * (d.x * d.y + d.y * d.z + d.z * d.x);
    return b->phi * m_omega * kr * area;
}

static int bucket_of(const build_item *it, const double clo[3], const double chi[3], int dim)
{
    int k = (int)(BUCKETS * ((it->c[dim] - clo[dim]) / (chi[dim] - clo[dim])));
    return k < 0 ? 0 : (k >= BUCKETS ? BUCKETS - 1 : k);
}

static bool push_node(mc_light_bvh *bvh, size_t *index)
{
    if (bvh->n_nodes == bvh->cap) {
        size_t cap = bvh->cap ? 2 * bvh->cap : 64;
        bvh_node *grown = realloc(bvh->nodes, cap * sizeof *grown);
        if (!grown)
            return false;
        bvh->nodes = grown;
        bvh->cap = cap;
    }
    *index = bvh->n_nodes++;
    return true;
}

/* The split of items[start, end) of least cost: *mid, or false for none. */
static bool best_split(build_item *items, size_t start, size_t end, size_t *mid)
{
    /* The box of all (its extent gives Kr) and the box of the centroids. */
    double blo[3] = {INFINITY, INFINITY, INFINITY}, bhi[3] = {-INFINITY, -INFINITY, -INFINITY};
    double clo[3] = {INFINITY, INFINITY, INFINITY}, chi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = start; i < end; i++)
        for (int k = 0; k < 3; k++) {
            blo[k] = fmin(blo[k], items[i].b.lo[k]);
            bhi[k] = fmax(bhi[k], items[i].b.hi[k]);
            clo[k] = fmin(clo[k], items[i].c[k]);
            chi[k] = fmax(chi[k], items[i].c[k]);
        }
    const double extent[3] = {bhi[0] - blo[0], bhi[1] - blo[1], bhi[2] - blo[2]};
    double min_cost = INFINITY;
    int best_dim = -1, best_bucket = -1;
    for (int dim = 0; dim < 3; dim++) {
        if (!(chi[dim] > clo[dim]))
            continue;
        light_bounds bucket[BUCKETS];
        for (int k = 0; k < BUCKETS; k++)
            bucket[k] = (light_bounds){.phi = 0};
        for (size_t i = start; i < end; i++) {
            int k = bucket_of(&items[i], clo, chi, dim);
            bucket[k] = bounds_union(&bucket[k], &items[i].b);
        }
        /* below[k]: buckets 0..k; the cost of a split after bucket k. */
        light_bounds below[BUCKETS], above = {.phi = 0};
        below[0] = bucket[0];
        for (int k = 1; k < BUCKETS; k++)
            below[k] = bounds_union(&below[k - 1], &bucket[k]);
        for (int k = BUCKETS - 2; k >= 0; k--) {
            above = bounds_union(&above, &bucket[k + 1]);
            if (below[k].phi == 0 || above.phi == 0)
                continue;
            double cost = split_cost(&below[k], extent, dim) + split_cost(&above, extent, dim);
            if (cost > 0 && cost < min_cost) {
                min_cost = cost;
                best_dim = dim;
                best_bucket = k;
            }
        }
    }
    if (best_dim < 0)
        return false;
    /* Partition: buckets up to best_bucket first. */
    size_t lo = start, hi = end;
    while (lo < hi) {
        if (bucket_of(&items[lo], clo, chi, best_dim) <= best_bucket) {
            lo++;
        } else {
            build_item t = items[lo];
            items[lo] = items[--hi];
            items[hi] = t;
        }
    }
    *mid = lo;
    return lo > start && lo < end;
}

/* Build the subtree of items[start, end) at the end of the node array; its
 * bounds in *out. */
static bool build(mc_light_bvh *bvh, build_item *items, size_t start, size_t end, uint64_t trail,
                  int depth, light_bounds *out)
{
    size_t index;
    if (!push_node(bvh, &index))
        return false;
    if (depth > bvh->depth)
        bvh->depth = depth;
    if (end - start == 1) {
        bvh->nodes[index] = make_node(&items[start].b, items[start].emitter, true);
        bvh->trail[items[start].emitter] = trail;
        *out = items[start].b;
        return true;
    }
    size_t mid;
    if (depth >= SAH_DEPTH || !best_split(items, start, end, &mid))
        mid = start + (end - start) / 2;
    light_bounds b0, b1;
    if (!build(bvh, items, start, mid, trail, depth + 1, &b0))
        return false;
    size_t second = bvh->n_nodes;
    if (!build(bvh, items, mid, end, trail | (uint64_t)1 << depth, depth + 1, &b1))
        return false;
    *out = bounds_union(&b0, &b1);
    bvh->nodes[index] = make_node(out, (uint32_t)second, false);
    return true;
}

mc_status mc_light_bvh_build(const mc_emitter *emitters, const double *phi, size_t n,
                             mc_light_bvh **out, mc_error *err)
{
    *out = NULL;
    size_t count = 0;
    for (size_t i = 0; i < n; i++)
        count += phi[i] > 0;
    if (count == 0)
        return MC_OK;
    mc_light_bvh *bvh = calloc(1, sizeof *bvh);
    build_item *items = malloc(count * sizeof *items);
    if (bvh)
        bvh->trail = malloc(n * sizeof *bvh->trail);
    if (!bvh || !items || !bvh->trail) {
        free(items);
        mc_light_bvh_free(bvh);
        return mc_error_set(err, MC_EIO, "out of memory");
    }
    bvh->n_emitters = n;
    count = 0;
    for (size_t i = 0; i < n; i++) {
        bvh->trail[i] = NOT_IN_TREE;
        if (!(phi[i] > 0))
            continue;
        build_item *it = &items[count++];
        it->emitter = (uint32_t)i;
        it->b = emitter_bounds(&emitters[i], phi[i]);
        mc_vec3 c = centre(&it->b);
        it->c[0] = c.x, it->c[1] = c.y, it->c[2] = c.z;
    }
    light_bounds root;
    bool ok = build(bvh, items, 0, count, 0, 0, &root);
    free(items);
    if (!ok) {
        mc_light_bvh_free(bvh);
        return mc_error_set(err, MC_EIO, "out of memory");
    }
    *out = bvh;
    return MC_OK;
}

void mc_light_bvh_free(mc_light_bvh *bvh)
{
    if (!bvh)
        return;
    free(bvh->nodes);
    free(bvh->trail);
    free(bvh);
}

size_t mc_light_bvh_nodes(const mc_light_bvh *bvh) { return bvh ? bvh->n_nodes : 0; }
int mc_light_bvh_depth(const mc_light_bvh *bvh) { return bvh ? bvh->depth : 0; }

/* ---- choosing -------------------------------------------------------------- */

/* The weights of inner node i's two children at (p, n): their importances,
 * or where both are 0 (the parent's bound is looser than its children's),
 * their powers. pbrt-v4 gives up there, which leaves the pmf summing to less
 * than 1; choosing by power among emitters that cannot light the point keeps
 * it a distribution and costs nothing but those samples, whose f is 0. */
static void child_weights(const mc_light_bvh *bvh, size_t i, mc_vec3 p, mc_vec3 n, double c[2])
{
    const bvh_node *first = &bvh->nodes[i + 1], *second = &bvh->nodes[bvh->nodes[i].index];
    c[0] = importance(first, p, n);
    c[1] = importance(second, p, n);
    if (!(c[0] + c[1] > 0)) {
        c[0] = first->phi;
        c[1] = second->phi;
    }
}

/* No emitter can light (p, n): the root's importance is 0. */
static bool dark(const mc_light_bvh *bvh, mc_vec3 p, mc_vec3 n)
{
    return !(importance(&bvh->nodes[0], p, n) > 0);
}

/* Down the tree from the root: along trail's bits when trail is given (the
 * pmf of its emitter), else choosing each child from u (a sample). The
 * emitter reached with its probability, or -1. */
static long bvh_walk(const mc_light_bvh *bvh, mc_vec3 p, mc_vec3 n, const uint64_t *trail,
                     double u, double *pmf)
{
    *pmf = 0.0;
    if (!bvh || dark(bvh, p, n))
        return -1;
    uint64_t bits = trail ? *trail : 0;
    double prob = 1.0;
    size_t i = 0;
    while (!bvh->nodes[i].leaf) {
        double c[2];
        child_weights(bvh, i, p, n, c);
        double total = c[0] + c[1];
        if (!(total > 0))
            return -1;
        int side;
        if (trail) {
            side = (int)(bits & 1);
            bits >>= 1;
        } else {
            /* u remapped into the chosen child's share, for the next level. */
            double p0 = c[0] / total;
            side = !(u < p0);
            u = mc_below_one(side ? (u - p0) / (1.0 - p0) : u / p0);
        }
        prob *= c[side] / total;
        i = side ? bvh->nodes[i].index : i + 1;
    }
    *pmf = prob;
    return (long)bvh->nodes[i].index;
}

long mc_light_sampler_sample(const mc_lights *lights, mc_light_sampler_kind kind, mc_vec3 p,
                             mc_vec3 n, double u, double *pmf)
{
    *pmf = 0.0;
    if (lights->n == 0)
        return -1;
    switch (kind) {
    case MC_LIGHT_SAMPLER_UNIFORM: {
        size_t e = (size_t)(u * (double)lights->n);
        *pmf = 1.0 / (double)lights->n;
        return (long)(e < lights->n ? e : lights->n - 1);
    }
    case MC_LIGHT_SAMPLER_POWER:
        return (long)mc_alias_table_sample(&lights->choose, u, pmf, NULL);
    case MC_LIGHT_SAMPLER_BVH:
    case MC_N_LIGHT_SAMPLERS:
        break;
    }
    return bvh_walk(lights->bvh, p, n, NULL, u, pmf);
}

double mc_light_sampler_pmf(const mc_lights *lights, mc_light_sampler_kind kind, mc_vec3 p,
                            mc_vec3 n, size_t e)
{
    if (e >= lights->n)
        return 0.0;
    switch (kind) {
    case MC_LIGHT_SAMPLER_UNIFORM:
        return 1.0 / (double)lights->n;
    case MC_LIGHT_SAMPLER_POWER:
        return lights->choose.pmf[e];
    case MC_LIGHT_SAMPLER_BVH:
    case MC_N_LIGHT_SAMPLERS:
        break;
    }
    const mc_light_bvh *bvh = lights->bvh;
    if (!bvh || bvh->trail[e] == NOT_IN_TREE)
        return 0.0;
    double pmf;
    bvh_walk(bvh, p, n, &bvh->trail[e], 0.0, &pmf);
    return pmf;
}
