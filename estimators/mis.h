/* mis.h: the MIS weights and sample allocation (estimators/mis.c), exposed for
 * the tests of their edge cases. */
#ifndef MC_MIS_H
#define MC_MIS_H

#include <stddef.h>

typedef enum mc_mis_heuristic {
    MC_MIS_BALANCE,
    MC_MIS_POWER,
    MC_MIS_MAXIMUM,
    MC_MIS_CUTOFF,
} mc_mis_heuristic;

/* w_i for q_k = n_k p_k(x), k < count. 0 when q_i is 0 or NaN; the q_k = +Inf
 * (delta) techniques share all the weight. The weights of one x sum to 1
 * whenever some q_k > 0. */
double mc_mis_weight(mc_mis_heuristic heuristic, const double *q, int count, int i, double beta,
                     double alpha);

/* n_i = floor(fraction_i n) plus the remainder, one each to the largest
 * fractional parts; sum n_i = n. */
void mc_mis_allocate(size_t n, const double *fraction, int count, size_t *n_i);

#endif
