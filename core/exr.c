/* exr.c: FLOAT-channel EXR images through OpenEXRCore (exr.h).
 *
 * Writing: exr_start_write with our own pwrite-style callback on the
 * temporary file, one scanline part (exr_add_part), the required attributes
 * (exr_initialize_required_attr_simple, ZIP), one FLOAT channel each
 * (exr_add_channel), exr_write_header, then per chunk of scanlines
 * exr_write_scanline_chunk_info and an encode pipeline (exr_encoding_*).
 * The library keeps channels sorted by name, so each pipeline channel is
 * matched to our data by its name. Reading mirrors it with exr_decoding_*.
 * String attributes go in with exr_attr_set_string before the header is
 * written and come back from exr_get_attribute_by_index. */
#include "core/exr.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <openexr.h>

#include "core/file.h"

mc_status mc_exr_image_init(mc_exr_image *img, int width, int height, mc_error *err)
{
    memset(img, 0, sizeof *img);
    if (width <= 0 || height <= 0)
        return mc_error_set(err, MC_EUSAGE, "an image of %d x %d pixels", width, height);
    img->width = width;
    img->height = height;
    return MC_OK;
}

float *mc_exr_find(const mc_exr_image *img, const char *name)
{
    for (size_t i = 0; i < img->n_channels; i++)
        if (!strcmp(img->channels[i].name, name))
            return img->channels[i].data;
    return NULL;
}

float *mc_exr_add_channel(mc_exr_image *img, const char *name)
{
    if (mc_exr_find(img, name))
        return NULL;
    mc_exr_channel *grown = realloc(img->channels, (img->n_channels + 1) * sizeof *grown);
    if (!grown)
        return NULL;
    img->channels = grown;
    float *data = calloc((size_t)img->width * (size_t)img->height, sizeof *data);
    char *copy = strdup(name);
    if (!data || !copy) {
        free(data);
        free(copy);
        return NULL;
    }
    img->channels[img->n_channels++] = (mc_exr_channel){copy, data};
    return data;
}

void mc_exr_image_free(mc_exr_image *img)
{
    if (!img)
        return;
    for (size_t i = 0; i < img->n_channels; i++) {
        free(img->channels[i].name);
        free(img->channels[i].data);
    }
    free(img->channels);
    for (size_t i = 0; i < img->n_attributes; i++) {
        free(img->attributes[i].name);
        free(img->attributes[i].value);
    }
    free(img->attributes);
    memset(img, 0, sizeof *img);
}

const char *mc_exr_attribute_value(const mc_exr_image *img, const char *name)
{
    for (size_t i = 0; i < img->n_attributes; i++)
        if (!strcmp(img->attributes[i].name, name))
            return img->attributes[i].value;
    return NULL;
}

bool mc_exr_set_attribute(mc_exr_image *img, const char *name, const char *value)
{
    char *copy = strdup(value);
    if (!copy)
        return false;
    for (size_t i = 0; i < img->n_attributes; i++)
        if (!strcmp(img->attributes[i].name, name)) {
            free(img->attributes[i].value);
            img->attributes[i].value = copy;
            return true;
        }
    mc_exr_attribute *grown =
        realloc(img->attributes, (img->n_attributes + 1) * sizeof *grown);
    char *key = strdup(name);
    if (!grown || !key) {
        if (grown)
            img->attributes = grown;
        free(copy);
        free(key);
        return false;
    }
    img->attributes = grown;
    img->attributes[img->n_attributes++] = (mc_exr_attribute){key, copy};
    return true;
}

/* The state our callbacks share: the file and the first error message. */
typedef struct exr_io {
    int fd;
    char message[512];
} exr_io;

static void on_error(exr_const_context_t ctxt, exr_result_t code, const char *msg)
{
    void *user = NULL;
    if (exr_get_user_data(ctxt, &user) != EXR_ERR_SUCCESS || !user)
        return;
    exr_io *io = user;
    if (!io->message[0])
        snprintf(io->message, sizeof io->message, "%s (%s)", msg ? msg : "",
                 exr_get_error_code_as_string(code));
}

