/* sc_io_posix.c -- the default I/O methods: pread/pwrite on a file
 * descriptor, retried on EINTR and short transfers.  Reads open only
 * regular files; a created file is new (never an existing name or a
 * symlink), follows the umask and is locked while it is written, so that a
 * later writer can tell a dead writer's temporary (sc_file.h). */
#include "splinecast_store.h"

#include "sc_file.h"
#include "sc_store_internal.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

typedef struct sc__posix_file {
    int fd;
} sc__posix_file;

static int sc__posix_open(void *user, const char *path, int mode, void **file)
{
    (void)user;
    int fd, err = 0;
    if (mode == SC_IO_CREATE) {
        do
            fd = open(path, O_RDWR | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
        while (fd < 0 && errno == EINTR);
        if (fd < 0)
            return errno ? errno : EIO;
        if ((err = sc__temp_lock(fd)) != 0) {
            close(fd);
            unlink(path);
            return err;
        }
    } else if ((fd = sc__open_regular(path, &err)) < 0) {
        return err == SC__ENOTREG ? EINVAL : err;
    }
    sc__posix_file *f = malloc(sizeof *f);
    if (!f) {
        close(fd);
        return ENOMEM;
    }
    f->fd = fd;
    *file = f;
    return 0;
}

static int sc__posix_read_at(void *file, void *buf, size_t n, uint64_t off)
{
    sc__posix_file *f = file;
    char *p = buf;
    while (n > 0) {
        ssize_t k = pread(f->fd, p, n, (off_t)off);
        if (k < 0) {
            if (errno == EINTR)
                continue;
            return errno ? errno : EIO;
        }
        if (k == 0)
            return EIO; /* past the end of the file */
        p += k;
        n -= (size_t)k;
        off += (uint64_t)k;
    }
    return 0;
}

static int sc__posix_write_at(void *file, const void *buf, size_t n, uint64_t off)
{
    sc__posix_file *f = file;
    const char *p = buf;
    while (n > 0) {
        ssize_t k = pwrite(f->fd, p, n, (off_t)off);
        if (k < 0) {
            if (errno == EINTR)
                continue;
            return errno ? errno : EIO;
        }
        p += k;
        n -= (size_t)k;
        off += (uint64_t)k;
    }
    return 0;
}

static int sc__posix_size(void *file, uint64_t *size)
{
    struct stat st;
    if (fstat(((sc__posix_file *)file)->fd, &st) != 0)
        return errno ? errno : EIO;
    *size = (uint64_t)st.st_size;
    return 0;
}

static int sc__posix_sync(void *file)
{
    return fsync(((sc__posix_file *)file)->fd) == 0 ? 0 : (errno ? errno : EIO);
}

static int sc__posix_close(void *file)
{
    sc__posix_file *f = file;
    int rc = close(f->fd) == 0 ? 0 : (errno ? errno : EIO);
    free(f);
    return rc;
}

static int sc__posix_rename(void *user, const char *from, const char *to)
{
    (void)user;
    sc__keep_mode(from, -1, to);
    return rename(from, to) == 0 ? 0 : (errno ? errno : EIO);
}

static int sc__posix_remove(void *user, const char *path)
{
    (void)user;
    return unlink(path) == 0 ? 0 : (errno ? errno : EIO);
}

static const sc_io SC__POSIX_IO = {
    SC_IO_VERSION, NULL, sc__posix_open, sc__posix_read_at, sc__posix_write_at, sc__posix_size,
    sc__posix_sync, sc__posix_close, sc__posix_rename, sc__posix_remove,
};

const sc_io *sc_io_posix(void) { return &SC__POSIX_IO; }

sc_status sc__io_check(sc_context *ctx, const sc_io *io, const char *what)
{
    if (io && io->version != SC_IO_VERSION)
        return sc__fail(ctx, SC_UNSUPPORTED,
                        "%s: I/O interface of version %d; this library knows version %d "
                        "(set sc_io.version to SC_IO_VERSION)", what, io->version, SC_IO_VERSION);
    return SC_OK;
}
