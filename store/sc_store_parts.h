/* sc_store_parts.h -- a store's parts (shards) assembled into the store
 * they make: checked against each other, then read as one file whose
 * bytes are those of the merged store (sc_store_parts.c).  Not public. */
#ifndef SC_STORE_PARTS_H
#define SC_STORE_PARTS_H

#include "sc_store_internal.h"

typedef struct sc__parts sc__parts;

/* Open the n part files at paths through io and check them: each a part
 * (magic, checksums, size), all of one view, shards 1..N of the same N
 * once each, their page ranges tiling the view's pages.  who names the
 * caller in messages. */
sc_status sc__parts_open(sc_context *ctx, const sc_io *io, const char *const *paths, int n,
                         const char *who, sc__parts **out);
/* A manifest at path (its parts' paths relative to its directory). */
sc_status sc__manifest_open(sc_context *ctx, const sc_io *io, const char *path,
                            sc__parts **out);
void sc__parts_close(sc__parts *p);

/* The merged store as one read-only file: an sc_io and its open file
 * (closing it is a no-op; sc__parts_close releases the parts). */
const sc_io *sc__parts_io(sc__parts *p);
void *sc__parts_file(sc__parts *p);

#endif
