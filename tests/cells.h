/* cells.h: building integrands, estimators and plans from specs and running
 * cells, for the tests of the estimators; each failure is a failed check. */
#ifndef MC_TEST_CELLS_H
#define MC_TEST_CELLS_H

#include "bench/harness/driver.h"
#include "tests/check.h"

static mc_integrand *make_integrand(const char *spec)
{
    mc_integrand *ig;
    mc_error err;
    if (mc_integrand_create(spec, &ig, &err)) {
        check(false, "integrand %s builds: %s", spec, err.msg);
        return NULL;
    }
    return ig;
}

/* Bind estimator spec to ig: the plan, or NULL when it does not apply. */
static mc_plan *bind(const mc_estimator *est, const mc_integrand *ig)
{
    mc_plan *plan;
    char why[256];
    if (mc_estimator_bind(est, ig, &plan, why, sizeof why)) {
        check(false, "%s binds to %s: %s", est->canonical, ig->canonical, why);
        return NULL;
    }
    return plan;
}

static mc_estimator *make_estimator(const char *spec)
{
    mc_estimator *est;
    mc_error err;
    if (mc_estimator_create(spec, &est, &err)) {
        check(false, "estimator %s builds: %s", spec, err.msg);
        return NULL;
    }
    return est;
}

/* Run a cell and hand back its row (caller frees). */
static bool run(const mc_integrand *ig, const mc_estimator *est, const mc_plan *plan, uint64_t n,
                uint64_t m, int threads, mc_row *row)
{
    mc_cell_options opt = {.n = n, .replicates = m, .seed = 20261212, .threads = threads};
    mc_error err;
    if (mc_run_cell(ig, est, plan, &opt, row, &err)) {
        check(false, "cell runs: %s", err.msg);
        return false;
    }
    return true;
}

#endif