static int64_t write_at(exr_const_context_t ctxt, void *user, const void *buffer, uint64_t size,
                        uint64_t offset, exr_stream_error_func_ptr_t error_cb)
{
    exr_io *io = user;
    const char *p = buffer;
    uint64_t done = 0;
    while (done < size) {
        ssize_t n = pwrite(io->fd, p + done, (size_t)(size - done), (off_t)(offset + done));
        if (n < 0) {
            if (errno == EINTR)
                continue;
            error_cb(ctxt, EXR_ERR_WRITE_IO, "write failed: %s", strerror(errno));
            return -1;
        }
        done += (uint64_t)n;
    }
    return (int64_t)done;
}

static mc_status exr_failure(const char *path, const char *what, exr_result_t rv, const exr_io *io,
                             mc_error *err)
{
    return mc_error_set(err, MC_EIO, "%s: %s failed: %s", path, what,
                        io->message[0] ? io->message : exr_get_error_code_as_string(rv));
}

static mc_status write_pixels(exr_context_t ctx, const char *path, const mc_exr_image *img,
                              const exr_io *io, mc_error *err)
{
    int part = 0;
    exr_result_t rv = exr_add_part(ctx, "main", EXR_STORAGE_SCANLINE, &part);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_initialize_required_attr_simple(ctx, part, img->width, img->height,
                                                 EXR_COMPRESSION_ZIP);
    /* zlib level 1 in place of OpenEXRCore's default (zlib's 6): six FLOAT
     * channels of a 700 x 700 render took 0.188 s and 6.80 MB, now 0.150 s and
     * 6.81 MB. Noisy floats leave deflate little to find at any level. */
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_set_zip_compression_level(ctx, part, 1);
    for (size_t c = 0; c < img->n_channels && rv == EXR_ERR_SUCCESS; c++)
        rv = exr_add_channel(ctx, part, img->channels[c].name, EXR_PIXEL_FLOAT,
                             EXR_PERCEPTUALLY_LINEAR, 1, 1);
    for (size_t a = 0; a < img->n_attributes && rv == EXR_ERR_SUCCESS; a++)
        rv = exr_attr_set_string(ctx, part, img->attributes[a].name, img->attributes[a].value);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_write_header(ctx);
    if (rv != EXR_ERR_SUCCESS)
        return exr_failure(path, "writing the header", rv, io, err);
    int32_t lines = 1;
    rv = exr_get_scanlines_per_chunk(ctx, part, &lines);
    if (rv != EXR_ERR_SUCCESS)
        return exr_failure(path, "exr_get_scanlines_per_chunk", rv, io, err);

    exr_encode_pipeline_t encoder = EXR_ENCODE_PIPELINE_INITIALIZER;
    bool initialized = false;
    size_t row_bytes = (size_t)img->width * sizeof(float);
    for (int y = 0; y < img->height && rv == EXR_ERR_SUCCESS; y += lines) {
        exr_chunk_info_t cinfo;
        rv = exr_write_scanline_chunk_info(ctx, part, y, &cinfo);
        if (rv != EXR_ERR_SUCCESS)
            break;
        rv = initialized ? exr_encoding_update(ctx, part, &cinfo, &encoder)
                         : exr_encoding_initialize(ctx, part, &cinfo, &encoder);
        if (rv != EXR_ERR_SUCCESS)
            break;
        for (int c = 0; c < encoder.channel_count; c++) {
            exr_coding_channel_info_t *ch = &encoder.channels[c];
            const float *data = mc_exr_find(img, ch->channel_name);
            ch->encode_from_ptr = (const uint8_t *)(data + (size_t)y * (size_t)img->width);
            ch->user_pixel_stride = (int32_t)sizeof(float);
            ch->user_line_stride = (int32_t)row_bytes;
            ch->user_bytes_per_element = (int16_t)sizeof(float);
            ch->user_data_type = EXR_PIXEL_FLOAT;
        }
        if (!initialized)
            rv = exr_encoding_choose_default_routines(ctx, part, &encoder);
        initialized = true;
        if (rv == EXR_ERR_SUCCESS)
            rv = exr_encoding_run(ctx, part, &encoder);
    }
    if (initialized) {
        exr_result_t rd = exr_encoding_destroy(ctx, &encoder);
        if (rv == EXR_ERR_SUCCESS)
            rv = rd;
    }
    if (rv != EXR_ERR_SUCCESS)
        return exr_failure(path, "encoding the pixels", rv, io, err);
    return MC_OK;
}

