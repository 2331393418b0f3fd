/* transform.h: 4x4 transforms of the scene (pbrt-v4's Transform, in double).
 *
 * A transform is a row-major 4x4 matrix M applied to column vectors: a point p
 * maps to M (p, 1), a vector v to M (v, 0). The directives of the pbrt-v4 format
 * post-multiply the current transform (CTM' = CTM * T), as pbrt does, so the
 * last directive before a shape acts on it first.
 *
 * Normals map by the inverse transpose (pbrt-v4 book, sec. 3.10.3): n' = M^-T n,
 * which keeps n perpendicular to every transformed tangent; that is why
 * mc_transform_normal takes the inverse.
 *
 * The scene parser only builds affine transforms (it rejects a Transform whose
 * last row is not 0 0 0 1), so points need no homogeneous divide. */
#ifndef MC_TRANSFORM_H
#define MC_TRANSFORM_H

#include <stdbool.h>

#include "core/vec.h"

/* A 4x4 transform, row-major, applied to column vectors: m[row][column]. */
typedef struct mc_transform {
    double m[4][4];
} mc_transform;

mc_transform mc_transform_identity(void);
mc_transform mc_transform_translate(double dx, double dy, double dz);
mc_transform mc_transform_scale(double sx, double sy, double sz);
/* Rotation by angle_deg degrees about axis (normalized here; false if it is
 * zero), counter-clockwise looking down the axis toward the origin: pbrt's
 * Rotate, R = cos I + sin [a]x + (1 - cos) a a^T. */
bool mc_transform_rotate(double angle_deg, mc_vec3 axis, mc_transform *out);
/* pbrt's LookAt: the camera-from-world transform of a camera at eye looking at
 * look. Camera space: +z toward look, +y up, +x = normalize(cross(up, dir))
 * (pbrt's left-handed camera space). False when eye == look or up is parallel
 * to the view direction. */
bool mc_transform_look_at(mc_vec3 eye, mc_vec3 look, mc_vec3 up, mc_transform *camera_from_world);

/* a * b: b acts first. */
mc_transform mc_transform_mul(const mc_transform *a, const mc_transform *b);
mc_transform mc_transform_transpose(const mc_transform *a);
/* Gauss-Jordan with partial pivoting; false when a is singular (a zero pivot,
 * or a result that is not finite). */
bool mc_transform_inverse(const mc_transform *a, mc_transform *inv);

/* M (p, 1), dropping w (exact for affine M); inline, as every camera ray
 * takes one. */
static inline mc_vec3 mc_transform_point(const mc_transform *t, mc_vec3 p)
{
    const double(*m)[4] = t->m;
    return mc_vec3_make(m[0][0] * p.x + m[0][1] * p.y + m[0][2] * p.z + m[0][3],
                        m[1][0] * p.x + m[1][1] * p.y + m[1][2] * p.z + m[1][3],
                        m[2][0] * p.x + m[2][1] * p.y + m[2][2] * p.z + m[2][3]);
}
/* M (v, 0). */
static inline mc_vec3 mc_transform_vector(const mc_transform *t, mc_vec3 v)
{
    const double(*m)[4] = t->m;
    return mc_vec3_make(m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z,
                        m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
                        m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z);
}
/* inverse^T n: the normal n mapped by the transform whose inverse is given.
 * Not normalized. */
mc_vec3 mc_transform_normal(const mc_transform *inverse, mc_vec3 n);

/* Determinant of the upper-left 3x3 block: negative when the transform swaps
 * handedness (pbrt's SwapsHandedness). */
double mc_transform_det3(const mc_transform *t);
bool mc_transform_is_affine(const mc_transform *t);
bool mc_transform_is_finite(const mc_transform *t);
bool mc_transform_equal(const mc_transform *a, const mc_transform *b);

#endif
