/* transform.c: 4x4 transforms (pbrt-v4's Translate, Scale, Rotate, LookAt,
 * product, inverse), in double. See transform.h for the conventions. */
#include "integrands/pixel/transform.h"

#include <math.h>

mc_transform mc_transform_identity(void)
{
    mc_transform t = {{{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}};
    return t;
}

mc_transform mc_transform_translate(double dx, double dy, double dz)
{
    mc_transform t = mc_transform_identity();
    t.m[0][3] = dx;
    t.m[1][3] = dy;
    t.m[2][3] = dz;
    return t;
}

mc_transform mc_transform_scale(double sx, double sy, double sz)
{
    mc_transform t = mc_transform_identity();
    t.m[0][0] = sx;
    t.m[1][1] = sy;
    t.m[2][2] = sz;
    return t;
}

bool mc_transform_rotate(double angle_deg, mc_vec3 axis, mc_transform *out)
{
    double len = mc_vec3_length(axis);
    if (!(len > 0) || !isfinite(len))
        return false;
    mc_vec3 a = mc_vec3_scale(axis, 1.0 / len);
    double theta = angle_deg * (M_PI / 180.0);
    double s = sin(theta), c = cos(theta);
    mc_transform t = mc_transform_identity();
    /* Rodrigues: R = c I + s [a]x + (1 - c) a a^T */
    t.m[0][0] = a.x * a.x + (1 - a.x * a.x) * c;
    t.m[0][1] = a.x * a.y * (1 - c) - a.z * s;
    t.m[0][2] = a.x * a.z * (1 - c) + a.y * s;
    t.m[1][0] = a.x * a.y * (1 - c) + a.z * s;
    t.m[1][1] = a.y * a.y + (1 - a.y * a.y) * c;
    t.m[1][2] = a.y * a.z * (1 - c) - a.x * s;
    t.m[2][0] = a.x * a.z * (1 - c) - a.y * s;
    t.m[2][1] = a.y * a.z * (1 - c) + a.x * s;
    t.m[2][2] = a.z * a.z + (1 - a.z * a.z) * c;
    *out = t;
    return true;
}

bool mc_transform_look_at(mc_vec3 eye, mc_vec3 look, mc_vec3 up, mc_transform *camera_from_world)
{
    mc_vec3 d = mc_vec3_sub(look, eye);
    if (!(mc_vec3_length(d) > 0) || !(mc_vec3_length(up) > 0))
        return false;
    mc_vec3 dir = mc_vec3_normalize(d);
    mc_vec3 right = mc_vec3_cross(mc_vec3_normalize(up), dir);
    if (!(mc_vec3_length(right) > 0))
        return false;
    right = mc_vec3_normalize(right);
    mc_vec3 new_up = mc_vec3_cross(dir, right);
    /* world-from-camera has columns right, up, dir, eye; camera-from-world is its
     * inverse, which for an orthonormal frame is the transpose plus a translation */
    mc_transform w = {{{right.x, new_up.x, dir.x, eye.x},
                       {right.y, new_up.y, dir.y, eye.y},
                       {right.z, new_up.z, dir.z, eye.z},
                       {0, 0, 0, 1}}};
    return mc_transform_inverse(&w, camera_from_world);
}

mc_transform mc_transform_mul(const mc_transform *a, const mc_transform *b)
{
    mc_transform r;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            r.m[i][j] = a->m[i][0] * b->m[0][j] + a->m[i][1] * b->m[1][j] +
                        a->m[i][2] * b->m[2][j] + a->m[i][3] * b->m[3][j];
    return r;
}

mc_transform mc_transform_transpose(const mc_transform *a)
{
    mc_transform r;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            r.m[i][j] = a->m[j][i];
    return r;
}

bool mc_transform_inverse(const mc_transform *a, mc_transform *inv)
{
    double w[4][8];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            w[i][j] = a->m[i][j];
            w[i][j + 4] = i == j;
        }
    for (int col = 0; col < 4; col++) {
        int pivot = col;
        for (int r = col + 1; r < 4; r++)
            if (fabs(w[r][col]) > fabs(w[pivot][col]))
                pivot = r;
        if (!(fabs(w[pivot][col]) > 0))
            return false;
        if (pivot != col)
            for (int j = 0; j < 8; j++) {
                double tmp = w[col][j];
                w[col][j] = w[pivot][j];
                w[pivot][j] = tmp;
            }
        double s = 1.0 / w[col][col];
        for (int j = 0; j < 8; j++)
            w[col][j] *= s;
        for (int r = 0; r < 4; r++) {
            if (r == col || w[r][col] == 0)
                continue;
            double f = w[r][col];
            for (int j = 0; j < 8; j++)
                w[r][j] -= f * w[col][j];
        }
    }
    mc_transform r;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            r.m[i][j] = w[i][j + 4];
    if (!mc_transform_is_finite(&r))
        return false;
    *inv = r;
    return true;
}

mc_vec3 mc_transform_normal(const mc_transform *inverse, mc_vec3 n)
{
    const double(*m)[4] = inverse->m;
    return mc_vec3_make(m[0][0] * n.x + m[1][0] * n.y + m[2][0] * n.z,
                        m[0][1] * n.x + m[1][1] * n.y + m[2][1] * n.z,
                        m[0][2] * n.x + m[1][2] * n.y + m[2][2] * n.z);
}

double mc_transform_det3(const mc_transform *t)
{
    const double(*m)[4] = t->m;
    return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
           m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

bool mc_transform_is_affine(const mc_transform *t)
{
    return t->m[3][0] == 0 && t->m[3][1] == 0 && t->m[3][2] == 0 && t->m[3][3] == 1;
}

bool mc_transform_is_finite(const mc_transform *t)
{
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            if (!isfinite(t->m[i][j]))
                return false;
    return true;
}

bool mc_transform_equal(const mc_transform *a, const mc_transform *b)
{
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            if (a->m[i][j] != b->m[i][j])
                return false;
    return true;
}
