/* sc_file.h -- how every layer touches the file system: inputs opened only
 * if they are regular files, outputs written through a temporary replaced
 * atomically.  Shared by the core (.npy), the image files, the store's
 * POSIX I/O, scene files and the CLI; not part of the public interface.
 *
 * Functions return 0 or an errno value (SC__ENOTREG for an input that is
 * not a regular file), so that each caller words its own message. */
#ifndef SC_FILE_H
#define SC_FILE_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* "not a regular file": outside the errno range. */
#define SC__ENOTREG (-2)

/* What an error number says: strerror, or "not a regular file". */
const char *sc__file_error(int err);

/* Open path for reading.  A FIFO, device, socket or directory is refused
 * before anything can block on it (the open is non-blocking, then fstat);
 * the descriptor is blocking again when returned.  -1 with *err set on
 * failure. */
int sc__open_regular(const char *path, int *err);

/* An output being written: a temporary PATH.tmp-<16 hex digits> beside the
 * target, created exclusively (never an existing name, never through a
 * symlink), mode 0666 less the umask, and held under an advisory lock
 * while its writer lives. */
typedef struct sc_outfile {
    int fd;
    char tmp[4096];
} sc_outfile;

/* Create the temporary for path (and first remove stale temporaries of
 * path whose writers are gone: sc__sweep_temps). */
int sc__outfile_create(const char *path, sc_outfile *f);
/* Make it the file at path: fsync, the mode of the file it replaces (if
 * any), close, rename.  On failure the temporary is removed. */
int sc__outfile_commit(const char *path, sc_outfile *f);
/* Give up: close and remove the temporary.  Accepts an unopened f (fd < 0). */
void sc__outfile_abort(sc_outfile *f);

/* A fresh temporary name for path into buf (attempt varies it). */
void sc__temp_name(const char *path, unsigned attempt, char *buf, size_t cap);
/* Take the writer's lock on a temporary just created (0 or errno). */
int sc__temp_lock(int fd);
/* Remove PATH.tmp-<16 hex> files beside path whose lock no writer holds
 * and that have not changed for a few seconds (a killed writer's).  Best
 * effort: errors are ignored. */
void sc__sweep_temps(const char *path);
/* Before rename(tmp, path): give tmp the permission bits of the regular
 * file at path, if there is one (a replaced file keeps its mode). */
void sc__keep_mode(const char *tmp, int fd, const char *path);

#ifdef __cplusplus
}
#endif
#endif
