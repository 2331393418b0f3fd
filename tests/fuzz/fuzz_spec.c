/* fuzz_spec.c: libFuzzer target for the spec parser and every integrand's and
 * estimator's spec handling: no input may crash, leak or trip a sanitizer. */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "estimators/estimator.h"
#include "integrands/integrand.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = malloc(size + 1);
    memcpy(text, data, size);
    text[size] = '\0';
    mc_error err;
    mc_integrand *ig = NULL;
    mc_estimator *est = NULL;
    /* Pixel specs load scenes from disk and build Embree scenes: the scene
     * parser has its own target. */
    if (strncmp(text, "pixel", 5) && !mc_integrand_create(text, &ig, &err)) {
        mc_estimator *uniform;
        if (!mc_estimator_create("mis", &uniform, &err)) {
            mc_plan *plan;
            char why[256];
            mc_estimator_bind(uniform, ig, &plan, why, sizeof why);
            mc_estimator_free_plan(plan);
            mc_estimator_free(uniform);
        }
    }
    if (!mc_estimator_create(text, &est, &err) && !ig)
        mc_integrand_create("poly", &ig, &err);
    if (est && ig) {
        mc_plan *plan;
        char why[256];
        mc_estimator_bind(est, ig, &plan, why, sizeof why);
        mc_estimator_free_plan(plan);
    }
    mc_estimator_free(est);
    mc_integrand_free(ig);
    free(text);
    return 0;
}
