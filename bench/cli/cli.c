/* cli.c: parsing of numbers and n lists on the command line, and the
 * reference images of $MCVAR_REFERENCE_DIR (cli.h). */
#include "bench/cli/cli.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "core/file.h"
#include "core/spec.h"
#include "integrands/pixel/pixel.h"

bool mc_cli_parse_u64(const char *s, uint64_t *out) { return mc_parse_u64(s, out); }

enum { MAX_N = 1u << 30 };

mc_status mc_cli_parse_n_list(const char *s, uint64_t **ns, size_t *count, mc_error *err)
{
    *ns = NULL;
    *count = 0;
    const char *dots = strstr(s, "..");
    if (dots) {
        char first[32];
        size_t len = (size_t)(dots - s);
        uint64_t a, b;
        if (len >= sizeof first)
            return mc_error_set(err, MC_EUSAGE, "'%s' is not a range A..B", s);
        memcpy(first, s, len);
        first[len] = '\0';
        if (!mc_cli_parse_u64(first, &a) || !mc_cli_parse_u64(dots + 2, &b))
            return mc_error_set(err, MC_EUSAGE, "'%s' is not a range A..B of whole numbers", s);
        if (a < 1 || b < a || b > MAX_N)
            return mc_error_set(err, MC_EUSAGE,
                                "range '%s' needs 1 <= A <= B <= %u (n is the samples per estimate)",
                                s, MAX_N);
        for (uint64_t n = a; n <= b; n *= 2) {
            *ns = realloc(*ns, (*count + 1) * sizeof **ns);
            (*ns)[(*count)++] = n;
        }
        return MC_OK;
    }
    if (!*s || *s == ',' || s[strlen(s) - 1] == ',' || strstr(s, ",,"))
        return mc_error_set(err, MC_EUSAGE, "'%s' has an empty element (n list: 16,64,256)", s);
    char *copy = strdup(s);
    mc_status status = MC_OK;
    for (char *tok = strtok(copy, ","); tok && !status; tok = strtok(NULL, ",")) {
        uint64_t n;
        if (!mc_cli_parse_u64(tok, &n) || n < 1 || n > MAX_N)
            status = mc_error_set(err, MC_EUSAGE, "n must be a whole number from 1 to %u, not '%s'",
                                  MAX_N, tok);
        else {
            *ns = realloc(*ns, (*count + 1) * sizeof **ns);
            (*ns)[(*count)++] = n;
        }
    }
    if (!status && *count == 0)
        status = mc_error_set(err, MC_EUSAGE, "empty n list '%s'", s);
    free(copy);
    if (status) {
        free(*ns);
        *ns = NULL;
        *count = 0;
    }
    return status;
}

mc_status mc_cli_register_reference_dir(const char *scene, mc_error *err)
{
    const char *dir = getenv("MCVAR_REFERENCE_DIR");
    if (!dir || !*dir)
        return MC_OK;
    char *name = mc_pixel_scene_short_name(scene);
    if (!name)
        return mc_error_set(err, MC_EIO, "out of memory");
    mc_strbuf path = {0};
    mc_strbuf_printf(&path, "%s/%s.ref.exr", dir, name);
    free(name);
    mc_status s = access(path.data, F_OK) ? MC_OK : mc_pixel_set_reference(scene, path.data, err);
    mc_strbuf_free(&path);
    return s;
}

mc_status mc_cli_register_references(const char *const *specs, size_t count, mc_error *err)
{
    mc_status s = MC_OK;
    for (size_t i = 0; i < count && !s; i++) {
        mc_spec spec;
        if (mc_spec_parse(specs[i], &spec, NULL) == MC_OK && !strcmp(spec.name, "pixel")) {
            const mc_spec_param *scene = mc_spec_find(&spec, "scene");
            if (scene && scene->count == 1 && !scene->is_vector)
                s = mc_cli_register_reference_dir(scene->items[0], err);
        }
        mc_spec_free(&spec);
    }
    return s;
}
