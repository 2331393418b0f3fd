/* gauss_legendre.h: Gauss-Legendre nodes and weights on [-1, 1] for the
 * tests' deterministic quadratures (Newton's method on P_n from Tricomi's
 * starting points; weights 2 / ((1 - z^2) P_n'(z)^2)). */
#ifndef MC_TEST_GAUSS_LEGENDRE_H
#define MC_TEST_GAUSS_LEGENDRE_H

#include <math.h>

static inline void gauss_legendre(int n, double *x, double *w)
{
    for (int i = 0; i < n; i++) {
        double z = cos(3.14159265358979323846 * (i + 0.75) / (n + 0.5)), dp = 0;
        for (int it = 0; it < 100; it++) {
            double p0 = 1, p1 = z;
            for (int k = 2; k <= n; k++) {
                double p2 = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k;
                p0 = p1;
                p1 = p2;
            }
            dp = n * (z * p1 - p0) / (z * z - 1);
            double dz = p1 / dp;
            z -= dz;
            if (fabs(dz) < 1e-16)
                break;
        }
        x[i] = z;
        w[i] = 2 / ((1 - z * z) * dp * dp);
    }
}

#endif
