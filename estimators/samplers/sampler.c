/* sampler.c: sampler specs, instances, the padding of dimensions into streams
 * and the keyed index permutation (sampler.h). */
#include "estimators/samplers/sampler.h"

#include <assert.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const padding_names[] = {"groups", "global", NULL};

const mc_param mc_sampler_common_params[] = {
    {"padding", "name", "groups",
     "groups: each dimension group its own randomized sequence, index permuted; "
     "global: one d-dimensional sequence"},
    {NULL, NULL, NULL, NULL},
};

void mc_sampler_layout_pairs(int d, mc_sampler_layout *layout)
{
    assert(d >= 1 && d <= MC_SAMPLER_MAX_DIM);
    memset(layout, 0, sizeof *layout);
    layout->d = d;
    for (int j = 0; j < d; j += 2)
        layout->groups[layout->n_groups++] = d - j >= 2 ? 2 : 1;
}

mc_status mc_sampler_layout_groups(const int *sizes, int n_groups, mc_sampler_layout *layout,
                                   mc_error *err)
{
    memset(layout, 0, sizeof *layout);
    if (n_groups < 1 || n_groups > MC_SAMPLER_MAX_DIM)
        return mc_error_set(err, MC_EUSAGE, "a layout has 1 to %d groups, not %d",
                            MC_SAMPLER_MAX_DIM, n_groups);
    for (int g = 0; g < n_groups; g++) {
        if (sizes[g] < 1 || layout->d + sizes[g] > MC_SAMPLER_MAX_DIM)
            return mc_error_set(err, MC_EUSAGE,
                                "group %d has size %d: sizes are at least 1 and total at most %d",
                                g + 1, sizes[g], MC_SAMPLER_MAX_DIM);
        layout->groups[g] = sizes[g];
        layout->d += sizes[g];
    }
    layout->n_groups = n_groups;
    return MC_OK;
}

const mc_sampler_type *mc_sampler_type_find(const char *name)
{
    for (const mc_sampler_type *const *t = mc_sampler_types; *t; t++)
        if (!strcmp((*t)->name, name))
            return *t;
    return NULL;
}

bool mc_sampler_is_key(const mc_sampler_type *t, const char *key)
{
    for (const mc_param *p = mc_sampler_common_params; p->key; p++)
        if (!strcmp(p->key, key))
            return true;
    for (const mc_param *p = t->params; p && p->key; p++)
        if (!strcmp(p->key, key))
            return true;
    return false;
}

mc_status mc_sampler_config_parse(const mc_spec *spec, const char *name, bool keys_checked,
                                  mc_sampler_config **out, mc_error *err)
{
    *out = NULL;
    const mc_sampler_type *type = mc_sampler_type_find(name);
    if (!type) {
        mc_strbuf names = {0};
        for (const mc_sampler_type *const *t = mc_sampler_types; *t; t++)
            mc_strbuf_printf(&names, " %s", (*t)->name);
        mc_status s = mc_error_set(err, MC_EUSAGE, "unknown sampler '%s' (known:%s)", name,
                                   names.data);
        mc_strbuf_free(&names);
        return s;
    }
    for (size_t i = 0; i < spec->count && !keys_checked; i++)
        if (!mc_sampler_is_key(type, spec->params[i].key)) {
            mc_strbuf keys = {0};
            mc_strbuf_printf(&keys, "padding");
            for (const mc_param *p = type->params; p->key; p++)
                mc_strbuf_printf(&keys, ", %s", p->key);
            mc_status s = mc_error_set(err, MC_EUSAGE,
                                       "spec '%s':%zu: unknown key '%s' for sampler '%s' (keys: %s)",
                                       spec->text, spec->params[i].column, spec->params[i].key,
                                       type->name, keys.data);
            mc_strbuf_free(&keys);
            return s;
        }
    const char *padding;
    mc_status s = mc_spec_word(spec, "padding", "groups", padding_names, &padding, err);
    if (s)
        return s;
    mc_sampler_config *cfg = calloc(1, sizeof *cfg);
    if (!cfg)
        return mc_error_set(err, MC_EIO, "out of memory");
    cfg->type = type;
    cfg->padding = strcmp(padding, "global") ? MC_PADDING_GROUPS : MC_PADDING_GLOBAL;
    mc_strbuf canonical = {0};
    mc_strbuf_printf(&canonical, "%s:", type->name);
    if (type->parse && (s = type->parse(spec, &cfg->params, &canonical, err))) {
        mc_strbuf_free(&canonical);
        mc_sampler_config_free(cfg);
        return s;
    }
    mc_strbuf_printf(&canonical, "padding=%s", padding_names[cfg->padding]);
    cfg->canonical = mc_strbuf_take(&canonical);
    mc_strbuf keys = {0};
    mc_strbuf_printf(&keys, "sampler=%s,%s", type->name, cfg->canonical + strlen(type->name) + 1);
    cfg->keys = mc_strbuf_take(&keys);
    *out = cfg;
    return MC_OK;
}

mc_status mc_sampler_config_from_text(const char *text, mc_sampler_config **out, mc_error *err)
{
    *out = NULL;
    mc_spec spec;
    mc_status s = mc_spec_parse(text, &spec, err);
    if (!s)
        s = mc_sampler_config_parse(&spec, spec.name, false, out, err);
    mc_spec_free(&spec);
    return s;
}

