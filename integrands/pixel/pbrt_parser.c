/* pbrt_parser.c: the subset of the pbrt-v4 scene format that direct lighting
 * needs (https://pbrt.org/fileformat-v4; the list is in scenes/README.md),
 * read into an mc_scene (scene.h).
 *
 * The grammar is pbrt-v4's (src/pbrt/parser.cpp): a stream of tokens, each a
 * "quoted string" (with \" \\ \n \t \b \f \r \' escapes), a bracket, or a bare
 * word (a directive, a number, true or false), with # comments to the end of
 * the line. A directive takes fixed positional arguments and, for the entity
 * directives (Shape, Material, ...), a parameter list of `"type name" value`
 * or `"type name" [ values ]`. The semantics follow pbrt-v4's
 * BasicSceneBuilder: a current transform for the start and the end time
 * (ActiveTransform), post-multiplied by each transform directive; a graphics
 * state (transforms, material, area light, ReverseOrientation) saved and
 * restored by AttributeBegin/End; global named materials, textures and
 * coordinate systems; Include paths relative to the top-level file's folder.
 *
 * Every error is "FILE:LINE:COL: what is wrong" (columns count bytes) with
 * MC_EUSAGE, or MC_EIO for a file that exists but cannot be read. What pbrt
 * has and this subset cannot honour is an error that names it; what can be
 * ignored without changing the image (or is approximated in a documented way)
 * is a warning, given once.
 *
 * Robustness (the parser faces untrusted input, and a fuzzer): the whole input
 * is held in memory with its length, so NUL bytes are errors at their
 * position; numbers are checked for syntax, overflow, NaN and infinity;
 * Include depth and count, AttributeBegin depth and the parameters of one
 * directive are bounded; every allocation size is checked for overflow; on
 * any failure everything is freed. */
#include "integrands/pixel/scene.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/file.h"
#include "core/spec.h"
#include "integrands/pixel/scenes_dir.h"
#include "integrands/pixel/transform.h"

enum {
    MAX_INCLUDE_DEPTH = 32,     /* nested Include files */
    MAX_INCLUDE_COUNT = 4096,   /* files read in one load */
    MAX_ATTRIBUTE_DEPTH = 1024, /* nested AttributeBegin */
    MAX_PARAMS = 256,           /* parameters of one directive */
    MAX_NUMBER_CHARS = 256,     /* characters of one number */
    MAX_RESOLUTION = 16384,     /* Film x/yresolution */
    MAX_PIXEL_SAMPLES = 1 << 24,
};

const char *const mc_builtin_scenes[] = {
    "plane-quad", "cornell-direct", "veach-mis", "dof-spheres", "motion-quad", NULL,
};

/* ---------------------------------------------------------------- memory */

/* Make room for need items of elem bytes in *items (capacity *cap), doubling;
 * false when the size overflows or memory runs out. */
static bool grow(void **items, size_t *cap, size_t need, size_t elem)
{
    if (need <= *cap)
        return true;
    size_t c = *cap ? *cap : 8;
    while (c < need) {
        if (c > SIZE_MAX / 2)
            return false;
        c *= 2;
    }
    if (c > SIZE_MAX / elem)
        return false;
    void *q = realloc(*items, c * elem);
    if (!q)
        return false;
    *items = q;
    *cap = c;
    return true;
}

/* n * m bytes, or 0 when that overflows (callers treat 0 as a failure). */
static size_t mul_size(size_t n, size_t m)
{
    return (m && n > SIZE_MAX / m) ? 0 : n * m;
}

/* A string-keyed table with int values: open addressing, FNV-1a. Keys are
 * owned copies. It keeps named materials, textures, coordinate systems and the
 * warnings already given linear in their number (a fuzzer will try many). */
typedef struct strmap {
    char **keys;
    int *vals;
    size_t cap, count;
} strmap;

static uint64_t hash_string(const char *s)
{
    uint64_t h = 1469598103934665603ull;
    for (; *s; s++)
        h = (h ^ (unsigned char)*s) * 1099511628211ull;
    return h;
}

static int strmap_get(const strmap *m, const char *key)
{
    if (!m->cap)
        return -1;
    for (size_t i = hash_string(key) & (m->cap - 1);; i = (i + 1) & (m->cap - 1)) {
        if (!m->keys[i])
            return -1;
        if (!strcmp(m->keys[i], key))
            return m->vals[i];
    }
}

/* Insert or replace; false when out of memory. */
static bool strmap_put(strmap *m, const char *key, int val)
{
    if (2 * (m->count + 1) > m->cap) {
        size_t cap = m->cap ? 2 * m->cap : 16;
        char **keys = calloc(cap, sizeof *keys);
        int *vals = calloc(cap, sizeof *vals);
        if (!keys || !vals || cap > SIZE_MAX / 4) {
            free(keys);
            free(vals);
            return false;
        }
        for (size_t j = 0; j < m->cap; j++) {
            if (!m->keys[j])
                continue;
            size_t i = hash_string(m->keys[j]) & (cap - 1);
            while (keys[i])
                i = (i + 1) & (cap - 1);
            keys[i] = m->keys[j];
            vals[i] = m->vals[j];
        }
        free(m->keys);
        free(m->vals);
        m->keys = keys;
        m->vals = vals;
        m->cap = cap;
    }
    size_t i = hash_string(key) & (m->cap - 1);
    while (m->keys[i] && strcmp(m->keys[i], key))
        i = (i + 1) & (m->cap - 1);
    if (!m->keys[i]) {
        m->keys[i] = strdup(key);
        if (!m->keys[i])
            return false;
        m->count++;
    }
    m->vals[i] = val;
    return true;
}

static void strmap_free(strmap *m)
{
    for (size_t i = 0; i < m->cap; i++)
        free(m->keys[i]);
    free(m->keys);
    free(m->vals);
    memset(m, 0, sizeof *m);
}

/* ---------------------------------------------------------------- tokens */

typedef enum tok_kind { TOK_END, TOK_WORD, TOK_STRING, TOK_OPEN, TOK_CLOSE } tok_kind;

typedef struct token {
    tok_kind kind;
    const char *text; /* WORD: raw bytes (not terminated); STRING: decoded, NUL-terminated */
    size_t len;
    int line, col;
} token;

/* One file (or string) being read; strings are decoded in place in buf. */
typedef struct lexer {
    char *buf;
    size_t size, pos;
    int line, col;
    token peeked;
    bool has_peeked;
} lexer;

/* ---------------------------------------------------------------- parser state */

enum { ACTIVE_START = 1, ACTIVE_END = 2, ACTIVE_ALL = 3 };

typedef struct area_light_state {
    bool on;
    double L[3];
    bool twosided;
} area_light_state;

typedef struct gstate {
    mc_transform ctm[2]; /* object-to-world at the start and end time */
    unsigned active;     /* which of ctm the transform directives change */
    int material;        /* index into scene->materials; -1: pbrt's default diffuse */
    area_light_state area;
    bool reverse_orientation;
    /* where the AttributeBegin that saved this state was, for messages */
    const char *file;
    int line, col;
} gstate;

typedef enum ptype {
    PT_INT, PT_FLOAT, PT_POINT2, PT_VECTOR2, PT_POINT3, PT_VECTOR3, PT_NORMAL3,
    PT_RGB, PT_SPECTRUM, PT_BLACKBODY, PT_BOOL, PT_STRING, PT_TEXTURE,
} ptype;

static const struct {
    const char *name;
    ptype type;
    int arity;
} param_types[] = {
    {"integer", PT_INT, 1},     {"float", PT_FLOAT, 1},     {"point2", PT_POINT2, 2},
    {"vector2", PT_VECTOR2, 2}, {"point3", PT_POINT3, 3},   {"point", PT_POINT3, 3},
    {"vector3", PT_VECTOR3, 3}, {"vector", PT_VECTOR3, 3},  {"normal3", PT_NORMAL3, 3},
    {"normal", PT_NORMAL3, 3},  {"rgb", PT_RGB, 3},         {"color", PT_RGB, 3},
    {"spectrum", PT_SPECTRUM, 1}, {"blackbody", PT_BLACKBODY, 1}, {"bool", PT_BOOL, 1},
    {"string", PT_STRING, 1},   {"texture", PT_TEXTURE, 1}, {NULL, PT_INT, 0},
};

typedef struct param {
    const char *type_name, *name; /* split from the declaration string, in place */
    ptype type;
    int arity;
    double *nums;         /* numbers, and bools as 0/1 */
    size_t n_nums, cap_nums;
    const char **strs;    /* strings (they live in the lexer's buffer) */
    size_t n_strs, cap_strs;
    int line, col;        /* the declaration */
    int vline, vcol;      /* the first value */
    bool used;
} param;

typedef struct texture {
    bool is_float;
    bool constant;
    double value[3];
    char *klass; /* "constant", "imagemap", ... */
} texture;

typedef struct parser {
    mc_scene *scene;
    mc_error *err;
    mc_error scratch_err; /* when the caller passes err == NULL */
    mc_warning_fn warn;
    void *user;

    lexer *lx;         /* the file being read */
    const char *file;  /* its name for messages (owned by scene->files) */
    char *base_dir;    /* where Include paths start, or NULL */
    char *includes[MAX_INCLUDE_DEPTH + 1]; /* canonical paths being read */
    int n_includes;
    int files_read;

    gstate gs;
    gstate *stack;
    size_t depth, stack_cap;
    bool in_world, saw_world, saw_camera;

    param *params;     /* the current directive's parameters */
    size_t n_params;

    strmap named_materials;  /* name -> material index */
    strmap coord_systems;    /* name -> index into coord_ctms */
    mc_transform (*coord_ctms)[2];
    size_t n_coord, cap_coord;
    strmap textures;         /* name -> index into texs */
    texture *texs;
    size_t n_texs, cap_texs;
    strmap warned;           /* warnings already given */
    int default_material;    /* index of the lazily made default, or -1 */
    int eof_line, eof_col;   /* where the top-level file ends */

    size_t cap_materials, cap_shapes, cap_area_lights, cap_point_lights, cap_files;
} parser;

/* ---------------------------------------------------------------- messages */

static mc_status vfail_at(parser *p, mc_status st, const char *file, int line, int col,
                          const char *fmt, va_list ap) __attribute__((format(printf, 6, 0)));
static mc_status vfail_at(parser *p, mc_status st, const char *file, int line, int col,
                          const char *fmt, va_list ap)
{
    char msg[sizeof p->err->msg];
    vsnprintf(msg, sizeof msg, fmt, ap);
    if (line > 0)
        return mc_error_set(p->err, st, "%s:%d:%d: %s", file, line, col, msg);
    return mc_error_set(p->err, st, "%s: %s", file, msg);
}

static mc_status fail_at(parser *p, mc_status st, const char *file, int line, int col,
                         const char *fmt, ...) __attribute__((format(printf, 6, 7)));
static mc_status fail_at(parser *p, mc_status st, const char *file, int line, int col,
                         const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    mc_status s = vfail_at(p, st, file, line, col, fmt, ap);
    va_end(ap);
    return s;
}