mc_status mc_exr_write(const char *path, const mc_exr_image *img, mc_error *err)
{
    if (img->width <= 0 || img->height <= 0 || img->n_channels == 0)
        return mc_error_set(err, MC_EUSAGE, "%s: nothing to write (%d x %d, %zu channels)", path,
                            img->width, img->height, img->n_channels);
    char *tmp = NULL;
    FILE *f = mc_atomic_open(path, &tmp, err);
    if (!f)
        return MC_EIO;
    exr_io io = {.fd = fileno(f)};
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.user_data = &io;
    init.write_fn = write_at;
    init.error_handler_fn = on_error;
    exr_context_t ctx = NULL;
    exr_result_t rv = exr_start_write(&ctx, tmp, EXR_WRITE_FILE_DIRECTLY, &init);
    if (rv != EXR_ERR_SUCCESS) {
        mc_status s = exr_failure(path, "exr_start_write", rv, &io, err);
        mc_atomic_abort(f, tmp);
        return s;
    }
    mc_status s = write_pixels(ctx, path, img, &io, err);
    rv = exr_finish(&ctx);
    if (!s && rv != EXR_ERR_SUCCESS)
        s = exr_failure(path, "exr_finish", rv, &io, err);
    if (s) {
        mc_atomic_abort(f, tmp);
        return s;
    }
    return mc_atomic_commit(f, tmp, path, err);
}

