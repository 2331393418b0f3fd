/* ply.c: the PLY reader of ply.h (Turk 1994, "The PLY Polygon File Format").
 *
 * The header is read line by line into elements and their properties; then
 * the body, row by row, each value read as its type says (ascii: a blank-
 * separated word; binary: its bytes in the file's byte order) and converted
 * to a double, which holds every PLY integer type exactly. A value that the
 * mesh uses is stored, the others are only checked. A gzip file is inflated
 * in memory first (zlib). */
#include "integrands/pixel/ply.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

enum {
    MAX_ELEMENTS = 16,
    MAX_PROPERTIES = 64,
    MAX_NAME = 64,
    MAX_HEADER_LINE = 4096,
    MAX_WORD = 128,
};

typedef enum ply_type { T_I8, T_U8, T_I16, T_U16, T_I32, T_U32, T_F32, T_F64 } ply_type;

static const struct {
    const char *name;
    ply_type type;
} type_names[] = {
    {"char", T_I8},     {"int8", T_I8},    {"uchar", T_U8},   {"uint8", T_U8},    {"short", T_I16},
    {"int16", T_I16},   {"ushort", T_U16}, {"uint16", T_U16}, {"int", T_I32},     {"int32", T_I32},
    {"uint", T_U32},    {"uint32", T_U32}, {"float", T_F32},  {"float32", T_F32}, {"double", T_F64},
    {"float64", T_F64}, {NULL, T_I8},
};

static const size_t type_size[] = {1, 1, 2, 2, 4, 4, 4, 8};

static bool is_integer(ply_type t) { return t != T_F32 && t != T_F64; }

/* What a property is for in the mesh. */
typedef enum role {
    R_NONE,
    R_X, R_Y, R_Z,    /* positions, */
    R_NX, R_NY, R_NZ, /* normals, */
    R_U, R_V,         /* texture coordinates (in this order: read_property relies on it) */
    R_INDICES,        /* the face list */
    R_FACE_INDEX,     /* pbrt-v4's face_indices */
} role;

typedef struct property {
    char name[MAX_NAME];
    bool list;
    ply_type count_type, type;
    role role;
} property;

typedef enum element_kind { E_OTHER, E_VERTEX, E_FACE } element_kind;

typedef struct element {
    char name[MAX_NAME];
    size_t count;
    int line; /* of its header line */
    property props[MAX_PROPERTIES];
    int n_props;
    element_kind kind;
} element;

typedef enum format { F_ASCII, F_LITTLE, F_BIG } format;

typedef struct reader {
    const char *name;
    const unsigned char *d;
    size_t size, pos;
    int line;
    format fmt;
    mc_error *err;
    element elements[MAX_ELEMENTS];
    int n_elements;
    /* the row being read, for messages */
    const element *el;
    size_t row;
} reader;

/* ---------------------------------------------------------------- messages */

