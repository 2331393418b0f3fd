/* file.c: atomic outputs, whole-file inputs, mkdir -p and whole numbers (file.h). */
#include "core/file.h"

#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

FILE *mc_atomic_open(const char *path, char **tmp_path, mc_error *err)
{
    size_t len = strlen(path) + 16;
    char *tmp = malloc(len);
    if (!tmp) {
        mc_error_set(err, MC_EIO, "out of memory");
        return NULL;
    }
    snprintf(tmp, len, "%s.tmp-XXXXXX", path);
    int fd = mkstemp(tmp);
    if (fd < 0) {
        mc_error_set(err, MC_EIO, "%s: cannot write: %s", path, strerror(errno));
        free(tmp);
        return NULL;
    }
    /* mkstemp creates the file 0600; an output gets the mode open() would give. */
    mode_t mask = umask(0);
    umask(mask);
    fchmod(fd, 0666 & ~mask);
    FILE *f = fdopen(fd, "w");
    if (!f) {
        mc_error_set(err, MC_EIO, "%s: cannot write: %s", path, strerror(errno));
        close(fd);
        remove(tmp);
        free(tmp);
        return NULL;
    }
    *tmp_path = tmp;
    return f;
}

mc_status mc_atomic_commit(FILE *f, char *tmp_path, const char *path, mc_error *err)
{
    bool ok = !ferror(f);
    ok = fflush(f) == 0 && ok;
    ok = fsync(fileno(f)) == 0 && ok;
    ok = fclose(f) == 0 && ok;
    if (ok && rename(tmp_path, path) == 0) {
        free(tmp_path);
        return MC_OK;
    }
    mc_status s = mc_error_set(err, MC_EIO, "%s: cannot write: %s", path, strerror(errno));
    remove(tmp_path);
    free(tmp_path);
    return s;
}

void mc_atomic_abort(FILE *f, char *tmp_path)
{
    if (f)
        fclose(f);
    if (tmp_path)
        remove(tmp_path);
    free(tmp_path);
}

mc_status mc_write_file_atomic(const char *path, const char *data, size_t size, mc_error *err)
{
    char *tmp;
    FILE *f = mc_atomic_open(path, &tmp, err);
    if (!f)
        return MC_EIO;
    fwrite(data, 1, size, f);
    return mc_atomic_commit(f, tmp, path, err);
}

mc_status mc_read_file(const char *path, mc_file_text *out, mc_error *err)
{
    *out = (mc_file_text){0};
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        int e = errno;
        return mc_error_set(err, e == ENOENT || e == ENOTDIR ? MC_EUSAGE : MC_EIO,
                            "cannot open '%s': %s", path, strerror(e));
    }
    struct stat st;
    if (fstat(fd, &st) || !S_ISREG(st.st_mode)) {
        close(fd);
        return mc_error_set(err, MC_EUSAGE, "cannot read '%s': not a regular file", path);
    }
    if ((uintmax_t)st.st_size > MC_FILE_MAX_BYTES) {
        close(fd);
        return mc_error_set(err, MC_EUSAGE, "'%s' is larger than 1 GiB", path);
    }
    /* Room for the file, a byte to see its end in, and the terminating NUL. */
    size_t cap = (size_t)st.st_size + 2, n = 0;
    char *buf = malloc(cap);
    for (;;) {
        if (buf && n + 1 >= cap) {
            /* the file grew while we read it */
            if (cap > MC_FILE_MAX_BYTES) {
                free(buf);
                close(fd);
                return mc_error_set(err, MC_EUSAGE, "'%s' is larger than 1 GiB", path);
            }
            char *grown = realloc(buf, 2 * cap);
            if (!grown)
                free(buf);
            buf = grown;
            cap *= 2;
        }
        if (!buf) {
            close(fd);
            return mc_error_set(err, MC_EIO, "out of memory");
        }
        ssize_t r = read(fd, buf + n, cap - 1 - n);
        if (r < 0 && errno == EINTR)
            continue;
        if (r < 0) {
            int e = errno;
            free(buf);
            close(fd);
            return mc_error_set(err, MC_EIO, "cannot read '%s': %s", path, strerror(e));
        }
        if (r == 0)
            break;
        n += (size_t)r;
    }
    close(fd);
    buf[n] = '\0';
    const char *nul = memchr(buf, '\0', n);
    *out = (mc_file_text){.data = buf, .size = n, .nul = nul ? (size_t)(nul - buf) : n};
    return MC_OK;
}

void mc_text_position(const char *text, size_t offset, size_t *line, size_t *col)
{
    *line = 1;
    *col = 1;
    for (size_t i = 0; i < offset; i++, (*col)++)
        if (text[i] == '\n') {
            (*line)++;
            *col = 0;
        }
}

mc_status mc_mkdir_p(const char *dir, mc_error *err)
{
    char *path = strdup(dir);
    if (!path)
        return mc_error_set(err, MC_EIO, "out of memory");
    for (char *p = path + 1; *p; p++) {
        if (*p != '/')
            continue;
        *p = '\0';
        mkdir(path, 0777);
        *p = '/';
    }
    int rc = mkdir(path, 0777);
    mc_status s = MC_OK;
    if (rc && errno != EEXIST)
        s = mc_error_set(err, MC_EIO, "%s: cannot create the output folder: %s", dir, strerror(errno));
    else if (access(path, W_OK))
        s = mc_error_set(err, MC_EIO, "%s: the output folder is not writable: %s", dir,
                         strerror(errno));
    free(path);
    return s;
}

bool mc_parse_u64(const char *s, uint64_t *out)
{
    if (!s || !*s)
        return false;
    uint64_t v = 0;
    for (; *s; s++) {
        if (*s < '0' || *s > '9')
            return false;
        unsigned d = (unsigned)(*s - '0');
        if (v > (UINT64_MAX - d) / 10)
            return false;
        v = 10 * v + d;
    }
    *out = v;
    return true;
}