static mc_status read_pixels(exr_context_t ctx, const char *path, mc_exr_image *img,
                             const exr_io *io, mc_error *err)
{
    int parts = 0;
    exr_storage_t storage;
    exr_result_t rv = exr_get_count(ctx, &parts);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_get_storage(ctx, 0, &storage);
    if (rv != EXR_ERR_SUCCESS)
        return exr_failure(path, "reading the header", rv, io, err);
    if (storage != EXR_STORAGE_SCANLINE)
        return mc_error_set(err, MC_EUSAGE, "%s: only scanline images are read", path);
    exr_attr_box2i_t dw;
    const exr_attr_chlist_t *channels = NULL;
    int32_t lines = 1;
    rv = exr_get_data_window(ctx, 0, &dw);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_get_channels(ctx, 0, &channels);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_get_scanlines_per_chunk(ctx, 0, &lines);
    if (rv != EXR_ERR_SUCCESS)
        return exr_failure(path, "reading the header", rv, io, err);
    mc_status s = mc_exr_image_init(img, dw.max.x - dw.min.x + 1, dw.max.y - dw.min.y + 1, err);
    if (s)
        return s;
    int32_t n_attributes = 0;
    rv = exr_get_attribute_count(ctx, 0, &n_attributes);
    for (int32_t a = 0; a < n_attributes && rv == EXR_ERR_SUCCESS; a++) {
        const exr_attribute_t *attr = NULL;
        rv = exr_get_attribute_by_index(ctx, 0, EXR_ATTR_LIST_FILE_ORDER, a, &attr);
        /* name and type are the part's own, which exr_add_part writes */
        if (rv != EXR_ERR_SUCCESS || attr->type != EXR_ATTR_STRING || !attr->string ||
            !strcmp(attr->name, "name") || !strcmp(attr->name, "type"))
            continue;
        /* The stored string has a length and need not end in a NUL. */
        char *value = strndup(attr->string->str ? attr->string->str : "",
                              (size_t)(attr->string->length > 0 ? attr->string->length : 0));
        bool kept = value && mc_exr_set_attribute(img, attr->name, value);
        free(value);
        if (!kept)
            return mc_error_set(err, MC_EIO, "%s: out of memory", path);
    }
    if (rv != EXR_ERR_SUCCESS)
        return exr_failure(path, "reading the attributes", rv, io, err);
    for (int c = 0; c < channels->num_channels; c++) {
        const exr_attr_chlist_entry_t *e = &channels->entries[c];
        if (e->x_sampling != 1 || e->y_sampling != 1)
            return mc_error_set(err, MC_EUSAGE, "%s: channel %s is subsampled", path, e->name.str);
        if (!mc_exr_add_channel(img, e->name.str))
            return mc_error_set(err, MC_EIO, "%s: out of memory", path);
    }

    exr_decode_pipeline_t decoder = EXR_DECODE_PIPELINE_INITIALIZER;
    bool initialized = false;
    size_t row_bytes = (size_t)img->width * sizeof(float);
    for (int y = 0; y < img->height && rv == EXR_ERR_SUCCESS; y += lines) {
        exr_chunk_info_t cinfo;
        rv = exr_read_scanline_chunk_info(ctx, 0, y + dw.min.y, &cinfo);
        if (rv != EXR_ERR_SUCCESS)
            break;
        rv = initialized ? exr_decoding_update(ctx, 0, &cinfo, &decoder)
                         : exr_decoding_initialize(ctx, 0, &cinfo, &decoder);
        if (rv != EXR_ERR_SUCCESS)
            break;
        for (int c = 0; c < decoder.channel_count; c++) {
            exr_coding_channel_info_t *ch = &decoder.channels[c];
            float *data = mc_exr_find(img, ch->channel_name);
            ch->decode_to_ptr = (uint8_t *)(data + (size_t)y * (size_t)img->width);
            ch->user_pixel_stride = (int32_t)sizeof(float);
            ch->user_line_stride = (int32_t)row_bytes;
            ch->user_bytes_per_element = (int16_t)sizeof(float);
            ch->user_data_type = EXR_PIXEL_FLOAT;
        }
        if (!initialized)
            rv = exr_decoding_choose_default_routines(ctx, 0, &decoder);
        initialized = true;
        if (rv == EXR_ERR_SUCCESS)
            rv = exr_decoding_run(ctx, 0, &decoder);
    }
    if (initialized) {
        exr_result_t rd = exr_decoding_destroy(ctx, &decoder);
        if (rv == EXR_ERR_SUCCESS)
            rv = rd;
    }
    if (rv != EXR_ERR_SUCCESS)
        return exr_failure(path, "decoding the pixels", rv, io, err);
    return MC_OK;
}

mc_status mc_exr_read(const char *path, mc_exr_image *img, mc_error *err)
{
    memset(img, 0, sizeof *img);
    exr_io io = {.fd = -1};
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.user_data = &io;
    init.error_handler_fn = on_error;
    exr_context_t ctx = NULL;
    exr_result_t rv = exr_start_read(&ctx, path, &init);
    if (rv != EXR_ERR_SUCCESS) {
        mc_status s = mc_error_set(err, rv == EXR_ERR_FILE_ACCESS ? MC_EIO : MC_EUSAGE,
                                   "%s: cannot read the EXR image: %s", path,
                                   io.message[0] ? io.message : exr_get_error_code_as_string(rv));
        exr_finish(&ctx);
        return s;
    }
    mc_status s = read_pixels(ctx, path, img, &io, err);
    exr_finish(&ctx);
    return s;
}
