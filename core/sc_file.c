/* sc_file.c -- regular-file inputs and atomically replaced outputs (see
 * sc_file.h).  flock (BSD, also on Linux and macOS) rather than fcntl
 * record locks: its locks belong to the open file, so two writers in one
 * process still exclude each other, and the sweeper of one thread never
 * takes a temporary another thread is writing. */
#define _DEFAULT_SOURCE 1 /* flock, dirent's d_name under -std=c99 */
#include "sc_file.h"
#include "sc_internal.h" /* sc__mix64 */

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#ifndef O_NOFOLLOW
#define O_NOFOLLOW 0
#endif

/* A temporary this old (seconds) with a free lock is a dead writer's;
 * younger ones may be between their creation and their lock. */
#define SC__STALE_SECONDS 2

const char *sc__file_error(int err)
{
    return err == SC__ENOTREG ? "not a regular file" : strerror(err);
}

int sc__open_regular(const char *path, int *err)
{
    int fd;
    do
        fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    while (fd < 0 && errno == EINTR);
    if (fd < 0) {
        *err = errno ? errno : EIO;
        return -1;
    }
    struct stat st;
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        *err = S_ISREG(st.st_mode) ? (errno ? errno : EIO) : SC__ENOTREG;
        close(fd);
        return -1;
    }
    int fl = fcntl(fd, F_GETFL);
    if (fl >= 0)
        fcntl(fd, F_SETFL, fl & ~O_NONBLOCK);
    return fd;
}

void sc__temp_name(const char *path, unsigned attempt, char *buf, size_t cap)
{
    static unsigned counter; /* a race here only costs a retry: O_EXCL decides */
    struct timespec t;
    clock_gettime(CLOCK_REALTIME, &t);
    uint64_t r = sc__mix64((uint64_t)t.tv_nsec ^ (uint64_t)t.tv_sec << 30 ^
                         (uint64_t)getpid() << 40 ^ (uint64_t)(uintptr_t)buf ^
                         (uint64_t)(++counter) << 16 ^ attempt);
    snprintf(buf, cap, "%s.tmp-%016llx", path, (unsigned long long)r);
}

int sc__temp_lock(int fd) { return flock(fd, LOCK_EX | LOCK_NB) == 0 ? 0 : errno; }

/* Is name "<base>.tmp-" followed by exactly 16 hex digits? */
static int sc__is_temp_of(const char *name, const char *base, size_t bl)
{
    if (strncmp(name, base, bl) != 0 || strncmp(name + bl, ".tmp-", 5) != 0)
        return 0;
    const char *h = name + bl + 5;
    for (int k = 0; k < 16; k++)
        if (!((h[k] >= '0' && h[k] <= '9') || (h[k] >= 'a' && h[k] <= 'f')))
            return 0;
    return h[16] == '\0';
}

void sc__sweep_temps(const char *path)
{
    char dir[4096];
    const char *slash = strrchr(path, '/');
    const char *base = slash ? slash + 1 : path;
    size_t dl = slash ? (size_t)(slash - path) : 0;
    if (dl + 2 > sizeof dir || !*base)
        return;
    if (slash) {
        memcpy(dir, path, dl ? dl : 1); /* "/x" lives in "/" */
        dir[dl ? dl : 1] = '\0';
    } else {
        strcpy(dir, ".");
    }
    DIR *d = opendir(dir);
    if (!d)
        return;
    size_t bl = strlen(base);
    time_t now = time(NULL);
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (!sc__is_temp_of(e->d_name, base, bl))
            continue;
        char full[4096 + 256];
        snprintf(full, sizeof full, "%s/%s", dir, e->d_name);
        int fd = open(full, O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
        if (fd < 0)
            continue;
        struct stat st;
        if (fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_uid == geteuid() &&
            now - st.st_mtime >= SC__STALE_SECONDS && flock(fd, LOCK_EX | LOCK_NB) == 0) {
            struct stat again; /* still the file we locked, not a new one */
            if (lstat(full, &again) == 0 && again.st_ino == st.st_ino &&
                again.st_dev == st.st_dev)
                unlink(full);
        }
        close(fd);
    }
    closedir(d);
}

void sc__keep_mode(const char *tmp, int fd, const char *path)
{
    struct stat st;
    if (stat(path, &st) == 0 && S_ISREG(st.st_mode)) {
        if (fd >= 0)
            fchmod(fd, st.st_mode & 07777);
        else
            chmod(tmp, st.st_mode & 07777);
    }
}

int sc__outfile_create(const char *path, sc_outfile *f)
{
    f->fd = -1;
    f->tmp[0] = '\0';
    if (strlen(path) + 24 > sizeof f->tmp)
        return ENAMETOOLONG;
    sc__sweep_temps(path);
    int err = EEXIST;
    for (unsigned attempt = 0; attempt < 100 && err == EEXIST; attempt++) {
        sc__temp_name(path, attempt, f->tmp, sizeof f->tmp);
        do
            f->fd = open(f->tmp, O_RDWR | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
        while (f->fd < 0 && errno == EINTR);
        err = f->fd < 0 ? errno : 0;
    }
    if (err) {
        f->tmp[0] = '\0';
        return err;
    }
    if ((err = sc__temp_lock(f->fd)) != 0) {
        sc__outfile_abort(f);
        return err;
    }
    return 0;
}

int sc__outfile_commit(const char *path, sc_outfile *f)
{
    /* Renamed while still open and locked, so that no sweeper can take
     * it between close and rename. */
    int err = 0;
    sc__keep_mode(f->tmp, f->fd, path);
    if (fsync(f->fd) != 0 || rename(f->tmp, path) != 0) {
        err = errno ? errno : EIO;
        sc__outfile_abort(f);
        return err;
    }
    f->tmp[0] = '\0';
    if (close(f->fd) != 0)
        err = errno ? errno : EIO; /* after fsync: reported, the file stays */
    f->fd = -1;
    return err;
}

void sc__outfile_abort(sc_outfile *f)
{
    if (f->fd >= 0)
        close(f->fd);
    f->fd = -1;
    if (f->tmp[0])
        unlink(f->tmp);
    f->tmp[0] = '\0';
}