/* A usage error at line:col of the current file. */
static mc_status fail_pos(parser *p, int line, int col, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static mc_status fail_pos(parser *p, int line, int col, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    mc_status s = vfail_at(p, MC_EUSAGE, p->file, line, col, fmt, ap);
    va_end(ap);
    return s;
}

static mc_status out_of_memory(parser *p)
{
    return fail_at(p, MC_EIO, p->file, p->lx ? p->lx->line : 0, p->lx ? p->lx->col : 0,
                   "out of memory");
}

/* A warning at line:col of the current file, given once per text. */
static void warn_pos(parser *p, int line, int col, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static void warn_pos(parser *p, int line, int col, const char *fmt, ...)
{
    char msg[512], full[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (strmap_get(&p->warned, msg) >= 0)
        return;
    strmap_put(&p->warned, msg, 1); /* out of memory: the warning may repeat, no harm */
    snprintf(full, sizeof full, "%s:%d:%d: warning: %s", p->file, line, col, msg);
    if (p->warn)
        p->warn(p->user, full);
    else
        fprintf(stderr, "%s\n", full);
}

/* A token's text for messages: at most 40 bytes, with "..." past that. */
static const char *tok_show(const token *t, char buf[64])
{
    if (t->kind == TOK_END)
        return "end of file";
    size_t n = t->len < 40 ? t->len : 40;
    memcpy(buf, t->text, n);
    buf[n] = 0;
    if (n < t->len)
        strcpy(buf + n, "...");
    for (char *c = buf; *c; c++)
        if ((unsigned char)*c < 0x20 || (unsigned char)*c >= 0x7f)
            *c = '?';
    return buf;
}

/* ---------------------------------------------------------------- lexer */

static bool is_space(unsigned char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

static mc_status lex_raw(parser *p, token *t)
{
    lexer *lx = p->lx;
    for (;;) {
        if (lx->pos >= lx->size) {
            t->kind = TOK_END;
            t->text = "";
            t->len = 0;
            t->line = lx->line;
            t->col = lx->col;
            return MC_OK;
        }
        unsigned char c = (unsigned char)lx->buf[lx->pos];
        if (c == '\n') {
            lx->pos++;
            lx->line++;
            lx->col = 1;
        } else if (is_space(c)) {
            lx->pos++;
            lx->col++;
        } else if (c == '#') {
            while (lx->pos < lx->size && lx->buf[lx->pos] != '\n') {
                if (lx->buf[lx->pos] == 0)
                    return fail_pos(p, lx->line, lx->col, "NUL byte in a comment");
                lx->pos++;
                lx->col++;
            }
        } else {
            break;
        }
    }
    unsigned char c = (unsigned char)lx->buf[lx->pos];
    t->line = lx->line;
    t->col = lx->col;
    if (c == '[' || c == ']') {
        t->kind = c == '[' ? TOK_OPEN : TOK_CLOSE;
        t->text = lx->buf + lx->pos;
        t->len = 1;
        lx->pos++;
        lx->col++;
        return MC_OK;
    }
    if (c == '"') {
        lx->pos++;
        lx->col++;
        char *start = lx->buf + lx->pos, *w = start;
        for (;;) {
            if (lx->pos >= lx->size)
                return fail_pos(p, t->line, t->col,
                                "the string that starts here is not closed before the end of "
                                "the file");
            unsigned char d = (unsigned char)lx->buf[lx->pos];
            if (d == '"') {
                lx->pos++;
                lx->col++;
                break;
            }
            if (d == '\n')
                return fail_pos(p, t->line, t->col,
                                "the string that starts here is not closed on its line");
            if (d == 0)
                return fail_pos(p, lx->line, lx->col, "NUL byte in a string");
            if (d == '\\') {
                int eline = lx->line, ecol = lx->col;
                lx->pos++;
                lx->col++;
                if (lx->pos >= lx->size)
                    return fail_pos(p, t->line, t->col,
                                    "the string that starts here is not closed before the end "
                                    "of the file");
                unsigned char e = (unsigned char)lx->buf[lx->pos];
                switch (e) {
                case 'b': d = '\b'; break;
                case 'f': d = '\f'; break;
                case 'n': d = '\n'; break;
                case 'r': d = '\r'; break;
                case 't': d = '\t'; break;
                case '\\': d = '\\'; break;
                case '\'': d = '\''; break;
                case '"': d = '"'; break;
                default:
                    if (e >= 0x20 && e < 0x7f)
                        return fail_pos(p, eline, ecol, "unknown escape '\\%c' in a string", e);
                    return fail_pos(p, eline, ecol, "unknown escape (byte 0x%02x) in a string",
                                    e);
                }
            }
            *w++ = (char)d;
            lx->pos++;
            lx->col++;
        }
        /* w stops at or before the closing quote, which has been consumed */
        *w = 0;
        t->kind = TOK_STRING;
        t->text = start;
        t->len = (size_t)(w - start);
        return MC_OK;
    }
    if (c < 0x21 || c > 0x7e) {
        if (c == 0)
            return fail_pos(p, t->line, t->col, "NUL byte in the scene (is it a binary file?)");
        return fail_pos(p, t->line, t->col,
                        "unexpected byte 0x%02x (only ASCII is allowed outside strings and "
                        "comments)",
                        c);
    }
    /* a bare word runs to a blank, a quote or a bracket (pbrt's rule) */
    t->kind = TOK_WORD;
    t->text = lx->buf + lx->pos;
    size_t start = lx->pos;
    while (lx->pos < lx->size) {
        unsigned char d = (unsigned char)lx->buf[lx->pos];
        if (is_space(d) || d == '"' || d == '[' || d == ']')
            break;
        if (d < 0x21 || d > 0x7e)
            return fail_pos(p, lx->line, lx->col,
                            d ? "unexpected byte 0x%02x in a word (only ASCII is allowed outside "
                                "strings and comments)"
                              : "NUL byte in a word (byte 0x%02x; is it a binary file?)",
                            d);
        lx->pos++;
        lx->col++;
    }
    t->len = lx->pos - start;
    return MC_OK;
}

static mc_status lex(parser *p, token *t)
{
    if (p->lx->has_peeked) {
        *t = p->lx->peeked;
        p->lx->has_peeked = false;
        return MC_OK;
    }
    return lex_raw(p, t);
}

static mc_status peek(parser *p, token *t)
{
    if (!p->lx->has_peeked) {
        mc_status s = lex_raw(p, &p->lx->peeked);
        if (s)
            return s;
        p->lx->has_peeked = true;
    }
    *t = p->lx->peeked;
    return MC_OK;
}

static bool tok_is(const token *t, const char *word)
{
    size_t n = strlen(word);
    return t->kind == TOK_WORD && t->len == n && !memcmp(t->text, word, n);
}

/* ---------------------------------------------------------------- numbers */

static bool looks_numeric(const token *t)
{
    if (t->kind != TOK_WORD || !t->len)
        return false;
    char c = t->text[0];
    return (c >= '0' && c <= '9') || c == '+' || c == '-' || c == '.';
}

/* nan, inf, infinity with an optional sign, any case: what strtod would take. */
static bool is_nan_or_inf(const token *t)
{
    if (t->kind != TOK_WORD)
        return false;
    const char *s = t->text;
    size_t n = t->len;
    if (n && (*s == '+' || *s == '-')) {
        s++;
        n--;
    }
    static const char *const words[] = {"nan", "inf", "infinity"};
    for (int w = 0; w < 3; w++) {
        size_t k = strlen(words[w]);
        if (n >= k && !strncasecmp(s, words[w], k) && (n == k || (w == 0 && s[k] == '(')))
            return true;
    }
    return false;
}

/* Decimal syntax: [+-] (digits [. digits] | . digits) [(e|E) [+-] digits]. */
static bool decimal_syntax(const char *s, size_t n)
{
    size_t i = 0, digits = 0;
    if (i < n && (s[i] == '+' || s[i] == '-'))
        i++;
    while (i < n && s[i] >= '0' && s[i] <= '9')
        i++, digits++;
    if (i < n && s[i] == '.') {
        i++;
        while (i < n && s[i] >= '0' && s[i] <= '9')
            i++, digits++;
    }
    if (!digits)
        return false;
    if (i < n && (s[i] == 'e' || s[i] == 'E')) {
        i++;
        if (i < n && (s[i] == '+' || s[i] == '-'))
            i++;
        size_t e = 0;
        while (i < n && s[i] >= '0' && s[i] <= '9')
            i++, e++;
        if (!e)
            return false;
    }
    return i == n;
}

/* A real number token (the caller checked looks_numeric or is_nan_or_inf). */
static mc_status parse_real(parser *p, const token *t, double *out)
{
    char show[64];
    if (is_nan_or_inf(t))
        return fail_pos(p, t->line, t->col, "'%s': NaN and infinity are not allowed",
                        tok_show(t, show));
    if (t->len > MAX_NUMBER_CHARS)
        return fail_pos(p, t->line, t->col, "number '%s' is too long (%zu characters)",
                        tok_show(t, show), t->len);
    if (!decimal_syntax(t->text, t->len))
        return fail_pos(p, t->line, t->col, "'%s' is not a number", tok_show(t, show));
    char buf[MAX_NUMBER_CHARS + 1];
    memcpy(buf, t->text, t->len);
    buf[t->len] = 0;
    errno = 0;
    char *end;
    double x = strtod(buf, &end);
    /* ERANGE on underflow leaves a tiny or zero value, which is fine */
    if (!isfinite(x) || (errno == ERANGE && fabs(x) > 1))
        return fail_pos(p, t->line, t->col, "number '%s' is too large (beyond +-1.8e308)",
                        tok_show(t, show));
    *out = x;
    return MC_OK;
}

/* An integer token: [+-] digits, within a 32-bit int (as pbrt). */
static mc_status parse_integer(parser *p, const token *t, double *out)
{
    char show[64];
    size_t i = 0;
    bool neg = false;
    if (t->len && (t->text[0] == '+' || t->text[0] == '-')) {
        neg = t->text[0] == '-';
        i++;
    }
    if (i == t->len)
        return fail_pos(p, t->line, t->col, "'%s' is not an integer", tok_show(t, show));
    long long v = 0;
    for (; i < t->len; i++) {
        char c = t->text[i];
        if (c < '0' || c > '9') {
            if (is_nan_or_inf(t))
                return fail_pos(p, t->line, t->col, "'%s': NaN and infinity are not allowed",
                                tok_show(t, show));
            return fail_pos(p, t->line, t->col, "'%s' is not an integer", tok_show(t, show));
        }
        v = 10 * v + (c - '0');
        if (v > (long long)INT_MAX + 1)
            return fail_pos(p, t->line, t->col, "integer '%s' is out of range (32 bits)",
                            tok_show(t, show));
    }
    if (!neg && v > INT_MAX)
        return fail_pos(p, t->line, t->col, "integer '%s' is out of range (32 bits)",
                        tok_show(t, show));
    *out = neg ? -(double)v : (double)v;
    return MC_OK;
}

/* ---------------------------------------------------------------- directives: lookup */

typedef enum block { ANY, OPTIONS, WORLD } block;
typedef mc_status (*directive_fn)(parser *p, const token *t);

typedef struct directive {
    const char *name;
    block where;
    directive_fn fn;
} directive;

static const directive *find_directive(const token *t);

/* Read n numbers after directive d (for Translate, LookAt ...). */
static mc_status read_numbers(parser *p, const token *d, int n, double *out)
{
    char show[64], dname[64];
    for (int i = 0; i < n; i++) {
        token t;
        mc_status s = peek(p, &t);
        if (s)
            return s;
        if (looks_numeric(&t) || is_nan_or_inf(&t)) {
            lex(p, &t);
            if ((s = parse_real(p, &t, &out[i])))
                return s;
        } else if (t.kind == TOK_WORD && !find_directive(&t)) {
            return fail_pos(p, t.line, t.col, "'%s' is not a number (%s takes %d numbers)",
                            tok_show(&t, show), tok_show(d, dname), n);
        } else {
            return fail_pos(p, d->line, d->col, "%s takes %d numbers, got %d", tok_show(d, dname),
                            n, i);
        }
    }
    return MC_OK;
}

/* The quoted string after directive d (a name or a type). */
static mc_status read_string(parser *p, const token *d, const char *what, token *out)
{
    char dname[64], show[64];
    mc_status s = lex(p, out);
    if (s)
        return s;
    if (out->kind == TOK_STRING)
        return MC_OK;
    if (out->kind == TOK_END)
        return fail_pos(p, d->line, d->col, "%s needs a quoted %s", tok_show(d, dname), what);
    return fail_pos(p, out->line, out->col, "%s needs a quoted %s, not '%s'", tok_show(d, dname),
                    what, tok_show(out, show));
}

/* ---------------------------------------------------------------- parameter lists */

static void params_clear(parser *p)
{
    for (size_t i = 0; i < p->n_params; i++) {
        free(p->params[i].nums);
        free(p->params[i].strs);
    }
    p->n_params = 0;
}

static bool ptype_numeric(ptype t)
{
    return t != PT_BOOL && t != PT_STRING && t != PT_TEXTURE && t != PT_SPECTRUM;
}

static mc_status add_value(parser *p, param *q, const token *v)
{
    char show[64];
    if (!q->n_nums && !q->n_strs) {
        q->vline = v->line;
        q->vcol = v->col;
    }
    bool want_string = q->type == PT_STRING || q->type == PT_TEXTURE ||
                       (q->type == PT_SPECTRUM && !q->n_nums);
    bool want_number = ptype_numeric(q->type) || (q->type == PT_SPECTRUM && !q->n_strs);
    if (v->kind == TOK_STRING) {
        if (q->type == PT_BOOL) {
            /* pbrt-v4 also takes "true" and "false" quoted */
            if (strcmp(v->text, "true") && strcmp(v->text, "false"))
                return fail_pos(p, v->line, v->col, "\"%s %s\" takes true or false, not \"%s\"",
                                q->type_name, q->name, tok_show(v, show));
            if (!grow((void **)&q->nums, &q->cap_nums, q->n_nums + 1, sizeof *q->nums))
                return out_of_memory(p);
            q->nums[q->n_nums++] = !strcmp(v->text, "true");
            return MC_OK;
        }
        if (!want_string)
            return fail_pos(p, v->line, v->col, "\"%s %s\" takes numbers, not the string \"%s\"",
                            q->type_name, q->name, tok_show(v, show));
        if (!grow((void **)&q->strs, &q->cap_strs, q->n_strs + 1, sizeof *q->strs))
            return out_of_memory(p);
        q->strs[q->n_strs++] = v->text;
        return MC_OK;
    }
    if (v->kind != TOK_WORD)
        return fail_pos(p, v->line, v->col, "unexpected '%s' in the values of \"%s %s\"",
                        tok_show(v, show), q->type_name, q->name);
    if (tok_is(v, "true") || tok_is(v, "false")) {
        if (q->type != PT_BOOL)
            return fail_pos(p, v->line, v->col, "\"%s %s\" does not take %s", q->type_name,
                            q->name, tok_show(v, show));
        if (!grow((void **)&q->nums, &q->cap_nums, q->n_nums + 1, sizeof *q->nums))
            return out_of_memory(p);
        q->nums[q->n_nums++] = tok_is(v, "true");
        return MC_OK;
    }
    if (looks_numeric(v) || is_nan_or_inf(v)) {
        if (q->type == PT_BOOL)
            return fail_pos(p, v->line, v->col, "\"%s %s\" takes true or false, not '%s'",
                            q->type_name, q->name, tok_show(v, show));
        if (!want_number)
            return fail_pos(p, v->line, v->col, "\"%s %s\" takes quoted strings, not '%s'",
                            q->type_name, q->name, tok_show(v, show));
        double x;
        mc_status s = q->type == PT_INT ? parse_integer(p, v, &x) : parse_real(p, v, &x);
        if (s)
            return s;
        if (!grow((void **)&q->nums, &q->cap_nums, q->n_nums + 1, sizeof *q->nums))
            return out_of_memory(p);
        q->nums[q->n_nums++] = x;
        return MC_OK;
    }
    return fail_pos(p, v->line, v->col,
                    "'%s' is not a value (values are numbers, \"strings\", true or false)",
                    tok_show(v, show));
}

/* Split "type name" in place: blanks around, exactly two words. */
static bool split_decl(char *s, const char **type, const char **name)
{
    while (*s == ' ' || *s == '\t')
        s++;
    *type = s;
    while (*s && *s != ' ' && *s != '\t')
        s++;
    if (!*s || s == *type)
        return false;
    *s++ = 0;
    while (*s == ' ' || *s == '\t')
        s++;
    *name = s;
    while (*s && *s != ' ' && *s != '\t')
        s++;
    if (s == *name)
        return false;
    char *end = s;
    while (*s == ' ' || *s == '\t')
        s++;
    if (*s)
        return false;
    *end = 0;
    return true;
}

/* The parameter list after an entity directive: `"type name" value` or
 * `"type name" [ values ]`, repeated; it ends at the first token that is not a
 * quoted string. */
static mc_status parse_params(parser *p)
{
    char show[64];
    params_clear(p);
    for (;;) {
        token t;
        mc_status s = peek(p, &t);
        if (s)
            return s;
        if (t.kind != TOK_STRING)
            return MC_OK;
        lex(p, &t);
        if (p->n_params == MAX_PARAMS)
            return fail_pos(p, t.line, t.col, "more than %d parameters in one directive",
                            MAX_PARAMS);
        param q = {0};
        q.line = t.line;
        q.col = t.col;
        char decl[64];
        tok_show(&t, decl);
        if (!split_decl((char *)t.text, &q.type_name, &q.name))
            return fail_pos(p, t.line, t.col,
                            "parameter \"%s\" must be declared as \"TYPE NAME\", e.g. \"float "
                            "radius\"",
                            decl);
        int k = 0;
        while (param_types[k].name && strcmp(param_types[k].name, q.type_name))
            k++;
        if (!param_types[k].name)
            return fail_pos(p, t.line, t.col, "unknown parameter type '%s' in \"%s %s\"",
                            q.type_name, q.type_name, q.name);
        q.type = param_types[k].type;
        q.arity = param_types[k].arity;
        for (size_t i = 0; i < p->n_params; i++)
            if (!strcmp(p->params[i].name, q.name))
                return fail_pos(p, t.line, t.col, "parameter '%s' is given twice", q.name);
        /* one block of MAX_PARAMS, so that pointers into it stay valid */
        if (!p->params && !(p->params = calloc(MAX_PARAMS, sizeof *p->params)))
            return out_of_memory(p);
        p->params[p->n_params++] = q;
        param *qp = &p->params[p->n_params - 1];

        token v;
        if ((s = lex(p, &v)))
            return s;
        if (v.kind == TOK_OPEN) {
            int oline = v.line, ocol = v.col;
            for (;;) {
                if ((s = lex(p, &v)))
                    return s;
                if (v.kind == TOK_CLOSE)
                    break;
                if (v.kind == TOK_END)
                    return fail_pos(p, oline, ocol,
                                    "the '[' here is not closed before the end of the file");
                if (v.kind == TOK_OPEN)
                    return fail_pos(p, v.line, v.col, "'[' inside a value list (the '[' at "
                                                      "%d:%d is not closed)",
                                    oline, ocol);
                if (v.kind == TOK_WORD && find_directive(&v))
                    return fail_pos(p, v.line, v.col,
                                    "missing ']': the '[' at %d:%d is not closed before %s",
                                    oline, ocol, tok_show(&v, show));
                if ((s = add_value(p, qp, &v)))
                    return s;
            }
        } else if (v.kind == TOK_END || v.kind == TOK_CLOSE ||
                   (v.kind == TOK_WORD && find_directive(&v))) {
            if (v.kind == TOK_CLOSE)
                return fail_pos(p, v.line, v.col, "unexpected ']' (no '[' before it)");
            return fail_pos(p, qp->line, qp->col, "parameter \"%s %s\" has no value",
                            qp->type_name, qp->name);
        } else if ((s = add_value(p, qp, &v))) {
            return s;
        }
        size_t n = qp->n_nums + qp->n_strs;
        if (qp->type == PT_SPECTRUM && qp->n_nums && qp->n_nums % 2)
            return fail_pos(p, qp->line, qp->col,
                            "\"spectrum %s\" has %zu numbers; it takes (wavelength, value) pairs",
                            qp->name, qp->n_nums);
        if (qp->arity > 1 && n % (size_t)qp->arity)
            return fail_pos(p, qp->line, qp->col,
                            "\"%s %s\" has %zu values; it takes a multiple of %d", qp->type_name,
                            qp->name, n, qp->arity);
    }
}

static param *find_param(parser *p, const char *name)
{
    for (size_t i = 0; i < p->n_params; i++)
        if (!strcmp(p->params[i].name, name)) {
            p->params[i].used = true;
            return &p->params[i];
        }
    return NULL;
}

static size_t param_count(const param *q) { return q->n_nums + q->n_strs; }

/* The parameter must have type t (or t2, when t2 != t). */
static mc_status want_type(parser *p, const param *q, ptype t, ptype t2, const char *expect)
{
    if (q->type == t || q->type == t2)
        return MC_OK;
    return fail_pos(p, q->line, q->col, "parameter '%s' must be %s, not %s", q->name, expect,
                    q->type_name);
}

static mc_status want_one(parser *p, const param *q)
{
    size_t n = param_count(q) / (size_t)(q->arity > 1 ? q->arity : 1);
    if (n == 1)
        return MC_OK;
    return fail_pos(p, q->line, q->col, "\"%s %s\" takes one value, got %zu", q->type_name,
                    q->name, n);
}

/* A value out of its range: at the value's position. */
static mc_status range_error(parser *p, const param *q, double x, const char *range)
{
    char a[32];
    mc_format_real(a, sizeof a, x);
    return fail_pos(p, q->vline, q->vcol, "\"%s %s\" is %s; it must be %s", q->type_name,
                    q->name, a, range);
}

static mc_status texture_value(parser *p, const param *q, bool want_float, double out[3]);

/* A float parameter (or a constant float texture when tex is true). */
static mc_status get_float(parser *p, const char *name, double def, bool tex, double *out,
                           const param **where)
{
    param *q = find_param(p, name);
    if (where)
        *where = q;
    if (!q) {
        *out = def;
        return MC_OK;
    }
    mc_status s;
    if (tex && q->type == PT_TEXTURE) {
        if ((s = want_one(p, q)))
            return s;
        double v[3];
        if ((s = texture_value(p, q, true, v)))
            return s;
        *out = v[0];
        return MC_OK;
    }
    if ((s = want_type(p, q, PT_FLOAT, PT_FLOAT, tex ? "float or texture" : "float")) ||
        (s = want_one(p, q)))
        return s;
    *out = q->nums[0];
    return MC_OK;
}

/* A float in [lo, hi]; OPEN_LO / OPEN_HI exclude an end. */
enum { CLOSED = 0, OPEN_LO = 1, OPEN_HI = 2 };

static mc_status get_float_range(parser *p, const char *name, double def, double lo, double hi,
                                 int open, const char *range, double *out)
{
    const param *q;
    mc_status s = get_float(p, name, def, false, out, &q);
    if (s || !q)
        return s;
    double x = *out;
    if (x < lo || x > hi || ((open & OPEN_LO) && x == lo) || ((open & OPEN_HI) && x == hi))
        return range_error(p, q, x, range);
    return MC_OK;
}

static mc_status get_int(parser *p, const char *name, int def, int lo, int hi, const char *range,
                         int *out)
{
    param *q = find_param(p, name);
    if (!q) {
        *out = def;
        return MC_OK;
    }
    mc_status s;
    if ((s = want_type(p, q, PT_INT, PT_INT, "integer")) || (s = want_one(p, q)))
        return s;
    if (q->nums[0] < lo || q->nums[0] > hi)
        return range_error(p, q, q->nums[0], range);
    *out = (int)q->nums[0];
    return MC_OK;
}

static mc_status get_bool(parser *p, const char *name, bool def, bool *out)
{
    param *q = find_param(p, name);
    if (!q) {
        *out = def;
        return MC_OK;
    }
    mc_status s;
    if ((s = want_type(p, q, PT_BOOL, PT_BOOL, "bool")) || (s = want_one(p, q)))
        return s;
    *out = q->nums[0] != 0;
    return MC_OK;
}

static mc_status get_string(parser *p, const char *name, const char **out, const param **where)
{
    param *q = find_param(p, name);
    if (where)
        *where = q;
    *out = NULL;
    if (!q)
        return MC_OK;
    mc_status s;
    if ((s = want_type(p, q, PT_STRING, PT_STRING, "string")) || (s = want_one(p, q)))
        return s;
    *out = q->strs[0];
    return MC_OK;
}

static mc_status get_point3(parser *p, const char *name, mc_vec3 def, mc_vec3 *out)
{
    param *q = find_param(p, name);
    if (!q) {
        *out = def;
        return MC_OK;
    }
    mc_status s;
    if ((s = want_type(p, q, PT_POINT3, PT_POINT3, "point3")) || (s = want_one(p, q)))
        return s;
    *out = mc_vec3_make(q->nums[0], q->nums[1], q->nums[2]);
    return MC_OK;
}

/* Named spectra of pbrt-v4 that a conductor takes, as rgb (eta, k) at about
 * 650, 550 and 450 nm (the values that renderers with rgb conductors commonly
 * use, from the measured data pbrt ships). */
static const struct {
    const char *name;
    double rgb[3];
} named_spectra[] = {
    {"metal-Ag-eta", {0.15943, 0.14512, 0.13547}}, {"metal-Ag-k", {3.92910, 3.19000, 2.38080}},
    {"metal-Al-eta", {1.65740, 0.88036, 0.52122}}, {"metal-Al-k", {9.22380, 6.26950, 4.83700}},
    {"metal-Au-eta", {0.18299, 0.42108, 1.37340}}, {"metal-Au-k", {3.42420, 2.34590, 1.77040}},
    {"metal-Cu-eta", {0.27105, 0.67693, 1.31640}}, {"metal-Cu-k", {3.60920, 2.62480, 2.29210}},
    {NULL, {0, 0, 0}},
};

typedef enum spectrum_kind { SPEC_ALBEDO, SPEC_ILLUMINANT, SPEC_UNBOUNDED } spectrum_kind;

/* A spectrum parameter as rgb: "rgb", a named "spectrum" (metals), or a
 * constant texture when tex is true. *given tells whether it was there. */
static mc_status get_rgb(parser *p, const char *name, const double def[3], spectrum_kind kind,
                         bool tex, double out[3], bool *given)
{
    param *q = find_param(p, name);
    if (given)
        *given = q != NULL;
    if (!q) {
        memcpy(out, def, 3 * sizeof *out);
        return MC_OK;
    }
    mc_status s;
    if (q->type == PT_BLACKBODY)
        return fail_pos(p, q->line, q->col,
                        "\"blackbody %s\" is not supported: give the color as \"rgb %s\"",
                        q->name, q->name);
    if (q->type == PT_SPECTRUM) {
        if (q->n_nums)
            return fail_pos(p, q->line, q->col,
                            "sampled spectra (\"spectrum %s\" with wavelength pairs) are not "
                            "supported: give the color as \"rgb %s\"",
                            q->name, q->name);
        if ((s = want_one(p, q)))
            return s;
        for (int i = 0; named_spectra[i].name; i++)
            if (!strcmp(named_spectra[i].name, q->strs[0])) {
                if (kind != SPEC_UNBOUNDED)
                    break;
                memcpy(out, named_spectra[i].rgb, 3 * sizeof *out);
                return MC_OK;
            }
        char show[64];
        snprintf(show, sizeof show, "%.40s", q->strs[0]);
        return fail_pos(p, q->vline, q->vcol,
                        "the named spectrum \"%s\" is not supported here (supported: "
                        "metal-{Ag,Al,Au,Cu}-{eta,k} for a conductor's eta and k)",
                        show);
    }
    if (tex && q->type == PT_TEXTURE) {
        if ((s = want_one(p, q)))
            return s;
        return texture_value(p, q, false, out);
    }
    if ((s = want_type(p, q, PT_RGB, PT_RGB, tex ? "rgb, spectrum or texture" : "rgb or spectrum")) ||
        (s = want_one(p, q)))
        return s;
    for (int c = 0; c < 3; c++) {
        double x = q->nums[c];
        if (kind == SPEC_ALBEDO && (x < 0 || x > 1))
            return range_error(p, q, x, "in [0, 1] (a reflectance)");
        if (kind != SPEC_ALBEDO && x < 0)
            return range_error(p, q, x, "at least 0");
        out[c] = x;
    }
    return MC_OK;
}

/* The numbers of an array parameter (P, indices, N, uv). */
static mc_status get_array(parser *p, const char *name, ptype t, ptype t2, const char *expect,
                           const param **out)
{
    param *q = find_param(p, name);
    *out = q;
    if (!q)
        return MC_OK;
    return want_type(p, q, t, t2, expect);
}

/* What a directive does with a parameter it does not read: ignore it with a
 * warning (harmless), or refuse it with a reason. */
typedef struct param_rule {
    const char *name;
    bool harmless;
    const char *why;
} param_rule;

/* After a directive has read what it needs: every other parameter is ignored
 * by a rule, or an error. `what` names the directive, e.g. `Shape "sphere"`. */
static mc_status check_unused(parser *p, const char *what, const param_rule *rules)
{
    for (size_t i = 0; i < p->n_params; i++) {
        param *q = &p->params[i];
        if (q->used)
            continue;
        const param_rule *r = rules;
        while (r && r->name && strcmp(r->name, q->name))
            r++;
        if (r && r->name && r->harmless) {
            warn_pos(p, q->line, q->col, "%s: parameter \"%s\" is ignored (%s)", what, q->name,
                     r->why);
            continue;
        }
        if (r && r->name)
            return fail_pos(p, q->line, q->col, "%s: parameter \"%s\" is not supported (%s)",
                            what, q->name, r->why);
        return fail_pos(p, q->line, q->col, "%s has no parameter \"%s %s\"", what,
                        q->type_name, q->name);
    }
    return MC_OK;
}

/* ---------------------------------------------------------------- transforms */

static mc_status set_ctm(parser *p, const token *d, const mc_transform *t, bool replace)
{
    for (int i = 0; i < 2; i++) {
        if (!(p->gs.active & (1u << i)))
            continue;
        mc_transform r = replace ? *t : mc_transform_mul(&p->gs.ctm[i], t);
        if (!mc_transform_is_finite(&r)) {
            char dname[64];
            return fail_pos(p, d->line, d->col,
                            "%s makes the current transform overflow (entries beyond 1.8e308)",
                            tok_show(d, dname));
        }
        p->gs.ctm[i] = r;
    }
    return MC_OK;
}

static mc_status d_identity(parser *p, const token *d)
{
    mc_transform t = mc_transform_identity();
    return set_ctm(p, d, &t, true);
}

static mc_status d_translate(parser *p, const token *d)
{
    double v[3];
    mc_status s = read_numbers(p, d, 3, v);
    if (s)
        return s;
    mc_transform t = mc_transform_translate(v[0], v[1], v[2]);
    return set_ctm(p, d, &t, false);
}

static mc_status d_scale(parser *p, const token *d)
{
    double v[3];
    mc_status s = read_numbers(p, d, 3, v);
    if (s)
        return s;
    mc_transform t = mc_transform_scale(v[0], v[1], v[2]);
    return set_ctm(p, d, &t, false);
}

static mc_status d_rotate(parser *p, const token *d)
{
    double v[4];
    mc_status s = read_numbers(p, d, 4, v);
    if (s)
        return s;
    mc_transform t;
    if (!mc_transform_rotate(v[0], mc_vec3_make(v[1], v[2], v[3]), &t))
        return fail_pos(p, d->line, d->col, "Rotate: the axis (%g, %g, %g) has no direction",
                        v[1], v[2], v[3]);
    return set_ctm(p, d, &t, false);
}

static mc_status d_look_at(parser *p, const token *d)
{
    double v[9];
    mc_status s = read_numbers(p, d, 9, v);
    if (s)
        return s;
    mc_transform t;
    if (!mc_transform_look_at(mc_vec3_make(v[0], v[1], v[2]), mc_vec3_make(v[3], v[4], v[5]),
                              mc_vec3_make(v[6], v[7], v[8]), &t))
        return fail_pos(p, d->line, d->col,
                        "LookAt: the eye equals the look-at point, or the up vector is zero or "
                        "parallel to the view direction");
    return set_ctm(p, d, &t, false);
}

/* Transform and ConcatTransform: [ 16 numbers ], given column by column (the
 * translation is in elements 13-15), as pbrt reads them (it transposes). */
static mc_status read_matrix(parser *p, const token *d, mc_transform *out)
{
    char dname[64], show[64];
    tok_show(d, dname);
    token t;
    mc_status s = lex(p, &t);
    if (s)
        return s;
    if (t.kind != TOK_OPEN)
        return fail_pos(p, t.line, t.col, "%s takes '[' and 16 numbers, not '%s'", dname,
                        tok_show(&t, show));
    int oline = t.line, ocol = t.col;
    double v[16];
    int n = 0;
    for (;;) {
        if ((s = lex(p, &t)))
            return s;
        if (t.kind == TOK_CLOSE)
            break;
        if (t.kind == TOK_END)
            return fail_pos(p, oline, ocol, "the '[' here is not closed before the end of the file");
        if (!(looks_numeric(&t) || is_nan_or_inf(&t))) {
            if (t.kind == TOK_WORD && !find_directive(&t))
                return fail_pos(p, t.line, t.col, "'%s' is not a number (%s takes 16 numbers)",
                                tok_show(&t, show), dname);
            return fail_pos(p, t.line, t.col,
                            "missing ']': the '[' at %d:%d is not closed before %s", oline,
                            ocol, tok_show(&t, show));
        }
        if (n == 16)
            return fail_pos(p, t.line, t.col, "%s takes 16 numbers, got more", dname);
        if ((s = parse_real(p, &t, &v[n++])))
            return s;
    }
    if (n != 16)
        return fail_pos(p, d->line, d->col, "%s takes 16 numbers, got %d", dname, n);
    mc_transform m;
    for (int i = 0; i < 16; i++)
        m.m[i / 4][i % 4] = v[i];
    *out = mc_transform_transpose(&m);
    if (!mc_transform_is_affine(out))
        return fail_pos(p, d->line, d->col,
                        "%s: projective transforms are not supported (elements 4, 8, 12 and 16 "
                        "must be 0 0 0 1)",
                        dname);
    return MC_OK;
}

static mc_status d_transform(parser *p, const token *d)
{
    mc_transform t;
    mc_status s = read_matrix(p, d, &t);
    return s ? s : set_ctm(p, d, &t, true);
}

static mc_status d_concat_transform(parser *p, const token *d)
{
    mc_transform t;
    mc_status s = read_matrix(p, d, &t);
    return s ? s : set_ctm(p, d, &t, false);
}

static mc_status define_coord_system(parser *p, const char *name, const mc_transform ctm[2])
{
    int k = strmap_get(&p->coord_systems, name);
    if (k < 0) {
        if (p->n_coord >= INT_MAX ||
            !grow((void **)&p->coord_ctms, &p->cap_coord, p->n_coord + 1, sizeof *p->coord_ctms))
            return out_of_memory(p);
        k = (int)p->n_coord++;
        if (!strmap_put(&p->coord_systems, name, k))
            return out_of_memory(p);
    }
    p->coord_ctms[k][0] = ctm[0];
    p->coord_ctms[k][1] = ctm[1];
    return MC_OK;
}

static mc_status d_coordinate_system(parser *p, const token *d)
{
    token n;
    mc_status s = read_string(p, d, "name", &n);
    return s ? s : define_coord_system(p, n.text, p->gs.ctm);
}

static mc_status d_coord_sys_transform(parser *p, const token *d)
{
    token n;
    mc_status s = read_string(p, d, "name", &n);
    if (s)
        return s;
    int k = strmap_get(&p->coord_systems, n.text);
    if (k < 0) {
        char show[64];
        return fail_pos(p, n.line, n.col, "unknown coordinate system \"%s\"", tok_show(&n, show));
    }
    /* as pbrt-v4: both times, whatever ActiveTransform says */
    p->gs.ctm[0] = p->coord_ctms[k][0];
    p->gs.ctm[1] = p->coord_ctms[k][1];
    return MC_OK;
}

static mc_status d_active_transform(parser *p, const token *d)
{
    token a;
    mc_status s = lex(p, &a);
    if (s)
        return s;
    if (tok_is(&a, "StartTime"))
        p->gs.active = ACTIVE_START;
    else if (tok_is(&a, "EndTime"))
        p->gs.active = ACTIVE_END;
    else if (tok_is(&a, "All"))
        p->gs.active = ACTIVE_ALL;
    else if (a.kind == TOK_END)
        return fail_pos(p, d->line, d->col, "ActiveTransform takes StartTime, EndTime or All");
    else {
        char show[64];
        return fail_pos(p, a.line, a.col, "ActiveTransform takes StartTime, EndTime or All, not '%s'",
                        tok_show(&a, show));
    }
    return MC_OK;
}

static mc_status d_transform_times(parser *p, const token *d)
{
    double v[2];
    mc_status s = read_numbers(p, d, 2, v);
    if (s)
        return s;
    if (v[1] < v[0])
        return fail_pos(p, d->line, d->col, "TransformTimes: the end time %g is before the start %g",
                        v[1], v[0]);
    p->scene->time_start = v[0];
    p->scene->time_end = v[1];
    return MC_OK;
}

static mc_status d_reverse_orientation(parser *p, const token *d)
{
    (void)d;
    p->gs.reverse_orientation = !p->gs.reverse_orientation;
    return MC_OK;
}

/* ---------------------------------------------------------------- graphics state */

static mc_status push_state(parser *p, const token *d)
{
    if (p->depth == MAX_ATTRIBUTE_DEPTH)
        return fail_pos(p, d->line, d->col, "AttributeBegin nested more than %d deep",
                        MAX_ATTRIBUTE_DEPTH);
    if (!grow((void **)&p->stack, &p->stack_cap, p->depth + 1, sizeof *p->stack))
        return out_of_memory(p);
    p->gs.file = p->file;
    p->gs.line = d->line;
    p->gs.col = d->col;
    p->stack[p->depth++] = p->gs;
    return MC_OK;
}

static mc_status pop_state(parser *p, const token *d)
{
    char dname[64];
    if (!p->depth)
        return fail_pos(p, d->line, d->col, "%s without a matching AttributeBegin",
                        tok_show(d, dname));
    p->gs = p->stack[--p->depth];
    return MC_OK;
}

static mc_status d_attribute_begin(parser *p, const token *d) { return push_state(p, d); }
static mc_status d_attribute_end(parser *p, const token *d) { return pop_state(p, d); }

static mc_status d_transform_begin(parser *p, const token *d)
{
    warn_pos(p, d->line, d->col,
             "TransformBegin/End are deprecated in pbrt-v4; read as AttributeBegin/End");
    return push_state(p, d);
}

static mc_status d_world_begin(parser *p, const token *d)
{
    if (p->saw_world)
        return fail_pos(p, d->line, d->col, "WorldBegin appears twice");
    p->saw_world = p->in_world = true;
    p->gs.ctm[0] = p->gs.ctm[1] = mc_transform_identity();
    p->gs.active = ACTIVE_ALL;
    return define_coord_system(p, "world", p->gs.ctm);
}

static mc_status d_world_end(parser *p, const token *d)
{
    warn_pos(p, d->line, d->col, "WorldEnd (pbrt-v3) is ignored");
    return MC_OK;
}

/* ---------------------------------------------------------------- options block */

/* Read `"type"` and the parameter list of an entity directive. */
static mc_status read_entity(parser *p, const token *d, token *type)
{
    mc_status s = read_string(p, d, "type", type);
    return s ? s : parse_params(p);
}

static mc_status d_camera(parser *p, const token *d)
{
    token type;
    mc_status s = read_entity(p, d, &type);
    if (s)
        return s;
    char show[64];
    if (p->saw_camera)
        return fail_pos(p, d->line, d->col, "Camera appears twice");
    if (strcmp(type.text, "perspective")) {
        static const char *const known[] = {"orthographic", "realistic", "spherical", NULL};
        for (int i = 0; known[i]; i++)
            if (!strcmp(type.text, known[i]))
                return fail_pos(p, type.line, type.col,
                                "Camera \"%s\" is not supported (only \"perspective\")",
                                type.text);
        return fail_pos(p, type.line, type.col, "unknown camera \"%s\"", tok_show(&type, show));
    }
    p->saw_camera = true;
    mc_camera *c = &p->scene->camera;
    if ((s = get_float_range(p, "fov", 90, 0, 180, OPEN_LO | OPEN_HI, "in (0, 180) degrees",
                             &c->fov_deg)) ||
        (s = get_float_range(p, "lensradius", 0, 0, HUGE_VAL, CLOSED, "at least 0",
                             &c->lens_radius)) ||
        (s = get_float_range(p, "focaldistance", 1e6, 0, HUGE_VAL, OPEN_LO, "positive",
                             &c->focal_distance)) ||
        (s = get_float(p, "shutteropen", 0, false, &c->shutter_open, NULL)) ||
        (s = get_float(p, "shutterclose", 1, false, &c->shutter_close, NULL)))
        return s;
    if (c->shutter_close < c->shutter_open)
        return fail_pos(p, d->line, d->col, "Camera: shutterclose %g is before shutteropen %g",
                        c->shutter_close, c->shutter_open);
    static const param_rule rules[] = {
        {"frameaspectratio", false, "the aspect ratio is the film's"},
        {"screenwindow", false, "the screen window follows from fov and the film"},
        {NULL, false, NULL},
    };
    if ((s = check_unused(p, "Camera \"perspective\"", rules)))
        return s;
    /* the CTM here is camera-from-world at both times (pbrt-v4's Camera) */
    mc_transform w[2];
    for (int i = 0; i < 2; i++)
        if (!mc_transform_inverse(&p->gs.ctm[i], &w[i]))
            return fail_pos(p, d->line, d->col, "Camera: the camera transform is singular");
    c->camera_to_world = w[0];
    c->camera_to_world1 = w[1];
    c->moving = !mc_transform_equal(&w[0], &w[1]);
    return define_coord_system(p, "camera", w);
}

static mc_status d_film(parser *p, const token *d)
{
    token type;
    mc_status s = read_entity(p, d, &type);
    if (s)
        return s;
    char show[64];
    if (!strcmp(type.text, "gbuffer") || !strcmp(type.text, "spectral"))
        warn_pos(p, type.line, type.col, "Film \"%s\" is read as Film \"rgb\"", type.text);
    else if (strcmp(type.text, "rgb"))
        return fail_pos(p, type.line, type.col, "unknown film \"%s\" (pbrt-v4 has \"rgb\")",
                        tok_show(&type, show));
    mc_scene *sc = p->scene;
    const param *fq;
    const char *filename;
    if ((s = get_int(p, "xresolution", 1280, 1, MAX_RESOLUTION, "in [1, 16384]", &sc->xres)) ||
        (s = get_int(p, "yresolution", 720, 1, MAX_RESOLUTION, "in [1, 16384]", &sc->yres)) ||
        (s = get_string(p, "filename", &filename, &fq)))
        return s;
    if (filename) {
        free(sc->film_filename);
        if (!(sc->film_filename = strdup(filename)))
            return out_of_memory(p);
    }
    static const param_rule rules[] = {
        {"cropwindow", true, "the whole image is rendered"},
        {"pixelbounds", true, "the whole image is rendered"},
        {"diagonal", true, "it only matters to the realistic camera"},
        {"iso", true, "no sensor exposure scaling"},
        {"whitebalance", true, "no white balance"},
        {"sensor", true, "colors are linear sRGB"},
        {"savefp16", true, "outputs are float"},
        {"writefp16", true, "outputs are float"},
        {"maxcomponentvalue", true, "samples are not clamped"},
        {NULL, false, NULL},
    };
    return check_unused(p, "Film", rules);
}

static mc_status d_sampler(parser *p, const token *d)
{
    token type;
    mc_status s = read_entity(p, d, &type);
    if (s)
        return s;
    static const char *const known[] = {"halton", "independent", "paddedsobol", "pmj02bn",
                                        "sobol", "stratified", "zsobol", NULL};
    int k = 0;
    while (known[k] && strcmp(known[k], type.text))
        k++;
    char show[64];
    if (!known[k])
        return fail_pos(p, type.line, type.col, "unknown sampler \"%s\"", tok_show(&type, show));
    int *spp = &p->scene->pixel_samples;
    if (!strcmp(type.text, "stratified")) {
        int xs, ys;
        bool jitter;
        if ((s = get_int(p, "xsamples", 4, 1, 4096, "in [1, 4096]", &xs)) ||
            (s = get_int(p, "ysamples", 4, 1, 4096, "in [1, 4096]", &ys)) ||
            (s = get_bool(p, "jitter", true, &jitter)))
            return s;
        *spp = xs * ys;
    } else if ((s = get_int(p, "pixelsamples", 16, 1, MAX_PIXEL_SAMPLES, "in [1, 16777216]",
                            spp))) {
        return s;
    }
    /* "independent" is what an estimator does by default: nothing is lost */
    if (strcmp(type.text, "independent"))
        warn_pos(p, type.line, type.col,
                 "Sampler \"%s\": the sampler type is ignored (mcvar's estimators place the "
                 "samples); its sample count is the default spp",
                 type.text);
    static const param_rule rules[] = {
        {"seed", true, "mcvar seeds its replicates"},
        {"randomization", true, "mcvar's estimators place the samples"},
        {NULL, false, NULL},
    };
    return check_unused(p, "Sampler", rules);
}

static mc_status d_pixel_filter(parser *p, const token *d)
{
    token type;
    mc_status s = read_entity(p, d, &type);
    if (s)
        return s;
    mc_filter *f = &p->scene->filter;
    double r_def;
    char show[64];
    if (!strcmp(type.text, "box")) {
        f->kind = MC_FILTER_BOX;
        r_def = 0.5;
    } else if (!strcmp(type.text, "gaussian")) {
        f->kind = MC_FILTER_GAUSSIAN;
        r_def = 1.5;
    } else if (!strcmp(type.text, "mitchell")) {
        f->kind = MC_FILTER_MITCHELL;
        r_def = 2;
    } else if (!strcmp(type.text, "triangle") || !strcmp(type.text, "sinc")) {
        return fail_pos(p, type.line, type.col,
                        "PixelFilter \"%s\" is not supported (box, gaussian, mitchell)", type.text);
    } else {
        return fail_pos(p, type.line, type.col, "unknown pixel filter \"%s\"",
                        tok_show(&type, show));
    }
    /* pbrt-v4 takes a box of radius 0 (every sample at the pixel centre); the
     * other filters need a support to integrate over. */
    int open = f->kind == MC_FILTER_BOX ? CLOSED : OPEN_LO;
    const char *range = f->kind == MC_FILTER_BOX ? "in [0, 64]" : "in (0, 64]";
    if ((s = get_float_range(p, "xradius", r_def, 0, 64, open, range, &f->radius[0])) ||
        (s = get_float_range(p, "yradius", r_def, 0, 64, open, range, &f->radius[1])))
        return s;
    f->sigma = 0.5;
    f->b = f->c = 1.0 / 3.0;
    if (f->kind == MC_FILTER_GAUSSIAN &&
        (s = get_float_range(p, "sigma", 0.5, 0, HUGE_VAL, OPEN_LO, "positive", &f->sigma)))
        return s;
    if (f->kind == MC_FILTER_MITCHELL &&
        ((s = get_float(p, "B", 1.0 / 3.0, false, &f->b, NULL)) ||
         (s = get_float(p, "C", 1.0 / 3.0, false, &f->c, NULL))))
        return s;
    snprintf(show, sizeof show, "PixelFilter \"%s\"", type.text);
    return check_unused(p, show, NULL);
}

/* A directive that is read and ignored with a warning naming it. */
static mc_status ignore_entity(parser *p, const token *d, const char *why)
{
    token type;
    mc_status s = read_entity(p, d, &type);
    if (s)
        return s;
    char dname[64], show[64];
    warn_pos(p, d->line, d->col, "%s \"%s\" is ignored (%s)", tok_show(d, dname),
             tok_show(&type, show), why);
    return MC_OK;
}

static mc_status d_integrator(parser *p, const token *d)
{
    return ignore_entity(p, d, "mcvar computes direct lighting with its own estimators");
}

static mc_status d_accelerator(parser *p, const token *d)
{
    return ignore_entity(p, d, "ray queries use Embree");
}

static mc_status d_make_named_medium(parser *p, const token *d)
{
    return ignore_entity(p, d, "participating media are not supported; the scene is in vacuum");
}

static mc_status d_color_space(parser *p, const token *d)
{
    token n;
    mc_status s = read_string(p, d, "name", &n);
    if (s)
        return s;
    if (strcmp(n.text, "srgb")) {
        char show[64];
        warn_pos(p, n.line, n.col, "ColorSpace \"%s\" is ignored (colors are linear sRGB)",
                 tok_show(&n, show));
    }
    return MC_OK;
}

static mc_status d_option(parser *p, const token *d)
{
    token n, v;
    mc_status s = read_string(p, d, "option name", &n);
    if (s || (s = lex(p, &v)))
        return s;
    char show[64];
    if (v.kind != TOK_WORD && v.kind != TOK_STRING)
        return fail_pos(p, v.line, v.col, "Option \"%s\" needs a value", tok_show(&n, show));
    warn_pos(p, d->line, d->col, "Option \"%s\" is ignored", tok_show(&n, show));
    return MC_OK;
}

static mc_status d_medium_interface(parser *p, const token *d)
{
    token a, b;
    mc_status s = read_string(p, d, "medium name", &a);
    if (s || (s = peek(p, &b)))
        return s;
    bool named = a.len > 0;
    if (b.kind == TOK_STRING) {
        lex(p, &b);
        named = named || b.len > 0;
    }
    if (named)
        warn_pos(p, d->line, d->col,
                 "MediumInterface is ignored (participating media are not supported)");
    return MC_OK;
}

/* ---------------------------------------------------------------- textures */

static mc_status d_texture(parser *p, const token *d)
{
    token name, type, klass;
    mc_status s;
    char show[64];
    if ((s = read_string(p, d, "texture name", &name)) ||
        (s = read_string(p, d, "texture type (\"float\" or \"spectrum\")", &type)) ||
        (s = read_string(p, d, "texture class", &klass)) || (s = parse_params(p)))
        return s;
    bool is_float = !strcmp(type.text, "float");
    if (!is_float && strcmp(type.text, "spectrum"))
        return fail_pos(p, type.line, type.col,
                        "Texture type must be \"float\" or \"spectrum\", not \"%s\"",
                        tok_show(&type, show));
    if (strmap_get(&p->textures, name.text) >= 0)
        return fail_pos(p, name.line, name.col, "Texture \"%s\" is defined twice",
                        tok_show(&name, show));
    texture tx = {0};
    tx.is_float = is_float;
    tx.constant = !strcmp(klass.text, "constant");
    if (tx.constant) {
        static const double one[3] = {1, 1, 1};
        if (is_float) {
            if ((s = get_float(p, "value", 1, false, &tx.value[0], NULL)))
                return s;
            tx.value[1] = tx.value[2] = tx.value[0];
        } else if ((s = get_rgb(p, "value", one, SPEC_UNBOUNDED, false, tx.value, NULL))) {
            return s;
        }
        if ((s = check_unused(p, "Texture \"constant\"", NULL)))
            return s;
    } else {
        warn_pos(p, klass.line, klass.col,
                 "Texture \"%s\" (\"%s\") is not supported: only constant textures are; a "
                 "material that uses it is an error",
                 tok_show(&name, show), klass.text);
    }
    if (!(tx.klass = strdup(klass.text)))
        return out_of_memory(p);
    if (p->n_texs >= INT_MAX ||
        !grow((void **)&p->texs, &p->cap_texs, p->n_texs + 1, sizeof *p->texs)) {
        free(tx.klass);
        return out_of_memory(p);
    }
    p->texs[p->n_texs] = tx;
    if (!strmap_put(&p->textures, name.text, (int)p->n_texs)) {
        free(tx.klass);
        return out_of_memory(p);
    }
    p->n_texs++;
    return MC_OK;
}

/* The value of a "texture NAME" parameter: constant textures only. */
static mc_status texture_value(parser *p, const param *q, bool want_float, double out[3])
{
    char show[64];
    snprintf(show, sizeof show, "%.40s", q->strs[0]);
    int k = strmap_get(&p->textures, q->strs[0]);
    if (k < 0)
        return fail_pos(p, q->vline, q->vcol, "undefined texture \"%s\"", show);
    const texture *tx = &p->texs[k];
    if (!tx->constant)
        return fail_pos(p, q->vline, q->vcol,
                        "texture \"%s\" (\"%s\") is not supported (only constant textures)", show,
                        tx->klass);
    if (tx->is_float != want_float)
        return fail_pos(p, q->vline, q->vcol, "texture \"%s\" is a %s texture; '%s' needs a %s one",
                        show, tx->is_float ? "float" : "spectrum", q->name,
                        want_float ? "float" : "spectrum");
    memcpy(out, tx->value, 3 * sizeof *out);
    return MC_OK;
}

/* ---------------------------------------------------------------- materials */

/* Phong exponent of a Trowbridge-Reitz alpha (scene.h, scenes/README.md). */
static double phong_exponent_from_alpha(double alpha)
{
    if (!(alpha > 0))
        return MC_PHONG_MAX_EXPONENT;
    double n = (1.0 / (alpha * alpha) - 1.0) / 2.0; /* (2 / alpha^2 - 2) / 4 */
    return mc_clamp(n, 0, MC_PHONG_MAX_EXPONENT);
}

double mc_phong_exponent_from_roughness(double roughness, bool remap)
{
    double r = roughness > 0 ? roughness : 0;
    return phong_exponent_from_alpha(remap ? sqrt(r) : r);
}

/* The roughness parameters of conductor and coateddiffuse, as one exponent. */
static mc_status glossy_exponent(parser *p, const token *type, double *exponent)
{
    double r, u, v;
    bool remap;
    const param *qu, *qv;
    mc_status s;
    if ((s = get_float(p, "roughness", 0, true, &r, NULL)) ||
        (s = get_float(p, "uroughness", r, true, &u, &qu)) ||
        (s = get_float(p, "vroughness", r, true, &v, &qv)) ||
        (s = get_bool(p, "remaproughness", true, &remap)))
        return s;
    if (u < 0 || v < 0)
        return fail_pos(p, type->line, type->col, "Material \"%s\": roughness must be at least 0",
                        type->text);
    double au = remap ? sqrt(u) : u, av = remap ? sqrt(v) : v;
    if (au != av)
        warn_pos(p, type->line, type->col,
                 "Material \"%s\": anisotropic roughness is approximated by the isotropic "
                 "alpha = sqrt(alpha_u alpha_v)",
                 type->text);
    double alpha = sqrt(au * av);
    *exponent = phong_exponent_from_alpha(alpha);
    warn_pos(p, type->line, type->col,
             "Material \"%s\" is approximated by a normalized Phong lobe (roughness to exponent "
             "as in scenes/README.md)",
             type->text);
    if (phong_exponent_from_alpha(alpha) >= MC_PHONG_MAX_EXPONENT)
        warn_pos(p, type->line, type->col,
                 "Material \"%s\": roughness %g is (nearly) a perfect mirror; its Phong exponent "
                 "is capped at %g",
                 type->text, sqrt(u * v), MC_PHONG_MAX_EXPONENT);
    return MC_OK;
}

static const param_rule material_rules[] = {
    {"displacement", false, "no displacement mapping"},
    {"normalmap", false, "no normal maps"},
    {NULL, false, NULL},
};

/* Build a material from type and the current parameter list. */
static mc_status make_material(parser *p, const token *type, const char *type_name,
                               mc_material *m)
{
    static const double half[3] = {0.5, 0.5, 0.5};
    mc_status s;
    char what[96];
    memset(m, 0, sizeof *m);
    snprintf(what, sizeof what, "Material \"%.40s\"", type_name);
    if (!strcmp(type_name, "diffuse")) {
        m->kind = MC_MATERIAL_DIFFUSE;
        m->source = "diffuse";
        if ((s = get_rgb(p, "reflectance", half, SPEC_ALBEDO, true, m->kd, NULL)))
            return s;
        return check_unused(p, what, material_rules);
    }
    if (!strcmp(type_name, "conductor")) {
        m->kind = MC_MATERIAL_PHONG;
        m->source = "conductor";
        static const double cu_eta[3] = {0.27105, 0.67693, 1.31640};
        static const double cu_k[3] = {3.60920, 2.62480, 2.29210};
        double eta[3], k[3], refl[3];
        bool has_eta, has_k, has_refl;
        if ((s = get_rgb(p, "eta", cu_eta, SPEC_UNBOUNDED, true, eta, &has_eta)) ||
            (s = get_rgb(p, "k", cu_k, SPEC_UNBOUNDED, true, k, &has_k)) ||
            (s = get_rgb(p, "reflectance", half, SPEC_ALBEDO, true, refl, &has_refl)))
            return s;
        if (has_refl && (has_eta || has_k))
            return fail_pos(p, type->line, type->col,
                            "Material \"conductor\": give either \"reflectance\" or \"eta\" and "
                            "\"k\", not both");
        for (int c = 0; c < 3; c++) {
            /* the Fresnel reflectance at normal incidence of a conductor */
            double f0 = ((eta[c] - 1) * (eta[c] - 1) + k[c] * k[c]) /
                        ((eta[c] + 1) * (eta[c] + 1) + k[c] * k[c]);
            m->ks[c] = has_refl ? refl[c] : f0;
        }
        if ((s = glossy_exponent(p, type, &m->exponent)))
            return s;
        return check_unused(p, what, material_rules);
    }
    if (!strcmp(type_name, "coateddiffuse")) {
        m->kind = MC_MATERIAL_PHONG;
        m->source = "coateddiffuse";
        double refl[3], eta, unused;
        const param *qa;
        if ((s = get_rgb(p, "reflectance", half, SPEC_ALBEDO, true, refl, NULL)) ||
            (s = get_float(p, "eta", 1.5, false, &eta, NULL)))
            return s;
        if (!(eta > 0))
            return fail_pos(p, type->line, type->col, "Material \"coateddiffuse\": eta must be positive");
        /* the coat reflects F0 of a dielectric at normal incidence; the base sees
         * what the coat lets through */
        double f0 = (eta - 1) * (eta - 1) / ((eta + 1) * (eta + 1));
        for (int c = 0; c < 3; c++) {
            m->ks[c] = f0;
            m->kd[c] = (1 - f0) * refl[c];
        }
        if ((s = glossy_exponent(p, type, &m->exponent)))
            return s;
        /* the medium between coat and base: absorbed in the approximation */
        static const double zero[3] = {0, 0, 0};
        double albedo[3];
        bool has_albedo;
        if ((s = get_rgb(p, "albedo", zero, SPEC_ALBEDO, true, albedo, &has_albedo)) ||
            (s = get_float(p, "thickness", 0.01, true, &unused, &qa)) ||
            (s = get_float(p, "g", 0, true, &unused, NULL)))
            return s;
        if (has_albedo && (albedo[0] > 0 || albedo[1] > 0 || albedo[2] > 0))
            warn_pos(p, type->line, type->col,
                     "Material \"coateddiffuse\": the albedo of the layer between coat and base "
                     "is ignored (taken as 0)");
        static const param_rule rules[] = {
            {"maxdepth", true, "the Phong approximation has no random walk"},
            {"nsamples", true, "the Phong approximation has no random walk"},
            {"displacement", false, "no displacement mapping"},
            {"normalmap", false, "no normal maps"},
            {NULL, false, NULL},
        };
        return check_unused(p, what, rules);
    }
    static const char *const unsupported[] = {
        "dielectric", "thindielectric", "diffusetransmission", "coatedconductor", "measured",
        "mix",        "hair",           "subsurface",          "interface",       NULL,
    };
    for (int i = 0; unsupported[i]; i++)
        if (!strcmp(type_name, unsupported[i]))
            return fail_pos(p, type->line, type->col,
                            "Material \"%s\" is not supported (direct lighting supports "
                            "diffuse, conductor and coateddiffuse)",
                            type_name);
    char show[64];
    snprintf(show, sizeof show, "%.40s", type_name);
    return fail_pos(p, type->line, type->col, "unknown material \"%s\"", show);
}

static mc_status add_material(parser *p, const mc_material *m, int *index)
{
    mc_scene *sc = p->scene;
    if (sc->n_materials >= INT_MAX ||
        !grow((void **)&sc->materials, &p->cap_materials, sc->n_materials + 1,
              sizeof *sc->materials))
        return out_of_memory(p);
    sc->materials[sc->n_materials] = *m;
    *index = (int)sc->n_materials++;
    return MC_OK;
}

static mc_status d_material(parser *p, const token *d)
{
    token type;
    mc_material m;
    int index;
    mc_status s = read_entity(p, d, &type);
    if (s || (s = make_material(p, &type, type.text, &m)) || (s = add_material(p, &m, &index)))
        return s;
    p->gs.material = index;
    return MC_OK;
}

static mc_status d_make_named_material(parser *p, const token *d)
{
    token name;
    mc_status s = read_string(p, d, "material name", &name);
    if (s || (s = parse_params(p)))
        return s;
    char show[64];
    if (strmap_get(&p->named_materials, name.text) >= 0)
        return fail_pos(p, name.line, name.col, "named material \"%s\" is defined twice",
                        tok_show(&name, show));
    const char *type;
    const param *tq;
    if ((s = get_string(p, "type", &type, &tq)))
        return s;
    if (!type)
        return fail_pos(p, d->line, d->col,
                        "MakeNamedMaterial \"%s\" needs a \"string type\" parameter",
                        tok_show(&name, show));
    token type_tok = {TOK_STRING, type, strlen(type), tq->vline, tq->vcol};
    mc_material m;
    int index;
    if ((s = make_material(p, &type_tok, type, &m)))
        return s;
    if (!(m.name = strdup(name.text)))
        return out_of_memory(p);
    if ((s = add_material(p, &m, &index))) {
        free(m.name);
        return s;
    }
    if (!strmap_put(&p->named_materials, name.text, index))
        return out_of_memory(p);
    return MC_OK;
}

static mc_status d_named_material(parser *p, const token *d)
{
    token name;
    mc_status s = read_string(p, d, "material name", &name);
    if (s)
        return s;
    int k = strmap_get(&p->named_materials, name.text);
    if (k < 0) {
        char show[64];
        return fail_pos(p, name.line, name.col, "unknown named material \"%s\"",
                        tok_show(&name, show));
    }
    p->gs.material = k;
    return MC_OK;
}

/* ---------------------------------------------------------------- lights */

static mc_status d_light_source(parser *p, const token *d)
{
    token type;
    mc_status s = read_entity(p, d, &type);
    if (s)
        return s;
    char show[64];
    if (strcmp(type.text, "point")) {
        static const char *const known[] = {"spot", "goniometric", "projection", "distant",
                                            "infinite", NULL};
        for (int i = 0; known[i]; i++)
            if (!strcmp(type.text, known[i]))
                return fail_pos(p, type.line, type.col,
                                "LightSource \"%s\" is not supported (point lights and "
                                "AreaLightSource \"diffuse\" are)",
                                type.text);
        return fail_pos(p, type.line, type.col, "unknown light \"%s\"", tok_show(&type, show));
    }
    static const double one[3] = {1, 1, 1};
    double I[3], scale, power;
    mc_vec3 from;
    const param *pq;
    if ((s = get_rgb(p, "I", one, SPEC_ILLUMINANT, false, I, NULL)) ||
        (s = get_float_range(p, "scale", 1, 0, HUGE_VAL, CLOSED, "at least 0", &scale)) ||
        (s = get_float(p, "power", -1, false, &power, &pq)) ||
        (s = get_point3(p, "from", mc_vec3_make(0, 0, 0), &from)) ||
        (s = check_unused(p, "LightSource \"point\"", NULL)))
        return s;
    /* pbrt-v4: "power" > 0 sets the radiant intensity to power / (4 pi) of the
     * rgb color (whose illuminant is normalized to 1) */
    if (power > 0)
        scale *= power / (4 * M_PI);
    if (!mc_transform_equal(&p->gs.ctm[0], &p->gs.ctm[1]))
        warn_pos(p, d->line, d->col,
                 "a moving point light is not supported; its start-time transform is used");
    mc_scene *sc = p->scene;
    if (!grow((void **)&sc->point_lights, &p->cap_point_lights, sc->n_point_lights + 1,
              sizeof *sc->point_lights))
        return out_of_memory(p);
    mc_point_light *l = &sc->point_lights[sc->n_point_lights];
    l->position = mc_transform_point(&p->gs.ctm[0], from);
    if (!isfinite(l->position.x) || !isfinite(l->position.y) || !isfinite(l->position.z))
        return fail_pos(p, d->line, d->col, "the point light's position overflows");
    for (int c = 0; c < 3; c++) {
        l->I[c] = I[c] * scale;
        if (!isfinite(l->I[c]))
            return fail_pos(p, d->line, d->col, "the point light's intensity overflows");
    }
    sc->n_point_lights++;
    return MC_OK;
}

static mc_status d_area_light_source(parser *p, const token *d)
{
    token type;
    mc_status s = read_entity(p, d, &type);
    if (s)
        return s;
    char show[64];
    if (strcmp(type.text, "diffuse"))
        return fail_pos(p, type.line, type.col, "unknown area light \"%s\" (pbrt-v4 has \"diffuse\")",
                        tok_show(&type, show));
    static const double one[3] = {1, 1, 1};
    area_light_state a = {true, {0, 0, 0}, false};
    double scale;
    if ((s = get_rgb(p, "L", one, SPEC_ILLUMINANT, false, a.L, NULL)) ||
        (s = get_float_range(p, "scale", 1, 0, HUGE_VAL, CLOSED, "at least 0", &scale)) ||
        (s = get_bool(p, "twosided", false, &a.twosided)))
        return s;
    static const param_rule rules[] = {
        {"power", false, "give the radiance L instead"},
        {"filename", false, "no image textures"},
        {NULL, false, NULL},
    };
    if ((s = check_unused(p, "AreaLightSource \"diffuse\"", rules)))
        return s;
    for (int c = 0; c < 3; c++) {
        a.L[c] *= scale;
        if (!isfinite(a.L[c]))
            return fail_pos(p, d->line, d->col, "the area light's radiance overflows");
    }
    p->gs.area = a;
    return MC_OK;
}

/* ---------------------------------------------------------------- shapes */

static int shape_material(parser *p)
{
    if (p->gs.material >= 0)
        return p->gs.material;
    if (p->default_material < 0) {
        /* pbrt's default: diffuse with reflectance 0.5 */
        mc_material m = {MC_MATERIAL_DIFFUSE, {0.5, 0.5, 0.5}, {0, 0, 0}, 0, "diffuse", NULL};
        int index;
        if (add_material(p, &m, &index))
            return -1;
        p->default_material = index;
    }
    return p->default_material;
}

/* Append the shape (whose arrays the scene takes over) with the current
 * material and area light. */
static mc_status add_shape(parser *p, const token *d, mc_shape *sh)
{
    mc_scene *sc = p->scene;
    sh->material = shape_material(p);
    sh->area_light = -1;
    sh->file = p->file;
    sh->line = d->line;
    sh->column = d->col;
    if (sh->material < 0 || sc->n_shapes >= INT_MAX ||
        !grow((void **)&sc->shapes, &p->cap_shapes, sc->n_shapes + 1, sizeof *sc->shapes)) {
        free(sh->p0);
        free(sh->p1);
        free(sh->n0);
        free(sh->n1);
        free(sh->indices);
        return out_of_memory(p);
    }
    sc->shapes[sc->n_shapes++] = *sh;
    if (!p->gs.area.on)
        return MC_OK;
    if (sh->moving)
        return fail_pos(p, d->line, d->col, "an area light on a moving shape is not supported");
    if (!grow((void **)&sc->area_lights, &p->cap_area_lights, sc->n_area_lights + 1,
              sizeof *sc->area_lights))
        return out_of_memory(p);
    mc_area_light *l = &sc->area_lights[sc->n_area_lights];
    memcpy(l->L, p->gs.area.L, sizeof l->L);
    l->twosided = p->gs.area.twosided;
    l->shape = (int)sc->n_shapes - 1;
    sc->shapes[sc->n_shapes - 1].area_light = (int)sc->n_area_lights++;
    return MC_OK;
}

/* The transforms of the current shape: both poses and their inverses. */
static mc_status shape_transforms(parser *p, const token *d, mc_transform inv[2], bool *moving)
{
    for (int i = 0; i < 2; i++)
        if (fabs(mc_transform_det3(&p->gs.ctm[i])) == 0 ||
            !mc_transform_inverse(&p->gs.ctm[i], &inv[i]))
            return fail_pos(p, d->line, d->col, "the shape's transform is singular (a zero scale?)");
    *moving = !mc_transform_equal(&p->gs.ctm[0], &p->gs.ctm[1]);
    return MC_OK;
}

static bool vec_finite(mc_vec3 v) { return isfinite(v.x) && isfinite(v.y) && isfinite(v.z); }

/* A mesh in object space (P: 3 nv numbers, tri: 3 nt indices below nv, N: 3
 * nv numbers or NULL) to world space, appended to the scene. tri is taken
 * over (freed here on failure too). */
static mc_status add_mesh(parser *p, const token *d, const double *P, size_t nv, uint32_t *tri,
                          size_t nt, const double *N)
{
    mc_shape sh = {0};
    sh.kind = MC_SHAPE_MESH;
    sh.indices = tri;
    sh.n_vertices = nv;
    sh.n_triangles = nt;
    mc_transform inv[2];
    mc_status s = shape_transforms(p, d, inv, &sh.moving);
    size_t bytes = mul_size(nv, 3 * sizeof(double));
    if (s) {
        free(tri);
        return s;
    }
    int poses = sh.moving ? 2 : 1;
    double *pos[2] = {NULL, NULL}, *nrm[2] = {NULL, NULL};
    for (int k = 0; k < poses; k++) {
        pos[k] = bytes ? malloc(bytes) : NULL;
        nrm[k] = N && bytes ? malloc(bytes) : NULL;
    }
    sh.p0 = pos[0];
    sh.p1 = pos[1];
    sh.n0 = nrm[0];
    sh.n1 = nrm[1];
    bool oom = !bytes;
    for (int k = 0; k < poses; k++)
        oom = oom || !pos[k] || (N && !nrm[k]);
    if (oom) {
        free(pos[0]), free(pos[1]), free(nrm[0]), free(nrm[1]), free(tri);
        return out_of_memory(p);
    }
    const char *bad = NULL;
    for (int k = 0; k < poses && !bad; k++)
        for (size_t i = 0; i < nv; i++) {
            mc_vec3 w = mc_transform_point(&p->gs.ctm[k],
                                           mc_vec3_make(P[3 * i], P[3 * i + 1], P[3 * i + 2]));
            if (!vec_finite(w)) {
                bad = "a vertex position overflows after the transform";
                break;
            }
            pos[k][3 * i] = w.x, pos[k][3 * i + 1] = w.y, pos[k][3 * i + 2] = w.z;
            if (N) {
                /* pbrt-v4 (TriangleMesh): normals by the inverse transpose, negated
                 * under ReverseOrientation; the front then follows them */
                mc_vec3 n = mc_transform_normal(
                    &inv[k], mc_vec3_make(N[3 * i], N[3 * i + 1], N[3 * i + 2]));
                n = mc_vec3_normalize(n);
                if (!vec_finite(n)) {
                    bad = "a normal overflows after the transform";
                    break;
                }
                if (p->gs.reverse_orientation)
                    n = mc_vec3_neg(n);
                nrm[k][3 * i] = n.x, nrm[k][3 * i + 1] = n.y, nrm[k][3 * i + 2] = n.z;
            }
        }
    if (!bad)
        for (size_t t = 0; t < nt && !bad; t++) {
            mc_vec3 v[3];
            for (int j = 0; j < 3; j++) {
                uint32_t i = tri[3 * t + j];
                v[j] = mc_vec3_make(pos[0][3 * i], pos[0][3 * i + 1], pos[0][3 * i + 2]);
            }
            mc_vec3 c = mc_vec3_cross(mc_vec3_sub(v[1], v[0]), mc_vec3_sub(v[2], v[0]));
            if (!vec_finite(c))
                bad = "a triangle's size overflows after the transform";
        }
    if (bad) {
        free(pos[0]), free(pos[1]), free(nrm[0]), free(nrm[1]), free(tri);
        return fail_pos(p, d->line, d->col, "%s", bad);
    }
    /* pbrt's flipNormal: ReverseOrientation xor a handedness swap, for meshes
     * without normals; with normals the stored (already negated) normals rule */
    sh.reverse_orientation =
        !N && (p->gs.reverse_orientation != (mc_transform_det3(&p->gs.ctm[0]) < 0));
    return add_shape(p, d, &sh);
}

static const param_rule mesh_rules[] = {
    {"uv", true, "no textures"},
    {"S", true, "no anisotropic shading"},
    {"faceIndices", true, "no per-face textures"},
    {"emissionfilename", false, "no image textures on lights"},
    {NULL, false, NULL},
};

/* "float alpha" 1 (pbrt's default) is fine; cut-outs are not. */
static mc_status check_alpha(parser *p)
{
    param *q = find_param(p, "alpha");
    if (!q)
        return MC_OK;
    if (q->type == PT_FLOAT && param_count(q) == 1 && q->nums[0] == 1)
        return MC_OK;
    return fail_pos(p, q->line, q->col, "alpha cut-outs (\"%s alpha\") are not supported",
                    q->type_name);
}

/* The indices of a mesh: integers in [0, nv), a multiple of per (3 or 4);
 * absent when there is exactly one polygon. Caller frees *out. */
static mc_status mesh_indices(parser *p, const token *d, const char *what, size_t nv, int per,
                              uint32_t **out, size_t *count)
{
    const param *q;
    mc_status s = get_array(p, "indices", PT_INT, PT_INT, "integer", &q);
    if (s)
        return s;
    *out = NULL;
    size_t n = q ? q->n_nums : (size_t)per;
    if (!q && nv != (size_t)per)
        return fail_pos(p, d->line, d->col, "%s needs \"integer indices\" (it has %zu vertices)",
                        what, nv);
    if (!n || n % (size_t)per)
        return fail_pos(p, q->line, q->col, "\"integer indices\" has %zu values; %s needs a "
                                            "positive multiple of %d",
                        n, what, per);
    uint32_t *idx = mul_size(n, sizeof *idx) ? malloc(n * sizeof *idx) : NULL;
    if (!idx)
        return out_of_memory(p);
    for (size_t i = 0; i < n; i++) {
        double v = q ? q->nums[i] : (double)i;
        if (v < 0 || v >= (double)nv) {
            free(idx);
            return fail_pos(p, q->line, q->col,
                            "\"integer indices\": entry %zu is %.0f, past the vertices [0, %zu)",
                            i + 1, v, nv);
        }
        idx[i] = (uint32_t)v;
    }
    *out = idx;
    *count = n;
    return MC_OK;
}

/* trianglemesh, bilinearmesh and loopsubdiv. */
static mc_status shape_mesh(parser *p, const token *d, const token *type)
{
    const char *what = type->text;
    bool bilinear = !strcmp(what, "bilinearmesh"), loop = !strcmp(what, "loopsubdiv");
    const param *qp, *qn;
    mc_status s;
    char name[64];
    snprintf(name, sizeof name, "Shape \"%s\"", what);
    if ((s = get_array(p, "P", PT_POINT3, PT_POINT3, "point3", &qp)))
        return s;
    if (!qp || !qp->n_nums)
        return fail_pos(p, d->line, d->col, "%s needs vertices \"point3 P\"", name);
    size_t nv = qp->n_nums / 3;
    if (nv > UINT32_MAX)
        return fail_pos(p, qp->line, qp->col, "too many vertices");
    if ((s = get_array(p, "N", PT_NORMAL3, PT_NORMAL3, "normal", &qn)))
        return s;
    if (qn && qn->n_nums != qp->n_nums)
        return fail_pos(p, qn->line, qn->col, "\"normal N\" has %zu normals for %zu vertices",
                        qn->n_nums / 3, nv);
    if (loop && qn)
        return fail_pos(p, qn->line, qn->col, "Shape \"loopsubdiv\" has no parameter \"normal N\"");
    uint32_t *idx;
    size_t n_idx = 0;
    if ((s = mesh_indices(p, d, name, nv, bilinear ? 4 : 3, &idx, &n_idx)))
        return s;
    if (loop) {
        int levels;
        if ((s = get_int(p, "levels", 3, 0, 64, "in [0, 64]", &levels))) {
            free(idx);
            return s;
        }
        warn_pos(p, type->line, type->col,
                 "Shape \"loopsubdiv\" is rendered as its control mesh (no subdivision)");
    }
    const param *quv;
    if ((s = get_array(p, "uv", PT_POINT2, PT_POINT2, "point2", &quv)) || (s = check_alpha(p)) ||
        (s = check_unused(p, name, mesh_rules))) {
        free(idx);
        return s;
    }
    if (quv && quv->n_nums / 2 != nv) {
        free(idx);
        return fail_pos(p, quv->line, quv->col, "\"point2 uv\" has %zu values for %zu vertices",
                        quv->n_nums / 2, nv);
    }
    if (quv)
        warn_pos(p, quv->line, quv->col, "%s: parameter \"uv\" is ignored (no textures)", name);
    size_t nt = n_idx / 3;
    if (bilinear) {
        /* each patch (p00, p10, p01, p11) as the triangles (p00, p10, p11) and
         * (p00, p11, p01), which keep pbrt's normal dpdu x dpdv */
        size_t np = n_idx / 4;
        nt = 2 * np;
        uint32_t *tri = mul_size(nt, 3 * sizeof *tri) ? malloc(nt * 3 * sizeof *tri) : NULL;
        if (!tri) {
            free(idx);
            return out_of_memory(p);
        }
        bool planar = true;
        for (size_t k = 0; k < np; k++) {
            const uint32_t *q = idx + 4 * k;
            uint32_t t6[6] = {q[0], q[1], q[3], q[0], q[3], q[2]};
            memcpy(tri + 6 * k, t6, sizeof t6);
            mc_vec3 v[4];
            for (int j = 0; j < 4; j++)
                v[j] = mc_vec3_make(qp->nums[3 * q[j]], qp->nums[3 * q[j] + 1],
                                    qp->nums[3 * q[j] + 2]);
            mc_vec3 n = mc_vec3_cross(mc_vec3_sub(v[1], v[0]), mc_vec3_sub(v[2], v[0]));
            double size = mc_vec3_length(mc_vec3_sub(v[3], v[0]));
            double off = fabs(mc_vec3_dot(mc_vec3_normalize(n), mc_vec3_sub(v[3], v[0])));
            if (off > 1e-9 * size)
                planar = false;
        }
        free(idx);
        idx = tri;
        if (!planar)
            warn_pos(p, type->line, type->col,
                     "Shape \"bilinearmesh\": non-planar patches are approximated by two "
                     "triangles each");
    }
    return add_mesh(p, d, qp->nums, nv, idx, nt, qn ? qn->nums : NULL);
}

/* The uniform scale of the linear part, or -1 when it is not a similarity
 * (rotation, uniform scale, possibly a mirror) on the axes in mask. */
static double similarity_scale(const mc_transform *t, int axes)
{
    mc_vec3 c[3];
    for (int j = 0; j < 3; j++)
        c[j] = mc_vec3_make(t->m[0][j], t->m[1][j], t->m[2][j]);
    double s = mc_vec3_length(c[0]);
    const double tol = 1e-9;
    for (int j = 1; j < axes; j++)
        if (fabs(mc_vec3_length(c[j]) - s) > tol * s)
            return -1;
    for (int i = 0; i < axes; i++)
        for (int j = i + 1; j < axes; j++)
            if (fabs(mc_vec3_dot(c[i], c[j])) > tol * s * s)
                return -1;
    return s;
}

static mc_status shape_quadric(parser *p, const token *d, const token *type)
{
    bool sphere = !strcmp(type->text, "sphere");
    mc_status s;
    double radius, phimax, height = 0, inner = 0, zmin = -1, zmax = 1;
    const param *qz0, *qz1, *qi;
    if ((s = get_float_range(p, "radius", 1, 0, HUGE_VAL, OPEN_LO, "positive", &radius)) ||
        (s = get_float(p, "phimax", 360, false, &phimax, NULL)))
        return s;
    if (sphere) {
        if ((s = get_float(p, "zmin", -radius, false, &zmin, &qz0)) ||
            (s = get_float(p, "zmax", radius, false, &zmax, &qz1)))
            return s;
        double lo = mc_clamp(fmin(zmin, zmax), -radius, radius);
        double hi = mc_clamp(fmax(zmin, zmax), -radius, radius);
        if (lo > -radius || hi < radius || phimax < 360)
            return fail_pos(p, d->line, d->col,
                            "partial spheres (zmin, zmax, phimax) are not supported");
    } else {
        if ((s = get_float(p, "height", 0, false, &height, NULL)) ||
            (s = get_float(p, "innerradius", 0, false, &inner, &qi)))
            return s;
        if (inner > 0 || phimax < 360)
            return fail_pos(p, d->line, d->col,
                            "annuli and partial disks (innerradius, phimax) are not supported");
    }
    char name[64];
    snprintf(name, sizeof name, "Shape \"%s\"", type->text);
    if ((s = check_alpha(p)) || (s = check_unused(p, name, mesh_rules)))
        return s;
    mc_shape sh = {0};
    sh.kind = sphere ? MC_SHAPE_SPHERE : MC_SHAPE_DISK;
    mc_transform inv[2];
    if ((s = shape_transforms(p, d, inv, &sh.moving)))
        return s;
    double scale[2];
    for (int k = 0; k < 2; k++) {
        scale[k] = similarity_scale(&p->gs.ctm[k], sphere ? 3 : 2);
        if (scale[k] < 0)
            return fail_pos(p, d->line, d->col,
                            sphere ? "a sphere under a non-uniform scale or a shear (an "
                                     "ellipsoid) is not supported"
                                   : "a disk under a non-uniform scale or a shear in its plane "
                                     "(an ellipse) is not supported");
    }
    if (fabs(scale[1] - scale[0]) > 1e-9 * scale[0])
        return fail_pos(p, d->line, d->col, "a %s whose size changes over the shutter is not supported",
                        type->text);
    mc_vec3 c[2], n[2];
    for (int k = 0; k < 2; k++) {
        c[k] = mc_transform_point(&p->gs.ctm[k], mc_vec3_make(0, 0, height));
        n[k] = mc_vec3_normalize(mc_transform_normal(&inv[k], mc_vec3_make(0, 0, 1)));
        if (!vec_finite(c[k]) || !vec_finite(n[k]) || !isfinite(radius * scale[k]))
            return fail_pos(p, d->line, d->col, "the %s's position or size overflows",
                            type->text);
    }
    sh.center0 = c[0];
    sh.center1 = c[1];
    sh.normal0 = sphere ? mc_vec3_make(0, 0, 0) : n[0];
    sh.normal1 = sphere ? mc_vec3_make(0, 0, 0) : n[1];
    sh.radius = radius * scale[0];
    sh.reverse_orientation = p->gs.reverse_orientation;
    return add_shape(p, d, &sh);
}

static mc_status d_shape(parser *p, const token *d)
{
    token type;
    mc_status s = read_entity(p, d, &type);
    if (s)
        return s;
    const char *t = type.text;
    if (!strcmp(t, "trianglemesh") || !strcmp(t, "bilinearmesh") || !strcmp(t, "loopsubdiv"))
        return shape_mesh(p, d, &type);
    if (!strcmp(t, "sphere") || !strcmp(t, "disk"))
        return shape_quadric(p, d, &type);
    static const char *const unsupported[] = {"plymesh", "cylinder", "curve", "cone",
                                              "paraboloid", "hyperboloid", NULL};
    for (int i = 0; unsupported[i]; i++)
        if (!strcmp(t, unsupported[i]))
            return fail_pos(p, type.line, type.col,
                            "Shape \"%s\" is not supported (trianglemesh, bilinearmesh, "
                            "loopsubdiv, sphere, disk)",
                            t);
    char show[64];
    return fail_pos(p, type.line, type.col, "unknown shape \"%s\"", tok_show(&type, show));
}

/* ---------------------------------------------------------------- unsupported */

static mc_status d_unsupported(parser *p, const token *d)
{
    char dname[64];
    tok_show(d, dname);
    const char *why = "it is not supported";
    if (!strncmp(dname, "Object", 6))
        why = "object instancing is not supported; write the shapes out";
    else if (!strcmp(dname, "Attribute"))
        why = "set the parameters on each Shape, LightSource or Material instead";
    return fail_pos(p, d->line, d->col, "%s: %s", dname, why);
}

/* ---------------------------------------------------------------- files */

static mc_status parse_file(parser *p, const char *path, const token *at);

static mc_status d_include(parser *p, const token *d)
{
    token f;
    mc_status s = read_string(p, d, "file name", &f);
    if (s)
        return s;
    if (!f.len)
        return fail_pos(p, f.line, f.col, "Include needs a file name");
    /* pbrt-v4 (ResolveFilename): relative to the top-level file's folder */
    size_t nb = p->base_dir && f.text[0] != '/' ? strlen(p->base_dir) : 0;
    char *path = malloc(nb + f.len + 2);
    if (!path)
        return out_of_memory(p);
    if (nb)
        snprintf(path, nb + f.len + 2, "%s/%s", p->base_dir, f.text);
    else
        memcpy(path, f.text, f.len + 1);
    s = parse_file(p, path, d);
    free(path);
    return s;
}

static const directive directives[] = {
    {"AttributeBegin", WORLD, d_attribute_begin},
    {"AttributeEnd", WORLD, d_attribute_end},
    {"Attribute", WORLD, d_unsupported},
    {"ActiveTransform", ANY, d_active_transform},
    {"AreaLightSource", WORLD, d_area_light_source},
    {"Accelerator", OPTIONS, d_accelerator},
    {"ConcatTransform", ANY, d_concat_transform},
    {"CoordinateSystem", ANY, d_coordinate_system},
    {"CoordSysTransform", ANY, d_coord_sys_transform},
    {"ColorSpace", ANY, d_color_space},
    {"Camera", OPTIONS, d_camera},
    {"Film", OPTIONS, d_film},
    {"Integrator", OPTIONS, d_integrator},
    {"Include", ANY, d_include},
    {"Import", WORLD, d_include},
    {"Identity", ANY, d_identity},
    {"LightSource", WORLD, d_light_source},
    {"LookAt", ANY, d_look_at},
    {"MakeNamedMaterial", WORLD, d_make_named_material},
    {"MakeNamedMedium", ANY, d_make_named_medium},
    {"Material", WORLD, d_material},
    {"MediumInterface", ANY, d_medium_interface},
    {"NamedMaterial", WORLD, d_named_material},
    {"ObjectBegin", WORLD, d_unsupported},
    {"ObjectEnd", WORLD, d_unsupported},
    {"ObjectInstance", WORLD, d_unsupported},
    {"Option", ANY, d_option},
    {"PixelFilter", OPTIONS, d_pixel_filter},
    {"ReverseOrientation", WORLD, d_reverse_orientation},
    {"Rotate", ANY, d_rotate},
    {"Shape", WORLD, d_shape},
    {"Sampler", OPTIONS, d_sampler},
    {"Scale", ANY, d_scale},
    {"TransformBegin", WORLD, d_transform_begin},
    {"TransformEnd", WORLD, d_attribute_end},
    {"Transform", ANY, d_transform},
    {"Translate", ANY, d_translate},
    {"TransformTimes", OPTIONS, d_transform_times},
    {"Texture", WORLD, d_texture},
    {"WorldBegin", OPTIONS, d_world_begin},
    {"WorldEnd", WORLD, d_world_end},
    {NULL, ANY, NULL},
};

static const directive *find_directive(const token *t)
{
    if (t->kind != TOK_WORD)
        return NULL;
    for (const directive *d = directives; d->name; d++)
        if (tok_is(t, d->name))
            return d;
    return NULL;
}

/* Read directives from the current lexer to its end. */
static mc_status parse_stream(parser *p)
{
    char show[64];
    for (;;) {
        token t;
        mc_status s = lex(p, &t);
        if (s)
            return s;
        if (t.kind == TOK_END)
            return MC_OK;
        const directive *d = find_directive(&t);
        if (!d) {
            if (t.kind == TOK_STRING)
                return fail_pos(p, t.line, t.col,
                                "unexpected string \"%s\" (a directive was expected; is a "
                                "parameter missing its type, or its directive?)",
                                tok_show(&t, show));
            if (t.kind == TOK_OPEN || t.kind == TOK_CLOSE)
                return fail_pos(p, t.line, t.col, "unexpected '%s' (a directive was expected)",
                                tok_show(&t, show));
            if (looks_numeric(&t) || is_nan_or_inf(&t))
                return fail_pos(p, t.line, t.col,
                                "unexpected number '%s' (a directive was expected: too many "
                                "numbers, or several values without [ ]?)",
                                tok_show(&t, show));
            return fail_pos(p, t.line, t.col, "unknown directive '%s'", tok_show(&t, show));
        }
        if (d->where == OPTIONS && p->in_world)
            return fail_pos(p, t.line, t.col, "%s must come before WorldBegin", d->name);
        if (d->where == WORLD && !p->in_world)
            return fail_pos(p, t.line, t.col, "%s must come after WorldBegin", d->name);
        if ((s = d->fn(p, &t)))
            return s;
    }
}

static mc_status add_file_name(parser *p, const char *name)
{
    mc_scene *sc = p->scene;
    if (!grow((void **)&sc->files, &p->cap_files, sc->n_files + 1, sizeof *sc->files))
        return out_of_memory(p);
    if (!(sc->files[sc->n_files] = strdup(name)))
        return out_of_memory(p);
    p->file = sc->files[sc->n_files++];
    return MC_OK;
}

/* Parse size bytes at buf (which the lexer may modify) named name. */
static mc_status parse_buffer(parser *p, const char *name, char *buf, size_t size)
{
    lexer lx = {buf, size, 0, 1, 1, {TOK_END, "", 0, 0, 0}, false};
    lexer *outer = p->lx;
    const char *outer_file = p->file;
    mc_status s = add_file_name(p, name);
    if (s)
        return s;
    p->lx = &lx;
    const unsigned char *u = (const unsigned char *)buf;
    if (size >= 2 && ((u[0] == 0xfe && u[1] == 0xff) || (u[0] == 0xff && u[1] == 0xfe)))
        s = fail_pos(p, 1, 1, "the file is UTF-16, which is not supported (save it as UTF-8)");
    else {
        if (size >= 3 && u[0] == 0xef && u[1] == 0xbb && u[2] == 0xbf)
            lx.pos = 3; /* a UTF-8 byte-order mark */
        s = parse_stream(p);
    }
    if (!outer) {
        p->eof_line = lx.line;
        p->eof_col = lx.col;
    }
    p->lx = outer;
    p->file = outer_file;
    return s;
}

/* Read a whole regular file (core/file.h: missing, a folder or over 1 GiB is
 * MC_EUSAGE; there but unreadable, MC_EIO). `at` is the Include directive
 * (NULL for the top-level file). */
static mc_status read_file(parser *p, const char *path, const token *at, char **out, size_t *size)
{
    mc_file_text text;
    mc_error why;
    mc_status s = mc_read_file(path, &text, &why);
    if (s)
        return fail_at(p, s, at ? p->file : path, at ? at->line : 0, at ? at->col : 0, "%s",
                       why.msg);
    *out = text.data;
    *size = text.size;
    return MC_OK;
}

static mc_status parse_file(parser *p, const char *path, const token *at)
{
    if (at && p->n_includes >= MAX_INCLUDE_DEPTH)
        return fail_pos(p, at->line, at->col, "Include files nest more than %d deep",
                        MAX_INCLUDE_DEPTH);
    if (at && ++p->files_read > MAX_INCLUDE_COUNT)
        return fail_pos(p, at->line, at->col, "more than %d Include files", MAX_INCLUDE_COUNT);
    char *buf;
    size_t size;
    mc_status s = read_file(p, path, at, &buf, &size);
    if (s)
        return s;
    char *canon = realpath(path, NULL);
    if (!canon) {
        free(buf);
        return fail_at(p, MC_EIO, at ? p->file : path, at ? at->line : 0, at ? at->col : 0,
                       "cannot resolve '%s': %s", path, strerror(errno));
    }
    for (int i = 0; i < p->n_includes; i++)
        if (!strcmp(p->includes[i], canon)) {
            free(canon);
            free(buf);
            return fail_pos(p, at->line, at->col,
                            "Include cycle: '%s' is already being read", path);
        }
    p->includes[p->n_includes++] = canon;
    s = parse_buffer(p, path, buf, size);
    free(p->includes[--p->n_includes]);
    free(buf);
    return s;
}

/* ---------------------------------------------------------------- entry points */

static void scene_defaults(mc_scene *sc)
{
    memset(sc, 0, sizeof *sc);
    sc->camera.camera_to_world = sc->camera.camera_to_world1 = mc_transform_identity();
    sc->camera.fov_deg = 90;
    sc->camera.focal_distance = 1e6;
    sc->camera.shutter_open = 0;
    sc->camera.shutter_close = 1;
    sc->xres = 1280;
    sc->yres = 720;
    /* With no PixelFilter the box of radius 0.5 (docs/DESIGN.md, "Pixels and scenes");
     * pbrt-v4's own default is its Gaussian. */
    sc->filter = (mc_filter){MC_FILTER_BOX, {0.5, 0.5}, 0.5, 1.0 / 3.0, 1.0 / 3.0};
    sc->pixel_samples = 16;
    sc->time_start = 0;
    sc->time_end = 1;
}

static void parser_init(parser *p, mc_scene *scene, mc_warning_fn warn, void *user, mc_error *err)
{
    memset(p, 0, sizeof *p);
    p->scene = scene;
    p->err = err ? err : &p->scratch_err;
    p->warn = warn;
    p->user = user;
    p->gs.ctm[0] = p->gs.ctm[1] = mc_transform_identity();
    p->gs.active = ACTIVE_ALL;
    p->gs.material = -1;
    p->default_material = -1;
    scene_defaults(scene);
}

static void parser_free(parser *p)
{
    params_clear(p);
    free(p->params);
    free(p->stack);
    free(p->base_dir);
    for (int i = 0; i < p->n_includes; i++)
        free(p->includes[i]);
    strmap_free(&p->named_materials);
    strmap_free(&p->coord_systems);
    free(p->coord_ctms);
    strmap_free(&p->textures);
    for (size_t i = 0; i < p->n_texs; i++)
        free(p->texs[i].klass);
    free(p->texs);
    strmap_free(&p->warned);
}

/* What must hold at the end of the top-level file. */
static mc_status finish(parser *p, mc_status s)
{
    if (!s && p->depth) {
        const gstate *g = &p->stack[p->depth - 1];
        s = fail_at(p, MC_EUSAGE, g->file, g->line, g->col,
                    "AttributeBegin without a matching AttributeEnd");
    }
    if (!s && !p->saw_world)
        s = fail_at(p, MC_EUSAGE, p->scene->files[0], p->eof_line, p->eof_col,
                    "the file ends before WorldBegin");
    parser_free(p);
    if (s)
        mc_scene_free(p->scene);
    return s;
}

mc_status mc_scene_load_memory(const char *name, const char *data, size_t size,
                               const char *base_dir, mc_scene *scene, mc_warning_fn warn,
                               void *user, mc_error *err)
{
    parser p;
    parser_init(&p, scene, warn, user, err);
    mc_status s = MC_OK;
    if (!name)
        name = "<string>";
    char *buf = NULL;
    if (size > MC_FILE_MAX_BYTES)
        s = fail_at(&p, MC_EUSAGE, name, 0, 0, "the scene is larger than 1 GiB");
    else if (!(buf = malloc(size + 1)) || !(scene->name = strdup(name)) ||
             (base_dir && !(p.base_dir = strdup(base_dir))))
        s = out_of_memory(&p);
    if (!s) {
        memcpy(buf, data, size);
        s = parse_buffer(&p, name, buf, size);
    }
    free(buf);
    return finish(&p, s);
}

mc_status mc_scene_load_string(const char *name, const char *text, const char *base_dir,
                               mc_scene *scene, mc_warning_fn warn, void *user, mc_error *err)
{
    return mc_scene_load_memory(name, text, strlen(text), base_dir, scene, warn, user, err);
}

mc_status mc_scene_load_file(const char *path, mc_scene *scene, mc_warning_fn warn, void *user,
                             mc_error *err)
{
    parser p;
    parser_init(&p, scene, warn, user, err);
    mc_status s = MC_OK;
    const char *slash = strrchr(path, '/');
    if (!(scene->name = strdup(path)))
        s = out_of_memory(&p);
    else if (slash) {
        size_t n = (size_t)(slash - path);
        if (!(p.base_dir = malloc(n + 2)))
            s = out_of_memory(&p);
        else if (n == 0)
            strcpy(p.base_dir, "/");
        else {
            memcpy(p.base_dir, path, n);
            p.base_dir[n] = 0;
        }
    }
    if (!s)
        s = parse_file(&p, path, NULL);
    return finish(&p, s);
}

/* The folder of the built-in scenes (scenes_dir.h). */
static const char *scenes_dir(const char *name, char *buf, size_t size)
{
    return mc_pixel_scene_dir(name);
}

mc_status mc_scene_load(const char *name_or_path, mc_scene *scene, mc_warning_fn warn,
                        void *user, mc_error *err)
{
    for (int i = 0; mc_builtin_scenes[i]; i++) {
        if (strcmp(name_or_path, mc_builtin_scenes[i]))
            continue;
        char probe[4096], path[4096];
        const char *dir = scenes_dir(name_or_path, probe, sizeof probe);
        snprintf(path, sizeof path, "%s/%s.pbrt", dir, name_or_path);
        mc_status s = mc_scene_load_file(path, scene, warn, user, err);
        if (s)
            return s;
        char *n = strdup(name_or_path);
        if (!n) {
            mc_scene_free(scene);
            return mc_error_set(err, MC_EIO, "out of memory");
        }
        free(scene->name);
        scene->name = n;
        return MC_OK;
    }
    if (access(name_or_path, F_OK) != 0 && !strchr(name_or_path, '/') &&
        !strstr(name_or_path, ".pbrt")) {
        scene_defaults(scene);
        return mc_error_set(err, MC_EUSAGE,
                            "unknown scene '%s': not a built-in scene (plane-quad, "
                            "cornell-direct, veach-mis, dof-spheres, motion-quad) nor a file",
                            name_or_path);
    }
    return mc_scene_load_file(name_or_path, scene, warn, user, err);
}

void mc_scene_free(mc_scene *scene)
{
    if (!scene)
        return;
    for (size_t i = 0; i < scene->n_materials; i++)
        free(scene->materials[i].name);
    free(scene->materials);
    for (size_t i = 0; i < scene->n_shapes; i++) {
        mc_shape *sh = &scene->shapes[i];
        free(sh->p0);
        free(sh->p1);
        free(sh->n0);
        free(sh->n1);
        free(sh->indices);
    }
    free(scene->shapes);
    free(scene->area_lights);
    free(scene->point_lights);
    for (size_t i = 0; i < scene->n_files; i++)
        free(scene->files[i]);
    free(scene->files);
    free(scene->name);
    free(scene->film_filename);
    memset(scene, 0, sizeof *scene);
}