void mc_sampler_config_free(mc_sampler_config *cfg)
{
    if (!cfg)
        return;
    free(cfg->params);
    free(cfg->canonical);
    free(cfg->keys);
    free(cfg);
}

mc_status mc_sampler_create(const mc_sampler_config *cfg, const mc_sampler_layout *layout,
                            mc_sampler **out, mc_error *err)
{
    *out = NULL;
    const mc_sampler_type *t = cfg->type;
    if (layout->d < 1 || layout->d > MC_SAMPLER_MAX_DIM)
        return mc_error_set(err, MC_EUSAGE, "a sampler fills 1 to %d dimensions, not %d",
                            MC_SAMPLER_MAX_DIM, layout->d);
    if (cfg->padding == MC_PADDING_GLOBAL && layout->d > t->max_stream_dim)
        return mc_error_set(err, MC_EUSAGE,
                            "sampler '%s' with padding=global fills at most %d dimensions, not %d",
                            t->name, t->max_stream_dim, layout->d);
    mc_sampler *s = calloc(1, sizeof *s);
    if (!s)
        return mc_error_set(err, MC_EIO, "out of memory");
    s->cfg = cfg;
    s->layout = *layout;
    if (cfg->padding == MC_PADDING_GLOBAL) {
        s->streams[0] = (mc_sampler_stream){.offset = 0, .dim = layout->d};
        s->n_streams = 1;
    } else {
        int offset = 0;
        for (int g = 0; g < layout->n_groups; g++)
            for (int left = layout->groups[g]; left > 0;) {
                int dim = left < t->max_stream_dim ? left : t->max_stream_dim;
                s->streams[s->n_streams++] = (mc_sampler_stream){.offset = offset, .dim = dim};
                offset += dim;
                left -= dim;
            }
        assert(offset == layout->d);
    }
    mc_status st = t->init ? t->init(s, err) : MC_OK;
    if (st) {
        mc_sampler_free(s);
        return st;
    }
    *out = s;
    return MC_OK;
}

void mc_sampler_free(mc_sampler *s)
{
    if (!s)
        return;
    if (s->cfg->type->destroy)
        s->cfg->type->destroy(s);
    free(s);
}

void mc_sampler_randomize(mc_sampler *s, mc_rng *rng, uint64_t n)
{
    assert(n >= 1 && n <= MC_SAMPLER_MAX_N);
    s->n = n;
    s->rng = rng;
    s->next = 0;
    if (s->cfg->padding == MC_PADDING_GROUPS && !s->cfg->type->fill)
        for (int k = 0; k < s->n_streams; k++)
            mc_permutation_init(&s->index_perm[k], n, mc_rng_next(rng));
    if (s->cfg->type->randomize)
        s->cfg->type->randomize(s, rng);
}

enum { INDEX_CHUNK = 256 };

void mc_sampler_fill(mc_sampler *s, uint64_t start, size_t count, double *out)
{
    assert(start + count <= s->n);
    const mc_sampler_type *t = s->cfg->type;
    if (t->fill) {
        t->fill(s, start, count, out);
        return;
    }
    size_t d = (size_t)s->layout.d;
    uint64_t index[INDEX_CHUNK];
    for (size_t done = 0; done < count; done += INDEX_CHUNK) {
        size_t chunk = count - done < INDEX_CHUNK ? count - done : INDEX_CHUNK;
        for (int k = 0; k < s->n_streams; k++) {
            const mc_sampler_stream *st = &s->streams[k];
            if (s->cfg->padding == MC_PADDING_GROUPS)
                for (size_t i = 0; i < chunk; i++)
                    index[i] = mc_permutation_apply(&s->index_perm[k], start + done + i);
            else
                for (size_t i = 0; i < chunk; i++)
                    index[i] = start + done + i;
            t->fill_stream(s, k, index, chunk, out + done * d + (size_t)st->offset, d);
        }
    }
}

void mc_permutation_init(mc_permutation *p, uint64_t n, uint64_t seed)
{
    assert(n >= 1);
    int bits = n <= 1 ? 0 : 64 - __builtin_clzll(n - 1);
    p->n = n;
    p->mask = bits == 64 ? ~UINT64_C(0) : (UINT64_C(1) << bits) - 1;
    p->shift = bits / 2 + 1;
    p->k0 = mc_sampler_mix(seed);
    p->k1 = mc_sampler_mix(p->k0) | 1;
    p->k2 = mc_sampler_mix(p->k1) | 1;
    p->offset = mc_sampler_mix(p->k2) % n;
}

bool mc_sampler_is_02_net(const double *points, uint64_t n, size_t stride, int *bad_a)
{
    if (bad_a)
        *bad_a = -1;
    if (n == 0 || (n & (n - 1)))
        return false;
    int m = __builtin_ctzll(n);
    unsigned char *count = malloc(n);
    if (!count)
        return false;
    bool ok = true;
    for (int a = 0; a <= m && ok; a++) {
        memset(count, 0, n);
        double cols = (double)(UINT64_C(1) << a), rows = (double)(UINT64_C(1) << (m - a));
        for (uint64_t i = 0; i < n && ok; i++) {
            uint64_t cx = (uint64_t)(points[i * stride] * cols);
            uint64_t cy = (uint64_t)(points[i * stride + 1] * rows);
            uint64_t cell = (cx << (m - a)) | cy;
            if (count[cell]++) {
                ok = false;
                if (bad_a)
                    *bad_a = a;
            }
        }
    }
    free(count);
    return ok;
}