static mc_status fail_line(reader *r, int line, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static mc_status fail_line(reader *r, int line, const char *fmt, ...)
{
    char msg[768];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return mc_error_set(r->err, MC_EUSAGE, "%s:%d: %s", r->name, line, msg);
}

/* At byte `at` of a binary body, or at the current line of an ascii one. */
static mc_status fail_body(reader *r, size_t at, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static mc_status fail_body(reader *r, size_t at, const char *fmt, ...)
{
    char msg[640], where[128] = "";
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (r->el)
        snprintf(where, sizeof where, " (element '%s', row %zu of %zu)", r->el->name, r->row + 1,
                 r->el->count);
    if (r->fmt == F_ASCII)
        return mc_error_set(r->err, MC_EUSAGE, "%s:%d: %s%s", r->name, r->line, msg, where);
    return mc_error_set(r->err, MC_EUSAGE, "%s: byte %zu: %s%s", r->name, at, msg, where);
}

static mc_status out_of_memory(reader *r)
{
    return mc_error_set(r->err, MC_EIO, "%s: out of memory", r->name);
}

/* ---------------------------------------------------------------- header */

/* The next header line, without its end (\n or \r\n), into buf. */
static mc_status header_line(reader *r, char *buf)
{
    r->line++;
    size_t n = 0;
    for (;;) {
        if (r->pos >= r->size)
            return fail_line(r, r->line, "the file ends in its header (no end_header line)");
        unsigned char c = r->d[r->pos++];
        if (c == '\n')
            break;
        if (c == 0 || c >= 0x80 || (c < 0x20 && c != '\t' && c != '\r'))
            return fail_line(r, r->line, "byte 0x%02x in the header (it must be ASCII text)", c);
        if (n + 1 >= MAX_HEADER_LINE)
            return fail_line(r, r->line, "header line longer than %d bytes", MAX_HEADER_LINE - 1);
        buf[n++] = (char)c;
    }
    if (n && buf[n - 1] == '\r')
        n--;
    buf[n] = 0;
    return MC_OK;
}

/* Split a line into at most max words (in place); their number. */
static int split_words(char *s, char **words, int max)
{
    int n = 0;
    for (;;) {
        while (*s == ' ' || *s == '\t' || *s == '\r')
            s++;
        if (!*s)
            return n;
        if (n == max)
            return max + 1;
        words[n++] = s;
        while (*s && *s != ' ' && *s != '\t' && *s != '\r')
            s++;
        if (*s)
            *s++ = 0;
    }
}

static bool parse_type(const char *s, ply_type *t)
{
    for (int i = 0; type_names[i].name; i++)
        if (!strcmp(type_names[i].name, s)) {
            *t = type_names[i].type;
            return true;
        }
    return false;
}

static bool parse_count(const char *s, size_t *out)
{
    if (!*s)
        return false;
    size_t v = 0;
    for (; *s; s++) {
        if (*s < '0' || *s > '9' || v > (SIZE_MAX - 9) / 10)
            return false;
        v = 10 * v + (size_t)(*s - '0');
    }
    *out = v;
    return true;
}

static property *find_prop(element *e, const char *name)
{
    for (int i = 0; i < e->n_props; i++)
        if (!strcmp(e->props[i].name, name))
            return &e->props[i];
    return NULL;
}

/* A scalar property called name, or NULL. */
static property *scalar(element *e, const char *name)
{
    property *q = find_prop(e, name);
    return q && !q->list ? q : NULL;
}

/* Give the vertex and face properties their roles. */
static mc_status assign_roles(reader *r, element *v, element *f)
{
    static const char *const xyz[3] = {"x", "y", "z"}, *const nxyz[3] = {"nx", "ny", "nz"};
    for (int k = 0; k < 3; k++) {
        property *q = find_prop(v, xyz[k]);
        if (!q)
            return fail_line(r, v->line, "element 'vertex' has no property '%s'", xyz[k]);
        if (q->list)
            return fail_line(r, v->line, "vertex property '%s' is a list", xyz[k]);
        q->role = (role)(R_X + k);
    }
    property *n[3];
    for (int k = 0; k < 3; k++)
        n[k] = scalar(v, nxyz[k]);
    if (n[0] && n[1] && n[2])
        for (int k = 0; k < 3; k++)
            n[k]->role = (role)(R_NX + k);
    /* pbrt-v4's order of the names of texture coordinates */
    static const char *const uv_names[4][2] = {
        {"u", "v"}, {"s", "t"}, {"texture_u", "texture_v"}, {"texture_s", "texture_t"}};
    for (int i = 0; i < 4; i++) {
        property *u = scalar(v, uv_names[i][0]), *w = scalar(v, uv_names[i][1]);
        if (u && w) {
            u->role = R_U;
            w->role = R_V;
            break;
        }
    }
    property *idx = find_prop(f, "vertex_indices");
    if (!idx)
        idx = find_prop(f, "vertex_index");
    if (!idx)
        return fail_line(r, f->line, "element 'face' has no list 'vertex_indices'");
    if (!idx->list || !is_integer(idx->type))
        return fail_line(r, f->line, "face property '%s' must be a list of integers", idx->name);
    idx->role = R_INDICES;
    property *fi = scalar(f, "face_indices");
    if (fi)
        fi->role = R_FACE_INDEX;
    return MC_OK;
}

static mc_status read_header(reader *r)
{
    char line[MAX_HEADER_LINE], *w[8];
    mc_status s;
    if ((s = header_line(r, line)))
        return s;
    if (strcmp(line, "ply"))
        return fail_line(r, 1, "not a PLY file (its first line must be \"ply\")");
    bool have_format = false;
    element *e = NULL;
    for (;;) {
        if ((s = header_line(r, line)))
            return s;
        int n = split_words(line, w, 6);
        if (n == 0)
            return fail_line(r, r->line, "empty header line");
        if (!strcmp(w[0], "comment") || !strcmp(w[0], "obj_info"))
            continue;
        if (!strcmp(w[0], "end_header")) {
            if (n != 1)
                return fail_line(r, r->line, "end_header takes nothing after it");
            break;
        }
        if (!strcmp(w[0], "format")) {
            if (have_format)
                return fail_line(r, r->line, "a second format line");
            if (n != 3 || strcmp(w[2], "1.0"))
                return fail_line(r, r->line, "the format line must be \"format FORMAT 1.0\"");
            if (!strcmp(w[1], "ascii"))
                r->fmt = F_ASCII;
            else if (!strcmp(w[1], "binary_little_endian"))
                r->fmt = F_LITTLE;
            else if (!strcmp(w[1], "binary_big_endian"))
                r->fmt = F_BIG;
            else
                return fail_line(r, r->line,
                                 "unknown format '%.40s' (ascii, binary_little_endian, "
                                 "binary_big_endian)",
                                 w[1]);
            have_format = true;
            continue;
        }
        if (!have_format)
            return fail_line(r, r->line, "the format line must come second");
        if (!strcmp(w[0], "element")) {
            if (n != 3)
                return fail_line(r, r->line, "an element line is \"element NAME COUNT\"");
            if (r->n_elements == MAX_ELEMENTS)
                return fail_line(r, r->line, "more than %d elements", MAX_ELEMENTS);
            if (strlen(w[1]) >= MAX_NAME)
                return fail_line(r, r->line, "element name longer than %d bytes", MAX_NAME - 1);
            e = &r->elements[r->n_elements++];
            memset(e, 0, sizeof *e);
            strcpy(e->name, w[1]);
            e->line = r->line;
            if (!parse_count(w[2], &e->count))
                return fail_line(r, r->line, "element '%s': '%.40s' is not a count", e->name, w[2]);
            e->kind = !strcmp(e->name, "vertex") ? E_VERTEX
                      : !strcmp(e->name, "face") ? E_FACE
                                                 : E_OTHER;
            for (int i = 0; i + 1 < r->n_elements; i++)
                if (!strcmp(r->elements[i].name, e->name))
                    return fail_line(r, r->line, "a second element '%s'", e->name);
            continue;
        }
        if (!strcmp(w[0], "property")) {
            if (!e)
                return fail_line(r, r->line, "a property before any element");
            if (e->n_props == MAX_PROPERTIES)
                return fail_line(r, r->line, "more than %d properties", MAX_PROPERTIES);
            property q = {0};
            const char *name;
            if (n >= 2 && !strcmp(w[1], "list")) {
                if (n != 5)
                    return fail_line(r, r->line,
                                     "a list property is \"property list COUNT_TYPE TYPE NAME\"");
                q.list = true;
                if (!parse_type(w[2], &q.count_type) || !parse_type(w[3], &q.type))
                    return fail_line(r, r->line, "unknown type in list '%.40s'", w[4]);
                if (!is_integer(q.count_type))
                    return fail_line(r, r->line,
                                     "the count of list '%.40s' must be an integer type", w[4]);
                name = w[4];
            } else {
                if (n != 3)
                    return fail_line(r, r->line, "a property is \"property TYPE NAME\"");
                if (!parse_type(w[1], &q.type))
                    return fail_line(r, r->line, "unknown type '%.40s'", w[1]);
                name = w[2];
            }
            if (strlen(name) >= MAX_NAME)
                return fail_line(r, r->line, "property name longer than %d bytes", MAX_NAME - 1);
            if (find_prop(e, name))
                return fail_line(r, r->line, "a second property '%s' in element '%s'", name,
                                 e->name);
            strcpy(q.name, name);
            e->props[e->n_props++] = q;
            continue;
        }
        return fail_line(r, r->line, "unknown header keyword '%.40s'", w[0]);
    }
    if (!have_format)
        return fail_line(r, r->line, "the header has no format line");
    element *v = NULL, *f = NULL;
    for (int i = 0; i < r->n_elements; i++) {
        if (r->elements[i].kind == E_VERTEX)
            v = &r->elements[i];
        if (r->elements[i].kind == E_FACE)
            f = &r->elements[i];
    }
    if (!v || !f)
        return fail_line(r, r->line, "the header declares no '%s' element", v ? "face" : "vertex");
    if (v->count > UINT32_MAX)
        return fail_line(r, v->line, "%zu vertices, more than 2^32 - 1", v->count);
    if ((s = assign_roles(r, v, f)))
        return s;
    /* every row takes at least a byte per value (ascii: a digit; binary: the
     * scalars and list counts), so the counts must fit in what is left */
    size_t left = r->size - r->pos;
    for (int i = 0; i < r->n_elements; i++) {
        element *el = &r->elements[i];
        size_t row = 0;
        for (int k = 0; k < el->n_props; k++)
            row += r->fmt == F_ASCII   ? 1
                   : el->props[k].list ? type_size[el->props[k].count_type]
                                       : type_size[el->props[k].type];
        if (row && el->count > left / row)
            return fail_line(r, el->line,
                             "element '%s' has %zu rows, more than the %zu bytes after the header "
                             "can hold",
                             el->name, el->count, left);
        if (row)
            left -= el->count * row;
    }
    r->line++; /* the body starts on the line after end_header */
    return MC_OK;
}

/* ---------------------------------------------------------------- values */

/* An ascii word: an integer in the type's range, or a finite-or-not real. */
static mc_status ascii_value(reader *r, ply_type t, double *out)
{
    while (r->pos < r->size) {
        unsigned char c = r->d[r->pos];
        if (c == '\n')
            r->line++;
        else if (c != ' ' && c != '\t' && c != '\r')
            break;
        r->pos++;
    }
    if (r->pos >= r->size)
        return fail_body(r, r->pos, "the file ends before the value it needs");
    char word[MAX_WORD];
    size_t n = 0;
    while (r->pos < r->size) {
        unsigned char c = r->d[r->pos];
        if (c == ' ' || c == '\t' || c == '\r' || c == '\n')
            break;
        if (c < 0x21 || c > 0x7e)
            return fail_body(r, r->pos, "byte 0x%02x in a number", c);
        if (n + 1 == sizeof word)
            return fail_body(r, r->pos, "a word longer than %d bytes", MAX_WORD - 1);
        word[n++] = (char)c;
        r->pos++;
    }
    word[n] = 0;
    char *end;
    errno = 0;
    if (is_integer(t)) {
        long long v = strtoll(word, &end, 10);
        static const long long lo[] = {-128, 0, -32768, 0, -2147483648LL, 0};
        static const long long hi[] = {127, 255, 32767, 65535, 2147483647LL, 4294967295LL};
        if (*end || end == word || errno)
            return fail_body(r, r->pos, "'%s' is not an integer", word);
        if (v < lo[t] || v > hi[t])
            return fail_body(r, r->pos, "%s is out of the range of its type [%lld, %lld]", word,
                             lo[t], hi[t]);
        *out = (double)v;
        return MC_OK;
    }
    double x = strtod(word, &end);
    if (*end || end == word)
        return fail_body(r, r->pos, "'%s' is not a number", word);
    *out = x;
    return MC_OK;
}

static bool host_little_endian(void)
{
    const uint16_t one = 1;
    unsigned char b;
    memcpy(&b, &one, 1);
    return b == 1;
}

static mc_status binary_value(reader *r, ply_type t, double *out)
{
    size_t n = type_size[t];
    if (r->size - r->pos < n)
        return fail_body(r, r->pos, "the file ends inside a value");
    unsigned char b[8];
    memcpy(b, r->d + r->pos, n);
    r->pos += n;
    if ((r->fmt == F_LITTLE) != host_little_endian())
        for (size_t i = 0; i < n / 2; i++) {
            unsigned char c = b[i];
            b[i] = b[n - 1 - i];
            b[n - 1 - i] = c;
        }
    union {
        int8_t i8;
        uint8_t u8;
        int16_t i16;
        uint16_t u16;
        int32_t i32;
        uint32_t u32;
        float f32;
        double f64;
    } v;
    memcpy(&v, b, n);
    *out = t == T_I8    ? v.i8
           : t == T_U8  ? v.u8
           : t == T_I16 ? v.i16
           : t == T_U16 ? v.u16
           : t == T_I32 ? v.i32
           : t == T_U32 ? v.u32
           : t == T_F32 ? v.f32
                        : v.f64;
    return MC_OK;
}

/* The next value, and where it starts. */
static mc_status value(reader *r, ply_type t, double *out, size_t *at)
{
    *at = r->pos;
    return r->fmt == F_ASCII ? ascii_value(r, t, out) : binary_value(r, t, out);
}

/* ---------------------------------------------------------------- body */

/* A growing array of indices. */
typedef struct index_list {
    uint32_t *v;
    size_t n, cap;
} index_list;

static bool push_indices(index_list *l, const uint32_t *v, size_t n)
{
    if (l->n + n > l->cap) {
        size_t c = l->cap ? l->cap : 64;
        while (c < l->n + n) {
            if (c > SIZE_MAX / 2 / sizeof *l->v)
                return false;
            c *= 2;
        }
        uint32_t *q = realloc(l->v, c * sizeof *q);
        if (!q)
            return false;
        l->v = q;
        l->cap = c;
    }
    memcpy(l->v + l->n, v, n * sizeof *v);
    l->n += n;
    return true;
}

/* A face: a triangle into tris, a quad into quads, others counted. */
static mc_status read_face(reader *r, const property *q, mc_ply_mesh *m, index_list *tris,
                           index_list *quads)
{
    double c;
    size_t at;
    mc_status s = value(r, q->count_type, &c, &at);
    if (s)
        return s;
    if (c < 0)
        return fail_body(r, at, "a face has %.0f vertices", c);
    size_t count = (size_t)c;
    uint32_t f[4];
    for (size_t i = 0; i < count; i++) {
        double x;
        if ((s = value(r, q->type, &x, &at)))
            return s;
        if (x < 0 || x >= (double)m->n_vertices)
            return fail_body(r, at, "vertex index %.0f is outside [0, %zu)", x, m->n_vertices);
        if (i < 4)
            f[i] = (uint32_t)x;
    }
    if (count != 3 && count != 4) {
        m->n_skipped++;
        return MC_OK;
    }
    if (!push_indices(count == 3 ? tris : quads, f, count))
        return out_of_memory(r);
    return MC_OK;
}

/* One property of the current row: stored where the mesh uses it. */
static mc_status read_property(reader *r, const property *q, mc_ply_mesh *m, index_list *tris,
                               index_list *quads)
{
    if (q->role == R_INDICES)
        return read_face(r, q, m, tris, quads);
    double x = 0, c = 1;
    size_t at = r->pos;
    mc_status s;
    if (q->list && (s = value(r, q->count_type, &c, &at)))
        return s;
    if (c < 0)
        return fail_body(r, at, "list '%s' has %.0f values", q->name, c);
    for (size_t j = 0; j < (size_t)c; j++)
        if ((s = value(r, q->type, &x, &at)))
            return s;
    if (q->role == R_NONE || q->role == R_FACE_INDEX)
        return MC_OK;
    if (!isfinite(x))
        return fail_body(r, at, "vertex property '%s' is not finite", q->name);
    size_t v = r->row;
    if (q->role <= R_Z)
        m->p[3 * v + (q->role - R_X)] = x;
    else if (q->role <= R_NZ)
        m->n[3 * v + (q->role - R_NX)] = x;
    else
        m->uv[2 * v + (q->role - R_U)] = x;
    return MC_OK;
}

/* The triangles, then each quad as two (pbrt-v4 makes its triangles, then
 * its bilinear patches). */
static mc_status join_faces(reader *r, mc_ply_mesh *m, index_list *tris, const index_list *quads)
{
    m->n_quads = quads->n / 4;
    for (size_t k = 0; k < quads->n; k += 4) {
        const uint32_t *f = quads->v + k;
        uint32_t t6[6] = {f[0], f[1], f[2], f[0], f[2], f[3]};
        if (!push_indices(tris, t6, 6))
            return out_of_memory(r);
    }
    m->indices = tris->v;
    m->n_triangles = tris->n / 3;
    tris->v = NULL;
    return MC_OK;
}

static mc_status read_body(reader *r, mc_ply_mesh *m)
{
    index_list tris = {0}, quads = {0};
    mc_status s = MC_OK;
    for (int i = 0; i < r->n_elements && !s; i++) {
        const element *e = &r->elements[i];
        r->el = e;
        for (r->row = 0; r->row < e->count && !s; r->row++)
            for (int k = 0; k < e->n_props && !s; k++)
                s = read_property(r, &e->props[k], m, &tris, &quads);
    }
    r->el = NULL;
    if (!s)
        s = join_faces(r, m, &tris, &quads);
    free(tris.v);
    free(quads.v);
    return s;
}

/* ---------------------------------------------------------------- gzip */

static mc_status inflate_all(const char *name, const unsigned char *d, size_t size,
                             unsigned char **out, size_t *out_size, mc_error *err)
{
    z_stream z;
    memset(&z, 0, sizeof z);
    if (inflateInit2(&z, 15 + 16) != Z_OK)
        return mc_error_set(err, MC_EIO, "%s: zlib cannot start", name);
    size_t cap = size < MC_PLY_MAX_BYTES / 4 ? 4 * size + 1024 : MC_PLY_MAX_BYTES, n = 0;
    unsigned char *buf = malloc(cap);
    mc_status s = MC_OK;
    if (!buf) {
        inflateEnd(&z);
        return mc_error_set(err, MC_EIO, "%s: out of memory", name);
    }
    z.next_in = (unsigned char *)d;
    size_t in_left = size;
    for (;;) {
        if (n == cap) {
            if (cap >= MC_PLY_MAX_BYTES) {
                s = mc_error_set(err, MC_EUSAGE, "%s: more than 1 GiB once decompressed", name);
                break;
            }
            size_t c = cap > MC_PLY_MAX_BYTES / 2 ? MC_PLY_MAX_BYTES : 2 * cap;
            unsigned char *q = realloc(buf, c);
            if (!q) {
                s = mc_error_set(err, MC_EIO, "%s: out of memory", name);
                break;
            }
            buf = q;
            cap = c;
        }
        uInt in_chunk = in_left > (1u << 30) ? 1u << 30 : (uInt)in_left;
        uInt out_chunk = cap - n > (1u << 30) ? 1u << 30 : (uInt)(cap - n);
        z.avail_in = in_chunk;
        z.next_out = buf + n;
        z.avail_out = out_chunk;
        int rc = inflate(&z, Z_NO_FLUSH);
        in_left -= in_chunk - z.avail_in;
        n += out_chunk - z.avail_out;
        if (rc == Z_STREAM_END)
            break;
        if (rc != Z_OK && rc != Z_BUF_ERROR) {
            s = mc_error_set(err, MC_EUSAGE, "%s: byte %zu: not valid gzip data (%s)", name,
                             size - in_left, z.msg ? z.msg : "zlib error");
            break;
        }
        if (rc == Z_BUF_ERROR && in_left == 0 && z.avail_out) {
            s = mc_error_set(err, MC_EUSAGE, "%s: byte %zu: the gzip data ends early", name, size);
            break;
        }
    }
    inflateEnd(&z);
    if (s) {
        free(buf);
        return s;
    }
    *out = buf;
    *out_size = n;
    return MC_OK;
}

/* ---------------------------------------------------------------- entry points */

void mc_ply_mesh_free(mc_ply_mesh *mesh)
{
    if (!mesh)
        return;
    free(mesh->p);
    free(mesh->n);
    free(mesh->uv);
    free(mesh->indices);
    memset(mesh, 0, sizeof *mesh);
}

mc_status mc_ply_read_memory(const char *name, const void *data, size_t size, mc_ply_mesh *mesh,
                             mc_error *err)
{
    memset(mesh, 0, sizeof *mesh);
    const unsigned char *d = data;
    unsigned char *inflated = NULL;
    mc_status s;
    if (size > MC_PLY_MAX_BYTES)
        return mc_error_set(err, MC_EUSAGE, "%s: larger than 1 GiB", name);
    if (size >= 2 && d[0] == 0x1f && d[1] == 0x8b) {
        if ((s = inflate_all(name, d, size, &inflated, &size, err)))
            return s;
        d = inflated;
    }
    reader *r = calloc(1, sizeof *r);
    if (!r) {
        free(inflated);
        return mc_error_set(err, MC_EIO, "%s: out of memory", name);
    }
    r->name = name;
    r->d = d;
    r->size = size;
    r->err = err;
    if (!(s = read_header(r))) {
        element *v = NULL;
        for (int i = 0; i < r->n_elements; i++)
            if (r->elements[i].kind == E_VERTEX)
                v = &r->elements[i];
        bool has_n = false, has_uv = false;
        for (int k = 0; k < v->n_props; k++) {
            has_n |= v->props[k].role == R_NX;
            has_uv |= v->props[k].role == R_U;
        }
        for (int i = 0; i < r->n_elements; i++)
            for (int k = 0; k < r->elements[i].n_props; k++)
                mesh->face_indices |= r->elements[i].props[k].role == R_FACE_INDEX;
        size_t nv = v->count ? v->count : 1;
        mesh->n_vertices = v->count;
        mesh->p = calloc(3 * nv, sizeof *mesh->p);
        mesh->n = has_n ? calloc(3 * nv, sizeof *mesh->n) : NULL;
        mesh->uv = has_uv ? calloc(2 * nv, sizeof *mesh->uv) : NULL;
        if (!mesh->p || (has_n && !mesh->n) || (has_uv && !mesh->uv))
            s = out_of_memory(r);
        else
            s = read_body(r, mesh);
        if (!s && mesh->n_triangles == 0)
            s = mc_error_set(err, MC_EUSAGE, "%s: no triangles or quads among its %zu faces", name,
                             mesh->n_skipped);
    }
    free(r);
    free(inflated);
    if (s)
        mc_ply_mesh_free(mesh);
    return s;
}
